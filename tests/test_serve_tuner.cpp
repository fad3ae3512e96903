// eostab serve, issue 24 items 2 and 4: the page's display fields, which keys
// apply, the derived a and b (eostab/serve/api.hpp), and the response /
// robustness tuner (eostab/serve/tuner.hpp), against closed forms.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <string>

#include "cli_harness.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/serve/api.hpp"
#include "eostab/serve/tuner.hpp"

namespace {

using nlohmann::json;
using TunerCx = std::complex<double>;

/// The sine scenario of the paper (Coulomb-viscous friction, 3 controllers).
std::string tuner_sine() { return eostab::testing::shipped_scenario("sine-disturbed.toml"); }

/// The parameter `set` of /api/parameters, or null.
json tuner_param(const json& params_answer, const std::string& set) {
  for (const json& g : params_answer["groups"])
    for (const json& p : g["params"])
      if (p["set"] == set) return p;
  return nullptr;
}

json tuner_group(const json& params_answer, const std::string& id) {
  for (const json& g : params_answer["groups"])
    if (g["id"] == id) return g;
  return nullptr;
}

/// det(sI - A) of a 3x3 real matrix at a complex s (cofactor expansion).
TunerCx tuner_det3(const std::array<std::array<double, 3>, 3>& a, TunerCx s) {
  std::array<std::array<TunerCx, 3>, 3> m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = (i == j ? s : TunerCx(0.0)) - a[i][j];
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

}  // namespace

// ---- display fields, applicability, derived values (item 2) ------------------

TEST(ServeReadable, EveryKeyThePageShowsHasALabelAndTheDeclaredSymbolAndUnit) {
  const json j = eostab::serve::parameters_json({tuner_sine(), "sine-disturbed.toml", {}}, {});
  std::size_t n = 0;
  for (const json& g : j["groups"])
    for (const json& p : g["params"]) {
      ++n;
      // A label of its own, not the raw key (the key stays in the tooltip's "set").
      EXPECT_NE(p["label"], p["key"]) << p["set"];
      EXPECT_FALSE(p["label"].get<std::string>().empty()) << p["set"];
    }
  EXPECT_GT(n, 40u);
  const json f = tuner_param(j, "controller.i-nftsmc.F");
  EXPECT_EQ(f["symbol"], "F");
  EXPECT_EQ(f["label"], "initial switching gain");
  EXPECT_EQ(f["unit"], "rad/s²");
  const json r = tuner_param(j, "plant.resistance_ohm");
  EXPECT_EQ(r["symbol"], "R");
  EXPECT_EQ(r["label"], "armature resistance");
  EXPECT_EQ(r["unit"], "ohm");
  // From the one declaration: the same fields as the key table.
  const eostab::schema::Param* tc = eostab::schema::find(eostab::schema::section("friction"), "coulomb_Nm");
  ASSERT_NE(tc, nullptr);
  EXPECT_EQ(tuner_param(j, "friction.coulomb_Nm")["label"], tc->label);
  EXPECT_EQ(tc->symbol, "T_c");
}

TEST(ServeReadable, LuGreKeysDoNotApplyUnderCoulombViscousFrictionAndFollowTheModelChoice) {
  const json j = eostab::serve::parameters_json({tuner_sine(), "sine-disturbed.toml", {}}, {});
  // model = "coulomb-viscous" in the file
  for (const char* k : {"lugre_stiffness_Nm_per_rad", "lugre_damping_Nm_s_per_rad", "static_Nm", "stribeck_velocity_rad_s"})
    EXPECT_FALSE(tuner_param(j, std::string("friction.") + k)["applies"]) << k;
  for (const char* k : {"coulomb_Nm", "viscous_Nm_s_per_rad", "smoothing_rad_s"})
    EXPECT_TRUE(tuner_param(j, std::string("friction.") + k)["applies"]) << k;
  const json lugre = tuner_param(j, "friction.lugre_stiffness_Nm_per_rad");
  EXPECT_EQ(lugre["applies_if"], (json{{"set", "friction.model"}, {"values", {"lugre"}}}));
  // The controllers' own conditional keys: φ with sign switching, the re-arm levels with from-start.
  EXPECT_FALSE(tuner_param(j, "controller.i-nftsmc.boundary_layer")["applies"]);
  EXPECT_EQ(tuner_param(j, "controller.i-nftsmc.boundary_layer")["applies_if"]["set"], "controller.i-nftsmc.switching");
  EXPECT_FALSE(tuner_param(j, "controller.i-nftsmc.rearm_surface")["applies"]);
  EXPECT_TRUE(tuner_param(j, "controller.i-nftsmc.observer_gain")["applies"]);
  // The file's text decides: LuGre friction makes them apply and Coulomb-viscous's φ not.
  std::string text = tuner_sine();
  const std::string from = "model = \"coulomb-viscous\"";
  text.replace(text.find(from), from.size(), "model = \"lugre\"\nstatic_Nm = 0.2");
  const json l = eostab::serve::parameters_json({text, "lugre.toml", {}}, {});
  EXPECT_TRUE(tuner_param(l, "friction.lugre_stiffness_Nm_per_rad")["applies"]);
  EXPECT_TRUE(tuner_param(l, "friction.static_Nm")["applies"]);
  EXPECT_FALSE(tuner_param(l, "friction.smoothing_rad_s")["applies"]);
}

TEST(ServeReadable, TheModelsAAndBAreShownDerivedWithTheSimulatorsValues) {
  const json j = eostab::serve::parameters_json({tuner_sine(), "sine-disturbed.toml", {}}, {});
  const json a = tuner_param(j, "plant.a_per_s");
  const json b = tuner_param(j, "plant.b_rad_s2_per_V");
  EXPECT_TRUE(a["derived"]);
  EXPECT_TRUE(a["read_only"]);
  EXPECT_TRUE(b["read_only"]);
  EXPECT_FALSE(tuner_param(j, "plant.resistance_ohm")["read_only"]);
  // eq. (2) by hand: a = -Km Ce / (J R) = -6 * 1.2 / (0.6 * 7.77), b = Ku Km / (J R) = 11 * 6 / (0.6 * 7.77)
  EXPECT_DOUBLE_EQ(a["value"].get<double>(), -7.2 / 4.662);
  EXPECT_DOUBLE_EQ(b["value"].get<double>(), 66.0 / 4.662);
  EXPECT_EQ(a["derived_from"], "resistance_ohm,torque_constant_Nm_per_A,back_emf_V_s_per_rad,inertia_kg_m2");
  // With an override of R, the simulator's scenario carries the new a and b.
  const eostab::Scenario sc = eostab::serve::load_checked({tuner_sine(), "s.toml", {"plant.resistance_ohm=3.885"}}, {});
  const json d = eostab::serve::derived_json(sc);
  EXPECT_DOUBLE_EQ(d["plant.a_per_s"].get<double>(), -7.2 / (0.6 * 3.885));
  EXPECT_DOUBLE_EQ(d["plant.b_rad_s2_per_V"].get<double>(), 66.0 / (0.6 * 3.885));
  EXPECT_FALSE(d.contains("plant.actual.a_per_s") && d["plant.actual.a_per_s"] != d["plant.a_per_s"]);
  // An identified model gives a and b: they are editable, R, Km, Ce, Ku do not apply, nothing is derived.
  const std::string direct =
      "name = \"id\"\nduration_s = 0.1\n[plant]\na_per_s = -2.0\nb_rad_s2_per_V = 10.0\n[reference]\ntype = "
      "\"step\"\n[[controller]]\ntype = \"smc\"\n";
  const json k = eostab::serve::parameters_json({direct, "id.toml", {}}, {});
  EXPECT_FALSE(tuner_param(k, "plant.a_per_s")["read_only"]);
  EXPECT_EQ(tuner_param(k, "plant.a_per_s")["value"], -2.0);
  EXPECT_FALSE(tuner_param(k, "plant.resistance_ohm")["applies"]);
  EXPECT_TRUE(eostab::serve::derived_json(eostab::serve::load_checked({direct, "id.toml", {}}, {})).empty());
}

// ---- the tuner (item 4) -----------------------------------------------------

TEST(ServeTuner, PidPlacesThePairOfTheNominalLinearLoopAtOmegaWithDampingZetaAndCancelsA) {
  const eostab::core::Model<double> m{-7.2 / 4.662, 66.0 / 4.662};
  for (const double w : {2.0, 10.0, 40.0})
    for (const double rho : {0.0, 0.4, 1.0}) {
      const eostab::core::PidParams<double> p = eostab::serve::tune_pid({}, m, {w, rho});
      const double zeta = 0.5 + 0.5 * rho;  // (T1)
      EXPECT_EQ(p.angle_ki, 0.0);
      EXPECT_EQ(p.rate_kd, 0.0);
      // The cascade's closed loop (θ_d = 0), states θ, ω, ∫e_ω, written from pid.hpp's equations:
      //   ω_cmd = -kp_θ θ, e_ω = ω_cmd - ω, U = kp_ω e_ω + ki_ω ∫e_ω, ω' = a ω + b U
      const std::array<std::array<double, 3>, 3> A{{
          {0.0, 1.0, 0.0},
          {-m.b_rad_s2_per_V * p.rate_kp * p.angle_kp, m.a_per_s - m.b_rad_s2_per_V * p.rate_kp,
           m.b_rad_s2_per_V * p.rate_ki},
          {-p.angle_kp, -1.0, 0.0},
      }};
      // Its poles: the pair ω (-ζ ± j sqrt(1 - ζ²)) and the cancelled plant pole a.
      const TunerCx pair = w * TunerCx(-zeta, std::sqrt(std::max(0.0, 1.0 - zeta * zeta)));
      const double scale = w * w * w;  // |det| is of the order ω³ away from a root
      EXPECT_LT(std::abs(tuner_det3(A, pair)), 1e-12 * scale) << "ω " << w << " ρ " << rho;
      EXPECT_LT(std::abs(tuner_det3(A, std::conj(pair))), 1e-12 * scale);
      EXPECT_LT(std::abs(tuner_det3(A, TunerCx(m.a_per_s))), 1e-12 * scale);
      EXPECT_GT(std::abs(tuner_det3(A, TunerCx(-w * 1.5))), 1e-3 * scale);  // not a root anywhere
      // and the inverse gives the sliders back
      eostab::core::ControllerParams<double> c;
      c.kind = eostab::core::ControllerKind::kPid;
      c.model = m;
      c.pid = p;
      const eostab::serve::TunerSetting s = eostab::serve::tuner_setting(c);
      EXPECT_NEAR(s.omega_rad_s, w, 1e-12 * w);
      EXPECT_NEAR(s.robustness, rho, 1e-12);
    }
  EXPECT_THROW((void)eostab::serve::tune_pid({}, {0.5, 10.0}, {5.0, 0.5}), eostab::serve::ApiError);  // a > 0
}

TEST(ServeTuner, SmcSurfaceSlopeIsOmegaAndItsNominalErrorHasADoublePoleThere) {
  const eostab::core::Model<double> m{-1.5, 14.0};
  const double w = 7.0;
  eostab::core::SmcParams<double> p = eostab::serve::tune_smc({}, {w, 0.3});
  EXPECT_EQ(p.c_per_s, w);
  EXPECT_EQ(p.reaching_rate_per_s, w);
  p.switching_gain = 0.0;  // the linear part of the law
  // ë = a ė + b U on the nominal plant (θ_d = 0, D = D̂ = 0), U from the core's smc_law.
  const auto e_ddot = [&](double e, double ed) {
    const double s = eostab::core::smc_surface(p.c_per_s, e, ed);
    return m.a_per_s * ed + m.b_rad_s2_per_V * eostab::core::smc_law(p, m, ed, ed, 0.0, 0.0, s);
  };
  // ë = -ω² e - 2ω ė: (p + ω)²
  EXPECT_NEAR(e_ddot(1.0, 0.0), -w * w, 1e-12 * w * w);
  EXPECT_NEAR(e_ddot(0.0, 1.0), -2.0 * w, 1e-12 * w);
  EXPECT_DOUBLE_EQ(eostab::serve::tune_observer({}, {w, 0.3}).gain_per_s, (10.0 - 7.0 * 0.3) * w);  // (T2)
}

TEST(ServeTuner, AdrcBandwidthsAreOmegaAndTheObserverRatio) {
  const eostab::core::AdrcParams<double> p = eostab::serve::tune_adrc({}, {12.0, 1.0});
  EXPECT_EQ(p.omega_c_rad_s, 12.0);
  EXPECT_DOUBLE_EQ(p.omega_o_rad_s, 36.0);  // Gao's 3 ω_c at ρ = 1
  EXPECT_DOUBLE_EQ(eostab::serve::tune_adrc({}, {12.0, 0.0}).omega_o_rad_s, 120.0);  // 10 ω_c at ρ = 0
  EXPECT_EQ(p.b0_scale, 1.0);
}

TEST(ServeTuner, NftsmcSurfaceMovesTheErrorAtOmegaRadPerSecondAtOneRadian) {
  for (const double w : {1.0, 3.87, 25.0}) {
    eostab::core::NftsmcParams<double> p = eostab::serve::tune_nftsmc({}, {w, 0.5});
    EXPECT_EQ(p.alpha, 3.0);
    const auto x = eostab::core::exponents(p);
    // s(e = 1, ė) = 0 solved for ė by bisection on the core's own surface (7): ė = -ω
    double lo = -10.0 * w, hi = 0.0;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (eostab::core::nftsmc_surface(p, x, 1.0, mid) > 0.0 ? hi : lo) = mid;
    }
    EXPECT_NEAR(0.5 * (lo + hi), -w, 1e-9 * w);
    eostab::core::ControllerParams<double> c;
    c.nftsmc = p;
    c.observer = eostab::serve::tune_observer({}, {w, 0.5});
    const eostab::serve::TunerSetting s = eostab::serve::tuner_setting(c);
    EXPECT_NEAR(s.omega_rad_s, w, 1e-12 * w);
    EXPECT_NEAR(s.robustness, 0.5, 1e-12);
  }
}

