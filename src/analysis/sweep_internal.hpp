// What the parts of the sweep implementation share (not a public header):
// src/analysis/sweep_load.cpp (the sweep file), sweep.cpp (sampling, the
// runner, resume), sweep_merge.cpp (shards), sweep_summary.cpp (statistics,
// summary, figures).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/analysis/sweep.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/io/limits.hpp"

namespace eostab::sweep::detail {

/// Shortest text that reads back to the same double (std::to_chars).
[[nodiscard]] std::string num17(double v);

/// FNV-1a, continuing from `h`.
[[nodiscard]] std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL);

/// The numeric metrics of a run record, in record order (what results.csv,
/// the statistics and `metrics = [...]` may name).
[[nodiscard]] const std::vector<std::string>& metric_names();

/// A manifest read back (sweep.json): the fields resume, merge and the summary use, type-checked.
struct Manifest {
  nlohmann::json json;
  std::string hash;
  std::uint64_t runs{0};
  std::uint64_t seed{0};
  std::uint64_t begin{0}, end{0};  ///< this shard's runs
  std::uint64_t shard_index{0}, shard_count{1};
};
/// Reads DIR/sweep.json through the input door; throws SweepError/ScenarioError.
[[nodiscard]] Manifest read_manifest(const std::string& dir);
/// Type-checks a manifest's JSON (`where` names it in messages).
[[nodiscard]] Manifest check_manifest(const nlohmann::json& j, const std::string& where);

/// What every record of a sweep must look like (src/analysis/sweep_record.cpp):
/// its seed, controllers and envelope length, and what recomputes its sampled
/// values (`sampling`: the mode, seed and [[vary]] distributions).
struct RecordShape {
  std::uint64_t seed{0};
  std::vector<std::string> controllers;
  std::size_t envelope_points{0};
  SweepSpec sampling;
};
[[nodiscard]] RecordShape record_shape(const SweepSpec& spec);
/// From a manifest (merge); `where` names it. Throws SweepError when it lacks
/// "sampling" (an older eostab's) or the sampling is malformed.
[[nodiscard]] RecordShape record_shape(const Manifest& manifest, const std::string& where);
/// The manifest's "sampling": each [[vary]] entry's distribution, resolved.
[[nodiscard]] nlohmann::json sampling_json(const SweepSpec& spec);
/// Checks one record as a fresh run `run` would have written it (its run
/// index and seed, the sampled values, exactly the controllers with every
/// metric a finite number in range or null, the envelope). Throws SweepError
/// "WHERE: what is wrong".
void check_record(const nlohmann::json& record, std::uint64_t run, const RecordShape& shape, const std::string& where);
/// The metrics a record may never hold negative (the schema's "minimum": 0).
[[nodiscard]] const std::vector<std::string>& record_nonnegative_metrics();

/// The complete, verified leading records of a journal (results.jsonl) for
/// runs begin, begin+1, ...: each line parses and passes check_record(). A
/// torn last line (no '\n') ends the scan; any other bad line throws
/// SweepError naming `path` and its line number.
struct JournalScan {
  std::uint64_t count{0};  ///< complete valid records
  std::uint64_t bytes{0};  ///< their length, newlines included
  bool torn_tail{false};   ///< a last line without '\n' was found (and is not counted)
};
[[nodiscard]] JournalScan scan_journal(const std::string& path, std::uint64_t begin, std::uint64_t end,
                                       const RecordShape& shape);

/// Upper bounds of one results.jsonl line and one results.csv row of `spec`.
[[nodiscard]] std::uint64_t record_bytes_bound(const SweepSpec& spec);
[[nodiscard]] std::uint64_t csv_row_bytes_bound(const SweepSpec& spec);

/// Memory and disk of summarizing `runs` records (results.csv, statistics,
/// envelope, figures) of `spec`-shaped records.
[[nodiscard]] io::Estimate summary_estimate(const SweepSpec& spec, std::uint64_t runs, bool figures);

/// A run record's head (run, seed, params); `sc` gets the sampled scenario,
/// or is empty when it is invalid (the record then holds its "error").
[[nodiscard]] nlohmann::json record_start(const SweepSpec& spec, std::uint64_t index, std::optional<Scenario>& sc);
/// One controller's metrics (from r.result, simulated) and envelope into ctrls and env.
void record_controller(const SweepSpec& spec, const Scenario& sc, const ControllerSpec& c, ControllerRun& r,
                       nlohmann::json& ctrls, nlohmann::json& env);
/// The record's controllers and envelope.
void record_finish(const SweepSpec& spec, const Scenario& sc, nlohmann::json& rec, nlohmann::json ctrls,
                   nlohmann::json env);
/// Adds `more` into `total` (same controller, engine and reason: one entry).
void merge_engine_uses(std::vector<EngineUse>& total, const std::vector<EngineUse>& more);

}  // namespace eostab::sweep::detail
