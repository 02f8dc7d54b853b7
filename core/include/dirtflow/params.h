// Parameter schemas and values. A plugin declares its parameters as a list of
// ParamSpec (name, type, default, range or choices, unit, description); the
// graph loader validates YAML against it, `dirtflow describe` prints it, and the
// node factory receives a Params object with defaults merged in.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace dirtflow {

enum class ParamType { kBool, kInt, kDouble, kString, kEnum, kDoubleList, kIntList, kStringList };
const char* to_string(ParamType type);

/// A parameter value. Enums are stored as their string.
using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                                std::vector<std::int64_t>, std::vector<std::string>>;

/// Prints a value as it would appear in YAML ("0.05", "true", "[1, 2]", "reference").
std::string format_value(const ParamValue& value);

/// One declared parameter. Build with the named constructors and chain setters:
///   ParamSpec::real("inlier_distance", 0.05).range(0.001, 1.0).unit_of("m")
///       .doc("max distance of a floor point from the plane")
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  std::optional<ParamValue> default_value;  ///< nullopt = required
  std::optional<double> min, max;           ///< inclusive; for numbers and list elements
  std::vector<std::string> choices;         ///< for kEnum
  std::optional<std::size_t> list_size;     ///< exact length for list types, if fixed
  std::string unit;                         ///< "m", "px", "deg", "px/m", "" for none
  std::string description;

  static ParamSpec boolean(std::string name, bool value);
  static ParamSpec integer(std::string name, std::int64_t value);
  static ParamSpec real(std::string name, double value);
  static ParamSpec string(std::string name, std::string value);
  static ParamSpec enumeration(std::string name, std::string value,
                               std::vector<std::string> choices);
  static ParamSpec reals(std::string name, std::vector<double> value);
  static ParamSpec integers(std::string name, std::vector<std::int64_t> value);
  static ParamSpec strings(std::string name, std::vector<std::string> value);
  /// A parameter without default that every node must set.
  static ParamSpec required(std::string name, ParamType type);

  ParamSpec& range(std::optional<double> lo, std::optional<double> hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& at_least(double lo) {
    min = lo;
    return *this;
  }
  ParamSpec& size(std::size_t n) {
    list_size = n;
    return *this;
  }
  ParamSpec& unit_of(std::string u) {
    unit = std::move(u);
    return *this;
  }
  ParamSpec& doc(std::string d) {
    description = std::move(d);
    return *this;
  }

  /// Empty if `value` is acceptable, otherwise why not ("0.7 is above the maximum 0.5").
  std::string check(const ParamValue& value) const;
  /// "double in [0, 1] m", "one of {a, b}" — for describe and error messages.
  std::string type_description() const;
};

using ParamSchema = std::vector<ParamSpec>;

/// The parameter called `name` in `schema`, or nullptr.
const ParamSpec* find_param(const ParamSchema& schema, const std::string& name);

/// Thrown by Params getters on a programming error (unknown name, wrong type).
class ParamError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Effective parameters of one node: validated values with defaults merged.
class Params {
 public:
  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const ParamValue& at(const std::string& name) const;

  bool get_bool(const std::string& name) const { return get<bool>(name); }
  std::int64_t get_int(const std::string& name) const { return get<std::int64_t>(name); }
  /// Doubles accept integer values too.
  double get_double(const std::string& name) const;
  const std::string& get_string(const std::string& name) const { return get<std::string>(name); }
  const std::vector<double>& get_doubles(const std::string& name) const {
    return get<std::vector<double>>(name);
  }
  const std::vector<std::int64_t>& get_ints(const std::string& name) const {
    return get<std::vector<std::int64_t>>(name);
  }
  const std::vector<std::string>& get_strings(const std::string& name) const {
    return get<std::vector<std::string>>(name);
  }
  const std::map<std::string, ParamValue>& values() const { return values_; }

  /// Defaults of a schema (required parameters left unset).
  static Params defaults(const ParamSchema& schema);

 private:
  template <class T>
  const T& get(const std::string& name) const {
    const ParamValue& v = at(name);
    if (const T* p = std::get_if<T>(&v)) return *p;
    throw ParamError("parameter '" + name + "' has another type than requested");
  }
  std::map<std::string, ParamValue> values_;
};

}  // namespace dirtflow
