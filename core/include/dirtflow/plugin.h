// The plugin interface: what a plugin library declares and what the engine calls.
//
// A plugin library exports one C entry point (see DIRTFLOW_PLUGIN below) that
// returns a descriptor; the engine checks its ABI version and calls its register
// function, which adds one or more PluginSpecs to the Registry. A PluginSpec
// declares a node type: its parameters, the frame slots it reads and writes,
// whether it is stateful, and a factory.
//
// Every type here lives in libdirtflow_core.so with out-of-line virtual
// destructors, so typeinfo is unique across plugin libraries.
#pragma once

#include <dirtflow/frame.h>
#include <dirtflow/params.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace spdlog {
class logger;
}

namespace dirtflow {

// ---------------------------------------------------------------------------
// ABI version. Bump MAJOR on any incompatible change of the types in core's
// public headers; MINOR when adding. A plugin is refused when its major differs
// from the engine's or its minor is newer (GStreamer's rule).
// ---------------------------------------------------------------------------
// 2: PluginSpec gained `output_files` (its layout changed).
// 3: SlotContract gained the run-scoped values (scene_reads, scene_provides, finish_reads,
//    finish_provides) and PluginSpec `retired_params`.
inline constexpr std::uint32_t kPluginAbiMajor = 3;
inline constexpr std::uint32_t kPluginAbiMinor = 0;

/// A slot a plugin reads or writes, with the type it expects there.
struct SlotUse {
  std::string name;
  std::string type;

  template <class T>
  static SlotUse of(const Slot<T>& slot) {
    return {slot.name, type_name<T>()};
  }
  /// A slot whose name a parameter gives (`output: colour_evidence`), of type T.
  template <class T>
  static SlotUse named(std::string name) {
    return {std::move(name), type_name<T>()};
  }
};

/// What one node reads and writes (may depend on its parameters): per frame, its frame slots;
/// per run, the values it reads from or publishes into RunContext::scene, and when. Validation
/// checks both kinds before any frame flows: every slot read is written upstream, and every
/// run-scoped value a node needs is published by the source or an upstream node in time (nodes
/// are created, and finish, in topological order). A value looked up only if present (the
/// scene's labels for a picture) is not declared.
struct SlotContract {
  std::vector<SlotUse> reads;   ///< frame slots read in process()
  std::vector<SlotUse> writes;  ///< frame slots written in process()
  /// Run-scoped values needed from creation on (in the factory or in process()).
  std::vector<SlotUse> scene_reads;
  /// Run-scoped values published by the factory, before any frame (a source's scene, T_d).
  std::vector<SlotUse> scene_provides;
  /// Run-scoped values needed by finish() (the map a map writer writes).
  std::vector<SlotUse> finish_reads;
  /// Run-scoped values published by finish() (the dirt map, the floor mosaic).
  std::vector<SlotUse> finish_provides;
};

/// Run-wide context shared by every node of one run.
struct RunContext {
  std::string graph_name;
  std::filesystem::path graph_file;  ///< empty for graphs not read from a file
  std::filesystem::path output_dir;  ///< where sinks write (`--out`), created by the runner
  SlotMap scene;                     ///< scene-level data a source publishes (labels, grid...)
  std::atomic<bool> stop_requested{false};  ///< set on SIGINT/SIGTERM or --fail-fast
};

/// What a factory gets to build one node.
struct NodeContext {
  std::string node_name;                ///< the node's name in the graph
  const Params& params;                 ///< validated, defaults merged
  std::shared_ptr<spdlog::logger> log;  ///< named "<node_name>"
  RunContext& run;
};

/// A processing node. Stateless nodes (the default) are called from several
/// threads at once on different frames, so process() must be thread-safe;
/// stateful nodes are called serially, in frame order.
class Node {
 public:
  virtual ~Node();
  /// Processes one frame that no upstream node skipped or failed. Throw to fail
  /// the frame; call frame.skip(name, reason) to skip it.
  virtual void process(Frame& frame) = 0;
  /// Called once after the last frame (flush, write outputs). Not called when
  /// the run was aborted by an error before any frame.
  virtual void finish();
};

/// A source produces the frames of a run, one at a time (always serially).
class Source {
 public:
  virtual ~Source();
  /// Fills the inputs of `frame` (not its index: the runner assigns it).
  /// Returns false at the end of the stream. Throws on an unrecoverable error.
  virtual bool next(Frame& frame) = 0;
  /// Number of frames if known in advance (for progress and ETA).
  virtual std::optional<std::size_t> size_hint() const;
  /// Lines of a report printed at the end (entries skipped while reading...).
  virtual std::vector<std::string> report() const;
};

enum class PluginKind { kSource, kStage, kSink };
const char* to_string(PluginKind kind);

/// Declaration of one node type.
struct PluginSpec {
  std::string name;  ///< the `plugin:` name in graphs, snake_case, unique
  PluginKind kind = PluginKind::kStage;
  std::string description;  ///< one sentence
  ParamSchema params;
  SlotContract slots;     ///< static contract; see `contract` for parameter-dependent ones
  bool stateful = false;  ///< needs frames one at a time, in capture order
  std::string example;    ///< a YAML example node, shown by `dirtflow describe`

