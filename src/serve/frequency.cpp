// eostab serve: the frequency tab's points and margins (eostab/serve/frequency.hpp).
#include "eostab/serve/frequency.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <optional>

#include "eostab/freq/margins.hpp"
#include "eostab/io/error.hpp"

namespace eostab::serve {

namespace {

using nlohmann::json;

[[noreturn]] void frequency_bad(const std::string& message) { throw ApiError(400, "request body: " + message); }

json frequency_opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

freq::Input frequency_input(bool broken) noexcept { return broken ? freq::Input::kPlantInput : freq::Input::kReference; }

freq::Output frequency_output(bool broken) noexcept { return broken ? freq::Output::kLoop : freq::Output::kAngle; }

double frequency_amplitude(bool broken) noexcept {
  return broken ? freq::MarginsRequest{}.injection_V : freq::SteppedSineRequest{}.amplitudes.front();
}

nlohmann::json frequency_point_json(const nlohmann::json& body, const Limits& limits) {
  const ScenarioInput in = parse_scenario_input(body, limits, {"controller", "loop", "f_hz"});
  const auto name = body.find("controller");
  if (name == body.end() || !name->is_string()) frequency_bad("controller: expected a controller's name (a string)");
  const auto loop = body.find("loop");
  if (loop == body.end() || !loop->is_string() || (*loop != "closed" && *loop != "broken"))
    frequency_bad("loop: expected \"closed\" or \"broken\"");
  const auto f = body.find("f_hz");
  if (f == body.end() || !f->is_number() || !std::isfinite(f->get<double>()) || !(f->get<double>() > 0.0))
    frequency_bad("f_hz: expected a frequency > 0 [Hz]");
  const Scenario sc = load_checked(in, limits);
  const auto c = std::find_if(sc.controllers.begin(), sc.controllers.end(),
                              [&](const ControllerSpec& x) { return x.name == name->get<std::string>(); });
  if (c == sc.controllers.end())
    frequency_bad("controller: no controller named \"" + name->get<std::string>() + "\" in the scenario");
  const bool broken = *loop == "broken";
  const double f_hz = f->get<double>();
  const freq::SweepSettings settings{};
  const double nyquist = freq::nyquist_hz(sc);
  if (!(f_hz < nyquist))
    frequency_bad("f_hz: expected below the control loop's Nyquist rate " + std::to_string(nyquist) + " Hz (got " +
                  std::to_string(f_hz) + ")");
  // The same bound as a page's run: one point simulates at most --max-duration.
  if (freq::point_simulated_s(f_hz, settings) > limits.max_duration_s)
    frequency_bad("f_hz: a point at " + std::to_string(f_hz) + " Hz may simulate " +
                  std::to_string(freq::point_simulated_s(f_hz, settings)) + " s, more than --max-duration " +
                  std::to_string(limits.max_duration_s) + " s: a higher frequency");
  freq::FrequencyPoint p;
  try {
    p = freq::measure_frequency(sc, *c, frequency_input(broken), frequency_output(broken), frequency_amplitude(broken),
                                f_hz, settings);
  } catch (const InputError& e) {
    throw ApiError(400, e.what());
  }
  const std::complex<double> r = p.valid() ? p.ratio() : std::complex<double>(NAN, NAN);
  return json{{"controller", c->name},
              {"loop", broken ? "broken" : "closed"},
              {"f_hz", f_hz},
              {"frequency_hz", p.frequency_hz},
              {"gain_db", p.valid() ? json(p.gain_db) : json(nullptr)},
              {"phase_deg", p.valid() ? json(p.phase_deg) : json(nullptr)},
              {"coherence", p.coherence},
              {"thd", p.thd},
              {"status", freq::name(p.status)},
              {"message", p.message},
              {"re", p.valid() ? json(r.real()) : json(nullptr)},
              {"im", p.valid() ? json(r.imag()) : json(nullptr)}};
}

nlohmann::json frequency_margins_json(const nlohmann::json& body) {
  const auto pts = body.find("points");
  if (pts == body.end() || !pts->is_array() || pts->size() > static_cast<std::size_t>(freq::kMaxFrequencies))
    frequency_bad("points: expected an array of at most " + std::to_string(freq::kMaxFrequencies) + " points");
  std::vector<freq::FrequencyPoint> loop;
  double last = 0.0;
  for (const json& j : *pts) {
    if (!j.is_object()) frequency_bad("points: expected objects {frequency_hz, re, im, coherence, status}");
    const auto num = [&](const char* k) -> double {
      const auto v = j.find(k);
      if (v == j.end() || !v->is_number() || !std::isfinite(v->get<double>()))
        frequency_bad(std::string("points: ") + k + ": expected a finite number");
      return v->get<double>();
    };
    freq::FrequencyPoint p;
    p.frequency_hz = p.requested_hz = num("frequency_hz");
    if (!(p.frequency_hz > last)) frequency_bad("points: expected increasing frequencies > 0");
    last = p.frequency_hz;
    const std::complex<double> r(num("re"), num("im"));
    p.input = 1.0;
    p.output = r;
    p.gain_db = 20.0 * std::log10(std::abs(r));
    p.phase_deg = std::arg(r) * 180.0 / std::numbers::pi;
    p.coherence = num("coherence");
    loop.push_back(p);
  }
  freq::unwrap_phases(loop);
  const freq::ClassicalMargins m =
      freq::classical_margins(std::move(loop), freq::MarginsRequest{}.coherence_threshold, 0, {});
  return json{{"gain_margin_db", frequency_opt(m.gain_margin_db)},
              {"gain_margin_factor", frequency_opt(m.gain_margin_factor)},
              {"phase_crossover_hz", frequency_opt(m.phase_crossover_hz)},
              {"phase_margin_deg", frequency_opt(m.phase_margin_deg)},
              {"gain_crossover_hz", frequency_opt(m.gain_crossover_hz)},
              {"delay_margin_s", frequency_opt(m.pm_over_wc_s)},
              {"notes", m.notes}};
}

}  // namespace eostab::serve
