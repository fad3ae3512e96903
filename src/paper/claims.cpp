// eostab paper: the claims file (scenarios/paper.toml), read and validated.
#include <algorithm>
#include <cmath>
#include <set>

#include <toml++/toml.h>

#include "eostab/io/input.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/paper/paper.hpp"
#include "eostab/pareto/pareto.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab {

namespace {

[[noreturn]] void fail(const toml::node& n, const std::string& file, const std::string& key, const std::string& msg) {
  const auto& b = n.source().begin;
  throw ScenarioError(file, static_cast<int>(b.line), static_cast<int>(b.column), key, msg);
}

void check_keys(const toml::table& t, const std::string& file, const std::string& where,
                const std::set<std::string>& allowed) {
  for (auto&& [k, v] : t) {
    if (!allowed.count(std::string(k.str())))
      fail(v, file, where + "." + std::string(k.str()), "unknown key in the claims file");
  }
}

std::string get_str(const toml::table& t, const std::string& file, const std::string& where, const std::string& key,
                    bool required) {
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (required) fail(t, file, where + "." + key, "missing required key (expected a string)");
    return "";
  }
  if (!n->is_string()) fail(*n, file, where + "." + key, "expected a string");
  return *n->value<std::string>();
}

std::vector<std::string> get_str_list(const toml::table& t, const std::string& file, const std::string& where,
                                      const std::string& key, bool required) {
  std::vector<std::string> out;
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (required) fail(t, file, where + "." + key, "missing required key (expected a list of strings)");
    return out;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) fail(*n, file, where + "." + key, "expected a list of strings");
  for (const toml::node& e : *a) {
    if (!e.is_string()) fail(e, file, where + "." + key, "expected a list of strings");
    out.push_back(*e.value<std::string>());
  }
  return out;
}

bool get_num(const toml::table& t, const std::string& file, const std::string& where, const std::string& key,
             double& out) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return false;
  if (n->is_floating_point()) out = *n->value<double>();
  else if (n->is_integer()) out = static_cast<double>(*n->value<std::int64_t>());
  else fail(*n, file, where + "." + key, "expected a number");
  if (!std::isfinite(out)) fail(*n, file, where + "." + key, "expected a finite number");
  return true;
}

/// "independent, calibrated, derived, own-threshold".
std::string basis_choices() {
  std::string e;
  for (ClaimBasis b : kClaimBases) e += std::string(e.empty() ? "" : ", ") + basis_name(b);
  return e;
}

/// A basis value, or a located error naming the key and the value.
ClaimBasis basis_of(const toml::node& n, const std::string& file, const std::string& key) {
  const std::string expected = "expected one of: " + basis_choices();
  if (!n.is_string()) fail(n, file, key, expected + " (got a " + std::string(n.is_table() ? "table" : "non-string") + ")");
  const std::string text = *n.value<std::string>();
  const std::optional<ClaimBasis> b = parse_basis(text);
  if (!b) fail(n, file, key, expected + " (got " + quoted_text(text) + ")");
  return *b;
}

/// claim.basis: a string for every row, or a table by "SCENARIO" (each of the
/// claim's scenarios) and "SCENARIO@VARIANT" (optional: SCENARIO's otherwise).
void read_basis(const toml::table& t, const std::string& file, Claim& c) {
  const toml::node* n = t.get("basis");
  if (n == nullptr)
    fail(t, file, "claim.basis",
         "missing required key (expected one of: " + basis_choices() + ", or a table of them by scenario)");
  if (const toml::table* bt = n->as_table()) {
    for (auto&& [k, v] : *bt) {
      const std::string key(k.str());
      const std::size_t at = key.find('@');
      const std::string scenario = key.substr(0, at);
      const bool known_scenario = std::find(c.scenarios.begin(), c.scenarios.end(), scenario) != c.scenarios.end();
      const bool known_variant =
          at == std::string::npos || std::find(c.variants.begin(), c.variants.end(), key.substr(at + 1)) != c.variants.end();
      if (!known_scenario || !known_variant)
        fail(v, file, "claim.basis." + key,
             "expected a key SCENARIO or SCENARIO@VARIANT of this claim's scenarios and variants (got " +
                 quoted_text(key) + ")");
      c.basis_by_row[key] = basis_of(v, file, "claim.basis." + key);
    }
    for (const std::string& s : c.scenarios)
      if (!c.basis_by_row.count(s))
        fail(*n, file, "claim.basis." + s, "missing: every scenario of the claim needs a basis");
  } else {
    const ClaimBasis b = basis_of(*n, file, "claim.basis");
    for (const std::string& s : c.scenarios) c.basis_by_row[s] = b;
  }
  for (const std::string& s : c.scenarios)
    for (const std::string& v : c.variants) c.basis_by_row.emplace(s + "@" + v, c.basis_by_row.at(s));
}

}  // namespace

