// eostab paper: the theory and Pareto sections of report.md (sections.hpp).
#include "sections.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "eostab/io/input.hpp"
#include "eostab/pareto/report.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/theory/theory.hpp"

namespace eostab::detail {

namespace {

std::string g(double v, const char* f = "%.3g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::string theory_section(const std::vector<std::string>& paths, const PaperOptions& opt, io::OutputTransaction& tx) {
  std::string md = "## Theory check\n\n";
  md += "Along law (9), ṡ = ρ(ė)(D̃ − K sgn s) with ρ(ė) = (p/(βq))|ė|^(p/q−1): the paper's V̇ ≤ −ε|s| drops ρ, "
        "which is 0 at ė = 0, so its implied reaching time |s(0)|/ε is not a bound. The reaching bound below keeps ρ "
        "(a comparison ODE, docs/theory.md); the sliding phase on surface (7) is integrated exactly. "
        "`eostab theory SCENARIO` gives the same tables with a larger grid.\n\n";
  md += "| scenario | controller | s(0) | paper's \\|s(0)\\|/ε [s] | simulated reach [s] | reaching bound [s] | "
        "paper's bound off by | simulated slide [s] | ideal slide [s] | T_s bound [s] | proof's conditions |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string detail;
  std::size_t cases = 0, violations = 0, paper_fails = 0;
  // What the bounds rest on (theory::Case): the headline says it.
  std::size_t same_loop = 0, run_ddot = 0, run_sigma = 0;
  double ddot_used_max = 0.0;
  std::vector<std::string> same_loop_in, run_ddot_in;
  const auto note = [](std::vector<std::string>& in, const std::string& name) {
    if (std::find(in.begin(), in.end(), name) == in.end()) in.push_back(name);
  };
  for (const std::string& path : paths) {
    const std::string text = io::read_input(path, io::kScenarioFile);
    theory::TheoryOptions to;
    const std::string name = load_scenario_string(text, path, opt.overrides).name;
    const bool grid = std::find(opt.theory_grid_scenarios.begin(), opt.theory_grid_scenarios.end(), name) !=
                      opt.theory_grid_scenarios.end();
    if (grid) to.grid_errors_rad = opt.theory_grid_rad;
    else to.grid_errors_rad.clear();
    to.overrides = opt.overrides;
    to.jobs = opt.jobs;
    const theory::TheoryResult r = theory::analyse(text, path, to);
    tx.write_file("theory/" + r.scenario + ".json", theory::theory_json(r).dump(2) + "\n");
    violations += r.violations();
    for (const theory::ControllerTheory& c : r.controllers) {
      cases += 1 + c.grid.size();
      paper_fails += c.nominal.paper_holds ? 0 : 1;
      for (const theory::Case& x : c.grid) paper_fails += x.paper_holds ? 0 : 1;
      std::vector<const theory::Case*> all{&c.nominal};
      for (const theory::Case& x : c.grid) all.push_back(&x);
      for (const theory::Case* x : all) {
        if (x->same_closed_loop) {
          ++same_loop;
          note(same_loop_in, r.scenario);
        }
        if (x->uses_run_ddot) {
          ++run_ddot;
          ddot_used_max = std::max(ddot_used_max, x->ddot_max_used_rad_s3);
          note(run_ddot_in, r.scenario);
        }
        run_sigma += x->sigma_on ? 1 : 0;
      }
      const theory::Case& k = c.nominal;
      const theory::Conditions& q = c.conditions;
      std::string fails;
      if (!q.f_covers) fails += " F < |D̃(0)|;";
      if (!q.k_le_l) fails += " k > l;";
      if (!q.n_nonnegative) fails += " N < 0;";
      if (!q.d_constant) fails += " Ḋ ≠ 0 (max " + g(q.ddot_max_rad_s3) + " rad/s³);";
      if (!q.gain_covers) fails += " K ≤ |D̃| somewhere;";
      if (!q.ideal_loop) fails += " not an ideal loop;";
      const std::string off = k.reach_sim_s && k.paper_implied_s > 0
                                  ? g(*k.reach_sim_s / k.paper_implied_s, "%.2f") + "× (" +
                                        g(*k.reach_sim_s - k.paper_implied_s, "%+.3f") + " s)"
                                  : std::string("-");
      md += "| `" + r.scenario + "` | " + c.name + " | " + g(k.s0, "%.4g") + " | " + g(k.paper_implied_s, "%.3f") +
            " | " + (k.reach_sim_s ? g(*k.reach_sim_s, "%.3f") : std::string("-")) + " | " +
            (k.bound.available ? g(k.bound.time_s, "%.3f") : std::string("none")) + " | " +
            (k.paper_holds ? std::string("holds") : off) + " | " +
            (k.sliding_sim_s ? g(*k.sliding_sim_s, "%.3f") : std::string("-")) + " | " +
            g(k.sliding_to_threshold_s, "%.3f") + " | " + g(k.sliding_bound_s, "%.3f") + " | " +
            (fails.empty() ? std::string("all hold") : "fail:" + fails) + " |\n";
    }
    detail += theory::theory_markdown(r, 3);
  }
  md += "\nOver " + std::to_string(cases) + " cases (each scenario's own initial state, and on";
  for (const std::string& n : opt.theory_grid_scenarios) md += " `" + n + "`";
  md += " the grid e(0) ∈ {";
  for (std::size_t i = 0; i < opt.theory_grid_rad.size(); ++i) md += (i ? ", " : "") + g(opt.theory_grid_rad[i]);
  md += "} rad from rest) the reaching bound is violated in " + std::to_string(violations) +
        " (tolerance: two control periods) and the paper's |s(0)|/ε in " + std::to_string(paper_fails) + ".";
  const auto names = [](const std::vector<std::string>& in) {
    std::string out;
    for (const std::string& n : in) out += std::string(out.empty() ? "" : ", ") + "`" + n + "`";
    return out;
  };
  if (same_loop > 0)
    md += " Without a disturbance (" + std::to_string(same_loop) + " cases, " + names(same_loop_in) +
          ") D̃ ≡ 0 and the comparison system is the closed loop itself: the check compares the simulated loop "
          "against the same closed loop, so its agreement is a consistency check, not an independent prediction.";
  if (run_ddot > 0)
    md += " With a disturbance (" + std::to_string(run_ddot) + " cases, " + names(run_ddot_in) +
          ") the bound is conditional on the simulated run: its D̄ takes the run's Ḋ_max (up to " +
          g(ddot_used_max) + " rad/s³), and where γ acts, σ's switch time is read from the run too; it is not an "
          "a-priori guarantee.";
  if (run_sigma > 0)
    md += " In " + std::to_string(run_sigma) + " of the " + std::to_string(cases) +
          " cases the bound takes K = ε + γ(t) from the time σ switched on in the run (column \"K used\").";
  md += " The detail per scenario follows (also in theory/*.json).\n\n";
  return md + detail;
}

std::string pareto_section(const std::vector<std::string>& paths, const PaperOptions& opt, io::OutputTransaction& tx) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string md = "## Bounded-effort comparison\n\n";
  std::string body;
  std::size_t evaluations = 0;
  for (const std::string& path : paths) {
    pareto::ParetoProblem pb;
    pb.scenario_text = io::read_input(path, io::kScenarioFile);
    pb.scenario_source = path;
    pb.overrides = opt.overrides;
    for (pareto::EffortKind k : pareto::kEffortKinds) pb.bounds[k] = pareto::default_bounds(k);
    pb.joint = pareto::default_joint_bounds();
    for (const char* t : pareto::kDefaultAddedLaws) pb.add_laws.emplace_back(t);
    pareto::ParetoOptions po;
    po.seed = opt.pareto_seed;
    po.evaluations = opt.pareto_evaluations;
    po.jobs = opt.jobs;
    const pareto::ParetoResult r = pareto::pareto(pb, po);
    evaluations += r.evaluations;
    pareto::add_pareto_outputs(pb, po, r, tx, "pareto/" + r.scenario, opt.figures);
    body += "### `" + r.scenario + "` (" + r.objective + ")\n\n";
    body += pareto::verdict_markdown(r, 4);
    body += pareto::containment_markdown(r, 4);
    if (opt.figures)
      for (pareto::EffortKind k : pareto::kSeriesKinds)
        body += "![" + std::string(pareto::effort_name(k)) + "](pareto/" + r.scenario + "/figures/pareto-" +
                pareto::effort_name(k) + ".svg)\n";
    body += "\n";
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  md += "Each controller's gains tuned with `eostab tune`'s engine (" + std::to_string(opt.pareto_evaluations) +
        " candidates per point, seed " + std::to_string(opt.pareto_seed) +
        ") to minimise the time metric under each effort bound; a cell is the optimum's time and (its three efforts: "
        "peak V / RMS V / chattering V/s); only the joint series bounds all three, so only there is the effort equal. " +
        std::to_string(evaluations) + " candidates in " + g(s, "%.0f") +
        " s. `eostab pareto SCENARIO` draws the same fronts (docs/pareto.md).\n\n";
  return md + body;
}

}  // namespace eostab::detail
