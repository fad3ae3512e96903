// Identification: checks the logs, runs the equation-error start and the
// output-error fit, and gathers estimates, fit percentages and warnings.
#include "eostab/ident/identify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "eostab/sim/scenario.hpp"
#include "internal.hpp"

namespace eostab::ident {

using detail::Free;
using detail::Params;
using detail::Prepared;
using detail::Shape;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using detail::g6;

[[noreturn]] void flag_error(const std::string& flag, const std::string& msg, double got) {
  throw ScenarioError(flag, 0, 0, "", msg + " (got " + g6(got) + ")");
}

/// The most RK4 steps per sample the automatic choice takes (a stiffer model
/// gets a warning: raise --friction-smoothing or give --substeps).
constexpr int kMaxAutoSubsteps = 64;
/// The longest RK4 step with friction in the model [s].
constexpr double kFrictionStep_s = 2.5e-4;

/// RK4 steps per sample interval. With friction: steps of at most 0.25 ms,
/// since a zero crossing of the rate passes the tanh(ω/φ) layer in about
/// φ/|ω'| (0.2 ms for the paper's axis) and a coarser step misplaces the
/// friction's sign change (on 60 s logs one step per 1 ms sample biased a and
/// c by about 0.5 standard errors; 4 and 10 steps agree, docs/identify.md);
/// and h λ <= 0.5 for λ = |a| + 2 (c + s)/φ, the model's fastest rate (the
/// friction slope at ω = 0, doubled as a margin on the start's values), well
/// inside RK4's stability limit h λ < 2.78. Without friction only the latter.
int substeps_for(double period_s, const Params<double>& p, const Shape& s, int forced) {
  if (forced > 0) return forced;
  double lambda = std::fabs(p.a);
  double h = std::numeric_limits<double>::infinity();
  if (s.friction != FrictionForm::kNone) {
    lambda += 2.0 * (std::max(p.c, 0.0) + std::max(p.ds, 0.0)) / s.phi;
    h = kFrictionStep_s;
  }
  if (lambda > 0.0) h = std::min(h, 0.5 / lambda);
  if (!std::isfinite(h)) return 1;
  return static_cast<int>(std::clamp(std::ceil(period_s / h - 1e-9), 1.0, static_cast<double>(kMaxAutoSubsteps)));
}

double fit_over(const std::vector<double>& y, const std::vector<double>& yhat, std::size_t b, std::size_t e) {
  return fit_percent(y, yhat, b, e);
}

/// Concatenated fit over several logs' ranges.
struct Pool {
  double sq_err{0}, sum{0}, sum_sq{0};
  std::size_t n{0};
  void add(const std::vector<double>& y, const std::vector<double>& yh, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      sq_err += (y[k] - yh[k]) * (y[k] - yh[k]);
      sum += y[k];
      sum_sq += y[k] * y[k];
      ++n;
    }
  }
  [[nodiscard]] double percent() const {
    if (n < 2) return kNaN;
    const double mean = sum / static_cast<double>(n);
    const double var = sum_sq - static_cast<double>(n) * mean * mean;
    if (!(var > 0.0)) return kNaN;
    return 100.0 * (1.0 - std::sqrt(sq_err) / std::sqrt(var));
  }
};

/// Lag-1..25 autocorrelation of the residuals against the 99 % band of white
/// noise, 2.58/√N: the number of lags outside it (MATLAB's `resid` test).
std::pair<int, double> whiteness(const std::vector<double>& e) {
  const std::size_t n = e.size();
  if (n < 100) return {0, 0.0};
  const double mean = std::accumulate(e.begin(), e.end(), 0.0) / static_cast<double>(n);
  double r0 = 0.0;
  for (double v : e) r0 += (v - mean) * (v - mean);
  if (!(r0 > 0.0)) return {0, 0.0};
  const double band = 2.58 / std::sqrt(static_cast<double>(n));
  int outside = 0;
  double worst = 0.0;
  for (std::size_t lag = 1; lag <= 25; ++lag) {
    double r = 0.0;
    for (std::size_t k = lag; k < n; ++k) r += (e[k] - mean) * (e[k - lag] - mean);
    r /= r0;
    if (std::fabs(r) > band) ++outside;
    worst = std::max(worst, std::fabs(r));
  }
  return {outside, worst};
}

