include(GoogleTest)
include(${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/subset.cmake)

# dirtflow_gtest(<target> SOURCES ... LIBS ... [LABELS ...])
function(dirtflow_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(target IN_LIST DIRTFLOW_SANITIZE_SUBSET)
    list(APPEND ARG_LABELS sanitize)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_LIST ${target}_cases
    PROPERTIES ENVIRONMENT "DIRTFLOW_LOG_LEVEL=warn")
  # The labels are set after discovery, on the list of discovered cases: a list value passed in
  # PROPERTIES is split again on its way into the generated set_tests_properties call, so only
  # its first label would survive (`unit sanitize` became LABELS unit plus a property named
  # `sanitize`). CTest includes this file after the discovery script (TEST_INCLUDE_FILES order).
  set(labels_script ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${labels_script}
    "if(NOT \"\${${target}_cases}\" STREQUAL \"\")\n"
    "  set_tests_properties(\${${target}_cases} PROPERTIES LABELS \"${ARG_LABELS}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_script})
endfunction()


# Stage tests by convention: tests/stages/<stage>[_<what>]_test.cpp links dirtflow_stage_<stage>.
file(GLOB stage_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stages/*_test.cpp)
foreach(src ${stage_tests})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_test$" "" stage_stem ${stem})
  dirtflow_stage_for_stem(${stage_stem} stage_lib)
  if(NOT stage_lib)
    continue()
  endif()
  dirtflow_gtest(${stem} SOURCES ${src} LIBS ${stage_lib})
  target_compile_definitions(${stem} PRIVATE DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

add_subdirectory(plugins)  # test plugin libraries, used by the engine tests
add_subdirectory(install)  # `cmake --install` and a plugin built against the installed package
add_subdirectory(core)
add_subdirectory(docs)     # the READMEs' parameter tables against the plugins' declarations
add_subdirectory(format)   # the C++ files against .clang-format (scripts/format.sh --check)

# The ROS 1 node over a real roscore (only when the ROS plugin is built).
add_subdirectory(ros)

# Plugin-level integration tests (real plugins, real graphs).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# Sanitizer build targets and the ThreadSanitizer-only tests.
add_subdirectory(sanitizers)
