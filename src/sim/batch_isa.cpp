// The batch engine's time loop for W = 2, 4, 8 lanes (src/sim/batch_kernel.hpp
// has the job; include/eostab/sim/batch.hpp the contract). One template, every
// helper always_inline, instantiated inside three entry functions with their
// target attributes: run_w2 at the build's baseline (SSE2 on x86-64), run_w4
// with AVX2, run_w8 with AVX-512F; batch.cpp calls the widest the CPU has.
// No "fma" target: a fused multiply-add would round differently from the
// scalar engine (compiled without FMA).
//
// Vector transcendentals: glibc's libmvec (docs/batch.md says why not SLEEF),
// called through its vector-function ABI names (_ZGV<isa>N<W>v_tanh, ...):
// b = SSE2 x 2, d = AVX2 x 4, e = AVX-512 x 8.
//
// -Wpsabi: GCC notes that a 32- or 64-byte vector argument has a different ABI
// with and without AVX; every function taking one here is inlined into a
// function of the matching target, so no such call exists.
#pragma GCC diagnostic ignored "-Wpsabi"  // and -Wno-psabi in src/sim/CMakeLists.txt (the notes)

#include <cfloat>
#include <cmath>
#include <cstring>

#include "batch_kernel.hpp"

namespace eostab::batch_detail {

namespace {

typedef double BatchV2 __attribute__((vector_size(16)));
typedef double BatchV4 __attribute__((vector_size(32)));
typedef double BatchV8 __attribute__((vector_size(64)));
typedef long long BatchM2 __attribute__((vector_size(16)));
typedef long long BatchM4 __attribute__((vector_size(32)));
typedef long long BatchM8 __attribute__((vector_size(64)));

}  // namespace

}  // namespace eostab::batch_detail

extern "C" {
eostab::batch_detail::BatchV2 _ZGVbN2v_tanh(eostab::batch_detail::BatchV2);
eostab::batch_detail::BatchV2 _ZGVbN2v_cbrt(eostab::batch_detail::BatchV2);
eostab::batch_detail::BatchV2 _ZGVbN2vv_pow(eostab::batch_detail::BatchV2, eostab::batch_detail::BatchV2);
#if !defined(__clang__)  // kWideLoops (batch_kernel.hpp)
__attribute__((target("avx2"))) eostab::batch_detail::BatchV4 _ZGVdN4v_tanh(eostab::batch_detail::BatchV4);
__attribute__((target("avx2"))) eostab::batch_detail::BatchV4 _ZGVdN4v_cbrt(eostab::batch_detail::BatchV4);
__attribute__((target("avx2")))
eostab::batch_detail::BatchV4 _ZGVdN4vv_pow(eostab::batch_detail::BatchV4, eostab::batch_detail::BatchV4);
__attribute__((target("avx512f"))) eostab::batch_detail::BatchV8 _ZGVeN8v_tanh(eostab::batch_detail::BatchV8);
__attribute__((target("avx512f"))) eostab::batch_detail::BatchV8 _ZGVeN8v_cbrt(eostab::batch_detail::BatchV8);
__attribute__((target("avx512f")))
eostab::batch_detail::BatchV8 _ZGVeN8vv_pow(eostab::batch_detail::BatchV8, eostab::batch_detail::BatchV8);
#endif
}

