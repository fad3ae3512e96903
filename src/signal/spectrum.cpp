#include "eostab/signal/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "eostab/io/error.hpp"

namespace eostab::signal {

std::size_t next_power_of_two(std::size_t n) noexcept {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

void fft(std::vector<std::complex<double>>& x, int sign) {
  const std::size_t n = x.size();
  if (!is_power_of_two(n)) throw OptionError("length", "expected a power of two (got " + std::to_string(n) + ")");
  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; (j & bit) != 0; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  const double s = sign < 0 ? -1.0 : 1.0;
  // Butterflies of length len: X_k = E_k + w^k O_k, X_(k+len/2) = E_k - w^k O_k, w = e^(∓2πi/len).
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    const double step = s * 2.0 * std::numbers::pi / static_cast<double>(len);
    for (std::size_t k = 0; k < half; ++k) {
      const double a = step * static_cast<double>(k);
      const std::complex<double> w(std::cos(a), std::sin(a));
      for (std::size_t i = k; i < n; i += len) {
        const std::complex<double> t = w * x[i + half];
        x[i + half] = x[i] - t;
        x[i] += t;
      }
    }
  }
}

std::size_t default_welch_segment(std::size_t n) noexcept {
  std::size_t seg = 16;
  while (seg * 2 <= n / 4 && seg * 2 <= 65536) seg *= 2;
  return std::min(seg, n);
}

Spectrum welch(const std::vector<double>& x, double fs, std::size_t segment) {
  if (!is_power_of_two(segment) || segment < 2 || segment > x.size())
    throw OptionError("segment", "expected a power of two between 2 and the signal length (got " + std::to_string(segment) + ")");
  if (!(fs > 0.0)) throw OptionError("sample_rate_hz", "expected > 0 [Hz]");
  const std::size_t hop = segment / 2;
  std::vector<double> w(segment);
  double w2 = 0.0;
  for (std::size_t i = 0; i < segment; ++i) {
    // Periodic Hann window (SciPy's default "hann", sym=False): w = sin²(π n/L).
    const double sn = std::sin(std::numbers::pi * static_cast<double>(i) / static_cast<double>(segment));
    w[i] = sn * sn;
    w2 += w[i] * w[i];
  }
  Spectrum out;
  out.segment = segment;
  const std::size_t bins = segment / 2 + 1;
  out.frequency_hz.resize(bins);
  out.density.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k)
    out.frequency_hz[k] = fs * static_cast<double>(k) / static_cast<double>(segment);
  std::vector<std::complex<double>> buf(segment);
  for (std::size_t start = 0; start + segment <= x.size(); start += hop) {
    double mean = 0.0;
    for (std::size_t i = 0; i < segment; ++i) mean += x[start + i];
    mean /= static_cast<double>(segment);
    for (std::size_t i = 0; i < segment; ++i) buf[i] = {(x[start + i] - mean) * w[i], 0.0};
    fft(buf, -1);
    for (std::size_t k = 0; k < bins; ++k) out.density[k] += std::norm(buf[k]);
    ++out.segments;
  }
  for (std::size_t k = 0; k < bins; ++k) {
    const double c = (k == 0 || k == bins - 1) ? 1.0 : 2.0;  // one-sided: fold the negative frequencies
    out.density[k] *= c / (fs * w2 * static_cast<double>(out.segments));
  }
  return out;
}

double variance_share_below_first_bin(const std::vector<double>& x, std::size_t segment) {
  if (!is_power_of_two(segment) || segment < 2 || segment > x.size())
    throw OptionError("segment", "expected a power of two between 2 and the signal length (got " + std::to_string(segment) + ")");
  const double n = static_cast<double>(x.size());
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= n;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= n;
  if (!(var > 0.0)) return 0.0;
  // share = (1/J) Σ_j (m_j − x̄)² / σ²   (eq. J1), over the segments welch() averages
  const std::size_t hop = segment / 2;
  double sum = 0.0;
  std::size_t segments = 0;
  for (std::size_t start = 0; start + segment <= x.size(); start += hop) {
    double m = 0.0;
    for (std::size_t i = 0; i < segment; ++i) m += x[start + i] - mean;  // about x̄: no cancellation
    m /= static_cast<double>(segment);
    sum += m * m;
    ++segments;
  }
  return sum / static_cast<double>(segments) / var;
}

std::vector<double> cumulative_rms(const Spectrum& s) {
  std::vector<double> out(s.density.size(), 0.0);
  double acc = 0.0;
  for (std::size_t k = 1; k < s.density.size(); ++k) {
    acc += 0.5 * (s.density[k - 1] + s.density[k]) * (s.frequency_hz[k] - s.frequency_hz[k - 1]);
    out[k] = std::sqrt(acc);
  }
  return out;
}

}  // namespace eostab::signal
