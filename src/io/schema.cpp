#include "eostab/io/schema.hpp"

#include "eostab/core/controller.hpp"
#include "eostab/io/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace eostab::schema {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

Param real(std::string key, std::string unit, double def, std::string desc, double lo = -kInf, bool lo_open = false,
           double hi = kInf, bool hi_open = false) {
  Param p;
  p.key = std::move(key);
  p.type = Type::kReal;
  p.unit = std::move(unit);
  p.description = std::move(desc);
  p.default_value = def;
  p.default_text = fmt_num(def);
  p.min = lo;
  p.min_open = lo_open;
  p.max = hi;
  p.max_open = hi_open;
  return p;
}
Param positive(std::string key, std::string unit, double def, std::string desc) {
  return real(std::move(key), std::move(unit), def, std::move(desc), 0.0, true);
}
Param nonneg(std::string key, std::string unit, double def, std::string desc) {
  return real(std::move(key), std::move(unit), def, std::move(desc), 0.0, false);
}
Param required(Param p) {
  p.required = true;
  p.default_text = "required";
  return p;
}
Param choice(std::string key, std::vector<std::string> choices, std::string def, std::string desc) {
  Param p;
  p.key = std::move(key);
  p.type = Type::kChoice;
  p.description = std::move(desc);
  p.default_text = std::move(def);
  p.choices = std::move(choices);
  return p;
}
Param string(std::string key, std::string def, std::string desc) {
  Param p;
  p.key = std::move(key);
  p.type = Type::kString;
  p.description = std::move(desc);
  p.default_text = std::move(def);
  return p;
}
Param boolean(std::string key, bool def, std::string desc) {
  Param p;
  p.key = std::move(key);
  p.type = Type::kBool;
  p.description = std::move(desc);
  p.default_value = def ? 1.0 : 0.0;
  p.default_text = def ? "true" : "false";
  return p;
}
Param integer(std::string key, std::string unit, double def, std::string desc, double lo, double hi) {
  Param p;
  p.key = std::move(key);
  p.type = Type::kInteger;
  p.unit = std::move(unit);
  p.description = std::move(desc);
  p.default_value = def;
  p.default_text = fmt_num(def);
  p.min = lo;
  p.max = hi;
  return p;
}
/// The row's display fields (what the page shows: "R — armature resistance [ohm]") and,
/// for a key that matters only with one value of a choice of its section, "KEY=V1,V2".
Param shown(Param p, std::string symbol, std::string label, std::string applies_when = "") {
  p.symbol = std::move(symbol);
  p.label = std::move(label);
  p.applies_when = std::move(applies_when);
  return p;
}
/// A key computed from other keys of its section unless the file gives it (`from`:
/// those keys, comma-separated); the page shows its value read-only.
Param derived(Param p, std::string from) {
  p.derived = true;
  p.derived_from = std::move(from);
  return p;
}
Param type_key(const std::string& family, const std::string& value) {
  Param p = choice("type", types_of(family), value, "selects this " + family + " type (required)");
  p.required = true;
  p.default_text = "required";
  return p;
}

std::vector<Param> motor_keys(bool actual) {
  const std::string suffix = actual ? " of the true plant (defaults to the [plant] value)" : "";
  std::vector<Param> v{
      shown(positive("resistance_ohm", "ohm", 7.77, "armature resistance R" + suffix), "R", "armature resistance"),
      shown(positive("torque_constant_Nm_per_A", "N·m/A", 6.0, "motor torque coefficient Km" + suffix), "K_m", "motor torque constant"),
      shown(nonneg("back_emf_V_s_per_rad", "V·s/rad", 1.2, "back-EMF coefficient Ce" + suffix), "C_e", "back-EMF constant"),
      shown(positive("amplifier_gain", "V/V", 11.0, "PWM power amplifier gain Ku" + suffix), "K_u", "amplifier gain"),
      shown(positive("inertia_kg_m2", "kg·m²", 0.6, "load moment of inertia J (the paper's I)" + suffix), "J", "load inertia"),
  };
  // The model of eq. (2) given directly (what `eostab identify` estimates),
  // instead of R, Km, Ce and Ku; the loader checks that the two forms are not mixed.
  v.push_back(derived(shown(real("a_per_s", "1/s", 0.0,
                   "a of eq. (2) given directly, x2' = a x2 + b U + ...; instead of R, Km, Ce, Ku (J optional: it then "
                   "only converts torques)" +
                       suffix), "a", "model pole a"),
                      "resistance_ohm,torque_constant_Nm_per_A,back_emf_V_s_per_rad,inertia_kg_m2"));
  v.push_back(derived(shown(real("b_rad_s2_per_V", "rad/s²/V", 0.0,
                   "b of eq. (2) given directly, nonzero; with a_per_s, instead of R, Km, Ce, Ku" + suffix), "b", "model input gain b"),
                      "resistance_ohm,torque_constant_Nm_per_A,amplifier_gain,inertia_kg_m2"));
  v.push_back(shown(real("input_delay_s", "s", 0.0,
                   "pure input delay: the torque follows the applied command this late (rounded to dt_s; the "
                   "controllers do not model it)" +
                       suffix,
                   0.0, false, 10.0, false), "τ_in", "input delay"));
  v[5].default_text = actual ? "[plant] value" : "from R, Km, Ce, J";
  v[6].default_text = actual ? "[plant] value" : "from R, Km, Ku, J";
  if (actual)
    for (Param& p : v) p.default_text = "[plant] value";
  return v;
}

