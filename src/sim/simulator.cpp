#include "eostab/sim/simulator.hpp"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/sensors.hpp"
#include "run_failure.hpp"

namespace eostab {

const char* run_status_name(RunStatus status) noexcept {
  switch (status) {
    case RunStatus::kOk: return "ok";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kNonFinite: return "non-finite";
  }
  return "?";
}

namespace {

/// Ends a run on a non-finite value at time t (outside the hot loop).
[[gnu::noinline, gnu::cold]] void fail_non_finite(SimResult& result, double t, unsigned flags,
                                                  const core::Status<double>& status,
                                                  const core::Reference<double>& ref) {
  sim_detail::fail_non_finite(result, t, flags, status, ref);
}

std::int64_t ratio_steps(double period_s, double dt_s) {
  const auto n = static_cast<std::int64_t>(std::llround(period_s / dt_s));
  return n < 1 ? 1 : n;
}

// How the time-only external acceleration D_ext(t) is evaluated.
enum class Ext : int {
  kNone = 0,     ///< no disturbance: 0
  kOneSine = 1,  ///< exactly one acceleration sine active from t = 0 (the paper's case)
  kGeneric = 2,  ///< Plant::external_accel_rad_s2 (any list)
};

// Everything the time loop reads, set up once per run by simulate().
struct Loop {
  const Scenario& sc;
  const SimOptions& options;
  const Plant& plant;
  core::Model<double> nominal;
  core::Controller<double>& ctrl;
  Sensors& sensors;
  const BaseMotion& base;
  DelayLine<double>& command_line;
  std::vector<double>& delayed_commands;  ///< ring of commands for options.added_delay_steps
  bool ideal_sensors;
  bool ideal_actuator;
  int comp_delay;
  double dt;
  double control_dt;
  std::int64_t n, m, r;
  SimResult& result;
  const CommandProfile* replay;  ///< open-loop command instead of the controller, or nullptr
  double replay_limit_V;         ///< the replay's output_limit_V (0 = none)
  std::int64_t input_delay_steps;  ///< the plant's input delay in integration steps (0 = none)
};

/// Applied commands waiting out the plant's input delay: (step at which it
/// takes effect, value), first in first out, in storage sized before the run.
class PendingCommands {
 public:
  explicit PendingCommands(std::size_t capacity) : buf_(capacity + 1) {}
  void push(std::int64_t step, double value) noexcept {
    buf_[tail_] = {step, value};
    tail_ = tail_ + 1 == buf_.size() ? 0 : tail_ + 1;
  }
  /// The value due at `step`, if any (the last one due when several are).
  bool pop_due(std::int64_t step, double& value) noexcept {
    bool any = false;
    while (head_ != tail_ && buf_[head_].first <= step) {
      value = buf_[head_].second;
      head_ = head_ + 1 == buf_.size() ? 0 : head_ + 1;
      any = true;
    }
    return any;
  }

