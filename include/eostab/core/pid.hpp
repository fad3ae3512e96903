// eostab core: the cascaded angle/rate PID of gimbal firmware, the industry
// baseline ("double closed-loop PID", the paper's ref. [4]).
//
//   outer (angle):  ω_cmd = ff·ẋd + kp_θ e_θ + ki_θ ∫e_θ,  e_θ = xd - θ,
//                   clamped to ±rate_limit (0 = none)
//   inner (rate):   U = kp_ω e_ω + ki_ω ∫e_ω - kd_ω ω_f',  e_ω = ω_cmd - ω,
//                   clamped to ±output_limit (0 = none)
//
// Derivative on the measured rate through a first-order filter of time constant
// τ_d (no derivative kick on reference steps). Anti-windup by conditional
// integration (clamping): an integrator is frozen while its loop's output is
// saturated and its error would drive it further into saturation. Non-finite
// integrator updates are dropped (PX4 PID.cpp habit). Real-time safe.
#pragma once

#include "eostab/core/math.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

template <class T>
struct PidParams {
  T angle_kp{20};                   ///< [1/s]
  T angle_ki{0};                    ///< [1/s^2]
  T rate_kp{2};                     ///< [V s/rad]
  T rate_ki{10};                    ///< [V/rad]
  T rate_kd{0};                     ///< [V s^2/rad]
  T rate_limit_rad_s{0};            ///< |ω_cmd| limit, 0 = none [rad/s]
  T derivative_filter_s{T(0.001)};  ///< τ_d of the rate-derivative filter [s]
  bool rate_feedforward{true};      ///< add ẋd to ω_cmd
};

/// The one declaration of every PID key (eostab/core/param.hpp).
template <class V, class T>
constexpr void describe(V& v, PidParams<T>& p) {
  v.number(EOSTAB_FIELD(p, angle_kp),
           Key{.key = "angle_kp", .unit = "1/s", .symbol = "kp_θ", .label = "angle-loop proportional gain",
               .description = "angle-loop proportional gain", .min = 0, .min_bound = Bound::kOpen,
               .scale = Scale::kLog, .tune_low = 0.5, .tune_high = 100, .tuned = true});
  v.number(EOSTAB_FIELD(p, angle_ki),
           Key{.key = "angle_ki", .unit = "1/s²", .symbol = "ki_θ", .label = "angle-loop integral gain",
               .description = "angle-loop integral gain", .min = 0, .min_bound = Bound::kClosed, .tune_low = 0,
               .tune_high = 100, .tuned = true});
  v.number(EOSTAB_FIELD(p, rate_kp),
           Key{.key = "rate_kp", .unit = "V·s/rad", .symbol = "kp_ω", .label = "rate-loop proportional gain",
               .description = "rate-loop proportional gain", .min = 0, .min_bound = Bound::kOpen,
               .scale = Scale::kLog, .tune_low = 0.05, .tune_high = 20, .tuned = true});
  v.number(EOSTAB_FIELD(p, rate_ki),
           Key{.key = "rate_ki", .unit = "V/rad", .symbol = "ki_ω", .label = "rate-loop integral gain",
               .description = "rate-loop integral gain", .min = 0, .min_bound = Bound::kClosed, .tune_low = 0,
               .tune_high = 100, .tuned = true});
  v.number(EOSTAB_FIELD(p, rate_kd),
           Key{.key = "rate_kd", .unit = "V·s²/rad", .symbol = "kd_ω", .label = "rate-loop derivative gain",
               .description = "rate-loop derivative gain", .min = 0, .min_bound = Bound::kClosed, .tune_low = 0,
               .tune_high = 1, .tuned = true});
  v.number(EOSTAB_FIELD(p, rate_limit_rad_s),
           Key{.key = "rate_limit_rad_s", .unit = "rad/s", .symbol = "ω_max", .label = "rate command limit",
               .description = "|rate command| limit, 0 = none", .min = 0, .min_bound = Bound::kClosed});
  v.number(EOSTAB_FIELD(p, derivative_filter_s),
           Key{.key = "derivative_filter_s", .unit = "s", .symbol = "τ_d", .label = "derivative filter time constant",
               .description = "time constant of the derivative filter", .min = 0, .min_bound = Bound::kClosed});
  v.flag(EOSTAB_FIELD(p, rate_feedforward),
         Key{.key = "rate_feedforward", .symbol = "", .label = "rate feed-forward",
             .description = "add the reference rate to the rate command"});
}

template <class T>
struct PidState {
  T angle_integral{0};  ///< ∫e_θ [rad s]
  T rate_integral{0};   ///< ∫e_ω [rad]
  T omega_filtered{0};  ///< filtered ω for the derivative [rad/s]
  T omega_dot{0};       ///< filtered ω' [rad/s^2]
  bool started{false};
};

template <class T>
class Pid {
 public:
  Pid() = default;
  explicit Pid(const PidParams<T>& params) noexcept : params_(params) {}

  void reset() noexcept { state_ = PidState<T>{}; }

  /// Returns U clamped to ±output_limit_V (0 = none).
  T step(const Measurement<T>& y, const Reference<T>& r, T dt_s, T output_limit_V, Status<T>& status) noexcept {
    const PidParams<T>& c = params_;
    const T e_theta = r.theta_rad - y.theta_rad;
    // Outer loop
    const T ff = c.rate_feedforward ? r.omega_rad_s : T(0);
    const T w_unclamped = ff + c.angle_kp * e_theta + c.angle_ki * state_.angle_integral;
    const T w_cmd = clamp_symmetric(w_unclamped, c.rate_limit_rad_s);
    const bool outer_sat = w_cmd != w_unclamped;
    // Inner loop, derivative on measurement through a first-order filter
    if (!state_.started) {
      state_.started = true;
      state_.omega_filtered = y.omega_rad_s;
      state_.omega_dot = T(0);
    } else if (dt_s > T(0)) {
      const T w_f_prev = state_.omega_filtered;
      const T a = dt_s / (c.derivative_filter_s + dt_s);  // exact for τ_d = 0
      const T w_f = w_f_prev + a * (y.omega_rad_s - w_f_prev);
      state_.omega_dot = (w_f - w_f_prev) / dt_s;
      state_.omega_filtered = w_f;
    }
    const T e_omega = w_cmd - y.omega_rad_s;
    const T u_unclamped = c.rate_kp * e_omega + c.rate_ki * state_.rate_integral - c.rate_kd * state_.omega_dot;
    const T u = clamp_symmetric(u_unclamped, output_limit_V);
    const bool inner_sat = u != u_unclamped;
    // Conditional integration (anti-windup)
    if (dt_s > T(0)) {
      if (!(inner_sat && sign(e_omega) == sign(u_unclamped))) {
        const T ni = state_.rate_integral + e_omega * dt_s;
        if (is_finite(ni)) state_.rate_integral = ni;
      }
      if (!((outer_sat || inner_sat) && sign(e_theta) == sign(w_unclamped))) {
        const T ni = state_.angle_integral + e_theta * dt_s;
        if (is_finite(ni)) state_.angle_integral = ni;
      }
    }
    status.s = -e_theta;  // the angle error e = θ - xd, for the trace
    status.gamma = T(0);
    status.sigma = T(0);
    return u;
  }

  [[nodiscard]] const PidState<T>& state() const noexcept { return state_; }

 private:
  PidParams<T> params_{};
  PidState<T> state_{};
};

}  // namespace eostab::core
