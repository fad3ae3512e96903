#include "run_failure.hpp"

#include <cmath>
#include <cstdio>

namespace eostab::sim_detail {

void fail_non_finite(SimResult& result, double t, unsigned flags, const core::Status<double>& status,
                     const core::Reference<double>& ref) {
  result.diverged = true;
  result.diverged_time_s = t;
  result.status = RunStatus::kNonFinite;
  result.signal = core::status_flag_signal(flags);
  char what[160];
  if (flags & core::kStatusNonFiniteReference)
    std::snprintf(what, sizeof what, "non-finite reference (theta_ref = %g, omega_ref = %g, alpha_ref = %g)",
                  ref.theta_rad, ref.omega_rad_s, ref.alpha_rad_s2);
  else if (flags & core::kStatusNonFiniteMeasurement)
    std::snprintf(what, sizeof what, "non-finite measurement of theta or omega");
  else if (flags & core::kStatusNonFiniteObserver)
    std::snprintf(what, sizeof what, "non-finite observer estimate d_hat (the NDOB kept %g)", status.d_hat);
  else if (flags & core::kStatusNonFiniteSurface)
    std::snprintf(what, sizeof what, "non-finite sliding variable s (s = %g)", status.s);
  else if (flags & core::kStatusNonFiniteGain)
    std::snprintf(what, sizeof what, "non-finite switching gain gamma (gamma = %g)", status.gamma);
  else std::snprintf(what, sizeof what, "non-finite command u (0 V was sent instead)");
  char buf[320];
  std::snprintf(buf, sizeof buf, "controller %s failed at t = %.6g s: %s", result.controller.c_str(), t, what);
  result.message = buf;
}

void fail_diverged(SimResult& result, double t, double x0, double x1, double z, double bound_rad) {
  const bool finite = std::isfinite(x0) && std::isfinite(x1) && std::isfinite(z);
  result.diverged = true;
  result.status = RunStatus::kDiverged;
  result.signal = !std::isfinite(x1) && std::isfinite(x0) ? "omega" : (std::isfinite(z) ? "theta" : "z");
  result.diverged_time_s = t;
  char buf[256];
  std::snprintf(buf, sizeof buf, "controller %s diverged at t = %.6g s: %s (|theta| bound %.6g rad)",
                result.controller.c_str(), result.diverged_time_s,
                finite ? "|theta| exceeded the divergence bound" : "non-finite state", bound_rad);
  result.message = buf;
}

}  // namespace eostab::sim_detail
