// eostab benchmarks: the bare loop, an independently written yardstick of the
// whole closed loop of the paper's sine and step scenarios: the plant (eq. 1-2
// with Coulomb + viscous friction, tanh-smoothed, and one acceleration sine),
// the NDOB (eq. 3, exact ZOH discretisation), the I-NFTSMC (surface eq. 7, law
// eq. 9, γ of eq. 9's second line, σ of eq. 10), RK4 with the command held.
//
// It shares no code with the library: no core::Controller, no Plant, no
// ReferenceSpec, only <cmath>. Its numbers come in a plain struct (filled from a
// Scenario by bare_loop_scenario.hpp). The expressions are those of the
// equations, written in the order the simulator evaluates them, so that its
// output is bit-identical to the simulator's (tests/test_bare_loop.cpp asserts
// it on the shipped sine and step-disturbed scenarios): any time the simulator
// spends above this loop is overhead, not different math.
//
// The fractional powers come in two forms (BarePowers), each written here on
// its own: std::pow of |x| with the sign put back (the law before issue 26
// item 5), or one root per base and products (ρ = |e|^(1/h), a cbrt for h = 3:
// |e|^(g/h) = |e| ρ^(g-h) for h < g < 2h; likewise for ė with q); the
// simulator takes the second since issue 26, the first is kept to measure
// what item 5 saved. The roots form covers h < g < 2h and small remainders
// (the paper's 5/3 and 7/5), which params_from checks.
#pragma once

#include <cmath>
#include <cstdint>

