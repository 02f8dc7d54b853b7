# Plugin library `io`: the sources for recorded data (sequence_folder, ros_bag), the
# input list `dirt_database_index`, and the sinks (map_writer, detections_writer).
dirtflow_plugin(io SOURCES io_plugin.cpp io_sources.cpp io_sinks.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_io dirtflow::stage_dirt_map dirtflow::stage_mosaic)
