// eostab: test signals shared by the chirp and multisine references, the
// stepped-sine frequency response and the excitation generator of
// identification. Pure functions of time (or of the sample index), with their
// first two time derivatives where a reference needs them. Deterministic.
#pragma once

#include <cstdint>
#include <string>
#include <span>
#include <vector>

#include "eostab/io/error.hpp"

namespace eostab::signal {

/// A value and its first two time derivatives at one instant.
struct Sample3 {
  double value{0};
  double rate{0};   ///< d/dt
  double accel{0};  ///< d²/dt²
};

enum class ChirpSweep : int {
  kLinear = 0,       ///< f(t) = f0 + (f1 - f0) t/T
  kLogarithmic = 1,  ///< f(t) = f0 (f1/f0)^(t/T)  (exponential sweep)
};

/// x(t) = A sin φ(t), the instantaneous frequency φ'(t)/2π sweeping f0 -> f1
/// over T seconds; after T the sweep holds at f1 with a continuous phase.
struct Chirp {
  double amplitude{1.0};
  double f0_hz{0.1};
  double f1_hz{10.0};
  double duration_s{10.0};
  ChirpSweep sweep{ChirpSweep::kLogarithmic};

  /// φ(t): linear 2π (f0 t + (f1 - f0) t²/(2T)); logarithmic 2π f0 T (k^(t/T) - 1)/ln k, k = f1/f0.
  [[nodiscard]] double phase_rad(double t_s) const noexcept;
  /// φ'(t)/2π [Hz].
  [[nodiscard]] double frequency_hz(double t_s) const noexcept;
  /// x = A sin φ, ẋ = A cos φ φ', ẍ = A (cos φ φ'' - sin φ φ'²); zero for t < 0.
  [[nodiscard]] Sample3 at(double t_s) const noexcept;
};

/// One line of a multisine.
struct Tone {
  double frequency_hz{1.0};
  double amplitude{1.0};
  double phase_rad{0.0};
};

/// x(t) = Σ a_k sin(2π f_k t + φ_k).
struct Multisine {
  std::vector<Tone> tones;
  [[nodiscard]] Sample3 at(double t_s) const noexcept;
};

/// A multisine of `lines` tones on the frequency grid k/period_s (k integer,
/// so the signal is periodic with period_s), log-spaced in [f_lo, f_hi] (the
/// nearest grid lines, duplicates dropped, so it may return fewer lines), equal
/// amplitudes scaled so that the RMS is rms, and phases that keep the crest
/// factor low: Schroeder's φ_k = -π k (k - 1)/K, then kMultisineClipIterations
/// rounds of clipping at 90 % of the peak and re-projection, keeping the
/// phase set with the lowest peak (deterministic;
/// crest factor about 2.5 for 20 log-spaced lines, against sqrt(2K) when all
/// phases agree). Throws OptionError on
/// bad arguments (the caller validates user input first and names the key).
inline constexpr int kMultisineClipIterations = 200;
[[nodiscard]] Multisine schroeder_multisine(double f_lo_hz, double f_hi_hz, int lines, double period_s,
                                            double rms);

/// Crest factor max|x| / RMS of a signal sampled over one period (n samples).
[[nodiscard]] double crest_factor(const Multisine& m, double period_s, int n);

/// Largest PRBS order (register length) supported.
inline constexpr int kMaxPrbsOrder = 24;

/// A maximum-length binary sequence (m-sequence) of a Fibonacci LFSR of
/// `order` bits (2..24, each checked to be maximum-length by the tests), as ±1, starting from the all-ones register; its
/// period is 2^order - 1 and one period holds 2^(order-1) values +1.
/// `length` values are returned (the sequence repeats). Throws
/// OptionError for an unsupported order.
[[nodiscard]] std::vector<int> prbs(int order, std::size_t length);

/// 2^order - 1.
[[nodiscard]] constexpr std::uint64_t prbs_period(int order) noexcept {
  return (std::uint64_t{1} << order) - 1;
}

/// The trailing moving RMS of x over `window` samples (eq. M1):
/// r_k = sqrt((1/n_k) sum_{j = k - n_k + 1}^{k} x_j^2), n_k = min(window, k + 1),
/// so the first samples average what there is. A non-finite sample makes the
/// RMS of every window holding it NaN. window >= 1; an empty x gives an empty result.
[[nodiscard]] std::vector<double> moving_rms(std::span<const double> x, std::size_t window);

}  // namespace eostab::signal
