// eostab (internal): what the frequency engines share: 2π, the control period
// as the simulator rounds it, and the number format of their messages.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include "eostab/sim/scenario.hpp"

namespace eostab::freq::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The control period as the simulator runs it: a whole number of steps dt, at least one.
[[nodiscard]] inline double control_period(const Scenario& sc) {
  const SimulationSpec& s = sc.simulation;
  const auto m = std::max<std::int64_t>(1, std::llround(s.control_period_s / s.dt_s));
  return static_cast<double>(m) * s.dt_s;
}

/// "%.6g", for messages and reports.
[[nodiscard]] inline std::string num6(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// PM/ω_c [s]: the added delay that closes a phase margin pm_deg [°] at the
/// gain crossover crossover_hz [Hz] of a linear loop (a delay τ adds −ω τ of phase).
[[nodiscard]] inline double pm_over_wc_s(double pm_deg, double crossover_hz) {
  return pm_deg * std::numbers::pi / 180.0 / (2.0 * std::numbers::pi * crossover_hz);
}

}  // namespace eostab::freq::detail
