// eostab tune: what a tuning hands back, as data (tune.json), as a scenario
// (tuned.toml), as firmware parameters (tuned_params.h), as text (the side-by-
// side table of `eostab tune`) and as figures. docs/tune.md describes each.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eostab/io/plot.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/tune/tune.hpp"

namespace eostab::tune {

/// DIR/tune.json: the problem, the options, the result, the comparison with
/// the original parameters and the history of every candidate.
[[nodiscard]] nlohmann::json tune_json(const TuneProblem& problem, const TuneOptions& options,
                                       const TuneResult& result);

/// A C header with the controller `index` of `scenario` as an initialiser of
/// eostab_ctrl_params (include/eostab/eostab_ctrl.h): EOSTAB_TUNED_PARAMS_INIT
/// and `static const eostab_ctrl_params eostab_tuned_params`. Values are the
/// scenario's doubles rounded to float, as the C API holds them; the control
/// period is the scenario's control_period_s. `comment` goes in the header's
/// opening comment (what was tuned, for what).
[[nodiscard]] std::string tuned_params_header(const Scenario& scenario, std::size_t index,
                                              const std::string& comment);

/// The text `eostab tune` prints: the result line, the tuned values, the
/// objective and constraints, and every metric, original against tuned.
[[nodiscard]] std::string summary_text(const TuneProblem& problem, const TuneOptions& options,
                                       const TuneResult& result);

/// One line for a result that is not feasible: the best infeasible point
/// with each constraint's value, or why no candidate could be scored.
[[nodiscard]] std::string failure_message(const TuneProblem& problem, const TuneOptions& options,
                                          const TuneResult& result);

/// Best objective so far against the evaluation count, one curve per start,
/// with the original parameters' objective as a reference line.
[[nodiscard]] Figure convergence_figure(const TuneProblem& problem, const TuneResult& result);

/// Writes DIR/tuned.toml, DIR/tune.json, DIR/tuned_params.h, DIR/original.csv,
/// DIR/tuned.csv and (when `figures`) DIR/figures/convergence and the overlay
/// figures (tracking, error, control, sliding, observer_error), through one
/// io::OutputTransaction: nothing reaches DIR unless every file was written.
/// Throws OutputError.
void write_tune_outputs(const TuneProblem& problem, const TuneOptions& options, const TuneResult& result,
                        const std::string& dir, bool figures);

}  // namespace eostab::tune
