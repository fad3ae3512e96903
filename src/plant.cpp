#include "eostab/plant.hpp"

#include <cmath>
#include <utility>

namespace eostab {

Plant::Plant(const MotorConstants& actual, const FrictionParams& friction,
             std::vector<Disturbance> disturbances)
    : actual_(actual),
      friction_(friction),
      disturbances_(std::move(disturbances)),
      a_(actual.a_per_s()),
      b_(actual.b_rad_s2_per_V()),
      inv_j_(1.0 / actual.inertia_kg_m2) {}

namespace {
// sgn_φ(w): tanh(w/φ) for φ > 0, sign(w) for φ = 0.
double smooth_sign(double w, double phi) noexcept {
  if (phi > 0.0) return std::tanh(w / phi);
  return w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
}
// Stribeck curve g(w) = Tc + (Ts - Tc) e^(-(w/ws)^2) [N·m]
double stribeck_curve(const FrictionParams& f, double w) noexcept {
  const double r = w / f.stribeck_velocity_rad_s;
  return f.coulomb_Nm + (f.static_Nm - f.coulomb_Nm) * std::exp(-r * r);
}
// LuGre bristle dynamics z' = w - σ0 |w| z / g(w)
double lugre_zdot(const FrictionParams& f, double w, double z) noexcept {
  const double g = stribeck_curve(f, w);
  return w - f.lugre_stiffness_Nm_per_rad * std::fabs(w) * z / g;
}
}  // namespace

double Plant::friction_torque_Nm(double w, double z) const noexcept {
  const FrictionParams& f = friction_;
  switch (f.model) {
    case FrictionModel::kNone:
      return 0.0;
    case FrictionModel::kCoulombViscous:
      return f.coulomb_Nm * smooth_sign(w, f.smoothing_rad_s) + f.viscous_Nm_s_per_rad * w;
    case FrictionModel::kStribeck:
      return stribeck_curve(f, w) * smooth_sign(w, f.smoothing_rad_s) + f.viscous_Nm_s_per_rad * w;
    case FrictionModel::kLuGre: {
      // F = σ0 z + σ1 z' + Bv w
      const double zdot = lugre_zdot(f, w, z);
      return f.lugre_stiffness_Nm_per_rad * z + f.lugre_damping_Nm_s_per_rad * zdot +
             f.viscous_Nm_s_per_rad * w;
    }
  }
  return 0.0;
}

double Plant::external_accel_rad_s2(double t) const noexcept {
  double acc = 0.0;
  for (const Disturbance& d : disturbances_) {
    if (t < d.start_time_s) continue;
    switch (d.kind) {
      case DisturbanceKind::kAccelSine:
        acc += d.amplitude * std::sin(d.frequency_rad_s * t + d.phase_rad);
        break;
      case DisturbanceKind::kAccelConstant:
        acc += d.value;
        break;
      case DisturbanceKind::kTorqueSine:  // Td enters eq. (1) as -Td/J
        acc -= d.amplitude * std::sin(d.frequency_rad_s * t + d.phase_rad) * inv_j_;
        break;
      case DisturbanceKind::kTorqueConstant:
        acc -= d.value * inv_j_;
        break;
    }
  }
  return acc;
}

StateVector Plant::derivative(double t, const StateVector& x, double u, double base_rate) const noexcept {
  const double w = x[1];
  const double w_rel = w - base_rate;
  const double tf = friction_torque_Nm(w_rel, x[2]);
  // x1' = x2;  x2' = a x2 + b U - Tf/J + D_ext   (eq. 1-2 with the true constants)
  StateVector dx{};
  dx[0] = w;
  dx[1] = a_ * w + b_ * u - tf * inv_j_ + external_accel_rad_s2(t);
  dx[2] = friction_.model == FrictionModel::kLuGre ? lugre_zdot(friction_, w_rel, x[2]) : 0.0;
  return dx;
}

}  // namespace eostab
