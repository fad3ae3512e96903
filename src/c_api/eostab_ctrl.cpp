// eostab C API over eostab::core::Controller<float>. The C struct holds
// fixed-size opaque storage; the C++ controller is constructed in it with
// placement new (no heap). Builds for the host library and for the Cortex-M4F
// image with -fno-exceptions -fno-rtti.
#include "eostab/eostab_ctrl.h"

#include <cstddef>
#include <new>
#include <type_traits>

#include "eostab/core/controller.hpp"

namespace {

using Core = eostab::core::Controller<float>;
using CoreParams = eostab::core::ControllerParams<float>;
namespace core = eostab::core;

static_assert(sizeof(Core) <= EOSTAB_CTRL_STORAGE_BYTES,
              "EOSTAB_CTRL_STORAGE_BYTES too small for core::Controller<float>");
static_assert(alignof(Core) <= alignof(decltype(eostab_ctrl::storage)),
              "eostab_ctrl storage under-aligned for core::Controller<float>");
static_assert(offsetof(eostab_ctrl, storage) == 0, "storage must come first");
static_assert(std::is_trivially_destructible_v<Core>,
              "the C struct is never destroyed: the core must be trivially destructible");
static_assert(std::is_standard_layout_v<eostab_ctrl> && std::is_trivial_v<eostab_ctrl>,
              "eostab_ctrl must stay a plain C struct");

// The C enums and the core's enums are the same numbers.
static_assert(static_cast<int>(core::ControllerKind::kINftsmc) == EOSTAB_CTRL_I_NFTSMC);
static_assert(core::kStatusNonFiniteMeasurement == EOSTAB_CTRL_FLAG_MEASUREMENT &&
              core::kStatusNonFiniteReference == EOSTAB_CTRL_FLAG_REFERENCE &&
              core::kStatusNonFiniteObserver == EOSTAB_CTRL_FLAG_OBSERVER &&
              core::kStatusNonFiniteSurface == EOSTAB_CTRL_FLAG_SURFACE &&
              core::kStatusNonFiniteGain == EOSTAB_CTRL_FLAG_GAIN &&
              core::kStatusNonFiniteCommand == EOSTAB_CTRL_FLAG_COMMAND);
static_assert(static_cast<int>(core::ControllerKind::kNftsmcFixed) == EOSTAB_CTRL_NFTSMC_FIXED);
static_assert(static_cast<int>(core::ControllerKind::kSmc) == EOSTAB_CTRL_SMC);
static_assert(static_cast<int>(core::ControllerKind::kPid) == EOSTAB_CTRL_PID);
static_assert(static_cast<int>(core::SwitchingFunction::kSign) == EOSTAB_CTRL_SWITCH_SIGN);
static_assert(static_cast<int>(core::SwitchingFunction::kSaturation) == EOSTAB_CTRL_SWITCH_SATURATION);
static_assert(static_cast<int>(core::SwitchingFunction::kTanh) == EOSTAB_CTRL_SWITCH_TANH);
static_assert(static_cast<int>(core::ObserverDiscretization::kExactZoh) == EOSTAB_CTRL_OBSERVER_EXACT_ZOH);
static_assert(static_cast<int>(core::ObserverDiscretization::kEuler) == EOSTAB_CTRL_OBSERVER_EULER);
static_assert(static_cast<int>(core::ParamError::kModelA) == EOSTAB_CTRL_ERR_MODEL_A);
static_assert(static_cast<int>(core::ParamError::kSwitching) == EOSTAB_CTRL_ERR_SWITCHING);
static_assert(static_cast<int>(core::ParamError::kPidDerivativeFilter) == EOSTAB_CTRL_ERR_PID_DERIVATIVE_FILTER);
static_assert(static_cast<int>(core::ParamError::kOutputLimit) == EOSTAB_CTRL_ERR_OUTPUT_LIMIT);
static_assert(static_cast<int>(core::ParamError::kObserverKind) == EOSTAB_CTRL_ERR_OBSERVER_KIND);
static_assert(static_cast<int>(core::ParamError::kNull) == EOSTAB_CTRL_ERR_NULL);

Core* core_of(eostab_ctrl* c) noexcept { return std::launder(reinterpret_cast<Core*>(c->storage.bytes)); }

CoreParams to_core(const eostab_ctrl_params& p) noexcept {
  CoreParams c{};
  c.kind = static_cast<core::ControllerKind>(p.kind);
  c.model.a_per_s = p.model_a_per_s;
  c.model.b_rad_s2_per_V = p.model_b_rad_s2_per_V;
  c.use_observer = p.use_observer != 0;
  c.observer.gain_per_s = p.observer_gain_per_s;
  c.observer.discretization = static_cast<core::ObserverDiscretization>(p.observer_discretization);
  c.nftsmc.alpha = p.alpha;
  c.nftsmc.beta = p.beta;
  c.nftsmc.g = p.g;
  c.nftsmc.h = p.h;
  c.nftsmc.p = p.p;
  c.nftsmc.q = p.q;
  c.nftsmc.epsilon = p.epsilon;
  c.nftsmc.k_per_s = p.k_per_s;
  c.nftsmc.n_rad_s3 = p.n_rad_s3;
  c.nftsmc.f_rad_s2 = p.f_rad_s2;
  c.nftsmc.sigma_threshold = p.sigma_threshold;
  c.nftsmc.switching = static_cast<core::SwitchingFunction>(p.nftsmc_switching);
  c.nftsmc.boundary_layer = p.nftsmc_boundary_layer;
  c.smc.c_per_s = p.smc_c_per_s;
  c.smc.switching_gain = p.smc_switching_gain;
  c.smc.reaching_rate_per_s = p.smc_reaching_rate_per_s;
  c.smc.switching = static_cast<core::SwitchingFunction>(p.smc_switching);
  c.smc.boundary_layer = p.smc_boundary_layer;
  c.pid.angle_kp = p.pid_angle_kp;
  c.pid.angle_ki = p.pid_angle_ki;
  c.pid.rate_kp = p.pid_rate_kp;
  c.pid.rate_ki = p.pid_rate_ki;
  c.pid.rate_kd = p.pid_rate_kd;
  c.pid.rate_limit_rad_s = p.pid_rate_limit_rad_s;
  c.pid.derivative_filter_s = p.pid_derivative_filter_s;
  c.pid.rate_feedforward = p.pid_rate_feedforward != 0;
  c.output_limit_V = p.output_limit_V;
  return c;
}

void from_core(const CoreParams& c, eostab_ctrl_params& p) noexcept {
  p.kind = static_cast<int>(c.kind);
  p.model_a_per_s = c.model.a_per_s;
  p.model_b_rad_s2_per_V = c.model.b_rad_s2_per_V;
  p.use_observer = c.use_observer ? 1 : 0;
  p.observer_gain_per_s = c.observer.gain_per_s;
  p.observer_discretization = static_cast<int>(c.observer.discretization);
  p.alpha = c.nftsmc.alpha;
  p.beta = c.nftsmc.beta;
  p.g = c.nftsmc.g;
  p.h = c.nftsmc.h;
  p.p = c.nftsmc.p;
  p.q = c.nftsmc.q;
  p.epsilon = c.nftsmc.epsilon;
  p.k_per_s = c.nftsmc.k_per_s;
  p.n_rad_s3 = c.nftsmc.n_rad_s3;
  p.f_rad_s2 = c.nftsmc.f_rad_s2;
  p.sigma_threshold = c.nftsmc.sigma_threshold;
  p.nftsmc_switching = static_cast<int>(c.nftsmc.switching);
  p.nftsmc_boundary_layer = c.nftsmc.boundary_layer;
  p.smc_c_per_s = c.smc.c_per_s;
  p.smc_switching_gain = c.smc.switching_gain;
  p.smc_reaching_rate_per_s = c.smc.reaching_rate_per_s;
  p.smc_switching = static_cast<int>(c.smc.switching);
  p.smc_boundary_layer = c.smc.boundary_layer;
  p.pid_angle_kp = c.pid.angle_kp;
  p.pid_angle_ki = c.pid.angle_ki;
  p.pid_rate_kp = c.pid.rate_kp;
  p.pid_rate_ki = c.pid.rate_ki;
  p.pid_rate_kd = c.pid.rate_kd;
  p.pid_rate_limit_rad_s = c.pid.rate_limit_rad_s;
  p.pid_derivative_filter_s = c.pid.derivative_filter_s;
  p.pid_rate_feedforward = c.pid.rate_feedforward ? 1 : 0;
  p.output_limit_V = c.output_limit_V;
}

}  // namespace

