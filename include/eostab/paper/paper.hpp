// eostab: the paper's reproduction (`eostab paper`). Reads the claims file
// scenarios/paper.toml and the scenario files it names, runs them, checks each
// claim, and hands the result to the report's writers (eostab/report/
// paper_report.hpp): DIR/metrics.json, DIR/<scenario>/<controller>.csv,
// DIR/figures/fig*.{png,svg} and DIR/report.md. Everything is validated
// before anything runs or is written.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "eostab/pareto/pareto.hpp"
#include "eostab/report/paper_report.hpp"

namespace eostab {

struct PaperOptions {
  std::string scenario_dir;  ///< folder with paper.toml and the scenarios
  std::string out_dir{"paper-results"};
  std::vector<std::string> overrides;  ///< --set KEY=VALUE, applied to every scenario
  unsigned jobs{0};                    ///< 0 = all hardware threads
  bool figures{true};
  std::function<void(double)> progress;  ///< fraction done, may be empty
  /// Theory section (eostab theory): the grid of initial errors [rad], run on
  /// the scenarios named in theory_grid_scenarios (the others: their own initial state only).
  std::vector<double> theory_grid_rad{-2.0, -0.5, 0.5, 2.0};
  std::vector<std::string> theory_grid_scenarios{"step"};
  /// Bounded-effort section (eostab pareto, with its defaults: the four
  /// series, the added laws, the budget): off by default (it takes minutes).
  bool pareto{false};
  std::size_t pareto_evaluations{pareto::ParetoOptions{}.evaluations};  ///< candidates per front point
  std::uint64_t pareto_seed{1};
};

/// The claims file, validated (a located ScenarioError otherwise).
[[nodiscard]] ClaimsFile load_claims(const std::string& path);

/// Throws ScenarioError (bad scenario/claims file/override) or OutputError.
[[nodiscard]] PaperSummary run_paper(const PaperOptions& options);


}  // namespace eostab
