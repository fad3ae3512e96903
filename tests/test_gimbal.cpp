// The two-axis gimbal (docs/two-axis.md): the degenerate case bit for bit,
// the kinematics against closed forms, the cos θ factor, the reader's errors
// and the engines that refuse two axes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/run_gimbal.hpp"
#include "eostab/io/error.hpp"
#include "eostab/sim/gimbal.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

using eostab::gimbal::Quat;
using eostab::gimbal::Vec3;

std::string gimbal_file_text(const std::string& name) {
  std::ifstream in(std::string(EOSTAB_SCENARIO_DIR) + "/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string gimbal_error_of(const std::string& text) {
  try {
    (void)eostab::load_scenario_string(text, "g.toml");
  } catch (const eostab::ScenarioError& e) {
    return e.what();
  }
  return "";
}

// Every metric the run reports, compared bit for bit (EXPECT_EQ on doubles).
void expect_same_metrics(const eostab::Metrics& a, const eostab::Metrics& b) {
  EXPECT_EQ(a.settling_time_s, b.settling_time_s);
  EXPECT_EQ(a.rise_time_s, b.rise_time_s);
  EXPECT_EQ(a.overshoot_pct, b.overshoot_pct);
  EXPECT_EQ(a.iae, b.iae);
  EXPECT_EQ(a.ise, b.ise);
  EXPECT_EQ(a.itae, b.itae);
  EXPECT_EQ(a.rms_error_rad, b.rms_error_rad);
  EXPECT_EQ(a.max_abs_error_rad, b.max_abs_error_rad);
  EXPECT_EQ(a.max_observer_error, b.max_observer_error);
  EXPECT_EQ(a.control_rms_V, b.control_rms_V);
  EXPECT_EQ(a.max_abs_u_V, b.max_abs_u_V);
  EXPECT_EQ(a.u_tv_V_per_s, b.u_tv_V_per_s);
  EXPECT_EQ(a.u_hf_rms_V, b.u_hf_rms_V);
}

// ---- the degenerate case ------------------------------------------------------

TEST(GimbalDegenerate, PitchOnlyReproducesStepDisturbedToTheBit) {
  // The yaw axis holds still on a fixed base: the two-axis loop's pitch
  // channel is the single-axis run, sample for sample and metric for metric.
  const eostab::Scenario single = eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml");
  const eostab::Scenario two =
      eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/two-axis-pitch-only.toml");
  ASSERT_TRUE(two.gimbal.two_axis);
  const eostab::ScenarioRun ref = eostab::run_scenario(single, 1);
  const eostab::GimbalScenarioRun run = eostab::run_gimbal_scenario(two, 1);
  ASSERT_EQ(run.runs.size(), ref.runs.size());
  for (std::size_t i = 0; i < ref.runs.size(); ++i) {
    SCOPED_TRACE(ref.runs[i].result.controller);
    const eostab::Trace& a = ref.runs[i].result.trace;
    const eostab::Trace& b = run.runs[i].pitch.result.trace;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.theta_rad, b.theta_rad);
    EXPECT_EQ(a.omega_rad_s, b.omega_rad_s);
    EXPECT_EQ(a.u_V, b.u_V);
    EXPECT_EQ(a.d, b.d);
    EXPECT_EQ(a.d_hat, b.d_hat);
    expect_same_metrics(ref.runs[i].metrics, run.runs[i].pitch.metrics);
    // The yaw axis stayed at rest, so the LOS error is the elevation error: |θ - θ_ref|.
    const eostab::gimbal::LosTrace& los = run.runs[i].los;
    for (std::size_t j = 0; j < los.size(); j += 997) {
      EXPECT_EQ(los.psi_rad[j], 0.0);
      EXPECT_NEAR(los.los_error_rad[j], std::fabs(a.error_rad[j]), 1e-12);
    }
  }
  // axes = ["pitch"]: the same file is today's single axis (the yaw sections dropped).
  std::string text = gimbal_file_text("two-axis-pitch-only.toml");
  text.replace(text.find("axes = [\"yaw\", \"pitch\"]"), 23, "axes = [\"pitch\"]");
  text = text.substr(0, text.find("[axis.yaw]")) + text.substr(text.find("# The three controllers"));
  const eostab::Scenario pitch_only = eostab::load_scenario_string(text, "pitch-only.toml");
  EXPECT_FALSE(pitch_only.gimbal.two_axis);
  const eostab::ScenarioRun one = eostab::run_scenario(pitch_only, 1);
  for (std::size_t i = 0; i < ref.runs.size(); ++i) expect_same_metrics(ref.runs[i].metrics, one.runs[i].metrics);
}

