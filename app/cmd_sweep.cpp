// eostab sweep SWEEP.toml [--jobs N] [--out DIR] [--resume] [--shard I/N]:
// a grid or Monte Carlo sweep over a base scenario (docs/sweeps.md).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab::cli {

namespace {

struct SweepCliOptions {
  std::string file;
  std::string out;
  unsigned jobs{0};
  bool resume{false};
  std::string shard;
  bool no_figures{false};
  std::string engine{"scalar"};
};

// Which engine ran the runs, per controller, and why scalar where it was.
std::string sweep_engine_lines(const sweep::SweepOutcome& r) {
  std::string out;
  char line[640];
  for (const sweep::EngineUse& u : r.engines) {
    if (u.batch)
      std::snprintf(line, sizeof line, "engine: %s: batch (%s, W = %d, libmvec) for %llu runs\n", u.controller.c_str(),
                    batch_isa(), batch_lanes(), static_cast<unsigned long long>(u.runs));
    else
      std::snprintf(line, sizeof line, "engine: %s: scalar for %llu runs (the first: run %llu): %s\n",
                    u.controller.c_str(), static_cast<unsigned long long>(u.runs),
                    static_cast<unsigned long long>(u.first_run), u.reason.c_str());
    out += line;
  }
  return out;
}

int sweep_command(const SweepCliOptions& o) {
  const sweep::SweepSpec spec = sweep::load_sweep_file(o.file);
  sweep::SweepOptions so;
  so.jobs = o.jobs;
  so.out_dir = o.out;
  so.resume = o.resume;
  so.figures = !o.no_figures;
  if (!o.shard.empty()) so.shard = sweep::parse_shard(o.shard);
  if (!parse_engine(o.engine, so.engine)) bad_flag("--engine", engine_value_error(o.engine));
  if (!so.out_dir.empty()) preflight_output(so.out_dir);
  const sweep::SweepOutcome r = sweep::run_sweep(spec, so);
  const double n = static_cast<double>(r.computed);
  char line[512];
  std::snprintf(line, sizeof line,
                "sweep %s: runs %llu..%llu of %llu (%llu resumed, %llu computed in %.1f s, %.2f runs/s) -> %s\n",
                spec.name.c_str(), static_cast<unsigned long long>(r.begin), static_cast<unsigned long long>(r.end),
                static_cast<unsigned long long>(spec.runs), static_cast<unsigned long long>(r.resumed),
                static_cast<unsigned long long>(r.computed), r.seconds, r.seconds > 0 ? n / r.seconds : 0.0,
                r.out_dir.c_str());
  io::write_stdout(std::string(line) + sweep_engine_lines(r) + "summary: " + r.out_dir + "/summary.md\n");
  return kExitOk;
}

}  // namespace

Command add_sweep_command(CLI::App& root) {
  auto o = std::make_shared<SweepCliOptions>();
  CLI::App* app = root.add_subcommand(
      "sweep", "grid or Monte Carlo sweep of a scenario's parameters, on all cores, with summary and figures");
  app->add_option("SWEEP", o->file, "sweep file (TOML, see docs/sweeps.md)")->required()->type_name("FILE");
  app->add_option("--out", o->out, "output folder (default results/sweeps/NAME)")->type_name("DIR");
  add_jobs_option(*app, o->jobs);
  app->add_flag("--resume", o->resume, "continue an interrupted sweep in --out where it stopped");
  app->add_option("--shard", o->shard, "run only slice I of N (0 <= I < N); join slices with `eostab merge`")
      ->type_name("I/N");
  app->add_flag("--no-figures", o->no_figures, "skip the histograms and envelope plots");
  app->add_option("--engine", o->engine,
                  "scalar (default: the reference), batch or auto (W runs at a time in SIMD lanes where the batch "
                  "engine covers them, scalar elsewhere; docs/batch.md)")
      ->type_name("ENGINE");
  app->footer(
      "Writes DIR/results.jsonl (one line per run, streamed as runs finish), results.csv,\n"
      "summary.json, summary.md and figures/ (histograms, tracking-error envelope).\n"
      "Results do not depend on --jobs: run i's parameters and noise come from the sweep seed and i.\n"
      "Examples:\n"
      "  eostab sweep scenarios/robustness.toml\n"
      "  eostab sweep scenarios/robustness.toml --jobs 2 --out results/rob --resume\n"
      "  eostab sweep scenarios/robustness.toml --shard 3/8 --out shards/3   # then: eostab merge shards/*\n"
      "Exit status: 0 ok, 2 bad sweep file, scenario, output folder (locked by another eostab) or limit, 5 out of "
      "memory.");
  return {app, [o] { return sweep_command(*o); }};
}


}  // namespace eostab::cli
