# The README's example plugin. Built with the project (plugins/CMakeLists.txt adds this folder),
# or on its own against an installed dirtflow, the way a plugin of one's own is:
#   cmake -S plugins/example -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example        # -> build-example/libdirtflow_example.so
#   DIRTFLOW_PLUGIN_PATH=build-example <install prefix>/bin/dirtflow describe exposure_check
if(NOT TARGET dirtflow::core)
  cmake_minimum_required(VERSION 3.22)
  project(dirtflow_example_plugin LANGUAGES CXX)
  find_package(dirtflow 0.1 REQUIRED)
endif()
dirtflow_plugin(example SOURCES example_plugin.cpp)