 private:
  std::vector<std::pair<std::int64_t, double>> buf_;
  std::size_t head_{0};
  std::size_t tail_{0};
};

// The time loop, specialized at compile time on what the run uses, so that the
// plain case is a 2-state RK4 with no dead branches (docs/performance.md):
//   F, S   the friction model (no switch per stage; LuGre carries z) and the
//          branch of its sgn_φ (tanh for φ > 0, sign for φ = 0);
//   kBase  a moving base (ω_base(t) evaluated per stage) or a fixed one;
//   kRk4   RK4 or explicit Euler;
//   kExt   how D_ext(t) is evaluated;
//   kHooks the frequency engines' hooks (SimOptions: probe, plant-input
//          injection, added delay) are in use; without them the command path
//          is the plain one, instruction for instruction.
// The realism of the control tick (sensors, delay, actuator) stays a runtime
// branch: it runs once per control period, not per stage. The arithmetic is
// that of rk4_step/euler_step over Plant::derivative, expression for expression,
// with RK4's last stage at the integer-step time (i + 1) dt (see e_next below).
template <FrictionModel F, SmoothSign S, bool kBase, bool kRk4, Ext kExt, bool kHooks>
void time_loop(Loop& L) {
  constexpr bool kBristle = F == FrictionModel::kLuGre;
  const Scenario& sc = L.sc;
  const Plant& plant = L.plant;
  const double dt = L.dt;
  const double half_dt = 0.5 * dt;   // the 0.5 * h of the stage points
  const double sixth_dt = dt / 6.0;  // the h / 6 of the update
  const std::int64_t n = L.n, m = L.m, r = L.r;
  const double control_dt = L.control_dt;
  // |θ| > bound or a non-finite state stops the run; one compare per state.
  const double theta_bound = std::fmin(sc.simulation.divergence_bound_rad, DBL_MAX);

  double sine_amp = 0.0, sine_w = 0.0, sine_ph = 0.0;
  if constexpr (kExt == Ext::kOneSine) {
    const Disturbance& d = plant.disturbances().front();
    sine_amp = d.amplitude;
    sine_w = d.frequency_rad_s;
    sine_ph = d.phase_rad;
  }
  // D_ext(t): the arithmetic of Plant::external_accel_rad_s2 (acc = 0; acc += ...).
  const auto ext = [&](double t) noexcept -> double {
    if constexpr (kExt == Ext::kNone) {
      return 0.0;
    } else if constexpr (kExt == Ext::kOneSine) {
      return 0.0 + sine_amp * std::sin(sine_w * t + sine_ph);
    } else {
      return plant.external_accel_rad_s2(t);
    }
  };
  const auto base_rate = [&](double t) noexcept -> double {
    if constexpr (kBase) return L.base.rate_rad_s(t);
    else return 0.0;
  };

  double x0 = sc.initial_angle_rad;   // θ
  double x1 = sc.initial_rate_rad_s;  // ω
  double z = 0.0;                     // LuGre bristle state (frozen over each explicit step)
  double u = 0.0;                     // the voltage the amplifier applies (after delay, PWM, saturation)
  // x2' with u held. Without a moving base, w - 0 is w exactly.
  const Plant::RateFunction<F, S> rate = plant.rate_function<F, S>();
  const auto accel = [&](double w, double b, double e) noexcept { return rate(w, kBase ? w - b : w, z, u, e); };

  core::Status<double> status{};
  // The trace is written through raw pointers into columns sized for every
  // sample (no capacity test per value), and cut to the samples taken at the end.
  Trace& tr = L.result.trace;
  const std::size_t capacity = static_cast<std::size_t>(n / r + 2);
  std::vector<double>* const columns[] = {
      &tr.t_s, &tr.theta_rad, &tr.theta_ref_rad, &tr.error_rad, &tr.omega_rad_s, &tr.u_V,
      &tr.s,   &tr.d,         &tr.d_hat,         &tr.gamma};
  for (std::vector<double>* c : columns) c->resize(capacity);
  double* const col_t = tr.t_s.data();
  double* const col_theta = tr.theta_rad.data();
  double* const col_ref = tr.theta_ref_rad.data();
  double* const col_err = tr.error_rad.data();
  double* const col_omega = tr.omega_rad_s.data();
  double* const col_u = tr.u_V.data();
  double* const col_s = tr.s.data();
  double* const col_d = tr.d.data();
  double* const col_dhat = tr.d_hat.data();
  double* const col_gamma = tr.gamma.data();
  std::size_t logged = 0;
  // [simulation] measured_log: the controller's view at each log tick.
  MeasuredLog* const measured = sc.simulation.measured_log ? &L.result.measured : nullptr;
  std::vector<double>* const measured_columns[] = {&L.result.measured.t_s, &L.result.measured.theta_ref_rad,
                                                   &L.result.measured.theta_rad, &L.result.measured.omega_rad_s,
                                                   &L.result.measured.u_V};
  if (measured != nullptr)
    for (std::vector<double>* c : measured_columns) c->resize(capacity);
  core::Measurement<double> y_last{};
  // The plant's input delay: each applied command waits input_delay_steps steps.
  const std::int64_t delay_steps = L.input_delay_steps;
  // Up to two commands per control period (the frequency engines' delayed
  // switch-in adds one between ticks).
  PendingCommands pending(delay_steps > 0 ? static_cast<std::size_t>(2 * (delay_steps / L.m + 2)) : 0);
  // A command leaving the amplifier at step i: it reaches the motor
  // delay_steps later ([plant] input_delay_s), at once without a delay.
  const auto to_motor = [&](double applied, std::int64_t step) noexcept {
    if (delay_steps > 0) pending.push(step + delay_steps, applied);
    else u = applied;
  };
  std::size_t replay_cursor = 0;
  // The time-only inputs at the step's start. Every input time is an integer
  // step count times dt (t + h/2 aside), so the inputs at (i + 1) dt, evaluated
  // for RK4's last stage, are the next step's first-stage inputs: one D_ext and
  // one ω_base evaluation per step fewer.
  double e_next = ext(0.0);
  double b_next = base_rate(0.0);
  // Steps until the next control / log tick: i % m == 0 without a division per step.
  std::int64_t to_control = 0;
  std::int64_t to_log = 0;
  // The command path: u_c (the controller's command at the plant input, after
  // the computation delay), the injection v (options.injection, sampled at the
  // ticks), u_p = u_c + v the amplifier's input, u = amplifier(u_p).
  const PlantInputInjection& inj = L.options.injection;
  const bool injecting = kHooks && inj.amplitude_V != 0.0;
  double u_c = 0.0;
  double v_inj = 0.0;
  double u_p = 0.0;
  // options.added_delay_steps = D: the tick-j command reaches the plant at step
  // j m + D; `delayed_commands` holds the commands in flight (ring of Q).
  const std::int64_t added_delay = kHooks ? L.options.added_delay_steps : 0;
  const auto ring_size = static_cast<std::int64_t>(L.delayed_commands.size());
  std::int64_t to_switch = added_delay;  // steps until the next delayed command switches in
  std::int64_t switched = 0;             // delayed commands switched in so far
  std::int64_t tick = 0;                 // control ticks so far
  // The command metrics from every control tick (the controller's output).
  CommandMetricsAccumulator command_stats(control_dt, sc.metrics.hf_cutoff_hz);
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
          L.ideal_sensors ? core::Measurement<double>{x0, x1} : L.sensors.sample(x0, x1);
      if (L.replay != nullptr) {  // open loop: the file's command, limited like a controller's output
        status = core::Status<double>{};
        status.u_V = core::clamp_symmetric(L.replay->at(t, replay_cursor), L.replay_limit_V);
      } else {
        status = L.ctrl.step(y, ref, control_dt);
        if (status.flags != 0) [[unlikely]] {
          fail_non_finite(L.result, t, status.flags, status, ref);
          break;
        }
      }
      y_last = y;
      command_stats.add(status.u_V);
      double cmd = status.u_V;
      if (L.comp_delay > 0) cmd = L.command_line.push(cmd);  // computed at k, applied at k + d
      if constexpr (kHooks) {
        if (injecting) v_inj = inj.amplitude_V * std::sin(inj.frequency_rad_s * t + inj.phase_rad);
        if (added_delay > 0) {
          L.delayed_commands[static_cast<std::size_t>(tick % ring_size)] = cmd;  // switched in below, D steps on
          u_p = injecting ? u_c + v_inj : u_c;  // the injection changes at the tick; u_c when the delayed command arrives
        } else {
          u_c = cmd;
          u_p = injecting ? cmd + v_inj : cmd;
        }
        to_motor(L.ideal_actuator ? u_p : sc.actuator.apply(u_p), i);  // held until it next changes (ZOH)
      } else {
        to_motor(L.ideal_actuator ? cmd : sc.actuator.apply(cmd), i);  // held until the next control tick (ZOH)
      }
      if (L.options.ticks != nullptr) L.options.ticks->push_back({t, y, ref, status});
      if constexpr (kHooks) {
        if (L.options.probe != nullptr)  // e_next, b_next: the inputs at t
          L.options.probe->on_tick({tick, t, x0, x1, ref, b_next, e_next, status.u_V, u_c, u_p});
        ++tick;
      }
    }
    if (kHooks && added_delay > 0) [[unlikely]] {
      if (to_switch == 0) {
        u_c = L.delayed_commands[static_cast<std::size_t>(switched % ring_size)];  // issued at step i - D
        ++switched;
        to_switch = m - 1;
        u_p = injecting ? u_c + v_inj : u_c;
        to_motor(L.ideal_actuator ? u_p : sc.actuator.apply(u_p), i);
      } else {
        --to_switch;
      }
    }
    if (delay_steps > 0) (void)pending.pop_due(i, u);  // u = the command applied input_delay_s ago (0 before)
    // The first stage: x' at (t, x) with this period's u, which is also the
    // logged sample's derivative (for D).
    const double e1 = e_next;
    const double b1 = b_next;
    const double k1 = accel(x1, b1, e1);
    if (log_tick) {
      if (!(std::fabs(ref.theta_rad) <= DBL_MAX)) [[unlikely]] {  // a log tick between control ticks
        fail_non_finite(L.result, t, core::kStatusNonFiniteReference, status, ref);
        break;
      }
      const std::size_t j = logged++;
      col_t[j] = t;
      col_theta[j] = x0;
      col_ref[j] = ref.theta_rad;
      col_err[j] = x0 - ref.theta_rad;
      col_omega[j] = x1;
      col_u[j] = u;
      col_s[j] = status.s;
      // D of eq. (2) relative to the nominal model: x2' - a x2 - b U
      col_d[j] = k1 - L.nominal.a_per_s * x1 - L.nominal.b_rad_s2_per_V * u;
      col_dhat[j] = status.d_hat;
      col_gamma[j] = status.gamma;
      if (measured != nullptr) {
        measured->t_s[j] = t;
        measured->theta_ref_rad[j] = ref.theta_rad;
        measured->theta_rad[j] = y_last.theta_rad;
        measured->omega_rad_s[j] = y_last.omega_rad_s;
        measured->u_V[j] = status.u_V;
      }
    }
    if (i >= n) break;
    const double t1 = static_cast<double>(i + 1) * dt;  // the step's end, t + h
    e_next = ext(t1);
    b_next = base_rate(t1);
    if constexpr (kRk4) {
      // RK4's stages 2 and 3 share t + h/2 and its inputs; stage 4 is at t1.
      // θ' = ω, so the θ-slopes are the stage rates.
      const double tm = t + half_dt;
      const double e2 = ext(tm);
      const double b2 = base_rate(tm);
      const double e4 = e_next;
      const double b4 = b_next;
      const double w2 = x1 + half_dt * k1;
      const double k2 = accel(w2, b2, e2);
      const double w3 = x1 + half_dt * k2;
      const double k3 = accel(w3, b2, e2);
      const double w4 = x1 + dt * k3;
      const double k4 = accel(w4, b4, e4);
      // x(t+h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
      x0 = x0 + sixth_dt * (x1 + 2.0 * w2 + 2.0 * w3 + w4);
      x1 = x1 + sixth_dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    } else {
      x0 = x0 + dt * x1;
      x1 = x1 + dt * k1;
    }
    if constexpr (kBristle) {
      // LuGre: z' is stiff, so z is advanced exactly after the explicit step.
      z = plant.bristle_step(z, kBase ? x1 - b_next : x1, dt);
    }
    const bool bad =
        !(std::fabs(x0) <= theta_bound) || !(std::fabs(x1) <= DBL_MAX) || (kBristle && !(std::fabs(z) <= DBL_MAX));
    if (bad) [[unlikely]] {
      sim_detail::fail_diverged(L.result, static_cast<double>(i + 1) * dt, x0, x1, z,
                                sc.simulation.divergence_bound_rad);
      break;
    }
  }
  L.result.command = command_stats.result();
  for (std::vector<double>* c : columns) c->resize(logged);
  if (measured != nullptr)
    for (std::vector<double>* c : measured_columns) c->resize(logged);
}

