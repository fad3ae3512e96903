// Parameter sweeps: loading, per-run sampling, the parallel streaming runner,
// resume, shards, merge and the summary (see eostab/analysis/sweep.hpp).
#include "eostab/analysis/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <toml++/toml.h>
#include <unistd.h>

#include "eostab/analysis/run.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Shortest text that reads back to the same double (std::to_chars), so that
/// 0.7 stays "0.7" and every sampled value reaches the scenario exactly.
std::string num17(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepError(path + ": cannot open the " + what + " (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

[[noreturn]] void fail(const std::string& file, const toml::node* n, const std::string& key, const std::string& msg) {
  std::string where = file;
  if (n != nullptr) {
    where += ":" + std::to_string(n->source().begin.line) + ":" + std::to_string(n->source().begin.column);
  }
  throw SweepError(where + ": " + (key.empty() ? "" : key + ": ") + msg);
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

json text_to_json(const std::string& text) {
  if (!text.empty() && text.front() == '"') return json(text.substr(1, text.size() - 2));
  if (text == "true") return json(true);
  if (text == "false") return json(false);
  return json(std::stod(text));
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
  std::vector<std::string> seg;
  {
    std::string cur;
    for (char c : key) {
      if (c == '.') {
        seg.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    seg.push_back(cur);
  }
  const toml::node* n = nullptr;
  std::string section_path;
  if ((seg[0] == "controller" || seg[0] == "disturbance") && seg.size() == 3) {
    const toml::array* arr = root.get(seg[0]) ? root.get(seg[0])->as_array() : nullptr;
    if (arr != nullptr) {
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::table* t = arr->get(i)->as_table();
        if (t == nullptr) continue;
        const std::string type =
            t->get("type") && t->get("type")->is_string() ? *t->get("type")->value<std::string>() : "";
        const std::string name =
            t->get("name") && t->get("name")->is_string() ? *t->get("name")->value<std::string>() : type;
        const std::string id = seg[0] == "controller" ? name : std::to_string(i);
        if (id != seg[1]) continue;
        n = t->get(seg[2]);
        section_path = seg[0] + "." + type;
        break;
      }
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

}  // namespace

SweepSpec load_sweep_string(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw SweepError(source + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": malformed TOML: " + std::string(e.description()));
  }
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
  if (s.name.empty() || s.name.find_first_of("/\\ \t\n") != std::string::npos)
    fail(source, st->get("name"), "sweep.name", "expected a non-empty name without spaces or slashes");
  const std::string scen = str("scenario", true);
  fs::path sp(scen);
  if (sp.is_relative()) sp = fs::path(source).parent_path() / sp;
  s.scenario_path = sp.lexically_normal().string();
  s.scenario_text = read_text(s.scenario_path, "base scenario");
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
      if (eq == std::string::npos) fail(source, &e, "sweep.set", "expected \"KEY=VALUE\" (got \"" + v + "\")");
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
      s.metrics.push_back(*e.value<std::string>());
    }
  }
  toml::table scen_root;
  try {
    scen_root = toml::parse(s.scenario_text, s.scenario_path);
  } catch (const toml::parse_error&) {
    (void)load_scenario_string(s.scenario_text, s.scenario_path);  // throws the located error
  }
  if (const toml::node* n = root.get("vary")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables()) fail(source, n, "vary", "expected [[vary]] tables");
    for (std::size_t i = 0; i < a->size(); ++i)
      s.vary.push_back(read_variation(*a->get(i)->as_table(), i, scen_root, s.fixed, s.mode, source, s.scenario_text,
                                      s.scenario_path));
  }
  if (s.mode == Mode::kGrid) {
    s.runs = 1;
    for (const Variation& v : s.vary) s.runs *= v.values.size();
    if (st->get("runs"))
      fail(source, st->get("runs"), "sweep.runs", "a grid's run count is the product of the value counts; remove runs");
  } else {
    const toml::node* n = st->get("runs");
    if (n == nullptr || !n->is_integer() || *n->value<std::int64_t>() < 1)
      fail(source, n != nullptr ? n : st, "sweep.runs", "expected runs = N (an integer >= 1) for a Monte Carlo sweep");
    s.runs = static_cast<std::uint64_t>(*n->value<std::int64_t>());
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
  for (const ControllerSpec& c : base.controllers) s.controllers.push_back(c.name);
  s.transient_s = base.metrics.transient_s;
  for (const Variation& v : s.vary) {
    if (v.distribution == Distribution::kValues) {
      for (const std::string& val : v.values) {
        std::vector<std::string> o = s.fixed;
        o.push_back(v.key + "=" + val);
        (void)load_scenario_string(s.scenario_text, s.scenario_path, o);
      }
    } else if (v.bounded) {
      for (double val : {v.min, v.max}) {
        std::vector<std::string> o = s.fixed;
        o.push_back(v.key + "=" + num17(val));
        (void)load_scenario_string(s.scenario_text, s.scenario_path, o);
      }
    }
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(fnv1a(s.scenario_text, fnv1a(text + '\0'))));
  s.hash = hex;
  return s;
}

SweepSpec load_sweep_file(const std::string& path) { return load_sweep_string(read_text(path, "sweep file"), path); }

std::uint64_t run_seed(const SweepSpec& spec, std::uint64_t index) noexcept {
  return derive_seed(spec.seed, index) >> 11;
}

std::vector<std::pair<std::string, std::string>> sample_run(const SweepSpec& spec, std::uint64_t index) {
  std::vector<std::pair<std::string, std::string>> out;
  out.reserve(spec.vary.size());
  if (spec.mode == Mode::kGrid) {
    // Mixed radix, the last [[vary]] varying fastest.
    std::vector<std::size_t> digit(spec.vary.size());
    std::uint64_t rest = index;
    for (std::size_t k = spec.vary.size(); k-- > 0;) {
      const std::uint64_t n = spec.vary[k].values.size();
      digit[k] = static_cast<std::size_t>(rest % n);
      rest /= n;
    }
    for (std::size_t k = 0; k < spec.vary.size(); ++k)
      out.emplace_back(spec.vary[k].key, spec.vary[k].values[digit[k]]);
    return out;
  }
  // Monte Carlo: one generator per run, seeded from the run seed (stream 3),
  // drawing the [[vary]] entries in file order.
  Rng rng(derive_seed(run_seed(spec, index), 3));
  for (const Variation& v : spec.vary) {
    switch (v.distribution) {
      case Distribution::kValues: {
        auto k = static_cast<std::size_t>(rng.uniform01() * static_cast<double>(v.values.size()));
        if (k >= v.values.size()) k = v.values.size() - 1;
        out.emplace_back(v.key, v.values[k]);
        break;
      }
      case Distribution::kUniform: out.emplace_back(v.key, num17(rng.uniform(v.min, v.max))); break;
      case Distribution::kNormal: {
        // Truncated normal by rejection (bounded), clamped after 1000 tries.
        double x = v.mean + v.std * rng.normal();
        for (int tries = 0; v.bounded && (x < v.min || x > v.max) && tries < 1000; ++tries)
          x = v.mean + v.std * rng.normal();
        if (v.bounded) x = std::clamp(x, v.min, v.max);
        out.emplace_back(v.key, num17(x));
        break;
      }
    }
  }
  return out;
}

json run_record(const SweepSpec& spec, std::uint64_t index) {
  json rec;
  rec["run"] = index;
  const std::uint64_t seed = run_seed(spec, index);
  rec["seed"] = seed;
  const auto sample = sample_run(spec, index);
  json params = json::object();
  std::vector<std::string> overrides = spec.fixed;
  overrides.push_back("seed=" + std::to_string(seed));
  for (const auto& [k, v] : sample) {
    params[k] = text_to_json(v);
    overrides.push_back(k + "=" + v);
  }
  rec["params"] = params;
  Scenario sc;
  try {
    sc = load_scenario_string(spec.scenario_text, spec.scenario_path, overrides);
  } catch (const std::exception& e) {
    rec["error"] = e.what();
    return rec;
  }
  const MetricsOptions mo = metrics_options(sc);
  json ctrls = json::object();
  json env = json::object();
  // Each worker thread keeps one trace's storage for all its runs: a fresh
  // 10-column trace per simulation would be allocated, page-faulted in and
  // returned to the kernel every time (docs/performance.md).
  thread_local ControllerRun r;
  for (const ControllerSpec& c : sc.controllers) {
    simulate_into(sc, c, r.result);
    r.metrics = compute_metrics(r.result.trace, mo);
    json m = metrics_json(r);
    m.erase("message");
    m.erase("samples");
    ctrls[c.name] = std::move(m);
    if (spec.envelope_points > 1) {
      // e(t) at t_j = j T/(P-1), the nearest logged sample; null after a divergence.
      const Trace& tr = r.result.trace;
      json e = json::array();
      const double log_dt = sc.simulation.log_period_s;
      for (std::size_t j = 0; j < spec.envelope_points; ++j) {
        const double t = sc.duration_s * static_cast<double>(j) / static_cast<double>(spec.envelope_points - 1);
        const auto k = static_cast<std::size_t>(std::llround(t / log_dt));
        if (k < tr.size()) e.push_back(static_cast<float>(tr.error_rad[k]));
        else e.push_back(nullptr);
      }
      env[c.name] = std::move(e);
    }
  }
  rec["controllers"] = std::move(ctrls);
  if (spec.envelope_points > 1) {
    rec["envelope_t_s"] = json::array({0.0, sc.duration_s});
    rec["envelope"] = std::move(env);
  }
  return rec;
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t p1 = 0, p2 = 0;
    const unsigned long long i = std::stoull(text.substr(0, slash), &p1);
    const unsigned long long n = std::stoull(text.substr(slash + 1), &p2);
    if (p1 != slash || p2 != text.size() - slash - 1 || n < 1 || i >= n) throw std::invalid_argument("");
    return {i, n};
  } catch (const std::logic_error&) {
    throw SweepError("--shard: expected I/N with 0 <= I < N, e.g. 0/4 (got \"" + text + "\")");
  }
}

std::pair<std::uint64_t, std::uint64_t> shard_range(std::uint64_t runs, Shard s) noexcept {
  // Block I = [floor(I R / N), floor((I+1) R / N)), written as q I + floor(r I / N)
  // with R = q N + r so that nothing overflows.
  const auto at = [&](std::uint64_t i) {
    const std::uint64_t q = runs / s.count, r = runs % s.count;
    return q * i + (r * i) / s.count;
  };
  return {at(s.index), at(s.index + 1)};
}

json manifest(const SweepSpec& spec, Shard shard) {
  json m;
  m["format"] = "eostab-sweep-1";
  m["name"] = spec.name;
  m["hash"] = spec.hash;
  m["scenario"] = spec.scenario_path;
  m["mode"] = spec.mode == Mode::kGrid ? "grid" : "monte-carlo";
  m["runs"] = spec.runs;
  m["seed"] = spec.seed;
  m["set"] = spec.fixed;
  json keys = json::array();
  for (const Variation& v : spec.vary) keys.push_back(v.key);
  m["vary"] = keys;
  m["controllers"] = spec.controllers;
  m["metrics"] = spec.metrics;
  m["envelope_points"] = spec.envelope_points;
  m["transient_s"] = spec.transient_s;
  const auto [b, e] = shard_range(spec.runs, shard);
  m["shard"] = {{"index", shard.index}, {"count", shard.count}, {"begin", b}, {"end", e}};
  return m;
}

namespace {

/// Valid complete records at the start of `path` for runs begin, begin+1, ...:
/// returns (count, byte length of those lines). A torn last line is ignored.
std::pair<std::uint64_t, std::uint64_t> scan_results(const std::string& path, std::uint64_t begin) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {0, 0};
  std::string line;
  std::uint64_t count = 0, bytes = 0;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no trailing newline: torn write
    try {
      const json j = json::parse(line);
      if (!j.contains("run") || j["run"].get<std::uint64_t>() != begin + count) break;
    } catch (const std::exception&) {
      break;
    }
    ++count;
    bytes += line.size() + 1;
  }
  return {count, bytes};
}

std::string fmt_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
  return buf;
}

