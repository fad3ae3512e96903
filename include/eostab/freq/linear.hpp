// eostab: linear theory of the cascaded PID loop, the check of the measured
// frequency responses and margins. The exact discrete-time loop at the control
// period T: the plant x = (θ, ω), ẋ = A x + B u + B_w ω_base + B_d D, with
// A = [[0, 1], [0, α]], α = a - Bv/J (viscous friction on ω - ω_base),
// B = (0, b), B_w = (0, Bv/J), B_d = (0, 1), discretised exactly under the
// zero-order hold (with a computation delay τ = n T + τ', 0 <= τ' < T, split
// over two held commands), the sinusoidal continuous inputs integrated exactly
// over each period, and the PID of eostab/core/pid.hpp in its discrete form
// (integrators, derivative filter, feed-forward). docs/freq.md derives it.
//
// Valid when the loop is linear: a PID without output or rate limit, friction
// none or viscous only, ideal sensors and amplifier. Responses use the
// conventions of measure_frequency(), so the two can be compared directly.
#pragma once

#include <complex>
#include <optional>
#include <string>

#include "eostab/freq/stepped_sine.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::freq {

class LinearPidLoop {
 public:
  /// Why this controller in this scenario is not a linear loop, or nullopt.
  [[nodiscard]] static std::optional<std::string> why_not_linear(const Scenario& sc, const ControllerSpec& c);

  /// Throws OptionError (with why_not_linear's reason) when not linear.
  LinearPidLoop(const Scenario& sc, const ControllerSpec& c);

  /// output/input at f [Hz] in the steady state, sampled at the control ticks,
  /// with the plant gain b scaled by gain_factor and added_delay_s of extra
  /// command delay. Input kPlantInput with output kLoop is the loop transfer
  /// L = -u_c/u_p (integer delays only: added_delay_s a multiple of T).
  [[nodiscard]] std::complex<double> response(Input input, Output output, double f_hz, double gain_factor = 1.0,
                                              double added_delay_s = 0.0) const;
  /// L(e^(jωT)) = -u_c/u_p, the loop broken at the plant input.
  [[nodiscard]] std::complex<double> loop(double f_hz) const {
    return response(Input::kPlantInput, Output::kLoop, f_hz);
  }

  /// Largest |eigenvalue| of the closed loop's state matrix (stable iff < 1).
  [[nodiscard]] double spectral_radius(double gain_factor = 1.0, double added_delay_s = 0.0) const;

  /// The factor on b at which the closed loop first becomes unstable (a
  /// closed-loop pole reaches the unit circle), scanning up from 1 in steps of
  /// 1 % then bisecting; nullopt if stable up to max_factor or unstable at 1.
  [[nodiscard]] std::optional<double> gain_margin(double max_factor = 1e4) const;
  /// The added delay [s] at which the closed loop first becomes unstable (a
  /// pole reaches the unit circle), scanning in steps of T/2 then bisecting
  /// (continuous τ); nullopt if stable up to max_delay_s or unstable at 0.
  [[nodiscard]] std::optional<double> delay_at_instability_s(double max_delay_s = 1.0) const;

  /// Classical margins from L(e^(jωT)) on a dense grid refined by bisection:
  /// gain margin 1/|L| at the phase crossovers (arg L = ±180°) with |L| < 1,
  /// phase margin 180° + arg L at the gain crossovers (|L| = 1), and
  /// PM/ω_c, the delay that closes it (exact for whole-sample delays).
  struct Classical {
    std::optional<double> gain_margin_factor, phase_crossover_hz;
    std::optional<double> phase_margin_deg, gain_crossover_hz, pm_over_wc_s;
  };
  [[nodiscard]] Classical classical_margins() const;

  [[nodiscard]] double control_period_s() const noexcept { return T_; }

 private:
  double T_{0};           ///< control period
  double alpha_{0};       ///< α = a - Bv/J of the true plant [1/s]
  double b_{0};           ///< true b [rad/s² per V]
  double beta_w_{0};      ///< Bv/J, the base-rate coupling [1/s]
  int delay_samples_{0};  ///< [simulation] computation_delay_samples
  core::PidParams<double> pid_{};
};

}  // namespace eostab::freq
