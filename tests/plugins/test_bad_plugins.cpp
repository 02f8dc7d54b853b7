// Deliberately broken plugin libraries for the loader's negative tests. One
// source file, compiled once per case with TEST_CASE_* defined.
#include <dirtflow/plugin.h>

namespace {
// Each case uses one of these; the others are unused in that build.
#pragma GCC diagnostic ignored "-Wunused-function"
void register_throws(dirtflow::Registry&) { throw std::runtime_error("cannot find my model file"); }

void register_duplicate(dirtflow::Registry& registry) {
  dirtflow::PluginSpec spec;
  spec.name = "test_work";  // already registered by libdirtflow_test_nodes.so
  spec.create_node = [](const dirtflow::NodeContext&) -> std::unique_ptr<dirtflow::Node> {
    return nullptr;
  };
  registry.add(std::move(spec));
}
void register_nothing(dirtflow::Registry&) {}
}  // namespace

#if defined(TEST_CASE_BAD_ABI)
extern "C" __attribute__((visibility("default"))) const DirtflowPluginDescriptor*
dirtflow_plugin_descriptor() {
  static const DirtflowPluginDescriptor d{dirtflow::kPluginAbiMajor + 1, 0, "test_bad_abi",
                                          "built against a future ABI", &register_nothing};
  return &d;
}
#elif defined(TEST_CASE_NEWER_MINOR)
extern "C" __attribute__((visibility("default"))) const DirtflowPluginDescriptor*
dirtflow_plugin_descriptor() {
  static const DirtflowPluginDescriptor d{dirtflow::kPluginAbiMajor, dirtflow::kPluginAbiMinor + 1,
                                          "test_newer_minor", "needs a newer engine",
                                          &register_nothing};
  return &d;
}
#elif defined(TEST_CASE_NO_ENTRY)
extern "C" __attribute__((visibility("default"))) int not_a_dirtflow_plugin() { return 42; }
#elif defined(TEST_CASE_DATA_ENTRY)
// The entry point's name on a data object: calling it would jump into data.
extern "C" __attribute__((visibility("default"))) const char dirtflow_plugin_descriptor[] = "data";
#elif defined(TEST_CASE_THROWING_REGISTER)
DIRTFLOW_PLUGIN("test_throwing_register", "register throws", register_throws)
#elif defined(TEST_CASE_DUPLICATE_PLUGIN)
DIRTFLOW_PLUGIN("test_duplicate_plugin", "registers a name that exists", register_duplicate)
#elif defined(TEST_CASE_SAME_LIBRARY_NAME)
DIRTFLOW_PLUGIN("test_nodes", "same library name as the real test_nodes", register_nothing)
#else
#error "define one TEST_CASE_*"
#endif