namespace eostab::batch_detail {

namespace {

#define BATCH_INLINE [[gnu::always_inline]] inline

template <int W>
struct BatchTypes;
template <>
struct BatchTypes<2> {
  using V = BatchV2;
  using M = BatchM2;
  BATCH_INLINE static V tanh(V x) { return _ZGVbN2v_tanh(x); }
  BATCH_INLINE static V cbrt(V x) { return _ZGVbN2v_cbrt(x); }
  BATCH_INLINE static V pow(V x, V y) { return _ZGVbN2vv_pow(x, y); }
};
#if !defined(__clang__)  // kWideLoops (batch_kernel.hpp)
template <>
struct BatchTypes<4> {
  using V = BatchV4;
  using M = BatchM4;
  BATCH_INLINE static V tanh(V x) { return _ZGVdN4v_tanh(x); }
  BATCH_INLINE static V cbrt(V x) { return _ZGVdN4v_cbrt(x); }
  BATCH_INLINE static V pow(V x, V y) { return _ZGVdN4vv_pow(x, y); }
};
template <>
struct BatchTypes<8> {
  using V = BatchV8;
  using M = BatchM8;
  BATCH_INLINE static V tanh(V x) { return _ZGVeN8v_tanh(x); }
  BATCH_INLINE static V cbrt(V x) { return _ZGVeN8v_cbrt(x); }
  BATCH_INLINE static V pow(V x, V y) { return _ZGVeN8vv_pow(x, y); }
};

#endif

template <int W>
struct BatchOps {
  using T = BatchTypes<W>;
  using V = typename T::V;
  using M = typename T::M;
  BATCH_INLINE static V splat(double x) {
    V v;
    for (int l = 0; l < W; ++l) v[l] = x;
    return v;
  }
  BATCH_INLINE static V load(const double* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  BATCH_INLINE static V sel(M m, V a, V b) { return m ? a : b; }
  BATCH_INLINE static bool all(M m) {
    long long acc = -1;
    for (int l = 0; l < W; ++l) acc &= m[l];
    return acc != 0;
  }
  // |x| (NaN stays NaN; -0 stays -0: only |x| > 0 and |x| <= bound are asked below)
  BATCH_INLINE static V fabs(V x) { return sel(x < 0.0, -x, x); }
  // sign(x) in {-1, 0, +1}   (core::sign)
  BATCH_INLINE static V sign(V x) { return sel(x > 0.0, splat(1.0), sel(x < 0.0, splat(-1.0), splat(0.0))); }
  // core::is_finite: x == x && x != inf && x != -inf
  BATCH_INLINE static M finite(V x) { return (x == x) & (x != splat(INFINITY)) & (x != splat(-INFINITY)); }
  // core::clamp_symmetric: x for limit <= 0, else clamp to [-limit, limit]
  BATCH_INLINE static V clamp_sym(V x, V limit) {
    const V c = sel(x > limit, limit, sel(x < -limit, -limit, x));
    return sel(limit > 0.0, c, x);
  }
  BATCH_INLINE static V tanh(V x, bool strict) {
    if (!strict) return T::tanh(x);
    for (int l = 0; l < W; ++l) x[l] = std::tanh(x[l]);
    return x;
  }
  BATCH_INLINE static V cbrt(V x, bool strict) {
    if (!strict) return T::cbrt(x);
    for (int l = 0; l < W; ++l) x[l] = std::cbrt(x[l]);
    return x;
  }
  BATCH_INLINE static V pow(V x, double y, bool strict) {
    if (!strict) return T::pow(x, splat(y));
    for (int l = 0; l < W; ++l) x[l] = std::pow(x[l], y);
    return x;
  }
  // core::unit_root: ρ = |x|^(1/d) (d = 1: x; d = 3: cbrt; else pow(x, 1/d))
  BATCH_INLINE static V unit_root(V ax, int d, bool strict) {
    if (d == 1) return ax;
    if (d == 3) return cbrt(ax, strict);
    return pow(ax, 1.0 / static_cast<double>(d), strict);
  }
  // core::int_pow: ρ·ρ·…·ρ (k factors, left to right), 1 for k <= 0
  BATCH_INLINE static V int_pow(V root, int k) {
    V v = splat(1.0);
    for (int i = 0; i < k; ++i) v *= root;
    return v;
  }
  // sgn(s), sat(s/φ), tanh(s/φ)   (core::switching)
  BATCH_INLINE static V switching(Switch fn, V s, V layer, bool strict) {
    if (fn == Switch::kSaturation) {
      const V v = s / layer;
      return sel(v > 1.0, splat(1.0), sel(v < -1.0, splat(-1.0), v));
    }
    if (fn == Switch::kTanh) return tanh(s / layer, strict);
    return sign(s);
  }
  // x2' = a x2 + b U - Tf(w)/J + D_ext   (eq. 1-2; Plant::RateFunction), Tf = Tc sgn_φ(w) + Bv w
  BATCH_INLINE static V rate(const Job& job, V a, V b, V inv_j, V tc, V bv, V phi, V w, V u, V ext) {
    V tf = splat(0.0);
    if (job.fric == Fric::kCoulombTanh) tf = tc * tanh(w / phi, job.strict) + bv * w;
    else if (job.fric == Fric::kCoulombSign) tf = tc * sign(w) + bv * w;
    return a * w + b * u - tf * inv_j + ext;
  }
};

template <int W>
BATCH_INLINE void batch_loop(Job& job) {
  using O = BatchOps<W>;
  using V = typename O::V;
  using M = typename O::M;
  const LaneConstants& k = job.k;
  const bool strict = job.strict;
  const V a = O::load(k.a), b = O::load(k.b), inv_j = O::load(k.inv_j);
  const V tc = O::load(k.tc), bv = O::load(k.bv), phi_f = O::load(k.phi_f);
  const V sine_amp = O::load(k.sine_amp), sat_V = O::load(k.sat_V);
  const V ctl_a = O::load(k.ctl_a), ctl_b = O::load(k.ctl_b), limit_V = O::load(k.limit_V);
  const V ob_phi = O::load(k.ob_phi), ob_inv_gamma = O::load(k.ob_inv_gamma), ob_decay = O::load(k.ob_decay),
          ob_one_minus = O::load(k.ob_one_minus);
  const V alpha = O::load(k.alpha), beta = O::load(k.beta), eq_coef = O::load(k.eq_coef), gh_coef = O::load(k.gh_coef),
          epsilon = O::load(k.epsilon), sigma_th = O::load(k.sigma_th), g_inf = O::load(k.g_inf),
          g_decay = O::load(k.g_decay);
  const V c = O::load(k.c), k_sw = O::load(k.k_sw), lambda = O::load(k.lambda), layer = O::load(k.layer);
  const double dt = job.dt, half_dt = 0.5 * dt, sixth_dt = dt / 6.0;
  const std::int64_t n = job.n, m = job.m, r = job.r;
  const V zero = O::splat(0.0);

  bool active[W];
  int running = 0;
  for (int l = 0; l < W; ++l) {
    active[l] = l < job.lanes;
    running += active[l] ? 1 : 0;
  }
  V x0 = O::load(k.x0), x1 = O::load(k.x1);
  V u = zero;                                                     // the voltage the amplifier applies
  V gamma = job.law == Law::kINftsmc ? O::load(k.gamma0) : zero;  // γ(0) = F (I-NFTSMC), 0 (fixed gain)
  V d_hat = zero, x2_prev = zero, u_prev = zero;                  // the NDOB's state
  V st_s = zero, st_gamma = zero, st_dhat = zero;                 // the last control tick's status
  bool observer_started = false;
  const auto ext_scalar = [&](double t) noexcept { return std::sin(job.sine_w * t + job.sine_ph); };
  // D_ext(t) = 0 + A sin(ω t + φ)   (Plant::external_accel_rad_s2 for one sine from t = 0)
  V e_next = job.one_sine ? 0.0 + sine_amp * ext_scalar(0.0) : zero;
  std::int64_t to_control = 0, to_log = 0;
  double yth[kMaxLanes], yom[kMaxLanes];
  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;
    const bool control_tick = to_control == 0;
    const bool log_tick = to_log == 0;
    to_control = control_tick ? m - 1 : to_control - 1;
    to_log = log_tick ? r - 1 : to_log - 1;
    core::Reference<double> ref{};
    if (control_tick || log_tick) ref = job.reference->at(t);
    if (control_tick) {
      for (int l = 0; l < W; ++l) {
        if (job.sensors[l] != nullptr && active[l]) {
          const core::Measurement<double> y = job.sensors[l]->sample(x0[l], x1[l]);
          yth[l] = y.theta_rad;
          yom[l] = y.omega_rad_s;
        } else {
          yth[l] = x0[l];
          yom[l] = x1[l];
        }
      }
      const V y_th = O::load(yth), y_om = O::load(yom);
      const bool ref_bad =
          !core::is_finite(ref.theta_rad) || !core::is_finite(ref.omega_rad_s) || !core::is_finite(ref.alpha_rad_s2);
      const M meas_ok = O::finite(y_th) & O::finite(y_om);
      // D̂ (eq. 3, exact-ZOH): D_raw = (x2_k - φ x2_{k-1})/Γ - b u_{k-1};
      // D̂_k = e^(-lT) D̂_{k-1} + (1 - e^(-lT)) D_raw
      M ob_ok = meas_ok | ~meas_ok;  // all true
      if (job.observer) {
        if (!observer_started) {
          observer_started = true;
          d_hat = zero;  // D̂(0) = 0
          ob_ok = O::finite(y_om);
        } else {
          const V d_raw = (y_om - ob_phi * x2_prev) * ob_inv_gamma - ctl_b * u_prev;
          const V next = ob_decay * d_hat + ob_one_minus * d_raw;
          ob_ok = O::finite(next);
          d_hat = O::sel(ob_ok, next, d_hat);
        }
        x2_prev = y_om;
      }
      const V e = y_th - ref.theta_rad;        // e = x1 - xd
      const V e_dot = y_om - ref.omega_rad_s;  // ė = x2 - xd'
      V s, cmd, st_g = zero;
      if (job.law == Law::kSmc) {
        // s = c e + ė;  U = (1/b)(-c ė + ẍd - a x2 - D̂ - K sw(s) - λ s)   (core/smc.hpp)
        s = c * e + e_dot;
        cmd = (-c * e_dot + ref.alpha_rad_s2 - ctl_a * y_om - d_hat - k_sw * O::switching(job.sw, s, layer, strict) -
               lambda * s) /
              ctl_b;
      } else {
        // The powers |e|^(g/h-1) = ρ^(g-h), |e|^(g/h) = |e| ρ^(g-h), |ė|^(p/q-1) = ρ'^(p-q),
        // |ė|^(p/q) = |ė| ρ'^(p-q), |ė|^(2-p/q) = ρ'^(2q-p), 0 at a zero base   (core::nftsmc_powers)
        const V ae = O::fabs(e), aed = O::fabs(e_dot);
        const M e_pos = ae > 0.0, ed_pos = aed > 0.0;
        const V e_gh1 = O::sel(e_pos, O::int_pow(O::unit_root(O::sel(e_pos, ae, zero), job.h, strict), job.gh_k), zero);
        const V e_gh = O::sel(e_pos, ae * e_gh1, zero);
        const V root = O::unit_root(O::sel(ed_pos, aed, zero), job.q, strict);
        const V ed_pq = O::sel(ed_pos, aed * O::int_pow(root, job.pq_k), zero);
        const V ed_pq2 = O::sel(ed_pos, O::int_pow(root, job.pq2_k), zero);
        // s = e + e^(g/h)/α + ė^(p/q)/β   (eq. 7)
        s = e + O::sign(e) * e_gh / alpha + O::sign(e_dot) * ed_pq / beta;
        V gain = epsilon;
        if (job.law == Law::kINftsmc) {
          // σ(D̂) = 1 when |D̂| > threshold (eq. 10); gain ε + σ(D̂) γ (eq. 9)
          const V sigma = O::sel((d_hat > sigma_th) | (d_hat < -sigma_th), O::splat(1.0), zero);
          gain += sigma * gamma;
          st_g = gamma;
        }
        // U = (1/b)[-(βq/p)(1 + (g/(αh)) e^(g/h-1)) ė^(2-p/q) + ẍd - a x2 - D̂ - (ε + σγ) sgn(s)]   (eq. 9)
        const V equivalent = -eq_coef * (1.0 + gh_coef * e_gh1) * (O::sign(e_dot) * ed_pq2);
        const V reaching = gain * O::switching(job.sw, s, layer, strict);
        cmd = (equivalent + ref.alpha_rad_s2 - ctl_a * y_om - d_hat - reaching) / ctl_b;
        // γ(t+T) = N/k + (γ(t) - N/k) e^(-kT)   (eq. 9, second line; solution eq. 15)
        if (job.law == Law::kINftsmc) gamma = g_inf + (gamma - g_inf) * g_decay;
      }
      cmd = O::clamp_sym(cmd, limit_V);
      const M cmd_ok = O::finite(cmd);
      cmd = O::sel(cmd_ok, cmd, zero);  // never NaN to an amplifier
      const M s_ok = O::finite(s), g_ok = O::finite(st_g);
      if (job.observer) u_prev = cmd;  // the applied command back to the observer
      st_s = s;
      st_gamma = st_g;
      st_dhat = job.observer ? d_hat : zero;
      for (int l = 0; l < W; ++l) {
        if (!active[l]) continue;
        unsigned flags = 0;
        if (!meas_ok[l]) flags |= core::kStatusNonFiniteMeasurement;
        if (ref_bad) flags |= core::kStatusNonFiniteReference;
        if (!ob_ok[l]) flags |= core::kStatusNonFiniteObserver;
        if (!s_ok[l]) flags |= core::kStatusNonFiniteSurface;
        if (!g_ok[l]) flags |= core::kStatusNonFiniteGain;
        if (!cmd_ok[l]) flags |= core::kStatusNonFiniteCommand;
        if (flags != 0) [[unlikely]] {
          LaneOutcome& o = job.out[l];
          o.end = LaneEnd::kNonFinite;
          o.t_s = t;
          o.flags = flags;
          o.status = {cmd[l], st_s[l], st_gamma[l], st_dhat[l], 0.0, flags};
          o.ref = ref;
          active[l] = false;
          --running;
          x0[l] = 0.0;  // computed on from a finite state, never written
          x1[l] = 0.0;
          continue;
        }
        job.stats[l]->add(cmd[l]);
      }
      // U_applied = clamp(U, -U_max, U_max) when [actuator] saturation_V > 0, held (ZOH)
      u = O::clamp_sym(cmd, sat_V);
    }
    if (running == 0) break;
    const V e1 = e_next;
    const V k1 = O::rate(job, a, b, inv_j, tc, bv, phi_f, x1, u, e1);
    if (log_tick) {
      const bool ref_bad = !(std::fabs(ref.theta_rad) <= DBL_MAX);
      for (int l = 0; l < W; ++l) {
        if (!active[l]) continue;
        LaneOutcome& o = job.out[l];
        if (ref_bad) [[unlikely]] {
          o.end = LaneEnd::kNonFinite;
          o.t_s = t;
          o.flags = core::kStatusNonFiniteReference;
          o.status = {u[l], st_s[l], st_gamma[l], st_dhat[l], 0.0, 0};
          o.ref = ref;
          active[l] = false;
          --running;
          continue;
        }
        double* const* col = job.cols[l];
        const std::size_t j = o.logged++;
        col[0][j] = t;
        col[1][j] = x0[l];
        col[2][j] = ref.theta_rad;
        col[3][j] = x0[l] - ref.theta_rad;
        col[4][j] = x1[l];
        col[5][j] = u[l];
        col[6][j] = st_s[l];
        col[7][j] = k1[l] - k.log_a[l] * x1[l] - k.log_b[l] * u[l];  // D of eq. (2): x2' - a x2 - b U
        col[8][j] = st_dhat[l];
        col[9][j] = st_gamma[l];
      }
      if (running == 0) break;
    }
    if (i >= n) break;
    const double t1 = static_cast<double>(i + 1) * dt;
    e_next = job.one_sine ? 0.0 + sine_amp * ext_scalar(t1) : zero;
    const V e2 = job.one_sine ? 0.0 + sine_amp * ext_scalar(t + half_dt) : zero;
    // RK4, stages 2 and 3 at t + h/2, stage 4 at t + h; θ' = ω
    const V w2 = x1 + half_dt * k1;
    const V k2 = O::rate(job, a, b, inv_j, tc, bv, phi_f, w2, u, e2);
    const V w3 = x1 + half_dt * k2;
    const V k3 = O::rate(job, a, b, inv_j, tc, bv, phi_f, w3, u, e2);
    const V w4 = x1 + dt * k3;
    const V k4 = O::rate(job, a, b, inv_j, tc, bv, phi_f, w4, u, e_next);
    // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    x0 = x0 + sixth_dt * (x1 + 2.0 * w2 + 2.0 * w3 + w4);
    x1 = x1 + sixth_dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    // |θ| > bound or a non-finite state ends the lane (simulator.cpp's check)
    const M ok = (O::fabs(x0) <= job.theta_bound) & (O::fabs(x1) <= DBL_MAX);
    if (!O::all(ok)) [[unlikely]] {
      for (int l = 0; l < W; ++l) {
        if (ok[l]) continue;
        if (active[l]) {
          LaneOutcome& o = job.out[l];
          o.end = LaneEnd::kDiverged;
          o.t_s = t1;
          o.x0 = x0[l];
          o.x1 = x1[l];
          active[l] = false;
          --running;
        }
        // A finished (or padding) lane keeps being computed (one vector for all) from a finite state.
        x0[l] = 0.0;
        x1[l] = 0.0;
      }
      if (running == 0) break;
    }
  }
}

}  // namespace

void run_w2(Job& job) noexcept { batch_loop<2>(job); }
#if !defined(__clang__)  // kWideLoops (batch_kernel.hpp)
__attribute__((target("avx2"))) void run_w4(Job& job) noexcept { batch_loop<4>(job); }
__attribute__((target("avx512f"))) void run_w8(Job& job) noexcept { batch_loop<8>(job); }
#endif

}  // namespace eostab::batch_detail
