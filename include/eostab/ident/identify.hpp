// eostab: system identification of the gimbal axis from recorded logs
// (docs/identify.md). The model is the axis of eq. (1)-(2) as a log sees it,
//
//   θ' = ω,   ω' = a ω + b u(t - τ) - f(ω) + d0,
//   f(ω) = c tanh(ω/φ)                                  (coulomb)
//   f(ω) = (c + (s - c) e^(-(ω/ωs)²)) tanh(ω/φ)          (coulomb-stribeck)
//
// with the logged command u held between samples (zero-order hold), a pure
// input delay τ, a constant acceleration d0 (imbalance) and φ a fixed
// smoothing rate (the kink of sgn(ω) has no derivative). A log identifies a
// and b, not R, Km, Ce, Ku and J separately: a = -(Km Ce/R + Bv)/J (viscous
// friction is part of a), b = Ku Km/(J R); friction and d0 are accelerations.
//
// Method: an equation-error linear least-squares estimate (the windowed finite
// difference of the measured rate regressed on the model's terms, a grid over
// whole-sample delays) starts a nonlinear least-squares output-error fit
// (Ceres Solver, Levenberg-Marquardt): the model's rate (and/or angle) is
// simulated from the logged command and compared with the measurement, so that
// rate noise does not bias a. With a delay, the fit is profiled over every
// whole-sample delay (τ held) and refined with τ free from the best profile
// points (multistart), so it never ends worse than the best fit at τ = 0.
// Standard errors come from the covariance at the solution with the residuals
// scaled by the estimated noise σ, both as if the residuals were white and
// corrected for their autocorrelation (Newey-West, which the summary leads with).
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

