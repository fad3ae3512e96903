// Issue 8, class 6 at the library level: a non-finite reference, surface,
// command or observer value is reported by the controller core (Status::flags,
// and the C API's flags), ends the simulation with RunStatus::kNonFinite at the
// time it happened with the signal named, and is never summarized as 0 by the
// metrics or a sweep. (These tests make NaN on purpose: .ci/sanitize.sh runs
// the NonFinite suite without FP traps.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cli_harness.hpp"
#include "eostab/analysis/metrics.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/core/controller.hpp"
#include "eostab/eostab_ctrl.h"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

#include <nlohmann/json.hpp>

namespace {

using namespace eostab;
namespace fs = std::filesystem;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

core::ControllerParams<double> paper_params() {
  core::ControllerParams<double> p;
  p.model = {-1.5444015444, 14.157014157};
  return p;
}

TEST(NonFinite, TheCoreFlagsANonFiniteReferenceAndSendsZeroVolts) {
  core::Controller<double> c;
  ASSERT_TRUE(c.init(paper_params()).ok());
  (void)c.step({0.0, 0.0}, {1.0, 0.0, 0.0}, 1e-4);
  const core::Status<double> st = c.step({0.0, 0.0}, {1.0, 0.0, kNan}, 1e-4);
  EXPECT_NE(st.flags & core::kStatusNonFiniteReference, 0u);
  EXPECT_NE(st.flags & core::kStatusNonFiniteCommand, 0u);  // ẍd enters the law: its command is NaN
  EXPECT_EQ(st.u_V, 0.0);                                    // never NaN to an amplifier
  EXPECT_STREQ(core::status_flag_signal(st.flags), "reference");
}

TEST(NonFinite, TheCoreFlagsAnInfiniteSurface) {
  core::ControllerParams<double> p = paper_params();
  p.nftsmc.alpha = 5e-324;  // e^(g/h)/α overflows for any e != 0
  core::Controller<double> c;
  ASSERT_TRUE(c.init(p).ok());
  const core::Status<double> st = c.step({0.0, 0.0}, {1.0, 0.0, 0.0}, 1e-4);
  EXPECT_EQ(st.s, -kInf);
  EXPECT_NE(st.flags & core::kStatusNonFiniteSurface, 0u);
  EXPECT_EQ(st.u_V, 0.0);
  EXPECT_STREQ(core::status_flag_signal(st.flags), "s");
  // A finite step reports nothing.
  core::Controller<double> ok;
  ASSERT_TRUE(ok.init(paper_params()).ok());
  EXPECT_EQ(ok.step({0.0, 0.0}, {1.0, 0.0, 0.0}, 1e-4).flags, 0u);
}

TEST(NonFinite, TheObserverKeepsItsLastEstimateAndSaysSo) {
  core::Controller<double> c;
  ASSERT_TRUE(c.init(paper_params()).ok());
  (void)c.step({0.0, 0.0}, {1.0, 0.0, 0.0}, 1e-4);
  const core::Status<double> good = c.step({0.0, 0.01}, {1.0, 0.0, 0.0}, 1e-4);
  EXPECT_EQ(good.flags, 0u);
  const core::Status<double> bad = c.step({0.0, kInf}, {1.0, 0.0, 0.0}, 1e-4);
  EXPECT_NE(bad.flags & core::kStatusNonFiniteMeasurement, 0u);
  EXPECT_NE(bad.flags & core::kStatusNonFiniteObserver, 0u);
  EXPECT_EQ(bad.d_hat, good.d_hat);
  EXPECT_TRUE(c.observer().rejected_last());
}

TEST(NonFinite, TheCApiReportsTheFlags) {
  eostab_ctrl_params p;
  ASSERT_EQ(eostab_ctrl_default_params(&p, EOSTAB_CTRL_I_NFTSMC), EOSTAB_CTRL_OK);
  eostab_ctrl ctrl;
  ASSERT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
  eostab_ctrl_status st;
  EXPECT_EQ(eostab_ctrl_step_status(&ctrl, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, &st), st.u_V);
  EXPECT_EQ(st.flags, 0u);
  // x_d = NaN: e and s are NaN; the sign-correct powers and sgn() map NaN to
  // 0, so the law's command stays finite, and the flags are how firmware knows.
  const float u = eostab_ctrl_step_status(&ctrl, 0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, &st);
  EXPECT_TRUE(std::isfinite(u));
  EXPECT_EQ(st.flags, static_cast<unsigned>(EOSTAB_CTRL_FLAG_REFERENCE | EOSTAB_CTRL_FLAG_SURFACE));
  // ẍd = NaN enters the law directly: the command is replaced by 0.
  const float u2 = eostab_ctrl_step_status(&ctrl, 0.0f, 0.0f, 1.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), &st);
  EXPECT_EQ(u2, 0.0f);
  EXPECT_EQ(st.flags, static_cast<unsigned>(EOSTAB_CTRL_FLAG_REFERENCE | EOSTAB_CTRL_FLAG_COMMAND));
}

