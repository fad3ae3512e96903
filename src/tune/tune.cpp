// eostab tune: scoring candidates (simulation through the scenario loader,
// robust statistics over a sweep's runs) and the multi-start NLopt search
// (see eostab/tune/tune.hpp for the method and its guarantees).
#include "eostab/tune/tune.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <numeric>
#include <thread>

#include <nlopt.hpp>

#include "eostab/io/output.hpp"
#include "eostab/sim/random.hpp"
#include "evaluate.hpp"
#include "problem.hpp"

namespace eostab::tune {

const char* stage_name(Stage s) noexcept {
  switch (s) {
    case Stage::kOriginal: return "original";
    case Stage::kGlobal: return "global";
    case Stage::kLocal: return "local";
    case Stage::kFinal: return "final";
    case Stage::kStart: return "start";
  }
  return "?";
}

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::kFeasible: return "feasible";
    case Status::kInfeasible: return "infeasible";
    case Status::kNoValid: return "no-valid-candidate";
  }
  return "?";
}

const char* stop_name(Stop s) noexcept {
  switch (s) {
    case Stop::kBudget: return "budget";
    case Stop::kConverged: return "converged";
    case Stop::kTimeLimit: return "time-limit";
    case Stop::kCancelled: return "cancelled";
  }
  return "?";
}

namespace {

using detail::better;
using detail::Evaluator;
using detail::Prepared;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// What the starts share: the stop flag, the first error, the progress.
struct Shared {
  const Prepared& P;
  const TuneOptions& O;
  Clock::time_point t0{Clock::now()};
  std::atomic<bool> stop{false};
  std::atomic<int> why{-1};  ///< a Stop, set once
  std::atomic<std::size_t> simulations{0};
  double invalid_value{1e6};  ///< what NLopt sees for a candidate that cannot be scored
  double penalty_weight{100.0};

  std::mutex mu;  // guards what follows
  std::exception_ptr error;
  std::size_t done{0};
  std::optional<double> best_objective;
  std::optional<double> best_violation;

  Shared(const Prepared& p, const TuneOptions& o) : P(p), O(o) {}

  void request(Stop s) {
    int none = -1;
    why.compare_exchange_strong(none, static_cast<int>(s));
    stop = true;
  }
  /// `started`: this start has scored a candidate already. The time limit
  /// applies only after that, so that a search cut by it still has a result.
  bool should_stop(bool started) {
    if (stop) return true;
    if (O.cancel != nullptr && O.cancel->load()) request(Stop::kCancelled);
    else if (started && O.time_limit_s > 0 &&
             std::chrono::duration<double>(Clock::now() - t0).count() >= O.time_limit_s)
      request(Stop::kTimeLimit);
    return stop;
  }
  void fail(std::exception_ptr e) {
    const std::lock_guard<std::mutex> lock(mu);
    if (!error) error = std::move(e);
    stop = true;
  }
  void report(const Evaluation& e) {
    const std::lock_guard<std::mutex> lock(mu);
    ++done;
    if (e.feasible && (!best_objective || e.objective < *best_objective)) best_objective = e.objective;
    if (e.valid && !e.feasible && (!best_violation || e.violation < *best_violation)) best_violation = e.violation;
    if (O.progress) {
      Progress p;
      p.evaluations = done;
      p.budget = O.evaluations;
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
      p.best_objective = best_objective;
      if (!best_objective) p.best_violation = best_violation;
      O.progress(p);
    }
  }
};

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::FAILURE: return "FAILURE";
    case nlopt::INVALID_ARGS: return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP: return "FORCED_STOP";
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    default: return "RESULT_" + std::to_string(static_cast<int>(r));
  }
}

/// Thrown inside a start when the search must stop (never through NLopt).
struct Stopped {};

/// One start: its global stage, then its local stage from its best point.
class StartRun {
 public:
  StartRun(Shared& S, unsigned index, std::size_t budget)
      : S_(S), P_(S.P), ev_(S.P), n_(S.P.params.size()), budget_(budget) {
    report.start = index;
    report.seed = derive_seed(S.O.seed, index);
  }

