// eostab benchmarks: the frequency-domain engines on the paper's plant
// (scenarios/freq-paper.toml: friction, 10 kHz control). The target of
// issue 12: a 30-point stepped sine of the three paper controllers on 2 cores
// in under 10 s. Results: docs/performance.md.
//
//   build/bench/bench_freq --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <string>

#include "eostab/freq/margins.hpp"
#include "eostab/freq/stepped_sine.hpp"
#include "eostab/sim/scenario.hpp"

namespace {

const std::string kPaper = std::string(EOSTAB_SOURCE_DIR) + "/scenarios/freq-paper.toml";

const eostab::Scenario& paper() {
  static const eostab::Scenario sc = eostab::load_scenario_file(kPaper);
  return sc;
}

// 30 log-spaced points 0.1-50 Hz of the three paper controllers (the command's
// defaults), output 0 = angle (tracking), 1 = error (sensitivity), at J jobs.
void BM_SteppedSine30x3(benchmark::State& state) {
  eostab::freq::SteppedSineRequest rq;
  rq.input = eostab::freq::Input::kReference;
  rq.output = state.range(0) == 0 ? eostab::freq::Output::kAngle : eostab::freq::Output::kError;
  rq.frequencies_hz = eostab::freq::log_spaced(0.1, 50.0, 30);
  rq.amplitudes = {0.01};
  rq.controllers = {"i-nftsmc", "nftsmc-fixed", "smc"};
  rq.jobs = static_cast<unsigned>(state.range(1));
  int runs = 0;
  for (auto _ : state) {
    const auto r = eostab::freq::stepped_sine(paper(), rq);
    runs = 0;
    for (const auto& fr : r)
      for (const auto& p : fr.points) runs += p.runs;
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["simulations"] = runs;
  state.SetLabel(std::string(rq.output == eostab::freq::Output::kAngle ? "reference->angle" : "reference->error") +
                 ", " + std::to_string(state.range(1)) + " jobs");
}

// `eostab margins` defaults (probe bisections and the 40-point broken-loop
// sweep) for one controller at 2 jobs.
void BM_Margins(benchmark::State& state) {
  eostab::freq::MarginsRequest rq;
  static const char* names[] = {"i-nftsmc", "nftsmc-fixed", "smc", "pid"};
  rq.controllers = {names[state.range(0)]};
  rq.jobs = 2;
  for (auto _ : state) {
    const auto r = eostab::freq::margins(paper(), rq);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(names[state.range(0)]);
}

}  // namespace

BENCHMARK(BM_SteppedSine30x3)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_Margins)->DenseRange(0, 3)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();
