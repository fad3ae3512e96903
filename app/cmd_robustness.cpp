// eostab robustness SCENARIO.toml : per controller, the added computation
// delay at which the loop diverges (bisection with the simulator) and the NDOB
// error under gyro noise with and without the observer's Q-filter. The
// engines are eostab/analysis/robustness.hpp; this file parses and prints.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/analysis/robustness.hpp"
#include "eostab/io/output.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct RobustnessOptions {
  std::string scenario;
  std::vector<std::string> sets;
  double delay_max_s{0.05};
  double error_bound_rad{0.1};
  double rate_filter_hz{10.0};
  double gyro_noise{1e-4};         ///< the robustness sweep's gyro noise density
  double noise_control_s{1e-3};    ///< the robustness sweep's 1 kHz control period
  std::string format{"table"};
};

void check_positive(const char* flag, double v, const char* unit) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw ScenarioError(flag, 0, 0, "", std::string("expected a finite number > 0 [") + unit + "] (got " +
                                            std::to_string(v) + ")");
}

std::string g4(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

int robustness_command(const RobustnessOptions& o) {
  check_positive("--gyro-noise", o.gyro_noise, "rad/s/sqrt(Hz)");
  check_positive("--noise-control-period", o.noise_control_s, "s");
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  require_single_axis(sc, "eostab robustness");  // docs/two-axis.md: which engines take two axes
  std::vector<std::string> noisy_sets = o.sets;
  noisy_sets.push_back("sensors.gyro_noise_density_rad_s_rtHz=" + std::to_string(o.gyro_noise));
  noisy_sets.push_back("simulation.control_period_s=" + std::to_string(o.noise_control_s));
  const Scenario noisy = load_scenario_file(o.scenario, noisy_sets);
  DelaySearchOptions dso;
  dso.max_delay_s = o.delay_max_s;
  dso.error_bound_rad = o.error_bound_rad;
  {  // Before any run: the bisection's runs of every controller (the doublings and halvings
     // of the delay, in steps of dt) and the two observer runs, each the scenario's length.
    const double max_steps = std::max(1.0, o.delay_max_s / sc.simulation.dt_s);
    const std::uint64_t runs = 4 + 2 * static_cast<std::uint64_t>(std::ceil(std::log2(max_steps)));
    io::Estimate e = estimate_run(sc, 1, false, 0);
    e.steps = io::sat_mul(e.steps, runs);
    e.steps_what = "up to " + std::to_string(runs) + " runs of " + e.steps_what;
    e.steps_remedy = "a smaller --delay-max, or raise simulation.dt_s or shorten duration_s";
    io::check_estimate(e, nullptr);
  }
  const std::initializer_list<FlagOf> flags{
      {"max_delay_s", "--delay-max"}, {"error_bound_rad", "--error-bound"}, {"filter_hz", "--rate-filter-hz"}};
  const std::vector<DelaySearchResult> delays = with_flags(flags, [&] { return divergence_delays(sc, dso); });
  const std::vector<ObserverErrorRow> obs =
      with_flags(flags, [&] { return observer_error_with_filter(noisy, o.rate_filter_hz); });

  if (o.format == "json") {
    const nlohmann::json j = robustness_json(sc, delays, obs, o.error_bound_rad, o.gyro_noise, o.noise_control_s);
    io::write_stdout(j.dump(2) + "\n");
    return 0;
  }
  std::string out = "scenario " + sc.name + "\n\n";
  out += "delay at divergence: the added computation delay at which the loop diverges (run diverged, or max |e| "
         "after t = " +
         g4(sc.metrics.transient_s) + " s above " + g4(o.error_bound_rad) + " rad), bisected to dt = " +
         g4(sc.simulation.dt_s) + " s, on top of computation_delay_samples = " +
         std::to_string(sc.simulation.computation_delay_samples) + ":\n\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-16s %22s %14s %5s  %s\n", "controller", "delay at divergence", "holds up to",
                "runs", "what failed");
  out += line;
  for (const DelaySearchResult& d : delays) {
    const std::string at =
        d.diverges_at_zero ? "0 (no delay)" : d.found ? g4(d.delay_at_divergence_s * 1e3) + " ms" : "-";
    const std::string held = d.diverges_at_zero ? "-" : g4(d.last_stable_s * 1e3) + " ms";
    std::snprintf(line, sizeof line, "%-16s %22s %14s %5d  %s\n", d.controller.c_str(), at.c_str(), held.c_str(),
                  d.runs, d.found ? d.why.c_str() : ("held up to --delay-max " + g4(o.delay_max_s) + " s").c_str());
    out += line;
  }
  out += "\nNDOB error D - D^ over t >= " + g4(noisy.metrics.transient_s) + " s with gyro noise " + g4(o.gyro_noise) +
         " rad/s/sqrt(Hz) at a " + g4(1.0 / o.noise_control_s) +
         " Hz control rate (the robustness sweep's), Q-filter off and at " + g4(o.rate_filter_hz) + " Hz:\n\n";
  std::snprintf(line, sizeof line, "%-16s %12s %14s %14s\n", "controller", "Q-filter", "RMS [rad/s^2]",
                "peak [rad/s^2]");
  out += line;
  for (const ObserverErrorRow& r : obs) {
    std::snprintf(line, sizeof line, "%-16s %12s %14s %14s%s\n", r.controller.c_str(),
                  r.rate_filter_hz > 0 ? (g4(r.rate_filter_hz) + " Hz").c_str() : "off", g4(r.rms_rad_s2).c_str(),
                  g4(r.peak_rad_s2).c_str(), r.ok ? "" : "  (run failed)");
    out += line;
  }
  io::write_stdout(out);
  return 0;
}

}  // namespace

Command add_robustness_command(CLI::App& root) {
  auto o = std::make_shared<RobustnessOptions>();
  CLI::App* app = root.add_subcommand(
      "robustness",
      "per controller: the computation delay at which the loop diverges, and the NDOB error under gyro noise with "
      "and without the observer's Q-filter");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("--delay-max", o->delay_max_s, "upper end of the delay search [s]")->capture_default_str();
  app->add_option("--error-bound", o->error_bound_rad,
                  "a run whose max |e| after [metrics] transient_s exceeds this counts as diverged [rad]")
      ->capture_default_str();
  app->add_option("--rate-filter-hz", o->rate_filter_hz,
                  "Q-filter bandwidth compared with the filter off (observer_rate_filter_hz) [Hz]")
      ->capture_default_str();
  app->add_option("--gyro-noise", o->gyro_noise,
                  "gyro noise density of the observer runs (robustness.toml's) [rad/s/sqrt(Hz)]")
      ->capture_default_str();
  app->add_option("--noise-control-period", o->noise_control_s,
                  "control period of the observer runs (robustness.toml's 1 kHz) [s]")
      ->capture_default_str();
  app->add_option("--format", o->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}))
      ->type_name("table|json")
      ->capture_default_str();
  add_set_option(*app, o->sets);
  app->footer(
      "Examples:\n"
      "  eostab robustness scenarios/sine-disturbed.toml\n"
      "  eostab robustness scenarios/step-disturbed.toml --delay-max 0.02 --rate-filter-hz 20 --format json\n"
      "Exit status: 0 ok, 2 bad input.");
  return {app, [o] { return robustness_command(*o); }};
}


}  // namespace eostab::cli
