// Logging: spdlog, one named logger per node. The level comes from
// `--log-level` or DIRTFLOW_LOG_LEVEL (trace, debug, info, warn, error, off).
#pragma once

#include <memory>
#include <string>

namespace spdlog {
class logger;
}

namespace dirtflow {

/// Sets the global level ("info", "warn", ...); returns false on an unknown name.
bool set_log_level(const std::string& level);
/// Applies DIRTFLOW_LOG_LEVEL if set (called by the command line at start).
void init_logging_from_env();
/// The logger of a node (created on first use; all write to stderr).
std::shared_ptr<spdlog::logger> node_logger(const std::string& name);
/// The engine's own logger ("dirtflow").
std::shared_ptr<spdlog::logger> engine_logger();

}  // namespace dirtflow
