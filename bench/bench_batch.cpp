// eostab benchmarks: the batch engine (include/eostab/sim/batch.hpp) in ns per
// lane-step, against the scalar simulator in ns per step, per controller type
// and control rate, on the paper's sine scenario (1 s of it: 10,000 RK4
// steps). The batch figure runs W lanes of different plant constants (the
// robustness sweep's kind of lane set) with libmvec's vector math, and, as
// "strict", with the scalar libm per lane. Results: docs/performance.md.
//
//   build/bench/bench_batch --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "eostab/sim/batch.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

const std::string kBatchSine = std::string(EOSTAB_SOURCE_DIR) + "/scenarios/sine-disturbed.toml";

std::vector<eostab::Scenario> batch_bench_lanes(int lanes, int control_khz) {
  std::vector<eostab::Scenario> out;
  for (int i = 0; i < lanes; ++i)
    out.push_back(eostab::load_scenario_file(
        kBatchSine, {"duration_s=1", "simulation.control_period_s=" + std::string(control_khz == 1 ? "1e-3" : "1e-4"),
                     "plant.actual.inertia_kg_m2=" + std::to_string(0.5 + 0.02 * i), "seed=" + std::to_string(i)}));
  return out;
}

// args: controller index (0 i-nftsmc, 1 nftsmc-fixed, 2 smc), control kHz
void BM_ScalarStep(benchmark::State& state) {
  const std::vector<eostab::Scenario> scs = batch_bench_lanes(1, static_cast<int>(state.range(1)));
  const eostab::ControllerSpec& spec = scs[0].controllers[static_cast<std::size_t>(state.range(0))];
  eostab::SimResult r;
  for (auto _ : state) {
    eostab::simulate_into(scs[0], spec, r);
    benchmark::DoNotOptimize(r.trace.theta_rad.data());
  }
  const double steps = static_cast<double>(eostab::step_count(scs[0]));
  state.counters["ns_per_step"] = benchmark::Counter(steps * static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(spec.name + " @ " + std::to_string(state.range(1)) + " kHz control");
}

// args: controller index, control kHz, strict (1) or vector (0) math
void BM_BatchLaneStep(benchmark::State& state) {
  const int w = eostab::batch_lanes();
  const std::vector<eostab::Scenario> scs = batch_bench_lanes(w, static_cast<int>(state.range(1)));
  const auto c = static_cast<std::size_t>(state.range(0));
  std::vector<eostab::BatchLane> lanes;
  for (const eostab::Scenario& sc : scs) lanes.push_back({&sc, c});
  const eostab::BatchMath math = state.range(2) != 0 ? eostab::BatchMath::kStrict : eostab::BatchMath::kVector;
  std::vector<eostab::SimResult> out;
  for (auto _ : state) {
    const std::vector<eostab::LaneEngine> eng = eostab::simulate_lanes(lanes, out, math);
    if (!eng[0].batch) state.SkipWithError(eng[0].reason.c_str());
    benchmark::DoNotOptimize(out[0].trace.theta_rad.data());
  }
  const double lane_steps = static_cast<double>(eostab::step_count(scs[0])) * w;
  state.counters["ns_per_lane_step"] = benchmark::Counter(lane_steps * static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(scs[0].controllers[c].name + " @ " + std::to_string(state.range(1)) + " kHz control, W = " +
                 std::to_string(w) + " (" + eostab::batch_isa() + "), " + (state.range(2) != 0 ? "strict" : "libmvec"));
}

}  // namespace

BENCHMARK(BM_ScalarStep)->ArgsProduct({{0, 1, 2}, {10, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BatchLaneStep)->ArgsProduct({{0, 1, 2}, {10, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
