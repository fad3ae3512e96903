// eostab: the files of a run (metrics.json, one trace CSV per controller, the
// measured logs), written through an io::OutputTransaction: staged, checked,
// and published together.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

/// The provenance block of a trace CSV made from `sc` (null: none).
[[nodiscard]] nlohmann::json trace_provenance(const Scenario* sc);
/// A trace as the CSV `name` of `tx` (header and rows, streamed in pieces)
/// and its provenance file beside it (io/provenance.hpp).
void add_trace_csv(io::OutputTransaction& tx, const std::string& name, const Trace& trace, const Scenario* sc);
/// The file name of a controller's trace: "<controller>.csv".
[[nodiscard]] std::string trace_file_name(const ControllerRun& run);

/// One controller's files: <controller>.csv, and <controller>.measured.csv
/// when the scenario asks for measured_log, each with its provenance file.
void add_controller_outputs(const Scenario& sc, const ControllerRun& run, io::OutputTransaction& out);
/// `eostab run` outputs into a transaction: metrics.json and <controller>.csv
/// (the traces must be kept), and <controller>.measured.csv when the scenario
/// asks for measured_log.
void add_run_outputs(const ScenarioRun& run, io::OutputTransaction& out);
/// The same as one transaction on `dir`, committed.
void write_run_outputs(const ScenarioRun& run, const std::string& dir);

}  // namespace eostab
