// eostab: run every controller of a two-axis scenario (docs/two-axis.md) and
// compute the per-axis and LOS metrics.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/gimbal.hpp"

namespace eostab {

/// One controller on both axes.
struct GimbalRun {
  std::string controller;
  ControllerRun yaw;    ///< the yaw channel's result and metrics (against the commanded azimuth)
  ControllerRun pitch;  ///< the pitch channel's (against the commanded elevation)
  gimbal::LosTrace los;
  gimbal::LosMetrics los_metrics;
  bool diverged{false};
  std::string message;
};

struct GimbalScenarioRun {
  Scenario scenario;
  std::vector<GimbalRun> runs;  ///< in the scenario's controller order
  [[nodiscard]] bool any_diverged() const noexcept;
  [[nodiscard]] bool any_non_finite() const noexcept;
};

/// The metric options of one axis: metrics_options(sc) with the axis's own
/// reference deciding the step metrics.
[[nodiscard]] MetricsOptions axis_metrics_options(const Scenario& sc, const ReferenceSpec& reference) noexcept;

/// One controller: simulate_gimbal and the metrics.
[[nodiscard]] GimbalRun run_gimbal(const Scenario& sc, const ControllerSpec& controller);

/// Every controller of a two-axis scenario, on up to `jobs` threads (0 =
/// hardware threads; the result does not depend on it). Throws ScenarioError
/// for a single-axis scenario.
[[nodiscard]] GimbalScenarioRun run_gimbal_scenario(const Scenario& sc, unsigned jobs = 0);

/// The format of a two-axis metrics.json (docs/two-axis.md).
inline constexpr const char* kGimbalMetricsFormat = "eostab.gimbal-metrics";
inline constexpr int kGimbalMetricsFormatVersion = 1;
inline constexpr const char* kLosTraceFormat = "eostab.los-trace";

/// {"provenance", "scenario", "source", "duration_s", "gimbal": {"axes",
/// "coupling"}, "controllers": {name: {"los": {los_rms_error_rad,
/// los_max_error_rad, los_jitter_rms_rad}, "yaw": metrics_json, "pitch":
/// metrics_json, "diverged", "message"}}}.
[[nodiscard]] nlohmann::json gimbal_scenario_json(const GimbalScenarioRun& run);

}  // namespace eostab
