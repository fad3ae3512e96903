#include "eostab/freq/margins.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/simulator.hpp"
#include "common.hpp"
#include "parallel.hpp"

namespace eostab::freq {

namespace {

/// The stop hook (MarginsRequest::cancel), checked before each probe run and loop measurement.
void margins_check_cancel(const MarginsRequest& rq) {
  if (rq.cancel != nullptr && rq.cancel->load()) throw RunCancelled("the margins search was cancelled");
}

std::string num4(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

using detail::control_period;

// AC power of e = θ - θ_d over two windows of control ticks (Welford-free: the
// sums are shifted by the window's first sample for precision).
class WindowProbe final : public TickProbe {
 public:
  WindowProbe(std::int64_t w1, std::int64_t w2, std::int64_t end) : w1_(w1), w2_(w2), end_(end) {}
  void on_tick(const TickSignals& s) noexcept override {
    if (s.tick < w1_ || s.tick >= end_) return;
    Window& w = s.tick < w2_ ? a_ : b_;
    const double e = s.theta_rad - s.reference.theta_rad;
    if (w.n == 0) w.shift = e;
    const double d = e - w.shift;
    w.sum += d;
    w.sq += d * d;
    ++w.n;
  }
  [[nodiscard]] double rms1() const noexcept { return a_.rms(); }
  [[nodiscard]] double rms2() const noexcept { return b_.rms(); }
  [[nodiscard]] bool complete() const noexcept { return b_.n == end_ - w2_; }

 private:
  struct Window {
    std::int64_t n{0};
    double shift{0}, sum{0}, sq{0};
    [[nodiscard]] double rms() const noexcept {
      if (n == 0) return 0.0;
      const double m = sum / static_cast<double>(n);
      return std::sqrt(std::max(0.0, sq / static_cast<double>(n) - m * m));
    }
  };
  std::int64_t w1_, w2_, end_;
  Window a_, b_;
};

// Where y crosses `level` between a and b, linear in log f.
double cross_log_clamped(double f1, double y1, double f2, double y2, double level) {
  if (y2 == y1) return std::sqrt(f1 * f2);
  const double t = std::clamp((level - y1) / (y2 - y1), 0.0, 1.0);
  return f1 * std::pow(f2 / f1, t);
}
double interp_log(double f1, double y1, double f2, double y2, double f) {
  if (f2 == f1) return y1;
  const double t = std::log(f / f1) / std::log(f2 / f1);
  return y1 + t * (y2 - y1);
}
// p's phase moved by whole turns next to `near`.
void align_phase(FrequencyPoint& p, double near) { p.phase_deg -= 360.0 * std::round((p.phase_deg - near) / 360.0); }

}  // namespace

const char* name(Verdict v) noexcept {
  switch (v) {
    case Verdict::kStable: return "stable";
    case Verdict::kDiverged: return "diverged";
    case Verdict::kGrowing: return "growing";
    case Verdict::kSustained: return "limit cycle";
  }
  return "?";
}
const char* name(SearchStatus s) noexcept {
  switch (s) {
    case SearchStatus::kFound: return "found";
    case SearchStatus::kBeyondMax: return "beyond the search limit";
    case SearchStatus::kUnstableNominal: return "unstable as given";
  }
  return "?";
}

Scenario scale_plant_gain(const Scenario& sc, double factor) {
  Scenario out = sc;
  out.actual.amplifier_gain *= factor;  // b = Ku Km/(J R) scales with Ku; a = -Km Ce/(J R) does not
  return out;
}

ProbeResult probe_stability(const Scenario& base, const ControllerSpec& c, const ProbeSettings& pr, double gain_factor,
                            std::int64_t added_delay_steps) {
  Scenario sc = scale_plant_gain(base, gain_factor);
  sc.initial_angle_rad = 0.0;
  sc.initial_rate_rad_s = 0.0;
  sc.disturbances.clear();
  sc.base_motion = BaseMotionSpec{};
  sc.reference = ReferenceSpec{};
  sc.reference.kind = ReferenceKind::kStep;
  sc.reference.amplitude_rad = pr.step_rad;
  const double T = control_period(sc);
  const auto ticks = std::max<std::int64_t>(3, std::llround(pr.duration_s / T));
  sc.duration_s = static_cast<double>(ticks) * T;
  sc.simulation.log_period_s = sc.duration_s;
  WindowProbe probe(ticks / 3, 2 * ticks / 3, ticks);
  SimOptions opt;
  opt.probe = &probe;
  opt.added_delay_steps = added_delay_steps;
  const SimResult r = simulate(sc, c, opt);
  ProbeResult out;
  out.rms_window1_rad = probe.rms1();
  out.rms_window2_rad = probe.rms2();
  if (r.diverged || !probe.complete() || !std::isfinite(out.rms_window2_rad)) {
    out.verdict = Verdict::kDiverged;
    out.message = r.message;
    return out;
  }
  const double floor = pr.floor_fraction * std::fabs(pr.step_rad);
  if (out.rms_window2_rad < floor) out.verdict = Verdict::kStable;
  else if (out.rms_window2_rad >= out.rms_window1_rad) out.verdict = Verdict::kGrowing;
  else if (out.rms_window2_rad >= pr.sustain_ratio * out.rms_window1_rad) out.verdict = Verdict::kSustained;
  else out.verdict = Verdict::kStable;
  return out;
}

namespace {

GainMargin search_gain(const Scenario& sc, const ControllerSpec& c, const MarginsRequest& rq) {
  GainMargin g;
  const auto run = [&](double k) {
    margins_check_cancel(rq);
    ++g.runs;
    return probe_stability(sc, c, rq.probe, k, 0).verdict;
  };
  const Verdict v0 = run(1.0);
  if (unstable(v0)) {
    g.status = SearchStatus::kUnstableNominal;
    g.verdict = v0;
    g.lower = g.upper = 1.0;
    return g;
  }
  double lo = 1.0, hi = 2.0;
  Verdict vh = Verdict::kStable;
  for (;;) {
    const double k = std::min(hi, rq.max_gain_factor);
    vh = run(k);
    if (unstable(vh)) {
      hi = k;
      break;
    }
    lo = k;
    if (k >= rq.max_gain_factor) {
      g.status = SearchStatus::kBeyondMax;
      g.lower = g.upper = lo;
      return g;
    }
    hi *= 2.0;
  }
  while (hi / lo - 1.0 > rq.gain_tolerance) {
    const double mid = std::sqrt(lo * hi);
    const Verdict v = run(mid);
    if (unstable(v)) {
      hi = mid;
      vh = v;
    } else {
      lo = mid;
    }
  }
  g.status = SearchStatus::kFound;
  g.lower = lo;
  g.upper = hi;
  g.factor = std::sqrt(lo * hi);
  g.verdict = vh;
  return g;
}

DelayAtLimitCycle search_delay(const Scenario& sc, const ControllerSpec& c, const MarginsRequest& rq) {
  DelayAtLimitCycle d;
  const double dt = sc.simulation.dt_s;
  d.resolution_s = dt;
  const auto max_steps = static_cast<std::int64_t>(std::floor(rq.max_delay_s / dt + 1e-9));
  const auto run = [&](std::int64_t steps) {
    margins_check_cancel(rq);
    ++d.runs;
    return probe_stability(sc, c, rq.probe, 1.0, steps).verdict;
  };
  const Verdict v0 = run(0);
  if (unstable(v0)) {
    d.status = SearchStatus::kUnstableNominal;
    d.verdict = v0;
    return d;
  }
  std::int64_t lo = 0, hi = 1;
  Verdict vh = Verdict::kStable;
  for (;;) {
    const std::int64_t k = std::min(hi, max_steps);
    vh = run(k);
    if (unstable(vh)) {
      hi = k;
      break;
    }
    lo = k;
    if (k >= max_steps) {
      d.status = SearchStatus::kBeyondMax;
      d.lower_steps = d.upper_steps = lo;
      d.lower_s = d.upper_s = static_cast<double>(lo) * dt;
      return d;
    }
    hi *= 2;
  }
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    const Verdict v = run(mid);
    if (unstable(v)) {
      hi = mid;
      vh = v;
    } else {
      lo = mid;
    }
  }
  d.status = SearchStatus::kFound;
  d.lower_steps = lo;
  d.upper_steps = hi;
  d.lower_s = static_cast<double>(lo) * dt;
  d.upper_s = static_cast<double>(hi) * dt;
  d.seconds = 0.5 * (d.lower_s + d.upper_s);
  d.verdict = vh;
  return d;
}

}  // namespace

std::vector<LimitCyclePoint> limit_cycle_amplitude(const Scenario& sc, const ControllerSpec& c,
                                                   const MarginsRequest& rq) {
  std::vector<LimitCyclePoint> out;
  const double dt = sc.simulation.dt_s;
  for (const double d : rq.amplitude_delays_s) {
    const auto steps = static_cast<std::int64_t>(std::llround(d / dt));
    margins_check_cancel(rq);
    const ProbeResult p = probe_stability(sc, c, rq.probe, 1.0, steps);
    out.push_back({static_cast<double>(steps) * dt, p.rms_window2_rad, p.verdict});
  }
  return out;
}

ClassicalMargins classical_margins(std::vector<FrequencyPoint> loop, double thr, int refinements,
                                   const std::function<FrequencyPoint(double)>& refine) {
  ClassicalMargins m;
  std::vector<FrequencyPoint> pts;
  for (const FrequencyPoint& p : loop)
    if (p.valid() && std::isfinite(p.gain_db) && std::isfinite(p.phase_deg)) pts.push_back(p);
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.frequency_hz < b.frequency_hz; });
  unwrap_phases(pts);
  std::vector<FrequencyPoint> extra;  // refinement measurements
  const auto refined = [&](FrequencyPoint a, FrequencyPoint b, auto value, double level) {
    // Secant steps on value(point) - level between a and b, measuring at the estimate.
    for (int r = 0; r < refinements && refine; ++r) {
      const double f = cross_log_clamped(a.frequency_hz, value(a), b.frequency_hz, value(b), level);
      if (!(f > a.frequency_hz && f < b.frequency_hz)) break;
      FrequencyPoint p = refine(f);
      if (!p.valid()) break;
      align_phase(p, interp_log(a.frequency_hz, a.phase_deg, b.frequency_hz, b.phase_deg, p.frequency_hz));
      extra.push_back(p);
      if ((value(p) > level) == (value(a) > level)) a = p;
      else b = p;
    }
    return std::pair<FrequencyPoint, FrequencyPoint>{a, b};
  };
  const auto gain = [](const FrequencyPoint& p) { return p.gain_db; };
  const auto phase = [](const FrequencyPoint& p) { return p.phase_deg; };
  bool any_gain_cross = false;
  bool rejected_upper = false;  // a phase crossover with |L| < 1 withheld for its coherence
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const FrequencyPoint& a0 = pts[i - 1];
    const FrequencyPoint& b0 = pts[i];
    // Gain crossover |L| = 1.
    if ((a0.gain_db > 0.0) != (b0.gain_db > 0.0)) {
      any_gain_cross = true;
      const double coh = std::min(a0.coherence, b0.coherence);
      if (coh < thr) {
        m.notes.push_back("gain crossover near " +
                          num4(cross_log_clamped(a0.frequency_hz, a0.gain_db, b0.frequency_hz, b0.gain_db, 0.0)) +
                          " Hz: coherence " + num4(coh) + " < " + num4(thr) +
                          ", the loop is not linear enough there (no phase margin from it)");
      } else {
        const auto [a, b] = refined(a0, b0, gain, 0.0);
        const double fc = cross_log_clamped(a.frequency_hz, a.gain_db, b.frequency_hz, b.gain_db, 0.0);
        double pm = 180.0 + interp_log(a.frequency_hz, a.phase_deg, b.frequency_hz, b.phase_deg, fc);
        pm -= 360.0 * std::round(pm / 360.0);
        if (!m.phase_margin_deg || pm < *m.phase_margin_deg) {
          m.phase_margin_deg = pm;
          m.gain_crossover_hz = fc;
        }
        const double dm = detail::pm_over_wc_s(pm, fc);
        if (pm > 0.0 && (!m.pm_over_wc_s || dm < *m.pm_over_wc_s)) m.pm_over_wc_s = dm;
      }
    }
    // Phase crossover: the unwrapped phase passes -180° + k 360°.
    const double lo = std::min(a0.phase_deg, b0.phase_deg), hi = std::max(a0.phase_deg, b0.phase_deg);
    const double level = -180.0 + 360.0 * std::ceil((lo + 180.0) / 360.0);
    if (level <= hi && lo < hi) {
      const double coh = std::min(a0.coherence, b0.coherence);
      if (coh < thr) {
        const double fx = cross_log_clamped(a0.frequency_hz, a0.phase_deg, b0.frequency_hz, b0.phase_deg, level);
        rejected_upper =
            rejected_upper || interp_log(a0.frequency_hz, a0.gain_db, b0.frequency_hz, b0.gain_db, fx) < 0.0;
        m.notes.push_back("phase crossover near " + num4(fx) + " Hz: coherence " + num4(coh) + " < " + num4(thr) +
                          ", the loop is not linear enough there (no gain margin from it)");
        continue;
      }
      const auto [a, b] = refined(a0, b0, phase, level);
      const double fp = cross_log_clamped(a.frequency_hz, a.phase_deg, b.frequency_hz, b.phase_deg, level);
      const double g = interp_log(a.frequency_hz, a.gain_db, b.frequency_hz, b.gain_db, fp);
      if (g < 0.0) {
        if (!m.gain_margin_db || -g < *m.gain_margin_db) {
          m.gain_margin_db = -g;
          m.gain_margin_factor = std::pow(10.0, -g / 20.0);
          m.phase_crossover_hz = fp;
        }
      } else if (!m.lower_gain_margin_factor || std::pow(10.0, -g / 20.0) > *m.lower_gain_margin_factor) {
        m.lower_gain_margin_factor = std::pow(10.0, -g / 20.0);
        m.lower_phase_crossover_hz = fp;
      }
    }
  }
  if (!pts.empty()) {
    const std::string range = num4(pts.front().frequency_hz) + "-" + num4(pts.back().frequency_hz) + " Hz";
    if (!any_gain_cross) m.notes.push_back("no gain crossover (|L| = 1) in " + range + ": no phase margin");
    if (!m.gain_margin_db && !rejected_upper)
      m.notes.push_back("no phase crossover (arg L = -180°) with |L| < 1 in " + range +
                        ": no gain margin from the loop (|L| at " + num4(pts.back().frequency_hz) +
                        " Hz: " + num4(pts.back().gain_db) + " dB)");
  } else {
    m.notes.push_back("no valid loop measurement");
  }
  for (const FrequencyPoint& p : extra) pts.push_back(p);
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.frequency_hz < b.frequency_hz; });
  m.loop = std::move(pts);
  return m;
}

