// eostab run SCENARIO --out DIR: simulate every controller, write
// DIR/metrics.json and DIR/<controller>.csv, one summary line per controller.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_gimbal.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/report/run_outputs.hpp"

namespace eostab::cli {

namespace {

struct RunOptions {
  std::string scenario;
  std::string out;
  std::vector<std::string> sets;
  unsigned jobs{0};
};

std::string summary_line(const ControllerRun& r, const Scenario& sc, const std::string& csv) {
  const Metrics& m = r.metrics;
  std::string line = r.result.controller + ":";
  if (r.result.status == RunStatus::kNonFinite) {
    line += " NON-FINITE " + r.result.signal + " at t = " + general(r.result.diverged_time_s, 6) +
            " s (trace kept up to there)";
  } else if (r.result.diverged) {
    line += " DIVERGED at t = " + general(r.result.diverged_time_s, 6) + " s (trace kept up to there)";
  } else {
    if (m.settling_time_s) line += " settling " + fixed(m.settling_time_s, 3) + " s,";
    if (m.rise_time_s) line += " rise " + fixed(m.rise_time_s, 3) + " s,";
    if (m.overshoot_pct) line += " overshoot " + fixed(m.overshoot_pct, 2) + " %,";
    line += " RMS error " + sci(m.rms_error_rad, 2) + " rad after " + general(sc.metrics.transient_s, 4) +
            " s, u RMS " + general(m.control_rms_V, 4) + " V";
  }
  return line + " -> " + csv;
}

/// A two-axis scenario (docs/two-axis.md): DIR/metrics.json (per-axis and LOS
/// metrics) and, per controller, NAME.yaw.csv, NAME.pitch.csv, NAME.los.csv.
int run_gimbal_command(const Scenario& sc, const RunOptions& o) {
  io::OutputTransaction out(o.out);
  // Three traces per controller (two axis traces and the LOS trace, ~ one more).
  io::check_estimate(estimate_run(sc, 3 * sc.controllers.size(), true, 0), &out);
  const GimbalScenarioRun run = run_gimbal_scenario(sc, o.jobs);
  std::string text;
  for (const GimbalRun& r : run.runs) {
    for (const auto& [axis, cr] : {std::pair<const char*, const ControllerRun*>{"yaw", &r.yaw}, {"pitch", &r.pitch}}) {
      add_trace_csv(out, r.controller + "." + axis + ".csv", cr->result.trace, &sc);
    }
    write_csv_with_provenance(out, r.controller + ".los.csv", gimbal::los_trace_to_csv(r.los),
                              provenance(kLosTraceFormat, 1, &sc));
    std::string line = r.controller + ":";
    if (r.diverged) line += " FAILED: " + r.message + " (traces kept up to there)";
    else
      line += " LOS RMS error " + sci(r.los_metrics.los_rms_error_rad, 3) + " rad, max " +
              sci(r.los_metrics.los_max_error_rad, 3) + " rad, jitter RMS " + sci(r.los_metrics.los_jitter_rms_rad, 3) +
              " rad after " + general(sc.metrics.transient_s, 4) + " s";
    text += line + " -> " + out.shown(r.controller + ".{yaw,pitch,los}.csv") + "\n";
  }
  out.write_file("metrics.json", gimbal_scenario_json(run).dump(2) + "\n");
  out.commit();
  text += "wrote " + out.shown("metrics.json") + "\n";
  io::write_stdout(text);
  if (run.any_non_finite()) return 4;
  return run.any_diverged() ? 3 : 0;
}

int run_command(const RunOptions& o) {
  // Everything about the input is checked before anything is created; the
  // output folder is locked and staged (io/transaction.hpp), and the memory and
  // disk the run needs are checked before it starts.
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  if (is_two_axis(sc)) return run_gimbal_command(sc, o);
  io::OutputTransaction out(o.out);
  const unsigned threads = run_threads(o.jobs, sc.controllers.size());
  io::check_estimate(estimate_run(sc, threads, true, 0), &out);
  // Each trace goes to its CSV as soon as its controller is done, and is then
  // released: one trace per thread in memory, whatever the controller count.
  ScenarioRunOptions ro;
  ro.jobs = o.jobs;
  ro.keep_traces = false;
  ro.on_done = [&out, &sc](ControllerRun& r) { add_controller_outputs(sc, r, out); };
  const ScenarioRun run = run_with_progress(sc, ro);
  out.write_file("metrics.json", scenario_json(run).dump(2) + "\n");
  out.commit();
  std::string text;
  for (const ControllerRun& r : run.runs) text += summary_line(r, sc, out.shown(trace_file_name(r))) + "\n";
  text += "wrote " + out.shown("metrics.json") + "\n";
  io::write_stdout(text);
  return report_divergence(run);
}

}  // namespace

Command add_run_command(CLI::App& root) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* app = root.add_subcommand(
      "run", "simulate every controller of a scenario; write DIR/metrics.json and DIR/<controller>.csv");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML); `eostab list` shows its keys")
      ->required()
      ->type_name("FILE");
  app->add_option("-o,--out", o->out, "output directory (created; existing files of the same name are replaced)")
      ->required()
      ->type_name("DIR");
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "CSV columns: " + std::string(kTraceCsvHeader) +
      " (one row per log period), after '#' provenance lines (pandas: comment='#').\n"
      "Example:\n"
      "  eostab run scenarios/step.toml --out results/step --set plant.inertia_kg_m2=0.7\n"
      "Exit status: 0 ok, 2 bad input, output or limit (nothing written), 3 a controller diverged (its trace is\n"
      "kept up to that time and metrics.json marks it; the other controllers still run), 4 a run produced a\n"
      "non-finite value (the same, status \"non-finite\"), 5 out of memory.");
  return {app, [o] { return run_command(*o); }};
}


}  // namespace eostab::cli
