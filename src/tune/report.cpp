// eostab tune outputs: tune.json, tuned_params.h, the summary table, the
// convergence figure and the staged writing of DIR (see eostab/tune/report.hpp).
#include "eostab/tune/report.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "eostab/io/output.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/sim/ctrl_c_source.hpp"
#include "eostab/report/run_outputs.hpp"
#include "eostab/report/figures.hpp"

namespace eostab::tune {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string g6(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string scale_name(Scale s) { return s == Scale::kLog ? "log" : "linear"; }

std::string type_name(schema::Type t) {
  switch (t) {
    case schema::Type::kInteger: return "integer";
    case schema::Type::kOddInteger: return "odd-integer";
    default: return "real";
  }
}

json values_json(const TuneResult& r, const std::vector<double>& values) {
  json v = json::object();
  for (std::size_t i = 0; i < r.parameters.size() && i < values.size(); ++i) {
    const schema::Type t = r.parameters[i].type;
    if (t == schema::Type::kInteger || t == schema::Type::kOddInteger) v[r.parameters[i].parameter.key] = std::llround(values[i]);
    else v[r.parameters[i].parameter.key] = values[i];
  }
  return v;
}

std::vector<Constraint> constraints_of(const TuneProblem& pb) {
  std::vector<Constraint> out;
  for (const std::string& c : pb.constraints) out.push_back(parse_constraint(c));
  return out;
}

json robust_stats(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  std::vector<std::pair<double, std::uint64_t>> pairs;
  for (std::size_t i = 0; i < v.size(); ++i) pairs.emplace_back(v[i], i);
  const sweep::Stat s = sweep::statistics(pairs);
  return {{"n", s.n},     {"mean", s.mean}, {"std", s.std},     {"p5", s.p5},
          {"p50", s.p50}, {"p95", s.p95},   {"min", s.min},     {"worst", s.worst}};
}

json evaluation_json(const TuneResult& r, const Evaluation& e, const std::vector<Constraint>& cons) {
  json j;
  j["values"] = values_json(r, e.values);
  j["valid"] = e.valid;
  j["objective"] = e.valid ? json(e.objective) : json(nullptr);
  json c = json::array();
  for (std::size_t k = 0; k < cons.size(); ++k) {
    json ck;
    ck["constraint"] = cons[k].text;
    ck["value"] = e.valid && k < e.constraints.size() ? json(e.constraints[k]) : json(nullptr);
    ck["holds"] = e.valid && k < e.constraints.size() && cons[k].violation(e.constraints[k]) <= 0.0;
    c.push_back(ck);
  }
  j["constraints"] = c;
  j["feasible"] = e.feasible;
  if (!e.valid) j["reason"] = e.reason;
  return j;
}

std::string pad(const std::string& s, std::size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); }
std::string rpad(const std::string& s, std::size_t w) { return std::string(w > s.size() ? w - s.size() : 0, ' ') + s; }

std::string metric_text(const json& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end() || !it->is_number()) return "-";
  return g6(it->get<double>());
}

/// "F = 4.2705149181048139, k = 0.5": the values in full (they can be pasted into --set).
std::string point_text(const TuneResult& r, const std::vector<double>& values) {
  std::string s;
  for (std::size_t i = 0; i < r.parameters.size() && i < values.size(); ++i) {
    char buf[40];
    const auto res = std::to_chars(buf, buf + sizeof buf, values[i]);
    s += (s.empty() ? "" : ", ") + r.parameters[i].parameter.key + " = " + std::string(buf, res.ptr);
  }
  return s;
}

}  // namespace

