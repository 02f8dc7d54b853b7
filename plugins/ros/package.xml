<?xml version="1.0"?>
<!-- Makes plugins/ros a ROS package for roslaunch and rosrun (ROS_PACKAGE_PATH=plugins/ros);
     it is built by the project's CMake, not by catkin. -->
<package format="2">
  <name>dirtflow</name>
  <version>0.1.0</version>
  <description>dirtflow's live dirt detection node: clouds and tf in, dirt map, markers and services out.</description>
  <maintainer email="dirtflow@example.org">dirtflow</maintainer>
  <license>BSD-3-Clause</license>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
</package>