void validate(const Scenario& sc, const MarginsRequest& rq) {
  const ProbeSettings& p = rq.probe;
  const auto check = [](bool ok, const char* field, const std::string& what, double v) {
    if (!ok) throw OptionError(field, "expected " + what + " (got " + num4(v) + ")");
  };
  const double T = control_period(sc);
  // Every tolerance has a floor and every length, count and range a ceiling
  // (kMarginsLimits): a bisection to 1e-17 cannot end (upper/lower - 1 stays
  // above it in doubles), a probe of 1e9 s does not end in a lifetime.
  check(p.step_rad != 0.0 && std::fabs(p.step_rad) <= kMaxProbeStepRad, "probe.step_rad",
        "a non-zero angle of at most " + num4(kMaxProbeStepRad) + " rad in magnitude", p.step_rad);
  check(p.duration_s >= 30.0 * T && p.duration_s <= kMaxPointSimulated_s, "probe.duration_s",
        "at least 30 control periods (" + num4(30.0 * T) + " s) and at most " + num4(kMaxPointSimulated_s) + " s",
        p.duration_s);
  check(p.sustain_ratio > 0.0 && p.sustain_ratio <= 1.0, "probe.sustain_ratio", "a ratio in (0, 1]", p.sustain_ratio);
  check(p.floor_fraction >= 0.0 && p.floor_fraction <= 1.0, "probe.floor_fraction", "a fraction in [0, 1]",
        p.floor_fraction);
  check(rq.max_gain_factor > 1.0 && rq.max_gain_factor <= kMaxGainFactor, "max_gain_factor",
        "a factor in (1, " + num4(kMaxGainFactor) + "]", rq.max_gain_factor);
  check(rq.gain_tolerance >= kMinGainTolerance && rq.gain_tolerance < 1.0, "gain_tolerance",
        "a relative tolerance in [" + num4(kMinGainTolerance) +
            ", 1): finer cannot be met in double precision within a bounded number of runs",
        rq.gain_tolerance);
  check(rq.max_delay_s >= sc.simulation.dt_s && std::isfinite(rq.max_delay_s) && rq.max_delay_s / sc.simulation.dt_s <= 1e8,
        "max_delay_s", "between dt_s and 1e8 dt_s [s]", rq.max_delay_s);
  check(rq.coherence_threshold >= 0.0 && rq.coherence_threshold <= 1.0, "coherence_threshold", "in [0, 1]",
        rq.coherence_threshold);
  check(rq.refinements >= 0 && rq.refinements <= 10, "refinements", "0..10", rq.refinements);
  check(rq.amplitude_delays_s.size() <= kMaxAmplitudeDelays, "amplitude_delays_s",
        "at most " + num4(static_cast<double>(kMaxAmplitudeDelays)) + " delays",
        static_cast<double>(rq.amplitude_delays_s.size()));
  for (const double d : rq.amplitude_delays_s)
    check(std::isfinite(d) && d >= 0.0 && d <= rq.max_delay_s, "amplitude_delays_s",
          "delays in [0, max_delay_s = " + num4(rq.max_delay_s) + "] s", d);
  for (const std::string& c : rq.controllers)
    if (std::none_of(sc.controllers.begin(), sc.controllers.end(), [&](const ControllerSpec& s) { return s.name == c; }))
      throw OptionError("controllers", "no controller \"" + c + "\" in " + sc.source);
  if (rq.loop_sweep) {
    SteppedSineRequest s;
    s.input = Input::kPlantInput;
    s.output = Output::kLoop;
    s.frequencies_hz = rq.loop_frequencies_hz.empty() ? std::vector<double>{1.0} : rq.loop_frequencies_hz;
    s.amplitudes = {rq.injection_V};
    s.settings = rq.sweep;
    s.controllers = rq.controllers;
    try {
      validate(sc, s);
    } catch (const OptionError& e) {  // the stepped sine's fields, as this request names them
      const std::string& k = e.key();
      const std::string field = k == "frequencies_hz" ? "loop_frequencies_hz"
                                : k == "amplitudes"   ? "injection_V"
                                : k.rfind("settings.", 0) == 0 ? "sweep." + k.substr(9)
                                                               : k;
      throw OptionError(field, e.message());
    }
  }
}

