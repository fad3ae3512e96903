// eostab serve: the response / robustness tuner, (T1)-(T6) of
// eostab/serve/tuner.hpp (docs/serve.md, "The tuner").
#include "eostab/serve/tuner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace eostab::serve {

namespace {

using nlohmann::json;

/// Every numeric key of a controller as (key, value), in describe()'s order.
struct TunerKeyValues {
  std::vector<std::pair<std::string, double>> out;
  template <class U>
  void number(U& value, const char*, const core::Key& k) {
    out.emplace_back(k.key, static_cast<double>(value));
  }
  void odd(int& value, const char*, const core::Key& k) { out.emplace_back(k.key, static_cast<double>(value)); }
  void flag(bool&, const char*, const core::Key&) {}
  template <class E, unsigned N>
  void choice(E&, const char*, const core::Key&, const core::Choice<E> (&)[N]) {}
  void group(const char*) {}
  void end_group() {}
};

std::vector<std::pair<std::string, double>> tuner_values(core::ControllerParams<double> p) {
  TunerKeyValues v;
  core::describe(v, p, p.kind);
  return v.out;
}

[[noreturn]] void tuner_bad(const std::string& message) { throw ApiError(400, "request body: " + message); }

std::string tuner_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double tuner_clamp01(double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.5; }

/// ρ from an observer ratio m = l/ω: the inverse of (T2).
double tuner_robustness_of_ratio(double ratio) { return tuner_clamp01((10.0 - ratio) / 7.0); }

}  // namespace

double tuner_damping(double robustness) noexcept { return 0.5 + 0.5 * robustness; }  // (T1)

double tuner_observer_ratio(double robustness) noexcept { return 10.0 - 7.0 * robustness; }  // (T2)

core::PidParams<double> tune_pid(core::PidParams<double> p, const core::Model<double>& m, const TunerSetting& s) {
  if (m.a_per_s > 0.0)
    throw ApiError(400, "the PID tuner cancels the plant pole a with the rate loop's zero: it needs a <= 0 (got a = " +
                            tuner_num(m.a_per_s) + " 1/s, an unstable plant)");
  const double zeta = tuner_damping(s.robustness);
  const double w = s.omega_rad_s;
  // (T3): (s - a)(s² + 2ζω s + ω²)
  p.angle_ki = 0.0;
  p.rate_kd = 0.0;
  p.rate_kp = 2.0 * zeta * w / m.b_rad_s2_per_V;
  p.rate_ki = -m.a_per_s * p.rate_kp;
  p.angle_kp = w / (2.0 * zeta);
  return p;
}

core::SmcParams<double> tune_smc(core::SmcParams<double> p, const TunerSetting& s) noexcept {
  p.c_per_s = s.omega_rad_s;  // (T4): (p + c)(p + λ) = (p + ω)²
  p.reaching_rate_per_s = s.omega_rad_s;
  return p;
}

core::AdrcParams<double> tune_adrc(core::AdrcParams<double> p, const TunerSetting& s) noexcept {
  p.omega_c_rad_s = s.omega_rad_s;  // (T5)
  p.omega_o_rad_s = tuner_observer_ratio(s.robustness) * s.omega_rad_s;
  return p;
}

core::NftsmcParams<double> tune_nftsmc(core::NftsmcParams<double> p, const TunerSetting& s) noexcept {
  // (T6): s = 0 at e = 1 rad: |ė|^(p/q)/β = 1 + 1/α, |ė| = ω
  const double pq = static_cast<double>(p.p) / static_cast<double>(p.q);
  p.beta = std::pow(s.omega_rad_s, pq) / (1.0 + 1.0 / p.alpha);
  return p;
}

core::NdobParams<double> tune_observer(core::NdobParams<double> p, const TunerSetting& s) noexcept {
  p.gain_per_s = tuner_observer_ratio(s.robustness) * s.omega_rad_s;  // (T4), (T6)
  return p;
}

bool has_tuner(core::ControllerKind kind) noexcept {
  const core::LawInfo& law = core::law_info(kind);
  return law.kind == kind && law.core;
}

core::ControllerParams<double> tune_controller(const core::ControllerParams<double>& p, const TunerSetting& s) {
  core::ControllerParams<double> out = p;
  switch (p.kind) {
    case core::ControllerKind::kINftsmc:
    case core::ControllerKind::kNftsmcFixed: out.nftsmc = tune_nftsmc(p.nftsmc, s); break;
    case core::ControllerKind::kSmc: out.smc = tune_smc(p.smc, s); break;
    case core::ControllerKind::kPid: out.pid = tune_pid(p.pid, p.model, s); break;
    case core::ControllerKind::kAdrc: out.adrc = tune_adrc(p.adrc, s); break;
    case core::ControllerKind::kReplay: break;
  }
  if (core::law_info(p.kind).observer && p.use_observer) out.observer = tune_observer(p.observer, s);
  return out;
}