struct KeyInfo {
  int index;
  const char* key;
  const char* unit;
};
constexpr KeyInfo kKeys[] = {
    {detail::kA, "a_per_s", "1/s"},
    {detail::kB, "b_rad_s2_per_V", "rad/s²/V"},
    {detail::kC, "coulomb_rad_s2", "rad/s²"},
    {detail::kDs, "static_rad_s2", "rad/s²"},
    {detail::kVs, "stribeck_velocity_rad_s", "rad/s"},
    {detail::kD0, "offset_rad_s2", "rad/s²"},
    {detail::kTau, "delay_s", "s"},
};

double param_value(const Params<double>& p, int index) {
  switch (index) {
    case detail::kA: return p.a;
    case detail::kB: return p.b;
    case detail::kC: return p.c;
    case detail::kDs: return p.c + p.ds;  // reported as the static level s = c + (s - c)
    case detail::kVs: return p.vs;
    case detail::kD0: return p.d0;
    case detail::kTau: return p.tau;
    default: return 0.0;
  }
}

}  // namespace

void validate(const IdentOptions& o) {
  if (!(o.estimation_fraction > 0.0 && o.estimation_fraction <= 1.0))
    flag_error("--estimation-fraction", "expected a fraction in (0, 1]", o.estimation_fraction);
  if (!(o.delay_max_s > 0.0 && o.delay_max_s <= 10.0)) flag_error("--delay-max", "expected (0, 10] [s]", o.delay_max_s);
  if (!(o.smoothing_rad_s > 0.0 && o.smoothing_rad_s <= 1e3))
    flag_error("--friction-smoothing", "expected (0, 1000] [rad/s]", o.smoothing_rad_s);
  if (o.inertia_kg_m2 && !(*o.inertia_kg_m2 > 0.0 && std::isfinite(*o.inertia_kg_m2)))
    flag_error("--inertia", "expected a positive inertia [kg·m²]", *o.inertia_kg_m2);
  if (o.max_iterations < 1 || o.max_iterations > 100000)
    flag_error("--max-iterations", "expected an integer in [1, 100000]", o.max_iterations);
  if (!(o.max_jitter >= 0.0 && o.max_jitter <= 0.5)) flag_error("--max-jitter", "expected [0, 0.5]", o.max_jitter);
  if (o.substeps < 0 || o.substeps > 256) flag_error("--substeps", "expected an integer in [0, 256]", o.substeps);
}

const Estimate* IdentResult::find(const std::string& key) const noexcept {
  for (const Estimate& e : parameters)
    if (e.key == key) return &e;
  return nullptr;
}

double IdentResult::value_or(const std::string& key, double fallback) const noexcept {
  const Estimate* e = find(key);
  return e != nullptr ? e->value : fallback;
}

double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat, std::size_t b, std::size_t e) {
  Pool p;
  p.add(y, yhat, b, std::min({e, y.size(), yhat.size()}));
  return p.percent();
}

IdentifiedModel model_of(const IdentResult& r) {
  IdentifiedModel m;
  m.friction = r.options.friction;
  m.smoothing_rad_s = r.options.smoothing_rad_s;
  m.a_per_s = r.value_or("a_per_s", 0.0);
  m.b_rad_s2_per_V = r.value_or("b_rad_s2_per_V", 0.0);
  m.coulomb_rad_s2 = r.value_or("coulomb_rad_s2", 0.0);
  m.static_rad_s2 = r.value_or("static_rad_s2", m.coulomb_rad_s2);
  m.stribeck_velocity_rad_s = r.value_or("stribeck_velocity_rad_s", 1.0);
  m.offset_rad_s2 = r.value_or("offset_rad_s2", 0.0);
  m.delay_s = r.value_or("delay_s", 0.0);
  return m;
}

Simulated simulate_model(const IdentifiedModel& m, const std::vector<double>& u, double period, std::size_t first,
                         double w0, double th0, int substeps, double u_before) {
  Simulated out;
  const std::size_t n = u.size();
  out.omega_rad_s.assign(n, w0);
  out.theta_rad.assign(n, th0);
  if (n == 0 || first >= n) return out;
  Shape s;
  s.friction = m.friction;
  s.phi = m.smoothing_rad_s;
  s.delay = m.delay_s > 0.0;
  const Params<double> p{m.a_per_s, m.b_rad_s2_per_V, m.coulomb_rad_s2, m.static_rad_s2 - m.coulomb_rad_s2,
                         m.stribeck_velocity_rad_s, m.offset_rad_s2, m.delay_s};
  if (!detail::simulate(p, s, period, std::max(1, substeps), u.data(), n, first, w0, th0, out.omega_rad_s.data(),
                        out.theta_rad.data(), u_before)) {
    out.omega_rad_s.clear();
    out.theta_rad.clear();
  }
  return out;
}

