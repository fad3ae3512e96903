// Beyond the paper: the I-NFTSMC's gain schedule, the NDOB's Q-filter, and
// the divergence-delay bisection (eostab robustness).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "eostab/analysis/robustness.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/core/ndob.hpp"
#include "eostab/core/nftsmc.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

using eostab::core::GainSchedule;
using eostab::core::Measurement;
using eostab::core::Model;
using eostab::core::Nftsmc;
using eostab::core::NftsmcParams;
using eostab::core::Reference;
using eostab::core::Status;

NftsmcParams<double> params(GainSchedule schedule) {
  NftsmcParams<double> p;  // the paper's α, β, g, h, p, q, ε
  p.k_per_s = 1.0;
  p.n_rad_s3 = 0.0;
  p.f_rad_s2 = 4.0;
  p.gain_schedule = schedule;
  return p;
}

/// γ reported at each of `ticks` ticks of T = 1 ms, the reference jumping from 0 to 1 rad at tick 10.
std::vector<double> gammas(GainSchedule schedule, int ticks, double theta = 0.0) {
  Nftsmc<double> c(params(schedule), Model<double>{-1.5, 14.2});
  std::vector<double> g;
  for (int k = 0; k < ticks; ++k) {
    Status<double> st{};
    const Reference<double> r{k >= 10 ? 1.0 : 0.0, 0.0, 0.0};
    (void)c.step(Measurement<double>{theta, 0.0}, r, 1.0, 1e-3, st);
    g.push_back(st.gamma);
  }
  return g;
}

TEST(GainSchedule, FromStartDecaysFromTheFirstTickOnly) {
  // γ_k = F e^(-k k_T) with k = 1/s, T = 1 ms: γ_10 = 4 e^(-0.01) = 3.96020...
  const std::vector<double> g = gammas(GainSchedule::kFromStart, 20);
  EXPECT_EQ(g[0], 4.0);
  EXPECT_NEAR(g[10], 4.0 * std::exp(-0.01), 1e-14);
  EXPECT_NEAR(g[19], 4.0 * std::exp(-0.019), 1e-14);
}

TEST(GainSchedule, OnReferenceChangeRearmsToFAtTheStep) {
  const std::vector<double> g = gammas(GainSchedule::kOnReferenceChange, 20);
  EXPECT_NEAR(g[9], 4.0 * std::exp(-0.009), 1e-14);  // before the step: the paper's law
  EXPECT_EQ(g[10], 4.0);                              // the step's tick: γ = F again
  // then γ' = -kγ: γ_(10+j) = 4 e^(-j T): 4 e^(-0.001) = 3.996002, 4 e^(-0.009) = 3.964161
  EXPECT_NEAR(g[11], 4.0 * std::exp(-0.001), 1e-14);
  EXPECT_NEAR(g[19], 4.0 * std::exp(-0.009), 1e-14);
}

TEST(GainSchedule, OnErrorRearmsOnARisingCrossingOfTheSurface) {
  // θ = 0: s = e = -θ_d (ė = 0); 0 before tick 10, then e = -1, |s| = 1 + 1/3 > 0.1 (e^(5/3)/α).
  const std::vector<double> g = gammas(GainSchedule::kOnError, 20);
  EXPECT_NEAR(g[9], 4.0 * std::exp(-0.009), 1e-14);
  EXPECT_EQ(g[10], 4.0);                              // |s| rose above 0.1: re-armed once
  EXPECT_NEAR(g[15], 4.0 * std::exp(-0.005), 1e-14);  // |s| stays above: no second re-arm
  // Already above at the start: armed from the start (γ_0 = F), no re-arm while it stays above.
  const std::vector<double> h = gammas(GainSchedule::kOnError, 20, 5.0);
  EXPECT_EQ(h[0], 4.0);
  EXPECT_NEAR(h[10], 4.0 * std::exp(-0.01), 1e-14);
}

TEST(GainSchedule, KeysLoadAndTheShippedComparisonFavoursRearming) {
  const eostab::Scenario sc = eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/gain-schedule.toml");
  ASSERT_EQ(sc.controllers.size(), 3u);
  EXPECT_EQ(sc.controllers[0].params.nftsmc.gain_schedule, GainSchedule::kFromStart);
  EXPECT_EQ(sc.controllers[1].params.nftsmc.gain_schedule, GainSchedule::kOnReferenceChange);
  EXPECT_EQ(sc.controllers[2].params.nftsmc.gain_schedule, GainSchedule::kOnError);
  EXPECT_EQ(sc.reference.kind, eostab::ReferenceKind::kSquare);
  // The square reference: steps at 0, 5 and 10 s.
  EXPECT_EQ(sc.reference.at(4.9999).theta_rad, 1.0);
  EXPECT_EQ(sc.reference.at(5.0).theta_rad, 0.0);
  EXPECT_EQ(sc.reference.at(10.0).theta_rad, 1.0);
  const eostab::ScenarioRun run = eostab::run_scenario(sc);
  for (const auto& r : run.runs) ASSERT_FALSE(r.result.diverged) << r.result.message;
  // γ at t = 5 s (the logged sample at the second step): e^(-5) F = 0.02695 for the paper's
  // schedule, F = 4 re-armed on the reference step.
  const auto gamma_at = [&](std::size_t c, double t) {
    const eostab::Trace& tr = run.runs[c].result.trace;
    for (std::size_t i = 0; i < tr.size(); ++i)
      if (tr.t_s[i] >= t - 1e-9) return tr.gamma[i];
    return std::nan("");
  };
  EXPECT_NEAR(gamma_at(0, 5.0), 4.0 * std::exp(-5.0), 1e-9);
  EXPECT_EQ(gamma_at(1, 5.0), 4.0);
  // Re-arming spends the larger gain on the later steps: less error overall.
  EXPECT_LT(run.runs[1].metrics.iae, run.runs[0].metrics.iae);
  // A bad schedule names the key.
  try {
    (void)eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/gain-schedule.toml",
                                     {"controller.on-error.gain_schedule=\"sometimes\""});
    FAIL();
  } catch (const eostab::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("gain_schedule"), std::string::npos) << e.what();
  }
}

