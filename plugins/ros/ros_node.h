// The `dirtflow ros` command (ros_node.cpp has the topics, services and parameters).
#pragma once

#include <dirtflow/plugin.h>

namespace dirtflow::ros_node {

/// `dirtflow ros [GRAPH]`, registered by the ros plugin library.
CommandSpec ros_command_spec();

}  // namespace dirtflow::ros_node
