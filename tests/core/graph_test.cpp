// Graph loading and validation: one negative test per validation error (message
// text and line:col), overrides, defaults of `after`, --input source replacement,
// and a valid graph with a fan-out and a join.
#include <dirtflow/graph.h>
#include <dirtflow/graph_edit.h>
#include <dirtflow/plugin_loader.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace dirtflow {
namespace {

using ::testing::HasSubstr;

// ---------------------------------------------------------------------------
// Test plugins, registered directly (no dlopen).
// ---------------------------------------------------------------------------

std::unique_ptr<Node> no_node(const NodeContext&) { return nullptr; }
std::unique_ptr<Source> no_source(const NodeContext&) { return nullptr; }

PluginSpec source_spec(std::string name, std::string extension, std::string input_param,
                       std::vector<SlotUse> writes) {
  PluginSpec s;
  s.name = std::move(name);
  s.kind = PluginKind::kSource;
  s.create_source = no_source;
  s.input_param = input_param;
  s.slots.writes = std::move(writes);
  if (!extension.empty())
    s.accepts_input = [extension](const std::filesystem::path& p) {
      return p.extension() == extension;
    };
  return s;
}

// "name" or "name:type" (type defaults to cv::Mat).
SlotUse slot_from(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return {text, "cv::Mat"};
  return {text.substr(0, colon), text.substr(colon + 1)};
}

void register_test_plugins(Registry& registry) {
  {
    PluginSpec s = source_spec("synthetic_scene", "", "path", {{"image", "cv::Mat"}});
    s.params = {ParamSpec::integer("width", 640).range(1, 4096).unit_of("px"),
                ParamSpec::string("path", "")};
    registry.add(std::move(s));
  }
  {
    PluginSpec s = source_spec("folder_reader", ".seq", "path", {{"image", "cv::Mat"}});
    s.params = {ParamSpec::required("path", ParamType::kString), ParamSpec::real("scale", 1.0)};
    registry.add(std::move(s));
  }
  {
    PluginSpec s = source_spec("bag_reader", ".bag", "bag", {{"image", "cv::Mat"}});
    s.params = {ParamSpec::string("bag", "")};
    registry.add(std::move(s));
  }
  {
    PluginSpec s = source_spec("empty_source", ".empty", "path", {});
    s.params = {ParamSpec::string("path", "")};
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "ground_ransac";
    s.create_node = no_node;
    s.params = {ParamSpec::real("inlier_distance", 0.05).range(0.001, 1.0).unit_of("m"),
                ParamSpec::integer("iterations", 100).at_least(1),
                ParamSpec::enumeration("mode", "fast", {"fast", "exact"})};
    s.slots.reads = {{"image", "cv::Mat"}};
    s.slots.writes = {{"floor_mask", "cv::Mat"}};
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "threshold";
    s.create_node = no_node;
    s.params = {ParamSpec::real("dirt_threshold", 0.5).range(0.0, 1.0),
                ParamSpec::required("kernel", ParamType::kInt)};
    s.slots.reads = {{"saliency", "cv::Mat"}};
    s.slots.writes = {{"dirt_mask", "cv::Mat"}};
    registry.add(std::move(s));
  }
  {
    // Slots chosen by parameters, for the wiring tests.
    PluginSpec s;
    s.name = "probe";
    s.create_node = no_node;
    s.params = {ParamSpec::strings("reads", {}), ParamSpec::strings("writes", {})};
    s.contract = [](const Params& p) {
      SlotContract c;
      for (const auto& r : p.get_strings("reads")) c.reads.push_back(slot_from(r));
      for (const auto& w : p.get_strings("writes")) c.writes.push_back(slot_from(w));
      return c;
    };
    registry.add(std::move(s));
  }
  {
    PluginSpec s;
    s.name = "map_writer";
    s.kind = PluginKind::kSink;
    s.create_node = no_node;
    registry.add(std::move(s));
  }
}

// A sink writing `file` and, when `folder` is not empty, the folder `folder` into the output
// folder; registered by the tests that need it only (it would join every "available:" list).
PluginSpec file_writer_spec() {
  PluginSpec s;
  s.name = "file_writer";
  s.kind = PluginKind::kSink;
  s.create_node = no_node;
  s.params = {ParamSpec::string("file", "out.txt"), ParamSpec::string("folder", "")};
  s.output_files = [](const Params& p) {
    std::vector<std::string> names{p.get_string("file")};
    if (!p.get_string("folder").empty()) names.push_back(p.get_string("folder") + "/");
    return names;
  };
  return s;
}

// Raw strings start on the line after R"(; drop that first newline so line 1 is line 1.
std::string yaml(const char* text) {
  std::string s = text;
  if (!s.empty() && s[0] == '\n') s.erase(0, 1);
  return s;
}

class GraphTest : public ::testing::Test {
 protected:
  GraphTest() { register_test_plugins(registry_); }

  GraphConfig load(const std::string& text, const std::vector<ParamOverride>& overrides = {}) {
    return load_graph_string(text, "test.yaml", loader_, overrides);
  }

  std::vector<Diagnostic> errors(const std::string& text,
                                 const std::vector<ParamOverride>& overrides = {}) {
    try {
      load(text, overrides);
    } catch (const ConfigError& e) {
      EXPECT_FALSE(e.diagnostics().empty());
      return e.diagnostics();
    }
    ADD_FAILURE() << "expected a ConfigError";
    return {};
  }