namespace eostab::ident {

enum class FrictionForm : int {
  kNone = 0,             ///< "none"
  kCoulomb = 1,          ///< "coulomb": c tanh(ω/φ)
  kCoulombStribeck = 2,  ///< "coulomb-stribeck": (c + (s - c) e^(-(ω/ωs)²)) tanh(ω/φ)
};

enum class FitOutput : int {
  kAuto = 0,   ///< the rate when the logs have it, else the angle
  kRate = 1,   ///< "rate"
  kAngle = 2,  ///< "angle"
  kBoth = 3,   ///< "both", each channel weighted by 1/σ of its own residuals
};

/// One recorded experiment in SI units, sampled uniformly (the sample period
/// is the mean spacing; spacings may deviate from it by max_jitter at most).
struct LogData {
  std::string source;                ///< file name, for messages and outputs
  std::vector<double> t_s;           ///< strictly increasing
  std::vector<double> u_V;           ///< the command applied from this sample to the next
  std::vector<double> omega_rad_s;   ///< measured rate, or empty
  std::vector<double> theta_rad;     ///< measured angle, or empty
  std::vector<int> lines;            ///< file line of each row (1-based), or empty
  std::string time_column{"t_s"};    ///< column names, for messages
  std::string command_column{"u_V"};
  std::string rate_column{"omega_rad_s"};
  std::string angle_column{"theta_rad"};
  bool validation_only{false};       ///< used for validation only (its initial state is still estimated)
};

/// How the delay is searched (with IdentOptions::delay).
enum class DelaySearch : int {
  kProfile = 0,  ///< "profile": τ held at every whole-sample delay, then refined with τ free from the best (default)
  kLocal = 1,    ///< "local": one local fit from the equation-error start (faster; may end at a local minimum)
};

/// The upper limit of IdentOptions::inertia_kg_m2 (a gimbal's load is far below it).
inline constexpr double kMaxInertia_kg_m2 = 1e6;

struct IdentOptions {
  FrictionForm friction{FrictionForm::kCoulomb};
  bool offset{false};                       ///< estimate d0
  bool delay{false};                        ///< estimate τ
  double delay_max_s{0.05};                 ///< τ in [0, delay_max_s]
  double smoothing_rad_s{1e-3};             ///< φ of tanh(ω/φ)
  double estimation_fraction{0.7};          ///< leading part of each estimation log used for estimation (1 = all)
  FitOutput fit{FitOutput::kAuto};
  std::optional<double> inertia_kg_m2;      ///< J, for the physical forms
  int max_iterations{200};
  double max_jitter{0.01};                  ///< tolerated relative deviation of a spacing from the sample period
  int substeps{0};                          ///< RK4 steps per sample interval; 0 = chosen from the dynamics
  DelaySearch delay_search{DelaySearch::kProfile};
  /// A known actuator saturation [V]: the simulation holds the command within
  /// ±saturation_V, and the samples a saturated command reaches are left out of the fit.
  std::optional<double> saturation_V;
  /// Without saturation_V: look for a response that stops following the
  /// command beyond some |u| (a flat rate against a moving command) and, when
  /// found, treat that level as the saturation (with a warning).
  bool detect_saturation{true};
  /// The logs' time unit was stated: an implausible sample period then only warns.
  bool time_unit_given{false};
  /// Stop hook (may be null): once set, no further solver run starts and
  /// identify() throws RunCancelled. The result is the same with or without it.
  const std::atomic<bool>* cancel{nullptr};
};

/// Checks options; throws ScenarioError naming the flag ("--delay-max: ...").
void validate(const IdentOptions& options);

/// One identified quantity.
struct Estimate {
  std::string key;   ///< "a_per_s", "b_rad_s2_per_V", "coulomb_rad_s2", "static_rad_s2",
                     ///< "stribeck_velocity_rad_s", "offset_rad_s2", "delay_s"
  std::string unit;  ///< "1/s", ...
  double value{0};
  double std{0};     ///< standard error with white residuals (from the Gauss-Newton covariance)
  /// Standard error corrected for the residuals' autocorrelation (Newey-West);
  /// the one the summary leads with.
  double std_hac{0};
  bool at_bound{false};  ///< the solution sits on a bound: std is not a standard error there
};

/// One point of the delay profile: the best fit with τ held at delay_s.
struct DelayProfilePoint {
  double delay_s{0};
  double cost{0};      ///< 0.5 Σ (r/σ0)², σ0 the first noise guess (the same weights at every point)
  int iterations{0};
};

/// The search over the delay (IdentOptions::delay, DelaySearch::kProfile).
struct DelayProfile {
  bool computed{false};
  double sample_period_s{0};
  std::vector<DelayProfilePoint> points;  ///< every whole-sample delay 0, T, ..., <= delay_max
  std::size_t best{0};                    ///< index of the lowest point
  std::vector<double> starts_s;           ///< where the refinement with τ free started
  std::vector<double> refined_s;          ///< where each refinement ended
  std::vector<double> refined_cost;
  double delay_s{0};                      ///< the result
  double cost{0};                         ///< its cost (<= every point's, <= the cost at τ = 0)
};

/// The command's saturation, given or detected.
struct SaturationFound {
  double level_V{0};
  bool detected{false};         ///< from the data (else --saturation-V)
  double masked_fraction{0};    ///< of the estimation samples, left out of the fit
  double residual_drop{0};      ///< detected: the equation-error residual's fall with the command held there (0.6 = 60 %)
};

/// The fit of one log.
struct LogFit {
  std::string source;
  bool validation_only{false};
  double sample_period_s{0};
  std::size_t first{0};  ///< first simulated sample (the delay's history comes before it)
  std::size_t split{0};  ///< estimation samples are [first, split), validation [split, size)
  double omega0_rad_s{0};  ///< estimated ω at `first`
  double theta0_rad{0};    ///< estimated θ at `first` (angle fits), else the measured one
  /// Fit percentages 100 (1 - ‖y - ŷ‖/‖y - mean y‖) on each part and channel (NaN: not available).
  double estimation_rate_pct{0}, validation_rate_pct{0}, estimation_angle_pct{0}, validation_angle_pct{0};
  std::vector<double> t_s;              ///< from `first`
  std::vector<double> measured_rate;    ///< empty when the log has no rate
  std::vector<double> simulated_rate;
  std::vector<double> measured_angle;   ///< empty when the log has no angle
  std::vector<double> simulated_angle;
};

struct IdentResult {
  IdentOptions options;
  FitOutput fitted{FitOutput::kRate};     ///< the channels fitted (kRate, kAngle or kBoth)
  std::vector<Estimate> parameters;       ///< the estimated ones, in the key order above
  std::vector<Estimate> initial;          ///< the equation-error estimate that started the fit
  std::vector<std::vector<double>> correlation;      ///< of `parameters`, white residuals
  std::vector<std::vector<double>> correlation_hac;  ///< of `parameters`, Newey-West
  int hac_bandwidth{0};                  ///< Newey-West's Bartlett lag truncation [samples] (Andrews' AR(1) plug-in)
  DelayProfile delay_profile;
  std::optional<SaturationFound> saturation;
  double noise_rate_rad_s{0};    ///< σ of the rate residuals (NaN when the rate was not fitted)
  double noise_angle_rad{0};     ///< σ of the angle residuals (NaN when not fitted)
  /// Over all logs: estimation parts and validation parts (NaN when there is none).
  double estimation_rate_pct{0}, validation_rate_pct{0}, estimation_angle_pct{0}, validation_angle_pct{0};
  std::vector<LogFit> logs;
  std::vector<std::string> warnings;
  double condition_number{0};  ///< of the Jacobian with unit-scaled columns (identifiability)
  int substeps{1};
  int iterations{0};
  std::string termination;  ///< Ceres' summary line
  double initial_cost{0}, final_cost{0};
  std::size_t residuals{0};