  /// Optional: rules across parameters that the schema cannot express; returns
  /// an error sentence or "" (checked when the graph is validated).
  std::function<std::string(const Params&)> check;
  /// Optional: the contract for given parameters (overrides `slots`).
  std::function<SlotContract(const Params&)> contract;
  /// Optional, for nodes that write into the run's output folder: what they write there for
  /// given parameters, relative to the folder ("dirt_map.pgm"; a folder ends in '/': "debug/").
  /// A part known only at run time is written as a placeholder ("<scene>-gt.map"). Validation
  /// rejects two nodes of one graph that name the same file or folder. Only computes names:
  /// it must not touch the disk.
  std::function<std::vector<std::string>(const Params&)> output_files;
  /// Parameters this plugin once had, each with where its fact lives now: a graph that still
  /// sets one is refused with that sentence instead of a bare "unknown parameter".
  std::vector<std::pair<std::string, std::string>> retired_params;
  /// Factory for kStage and kSink.
  std::function<std::unique_ptr<Node>(const NodeContext&)> create_node;
  /// Factory for kSource.
  std::function<std::unique_ptr<Source>(const NodeContext&)> create_source;
  /// For sources: does this source read the given `--input` path? The command
  /// line asks every source and uses the first that says yes, setting `input_param`.
  std::function<bool(const std::filesystem::path&)> accepts_input;
  std::string input_param = "path";

  std::string library;  ///< file it was loaded from (filled by the loader)

  SlotContract contract_for(const Params& p) const { return contract ? contract(p) : slots; }
};

class PluginLoader;

/// What a plugin command gets: its arguments (after the command name) and the
/// loader, through which it can load and run graphs like `dirtflow run` does.
struct CommandContext {
  std::vector<std::string> args;
  PluginLoader& loader;
  std::string program;  ///< "dirtflow", for usage lines
};

/// A subcommand of `dirtflow` that a plugin adds (`synth`, `eval`), so that the
/// engine's command line stays free of domain knowledge. Returns the exit code
/// (0 ok, 1 runtime failure, 2 usage or configuration error).
struct CommandSpec {
  std::string name;     ///< snake_case, must not clash with the built-in commands
  std::string summary;  ///< one line for `dirtflow --help`
  std::function<int(CommandContext&)> run;
  std::string library;  ///< filled by the loader
};

/// One input of a list of inputs (a scene of a database index).
struct InputEntry {
  std::string name;            ///< output subfolder and report name ("carpet-food")
  std::filesystem::path path;  ///< what the source reads (bag, sequence folder)
  /// Extra source parameters for this entry, as YAML text by name (a grid offset...),
  /// applied when the source plugin declares them.
  std::vector<std::pair<std::string, std::string>> source_params;
};

/// An input that stands for several (a database index file): `dirtflow run
/// --input` runs the graph once per entry, each into <out>/<entry name>.
struct InputListSpec {
  std::string name;  ///< "dirt_database_index"
  std::string description;
  std::function<bool(const std::filesystem::path&)> accepts;
  /// Throws std::runtime_error naming the file and line on a malformed list.
  std::function<std::vector<InputEntry>(const std::filesystem::path&)> expand;
  std::string library;  ///< filled by the loader
};

/// Thrown on plugin registration and loading errors.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// All known node types. Plugins add to it from their register function.
class Registry {
 public:
  Registry();
  ~Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  /// Adds a node type; throws PluginError on a duplicate or malformed spec.
  void add(PluginSpec spec);
  const PluginSpec* find(const std::string& name) const;
  std::vector<const PluginSpec*> all() const;  ///< sorted by name
  std::vector<std::string> names() const;

  /// Adds a subcommand; throws PluginError on a duplicate or a built-in name.
  void add_command(CommandSpec command);
  const CommandSpec* find_command(const std::string& name) const;
  std::vector<const CommandSpec*> commands() const;  ///< sorted by name

  /// Adds a reader of input lists; throws PluginError on a duplicate name.
  void add_input_list(InputListSpec spec);
  /// The first input-list reader that accepts `path`, or nullptr.
  const InputListSpec* input_list_for(const std::filesystem::path& path) const;

  /// The library whose register function is running (set by the loader, used to
  /// fill PluginSpec::library and name both files in duplicate errors).
  void set_current_library(std::string library) { current_library_ = std::move(library); }
  /// Number of registered specs, and removal of those added after a count (the
  /// loader's rollback when a register function throws half way).
  std::size_t size() const { return specs_.size(); }
  void truncate(std::size_t count);

 private:
  std::vector<std::unique_ptr<PluginSpec>> specs_;
  std::vector<std::unique_ptr<CommandSpec>> commands_;
  std::vector<std::unique_ptr<InputListSpec>> input_lists_;
  std::string current_library_;
};

}  // namespace dirtflow

// ---------------------------------------------------------------------------
// The C entry point of a plugin library.
// ---------------------------------------------------------------------------
extern "C" {
struct DirtflowPluginDescriptor {
  std::uint32_t abi_major;
  std::uint32_t abi_minor;
  const char* name;         ///< library name, unique ("segmentation")
  const char* description;  ///< one sentence
  void (*register_plugins)(dirtflow::Registry& registry);
};
}

#define DIRTFLOW_PLUGIN_ENTRY_POINT "dirtflow_plugin_descriptor"

/// Defines the entry point of a plugin library:
///   DIRTFLOW_PLUGIN("segmentation", "Floor plane segmentation", register_plugins)
#define DIRTFLOW_PLUGIN(NAME, DESCRIPTION, REGISTER_FN)                                         \
  extern "C" __attribute__((visibility("default"))) const DirtflowPluginDescriptor*             \
  dirtflow_plugin_descriptor() {                                                                \
    static const DirtflowPluginDescriptor descriptor{                                           \
        dirtflow::kPluginAbiMajor, dirtflow::kPluginAbiMinor, NAME, DESCRIPTION, &REGISTER_FN}; \
    return &descriptor;                                                                         \
  }
