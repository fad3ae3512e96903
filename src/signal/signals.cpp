#include "eostab/signal/signals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "eostab/io/error.hpp"

namespace eostab::signal {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace

double Chirp::phase_rad(double t) const noexcept {
  if (t <= 0.0) return 0.0;
  const double T = duration_s;
  const double tt = std::min(t, T);
  double ph = 0.0;
  if (sweep == ChirpSweep::kLinear) {
    ph = kTwoPi * (f0_hz * tt + (f1_hz - f0_hz) * tt * tt / (2.0 * T));  // 2π (f0 t + (f1 - f0) t²/(2T))
  } else {
    const double lk = std::log(f1_hz / f0_hz);
    // 2π f0 T (k^(t/T) - 1)/ln k, the integral of 2π f0 k^(t/T); f0 T t/T at k = 1
    ph = lk == 0.0 ? kTwoPi * f0_hz * tt : kTwoPi * f0_hz * T * std::expm1(lk * tt / T) / lk;
  }
  if (t > T) ph += kTwoPi * f1_hz * (t - T);  // held at f1 after the sweep, phase continuous
  return ph;
}

double Chirp::frequency_hz(double t) const noexcept {
  if (t >= duration_s) return f1_hz;
  const double tt = std::max(t, 0.0);
  if (sweep == ChirpSweep::kLinear) return f0_hz + (f1_hz - f0_hz) * tt / duration_s;
  return f0_hz * std::pow(f1_hz / f0_hz, tt / duration_s);
}

Sample3 Chirp::at(double t) const noexcept {
  if (t < 0.0) return {};
  const double ph = phase_rad(t);
  const double w = kTwoPi * frequency_hz(t);  // φ'
  double w_dot = 0.0;                         // φ''
  if (t < duration_s) {
    w_dot = sweep == ChirpSweep::kLinear ? kTwoPi * (f1_hz - f0_hz) / duration_s
                                         : w * std::log(f1_hz / f0_hz) / duration_s;
  }
  const double s = std::sin(ph), c = std::cos(ph);
  return {amplitude * s, amplitude * c * w, amplitude * (c * w_dot - s * w * w)};
}

Sample3 Multisine::at(double t) const noexcept {
  Sample3 out;
  for (const Tone& k : tones) {
    const double w = kTwoPi * k.frequency_hz;
    const double ph = w * t + k.phase_rad;
    const double s = std::sin(ph), c = std::cos(ph);
    out.value += k.amplitude * s;
    out.rate += k.amplitude * w * c;
    out.accel -= k.amplitude * w * w * s;
  }
  return out;
}

Multisine schroeder_multisine(double f_lo, double f_hi, int lines, double period_s, double rms) {
  if (!(f_lo > 0.0) || !(f_hi >= f_lo) || !std::isfinite(f_hi))
    throw OptionError("f_lo_hz", "expected 0 < f_lo_hz <= f_hi_hz (got " + std::to_string(f_lo) + ", " + std::to_string(f_hi) + ")");
  if (lines < 1) throw OptionError("lines", "expected at least one line (got " + std::to_string(lines) + ")");
  if (!(period_s > 0.0) || !std::isfinite(period_s)) throw OptionError("period_s", "expected > 0 [s]");
  if (!(rms > 0.0) || !std::isfinite(rms)) throw OptionError("rms", "expected > 0");
  // Lines on the grid k/P nearest to log-spaced targets, duplicates dropped.
  std::vector<long long> ks;
  for (int i = 0; i < lines; ++i) {
    const double frac = lines == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(lines - 1);
    const double f = f_lo * std::pow(f_hi / f_lo, frac);
    const long long k = std::max(1LL, std::llround(f * period_s));
    if (ks.empty() || ks.back() != k) ks.push_back(k);
  }
  Multisine m;
  const std::size_t K = ks.size();
  const auto n = static_cast<double>(K);
  const double a = rms * std::sqrt(2.0 / n);  // RMS of K equal sines: a sqrt(K/2)
  std::vector<double> phase(K);
  for (std::size_t i = 0; i < K; ++i) {
    const double k = static_cast<double>(i + 1);
    phase[i] = -std::numbers::pi * k * (k - 1.0) / n;  // Schroeder: φ_k = -π k (k - 1)/K
  }
  // Schroeder's phases assume consecutive harmonics; on a sparse (log-spaced)
  // grid they leave a crest factor near 3. A fixed number of clipping
  // iterations lowers it: clip x(t) at 90 % of its peak, keep each line's
  // phase of the clipped signal's projection, repeat (amplitudes unchanged).
  const std::size_t samples = static_cast<std::size_t>(std::max<long long>(1024, 8 * ks.back()));
  std::vector<double> sin_tab(K * samples), cos_tab(K * samples);
  for (std::size_t i = 0; i < K; ++i)
    for (std::size_t j = 0; j < samples; ++j) {
      const double arg = kTwoPi * static_cast<double>(ks[i]) * static_cast<double>(j) / static_cast<double>(samples);
      sin_tab[i * samples + j] = std::sin(arg);
      cos_tab[i * samples + j] = std::cos(arg);
    }
  std::vector<double> x(samples);
  std::vector<double> best = phase;
  double best_peak = std::numeric_limits<double>::infinity();  // the RMS is the same for every phase set
  for (int iter = 0; iter <= kMultisineClipIterations && K > 1; ++iter) {
    std::fill(x.begin(), x.end(), 0.0);
    for (std::size_t i = 0; i < K; ++i) {
      const double cp = std::cos(phase[i]), sp = std::sin(phase[i]);  // sin(wt + φ) = sin wt cos φ + cos wt sin φ
      for (std::size_t j = 0; j < samples; ++j) x[j] += sin_tab[i * samples + j] * cp + cos_tab[i * samples + j] * sp;
    }
    double peak = 0.0;
    for (double v : x) peak = std::max(peak, std::fabs(v));
    if (peak < best_peak) {  // keep the best phase set seen: clipping is not monotone
      best_peak = peak;
      best = phase;
    }
    const double lim = 0.9 * peak;
    for (double& v : x) v = std::clamp(v, -lim, lim);
    for (std::size_t i = 0; i < K; ++i) {
      double ps = 0.0, pc = 0.0;
      for (std::size_t j = 0; j < samples; ++j) {
        ps += x[j] * sin_tab[i * samples + j];
        pc += x[j] * cos_tab[i * samples + j];
      }
      phase[i] = std::atan2(pc, ps);
    }
  }
  for (std::size_t i = 0; i < K; ++i) m.tones.push_back({static_cast<double>(ks[i]) / period_s, a, best[i]});
  return m;
}

double crest_factor(const Multisine& m, double period_s, int n) {
  double peak = 0.0, sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = m.at(period_s * static_cast<double>(i) / static_cast<double>(n)).value;
    peak = std::max(peak, std::fabs(v));
    sq += v * v;
  }
  const double rms = std::sqrt(sq / static_cast<double>(n));
  return rms > 0.0 ? peak / rms : 0.0;
}