  Registry registry_;
  PluginLoader loader_{registry_};
};

std::string dump(const std::vector<Diagnostic>& diagnostics) {
  std::string s;
  for (const auto& d : diagnostics) s += "\n  " + d.str();
  return s;
}

// Asserts that some diagnostic contains `text`, sits at line:col of test.yaml, and
// prints as "test.yaml:line:col: error: ...".
void expect_error(const std::vector<Diagnostic>& diagnostics, const std::string& text, int line,
                  int column) {
  for (const auto& d : diagnostics) {
    if (d.message.find(text) == std::string::npos) continue;
    EXPECT_EQ(d.where.line, line) << d.str();
    EXPECT_EQ(d.where.column, column) << d.str();
    EXPECT_THAT(d.str(), ::testing::StartsWith("test.yaml:" + std::to_string(line) + ":" +
                                               std::to_string(column) + ": error: "));
    return;
  }
  ADD_FAILURE() << "no diagnostic contains \"" << text << "\"; got:" << dump(diagnostics);
}

const NodeConfig& node(const GraphConfig& g, const std::string& name) {
  for (const auto& n : g.nodes)
    if (n.name == name) return n;
  throw std::runtime_error("no node " + name);
}

std::vector<std::string> order(const GraphConfig& g) {
  std::vector<std::string> names;
  for (const auto& n : g.nodes) names.push_back(n.name);
  return names;
}

// ---------------------------------------------------------------------------
// did_you_mean and parse_override
// ---------------------------------------------------------------------------

TEST(DidYouMean, FindsCloseWordsOnly) {
  EXPECT_EQ(did_you_mean("max_inflight", {"threads", "max_in_flight"}), "max_in_flight");
  EXPECT_EQ(did_you_mean("ground_ransack", {"ground_ransac", "threshold"}), "ground_ransac");
  EXPECT_EQ(did_you_mean("xyz", {"threads", "max_in_flight"}), "");
  EXPECT_EQ(did_you_mean("a", {"b"}), "");  // a full replacement is not a typo
  // An unfinished name: the one candidate it begins, none if several.
  EXPECT_EQ(did_you_mean("camera_tilt", {"camera_tilt_deg", "camera_height_m"}), "camera_tilt_deg");
  EXPECT_EQ(did_you_mean("camera", {"camera_tilt_deg", "camera_height_m"}), "");
}

TEST(ParseOverride, SplitsAtFirstDotAndEquals) {
  const ParamOverride o = parse_override("segment.inlier_distance=0.2");
  EXPECT_EQ(o.node, "segment");
  EXPECT_EQ(o.param, "inlier_distance");
  EXPECT_EQ(o.value, "0.2");
  const ParamOverride list = parse_override("probe.writes=[a.b, c=d]");
  EXPECT_EQ(list.node, "probe");
  EXPECT_EQ(list.param, "writes");
  EXPECT_EQ(list.value, "[a.b, c=d]");
}

TEST(ParseOverride, RejectsMalformedArguments) {
  for (const char* bad : {"segment=3", "segment.iterations", ".x=1", "a.=1", "a.b="}) {
    try {
      parse_override(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      ASSERT_EQ(e.diagnostics().size(), 1u);
      EXPECT_THAT(e.diagnostics()[0].str(),
                  ::testing::StartsWith(std::string("--set '") + bad +
                                        "': error: expected node.param=value"));
    }
  }
}

// ---------------------------------------------------------------------------
// Passes 1-3: syntax, duplicate keys, schema
// ---------------------------------------------------------------------------

TEST_F(GraphTest, SyntaxErrorHasPosition) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment: two
    plugin: ground_ransac
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "YAML syntax: illegal map value", 3, 18);
}

TEST_F(GraphTest, NestingDeeperThanTheLimitIsNamed) {
  // The root map, the source map and its params map, then lists inside lists.
  const std::string head = "source: {plugin: synthetic_scene, params: {width: ";
  auto nested = [&](int lists) {
    return head + std::string(std::size_t(lists), '[') + std::string(std::size_t(lists), ']') +
           "}}\n";
  };
  for (int lists : {kMaxGraphNesting, 100000}) {  // yaml-cpp alone said "bad file" past ~2000
    const auto d = errors(nested(lists));
    ASSERT_EQ(d.size(), 1u) << dump(d);
    // The first list past the limit: container kMaxGraphNesting + 1, list kMaxGraphNesting - 2.
    expect_error(d, "nesting deeper than 64 levels of lists and maps", 1,
                 int(head.size()) + kMaxGraphNesting - 2);
  }
  const auto d = errors(nested(kMaxGraphNesting - 3));  // 64 levels: read, then judged as a value
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "parameter 'width': expected an integer, got a list", 1, int(head.size()) + 1);
}

TEST_F(GraphTest, UnclosedFlowIsASyntaxError) {
  // yaml-cpp reports an unclosed bracket where it gave up: the end of the text.
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: [ground_ransac
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "YAML syntax: end of sequence flow not found", 5, 1);
}

TEST_F(GraphTest, GraphMustBeAMap) {
  const auto d = errors("- 1\n- 2\n");
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "a graph must be a map with keys (name, source, nodes, ...), got a list", 1, 1);
}

TEST_F(GraphTest, DuplicateTopLevelKey) {
  const auto d = errors(yaml(R"(
threads: 2
source: {plugin: synthetic_scene}
threads: 3
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "duplicate key 'threads' (first defined at line 1)", 3, 1);
}

TEST_F(GraphTest, DuplicateKeyInsideParams) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
    params:
      iterations: 10
      iterations: 20
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "duplicate key 'iterations' (first defined at line 6)", 7, 7);
}

TEST_F(GraphTest, UnknownTopLevelKeySuggests) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
max_inflight: 4
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "unknown key 'max_inflight' in graph (did you mean 'max_in_flight'?)", 2, 1);
}

TEST_F(GraphTest, UnknownNodeKeySuggests) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
    parms: {iterations: 3}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "unknown key 'parms' in node 1 (did you mean 'params'?)", 5, 5);
}

TEST_F(GraphTest, WrongTypeOfTopLevelValue) {
  const auto d = errors(yaml(R"(
threads: "many"
max_in_flight: 0
source: {plugin: synthetic_scene}
nodes: {name: x}
)"));
  ASSERT_EQ(d.size(), 3u) << dump(d);
  expect_error(d, "'threads' must be an integer in [0, 256] (0 = all cores), got 'many'", 1, 10);
  expect_error(d, "'max_in_flight' must be an integer in [1, 1024], got '0'", 2, 16);
  expect_error(d, "'nodes' must be a list of nodes, got a map", 4, 8);
}

TEST_F(GraphTest, MissingPluginKey) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
  - name: other
    params: {}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 2 has no 'plugin'", 5, 5);
}

TEST_F(GraphTest, MissingSourceAndName) {
  const auto d = errors(yaml(R"(
nodes:
  - plugin: ground_ransac
)"));
  expect_error(d, "the graph has no 'source'", 1, 1);
  expect_error(d, "node 1 has no 'name'", 2, 5);
}

TEST_F(GraphTest, EmptyGraph) {
  const auto d = errors("");
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "the graph is empty", 1, 1);
}

// ---------------------------------------------------------------------------
// Pass 4: plugins
// ---------------------------------------------------------------------------

TEST_F(GraphTest, UnknownPluginListsAvailable) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransack
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(
      d,
      "node 'segment': unknown plugin 'ground_ransack' (did you mean 'ground_ransac'?); "
      "available: bag_reader, empty_source, folder_reader, ground_ransac, map_writer, probe, "
      "synthetic_scene, threshold",
      4, 13);
}

