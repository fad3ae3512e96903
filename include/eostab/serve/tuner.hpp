// eostab serve: the page's "response / robustness" tuner (docs/serve.md,
// "The tuner"), in the spirit of MATLAB's PID Tuner: two numbers, a bandwidth
// ω [rad/s] (the response time is 1/ω) and a robustness ρ in [0, 1], mapped
// onto each law's own gains by one function per law, from the nominal model
// of eq. (2), ẋ2 = a x2 + b U + D:
//
//   ζ(ρ) = 1/2 + ρ/2       damping of a placed pair: 0.5 (ρ = 0) .. 1 (ρ = 1)   (T1)
//   m(ρ) = 10 - 7ρ         observer bandwidth over ω: 10 (ρ = 0) .. 3 (ρ = 1)   (T2)
//
//   PID  (T3)  angle_ki = 0, rate_kd = 0, rate_kp = 2ζω/b, rate_ki = -a rate_kp,
//              angle_kp = ω/(2ζ): the rate PI's zero cancels the plant pole a and
//              the closed loop of the nominal linear model is
//              (s - a)(s² + 2ζω s + ω²): the pair at |s| = ω with damping ζ
//              (a <= 0; an unstable a > 0 is refused)
//   SMC  (T4)  c = ω, λ = ω: with D̂ = D the error obeys ë + (c + λ)ė + cλ e = 0,
//              a double pole at -ω; observer_gain l = m(ρ) ω
//   ADRC (T5)  ω_c = ω (both PD poles at -ω, A1), ω_o = m(ρ) ω (all ESO poles, A4)
//   NFTSMC (T6) β = ω^(p/q) / (1 + 1/α): on the surface (7) at e = 1 rad the
//              error moves at |ė| = ω rad/s (finite-time: faster below 1 rad);
//              α, g, h, p, q, ε, k, N, F unchanged; observer_gain l = m(ρ) ω
//
// tuner_setting() is the inverse: the (ω, ρ) of a controller's current gains,
// where the page's two sliders start.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/core/controller.hpp"
#include "eostab/serve/api.hpp"

namespace eostab::serve {

/// The tuner's two numbers.
struct TunerSetting {
  double omega_rad_s{1.0};  ///< ω, the bandwidth: response time 1/ω [s]
  double robustness{0.5};   ///< ρ in [0, 1]
};

/// ζ(ρ) of (T1).
[[nodiscard]] double tuner_damping(double robustness) noexcept;
/// m(ρ) of (T2).
[[nodiscard]] double tuner_observer_ratio(double robustness) noexcept;

/// (T3): the PID's gains for (ω, ρ) on the model m; throws ApiError(400) for a > 0.
[[nodiscard]] core::PidParams<double> tune_pid(core::PidParams<double> p, const core::Model<double>& m,
                                               const TunerSetting& s);
/// (T4), the law's part: c = λ = ω.
[[nodiscard]] core::SmcParams<double> tune_smc(core::SmcParams<double> p, const TunerSetting& s) noexcept;
/// (T5).
[[nodiscard]] core::AdrcParams<double> tune_adrc(core::AdrcParams<double> p, const TunerSetting& s) noexcept;
/// (T6), the law's part: β from ω, α and p/q.
[[nodiscard]] core::NftsmcParams<double> tune_nftsmc(core::NftsmcParams<double> p, const TunerSetting& s) noexcept;
/// The NDOB's part of (T4) and (T6): l = m(ρ) ω.
[[nodiscard]] core::NdobParams<double> tune_observer(core::NdobParams<double> p, const TunerSetting& s) noexcept;

/// Whether a law has a tuner map (every law of the core; not replay).
[[nodiscard]] bool has_tuner(core::ControllerKind kind) noexcept;
/// The whole map for one controller: its parameters with (T3)-(T6) applied (the observer's too, when it is on).
[[nodiscard]] core::ControllerParams<double> tune_controller(const core::ControllerParams<double>& p,
                                                             const TunerSetting& s);
/// The (ω, ρ) of a controller's gains (the inverse of the maps above; ρ clamped to
/// [0, 1], 0.5 when the gains say nothing about it: an SMC without its observer).
[[nodiscard]] TunerSetting tuner_setting(const core::ControllerParams<double>& p) noexcept;
/// The keys the map changed, as (key, value), in the key table's order.
[[nodiscard]] std::vector<std::pair<std::string, double>> changed_keys(const core::ControllerParams<double>& before,
                                                                       const core::ControllerParams<double>& after);

/// POST /api/tuner: {"scenario", "source", "overrides", "controller": NAME,
/// "omega_rad_s": ω > 0, "robustness": ρ in [0, 1]} -> {"controller", "type",
/// "omega_rad_s", "robustness", "damping", "observer_ratio", "overrides":
/// ["controller.NAME.KEY=VALUE", ...] (6 significant digits), "gains": {KEY: VALUE}}.
[[nodiscard]] nlohmann::json tuner_json(const nlohmann::json& body, const Limits& limits);

}  // namespace eostab::serve
