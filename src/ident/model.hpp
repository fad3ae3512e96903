// eostab identification, internal: the model of include/eostab/ident/identify.hpp
// simulated over a log, templated on the scalar so that the same code gives
// the output (double) and its forward sensitivities (ceres::Jet: one
// derivative per parameter, carried through every RK4 stage).
#pragma once

#include <cmath>
#include <cstddef>

#include "eostab/ident/identify.hpp"

namespace eostab::ident::detail {

/// Indices of the parameter vector. The first kGlobals are shared by all logs;
/// the last two are the initial state of the log being simulated.
enum ParamIndex : int {
  kA = 0,    ///< a [1/s]
  kB = 1,    ///< b [rad/s² per V]
  kC = 2,    ///< c, the Coulomb level [rad/s²]
  kDs = 3,   ///< s - c, the static level's excess over Coulomb [rad/s²]
  kVs = 4,   ///< ωs, the Stribeck velocity [rad/s]
  kD0 = 5,   ///< d0 [rad/s²]
  kTau = 6,  ///< τ [s]
  kW0 = 7,   ///< ω at the first simulated sample [rad/s]
  kTh0 = 8,  ///< θ there [rad]
};
inline constexpr int kGlobals = 7;
inline constexpr int kDims = 9;

/// Beyond these the simulation is declared diverged (a trial point of the
/// solver far from the data), before any value can overflow.
inline constexpr double kRateBound_rad_s = 1e6;
inline constexpr double kAngleBound_rad = 1e9;

template <class T>
struct Params {
  T a, b, c, ds, vs, d0, tau;
};

/// What does not change during a fit.
struct Shape {
  FrictionForm friction{FrictionForm::kNone};
  double phi{1e-3};     ///< φ of tanh(ω/φ)
  bool delay{false};    ///< τ is a parameter (else 0)
};

inline double scalar(double x) noexcept { return x; }
template <class J>
inline double scalar(const J& x) noexcept {
  return x.a;
}

/// ω' = a ω + b u - f(ω) + d0 with the friction form of the shape.
template <class T>
inline T rate_derivative(const Params<T>& p, const Shape& s, const T& w, double u) {
  using std::exp;
  using std::tanh;
  T acc = p.a * w + p.b * u + p.d0;
  if (s.friction == FrictionForm::kCoulomb) {
    acc -= p.c * tanh(w / s.phi);  // c tanh(ω/φ)
  } else if (s.friction == FrictionForm::kCoulombStribeck) {
    const T r = w / p.vs;
    acc -= (p.c + p.ds * exp(-(r * r))) * tanh(w / s.phi);  // (c + (s - c) e^(-(ω/ωs)²)) tanh(ω/φ)
  }
  return acc;
}

/// `n` classic RK4 steps over a piece of length h with the command u held.
/// θ' = ω, so the θ-slopes are the stage rates (as in the simulator).
template <class T>
inline void rk4_piece(const Params<T>& p, const Shape& s, const T& h, double u, int n, T& w, T& th) {
  const T hs = h / static_cast<double>(n);
  const T half = 0.5 * hs;
  const T sixth = hs / 6.0;
  for (int i = 0; i < n; ++i) {
    const T k1 = rate_derivative(p, s, w, u);
    const T w2 = w + half * k1;
    const T k2 = rate_derivative(p, s, w2, u);
    const T w3 = w + half * k2;
    const T k3 = rate_derivative(p, s, w3, u);
    const T w4 = w + hs * k3;
    const T k4 = rate_derivative(p, s, w4, u);
    // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    th = th + sixth * (w + 2.0 * w2 + 2.0 * w3 + w4);
    w = w + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

/// Simulates samples [first, n) from (w0, th0) at `first`, sample period
/// `period`, `substeps` RK4 steps per piece. The command u[k]
/// is held over [t_k, t_k+1) and reaches the axis τ later: with τ = m T + δ
/// (0 <= δ < T), interval k sees u[k-m-1] for its first δ and u[k-m] for the
/// rest, integrated as two pieces, so the output is exact for the held command
/// and differentiable in τ (the command before sample 0 is u_before; the
/// fit starts past the longest delay, so it never needs it). Returns false when
/// the state leaves the bounds (the outputs after that are not written).
template <class T>
bool simulate(const Params<T>& p, const Shape& s, double period, int substeps, const double* u, std::size_t n,
              std::size_t first, const T& w0, const T& th0, T* w_out, T* th_out, double u_before = 0.0) {
  long m = 0;
  T delta = T(0.0);
  if (s.delay) {
    m = static_cast<long>(std::floor(scalar(p.tau) / period));
    if (m < 0) m = 0;
    delta = p.tau - static_cast<double>(m) * period;
  }
  const auto u_at = [&](long j) { return j < 0 ? u_before : u[static_cast<std::size_t>(j)]; };
  T w = w0;
  T th = th0;
  w_out[first] = w;
  th_out[first] = th;
  const T full = T(period);
  const T rest = full - delta;
  for (std::size_t k = first; k + 1 < n; ++k) {
    const long kk = static_cast<long>(k);
    if (s.delay) {
      rk4_piece(p, s, delta, u_at(kk - m - 1), substeps, w, th);
      rk4_piece(p, s, rest, u_at(kk - m), substeps, w, th);
    } else {
      rk4_piece(p, s, full, u[k], substeps, w, th);
    }
    const double ws = scalar(w), ts = scalar(th);
    if (!(std::fabs(ws) <= kRateBound_rad_s) || !(std::fabs(ts) <= kAngleBound_rad)) return false;
    w_out[k + 1] = w;
    th_out[k + 1] = th;
  }
  return true;
}

}  // namespace eostab::ident::detail
