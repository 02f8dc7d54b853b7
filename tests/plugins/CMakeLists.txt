# Plugins used only by the engine tests. They go to build/test_plugins, not
# build/plugins, so that `dirtflow plugins` never sees them.
set(DIRTFLOW_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/test_plugins CACHE INTERNAL "")

# Broken ones go to a folder of their own, so a scan of the good folder is clean.
function(dirtflow_test_plugin name dir source)
  add_library(${name} MODULE ${source})
  set_target_properties(${name} PROPERTIES
    OUTPUT_NAME dirtflow_${name}
    LIBRARY_OUTPUT_DIRECTORY ${dir}
    CXX_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE dirtflow::core)
  target_compile_definitions(${name} PRIVATE ${ARGN})
endfunction()

dirtflow_test_plugin(test_nodes ${DIRTFLOW_TEST_PLUGIN_DIR} test_nodes_plugin.cpp)
dirtflow_test_plugin(test_bad_abi ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_BAD_ABI)
dirtflow_test_plugin(test_newer_minor ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_NEWER_MINOR)
dirtflow_test_plugin(test_no_entry ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_NO_ENTRY)
dirtflow_test_plugin(test_data_entry ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_DATA_ENTRY)
dirtflow_test_plugin(test_throwing_register ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_THROWING_REGISTER)
dirtflow_test_plugin(test_duplicate_plugin ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_DUPLICATE_PLUGIN)
dirtflow_test_plugin(test_same_library_name ${DIRTFLOW_TEST_PLUGIN_DIR}/broken test_bad_plugins.cpp TEST_CASE_SAME_LIBRARY_NAME)
add_custom_target(dirtflow_test_plugins DEPENDS test_nodes test_bad_abi test_newer_minor
  test_no_entry test_data_entry test_throwing_register test_duplicate_plugin test_same_library_name)
