// eostab theory: the bounds against the simulator, for the scenario's own
// initial state and a grid of initial errors, and the proof's conditions
// (docs/theory.md). The reports (JSON, Markdown, text) are in report.cpp.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include <charconv>

#include "eostab/sim/simulator.hpp"
#include "eostab/theory/theory.hpp"

namespace eostab::theory {

std::size_t TheoryResult::violations() const noexcept {
  std::size_t n = 0;
  for (const ControllerTheory& c : controllers) {
    n += c.nominal.bound_holds ? 0 : 1;
    for (const Case& k : c.grid) n += k.bound_holds ? 0 : 1;
  }
  return n;
}

namespace {

/// D is constant (and D̃(0) zero) when it changes by less than this, relative:
/// the round-off of D = ẋ2 − a x2 − b u recomputed from the state.
constexpr double kRoundOffRelative = 1e-9;

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// What one simulation shows about one initial state.
struct Observed {
  bool reached{false};
  double reach_s{0};
  double e_r{0};
  bool sigma_on{true};
  double sigma_from_s{0};  ///< σ = 1 at every tick from here until the reach
  std::optional<double> converged_s;  ///< first |e| <= threshold after reaching
  double dtilde0{0};
  double ddot_max{0};      ///< max |Ḋ| up to the reach
  double ddot_max_all{0};  ///< max |Ḋ| over the whole run
  bool d_constant{true};
  double min_gain_margin{HUGE_VAL};
  bool diverged{false};
  std::string message;
};

Observed observe(const Scenario& sc, const ControllerSpec& c, double threshold) {
  Observed o;
  const SimResult r = simulate(sc, c);
  const Trace& T = r.trace;
  o.diverged = r.diverged;
  o.message = r.message;
  if (T.empty()) return o;
  const auto& np = c.params.nftsmc;
  const bool tv = c.params.kind == core::ControllerKind::kINftsmc;
  const double s0 = T.s[0];
  const std::size_t n = T.size();
  std::size_t reach = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (s0 == 0.0 || T.s[i] == 0.0 || (T.s[i] > 0) != (s0 > 0)) {
      reach = i;
      break;
    }
  }
  o.reached = reach < n;
  if (o.reached) {
    o.reach_s = T.t_s[reach];
    o.e_r = T.error_rad[reach];
    for (std::size_t i = reach; i < n; ++i)
      if (std::fabs(T.error_rad[i]) <= threshold) {
        o.converged_s = T.t_s[i];
        break;
      }
  }
  const std::size_t upto = o.reached ? reach : n;
  o.dtilde0 = std::fabs(T.d[0] - T.d_hat[0]);
  for (std::size_t i = 1; i < n; ++i) {
    const double dd = std::fabs(T.d[i] - T.d[i - 1]) / (T.t_s[i] - T.t_s[i - 1]);
    if (i <= upto) o.ddot_max = std::max(o.ddot_max, dd);
    o.ddot_max_all = std::max(o.ddot_max_all, dd);
    // constant up to the round-off of D = ẋ2 − a x2 − b u recomputed from the state
    if (std::fabs(T.d[i] - T.d[0]) > kRoundOffRelative * (1.0 + std::fabs(T.d[0]))) o.d_constant = false;
    // σ(D̂) of eq. (10) as the controller computed it, from the logged D̂
    const bool sigma = tv && (T.d_hat[i] > np.sigma_threshold || T.d_hat[i] < -np.sigma_threshold);
    if (i < upto && !sigma) o.sigma_from_s = T.t_s[i] + (T.t_s[i] - T.t_s[i - 1]);
    const double K = np.epsilon + (sigma ? T.gamma[i] : 0.0);
    o.min_gain_margin = std::min(o.min_gain_margin, K - std::fabs(T.d[i] - T.d_hat[i]));
  }
  // σ = 1 only on the last tick before the reach (or never): no γ in the bound
  if (!tv || (o.reached ? o.sigma_from_s >= o.reach_s : o.sigma_from_s >= T.t_s.back())) o.sigma_on = false;
  return o;
}

ReachingInput input_for(const ControllerSpec& c, double e0, double ed0) {
  const auto& np = c.params.nftsmc;
  ReachingInput in;
  in.alpha = np.alpha;
  in.beta = np.beta;
  in.g = np.g;
  in.h = np.h;
  in.p = np.p;
  in.q = np.q;
  in.e0_rad = e0;
  in.e_dot0_rad_s = ed0;
  in.epsilon = np.epsilon;
  in.f_rad_s2 = np.f_rad_s2;
  in.k_per_s = np.k_per_s;
  in.n_rad_s3 = np.n_rad_s3;
  in.observer_gain_per_s = c.params.use_observer ? c.params.observer.gain_per_s : 0.0;
  return in;
}

struct Job {
  std::size_t controller;
  double e0;       ///< grid error (ignored for the nominal case)
  bool nominal;
  Case result;
  Observed observed;
};

Case run_case(const std::string& text, const std::string& source, const std::vector<std::string>& base_over,
              std::size_t ci, bool nominal, double e0_grid, const TheoryOptions& opt, double tolerance,
              Observed& o) {
  const Scenario sc0 = load_scenario_string(text, source, base_over);
  const core::Reference<double> r0 = sc0.reference.at(0.0);
  std::vector<std::string> over = base_over;
  if (!nominal) {
    over.push_back("plant.initial_angle_rad=" + shortest(r0.theta_rad + e0_grid));
    over.push_back("plant.initial_rate_rad_s=" + shortest(r0.omega_rad_s));
  }
  Scenario sc = load_scenario_string(text, source, over);
  const ControllerSpec& c = sc.controllers.at(ci);
  Case k;
  k.e0_rad = sc.initial_angle_rad - r0.theta_rad;
  k.e_dot0_rad_s = sc.initial_rate_rad_s - r0.omega_rad_s;
  const double thr = sc.metrics.convergence_threshold_rad;
  const auto& np = c.params.nftsmc;
  const double gh = static_cast<double>(np.g) / np.h;
  const double pq = static_cast<double>(np.p) / np.q;

  double duration = std::max(sc.duration_s, 10.0);
  for (int attempt = 0; attempt < 8; ++attempt) {
    sc.duration_s = std::min(duration, opt.max_duration_s);
    o = observe(sc, c, thr);
    ReachingInput in = input_for(c, k.e0_rad, k.e_dot0_rad_s);
    in.gamma_on = o.sigma_on;
    in.gamma_from_s = o.sigma_from_s;
    in.dtilde0_rad_s2 = o.dtilde0;
    in.ddot_max_rad_s3 = o.ddot_max;
    in.horizon_s = std::max(opt.max_duration_s, 10.0);
    k.bound = reaching_bound(in);
    k.sigma_on = o.sigma_on;
    k.sigma_from_s = o.sigma_from_s;
    const double want = k.bound.available
                            ? 1.5 * (k.bound.time_s + sliding_time_bound(np.beta, pq, k.bound.e_bound_rad)) + 1.0
                            : opt.max_duration_s;
    if ((o.reached && o.converged_s) || o.diverged || sc.duration_s >= opt.max_duration_s || want <= sc.duration_s)
      break;
    duration = std::min(want, 2.0 * sc.duration_s);  // longer runs only as far as needed
  }
  k.s0 = k.bound.s0;
  k.paper_implied_s = paper_reaching_time(k.s0, np.epsilon);
  if (o.reached) {
    k.reach_sim_s = o.reach_s;
    k.e_r_rad = o.e_r;
    const double er = std::fabs(o.e_r);
    k.sliding_exact_s = sliding_time(np.alpha, np.beta, gh, pq, er);
    k.sliding_bound_s = sliding_time_bound(np.beta, pq, er);
    k.sliding_to_threshold_s = sliding_time(np.alpha, np.beta, gh, pq, er, thr);
    if (o.converged_s) k.sliding_sim_s = *o.converged_s - o.reach_s;
  }
  if (k.bound.available) k.total_bound_s = k.bound.time_s + sliding_time_bound(np.beta, pq, k.bound.e_bound_rad);
  // The bound holds when the simulation reached s = 0 no later than it (within
  // the sampling tolerance), or when the simulated run is longer than the
  // bound and never reached it (then it is violated).
  if (!k.bound.available) k.bound_holds = true;  // nothing claimed
  else if (o.reached) k.bound_holds = o.reach_s <= k.bound.time_s + tolerance;
  else k.bound_holds = sc.duration_s < k.bound.time_s;  // not simulated long enough to tell
  k.paper_holds = o.reached && o.reach_s <= k.paper_implied_s + tolerance;
  k.ddot_max_used_rad_s3 = o.ddot_max;
  k.uses_run_ddot = !o.d_constant;
  k.same_closed_loop = o.d_constant && o.dtilde0 <= kRoundOffRelative;
  return k;
}

}  // namespace

