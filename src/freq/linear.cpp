#include "eostab/freq/linear.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "common.hpp"

namespace eostab::freq {

namespace {

using cd = std::complex<double>;
using Mat = Eigen::MatrixXd;
using CMat = Eigen::MatrixXcd;
using CVec = Eigen::VectorXcd;
using detail::kTwoPi;

// E1(h) = ∫_0^h e^(ασ) dσ = (e^(αh) - 1)/α, and E2(h) = ∫_0^h E1(σ) dσ = (e^(αh) - 1 - αh)/α².
double e1(double a, double h) { return std::fabs(a * h) < 1e-12 ? h : std::expm1(a * h) / a; }
double e2(double a, double h) {
  const double x = a * h;
  if (std::fabs(x) < 1e-3) return h * h * (0.5 + x / 6.0 + x * x / 24.0 + x * x * x / 120.0);  // series
  return (std::expm1(x) - x) / (a * a);
}

// The pieces of the discrete loop at one (gain factor, total delay).
struct Discrete {
  int n{0};                   ///< whole periods of delay
  bool frac{false};           ///< τ' > 0
  double phi01{0}, phi11{0};  ///< Φ = [[1, phi01], [0, phi11]]
  double ga0{0}, ga1{0};      ///< Γa = Γ(T - τ') (the command u_(k-n))
  double gb0{0}, gb1{0};      ///< Γb = Γ(T) - Γ(T - τ') (the command u_(k-n-1))
  int delay_states{0};        ///< D = n + frac
};

// The controller y = (θ, ω, r, ṙ) -> u as xc+ = Ac xc + Bc y, u = Cu xc + Du y,
// xc = (∫e_θ, ∫e_ω, ω_f of the previous tick): eostab/core/pid.hpp line by line.
struct Controller {
  Eigen::Matrix3d Ac;
  Eigen::Matrix<double, 3, 4> Bc;
  Eigen::RowVector3d Cu;
  Eigen::RowVector4d Du;
};

Controller controller_of(const core::PidParams<double>& c, double T) {
  const double af = T / (c.derivative_filter_s + T);  // ω_f,k = ω_f,k-1 + af (ω_k - ω_f,k-1)
  const double ff = c.rate_feedforward ? 1.0 : 0.0;
  // e_θ = r - θ;  ω_cmd = ff ṙ + kp_θ e_θ + ki_θ Iθ;  e_ω = ω_cmd - ω
  const Eigen::RowVector4d eth(-1.0, 0.0, 1.0, 0.0);
  const Eigen::RowVector4d ew_y(-c.angle_kp, -1.0, c.angle_kp, ff);
  const Eigen::RowVector3d ew_x(c.angle_ki, 0.0, 0.0);
  Controller k;
  k.Ac << 1.0, 0.0, 0.0,         // Iθ+ = Iθ + T e_θ
      T * c.angle_ki, 1.0, 0.0,  // Iω+ = Iω + T e_ω
      0.0, 0.0, 1.0 - af;        // ω_f+ = (1 - af) ω_f + af ω
  k.Bc.row(0) = T * eth;
  k.Bc.row(1) = T * ew_y;
  k.Bc.row(2) << 0.0, af, 0.0, 0.0;
  // u = kp_ω e_ω + ki_ω Iω - kd (ω_f,k - ω_f,k-1)/T,  (ω_f,k - ω_f,k-1)/T = af (ω - ω_f,k-1)/T
  const double kd = c.rate_kd * af / T;
  k.Cu = c.rate_kp * ew_x + Eigen::RowVector3d(0.0, c.rate_ki, kd);
  k.Du = c.rate_kp * ew_y + Eigen::RowVector4d(0.0, -kd, 0.0, 0.0);
  return k;
}

// Γ(h) = ∫_0^h e^(Aσ) dσ B with e^(Aσ) = [[1, E1(σ)], [0, e^(ασ)]], B = (0, b): Γ(h) = b (E2(h), E1(h)).
Discrete discretise(double alpha, double b, double T, double tau) {
  Discrete d;
  d.n = static_cast<int>(std::floor(tau / T + 1e-9));
  double tp = tau - d.n * T;
  if (tp < 1e-9 * T) tp = 0.0;
  d.frac = tp > 0.0;
  d.phi01 = e1(alpha, T);
  d.phi11 = std::exp(alpha * T);
  const double h = T - tp;
  d.ga0 = b * e2(alpha, h);
  d.ga1 = b * e1(alpha, h);
  d.gb0 = b * e2(alpha, T) - d.ga0;
  d.gb1 = b * e1(alpha, T) - d.ga1;
  d.delay_states = d.n + (d.frac ? 1 : 0);
  return d;
}

// Closed-loop X+ = A X + Br (r, ṙ) + forcing, X = (θ, ω, Iθ, Iω, ω_f, u_(k-1) .. u_(k-D));
// u_k = Kx X + Kr (r, ṙ).
struct ClosedLoop {
  Mat A;
  Mat Br;  ///< size x 2
  Eigen::RowVectorXd Kx;
  Eigen::RowVector2d Kr;
};

ClosedLoop closed_loop(const Controller& k, const Discrete& d) {
  const int D = d.delay_states;
  const int ns = 5 + D;
  ClosedLoop cl;
  cl.A = Mat::Zero(ns, ns);
  cl.Br = Mat::Zero(ns, 2);
  cl.Kx = Eigen::RowVectorXd::Zero(ns);
  // u_k in terms of X: Du on (θ, ω), Cu on xc; Du on (r, ṙ) for Kr.
  cl.Kx(0) = k.Du(0);
  cl.Kx(1) = k.Du(1);
  cl.Kx.segment(2, 3) = k.Cu;
  cl.Kr << k.Du(2), k.Du(3);
  // The plant rows: Φ (θ, ω) + Γa u_(k-n) + Γb u_(k-n-1).
  cl.A(0, 0) = 1.0;
  cl.A(0, 1) = d.phi01;
  cl.A(1, 1) = d.phi11;
  const auto add_command = [&](int lag, double g0, double g1) {  // g u_(k - lag)
    if (lag == 0) {
      cl.A.row(0) += g0 * cl.Kx;
      cl.A.row(1) += g1 * cl.Kx;
      cl.Br.row(0) += g0 * cl.Kr;
      cl.Br.row(1) += g1 * cl.Kr;
    } else {
      cl.A(0, 4 + lag) += g0;  // u_(k-lag) is state 5 + lag - 1
      cl.A(1, 4 + lag) += g1;
    }
  };
  add_command(d.n, d.ga0, d.ga1);
  if (d.frac) add_command(d.n + 1, d.gb0, d.gb1);
  // Controller rows: xc+ = Ac xc + Bc (θ, ω, r, ṙ).
  cl.A.block(2, 2, 3, 3) = k.Ac;
  cl.A.block(2, 0, 3, 2) = k.Bc.leftCols(2);
  cl.Br.block(2, 0, 3, 2) = k.Bc.rightCols(2);
  // Delay line: u_(k-1)+ = u_k, u_(k-i-1)+ = u_(k-i).
  if (D >= 1) {
    cl.A.row(5) = cl.Kx;
    cl.Br.row(5) = cl.Kr;
    for (int i = 1; i < D; ++i) cl.A(5 + i, 4 + i) = 1.0;
  }
  // A controller state nothing reads (∫e_θ with ki_θ = 0, ∫e_ω with ki_ω = 0,
  // ω_f with kd = 0) is an unobservable mode: an integrator's eigenvalue 1
  // would mark the loop "marginal" though no signal of the loop ever sees it.
  // Its row is zeroed (eigenvalue 0); responses are unchanged.
  for (int i = 2; i < 5; ++i) {
    bool read = cl.Kx(i) != 0.0;
    for (int r = 0; r < ns && !read; ++r) read = r != i && cl.A(r, i) != 0.0;
    if (!read) {
      cl.A.row(i).setZero();
      cl.Br.row(i).setZero();
    }
  }
  return cl;
}

// Exact forcing of a sinusoidal continuous input W e^(jωt) entering x2' with
// gain β over one period: x_(k+1) += e^(jωkT) Γw W,
// Γw = ∫_0^T e^(A(T-τ)) (0, β) e^(jωτ) dτ = e^(jωT) β ((Iα - I0)/α, Iα),
// I0 = ∫_0^T e^(-jωσ) dσ, Iα = ∫_0^T e^((α - jω)σ) dσ.
std::pair<cd, cd> forcing(double alpha, double beta, double w, double T) {
  const cd jw(0.0, w);
  const cd i0 = (1.0 - std::exp(-jw * T)) / jw;
  const cd ia = (std::exp((alpha - jw) * T) - 1.0) / (alpha - jw);
  cd top;
  if (std::fabs(alpha * T) < 1e-8) {
    // lim (Iα - I0)/α = ∫_0^T σ e^(-jωσ) dσ = (1 - e^(-jωT)(1 + jωT))/ω²
    top = (1.0 - std::exp(-jw * T) * (1.0 + jw * T)) / (w * w);
  } else {
    top = (ia - i0) / alpha;
  }
  const cd e = std::exp(jw * T);
  return {e * beta * top, e * beta * ia};
}

}  // namespace

std::optional<std::string> LinearPidLoop::why_not_linear(const Scenario& sc, const ControllerSpec& c) {
  if (c.params.kind != core::ControllerKind::kPid)
    return "controller " + c.name + " is not a PID (type " + c.type + ")";
  if (c.params.output_limit_V > 0.0) return "controller " + c.name + " has an output limit";
  if (c.params.pid.rate_limit_rad_s > 0.0) return "controller " + c.name + " has a rate limit";
  const FrictionParams& f = sc.friction;
  if (f.model == FrictionModel::kStribeck || f.model == FrictionModel::kLuGre) return "the friction model is nonlinear";
  if (f.model == FrictionModel::kCoulombViscous && f.coulomb_Nm != 0.0) return "the friction has a Coulomb term";
  if (sc.sensors.enabled()) return "the sensors are not ideal";
  if (sc.actuator.enabled()) return "the amplifier is not ideal";
  return std::nullopt;
}

LinearPidLoop::LinearPidLoop(const Scenario& sc, const ControllerSpec& c) {
  if (const auto why = why_not_linear(sc, c)) throw OptionError("controller", "not a linear loop: " + *why);
  const SimulationSpec& s = sc.simulation;
  T_ = static_cast<double>(std::max<long long>(1, std::llround(s.control_period_s / s.dt_s))) * s.dt_s;
  const double bv = sc.friction.model == FrictionModel::kCoulombViscous ? sc.friction.viscous_Nm_s_per_rad : 0.0;
  const double j = sc.actual.inertia_kg_m2;
  alpha_ = sc.actual.a_per_s() - bv / j;
  b_ = sc.actual.b_rad_s2_per_V();
  beta_w_ = bv / j;
  delay_samples_ = s.computation_delay_samples;
  pid_ = c.params.pid;
}

std::complex<double> LinearPidLoop::response(Input input, Output output, double f_hz, double gain_factor,
                                             double added_delay_s) const {
  const double w = kTwoPi * f_hz;
  const cd z = std::polar(1.0, w * T_);
  const Controller k = controller_of(pid_, T_);
  const Discrete d = discretise(alpha_, gain_factor * b_, T_, delay_samples_ * T_ + added_delay_s);
  if (input == Input::kPlantInput) {
    if (d.frac) throw OptionError("added_delay_s", "the broken loop needs a whole-sample delay");
    // P(z) = (zI - Φ)^(-1) Γ (θ, ω per volt at the plant input); K_y(z) = Cu (zI - Ac)^(-1) Bc_y + Du_y;
    // u_c = z^(-n) K_y P u_p, so L = -u_c/u_p = -z^(-n) K_y(z) P(z). Other outputs: per volt of u_p.
    Eigen::Matrix2cd zi_phi;
    zi_phi << z - 1.0, -d.phi01, 0.0, z - d.phi11;
    const Eigen::Vector2cd g(d.ga0, d.ga1);
    const Eigen::Vector2cd p = zi_phi.lu().solve(g);
    const Eigen::Matrix3cd zi_ac = z * Eigen::Matrix3cd::Identity() - k.Ac.cast<cd>();
    const Eigen::Matrix<cd, 3, 2> bcy = k.Bc.leftCols(2).cast<cd>();
    const Eigen::Matrix<cd, 3, 2> xc = zi_ac.lu().solve(bcy);
    const Eigen::RowVector2cd ky = k.Cu.cast<cd>() * xc + k.Du.leftCols(2).cast<cd>();
    const cd u = ky * p;  // the controller's output per volt at the plant input
    const cd uc = std::pow(z, -d.n) * u;
    switch (output) {
      case Output::kLoop: return -uc;
      case Output::kCommand: return u;
      case Output::kAngle:
      case Output::kError: return p(0);
      case Output::kRate: return p(1);
    }
    return {};
  }
  const ClosedLoop cl = closed_loop(k, d);
  const auto ns = cl.A.rows();
  CVec rhs = CVec::Zero(ns);
  cd r(0.0, 0.0);
  switch (input) {
    case Input::kReference: {
      r = 1.0;
      rhs = cl.Br.col(0).cast<cd>() + cd(0.0, w) * cl.Br.col(1).cast<cd>();  // r = 1, ṙ = jω (analytic)
      break;
    }
    case Input::kBaseRate: {
      const auto [g0, g1] = forcing(alpha_, beta_w_, w, T_);
      rhs(0) = g0;
      rhs(1) = g1;
      break;
    }
    case Input::kDisturbance: {
      const auto [g0, g1] = forcing(alpha_, 1.0, w, T_);
      rhs(0) = g0;
      rhs(1) = g1;
      break;
    }
    case Input::kPlantInput: break;
  }
  const CMat m = z * CMat::Identity(ns, ns) - cl.A.cast<cd>();
  const CVec x = m.partialPivLu().solve(rhs);
  switch (output) {
    case Output::kAngle: return x(0);
    case Output::kError: return x(0) - r;
    case Output::kRate: return x(1);
    case Output::kCommand: return (cl.Kx.cast<cd>() * x)(0) + cl.Kr(0) * r + cl.Kr(1) * cd(0.0, w) * r;
    case Output::kLoop: throw OptionError("output", "the loop output needs the plant-input input");
  }
  return {};
}

double LinearPidLoop::spectral_radius(double gain_factor, double added_delay_s) const {
  const Controller k = controller_of(pid_, T_);
  const Discrete d = discretise(alpha_, gain_factor * b_, T_, delay_samples_ * T_ + added_delay_s);
  const ClosedLoop cl = closed_loop(k, d);
  const Eigen::EigenSolver<Mat> es(cl.A, false);
  double r = 0.0;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) r = std::max(r, std::abs(es.eigenvalues()(i)));
  return r;
}

