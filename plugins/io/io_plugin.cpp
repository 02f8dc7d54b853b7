// Plugin library `io`: reads recorded RGB-D data (TUM sequence folders, ROS 1 bags,
// the 2012 database index) and writes the results robotics tools load (map_server
// maps, the 2012 .map grids, a map picture, JSON Lines detections). Adapters over
// stages/io, stages/dirt_map and stages/mosaic.
#include "io_plugins.h"

namespace dirtflow::plugins::io {
namespace {

void register_plugins(Registry& registry) {
  register_sources(registry);
  register_sinks(registry);
}

}  // namespace
}  // namespace dirtflow::plugins::io

DIRTFLOW_PLUGIN("io", "Recorded inputs (sequence folders, bags, database index) and result writers",
                dirtflow::plugins::io::register_plugins)
