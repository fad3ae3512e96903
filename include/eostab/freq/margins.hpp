// eostab: stability margins of each controller on the scenario's real loop.
//
//  * Gain margin: the factor on the true plant gain b at which the loop
//    diverges or goes into a limit cycle, bisected with the simulator.
//  * Delay at the limit cycle: the added computation delay (a multiple of the
//    integration step dt) at which it does, bisected the same way (for a
//    switching law the chattering's limit cycle rising above the probe's
//    floor, 1e-5 rad by default; for a linear loop its instability).
//  * Classical gain and phase margins from a stepped sine of the loop broken
//    at the command, L = -u_c/u_p (the injection at the plant input), where
//    the loop is linear enough (coherence at the crossover above a threshold),
//    and PM/ω_c, the delay that would close the phase margin of that linear loop.
//
// "Diverges or goes into a limit cycle" is measured by a probe run (a small
// reference step, docs/freq.md): the AC RMS of the error e - ē in the last
// third of the run against the middle third. docs/freq.md gives the method.
#pragma once

#include <atomic>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eostab/freq/stepped_sine.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::freq {

/// The scenario with the true plant gain b scaled by `factor`. Today b =
/// Ku Km/(J R) and a = -Km Ce/(J R) does not depend on Ku, so scaling the
/// amplifier gain Ku scales b alone, exactly. The one place margins scale b.
[[nodiscard]] Scenario scale_plant_gain(const Scenario& sc, double factor);

struct ProbeSettings {
  double step_rad{0.01};        ///< reference step of the probe run [rad]
  double duration_s{12.0};      ///< probe length; thirds: settle, window 1, window 2 [s]
  double sustain_ratio{0.9};    ///< RMS₂ >= ratio RMS₁: not decaying (limit cycle or growth)
  double floor_fraction{1e-3};  ///< RMS₂ below this fraction of the step counts as at rest
};

enum class Verdict : int {
  kStable = 0,     ///< decayed (RMS₂ < ratio RMS₁) or at rest (RMS₂ < floor)
  kDiverged = 1,   ///< the simulator stopped it (|θ| beyond the bound or non-finite)
  kGrowing = 2,    ///< RMS₂ >= RMS₁ above the floor
  kSustained = 3,  ///< ratio RMS₁ <= RMS₂ < RMS₁ above the floor: a limit cycle
};
[[nodiscard]] const char* name(Verdict v) noexcept;
[[nodiscard]] constexpr bool unstable(Verdict v) noexcept { return v != Verdict::kStable; }

struct ProbeResult {
  Verdict verdict{Verdict::kStable};
  double rms_window1_rad{0}, rms_window2_rad{0};  ///< AC RMS of e over the two windows
  std::string message;                            ///< the simulator's message when diverged
};

/// One probe run with the plant gain scaled by gain_factor and
/// added_delay_steps integration steps of extra command delay.
[[nodiscard]] ProbeResult probe_stability(const Scenario& sc, const ControllerSpec& c, const ProbeSettings& probe,
                                          double gain_factor = 1.0, std::int64_t added_delay_steps = 0);

enum class SearchStatus : int {
  kFound = 0,            ///< bracketed: stable at `lower`, not at `upper`
  kBeyondMax = 1,        ///< still stable at the search limit
  kUnstableNominal = 2,  ///< not stable as given (factor 1, no added delay)
};
[[nodiscard]] const char* name(SearchStatus s) noexcept;

struct GainMargin {
  SearchStatus status{SearchStatus::kFound};
  double factor{0};           ///< sqrt(lower upper) when found
  double lower{0}, upper{0};  ///< stable at lower, `verdict` at upper
  Verdict verdict{Verdict::kStable};
  int runs{0};
};

/// The smallest added delay at which the probe is not stable (diverged,
/// growing, or a sustained limit cycle: RMS₂ >= sustain_ratio RMS₁ and RMS₂ >=
/// floor_fraction |step|). Not a linear delay margin: for a switching law it is
/// where the chattering's amplitude crosses the floor.
struct DelayAtLimitCycle {
  SearchStatus status{SearchStatus::kFound};
  double seconds{0};              ///< delay_at_limit_cycle_s: (lower + upper)/2 when found [s]
  double lower_s{0}, upper_s{0};  ///< stable with lower_s added, `verdict` with upper_s
  std::int64_t lower_steps{0}, upper_steps{0};
  double resolution_s{0};  ///< dt
  Verdict verdict{Verdict::kStable};
  int runs{0};
};

