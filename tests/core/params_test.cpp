#include <dirtflow/params.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dirtflow {
namespace {

using ::testing::HasSubstr;

TEST(ParamSpec, ChecksTypesRangesAndChoices) {
  const auto d = ParamSpec::real("inlier_distance", 0.05).range(0.001, 1.0).unit_of("m");
  EXPECT_EQ(d.check(0.5), "");
  EXPECT_EQ(d.check(std::int64_t(1)), "");  // integers are fine for doubles
  EXPECT_EQ(d.check(2.0), "2 is above the maximum 1");
  EXPECT_EQ(d.check(0.0), "0 is below the minimum 0.001");
  EXPECT_EQ(d.check(std::string("x")), "expected a number");
  EXPECT_EQ(d.type_description(), "double in [0.001, 1]");

  const auto i = ParamSpec::integer("iterations", 100).at_least(1);
  EXPECT_EQ(i.check(0.5), "expected an integer");
  EXPECT_EQ(i.check(std::int64_t(0)), "0 is below the minimum 1");

  const auto e = ParamSpec::enumeration("variant", "reference", {"reference", "paper"});
  EXPECT_EQ(e.check(std::string("paper")), "");
  EXPECT_EQ(e.check(std::string("papr")), "'papr' is not one of {reference, paper}");

  const auto l = ParamSpec::reals("origin", {0, 0}).size(2);
  EXPECT_EQ(l.check(std::vector<double>{1, 2}), "");
  EXPECT_EQ(l.check(std::vector<double>{1}), "expected 2 values, got 1");
}

TEST(Params, DefaultsAndTypedGetters) {
  const ParamSchema schema = {ParamSpec::real("a", 1.5), ParamSpec::boolean("b", true),
                              ParamSpec::required("c", ParamType::kString)};
  Params p = Params::defaults(schema);
  EXPECT_DOUBLE_EQ(p.get_double("a"), 1.5);
  EXPECT_TRUE(p.get_bool("b"));
  EXPECT_FALSE(p.has("c"));
  EXPECT_THROW(p.get_string("c"), ParamError);
  EXPECT_THROW(p.get_int("a"), ParamError);
  p.set("a", std::int64_t(3));
  EXPECT_DOUBLE_EQ(p.get_double("a"), 3.0);
}

TEST(Params, FormatValueIsYamlLike) {
  EXPECT_EQ(format_value(0.05), "0.05");
  EXPECT_EQ(format_value(1.0), "1.0");
  EXPECT_EQ(format_value(true), "true");
  EXPECT_EQ(format_value(std::vector<double>{1, 2.5}), "[1.0, 2.5]");
  EXPECT_EQ(format_value(std::vector<std::string>{"a", "b"}), "[a, b]");
}

}  // namespace
}  // namespace dirtflow
