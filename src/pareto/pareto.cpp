// eostab pareto: the plan, its validation and the fronts (see
// eostab/pareto/pareto.hpp for the method and its guarantee).
#include "eostab/pareto/pareto.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "eostab/core/controller.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/io/text.hpp"
#include "eostab/analysis/run_json.hpp"

namespace eostab::pareto {

namespace {

using io::shortest_text;

}  // namespace

const char* effort_metric(EffortKind k) noexcept {
  switch (k) {
    case EffortKind::kPeak: return "max_abs_u_V";
    case EffortKind::kRms: return "control_rms_V";
    case EffortKind::kChattering: return "u_tv_V_per_s";  // total variation of u at the control rate
    case EffortKind::kJoint: return "max_abs_u_V & control_rms_V & u_tv_V_per_s";
  }
  return "?";
}

const char* effort_name(EffortKind k) noexcept {
  switch (k) {
    case EffortKind::kPeak: return "peak";
    case EffortKind::kRms: return "rms";
    case EffortKind::kChattering: return "chattering";
    case EffortKind::kJoint: return "joint";
  }
  return "?";
}

const char* effort_flag(EffortKind k) noexcept {
  switch (k) {
    case EffortKind::kPeak: return "--peak";
    case EffortKind::kRms: return "--rms";
    case EffortKind::kChattering: return "--chattering";
    case EffortKind::kJoint: return "--joint";
  }
  return "?";
}

const char* effort_label(EffortKind k) noexcept {
  switch (k) {
    case EffortKind::kPeak: return "peak |u| [V]";
    case EffortKind::kRms: return "RMS u [V]";
    case EffortKind::kChattering: return "chattering of u [V/s]";
    case EffortKind::kJoint: return "peak |u| [V] (RMS u and chattering bounded too)";
  }
  return "?";
}

const char* effort_unit(EffortKind k) noexcept {
  switch (k) {
    case EffortKind::kPeak:
    case EffortKind::kRms: return "V";
    case EffortKind::kChattering: return "V/s";
    case EffortKind::kJoint: return "";
  }
  return "";
}

std::vector<double> default_bounds(EffortKind k) {
  switch (k) {
    case EffortKind::kPeak: return {0.2, 0.3, 0.4, 0.6};
    case EffortKind::kRms: return {0.06, 0.08, 0.12};
    case EffortKind::kChattering:
      // u_tv_V_per_s, from every control tick: the shipped sliding-mode laws
      // read about 1.2 to 1.5 kV/s on the paper's step (docs/pareto.md)
      return {500, 1000, 1500, 3000};
    case EffortKind::kJoint: return {};
  }
  return {};
}

std::vector<Limits> default_joint_bounds() {
  // A chain (each no tighter than the one before in any effort) around the
  // shipped sliding-mode laws on the paper's step: 0.13-0.38 V peak,
  // 0.08-0.11 V RMS, 1.2-1.5 kV/s (docs/pareto.md)
  return {{0.3, 0.08, 1000}, {0.4, 0.12, 1500}, {0.6, 0.12, 3000}};
}

Limits single_limits(EffortKind k, double bound) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Limits l{inf, inf, inf};
  if (k != EffortKind::kJoint) l[static_cast<std::size_t>(k)] = bound;
  return l;
}

std::string bound_text(EffortKind k, const Limits& limits) {
  if (k != EffortKind::kJoint) return io::shortest_text(limits[static_cast<std::size_t>(k)]);
  return io::shortest_text(limits[0]) + ":" + io::shortest_text(limits[1]) + ":" + io::shortest_text(limits[2]);
}

