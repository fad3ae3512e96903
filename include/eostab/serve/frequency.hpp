// eostab serve: the page's frequency tab (docs/serve.md, "The loop in
// frequency"), one stepped-sine point per request, from the engine of
// `eostab freq` (freq::measure_frequency), so the page shows its progress and
// can stop between points; and the classical margins of the broken loop's
// points, from the engine of `eostab margins` (freq::classical_margins).
#pragma once

#include <nlohmann/json.hpp>

#include "eostab/freq/stepped_sine.hpp"
#include "eostab/serve/api.hpp"

namespace eostab::serve {

/// The loop a point is measured on: "closed" is reference -> angle (T = θ/θ_d),
/// "broken" is the loop broken at the command, plant-input -> loop (L = -u_c/u_p).
[[nodiscard]] freq::Input frequency_input(bool broken) noexcept;
[[nodiscard]] freq::Output frequency_output(bool broken) noexcept;
/// The excitation amplitude of a page point: `eostab freq`'s default
/// (SteppedSineRequest::amplitudes, 1e-2 rad) on the closed loop, `eostab
/// margins`' injection (MarginsRequest::injection_V, 1 V) on the broken one.
[[nodiscard]] double frequency_amplitude(bool broken) noexcept;

/// POST /api/frequency: {"scenario", "source", "overrides", "controller": NAME,
/// "loop": "closed" | "broken", "f_hz": F} -> {"controller", "loop", "f_hz",
/// "frequency_hz", "gain_db", "phase_deg" (in (-180, 180]), "coherence",
/// "thd", "status", "message", "re", "im"}. A frequency must lie in (0,
/// Nyquist) and need at most limits.max_duration_s of simulation
/// (freq::point_simulated_s), else 400.
[[nodiscard]] nlohmann::json frequency_point_json(const nlohmann::json& body, const Limits& limits);

/// POST /api/frequency-margins: {"points": [{"frequency_hz", "re", "im",
/// "coherence", "status"}, ...]} (the broken loop's points by increasing
/// frequency) -> {"gain_margin_db", "gain_margin_factor",
/// "phase_crossover_hz", "phase_margin_deg", "gain_crossover_hz",
/// "delay_margin_s", "notes"} (null where there is none), from
/// freq::classical_margins with the coherence threshold of `eostab margins`
/// (0.95) and no refinement.
[[nodiscard]] nlohmann::json frequency_margins_json(const nlohmann::json& body);

}  // namespace eostab::serve
