// `dirtflow`: the engine's command line.
//
//   dirtflow run GRAPH [--input PATH] [--out DIR] [--set node.param=value]...
//   dirtflow validate GRAPH [--set ...]
//   dirtflow plugins
//   dirtflow describe PLUGIN
//   dirtflow describe --markdown [PLUGIN]   (the parameter tables of the READMEs)
//   dirtflow <plugin command> ...      (synth, eval: added by plugins)
//
// Exit codes: 0 success, 1 runtime failure, 2 usage or configuration error.
#include <dirtflow/atomic_file.h>
#include <dirtflow/graph.h>
#include <dirtflow/graph_edit.h>
#include <dirtflow/log.h>
#include <dirtflow/output_lock.h>
#include <dirtflow/param_table.h>
#include <dirtflow/plugin_loader.h>
#include <dirtflow/runner.h>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <thread>

namespace {

using namespace dirtflow;
namespace fs = std::filesystem;

constexpr int kOk = 0;
constexpr int kRuntimeFailure = 1;
constexpr int kUsageError = 2;

// Most pixels an image file may declare before OpenCV decodes it (OPENCV_IO_MAX_IMAGE_PIXELS):
// camera frames and floor textures are a few megapixels, and a header claiming 30000x30000
// would otherwise be allocated (2.7 GB) before the data turns out to be missing. OpenCV's own
// default is 2^30 pixels.
constexpr const char* kMaxImagePixels = "100000000";

// ---- signals: stop taking frames, finish those in flight, write outputs ----
// A second signal while that goes on (a slow writer, a stuck input) means "now": the process
// exits at once with 128 + signal, writing nothing more. Only async-signal-safe calls here:
// lock-free atomics, write(2) and _Exit.
std::atomic<bool>* g_stop_flag = nullptr;
std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) {
  if (g_signal.exchange(sig) != 0) {
    static const char kMessage[] = "\ndirtflow: second signal; exiting now, outputs not written\n";
    [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    std::_Exit(128 + sig);
  }
  if (g_stop_flag) g_stop_flag->store(true);
}

struct CommonOptions {
  std::vector<std::string> plugin_paths;
  std::string log_level;
};

void load_plugins(PluginLoader& loader, const CommonOptions& common) {
  loader.load_default_path();
  for (const auto& p : common.plugin_paths) loader.load_directory(p);  // logs what fails
}

std::vector<ParamOverride> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<ParamOverride> out;
  std::vector<Diagnostic> errors;
  for (const auto& s : sets) {
    try {
      out.push_back(parse_override(s));
    } catch (const ConfigError& e) {
      errors.insert(errors.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  if (!errors.empty()) throw ConfigError(errors);
  return out;
}

void print_config_error(const ConfigError& e) {
  for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
  std::cerr << e.diagnostics().size() << (e.diagnostics().size() == 1 ? " error" : " errors")
            << "\n";
}

// A progress line on a terminal (frames, fps, ETA), nothing when stderr is a
// file or pipe (logs, CI).
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}
  void update(const RunProgress& p) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(100) &&
        !(p.frames_total && p.frames_done == *p.frames_total))
      return;
    last_ = now;
    const double fps = p.elapsed_seconds > 0 ? double(p.frames_done) / p.elapsed_seconds : 0;
    char line[160];
    if (p.frames_total && *p.frames_total > 0) {
      const double left =
          fps > 0
              ? double(*p.frames_total - std::min<std::uint64_t>(p.frames_done, *p.frames_total)) /
                    fps
              : 0;
      std::snprintf(line, sizeof line, "\r%llu/%zu frames | %.1f frames/s | ETA %.0f s   ",
                    (unsigned long long)p.frames_done, *p.frames_total, fps, left);
    } else {
      std::snprintf(line, sizeof line, "\r%llu frames | %.1f frames/s   ",
                    (unsigned long long)p.frames_done, fps);
    }
    std::fputs(line, stderr);
    dirty_ = true;
  }
  void done() {
    if (dirty_) std::fputs("\n", stderr);
  }

 private:
  bool enabled_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_{};
};

