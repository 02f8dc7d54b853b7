// Plugin library `ros`: the live ROS 1 source `ros_topic` and the `dirtflow ros` command that
// runs a graph as a ROS node. The only library of the project that links ROS.
#include <dirtflow/plugin.h>

#include "ros_node.h"
#include "ros_topic_source.h"

namespace dirtflow::ros_node {
namespace {

void register_plugins(Registry& registry) {
  registry.add(ros_topic_source_spec());
  registry.add_command(ros_command_spec());
}

}  // namespace
}  // namespace dirtflow::ros_node

DIRTFLOW_PLUGIN("ros", "Live ROS 1 input and the dirtflow ros node",
                dirtflow::ros_node::register_plugins)
