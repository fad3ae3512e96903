// eostab theory: the paper's finite-time claims checked against the law and
// the simulator (docs/theory.md).
//
// Along the law (9) the surface rate (8) is exactly
//   ṡ = ρ(ė) (D̃ − K(t) sgn s),   ρ(ė) = (p/(βq)) |ė|^(p/q−1)           (docs/theory.md, eq. T1)
// because the equivalent-control term cancels ė + G(e) ė. The paper's proof
// writes V̇ ≤ −ε|s|, dropping ρ, which is 0 at ė = 0; its implied reaching
// time |s(0)|/ε is not a bound. reaching_bound() keeps ρ through a comparison
// ODE for a lower bound y(t) of the rate towards the surface and returns a
// guaranteed upper bound on the first time s = 0. sliding_time() integrates
// the motion on s = 0 (surface 7) exactly; sliding_time_bound() is its closed
// upper bound. analyse() puts both beside the simulated times for the
// scenario's surface-(7) controllers and a grid of initial errors, and checks
// the conditions of the paper's proof.
#pragma once

#include "eostab/io/error.hpp"
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/sim/scenario.hpp"

namespace eostab::theory {

/// T_s = ∫_0^E dx / (β (x + x^gh/α))^(1/pq): the time from |e| = E to e = 0 on
/// s = 0 of surface (7), where ė = −sig(β (e + sig(e)^gh/α))^(q/p).
/// Exponents are real here (gh = g/h > 0, pq = p/q > 1) so that a test can
/// take a case integrable by hand. `from_abs_rad` > 0 gives ∫_from^E.
/// Computed by the substitution x = E u^m, m = p/(p−q), which makes the
/// integrand bounded, and 2000-panel Gauss-Legendre (3 points each).
[[nodiscard]] double sliding_time(double alpha, double beta, double gh, double pq, double e_abs_rad,
                                  double from_abs_rad = 0.0);

/// T_s <= β^(−q/p) E^(1−q/p) / (1 − q/p)  (dropping the x^(g/h) term).
[[nodiscard]] double sliding_time_bound(double beta, double pq, double e_abs_rad) noexcept;

/// The paper's implied reaching time |s(0)|/ε (from V̇ ≤ −ε|s|).
[[nodiscard]] double paper_reaching_time(double s0, double epsilon) noexcept;

/// The data of the reaching bound (all in the error coordinates e, ė).
struct ReachingInput {
  double alpha{3}, beta{5};
  int g{5}, h{3}, p{7}, q{5};
  double e0_rad{0};        ///< e(0) = x1(0) − xd(0)
  double e_dot0_rad_s{0};  ///< ė(0)
  double epsilon{1.5};     ///< ε [rad/s²]
  bool gamma_on{false};    ///< K = ε + γ(t) from gamma_from_s on (σ = 1 there), else K = ε
  double gamma_from_s{0};  ///< σ(D̂) = 1 from this time until the reach (as the run shows); K = ε before
  double f_rad_s2{0}, k_per_s{1}, n_rad_s3{0};  ///< γ(t) = F e^(−kt) + (N/k)(1 − e^(−kt))
  /// |D̃(t)| <= d0 e^(−l t) + (ddot_max/l)(1 − e^(−l t)), from D̃' = −l D̃ + Ḋ;
  /// without an observer (l = 0) |D̃| = |D| <= d0 + ddot_max t.
  double dtilde0_rad_s2{0};
  double ddot_max_rad_s3{0};
  double observer_gain_per_s{100};  ///< l, 0 = no observer
  double step_s{1e-4};              ///< RK4 step of the comparison ODE (ten times finer over its first 100 steps)
  double horizon_s{1000};           ///< give up (no bound) after this time
};

struct ReachingBound {
  bool available{false};
  std::string why;     ///< when not available: the gain condition K > D̄ fails, or the horizon
  double s0{0};        ///< s(0)
  double time_s{0};    ///< guaranteed upper bound on the first time s = 0
  double e_bound_rad{0};  ///< bound on |e| over [0, time_s] (so on |e_r|)
  double min_margin_rad_s2{0};  ///< min over [0, T] of K(t) − D̄(t)
};

/// T with (p/(βq)) ∫_0^T max(y,0)^(p/q−1) (K − D̄) dτ = |s(0)|, y the
/// comparison solution (docs/theory.md, "Reaching phase"). s(0) = 0 gives 0.
[[nodiscard]] ReachingBound reaching_bound(const ReachingInput& in);

/// The conditions of the paper's proof for one controller of a scenario.
struct Conditions {
  double dtilde0_rad_s2{0};   ///< |D̃(0)| = |D(0)| (D̂(0) = 0)
  bool f_covers{false};       ///< F >= |D̃(0)|
  bool k_le_l{false};         ///< k <= l
  bool n_nonnegative{false};  ///< N >= 0
  bool d_constant{false};     ///< Ḋ = 0 over the run
  double ddot_max_rad_s3{0};  ///< max |Ḋ| of the run (finite differences of the logged D)
  bool gain_covers{false};    ///< K(t) > |D̃(t)| at every logged tick (simulated)
  double min_gain_margin_rad_s2{0};  ///< min of K(t) − |D̃(t)| over the run
  bool ideal_loop{true};  ///< no command limit, computation or input delay, ideal sensors
  [[nodiscard]] bool all() const noexcept {
    return f_covers && k_le_l && n_nonnegative && d_constant && gain_covers && ideal_loop;
  }
};

/// One initial state, bound against simulation.
struct Case {
  double e0_rad{0};
  double e_dot0_rad_s{0};
  double s0{0};
  double paper_implied_s{0};  ///< |s(0)|/ε
  ReachingBound bound;
  bool sigma_on{false};  ///< σ = 1 at every control tick from sigma_from_s until reaching (K = ε + γ used there)
  double sigma_from_s{0};
  std::optional<double> reach_sim_s;  ///< first logged time with s(t) of the other sign or 0
  double e_r_rad{0};                  ///< e at that time
  double sliding_exact_s{0};          ///< T_s(e_r) to e = 0, exact integral
  double sliding_bound_s{0};          ///< closed-form bound at e_r
  double sliding_to_threshold_s{0};   ///< ideal time on s = 0 from e_r to |e| = threshold
  std::optional<double> sliding_sim_s;  ///< simulated: reach → first |e| <= threshold
  double total_bound_s{0};  ///< bound.time_s + sliding_time_bound(|e| bound)
  bool bound_holds{false};  ///< reach_sim_s <= bound.time_s + tolerance (or bound unavailable)
  bool paper_holds{false};  ///< reach_sim_s <= paper_implied_s + tolerance
  // What the bound rests on besides the law (the report's headline says it):
  /// No disturbance: D constant and D̃(0) = 0 (to round-off), so D̄ ≡ 0 and the
  /// comparison system is the closed loop itself; the bound then equals the
  /// simulated reach and the check compares the loop against the same closed loop.
  bool same_closed_loop{false};
  /// Ḋ ≠ 0 in the run: the bound's D̄ takes Ḋ_max from the simulated run, so it
  /// is conditional on that run (sigma_on: also on σ's switch time read from it).
  bool uses_run_ddot{false};
  double ddot_max_used_rad_s3{0};  ///< the Ḋ_max the bound took (max |Ḋ| of the run up to the reach)
};

struct ControllerTheory {
  std::string name;
  std::string type;
  Conditions conditions;
  Case nominal;            ///< the scenario's own initial state
  std::vector<Case> grid;  ///< the grid of initial errors (from rest relative to the reference)
};

struct TheoryOptions {
  /// Initial errors e0 of the grid [rad] (θ(0) = xd(0) + e0, ė(0) = 0).
  std::vector<double> grid_errors_rad{-2.0, -1.0, -0.5, -0.2, -0.05, 0.05, 0.2, 0.5, 1.0, 2.0};
  std::vector<std::string> overrides;  ///< --set, applied first
  double max_duration_s{120};          ///< cap on a grid run's simulated time
  unsigned jobs{0};
};

struct TheoryResult {
  std::string scenario;
  std::string source;
  double control_period_s{0};
  double tolerance_s{0};       ///< simulated vs bound: two control periods
  double threshold_rad{0};     ///< |e| threshold of the sliding-phase comparison
  std::vector<ControllerTheory> controllers;  ///< surface-(7) controllers only
  std::vector<std::string> skipped;           ///< other controllers, with why
  [[nodiscard]] std::size_t violations() const noexcept;  ///< cases whose bound is violated
};

/// Bad input of the theory check (exit status 2).
class TheoryError : public InputError {
 public:
  using InputError::InputError;
};

/// Runs the check: every i-nftsmc / nftsmc-fixed controller of `text`
/// (a scenario file's text), from its own initial state and each grid error,
/// simulated at the control rate (log_period_s = control_period_s).
[[nodiscard]] TheoryResult analyse(const std::string& text, const std::string& source, const TheoryOptions& options);

[[nodiscard]] nlohmann::json theory_json(const TheoryResult& r);
/// Markdown: conditions per controller, the nominal case, the grid.
[[nodiscard]] std::string theory_markdown(const TheoryResult& r, int heading_level = 2);
/// Aligned plain text for the terminal.
[[nodiscard]] std::string theory_table(const TheoryResult& r);

}  // namespace eostab::theory
