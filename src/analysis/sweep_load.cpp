// Sweep files: loading and checking (eostab/analysis/sweep.hpp). Every varied
// key is tried against the scenario's key table at its values or bounds before
// run 0 starts; the run count is checked arithmetic; the hash covers every file
// a run reads.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "eostab/analysis/run.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/key_path.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_json.hpp"
#include "sweep_internal.hpp"

namespace eostab::sweep {

namespace fs = std::filesystem;

namespace detail {

std::string num17(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

const std::vector<std::string>& metric_names() {
  // The numbers of metrics_json, in its order (a sweep record drops
  // message, samples, and status/signal of a run that did not fail).
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    const nlohmann::json j = metrics_json(ControllerRun{});
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k == "diverged" || k == "diverged_time_s" || k == "message" || k == "status" || k == "signal" ||
          k == "samples")
        continue;
      out.push_back(k);
    }
    return out;
  }();
  return names;
}

}  // namespace detail

using detail::fnv1a;
using detail::num17;

namespace {

[[noreturn]] void fail(const std::string& file, const toml::node* n, const std::string& key, const std::string& msg) {
  // Located (file, line, column, key), so the message reads "FILE:LINE:COL: KEY: ..." and a
  // caller (Python's SweepError.line, ...) gets the parts.
  const int line = n != nullptr ? static_cast<int>(n->source().begin.line) : 0;
  const int column = n != nullptr ? static_cast<int>(n->source().begin.column) : 0;
  throw SweepError(file, line, column, key, msg);
}

void check_keys(const toml::table& t, const std::vector<std::string>& known, const std::string& file,
                const std::string& where) {
  for (auto&& [k, node] : t) {
    const std::string key(k.str());
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    const std::string hint = schema::suggest(key, known);
    fail(file, &node, key, "unknown key in " + where + (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
  }
}

double number(const toml::table& t, const char* key, const std::string& file, const std::string& prefix) {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(file, &t, prefix + key, "missing");
  if (n->is_floating_point()) return *n->value<double>();
  if (n->is_integer()) return static_cast<double>(*n->value<std::int64_t>());
  fail(file, n, prefix + key, "expected a number");
}

std::string node_text(const toml::node& n) {
  if (n.is_string()) {
    std::string out = "\"";
    const std::string text = *n.value<std::string>();  // the optional is a temporary: copy before iterating
    for (char c : text) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  if (n.is_integer()) return std::to_string(*n.value<std::int64_t>());
  if (n.is_floating_point()) return num17(*n.value<double>());
  if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
  return "";
}



/// The value of `key` in the base scenario, for relative specifications:
/// a fixed `set` override, else the scenario file, else (plant.actual.X) the
/// [plant] value, else the key table's default.
std::optional<double> base_value(const toml::table& root, const std::vector<std::string>& fixed,
                                 const std::string& key) {
  for (auto it = fixed.rbegin(); it != fixed.rend(); ++it) {
    const std::size_t eq = it->find('=');
    if (eq == std::string::npos) continue;
    std::string k = it->substr(0, eq);
    k.erase(k.find_last_not_of(" \t") + 1);
    if (k != key) continue;
    try {
      return std::stod(it->substr(eq + 1));
    } catch (...) {
      return std::nullopt;
    }
  }
  const std::vector<std::string> seg = split_key_path(key);
  const toml::node* n = nullptr;
  std::string section_path;
  if ((seg[0] == "controller" || seg[0] == "disturbance") && seg.size() == 3) {
    if (const toml::table* t = find_entry(root, seg[0], seg[1])) {
      n = t->get(seg[2]);
      section_path = seg[0] + "." + entry_type(*t);
    }
  } else {
    const toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < seg.size() && t != nullptr; ++i)
      t = t->get(seg[i]) ? t->get(seg[i])->as_table() : nullptr;
    if (t != nullptr) n = t->get(seg.back());
    for (std::size_t i = 0; i + 1 < seg.size(); ++i) section_path += (i ? "." : "") + seg[i];
    if (n == nullptr && seg.size() == 3 && seg[0] == "plant" && seg[1] == "actual")
      return base_value(root, fixed, "plant." + seg[2]);
  }
  if (n != nullptr) {
    if (n->is_floating_point()) return *n->value<double>();
    if (n->is_integer()) return static_cast<double>(*n->value<std::int64_t>());
    return std::nullopt;
  }
  for (const schema::Section& s : schema::sections()) {
    if (s.path != section_path) continue;
    if (const schema::Param* p = schema::find(s, seg.back())) {
      // a_per_s and b_rad_s2_per_V default to values derived from R, Km, Ce,
      // Ku, J: the table has no number for them (its 0 would be a wrong base).
      if (p->default_text.rfind("from ", 0) == 0) return std::nullopt;
      if (p->type == schema::Type::kReal || p->type == schema::Type::kInteger || p->type == schema::Type::kOddInteger)
        return p->default_value;
    }
  }
  return std::nullopt;
}

Variation read_variation(const toml::table& t, std::size_t i, const toml::table& scen,
                         const std::vector<std::string>& fixed, Mode mode, const std::string& file,
                         const std::string& scen_text, const std::string& scen_path) {
  const std::string prefix = "vary." + std::to_string(i) + ".";
  check_keys(t, {"key", "distribution", "values", "min", "max", "relative", "absolute", "mean", "std", "relative_std"},
             file, "[[vary]]");
  Variation v;
  const toml::node* kn = t.get("key");
  if (kn == nullptr || !kn->is_string()) fail(file, &t, prefix + "key", "expected key = \"SECTION.KEY\"");
  v.key = *kn->value<std::string>();
  std::string dist = t.get("values") ? "values" : "uniform";
  if (const toml::node* dn = t.get("distribution")) {
    if (!dn->is_string()) fail(file, dn, prefix + "distribution", "expected \"uniform\", \"normal\" or \"values\"");
    dist = *dn->value<std::string>();
  }
  if (dist == "values") {
    v.distribution = Distribution::kValues;
    const toml::array* arr = t.get("values") ? t.get("values")->as_array() : nullptr;
    if (arr == nullptr || arr->empty()) fail(file, &t, prefix + "values", "expected a non-empty list of values");
    for (const toml::node& n : *arr) {
      const std::string text = node_text(n);
      if (text.empty()) fail(file, &n, prefix + "values", "expected numbers, strings or booleans");
      v.values.push_back(text);
    }
    return v;
  }
  if (mode == Mode::kGrid)
    fail(file, &t, prefix + "distribution",
         "a grid sweep takes values = [...] for every [[vary]] (got \"" + dist + "\")");
  if (dist != "uniform" && dist != "normal")
    fail(file, t.get("distribution"), prefix + "distribution",
         "expected \"uniform\", \"normal\" or \"values\" (got \"" + dist + "\")");
  const auto base = [&]() {
    const std::optional<double> b = base_value(scen, fixed, v.key);
    if (!b) {
      // An unknown key is the likely cause: let the scenario loader say so (with "did you mean").
      std::vector<std::string> probe = fixed;
      probe.push_back(v.key + "=1");
      (void)load_scenario_string(scen_text, scen_path, probe);
      fail(file, &t, prefix + "key", "no numeric base value for \"" + v.key + "\" (needed by relative/absolute/mean)");
    }
    return *b;
  };
  // Bounds: min/max absolute, or ±relative·|base|, or ±absolute around the base.
  const bool has_minmax = t.get("min") || t.get("max");
  const bool has_rel = t.get("relative") != nullptr;
  const bool has_abs = t.get("absolute") != nullptr;
  if (int(has_minmax) + int(has_rel) + int(has_abs) > 1)
    fail(file, &t, prefix + "min", "give the bounds one way: min/max, relative or absolute");
  if (has_minmax) {
    v.min = number(t, "min", file, prefix);
    v.max = number(t, "max", file, prefix);
    v.bounded = true;
  } else if (has_rel) {
    const double r = number(t, "relative", file, prefix);
    if (!(r >= 0)) fail(file, t.get("relative"), prefix + "relative", "expected >= 0 (a fraction: 0.2 = ±20 %)");
    v.base = base();
    v.min = v.base - r * std::fabs(v.base);
    v.max = v.base + r * std::fabs(v.base);
    v.bounded = true;
  } else if (has_abs) {
    const double a = number(t, "absolute", file, prefix);
    if (!(a >= 0)) fail(file, t.get("absolute"), prefix + "absolute", "expected >= 0");
    v.base = base();
    v.min = v.base - a;
    v.max = v.base + a;
    v.bounded = true;
  }
  if (v.bounded && !(v.max >= v.min)) fail(file, &t, prefix + "max", "expected max >= min");
  if (dist == "uniform") {
    v.distribution = Distribution::kUniform;
    if (!v.bounded) fail(file, &t, prefix + "min", "a uniform distribution needs min/max, relative or absolute");
    if (t.get("mean") || t.get("std") || t.get("relative_std"))
      fail(file, &t, prefix + "std", "mean/std/relative_std belong to distribution = \"normal\"");
    return v;
  }
  v.distribution = Distribution::kNormal;
  v.mean = t.get("mean") ? number(t, "mean", file, prefix) : base();
  if (t.get("std")) v.std = number(t, "std", file, prefix);
  else if (t.get("relative_std")) v.std = number(t, "relative_std", file, prefix) * std::fabs(v.mean);
  else fail(file, &t, prefix + "std", "a normal distribution needs std or relative_std");
  if (!(v.std >= 0)) fail(file, &t, prefix + "std", "expected >= 0");
  if (v.bounded && !(v.mean >= v.min && v.mean <= v.max))
    fail(file, &t, prefix + "mean", "the mean must lie within the bounds");
  return v;
}


/// Adds every file a probe load of the scenario read (a base-rate CSV) and its trace length.
void note_probe(const Scenario& sc, SweepSpec& s) {
  for (const std::string& f : sc.input_files)
    if (std::find(s.input_files.begin(), s.input_files.end(), f) == s.input_files.end()) s.input_files.push_back(f);
  s.max_trace_samples = std::max(s.max_trace_samples, trace_samples(sc));
}

}  // namespace

SweepSpec load_sweep_string(const std::string& text, const std::string& source) {
  const toml::table root = io::parse_toml(text, source);
  check_keys(root, {"sweep", "vary"}, source, "the top level of a sweep file");
  const toml::table* st = root.get("sweep") ? root.get("sweep")->as_table() : nullptr;
  if (st == nullptr) fail(source, nullptr, "sweep", "expected a [sweep] table");
  check_keys(*st, {"name", "scenario", "mode", "runs", "seed", "set", "envelope_points", "metrics"}, source, "[sweep]");
  SweepSpec s;
  s.source = source;
  const auto str = [&](const char* key, bool required) -> std::string {
    const toml::node* n = st->get(key);
    if (n == nullptr) {
      if (required) fail(source, st, std::string("sweep.") + key, "missing required key");
      return "";
    }
    if (!n->is_string()) fail(source, n, std::string("sweep.") + key, "expected a string");
    return *n->value<std::string>();
  };
  s.name = str("name", true);
  // The name is the default output folder and part of the figure titles.
  if (const std::string why = name_problem(s.name, true); !why.empty())
    fail(source, st->get("name"), "sweep.name", why + " (got " + quoted_text(s.name) + ")");
  const std::string scen = str("scenario", true);
  if (scen.empty()) fail(source, st->get("scenario"), "sweep.scenario", "expected the path of a scenario file");
  fs::path sp(scen);
  if (sp.is_relative()) sp = fs::path(source).parent_path() / sp;
  s.scenario_path = sp.lexically_normal().string();
  // The same door and checks as `eostab validate` (regular file, size limit).
  try {
    s.scenario_text = io::read_input(s.scenario_path, io::kScenarioFile);
  } catch (const io::FileError& e) {  // located at the key that names it
    fail(source, st->get("scenario"), "sweep.scenario", e.what());
  }
  const std::string mode = st->get("mode") ? str("mode", false) : "monte-carlo";
  if (mode == "grid") s.mode = Mode::kGrid;
  else if (mode == "monte-carlo") s.mode = Mode::kMonteCarlo;
  else fail(source, st->get("mode"), "sweep.mode", "expected \"grid\" or \"monte-carlo\" (got \"" + mode + "\")");
  if (const toml::node* n = st->get("seed")) {
    if (!n->is_integer() || *n->value<std::int64_t>() < 0) fail(source, n, "sweep.seed", "expected an integer >= 0");
    s.seed = static_cast<std::uint64_t>(*n->value<std::int64_t>());
  }
  if (const toml::node* n = st->get("set")) {
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(source, n, "sweep.set", "expected a list of \"KEY=VALUE\" strings");
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(source, &e, "sweep.set", "expected \"KEY=VALUE\" strings");
      std::string v = *e.value<std::string>();
      // Allow "key = value" with spaces around '='.
      const std::size_t eq = v.find('=');
      if (eq == std::string::npos) fail(source, &e, "sweep.set", "expected \"KEY=VALUE\" (got " + quoted_text(v) + ")");
      std::string k = v.substr(0, eq), val = v.substr(eq + 1);
      k.erase(0, k.find_first_not_of(" \t"));
      k.erase(k.find_last_not_of(" \t") + 1);
      val.erase(0, val.find_first_not_of(" \t"));
      val.erase(val.find_last_not_of(" \t") + 1);
      s.fixed.push_back(k + "=" + val);
    }
  }
  if (const toml::node* n = st->get("envelope_points")) {
    if (!n->is_integer() || *n->value<std::int64_t>() < 0 || *n->value<std::int64_t>() > 100000)
      fail(source, n, "sweep.envelope_points", "expected an integer in [0, 100000]");
    s.envelope_points = static_cast<std::size_t>(*n->value<std::int64_t>());
  }
  if (const toml::node* n = st->get("metrics")) {
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(source, n, "sweep.metrics", "expected a list of metric names");
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(source, &e, "sweep.metrics", "expected metric names");
      const std::string m = *e.value<std::string>();
      // A metric names a figure file: only the record's metrics.
      const std::vector<std::string>& known = detail::metric_names();
      if (std::find(known.begin(), known.end(), m) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        const std::string hint = schema::suggest(m, known);
        fail(source, &e, "sweep.metrics",
             "unknown metric " + quoted_text(m) + " (expected one of: " + list + ")" +
                 (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
      }
      s.metrics.push_back(m);
    }
  }
  // With `[plant] from = FILE` the base values live in that file: read the
  // scenario with it resolved (scenario_toml inlines it after the same bounded
  // parse, and throws the located error of an invalid scenario).
  const toml::table scen_root = io::parse_toml(scenario_toml(s.scenario_text, s.scenario_path), s.scenario_path);
  std::vector<const toml::table*> vary_tables;
  if (const toml::node* n = root.get("vary")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables()) fail(source, n, "vary", "expected [[vary]] tables");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::table& vt = *a->get(i)->as_table();
      s.vary.push_back(read_variation(vt, i, scen_root, s.fixed, s.mode, source, s.scenario_text, s.scenario_path));
      vary_tables.push_back(&vt);
      // A key varied twice would have half of its values overwritten by the other.
      for (std::size_t j = 0; j + 1 < s.vary.size(); ++j)
        if (s.vary[j].key == s.vary.back().key)
          fail(source, vt.get("key"), "vary." + std::to_string(i) + ".key",
               "duplicate varied key " + quoted_text(s.vary.back().key) + " (also vary." + std::to_string(j) +
                   "); vary each key once, with all its values in one [[vary]]");
    }
  }
  if (s.mode == Mode::kGrid) {
    if (st->get("runs"))
      fail(source, st->get("runs"), "sweep.runs", "a grid's run count is the product of the value counts; remove runs");
    // Checked arithmetic: 7 axes of 1,000 values are 1e21 runs, not a wrapped count.
    std::uint64_t runs = 1;
    std::string product;
    for (std::size_t i = 0; i < s.vary.size(); ++i) {
      const std::uint64_t n = s.vary[i].values.size();
      product += (i ? " x " : "") + io::count_text(n);
      const std::optional<std::uint64_t> next = io::checked_mul(runs, n);
      if (!next || *next > io::kMaxSweepRuns)
        fail(source, vary_tables[i]->get("values"), "vary." + std::to_string(i) + ".values",
             "the grid has " + (next ? io::count_text(*next) : std::string("more than 18,446,744,073,709,551,615")) +
                 " runs with this axis (" + product + " values); at most " + io::count_text(io::kMaxSweepRuns) +
                 " runs per sweep: use fewer values, or a Monte Carlo sweep");
      runs = *next;
    }
    s.runs = runs;
  } else {
    const toml::node* n = st->get("runs");
    if (n == nullptr || !n->is_integer() || *n->value<std::int64_t>() < 1)
      fail(source, n != nullptr ? n : st, "sweep.runs", "expected runs = N (an integer >= 1) for a Monte Carlo sweep");
    const auto runs = static_cast<std::uint64_t>(*n->value<std::int64_t>());
    if (runs > io::kMaxSweepRuns)
      fail(source, n, "sweep.runs",
           "expected at most " + io::count_text(io::kMaxSweepRuns) + " runs per sweep (got " + io::count_text(runs) +
               "); split a larger study into sweeps with their own seeds");
    s.runs = runs;
  }
  // Every varied key is tried against the key table now, not in run 7,345.
  std::vector<std::string> probe = s.fixed;
  for (const Variation& v : s.vary) {
    std::string val;
    if (v.distribution == Distribution::kValues) val = v.values.front();
    else if (v.distribution == Distribution::kUniform) val = num17(0.5 * (v.min + v.max));
    else val = num17(v.mean);
    probe.push_back(v.key + "=" + val);
  }
  const Scenario base = load_scenario_string(s.scenario_text, s.scenario_path, probe);
  require_single_axis(base, "eostab sweep");  // docs/two-axis.md: which engines take two axes
  note_probe(base, s);
  for (const ControllerSpec& c : base.controllers) s.controllers.push_back(c.name);
  s.transient_s = base.metrics.transient_s;
  for (const Variation& v : s.vary) {
    if (v.distribution == Distribution::kValues) {
      for (const std::string& val : v.values) {
        std::vector<std::string> o = s.fixed;
        o.push_back(v.key + "=" + val);
        note_probe(load_scenario_string(s.scenario_text, s.scenario_path, o), s);
      }
    } else if (v.bounded) {
      for (double val : {v.min, v.max}) {
        std::vector<std::string> o = s.fixed;
        o.push_back(v.key + "=" + num17(val));
        note_probe(load_scenario_string(s.scenario_text, s.scenario_path, o), s);
      }
    }
  }
  // The hash covers the sweep file, the scenario and every other file a run
  // reads (its path and bytes), so --resume and merge notice any change.
  std::uint64_t h = fnv1a(s.scenario_text, fnv1a(text + '\0'));
  std::sort(s.input_files.begin(), s.input_files.end());
  for (const std::string& f : s.input_files) h = fnv1a(io::read_input(f, io::kBaseRateCsv), fnv1a(f + '\0', h));
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  s.hash = hex;
  return s;
}

SweepSpec load_sweep_file(const std::string& path) {
  return load_sweep_string(io::read_input(path, io::kSweepFile), path);
}

}  // namespace eostab::sweep