GraphConfig load_for_cli(const std::string& graph_file, PluginLoader& loader,
                         const std::vector<std::string>& sets, const std::string& input) {
  const std::vector<ParamOverride> overrides = parse_overrides(sets);
  if (input.empty()) return load_graph_file(graph_file, loader, overrides);
  // `--set source.*` are for the reader --input picks, not for the graph's own source.
  GraphEdit edit(load_graph_file(graph_file, loader, without_source_overrides(overrides)),
                 loader.registry());
  edit.replace_source_for_input(input, overrides);
  return edit.finish();
}

// ---------------------------------------------------------------------------
struct RunCommand {
  std::string graph_file, input, out_dir, stats_file;
  std::vector<std::string> sets;
  int threads = 0, max_in_flight = 0;
  long long max_frames = 0;
  bool fail_fast = false, quiet = false;
};

// Runs one validated graph into `out`; returns the exit code.
int run_graph(const GraphConfig& graph, const RunCommand& cmd, const fs::path& out,
              const std::string& stats_file) {
  RunOptions options;
  options.threads = cmd.threads;
  options.max_in_flight = cmd.max_in_flight;
  options.fail_fast = cmd.fail_fast;
  options.output_dir = out;
  if (cmd.max_frames > 0) options.max_frames = std::uint64_t(cmd.max_frames);
  ProgressLine progress(!cmd.quiet && isatty(STDERR_FILENO));
  options.progress = [&](const RunProgress& p) { progress.update(p); };

  GraphRunner runner(graph, options);
  g_stop_flag = &runner.context().stop_requested;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunStats stats;
  try {
    stats = runner.run();
  } catch (const RunError& e) {
    progress.done();
    g_stop_flag = nullptr;
    std::cerr << "dirtflow: " << cmd.graph_file << ": " << e.what() << "\n";
    return kRuntimeFailure;
  }
  progress.done();
  g_stop_flag = nullptr;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  if (!cmd.quiet) std::cout << stats.table();
  if (!stats_file.empty()) {
    try {
      write_file_atomically(stats_file, stats.json());
    } catch (const OutputError& e) {
      std::cerr << "dirtflow: cannot write statistics: " << e.what() << "\n";
      return kRuntimeFailure;
    }
  }
  if (!cmd.quiet) std::cout << "outputs in " << out.string() << "\n";
  if (g_signal) {
    std::cerr << "dirtflow: interrupted by signal " << g_signal << " after " << stats.frames_in
              << " frames; outputs written\n";
    return 128 + g_signal;
  }
  for (const auto& e : stats.errors) std::cerr << "dirtflow: " << e << "\n";
  if (!stats.errors.empty() || stats.frames_failed > 0 || stats.aborted) return kRuntimeFailure;
  return kOk;
}

// `path` made absolute and normal, without a trailing separator, for comparing folders.
fs::path normal_folder(const fs::path& path) {
  fs::path p = fs::absolute(path).lexically_normal();
  return p.has_filename() ? p : p.parent_path();
}

// The statistics are written after the run: a --stats path that cannot be written would throw
// away a whole run's numbers, so it is checked before the first frame. Returns why it cannot be
// written, or "". Its folder may be the output folder, which the run itself creates.
std::string stats_location_problem(const fs::path& stats, const fs::path& out) {
  std::error_code ec;
  const fs::file_status target = fs::status(stats, ec);
  if (fs::is_directory(target)) return "is a folder";
  if (fs::exists(target) && !fs::is_regular_file(target))
    return "exists and is not a regular file (a device, FIFO or socket)";
  const fs::path folder = stats.has_parent_path() ? stats.parent_path() : fs::path(".");
  const fs::file_status folder_status = fs::status(folder, ec);
  if (!fs::exists(folder_status)) {
    if (normal_folder(folder) == normal_folder(out)) return "";
    return "the folder '" + folder.string() + "' does not exist";
  }
  if (!fs::is_directory(folder_status)) return "'" + folder.string() + "' is not a folder";
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    return "the folder '" + folder.string() + "' is not writable: " + std::strerror(errno);
  return "";
}

// Takes the lock of the output folder for the whole run (`lock` holds it); returns kOk, or the
// exit code after saying why not: another run writing there is a usage error.
int lock_output_folder(const fs::path& out, std::optional<OutputFolderLock>& lock) {
  try {
    lock.emplace(out);
    return kOk;
  } catch (const OutputFolderBusy& e) {
    std::cerr << "dirtflow: " << e.what() << "\n";
    return kUsageError;
  } catch (const std::exception& e) {
    std::cerr << "dirtflow: " << e.what() << "\n";
    return kRuntimeFailure;
  }
}

