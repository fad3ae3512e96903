// The plant as an identified model in a scenario: a and b given directly,
// friction as accelerations, the input delay, `[plant] from = FILE`, the
// replay controller and the measured log.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cli_harness.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/sim/simulator.hpp"

using namespace eostab;
using eostab::testing::TempDir;
using eostab::testing::write_text;

namespace {

const std::string kTail = "[[controller]]\ntype = \"pid\"\n";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {},
                     const std::string& source = "s.toml") {
  try {
    (void)load_scenario_string(text, source, sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DirectPlant, AAndBGivenDirectlyAreTheModel) {
  const Scenario sc = load_scenario_string(
      "name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -2.5\nb_rad_s2_per_V = 10.0\n" + kTail, "s.toml");
  EXPECT_TRUE(sc.nominal.direct);
  EXPECT_EQ(sc.nominal.a_per_s(), -2.5);
  EXPECT_EQ(sc.nominal.b_rad_s2_per_V(), 10.0);
  EXPECT_FALSE(sc.nominal.inertia_known);
  EXPECT_EQ(sc.actual.a_per_s(), -2.5);  // the true plant defaults to it
  EXPECT_EQ(sc.controllers[0].params.model.a_per_s, -2.5);  // the controller's nominal model
  EXPECT_EQ(sc.controllers[0].params.model.b_rad_s2_per_V, 10.0);
  // x2' = a x2 + b U: the plant's derivative with these numbers.
  const Plant p(sc.actual, sc.friction, sc.disturbances);
  EXPECT_DOUBLE_EQ(p.derivative(0.0, {0.0, 0.4, 0.0}, 0.3)[1], -2.5 * 0.4 + 10.0 * 0.3);
}

TEST(DirectPlant, TheTwoFormsAreNotMixed) {
  EXPECT_EQ(error_of("name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -2.5\nb_rad_s2_per_V = 10.0\n"
                     "resistance_ohm = 5.0\n" +
                     kTail),
            "s.toml:6:18: plant.resistance_ohm: give the model either as a_per_s and b_rad_s2_per_V or as the physical "
            "constants, not both (a_per_s is given at s.toml:4:11)");
  EXPECT_EQ(error_of("name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -2.5\n" + kTail),
            "s.toml:4:11: plant.a_per_s: a model given directly needs both a_per_s and b_rad_s2_per_V "
            "(b_rad_s2_per_V is missing)");
  EXPECT_EQ(error_of("name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -2.5\nb_rad_s2_per_V = 0.0\n" + kTail),
            "s.toml:5:18: plant.b_rad_s2_per_V: expected a nonzero number: the command must act on the axis (got 0)");
  EXPECT_EQ(error_of("name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -2.5\nb_rad_s2_per_V = 1.0\n"
                     "[plant.actual]\namplifier_gain = 9.0\n" +
                     kTail),
            "s.toml:7:18: plant.actual.amplifier_gain: the [plant] model is given as a_per_s and b_rad_s2_per_V: give "
            "[plant.actual] the same way, not as physical constants");
}

TEST(DirectPlant, ActualPlantVariesADirectlyOverPhysicalNominal) {
  // [plant] physical (the paper's constants), [plant.actual] a only: b stays the nominal Ku Km/(J R).
  const Scenario sc =
      load_scenario_string("name = \"d\"\nduration_s = 1.0\n[plant.actual]\na_per_s = -3.0\n" + kTail, "s.toml");
  EXPECT_FALSE(sc.nominal.direct);
  EXPECT_TRUE(sc.actual.direct);
  EXPECT_EQ(sc.actual.a_per_s(), -3.0);
  EXPECT_DOUBLE_EQ(sc.actual.b_rad_s2_per_V(), 11.0 * 6.0 / (0.6 * 7.77));
  EXPECT_TRUE(sc.actual.inertia_known);  // J of [plant] still converts torques
  EXPECT_NEAR(sc.controllers[0].params.model.a_per_s, -6.0 * 1.2 / (0.6 * 7.77), 1e-15);  // the controller keeps the nominal
}

TEST(DirectPlant, FrictionAsAccelerationsAndTorquesNeedJ) {
  // With J = 0.5: coulomb_rad_s2 = 0.2 is Tc = 0.1 N·m; the plant's friction acceleration is 0.2 tanh(ω/φ).
  const std::string plant = "name = \"d\"\nduration_s = 1.0\n[plant]\na_per_s = -1.0\nb_rad_s2_per_V = 10.0\n";
  const Scenario sc = load_scenario_string(plant +
                                               "inertia_kg_m2 = 0.5\n[friction]\nmodel = \"stribeck\"\n"
                                               "coulomb_rad_s2 = 0.2\nstatic_rad_s2 = 0.3\nsmoothing_rad_s = 0.01\n" +
                                               kTail,
                                           "s.toml");
  EXPECT_DOUBLE_EQ(sc.friction.coulomb_Nm, 0.1);
  EXPECT_DOUBLE_EQ(sc.friction.static_Nm, 0.15);
  // Without J the levels are accelerations through J = 1 exactly.
  const Scenario nj = load_scenario_string(
      plant + "[friction]\nmodel = \"coulomb-viscous\"\ncoulomb_rad_s2 = 0.2\nsmoothing_rad_s = 0.01\n" + kTail, "s.toml");
  const Plant p(nj.actual, nj.friction, nj.disturbances);
  const double w = 0.004;
  EXPECT_DOUBLE_EQ(p.derivative(0.0, {0.0, w, 0.0}, 0.0)[1], -1.0 * w - 0.2 * std::tanh(w / 0.01));
  EXPECT_EQ(error_of(plant + "[friction]\nmodel = \"coulomb-viscous\"\ncoulomb_Nm = 0.1\n" + kTail),
            "s.toml:8:14: friction.coulomb_Nm: a friction torque needs the inertia to become an acceleration, and the "
            "plant is given as a_per_s and b_rad_s2_per_V without inertia_kg_m2: give [plant] inertia_kg_m2, or give "
            "the level as an acceleration (coulomb_rad_s2, static_rad_s2; viscous friction is part of a_per_s)");
  EXPECT_EQ(error_of(plant + "inertia_kg_m2 = 0.5\n[friction]\nmodel = \"coulomb-viscous\"\ncoulomb_Nm = 0.1\n"
                             "coulomb_rad_s2 = 0.2\n" +
                     kTail),
            "s.toml:10:18: friction.coulomb_rad_s2: give coulomb_Nm or coulomb_rad_s2, not both");
  EXPECT_NE(error_of(plant + "[friction]\nmodel = \"lugre\"\ncoulomb_rad_s2 = 0.1\nstatic_rad_s2 = 0.2\n" + kTail)
                .find("friction.model: the LuGre model (its bristle constants are torques) needs the inertia"),
            std::string::npos);
  EXPECT_NE(error_of(plant + "[[disturbance]]\ntype = \"torque-constant\"\nvalue_Nm = 0.1\n" + kTail)
                .find("disturbance.0.type: a torque disturbance (\"torque-constant\") needs the inertia"),
            std::string::npos);
}

TEST(DirectPlant, InputDelayShiftsTheResponseByWholeSteps) {
  // A replayed command; with input_delay_s = 0.0123 (123 steps of 1e-4) the
  // trace is the undelayed one shifted by exactly 123 steps (bit for bit: the
  // plant is time-invariant and starts at rest).
  const TempDir dir;
  write_text(dir / "cmd.csv", "t_s,u_V\n0,0\n0.01,0.5\n0.03,-0.2\n0.05,0.3\n");
  const std::string base = "name = \"d\"\nduration_s = 0.1\n[plant]\na_per_s = -2.0\nb_rad_s2_per_V = 10.0\n";
  const std::string tail = "[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-4\n"
                           "[[controller]]\ntype = \"replay\"\nfile = \"cmd.csv\"\n";
  const std::string src = (dir / "s.toml").string();
  const Scenario plain = load_scenario_string(base + tail, src);
  const Scenario late = load_scenario_string(base + "input_delay_s = 0.0123\n" + tail, src);
  const Trace a = simulate(plain, plain.controllers[0]).trace;
  const Trace b = simulate(late, late.controllers[0]).trace;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < 123; ++k) EXPECT_EQ(b.omega_rad_s[k], 0.0) << k;
  for (std::size_t k = 123; k < a.size(); ++k) ASSERT_EQ(b.omega_rad_s[k], a.omega_rad_s[k - 123]) << k;
  EXPECT_GT(a.omega_rad_s[400], 0.0);  // the command did move the axis
}

TEST(Replay, CommandFileIsHeldBetweenRowsAndZeroOutside) {
  const TempDir dir;
  write_text(dir / "cmd.csv", "time,volts\n0.002,1.0\n0.005,-1.0\n0.006,0.5\n");
  const std::string text =
      "name = \"r\"\nduration_s = 0.012\n[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-3\n"
      "[[controller]]\ntype = \"replay\"\nfile = \"cmd.csv\"\ntime_column = \"time\"\ncommand_column = \"volts\"\n"
      "output_limit_V = 0.8\n";
  const Scenario sc = load_scenario_string(text, (dir / "s.toml").string());
  const Trace t = simulate(sc, sc.controllers[0]).trace;
  // t = 0,1 ms: before the file (0); 2-4 ms: 1 V limited to 0.8; 5 ms: -1 -> -0.8;
  // 6 ms: 0.5, held over the last row's own spacing (1 ms); from 7 ms: 0.
  const std::vector<double> expect{0, 0, 0.8, 0.8, 0.8, -0.8, 0.5, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(t.u_V.size(), expect.size());
  for (std::size_t k = 0; k < expect.size(); ++k) EXPECT_EQ(t.u_V[k], expect[k]) << k;
  EXPECT_NE(error_of("name = \"r\"\nduration_s = 1.0\n[[controller]]\ntype = \"replay\"\nfile = \"missing.csv\"\n",
                     {}, (dir / "s.toml").string())
                .find("controller.replay.file: the command file: " + (dir / "missing.csv").string() +
                      ": cannot open the file (missing or unreadable)"),
            std::string::npos);
}

TEST(Replay, MeasuredLogIsWhatTheControllerSawAndCommanded) {
  const TempDir dir;
  write_text(dir / "cmd.csv", "t_s,u_V\n0,0.5\n0.05,-0.5\n0.1,0.5\n");
  const std::string text =
      "name = \"m\"\nduration_s = 0.2\nseed = 3\n[sensors]\ngyro_noise_density_rad_s_rtHz = 1e-3\nencoder_bits = 12\n"
      "[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 2e-3\ncomputation_delay_samples = 2\n"
      "measured_log = true\n[[controller]]\ntype = \"replay\"\nfile = \"cmd.csv\"\n";
  const Scenario sc = load_scenario_string(text, (dir / "s.toml").string());
  std::vector<ControlTick> ticks;
  SimOptions opt;
  opt.ticks = &ticks;
  const SimResult r = simulate(sc, sc.controllers[0], opt);
  ASSERT_EQ(r.measured.size(), r.trace.size());
  for (std::size_t j = 0; j < r.measured.size(); ++j) {
    const ControlTick& tk = ticks[2 * j];  // a log tick every second control tick
    EXPECT_EQ(r.measured.t_s[j], tk.t_s);
    EXPECT_EQ(r.measured.theta_rad[j], tk.measurement.theta_rad);
    EXPECT_EQ(r.measured.omega_rad_s[j], tk.measurement.omega_rad_s);
    EXPECT_EQ(r.measured.u_V[j], tk.status.u_V);  // the command, before the 2-tick computation delay
  }
  // The noise is in the measured log, not in the trace of the true state.
  EXPECT_NE(r.measured.omega_rad_s[50], r.trace.omega_rad_s[50]);
  EXPECT_EQ(measured_log_to_csv(r.measured).rfind("t_s,theta_ref_rad,theta_rad,omega_rad_s,u_V\n0,", 0), 0u);
}

TEST(PlantFrom, TheFileSuppliesThePlantAndTheScenarioOverridesIt) {
  const TempDir dir;
  write_text(dir / "identified.toml",
             "# written by eostab identify\n[plant]\na_per_s = -1.25\nb_rad_s2_per_V = 11.5\ninput_delay_s = 0.002\n"
             "[friction]\nmodel = \"coulomb-viscous\"\ncoulomb_rad_s2 = 0.14\nsmoothing_rad_s = 0.001\n"
             "[[disturbance]]\ntype = \"constant\"\nvalue_rad_s2 = 0.02\n");
  const std::string src = (dir / "s.toml").string();
  const std::string text = "name = \"f\"\nduration_s = 1.0\n[plant]\nfrom = \"identified.toml\"\ninitial_rate_rad_s = 0.5\n"
                           "[[disturbance]]\ntype = \"sine\"\namplitude_rad_s2 = 0.1\nfrequency_rad_s = 3.0\n" +
                           kTail;
  const Scenario sc = load_scenario_string(text, src);
  EXPECT_EQ(sc.nominal.a_per_s(), -1.25);
  EXPECT_EQ(sc.nominal.b_rad_s2_per_V(), 11.5);
  EXPECT_EQ(sc.actual.input_delay_s, 0.002);
  EXPECT_EQ(sc.initial_rate_rad_s, 0.5);
  EXPECT_EQ(sc.friction.model, FrictionModel::kCoulombViscous);
  EXPECT_DOUBLE_EQ(sc.friction.coulomb_Nm, 0.14);  // J unknown: 1 kg·m², the level is the acceleration
  ASSERT_EQ(sc.disturbances.size(), 2u);          // the scenario's first, the file's appended
  EXPECT_EQ(sc.disturbances[0].kind, DisturbanceKind::kAccelSine);
  EXPECT_EQ(sc.disturbances[1].value, 0.02);
  // Keys beside `from`, and --set, override the file's.
  const Scenario o = load_scenario_string(
      "name = \"f\"\nduration_s = 1.0\n[plant]\nfrom = \"identified.toml\"\na_per_s = -2.0\n" + kTail, src,
      {"plant.b_rad_s2_per_V=9.0"});
  EXPECT_EQ(o.nominal.a_per_s(), -2.0);
  EXPECT_EQ(o.nominal.b_rad_s2_per_V(), 9.0);
  // --set plant.from chooses another file.
  write_text(dir / "other.toml", "[plant]\na_per_s = -4.0\nb_rad_s2_per_V = 2.0\n");
  const Scenario other = load_scenario_string(text, src, {"plant.from=other.toml"});
  EXPECT_EQ(other.nominal.a_per_s(), -4.0);
  // scenario_toml writes a self-contained scenario: the file inlined, no `from`.
  const std::string out = scenario_toml(text, src);
  EXPECT_EQ(out.find("from"), std::string::npos);
  const Scenario again = load_scenario_string(out, (dir / "elsewhere" / "tuned.toml").string());
  EXPECT_EQ(again.nominal.a_per_s(), -1.25);
  EXPECT_EQ(again.disturbances.size(), 2u);
  EXPECT_DOUBLE_EQ(again.friction.coulomb_Nm, 0.14);
}

TEST(PlantFrom, ErrorsPointIntoTheRightFile) {
  const TempDir dir;
  const std::string src = (dir / "s.toml").string();
  const std::string frag = (dir / "p.toml").string();
  const std::string text = "name = \"f\"\nduration_s = 1.0\n[plant]\nfrom = \"p.toml\"\n" + kTail;
  EXPECT_EQ(error_of(text, {}, src), src + ":4:8: plant.from: the plant file: " + frag + ": cannot open the file (missing or unreadable)");
  write_text(dir / "p.toml", "[plant]\na_per_s = -1.0\nb_rad_s2_per_V = 2.0\nresistnce_ohm = 3.0\n");
  EXPECT_EQ(error_of(text, {}, src).rfind(frag + ":4:17: plant.resistnce_ohm: unknown key in [plant]; did you mean \"resistance_ohm\"?", 0), 0u)
      << error_of(text, {}, src);
  write_text(dir / "p.toml", "[plant]\na_per_s = -1.0\nb_rad_s2_per_V = 0.0\n");
  EXPECT_EQ(error_of(text, {}, src),
            frag + ":3:18: plant.b_rad_s2_per_V: expected a nonzero number: the command must act on the axis (got 0)");
  write_text(dir / "p.toml", "name = \"x\"\n[plant]\na_per_s = -1.0\nb_rad_s2_per_V = 2.0\n");
  EXPECT_EQ(error_of(text, {}, src),
            frag + ":1:8: name: a plant file holds only [plant], [friction] and [[disturbance]] (written by `eostab "
                   "identify`)");
  write_text(dir / "p.toml", "[plant]\nfrom = \"q.toml\"\n");
  EXPECT_EQ(error_of(text, {}, src), frag + ":2:8: plant.from: a plant file cannot name another plant file");
  // A physical constant in the scenario beside an a, b plant file: located at the scenario's key.
  write_text(dir / "p.toml", "[plant]\na_per_s = -1.0\nb_rad_s2_per_V = 2.0\n");
  EXPECT_EQ(error_of("name = \"f\"\nduration_s = 1.0\n[plant]\nfrom = \"p.toml\"\nresistance_ohm = 5.0\n" + kTail, {}, src),
            src + ":5:18: plant.resistance_ohm: give the model either as a_per_s and b_rad_s2_per_V or as the "
                  "physical constants, not both (a_per_s is given at " +
                frag + ":2:11)");
}

TEST(PlantFrom, SweepBaseValuesComeFromThePlantFile) {
  // relative = 0.1 around the file's a = -1.25: the bounds are -1.375 .. -1.125.
  const TempDir dir;
  write_text(dir / "identified.toml", "[plant]\na_per_s = -1.25\nb_rad_s2_per_V = 11.5\n");
  write_text(dir / "s.toml", "name = \"f\"\nduration_s = 0.1\n[plant]\nfrom = \"identified.toml\"\n" + kTail);
  const std::string sweep = "[sweep]\nname = \"w\"\nscenario = \"s.toml\"\nmode = \"monte-carlo\"\nruns = 4\nseed = 1\n"
                            "[[vary]]\nkey = \"plant.actual.a_per_s\"\ndistribution = \"uniform\"\nrelative = 0.1\n";
  write_text(dir / "w.toml", sweep);
  const sweep::SweepSpec spec = sweep::load_sweep_file((dir / "w.toml").string());
  ASSERT_EQ(spec.vary.size(), 1u);
  EXPECT_DOUBLE_EQ(spec.vary[0].min, -1.375);
  EXPECT_DOUBLE_EQ(spec.vary[0].max, -1.125);
  // On a physical plant a_per_s has no number in the table (it is derived from
  // R, Km, Ce, J): a relative variation is refused rather than based on 0.
  write_text(dir / "p.toml", "name = \"p\"\nduration_s = 0.1\n" + kTail);
  write_text(dir / "w2.toml", "[sweep]\nname = \"w\"\nscenario = \"p.toml\"\nmode = \"monte-carlo\"\nruns = 4\n"
                              "[[vary]]\nkey = \"plant.actual.a_per_s\"\ndistribution = \"uniform\"\nrelative = 0.1\n");
  try {
    (void)sweep::load_sweep_file((dir / "w2.toml").string());
    FAIL();
  } catch (const std::exception& e) {  // sweep::SweepError
    EXPECT_NE(std::string(e.what()).find("no numeric base value for \"plant.actual.a_per_s\""), std::string::npos)
        << e.what();
  }
}
