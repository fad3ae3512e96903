// Runs of a two-axis scenario (eostab/analysis/run_gimbal.hpp).
#include "eostab/analysis/run_gimbal.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>

#include "eostab/analysis/run_json.hpp"

namespace eostab {

bool GimbalScenarioRun::any_diverged() const noexcept {
  return std::any_of(runs.begin(), runs.end(), [](const GimbalRun& r) { return r.diverged; });
}

bool GimbalScenarioRun::any_non_finite() const noexcept {
  return std::any_of(runs.begin(), runs.end(), [](const GimbalRun& r) {
    return r.yaw.result.status == RunStatus::kNonFinite || r.pitch.result.status == RunStatus::kNonFinite;
  });
}

MetricsOptions axis_metrics_options(const Scenario& sc, const ReferenceSpec& reference) noexcept {
  MetricsOptions o = metrics_options(sc);
  o.step_response = reference.kind == ReferenceKind::kStep;
  return o;
}

GimbalRun run_gimbal(const Scenario& sc, const ControllerSpec& controller) {
  gimbal::GimbalResult g = gimbal::simulate_gimbal(sc, controller);
  GimbalRun r;
  r.controller = g.controller;
  r.diverged = g.diverged;
  r.message = g.message;
  r.yaw.result = std::move(g.yaw);
  r.pitch.result = std::move(g.pitch);
  r.yaw.metrics = compute_metrics(r.yaw.result, axis_metrics_options(sc, sc.gimbal.yaw.reference));
  r.pitch.metrics = compute_metrics(r.pitch.result, axis_metrics_options(sc, sc.reference));
  r.yaw.samples = r.yaw.result.trace.size();
  r.pitch.samples = r.pitch.result.trace.size();
  r.los = std::move(g.los);
  r.los_metrics = gimbal::los_metrics(r.los, sc.metrics.transient_s);
  return r;
}

GimbalScenarioRun run_gimbal_scenario(const Scenario& sc, unsigned jobs) {
  if (!sc.gimbal.two_axis)
    throw ScenarioError(sc.source, 0, 0, "gimbal.axes", "run_gimbal_scenario needs a two-axis scenario (axes = [\"yaw\", \"pitch\"])");
  GimbalScenarioRun out;
  out.scenario = sc;
  out.runs.resize(sc.controllers.size());
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::exception_ptr error;
  const std::size_t count = sc.controllers.size();
  const auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        out.runs[i] = run_gimbal(sc, sc.controllers[i]);
      } catch (...) {
        const std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        next = count;
        return;
      }
    }
  };
  run_on_threads(run_threads(jobs, count), worker, next, count);
  if (error) std::rethrow_exception(error);
  return out;
}

nlohmann::json gimbal_scenario_json(const GimbalScenarioRun& run) {
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["provenance"] = provenance(kGimbalMetricsFormat, kGimbalMetricsFormatVersion, &run.scenario);
  j["scenario"] = run.scenario.name;
  j["source"] = run.scenario.source;
  j["duration_s"] = run.scenario.duration_s;
  j["gimbal"] = {{"axes", {"yaw", "pitch"}}, {"coupling", "kinematic"}};
  nlohmann::json c = nlohmann::json::object();
  for (const GimbalRun& r : run.runs) {
    nlohmann::json e;
    e["los"] = {{"los_rms_error_rad", number(r.los_metrics.los_rms_error_rad)},
                {"los_max_error_rad", number(r.los_metrics.los_max_error_rad)},
                {"los_jitter_rms_rad", number(r.los_metrics.los_jitter_rms_rad)},
                {"samples", r.los.size()}};
    e["yaw"] = metrics_json(r.yaw);
    e["pitch"] = metrics_json(r.pitch);
    e["diverged"] = r.diverged;
    e["message"] = r.message;
    c[r.controller] = e;
  }
  j["controllers"] = c;
  return j;
}

}  // namespace eostab