// The graph for one input list entry: its path read by the source that accepts it, the
// command line's `--set source.*` on top, then the entry's own source parameters that this
// source declares (an index names some for one reader only); validated as a graph file is.
GraphConfig graph_for_entry(const GraphConfig& base, const Registry& registry,
                            const InputEntry& entry, const std::vector<ParamOverride>& overrides) {
  GraphEdit edit(base, registry);
  edit.replace_source_for_input(entry.path, overrides);
  const SourceLocation where{"scene '" + entry.name + "' (" + entry.path.string() + ")", 0, 0};
  for (const auto& [name, text] : entry.source_params)
    if (find_param(edit.graph().source.spec->params, name))
      edit.set_param(kSourceNodeName, name, text, where);
  return edit.finish();
}

int cmd_run(const RunCommand& cmd, PluginLoader& loader) {
  const InputListSpec* list =
      cmd.input.empty() ? nullptr : loader.registry().input_list_for(cmd.input);
  if (!list) {
    GraphConfig graph;
    try {
      graph = load_for_cli(cmd.graph_file, loader, cmd.sets, cmd.input);
    } catch (const ConfigError& e) {
      print_config_error(e);
      return kUsageError;
    }
    const fs::path out = cmd.out_dir.empty() ? fs::path("out") / graph.name : fs::path(cmd.out_dir);
    if (!cmd.stats_file.empty()) {
      if (const std::string why = stats_location_problem(cmd.stats_file, out); !why.empty()) {
        std::cerr << "dirtflow: --stats '" << cmd.stats_file << "': " << why
                  << "; nothing was run\n";
        return kUsageError;
      }
    }
    std::optional<OutputFolderLock> lock;
    if (const int code = lock_output_folder(out, lock); code != kOk) return code;
    return run_graph(graph, cmd, out, cmd.stats_file);
  }

  // An input list (a database index): the graph once per entry, each into its
  // own folder; a broken entry is reported and the rest still run.
  std::vector<InputEntry> entries;
  try {
    entries = list->expand(cmd.input);
  } catch (const std::exception& e) {
    std::cerr << "dirtflow: " << e.what() << "\n";
    return kUsageError;
  }
  if (entries.empty()) {  // "0 of 0 scenes ran without error" would read as success
    std::cerr << "dirtflow: --input '" << cmd.input
              << "': the list names no scenes; nothing was run\n";
    return kUsageError;
  }
  GraphConfig base;
  try {
    base = load_graph_file(cmd.graph_file, loader,
                           without_source_overrides(parse_overrides(cmd.sets)));
  } catch (const ConfigError& e) {
    print_config_error(e);
    return kUsageError;
  }
  const fs::path out_root =
      cmd.out_dir.empty() ? fs::path("out") / base.name : fs::path(cmd.out_dir);
  std::optional<OutputFolderLock> lock;
  if (const int code = lock_output_folder(out_root, lock); code != kOk) return code;
  int failed = 0;
  // Each scene writes into its own folder directly inside --out: a name that is not a plain
  // folder name ("..", "a/b") would write elsewhere, and two scenes of one name would overwrite
  // each other, so the second of a name gets "-2", the third "-3", and so on.
  std::map<std::string, int> folder_uses;
  for (const auto& entry : entries) {
    if (g_signal) break;
    const std::string& name = entry.name;
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
      std::cerr << "dirtflow: scene '" << name << "' (" << entry.path.string()
                << "): not a folder name inside --out; skipped\n";
      ++failed;
      continue;
    }
    const int use = ++folder_uses[name];
    const std::string folder = use == 1 ? name : name + "-" + std::to_string(use);
    if (use > 1)
      std::cerr << "dirtflow: scene " << name << " appears " << use << " times; this one ("
                << entry.path.string() << ") writes to " << (out_root / folder).string() << "\n";
    std::cerr << "dirtflow: scene " << entry.name << " (" << entry.path.string() << ")\n";
    GraphConfig graph;
    try {
      graph = graph_for_entry(base, loader.registry(), entry, parse_overrides(cmd.sets));
    } catch (const ConfigError& e) {
      print_config_error(e);
      ++failed;
      continue;
    } catch (const std::exception& e) {
      std::cerr << "dirtflow: scene " << entry.name << ": " << e.what() << "\n";
      ++failed;
      continue;
    }
    const std::string stats =
        cmd.stats_file.empty() ? "" : (out_root / folder / "stats.json").string();
    if (run_graph(graph, cmd, out_root / folder, stats) != kOk) ++failed;
  }
  std::cerr << "dirtflow: " << entries.size() - failed << " of " << entries.size()
            << " scenes ran without error\n";
  if (g_signal) return 128 + g_signal;
  return failed ? kRuntimeFailure : kOk;
}

