# The parameter tables of the READMEs are copies of the plugins' declarations
# (`dirtflow describe --markdown`): a README that differs fails, naming the file and the plugin.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(param_readmes "")
file(GLOB param_readmes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stages/*/README.md
     ${PROJECT_SOURCE_DIR}/plugins/*/README.md)
set(every_plugin --every-plugin)
if(NOT TARGET dirtflow_plugin_ros)
  # Without the ROS plugin its table cannot be generated, nor is it expected.
  list(FILTER param_readmes EXCLUDE REGEX "/plugins/ros/README.md$")
endif()

add_test(NAME readme_param_tables
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/param_tables.py check
          --dirtflow $<TARGET_FILE:dirtflow> ${every_plugin} ${param_readmes})
add_test(NAME readme_param_tables_wrong_table_fails
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/param_tables_test.sh ${Python3_EXECUTABLE}
          ${PROJECT_SOURCE_DIR}/scripts/param_tables.py $<TARGET_FILE:dirtflow>
          ${PROJECT_SOURCE_DIR}/stages/threshold/README.md)
set_tests_properties(readme_param_tables readme_param_tables_wrong_table_fails
  PROPERTIES LABELS unit ENVIRONMENT "DIRTFLOW_LOG_LEVEL=warn")
