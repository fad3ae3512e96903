// eostab: the two-axis gimbal (docs/two-axis.md). A yaw frame turns about the
// base's z axis by ψ, a pitch frame about the yaw frame's y axis by θ, and the
// line of sight (LOS) is the pitch frame's x axis. Axes: x forward, y right,
// z down (body axes of the carrier); the base's body rate is ω_b = (p, q, r).
//
// The `kinematic` coupling: each axis is the paper's single axis (the same
// Plant, friction, Sensors and amplifier code) in its own inertial rate about
// its joint axis, with the carrier's rate projected on that axis as its base
// rate; the joint angles, the pitch-frame gyros and the LOS follow from the
// frame kinematics below (eq. numbers of docs/two-axis.md).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"
#include "eostab/sim/trace.hpp"

namespace eostab::gimbal {

using Vec3 = std::array<double, 3>;
/// A unit quaternion (w, x, y, z): the base's attitude, base -> inertial.
using Quat = std::array<double, 4>;

[[nodiscard]] inline double dot(const Vec3& a, const Vec3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
[[nodiscard]] inline Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// ω_yaw = R_z(ψ)ᵀ ω_b + (0, 0, ψ̇)   (eq. 3): the yaw frame's inertial rate in yaw-frame axes [rad/s].
[[nodiscard]] Vec3 yaw_frame_rate(const Vec3& w_base, double psi_rad, double psi_dot_rad_s) noexcept;
/// ω_pitch = R_y(θ)ᵀ ω_yaw + (0, θ̇, 0)   (eq. 4): the pitch frame's inertial rate in pitch-frame axes [rad/s].
[[nodiscard]] Vec3 pitch_frame_rate(const Vec3& w_yaw, double theta_rad, double theta_dot_rad_s) noexcept;
/// ℓ_b = R_z(ψ) R_y(θ) e_x = (cos ψ cos θ, sin ψ cos θ, -sin θ)   (eq. 5): the LOS in base axes.
[[nodiscard]] Vec3 los_in_base(double psi_rad, double theta_rad) noexcept;
/// v rotated by the attitude q (base -> inertial): ℓ = R(q) ℓ_b   (eq. 6).
[[nodiscard]] Vec3 rotate(const Quat& q, const Vec3& v) noexcept;
/// q̇ = ½ q ⊗ (0, ω_b)   (eq. 7): the attitude's rate for the body rate ω_b.
[[nodiscard]] Quat attitude_rate(const Quat& q, const Vec3& w_base) noexcept;
/// The commanded LOS at azimuth λ and elevation ε (inertial axes, z down):
/// ℓ_c = (cos ε cos λ, cos ε sin λ, -sin ε)   (eq. 8).
[[nodiscard]] Vec3 los_command(double azimuth_rad, double elevation_rad) noexcept;
/// The angle between two directions, atan2(|a × b|, a · b)   (eq. 9) [rad]:
/// exact near 0, where acos(a · b) loses half the digits.
[[nodiscard]] double angle_between(const Vec3& a, const Vec3& b) noexcept;
/// The LOS error on the sky at the command (λ, ε)   (eq. 10): the components
/// of ℓ along ∂ℓ_c/∂λ / cos ε (cross-elevation, "az") and ∂ℓ_c/∂ε ("el") [rad].
struct SkyError {
  double az_rad{0};
  double el_rad{0};
};
[[nodiscard]] SkyError sky_error(const Vec3& los, double azimuth_rad, double elevation_rad) noexcept;

/// |cos θ| below this is held at it in the secant correction σ = g_z / cos θ
/// (eq. 12): the yaw channel loses authority at the zenith (gimbal lock).
inline constexpr double kMinSecantCos = 0.05;

/// What the kinematics give for the axis rates (ω_y about the yaw axis,
/// ω_p about the pitch axis, both inertial) at joint angles (ψ, θ).
struct KinematicRates {
  double yaw_base_rad_s{0};    ///< b_y = (R_zᵀ ω_b)_z = r: the base rate under the yaw axis   (eq. 11)
  double pitch_base_rad_s{0};  ///< b_p = ω_yaw,y = -p sin ψ + q cos ψ: the rate under the pitch axis   (eq. 11)
  double psi_dot_rad_s{0};     ///< ψ̇ = ω_y - b_y
  double theta_dot_rad_s{0};   ///< θ̇ = ω_p - b_p
  double gyro_y_rad_s{0};      ///< g_y = ω_pitch,y = ω_p: the pitch-frame y gyro
  double gyro_z_rad_s{0};      ///< g_z = ω_pitch,z = sin θ ω_yaw,x + cos θ ω_y: the pitch-frame z gyro
  double secant_rad_s{0};      ///< σ = g_z / cos θ (|cos θ| >= kMinSecantCos): the yaw channel's rate   (eq. 12)
};
[[nodiscard]] KinematicRates kinematic_rates(const Vec3& w_base, double psi_rad, double theta_rad, double omega_yaw_rad_s,
                                             double omega_pitch_rad_s) noexcept;

/// The carrier's body rates (p, q, r)(t) from a scenario's BodyRateSpec.
class BodyRates {
 public:
  BodyRates(const BodyRateSpec& spec, double duration_s, std::uint64_t seed);
  [[nodiscard]] Vec3 at(double t_s) const noexcept { return {p_.rate_rad_s(t_s), q_.rate_rad_s(t_s), r_.rate_rad_s(t_s)}; }

 private:
  BaseMotion p_, q_, r_;
};

/// The LOS of a run, one row per log tick.
struct LosTrace {
  std::vector<double> t_s;
  std::vector<double> los_error_rad;     ///< angle between commanded and actual LOS, inertial   (eq. 9)
  std::vector<double> az_error_rad;      ///< sky components   (eq. 10)
  std::vector<double> el_error_rad;
  std::vector<double> los_azimuth_rad;   ///< the actual LOS's azimuth atan2(ℓ_y, ℓ_x)
  std::vector<double> los_elevation_rad; ///< and elevation asin(-ℓ_z)
  std::vector<double> psi_rad;           ///< joint angles
  std::vector<double> theta_rad;
  [[nodiscard]] std::size_t size() const noexcept { return t_s.size(); }
};
inline constexpr const char* kLosCsvHeader =
    "t_s,los_error_rad,az_error_rad,el_error_rad,los_azimuth_rad,los_elevation_rad,psi_rad,theta_rad";
[[nodiscard]] std::string los_trace_to_csv(const LosTrace& trace, const std::string& comments = {});

/// One controller on both axes of a two-axis scenario.
struct GimbalResult {
  std::string controller;
  /// The yaw channel: θ = the measured LOS azimuth (eq. 13) against the
  /// commanded azimuth, ω = σ (eq. 12), and the yaw motor's u, s, D, D̂, γ.
  SimResult yaw;
  /// The pitch channel: θ = the measured LOS elevation (eq. 13), ω = g_y;
  /// on a fixed base exactly a single-axis run's trace.
  SimResult pitch;
  LosTrace los;
  bool diverged{false};  ///< either axis failed (see yaw/pitch status and message)
  std::string message;
};

/// Simulate one controller on both axes (`scenario` two-axis; each axis runs
/// the controller's law, the yaw axis with ControllerSpec::yaw_params). Real-
/// time safe inside the loop; never throws for numerical trouble (a failing
/// axis stops the run, as simulate() does). std::invalid_argument for a
/// scenario that is not two-axis.
[[nodiscard]] GimbalResult simulate_gimbal(const Scenario& scenario, const ControllerSpec& controller);

/// The LOS metrics of a run (docs/two-axis.md), over the samples after
/// [metrics] transient_s: RMS and max of los_error_rad, and the jitter, the
/// RMS of the sky error (az, el) about its mean. NaN without samples there.
struct LosMetrics {
  double los_rms_error_rad{0};
  double los_max_error_rad{0};
  double los_jitter_rms_rad{0};
};
[[nodiscard]] LosMetrics los_metrics(const LosTrace& trace, double transient_s) noexcept;

}  // namespace eostab::gimbal
