#include "eostab/report/paper.hpp"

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
  std::map<std::string, std::string> reason_by_scenario;
};

struct ClaimsFile {
  std::vector<std::string> scenario_files;
  std::vector<FigureSpec> figures;
  std::vector<Claim> claims;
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
  check_keys(root, path, "paper", {"scenarios", "figure", "claim"});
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
  const toml::array* claims = root.get_as<toml::array>("claim");
  if (claims == nullptr || claims->empty()) fail(root, path, "claim", "expected at least one [[claim]]");
  for (const toml::node& cn : *claims) {
    const toml::table* t = cn.as_table();
    if (t == nullptr) fail(cn, path, "claim", "expected [[claim]] tables");
    check_keys(*t, path, "claim",
               {"text", "source", "kind", "scenarios", "controller", "baseline", "metric", "paper", "unit",
                "tolerance_pct", "tolerance_abs", "reason", "overrides"});
    Claim c;
    c.text = get_str(*t, path, "claim", "text", true);
    c.source = get_str(*t, path, "claim", "source", false);
    c.kind = get_str(*t, path, "claim", "kind", true);
    if (c.kind != "value" && c.kind != "reduction" && c.kind != "at_most" && c.kind != "less")
      fail(*t->get("kind"), path, "claim.kind",
           "expected one of: value, reduction, at_most, less (got \"" + c.kind + "\")");
    c.scenarios = get_str_list(*t, path, "claim", "scenarios", true);
    c.overrides = get_str_list(*t, path, "claim", "overrides", false);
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
  for (const Claim& c : cf.claims) {
    for (const std::string& s : c.scenarios) {
      if (!by_name.count(s))
        throw ScenarioError(claims_path, 0, 0, "claim.scenarios",
                            "no scenario named \"" + s + "\" among the listed files (claim \"" + c.text + "\")");
      if (c.overrides.empty()) continue;
      const std::string key = variant_key(s, c.overrides);
      if (variants.count(key)) continue;
      std::vector<std::string> ov = opt.overrides;
      ov.insert(ov.end(), c.overrides.begin(), c.overrides.end());
      Scenario sc = load_scenario_file(scenarios[by_name[s]].source, ov);
      variants[key] = scenarios.size();
      scenarios.push_back(std::move(sc));
    }
  }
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

  // 3. Claims.
  for (const Claim& c : cf.claims) {
    for (const std::string& s : c.scenarios) {
      const std::string key = c.overrides.empty() ? s : variant_key(s, c.overrides);
      const ScenarioRun& run = sum.runs[variants.at(key)];
      ClaimRow row;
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
      const auto it = c.reason_by_scenario.find(s);
      row.reason = row.held ? "-" : (it != c.reason_by_scenario.end() ? it->second : c.reason_all);
      if (row.held && it != c.reason_by_scenario.end() && it->second.find("chosen") != std::string::npos)
        row.reason = it->second;
      ++sum.claims;
      if (row.held) ++sum.held;
      sum.rows.push_back(row);
    }
  }

  // 4. Report text.
  std::string md = "# eostab reproduction of the I-NFTSMC + NDOB paper\n\n";
  md += "Generated by `eostab paper` from `" + claims_path + "` and the scenario files it lists. ";
  md += "Open choices are explained in docs/reproduction.md.\n\n";
  if (!opt.overrides.empty()) {
    md += "Overrides:";
    for (const auto& o : opt.overrides) md += " `--set " + o + "`";
    md += "\n\n";
  }
  md += "## The paper's numbers\n\n";
  md += "| # | claim | section | scenario | paper | ours | difference | holds | reason where they differ |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  int idx = 0;
  for (const ClaimRow& r : sum.rows) {
    md += "| " + std::to_string(++idx) + " | " + cell(r.text) + " | " + cell(r.source) + " | `" + r.scenario + "` | " +
          (r.has_paper ? fmt(r.paper) + " " + r.unit : std::string("-")) + " | " +
          (r.has_ours ? fmt(r.ours) + " " + r.unit : std::string("-")) + " | " + r.difference + " | " +
          (r.held ? "yes" : "**no**") + " | " + cell(r.reason) + " |\n";
  }
  md += "\n" + std::to_string(sum.held) + " of " + std::to_string(sum.claims) + " rows hold.\n\n";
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
  sum.report_markdown = md;

  // 5. Write (into the transaction: nothing is published unless all of it is written).
  nlohmann::json all;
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
      write_trace_csv(r.result.trace, f);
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
                           {"reason", r.reason}});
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
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-3s %-62s %-16s %-14s %-14s %-5s\n", "#", "claim", "scenario", "paper", "ours",
                "holds");
  out += line;
  int i = 0;
  for (const ClaimRow& r : s.rows) {
    const std::string text = r.text.size() > 62 ? r.text.substr(0, 59) + "..." : r.text;
    const std::string sc = r.scenario.size() > 16 ? r.scenario.substr(0, 13) + "..." : r.scenario;
    std::snprintf(line, sizeof line, "%-3d %-62s %-16s %-14s %-14s %-5s\n", ++i, text.c_str(), sc.c_str(),
                  r.has_paper ? (fmt(r.paper) + " " + r.unit).c_str() : "-",
                  r.has_ours ? (fmt(r.ours) + " " + r.unit).c_str() : "-", r.held ? "yes" : "no");
    out += line;
  }
  std::snprintf(line, sizeof line, "%d of %d rows hold\n", s.held, s.claims);
  return out + line;
}

}  // namespace eostab
