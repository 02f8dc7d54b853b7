# Targets that scripts/sanitize.sh builds in the sanitizer build folders (only those, not the
# whole project), and the tests that only a ThreadSanitizer build has.

# `asan`: the test programs of the sanitize subset (subset.cmake) and the fuzz replays.
add_custom_target(dirtflow_sanitize_targets)
foreach(t ${DIRTFLOW_SANITIZE_SUBSET})
  if(TARGET ${t})
    add_dependencies(dirtflow_sanitize_targets ${t})
  endif()
endforeach()

# (The fuzz replays add themselves: tests/fuzz is configured after this folder.)

# The label reaches the subset's gtest cases (set after discovery, see dirtflow_gtest).
add_test(NAME sanitize_label_reaches_gtest_cases
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/label_reaches_gtest_cases.sh ${CMAKE_CTEST_COMMAND}
          ${PROJECT_BINARY_DIR})
set_tests_properties(sanitize_label_reaches_gtest_cases PROPERTIES LABELS "unit;sanitize" TIMEOUT 120)

# `tsan`: the engine, the plugins graphs/ipa2013.yaml and graphs/default.yaml name, eval, and
# runner_test.
add_custom_target(dirtflow_tsan_targets)
add_dependencies(dirtflow_tsan_targets dirtflow runner_test)
foreach(plugin io synth segmentation warp saliency normalise hough_mask threshold dirt_map mosaic
               periodicity eval)
  if(TARGET dirtflow_plugin_${plugin})
    add_dependencies(dirtflow_tsan_targets dirtflow_plugin_${plugin})
  endif()
endforeach()

if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
  # TSan's runtime reads TSAN_OPTIONS; the instrumented libtbb must be the one loaded (OpenCV
  # links libtbb.so.12 too), hence LD_LIBRARY_PATH.
  get_target_property(dirtflow_tbb_library TBB::tbb IMPORTED_LOCATION_RELWITHDEBINFO)
  if(NOT dirtflow_tbb_library)
    get_target_property(dirtflow_tbb_library TBB::tbb IMPORTED_LOCATION_RELEASE)
  endif()
  get_filename_component(dirtflow_tbb_libdir "${dirtflow_tbb_library}" DIRECTORY)
  set(dirtflow_tsan_env
    "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp:second_deadlock_stack=1"
    "LD_LIBRARY_PATH=${dirtflow_tbb_libdir}"
    "DIRTFLOW_LOG_LEVEL=warn")
  # `dirtflow eval --jobs 2` of two graphs on synthetic scenes: two runners side by side, the
  # case that crashed. A TSan report makes dirtflow exit 66, which fails the test.
  add_test(NAME tsan_eval_jobs2
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_jobs2.sh $<TARGET_FILE:dirtflow> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/tsan_eval_jobs2)
  set_tests_properties(tsan_eval_jobs2 PROPERTIES LABELS tsan TIMEOUT 1500
    ENVIRONMENT "${dirtflow_tsan_env}")
  # runner_test under TSan (its gtest cases run in one process here, so runners overlap in
  # time as they do in eval).
  add_test(NAME tsan_runner_test COMMAND runner_test)
  set_tests_properties(tsan_runner_test PROPERTIES LABELS tsan TIMEOUT 900
    ENVIRONMENT "${dirtflow_tsan_env}")

  # The OpenCV and GDAL reports of the eval, made by OpenCV alone or with one header-only
  # dirtflow function (opencv_tsan_probe.cpp): each appears without tsan.supp, and tsan.supp
  # silences it.
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  add_executable(opencv_tsan_probe opencv_tsan_probe.cpp)
  target_link_libraries(opencv_tsan_probe PRIVATE opencv_core opencv_imgcodecs Threads::Threads)
  target_include_directories(opencv_tsan_probe PRIVATE ${PROJECT_SOURCE_DIR}/stages)
  add_dependencies(dirtflow_tsan_targets opencv_tsan_probe)
  function(dirtflow_tsan_probe probe report)
    add_test(NAME tsan_probe_${probe}_reports_without_suppressions
      COMMAND opencv_tsan_probe ${probe})
    set_tests_properties(tsan_probe_${probe}_reports_without_suppressions PROPERTIES LABELS tsan
      TIMEOUT 120 ENVIRONMENT "TSAN_OPTIONS=second_deadlock_stack=1;LD_LIBRARY_PATH=${dirtflow_tbb_libdir}"
      PASS_REGULAR_EXPRESSION "${report}")
    # A report makes the probe exit 66 (and prints "ThreadSanitizer"): passing means none is left.
    add_test(NAME tsan_probe_${probe}_suppressed COMMAND opencv_tsan_probe ${probe})
    set_tests_properties(tsan_probe_${probe}_suppressed PROPERTIES LABELS tsan TIMEOUT 120
      ENVIRONMENT "${dirtflow_tsan_env}" FAIL_REGULAR_EXPRESSION "ThreadSanitizer")
  endfunction()
  dirtflow_tsan_probe(codecs "lock-order-inversion.*in CPLAcquireMutex")
  dirtflow_tsan_probe(lazy-matop "data race.*#0 cv::Mat::operator=\\(cv::MatExpr const&\\)")
  dirtflow_tsan_probe(shared-buffer "data race.*dirtflow::stages::reuse_or_create")
  dirtflow_tsan_probe(two-encoders "data race.*libopencv_imgcodecs")
endif()
