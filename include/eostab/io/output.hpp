// eostab: the outputs of a run (metrics.json, one trace CSV per controller),
// written through an io::OutputTransaction (eostab/io/transaction.hpp): staged,
// checked, and published together.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

/// Throws OutputError if `dir` exists and is not a directory, or if its first
/// existing ancestor is not a directory; does not create anything.
void check_output_dir(const std::string& dir);
/// Writes one file on its own: staged beside it, checked, fsynced, renamed
/// into place (for a file that is not part of a set, like a sweep's manifest).
void write_file_atomic(const std::string& path, const std::string& content);

/// JSON of one controller's metrics (null for undefined step metrics and for
/// NaN), plus "diverged", "diverged_time_s", "message", "status" ("ok",
/// "diverged", "non-finite"), "signal" (null when ok) and "samples".
[[nodiscard]] nlohmann::json metrics_json(const ControllerRun& run);
/// JSON of the metrics of a recorded trace (`eostab metrics --format json`,
/// eostab.metrics): metrics_json without the run status keys "diverged",
/// "diverged_time_s", "message", "status" and "signal".
[[nodiscard]] nlohmann::json trace_metrics_json(const Trace& trace, const Metrics& metrics);
/// {"scenario": name, "source": file, "duration_s", "controllers": {name: metrics_json}}
[[nodiscard]] nlohmann::json scenario_json(const ScenarioRun& run);

/// A trace as CSV (header and rows) into a checked stream, in pieces.
void write_trace_csv(const Trace& trace, io::OutputFile& file);
/// The file name of a controller's trace: "<controller>.csv".
[[nodiscard]] std::string trace_file_name(const ControllerRun& run);

/// `eostab run` outputs into a transaction: metrics.json and <controller>.csv
/// (the traces must be kept), and <controller>.measured.csv when the scenario
/// asks for measured_log.
void add_run_outputs(const ScenarioRun& run, io::OutputTransaction& out);
/// The same as one transaction on `dir`, committed.
void write_run_outputs(const ScenarioRun& run, const std::string& dir);

}  // namespace eostab
