// eostab command line (temporary minimal version for calibration).
#include <cstdio>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::vector<std::string> sets;
  for (int i = 2; i < argc; ++i) sets.emplace_back(argv[i]);
  try {
    const eostab::Scenario sc = eostab::load_scenario_file(argv[1], sets);
    const eostab::ScenarioRun run = eostab::run_scenario(sc);
    for (const auto& r : run.runs) {
      const auto& m = r.metrics;
      std::printf("%-14s rise %.4f settle %.4f over %.3f conv %.4f rms %.3e max %.3e obs %.3e chat %.1f div %d %s\n",
                  r.result.controller.c_str(), m.rise_time_s.value_or(-1), m.settling_time_s.value_or(-1),
                  m.overshoot_pct.value_or(-1), m.convergence_time_s.value_or(-1), m.rms_error_rad,
                  m.max_abs_error_rad, m.max_observer_error, m.chattering_V_per_s, r.result.diverged,
                  r.result.message.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eostab: %s\n", e.what());
    return 2;
  }
  return 0;
}