void progress_line(std::uint64_t done, std::uint64_t total, double elapsed, std::uint64_t computed) {
  const int width = 30;
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar += std::string(static_cast<std::size_t>(width - fill), '.');
  const double rate = elapsed > 0 ? static_cast<double>(computed) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : -1;
  std::fprintf(stderr, "\r[%s] %llu/%llu %3.0f%%  %.1f runs/s  ETA %s   ", bar.c_str(),
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), 100 * frac, rate,
               fmt_duration(eta).c_str());
  std::fflush(stderr);
}

}  // namespace

SweepOutcome run_sweep(const SweepSpec& spec, const SweepOptions& opt) {
  SweepOutcome out;
  out.out_dir = opt.out_dir.empty() ? (fs::path("results") / "sweeps" / spec.name).string() : opt.out_dir;
  make_output_dir(out.out_dir);
  const fs::path dir(out.out_dir);
  const std::string results = (dir / "results.jsonl").string();
  const std::string man_path = (dir / "sweep.json").string();
  const json man = manifest(spec, opt.shard);
  // Plain variables, not a structured binding: the workers' lambdas capture
  // `end`, which clang 14 does not allow for bindings.
  const std::pair<std::uint64_t, std::uint64_t> range = shard_range(spec.runs, opt.shard);
  const std::uint64_t begin = range.first;
  const std::uint64_t end = range.second;
  out.begin = begin;
  out.end = end;

  std::uint64_t start = begin;
  if (fs::exists(results)) {
    if (!opt.resume)
      throw OutputError(results + ": already exists; pass --resume to continue it, or choose another --out");
    json old;
    try {
      old = json::parse(read_text(man_path, "sweep manifest"));
    } catch (const std::exception& e) {
      throw OutputError(out.out_dir + ": cannot resume, no valid sweep.json (" + e.what() + ")");
    }
    if (old.value("hash", "") != spec.hash || old["shard"] != man["shard"])
      throw OutputError(out.out_dir + ": cannot resume, it holds a different sweep or shard (sweep.json hash " +
                        old.value("hash", "?") + ", this sweep " + spec.hash + ")");
    const auto [count, bytes] = scan_results(results, begin);
    fs::resize_file(results, bytes);  // drop a torn or foreign tail
    start = begin + count;
    out.resumed = count;
  }
  write_file_atomic(man_path, man.dump(2) + "\n");

  FILE* fp = std::fopen(results.c_str(), "ab");
  if (fp == nullptr) throw OutputError(results + ": cannot open for writing");

  unsigned jobs = opt.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : opt.jobs;
  const std::uint64_t remaining = end - start;
  if (remaining < jobs) jobs = static_cast<unsigned>(std::max<std::uint64_t>(1, remaining));
  const bool tty = opt.progress && ::isatty(STDERR_FILENO) == 1;
  const std::uint64_t window = 4ULL * jobs + 4;  // reorder window: memory stays flat

  std::mutex mu;
  std::condition_variable cv_ready, cv_room;
  std::map<std::uint64_t, std::string> ready;
  std::uint64_t written = start;
  std::atomic<std::uint64_t> next{start};
  std::exception_ptr error;
  bool stop = false;
  bool stopped = false;  // by a hook: the runs in flight are written, then no more
  const auto t0 = std::chrono::steady_clock::now();
  // Runs a hook (without the lock); false or an exception asks for the orderly stop.
  const auto hook = [&](const auto& f) {
    bool go = false;
    try {
      go = f();
    } catch (...) {
      const std::lock_guard<std::mutex> lk(mu);
      if (!error) error = std::current_exception();
    }
    if (!go) {
      const std::lock_guard<std::mutex> lk(mu);
      stopped = true;
      stop = true;
      cv_room.notify_all();
    }
    return go;
  };

  const auto worker = [&] {
    for (;;) {
      const std::uint64_t i = next.fetch_add(1);
      if (i >= end) return;
      {
        std::unique_lock<std::mutex> lk(mu);
        cv_room.wait(lk, [&] { return stop || i < written + window; });
        if (stop) return;
      }
      std::string line;
      try {
        line = run_record(spec, i).dump();
      } catch (...) {
        std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        stop = true;
        cv_ready.notify_all();
        cv_room.notify_all();
        return;
      }
      std::lock_guard<std::mutex> lk(mu);
      ready.emplace(i, std::move(line));
      cv_ready.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs && remaining > 0; ++t) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lk(mu);
    while (written < end && !stop) {
      cv_ready.wait_for(lk, std::chrono::milliseconds(250), [&] { return stop || ready.count(written) > 0; });
      while (!ready.empty() && ready.begin()->first == written) {
        std::string line = std::move(ready.begin()->second);
        ready.erase(ready.begin());
        lk.unlock();
        line += '\n';
        const bool ok = std::fwrite(line.data(), 1, line.size(), fp) == line.size() && std::fflush(fp) == 0;
        lk.lock();
        if (!ok) {
          if (!error) error = std::make_exception_ptr(OutputError(results + ": write failed"));
          stop = true;
          break;
        }
        ++written;
        cv_room.notify_all();
        if (opt.on_record) {
          lk.unlock();
          const bool go =
              hook([&] { return opt.on_record(written - 1, std::string_view(line).substr(0, line.size() - 1)); });
          lk.lock();
          if (!go) break;
        }
      }
      if (opt.keep_going && !stop) {
        lk.unlock();
        const bool go = hook(opt.keep_going);
        lk.lock();
        if (!go) break;
      }
      if (tty) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress_line(written - begin, end - begin, el, written - start);
      }
    }
    stop = stop || written >= end;
    cv_room.notify_all();
  }
  for (auto& th : pool) th.join();
  std::fclose(fp);
  if (tty) std::fputc('\n', stderr);
  if (error) std::rethrow_exception(error);
  out.computed = written - start;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stopped = stopped && written < end;
  if (!out.stopped) summarize(man, out.out_dir, opt.figures);
  return out;
}

