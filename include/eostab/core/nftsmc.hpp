// eostab core: the improved non-singular fast terminal sliding-mode controller
// (I-NFTSMC) of the paper, and the same law with a fixed switching gain.
//
// Each equation lives in one function below, with its number. Real-time safe:
// no allocation, no exceptions, constant cost per step.
#pragma once

#include "eostab/core/math.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

/// Whether the switching gain is ε + σ(D̂)γ(t) (I-NFTSMC) or ε alone.
enum class GainMode : int {
  kTimeVarying = 0,  ///< eq. (9): ε + σ(D̂) γ,  γ' = -k γ + N, γ(0) = F
  kFixed = 1,        ///< "fixed switching gain" comparison of Fig. 4-5: ε only
};

/// When γ is (re-)armed to F (beyond the paper, docs/reproduction.md "Gain schedule").
enum class GainSchedule : int {
  kFromStart = 0,          ///< the paper: γ(0) = F, then γ' = -kγ + N for the whole run
  kOnReferenceChange = 1,  ///< γ = F again at a tick where |θ_d(kT) - θ_d((k-1)T)| > rearm_reference_rad
  kOnError = 2,            ///< γ = F again at a tick where |s| rises above rearm_surface
};

template <class T>
struct NftsmcParams {
  T alpha{3};  ///< α > 0 of eq. (7)
  T beta{5};   ///< β > 0 of eq. (7)
  int g{5};    ///< positive odd integers with g/h > p/q
  int h{3};
  int p{7};  ///< positive odd integers with 1 < p/q < 2
  int q{5};
  T epsilon{1.5};  ///< ε > 0, constant switching gain [rad/s^2]
  GainMode gain_mode{GainMode::kTimeVarying};
  T k_per_s{1};                ///< k > 0 of γ' = -kγ + N [1/s] (docs/reproduction.md: k = 1)
  T n_rad_s3{0};               ///< N >= 0 of γ' = -kγ + N [rad/s^3]
  T f_rad_s2{1};               ///< F = γ(0) >= 0 [rad/s^2]
  T sigma_threshold{T(1e-3)};  ///< σ(D̂) = 1 when |D̂| > threshold (eq. 10) [rad/s^2]
  GainSchedule gain_schedule{GainSchedule::kFromStart};
  T rearm_reference_rad{T(1e-3)};  ///< kOnReferenceChange: a reference jump above this re-arms γ [rad]
  T rearm_surface{T(0.1)};         ///< kOnError: |s| rising above this re-arms γ [rad]
  SwitchingFunction switching{SwitchingFunction::kSign};
  T boundary_layer{T(0.01)};  ///< φ of sat(s/φ) and tanh(s/φ)
};

[[nodiscard]] constexpr bool is_positive_odd(int v) noexcept { return v > 0 && (v % 2) == 1; }

/// The names of the gain schedules in a scenario file.
inline constexpr Choice<GainSchedule> kGainScheduleChoices[] = {{"from-start", GainSchedule::kFromStart},
                                                                {"on-reference-change", GainSchedule::kOnReferenceChange},
                                                                {"on-error", GainSchedule::kOnError}};

