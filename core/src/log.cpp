#include <dirtflow/log.h>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <mutex>

namespace dirtflow {

namespace {
std::mutex& logger_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

bool set_log_level(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  // from_str returns `off` for unknown names: accept "off" only when asked for.
  if (parsed == spdlog::level::off && level != "off") return false;
  spdlog::set_level(parsed);
  return true;
}

void init_logging_from_env() {
  spdlog::set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  if (const char* env = std::getenv("DIRTFLOW_LOG_LEVEL"))
    if (!set_log_level(env))
      spdlog::warn(
          "DIRTFLOW_LOG_LEVEL='{}' is not a log level (trace, debug, info, warn, error, "
          "off); keeping '{}'",
          env, spdlog::level::to_string_view(spdlog::get_level()));
}

std::shared_ptr<spdlog::logger> node_logger(const std::string& name) {
  // Programs that never call init_logging_from_env (tests, benchmarks, other
  // hosts of the engine) still honour DIRTFLOW_LOG_LEVEL.
  static std::once_flag env_once;
  std::call_once(env_once, init_logging_from_env);
  std::lock_guard lock(logger_mutex());
  if (auto existing = spdlog::get(name)) return existing;
  // All node loggers share one stderr sink so lines from threads do not interleave.
  static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(name, sink);
  logger->set_level(spdlog::get_level());
  spdlog::register_logger(logger);
  return logger;
}

std::shared_ptr<spdlog::logger> engine_logger() { return node_logger("dirtflow"); }

}  // namespace dirtflow
