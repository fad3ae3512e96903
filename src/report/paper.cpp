#include "eostab/report/paper.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include <toml++/toml.h>

#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/io/text.hpp"
#include "sections.hpp"

namespace eostab {

namespace fs = std::filesystem;

namespace {

struct FigureSpec {
  std::string id, title, scenario, signal;
};

struct Claim {
  std::string text, source, kind, controller, baseline, metric, unit;
  std::vector<std::string> scenarios;
  std::vector<std::string> overrides;
  double paper{0};
  bool has_paper{false};
  double tolerance_pct{5.0};
  double tolerance_abs{0.0};
  std::string reason_all;
  std::map<std::string, std::string> reason_by_scenario;  ///< key "SCENARIO" or "SCENARIO@VARIANT"
  std::vector<std::string> variants;  ///< ids of [[variant]]s evaluated beside each row
  std::string section;                ///< id of a [[section]]: reported apart, not in the paper's tally
};

/// Another reading of an open choice, run beside the shipped one.
struct Variant {
  std::string id, title, controller, note;
  std::vector<std::string> overrides;
};

/// A table of rows beyond the paper's own comparison.
struct ClaimSection {
  std::string id, title, note;
};

/// A value the paper does not give, disclosed on the report's face.
struct Chosen {
  std::string what, scenario, key, value, unit, how;
  const toml::node* at{nullptr};
};

struct ClaimsFile {
  std::vector<std::string> scenario_files;
  std::vector<FigureSpec> figures;
  std::vector<Claim> claims;
  std::vector<Variant> variants;
  std::vector<ClaimSection> sections;
  std::vector<Chosen> chosen;
};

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

ClaimsFile load_claims(const std::string& path) {
  const toml::table root = io::parse_toml(io::read_input(path, io::kClaimsFile), path);
  ClaimsFile cf;
  check_keys(root, path, "paper", {"scenarios", "figure", "claim", "variant", "section", "chosen"});
  cf.scenario_files = get_str_list(root, path, "paper", "scenarios", true);
  if (const toml::array* figs = root.get_as<toml::array>("figure")) {
    for (const toml::node& fn : *figs) {
      const toml::table* t = fn.as_table();
      if (t == nullptr) fail(fn, path, "figure", "expected [[figure]] tables");
      check_keys(*t, path, "figure", {"id", "title", "scenario", "signal"});
      FigureSpec f{get_str(*t, path, "figure", "id", true), get_str(*t, path, "figure", "title", true),
                   get_str(*t, path, "figure", "scenario", true), get_str(*t, path, "figure", "signal", true)};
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
               t};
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
                "tolerance_pct", "tolerance_abs", "reason", "overrides", "variants", "section"});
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
    cf.claims.push_back(std::move(c));
  }
  return cf;
}

/// The provenance of the paper's outputs: no single scenario; every --set (applied to each).
nlohmann::json paper_provenance(const PaperOptions& opt) {
  ProvenanceInput in;
  in.scenario_source = opt.scenario_dir;
  in.set = opt.overrides;
  return provenance("eostab.paper", 1, in);
}

