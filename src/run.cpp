#include "eostab/analysis/run.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

namespace eostab {

bool ScenarioRun::any_diverged() const noexcept {
  return std::any_of(runs.begin(), runs.end(), [](const ControllerRun& r) { return r.result.diverged; });
}

MetricsOptions metrics_options(const Scenario& sc) noexcept {
  MetricsOptions o;
  o.step_response = sc.reference.kind == ReferenceKind::kStep;
  o.settling_band = sc.metrics.settling_band;
  o.convergence_threshold_rad = sc.metrics.convergence_threshold_rad;
  o.transient_s = sc.metrics.transient_s;
  o.los_window_s = sc.metrics.los_window_s;
  return o;
}

ScenarioRun run_scenario(const Scenario& sc, unsigned jobs) {
  ScenarioRun out;
  out.scenario = sc;
  out.runs.resize(sc.controllers.size());
  const MetricsOptions mo = metrics_options(sc);
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i = next++; i < sc.controllers.size(); i = next++) {
      out.runs[i].result = simulate(sc, sc.controllers[i]);
      out.runs[i].metrics = compute_metrics(out.runs[i].result.trace, mo);
    }
  };
  unsigned n = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  n = std::min<unsigned>(n, static_cast<unsigned>(sc.controllers.size()));
  if (n <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  return out;
}

}  // namespace eostab