/// A core key's row of the table (eostab/core/param.hpp): the declaration
/// beside its struct member, and the member's initialiser as its default.
Param from_key(const core::Key& k, const char* member, const std::string& group, Type type) {
  Param p;
  p.key = k.key;
  p.type = type;
  p.unit = k.unit;
  p.description = k.description;
  p.min = k.min_bound == core::Bound::kNone ? -kInf : k.min;
  p.min_open = k.min_bound == core::Bound::kOpen;
  p.max = k.max_bound == core::Bound::kNone ? kInf : k.max;
  p.max_open = k.max_bound == core::Bound::kOpen;
  p.label = k.label;
  p.symbol = k.symbol;
  p.member = member;
  p.group = group;
  p.applies_when = k.applies_when;
  p.log_scale = k.scale == core::Scale::kLog;
  p.tune_low = k.tune_low;
  p.tune_high = k.tune_high;
  p.tuned = k.tuned;
  return p;
}

/// Builds the rows of a controller type from describe() (a core visitor).
struct KeyTable {
  std::vector<Param>& out;
  std::string group_name;

  template <class U>
  void number(U& value, const char* member, const core::Key& k) {
    Param p = from_key(k, member, group_name, Type::kReal);
    p.default_value = static_cast<double>(value);
    p.default_text = fmt_num(p.default_value);
    out.push_back(std::move(p));
  }
  void odd(int& value, const char* member, const core::Key& k) {
    Param p = from_key(k, member, group_name, Type::kOddInteger);
    p.default_value = value;
    p.default_text = std::to_string(value);
    out.push_back(std::move(p));
  }
  void flag(bool& value, const char* member, const core::Key& k) {
    Param p = from_key(k, member, group_name, Type::kBool);
    p.default_value = value ? 1.0 : 0.0;
    p.default_text = value ? "true" : "false";
    out.push_back(std::move(p));
  }
  template <class E, unsigned N>
  void choice(E& value, const char* member, const core::Key& k, const core::Choice<E> (&choices)[N]) {
    Param p = from_key(k, member, group_name, Type::kChoice);
    for (const core::Choice<E>& c : choices) p.choices.emplace_back(c.name);
    const char* name = core::choice_name(choices, value);
    p.default_text = name != nullptr ? name : "";
    out.push_back(std::move(p));
  }
  void group(const char* g) { group_name = g; }
  void end_group() { group_name.clear(); }
};

/// The section of one controller type: `type` and `name`, then every key of
/// its describe() (the replay's own keys for the open-loop type).
Section controller_section(const core::LawInfo& law) {
  Section sec;
  sec.path = std::string("controller.") + law.name;
  sec.title = std::string("[[controller]] type = \"") + law.name + "\"";
  sec.description = law.description;
  sec.params.push_back(type_key("controller", law.name));
  sec.params.push_back(
      string("name", "the type", "name in outputs (CSV file name, metrics key); unique per scenario"));
  core::ControllerParams<double> defaults{};
  defaults.kind = law.kind;
  KeyTable table{sec.params, ""};
  core::describe(table, defaults, law.kind);
  if (law.kind == core::ControllerKind::kReplay) {
    sec.params.push_back(required(string("file", "", "command CSV, relative to the scenario's folder")));
    sec.params.push_back(string("time_column", "t_s", "column of the time [s]"));
    sec.params.push_back(string("command_column", "u_V", "column of the command [V]"));
  }
  // [controller.yaw], [controller.pitch]: a two-axis gimbal's per-axis gains (docs/two-axis.md).
  if (law.kind != core::ControllerKind::kReplay) sec.subtables = {"yaw", "pitch"};
  return sec;
}


