#include "eostab/freq/stepped_sine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "eostab/analysis/run.hpp"
#include "eostab/freq/harmonic.hpp"
#include "eostab/sim/simulator.hpp"
#include "common.hpp"
#include "parallel.hpp"

namespace eostab::freq {

double point_simulated_s(double f, const SweepSettings& st) noexcept {
  const double settle = std::max(static_cast<double>(st.settle_periods) / f, st.settle_min_s);
  const double periods = std::max<double>(st.measure_periods, std::ceil(st.measure_min_s * f - 1e-9)) + 1.0;
  return settle * std::ldexp(1.0, st.max_settle_doublings) + periods / f;
}

namespace {

using detail::control_period;
using detail::kTwoPi;
using detail::num6;

// The input sample and the output sample of one control tick.
class PointProbe final : public TickProbe {
 public:
  PointProbe(Input in, Output out, double amplitude, double w, std::int64_t first_tick, std::int64_t samples,
             std::int64_t periods, int harmonics)
      : in_(in),
        out_(out),
        amplitude_(amplitude),
        w_(w),
        first_(first_tick),
        input_(samples, periods, 1),
        output_(samples, periods, harmonics) {}

  void on_tick(const TickSignals& s) noexcept override {
    if (s.tick < first_) return;
    double u = 0.0;
    switch (in_) {
      case Input::kReference: u = s.reference.theta_rad; break;
      case Input::kBaseRate: u = s.base_rate_rad_s; break;
      case Input::kDisturbance: u = amplitude_ * std::sin(w_ * s.t_s); break;  // the added sine alone
      case Input::kPlantInput: u = s.plant_input_V; break;
    }
    double y = 0.0;
    switch (out_) {
      case Output::kAngle: y = s.theta_rad; break;
      case Output::kError: y = s.theta_rad - s.reference.theta_rad; break;
      case Output::kRate: y = s.omega_rad_s; break;
      case Output::kCommand: y = s.command_V; break;
      case Output::kLoop: y = -s.loop_command_V; break;
    }
    input_.add(u);
    output_.add(y);
  }
  [[nodiscard]] const HarmonicAccumulator& input() const noexcept { return input_; }
  [[nodiscard]] const HarmonicAccumulator& output() const noexcept { return output_; }

