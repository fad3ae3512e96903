// Scenario loading: TOML -> validated Scenario, against the key table of
// eostab/io/schema.hpp. Every error names file, line, column, key and what was
// expected, and is thrown as ScenarioError before anything is run or written.
#include "eostab/sim/scenario.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/replay.hpp"
#include "eostab/io/text.hpp"

#include "scenario_internal.hpp"

namespace eostab {

ProvenanceInput provenance_input(const Scenario& sc) { return {sc.name, sc.source, sc.hash, sc.overrides}; }

nlohmann::json provenance(std::string_view format, int format_version, const Scenario* sc) {
  return provenance(format, format_version, sc != nullptr ? provenance_input(*sc) : ProvenanceInput{});
}

std::int64_t step_count(const Scenario& sc) noexcept {
  return static_cast<std::int64_t>(std::llround(sc.duration_s / sc.simulation.dt_s));
}

namespace detail {

using io::number_text;

namespace {

/// The derived model must be usable: a and b finite, b a normal number (the
/// laws divide by it), 1/J and 1/R finite. Located at the key that makes it
/// unusable (a --set first, else a key of the file).
void check_model(const Reader& r, const MotorConstants& m, const std::string& what) {
  const double a = m.a_per_s();
  const double b = m.b_rad_s2_per_V();
  const bool ok = std::isfinite(a) && std::isfinite(b) && std::fabs(b) >= DBL_MIN &&
                  std::isfinite(1.0 / m.inertia_kg_m2) && (m.direct || std::isfinite(1.0 / m.resistance_ohm));
  if (ok) return;
  if (m.direct) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "gives %s a = %g 1/s and b = %g rad/s^2/V with J = %g kg m^2, which is not a usable model (expected "
                  "finite numbers, b not 0 nor subnormal, J finite and nonzero)",
                  what.c_str(), a, b, m.inertia_kg_m2);
    r.fail(r.blame({"a_per_s", "b_rad_s2_per_V", "inertia_kg_m2"}), buf);
  }
  const std::string key =
      r.blame({"inertia_kg_m2", "resistance_ohm", "torque_constant_Nm_per_A", "amplifier_gain", "back_emf_V_s_per_rad"});
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "gives %s a = -Km Ce/(J R) = %g 1/s and b = Ku Km/(J R) = %g rad/s^2/V, which is not a usable "
                "model (expected finite numbers, b not 0 nor subnormal; J = %g, R = %g, Km = %g, Ce = %g, Ku = %g)",
                what.c_str(), a, b, m.inertia_kg_m2, m.resistance_ohm, m.torque_constant_Nm_per_A,
                m.back_emf_V_s_per_rad, m.amplifier_gain);
  r.fail(key, buf);
}



