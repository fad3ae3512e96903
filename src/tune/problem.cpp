// eostab tune: parsing of the --param/--robust/method forms, and validate():
// every input checked against the scenario and the key table before any
// simulation (see eostab/tune/tune.hpp).
#include "problem.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "eostab/io/schema.hpp"
#include "eostab/sim/controller_keys.hpp"
#include "eostab/io/text.hpp"

namespace eostab::tune {

namespace {

using io::in_quotes;

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t") + 1);
  return s;
}

bool read_number(std::string text, double& out) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.erase(0, 1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

const char* type_text(schema::Type t) {
  switch (t) {
    case schema::Type::kReal: return "real";
    case schema::Type::kInteger: return "integer";
    case schema::Type::kOddInteger: return "odd integer";
    case schema::Type::kString: return "string";
    case schema::Type::kChoice: return "choice";
    case schema::Type::kBool: return "boolean";
  }
  return "?";
}

/// Smallest odd integer >= v.
double odd_at_or_above(double v) {
  double c = std::ceil(v);
  if (std::fmod(std::fabs(c), 2.0) == 0.0) c += 1.0;
  return c;
}
/// Largest odd integer <= v.
double odd_at_or_below(double v) {
  double f = std::floor(v);
  if (std::fmod(std::fabs(f), 2.0) == 0.0) f -= 1.0;
  return f;
}

}  // namespace

Parameter parse_parameter(const std::string& text) {
  const auto fail = [&](const std::string& msg) { return TuneError("--param " + in_quotes(text) + ": " + msg); };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    // KEY alone: the key's default tuning range (from its declaration).
    Parameter p;
    p.key = trim(text);
    if (p.key.empty() || p.key.find_first_of(" \t:.") != std::string::npos)
      throw fail("expected KEY, KEY=LOW:HIGH or KEY=LOW:HIGH:log, e.g. F, F=0:10 or k=0.1:10:log");
    p.default_range = true;
    return p;
  }
  Parameter p;
  p.key = trim(text.substr(0, eq));
  if (p.key.empty()) throw fail("expected a controller key before \"=\" (`eostab list controller.TYPE` shows them)");
  if (p.key.find('.') != std::string::npos)
    throw fail("expected a key of the controller alone (e.g. F), not a dotted path (got " + in_quotes(p.key) +
               "); --controller chooses the controller");
  std::vector<std::string> parts;
  {
    std::string rest = text.substr(eq + 1);
    std::size_t from = 0;
    while (true) {
      const std::size_t colon = rest.find(':', from);
      parts.push_back(rest.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
      if (colon == std::string::npos) break;
      from = colon + 1;
    }
  }
  if (parts.size() < 2 || parts.size() > 3)
    throw fail("expected LOW:HIGH or LOW:HIGH:log after \"=\" (got " + in_quotes(text.substr(eq + 1)) + ")");
  if (!read_number(parts[0], p.low)) throw fail("LOW: expected a finite number (got " + in_quotes(trim(parts[0])) + ")");
  if (!read_number(parts[1], p.high)) throw fail("HIGH: expected a finite number (got " + in_quotes(trim(parts[1])) + ")");
  if (parts.size() == 3) {
    const std::string s = trim(parts[2]);
    if (s == "log") p.scale = Scale::kLog;
    else if (s == "linear" || s == "lin") p.scale = Scale::kLinear;
    else throw fail("expected the scale \"log\" or \"linear\" after HIGH (got " + in_quotes(s) + ")");
  }
  if (p.low == p.high)
    throw fail("empty range (LOW = HIGH = " + detail::num(p.low) + "); to fix a value use --set controller.NAME." +
               p.key + "=" + detail::num(p.low));
  if (p.low > p.high)
    throw fail("inverted bounds: expected LOW < HIGH (got LOW " + detail::num(p.low) + " > HIGH " +
               detail::num(p.high) + ")");
  if (p.scale == Scale::kLog && !(p.low > 0.0))
    throw fail("a log scale needs LOW > 0 (got LOW " + detail::num(p.low) + ")");
  return p;
}

Statistic parse_statistic(const std::string& text) {
  if (text == "p95") return Statistic::kP95;
  if (text == "worst") return Statistic::kWorst;
  if (text == "mean") return Statistic::kMean;
  throw TuneError("--robust-statistic: expected p95, worst or mean (got " + in_quotes(text) + ")");
}

const char* statistic_name(Statistic s) noexcept {
  switch (s) {
    case Statistic::kP95: return "p95";
    case Statistic::kWorst: return "worst";
    case Statistic::kMean: return "mean";
  }
  return "?";
}

GlobalMethod parse_global(const std::string& text) {
  if (text == "isres") return GlobalMethod::kIsres;
  if (text == "crs2") return GlobalMethod::kCrs2;
  if (text == "none") return GlobalMethod::kNone;
  throw TuneError("--global: expected isres, crs2 or none (got " + in_quotes(text) + ")");
}

LocalMethod parse_local(const std::string& text) {
  if (text == "cobyla") return LocalMethod::kCobyla;
  if (text == "bobyqa") return LocalMethod::kBobyqa;
  if (text == "none") return LocalMethod::kNone;
  throw TuneError("--local: expected cobyla, bobyqa or none (got " + in_quotes(text) + ")");
}

const char* method_name(GlobalMethod m) noexcept {
  switch (m) {
    case GlobalMethod::kIsres: return "isres";
    case GlobalMethod::kCrs2: return "crs2";
    case GlobalMethod::kNone: return "none";
  }
  return "?";
}

const char* method_name(LocalMethod m) noexcept {
  switch (m) {
    case LocalMethod::kCobyla: return "cobyla";
    case LocalMethod::kBobyqa: return "bobyqa";
    case LocalMethod::kNone: return "none";
  }
  return "?";
}

std::vector<Parameter> default_parameters(const std::string& type) {
  std::vector<Parameter> out;
  for (const schema::Section& sec : schema::sections()) {
    if (sec.path != "controller." + type) continue;
    for (const schema::Param& p : sec.params)
      if (p.tuned && p.tunable())
        out.push_back({p.key, p.tune_low, p.tune_high, p.log_scale ? Scale::kLog : Scale::kLinear, false});
  }
  return out;
}

RobustSet robust_set(const sweep::SweepSpec& spec, std::uint64_t runs) {
  if (runs > spec.runs)
    throw TuneError("--robust-runs: expected at most the sweep's " + std::to_string(spec.runs) + " runs (got " +
                    std::to_string(runs) + ")");
  RobustSet r;
  r.sweep_source = spec.source;
  r.sweep_name = spec.name;
  r.sweep_scenario = spec.scenario_path;
  r.sweep_seed = spec.seed;
  for (const sweep::Variation& v : spec.vary) r.varied_keys.push_back(v.key);
  const std::uint64_t n = runs == 0 ? spec.runs : runs;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t seed = sweep::run_seed(spec, i);
    std::vector<std::string> o = spec.fixed;  // the sweep's `set`, then the run's seed and samples (run_record)
    o.push_back("seed=" + std::to_string(seed));
    for (const auto& [k, v] : sweep::sample_run(spec, i)) o.push_back(k + "=" + v);
    r.runs.push_back(i);
    r.seeds.push_back(seed);
    r.overrides.push_back(std::move(o));
  }
  return r;
}

