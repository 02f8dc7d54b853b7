#include <dirtflow/plugin.h>

#include <algorithm>
#include <cctype>

namespace dirtflow {

// Out-of-line virtual destructors: the vtables and typeinfo of these classes
// live in libdirtflow_core.so only, so dynamic_cast works across plugins.
Node::~Node() = default;
void Node::finish() {}
Source::~Source() = default;
std::optional<std::size_t> Source::size_hint() const { return std::nullopt; }
std::vector<std::string> Source::report() const { return {}; }

const char* to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::kSource:
      return "source";
    case PluginKind::kStage:
      return "stage";
    case PluginKind::kSink:
      return "sink";
  }
  return "?";
}

Registry::Registry() = default;
Registry::~Registry() = default;

namespace {
bool is_snake_case(const std::string& s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::islower(static_cast<unsigned char>(c)) ||
           std::isdigit(static_cast<unsigned char>(c)) || c == '_';
  });
}
}  // namespace

void Registry::add(PluginSpec spec) {
  const std::string where = current_library_.empty() ? "" : " (from " + current_library_ + ")";
  if (!is_snake_case(spec.name))
    throw PluginError("plugin name '" + spec.name + "' is not snake_case" + where);
  if (const PluginSpec* existing = find(spec.name)) {
    throw PluginError("duplicate plugin name '" + spec.name + "'" + where + ": already registered" +
                      (existing->library.empty() ? "" : " by " + existing->library));
  }
  if (spec.kind == PluginKind::kSource ? !spec.create_source : !spec.create_node)
    throw PluginError("plugin '" + spec.name + "'" + where + " has no factory for its kind " +
                      to_string(spec.kind));
  for (std::size_t i = 0; i < spec.params.size(); ++i) {
    const ParamSpec& p = spec.params[i];
    if (!is_snake_case(p.name))
      throw PluginError("plugin '" + spec.name + "': parameter name '" + p.name +
                        "' is not snake_case");
    for (std::size_t j = 0; j < i; ++j)
      if (spec.params[j].name == p.name)
        throw PluginError("plugin '" + spec.name + "': parameter '" + p.name + "' declared twice");
    if (p.default_value) {
      if (auto err = p.check(*p.default_value); !err.empty())
        throw PluginError("plugin '" + spec.name + "': default of parameter '" + p.name +
                          "': " + err);
    }
  }
  if (spec.library.empty()) spec.library = current_library_;
  specs_.push_back(std::make_unique<PluginSpec>(std::move(spec)));
}

const PluginSpec* Registry::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s->name == name) return s.get();
  return nullptr;
}

std::vector<const PluginSpec*> Registry::all() const {
  std::vector<const PluginSpec*> out;
  for (const auto& s : specs_) out.push_back(s.get());
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->name < b->name; });
  return out;
}

void Registry::truncate(std::size_t count) {
  if (count < specs_.size()) specs_.resize(count);
  // Commands and input lists of a library whose register function threw go with it.
  input_lists_.erase(std::remove_if(input_lists_.begin(), input_lists_.end(),
                                    [&](const auto& l) {
                                      return !current_library_.empty() &&
                                             l->library == current_library_;
                                    }),
                     input_lists_.end());
  commands_.erase(std::remove_if(commands_.begin(), commands_.end(),
                                 [&](const auto& c) {
                                   return !current_library_.empty() &&
                                          c->library == current_library_;
                                 }),
                  commands_.end());
}

void Registry::add_command(CommandSpec command) {
  static const char* const kBuiltIn[] = {"run", "validate", "plugins", "describe", "help"};
  for (const char* b : kBuiltIn)
    if (command.name == b) throw PluginError("command '" + command.name + "' is built in");
  if (!is_snake_case(command.name) || !command.run)
    throw PluginError("command '" + command.name + "' needs a snake_case name and a run function");
  if (const CommandSpec* existing = find_command(command.name))
    throw PluginError("duplicate command '" + command.name + "'" +
                      (current_library_.empty() ? "" : " (from " + current_library_ + ")") +
                      ": already registered by " + existing->library);
  if (command.library.empty()) command.library = current_library_;
  commands_.push_back(std::make_unique<CommandSpec>(std::move(command)));
}

void Registry::add_input_list(InputListSpec spec) {
  if (!spec.accepts || !spec.expand)
    throw PluginError("input list '" + spec.name + "' needs accepts and expand functions");
  for (const auto& l : input_lists_)
    if (l->name == spec.name)
      throw PluginError("duplicate input list '" + spec.name + "': already registered by " +
                        l->library);
  if (spec.library.empty()) spec.library = current_library_;
  input_lists_.push_back(std::make_unique<InputListSpec>(std::move(spec)));
}

const InputListSpec* Registry::input_list_for(const std::filesystem::path& path) const {
  for (const auto& l : input_lists_) {
    try {
      if (l->accepts(path)) return l.get();
    } catch (...) {
      // A probe that throws just does not accept the path.
    }
  }
  return nullptr;
}

const CommandSpec* Registry::find_command(const std::string& name) const {
  for (const auto& c : commands_)
    if (c->name == name) return c.get();
  return nullptr;
}

std::vector<const CommandSpec*> Registry::commands() const {
  std::vector<const CommandSpec*> out;
  for (const auto& c : commands_) out.push_back(c.get());
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->name < b->name; });
  return out;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto* s : all()) out.push_back(s->name);
  return out;
}

}  // namespace dirtflow
