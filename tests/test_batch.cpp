// The batch engine (include/eostab/sim/batch.hpp) against the scalar
// simulator, the reference: docs/batch.md "Accuracy policy".
//  * BatchMath::kStrict: every lane bit-identical to simulate() (trace, command
//    metrics, status, message), on the shipped scenarios, lanes of different
//    parameters, lanes that end early;
//  * BatchMath::kVector without switching decisions (tanh switching): each RMS
//    metric within 1e-9 relative, settling within one control period;
//  * BatchMath::kVector with the sign switching of the paper: the same
//    distribution of each metric over a small sweep (two-sample KS test).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/sim/batch.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab {
namespace {

Scenario batch_scenario(const std::string& file, std::vector<std::string> overrides) {
  return load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/" + file, overrides);
}

// Lane i's parameters: the robustness sweep's kind of variation (J, Km, R,
// the disturbance amplitude, the seed, a gain).
std::vector<std::string> batch_lane_overrides(int i, std::vector<std::string> base) {
  base.push_back("plant.actual.inertia_kg_m2=" + std::to_string(0.5 + 0.03 * i));
  base.push_back("plant.actual.torque_constant_Nm_per_A=" + std::to_string(5.6 + 0.1 * i));
  base.push_back("plant.actual.resistance_ohm=" + std::to_string(7.2 + 0.15 * i));
  base.push_back("disturbance.0.amplitude_rad_s2=" + std::to_string(0.05 + 0.02 * i));
  base.push_back("seed=" + std::to_string(100 + i));
  return base;
}

void batch_expect_identical(const SimResult& a, const SimResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.controller, b.controller);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.diverged_time_s, b.diverged_time_s);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.signal, b.signal);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  const std::vector<double> Trace::*cols[] = {
      &Trace::t_s, &Trace::theta_rad, &Trace::theta_ref_rad, &Trace::error_rad, &Trace::omega_rad_s, &Trace::u_V,
      &Trace::s,   &Trace::d,         &Trace::d_hat,         &Trace::gamma};
  for (const auto col : cols) {
    const std::vector<double>& x = a.trace.*col;
    const std::vector<double>& y = b.trace.*col;
    std::size_t bad = 0;
    for (std::size_t i = 0; i < x.size(); ++i) bad += std::memcmp(&x[i], &y[i], sizeof(double)) != 0 ? 1 : 0;
    EXPECT_EQ(bad, 0u) << "samples differing bit for bit in one column";
  }
  EXPECT_EQ(a.command.ticks, b.command.ticks);
  EXPECT_EQ(a.command.u_tv_V_per_s, b.command.u_tv_V_per_s);
  EXPECT_EQ(a.command.u_hf_rms_V, b.command.u_hf_rms_V);
  EXPECT_EQ(a.command.u_sign_changes_per_s, b.command.u_sign_changes_per_s);
}

// Runs every controller of each scenario as one lane set, and the scalar engine on each.
void batch_check_strict(const std::vector<Scenario>& scs, bool expect_batch) {
  std::vector<BatchLane> lanes;
  for (const Scenario& sc : scs)
    for (std::size_t c = 0; c < sc.controllers.size(); ++c) lanes.push_back({&sc, c});
  std::vector<SimResult> out;
  const std::vector<LaneEngine> eng = simulate_lanes(lanes, out, BatchMath::kStrict);
  ASSERT_EQ(out.size(), lanes.size());
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const Scenario& sc = *lanes[i].scenario;
    EXPECT_EQ(eng[i].batch, expect_batch) << eng[i].reason;
    const SimResult ref = simulate(sc, sc.controllers[lanes[i].controller]);
    batch_expect_identical(out[i], ref, "lane " + std::to_string(i) + " " + ref.controller);
  }
}