TEST(ServeTuner, TheRouteAnswersTheOverridesThatLoadToTheMappedGains) {
  const json body{{"scenario", tuner_sine()},
                  {"source", "sine-disturbed.toml"},
                  {"controller", "smc"},
                  {"omega_rad_s", 6.0},
                  {"robustness", 1.0}};
  const json t = eostab::serve::tuner_json(body, {});
  EXPECT_EQ(t["type"], "smc");
  EXPECT_EQ(t["damping"], 1.0);
  EXPECT_EQ(t["observer_ratio"], 3.0);
  std::vector<std::string> ov = t["overrides"].get<std::vector<std::string>>();
  // c = λ = 6, l = 3 * 6 = 18 (the file's c and λ differ, so all three are listed)
  EXPECT_NE(std::find(ov.begin(), ov.end(), "controller.smc.c=6"), ov.end());
  EXPECT_NE(std::find(ov.begin(), ov.end(), "controller.smc.reaching_rate=6"), ov.end());
  EXPECT_NE(std::find(ov.begin(), ov.end(), "controller.smc.observer_gain=18"), ov.end());
  const eostab::Scenario sc = eostab::serve::load_checked({tuner_sine(), "s.toml", ov}, {});
  EXPECT_EQ(sc.controllers[2].params.smc.c_per_s, 6.0);
  EXPECT_EQ(sc.controllers[2].params.observer.gain_per_s, 18.0);
  // /api/parameters starts the sliders at the file's gains: the SMC's c is its ω.
  const json g = tuner_group(eostab::serve::parameters_json({tuner_sine(), "s.toml", {}}, {}), "controller.smc");
  EXPECT_EQ(g["tuner"]["omega_rad_s"], 4.5);  // the file's c = 4.5
  EXPECT_EQ(g["tuner"]["robustness"], 0.0);   // l = 100 > 10 c: the fast end, clamped
  json bad = body;
  bad["robustness"] = 1.5;
  EXPECT_THROW((void)eostab::serve::tuner_json(bad, {}), eostab::serve::ApiError);
  bad = body;
  bad["controller"] = "nope";
  EXPECT_THROW((void)eostab::serve::tuner_json(bad, {}), eostab::serve::ApiError);
}