TEST(NonFinite, TheSimulatorStopsAtTheTimeWithTheSignal) {
  // A sine with ω = 1e308 from t = 0.25 s: ẍd = -A ω² sin(ω τ) = -inf * 0 = NaN at τ = 0.
  const Scenario sc = load_scenario_string(R"(
name = "nf"
duration_s = 1.0
[reference]
type = "sine"
amplitude_rad = 0.1
frequency_rad_s = 1e308
start_time_s = 0.25
[[controller]]
type = "i-nftsmc"
)",
                                           "<test>");
  const SimResult r = simulate(sc, sc.controllers[0]);
  EXPECT_TRUE(r.diverged);  // every failed run, as other code tests it
  EXPECT_EQ(r.status, RunStatus::kNonFinite);
  EXPECT_EQ(r.signal, "reference");
  EXPECT_DOUBLE_EQ(r.diverged_time_s, 0.25);
  EXPECT_EQ(r.message.rfind("controller i-nftsmc failed at t = 0.25 s: non-finite reference (theta_ref = 0", 0), 0u)
      << r.message;
  // The trace holds the finite samples before it: t = 0 .. 0.249 s at 1 ms.
  ASSERT_EQ(r.trace.size(), 250u);
  EXPECT_DOUBLE_EQ(r.trace.t_s.back(), 0.249);
  for (double v : r.trace.error_rad) EXPECT_TRUE(std::isfinite(v));
  EXPECT_STREQ(run_status_name(r.status), "non-finite");
}

TEST(NonFinite, MetricsOfNonFiniteSamplesAreUndefinedNotZero) {
  Trace t;
  for (int i = 0; i < 4; ++i) {
    t.t_s.push_back(i * 0.1);
    t.theta_rad.push_back(0.0);
    t.theta_ref_rad.push_back(i == 2 ? kNan : 0.0);
    t.error_rad.push_back(i == 2 ? kNan : 0.0);
    t.omega_rad_s.push_back(0.0);
    t.u_V.push_back(0.0);
    t.s.push_back(0.0);
    t.d.push_back(0.0);
    t.d_hat.push_back(0.0);
    t.gamma.push_back(0.0);
  }
  MetricsOptions o;
  o.transient_s = 0.0;
  const Metrics m = compute_metrics(t, o);
  EXPECT_EQ(m.non_finite_samples, 1u);
  EXPECT_TRUE(std::isnan(m.max_abs_error_rad));  // before: 0.0, a perfect run
  EXPECT_TRUE(std::isnan(m.rms_error_rad));
  EXPECT_TRUE(std::isnan(m.iae));
  EXPECT_FALSE(m.settling_time_s.has_value());
  // A run that failed before its first sample has no metrics either.
  EXPECT_TRUE(std::isnan(compute_metrics(Trace{}, o).max_abs_error_rad));
}

const char* kSineBase = R"(
name = "base"
duration_s = 0.3
[reference]
type = "sine"
amplitude_rad = 0.1
frequency_rad_s = 0.5
[[controller]]
type = "i-nftsmc"
[[controller]]
type = "smc"
)";

