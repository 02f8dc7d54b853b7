// Registration functions of the io plugin library (one per translation unit).
#pragma once

#include <dirtflow/plugin.h>

namespace dirtflow::plugins::io {

/// Sources `sequence_folder`, `ros_bag` and the input list `dirt_database_index`.
void register_sources(Registry& registry);
/// Sinks `map_writer` and `detections_writer`.
void register_sinks(Registry& registry);

}  // namespace dirtflow::plugins::io
