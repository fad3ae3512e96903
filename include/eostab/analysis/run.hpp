// eostab: run every controller of a scenario and compute its metrics.
#pragma once

#include <functional>
#include <stdexcept>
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

/// run_scenarios stopped because keep_going returned false.
class RunCancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Polled on the calling thread while the workers simulate; false stops the run.
using KeepGoing = std::function<bool()>;

/// Every controller of every scenario as one pool of (scenario, controller)
/// simulations on up to `jobs` threads (0 = hardware threads). Each result is
/// run_scenario(scenarios[i]).runs[j] bit for bit, whatever `jobs` is.
/// With `keep_going`, the workers run on their own threads and the calling
/// thread calls keep_going() about every `poll_ms` milliseconds; when it
/// returns false (or throws), no further simulation starts, the running ones
/// finish, and RunCancelled (or its exception) is thrown. A single simulation
/// is never interrupted: cancellation is honoured between simulations.
[[nodiscard]] std::vector<ScenarioRun> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs = 0,
                                                     const KeepGoing& keep_going = {}, unsigned poll_ms = 100);

}  // namespace eostab
