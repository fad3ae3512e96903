// eostab: the stepped-sine frequency response of the real (nonlinear,
// sampled-data) loop, what a lab's sine-sweep rig measures. At each frequency
// one simulation of the scenario with its own realism (friction, switching,
// sensors, quantisation, delay, amplifier) and the chosen input replaced by a
// sine; after a settling time the first harmonics of input and output are
// estimated over a whole number of periods on the control ticks (coherent
// sampling, HarmonicAccumulator), giving gain, phase, a coherence-like ratio
// and THD. Frequencies are independent simulations, run in parallel; the
// result does not depend on the thread count. docs/freq.md has the method.
#pragma once

#include <atomic>
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eostab/io/error.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::freq {

/// What is excited, in its own unit.
enum class Input : int {
  kReference = 0,    ///< "reference": θ_d = A sin ωt [rad] (ẋd, ẍd analytic)
  kBaseRate = 1,     ///< "base-rate": ω_base = A sin ωt [rad/s], through the bearing friction
  kDisturbance = 2,  ///< "disturbance": A sin ωt added to x2' [rad/s²]
  kPlantInput = 3,   ///< "plant-input": A sin ωt [V] added at the plant input (the loop broken at the command)
};
/// What is measured.
enum class Output : int {
  kAngle = 0,    ///< "angle": θ [rad] (inertial)
  kError = 1,    ///< "error": e = θ - θ_d [rad]
  kRate = 2,     ///< "rate": ω [rad/s] (inertial)
  kCommand = 3,  ///< "command": the controller's output u [V] (before delay and amplifier)
  kLoop = 4,     ///< "loop": -u_c [V], u_c the command at the plant input; with kPlantInput the ratio is L = -u_c/u_p
};

[[nodiscard]] const char* name(Input v) noexcept;
[[nodiscard]] const char* name(Output v) noexcept;
[[nodiscard]] const char* unit(Input v) noexcept;
[[nodiscard]] const char* unit(Output v) noexcept;
[[nodiscard]] std::optional<Input> parse_input(std::string_view s) noexcept;
[[nodiscard]] std::optional<Output> parse_output(std::string_view s) noexcept;

/// How each frequency is measured (docs/freq.md, "Stepped sine").
struct SweepSettings {
  int settle_periods{2};          ///< the settling time is at least this many periods ...
  double settle_min_s{3.0};       ///< ... and at least this long [s]
  int measure_periods{4};         ///< measured periods, at least (rounded up to even) ...
  double measure_min_s{1.0};      ///< ... covering at least this long [s]
  double settle_tolerance{0.01};  ///< |H₂ - H₁|/|H₂| of the window's two halves below this = settled
  int max_settle_doublings{2};    ///< otherwise the settling time is doubled and the point re-run, up to this often
  int harmonics{10};              ///< THD over harmonics 2..this (those below the Nyquist rate)
  bool keep_scenario_inputs{
      false};  ///< keep the scenario's disturbances, base motion and (for non-reference inputs) reference
};

/// Longest simulation one point may need (settling with its doublings plus
/// the window) [s]; requests beyond are refused before any work (about
/// 0.0007 Hz with the default settings).
inline constexpr double kMaxPointSimulated_s = 2e4;
/// The longest simulation a point at `f_hz` may need with `settings`: the
/// settling with all its doublings plus the measured periods [s].
[[nodiscard]] double point_simulated_s(double f_hz, const SweepSettings& settings) noexcept;
/// Most frequencies of one request, and most amplitudes.
inline constexpr int kMaxFrequencies = 1000;
inline constexpr std::size_t kMaxAmplitudes = 16;

enum class PointStatus : int {
  kOk = 0,
  kUnsettled = 1,  ///< measured, but the two halves still differed by more than settle_tolerance
  kDiverged = 2,   ///< the simulation diverged: no estimate (the sweep goes on)
};
[[nodiscard]] const char* name(PointStatus s) noexcept;

struct FrequencyPoint {
  double requested_hz{0};
  double frequency_hz{0};                  ///< the measured frequency K/(N T): a whole number of periods in N ticks
  std::complex<double> input{}, output{};  ///< first-harmonic phasors (HarmonicAccumulator convention)
  double gain_db{0};                       ///< 20 log10 |output/input|
  double phase_deg{0};                     ///< arg(output/input), unwrapped across frequency by stepped_sine()
  double coherence{0};                     ///< output: first-harmonic power / AC power
  double thd{0};                           ///< output: total harmonic distortion (ratio, not %)
  double settle_s{0};                      ///< settling time used [s]
  std::int64_t periods{0};                 ///< K
  std::int64_t samples{0};                 ///< N control ticks
  double settle_change{0};                 ///< |H₂ - H₁|/|H₂|
  int runs{0};                             ///< simulations this point took
  PointStatus status{PointStatus::kOk};
  std::string message;  ///< why, when not kOk
  [[nodiscard]] bool valid() const noexcept { return status != PointStatus::kDiverged; }
  [[nodiscard]] std::complex<double> ratio() const noexcept { return output / input; }
};

/// One stepped-sine measurement (one controller, one amplitude). Throws
/// OptionError for a frequency outside (0, Nyquist of the control
/// rate), a non-finite or zero amplitude, or bad settings.
[[nodiscard]] FrequencyPoint measure_frequency(const Scenario& sc, const ControllerSpec& controller, Input input,
                                               Output output, double amplitude, double frequency_hz,
                                               const SweepSettings& settings);

/// The scenario one frequency is simulated with (the input replaced by the
/// sine, initial state zero, the trace logged only at the ends, duration_s =
/// `ticks` control periods). Exposed for tests and for users who want to look
/// at one point in the time domain (`eostab run` of this scenario).
[[nodiscard]] Scenario excitation_scenario(const Scenario& sc, Input input, double amplitude, double frequency_hz,
                                           std::int64_t ticks, bool keep_scenario_inputs);

struct FrequencyResponse {
  std::string controller;
  double amplitude{0};
  std::vector<FrequencyPoint> points;     ///< in the requested order, phases unwrapped
  std::vector<FrequencyPoint> isolation;  ///< measured exactly at SteppedSineRequest::isolation_hz (base-rate)
};

struct SteppedSineRequest {
  Input input{Input::kReference};
  Output output{Output::kAngle};
  std::vector<double> frequencies_hz;  ///< increasing
  std::vector<double> amplitudes{1e-2};
  std::vector<std::string> controllers;  ///< names; empty = every controller of the scenario
  std::vector<double> isolation_hz;      ///< extra frequencies measured exactly (used for base-rate isolation)
  SweepSettings settings{};
  unsigned jobs{0};  ///< 0 = one thread per core
  /// Stop hook (may be null): once set, the points not yet started are
  /// skipped and stepped_sine() throws RunCancelled. The points measured are
  /// the same with or without it.
  const std::atomic<bool>* cancel{nullptr};
  /// Counts the points measured so far (may be null), for a progress display.
  std::atomic<std::size_t>* points_done{nullptr};
};

/// The integration steps a request may run (every point of every amplitude
/// and controller at its longest, point_simulated_s), for io::check_estimate().
[[nodiscard]] std::uint64_t simulated_steps(const Scenario& sc, const SteppedSineRequest& request);

/// Throws OptionError (eostab/io/error.hpp) when a request cannot be run on
/// this scenario: frequencies outside (0, Nyquist) or not increasing, bad
/// amplitudes or settings, unknown controllers. Its key is the request's field
/// ("frequencies_hz", "amplitudes", "isolation_hz", "controllers", "output",
/// "settings.harmonics", ...), which the command line maps to its flag.
void validate(const Scenario& sc, const SteppedSineRequest& request);

/// The Nyquist rate of the scenario's control loop [Hz].
[[nodiscard]] double nyquist_hz(const Scenario& sc);

/// `points` frequencies log-spaced from from_hz to to_hz, each in (0,
/// nyquist_hz); OptionError at "from_hz", "to_hz" or "points" otherwise.
[[nodiscard]] std::vector<double> log_grid(double from_hz, double to_hz, int points, double nyquist_hz);

/// Every (controller, amplitude) response, controller-major in the scenario's
/// order, amplitudes in the requested order. Independent of request.jobs.
[[nodiscard]] std::vector<FrequencyResponse> stepped_sine(const Scenario& sc, const SteppedSineRequest& request);

/// n frequencies log-spaced from f1 to f2 inclusive (n = 1: f1).
[[nodiscard]] std::vector<double> log_spaced(double f1_hz, double f2_hz, int n);
/// Unwraps phase_deg across the valid points in order (jumps > 180° removed);
/// the first valid phase stays in (-180, 180].
void unwrap_phases(std::vector<FrequencyPoint>& points);

/// Figures derived from one response (docs/freq.md, "Derived figures").
struct DerivedFigures {
  // Any pair: the largest gain.
  std::optional<double> peak_gain_db, peak_gain_hz;
  // reference -> angle (tracking): the first frequency where the gain falls 3 dB
  // below its value at the lowest measured frequency (MATLAB bandwidth() with
  // that value for the DC gain), log-linear interpolation.
  std::optional<double> bandwidth_hz;
  std::optional<double> low_frequency_gain_db;
  // reference -> error: S = E/R (e = θ - θ_d = -S θ_d): max |S| and where; the
  // first frequency where |S| reaches 1 (0 dB) from below.
  std::optional<double> peak_sensitivity, peak_sensitivity_db, peak_sensitivity_hz, sensitivity_crossover_hz;
  // base-rate: isolation 20 log10 |ω/ω_base| at SteppedSineRequest::isolation_hz
  // (angle or error output: |jω θ/ω_base|; the command output has none).
  struct Isolation {
    double frequency_hz{0};
    std::optional<double> isolation_db;
    double coherence{0};
    PointStatus status{PointStatus::kOk};
    std::string message;
  };
  std::vector<Isolation> isolation;
};
[[nodiscard]] DerivedFigures derive_figures(const FrequencyResponse& response, Input input, Output output);

}  // namespace eostab::freq