TEST(NonFinite, ASweepListsNonFiniteRunsAndLeavesThemOutOfTheStatistics) {
  const eostab::testing::TempDir d;
  eostab::testing::write_text(d / "base.toml", kSineBase);
  eostab::testing::write_text(d / "sweep.toml", R"([sweep]
name = "nf"
scenario = "base.toml"
mode = "grid"
envelope_points = 0
[[vary]]
key = "reference.frequency_rad_s"
values = [0.5, 1e308, 0.7]
)");
  const sweep::SweepSpec spec = sweep::load_sweep_file((d / "sweep.toml").string());
  sweep::SweepOptions o;
  o.out_dir = (d / "out").string();
  o.jobs = 2;
  o.figures = false;
  o.progress = false;
  (void)sweep::run_sweep(spec, o);
  const nlohmann::json s = nlohmann::json::parse(eostab::testing::read_text(d / "out" / "summary.json"));
  for (const char* c : {"i-nftsmc", "smc"}) {
    EXPECT_EQ(s["controllers"][c]["non_finite_runs"], nlohmann::json::array({1})) << c;
    EXPECT_EQ(s["controllers"][c]["diverged_runs"], nlohmann::json::array({1})) << c;
    // runs 0 and 2 only (IAE: the 0.3 s runs are shorter than the 5 s transient, so their RMS e is undefined)
    EXPECT_EQ(s["controllers"][c]["metrics"]["iae_rad_s"]["n"], 2) << c;
  }
  const std::string md = eostab::testing::read_text(d / "out" / "summary.md");
  EXPECT_NE(md.find("Non-finite (a NaN or infinite reference, surface, command or observer value stopped the run): 1 "
                    "of the 1 failed runs (run 1: signal reference at t = 0 s)"),
            std::string::npos)
      << md;
  // The record of the failed run says why; a good run's record is unchanged.
  const std::string jsonl = eostab::testing::read_text(d / "out" / "results.jsonl");
  const auto lines = eostab::testing::lines_of(jsonl);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(nlohmann::json::parse(lines[1])["controllers"]["smc"]["status"], "non-finite");
  EXPECT_FALSE(nlohmann::json::parse(lines[0])["controllers"]["smc"].contains("status"));
}

TEST(HardeningSweep, ASummaryThatHitsAFullDiskLeavesThePreviousOneUntouched) {
  // The "truncated results.csv renamed into place" case: every stream of the
  // summary is checked, and nothing is published when one fails.
  const eostab::testing::TempDir d;
  eostab::testing::write_text(d / "base.toml", kSineBase);
  eostab::testing::write_text(d / "sweep.toml",
                              "[sweep]\nname = \"s\"\nscenario = \"base.toml\"\nruns = 40\nenvelope_points = 0\n"
                              "[[vary]]\nkey = \"plant.actual.inertia_kg_m2\"\nrelative = 0.1\n");
  const sweep::SweepSpec spec = sweep::load_sweep_file((d / "sweep.toml").string());
  sweep::SweepOptions o;
  o.out_dir = (d / "first").string();
  o.figures = false;
  o.progress = false;
  (void)sweep::run_sweep(spec, o);
  const eostab::testing::TmpfsMount disk(d / "disk", "64k");
  if (!disk.mounted()) GTEST_SKIP() << disk.why();
  fs::create_directories(disk.path() / "out");
  fs::copy_file(d / "first" / "results.jsonl", disk.path() / "out" / "results.jsonl");
  eostab::testing::write_text(disk.path() / "out" / "results.csv", "the previous results\n");
  eostab::testing::write_text(disk.path() / "out" / "summary.json", "{\"previous\": true}\n");
  disk.fill();
  const auto before = eostab::testing::snapshot(disk.path());
  const nlohmann::json man = nlohmann::json::parse(eostab::testing::read_text(d / "first" / "sweep.json"));
  std::string msg;
  try {
    io::OutputTransaction tx((disk.path() / "out").string());
    (void)sweep::summarize(man, (disk.path() / "out" / "results.jsonl").string(), tx, false);
    tx.commit();
  } catch (const OutputError& e) {
    msg = e.what();
  }
  // The summary's first file: results.csv's provenance, staged before results.csv.
  EXPECT_EQ(msg, (disk.path() / "out" / "results.provenance.json").string() + ": write failed: No space left on device");
  EXPECT_EQ(eostab::testing::snapshot(disk.path()), before);
}

}  // namespace