extern "C" {

eostab_ctrl_error eostab_ctrl_default_params(eostab_ctrl_params* params, int kind) {
  if (params == nullptr) return EOSTAB_CTRL_ERR_NULL;
  const bool known = kind >= EOSTAB_CTRL_I_NFTSMC && kind <= EOSTAB_CTRL_PID;
  CoreParams c{};
  c.kind = known ? static_cast<core::ControllerKind>(kind) : core::ControllerKind::kINftsmc;
  // The paper's motor, §IV: R = 7.77 Ω, Km = 6, Ce = 1.2, Ku = 11, J = 0.6 kg m².
  constexpr double R = 7.77, Km = 6.0, Ce = 1.2, Ku = 11.0, J = 0.6;
  c.model.a_per_s = static_cast<float>(-Km * Ce / (J * R));        // a = -Km Ce/(J R)  (eq. 2)
  c.model.b_rad_s2_per_V = static_cast<float>(Ku * Km / (J * R));  // b = Ku Km/(J R)
  from_core(c, *params);
  params->control_period_s = 0.001f;
  return known ? EOSTAB_CTRL_OK : EOSTAB_CTRL_ERR_KIND;
}

eostab_ctrl_error eostab_ctrl_init(eostab_ctrl* ctrl, const eostab_ctrl_params* params) {
  if (ctrl == nullptr || params == nullptr) return EOSTAB_CTRL_ERR_NULL;
  ctrl->initialised = 0;
  const CoreParams cp = to_core(*params);
  const core::ParamError err = core::validate(cp);
  if (err != core::ParamError::kOk) return static_cast<eostab_ctrl_error>(err);
  const float T = params->control_period_s;
  if (!(T > 0.0f) || !core::is_finite(T)) return EOSTAB_CTRL_ERR_CONTROL_PERIOD;
  Core* c = ::new (static_cast<void*>(ctrl->storage.bytes)) Core();
  const core::ParamError err2 = c->init(cp);
  if (err2 != core::ParamError::kOk) return static_cast<eostab_ctrl_error>(err2);
  ctrl->control_period_s = T;
  ctrl->initialised = 1;
  return EOSTAB_CTRL_OK;
}

void eostab_ctrl_reset(eostab_ctrl* ctrl) {
  if (ctrl == nullptr || ctrl->initialised != 1) return;
  core_of(ctrl)->reset();
}

float eostab_ctrl_step_status(eostab_ctrl* ctrl, float theta_meas_rad, float omega_meas_rad_s, float ref_rad,
                              float ref_dot_rad_s, float ref_ddot_rad_s2, eostab_ctrl_status* status) {
  if (ctrl == nullptr || ctrl->initialised != 1) {
    if (status != nullptr) *status = eostab_ctrl_status{0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0u};
    return 0.0f;
  }
  const core::Measurement<float> y{theta_meas_rad, omega_meas_rad_s};
  const core::Reference<float> r{ref_rad, ref_dot_rad_s, ref_ddot_rad_s2};
  const core::Status<float> st = core_of(ctrl)->step(y, r, ctrl->control_period_s);
  if (status != nullptr) *status = eostab_ctrl_status{st.u_V, st.s, st.gamma, st.d_hat, st.sigma, st.flags};
  return st.u_V;
}

float eostab_ctrl_step(eostab_ctrl* ctrl, float theta_meas_rad, float omega_meas_rad_s, float ref_rad,
                       float ref_dot_rad_s, float ref_ddot_rad_s2) {
  return eostab_ctrl_step_status(ctrl, theta_meas_rad, omega_meas_rad_s, ref_rad, ref_dot_rad_s, ref_ddot_rad_s2,
                                 nullptr);
}

const char* eostab_ctrl_error_name(int error) {
  if (error == EOSTAB_CTRL_ERR_CONTROL_PERIOD) return "control_period_s must be > 0 and finite";
  if (error < 0 || error > EOSTAB_CTRL_ERR_NULL) return "unknown error";
  return core::error_name(static_cast<core::ParamError>(error));
}

}  // extern "C"
