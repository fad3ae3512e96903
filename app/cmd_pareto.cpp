// eostab pareto SCENARIO --out DIR [--peak LIST] [--rms LIST] [--chattering LIST] [--joint P:R:T]...:
// bounded-effort fronts of the scenario's controllers (docs/pareto.md). A shell
// over eostab::pareto::pareto() and write_pareto_outputs().
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/number_list.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/pareto/report.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct ParetoCliOptions {
  std::string scenario;
  std::string out;
  std::string objective;
  std::optional<std::string> peak, rms, chattering;  ///< a given flag, even empty, selects its series
  std::vector<std::string> joint;                    ///< --joint PEAK:RMS:TV, repeatable
  std::vector<std::string> controllers;
  std::vector<std::string> params;
  std::optional<std::string> add_laws;  ///< --add-law LIST; default pareto::kDefaultAddedLaws
  std::uint64_t seed{pareto::ParetoOptions{}.seed};
  std::size_t evaluations{pareto::ParetoOptions{}.evaluations};
  unsigned starts{pareto::ParetoOptions{}.starts};
  unsigned jobs{0};
  std::vector<std::string> sets;
  bool no_figures{false};
};

int pareto_command(const ParetoCliOptions& o) {
  pareto::ParetoProblem pb;
  pb.scenario_text = io::read_input(o.scenario, io::kScenarioFile);  // the one door in
  require_single_axis(load_scenario_string(pb.scenario_text, o.scenario, o.sets), "eostab pareto");  // located errors first
  pb.scenario_source = o.scenario;
  pb.overrides = o.sets;
  pb.objective = o.objective;
  pb.controllers = o.controllers;
  if (!o.add_laws) {
    for (const char* t : pareto::kDefaultAddedLaws) pb.add_laws.emplace_back(t);
  } else if (*o.add_laws != "none") {
    std::size_t from = 0;
    while (from <= o.add_laws->size()) {
      const std::size_t comma = o.add_laws->find(',', from);
      std::string t = o.add_laws->substr(from, comma == std::string::npos ? std::string::npos : comma - from);
      t.erase(0, t.find_first_not_of(" \t"));
      t.erase(t.find_last_not_of(" \t") + 1);
      if (t.empty())
        throw pareto::ParetoError("--add-law \"" + *o.add_laws +
                                  "\": expected controller types separated by commas, e.g. adrc,pid, or none");
      pb.add_laws.push_back(t);
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
  }
  const std::optional<std::string>* lists[] = {&o.peak, &o.rms, &o.chattering};
  const bool any = o.peak || o.rms || o.chattering || !o.joint.empty();
  for (pareto::EffortKind k : pareto::kEffortKinds) {
    const std::optional<std::string>& text = *lists[static_cast<int>(k)];
    if (any && !text) continue;
    if (text && text->find_first_not_of(" \t") == std::string::npos)
      throw pareto::ParetoError(std::string(pareto::effort_flag(k)) +
                                ": expected a comma-separated list of bounds, e.g. 0.2,0.3; got an empty one");
    pb.bounds[k] = !text ? pareto::default_bounds(k)
                         : io::parse_number_list(pareto::effort_flag(k), *text, 1e-12, 1e12, 32);
  }
  if (!any) pb.joint = pareto::default_joint_bounds();
  for (const std::string& j : o.joint) pb.joint.push_back(pareto::parse_joint(j));
  for (const std::string& p : o.params) {
    const std::size_t eq = p.find('=');
    const std::size_t dot = p.find('.');
    if (dot == std::string::npos || eq == std::string::npos || dot > eq || dot == 0)
      throw pareto::ParetoError("--param " + p + ": expected CONTROLLER.KEY=LOW:HIGH[:log], e.g. smc.c=0.5:20:log");
    pb.parameters[p.substr(0, dot)].push_back(tune::parse_parameter(p.substr(dot + 1)));
  }
  pareto::ParetoOptions opt;
  opt.seed = o.seed;
  opt.evaluations = o.evaluations;
  opt.starts = o.starts;
  opt.jobs = o.jobs;
  pareto::validate(pb, opt);
  preflight_output(o.out);
  if (!o.no_figures && !have_gnuplot())
    throw OutputError("gnuplot not found (apt-get install gnuplot-nox); pass --no-figures to run without figures");
  std::fprintf(stderr, "eostab: pareto %s: up to %zu candidates (%zu per front point, limit %zu), seed %llu\n",
               o.scenario.c_str(), pareto::plan_evaluations(pb, opt), opt.evaluations, pareto::kMaxPlanEvaluations,
               static_cast<unsigned long long>(opt.seed));
  const pareto::ParetoResult r = pareto::pareto(pb, opt);
  pareto::write_pareto_outputs(pb, opt, r, o.out, !o.no_figures);
  io::write_stdout(pareto::pareto_markdown(r));
  std::fprintf(stderr, "eostab: wrote %s/pareto.json, pareto.csv, pareto.md, scenario.toml%s\n", o.out.c_str(),
               o.no_figures ? "" : ", figures/");
  return kExitOk;
}

}  // namespace