std::string fmt(double v) {
  char buf[64];
  if (v != 0.0 && (std::fabs(v) < 1e-2 || std::fabs(v) >= 1e5)) std::snprintf(buf, sizeof buf, "%.3e", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// A Markdown table cell: '|' would end the cell.
std::string cell(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

std::string variant_key(const std::string& scenario, const std::vector<std::string>& overrides) {
  std::string k = scenario;
  for (const std::string& o : overrides) k += " --set " + o;
  return k;
}

const ControllerRun* find_run(const ScenarioRun& run, const std::string& controller) {
  for (const ControllerRun& r : run.runs)
    if (r.result.controller == controller) return &r;
  return nullptr;
}

std::optional<double> metric_of(const ControllerRun& r, const std::string& metric) {
  const nlohmann::json j = metrics_json(r);
  if (!j.contains(metric) || !j[metric].is_number()) return std::nullopt;
  return j[metric].get<double>();
}

/// The node of a dotted key in a scenario's TOML, addressed as --set does
/// ("controller.NAME.KEY" picks the [[controller]] named NAME, or of type NAME
/// when it has no name); nullptr when absent.
const toml::node* scenario_node(const toml::table& root, const std::string& key) {
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const std::size_t dot = key.find('.', from);
    parts.push_back(key.substr(from, dot == std::string::npos ? std::string::npos : dot - from));
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  if (parts.size() == 3 && parts[0] == "controller") {
    const toml::array* ctrls = root.get_as<toml::array>("controller");
    if (ctrls == nullptr) return nullptr;
    for (const toml::node& n : *ctrls) {
      const toml::table* t = n.as_table();
      if (t == nullptr) continue;
      const std::string name = t->contains("name") ? t->get("name")->value_or(std::string())
                                                   : t->contains("type") ? t->get("type")->value_or(std::string())
                                                                         : std::string();
      if (name == parts[1]) return t->get(parts[2]);
    }
    return nullptr;
  }
  const toml::node* n = &root;
  for (const std::string& p : parts) {
    const toml::table* t = n->as_table();
    if (t == nullptr) return nullptr;
    n = t->get(p);
    if (n == nullptr) return nullptr;
  }
  return n;
}

/// "E1" for the first row of section "equal-effort".
std::string section_label(const std::string& section, int k) {
  return std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(section[0])))) + std::to_string(k);
}

std::string node_text(const toml::node& n) {
  if (n.is_string()) return *n.value<std::string>();
  if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
  if (n.is_number()) return fmt(*n.value<double>());
  return "(a table)";
}

}  // namespace

