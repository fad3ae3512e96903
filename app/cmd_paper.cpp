// eostab paper [--out DIR] [--scenarios DIR] [--set K=V]...: the paper's
// experiments (step, step-disturbed, sine-disturbed) from the shipped
// scenario files, with the figures and report.md (eostab::run_paper).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <algorithm>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/io/data_dir.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"

#include "eostab/paper/paper.hpp"

namespace eostab::cli {

namespace {

namespace fs = std::filesystem;

/// The scenarios of this eostab, found from the program's own location
/// (installed: <prefix>/share/eostab/scenarios; build tree: the source tree's).
std::string default_scenario_dir() {
  const fs::path data = data_dir_for_executable(current_executable());
  return data.empty() ? std::string() : (data / "scenarios").string();
}

struct PaperCliOptions {
  std::string scenarios{default_scenario_dir()};
  std::string out{"paper-results"};
  std::vector<std::string> sets;
  unsigned jobs{0};
  bool pareto{false};
  std::size_t pareto_evaluations{PaperOptions{}.pareto_evaluations};
};

/// The scenario folder must exist before anything is created; run_paper
/// validates paper.toml and every scenario it names (with the overrides)
/// before it writes anything.
void preflight_scenarios(const PaperCliOptions& o) {
  if (o.scenarios.empty())
    throw ScenarioError("--scenarios", 0, 0, "",
                        std::string("no scenario folder found next to this program (looked for ") + kDataDirLocator +
                            " and " + installed_data_dir_from_bin() + "/scenarios beside it): give --scenarios DIR");
  std::error_code ec;
  if (!fs::is_directory(o.scenarios, ec))
    throw ScenarioError(o.scenarios, 0, 0, "",
                        fs::exists(o.scenarios, ec) ? "expected a folder of scenario files (--scenarios), got a file"
                                                    : "scenario folder not found (--scenarios)");
}

int paper_command(const PaperCliOptions& o) {
  preflight_scenarios(o);
  preflight_output(o.out);
  PaperOptions po;
  po.scenario_dir = o.scenarios;
  po.out_dir = o.out;
  po.overrides = o.sets;
  po.jobs = o.jobs;
  po.pareto = o.pareto;
  po.pareto_evaluations = o.pareto_evaluations;
  if (o.pareto_evaluations < 4 || o.pareto_evaluations > 5000)
    throw ScenarioError("--pareto-evaluations", 0, 0, "",
                        "expected 4 to 5000 candidates per front point (got " + std::to_string(o.pareto_evaluations) + ")");
  // The paper runs several seconds: a bar when stderr is a terminal.
  auto bar = std::make_shared<ProgressBar>("eostab: paper", 2.0);
  po.progress = [bar](double fraction) { bar->update(fraction); };
  bar->update(0.0);
  const PaperSummary summary = run_paper(po);
  bar->finish();
  io::write_stdout(claims_text_table(summary) + "\npaper: " + std::to_string(summary.held) + " of " +
                   std::to_string(summary.claims) + " claims held; wrote " + o.out +
                   "/ (metrics.json, report.md, figures/, one folder per scenario)\n");
  if (summary.any_diverged) {
    int rc = kExitOk;
    for (const ScenarioRun& run : summary.runs) rc = std::max(rc, report_divergence(run));
    print_error("a simulation of the paper's experiments failed; see " + o.out + "/metrics.json");
    return rc;
  }
  return kExitOk;
}

}  // namespace

Command add_paper_command(CLI::App& root) {
  auto o = std::make_shared<PaperCliOptions>();
  CLI::App* app =
      root.add_subcommand("paper",
                          "reproduce the paper's experiments (step, step-disturbed, sine-disturbed): metrics, traces, "
                          "figures 2-6 and report.md");
  app->add_option("-o,--out", o->out, "output directory")->type_name("DIR")->capture_default_str();
  app->add_option("--scenarios", o->scenarios, "folder with paper.toml (the claims) and the scenario files it names")
      ->type_name("DIR")
      ->capture_default_str();
  add_set_option(*app, o->sets);
  add_jobs_option(*app, o->jobs);
  app->add_flag("--pareto", o->pareto,
                "add the bounded-effort fronts (eostab pareto on each scenario, its defaults) to report.md; takes "
                "minutes");
  app->add_option("--pareto-evaluations", o->pareto_evaluations,
                  "candidates per front point with --pareto (default " +
                      std::to_string(PaperOptions{}.pareto_evaluations) + ", as eostab pareto)")
      ->type_name("N");
  app->footer(
      "--set applies to every scenario of the paper.\n"
      "Examples:\n"
      "  eostab paper\n"
      "  eostab paper --out /tmp/paper --set controller.i-nftsmc.k=2.5\n"
      "Exit status: 0 ok, 2 bad input, output or limit (nothing written), 3 a simulation diverged,\n"
      "4 a run produced a non-finite value, 5 out of memory.");
  return {app, [o] { return paper_command(*o); }};
}


}  // namespace eostab::cli
