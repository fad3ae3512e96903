// eostab: what the controller measures. The true state (θ, ω) is sampled at
// the control tick and passed through
//   angle:  encoder quantization  θ_m = q · round(θ / q),  q = 2π / counts   [rad]
//   rate:   gyro                   ω_m = ω + b + σ n_k,  σ = N_d · sqrt(f_s),  n_k ~ N(0, 1)
//           or encoder differentiation  ω_m = LPF{(θ_m,k - θ_m,k-1) / T}, first order at f_c
//   delay:  the pair (θ_m, ω_m) reaches the controller `sample_delay_samples` ticks later.
// N_d is the gyro's white-noise (rate noise / angle random walk) density
// [rad/s/√Hz]; sampling white noise of one-sided density N_d at f_s = 1/T gives
// a discrete sequence of standard deviation N_d √f_s (IEEE Std 952 gyro model).
// Everything defaults to off, and then the measurement is the true state.
// Real-time safe: sample() does not allocate (fixed-size delay line).
#pragma once

#include <array>
#include <cstdint>

#include "eostab/core/types.hpp"
#include "eostab/sim/random.hpp"

namespace eostab {

enum class RateSource : int {
  kGyro = 0,     ///< "gyro": true rate + bias + white noise
  kEncoder = 1,  ///< "encoder": filtered difference of the quantized angle
};

/// Longest sensor or computation delay, in control samples.
inline constexpr int kMaxDelaySamples = 64;

/// [sensors] of a scenario file; every field mirrors one key.
struct SensorSpec {
  double encoder_counts_per_rev{0};         ///< 0 = ideal angle; `encoder_bits` sets 2^bits
  double gyro_noise_density_rad_s_rtHz{0};  ///< N_d [rad/s/√Hz], 0 = none
  double gyro_bias_rad_s{0};                ///< b [rad/s]
  int sample_delay_samples{0};              ///< whole control samples, 0..kMaxDelaySamples
  RateSource rate_source{RateSource::kGyro};
  double rate_filter_cutoff_hz{200.0};  ///< f_c of the encoder-differentiation low-pass [Hz]

  /// Whether any option differs from the ideal sensor.
  [[nodiscard]] bool enabled() const noexcept {
    return encoder_counts_per_rev > 0 || gyro_noise_density_rad_s_rtHz > 0 || gyro_bias_rad_s != 0 ||
           sample_delay_samples > 0 || rate_source != RateSource::kGyro;
  }
};

/// θ quantized to the nearest multiple of q = 2π / counts (counts <= 0: θ unchanged).
[[nodiscard]] double quantize_angle(double theta_rad, double counts_per_rev) noexcept;

/// A fixed-capacity delay line of `delay` samples (0 = pass-through). The
/// first value pushed fills the line, so the output is defined from tick 0.
template <class V>
class DelayLine {
 public:
  explicit DelayLine(int delay = 0) noexcept
      : delay_(delay < 0 ? 0 : (delay > kMaxDelaySamples ? kMaxDelaySamples : delay)) {}
  /// Push this tick's value; returns the value of `delay` ticks ago.
  V push(const V& v) noexcept {
    if (delay_ == 0) return v;
    if (!primed_) {
      buf_.fill(v);
      primed_ = true;
    }
    buf_[static_cast<std::size_t>(head_)] = v;
    int tail = head_ - delay_;
    if (tail < 0) tail += kMaxDelaySamples + 1;
    head_ = head_ == kMaxDelaySamples ? 0 : head_ + 1;
    return buf_[static_cast<std::size_t>(tail)];
  }
  /// Fill the line with v (e.g. a zero command before the first tick).
  void fill(const V& v) noexcept {
    buf_.fill(v);
    primed_ = true;
  }

 private:
  std::array<V, kMaxDelaySamples + 1> buf_{};
  int delay_{0};
  int head_{0};
  bool primed_{false};
};

class Sensors {
 public:
  /// sample_period_s is the control period T (one sample per control tick).
  Sensors(const SensorSpec& spec, double sample_period_s, std::uint64_t seed) noexcept;

  /// The measurement the controller sees at this tick, from the true state.
  core::Measurement<double> sample(double theta_rad, double omega_rad_s) noexcept;

  /// Standard deviation of one gyro noise sample, N_d √(1/T) [rad/s].
  [[nodiscard]] double gyro_sigma_rad_s() const noexcept { return gyro_sigma_; }

 private:
  SensorSpec spec_;
  double period_s_;
  double gyro_sigma_;
  double filter_alpha_;  ///< 1 - e^(-2π f_c T)
  Rng rng_;
  DelayLine<core::Measurement<double>> delay_;
  double theta_prev_{0};
  double rate_filtered_{0};
  bool started_{false};
};

}  // namespace eostab