TEST(RateFilter, DiscreteStepResponseMatchesItsClosedForm) {
  // x2 steps from 0 to 1 rad/s after the first tick: the Q-filtered rate is
  // 1 - e^(-2π f_Q k T) at tick k (exact ZOH discretisation of 1/(1 + s/ω_Q)).
  eostab::core::NdobParams<double> p;
  p.rate_filter_hz = 20.0;
  eostab::core::Ndob<double> ob(p, Model<double>{-1.5, 14.2});
  const double T = 1e-3;
  (void)ob.update(0.0, T);
  ob.set_applied_command(0.0);
  for (int k = 1; k <= 50; ++k) {
    (void)ob.update(1.0, T);
    ob.set_applied_command(0.0);
    EXPECT_NEAR(ob.state().x2_filtered, 1.0 - std::exp(-2.0 * std::numbers::pi * 20.0 * k * T), 1e-14) << k;
  }
  // k = 8: 1 - e^(-0.32π) = 0.63404...: about one time constant 1/(2π 20 Hz) = 7.96 ms
  EXPECT_NEAR(1.0 - std::exp(-2.0 * std::numbers::pi * 20.0 * 8 * T), 0.634, 1e-3);
}

TEST(RateFilter, FilterOffIsTheUnfilteredObserverAndOnEstimatesAConstantD) {
  // Off (0, the default): bit-identical to the plain NDOB. On: the same Q on x2
  // and u keeps a constant D unbiased: D̂ -> D.
  const Model<double> m{-1.5, 14.2};
  eostab::core::NdobParams<double> off;
  eostab::core::NdobParams<double> on;
  on.rate_filter_hz = 30.0;
  eostab::core::Ndob<double> a(off, m), b(on, m), ref(eostab::core::NdobParams<double>{}, m);
  // Plant x2' = a x2 + b u + D with u = 0.1 V held, D = 0.7, exact over T.
  const double T = 1e-3, u = 0.1, d = 0.7;
  const double phi = std::exp(m.a_per_s * T), gam = std::expm1(m.a_per_s * T) / m.a_per_s;
  double x2 = 0.0;
  double da = 0.0, db = 0.0, dr = 0.0;
  for (int k = 0; k < 3000; ++k) {
    da = a.update(x2, T);
    db = b.update(x2, T);
    dr = ref.update(x2, T);
    a.set_applied_command(u);
    b.set_applied_command(u);
    ref.set_applied_command(u);
    x2 = phi * x2 + gam * (m.b_rad_s2_per_V * u + d);
  }
  EXPECT_EQ(da, dr);
  EXPECT_NEAR(db, d, 1e-9);
}

TEST(DelayBisection, FindsAKnownThresholdInLogarithmicallyManySteps) {
  int it = 0;
  const auto pred = [](std::int64_t n) { return n >= 37; };
  EXPECT_EQ(eostab::bisect_first_true(0, 1000, pred, 40, it), 37);
  EXPECT_LE(it, 10);  // ceil(log2 1000) = 10
  EXPECT_EQ(eostab::bisect_first_true(0, 1, pred, 40, it), 1);  // already a unit bracket
  EXPECT_EQ(it, 0);
  // Bounded: 3 evaluations leave the bracket (0, 1000] at (0 + ..., 125]: the upper end, still true.
  const std::int64_t capped = eostab::bisect_first_true(0, 1000, pred, 3, it);
  EXPECT_EQ(it, 3);
  EXPECT_EQ(capped, 125);
}

TEST(DelayBisection, SimulatorDelayIsTheFirstDivergingOne) {
  // The answer is checked by two independent runs: it fails at the reported
  // delay and holds one integration step below it.
  eostab::Scenario sc = eostab::load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml",
                                                   {"duration_s=6"});
  sc.controllers.resize(1);  // the I-NFTSMC
  eostab::DelaySearchOptions o;
  o.max_delay_s = 0.05;
  o.error_bound_rad = 0.05;
  const std::vector<eostab::DelaySearchResult> res = eostab::divergence_delays(sc, o);
  ASSERT_EQ(res.size(), 1u);
  const eostab::DelaySearchResult& r = res[0];
  ASSERT_TRUE(r.found && !r.diverges_at_zero) << r.why;
  EXPECT_EQ(r.delay_at_divergence_s, static_cast<double>(r.steps) * 1e-4);
  EXPECT_LE(r.runs, 2 + 9);  // 0, max, then ceil(log2 500) = 9 bisection runs
  const auto fails = [&](std::int64_t steps) {
    eostab::SimOptions so;
    so.added_delay_steps = steps;
    const eostab::SimResult s = eostab::simulate(sc, sc.controllers[0], so);
    return s.diverged ||
           !(eostab::compute_metrics(s, eostab::metrics_options(sc)).max_abs_error_rad <= o.error_bound_rad);
  };
  EXPECT_TRUE(fails(r.steps));
  EXPECT_FALSE(fails(r.steps - 1));
}

}  // namespace
