// eostab: reference trajectories x_d(t) with their first two derivatives.
#pragma once

#include "eostab/core/types.hpp"

namespace eostab {

enum class ReferenceKind : int {
  kStep = 0,  ///< x_d = offset + amplitude for t >= start_time (ẋd = ẍd = 0)
  kSine = 1,  ///< x_d = offset + amplitude sin(ω (t - start) + phase)
  kRamp = 2,  ///< x_d = offset + slope (t - start) for t >= start
};

struct ReferenceSpec {
  ReferenceKind kind{ReferenceKind::kStep};
  double amplitude_rad{1.0};
  double frequency_rad_s{0.0};
  double phase_rad{0.0};
  double slope_rad_s{0.0};
  double offset_rad{0.0};
  double start_time_s{0.0};

  /// x_d, ẋd, ẍd at time t_s.
  [[nodiscard]] core::Reference<double> at(double t_s) const noexcept;
};

}  // namespace eostab
