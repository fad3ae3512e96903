// eostab: spectra of sampled signals. A radix-2 FFT (for the base-motion
// synthesis of a PSD profile and for Welch's method) and Welch's averaged
// periodogram, one-sided, in density units (unit² per Hz), Hann window, 50 %
// overlap, each segment's mean removed: the conventions of MATLAB's pwelch and
// SciPy's signal.welch(scaling="density", detrend="constant").
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

#include "eostab/io/error.hpp"

namespace eostab::signal {

/// Whether n is a power of two (n >= 1).
[[nodiscard]] constexpr bool is_power_of_two(std::size_t n) noexcept { return n != 0 && (n & (n - 1)) == 0; }
/// The smallest power of two >= n (n >= 1).
[[nodiscard]] std::size_t next_power_of_two(std::size_t n) noexcept;

/// In-place discrete Fourier transform X_k = Σ_n x_n e^(∓2πi kn/N) (sign -1
/// forward, +1 inverse; no 1/N scaling). N must be a power of two
/// (OptionError otherwise). Iterative radix-2, twiddles computed
/// directly (no recurrence), so the error grows as log N.
void fft(std::vector<std::complex<double>>& x, int sign = -1);

struct Spectrum {
  std::vector<double> frequency_hz;  ///< 0, Δf, ..., fs/2 (Δf = fs / segment)
  std::vector<double> density;       ///< one-sided PSD [unit²/Hz]
  std::size_t segment{0};            ///< samples per segment
  std::size_t segments{0};           ///< segments averaged
};

/// Welch's PSD estimate of x sampled at sample_rate_hz with segments of
/// `segment` samples (a power of two, at most x.size()), 50 % overlap, Hann
/// window w: P_k = c |Σ_n w_n (x_n - mean) e^(-2πi kn/L)|² / (fs Σ w_n²), c = 2
/// except at 0 and fs/2 (c = 1), averaged over the segments. Throws
/// OptionError for a bad segment length.
[[nodiscard]] Spectrum welch(const std::vector<double>& x, double sample_rate_hz, std::size_t segment);

/// The Welch segment length used when the caller does not choose one: the
/// largest power of two <= n/4 (about 7 averaged segments), at least 16 and
/// at most min(n, 65536). n must be >= 16.
[[nodiscard]] std::size_t default_welch_segment(std::size_t n) noexcept;

/// The share of x's variance below the first bin of welch(x, fs, segment),
/// which the estimate cannot resolve because each segment's mean is removed
/// (docs/jitter.md, eq. J1):
///   share = (1/J) Σ_j (m_j − x̄)² / σ²,
/// m_j the mean of Welch's segment j (start j·segment/2, j = 0 .. J−1), x̄ and
/// σ² = (1/n) Σ (x_i − x̄)² the mean and variance of all of x. For segments
/// that tile x without overlap it is exactly σ² minus the segments' mean
/// within-segment variance, over σ² (the law of total variance). 0 when σ² = 0.
/// Throws OptionError for a bad segment length, as welch().
[[nodiscard]] double variance_share_below_first_bin(const std::vector<double>& x, std::size_t segment);

/// Cumulative RMS sqrt(∫_0^f S df') of a one-sided PSD on an even grid, by the
/// trapezoid rule; the last value is the RMS the spectrum accounts for.
[[nodiscard]] std::vector<double> cumulative_rms(const Spectrum& s);

}  // namespace eostab::signal