PaperSummary run_paper(const PaperOptions& opt) {
  const std::string claims_path = (fs::path(opt.scenario_dir) / "paper.toml").string();
  const ClaimsFile cf = load_claims(claims_path);

  // 1. Load every scenario and variant (validation before anything runs or is written).
  std::vector<Scenario> scenarios;
  std::map<std::string, std::size_t> by_name;
  for (const std::string& f : cf.scenario_files) {
    Scenario sc = load_scenario_file((fs::path(opt.scenario_dir) / f).string(), opt.overrides);
    if (by_name.count(sc.name))
      throw ScenarioError(claims_path, 0, 0, "scenarios", "two scenario files are named \"" + sc.name + "\"");
    by_name[sc.name] = scenarios.size();
    scenarios.push_back(std::move(sc));
  }
  std::map<std::string, std::size_t> variants;  // variant key -> index into scenarios
  for (const auto& [name, idx] : by_name) variants[name] = idx;
  const auto variant_of = [&](const std::string& id) -> const Variant& {
    return *std::find_if(cf.variants.begin(), cf.variants.end(), [&](const Variant& v) { return v.id == id; });
  };
  // The overrides of a claim's row: its own, then its variant's (if any).
  const auto row_overrides = [&](const Claim& c, const std::string& variant) {
    std::vector<std::string> ov = c.overrides;
    if (!variant.empty()) {
      const Variant& v = variant_of(variant);
      ov.insert(ov.end(), v.overrides.begin(), v.overrides.end());
    }
    return ov;
  };
  for (const Claim& c : cf.claims) {
    for (const std::string& s : c.scenarios) {
      if (!by_name.count(s))
        throw ScenarioError(claims_path, 0, 0, "claim.scenarios",
                            "no scenario named \"" + s + "\" among the listed files (claim \"" + c.text + "\")");
      std::vector<std::string> readings{""};
      readings.insert(readings.end(), c.variants.begin(), c.variants.end());
      for (const std::string& reading : readings) {
        const std::vector<std::string> row_ov = row_overrides(c, reading);
        if (row_ov.empty()) continue;
        const std::string key = variant_key(s, row_ov);
        if (variants.count(key)) continue;
        std::vector<std::string> ov = opt.overrides;
        ov.insert(ov.end(), row_ov.begin(), row_ov.end());
        Scenario sc = load_scenario_file(scenarios[by_name[s]].source, ov);
        variants[key] = scenarios.size();
        scenarios.push_back(std::move(sc));
      }
    }
  }
  for (const Chosen& ch : cf.chosen)
    if (!ch.scenario.empty() && !by_name.count(ch.scenario))
      fail(*ch.at, claims_path, "chosen.scenario", "no scenario named " + quoted_text(ch.scenario));
  for (const FigureSpec& f : cf.figures)
    if (!by_name.count(f.scenario))
      throw ScenarioError(claims_path, 0, 0, "figure.scenario", "no scenario named \"" + f.scenario + "\"");

  // The output folder: checked and locked before anything runs; every file is
  // staged and published together at the end (io/transaction.hpp).
  io::OutputTransaction tx(opt.out_dir);
  {
    // Every trace is kept for the figures and the report.
    io::Estimate e;
    std::uint64_t held = 0;
    std::uint64_t csv = 0;
    std::string biggest;
    std::uint64_t most = 0;
    for (const Scenario& sc : scenarios) {
      const std::uint64_t samples = trace_samples(sc);
      const std::uint64_t bytes = io::sat_mul(io::sat_mul(samples, io::kTraceSampleBytes), sc.controllers.size());
      held = io::sat_add(held, bytes);
      if (bytes > most) {
        most = bytes;
        biggest = sc.name;
      }
      if (by_name.count(sc.name) && by_name.at(sc.name) == static_cast<std::size_t>(&sc - scenarios.data()))
        csv = io::sat_add(csv, io::sat_mul(io::sat_mul(samples, io::kTraceCsvRowBytes), sc.controllers.size()));
    }
    e.memory_bytes = held;
    e.memory_what = "trace memory for the " + std::to_string(scenarios.size()) +
                    " runs of the paper, all kept for the figures, the largest being " + biggest;
    e.memory_remedy = "raise simulation.log_period_s or shorten duration_s (--set applies to every scenario)";
    e.disk_bytes = io::sat_add(csv, io::sat_add(io::sat_mul(2 * cf.figures.size(), io::kFigureFileBytes), io::kMiB));
    e.disk_what = "the trace CSVs, " + std::to_string(2 * cf.figures.size()) + " figure files, metrics.json and report.md";
    e.disk_remedy = "raise simulation.log_period_s or shorten duration_s";
    io::check_estimate(e, &tx);
  }

  // 2. Run.
  PaperSummary sum;
  std::int64_t total_steps = 0;
  for (const Scenario& sc : scenarios) total_steps += step_count(sc) * static_cast<std::int64_t>(sc.controllers.size());
  std::int64_t done = 0;
  for (const Scenario& sc : scenarios) {
    sum.runs.push_back(run_scenario(sc, opt.jobs));
    done += step_count(sc) * static_cast<std::int64_t>(sc.controllers.size());
    if (opt.progress) opt.progress(static_cast<double>(done) / static_cast<double>(total_steps));
    sum.any_diverged = sum.any_diverged || sum.runs.back().any_diverged();
  }

  // 3. Claims: each row under the shipped reading, then under each of its variants.
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> variant_runs;  // id -> (shipped, variant) keys
  for (const Claim& c : cf.claims) {
    std::vector<std::string> readings{""};
    readings.insert(readings.end(), c.variants.begin(), c.variants.end());
    for (const std::string& s : c.scenarios) for (const std::string& reading : readings) {
      const std::vector<std::string> row_ov = row_overrides(c, reading);
      const std::string key = row_ov.empty() ? s : variant_key(s, row_ov);
      const ScenarioRun& run = sum.runs[variants.at(key)];
      if (!reading.empty()) {
        const std::pair<std::string, std::string> pair{c.overrides.empty() ? s : variant_key(s, c.overrides), key};
        std::vector<std::pair<std::string, std::string>>& list = variant_runs[reading];
        if (std::find(list.begin(), list.end(), pair) == list.end()) list.push_back(pair);
      }
      ClaimRow row;
      row.variant = reading;
      row.section = c.section;
      row.text = c.text;
      row.source = c.source;
      row.scenario = key;
      row.unit = c.unit;
      row.paper = c.paper;
      row.has_paper = c.has_paper;
      const ControllerRun* r = find_run(run, c.controller);
      const ControllerRun* b = c.baseline.empty() ? nullptr : find_run(run, c.baseline);
      if (r == nullptr || (!c.baseline.empty() && b == nullptr))
        throw ScenarioError(
            claims_path, 0, 0, "claim.controller",
            "scenario \"" + s + "\" has no controller \"" + (r == nullptr ? c.controller : c.baseline) + "\"");
      const std::optional<double> v = metric_of(*r, c.metric);
      std::optional<double> vb;
      if (b != nullptr) vb = metric_of(*b, c.metric);
      const double vbv = vb.value_or(0.0);
      if (c.kind == "value" && v) {
        row.ours = *v;
        row.has_ours = true;
        const double d = *v - c.paper;
        row.difference =
            (d >= 0 ? "+" : "") + fmt(d) + " " + c.unit + " (" + (d >= 0 ? "+" : "") + fmt(100.0 * d / c.paper) + " %)";
        row.held = std::fabs(d) <= c.tolerance_pct / 100.0 * std::fabs(c.paper);
      } else if (c.kind == "reduction" && v && vb && vbv != 0.0) {
        row.ours = 100.0 * (1.0 - *v / vbv);
        row.has_ours = true;
        const double d = row.ours - c.paper;
        row.difference = (d >= 0 ? "+" : "") + fmt(d) + " points";
        row.held = std::fabs(d) <= c.tolerance_pct;
      } else if (c.kind == "at_most" && v) {
        row.ours = *v;
        row.has_ours = true;
        const double d = *v - c.paper;
        row.difference = (d >= 0 ? "+" : "") + fmt(d) + " " + c.unit;
        row.held = *v <= c.paper + c.tolerance_abs;
      } else if (c.kind == "less" && v && vb) {
        row.ours = *v;
        row.has_ours = true;
        row.difference = "vs " + c.baseline + " " + fmt(vbv) + " " + c.unit;
        row.held = *v < vbv;
      } else {
        row.difference = "metric undefined (did not settle/converge, or diverged)";
      }
      // A row's own note (by scenario, or SCENARIO@VARIANT) is kept whether or
      // not it holds: it says how the row's number arose. The claim's general
      // reason explains a failure only.
      const auto it = c.reason_by_scenario.find(reading.empty() ? s : s + "@" + reading);
      if (it != c.reason_by_scenario.end()) row.reason = it->second;
      else row.reason = row.held || !reading.empty() ? "-" : c.reason_all;
      if (reading.empty() && c.section.empty()) {
        ++sum.claims;
        if (row.held) ++sum.held;
      } else {
        std::pair<int, int>& tally = sum.tally[reading.empty() ? c.section : reading];
        ++tally.first;
        if (row.held) ++tally.second;
      }
      sum.rows.push_back(row);
    }
  }

  // 4. Report text.
  std::string md = "# eostab reproduction of the I-NFTSMC + NDOB paper\n\n";
  md += provenance_markdown(paper_provenance(opt)) + "\n";
  md += "Generated by `eostab paper` from `" + claims_path + "` and the scenario files it lists. ";
  md += "Open choices are explained in docs/reproduction.md.\n\n";
  if (!opt.overrides.empty()) {
    md += "Overrides:";
    for (const auto& o : opt.overrides) md += " `--set " + o + "`";
    md += "\n\n";
  }
  md += "## The paper's numbers\n\n";
  md += "Rows marked N′ are row N under another reading of an open choice (a variant, explained below); they "
        "do not count in the tally.\n\n";
  const std::string table_head =
      "| # | claim | section | scenario | paper | ours | difference | holds | reason / how the number arose |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  const auto table_row = [&](const std::string& label, const ClaimRow& r) {
    return "| " + label + " | " + cell(r.text) + " | " + cell(r.source) + " | `" + r.scenario + "` | " +
           (r.has_paper ? fmt(r.paper) + " " + r.unit : std::string("-")) + " | " +
           (r.has_ours ? fmt(r.ours) + " " + r.unit : std::string("-")) + " | " + r.difference + " | " +
           (r.held ? "yes" : "**no**") + " | " + cell(r.reason) + " |\n";
  };
  md += table_head;
  int idx = 0;
  for (const ClaimRow& r : sum.rows) {
    if (!r.section.empty()) continue;
    if (r.variant.empty()) md += table_row(std::to_string(++idx), r);
    else md += table_row(std::to_string(idx) + "′", r);
  }
  md += "\n" + std::to_string(sum.held) + " of " + std::to_string(sum.claims) + " rows hold under the shipped reading";
  for (const Variant& v : cf.variants)
    if (sum.tally.count(v.id))
      md += "; " + std::to_string(sum.tally.at(v.id).second) + " of " + std::to_string(sum.tally.at(v.id).first) +
            " of the N′ rows hold under " + v.title;
  md += ".\n\n";
  if (!cf.chosen.empty()) {
    md += "## Values the paper does not give\n\n";
    md += "Each value below is ours, not the paper's; \"calibration\" means it was chosen so that a number of the "
          "paper comes out, which that row then cannot confirm independently.\n\n";
    md += "| value | scenario | ours | how it was chosen |\n|---|---|---|---|\n";
    for (const Chosen& ch : cf.chosen) {
      std::string value = ch.value;
      if (!ch.key.empty()) {
        const Scenario& sc = scenarios[by_name.at(ch.scenario)];
        const std::string text = scenario_toml(io::read_input(sc.source, io::kScenarioFile), sc.source, opt.overrides);
        const toml::table root = io::parse_toml(text, sc.source);
        const toml::node* n = scenario_node(root, ch.key);
        value = n == nullptr ? "(default, not in the file)" : node_text(*n) + (ch.unit.empty() ? "" : " " + ch.unit);
        value = "`" + ch.key + "` = " + value;
      }
      md += "| " + cell(ch.what) + " | " + (ch.scenario.empty() ? std::string("all") : "`" + ch.scenario + "`") +
            " | " + cell(value) + " | " + cell(ch.how) + " |\n";
    }
    md += "\n";
  }
  for (const Variant& v : cf.variants) {
    if (!variant_runs.count(v.id)) continue;
    md += "## Variant: " + v.title + "\n\n" + v.note + "\n\n";
    md += "Measured, for `" + v.controller +
          "` (D̂ and σ on the logged samples; σ = 1 where |D̂| > sigma_threshold):\n\n";
    md += "| scenario | sigma_threshold [rad/s²] | max abs D̂ [rad/s²] | samples with σ = 1 | settling [s] | u TV "
          "[V/s] |\n|---|---|---|---|---|---|\n";
    for (const auto& [shipped, variant] : variant_runs.at(v.id)) {
      for (const std::string& key : {shipped, variant}) {
        const ScenarioRun& run = sum.runs[variants.at(key)];
        const ControllerRun* r = find_run(run, v.controller);
        const auto spec = std::find_if(run.scenario.controllers.begin(), run.scenario.controllers.end(),
                                       [&](const ControllerSpec& c) { return c.name == v.controller; });
        if (r == nullptr || spec == run.scenario.controllers.end())
          throw ScenarioError(claims_path, 0, 0, "variant.controller",
                              "scenario \"" + key + "\" has no controller \"" + v.controller + "\"");
        const double threshold = spec->params.nftsmc.sigma_threshold;
        double peak = 0.0;
        std::size_t on = 0;
        const Trace& t = r->result.trace;
        for (const double d : t.d_hat) {
          peak = std::max(peak, std::fabs(d));
          if (std::fabs(d) > threshold) ++on;
        }
        const double share = t.empty() ? 0.0 : 100.0 * static_cast<double>(on) / static_cast<double>(t.size());
        char pct[32];
        std::snprintf(pct, sizeof pct, "%.1f %%", share);
        md += "| `" + key + "` | " + fmt(threshold) + " | " + fmt(peak) + " | " + pct + " | " +
              (r->metrics.settling_time_s ? fmt(*r->metrics.settling_time_s) : std::string("-")) + " | " +
              (r->metrics.u_tv_V_per_s ? fmt(*r->metrics.u_tv_V_per_s) : std::string("-")) + " |\n";
      }
    }
    md += "\n";
  }
  for (const ClaimSection& sec : cf.sections) {
    if (!sum.tally.count(sec.id)) continue;
    md += "## " + sec.title + "\n\n" + sec.note + "\n\n" + table_head;
    int k = 0;
    for (const ClaimRow& r : sum.rows)
      if (r.section == sec.id) md += table_row(section_label(sec.id, ++k), r);
    md += "\n";
  }
  md += "## Metrics of every run\n\n";
  for (const ScenarioRun& run : sum.runs) {
    std::string label = run.scenario.name;
    for (const auto& [k, i] : variants)
      if (&sum.runs[i] == &run) label = k;
    md += "### `" + label + "`\n\n" + run.scenario.description + "\n\n";
    md +=
        "| controller | rise [s] | settling [s] | overshoot [%] | convergence [s] | IAE [rad s] | RMS e after "
        "transient [rad] | max e after transient [rad] | max D-D̂ after transient [rad/s²] | u TV [V/s] | u sign changes "
        "[1/s] | u HF RMS [V] | U RMS [V] |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const ControllerRun& r : run.runs) {
      const Metrics& m = r.metrics;
      const auto o = [](const std::optional<double>& v) { return v ? fmt(*v) : std::string("-"); };
      md += "| " + r.result.controller + (r.result.diverged ? " (diverged)" : "") + " | " + o(m.rise_time_s) + " | " +
            o(m.settling_time_s) + " | " + o(m.overshoot_pct) + " | " + o(m.convergence_time_s) + " | " + fmt(m.iae) +
            " | " + fmt(m.rms_error_rad) + " | " + fmt(m.max_abs_error_rad) + " | " + fmt(m.max_observer_error) +
            " | " + o(m.u_tv_V_per_s) + " | " + o(m.u_sign_changes_per_s) + " | " + o(m.u_hf_rms_V) + " | " +
            fmt(m.control_rms_V) + " |\n";
    }
    md += "\n";
  }
  if (opt.figures && !cf.figures.empty()) {
    md += "## Figures\n\n";
    for (const FigureSpec& f : cf.figures)
      md += "- " + f.title + " (`" + f.scenario + "`): ![" + f.id + "](figures/" + f.id + ".svg)\n";
    md += "\n";
  }
  // Sections from other engines (sections.cpp): the theory check, and the
  // equal-effort fronts with --pareto.
  {
    std::vector<std::string> paths;
    for (const std::string& f : cf.scenario_files) paths.push_back((fs::path(opt.scenario_dir) / f).string());
    md += detail::theory_section(paths, opt, tx);
    if (opt.pareto) md += detail::pareto_section(paths, opt, tx);
  }
  sum.report_markdown = md;

  // 5. Write (into the transaction: nothing is published unless all of it is written).
  nlohmann::json all;
  all["provenance"] = paper_provenance(opt);
  all["scenarios"] = nlohmann::json::object();
  for (std::size_t i = 0; i < sum.runs.size(); ++i) {
    const ScenarioRun& run = sum.runs[i];
    std::string label;
    for (const auto& [k, vi] : variants)
      if (vi == i) label = k;
    all["scenarios"][label] = scenario_json(run);
    if (label != run.scenario.name) continue;  // variants: metrics only
    for (const ControllerRun& r : run.runs) {
      io::OutputFile& f = tx.open_file(run.scenario.name + "/" + trace_file_name(r));
      write_trace_csv(r.result.trace, f, &run.scenario);
      f.close();
    }
  }
  nlohmann::json claims_json = nlohmann::json::array();
  for (const ClaimRow& r : sum.rows)
    claims_json.push_back({{"claim", r.text},
                           {"scenario", r.scenario},
                           {"paper", r.has_paper ? nlohmann::json(r.paper) : nlohmann::json(nullptr)},
                           {"ours", r.has_ours ? nlohmann::json(r.ours) : nlohmann::json(nullptr)},
                           {"unit", r.unit},
                           {"holds", r.held},
                           {"reason", r.reason},
                           {"variant", r.variant.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.variant)},
                           {"section", r.section.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.section)}});
  all["claims"] = claims_json;
  tx.write_file("metrics.json", all.dump(2) + "\n");
  if (opt.figures) {
    for (const FigureSpec& f : cf.figures) {
      const ScenarioRun& run = sum.runs[by_name.at(f.scenario)];
      Figure fig;
      fig.title = f.title + " (" + f.scenario + ")";
      fig.xlabel = "time t [s]";
      if (f.signal == "tracking") {
        fig.ylabel = "pitch angle θ [rad]";
        const Trace& t0 = run.runs.front().result.trace;
        fig.series.push_back({"reference θ_d", t0.t_s, t0.theta_ref_rad, "lines lw 2 dt 2 lc rgb 'black'"});
      } else if (f.signal == "error") {
        fig.ylabel = "tracking error e = θ - θ_d [rad]";
      } else if (f.signal == "observer_error") {
        fig.ylabel = "observer error D - D̂ [rad/s²]";
      } else if (f.signal == "control") {
        fig.ylabel = "command U [V]";
      } else {
        fig.ylabel = "sliding variable s";
      }
      for (const ControllerRun& r : run.runs) {
        const Trace& t = r.result.trace;
        std::vector<double> y;
        if (f.signal == "tracking") y = t.theta_rad;
        else if (f.signal == "error") y = t.error_rad;
        else if (f.signal == "control") y = t.u_V;
        else if (f.signal == "sliding") y = t.s;
        else {
          y.resize(t.size());
          for (std::size_t i = 0; i < t.size(); ++i) y[i] = t.d[i] - t.d_hat[i];
        }
        fig.series.push_back({r.result.controller, t.t_s, y, ""});
      }
      add_figure(fig, tx, "figures/" + f.id);
    }
  }
  tx.write_file("report.md", md);
  tx.commit();
  return sum;
}

