// eostab margins SCENARIO [--out DIR] [--format table|json]: each controller's
// gain margin (factor on b) and delay at the limit cycle, bisected with the
// simulator, and the classical GM/PM and PM/ω_c of the loop broken at the
// command (eostab/freq/margins.hpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/freq/margins.hpp"
#include "eostab/freq/report.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct MarginsOptions {
  std::string scenario;
  std::string out;
  std::string format{"table"};
  std::vector<std::string> controllers;
  freq::MarginsRequest rq;
  double loop_from_hz{0.1};
  double loop_to_hz{0.0};
  int loop_points{40};
  bool no_loop{false};
  bool no_figures{false};
  std::vector<std::string> sets;
  unsigned jobs{0};
};

// The request's fields and the flags that set them (the library validates).
constexpr std::initializer_list<FlagOf> kMarginsFlags{
    {"controllers", "--controller"},
    {"probe.step_rad", "--probe-step-rad"},
    {"probe.duration_s", "--probe-duration-s"},
    {"probe.sustain_ratio", "--sustain-ratio"},
    {"probe.floor_fraction", "--floor-fraction"},
    {"max_gain_factor", "--max-gain"},
    {"gain_tolerance", "--gain-tolerance"},
    {"max_delay_s", "--max-delay-s"},
    {"coherence_threshold", "--coherence-threshold"},
    {"from_hz", "--loop-from-hz"},
    {"to_hz", "--loop-to-hz"},
    {"points", "--loop-points"},
    {"loop_frequencies_hz", "--loop-from-hz"},
    {"injection_V", "--injection-V"},
    {"amplitude_delays_s", "--amplitude-delays-s"},
};

int margins_command(const MarginsOptions& o) {
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  require_single_axis(sc, "eostab margins");  // docs/two-axis.md: which engines take two axes
  freq::MarginsRequest rq = o.rq;
  rq.controllers = o.controllers;
  rq.jobs = o.jobs;
  rq.loop_sweep = !o.no_loop;
  with_flags(kMarginsFlags, [&] {
    if (rq.loop_sweep) {
      const double nyq = freq::nyquist_hz(sc);
      rq.loop_frequencies_hz = freq::log_grid(o.loop_from_hz, o.loop_to_hz > 0.0 ? o.loop_to_hz : 0.9 * nyq,
                                              o.loop_points, nyq);
    }
    freq::validate(sc, rq);
  });
  io::check_estimate(freq::estimate(sc, rq), nullptr);  // the probe runs' steps, before any work
  if (!o.out.empty()) {
    preflight_output(o.out);
    if (!o.no_figures && rq.loop_sweep && !have_gnuplot())
      throw OutputError(o.out +
                        ": the loop figure needs gnuplot, which is not on the PATH (or --no-figures); "
                        "nothing was written");
  }
  std::unique_ptr<io::OutputTransaction> tx;  // locked and staged before the work, published at the end
  if (!o.out.empty()) tx = std::make_unique<io::OutputTransaction>(o.out);
  const std::vector<freq::ControllerMargins> rs = freq::margins(sc, rq);
  if (tx) {
    freq::write_margins_outputs(*tx, sc, rq, rs, !o.no_figures);
    tx->commit();
  }
  if (o.format == "json") {
    std::printf("%s\n", freq::margins_json(sc, rq, rs).dump(2).c_str());
  } else {
    std::printf("%s", freq::margins_table(sc, rq, rs).c_str());
    if (!o.out.empty())
      std::printf("\nwrote %s/margins.json, <controller>.loop.csv, bode_loop.{png,svg}\n", o.out.c_str());
  }
  std::fflush(stdout);
  for (const freq::ControllerMargins& m : rs)
    if (m.gain.status == freq::SearchStatus::kUnstableNominal) {
      print_error(m.controller + ": the loop is not stable as given (probe: " + freq::name(m.gain.verdict) + ")");
      return kExitDiverged;
    }
  return kExitOk;
}

}  // namespace

