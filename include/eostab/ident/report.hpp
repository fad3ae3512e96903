// eostab: the outputs of an identification (`eostab identify`,
// docs/identify.md): identification.json, identified.toml (a plant file a
// scenario takes with `[plant] from = "identified.toml"`), and the figures.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eostab/ident/identify.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab::ident {

/// identification.json: each estimated parameter's `value` and `std` under its
/// key (a_per_s, b_rad_s2_per_V, coulomb_rad_s2, static_rad_s2,
/// stribeck_velocity_rad_s, offset_rad_s2, delay_s), `fit_percent` of the
/// estimation and validation parts, the noise σ, the correlation matrix, the
/// physical forms (with --inertia) and derived quantities, warnings, the
/// options and the solver's report. `extra_options` is merged into "options"
/// (the command line adds its columns and units).
[[nodiscard]] nlohmann::json identification_json(const IdentResult& r,
                                                 const nlohmann::json& extra_options = nlohmann::json::object());

/// identified.toml: [plant] a_per_s, b_rad_s2_per_V (input_delay_s,
/// inertia_kg_m2), [friction] as accelerations, the offset as a constant
/// [[disturbance]]. Checked to load as a scenario's plant before it is returned
/// (std::logic_error otherwise: a bug).
[[nodiscard]] std::string identified_toml(const IdentResult& r);

/// fit.{png,svg} (measured and simulated rate, or angle, with the start of
/// the validation part marked) and residuals.{png,svg}, staged in the output
/// transaction `tx` (published by its commit()). Throws OutputError.
void write_identification_figures(const IdentResult& r, io::OutputTransaction& tx);

}  // namespace eostab::ident
