#include "eostab/freq/jitter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "eostab/sim/random.hpp"
#include "eostab/sim/simulator.hpp"
#include "parallel.hpp"
#include "common.hpp"

namespace eostab::freq {

namespace {
using detail::num6;

double window_of(const Scenario& sc, const JitterSettings& st) {
  if (st.window_s > 0.0) return st.window_s;
  if (sc.metrics.los_window_s > 0.0) return sc.metrics.los_window_s;
  return sc.duration_s - sc.metrics.transient_s;
}
}  // namespace

std::vector<OctaveBand> octave_bands(const PsdProfile& profile, const signal::Spectrum& s) {
  std::vector<OctaveBand> out;
  if (profile.frequency_hz.empty() || s.frequency_hz.size() < 2) return out;
  double first = 0.0;
  for (std::size_t i = 0; i < profile.frequency_hz.size(); ++i)
    if (profile.psd_rad2_s2_per_hz[i] > 0.0 ||
        (i + 1 < profile.frequency_hz.size() && profile.psd_rad2_s2_per_hz[i + 1] > 0.0)) {
      first = profile.frequency_hz[i];
      break;
    }
  const double df = s.frequency_hz[1] - s.frequency_hz[0];
  const double last = std::min(profile.highest_nonzero_hz(), s.frequency_hz.back());
  // Below 8 bins the estimate is biased low: each segment's mean is removed and
  // the Hann window's main lobe (±2 bins) reaches the emptied bins near 0 Hz.
  for (double lo = std::max(first, 8.0 * df); lo < last; lo *= 2.0) {
    const double hi = std::min(2.0 * lo, last);
    OctaveBand b;
    b.f_lo_hz = lo;
    b.f_hi_hz = hi;
    b.profile_mean = profile.integral(lo, hi) / (hi - lo);
    double sum = 0.0;
    int bins = 0;
    for (std::size_t k = 0; k < s.frequency_hz.size(); ++k)
      if (s.frequency_hz[k] >= lo && s.frequency_hz[k] < hi) {
        sum += s.density[k];
        ++bins;
      }
    if (bins == 0 || !(b.profile_mean > 0.0)) continue;
    b.synthesized_mean = sum / bins;
    b.error_db = 10.0 * std::log10(b.synthesized_mean / b.profile_mean);
    out.push_back(b);
  }
  return out;
}

BaseMotionCheck check_base_motion(const Scenario& sc, std::size_t segment) {
  BaseMotionCheck c;
  const BaseMotionSpec& spec = sc.base_motion;
  if (spec.kind != BaseMotionKind::kPsd || !spec.psd) return c;
  c.available = true;
  c.sample_period_s = spec.sample_period_s;
  c.profile_rms_rad_s = spec.psd->rms_rad_s();
  // The samples the simulator interpolates, over the run.
  const BaseMotion bm(spec, sc.duration_s, derive_seed(sc.seed, kStreamBaseMotion));
  const auto n = static_cast<std::size_t>(std::floor(sc.duration_s / spec.sample_period_s + 1e-9)) + 1;
  std::vector<double> x(n);
  double sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = bm.rate_rad_s(static_cast<double>(i) * spec.sample_period_s);
    sq += x[i] * x[i];
  }
  c.synthesized_rms_rad_s = std::sqrt(sq / static_cast<double>(n));
  if (n < 16) return c;
  const std::size_t seg =
      segment == 0 ? signal::default_welch_segment(n) : std::min(segment, signal::next_power_of_two(n) / 2);
  c.synthesized = signal::welch(x, 1.0 / spec.sample_period_s, seg);
  c.profile_psd.resize(c.synthesized.frequency_hz.size());
  for (std::size_t k = 0; k < c.profile_psd.size(); ++k) c.profile_psd[k] = spec.psd->at(c.synthesized.frequency_hz[k]);
  c.bands = octave_bands(*spec.psd, c.synthesized);
  return c;
}

