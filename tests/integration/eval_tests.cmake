# `dirtflow eval` end to end (plugins/eval): a small set in the default label, a larger one
# under the `eval` label (ctest -L eval).
if(TARGET dirtflow_plugin_eval)
  foreach(variant eval_e2e_test eval_e2e_large_test)
    if(variant STREQUAL eval_e2e_test)
      set(eval_label unit)
    else()
      set(eval_label eval)
    endif()
    dirtflow_gtest(${variant} SOURCES eval_test.cpp
      LIBS nlohmann_json::nlohmann_json dirtflow_thirdparty LABELS ${eval_label})
    target_compile_definitions(${variant} PRIVATE
      DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
    if(variant STREQUAL eval_e2e_large_test)
      target_compile_definitions(${variant} PRIVATE DIRTFLOW_EVAL_LARGE)
    endif()
    add_dependencies(${variant} dirtflow dirtflow_plugin_eval ${dirtflow_ipa2013_plugins})
  endforeach()
endif()

# multi_threshold_map maps exactly what dirt_threshold + dirt_map map (default label).
if(TARGET dirtflow_plugin_eval)
  dirtflow_gtest(eval_multi_map_test SOURCES eval_multi_map_test.cpp
    LIBS dirtflow::core dirtflow_plugin_common dirtflow::stage_dirt_map dirtflow::stage_io)
  target_compile_definitions(eval_multi_map_test PRIVATE
    DIRTFLOW_PLUGIN_DIR="${DIRTFLOW_PLUGIN_OUTPUT_DIR}" DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
  add_dependencies(eval_multi_map_test dirtflow dirtflow_plugin_eval ${dirtflow_ipa2013_plugins})
endif()

# `dirtflow eval --shard K/N` + `eval merge` equal one run byte for byte; --sweep variants; the
# merge's refusals (default label: about 40 s on two cores).
if(TARGET dirtflow_plugin_eval)
  dirtflow_gtest(eval_shard_e2e_test SOURCES eval_shard_test.cpp
    LIBS nlohmann_json::nlohmann_json dirtflow_thirdparty)
  target_compile_definitions(eval_shard_e2e_test PRIVATE
    DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
  add_dependencies(eval_shard_e2e_test dirtflow dirtflow_plugin_eval ${dirtflow_ipa2013_plugins})
endif()

# scripts/eval_slurm.sh on a real single-node Slurm that the test starts and stops (about 30 s).
# Label `slurm`, in the default suite (scripts/setup.sh installs slurm-wlm and munge, CI runs
# it); skipped (exit 77) where they are not installed or the test does not run as root, except
# under CI=true, where that fails. Its own waits end well inside TIMEOUT; if CTest kills it
# anyway, its watcher stops the local Slurm.
if(TARGET dirtflow_plugin_eval)
  add_test(NAME eval_slurm_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_slurm_test.sh $<TARGET_FILE:dirtflow> ${PROJECT_SOURCE_DIR})
  set_tests_properties(eval_slurm_test PROPERTIES
    LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 180 ENVIRONMENT "DIRTFLOW_LOG_LEVEL=warn")
endif()
