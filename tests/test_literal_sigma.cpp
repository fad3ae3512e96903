// Issue 11: the literal σ(D̂) of eq. (10) as the paper's claims variant. With
// sigma_threshold = 0, σ = 1 for any D̂ != 0; in the undisturbed step the NDOB's
// estimate is round-off (never exactly 0, far below the shipped 1e-3 rad/s²),
// so γ = F e^(-kt) acts and the I-NFTSMC settles in the paper's 2.08 s. The
// shipped threshold runs the same step on ε alone (several seconds slower).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/scenario.hpp"

using namespace eostab;

namespace {

const std::string kStep = std::string(EOSTAB_SCENARIO_DIR) + "/step.toml";

const ControllerRun& inftsmc(const ScenarioRun& run) {
  for (std::size_t i = 0; i < run.scenario.controllers.size(); ++i)
    if (run.scenario.controllers[i].name == "i-nftsmc") return run.runs[i];
  throw std::runtime_error("step.toml has no i-nftsmc");
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// docs/reproduction.md quotes the round-off D̂ the report measures (max |D̂|
/// over the logged samples, as the report's variant table computes it), to two digits.
std::string reproduction_md() {
  std::ifstream in(std::string(EOSTAB_SCENARIO_DIR) + "/../docs/reproduction.md");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string two_digits(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", v);
  return buf;
}

}  // namespace

TEST(LiteralSigma, ReproducesTheUndisturbedTwoPointZeroEightSecondsWithinFivePercent) {
  const ScenarioRun literal = run_scenario(load_scenario_file(kStep, {"controller.i-nftsmc.sigma_threshold=0"}), 1);
  const ControllerRun& r = inftsmc(literal);
  ASSERT_FALSE(r.result.diverged) << r.result.message;
  ASSERT_TRUE(r.metrics.settling_time_s.has_value());
  const double paper_s = 2.08;
  EXPECT_LE(std::abs(*r.metrics.settling_time_s - paper_s), 0.05 * paper_s) << *r.metrics.settling_time_s;
  // Why: the step has no disturbance (D = 0 throughout), yet D̂ is not exactly
  // 0 (round-off of the observer's cancelling terms): σ(D̂) = 1 with the
  // threshold 0, though |D̂| is far below the shipped 1e-3 rad/s².
  // (D itself, the actual plant against the nominal model, is round-off too.)
  EXPECT_LT(max_abs(r.result.trace.d), 1e-12);
  const double d_hat = max_abs(r.result.trace.d_hat);
  EXPECT_GT(d_hat, 0.0);
  EXPECT_LT(d_hat, 1e-9);
  EXPECT_NE(reproduction_md().find("max \\|D̂\\| = " + two_digits(d_hat) + " rad/s² over the logged samples"),
            std::string::npos)
      << "docs/reproduction.md does not quote the measured " << two_digits(d_hat);
  // γ starts at F (eq. 9): the gain that σ = 1 adds to ε.
  EXPECT_EQ(r.result.trace.gamma.front(), literal.scenario.controllers[0].params.nftsmc.f_rad_s2);
}

TEST(LiteralSigma, TheShippedThresholdRunsTheSameStepOnEpsilonAlone) {
  const ScenarioRun shipped = run_scenario(load_scenario_file(kStep), 1);
  const ControllerRun& r = inftsmc(shipped);
  ASSERT_FALSE(r.result.diverged) << r.result.message;
  // σ = 0 at every tick: |D̂| never exceeds the threshold, so the gain is ε.
  EXPECT_LT(max_abs(r.result.trace.d_hat), shipped.scenario.controllers[0].params.nftsmc.sigma_threshold);
  EXPECT_NE(reproduction_md().find("; " + two_digits(max_abs(r.result.trace.d_hat)) + " rad/s² under the shipped threshold"),
            std::string::npos);
  // Slower than the literal reading by far more than the 5 % band.
  ASSERT_TRUE(r.metrics.settling_time_s.has_value());
  EXPECT_GT(*r.metrics.settling_time_s, 1.5 * 2.08);
}