template <class... Vs>
std::vector<Param> cat(Vs... vs) {
  std::vector<Param> out;
  (out.insert(out.end(), vs.begin(), vs.end()), ...);
  return out;
}

std::vector<Section> build() {
  std::vector<Section> s;
  s.push_back(
      {"",
       "top level",
       "scenario identity and length",
       {required(string("name", "", "scenario name (used for output folders)")),
        string("description", "\"\"", "free text"), required(shown(positive("duration_s", "s", 20.0, "simulated time"), "T_end", "run length")),
        shown(integer("seed", "", 0,
                "seed of every random input (gyro noise, random base motion); same seed, bit-identical output", 0,
                9007199254740992.0), "", "random seed")},
       {"plant", "friction", "reference", "disturbance", "simulation", "metrics", "controller", "sensors", "actuator",
        "base_motion", "gimbal", "axis"}});
  s.push_back({"plant",
               "[plant]",
               "nominal motor constants (eq. 1-2): what the controller and observer use, and the true plant unless "
               "[plant.actual] says otherwise. Either the five physical constants or a_per_s and b_rad_s2_per_V "
               "(an identified model, docs/identify.md)",
               cat(std::vector<Param>{string("from", "\"\"",
                                             "plant model file written by `eostab identify` (identified.toml), relative "
                                             "to this scenario's folder: its [plant] keys, [friction] and [[disturbance]] "
                                             "are used; [plant] keys given here override its [plant] keys")},
                   motor_keys(false),
                   std::vector<Param>{shown(real("initial_angle_rad", "rad", 0.0, "θ(0)"), "θ_0", "initial angle"),
                                      shown(real("initial_rate_rad_s", "rad/s", 0.0, "θ'(0)"), "ω_0", "initial rate")}),
               {"actual"}});
  {
    Param axes = string("axes", "[\"pitch\"]",
                        "the gimbal's axes, outer to inner, as an array of strings: [\"yaw\", \"pitch\"] (a yaw "
                        "frame about the base's z carrying a pitch frame about its y; the LOS is the pitch frame's x) "
                        "or [\"pitch\"] (today's single axis)");
    s.push_back({"gimbal",
                 "[gimbal]",
                 "a two-axis gimbal (docs/two-axis.md): the pitch axis is [plant] and its sections (or [axis.pitch]), "
                 "the yaw axis [axis.yaw]; the base's body rates from [base_motion]",
                 {axes, choice("coupling", {"kinematic", "rigid-body"}, "kinematic",
                               "kinematic: the base rates projected into each axis, each axis the single-axis model; "
                               "rigid-body: not implemented yet")},
                 {}});
    for (const char* name : {"yaw", "pitch"}) {
      const std::string n(name);
      s.push_back({"axis." + n,
                   "[axis." + n + "]",
                   "the " + n + " axis of a two-axis gimbal: the [plant] keys (initial_angle_rad is the joint angle " +
                       (n == "yaw" ? "ψ(0), the LOS azimuth at t = 0" : "θ(0), the LOS elevation at t = 0") +
                       "), with [axis." + n + ".actual], .friction, .reference (the commanded LOS " +
                       (n == "yaw" ? "azimuth" : "elevation") + "), [[axis." + n +
                       ".disturbance]], .sensors and .actuator as in a single-axis scenario",
                   cat(motor_keys(false),
                       std::vector<Param>{real("initial_angle_rad", "rad", 0.0, "joint angle at t = 0"),
                                          real("initial_rate_rad_s", "rad/s", 0.0, "inertial rate of the axis at t = 0")}),
                   {"actual", "friction", "reference", "disturbance", "sensors", "actuator"}});
    }
  }
  s.push_back({"plant.actual",
               "[plant.actual]",
               "true motor constants, for internal parameter variation (the controller keeps the nominal a, b)",
               motor_keys(true),
               {}});
  s.push_back({"friction",
               "[friction]",
               "bearing/brush friction torque opposing the pitch rate; part of the lumped D",
               {shown(choice("model", {"none", "coulomb-viscous", "stribeck", "lugre"}, "none", "friction model"), "", "friction model"),
                shown(nonneg("coulomb_Nm", "N·m", 0.0, "Coulomb level Tc"), "T_c", "Coulomb torque", "model=coulomb-viscous,stribeck,lugre"),
                shown(nonneg("static_Nm", "N·m", 0.0, "static (breakaway) level Ts, Stribeck and LuGre"), "T_s", "static (breakaway) torque", "model=stribeck,lugre"),
                shown(nonneg("coulomb_rad_s2", "rad/s²", 0.0,
                       "Coulomb level as an acceleration Tc/J (what `eostab identify` estimates); instead of coulomb_Nm"), "T_c/J", "Coulomb level as an acceleration", "model=coulomb-viscous,stribeck,lugre"),
                shown(nonneg("static_rad_s2", "rad/s²", 0.0,
                       "static (breakaway) level as an acceleration Ts/J, Stribeck; instead of static_Nm"), "T_s/J", "static level as an acceleration", "model=stribeck,lugre"),
                shown(positive("stribeck_velocity_rad_s", "rad/s", 0.01, "Stribeck velocity ωs"), "ω_s", "Stribeck velocity", "model=stribeck,lugre"),
                shown(nonneg("viscous_Nm_s_per_rad", "N·m·s/rad", 0.0, "viscous coefficient Bv"), "B_v", "viscous coefficient", "model=coulomb-viscous,stribeck,lugre"),
                shown(nonneg("smoothing_rad_s", "rad/s", 1e-3, "φ of tanh(ω/φ) replacing sgn(ω); 0 = discontinuous sign"), "φ", "sign smoothing", "model=coulomb-viscous,stribeck"),
                shown(positive("lugre_stiffness_Nm_per_rad", "N·m/rad", 1e4, "LuGre bristle stiffness σ0"), "σ_0", "bristle stiffness", "model=lugre"),
                shown(nonneg("lugre_damping_Nm_s_per_rad", "N·m·s/rad", 100.0, "LuGre bristle damping σ1"), "σ_1", "bristle damping", "model=lugre")},
               {}});
  const auto ref_common = [](const std::string& type) {
    return std::vector<Param>{type_key("reference", type),
                              shown(real("offset_rad", "rad", 0.0, "constant added to the reference"), "θ_off", "offset"),
                              shown(nonneg("start_time_s", "s", 0.0, "the reference starts moving here"), "t_0", "start time")};
  };
  s.push_back({"reference.step",
               "[reference] type = \"step\"",
               "x_d = offset + amplitude for t >= start",
               cat(ref_common("step"), std::vector<Param>{shown(real("amplitude_rad", "rad", 1.0, "step height"), "A", "step height")}),
               {}});
  s.push_back({"reference.sine",
               "[reference] type = \"sine\"",
               "x_d = offset + amplitude sin(ω (t - start) + phase)",
               cat(ref_common("sine"), std::vector<Param>{shown(real("amplitude_rad", "rad", 1.0, "amplitude"), "A", "amplitude"),
                                                          required(shown(positive("frequency_rad_s", "rad/s", 0.5, "ω"), "ω", "angular frequency")),
                                                          shown(real("phase_rad", "rad", 0.0, "phase"), "φ", "phase")}),
               {}});
  s.push_back({"reference.square",
               "[reference] type = \"square\"",
               "steps of amplitude at start + j hold_s: x_d = offset + amplitude for even j, offset for odd j (and "
               "before start); a step response repeated, e.g. for gain_schedule",
               cat(ref_common("square"), std::vector<Param>{shown(real("amplitude_rad", "rad", 1.0, "step height"), "A", "step height"),
                                                            shown(positive("hold_s", "s", 1.0, "time between steps"), "T_h", "hold time")}),
               {}});
  s.push_back({"reference.ramp",
               "[reference] type = \"ramp\"",
               "x_d = offset + slope (t - start) for t >= start",
               cat(ref_common("ramp"), std::vector<Param>{required(shown(real("slope_rad_s", "rad/s", 0.1, "slope"), "v", "slope"))}),
               {}});
  s.push_back(
      {"reference.chirp",
       "[reference] type = \"chirp\"",
       "x_d = offset + A sin φ(t - start), the frequency sweeping f0 -> f1 over sweep_duration_s (then held at f1); "
       "ẋd, ẍd analytic (signal::Chirp)",
       cat(ref_common("chirp"),
           std::vector<Param>{shown(real("amplitude_rad", "rad", 1.0, "amplitude A"), "A", "amplitude"),
                              required(shown(positive("f0_hz", "Hz", 0.1, "start frequency; below the control Nyquist rate"), "f_0", "start frequency")),
                              required(shown(positive("f1_hz", "Hz", 10.0, "end frequency; below the control Nyquist rate"), "f_1", "end frequency")),
                              required(shown(positive("sweep_duration_s", "s", 10.0, "time to sweep from f0 to f1"), "T_sw", "sweep duration")),
                              shown(choice("sweep", {"logarithmic", "linear"}, "logarithmic",
                                     "logarithmic: f = f0 (f1/f0)^(t/T); linear: f = f0 + (f1 - f0) t/T"), "", "sweep law")}),
       {}});
  {
    Param rms = shown(nonneg("rms_rad", "rad", 0.1, "RMS of the multisine (give rms_rad or amplitude_rad)"), "σ", "RMS");
    rms.default_text = "0.1 unless amplitude_rad";
    Param peak = shown(positive("amplitude_rad", "rad", 1.0, "peak max|x_d - offset| over a period, instead of rms_rad"), "A", "peak amplitude");
    peak.default_text = "unused";
    s.push_back(
        {"reference.multisine",
         "[reference] type = \"multisine\"",
         "x_d = offset + Σ a sin(2π f_k (t - start) + φ_k): equal-amplitude lines on the grid k/period_s, "
         "log-spaced in [f_lo, f_hi], low-crest phases (signal::schroeder_multisine); periodic with period_s",
         cat(ref_common("multisine"),
             std::vector<Param>{
                 required(shown(positive("f_lo_hz", "Hz", 0.1, "lowest line (at least 1/period_s)"), "f_lo", "lowest line")),
                 required(shown(positive("f_hi_hz", "Hz", 10.0, "highest line, below the control Nyquist rate"), "f_hi", "highest line")),
                 shown(integer("lines", "", 10, "number of lines (nearest grid lines, duplicates dropped)", 1, 1000), "n", "number of lines"),
                 required(shown(positive("period_s", "s", 10.0, "period; the lines lie on multiples of 1/period_s"), "T_p", "period")), rms,
                 peak}),
         {}});
  }
  const auto dist_common = [](const std::string& type) {
    return std::vector<Param>{type_key("disturbance", type), shown(nonneg("start_time_s", "s", 0.0, "zero before this time"), "t_0", "start time")};
  };
  s.push_back({"disturbance.sine",
               "[[disturbance]] type = \"sine\"",
               "acceleration A sin(ω t + φ) added to x2' [rad/s²]",
               cat(dist_common("sine"), std::vector<Param>{required(shown(real("amplitude_rad_s2", "rad/s²", 0.1, "A"), "A", "amplitude")),
                                                           required(shown(nonneg("frequency_rad_s", "rad/s", 3.14159, "ω"), "ω", "angular frequency")),
                                                           shown(real("phase_rad", "rad", 0.0, "φ"), "φ", "phase")}),
               {}});
  s.push_back({"disturbance.constant",
               "[[disturbance]] type = \"constant\"",
               "constant acceleration added to x2' [rad/s²]",
               cat(dist_common("constant"), std::vector<Param>{required(shown(real("value_rad_s2", "rad/s²", 0.0, "value"), "D_0", "value"))}),
               {}});
  s.push_back(
      {"disturbance.torque-sine",
       "[[disturbance]] type = \"torque-sine\"",
       "torque Td = A sin(ω t + φ), entering eq. (1) as -Td/J",
       cat(dist_common("torque-sine"), std::vector<Param>{required(shown(real("amplitude_Nm", "N·m", 0.0, "A"), "A", "torque amplitude")),
                                                          required(shown(nonneg("frequency_rad_s", "rad/s", 0.0, "ω"), "ω", "angular frequency")),
                                                          shown(real("phase_rad", "rad", 0.0, "φ"), "φ", "phase")}),
       {}});
  s.push_back({"disturbance.torque-constant",
               "[[disturbance]] type = \"torque-constant\"",
               "constant torque Td, entering eq. (1) as -Td/J",
               cat(dist_common("torque-constant"), std::vector<Param>{required(shown(real("value_Nm", "N·m", 0.0, "Td"), "T_d", "torque"))}),
               {}});
  s.push_back(
      {"simulation",
       "[simulation]",
       "solver and sampling",
       {shown(positive("dt_s", "s", 1e-4, "fixed integration step"), "Δt", "integration step"),
        shown(positive("control_period_s", "s", 1e-4,
                 "controller period (command held between ticks, ZOH); a multiple of dt_s"), "T", "control period"),
        shown(positive("log_period_s", "s", 1e-3, "trace sample period; a multiple of dt_s"), "T_log", "log period"),
        shown(choice("integrator", {"rk4", "euler"}, "rk4", "fixed-step integrator"), "", "integrator"),
        shown(positive("divergence_bound_rad", "rad", 1e3,
                 "|θ| beyond this (or a non-finite state) stops the run as diverged"), "θ_max", "divergence bound"),
        shown(integer("computation_delay_samples", "control periods", 0,
                "computation delay: the command computed at a control tick is applied this many ticks later", 0, 64), "n_c", "computation delay"),
        shown(boolean("measured_log", false,
                "`eostab run` also writes <controller>.measured.csv (t_s,theta_ref_rad,theta_rad,omega_rad_s,u_V): "
                "what the controller measured and commanded at each log tick, sensor noise, quantization and delays "
                "included (a simulated bench log for `eostab identify`)"), "", "measured log")},
       {}});
  s.push_back(
      {"sensors",
       "[sensors]",
       "what the controller measures (docs/sweeps.md, realism): ideal θ and ω unless set",
       {shown(nonneg("encoder_counts_per_rev", "counts/rev", 0.0,
               "angle quantization q = 2π/counts, θ_m = q·round(θ/q); 0 = ideal"), "N_enc", "encoder resolution"),
        shown(integer("encoder_bits", "bits", 0, "alternative to encoder_counts_per_rev: counts = 2^bits; 0 = unused", 0, 40), "", "encoder bits"),
        shown(nonneg("gyro_noise_density_rad_s_rtHz", "rad/s/√Hz", 0.0,
               "gyro white-noise density N_d; sample σ = N_d·√(1/control_period_s)"), "N_d", "gyro noise density"),
        shown(real("gyro_bias_rad_s", "rad/s", 0.0, "constant gyro bias b"), "b_g", "gyro bias"),
        shown(integer("sample_delay_samples", "control periods", 0,
                "the measurement reaches the controller this many control ticks late", 0, 64), "n_s", "sample delay"),
        shown(choice("rate_source", {"gyro", "encoder"}, "gyro",
               "rate the controller sees: the gyro, or the low-pass-filtered difference of the encoder angle"), "", "rate source"),
        shown(positive("rate_filter_cutoff_hz", "Hz", 200.0,
                 "cutoff f_c of the first-order filter on the encoder difference (rate_source = encoder)"), "f_c", "rate filter cutoff", "rate_source=encoder")},
       {}});
  s.push_back(
      {"actuator",
       "[actuator]",
       "power amplifier: PWM resolution and saturation |U| <= U_max applied in the plant; ideal unless set",
       {shown(nonneg("saturation_V", "V", 0.0, "amplifier saturation U_max; 0 = none"), "U_max", "amplifier saturation"),
        shown(integer("pwm_bits", "bits", 0,
                "PWM resolution over ±U_max, step U_max/2^(bits-1); 0 = ideal (needs saturation_V > 0)", 0, 24), "", "PWM resolution")},
       {}});
  s.push_back({"base_motion",
               "[base_motion]",
               "carrier (UAV) pitch rate ω_base(t), coupling through the bearing friction (which opposes ω - ω_base)",
               {shown(choice("profile", {"none", "sine", "random", "csv", "psd"}, "none",
                       "base-rate profile; psd: a power spectral density synthesised with seeded random phases "
                       "(docs/freq.md)"), "", "base-rate profile"),
                shown(real("amplitude_rad_s", "rad/s", 0.0, "sine: A of A sin(ω t + φ)"), "A", "base-rate amplitude", "profile=sine"),
                shown(nonneg("frequency_rad_s", "rad/s", 0.0, "sine: ω"), "ω", "base-rate frequency", "profile=sine"), shown(real("phase_rad", "rad", 0.0, "sine: φ"), "φ", "base-rate phase", "profile=sine"),
                shown(nonneg("rms_rad_s", "rad/s", 0.0, "random: standard deviation σ of the Gauss-Markov rate"), "σ", "base-rate RMS", "profile=random"),
                shown(positive("bandwidth_hz", "Hz", 1.0, "random: bandwidth f_b, correlation time 1/(2π f_b)"), "f_b", "base-rate bandwidth", "profile=random"),
                shown(positive("sample_period_s", "s", 1e-3,
                         "random, psd: generation period (linear interpolation between); psd: the profile must end "
                         "below 1/(2 sample_period_s)"), "T_s", "generation period", "profile=random,psd"),
                string("file", "\"\"",
                       "csv: path (relative to the scenario file) with header t_s,rate_rad_s; psd: header "
                       "frequency_hz,psd_rad2_s2_per_hz (base rate) or frequency_hz,psd_rad2_per_hz (base angle)")},
               {}});
  s.push_back({"metrics",
               "[metrics]",
               "how the metrics are computed",
               {shown(real("settling_band", "", 0.02, "settling band as a fraction of the step size", 0.0, true, 1.0, true), "", "settling band"),
                shown(positive("convergence_threshold_rad", "rad", 1e-3, "|e| threshold of convergence_time_s"), "", "convergence threshold"),
                shown(nonneg("transient_s", "s", 5.0,
                       "window excluded from the steady-state metrics (rms/max error, observer error)"), "T_tr", "transient window"),
                shown(nonneg("los_window_s", "s", 0.0,
                       "LOS jitter metrics (los_rms_urad, los_peak_urad, los_mean_urad) over the last los_window_s "
                       "of the run; 0 = not computed"), "T_los", "LOS jitter window"),
                shown(positive("hf_cutoff_hz", "Hz", 100.0,
                         "cut-off f_c of the first-order high-pass (Tustin, prewarped) whose output RMS is u_hf_rms_V, "
                         "from every control tick; below 1/(2 control_period_s); unset on a loop slower than 500 Hz: "
                         "a fifth of the control rate"), "f_hf", "high-pass cutoff of u_hf_rms")},
               {}});
  for (const core::LawInfo& law : core::kLaws) s.push_back(controller_section(law));
  return s;
}

}  // namespace

