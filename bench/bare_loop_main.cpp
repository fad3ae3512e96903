// eostab-bare-loop SCENARIO [--pow | --simulator] [KEY=VALUE ...]: the bare
// loop of bare_loop.hpp as a whole process, the yardstick of `eostab run` in
// docs/performance.md (issue 26, item 4). The scenario is loaded by the library
// (its values only); the loop then runs on its own and prints the final state,
// the RMS error after the metrics' transient and the number of samples.
// --pow: the law's powers by std::pow (before item 5); --simulator: the same
// process shape around the library's simulate() instead (for callgrind and
// for a process pair without `eostab run`'s output files).
//
//   build/bench/eostab-bare-loop scenarios/sine-disturbed.toml duration_s=200
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "bare_loop_scenario.hpp"
#include "eostab/sim/simulator.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENARIO [--pow] [KEY=VALUE ...]\n", argv[0]);
    return 2;
  }
  try {
    bool use_pow = false, use_simulator = false;
    std::vector<std::string> overrides;
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--pow") use_pow = true;
      else if (a == "--simulator") use_simulator = true;
      else overrides.push_back(a);
    }
    const eostab::Scenario sc = eostab::load_scenario_file(argv[1], overrides);
    const eostab::ControllerSpec* spec = nullptr;
    for (const eostab::ControllerSpec& c : sc.controllers)
      if (c.type == "i-nftsmc" && spec == nullptr) spec = &c;
    if (spec == nullptr) throw std::invalid_argument("no i-nftsmc controller in " + sc.name);
    const eostab::bare::BareParams p = eostab::bare::params_from(sc, *spec);
    std::vector<double> theta(static_cast<std::size_t>(p.n / p.r + 2)), err(theta.size()), u(theta.size());
    using eostab::bare::BarePowers;
    eostab::bare::BareResult end{};
    if (use_simulator) {
      const eostab::SimResult r = eostab::simulate(sc, *spec);
      end = {r.trace.theta_rad.back(), r.trace.omega_rad_s.back(), static_cast<std::int64_t>(r.trace.size())};
      std::copy(r.trace.error_rad.begin(), r.trace.error_rad.end(), err.begin());
    } else {
      end = use_pow ? eostab::bare::bare_loop<BarePowers::kPow>(p, theta.data(), err.data(), u.data())
                    : eostab::bare::bare_loop<BarePowers::kRoots>(p, theta.data(), err.data(), u.data());
    }
    double sum = 0.0;
    std::int64_t count = 0;
    for (std::int64_t j = 0; j < end.logged; ++j) {
      if (static_cast<double>(j * p.r) * p.dt < sc.metrics.transient_s) continue;
      sum += err[static_cast<std::size_t>(j)] * err[static_cast<std::size_t>(j)];
      ++count;
    }
    std::printf("theta %.17g omega %.17g rms_error_after_transient %.6g samples %lld\n", end.theta, end.omega,
                count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0, static_cast<long long>(end.logged));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