  void run() {
    nlopt::srand(static_cast<unsigned long>(report.seed));  // NLopt's generator is thread-local
    const TuneOptions& O = S_.O;
    std::vector<double> u0(n_);
    if (best_ < history.size()) {
      u0 = unit_[best_];  // the best of the start's first candidates (the original, starting points)
    } else if (report.start == 0) {
      for (std::size_t i = 0; i < n_; ++i) u0[i] = P_.to_unit(i, P_.params[i].original);
    } else {
      Rng rng(derive_seed(report.seed, 7));
      for (double& u : u0) u = rng.uniform01();
    }
    std::size_t global_budget = 0;
    if (O.global != GlobalMethod::kNone)
      global_budget = O.local == LocalMethod::kNone
                          ? budget_
                          : std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(
                                                         O.global_fraction * static_cast<double>(budget_))));
    global_budget = std::min(global_budget, budget_);
    const std::size_t local_budget = budget_ - global_budget;

    if (global_budget > 0) {
      stage_ = Stage::kGlobal;
      penalty_ = O.global == GlobalMethod::kCrs2;
      const std::size_t dim1 = n_ + 1;
      nlopt::opt g(O.global == GlobalMethod::kIsres ? nlopt::GN_ISRES : nlopt::GN_CRS2_LM, static_cast<unsigned>(n_));
      // Population: enough generations for the budget (ISRES's default is 20(n+1), CRS2's 10(n+1)).
      const std::size_t pop = O.global == GlobalMethod::kIsres
                                  ? std::clamp<std::size_t>(global_budget / 4, 2 * dim1, 20 * dim1)
                                  : std::clamp<std::size_t>(global_budget / 3, dim1 + 1, 10 * dim1);
      g.set_population(static_cast<unsigned>(pop));
      report.global_result = optimize(g, global_budget, u0);
    }
    if (S_.stop || local_budget == 0 || O.local == LocalMethod::kNone) return;
    std::vector<double> start = u0;
    if (best_ < history.size()) start = unit_[best_];
    stage_ = Stage::kLocal;
    penalty_ = O.local == LocalMethod::kBobyqa;
    nlopt::opt l(O.local == LocalMethod::kCobyla ? nlopt::LN_COBYLA : nlopt::LN_BOBYQA, static_cast<unsigned>(n_));
    // Steps of a tenth of the range at first, stop below 1e-5 of it.
    l.set_initial_step(std::vector<double>(n_, 0.1));
    l.set_xtol_abs(std::vector<double>(n_, 1e-5));
    report.local_result = optimize(l, local_budget, start);
  }

  /// Takes `e` (the scenario's own parameters or a starting point, already
  /// scored) as one of this start's first candidates, in place of one of its budget.
  void seed(Evaluation e) {
    std::vector<double> u(n_);
    for (std::size_t i = 0; i < n_; ++i) u[i] = P_.to_unit(i, e.values[i]);
    cache_.emplace(e.values, history.size());
    history.push_back(std::move(e));
    unit_.push_back(std::move(u));
    if (best_ >= history.size() - 1 || better(history.back(), history[best_])) best_ = history.size() - 1;
    ++report.evaluations;
    if (budget_ > 0) --budget_;
    S_.report(history.back());
  }

  std::vector<Evaluation> history;
  StartReport report;

 private:
  std::string optimize(nlopt::opt& o, std::size_t budget, std::vector<double> x) {
    current_ = &o;
    o.set_lower_bounds(std::vector<double>(n_, 0.0));
    o.set_upper_bounds(std::vector<double>(n_, 1.0));
    o.set_min_objective(&StartRun::objective_cb, this);
    if (!penalty_ && !P_.constraints.empty())
      o.add_inequality_mconstraint(&StartRun::constraints_cb, this, std::vector<double>(P_.constraints.size(), 0.0));
    // The budget counts new candidates; points NLopt asks for again come
    // from the cache and are free (up to a bound on NLopt's own count).
    stage_limit_ = history.size() + budget;
    stage_full_ = false;
    o.set_maxeval(static_cast<int>(std::min<std::size_t>(20 * budget + 100, 2'000'000'000)));
    double f = 0;
    try {
      return result_name(o.optimize(x, f));
    } catch (const nlopt::forced_stop&) {
      return stage_full_ ? "MAXEVAL_REACHED" : "FORCED_STOP";
    } catch (const nlopt::roundoff_limited&) {
      return "ROUNDOFF_LIMITED";
    } catch (...) {
      // NLopt turns an exception in a callback into a plain failure; the
      // original is in S_.error when it came from us.
      S_.fail(std::current_exception());
      return "FAILURE";
    }
  }

  /// The history index of the candidate at u (evaluated if new).
  std::size_t at(const double* u) {
    std::vector<double> x(n_);
    std::vector<double> uu(u, u + n_);
    for (std::size_t i = 0; i < n_; ++i) {
      if (!std::isfinite(uu[i])) uu[i] = 0.5;
      x[i] = P_.to_value(i, uu[i]);
    }
    const auto it = cache_.find(x);
    if (it != cache_.end()) return it->second;
    if (S_.should_stop(!history.empty())) throw Stopped{};
    if (history.size() >= stage_limit_) {
      stage_full_ = true;
      throw Stopped{};
    }
    std::size_t sims = 0;
    Evaluation e = ev_.score(x, false, sims);
    S_.simulations += sims;
    e.start = report.start;
    e.stage = stage_;
    history.push_back(std::move(e));
    unit_.push_back(uu);
    const std::size_t idx = history.size() - 1;
    cache_.emplace(std::move(x), idx);
    if (best_ >= history.size() - 1 || better(history[idx], history[best_])) best_ = idx;
    ++report.evaluations;
    S_.report(history[idx]);
    return idx;
  }

  double value_for_nlopt(const Evaluation& e) const {
    if (!e.valid) return S_.invalid_value;
    return penalty_ ? e.objective + S_.penalty_weight * e.violation : e.objective;
  }

  // The callbacks never throw through NLopt: on a stop request or an error
  // they ask NLopt to stop (force_stop) and return finite values, so that no
  // algorithm sees the HUGE_VAL that nlopt.hpp substitutes for an exception.
  std::optional<std::size_t> point(const double* u) {
    try {
      return at(u);
    } catch (const Stopped&) {
      return std::nullopt;
    } catch (...) {
      S_.fail(std::current_exception());
    }
    return std::nullopt;
  }

  static double objective_cb(unsigned /*n*/, const double* u, double* /*grad*/, void* data) {
    auto* self = static_cast<StartRun*>(data);
    const std::optional<std::size_t> idx = self->point(u);
    if (!idx) {
      self->current_->force_stop();
      return self->S_.invalid_value;
    }
    return self->value_for_nlopt(self->history[*idx]);
  }

  static void constraints_cb(unsigned m, double* result, unsigned /*n*/, const double* u, double* /*grad*/,
                             void* data) {
    auto* self = static_cast<StartRun*>(data);
    // Normally cached: NLopt asks for f and the constraints at the same point.
    const std::optional<std::size_t> idx = self->point(u);
    const Evaluation* e = idx ? &self->history[*idx] : nullptr;
    if (!idx) self->current_->force_stop();
    for (unsigned j = 0; j < m; ++j)
      result[j] = e != nullptr && e->valid ? self->P_.constraints[j].violation(e->constraints[j]) : 1.0;
  }

  Shared& S_;
  const Prepared& P_;
  Evaluator ev_;
  std::size_t n_;
  std::size_t budget_;
  Stage stage_{Stage::kGlobal};
  bool penalty_{false};
  std::map<std::vector<double>, std::size_t> cache_;
  std::vector<std::vector<double>> unit_;  ///< u of each history entry
  std::size_t best_{static_cast<std::size_t>(-1)};
  nlopt::opt* current_{nullptr};  ///< the stage being run (for force_stop)
  std::size_t stage_limit_{0};    ///< history size at which the stage's budget is spent
  bool stage_full_{false};
};

bool converged(const std::string& r) { return r == "XTOL_REACHED" || r == "FTOL_REACHED" || r == "SUCCESS"; }

bool same_numbers(const Evaluation& a, const Evaluation& b) {
  return a.valid == b.valid && a.feasible == b.feasible && (!a.valid || a.objective == b.objective) &&
         a.constraints == b.constraints;
}

ControllerRun simulate_controller(const Scenario& sc, std::size_t index, const std::string& name) {
  ControllerRun r;
  r.result = simulate(sc, sc.controllers.at(index));
  r.metrics = compute_metrics(r.result, metrics_options(sc));
  r.result.controller = name;
  return r;
}

}  // namespace

Evaluation evaluate(const TuneProblem& problem, const std::vector<double>& values) {
  const Prepared P = detail::prepare(problem, TuneOptions{});
  if (values.size() != P.params.size())
    throw TuneError("evaluate: expected " + std::to_string(P.params.size()) + " values (got " +
                    std::to_string(values.size()) + ")");
  std::vector<double> v(values.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = P.admissible(i, values[i]);
  Evaluator ev(P);
  std::size_t sims = 0;
  Evaluation e = ev.score(v, true, sims);
  e.stage = Stage::kFinal;
  return e;
}

TuneResult tune(const TuneProblem& problem, const TuneOptions& options) {
  const Prepared P = detail::prepare(problem, options);
  Shared S(P, options);
  TuneResult R;
  R.scenario = P.base.name;
  R.controller = P.controller;
  R.controller_type = P.type;
  R.warnings = P.warnings;
  for (const detail::Resolved& r : P.params) R.parameters.push_back({r.parameter, r.type, r.original, r.original});

  // The scenario's own parameters: the reference of the comparison, and the
  // scale of what NLopt is shown for unscorable candidates and violations.
  {
    Evaluator ev(P);
    std::size_t sims = 0;
    std::vector<double> orig;
    for (const detail::Resolved& r : P.params) orig.push_back(r.original);
    R.original = ev.score(orig, true, sims);
    R.original.stage = Stage::kOriginal;
    S.simulations += sims;
    if (!R.original.valid) R.warnings.push_back("with the original parameters: " + R.original.reason);
    const double ref = R.original.valid ? std::fabs(R.original.objective) : 1.0;
    S.invalid_value = 1e6 * (1.0 + ref);
    S.penalty_weight = 100.0 * (1.0 + ref);
  }

  // The starts, on up to `jobs` threads; each start is independent of the others.
  const unsigned n_starts = options.starts;
  std::vector<std::unique_ptr<StartRun>> starts;
  for (unsigned s = 0; s < n_starts; ++s) {
    const std::size_t budget = options.evaluations / n_starts + (s < options.evaluations % n_starts ? 1 : 0);
    starts.push_back(std::make_unique<StartRun>(S, s, budget));
  }
  // The original parameters, when they lie in the bounds (and are admissible
  // integers), are start 0's first candidate: the result is never worse.
  {
    bool inside = true;
    for (std::size_t i = 0; i < P.params.size(); ++i)
      inside = inside && P.admissible(i, P.params[i].original) == P.params[i].original;
    if (inside) {
      Evaluation first = R.original;
      first.stage = Stage::kOriginal;
      first.run_objectives.clear();
      starts.front()->seed(std::move(first));
    }
  }
  // The caller's starting points, scored here in order (before any thread
  // starts, so the result does not depend on `jobs`), each the first
  // candidate of its start after the original.
  {
    Evaluator ev(P);
    const std::size_t shift = starts.front()->history.empty() ? 0 : 1;
    for (std::size_t j = 0; j < problem.starting_points.size(); ++j) {
      std::vector<double> v(P.params.size());
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = P.admissible(i, problem.starting_points[j][i]);
      std::size_t sims = 0;
      Evaluation e = ev.score(v, false, sims);
      S.simulations += sims;
      const std::size_t s = (j + shift) % n_starts;
      e.stage = Stage::kStart;
      e.start = static_cast<unsigned>(s);
      starts[s]->seed(std::move(e));
    }
  }
  unsigned threads = options.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : options.jobs;
  threads = std::min(threads, n_starts);
  std::atomic<unsigned> next{0};
  const auto worker = [&] {
    for (unsigned s = next++; s < n_starts; s = next++) {
      try {
        starts[s]->run();
      } catch (...) {
        S.fail(std::current_exception());
      }
    }
  };
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  if (S.error) std::rethrow_exception(S.error);

  // Combine in start order.
  std::optional<std::size_t> best;
  bool all_converged = true;
  for (auto& st : starts) {
    const std::size_t offset = R.history.size();
    std::optional<std::size_t> local_best;
    for (std::size_t i = 0; i < st->history.size(); ++i) {
      R.history.push_back(std::move(st->history[i]));
      const std::size_t idx = offset + i;
      if (!local_best || better(R.history[idx], R.history[*local_best])) local_best = idx;
      if (!best || better(R.history[idx], R.history[*best])) best = idx;
    }
    st->report.best = local_best;
    const std::string& last = options.local != LocalMethod::kNone ? st->report.local_result : st->report.global_result;
    all_converged = all_converged && converged(last);
    R.starts.push_back(st->report);
  }
  R.evaluations = R.history.size();
  if (S.why >= 0) R.stop = static_cast<Stop>(S.why.load());
  else R.stop = all_converged ? Stop::kConverged : Stop::kBudget;

  if (!best || !R.history[*best].valid) {
    R.status = Status::kNoValid;
    if (best) R.best = R.history[*best];
    R.simulations = S.simulations;
    R.seconds = std::chrono::duration<double>(Clock::now() - S.t0).count();
    return R;
  }
  const Evaluation& found = R.history[*best];
  R.status = found.feasible ? Status::kFeasible : Status::kInfeasible;
  for (std::size_t i = 0; i < R.parameters.size(); ++i) R.parameters[i].best = found.values[i];
  R.best_overrides = P.candidate(found.values);

  // Re-check on the written scenario: tuned.toml, loaded as `eostab run` would.
  R.tuned_toml = scenario_toml(problem.scenario_text, problem.scenario_source,
                               concat(problem.overrides, R.best_overrides));
  {
    Evaluator ev(P);
    std::size_t sims = 0;
    R.best = ev.score_text(found.values, R.tuned_toml, sims);
    S.simulations += sims;
    R.best.stage = Stage::kFinal;
    R.best.start = found.start;
    R.verified = same_numbers(R.best, found);
    if (!R.verified)
      R.warnings.push_back("re-running tuned.toml did not reproduce the search's numbers exactly (objective " +
                           detail::num(found.objective) + " in the search, " + detail::num(R.best.objective) +
                           " re-run); the re-run's are reported");
    if (R.best.valid) R.status = R.best.feasible ? Status::kFeasible : Status::kInfeasible;
    else R.status = Status::kNoValid;
  }

  // Nominal comparison (also for a robust tuning: the scenario as written).
  {
    const Scenario tuned = load_scenario_string(R.tuned_toml, problem.scenario_source);
    R.comparison.scenario = tuned;
    R.comparison.runs.push_back(simulate_controller(P.base, P.controller_index, P.controller + " original"));
    R.comparison.runs.push_back(simulate_controller(tuned, P.controller_index, P.controller + " tuned"));
    S.simulations += 2;
  }
  R.simulations = S.simulations;
  R.seconds = std::chrono::duration<double>(Clock::now() - S.t0).count();
  return R;
}

}  // namespace eostab::tune
