// Simulator: RK4 order, the NDOB closed form (eq. 4), eq. (8) along a
// trajectory, determinism and divergence reporting.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "eostab/analysis/run.hpp"
#include "eostab/core/nftsmc.hpp"
#include "eostab/sim/simulator.hpp"

using namespace eostab;

namespace {
const char* kSimBase = R"(
name = "t"
duration_s = 0.2
[plant]
[reference]
type = "step"
amplitude_rad = 1.0
[simulation]
dt_s = 1e-4
control_period_s = 1e-4
log_period_s = 1e-4
)";

Scenario scenario(const std::string& extra) { return load_scenario_string(std::string(kSimBase) + extra, "<test>"); }
}  // namespace

TEST(Rk4, FourthOrderOnHarmonicOscillator) {
  // x'' = -x, x(0) = 1, x'(0) = 0: x(t) = cos t
  using X = std::array<double, 2>;
  const auto f = [](double, const X& x) { return X{x[1], -x[0]}; };
  const auto err = [&](double h) {
    X x{1.0, 0.0};
    const int n = static_cast<int>(std::lround(2.0 / h));
    for (int i = 0; i < n; ++i) x = rk4_step(f, i * h, x, h);
    return std::fabs(x[0] - std::cos(2.0));
  };
  const double e1 = err(0.1), e2 = err(0.05), e3 = err(0.025);
  EXPECT_NEAR(e1 / e2, 16.0, 0.8);
  EXPECT_NEAR(e2 / e3, 16.0, 0.8);
}

TEST(Rk4, ExactForCubicTimeDependence) {
  // x' = 3 t^2: RK4 (Simpson) integrates a quadratic integrand exactly.
  using X = std::array<double, 1>;
  const auto f = [](double t, const X&) { return X{3.0 * t * t}; };
  X x{0.0};
  for (int i = 0; i < 10; ++i) x = rk4_step(f, i * 0.1, x, 0.1);
  EXPECT_NEAR(x[0], 1.0, 1e-14);
}

// For constant D, D̃ = D - D̂ obeys D̃' = -l D̃ (eq. 4) with D̂(0) = 0, so
// D̃(t) = D e^(-l t). The exact-ZOH discretisation keeps this at every tick.
TEST(Ndob, ConstantDisturbanceErrorDecaysAsExpMinusLt) {
  const Scenario sc = scenario(R"(
[[disturbance]]
type = "constant"
value_rad_s2 = 0.5
[[controller]]
type = "i-nftsmc"
observer_gain = 100.0
)");
  const SimResult r = simulate(sc, sc.controllers[0]);
  ASSERT_FALSE(r.diverged);
  const Trace& t = r.trace;
  int checked = 0;
  for (std::size_t i = 0; i < t.size() && t.t_s[i] <= 0.1; ++i) {
    const double expected = 0.5 * std::exp(-100.0 * t.t_s[i]);
    const double actual = t.d[i] - t.d_hat[i];
    ASSERT_NEAR(actual, expected, 1e-6 * expected) << "t = " << t.t_s[i];
    ++checked;
  }
  EXPECT_EQ(checked, 1001);
  EXPECT_DOUBLE_EQ(t.d_hat[0], 0.0);  // D̂(0) = 0
}

TEST(Ndob, EulerFormConvergesToTheSameDisturbance) {
  const Scenario sc = scenario(R"(
[[disturbance]]
type = "constant"
value_rad_s2 = 0.5
[[controller]]
type = "smc"
observer_discretization = "euler"
)");
  const SimResult r = simulate(sc, sc.controllers[0]);
  // forward Euler of eq. (3): D̃ decays like (1 - lT)^k ≈ e^(-lt) to O(lT)
  const Trace& t = r.trace;
  const std::size_t i = 500;  // t = 0.05 s
  ASSERT_NEAR(t.t_s[i], 0.05, 1e-12);
  const double expected = 0.5 * std::exp(-5.0);
  EXPECT_NEAR(t.d[i] - t.d_hat[i], expected, 0.05 * expected);
  // Forward Euler predicts the rate increment only to O(T), which leaves a
  // steady bias of O(T) (here ~1e-4 relative); the exact-ZOH form has none.
  EXPECT_NEAR(t.d_hat.back(), 0.5, 1e-3 * 0.5);
  Scenario exact = sc;
  exact.controllers[0].params.observer.discretization = core::ObserverDiscretization::kExactZoh;
  // exact form at t = 0.2 s: D̂ = D (1 - e^(-20)) to rounding
  EXPECT_NEAR(simulate(exact, exact.controllers[0]).trace.d_hat.back(), 0.5 * (1.0 - std::exp(-20.0)), 1e-12);
}