TEST_F(GraphTest, PluginKindsAreChecked) {
  const auto d = errors(yaml(R"(
source: {plugin: ground_ransac}
nodes:
  - {name: reader, plugin: bag_reader}
)"));
  ASSERT_EQ(d.size(), 2u) << dump(d);
  expect_error(d, "source: plugin 'ground_ransac' is a stage, not a source", 1, 18);
  expect_error(d, "node 'reader': plugin 'bag_reader' is a source; a graph has one, under 'source'",
               3, 28);
}

// ---------------------------------------------------------------------------
// Pass 5: parameters
// ---------------------------------------------------------------------------

TEST_F(GraphTest, ParamOutOfRange) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: saliency, plugin: probe, params: {writes: [saliency]}}
  - name: threshold
    plugin: threshold
    params: {dirt_threshold: 1.5, kernel: 3}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 'threshold': parameter 'dirt_threshold': 1.5 is above the maximum 1", 6,
               30);
}

TEST_F(GraphTest, NumbersNoTypeHoldsAreOutOfRangeNotMisspelt) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
    params: {inlier_distance: 1e400, iterations: 99999999999999999999}
)"));
  ASSERT_EQ(d.size(), 2u) << dump(d);
  expect_error(d, "parameter 'inlier_distance': '1e400' is out of range for a number", 5, 31);
  expect_error(
      d, "parameter 'iterations': '99999999999999999999' is out of range for an integer (64 bits)",
      5, 50);
  const auto set = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
)"),
                          {parse_override("segment.inlier_distance=-1e400")});
  ASSERT_EQ(set.size(), 1u) << dump(set);
  EXPECT_THAT(set[0].str(), HasSubstr("'-1e400' is out of range for a number"));
}

TEST_F(GraphTest, ParamWrongType) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
    params:
      iterations: 2.5
      inlier_distance: "0.1"
      mode: [fast]
)"));
  ASSERT_EQ(d.size(), 3u) << dump(d);
  expect_error(d, "node 'segment': parameter 'iterations': expected an integer, got '2.5'", 6, 19);
  expect_error(d, "node 'segment': parameter 'inlier_distance': expected a number, got '0.1'", 7,
               24);
  expect_error(d, "node 'segment': parameter 'mode': expected one of {fast, exact}, got a list", 8,
               13);
}

TEST_F(GraphTest, EnumChoiceChecked) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac, params: {mode: slow}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 'segment': parameter 'mode': 'slow' is not one of {fast, exact}", 3, 59);
}

TEST_F(GraphTest, UnknownParamSuggests) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - name: segment
    plugin: ground_ransac
    params:
      inlier_distnce: 0.1
      colour: red
)"));
  ASSERT_EQ(d.size(), 2u) << dump(d);
  expect_error(
      d, "node 'segment': unknown parameter 'inlier_distnce' (did you mean 'inlier_distance'?)", 6,
      7);
  expect_error(d,
               "node 'segment': unknown parameter 'colour'; plugin 'ground_ransac' has: "
               "inlier_distance, iterations, mode",
               7, 7);
}

TEST_F(GraphTest, MissingRequiredParam) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: saliency, plugin: probe, params: {writes: [saliency]}}
  - name: threshold
    plugin: threshold
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 'threshold': missing required parameter 'kernel' (int)", 4, 5);
}

// ---------------------------------------------------------------------------
// Pass 6: wiring
// ---------------------------------------------------------------------------

TEST_F(GraphTest, AfterUnknownNodeSuggests) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
  - {name: lines, plugin: probe, after: [segmnt]}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(
      d,
      "node 'lines': 'after' names unknown node 'segmnt' (did you mean 'segment'?); nodes: "
      "source, segment",
      4, 42);
}

TEST_F(GraphTest, DuplicateNodeNames) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
  - {name: segment, plugin: probe}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "duplicate node name 'segment' (first used at line 3)", 4, 12);
}

TEST_F(GraphTest, BadNodeNames) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: Segment, plugin: ground_ransac}
  - {name: source, plugin: probe}
)"));
  ASSERT_EQ(d.size(), 2u) << dump(d);
  expect_error(d, "node 1: node name 'Segment' must be snake_case ([a-z][a-z0-9_]*)", 3, 12);
  expect_error(d, "node 2: the name 'source' is reserved", 4, 12);
}

TEST_F(GraphTest, CycleIsNamed) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: probe, after: [source, c]}
  - {name: b, plugin: probe, after: a}
  - {name: c, plugin: probe, after: b}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "cycle: a -> b -> c -> a", 3, 5);
}

TEST_F(GraphTest, SelfLoopIsACycle) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: probe, after: a}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 'a' lists itself in 'after' (cycle: a -> a)", 3, 37);
}

// ---------------------------------------------------------------------------
// Pass 7: slots
// ---------------------------------------------------------------------------

TEST_F(GraphTest, SlotReadNotWrittenUpstream) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: hough, plugin: probe, params: {writes: [line_mask]}}
  - {name: threshold, plugin: probe, after: source, params: {reads: [line_mask]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d,
               "node 'threshold' reads slot 'line_mask' (cv::Mat) but no upstream node writes it; "
               "'hough' writes it but is not upstream; add it to 'after'",
               4, 5);
}

TEST_F(GraphTest, SlotWrittenOnlyDownstream) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: reader, plugin: probe, params: {reads: [mask]}}
  - {name: writer, plugin: probe, params: {writes: [mask]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d,
               "node 'reader' reads slot 'mask' (cv::Mat) but no upstream node writes it; "
               "'writer' writes it but runs after 'reader'",
               3, 5);
}

TEST_F(GraphTest, ParallelBranchesWritingTheSameSlot) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: left, plugin: probe, after: source, params: {writes: [mask]}}
  - {name: right, plugin: probe, after: source, params: {writes: [mask]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "nodes 'left' and 'right' both write slot 'mask' and may run at the same time", 4,
               5);
}

TEST_F(GraphTest, ParallelWriteAndRead) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: first, plugin: probe, params: {writes: [mask]}}
  - {name: left, plugin: probe, params: {writes: [mask]}}
  - {name: right, plugin: probe, after: first, params: {reads: [mask]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d, "node 'left' writes slot 'mask' while node 'right' may read it at the same time",
               5, 5);
}

