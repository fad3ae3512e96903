// eostab: the one JSON shape of a controller's (or a log's) metrics, whatever
// computed them (run, compare, paper, metrics, sweep, tune, pareto, the page).
#pragma once

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"

namespace eostab {

/// Format names and versions of the files below (docs/output-format.md).
inline constexpr const char* kMetricsFormat = "eostab.metrics";  ///< metrics.json, compare --format json
inline constexpr int kMetricsFormatVersion = 2;
inline constexpr const char* kLogMetricsFormat = "eostab.log-metrics";  ///< eostab metrics --format json
inline constexpr int kLogMetricsFormatVersion = 1;
inline constexpr const char* kMeasuredFormat = "eostab.measured";  ///< NAME.measured.csv
/// 2: the header first, the provenance in NAME.measured.provenance.json (1: as "#" lines before it).
inline constexpr int kMeasuredFormatVersion = 2;

/// The one JSON shape of a controller's (or a log's) metrics, whatever
/// computed them (run, compare, paper, metrics): (null for undefined step metrics and for
/// NaN), plus "diverged", "diverged_time_s", "message", "status" ("ok",
/// "diverged", "non-finite"), "signal" (null when ok) and "samples".
[[nodiscard]] nlohmann::json metrics_json(const ControllerRun& run);
/// The same shape for a recorded trace (`eostab metrics --format json`, the
/// Python module's eostab.metrics): metrics_json of a run that ended normally
/// ("diverged" false, "status" "ok", "message" "", "signal" null).
[[nodiscard]] nlohmann::json trace_metrics_json(const Trace& trace, const Metrics& metrics);
/// {"provenance", "scenario": name, "source": file, "duration_s", "controllers": {name: metrics_json}}
[[nodiscard]] nlohmann::json scenario_json(const ScenarioRun& run);

}  // namespace eostab
