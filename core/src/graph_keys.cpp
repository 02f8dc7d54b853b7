// Duplicate keys and nesting depth of a graph file, found on yaml-cpp's event stream: yaml-cpp
// 0.7 keeps both pairs of a duplicated key and lookups return one of them silently, and it
// recurses once per level (graph_internal.h).
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <map>
#include <sstream>

#include "graph_internal.h"

namespace dirtflow::graph_internal {
namespace {

// ---------------------------------------------------------------------------
// Pass 2: duplicate keys and nesting depth, on the parser's event stream.
// ---------------------------------------------------------------------------

class DuplicateKeyFinder : public YAML::EventHandler {
 public:
  using Report = std::function<void(const YAML::Mark&, std::string)>;
  explicit DuplicateKeyFinder(Report report) : report_(std::move(report)) {}

  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { item(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { item(mark, nullptr); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    item(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    item(mark, nullptr);
    enter(mark, false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    item(mark, nullptr);
    enter(mark, true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Level {
    bool is_map = false;
    bool expect_key = true;
    std::map<std::string, YAML::Mark> keys;
  };

  void enter(const YAML::Mark& mark, bool is_map) {
    if (static_cast<int>(stack_.size()) >= kMaxGraphNesting) throw NestingTooDeep{mark};
    stack_.push_back(Level{is_map, true, {}});
  }

  // Every item of a map alternates key, value; a container item is toggled when it
  // starts, its own events go to its own level.
  void item(const YAML::Mark& mark, const std::string* scalar) {
    if (stack_.empty() || !stack_.back().is_map) return;
    Level& level = stack_.back();
    if (level.expect_key && scalar) {
      auto [it, inserted] = level.keys.emplace(*scalar, mark);
      if (!inserted)
        report_(mark, "duplicate key '" + *scalar + "' (first defined at line " +
                          std::to_string(it->second.line + 1) + ")");
    }
    level.expect_key = !level.expect_key;
  }

  Report report_;
  std::vector<Level> stack_;
};

}  // namespace

void find_duplicate_keys(const std::string& text,
                         const std::function<void(const YAML::Mark&, std::string)>& report) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DuplicateKeyFinder finder(report);
  parser.HandleNextDocument(finder);
}

}  // namespace dirtflow::graph_internal