std::string claims_text_table(const PaperSummary& s) {
  // Aligned by display width (claims hold "D̂", "rad/s²", "·"): io/text.hpp.
  std::vector<std::vector<std::string>> rows;
  int i = 0;
  std::map<std::string, int> in_section;
  for (const ClaimRow& r : s.rows) {
    // N: the paper's row; N': row N under a variant reading; E1: a section's row.
    const std::string label = !r.section.empty() ? section_label(r.section, ++in_section[r.section])
                              : r.variant.empty() ? std::to_string(++i)
                                                  : std::to_string(i) + "'";
    rows.push_back({label, io::truncate_to_width(r.text, 62), io::truncate_to_width(r.scenario, 16),
                    r.has_paper ? fmt(r.paper) + " " + r.unit : "-", r.has_ours ? fmt(r.ours) + " " + r.unit : "-",
                    r.held ? "yes" : "no"});
  }
  const std::vector<io::Align> align{io::Align::kRight, io::Align::kLeft, io::Align::kLeft,
                                     io::Align::kLeft,  io::Align::kLeft, io::Align::kLeft};
  std::string out = io::render_table({"#", "claim", "scenario", "paper", "ours", "holds"}, rows, align) +
                    std::to_string(s.held) + " of " + std::to_string(s.claims) + " rows hold";
  for (const auto& [id, t] : s.tally) out += "; " + id + ": " + std::to_string(t.second) + " of " + std::to_string(t.first);
  return out + "\n";
}

}  // namespace eostab