/// The keys of the surface (7) and the law (9); with `time_varying`, those of
/// the gain γ' = -kγ + N and σ(D̂) (10) as well (i-nftsmc; nftsmc-fixed has
/// ε alone). The one declaration of every NFTSMC key (eostab/core/param.hpp).
template <class V, class T>
constexpr void describe(V& v, NftsmcParams<T>& p, bool time_varying = true) {
  v.number(EOSTAB_FIELD(p, alpha),
           Key{.key = "alpha", .symbol = "α", .label = "surface divisor of e^(g/h)", .description = "α of the surface, eq. (7)",
               .min = 0, .min_bound = Bound::kOpen, .scale = Scale::kLog, .tune_low = 0.5, .tune_high = 20,
               .tuned = true});
  v.number(EOSTAB_FIELD(p, beta),
           Key{.key = "beta", .symbol = "β", .label = "surface divisor of ė^(p/q)", .description = "β of the surface, eq. (7)",
               .min = 0, .min_bound = Bound::kOpen, .scale = Scale::kLog, .tune_low = 1, .tune_high = 50,
               .tuned = true});
  v.odd(EOSTAB_FIELD(p, g), Key{.key = "g", .symbol = "g", .label = "exponent of e, numerator",
                                .description = "positive odd integer, g/h > p/q, eq. (7)", .min = 1,
                                .min_bound = Bound::kClosed, .max = 1000001, .max_bound = Bound::kClosed});
  v.odd(EOSTAB_FIELD(p, h), Key{.key = "h", .symbol = "h", .label = "exponent of e, denominator",
                                .description = "positive odd integer, eq. (7)", .min = 1, .min_bound = Bound::kClosed,
                                .max = 1000001, .max_bound = Bound::kClosed});
  v.odd(EOSTAB_FIELD(p, p), Key{.key = "p", .symbol = "p", .label = "exponent of ė, numerator",
                                .description = "positive odd integer, 1 < p/q < 2, eq. (7)", .min = 1,
                                .min_bound = Bound::kClosed, .max = 1000001, .max_bound = Bound::kClosed});
  v.odd(EOSTAB_FIELD(p, q), Key{.key = "q", .symbol = "q", .label = "exponent of ė, denominator",
                                .description = "positive odd integer, eq. (7)", .min = 1, .min_bound = Bound::kClosed,
                                .max = 1000001, .max_bound = Bound::kClosed});
  v.number(EOSTAB_FIELD(p, epsilon),
           Key{.key = "epsilon", .unit = "rad/s²", .symbol = "ε", .label = "constant switching gain",
               .description = "constant switching gain ε of eq. (9)", .min = 0, .min_bound = Bound::kOpen,
               .scale = Scale::kLog, .tune_low = 0.2, .tune_high = 20, .tuned = true});
  if (time_varying) {
    v.number(EOSTAB_FIELD(p, k_per_s),
             Key{.key = "k", .unit = "1/s", .symbol = "k", .label = "decay rate of γ",
                 .description = "decay rate k of γ' = -kγ + N, eq. (9)", .min = 0, .min_bound = Bound::kOpen,
                 .scale = Scale::kLog, .tune_low = 0.1, .tune_high = 10, .tuned = true});
    v.number(EOSTAB_FIELD(p, n_rad_s3),
             Key{.key = "N", .unit = "rad/s³", .symbol = "N", .label = "input of γ'",
                 .description = "input N of γ' = -kγ + N, eq. (9)", .min = 0, .min_bound = Bound::kClosed,
                 .tune_low = 0, .tune_high = 20, .tuned = true});
    v.number(EOSTAB_FIELD(p, f_rad_s2),
             Key{.key = "F", .unit = "rad/s²", .symbol = "F", .label = "initial switching gain",
                 .description = "initial gain γ(0) = F, eq. (9)", .min = 0, .min_bound = Bound::kClosed,
                 .tune_low = 0, .tune_high = 20, .tuned = true});
    v.number(EOSTAB_FIELD(p, sigma_threshold),
             Key{.key = "sigma_threshold", .unit = "rad/s²", .symbol = "σ_th", .label = "σ(D̂) threshold",
                 .description = "σ(D̂) of eq. (10) is 1 when |D̂| > threshold, else 0", .min = 0,
                 .min_bound = Bound::kClosed, .scale = Scale::kLog, .tune_low = 1e-6, .tune_high = 1});
    v.choice(EOSTAB_FIELD(p, gain_schedule),
             Key{.key = "gain_schedule", .symbol = "", .label = "gain schedule",
                 .description = "beyond the paper: from-start (the paper) runs γ' = -kγ + N from γ(0) = F; "
                                "on-reference-change sets γ = F again where θ_d jumps by more than "
                                "rearm_reference_rad between ticks; on-error where |s| rises above rearm_surface"},
             kGainScheduleChoices);
    v.number(EOSTAB_FIELD(p, rearm_reference_rad),
             Key{.key = "rearm_reference_rad", .unit = "rad", .symbol = "Δθ_d", .label = "re-arm reference jump",
                 .description = "gain_schedule = on-reference-change: the jump of θ_d between ticks that re-arms γ",
                 .min = 0, .min_bound = Bound::kOpen, .applies_when = "gain_schedule=on-reference-change",
                 .scale = Scale::kLog});
    v.number(EOSTAB_FIELD(p, rearm_surface),
             Key{.key = "rearm_surface", .unit = "rad", .symbol = "s_re", .label = "re-arm surface level",
                 .description = "gain_schedule = on-error: |s| rising above this re-arms γ", .min = 0,
                 .min_bound = Bound::kOpen, .applies_when = "gain_schedule=on-error", .scale = Scale::kLog});
  }
  describe_switching(v, p.switching, p.boundary_layer);
}

