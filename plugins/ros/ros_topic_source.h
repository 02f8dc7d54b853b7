// The `ros_topic` source plugin (ros_topic_source.cpp has the details).
#pragma once

#include <dirtflow/plugin.h>

#include "ros_link.h"

namespace dirtflow::ros_node {

/// The declaration of the ros_topic source, registered by the ros plugin library.
PluginSpec ros_topic_source_spec();

}  // namespace dirtflow::ros_node
