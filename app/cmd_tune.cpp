// eostab tune SCENARIO --out DIR --controller NAME --param KEY=LOW:HIGH ...
// --objective EXPR [--constraint "METRIC<=X"] [--robust SWEEP.toml]: choose a
// controller's parameters with NLopt (docs/tune.md). A shell over
// eostab::tune::tune() and eostab::tune::write_tune_outputs().
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/tune/report.hpp"
#include "eostab/tune/tune.hpp"

namespace eostab::cli {

namespace {

struct TuneCliOptions {
  std::string scenario;
  std::string out;
  std::string controller;
  std::vector<std::string> params;
  std::string objective;
  std::vector<std::string> constraints;
  std::string robust;
  std::uint64_t robust_runs{0};
  std::string statistic{"p95"};
  std::uint64_t seed{1};
  std::size_t evaluations{300};
  double time_limit_s{0};
  unsigned starts{4};
  std::string global{"isres"};
  std::string local{"cobyla"};
  double global_fraction{0.6};
  unsigned jobs{0};
  std::vector<std::string> sets;
  bool no_figures{false};
};

std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");

extern "C" void on_sigint(int /*signal*/) { g_cancel.store(true); }

/// The first Ctrl-C asks the search to stop and keep its best candidate
/// (SA_RESETHAND: a second one ends the process as usual).
class CancelOnSigint {
 public:
  CancelOnSigint() {
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    ::sigaction(SIGINT, &sa, &old_);
  }
  ~CancelOnSigint() { ::sigaction(SIGINT, &old_, nullptr); }
  CancelOnSigint(const CancelOnSigint&) = delete;
  CancelOnSigint& operator=(const CancelOnSigint&) = delete;