TEST(BatchEngine, StrictMathIsBitIdenticalOnTheShippedScenarios) {
  // sine-disturbed (one sine, Coulomb-viscous tanh friction, the three laws
  // with the NDOB) at the robustness sweep's settings, 6 lanes of parameters:
  // more than W = 4, so two batches, the second partly empty.
  std::vector<Scenario> scs;
  for (int i = 0; i < 6; ++i)
    scs.push_back(batch_scenario("sine-disturbed.toml",
                                 batch_lane_overrides(i, {"duration_s=1.5", "simulation.control_period_s=1e-3",
                                                          "sensors.gyro_noise_density_rad_s_rtHz=1e-4"})));
  batch_check_strict(scs, true);
  // step-disturbed at 10 kHz control, the paper's setting.
  std::vector<Scenario> steps;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::string> o = {"duration_s=1", "plant.actual.inertia_kg_m2=" + std::to_string(0.55 + 0.05 * i)};
    steps.push_back(batch_scenario("step-disturbed.toml", o));
  }
  batch_check_strict(steps, true);
}

TEST(BatchEngine, SwitchingFunctionsSaturationAndLimitsMatchBitForBit) {
  std::vector<Scenario> scs;
  const char* sw[] = {"saturation", "tanh"};
  for (const char* s : sw) {
    for (int i = 0; i < 2; ++i) {
      std::vector<std::string> o = batch_lane_overrides(
          i, {"duration_s=1", "actuator.saturation_V=" + std::to_string(0.3 + 0.1 * i),
              "controller.i-nftsmc.switching=" + std::string(s), "controller.nftsmc-fixed.switching=" + std::string(s),
              "controller.smc.switching=" + std::string(s), "controller.smc.output_limit_V=0.25",
              "controller.i-nftsmc.boundary_layer=0.02"});
      scs.push_back(batch_scenario("sine-disturbed.toml", o));
    }
  }
  batch_check_strict(scs, true);
}

TEST(BatchEngine, LanesThatDivergeEndEarlyAndTheOthersGoOn) {
  // |θ| bound 0.6 rad under a 1 rad sine: every lane crosses it, each at its
  // own time (different J and gains); the lanes still running are unaffected.
  std::vector<Scenario> scs;
  for (int i = 0; i < 5; ++i) {
    std::vector<std::string> o = batch_lane_overrides(
        i, {"duration_s=4", "simulation.divergence_bound_rad=0.6", "simulation.control_period_s=1e-3",
            "controller.i-nftsmc.alpha=" + std::to_string(1 + i), "controller.smc.c=" + std::to_string(1 + i)});
    scs.push_back(batch_scenario("sine-disturbed.toml", o));
  }
  batch_check_strict(scs, true);
  const SimResult r = simulate(scs[0], scs[0].controllers[0]);
  EXPECT_EQ(r.status, RunStatus::kDiverged);  // the case is what it claims
}

TEST(BatchEngine, UncoveredFeaturesRunOnTheScalarEngineAndSayWhy) {
  const Scenario base = batch_scenario("sine-disturbed.toml", {"duration_s=0.5"});
  EXPECT_EQ(batch_coverage(base, base.controllers[0]), "");
  const Scenario lugre =
      batch_scenario("sine-disturbed.toml", {"duration_s=0.5", "friction.model=lugre", "friction.static_Nm=0.15"});
  EXPECT_EQ(batch_coverage(lugre, lugre.controllers[0]), "friction model lugre");
  const Scenario delay = batch_scenario("sine-disturbed.toml", {"duration_s=0.5", "sensors.sample_delay_samples=2"});
  EXPECT_EQ(batch_coverage(delay, delay.controllers[1]), "sensors.sample_delay_samples > 0");
  const Scenario sched =
      batch_scenario("sine-disturbed.toml", {"duration_s=0.5", "controller.i-nftsmc.gain_schedule=on-error"});
  EXPECT_EQ(batch_coverage(sched, sched.controllers[0]), "gain_schedule other than from-start");
  // A mixed set: the uncovered lanes on the scalar engine, named, bit for bit.
  std::vector<BatchLane> lanes = {{&base, 0}, {&lugre, 0}, {&base, 2}, {&delay, 1}};
  std::vector<SimResult> out;
  const std::vector<LaneEngine> eng = simulate_lanes(lanes, out, BatchMath::kStrict);
  EXPECT_TRUE(eng[0].batch);
  EXPECT_FALSE(eng[1].batch);
  EXPECT_EQ(eng[1].reason, "friction model lugre");
  EXPECT_TRUE(eng[2].batch);
  EXPECT_EQ(eng[3].reason, "sensors.sample_delay_samples > 0");
  for (std::size_t i = 0; i < lanes.size(); ++i)
    batch_expect_identical(out[i], simulate(*lanes[i].scenario, lanes[i].scenario->controllers[lanes[i].controller]),
                           "lane " + std::to_string(i));
  // Lanes that differ in structure do not share a batch.
  const Scenario other = batch_scenario("sine-disturbed.toml", {"duration_s=0.6"});
  EXPECT_EQ(batch_compatible(base, base.controllers[0], other, other.controllers[0]), "a different duration");
  EXPECT_EQ(batch_compatible(base, base.controllers[0], base, base.controllers[2]), "a different controller type");
}

