// Logs for the identification tests, simulated by eostab itself: an `eostab
// excite` sequence played open loop by a replay controller into a known plant
// with gyro noise, a 16-bit encoder, a 12-bit PWM amplifier and an input
// delay, recorded through [simulation] measured_log (what the controller saw
// and commanded), the gyro words quantized as a logger would store them.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "eostab/ident/excite.hpp"
#include "eostab/ident/identify.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab::testing {

/// The plant the identifier is not told: the paper's axis with J = 0.72
/// (internal variation of the paper), Coulomb and viscous friction.
struct Truth {
  std::string friction{"coulomb-viscous"};  ///< "none", "coulomb-viscous", "stribeck"
  double inertia_kg_m2{0.72};
  double coulomb_Nm{0.1};
  double static_Nm{0.2};
  double stribeck_velocity_rad_s{0.05};
  double viscous_Nm_s_per_rad{0.05};
  double offset_rad_s2{0.0};  ///< a constant acceleration disturbance
  double delay_s{0.002};      ///< [plant] input_delay_s (a multiple of dt_s = 1e-4)
  double gyro_density_rad_s_rtHz{1e-4};
  double gyro_lsb_rad_s{1e-3};  ///< the logger stores the rate in these steps (0 = unquantized)
  double smoothing_rad_s{1e-3};

  /// a = -(Km Ce / R + Bv) / J with the paper's R, Km, Ce
  [[nodiscard]] double a_per_s() const { return -(6.0 * 1.2 / 7.77 + viscous_Nm_s_per_rad) / inertia_kg_m2; }
  /// b = Ku Km / (J R)
  [[nodiscard]] double b_rad_s2_per_V() const { return 11.0 * 6.0 / (inertia_kg_m2 * 7.77); }
  [[nodiscard]] double coulomb_rad_s2() const { return coulomb_Nm / inertia_kg_m2; }
  [[nodiscard]] double static_rad_s2() const { return static_Nm / inertia_kg_m2; }
};

inline std::string num17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// The scenario that plays `command_csv` into the truth and records it.
inline std::string replay_scenario(const Truth& t, const std::string& command_csv, double duration_s,
                                   std::uint64_t seed) {
  std::string s = "name = \"bench\"\nduration_s = " + num17(duration_s) + "\nseed = " + std::to_string(seed) + "\n";
  s += "[plant]\ninertia_kg_m2 = " + num17(t.inertia_kg_m2) + "\ninput_delay_s = " + num17(t.delay_s) + "\n";
  if (t.friction != "none") {
    s += "[friction]\nmodel = \"" + t.friction + "\"\ncoulomb_Nm = " + num17(t.coulomb_Nm) +
         "\nviscous_Nm_s_per_rad = " + num17(t.viscous_Nm_s_per_rad) + "\nsmoothing_rad_s = " +
         num17(t.smoothing_rad_s) + "\n";
    if (t.friction == "stribeck")
      s += "static_Nm = " + num17(t.static_Nm) + "\nstribeck_velocity_rad_s = " + num17(t.stribeck_velocity_rad_s) +
           "\n";
  } else if (t.viscous_Nm_s_per_rad != 0.0) {
    s += "[friction]\nmodel = \"coulomb-viscous\"\nviscous_Nm_s_per_rad = " + num17(t.viscous_Nm_s_per_rad) + "\n";
  }
  if (t.offset_rad_s2 != 0.0) s += "[[disturbance]]\ntype = \"constant\"\nvalue_rad_s2 = " + num17(t.offset_rad_s2) + "\n";
  s += "[sensors]\ngyro_noise_density_rad_s_rtHz = " + num17(t.gyro_density_rad_s_rtHz) + "\nencoder_bits = 16\n";
  s += "[actuator]\nsaturation_V = 2.0\npwm_bits = 12\n";
  s += "[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-3\nmeasured_log = true\n";
  s += "[[controller]]\ntype = \"replay\"\nfile = \"" + command_csv + "\"\n";
  return s;
}

/// Simulates the experiment; `dir` receives the command file (named by `tag`).
inline ident::LogData simulated_log(const Truth& t, const ident::Excitation& x, std::uint64_t seed,
                                    const std::filesystem::path& dir, const std::string& tag) {
  const std::string cmd = (dir / ("command-" + tag + ".csv")).string();
  {
    std::ofstream out(cmd, std::ios::binary | std::ios::trunc);
    out << ident::excitation_csv(x);
  }
  const double duration = x.t_s.back();
  const Scenario sc = load_scenario_string(replay_scenario(t, cmd, duration, seed), (dir / "bench.toml").string());
  const SimResult r = simulate(sc, sc.controllers.front());
  ident::LogData log;
  log.source = "bench-" + tag + ".csv";
  log.t_s = r.measured.t_s;
  log.u_V = r.measured.u_V;
  log.theta_rad = r.measured.theta_rad;
  log.omega_rad_s = r.measured.omega_rad_s;
  if (t.gyro_lsb_rad_s > 0.0)
    for (double& w : log.omega_rad_s) w = t.gyro_lsb_rad_s * std::nearbyint(w / t.gyro_lsb_rad_s);
  return log;
}

/// A PRBS of `duration_s` at 1 kHz, ±amplitude, band [0.25, 20] Hz.
inline ident::Excitation prbs(double duration_s, double amplitude_V, std::uint64_t seed) {
  ident::ExciteOptions o;
  o.signal = ident::ExciteSignal::kPrbs;
  o.amplitude_V = amplitude_V;
  o.f_lo_hz = 0.25;
  o.f_hi_hz = 20.0;
  o.duration_s = duration_s;
  o.sample_rate_hz = 1000.0;
  o.seed = seed;
  return ident::make_excitation(o);
}

}  // namespace eostab::testing
