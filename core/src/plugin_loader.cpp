#include <dirtflow/plugin_loader.h>

#include <dirtflow/log.h>

#include <spdlog/spdlog.h>

#include <dlfcn.h>
#include <link.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace dirtflow {

namespace fs = std::filesystem;

namespace {

std::string version_string(std::uint32_t major, std::uint32_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

fs::path executable_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

void PluginLoader::load_library(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  const fs::path& key = ec ? file : canonical;
  if (std::find(loaded_files_.begin(), loaded_files_.end(), key) != loaded_files_.end()) return;

  const std::string where = file.string();
  if (!fs::exists(file)) throw PluginError(where + ": no such plugin library");

  // RTLD_NOW: unresolved symbols fail here, not in the middle of a run.
  // RTLD_LOCAL: plugins do not see each other's symbols.
  // RTLD_NODELETE: never unmapped, so objects and thread-locals created by the
  // plugin stay valid until the process exits.
  dlerror();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) {
    const char* err = dlerror();
    throw PluginError(where + ": cannot open plugin library: " + (err ? err : "unknown error"));
  }
  using EntryPoint = const DirtflowPluginDescriptor* (*)();
  void* symbol = dlsym(handle, DIRTFLOW_PLUGIN_ENTRY_POINT);
  if (!symbol) {
    throw PluginError(where + ": not a dirtflow plugin: it exports no '" +
                      std::string(DIRTFLOW_PLUGIN_ENTRY_POINT) +
                      "' (define it with DIRTFLOW_PLUGIN(...))");
  }
  // The ELF symbol must be a function: a data object of that name would be jumped into.
  Dl_info info{};
  void* symbol_entry = nullptr;
  if (dladdr1(symbol, &info, &symbol_entry, RTLD_DL_SYMENT) != 0 && symbol_entry &&
      ELF64_ST_TYPE(static_cast<const ElfW(Sym)*>(symbol_entry)->st_info) != STT_FUNC) {
    throw PluginError(where + ": '" + std::string(DIRTFLOW_PLUGIN_ENTRY_POINT) +
                      "' is not a function (define it with DIRTFLOW_PLUGIN(...))");
  }
  auto entry = reinterpret_cast<EntryPoint>(symbol);
  const DirtflowPluginDescriptor* d = nullptr;
  try {
    d = entry();
  } catch (const std::exception& e) {
    throw PluginError(where + ": entry point threw: " + e.what());
  } catch (...) {
    throw PluginError(where + ": entry point threw an unknown exception");
  }
  if (!d) throw PluginError(where + ": entry point returned no descriptor");
  if (d->abi_major != kPluginAbiMajor || d->abi_minor > kPluginAbiMinor) {
    throw PluginError(where + ": plugin ABI version " + version_string(d->abi_major, d->abi_minor) +
                      " is incompatible with this dirtflow's ABI version " +
                      version_string(kPluginAbiMajor, kPluginAbiMinor) + " (rebuild the plugin)");
  }
  const std::string name = d->name ? d->name : "";
  if (name.empty() || !d->register_plugins)
    throw PluginError(where + ": descriptor has no name or no register function");
  for (const auto& [other, other_file] : libraries_) {
    if (other == name) {
      throw PluginError(where + ": duplicate plugin library name '" + name +
                        "', already loaded from " + other_file.string());
    }
  }

  const std::size_t before = registry_.size();
  registry_.set_current_library(where);
  try {
    d->register_plugins(registry_);
  } catch (const std::exception& e) {
    registry_.truncate(before);
    registry_.set_current_library({});
    throw PluginError(where + ": plugin library '" + name + "' failed to register: " + e.what());
  } catch (...) {
    registry_.truncate(before);
    registry_.set_current_library({});
    throw PluginError(where + ": plugin library '" + name +
                      "' failed to register (unknown exception)");
  }
  registry_.set_current_library({});
  libraries_.emplace_back(name, file);
  loaded_files_.push_back(key);
}

void PluginLoader::record_error(std::string error) {
  // Said at once, wherever the folder came from (the default path, --plugin-path, a graph's
  // plugin_path): a plugin that is not there is otherwise only noticed as an unknown name.
  engine_logger()->warn("plugin not loaded: {}", error);
  errors_.push_back(std::move(error));
}

void PluginLoader::load_directory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    record_error(dir.string() + ": plugin folder does not exist");
    return;
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string fname = entry.path().filename().string();
    if (entry.is_regular_file() && fname.rfind("libdirtflow_", 0) == 0 &&
        entry.path().extension() == ".so")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    try {
      load_library(file);
    } catch (const PluginError& e) {
      record_error(e.what());
    }
  }
}

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> dirs;
  const fs::path exe = executable_dir();
  if (!exe.empty()) {
    std::error_code ec;
    const fs::path build_plugins = exe.parent_path() / "plugins";
    if (fs::is_directory(build_plugins, ec)) dirs.push_back(build_plugins);
    const fs::path installed = exe.parent_path() / DIRTFLOW_INSTALL_PLUGIN_DIR;
    if (fs::is_directory(installed, ec)) dirs.push_back(installed);
  }
  if (const char* env = std::getenv("DIRTFLOW_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) dirs.emplace_back(item);
  }
  return dirs;
}

void PluginLoader::load_default_path() {
  for (const auto& dir : default_search_path()) load_directory(dir);
}

}  // namespace dirtflow