json tune_json(const TuneProblem& pb, const TuneOptions& opt, const TuneResult& r) {
  const std::vector<Constraint> cons = constraints_of(pb);
  json j;
  j["format"] = "eostab-tune-1";
  j["provenance"] = provenance("eostab.tune", 1, &r.comparison.scenario);
  j["scenario"] = {{"name", r.scenario}, {"source", pb.scenario_source}, {"set", pb.overrides}};
  j["controller"] = {{"name", r.controller}, {"type", r.controller_type}};
  json params = json::array();
  for (const TunedParameter& p : r.parameters)
    params.push_back({{"key", p.parameter.key},
                      {"low", p.parameter.low},
                      {"high", p.parameter.high},
                      {"scale", scale_name(p.parameter.scale)},
                      {"type", type_name(p.type)},
                      {"original", p.original},
                      {"best", p.best}});
  j["parameters"] = params;
  j["status"] = status_name(r.status);
  j["stopped"] = stop_name(r.stop);
  j["verified"] = r.verified;
  std::vector<double> best_values;
  for (const TunedParameter& p : r.parameters) best_values.push_back(p.best);
  j["best"] = values_json(r, best_values);
  j["objective"] = {{"expression", pb.objective},
                    {"statistic", pb.robust ? json(statistic_name(pb.statistic)) : json(nullptr)},
                    {"best", r.best.valid ? json(r.best.objective) : json(nullptr)},
                    {"original", r.original.valid ? json(r.original.objective) : json(nullptr)}};
  json cj = json::array();
  for (std::size_t k = 0; k < cons.size(); ++k) {
    const auto side = [&](const Evaluation& e) {
      const bool have = e.valid && k < e.constraints.size();
      return json{{"value", have ? json(e.constraints[k]) : json(nullptr)},
                  {"holds", have && cons[k].violation(e.constraints[k]) <= 0.0}};
    };
    cj.push_back({{"constraint", cons[k].text},
                  {"relation", cons[k].relation == Relation::kAtMost ? "<=" : ">="},
                  {"bound", cons[k].bound},
                  {"best", side(r.best)},
                  {"original", side(r.original)}});
  }
  j["constraints"] = cj;
  j["evaluations"] = r.evaluations;
  j["simulations"] = r.simulations;
  j["seconds"] = r.seconds;
  j["seed"] = opt.seed;
  j["options"] = {{"evaluations", opt.evaluations}, {"time_limit_s", opt.time_limit_s},
                  {"starts", opt.starts},           {"jobs", opt.jobs},
                  {"global", method_name(opt.global)}, {"local", method_name(opt.local)},
                  {"global_fraction", opt.global_fraction}, {"seed", opt.seed}};
  json starts = json::array();
  for (const StartReport& s : r.starts) {
    json sj = {{"start", s.start},
               {"seed", s.seed},
               {"evaluations", s.evaluations},
               {"global_result", s.global_result},
               {"local_result", s.local_result}};
    if (s.best && *s.best < r.history.size()) {
      const Evaluation& e = r.history[*s.best];
      sj["best_objective"] = e.valid ? json(e.objective) : json(nullptr);
      sj["best_feasible"] = e.feasible;
      sj["best_index"] = *s.best;
    }
    starts.push_back(sj);
  }
  j["starts"] = starts;
  if (pb.robust) {
    const RobustSet& rs = *pb.robust;
    j["robust"] = {{"sweep", rs.sweep_source},
                   {"sweep_name", rs.sweep_name},
                   {"sweep_scenario", rs.sweep_scenario},
                   {"sweep_seed", rs.sweep_seed},
                   {"runs", rs.runs.size()},
                   {"statistic", statistic_name(pb.statistic)},
                   {"varied", rs.varied_keys},
                   {"original_objective", robust_stats(r.original.run_objectives)},
                   {"tuned_objective", robust_stats(r.best.run_objectives)}};
  } else {
    j["robust"] = nullptr;
  }
  j["original_evaluation"] = evaluation_json(r, r.original, cons);
  j["best_evaluation"] = evaluation_json(r, r.best, cons);
  json cmp = json::object();
  if (r.comparison.runs.size() == 2) {
    cmp["original"] = metrics_json(r.comparison.runs[0]);
    cmp["tuned"] = metrics_json(r.comparison.runs[1]);
  }
  j["comparison"] = cmp;
  j["warnings"] = r.warnings;
  json h = json::array();
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    const Evaluation& e = r.history[i];
    json ej;
    ej["n"] = i;
    ej["start"] = e.start;
    ej["stage"] = stage_name(e.stage);
    ej["values"] = values_json(r, e.values);
    ej["valid"] = e.valid;
    ej["objective"] = e.valid ? json(e.objective) : json(nullptr);
    ej["constraints"] = e.valid ? json(e.constraints) : json(nullptr);
    ej["violation"] = e.violation;
    ej["feasible"] = e.feasible;
    if (!e.valid) ej["reason"] = e.reason;
    h.push_back(std::move(ej));
  }
  j["history"] = std::move(h);
  return j;
}