TEST(GimbalDegenerate, RealismAndLuGreStayBitIdentical) {
  // The per-axis pieces reused from the single axis (LuGre's bristle step,
  // seeded gyro noise, encoder quantization, computation delay, amplifier
  // saturation and PWM) give the single-axis pitch run to the bit.
  const std::vector<std::string> sets = {"duration_s=3",
                                         "seed=7",
                                         "friction.model=lugre",
                                         "friction.static_Nm=0.15",
                                         "sensors.gyro_noise_density_rad_s_rtHz=1e-4",
                                         "sensors.encoder_bits=16",
                                         "simulation.computation_delay_samples=2",
                                         "actuator.saturation_V=5",
                                         "actuator.pwm_bits=10"};
  const eostab::Scenario single =
      eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml", sets);
  const eostab::Scenario two =
      eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/two-axis-pitch-only.toml", sets);
  const eostab::SimResult a = eostab::simulate(single, single.controllers[0]);
  const eostab::GimbalRun b = eostab::run_gimbal(two, two.controllers[0]);
  ASSERT_FALSE(a.diverged) << a.message;
  ASSERT_FALSE(b.diverged) << b.message;
  EXPECT_EQ(a.trace.theta_rad, b.pitch.result.trace.theta_rad);
  EXPECT_EQ(a.trace.u_V, b.pitch.result.trace.u_V);
  EXPECT_EQ(a.trace.d_hat, b.pitch.result.trace.d_hat);
  EXPECT_EQ(a.command.u_tv_V_per_s, b.pitch.result.command.u_tv_V_per_s);
}

// ---- the kinematics against closed forms ------------------------------------------

// Rotation matrices written out independently of the library.
using Mat3 = std::array<std::array<double, 3>, 3>;
Mat3 rz(double a) { return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}}; }
Mat3 ry(double a) { return {{{std::cos(a), 0, std::sin(a)}, {0, 1, 0}, {-std::sin(a), 0, std::cos(a)}}}; }
Vec3 mul_t(const Mat3& m, const Vec3& v) {  // mᵀ v
  return {m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2], m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
          m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2]};
}
// exp([ω]× T) v by Rodrigues' formula.
Vec3 rodrigues(const Vec3& w, double t, const Vec3& v) {
  const double n = std::sqrt(eostab::gimbal::dot(w, w));
  const Vec3 k{w[0] / n, w[1] / n, w[2] / n};
  const double a = n * t;
  const Vec3 kv = eostab::gimbal::cross(k, v);
  const double kd = eostab::gimbal::dot(k, v);
  Vec3 out{};
  for (int i = 0; i < 3; ++i) out[i] = v[i] * std::cos(a) + kv[i] * std::sin(a) + k[i] * kd * (1 - std::cos(a));
  return out;
}

// The state a test integrates: ψ, θ and the attitude, with the simulator's
// functions for the rates (eq. 3-7, 11).
using KinState = std::array<double, 6>;