/// [plant] (defaults = the key table's constants) or [plant.actual] (defaults
/// = the nominal plant). The model is either the physical constants or a and b
/// given directly; the two forms are never mixed in one plant.
MotorConstants read_motor(const Reader& r, const MotorConstants& defaults, bool actual) {
  MotorConstants m = defaults;
  const auto get = [&](const char* key, double& field) {
    if (r.has(key)) field = r.real(key);
  };
  static const char* const kElectrical[] = {"resistance_ohm", "torque_constant_Nm_per_A", "back_emf_V_s_per_rad",
                                            "amplifier_gain"};
  const bool has_a = r.has("a_per_s");
  const bool has_b = r.has("b_rad_s2_per_V");
  if (has_a || has_b) {
    const char* given = has_a ? "a_per_s" : "b_rad_s2_per_V";
    for (const char* k : kElectrical)
      if (r.has(k))
        r.fail(k, std::string("give the model either as a_per_s and b_rad_s2_per_V or as the physical constants, "
                              "not both (") +
                      given + " is given at " + place_of(r.table().get(given), r.file()) + ")");
    if (!actual && !(has_a && has_b))
      r.fail(given, std::string("a model given directly needs both a_per_s and b_rad_s2_per_V (") +
                        (has_a ? "b_rad_s2_per_V" : "a_per_s") + " is missing)");
    m.direct_a_per_s = has_a ? r.real("a_per_s") : defaults.a_per_s();
    m.direct_b_rad_s2_per_V = has_b ? r.real("b_rad_s2_per_V") : defaults.b_rad_s2_per_V();
    if (has_b && m.direct_b_rad_s2_per_V == 0.0)
      r.fail("b_rad_s2_per_V", "expected a nonzero number: the command must act on the axis (got 0)");
    if (!defaults.direct && !actual) {
      // [plant] with a, b: J is known only if given (it then converts torques).
      m.inertia_known = r.has("inertia_kg_m2");
      m.inertia_kg_m2 = m.inertia_known ? r.real("inertia_kg_m2") : 1.0;
    } else {
      get("inertia_kg_m2", m.inertia_kg_m2);
      if (r.has("inertia_kg_m2")) m.inertia_known = true;
    }
    m.direct = true;
  } else if (defaults.direct) {
    for (const char* k : kElectrical)
      if (r.has(k))
        r.fail(k,
               "the [plant] model is given as a_per_s and b_rad_s2_per_V: give [plant.actual] the same way, not as "
               "physical constants");
    if (r.has("inertia_kg_m2")) {
      m.inertia_kg_m2 = r.real("inertia_kg_m2");
      m.inertia_known = true;
    }
  } else {
    get("resistance_ohm", m.resistance_ohm);
    get("torque_constant_Nm_per_A", m.torque_constant_Nm_per_A);
    get("back_emf_V_s_per_rad", m.back_emf_V_s_per_rad);
    get("amplifier_gain", m.amplifier_gain);
    get("inertia_kg_m2", m.inertia_kg_m2);
  }
  get("input_delay_s", m.input_delay_s);
  return m;
}

/// The message for a torque-valued key when the plant has no inertia.
std::string needs_inertia(const std::string& what) {
  return what +
         " needs the inertia to become an acceleration, and the plant is given as a_per_s and b_rad_s2_per_V "
         "without inertia_kg_m2: give [plant] inertia_kg_m2";
}


/// Reads the keys of a core Params struct from a table (a core visitor over
/// describe(), eostab/core/param.hpp): each key the table gives, checked
/// against its row of the key table; the others keep the member's initialiser.
struct TomlKeys {
  const Reader& r;
  template <class U>
  void number(U& member, const char*, const core::Key& k) {
    if (r.has(k.key)) member = static_cast<U>(r.real(k.key));
  }
  void odd(int& member, const char*, const core::Key& k) {
    if (r.has(k.key)) member = r.odd(k.key);
  }
  void flag(bool& member, const char*, const core::Key& k) {
    if (r.has(k.key)) member = r.boolean(k.key);
  }
  template <class E, unsigned N>
  void choice(E& member, const char*, const core::Key& k, const core::Choice<E> (&choices)[N]) {
    if (!r.has(k.key)) return;
    const std::string name = r.choice(k.key);  // one of the names (checked against the table)
    for (const core::Choice<E>& c : choices)
      if (name == c.name) member = c.value;
  }
  void group(const char*) {}
  void end_group() {}
};

/// A path in a scenario, relative to the scenario file's folder.
std::filesystem::path resolve_relative(const std::string& rel, const std::string& file) {
  std::filesystem::path path(rel);
  if (path.is_relative() && file != "<string>") path = std::filesystem::path(file).parent_path() / path;
  return path;
}

