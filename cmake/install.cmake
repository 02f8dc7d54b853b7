# `cmake --install build --prefix P`: the engine, its headers, the `dirtflow` command, the plugins
# and a CMake package, so that a plugin of one's own builds out of tree with
#   find_package(dirtflow REQUIRED)
#   dirtflow_plugin(my_plugin SOURCES my_plugin.cpp)
# (plugins/example/CMakeLists.txt; tests/install checks it end to end).
include(CMakePackageConfigHelpers)

# The installed programs find the core library relative to themselves, so a prefix can move.
file(RELATIVE_PATH bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(dirtflow PROPERTIES INSTALL_RPATH "$ORIGIN/${bin_to_lib}")

install(TARGETS dirtflow_core dirtflow_types dirtflow_thirdparty dirtflow
  EXPORT dirtflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/dirtflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dirtflowTargets NAMESPACE dirtflow:: DESTINATION ${DIRTFLOW_INSTALL_CMAKE_DIR})

# The plugins (plugins/CMakeLists.txt lists them in DIRTFLOW_PLUGINS), less the README's
# example: it is the template for plugins built out of tree, and an installed copy would clash
# by name with one built from it.
get_property(installed_plugins GLOBAL PROPERTY DIRTFLOW_PLUGINS)
list(REMOVE_ITEM installed_plugins dirtflow_plugin_example)
file(RELATIVE_PATH plugin_to_lib /${DIRTFLOW_INSTALL_PLUGIN_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(${installed_plugins} PROPERTIES INSTALL_RPATH "$ORIGIN/${plugin_to_lib}")
install(TARGETS ${installed_plugins} LIBRARY DESTINATION ${DIRTFLOW_INSTALL_PLUGIN_DIR})

configure_package_config_file(cmake/dirtflowConfig.cmake.in
  ${PROJECT_BINARY_DIR}/dirtflowConfig.cmake
  INSTALL_DESTINATION ${DIRTFLOW_INSTALL_CMAKE_DIR}
  PATH_VARS DIRTFLOW_INSTALL_PLUGIN_DIR)
# 0.x: a minor release may change the plugin ABI, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dirtflowConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dirtflowConfig.cmake
              ${PROJECT_BINARY_DIR}/dirtflowConfigVersion.cmake
              cmake/dirtflowPlugin.cmake
        DESTINATION ${DIRTFLOW_INSTALL_CMAKE_DIR})

install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dirtflow/graphs FILES_MATCHING PATTERN "*.yaml")
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
