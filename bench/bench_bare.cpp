// eostab benchmarks (issue 26, item 4): the simulator against the bare loop of
// bare_loop.hpp, a yardstick that implements the plant, the NDOB and the
// I-NFTSMC law itself (bench_sim.cpp's hand loop shares core::Controller, so it
// cannot see a slowdown inside the law). Two scenarios, the I-NFTSMC alone:
//   0  scenarios/sine-disturbed.toml over 200 s (2,000,001 steps at dt = 1e-4,
//      the law at 10 kHz), the table;
//   1  scenarios/step-disturbed.toml as shipped (10 s, 100,001 steps).
// Before timing, each benchmark checks that the bare loop gives the simulator's
// trace to the bit (tests/test_bare_loop.cpp asserts it too) and fails otherwise.
// Figures and the ratio table: docs/performance.md.
//
//   build/bench/bench_bare --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bare_loop_scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

using eostab::Scenario;
using eostab::bare::BarePowers;

/// The form of the fractional powers the simulator's law takes (core/nftsmc.hpp).
constexpr BarePowers kSimulatorForm = BarePowers::kRoots;

const Scenario& scenario(std::int64_t which) {
  static const Scenario sine = eostab::load_scenario_file(
      std::string(EOSTAB_SOURCE_DIR) + "/scenarios/sine-disturbed.toml", {"duration_s=200"});
  static const Scenario step =
      eostab::load_scenario_file(std::string(EOSTAB_SOURCE_DIR) + "/scenarios/step-disturbed.toml");
  return which == 0 ? sine : step;
}

const eostab::ControllerSpec& i_nftsmc(const Scenario& sc) {
  for (const eostab::ControllerSpec& c : sc.controllers)
    if (c.type == "i-nftsmc") return c;
  return sc.controllers.front();
}

const char* name_of(std::int64_t which) { return which == 0 ? "sine-disturbed 200 s" : "step-disturbed 10 s"; }

void per_step(benchmark::State& state, const Scenario& sc) {
  state.counters["time_per_step"] = benchmark::Counter(static_cast<double>(eostab::step_count(sc)),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

struct Buffers {
  std::vector<double> theta, err, u;
  explicit Buffers(const eostab::bare::BareParams& p)
      : theta(static_cast<std::size_t>(p.n / p.r + 2)), err(theta.size()), u(theta.size()) {}
};

/// The bare loop in the simulator's form gives the simulator's bits.
bool same_as_simulator(const Scenario& sc, std::string& why) {
  const eostab::bare::BareParams p = eostab::bare::params_from(sc, i_nftsmc(sc));
  Buffers b(p);
  const eostab::bare::BareResult end =
      eostab::bare::bare_loop<kSimulatorForm>(p, b.theta.data(), b.err.data(), b.u.data());
  const eostab::SimResult r = eostab::simulate(sc, i_nftsmc(sc));
  if (static_cast<std::size_t>(end.logged) != r.trace.size()) {
    why = "sample counts differ";
    return false;
  }
  for (std::size_t j = 0; j < r.trace.size(); ++j) {
    if (b.theta[j] != r.trace.theta_rad[j] || b.err[j] != r.trace.error_rad[j] || b.u[j] != r.trace.u_V[j]) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "bare loop differs from the simulator at t = %.6g s", r.trace.t_s[j]);
      why = msg;
      return false;
    }
  }
  return true;
}

/// Args: scenario, powers (0: std::pow as before item 5, 1: roots and products, the simulator's form).
void BM_BareLoop(benchmark::State& state) {
  const Scenario& sc = scenario(state.range(0));
  std::string why;
  if (!same_as_simulator(sc, why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  const eostab::bare::BareParams p = eostab::bare::params_from(sc, i_nftsmc(sc));
  Buffers b(p);
  const bool roots = state.range(1) == 1;
  for (auto _ : state) {
    const eostab::bare::BareResult end =
        roots ? eostab::bare::bare_loop<BarePowers::kRoots>(p, b.theta.data(), b.err.data(), b.u.data())
              : eostab::bare::bare_loop<BarePowers::kPow>(p, b.theta.data(), b.err.data(), b.u.data());
    benchmark::DoNotOptimize(end.theta);
  }
  state.SetLabel(std::string(name_of(state.range(0))) + (roots ? ", roots and products" : ", std::pow") +
                 ((roots == (kSimulatorForm == BarePowers::kRoots)) ? " (the simulator's form)" : ""));
  per_step(state, sc);
}

/// simulate_into() with the result's storage reused, as the sweep and the tuner run it.
void BM_SimulatorReuse(benchmark::State& state) {
  const Scenario& sc = scenario(state.range(0));
  eostab::SimResult r;
  for (auto _ : state) {
    eostab::simulate_into(sc, i_nftsmc(sc), r);
    benchmark::DoNotOptimize(r.trace.theta_rad.back());
  }
  state.SetLabel(std::string(name_of(state.range(0))) + ", storage reused");
  per_step(state, sc);
}

/// simulate(): a fresh SimResult per call, as `eostab run` makes one per controller.
void BM_Simulator(benchmark::State& state) {
  const Scenario& sc = scenario(state.range(0));
  for (auto _ : state) {
    eostab::SimResult r = eostab::simulate(sc, i_nftsmc(sc));
    benchmark::DoNotOptimize(r.trace.theta_rad.back());
  }
  state.SetLabel(std::string(name_of(state.range(0))) + ", fresh result");
  per_step(state, sc);
}

}  // namespace

BENCHMARK(BM_BareLoop)->ArgsProduct({{0, 1}, {1, 0}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulatorReuse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Simulator)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
