// eostab theory: the sliding-phase integral against a closed form, the
// reaching bound against the simulator over a grid of initial errors (an
// invariant), the paper's implied bound violated where docs/theory.md says,
// the proof's conditions per scenario, and the command's input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "cli_harness.hpp"
#include "eostab/theory/theory.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eostab::theory;
using eostab::testing::run_cli;
using eostab::testing::TempDir;

std::string scenario_path(const std::string& name) { return std::string(EOSTAB_SCENARIO_DIR) + "/" + name; }

// With g/h = 2 and p/q = 2: T = ∫_0^E dx / sqrt(β(x + x²/α)). Put x = α sinh²θ:
// dx = 2α sinhθ coshθ dθ and sqrt(x(1 + x/α)) = √α sinhθ coshθ, so
// T = (2√α/√β) asinh(sqrt(E/α)).
TEST(TheorySliding, IntegralMatchesTheClosedFormOfAHandIntegrableCase) {
  for (const double alpha : {0.5, 3.0, 20.0})
    for (const double beta : {1.0, 5.0})
      for (const double E : {1e-3, 0.1, 1.0, 4.0}) {
        const double exact = 2.0 * std::sqrt(alpha / beta) * std::asinh(std::sqrt(E / alpha));
        EXPECT_NEAR(sliding_time(alpha, beta, 2.0, 2.0, E), exact, 1e-10 * exact) << alpha << " " << beta << " " << E;
        // from 0.5E to E: the difference of the two closed forms
        const double part = exact - 2.0 * std::sqrt(alpha / beta) * std::asinh(std::sqrt(0.5 * E / alpha));
        EXPECT_NEAR(sliding_time(alpha, beta, 2.0, 2.0, E, 0.5 * E), part, 1e-9 * exact);
      }
}

// Without the x^(g/h) term (α → ∞) the integral is ∫_0^E (βx)^(−q/p) dx, the
// closed bound itself: 5^(−5/7) · 1^(2/7) / (2/7) = 3.5 · 5^(−5/7) = 1.1020...
TEST(TheorySliding, BoundIsTheIntegralWithoutTheFastTermAndAboveItOtherwise) {
  EXPECT_NEAR(sliding_time_bound(5.0, 7.0 / 5.0, 1.0), 3.5 * std::pow(5.0, -5.0 / 7.0), 1e-15);
  EXPECT_NEAR(sliding_time(1e15, 5.0, 5.0 / 3.0, 7.0 / 5.0, 1.0), sliding_time_bound(5.0, 7.0 / 5.0, 1.0), 1e-9);
  for (const double E : {1e-3, 0.05, 1.0, 2.0}) {
    const double t = sliding_time(3.0, 5.0, 5.0 / 3.0, 7.0 / 5.0, E);
    EXPECT_GT(t, 0.0);
    EXPECT_LT(t, sliding_time_bound(5.0, 7.0 / 5.0, E));
  }
}

TEST(TheoryReaching, PaperImpliedTimeOfTheUnitStepFromRest) {
  // s(0) = e0 + sig(e0)^(5/3)/3 = −1 − 1/3 = −4/3; |s(0)|/ε = (4/3)/1.5 = 0.8889 s
  ReachingInput in;
  in.e0_rad = -1.0;
  const ReachingBound b = reaching_bound(in);
  EXPECT_DOUBLE_EQ(b.s0, -4.0 / 3.0);
  EXPECT_DOUBLE_EQ(paper_reaching_time(b.s0, 1.5), 8.0 / 9.0);
  ASSERT_TRUE(b.available);
  EXPECT_GT(b.time_s, 5.0 * paper_reaching_time(b.s0, 1.5));
  // halving the RK4 step changes the bound by less than a control period
  ReachingInput fine = in;
  fine.step_s = in.step_s / 2;
  EXPECT_NEAR(reaching_bound(fine).time_s, b.time_s, 1e-4);
}

TEST(TheoryReaching, NoBoundWhenTheGainDoesNotCoverTheObserverError) {
  ReachingInput in;
  in.e0_rad = -1.0;
  in.dtilde0_rad_s2 = 2.0;  // > ε = 1.5, and D̃ decays only at l = 100/s: K − D̄ < 0 at t = 0
  const ReachingBound b = reaching_bound(in);
  EXPECT_FALSE(b.available);
  EXPECT_NE(b.why.find("K(t) > D̄(t)"), std::string::npos) << b.why;
}

