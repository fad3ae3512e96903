// eostab freq SCENARIO --out DIR: the stepped-sine frequency response of every
// controller on the scenario's real loop (eostab/freq/stepped_sine.hpp); writes
// DIR/<controller>[.a<amplitude>].frf.csv, DIR/frf.json and a Bode figure.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/freq/report.hpp"
#include "eostab/freq/stepped_sine.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct FreqOptions {
  std::string scenario;
  std::string out;
  std::string input{"reference"};
  std::string output{"angle"};
  double from_hz{0.1};
  double to_hz{50.0};
  int points{30};
  std::vector<double> frequencies;
  std::vector<double> amplitudes{0.01};
  std::vector<double> isolation{1.0, 5.0, 10.0, 20.0};
  std::vector<std::string> controllers;
  freq::SweepSettings settings;
  bool table{false};
  bool no_figures{false};
  std::vector<std::string> sets;
  unsigned jobs{0};
};

// The request's fields and the flags that set them (the library validates).
constexpr std::initializer_list<FlagOf> kFreqFlags{
    {"frequencies_hz", "--frequencies-hz"},
    {"from_hz", "--from-hz"},
    {"to_hz", "--to-hz"},
    {"points", "--points"},
    {"amplitudes", "--amplitude"},
    {"isolation_hz", "--isolation-hz"},
    {"controllers", "--controller"},
    {"output", "--output"},
    {"settings.settle_min_s", "--settle-min-s"},
    {"settings.settle_periods", "--settle-periods"},
    {"settings.measure_periods", "--measure-periods"},
    {"settings.measure_min_s", "--measure-min-s"},
    {"settings.settle_tolerance", "--settle-tolerance"},
    {"settings.max_settle_doublings", "--max-settle-doublings"},
    {"settings.harmonics", "--harmonics"},
};

