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
  /// Bandwidth f_Q of the Q-filter on the observer's inputs, 0 = off [Hz]:
  /// the rate x2 and the command u both pass Q(s) = 1/(1 + s/(2π f_Q)),
  /// discretised exactly for a held input, x_f,k = x_f,k-1 + c (x_k - x_f,k-1),
  /// c = 1 - e^(-2π f_Q T) (its step response is 1 - e^(-2π f_Q k T)). The same
  /// Q on both inputs keeps D̂ unbiased: for the linear eq. (2) the filtered
  /// signals obey the same equation with the filtered D, so D̂ estimates Q·D.
  T rate_filter_hz{0};
};

/// The names of the observer's discretisations in a scenario file.
inline constexpr Choice<ObserverDiscretization> kObserverDiscretizationChoices[] = {
    {"exact-zoh", ObserverDiscretization::kExactZoh}, {"euler", ObserverDiscretization::kEuler}};

/// The one declaration of every NDOB key (eostab/core/param.hpp). They apply
/// when the law's `observer` key (ControllerParams::use_observer) is "ndob".
template <class V, class T>
constexpr void describe(V& v, NdobParams<T>& p) {
  v.number(EOSTAB_FIELD(p, gain_per_s),
           Key{.key = "observer_gain", .unit = "1/s", .symbol = "l", .label = "observer gain",
               .description = "NDOB gain l of eq. (3)", .min = 0, .min_bound = Bound::kOpen,
               .applies_when = "observer=ndob", .scale = Scale::kLog, .tune_low = 5, .tune_high = 1000});
  v.choice(EOSTAB_FIELD(p, discretization),
           Key{.key = "observer_discretization", .label = "observer discretisation",
               .description = "exact-zoh: exact for eq. (2) with u held and D constant over a period; euler: forward "
                              "Euler of eq. (3)",
               .applies_when = "observer=ndob"},
           kObserverDiscretizationChoices);
  v.number(EOSTAB_FIELD(p, rate_filter_hz),
           Key{.key = "observer_rate_filter_hz", .unit = "Hz", .symbol = "f_Q", .label = "observer Q-filter bandwidth",
               .description = "beyond the paper: bandwidth f_Q of a first-order low-pass (Q-filter) on the observer's "
                              "rate and command inputs, against gyro noise (docs/reproduction.md); 0 = off",
               .min = 0, .min_bound = Bound::kClosed, .applies_when = "observer=ndob"});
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
  T x2_filtered{0};  ///< Q-filtered x2 (rate_filter_hz > 0)
  T u_filtered{0};   ///< Q-filtered command
  T filter_c{0};     ///< c = 1 - e^(-2π f_Q T)
};

template <class T>
class Ndob {
 public:
  Ndob() = default;
  Ndob(const NdobParams<T>& params, const Model<T>& model) noexcept : params_(params), model_(model) {}

  /// D̂ at this tick from the measured rate x2_k; `u_applied_prev` is the command
  /// that was held over the previous period. Returns D̂_k.
  T update(T x2_in, T dt_s) noexcept {
    rejected_ = false;
    T x2 = x2_in;
    if (params_.rate_filter_hz > T(0)) {
      if (!state_.started) {
        state_.x2_filtered = x2_in;  // the filter starts at rest on the first sample
      } else if (dt_s > T(0)) {
        if (dt_s != state_.cached_dt_s) recompute(dt_s);
        const T next = state_.x2_filtered + state_.filter_c * (x2_in - state_.x2_filtered);  // x_f += c (x - x_f)
        if (is_finite(next)) state_.x2_filtered = next;
      }
      x2 = state_.x2_filtered;
    }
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
  void set_applied_command(T u_V) noexcept {
    if (params_.rate_filter_hz > T(0)) {
      // u_prev is the Q-filtered command, advanced once per tick like x2_filtered.
      if (state_.filter_c > T(0)) state_.u_filtered += state_.filter_c * (u_V - state_.u_filtered);
      else state_.u_filtered = u_V;  // before the first period is known: at rest on the first command
      state_.u_prev = state_.u_filtered;
    } else {
      state_.u_prev = u_V;
    }
  }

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
    state_.filter_c = params_.rate_filter_hz > T(0)
                          ? T(-std::expm1(-T(2) * T(3.14159265358979323846) * params_.rate_filter_hz * dt_s))
                          : T(0);
  }

  NdobParams<T> params_{};
  Model<T> model_{};
  NdobState<T> state_{};
  bool rejected_{false};
};

}  // namespace eostab::core