namespace eostab::bare {

enum class BarePowers : int { kPow = 0, kRoots = 1 };

struct BareParams {
  // Plant, eq. (2): x2' = a x2 + b u - (Tc tanh(x2/φ) + Bv x2)/J + A sin(w t + ph).
  double a{0}, b{0}, inv_j{0};
  double coulomb_Nm{0}, viscous_Nm_s_per_rad{0}, smoothing_rad_s{0};
  double dist_amp{0}, dist_w{0}, dist_ph{0};
  // Reference: a sine θd = A sin(w t + ph) (with its two derivatives), or a step to A at t = 0.
  bool ref_sine{true};
  double ref_amp{0}, ref_w{0}, ref_ph{0};
  // Simulation: RK4 step dt, n steps, the law every m steps, a log sample every r steps.
  double dt{0}, theta0{0}, omega0{0};
  std::int64_t n{0}, m{1}, r{1};
  // The nominal model of the law and the observer, x2' = a x2 + b u + D.
  double a_nom{0}, b_nom{0};
  // NDOB, eq. (3).
  double l{0};
  // I-NFTSMC, eq. (7), (9), (10).
  double alpha{0}, beta{0};
  int g{5}, h{3}, p{7}, q{5};
  double epsilon{0}, k{0}, n_gain{0}, f_gain{0}, sigma_threshold{0};
  double output_limit_V{0};  ///< 0 = none
};

struct BareResult {
  double theta{0}, omega{0};
  std::int64_t logged{0};
};

namespace detail {
// |x|^(n/d) as pow: 0 at 0.
inline double pow_abs(double ax, double r) noexcept { return ax > 0.0 ? std::pow(ax, r) : 0.0; }

// ρ^k, k >= 1, left to right.
inline double root_power(double root, int k) noexcept {
  double v = root;
  for (int i = 1; i < k; ++i) v = v * root;
  return v;
}
// |x|^(1/d): cbrt for d = 3, pow otherwise.
inline double root_of(double ax, int d) noexcept {
  if (d == 1) return ax;
  if (d == 3) return std::cbrt(ax);
  return std::pow(ax, 1.0 / static_cast<double>(d));
}
}  // namespace detail

/// Runs the loop; θ, e = θ - θd and the applied u at every r-th step go to the
/// three buffers (each n / r + 2 long). Returns the final state.
template <BarePowers kPowers>
BareResult bare_loop(const BareParams& P, double* log_theta, double* log_err, double* log_u) noexcept {
  const double dt = P.dt, half_dt = 0.5 * dt, sixth_dt = dt / 6.0;
  const double cdt = static_cast<double>(P.m) * dt;  // control period T
  // NDOB constants at T: λ = e^(-lT), φ = e^(aT), 1/Γ with Γ = (e^(aT) - 1)/a.
  const double ob_decay = std::exp(-P.l * cdt);
  const double ob_phi = std::exp(P.a_nom * cdt);
  const double ob_inv_gamma = 1.0 / ((std::fabs(P.a_nom * cdt) > 1e-12) ? std::expm1(P.a_nom * cdt) / P.a_nom : cdt);
  // γ over one period: γ <- N/k + (γ - N/k) e^(-kT).
  const double g_decay = std::exp(-P.k * cdt), g_inf = P.n_gain / P.k;
  // Exponents g/h, g/h - 1, p/q, p/q - 1 (unused by the law), 2 - p/q.
  const double gh = static_cast<double>(P.g) / static_cast<double>(P.h);
  const double gh1 = static_cast<double>(P.g - P.h) / static_cast<double>(P.h);
  const double pq = static_cast<double>(P.p) / static_cast<double>(P.q);
  const double pq2 = static_cast<double>(2 * P.q - P.p) / static_cast<double>(P.q);
  const double c_rate = static_cast<double>(P.g) / (P.alpha * static_cast<double>(P.h));  // g/(αh)
  const double c_eq = P.beta * static_cast<double>(P.q) / static_cast<double>(P.p);       // βq/p

  double x0 = P.theta0, x1 = P.omega0, u = 0.0;
  double d_hat = 0.0, x2_prev = 0.0, u_prev = 0.0, gamma = P.f_gain;
  bool observer_started = false;
  // x2' = a x2 + b u - (Tc tanh(x2/φ) + Bv x2)/J + D_ext   (eq. 1-2)
  const auto accel = [&](double w, double ext) noexcept {
    return P.a * w + P.b * u - (P.coulomb_Nm * std::tanh(w / P.smoothing_rad_s) + P.viscous_Nm_s_per_rad * w) * P.inv_j +
           ext;
  };
  const auto dist = [&](double t) noexcept { return 0.0 + P.dist_amp * std::sin(P.dist_w * t + P.dist_ph); };
  std::int64_t logged = 0, to_control = 0, to_log = 0;
  double e_next = dist(0.0);
  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;
    const bool control_tick = to_control == 0, log_tick = to_log == 0;
    to_control = control_tick ? P.m - 1 : to_control - 1;
    to_log = log_tick ? P.r - 1 : to_log - 1;
    double xd = P.ref_amp, xd_dot = 0.0, xd_ddot = 0.0;  // the step (t >= 0)
    if (P.ref_sine && (control_tick || log_tick)) {
      const double ph = P.ref_w * t + P.ref_ph, sn = std::sin(ph);
      xd = P.ref_amp * sn;
      xd_dot = P.ref_amp * P.ref_w * std::cos(ph);
      xd_ddot = -P.ref_amp * P.ref_w * P.ref_w * sn;
    }
    if (control_tick) {
      // NDOB (eq. 3, exact ZOH): D_raw = (x2_k - φ x2_{k-1})/Γ - b u_{k-1}; D̂_k = λ D̂_{k-1} + (1 - λ) D_raw.
      if (!observer_started) {
        observer_started = true;  // D̂(0) = 0
      } else {
        const double d_raw = (x1 - ob_phi * x2_prev) * ob_inv_gamma - P.b_nom * u_prev;
        d_hat = ob_decay * d_hat + (1.0 - ob_decay) * d_raw;
      }
      x2_prev = x1;
      const double e = x0 - xd, e_dot = x1 - xd_dot;
      const double ae = std::fabs(e), aed = std::fabs(e_dot);
      const double se = e > 0.0 ? 1.0 : (e < 0.0 ? -1.0 : 0.0), sed = e_dot > 0.0 ? 1.0 : (e_dot < 0.0 ? -1.0 : 0.0);
      double e_gh, e_gh1, ed_pq, ed_pq2;  // |e|^(g/h), |e|^(g/h-1), |ė|^(p/q), |ė|^(2-p/q)
      if constexpr (kPowers == BarePowers::kPow) {
        e_gh = detail::pow_abs(ae, gh);
        e_gh1 = detail::pow_abs(ae, gh1);
        ed_pq = detail::pow_abs(aed, pq);
        ed_pq2 = detail::pow_abs(aed, pq2);
      } else {
        // ρ = |e|^(1/h): |e|^(g/h-1) = ρ^(g-h), |e|^(g/h) = |e| ρ^(g-h); ρ' = |ė|^(1/q):
        // |ė|^(p/q) = |ė| ρ'^(p-q), |ė|^(2-p/q) = ρ'^(2q-p). (The paper's 5/3 and 7/5: h < g < 2h, q < p < 2q.)
        e_gh1 = ae > 0.0 ? detail::root_power(detail::root_of(ae, P.h), P.g - P.h) : 0.0;
        e_gh = ae * e_gh1;
        const double red = aed > 0.0 ? detail::root_of(aed, P.q) : 0.0;
        ed_pq = aed > 0.0 ? aed * detail::root_power(red, P.p - P.q) : 0.0;
        ed_pq2 = aed > 0.0 ? detail::root_power(red, 2 * P.q - P.p) : 0.0;
      }
      // s = e + sig(e)^(g/h)/α + sig(ė)^(p/q)/β   (eq. 7)
      const double s = e + se * e_gh / P.alpha + sed * ed_pq / P.beta;
      // σ(D̂) = 1 where |D̂| > threshold   (eq. 10); switching gain ε + σγ   (eq. 9)
      const double sigma = (d_hat > P.sigma_threshold || d_hat < -P.sigma_threshold) ? 1.0 : 0.0;
      const double gain = P.epsilon + sigma * gamma;
      // U = (1/b)[-(βq/p)(1 + (g/(αh))|e|^(g/h-1)) sig(ė)^(2-p/q) + ẍd - a x2 - D̂ - gain sgn(s)]   (eq. 9)
      const double sgn_s = s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
      const double equivalent = -c_eq * (1.0 + c_rate * e_gh1) * (sed * ed_pq2);
      double cmd = (equivalent + xd_ddot - P.a_nom * x1 - d_hat - gain * sgn_s) / P.b_nom;
      if (P.output_limit_V > 0.0) cmd = cmd > P.output_limit_V ? P.output_limit_V : (cmd < -P.output_limit_V ? -P.output_limit_V : cmd);
      u = cmd;
      u_prev = cmd;
      gamma = g_inf + (gamma - g_inf) * g_decay;  // γ(t+T) = N/k + (γ - N/k) e^(-kT)   (eq. 9, 15)
    }
    if (log_tick) {
      log_theta[logged] = x0;
      log_err[logged] = x0 - xd;
      log_u[logged] = u;
      ++logged;
    }
    if (i >= P.n) break;
    // RK4; stages 2 and 3 at t + h/2, stage 4 at (i + 1) dt, which is the next step's stage 1.
    const double e1 = e_next, e2 = dist(t + half_dt), e4 = dist(static_cast<double>(i + 1) * dt);
    e_next = e4;
    const double k1 = accel(x1, e1);
    const double w2 = x1 + half_dt * k1, k2 = accel(w2, e2);
    const double w3 = x1 + half_dt * k2, k3 = accel(w3, e2);
    const double w4 = x1 + dt * k3, k4 = accel(w4, e4);
    x0 = x0 + sixth_dt * (x1 + 2.0 * w2 + 2.0 * w3 + w4);  // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    x1 = x1 + sixth_dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return {x0, x1, logged};
}

}  // namespace eostab::bare
