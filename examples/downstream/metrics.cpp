// eostab_downstream_metrics SCENARIO.toml: load a scenario, simulate every
// controller, and print the step-response metrics of each trace, through the
// installed C++ library (eostab::eostab).
//
//   $ eostab_downstream_metrics <prefix>/share/eostab/scenarios/step-disturbed.toml
//   # eostab 0.1.0 (git 1a2b3c4d), scenario step-disturbed, 3 controllers
//   i-nftsmc settling_time_s=2.0980000000000003 rise_time_s=1.5819999999999999 ...
//
// Exit status: 0 ok, 2 bad input (the message names file, line, key and value),
// 3 a simulation diverged.
#include <cstdio>
#include <optional>
#include <string>

#include "eostab/analysis/metrics.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/version.hpp"

namespace {

/// Full precision, so that another program can compare the numbers exactly.
std::string number(std::optional<double> v) {
  if (!v) return "none";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", *v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENARIO.toml\n", argv[0]);
    return 2;
  }
  try {
    // Validated once, here: a bad key or value throws eostab::ScenarioError.
    const eostab::Scenario scenario = eostab::load_scenario_file(argv[1]);
    // Every controller of the scenario, on one thread (the result does not
    // depend on the thread count).
    const eostab::ScenarioRun run = eostab::run_scenario(scenario, 1);
    std::printf("# %s, scenario %s, %zu controllers\n", eostab::version_line().c_str(), scenario.name.c_str(),
                run.runs.size());
    for (const eostab::ControllerRun& r : run.runs) {
      if (r.result.diverged) {
        std::printf("%s diverged at t = %.17g s\n", r.result.controller.c_str(), r.result.diverged_time_s);
        continue;
      }
      // Metrics read the trace alone, so the same call measures a recorded
      // trace (eostab::trace_from_csv) as well as this simulated one.
      const eostab::Metrics m = eostab::compute_metrics(r.result, eostab::metrics_options(scenario));
      std::printf("%s settling_time_s=%s rise_time_s=%s overshoot_pct=%s iae_rad_s=%s\n", r.result.controller.c_str(),
                  number(m.settling_time_s).c_str(), number(m.rise_time_s).c_str(), number(m.overshoot_pct).c_str(),
                  number(m.iae).c_str());
    }
    return run.any_diverged() ? 3 : 0;
  } catch (const eostab::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