TEST(BatchEngine, SweepRecordsOfTheBatchEngineMatchTheScalarOnes) {
  // The robustness sweep's first 4 runs (one batch of W = 4 on AVX2): the same
  // run, seed and params, the same fields, every metric within 1e-9 relative
  // (no switching decision flipped there, docs/batch.md), and the engine named.
  const sweep::SweepSpec spec = sweep::load_sweep_file(std::string(EOSTAB_SCENARIO_DIR) + "/robustness.toml");
  std::vector<sweep::EngineUse> uses;
  const std::vector<nlohmann::json> recs = sweep::run_records(spec, 0, 4, Engine::kBatch, BatchMath::kVector, uses);
  ASSERT_EQ(recs.size(), 4u);
  for (std::uint64_t i = 0; i < 4; ++i) {
    const nlohmann::json ref = sweep::run_record(spec, i);
    EXPECT_EQ(recs[i]["run"], ref["run"]);
    EXPECT_EQ(recs[i]["seed"], ref["seed"]);
    EXPECT_EQ(recs[i]["params"], ref["params"]);
    for (const auto& [name, m] : ref["controllers"].items()) {
      ASSERT_TRUE(recs[i]["controllers"].contains(name));
      for (const auto& [key, v] : m.items()) {
        const nlohmann::json& w = recs[i]["controllers"][name][key];
        ASSERT_EQ(w.type(), v.type()) << name << " " << key;
        if (v.is_number_float())
          EXPECT_LE(std::fabs(w.get<double>() - v.get<double>()), 1e-9 * std::fabs(v.get<double>()))
              << name << " " << key;
        else EXPECT_EQ(w, v) << name << " " << key;
      }
    }
  }
  ASSERT_EQ(uses.size(), spec.controllers.size());
  for (const sweep::EngineUse& u : uses) {
    EXPECT_TRUE(u.batch) << u.controller << ": " << u.reason;
    EXPECT_EQ(u.runs, 4u);
  }
}

TEST(BatchEngine, EngineFlagValues) {
  Engine e = Engine::kScalar;
  EXPECT_TRUE(parse_engine("batch", e));
  EXPECT_EQ(e, Engine::kBatch);
  EXPECT_TRUE(parse_engine("auto", e));
  EXPECT_EQ(e, Engine::kAuto);
  EXPECT_TRUE(parse_engine("scalar", e));
  EXPECT_EQ(e, Engine::kScalar);
  EXPECT_FALSE(parse_engine("Batch", e));
  EXPECT_EQ(engine_value_error("simd"), "expected scalar, batch or auto (got \"simd\")");
  // The command line: the exact one-line error, exit status 2, nothing written.
  const std::string out = (std::filesystem::temp_directory_path() / "eostab-batch-engine-flag").string();
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(EOSTAB_CLI_PATH) + " sweep " + EOSTAB_SCENARIO_DIR +
                          "/robustness.toml --engine simd --out " + out + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) text += buf;
  const int status = ::pclose(pipe);
  EXPECT_EQ(text, "eostab: --engine: expected scalar, batch or auto (got \"simd\")\n");
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(out));
  const int w = batch_lanes();
  EXPECT_TRUE(w == 2 || w == 4 || w == 8);
}

}  // namespace
}  // namespace eostab