// Euler is the comparison integrator: one generic instantiation per model.
// The hooks (one instantiation per integrator, with the generic D_ext) are
// for the frequency engines; every other run takes the plain loops.
template <FrictionModel F, SmoothSign S, bool kBase>
void dispatch_integrator(Loop& L, Ext ext) {
  const SimOptions& o = L.options;
  const bool hooks = o.probe != nullptr || o.injection.amplitude_V != 0.0 || o.added_delay_steps > 0;
  if (L.sc.simulation.integrator == Integrator::kEuler) {
    if (hooks) time_loop<F, S, kBase, false, Ext::kGeneric, true>(L);
    else time_loop<F, S, kBase, false, Ext::kGeneric, false>(L);
    return;
  }
  if (hooks) {
    time_loop<F, S, kBase, true, Ext::kGeneric, true>(L);
    return;
  }
  switch (ext) {
    case Ext::kNone: time_loop<F, S, kBase, true, Ext::kNone, false>(L); return;
    case Ext::kOneSine: time_loop<F, S, kBase, true, Ext::kOneSine, false>(L); return;
    case Ext::kGeneric: time_loop<F, S, kBase, true, Ext::kGeneric, false>(L); return;
  }
}

template <FrictionModel F, SmoothSign S>
void dispatch_base(Loop& L, Ext ext) {
  if (L.base.active()) dispatch_integrator<F, S, true>(L, ext);
  else dispatch_integrator<F, S, false>(L, ext);
}

