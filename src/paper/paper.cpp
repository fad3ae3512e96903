// eostab paper: the runner. Loads the claims file and every scenario and
// variant it names (all validated before anything runs), runs them, checks
// each claim, runs the engines of the report's extra sections (the theory
// check, the equal-effort fronts), and hands everything to the report's
// writers (eostab/report/paper_report.hpp).
#include "eostab/paper/paper.hpp"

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
#include "eostab/io/parse.hpp"
#include "eostab/pareto/report.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/sim/scenario.hpp"
#include "sections.hpp"

namespace eostab {

namespace fs = std::filesystem;

namespace {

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

/// A located error at a [[chosen]] table of the claims file.
[[noreturn]] void fail_chosen(const Chosen& ch, const std::string& file, const std::string& key, const std::string& msg) {
  throw ScenarioError(file, ch.line, ch.column, key, msg);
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

/// A claim row whose gains come from a shipped front (claim.front).
struct FrontRow {
  std::string label;                       ///< the row's scenario column
  std::vector<std::string> not_converged;  ///< controllers whose point is not converged
};

/// Reads each claim's front, appends the two points' overrides to the claim's
/// own, and says which points are not converged. Located errors at claim.front.
std::map<const Claim*, FrontRow> resolve_fronts(ClaimsFile& cf, const std::string& claims_path,
                                                const std::string& scenario_dir) {
  std::map<const Claim*, FrontRow> out;
  for (Claim& c : cf.claims) {
    if (!c.front) continue;
    const Claim::FrontRef& f = *c.front;
    const auto fail = [&](const std::string& key, const std::string& msg) {
      throw ScenarioError(claims_path, f.line, f.column, key, msg);
    };
    const std::string file = (fs::path(scenario_dir) / f.file).string();
    pareto::ParetoResult pr;
    try {
      pr = pareto::result_from_json(nlohmann::json::parse(io::read_input(file, io::kParetoResult)));
    } catch (const nlohmann::json::exception& e) {
      fail("claim.front.file", file + ": not JSON (" + e.what() + ")");
    } catch (const pareto::ParetoError& e) {
      fail("claim.front.file", file + ": " + e.what());
    }
    if (pr.scenario != c.scenarios.front())
      fail("claim.front.file", file + " holds fronts of scenario " + quoted_text(pr.scenario) + ", the claim's is " +
                                   quoted_text(c.scenarios.front()));
    FrontRow row;
    for (const std::string& name : {c.controller, c.baseline}) {
      const pareto::Front* front = nullptr;
      for (const pareto::Front& x : pr.fronts)
        if (x.controller == name && f.effort == pareto::effort_name(x.kind)) front = &x;
      if (front == nullptr) fail("claim.front.effort", file + " has no " + f.effort + " front of " + quoted_text(name));
      const pareto::Point* point = nullptr;
      std::string have;
      for (const pareto::Point& p : front->points) {
        const std::string b = pareto::bound_text(front->kind, p.limits);
        have += (have.empty() ? "" : ", ") + b;
        if (b == f.bound) point = &p;
      }
      if (point == nullptr)
        fail("claim.front.bound", "no point at " + quoted_text(f.bound) + " on the " + f.effort + " front of " + name +
                                      " in " + file + " (it has: " + have + ")");
      if (!point->feasible)
        fail("claim.front.bound", name + " has no feasible point at " + f.effort + " " + f.bound + " in " + file);
      c.overrides.insert(c.overrides.end(), point->overrides.begin(), point->overrides.end());
      if (!point->converged) row.not_converged.push_back(name);
    }
    row.label = c.scenarios.front() + " at the optima of " + f.file + " (" + f.effort + " " + f.bound + ")";
    out[&c] = std::move(row);
  }
  return out;
}

std::string node_text(const toml::node& n) {
  if (n.is_string()) return *n.value<std::string>();
  if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
  if (n.is_number()) return paper_number(*n.value<double>());
  return "(a table)";
}

}  // namespace

PaperSummary run_paper(const PaperOptions& opt) {
  const std::string claims_path = (fs::path(opt.scenario_dir) / "paper.toml").string();
  ClaimsFile cf = load_claims(claims_path);
  // Rows from a shipped front: their gains are the front points' optima.
  const std::map<const Claim*, FrontRow> front_rows = resolve_fronts(cf, claims_path, opt.scenario_dir);

  // 1. Load every scenario and variant (validation before anything runs or is written).
  std::vector<Scenario> scenarios;
  std::map<std::string, std::size_t> by_name;
  for (const std::string& f : cf.scenario_files) {
    Scenario sc = load_scenario_file((fs::path(opt.scenario_dir) / f).string(), opt.overrides);
    require_single_axis(sc, "eostab paper");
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
      fail_chosen(ch, claims_path, "chosen.scenario", "no scenario named " + quoted_text(ch.scenario));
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
  for (ClaimBasis b : kClaimBases) sum.basis_tally[b] = {0, 0};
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
  for (const Variant& v : cf.variants) {
    for (const Claim& c : cf.claims) {
      if (std::find(c.variants.begin(), c.variants.end(), v.id) == c.variants.end()) continue;
      for (const std::string& s : c.scenarios) {
        const ScenarioRun& run = sum.runs[by_name.at(s)];
        if (find_run(run, v.controller) == nullptr)
          throw ScenarioError(claims_path, 0, 0, "variant.controller",
                              "scenario \"" + s + "\" has no controller \"" + v.controller + "\"");
      }
    }
  }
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
      row.basis = c.basis_by_row.at(reading.empty() ? s : s + "@" + reading);  // every row's key (load_claims)
      const auto front_row = front_rows.find(&c);
      if (front_row != front_rows.end()) row.scenario = front_row->second.label;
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
            (d >= 0 ? "+" : "") + paper_number(d) + " " + c.unit + " (" + (d >= 0 ? "+" : "") + paper_number(100.0 * d / c.paper) + " %)";
        row.held = std::fabs(d) <= c.tolerance_pct / 100.0 * std::fabs(c.paper);
      } else if (c.kind == "reduction" && v && vb && vbv != 0.0) {
        row.ours = 100.0 * (1.0 - *v / vbv);
        row.has_ours = true;
        const double d = row.ours - c.paper;
        row.difference = (d >= 0 ? "+" : "") + paper_number(d) + " points";
        row.held = std::fabs(d) <= c.tolerance_pct;
      } else if (c.kind == "at_most" && v) {
        row.ours = *v;
        row.has_ours = true;
        const double d = *v - c.paper;
        row.difference = (d >= 0 ? "+" : "") + paper_number(d) + " " + c.unit;
        row.held = *v <= c.paper + c.tolerance_abs;
      } else if (c.kind == "less" && v && vb) {
        row.ours = *v;
        row.has_ours = true;
        row.difference = "vs " + c.baseline + " " + paper_number(vbv) + " " + c.unit;
        row.held = *v < vbv;
      } else {
        row.difference = "metric undefined (did not settle/converge, or diverged)";
      }
      if (front_row != front_rows.end() && !front_row->second.not_converged.empty()) {
        // an optimum that more search still moved is not a verdict (docs/pareto.md)
        row.held = false;
        std::string names;
        for (const std::string& n : front_row->second.not_converged) names += (names.empty() ? "" : ", ") + n;
        row.difference += " (not converged: " + names + ")";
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
        std::pair<int, int>& by_basis = sum.basis_tally[row.basis];
        ++by_basis.first;
        if (row.held) ++by_basis.second;
      } else {
        std::pair<int, int>& tally = sum.tally[reading.empty() ? c.section : reading];
        ++tally.first;
        if (row.held) ++tally.second;
      }
      sum.rows.push_back(row);
    }
  }

