// eostab benchmarks: the cost of one Pareto front point (eostab pareto: one
// tune of one controller under one effort bound, at the paper's per-point
// budget of 30 candidates in 2 starts) on scenarios/step-disturbed.toml, and
// of one theory case (eostab theory: the simulation at the control rate and
// the reaching bound). Figures: docs/performance.md ("Pareto fronts").
//
//   build/bench/bench_pareto --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <time.h>

#include <fstream>
#include <sstream>
#include <string>

#include "eostab/pareto/pareto.hpp"
#include "eostab/theory/theory.hpp"

namespace {

const std::string kSource = std::string(EOSTAB_SOURCE_DIR) + "/scenarios/step-disturbed.toml";

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// One front point: the controller tuned under max_abs_u_V <= 0.4 (one thread).
/// Counters: candidates of the point, CPU seconds per point.
void BM_ParetoPoint(benchmark::State& state, const std::string& controller) {
  eostab::pareto::ParetoProblem p;
  p.scenario_text = text_of(kSource);
  p.scenario_source = kSource;
  p.controllers = {controller};
  p.bounds[eostab::pareto::EffortKind::kPeak] = {0.4};
  eostab::pareto::ParetoOptions o;
  o.evaluations = 30;
  o.starts = 2;
  o.jobs = 1;
  double cpu = 0;
  std::size_t candidates = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const eostab::pareto::ParetoResult r = eostab::pareto::pareto(p, o);
    cpu += process_cpu_s() - c0;
    candidates += r.evaluations;
    benchmark::DoNotOptimize(r.fronts.front().points.front().objective);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["candidates"] = static_cast<double>(candidates) / n;
  state.counters["cpu_s_per_point"] = cpu / n;
  state.SetLabel(controller + ", step-disturbed.toml, 30 candidates, 2 starts, 1 thread");
}

/// One theory case: the scenario's own initial state, one controller.
void BM_TheoryNominal(benchmark::State& state) {
  const std::string text = text_of(kSource);
  eostab::theory::TheoryOptions o;
  o.grid_errors_rad.clear();
  o.jobs = 1;
  for (auto _ : state) {
    const eostab::theory::TheoryResult r = eostab::theory::analyse(text, kSource, o);
    benchmark::DoNotOptimize(r.controllers.front().nominal.bound.time_s);
  }
  state.SetLabel("step-disturbed.toml, 2 controllers, nominal cases only");
}

}  // namespace

BENCHMARK_CAPTURE(BM_ParetoPoint, i_nftsmc, std::string("i-nftsmc"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ParetoPoint, nftsmc_fixed, std::string("nftsmc-fixed"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ParetoPoint, smc, std::string("smc"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TheoryNominal)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
