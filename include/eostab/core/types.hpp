// eostab core: the values that cross the controller boundary.
#pragma once

namespace eostab::core {

/// Nominal model the controller and the observer believe in, eq. (2):
/// x2' = a x2 + b U + D.
template <class T>
struct Model {
  T a_per_s{0};         ///< a = -Km Ce / (J R)  [1/s]
  T b_rad_s2_per_V{0};  ///< b = Ku Km / (J R)  [rad/s^2 per V]
};

/// What the controller measures at one control tick.
template <class T>
struct Measurement {
  T theta_rad{0};    ///< x1, pitch angle [rad]
  T omega_rad_s{0};  ///< x2, pitch rate [rad/s]
};

/// The desired trajectory and its first two derivatives at one control tick.
template <class T>
struct Reference {
  T theta_rad{0};     ///< x_d [rad]
  T omega_rad_s{0};   ///< x_d' [rad/s]
  T alpha_rad_s2{0};  ///< x_d'' [rad/s^2]
};

/// Status::flags: what was not finite in one step. The controller still sends
/// a finite command (0 V when the law's own is not finite: never NaN to an
/// amplifier) and keeps D̂ at its last finite value; the caller reads the flags
/// to stop (the simulator ends the run) or to fault (firmware).
enum StatusFlag : unsigned {
  kStatusNonFiniteMeasurement = 1u << 0,  ///< θ or ω measured
  kStatusNonFiniteReference = 1u << 1,    ///< x_d, x_d' or x_d''
  kStatusNonFiniteObserver = 1u << 2,     ///< the NDOB's new D̂ (rejected, the last one kept)
  kStatusNonFiniteSurface = 1u << 3,      ///< s (PID: the angle error)
  kStatusNonFiniteGain = 1u << 4,         ///< γ
  kStatusNonFiniteCommand = 1u << 5,      ///< the law's command (replaced by 0)
};

/// The signal a flag names, for messages: the first one set, in the order of
/// the computation ("reference", "measurement", "d_hat", "s", "gamma", "u"); "" for 0.
[[nodiscard]] constexpr const char* status_flag_signal(unsigned flags) noexcept {
  if (flags & kStatusNonFiniteReference) return "reference";
  if (flags & kStatusNonFiniteMeasurement) return "measurement";
  if (flags & kStatusNonFiniteObserver) return "d_hat";
  if (flags & kStatusNonFiniteSurface) return "s";
  if (flags & kStatusNonFiniteGain) return "gamma";
  if (flags & kStatusNonFiniteCommand) return "u";
  return "";
}

/// What a controller reports after each step (PX4-style status, no logging).
template <class T>
struct Status {
  T u_V{0};           ///< command sent to the amplifier, after the output limit [V]
  T s{0};             ///< sliding variable (PID: angle error) [rad or rad-equivalent]
  T gamma{0};         ///< time-varying switching gain γ (0 when not used) [rad/s^2]
  T d_hat{0};         ///< observer estimate D̂ (0 without observer) [rad/s^2]
  T sigma{0};         ///< σ(D̂) of eq. (10), 0 or 1
  unsigned flags{0};  ///< StatusFlag bits: what was not finite in this step (0 = all finite)
};

/// Every way a parameter set can be invalid. One code per parameter so that the
/// C API can say exactly which one is wrong; `error_name` gives its text.
enum class ParamError : int {
  kOk = 0,
  kModelA = 1,                ///< a not finite
  kModelB = 2,                ///< b not finite or zero
  kObserverGain = 3,          ///< l <= 0 or not finite
  kAlpha = 4,                 ///< α <= 0
  kBeta = 5,                  ///< β <= 0
  kG = 6,                     ///< g not a positive odd integer
  kH = 7,                     ///< h not a positive odd integer
  kP = 8,                     ///< p not a positive odd integer
  kQ = 9,                     ///< q not a positive odd integer
  kPOverQ = 10,               ///< p/q outside (1, 2)
  kGOverH = 11,               ///< g/h <= p/q
  kEpsilon = 12,              ///< ε <= 0
  kK = 13,                    ///< k <= 0
  kN = 14,                    ///< N < 0
  kF = 15,                    ///< F < 0
  kSigmaThreshold = 16,       ///< threshold < 0
  kBoundaryLayer = 17,        ///< φ <= 0 with a smooth switching function
  kSwitching = 18,            ///< unknown switching function
  kSmcC = 19,                 ///< c <= 0
  kSmcGain = 20,              ///< K <= 0
  kSmcReachingRate = 21,      ///< λ < 0
  kPidAngleKp = 22,           ///< angle kp <= 0
  kPidAngleKi = 23,           ///< angle ki < 0
  kPidRateKp = 24,            ///< rate kp <= 0
  kPidRateKi = 25,            ///< rate ki < 0
  kPidRateKd = 26,            ///< rate kd < 0
  kPidRateLimit = 27,         ///< rate limit < 0
  kPidDerivativeFilter = 28,  ///< derivative filter constant < 0
  kOutputLimit = 29,          ///< output limit < 0
  kKind = 30,                 ///< unknown controller kind
  kObserverKind = 31,         ///< unknown observer kind / discretisation
  kNull = 32,                 ///< null pointer (C API)
  // 33 is the C API's EOSTAB_CTRL_ERR_CONTROL_PERIOD.
  kGainSchedule = 34,    ///< unknown gain schedule
  kRearmThreshold = 35,  ///< re-arm threshold <= 0 or not finite
  kRateFilter = 36,      ///< observer rate filter bandwidth < 0 or not finite
};

/// Text of a ParamError, for messages. Static storage, never allocates.
[[nodiscard]] constexpr const char* error_name(ParamError e) noexcept {
  switch (e) {
    case ParamError::kOk: return "ok";
    case ParamError::kModelA: return "model a must be finite";
    case ParamError::kModelB: return "model b must be finite and non-zero";
    case ParamError::kObserverGain: return "observer_gain must be > 0";
    case ParamError::kAlpha: return "alpha must be > 0";
    case ParamError::kBeta: return "beta must be > 0";
    case ParamError::kG: return "g must be a positive odd integer";
    case ParamError::kH: return "h must be a positive odd integer";
    case ParamError::kP: return "p must be a positive odd integer";
    case ParamError::kQ: return "q must be a positive odd integer";
    case ParamError::kPOverQ: return "p/q must lie in (1, 2)";
    case ParamError::kGOverH: return "g/h must be greater than p/q";
    case ParamError::kEpsilon: return "epsilon must be > 0";
    case ParamError::kK: return "k must be > 0";
    case ParamError::kN: return "N must be >= 0";
    case ParamError::kF: return "F must be >= 0";
    case ParamError::kSigmaThreshold: return "sigma_threshold must be >= 0";
    case ParamError::kBoundaryLayer: return "boundary_layer must be > 0 for saturation or tanh switching";
    case ParamError::kSwitching: return "switching must be sign, saturation or tanh";
    case ParamError::kSmcC: return "c must be > 0";
    case ParamError::kSmcGain: return "switching_gain must be > 0";
    case ParamError::kSmcReachingRate: return "reaching_rate must be >= 0";
    case ParamError::kPidAngleKp: return "angle_kp must be > 0";
    case ParamError::kPidAngleKi: return "angle_ki must be >= 0";
    case ParamError::kPidRateKp: return "rate_kp must be > 0";
    case ParamError::kPidRateKi: return "rate_ki must be >= 0";
    case ParamError::kPidRateKd: return "rate_kd must be >= 0";
    case ParamError::kPidRateLimit: return "rate_limit_rad_s must be >= 0";
    case ParamError::kPidDerivativeFilter: return "derivative_filter_s must be >= 0";
    case ParamError::kOutputLimit: return "output_limit_V must be >= 0";
    case ParamError::kKind: return "unknown controller type";
    case ParamError::kObserverKind: return "unknown observer discretisation";
    case ParamError::kNull: return "null pointer";
    case ParamError::kGainSchedule: return "gain_schedule must be from-start, on-reference-change or on-error";
    case ParamError::kRearmThreshold: return "the re-arm threshold must be > 0";
    case ParamError::kRateFilter: return "observer_rate_filter_hz must be >= 0";
  }
  return "unknown error";
}

}  // namespace eostab::core