Command add_pareto_command(CLI::App& root) {
  auto o = std::make_shared<ParetoCliOptions>();
  CLI::App* app = root.add_subcommand(
      "pareto", "bounded-effort comparison: tune each controller for a time metric under series of effort bounds "
                "(peak |u|, RMS u, chattering, or all three together) and draw the fronts");
  app->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required()->type_name("FILE");
  app->add_option("-o,--out", o->out, "output directory: pareto.json, pareto.csv, pareto.md, figures/")
      ->required()
      ->type_name("DIR");
  app->add_option("--objective", o->objective,
                  "time metric to minimise (default settling_time_s for a step reference, else convergence_time_s)")
      ->type_name("EXPR");
  app->add_option("--peak", o->peak, "bounds on max_abs_u_V [V], default 0.2,0.3,0.4,0.6")->type_name("LIST");
  app->add_option("--rms", o->rms, "bounds on control_rms_V [V], default 0.06,0.08,0.12")->type_name("LIST");
  app->add_option("--chattering", o->chattering, "bounds on the chattering metric of docs/pareto.md [V/s]")
      ->type_name("LIST");
  app->add_option("--joint", o->joint,
                  "a bound on all three efforts at once, peak |u| [V], RMS u [V] and chattering [V/s] (repeatable); "
                  "default 0.3:0.08:1000, 0.4:0.12:1500, 0.6:0.12:3000")
      ->type_name("PEAK:RMS:TV")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--controller", o->controllers, "only this controller (repeatable; default every tunable one)")
      ->type_name("NAME")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--param", o->params, "a controller's tuned key and range, replacing its defaults (repeatable)")
      ->type_name("NAME.KEY=LOW:HIGH[:log]")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--add-law", o->add_laws,
                  "controller types added with their default parameters when the scenario has none of that type "
                  "(default adrc,pid; none: add nothing)")
      ->type_name("LIST");
  app->add_option("--evaluations", o->evaluations,
                  "candidates per front point, two searches of half each (default " +
                      std::to_string(pareto::ParetoOptions{}.evaluations) + ")")
      ->type_name("N");
  app->add_option("--starts", o->starts,
                  "tune starts per search (default " + std::to_string(pareto::ParetoOptions{}.starts) + ")")
      ->type_name("N");
  app->add_option("--seed", o->seed, "seed (default 1); same seed, same fronts")->type_name("N");
  add_jobs_option(*app, o->jobs);
  add_set_option(*app, o->sets);
  app->add_flag("--no-figures", o->no_figures, "skip the figures (no gnuplot needed)");
  app->footer(
      "With none of --peak/--rms/--chattering/--joint, all four series run with their defaults; with some, only "
      "those.\n"
      "The plan (controllers x bounds x evaluations) is refused above 50000 candidates before any work.\n"
      "Examples:\n"
      "  eostab pareto scenarios/step-disturbed.toml --out results/pareto\n"
      "  eostab pareto scenarios/sine-disturbed.toml --out /tmp/p --peak 0.2,0.3 --evaluations 20\n"
      "Exit status: 0 ok, 2 bad input (nothing written).");
  return {app, [o] { return pareto_command(*o); }};
}


}  // namespace eostab::cli
