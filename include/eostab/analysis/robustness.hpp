// eostab: noise and delay robustness of a scenario's controllers (beyond the
// paper, docs/reproduction.md "Noise and delay"):
//  * the computation delay at which each controller's loop diverges (max |e|
//    after the transient above error_bound_rad, 0.1 rad by default, or the run
//    stopped), found by bisection with the simulator: delay_at_divergence_s,
//    not a linear delay margin (eostab margins gives PM/ω_c and the delay at
//    the limit cycle);
//  * the NDOB error D - D̂ under gyro noise, with and without the observer's
//    Q-filter (observer_rate_filter_hz).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "eostab/sim/scenario.hpp"

namespace eostab {

/// The smallest n in (lo, hi] with diverges(n), given !diverges(lo) and
/// diverges(hi), for a predicate monotone in n (false up to some n*, true from
/// it). Exact on the integers in ceil(log2(hi - lo)) evaluations; stops after
/// max_iterations (then the bracket's upper end, still diverging, is returned).
/// `iterations` receives the evaluations made.
template <class Pred>
[[nodiscard]] std::int64_t bisect_first_true(std::int64_t lo, std::int64_t hi, const Pred& diverges,
                                             int max_iterations, int& iterations) {
  iterations = 0;
  while (hi - lo > 1 && iterations < max_iterations) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    ++iterations;
    if (diverges(mid)) hi = mid;
    else lo = mid;
  }
  return hi;
}

struct DelaySearchOptions {
  double max_delay_s{0.05};      ///< the search's upper end: an added delay of at most this [s]
  double error_bound_rad{0.1};   ///< max |e| after [metrics] transient_s above this counts as diverged [rad]
  int max_iterations{40};        ///< bisection evaluations at most (the bracket needs ceil(log2(steps)))
};

/// One controller's divergence delay. The delay is the command's total delay
/// beyond the scenario's own: computation_delay_samples control periods plus
/// `steps` integration steps dt (SimOptions::added_delay_steps), so the
/// resolution (the tolerance of the bisection) is one dt.
struct DelaySearchResult {
  std::string controller;
  bool diverges_at_zero{false};  ///< the loop fails without added delay (delay_at_divergence_s = 0)
  bool found{false};             ///< a diverging delay within max_delay_s (else the loop held up to it)
  std::int64_t steps{0};         ///< the smallest diverging added delay, in dt (found)
  double delay_at_divergence_s{0};  ///< steps dt: the smallest diverging added delay [s]
  double last_stable_s{0};       ///< (steps - 1) dt: the largest added delay that held [s]
  double resolution_s{0};        ///< dt, the bisection's tolerance [s]
  int runs{0};                   ///< simulations made
  std::string why;               ///< what failed at delay_at_divergence_s: the run's message or "max |e| after ... = ..."
};

/// Bisects every controller of `sc` (validated Scenario). Deterministic; the
/// runs take the scenario's noise seed, so a noisy loop is judged on one
/// realisation. Throws OptionError for bad options (its key is the field).
[[nodiscard]] std::vector<DelaySearchResult> divergence_delays(const Scenario& sc, const DelaySearchOptions& options);

/// The NDOB error of one controller: D - D̂ over t >= [metrics] transient_s.
struct ObserverErrorRow {
  std::string controller;
  double rate_filter_hz{0};  ///< observer_rate_filter_hz of the run (0 = off)
  double rms_rad_s2{0};
  double peak_rad_s2{0};
  bool ok{true};  ///< the run finished (a failed run's figures are over its samples)
};

/// Runs every controller with an observer twice: with its own
/// observer_rate_filter_hz replaced by 0 and by `filter_hz` (> 0), and returns
/// the two rows per controller (off first). Controllers without an observer
/// (PID, observer = "none") are skipped.
[[nodiscard]] std::vector<ObserverErrorRow> observer_error_with_filter(const Scenario& sc, double filter_hz);

/// The JSON of `eostab robustness --format json` (and of the Python module's
/// robustness()): the delays, the observer rows, the definition of divergence
/// (error_bound_rad after [metrics] transient_s) and the noise settings.
[[nodiscard]] nlohmann::json robustness_json(const Scenario& sc, const std::vector<DelaySearchResult>& delays,
                                             const std::vector<ObserverErrorRow>& observer, double error_bound_rad,
                                             double gyro_noise_density_rad_s_rtHz, double noise_control_period_s);

}  // namespace eostab
