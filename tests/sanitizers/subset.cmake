# The test programs built and run under AddressSanitizer + UBSan in CI (label `sanitize`,
# scripts/sanitize.sh asan): the code that reads what a user or a file hands it — the engine
# (graph files, plugin loading, the runner, the command line, stats), the input and output
# readers and writers, and the fuzz corpus replays. The whole suite passes under the preset too
# (ctest --preset asan-ubsan after a full build) but doubles CI's time.
set(DIRTFLOW_SANITIZE_SUBSET
  params_test plugin_loader_test runner_test graph_test cli_test stats_test
  io_bag_test io_labels_test io_outputs_test io_sequence_test)
