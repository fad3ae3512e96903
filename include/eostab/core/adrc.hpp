// eostab core: linear active disturbance rejection control (ADRC, Gao 2003,
// "Scaling and bandwidth-parameterization based controller tuning"), the
// baseline that line-of-sight stabilization papers compare SMC and NDOB
// designs with. docs/controllers.md derives it (eq. A1-A5).
//
// The axis is seen as θ'' = f + b0 u: everything but b0 u (the a x2 of
// eq. (2), the disturbance D, friction, model error) is the "total
// disturbance" f, estimated by a third-order extended state observer (ESO)
// from the measured angle alone, and cancelled:
//
//   u = (ω_c² (θ_d - ẑ1) + 2 ω_c (θ_d' - ẑ2) + θ_d'' - ẑ3) / b0        (A1)
//
// a PD on the estimated states with both closed-loop poles at -ω_c, and
// b0 = b0_scale · b from the nominal model.
//
// The ESO is the current discrete estimator of Miklosovic, Radke and Gao
// (2006), exact for the held command: with T the control period,
//   Φ = [[1, T, T²/2], [0, 1, T], [0, 0, 1]],  Γ = b0 (T²/2, T, 0),
//   correction  ẑ_k = z̄_k + L (θ_k - z̄1_k)                             (A2)
//   prediction  z̄_{k+1} = Φ ẑ_k + Γ u_k   (u_k as applied, after limits) (A3)
// The estimation error obeys e_{k+1} = Φ (I - L H) e_k; with β = e^(-ω_o T)
//   L = (1 - β³,  (3/(2T)) (1 - β)² (1 + β),  (1 - β)³ / T²)            (A4)
// puts all three eigenvalues at β, the image of s = -ω_o: every observer
// pole at -ω_o (tests/test_adrc.cpp checks the characteristic polynomial).
//
// Real-time safe: no allocation, no exceptions, constant cost per step.
#pragma once

#include "eostab/core/math.hpp"
#include "eostab/core/param.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

template <class T>
struct AdrcParams {
  T omega_c_rad_s{5};   ///< ω_c, controller bandwidth: both closed-loop poles at -ω_c [rad/s]
  T omega_o_rad_s{25};  ///< ω_o, observer bandwidth: all three ESO poles at -ω_o [rad/s]
  T b0_scale{1};        ///< b0 = b0_scale · b of the nominal model (ADRC's one model number)
  bool reference_feedforward{true};  ///< add θ_d' and θ_d'' to the PD of (A1)
};

/// The one declaration of every ADRC key (eostab/core/param.hpp).
template <class V, class T>
constexpr void describe(V& v, AdrcParams<T>& p) {
  v.number(EOSTAB_FIELD(p, omega_c_rad_s),
           Key{.key = "omega_c", .unit = "rad/s", .symbol = "ω_c", .label = "controller bandwidth",
               .description = "both closed-loop poles of the PD (A1) at -ω_c", .min = 0, .min_bound = Bound::kOpen,
               .scale = Scale::kLog, .tune_low = 0.5, .tune_high = 50, .tuned = true});
  v.number(EOSTAB_FIELD(p, omega_o_rad_s),
           Key{.key = "omega_o", .unit = "rad/s", .symbol = "ω_o", .label = "observer bandwidth",
               .description = "all three ESO poles at -ω_o, (A4); usually 3 to 10 ω_c", .min = 0,
               .min_bound = Bound::kOpen, .scale = Scale::kLog, .tune_low = 2, .tune_high = 500, .tuned = true});
  v.number(EOSTAB_FIELD(p, b0_scale),
           Key{.key = "b0_scale", .symbol = "b0/b", .label = "b0 relative to the model's b",
               .description = "b0 = b0_scale · b of the nominal model, eq. (2)", .min = 0, .min_bound = Bound::kOpen,
               .scale = Scale::kLog, .tune_low = 0.25, .tune_high = 4, .tuned = true});
  v.flag(EOSTAB_FIELD(p, reference_feedforward),
         Key{.key = "reference_feedforward", .label = "reference feed-forward",
             .description = "add θ_d' and θ_d'' to the PD of (A1)"});
}

/// The ESO gains (A4) for the period T: all eigenvalues of Φ (I - L H) at β = e^(-ω_o T).
template <class T>
struct EsoGains {
  T l1{0}, l2{0}, l3{0};
};