// The invariant: at every grid point (and each scenario's own initial state)
// the simulated first time of s = 0 is no later than the bound, within two
// control periods (the sampled loop detects a crossing at the next tick).
TEST(TheoryGrid, ReachingBoundIsNeverViolatedOnTheGrid) {
  struct Run {
    const char* file;
    std::vector<double> grid;
  };
  const Run runs[] = {{"step.toml", TheoryOptions{}.grid_errors_rad},
                      {"step-disturbed.toml", TheoryOptions{}.grid_errors_rad},
                      {"sine-disturbed.toml", {-1.0, -0.2, 0.3, 1.5}}};
  for (const Run& run : runs) {
    TheoryOptions opt;
    opt.grid_errors_rad = run.grid;
    const TheoryResult r = analyse(eostab::testing::shipped_scenario(run.file), scenario_path(run.file), opt);
    ASSERT_EQ(r.controllers.size(), 2u) << run.file;  // i-nftsmc and nftsmc-fixed; smc skipped
    EXPECT_EQ(r.skipped.size(), 1u);
    EXPECT_DOUBLE_EQ(r.tolerance_s, 2e-4);
    for (const ControllerTheory& c : r.controllers) {
      ASSERT_EQ(c.grid.size(), run.grid.size());
      std::vector<const Case*> all{&c.nominal};
      for (const Case& k : c.grid) all.push_back(&k);
      for (const Case* k : all) {
        SCOPED_TRACE(std::string(run.file) + " " + c.name + " e0 = " + std::to_string(k->e0_rad));
        ASSERT_TRUE(k->bound.available) << k->bound.why;
        ASSERT_TRUE(k->reach_sim_s.has_value());
        EXPECT_LE(*k->reach_sim_s, k->bound.time_s + r.tolerance_s);
        EXPECT_TRUE(k->bound_holds);
        // |e_r| is within the bound's |e| bound, so the total bound covers the sliding phase
        EXPECT_LE(std::fabs(k->e_r_rad), k->bound.e_bound_rad + 1e-6);
        // on the surface the simulated slide follows the exact integral to a few control periods
        ASSERT_TRUE(k->sliding_sim_s.has_value());
        EXPECT_NEAR(*k->sliding_sim_s, k->sliding_to_threshold_s, 5e-4);
        EXPECT_LE(k->sliding_exact_s, k->sliding_bound_s);
      }
    }
    EXPECT_EQ(r.violations(), 0u);
  }
}

// docs/theory.md: from rest, |s(0)|/ε is violated at every grid point; on the
// unit step it says 0.889 s where the loop needs 7.02 s.
TEST(TheoryGrid, PaperImpliedBoundIsViolatedFromRest) {
  const TheoryResult r = analyse(eostab::testing::shipped_scenario("step.toml"), scenario_path("step.toml"), TheoryOptions{});
  for (const ControllerTheory& c : r.controllers) {
    EXPECT_NEAR(c.nominal.paper_implied_s, 8.0 / 9.0, 1e-12);
    ASSERT_TRUE(c.nominal.reach_sim_s.has_value());
    EXPECT_GT(*c.nominal.reach_sim_s, 7.0);
    EXPECT_LT(*c.nominal.reach_sim_s, 7.05);
    EXPECT_FALSE(c.nominal.paper_holds);
    for (const Case& k : c.grid) {
      EXPECT_FALSE(k.paper_holds) << k.e0_rad;
      ASSERT_TRUE(k.reach_sim_s.has_value());
      EXPECT_GT(*k.reach_sim_s, 5.0 * k.paper_implied_s) << k.e0_rad;
    }
    // Undisturbed (D̃ = 0) the comparison system is the closed loop itself: the
    // bound is tight, within the sampling tolerance.
    EXPECT_NEAR(c.nominal.bound.time_s, *c.nominal.reach_sim_s, r.tolerance_s);
  }
}

