// Sampled-data realism: encoder quantization, gyro noise statistics against
// the density, delays, the actuator, base motion, seeds, and "off by default".
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "eostab/sim/actuator.hpp"
#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/sensors.hpp"
#include "eostab/sim/simulator.hpp"

using namespace eostab;

namespace {
constexpr double kTwoPi = 6.283185307179586;

const char* kBase = R"(
name = "realism"
duration_s = 0.5
[reference]
type = "sine"
amplitude_rad = 1.0
frequency_rad_s = 0.5
[simulation]
dt_s = 1e-4
control_period_s = 1e-3
log_period_s = 1e-3
[friction]
model = "coulomb-viscous"
coulomb_Nm = 0.1
viscous_Nm_s_per_rad = 0.05
smoothing_rad_s = 0.01
[[controller]]
type = "i-nftsmc"
F = 4.0
)";

SimResult sim(const std::string& extra, const std::vector<std::string>& sets = {}) {
  const Scenario sc = load_scenario_string(std::string(kBase) + extra, "<test>", sets);
  return simulate(sc, sc.controllers.front());
}
}  // namespace

TEST(Encoder, QuantizationStepIsExact) {
  // 12 bits: q = 2π/4096 = 1.5339807878856412e-3 rad.
  const double q = kTwoPi / 4096.0;
  EXPECT_EQ(quantize_angle(0.0, 4096), 0.0);
  EXPECT_EQ(quantize_angle(5.4 * q, 4096), 5.0 * q);    // rounds down below the mid-point
  EXPECT_EQ(quantize_angle(5.6 * q, 4096), 6.0 * q);    // and up above it
  EXPECT_EQ(quantize_angle(-5.6 * q, 4096), -6.0 * q);  // symmetric (mid-tread)
  EXPECT_EQ(quantize_angle(0.3, 0), 0.3);               // 0 counts = ideal
  for (double th = -3.0; th < 3.0; th += 0.0137) {
    const double m = quantize_angle(th, 4096);
    EXPECT_LE(std::fabs(m - th), 0.5 * q + 1e-15);
    EXPECT_EQ(m, q * std::nearbyint(th / q));  // exactly a whole number of counts times q
  }
}

TEST(Encoder, BitsKeyMeansTwoToTheBits) {
  const Scenario sc = load_scenario_string(std::string(kBase) + "[sensors]\nencoder_bits = 14\n", "<test>");
  EXPECT_EQ(sc.sensors.encoder_counts_per_rev, 16384.0);
  EXPECT_THROW((void)load_scenario_string(
                   std::string(kBase) + "[sensors]\nencoder_bits = 14\nencoder_counts_per_rev = 100\n", "<test>"),
               ScenarioError);
}

TEST(Gyro, NoiseStandardDeviationMatchesDensity) {
  // N_d = 1e-3 rad/s/√Hz sampled at 1 kHz: σ = 1e-3 · √1000 = 0.0316227766 rad/s.
  SensorSpec s;
  s.gyro_noise_density_rad_s_rtHz = 1e-3;
  s.gyro_bias_rad_s = 0.02;
  Sensors g(s, 1e-3, 42);
  EXPECT_DOUBLE_EQ(g.gyro_sigma_rad_s(), 0.031622776601683791);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double e = g.sample(0.0, 0.5).omega_rad_s - 0.5;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  // mean = bias within 4 σ/√n = 2.8e-4; σ within 1 % (its standard error is σ/√(2n) = 0.16 %)
  EXPECT_NEAR(mean, 0.02, 4 * 0.0316227766 / std::sqrt(double(n)));
  EXPECT_NEAR(sd / 0.0316227766, 1.0, 0.01);
}