 private:
  Input in_;
  Output out_;
  double amplitude_, w_;
  std::int64_t first_;
  HarmonicAccumulator input_, output_;
};

void check_settings(const SweepSettings& s) {
  if (s.settle_periods < 0)
    throw OptionError("settings.settle_periods", "expected >= 0 (got " + num6(s.settle_periods) + ")");
  if (!(s.settle_min_s >= 0.0) || !std::isfinite(s.settle_min_s))
    throw OptionError("settings.settle_min_s", "expected >= 0 [s] (got " + num6(s.settle_min_s) + ")");
  if (s.measure_periods < 1)
    throw OptionError("settings.measure_periods", "expected >= 1 (got " + num6(s.measure_periods) + ")");
  if (!(s.measure_min_s >= 0.0) || !std::isfinite(s.measure_min_s))
    throw OptionError("settings.measure_min_s", "expected >= 0 [s] (got " + num6(s.measure_min_s) + ")");
  if (!(s.settle_tolerance > 0.0))
    throw OptionError("settings.settle_tolerance", "expected > 0 (got " + num6(s.settle_tolerance) + ")");
  if (s.max_settle_doublings < 0 || s.max_settle_doublings > 10)
    throw OptionError("settings.max_settle_doublings", "expected 0..10 (got " + num6(s.max_settle_doublings) + ")");
  if (s.harmonics < 1 || s.harmonics > 100)
    throw OptionError("settings.harmonics", "expected 1..100 (got " + num6(s.harmonics) + ")");
}

void check_frequency(const Scenario& sc, const char* field, double f) {
  const double nyquist = 0.5 / control_period(sc);
  if (!(f > 0.0 && f < nyquist) || !std::isfinite(f))
    throw OptionError(field, "expected a frequency in (0, " + num6(nyquist) +
                                 ") Hz, below the Nyquist rate of the scenario's " + num6(2.0 * nyquist) +
                                 " Hz control rate (got " + num6(f) + ")");
}

// The longest simulation one point can take, bounded before any work.
void check_cost(const char* field, double f, const SweepSettings& st) {
  const double periods = std::max<double>(st.measure_periods, std::ceil(st.measure_min_s * f - 1e-9)) + 1.0;
  const double longest = point_simulated_s(f, st);
  if (longest > kMaxPointSimulated_s)
    throw OptionError(field, "the point at " + num6(f) + " Hz needs up to " + num6(longest) +
                                 " s of simulation (settling and " + num6(periods) + " periods, the settling doubled " +
                                 num6(st.max_settle_doublings) + " times); at most " + num6(kMaxPointSimulated_s) +
                                 " s: a higher frequency, or fewer settling/measured periods");
}

void check_amplitude(Input input, double a) {
  if (!(a != 0.0) || !std::isfinite(a))
    throw OptionError("amplitudes", std::string("expected finite non-zero amplitudes [") + unit(input) + "] (got " +
                                        num6(a) + ")");
}

}  // namespace

const char* name(Input v) noexcept {
  switch (v) {
    case Input::kReference: return "reference";
    case Input::kBaseRate: return "base-rate";
    case Input::kDisturbance: return "disturbance";
    case Input::kPlantInput: return "plant-input";
  }
  return "?";
}
const char* name(Output v) noexcept {
  switch (v) {
    case Output::kAngle: return "angle";
    case Output::kError: return "error";
    case Output::kRate: return "rate";
    case Output::kCommand: return "command";
    case Output::kLoop: return "loop";
  }
  return "?";
}
const char* unit(Input v) noexcept {
  switch (v) {
    case Input::kReference: return "rad";
    case Input::kBaseRate: return "rad/s";
    case Input::kDisturbance: return "rad/s^2";
    case Input::kPlantInput: return "V";
  }
  return "?";
}
const char* unit(Output v) noexcept {
  switch (v) {
    case Output::kAngle:
    case Output::kError: return "rad";
    case Output::kRate: return "rad/s";
    case Output::kCommand:
    case Output::kLoop: return "V";
  }
  return "?";
}
const char* name(PointStatus s) noexcept {
  switch (s) {
    case PointStatus::kOk: return "ok";
    case PointStatus::kUnsettled: return "unsettled";
    case PointStatus::kDiverged: return "diverged";
  }
  return "?";
}
std::optional<Input> parse_input(std::string_view s) noexcept {
  for (Input v : {Input::kReference, Input::kBaseRate, Input::kDisturbance, Input::kPlantInput})
    if (s == name(v)) return v;
  return std::nullopt;
}
std::optional<Output> parse_output(std::string_view s) noexcept {
  for (Output v : {Output::kAngle, Output::kError, Output::kRate, Output::kCommand, Output::kLoop})
    if (s == name(v)) return v;
  return std::nullopt;
}

Scenario excitation_scenario(const Scenario& base, Input input, double amplitude, double f_hz, std::int64_t ticks,
                             bool keep) {
  Scenario sc = base;
  sc.initial_angle_rad = 0.0;
  sc.initial_rate_rad_s = 0.0;
  if (!keep) {
    sc.disturbances.clear();
    sc.base_motion = BaseMotionSpec{};
  }
  if (!keep || input == Input::kReference) {
    sc.reference = ReferenceSpec{};  // hold θ_d = 0 ...
    sc.reference.amplitude_rad = 0.0;
  }
  const double w = kTwoPi * f_hz;
  switch (input) {
    case Input::kReference:  // ... or θ_d = A sin ωt
      sc.reference.kind = ReferenceKind::kSine;
      sc.reference.amplitude_rad = amplitude;
      sc.reference.frequency_rad_s = w;
      break;
    case Input::kBaseRate:
      sc.base_motion = BaseMotionSpec{};
      sc.base_motion.kind = BaseMotionKind::kSine;
      sc.base_motion.amplitude_rad_s = amplitude;
      sc.base_motion.frequency_rad_s = w;
      break;
    case Input::kDisturbance: {
      Disturbance d;
      d.kind = DisturbanceKind::kAccelSine;
      d.amplitude = amplitude;
      d.frequency_rad_s = w;
      sc.disturbances.push_back(d);
      break;
    }
    case Input::kPlantInput: break;  // SimOptions::injection
  }
  const double T = control_period(sc);
  sc.duration_s = static_cast<double>(ticks) * T;
  sc.simulation.log_period_s = sc.duration_s;  // the trace is not used: log only the ends
  return sc;
}

FrequencyPoint measure_frequency(const Scenario& base, const ControllerSpec& controller, Input input, Output output,
                                 double amplitude, double f_req, const SweepSettings& st) {
  check_settings(st);
  check_frequency(base, "frequencies_hz", f_req);
  check_cost("frequencies_hz", f_req, st);
  check_amplitude(input, amplitude);
  const double T = control_period(base);
  const double fs = 1.0 / T;
  // K periods (even, so that each half of the window holds whole periods) in
  // N ticks (even); the measured frequency K fs/N is the nearest to f_req and
  // stays below the Nyquist rate (N > 2K).
  std::int64_t K =
      std::max<std::int64_t>(st.measure_periods, static_cast<std::int64_t>(std::ceil(st.measure_min_s * f_req - 1e-9)));
  K += K % 2;
  const std::int64_t N = 2 * std::max<std::int64_t>(K + 1, std::llround(static_cast<double>(K) * fs / (2.0 * f_req)));
  FrequencyPoint p;
  p.requested_hz = f_req;
  p.frequency_hz = static_cast<double>(K) * fs / static_cast<double>(N);
  p.periods = K;
  p.samples = N;
  const double f = p.frequency_hz;
  double settle = std::max(static_cast<double>(st.settle_periods) / f, st.settle_min_s);
  double previous_change = std::numeric_limits<double>::infinity();
  for (int run = 0;; ++run) {
    const auto k0 = static_cast<std::int64_t>(std::ceil(settle * fs - 1e-9));
    const Scenario sc = excitation_scenario(base, input, amplitude, f, k0 + N, st.keep_scenario_inputs);
    PointProbe probe(input, output, amplitude, kTwoPi * f, k0, N, K, st.harmonics);
    SimOptions opt;
    opt.probe = &probe;
    if (input == Input::kPlantInput) opt.injection = {amplitude, kTwoPi * f, 0.0};
    const SimResult r = simulate(sc, controller, opt);
    p.runs = run + 1;
    p.settle_s = static_cast<double>(k0) * T;
    if (r.diverged || !probe.output().complete()) {
      p.status = PointStatus::kDiverged;
      p.message = r.message.empty() ? "the simulation ended before the measurement window" : r.message;
      p.gain_db = p.phase_deg = p.coherence = p.thd = std::numeric_limits<double>::quiet_NaN();
      return p;
    }
    const HarmonicEstimate in = probe.input().result();
    const HarmonicEstimate out = probe.output().result();
    p.input = in.first;
    p.output = out.first;
    p.coherence = out.coherence;
    p.thd = out.thd;
    const std::complex<double> u1 = probe.input().first_half(), u2 = probe.input().second_half();
    if (std::abs(p.input) == 0.0 || std::abs(u1) == 0.0 || std::abs(u2) == 0.0) {
      // Nothing of the input reached the measurement (not possible for the
      // analytic inputs; a loop that cancels its own injection exactly).
      p.status = PointStatus::kDiverged;
      p.message = "the input has no component at the excitation frequency";
      p.gain_db = p.phase_deg = std::numeric_limits<double>::quiet_NaN();
      return p;
    }
    const std::complex<double> h = p.ratio();
    // An output with no component at f (a loop that isolates perfectly): -inf dB, not log10(0).
    p.gain_db = std::abs(h) > 0.0 ? 20.0 * std::log10(std::abs(h)) : -std::numeric_limits<double>::infinity();
    p.phase_deg = std::arg(h) * 180.0 / std::numbers::pi;
    const std::complex<double> h1 = probe.output().first_half() / u1;
    const std::complex<double> h2 = probe.output().second_half() / u2;
    const double d = std::abs(h2 - h1);
    p.settle_change =
        d == 0.0 ? 0.0 : (std::abs(h2) > 0.0 ? d / std::abs(h2) : std::numeric_limits<double>::infinity());
    if (p.settle_change <= st.settle_tolerance) {
      p.status = PointStatus::kOk;
      p.message.clear();
      return p;
    }
    // A transient decays: doubling the settling time at least halves the
    // change. When it did not, the halves differ for another reason (a
    // response that is not periodic at f: chattering, friction, noise), and a
    // longer settling time would not help.
    const bool decaying = p.settle_change <= 0.5 * previous_change;
    if (run >= st.max_settle_doublings || !decaying) {
      p.status = PointStatus::kUnsettled;
      p.message = "the window's halves differ by " + num6(100.0 * p.settle_change) + " % after " + num6(p.settle_s) +
                  " s of settling (tolerance " + num6(100.0 * st.settle_tolerance) + " %)" +
                  (decaying ? "" : "; not decaying with a longer settling time");
      return p;
    }
    previous_change = p.settle_change;
    settle *= 2.0;
  }
}

std::vector<double> log_spaced(double f1, double f2, int n) {
  std::vector<double> out;
  if (n <= 0) return out;
  if (n == 1) return {f1};
  for (int i = 0; i < n; ++i) {
    if (i == n - 1) {
      out.push_back(f2);
      break;
    }
    out.push_back(f1 * std::pow(f2 / f1, static_cast<double>(i) / static_cast<double>(n - 1)));
  }
  return out;
}

void unwrap_phases(std::vector<FrequencyPoint>& points) {
  bool have = false;
  double prev = 0.0;
  for (FrequencyPoint& p : points) {
    if (!p.valid() || !std::isfinite(p.phase_deg)) continue;
    if (have) {
      // the representative of the phase closest to the previous one
      p.phase_deg -= 360.0 * std::round((p.phase_deg - prev) / 360.0);
    }
    prev = p.phase_deg;
    have = true;
  }
}

std::vector<double> log_grid(double from_hz, double to_hz, int points, double nyquist_hz) {
  const auto in_band = [&](const char* field, double f) {
    if (!(f > 0.0 && f < nyquist_hz) || !std::isfinite(f))
      throw OptionError(field, "expected a frequency in (0, " + num6(nyquist_hz) +
                                   ") Hz, below the Nyquist rate of the scenario's control rate (got " + num6(f) + ")");
  };
  in_band("from_hz", from_hz);
  in_band("to_hz", to_hz);
  if (points < 1 || points > kMaxFrequencies)
    throw OptionError("points", "expected 1.." + std::to_string(kMaxFrequencies) + " (got " + std::to_string(points) + ")");
  if (!(to_hz > from_hz) && points > 1)
    throw OptionError("to_hz", "expected above from_hz = " + num6(from_hz) + " (got " + num6(to_hz) + ")");
  return log_spaced(from_hz, to_hz, points);
}

double nyquist_hz(const Scenario& sc) { return 0.5 / control_period(sc); }

std::uint64_t simulated_steps(const Scenario& sc, const SteppedSineRequest& rq) {
  double seconds = 0.0;
  for (double f : rq.frequencies_hz) seconds += point_simulated_s(f, rq.settings);
  if (rq.input == Input::kBaseRate)
    for (double f : rq.isolation_hz) seconds += point_simulated_s(f, rq.settings);
  std::size_t n = rq.controllers.empty() ? sc.controllers.size() : rq.controllers.size();
  const double steps = seconds / sc.simulation.dt_s * static_cast<double>(n * std::max<std::size_t>(rq.amplitudes.size(), 1));
  return steps >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(steps);
}

void validate(const Scenario& sc, const SteppedSineRequest& rq) {
  check_settings(rq.settings);
  if (rq.frequencies_hz.empty()) throw OptionError("frequencies_hz", "expected at least one frequency");
  if (rq.frequencies_hz.size() > static_cast<std::size_t>(kMaxFrequencies))
    throw OptionError("frequencies_hz", "expected at most " + std::to_string(kMaxFrequencies) + " frequencies (got " +
                                            std::to_string(rq.frequencies_hz.size()) + ")");
  for (std::size_t i = 0; i < rq.frequencies_hz.size(); ++i) {
    check_frequency(sc, "frequencies_hz", rq.frequencies_hz[i]);
    check_cost("frequencies_hz", rq.frequencies_hz[i], rq.settings);
    if (i > 0 && !(rq.frequencies_hz[i] > rq.frequencies_hz[i - 1]))
      throw OptionError("frequencies_hz", "expected increasing frequencies (got " + num6(rq.frequencies_hz[i]) +
                                              " after " + num6(rq.frequencies_hz[i - 1]) + ")");
  }
  if (rq.input == Input::kBaseRate) {
    for (double f : rq.isolation_hz) {
      check_frequency(sc, "isolation_hz", f);
      check_cost("isolation_hz", f, rq.settings);
    }
  }
  if (rq.amplitudes.empty() || rq.amplitudes.size() > kMaxAmplitudes)
    throw OptionError("amplitudes", "expected 1 to " + std::to_string(kMaxAmplitudes) + " amplitudes (got " +
                                        std::to_string(rq.amplitudes.size()) + ")");
  for (double a : rq.amplitudes) check_amplitude(rq.input, a);
  if (rq.output == Output::kLoop && rq.input != Input::kPlantInput)
    throw OptionError("output", std::string("loop (L = -u_c/u_p) needs the input plant-input (got the input ") +
                                    name(rq.input) + ")");
  for (const std::string& c : rq.controllers) {
    bool found = false;
    for (const ControllerSpec& s : sc.controllers) found = found || s.name == c;
    if (!found) throw OptionError("controllers", "no controller \"" + c + "\" in " + sc.source);
  }
}

std::vector<FrequencyResponse> stepped_sine(const Scenario& sc, const SteppedSineRequest& rq) {
  validate(sc, rq);
  std::vector<const ControllerSpec*> ctrls;
  for (const ControllerSpec& c : sc.controllers) {
    if (!rq.controllers.empty() &&
        std::find(rq.controllers.begin(), rq.controllers.end(), c.name) == rq.controllers.end())
      continue;
    ctrls.push_back(&c);
  }
  std::vector<FrequencyResponse> out;
  for (const ControllerSpec* c : ctrls)
    for (double a : rq.amplitudes) {
      FrequencyResponse r;
      r.controller = c->name;
      r.amplitude = a;
      r.points.resize(rq.frequencies_hz.size());
      r.isolation.resize(rq.isolation_hz.size());
      out.push_back(std::move(r));
    }
  // One task per point, every response's sweep and isolation points in one pool.
  struct Task {
    std::size_t response;
    const ControllerSpec* controller;
    double amplitude;
    double f;
    FrequencyPoint* slot;
  };
  std::vector<Task> tasks;
  std::size_t ri = 0;
  for (const ControllerSpec* c : ctrls)
    for (double a : rq.amplitudes) {
      FrequencyResponse& r = out[ri];
      for (std::size_t i = 0; i < rq.frequencies_hz.size(); ++i)
        tasks.push_back({ri, c, a, rq.frequencies_hz[i], &r.points[i]});
      for (std::size_t i = 0; i < rq.isolation_hz.size(); ++i)
        tasks.push_back({ri, c, a, rq.isolation_hz[i], &r.isolation[i]});
      ++ri;
    }
  // The slowest points first (lowest frequencies), for a better balance.
  std::vector<std::size_t> order(tasks.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tasks[a].f < tasks[b].f; });
  detail::parallel_for(order.size(), rq.jobs, [&](std::size_t k) {
    if (rq.cancel != nullptr && rq.cancel->load()) return;
    const Task& t = tasks[order[k]];
    *t.slot = measure_frequency(sc, *t.controller, rq.input, rq.output, t.amplitude, t.f, rq.settings);
    if (rq.points_done != nullptr) ++*rq.points_done;
  });
  if (rq.cancel != nullptr && rq.cancel->load()) throw RunCancelled("the frequency sweep was cancelled");
  for (FrequencyResponse& r : out) unwrap_phases(r.points);
  return out;
}

