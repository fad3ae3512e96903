// eostab C API over eostab::core::Controller<float>. The C struct holds
// fixed-size opaque storage; the C++ controller is constructed in it with
// placement new (no heap). Builds for the host library and for the Cortex-M4F
// image with -fno-exceptions -fno-rtti.
#include "eostab/eostab_ctrl.h"

#include <cstddef>
#include <new>
#include <type_traits>

#include "eostab/core/controller.hpp"
#include "eostab/core/ctrl_c.hpp"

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

// The C enums and the core's enums are the same numbers (the kinds: the
// registry's names and numbers against the header, tests/test_params.cpp).
static_assert(core::kStatusNonFiniteMeasurement == EOSTAB_CTRL_FLAG_MEASUREMENT &&
              core::kStatusNonFiniteReference == EOSTAB_CTRL_FLAG_REFERENCE &&
              core::kStatusNonFiniteObserver == EOSTAB_CTRL_FLAG_OBSERVER &&
              core::kStatusNonFiniteSurface == EOSTAB_CTRL_FLAG_SURFACE &&
              core::kStatusNonFiniteGain == EOSTAB_CTRL_FLAG_GAIN &&
              core::kStatusNonFiniteCommand == EOSTAB_CTRL_FLAG_COMMAND);
static_assert(static_cast<int>(core::SwitchingFunction::kSign) == EOSTAB_CTRL_SWITCH_SIGN);
static_assert(static_cast<int>(core::SwitchingFunction::kSaturation) == EOSTAB_CTRL_SWITCH_SATURATION);
static_assert(static_cast<int>(core::SwitchingFunction::kTanh) == EOSTAB_CTRL_SWITCH_TANH);
static_assert(static_cast<int>(core::ObserverDiscretization::kExactZoh) == EOSTAB_CTRL_OBSERVER_EXACT_ZOH);
static_assert(static_cast<int>(core::ObserverDiscretization::kEuler) == EOSTAB_CTRL_OBSERVER_EULER);
static_assert(static_cast<int>(core::GainSchedule::kFromStart) == EOSTAB_CTRL_GAIN_FROM_START);
static_assert(static_cast<int>(core::GainSchedule::kOnReferenceChange) == EOSTAB_CTRL_GAIN_ON_REFERENCE_CHANGE);
static_assert(static_cast<int>(core::GainSchedule::kOnError) == EOSTAB_CTRL_GAIN_ON_ERROR);
static_assert(static_cast<int>(core::ParamError::kNull) == EOSTAB_CTRL_ERR_NULL);
static_assert(static_cast<int>(core::ParamError::kKind) == EOSTAB_CTRL_ERR_KIND);
static_assert(static_cast<int>(core::ParamError::kModel) == EOSTAB_CTRL_ERR_MODEL);
static_assert(static_cast<int>(core::ParamError::kRange) == EOSTAB_CTRL_ERR_RANGE);
static_assert(static_cast<int>(core::ParamError::kChoice) == EOSTAB_CTRL_ERR_CHOICE);
static_assert(static_cast<int>(core::ParamError::kConstraint) == EOSTAB_CTRL_ERR_CONSTRAINT);
static_assert(static_cast<int>(core::ParamError::kControlPeriod) == EOSTAB_CTRL_ERR_CONTROL_PERIOD);

Core* core_of(eostab_ctrl* c) noexcept { return std::launder(reinterpret_cast<Core*>(c->storage.bytes)); }

/// Writes the C field of a ParamCheck ("nftsmc.k_per_s", "model_b_rad_s2_per_V",
/// "" when valid) into out[0..size), cut to fit, always terminated.
void write_field(const core::ParamCheck& c, char* out, std::size_t size) noexcept {
  if (out == nullptr || size == 0) return;
  std::size_t n = 0;
  const auto put = [&](const char* text) {
    for (const char* p = text; *p != '\0' && n + 1 < size; ++p) out[n++] = *p;
  };
  if (!c.ok()) {
    if (c.group[0] != '\0') {
      put(c.group);
      put(".");
    }
    put(c.member);
  }
  out[n] = '\0';
}

core::ParamCheck check_all(const eostab_ctrl_params& params) noexcept {
  const core::ParamCheck c = core::check(core::to_core<float>(params));
  if (!c.ok()) return c;
  const float T = params.control_period_s;
  if (!core::is_finite(T) || !(T > 0.0f))  // finite first: a NaN compared with > raises FE_INVALID
    return {core::ParamError::kControlPeriod, "", "control_period_s", "control_period_s", "must be > 0 and finite"};
  return {};
}

}  // namespace

extern "C" {

eostab_ctrl_error eostab_ctrl_default_params(eostab_ctrl_params* params, int kind) {
  if (params == nullptr) return EOSTAB_CTRL_ERR_NULL;
  const core::LawInfo* law = nullptr;
  for (const core::LawInfo& l : core::kLaws)
    if (static_cast<int>(l.kind) == kind && l.core) law = &l;
  CoreParams c{};  // the key table's defaults: the members' initialisers
  c.kind = law != nullptr ? law->kind : core::ControllerKind::kINftsmc;
  // The paper's motor, §IV: R = 7.77 Ω, Km = 6, Ce = 1.2, Ku = 11, J = 0.6 kg m².
  constexpr double R = 7.77, Km = 6.0, Ce = 1.2, Ku = 11.0, J = 0.6;
  c.model.a_per_s = static_cast<float>(-Km * Ce / (J * R));        // a = -Km Ce/(J R)  (eq. 2)
  c.model.b_rad_s2_per_V = static_cast<float>(Ku * Km / (J * R));  // b = Ku Km/(J R)
  *params = core::to_c(c, 0.001f);
  return law != nullptr ? EOSTAB_CTRL_OK : EOSTAB_CTRL_ERR_KIND;
}

eostab_ctrl_error eostab_ctrl_check(const eostab_ctrl_params* params, char* field, size_t field_size) {
  if (field != nullptr && field_size > 0) field[0] = '\0';
  if (params == nullptr) return EOSTAB_CTRL_ERR_NULL;
  const core::ParamCheck c = check_all(*params);
  write_field(c, field, field_size);
  return static_cast<eostab_ctrl_error>(c.error);
}

eostab_ctrl_error eostab_ctrl_init(eostab_ctrl* ctrl, const eostab_ctrl_params* params) {
  if (ctrl == nullptr || params == nullptr) return EOSTAB_CTRL_ERR_NULL;
  ctrl->initialised = 0;
  const core::ParamCheck err = check_all(*params);
  if (!err.ok()) return static_cast<eostab_ctrl_error>(err.error);
  Core* c = ::new (static_cast<void*>(ctrl->storage.bytes)) Core();
  const core::ParamCheck err2 = c->init(core::to_core<float>(*params));
  if (!err2.ok()) return static_cast<eostab_ctrl_error>(err2.error);
  ctrl->control_period_s = params->control_period_s;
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
  if (error < 0 || error > EOSTAB_CTRL_ERR_CONTROL_PERIOD) return "unknown error";
  return core::error_name(static_cast<core::ParamError>(error));
}

}  // extern "C"
