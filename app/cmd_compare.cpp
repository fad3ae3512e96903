// eostab compare SCENARIO [--out DIR] [--format table|json]: run every
// controller and print their metrics side by side; with --out, also write the
// run outputs and overlay figures (PNG + SVG) into DIR.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/text.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/report/run_outputs.hpp"
#include "eostab/report/figures.hpp"

namespace eostab::cli {

namespace {

struct CompareOptions {
  std::string scenario;
  std::string out;
  std::string format{"table"};
  std::vector<std::string> sets;
  unsigned jobs{0};
};

std::string metrics_table(const ScenarioRun& run) {
  const Scenario& sc = run.scenario;
  const std::vector<std::string> header{"controller",           "rise [s]",         "settling [s]", "overshoot [%]",
                                        "convergence [s]",      "IAE [rad·s]",      "RMS e [rad]",  "max |e| [rad]",
                                        "max |D-D̂| [rad/s²]", "u TV [V/s]",       "u sign changes [1/s]",
                                        "u HF RMS [V]",         "u RMS [V]",        "status"};
  std::vector<std::string> head = header;
  // LOS jitter columns when the scenario asks for them ([metrics] los_window_s).
  const bool los = sc.metrics.los_window_s > 0.0;
  if (los) head.insert(head.end() - 1, {"LOS RMS [urad]", "LOS peak [urad]"});
  std::vector<std::vector<std::string>> rows;
  for (const ControllerRun& r : run.runs) {
    const Metrics& m = r.metrics;
    rows.push_back({r.result.controller, fixed(m.rise_time_s, 3), fixed(m.settling_time_s, 3),
                    fixed(m.overshoot_pct, 2), fixed(m.convergence_time_s, 3), general(m.iae, 4),
                    sci(m.rms_error_rad, 2), sci(m.max_abs_error_rad, 2), sci(m.max_observer_error, 2),
                    general(m.u_tv_V_per_s.value_or(std::nan("")), 4),
                    general(m.u_sign_changes_per_s.value_or(std::nan("")), 4),
                    general(m.u_hf_rms_V.value_or(std::nan("")), 4), general(m.control_rms_V, 4), status_text(r)});
    const auto g3 = [](const std::optional<double>& v) { return v ? general(*v, 3) : std::string("-"); };
    if (los) rows.back().insert(rows.back().end() - 1, {g3(m.los_rms_urad), g3(m.los_peak_urad)});

  }
  std::string out = "scenario " + scenario_summary(sc) + "\n";
  out += "rise 10-90 %, settling band " + general(sc.metrics.settling_band * 100.0, 4) +
         " % of the step, convergence |e| < " + general(sc.metrics.convergence_threshold_rad, 4) +
         " rad; RMS e, max |e| and max |D-D̂| over t >= " + general(sc.metrics.transient_s, 4) +
         " s; \"-\" = not defined (not a step, or never reached)\n";
  if (sc.metrics.transient_s >= sc.duration_s)
    out += "note: transient_s = " + general(sc.metrics.transient_s, 4) +
           " s >= duration_s = " + general(sc.duration_s, 4) +
           " s, so RMS e, max |e| and max |D-D̂| have no samples (shown as 0)\n";
  if (los)
    out += "LOS RMS and peak: the LOS error e - mean(e) over the last " + general(sc.metrics.los_window_s, 4) +
           " s (docs/freq.md)\n";
  out += "\n";
  return out + io::render_table(head, rows);
}

/// Points kept per trace for the overlay figures (what write_figure draws).
constexpr std::size_t kFigurePoints = 4000;

int compare_command(const CompareOptions& o) {
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  require_single_axis(sc, "eostab compare");  // docs/two-axis.md: which engines take two axes
  std::unique_ptr<io::OutputTransaction> out;
  if (!o.out.empty()) {
    out = std::make_unique<io::OutputTransaction>(o.out);
    if (!have_gnuplot())
      throw OutputError(o.out +
                        ": the figures need gnuplot, which is not on the PATH "
                        "(apt-get install gnuplot-nox); nothing was written");
  }
  const unsigned threads = run_threads(o.jobs, sc.controllers.size());
  io::check_estimate(estimate_run(sc, threads, out != nullptr, out ? 10 : 0), out.get());
  // Traces are streamed to their CSVs and released as each controller ends;
  // the figures keep a decimated copy of kFigurePoints samples.
  std::vector<Trace> kept(sc.controllers.size());
  ScenarioRunOptions ro;
  ro.jobs = o.jobs;
  ro.keep_traces = false;
  ro.on_done = [&](ControllerRun& r) {
    if (!out) return;
    add_trace_csv(*out, trace_file_name(r), r.result.trace, &sc);
    for (std::size_t i = 0; i < sc.controllers.size(); ++i)
      if (sc.controllers[i].name == r.result.controller) kept[i] = decimate(r.result.trace, kFigurePoints);
  };
  const ScenarioRun run = run_with_progress(sc, ro);
  if (out) {
    out->write_file("metrics.json", scenario_json(run).dump(2) + "\n");
    ScenarioRun figures = run;
    for (std::size_t i = 0; i < figures.runs.size(); ++i) figures.runs[i].result.trace = std::move(kept[i]);
    add_comparison_figures(figures, *out, "", 0);  // already decimated
    out->commit();
  }
  if (o.format == "json") {
    io::write_stdout(scenario_json(run).dump(2) + "\n");
  } else {
    std::string text = metrics_table(run);
    if (out) text += "\nwrote " + o.out + "/: metrics.json, <controller>.csv, figures (PNG + SVG)\n";
    io::write_stdout(text);
  }
  return report_divergence(run);
}

}  // namespace

Command add_compare_command(CLI::App& root) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* app =
      root.add_subcommand("compare", "run every controller of a scenario and print their metrics side by side");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML); `eostab list` shows its keys")
      ->required()
      ->type_name("FILE");
  app->add_option("-o,--out", o->out,
                  "also write metrics.json, <controller>.csv and overlay figures (tracking, error, control, "
                  "sliding, observer_error; PNG + SVG) into DIR")
      ->type_name("DIR");
  app->add_option("--format", o->format, "table (aligned, units in the header) or json (scenario_json on stdout)")
      ->check(CLI::IsMember({"table", "json"}))
      ->type_name("table|json")
      ->capture_default_str();
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "Examples:\n"
      "  eostab compare scenarios/step.toml\n"
      "  eostab compare scenarios/sine-disturbed.toml --set controller.i-nftsmc.k=2.5 --out results/sine\n"
      "  eostab compare scenarios/step.toml --format json | jq '.controllers[].settling_time_s'\n"
      "Exit status: 0 ok, 2 bad input, output or limit (nothing written), 3 a controller diverged,\n"
      "4 a run produced a non-finite value, 5 out of memory.");
  return {app, [o] { return compare_command(*o); }};
}


}  // namespace eostab::cli