std::vector<std::string> types_of(std::string_view family) {
  if (family == "controller") {
    std::vector<std::string> out;
    for (const core::LawInfo& law : core::kLaws) out.emplace_back(law.name);
    return out;
  }
  if (family == "disturbance") return {"sine", "constant", "torque-sine", "torque-constant"};
  if (family == "reference") return {"step", "sine", "ramp", "chirp", "multisine", "square"};
  return {};
}

const std::vector<Section>& sections() {
  static const std::vector<Section> table = build();
  return table;
}

const Section& section(std::string_view path) {
  for (const Section& s : sections())
    if (s.path == path) return s;
  throw std::logic_error("schema: no section " + std::string(path));
}

const Param* find(const Section& s, std::string_view key) {
  for (const Param& p : s.params)
    if (p.key == key) return &p;
  return nullptr;
}

bool in_range(const Param& p, double v) {
  if (p.min_open ? !(v > p.min) : !(v >= p.min)) return false;
  if (p.max_open ? !(v < p.max) : !(v <= p.max)) return false;
  return true;
}

bool applies(const Param& p, const std::function<std::string(const std::string&)>& value_of) {
  if (p.applies_when.empty()) return true;
  const std::size_t eq = p.applies_when.find('=');
  const std::string value = value_of(p.applies_when.substr(0, eq));
  return core::in_list(value.c_str(), p.applies_when.c_str() + eq + 1);
}

