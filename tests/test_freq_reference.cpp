// The chirp and multisine reference types: the key table, the values and
// derivatives of signal::Chirp / signal::Multisine, RMS and peak scaling,
// and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "eostab/sim/scenario.hpp"

using namespace eostab;

namespace {
Scenario with_reference(const std::string& ref, const std::vector<std::string>& sets = {}) {
  return load_scenario_string(R"(
name = "r"
duration_s = 1.0
[simulation]
dt_s = 1e-4
control_period_s = 1e-3
)" + ref + R"(
[[controller]]
type = "pid"
)",
                              "r.toml", sets);
}
std::string error_of(const std::string& ref) {
  try {
    (void)with_reference(ref);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ChirpReference, FollowsSignalChirpFromItsStart) {
  const Scenario sc = with_reference(R"(
[reference]
type = "chirp"
amplitude_rad = 0.2
f0_hz = 0.5
f1_hz = 20.0
sweep_duration_s = 4.0
sweep = "linear"
start_time_s = 1.0
offset_rad = 0.1
)");
  const ReferenceSpec& r = sc.reference;
  ASSERT_EQ(r.kind, ReferenceKind::kChirp);
  EXPECT_DOUBLE_EQ(r.at(0.5).theta_rad, 0.1);  // offset before the start
  EXPECT_DOUBLE_EQ(r.at(0.5).omega_rad_s, 0.0);
  const signal::Chirp c{0.2, 0.5, 20.0, 4.0, signal::ChirpSweep::kLinear};
  for (double t : {1.0, 1.7, 3.2, 5.5}) {
    const signal::Sample3 s = c.at(t - 1.0);
    EXPECT_DOUBLE_EQ(r.at(t).theta_rad, 0.1 + s.value);
    EXPECT_DOUBLE_EQ(r.at(t).omega_rad_s, s.rate);
    EXPECT_DOUBLE_EQ(r.at(t).alpha_rad_s2, s.accel);
  }
  // ẋd is the derivative of x_d (central difference).
  const double h = 1e-6, t = 2.3;
  EXPECT_NEAR((r.at(t + h).theta_rad - r.at(t - h).theta_rad) / (2 * h), r.at(t).omega_rad_s, 1e-5);
  EXPECT_EQ(with_reference("[reference]\ntype = \"chirp\"\nf0_hz = 1.0\nf1_hz = 5.0\nsweep_duration_s = 2.0\n")
                .reference.chirp.sweep,
            signal::ChirpSweep::kLogarithmic);  // the default
}

TEST(MultisineReference, HasItsRmsOrPeakAndIsPeriodic) {
  const Scenario sc = with_reference(R"(
[reference]
type = "multisine"
f_lo_hz = 0.5
f_hi_hz = 40.0
lines = 12
period_s = 10.0
rms_rad = 0.05
)");
  const ReferenceSpec& r = sc.reference;
  ASSERT_EQ(r.kind, ReferenceKind::kMultisine);
  ASSERT_GE(r.multisine.tones.size(), 10u);
  // Over one period (sampled finely) the RMS is rms_rad; the signal repeats with period_s.
  double sq = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = r.at(10.0 * i / n).theta_rad;
    sq += v * v;
  }
  EXPECT_NEAR(std::sqrt(sq / n), 0.05, 1e-9);
  EXPECT_NEAR(r.at(3.21).theta_rad, r.at(13.21).theta_rad, 1e-12);
  for (const signal::Tone& t : r.multisine.tones) {
    EXPECT_NEAR(t.frequency_hz * 10.0, std::round(t.frequency_hz * 10.0), 1e-9);  // on the grid k/period
    EXPECT_GE(t.frequency_hz, 0.5 - 1e-12);
    EXPECT_LE(t.frequency_hz, 40.0 + 1e-12);
  }
  // amplitude_rad instead: the peak over a period is the amplitude.
  const Scenario pk = with_reference(R"(
[reference]
type = "multisine"
f_lo_hz = 1.0
f_hi_hz = 20.0
lines = 8
period_s = 2.0
amplitude_rad = 0.3
)");
  double peak = 0.0;
  for (int i = 0; i < 1024; ++i) peak = std::max(peak, std::fabs(pk.reference.at(2.0 * i / 1024).theta_rad));
  EXPECT_NEAR(peak, 0.3, 1e-12);
}

TEST(ReferenceErrors, AreLocatedAndNameTheKey) {
  const std::string nyq =
      error_of("[reference]\ntype = \"chirp\"\nf0_hz = 1.0\nf1_hz = 600.0\nsweep_duration_s = 2.0\n");
  EXPECT_NE(nyq.find("r.toml:10:9: reference.f1_hz: expected below the control Nyquist rate 1/(2 control_period_s) = "
                     "500 Hz (got 600)"),
            std::string::npos)
      << nyq;
  EXPECT_NE(error_of("[reference]\ntype = \"chirp\"\nf0_hz = 1.0\nf1_hz = 5.0\n")
                .find("reference.sweep_duration_s: missing required key"),
            std::string::npos);
  EXPECT_NE(error_of("[reference]\ntype = \"multisine\"\nf_lo_hz = 5.0\nf_hi_hz = 1.0\nperiod_s = 2.0\n")
                .find("reference.f_hi_hz: expected >= f_lo_hz = 5 (got 1)"),
            std::string::npos);
  EXPECT_NE(error_of("[reference]\ntype = \"multisine\"\nf_lo_hz = 0.1\nf_hi_hz = 1.0\nperiod_s = 2.0\n")
                .find("reference.f_lo_hz: expected at least 1/period_s = 0.5 Hz"),
            std::string::npos);
  EXPECT_NE(error_of("[reference]\ntype = \"multisine\"\nf_lo_hz = 1\nf_hi_hz = 2.0\nperiod_s = 2.0\nrms_rad = "
                     "0.1\namplitude_rad = 0.2\n")
                .find("reference.amplitude_rad: give rms_rad or amplitude_rad, not both"),
            std::string::npos);
  EXPECT_NE(
      error_of("[reference]\ntype = \"multisine\"\nf_lo_hz = 1\nf_hi_hz = 400.0\nlines = 1000\nperiod_s = 100.0\n")
          .find("reference.period_s: expected lines x max(1024, 8 f_hi_hz period_s) <= 2e6"),
      std::string::npos);
}