ControllerSpec read_controller(const toml::table& t, std::size_t index, const MotorConstants& nominal, FileAccess files,
                               const std::string& file, const GimbalSpec& gimbal) {
  const std::string type = type_of(t, "controller", "controller." + std::to_string(index), file, nullptr);
  const toml::node* name_node = t.get("name");
  std::string name = type;
  if (name_node != nullptr && name_node->is_string()) name = *name_node->value<std::string>();
  // A name that is no valid name is not used in key paths (it may hold a NUL).
  const Reader r(t, schema::section("controller." + type),
                 "controller." + (name_problem(name).empty() ? name : std::to_string(index)), file);
  if (r.has("name")) {
    name = r.str("name");
    // The name is a file name (NAME.csv) and a --set path component (controller.NAME.KEY).
    if (const std::string why = name_problem(name); !why.empty()) r.fail("name", why + " (got " + quoted_text(name) + ")");
  }
  ControllerSpec c;
  c.name = name;
  c.type = type;
  core::ControllerParams<double>& p = c.params;
  p.model = nominal.model();
  p.output_limit_V = r.real("output_limit_V");
  if (type == "replay") {
    // Open loop: the command comes from a file; the core's parameters stay at
    // their (valid) defaults and are not used.
    const std::string rel = r.str("file");
    if (rel.empty()) r.fail("file", "expected the path of a command CSV (got \"\")");
    if (files == FileAccess::kDeny)
      r.fail("file", "this scenario may not open files (the page server never reads a path sent to it); run it "
                     "with `eostab run` (got \"" + rel + "\")");
    const std::filesystem::path path = resolve_relative(rel, file);
    try {
      c.replay = std::make_shared<const CommandProfile>(
          read_command_profile(path.string(), r.has("time_column") ? r.str("time_column") : "t_s",
                               r.has("command_column") ? r.str("command_column") : "u_V"));
    } catch (const InputError& e) {
      r.fail("file", std::string("the command file: ") + e.what());
    }
    p.kind = core::ControllerKind::kReplay;
    p.use_observer = false;
    if (gimbal.two_axis)
      r.fail("type", "a replay controller plays one command file, and a two-axis gimbal ([gimbal] axes = [\"yaw\", "
                     "\"pitch\"]) needs one per axis: not supported yet (docs/two-axis.md)");
    c.yaw_params = p;
    return c;
  }
  const core::LawInfo& law = *core::find_law(type.c_str());  // type_of() checked it against the registry
  p.kind = law.kind;
  TomlKeys keys{r};
  core::describe(keys, p, law.kind);
  p.use_observer = law.observer && p.use_observer;  // the laws without the NDOB key run without it
  // Each key's own range was checked as it was read; what is left are the
  // constraints between keys, located at the key that was changed.
  const core::ParamCheck err = core::check(p);
  if (!err.ok()) {
    const std::string key = err.key;
    const std::string pq = std::to_string(p.nftsmc.p) + "/" + std::to_string(p.nftsmc.q);
    if (err.error == core::ParamError::kConstraint && key == "p")
      r.fail(r.blame({"p", "q"}), std::string(err.what) + " (got p/q = " + pq + ")");
    if (err.error == core::ParamError::kConstraint && key == "g")
      r.fail(r.blame({"g", "h", "p", "q"}), std::string(err.what) + " (got g/h = " + std::to_string(p.nftsmc.g) + "/" +
                                                 std::to_string(p.nftsmc.h) + " <= p/q = " + pq + ")");
    r.fail(key, key + " " + err.what);
  }
  // [controller.yaw], [controller.pitch]: the same law on each axis of a
  // two-axis gimbal, with the keys given there replacing the entry's own.
  c.yaw_params = p;
  c.yaw_params.model = gimbal.yaw.nominal.model();
  for (const char* axis : {"yaw", "pitch"}) {
    const toml::table* at = sub_table(t, axis, file);
    if (at == nullptr) continue;
    const std::string path = r.key_path(axis);
    if (!gimbal.two_axis)
      fail_at(at, file, path,
              "per-axis gains need a two-axis gimbal ([gimbal] axes = [\"yaw\", \"pitch\"]); give the keys in the "
              "[[controller]] entry itself");
    const Reader ra(*at, schema::section("controller." + type), path, file);
    for (const char* k : {"type", "name"})
      if (ra.has(k)) ra.fail(k, "the law and name are the entry's; an axis table holds only gains");
    core::ControllerParams<double>& q = std::string(axis) == "yaw" ? c.yaw_params : p;
    TomlKeys axis_keys{ra};
    core::describe(axis_keys, q, law.kind);
    q.use_observer = law.observer && q.use_observer;
    if (ra.has("output_limit_V")) q.output_limit_V = ra.real("output_limit_V");
    const core::ParamCheck axis_err = core::check(q);
    if (!axis_err.ok()) ra.fail(ra.blame({axis_err.key}), std::string(axis_err.key) + " " + axis_err.what);
  }
  return c;
}

