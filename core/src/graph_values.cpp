// The YAML value grammar of graph files: scalars by the YAML 1.2 core schema, and parameter
// values converted to their declared types (graph_internal.h).
#include <charconv>
#include <limits>
#include <system_error>

#include "graph_internal.h"

namespace dirtflow::graph_internal {

// ---------------------------------------------------------------------------
// YAML scalars by the YAML 1.2 core schema. Quoted scalars are strings, always:
// `threads: "4"` is a string, not a number.
// ---------------------------------------------------------------------------

bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a map";
}

/// A scalar read as a number: its value, or none and whether it was a number too large (or,
/// for a double, too close to 0) for the type: "1e400" is a number, not a typo.
template <class T>
struct NumberRead {
  std::optional<T> value;
  bool out_of_range = false;
};

NumberRead<std::int64_t> read_int(const YAML::Node& n) {
  if (!is_plain_scalar(n)) return {};
  std::string s = n.Scalar();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty()) return {};
  std::int64_t v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range && ptr == end) return {std::nullopt, true};
  if (ec != std::errc() || ptr != end) return {};
  return {v};
}

NumberRead<double> read_number(const YAML::Node& n) {
  if (auto i = read_int(n).value) return {double(*i)};
  if (!is_plain_scalar(n)) return {};
  std::string s = n.Scalar();
  bool negative = false;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    negative = s[0] == '-';
    s.erase(0, 1);
  }
  if (s == ".inf" || s == ".Inf" || s == ".INF")
    return {negative ? -std::numeric_limits<double>::infinity()
                     : std::numeric_limits<double>::infinity()};
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return {std::numeric_limits<double>::quiet_NaN()};
  // Only digits, '.', exponent: from_chars alone would also take "inf" and "nan".
  if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos ||
      s.find_first_of("0123456789") == std::string::npos)
    return {};
  double v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range && ptr == end) return {std::nullopt, true};
  if (ec != std::errc() || ptr != end) return {};
  return {negative ? -v : v};
}

std::optional<std::int64_t> parse_int(const YAML::Node& n) { return read_int(n).value; }
std::optional<double> parse_number(const YAML::Node& n) { return read_number(n).value; }

/// Why `n` is not an integer / a number, for a parameter's error.
std::string not_an_integer(const YAML::Node& n) {
  if (read_int(n).out_of_range) return describe(n) + " is out of range for an integer (64 bits)";
  return "expected an integer, got " + describe(n);
}
std::string not_a_number(const YAML::Node& n) {
  if (read_number(n).out_of_range) return describe(n) + " is out of range for a number";
  return "expected a number, got " + describe(n);
}

std::optional<bool> parse_bool(const YAML::Node& n) {
  if (!is_plain_scalar(n)) return std::nullopt;
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

Converted convert_param(const YAML::Node& v, const ParamSpec& spec) {
  auto fail = [](std::string why) { return Converted{std::nullopt, std::move(why)}; };
  ParamValue value;
  switch (spec.type) {
    case ParamType::kBool:
      if (auto b = parse_bool(v))
        value = *b;
      else
        return fail("expected true or false, got " + describe(v));
      break;
    case ParamType::kInt:
      if (auto i = parse_int(v))
        value = *i;
      else
        return fail(not_an_integer(v));
      break;
    case ParamType::kDouble:
      if (auto d = parse_number(v))
        value = *d;
      else
        return fail(not_a_number(v));
      break;
    case ParamType::kString:
      if (v.IsScalar())
        value = v.Scalar();
      else
        return fail("expected a string, got " + describe(v));
      break;
    case ParamType::kEnum:
      if (v.IsScalar())
        value = v.Scalar();
      else
        return fail("expected one of " + spec.type_description() + ", got " + describe(v));
      break;
    case ParamType::kDoubleList:
    case ParamType::kIntList:
    case ParamType::kStringList: {
      const char* what = spec.type == ParamType::kDoubleList ? "numbers"
                         : spec.type == ParamType::kIntList  ? "integers"
                                                             : "strings";
      if (!v.IsSequence())
        return fail(std::string("expected a list of ") + what + ", got " + describe(v));
      std::vector<double> doubles;
      std::vector<std::int64_t> ints;
      std::vector<std::string> strings;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const YAML::Node e = v[i];
        const std::string at = "element " + std::to_string(i + 1) + ": ";
        if (spec.type == ParamType::kDoubleList) {
          if (auto d = parse_number(e))
            doubles.push_back(*d);
          else
            return fail(at + not_a_number(e));
        } else if (spec.type == ParamType::kIntList) {
          if (auto n = parse_int(e))
            ints.push_back(*n);
          else
            return fail(at + not_an_integer(e));
        } else {
          if (e.IsScalar())
            strings.push_back(e.Scalar());
          else
            return fail(at + "expected a string, got " + describe(e));
        }
      }
      if (spec.type == ParamType::kDoubleList)
        value = std::move(doubles);
      else if (spec.type == ParamType::kIntList)
        value = std::move(ints);
      else
        value = std::move(strings);
      break;
    }
  }
  if (std::string why = spec.check(value); !why.empty()) return fail(why);
  return Converted{std::move(value), {}};
}

}  // namespace dirtflow::graph_internal