 private:
  struct sigaction old_ {};
};

std::string g4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

int tune_command(const TuneCliOptions& o) {
  // Everything about the input is checked before anything is created.
  tune::TuneProblem pb;
  pb.scenario_text = io::read_input(o.scenario, io::kScenarioFile);  // the one door in
  require_single_axis(load_scenario_string(pb.scenario_text, o.scenario, o.sets), "eostab tune");  // located errors first
  pb.scenario_source = o.scenario;
  pb.overrides = o.sets;
  pb.controller = o.controller;
  for (const std::string& p : o.params) pb.parameters.push_back(tune::parse_parameter(p));
  pb.objective = o.objective;
  pb.constraints = o.constraints;
  pb.statistic = tune::parse_statistic(o.statistic);

  tune::TuneOptions opt;
  opt.seed = o.seed;
  opt.evaluations = o.evaluations;
  opt.time_limit_s = o.time_limit_s;
  opt.jobs = o.jobs;
  opt.starts = o.starts;
  opt.global = tune::parse_global(o.global);
  opt.local = tune::parse_local(o.local);
  opt.global_fraction = o.global_fraction;
  // Memory and computing before the robust set is built (10^8 runs of overrides
  // would take 6 GB before the first simulation).
  std::optional<sweep::SweepSpec> spec;
  if (!o.robust.empty()) {
    spec = sweep::load_sweep_file(o.robust);
    if (o.robust_runs > spec->runs)  // robust_set() says so too; before the estimate, which assumes it
      throw tune::TuneError("--robust-runs: expected at most the sweep's " + std::to_string(spec->runs) +
                            " runs (got " + std::to_string(o.robust_runs) + ")");
  } else if (o.robust_runs != 0) {
    throw tune::TuneError("--robust-runs: needs --robust SWEEP.toml");
  }
  {
    const Scenario sc = load_scenario_string(pb.scenario_text, pb.scenario_source, pb.overrides);
    io::check_estimate(tune::estimate(sc, spec ? &*spec : nullptr, o.robust_runs, opt, o.constraints.size()), nullptr);
  }
  if (spec) pb.robust = tune::robust_set(*spec, o.robust_runs);
  tune::validate(pb, opt);
  preflight_output(o.out);
  if (!o.no_figures && !have_gnuplot())
    throw OutputError("gnuplot not found (apt-get install gnuplot-nox); pass --no-figures to tune without figures");

  const std::size_t runs = pb.robust ? pb.robust->runs.size() : 1;
  std::fprintf(stderr, "eostab: tune %s: %zu candidates x %zu run%s = up to %zu simulations, %u starts, seed %llu\n",
               o.scenario.c_str(), opt.evaluations, runs, runs == 1 ? "" : "s", opt.evaluations * runs, opt.starts,
               static_cast<unsigned long long>(opt.seed));

  // Progress: a bar with the best value so far, on a terminal only. Its
  // expectation comes from one timed simulation of the controller.
  double expected_s = 0;
  if (progress_allowed()) {
    const Scenario sc = load_scenario_string(pb.scenario_text, pb.scenario_source, pb.overrides);
    const ControllerSpec* c = &sc.controllers.front();
    for (const ControllerSpec& k : sc.controllers)
      if (k.name == pb.controller) c = &k;
    const auto t0 = std::chrono::steady_clock::now();
    (void)simulate(sc, *c);
    const double per_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const double threads = static_cast<double>(std::min(opt.jobs == 0 ? hw : opt.jobs, opt.starts));
    expected_s = per_run * static_cast<double>(opt.evaluations * runs) / threads;
  }
  ProgressBar bar("eostab tune", expected_s);
  if (bar.enabled()) {
    opt.progress = [&bar, budget = opt.evaluations](const tune::Progress& p) {
      const std::string note = p.best_objective   ? "best " + g4(*p.best_objective)
                               : p.best_violation ? "none feasible yet (violation " + g4(*p.best_violation) + ")"
                                                  : "nothing scored yet";
      bar.update(static_cast<double>(p.evaluations) / static_cast<double>(budget), note);
    };
  }
  g_cancel = false;
  opt.cancel = &g_cancel;
  tune::TuneResult r;
  {
    const CancelOnSigint sigint;
    r = tune::tune(pb, opt);
  }
  bar.finish();
  if (r.status != tune::Status::kFeasible) {
    print_error(tune::failure_message(pb, opt, r));
    return kExitBadInput;
  }
  tune::write_tune_outputs(pb, opt, r, o.out, !o.no_figures);
  std::printf("%s", tune::summary_text(pb, opt, r).c_str());
  namespace fs = std::filesystem;
  const fs::path d(o.out);
  std::printf("wrote %s, %s, %s, %s, %s%s\n", (d / "tuned.toml").string().c_str(),
              (d / "tune.json").string().c_str(), (d / "tuned_params.h").string().c_str(),
              (d / "original.csv").string().c_str(), (d / "tuned.csv").string().c_str(),
              o.no_figures ? "" : (", " + (d / "figures").string() + "/").c_str());
  std::fflush(stdout);
  if (r.stop == tune::Stop::kCancelled) return 130;
  return kExitOk;
}

}  // namespace

Command add_tune_command(CLI::App& root) {
  auto o = std::make_shared<TuneCliOptions>();
  CLI::App* app = root.add_subcommand(
      "tune", "choose a controller's parameters for an objective under constraints (NLopt), optionally robustly");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("-o,--out", o->out, "output directory (created; files of the same name are replaced)")
      ->required()
      ->type_name("DIR");
  app->add_option("--controller", o->controller, "the controller to tune, by name (optional with one controller)")
      ->type_name("NAME");
  app->add_option("--param", o->params,
                  "a key of that controller and its range, repeatable: F=0:10, k=0.1:10:log (log scale for gains), "
                  "or the key alone for its default range (`eostab list --format json`, \"tune\"); integer and "
                  "odd-integer keys are rounded to admissible values")
      ->type_name("KEY=LOW:HIGH[:log]")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--objective", o->objective,
                  "expression to minimise over the metric keys of metrics.json: settling_time_s, "
                  "settling_time_s + 0.5*max_abs_u_V, max(iae_rad_s, 0.1); + - * / ( ) min max abs sqrt")
      ->required()
      ->type_name("EXPR");
  app->add_option("--constraint", o->constraints, "EXPR<=X or EXPR>=X, repeatable: \"overshoot_pct<=0.5\"")
      ->type_name("EXPR<=X")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--robust", o->robust,
                  "score each candidate over the runs of this sweep file (its sampled values and seeds)")
      ->type_name("SWEEP.toml");
  app->add_option("--robust-runs", o->robust_runs, "use the first N runs of the sweep (0 = all)")->type_name("N");
  app->add_option("--robust-statistic", o->statistic,
                  "what a robust candidate is scored by: p95 (default), worst or mean (\">=\" constraints: p5, min)")
      ->type_name("p95|worst|mean");
  app->add_option("--seed", o->seed, "seed of the search (default 1); same seed, same result")->type_name("N");
  app->add_option("--evaluations", o->evaluations, "budget of candidates (default 300)")->type_name("N");
  app->add_option("--time-limit", o->time_limit_s, "stop after S seconds and keep the best so far (0 = none)")
      ->type_name("S");
  app->add_option("--starts", o->starts, "independent starts sharing the budget (default 4); run in parallel")
      ->type_name("N");
  app->add_option("--global", o->global, "global stage: isres (default), crs2 (penalty) or none")
      ->type_name("METHOD");
  app->add_option("--local", o->local, "local stage: cobyla (default), bobyqa (penalty) or none")
      ->type_name("METHOD");
  app->add_option("--global-fraction", o->global_fraction, "share of each start's budget for the global stage (0.6)")
      ->type_name("X");
  add_jobs_option(*app, o->jobs);
  app->get_option("--jobs")->description(
      "run the starts on up to N threads (0 = one per core); the result does not depend on N");
  add_set_option(*app, o->sets);
  app->add_flag("--no-figures", o->no_figures, "skip the figures (no gnuplot needed)");
  app->footer(
      "Writes DIR/tuned.toml (the scenario with the tuned values, runnable as is), DIR/tune.json (best values,\n"
      "objective, constraints, comparison with the original parameters, history), DIR/tuned_params.h (the C\n"
      "API's eostab_ctrl_params), DIR/original.csv, DIR/tuned.csv and DIR/figures/ (convergence, overlays).\n"
      "The result does not depend on --jobs. docs/tune.md explains the method and the objective grammar.\n"
      "Example:\n"
      "  eostab tune scenarios/step-disturbed.toml --out results/tune --controller i-nftsmc --param F=0:10 \\\n"
      "      --param k=0.1:10:log --objective settling_time_s --constraint \"max_abs_u_V<=0.4\" \\\n"
      "      --constraint \"overshoot_pct<=0.5\"\n"
      "Exit status: 0 ok, 2 bad input or no candidate meets the constraints (nothing written),\n"
      "130 interrupted by Ctrl-C (the best candidate so far is written).");
  return {app, [o] { return tune_command(*o); }};
}


}  // namespace eostab::cli
