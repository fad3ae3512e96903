// Linear theory against the stepped sine on the real simulator: the cascaded
// PID on a plant without Coulomb friction or saturation (viscous friction
// only, which couples the base rate in), at 10 kHz control.
//  * The exact discrete-time loop (LinearPidLoop: ZOH plant, the PID's
//    discrete form, the continuous inputs integrated over each period) against
//    the measured tracking, base-rate, disturbance and broken-loop responses:
//    within 0.1 dB and 1° from 0.1 Hz to 50 Hz (they agree to ~1e-8 dB).
//  * An independent continuous-time formula with the half-sample hold delay
//    e^(-sT/2), derived in docs/freq.md, against the exact discrete loop.
//  * Gain and delay margins bisected with the simulator against the closed
//    form (the closed loop's eigenvalues reaching the unit circle): within 2 %.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "eostab/freq/linear.hpp"
#include "eostab/freq/margins.hpp"
#include "eostab/freq/stepped_sine.hpp"

using namespace eostab;
using namespace eostab::freq;
using cd = std::complex<double>;

namespace {

// The paper's motor (a ≈ -1.544 1/s, b ≈ 14.16 rad/s² per V), viscous
// friction 0.05 N·m·s/rad (α = a - Bv/J, base coupling Bv/J = 0.0833 1/s), a
// PID with all its terms (derivative through its filter, angle integral) and
// 3 samples of computation delay.
const char* kLinear = R"(
name = "pid-linear"
duration_s = 1.0
[simulation]
dt_s = 1e-4
control_period_s = 1e-4
computation_delay_samples = 3
[friction]
model = "coulomb-viscous"
coulomb_Nm = 0.0
viscous_Nm_s_per_rad = 0.05
[[controller]]
type = "pid"
angle_kp = 20.0
angle_ki = 5.0
rate_kp = 12.0
rate_ki = 120.0
rate_kd = 0.01
derivative_filter_s = 1e-3
)";

double db(cd h) { return 20.0 * std::log10(std::abs(h)); }
double deg_between(cd a, cd b) { return std::fabs(std::arg(a / b)) * 180.0 / std::numbers::pi; }

// The continuous-time approximation of the same loop (docs/freq.md): plant
// θ = (b u_a + β_w ω_b + D)/(s (s - α)), u_a = e^(-s(T/2 + dT)) u (the hold's
// half sample and the computation delay), u = (kp_ω + ki_ω/s) e_ω - kd s ω/(τ_d s + 1),
// e_ω = s r + (kp_θ + ki_θ/s)(r - θ) - ω, ω = s θ.
struct Continuous {
  double alpha, b, beta_w, T, delay_s;
  core::PidParams<double> c;
  [[nodiscard]] cd closed(cd s, cd num) const {
    const cd g = b * std::exp(-s * (0.5 * T + delay_s)) / (s * (s - alpha));
    const cd ce = c.rate_kp + c.rate_ki / s;
    const cd kth = c.angle_kp + c.angle_ki / s;
    const cd dk = c.rate_kd / (c.derivative_filter_s * s + 1.0);
    return num / (1.0 + g * (ce * (kth + s) + dk * s * s));  // ω = sθ; the derivative acts on ω
  }
  [[nodiscard]] cd tracking(double f) const {
    const cd s(0.0, 2.0 * std::numbers::pi * f);
    const cd g = b * std::exp(-s * (0.5 * T + delay_s)) / (s * (s - alpha));
    const cd ce = c.rate_kp + c.rate_ki / s;
    const cd kth = c.angle_kp + c.angle_ki / s;
    return closed(s, g * ce * (s + kth));
  }
  [[nodiscard]] cd base_rate(double f) const {
    const cd s(0.0, 2.0 * std::numbers::pi * f);
    return closed(s, beta_w / (s * (s - alpha)));
  }
};

const std::vector<double> kFrequencies = log_spaced(0.1, 50.0, 12);

}  // namespace

