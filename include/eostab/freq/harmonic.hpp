// eostab: first-harmonic (and higher) estimates of a sampled signal over a
// window of exactly N samples holding K whole periods of the fundamental, the
// DFT bins K, 2K, ... of the window (coherent sampling: no leakage, no window):
//
//   X_h = (2/N) Σ_{n=0}^{N-1} x_n e^(-2πi h K n/N),   x_n ≈ x̄ + Σ_h |X_h| sin(2π h K n/N + arg X_h + π/2)
//
// so that a sine A sin(2π K n/N + φ) gives X_1 = A e^(i(φ - π/2)): the ratio of
// two such estimates is the complex gain at the fundamental. The accumulator
// runs sample by sample (a rotating phasor per harmonic, re-seeded from the
// exact angle every 1024 samples, so the error does not grow with N) and
// never allocates after construction. Also
//   AC power   P_ac = (1/N) Σ (x_n - x̄)²
//   coherence  (|X_1|²/2) / P_ac   (1 for a pure sine; the share of the AC power at the fundamental)
//   THD        sqrt(Σ_{h=2}^{H} |X_h|²) / |X_1|   (harmonics below the Nyquist rate only)
#pragma once

#include <complex>
#include <cstdint>
#include <vector>

namespace eostab::freq {

struct HarmonicEstimate {
  std::complex<double> first{};            ///< X_1
  std::vector<std::complex<double>> bins;  ///< X_1 .. X_H (H = harmonics kept)
  double mean{0};                          ///< x̄
  double ac_power{0};                      ///< P_ac
  double coherence{0};                     ///< (|X_1|²/2)/P_ac, 0 when P_ac = 0
  double thd{0};                           ///< 0 when X_1 = 0 or only one harmonic is kept
  std::int64_t samples{0};
};

class HarmonicAccumulator {
 public:
  /// A window of `samples` samples holding `periods` periods of the
  /// fundamental (both >= 1); harmonics 1..`harmonics` are estimated, those at
  /// or above the Nyquist rate (h periods >= samples/2) dropped.
  HarmonicAccumulator(std::int64_t samples, std::int64_t periods, int harmonics);

  /// The next sample of the window; samples past the window are ignored.
  void add(double x) noexcept;
  [[nodiscard]] bool complete() const noexcept { return n_ == samples_; }
  [[nodiscard]] std::int64_t count() const noexcept { return n_; }
  /// The estimate over the samples added so far (the whole window once complete()).
  [[nodiscard]] HarmonicEstimate result() const;
  /// X_1 over the first half of the window (valid once half the window is in;
  /// the half holds whole periods when `samples` and `periods` are even).
  [[nodiscard]] std::complex<double> first_half() const noexcept { return first_half_; }
  /// X_1 over the second half.
  [[nodiscard]] std::complex<double> second_half() const noexcept;
  [[nodiscard]] int harmonics() const noexcept { return static_cast<int>(sum_.size()); }

 private:
  void reseed() noexcept;
  std::int64_t samples_, periods_;
  std::int64_t n_{0};
  std::vector<std::complex<double>> sum_;    ///< Σ x_n z_h^n
  std::vector<std::complex<double>> phase_;  ///< z_h^n, the current e^(-2πi h K n/N)
  std::vector<std::complex<double>> step_;   ///< z_h
  std::complex<double> first_half_{};
  std::complex<double> sum_at_half_{};
  double sum_x_{0}, sum_x2_{0};
  double shift_{0};  ///< first sample, subtracted before squaring (precision of P_ac)
};

}  // namespace eostab::freq
