// eostab tune, internal: scoring one candidate (the scenario loaded with its
// overrides, the controller simulated, the metrics, the objective and the
// constraints, over every run of the robust set) and the ranking of scores.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "problem.hpp"

namespace eostab::tune::detail {

/// a is better than b: valid before invalid, feasible before infeasible, then
/// the lower objective (feasible) or the lower violation (infeasible).
[[nodiscard]] bool better(const Evaluation& a, const Evaluation& b);

/// Simulates candidates; one per start (its trace storage is reused).
class Evaluator {
 public:
  explicit Evaluator(const Prepared& P) : P_(P) {}

  /// Scores `values`: the scenario `text` with `base`, (robust: a run's
  /// overrides,) then `candidate`. `simulations` counts the runs simulated.
  /// `keep_runs`: keep the per-run objectives (robust).
  [[nodiscard]] Evaluation score(const std::vector<double>& values, const std::string& text,
                                 const std::vector<std::string>& base, const std::vector<std::string>& candidate,
                                 bool keep_runs, std::size_t& simulations);

 private:
  bool run_one(const std::string& text, const std::vector<std::string>& overrides, std::size_t& simulations,
               std::string& reason);

  const Prepared& P_;
  ControllerRun run_;
  double objective_{0};
  std::vector<double> constraint_values_;
};

}  // namespace eostab::tune::detail
