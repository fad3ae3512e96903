// libFuzzer target for the scenario loader (eostab::load_scenario_string).
//
// Input: a scenario file. Leading lines "#set KEY=VALUE" (TOML comments, so
// every seed stays a valid scenario) are passed as --set overrides too.
//
// The property, checked on every input:
//  1. the loader never crashes, hangs or trips ASan/UBSan, and throws nothing
//     but eostab::ScenarioError, located at the file or at a --set;
//  2. a scenario it accepts satisfies every invariant validation promises
//     (checked here independently of the loader's own code: positive finite
//     dt, periods whole multiples of dt, duration >= dt, valid motor
//     constants, unique controller names, controller parameters that pass
//     core::validate and the paper's constraints on p, q, g, h, ...);
//  3. an accepted single-axis scenario simulates (a short prefix of every
//     controller, up to 4 of them) without crashing, and its trace is well
//     formed (a two-axis one is loaded and checked, not simulated yet).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "eostab/analysis/metrics.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

[[noreturn]] void violated(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_scenario: accepted scenario violates: %s %s\n", what, detail.c_str());
  std::abort();
}

#define REQUIRE(cond, detail)               \
  do {                                      \
    if (!(cond)) violated(#cond, (detail)); \
  } while (0)

bool finite(double v) { return std::isfinite(v); }

bool whole_multiple(double period, double dt) {
  const double r = period / dt;
  return std::isfinite(r) && std::round(r) >= 1.0 && std::fabs(r - std::round(r)) <= 1e-9 * std::max(1.0, r);
}

bool odd_positive(int v) { return v > 0 && v % 2 == 1; }

void check_motor(const eostab::MotorConstants& m, const char* which) {
  REQUIRE(finite(m.resistance_ohm) && m.resistance_ohm > 0, which);
  REQUIRE(finite(m.torque_constant_Nm_per_A) && m.torque_constant_Nm_per_A > 0, which);
  REQUIRE(finite(m.back_emf_V_s_per_rad) && m.back_emf_V_s_per_rad >= 0, which);
  REQUIRE(finite(m.amplifier_gain) && m.amplifier_gain > 0, which);
  REQUIRE(finite(m.inertia_kg_m2) && m.inertia_kg_m2 > 0, which);
  REQUIRE(finite(m.a_per_s()) && finite(m.b_rad_s2_per_V()) && m.b_rad_s2_per_V() != 0.0, which);
}

void check_invariants(const eostab::Scenario& sc) {
  REQUIRE(!sc.name.empty() && sc.name.find('/') == std::string::npos && sc.name != "." && sc.name != "..", sc.name);
  const eostab::SimulationSpec& s = sc.simulation;
  REQUIRE(finite(sc.duration_s) && sc.duration_s > 0, "");
  REQUIRE(finite(s.dt_s) && s.dt_s > 0, "");
  REQUIRE(sc.duration_s >= s.dt_s, "");
  REQUIRE(finite(s.control_period_s) && s.control_period_s > 0 && whole_multiple(s.control_period_s, s.dt_s), "");
  REQUIRE(finite(s.log_period_s) && s.log_period_s > 0 && whole_multiple(s.log_period_s, s.dt_s), "");
  REQUIRE(finite(s.divergence_bound_rad) && s.divergence_bound_rad > 0, "");
  const std::int64_t n = eostab::step_count(sc);
  REQUIRE(n >= 1 && n <= 2'000'000'000, std::to_string(n));
  check_motor(sc.nominal, "nominal");
  check_motor(sc.actual, "actual");
  REQUIRE(finite(sc.initial_angle_rad) && finite(sc.initial_rate_rad_s), "");
  const eostab::FrictionParams& f = sc.friction;
  for (double v : {f.coulomb_Nm, f.static_Nm, f.viscous_Nm_s_per_rad, f.smoothing_rad_s, f.lugre_damping_Nm_s_per_rad})
    REQUIRE(finite(v) && v >= 0, "friction");
  REQUIRE(finite(f.stribeck_velocity_rad_s) && f.stribeck_velocity_rad_s > 0, "");
  REQUIRE(finite(f.lugre_stiffness_Nm_per_rad) && f.lugre_stiffness_Nm_per_rad > 0, "");
  for (const eostab::Disturbance& d : sc.disturbances)
    REQUIRE(finite(d.amplitude) && finite(d.value) && finite(d.frequency_rad_s) && d.frequency_rad_s >= 0 &&
                finite(d.phase_rad) && finite(d.start_time_s) && d.start_time_s >= 0,
            "disturbance");
  const eostab::ReferenceSpec& r = sc.reference;
  REQUIRE(finite(r.amplitude_rad) && finite(r.offset_rad) && finite(r.start_time_s) && r.start_time_s >= 0 &&
              finite(r.phase_rad) && finite(r.slope_rad_s) && finite(r.frequency_rad_s),
          "reference");
  if (r.kind == eostab::ReferenceKind::kSine) REQUIRE(r.frequency_rad_s > 0, "");
  const eostab::MetricsSpec& m = sc.metrics;
  REQUIRE(m.settling_band > 0 && m.settling_band < 1, "");
  REQUIRE(finite(m.convergence_threshold_rad) && m.convergence_threshold_rad > 0, "");
  REQUIRE(finite(m.transient_s) && m.transient_s >= 0, "");

  const eostab::SensorSpec& se = sc.sensors;
  REQUIRE(finite(se.encoder_counts_per_rev) && se.encoder_counts_per_rev >= 0, "");
  REQUIRE(finite(se.gyro_noise_density_rad_s_rtHz) && se.gyro_noise_density_rad_s_rtHz >= 0, "");
  REQUIRE(finite(se.gyro_bias_rad_s), "");
  REQUIRE(se.sample_delay_samples >= 0 && se.sample_delay_samples <= eostab::kMaxDelaySamples, "");
  REQUIRE(finite(se.rate_filter_cutoff_hz) && se.rate_filter_cutoff_hz > 0, "");
  REQUIRE(finite(sc.actuator.saturation_V) && sc.actuator.saturation_V >= 0, "");
  REQUIRE(sc.actuator.pwm_bits >= 0 && (sc.actuator.pwm_bits == 0 || sc.actuator.saturation_V > 0), "");
  REQUIRE(s.computation_delay_samples >= 0 && s.computation_delay_samples <= 64, "");

  REQUIRE(!sc.controllers.empty(), "");
  std::set<std::string> names;
  for (const eostab::ControllerSpec& c : sc.controllers) {
    REQUIRE(names.insert(c.name).second, "duplicate " + c.name);
    REQUIRE(!c.name.empty() && c.name.find_first_of("/\\. ") == std::string::npos, c.name);
    const eostab::core::ControllerParams<double>& p = c.params;
    REQUIRE(eostab::core::check(p).ok(), c.name);
    REQUIRE(finite(p.output_limit_V) && p.output_limit_V >= 0, c.name);
    using K = eostab::core::ControllerKind;
    if (p.kind == K::kINftsmc || p.kind == K::kNftsmcFixed) {
      const auto& q = p.nftsmc;
      REQUIRE(c.type == (p.kind == K::kINftsmc ? "i-nftsmc" : "nftsmc-fixed"), c.type);
      REQUIRE(odd_positive(q.p) && odd_positive(q.q) && odd_positive(q.g) && odd_positive(q.h), c.name);
      // 1 < p/q < 2 and g/h > p/q, in integers: q < p < 2q, g q > p h.
      REQUIRE(q.q < q.p && q.p < 2 * static_cast<std::int64_t>(q.q), c.name);
      REQUIRE(static_cast<std::int64_t>(q.g) * q.q > static_cast<std::int64_t>(q.p) * q.h, c.name);
      REQUIRE(finite(q.alpha) && q.alpha > 0 && finite(q.beta) && q.beta > 0, c.name);
      REQUIRE(finite(q.epsilon) && q.epsilon > 0, c.name);
      if (p.kind == K::kINftsmc)
        REQUIRE(finite(q.k_per_s) && q.k_per_s > 0 && q.n_rad_s3 >= 0 && q.f_rad_s2 >= 0, c.name);
    } else if (p.kind == K::kSmc) {
      REQUIRE(c.type == "smc", c.type);
      REQUIRE(finite(p.smc.c_per_s) && p.smc.c_per_s > 0 && finite(p.smc.switching_gain) && p.smc.switching_gain > 0,
              c.name);
    } else {
      REQUIRE(c.type == "pid" && p.kind == K::kPid, c.type);
      REQUIRE(finite(p.pid.angle_kp) && p.pid.angle_kp > 0 && finite(p.pid.rate_kp) && p.pid.rate_kp > 0, c.name);
    }
    if (p.use_observer) REQUIRE(finite(p.observer.gain_per_s) && p.observer.gain_per_s > 0, c.name);
  }
}

void check_simulation(const eostab::Scenario& sc) {
  // A two-axis gimbal is loaded and checked above, but the single-axis
  // simulator refuses it by design (docs/two-axis.md): not simulated here yet.
  if (eostab::is_two_axis(sc)) return;
  eostab::Scenario prefix = sc;
  const std::int64_t steps = std::min<std::int64_t>(eostab::step_count(sc), 256);
  prefix.duration_s = static_cast<double>(steps) * sc.simulation.dt_s;
  if (prefix.controllers.size() > 4) prefix.controllers.resize(4);
  const eostab::MetricsOptions mo = eostab::metrics_options(prefix);
  for (const eostab::ControllerSpec& c : prefix.controllers) {
    const eostab::SimResult r = eostab::simulate(prefix, c);
    const eostab::Trace& t = r.trace;
    REQUIRE(r.controller == c.name, c.name);
    REQUIRE(!t.empty(), c.name);
    REQUIRE(t.theta_rad.size() == t.size() && t.u_V.size() == t.size() && t.gamma.size() == t.size(), c.name);
    for (std::size_t i = 1; i < t.size(); ++i) REQUIRE(t.t_s[i] > t.t_s[i - 1], c.name);
    if (r.diverged) REQUIRE(!r.message.empty() && r.message.find(c.name) != std::string::npos, r.message);
    (void)eostab::compute_metrics(t, mo);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  std::size_t pos = 0;
  while (text.compare(pos, 5, "#set ") == 0 && sets.size() < 8) {
    const std::size_t end = text.find('\n', pos);
    sets.push_back(text.substr(pos + 5, end == std::string::npos ? std::string::npos : end - pos - 5));
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  eostab::Scenario sc;
  try {
    sc = eostab::load_scenario_string(text, "fuzz.toml", sets);
  } catch (const eostab::ScenarioError& e) {
    // Rejected: fine, as long as the error says where.
    REQUIRE(e.file() == "fuzz.toml" || e.file().rfind("--set ", 0) == 0, e.what());
    REQUIRE(std::string(e.what()).rfind(e.file(), 0) == 0, e.what());
    return 0;
  }
  // Any other exception escapes: libFuzzer reports the uncaught exception.
  check_invariants(sc);
  check_simulation(sc);
  return 0;
}