template <class T>
[[nodiscard]] inline EsoGains<T> eso_gains(T omega_o_rad_s, T dt_s) noexcept {
  const T beta = T(std::exp(-omega_o_rad_s * dt_s));  // β = e^(-ω_o T)
  const T c = -T(std::expm1(-omega_o_rad_s * dt_s));  // 1 - β, without cancellation
  return {c * (T(3) - T(3) * c + c * c),               // 1 - β³ = c (3 - 3c + c²)
          T(1.5) * c * c * (T(1) + beta) / dt_s,       // (3/(2T)) (1 - β)² (1 + β)
          c * c * c / (dt_s * dt_s)};                  // (1 - β)³ / T²
}

template <class T>
struct AdrcState {
  T z1{0}, z2{0}, z3{0};  ///< z̄_k, the predicted ESO state (θ, θ', f) of this tick
  T z1_hat{0}, z2_hat{0}, z3_hat{0};  ///< ẑ_k after the correction (A2)
  bool started{false};
  T cached_dt_s{0};
  EsoGains<T> gains{};
};

/// The ADRC law with its ESO. The NDOB is not used: the ESO is its own
/// observer; Status::d_hat is its estimate of D, ẑ3 - a ẑ2 (f less the a x2
/// of eq. (2)), comparable with the NDOB's D̂.
template <class T>
class Adrc {
 public:
  Adrc() = default;
  Adrc(const AdrcParams<T>& params, const Model<T>& model) noexcept : params_(params), model_(model) {
    b0_ = params_.b0_scale * model_.b_rad_s2_per_V;
  }

  void reset() noexcept { state_ = AdrcState<T>{}; }

  /// One control tick: the (unlimited) command of (A1) from the corrected
  /// estimate (A2). The caller hands the applied command back (applied()).
  T step(const Measurement<T>& y, const Reference<T>& r, T dt_s, Status<T>& status) noexcept {
    if (!state_.started) {  // at rest on the first sample: z̄ = (θ_0, ω_0, 0)
      state_.z1 = y.theta_rad;
      state_.z2 = y.omega_rad_s;
      state_.z3 = T(0);
      state_.started = true;
    }
    if (dt_s > T(0) && dt_s != state_.cached_dt_s) {
      state_.cached_dt_s = dt_s;
      state_.gains = eso_gains(params_.omega_o_rad_s, dt_s);
    }
    const T innovation = y.theta_rad - state_.z1;  // θ_k - z̄1_k
    state_.z1_hat = state_.z1 + state_.gains.l1 * innovation;  // (A2)
    state_.z2_hat = state_.z2 + state_.gains.l2 * innovation;
    state_.z3_hat = state_.z3 + state_.gains.l3 * innovation;
    const T wc = params_.omega_c_rad_s;
    const T ff = params_.reference_feedforward ? T(1) : T(0);
    const T u0 = wc * wc * (r.theta_rad - state_.z1_hat) + T(2) * wc * (ff * r.omega_rad_s - state_.z2_hat) +
                 ff * r.alpha_rad_s2;
    status.s = y.theta_rad - r.theta_rad;  // the tracking error e, for the trace
    status.gamma = T(0);
    status.sigma = T(0);
    status.d_hat = state_.z3_hat - model_.a_per_s * state_.z2_hat;  // D̂ = f̂ - a x̂2
    return (u0 - state_.z3_hat) / b0_;  // (A1)
  }

  /// The command actually applied until the next tick (after limits): the
  /// prediction (A3). A non-finite prediction is dropped (the estimate stays).
  void applied(T u_V, T dt_s) noexcept {
    if (!(dt_s > T(0))) return;
    const T h = dt_s;
    const T z1 = state_.z1_hat + h * state_.z2_hat + T(0.5) * h * h * (state_.z3_hat + b0_ * u_V);
    const T z2 = state_.z2_hat + h * (state_.z3_hat + b0_ * u_V);
    const T z3 = state_.z3_hat;
    if (is_finite(z1) && is_finite(z2) && is_finite(z3)) {
      state_.z1 = z1;
      state_.z2 = z2;
      state_.z3 = z3;
    }
  }

  [[nodiscard]] const AdrcParams<T>& params() const noexcept { return params_; }
  [[nodiscard]] const AdrcState<T>& state() const noexcept { return state_; }
  [[nodiscard]] T b0() const noexcept { return b0_; }

 private:
  AdrcParams<T> params_{};
  Model<T> model_{};
  T b0_{1};
  AdrcState<T> state_{};
};

}  // namespace eostab::core