void merge(const std::vector<std::string>& dirs, const std::string& out_dir, bool figures) {
  if (dirs.empty()) throw SweepError("merge: no shard folders given");
  struct Part {
    std::string dir;
    json man;
    std::uint64_t begin, end;
  };
  std::vector<Part> parts;
  for (const std::string& d : dirs) {
    json m;
    try {
      m = json::parse(read_text((fs::path(d) / "sweep.json").string(), "sweep manifest"));
    } catch (const json::exception& e) {
      throw SweepError(d + "/sweep.json: not a sweep manifest (" + e.what() + ")");
    }
    parts.push_back({d, m, m["shard"]["begin"].get<std::uint64_t>(), m["shard"]["end"].get<std::uint64_t>()});
  }
  const json& first = parts.front().man;
  for (const Part& p : parts)
    if (p.man["hash"] != first["hash"])
      throw SweepError("merge: " + p.dir + " is a different sweep (hash " + p.man["hash"].get<std::string>() + ", " +
                       parts.front().dir + " has " + first["hash"].get<std::string>() + ")");
  std::sort(parts.begin(), parts.end(), [](const Part& a, const Part& b) { return a.begin < b.begin; });
  const std::uint64_t runs = first["runs"].get<std::uint64_t>();
  std::uint64_t expect = 0;
  for (const Part& p : parts) {
    if (p.begin != expect)
      throw SweepError("merge: runs " + std::to_string(expect) + ".." + std::to_string(p.begin) +
                       " are missing or overlap (next folder " + p.dir + " starts at " + std::to_string(p.begin) + ")");
    const auto [count, bytes] = scan_results((fs::path(p.dir) / "results.jsonl").string(), p.begin);
    (void)bytes;
    if (p.begin + count != p.end)
      throw SweepError("merge: " + p.dir + " is incomplete (" + std::to_string(count) + " of " +
                       std::to_string(p.end - p.begin) + " runs; finish it with --resume)");
    expect = p.end;
  }
  if (expect != runs)
    throw SweepError("merge: runs " + std::to_string(expect) + ".." + std::to_string(runs) + " are missing");
  make_output_dir(out_dir);
  const std::string results = (fs::path(out_dir) / "results.jsonl").string();
  const std::string tmp = results + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    for (const Part& p : parts) {
      const std::string src = (fs::path(p.dir) / "results.jsonl").string();
      const auto [count, bytes] = scan_results(src, p.begin);
      (void)count;
      std::ifstream in(src, std::ios::binary);
      std::vector<char> buf(1 << 16);
      std::uint64_t left = bytes;
      while (left > 0) {
        const auto chunk = static_cast<std::streamsize>(std::min<std::uint64_t>(left, buf.size()));
        in.read(buf.data(), chunk);
        o.write(buf.data(), in.gcount());
        left -= static_cast<std::uint64_t>(in.gcount());
        if (in.gcount() == 0) break;
      }
    }
    if (!o) throw OutputError(results + ": write failed");
  }
  fs::rename(tmp, results);
  json man = first;
  man["shard"] = {{"index", 0}, {"count", 1}, {"begin", 0}, {"end", runs}};
  write_file_atomic((fs::path(out_dir) / "sweep.json").string(), man.dump(2) + "\n");
  summarize(man, out_dir, figures);
}