int freq_command(const FreqOptions& o) {
  const Scenario sc = load_scenario_file(o.scenario, o.sets);
  require_single_axis(sc, "eostab freq");  // docs/two-axis.md: which engines take two axes
  freq::SteppedSineRequest rq;
  const auto in = freq::parse_input(o.input);
  const auto out = freq::parse_output(o.output);
  if (!in) bad_flag("--input", "expected reference, base-rate, disturbance or plant-input (got \"" + o.input + "\")");
  if (!out) bad_flag("--output", "expected angle, error, rate, command or loop (got \"" + o.output + "\")");
  rq.input = *in;
  rq.output = *out;
  rq.amplitudes = o.amplitudes;
  if (rq.input == freq::Input::kBaseRate) rq.isolation_hz = o.isolation;
  rq.controllers = o.controllers;
  rq.settings = o.settings;
  rq.jobs = o.jobs;
  const double nyq = freq::nyquist_hz(sc);
  with_flags(kFreqFlags, [&] {
    rq.frequencies_hz = !o.frequencies.empty() ? o.frequencies : freq::log_grid(o.from_hz, o.to_hz, o.points, nyq);
    freq::validate(sc, rq);
  });
  {  // the computing of every point at its longest, before any work
    io::Estimate e;
    e.steps = freq::simulated_steps(sc, rq);
    e.steps_what = std::to_string(rq.frequencies_hz.size()) + " frequencies x " + std::to_string(rq.amplitudes.size()) +
                   " amplitudes x the controllers, each point at its longest";
    e.steps_remedy = "fewer --points, a higher --from-hz, fewer settling or measured periods";
    io::check_estimate(e, nullptr);
  }
  preflight_output(o.out);
  if (!o.no_figures && !have_gnuplot())
    throw OutputError(o.out +
                      ": the Bode figure needs gnuplot, which is not on the PATH (apt-get install gnuplot-nox, "
                      "or --no-figures); nothing was written");
  // The folder is locked and a staging folder made before the work; nothing
  // reaches o.out before commit() (eostab/io/transaction.hpp).
  io::OutputTransaction tx(o.out);
  const std::vector<freq::FrequencyResponse> rs = freq::stepped_sine(sc, rq);
  freq::write_frf_outputs(tx, sc, rq, rs, !o.no_figures);
  tx.commit();
  const bool several = rq.amplitudes.size() > 1;
  int diverged = 0;
  std::printf("%s -> %s: %zu frequencies %s-%s Hz, control rate %s Hz\n", freq::name(rq.input), freq::name(rq.output),
              rq.frequencies_hz.size(), general(rq.frequencies_hz.front(), 4).c_str(),
              general(rq.frequencies_hz.back(), 4).c_str(), general(2.0 * nyq, 6).c_str());
  for (const freq::FrequencyResponse& r : rs) {
    const freq::DerivedFigures d = freq::derive_figures(r, rq.input, rq.output);
    std::string line = r.controller + (several ? " A=" + general(r.amplitude, 4) : "") + ":";
    int bad = 0, unsettled = 0;
    for (const freq::FrequencyPoint& p : r.points) {
      bad += p.status == freq::PointStatus::kDiverged;
      unsettled += p.status == freq::PointStatus::kUnsettled;
    }
    diverged += bad;
    if (d.bandwidth_hz) line += " bandwidth (-3 dB) " + general(*d.bandwidth_hz, 4) + " Hz,";
    else if (rq.input == freq::Input::kReference && rq.output == freq::Output::kAngle)
      line += " bandwidth beyond the sweep,";
    if (d.peak_sensitivity)
      line += " peak |S| " + general(*d.peak_sensitivity, 4) + " (" + general(*d.peak_sensitivity_db, 4) + " dB) at " +
              general(*d.peak_sensitivity_hz, 4) + " Hz,";
    else if (d.peak_gain_db)
      line += " peak gain " + general(*d.peak_gain_db, 4) + " dB at " + general(*d.peak_gain_hz, 4) + " Hz,";
    for (const auto& iso : d.isolation)
      line += " isolation@" + general(iso.frequency_hz, 4) + "Hz " +
              (iso.isolation_db ? general(*iso.isolation_db, 4) + " dB" : std::string("-")) + ",";
    if (bad > 0) line += " " + std::to_string(bad) + " DIVERGED points (nan rows),";
    if (unsettled > 0) line += " " + std::to_string(unsettled) + " unsettled,";
    line.pop_back();
    std::printf(
        "%s -> %s\n", line.c_str(),
        (std::filesystem::path(o.out) / freq::frf_file_name(r.controller, r.amplitude, several)).string().c_str());
    if (o.table) {
      std::printf("  %12s  %10s  %10s  %9s  %9s  %s\n", "f [Hz]", "gain [dB]", "phase [deg]", "coherence", "THD",
                  "status");
      for (const freq::FrequencyPoint& p : r.points)
        std::printf("  %12.6g  %10.4f  %10.3f  %9.5f  %9.3g  %s\n", p.frequency_hz, p.gain_db, p.phase_deg, p.coherence,
                    p.thd, freq::name(p.status));
    }
    for (const freq::FrequencyPoint& p : r.points)
      if (p.status == freq::PointStatus::kDiverged)
        print_error(r.controller + " at " + general(p.frequency_hz, 6) + " Hz: " + p.message);
  }
  std::printf(
      "wrote %s/frf.json%s\n", o.out.c_str(),
      o.no_figures
          ? ""
          : (", " + o.out + "/bode_" + freq::name(rq.input) + "_" + freq::name(rq.output) + ".{png,svg}").c_str());
  std::fflush(stdout);
  return diverged > 0 ? kExitDiverged : kExitOk;
}

}  // namespace