io::Estimate estimate(const Scenario& sc, const MarginsRequest& rq) {
  // Probe runs per controller: the doublings to the bracket, then the
  // bisection (in log for the gain, in steps for the delay), and the nominal.
  const double gain_runs = 2.0 + std::ceil(std::log2(rq.max_gain_factor)) +
                           std::ceil(std::log2(std::log(rq.max_gain_factor) / std::log1p(rq.gain_tolerance)));
  const double max_steps = std::max(1.0, std::floor(rq.max_delay_s / sc.simulation.dt_s + 1e-9));
  const double delay_runs = 2.0 + 2.0 * std::ceil(std::log2(max_steps));
  std::size_t n = rq.controllers.empty() ? sc.controllers.size() : rq.controllers.size();
  const double probe_steps = std::ceil(rq.probe.duration_s / sc.simulation.dt_s);
  // The loop sweep: at most the longest simulation of a point, per frequency and refinement.
  double loop_steps = 0.0;
  if (rq.loop_sweep) {
    const std::size_t points = (rq.loop_frequencies_hz.empty() ? 40 : rq.loop_frequencies_hz.size()) +
                               4 * static_cast<std::size_t>(std::max(rq.refinements, 0));
    for (std::size_t i = 0; i < points; ++i) {
      const double f = rq.loop_frequencies_hz.empty() ? 1.0
                                                      : rq.loop_frequencies_hz[std::min(i, rq.loop_frequencies_hz.size() - 1)];
      loop_steps += point_simulated_s(f, rq.sweep) / sc.simulation.dt_s;
    }
  }
  io::Estimate e;
  const double amplitude_runs = static_cast<double>(rq.amplitude_delays_s.size());
  const double steps =
      static_cast<double>(n) * ((gain_runs + delay_runs + amplitude_runs) * probe_steps + loop_steps);
  e.steps = steps >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(steps);
  e.steps_what = std::to_string(n) + (n == 1 ? " controller" : " controllers") + " x (up to " +
                 std::to_string(static_cast<long long>(gain_runs + delay_runs + amplitude_runs)) + " probe runs of " +
                 io::count_text(static_cast<std::uint64_t>(probe_steps)) + " steps" +
                 (rq.loop_sweep ? ", and the loop sweep)" : ")");
  e.steps_remedy = "shorten --probe-duration-s, loosen --gain-tolerance, lower --max-gain or --max-delay-s";
  return e;
}

