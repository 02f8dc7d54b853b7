// Finds and opens plugin libraries (dlopen) and registers their node types.
#pragma once

#include <dirtflow/plugin.h>

#include <filesystem>
#include <string>
#include <vector>

namespace dirtflow {

class PluginLoader {
 public:
  explicit PluginLoader(Registry& registry) : registry_(registry) {}

  /// Opens one library (RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE), checks its entry
  /// point and ABI version, and registers its node types. Throws PluginError with
  /// a message naming the file on: dlopen failure, missing entry point, ABI
  /// mismatch (both versions), duplicate library or node-type name, an exception
  /// from the register function.
  void load_library(const std::filesystem::path& file);

  /// Loads every `libdirtflow_*.so` in `dir` (sorted). A library that fails is
  /// recorded in errors(), logged as a warning (the file and why, dlerror() included) and
  /// skipped, so one broken plugin does not hide the rest.
  void load_directory(const std::filesystem::path& dir);

  /// Loads the default search path: the build's plugin folder (next to the
  /// executable: ../plugins), then each entry of DIRTFLOW_PLUGIN_PATH (':'-separated).
  void load_default_path();

  /// Errors recorded by load_directory (one line per failed library).
  const std::vector<std::string>& errors() const { return errors_; }
  /// Libraries loaded so far (library name -> file).
  const std::vector<std::pair<std::string, std::filesystem::path>>& libraries() const {
    return libraries_;
  }
  Registry& registry() { return registry_; }

  /// Folders of the default search path, in order.
  static std::vector<std::filesystem::path> default_search_path();

 private:
  void record_error(std::string error);

  Registry& registry_;
  std::vector<std::string> errors_;
  std::vector<std::pair<std::string, std::filesystem::path>> libraries_;
  std::vector<std::filesystem::path> loaded_files_;
};

}  // namespace dirtflow
