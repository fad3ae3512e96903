// eostab theory: the reaching-time bound with the factor ρ(ė) kept, the
// sliding-phase time of surface (7) and the paper's implied bound
// (docs/theory.md derives each).
#include <algorithm>
#include <cmath>

#include "eostab/theory/theory.hpp"

namespace eostab::theory {

double sliding_time(double alpha, double beta, double gh, double pq, double e_abs_rad, double from_abs_rad) {
  if (!(alpha > 0) || !(beta > 0) || !(gh > 0) || !(pq > 1) || !(e_abs_rad >= 0) || !(from_abs_rad >= 0))
    throw TheoryError("sliding_time: needs alpha > 0, beta > 0, g/h > 0, p/q > 1, |e| >= 0");
  if (from_abs_rad > 0) {
    if (from_abs_rad >= e_abs_rad) return 0.0;
    return sliding_time(alpha, beta, gh, pq, e_abs_rad) - sliding_time(alpha, beta, gh, pq, from_abs_rad);
  }
  if (e_abs_rad == 0) return 0.0;
  // x = E u^m with m = 1/(1 − q/p): dx/(β(x + x^gh/α))^(q/p)
  //   = m E^(1−q/p) β^(−q/p) (1 + (E u^m)^(gh−1)/α)^(−q/p) du   (the u powers cancel exactly)
  const double qp = 1.0 / pq;
  const double m = 1.0 / (1.0 - qp);
  const double scale = m * std::pow(e_abs_rad, 1.0 - qp) * std::pow(beta, -qp);
  const auto integrand = [&](double u) {
    const double x = e_abs_rad * std::pow(u, m);
    // (1 + x^(gh−1)/α) written as (x + x^gh/α)/x, finite at x = 0 for gh >= 1
    const double ratio = gh >= 1.0 ? 1.0 + std::pow(x, gh - 1.0) / alpha
                                   : (x > 0 ? 1.0 + std::pow(x, gh - 1.0) / alpha : HUGE_VAL);
    return std::isinf(ratio) ? 0.0 : std::pow(ratio, -qp);
  };
  // Composite 3-point Gauss-Legendre on [0, 1].
  constexpr int kPanels = 2000;
  const double node = std::sqrt(0.6) / 2.0;
  const double h = 1.0 / kPanels;
  double sum = 0;
  for (int i = 0; i < kPanels; ++i) {
    const double c = (i + 0.5) * h;
    sum += (5.0 * integrand(c - node * h) + 8.0 * integrand(c) + 5.0 * integrand(c + node * h)) / 18.0;
  }
  return scale * sum * h;
}

double sliding_time_bound(double beta, double pq, double e_abs_rad) noexcept {
  // T_s <= ∫_0^E (βx)^(−q/p) dx = β^(−q/p) E^(1−q/p)/(1 − q/p)
  const double qp = 1.0 / pq;
  return std::pow(beta, -qp) * std::pow(e_abs_rad, 1.0 - qp) / (1.0 - qp);
}

double paper_reaching_time(double s0, double epsilon) noexcept { return std::fabs(s0) / epsilon; }

namespace {

double sig_pow(double x, double r) { return x >= 0 ? std::pow(x, r) : -std::pow(-x, r); }

}  // namespace

ReachingBound reaching_bound(const ReachingInput& in) {
  ReachingBound B;
  const double gh = static_cast<double>(in.g) / in.h;
  const double pq = static_cast<double>(in.p) / in.q;
  const double r = 2.0 - pq;  // exponent of sig(ė)^(2−p/q) in law (9)
  // s(0) = e + sig(e)^(g/h)/α + sig(ė)^(p/q)/β   (eq. 7)
  B.s0 = in.e0_rad + sig_pow(in.e0_rad, gh) / in.alpha + sig_pow(in.e_dot0_rad_s, pq) / in.beta;
  if (B.s0 == 0.0) {
    B.available = true;
    B.e_bound_rad = std::fabs(in.e0_rad);
    return B;
  }
  // Mirror so that s(0) < 0 (the law is odd): ẽ = −sgn(s0) e, w = dẽ/dt.
  const double sgn = B.s0 > 0 ? 1.0 : -1.0;
  const double et0 = -sgn * in.e0_rad;
  const double w0 = -sgn * in.e_dot0_rad_s;
  const double target = std::fabs(B.s0);
  const double c_min = in.beta * in.q / in.p;         // (βq/p)(1 + G), G >= 0
  const double g_coef = in.g / (in.alpha * in.h);     // G(e) = (g/(αh)) |e|^(g/h−1)
  const double rho_coef = in.p / (in.beta * in.q);    // ρ(ė) = (p/(βq)) |ė|^(p/q−1)
  const double l = in.observer_gain_per_s;
  // K(t) − D̄(t), the margin of the gain over the bound on |D̃|.
  const auto margin = [&](double t) {
    double K = in.epsilon;
    if (in.gamma_on && t >= in.gamma_from_s) {
      const double ekt = std::exp(-in.k_per_s * t);
      K += in.f_rad_s2 * ekt + (in.n_rad_s3 / in.k_per_s) * (1.0 - ekt);
    }
    const double dbar = l > 0 ? in.dtilde0_rad_s2 * std::exp(-l * t) + (in.ddot_max_rad_s3 / l) * (1.0 - std::exp(-l * t))
                              : in.dtilde0_rad_s2 + in.ddot_max_rad_s3 * t;
    return K - dbar;
  };
  // |ẽ| <= E(Y) = max(max(ẽ0, 0), −(ẽ0 + Y)), Y = ∫y (docs/theory.md)
  const auto e_bound = [&](double Y) { return std::max(std::max(et0, 0.0), -(et0 + Y)); };
  // Comparison ODE: ẏ = M(t) − c_max(E) y^r (y >= 0), M(t) + c_min |y|^r (y < 0);
  // Ẏ = y; İ = ρ(max(y, 0)) M(t).
  struct X {
    double y, Y, I;
  };
  const auto f = [&](double t, const X& x) {
    const double M = margin(t);
    const double c_max = c_min * (1.0 + g_coef * std::pow(e_bound(x.Y), gh - 1.0));
    const double yd = x.y >= 0 ? M - c_max * std::pow(x.y, r) : M + c_min * std::pow(-x.y, r);
    const double yp = std::max(x.y, 0.0);
    return X{yd, x.y, rho_coef * std::pow(yp, pq - 1.0) * M};
  };
  // RK4 at step_s, with steps ten times finer over the first 100 steps (where
  // y leaves 0 and y^r is steepest). Time is a step count (DESIGN 12).
  const double hc = in.step_s;
  const double hf = hc / 10.0;
  constexpr long long kFine = 1000;  // fine steps = 100 coarse ones
  X x{w0, 0.0, 0.0};
  B.min_margin_rad_s2 = margin(0.0);
  double e_max = e_bound(0.0);  // the bound on |e| over the whole reaching phase
  const auto steps = kFine + static_cast<long long>(std::ceil(std::max(0.0, in.horizon_s - kFine * hf) / hc));
  for (long long i = 0; i < steps; ++i) {
    const bool fine = i < kFine;
    const double h = fine ? hf : hc;
    const double t = fine ? static_cast<double>(i) * hf : kFine * hf + static_cast<double>(i - kFine) * hc;
    const X k1 = f(t, x);
    const X k2 = f(t + h / 2, {x.y + h / 2 * k1.y, x.Y + h / 2 * k1.Y, x.I + h / 2 * k1.I});
    const X k3 = f(t + h / 2, {x.y + h / 2 * k2.y, x.Y + h / 2 * k2.Y, x.I + h / 2 * k2.I});
    const X k4 = f(t + h, {x.y + h * k3.y, x.Y + h * k3.Y, x.I + h * k3.I});
    x.y += h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
    x.Y += h / 6 * (k1.Y + 2 * k2.Y + 2 * k3.Y + k4.Y);
    x.I += h / 6 * (k1.I + 2 * k2.I + 2 * k3.I + k4.I);
    const double t1 = fine ? static_cast<double>(i + 1) * hf : kFine * hf + static_cast<double>(i + 1 - kFine) * hc;
    B.min_margin_rad_s2 = std::min(B.min_margin_rad_s2, margin(t1));
    e_max = std::max(e_max, e_bound(x.Y));
    if (!(B.min_margin_rad_s2 > 0)) {
      B.why = "the gain condition K(t) > D̄(t) fails at t = " + std::to_string(t1) + " s";
      return B;
    }
    if (x.I >= target) {
      B.available = true;
      B.time_s = t1;  // the end of the step: an upper bound on the crossing
      B.e_bound_rad = e_max;
      return B;
    }
  }
  B.why = "s = 0 not reached by the comparison within " + std::to_string(in.horizon_s) + " s";
  return B;
}

}  // namespace eostab::theory
