# The ROS node end to end over a real roscore (ros_node_test.sh); only with the ROS plugin.
if(NOT TARGET dirtflow_plugin_ros)
  return()
endif()
if(NOT DIRTFLOW_ROSCORE OR NOT DIRTFLOW_ROSBAG)
  message(FATAL_ERROR "the ROS node test needs roscore and rosbag (Debian: ros-core, python3-rosbag)")
endif()

add_executable(make_scene_bag make_scene_bag.cpp)
target_link_libraries(make_scene_bag PRIVATE dirtflow::stage_io dirtflow::stage_synth)

add_executable(ros_node_client_test ros_node_client_test.cpp)
set_target_properties(ros_node_client_test PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(ros_node_client_test PRIVATE dirtflow_ros_msgs ${DIRTFLOW_ROS_LIBRARIES}
  dirtflow_thirdparty yaml-cpp GTest::gtest)

add_test(NAME ros_node_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros_node_test.sh $<TARGET_FILE:dirtflow>
          $<TARGET_FILE:make_scene_bag> $<TARGET_FILE:ros_node_client_test> ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: the latency and drop counts it asserts need the machine's cores to itself.
set_tests_properties(ros_node_test PROPERTIES LABELS integration TIMEOUT 240 RUN_SERIAL ON)
add_dependencies(ros_node_client_test make_scene_bag dirtflow dirtflow_plugin_ros)
