// The batch engine's accuracy policy with libmvec's vector math (docs/batch.md):
//  * no switching decision (tanh switching, smooth friction): each RMS-type
//    metric within 1e-9 relative of the scalar engine's, settling within one
//    control period;
//  * the paper's sign switching, whose decisions flip on ulp differences: the
//    same distribution over a small sweep, by a two-sample Kolmogorov-Smirnov
//    test (the function below, checked against closed forms first).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/batch.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab {
namespace {

/// Two-sample Kolmogorov-Smirnov statistic D = sup_x |F_a(x) - F_b(x)| of
/// finite samples (NaN if one is not: it has no place in a CDF).
double ks_statistic(std::vector<double> a, std::vector<double> b) {
  for (const std::vector<double>* v : {&a, &b})
    for (double x : *v)
      if (!std::isfinite(x)) return std::nan("");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;  // both CDFs just past x (ties step together)
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::fabs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  return d;
}

/// Q_KS(λ) = 2 Σ_{k>=1} (-1)^(k-1) e^(-2 k² λ²), the asymptotic P(D > observed)
/// (1 for λ < 0.2, where the series converges slowly and the value is 1 to 1e-9).
double ks_q(double lambda) {
  if (lambda < 0.2) return 1.0;
  double sum = 0.0;
  for (int k = 1; k <= 100; ++k) sum += (k % 2 == 1 ? 2.0 : -2.0) * std::exp(-2.0 * k * k * lambda * lambda);
  return std::clamp(sum, 0.0, 1.0);
}

/// The p-value of D for samples of na and nb values: Q_KS((√n + 0.12 + 0.11/√n) D),
/// n = na nb / (na + nb) (Stephens' small-sample correction).
double ks_p_value(double d, std::size_t na, std::size_t nb) {
  const double n = static_cast<double>(na) * static_cast<double>(nb) / static_cast<double>(na + nb);
  const double rn = std::sqrt(n);
  return ks_q((rn + 0.12 + 0.11 / rn) * d);
}

TEST(BatchAccuracy, KolmogorovSmirnovClosedForms) {
  EXPECT_EQ(ks_statistic({1, 2, 3}, {1, 2, 3}), 0.0);
  EXPECT_EQ(ks_statistic({1, 2}, {3, 4, 5}), 1.0);
  // F_a steps at 1, 2, 3; F_b at 2.5, 4: at x = 2, 2/3 against 0.
  EXPECT_DOUBLE_EQ(ks_statistic({1, 2, 3}, {2.5, 4}), 2.0 / 3.0);
  // The Kolmogorov distribution: P(K > 1) = 0.2699996717, P(K > 1.36) = 0.0494858768 (5 % point 1.358).
  EXPECT_NEAR(ks_q(1.0), 0.26999967167735456, 1e-12);
  EXPECT_NEAR(ks_q(1.36), 0.049485876755377876, 1e-12);
  EXPECT_NEAR(ks_q(0.5), 0.9639452436648751, 1e-12);
  EXPECT_EQ(ks_p_value(0.0, 10, 10), 1.0);
  EXPECT_TRUE(std::isnan(ks_statistic({1, std::nan("")}, {1, 2})));
}

std::vector<std::string> accuracy_lane(int i, std::vector<std::string> base) {
  base.push_back("plant.actual.inertia_kg_m2=" + std::to_string(0.48 + 0.017 * i));
  base.push_back("plant.actual.torque_constant_Nm_per_A=" + std::to_string(5.4 + 0.05 * i));
  base.push_back("plant.actual.amplifier_gain=" + std::to_string(10.0 + 0.09 * i));
  base.push_back("seed=" + std::to_string(7 + i));
  return base;
}

struct EnginePair {
  std::vector<Metrics> batch, scalar;
};

// Every controller of each scenario, once by the batch engine (vector math), once by the scalar one.
EnginePair accuracy_runs(const std::vector<Scenario>& scs) {
  EnginePair out;
  std::vector<BatchLane> lanes;
  for (const Scenario& sc : scs)
    for (std::size_t c = 0; c < sc.controllers.size(); ++c) lanes.push_back({&sc, c});
  std::vector<SimResult> res;
  const std::vector<LaneEngine> eng = simulate_lanes(lanes, res, BatchMath::kVector);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    EXPECT_TRUE(eng[i].batch) << eng[i].reason;
    const Scenario& sc = *lanes[i].scenario;
    out.batch.push_back(compute_metrics(res[i], metrics_options(sc)));
    out.scalar.push_back(compute_metrics(simulate(sc, sc.controllers[lanes[i].controller]), metrics_options(sc)));
  }
  return out;
}

