// Test signals: chirp phase and derivatives, Schroeder multisines, m-sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>
#include <numbers>
#include <numeric>

#include "eostab/signal/signals.hpp"

using namespace eostab::signal;

namespace {
// Central differences of x(t) for the first two derivatives.
Sample3 numeric(const auto& f, double t, double h) {
  const double xm = f(t - h).value, x0 = f(t).value, xp = f(t + h).value;
  return {x0, (xp - xm) / (2 * h), (xp - 2 * x0 + xm) / (h * h)};
}
}  // namespace

TEST(Chirp, DerivativesMatchFiniteDifferences) {
  for (ChirpSweep sw : {ChirpSweep::kLinear, ChirpSweep::kLogarithmic}) {
    const Chirp c{0.3, 0.5, 20.0, 8.0, sw};
    for (double t : {0.37, 2.0, 5.55, 7.9, 9.0}) {
      const Sample3 a = c.at(t);
      const Sample3 n = numeric([&](double s) { return c.at(s); }, t, 1e-5);
      EXPECT_NEAR(a.rate, n.rate, 1e-6 * (1 + std::fabs(a.rate))) << t;
      EXPECT_NEAR(a.accel, n.accel, 1e-4 * (1 + std::fabs(a.accel))) << t;
    }
  }
}

TEST(Chirp, InstantaneousFrequencyIsThePhaseRate) {
  const Chirp lin{1.0, 1.0, 11.0, 10.0, ChirpSweep::kLinear};
  // f(5) = 1 + 10·5/10 = 6 Hz; φ(10) = 2π (10 + 10·100/20) = 2π·60
  EXPECT_DOUBLE_EQ(lin.frequency_hz(5.0), 6.0);
  EXPECT_NEAR(lin.phase_rad(10.0), 2 * std::numbers::pi * 60.0, 1e-9);
  const Chirp lg{1.0, 1.0, 100.0, 10.0, ChirpSweep::kLogarithmic};
  EXPECT_NEAR(lg.frequency_hz(5.0), 10.0, 1e-12);  // the geometric mean at mid-sweep
  // φ(T) = 2π f0 T (k - 1)/ln k = 2π·10·99/ln 100
  EXPECT_NEAR(lg.phase_rad(10.0), 2 * std::numbers::pi * 10.0 * 99.0 / std::log(100.0), 1e-9);
  // After the sweep: f1 with a continuous phase.
  EXPECT_NEAR(lg.phase_rad(10.5) - lg.phase_rad(10.0), 2 * std::numbers::pi * 100.0 * 0.5, 1e-7);
}

TEST(Multisine, PeriodicRmsAndLowCrestFactor) {
  const double period = 10.0;
  const Multisine m = schroeder_multisine(0.1, 20.0, 25, period, 0.5);
  ASSERT_GE(m.tones.size(), 20u);
  for (const Tone& t : m.tones) {
    const double k = t.frequency_hz * period;
    EXPECT_NEAR(k, std::round(k), 1e-9);  // on the grid k/P
  }
  for (double t : {0.3, 1.7, 4.2}) EXPECT_NEAR(m.at(t).value, m.at(t + period).value, 1e-9);
  // RMS over one period = 0.5 (the lines are orthogonal on the grid)
  const int n = 20000;
  double sq = 0;
  for (int i = 0; i < n; ++i) sq += std::pow(m.at(period * i / n).value, 2);
  EXPECT_NEAR(std::sqrt(sq / n), 0.5, 1e-9);
  // Against all lines in phase (cosines: crest factor sqrt(2K) at t = 0) and
  // against Schroeder's phases alone, which suit consecutive harmonics only.
  Multisine aligned = m, schroeder = m;
  const double kk = static_cast<double>(m.tones.size());
  for (std::size_t i = 0; i < m.tones.size(); ++i) {
    aligned.tones[i].phase_rad = std::numbers::pi / 2;
    schroeder.tones[i].phase_rad = -std::numbers::pi * static_cast<double>(i + 1) * static_cast<double>(i) / kk;
  }
  const double cf = crest_factor(m, period, n);
  EXPECT_NEAR(crest_factor(aligned, period, n), std::sqrt(2.0 * kk), 1e-6);
  EXPECT_LT(cf, 2.7);
  EXPECT_LT(cf, crest_factor(schroeder, period, n) - 0.5);
  const Sample3 a = m.at(1.234);
  const Sample3 d = numeric([&](double s) { return m.at(s); }, 1.234, 1e-5);
  EXPECT_NEAR(a.rate, d.rate, 1e-5 * (1 + std::fabs(a.rate)));
}