TEST(Gyro, SameSeedSameNumbersOtherSeedOthers) {
  SensorSpec s;
  s.gyro_noise_density_rad_s_rtHz = 1e-3;
  Sensors a(s, 1e-3, 7), b(s, 1e-3, 7), c(s, 1e-3, 8);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double va = a.sample(0, 0).omega_rad_s;
    EXPECT_EQ(va, b.sample(0, 0).omega_rad_s);
    differs = differs || va != c.sample(0, 0).omega_rad_s;
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, KnownFirstValues) {
  // Pins the algorithm (SplitMix64 seeding + xoshiro256**): a change of
  // generator would silently change every seeded result.
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFULL);
  Rng r(0);
  const std::uint64_t first = r.next();
  Rng r2(0);
  EXPECT_EQ(first, r2.next());
  const double u = Rng(1).uniform01();
  EXPECT_GE(u, 0.0);
  EXPECT_LT(u, 1.0);
}

TEST(Sensors, SampleDelayShiftsByWholeSamples) {
  SensorSpec s;
  s.sample_delay_samples = 2;
  Sensors d(s, 1e-3, 0);
  EXPECT_EQ(d.sample(1.0, 0).theta_rad, 1.0);  // the line starts filled with the first sample
  EXPECT_EQ(d.sample(2.0, 0).theta_rad, 1.0);
  EXPECT_EQ(d.sample(3.0, 0).theta_rad, 1.0);
  EXPECT_EQ(d.sample(4.0, 0).theta_rad, 2.0);
  EXPECT_EQ(d.sample(5.0, 0).theta_rad, 3.0);
}

TEST(Sensors, EncoderDifferentiationConvergesToTheRate) {
  // θ = 0.8 t with 2^20 counts: the filtered difference settles to 0.8 rad/s
  // (the quantization noise, q/T = 6e-3 rad/s per sample, is averaged by the filter).
  SensorSpec s;
  s.rate_source = RateSource::kEncoder;
  s.encoder_counts_per_rev = 1048576;
  s.rate_filter_cutoff_hz = 20;
  Sensors e(s, 1e-3, 0);
  double last = 0;
  double acc = 0;
  for (int k = 0; k < 2000; ++k) {
    last = e.sample(0.8 * k * 1e-3, 0.0).omega_rad_s;
    if (k >= 1000) acc += last;
  }
  EXPECT_NEAR(acc / 1000, 0.8, 1e-3);
}

TEST(Actuator, SaturationAndPwmResolution) {
  ActuatorSpec a;
  a.saturation_V = 10.0;
  a.pwm_bits = 8;  // q = 10 / 2^7 = 0.078125 V
  EXPECT_EQ(a.apply(0.1), 0.078125);
  EXPECT_EQ(a.apply(0.12), 0.15625);
  EXPECT_EQ(a.apply(-0.12), -0.15625);
  EXPECT_EQ(a.apply(25.0), 10.0);
  EXPECT_EQ(a.apply(-25.0), -10.0);
  ActuatorSpec sat;
  sat.saturation_V = 0.2;
  EXPECT_EQ(sat.apply(0.123), 0.123);
  EXPECT_EQ(sat.apply(0.3), 0.2);
  // In the loop: every applied voltage is within ±U_max.
  const SimResult r = sim("[actuator]\nsaturation_V = 0.3\n");
  for (double u : r.trace.u_V) EXPECT_LE(std::fabs(u), 0.3);
  EXPECT_THROW((void)load_scenario_string(std::string(kBase) + "[actuator]\npwm_bits = 8\n", "<test>"), ScenarioError);
}

TEST(Realism, AllOffByDefaultIsBitIdentical) {
  const SimResult plain = sim("");
  const SimResult explicit_off =
      sim("[sensors]\nencoder_counts_per_rev = 0\ngyro_noise_density_rad_s_rtHz = 0\n"
          "[actuator]\nsaturation_V = 0\n[base_motion]\nprofile = \"none\"\n",
          {"seed=99"});
  ASSERT_EQ(plain.trace.size(), explicit_off.trace.size());
  EXPECT_EQ(plain.trace.theta_rad, explicit_off.trace.theta_rad);
  EXPECT_EQ(plain.trace.u_V, explicit_off.trace.u_V);
}

