cmake_minimum_required(VERSION 3.22)
project(dirtflow VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # -O2 -g: fast enough to benchmark, symbols for perf/callgrind.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DIRTFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DIRTFLOW_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
# glibc malloc grows its arenas under the pipeline's pattern (frames allocated on
# one worker, freed on another): +12 MB over 9000 frames in the soak benchmark,
# none with oneTBB's scalable allocator, which this option links into the
# programs that run graphs (dirtflow, pipeline_benchmark). Throughput is the same
# within the noise (interleaved runs: 2398 vs 2418 ms, 2958 vs 3033 ms per 240
# frames, glibc vs scalable); see README "Performance".
option(DIRTFLOW_SCALABLE_MALLOC "Replace malloc with oneTBB's scalable allocator in dirtflow" ON)
# Fuzz targets of the input readers linked with libFuzzer (clang only; the `fuzz` preset,
# scripts/fuzz.sh). Without it the same targets replay their corpus as plain tests.
option(DIRTFLOW_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)

# Every binary lands in build/bin, every plugin in build/plugins: the engine
# finds its plugins relative to its own executable, so a build tree runs as is.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(DIRTFLOW_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/plugins)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# -DDIRTFLOW_WERROR=ON makes a new warning fail the build instead of scrolling by. CI turns it on
# (.ci/run sets DIRTFLOW_WERROR=ON for scripts/setup.sh); a local build keeps warnings as warnings.
option(DIRTFLOW_WERROR "Treat compiler warnings as errors" OFF)
if(DIRTFLOW_WERROR)
  add_compile_options(-Werror)
endif()

# ---------------------------------------------------------------------------
# Dependencies (all from Debian 12 packages; see README "Set-up")
# ---------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# The OpenCV modules dirtflow's headers and libraries use; dirtflowConfig.cmake asks for the same.
set(DIRTFLOW_OPENCV_COMPONENTS core imgproc imgcodecs calib3d ml)
find_package(OpenCV REQUIRED COMPONENTS ${DIRTFLOW_OPENCV_COMPONENTS})
# The scalable allocator's libraries only when it is linked (a sanitizer build uses a oneTBB
# built without them: scripts/sanitize.sh).
set(dirtflow_tbb_components tbb)
if(DIRTFLOW_SCALABLE_MALLOC)
  list(APPEND dirtflow_tbb_components tbbmalloc tbbmalloc_proxy)
endif()
find_package(TBB REQUIRED COMPONENTS ${dirtflow_tbb_components})
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# PCL's config drags in VTK, whose config asks for MPI_C in a C++-only project.
# dirtflow needs no visualisation, so keep VTK out.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL REQUIRED COMPONENTS common sample_consensus segmentation filters)

include(cmake/dirtflow.cmake)
include(cmake/ros1.cmake)

# Installed layout (`cmake --install build --prefix P`): P/bin/dirtflow, the core library in
# P/<libdir>, headers in P/include/dirtflow, the plugins where the loader looks beside bin/
# (core/src/plugin_loader.cpp gets this path), the CMake package in P/<libdir>/cmake/dirtflow.
include(GNUInstallDirs)
set(DIRTFLOW_INSTALL_PLUGIN_DIR lib/dirtflow/plugins)
set(DIRTFLOW_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dirtflow)

# ---------------------------------------------------------------------------
# Layers: core (engine) <- stages (algorithms) <- plugins (adapters)
# ---------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(stages)
add_subdirectory(plugins)

include(cmake/install.cmake)

if(DIRTFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DIRTFLOW_BUILD_TESTS OR DIRTFLOW_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(DIRTFLOW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
