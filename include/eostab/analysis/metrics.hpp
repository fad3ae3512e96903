// eostab: performance metrics computed from a Trace alone.
#pragma once

#include <cstddef>
#include <optional>

#include "eostab/sim/trace.hpp"

namespace eostab {

/// Which definitions the step metrics follow (docs/output-format.md, "Step
/// metrics in three conventions"). All are measured on the samples from the
/// step instant t_step on, times counted from t_step.
enum class StepConvention : int {
  /// "eostab" (the default, unchanged since 0.1.0): y0 = the output at the
  /// step instant, yf = the final reference, the peak is the excursion in the
  /// step's direction, the settling band is relative to |yf - y0|, SettlingMin
  /// and SettlingMax are extremes of y from the rise on, crossing times are
  /// interpolated between samples.
  kEostab = 0,
  /// "python-control" (control.step_info on data): y0 = 0, yf = the last
  /// output, Peak = max |y|, the band relative to |yf|, SettlingMin/Max include
  /// yf, times at samples (the first sample at or past a level).
  kPythonControl = 1,
  /// "matlab" (stepinfo(y, t, yfinal, yinit)): y0 = 0 (or the initial value),
  /// yf = the last output, Peak = max |y - y0|, the band relative to |yf - y0|,
  /// SettlingMin/Max without yf, times at samples.
  kMatlab = 2,
};

/// "eostab", "python-control", "matlab".
[[nodiscard]] const char* convention_name(StepConvention c) noexcept;

/// Step metrics follow MATLAB `stepinfo` and python-control `step_info`,
/// measured on the part of the trace from the step instant t_step on:
///   y0 = the initial value (the output at the last sample at or before
///        t_step, or initial_value_rad), yf = the final reference,
///   step = yf - y0, Δy(t) = y(t) - y0, times counted from t_step
/// (StepConvention::kEostab; the other conventions change y0, yf and some
/// definitions). docs/output-format.md gives each metric's definition.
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
  std::optional<double> initial_value_rad;  ///< y0; unset: the output at the step instant (eostab) or 0 (matlab)
  /// yf; unset: the final reference (eostab) or the last output (python-control, matlab).
  std::optional<double> final_value_rad;
  StepConvention convention{StepConvention::kEostab};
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
  /// The response was still growing at the end of the trace, not settling
  /// (the last 30 % of it rises by equal or growing amounts, more than the
  /// settling band): an unbounded response, or a log too short to show its
  /// final value. Then every metric that needs a final value is undefined when
  /// yf would be the last output (python-control, matlab without final_value_rad).
  bool unbounded{false};
  // Integrals over the whole trace (trapezoid)
  double iae{0};   ///< ∫|e| dt [rad s]
  double ise{0};   ///< ∫e² dt [rad² s]
  double itae{0};  ///< ∫t|e| dt [rad s²]
  // After the transient window (NaN, undefined, when no sample lies past it:
  // a log shorter than the transient is not a perfect run)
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
  // Line-of-sight jitter (docs/jitter.md), when MetricsOptions::los_window_s > 0:
  // the LOS error e = θ - θ_d over the trace's last los_window_s, its mean
  // removed (the mean is the pointing bias), in µrad.
  std::optional<double> los_rms_urad;   ///< RMS of e - ē
  std::optional<double> los_peak_urad;  ///< max |e - ē|
  std::optional<double> los_mean_urad;  ///< ē
};

/// Checks the options that the metrics themselves constrain (the step
/// convention's): throws OptionError ("initial_value_rad": python-control has
/// no initial value; "final_value_rad", "settling_band", "rise_low": out of range).
void validate(const MetricsOptions& options);

/// The metrics of a trace. A trace with non-finite samples, or none (a run
/// that failed before its first sample), has NaN metrics (see
/// Metrics::non_finite_samples): undefined, never 0.
[[nodiscard]] Metrics compute_metrics(const Trace& trace, const MetricsOptions& options);

/// Whether the reference is a single step: constant after its first change
/// (or constant throughout). What `eostab metrics --step auto` and
/// eostab.metrics(step_response="auto") use to decide on step metrics.
[[nodiscard]] bool is_single_step(const Trace& trace) noexcept;

}  // namespace eostab
