// The two-axis gimbal's time loop, `kinematic` coupling (docs/two-axis.md).
// Each axis is the single-axis model of simulator.cpp, term for term: the
// same Plant derivative, friction, LuGre bristle step, Sensors, computation
// delay and amplifier, RK4 with its stages at t, t + h/2 and (i + 1) h, the
// same trace columns. The axes meet only through the kinematics: the base
// rate under each axis (eq. 11), the joint angles, the pitch-frame gyros and
// the LOS. With a fixed base the pitch channel is therefore the single-axis
// run bit for bit (tests/test_gimbal.cpp).
#include <cfloat>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <stdexcept>

#include "eostab/sim/gimbal.hpp"
#include "eostab/sim/random.hpp"

namespace eostab::gimbal {

namespace {

/// A second gyro stream for the yaw channel (the pitch channel draws the single axis's).
constexpr std::uint64_t kGimbalStreamYawGyro = 0x6761'6d62'0010ULL;

std::int64_t gimbal_ratio_steps(double period_s, double dt_s) {
  const auto n = static_cast<std::int64_t>(std::llround(period_s / dt_s));
  return n < 1 ? 1 : n;
}

/// One axis's loop: the single-axis pieces, held together.
struct GimbalAxis {
  GimbalAxis(const AxisSpec& spec, const core::ControllerParams<double>& params, double control_dt, double hf_cutoff_hz,
             std::uint64_t gyro_seed, int computation_delay, SimResult& out)
      : axis(spec),
        plant(spec.actual, spec.friction, spec.disturbances),
        nominal(spec.nominal.model()),
        sensors(spec.sensors, control_dt, gyro_seed),
        command_line(computation_delay),
        ideal_sensors(!spec.sensors.enabled()),
        ideal_actuator(!spec.actuator.enabled()),
        comp_delay(computation_delay),
        stats(control_dt, hf_cutoff_hz),
        result(out) {
    ok = ctrl.init(params).ok();
    if (computation_delay > 0) command_line.fill(0.0);
  }
  const AxisSpec& axis;
  Plant plant;
  core::Model<double> nominal;
  core::Controller<double> ctrl;
  Sensors sensors;
  DelayLine<double> command_line;
  bool ideal_sensors;
  bool ideal_actuator;
  int comp_delay;
  CommandMetricsAccumulator stats;
  SimResult& result;
  bool ok{false};
  double u{0.0};  ///< the applied voltage, held
  double z{0.0};  ///< LuGre bristle state, frozen over each explicit step
  core::Status<double> status{};

