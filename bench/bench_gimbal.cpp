// eostab benchmarks: the two-axis gimbal (docs/two-axis.md) against the single
// axis. The target: a 20 s two-axis run at 10 kHz costs under 2.2x a
// single-axis run. Both run the paper's i-nftsmc for 20 s on 1e-4 s steps
// (scenarios/two-axis.toml, scenarios/step-disturbed.toml); the ratio is
// the two times' quotient.
//
//   build/bench/bench_gimbal --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <string>

#include "eostab/sim/gimbal.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

const eostab::Scenario& gimbal_bench_two_axis() {
  static const eostab::Scenario sc =
      eostab::load_scenario_file(std::string(EOSTAB_SOURCE_DIR) + "/scenarios/two-axis.toml", {"duration_s=20"});
  return sc;
}

const eostab::Scenario& gimbal_bench_single_axis() {
  static const eostab::Scenario sc =
      eostab::load_scenario_file(std::string(EOSTAB_SOURCE_DIR) + "/scenarios/step-disturbed.toml", {"duration_s=20"});
  return sc;
}

void BM_SingleAxis20s(benchmark::State& state) {
  const eostab::Scenario& sc = gimbal_bench_single_axis();
  for (auto _ : state) {
    eostab::SimResult r = eostab::simulate(sc, sc.controllers[0]);
    benchmark::DoNotOptimize(r.trace.theta_rad.data());
  }
}
BENCHMARK(BM_SingleAxis20s)->Unit(benchmark::kMillisecond);

void BM_TwoAxisKinematic20s(benchmark::State& state) {
  const eostab::Scenario& sc = gimbal_bench_two_axis();
  for (auto _ : state) {
    eostab::gimbal::GimbalResult r = eostab::gimbal::simulate_gimbal(sc, sc.controllers[0]);
    benchmark::DoNotOptimize(r.los.los_error_rad.data());
  }
}
BENCHMARK(BM_TwoAxisKinematic20s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