ClaimsFile load_claims(const std::string& path) {
  const toml::table root = io::parse_toml(io::read_input(path, io::kClaimsFile), path);
  ClaimsFile cf;
  cf.path = path;
  check_keys(root, path, "paper", {"scenarios", "figure", "claim", "variant", "section", "chosen"});
  cf.scenario_files = get_str_list(root, path, "paper", "scenarios", true);
  if (const toml::array* figs = root.get_as<toml::array>("figure")) {
    for (const toml::node& fn : *figs) {
      const toml::table* t = fn.as_table();
      if (t == nullptr) fail(fn, path, "figure", "expected [[figure]] tables");
      check_keys(*t, path, "figure", {"id", "label", "title", "scenario", "signal"});
      FigureSpec f{get_str(*t, path, "figure", "id", true), get_str(*t, path, "figure", "title", true),
                   get_str(*t, path, "figure", "scenario", true), get_str(*t, path, "figure", "signal", true),
                   get_str(*t, path, "figure", "label", false)};
      // The id names the figure's files.
      if (const std::string why = name_problem(f.id, true); !why.empty())
        fail(*t->get("id"), path, "figure.id", why + " (got " + quoted_text(f.id) + ")");
      for (const FigureSpec& other : cf.figures)
        if (other.id == f.id) fail(*t->get("id"), path, "figure.id", "duplicate figure id " + quoted_text(f.id));
      static const std::set<std::string> signals{"tracking", "error", "observer_error", "control", "sliding"};
      if (!signals.count(f.signal))
        fail(*t->get("signal"), path, "figure.signal",
             "expected one of: tracking, error, observer_error, control, sliding (got \"" + f.signal + "\")");
      cf.figures.push_back(f);
    }
  }
  if (const toml::array* vs = root.get_as<toml::array>("variant")) {
    for (const toml::node& vn : *vs) {
      const toml::table* t = vn.as_table();
      if (t == nullptr) fail(vn, path, "variant", "expected [[variant]] tables");
      check_keys(*t, path, "variant", {"id", "title", "controller", "overrides", "note"});
      Variant v{get_str(*t, path, "variant", "id", true), get_str(*t, path, "variant", "title", true),
                get_str(*t, path, "variant", "controller", true), get_str(*t, path, "variant", "note", true),
                get_str_list(*t, path, "variant", "overrides", true)};
      for (const Variant& other : cf.variants)
        if (other.id == v.id) fail(*t->get("id"), path, "variant.id", "duplicate variant id " + quoted_text(v.id));
      if (v.overrides.empty()) fail(*t->get("overrides"), path, "variant.overrides", "expected at least one override");
      cf.variants.push_back(std::move(v));
    }
  }
  if (const toml::array* ss = root.get_as<toml::array>("section")) {
    for (const toml::node& sn : *ss) {
      const toml::table* t = sn.as_table();
      if (t == nullptr) fail(sn, path, "section", "expected [[section]] tables");
      check_keys(*t, path, "section", {"id", "title", "note"});
      cf.sections.push_back({get_str(*t, path, "section", "id", true), get_str(*t, path, "section", "title", true),
                             get_str(*t, path, "section", "note", true)});
    }
  }
  if (const toml::array* cs = root.get_as<toml::array>("chosen")) {
    for (const toml::node& cn : *cs) {
      const toml::table* t = cn.as_table();
      if (t == nullptr) fail(cn, path, "chosen", "expected [[chosen]] tables");
      check_keys(*t, path, "chosen", {"what", "scenario", "key", "value", "unit", "how"});
      Chosen c{get_str(*t, path, "chosen", "what", true), get_str(*t, path, "chosen", "scenario", false),
               get_str(*t, path, "chosen", "key", false),   get_str(*t, path, "chosen", "value", false),
               get_str(*t, path, "chosen", "unit", false),  get_str(*t, path, "chosen", "how", true),
               static_cast<int>(t->source().begin.line), static_cast<int>(t->source().begin.column)};
      if (c.key.empty() == c.value.empty())
        fail(*t, path, "chosen", "expected exactly one of key (read from the scenario) or value (a description)");
      if (!c.key.empty() && c.scenario.empty())
        fail(*t, path, "chosen.scenario", "missing required key (the scenario whose " + c.key + " is shown)");
      cf.chosen.push_back(std::move(c));
    }
  }
  const toml::array* claims = root.get_as<toml::array>("claim");
  if (claims == nullptr || claims->empty()) fail(root, path, "claim", "expected at least one [[claim]]");
  for (const toml::node& cn : *claims) {
    const toml::table* t = cn.as_table();
    if (t == nullptr) fail(cn, path, "claim", "expected [[claim]] tables");
    check_keys(*t, path, "claim",
               {"text", "source", "kind", "scenarios", "controller", "baseline", "metric", "paper", "unit",
                "tolerance_pct", "tolerance_abs", "reason", "overrides", "variants", "section", "basis", "front"});
    Claim c;
    c.text = get_str(*t, path, "claim", "text", true);
    c.source = get_str(*t, path, "claim", "source", false);
    c.kind = get_str(*t, path, "claim", "kind", true);
    if (c.kind != "value" && c.kind != "reduction" && c.kind != "at_most" && c.kind != "less")
      fail(*t->get("kind"), path, "claim.kind",
           "expected one of: value, reduction, at_most, less (got \"" + c.kind + "\")");
    c.scenarios = get_str_list(*t, path, "claim", "scenarios", true);
    c.overrides = get_str_list(*t, path, "claim", "overrides", false);
    c.variants = get_str_list(*t, path, "claim", "variants", false);
    for (const std::string& v : c.variants)
      if (std::none_of(cf.variants.begin(), cf.variants.end(), [&](const Variant& x) { return x.id == v; }))
        fail(*t->get("variants"), path, "claim.variants", "no [[variant]] with id " + quoted_text(v));
    read_basis(*t, path, c);
    c.section = get_str(*t, path, "claim", "section", false);
    if (!c.section.empty() &&
        std::none_of(cf.sections.begin(), cf.sections.end(), [&](const ClaimSection& x) { return x.id == c.section; }))
      fail(*t->get("section"), path, "claim.section", "no [[section]] with id " + quoted_text(c.section));
    c.controller = get_str(*t, path, "claim", "controller", true);
    c.metric = get_str(*t, path, "claim", "metric", true);
    c.unit = get_str(*t, path, "claim", "unit", false);
    c.baseline = get_str(*t, path, "claim", "baseline", c.kind == "reduction" || c.kind == "less");
    c.has_paper = get_num(*t, path, "claim", "paper", c.paper);
    if (!c.has_paper && c.kind != "less")
      fail(*t, path, "claim.paper", "missing required key (expected the paper's number)");
    get_num(*t, path, "claim", "tolerance_pct", c.tolerance_pct);
    get_num(*t, path, "claim", "tolerance_abs", c.tolerance_abs);
    if (const toml::node* r = t->get("reason")) {
      if (r->is_string()) c.reason_all = *r->value<std::string>();
      else if (const toml::table* rt = r->as_table()) {
        for (auto&& [k, v] : *rt) {
          if (!v.is_string()) fail(v, path, "claim.reason", "expected a string");
          c.reason_by_scenario[std::string(k.str())] = *v.value<std::string>();
        }
      } else {
        fail(*r, path, "claim.reason", "expected a string or a table of strings by scenario");
      }
    }
    if (const toml::node* fn = t->get("front")) {
      const toml::table* ft = fn->as_table();
      if (ft == nullptr) fail(*fn, path, "claim.front", "expected a table { file, effort, bound }");
      check_keys(*ft, path, "claim.front", {"file", "effort", "bound"});
      Claim::FrontRef f;
      f.file = get_str(*ft, path, "claim.front", "file", true);
      f.effort = get_str(*ft, path, "claim.front", "effort", true);
      f.bound = get_str(*ft, path, "claim.front", "bound", true);
      f.line = static_cast<int>(ft->source().begin.line);
      f.column = static_cast<int>(ft->source().begin.column);
      std::string names;
      bool known = false;
      for (pareto::EffortKind k : pareto::kSeriesKinds) {
        names += std::string(names.empty() ? "" : ", ") + pareto::effort_name(k);
        known = known || f.effort == pareto::effort_name(k);
      }
      if (!known) fail(*ft->get("effort"), path, "claim.front.effort", "expected one of: " + names + " (got " + quoted_text(f.effort) + ")");
      if (c.scenarios.size() != 1)
        fail(*fn, path, "claim.front", "a row from a front needs exactly one scenario, the front's");
      if (!c.variants.empty()) fail(*fn, path, "claim.front", "a row from a front takes no variants");
      if (c.baseline.empty()) fail(*fn, path, "claim.front", "a row from a front needs a baseline (its other point)");
      c.front = std::move(f);
    }
    cf.claims.push_back(std::move(c));
  }
  return cf;
}


}  // namespace eostab