/// The constraints between keys (each key's own range is checked from its
/// declaration above): 1 < p/q < 2 and g/h > p/q, integer-exact.
template <class T>
[[nodiscard]] constexpr ParamCheck check_constraints(const NftsmcParams<T>& c) noexcept {
  if (!(c.p > c.q && c.p < 2 * c.q))  // 1 < p/q < 2  <=>  q < p < 2q
    return {ParamError::kConstraint, "nftsmc", "p", "p", "p/q must lie in (1, 2)"};
  if (!(static_cast<long long>(c.g) * c.q > static_cast<long long>(c.p) * c.h))  // g/h > p/q <=> g q > p h
    return {ParamError::kConstraint, "nftsmc", "g", "g", "g/h must be greater than p/q"};
  return {};
}

/// Exponents of the law, computed once from the integers.
template <class T>
struct NftsmcExponents {
  T g_over_h;            ///< g/h
  T g_over_h_minus_1;    ///< g/h - 1 = (g-h)/h, even numerator: |e|^(g/h-1)
  T p_over_q;            ///< p/q
  T p_over_q_minus_1;    ///< p/q - 1 = (p-q)/q, even numerator: |ė|^(p/q-1)
  T two_minus_p_over_q;  ///< 2 - p/q = (2q-p)/q, odd numerator: sig(ė)^(2-p/q)
};

template <class T>
[[nodiscard]] constexpr NftsmcExponents<T> exponents(const NftsmcParams<T>& c) noexcept {
  const T gh = T(c.g) / T(c.h);
  const T pq = T(c.p) / T(c.q);
  return {gh, T(c.g - c.h) / T(c.h), pq, T(c.p - c.q) / T(c.q), T(2 * c.q - c.p) / T(c.q)};
}

/// The fractional powers of one tick of eq. (7)-(9): |e|^(g/h), |e|^(g/h-1),
/// |ė|^(p/q), |ė|^(p/q-1), |ė|^(2-p/q); each 0 at a zero base.
template <class T>
struct NftsmcPowers {
  T e_gh{0};
  T e_gh1{0};
  T ed_pq{0};
  T ed_pq1{0};
  T ed_pq2{0};
};

/// The powers as roots and products (issue 26, item 5), from the integers:
/// with ρ = |e|^(1/h) and ρ' = |ė|^(1/q) (a cbrt for h = 3),
///   |e|^(g/h-1) = ρ^(g-h),  |e|^(g/h) = |e| |e|^(g/h-1)     (h < g < 2h),
///   |ė|^(p/q-1) = ρ'^(p-q), |ė|^(p/q) = |ė| |ė|^(p/q-1), |ė|^(2-p/q) = ρ'^(2q-p)
/// (q < p < 2q always, eq. 7's constraint): one root per base instead of four
/// std::pow per tick. Numerators beyond kMaxRootFactors, or g >= 2h, keep std::pow
/// (|ė|^(p/q-1) then only when `with_rate`: eq. 8 needs it, the law does not).
template <class T>
[[nodiscard]] inline NftsmcPowers<T> nftsmc_powers(const NftsmcParams<T>& c, const NftsmcExponents<T>& x, T e,
                                                   T e_dot, bool with_rate = false) noexcept {
  NftsmcPowers<T> pw;
  const T ae = std::fabs(e);
  if (ae > T(0)) {
    if (c.g < 2 * c.h && c.g - c.h <= kMaxRootFactors) {
      pw.e_gh1 = int_pow(unit_root(ae, c.h), c.g - c.h);
      pw.e_gh = ae * pw.e_gh1;
    } else {
      pw.e_gh1 = T(std::pow(ae, x.g_over_h_minus_1));
      pw.e_gh = T(std::pow(ae, x.g_over_h));
    }
  }
  const T aed = std::fabs(e_dot);
  if (aed > T(0)) {
    if (c.p - c.q <= kMaxRootFactors && 2 * c.q - c.p <= kMaxRootFactors) {
      const T root = unit_root(aed, c.q);
      pw.ed_pq1 = int_pow(root, c.p - c.q);
      pw.ed_pq = aed * pw.ed_pq1;
      pw.ed_pq2 = int_pow(root, 2 * c.q - c.p);
    } else {
      if (with_rate) pw.ed_pq1 = T(std::pow(aed, x.p_over_q_minus_1));
      pw.ed_pq = T(std::pow(aed, x.p_over_q));
      pw.ed_pq2 = T(std::pow(aed, x.two_minus_p_over_q));
    }
  }
  return pw;
}

