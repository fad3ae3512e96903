// eostab: the DC torque-motor pitch axis of the paper, eq. (1)-(2), with
// friction and external disturbances. A pure ODE xdot = f(t, x, u), const.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "eostab/core/types.hpp"

namespace eostab {

/// Motor and load constants of eq. (1). Units in the names.
struct MotorConstants {
  double resistance_ohm{7.77};              ///< R
  double torque_constant_Nm_per_A{6.0};     ///< Km
  double back_emf_V_s_per_rad{1.2};         ///< Ce
  double amplifier_gain{11.0};              ///< Ku [V/V]
  double inertia_kg_m2{0.6};                ///< J (the paper's I in eq. 1)

  /// a = -Km Ce / (J R)   (eq. 2) [1/s]
  [[nodiscard]] double a_per_s() const noexcept {
    return -torque_constant_Nm_per_A * back_emf_V_s_per_rad / (inertia_kg_m2 * resistance_ohm);
  }
  /// b = Ku Km / (J R)   (eq. 2) [rad/s^2 per V]
  [[nodiscard]] double b_rad_s2_per_V() const noexcept {
    return amplifier_gain * torque_constant_Nm_per_A / (inertia_kg_m2 * resistance_ohm);
  }
  [[nodiscard]] core::Model<double> model() const noexcept { return {a_per_s(), b_rad_s2_per_V()}; }
};

enum class FrictionModel : int {
  kNone = 0,
  kCoulombViscous = 1,  ///< Tc·sgn_φ(ω) + Bv·ω
  kStribeck = 2,        ///< (Tc + (Ts - Tc) e^(-(ω/ωs)^2))·sgn_φ(ω) + Bv·ω
  kLuGre = 3,           ///< σ0 z + σ1 z' + Bv ω, z' = ω - σ0|ω| z / g(ω)
};

/// Friction torque opposing the relative rate ω - ω_base [N·m]. sgn_φ is
/// tanh(ω/φ) when smoothing_rad_s = φ > 0 (keeps the ODE well-posed for RK4),
/// the discontinuous sign when φ = 0.
struct FrictionParams {
  FrictionModel model{FrictionModel::kNone};
  double coulomb_Nm{0.0};                 ///< Tc
  double static_Nm{0.0};                  ///< Ts (Stribeck, LuGre)
  double stribeck_velocity_rad_s{0.01};   ///< ωs
  double viscous_Nm_s_per_rad{0.0};       ///< Bv
  double smoothing_rad_s{1e-3};           ///< φ
  double lugre_stiffness_Nm_per_rad{1e4};  ///< σ0
  double lugre_damping_Nm_s_per_rad{100.0};  ///< σ1
};

enum class DisturbanceKind : int {
  kAccelSine = 0,       ///< "sine": A sin(ω t + φ), added to x2' [rad/s^2]
  kAccelConstant = 1,   ///< "constant": value added to x2' [rad/s^2]
  kTorqueSine = 2,      ///< "torque-sine": Td = A sin(ωt + φ), enters as -Td/J [N·m]
  kTorqueConstant = 3,  ///< "torque-constant": Td = value, enters as -Td/J [N·m]
};

struct Disturbance {
  DisturbanceKind kind{DisturbanceKind::kAccelSine};
  double amplitude{0.0};        ///< rad/s^2 or N·m by kind (sine)
  double value{0.0};            ///< rad/s^2 or N·m by kind (constant)
  double frequency_rad_s{0.0};
  double phase_rad{0.0};
  double start_time_s{0.0};     ///< zero before this time
};

/// Plant state: θ, ω and the LuGre bristle state z.
struct PlantState {
  double theta_rad{0};
  double omega_rad_s{0};
  double z_rad{0};
};
inline constexpr std::size_t kPlantStates = 3;
using StateVector = std::array<double, kPlantStates>;

/// The true plant. `actual` may differ from the nominal constants the
/// controller uses (internal parameter variation).
class Plant {
 public:
  Plant(const MotorConstants& actual, const FrictionParams& friction,
        std::vector<Disturbance> disturbances);

  /// xdot = f(t, x, u) with u held [V]. base_rate_rad_s is the carrier's rate
  /// that friction couples through the bearings (0 for a fixed base).
  [[nodiscard]] StateVector derivative(double t_s, const StateVector& x, double u_V,
                                       double base_rate_rad_s = 0.0) const noexcept;

  /// Friction torque [N·m] at relative rate w and bristle state z.
  [[nodiscard]] double friction_torque_Nm(double w_rel_rad_s, double z_rad) const noexcept;
  /// Sum of the external disturbances as an acceleration on x2' [rad/s^2].
  [[nodiscard]] double external_accel_rad_s2(double t_s) const noexcept;

  [[nodiscard]] const MotorConstants& actual() const noexcept { return actual_; }

 private:
  MotorConstants actual_;
  FrictionParams friction_;
  std::vector<Disturbance> disturbances_;
  double a_;
  double b_;
  double inv_j_;
};

}  // namespace eostab
