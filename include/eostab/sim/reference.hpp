// eostab: reference trajectories x_d(t) with their first two derivatives.
#pragma once

#include "eostab/core/types.hpp"
#include "eostab/signal/signals.hpp"

namespace eostab {

enum class ReferenceKind : int {
  kStep = 0,       ///< x_d = offset + amplitude for t >= start_time (ẋd = ẍd = 0)
  kSine = 1,       ///< x_d = offset + amplitude sin(ω (t - start) + phase)
  kRamp = 2,       ///< x_d = offset + slope (t - start) for t >= start
  kChirp = 3,      ///< x_d = offset + signal::Chirp(t - start) for t >= start, offset before
  kMultisine = 4,  ///< x_d = offset + signal::Multisine(t - start) for t >= start, its t = 0 value before
  kSquare = 5,     ///< x_d = offset + amplitude on even hold_s intervals after start, offset on odd ones and before
};

struct ReferenceSpec {
  ReferenceKind kind{ReferenceKind::kStep};
  double amplitude_rad{1.0};
  double frequency_rad_s{0.0};
  double phase_rad{0.0};
  double slope_rad_s{0.0};
  double offset_rad{0.0};
  double start_time_s{0.0};
  double hold_s{1.0};  ///< kSquare: time between steps [s]
  signal::Chirp chirp{};          ///< kChirp (its amplitude is amplitude_rad)
  signal::Multisine multisine{};  ///< kMultisine: the tones, built at load

  /// x_d, ẋd, ẍd at time t_s.
  [[nodiscard]] core::Reference<double> at(double t_s) const noexcept;
};

}  // namespace eostab