double rel_diff(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

TEST(BatchAccuracy, WithoutSwitchingDecisionsTheMetricsAgreeTo1e9) {
  // The robustness sweep's loop (1 kHz control, gyro noise, tanh friction),
  // every law with tanh switching: no decision depends on the last ulp.
  const std::string sw = "tanh";
  std::vector<Scenario> scs;
  for (int i = 0; i < 8; ++i)
    scs.push_back(load_scenario_file(
        std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml",
        accuracy_lane(i, {"duration_s=6", "simulation.control_period_s=1e-3",
                          "sensors.gyro_noise_density_rad_s_rtHz=1e-4", "controller.i-nftsmc.switching=" + sw,
                          "controller.nftsmc-fixed.switching=" + sw, "controller.smc.switching=" + sw})));
  const EnginePair p = accuracy_runs(scs);
  double worst = 0.0;
  for (std::size_t i = 0; i < p.batch.size(); ++i) {
    const Metrics &b = p.batch[i], &s = p.scalar[i];
    for (const auto& [x, y] : {std::pair{b.rms_error_rad, s.rms_error_rad},
                               {b.iae, s.iae},
                               {b.ise, s.ise},
                               {b.control_rms_V, s.control_rms_V},
                               {b.max_abs_error_rad, s.max_abs_error_rad},
                               {*b.u_hf_rms_V, *s.u_hf_rms_V},
                               {*b.u_tv_V_per_s, *s.u_tv_V_per_s}}) {
      EXPECT_LE(rel_diff(x, y), 1e-9) << "lane " << i;
      worst = std::max(worst, rel_diff(x, y));
    }
  }
  EXPECT_GT(worst, 0.0);  // vector math is not the scalar libm: the test sees a difference to bound
  std::printf("[ batch ] tanh switching: worst relative metric difference %.3g\n", worst);
}

TEST(BatchAccuracy, SettlingWithinOneControlPeriod) {
  std::vector<Scenario> scs;
  for (int i = 0; i < 4; ++i)
    scs.push_back(load_scenario_file(
        std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml",
        accuracy_lane(i, {"controller.i-nftsmc.switching=tanh", "controller.nftsmc-fixed.switching=tanh",
                          "controller.smc.switching=tanh"})));
  const EnginePair p = accuracy_runs(scs);
  const double period = scs[0].simulation.control_period_s;
  for (std::size_t i = 0; i < p.batch.size(); ++i) {
    ASSERT_TRUE(p.batch[i].settling_time_s.has_value() && p.scalar[i].settling_time_s.has_value());
    EXPECT_LE(std::fabs(*p.batch[i].settling_time_s - *p.scalar[i].settling_time_s), period) << "lane " << i;
    EXPECT_LE(rel_diff(p.batch[i].iae, p.scalar[i].iae), 1e-9) << "lane " << i;
  }
}

TEST(BatchAccuracy, SignSwitchingHasTheSameDistribution) {
  // The paper's sign switching at the robustness sweep's settings: decisions
  // can flip on ulp differences, so each metric's distribution over 16 runs is
  // compared (KS, p > 0.05), and the per-run differences are printed.
  std::vector<Scenario> scs;
  for (int i = 0; i < 16; ++i)
    scs.push_back(load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml",
                                     accuracy_lane(i, {"duration_s=6", "simulation.control_period_s=1e-3",
                                                       "sensors.gyro_noise_density_rad_s_rtHz=1e-4"})));
  const EnginePair p = accuracy_runs(scs);
  const std::size_t per = scs[0].controllers.size();
  for (std::size_t c = 0; c < per; ++c) {
    for (int metric = 0; metric < 3; ++metric) {
      std::vector<double> a, b;
      double worst = 0.0;
      for (std::size_t i = c; i < p.batch.size(); i += per) {
        const Metrics &x = p.batch[i], &y = p.scalar[i];
        const double va = metric == 0 ? x.rms_error_rad : (metric == 1 ? x.control_rms_V : *x.u_tv_V_per_s);
        const double vb = metric == 0 ? y.rms_error_rad : (metric == 1 ? y.control_rms_V : *y.u_tv_V_per_s);
        a.push_back(va);
        b.push_back(vb);
        worst = std::max(worst, rel_diff(va, vb));
      }
      const double d = ks_statistic(a, b);
      EXPECT_GT(ks_p_value(d, a.size(), b.size()), 0.05) << "controller " << c << " metric " << metric;
      std::printf("[ batch ] sign switching, controller %zu metric %d: KS D = %.3g, worst relative difference %.3g\n",
                  c, metric, d, worst);
    }
  }
}

}  // namespace
}  // namespace eostab
