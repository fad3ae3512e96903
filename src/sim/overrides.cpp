// Scenario loading: --set KEY=VALUE overrides, applied to the parsed document
// before validation, each new node remembered for located messages.
#include "eostab/io/parse.hpp"
#include "eostab/io/text.hpp"
#include "eostab/sim/key_path.hpp"
#include "scenario_internal.hpp"

namespace eostab::detail {

namespace {

std::string toml_quote(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

[[noreturn]] void bad_set(const std::string& arg, const std::string& msg) {
  throw ScenarioError("--set " + arg, 0, 0, "", msg);
}

void check_key(const std::string& arg, const Section& s, const std::string& key) {
  if (schema::find(s, key) != nullptr) return;
  for (const std::string& sub : s.subtables)
    if (sub == key) return;
  std::vector<std::string> known;
  for (const Param& p : s.params) known.push_back(p.key);
  const std::string hint = schema::suggest(key, known);
  bad_set(arg, "unknown key \"" + key + "\" in " + (s.path.empty() ? std::string("the top level") : s.title) +
                   (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
}

toml::table& ensure_table(toml::table& parent, const std::string& key, const std::string& arg) {
  toml::node* n = parent.get(key);
  if (n == nullptr) {
    parent.insert(key, toml::table{});
    n = parent.get(key);
    t_set_nodes[n] = arg;
  }
  if (!n->is_table()) bad_set(arg, "\"" + key + "\" is not a table in the scenario");
  return *n->as_table();
}

}  // namespace

void apply_override(toml::table& root, const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) bad_set(arg, "expected KEY=VALUE");
  const std::string key = arg.substr(0, eq);
  const std::string value_text = arg.substr(eq + 1);
  // The value as TOML (number, bool, quoted string), else as a bare string.
  toml::table parsed;
  try {
    io::check_toml_depth("v = " + value_text, "--set " + arg);
  } catch (const ScenarioError&) {
    bad_set(arg, "cannot read the value: nested deeper than " + std::to_string(io::kMaxTomlDepth) + " levels");
  }
  try {
    parsed = toml::parse("v = " + value_text, "--set " + arg);
  } catch (const toml::parse_error&) {
    try {
      parsed = toml::parse("v = " + toml_quote(value_text), "--set " + arg);
    } catch (const toml::parse_error& e) {
      bad_set(arg, "cannot read the value: " + std::string(e.description()));
    }
  }
  // One value, nothing after it: "5\n[evil]\nx=1" parses as v = 5 and a
  // table [evil], and the table would be silently dropped.
  if (parsed.size() != 1 || parsed.get("v") == nullptr)
    bad_set(arg, "expected one value after \"" + key + "=\"; the text holds more TOML after it (a line break?), "
                 "which is refused rather than dropped: give one KEY=VALUE per --set");
  const std::vector<std::string> seg = split_key_path(key);
  for (const std::string& sgm : seg)
    if (sgm.empty()) bad_set(arg, "empty component in key \"" + key + "\"");
  toml::table* target = &root;
  const Section* sec = nullptr;
  std::string leaf;
  if (seg[0] == "controller" || seg[0] == "disturbance") {
    // controller.NAME.yaw.KEY / controller.NAME.pitch.KEY: a two-axis gimbal's per-axis gains.
    const bool per_axis = seg[0] == "controller" && seg.size() == 4 && (seg[2] == "yaw" || seg[2] == "pitch");
    if (seg.size() != 3 && !per_axis)
      bad_set(arg, "expected " + seg[0] + (seg[0] == "controller" ? ".NAME.KEY (or .NAME.yaw.KEY, .NAME.pitch.KEY)" : ".INDEX.KEY"));
    toml::node* an = root.get(seg[0]);
    if (an == nullptr || an->as_array() == nullptr) bad_set(arg, "the scenario has no [[" + seg[0] + "]]");
    std::string have;
    toml::table* found = find_entry(root, seg[0], seg[1], &have);
    if (found == nullptr) bad_set(arg, "no " + seg[0] + " \"" + seg[1] + "\" in the scenario (have: " + have + ")");
    const std::string type = entry_type(*found);
    bool known_type = false;
    for (const auto& ty : schema::types_of(seg[0])) known_type = known_type || ty == type;
    if (known_type) sec = &schema::section(seg[0] + "." + type);
    target = per_axis ? &ensure_table(*found, seg[2], arg) : found;
    leaf = seg.back();
  } else if (seg.size() == 1) {
    sec = &schema::section("");
    leaf = seg[0];
  } else {
    std::string path = seg[0];
    for (std::size_t i = 1; i + 1 < seg.size(); ++i) path += "." + seg[i];
    // axis.yaw.SECTION.KEY: the axis's own reference, friction, sensors, actuator, actual plant.
    std::string lookup = path;
    const toml::table* holder = &root;
    for (const char* ax : {"axis.yaw.", "axis.pitch."})
      if (path.rfind(ax, 0) == 0) {
        lookup = path.substr(std::string(ax).size());
        if (lookup == "actual") lookup = "plant.actual";
        const toml::node* axes = root.get("axis");
        const toml::node* at = axes != nullptr && axes->is_table() ? axes->as_table()->get(seg[1]) : nullptr;
        holder = at != nullptr && at->is_table() ? at->as_table() : nullptr;
      }
    if (lookup == "reference") {
      const toml::node* rt = holder != nullptr ? holder->get("reference") : nullptr;
      std::string type = "step";
      if (rt && rt->is_table() && rt->as_table()->get("type") && rt->as_table()->get("type")->is_string())
        type = *rt->as_table()->get("type")->value<std::string>();
      bool known_type = false;
      for (const auto& ty : schema::types_of("reference")) known_type = known_type || ty == type;
      if (known_type) sec = &schema::section("reference." + type);
    } else {
      for (const Section& s : schema::sections())
        if (s.path == lookup) sec = &s;
      if (sec == nullptr) {
        std::vector<std::string> paths;
        for (const Section& s : schema::sections())
          if (!s.path.empty() && s.path.find('.') == std::string::npos) paths.push_back(s.path);
        paths.push_back("reference");
        paths.push_back("controller");
        paths.push_back("disturbance");
        const std::string hint = schema::suggest(seg[0], paths);
        bad_set(arg, "unknown section \"" + path + "\"" + (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
      }
    }
    for (std::size_t i = 0; i + 1 < seg.size(); ++i) target = &ensure_table(*target, seg[i], arg);
    leaf = seg.back();
  }
  if (sec != nullptr && !(leaf == "type")) check_key(arg, *sec, leaf);
  if (const toml::node* old = target->get(leaf)) t_set_nodes.erase(old);
  target->insert_or_assign(leaf, *parsed.get("v"));
  // Record the new node and everything inside it (an inline table or array).
  const auto record = [&arg](const toml::node& n, const auto& self) -> void {
    t_set_nodes[&n] = arg;
    if (const toml::table* t = n.as_table())
      for (auto&& [k, child] : *t) self(child, self);
    if (const toml::array* a = n.as_array())
      for (const toml::node& child : *a) self(child, self);
  };
  record(*target->get(leaf), record);
}

}  // namespace eostab::detail