TEST(FreqLinear, MeasuredResponsesMatchTheExactDiscreteLoop) {
  const Scenario sc = load_scenario_string(kLinear, "<test>");
  const ControllerSpec& c = sc.controllers[0];
  ASSERT_FALSE(LinearPidLoop::why_not_linear(sc, c).has_value());
  const LinearPidLoop lin(sc, c);
  struct Case {
    Input in;
    Output out;
    double amplitude;
  };
  const Case cases[] = {{Input::kReference, Output::kAngle, 0.01},   {Input::kReference, Output::kError, 0.01},
                        {Input::kReference, Output::kCommand, 0.01}, {Input::kBaseRate, Output::kAngle, 0.01},
                        {Input::kBaseRate, Output::kRate, 0.01},     {Input::kDisturbance, Output::kAngle, 0.1},
                        {Input::kPlantInput, Output::kLoop, 0.1}};
  SweepSettings st;
  for (const Case& k : cases) {
    double max_db = 0.0, max_deg = 0.0;
    for (double f : kFrequencies) {
      const FrequencyPoint p = measure_frequency(sc, c, k.in, k.out, k.amplitude, f, st);
      ASSERT_EQ(p.status, PointStatus::kOk) << name(k.in) << " " << f << " Hz: " << p.message;
      const cd theory = lin.response(k.in, k.out, p.frequency_hz);
      max_db = std::max(max_db, std::fabs(db(p.ratio()) - db(theory)));
      max_deg = std::max(max_deg, deg_between(p.ratio(), theory));
      // A linear loop's response is a pure sine, up to what is left of the
      // transient (the slow pole of the angle integral) in the window.
      EXPECT_NEAR(p.coherence, 1.0, 1e-4);
      EXPECT_LT(p.thd, 1e-3);
    }
    std::printf("[linear theory] %s -> %s, 0.1-50 Hz: max |dgain| %.3g dB, max |dphase| %.3g deg\n", name(k.in),
                name(k.out), max_db, max_deg);
    EXPECT_LE(max_db, 0.1) << name(k.in) << " -> " << name(k.out);
    EXPECT_LE(max_deg, 1.0) << name(k.in) << " -> " << name(k.out);
  }
}

TEST(FreqLinear, HalfSampleContinuousFormulaAgreesWithTheDiscreteLoop) {
  const Scenario sc = load_scenario_string(kLinear, "<test>");
  const ControllerSpec& c = sc.controllers[0];
  const LinearPidLoop lin(sc, c);
  const double j = sc.actual.inertia_kg_m2, bv = sc.friction.viscous_Nm_s_per_rad;
  const Continuous cont{sc.actual.a_per_s() - bv / j, sc.actual.b_rad_s2_per_V(), bv / j, 1e-4, 3e-4, c.params.pid};
  double max_db = 0.0, max_deg = 0.0;
  for (double f : kFrequencies) {
    for (const auto& [d, h] : {std::pair{lin.response(Input::kReference, Output::kAngle, f), cont.tracking(f)},
                               std::pair{lin.response(Input::kBaseRate, Output::kAngle, f), cont.base_rate(f)}}) {
      max_db = std::max(max_db, std::fabs(db(d) - db(h)));
      max_deg = std::max(max_deg, deg_between(d, h));
    }
  }
  std::printf("[linear theory] continuous half-sample formula vs exact discrete loop, 0.1-50 Hz: %.3g dB, %.3g deg\n",
              max_db, max_deg);
  EXPECT_LE(max_db, 0.1);
  EXPECT_LE(max_deg, 1.0);
  // At low frequency the loop tracks (integral action): T -> 1, and the base rate is rejected.
  EXPECT_NEAR(std::abs(lin.response(Input::kReference, Output::kAngle, 1e-3)), 1.0, 1e-6);
}

TEST(FreqLinear, ClosedFormMarginsAreConsistent) {
  const Scenario sc = load_scenario_string(kLinear, "<test>");
  const LinearPidLoop lin(sc, sc.controllers[0]);
  EXPECT_LT(lin.spectral_radius(), 1.0);
  const auto gm = lin.gain_margin();
  const auto dm = lin.delay_at_instability_s();
  ASSERT_TRUE(gm && dm);
  // At the margin a pole is on the unit circle: the spectral radius crosses 1 there.
  EXPECT_LT(lin.spectral_radius(*gm * (1.0 - 1e-6)), 1.0);
  EXPECT_GT(lin.spectral_radius(*gm * (1.0 + 1e-6)), 1.0);
  // The same margins from L(e^(jωT)) by the Nyquist criterion: GM = 1/|L| at
  // the phase crossover; PM/ω_c (exact for whole-sample delays, so it
  // differs from the continuous-τ eigenvalue result only within the last sample).
  const LinearPidLoop::Classical k = lin.classical_margins();
  ASSERT_TRUE(k.gain_margin_factor && k.pm_over_wc_s && k.phase_margin_deg);
  EXPECT_NEAR(*k.gain_margin_factor / *gm, 1.0, 1e-6);
  EXPECT_NEAR(*dm, *k.pm_over_wc_s, lin.control_period_s());
  std::printf(
      "[linear theory] closed form: GM %.6g (%.4g dB) at %.5g Hz, PM %.4g deg at %.5g Hz, delay at instability "
      "%.6g ms (eigenvalues), PM/wc %.6g ms\n",
      *gm, 20 * std::log10(*gm), *k.phase_crossover_hz, *k.phase_margin_deg, *k.gain_crossover_hz, 1e3 * *dm,
      1e3 * *k.pm_over_wc_s);
}

