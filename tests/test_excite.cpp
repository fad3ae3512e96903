// Excitation signals (eostab/ident/excite.hpp): the PRBS design (hold from
// the band's top, order from the period), the multisine's peak, period and
// power, seeds, periods, and every bad option named by its flag.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "eostab/ident/excite.hpp"
#include "eostab/sim/scenario.hpp"

using namespace eostab;

namespace {
std::string error_of(const ident::ExciteOptions& o) {
  try {
    (void)ident::make_excitation(o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Excite, PrbsDesignFromBandAndLength) {
  // 60 s at 1 kHz, band 0.1..20 Hz: the hold may be at most floor(0.443 · 1000/20) = 22
  // samples. Orders 12 (4095 chips × 14 = 57330 samples) and 13 (8191 × 7 = 57337)
  // fill the 60 s best; within 1 % of each other, the longer hold wins: order 12, hold 14.
  ident::ExciteOptions o;
  const ident::Excitation x = ident::make_excitation(o);
  EXPECT_EQ(x.prbs_order, 12);
  EXPECT_EQ(x.hold_samples, 14);
  ASSERT_EQ(x.u_V.size(), 57330u);
  EXPECT_DOUBLE_EQ(x.period_s, 57.33);
  EXPECT_DOUBLE_EQ(x.band_hi_hz, 0.443 * 1000.0 / 14.0);
  EXPECT_DOUBLE_EQ(x.band_lo_hz, 1.0 / 57.33);
  const std::vector<int> seq = signal::prbs(12, 4095);
  std::size_t plus = 0;
  for (std::size_t k = 0; k < x.u_V.size(); ++k) {
    ASSERT_EQ(x.u_V[k], 0.5 * seq[k / 14]) << k;
    plus += x.u_V[k] > 0.0 ? 1 : 0;
    EXPECT_EQ(x.t_s[k], static_cast<double>(k) / 1000.0);
  }
  EXPECT_EQ(plus, 2048u * 14u);  // an m-sequence holds 2^(n-1) ones per period
  EXPECT_DOUBLE_EQ(x.rms_V, 0.5);
  EXPECT_DOUBLE_EQ(x.crest_factor, 1.0);
}

TEST(Excite, SeedShiftsThePeriodAndPeriodsRepeatIt) {
  ident::ExciteOptions o;
  o.duration_s = 10.0;
  o.f_lo_hz = 0.25;
  o.periods = 2;
  o.mean_V = 0.1;
  const ident::Excitation a = ident::make_excitation(o);
  o.seed = 5;
  const ident::Excitation b = ident::make_excitation(o);
  ASSERT_EQ(a.u_V.size(), b.u_V.size());
  const std::size_t half = a.u_V.size() / 2;
  const std::size_t h = static_cast<std::size_t>(a.hold_samples);
  const std::size_t len = half / h;  // chips per period
  for (std::size_t k = 0; k < half; ++k) {
    EXPECT_EQ(a.u_V[k + half], a.u_V[k]);                            // two identical periods
    EXPECT_EQ(b.u_V[k], a.u_V[((k / h + 5) % len) * h]);               // seed 5: five chips later
    EXPECT_TRUE(a.u_V[k] == 0.6 || a.u_V[k] == -0.4) << a.u_V[k];  // mean ± amplitude
  }
}

TEST(Excite, MultisinePeakPeriodAndPower) {
  ident::ExciteOptions o;
  o.signal = ident::ExciteSignal::kMultisine;
  o.amplitude_V = 0.4;
  o.f_lo_hz = 0.1;
  o.f_hi_hz = 20.0;
  o.duration_s = 20.0;
  o.periods = 2;
  const ident::Excitation x = ident::make_excitation(o);
  ASSERT_EQ(x.u_V.size(), 20000u);
  EXPECT_DOUBLE_EQ(x.period_s, 10.0);
  // 30 log-spaced targets in 0.1..20 Hz on the 0.1 Hz grid: the lowest ones
  // round to the same lines (0.1, 0.12, 0.15 Hz -> line 1), 25 distinct remain.
  EXPECT_EQ(x.tones.size(), 25u);
  double peak = 0.0, power = 0.0;
  for (std::size_t k = 0; k < 10000; ++k) {
    EXPECT_EQ(x.u_V[k + 10000], x.u_V[k]);
    peak = std::max(peak, std::fabs(x.u_V[k]));
  }
  EXPECT_NEAR(peak, 0.4, 1e-12);  // scaled so that the peak is the amplitude
  for (const signal::Tone& t : x.tones) {
    EXPECT_GE(t.frequency_hz, 0.1 - 1e-12);
    EXPECT_LE(t.frequency_hz, 20.0 + 1e-12);
    const double k = t.frequency_hz * x.period_s;  // on the period's grid
    EXPECT_NEAR(k, std::round(k), 1e-9);
    power += 0.5 * t.amplitude * t.amplitude;
  }
  // Lines on the grid below Nyquist are orthogonal over a period: RMS² = Σ a²/2.
  EXPECT_NEAR(x.rms_V, std::sqrt(power), 1e-9);
  EXPECT_NEAR(x.crest_factor, 0.4 / x.rms_V, 1e-9);
  EXPECT_LT(x.crest_factor, 3.5);  // low crest (25 in-phase lines would give √50 = 7.1)
}

TEST(Excite, BadOptionsNameTheirFlag) {
  ident::ExciteOptions o;
  o.f_lo_hz = 0.01;  // needs 100 s
  EXPECT_EQ(error_of(o).rfind("--band: the low edge 0.01 Hz needs a period of at least 100 s", 0), 0u) << error_of(o);
  o = {};
  o.f_hi_hz = 600.0;
  EXPECT_EQ(error_of(o), "--band: the high edge 600 Hz must lie below the Nyquist frequency 500 Hz of --sample-rate");
  o = {};
  o.f_lo_hz = 5.0;
  o.f_hi_hz = 2.0;
  EXPECT_EQ(error_of(o), "--band: expected LOW:HIGH with 0 < LOW < HIGH [Hz] (got 5:2)");
  o = {};
  o.amplitude_V = 0.5;
  o.mean_V = 0.2;
  o.limit_V = 0.6;
  EXPECT_EQ(error_of(o), "--amplitude: |mean| + amplitude = 0.7 V exceeds --limit 0.6 V");
  o = {};
  o.amplitude_V = 0.0;
  EXPECT_EQ(error_of(o), "--amplitude: expected a positive amplitude [V] (got 0)");
  o = {};
  o.periods = 0;
  EXPECT_EQ(error_of(o), "--periods: expected an integer in [1, 1000] (got 0)");
  o = {};
  o.duration_s = 1e6;
  EXPECT_EQ(error_of(o), "--duration: expected at most 5e7 samples (got 1e+09)");
}

TEST(Excite, CsvHasTheHeaderAndOneRowPerSample) {
  ident::ExciteOptions o;
  o.duration_s = 2.0;
  o.f_lo_hz = 1.0;
  const ident::Excitation x = ident::make_excitation(o);
  const std::string csv = ident::excitation_csv(x);
  EXPECT_EQ(csv.rfind("t_s,u_V\n0,", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), x.u_V.size() + 1);
}
