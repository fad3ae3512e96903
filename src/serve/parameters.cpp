// eostab serve: the key table as JSON, and a scenario's tunable parameters
// with their sliders (eostab/serve/api.hpp). Everything the page shows about a
// key (unit, range, description, slider scale) comes from schema::sections(),
// the table behind `eostab list`; the page has no list of keys of its own.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <toml++/toml.h>

#include "eostab/io/style.hpp"
#include "eostab/version.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/serve/api.hpp"
#include "eostab/serve/tuner.hpp"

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
/// `derived`: the values of the section's derived keys (derived_json()), by
/// override key; `direct`: the file gives them (a and b of an identified model),
/// so the keys they derive from do not apply.
json group_json(const std::string& id, const std::string& title, const std::string& kind, const Section& sec,
                const std::string& prefix, const toml::table* t, const toml::table* inherited = nullptr,
                const json& derived = json::object(), bool direct = false) {
  // The current text of a choice key of this section (the file's, else its default).
  const auto choice_value = [&](const std::string& key) -> std::string {
    const Param* c = schema::find(sec, key);
    if (c == nullptr) return "";
    const toml::node* n = t != nullptr ? t->get(key) : nullptr;
    if (n == nullptr && inherited != nullptr) n = inherited->get(key);
    return n != nullptr && n->is_string() ? *n->value<std::string>() : c->default_text;
  };
  // The keys a derived key is computed from (they do not apply when the file gives it).
  std::vector<std::string> sources;
  for (const Param& p : sec.params)
    if (p.derived)
      for (std::size_t a = 0; a < p.derived_from.size();) {
        const std::size_t b = std::min(p.derived_from.find(',', a), p.derived_from.size());
        sources.push_back(p.derived_from.substr(a, b - a));
        a = b + 1;
      }
  json params = json::array();
  for (const Param& p : sec.params) {
    if (p.type == Type::kString || p.key == "type") continue;  // names, files and types are the file's
    const toml::node* n = t != nullptr ? t->get(p.key) : nullptr;
    json e = param_json(p);
    e["set"] = prefix + "." + p.key;
    e["in_file"] = n != nullptr;
    // Whether the key matters now (schema::applies with the section's choices)
    // and, for a conditional key, the choice it follows, so the page hides and
    // shows it as that choice changes.
    e["applies"] = schema::applies(p, choice_value);
    if (!p.applies_when.empty()) {
      const std::size_t eq = p.applies_when.find('=');
      json values = json::array();
      for (std::size_t a = eq + 1; a <= p.applies_when.size();) {
        const std::size_t b = std::min(p.applies_when.find(',', a), p.applies_when.size());
        values.push_back(p.applies_when.substr(a, b - a));
        a = b + 1;
      }
      e["applies_if"] = {{"set", prefix + "." + p.applies_when.substr(0, eq)}, {"values", std::move(values)}};
    } else {
      e["applies_if"] = nullptr;
    }
    if (direct && std::find(sources.begin(), sources.end(), p.key) != sources.end()) e["applies"] = false;
    // A derived key the file does not give: its value as the simulator computes
    // it, shown read-only (the page updates it from each answer's "derived").
    const bool read_only = p.derived && !direct && derived.contains(prefix + "." + p.key);
    e["read_only"] = read_only;
    if (p.type == Type::kChoice) {
      e["value"] = n != nullptr && n->is_string() ? *n->value<std::string>() : p.default_text;
    } else if (p.type == Type::kBool) {
      e["value"] = n != nullptr && n->is_boolean() ? *n->value<bool>() : p.default_value != 0.0;
    } else {
      std::optional<double> v = number_of(n);
      if (!v && inherited != nullptr) v = number_of(inherited->get(p.key));
      if (read_only) v = derived[prefix + "." + p.key].get<double>();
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

nlohmann::json derived_json(const Scenario& sc) {
  json out = json::object();
  for (const auto& [path, m] : {std::pair<const char*, const MotorConstants*>{"plant", &sc.nominal},
                                std::pair<const char*, const MotorConstants*>{"plant.actual", &sc.actual}}) {
    if (m->direct) continue;  // the file gives a and b: nothing is derived
    for (const Param& p : schema::section(path).params) {
      if (!p.derived) continue;
      // eq. (2), MotorConstants::a_per_s() and b_rad_s2_per_V(): what the simulator runs
      if (p.key == "a_per_s") out[std::string(path) + "." + p.key] = m->a_per_s();
      else if (p.key == "b_rad_s2_per_V") out[std::string(path) + "." + p.key] = m->b_rad_s2_per_V();
      else throw std::logic_error("derived_json: no derivation of " + std::string(path) + "." + p.key);
    }
  }
  return out;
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
    json g = group_json("controller." + c.name, c.name, "controller", schema::section("controller." + c.type),
                        "controller." + c.name, t);
    // Where the response / robustness sliders start (eostab/serve/tuner.hpp), or null.
    if (c.type != "replay" && has_tuner(c.params.kind)) {
      const TunerSetting ts = tuner_setting(c.params);
      g["tuner"] = {{"omega_rad_s", ts.omega_rad_s}, {"robustness", ts.robustness}};
    } else {
      g["tuner"] = nullptr;
    }
    groups.push_back(std::move(g));
  }
  const toml::table* plant = table_at(&root, "plant");
  const json derived = derived_json(sc);
  groups.push_back(
      group_json("plant", "plant", "plant", schema::section("plant"), "plant", plant, nullptr, derived, sc.nominal.direct));
  if (const toml::table* actual = table_at(plant, "actual"))
    groups.push_back(group_json("plant.actual", "true plant", "plant", schema::section("plant.actual"), "plant.actual",
                                actual, plant, derived, sc.actual.direct));
  groups.push_back(
      group_json("friction", "friction", "plant", schema::section("friction"), "friction", table_at(&root, "friction")));
  // The reference's section by the file's `type` (every reference type has one).
  const toml::table* ref_table = table_at(&root, "reference");
  const toml::node* ref_node = ref_table != nullptr ? ref_table->get("type") : nullptr;
  const std::string ref_type = ref_node != nullptr && ref_node->is_string() ? *ref_node->value<std::string>() : "step";
  groups.push_back(group_json("reference", "reference (" + ref_type + ")", "reference",
                              schema::section("reference." + ref_type), "reference", ref_table));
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