Disturbance read_disturbance(const toml::table& t, std::size_t index, const std::string& file, bool inertia_known,
                             const std::string& at = "") {
  const std::string prefix = at + "disturbance." + std::to_string(index);
  const std::string type = type_of(t, "disturbance", prefix, file, nullptr);
  const Reader r(t, schema::section("disturbance." + type), prefix, file);
  if (!inertia_known && (type == "torque-sine" || type == "torque-constant"))
    r.fail("type", needs_inertia("a torque disturbance (\"" + type + "\")") +
                       ", or use the acceleration types \"sine\" and \"constant\"");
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


void check_multiple(const Reader& r, const std::string& key, double period, double dt) {
  const double ratio = period / dt;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 * std::max(1.0, ratio) || std::round(ratio) < 1.0)
    r.fail(key, "expected a whole multiple of dt_s = " + number_text(dt) + " (got " + number_text(period) + ")");
}

/// One controller's trace must fit the memory limit: at most kMaxTraceSamples
/// logged samples (duration_s / log_period_s), blamed on log_period_s when the
/// file sets it, else on duration_s.
void check_samples(const Reader& top, const Reader* sim, const Scenario& sc) {
  const double samples = sc.duration_s / sc.simulation.log_period_s;
  if (samples <= static_cast<double>(io::kMaxTraceSamples)) return;
  const double bytes = samples * static_cast<double>(io::kTraceSampleBytes);
  const std::string msg =
      "the run logs " + number_text(samples) + " samples per controller (duration_s / simulation.log_period_s = " +
      number_text(sc.duration_s) + " / " + number_text(sc.simulation.log_period_s) + "), " +
      io::byte_text(bytes < 1.8e19 ? static_cast<std::uint64_t>(bytes) : UINT64_MAX) +
      " of trace memory; expected at most " + io::count_text(io::kMaxTraceSamples) + " samples (" +
      io::byte_text(io::kMaxTraceSamples * io::kTraceSampleBytes) +
      "): shorten duration_s or raise simulation.log_period_s";
  if (sim != nullptr && !top.from_set("duration_s")) sim->fail("log_period_s", msg);
  top.fail("duration_s", msg);
}

// [reference] type = "multisine": the tones are built here, once per load.
void read_multisine(const Reader& r, ReferenceSpec& ref) {
  ref.kind = ReferenceKind::kMultisine;
  const double f_lo = r.real("f_lo_hz");
  const double f_hi = r.real("f_hi_hz");
  const auto lines = static_cast<int>(r.integer("lines"));
  const double period = r.real("period_s");
  if (f_hi < f_lo) r.fail("f_hi_hz", "expected >= f_lo_hz = " + number_text(f_lo) + " (got " + number_text(f_hi) + ")");
  if (f_lo * period < 1.0 - 1e-9)
    r.fail("f_lo_hz", "expected at least 1/period_s = " + number_text(1.0 / period) + " Hz, the lowest line of the grid (got " +
                          number_text(f_lo) + ")");
  // The phase optimisation costs lines x max(1024, 8 f_hi period) samples per
  // iteration (signal::schroeder_multisine); bounded before any work.
  const double samples = std::max(1024.0, 8.0 * std::round(f_hi * period));
  if (static_cast<double>(lines) * samples > 2e6)
    r.fail("period_s", "expected lines x max(1024, 8 f_hi_hz period_s) <= 2e6 (the crest-factor optimisation's budget; got " +
                           number_text(static_cast<double>(lines) * samples) + "): fewer lines, a lower f_hi_hz or a shorter period_s");
  if (r.has("rms_rad") && r.has("amplitude_rad")) r.fail("amplitude_rad", "give rms_rad or amplitude_rad, not both");
  const bool by_peak = r.has("amplitude_rad");
  const double level = by_peak ? r.real("amplitude_rad") : r.real("rms_rad");
  ref.multisine = signal::schroeder_multisine(f_lo, f_hi, lines, period, by_peak || level <= 0.0 ? 1.0 : level);
  if (level <= 0.0) {
    for (signal::Tone& t : ref.multisine.tones) t.amplitude = 0.0;  // rms_rad = 0: a zero reference
  } else if (by_peak) {
    // Scale to the peak sampled over one period on the optimiser's grid.
    const auto n = static_cast<int>(samples);
    double peak = 0.0;
    for (int i = 0; i < n; ++i)
      peak = std::max(peak, std::fabs(ref.multisine.at(period * static_cast<double>(i) / n).value));
    for (signal::Tone& t : ref.multisine.tones) t.amplitude *= level / peak;
  }
  ref.amplitude_rad = by_peak ? level : 0.0;
}

}  // namespace

