#include "eostab/sim/simulator.hpp"

#include <cmath>
#include <cstdio>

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
  double u = 0.0;
  core::Status<double> status{};
  Trace& tr = result.trace;
  tr.reserve(static_cast<std::size_t>(n / r + 2));
  const auto f = [&](double t, const StateVector& xs) { return plant.derivative(t, xs, u); };

  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;  // integer step count times dt
    const bool control_tick = (i % m) == 0;
    const bool log_tick = (i % r) == 0;
    core::Reference<double> ref{};
    if (control_tick || log_tick) ref = sc.reference.at(t);
    if (control_tick) {
      const core::Measurement<double> y{x[0], x[1]};
      status = ctrl.step(y, ref, control_dt);
      u = status.u_V;  // held until the next control tick (ZOH)
      if (options.ticks != nullptr) options.ticks->push_back({t, y, ref, status});
    }
    if (log_tick) {
      const StateVector dx = plant.derivative(t, x, u);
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
    x = sim.integrator == Integrator::kEuler ? euler_step(f, t, x, dt) : rk4_step(f, t, x, dt);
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