TEST(Prbs, EveryOrderIsMaximumLength) {
  for (int order = 2; order <= 22; ++order) {
    const std::uint64_t period = prbs_period(order);
    const std::vector<int> x = prbs(order, static_cast<std::size_t>(2 * period));
    // Periodic with 2^n - 1 and with no shorter period dividing it (the period of
    // an LFSR sequence divides 2^n - 1 only when maximal or shorter: check the run).
    for (std::size_t i = 0; i < period; ++i) ASSERT_EQ(x[i], x[i + period]) << order;
    // One period holds 2^(n-1) ones: balance.
    const long ones = std::count(x.begin(), x.begin() + static_cast<long>(period), 1);
    EXPECT_EQ(ones, 1L << (order - 1)) << order;
    // Two-valued circular autocorrelation: N at lag 0, -1 at every other lag
    // (tested at a few lags), which only a maximum-length sequence has.
    for (std::uint64_t lag : {std::uint64_t{1}, std::uint64_t{2}, period / 3, period - 1}) {
      if (lag == 0 || lag >= period) continue;
      long r = 0;
      for (std::size_t i = 0; i < period; ++i) r += x[i] * x[(i + lag) % period];
      EXPECT_EQ(r, -1) << "order " << order << " lag " << lag;
    }
  }
}

TEST(Prbs, HigherOrdersHaveTheirFullPeriod) {
  // 23 and 24 (8.4 M and 16.8 M values): the first `order` values recur after
  // 2^n - 1, so the period divides 2^n - 1; with 2^(n-1) ones in those 2^n - 1
  // values it cannot be a proper divisor (the quotient would be an odd
  // divisor of 2^(n-1)), so the sequence is maximum-length.
  for (int order : {23, 24}) {
    const std::uint64_t period = prbs_period(order);
    const std::vector<int> x = prbs(order, static_cast<std::size_t>(period + order));
    for (int i = 0; i < order; ++i) EXPECT_EQ(x[static_cast<std::size_t>(i)], x[period + static_cast<std::size_t>(i)]);
    const long ones = std::count(x.begin(), x.begin() + static_cast<long>(period), 1);
    EXPECT_EQ(ones, 1L << (order - 1));
  }
  EXPECT_THROW((void)prbs(1, 4), eostab::OptionError);
  EXPECT_THROW((void)prbs(kMaxPrbsOrder + 1, 4), eostab::OptionError);
}

namespace {

// eq. M1: the trailing moving RMS, against closed forms and a direct sum.
TEST(MovingRms, ClosedFormsAndTheDirectSum) {
  using eostab::signal::moving_rms;
  // a ±A square wave (a switching command): A once the window is full, and from the first sample
  std::vector<double> sq(1000);
  for (std::size_t k = 0; k < sq.size(); ++k) sq[k] = (k % 2 == 0 ? 2.5 : -2.5);
  for (double r : moving_rms(sq, 20)) EXPECT_DOUBLE_EQ(r, 2.5);
  // A sin over a window of whole periods: A/sqrt(2)
  const std::size_t period = 40;
  std::vector<double> s(4000);
  for (std::size_t k = 0; k < s.size(); ++k)
    s[k] = 0.3 * std::sin(2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(period));
  const std::vector<double> r = moving_rms(s, 2 * period);
  for (std::size_t k = 2 * period - 1; k < s.size(); ++k) EXPECT_NEAR(r[k], 0.3 / std::sqrt(2.0), 1e-13) << k;
  // the direct sum of eq. M1 at every sample, on a ramp with a large offset (round-off of the sliding sum)
  std::vector<double> x(5000);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = 1e3 + 1e-3 * static_cast<double>(k % 97);
  const std::vector<double> m = moving_rms(x, 33);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const std::size_t n = std::min<std::size_t>(33, k + 1);
    double sum = 0;
    for (std::size_t j = k + 1 - n; j <= k; ++j) sum += x[j] * x[j];
    EXPECT_NEAR(m[k], std::sqrt(sum / static_cast<double>(n)), 1e-12 * m[k]) << k;
  }
  // a non-finite sample: NaN while it is in the window, finite after
  std::vector<double> g(10, 1.0);
  g[3] = std::numeric_limits<double>::infinity();
  const std::vector<double> gr = moving_rms(g, 3);
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (k >= 3 && k <= 5) EXPECT_TRUE(std::isnan(gr[k])) << k;
    else EXPECT_DOUBLE_EQ(gr[k], 1.0) << k;
  }
  EXPECT_TRUE(moving_rms({}, 5).empty());
}

}  // namespace
