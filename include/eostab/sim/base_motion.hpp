// eostab: the carrier's (UAV's) angular rate about the pitch axis, ω_base(t).
// It couples into the pitch axis through the bearing friction, which opposes
// the relative rate ω - ω_base (eostab/plant.hpp). Profiles:
//   sine:   ω_base = A sin(ω t + φ)
//   random: a first-order Gauss-Markov (Ornstein-Uhlenbeck) rate of standard
//           deviation σ and bandwidth f_b [Hz] (τ = 1/(2π f_b)), generated at
//           sample_period_s with the exact discretisation
//             x_{k+1} = e^(-T/τ) x_k + σ sqrt(1 - e^(-2T/τ)) n_k,   x_0 ~ N(0, σ²)
//           and linearly interpolated; seeded by the scenario seed.
//   csv:    a recorded profile, columns t_s,rate_rad_s, linearly interpolated,
//           held constant before the first and after the last sample.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace eostab {

enum class BaseMotionKind : int { kNone = 0, kSine = 1, kRandom = 2, kCsv = 3 };

/// A sampled profile: strictly increasing t_s with one rate per time.
struct BaseProfile {
  std::vector<double> t_s;
  std::vector<double> rate_rad_s;
};

/// [base_motion] of a scenario file.
struct BaseMotionSpec {
  BaseMotionKind kind{BaseMotionKind::kNone};
  double amplitude_rad_s{0};                   ///< sine A
  double frequency_rad_s{0};                   ///< sine ω
  double phase_rad{0};                         ///< sine φ
  double rms_rad_s{0};                         ///< random σ
  double bandwidth_hz{1.0};                    ///< random f_b
  double sample_period_s{1e-3};                ///< random generation period T
  std::string file;                            ///< csv path as written (resolved against the scenario folder)
  std::shared_ptr<const BaseProfile> profile;  ///< csv data, loaded with the scenario
};

/// Parses the CSV text of a base-rate profile (header "t_s,rate_rad_s");
/// throws std::runtime_error naming the line.
[[nodiscard]] BaseProfile parse_base_profile_csv(const std::string& text, const std::string& source);

class BaseMotion {
 public:
  /// Builds the profile for [0, duration_s] (allocates for `random`; call
  /// before the time loop).
  BaseMotion(const BaseMotionSpec& spec, double duration_s, std::uint64_t seed);

  /// ω_base(t) [rad/s]; 0 for kNone. Real-time safe.
  [[nodiscard]] double rate_rad_s(double t_s) const noexcept {
    if (kind_ == BaseMotionKind::kNone) return 0.0;
    return eval(t_s);
  }
  [[nodiscard]] bool active() const noexcept { return kind_ != BaseMotionKind::kNone; }

 private:
  [[nodiscard]] double eval(double t_s) const noexcept;
  BaseMotionKind kind_;
  double amplitude_{0}, frequency_{0}, phase_{0};
  double t0_{0}, period_{1};
  std::vector<double> uniform_;                 ///< random: samples at t0 + k period
  std::shared_ptr<const BaseProfile> profile_;  ///< csv
};

}  // namespace eostab