std::string tuned_params_header(const Scenario& sc, std::size_t index, const std::string& comment) {
  const ControllerSpec& c = sc.controllers.at(index);
  std::string out = "/*\n";
  std::string line;
  std::string text = comment;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  for (char ch : text + "\n") {
    if (ch == '\n') {
      // No "*/" inside the comment.
      for (std::size_t at = line.find("*/"); at != std::string::npos; at = line.find("*/")) line.replace(at, 2, "* /");
      out += " * " + line + "\n";
      line.clear();
    } else {
      line += ch;
    }
  }
  out +=
      " *\n"
      " * eostab_ctrl_params (include/eostab/eostab_ctrl.h) of controller \"" +
      c.name + "\" (" + c.type +
      "), the scenario's\n"
      " * values rounded to float; control_period_s is the scenario's control period. Use:\n"
      " *   eostab_ctrl ctrl;\n"
      " *   if (eostab_ctrl_init(&ctrl, &eostab_tuned_params) != EOSTAB_CTRL_OK) { ... }\n"
      " * Generated by eostab tune; do not edit (re-run the tuning).\n"
      " */\n"
      "#ifndef EOSTAB_TUNED_PARAMS_H\n#define EOSTAB_TUNED_PARAMS_H\n\n#include \"eostab/eostab_ctrl.h\"\n\n";
  // Designated initialisers in the struct's declaration order (valid C99 and
  // C++20), derived from the keys' declarations (eostab/sim/ctrl_c_source.hpp).
  out += "#define EOSTAB_TUNED_PARAMS_INIT \\\n  " +
         c_initializer(c_params(c, sc.simulation.control_period_s), CFloatStyle::kDecimal, "    ", " \\") + "\n";
  out += "\nstatic const eostab_ctrl_params eostab_tuned_params = EOSTAB_TUNED_PARAMS_INIT;\n\n#endif /* EOSTAB_TUNED_PARAMS_H */\n";
  return out;
}

std::string summary_text(const TuneProblem& pb, const TuneOptions& opt, const TuneResult& r) {
  const std::vector<Constraint> cons = constraints_of(pb);
  std::string out = "tune " + r.controller + " (" + r.controller_type + ") of " + r.scenario + ": " +
                    status_name(r.status) + ", " + std::to_string(r.evaluations) + " candidates (" +
                    std::to_string(r.simulations) + " simulations) in " + g6(r.seconds) + " s, " +
                    std::to_string(opt.starts) + " starts, seed " + std::to_string(opt.seed) +
                    ", stopped: " + stop_name(r.stop) + "\n";
  if (r.stop == Stop::kTimeLimit)
    out += "note: the time limit (" + g6(opt.time_limit_s) + " s) cut the search; the best candidate so far is kept\n";
  if (r.stop == Stop::kCancelled) out += "note: the search was cancelled; the best candidate so far is kept\n";
  std::vector<std::array<std::string, 3>> rows;
  for (const TunedParameter& p : r.parameters) rows.push_back({p.parameter.key, g6(p.original), g6(p.best)});
  const std::string obj_label =
      "objective " + pb.objective +
      (pb.robust ? " (" + std::string(statistic_name(pb.statistic)) + " of " + std::to_string(pb.robust->runs.size()) +
                       " runs)"
                 : "");
  const auto val = [](const Evaluation& e, double v) { return e.valid ? g6(v) : std::string("-"); };
  rows.push_back({obj_label, val(r.original, r.original.objective), val(r.best, r.best.objective)});
  for (std::size_t k = 0; k < cons.size(); ++k) {
    const auto side = [&](const Evaluation& e) {
      if (!e.valid || k >= e.constraints.size()) return std::string("-");
      return g6(e.constraints[k]) + (cons[k].violation(e.constraints[k]) <= 0.0 ? " holds" : " VIOLATED");
    };
    rows.push_back({cons[k].text, side(r.original), side(r.best)});
  }
  std::vector<std::array<std::string, 3>> mrows;
  if (r.comparison.runs.size() == 2) {
    const json a = metrics_json(r.comparison.runs[0]);
    const json b = metrics_json(r.comparison.runs[1]);
    for (const std::string& m : metric_names()) mrows.push_back({m, metric_text(a, m), metric_text(b, m)});
  }
  std::size_t w0 = 0, w1 = 8, w2 = 8;
  for (const auto* set : {&rows, &mrows})
    for (const auto& row : *set) {
      w0 = std::max(w0, row[0].size());
      w1 = std::max(w1, row[1].size());
      w2 = std::max(w2, row[2].size());
    }
  const auto line = [&](const std::array<std::string, 3>& row) {
    return "  " + pad(row[0], w0) + "  " + rpad(row[1], w1) + "  " + rpad(row[2], w2) + "\n";
  };
  out += line({"", "original", "tuned"});
  for (const auto& row : rows) out += line(row);
  if (!mrows.empty()) {
    out += "metrics of the scenario as written (" + r.scenario + "):\n";
    for (const auto& row : mrows) out += line(row);
  }
  for (const std::string& w : r.warnings) out += "warning: " + w + "\n";
  return out;
}

