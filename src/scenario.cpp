// Scenario loading: TOML -> validated Scenario, against the key table of
// eostab/io/schema.hpp. Every error names file, line, column, key and what was
// expected, and is thrown as ScenarioError before anything is run or written.
#include "eostab/sim/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "eostab/io/schema.hpp"

namespace eostab {

ScenarioError::ScenarioError(std::string file, int line, int column, std::string key, const std::string& message)
    : std::runtime_error([&] {
        std::string where = file;
        if (line > 0) where += ":" + std::to_string(line) + ":" + std::to_string(column);
        return where + ": " + (key.empty() ? std::string() : key + ": ") + message;
      }()),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)) {}

std::int64_t step_count(const Scenario& sc) noexcept {
  return static_cast<std::int64_t>(std::llround(sc.duration_s / sc.simulation.dt_s));
}

namespace {

using schema::Param;
using schema::Section;
using schema::Type;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string describe(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string()) os << '"' << *n.value<std::string>() << '"';
  else if (n.is_floating_point()) {
    std::string t = num(*n.value<double>());
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // 7.0 is not the integer 7
    os << t;
  } else if (n.is_integer()) os << *n.value<std::int64_t>();
  else if (n.is_boolean()) os << (*n.value<bool>() ? "true" : "false");
  else if (n.is_table()) os << "a table";
  else if (n.is_array()) os << "an array";
  else os << "a date/time";
  return os.str();
}

/// Location of a node: "file:line:col", or the --set text for overridden values.
struct Where {
  std::string file;
  int line{0};
  int column{0};
};

/// Nodes put in place by --set, with the argument that did it: toml++ does
/// not copy source regions when a node is inserted, so errors about an
/// overridden value are located by this table (filled by apply_override,
/// valid while one load_scenario_string runs on this thread).
thread_local std::map<const toml::node*, std::string> t_set_nodes;

Where where_of(const toml::node* n, const std::string& file) {
  if (n == nullptr) return {file, 0, 0};
  if (const auto it = t_set_nodes.find(n); it != t_set_nodes.end()) return {"--set " + it->second, 0, 0};
  const toml::source_region& src = n->source();
  if (src.path && src.path->rfind("--set ", 0) == 0) return {*src.path, 0, 0};
  return {file, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column)};
}

[[noreturn]] void fail_at(const toml::node* n, const std::string& file, const std::string& key,
                          const std::string& msg) {
  const Where w = where_of(n, file);
  throw ScenarioError(w.file, w.line, w.column, key, msg);
}

/// Reads one table against one schema section.
class Reader {
 public:
  Reader(const toml::table& t, const Section& s, std::string prefix, const std::string& file)
      : t_(t), s_(s), prefix_(std::move(prefix)), file_(file) {
    check_unknown();
  }

