// eostab benchmarks: one run of the paper's 20 s sine scenario (three
// controllers, 200,001 steps each, on one thread), the C++ call that
// `eostab run --jobs 1` makes (run_scenario), and the one eostab.simulate(sc,
// jobs=1) makes (run_scenarios with a poll hook: the workers on their own
// thread, the caller polling every 100 ms). python/bench/overhead.py times
// the Python call against BM_RunScenario; the figures are in docs/performance.md.
//
//   build/bench/bench_run --benchmark_repetitions=10
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"

namespace {

const eostab::Scenario& sine() {
  static const eostab::Scenario sc =
      eostab::load_scenario_file(std::string(EOSTAB_SOURCE_DIR) + "/scenarios/sine-disturbed.toml");
  return sc;
}

void BM_RunScenario(benchmark::State& state) {
  const eostab::Scenario& sc = sine();
  for (auto _ : state) {
    eostab::ScenarioRun run = eostab::run_scenario(sc, 1);
    benchmark::DoNotOptimize(run.runs.data());
  }
}

void BM_RunScenariosPolled(benchmark::State& state) {
  const std::vector<eostab::Scenario> scs{sine()};
  for (auto _ : state) {
    std::vector<eostab::ScenarioRun> runs = eostab::run_scenarios(scs, 1, [] { return true; });
    benchmark::DoNotOptimize(runs.data());
  }
}

}  // namespace

BENCHMARK(BM_RunScenario)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RunScenariosPolled)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