std::string range_text(const Param& p) {
  switch (p.type) {
    case Type::kString: return "text";
    case Type::kBool: return "true or false";
    case Type::kOddInteger: return "positive odd integer";
    case Type::kChoice: {
      std::string out = "one of: ";
      for (std::size_t i = 0; i < p.choices.size(); ++i) out += (i ? ", " : "") + p.choices[i];
      return out;
    }
    case Type::kInteger:
    case Type::kReal: break;
  }
  const bool lo = std::isfinite(p.min);
  const bool hi = std::isfinite(p.max);
  const std::string kind = p.type == Type::kInteger ? "integer" : "real";
  if (!lo && !hi) return "any finite " + kind;
  if (lo && !hi) return std::string(p.min_open ? "> " : ">= ") + fmt_num(p.min);
  if (!lo && hi) return std::string(p.max_open ? "< " : "<= ") + fmt_num(p.max);
  return std::string(p.min_open ? "(" : "[") + fmt_num(p.min) + ", " + fmt_num(p.max) + (p.max_open ? ")" : "]");
}

nlohmann::json to_json(const Param& p) {
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const char* type = "real";
  switch (p.type) {
    case Type::kReal: type = "real"; break;
    case Type::kInteger: type = "integer"; break;
    case Type::kOddInteger: type = "odd"; break;
    case Type::kString: type = "string"; break;
    case Type::kChoice: type = "choice"; break;
    case Type::kBool: type = "bool"; break;
  }
  nlohmann::json j{{"key", p.key},
                   {"type", type},
                   {"unit", p.unit},
                   {"description", p.description},
                   {"default", p.default_text},
                   {"required", p.required},
                   {"range", range_text(p)},
                   {"min", finite_or_null(p.min)},
                   {"max", finite_or_null(p.max)},
                   {"min_open", p.min_open},
                   {"max_open", p.max_open},
                   {"label", p.label.empty() ? p.key : p.label},
                   {"symbol", p.symbol},
                   {"member", p.member},
                   {"group", p.group},
                   {"applies_when", p.applies_when},
                   {"derived", p.derived},
                   {"derived_from", p.derived_from},
                   {"scale", p.log_scale ? "log" : "linear"}};
  if (p.type == Type::kChoice) j["choices"] = p.choices;
  j["tune"] = p.tunable() ? nlohmann::json{{"low", p.tune_low}, {"high", p.tune_high}, {"default", p.tuned}}
                          : nlohmann::json(nullptr);
  return j;
}