namespace {
// Interpolated frequency where y crosses `level` between (f1, y1) and (f2, y2), linear in log f.
double cross_log(double f1, double y1, double f2, double y2, double level) {
  const double t = (level - y1) / (y2 - y1);
  return f1 * std::pow(f2 / f1, t);
}
}  // namespace

DerivedFigures derive_figures(const FrequencyResponse& r, Input input, Output output) {
  DerivedFigures d;
  std::vector<const FrequencyPoint*> v;
  for (const FrequencyPoint& p : r.points)
    if (p.valid() && std::isfinite(p.gain_db)) v.push_back(&p);
  for (const FrequencyPoint* p : v)
    if (!d.peak_gain_db || p->gain_db > *d.peak_gain_db) {
      d.peak_gain_db = p->gain_db;
      d.peak_gain_hz = p->frequency_hz;
    }
  if (input == Input::kReference && output == Output::kAngle && !v.empty()) {
    const double ref = v.front()->gain_db;
    d.low_frequency_gain_db = ref;
    for (std::size_t i = 1; i < v.size(); ++i)
      if (v[i]->gain_db < ref - 3.0) {
        d.bandwidth_hz =
            cross_log(v[i - 1]->frequency_hz, v[i - 1]->gain_db, v[i]->frequency_hz, v[i]->gain_db, ref - 3.0);
        break;
      }
  }
  if (input == Input::kReference && output == Output::kError && !v.empty()) {
    d.peak_sensitivity_db = d.peak_gain_db;
    d.peak_sensitivity = std::pow(10.0, *d.peak_gain_db / 20.0);
    d.peak_sensitivity_hz = d.peak_gain_hz;
    for (std::size_t i = 1; i < v.size(); ++i)
      if (v[i - 1]->gain_db < 0.0 && v[i]->gain_db >= 0.0) {
        d.sensitivity_crossover_hz =
            cross_log(v[i - 1]->frequency_hz, v[i - 1]->gain_db, v[i]->frequency_hz, v[i]->gain_db, 0.0);
        break;
      }
  }
  if (input == Input::kBaseRate) {
    for (const FrequencyPoint& p : r.isolation) {
      DerivedFigures::Isolation iso;
      iso.frequency_hz = p.frequency_hz;
      iso.coherence = p.coherence;
      iso.status = p.status;
      iso.message = p.message;
      if (p.valid()) {
        if (output == Output::kRate) iso.isolation_db = p.gain_db;
        else if (output == Output::kAngle || output == Output::kError)
          iso.isolation_db = p.gain_db + 20.0 * std::log10(kTwoPi * p.frequency_hz);  // |jω θ/ω_base|
      }
      d.isolation.push_back(iso);
    }
  }
  return d;
}

}  // namespace eostab::freq
