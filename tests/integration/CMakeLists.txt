# Plugin-level tests: the real plugin libraries loaded from the build's plugin folder,
# real graphs run with GraphRunner and the `dirtflow` executable.

# Every plugin the graphs/ipa2013*.yaml graphs name (plus io, which the tests exercise).
set(dirtflow_ipa2013_plugins
  dirtflow_plugin_io dirtflow_plugin_synth dirtflow_plugin_segmentation dirtflow_plugin_warp
  dirtflow_plugin_saliency dirtflow_plugin_normalise dirtflow_plugin_hough_mask
  dirtflow_plugin_threshold dirtflow_plugin_dirt_map dirtflow_plugin_mosaic)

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
  add_dependencies(io_plugins_test dirtflow)
endif()