nlohmann::json table_json() {
  nlohmann::json secs = nlohmann::json::array();
  for (const Section& s : sections()) {
    nlohmann::json params = nlohmann::json::array();
    for (const Param& p : s.params) params.push_back(to_json(p));
    secs.push_back({{"path", s.path},
                    {"title", s.title},
                    {"description", s.description},
                    {"subtables", s.subtables},
                    {"params", std::move(params)}});
  }
  return {{"format", "eostab.keys"}, {"format_version", 1}, {"sections", std::move(secs)}};
}

std::string markdown() {
  std::string out =
      "# Scenario file format\n\n"
      "Generated by `eostab list --markdown` from the same key table that validates scenario files;"
      " do not edit by hand.\n\n"
      "A scenario is a TOML file. Keys not listed here are rejected (with a \"did you mean\" hint),"
      " every value is checked against its type and range, and a controller's constraints"
      " (odd integers, 1 < p/q < 2, g/h > p/q) are checked when the file is loaded."
      " `--set KEY=VALUE` overrides any key: `plant.inertia_kg_m2=0.7`,"
      " `controller.NAME.KEY=VALUE` (a controller by its name, else its type),"
      " `disturbance.INDEX.KEY=VALUE` (0-based).\n\n";
  for (const Section& s : sections()) {
    out += "## " + (s.path.empty() ? std::string("Top level") : "`" + s.title + "`") + "\n\n";
    out += s.description + "\n\n";
    out += "| key | symbol | type | unit | default | valid | description |\n|---|---|---|---|---|---|---|\n";
    for (const Param& p : s.params) {
      const char* ty = "real";
      switch (p.type) {
        case Type::kReal: ty = "real"; break;
        case Type::kInteger: ty = "integer"; break;
        case Type::kOddInteger: ty = "integer"; break;
        case Type::kString: ty = "string"; break;
        case Type::kChoice: ty = "string"; break;
        case Type::kBool: ty = "boolean"; break;
      }
      std::string desc = p.description;
      if (!p.applies_when.empty()) desc += " (applies when " + p.applies_when + ")";
      if (p.tunable())
        desc += "; tuned over [" + fmt_num(p.tune_low) + ", " + fmt_num(p.tune_high) + "]" +
                (p.log_scale ? " (log)" : "") + (p.tuned ? " by default" : "");
      out += "| `" + p.key + "` | " + (p.symbol.empty() ? "-" : p.symbol) + " | " + ty + " | " +
             (p.unit.empty() ? "-" : p.unit) + " | " + p.default_text + " | " + range_text(p) + " | " + desc + " |\n";
    }
    out += "\n";
  }
  return out;
}

std::string text_table(const Section& s) {
  std::size_t wk = 3, wu = 4, wd = 7, wr = 5;
  for (const Param& p : s.params) {
    wk = std::max(wk, io::display_width(p.key));
    wu = std::max(wu, io::display_width(p.unit));
    wd = std::max(wd, io::display_width(p.default_text));
    wr = std::max(wr, io::display_width(range_text(p)));
  }
  const auto pad = [](const std::string& v, std::size_t w) { return io::pad_right(v, w); };
  std::string out = (s.path.empty() ? std::string("top level") : s.title) + ": " + s.description + "\n";
  out += "  " + pad("key", wk) + "  " + pad("unit", wu) + "  " + pad("default", wd) + "  " + pad("valid", wr) +
         "  description\n";
  for (const Param& p : s.params)
    out += "  " + pad(p.key, wk) + "  " + pad(p.unit.empty() ? "-" : p.unit, wu) + "  " + pad(p.default_text, wd) +
           "  " + pad(range_text(p), wr) + "  " + p.description + "\n";
  return out;
}

std::string suggest(std::string_view bad, const std::vector<std::string>& candidates) {
  const auto dist = [](std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, bad.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = dist(bad, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace eostab::schema