TEST_F(GraphTest, SlotTypeMismatch) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: first, plugin: probe, params: {writes: ["mask:cv::Mat"]}}
  - {name: second, plugin: probe, params: {reads: ["mask:std::vector<int>"]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(
      d, "node 'second' reads slot 'mask' as std::vector<int> but 'first' writes it as cv::Mat", 4,
      5);
}

TEST_F(GraphTest, TwoNodesWritingOneOutputFile) {
  registry_.add(file_writer_spec());
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
sinks:
  - {name: first, plugin: file_writer}
  - {name: second, plugin: file_writer, params: {file: other.txt}}
  - {name: third, plugin: file_writer, params: {file: third.txt, folder: out.txt}}
  - {name: fourth, plugin: file_writer, params: {file: other.txt}}
)"));
  ASSERT_EQ(d.size(), 2u) << dump(d);
  expect_error(d,
               "sink 'third' and sink 'first' (line 3) both write 'out.txt/' into the output "
               "folder; give one of them another folder name",
               5, 5);
  expect_error(d,
               "sink 'fourth' and sink 'second' (line 4) both write 'other.txt' into the output "
               "folder; give one of them another file name",
               6, 5);
  // The names follow the parameters, --set included.
  EXPECT_NO_THROW(load(yaml(R"(
source: {plugin: synthetic_scene}
sinks:
  - {name: first, plugin: file_writer}
  - {name: second, plugin: file_writer}
)"),
                       {parse_override("second.file=second.txt")}));
}

TEST_F(GraphTest, ReadsOfSourceSlotsAreSatisfied) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
)"));
  ASSERT_EQ(g.nodes.size(), 1u);
  EXPECT_EQ(g.nodes[0].slots.reads.at(0).name, "image");
}

// ---------------------------------------------------------------------------
// All passes together
// ---------------------------------------------------------------------------

TEST_F(GraphTest, ReportsEveryErrorAtOnce) {
  const auto d = errors(yaml(R"(
thread: 2
max_in_flight: -1
source: {plugin: synthetic_scene, params: {width: 0}}
nodes:
  - {name: segment, plugin: ground_ransack}
  - {name: threshold, plugin: threshold, after: segmnt, params: {kernel: 3, dirt_threshold: 2}}
  - {name: tail, plugin: probe}
)"));
  ASSERT_EQ(d.size(), 6u) << dump(d);
  expect_error(d, "unknown key 'thread' in graph (did you mean 'threads'?)", 1, 1);
  expect_error(d, "'max_in_flight' must be an integer in [1, 1024], got '-1'", 2, 16);
  expect_error(d, "source: parameter 'width': 0 is below the minimum 1", 3, 51);
  expect_error(d, "node 'segment': unknown plugin 'ground_ransack'", 5, 29);
  expect_error(d, "node 'threshold': parameter 'dirt_threshold': 2 is above the maximum 1", 6, 93);
  expect_error(d, "node 'threshold': 'after' names unknown node 'segmnt' (did you mean 'segment'?)",
               6, 49);
  // Diagnostics come pass by pass.
  EXPECT_THAT(d[0].message, HasSubstr("unknown key"));
  EXPECT_THAT(d[5].message, HasSubstr("'after'"));
  // what() lists them all, one per line.
  try {
    load(yaml(R"(
thread: 2
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransack}
)"));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "test.yaml:1:1: error: unknown key 'thread' in graph (did you mean 'threads'?)\n"
        "test.yaml:4:29: error: node 'segment': unknown plugin 'ground_ransack' (did you mean "
        "'ground_ransac'?); available: bag_reader, empty_source, folder_reader, ground_ransac, "
        "map_writer, probe, synthetic_scene, threshold");
  }
}

// ---------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------

const char* kChain = R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac, params: {inlier_distance: 0.1}}
  - {name: lines, plugin: probe, params: {reads: [floor_mask]}}
)";

TEST_F(GraphTest, OverrideChangesValue) {
  const GraphConfig g =
      load(yaml(kChain),
           {parse_override("segment.inlier_distance=0.2"), parse_override("segment.iterations=7"),
            parse_override("source.width=320"), parse_override("lines.writes=[a, \"b:int\"]")});
  EXPECT_DOUBLE_EQ(node(g, "segment").params.get_double("inlier_distance"), 0.2);
  EXPECT_EQ(node(g, "segment").params.get_int("iterations"), 7);
  EXPECT_EQ(g.source.params.get_int("width"), 320);
  EXPECT_EQ(node(g, "lines").params.get_strings("writes"),
            (std::vector<std::string>{"a", "b:int"}));
  ASSERT_EQ(node(g, "lines").slots.writes.size(), 2u);
  EXPECT_EQ(node(g, "lines").slots.writes[1].type, "int");
}

TEST_F(GraphTest, OverrideErrors) {
  const auto d = errors(
      yaml(kChain),
      {parse_override("segmnt.iterations=3"), parse_override("segment.iteratons=3"),
       parse_override("segment.inlier_distance=5"), parse_override("segment.iterations=many")});
  ASSERT_EQ(d.size(), 4u) << dump(d);
  EXPECT_EQ(d[0].str(),
            "--set 'segmnt.iterations=3': error: unknown node 'segmnt' (did you mean 'segment'?); "
            "nodes: source, segment, lines");
  EXPECT_EQ(d[1].str(),
            "--set 'segment.iteratons=3': error: node 'segment': unknown parameter 'iteratons' "
            "(did you mean 'iterations'?)");
  EXPECT_EQ(
      d[2].str(),
      "--set 'segment.inlier_distance=5': error: node 'segment': parameter 'inlier_distance': "
      "5 is above the maximum 1");
  EXPECT_EQ(d[3].str(),
            "--set 'segment.iterations=many': error: node 'segment': parameter 'iterations': "
            "expected an integer, got 'many'");
  EXPECT_EQ(d[0].where.line, 0);
}

TEST_F(GraphTest, OverrideCanSupplyRequiredParam) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: saliency, plugin: probe, params: {writes: [saliency]}}
  - {name: threshold, plugin: threshold}
)"),
                             {parse_override("threshold.kernel=5")});
  EXPECT_EQ(node(g, "threshold").params.get_int("kernel"), 5);
}

// ---------------------------------------------------------------------------
// Defaults
// ---------------------------------------------------------------------------

TEST_F(GraphTest, LinearChainDefaultsAfterToPreviousNode) {
  const GraphConfig g = load_graph_string(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: probe}
  - {name: b, plugin: probe}
  - {name: c, plugin: probe}
sinks:
  - {name: out, plugin: map_writer}
)"),
                                          "graphs/my_graph.yaml", loader_);
  EXPECT_EQ(g.name, "my_graph");
  EXPECT_EQ(g.threads, 0);
  EXPECT_EQ(g.max_in_flight, 4);
  EXPECT_EQ(order(g), (std::vector<std::string>{"a", "b", "c", "out"}));
  EXPECT_EQ(node(g, "a").after, std::vector<std::string>{"source"});
  EXPECT_EQ(node(g, "b").after, std::vector<std::string>{"a"});
  EXPECT_EQ(node(g, "c").after, std::vector<std::string>{"b"});
  EXPECT_EQ(node(g, "out").after, std::vector<std::string>{"c"});
  EXPECT_TRUE(node(g, "out").is_sink);
  EXPECT_FALSE(node(g, "c").is_sink);
  EXPECT_EQ(g.source.name, "source");
  EXPECT_TRUE(g.source.after.empty());
}

