# Plugin library `ros`: the ros_topic source and the `dirtflow ros` command (cmake/ros1.cmake
# decides whether it is built). ROS 1 headers need C++17 (std::allocator<void>::rebind), so
# this library is built as C++17; the ROS packages' CMake configs need catkin, so their
# libraries are linked by name.
if(NOT DIRTFLOW_ROS)
  return()
endif()

# dirtflow_msgs/ValidateCleaningResult: the header generated from srv/ by Debian's gencpp.
set(dirtflow_msgs_dir ${PROJECT_BINARY_DIR}/generated/ros)
set(validate_srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/ValidateCleaningResult.srv)
add_custom_command(
  OUTPUT ${dirtflow_msgs_dir}/dirtflow_msgs/ValidateCleaningResult.h
  COMMAND /usr/bin/python3 ${DIRTFLOW_GENCPP} -p dirtflow_msgs -o ${dirtflow_msgs_dir}/dirtflow_msgs
          -e /usr/share/gencpp -I geometry_msgs:${DIRTFLOW_GEOMETRY_MSGS_DIR}
          -I std_msgs:/usr/share/std_msgs/msg ${validate_srv}
  DEPENDS ${validate_srv}
  COMMENT "gencpp: dirtflow_msgs/ValidateCleaningResult")
add_custom_target(dirtflow_msgs DEPENDS ${dirtflow_msgs_dir}/dirtflow_msgs/ValidateCleaningResult.h)
add_library(dirtflow_ros_msgs INTERFACE)
target_include_directories(dirtflow_ros_msgs SYSTEM INTERFACE ${dirtflow_msgs_dir})
add_dependencies(dirtflow_ros_msgs dirtflow_msgs)

dirtflow_plugin(ros
  SOURCES ros_plugin.cpp ros_link.cpp ros_topic_source.cpp ros_node.cpp ros_messages.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_io dirtflow::stage_dirt_map dirtflow_ros_msgs
       ${DIRTFLOW_ROS_LIBRARIES} yaml-cpp CLI11::CLI11)
set_target_properties(dirtflow_plugin_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
# The node tells the scalable allocator to keep freed large blocks (ros_node.cpp).
if(DIRTFLOW_SCALABLE_MALLOC)
  target_link_libraries(dirtflow_plugin_ros PRIVATE TBB::tbbmalloc)
  target_compile_definitions(dirtflow_plugin_ros PRIVATE DIRTFLOW_SCALABLE_MALLOC)
endif()
