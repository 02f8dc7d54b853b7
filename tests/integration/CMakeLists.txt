# Plugin-level tests: the real plugin libraries loaded from the build's plugin folder,
# real graphs run with GraphRunner and the `dirtflow` executable.

# Every plugin the graphs/ipa2013*.yaml graphs name (plus io and debug, which the tests exercise).
set(dirtflow_ipa2013_plugins
  dirtflow_plugin_io dirtflow_plugin_synth dirtflow_plugin_segmentation dirtflow_plugin_warp
  dirtflow_plugin_saliency dirtflow_plugin_normalise dirtflow_plugin_hough_mask
  dirtflow_plugin_threshold dirtflow_plugin_dirt_map dirtflow_plugin_mosaic dirtflow_plugin_debug
  dirtflow_plugin_floor_model)

if(TARGET dirtflow_plugin_io AND TARGET dirtflow_stage_synth)
  dirtflow_gtest(io_plugins_test SOURCES io_plugins_test.cpp
    LIBS dirtflow::core dirtflow_plugin_common dirtflow::stage_io dirtflow::stage_synth
         dirtflow::stage_dirt_map yaml-cpp nlohmann_json::nlohmann_json
    LABELS integration)
  target_compile_definitions(io_plugins_test PRIVATE
    DIRTFLOW_PLUGIN_DIR="${DIRTFLOW_PLUGIN_OUTPUT_DIR}"
    DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
  foreach(plugin ${dirtflow_ipa2013_plugins})
    if(TARGET ${plugin})
      add_dependencies(io_plugins_test ${plugin})
    endif()
  endforeach()
  if(TARGET dirtflow_plugin_eval)
    add_dependencies(io_plugins_test dirtflow_plugin_eval)  # `dirtflow eval` into a locked folder
  endif()
  add_dependencies(io_plugins_test dirtflow)
endif()


# The detection plugins on good and bad frames, parameter checks, every shipped
# graph validates; `dirtflow synth` writes scenes that read back.
if(TARGET dirtflow_stage_synth AND TARGET dirtflow_stage_io)
  dirtflow_gtest(pipeline_test SOURCES pipeline_test.cpp
    LIBS dirtflow::core dirtflow_plugin_common dirtflow::stage_synth dirtflow::stage_dirt_map
    LABELS integration)
  target_compile_definitions(pipeline_test PRIVATE
    DIRTFLOW_PLUGIN_DIR="${DIRTFLOW_PLUGIN_OUTPUT_DIR}" DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dirtflow_gtest(synth_command_test SOURCES synth_command_test.cpp
    LIBS dirtflow::stage_synth dirtflow::stage_io LABELS integration)
  target_compile_definitions(synth_command_test PRIVATE DIRTFLOW_EXE="$<TARGET_FILE:dirtflow>")
  foreach(t pipeline_test synth_command_test)
    foreach(plugin ${dirtflow_ipa2013_plugins})
      if(TARGET ${plugin})
        add_dependencies(${t} ${plugin})
      endif()
    endforeach()
    add_dependencies(${t} dirtflow)
  endforeach()
endif()


# Single plugin nodes on hand-made frames (tests/support/node_harness.h).
if(TARGET dirtflow_stage_normalise AND TARGET dirtflow_stage_threshold)
  dirtflow_gtest(node_harness_test SOURCES node_harness_test.cpp
    LIBS dirtflow::core dirtflow_plugin_common dirtflow::stage_normalise dirtflow::stage_saliency
         dirtflow::stage_threshold dirtflow::stage_warp yaml-cpp
    LABELS integration)
  target_compile_definitions(node_harness_test PRIVATE
    DIRTFLOW_PLUGIN_DIR="${DIRTFLOW_PLUGIN_OUTPUT_DIR}")
  foreach(plugin dirtflow_plugin_saliency dirtflow_plugin_normalise dirtflow_plugin_threshold
                 dirtflow_plugin_periodicity)
    add_dependencies(node_harness_test ${plugin})
  endforeach()
endif()

# `dirtflow eval` end to end (tests/integration/eval_tests.cmake, owned by the eval work).
include(${CMAKE_CURRENT_SOURCE_DIR}/eval_tests.cmake OPTIONAL)


# graphs/ipa2013.yaml's saliency + normalisation against the spec's arithmetic, recomputed
# independently in the test (the warp and segmentation stages make the bird's-eye frames).
if(TARGET dirtflow_stage_synth AND TARGET dirtflow_stage_normalise)
  dirtflow_gtest(ipa2013_parity_test SOURCES ipa2013_parity_test.cpp
    LIBS dirtflow::stage_synth dirtflow::stage_segmentation dirtflow::stage_warp
         dirtflow::stage_saliency dirtflow::stage_normalise yaml-cpp
    LABELS integration)
  target_compile_definitions(ipa2013_parity_test PRIVATE DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
