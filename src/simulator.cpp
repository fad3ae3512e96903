#include "eostab/sim/simulator.hpp"

#include <cmath>
#include <cstdio>

#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/sensors.hpp"

namespace eostab {

namespace {
std::int64_t ratio_steps(double period_s, double dt_s) {
  const auto n = static_cast<std::int64_t>(std::llround(period_s / dt_s));
  return n < 1 ? 1 : n;
}
}  // namespace

SimResult simulate(const Scenario& sc, const ControllerSpec& spec, const SimOptions& options) {
  SimResult result;
  result.controller = spec.name;
  const SimulationSpec& sim = sc.simulation;
  const double dt = sim.dt_s;
  const std::int64_t n = step_count(sc);
  const std::int64_t m = ratio_steps(sim.control_period_s, dt);
  const std::int64_t r = ratio_steps(sim.log_period_s, dt);
  const double control_dt = static_cast<double>(m) * dt;

  const Plant plant(sc.actual, sc.friction, sc.disturbances);
  const core::Model<double> nominal = sc.nominal.model();
  core::Controller<double> ctrl;
  if (ctrl.init(spec.params) != core::ParamError::kOk) {
    // Scenarios are validated at load; this is an internal invariant.
    result.diverged = true;
    result.message = "controller " + spec.name + ": invalid parameters";
    return result;
  }

  StateVector x{sc.initial_angle_rad, sc.initial_rate_rad_s, 0.0};
  double u = 0.0;  // the voltage the amplifier applies (after delay, PWM, saturation)
  core::Status<double> status{};
  Trace& tr = result.trace;
  tr.reserve(static_cast<std::size_t>(n / r + 2));

  // Realism (all off by default; then every branch below is the ideal loop).
  // Each random source has its own stream of the scenario seed, shared by all
  // controllers (common random numbers: they face the same noise).
  const bool ideal_sensors = !sc.sensors.enabled();
  Sensors sensors(sc.sensors, control_dt, derive_seed(sc.seed, kStreamGyro));
  const BaseMotion base(sc.base_motion, sc.duration_s, derive_seed(sc.seed, kStreamBaseMotion));
  const bool moving_base = base.active();
  const int comp_delay = sim.computation_delay_samples;
  DelayLine<double> command_line(comp_delay);
  if (comp_delay > 0) command_line.fill(0.0);  // nothing applied before the first command arrives
  const bool ideal_actuator = !sc.actuator.enabled();
  const bool bristle = plant.has_bristle_state();

  // x' = f(x) with u held and the time-only inputs given. LuGre: z is frozen
  // over the explicit step and advanced exactly afterwards (Plant::bristle_step),
  // because z' is stiff.
  const auto f = [&](const StateVector& xs, double base_rate, double ext) {
    StateVector dx = plant.derivative_given_accel(xs, u, base_rate, ext);
    if (bristle) dx[2] = 0.0;
    return dx;
  };
  // One step. The time-only inputs (disturbances, base rate) are evaluated once
  // per distinct time before the stages: RK4's stages 2 and 3 share t + h/2, and,
  // independent of the state, they overlap with the stage chain instead of
  // sitting inside it (docs/performance.md). The arithmetic is that of
  // rk4_step/euler_step over Plant::derivative, so the bits are the same.
  const auto step = [&](double t, const StateVector& xs) {
    const double h = dt;
    const double e1 = plant.external_accel_rad_s2(t);
    const double b1 = moving_base ? base.rate_rad_s(t) : 0.0;
    StateVector out = xs;
    if (sim.integrator == Integrator::kEuler) {
      const StateVector k1 = f(xs, b1, e1);
      for (std::size_t k = 0; k < xs.size(); ++k) out[k] = xs[k] + h * k1[k];
      return out;
    }
    const double tm = t + 0.5 * h;
    const double te = t + h;
    const double e2 = plant.external_accel_rad_s2(tm);
    const double e4 = plant.external_accel_rad_s2(te);
    const double b2 = moving_base ? base.rate_rad_s(tm) : 0.0;
    const double b4 = moving_base ? base.rate_rad_s(te) : 0.0;
    const StateVector k1 = f(xs, b1, e1);
    StateVector tmp = xs;
    for (std::size_t k = 0; k < xs.size(); ++k) tmp[k] = xs[k] + 0.5 * h * k1[k];
    const StateVector k2 = f(tmp, b2, e2);
    for (std::size_t k = 0; k < xs.size(); ++k) tmp[k] = xs[k] + 0.5 * h * k2[k];
    const StateVector k3 = f(tmp, b2, e2);
    for (std::size_t k = 0; k < xs.size(); ++k) tmp[k] = xs[k] + h * k3[k];
    const StateVector k4 = f(tmp, b4, e4);
    // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    for (std::size_t k = 0; k < xs.size(); ++k)
      out[k] = xs[k] + (h / 6.0) * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    return out;
  };

  // Steps until the next control / log tick: i % m == 0 without a division per step.
  std::int64_t to_control = 0;
  std::int64_t to_log = 0;
  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;  // integer step count times dt
    const bool control_tick = to_control == 0;
    const bool log_tick = to_log == 0;
    to_control = control_tick ? m - 1 : to_control - 1;
    to_log = log_tick ? r - 1 : to_log - 1;
    core::Reference<double> ref{};
    if (control_tick || log_tick) ref = sc.reference.at(t);
    if (control_tick) {
      const core::Measurement<double> y =
          ideal_sensors ? core::Measurement<double>{x[0], x[1]} : sensors.sample(x[0], x[1]);
      status = ctrl.step(y, ref, control_dt);
      double cmd = status.u_V;
      if (comp_delay > 0) cmd = command_line.push(cmd);  // computed at k, applied at k + d
      u = ideal_actuator ? cmd : sc.actuator.apply(cmd);  // held until the next control tick (ZOH)
      if (options.ticks != nullptr) options.ticks->push_back({t, y, ref, status});
    }
    if (log_tick) {
      const StateVector dx = plant.derivative(t, x, u, moving_base ? base.rate_rad_s(t) : 0.0);
      tr.t_s.push_back(t);
      tr.theta_rad.push_back(x[0]);
      tr.theta_ref_rad.push_back(ref.theta_rad);
      tr.error_rad.push_back(x[0] - ref.theta_rad);
      tr.omega_rad_s.push_back(x[1]);
      tr.u_V.push_back(u);
      tr.s.push_back(status.s);
      // D of eq. (2) relative to the nominal model: x2' - a x2 - b U
      tr.d.push_back(dx[1] - nominal.a_per_s * x[1] - nominal.b_rad_s2_per_V * u);
      tr.d_hat.push_back(status.d_hat);
      tr.gamma.push_back(status.gamma);
    }
    if (i >= n) break;
    x = step(t, x);
    if (bristle) {
      const double t1 = static_cast<double>(i + 1) * dt;
      x[2] = plant.bristle_step(x[2], x[1] - (moving_base ? base.rate_rad_s(t1) : 0.0), dt);
    }
    const bool finite = std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
    if (!finite || std::fabs(x[0]) > sim.divergence_bound_rad) {
      result.diverged = true;
      result.diverged_time_s = static_cast<double>(i + 1) * dt;
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "controller %s diverged at t = %.6g s: %s (|theta| bound %.6g rad)",
                    spec.name.c_str(), result.diverged_time_s,
                    finite ? "|theta| exceeded the divergence bound" : "non-finite state",
                    sim.divergence_bound_rad);
      result.message = buf;
      break;
    }
  }
  return result;
}

}  // namespace eostab