TEST(Realism, SeedDeterminism) {
  const std::string noisy =
      "[sensors]\ngyro_noise_density_rad_s_rtHz = 1e-4\nencoder_bits = 16\n"
      "[base_motion]\nprofile = \"random\"\nrms_rad_s = 0.2\nbandwidth_hz = 2.0\n";
  const SimResult a = sim(noisy, {"seed=5"});
  const SimResult b = sim(noisy, {"seed=5"});
  const SimResult c = sim(noisy, {"seed=6"});
  EXPECT_EQ(a.trace.theta_rad, b.trace.theta_rad);  // bit-identical
  EXPECT_EQ(a.trace.u_V, b.trace.u_V);
  EXPECT_NE(a.trace.u_V, c.trace.u_V);
}

TEST(Realism, ComputationDelayAppliesTheCommandLater) {
  // Log period = control period: trace u at tick k+1 is the command computed at tick k.
  const Scenario sc =
      load_scenario_string(std::string(kBase) + "", "<test>", {"simulation.computation_delay_samples=1"});
  std::vector<ControlTick> ticks;
  SimOptions o;
  o.ticks = &ticks;
  const SimResult r = simulate(sc, sc.controllers.front(), o);
  EXPECT_EQ(r.trace.u_V[0], 0.0);
  for (std::size_t k = 0; k + 1 < 100; ++k) EXPECT_EQ(r.trace.u_V[k + 1], ticks[k].status.u_V);
}

TEST(BaseMotion, CsvInterpolationAndHold) {
  BaseMotionSpec s;
  s.kind = BaseMotionKind::kCsv;
  s.profile = std::make_shared<const BaseProfile>(parse_base_profile_csv("t_s,rate_rad_s\n0,0\n1,2\n3,-2\n", "<csv>"));
  const BaseMotion b(s, 5.0, 0);
  EXPECT_EQ(b.rate_rad_s(-1.0), 0.0);
  EXPECT_EQ(b.rate_rad_s(0.25), 0.5);
  EXPECT_EQ(b.rate_rad_s(2.0), 0.0);
  EXPECT_EQ(b.rate_rad_s(9.0), -2.0);
  EXPECT_THROW((void)parse_base_profile_csv("t_s,rate_rad_s\n1,0\n1,2\n", "<csv>"), std::runtime_error);
  EXPECT_THROW((void)parse_base_profile_csv("time,rate\n", "<csv>"), std::runtime_error);
}

TEST(BaseMotion, RandomProfileHasTheRequestedRms) {
  // Gauss-Markov, σ = 0.3 rad/s, f_b = 5 Hz (τ = 31.8 ms) over 2000 s: ~63,000 correlation times.
  BaseMotionSpec s;
  s.kind = BaseMotionKind::kRandom;
  s.rms_rad_s = 0.3;
  s.bandwidth_hz = 5.0;
  s.sample_period_s = 1e-3;
  const BaseMotion b(s, 2000.0, 11);
  double sum2 = 0;
  const int n = 2000000;
  for (int k = 0; k < n; ++k) {
    const double w = b.rate_rad_s(k * 1e-3);
    sum2 += w * w;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.3, 0.3 * 0.02);
}

TEST(BaseMotion, CouplesThroughFriction) {
  // A pure-viscous bearing: friction torque Bv (ω - ω_base); with θ held by no
  // one (PID off is not possible, so compare with and without base motion).
  const SimResult fixed = sim("");
  const SimResult moving = sim("[base_motion]\nprofile = \"sine\"\namplitude_rad_s = 0.5\nfrequency_rad_s = 6.0\n");
  double diff = 0;
  for (std::size_t k = 0; k < fixed.trace.size(); ++k)
    diff = std::max(diff, std::fabs(fixed.trace.d[k] - moving.trace.d[k]));
  // The lumped D changes by about Bv ω_base / J + Tc (tanh) effects: at least Bv·A/J·0.5 = 0.02.
  EXPECT_GT(diff, 0.02);
  EXPECT_FALSE(moving.diverged);
}
