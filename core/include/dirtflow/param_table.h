// Parameters declared once. A plugin binds each of its parameters to the field of the struct
// it fills (name, type, range or choices, unit, description; the default is the field's value in
// a default-constructed struct). From that one table come the ParamSchema that the graph loader
// validates YAML against and `dirtflow describe` prints, the reader that fills the struct from a
// node's Params, and the Markdown table of the READMEs (`dirtflow describe --markdown`).
#pragma once

#include <dirtflow/params.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace dirtflow {

/// A Markdown table of a schema (parameter, type, default, unit, description), one row per
/// parameter: what `dirtflow describe --markdown` prints and the stage READMEs carry.
std::string markdown_table(const ParamSchema& schema);

/// The value of parameter `name` as T, one of ParamValue's types (a double accepts an integer).
template <class T>
T value_as(const Params& params, const std::string& name) {
  if constexpr (std::is_same_v<T, bool>)
    return params.get_bool(name);
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return params.get_int(name);
  else if constexpr (std::is_same_v<T, double>)
    return params.get_double(name);
  else if constexpr (std::is_same_v<T, std::string>)
    return params.get_string(name);
  else if constexpr (std::is_same_v<T, std::vector<double>>)
    return params.get_doubles(name);
  else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>)
    return params.get_ints(name);
  else
    return params.get_strings(name);
}

/// A plugin's parameters declared once, each bound to the field of `S` it fills:
///
///   ParamTable<SaliencyParams> table;
///   table.real("blur_sigma", &SaliencyParams::blur_sigma).range(0, 10).unit_of("px")
///       .doc("sigma of the 3x3 Gaussian");
///
/// schema() gives the ParamSchema (defaults from a default-constructed S, in declaration order)
/// and read() the S filled from a node's Params, so the name, the field, the default and the
/// doc of a parameter cannot disagree. A field may belong to a base class of S (a plugin's
/// struct that extends a stage's Params struct with its slot names).
template <class S>
class ParamTable {
 public:
  template <class C>
  ParamTable& boolean(std::string name, bool C::*field) {
    return bind<bool>(ParamType::kBool, std::move(name), field);
  }
  /// Any integer field (int, std::int64_t, std::uint64_t...); YAML gives a 64-bit integer.
  template <class C, class I>
  ParamTable& integer(std::string name, I C::*field) {
    static_assert(std::is_integral_v<I> && !std::is_same_v<I, bool>,
                  "integer() needs an integer field");
    return bind<std::int64_t>(
        ParamType::kInt, std::move(name), field, [](std::int64_t v) { return static_cast<I>(v); },
        [](I v) { return static_cast<std::int64_t>(v); });
  }
  template <class C>
  ParamTable& real(std::string name, double C::*field) {
    return bind<double>(ParamType::kDouble, std::move(name), field);
  }
  template <class C>
  ParamTable& string(std::string name, std::string C::*field) {
    return bind<std::string>(ParamType::kString, std::move(name), field);
  }
  template <class C>
  ParamTable& reals(std::string name, std::vector<double> C::*field) {
    return bind<std::vector<double>>(ParamType::kDoubleList, std::move(name), field);
  }
  template <class C>
  ParamTable& integers(std::string name, std::vector<std::int64_t> C::*field) {
    return bind<std::vector<std::int64_t>>(ParamType::kIntList, std::move(name), field);
  }
  template <class C>
  ParamTable& strings(std::string name, std::vector<std::string> C::*field) {
    return bind<std::vector<std::string>>(ParamType::kStringList, std::move(name), field);
  }
  /// An enum field, written in YAML as one of `choices`; `parse` is the stage's own parser
  /// (string -> std::optional<E>). The default is the choice that parses to the field's value.
  template <class C, class E, class Parse>
  ParamTable& enumeration(std::string name, E C::*field, std::vector<std::string> choices,
                          Parse parse) {
    auto to_enum = [parse, name](const std::string& text) {
      auto value = parse(text);
      if (!value) throw ParamError("parameter '" + name + "': '" + text + "' does not parse");
      return *value;
    };
    auto to_text = [parse, choices, name](E value) {
      for (const auto& choice : choices) {
        auto parsed = parse(choice);
        if (parsed && *parsed == value) return choice;
      }
      throw ParamError("parameter '" + name + "': its value is none of its choices");
    };
    bind<std::string>(ParamType::kEnum, std::move(name), field, to_enum, to_text);
    bindings_.back().spec.choices = std::move(choices);
    return *this;
  }
  /// A field whose type YAML does not have (a cv::Size from two integers...): `to_field` and
  /// `from_field` convert between the field and the YAML value of type Stored.
  template <class Stored, class C, class F, class ToField, class FromField>
  ParamTable& converted(ParamType type, std::string name, F C::*field, ToField to_field,
                        FromField from_field) {
    return bind<Stored>(type, std::move(name), field, to_field, from_field);
  }
  /// Every parameter of `inner`, filling the member `member` of S (tables shared by plugins).
  template <class C, class Inner>
  ParamTable& include(Inner C::*member, const ParamTable<Inner>& inner) {
    for (const auto& b : inner.bindings_) {
      Binding outer;
      outer.spec = b.spec;
      outer.read = [read = b.read, member](const Params& p, S& s) { read(p, s.*member); };
      outer.current = [current = b.current, member](const S& s) { return current(s.*member); };
      outer.required = b.required;
      bindings_.push_back(std::move(outer));
    }
    return *this;
  }