int cmd_validate(const std::string& graph_file, const std::vector<std::string>& sets,
                 const std::string& input, PluginLoader& loader) {
  try {
    const GraphConfig graph = load_for_cli(graph_file, loader, sets, input);
    std::cout << graph_file << ": ok (graph '" << graph.name << "', source " << graph.source.plugin
              << ", " << graph.nodes.size() << " nodes)\n";
    return kOk;
  } catch (const ConfigError& e) {
    print_config_error(e);
    return kUsageError;
  }
}

int cmd_plugins(PluginLoader& loader) {
  std::cout << "plugin libraries:\n";
  for (const auto& [name, file] : loader.libraries())
    std::cout << "  " << name << "  " << file.string() << "\n";
  std::cout << "\nplugins:\n";
  for (const PluginSpec* s : loader.registry().all()) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-30s %-7s %s%s\n", s->name.c_str(), to_string(s->kind),
                  s->description.c_str(), s->stateful ? " [stateful]" : "");
    std::cout << line;
  }
  if (!loader.registry().commands().empty()) {
    std::cout << "\ncommands:\n";
    for (const CommandSpec* c : loader.registry().commands())
      std::cout << "  " << c->name << "  " << c->summary << "\n";
  }
  if (!loader.errors().empty()) {
    std::cout << "\nnot loaded:\n";
    for (const auto& e : loader.errors()) std::cout << "  " << e << "\n";
  }
  return kOk;
}

// A plugin's parameter table between the markers that scripts/param_tables.sh finds in the
// READMEs; every plugin's when `name` is empty.
int cmd_describe_markdown(const std::string& name, PluginLoader& loader) {
  std::vector<const PluginSpec*> specs;
  if (name.empty()) {
    specs = loader.registry().all();
  } else if (const PluginSpec* s = loader.registry().find(name)) {
    specs.push_back(s);
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (i) std::cout << "\n";
    std::cout << "<!-- params:" << specs[i]->name << " begin -->\n"
              << markdown_table(specs[i]->params) << "<!-- params:" << specs[i]->name
              << " end -->\n";
  }
  return kOk;
}

int cmd_describe(const std::string& name, bool markdown, PluginLoader& loader) {
  const PluginSpec* s = name.empty() ? nullptr : loader.registry().find(name);
  if (markdown && (name.empty() || s)) return cmd_describe_markdown(name, loader);
  if (name.empty()) {
    std::cerr << "dirtflow describe: name a plugin (or give --markdown for every plugin's "
                 "parameter table)\n";
    return kUsageError;
  }
  if (!s) {
    std::cerr << "dirtflow: unknown plugin '" << name << "'";
    const std::string guess = did_you_mean(name, loader.registry().names());
    if (!guess.empty()) std::cerr << " (did you mean '" << guess << "'?)";
    std::cerr << "; available:";
    for (const auto& n : loader.registry().names()) std::cerr << " " << n;
    std::cerr << "\n";
    return kUsageError;
  }
  std::cout << s->name << " (" << to_string(s->kind) << (s->stateful ? ", stateful" : "") << ")\n  "
            << s->description << "\n  from " << s->library << "\n\nparameters:\n";
  for (const auto& p : s->params) {
    std::cout << "  " << p.name << ": " << p.type_description();
    if (!p.unit.empty()) std::cout << " [" << p.unit << "]";
    std::cout << ", default " << (p.default_value ? format_value(*p.default_value) : "(required)")
              << "\n";
    if (!p.description.empty()) std::cout << "      " << p.description << "\n";
  }
  if (s->params.empty()) std::cout << "  (none)\n";
  const SlotContract c = s->contract_for(Params::defaults(s->params));
  std::cout << "\nslots read:\n";
  for (const auto& r : c.reads) std::cout << "  " << r.name << " (" << r.type << ")\n";
  if (c.reads.empty()) std::cout << "  (none)\n";
  std::cout << "slots written:\n";
  for (const auto& w : c.writes) std::cout << "  " << w.name << " (" << w.type << ")\n";
  if (c.writes.empty()) std::cout << "  (none)\n";
  // Run-scoped values, only where a plugin has them: most have none.
  const std::pair<const char*, const std::vector<SlotUse>*> run_values[] = {
      {"run values needed from the start", &c.scene_reads},
      {"run values published at creation", &c.scene_provides},
      {"run values needed at the end", &c.finish_reads},
      {"run values published at the end", &c.finish_provides}};
  for (const auto& [title, uses] : run_values) {
    if (uses->empty()) continue;
    std::cout << title << ":\n";
    for (const auto& u : *uses) std::cout << "  " << u.name << " (" << u.type << ")\n";
  }
  if (s->contract) std::cout << "  (slots depend on the parameters; shown for the defaults)\n";
  if (!s->example.empty())
    std::cout << "\nexample:\n" << s->example << (s->example.back() == '\n' ? "" : "\n");
  return kOk;
}