Efforts efforts_of(const nlohmann::json& metrics) {
  Efforts e{};
  for (EffortKind k : kEffortKinds) {
    const char* m = effort_metric(k);
    const bool have = metrics.is_object() && metrics.contains(m) && metrics[m].is_number();
    e[static_cast<std::size_t>(k)] = have ? metrics[m].get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

Limits parse_joint(const std::string& text) {
  static constexpr const char* kField[] = {"PEAK", "RMS", "TV"};
  Limits l{};
  std::size_t from = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t colon = text.find(':', from);
    if ((i < 2) != (colon != std::string::npos))
      throw ParetoError("--joint \"" + text + "\": expected PEAK:RMS:TV, three bounds separated by colons, e.g. "
                        "0.4:0.12:1500");
    std::string field = text.substr(from, colon == std::string::npos ? std::string::npos : colon - from);
    field.erase(0, field.find_first_not_of(" \t"));
    field.erase(field.find_last_not_of(" \t") + 1);
    double v = 0;
    const char* b = field.data();
    const char* e = field.data() + field.size();
    const auto [ptr, ec] = std::from_chars(b, e, v);
    if (field.empty() || ec != std::errc() || ptr != e || !std::isfinite(v) || !(v > 0))
      throw ParetoError("--joint \"" + text + "\": " + kField[i] + " must be a finite number > 0 (got \"" + field +
                        "\")");
    l[i] = v;
    from = colon + 1;
  }
  return l;
}

std::vector<tune::Parameter> default_parameters(const std::string& type) {
  return tune::default_parameters(type);  // the keys' declarations mark what is tuned, and over what range
}

namespace {

struct Plan {
  std::string text;  ///< the scenario text with the added laws' blocks
  std::vector<std::string> added;
  Scenario base;
  std::string objective;
  std::vector<std::size_t> controllers;  ///< indices into base.controllers
  std::vector<std::vector<tune::Parameter>> params;
  std::vector<std::pair<EffortKind, std::vector<Limits>>> series;
};

/// The current name of a choice key of a controller ("switching" -> "sign"), or "".
std::string choice_of(const ControllerSpec& c, const char* key) {
  core::ControllerParams<double> p = c.params;
  unsigned n = 0;
  while (key[n] != '\0') ++n;
  core::detail::ChoiceLookup<double> look{key, n};
  core::describe(look, p, p.kind);
  return look.found != nullptr ? look.found : "";
}

/// default_parameters() of the controller's type, without the keys that do
/// not apply to it (the boundary layer of a law switching with sign).
std::vector<tune::Parameter> parameters_of(const ControllerSpec& c) {
  std::vector<tune::Parameter> out;
  const schema::Section& sec = schema::section("controller." + c.type);
  for (const tune::Parameter& p : default_parameters(c.type)) {
    const schema::Param* sp = schema::find(sec, p.key);
    if (sp != nullptr && !schema::applies(*sp, [&](const std::string& k) { return choice_of(c, k.c_str()); }))
      continue;
    out.push_back(p);
  }
  return out;
}

}  // namespace

std::string scenario_as_tuned(const ParetoProblem& P, std::vector<std::string>& added) {
  const Scenario sc = load_scenario_string(P.scenario_text, P.scenario_source, P.overrides);
  const std::vector<std::string> types = schema::types_of("controller");
  std::string text = P.scenario_text;
  for (const std::string& law : P.add_laws) {
    if (std::find(types.begin(), types.end(), law) == types.end() || law == "replay") {
      std::string have;
      for (const std::string& t : types)
        if (t != "replay") have += (have.empty() ? "" : ", ") + t;
      throw ParetoError("--add-law " + law + ": not a controller type with gains (have: " + have + ")");
    }
    bool present = std::find(added.begin(), added.end(), law) != added.end();
    for (const ControllerSpec& c : sc.controllers) present = present || c.type == law || c.name == law;
    if (present) continue;
    text += "\n\n# added by eostab pareto (--add-law): the law with its default parameters\n[[controller]]\ntype = \"" +
            law + "\"\n";
    added.push_back(law);
  }
  return text;
}

namespace {

std::size_t half_budget(const ParetoOptions& O) { return O.evaluations / 2; }

Plan make_plan(const ParetoProblem& P, const ParetoOptions& O) {
  Plan plan;
  plan.text = scenario_as_tuned(P, plan.added);
  plan.base = load_scenario_string(plan.text, P.scenario_source, P.overrides);
  plan.objective = !P.objective.empty() ? P.objective
                   : plan.base.reference.kind == ReferenceKind::kStep ? "settling_time_s"
                                                                      : "convergence_time_s";
  if (O.evaluations < 4 || O.evaluations > 5000)
    throw ParetoError("--evaluations: expected 4 to 5000 candidates per front point (got " +
                      std::to_string(O.evaluations) + ")");
  if (O.starts < 1 || O.starts > 16 || O.starts > half_budget(O))
    throw ParetoError("--starts: expected 1 to 16 and at most half of --evaluations (each point is two searches "
                      "of half its budget) (got " +
                      std::to_string(O.starts) + ")");
  if (P.bounds.empty() && P.joint.empty())
    throw ParetoError("--peak/--rms/--chattering/--joint: no effort series to run");
  for (const auto& [kind, list] : P.bounds) {
    if (kind == EffortKind::kJoint) throw ParetoError("--joint: give the joint series as PEAK:RMS:TV bounds (ParetoProblem::joint)");
    if (list.empty() || list.size() > 32)
      throw ParetoError(std::string(effort_flag(kind)) + ": expected 1 to 32 bounds (got " +
                        std::to_string(list.size()) + ")");
    std::vector<double> sorted = list;
    for (double b : sorted)
      if (!(b > 0) || !std::isfinite(b))
        throw ParetoError(std::string(effort_flag(kind)) + ": every bound must be a finite number > 0 (got " +
                          shortest_text(b) + ")");
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    std::vector<Limits> limits;
    for (double b : sorted) limits.push_back(single_limits(kind, b));
    plan.series.emplace_back(kind, limits);
  }
  if (!P.joint.empty()) {
    if (P.joint.size() > 32)
      throw ParetoError("--joint: expected 1 to 32 bounds (got " + std::to_string(P.joint.size()) + ")");
    std::vector<Limits> sorted = P.joint;
    for (const Limits& l : sorted)
      for (double b : l)
        if (!std::isfinite(b) || !(b > 0))
          throw ParetoError("--joint: every bound must be a finite number > 0 (got " +
                            bound_text(EffortKind::kJoint, l) + ")");
    std::sort(sorted.begin(), sorted.end());  // by peak, then RMS, then chattering
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    plan.series.emplace_back(EffortKind::kJoint, sorted);
  }
  for (const std::string& name : P.controllers) {
    bool found = false;
    for (const ControllerSpec& c : plan.base.controllers) found = found || c.name == name;
    if (!found) {
      std::string names;
      for (const ControllerSpec& c : plan.base.controllers) names += (names.empty() ? "" : ", ") + c.name;
      throw ParetoError("--controller " + name + ": the scenario has no such controller (it has " + names + ")");
    }
  }
  for (const auto& [name, params] : P.parameters) {
    bool found = false;
    for (const ControllerSpec& c : plan.base.controllers) found = found || c.name == name;
    if (!found) throw ParetoError("--param " + name + ".KEY: the scenario has no controller \"" + name + "\"");
    (void)params;
  }
  for (std::size_t i = 0; i < plan.base.controllers.size(); ++i) {
    const ControllerSpec& c = plan.base.controllers[i];
    if (!P.controllers.empty() && std::find(P.controllers.begin(), P.controllers.end(), c.name) == P.controllers.end())
      continue;
    const auto it = P.parameters.find(c.name);
    std::vector<tune::Parameter> params = it != P.parameters.end() ? it->second : parameters_of(c);
    if (params.empty()) {
      if (!P.controllers.empty())
        throw ParetoError("--controller " + c.name + ": a " + c.type + " controller has no gains to tune");
      continue;
    }
    plan.controllers.push_back(i);
    plan.params.push_back(params);
  }
  if (plan.controllers.empty()) throw ParetoError("the scenario has no controller with gains to tune");
  return plan;
}

tune::TuneProblem point_problem(const ParetoProblem& P, const Plan& plan, std::size_t c, const Limits& limits,
                                const std::vector<std::string>& carry) {
  tune::TuneProblem tp;
  tp.scenario_text = plan.text;
  tp.scenario_source = P.scenario_source;
  tp.overrides = P.overrides;
  tp.overrides.insert(tp.overrides.end(), carry.begin(), carry.end());
  tp.controller = plan.base.controllers[plan.controllers[c]].name;
  tp.parameters = plan.params[c];
  tp.objective = plan.objective;
  for (EffortKind k : kEffortKinds)  // one constraint per bounded effort, in the order of kEffortKinds
    if (std::isfinite(limits[static_cast<std::size_t>(k)]))
      tp.constraints.push_back(std::string(effort_metric(k)) + "<=" + shortest_text(limits[static_cast<std::size_t>(k)]));
  return tp;
}

tune::TuneOptions point_options(const ParetoOptions& O, std::uint64_t stream, std::size_t evaluations) {
  tune::TuneOptions t;
  t.seed = derive_seed(O.seed, stream);
  t.evaluations = evaluations;
  t.starts = O.starts;
  t.jobs = O.jobs;
  t.cancel = O.cancel;
  return t;
}

/// The order the plan's controllers are tuned in: a law after every law it
/// contains (kInclusions), otherwise the scenario's order.
std::vector<std::size_t> tuning_order(const Plan& plan) {
  const auto depth = [&](std::size_t c) {
    int d = 0;
    std::string type = plan.base.controllers[plan.controllers[c]].type;
    for (int guard = 0; guard < 8; ++guard) {  // the table is acyclic and short
      bool deeper = false;
      for (const Inclusion& inc : kInclusions)
        if (type == inc.law) {
          for (std::size_t o = 0; o < plan.controllers.size(); ++o)
            if (plan.base.controllers[plan.controllers[o]].type == inc.contained) deeper = true;
          if (deeper) {
            type = inc.contained;
            break;
          }
        }
      if (!deeper) break;
      ++d;
    }
    return d;
  };
  std::vector<std::size_t> order(plan.controllers.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth(a) < depth(b); });
  return order;
}

std::optional<double> feasible_objective(const Point& p) {
  return p.feasible ? std::optional<double>(p.objective) : std::nullopt;
}

/// A contained law's starting point for a law at one bound, and its check.
struct Warm {
  const Inclusion* inclusion{nullptr};
  std::size_t contained{0};  ///< plan index
  Mapping mapping;
  bool valid{false};  ///< the contained law has a scored optimum here (else no start, only the check)
};

}  // namespace