// ---- statistics ---------------------------------------------------------------

double percentile(const std::vector<double>& x, double p) noexcept {
  if (x.empty()) return std::nan("");
  if (x.size() == 1) return x.front();
  // h = (n - 1) p/100;  x[⌊h⌋] + (h - ⌊h⌋)(x[⌊h⌋+1] - x[⌊h⌋])
  const double h = static_cast<double>(x.size() - 1) * std::clamp(p, 0.0, 100.0) / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

Stat statistics(std::vector<std::pair<double, std::uint64_t>> v) {
  Stat s;
  s.n = v.size();
  if (v.empty()) {
    s.mean = s.std = s.p5 = s.p50 = s.p95 = s.min = s.worst = std::nan("");
    return s;
  }
  // Sorted by value, then run: the same input set gives the same answer in any order.
  std::sort(v.begin(), v.end());
  std::vector<double> x(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) x[i] = v[i].first;
  double sum = 0;
  for (double a : x) sum += a;
  s.mean = sum / static_cast<double>(x.size());
  double ss = 0;
  for (double a : x) ss += (a - s.mean) * (a - s.mean);
  s.std = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0.0;
  s.p5 = percentile(x, 5);
  s.p50 = percentile(x, 50);
  s.p95 = percentile(x, 95);
  s.min = x.front();
  s.worst = x.back();
  // The worst run: the largest value, the smallest run index among ties.
  std::uint64_t wr = v.back().second;
  for (auto it = v.rbegin(); it != v.rend() && it->first == s.worst; ++it) wr = std::min(wr, it->second);
  s.worst_run = wr;
  return s;
}

namespace {

std::string g4(double v) {
  char buf[32];
  if (!std::isfinite(v)) return "-";
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string param_text(const json& params) {
  std::string out;
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!out.empty()) out += ", ";
    std::string v = it.value().is_string() ? it.value().get<std::string>() : "";
    if (it.value().is_number()) v = g4(it.value().get<double>());
    if (it.value().is_boolean()) v = it.value().get<bool>() ? "true" : "false";
    out += it.key() + " = " + v;
  }
  return out;
}

}  // namespace