TEST_F(GraphTest, SinksDefaultAfterEveryTerminalNode) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: probe}
  - {name: b, plugin: probe, after: source}
  - {name: c, plugin: probe, after: a}
sinks:
  - {name: out, plugin: map_writer}
  - {name: log, plugin: probe, after: a}
)"));
  EXPECT_EQ(node(g, "out").after, (std::vector<std::string>{"b", "c"}));
  EXPECT_EQ(node(g, "log").after, std::vector<std::string>{"a"});
}

TEST_F(GraphTest, SinksWithoutNodesFollowTheSource) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
sinks:
  - {name: out, plugin: map_writer}
)"));
  ASSERT_EQ(g.nodes.size(), 1u);
  EXPECT_EQ(g.nodes[0].after, std::vector<std::string>{"source"});
}

// ---------------------------------------------------------------------------
// A valid graph with a fan-out and a join
// ---------------------------------------------------------------------------

TEST_F(GraphTest, FanOutAndJoinLoads) {
  const GraphConfig g = load(yaml(R"(
name: demo
description: fan-out after segmentation, joined by the threshold
threads: 3
max_in_flight: 6
source: {plugin: synthetic_scene, params: {width: 320}}
nodes:
  - name: segment
    plugin: ground_ransac
    params: {iterations: 50}
  - name: threshold
    plugin: threshold
    after: [saliency, hough]
    params: {kernel: 3}
  - {name: hough, plugin: probe, after: segment, params: {reads: [floor_mask], writes: [line_mask]}}
  - {name: saliency, plugin: probe, after: segment, params: {reads: [image, floor_mask], writes: [saliency]}}
sinks:
  - {name: writer, plugin: map_writer}
)"));
  EXPECT_EQ(g.name, "demo");
  EXPECT_EQ(g.description, "fan-out after segmentation, joined by the threshold");
  EXPECT_EQ(g.threads, 3);
  EXPECT_EQ(g.max_in_flight, 6);
  // Topological, otherwise file order.
  EXPECT_EQ(order(g),
            (std::vector<std::string>{"segment", "hough", "saliency", "threshold", "writer"}));
  EXPECT_EQ(node(g, "threshold").after, (std::vector<std::string>{"saliency", "hough"}));
  EXPECT_EQ(node(g, "writer").after, std::vector<std::string>{"threshold"});

  // Effective parameters: file values over defaults.
  const NodeConfig& segment = node(g, "segment");
  EXPECT_EQ(segment.plugin, "ground_ransac");
  ASSERT_NE(segment.spec, nullptr);
  EXPECT_EQ(segment.spec->name, "ground_ransac");
  EXPECT_EQ(segment.params.get_int("iterations"), 50);
  EXPECT_DOUBLE_EQ(segment.params.get_double("inlier_distance"), 0.05);
  EXPECT_EQ(segment.params.get_string("mode"), "fast");
  EXPECT_EQ(segment.where.line, 7);
  EXPECT_EQ(segment.where.column, 5);
  EXPECT_DOUBLE_EQ(node(g, "threshold").params.get_double("dirt_threshold"), 0.5);
  EXPECT_EQ(node(g, "threshold").params.get_int("kernel"), 3);
  EXPECT_EQ(g.source.plugin, "synthetic_scene");
  EXPECT_EQ(g.source.params.get_int("width"), 320);
  EXPECT_EQ(g.source.params.get_string("path"), "");
  ASSERT_EQ(node(g, "saliency").slots.writes.size(), 1u);
  EXPECT_EQ(node(g, "saliency").slots.writes[0].name, "saliency");
}

TEST_F(GraphTest, IntegersAreAcceptedForDoubles) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac, params: {inlier_distance: 1}}
)"));
  const ParamValue& v = node(g, "segment").params.at("inlier_distance");
  ASSERT_TRUE(std::holds_alternative<double>(v));
  EXPECT_EQ(std::get<double>(v), 1.0);
}

// ---------------------------------------------------------------------------
// Files and plugin_path
// ---------------------------------------------------------------------------

TEST_F(GraphTest, FileWithPluginPath) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dirtflow_graph_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "plugins");
  const auto file = dir / "chain.yaml";
  {
    std::ofstream out(file);
    out << "plugin_path: [plugins, missing]\nsource: {plugin: synthetic_scene}\n";
  }
  try {
    load_graph_file(file, loader_);
    ADD_FAILURE() << "missing plugin folder accepted";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    const Diagnostic& d = e.diagnostics()[0];
    EXPECT_THAT(d.message, HasSubstr("plugin folder 'missing' not found"));
    EXPECT_EQ(d.where.file, file.string());
    EXPECT_EQ(d.where.line, 1);
    EXPECT_EQ(d.where.column, 24);
  }
  {
    std::ofstream out(file);
    out << "plugin_path: plugins\nsource: {plugin: synthetic_scene}\n";
  }
  const GraphConfig g = load_graph_file(file, loader_);
  EXPECT_EQ(g.name, "chain");
  EXPECT_EQ(g.file, file);
  ASSERT_EQ(g.plugin_path.size(), 1u);
  EXPECT_EQ(g.plugin_path[0], dir / "plugins");
  std::filesystem::remove_all(dir);

  try {
    load_graph_file(dir / "nope.yaml", loader_);
    ADD_FAILURE() << "missing file accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nope.yaml: error: the graph file does not exist"));
  }
}

