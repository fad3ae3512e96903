// eostab: writing results. Every file is written atomically (a temporary file
// in the same folder, then rename), so an interrupted run never leaves a
// half-written CSV or JSON that looks complete.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

/// Throws OutputError if `dir` exists and is not a directory, or if it cannot
/// be created when it does not exist; does not create anything.
void check_output_dir(const std::string& dir);
/// Creates `dir` (and parents) if missing; throws OutputError.
void make_output_dir(const std::string& dir);
/// Writes `content` to `path` via "path.tmp.<pid>" and rename().
void write_file_atomic(const std::string& path, const std::string& content);

/// JSON of one controller's metrics (null for undefined step metrics), plus
/// "diverged", "diverged_time_s", "message".
[[nodiscard]] nlohmann::json metrics_json(const ControllerRun& run);
/// {"scenario": name, "source": file, "controllers": {name: metrics_json}}
[[nodiscard]] nlohmann::json scenario_json(const ScenarioRun& run);

/// `eostab run` outputs: DIR/metrics.json and DIR/<controller>.csv.
void write_run_outputs(const ScenarioRun& run, const std::string& dir);

}  // namespace eostab
