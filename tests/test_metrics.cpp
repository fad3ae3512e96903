// Metrics on synthetic signals with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "eostab/analysis/metrics.hpp"

using namespace eostab;

namespace {
// A trace whose θ is y(t), reference r(t) = final value 1 from t = 0.
template <class F>
Trace make(F y, double duration, double dt, double ref = 1.0) {
  Trace t;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i <= n; ++i) {
    const double ti = i * dt;
    t.t_s.push_back(ti);
    t.theta_rad.push_back(y(ti));
    t.theta_ref_rad.push_back(ref);
    t.error_rad.push_back(y(ti) - ref);
    t.omega_rad_s.push_back(0);
    t.u_V.push_back(0);
    t.s.push_back(0);
    t.d.push_back(0);
    t.d_hat.push_back(0);
    t.gamma.push_back(0);
  }
  return t;
}
}  // namespace

TEST(Metrics, FirstOrderStep) {
  // y = 1 - e^(-t/τ): rise 10-90 % = τ ln 9, settling (2 %) = τ ln 50, no overshoot
  const double tau = 0.5, dt = 1e-4;
  const Trace t = make([&](double x) { return 1.0 - std::exp(-x / tau); }, 10.0, dt);
  MetricsOptions o;
  o.convergence_threshold_rad = 1e-3;
  const Metrics m = compute_metrics(t, o);
  ASSERT_TRUE(m.rise_time_s && m.settling_time_s && m.overshoot_pct && m.convergence_time_s);
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(9.0), 2 * dt);
  EXPECT_NEAR(*m.settling_time_s, tau * std::log(50.0), 2 * dt);
  EXPECT_EQ(*m.overshoot_pct, 0.0);
  EXPECT_NEAR(*m.convergence_time_s, tau * std::log(1000.0), 2 * dt);
  // IAE = ∫ e^(-t/τ) = τ (1 - e^(-T/τ)); ISE = τ/2 (1 - e^(-2T/τ)); ITAE = τ² (1 - (1 + T/τ) e^(-T/τ))
  EXPECT_NEAR(m.iae, tau * (1 - std::exp(-20.0)), 1e-8);
  EXPECT_NEAR(m.ise, tau / 2 * (1 - std::exp(-40.0)), 1e-8);
  EXPECT_NEAR(m.itae, tau * tau * (1 - 21.0 * std::exp(-20.0)), 1e-8);
  EXPECT_NEAR(m.max_abs_error_rad, std::exp(-5.0 / tau), 1e-12);  // after the 5 s transient window
}

TEST(Metrics, UnderdampedSecondOrderOvershootAndPeak) {
  // y = 1 - e^(-ζωt)(cos ωd t + ζ/√(1-ζ²) sin ωd t); overshoot = 100 e^(-ζπ/√(1-ζ²)), peak at π/ωd
  const double z = 0.3, w = 2.0, wd = w * std::sqrt(1 - z * z), dt = 1e-4;
  const Trace t = make(
      [&](double x) {
        return 1.0 - std::exp(-z * w * x) * (std::cos(wd * x) + z / std::sqrt(1 - z * z) * std::sin(wd * x));
      },
      20.0, dt);
  const Metrics m = compute_metrics(t, MetricsOptions{});
  EXPECT_NEAR(*m.overshoot_pct, 100.0 * std::exp(-z * M_PI / std::sqrt(1 - z * z)), 1e-4);
  EXPECT_NEAR(*m.peak_time_s, M_PI / wd, 2 * dt);
  EXPECT_NEAR(*m.peak_rad, 1.0 + std::exp(-z * M_PI / std::sqrt(1 - z * z)), 1e-6);
}

TEST(Metrics, SettlingBandIsConfigurable) {
  const double dt = 1e-4;
  const Trace t = make([](double x) { return 1.0 - std::exp(-x); }, 10.0, dt);
  MetricsOptions o;
  o.settling_band = 0.05;
  EXPECT_NEAR(*compute_metrics(t, o).settling_time_s, std::log(20.0), 2 * dt);
}

TEST(Metrics, NeverSettlingGivesNoSettlingTime) {
  const Trace t = make([](double x) { return 0.5 * x / 10.0; }, 10.0, 1e-3);
  const Metrics m = compute_metrics(t, MetricsOptions{});
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_FALSE(m.rise_time_s.has_value());  // never reaches 90 %
  EXPECT_FALSE(m.convergence_time_s.has_value());
}

TEST(Metrics, LoggedTotalVariationPerSecond) {
  Trace t = make([](double) { return 1.0; }, 1.0, 1e-3);
  for (std::size_t i = 0; i < t.size(); ++i) t.u_V[i] = (i % 2) ? 1.0 : -1.0;
  const Metrics m = compute_metrics(t, MetricsOptions{});
  // 1000 jumps of 2 V over 1 s
  EXPECT_NEAR(m.logged_u_tv_V_per_s, 2000.0, 1e-9);
  EXPECT_NEAR(m.control_rms_V, 1.0, 1e-12);
  EXPECT_EQ(m.max_abs_u_V, 1.0);
}

TEST(Metrics, ObserverErrorAndRmsAfterTransientOnly) {
  Trace t = make([](double x) { return 1.0 + (x < 5.0 ? 1.0 : 0.01 * std::sin(x)); }, 10.0, 1e-3);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t.d[i] = 1.0;
    t.d_hat[i] = t.t_s[i] < 5.0 ? 0.0 : 0.999;
  }
  MetricsOptions o;
  o.step_response = false;
  o.transient_s = 5.0;
  const Metrics m = compute_metrics(t, o);
  EXPECT_NEAR(m.max_observer_error, 1e-3, 1e-12);
  EXPECT_LE(m.max_abs_error_rad, 0.01);
  EXPECT_FALSE(m.settling_time_s.has_value());
}