  [[nodiscard]] std::string key_path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    const toml::node* n = t_.get(key);
    fail_at(n != nullptr ? n : &t_, file_, key_path(key), msg);
  }
  [[nodiscard]] bool has(const std::string& key) const { return t_.get(key) != nullptr; }

  double real(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_value;
    double v = 0;
    if (n->is_floating_point()) v = *n->value<double>();
    else if (n->is_integer()) v = static_cast<double>(*n->value<std::int64_t>());
    else fail(key, "expected a number [" + p.unit + "], " + schema::range_text(p) + " (got " + describe(*n) + ")");
    if (!std::isfinite(v)) fail(key, "expected a finite number (got " + describe(*n) + ")");
    if (!schema::in_range(p, v)) fail(key, "expected " + schema::range_text(p) + " (got " + num(v) + ")");
    return v;
  }
  int odd(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return static_cast<int>(missing(p).default_value);
    if (!n->is_integer()) fail(key, "expected a positive odd integer (got " + describe(*n) + ")");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v <= 0 || v % 2 == 0 || v > 1000001)
      fail(key, "expected a positive odd integer up to 1000001 (got " + std::to_string(v) + ")");
    return static_cast<int>(v);
  }
  std::int64_t integer(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return static_cast<std::int64_t>(missing(p).default_value);
    if (!n->is_integer()) fail(key, "expected an integer, " + schema::range_text(p) + " (got " + describe(*n) + ")");
    const std::int64_t v = *n->value<std::int64_t>();
    if (!schema::in_range(p, static_cast<double>(v)))
      fail(key, "expected an integer " + schema::range_text(p) + " (got " + std::to_string(v) + ")");
    return v;
  }
  std::string str(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) {
      missing(p);
      return "";
    }
    if (!n->is_string()) fail(key, "expected a string (got " + describe(*n) + ")");
    return *n->value<std::string>();
  }
  std::string choice(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_text;
    if (!n->is_string()) fail(key, "expected " + schema::range_text(p) + " (got " + describe(*n) + ")");
    const std::string v = *n->value<std::string>();
    for (const std::string& c : p.choices)
      if (c == v) return v;
    const std::string hint = schema::suggest(v, p.choices);
    fail(key, "expected " + schema::range_text(p) + " (got \"" + v + "\")" +
                  (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
  }
  bool boolean(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_value != 0.0;
    if (!n->is_boolean()) fail(key, "expected true or false (got " + describe(*n) + ")");
    return *n->value<bool>();
  }
  [[nodiscard]] const toml::table& table() const { return t_; }

 private:
  const Param& param(const std::string& key) const {
    const Param* p = schema::find(s_, key);
    if (p == nullptr) throw std::logic_error("schema lacks " + s_.path + "." + key);
    return *p;
  }
  const Param& missing(const Param& p) const {
    if (p.required)
      fail_at(&t_, file_, key_path(p.key),
              "missing required key (expected " + schema::range_text(p) + (p.unit.empty() ? "" : " [" + p.unit + "]") +
                  ")");
    return p;
  }
  void check_unknown() const {
    std::vector<std::string> known;
    for (const Param& p : s_.params) known.push_back(p.key);
    for (const std::string& sub : s_.subtables) known.push_back(sub);
    for (auto&& [k, node] : t_) {
      const std::string key(k.str());
      bool ok = false;
      for (const std::string& c : known) ok = ok || c == key;
      if (ok) continue;
      const std::string hint = schema::suggest(key, known);
      fail_at(&node, file_, key_path(key),
              "unknown key in " + (s_.path.empty() ? std::string("the top level") : s_.title) +
                  (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
    }
  }

  const toml::table& t_;
  const Section& s_;
  std::string prefix_;
  const std::string& file_;
};

const toml::table* sub_table(const toml::table& root, const std::string& key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) fail_at(n, file, key, "expected a table [" + key + "] (got " + describe(*n) + ")");
  return n->as_table();
}

MotorConstants read_motor(const Reader& r, const MotorConstants& defaults) {
  MotorConstants m = defaults;
  const auto get = [&](const char* key, double& field) {
    if (r.has(key)) field = r.real(key);
  };
  get("resistance_ohm", m.resistance_ohm);
  get("torque_constant_Nm_per_A", m.torque_constant_Nm_per_A);
  get("back_emf_V_s_per_rad", m.back_emf_V_s_per_rad);
  get("amplifier_gain", m.amplifier_gain);
  get("inertia_kg_m2", m.inertia_kg_m2);
  return m;
}

std::string type_of(const toml::table& t, const std::string& family, const std::string& key_path,
                    const std::string& file, const char* fallback) {
  const toml::node* n = t.get("type");
  const std::vector<std::string> types = schema::types_of(family);
  if (n == nullptr) {
    if (fallback != nullptr) return fallback;
    std::string list;
    for (const auto& ty : types) list += (list.empty() ? "" : ", ") + ty;
    fail_at(&t, file, key_path + ".type", "missing required key (expected one of: " + list + ")");
  }
  if (!n->is_string()) fail_at(n, file, key_path + ".type", "expected a string (got " + describe(*n) + ")");
  const std::string v = *n->value<std::string>();
  for (const auto& ty : types)
    if (ty == v) return v;
  std::string list;
  for (const auto& ty : types) list += (list.empty() ? "" : ", ") + ty;
  const std::string hint = schema::suggest(v, types);
  fail_at(n, file, key_path + ".type",
          "unknown " + family + " type \"" + v + "\" (expected one of: " + list + ")" +
              (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
}

core::SwitchingFunction switching_of(const std::string& v) {
  if (v == "saturation") return core::SwitchingFunction::kSaturation;
  if (v == "tanh") return core::SwitchingFunction::kTanh;
  return core::SwitchingFunction::kSign;
}

/// The key that a core::ParamError is about, for messages.
const char* key_of(core::ParamError e) {
  using E = core::ParamError;
  switch (e) {
    case E::kObserverGain: return "observer_gain";
    case E::kAlpha: return "alpha";
    case E::kBeta: return "beta";
    case E::kG: return "g";
    case E::kH: return "h";
    case E::kP: return "p";
    case E::kQ: return "q";
    case E::kPOverQ: return "p";
    case E::kGOverH: return "g";
    case E::kEpsilon: return "epsilon";
    case E::kK: return "k";
    case E::kN: return "N";
    case E::kF: return "F";
    case E::kSigmaThreshold: return "sigma_threshold";
    case E::kBoundaryLayer: return "boundary_layer";
    case E::kSwitching: return "switching";
    case E::kSmcC: return "c";
    case E::kSmcGain: return "switching_gain";
    case E::kSmcReachingRate: return "reaching_rate";
    case E::kPidAngleKp: return "angle_kp";
    case E::kPidAngleKi: return "angle_ki";
    case E::kPidRateKp: return "rate_kp";
    case E::kPidRateKi: return "rate_ki";
    case E::kPidRateKd: return "rate_kd";
    case E::kPidRateLimit: return "rate_limit_rad_s";
    case E::kPidDerivativeFilter: return "derivative_filter_s";
    case E::kOutputLimit: return "output_limit_V";
    default: return "type";
  }
}

ControllerSpec read_controller(const toml::table& t, std::size_t index, const MotorConstants& nominal,
                               const std::string& file) {
  const std::string type = type_of(t, "controller", "controller." + std::to_string(index), file, nullptr);
  const toml::node* name_node = t.get("name");
  std::string name = type;
  if (name_node != nullptr && name_node->is_string()) name = *name_node->value<std::string>();
  const Reader r(t, schema::section("controller." + type), "controller." + name, file);
  if (r.has("name")) {
    name = r.str("name");
    if (name.empty() || name.find_first_of("/\\.,\n\r\t ") != std::string::npos || name == "..")
      r.fail("name", "expected a non-empty name without spaces, dots, commas or slashes (got \"" + name + "\")");
  }
  ControllerSpec c;
  c.name = name;
  c.type = type;
  core::ControllerParams<double>& p = c.params;
  p.model = nominal.model();
  p.output_limit_V = r.real("output_limit_V");
  if (type == "i-nftsmc" || type == "nftsmc-fixed") {
    p.kind = type == "i-nftsmc" ? core::ControllerKind::kINftsmc : core::ControllerKind::kNftsmcFixed;
    core::NftsmcParams<double>& n = p.nftsmc;
    n.alpha = r.real("alpha");
    n.beta = r.real("beta");
    n.g = r.odd("g");
    n.h = r.odd("h");
    n.p = r.odd("p");
    n.q = r.odd("q");
    n.epsilon = r.real("epsilon");
    if (type == "i-nftsmc") {
      n.gain_mode = core::GainMode::kTimeVarying;
      n.k_per_s = r.real("k");
      n.n_rad_s3 = r.real("N");
      n.f_rad_s2 = r.real("F");
      n.sigma_threshold = r.real("sigma_threshold");
    } else {
      n.gain_mode = core::GainMode::kFixed;
    }
    n.switching = switching_of(r.choice("switching"));
    n.boundary_layer = r.real("boundary_layer");
  } else if (type == "smc") {
    p.kind = core::ControllerKind::kSmc;
    p.smc.c_per_s = r.real("c");
    p.smc.switching_gain = r.real("switching_gain");
    p.smc.reaching_rate_per_s = r.real("reaching_rate");
    p.smc.switching = switching_of(r.choice("switching"));
    p.smc.boundary_layer = r.real("boundary_layer");
  } else {
    p.kind = core::ControllerKind::kPid;
    p.use_observer = false;
    p.pid.angle_kp = r.real("angle_kp");
    p.pid.angle_ki = r.real("angle_ki");
    p.pid.rate_kp = r.real("rate_kp");
    p.pid.rate_ki = r.real("rate_ki");
    p.pid.rate_kd = r.real("rate_kd");
    p.pid.rate_limit_rad_s = r.real("rate_limit_rad_s");
    p.pid.derivative_filter_s = r.real("derivative_filter_s");
    p.pid.rate_feedforward = r.boolean("rate_feedforward");
  }
  if (p.kind != core::ControllerKind::kPid) {
    p.use_observer = r.choice("observer") == "ndob";
    p.observer.gain_per_s = r.real("observer_gain");
    p.observer.discretization = r.choice("observer_discretization") == "euler"
                                    ? core::ObserverDiscretization::kEuler
                                    : core::ObserverDiscretization::kExactZoh;
  }
  const core::ParamError err = core::validate(p);
  if (err != core::ParamError::kOk) {
    std::string msg = core::error_name(err);
    if (err == core::ParamError::kPOverQ)
      msg += " (got p/q = " + std::to_string(p.nftsmc.p) + "/" + std::to_string(p.nftsmc.q) + ")";
    if (err == core::ParamError::kGOverH)
      msg += " (got g/h = " + std::to_string(p.nftsmc.g) + "/" + std::to_string(p.nftsmc.h) +
             " <= p/q = " + std::to_string(p.nftsmc.p) + "/" + std::to_string(p.nftsmc.q) + ")";
    r.fail(key_of(err), msg);
  }
  return c;
}

Disturbance read_disturbance(const toml::table& t, std::size_t index, const std::string& file) {
  const std::string prefix = "disturbance." + std::to_string(index);
  const std::string type = type_of(t, "disturbance", prefix, file, nullptr);
  const Reader r(t, schema::section("disturbance." + type), prefix, file);
  Disturbance d;
  d.start_time_s = r.real("start_time_s");
  if (type == "sine") {
    d.kind = DisturbanceKind::kAccelSine;
    d.amplitude = r.real("amplitude_rad_s2");
    d.frequency_rad_s = r.real("frequency_rad_s");
    d.phase_rad = r.real("phase_rad");
  } else if (type == "constant") {
    d.kind = DisturbanceKind::kAccelConstant;
    d.value = r.real("value_rad_s2");
  } else if (type == "torque-sine") {
    d.kind = DisturbanceKind::kTorqueSine;
    d.amplitude = r.real("amplitude_Nm");
    d.frequency_rad_s = r.real("frequency_rad_s");
    d.phase_rad = r.real("phase_rad");
  } else {
    d.kind = DisturbanceKind::kTorqueConstant;
    d.value = r.real("value_Nm");
  }
  return d;
}

const toml::array* array_of_tables(const toml::table& root, const std::string& key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (n == nullptr) return nullptr;
  if (n->is_array() && n->as_array()->empty()) return n->as_array();  // `key = []`: none
  if (!n->is_array_of_tables())
    fail_at(n, file, key, "expected an array of tables [[" + key + "]] (got " + describe(*n) + ")");
  return n->as_array();
}

void check_multiple(const Reader& r, const std::string& key, double period, double dt) {
  const double ratio = period / dt;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 * std::max(1.0, ratio) || std::round(ratio) < 1.0)
    r.fail(key, "expected a whole multiple of dt_s = " + num(dt) + " (got " + num(period) + ")");
}

// [sensors], [actuator], [base_motion]: all off unless set (docs/sweeps.md).
void read_realism(const toml::table& root, const std::string& file, FileAccess files, Scenario& sc) {
  if (const toml::table* t = sub_table(root, "sensors", file)) {
    const Reader r(*t, schema::section("sensors"), "sensors", file);
    SensorSpec& s = sc.sensors;
    s.encoder_counts_per_rev = r.real("encoder_counts_per_rev");
    const std::int64_t bits = r.integer("encoder_bits");
    if (bits > 0) {
      if (r.has("encoder_counts_per_rev"))
        r.fail("encoder_bits", "give encoder_bits or encoder_counts_per_rev, not both");
      s.encoder_counts_per_rev = std::ldexp(1.0, static_cast<int>(bits));
    }
    s.gyro_noise_density_rad_s_rtHz = r.real("gyro_noise_density_rad_s_rtHz");
    s.gyro_bias_rad_s = r.real("gyro_bias_rad_s");
    s.sample_delay_samples = static_cast<int>(r.integer("sample_delay_samples"));
    s.rate_source = r.choice("rate_source") == "encoder" ? RateSource::kEncoder : RateSource::kGyro;
    s.rate_filter_cutoff_hz = r.real("rate_filter_cutoff_hz");
  }
  if (const toml::table* t = sub_table(root, "actuator", file)) {
    const Reader r(*t, schema::section("actuator"), "actuator", file);
    sc.actuator.saturation_V = r.real("saturation_V");
    sc.actuator.pwm_bits = static_cast<int>(r.integer("pwm_bits"));
    if (sc.actuator.pwm_bits > 0 && !(sc.actuator.saturation_V > 0))
      r.fail("pwm_bits", "needs saturation_V > 0 (the PWM range is ±saturation_V)");
  }
  if (const toml::table* t = sub_table(root, "base_motion", file)) {
    const Reader r(*t, schema::section("base_motion"), "base_motion", file);
    BaseMotionSpec& b = sc.base_motion;
    const std::string prof = r.choice("profile");
    b.kind = prof == "sine"     ? BaseMotionKind::kSine
             : prof == "random" ? BaseMotionKind::kRandom
             : prof == "csv"    ? BaseMotionKind::kCsv
                                : BaseMotionKind::kNone;
    b.amplitude_rad_s = r.real("amplitude_rad_s");
    b.frequency_rad_s = r.real("frequency_rad_s");
    b.phase_rad = r.real("phase_rad");
    b.rms_rad_s = r.real("rms_rad_s");
    b.bandwidth_hz = r.real("bandwidth_hz");
    b.sample_period_s = r.real("sample_period_s");
    if (b.kind == BaseMotionKind::kCsv) {
      b.file = r.has("file") ? r.str("file") : "";
      if (b.file.empty()) r.fail("profile", "profile = \"csv\" needs file = \"PATH\" (columns t_s,rate_rad_s)");
      if (files == FileAccess::kDeny)
        r.fail("file", "this scenario may not open files (the page server never reads a path sent to it); run it "
                       "with `eostab run` (got \"" + b.file + "\")");
      std::filesystem::path path(b.file);
      if (path.is_relative() && file != "<string>") path = std::filesystem::path(file).parent_path() / path;
      std::error_code fs_ec;
      if (std::filesystem::exists(path, fs_ec) && !std::filesystem::is_regular_file(path, fs_ec))
        r.fail("file", "the base-rate profile " + path.string() + " is not a regular file");
      std::ifstream in(path, std::ios::binary);
      if (!in) r.fail("file", "cannot open the base-rate profile " + path.string());
      std::ostringstream ss;
      ss << in.rdbuf();
      try {
        b.profile = std::make_shared<const BaseProfile>(parse_base_profile_csv(ss.str(), path.string()));
      } catch (const std::runtime_error& e) {
        r.fail("file", e.what());
      }
    }
  }
}

Scenario build(const toml::table& root, const std::string& file, FileAccess files) {
  Scenario sc;
  sc.source = file;
  const Reader top(root, schema::section(""), "", file);
  sc.name = top.str("name");
  if (sc.name.empty() || sc.name.find_first_of("/\\\n\r\t") != std::string::npos || sc.name == "." || sc.name == "..")
    top.fail("name", "expected a non-empty name without slashes (got \"" + sc.name + "\")");
  sc.description = top.has("description") ? top.str("description") : "";
  sc.duration_s = top.real("duration_s");
  sc.seed = static_cast<std::uint64_t>(top.integer("seed"));

  // [plant] and [plant.actual]
  if (const toml::table* pt = sub_table(root, "plant", file)) {
    const Reader r(*pt, schema::section("plant"), "plant", file);
    sc.nominal = read_motor(r, MotorConstants{});
    sc.initial_angle_rad = r.real("initial_angle_rad");
    sc.initial_rate_rad_s = r.real("initial_rate_rad_s");
    sc.actual = sc.nominal;
    if (const toml::table* at = sub_table(*pt, "actual", file)) {
      const Reader ra(*at, schema::section("plant.actual"), "plant.actual", file);
      sc.actual = read_motor(ra, sc.nominal);
    }
  } else {
    sc.actual = sc.nominal;
  }

  // [friction]
  if (const toml::table* ft = sub_table(root, "friction", file)) {
    const Reader r(*ft, schema::section("friction"), "friction", file);
    const std::string model = r.choice("model");
    FrictionParams& f = sc.friction;
    f.model = model == "coulomb-viscous" ? FrictionModel::kCoulombViscous
              : model == "stribeck"      ? FrictionModel::kStribeck
              : model == "lugre"         ? FrictionModel::kLuGre
                                         : FrictionModel::kNone;
    f.coulomb_Nm = r.real("coulomb_Nm");
    f.static_Nm = r.real("static_Nm");
    f.stribeck_velocity_rad_s = r.real("stribeck_velocity_rad_s");
    f.viscous_Nm_s_per_rad = r.real("viscous_Nm_s_per_rad");
    f.smoothing_rad_s = r.real("smoothing_rad_s");
    f.lugre_stiffness_Nm_per_rad = r.real("lugre_stiffness_Nm_per_rad");
    f.lugre_damping_Nm_s_per_rad = r.real("lugre_damping_Nm_s_per_rad");
    if ((f.model == FrictionModel::kStribeck || f.model == FrictionModel::kLuGre) && f.static_Nm < f.coulomb_Nm)
      r.fail("static_Nm", "expected >= coulomb_Nm = " + num(f.coulomb_Nm) + " (got " + num(f.static_Nm) + ")");
    if (f.model == FrictionModel::kLuGre && !(f.coulomb_Nm > 0.0))
      r.fail("coulomb_Nm", "expected > 0 for the LuGre model (got " + num(f.coulomb_Nm) + ")");
  }

  // [reference]
  if (const toml::table* rt = sub_table(root, "reference", file)) {
    const std::string type = type_of(*rt, "reference", "reference", file, "step");
    const Reader r(*rt, schema::section("reference." + type), "reference", file);
    ReferenceSpec& ref = sc.reference;
    ref.offset_rad = r.real("offset_rad");
    ref.start_time_s = r.real("start_time_s");
    if (type == "step") {
      ref.kind = ReferenceKind::kStep;
      ref.amplitude_rad = r.real("amplitude_rad");
    } else if (type == "sine") {
      ref.kind = ReferenceKind::kSine;
      ref.amplitude_rad = r.real("amplitude_rad");
      ref.frequency_rad_s = r.real("frequency_rad_s");
      ref.phase_rad = r.real("phase_rad");
    } else {
      ref.kind = ReferenceKind::kRamp;
      ref.slope_rad_s = r.real("slope_rad_s");
    }
  }

  // [[disturbance]]
  if (const toml::array* arr = array_of_tables(root, "disturbance", file)) {
    for (std::size_t i = 0; i < arr->size(); ++i)
      sc.disturbances.push_back(read_disturbance(*arr->get(i)->as_table(), i, file));
  }

  // [simulation]
  if (const toml::table* st = sub_table(root, "simulation", file)) {
    const Reader r(*st, schema::section("simulation"), "simulation", file);
    SimulationSpec& s = sc.simulation;
    s.dt_s = r.real("dt_s");
    s.control_period_s = r.has("control_period_s") ? r.real("control_period_s") : s.dt_s;
    s.log_period_s = r.has("log_period_s")
                         ? r.real("log_period_s")
                         : s.dt_s * std::max(1.0, std::round(1e-3 / s.dt_s));  // ~1 ms, a multiple of dt_s
    s.integrator = r.choice("integrator") == "euler" ? Integrator::kEuler : Integrator::kRk4;
    s.divergence_bound_rad = r.real("divergence_bound_rad");
    s.computation_delay_samples = static_cast<int>(r.integer("computation_delay_samples"));
    check_multiple(r, "control_period_s", s.control_period_s, s.dt_s);
    check_multiple(r, "log_period_s", s.log_period_s, s.dt_s);
    if (sc.duration_s < s.dt_s)
      top.fail("duration_s", "expected at least dt_s = " + num(s.dt_s) + " (got " + num(sc.duration_s) + ")");
    if (sc.duration_s / s.dt_s > 2e9)
      r.fail("dt_s", "expected at most 2e9 steps in duration_s (got " + num(sc.duration_s / s.dt_s) + ")");
    if (sc.duration_s / s.log_period_s > 5e7)
      r.fail("log_period_s", "expected at most 5e7 logged samples (got " + num(sc.duration_s / s.log_period_s) + ")");
  } else {
    if (sc.duration_s < sc.simulation.dt_s)
      top.fail("duration_s",
               "expected at least dt_s = " + num(sc.simulation.dt_s) + " (got " + num(sc.duration_s) + ")");
    if (sc.duration_s / sc.simulation.dt_s > 2e9)
      top.fail("duration_s",
               "expected at most 2e9 steps of dt_s (got " + num(sc.duration_s / sc.simulation.dt_s) + ")");
  }

  read_realism(root, file, files, sc);

  // [metrics]
  if (const toml::table* mt = sub_table(root, "metrics", file)) {
    const Reader r(*mt, schema::section("metrics"), "metrics", file);
    sc.metrics.settling_band = r.real("settling_band");
    sc.metrics.convergence_threshold_rad = r.real("convergence_threshold_rad");
    sc.metrics.transient_s = r.real("transient_s");
  }

  // [[controller]]
  const toml::array* ctrls = array_of_tables(root, "controller", file);
  if (ctrls == nullptr || ctrls->empty())
    fail_at(root.get("controller") != nullptr ? root.get("controller") : &root, file, "controller",
            "expected at least one [[controller]] table");
  std::set<std::string> names;
  for (std::size_t i = 0; i < ctrls->size(); ++i) {
    const toml::table& t = *ctrls->get(i)->as_table();
    ControllerSpec c = read_controller(t, i, sc.nominal, file);
    if (!names.insert(c.name).second) {
      const toml::node* n = t.get("name");
      fail_at(n != nullptr ? n : &t, file, "controller." + c.name + ".name",
              "duplicate controller name \"" + c.name + "\" (give each [[controller]] a unique name)");
    }
    sc.controllers.push_back(std::move(c));
  }
  return sc;
}

// ---- --set overrides -------------------------------------------------------

std::string toml_quote(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

[[noreturn]] void bad_set(const std::string& arg, const std::string& msg) {
  throw ScenarioError("--set " + arg, 0, 0, "", msg);
}

void check_key(const std::string& arg, const Section& s, const std::string& key) {
  if (schema::find(s, key) != nullptr) return;
  for (const std::string& sub : s.subtables)
    if (sub == key) return;
  std::vector<std::string> known;
  for (const Param& p : s.params) known.push_back(p.key);
  const std::string hint = schema::suggest(key, known);
  bad_set(arg, "unknown key \"" + key + "\" in " + (s.path.empty() ? std::string("the top level") : s.title) +
                   (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
}

toml::table& ensure_table(toml::table& parent, const std::string& key, const std::string& arg) {
  toml::node* n = parent.get(key);
  if (n == nullptr) {
    parent.insert(key, toml::table{});
    n = parent.get(key);
    t_set_nodes[n] = arg;
  }
  if (!n->is_table()) bad_set(arg, "\"" + key + "\" is not a table in the scenario");
  return *n->as_table();
}

void apply_override(toml::table& root, const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) bad_set(arg, "expected KEY=VALUE");
  const std::string key = arg.substr(0, eq);
  const std::string value_text = arg.substr(eq + 1);
  // The value as TOML (number, bool, quoted string), else as a bare string.
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value_text, "--set " + arg);
  } catch (const toml::parse_error&) {
    try {
      parsed = toml::parse("v = " + toml_quote(value_text), "--set " + arg);
    } catch (const toml::parse_error& e) {
      bad_set(arg, "cannot read the value: " + std::string(e.description()));
    }
  }
  const std::vector<std::string> seg = split(key, '.');
  for (const std::string& sgm : seg)
    if (sgm.empty()) bad_set(arg, "empty component in key \"" + key + "\"");
  toml::table* target = &root;
  const Section* sec = nullptr;
  std::string leaf;
  if (seg[0] == "controller" || seg[0] == "disturbance") {
    if (seg.size() != 3) bad_set(arg, "expected " + seg[0] + (seg[0] == "controller" ? ".NAME.KEY" : ".INDEX.KEY"));
    toml::node* an = root.get(seg[0]);
    toml::array* arr = an != nullptr ? an->as_array() : nullptr;
    if (arr == nullptr) bad_set(arg, "the scenario has no [[" + seg[0] + "]]");
    toml::table* found = nullptr;
    std::string have;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      toml::table* t = arr->get(i)->as_table();
      if (t == nullptr) continue;
      const std::string type =
          t->get("type") && t->get("type")->is_string() ? *t->get("type")->value<std::string>() : "";
      const std::string name =
          t->get("name") && t->get("name")->is_string() ? *t->get("name")->value<std::string>() : type;
      const std::string id = seg[0] == "controller" ? name : std::to_string(i);
      have += (have.empty() ? "" : ", ") + id;
      if (id == seg[1] && found == nullptr) found = t;
    }
    if (found == nullptr) bad_set(arg, "no " + seg[0] + " \"" + seg[1] + "\" in the scenario (have: " + have + ")");
    const std::string type =
        found->get("type") && found->get("type")->is_string() ? *found->get("type")->value<std::string>() : "";
    bool known_type = false;
    for (const auto& ty : schema::types_of(seg[0])) known_type = known_type || ty == type;
    if (known_type) sec = &schema::section(seg[0] + "." + type);
    target = found;
    leaf = seg[2];
  } else if (seg.size() == 1) {
    sec = &schema::section("");
    leaf = seg[0];
  } else {
    std::string path = seg[0];
    for (std::size_t i = 1; i + 1 < seg.size(); ++i) path += "." + seg[i];
    if (path == "reference") {
      const toml::node* rt = root.get("reference");
      std::string type = "step";
      if (rt && rt->is_table() && rt->as_table()->get("type") && rt->as_table()->get("type")->is_string())
        type = *rt->as_table()->get("type")->value<std::string>();
      bool known_type = false;
      for (const auto& ty : schema::types_of("reference")) known_type = known_type || ty == type;
      if (known_type) sec = &schema::section("reference." + type);
    } else {
      for (const Section& s : schema::sections())
        if (s.path == path) sec = &s;
      if (sec == nullptr) {
        std::vector<std::string> paths;
        for (const Section& s : schema::sections())
          if (!s.path.empty() && s.path.find('.') == std::string::npos) paths.push_back(s.path);
        paths.push_back("reference");
        paths.push_back("controller");
        paths.push_back("disturbance");
        const std::string hint = schema::suggest(seg[0], paths);
        bad_set(arg, "unknown section \"" + path + "\"" + (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
      }
    }
    for (std::size_t i = 0; i + 1 < seg.size(); ++i) target = &ensure_table(*target, seg[i], arg);
    leaf = seg.back();
  }
  if (sec != nullptr && !(leaf == "type")) check_key(arg, *sec, leaf);
  if (const toml::node* old = target->get(leaf)) t_set_nodes.erase(old);
  target->insert_or_assign(leaf, *parsed.get("v"));
  // Record the new node and everything inside it (an inline table or array).
  const auto record = [&arg](const toml::node& n, const auto& self) -> void {
    t_set_nodes[&n] = arg;
    if (const toml::table* t = n.as_table())
      for (auto&& [k, child] : *t) self(child, self);
    if (const toml::array* a = n.as_array())
      for (const toml::node& child : *a) self(child, self);
  };
  record(*target->get(leaf), record);
}

}  // namespace

Scenario load_scenario_string(std::string_view text, const std::string& source,
                              const std::vector<std::string>& overrides, FileAccess files) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(source, static_cast<int>(b.line), static_cast<int>(b.column), "",
                        "malformed TOML: " + std::string(e.description()));
  }
  struct ClearSetNodes {
    ClearSetNodes() { t_set_nodes.clear(); }
    ~ClearSetNodes() { t_set_nodes.clear(); }
  } clear_set_nodes;
  for (const std::string& o : overrides) apply_override(root, o);
  return build(root, source, files);
}

std::string scenario_toml(std::string_view text, const std::string& source,
                          const std::vector<std::string>& overrides, FileAccess files) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(source, static_cast<int>(b.line), static_cast<int>(b.column), "",
                        "malformed TOML: " + std::string(e.description()));
  }
  struct ClearSetNodes {
    ClearSetNodes() { t_set_nodes.clear(); }
    ~ClearSetNodes() { t_set_nodes.clear(); }
  } clear_set_nodes;
  for (const std::string& o : overrides) apply_override(root, o);
  (void)build(root, source, files);  // the same validation as a load: only a valid scenario is written out
  std::ostringstream os;
  os << toml::toml_formatter(root);
  return os.str() + "\n";
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  // Only a regular file: a directory would read as an empty document, and a
  // device or FIFO (/dev/zero, /dev/stdin) would never end.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st))
    throw ScenarioError(path, 0, 0, "", "is a directory, expected a scenario file (TOML)");
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw ScenarioError(path, 0, 0, "", "is not a regular file, expected a scenario file (TOML)");
  if (std::filesystem::exists(st) && std::filesystem::file_size(path, ec) > (std::uintmax_t{16} << 20))
    throw ScenarioError(path, 0, 0, "", "is larger than 16 MiB, expected a scenario file (TOML)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, 0, "", "cannot open the file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, 0, "", "cannot read the file");
  return load_scenario_string(ss.str(), path, overrides);
}

}  // namespace eostab
