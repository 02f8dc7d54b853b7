# Plain data types carried in frames and used by stages (header-only).
add_library(dirtflow_types INTERFACE)
target_include_directories(dirtflow_types INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dirtflow_types INTERFACE dirtflow_thirdparty)
set_target_properties(dirtflow_types PROPERTIES EXPORT_NAME types)

# Atomic file output (temporary file, flush, fsync, rename): used by the command line
# (--stats) and by the io stage's writers, so it sits below both (the stages do not link the
# engine). Static: it keeps no state to share between libraries.
add_library(dirtflow_atomic_file STATIC src/atomic_file.cpp)
target_include_directories(dirtflow_atomic_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The engine: frame packet, plugin ABI and loader, parameter schemas, graph
# loading and validation, the TBB runner, statistics, logging, the output folder's
# lock. A shared library, because every type that crosses the plugin boundary must
# live in one place.
set(core_sources
  src/params.cpp
  src/slot_map.cpp
  src/frame.cpp
  src/plugin.cpp
  src/plugin_loader.cpp
  src/log.cpp
  src/stats.cpp
  src/graph.cpp
  src/graph_values.cpp
  src/graph_keys.cpp
  src/graph_checks.cpp
  src/graph_edit.cpp
  src/output_lock.cpp
  src/runner.cpp
  src/frame_tee.cpp)
add_library(dirtflow_core SHARED ${core_sources})
add_library(dirtflow::core ALIAS dirtflow_core)
set_target_properties(dirtflow_core PROPERTIES OUTPUT_NAME dirtflow_core EXPORT_NAME core)
# The engine is built as C++20 (CMAKE_CXX_STANDARD), but its public headers need only C++17:
# a plugin built against it may be C++17, as the ROS plugin must be (ROS 1's message headers use
# std::allocator<void>::rebind, which C++20 removed).
target_compile_features(dirtflow_core PUBLIC cxx_std_17)
# The loader searches <prefix>/<this> beside bin/ for installed plugins.
set_source_files_properties(src/plugin_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS DIRTFLOW_INSTALL_PLUGIN_DIR="${DIRTFLOW_INSTALL_PLUGIN_DIR}")
target_link_libraries(dirtflow_core
  PUBLIC dirtflow_types spdlog::spdlog
  PRIVATE TBB::tbb yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads)

# The command line.
add_executable(dirtflow cli/main.cpp)
target_link_libraries(dirtflow PRIVATE dirtflow::core dirtflow_atomic_file CLI11::CLI11 spdlog::spdlog)
if(DIRTFLOW_SCALABLE_MALLOC)
  target_link_libraries(dirtflow PRIVATE TBB::tbbmalloc_proxy)
endif()
