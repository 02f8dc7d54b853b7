# `cmake --install` into a temporary prefix, the README's example plugin built out of tree
# against the installed package, and the installed `dirtflow` loading and running it.
add_test(NAME install_example_plugin
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_example_plugin
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_example_plugin_test.cmake)
set_tests_properties(install_example_plugin PROPERTIES LABELS integration TIMEOUT 600)