namespace detail {

std::string num(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

double Prepared::to_value(std::size_t i, double u) const noexcept {
  const Resolved& r = params[i];
  const double lo = r.parameter.low, hi = r.parameter.high;
  u = std::clamp(u, 0.0, 1.0);
  const double v = r.parameter.scale == Scale::kLog ? std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)))
                                                    : lo + u * (hi - lo);
  return admissible(i, v);
}

double Prepared::to_unit(std::size_t i, double value) const noexcept {
  const Resolved& r = params[i];
  const double lo = r.parameter.low, hi = r.parameter.high;
  if (!(value >= lo)) return 0.0;
  if (!(value <= hi)) return 1.0;
  const double u = r.parameter.scale == Scale::kLog ? (std::log(value) - std::log(lo)) / (std::log(hi) - std::log(lo))
                                                    : (value - lo) / (hi - lo);
  return std::clamp(u, 0.0, 1.0);
}

std::string Prepared::value_text(std::size_t i, double value) const {
  const schema::Type t = params[i].type;
  if (t == schema::Type::kInteger || t == schema::Type::kOddInteger)
    return std::to_string(static_cast<long long>(std::llround(value)));
  return num(value);
}

double Prepared::admissible(std::size_t i, double value) const noexcept {
  const Resolved& r = params[i];
  double v = std::clamp(value, r.parameter.low, r.parameter.high);
  if (r.type == schema::Type::kInteger) {
    v = std::clamp(std::round(v), std::ceil(r.parameter.low), std::floor(r.parameter.high));
  } else if (r.type == schema::Type::kOddInteger) {
    v = 2.0 * std::round((v - 1.0) / 2.0) + 1.0;
    v = std::clamp(v, odd_at_or_above(r.parameter.low), odd_at_or_below(r.parameter.high));
  }
  return v;
}