IdentResult identify(const std::vector<LogData>& logs, const IdentOptions& options) {
  validate(options);
  if (logs.empty()) throw std::logic_error("identify: no logs");
  IdentResult res;
  res.options = options;

  detail::Preparation prepared = detail::prepare_logs(logs, options);
  std::vector<Prepared>& prep = prepared.logs;
  const Free& free = prepared.free;
  const Shape& shape = prepared.shape;
  res.fitted = prepared.fitted;
  res.warnings = prepared.warnings;
  const double stuck_fraction = prepared.stuck_fraction;
  const std::string& stuck_text = prepared.stuck_text;
  const auto with_hint = [&](const ScenarioError& e) {
    if (!(stuck_fraction > 0.3)) return e;
    return ScenarioError(e.file(), e.line(), e.column(), e.key(),
                         detail::message_of(e) + " (" + stuck_text +
                             "; raise the excitation amplitude above the friction breakaway)");
  };
  detail::EquationError start;
  try {
    start = detail::equation_error(prep, shape, free, options);
  } catch (const ScenarioError& e) {
    throw with_hint(e);
  }
  res.initial.clear();
  for (const KeyInfo& k : kKeys)
    if (free.global[static_cast<std::size_t>(k.index)])
      res.initial.push_back({k.key, k.unit, param_value(start.p, k.index), kNaN, false});
  for (Prepared& P : prep) P.substeps = substeps_for(P.period_s, start.p, shape, options.substeps);
  detail::OutputError oe;
  try {
    oe = detail::output_error(prep, shape, free, start, options);
  } catch (const ScenarioError& e) {
    throw with_hint(e);
  }
  {
    bool refit = false;
    for (Prepared& P : prep) {
      const int need = substeps_for(P.period_s, oe.p, shape, options.substeps);
      if (need > P.substeps) {
        P.substeps = need;
        refit = true;
      }
    }
    if (refit) {
      detail::EquationError again = start;
      again.p = oe.p;
      again.x0 = oe.x0;
      oe = detail::output_error(prep, shape, free, again, options);
    }
  }
  res.substeps = prep.front().substeps;
  res.noise_rate_rad_s = oe.sigma_rate;
  res.noise_angle_rad = oe.sigma_angle;
  res.condition_number = oe.condition_number;
  res.iterations = oe.iterations;
  res.termination = oe.termination;
  res.initial_cost = oe.initial_cost;
  res.final_cost = oe.final_cost;
  res.residuals = oe.residuals;

  // Estimates and their covariance. The static level is reported as
  // s = c + (s - c): its variance var(c) + var(s - c) + 2 cov.
  std::vector<std::size_t> gpos;  // rows of the covariance for the globals, in kKeys order
  std::vector<int> gidx;
  for (const KeyInfo& k : kKeys) {
    if (!free.global[static_cast<std::size_t>(k.index)]) continue;
    for (std::size_t i = 0; i < oe.order.size(); ++i)
      if (oe.order[i] == k.index) gpos.push_back(i);
    gidx.push_back(k.index);
  }
  const std::size_t ng = gidx.size();
  // Transform M: reported = M · internal, identity except the static row.
  std::vector<std::vector<double>> M(ng, std::vector<double>(ng, 0.0));
  for (std::size_t i = 0; i < ng; ++i) {
    M[i][i] = 1.0;
    if (gidx[i] == detail::kDs)
      for (std::size_t j = 0; j < ng; ++j)
        if (gidx[j] == detail::kC) M[i][j] = 1.0;
  }
  std::vector<std::vector<double>> C(ng, std::vector<double>(ng, 0.0));
  for (std::size_t i = 0; i < ng; ++i)
    for (std::size_t j = 0; j < ng; ++j) {
      double s = 0.0;
      for (std::size_t p = 0; p < ng; ++p)
        for (std::size_t q = 0; q < ng; ++q) s += M[i][p] * oe.covariance[gpos[p]][gpos[q]] * M[j][q];
      C[i][j] = s;
    }
  const auto bound_hit = [&](int index, double v) {
    const double tol = 1e-9;
    switch (index) {
      case detail::kB: return std::fabs(v) <= tol * std::fabs(start.p.b);
      case detail::kC: return v <= tol * std::max(1e-6, std::fabs(start.p.c));
      case detail::kDs: return oe.p.ds <= tol * std::max(1e-6, std::fabs(start.p.ds));
      case detail::kVs: return oe.p.vs <= shape.phi * (1.0 + 1e-9);
      case detail::kTau: return v <= 1e-12 || v >= options.delay_max_s * (1.0 - 1e-9);
      default: return false;
    }
  };
  for (std::size_t i = 0; i < ng; ++i) {
    const KeyInfo* ki = nullptr;
    for (const KeyInfo& k : kKeys)
      if (k.index == gidx[i]) ki = &k;
    Estimate e{ki->key, ki->unit, param_value(oe.p, gidx[i]), std::sqrt(std::max(0.0, C[i][i])), false};
    e.at_bound = bound_hit(gidx[i], e.value);
    res.parameters.push_back(e);
  }
  res.correlation.assign(ng, std::vector<double>(ng, 0.0));
  for (std::size_t i = 0; i < ng; ++i)
    for (std::size_t j = 0; j < ng; ++j) {
      const double d = std::sqrt(std::max(0.0, C[i][i]) * std::max(0.0, C[j][j]));
      res.correlation[i][j] = i == j ? 1.0 : (d > 0.0 ? C[i][j] / d : 0.0);
    }

  // Simulate every log at the solution: fit percentages and the figure's series.
  const IdentifiedModel model = [&] {
    IdentifiedModel m;
    m.friction = options.friction;
    m.smoothing_rad_s = options.smoothing_rad_s;
    m.a_per_s = oe.p.a;
    m.b_rad_s2_per_V = oe.p.b;
    m.coulomb_rad_s2 = oe.p.c;
    m.static_rad_s2 = oe.p.c + oe.p.ds;
    m.stribeck_velocity_rad_s = oe.p.vs;
    m.offset_rad_s2 = oe.p.d0;
    m.delay_s = oe.p.tau;
    return m;
  }();
  Pool est_w, val_w, est_th, val_th;
  std::vector<double> est_residuals;
  for (std::size_t l = 0; l < prep.size(); ++l) {
    const Prepared& P = prep[l];
    const LogData& L = *P.log;
    std::array<double, 2> x0 = oe.x0[l];
    if (!P.estimation) {
      const double w0 = P.rate[P.first];
      const double th0 = P.has_angle ? L.theta_rad[P.first] : 0.0;
      x0 = detail::fit_initial_state(P, shape, free, oe.p, {w0, th0}, oe.sigma_rate, oe.sigma_angle);
    } else if (!free.angle && P.has_angle) {
      x0[1] = L.theta_rad[P.first];  // the angle's offset is not fitted: start from the measured one
    }
    // The figure and fit percentages use the model with τ even when it is 0
    // (simulate_model uses the delayed path only for τ > 0: identical output).
    const Simulated sim = simulate_model(model, L.u_V, P.period_s, P.first, x0[0], x0[1], P.substeps);
    if (sim.omega_rad_s.empty())
      throw ScenarioError(L.source, 0, 0, "", "the identified model diverges on this log");
    LogFit lf;
    lf.source = L.source;
    lf.validation_only = !P.estimation;
    lf.sample_period_s = P.period_s;
    lf.first = P.first;
    lf.split = P.split;
    lf.omega0_rad_s = x0[0];
    lf.theta0_rad = x0[1];
    lf.t_s.assign(L.t_s.begin() + static_cast<long>(P.first), L.t_s.end());
    const auto tail = [&](const std::vector<double>& v) {
      return std::vector<double>(v.begin() + static_cast<long>(P.first), v.end());
    };
    lf.estimation_rate_pct = lf.validation_rate_pct = lf.estimation_angle_pct = lf.validation_angle_pct = kNaN;
    if (P.has_rate) {
      lf.measured_rate = tail(L.omega_rad_s);
      lf.simulated_rate = tail(sim.omega_rad_s);
      lf.estimation_rate_pct = fit_over(L.omega_rad_s, sim.omega_rad_s, P.first, P.split);
      lf.validation_rate_pct = fit_over(L.omega_rad_s, sim.omega_rad_s, P.split, P.n);
      est_w.add(L.omega_rad_s, sim.omega_rad_s, P.first, P.split);
      val_w.add(L.omega_rad_s, sim.omega_rad_s, P.split, P.n);
      if (free.rate)
        for (std::size_t k = P.first; k < P.split; ++k) est_residuals.push_back(L.omega_rad_s[k] - sim.omega_rad_s[k]);
    }
    if (P.has_angle) {
      lf.measured_angle = tail(L.theta_rad);
      lf.simulated_angle = tail(sim.theta_rad);
      lf.estimation_angle_pct = fit_over(L.theta_rad, sim.theta_rad, P.first, P.split);
      lf.validation_angle_pct = fit_over(L.theta_rad, sim.theta_rad, P.split, P.n);
      est_th.add(L.theta_rad, sim.theta_rad, P.first, P.split);
      val_th.add(L.theta_rad, sim.theta_rad, P.split, P.n);
      if (!free.rate)
        for (std::size_t k = P.first; k < P.split; ++k) est_residuals.push_back(L.theta_rad[k] - sim.theta_rad[k]);
    }
    res.logs.push_back(std::move(lf));
  }
  res.estimation_rate_pct = est_w.percent();
  res.validation_rate_pct = val_w.percent();
  res.estimation_angle_pct = est_th.percent();
  res.validation_angle_pct = val_th.percent();

  // Warnings: what a control engineer should know before trusting the numbers.
  std::vector<std::string>& W = res.warnings;
  for (const Estimate& e : res.parameters) {
    if (e.at_bound)
      W.push_back(e.key + " = " + g6(e.value) + " lies on its bound: its std is not a standard error (the term may "
                                                "be absent: try without it)");
    else if (e.key != "offset_rad_s2" && e.key != "delay_s" && std::fabs(e.value) > 0.0 &&
             e.std > 0.2 * std::fabs(e.value))
      W.push_back(e.key + " is poorly determined: std " + g6(e.std) + " is " + g6(100.0 * e.std / std::fabs(e.value)) +
                  " % of its value (a longer log or a stronger excitation helps)");
  }
  for (std::size_t i = 0; i < ng; ++i)
    for (std::size_t j = i + 1; j < ng; ++j)
      if (std::fabs(res.correlation[i][j]) > 0.99)
        W.push_back(res.parameters[i].key + " and " + res.parameters[j].key + " are strongly correlated (" +
                    g6(res.correlation[i][j]) + "): the log hardly separates them");
  if (model.a_per_s > 0.0)
    W.push_back("a_per_s = " + g6(model.a_per_s) + " > 0: the identified axis is unstable in open loop (back-EMF "
                                                    "and viscous friction make a < 0 on a real motor)");
  if (options.substeps == 0 && res.substeps >= kMaxAutoSubsteps)
    W.push_back("the friction layer is stiff (c/φ = " + g6(model.coulomb_rad_s2 / options.smoothing_rad_s) +
                "/s): " + std::to_string(kMaxAutoSubsteps) +
                " RK4 steps per sample, the most chosen automatically, may not resolve it; raise "
                "--friction-smoothing or give --substeps");
  if (options.friction != FrictionForm::kNone && stuck_fraction > 0.3)
    W.push_back(stuck_text + "; raise the excitation amplitude above the friction breakaway");
  if (std::isfinite(res.validation_rate_pct) && res.fitted != FitOutput::kAngle && res.validation_rate_pct < 80.0)
    W.push_back("the validation fit of the rate is only " + g6(res.validation_rate_pct) +
                " %: the model does not explain the held-out data (other dynamics, a wrong friction form, or drift)");
  const auto [outside, worst] = whiteness(est_residuals);
  if (outside > 5)
    W.push_back("the residuals are not white (" + std::to_string(outside) +
                " of 25 autocorrelation lags outside the 99 % band, largest " + g6(worst) +
                "): unmodelled dynamics or coloured noise; the standard errors are then optimistic");
  return res;
}

}  // namespace eostab::ident
