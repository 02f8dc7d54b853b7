<!-- The dirt detection node on a robot or a recording (README "Running on a robot (ROS 1)"):
       export ROS_PACKAGE_PATH=$PWD/plugins/ros:$ROS_PACKAGE_PATH
       roslaunch dirtflow dirtflow.launch [graph:=...] [rviz:=false]
     and play a recording beside it: rosbag play scene.bag -->
<launch>
  <arg name="graph" default="$(find dirtflow)/../../graphs/default.yaml"/>
  <arg name="cloud_topic" default="/cam3d/rgb/points"/>
  <arg name="map_frame" default="map"/>
  <!-- a nav_msgs/OccupancyGrid to align the dirt map with (e.g. /map); empty: grow freely -->
  <arg name="map_topic" default=""/>
  <!-- a map_server YAML whose occupied cells are never reported; empty: none -->
  <arg name="exclusion_mask" default=""/>
  <arg name="threads" default="2"/>
  <arg name="rviz" default="true"/>

  <node pkg="dirtflow" type="dirtflow_ros" name="dirtflow" args="$(arg graph)" output="screen" required="true">
    <param name="cloud_topic" value="$(arg cloud_topic)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="tf_timeout" value="0.1"/>
    <param name="receive_queue" value="4"/>
    <param name="waiting_frames" value="32"/>
    <param name="processing_nice" value="10"/>
    <!-- true: mlockall, memory filled in when mapped (needs root or ulimit -l unlimited);
         false: about half the resident memory, a few clouds may be lost at the start -->
    <param name="lock_memory" value="true"/>
    <param name="map_topic" value="$(arg map_topic)"/>
    <param name="exclusion_mask" value="$(arg exclusion_mask)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="map_rate" value="1.0"/>
    <param name="publish_birdseye" value="true"/>
    <param name="out" value="$(env HOME)/.ros/dirtflow"/>
    <!-- graph overrides, node.param=value, like the set option of dirtflow run -->
    <rosparam param="set">["threshold.dirt_threshold=0.15"]</rosparam>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find dirtflow)/rviz/dirtflow.rviz"/>
</launch>