// ṡ of eq. (8) against a central finite difference of s along the simulated
// trajectory: from each recorded state, propagate ±h with the held command.
TEST(Nftsmc, SurfaceRateMatchesFiniteDifferenceAlongTrajectory) {
  Scenario sc = load_scenario_string(R"(
name = "fd"
duration_s = 3.0
[reference]
type = "sine"
frequency_rad_s = 0.5
[[disturbance]]
type = "sine"
amplitude_rad_s2 = 0.1
frequency_rad_s = 3.141592653589793
[simulation]
dt_s = 1e-3
control_period_s = 1e-3
[[controller]]
type = "i-nftsmc"
)",
                                     "<test>");
  std::vector<ControlTick> ticks;
  SimOptions opt;
  opt.ticks = &ticks;
  const SimResult r = simulate(sc, sc.controllers[0], opt);
  ASSERT_FALSE(r.diverged);
  const Plant plant(sc.actual, sc.friction, sc.disturbances);
  const core::NftsmcParams<double>& c = sc.controllers[0].params.nftsmc;
  const core::NftsmcExponents<double> x = core::exponents(c);
  int checked = 0;
  for (std::size_t k = 10; k < ticks.size(); k += 37) {
    const ControlTick& tk = ticks[k];
    const double u = tk.status.u_V;
    const double t = tk.t_s;
    const StateVector x0{tk.measurement.theta_rad, tk.measurement.omega_rad_s, 0.0};
    const auto f = [&](double tt, const StateVector& xs) { return plant.derivative(tt, xs, u); };
    const double h = 1e-5;
    const StateVector xp = rk4_step(f, t, x0, h);
    const StateVector xm = rk4_step(f, t, x0, -h);
    const auto s_at = [&](double tt, const StateVector& xs) {
      const core::Reference<double> ref = sc.reference.at(tt);
      return core::nftsmc_surface(c, x, xs[0] - ref.theta_rad, xs[1] - ref.omega_rad_s);
    };
    const double fd = (s_at(t + h, xp) - s_at(t - h, xm)) / (2.0 * h);
    const core::Reference<double> ref = sc.reference.at(t);
    const double e = x0[0] - ref.theta_rad, ed = x0[1] - ref.omega_rad_s;
    if (std::fabs(ed) < 1e-3) continue;  // |ė|^(p/q-1) is not smooth at ė = 0
    const double edd = f(t, x0)[1] - ref.alpha_rad_s2;
    const double analytic = core::nftsmc_surface_rate(c, x, e, ed, edd);  // eq. (8)
    ASSERT_NEAR(fd, analytic, 1e-5 * (1.0 + std::fabs(analytic))) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Simulator, TimeIsAnIntegerStepCountTimesDt) {
  const Scenario sc = scenario("[[controller]]\ntype = \"smc\"\n");
  const SimResult r = simulate(sc, sc.controllers[0]);
  ASSERT_EQ(r.trace.size(), 2001u);  // 0.2 s / 1e-4 + 1
  for (std::size_t i = 0; i < r.trace.size(); ++i) ASSERT_EQ(r.trace.t_s[i], static_cast<double>(i) * 1e-4);
}

TEST(Simulator, ZeroOrderHoldKeepsTheCommandOverTheControlPeriod) {
  Scenario sc = scenario("[[controller]]\ntype = \"smc\"\n");
  sc.simulation.control_period_s = 1e-3;  // 10 integration steps per control tick
  const SimResult r = simulate(sc, sc.controllers[0]);
  for (std::size_t i = 0; i + 1 < 200; ++i) {
    if ((i + 1) % 10 != 0) {
      ASSERT_EQ(r.trace.u_V[i + 1], r.trace.u_V[i]) << i;
    }
  }
}