std::optional<double> LinearPidLoop::gain_margin(double max_factor) const {
  if (spectral_radius(1.0) >= 1.0) return std::nullopt;
  double lo = 1.0;
  for (double hi = 1.01; hi <= max_factor * 1.01; hi *= 1.01) {
    if (spectral_radius(hi) >= 1.0) {
      for (int i = 0; i < 60 && hi / lo - 1.0 > 1e-12; ++i) {
        const double mid = std::sqrt(lo * hi);
        (spectral_radius(mid) >= 1.0 ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = hi;
  }
  return std::nullopt;
}

std::optional<double> LinearPidLoop::delay_at_instability_s(double max_delay_s) const {
  if (spectral_radius(1.0, 0.0) >= 1.0) return std::nullopt;
  double lo = 0.0;
  const double step = 0.5 * T_;
  for (double hi = step; hi <= max_delay_s + step; hi += step) {
    if (spectral_radius(1.0, hi) >= 1.0) {
      for (int i = 0; i < 60 && hi - lo > 1e-12 * T_; ++i) {
        const double mid = 0.5 * (lo + hi);
        (spectral_radius(1.0, mid) >= 1.0 ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = hi;
  }
  return std::nullopt;
}

LinearPidLoop::Classical LinearPidLoop::classical_margins() const {
  Classical out;
  const double fs = 1.0 / T_;
  const double f_lo = 1e-4 * fs, f_hi = 0.4999 * fs;
  const int n = 4000;
  std::vector<double> f(n);
  std::vector<cd> l(n);
  for (int i = 0; i < n; ++i) {
    f[i] = f_lo * std::pow(f_hi / f_lo, static_cast<double>(i) / (n - 1));
    l[i] = loop(f[i]);
  }
  const auto bisect = [&](double a, double b, auto g) {  // g changes sign on [a, b]
    double ga = g(a);
    for (int i = 0; i < 80; ++i) {
      const double m = std::sqrt(a * b);
      const double gm = g(m);
      if ((gm > 0) == (ga > 0)) {
        a = m;
        ga = gm;
      } else {
        b = m;
      }
    }
    return std::sqrt(a * b);
  };
  for (int i = 1; i < n; ++i) {
    // Gain crossover: |L| - 1 changes sign.
    const double g0 = std::abs(l[i - 1]) - 1.0, g1 = std::abs(l[i]) - 1.0;
    if ((g0 > 0) != (g1 > 0)) {
      const double fc = bisect(f[i - 1], f[i], [&](double x) { return std::abs(loop(x)) - 1.0; });
      const cd lc = loop(fc);
      double pm = 180.0 + std::arg(lc) * 180.0 / std::numbers::pi;
      pm -= 360.0 * std::round(pm / 360.0);
      if (!out.phase_margin_deg || pm < *out.phase_margin_deg) {
        out.phase_margin_deg = pm;
        out.gain_crossover_hz = fc;
      }
      const double dm = detail::pm_over_wc_s(pm, fc);
      if (pm > 0 && (!out.pm_over_wc_s || dm < *out.pm_over_wc_s)) out.pm_over_wc_s = dm;
    }
    // Phase crossover: Im L changes sign with Re L < 0.
    if ((l[i - 1].imag() > 0) != (l[i].imag() > 0) && l[i - 1].real() < 0 && l[i].real() < 0) {
      const double fp = bisect(f[i - 1], f[i], [&](double x) { return loop(x).imag(); });
      const double mag = std::abs(loop(fp));
      if (mag < 1.0 && (!out.gain_margin_factor || 1.0 / mag < *out.gain_margin_factor)) {
        out.gain_margin_factor = 1.0 / mag;
        out.phase_crossover_hz = fp;
      }
    }
  }
  return out;
}

}  // namespace eostab::freq