TEST(GimbalKinematics, LockedGimbalLosRateIsTheBaseRateProjected) {
  const Vec3 w{0.3, -0.2, 0.5};
  const double psi = 0.7, theta = -0.4;
  // ψ̇ = θ̇ = 0: the pitch frame turns with the base, ω_pitch = (R_z(ψ) R_y(θ))ᵀ ω_b (eq. 3-4).
  const Vec3 wp = eostab::gimbal::pitch_frame_rate(eostab::gimbal::yaw_frame_rate(w, psi, 0.0), theta, 0.0);
  const Vec3 expect = mul_t(ry(theta), mul_t(rz(psi), w));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(wp[i], expect[i], 1e-15);
  // The axis rates that lock the joints: the base rate under each axis (eq. 11).
  const eostab::gimbal::KinematicRates k0 = eostab::gimbal::kinematic_rates(w, psi, theta, 0.0, 0.0);
  const eostab::gimbal::KinematicRates k =
      eostab::gimbal::kinematic_rates(w, psi, theta, k0.yaw_base_rad_s, k0.pitch_base_rad_s);
  EXPECT_EQ(k.psi_dot_rad_s, 0.0);
  EXPECT_EQ(k.theta_dot_rad_s, 0.0);
  EXPECT_NEAR(k.gyro_y_rad_s, expect[1], 1e-15);  // the gyros read the projected base rate
  EXPECT_NEAR(k.gyro_z_rad_s, expect[2], 1e-15);
  // Integrated over 2 s, the LOS turns exactly as the base: ℓ(T) = exp([ω_b]× T) ℓ_b.
  const auto f = [&](double, const KinState& s) {
    const Quat q{s[2], s[3], s[4], s[5]};
    const Quat dq = eostab::gimbal::attitude_rate(q, w);
    const eostab::gimbal::KinematicRates kr = eostab::gimbal::kinematic_rates(w, s[0], s[1], k0.yaw_base_rad_s,
                                                                              -std::sin(s[0]) * w[0] + std::cos(s[0]) * w[1]);
    return KinState{kr.psi_dot_rad_s, kr.theta_dot_rad_s, dq[0], dq[1], dq[2], dq[3]};
  };
  KinState s{psi, theta, 1, 0, 0, 0};
  const double h = 1e-3;
  for (int i = 0; i < 2000; ++i) s = eostab::rk4_step(f, i * h, s, h);
  EXPECT_NEAR(s[0], psi, 1e-15);
  EXPECT_NEAR(s[1], theta, 1e-15);
  const Vec3 los = eostab::gimbal::rotate({s[2], s[3], s[4], s[5]}, eostab::gimbal::los_in_base(psi, theta));
  const Vec3 exact = rodrigues(w, 2.0, eostab::gimbal::los_in_base(psi, theta));
  EXPECT_LT(eostab::gimbal::angle_between(los, exact), 1e-11);
}

TEST(GimbalKinematics, APerfectRateLoopHoldsTheLosUnderBaseMotion) {
  // Gyros held at zero (g_y = g_z = 0): ω_p = 0 and ω_y = -tan θ ω_yaw,x. The
  // pitch frame then turns only about the LOS, which stays fixed in inertial
  // space whatever the base does.
  const auto base = [](double t) {
    return Vec3{0.6 * std::sin(2.1 * t), 0.4 * std::sin(3.3 * t + 1.0), 0.5 * std::cos(1.7 * t)};
  };
  const auto f = [&](double t, const KinState& s) {
    const Vec3 w = base(t);
    const double yaw_x = std::cos(s[0]) * w[0] + std::sin(s[0]) * w[1];
    const eostab::gimbal::KinematicRates kr =
        eostab::gimbal::kinematic_rates(w, s[0], s[1], -std::tan(s[1]) * yaw_x, 0.0);
    const Quat dq = eostab::gimbal::attitude_rate({s[2], s[3], s[4], s[5]}, w);
    return KinState{kr.psi_dot_rad_s, kr.theta_dot_rad_s, dq[0], dq[1], dq[2], dq[3]};
  };
  KinState s{0.3, 0.5, 1, 0, 0, 0};
  const Vec3 los0 = eostab::gimbal::los_in_base(s[0], s[1]);
  const double h = 1e-3;
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    s = eostab::rk4_step(f, i * h, s, h);
    const Vec3 los = eostab::gimbal::rotate({s[2], s[3], s[4], s[5]}, eostab::gimbal::los_in_base(s[0], s[1]));
    worst = std::fmax(worst, eostab::gimbal::angle_between(los, los0));
  }
  EXPECT_LT(worst, 1e-10);
  // The joints did move (the base turned under the gimbal by more than 0.1 rad).
  EXPECT_GT(std::fabs(s[0] - 0.3) + std::fabs(s[1] - 0.5), 0.1);
}

