// The bare loop of bench/bare_loop.hpp (issue 26, item 4) is the yardstick of
// bench/bench_bare.cpp: an independent implementation of the plant, the NDOB
// and the I-NFTSMC, sharing no code with the library. Its output must be the
// simulator's, to the bit, on the paper's sine and step-disturbed scenarios:
// then the time the simulator spends above it is overhead, not other math.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bare_loop_scenario.hpp"
#include "eostab/sim/simulator.hpp"

using namespace eostab;

namespace {

struct BareRun {
  bare::BareResult end;
  std::vector<double> theta, err, u;
};

template <bare::BarePowers kPowers>
BareRun run_bare_loop(const Scenario& sc, const ControllerSpec& spec) {
  const bare::BareParams p = bare::params_from(sc, spec);
  BareRun out;
  const auto cap = static_cast<std::size_t>(p.n / p.r + 2);
  out.theta.resize(cap);
  out.err.resize(cap);
  out.u.resize(cap);
  out.end = bare::bare_loop<kPowers>(p, out.theta.data(), out.err.data(), out.u.data());
  return out;
}

const ControllerSpec& i_nftsmc_of(const Scenario& sc) {
  for (const ControllerSpec& c : sc.controllers)
    if (c.type == "i-nftsmc") return c;
  throw std::runtime_error("no i-nftsmc in " + sc.name);
}

/// Every logged θ, e and u, and the count, equal to the bit (tolerance 0).
void expect_bit_identical(const BareRun& b, const SimResult& r) {
  ASSERT_EQ(static_cast<std::size_t>(b.end.logged), r.trace.size());
  std::size_t first_diff = r.trace.size();
  for (std::size_t j = 0; j < r.trace.size(); ++j) {
    if (b.theta[j] != r.trace.theta_rad[j] || b.err[j] != r.trace.error_rad[j] || b.u[j] != r.trace.u_V[j]) {
      first_diff = j;
      break;
    }
  }
  ASSERT_EQ(first_diff, r.trace.size()) << "first differing sample at t = " << r.trace.t_s[first_diff]
                                        << " s: theta " << b.theta[first_diff] << " vs "
                                        << r.trace.theta_rad[first_diff] << ", u " << b.u[first_diff] << " vs "
                                        << r.trace.u_V[first_diff];
}

}  // namespace

// The simulator's law takes its fractional powers as roots and products
// (issue 26, item 5; core::nftsmc_powers): the bare loop's BarePowers::kRoots form,
// written on its own there, must give the same bits.
namespace {

/// The scenario's I-NFTSMC run by the simulator and by the bare loop: the same
/// bits at every logged sample and at the end; the run's last sample time.
double bare_loop_against_the_simulator(const std::string& file) {
  const Scenario sc = load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/" + file);
  const ControllerSpec& spec = i_nftsmc_of(sc);
  const SimResult r = simulate(sc, spec);
  EXPECT_FALSE(r.diverged);
  const BareRun b = run_bare_loop<bare::BarePowers::kRoots>(sc, spec);
  expect_bit_identical(b, r);
  if (r.trace.t_s.empty()) return 0.0;
  EXPECT_EQ(b.end.theta, r.trace.theta_rad.back());
  EXPECT_EQ(b.end.omega, r.trace.omega_rad_s.back());
  return r.trace.t_s.back();
}

}  // namespace

TEST(BareLoop, IsTheSimulatorToTheBitOnTheSineScenario) {
  EXPECT_EQ(bare_loop_against_the_simulator("sine-disturbed.toml"), 20.0);  // the last sample at t = 20 s
}

TEST(BareLoop, IsTheSimulatorToTheBitOnTheStepDisturbedScenario) {
  EXPECT_EQ(bare_loop_against_the_simulator("step-disturbed.toml"), 10.0);
}

// The bench's scenario: the sine one over 200 s (2,000,001 steps), as in the
// issue's table. Still the same bits at the end.
TEST(BareLoop, IsTheSimulatorToTheBitOverTwoHundredSeconds) {
  const Scenario sc =
      load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml", {"duration_s=200"});
  const ControllerSpec& spec = i_nftsmc_of(sc);
  const SimResult r = simulate(sc, spec);
  const BareRun b = run_bare_loop<bare::BarePowers::kRoots>(sc, spec);
  expect_bit_identical(b, r);
}

// What the loop does not cover is refused, never run as other math.
TEST(BareLoop, RefusesWhatItDoesNotImplement) {
  const Scenario sc = load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml");
  for (const ControllerSpec& c : sc.controllers) {
    if (c.type != "i-nftsmc") {
      EXPECT_THROW((void)bare::params_from(sc, c), std::invalid_argument) << c.type;
    }
  }
  const Scenario plain = load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml",
                                            {"friction.model=none"});
  EXPECT_THROW((void)bare::params_from(plain, i_nftsmc_of(plain)), std::invalid_argument);
}

// What item 5 changed, recorded: the law's powers as roots and products instead
// of std::pow move the I-NFTSMC traces by round-off only. The two forms of the
// bare loop (the old std::pow one and the simulator's) on both scenarios: θ
// within 1e-12 rad at every logged sample, and the RMS error after the 5 s
// transient within 1e-9 relative (measured: 3.6e-12 at most, docs/performance.md).
// The sign switching makes u differ by whole switching steps at the ticks where
// s is within round-off of 0, so u is compared through θ only.
TEST(BareLoop, RootsInsteadOfPowMoveTheTracesByRoundOffOnly) {
  for (const char* file : {"/sine-disturbed.toml", "/step-disturbed.toml"}) {
    const Scenario sc = load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + file);
    const ControllerSpec& spec = i_nftsmc_of(sc);
    const BareRun roots = run_bare_loop<bare::BarePowers::kRoots>(sc, spec);
    const BareRun pow = run_bare_loop<bare::BarePowers::kPow>(sc, spec);
    ASSERT_EQ(roots.end.logged, pow.end.logged);
    double max_dtheta = 0.0, ss_roots = 0.0, ss_pow = 0.0;
    const std::int64_t r = bare::params_from(sc, spec).r;
    for (std::int64_t j = 0; j < roots.end.logged; ++j) {
      const auto k = static_cast<std::size_t>(j);
      max_dtheta = std::max(max_dtheta, std::fabs(roots.theta[k] - pow.theta[k]));
      if (static_cast<double>(j * r) * sc.simulation.dt_s >= sc.metrics.transient_s) {
        ss_roots += roots.err[k] * roots.err[k];
        ss_pow += pow.err[k] * pow.err[k];
      }
    }
    EXPECT_LE(max_dtheta, 1e-12) << file;
    EXPECT_GT(ss_pow, 0.0) << file;
    EXPECT_LE(std::fabs(std::sqrt(ss_roots) - std::sqrt(ss_pow)) / std::sqrt(ss_pow), 1e-9) << file;
  }
}
