#include "eostab/analysis/robustness.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab {

namespace {

struct Verdict {
  bool diverged{false};
  std::string why;
};

/// One run at `steps` dt of added delay: diverged (or non-finite), or max |e|
/// after the transient above the bound.
Verdict judge(const Scenario& sc, const ControllerSpec& spec, std::int64_t steps, double error_bound_rad) {
  SimOptions so;
  so.added_delay_steps = steps;
  const SimResult r = simulate(sc, spec, so);
  if (r.diverged) return {true, r.message};
  const Metrics m = compute_metrics(r, metrics_options(sc));
  if (!(m.max_abs_error_rad <= error_bound_rad)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "max |e| after t = %g s is %.3g rad > %g rad", sc.metrics.transient_s,
                  m.max_abs_error_rad, error_bound_rad);
    return {true, buf};
  }
  return {};
}

}  // namespace

std::vector<DelaySearchResult> divergence_delays(const Scenario& sc, const DelaySearchOptions& o) {
  if (!(o.max_delay_s > 0.0) || !std::isfinite(o.max_delay_s))
    throw OptionError("max_delay_s", "expected > 0 [s] (got " + std::to_string(o.max_delay_s) + ")");
  if (!(o.error_bound_rad > 0.0) || !std::isfinite(o.error_bound_rad))
    throw OptionError("error_bound_rad", "expected > 0 [rad] (got " + std::to_string(o.error_bound_rad) + ")");
  if (o.max_iterations < 1 || o.max_iterations > 64)
    throw OptionError("max_iterations", "expected 1 to 64 (got " + std::to_string(o.max_iterations) + ")");
  const double dt = sc.simulation.dt_s;
  const auto max_steps = static_cast<std::int64_t>(std::llround(o.max_delay_s / dt));
  if (max_steps < 1 || max_steps > 1'000'000)
    throw OptionError("max_delay_s", "expected 1 to 1e6 integration steps of dt_s = " + std::to_string(dt) +
                                         " s (got " + std::to_string(max_steps) + " steps)");
  std::vector<DelaySearchResult> out;
  for (const ControllerSpec& spec : sc.controllers) {
    DelaySearchResult res;
    res.controller = spec.name;
    res.resolution_s = dt;
    const Verdict at_zero = judge(sc, spec, 0, o.error_bound_rad);
    res.runs = 1;
    if (at_zero.diverged) {
      res.diverges_at_zero = true;
      res.found = true;
      res.why = at_zero.why;
      out.push_back(res);
      continue;
    }
    const Verdict at_max = judge(sc, spec, max_steps, o.error_bound_rad);
    res.runs = 2;
    if (!at_max.diverged) {  // held over the whole range
      res.last_stable_s = static_cast<double>(max_steps) * dt;
      out.push_back(res);
      continue;
    }
    std::string why = at_max.why;
    int iterations = 0;
    const std::int64_t first = bisect_first_true(
        0, max_steps,
        [&](std::int64_t n) {
          const Verdict v = judge(sc, spec, n, o.error_bound_rad);
          if (v.diverged) why = v.why;  // the last diverging evaluation is the bracket's upper end
          return v.diverged;
        },
        o.max_iterations, iterations);
    res.runs += iterations;
    res.found = true;
    res.steps = first;
    res.delay_at_divergence_s = static_cast<double>(first) * dt;
    res.last_stable_s = static_cast<double>(first - 1) * dt;
    res.why = why;
    out.push_back(res);
  }
  return out;
}

std::vector<ObserverErrorRow> observer_error_with_filter(const Scenario& sc, double filter_hz) {
  if (!(filter_hz > 0.0) || !std::isfinite(filter_hz))
    throw OptionError("filter_hz", "expected > 0 [Hz] (got " + std::to_string(filter_hz) + ")");
  if (!(filter_hz < 0.5 / sc.simulation.control_period_s))
    throw OptionError("filter_hz", "expected below the loop's Nyquist rate " +
                                       std::to_string(0.5 / sc.simulation.control_period_s) + " Hz (got " +
                                       std::to_string(filter_hz) + ")");
  std::vector<ObserverErrorRow> out;
  for (const ControllerSpec& base : sc.controllers) {
    if (base.replay != nullptr || base.params.kind == core::ControllerKind::kPid || !base.params.use_observer)
      continue;
    for (const double f : {0.0, filter_hz}) {
      ControllerSpec spec = base;
      spec.params.observer.rate_filter_hz = f;
      const SimResult r = simulate(sc, spec);
      ObserverErrorRow row;
      row.controller = base.name;
      row.rate_filter_hz = f;
      row.ok = !r.diverged;
      double sq = 0.0;
      std::size_t count = 0;
      const Trace& t = r.trace;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t.t_s[i] < sc.metrics.transient_s) continue;
        const double e = t.d[i] - t.d_hat[i];
        sq += e * e;
        ++count;
        row.peak_rad_s2 = std::fmax(row.peak_rad_s2, std::fabs(e));
      }
      row.rms_rad_s2 = count > 0 ? std::sqrt(sq / static_cast<double>(count)) : std::nan("");
      if (count == 0) row.peak_rad_s2 = std::nan("");
      out.push_back(row);
    }
  }
  return out;
}

nlohmann::json robustness_json(const Scenario& sc, const std::vector<DelaySearchResult>& delays,
                               const std::vector<ObserverErrorRow>& obs, double error_bound_rad,
                               double gyro_noise_density_rad_s_rtHz, double noise_control_period_s) {
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["delay"] = nlohmann::json::array();
  for (const DelaySearchResult& d : delays)
    j["delay"].push_back({{"controller", d.controller},
                          {"diverges_at_zero", d.diverges_at_zero},
                          {"found", d.found},
                          {"delay_at_divergence_s",
                           d.found ? nlohmann::json(d.delay_at_divergence_s) : nlohmann::json(nullptr)},
                          {"last_stable_s", d.last_stable_s},
                          {"resolution_s", d.resolution_s},
                          {"runs", d.runs},
                          {"why", d.why}});
  j["observer_error"] = nlohmann::json::array();
  for (const ObserverErrorRow& r : obs)
    j["observer_error"].push_back({{"controller", r.controller},
                                   {"rate_filter_hz", r.rate_filter_hz},
                                   {"rms_rad_s2", std::isfinite(r.rms_rad_s2) ? nlohmann::json(r.rms_rad_s2)
                                                                               : nlohmann::json(nullptr)},
                                   {"peak_rad_s2", std::isfinite(r.peak_rad_s2) ? nlohmann::json(r.peak_rad_s2)
                                                                                 : nlohmann::json(nullptr)},
                                   {"ok", r.ok}});
  j["divergence"] = {{"error_bound_rad", error_bound_rad},
                     {"after_s", sc.metrics.transient_s},
                     {"definition", "the smallest added delay at which the run diverges or max |e| after after_s "
                                    "exceeds error_bound_rad (not a linear delay margin)"}};
  j["noise"] = {{"gyro_noise_density_rad_s_rtHz", gyro_noise_density_rad_s_rtHz}, {"control_period_s", noise_control_period_s}};
  return j;
}

}  // namespace eostab
