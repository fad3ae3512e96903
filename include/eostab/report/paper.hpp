// eostab: the paper's reproduction (`eostab paper`). Reads the claims file
// scenarios/paper.toml and the scenario files it names, runs them, and writes
// DIR/metrics.json, DIR/<scenario>/<controller>.csv, DIR/figures/fig*.{png,svg}
// and DIR/report.md. Everything is validated before anything is written.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"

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
  /// Equal-effort section (eostab pareto): off by default (it takes minutes).
  bool pareto{false};
  std::size_t pareto_evaluations{30};  ///< candidates per front point
  std::uint64_t pareto_seed{1};
};

struct ClaimRow {
  std::string text;
  std::string source;
  std::string scenario;  ///< scenario name (with the variant's overrides, if any)
  std::string unit;
  double paper{0};
  bool has_paper{false};
  double ours{0};
  bool has_ours{false};
  std::string difference;
  bool held{false};
  std::string reason;
  std::string variant;  ///< the [[variant]] id of a row run under another reading, empty = shipped
  std::string section;  ///< the [[section]] id of a row beyond the paper's comparison, empty = the paper's
};

struct PaperSummary {
  std::vector<ScenarioRun> runs;
  std::vector<ClaimRow> rows;
  std::string report_markdown;
  int claims{0};  ///< the paper's rows under the shipped reading
  int held{0};
  /// Rows and held rows per variant id and per section id.
  std::map<std::string, std::pair<int, int>> tally;
  bool any_diverged{false};
};

/// Throws ScenarioError (bad scenario/claims file/override) or OutputError.
[[nodiscard]] PaperSummary run_paper(const PaperOptions& options);

/// The claims table as aligned plain text (for the terminal).
[[nodiscard]] std::string claims_text_table(const PaperSummary& summary);

}  // namespace eostab