TEST(GimbalKinematics, TheYawChannelScalesWithCosTheta) {
  // A yaw joint rate ψ̇ at elevation θ, fixed base: the pitch-frame z gyro reads
  // cos θ ψ̇ and the LOS moves at cos θ |ψ̇| (eq. 4-5); the secant correction
  // gives back ψ̇ (eq. 12).
  for (const double theta : {0.0, 0.5, 1.0, 1.3}) {
    const eostab::gimbal::KinematicRates k = eostab::gimbal::kinematic_rates({0, 0, 0}, 0.2, theta, 0.8, 0.0);
    EXPECT_NEAR(k.gyro_z_rad_s, std::cos(theta) * 0.8, 1e-15);
    EXPECT_NEAR(k.secant_rad_s, 0.8, 1e-15);
    const double dpsi = 1e-6;
    const double moved = eostab::gimbal::angle_between(eostab::gimbal::los_in_base(0.2, theta),
                                                       eostab::gimbal::los_in_base(0.2 + dpsi, theta));
    EXPECT_NEAR(moved / dpsi, std::cos(theta), 1e-9);
  }
}

TEST(GimbalSimulation, AYawStepAtElevationMovesTheLosByCosTheta) {
  // The closed loop: elevation held at θ0 = 60°, azimuth stepped by 0.2 rad on
  // a fixed base. The LOS's great-circle move is cos δ = cos²θ0 cos Δψ + sin²θ0
  // with the simulated joint angles, and the LOS error ends at the joints' own.
  const double theta0 = 1.0471975511965976;  // acos(0.5), as written below
  const std::vector<std::string> sets = {"duration_s=6", "plant.initial_angle_rad=1.0471975511965976",
                                         "reference.offset_rad=1.0471975511965976", "reference.amplitude_rad=0",
                                         "axis.yaw.reference.amplitude_rad=0.2"};
  const eostab::Scenario sc =
      eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/two-axis-pitch-only.toml", sets);
  const eostab::GimbalRun r = eostab::run_gimbal(sc, sc.controllers[2]);  // smc
  ASSERT_FALSE(r.diverged) << r.message;
  const eostab::gimbal::LosTrace& los = r.los;
  const std::size_t last = los.size() - 1;
  const double psi = los.psi_rad[last], theta = los.theta_rad[last];
  EXPECT_NEAR(psi, 0.2, 2e-3);       // the yaw loop settled (fixed base: λ_m = ψ)
  EXPECT_NEAR(theta, theta0, 2e-3);  // the pitch loop held
  const double c = std::cos(theta0);
  const double moved = eostab::gimbal::angle_between(eostab::gimbal::los_in_base(0.0, theta0),
                                                     eostab::gimbal::los_in_base(psi, theta));
  const double expect_moved =
      std::acos(std::cos(theta0) * std::cos(theta) * std::cos(psi) + std::sin(theta0) * std::sin(theta));
  EXPECT_NEAR(moved, expect_moved, 1e-9);
  EXPECT_NEAR(moved / 0.2, c, 0.02);  // half the azimuth step at 60° elevation
  // The yaw channel's trace is the azimuth (eq. 13: λ_m = ψ on a fixed base).
  EXPECT_NEAR(r.yaw.result.trace.theta_rad[last], psi, 1e-12);
  // The LOS error against the command (azimuth 0.2, elevation θ0), eq. 9.
  EXPECT_NEAR(los.los_error_rad[last],
              eostab::gimbal::angle_between(eostab::gimbal::los_in_base(psi, theta),
                                            eostab::gimbal::los_command(0.2, theta0)),
              1e-15);
}