/// s = e + e^(g/h)/α + ė^(p/q)/β   (eq. 7), odd roots sign-correct:
/// sig(x)^r = sign(x)|x|^r, the powers from nftsmc_powers.
template <class T>
[[nodiscard]] inline T nftsmc_surface(const NftsmcParams<T>& c, const NftsmcPowers<T>& pw, T e, T e_dot) noexcept {
  return e + sign(e) * pw.e_gh / c.alpha + sign(e_dot) * pw.ed_pq / c.beta;
}

/// Eq. (7) from e and ė alone.
template <class T>
[[nodiscard]] inline T nftsmc_surface(const NftsmcParams<T>& c, const NftsmcExponents<T>& x, T e, T e_dot) noexcept {
  return nftsmc_surface(c, nftsmc_powers(c, x, e, e_dot), e, e_dot);
}

/// ṡ = ė + (g/(αh)) e^(g/h-1) ė + (p/(βq)) ė^(p/q-1) ë   (eq. 8).
template <class T>
[[nodiscard]] inline T nftsmc_surface_rate(const NftsmcParams<T>& c, const NftsmcExponents<T>& x, T e, T e_dot,
                                           T e_ddot) noexcept {
  const NftsmcPowers<T> pw = nftsmc_powers(c, x, e, e_dot, true);
  return e_dot + (T(c.g) / (c.alpha * T(c.h))) * pw.e_gh1 * e_dot +
         (T(c.p) / (c.beta * T(c.q))) * pw.ed_pq1 * e_ddot;
}

/// σ(D̂) = 0 when D̂ = 0, else 1   (eq. 10), realised as |D̂| > threshold
/// (docs/reproduction.md, open item 6: a literal D̂ != 0 is almost always true in floating point).
template <class T>
[[nodiscard]] constexpr T sigma_of(T d_hat, T threshold) noexcept {
  return (d_hat > threshold || d_hat < -threshold) ? T(1) : T(0);
}

/// U = (1/b)[ -(βq/p)(1 + (g/(αh)) e^(g/h-1)) ė^(2-p/q) + ẍd - a x2 - D̂
///            - (ε + σ(D̂)γ) sgn(s) ]   (eq. 9, first line); the powers from nftsmc_powers.
template <class T>
[[nodiscard]] inline T nftsmc_law(const NftsmcParams<T>& c, const NftsmcPowers<T>& pw, const Model<T>& m, T e_dot,
                                  T x2, T xd_ddot, T d_hat, T switching_gain, T s) noexcept {
  const T equivalent = -(c.beta * T(c.q) / T(c.p)) * (T(1) + (T(c.g) / (c.alpha * T(c.h))) * pw.e_gh1) *
                       (sign(e_dot) * pw.ed_pq2);
  const T reaching = switching_gain * switching(c.switching, s, c.boundary_layer);
  return (equivalent + xd_ddot - m.a_per_s * x2 - d_hat - reaching) / m.b_rad_s2_per_V;
}

/// Eq. (9) from e and ė alone.
template <class T>
[[nodiscard]] inline T nftsmc_law(const NftsmcParams<T>& c, const NftsmcExponents<T>& x, const Model<T>& m, T e,
                                  T e_dot, T x2, T xd_ddot, T d_hat, T switching_gain, T s) noexcept {
  return nftsmc_law(c, nftsmc_powers(c, x, e, e_dot), m, e_dot, x2, xd_ddot, d_hat, switching_gain, s);
}

/// γ(t+T) for γ' = -kγ + N over one period T, exactly:
/// γ(t+T) = N/k + (γ(t) - N/k) e^(-kT)   (eq. 9, second line; solution eq. 15).
template <class T>
[[nodiscard]] inline T gain_advance(T gamma, T k_per_s, T n, T decay) noexcept {
  const T g_inf = n / k_per_s;
  return g_inf + (gamma - g_inf) * decay;
}