namespace {
// Renders the figures (one gnuplot process each, ~0.15 s) on up to all hardware
// threads; each figure has its own temporary files, so the order does not matter.
// The first error is rethrown once every thread has stopped.
void render_figures(const std::vector<std::pair<Figure, std::string>>& queue) {
  const unsigned threads =
      std::min<unsigned>(std::max(1u, std::thread::hardware_concurrency()), static_cast<unsigned>(queue.size()));
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::exception_ptr error;
  const auto worker = [&] {
    for (std::size_t i = next++; i < queue.size(); i = next++) {
      try {
        write_figure(queue[i].first, queue[i].second);
      } catch (...) {
        const std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        next = queue.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}
}  // namespace

json summarize(const json& man, const std::string& out_dir, bool figures) {
  const fs::path dir(out_dir);
  const std::string results = (dir / "results.jsonl").string();
  const std::uint64_t begin = man["shard"]["begin"].get<std::uint64_t>();
  const std::uint64_t end = man["shard"]["end"].get<std::uint64_t>();
  const std::vector<std::string> ctrl_names = man["controllers"].get<std::vector<std::string>>();
  const std::vector<std::string> vary_keys = man["vary"].get<std::vector<std::string>>();
  const std::size_t env_points = man["envelope_points"].get<std::size_t>();
  constexpr std::uint64_t kEnvelopeRunCap = 20000;  // envelope percentiles use the first 20,000 runs

  std::vector<std::string> metric_names;  // in record order
  // per controller: metric -> (value, run)
  std::map<std::string, std::map<std::string, std::vector<std::pair<double, std::uint64_t>>>> vals;
  std::map<std::string, std::vector<std::uint64_t>> diverged;
  std::map<std::string, std::vector<std::vector<float>>> env;  // controller -> per time point values
  std::map<std::uint64_t, json> params_of;                     // only for runs that end up worst (filled in a 2nd pass)
  std::vector<std::pair<std::uint64_t, std::string>> failed;
  double env_t1 = 0;
  std::uint64_t count = 0;
  {
    std::ifstream in(results, std::ios::binary);
    std::string line;
    // results.csv is written in the same pass.
    const std::string csv_path = (dir / "results.csv").string();
    const std::string tmp = csv_path + ".tmp." + std::to_string(::getpid());
    std::ofstream csv(tmp, std::ios::binary | std::ios::trunc);
    bool header = false;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const json r = json::parse(line);
      const std::uint64_t run = r["run"].get<std::uint64_t>();
      if (run < begin || run >= end) continue;
      ++count;
      if (r.contains("error")) {
        failed.emplace_back(run, r["error"].get<std::string>());
        continue;
      }
      const json& cs = r["controllers"];
      if (metric_names.empty() && !cs.empty()) {
        for (auto it = cs.begin().value().begin(); it != cs.begin().value().end(); ++it)
          if (it.key() != "diverged" && it.key() != "diverged_time_s") metric_names.push_back(it.key());
      }
      if (!header) {
        csv << "run,seed,controller";
        for (const std::string& k : vary_keys) csv << "," << k;
        csv << ",diverged";
        for (const std::string& m : metric_names) csv << "," << m;
        csv << "\n";
        header = true;
      }
      for (const std::string& c : ctrl_names) {
        if (!cs.contains(c)) continue;
        const json& m = cs[c];
        const bool div = m.value("diverged", false);
        if (div) diverged[c].push_back(run);
        csv << run << "," << r["seed"].get<std::uint64_t>() << "," << c;
        for (const std::string& k : vary_keys) {
          const json& p = r["params"].contains(k) ? r["params"][k] : json(nullptr);
          csv << "," << (p.is_string() ? p.get<std::string>() : p.dump());
        }
        csv << "," << (div ? "true" : "false");
        for (const std::string& name : metric_names) {
          const json& v = m.contains(name) ? m[name] : json(nullptr);
          csv << "," << (v.is_number() ? v.dump() : std::string());
          if (!div && v.is_number()) vals[c][name].emplace_back(v.get<double>(), run);
        }
        csv << "\n";
        if (env_points > 1 && run - begin < kEnvelopeRunCap && r.contains("envelope") && r["envelope"].contains(c)) {
          const json& e = r["envelope"][c];
          auto& cols = env[c];
          if (cols.empty()) cols.resize(e.size());
          for (std::size_t j = 0; j < e.size() && j < cols.size(); ++j)
            if (e[j].is_number()) cols[j].push_back(e[j].get<float>());
          env_t1 = r["envelope_t_s"][1].get<double>();
        }
      }
    }
    csv.close();
    fs::rename(tmp, csv_path);
  }
  json summary;
  summary["sweep"] = man["name"];
  summary["hash"] = man["hash"];
  summary["runs"] = count;
  summary["failed_runs"] = failed.size();
  json cj = json::object();
  std::map<std::string, std::map<std::string, Stat>> stats;
  for (const std::string& c : ctrl_names) {
    for (const std::string& m : metric_names) stats[c][m] = statistics(vals[c][m]);
    for (const auto& [m, st] : stats[c]) params_of[st.worst_run] = nullptr;
  }
  for (std::uint64_t r : [&] {
         std::vector<std::uint64_t> v;
         for (const auto& [c, d] : diverged)
           for (std::size_t i = 0; i < d.size() && i < 5; ++i) v.push_back(d[i]);
         return v;
       }())
    params_of[r] = nullptr;
  {
    std::ifstream in(results, std::ios::binary);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const json r = json::parse(line);
      const auto run = r["run"].get<std::uint64_t>();
      auto it = params_of.find(run);
      if (it != params_of.end()) it->second = r["params"];
    }
  }
  for (const std::string& c : ctrl_names) {
    json cm = json::object();
    for (const std::string& m : metric_names) {
      const Stat& s = stats[c][m];
      if (s.n == 0) continue;
      cm[m] = {{"n", s.n},
               {"mean", s.mean},
               {"std", s.std},
               {"p5", s.p5},
               {"p50", s.p50},
               {"p95", s.p95},
               {"min", s.min},
               {"worst", s.worst},
               {"worst_run", s.worst_run},
               {"worst_params", params_of[s.worst_run]}};
    }
    json dj = json::array();
    for (std::uint64_t r : diverged[c]) dj.push_back(r);
    cj[c] = {{"diverged_runs", dj}, {"metrics", cm}};
  }
  summary["controllers"] = cj;
  write_file_atomic((dir / "summary.json").string(), summary.dump(2) + "\n");

  // summary.md
  std::ostringstream md;
  md << "# Sweep `" << man["name"].get<std::string>() << "`\n\n"
     << count << " runs (" << man["mode"].get<std::string>() << ", seed " << man["seed"].get<std::uint64_t>()
     << ") of `" << man["scenario"].get<std::string>() << "`";
  if (!vary_keys.empty()) {
    md << ", varying";
    for (std::size_t i = 0; i < vary_keys.size(); ++i) md << (i ? ", `" : " `") << vary_keys[i] << "`";
  }
  md << ".\n";
  if (!man["set"].empty()) {
    md << "Fixed:";
    for (const auto& s : man["set"]) md << " `" << s.get<std::string>() << "`";
    md << ".\n";
  }
  md << "\nStatistics over the runs that did not diverge; std is the sample standard deviation,"
        " percentiles interpolate linearly between ranks, worst is the largest value.\n";
  if (!failed.empty()) {
    md << "\n**" << failed.size() << " runs had an invalid sampled scenario**, first: run " << failed.front().first
       << ": " << failed.front().second << "\n";
  }
  for (const std::string& c : ctrl_names) {
    md << "\n## " << c << "\n\n";
    md << "Diverged: " << diverged[c].size() << " of " << (count - failed.size()) << " runs";
    for (std::size_t i = 0; i < diverged[c].size() && i < 5; ++i)
      md << (i ? "; " : " (") << "run " << diverged[c][i] << ": " << param_text(params_of[diverged[c][i]]);
    md << (diverged[c].empty() ? "" : ")") << ".\n\n";
    md << "| metric | mean | std | p5 | p50 | p95 | worst | worst run |\n|---|---|---|---|---|---|---|---|\n";
    for (const std::string& m : metric_names) {
      const Stat& s = stats[c][m];
      if (s.n == 0) continue;
      md << "| `" << m << "` | " << g4(s.mean) << " | " << g4(s.std) << " | " << g4(s.p5) << " | " << g4(s.p50) << " | "
         << g4(s.p95) << " | " << g4(s.worst) << " | " << s.worst_run << ": " << param_text(params_of[s.worst_run])
         << " |\n";
    }
  }
  write_file_atomic((dir / "summary.md").string(), md.str());

  if (figures && count > 0) {
    if (!have_gnuplot()) {
      std::fprintf(stderr, "eostab sweep: gnuplot not found, figures skipped (apt-get install gnuplot-nox)\n");
      return summary;
    }
    const fs::path fig = dir / "figures";
    make_output_dir(fig.string());
    // The figures are built here and rendered by gnuplot afterwards, on all cores.
    std::vector<std::pair<Figure, std::string>> queue;
    std::vector<std::string> wanted = man["metrics"].get<std::vector<std::string>>();
    if (wanted.empty()) wanted = metric_names;
    for (const std::string& c : ctrl_names) {
      for (const std::string& m : wanted) {
        std::vector<std::pair<double, std::uint64_t>>& v = vals[c][m];
        if (v.empty()) continue;
        std::vector<double> x;
        for (const auto& [a, r] : v) x.push_back(a);
        std::sort(x.begin(), x.end());
        const std::size_t bins = std::clamp<std::size_t>(
            static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(x.size())))), 5, 40);
        const double lo = x.front();
        const double hi = x.back() > lo ? x.back() : lo + (lo != 0 ? std::fabs(lo) * 1e-6 : 1e-12);
        const double w = (hi - lo) / static_cast<double>(bins);
        std::vector<double> cx(bins), cy(bins, 0.0);
        for (std::size_t b = 0; b < bins; ++b) cx[b] = lo + (static_cast<double>(b) + 0.5) * w;
        for (double a : x) cy[std::min(bins - 1, static_cast<std::size_t>((a - lo) / w))] += 1.0;
        Figure f;
        f.title = man["name"].get<std::string>() + ": " + c + ", " + m + " (" + std::to_string(x.size()) + " runs)";
        f.xlabel = m;
        f.ylabel = "runs";
        f.series.push_back({c, cx, cy, "boxes fs solid 0.5 lc rgb '#4060a0'"});
        queue.emplace_back(std::move(f), (fig / ("hist_" + c + "_" + m)).string());
      }
    }
    // Envelope: the p5-p95 band and the median of e(t), per controller and together.
    Figure all;
    all.title = man["name"].get<std::string>() + ": tracking error envelope (p5-p95 band, median)";
    all.xlabel = "time t [s]";
    all.ylabel = "error e = θ - θ_d [rad]";
    const char* colors[] = {"#d04040", "#4060c0", "#30a050", "#a050c0", "#c08020"};
    std::size_t ci = 0;
    for (const std::string& c : ctrl_names) {
      auto& cols = env[c];
      if (cols.empty()) continue;
      std::vector<double> t, p5, p50, p95;
      for (std::size_t j = 0; j < cols.size(); ++j) {
        std::vector<double> x(cols[j].begin(), cols[j].end());
        if (x.empty()) continue;
        std::sort(x.begin(), x.end());
        t.push_back(env_t1 * static_cast<double>(j) / static_cast<double>(cols.size() - 1));
        p5.push_back(percentile(x, 5));
        p50.push_back(percentile(x, 50));
        p95.push_back(percentile(x, 95));
      }
      // The band as one closed polygon: p95 forward, p5 backward.
      std::vector<double> bx(t), by(p95);
      for (std::size_t j = t.size(); j-- > 0;) {
        bx.push_back(t[j]);
        by.push_back(p5[j]);
      }
      const std::string col = colors[ci++ % 5];
      const Series band{c + " p5-p95", bx, by, "filledcurves closed fs transparent solid 0.25 lc rgb '" + col + "'"};
      const Series med{c + " median", t, p50, "lines lw 2 lc rgb '" + col + "'"};
      Figure f;
      f.title = man["name"].get<std::string>() + ": " + c + " tracking error envelope";
      f.xlabel = all.xlabel;
      f.ylabel = all.ylabel;
      f.series = {band, med};
      queue.emplace_back(std::move(f), (fig / ("envelope_" + c)).string());
      all.series.push_back(band);
      all.series.push_back(med);
    }
    if (!all.series.empty()) queue.emplace_back(all, (fig / "envelope").string());
    // The same band after the transient window, where the steady-state error lives.
    const double t0 = man.value("transient_s", 0.0);
    if (!all.series.empty() && t0 > 0) {
      Figure steady = all;
      steady.title = man["name"].get<std::string>() + ": tracking error envelope after t = " + g4(t0) + " s";
      for (Series& se : steady.series) {
        Series kept{se.title, {}, {}, se.style};
        for (std::size_t j = 0; j < se.x.size(); ++j)
          if (se.x[j] >= t0) {
            kept.x.push_back(se.x[j]);
            kept.y.push_back(se.y[j]);
          }
        se = std::move(kept);
      }
      queue.emplace_back(std::move(steady), (fig / "envelope_steady").string());
    }
    render_figures(queue);
  }
  return summary;
}

}  // namespace eostab::sweep