TEST(TheoryConditions, ReportedPerScenario) {
  TheoryOptions opt;
  opt.grid_errors_rad.clear();
  const TheoryResult step = analyse(eostab::testing::shipped_scenario("step.toml"), scenario_path("step.toml"), opt);
  for (const ControllerTheory& c : step.controllers) {
    EXPECT_TRUE(c.conditions.all()) << c.name;
    EXPECT_EQ(c.conditions.dtilde0_rad_s2, 0.0);
    EXPECT_TRUE(c.conditions.d_constant);
    // What the bound rests on: undisturbed, the comparison system is the closed
    // loop itself (so the bound equals the simulated reach, see above).
    EXPECT_TRUE(c.nominal.same_closed_loop) << c.name;
    EXPECT_FALSE(c.nominal.uses_run_ddot) << c.name;
    EXPECT_FALSE(c.nominal.sigma_on) << c.name;  // σ = 0 without a disturbance (shipped threshold)
  }
  const TheoryResult sine = analyse(eostab::testing::shipped_scenario("sine-disturbed.toml"), scenario_path("sine-disturbed.toml"), opt);
  for (const ControllerTheory& c : sine.controllers) {
    EXPECT_FALSE(c.conditions.d_constant) << c.name;  // 0.1 sin(πt) and friction: Ḋ ≠ 0
    // 0.1 sin(πt) alone has |Ḋ| up to 0.1π
    EXPECT_GT(c.conditions.ddot_max_rad_s3, 0.1 * M_PI);
    EXPECT_TRUE(c.conditions.k_le_l);
    EXPECT_TRUE(c.conditions.n_nonnegative);
    EXPECT_FALSE(c.conditions.all());
    // The bound is conditional on the run: its Ḋ_max is the run's up to the reach (<= over the whole run).
    EXPECT_FALSE(c.nominal.same_closed_loop) << c.name;
    EXPECT_TRUE(c.nominal.uses_run_ddot) << c.name;
    EXPECT_GT(c.nominal.ddot_max_used_rad_s3, 0.0);
    EXPECT_LE(c.nominal.ddot_max_used_rad_s3, c.conditions.ddot_max_rad_s3);
    // σ switched on by the observed disturbance for the I-NFTSMC only (the fixed gain has no γ)
    EXPECT_EQ(c.nominal.sigma_on, c.type == "i-nftsmc") << c.name;
    const auto index = static_cast<std::size_t>(&c - sine.controllers.data());
    const nlohmann::json b = theory_json(sine)["controllers"][index]["nominal"]["bound_basis"];
    EXPECT_EQ(b["conditional_on_run_ddot"], true);
    EXPECT_EQ(b["ddot_max_used_rad_s3"].get<double>(), c.nominal.ddot_max_used_rad_s3);
    EXPECT_EQ(b["conditional_on_sigma_switch"], c.nominal.sigma_on);
  }
  // The Markdown says so, per controller.
  EXPECT_NE(theory_markdown(step).find("compares the simulated loop against the same closed loop"), std::string::npos);
  EXPECT_NE(theory_markdown(sine).find("the bound is conditional on this simulated run"), std::string::npos);
  // k > l is reported
  opt.overrides = {"controller.i-nftsmc.k=150"};
  const TheoryResult fast = analyse(eostab::testing::shipped_scenario("step.toml"), scenario_path("step.toml"), opt);
  EXPECT_FALSE(fast.controllers.front().conditions.k_le_l);
}

TEST(TheoryCli, BadInputIsLocatedExitsTwoAndWritesNothing) {
  const TempDir ws;
  const std::string sc = scenario_path("step.toml");
  auto r = run_cli(ws.path(), {"theory", sc, "--errors", "-1,x", "--out", "o"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--errors \"-1,x\": item 2 is not a finite number (got \"x\")"), std::string::npos) << r.err;
  r = run_cli(ws.path(), {"theory", sc, "--format", "yaml", "--out", "o"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--format: expected table or json (got \"yaml\")"), std::string::npos) << r.err;
  r = run_cli(ws.path(), {"theory", sc, "--set", "controller.i-nftsmc.k=-1", "--out", "o"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("k"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(ws / "o"));
  // a good run writes theory.json whose numbers are the library's
  r = run_cli(ws.path(), {"theory", sc, "--errors", "-0.5", "--out", "o", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(eostab::testing::read_text(ws / "o" / "theory.json"));
  EXPECT_EQ(j, nlohmann::json::parse(r.out));
  EXPECT_EQ(j["violations"], 0);
  EXPECT_DOUBLE_EQ(j["controllers"][0]["nominal"]["paper_implied_reaching_s"].get<double>(), 8.0 / 9.0);
}

}  // namespace