TEST(GimbalSimulation, BaseMotionUnderAStabilisedLosIsRejected) {
  // The shipped two-axis scenario, shortened: a UAV's body rates of up to
  // 0.2 rad/s turn the base (and so the joints) by ~0.1 rad, and the
  // stabilised LOS stays within 10 µrad of the command after the transient
  // (the paper's i-nftsmc on both axes: 0.34 µrad measured).
  const eostab::Scenario sc =
      eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/two-axis.toml", {"duration_s=8", "metrics.transient_s=4"});
  const eostab::GimbalRun r = eostab::run_gimbal(sc, sc.controllers[0]);
  ASSERT_FALSE(r.diverged) << r.message;
  EXPECT_LT(r.los_metrics.los_max_error_rad, 1e-5);
  EXPECT_GT(r.los_metrics.los_max_error_rad, 0.0);
  EXPECT_LE(r.los_metrics.los_rms_error_rad, r.los_metrics.los_max_error_rad);
  EXPECT_LE(r.los_metrics.los_jitter_rms_rad, r.los_metrics.los_rms_error_rad + 1e-15);
  // The joints moved against the base: the LOS did not simply ride with it.
  double joint_span = 0.0;
  for (std::size_t j = 4000; j < r.los.size(); ++j) joint_span = std::fmax(joint_span, std::fabs(r.los.psi_rad[j] - 0.5));
  EXPECT_GT(joint_span, 0.02);
}

// ---- the metrics -----------------------------------------------------------------

TEST(GimbalMetrics, LosMetricsByHand) {
  eostab::gimbal::LosTrace tr;
  // after transient 1 s: errors 3, 4 (sky (3,0), (0,4)); before it a 100 that must not count.
  tr.t_s = {0.5, 1.0, 2.0};
  tr.los_error_rad = {100.0, 3.0, 4.0};
  tr.az_error_rad = {100.0, 3.0, 0.0};
  tr.el_error_rad = {0.0, 0.0, 4.0};
  const eostab::gimbal::LosMetrics m = eostab::gimbal::los_metrics(tr, 1.0);
  EXPECT_DOUBLE_EQ(m.los_rms_error_rad, std::sqrt((9.0 + 16.0) / 2.0));
  EXPECT_EQ(m.los_max_error_rad, 4.0);
  // mean sky error (1.5, 2); deviations (1.5, -2), (-1.5, 2): |d|² = 6.25 each.
  EXPECT_DOUBLE_EQ(m.los_jitter_rms_rad, 2.5);
  EXPECT_TRUE(std::isnan(eostab::gimbal::los_metrics(tr, 5.0).los_rms_error_rad));
}

// ---- the scenario format -----------------------------------------------------------

const char* kGimbalBase = R"(name = "g"
duration_s = 1.0
[gimbal]
axes = ["yaw", "pitch"]
[axis.yaw]
inertia_kg_m2 = 0.3
[[controller]]
type = "pid"
angle_kp = 10.0
)";

TEST(GimbalScenario, PerAxisGainsAndTheYawModel) {
  const eostab::Scenario sc = eostab::load_scenario_string(
      std::string(kGimbalBase) + "[controller.yaw]\nangle_kp = 20.0\n", "g.toml", {"controller.pid.pitch.angle_kp=5"});
  ASSERT_TRUE(sc.gimbal.two_axis);
  EXPECT_EQ(sc.controllers[0].yaw_params.pid.angle_kp, 20.0);
  EXPECT_EQ(sc.controllers[0].params.pid.angle_kp, 5.0);
  // The yaw law uses the yaw axis's nominal model: b = Ku Km / (J R) with J = 0.3.
  EXPECT_DOUBLE_EQ(sc.controllers[0].yaw_params.model.b_rad_s2_per_V, 11.0 * 6.0 / (0.3 * 7.77));
  EXPECT_DOUBLE_EQ(sc.controllers[0].params.model.b_rad_s2_per_V, 11.0 * 6.0 / (0.6 * 7.77));
}