std::string failure_message(const TuneProblem& pb, const TuneOptions& opt, const TuneResult& r) {
  const std::vector<Constraint> cons = constraints_of(pb);
  const std::string where = std::to_string(r.evaluations) + " candidates (" + std::to_string(opt.starts) +
                            " starts, seed " + std::to_string(opt.seed) + ", stopped: " + stop_name(r.stop) + ")";
  if (r.status == Status::kNoValid) {
    std::string s = "tune: no candidate could be scored in " + where;
    if (!r.best.values.empty()) s += "; e.g. " + point_text(r, r.best.values) + ": " + r.best.reason;
    return s;
  }
  if (r.status != Status::kInfeasible) return "";
  std::string s = "tune: no candidate meets the constraints in " + where + "; the least violating is " +
                  point_text(r, r.best.values) + " with";
  for (std::size_t k = 0; k < cons.size() && k < r.best.constraints.size(); ++k)
    s += (k ? "," : "") + std::string(" ") + cons[k].text + ": " + g6(r.best.constraints[k]) +
         (cons[k].violation(r.best.constraints[k]) <= 0.0 ? " (holds)" : " (violated)");
  s += " and objective " + g6(r.best.objective) +
       "; relax a constraint, widen the bounds or raise --evaluations (nothing written)";
  return s;
}

Figure convergence_figure(const TuneProblem& pb, const TuneResult& r) {
  Figure f;
  f.title = r.scenario + ": tuning " + r.controller + ", best " + pb.objective + " so far";
  f.xlabel = "candidates evaluated in the start";
  f.ylabel = "best feasible objective " + pb.objective;
  std::size_t longest = 1;
  for (const StartReport& s : r.starts) {
    Series ser;
    ser.title = "start " + std::to_string(s.start);
    ser.style = "steps lw 2";
    std::size_t k = 0;
    std::optional<double> best;
    for (const Evaluation& e : r.history) {
      if (e.start != s.start) continue;
      ++k;
      if (e.feasible && (!best || e.objective < *best)) best = e.objective;
      if (best) {
        ser.x.push_back(static_cast<double>(k));
        ser.y.push_back(*best);
      }
    }
    longest = std::max(longest, k);
    if (!ser.x.empty()) f.series.push_back(std::move(ser));
  }
  if (r.original.valid) {
    f.series.push_back({std::string("original parameters") + (r.original.feasible ? "" : " (infeasible)"),
                        {1.0, static_cast<double>(longest)},
                        {r.original.objective, r.original.objective},
                        "lines lw 2 dt 2 lc rgb 'black'"});
  }
  return f;
}

void write_tune_outputs(const TuneProblem& pb, const TuneOptions& opt, const TuneResult& r, const std::string& dir,
                        bool figures) {
  if (r.comparison.runs.size() != 2 || r.tuned_toml.empty())
    throw OutputError(dir + ": the tuning has no result to write (status " + status_name(r.status) + ")");
  // Everything is staged and published together (eostab/io/transaction.hpp).
  io::OutputTransaction tx(dir);
  // TOML comments are '#' lines too: the tuned scenario (every --set and tuned value written in) says what made it.
  const Scenario tuned_sc = load_scenario_string(r.tuned_toml, pb.scenario_source);
  // Its relative paths (a PSD profile, a replay file) rebased: it runs from DIR.
  const std::string tuned_text = rebase_scenario_paths(r.tuned_toml, pb.scenario_source, tx.target_path() + "/tuned.toml");
  tx.write_file("tuned.toml",
                provenance_csv_comments(provenance("eostab.tuned-scenario", 1, &tuned_sc)) + tuned_text);
  tx.write_file("tune.json", tune_json(pb, opt, r).dump(2) + "\n");
  std::string comment = "eostab tune: controller " + r.controller + " (" + r.controller_type + ") of scenario " +
                        r.scenario + " (" + pb.scenario_source + ")\n";
  comment += "tuned: " + point_text(r, r.best.values) + "\n";
  comment += "objective " + pb.objective + " = " + g6(r.best.objective) + " (original " +
             (r.original.valid ? g6(r.original.objective) : std::string("-")) + ")\n";
  for (const std::string& c : pb.constraints) comment += "constraint " + c + "\n";
  const Scenario& tuned = tuned_sc;
  std::size_t index = 0;
  for (std::size_t i = 0; i < tuned.controllers.size(); ++i)
    if (tuned.controllers[i].name == r.controller) index = i;
  tx.write_file("tuned_params.h", tuned_params_header(tuned, index, comment));
  add_trace_csv(tx, "original.csv", r.comparison.runs[0].result.trace, &r.comparison.scenario);
  add_trace_csv(tx, "tuned.csv", r.comparison.runs[1].result.trace, &r.comparison.scenario);
  if (figures) {
    // gnuplot writes the files itself: into the staging folder, each one
    // registered with the transaction once it exists.
    const std::string png = tx.staging_path("figures/convergence.png");
    (void)tx.staging_path("figures/convergence.svg");
    write_figure(convergence_figure(pb, r), png.substr(0, png.size() - 4));
    const fs::path folder = fs::path(png).parent_path();
    write_comparison_figures(r.comparison, folder.string());
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    for (const std::string& name : names)
      if (name != "convergence.png" && name != "convergence.svg") (void)tx.staging_path("figures/" + name);
  }
  tx.commit();
}

}  // namespace eostab::tune
