// eostab: run every controller of a scenario and compute its metrics.
#pragma once

#include <vector>

#include "eostab/analysis/metrics.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab {

struct ControllerRun {
  SimResult result;
  Metrics metrics;
};

struct ScenarioRun {
  Scenario scenario;
  std::vector<ControllerRun> runs;  ///< in the scenario's controller order
  [[nodiscard]] bool any_diverged() const noexcept;
};

/// The metric options a scenario asks for (step metrics when the reference is a step).
[[nodiscard]] MetricsOptions metrics_options(const Scenario& sc) noexcept;

/// Simulate all controllers, on up to `jobs` threads (0 = hardware threads).
/// The result does not depend on `jobs`.
[[nodiscard]] ScenarioRun run_scenario(const Scenario& sc, unsigned jobs = 0);

}  // namespace eostab
