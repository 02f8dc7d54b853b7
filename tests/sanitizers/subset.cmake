# The test programs built and run under AddressSanitizer + UBSan in CI (label `sanitize`,
# scripts/sanitize.sh asan, after the normal suite in .ci/run): the code that reads what a file
# or a plugin library hands the engine — the graph loader, plugin loading, the runner, the input
# readers (sequence folders and lists, bags, labels) — and the fuzz corpus replays.
# Left out to keep CI under its 30 minutes (an ASan build is not cached between clean clones):
# params_test, stats_test, cli_test (which also needs the dirtflow program built with ASan) and
# io_outputs_test; they pass under the preset too (add them here, or `ctest --preset asan-ubsan`
# after a full build runs the whole fast suite).
set(DIRTFLOW_SANITIZE_SUBSET
  plugin_loader_test runner_test graph_test
  io_bag_test io_labels_test io_sequence_test)
