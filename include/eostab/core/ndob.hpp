// eostab core: the nonlinear disturbance observer (NDOB), eq. (3).
//
//   P' = -l P - l (l x2 + a x2 + b u),   D̂ = P + l x2          (eq. 3)
//
// Eliminating P gives D̂' = -l D̂ + l D, a first-order filter of the lumped
// disturbance D = x2' - a x2 - b u, so that D̃' = -l D̃ for constant D (eq. 4).
//
// Two discretisations at the control period T (a named choice, see
// docs/reproduction.md):
//  * kExactZoh (default): exact for a plant obeying eq. (2) with u held over T
//    and D constant over T. With φ = e^(aT) and Γ = (φ - 1)/a,
//      D_k^raw = (x2_k - φ x2_{k-1})/Γ - b u_{k-1}
//      D̂_k = e^(-lT) D̂_{k-1} + (1 - e^(-lT)) D_k^raw
//    so D̃(kT) = e^(-l k T) D̃(0) exactly for constant D, at any T.
//  * kEuler: forward Euler of eq. (3) in its P form, the literal textbook code.
//
// Both start with D̂(0) = 0 (eq. 15: D̂(0) = 0, i.e. P(0) = -l x2(0)).
// Real-time safe: no allocation, no exceptions, constant cost per step.
#pragma once

#include "eostab/core/math.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

enum class ObserverDiscretization : int { kExactZoh = 0, kEuler = 1 };

template <class T>
struct NdobParams {
  T gain_per_s{100};  ///< l, observer gain [1/s]
  ObserverDiscretization discretization{ObserverDiscretization::kExactZoh};
};

template <class T>
[[nodiscard]] constexpr ParamError validate(const NdobParams<T>& p) noexcept {
  if (!(p.gain_per_s > T(0)) || !is_finite(p.gain_per_s)) return ParamError::kObserverGain;
  if (p.discretization != ObserverDiscretization::kExactZoh && p.discretization != ObserverDiscretization::kEuler)
    return ParamError::kObserverKind;
  return ParamError::kOk;
}

template <class T>
struct NdobState {
  T d_hat{0};    ///< D̂ [rad/s^2]
  T p{0};        ///< P of eq. (3) (Euler form) [rad/s^2]
  T x2_prev{0};  ///< x2 at the previous tick [rad/s]
  T u_prev{0};   ///< command applied over the previous period [V]
  bool started{false};
  // Cached discretisation constants, recomputed only when the period changes.
  T cached_dt_s{0};
  T decay{0};      ///< e^(-lT)
  T phi{0};        ///< e^(aT)
  T inv_gamma{0};  ///< 1/Γ
};

template <class T>
class Ndob {
 public:
  Ndob() = default;
  Ndob(const NdobParams<T>& params, const Model<T>& model) noexcept : params_(params), model_(model) {}

  /// D̂ at this tick from the measured rate x2_k; `u_applied_prev` is the command
  /// that was held over the previous period. Returns D̂_k.
  T update(T x2, T dt_s) noexcept {
    rejected_ = false;
    if (!state_.started) {
      rejected_ = !is_finite(x2);
      state_.started = true;
      state_.d_hat = T(0);                  // D̂(0) = 0
      state_.p = -params_.gain_per_s * x2;  // P(0) = -l x2(0)
      state_.x2_prev = x2;
      return state_.d_hat;
    }
    if (!(dt_s > T(0))) return state_.d_hat;  // guard, never throw
    if (dt_s != state_.cached_dt_s) recompute(dt_s);
    const T l = params_.gain_per_s;
    T d_hat = state_.d_hat;
    if (params_.discretization == ObserverDiscretization::kEuler) {
      // P_k = P_{k-1} + T (-l P_{k-1} - l (l x2_{k-1} + a x2_{k-1} + b u_{k-1}))   (eq. 3)
      const T pdot = -l * state_.p -
                     l * (l * state_.x2_prev + model_.a_per_s * state_.x2_prev + model_.b_rad_s2_per_V * state_.u_prev);
      const T p_new = state_.p + dt_s * pdot;
      d_hat = p_new + l * x2;  // D̂ = P + l x2   (eq. 3)
      if (is_finite(d_hat)) {
        state_.p = p_new;
      } else {
        d_hat = state_.d_hat;
        rejected_ = true;
      }
    } else {
      // D_raw = (x2_k - φ x2_{k-1})/Γ - b u_{k-1};  D̂_k = e^(-lT) D̂_{k-1} + (1 - e^(-lT)) D_raw
      const T d_raw = (x2 - state_.phi * state_.x2_prev) * state_.inv_gamma - model_.b_rad_s2_per_V * state_.u_prev;
      const T next = state_.decay * state_.d_hat + (T(1) - state_.decay) * d_raw;
      if (is_finite(next)) d_hat = next;
      else rejected_ = true;
    }
    state_.d_hat = d_hat;
    state_.x2_prev = x2;
    return d_hat;
  }

  /// Record the command actually applied until the next tick (after limits).
  void set_applied_command(T u_V) noexcept { state_.u_prev = u_V; }

  [[nodiscard]] T estimate() const noexcept { return state_.d_hat; }
  /// Whether the last update() computed a non-finite D̂ and kept the previous one.
  [[nodiscard]] bool rejected_last() const noexcept { return rejected_; }
  [[nodiscard]] const NdobState<T>& state() const noexcept { return state_; }
  [[nodiscard]] const NdobParams<T>& params() const noexcept { return params_; }
  void reset() noexcept {
    state_ = NdobState<T>{};
    rejected_ = false;
  }

 private:
  void recompute(T dt_s) noexcept {
    const T l = params_.gain_per_s;
    const T a = model_.a_per_s;
    state_.cached_dt_s = dt_s;
    state_.decay = T(std::exp(-l * dt_s));
    state_.phi = T(std::exp(a * dt_s));
    // Γ = (e^(aT) - 1)/a = T for a -> 0; expm1 keeps the precision for small aT.
    const T gamma = (std::fabs(a * dt_s) > T(1e-12)) ? T(std::expm1(a * dt_s)) / a : dt_s;
    state_.inv_gamma = T(1) / gamma;
  }

  NdobParams<T> params_{};
  Model<T> model_{};
  NdobState<T> state_{};
  bool rejected_{false};
};

}  // namespace eostab::core
