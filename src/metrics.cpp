#include "eostab/analysis/metrics.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace eostab {

namespace {
/// Samples with a non-finite value in a column the metrics read.
std::size_t count_non_finite(const Trace& tr) {
  std::size_t bad = 0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const bool ok = std::fabs(tr.t_s[i]) <= DBL_MAX && std::fabs(tr.theta_rad[i]) <= DBL_MAX &&
                    std::fabs(tr.theta_ref_rad[i]) <= DBL_MAX && std::fabs(tr.error_rad[i]) <= DBL_MAX &&
                    std::fabs(tr.u_V[i]) <= DBL_MAX && std::fabs(tr.d[i]) <= DBL_MAX &&
                    std::fabs(tr.d_hat[i]) <= DBL_MAX;
    if (!ok) ++bad;
  }
  return bad;
}
}  // namespace

Metrics compute_metrics(const Trace& tr, const MetricsOptions& opt) {
  Metrics m;
  const std::size_t n = tr.size();
  if (const std::size_t bad = count_non_finite(tr); bad > 0 || n == 0) {
    // Undefined, not 0: a max or an RMS around NaN samples would read as a perfect run.
    const double nan = std::nan("");
    m.iae = m.ise = m.itae = nan;
    m.rms_error_rad = m.max_abs_error_rad = m.max_observer_error = nan;
    m.logged_u_tv_V_per_s = m.control_rms_V = m.max_abs_u_V = nan;
    m.non_finite_samples = bad;
    return m;
  }
  const double t0 = tr.t_s.front();
  const double duration = tr.t_s.back() - t0;

  // Integrals (trapezoid rule on the logged samples)
  for (std::size_t i = 1; i < n; ++i) {
    const double h = tr.t_s[i] - tr.t_s[i - 1];
    const double a0 = std::fabs(tr.error_rad[i - 1]);
    const double a1 = std::fabs(tr.error_rad[i]);
    m.iae += 0.5 * h * (a0 + a1);
    m.ise += 0.5 * h * (a0 * a0 + a1 * a1);
    m.itae += 0.5 * h * ((tr.t_s[i - 1] - t0) * a0 + (tr.t_s[i] - t0) * a1);
  }

  // Steady-state window
  std::size_t ss_count = 0;
  double ss_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (tr.t_s[i] - t0 < opt.transient_s) continue;
    const double e = std::fabs(tr.error_rad[i]);
    ss_sq += e * e;
    ++ss_count;
    if (e > m.max_abs_error_rad) m.max_abs_error_rad = e;
    const double de = std::fabs(tr.d[i] - tr.d_hat[i]);
    if (de > m.max_observer_error) m.max_observer_error = de;
  }
  if (ss_count > 0) m.rms_error_rad = std::sqrt(ss_sq / static_cast<double>(ss_count));

  // Control effort
  double u_sq = 0.0;
  double tv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    u_sq += tr.u_V[i] * tr.u_V[i];
    if (std::fabs(tr.u_V[i]) > m.max_abs_u_V) m.max_abs_u_V = std::fabs(tr.u_V[i]);
    if (i > 0) tv += std::fabs(tr.u_V[i] - tr.u_V[i - 1]);
  }
  m.control_rms_V = std::sqrt(u_sq / static_cast<double>(n));
  m.logged_u_tv_V_per_s = duration > 0.0 ? tv / duration : 0.0;

  // Convergence time: |e| below the threshold from then on
  {
    std::size_t last_out = n;  // index of the last sample outside
    for (std::size_t i = n; i-- > 0;) {
      if (std::fabs(tr.error_rad[i]) >= opt.convergence_threshold_rad) {
        last_out = i;
        break;
      }
    }
    if (last_out == n) m.convergence_time_s = 0.0;
    else if (last_out + 1 < n) m.convergence_time_s = tr.t_s[last_out + 1] - t0;
  }

  // LOS jitter over the last los_window_s (the samples with t >= t_end - window).
  if (opt.los_window_s > 0.0) {
    const double t_from = tr.t_s.back() - opt.los_window_s;
    std::size_t first = n;
    while (first > 0 && tr.t_s[first - 1] >= t_from) --first;
    const std::size_t count = n - first;
    if (count > 0) {
      double mean = 0.0;
      for (std::size_t i = first; i < n; ++i) mean += tr.error_rad[i];
      mean /= static_cast<double>(count);
      double sq = 0.0, peak = 0.0;
      for (std::size_t i = first; i < n; ++i) {
        const double d = tr.error_rad[i] - mean;
        sq += d * d;
        peak = std::max(peak, std::fabs(d));
      }
      m.los_rms_urad = 1e6 * std::sqrt(sq / static_cast<double>(count));
      m.los_peak_urad = 1e6 * peak;
      m.los_mean_urad = 1e6 * mean;
    }
  }

  if (!opt.step_response) return m;

  // Step response, final value = final reference (python-control step_info style)
  const double y0 = tr.theta_rad.front();
  const double yf = tr.theta_ref_rad.back();
  const double step = yf - y0;
  if (step == 0.0) return m;
  const double dir = step > 0.0 ? 1.0 : -1.0;
  // Peak: largest excursion in the step's direction
  std::size_t ipk = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (dir * tr.theta_rad[i] > dir * tr.theta_rad[ipk]) ipk = i;
  m.peak_rad = tr.theta_rad[ipk];
  m.peak_time_s = tr.t_s[ipk] - t0;
  const double over = dir * (tr.theta_rad[ipk] - yf) / std::fabs(step) * 100.0;
  m.overshoot_pct = over > 0.0 ? over : 0.0;
  // Rise time: first crossing of 10 % to first crossing of 90 %
  std::optional<double> t10;
  std::optional<double> t90;
  for (std::size_t i = 0; i < n; ++i) {
    const double frac = (tr.theta_rad[i] - y0) / step;
    if (!t10 && frac >= 0.1) t10 = tr.t_s[i];
    if (!t90 && frac >= 0.9) {
      t90 = tr.t_s[i];
      break;
    }
  }
  if (t10 && t90) m.rise_time_s = *t90 - *t10;
  // Settling: first time after which |y - yf| < band |step| for good
  const double band = opt.settling_band * std::fabs(step);
  std::size_t last_out = n;
  for (std::size_t i = n; i-- > 0;) {
    if (std::fabs(tr.theta_rad[i] - yf) >= band) {
      last_out = i;
      break;
    }
  }
  if (last_out == n) m.settling_time_s = 0.0;
  else if (last_out + 1 < n) m.settling_time_s = tr.t_s[last_out + 1] - t0;
  return m;
}

bool is_single_step(const Trace& t) noexcept {
  if (t.empty()) return false;
  const double last = t.theta_ref_rad.back();
  bool changed = false;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t.theta_ref_rad[i] != t.theta_ref_rad[i - 1]) {
      if (changed || t.theta_ref_rad[i] != last) return false;
      changed = true;
    }
  }
  return true;
}

}  // namespace eostab