std::vector<ControllerMargins> margins(const Scenario& sc, const MarginsRequest& rq_in) {
  MarginsRequest rq = rq_in;
  if (rq.loop_frequencies_hz.empty()) rq.loop_frequencies_hz = log_spaced(0.1, 0.45 / control_period(sc), 40);
  validate(sc, rq);
  std::vector<const ControllerSpec*> ctrls;
  for (const ControllerSpec& c : sc.controllers)
    if (rq.controllers.empty() ||
        std::find(rq.controllers.begin(), rq.controllers.end(), c.name) != rq.controllers.end())
      ctrls.push_back(&c);
  std::vector<ControllerMargins> out(ctrls.size());
  for (std::size_t i = 0; i < ctrls.size(); ++i) out[i].controller = ctrls[i]->name;
  // The broken-loop sweeps of every controller in one pool.
  std::vector<FrequencyResponse> loops;
  if (rq.loop_sweep) {
    SteppedSineRequest s;
    s.input = Input::kPlantInput;
    s.output = Output::kLoop;
    s.frequencies_hz = rq.loop_frequencies_hz;
    s.amplitudes = {rq.injection_V};
    s.settings = rq.sweep;
    for (const ControllerSpec* c : ctrls) s.controllers.push_back(c->name);
    s.jobs = rq.jobs;
    s.cancel = rq.cancel;
    loops = stepped_sine(sc, s);
  }
  // Bisections (gain and delay of each controller), the loop refinements and
  // the limit cycle's amplitude against delay: one task each.
  detail::parallel_for(4 * ctrls.size(), rq.jobs, [&](std::size_t t) {
    const std::size_t i = t / 4;
    const ControllerSpec& c = *ctrls[i];
    switch (t % 4) {
      case 0: out[i].gain = search_gain(sc, c, rq); break;
      case 1: out[i].delay_at_limit_cycle = search_delay(sc, c, rq); break;
      case 2:
        if (rq.loop_sweep) {
          out[i].loop_measured = true;
          out[i].classical = classical_margins(loops[i].points, rq.coherence_threshold, rq.refinements, [&](double f) {
            margins_check_cancel(rq);
            return measure_frequency(sc, c, Input::kPlantInput, Output::kLoop, rq.injection_V, f, rq.sweep);
          });
        }
        break;
      case 3: out[i].limit_cycle = limit_cycle_amplitude(sc, c, rq); break;
    }
  });
  return out;
}

}  // namespace eostab::freq
