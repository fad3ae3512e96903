// eostab core: traditional sliding-mode control with a linear surface, the
// paper's unnamed "traditional sliding mode control" baseline (docs/reproduction.md, open item 2).
//
//   s = c e + ė                                                  (linear surface)
//   U = (1/b)( -c ė + ẍd - a x2 - D̂ - K sw(s) - λ s )            (equivalent + reaching)
//
// so that on the nominal plant ṡ = D - D̂ - K sw(s) - λ s. λ = 0 gives the
// constant-rate reaching law, λ > 0 the exponential one. D̂ is an input (0 when
// the controller runs without the observer). Real-time safe.
#pragma once

#include "eostab/core/math.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

template <class T>
struct SmcParams {
  T c_per_s{1};              ///< c > 0, surface slope [1/s]
  T switching_gain{1};       ///< K > 0 [rad/s^2]
  T reaching_rate_per_s{0};  ///< λ >= 0 [1/s]
  SwitchingFunction switching{SwitchingFunction::kSign};
  T boundary_layer{T(0.01)};  ///< φ for saturation/tanh
};

/// The one declaration of every SMC key (eostab/core/param.hpp).
template <class V, class T>
constexpr void describe(V& v, SmcParams<T>& p) {
  v.number(EOSTAB_FIELD(p, c_per_s),
           Key{.key = "c", .unit = "1/s", .symbol = "c", .label = "surface slope", .description = "surface slope",
               .min = 0, .min_bound = Bound::kOpen, .scale = Scale::kLog, .tune_low = 0.2, .tune_high = 20,
               .tuned = true});
  v.number(EOSTAB_FIELD(p, switching_gain),
           Key{.key = "switching_gain", .unit = "rad/s²", .symbol = "K", .label = "switching gain",
               .description = "switching gain", .min = 0, .min_bound = Bound::kOpen, .scale = Scale::kLog,
               .tune_low = 0.1, .tune_high = 20, .tuned = true});
  v.number(EOSTAB_FIELD(p, reaching_rate_per_s),
           Key{.key = "reaching_rate", .unit = "1/s", .symbol = "λ", .label = "reaching rate",
               .description = "λ of the exponential reaching term -λ s", .min = 0, .min_bound = Bound::kClosed,
               .tune_low = 0, .tune_high = 50, .tuned = true});
  describe_switching(v, p.switching, p.boundary_layer);
}

/// s = c e + ė
template <class T>
[[nodiscard]] constexpr T smc_surface(T c, T e, T e_dot) noexcept {
  return c * e + e_dot;
}

/// U = (1/b)(-c ė + ẍd - a x2 - D̂ - K sw(s) - λ s)
template <class T>
[[nodiscard]] inline T smc_law(const SmcParams<T>& c, const Model<T>& m, T e_dot, T x2, T xd_ddot, T d_hat,
                               T s) noexcept {
  return (-c.c_per_s * e_dot + xd_ddot - m.a_per_s * x2 - d_hat -
          c.switching_gain * switching(c.switching, s, c.boundary_layer) - c.reaching_rate_per_s * s) /
         m.b_rad_s2_per_V;
}

template <class T>
class Smc {
 public:
  Smc() = default;
  Smc(const SmcParams<T>& params, const Model<T>& model) noexcept : params_(params), model_(model) {}

  T step(const Measurement<T>& y, const Reference<T>& r, T d_hat, Status<T>& status) noexcept {
    const T e = y.theta_rad - r.theta_rad;
    const T e_dot = y.omega_rad_s - r.omega_rad_s;
    const T s = smc_surface(params_.c_per_s, e, e_dot);
    status.s = s;
    status.gamma = T(0);
    status.sigma = T(0);
    return smc_law(params_, model_, e_dot, y.omega_rad_s, r.alpha_rad_s2, d_hat, s);
  }

  [[nodiscard]] const SmcParams<T>& params() const noexcept { return params_; }

 private:
  SmcParams<T> params_{};
  Model<T> model_{};
};

}  // namespace eostab::core