template <FrictionModel F>
void dispatch_sign(Loop& L, Ext ext) {
  if constexpr (F == FrictionModel::kCoulombViscous || F == FrictionModel::kStribeck) {
    if (L.sc.friction.smoothing_rad_s > 0.0) dispatch_base<F, SmoothSign::kTanh>(L, ext);
    else dispatch_base<F, SmoothSign::kSign>(L, ext);
  } else {
    dispatch_base<F, SmoothSign::kByPhi>(L, ext);  // sgn_φ unused
  }
}

}  // namespace

SimResult simulate(const Scenario& sc, const ControllerSpec& spec, const SimOptions& options) {
  SimResult result;
  simulate_into(sc, spec, result, options);
  return result;
}

void simulate_into(const Scenario& sc, const ControllerSpec& spec, SimResult& result, const SimOptions& options) {
  // A two-axis gimbal runs in gimbal::simulate_gimbal, never as its pitch axis alone.
  if (sc.gimbal.two_axis) [[unlikely]]
    require_single_axis(sc, "the single-axis simulator");
  result.controller = spec.name;
  result.diverged = false;
  result.diverged_time_s = 0.0;
  result.message.clear();
  result.status = RunStatus::kOk;
  result.signal.clear();
  result.command = CommandMetrics{};
  for (std::vector<double>* c : {&result.trace.t_s, &result.trace.theta_rad, &result.trace.theta_ref_rad,
                                 &result.trace.error_rad, &result.trace.omega_rad_s, &result.trace.u_V, &result.trace.s,
                                 &result.trace.d, &result.trace.d_hat, &result.trace.gamma})
    c->clear();
  for (std::vector<double>* c : {&result.measured.t_s, &result.measured.theta_ref_rad, &result.measured.theta_rad,
                                 &result.measured.omega_rad_s, &result.measured.u_V})
    c->clear();
  const SimulationSpec& sim = sc.simulation;
  const double dt = sim.dt_s;
  const std::int64_t n = step_count(sc);
  const std::int64_t m = ratio_steps(sim.control_period_s, dt);
  const std::int64_t r = ratio_steps(sim.log_period_s, dt);
  const double control_dt = static_cast<double>(m) * dt;

  const Plant plant(sc.actual, sc.friction, sc.disturbances);
  core::Controller<double> ctrl;
  if (spec.replay == nullptr && !ctrl.init(spec.params).ok()) {
    // Scenarios are validated at load; this is an internal invariant.
    result.diverged = true;
    result.status = RunStatus::kNonFinite;
    result.message = "controller " + spec.name + ": invalid parameters";
    return;
  }

  // Realism (all off by default; then every branch is the ideal loop).
  // Each random source has its own stream of the scenario seed, shared by all
  // controllers (common random numbers: they face the same noise).
  Sensors sensors(sc.sensors, control_dt, derive_seed(sc.seed, kStreamGyro));
  const BaseMotion base(sc.base_motion, sc.duration_s, derive_seed(sc.seed, kStreamBaseMotion));
  DelayLine<double> command_line(sim.computation_delay_samples);
  if (sim.computation_delay_samples > 0) command_line.fill(0.0);  // nothing applied before the first command arrives
  // Commands in flight under options.added_delay_steps = D: at most D/m + 1 are
  // issued and not yet applied, so a ring of D/m + 2 never overwrites one in use.
  std::vector<double> delayed_commands;
  if (options.added_delay_steps > 0)
    delayed_commands.assign(static_cast<std::size_t>(options.added_delay_steps / m + 2), 0.0);

  Loop loop{sc,
            options,
            plant,
            sc.nominal.model(),
            ctrl,
            sensors,
            base,
            command_line,
            delayed_commands,
            !sc.sensors.enabled(),
            !sc.actuator.enabled(),
            sim.computation_delay_samples,
            dt,
            control_dt,
            n,
            m,
            r,
            result,
            spec.replay.get(),
            spec.params.output_limit_V,
            std::llround(sc.actual.input_delay_s / dt)};

  Ext ext = Ext::kGeneric;
  const std::vector<Disturbance>& dist = plant.disturbances();
  if (dist.empty()) {
    ext = Ext::kNone;
  } else if (dist.size() == 1 && dist[0].kind == DisturbanceKind::kAccelSine && dist[0].start_time_s <= 0.0) {
    ext = Ext::kOneSine;  // t >= 0: never before its start
  }
  switch (plant.friction_model()) {
    case FrictionModel::kNone: dispatch_sign<FrictionModel::kNone>(loop, ext); break;
    case FrictionModel::kCoulombViscous: dispatch_sign<FrictionModel::kCoulombViscous>(loop, ext); break;
    case FrictionModel::kStribeck: dispatch_sign<FrictionModel::kStribeck>(loop, ext); break;
    case FrictionModel::kLuGre: dispatch_sign<FrictionModel::kLuGre>(loop, ext); break;
  }
}

std::string measured_log_to_csv(const MeasuredLog& log) {
  std::string out;
  out.reserve(log.size() * 90 + 64);
  out += kMeasuredCsvHeader;
  out += '\n';
  const std::vector<double>* const cols[] = {&log.t_s, &log.theta_ref_rad, &log.theta_rad, &log.omega_rad_s, &log.u_V};
  char buf[40];
  for (std::size_t i = 0; i < log.size(); ++i) {
    for (std::size_t c = 0; c < 5; ++c) {
      if (c) out += ',';
      const auto res = std::to_chars(buf, buf + sizeof buf, (*cols[c])[i]);  // shortest round-trip text
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
  return out;
}

}  // namespace eostab