std::vector<int> prbs(int order, std::size_t length) {
  // Feedback taps of maximum-length Fibonacci LFSRs (primitive trinomials and
  // pentanomials); a_k = XOR over the taps t of a_(k - t). The test checks the
  // period 2^n - 1 of every order.
  static constexpr int kTaps[kMaxPrbsOrder + 1][4] = {
      {0},         {0},          {2, 1},          {3, 2},          {4, 3},   {5, 3},   {6, 5},
      {7, 6},      {8, 6, 5, 4}, {9, 5},          {10, 7},         {11, 9},  {12, 11, 10, 4},
      {13, 12, 11, 8}, {14, 13, 12, 2}, {15, 14}, {16, 15, 13, 4}, {17, 14}, {18, 11}, {19, 18, 17, 14},
      {20, 17},    {21, 19},     {22, 21},        {23, 18},        {24, 23, 22, 17}};
  if (order < 2 || order > kMaxPrbsOrder)
    throw OptionError("order", "expected a PRBS order in [2, " + std::to_string(kMaxPrbsOrder) + "]");
  const std::uint32_t mask = static_cast<std::uint32_t>(prbs_period(order));
  std::uint32_t reg = mask;  // bit (t - 1) holds a_(k - t); all ones to start
  std::vector<int> out(length);
  for (std::size_t i = 0; i < length; ++i) {
    std::uint32_t b = 0;
    for (int t : kTaps[order])
      if (t > 0) b ^= (reg >> (t - 1)) & 1u;
    reg = ((reg << 1) | b) & mask;
    out[i] = b != 0 ? 1 : -1;
  }
  return out;
}

std::vector<double> moving_rms(std::span<const double> x, std::size_t window) {
  // eq. M1, with the window's sum of squares kept as it slides and computed
  // afresh once per window (the running difference's round-off does not pile
  // up over a long trace), and exactly for a window holding a NaN
  const std::size_t w = std::max<std::size_t>(window, 1);
  std::vector<double> out(x.size());
  double sum = 0;
  std::size_t nans = 0;  // non-finite samples in the window
  for (std::size_t k = 0; k < x.size(); ++k) {
    const bool nan_in = !std::isfinite(x[k]);  // NaN or ±inf: the window's RMS is undefined
    nans += nan_in ? 1 : 0;
    if (!nan_in) sum += x[k] * x[k];
    if (k >= w) {
      const double old = x[k - w];
      if (!std::isfinite(old)) --nans;
      else sum -= old * old;
    }
    const std::size_t n = std::min(w, k + 1);
    if (k % w == w - 1 && nans == 0) {  // afresh
      sum = 0;
      for (std::size_t j = k + 1 - n; j <= k; ++j) sum += x[j] * x[j];
    }
    out[k] = nans > 0 ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(std::max(sum, 0.0) / static_cast<double>(n));
  }
  return out;
}

}  // namespace eostab::signal
