# Installs the build into a fresh prefix, builds plugins/example against it with
# find_package(dirtflow), and checks that the installed `dirtflow` loads that library (not a
# copy from the build tree) and runs it in a graph. Run by CTest (tests/install/CMakeLists.txt).
cmake_minimum_required(VERSION 3.22)
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "${var} is not set")
  endif()
endforeach()

set(prefix ${WORK_DIR}/prefix)
set(example_build ${WORK_DIR}/example)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# Runs a command; fails the test with its output unless it exits with `expected`.
function(run expected out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT code STREQUAL "${expected}")
    message(FATAL_ERROR "exit ${code} (expected ${expected}) from: ${ARGN}\n${out}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

function(expect_contains text needle)
  string(FIND "${text}" "${needle}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected '${needle}' in:\n${text}")
  endif()
endfunction()

# 1. Install.
run(0 out ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(file bin/dirtflow include/dirtflow/plugin.h lib/dirtflow/plugins/libdirtflow_synth.so)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "not installed: ${prefix}/${file}")
  endif()
endforeach()
file(GLOB_RECURSE config ${prefix}/*/dirtflowConfig.cmake)
file(GLOB_RECURSE config_version ${prefix}/*/dirtflowConfigVersion.cmake)
file(GLOB_RECURSE targets ${prefix}/*/dirtflowTargets.cmake)
if(NOT config OR NOT config_version OR NOT targets)
  message(FATAL_ERROR "the CMake package is incomplete: '${config}' '${config_version}' '${targets}'")
endif()
if(EXISTS ${prefix}/lib/dirtflow/plugins/libdirtflow_example.so)
  message(FATAL_ERROR "the example plugin was installed; it would clash with one built from it")
endif()

# 2. The example, out of tree, against the installed package only.
run(0 out ${CMAKE_COMMAND} -S ${SOURCE_DIR}/plugins/example -B ${example_build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(0 out ${CMAKE_COMMAND} --build ${example_build})
set(library ${example_build}/libdirtflow_example.so)
if(NOT EXISTS ${library})
  message(FATAL_ERROR "the example build made no ${library}")
endif()

# 3. The installed dirtflow loads it from there...
set(dirtflow ${CMAKE_COMMAND} -E env DIRTFLOW_PLUGIN_PATH=${example_build} ${prefix}/bin/dirtflow)
run(0 out ${dirtflow} describe exposure_check)
expect_contains("${out}" "exposure_check (stage)")
expect_contains("${out}" "from ${library}")
expect_contains("${out}" "smallest mean green value")

# ...validates a graph with it and runs it: a floor never reaches a mean green of 255, so the
# node skips all 3 frames, with its reason.
file(WRITE ${WORK_DIR}/exposure.yaml [=[
name: exposure
source:
  plugin: synthetic_scene          # installed with dirtflow
  params: {frame_count: 3}
nodes:
  - name: exposure                 # the plugin built out of tree
    plugin: exposure_check
    params: {min_mean: 255}
]=])
run(0 out ${dirtflow} validate ${WORK_DIR}/exposure.yaml)
expect_contains("${out}" "ok (graph 'exposure', source synthetic_scene, 1 nodes)")
run(0 out ${dirtflow} run ${WORK_DIR}/exposure.yaml --quiet --out ${WORK_DIR}/out
    --stats ${WORK_DIR}/stats.json)
file(READ ${WORK_DIR}/stats.json stats)
string(JSON frames_in GET "${stats}" frames in)
string(JSON skipped GET "${stats}" frames skipped)
string(JSON node GET "${stats}" nodes 0 name)
string(JSON node_skipped GET "${stats}" nodes 0 skipped)
if(NOT frames_in EQUAL 3 OR NOT skipped EQUAL 3 OR NOT node STREQUAL "exposure" OR NOT node_skipped EQUAL 3)
  message(FATAL_ERROR "expected node 'exposure' to skip all 3 frames:\n${stats}")
endif()
string(JSON reasons GET "${stats}" skip_reasons)
expect_contains("${reasons}" "exposure: too dark: mean ")
message(STATUS "installed, built plugins/example against it, loaded and ran it")