  /// One control tick: measure, step the law, delay, amplify. false on a non-finite value.
  bool control(double angle, double rate, const core::Reference<double>& ref, double control_dt) noexcept {
    const core::Measurement<double> y = ideal_sensors ? core::Measurement<double>{angle, rate} : sensors.sample(angle, rate);
    status = ctrl.step(y, ref, control_dt);
    if (status.flags != 0) [[unlikely]]
      return false;
    stats.add(status.u_V);
    double cmd = status.u_V;
    if (comp_delay > 0) cmd = command_line.push(cmd);  // computed at k, applied at k + d
    u = ideal_actuator ? cmd : axis.actuator.apply(cmd);  // held until the next control tick (ZOH)
    return true;
  }
  /// x2' of this axis (Plant::derivative_given_accel with z frozen).
  [[nodiscard]] double accel(double w, double base, double ext) const noexcept {
    return plant.derivative_given_accel({0.0, w, z}, u, base, ext)[1];
  }
};

[[gnu::cold]] void gimbal_fail(SimResult& r, double t, RunStatus status, const char* signal, const std::string& what) {
  r.diverged = true;
  r.diverged_time_s = t;
  r.status = status;
  r.signal = signal;
  char buf[320];
  std::snprintf(buf, sizeof buf, "controller %s %s at t = %.6g s: %s", r.controller.c_str(),
                status == RunStatus::kDiverged ? "diverged" : "failed", t, what.c_str());
  r.message = buf;
}

// The state of one RK4 step: the axes' (angle, rate), the joint angles and
// the base attitude.
enum : std::size_t { kPhiY = 0, kOmY, kPhiP, kOmP, kPsi, kTheta, kQ0, kQ1, kQ2, kQ3, kGimbalStates };
using GState = std::array<double, kGimbalStates>;

/// The LOS angles the controllers measure (eq. 13): the joint angles
/// corrected by what the base attitude adds to the LOS's azimuth and
/// elevation, λ_m = ψ + [λ(ℓ) - λ(ℓ_b)], ε_m = θ + [ε(ℓ) - ε(ℓ_b)]: the
/// inertial azimuth and elevation of the LOS (ℓ = R(q_b) ℓ_b), and the joint
/// angles exactly while the base has not turned (ℓ = ℓ_b bit for bit).
struct LosAngles {
  double azimuth_rad{0};
  double elevation_rad{0};
  Vec3 los{};
};
LosAngles measured_los(const GState& x) noexcept {
  const Vec3 lb = los_in_base(x[kPsi], x[kTheta]);
  const Vec3 l = rotate({x[kQ0], x[kQ1], x[kQ2], x[kQ3]}, lb);
  const auto elevation = [](const Vec3& v) { return std::asin(std::fmax(-1.0, std::fmin(1.0, -v[2]))); };
  const double daz = std::remainder(std::atan2(l[1], l[0]) - std::atan2(lb[1], lb[0]), 2.0 * std::numbers::pi);
  return {x[kPsi] + daz, x[kTheta] + (elevation(l) - elevation(lb)), l};
}

}  // namespace

GimbalResult simulate_gimbal(const Scenario& sc, const ControllerSpec& spec) {
  if (!sc.gimbal.two_axis) throw std::invalid_argument("simulate_gimbal: scenario " + sc.name + " is not two-axis");
  GimbalResult out;
  out.controller = spec.name;
  out.yaw.controller = spec.name;
  out.pitch.controller = spec.name;
  const SimulationSpec& sim = sc.simulation;
  const double dt = sim.dt_s;
  const std::int64_t n = step_count(sc);
  const std::int64_t m = gimbal_ratio_steps(sim.control_period_s, dt);
  const std::int64_t r = gimbal_ratio_steps(sim.log_period_s, dt);
  const double control_dt = static_cast<double>(m) * dt;
  const double half_dt = 0.5 * dt;
  const double sixth_dt = dt / 6.0;
  const double theta_bound = std::fmin(sim.divergence_bound_rad, DBL_MAX);

  const AxisSpec pitch_spec{sc.nominal,   sc.actual,    sc.initial_angle_rad, sc.initial_rate_rad_s, sc.friction,
                            sc.disturbances, sc.reference, sc.sensors,        sc.actuator};
  GimbalAxis yaw(sc.gimbal.yaw, spec.yaw_params, control_dt, sc.metrics.hf_cutoff_hz,
                 derive_seed(sc.seed, kGimbalStreamYawGyro), sim.computation_delay_samples, out.yaw);
  GimbalAxis pitch(pitch_spec, spec.params, control_dt, sc.metrics.hf_cutoff_hz, derive_seed(sc.seed, kStreamGyro),
                   sim.computation_delay_samples, out.pitch);
  if (!yaw.ok || !pitch.ok) {  // validated at load: an internal invariant
    out.diverged = true;
    out.message = "controller " + spec.name + ": invalid parameters";
    return out;
  }
  const BodyRates body(sc.gimbal.body, sc.duration_s, sc.seed);

  // Trace columns sized for every sample, cut at the end.
  const auto capacity = static_cast<std::size_t>(n / r + 2);
  const auto columns = [](Trace& tr) {
    return std::array<std::vector<double>*, 10>{&tr.t_s, &tr.theta_rad, &tr.theta_ref_rad, &tr.error_rad, &tr.omega_rad_s,
                                                &tr.u_V, &tr.s,         &tr.d,             &tr.d_hat,     &tr.gamma};
  };
  LosTrace& los = out.los;
  const std::array<std::vector<double>*, 8> los_columns{&los.t_s,          &los.los_error_rad,   &los.az_error_rad,
                                                        &los.el_error_rad, &los.los_azimuth_rad, &los.los_elevation_rad,
                                                        &los.psi_rad,      &los.theta_rad};
  for (Trace* tr : {&out.yaw.trace, &out.pitch.trace})
    for (std::vector<double>* c : columns(*tr)) c->resize(capacity);
  for (std::vector<double>* c : los_columns) c->resize(capacity);
  std::size_t logged = 0;

  // Joint angles start at the axes' initial angles; the base attitude is the
  // inertial frame at t = 0, so the LOS starts at azimuth ψ(0), elevation θ(0).
  GState x{};
  x[kPhiY] = sc.gimbal.yaw.initial_angle_rad;
  x[kOmY] = sc.gimbal.yaw.initial_rate_rad_s;
  x[kPhiP] = sc.initial_angle_rad;
  x[kOmP] = sc.initial_rate_rad_s;
  x[kPsi] = sc.gimbal.yaw.initial_angle_rad;
  x[kTheta] = sc.initial_angle_rad;
  x[kQ0] = 1.0;

  // The external accelerations of each axis at t, as the single axis
  // evaluates them (Plant::external_accel_rad_s2).
  const auto ext_y = [&](double t) noexcept { return yaw.plant.external_accel_rad_s2(t); };
  const auto ext_p = [&](double t) noexcept { return pitch.plant.external_accel_rad_s2(t); };
  // dX/dt at one stage, from the inputs at its time (eq. 3-7, 11 and each axis's eq. 1-2).
  const auto deriv = [&](const GState& s, const Vec3& w, double ey, double ep, double& ay, double& ap) noexcept {
    const KinematicRates k = kinematic_rates(w, s[kPsi], s[kTheta], s[kOmY], s[kOmP]);
    ay = yaw.accel(s[kOmY], k.yaw_base_rad_s, ey);
    ap = pitch.accel(s[kOmP], k.pitch_base_rad_s, ep);
    const Quat q{s[kQ0], s[kQ1], s[kQ2], s[kQ3]};
    const Quat dq = attitude_rate(q, w);
    return GState{s[kOmY], ay, s[kOmP], ap, k.psi_dot_rad_s, k.theta_dot_rad_s, dq[0], dq[1], dq[2], dq[3]};
  };

  Vec3 w_next = body.at(0.0);
  double ey_next = ext_y(0.0), ep_next = ext_p(0.0);
  std::int64_t to_control = 0, to_log = 0;
  core::Reference<double> ref_y{}, ref_p{};
  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;  // integer step count times dt
    const bool control_tick = to_control == 0;
    const bool log_tick = to_log == 0;
    to_control = control_tick ? m - 1 : to_control - 1;
    to_log = log_tick ? r - 1 : to_log - 1;
    const Vec3 w1 = w_next;
    if (control_tick || log_tick) {
      ref_y = sc.gimbal.yaw.reference.at(t);
      ref_p = sc.reference.at(t);
    }
    if (control_tick) {
      const KinematicRates k = kinematic_rates(w1, x[kPsi], x[kTheta], x[kOmY], x[kOmP]);
      const LosAngles meas = measured_los(x);
      // The yaw channel: the LOS azimuth (eq. 13) and the secant-corrected pitch-frame z gyro (eq. 12).
      if (!yaw.control(meas.azimuth_rad, k.secant_rad_s, ref_y, control_dt)) {
        gimbal_fail(out.yaw, t, RunStatus::kNonFinite, core::status_flag_signal(yaw.status.flags),
                    "non-finite value in the yaw axis's controller");
        break;
      }
      // The pitch channel: the LOS elevation (eq. 13) and the pitch-frame y gyro g_y = ω_p.
      if (!pitch.control(meas.elevation_rad, x[kOmP], ref_p, control_dt)) {
        gimbal_fail(out.pitch, t, RunStatus::kNonFinite, core::status_flag_signal(pitch.status.flags),
                    "non-finite value in the pitch axis's controller");
        break;
      }
    }
    const double ey1 = ey_next, ep1 = ep_next;
    double ay1 = 0.0, ap1 = 0.0;
    const GState k1 = deriv(x, w1, ey1, ep1, ay1, ap1);
    if (log_tick) {
      if (!(std::fabs(ref_y.theta_rad) <= DBL_MAX) || !(std::fabs(ref_p.theta_rad) <= DBL_MAX)) [[unlikely]] {
        gimbal_fail(std::fabs(ref_p.theta_rad) <= DBL_MAX ? out.yaw : out.pitch, t, RunStatus::kNonFinite, "reference",
                    "non-finite reference");
        break;
      }
      const std::size_t j = logged++;
      const auto log_axis = [&](Trace& tr, const GimbalAxis& a, double angle, double rate, double ref, double accel,
                                double plant_rate) {
        tr.t_s[j] = t;
        tr.theta_rad[j] = angle;
        tr.theta_ref_rad[j] = ref;
        tr.error_rad[j] = angle - ref;
        tr.omega_rad_s[j] = rate;
        tr.u_V[j] = a.u;
        tr.s[j] = a.status.s;
        // D of eq. (2) relative to the axis's nominal model: x2' - a x2 - b U
        tr.d[j] = accel - a.nominal.a_per_s * plant_rate - a.nominal.b_rad_s2_per_V * a.u;
        tr.d_hat[j] = a.status.d_hat;
        tr.gamma[j] = a.status.gamma;
      };
      const LosAngles meas = measured_los(x);
      const double sigma = kinematic_rates(w1, x[kPsi], x[kTheta], x[kOmY], x[kOmP]).secant_rad_s;
      log_axis(out.yaw.trace, yaw, meas.azimuth_rad, sigma, ref_y.theta_rad, ay1, x[kOmY]);
      log_axis(out.pitch.trace, pitch, meas.elevation_rad, x[kOmP], ref_p.theta_rad, ap1, x[kOmP]);
      // The LOS in inertial space (eq. 5-6) against the command (eq. 8-10).
      const Vec3& l = meas.los;
      const Vec3 lc = los_command(ref_y.theta_rad, ref_p.theta_rad);
      const SkyError sky = sky_error(l, ref_y.theta_rad, ref_p.theta_rad);
      los.t_s[j] = t;
      los.los_error_rad[j] = angle_between(l, lc);
      los.az_error_rad[j] = sky.az_rad;
      los.el_error_rad[j] = sky.el_rad;
      los.los_azimuth_rad[j] = std::atan2(l[1], l[0]);
      los.los_elevation_rad[j] = std::asin(std::fmax(-1.0, std::fmin(1.0, -l[2]))) + 0.0;  // + 0.0: no "-0" in the CSV
      los.psi_rad[j] = x[kPsi];
      los.theta_rad[j] = x[kTheta];
    }
    if (i >= n) break;
    const double t1 = static_cast<double>(i + 1) * dt;  // the step's end, t + h
    w_next = body.at(t1);
    ey_next = ext_y(t1);
    ep_next = ext_p(t1);
    GState x1 = x;
    if (sim.integrator == Integrator::kRk4) {
      // RK4 with the stages at t, t + h/2 (twice) and t1, as the single axis.
      const double tm = t + half_dt;
      const Vec3 w2 = body.at(tm);
      const double ey2 = ext_y(tm), ep2 = ext_p(tm);
      double ay = 0.0, ap = 0.0;
      GState s{};
      for (std::size_t c = 0; c < kGimbalStates; ++c) s[c] = x[c] + half_dt * k1[c];
      const GState k2 = deriv(s, w2, ey2, ep2, ay, ap);
      for (std::size_t c = 0; c < kGimbalStates; ++c) s[c] = x[c] + half_dt * k2[c];
      const GState k3 = deriv(s, w2, ey2, ep2, ay, ap);
      for (std::size_t c = 0; c < kGimbalStates; ++c) s[c] = x[c] + dt * k3[c];
      const GState k4 = deriv(s, w_next, ey_next, ep_next, ay, ap);
      // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
      for (std::size_t c = 0; c < kGimbalStates; ++c)
        x1[c] = x[c] + sixth_dt * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
    } else {
      for (std::size_t c = 0; c < kGimbalStates; ++c) x1[c] = x[c] + dt * k1[c];
    }
    // The attitude stays a unit quaternion.
    const double qn = std::sqrt(x1[kQ0] * x1[kQ0] + x1[kQ1] * x1[kQ1] + x1[kQ2] * x1[kQ2] + x1[kQ3] * x1[kQ3]);
    for (std::size_t c = kQ0; c <= kQ3; ++c) x1[c] /= qn;
    x = x1;
    // LuGre: z is advanced exactly after the explicit step, at the step's end relative rate.
    if (yaw.plant.has_bristle_state() || pitch.plant.has_bristle_state()) {
      const KinematicRates k_end = kinematic_rates(w_next, x[kPsi], x[kTheta], x[kOmY], x[kOmP]);
      if (yaw.plant.has_bristle_state()) yaw.z = yaw.plant.bristle_step(yaw.z, x[kOmY] - k_end.yaw_base_rad_s, dt);
      if (pitch.plant.has_bristle_state())
        pitch.z = pitch.plant.bristle_step(pitch.z, x[kOmP] - k_end.pitch_base_rad_s, dt);
    }
    const auto bad = [&](double angle, double rate, double z) {
      return !(std::fabs(angle) <= theta_bound) || !(std::fabs(rate) <= DBL_MAX) || !(std::fabs(z) <= DBL_MAX);
    };
    const bool bad_yaw = bad(x[kPsi], x[kOmY], yaw.z) || !(std::fabs(x[kPhiY]) <= DBL_MAX);
    const bool bad_pitch = bad(x[kTheta], x[kOmP], pitch.z) || !(std::fabs(x[kPhiP]) <= DBL_MAX);
    if (bad_yaw || bad_pitch) [[unlikely]] {
      char what[160];
      std::snprintf(what, sizeof what, "%s axis: |angle| beyond the divergence bound %.6g rad or a non-finite state",
                    bad_pitch ? "pitch" : "yaw", sim.divergence_bound_rad);
      gimbal_fail(bad_pitch ? out.pitch : out.yaw, t1, RunStatus::kDiverged, "theta", what);
      break;
    }
  }
  for (Trace* tr : {&out.yaw.trace, &out.pitch.trace})
    for (std::vector<double>* c : columns(*tr)) c->resize(logged);
  for (std::vector<double>* c : los_columns) c->resize(logged);
  out.yaw.command = yaw.stats.result();
  out.pitch.command = pitch.stats.result();
  out.diverged = out.yaw.diverged || out.pitch.diverged;
  out.message = out.pitch.diverged ? out.pitch.message : out.yaw.message;
  return out;
}

}  // namespace eostab::gimbal
