// eostab: the power amplifier between the controller and the motor.
//   PWM resolution:  U_q = q · round(U / q),  q = U_max / 2^(bits-1)   [V]
//   saturation:      U_applied = clamp(U_q, -U_max, U_max)
// This is the amplifier's own limit, applied in the plant whatever the
// controller's output_limit_V says (the controller does not know about it
// unless its own output_limit_V is set). Off by default (U_max = 0).
// Real-time safe.
#pragma once

#include <cmath>

namespace eostab {

/// [actuator] of a scenario file.
struct ActuatorSpec {
  double saturation_V{0};  ///< U_max, 0 = no saturation [V]
  int pwm_bits{0};         ///< PWM resolution over ±U_max, 0 = ideal (needs saturation_V > 0)

  [[nodiscard]] bool enabled() const noexcept { return saturation_V > 0 || pwm_bits > 0; }

  /// The voltage the amplifier applies for the command u_V.
  [[nodiscard]] double apply(double u_V) const noexcept {
    double u = u_V;
    if (pwm_bits > 0 && saturation_V > 0) {
      const double q = saturation_V / std::ldexp(1.0, pwm_bits - 1);  // U_max / 2^(bits-1)
      u = q * std::nearbyint(u / q);
    }
    if (saturation_V > 0) u = u > saturation_V ? saturation_V : (u < -saturation_V ? -saturation_V : u);
    return u;
  }
};

}  // namespace eostab