  // Refinements of the parameter declared last.
  ParamTable& range(std::optional<double> lo, std::optional<double> hi) {
    last().range(lo, hi);
    return *this;
  }
  ParamTable& at_least(double lo) {
    last().at_least(lo);
    return *this;
  }
  ParamTable& size(std::size_t n) {
    last().size(n);
    return *this;
  }
  ParamTable& unit_of(std::string unit) {
    last().unit_of(std::move(unit));
    return *this;
  }
  ParamTable& doc(std::string description) {
    last().doc(std::move(description));
    return *this;
  }
  /// No default: every node must set it.
  ParamTable& required() {
    bindings_.back().required = true;
    return *this;
  }

  /// The schema: every parameter in declaration order, defaults from `defaults`.
  ParamSchema schema(const S& defaults = S{}) const {
    ParamSchema out;
    for (const auto& b : bindings_) {
      ParamSpec spec = b.spec;
      if (!b.required) spec.default_value = b.current(defaults);
      out.push_back(std::move(spec));
    }
    return out;
  }
  /// Fills `out` from a node's validated parameters (the graph reader checked each value
  /// against schema()); a parameter not set leaves its field as it is.
  void read_into(const Params& params, S& out) const {
    for (const auto& b : bindings_)
      if (params.has(b.spec.name)) b.read(params, out);
  }
  S read(const Params& params) const {
    S out;
    read_into(params, out);
    return out;
  }
  /// The Params that read() turns into `values` (a test's node with given settings).
  Params params_of(const S& values) const {
    Params p;
    for (const auto& b : bindings_) p.set(b.spec.name, b.current(values));
    return p;
  }

 private:
  template <class>
  friend class ParamTable;

  struct Binding {
    ParamSpec spec;                               // without its default
    std::function<void(const Params&, S&)> read;  // params -> field
    std::function<ParamValue(const S&)> current;  // field -> value (the default from S{})
    bool required = false;
  };

  template <class Stored, class C, class F>
  ParamTable& bind(ParamType type, std::string name, F C::*field) {
    return bind<Stored>(
        type, std::move(name), field, [](const Stored& v) { return F(v); },
        [](const F& v) { return Stored(v); });
  }
  template <class Stored, class C, class F, class ToField, class FromField>
  ParamTable& bind(ParamType type, std::string name, F C::*field, ToField to_field,
                   FromField from_field) {
    static_assert(std::is_base_of_v<C, S>, "the field must belong to S or a base of S");
    Binding b;
    b.spec.name = name;
    b.spec.type = type;
    b.read = [name, field, to_field](const Params& p, S& s) {
      s.*field = to_field(value_as<Stored>(p, name));
    };
    b.current = [field, from_field](const S& s) {
      return ParamValue(Stored(from_field(s.*field)));
    };
    bindings_.push_back(std::move(b));
    return *this;
  }
  ParamSpec& last() {
    if (bindings_.empty()) throw ParamError("a refinement before any parameter");
    return bindings_.back().spec;
  }

  std::vector<Binding> bindings_;
};

}  // namespace dirtflow
