// Margins: the one place b is scaled, the probe's verdicts, and the classical
// margins of a known loop transfer function.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "eostab/freq/linear.hpp"
#include "eostab/freq/margins.hpp"

using namespace eostab;
using namespace eostab::freq;
using cd = std::complex<double>;

namespace {
const char* kPid = R"(
name = "pid"
duration_s = 1.0
[simulation]
dt_s = 1e-4
control_period_s = 1e-4
computation_delay_samples = 3
[[controller]]
type = "pid"
angle_kp = 20.0
rate_kp = 12.0
rate_ki = 120.0
)";

// L(s) = K e^(-sτ) / (s (1 + s/p)) sampled on a grid as measured points.
std::vector<FrequencyPoint> synthetic_loop(double K, double p, double tau, double coherence) {
  std::vector<FrequencyPoint> out;
  for (double f : log_spaced(0.1, 1000.0, 200)) {
    const cd s(0.0, 2 * std::numbers::pi * f);
    const cd l = K * std::exp(-s * tau) / (s * (1.0 + s / p));
    FrequencyPoint pt;
    pt.frequency_hz = f;
    pt.gain_db = 20 * std::log10(std::abs(l));
    pt.phase_deg = std::arg(l) * 180 / std::numbers::pi;
    pt.coherence = coherence;
    out.push_back(pt);
  }
  unwrap_phases(out);
  return out;
}
}  // namespace

TEST(Margins, ScalingThePlantGainScalesBAlone) {
  const Scenario sc = load_scenario_string(kPid, "<test>");
  const Scenario k = scale_plant_gain(sc, 3.5);
  EXPECT_NEAR(k.actual.b_rad_s2_per_V() / sc.actual.b_rad_s2_per_V(), 3.5, 1e-15);
  EXPECT_EQ(k.actual.a_per_s(), sc.actual.a_per_s());
  EXPECT_EQ(k.nominal.b_rad_s2_per_V(), sc.nominal.b_rad_s2_per_V());  // the controller's model is unchanged
}

TEST(Margins, ProbeVerdictsAroundTheClosedFormMargin) {
  const Scenario sc = load_scenario_string(kPid, "<test>");
  const double gm = *LinearPidLoop(sc, sc.controllers[0]).gain_margin();
  const ProbeSettings pr;
  const ProbeResult nominal = probe_stability(sc, sc.controllers[0], pr, 1.0);
  EXPECT_EQ(nominal.verdict, Verdict::kStable);
  EXPECT_LT(nominal.rms_window2_rad, pr.floor_fraction * pr.step_rad);  // at rest
  EXPECT_EQ(probe_stability(sc, sc.controllers[0], pr, 0.97 * gm).verdict, Verdict::kStable);
  EXPECT_TRUE(unstable(probe_stability(sc, sc.controllers[0], pr, 1.03 * gm).verdict));
}

// The limit cycle's amplitude against the added delay, on a linear loop whose
// delay at instability is known in closed form: below it the probe decays (at
// rest), above it the error grows; each point is the probe at its delay.
TEST(Margins, LimitCycleAmplitudeAroundTheClosedFormDelay) {
  const Scenario sc = load_scenario_string(kPid, "<test>");
  const double dm = *LinearPidLoop(sc, sc.controllers[0]).delay_at_instability_s();
  MarginsRequest rq;
  rq.amplitude_delays_s = {0.0, 0.8 * dm, 1.2 * dm};
  validate(sc, rq);
  const std::vector<LimitCyclePoint> a = limit_cycle_amplitude(sc, sc.controllers[0], rq);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].added_delay_s, std::round(rq.amplitude_delays_s[i] / 1e-4) * 1e-4);
    const ProbeResult p = probe_stability(sc, sc.controllers[0], rq.probe, 1.0,
                                          static_cast<std::int64_t>(std::llround(a[i].added_delay_s / 1e-4)));
    EXPECT_EQ(a[i].rms_rad, p.rms_window2_rad);
    EXPECT_EQ(a[i].verdict, p.verdict);
  }
  EXPECT_EQ(a[0].verdict, Verdict::kStable);
  EXPECT_EQ(a[1].verdict, Verdict::kStable);
  // Beyond the delay at instability the linear loop's error grows until the
  // simulator stops it: diverged, with no window to measure (RMS 0, null in JSON).
  EXPECT_EQ(a[2].verdict, Verdict::kDiverged);
  EXPECT_LT(a[1].rms_rad, rq.probe.floor_fraction * rq.probe.step_rad);
  // Refused: beyond max_delay_s, negative, or more than kMaxAmplitudeDelays.
  MarginsRequest bad;
  bad.amplitude_delays_s = {2.0};
  EXPECT_THROW(validate(sc, bad), OptionError);
  bad.amplitude_delays_s = {-1e-3};
  EXPECT_THROW(validate(sc, bad), OptionError);
  bad.amplitude_delays_s.assign(kMaxAmplitudeDelays + 1, 0.0);
  EXPECT_THROW(validate(sc, bad), OptionError);
}

