// eostab: performance metrics computed from a Trace alone.
#pragma once

#include <cstddef>
#include <optional>

#include "eostab/sim/trace.hpp"

namespace eostab {

/// Step metrics follow MATLAB `stepinfo` and python-control `step_info`,
/// measured on the part of the trace from the step instant t_step on:
///   y0 = the initial value (the output at the last sample at or before
///        t_step, or initial_value_rad), yf = the final reference,
///   step = yf - y0, Δy(t) = y(t) - y0, times counted from t_step.
/// docs/output-format.md gives each metric's definition.
struct MetricsOptions {
  bool step_response{true};                ///< compute the step metrics
  double settling_band{0.02};              ///< band as a fraction of |step|
  double convergence_threshold_rad{1e-3};  ///< absolute |e| threshold [rad]
  double transient_s{5.0};                 ///< steady-state window starts here [s]
  double rise_low{0.1};                    ///< rise from rise_low |step| ...
  double rise_high{0.9};                   ///< ... to rise_high |step| (0 <= low < high <= 1)
  /// The step instant [s, trace time]; unset: the first sample whose
  /// reference differs from the first sample's (the first sample when the
  /// reference is constant).
  std::optional<double> step_time_s;
  std::optional<double> initial_value_rad;  ///< y0; unset: the output at the step instant
  bool have_command{true};                  ///< false: the u metrics are undefined (NaN)
  bool have_observer{true};                 ///< false: max |D - D̂| is undefined (NaN)
  double los_window_s{0.0};                ///< LOS jitter over the trace's last los_window_s, 0 = off [s]
};

struct Metrics {
  // Step response (stepinfo / step_info conventions, see MetricsOptions)
  std::optional<double> step_time_s;        ///< t_step [s, trace time]
  std::optional<double> initial_value_rad;  ///< y0
  std::optional<double> final_value_rad;    ///< yf = final reference
  std::optional<double> rise_time_s;        ///< rise_low -> rise_high of the step, interpolated
  std::optional<double> settling_time_s;    ///< from t_step until |y - yf| stays < band |step|, interpolated
  std::optional<double> settling_min_rad;   ///< min y from the rise (rise_high reached) on
  std::optional<double> settling_max_rad;   ///< max y from the rise on
  std::optional<double> overshoot_pct;      ///< 100 (max dir Δy - |step|) / |step|, >= 0
  std::optional<double> undershoot_pct;     ///< 100 max(-dir Δy) / |step|, >= 0
  std::optional<double> peak_rad;           ///< max dir Δy, unsigned (>= 0)
  std::optional<double> peak_time_s;        ///< from t_step
  std::optional<double> steady_state_error_rad;  ///< y - yf at the last sample
  std::optional<double> convergence_time_s;  ///< |e| stays below the threshold afterwards
  // Integrals over the whole trace (trapezoid)
  double iae{0};   ///< ∫|e| dt [rad s]
  double ise{0};   ///< ∫e² dt [rad² s]
  double itae{0};  ///< ∫t|e| dt [rad s²]
  // After the transient window
  double rms_error_rad{0};
  double max_abs_error_rad{0};
  double max_observer_error{0};  ///< max |D - D̂| [rad/s^2]
  // Control effort
  /// Σ|Δu| / duration on the logged samples: aliased for a law switching
  /// faster than the log rate (use u_tv_V_per_s, from every control tick).
  double logged_u_tv_V_per_s{0};
  double control_rms_V{0};
  double max_abs_u_V{0};
  /// Samples holding a non-finite value in a column the metrics read (t, θ,
  /// θ_ref, e, u, D, D̂). When > 0 every metric is NaN (undefined: written as
  /// null in JSON, "nan" in tables), never a 0 computed around the bad samples.
  std::size_t non_finite_samples{0};
  // The command from every control tick (CommandMetrics, computed by the
  // simulator; absent for a recorded trace, which holds only the logged u).
  std::optional<double> u_tv_V_per_s;          ///< total variation of u per second [V/s]
  std::optional<double> u_sign_changes_per_s;  ///< sign changes of u per second [1/s]
  std::optional<double> u_hf_rms_V;            ///< RMS of u above [metrics] hf_cutoff_hz [V]
  // Line-of-sight jitter (docs/freq.md), when MetricsOptions::los_window_s > 0:
  // the LOS error e = θ - θ_d over the trace's last los_window_s, its mean
  // removed (the mean is the pointing bias), in µrad.
  std::optional<double> los_rms_urad;   ///< RMS of e - ē
  std::optional<double> los_peak_urad;  ///< max |e - ē|
  std::optional<double> los_mean_urad;  ///< ē
};

/// The metrics of a trace. A trace with non-finite samples, or none (a run
/// that failed before its first sample), has NaN metrics (see
/// Metrics::non_finite_samples): undefined, never 0.
[[nodiscard]] Metrics compute_metrics(const Trace& trace, const MetricsOptions& options);

/// Whether the reference is a single step: constant after its first change
/// (or constant throughout). What `eostab metrics --step auto` and
/// eostab.metrics(step_response="auto") use to decide on step metrics.
[[nodiscard]] bool is_single_step(const Trace& trace) noexcept;

}  // namespace eostab