JitterReport analyze_jitter(const Scenario& sc, const JitterSettings& st) {
  JitterReport rep;
  // NaN is not "the default"; std::isfinite first, so that a NaN raises no FE_INVALID (trapped in the sanitizer build)
  if (!std::isfinite(st.window_s) || st.window_s < 0.0)
    throw OptionError("window_s", "expected a window in (0, duration_s = " + num6(sc.duration_s) +
                                      "] s, or 0 for the default (got " + num6(st.window_s) + ")");
  rep.window_s = window_of(sc, st);
  if (!(rep.window_s > 0.0) || rep.window_s > sc.duration_s + 1e-12)
    throw OptionError("window_s", "expected in (0, duration_s = " + num6(sc.duration_s) + "] s (got " +
                                      num6(rep.window_s) + ")");
  rep.sample_period_s = sc.simulation.log_period_s;
  const auto samples = static_cast<std::size_t>(std::floor(rep.window_s / rep.sample_period_s + 1e-9)) + 1;
  if (samples < 16)
    throw OptionError("window_s", "expected at least 16 trace samples of log_period_s = " +
                                      num6(rep.sample_period_s) + " s (got " + num6(static_cast<double>(samples)) + ")");
  if (st.segment != 0 && (!signal::is_power_of_two(st.segment) || st.segment < 16 || st.segment > samples))
    throw OptionError("segment", "expected a power of two between 16 and the window's " +
                                     num6(static_cast<double>(samples)) + " samples (got " +
                                     num6(static_cast<double>(st.segment)) + ")");
  std::size_t segment = st.segment;  // 0: the default for the window's samples
  if (!std::isfinite(st.segment_s) || st.segment_s < 0.0)
    throw OptionError("segment_s", "expected a duration > 0 [s], or 0 for the default (got " + num6(st.segment_s) + ")");
  if (st.segment_s > 0.0) {
    if (st.segment != 0)
      throw OptionError("segment_s", "give the segment in samples or in seconds, not both (got segment = " +
                                         num6(static_cast<double>(st.segment)) + ")");
    // The longest power of two of trace samples not longer than segment_s.
    const double fit = std::floor(st.segment_s / rep.sample_period_s + 1e-9);
    if (fit < 16.0 || st.segment_s > rep.window_s * (1.0 + 1e-12))
      throw OptionError("segment_s", "expected from 16 trace samples (" + num6(16.0 * rep.sample_period_s) +
                                         " s) to the window (" + num6(rep.window_s) + " s) (got " + num6(st.segment_s) +
                                         ")");
    std::size_t seg = 16;
    while (static_cast<double>(2 * seg) <= fit && 2 * seg <= samples) seg *= 2;
    segment = seg;
  }
  std::vector<const ControllerSpec*> ctrls;
  for (const ControllerSpec& c : sc.controllers)
    if (st.controllers.empty() ||
        std::find(st.controllers.begin(), st.controllers.end(), c.name) != st.controllers.end())
      ctrls.push_back(&c);
  for (const std::string& name : st.controllers)
    if (std::none_of(sc.controllers.begin(), sc.controllers.end(),
                     [&](const ControllerSpec& c) { return c.name == name; }))
      throw OptionError("controllers", "no controller \"" + name + "\" in " + sc.source);
  rep.controllers.resize(ctrls.size());
  detail::parallel_for(ctrls.size(), st.jobs, [&](std::size_t i) {
    ControllerJitter& j = rep.controllers[i];
    const SimResult r = simulate(sc, *ctrls[i]);
    j.controller = r.controller;
    if (r.diverged) {
      j.diverged = true;
      j.message = r.message;
      return;
    }
    const Trace& tr = r.trace;
    const double t_from = tr.t_s.back() - rep.window_s;
    std::size_t first = tr.size();
    while (first > 0 && tr.t_s[first - 1] >= t_from - 1e-9 * rep.sample_period_s) --first;
    std::vector<double> e(tr.error_rad.begin() + static_cast<std::ptrdiff_t>(first), tr.error_rad.end());
    double mean = 0.0;
    for (double v : e) mean += v;
    mean /= static_cast<double>(e.size());
    double sq = 0.0, peak = 0.0;
    for (double& v : e) {
      v = 1e6 * (v - mean);  // µrad
      sq += v * v;
      peak = std::max(peak, std::fabs(v));
    }
    j.rms_urad = std::sqrt(sq / static_cast<double>(e.size()));
    j.peak_urad = peak;
    j.mean_urad = 1e6 * mean;
    const std::size_t seg = segment == 0 ? signal::default_welch_segment(e.size()) : segment;
    j.psd = signal::welch(e, 1.0 / rep.sample_period_s, seg);
    j.cumulative_rms_urad = signal::cumulative_rms(j.psd);
    j.variance_share_below_first_bin = signal::variance_share_below_first_bin(e, seg);
  });
  rep.base = check_base_motion(sc, 0);
  return rep;
}

}  // namespace eostab::freq