std::vector<std::string> Prepared::candidate(const std::vector<double>& values) const {
  std::vector<std::string> o;
  for (std::size_t i = 0; i < params.size(); ++i) o.push_back(params[i].prefix + value_text(i, values[i]));
  return o;
}

namespace {

double original_value(const ControllerSpec& c, const std::string& key) {
  return get_key(c.params, key).value_or(0.0);  // the scenario's value with --set, or the member's default
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code e1, e2;
  const auto ca = std::filesystem::weakly_canonical(a, e1);
  const auto cb = std::filesystem::weakly_canonical(b, e2);
  return !e1 && !e2 && ca == cb;
}

}  // namespace

Prepared prepare(const TuneProblem& pb, const TuneOptions& opt) {
  Prepared P;
  P.problem = &pb;
  // The scenario itself (and --set): a located ScenarioError.
  P.base = load_scenario_string(pb.scenario_text, pb.scenario_source, pb.overrides);

  // --controller
  std::string have;
  for (const ControllerSpec& c : P.base.controllers) have += (have.empty() ? "" : ", ") + c.name;
  if (pb.controller.empty()) {
    if (P.base.controllers.size() != 1)
      throw TuneError("--controller: the scenario has " + std::to_string(P.base.controllers.size()) +
                      " controllers (" + have + "); name the one to tune");
    P.controller_index = 0;
  } else {
    std::vector<std::string> names;
    bool found = false;
    for (std::size_t i = 0; i < P.base.controllers.size(); ++i) {
      names.push_back(P.base.controllers[i].name);
      if (P.base.controllers[i].name == pb.controller) {
        P.controller_index = i;
        found = true;
      }
    }
    if (!found) {
      const std::string hint = schema::suggest(pb.controller, names);
      throw TuneError("--controller: no controller " + in_quotes(pb.controller) + " in " + pb.scenario_source +
                      " (have: " + have + ")" + (hint.empty() ? "" : "; did you mean " + in_quotes(hint) + "?"));
    }
  }
  const ControllerSpec& ctrl = P.base.controllers[P.controller_index];
  P.controller = ctrl.name;
  P.type = ctrl.type;
  const schema::Section& sec = schema::section("controller." + ctrl.type);

  // --param
  if (pb.parameters.empty()) throw TuneError("--param: give at least one KEY=LOW:HIGH to tune");
  if (pb.parameters.size() > 32)
    throw TuneError("--param: at most 32 parameters (got " + std::to_string(pb.parameters.size()) + ")");
  std::set<std::string> seen;
  for (Parameter p : pb.parameters) {
    if (p.default_range) {
      const schema::Param* dp = schema::find(sec, p.key);
      if (dp != nullptr && !dp->tunable())
        throw TuneError("--param " + in_quotes(p.key) + ": " + in_quotes(p.key) + " of controller type " + ctrl.type +
                        " has no default tuning range; give KEY=LOW:HIGH");
      if (dp != nullptr) {
        p.low = dp->tune_low;
        p.high = dp->tune_high;
        p.scale = dp->log_scale ? Scale::kLog : Scale::kLinear;
      }
    }
    const std::string flag = "--param " + in_quotes(p.key + "=" + num(p.low) + ":" + num(p.high) +
                                                 (p.scale == Scale::kLog ? ":log" : ""));
    // Re-check what parse_parameter() checks: callers may build Parameters directly.
    if (!std::isfinite(p.low) || !std::isfinite(p.high)) throw TuneError(flag + ": bounds must be finite numbers");
    if (p.low == p.high) throw TuneError(flag + ": empty range (LOW = HIGH)");
    if (p.low > p.high) throw TuneError(flag + ": inverted bounds: expected LOW < HIGH");
    if (p.scale == Scale::kLog && !(p.low > 0.0)) throw TuneError(flag + ": a log scale needs LOW > 0");
    const schema::Param* sp = schema::find(sec, p.key);
    if (sp == nullptr) {
      std::vector<std::string> keys;
      for (const schema::Param& q : sec.params) keys.push_back(q.key);
      const std::string hint = schema::suggest(p.key, keys);
      throw TuneError(flag + ": unknown key " + in_quotes(p.key) + " of controller " + in_quotes(ctrl.name) + " (type " +
                      ctrl.type + ")" + (hint.empty() ? "" : "; did you mean " + in_quotes(hint) + "?") +
                      " (`eostab list controller." + ctrl.type + "` shows its keys)");
    }
    if (sp->type != schema::Type::kReal && sp->type != schema::Type::kInteger &&
        sp->type != schema::Type::kOddInteger)
      throw TuneError(flag + ": " + in_quotes(p.key) + " is a " + type_text(sp->type) + " (" + schema::range_text(*sp) +
                      "), not a number; only numeric keys can be tuned (set it with --set)");
    if (!seen.insert(p.key).second) throw TuneError(flag + ": " + in_quotes(p.key) + " is given twice");
    for (const auto& [which, v] : {std::pair<const char*, double>{"LOW", p.low}, {"HIGH", p.high}}) {
      if (!schema::in_range(*sp, v))
        throw TuneError(flag + ": " + which + " " + num(v) + " is outside the valid range of " + p.key + " (" +
                        schema::range_text(*sp) + ")");
    }
    if (sp->type == schema::Type::kInteger && std::ceil(p.low) > std::floor(p.high))
      throw TuneError(flag + ": " + p.key + " is an integer and no integer lies in [" + num(p.low) + ", " +
                      num(p.high) + "]");
    if (sp->type == schema::Type::kOddInteger && odd_at_or_above(std::max(p.low, 1.0)) > std::floor(p.high))
      throw TuneError(flag + ": " + p.key + " is a positive odd integer and none lies in [" + num(p.low) + ", " +
                      num(p.high) + "]");
    Resolved r;
    r.parameter = p;
    if (sp->type == schema::Type::kOddInteger) r.parameter.low = std::max(p.low, 1.0);
    r.type = sp->type;
    r.original = original_value(ctrl, p.key);
    r.prefix = "controller." + ctrl.name + "." + p.key + "=";
    P.params.push_back(std::move(r));
  }

  // --objective, --constraint
  P.objective = Expression::parse(pb.objective, "--objective");
  for (const std::string& c : pb.constraints) P.constraints.push_back(parse_constraint(c));

  // --robust
  if (pb.robust) {
    const RobustSet& rs = *pb.robust;
    const std::string flag = "--robust " + rs.sweep_source;
    if (rs.overrides.empty()) throw TuneError(flag + ": the set has no runs");
    if (rs.overrides.size() != rs.seeds.size() || rs.overrides.size() != rs.runs.size())
      throw TuneError(flag + ": runs, seeds and overrides differ in length");
    for (const Resolved& r : P.params) {
      const std::string key = "controller." + ctrl.name + "." + r.parameter.key;
      for (const std::string& o : rs.overrides.front()) {
        if (trim(o.substr(0, o.find('='))) == key)
          throw TuneError(flag + ": the sweep sets or varies " + key + ", which is being tuned");
      }
    }
    for (std::size_t i = 0; i < rs.overrides.size(); ++i) {
      std::vector<std::string> o = pb.overrides;
      o.insert(o.end(), rs.overrides[i].begin(), rs.overrides[i].end());
      try {
        P.runs.push_back(load_scenario_string(pb.scenario_text, pb.scenario_source, o));
      } catch (const ScenarioError& e) {
        throw TuneError(flag + ": run " + std::to_string(rs.runs[i]) + " does not apply to " + pb.scenario_source +
                        ": " + e.what());
      }
    }
    if (!rs.sweep_scenario.empty() && !same_file(rs.sweep_scenario, pb.scenario_source))
      P.warnings.push_back("the sweep's base scenario " + rs.sweep_scenario + " is not " + pb.scenario_source +
                           ": its sampled values (resolved against " + rs.sweep_scenario + ") are applied to " +
                           pb.scenario_source);
  }

  if (!pb.robust) P.runs.push_back(P.base);

  // Starting points
  if (pb.starting_points.size() > 64)
    throw TuneError("starting_points: at most 64 (got " + std::to_string(pb.starting_points.size()) + ")");
  for (std::size_t j = 0; j < pb.starting_points.size(); ++j) {
    const std::vector<double>& x = pb.starting_points[j];
    if (x.size() != P.params.size())
      throw TuneError("starting_points[" + std::to_string(j) + "]: expected " + std::to_string(P.params.size()) +
                      " values, one per tuned key (got " + std::to_string(x.size()) + ")");
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!std::isfinite(x[i]))
        throw TuneError("starting_points[" + std::to_string(j) + "]: " + P.params[i].parameter.key +
                        " must be a finite number (got " + num(x[i]) + ")");
  }

  // Options
  if (opt.starts < 1 || opt.starts > 256)
    throw TuneError("--starts: expected 1 to 256 (got " + std::to_string(opt.starts) + ")");
  if (opt.evaluations < opt.starts || opt.evaluations > 1'000'000)
    throw TuneError("--evaluations: expected " + std::to_string(opt.starts) + " (one per start) to 1000000 (got " +
                    std::to_string(opt.evaluations) + ")");
  if (!std::isfinite(opt.time_limit_s) || opt.time_limit_s < 0.0)
    throw TuneError("--time-limit: expected seconds >= 0, 0 = none (got " + num(opt.time_limit_s) + ")");
  if (opt.jobs > 1024) throw TuneError("--jobs: expected 0 to 1024 (got " + std::to_string(opt.jobs) + ")");
  if (opt.global == GlobalMethod::kNone && opt.local == LocalMethod::kNone)
    throw TuneError("--global none with --local none: no stage would search");
  if (!(opt.global_fraction > 0.0 && opt.global_fraction < 1.0))
    throw TuneError("--global-fraction: expected a share in (0, 1) (got " + num(opt.global_fraction) + ")");
  if (opt.local == LocalMethod::kBobyqa && P.params.size() < 2)
    throw TuneError("--local bobyqa: BOBYQA needs at least two parameters (got one); use --local cobyla");
  return P;
}

}  // namespace detail

void validate(const TuneProblem& problem, const TuneOptions& options) { (void)detail::prepare(problem, options); }

std::vector<std::string> candidate_overrides(const TuneProblem& problem, const std::vector<double>& values) {
  const detail::Prepared P = detail::prepare(problem, TuneOptions{});
  if (values.size() != P.params.size())
    throw TuneError("candidate_overrides: expected " + std::to_string(P.params.size()) + " values (got " +
                    std::to_string(values.size()) + ")");
  std::vector<double> v(values.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = P.admissible(i, values[i]);
  return P.candidate(v);
}

}  // namespace eostab::tune
