// eostab: the [gimbal] part of a scenario (docs/two-axis.md): which axes the
// gimbal has, how they couple, and the yaw axis's own plant, friction,
// sensors, amplifier and reference. The pitch axis is the scenario's
// single-axis fields ([plant], [friction], ... or [axis.pitch]), so a
// single-axis scenario is the gimbal with axes = ["pitch"].
#pragma once

#include <memory>
#include <vector>

#include "eostab/sim/actuator.hpp"
#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/plant.hpp"
#include "eostab/sim/reference.hpp"
#include "eostab/sim/sensors.hpp"

namespace eostab {

/// `[gimbal] coupling`.
enum class GimbalCoupling : int {
  kKinematic = 0,  ///< base rates projected into each axis; each axis otherwise the single-axis model
  kRigidBody = 1,  ///< Euler's equations with inertia tensors (refused by the loader: not implemented yet)
};

/// One axis of the gimbal: the keys of [plant] and its companion sections.
struct AxisSpec {
  MotorConstants nominal;  ///< what the axis's controller uses
  MotorConstants actual;   ///< the true motor
  double initial_angle_rad{0.0};   ///< the joint angle at t = 0 (= the LOS azimuth/elevation then) [rad]
  double initial_rate_rad_s{0.0};  ///< the axis's inertial rate at t = 0 [rad/s]
  FrictionParams friction;
  std::vector<Disturbance> disturbances;
  ReferenceSpec reference;  ///< yaw: the commanded LOS azimuth; pitch: the commanded LOS elevation
  SensorSpec sensors;
  ActuatorSpec actuator;
};

/// The carrier's body rates (p, q, r) about its x, y, z axes, each a
/// single-axis base-rate profile (eostab/sim/base_motion.hpp): a body-rate
/// CSV (t_s,p_rad_s,q_rad_s,r_rad_s) fills all three as csv profiles; a
/// single-rate [base_motion] profile (sine, random, csv, psd) is q, the rate
/// about the pitch axis, as in a single-axis scenario.
struct BodyRateSpec {
  BaseMotionSpec p, q, r;
};

/// [gimbal] with [axis.yaw].
struct GimbalSpec {
  bool two_axis{false};  ///< axes = ["yaw", "pitch"]; false: today's single pitch axis
  GimbalCoupling coupling{GimbalCoupling::kKinematic};
  AxisSpec yaw;          ///< [axis.yaw], when two_axis
  BodyRateSpec body;     ///< the base's body rates, when two_axis (q is also Scenario::base_motion)
};

/// Parses a body-rate CSV (header "t_s,p_rad_s,q_rad_s,r_rad_s"; finite values,
/// strictly increasing t_s, at least one row) into three profiles sharing the
/// times; throws std::runtime_error "SOURCE:LINE: what was expected (got ...)".
void parse_body_rate_csv(const std::string& text, const std::string& source, BaseProfile& p, BaseProfile& q,
                         BaseProfile& r);

}  // namespace eostab
