// eostab theory SCENARIO [--out DIR] [--format table|json] [--errors LIST]:
// the paper's finite-time claims checked (docs/theory.md). A shell over
// eostab::theory::analyse() and its reports.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/number_list.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/theory/theory.hpp"

namespace eostab::cli {

namespace {

struct TheoryCliOptions {
  std::string scenario;
  std::string out;
  std::string format{"table"};
  std::string errors{"-2,-1,-0.5,-0.2,-0.05,0.05,0.2,0.5,1,2"};
  double max_duration_s{120};
  std::vector<std::string> sets;
  unsigned jobs{0};
};

int theory_command(const TheoryCliOptions& o) {
  if (o.format != "table" && o.format != "json")
    throw theory::TheoryError("--format: expected table or json (got \"" + o.format + "\")");
  const std::string text = io::read_input(o.scenario, io::kScenarioFile);  // the one door in
  require_single_axis(load_scenario_string(text, o.scenario, o.sets), "eostab theory"); // located errors first
  theory::TheoryOptions opt;
  opt.grid_errors_rad = io::parse_number_list("--errors", o.errors, -100.0, 100.0, 64);
  opt.overrides = o.sets;
  opt.max_duration_s = o.max_duration_s;
  opt.jobs = o.jobs;
  if (!(opt.max_duration_s > 0) || opt.max_duration_s > 3600)
    throw theory::TheoryError("--max-duration: expected 0 < S <= 3600 (got " + std::to_string(o.max_duration_s) + ")");
  {  // Before any run: every grid error of every controller, up to --max-duration each.
    const Scenario sc = load_scenario_string(text, o.scenario, o.sets);
    const std::uint64_t per_run = static_cast<std::uint64_t>(std::ceil(opt.max_duration_s / sc.simulation.dt_s));
    io::Estimate e;
    e.steps = io::sat_mul(io::sat_mul(std::max<std::size_t>(opt.grid_errors_rad.size(), 1), sc.controllers.size()),
                          per_run);
    e.steps_what = std::to_string(opt.grid_errors_rad.size()) + " initial errors x " +
                   std::to_string(sc.controllers.size()) + " controllers x up to " + io::count_text(per_run) + " steps";
    e.steps_remedy = "fewer --errors or a shorter --max-duration";
    io::check_estimate(e, nullptr);
  }
  if (!o.out.empty()) preflight_output(o.out);
  const theory::TheoryResult r = theory::analyse(text, o.scenario, opt);
  if (!o.out.empty()) {
    io::OutputTransaction tx(o.out);
    tx.write_file("theory.json", theory::theory_json(r).dump(2) + "\n");
    tx.write_file("theory.md", theory::theory_markdown(r, 1));
    tx.commit();
  }
  io::write_stdout(o.format == "json" ? theory::theory_json(r).dump(2) + "\n" : theory::theory_table(r));
  if (!o.out.empty()) std::fprintf(stderr, "eostab: wrote %s/theory.json and %s/theory.md\n", o.out.c_str(), o.out.c_str());
  return kExitOk;
}

}  // namespace

Command add_theory_command(CLI::App& root) {
  auto o = std::make_shared<TheoryCliOptions>();
  CLI::App* app = root.add_subcommand(
      "theory", "check the paper's finite-time claims: reaching bound with the dropped factor kept, sliding phase, "
                "the proof's conditions, against the simulator");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("-o,--out", o->out, "also write DIR/theory.json and DIR/theory.md")->type_name("DIR");
  app->add_option("--format", o->format, "what to print: table (default) or json")->type_name("table|json");
  app->add_option("--errors", o->errors, "grid of initial errors e(0) [rad], from rest relative to the reference")
      ->type_name("LIST")
      ->capture_default_str();
  app->add_option("--max-duration", o->max_duration_s, "longest simulated time of a grid run [s] (default 120)")
      ->type_name("S");
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->footer(
      "Only the i-nftsmc and nftsmc-fixed controllers are checked (surface 7, law 9). docs/theory.md derives the\n"
      "bounds. Examples:\n"
      "  eostab theory scenarios/step.toml\n"
      "  eostab theory scenarios/step-disturbed.toml --out results/theory --errors -1,-0.5,0.5,1\n"
      "Exit status: 0 ok, 2 bad input (nothing written).");
  return {app, [o] { return theory_command(*o); }};
}


}  // namespace eostab::cli
