#include <dirtflow/param_table.h>

#include <cmath>
#include <sstream>

namespace dirtflow {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kEnum:
      return "enum";
    case ParamType::kDoubleList:
      return "list of double";
    case ParamType::kIntList:
      return "list of int";
    case ParamType::kStringList:
      return "list of string";
  }
  return "?";
}

namespace {

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  std::string s = out.str();
  // Keep doubles recognisable as such in YAML ("1.0", not "1").
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

template <class T, class F>
std::string format_list(const std::vector<T>& values, F format_one) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ", ";
    s += format_one(values[i]);
  }
  return s + "]";
}

std::string format_bound(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

// Empty if `v` lies within the spec's bounds.
std::string check_bounds(const ParamSpec& spec, double v) {
  if (!std::isfinite(v)) return format_bound(v) + " is not a finite number";
  if (spec.min && v < *spec.min)
    return format_bound(v) + " is below the minimum " + format_bound(*spec.min);
  if (spec.max && v > *spec.max)
    return format_bound(v) + " is above the maximum " + format_bound(*spec.max);
  return {};
}

ParamSpec make(std::string name, ParamType type, std::optional<ParamValue> value) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = type;
  spec.default_value = std::move(value);
  return spec;
}

}  // namespace

std::string format_value(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const { return format_number(v); }
    std::string operator()(const std::string& v) const { return v; }
    std::string operator()(const std::vector<double>& v) const {
      return format_list(v, [](double x) { return format_number(x); });
    }
    std::string operator()(const std::vector<std::int64_t>& v) const {
      return format_list(v, [](std::int64_t x) { return std::to_string(x); });
    }
    std::string operator()(const std::vector<std::string>& v) const {
      return format_list(v, [](const std::string& x) { return x; });
    }
  };
  return std::visit(Visitor{}, value);
}

ParamSpec ParamSpec::boolean(std::string name, bool value) {
  return make(std::move(name), ParamType::kBool, value);
}
ParamSpec ParamSpec::integer(std::string name, std::int64_t value) {
  return make(std::move(name), ParamType::kInt, value);
}
ParamSpec ParamSpec::real(std::string name, double value) {
  return make(std::move(name), ParamType::kDouble, value);
}
ParamSpec ParamSpec::string(std::string name, std::string value) {
  return make(std::move(name), ParamType::kString, std::move(value));
}
ParamSpec ParamSpec::enumeration(std::string name, std::string value,
                                 std::vector<std::string> choices) {
  ParamSpec spec = make(std::move(name), ParamType::kEnum, std::move(value));
  spec.choices = std::move(choices);
  return spec;
}
ParamSpec ParamSpec::reals(std::string name, std::vector<double> value) {
  return make(std::move(name), ParamType::kDoubleList, std::move(value));
}
ParamSpec ParamSpec::integers(std::string name, std::vector<std::int64_t> value) {
  return make(std::move(name), ParamType::kIntList, std::move(value));
}
ParamSpec ParamSpec::strings(std::string name, std::vector<std::string> value) {
  return make(std::move(name), ParamType::kStringList, std::move(value));
}
ParamSpec ParamSpec::required(std::string name, ParamType type) {
  return make(std::move(name), type, std::nullopt);
}

std::string ParamSpec::check(const ParamValue& value) const {
  auto size_ok = [&](std::size_t n) -> std::string {
    if (list_size && n != *list_size)
      return "expected " + std::to_string(*list_size) + " values, got " + std::to_string(n);
    return {};
  };
  switch (type) {
    case ParamType::kBool:
      return std::holds_alternative<bool>(value) ? "" : "expected a bool (true or false)";
    case ParamType::kInt:
      if (auto* v = std::get_if<std::int64_t>(&value)) return check_bounds(*this, double(*v));
      return "expected an integer";
    case ParamType::kDouble:
      if (auto* v = std::get_if<double>(&value)) return check_bounds(*this, *v);
      if (auto* v = std::get_if<std::int64_t>(&value)) return check_bounds(*this, double(*v));
      return "expected a number";
    case ParamType::kString:
      return std::holds_alternative<std::string>(value) ? "" : "expected a string";
    case ParamType::kEnum: {
      auto* v = std::get_if<std::string>(&value);
      if (!v) return "expected one of " + type_description();
      for (const auto& c : choices)
        if (c == *v) return {};
      return "'" + *v + "' is not one of " + type_description();
    }
    case ParamType::kDoubleList: {
      auto* v = std::get_if<std::vector<double>>(&value);
      if (!v) return "expected a list of numbers";
      if (auto e = size_ok(v->size()); !e.empty()) return e;
      for (double x : *v)
        if (auto e = check_bounds(*this, x); !e.empty()) return e;
      return {};
    }
    case ParamType::kIntList: {
      auto* v = std::get_if<std::vector<std::int64_t>>(&value);
      if (!v) return "expected a list of integers";
      if (auto e = size_ok(v->size()); !e.empty()) return e;
      for (auto x : *v)
        if (auto e = check_bounds(*this, double(x)); !e.empty()) return e;
      return {};
    }
    case ParamType::kStringList: {
      auto* v = std::get_if<std::vector<std::string>>(&value);
      if (!v) return "expected a list of strings";
      return size_ok(v->size());
    }
  }
  return "unknown parameter type";
}

std::string ParamSpec::type_description() const {
  std::string s;
  if (type == ParamType::kEnum) {
    s = "{";
    for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
    return s + "}";
  }
  s = to_string(type);
  if (list_size) s += " (" + std::to_string(*list_size) + " values)";
  if (min || max) {
    s += " in [" + (min ? format_bound(*min) : std::string("-inf")) + ", " +
         (max ? format_bound(*max) : std::string("inf")) + "]";
  }
  return s;
}

namespace {

// A table cell: '|' would end the cell, a line break the row.
std::string markdown_cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

}  // namespace

std::string markdown_table(const ParamSchema& schema) {
  std::string out =
      "| parameter | type | default | unit | description |\n"
      "|---|---|---|---|---|\n";
  for (const ParamSpec& p : schema) {
    std::string value = "(required)";
    if (p.default_value) {
      value = format_value(*p.default_value);
      value = value.empty() ? "`\"\"`" : "`" + value + "`";
    }
    out += "| `" + p.name + "` | " + markdown_cell(p.type_description()) + " | " +
           markdown_cell(value) + " | " + markdown_cell(p.unit) + " | " +
           markdown_cell(p.description) + " |\n";
  }
  if (schema.empty()) out += "| (none) | | | | |\n";
  return out;
}

const ParamValue& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw ParamError("no parameter '" + name + "'");
  return it->second;
}

double Params::get_double(const std::string& name) const {
  const ParamValue& v = at(name);
  if (auto* d = std::get_if<double>(&v)) return *d;
  if (auto* i = std::get_if<std::int64_t>(&v)) return double(*i);
  throw ParamError("parameter '" + name + "' is not a number");
}

const ParamSpec* find_param(const ParamSchema& schema, const std::string& name) {
  for (const ParamSpec& spec : schema)
    if (spec.name == name) return &spec;
  return nullptr;
}

Params Params::defaults(const ParamSchema& schema) {
  Params p;
  for (const auto& spec : schema)
    if (spec.default_value) p.set(spec.name, *spec.default_value);
  return p;
}

}  // namespace dirtflow
