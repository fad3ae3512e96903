// eostab: parameter sweeps (grid or Monte Carlo) over a base scenario.
//
// A sweep file names a base scenario, fixed `set` overrides and the varied
// keys (docs/sweeps.md). Run i gets the seed derive_seed(sweep seed, i): its
// sampled parameters and its scenario `seed` (gyro noise, random base motion)
// come from that seed alone, so run i is the same whatever --jobs, --shard or
// --resume do. Results are streamed to OUT/results.jsonl in run order as runs
// finish (a small reorder window keeps memory flat), then summarized.
//
// Outputs (docs/sweeps.md, "Outputs and what survives a failure"): the output
// folder is locked for the whole sweep (io::OutputLock); sweep.json and
// results.jsonl are the journal, written in place so that a killed sweep can
// --resume; everything derived from the journal (results.csv, summary.json,
// summary.md, figures/) is one io::OutputTransaction, published together.
#pragma once

#include "eostab/io/error.hpp"
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/io/transaction.hpp"
#include "eostab/sim/batch.hpp"

namespace eostab::sweep {

/// A bad sweep file, a shard mismatch or an incomplete merge (exit status 2).
class SweepError : public InputError {
 public:
  using InputError::InputError;
};

enum class Mode : int { kGrid = 0, kMonteCarlo = 1 };
enum class Distribution : int { kValues = 0, kUniform = 1, kNormal = 2 };

/// One varied key, resolved to absolute numbers at load.
struct Variation {
  std::string key;  ///< a scenario key as `--set` spells it
  Distribution distribution{Distribution::kValues};
  std::vector<std::string> values;  ///< kValues: TOML text of each value
  double base{0};                   ///< value in the base scenario (for relative specs)
  double min{0}, max{0};            ///< kUniform bounds; kNormal truncation when bounded
  bool bounded{false};              ///< kNormal: whether min/max apply
  double mean{0}, std{0};           ///< kNormal
};

struct SweepSpec {
  std::string name;
  std::string source;         ///< sweep file path
  std::string scenario_path;  ///< resolved path of the base scenario
  std::string scenario_text;
  std::vector<std::string> fixed;  ///< `set`: overrides applied to every run
  Mode mode{Mode::kMonteCarlo};
  std::uint64_t runs{0};  ///< Monte Carlo: as given; grid: product of the value counts
  std::uint64_t seed{0};
  std::vector<Variation> vary;
  std::size_t envelope_points{200};      ///< samples of e(t) kept per run and controller, 0 = none
  std::vector<std::string> metrics;      ///< metrics to plot (histograms); empty = every numeric metric
  std::vector<std::string> controllers;  ///< controller names of the base scenario
  double transient_s{0};                 ///< the base scenario's [metrics] transient_s (steady-state envelope plot)
  std::string hash;  ///< FNV-1a of the sweep file, the scenario and every file a run reads (resume/merge check)
  std::vector<std::string> input_files;  ///< the other files the runs read (base-rate CSVs), in the hash
  std::uint64_t max_trace_samples{0};    ///< the longest trace of the probed runs (memory estimate)
};

/// Loads and checks a sweep file (every varied key is tried against the
/// scenario's key table). Throws SweepError / ScenarioError.
[[nodiscard]] SweepSpec load_sweep_file(const std::string& path);
[[nodiscard]] SweepSpec load_sweep_string(const std::string& text, const std::string& source);

/// Seed of run `index`: derive_seed(sweep seed, index) truncated to 53 bits
/// (so that it is exact in JSON and TOML).
[[nodiscard]] std::uint64_t run_seed(const SweepSpec& spec, std::uint64_t index) noexcept;
[[nodiscard]] std::uint64_t run_seed(std::uint64_t sweep_seed, std::uint64_t index) noexcept;

/// The sampled values of run `index` as (key, TOML text) pairs.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> sample_run(const SweepSpec& spec, std::uint64_t index);

/// How many of a sweep's (run, controller) simulations one engine ran, and why
/// (scalar: "--engine scalar", or the batch engine's reason).
struct EngineUse {
  std::string controller;
  bool batch{false};
  std::string reason;
  std::uint64_t runs{0};
  std::uint64_t first_run{0};  ///< the lowest run index counted here
};

/// Simulates run `index` (every controller) and returns its JSON record:
/// {"run", "seed", "params", "controllers": {name: metrics}, "envelope": {name: [e]}}
/// or, when the sampled scenario is invalid, {"run", "seed", "params", "error"}.
[[nodiscard]] nlohmann::json run_record(const SweepSpec& spec, std::uint64_t index);
/// The records of runs begin .. begin + count - 1 (count <= batch_lanes() for
/// the batch engine to fill its lanes), each as run_record() writes it, the
/// simulations run by `engine`; `uses` gets one entry per (run, controller).
[[nodiscard]] std::vector<nlohmann::json> run_records(const SweepSpec& spec, std::uint64_t begin, std::uint64_t count,
                                                      Engine engine, BatchMath math, std::vector<EngineUse>& uses);

struct Shard {
  std::uint64_t index{0};  ///< 0-based
  std::uint64_t count{1};
};
/// Parses "I/N" (0 <= I < N); throws SweepError.
[[nodiscard]] Shard parse_shard(const std::string& text);
/// Runs [begin, end) of shard `s`: contiguous blocks, so shards concatenate in order.
[[nodiscard]] std::pair<std::uint64_t, std::uint64_t> shard_range(std::uint64_t runs, Shard s) noexcept;

struct SweepOptions {
  unsigned jobs{0};     ///< 0 = hardware threads
  std::string out_dir;  ///< "" = results/sweeps/<name>
  bool resume{false};
  Shard shard{};
  bool progress{true};  ///< progress bar on stderr (only when it is a terminal)
  bool figures{true};   ///< histograms and envelope plots (needs gnuplot)
  /// Called on the calling thread after each record is written, in run order,
  /// with the run index and its JSON line (no newline). Returning false (or
  /// throwing) stops the sweep like keep_going does.
  std::function<bool(std::uint64_t, std::string_view)> on_record;
  /// Polled on the calling thread about every 250 ms. Returning false stops the
  /// sweep: nothing more is written (runs in flight finish and are dropped),
  /// and run_sweep returns with `stopped` set and no summary; results.jsonl
  /// holds the complete leading runs, a valid folder for --resume. An
  /// exception it throws is rethrown after the same orderly stop.
  std::function<bool()> keep_going;
  /// Which engine simulates the runs (docs/batch.md): scalar (the reference),
  /// or batch/auto: batch_lanes() consecutive runs at a time in the batch
  /// engine, each controller where it covers it, the scalar engine elsewhere.
  /// results.jsonl has the same fields either way.
  Engine engine{Engine::kScalar};
  BatchMath math{BatchMath::kVector};
};


struct SweepOutcome {
  std::string out_dir;
  std::uint64_t begin{0}, end{0};  ///< this shard's runs
  std::uint64_t resumed{0};        ///< runs found complete on disk
  std::uint64_t computed{0};       ///< runs computed now
  double seconds{0};               ///< wall time of the run phase
  bool stopped{false};             ///< on_record or keep_going stopped it (no summary written)
  std::vector<EngineUse> engines;  ///< the runs computed now, by controller, engine and reason
};

/// Runs (the shard of) the sweep and writes OUT/sweep.json, OUT/results.jsonl,
/// OUT/results.csv, OUT/summary.json, OUT/summary.md and OUT/figures/.
SweepOutcome run_sweep(const SweepSpec& spec, const SweepOptions& options);

/// Joins shard folders into `out_dir` (checks they are the same sweep, complete
/// and cover every run once, and every record's run index and seed), then
/// writes the summary and figures; all of it as one transaction.
void merge(const std::vector<std::string>& dirs, const std::string& out_dir, bool figures = true);

// ---- statistics -------------------------------------------------------------

/// Percentile p in [0, 100] of ascending `sorted` by linear interpolation
/// between closest ranks (NumPy's default, Hyndman-Fan type 7):
/// h = (n - 1) p/100, x[⌊h⌋] + (h - ⌊h⌋)(x[⌊h⌋+1] - x[⌊h⌋]). NaN when empty.
[[nodiscard]] double percentile(const std::vector<double>& sorted, double p) noexcept;

struct Stat {
  std::size_t n{0};
  double mean{0}, std{0};  ///< std: sample standard deviation (n - 1)
  double p5{0}, p50{0}, p95{0};
  double min{0}, worst{0};  ///< worst = largest value (every metric is "lower is better")
  std::uint64_t worst_run{0};
};
/// Statistics of (value, run) pairs; the order of the input does not matter.
[[nodiscard]] Stat statistics(std::vector<std::pair<double, std::uint64_t>> values);

/// The manifest OUT/sweep.json of a sweep shard: what resume and merge check.
[[nodiscard]] nlohmann::json manifest(const SweepSpec& spec, Shard shard);

/// Reads the journal `results_jsonl` (the runs of `manifest`) and adds
/// results.csv, summary.json, summary.md and (when `figures`) figures/ to the
/// transaction (not committed). Returns the summary.
nlohmann::json summarize(const nlohmann::json& manifest, const std::string& results_jsonl, io::OutputTransaction& out,
                         bool figures);
/// The same for OUT/results.jsonl, published into OUT.
nlohmann::json summarize(const nlohmann::json& manifest, const std::string& out_dir, bool figures);

}  // namespace eostab::sweep
