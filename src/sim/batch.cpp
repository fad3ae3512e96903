// The batch engine's driver (include/eostab/sim/batch.hpp): what it covers,
// which lanes may share a batch, the per-lane constants (computed with the
// scalar engine's expressions), the scalar fallback, and the results.
#include "eostab/sim/batch.hpp"

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "batch_kernel.hpp"
#include "eostab/sim/random.hpp"
#include "run_failure.hpp"

namespace eostab {

namespace bd = batch_detail;

const char* engine_name(Engine engine) noexcept {
  switch (engine) {
    case Engine::kScalar: return "scalar";
    case Engine::kBatch: return "batch";
    case Engine::kAuto: return "auto";
  }
  return "?";
}

bool parse_engine(std::string_view text, Engine& engine) noexcept {
  for (Engine e : {Engine::kScalar, Engine::kBatch, Engine::kAuto}) {
    if (text == engine_name(e)) {
      engine = e;
      return true;
    }
  }
  return false;
}

std::string engine_value_error(std::string_view text) {
  return "expected scalar, batch or auto (got \"" + std::string(text) + "\")";
}

namespace {

// The widest the CPU runs, or fewer when EOSTAB_BATCH_LANES = 2 or 4 asks for
// it (benchmarks of each W on one machine; a wider request is not honoured).
int batch_lanes_once() noexcept {
  const int cpu = !batch_detail::kWideLoops                 ? 2
                  : __builtin_cpu_supports("avx512f") ? 8
                  : (__builtin_cpu_supports("avx2") ? 4 : 2);
  const char* env = std::getenv("EOSTAB_BATCH_LANES");
  if (env == nullptr) return cpu;
  const std::string_view want(env);
  if (want == "2") return 2;
  if (want == "4" && cpu >= 4) return 4;
  return cpu;
}

}  // namespace

int batch_lanes() noexcept {
  static const int lanes = batch_lanes_once();
  return lanes;
}

const char* batch_isa() noexcept {
  const int w = batch_lanes();
  return w == 8 ? "avx512f" : (w == 4 ? "avx2" : "sse2");
}

namespace {

bool batch_is_nftsmc(core::ControllerKind k) noexcept {
  return k == core::ControllerKind::kINftsmc || k == core::ControllerKind::kNftsmcFixed;
}

std::int64_t batch_ratio(double period_s, double dt_s) {  // simulator.cpp's ratio_steps
  const auto n = static_cast<std::int64_t>(std::llround(period_s / dt_s));
  return n < 1 ? 1 : n;
}

}  // namespace

std::string batch_coverage(const Scenario& sc, const ControllerSpec& spec) {
  const core::ControllerParams<double>& p = spec.params;
  if (spec.replay != nullptr) return "controller type replay";
  if (!batch_is_nftsmc(p.kind) && p.kind != core::ControllerKind::kSmc)
    return std::string("controller type ") + core::law_info(p.kind).name;
  if (!core::check(p).ok()) return "invalid controller parameters";
  const SimulationSpec& sim = sc.simulation;
  if (sim.integrator != Integrator::kRk4) return "simulation.integrator = euler";
  if (sim.computation_delay_samples > 0) return "simulation.computation_delay_samples > 0";
  if (sim.measured_log) return "simulation.measured_log";
  if (std::llround(sc.actual.input_delay_s / sim.dt_s) > 0) return "plant input delay";
  if (sc.base_motion.kind != BaseMotionKind::kNone) return "base motion";
  if (sc.friction.model == FrictionModel::kStribeck) return "friction model stribeck";
  if (sc.friction.model == FrictionModel::kLuGre) return "friction model lugre";
  if (sc.disturbances.size() > 1) return "more than one disturbance";
  if (sc.disturbances.size() == 1) {
    const Disturbance& d = sc.disturbances[0];
    if (d.kind != DisturbanceKind::kAccelSine) return "a disturbance other than an acceleration sine";
    if (d.start_time_s > 0.0) return "a disturbance starting after t = 0";
  }
  if (sc.reference.kind == ReferenceKind::kChirp || sc.reference.kind == ReferenceKind::kMultisine)
    return "reference type chirp or multisine";
  if (sc.sensors.sample_delay_samples > 0) return "sensors.sample_delay_samples > 0";
  if (sc.sensors.rate_source != RateSource::kGyro) return "sensors.rate_source = encoder";
  if (sc.actuator.pwm_bits > 0) return "actuator.pwm_bits > 0";
  const bool observer = core::law_info(p.kind).observer && p.use_observer;
  if (observer && p.observer.discretization != core::ObserverDiscretization::kExactZoh)
    return "observer_discretization = euler";
  if (observer && p.observer.rate_filter_hz > 0.0) return "observer_rate_filter_hz > 0";
  if (batch_is_nftsmc(p.kind)) {
    const core::NftsmcParams<double>& c = p.nftsmc;
    if (p.kind == core::ControllerKind::kINftsmc && c.gain_schedule != core::GainSchedule::kFromStart)
      return "gain_schedule other than from-start";
    if (!(c.g < 2 * c.h && c.g - c.h <= core::kMaxRootFactors && c.p - c.q <= core::kMaxRootFactors &&
          2 * c.q - c.p <= core::kMaxRootFactors))
      return "exponents g, h, p, q beyond the roots-and-products powers";
  }
  return "";
}

std::string batch_compatible(const Scenario& a, const ControllerSpec& ca, const Scenario& b, const ControllerSpec& cb) {
  const SimulationSpec &sa = a.simulation, &sb = b.simulation;
  if (sa.dt_s != sb.dt_s || sa.control_period_s != sb.control_period_s || sa.log_period_s != sb.log_period_s)
    return "a different step, control or log period";
  if (step_count(a) != step_count(b)) return "a different duration";
  if (sa.divergence_bound_rad != sb.divergence_bound_rad) return "a different divergence bound";
  const ReferenceSpec &ra = a.reference, &rb = b.reference;
  if (ra.kind != rb.kind || ra.amplitude_rad != rb.amplitude_rad || ra.frequency_rad_s != rb.frequency_rad_s ||
      ra.phase_rad != rb.phase_rad || ra.slope_rad_s != rb.slope_rad_s || ra.offset_rad != rb.offset_rad ||
      ra.start_time_s != rb.start_time_s || ra.hold_s != rb.hold_s)
    return "a different reference";
  if (a.friction.model != b.friction.model || (a.friction.smoothing_rad_s > 0.0) != (b.friction.smoothing_rad_s > 0.0))
    return "a different friction model";
  if (a.disturbances.size() != b.disturbances.size()) return "a different disturbance list";
  if (!a.disturbances.empty() && (a.disturbances[0].frequency_rad_s != b.disturbances[0].frequency_rad_s ||
                                  a.disturbances[0].phase_rad != b.disturbances[0].phase_rad))
    return "a different disturbance frequency or phase";
  const core::ControllerParams<double>&pa = ca.params, &pb = cb.params;
  if (pa.kind != pb.kind) return "a different controller type";
  const bool oa = core::law_info(pa.kind).observer && pa.use_observer;
  const bool ob = core::law_info(pb.kind).observer && pb.use_observer;
  if (oa != ob) return "the observer on in one, off in the other";
  const bool nft = batch_is_nftsmc(pa.kind);
  const core::SwitchingFunction swa = nft ? pa.nftsmc.switching : pa.smc.switching;
  const core::SwitchingFunction swb = nft ? pb.nftsmc.switching : pb.smc.switching;
  if (swa != swb) return "a different switching function";
  if (nft && (pa.nftsmc.g != pb.nftsmc.g || pa.nftsmc.h != pb.nftsmc.h || pa.nftsmc.p != pb.nftsmc.p ||
              pa.nftsmc.q != pb.nftsmc.q))
    return "different exponents g, h, p, q";
  return "";
}

namespace {

/// Storage of one batch: the job and what its pointers point into.
struct BatchGroup {
  bd::Job job;
  std::vector<Sensors> sensors;
  std::vector<CommandMetricsAccumulator> stats;
};

// simulate_into()'s reset of a result, the trace sized for every sample.
void batch_reset(SimResult& result, const ControllerSpec& spec, std::size_t capacity) {
  result.controller = spec.name;
  result.diverged = false;
  result.diverged_time_s = 0.0;
  result.message.clear();
  result.status = RunStatus::kOk;
  result.signal.clear();
  result.command = CommandMetrics{};
  for (std::vector<double>* c : {&result.measured.t_s, &result.measured.theta_ref_rad, &result.measured.theta_rad,
                                 &result.measured.omega_rad_s, &result.measured.u_V})
    c->clear();
  for (std::vector<double>* c : {&result.trace.t_s, &result.trace.theta_rad, &result.trace.theta_ref_rad,
                                 &result.trace.error_rad, &result.trace.omega_rad_s, &result.trace.u_V, &result.trace.s,
                                 &result.trace.d, &result.trace.d_hat, &result.trace.gamma}) {
    c->clear();
    c->resize(capacity);
  }
}

std::vector<double>* batch_column(Trace& tr, int c) {
  std::vector<double>* const cols[] = {
      &tr.t_s, &tr.theta_rad, &tr.theta_ref_rad, &tr.error_rad, &tr.omega_rad_s, &tr.u_V,
      &tr.s,   &tr.d,         &tr.d_hat,         &tr.gamma};
  return cols[c];
}

// Lane l's constants, each the scalar engine's expression for it.
void batch_lane_constants(bd::Job& job, int l, const Scenario& sc, const ControllerSpec& spec) {
  bd::LaneConstants& k = job.k;
  const Plant plant(sc.actual, sc.friction, sc.disturbances);
  const Plant::RateFunction<FrictionModel::kCoulombViscous, SmoothSign::kByPhi> rf =
      plant.rate_function<FrictionModel::kCoulombViscous>();
  k.a[l] = rf.a;
  k.b[l] = rf.b;
  k.inv_j[l] = rf.inv_j;
  k.tc[l] = sc.friction.coulomb_Nm;
  k.bv[l] = sc.friction.viscous_Nm_s_per_rad;
  k.phi_f[l] = sc.friction.model == FrictionModel::kNone ? 1.0 : sc.friction.smoothing_rad_s;
  k.sine_amp[l] = sc.disturbances.empty() ? 0.0 : sc.disturbances[0].amplitude;
  k.x0[l] = sc.initial_angle_rad;
  k.x1[l] = sc.initial_rate_rad_s;
  k.sat_V[l] = sc.actuator.saturation_V;
  const core::Model<double> nominal = sc.nominal.model();
  k.log_a[l] = nominal.a_per_s;
  k.log_b[l] = nominal.b_rad_s2_per_V;
  const core::ControllerParams<double>& p = spec.params;
  k.ctl_a[l] = p.model.a_per_s;
  k.ctl_b[l] = p.model.b_rad_s2_per_V;
  k.limit_V[l] = p.output_limit_V;
  const double dt = job.control_dt;
  // Ndob::recompute: e^(-lT), e^(aT), Γ = (e^(aT) - 1)/a (T for a -> 0)
  const double lg = p.observer.gain_per_s, a = p.model.a_per_s;
  k.ob_decay[l] = std::exp(-lg * dt);
  k.ob_phi[l] = std::exp(a * dt);
  const double gamma = (std::fabs(a * dt) > 1e-12) ? std::expm1(a * dt) / a : dt;
  k.ob_inv_gamma[l] = 1.0 / gamma;
  k.ob_one_minus[l] = 1.0 - k.ob_decay[l];
  const core::NftsmcParams<double>& c = p.nftsmc;
  k.alpha[l] = c.alpha;
  k.beta[l] = c.beta;
  k.eq_coef[l] = c.beta * static_cast<double>(c.q) / static_cast<double>(c.p);     // βq/p
  k.gh_coef[l] = static_cast<double>(c.g) / (c.alpha * static_cast<double>(c.h));  // g/(αh)
  k.epsilon[l] = c.epsilon;
  k.sigma_th[l] = c.sigma_threshold;
  k.gamma0[l] = c.f_rad_s2;
  k.g_inf[l] = c.n_rad_s3 / c.k_per_s;       // N/k
  k.g_decay[l] = std::exp(-c.k_per_s * dt);  // e^(-kT)
  const bool nft = batch_is_nftsmc(p.kind);
  k.c[l] = p.smc.c_per_s;
  k.k_sw[l] = p.smc.switching_gain;
  k.lambda[l] = p.smc.reaching_rate_per_s;
  k.layer[l] = nft ? c.boundary_layer : p.smc.boundary_layer;
}

void batch_run_group(const std::vector<BatchLane>& lanes, const std::vector<std::size_t>& idx,
                     std::vector<SimResult>& out, BatchMath math) {
  const int w = batch_lanes();
  auto group = std::make_unique<BatchGroup>();
  bd::Job& job = group->job;
  const Scenario& s0 = *lanes[idx[0]].scenario;
  const ControllerSpec& c0 = s0.controllers[lanes[idx[0]].controller];
  const SimulationSpec& sim = s0.simulation;
  job.lanes = static_cast<int>(idx.size());
  job.dt = sim.dt_s;
  job.n = step_count(s0);
  job.m = batch_ratio(sim.control_period_s, sim.dt_s);
  job.r = batch_ratio(sim.log_period_s, sim.dt_s);
  job.control_dt = static_cast<double>(job.m) * sim.dt_s;
  job.theta_bound = std::fmin(sim.divergence_bound_rad, DBL_MAX);
  job.reference = &s0.reference;
  job.strict = math == BatchMath::kStrict;
  const core::ControllerParams<double>& p0 = c0.params;
  job.law = p0.kind == core::ControllerKind::kSmc
                ? bd::Law::kSmc
                : (p0.kind == core::ControllerKind::kINftsmc ? bd::Law::kINftsmc : bd::Law::kNftsmcFixed);
  const core::SwitchingFunction sw = batch_is_nftsmc(p0.kind) ? p0.nftsmc.switching : p0.smc.switching;
  job.sw = sw == core::SwitchingFunction::kSaturation
               ? bd::Switch::kSaturation
               : (sw == core::SwitchingFunction::kTanh ? bd::Switch::kTanh : bd::Switch::kSign);
  job.fric = s0.friction.model == FrictionModel::kNone
                 ? bd::Fric::kNone
                 : (s0.friction.smoothing_rad_s > 0.0 ? bd::Fric::kCoulombTanh : bd::Fric::kCoulombSign);
  job.one_sine = !s0.disturbances.empty();
  if (job.one_sine) {
    job.sine_w = s0.disturbances[0].frequency_rad_s;
    job.sine_ph = s0.disturbances[0].phase_rad;
  }
  job.observer = core::law_info(p0.kind).observer && p0.use_observer;
  const core::NftsmcParams<double>& e = p0.nftsmc;
  job.h = e.h;
  job.q = e.q;
  job.gh_k = e.g - e.h;
  job.pq_k = e.p - e.q;
  job.pq2_k = 2 * e.q - e.p;
  const std::size_t capacity = static_cast<std::size_t>(job.n / job.r + 2);
  group->sensors.reserve(static_cast<std::size_t>(w));
  group->stats.reserve(static_cast<std::size_t>(w));
  for (int l = 0; l < w; ++l) {
    const bool used = l < job.lanes;
    const BatchLane& lane = lanes[idx[used ? static_cast<std::size_t>(l) : 0]];
    const Scenario& sc = *lane.scenario;
    const ControllerSpec& spec = sc.controllers[lane.controller];
    batch_lane_constants(job, l, sc, spec);
    if (!used) continue;
    SimResult& res = out[idx[static_cast<std::size_t>(l)]];
    batch_reset(res, spec, capacity);
    for (int col = 0; col < 10; ++col) job.cols[l][col] = batch_column(res.trace, col)->data();
    group->stats.emplace_back(job.control_dt, sc.metrics.hf_cutoff_hz);
    job.stats[l] = &group->stats.back();
    if (sc.sensors.enabled()) {
      group->sensors.emplace_back(sc.sensors, job.control_dt, derive_seed(sc.seed, kStreamGyro));
      job.sensors[l] = &group->sensors.back();
    }
  }
#if !defined(__clang__)
  if (w == 8) bd::run_w8(job);
  else if (w == 4) bd::run_w4(job);
  else bd::run_w2(job);
#else
  bd::run_w2(job);  // batch_lanes() is 2 in a clang build (kWideLoops)
#endif
  for (int l = 0; l < job.lanes; ++l) {
    SimResult& res = out[idx[static_cast<std::size_t>(l)]];
    const bd::LaneOutcome& o = job.out[l];
    res.command = job.stats[l]->result();
    for (int col = 0; col < 10; ++col) batch_column(res.trace, col)->resize(o.logged);
    if (o.end == bd::LaneEnd::kNonFinite) sim_detail::fail_non_finite(res, o.t_s, o.flags, o.status, o.ref);
    else if (o.end == bd::LaneEnd::kDiverged)
      sim_detail::fail_diverged(res, o.t_s, o.x0, o.x1, 0.0, sim.divergence_bound_rad);
  }
}

}  // namespace

std::vector<LaneEngine> simulate_lanes(const std::vector<BatchLane>& lanes, std::vector<SimResult>& out,
                                       BatchMath math) {
  out.resize(lanes.size());
  std::vector<LaneEngine> engines(lanes.size());
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const Scenario& sc = *lanes[i].scenario;
    engines[i].reason = batch_coverage(sc, sc.controllers[lanes[i].controller]);
    if (engines[i].reason.empty()) pending.push_back(i);
  }
  const auto w = static_cast<std::size_t>(batch_lanes());
  while (!pending.empty()) {
    // The first pending lane leads; those that may share its batch join it, up to W.
    std::vector<std::size_t> group{pending[0]};
    std::vector<std::size_t> rest;
    const Scenario& s0 = *lanes[pending[0]].scenario;
    const ControllerSpec& c0 = s0.controllers[lanes[pending[0]].controller];
    for (std::size_t j = 1; j < pending.size(); ++j) {
      const Scenario& sj = *lanes[pending[j]].scenario;
      if (group.size() < w && batch_compatible(s0, c0, sj, sj.controllers[lanes[pending[j]].controller]).empty())
        group.push_back(pending[j]);
      else rest.push_back(pending[j]);
    }
    batch_run_group(lanes, group, out, math);
    for (std::size_t i : group) engines[i].batch = true;
    pending.swap(rest);
  }
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    if (engines[i].batch) continue;
    const Scenario& sc = *lanes[i].scenario;
    simulate_into(sc, sc.controllers[lanes[i].controller], out[i]);
  }
  return engines;
}

}  // namespace eostab
