// eostab pareto: equal-effort comparison of the controllers of a scenario
// (docs/pareto.md). For each controller and each effort kind (peak |u|, RMS u,
// chattering of the command), the controller's gains are tuned with
// eostab::tune::tune() to minimise a time metric under each bound of a series;
// the series is run from the tightest bound to the loosest, and each point
// starts from the previous point's optimum (tune's start 0 takes the
// scenario's own parameters as its first candidate, so the carried optimum is
// given as overrides): a looser bound never gives a worse optimum.
//
// Each point is two searches of half its budget: the second starts from the
// first's optimum, so the point's objective after the full budget is never
// worse than after half of it, and `converged` says whether the second half
// moved it by less than kConvergedRelative of the half-budget value.
//
// A law that contains another (kInclusions: the I-NFTSMC with F = 0, N = 0 is
// the fixed-gain law) is tuned after it and starts, at each bound, from the
// contained law's optimum there, mapped onto its own keys; the result checks
// at every bound that no law is beaten by a law it contains.
//
// The engine writes nothing; eostab/pareto/report.hpp writes the fronts.
#pragma once

#include "eostab/io/error.hpp"
#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/sim/scenario.hpp"
#include "eostab/tune/tune.hpp"

namespace eostab::pareto {

/// Bad input of a Pareto plan (exit status 2): "--flag VALUE: ... (got ...)".
class ParetoError : public InputError {
 public:
  using InputError::InputError;
};

/// The kinds of a series: one effort bounded (the others free), or the three
/// bounded together (kJoint: "equal effort" in the full sense).
enum class EffortKind : int { kPeak = 0, kRms = 1, kChattering = 2, kJoint = 3 };
/// The three efforts, each one metric (the order of Limits).
inline constexpr EffortKind kEffortKinds[] = {EffortKind::kPeak, EffortKind::kRms, EffortKind::kChattering};
/// Every kind of series, in the order the report shows them.
inline constexpr EffortKind kSeriesKinds[] = {EffortKind::kPeak, EffortKind::kRms, EffortKind::kChattering,
                                              EffortKind::kJoint};

/// Upper bounds on the three efforts, in the order of kEffortKinds (peak |u|
/// [V], RMS u [V], chattering [V/s]); +inf where an effort is free.
using Limits = std::array<double, 3>;
/// The three efforts of a run (its metrics), in the same order; NaN where a metric is missing.
using Efforts = std::array<double, 3>;

/// The metric key of metrics.json an effort kind bounds (the one table:
/// the control-rate chattering is switched here). kJoint: the three keys joined by " & ".
[[nodiscard]] const char* effort_metric(EffortKind k) noexcept;
[[nodiscard]] const char* effort_name(EffortKind k) noexcept;   ///< "peak", "rms", "chattering", "joint"
[[nodiscard]] const char* effort_flag(EffortKind k) noexcept;   ///< "--peak", "--rms", "--chattering", "--joint"
[[nodiscard]] const char* effort_label(EffortKind k) noexcept;  ///< axis label with unit
/// The unit of an effort ("V", "V", "V/s"); "" for kJoint.
[[nodiscard]] const char* effort_unit(EffortKind k) noexcept;
/// The default series of bounds of a single effort kind (ascending); empty for kJoint.
[[nodiscard]] std::vector<double> default_bounds(EffortKind k);
/// The default joint series (peak, RMS and chattering bounded together), a
/// chain: each bound no tighter than the one before in any effort.
[[nodiscard]] std::vector<Limits> default_joint_bounds();
/// The limits of one bound of a single-kind series (the other efforts free).
[[nodiscard]] Limits single_limits(EffortKind k, double bound) noexcept;
/// "0.4" for a single kind, "0.4:0.12:1500" (PEAK:RMS:TV, as --joint takes it) for kJoint.
[[nodiscard]] std::string bound_text(EffortKind k, const Limits& limits);
/// The three efforts read from a run's metrics (metrics_json()).
[[nodiscard]] Efforts efforts_of(const nlohmann::json& metrics);
/// Parses one --joint item "PEAK:RMS:TV" (three finite numbers > 0); throws
/// ParetoError naming the flag, the item and the bad field.
[[nodiscard]] Limits parse_joint(const std::string& text);

/// The default tuned keys and ranges of a controller type ("" = not tunable: replay).
[[nodiscard]] std::vector<tune::Parameter> default_parameters(const std::string& type);

/// Controller types `eostab pareto` adds to a scenario by default (with
/// their default parameters) when it has no controller of that type.
inline constexpr const char* kDefaultAddedLaws[] = {"adrc", "pid"};

/// A point is converged when the second half of its budget improved its
/// objective by less than this share of the half-budget objective:
/// half - full < kConvergedRelative * |half| (docs/pareto.md).
inline constexpr double kConvergedRelative = 0.01;

/// The rule above on the feasible objectives after half and after all of a
/// point's budget (nullopt: nothing feasible found); false when either is missing.
[[nodiscard]] bool converged(const std::optional<double>& half_objective,
                             const std::optional<double>& full_objective) noexcept;

/// One key of a law and the value it is held at.
struct KeyValue {
  const char* key;
  double value;
};

/// "`law` contains `contained`": with the keys of `fixed` at their values,
/// and every key both types have at the contained law's value, `law` computes
/// the contained law's command exactly. The keys of `law` that are neither
/// (k, sigma_threshold of the I-NFTSMC) do not matter there.
struct Inclusion {
  const char* law;        ///< the containing controller type
  const char* contained;  ///< the contained controller type
  std::span<const KeyValue> fixed;
  const char* why;
};

inline constexpr KeyValue kInftsmcAsFixedGain[] = {{"F", 0.0}, {"N", 0.0}};
/// Which law contains which (the one table; docs/pareto.md "Containment").
inline constexpr Inclusion kInclusions[] = {
    {"i-nftsmc", "nftsmc-fixed", kInftsmcAsFixedGain,
     "with F = 0 and N = 0, γ(t) = 0 for all t, so the gain ε + σ(D̂)γ of eq. (9) is ε: the fixed-gain law"},
};

/// A contained law's optimum written on the containing law's tuned keys.
struct Mapping {
  std::vector<double> values;  ///< in the order of the containing law's tuned parameters
  bool exact{true};            ///< the law at `values` is the contained law at its optimum
  std::string note;            ///< why not exact ("alpha: i-nftsmc has 3, nftsmc-fixed 4")
};

/// `law` (its spec with everything but its tuned keys as it will be run)
/// started where it is `contained` (the contained law's spec at its optimum).
[[nodiscard]] Mapping map_contained(const Inclusion& inclusion, const ControllerSpec& law,
                                    const std::vector<tune::Parameter>& law_parameters,
                                    const ControllerSpec& contained);

/// Largest plan accepted: controllers x bounds x evaluations per point.
inline constexpr std::size_t kMaxPlanEvaluations = 50000;

struct ParetoProblem {
  std::string scenario_text;
  std::string scenario_source;
  std::vector<std::string> overrides;  ///< --set
  std::string objective;               ///< "" = settling_time_s for a step reference, else convergence_time_s
  std::map<EffortKind, std::vector<double>> bounds;  ///< single kinds to run, each a series (sorted ascending here)
  /// The joint series (--joint, repeatable): each bound limits all three
  /// efforts at once. Sorted by peak, then RMS, then chattering; empty = none.
  std::vector<Limits> joint;
  std::vector<std::string> controllers;              ///< names; empty = every tunable controller
  /// Per controller name: its tuned keys (replacing default_parameters()).
  std::map<std::string, std::vector<tune::Parameter>> parameters;
  /// Controller types added (as `[[controller]] type = "T"`, default
  /// parameters) when the scenario has no controller of that type or name;
  /// the command line's default is kDefaultAddedLaws.
  std::vector<std::string> add_laws;
};

/// The scenario as tuned: the problem's text with a `[[controller]] type =
/// "T"` block per law of add_laws the scenario does not have (by type or by
/// name); `added` receives those types. Front points' overrides apply to it.
[[nodiscard]] std::string scenario_as_tuned(const ParetoProblem& problem, std::vector<std::string>& added);

struct ParetoOptions {
  std::uint64_t seed{1};
  std::size_t evaluations{200};  ///< candidates per front point: two searches of half of it each
  unsigned starts{2};            ///< tune starts per search (at most half of `evaluations`)
  unsigned jobs{0};              ///< threads of each tune (0 = one per core; the result does not depend on it)
  const std::atomic<bool>* cancel{nullptr};
};

/// One front point: the optimum under one bound.
struct Point {
  double bound{0};  ///< the bounded effort's limit; kJoint: the peak limit (limits has all three)
  Limits limits{};  ///< every effort's limit (+inf where free)
  tune::Status status{tune::Status::kNoValid};
  bool feasible{false};
  std::vector<double> values;          ///< tuned values, in the order of Front::parameters
  std::vector<std::string> overrides;  ///< "controller.NAME.KEY=VALUE"
  double objective{0};
  double effort{0};                    ///< the bounded metric's value at the optimum (kJoint: the peak)
  Efforts efforts{};                   ///< all three efforts at the optimum (its metrics)
  bool carried{false};                 ///< the previous point's optimum was not improved on
  std::size_t evaluations{0};          ///< both searches
  std::optional<double> half_objective;  ///< the first search's feasible objective (half the budget)
  std::size_t half_evaluations{0};
  bool converged{false};               ///< converged(half_objective, objective)
  nlohmann::json metrics;              ///< metrics_json() of the optimum's run
};

struct Front {
  std::string controller;
  std::string type;
  EffortKind kind{EffortKind::kPeak};
  std::vector<tune::Parameter> parameters;
  std::vector<Point> points;  ///< ascending bound
};

/// A controller as the scenario ships it.
struct Shipped {
  std::string controller;
  std::string type;
  std::vector<double> values;  ///< of its tuned keys
  std::optional<double> objective;
  nlohmann::json metrics;  ///< metrics_json() of a plain run (what `eostab run` writes)
};

/// At one bound: a law against a law it contains.
struct ContainmentCheck {
  std::string law, contained;            ///< controller names
  std::string law_type, contained_type;  ///< their types (a row of kInclusions)
  EffortKind kind{EffortKind::kPeak};
  double bound{0};
  Limits limits{};
  bool exact{false};  ///< the law's start reproduces the contained law (Mapping::exact)
  std::string note;
  std::optional<double> law_objective;        ///< feasible objectives (nullopt: none feasible)
  std::optional<double> contained_objective;
  /// The law's own score at the mapped start, in its search (equal to
  /// contained_objective when exact: the same command, the same run).
  std::optional<double> mapped_objective;
  bool holds{false};  ///< containment_holds()
};

/// No law is beaten by a law it contains: where the contained law has a
/// feasible point, the law has one too, with an objective no larger.
[[nodiscard]] bool containment_holds(const std::optional<double>& law_objective,
                                     const std::optional<double>& contained_objective) noexcept;

struct ParetoResult {
  std::string scenario;
  std::string scenario_text;  ///< the scenario as tuned: the file and the added laws' blocks
  std::vector<std::string> added_laws;  ///< controller types added to it
  std::string objective;
  std::vector<Shipped> shipped;
  std::vector<Front> fronts;  ///< controller-major (scenario order), then effort kind
  std::vector<ContainmentCheck> containment;  ///< per kInclusions pair present, kind and bound
  std::size_t evaluations{0};
  std::size_t simulations{0};
  double seconds{0};
  bool cancelled{false};
};

/// Everything checked without simulating: scenario, controllers, parameters
/// (through tune::validate), bounds (finite, > 0, at most 32 each), options,
/// and the plan size against kMaxPlanEvaluations. Throws ParetoError
/// (ScenarioError for the scenario itself).
void validate(const ParetoProblem& problem, const ParetoOptions& options);

/// Candidates the plan evaluates at most (front points x evaluations).
[[nodiscard]] std::size_t plan_evaluations(const ParetoProblem& problem, const ParetoOptions& options);

[[nodiscard]] ParetoResult pareto(const ParetoProblem& problem, const ParetoOptions& options);

/// Who wins at equal effort: per effort kind, per bound, the controller with
/// the lowest objective (Markdown, with numbers), and the shipped points.
/// A cell is the objective and (the effort), marked † where the point is not converged.
[[nodiscard]] std::string verdict_markdown(const ParetoResult& r, int heading_level = 3);

/// The containment check: per inclusion, effort kind and bound, the law's and
/// the contained law's objectives, and one line saying whether it holds everywhere.
[[nodiscard]] std::string containment_markdown(const ParetoResult& r, int heading_level = 3);

}  // namespace eostab::pareto
