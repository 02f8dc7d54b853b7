// Fuzz target: the YAML graph loader (load_graph_string: every validation pass).
//
// The plugins are registered in-process (no dlopen) and cover what the passes look at: every
// parameter type, ranges, choices, fixed list sizes, a required parameter, a cross-parameter
// check, slots chosen by parameters, declared output files, sources that accept `--input`.
// Lines "#set node.param=value" at the top of the input are YAML comments to the graph and
// `--set` overrides to the loader, so the fuzzer reaches the override pass too. A graph that
// loads then gets its source replaced as `--input` would (replace_source_for_input).
//
// Bad input must give a ConfigError; anything else escaping is a finding.
#include "fuzz_support.h"

#include <dirtflow/graph.h>
#include <dirtflow/log.h>
#include <dirtflow/plugin_loader.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace dirtflow;

std::unique_ptr<Node> no_node(const NodeContext&) { return nullptr; }
std::unique_ptr<Source> no_source(const NodeContext&) { return nullptr; }

// "name" or "name:type" (type defaults to cv::Mat).
SlotUse slot_from(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return {text, "cv::Mat"};
  return {text.substr(0, colon), text.substr(colon + 1)};
}

PluginSpec source(std::string name, std::string extension, std::string input_param) {
  PluginSpec s;
  s.name = std::move(name);
  s.kind = PluginKind::kSource;
  s.create_source = no_source;
  s.input_param = input_param;
  s.slots.writes = {{"image", "cv::Mat"}, {"points", "cv::Mat"}};
  s.accepts_input = [extension](const std::filesystem::path& p) {
    return p.extension() == extension;
  };
  return s;
}

void register_plugins(Registry& registry) {
  {
    PluginSpec s = source("synthetic_scene", ".synth", "path");
    s.params = {ParamSpec::integer("width", 640).range(1, 4096).unit_of("px"),
                ParamSpec::enumeration("floor", "carpet", {"carpet", "kitchen", "office"}),
                ParamSpec::integer("seed", 1), ParamSpec::string("path", "")};
    registry.add(std::move(s));
  }
  {
    PluginSpec s = source("sequence_folder", ".seq", "path");
    s.params = {ParamSpec::required("path", ParamType::kString),
                ParamSpec::real("max_time_difference_s", 0.02).range(1e-6, 10).unit_of("s")};
    registry.add(std::move(s));
  }
  {
    PluginSpec s = source("rgbd_reader", ".bag", "bag");
    s.params = {ParamSpec::string("bag", ""), ParamSpec::strings("tf_topics", {"/tf"})};
    s.slots.writes.push_back({"pose", "Pose"});
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "ground_ransac";
    s.create_node = no_node;
    s.params = {ParamSpec::real("inlier_distance", 0.05).range(0.001, 1.0).unit_of("m"),
                ParamSpec::integer("iterations", 100).at_least(1),
                ParamSpec::boolean("refine", true),
                ParamSpec::enumeration("mode", "fast", {"fast", "exact"}),
                ParamSpec::reals("normal", {0, 0, 1}).size(3).range(-1, 1),
                ParamSpec::integers("window", {3, 3}).size(2).at_least(1)};
    s.slots.reads = {{"points", "cv::Mat"}};
    s.slots.writes = {{"floor_mask", "cv::Mat"}};
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "threshold";
    s.create_node = no_node;
    s.stateful = true;
    s.params = {ParamSpec::real("dirt_threshold", 0.5).range(0.0, 1.0),
                ParamSpec::required("kernel", ParamType::kInt), ParamSpec::real("low", 0.1),
                ParamSpec::real("high", 0.9)};
    s.check = [](const Params& p) -> std::string {
      return p.get_double("low") < p.get_double("high") ? "" : "low must be below high";
    };
    s.slots.reads = {{"image", "cv::Mat"}};
    s.slots.writes = {{"dirt_mask", "cv::Mat"}};
    registry.add(std::move(s));
  }
  {
    // Slots chosen by parameters.
    PluginSpec s;
    s.name = "probe";
    s.create_node = no_node;
    s.params = {ParamSpec::strings("reads", {}), ParamSpec::strings("writes", {}),
                ParamSpec::string("output", "")};
    s.contract = [](const Params& p) {
      SlotContract c;
      for (const auto& r : p.get_strings("reads")) c.reads.push_back(slot_from(r));
      for (const auto& w : p.get_strings("writes")) c.writes.push_back(slot_from(w));
      if (!p.get_string("output").empty())
        c.writes.push_back(SlotUse::named<double>(p.get_string("output")));
      return c;
    };
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "map_writer";
    s.kind = PluginKind::kSink;
    s.create_node = no_node;
    s.params = {ParamSpec::string("basename", "dirt_map"), ParamSpec::string("picture", "map.png")};
    s.slots.reads = {{"dirt_mask", "cv::Mat"}};
    s.output_files = [](const Params& p) {
      std::vector<std::string> names{p.get_string("basename") + ".pgm",
                                     p.get_string("basename") + ".yaml"};
      if (!p.get_string("picture").empty()) names.push_back(p.get_string("picture"));
      return names;
    };
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "frame_debug_writer";
    s.kind = PluginKind::kSink;
    s.create_node = no_node;
    s.params = {ParamSpec::string("folder", "debug"), ParamSpec::integer("every", 1).at_least(1),
                ParamSpec::strings("evidence", {})};
    s.output_files = [](const Params& p) {
      return std::vector<std::string>{p.get_string("folder") + "/"};
    };
    registry.add(std::move(s));
  }
}

struct Engine {
  Registry registry;
  PluginLoader loader{registry};
  std::string display = (dirtflow::fuzz::temp_dir() / "graph.yaml").string();
  Engine() {
    register_plugins(registry);
    // Diagnostics are the result; the loader's warnings would only flood the fuzzer's output.
    set_log_level("off");
  }
};

// The "#set node.param=value" lines at the start of the text.
std::vector<ParamOverride> overrides_in(const std::string& text) {
  std::vector<ParamOverride> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && line.rfind("#set ", 0) == 0) {
    try {
      out.push_back(parse_override(line.substr(5)));
    } catch (const ConfigError&) {
    }
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Engine engine;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::vector<ParamOverride> overrides = overrides_in(text);
  GraphConfig graph;
  try {
    graph = load_graph_string(text, engine.display, engine.loader, overrides);
    dirtflow::fuzz::note_read("graph '" + graph.name + "', " + std::to_string(graph.nodes.size()) +
                              " nodes, " + std::to_string(overrides.size()) + " overrides");
  } catch (const ConfigError& e) {
    dirtflow::fuzz::note_refused(e);
    return 0;
  }
  for (const char* input : {"scene.bag", "scene.seq", "scene.txt"}) {
    GraphConfig copy = graph;
    try {
      replace_source_for_input(copy, engine.registry, input, overrides);
    } catch (const ConfigError& e) {
      dirtflow::fuzz::note_refused(e);
    }
  }
  return 0;
}
