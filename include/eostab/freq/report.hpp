// eostab: the outputs of the frequency-domain engines (eostab freq, margins,
// jitter): CSV, JSON and gnuplot figures, staged in an output transaction
// (eostab/io/transaction.hpp: nothing reaches the folder before commit(), the
// whole set or nothing). The commands call these; Python and the page can
// call the JSON builders directly.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/freq/jitter.hpp"
#include "eostab/freq/margins.hpp"
#include "eostab/freq/stepped_sine.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab::freq {

/// The header of every frequency-response CSV.
inline constexpr const char* kFrfCsvHeader = "frequency_hz,gain_db,phase_deg,coherence,thd";
/// The response CSVs (frf.csv, loop.csv): "eostab.frf-points" 2, the header first and the
/// provenance in NAME.provenance.json (1: as "#" lines before the header).
inline constexpr const char* kFrfPointsFormat = "eostab.frf-points";
inline constexpr int kFrfPointsFormatVersion = 2;
/// The PSD CSVs of jitter ("eostab.los-psd", "eostab.base-psd"): 2, laid out as the response CSVs.
inline constexpr int kPsdCsvFormatVersion = 2;

/// CSV of a response (kFrfCsvHeader, one row per requested frequency, the
/// measured frequency in the first column); a diverged point is a marked row:
/// its four values are "nan" (frf.json says why).
[[nodiscard]] std::string frf_csv(const std::vector<FrequencyPoint>& points);
/// "<controller>.frf.csv", or "<controller>.a<amplitude>.frf.csv" when `several` amplitudes.
[[nodiscard]] std::string frf_file_name(const std::string& controller, double amplitude, bool several);
/// The JSON of a stepped-sine run: settings, per controller and amplitude the
/// points (with status and message) and the derived figures.
[[nodiscard]] nlohmann::json frf_json(const Scenario& sc, const SteppedSineRequest& request,
                                      const std::vector<FrequencyResponse>& responses);
/// Stages <controller>[.a<amplitude>].frf.csv, frf.json and the Bode figure
/// bode_<input>_<output>.{png,svg} (all controllers and amplitudes overlaid)
/// in `tx`; the caller commits.
void write_frf_outputs(io::OutputTransaction& tx, const Scenario& sc, const SteppedSineRequest& request,
                       const std::vector<FrequencyResponse>& responses, bool figures = true);

[[nodiscard]] nlohmann::json margins_json(const Scenario& sc, const MarginsRequest& request,
                                          const std::vector<ControllerMargins>& results);
/// The aligned text table of `eostab margins`.
[[nodiscard]] std::string margins_table(const Scenario& sc, const MarginsRequest& request,
                                        const std::vector<ControllerMargins>& results);
/// Stages margins.json, <controller>.loop.csv (kFrfCsvHeader, the measured
/// L = -u_c/u_p) and bode_loop.{png,svg} in `tx`.
void write_margins_outputs(io::OutputTransaction& tx, const Scenario& sc, const MarginsRequest& request,
                           const std::vector<ControllerMargins>& results, bool figures = true);

[[nodiscard]] nlohmann::json jitter_json(const Scenario& sc, const JitterReport& report);
[[nodiscard]] std::string jitter_table(const Scenario& sc, const JitterReport& report);
/// Stages jitter.json, <controller>.los_psd.csv
/// (frequency_hz,psd_urad2_per_hz,cumulative_rms_urad), base_psd.csv
/// (frequency_hz,profile_psd_rad2_s2_per_hz,synthesized_psd_rad2_s2_per_hz)
/// for a PSD profile, and the figures los_psd, los_cumulative_rms, base_psd in `tx`.
void write_jitter_outputs(io::OutputTransaction& tx, const Scenario& sc, const JitterReport& report,
                          bool figures = true);

}  // namespace eostab::freq
