#include "eostab/sim/base_motion.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "eostab/sim/random.hpp"

namespace eostab {

BaseProfile parse_base_profile_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  BaseProfile p;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "t_s,rate_rad_s")
        throw std::runtime_error(source + ":" + std::to_string(lineno) + ": header must be t_s,rate_rad_s (got \"" +
                                 line + "\")");
      header = true;
      continue;
    }
    const char* b = line.data();
    const char* e = line.data() + line.size();
    double t = 0, w = 0;
    auto r1 = std::from_chars(b, e, t);
    if (r1.ec != std::errc{} || r1.ptr == e || *r1.ptr != ',')
      throw std::runtime_error(source + ":" + std::to_string(lineno) + ": expected t_s,rate_rad_s numbers");
    auto r2 = std::from_chars(r1.ptr + 1, e, w);
    if (r2.ec != std::errc{} || r2.ptr != e || !std::isfinite(t) || !std::isfinite(w))
      throw std::runtime_error(source + ":" + std::to_string(lineno) + ": expected t_s,rate_rad_s numbers");
    if (!p.t_s.empty() && !(t > p.t_s.back()))
      throw std::runtime_error(source + ":" + std::to_string(lineno) + ": t_s must increase strictly");
    p.t_s.push_back(t);
    p.rate_rad_s.push_back(w);
  }
  if (p.t_s.empty()) throw std::runtime_error(source + ": no samples (expected header t_s,rate_rad_s and rows)");
  return p;
}

BaseMotion::BaseMotion(const BaseMotionSpec& spec, double duration_s, std::uint64_t seed)
    : kind_(spec.kind),
      amplitude_(spec.amplitude_rad_s),
      frequency_(spec.frequency_rad_s),
      phase_(spec.phase_rad),
      profile_(spec.profile) {
  if (kind_ == BaseMotionKind::kRandom) {
    period_ = spec.sample_period_s;
    const auto n = static_cast<std::size_t>(std::ceil(duration_s / period_)) + 2;
    uniform_.resize(n);
    Rng rng(seed);
    const double tau = 1.0 / (6.283185307179586 * spec.bandwidth_hz);
    const double phi = std::exp(-period_ / tau);
    const double drive = spec.rms_rad_s * std::sqrt(-std::expm1(-2.0 * period_ / tau));
    // x_0 ~ N(0, σ²);  x_{k+1} = φ x_k + σ sqrt(1 - φ²) n_k
    double x = spec.rms_rad_s * rng.normal();
    for (std::size_t k = 0; k < n; ++k) {
      uniform_[k] = x;
      x = phi * x + drive * rng.normal();
    }
  }
  if (kind_ == BaseMotionKind::kCsv && (!profile_ || profile_->t_s.empty())) kind_ = BaseMotionKind::kNone;
}

double BaseMotion::eval(double t) const noexcept {
  switch (kind_) {
    case BaseMotionKind::kNone: return 0.0;
    case BaseMotionKind::kSine: return amplitude_ * std::sin(frequency_ * t + phase_);
    case BaseMotionKind::kRandom: {
      const double pos = (t - t0_) / period_;
      if (!(pos > 0.0)) return uniform_.front();
      const auto k = static_cast<std::size_t>(pos);
      if (k + 1 >= uniform_.size()) return uniform_.back();
      const double f = pos - static_cast<double>(k);
      return uniform_[k] + f * (uniform_[k + 1] - uniform_[k]);
    }
    case BaseMotionKind::kCsv: {
      const std::vector<double>& ts = profile_->t_s;
      const std::vector<double>& ws = profile_->rate_rad_s;
      if (t <= ts.front()) return ws.front();
      if (t >= ts.back()) return ws.back();
      const auto it = std::upper_bound(ts.begin(), ts.end(), t);
      const auto j = static_cast<std::size_t>(it - ts.begin());
      const double f = (t - ts[j - 1]) / (ts[j] - ts[j - 1]);
      return ws[j - 1] + f * (ws[j] - ws[j - 1]);
    }
  }
  return 0.0;
}

}  // namespace eostab
