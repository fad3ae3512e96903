// eostab serve, issue 24 item 3: the frequency tab's points and margins
// (eostab/serve/frequency.hpp) against the engine of `eostab freq` and the
// closed form of a loop tuned by the page's PID map (eostab/serve/tuner.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "eostab/freq/stepped_sine.hpp"
#include "eostab/serve/api.hpp"
#include "eostab/serve/frequency.hpp"
#include "eostab/serve/tuner.hpp"

namespace {

using nlohmann::json;

/// A linear loop: the paper's plant without friction or disturbance, one PID
/// with the gains of the tuner's map (T3) for ω_n = 2π rad/s, ρ = 0.5 (ζ = 0.75).
struct FreqLoop {
  std::string text;
  double b, kp_rate, kp_angle;
};

FreqLoop freq_loop() {
  const eostab::core::Model<double> m{-7.2 / 4.662, 66.0 / 4.662};
  const eostab::core::PidParams<double> p = eostab::serve::tune_pid({}, m, {2.0 * std::numbers::pi, 0.5});
  char gains[256];
  std::snprintf(gains, sizeof gains, "angle_kp = %.17g\nangle_ki = 0.0\nrate_kp = %.17g\nrate_ki = %.17g\n", p.angle_kp,
                p.rate_kp, p.rate_ki);
  return {std::string("name = \"linear\"\nduration_s = 1.0\n[reference]\ntype = \"step\"\namplitude_rad = 0.0\n"
                      "[[controller]]\ntype = \"pid\"\n") +
              gains,
          m.b_rad_s2_per_V, p.rate_kp, p.angle_kp};
}

/// L(jω) of the map's loop: (kp_ω + ki_ω/s)(kp_θ + s) b/(s(s - a)) = b kp_ω (s + kp_θ)/s² (the PI's zero cancels a).
std::complex<double> freq_loop_l(const FreqLoop& l, double f_hz) {
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz);
  return l.b * l.kp_rate * (s + l.kp_angle) / (s * s);
}

}  // namespace

TEST(ServeFrequency, APointIsTheFreqEnginesMeasurementAndTheBrokenLoopIsTheClosedForm) {
  const FreqLoop l = freq_loop();
  const json body{{"scenario", l.text}, {"controller", "pid"}, {"loop", "broken"}, {"f_hz", 1.0}};
  const json p = eostab::serve::frequency_point_json(body, {});
  // The engine of `eostab freq`, called directly: the same numbers.
  const eostab::Scenario sc = eostab::serve::load_checked({l.text, "page.toml", {}}, {});
  const eostab::freq::FrequencyPoint e = eostab::freq::measure_frequency(
      sc, sc.controllers[0], eostab::freq::Input::kPlantInput, eostab::freq::Output::kLoop, 1.0, 1.0, {});
  EXPECT_EQ(p["gain_db"].get<double>(), e.gain_db);
  EXPECT_EQ(p["phase_deg"].get<double>(), e.phase_deg);
  EXPECT_EQ(p["status"], "ok");
  EXPECT_GT(p["coherence"].get<double>(), 0.999);  // a linear loop
  // L = b kp_ω (s + kp_θ)/s² at 1 Hz; the 10 kHz loop's sampling costs under 0.1°.
  const std::complex<double> want = freq_loop_l(l, p["frequency_hz"].get<double>());
  EXPECT_NEAR(p["gain_db"].get<double>(), 20.0 * std::log10(std::abs(want)), 0.02);
  EXPECT_NEAR(p["phase_deg"].get<double>(), std::arg(want) * 180.0 / std::numbers::pi, 0.2);
  // The closed loop: reference -> angle.
  const json c = eostab::serve::frequency_point_json(
      {{"scenario", l.text}, {"controller", "pid"}, {"loop", "closed"}, {"f_hz", 1.0}}, {});
  EXPECT_EQ(c["loop"], "closed");
  EXPECT_EQ(c["gain_db"].get<double>(),
            eostab::freq::measure_frequency(sc, sc.controllers[0], eostab::freq::Input::kReference,
                                            eostab::freq::Output::kAngle, 1e-2, 1.0, {})
                .gain_db);
  // Beyond Nyquist or too slow for --max-duration: refused before any work.
  EXPECT_THROW((void)eostab::serve::frequency_point_json(
                   {{"scenario", l.text}, {"controller", "pid"}, {"loop", "closed"}, {"f_hz", 6000.0}}, {}),
               eostab::serve::ApiError);
  EXPECT_THROW((void)eostab::serve::frequency_point_json(
                   {{"scenario", l.text}, {"controller", "pid"}, {"loop", "closed"}, {"f_hz", 0.001}}, {}),
               eostab::serve::ApiError);
}

TEST(ServeFrequency, TheMarginsOfTheMeasuredLoopAreThoseOfItsClosedForm) {
  const FreqLoop l = freq_loop();
  json points = json::array();
  for (const double f : eostab::freq::log_spaced(0.5, 5.0, 9)) {
    const json p =
        eostab::serve::frequency_point_json({{"scenario", l.text}, {"controller", "pid"}, {"loop", "broken"}, {"f_hz", f}}, {});
    points.push_back({{"frequency_hz", p["frequency_hz"]}, {"re", p["re"]}, {"im", p["im"]}, {"coherence", p["coherence"]}});
  }
  const json m = eostab::serve::frequency_margins_json({{"points", points}});
  // |L| = 1 where ω_c² = ω_n² (2ζ² + sqrt(4ζ⁴ + 1)); PM = atan(ω_c / kp_θ) (the phase is -180° + atan(ω/kp_θ),
  // never -180°: no phase crossover, no gain margin).
  const double wn = 2.0 * std::numbers::pi, zeta = 0.75;
  const double wc = wn * std::sqrt(2.0 * zeta * zeta + std::sqrt(4.0 * std::pow(zeta, 4) + 1.0));
  EXPECT_NEAR(m["gain_crossover_hz"].get<double>(), wc / (2.0 * std::numbers::pi), 0.02 * wc / (2.0 * std::numbers::pi));
  EXPECT_NEAR(m["phase_margin_deg"].get<double>(), std::atan(wc / l.kp_angle) * 180.0 / std::numbers::pi, 1.0);
  EXPECT_TRUE(m["gain_margin_db"].is_null());
  EXPECT_THROW((void)eostab::serve::frequency_margins_json({{"points", {{{"frequency_hz", 1.0}}}}}), eostab::serve::ApiError);
}