TEST(Margins, ClassicalMarginsOfAKnownLoop) {
  // L = K e^(-sτ)/(s(1 + s/p)), K = 20, p = 50 rad/s, τ = 5 ms. Crossovers found
  // here independently by bisection on the formula.
  const double K = 20.0, p = 50.0, tau = 5e-3;
  const auto L = [&](double w) { return K * std::exp(cd(0, -w * tau)) / (cd(0, w) * (1.0 + cd(0, w) / p)); };
  const auto bisect = [](double a, double b, auto g) {
    for (int i = 0; i < 200; ++i) {
      const double m = 0.5 * (a + b);
      ((g(m) > 0) == (g(a) > 0) ? a : b) = m;
    }
    return 0.5 * (a + b);
  };
  const double wc = bisect(1.0, 1000.0, [&](double w) { return std::abs(L(w)) - 1.0; });
  // The unwrapped phase -π/2 - atan(ω/p) - ωτ reaches -π at the phase crossover.
  const double wp = bisect(
      1.0, 2000.0, [&](double w) { return -0.5 * std::numbers::pi - std::atan(w / p) - w * tau + std::numbers::pi; });
  const double pm = 180.0 + std::arg(L(wc)) * 180 / std::numbers::pi;
  const double gm_db = -20 * std::log10(std::abs(L(wp)));
  const ClassicalMargins m = classical_margins(synthetic_loop(K, p, tau, 1.0), 0.95, 0, {});
  ASSERT_TRUE(m.phase_margin_deg && m.gain_margin_db && m.pm_over_wc_s);
  // Log-linear interpolation between points 2 % apart in frequency.
  EXPECT_NEAR(*m.phase_margin_deg, pm, 0.05);
  EXPECT_NEAR(*m.gain_crossover_hz, wc / (2 * std::numbers::pi), 1e-3 * wc);
  EXPECT_NEAR(*m.gain_margin_db, gm_db, 0.01);
  EXPECT_NEAR(*m.phase_crossover_hz, wp / (2 * std::numbers::pi), 1e-3 * wp);
  EXPECT_NEAR(*m.pm_over_wc_s, pm * std::numbers::pi / 180 / wc, 1e-3 * pm / wc);
  // The same loop measured with a low coherence: no margins, and the reason.
  const ClassicalMargins n = classical_margins(synthetic_loop(K, p, tau, 0.5), 0.95, 0, {});
  EXPECT_FALSE(n.phase_margin_deg.has_value());
  EXPECT_FALSE(n.gain_margin_db.has_value());
  ASSERT_FALSE(n.notes.empty());
  EXPECT_NE(n.notes[0].find("coherence 0.5 < 0.95, the loop is not linear enough there"), std::string::npos)
      << n.notes[0];
}

TEST(Margins, BadSettingsAreRefused) {
  const Scenario sc = load_scenario_string(kPid, "<test>");
  MarginsRequest rq;
  rq.loop_frequencies_hz = {1.0, 10.0};
  EXPECT_NO_THROW(validate(sc, rq));
  // The refused field is the error's key, as the request names it.
  const auto key_of = [&](const MarginsRequest& bad) {
    try {
      validate(sc, bad);
    } catch (const OptionError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  MarginsRequest bad = rq;
  bad.probe.step_rad = 0.0;
  EXPECT_EQ(key_of(bad), "probe.step_rad");
  bad = rq;
  bad.max_gain_factor = 1.0;
  EXPECT_EQ(key_of(bad), "max_gain_factor");
  bad = rq;
  bad.loop_frequencies_hz = {1.0, 6000.0};  // above the 5 kHz Nyquist rate
  EXPECT_EQ(key_of(bad), "loop_frequencies_hz");
  bad = rq;
  bad.injection_V = 0.0;
  EXPECT_EQ(key_of(bad), "injection_V");
  bad = rq;
  bad.sweep.harmonics = 0;
  EXPECT_EQ(key_of(bad), "sweep.harmonics");
}