TEST(FreqLinear, BisectedMarginsMatchTheClosedForm) {
  const Scenario sc = load_scenario_string(kLinear, "<test>");
  const LinearPidLoop lin(sc, sc.controllers[0]);
  MarginsRequest rq;
  rq.loop_frequencies_hz = log_spaced(1.0, 4000.0, 24);
  rq.injection_V = 0.1;
  rq.jobs = 2;
  const std::vector<ControllerMargins> m = margins(sc, rq);
  ASSERT_EQ(m.size(), 1u);
  ASSERT_EQ(m[0].gain.status, SearchStatus::kFound);
  ASSERT_EQ(m[0].delay_at_limit_cycle.status, SearchStatus::kFound);
  const double gm = *lin.gain_margin(), dm = *lin.delay_at_instability_s();
  std::printf("[linear theory] bisected GM %.6g vs closed form %.6g (%.3g %%); delay at limit cycle %.6g ms vs at "
              "instability %.6g ms (%.3g %%)\n",
              m[0].gain.factor, gm, 100 * (m[0].gain.factor / gm - 1), 1e3 * m[0].delay_at_limit_cycle.seconds, 1e3 * dm,
              100 * (m[0].delay_at_limit_cycle.seconds / dm - 1));
  EXPECT_NEAR(m[0].gain.factor / gm, 1.0, 0.02);
  EXPECT_NEAR(m[0].delay_at_limit_cycle.seconds / dm, 1.0, 0.02);
  // The margin lies inside the bracket the bisection reports.
  EXPECT_LE(m[0].gain.lower, gm * 1.001);
  EXPECT_GE(m[0].gain.upper, gm * 0.999);
  EXPECT_LE(m[0].delay_at_limit_cycle.lower_s, dm + 1e-12);
  EXPECT_GE(m[0].delay_at_limit_cycle.upper_s, dm - 1e-12);
  // The classical margins of the measured broken loop (refined at the crossovers).
  const ClassicalMargins& k = m[0].classical;
  const LinearPidLoop::Classical kk = lin.classical_margins();
  ASSERT_TRUE(k.gain_margin_db && k.phase_margin_deg && k.pm_over_wc_s);
  EXPECT_NEAR(*k.gain_margin_db, 20.0 * std::log10(*kk.gain_margin_factor), 0.1);
  EXPECT_NEAR(*k.phase_margin_deg, *kk.phase_margin_deg, 1.0);
  EXPECT_NEAR(*k.gain_crossover_hz / *kk.gain_crossover_hz, 1.0, 0.01);
  EXPECT_NEAR(*k.phase_crossover_hz / *kk.phase_crossover_hz, 1.0, 0.01);
  std::printf(
      "[linear theory] measured loop: GM %.5g dB at %.5g Hz (theory %.5g dB at %.5g Hz), PM %.5g deg at %.5g Hz "
      "(theory %.5g deg at %.5g Hz)\n",
      *k.gain_margin_db, *k.phase_crossover_hz, 20.0 * std::log10(*kk.gain_margin_factor), *kk.phase_crossover_hz,
      *k.phase_margin_deg, *k.gain_crossover_hz, *kk.phase_margin_deg, *kk.gain_crossover_hz);
}

TEST(FreqLinear, NonlinearLoopsAreRefused) {
  Scenario sc = load_scenario_string(kLinear, "<test>");
  sc.friction.coulomb_Nm = 0.1;
  EXPECT_TRUE(LinearPidLoop::why_not_linear(sc, sc.controllers[0]).has_value());
  EXPECT_THROW(LinearPidLoop(sc, sc.controllers[0]), OptionError);
  sc.friction.coulomb_Nm = 0.0;
  sc.actuator.saturation_V = 10.0;
  EXPECT_TRUE(LinearPidLoop::why_not_linear(sc, sc.controllers[0]).has_value());
}