TEST(Simulator, BitIdenticalRepeatsAndJobCountInvariant) {
  const Scenario sc = load_scenario_string(std::string(kSimBase) + R"(
[[disturbance]]
type = "sine"
amplitude_rad_s2 = 0.1
frequency_rad_s = 3.14159
[friction]
model = "coulomb-viscous"
coulomb_Nm = 0.1
[[controller]]
type = "i-nftsmc"
[[controller]]
type = "smc"
[[controller]]
type = "pid"
)",
                                           "<test>");
  const ScenarioRun a = run_scenario(sc, 1);
  const ScenarioRun b = run_scenario(sc, 2);
  ASSERT_EQ(a.runs.size(), 3u);
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(trace_to_csv(a.runs[i].result.trace), trace_to_csv(b.runs[i].result.trace));
    EXPECT_EQ(a.runs[i].result.trace.theta_rad, b.runs[i].result.trace.theta_rad);
  }
}

TEST(Simulator, DivergenceNamesControllerAndTime) {
  // A rate loop far too stiff for a 10 ms sample period is unstable.
  const Scenario sc = load_scenario_string(R"(
name = "div"
duration_s = 5.0
[reference]
type = "step"
[simulation]
dt_s = 1e-3
control_period_s = 1e-2
divergence_bound_rad = 100.0
[[controller]]
type = "pid"
name = "hot"
rate_kp = 200.0
)",
                                           "<test>");
  const SimResult r = simulate(sc, sc.controllers[0]);
  ASSERT_TRUE(r.diverged);
  EXPECT_GT(r.diverged_time_s, 0.0);
  EXPECT_LT(r.diverged_time_s, 5.0);
  EXPECT_NE(r.message.find("controller hot diverged at t = "), std::string::npos) << r.message;
  // the trace is kept up to the divergence, all finite
  ASSERT_FALSE(r.trace.empty());
  for (double v : r.trace.theta_rad) ASSERT_TRUE(std::isfinite(v));
  EXPECT_LE(r.trace.t_s.back(), r.diverged_time_s);
}

TEST(Plant, DerivedConstantsOfThePaper) {
  const MotorConstants m;  // R = 7.77, Km = 6, Ce = 1.2, Ku = 11, J = 0.6
  EXPECT_NEAR(m.a_per_s(), -6.0 * 1.2 / (0.6 * 7.77), 1e-15);
  EXPECT_NEAR(m.a_per_s(), -1.5444015444, 1e-9);
  EXPECT_NEAR(m.b_rad_s2_per_V(), 14.157014157, 1e-9);
}

TEST(Plant, TorqueDisturbanceEntersAsMinusTdOverJ) {
  MotorConstants m;
  const Plant p(m, FrictionParams{}, {Disturbance{DisturbanceKind::kTorqueConstant, 0.0, 0.3, 0.0, 0.0, 0.0}});
  const StateVector dx = p.derivative(0.0, {0.0, 0.0, 0.0}, 0.0);
  EXPECT_NEAR(dx[1], -0.3 / 0.6, 1e-15);
}

TEST(Plant, CoulombViscousFrictionByHand) {
  FrictionParams f;
  f.model = FrictionModel::kCoulombViscous;
  f.coulomb_Nm = 0.1;
  f.viscous_Nm_s_per_rad = 0.05;
  f.smoothing_rad_s = 0.0;  // discontinuous sign
  const Plant p(MotorConstants{}, f, {});
  EXPECT_NEAR(p.friction_torque_Nm(2.0, 0.0), 0.1 + 0.1, 1e-15);
  EXPECT_NEAR(p.friction_torque_Nm(-2.0, 0.0), -0.2, 1e-15);
  f.smoothing_rad_s = 0.01;
  const Plant q(MotorConstants{}, f, {});
  EXPECT_NEAR(q.friction_torque_Nm(0.01, 0.0), 0.1 * std::tanh(1.0) + 0.0005, 1e-15);
}

TEST(Trace, CsvRoundTripIsBitExact) {
  const Scenario sc = scenario("[[controller]]\ntype = \"i-nftsmc\"\n");
  const SimResult r = simulate(sc, sc.controllers[0]);
  const std::string csv = trace_to_csv(r.trace);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s_rad,d_rad_s2,d_hat_rad_s2,gamma_rad_s2");
  const Trace back = trace_from_csv(csv, "<csv>");
  EXPECT_EQ(back.theta_rad, r.trace.theta_rad);
  EXPECT_EQ(back.u_V, r.trace.u_V);
  EXPECT_EQ(back.gamma, r.trace.gamma);
}