// A reference above the control Nyquist rate would alias in the controller.
void check_reference_band(const toml::table& holder, const std::string& at, const std::string& file,
                          const ReferenceSpec& ref, double control_period_s) {
  const double nyquist = 0.5 / control_period_s;
  const toml::table* rt = sub_table(holder, "reference", file);
  if (rt == nullptr) return;
  const auto check = [&](const char* key, double f) {
    if (!(f < nyquist)) {
      const toml::node* n = rt->get(key);
      fail_at(n != nullptr ? n : rt, file, at + "reference." + key,
              "expected below the control Nyquist rate 1/(2 control_period_s) = " + number_text(nyquist) + " Hz (got " +
                  number_text(f) + ")");
    }
  };
  if (ref.kind == ReferenceKind::kChirp) {
    check("f0_hz", ref.chirp.f0_hz);
    check("f1_hz", ref.chirp.f1_hz);
  } else if (ref.kind == ReferenceKind::kMultisine) {
    check("f_hi_hz", ref.multisine.tones.empty() ? 0.0 : ref.multisine.tones.back().frequency_hz);
  }
}

// [sensors], [actuator] of one axis: all off unless set (docs/sweeps.md).
void read_axis_realism(const toml::table& holder, const std::string& at, const std::string& file, AxisSpec& axis) {
  if (const toml::table* t = sub_table(holder, "sensors", file)) {
    const Reader r(*t, schema::section("sensors"), at + "sensors", file);
    SensorSpec& s = axis.sensors;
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
  if (const toml::table* t = sub_table(holder, "actuator", file)) {
    const Reader r(*t, schema::section("actuator"), at + "actuator", file);
    axis.actuator.saturation_V = r.real("saturation_V");
    axis.actuator.pwm_bits = static_cast<int>(r.integer("pwm_bits"));
    if (axis.actuator.pwm_bits > 0 && !(axis.actuator.saturation_V > 0))
      r.fail("pwm_bits", "needs saturation_V > 0 (the PWM range is ±saturation_V)");
  }
}

/// One axis: its plant keys in `plant_table` (the [plant] table, or an
/// [axis.NAME] table) read against the schema section `plant_section`, with
/// key paths under `plant_path`; its companions ([plant.actual] or
/// [axis.NAME.actual], friction, reference, disturbance, sensors, actuator) in
/// `holder` under the key-path prefix `at` ("" or "axis.NAME.").
AxisSpec read_axis(const toml::table* plant_table, const std::string& plant_section, const std::string& plant_path,
                   const toml::table& holder, const std::string& at, const std::string& file) {
  AxisSpec a;
  // [plant] and [plant.actual]
  if (plant_table != nullptr) {
    const toml::table* pt = plant_table;
    const Reader r(*pt, schema::section(plant_section), plant_path, file);
    if (r.has("from"))  // resolved by import_plant_file before the build; only --set can bring it back
      r.fail("from", "the plant file cannot be changed by --set after loading; edit the scenario");
    a.nominal = read_motor(r, MotorConstants{}, false);
    check_model(r, a.nominal, "the nominal model");
    a.initial_angle_rad = r.real("initial_angle_rad");
    a.initial_rate_rad_s = r.real("initial_rate_rad_s");
    a.actual = a.nominal;
    if (const toml::table* act = sub_table(*pt, "actual", file)) {
      const Reader ra(*act, schema::section("plant.actual"), plant_path + ".actual", file);
      a.actual = read_motor(ra, a.nominal, true);
      check_model(ra, a.actual, "the actual plant");
    }
  } else {
    a.actual = a.nominal;
  }

  // [friction]
  if (const toml::table* ft = sub_table(holder, "friction", file)) {
    const Reader r(*ft, schema::section("friction"), at + "friction", file);
    const std::string model = r.choice("model");
    FrictionParams& f = a.friction;
    f.model = model == "coulomb-viscous" ? FrictionModel::kCoulombViscous
              : model == "stribeck"      ? FrictionModel::kStribeck
              : model == "lugre"         ? FrictionModel::kLuGre
                                         : FrictionModel::kNone;
    // Torque levels, or accelerations (Tc/J, Ts/J) converted with the true plant's J.
    const bool j_known = a.actual.inertia_known;
    for (const char* k : {"coulomb_Nm", "static_Nm", "viscous_Nm_s_per_rad"})
      if (!j_known && r.has(k))
        r.fail(k, needs_inertia("a friction torque") + ", or give the level as an acceleration (coulomb_rad_s2, "
                                                       "static_rad_s2; viscous friction is part of a_per_s)");
    if (!j_known && f.model == FrictionModel::kLuGre)
      r.fail("model", needs_inertia("the LuGre model (its bristle constants are torques)"));
    const auto level = [&](const char* torque_key, const char* accel_key) {
      if (!r.has(accel_key)) return r.real(torque_key);
      if (r.has(torque_key))
        r.fail(accel_key, std::string("give ") + torque_key + " or " + accel_key + ", not both");
      return r.real(accel_key) * a.actual.inertia_kg_m2;
    };
    f.coulomb_Nm = level("coulomb_Nm", "coulomb_rad_s2");
    f.static_Nm = level("static_Nm", "static_rad_s2");
    f.stribeck_velocity_rad_s = r.real("stribeck_velocity_rad_s");
    f.viscous_Nm_s_per_rad = r.real("viscous_Nm_s_per_rad");
    f.smoothing_rad_s = r.real("smoothing_rad_s");
    f.lugre_stiffness_Nm_per_rad = r.real("lugre_stiffness_Nm_per_rad");
    f.lugre_damping_Nm_s_per_rad = r.real("lugre_damping_Nm_s_per_rad");
    if ((f.model == FrictionModel::kStribeck || f.model == FrictionModel::kLuGre) && f.static_Nm < f.coulomb_Nm) {
      if (r.has("static_rad_s2") || r.has("coulomb_rad_s2"))
        r.fail(r.has("static_rad_s2") ? "static_rad_s2" : "static_Nm",
               "expected a static level >= the Coulomb level (got " + number_text(f.static_Nm / a.actual.inertia_kg_m2) +
                   " < " + number_text(f.coulomb_Nm / a.actual.inertia_kg_m2) + " rad/s²)");
      r.fail("static_Nm", "expected >= coulomb_Nm = " + number_text(f.coulomb_Nm) + " (got " + number_text(f.static_Nm) + ")");
    }
    if (f.model == FrictionModel::kLuGre && !(f.coulomb_Nm > 0.0))
      r.fail("coulomb_Nm", "expected > 0 for the LuGre model (got " + number_text(f.coulomb_Nm) + ")");
  }

  // [reference]
  if (const toml::table* rt = sub_table(holder, "reference", file)) {
    const std::string type = type_of(*rt, "reference", at + "reference", file, "step");
    const Reader r(*rt, schema::section("reference." + type), at + "reference", file);
    ReferenceSpec& ref = a.reference;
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
    } else if (type == "square") {
      ref.kind = ReferenceKind::kSquare;
      ref.amplitude_rad = r.real("amplitude_rad");
      ref.hold_s = r.real("hold_s");
    } else if (type == "ramp") {
      ref.kind = ReferenceKind::kRamp;
      ref.slope_rad_s = r.real("slope_rad_s");
    } else if (type == "chirp") {
      ref.kind = ReferenceKind::kChirp;
      ref.amplitude_rad = r.real("amplitude_rad");
      ref.chirp.amplitude = ref.amplitude_rad;
      ref.chirp.f0_hz = r.real("f0_hz");
      ref.chirp.f1_hz = r.real("f1_hz");
      ref.chirp.duration_s = r.real("sweep_duration_s");
      ref.chirp.sweep = r.choice("sweep") == "linear" ? signal::ChirpSweep::kLinear : signal::ChirpSweep::kLogarithmic;
    } else {
      read_multisine(r, ref);
    }
  }

  // [[disturbance]]
  if (const toml::array* arr = array_of_tables(holder, "disturbance", file)) {
    for (std::size_t i = 0; i < arr->size(); ++i)
      a.disturbances.push_back(read_disturbance(*arr->get(i)->as_table(), i, file, a.actual.inertia_known, at));
  }
  read_axis_realism(holder, at, file, a);

  return a;
}

