// eostab theory: the check as JSON (theory.json), Markdown (the section of
// report.md and DIR/theory.md) and aligned text (the terminal).
#include <cstdio>

#include "eostab/theory/theory.hpp"

namespace eostab::theory {

namespace {

using nlohmann::json;

std::string g(double v, const char* f = "%.3g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string opt_s(const std::optional<double>& v) { return v ? g(*v, "%.3f") : std::string("-"); }
json opt_j(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json case_json(const Case& k) {
  json j;
  j["e0_rad"] = k.e0_rad;
  j["e_dot0_rad_s"] = k.e_dot0_rad_s;
  j["s0"] = k.s0;
  j["paper_implied_reaching_s"] = k.paper_implied_s;
  j["paper_implied_holds"] = k.paper_holds;
  j["sigma_on"] = k.sigma_on;
  j["sigma_from_s"] = k.sigma_from_s;
  j["reaching_bound"] = {{"available", k.bound.available},
                         {"time_s", k.bound.available ? json(k.bound.time_s) : json(nullptr)},
                         {"why", k.bound.why},
                         {"e_bound_rad", k.bound.e_bound_rad},
                         {"min_margin_rad_s2", k.bound.min_margin_rad_s2},
                         {"holds", k.bound_holds}};
  j["reaching_simulated_s"] = opt_j(k.reach_sim_s);
  j["e_r_rad"] = k.e_r_rad;
  j["sliding_exact_s"] = k.sliding_exact_s;
  j["sliding_bound_s"] = k.sliding_bound_s;
  j["sliding_to_threshold_s"] = k.sliding_to_threshold_s;
  j["sliding_simulated_s"] = opt_j(k.sliding_sim_s);
  j["total_bound_s"] = k.bound.available ? json(k.total_bound_s) : json(nullptr);
  j["bound_basis"] = {{"same_closed_loop", k.same_closed_loop},
                      {"conditional_on_run_ddot", k.uses_run_ddot},
                      {"ddot_max_used_rad_s3", k.ddot_max_used_rad_s3},
                      {"conditional_on_sigma_switch", k.sigma_on}};
  return j;
}

std::string yes(bool b) { return b ? "yes" : "**no**"; }

// What the nominal case's bound rests on besides the law (Case::same_closed_loop, uses_run_ddot, sigma_on).
std::string basis_sentence(const Case& k) {
  std::string out;
  if (k.same_closed_loop)
    out = "No disturbance (D̃ ≡ 0): the comparison system is this closed loop itself, so the check compares the "
          "simulated loop against the same closed loop (a consistency check, not an independent prediction)";
  else if (k.uses_run_ddot)
    out = "With a disturbance the bound is conditional on this simulated run: D̄ takes its Ḋ_max = " +
          g(k.ddot_max_used_rad_s3) + " rad/s³ (up to the reach)";
  else
    out = "A constant disturbance (Ḋ = 0): D̄ = |D̃(0)| e^(−lt) as in the proof, a priori";
  if (k.sigma_on)
    out += std::string(k.same_closed_loop || !k.uses_run_ddot ? "; " : ", and ") + "K = ε + γ(t) from σ's switch time " +
           g(k.sigma_from_s, "%.4g") + " s, read from the run";
  return out + ".";
}

std::string bound_cell(const Case& k) { return k.bound.available ? g(k.bound.time_s, "%.3f") : "none (" + k.bound.why + ")"; }

std::string case_row(const Case& k) {
  return "| " + g(k.e0_rad, "%.3g") + " | " + g(k.e_dot0_rad_s, "%.3g") + " | " + g(k.s0, "%.4g") + " | " +
         (k.sigma_on ? "ε + γ(t) from " + g(k.sigma_from_s, "%.4g") + " s" : std::string("ε")) + " | " + g(k.paper_implied_s, "%.3f") + " | " + opt_s(k.reach_sim_s) + " | " +
         bound_cell(k) + " | " + yes(k.bound_holds) + " | " + (k.paper_holds ? "yes" : "**no**") + " | " +
         g(k.e_r_rad, "%.3g") + " | " + g(k.sliding_to_threshold_s, "%.3f") + " | " + opt_s(k.sliding_sim_s) + " | " +
         g(k.sliding_exact_s, "%.3f") + " | " + g(k.sliding_bound_s, "%.3f") + " |\n";
}

const char* kCaseHeader =
    "| e(0) [rad] | ė(0) [rad/s] | s(0) | K used | paper's \\|s(0)\\|/ε [s] | simulated reach [s] | reaching bound [s] | "
    "bound holds | paper's holds | e_r [rad] | ideal slide to threshold [s] | simulated slide [s] | T_s(e_r) [s] | "
    "closed bound [s] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

}  // namespace

json theory_json(const TheoryResult& r) {
  json j;
  j["scenario"] = r.scenario;
  j["source"] = r.source;
  j["control_period_s"] = r.control_period_s;
  j["tolerance_s"] = r.tolerance_s;
  j["threshold_rad"] = r.threshold_rad;
  j["violations"] = r.violations();
  j["skipped"] = r.skipped;
  j["controllers"] = json::array();
  for (const ControllerTheory& c : r.controllers) {
    json x;
    x["name"] = c.name;
    x["type"] = c.type;
    const Conditions& k = c.conditions;
    x["conditions"] = {{"dtilde0_rad_s2", k.dtilde0_rad_s2},   {"F_ge_dtilde0", k.f_covers},
                       {"k_le_l", k.k_le_l},                   {"N_ge_0", k.n_nonnegative},
                       {"D_constant", k.d_constant},           {"ddot_max_rad_s3", k.ddot_max_rad_s3},
                       {"K_gt_dtilde", k.gain_covers},         {"min_gain_margin_rad_s2", k.min_gain_margin_rad_s2},
                       {"ideal_loop", k.ideal_loop},           {"all", k.all()}};
    x["nominal"] = case_json(c.nominal);
    x["grid"] = json::array();
    for (const Case& g0 : c.grid) x["grid"].push_back(case_json(g0));
    j["controllers"].push_back(x);
  }
  return j;
}

std::string theory_markdown(const TheoryResult& r, int level) {
  const std::string h(static_cast<std::size_t>(level), '#');
  std::string md;
  md += h + " Theory check: `" + r.scenario + "`\n\n";
  md += "Reaching bound: the comparison ODE of docs/theory.md with ρ(ė) = (p/(βq))|ė|^(p/q−1) kept; "
        "paper's: |s(0)|/ε from its V̇ ≤ −ε|s|. Simulated at every control tick (" +
        g(r.control_period_s, "%g") + " s); a bound holds when the simulated reach is within " +
        g(r.tolerance_s, "%g") + " s (two control periods) of it. Sliding phase on s = 0 down to |e| = " +
        g(r.threshold_rad, "%g") + " rad.\n\n";
  for (const std::string& s : r.skipped) md += "- skipped: " + s + "\n";
  if (!r.skipped.empty()) md += "\n";
  for (const ControllerTheory& c : r.controllers) {
    const Conditions& k = c.conditions;
    md += h + "# `" + c.name + "` (" + c.type + ")\n\n";
    md += "| condition of the proof | holds | value |\n|---|---|---|\n";
    md += "| F ≥ \\|D̃(0)\\| (D̂(0) = 0; ε for the fixed gain) | " + yes(k.f_covers) + " | \\|D̃(0)\\| = " +
          g(k.dtilde0_rad_s2) + " rad/s² |\n";
    md += "| k ≤ l | " + yes(k.k_le_l) + " | |\n";
    md += "| N ≥ 0 | " + yes(k.n_nonnegative) + " | |\n";
    md += "| Ḋ = 0 | " + yes(k.d_constant) + " | max \\|Ḋ\\| = " + g(k.ddot_max_rad_s3) + " rad/s³ |\n";
    md += "| K(t) > \\|D̃(t)\\| at every tick (simulated) | " + yes(k.gain_covers) + " | min margin " +
          g(k.min_gain_margin_rad_s2) + " rad/s² |\n";
    md += "| ideal loop (no limit, delay, sensor model) | " + yes(k.ideal_loop) + " | |\n\n";
    md += std::string(kCaseHeader) + case_row(c.nominal) + "\n" + basis_sentence(c.nominal) + "\n\n";
    if (!c.grid.empty()) {
      std::size_t held = 0, paper = 0;
      for (const Case& x : c.grid) {
        held += x.bound_holds ? 1 : 0;
        paper += x.paper_holds ? 1 : 0;
      }
      md += "Grid of initial errors (from rest relative to the reference): the bound holds at " +
            std::to_string(held) + " of " + std::to_string(c.grid.size()) + " points, the paper's |s(0)|/ε at " +
            std::to_string(paper) + ".\n\n";
      md += kCaseHeader;
      for (const Case& x : c.grid) md += case_row(x);
      md += "\n";
    }
  }
  return md;
}

std::string theory_table(const TheoryResult& r) {
  std::string t = "theory: " + r.scenario + " (tolerance " + g(r.tolerance_s, "%g") + " s)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %8s %8s %9s %10s %10s %6s %9s %9s %9s\n", "controller", "e0", "s0",
                "paper_s", "sim_reach", "bound_s", "holds", "slide_sim", "slide_id", "Ts_bound");
  t += line;
  for (const ControllerTheory& c : r.controllers) {
    std::vector<const Case*> all{&c.nominal};
    for (const Case& x : c.grid) all.push_back(&x);
    for (const Case* k : all) {
      std::snprintf(line, sizeof line, "%-14s %8.3g %8.4g %9.3f %10s %10s %6s %9s %9.3f %9.3f\n", c.name.c_str(),
                    k->e0_rad, k->s0, k->paper_implied_s, opt_s(k->reach_sim_s).c_str(),
                    k->bound.available ? g(k->bound.time_s, "%.3f").c_str() : "none", k->bound_holds ? "yes" : "NO",
                    opt_s(k->sliding_sim_s).c_str(), k->sliding_to_threshold_s, k->sliding_bound_s);
      t += line;
    }
    const Conditions& k = c.conditions;
    std::snprintf(line, sizeof line,
                  "%-14s conditions: F>=|D~(0)| %s, k<=l %s, N>=0 %s, Ddot=0 %s (max %.3g), K>|D~| %s (margin %.3g), "
                  "ideal loop %s\n",
                  c.name.c_str(), k.f_covers ? "yes" : "no", k.k_le_l ? "yes" : "no", k.n_nonnegative ? "yes" : "no",
                  k.d_constant ? "yes" : "no", k.ddot_max_rad_s3, k.gain_covers ? "yes" : "no",
                  k.min_gain_margin_rad_s2, k.ideal_loop ? "yes" : "no");
    t += line;
  }
  for (const std::string& s : r.skipped) t += "skipped " + s + "\n";
  return t;
}

}  // namespace eostab::theory
