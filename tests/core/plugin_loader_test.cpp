// The plugin loader's refusals, each asserted on its message, and a dynamic_cast
// across the library boundary.
#include "test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dirtflow {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::test_plugin;

std::string load_error(PluginLoader& loader, const std::filesystem::path& file) {
  try {
    loader.load_library(file);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

TEST(PluginLoader, LoadsAPluginAndItsNodeTypes) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_library(test_plugin("test_nodes"));
  ASSERT_NE(registry.find("test_work"), nullptr);
  EXPECT_EQ(registry.find("test_counter")->kind, PluginKind::kSource);
  EXPECT_TRUE(registry.find("test_order")->stateful);
  EXPECT_THAT(registry.find("test_work")->library, HasSubstr("libdirtflow_test_nodes.so"));
  ASSERT_EQ(loader.libraries().size(), 1u);
  EXPECT_EQ(loader.libraries()[0].first, "test_nodes");
  // Loading the same file twice is a no-op, not a duplicate.
  EXPECT_NO_THROW(loader.load_library(test_plugin("test_nodes")));
}

TEST(PluginLoader, RefusesAMissingFile) {
  Registry registry;
  PluginLoader loader(registry);
  EXPECT_THAT(
      load_error(loader, "/nonexistent/libdirtflow_x.so"),
      AllOf(HasSubstr("/nonexistent/libdirtflow_x.so"), HasSubstr("no such plugin library")));
}

TEST(PluginLoader, RefusesALibraryWithoutEntryPoint) {
  Registry registry;
  PluginLoader loader(registry);
  const auto file = test_plugin("test_no_entry");
  EXPECT_THAT(load_error(loader, file),
              AllOf(HasSubstr(file.string()), HasSubstr("not a dirtflow plugin"),
                    HasSubstr("dirtflow_plugin_descriptor")));
}

TEST(PluginLoader, RefusesAnEntryPointThatIsNotAFunction) {
  // It segfaulted the loader: the symbol was called although it names data.
  Registry registry;
  PluginLoader loader(registry);
  const auto file = test_plugin("test_data_entry");
  EXPECT_THAT(load_error(loader, file),
              AllOf(HasSubstr(file.string()), HasSubstr("is not a function")));
}

TEST(PluginLoader, RefusesAnotherAbiMajorVersionNamingBoth) {
  Registry registry;
  PluginLoader loader(registry);
  const auto file = test_plugin("test_bad_abi");
  const std::string theirs = std::to_string(kPluginAbiMajor + 1) + ".0";
  const std::string ours = std::to_string(kPluginAbiMajor) + "." + std::to_string(kPluginAbiMinor);
  EXPECT_THAT(load_error(loader, file),
              AllOf(HasSubstr(file.string()), HasSubstr("ABI version " + theirs),
                    HasSubstr("ABI version " + ours)));
}

TEST(PluginLoader, RefusesANewerMinorVersion) {
  Registry registry;
  PluginLoader loader(registry);
  EXPECT_THAT(load_error(loader, test_plugin("test_newer_minor")), HasSubstr("is incompatible"));
}

TEST(PluginLoader, RefusesAThrowingRegisterFunctionAndRollsBack) {
  Registry registry;
  PluginLoader loader(registry);
  EXPECT_THAT(load_error(loader, test_plugin("test_throwing_register")),
              AllOf(HasSubstr("test_throwing_register"), HasSubstr("failed to register"),
                    HasSubstr("cannot find my model file")));
  EXPECT_EQ(registry.size(), 0u);
}

TEST(PluginLoader, RefusesADuplicatePluginNameNamingBothLibraries) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_library(test_plugin("test_nodes"));
  const std::size_t before = registry.size();
  EXPECT_THAT(load_error(loader, test_plugin("test_duplicate_plugin")),
              AllOf(HasSubstr("duplicate plugin name 'test_work'"),
                    HasSubstr("libdirtflow_test_duplicate_plugin.so"),
                    HasSubstr("libdirtflow_test_nodes.so")));
  EXPECT_EQ(registry.size(), before);
}

TEST(PluginLoader, RefusesADuplicateLibraryName) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_library(test_plugin("test_nodes"));
  EXPECT_THAT(load_error(loader, test_plugin("test_same_library_name")),
              AllOf(HasSubstr("duplicate plugin library name 'test_nodes'"),
                    HasSubstr("libdirtflow_test_nodes.so")));
}

TEST(PluginLoader, DirectoryScanRecordsBrokenLibrariesAndLoadsTheRest) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_directory(DIRTFLOW_TEST_PLUGIN_DIR);
  EXPECT_NE(registry.find("test_work"), nullptr);
  EXPECT_TRUE(loader.errors().empty());
  // The broken folder: bad_abi, newer_minor, no_entry, data_entry and throwing_register are
  // refused; duplicate_plugin and same_library_name clash with test_nodes.
  loader.load_directory(std::filesystem::path(DIRTFLOW_TEST_PLUGIN_DIR) / "broken");
  EXPECT_EQ(loader.errors().size(), 7u);
  for (const auto& e : loader.errors()) EXPECT_THAT(e, HasSubstr("/broken/libdirtflow_test_"));
  EXPECT_NE(registry.find("test_work"), nullptr);  // still the good one
}

TEST(PluginLoader, MissingDirectoryIsRecorded) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_directory("/nonexistent/plugins");
  ASSERT_EQ(loader.errors().size(), 1u);
  EXPECT_THAT(loader.errors()[0], HasSubstr("plugin folder does not exist"));
}

TEST(PluginLoader, TypeinfoIsSharedAcrossTheBoundary) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_library(test_plugin("test_nodes"));
  RunContext run;
  Params params = Params::defaults(registry.find("test_dual")->params);
  NodeContext ctx{"dual", params, nullptr, run};
  std::unique_ptr<Source> source = registry.find("test_dual")->create_source(ctx);
  // A cross-cast needs the plugin's class and core's Node to share typeinfo.
  EXPECT_NE(dynamic_cast<Node*>(source.get()), nullptr);
}

TEST(Registry, RefusesMalformedSpecs) {
  Registry registry;
  PluginSpec bad_name;
  bad_name.name = "BadName";
  bad_name.create_node = [](const NodeContext&) -> std::unique_ptr<Node> { return nullptr; };
  EXPECT_THROW(registry.add(bad_name), PluginError);

  PluginSpec no_factory;
  no_factory.name = "no_factory";
  EXPECT_THROW(registry.add(no_factory), PluginError);

  PluginSpec bad_default;
  bad_default.name = "bad_default";
  bad_default.create_node = bad_name.create_node;
  bad_default.params = {ParamSpec::real("x", 2.0).range(0, 1)};
  try {
    registry.add(bad_default);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("default of parameter 'x': 2 is above the maximum 1"));
  }
}

}  // namespace
}  // namespace dirtflow