TEST_F(GraphTest, OnlyARegularGraphFileOfASensibleSizeIsRead) {
  // /dev/zero grew to 16.8 GB, a folder read as an empty graph, a FIFO would hang.
  auto message = [&](const std::filesystem::path& file) -> std::string {
    try {
      load_graph_file(file, loader_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_THAT(message("/dev/zero"), HasSubstr("/dev/zero: error: is not a regular file"));
  const auto dir =
      std::filesystem::temp_directory_path() / ("graph_file_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "folder.yaml");
  EXPECT_THAT(message(dir / "folder.yaml"), HasSubstr("folder.yaml: error: is a folder"));
  ASSERT_EQ(::mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);
  EXPECT_THAT(message(dir / "fifo.yaml"), HasSubstr("fifo.yaml: error: is not a regular file"));
  {
    std::ofstream big(dir / "big.yaml");
    const std::string line = "# " + std::string(1000, 'x') + "\n";
    for (int i = 0; i < 5000; ++i) big << line;  // 5 MB of comments
  }
  EXPECT_THAT(message(dir / "big.yaml"),
              HasSubstr("big.yaml: error: the graph file is 5015000 bytes; more than 4194304"));
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------
// --input
// ---------------------------------------------------------------------------

TEST_F(GraphTest, ReplaceSourceForInput) {
  GraphConfig g = load(yaml(kChain));
  replace_source_for_input(g, registry_, "/data/run1.bag");
  EXPECT_EQ(g.source.name, "source");
  EXPECT_EQ(g.source.plugin, "bag_reader");
  ASSERT_NE(g.source.spec, nullptr);
  EXPECT_EQ(g.source.params.get_string("bag"), "/data/run1.bag");
  ASSERT_EQ(g.source.slots.writes.size(), 1u);

  replace_source_for_input(g, registry_, "/data/office.seq");
  EXPECT_EQ(g.source.plugin, "folder_reader");
  EXPECT_EQ(g.source.params.get_string("path"), "/data/office.seq");
  EXPECT_DOUBLE_EQ(g.source.params.get_double("scale"), 1.0);  // defaults merged
}

TEST_F(GraphTest, ReplaceSourceForInputErrors) {
  GraphConfig g = load(yaml(kChain));
  try {
    replace_source_for_input(g, registry_, "/data/notes.txt");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--input '/data/notes.txt': error: no source plugin reads '/data/notes.txt' (it does "
              "not exist); sources: "
              "bag_reader, empty_source, folder_reader, synthetic_scene");
  }
  EXPECT_EQ(g.source.plugin, "synthetic_scene");  // unchanged

  // A source that does not write what the graph reads is refused.
  try {
    replace_source_for_input(g, registry_, "/data/x.empty");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("node 'segment' reads slot 'image' (cv::Mat) but no upstream node "
                          "writes it (with source 'empty_source' chosen for --input)"));
  }
  EXPECT_EQ(g.source.plugin, "synthetic_scene");
}

}  // namespace
}  // namespace dirtflow

namespace dirtflow {
namespace {

// `--set source.*` with an --input that switches the source plugin: applied to the new source
// when it has the parameter, an error naming the override when it has not (never dropped).
TEST_F(GraphTest, ReplaceSourceForInputKeepsSourceOverrides) {
  const std::vector<ParamOverride> kept = {parse_override("source.scale=2.5")};
  GraphConfig g = load(yaml(kChain));
  replace_source_for_input(g, registry_, "/data/office.seq", kept);
  EXPECT_EQ(g.source.plugin, "folder_reader");
  EXPECT_DOUBLE_EQ(g.source.params.get_double("scale"), 2.5);
  EXPECT_EQ(g.source.params.get_string("path"), "/data/office.seq");

  // The graph's synthetic_scene has `width`; the folder reader has not.
  const std::vector<ParamOverride> lost = {parse_override("source.width=320")};
  GraphConfig h = load(yaml(kChain), lost);
  EXPECT_EQ(h.source.params.get_int("width"), 320);
  try {
    replace_source_for_input(h, registry_, "/data/office.seq", lost);
    ADD_FAILURE() << "source.width dropped silently";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("--set 'source.width=320': error: source plugin 'folder_reader' "
                          "(chosen for --input '/data/office.seq') has no parameter 'width'"));
    EXPECT_THAT(e.what(), HasSubstr("parameters: path, scale"));
  }
  EXPECT_EQ(h.source.plugin, "synthetic_scene");  // unchanged

  const std::vector<ParamOverride> bad = {parse_override("source.scale=big")};
  GraphConfig k = load(yaml(kChain));
  try {
    replace_source_for_input(k, registry_, "/data/office.seq", bad);
    ADD_FAILURE() << "bad value accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr("--set 'source.scale=big': error: source 'folder_reader': parameter 'scale'"));
  }
}

}  // namespace
}  // namespace dirtflow

namespace dirtflow {
namespace {

// ---------------------------------------------------------------------------
// Run-scoped values (SlotContract::scene_* / finish_*), checked like slots
// ---------------------------------------------------------------------------

// A node whose run-scoped values come from its parameters ("name" or "name:type");
// registered by the tests that need it.
PluginSpec run_probe_spec() {
  PluginSpec s;
  s.name = "run_probe";
  s.create_node = no_node;
  s.params = {ParamSpec::strings("scene_reads", {}), ParamSpec::strings("scene_provides", {}),
              ParamSpec::strings("finish_reads", {}), ParamSpec::strings("finish_provides", {})};
  s.contract = [](const Params& p) {
    SlotContract c;
    for (const auto& v : p.get_strings("scene_reads")) c.scene_reads.push_back(slot_from(v));
    for (const auto& v : p.get_strings("scene_provides")) c.scene_provides.push_back(slot_from(v));
    for (const auto& v : p.get_strings("finish_reads")) c.finish_reads.push_back(slot_from(v));
    for (const auto& v : p.get_strings("finish_provides"))
      c.finish_provides.push_back(slot_from(v));
    return c;
  };
  return s;
}

// Publishes a "final_map" when it finishes, as dirt_map publishes its map.
PluginSpec final_map_spec() {
  PluginSpec s;
  s.name = "final_map";
  s.create_node = no_node;
  s.slots.finish_provides = {{"final_map", "cv::Mat"}};
  return s;
}

class RunValuesTest : public GraphTest {
 protected:
  RunValuesTest() {
    registry_.add(run_probe_spec());
    registry_.add(final_map_spec());
  }
};

TEST_F(RunValuesTest, AValueNeededAtTheEndThatNothingPublishesIsAnError) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
sinks:
  - {name: map_out, plugin: run_probe, params: {finish_reads: [final_map]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_EQ(d[0].str(),
            "test.yaml:5:5: error: sink 'map_out' needs the run value 'final_map' (cv::Mat) at the "
            "end of the run, but no upstream node publishes it; add a node that does (plugin "
            "final_map)");
}

TEST_F(RunValuesTest, PublishedUpstreamInTimeValidates) {
  const GraphConfig g = load(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
  - {name: map, plugin: final_map}
  - {name: td, plugin: run_probe, params: {scene_provides: [t_d]}}
sinks:
  - {name: map_out, plugin: run_probe, params: {finish_reads: [final_map, t_d], scene_reads: [t_d]}}
)"));
  EXPECT_EQ(node(g, "map_out").slots.finish_reads.size(), 2u);
  EXPECT_EQ(node(g, "map").slots.finish_provides.size(), 1u);
}

TEST_F(RunValuesTest, APublisherThatIsNotUpstreamIsNamed) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
  - {name: map, plugin: final_map, after: [source]}
sinks:
  - {name: map_out, plugin: run_probe, after: [segment], params: {finish_reads: [final_map]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d,
               "sink 'map_out' needs the run value 'final_map' (cv::Mat) at the end of the run, "
               "but no upstream node publishes it; 'map' publishes it but is not upstream; add "
               "it to 'after'",
               6, 5);
}

TEST_F(RunValuesTest, AValuePublishedAtTheEndIsTooLateForTheStart) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: map, plugin: final_map}
  - {name: user, plugin: run_probe, params: {scene_reads: [final_map]}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  expect_error(d,
               "node 'user' needs the run value 'final_map' (cv::Mat) from the start of the "
               "run, but no upstream node publishes it; 'map' publishes it only when the run "
               "ends",
               4, 5);
}

TEST_F(RunValuesTest, TwoPublishersAndATypeMismatchAreErrors) {
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: run_probe, params: {scene_provides: ["t_d:double"]}}
  - {name: b, plugin: run_probe, params: {scene_provides: ["t_d:double"]}}
  - {name: c, plugin: run_probe, params: {scene_reads: ["t_d:float"]}}
)"));
  expect_error(d,
               "node 'b' and node 'a' both publish the run value 't_d'; one would overwrite "
               "the other, so keep one",
               4, 5);
  expect_error(d, "node 'c' reads the run value 't_d' as float but 'a' publishes it as double", 5,
               5);
}

// ---------------------------------------------------------------------------
// Retired parameters say where their fact lives now
// ---------------------------------------------------------------------------

TEST_F(GraphTest, ARetiredParameterSaysWhereItsValueLivesNow) {
  PluginSpec s;
  s.name = "labelled_writer";
  s.kind = PluginKind::kSink;
  s.create_node = no_node;
  s.retired_params = {{"label", "the label comes from the threshold node"}};
  registry_.add(std::move(s));
  const auto d = errors(yaml(R"(
source: {plugin: synthetic_scene}
sinks:
  - {name: out, plugin: labelled_writer, params: {label: "0.15"}}
)"));
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_EQ(d[0].str(),
            "test.yaml:3:51: error: sink 'out': parameter 'label' of plugin "
            "'labelled_writer' was removed: the label comes from the threshold node");
  const auto o = errors(
      yaml("source: {plugin: synthetic_scene}\nsinks: [{name: out, plugin: labelled_writer}]\n"),
      {parse_override("out.label=0.2")});
  ASSERT_EQ(o.size(), 1u) << dump(o);
  EXPECT_THAT(o[0].str(), HasSubstr("--set 'out.label=0.2': error: sink 'out': parameter 'label' "
                                    "of plugin 'labelled_writer' was removed"));
}

// ---------------------------------------------------------------------------
// Graphs changed after loading are validated again, source check included
// ---------------------------------------------------------------------------

TEST_F(GraphTest, ReplaceSourceForInputRunsTheSourcesOwnCheck) {
  PluginSpec s = source_spec("topic_bag", ".tbag", "path", {{"image", "cv::Mat"}});
  s.params = {ParamSpec::string("path", ""), ParamSpec::string("topic", "/points")};
  s.check = [](const Params& p) {
    return p.get_string("topic").empty() ? std::string("topic must not be empty") : std::string();
  };
  registry_.add(std::move(s));
  GraphConfig g = load(yaml(kChain));
  try {
    replace_source_for_input(g, registry_, "/data/x.tbag", {parse_override("source.topic=\"\"")});
    ADD_FAILURE() << "an empty topic passed";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].str(),
              "--input '/data/x.tbag': error: source: topic must not be empty");
  }
  EXPECT_EQ(g.source.plugin, "synthetic_scene");  // unchanged
  replace_source_for_input(g, registry_, "/data/x.tbag", {parse_override("source.topic=/cloud")});
  EXPECT_EQ(g.source.plugin, "topic_bag");
  EXPECT_EQ(g.source.params.get_string("topic"), "/cloud");
}