  // 4. What the report shows beyond the rows.
  PaperReport R;
  R.claims = &cf;
  R.summary = &sum;
  R.scenario_dir = opt.scenario_dir;
  R.overrides = opt.overrides;
  R.figures = opt.figures;
  R.run_labels.resize(sum.runs.size());
  R.run_is_shipped.assign(sum.runs.size(), false);
  for (const auto& [key, i] : variants) {
    R.run_labels[i] = key;
    R.run_is_shipped[i] = key == sum.runs[i].scenario.name;
  }
  for (const auto& [id, pairs] : variant_runs)
    for (const auto& [shipped, variant] : pairs) R.variant_runs[id].emplace_back(variants.at(shipped), variants.at(variant));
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
    R.chosen_values.push_back(std::move(value));
  }
  // Sections from other engines (sections.cpp): the theory check, and the
  // equal-effort fronts with --pareto.
  {
    std::vector<std::string> paths;
    for (const std::string& f : cf.scenario_files) paths.push_back((fs::path(opt.scenario_dir) / f).string());
    R.engine_sections += detail::theory_section(paths, opt, tx);
    if (opt.pareto) R.engine_sections += detail::pareto_section(paths, opt, tx);
  }

  // 5. Write (into the transaction: nothing is published unless all of it is written).
  sum.report_markdown = paper_markdown(R);
  add_paper_outputs(R, tx);
  tx.commit();
  return sum;
}

}  // namespace eostab