TheoryResult analyse(const std::string& text, const std::string& source, const TheoryOptions& opt) {
  for (double e : opt.grid_errors_rad)
    if (!std::isfinite(e) || std::fabs(e) > 100.0)
      throw TheoryError("--errors: each initial error must be finite and within ±100 rad (got " + shortest(e) + ")");
  if (opt.grid_errors_rad.size() > 64)
    throw TheoryError("--errors: at most 64 initial errors (got " + std::to_string(opt.grid_errors_rad.size()) + ")");
  if (!(opt.max_duration_s > 0) || opt.max_duration_s > 3600)
    throw TheoryError("--max-duration: expected 0 < S <= 3600 (got " + shortest(opt.max_duration_s) + ")");
  const Scenario base = load_scenario_string(text, source, opt.overrides);
  TheoryResult R;
  R.scenario = base.name;
  R.source = source;
  R.control_period_s = base.simulation.control_period_s;
  R.tolerance_s = 2.0 * base.simulation.control_period_s;
  R.threshold_rad = base.metrics.convergence_threshold_rad;
  std::vector<std::string> over = opt.overrides;
  over.push_back("simulation.log_period_s=" + shortest(base.simulation.control_period_s));  // every control tick
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < base.controllers.size(); ++i) {
    const ControllerSpec& c = base.controllers[i];
    if (c.type == "i-nftsmc" || c.type == "nftsmc-fixed") chosen.push_back(i);
    else R.skipped.push_back(c.name + " (" + c.type + "): not the surface (7) and law (9) the proof is about");
  }
  std::vector<Job> jobs;
  for (std::size_t ci : chosen) {
    jobs.push_back({ci, 0.0, true, {}, {}});
    for (double e : opt.grid_errors_rad) jobs.push_back({ci, e, false, {}, {}});
  }
  unsigned threads = opt.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : opt.jobs;
  threads = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(jobs.size())));
  std::atomic<std::size_t> next{0};
  std::exception_ptr err;
  std::mutex mu;
  const auto worker = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      try {
        jobs[j].result = run_case(text, source, over, jobs[j].controller, jobs[j].nominal, jobs[j].e0, opt, R.tolerance_s,
                                  jobs[j].observed);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mu);
        if (!err) err = std::current_exception();
      }
    }
  };
  if (threads <= 1 || jobs.size() <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  if (err) std::rethrow_exception(err);

  for (std::size_t ci : chosen) {
    const ControllerSpec& c = base.controllers[ci];
    ControllerTheory T;
    T.name = c.name;
    T.type = c.type;
    const Observed* nominal = nullptr;
    for (const Job& j : jobs) {
      if (j.controller != ci) continue;
      if (j.nominal) {
        T.nominal = j.result;
        nominal = &j.observed;
      } else {
        T.grid.push_back(j.result);
      }
    }
    // The proof's conditions, on the nominal run (the scenario's own initial
    // state, simulated at least until the error converged or the bound's time).
    const Observed& o = *nominal;
    const Scenario sc = load_scenario_string(text, source, over);
    const auto& np = c.params.nftsmc;
    const bool tv = c.type == "i-nftsmc";
    Conditions& k = T.conditions;
    k.dtilde0_rad_s2 = o.dtilde0;
    k.f_covers = tv ? np.f_rad_s2 >= o.dtilde0 : np.epsilon >= o.dtilde0;
    k.k_le_l = !tv || !c.params.use_observer || np.k_per_s <= c.params.observer.gain_per_s;
    k.n_nonnegative = !tv || np.n_rad_s3 >= 0;
    k.d_constant = o.d_constant;
    k.ddot_max_rad_s3 = o.ddot_max_all;
    k.min_gain_margin_rad_s2 = o.min_gain_margin;
    k.gain_covers = o.min_gain_margin > 0;
    k.ideal_loop = !sc.actuator.enabled() && c.params.output_limit_V == 0 && sc.simulation.computation_delay_samples == 0 &&
                   sc.actual.input_delay_s == 0 && !sc.sensors.enabled();
    R.controllers.push_back(std::move(T));
  }
  return R;
}

}  // namespace eostab::theory
