// eostab tune: choose parameters of one controller of a scenario for an
// objective over the metrics, under constraints, optionally robustly over the
// runs of a sweep file (docs/tune.md).
//
// Method: S independent starts (TuneOptions::starts), each a global stage
// (NLopt GN_ISRES, constraints handled by stochastic ranking; or GN_CRS2_LM
// with a penalty) followed by a local stage (LN_COBYLA with the constraints;
// or LN_BOBYQA with a penalty) from the start's best point. Start s seeds
// NLopt's (thread-local) generator with derive_seed(seed, s); starts run on
// up to `jobs` threads and their results are combined in start order, so the
// result does not depend on `jobs`. Every candidate is simulated through the
// scenario loader with "controller.NAME.KEY=VALUE" overrides (VALUE in the
// shortest text that reads back to the same double), so tuned.toml, written
// from the same overrides, reproduces each reported number bit for bit.
//
// This is the engine that `eostab tune`, `eostab pareto`, the Python module
// and the web page call; it writes nothing (see eostab/tune/report.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/tune/objective.hpp"

namespace eostab::tune {

enum class Scale : int { kLinear = 0, kLog = 1 };

/// One tuned key of the controller, with its search range.
struct Parameter {
  std::string key;  ///< a key of the controller's table, as `eostab list` shows it (e.g. "F")
  double low{0};
  double high{0};
  Scale scale{Scale::kLinear};  ///< kLog: searched uniformly in log(value) (gains spanning decades)
  /// The key's default tuning range from its declaration (low, high and
  /// scale are filled by validate(); `eostab list --format json` shows them).
  bool default_range{false};
};

/// Parses the --param form "KEY=LOW:HIGH" or "KEY=LOW:HIGH:log" (or ":linear"),
/// or "KEY" alone for the key's default range. Throws TuneError for a
/// malformed text, non-finite, empty or inverted bounds, or a log scale with
/// LOW <= 0. Whether KEY exists is checked by validate().
[[nodiscard]] Parameter parse_parameter(const std::string& text);

/// The keys a search tunes by default for a controller type, with their
/// default ranges and scales: every key its declaration marks `tuned`
/// (eostab/core/param.hpp), in the order of the key table.
[[nodiscard]] std::vector<Parameter> default_parameters(const std::string& type);

/// What a robust candidate is scored by, over the runs of the set.
enum class Statistic : int {
  kP95 = 0,    ///< 95th percentile (NumPy's linear rule); 5th for a ">=" constraint
  kWorst = 1,  ///< largest value; smallest for a ">=" constraint
  kMean = 2,
};
[[nodiscard]] Statistic parse_statistic(const std::string& text);  ///< "p95" | "worst" | "mean"
[[nodiscard]] const char* statistic_name(Statistic s) noexcept;

/// A Monte Carlo (or grid) set: the sampled values and seeds of the runs of a
/// sweep file, applied to the tuned scenario after --set (the sweep's `set`,
/// then "seed=S", then the run's sampled values), exactly as `eostab sweep`
/// builds run i.
struct RobustSet {
  std::string sweep_source;    ///< the sweep file
  std::string sweep_name;
  std::string sweep_scenario;  ///< the sweep's own base scenario (its samples were resolved against it)
  std::uint64_t sweep_seed{0};
  std::vector<std::string> varied_keys;
  std::vector<std::uint64_t> runs;                ///< run indices, 0..M-1
  std::vector<std::uint64_t> seeds;               ///< run_seed() of each run
  std::vector<std::vector<std::string>> overrides;  ///< per run
};

/// The first `runs` runs of a sweep (0 = all of them). Throws TuneError when
/// `runs` exceeds the sweep's run count.
[[nodiscard]] RobustSet robust_set(const sweep::SweepSpec& spec, std::uint64_t runs = 0);

struct TuneProblem {
  std::string scenario_text;
  std::string scenario_source;         ///< file name for messages and relative paths
  std::vector<std::string> overrides;  ///< --set, applied before everything else
  std::string controller;              ///< a controller name; "" = the scenario's only controller
  std::vector<Parameter> parameters;
  std::string objective;                 ///< expression over metric_names(), minimised
  std::vector<std::string> constraints;  ///< "EXPR<=X" / "EXPR>=X"
  std::optional<RobustSet> robust;       ///< score each candidate over these runs
  Statistic statistic{Statistic::kP95};  ///< with `robust`
  /// Candidates scored before the search (values in the order of
  /// `parameters`, clamped and rounded to admissible ones), each counted in
  /// the budget: point j is the first candidate of start (j + 1) mod starts
  /// when the original parameters are start 0's, else of start j mod starts,
  /// and a start's global stage begins from its best first candidate. What
  /// `eostab pareto` warm-starts a law with (the optimum of a law it contains).
  std::vector<std::vector<double>> starting_points;
};

enum class GlobalMethod : int { kIsres = 0, kCrs2 = 1, kNone = 2 };
enum class LocalMethod : int { kCobyla = 0, kBobyqa = 1, kNone = 2 };
[[nodiscard]] GlobalMethod parse_global(const std::string& text);  ///< "isres" | "crs2" | "none"
[[nodiscard]] LocalMethod parse_local(const std::string& text);    ///< "cobyla" | "bobyqa" | "none"
[[nodiscard]] const char* method_name(GlobalMethod m) noexcept;
[[nodiscard]] const char* method_name(LocalMethod m) noexcept;

/// Reported after every new candidate, from the worker threads, one call at a
/// time (under the search's lock): keep it short, do not call the tuner from it.
/// An exception it throws stops the search and is rethrown by tune().
struct Progress {
  std::size_t evaluations{0};            ///< candidates evaluated so far
  std::size_t budget{0};                 ///< TuneOptions::evaluations
  double elapsed_s{0};
  std::optional<double> best_objective;  ///< best feasible objective so far
  std::optional<double> best_violation;  ///< while nothing is feasible: the smallest violation
};

struct TuneOptions {
  std::uint64_t seed{1};
  std::size_t evaluations{300};  ///< candidates in all (a robust candidate counts once)
  double time_limit_s{0};        ///< wall-clock limit, 0 = none; the best so far is kept
  unsigned jobs{0};              ///< threads (0 = one per core); the result does not depend on it
  unsigned starts{4};            ///< independent starts; the budget is shared equally
  GlobalMethod global{GlobalMethod::kIsres};
  LocalMethod local{LocalMethod::kCobyla};
  double global_fraction{0.6};  ///< share of each start's budget for the global stage
  const std::atomic<bool>* cancel{nullptr};  ///< set to stop early (the best so far is kept)
  std::function<void(const Progress&)> progress;
};

enum class Stage : int { kOriginal = 0, kGlobal = 1, kLocal = 2, kFinal = 3, kStart = 4 };  ///< kStart: a starting point
[[nodiscard]] const char* stage_name(Stage s) noexcept;

/// One scored candidate.
struct Evaluation {
  unsigned start{0};
  Stage stage{Stage::kGlobal};
  std::vector<double> values;  ///< in the order of TuneProblem::parameters
  bool valid{false};           ///< simulated without divergence, every metric needed defined
  std::string reason;          ///< why not valid
  double objective{0};
  std::vector<double> constraints;  ///< each constraint's expression (its statistic when robust)
  double violation{0};              ///< Σ max(0, Constraint::violation)
  bool feasible{false};             ///< valid and every constraint holds
  std::vector<double> run_objectives;  ///< robust, original and final only: the objective per run
};

enum class Status : int {
  kFeasible = 0,    ///< the best candidate meets every constraint
  kInfeasible = 1,  ///< no candidate met them all: `best` is the least violating one
  kNoValid = 2,     ///< no candidate could be scored (all diverged or undefined)
};
enum class Stop : int { kBudget = 0, kConverged = 1, kTimeLimit = 2, kCancelled = 3 };
[[nodiscard]] const char* status_name(Status s) noexcept;
[[nodiscard]] const char* stop_name(Stop s) noexcept;

struct TunedParameter {
  Parameter parameter;
  schema::Type type{schema::Type::kReal};  ///< kInteger/kOddInteger values are rounded to admissible ones
  double original{0};                      ///< the scenario's value (after --set)
  double best{0};
};

struct StartReport {
  unsigned start{0};
  std::uint64_t seed{0};  ///< nlopt::srand seed
  std::size_t evaluations{0};
  std::string global_result;  ///< NLopt's result ("MAXEVAL_REACHED", ...), "" when skipped
  std::string local_result;
  std::optional<std::size_t> best;  ///< index into TuneResult::history
};

struct TuneResult {
  Status status{Status::kNoValid};
  Stop stop{Stop::kBudget};
  std::string scenario;  ///< scenario name
  std::string controller;
  std::string controller_type;
  std::vector<TunedParameter> parameters;
  Evaluation original;  ///< the scenario's own parameters
  Evaluation best;      ///< re-evaluated from tuned_toml (stage kFinal)
  bool verified{false};  ///< the re-evaluation reproduced the search's numbers exactly
  std::vector<std::string> best_overrides;  ///< "controller.NAME.KEY=VALUE"
  std::string tuned_toml;                   ///< the whole scenario with the tuned values written in
  std::vector<Evaluation> history;          ///< every candidate, start by start, in evaluation order
  std::vector<StartReport> starts;
  std::size_t evaluations{0};  ///< history.size()
  std::size_t simulations{0};  ///< including the original, the re-check and the comparison
  double seconds{0};
  /// The nominal scenario (no robust set): runs[0] the original controller,
  /// runs[1] the tuned one (names "<controller> original" / "<controller> tuned").
  ScenarioRun comparison;
  std::vector<std::string> warnings;
};

/// Checks everything a caller gave without simulating: the scenario and --set,
/// the controller, each parameter against the key table (numeric, bounds inside
/// the key's valid range, an admissible integer in range), the objective and
/// constraints, the robust set (its runs load on this scenario, it does not
/// vary a tuned key) and the options. Throws TuneError (ScenarioError for the
/// scenario itself).
void validate(const TuneProblem& problem, const TuneOptions& options);

/// What tune() will need before it starts: memory (the robust set of
/// `robust` restricted to `robust_runs` runs, 0 = all, before robust_set()
/// builds it; the candidates' values; the threads' traces) and the
/// integration steps of every candidate over every run. The command line
/// checks it with io::check_estimate() before building the robust set.
[[nodiscard]] io::Estimate estimate(const Scenario& scenario, const sweep::SweepSpec* robust,
                                    std::uint64_t robust_runs, const TuneOptions& options, std::size_t constraints);

/// Runs the search. Throws what validate() throws; every candidate problem
/// (invalid combination, divergence, undefined metric) is scored, never thrown.
[[nodiscard]] TuneResult tune(const TuneProblem& problem, const TuneOptions& options);

/// The "controller.NAME.KEY=VALUE" overrides of a candidate (values in the
/// order of problem.parameters, rounded to admissible integers where needed).
[[nodiscard]] std::vector<std::string> candidate_overrides(const TuneProblem& problem,
                                                           const std::vector<double>& values);

/// Scores one candidate exactly as tune() does (stage kFinal).
[[nodiscard]] Evaluation evaluate(const TuneProblem& problem, const std::vector<double>& values);

}  // namespace eostab::tune
