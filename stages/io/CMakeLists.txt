# Stage io: real inputs (TUM sequence folders, ROS 1 bags, database indexes, label files)
# and outputs (map_server maps, .map text grids, JSON Lines detections, sequence folders).

# ROS 1 message headers (Debian's libsensor-msgs-dev, libtf2-msgs-dev) use
# std::allocator<void>::rebind, removed in C++20, so the one TU that includes ROS
# headers is built as C++17 in its own object library. No ROS header reaches a
# public header of this stage. The packages' CMake configs need catkin, so the
# libraries are linked by name and the header folders of pluginlib/class_loader
# (which rosbag/bag.h includes) are named here.
add_library(dirtflow_io_ros OBJECT ros_bag.cpp)
set_target_properties(dirtflow_io_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(dirtflow_io_ros PRIVATE ${PROJECT_SOURCE_DIR}/stages)
target_include_directories(dirtflow_io_ros SYSTEM PRIVATE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils /usr/include/rcutils
  /usr/include/ament_index_cpp)
target_link_libraries(dirtflow_io_ros PRIVATE dirtflow_types dirtflow_thirdparty)

dirtflow_stage(io
  SOURCES
    atomic_file.cpp
    bag_file.cpp
    config_files.cpp
    labels.cpp
    sequence_folder.cpp
    database_index.cpp
    map_writers.cpp
    detections_writer.cpp
    rgbd_reader.cpp
  DEPS
    dirtflow::stage_common
    dirtflow_atomic_file
    yaml-cpp
    tinyxml2
    nlohmann_json::nlohmann_json
    rosbag_storage roscpp_serialization rostime cpp_common console_bridge tf2 boost_filesystem
    bz2 roslz4)
target_link_libraries(dirtflow_stage_io PRIVATE dirtflow_io_ros)