/// The probe at one added delay: how large the limit cycle is. A switching law
/// has no sharp delay boundary: its chattering grows with the delay, and
/// delay_at_limit_cycle_s is only where it crosses the floor.
struct LimitCyclePoint {
  double added_delay_s{0};  ///< a whole number of dt [s]
  double rms_rad{0};        ///< RMS₂: AC RMS of e over the probe's last third [rad] (0 when diverged: not measured)
  Verdict verdict{Verdict::kStable};
};

/// Classical margins from the measured L = -u_c/u_p.
struct ClassicalMargins {
  std::optional<double> gain_margin_db, gain_margin_factor, phase_crossover_hz;  ///< upper (|L| < 1 at -180°)
  std::optional<double> lower_gain_margin_factor, lower_phase_crossover_hz;      ///< |L| > 1 at -180° (gain reduction)
  std::optional<double> phase_margin_deg, gain_crossover_hz;
  std::optional<double> pm_over_wc_s;  ///< PM/ω_c [s]: the delay that closes the phase margin of the linear loop
  std::vector<std::string> notes;    ///< why a margin is not given (nonlinear, no crossover in range)
  std::vector<FrequencyPoint> loop;  ///< the measured L, coarse grid and refinements, by frequency
};

/// The floor and ceilings of a request (validate() refuses beyond them).
inline constexpr double kMinGainTolerance = 1e-9;  ///< gain bisection: upper/lower - 1 below this is not asked for
inline constexpr double kMaxGainFactor = 1e6;      ///< the gain search's ceiling
inline constexpr double kMaxProbeStepRad = 3.141592653589793;  ///< |probe.step_rad|: a probe, not a slew
inline constexpr std::size_t kMaxAmplitudeDelays = 64;          ///< amplitude_delays_s: probe runs per controller
// probe.duration_s: at most kMaxPointSimulated_s (eostab/freq/stepped_sine.hpp), like one point of a sweep.

struct MarginsRequest {
  ProbeSettings probe{};
  double max_gain_factor{1000.0};
  double gain_tolerance{1e-3};  ///< bisect until upper/lower - 1 < this
  double max_delay_s{1.0};
  bool loop_sweep{true};
  std::vector<double> loop_frequencies_hz;  ///< empty: 40 log-spaced from 0.1 Hz to 0.45 of the control rate
  double injection_V{1.0};                  ///< amplitude injected at the plant input [V]
  double coherence_threshold{0.95};         ///< a crossover's margin is given when both neighbours are above it
  int refinements{2};                       ///< measurements at the interpolated crossing, per crossing
  SweepSettings sweep{};
  std::vector<std::string> controllers;  ///< names; empty = every controller
  /// Added delays [s] at which to record the limit cycle's amplitude (each a
  /// probe run, rounded to dt; at most kMaxAmplitudeDelays, each in [0, max_delay_s]); empty = none.
  std::vector<double> amplitude_delays_s;
  unsigned jobs{0};
  /// Stop hook (may be null): once set, no further probe run or loop
  /// measurement starts and margins() throws RunCancelled. The results are
  /// the same with or without it.
  const std::atomic<bool>* cancel{nullptr};
};

struct ControllerMargins {
  std::string controller;
  GainMargin gain;
  DelayAtLimitCycle delay_at_limit_cycle;
  ClassicalMargins classical;
  bool loop_measured{false};
  std::vector<LimitCyclePoint> limit_cycle;  ///< one per request.amplitude_delays_s, in its order
};

/// Throws OptionError for bad settings (its key is the field: "probe.step_rad", "gain_tolerance", ...).
void validate(const Scenario& sc, const MarginsRequest& request);

/// The integration steps margins() may run for `request` (an upper bound:
/// every bracket doubling and bisection step, the loop sweep's longest points),
/// for io::check_estimate() before any work.
[[nodiscard]] io::Estimate estimate(const Scenario& sc, const MarginsRequest& request);

/// The probe at each of request.amplitude_delays_s (rounded to dt) for one
/// controller: the limit cycle's RMS against the added delay. margins() fills
/// ControllerMargins::limit_cycle with it.
[[nodiscard]] std::vector<LimitCyclePoint> limit_cycle_amplitude(const Scenario& sc, const ControllerSpec& c,
                                                                 const MarginsRequest& request);

/// Every requested controller's margins, in the scenario's order; independent of jobs.
[[nodiscard]] std::vector<ControllerMargins> margins(const Scenario& sc, const MarginsRequest& request);

/// The classical margins of a measured loop response (points by increasing
/// frequency, phases unwrapped); `refine(f)` measures one more point (may be
/// empty: no refinement). Exposed for tests.
[[nodiscard]] ClassicalMargins classical_margins(std::vector<FrequencyPoint> loop, double coherence_threshold,
                                                 int refinements, const std::function<FrequencyPoint(double)>& refine);

}  // namespace eostab::freq
