// eostab identification, internal: what the stages share (the prepared logs,
// the equation-error start, the output-error fit).
#pragma once

#include <array>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "eostab/ident/identify.hpp"
#include "eostab/sim/scenario.hpp"
#include "model.hpp"

namespace eostab::ident::detail {

/// A log ready for fitting.
struct Prepared {
  const LogData* log{nullptr};
  double period_s{0};
  int substeps{1};  ///< RK4 steps per sample interval (per piece with a delay)
  std::size_t n{0};
  std::size_t first{0};  ///< first simulated sample: the delay's command history comes before it
  std::size_t split{0};  ///< estimation [first, split), validation [split, n)
  bool estimation{true};  ///< contributes to the estimate (else validation only)
  bool has_rate{false};
  bool has_angle{false};
  /// The rate the equation-error stage differentiates: measured, or the
  /// central difference of the measured angle.
  std::vector<double> rate;
};

/// What is estimated.
struct Free {
  std::array<bool, kGlobals> global{};  ///< per ParamIndex below kGlobals
  bool rate{false};   ///< the rate is fitted
  bool angle{false};  ///< the angle is fitted
};

/// "%.6g", for messages.
inline std::string g6(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// The logs checked and ready, and what the checks found.
struct Preparation {
  std::vector<Prepared> logs;
  Free free;                           ///< what is estimated and fitted
  FitOutput fitted{FitOutput::kRate};  ///< kRate, kAngle or kBoth
  Shape shape;
  double stuck_fraction{0};  ///< estimation samples inside the friction layer or the noise
  std::string stuck_text;    ///< that, said for a message
  std::vector<std::string> warnings;
};

/// Checks and prepares the logs; throws ScenarioError located in a log (or at
/// a flag) when they cannot identify the model.
[[nodiscard]] Preparation prepare_logs(const std::vector<LogData>& logs, const IdentOptions& options);

/// The message of a ScenarioError without its "FILE:LINE:COL: KEY: " prefix.
[[nodiscard]] std::string message_of(const ScenarioError& e);

struct EquationError {
  Params<double> p{};
  std::vector<std::array<double, 2>> x0;  ///< (ω0, θ0) per prepared log
  double residual_rms{0};
  long delay_samples{0};
};

/// The linear least-squares start; throws ScenarioError when the regressors
/// are collinear (what cannot be separated is named).
[[nodiscard]] EquationError equation_error(const std::vector<Prepared>& logs, const Shape& shape, const Free& free,
                                           const IdentOptions& options);

struct OutputError {
  Params<double> p{};
  std::vector<std::array<double, 2>> x0;
  /// Covariance of the estimated parameters, in the order of `order`
  /// (ParamIndex for globals, kDims * (1 + log) + kW0/kTh0 for initial states).
  std::vector<int> order;
  std::vector<std::vector<double>> covariance;
  double sigma_rate{0};
  double sigma_angle{0};
  double condition_number{0};
  int iterations{0};
  std::string termination;
  double initial_cost{0};
  double final_cost{0};
  std::size_t residuals{0};
};

/// The Ceres fit from `start`; throws ScenarioError when it cannot give a usable,
/// identifiable solution. `x0_free` per log: whether (ω0, θ0) are estimated.
[[nodiscard]] OutputError output_error(const std::vector<Prepared>& logs, const Shape& shape, const Free& free,
                                       const EquationError& start, const IdentOptions& options);

/// The initial state of a validation-only log with the parameters fixed
/// (a small fit over the whole log, as MATLAB's `compare` estimates it).
[[nodiscard]] std::array<double, 2> fit_initial_state(const Prepared& log, const Shape& shape, const Free& free,
                                                      const Params<double>& p, std::array<double, 2> start,
                                                      double sigma_rate, double sigma_angle);

/// Keeps glog (Ceres' logger) to fatal errors; identify() reports the rest.
void quiet_solver_logging();

/// The parameter names of the ParamIndex values, for messages.
[[nodiscard]] const char* param_name(int index);

}  // namespace eostab::ident::detail