std::size_t plan_evaluations(const ParetoProblem& problem, const ParetoOptions& options) {
  const Plan plan = make_plan(problem, options);
  std::size_t points = 0;
  for (const auto& s : plan.series) points += s.second.size();
  return plan.controllers.size() * points * options.evaluations;
}

void validate(const ParetoProblem& problem, const ParetoOptions& options) {
  const Plan plan = make_plan(problem, options);
  for (std::size_t c = 0; c < plan.controllers.size(); ++c)
    for (const auto& [kind, list] : plan.series) {
      (void)kind;
      tune::validate(point_problem(problem, plan, c, list.front(), {}),
                     point_options(options, 0, half_budget(options)));
      break;  // the effort metric and parameters are the same for every bound
    }
  const std::size_t n = plan_evaluations(problem, options);
  if (n > kMaxPlanEvaluations)
    throw ParetoError("--evaluations " + std::to_string(options.evaluations) + ": the plan needs up to " +
                      std::to_string(n) + " candidates (controllers x bounds x evaluations), above the limit of " +
                      std::to_string(kMaxPlanEvaluations) + "; give fewer bounds or fewer evaluations");
}

ParetoResult pareto(const ParetoProblem& P, const ParetoOptions& O) {
  validate(P, O);
  const auto t0 = std::chrono::steady_clock::now();
  const Plan plan = make_plan(P, O);
  ParetoResult R;
  R.scenario = plan.base.name;
  R.scenario_text = plan.text;
  R.added_laws = plan.added;
  R.objective = plan.objective;
  const tune::Expression objective = tune::Expression::parse(plan.objective);
  // The shipped points: a plain run of each controller, as `eostab run` does it.
  for (std::size_t c = 0; c < plan.controllers.size(); ++c) {
    const ControllerSpec& spec = plan.base.controllers[plan.controllers[c]];
    ControllerRun run;
    run.result = simulate(plan.base, spec);
    run.metrics = compute_metrics(run.result, metrics_options(plan.base));  // with the control-rate command metrics
    run.result.controller = spec.name;
    run.samples = run.result.trace.size();
    Shipped s;
    s.controller = spec.name;
    s.type = spec.type;
    s.metrics = metrics_json(run);
    s.objective = objective.evaluate(s.metrics);
    // the values of its tuned keys are filled from the first tune (TunedParameter::original)
    R.shipped.push_back(std::move(s));
    ++R.simulations;
  }
  std::uint64_t stream = 0;
  std::string first_reason;  // why nothing could be scored, while nothing anywhere could
  bool any_scored = false;
  std::map<std::pair<std::size_t, int>, Front> fronts;  // (plan index, kind)
  const auto spec_at = [&](std::size_t c, const std::vector<std::string>& overrides) {
    std::vector<std::string> o = P.overrides;
    o.insert(o.end(), overrides.begin(), overrides.end());
    return load_scenario_string(plan.text, P.scenario_source, o).controllers[plan.controllers[c]];
  };
  for (std::size_t c : tuning_order(plan)) {
    const ControllerSpec& spec = plan.base.controllers[plan.controllers[c]];
    for (const auto& [kind, list] : plan.series) {
      Front F;
      F.controller = spec.name;
      F.type = spec.type;
      F.kind = kind;
      F.parameters = plan.params[c];
      std::vector<std::string> carry;
      std::optional<double> carried_objective;
      for (std::size_t b = 0; b < list.size(); ++b) {
        const Limits& limits = list[b];
        const double bound = kind == EffortKind::kJoint ? limits[0] : limits[static_cast<std::size_t>(kind)];
        // Warm starts: the optimum here of every law this one contains.
        std::vector<Warm> warm;
        for (const Inclusion& inc : kInclusions) {
          if (spec.type != inc.law) continue;
          for (std::size_t o = 0; o < plan.controllers.size(); ++o) {
            const auto it = fronts.find({o, static_cast<int>(kind)});
            if (it == fronts.end() || plan.base.controllers[plan.controllers[o]].type != inc.contained) continue;
            if (b >= it->second.points.size()) continue;
            const Point& q = it->second.points[b];
            Warm w;
            w.inclusion = &inc;
            w.contained = o;
            w.valid = q.status != tune::Status::kNoValid;  // no optimum to start from: the check alone
            if (w.valid) w.mapping = map_contained(inc, spec_at(c, carry), plan.params[c], spec_at(o, q.overrides));
            warm.push_back(std::move(w));
          }
        }
        // The first half of the budget, from the previous bound's optimum and the warm starts.
        tune::TuneProblem tp = point_problem(P, plan, c, limits, carry);
        for (const Warm& w : warm)
          if (w.valid) tp.starting_points.push_back(w.mapping.values);
        const tune::TuneResult H = tune::tune(tp, point_options(O, ++stream, half_budget(O)));
        R.evaluations += H.evaluations;
        R.simulations += H.simulations;
        if (R.shipped[c].values.empty() && carry.empty())
          for (const tune::TunedParameter& tpar : H.parameters) R.shipped[c].values.push_back(tpar.original);
        // The second half, from the first half's optimum: never worse than it.
        const bool cancelled_half = H.stop == tune::Stop::kCancelled;
        tune::TuneResult T;
        if (!cancelled_half) {
          const tune::TuneProblem tp2 =
              point_problem(P, plan, c, limits, H.status != tune::Status::kNoValid ? H.best_overrides : carry);
          T = tune::tune(tp2, point_options(O, ++stream, O.evaluations - half_budget(O)));
          R.evaluations += T.evaluations;
          R.simulations += T.simulations;
        }
        const tune::TuneResult& full = cancelled_half ? H : T;
        Point pt;
        pt.bound = bound;
        pt.limits = limits;
        pt.status = full.status;
        pt.evaluations = H.evaluations + (cancelled_half ? 0 : T.evaluations);
        pt.half_evaluations = H.evaluations;
        if (H.status == tune::Status::kFeasible) pt.half_objective = H.best.objective;
        if (full.status != tune::Status::kNoValid) {
          any_scored = true;
          first_reason.clear();
        } else if (!any_scored && first_reason.empty()) {
          first_reason = F.controller + " at " + effort_name(kind) + " <= " + bound_text(kind, limits) + ": " +
                         (full.best.reason.empty() ? std::string("every candidate diverged") : full.best.reason);
        }
        pt.feasible = full.status == tune::Status::kFeasible;
        for (const tune::TunedParameter& tpar : full.parameters) pt.values.push_back(tpar.best);
        pt.overrides = full.best_overrides;
        if (full.best.valid) {
          pt.objective = full.best.objective;
          pt.effort = full.best.constraints.empty() ? 0.0 : full.best.constraints.front();
        }
        if (full.comparison.runs.size() == 2) pt.metrics = metrics_json(full.comparison.runs[1]);
        pt.efforts = efforts_of(pt.metrics);
        pt.converged = !cancelled_half && converged(pt.half_objective, feasible_objective(pt));
        if (pt.feasible) {
          pt.carried = carried_objective && pt.objective == *carried_objective;
          carry = full.best_overrides;
          carried_objective = pt.objective;
        }
        // The containment checks of this point.
        for (const Warm& w : warm) {
          const Point& q = fronts.at({w.contained, static_cast<int>(kind)}).points[b];
          ContainmentCheck k;
          k.law = F.controller;
          k.law_type = F.type;
          k.contained = plan.base.controllers[plan.controllers[w.contained]].name;
          k.contained_type = w.inclusion->contained;
          k.kind = kind;
          k.bound = bound;
          k.limits = limits;
          k.exact = w.valid && w.mapping.exact;
          k.note = w.valid ? w.mapping.note : "the contained law has no scored candidate here";
          k.law_objective = feasible_objective(pt);
          k.contained_objective = feasible_objective(q);
          for (const tune::Evaluation& e : H.history)
            if (w.valid && e.stage == tune::Stage::kStart && e.values == w.mapping.values && e.feasible)
              k.mapped_objective = e.objective;
          k.holds = containment_holds(k.law_objective, k.contained_objective);
          R.containment.push_back(std::move(k));
        }
        F.points.push_back(std::move(pt));
        if (full.stop == tune::Stop::kCancelled) {
          R.cancelled = true;
          break;
        }
      }
      fronts[{c, static_cast<int>(kind)}] = std::move(F);
      if (R.cancelled) break;
    }
    if (R.cancelled) break;
  }
  for (std::size_t c = 0; c < plan.controllers.size(); ++c)  // controller-major in the scenario's order
    for (const auto& s : plan.series) {
      const auto it = fronts.find({c, static_cast<int>(s.first)});
      if (it != fronts.end()) R.fronts.push_back(std::move(it->second));
    }
  // A front without a feasible point is a result; a run in which not one
  // candidate anywhere could be scored (an objective undefined everywhere,
  // "1/0") is not: it fails as `eostab tune` does.
  if (!R.cancelled && !R.fronts.empty() && !first_reason.empty())
    throw ParetoError("pareto: no candidate could be scored at any bound (" + std::to_string(R.evaluations) +
                      " candidates); e.g. " + first_reason + " (nothing written)");
  R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return R;
}

}  // namespace eostab::pareto
