# Fuzz targets of the input readers: tests/fuzz/<target>_fuzzer.cpp, one libFuzzer entry point
# each, with a committed seed corpus in corpus/<target>/ and a libFuzzer dictionary in
# dict/<target>.dict.
#
# Normal build (any compiler): fuzz_replay_<target>, the target linked with fuzz_replay_main.cpp,
# replays its corpus as a plain test (label unit), so every crasher ever found stays fixed.
# DIRTFLOW_FUZZ=ON (clang, the `fuzz` preset): fuzz_<target>, linked with libFuzzer, and a test
# labelled `fuzz` per target that searches for DIRTFLOW_FUZZ_SECONDS on one core, writing what it
# finds to tests/fuzz/crashes/ (git-ignored). scripts/fuzz.sh configures, builds and runs them.
set(dirtflow_fuzz_targets graph_loader labels_xml tum_lists config_yaml ros_bag database_index)
set(dirtflow_fuzz_libs_graph_loader dirtflow::core)
set(dirtflow_fuzz_libs_labels_xml dirtflow::stage_io)
set(dirtflow_fuzz_libs_tum_lists dirtflow::stage_io)
set(dirtflow_fuzz_libs_config_yaml dirtflow::stage_io)
set(dirtflow_fuzz_libs_ros_bag dirtflow::stage_io)
set(dirtflow_fuzz_libs_database_index dirtflow::stage_io)

set(DIRTFLOW_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs in the `fuzz` tests")
# Inputs up to 1 MiB: far larger than any seed, far below the readers' own limits.
set(dirtflow_fuzz_max_len 1048576)
set(dirtflow_fuzz_crashes ${PROJECT_SOURCE_DIR}/tests/fuzz/crashes)

foreach(target ${dirtflow_fuzz_targets})
  if(NOT TARGET ${dirtflow_fuzz_libs_${target}})
    continue()  # its library is left out of this build (DIRTFLOW_STAGES)
  endif()
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  if(DIRTFLOW_FUZZ)
    set(exe fuzz_${target})
    add_executable(${exe} ${target}_fuzzer.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    # New inputs go to the build tree's corpus (libFuzzer writes into the first folder);
    # the committed seeds are only read.
    set(work_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
    file(MAKE_DIRECTORY ${work_corpus} ${dirtflow_fuzz_crashes})
    add_test(NAME fuzz.${target}
      COMMAND ${exe} -max_total_time=${DIRTFLOW_FUZZ_SECONDS} -max_len=${dirtflow_fuzz_max_len}
              -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
              -dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${target}.dict
              -artifact_prefix=${dirtflow_fuzz_crashes}/${target}-
              ${work_corpus} ${corpus})
    math(EXPR timeout "${DIRTFLOW_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT ${timeout}
      ENVIRONMENT "UBSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/ubsan.supp:print_stacktrace=1")
  else()
    set(exe fuzz_replay_${target})
    add_executable(${exe} ${target}_fuzzer.cpp fuzz_replay_main.cpp)
    add_test(NAME fuzz_replay.${target} COMMAND ${exe} ${corpus})
    set_tests_properties(fuzz_replay.${target} PROPERTIES LABELS "unit;sanitize" TIMEOUT 120
      ENVIRONMENT "DIRTFLOW_LOG_LEVEL=warn")
    if(TARGET dirtflow_sanitize_targets)  # tests/sanitizers: built under ASan + UBSan in CI
      add_dependencies(dirtflow_sanitize_targets ${exe})
    endif()
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${exe} PRIVATE ${dirtflow_fuzz_libs_${target}})
endforeach()

if(DIRTFLOW_FUZZ)
  add_custom_target(dirtflow_fuzzers)
  foreach(target ${dirtflow_fuzz_targets})
    if(TARGET fuzz_${target})
      add_dependencies(dirtflow_fuzzers fuzz_${target})
    endif()
  endforeach()
elseif(TARGET dirtflow::stage_io)
  # Seed bags for corpus/ros_bag, written with the project's BagWriter (not built by default).
  add_executable(fuzz_make_bag_seeds EXCLUDE_FROM_ALL make_bag_seeds.cpp)
  target_link_libraries(fuzz_make_bag_seeds PRIVATE dirtflow::stage_io)
endif()
