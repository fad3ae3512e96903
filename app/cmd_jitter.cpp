// eostab jitter SCENARIO [--out DIR]: line-of-sight jitter of every controller
// under the scenario's base motion (RMS, peak, PSD, cumulative RMS), and the
// check of a PSD base-motion profile's synthesis (eostab/freq/jitter.hpp).
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/freq/jitter.hpp"
#include "eostab/freq/report.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct JitterOptions {
  std::string scenario;
  std::string out;
  std::string format{"table"};
  freq::JitterSettings settings;
  bool no_figures{false};
  std::vector<std::string> sets;
  unsigned jobs{0};
};

int jitter_command(const JitterOptions& o) {
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  require_single_axis(sc, "eostab jitter");  // docs/two-axis.md: which engines take two axes
  freq::JitterSettings st = o.settings;
  st.jobs = o.jobs;
  // One run per controller, as `run`: its traces in memory and its steps (no CSV).
  io::check_estimate(estimate_run(sc, std::min<std::size_t>(sc.controllers.size(),
                                                       o.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : o.jobs), false, 0),
                     nullptr);
  if (!o.out.empty()) {
    preflight_output(o.out);
    if (!o.no_figures && !have_gnuplot())
      throw OutputError(o.out +
                        ": the figures need gnuplot, which is not on the PATH (or --no-figures); nothing was written");
  }
  std::unique_ptr<io::OutputTransaction> tx;  // locked and staged before the work, published at the end
  if (!o.out.empty()) tx = std::make_unique<io::OutputTransaction>(o.out);
  const freq::JitterReport rep = with_flags({{"window_s", "--window-s"},
                                             {"segment", "--segment"},
                                             {"segment_s", "--segment-s"},
                                             {"controllers", "--controller"}},
                                              [&] { return freq::analyze_jitter(sc, st); });
  if (tx) {
    freq::write_jitter_outputs(*tx, sc, rep, !o.no_figures);
    tx->commit();
  }
  if (o.format == "json") {
    std::printf("%s\n", freq::jitter_json(sc, rep).dump(2).c_str());
  } else {
    std::printf("%s", freq::jitter_table(sc, rep).c_str());
    if (!o.out.empty())
      std::printf("\nwrote %s/jitter.json, <controller>.los_psd.csv%s%s\n", o.out.c_str(),
                  rep.base.available ? ", base_psd.csv" : "", o.no_figures ? "" : ", figures (PNG + SVG)");
  }
  std::fflush(stdout);
  int status = kExitOk;
  for (const freq::ControllerJitter& j : rep.controllers)
    if (j.diverged) {
      print_error(j.message);
      status = kExitDiverged;
    }
  return status;
}

}  // namespace

Command add_jitter_command(CLI::App& root) {
  auto o = std::make_shared<JitterOptions>();
  CLI::App* app = root.add_subcommand(
      "jitter",
      "line-of-sight jitter of every controller under the scenario's base motion: RMS, peak, PSD, cumulative RMS");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML), e.g. with [base_motion] profile = \"psd\"")
      ->required()
      ->type_name("FILE");
  app->add_option("-o,--out", o->out,
                  "also write DIR/jitter.json, <controller>.los_psd.csv, base_psd.csv and the figures los_psd, "
                  "los_cumulative_rms, base_psd")
      ->type_name("DIR");
  app->add_option("--format", o->format, "table or json (jitter.json on stdout)")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  app->add_option("--window-s", o->settings.window_s,
                  "window at the end of the run [s] (default [metrics] los_window_s, else duration_s - transient_s)");
  app->add_option("--segment", o->settings.segment,
                  "Welch segment length in trace samples (a power of two; default ~n/4)");
  app->add_option("--segment-s", o->settings.segment_s,
                  "Welch segment length in seconds instead: the longest power of two of trace samples not longer "
                  "(up to the window; a longer segment resolves lower frequencies) [s]");
  app->add_option("--controller", o->settings.controllers, "only this controller (repeatable; default all)")
      ->type_name("NAME");
  app->add_flag("--no-figures", o->no_figures, "skip the figures (no gnuplot needed)");
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "LOS error e = theta - theta_d, the inertial pointing error of the pitch axis; jitter = e - mean(e) over\n"
      "the window (the mean is the pointing bias). PSD by Welch (Hann, 50 % overlap), cumulative RMS\n"
      "sqrt(int_0^f S df); below bin 1: the share of the variance in the segment means (eq. J1). docs/jitter.md.\n"
      "Examples:\n"
      "  eostab jitter scenarios/jitter.toml\n"
      "  eostab jitter scenarios/jitter.toml --out results/jitter --jobs 2\n"
      "Exit status: 0 ok, 2 bad input (nothing written), 3 a controller diverged.");
  return {app, [o] { return jitter_command(*o); }};
}


}  // namespace eostab::cli