Scenario build(const toml::table& root, const std::string& file, FileAccess files) {
  Scenario sc;
  sc.source = file;
  const Reader top(root, schema::section(""), "", file);
  sc.name = top.str("name");
  // The name is a folder name in `eostab paper` and the figures' titles.
  if (const std::string why = name_problem(sc.name, true); !why.empty())
    top.fail("name", why + " (got " + quoted_text(sc.name) + ")");
  sc.description = top.has("description") ? top.str("description") : "";
  sc.duration_s = top.real("duration_s");
  sc.seed = static_cast<std::uint64_t>(top.integer("seed"));

  {
    AxisSpec a = read_axis(sub_table(root, "plant", file), "plant", "plant", root, "", file);
    sc.nominal = a.nominal;
    sc.actual = a.actual;
    sc.initial_angle_rad = a.initial_angle_rad;
    sc.initial_rate_rad_s = a.initial_rate_rad_s;
    sc.friction = a.friction;
    sc.disturbances = std::move(a.disturbances);
    sc.reference = std::move(a.reference);
    sc.sensors = a.sensors;
    sc.actuator = a.actuator;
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
    s.measured_log = r.boolean("measured_log");
    check_multiple(r, "control_period_s", s.control_period_s, s.dt_s);
    check_multiple(r, "log_period_s", s.log_period_s, s.dt_s);
    if (sc.duration_s < s.dt_s)
      top.fail("duration_s", "expected at least dt_s = " + number_text(s.dt_s) + " (got " + number_text(sc.duration_s) + ")");
    if (sc.duration_s / s.dt_s > 2e9)
      r.fail("dt_s", "expected at most 2e9 steps in duration_s (got " + number_text(sc.duration_s / s.dt_s) + ")");
    check_samples(top, r.has("log_period_s") ? &r : nullptr, sc);
  } else {
    if (sc.duration_s < sc.simulation.dt_s)
      top.fail("duration_s",
               "expected at least dt_s = " + number_text(sc.simulation.dt_s) + " (got " + number_text(sc.duration_s) + ")");
    if (sc.duration_s / sc.simulation.dt_s > 2e9)
      top.fail("duration_s",
               "expected at most 2e9 steps of dt_s (got " + number_text(sc.duration_s / sc.simulation.dt_s) + ")");
    check_samples(top, nullptr, sc);
  }

  read_base_motion(root, file, files, sc);
  check_reference_band(root, "", file, sc.reference, sc.simulation.control_period_s);
  read_gimbal(root, file, files, sc);  // [gimbal], [axis.yaw], [axis.pitch] (gimbal_reader.cpp)

  // [metrics]
  if (const toml::table* mt = sub_table(root, "metrics", file)) {
    const Reader r(*mt, schema::section("metrics"), "metrics", file);
    sc.metrics.settling_band = r.real("settling_band");
    sc.metrics.convergence_threshold_rad = r.real("convergence_threshold_rad");
    sc.metrics.transient_s = r.real("transient_s");
    sc.metrics.los_window_s = r.real("los_window_s");
    if (sc.metrics.los_window_s > sc.duration_s)
      r.fail("los_window_s", "expected at most duration_s = " + number_text(sc.duration_s) + " (got " +
                                 number_text(sc.metrics.los_window_s) + ")");
    if (r.has("hf_cutoff_hz")) {
      sc.metrics.hf_cutoff_hz = r.real("hf_cutoff_hz");
      const double nyquist = 0.5 / sc.simulation.control_period_s;
      if (!(sc.metrics.hf_cutoff_hz < nyquist))
        r.fail("hf_cutoff_hz", "expected below the control Nyquist rate 1/(2 control_period_s) = " + number_text(nyquist) +
                                   " Hz (got " + number_text(sc.metrics.hf_cutoff_hz) + ")");
    }
  }
  // The default cut-off, 100 Hz, or a fifth of the control rate on a loop slower than 500 Hz.
  {
    const toml::table* mt = root["metrics"].as_table();
    if (mt == nullptr || !mt->contains("hf_cutoff_hz"))
      sc.metrics.hf_cutoff_hz = std::min(100.0, 0.2 / sc.simulation.control_period_s);
  }

  // [[controller]]
  const toml::array* ctrls = array_of_tables(root, "controller", file);
  if (ctrls == nullptr || ctrls->empty())
    fail_at(root.get("controller") != nullptr ? root.get("controller") : &root, file, "controller",
            "expected at least one [[controller]] table");
  std::set<std::string> names;
  for (std::size_t i = 0; i < ctrls->size(); ++i) {
    const toml::table& t = *ctrls->get(i)->as_table();
    ControllerSpec c = read_controller(t, i, sc.nominal, files, file, sc.gimbal);
    if (!names.insert(c.name).second) {
      const toml::node* n = t.get("name");
      fail_at(n != nullptr ? n : &t, file, "controller." + c.name + ".name",
              "duplicate controller name \"" + c.name + "\" (give each [[controller]] a unique name)");
    }
    sc.controllers.push_back(std::move(c));
  }
  return sc;
}
/// Parse, apply the overrides and resolve the plant file, in the order that
/// lets --set change the plant file (plant.from first) and override what it
/// brought in (every other --set after the import).
toml::table prepared_root(std::string_view text, const std::string& source, const std::vector<std::string>& overrides,
                          FileAccess files) {
  toml::table root = io::parse_toml(text, source);  // bounded nesting, located parse errors
  const auto is_from = [](const std::string& o) {
    const std::size_t eq = o.find('=');
    std::string key = o.substr(0, eq == std::string::npos ? o.size() : eq);
    return key == "plant.from";
  };
  for (const std::string& o : overrides)
    if (is_from(o)) apply_override(root, o);
  import_plant_file(root, source, files);
  for (const std::string& o : overrides)
    if (!is_from(o)) apply_override(root, o);
  return root;
}

}  // namespace detail

Scenario load_scenario_string(std::string_view text, const std::string& source,
                              const std::vector<std::string>& overrides, FileAccess files) {
  const detail::ClearSideTables clear;
  const toml::table root = detail::prepared_root(text, source, overrides, files);
  Scenario sc = detail::build(root, source, files);
  std::ostringstream os;  // the canonical text scenario_toml() writes, for the provenance hash
  os << toml::toml_formatter(root);
  sc.hash = scenario_hash(os.str() + "\n");
  sc.overrides = overrides;
  return sc;
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  // The one door in: only a regular file within the size limit (a directory
  // would read as an empty document; /dev/zero or a FIFO would never end).
  return load_scenario_string(io::read_input(path, io::kScenarioFile), path, overrides);
}

}  // namespace eostab
