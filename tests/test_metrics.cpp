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

namespace {
// y(t) = y0 + (yf - y0)(1 - e^(-(t - t_step)/τ)) after t_step, y0 before; reference y0 -> yf at t_step.
Trace delayed_first_order(double y0, double yf, double t_step, double tau, double duration, double dt) {
  Trace t;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i <= n; ++i) {
    const double ti = i * dt;
    const double y = ti < t_step ? y0 : y0 + (yf - y0) * (1.0 - std::exp(-(ti - t_step) / tau));
    const double r = ti < t_step ? y0 : yf;
    t.t_s.push_back(ti);
    t.theta_rad.push_back(y);
    t.theta_ref_rad.push_back(r);
    t.error_rad.push_back(y - r);
    for (auto* v : {&t.omega_rad_s, &t.u_V, &t.s, &t.d, &t.d_hat, &t.gamma}) v->push_back(0.0);
  }
  return t;
}
}  // namespace

TEST(StepMetrics, TimesAreFromTheStepInstantAndInterpolated) {
  // A step at t = 1 s found in the reference: rise τ ln 9 and settling τ ln 50 counted
  // from t = 1 s (not from the first sample), and interpolated between samples of 10 ms:
  // the crossing of 1 - e^(-x/τ) lies within the chord's error h²/(8τ²)·(value) of the
  // true instant, far below one sample.
  const double tau = 0.5, h = 0.01;
  const Trace t = delayed_first_order(0.0, 1.0, 1.0, tau, 8.0, h);
  const Metrics m = compute_metrics(t, MetricsOptions{});
  ASSERT_TRUE(m.step_time_s && m.rise_time_s && m.settling_time_s && m.peak_rad && m.undershoot_pct);
  EXPECT_DOUBLE_EQ(*m.step_time_s, 1.0);
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(9.0), 1e-4);
  EXPECT_NEAR(*m.settling_time_s, tau * std::log(50.0), 1e-4);
  EXPECT_EQ(*m.overshoot_pct, 0.0);
  EXPECT_EQ(*m.undershoot_pct, 0.0);
  EXPECT_DOUBLE_EQ(*m.peak_rad, 1.0 - std::exp(-7.0 / tau));  // max Δy, at the last sample
  EXPECT_DOUBLE_EQ(*m.peak_time_s, 7.0);
  EXPECT_NEAR(*m.steady_state_error_rad, -std::exp(-7.0 / tau), 1e-15);  // y - yf at the last sample
  // Without interpolation the settling time would be a multiple of h; with it, it is not.
  EXPECT_GT(std::fabs(*m.settling_time_s / h - std::round(*m.settling_time_s / h)), 1e-3);
}

TEST(StepMetrics, NegativeStepFromANonZeroStartIsUnsignedAndRelative) {
  // 0.4 -> -0.2 rad (step -0.6): the same first-order shape mirrored.
  const double tau = 0.25;
  const Trace t = delayed_first_order(0.4, -0.2, 0.5, tau, 5.0, 1e-3);
  const Metrics m = compute_metrics(t, MetricsOptions{});
  ASSERT_TRUE(m.rise_time_s && m.settling_min_rad && m.settling_max_rad);
  EXPECT_DOUBLE_EQ(*m.initial_value_rad, 0.4);
  EXPECT_DOUBLE_EQ(*m.final_value_rad, -0.2);
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(9.0), 1e-6);
  EXPECT_NEAR(*m.settling_time_s, tau * std::log(50.0), 1e-6);
  EXPECT_GT(*m.peak_rad, 0.0);  // unsigned: |Δy| in the step's direction
  EXPECT_NEAR(*m.peak_rad, 0.6 * (1.0 - std::exp(-4.5 / tau)), 1e-12);
  // Settling min/max: from the first sample at 90 % on: min is the last sample, max the first past 90 %.
  EXPECT_LE(*m.settling_max_rad, 0.4 - 0.9 * 0.6);
  EXPECT_DOUBLE_EQ(*m.settling_min_rad, t.theta_rad.back());
}

TEST(StepMetrics, RiseLimitsStepTimeAndInitialValueAreHonoured) {
  const double tau = 0.5;
  const Trace t = delayed_first_order(0.0, 1.0, 1.0, tau, 8.0, 1e-3);
  MetricsOptions o;
  o.rise_low = 0.05;
  o.rise_high = 0.95;
  const Metrics a = compute_metrics(t, o);
  EXPECT_NEAR(*a.rise_time_s, tau * std::log(0.95 / 0.05), 1e-5);  // ln((1-0.05)/(1-0.95))
  // An initial value of 0.2: the step is 0.8, the 10 % level 0.28 and 90 % 0.92 of y.
  MetricsOptions b;
  b.initial_value_rad = 0.2;
  const Metrics mb = compute_metrics(t, b);
  EXPECT_DOUBLE_EQ(*mb.initial_value_rad, 0.2);
  EXPECT_NEAR(*mb.rise_time_s, tau * (std::log(1.0 / 0.08) - std::log(1.0 / 0.72)), 1e-5);
  // The undershoot: y starts 0.2 below y0, i.e. 25 % of the step against its direction.
  EXPECT_NEAR(*mb.undershoot_pct, 25.0, 1e-9);
  // A step time given: 2 s. y0 is y(2 s), times count from 2 s.
  MetricsOptions c;
  c.step_time_s = 2.0;
  const Metrics mc = compute_metrics(t, c);
  const double y2 = 1.0 - std::exp(-1.0 / tau);
  EXPECT_DOUBLE_EQ(*mc.initial_value_rad, t.theta_rad[2000]);
  EXPECT_NEAR(*mc.initial_value_rad, y2, 1e-12);
  // From y0 = y(2 s) the rest of a first-order response is again one: |y - 1| = e^(-(t-1)/τ)
  // falls below 0.02 (1 - y0) = 0.02 e^(-1/τ) at t - 2 = τ ln 50, and the 10-90 % rise is τ ln 9.
  EXPECT_NEAR(*mc.settling_time_s, tau * std::log(50.0), 1e-5);
  EXPECT_NEAR(*mc.rise_time_s, tau * std::log(9.0), 1e-5);
}

TEST(StepMetrics, CommandAndObserverMetricsAreUndefinedWithoutTheirColumns) {
  const Trace t = delayed_first_order(0.0, 1.0, 0.0, 0.5, 3.0, 1e-3);
  MetricsOptions o;
  o.have_command = false;
  o.have_observer = false;
  const Metrics m = compute_metrics(t, o);
  EXPECT_TRUE(std::isnan(m.logged_u_tv_V_per_s) && std::isnan(m.control_rms_V) && std::isnan(m.max_abs_u_V));
  EXPECT_TRUE(std::isnan(m.max_observer_error));
  EXPECT_TRUE(std::isfinite(m.iae));
}
