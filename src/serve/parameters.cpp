// eostab serve: the key table as JSON, and a scenario's tunable parameters
// with their sliders (eostab/serve/api.hpp). Everything the page shows about a
// key (unit, range, description, slider scale) comes from schema::sections(),
// the table behind `eostab list`; the page has no list of keys of its own.
#include <algorithm>
#include <cmath>

#include <toml++/toml.h>

#include "eostab/io/style.hpp"
#include "eostab/version.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/serve/api.hpp"

namespace eostab::serve {

namespace {

using nlohmann::json;
using schema::Param;
using schema::Section;
using schema::Type;

/// A key as the page shows it: the key table's own JSON (label, symbol, unit,
/// range, description, applies_when, ...), eostab/io/schema.hpp.
json param_json(const Param& p) { return schema::to_json(p); }

/// A number of a TOML node (integer or float), or nothing.
std::optional<double> number_of(const toml::node* n) {
  if (n == nullptr) return std::nullopt;
  if (n->is_floating_point()) return *n->value<double>();
  if (n->is_integer()) return static_cast<double>(*n->value<std::int64_t>());
  return std::nullopt;
}

const toml::table* table_at(const toml::table* parent, const char* key) {
  if (parent == nullptr) return nullptr;
  const toml::node* n = parent->get(key);
  return n != nullptr ? n->as_table() : nullptr;
}

/// One group of sliders: the keys of `sec` (numbers, choices, booleans) with
/// the values of `t` (nullptr: the section is absent, all defaults).
/// `inherited` gives the value of a key the section inherits ([plant.actual]).
json group_json(const std::string& id, const std::string& title, const std::string& kind, const Section& sec,
                const std::string& prefix, const toml::table* t, const toml::table* inherited = nullptr) {
  json params = json::array();
  for (const Param& p : sec.params) {
    if (p.type == Type::kString || p.key == "type") continue;  // names, files and types are the file's
    const toml::node* n = t != nullptr ? t->get(p.key) : nullptr;
    json e = param_json(p);
    e["set"] = prefix + "." + p.key;
    e["in_file"] = n != nullptr;
    if (p.type == Type::kChoice) {
      e["value"] = n != nullptr && n->is_string() ? *n->value<std::string>() : p.default_text;
    } else if (p.type == Type::kBool) {
      e["value"] = n != nullptr && n->is_boolean() ? *n->value<bool>() : p.default_value != 0.0;
    } else {
      std::optional<double> v = number_of(n);
      if (!v && inherited != nullptr) v = number_of(inherited->get(p.key));
      const double value = v.value_or(p.default_value);
      e["value"] = value;
      e["slider"] = slider_json(p, value);
    }
    params.push_back(std::move(e));
  }
  return json{{"id", id},
              {"title", title},
              {"kind", kind},
              {"section", sec.title},
              {"description", sec.description},
              {"params", std::move(params)}};
}

}  // namespace

nlohmann::json slider_json(const Param& p, double value) {
  double lo = 0, hi = 1, step = 0;
  std::string scale = "linear";
  const bool lo_finite = std::isfinite(p.min), hi_finite = std::isfinite(p.max);
  if (p.type == Type::kOddInteger) {
    lo = std::max(1.0, std::isfinite(p.min) ? p.min : 1.0);
    hi = std::max(9.0, 2.0 * value + 1.0);
    if (std::fmod(hi, 2.0) == 0.0) hi += 1.0;
    step = 2;
  } else if (p.type == Type::kInteger) {
    lo = lo_finite ? p.min : value - 10.0;
    hi = hi_finite && p.max - lo <= 64.0 ? p.max : std::max(lo + 10.0, 4.0 * std::fabs(value));
    step = 1;
  } else if (lo_finite && p.min == 0.0 && !hi_finite && value > 0.0) {
    // A gain or a physical constant, > 0 or >= 0: a decade either side, on a log scale.
    lo = value / 10.0;
    hi = value * 10.0;
    scale = "log";
  } else if (lo_finite && hi_finite) {
    const double margin = (p.max - p.min) * 1e-3;
    lo = p.min_open ? p.min + margin : p.min;
    hi = p.max_open ? p.max - margin : p.max;
  } else if (lo_finite) {  // >= min, at min now (a switch that is off, a time origin)
    lo = p.min_open ? p.min + 1e-6 : p.min;
    const double span = std::max({value - p.min, p.default_value - p.min, 1.0});
    hi = p.min + 4.0 * span;
  } else if (hi_finite) {
    hi = p.max_open ? p.max - 1e-6 : p.max;
    lo = p.max - 4.0 * std::max({p.max - value, 1.0});
  } else {  // any real: around the value
    const double span = std::max(2.0 * std::fabs(value), 1.0);
    lo = value - span;
    hi = value + span;
  }
  if (lo_finite) lo = std::max(lo, p.min);
  if (hi_finite) hi = std::min(hi, p.max);
  json j{{"min", lo}, {"max", hi}, {"scale", scale}};
  if (step > 0) j["step"] = step;
  else j["digits"] = 4;  // the page rounds slider values to 4 significant digits
  return j;
}

nlohmann::json schema_json(const Limits& limits) {
  json sections = json::array();
  for (const Section& s : schema::sections()) {
    json params = json::array();
    for (const Param& p : s.params) params.push_back(param_json(p));
    sections.push_back(
        {{"path", s.path}, {"title", s.title}, {"description", s.description}, {"params", std::move(params)}});
  }
  return json{{"sections", std::move(sections)},
              {"metrics", metric_columns_json()},
              {"limits",
               {{"max_body_bytes", limits.max_body_bytes},
                {"max_duration_s", limits.max_duration_s},
                {"max_steps", limits.max_steps},
                {"max_samples", limits.max_samples},
                {"max_controllers", limits.max_controllers},
                {"max_overrides", limits.max_overrides},
                {"min_points", limits.min_points},
                {"max_points", limits.max_points}}},
              {"version", eostab::version()}};
}

nlohmann::json parameters_json(const ScenarioInput& in, const Limits& limits) {
  // The whole text is validated first (the overrides are the page's, checked
  // with each simulation): after this the text parses and every table is known.
  ScenarioInput text_only = in;
  text_only.overrides.clear();
  const Scenario sc = load_checked(text_only, limits);
  const toml::table root = toml::parse(in.text, in.source);

  json groups = json::array();
  const toml::node* cn = root.get("controller");
  const toml::array* ctrls = cn != nullptr ? cn->as_array() : nullptr;
  for (std::size_t i = 0; i < sc.controllers.size(); ++i) {
    const ControllerSpec& c = sc.controllers[i];
    const toml::table* t = ctrls != nullptr && i < ctrls->size() ? ctrls->get(i)->as_table() : nullptr;
    groups.push_back(group_json("controller." + c.name, c.name, "controller", schema::section("controller." + c.type),
                                "controller." + c.name, t));
  }
  const toml::table* plant = table_at(&root, "plant");
  groups.push_back(group_json("plant", "plant", "plant", schema::section("plant"), "plant", plant));
  if (const toml::table* actual = table_at(plant, "actual"))
    groups.push_back(
        group_json("plant.actual", "true plant", "plant", schema::section("plant.actual"), "plant.actual", actual, plant));
  groups.push_back(
      group_json("friction", "friction", "plant", schema::section("friction"), "friction", table_at(&root, "friction")));
  const char* ref_type = sc.reference.kind == ReferenceKind::kSine   ? "sine"
                         : sc.reference.kind == ReferenceKind::kRamp ? "ramp"
                                                                     : "step";
  groups.push_back(group_json("reference", std::string("reference (") + ref_type + ")", "reference",
                              schema::section(std::string("reference.") + ref_type), "reference",
                              table_at(&root, "reference")));
  const toml::node* dn = root.get("disturbance");
  const toml::array* dists = dn != nullptr ? dn->as_array() : nullptr;
  for (std::size_t i = 0; dists != nullptr && i < dists->size(); ++i) {
    const toml::table* t = dists->get(i)->as_table();
    const toml::node* ty = t != nullptr ? t->get("type") : nullptr;
    const std::string type = ty != nullptr && ty->is_string() ? *ty->value<std::string>() : "";
    const std::string id = "disturbance." + std::to_string(i);
    groups.push_back(
        group_json(id, "disturbance " + std::to_string(i) + " (" + type + ")", "disturbance",
                   schema::section("disturbance." + type), id, t));
  }
  for (const char* name : {"sensors", "actuator", "base_motion"})
    if (const toml::table* t = table_at(&root, name))
      groups.push_back(group_json(name, name, "realism", schema::section(name), name, t));
  groups.push_back(
      group_json("metrics", "metrics", "metrics", schema::section("metrics"), "metrics", table_at(&root, "metrics")));
  // Each controller's colour and dash, as every CLI figure draws it (io/style.hpp).
  json styles = json::object();
  for (const ControllerSpec& c : sc.controllers) {
    const io::LineStyle st = io::controller_style(c.name);
    styles[c.name] = {{"colour", st.colour}, {"dash", st.dash}};
  }
  return json{{"scenario", sc.name},
              {"description", sc.description},
              {"source", sc.source},
              {"duration_s", sc.duration_s},
              {"styles", std::move(styles)},
              {"groups", std::move(groups)}};
}

}  // namespace eostab::serve