// Global flags that apply before the command: --plugin-path, --log-level.
void apply_log_level(const std::string& level) {
  if (!level.empty() && !set_log_level(level)) {
    std::cerr << "dirtflow: unknown log level '" << level
              << "' (trace, debug, info, warn, error, critical, off)\n";
    std::exit(kUsageError);
  }
}

}  // namespace

// A CLI11 validator refusing an empty value ("--out ''" would write into the current folder).
static CLI::Validator non_empty(const std::string& option) {
  return CLI::Validator(
      [option](std::string& value) {
        return value.empty() ? option + " must not be empty" : std::string();
      },
      "NONEMPTY");
}

int main(int argc, char** argv) {
  // Past a file size limit (ulimit -f) a write then fails with EFBIG and the output writer
  // names the file, instead of the process dying of SIGXFSZ without a word.
  std::signal(SIGXFSZ, SIG_IGN);
  // Set before any plugin (and with it OpenCV's image codecs) is loaded: OpenCV reads it once,
  // then. A value the user set stays.
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", kMaxImagePixels, /*overwrite=*/0);
  init_logging_from_env();
  // Plugin commands are dispatched before CLI11 sees the arguments: their
  // options are theirs. Global options must then come after the command.
  CommonOptions common;
  Registry registry;
  PluginLoader loader(registry);

  CLI::App app{"dirtflow: finds dirt on floors in RGB-D streams, as a dataflow graph of plugins"};
  app.require_subcommand(1);
  app.add_option("--plugin-path", common.plugin_paths, "extra plugin folder (repeatable)");
  app.add_option("--log-level", common.log_level, "trace, debug, info, warn, error, off");

  RunCommand rc;
  std::string graph_file, input, plugin_name;
  std::vector<std::string> sets;

  auto* run = app.add_subcommand("run", "run a graph over its source or --input");
  run->add_option("graph", rc.graph_file, "YAML graph file")->required();
  run->add_option("--input,-i", rc.input,
                  "sequence folder, ROS bag or database index (replaces the graph's source)")
      ->check(non_empty("--input"));
  run->add_option("--out,-o", rc.out_dir, "output folder (default out/<graph name>)")
      ->check(non_empty("--out"));
  run->add_option("--set", rc.sets, "override a parameter: node.param=value (repeatable)");
  // The same ranges as the graph file's `threads` and `max_in_flight`.
  run->add_option("--threads,-j", rc.threads,
                  "worker threads (default: the graph's, else all cores)")
      ->check(CLI::Range(1, kMaxThreads));
  run->add_option("--max-in-flight", rc.max_in_flight, "frames in the pipeline at once")
      ->check(CLI::Range(1, kMaxInFlight));
  run->add_option("--max-frames", rc.max_frames, "stop after this many frames")
      ->check(CLI::Range(1LL, std::numeric_limits<long long>::max()));
  run->add_flag("--fail-fast", rc.fail_fast, "stop at the first failed frame");
  run->add_option(
      "--stats", rc.stats_file,
      "write run statistics as JSON to this file (per scene for an index: <out>/<scene>/stats.json)");
  run->add_flag("--quiet,-q", rc.quiet, "no table, no progress");

  auto* validate = app.add_subcommand("validate", "check a graph file and report every error");
  validate->add_option("graph", graph_file, "YAML graph file")->required();
  validate->add_option("--set", sets, "override a parameter: node.param=value (repeatable)");
  validate->add_option("--input,-i", input, "input to check the source choice for");

  app.add_subcommand("plugins", "list plugin libraries, plugins and plugin commands");
  auto* describe = app.add_subcommand("describe", "parameters, slots and an example of a plugin");
  bool describe_markdown = false;
  describe->add_option("plugin", plugin_name, "plugin name (with --markdown: all if none)");
  describe->add_flag("--markdown", describe_markdown,
                     "print the parameter table as Markdown, between the markers the READMEs "
                     "carry");

  std::vector<std::string> built_in;
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    built_in.push_back(sub->get_name());
  // Every subcommand, the command line's own and those the plugins add (load them first).
  auto subcommand_names = [&] {
    std::vector<std::string> names = built_in;
    for (const CommandSpec* c : registry.commands()) names.push_back(c->name);
    return names;
  };
  auto list_subcommands = [&] {
    std::string list;
    for (const auto& name : subcommand_names()) list += (list.empty() ? "" : ", ") + name;
    return "subcommands: " + list + " (dirtflow --help for more)";
  };

  // Plugin commands: `dirtflow synth ...`. Look for the first non-option word.
  {
    int first = 1;
    bool only_global_options = true;  // before the first word; else CLI11 names what is wrong
    while (first < argc && argv[first][0] == '-') {
      const std::string a = argv[first];
      const bool global = a == "--plugin-path" || a == "--log-level";
      only_global_options = only_global_options && global;
      first += global ? 2 : 1;
    }
    // The global options in front of the word, for what is decided here.
    auto apply_front_options = [&] {
      std::vector<std::string> front(argv + 1, argv + std::min(first, argc));
      for (std::size_t i = 0; i + 1 < front.size(); i += 2) {
        if (front[i] == "--plugin-path") common.plugin_paths.push_back(front[i + 1]);
        if (front[i] == "--log-level") common.log_level = front[i + 1];
      }
      apply_log_level(common.log_level);
      load_plugins(loader, common);
    };
    if (first >= argc && only_global_options) {
      apply_front_options();
      std::cerr << "dirtflow: no subcommand given; " << list_subcommands() << "\n";
      return kUsageError;
    }
    if (first < argc) {
      const std::string word = argv[first];
      if (std::find(built_in.begin(), built_in.end(), word) == built_in.end()) {
        apply_front_options();  // then hand over to a plugin's command
        if (const CommandSpec* cmd = registry.find_command(word)) {
          CommandContext ctx{std::vector<std::string>(argv + first + 1, argv + argc), loader,
                             "dirtflow"};
          try {
            return cmd->run(ctx);
          } catch (const ConfigError& e) {
            print_config_error(e);
            return kUsageError;
          } catch (const std::exception& e) {
            std::cerr << "dirtflow " << word << ": " << e.what() << "\n";
            return kRuntimeFailure;
          }
        }
        if (only_global_options) {
          const std::string guess = did_you_mean(word, subcommand_names());
          std::cerr << "dirtflow: unknown subcommand '" << word << "'"
                    << (guess.empty() ? "" : " (did you mean '" + guess + "'?)") << "; "
                    << list_subcommands() << "\n";
          return kUsageError;
        }
      }
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    if (code == 0) {
      if (loader.libraries().empty()) load_plugins(loader, common);
      if (!registry.commands().empty()) {
        std::cout << "\nPlugin commands (dirtflow <command> --help):\n";
        for (const CommandSpec* c : registry.commands())
          std::cout << "  " << c->name << "  " << c->summary << "\n";
      }
    }
    return code == 0 ? kOk : kUsageError;
  }
  apply_log_level(common.log_level);
  if (loader.libraries().empty()) load_plugins(loader, common);

  if (*run) return cmd_run(rc, loader);
  if (*validate) return cmd_validate(graph_file, sets, input, loader);
  if (app.got_subcommand("plugins")) return cmd_plugins(loader);
  if (*describe) return cmd_describe(plugin_name, describe_markdown, loader);
  return kUsageError;
}