TunerSetting tuner_setting(const core::ControllerParams<double>& p) noexcept {
  TunerSetting s;
  const bool observer = core::law_info(p.kind).observer && p.use_observer;
  switch (p.kind) {
    case core::ControllerKind::kINftsmc:
    case core::ControllerKind::kNftsmcFixed: {
      const double qp = static_cast<double>(p.nftsmc.q) / static_cast<double>(p.nftsmc.p);
      s.omega_rad_s = std::pow(p.nftsmc.beta * (1.0 + 1.0 / p.nftsmc.alpha), qp);  // (T6) inverted
      break;
    }
    case core::ControllerKind::kSmc: s.omega_rad_s = p.smc.c_per_s; break;
    case core::ControllerKind::kPid: {
      // (T3) inverted: ω² = b rate_kp angle_kp, 2ζω = b rate_kp
      const double b_kp = p.model.b_rad_s2_per_V * p.pid.rate_kp;
      s.omega_rad_s = std::sqrt(std::max(0.0, b_kp * p.pid.angle_kp));
      s.robustness = tuner_clamp01(2.0 * (b_kp / (2.0 * s.omega_rad_s)) - 1.0);  // ρ = 2ζ - 1
      break;
    }
    case core::ControllerKind::kAdrc:
      s.omega_rad_s = p.adrc.omega_c_rad_s;
      s.robustness = tuner_robustness_of_ratio(p.adrc.omega_o_rad_s / p.adrc.omega_c_rad_s);
      break;
    case core::ControllerKind::kReplay: break;
  }
  if (observer && p.kind != core::ControllerKind::kPid && p.kind != core::ControllerKind::kAdrc)
    s.robustness = tuner_robustness_of_ratio(p.observer.gain_per_s / s.omega_rad_s);
  if (!(std::isfinite(s.omega_rad_s) && s.omega_rad_s > 0.0)) s.omega_rad_s = 1.0;
  return s;
}

std::vector<std::pair<std::string, double>> changed_keys(const core::ControllerParams<double>& before,
                                                         const core::ControllerParams<double>& after) {
  const auto a = tuner_values(before);
  const auto b = tuner_values(after);
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (a[i].second != b[i].second) out.push_back(b[i]);
  return out;
}

nlohmann::json tuner_json(const nlohmann::json& body, const Limits& limits) {
  const ScenarioInput in = parse_scenario_input(body, limits, {"controller", "omega_rad_s", "robustness"});
  const auto name = body.find("controller");
  if (name == body.end() || !name->is_string()) tuner_bad("controller: expected a controller's name (a string)");
  const auto w = body.find("omega_rad_s");
  if (w == body.end() || !w->is_number() || !std::isfinite(w->get<double>()) || !(w->get<double>() > 0.0))
    tuner_bad("omega_rad_s: expected a number > 0 (got " + (w == body.end() ? std::string("nothing") : w->dump()) + ")");
  const auto r = body.find("robustness");
  if (r == body.end() || !r->is_number() || !(r->get<double>() >= 0.0 && r->get<double>() <= 1.0))
    tuner_bad("robustness: expected a number in [0, 1] (got " + (r == body.end() ? std::string("nothing") : r->dump()) +
              ")");
  const Scenario sc = load_checked(in, limits);
  const std::string wanted = name->get<std::string>();
  const auto c = std::find_if(sc.controllers.begin(), sc.controllers.end(),
                              [&](const ControllerSpec& x) { return x.name == wanted; });
  if (c == sc.controllers.end()) tuner_bad("controller: no controller named \"" + wanted + "\" in the scenario");
  if (!has_tuner(c->params.kind) || c->type == "replay")
    tuner_bad("controller: \"" + wanted + "\" (" + c->type + ") has no gains to tune");
  const TunerSetting s{w->get<double>(), r->get<double>()};
  const core::ControllerParams<double> tuned = tune_controller(c->params, s);
  json overrides = json::array();
  json gains = json::object();
  for (const auto& [key, value] : changed_keys(c->params, tuned)) {
    overrides.push_back("controller." + c->name + "." + key + "=" + tuner_num(value));
    gains[key] = value;
  }
  return json{{"controller", c->name},
              {"type", c->type},
              {"omega_rad_s", s.omega_rad_s},
              {"robustness", s.robustness},
              {"damping", tuner_damping(s.robustness)},
              {"observer_ratio", tuner_observer_ratio(s.robustness)},
              {"overrides", std::move(overrides)},
              {"gains", std::move(gains)}};
}

}  // namespace eostab::serve
