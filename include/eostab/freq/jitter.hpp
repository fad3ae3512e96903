// eostab: line-of-sight (LOS) jitter of each controller under the scenario's
// base motion (docs/jitter.md). For this single-axis model the
// LOS error is the inertial pointing error of the pitch axis, e = θ - θ_d (θ
// is the payload's inertial angle: the carrier's rate reaches it only through
// the bearing friction on ω - ω_base). Over a window at the end of the run:
// the jitter RMS and peak of e - ē (ē, the pointing bias, apart), its Welch
// PSD and the cumulative RMS sqrt(∫_0^f S df') that shows where in frequency
// the jitter comes from. For a PSD base-motion profile, the synthesised base
// rate is checked against the profile (Welch PSD by octave band, RMS).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eostab/signal/spectrum.hpp"
#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::freq {

struct JitterSettings {
  double window_s{0};      ///< 0: [metrics] los_window_s if set, else duration_s - transient_s [s]
  std::size_t segment{0};  ///< Welch segment in samples (a power of two); 0 = segment_s, else signal::default_welch_segment
  /// Welch segment as a duration [s] (0 = not given): the longest power of two
  /// of trace samples not longer than it; not with `segment`. A longer segment
  /// resolves lower frequencies (first bin 1/segment_s).
  double segment_s{0};
  std::vector<std::string> controllers;  ///< names; empty = every controller
  unsigned jobs{0};
};

struct ControllerJitter {
  std::string controller;
  bool diverged{false};
  std::string message;
  double rms_urad{0}, peak_urad{0}, mean_urad{0};  ///< of e - ē (RMS, peak) and ē, over the window
  signal::Spectrum psd;                            ///< Welch PSD of e - ē [µrad²/Hz]
  /// The share of the jitter's variance below the PSD's first bin (its segment
  /// means, eq. J1: signal::variance_share_below_first_bin), in [0, 1].
  double variance_share_below_first_bin{0};
  std::vector<double> cumulative_rms_urad;         ///< sqrt(∫_0^f S df') [µrad]
};

/// The profile and the synthesised base rate, averaged over octave bands.
struct OctaveBand {
  double f_lo_hz{0}, f_hi_hz{0};
  double profile_mean{0};      ///< ∫ S df / (f_hi - f_lo) of the profile [(rad/s)²/Hz]
  double synthesized_mean{0};  ///< mean Welch density of the synthesised rate over the band's bins
  double error_db{0};          ///< 10 log10(synthesized / profile)
};

struct BaseMotionCheck {
  bool available{false};            ///< the scenario's base motion is a PSD profile
  double profile_rms_rad_s{0};      ///< sqrt(∫ S df) of the profile
  double synthesized_rms_rad_s{0};  ///< RMS of the synthesised samples over [0, duration_s]
  double sample_period_s{0};
  signal::Spectrum synthesized;     ///< Welch PSD of the synthesised rate over [0, duration_s]
  std::vector<double> profile_psd;  ///< S(f) at synthesized.frequency_hz
  std::vector<OctaveBand> bands;
};

struct JitterReport {
  double window_s{0};
  double sample_period_s{0};  ///< of the trace the jitter is computed from (the scenario's log_period_s)
  std::vector<ControllerJitter> controllers;
  BaseMotionCheck base;
};

/// Octave bands [f, 2f) from the profile's first non-zero frequency (or 8
/// Welch bins, if higher: below, the estimate is biased low) to its last, the
/// last band cut there;
/// bands where the profile is zero or that hold no Welch bin are skipped.
[[nodiscard]] std::vector<OctaveBand> octave_bands(const PsdProfile& profile, const signal::Spectrum& synthesized);

/// The base-rate check of a scenario with a PSD profile (available = false otherwise).
[[nodiscard]] BaseMotionCheck check_base_motion(const Scenario& sc, std::size_t segment = 0);

/// Simulates every requested controller and measures its LOS jitter. Throws
/// OptionError (key: the settings' field) for a window longer than the run or shorter than 16
/// trace samples, or a bad segment or segment_s (or both given).
[[nodiscard]] JitterReport analyze_jitter(const Scenario& sc, const JitterSettings& settings);

}  // namespace eostab::freq