TEST_F(GraphTest, ValidateGraphChecksARewrittenGraphLikeAFile) {
  GraphConfig g = load(yaml(kChain));
  EXPECT_NO_THROW(validate_graph(g, registry_));
  // A rewrite that leaves a read unwritten, and one that drops a required value.
  for (auto& n : g.nodes)
    if (n.name == "lines") n.params.set("reads", std::vector<std::string>{"no_such_slot"});
  try {
    validate_graph(g, registry_);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].str(),
              "test.yaml:4:5: error: node 'lines' reads slot "
              "'no_such_slot' (cv::Mat) but no upstream node writes it");
  }
  NodeConfig threshold;
  threshold.name = "t";
  threshold.plugin = "threshold";
  threshold.spec = registry_.find("threshold");
  threshold.params = Params::defaults(threshold.spec->params);
  const auto d = validate_node(threshold);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].message, "node 't': missing required parameter 'kernel' (int)");
}

}  // namespace
}  // namespace dirtflow

namespace dirtflow {
namespace {

// ---------------------------------------------------------------------------
// GraphEdit: every rewrite of a loaded graph
// ---------------------------------------------------------------------------

std::vector<Diagnostic> finish_errors(GraphEdit& edit) {
  try {
    edit.finish();
  } catch (const ConfigError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "the edit was accepted";
  return {};
}

// A --set given to a GraphEdit is judged and reported exactly as the same --set given while
// the file is read.
TEST_F(GraphTest, GraphEditReportsASetLikeTheReader) {
  const std::vector<ParamOverride> sets = {
      parse_override("segmnt.iterations=3"), parse_override("segment.iteratons=3"),
      parse_override("segment.inlier_distance=5"), parse_override("segment.iterations=many")};
  const std::vector<Diagnostic> read = errors(yaml(kChain), sets);
  GraphEdit edit(load(yaml(kChain)), registry_);
  for (const auto& o : sets) edit.apply(o);
  const std::vector<Diagnostic> edited = finish_errors(edit);
  ASSERT_EQ(edited.size(), 4u) << dump(edited);
  ASSERT_EQ(read.size(), edited.size()) << dump(read) << dump(edited);
  for (std::size_t i = 0; i < read.size(); ++i) EXPECT_EQ(edited[i].str(), read[i].str());
  EXPECT_EQ(
      edited[2].str(),
      "--set 'segment.inlier_distance=5': error: node 'segment': parameter 'inlier_distance': "
      "5 is above the maximum 1");
}

// An edit changes what it names and nothing else: every other value of every node stays.
TEST_F(GraphTest, GraphEditKeepsEveryOtherParameter) {
  const GraphConfig before = load(
      yaml(kChain), {parse_override("segment.iterations=7"), parse_override("segment.mode=exact"),
                     parse_override("source.width=320")});
  GraphEdit edit(before, registry_);
  edit.set_param("segment", "inlier_distance", "0.3", {"test", 0, 0});
  const GraphConfig after = edit.finish();
  EXPECT_DOUBLE_EQ(node(after, "segment").params.get_double("inlier_distance"), 0.3);
  std::map<std::string, ParamValue> expected = node(before, "segment").params.values();
  expected["inlier_distance"] = 0.3;
  EXPECT_EQ(node(after, "segment").params.values(), expected);
  EXPECT_EQ(node(after, "segment").params.get_int("iterations"), 7);
  EXPECT_EQ(node(after, "lines").params.values(), node(before, "lines").params.values());
  EXPECT_EQ(after.source.params.values(), before.source.params.values());
  EXPECT_EQ(order(after), order(before));
}

// A value the schema accepts can still break the graph: finish() runs the slot checks.
TEST_F(GraphTest, GraphEditValidatesTheWholeGraph) {
  GraphEdit edit(load(yaml(kChain)), registry_);
  edit.set_param("lines", "reads", "[no_such_slot]", {"--sweep 'lines.reads'", 0, 0});
  const std::vector<Diagnostic> d = finish_errors(edit);
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_THAT(d[0].str(), HasSubstr("error: node 'lines' reads slot 'no_such_slot' (cv::Mat) but "
                                    "no upstream node writes it"));
  EXPECT_EQ(d[0].where.file, "test.yaml");  // at the node in the file
  EXPECT_EQ(d[0].where.line, 4);

  // A computed value is checked against the schema too, at the node.
  GraphEdit computed(load(yaml(kChain)), registry_);
  computed.set_value("segment", "iterations", std::int64_t{0});
  const std::vector<Diagnostic> c = finish_errors(computed);
  ASSERT_EQ(c.size(), 1u) << dump(c);
  EXPECT_THAT(c[0].str(), HasSubstr("error: node 'segment': parameter 'iterations': 0 is below "
                                    "the minimum 1"));
  EXPECT_EQ(c[0].where.line, 3);

  // A value read from elsewhere (a ROS private parameter) is refused where it came from.
  GraphEdit from_elsewhere(load(yaml(kChain)), registry_);
  from_elsewhere.set_value("segment", "iterations", std::int64_t{0},
                           SourceLocation{"~iterations", 0, 0});
  const std::vector<Diagnostic> e = finish_errors(from_elsewhere);
  ASSERT_EQ(e.size(), 1u) << dump(e);
  EXPECT_EQ(e[0].where.file, "~iterations");
  EXPECT_THAT(e[0].str(), HasSubstr("~iterations: error: node 'segment': parameter 'iterations': "
                                    "0 is below the minimum 1"));
}

// A source swapped by plugin name runs that plugin's own check when the graph is finished.
TEST_F(GraphTest, GraphEditRunsTheNewSourcesCheck) {
  PluginSpec s = source_spec("topic_bag", ".tbag", "path", {{"image", "cv::Mat"}});
  s.params = {ParamSpec::string("path", ""), ParamSpec::string("topic", "/points")};
  s.check = [](const Params& p) {
    return p.get_string("topic").empty() ? std::string("topic must not be empty") : std::string();
  };
  registry_.add(std::move(s));
  GraphEdit edit(load(yaml(kChain)), registry_);
  edit.use_source("topic_bag", {"scene 'x'", 0, 0});
  edit.set_param("source", "topic", "\"\"", {"scene 'x'", 0, 0});
  const std::vector<Diagnostic> d = finish_errors(edit);
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_THAT(d[0].str(), HasSubstr("error: source: topic must not be empty"));

  GraphEdit not_a_source(load(yaml(kChain)), registry_);
  not_a_source.use_source("threshold", {"scene 'x'", 0, 0});
  const std::vector<Diagnostic> n = finish_errors(not_a_source);
  ASSERT_EQ(n.size(), 1u) << dump(n);
  EXPECT_EQ(n[0].str(), "scene 'x': error: plugin 'threshold' is a stage, not a source");
}

// Replacing nodes drops what read their output; the replacement is validated in their place.
TEST_F(GraphTest, GraphEditReplacesNodesAndTheirDownstream) {
  const char* graph = R"(
source: {plugin: synthetic_scene}
nodes:
  - {name: segment, plugin: ground_ransac}
  - {name: lines, plugin: probe, params: {reads: [floor_mask], writes: [line_mask]}}
  - {name: after_lines, plugin: probe, params: {reads: [line_mask]}}
  - {name: side, plugin: probe, after: [source], params: {reads: [image]}}
sinks:
  - {name: out, plugin: map_writer}
)";
  GraphEdit edit(load(yaml(graph)), registry_);
  NodeConfig replacement = edit.new_node("segment", "probe");
  replacement.after = {"source"};
  replacement.params.set("reads", std::vector<std::string>{"image"});
  replacement.params.set("writes", std::vector<std::string>{"floor_mask"});
  edit.remove_sinks();
  edit.replace_nodes({"segment", "lines"}, replacement);
  const GraphConfig g = edit.finish();
  EXPECT_EQ(order(g), (std::vector<std::string>{"segment", "side"}));
  EXPECT_EQ(node(g, "segment").plugin, "probe");
  ASSERT_EQ(node(g, "segment").slots.writes.size(), 1u);  // the contract for its parameters
  EXPECT_EQ(node(g, "segment").slots.writes[0].name, "floor_mask");

  // A replacement that reads what nothing upstream of it writes is refused, and the graph
  // with several nodes of one plugin has no "the" node of that plugin.
  GraphEdit broken(load(yaml(graph)), registry_);
  NodeConfig reads_too_early = broken.new_node("segment", "probe");
  reads_too_early.after = {"source"};
  reads_too_early.params.set("reads", std::vector<std::string>{"floor_mask"});
  broken.replace_nodes({"segment"}, reads_too_early);
  const std::vector<Diagnostic> d = finish_errors(broken);
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_THAT(d[0].message, HasSubstr("node 'segment' reads slot 'floor_mask' (cv::Mat) but no "
                                      "upstream node writes it"));
  try {
    broken.only_node_of_plugin("probe");
    ADD_FAILURE() << "picked one of several probes";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("error: graph test has 2 probe nodes (segment, side); this "
                                    "needs exactly one"));
  }
  EXPECT_THROW(broken.new_node("x", "no_such_plugin"), ConfigError);
}

}  // namespace
}  // namespace dirtflow
