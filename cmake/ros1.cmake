# ROS 1 (Debian 12's packages: libroscpp-dev, libtf2-ros-dev, the message packages). Their
# CMake configs need catkin, so the libraries are found by name and linked directly. The ROS
# plugin (plugins/ros: the ros_topic source and `dirtflow ros`) is built when they are all
# found; DIRTFLOW_ROS=OFF leaves it out, and nothing else in the project needs ROS.
set(DIRTFLOW_ROS_LIBRARY_NAMES
  roscpp rosconsole roscpp_serialization rostime xmlrpcpp cpp_common tf2_ros tf2
  message_filters cv_bridge boost_system boost_thread)
set(dirtflow_ros_found TRUE)
set(DIRTFLOW_ROS_LIBRARIES "")
foreach(lib ${DIRTFLOW_ROS_LIBRARY_NAMES})
  find_library(DIRTFLOW_ROS_LIB_${lib} ${lib})
  if(DIRTFLOW_ROS_LIB_${lib})
    list(APPEND DIRTFLOW_ROS_LIBRARIES ${DIRTFLOW_ROS_LIB_${lib}})
  else()
    set(dirtflow_ros_found FALSE)
  endif()
endforeach()
foreach(header ros/ros.h tf2_ros/buffer.h nav_msgs/OccupancyGrid.h visualization_msgs/MarkerArray.h
        std_srvs/Trigger.h diagnostic_msgs/DiagnosticArray.h nav_msgs/GetMap.h)
  string(MAKE_C_IDENTIFIER ${header} header_var)
  find_path(DIRTFLOW_ROS_HEADER_${header_var} ${header})
  if(NOT DIRTFLOW_ROS_HEADER_${header_var})
    set(dirtflow_ros_found FALSE)
  endif()
endforeach()
find_program(DIRTFLOW_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(DIRTFLOW_GEOMETRY_MSGS_DIR Point.msg PATHS /usr/share/geometry_msgs/msg NO_DEFAULT_PATH)
find_program(DIRTFLOW_ROSCORE roscore)
find_program(DIRTFLOW_ROSBAG rosbag)
if(NOT DIRTFLOW_GENCPP OR NOT DIRTFLOW_GEOMETRY_MSGS_DIR)
  set(dirtflow_ros_found FALSE)
endif()
option(DIRTFLOW_ROS "Build the ROS 1 node (plugins/ros)" ${dirtflow_ros_found})
if(DIRTFLOW_ROS AND NOT dirtflow_ros_found)
  message(FATAL_ERROR "DIRTFLOW_ROS is ON but ROS 1 is incomplete: install the packages scripts/setup.sh lists")
endif()
message(STATUS "ROS 1 node: ${DIRTFLOW_ROS}")