template <class T>
struct NftsmcState {
  T gamma{0};
  T cached_dt_s{0};
  T decay{1};  ///< e^(-kT)
  T reference_prev{0};     ///< θ_d at the previous tick (kOnReferenceChange)
  bool have_reference{false};
  bool surface_above{false};  ///< |s| > rearm_surface at the previous tick (kOnError)
};

/// The I-NFTSMC (or the fixed-gain law). Holds no observer: D̂ is an input, so
/// the same law can be driven by the NDOB, by a perfect D (tests) or by zero.
template <class T>
class Nftsmc {
 public:
  Nftsmc() = default;
  Nftsmc(const NftsmcParams<T>& params, const Model<T>& model) noexcept
      : params_(params), exps_(exponents(params)), model_(model) {
    reset();
  }

  void reset() noexcept {
    state_ = NftsmcState<T>{};
    state_.gamma = params_.gain_mode == GainMode::kTimeVarying ? params_.f_rad_s2 : T(0);
  }

  /// One control tick: returns the (unlimited) command and fills the status.
  /// γ is advanced over dt_s after the command is computed.
  T step(const Measurement<T>& y, const Reference<T>& r, T d_hat, T dt_s, Status<T>& status) noexcept {
    const T e = y.theta_rad - r.theta_rad;          // e = x1 - xd
    const T e_dot = y.omega_rad_s - r.omega_rad_s;  // ė = x2 - xd'
    const NftsmcPowers<T> pw = nftsmc_powers(params_, exps_, e, e_dot);
    const T s = nftsmc_surface(params_, pw, e, e_dot);
    T sigma = T(0);
    T gain = params_.epsilon;
    if (params_.gain_mode == GainMode::kTimeVarying) {
      rearm(r, s);
      sigma = sigma_of(d_hat, params_.sigma_threshold);
      gain += sigma * state_.gamma;  // ε + σ(D̂) γ
    }
    const T u = nftsmc_law(params_, pw, model_, e_dot, y.omega_rad_s, r.alpha_rad_s2, d_hat, gain, s);
    status.s = s;
    status.gamma = state_.gamma;
    status.sigma = sigma;
    if (params_.gain_mode == GainMode::kTimeVarying && dt_s > T(0)) {
      if (dt_s != state_.cached_dt_s) {
        state_.cached_dt_s = dt_s;
        state_.decay = T(std::exp(-params_.k_per_s * dt_s));
      }
      state_.gamma = gain_advance(state_.gamma, params_.k_per_s, params_.n_rad_s3, state_.decay);
    }
    return u;
  }

  [[nodiscard]] const NftsmcParams<T>& params() const noexcept { return params_; }
  /// The gain schedule: γ = F again when the reference jumps (kOnReferenceChange)
  /// or when |s| rises above rearm_surface (kOnError); then γ' = -kγ + N from
  /// there, so a step at t0 meets γ(t) = N/k + (F - N/k) e^(-k (t - t0)).
  void rearm(const Reference<T>& r, T s) noexcept {
    if (params_.gain_schedule == GainSchedule::kOnReferenceChange) {
      const T jump = r.theta_rad - state_.reference_prev;
      if (state_.have_reference && (jump > params_.rearm_reference_rad || jump < -params_.rearm_reference_rad))
        state_.gamma = params_.f_rad_s2;
      state_.reference_prev = r.theta_rad;
      state_.have_reference = true;
    } else if (params_.gain_schedule == GainSchedule::kOnError) {
      const bool above = s > params_.rearm_surface || s < -params_.rearm_surface;
      if (above && !state_.surface_above) state_.gamma = params_.f_rad_s2;  // a rising crossing
      state_.surface_above = above;
    }
  }
  [[nodiscard]] const NftsmcExponents<T>& exps() const noexcept { return exps_; }
  [[nodiscard]] const NftsmcState<T>& state() const noexcept { return state_; }

 private:
  NftsmcParams<T> params_{};
  NftsmcExponents<T> exps_{};
  Model<T> model_{};
  NftsmcState<T> state_{};
};

}  // namespace eostab::core
