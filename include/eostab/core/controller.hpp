// eostab core: one controller type for every law, so that the simulator and the
// firmware (C API) run the same code. A tagged struct, no virtual calls, no
// heap, no exceptions, no RTTI.
//
// Step order at each control tick (real-time safe, constant cost):
//   1. D̂_k from the observer (eq. 3) using the command applied last period,
//   2. the law's command, limited to ±output_limit_V (0 = none),
//   3. the applied command is handed back to the observer for the next tick.
#pragma once

#include "eostab/core/ndob.hpp"
#include "eostab/core/nftsmc.hpp"
#include "eostab/core/pid.hpp"
#include "eostab/core/smc.hpp"
#include "eostab/core/types.hpp"

namespace eostab::core {

enum class ControllerKind : int {
  kINftsmc = 0,      ///< "i-nftsmc": eq. (7), (9), (10) with γ(t)
  kNftsmcFixed = 1,  ///< "nftsmc-fixed": eq. (9) with the fixed gain ε
  kSmc = 2,          ///< "smc": linear surface
  kPid = 3,          ///< "pid": cascaded angle/rate PID
};

template <class T>
struct ControllerParams {
  ControllerKind kind{ControllerKind::kINftsmc};
  Model<T> model{};         ///< nominal a, b
  bool use_observer{true};  ///< NDOB on (sliding-mode laws only)
  NdobParams<T> observer{};
  NftsmcParams<T> nftsmc{};
  SmcParams<T> smc{};
  PidParams<T> pid{};
  T output_limit_V{0};  ///< |U| limit, 0 = none [V]
};

template <class T>
[[nodiscard]] constexpr ParamError validate(const ControllerParams<T>& p) noexcept {
  if (!is_finite(p.model.a_per_s)) return ParamError::kModelA;
  if (!is_finite(p.model.b_rad_s2_per_V) || p.model.b_rad_s2_per_V == T(0)) return ParamError::kModelB;
  if (!(p.output_limit_V >= T(0)) || !is_finite(p.output_limit_V)) return ParamError::kOutputLimit;
  switch (p.kind) {
    case ControllerKind::kINftsmc:
    case ControllerKind::kNftsmcFixed: {
      NftsmcParams<T> n = p.nftsmc;
      n.gain_mode = p.kind == ControllerKind::kINftsmc ? GainMode::kTimeVarying : GainMode::kFixed;
      if (p.use_observer) {
        const ParamError oe = validate(p.observer);
        if (oe != ParamError::kOk) return oe;
      }
      return validate(n);
    }
    case ControllerKind::kSmc:
      if (p.use_observer) {
        const ParamError oe = validate(p.observer);
        if (oe != ParamError::kOk) return oe;
      }
      return validate(p.smc);
    case ControllerKind::kPid: return validate(p.pid);
  }
  return ParamError::kKind;
}

template <class T>
class Controller {
 public:
  Controller() = default;

  /// Validates and takes the parameters; on error the controller is unchanged.
  [[nodiscard]] ParamError init(const ControllerParams<T>& p) noexcept {
    const ParamError err = validate(p);
    if (err != ParamError::kOk) return err;
    params_ = p;
    if (p.kind == ControllerKind::kINftsmc || p.kind == ControllerKind::kNftsmcFixed) {
      params_.nftsmc.gain_mode = p.kind == ControllerKind::kINftsmc ? GainMode::kTimeVarying : GainMode::kFixed;
    }
    params_.use_observer = p.kind != ControllerKind::kPid && p.use_observer;
    observer_ = Ndob<T>(params_.observer, params_.model);
    nftsmc_ = Nftsmc<T>(params_.nftsmc, params_.model);
    smc_ = Smc<T>(params_.smc, params_.model);
    pid_ = Pid<T>(params_.pid);
    ready_ = true;
    return ParamError::kOk;
  }

  void reset() noexcept {
    observer_.reset();
    nftsmc_.reset();
    pid_.reset();
  }

  /// One control tick. dt_s is the control period (time since the last call).
  /// Whatever the inputs, the command is finite (0 V when the law's is not);
  /// status.flags says what was not finite (a handful of compares per tick).
  Status<T> step(const Measurement<T>& y, const Reference<T>& r, T dt_s) noexcept {
    Status<T> st{};
    if (!ready_) return st;
    unsigned flags = 0;
    if (!is_finite(y.theta_rad) || !is_finite(y.omega_rad_s)) flags |= kStatusNonFiniteMeasurement;
    if (!is_finite(r.theta_rad) || !is_finite(r.omega_rad_s) || !is_finite(r.alpha_rad_s2))
      flags |= kStatusNonFiniteReference;
    const T d_hat = params_.use_observer ? observer_.update(y.omega_rad_s, dt_s) : T(0);
    if (params_.use_observer && observer_.rejected_last()) flags |= kStatusNonFiniteObserver;
    T u = T(0);
    switch (params_.kind) {
      case ControllerKind::kINftsmc:
      case ControllerKind::kNftsmcFixed: u = nftsmc_.step(y, r, d_hat, dt_s, st); break;
      case ControllerKind::kSmc: u = smc_.step(y, r, d_hat, st); break;
      case ControllerKind::kPid: u = pid_.step(y, r, dt_s, params_.output_limit_V, st); break;
    }
    if (!is_finite(st.s)) flags |= kStatusNonFiniteSurface;
    if (!is_finite(st.gamma)) flags |= kStatusNonFiniteGain;
    u = clamp_symmetric(u, params_.output_limit_V);
    if (!is_finite(u)) {
      u = T(0);  // never emit NaN to an amplifier
      flags |= kStatusNonFiniteCommand;
    }
    if (params_.use_observer) observer_.set_applied_command(u);
    st.u_V = u;
    st.d_hat = d_hat;
    st.flags = flags;
    return st;
  }

  [[nodiscard]] const ControllerParams<T>& params() const noexcept { return params_; }
  [[nodiscard]] const Ndob<T>& observer() const noexcept { return observer_; }
  [[nodiscard]] const Nftsmc<T>& nftsmc() const noexcept { return nftsmc_; }

 private:
  ControllerParams<T> params_{};
  Ndob<T> observer_{};
  Nftsmc<T> nftsmc_{};
  Smc<T> smc_{};
  Pid<T> pid_{};
  bool ready_{false};
};

}  // namespace eostab::core
