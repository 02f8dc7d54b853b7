# Engine tests. Test plugin libraries are built into DIRTFLOW_TEST_PLUGIN_DIR.
function(dirtflow_engine_test name)
  dirtflow_gtest(${name} SOURCES ${name}.cpp ${ARGN} LIBS dirtflow::core)
  target_compile_definitions(${name} PRIVATE DIRTFLOW_TEST_PLUGIN_DIR="${DIRTFLOW_TEST_PLUGIN_DIR}")
  add_dependencies(${name} dirtflow_test_plugins)
endfunction()

dirtflow_engine_test(params_test)
dirtflow_engine_test(plugin_loader_test)
dirtflow_engine_test(runner_test)
target_link_libraries(runner_test PRIVATE TBB::tbb)

# Graph loading and validation (test plugins registered in-process, no dlopen).
dirtflow_gtest(graph_test SOURCES graph_test.cpp LIBS dirtflow::core)

# The command line as a process.
dirtflow_engine_test(cli_test)
target_compile_definitions(cli_test PRIVATE DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
add_dependencies(cli_test dirtflow)
dirtflow_engine_test(stats_test)
# One source read once for several runs side by side (core/include/dirtflow/frame_tee.h).
dirtflow_gtest(frame_tee_test SOURCES frame_tee_test.cpp LIBS dirtflow::core)