Command add_margins_command(CLI::App& root) {
  auto o = std::make_shared<MarginsOptions>();
  CLI::App* app = root.add_subcommand(
      "margins",
      "gain margin and delay at the limit cycle of every controller, bisected with the simulator, and the loop's "
      "GM/PM and PM/wc");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("-o,--out", o->out, "also write DIR/margins.json, <controller>.loop.csv and bode_loop.{png,svg}")
      ->type_name("DIR");
  app->add_option("--format", o->format, "table or json (margins.json on stdout)")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  app->add_option("--controller", o->controllers, "only this controller (repeatable; default all)")->type_name("NAME");
  app->add_option("--probe-step-rad", o->rq.probe.step_rad, "reference step of each probe run [rad]")
      ->capture_default_str();
  app->add_option("--probe-duration-s", o->rq.probe.duration_s,
                  "probe run length; its middle and last thirds are compared [s]")
      ->capture_default_str();
  app->add_option("--sustain-ratio", o->rq.probe.sustain_ratio,
                  "RMS(last third) >= this x RMS(middle third) means not decaying (limit cycle or growth)")
      ->capture_default_str();
  app->add_option("--floor-fraction", o->rq.probe.floor_fraction,
                  "an RMS below this fraction of the step counts as at rest (chattering, quantisation)")
      ->capture_default_str();
  app->add_option("--max-gain", o->rq.max_gain_factor, "largest factor on b tried")->capture_default_str();
  app->add_option("--gain-tolerance", o->rq.gain_tolerance, "bisect the gain factor to this relative width")
      ->capture_default_str();
  app->add_option("--max-delay-s", o->rq.max_delay_s, "largest added delay tried [s] (resolution: dt_s)")
      ->capture_default_str();
  app->add_flag("--no-loop", o->no_loop, "skip the broken-loop stepped sine (classical GM/PM)");
  app->add_option("--loop-from-hz", o->loop_from_hz, "broken-loop sweep: lowest frequency [Hz]")->capture_default_str();
  app->add_option("--loop-to-hz", o->loop_to_hz,
                  "broken-loop sweep: highest frequency [Hz] (default 0.45 x control rate)");
  app->add_option("--loop-points", o->loop_points, "broken-loop sweep: log-spaced points")->capture_default_str();
  app->add_option("--injection-V", o->rq.injection_V,
                  "amplitude injected at the plant input [V]; it must dominate a switching law's chattering")
      ->capture_default_str();
  app->add_option("--coherence-threshold", o->rq.coherence_threshold,
                  "a crossover's margin is given only where the loop's coherence is at least this")
      ->capture_default_str();
  app->add_option("--amplitude-delays-s", o->rq.amplitude_delays_s,
                  "also record the limit cycle's amplitude (the probe's RMS over its last third) at these added "
                  "delays [s] (comma-separated, each in [0, --max-delay-s], at most 64): a switching law has no "
                  "sharp delay boundary")
      ->delimiter(',')
      ->type_name("D1,D2,...");
  app->add_flag("--no-figures", o->no_figures, "skip bode_loop (no gnuplot needed)");
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "Gain margin: the factor on the true plant gain b at which a probe run (a small reference step) diverges\n"
      "or stops decaying (limit cycle), bisected. Delay at limit cycle: the added command delay (multiples of\n"
      "dt_s) at which it does (RMS above floor-fraction x step, 1e-5 rad). GM/PM and PM/wc: from L = -u_c/u_p\n"
      "measured by injecting a sine at the plant input, where the loop is linear enough. docs/freq.md.\n"
      "Examples:\n"
      "  eostab margins scenarios/freq-paper.toml\n"
      "  eostab margins scenarios/freq-paper.toml --controller pid --format json\n"
      "  eostab margins scenarios/freq-paper.toml --out results/margins --jobs 2\n"
      "Exit status: 0 ok, 2 bad input (nothing written), 3 a controller is not stable as given.");
  return {app, [o] { return margins_command(*o); }};
}


}  // namespace eostab::cli
