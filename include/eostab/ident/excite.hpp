// eostab: excitation signals for identification experiments (`eostab excite`,
// docs/identify.md): a command sequence to play on the hardware so that the
// recorded log is informative. Built on the shared signals of
// eostab/signal/signals.hpp (maximum-length PRBS, low-crest multisine).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eostab/signal/signals.hpp"

namespace eostab::ident {

enum class ExciteSignal : int {
  kPrbs = 0,       ///< "prbs": ±amplitude, a maximum-length sequence clocked every hold_samples
  kMultisine = 1,  ///< "multisine": Schroeder-phased, log-spaced lines, peak = amplitude
};

struct ExciteOptions {
  ExciteSignal signal{ExciteSignal::kPrbs};
  double amplitude_V{0.5};      ///< PRBS: the level ±A; multisine: the peak |u - mean|
  double mean_V{0.0};           ///< constant added to the signal
  double f_lo_hz{0.1};          ///< the band to excite [Hz]
  double f_hi_hz{20.0};
  double duration_s{60.0};      ///< total length (PRBS: whole periods that fit) [s]
  double sample_rate_hz{1000.0};
  int periods{1};               ///< repetitions of one period (for averaging noise over periods)
  int lines{0};                 ///< multisine lines; 0 = 30 or the grid lines in the band if fewer
  std::uint64_t seed{0};        ///< a circular shift of the period: the same spectrum, another realisation
  double limit_V{0.0};          ///< |u| must stay within this (0 = no limit)
};

/// Checks options; throws ScenarioError naming the flag ("--band: ...").
void validate(const ExciteOptions& options);

struct Excitation {
  std::vector<double> t_s;
  std::vector<double> u_V;
  double period_s{0};          ///< one period
  int periods{1};
  double band_lo_hz{0};        ///< what the signal excites: PRBS 1/period .. 0.443 f_clock (its -3 dB point);
  double band_hi_hz{0};        ///< multisine: its lowest and highest line
  int prbs_order{0};           ///< PRBS register length (period 2^order - 1 clock periods)
  int hold_samples{0};         ///< PRBS clock period in samples
  std::vector<signal::Tone> tones;  ///< multisine lines (amplitudes after scaling to the peak)
  double crest_factor{0};      ///< max|u - mean| / RMS(u - mean)
  double rms_V{0};             ///< RMS of u - mean
};

/// The command sequence; throws ScenarioError naming the flag when the options
/// cannot be met (a band below 1/period, above Nyquist, an amplitude beyond the limit).
[[nodiscard]] Excitation make_excitation(const ExciteOptions& options);

/// CSV with the header `t_s,u_V`, one row per sample (shortest round-trip numbers).
[[nodiscard]] std::string excitation_csv(const Excitation& e);

}  // namespace eostab::ident
