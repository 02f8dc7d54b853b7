// Small helpers shared by the plugin adapters.
#pragma once

#include <dirtflow/param_table.h>
#include <dirtflow/plugin.h>

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dirtflow::plugins {

/// One workspace per worker thread: a stateless node is called from several
/// threads at once, and each call needs its own scratch buffers.
template <class Workspace>
class PerThread {
 public:
  Workspace& local() { return workspaces_.local(); }

 private:
  oneapi::tbb::enumerable_thread_specific<Workspace> workspaces_;
};

/// Drops a workspace's reference to a buffer that a result still shares. The
/// result travels on with its frame while this thread reuses its workspace for
/// the next frame: without this, the next frame would overwrite it in place
/// (cv::Mat::create reuses a buffer of the right size whoever else holds it).
inline void release_if_shared(cv::Mat& buffer) {
  if (buffer.u && buffer.u->refcount > 1) buffer.release();
}
template <class... Mats>
void release_if_shared(Mats&... buffers) {
  (release_if_shared(static_cast<cv::Mat&>(buffers)), ...);
}

/// Parses an enum parameter with the stage's own parser; the schema has already
/// checked the choice, so a failure here is a bug in the plugin.
template <class Parser>
auto parse_enum(const Params& params, const std::string& name, Parser parser) {
  auto value = parser(params.get_string(name));
  if (!value) throw std::logic_error("parameter '" + name + "': unparsable choice");
  return *value;
}

/// A PluginSpec::check from the function that maps a node's parameters onto a
/// stage's Params struct: the stage's own validate() then runs when the graph is
/// validated (file:line:col), not only when the node starts.
template <class ToStageParams>
std::function<std::string(const Params&)> check_with(ToStageParams to_stage_params) {
  return [to_stage_params](const Params& p) -> std::string {
    try {
      return to_stage_params(p).validate();
    } catch (const std::exception& e) {
      return e.what();
    }
  };
}

/// Throws std::invalid_argument with `message` when a stage's validate() says no.
inline void require_valid(const std::string& validation_error, const std::string& node) {
  if (!validation_error.empty())
    throw std::invalid_argument("node '" + node + "': " + validation_error);
}

}  // namespace dirtflow::plugins