TEST(GimbalScenario, ABodyRateFileFillsPQR) {
  eostab::BaseProfile p, q, r;
  eostab::parse_body_rate_csv("# x\nt_s,p_rad_s,q_rad_s,r_rad_s\n0,1,2,3\n0.5,4,5,6\n", "b.csv", p, q, r);
  EXPECT_EQ(p.t_s, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(p.rate_rad_s, (std::vector<double>{1.0, 4.0}));
  EXPECT_EQ(q.rate_rad_s, (std::vector<double>{2.0, 5.0}));
  EXPECT_EQ(r.rate_rad_s, (std::vector<double>{3.0, 6.0}));
  try {
    eostab::parse_body_rate_csv("t_s,p_rad_s,q_rad_s,r_rad_s\n0,1,2\n", "b.csv", p, q, r);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "b.csv:2: expected four finite numbers t_s,p_rad_s,q_rad_s,r_rad_s (got \"0,1,2\")");
  }
}

TEST(GimbalScenario, LocatedOneLineErrors) {
  std::string bad_axes = kGimbalBase;
  bad_axes.replace(bad_axes.find("[\"yaw\", \"pitch\"]"), 16, "[\"roll\"]");
  EXPECT_EQ(gimbal_error_of(bad_axes),
            "g.toml:4:8: gimbal.axes: expected [\"yaw\", \"pitch\"] (outer to inner) or [\"pitch\"] (got [\"roll\"])");
  EXPECT_EQ(gimbal_error_of(std::string(kGimbalBase) + "[gimbal.x]\n").find("g.toml:"), 0u);
  const std::string rigid = std::string(kGimbalBase).replace(std::string(kGimbalBase).find("[axis.yaw]"), 0,
                                                             "coupling = \"rigid-body\"\n");
  EXPECT_NE(gimbal_error_of(rigid).find("gimbal.coupling: \"rigid-body\""), std::string::npos) << gimbal_error_of(rigid);
  EXPECT_EQ(gimbal_error_of("name = \"g\"\nduration_s = 1.0\n[axis.yaw]\n[[controller]]\ntype = \"pid\"\n"),
            "g.toml:3:1: axis.yaw: a yaw axis needs [gimbal] axes = [\"yaw\", \"pitch\"]");
  // The axis's own sections, read by the single axis's code, located under axis.yaw.
  EXPECT_EQ(gimbal_error_of(std::string(kGimbalBase) + "[axis.yaw.friction]\nmodel = \"dry\"\n"),
            "g.toml:11:9: axis.yaw.friction.model: expected one of: none, coulomb-viscous, stribeck, lugre (got \"dry\")");
  EXPECT_EQ(gimbal_error_of("name = \"g\"\nduration_s = 1.0\n[[controller]]\ntype = \"pid\"\n[controller.yaw]\nangle_kp = 1.0\n")
                .find("g.toml:5:1: controller.pid.yaw: per-axis gains need a two-axis gimbal"),
            0u);
  EXPECT_NE(gimbal_error_of(std::string(kGimbalBase) + "[plant]\ninput_delay_s = 0.001\n").find("plant.input_delay_s: a plant input delay is not supported"),
            std::string::npos);
}

TEST(GimbalScenario, EnginesOfOneAxisRefuseTwoAxes) {
  const eostab::Scenario sc = eostab::load_scenario_string(kGimbalBase, "g.toml");
  try {
    eostab::require_single_axis(sc, "eostab freq");
    ADD_FAILURE() << "no error";
  } catch (const eostab::ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "g.toml: gimbal.axes: eostab freq takes single-axis scenarios only, and this is a two-axis gimbal (axes = "
              "[\"yaw\", \"pitch\"]): `eostab run` takes it; the other engines do not yet (docs/two-axis.md)");
  }
  // Every engine that simulates one axis goes through simulate(): it refuses too.
  EXPECT_THROW((void)eostab::simulate(sc, sc.controllers[0]), eostab::ScenarioError);
  EXPECT_THROW((void)eostab::run_scenario(sc, 1), eostab::ScenarioError);
}

}  // namespace