  /// The estimate of `key`, or nullptr when it was not estimated.
  [[nodiscard]] const Estimate* find(const std::string& key) const noexcept;
  /// Its value, or `fallback`.
  [[nodiscard]] double value_or(const std::string& key, double fallback) const noexcept;
};

/// Identify the model from the logs. Throws ScenarioError, located in the log
/// ("FILE:LINE:COL: COLUMN: ..." or "FILE: COLUMN: ..."), for data that cannot
/// identify it: too few samples, non-uniform sampling, a constant command, a
/// rate that never changes, a rank-deficient problem (with the parameters it
/// cannot separate), or a fit that does not converge to a usable solution.
[[nodiscard]] IdentResult identify(const std::vector<LogData>& logs, const IdentOptions& options);

/// 100 (1 - ‖y - ŷ‖ / ‖y - mean(y)‖), MATLAB's `compare` fit; NaN for fewer
/// than two samples or a constant y.
[[nodiscard]] double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat, std::size_t begin,
                                 std::size_t end);

/// The identified model as plain numbers (0 for what was not estimated).
struct IdentifiedModel {
  FrictionForm friction{FrictionForm::kNone};
  double a_per_s{0}, b_rad_s2_per_V{0}, coulomb_rad_s2{0}, static_rad_s2{0}, stribeck_velocity_rad_s{1};
  double offset_rad_s2{0}, delay_s{0}, smoothing_rad_s{1e-3};
};
[[nodiscard]] IdentifiedModel model_of(const IdentResult& r);

/// The model's rate and angle at the log's samples, from (ω0, θ0) at sample
/// `first`, the command held between samples and delayed by delay_s (the
/// command before sample 0 is u_before_V: 0 V, at rest, as the simulator's
/// delay lines start) and held within ±u_limit_V (a saturation; 0 = none);
/// RK4 with `substeps` steps per interval where the friction's sign can change. Entries before
/// `first` are copies of the initial state; both vectors are empty when the
/// state diverges (beyond 1e6 rad/s).
struct Simulated {
  std::vector<double> omega_rad_s;
  std::vector<double> theta_rad;
};
[[nodiscard]] Simulated simulate_model(const IdentifiedModel& m, const std::vector<double>& u_V,
                                       double sample_period_s, std::size_t first, double omega0_rad_s,
                                       double theta0_rad, int substeps, double u_before_V = 0.0,
                                       double u_limit_V = 0.0);

}  // namespace eostab::ident