Command add_freq_command(CLI::App& root) {
  auto o = std::make_shared<FreqOptions>();
  CLI::App* app = root.add_subcommand(
      "freq", "stepped-sine frequency response (Bode) of every controller on the scenario's real loop");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("-o,--out", o->out, "output directory")->required()->type_name("DIR");
  app->add_option("--input", o->input,
                  "what is excited: reference [rad], base-rate [rad/s, through the bearing friction], disturbance "
                  "[rad/s^2 added to x2'], plant-input [V added to the command at the plant input]")
      ->capture_default_str();
  app->add_option(
         "--output", o->output,
         "what is measured: angle (theta), error (theta - theta_d), rate (omega), command (the controller's u), "
         "loop (-u_c, with --input plant-input: L = -u_c/u_p)")
      ->capture_default_str();
  app->add_option("--from-hz", o->from_hz, "lowest frequency [Hz]")->capture_default_str();
  app->add_option("--to-hz", o->to_hz, "highest frequency [Hz], below half the control rate")->capture_default_str();
  app->add_option("--points", o->points, "log-spaced frequencies from --from-hz to --to-hz")->capture_default_str();
  app->add_option("--frequencies-hz", o->frequencies, "explicit increasing frequencies instead (comma-separated)")
      ->delimiter(',')
      ->type_name("F1,F2,...");
  app->add_option("--amplitude", o->amplitudes,
                  "input amplitude in the input's unit; several (comma-separated) give one response each, since a "
                  "nonlinear loop's response depends on amplitude")
      ->delimiter(',')
      ->type_name("A[,A2,...]")
      ->capture_default_str();
  app->add_option("--isolation-hz", o->isolation,
                  "base-rate input: frequencies where frf.json gives the isolation ratio, measured exactly")
      ->delimiter(',')
      ->type_name("F1,F2,...")
      ->capture_default_str();
  app->add_option("--controller", o->controllers, "only this controller (repeatable; default all)")->type_name("NAME");
  app->add_option("--settle-min-s", o->settings.settle_min_s,
                  "settling time before measuring: at least this long [s] ...")
      ->capture_default_str();
  app->add_option("--settle-periods", o->settings.settle_periods, "... and at least this many periods")
      ->capture_default_str();
  app->add_option("--measure-periods", o->settings.measure_periods,
                  "measured periods, at least (rounded up to even) ...")
      ->capture_default_str();
  app->add_option("--measure-min-s", o->settings.measure_min_s, "... covering at least this long [s]")
      ->capture_default_str();
  app->add_option("--settle-tolerance", o->settings.settle_tolerance,
                  "settled when the estimates of the window's two halves differ by less than this (relative) ...")
      ->capture_default_str();
  app->add_option("--max-settle-doublings", o->settings.max_settle_doublings,
                  "... else the settling time is doubled and the point re-run, up to this often")
      ->capture_default_str();
  app->add_option("--harmonics", o->settings.harmonics, "THD over harmonics 2..N (below the Nyquist rate)")
      ->capture_default_str();
  app->add_flag("--keep-scenario-inputs", o->settings.keep_scenario_inputs,
                "keep the scenario's disturbances and base motion (and, for non-reference inputs, its reference) "
                "alongside the sine; by default they are removed");
  app->add_flag("--table", o->table, "print every point (frequency, gain, phase, coherence, THD, status)");
  app->add_flag("--no-figures", o->no_figures, "skip the Bode figure (no gnuplot needed)");
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "Each frequency is one simulation of the scenario with its friction, sensors, delay and amplifier,\n"
      "the input replaced by a sine; after settling, the first harmonics of input and output over a whole\n"
      "number of periods (on the control ticks) give gain, phase (unwrapped), coherence (first-harmonic\n"
      "share of the output's AC power) and THD. CSV header: frequency_hz,gain_db,phase_deg,coherence,thd;\n"
      "a diverged point is a row of nan (frf.json says why) and the sweep goes on. docs/freq.md.\n"
      "Examples:\n"
      "  eostab freq scenarios/freq-paper.toml --out results/bode\n"
      "  eostab freq scenarios/freq-paper.toml --input reference --output error --out results/sens\n"
      "  eostab freq scenarios/freq-paper.toml --input base-rate --output rate --out results/iso\n"
      "  eostab freq scenarios/freq-paper.toml --controller i-nftsmc --output command --amplitude 1e-3,1e-2,1e-1 --out "
      "r\n"
      "Exit status: 0 ok, 2 bad input (nothing written), 3 some points diverged (marked rows written).");
  return {app, [o] { return freq_command(*o); }};
}


}  // namespace eostab::cli
