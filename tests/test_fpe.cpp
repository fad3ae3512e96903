// Floating-point exceptions trapped in the simulation tests.
//
// FE_INVALID (0/0, inf - inf, sqrt(-1), an ordered comparison with NaN) and
// FE_DIVBYZERO raise SIGFPE while a trap is on, so a NaN or an infinity
// produced anywhere on the simulation path kills the test at the faulting
// instruction instead of flowing silently into a metric.
//
// Two ways in:
//  - the Fpe* tests below always trap, over every controller, observer,
//    friction, disturbance and reference type, and over the shipped scenarios;
//  - EOSTAB_TRAP_FPE="Pattern:Pattern-Negative" (gtest filter syntax on "Suite.Test",
//    '*' and '?' wildcards) traps in every matching test of the whole suite;
//    .ci/sanitize.sh sets it for the simulation suites.
// Traps are per thread; threads started while a trap is on inherit it
// (the FP control state is copied by clone()), so run_scenario's workers trap too.
#include <gtest/gtest.h>

#include <fenv.h>
#include <sys/wait.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/run_gimbal.hpp"
#include "eostab/sim/scenario.hpp"

namespace {

constexpr int kTraps = FE_INVALID | FE_DIVBYZERO;

/// Traps FE_INVALID and FE_DIVBYZERO on this thread for its lifetime.
class FpeTrap {
 public:
  FpeTrap() : saved_(fegetexcept()) {
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(kTraps);
  }
  ~FpeTrap() {
    feclearexcept(FE_ALL_EXCEPT);
    fedisableexcept(FE_ALL_EXCEPT);
    if (saved_ > 0) feenableexcept(saved_);
  }
  FpeTrap(const FpeTrap&) = delete;
  FpeTrap& operator=(const FpeTrap&) = delete;

 private:
  int saved_;
};

bool glob(const char* p, const char* s) {
  if (*p == '\0') return *s == '\0';
  if (*p == '*') return glob(p + 1, s) || (*s != '\0' && glob(p, s + 1));
  return *s != '\0' && (*p == '?' || *p == *s) && glob(p + 1, s + 1);
}

/// The env-controlled part: traps in the tests EOSTAB_TRAP_FPE names, in
/// gtest filter syntax: "POSITIVE:POSITIVE-NEGATIVE:NEGATIVE".
class FpeListener : public ::testing::EmptyTestEventListener {
 public:
  explicit FpeListener(const std::string& filter) {
    const std::size_t dash = filter.find('-');
    split(filter.substr(0, dash), positive_);
    if (dash != std::string::npos) split(filter.substr(dash + 1), negative_);
  }
  void OnTestStart(const ::testing::TestInfo& info) override {
    const std::string full = std::string(info.test_suite_name()) + "." + info.name();
    if (!any(positive_, full) || any(negative_, full)) return;
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(kTraps);
    trapping_ = true;
  }
  void OnTestEnd(const ::testing::TestInfo&) override {
    if (!trapping_) return;
    feclearexcept(FE_ALL_EXCEPT);
    fedisableexcept(kTraps);
    trapping_ = false;
  }

 private:
  static void split(const std::string& s, std::vector<std::string>& out) {
    std::stringstream ss(s);
    for (std::string p; std::getline(ss, p, ':');)
      if (!p.empty()) out.push_back(p);
  }
  static bool any(const std::vector<std::string>& patterns, const std::string& name) {
    for (const std::string& p : patterns)
      if (glob(p.c_str(), name.c_str())) return true;
    return false;
  }
  std::vector<std::string> positive_;
  std::vector<std::string> negative_;
  bool trapping_{false};
};

[[maybe_unused]] const bool kListenerInstalled = [] {
  if (const char* env = std::getenv("EOSTAB_TRAP_FPE"); env != nullptr && *env != '\0')
    ::testing::UnitTest::GetInstance()->listeners().Append(new FpeListener(env));
  return true;
}();

// Every controller type and realisation, both observer discretisations, and
// every friction, disturbance and reference type, at 0.3 s.
std::string coverage_scenario(const std::string& friction, const std::string& reference) {
  return R"(name = "fpe"
duration_s = 0.3
[plant]
inertia_kg_m2 = 0.6
[plant.actual]
inertia_kg_m2 = 0.7
resistance_ohm = 8.0
[friction]
model = ")" +
         friction + R"("
coulomb_Nm = 0.05
static_Nm = 0.08
viscous_Nm_s_per_rad = 0.01
)" + reference +
         R"(
[[disturbance]]
type = "sine"
amplitude_rad_s2 = 0.1
frequency_rad_s = 3.14
[[disturbance]]
type = "constant"
value_rad_s2 = 0.05
[[disturbance]]
type = "torque-sine"
amplitude_Nm = 0.02
frequency_rad_s = 6.0
[[disturbance]]
type = "torque-constant"
value_Nm = 0.01
start_time_s = 0.1
[simulation]
dt_s = 1e-4
control_period_s = 2e-4
log_period_s = 1e-3
[metrics]
transient_s = 0.1
[[controller]]
type = "i-nftsmc"
[[controller]]
type = "i-nftsmc"
name = "i-nftsmc-tanh-euler"
switching = "tanh"
observer_discretization = "euler"
output_limit_V = 24.0
[[controller]]
type = "nftsmc-fixed"
switching = "saturation"
[[controller]]
type = "smc"
c = 3.0
reaching_rate = 2.0
[[controller]]
type = "smc"
name = "smc-no-observer"
observer = "none"
[[controller]]
type = "pid"
rate_kd = 0.01
angle_ki = 1.0
rate_limit_rad_s = 2.0
output_limit_V = 24.0
)";
}

void expect_finite_metrics(const eostab::ScenarioRun& run) {
  for (const eostab::ControllerRun& r : run.runs) {
    EXPECT_FALSE(r.result.diverged) << r.result.controller << ": " << r.result.message;
    EXPECT_TRUE(std::isfinite(r.metrics.iae)) << r.result.controller;
    EXPECT_TRUE(std::isfinite(r.metrics.rms_error_rad)) << r.result.controller;
    EXPECT_TRUE(std::isfinite(r.metrics.max_observer_error)) << r.result.controller;
    EXPECT_TRUE(std::isfinite(r.metrics.logged_u_tv_V_per_s)) << r.result.controller;
    EXPECT_TRUE(std::isfinite(r.metrics.u_tv_V_per_s.value_or(std::nan("")))) << r.result.controller;
    EXPECT_TRUE(std::isfinite(r.metrics.u_hf_rms_V.value_or(std::nan("")))) << r.result.controller;
    EXPECT_EQ(r.result.trace.size(), 301u) << r.result.controller;
  }
}

// A trapped FE_INVALID or FE_DIVBYZERO kills the process: with SIGFPE, or
// under AddressSanitizer (which catches SIGFPE) with its "FPE" report and an
// abort. Without the trap the statement would exit(0), which is no death.
bool died_of_fpe(int status) {
  if (WIFSIGNALED(status)) return WTERMSIG(status) == SIGFPE || WTERMSIG(status) == SIGABRT;
  return WIFEXITED(status) && WEXITSTATUS(status) != 0;
}

TEST(FpeTrapping, TrapsAreLive) {
  const int at_start = fegetexcept();
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        const FpeTrap trap;
        volatile double zero = 0.0;
        volatile double nan = zero / zero;  // FE_INVALID
        (void)nan;
        std::exit(0);
      },
      died_of_fpe, "");
  EXPECT_EXIT(
      {
        const FpeTrap trap;
        volatile double zero = 0.0;
        volatile double one = 1.0;
        volatile double inf = one / zero;  // FE_DIVBYZERO
        (void)inf;
        std::exit(0);
      },
      died_of_fpe, "");
  // On inside the scope, restored afterwards (to off, or to the trap that
  // EOSTAB_TRAP_FPE set for this test).
  const int before = fegetexcept();
  EXPECT_EQ(before, at_start);
  {
    const FpeTrap trap;
    EXPECT_EQ(fegetexcept() & kTraps, kTraps);
  }
  EXPECT_EQ(fegetexcept(), before);
}

TEST(FpeTrapped, EveryModelAndControllerTypeSimulatesWithoutInvalidOrDivideByZero) {
  for (const char* friction : {"none", "coulomb-viscous", "stribeck", "lugre"}) {
    for (const char* reference :
         {"[reference]\ntype = \"step\"\namplitude_rad = 0.5\nstart_time_s = 0.05",
          "[reference]\ntype = \"sine\"\namplitude_rad = 0.3\nfrequency_rad_s = 2.0\nphase_rad = 0.4",
          "[reference]\ntype = \"ramp\"\nslope_rad_s = 0.5\noffset_rad = 0.1"}) {
      SCOPED_TRACE(std::string(friction) + " / " + reference);
      const eostab::Scenario sc = eostab::load_scenario_string(coverage_scenario(friction, reference), "fpe.toml");
      const FpeTrap trap;
      const eostab::ScenarioRun serial = eostab::run_scenario(sc, 1);
      const eostab::ScenarioRun threaded = eostab::run_scenario(sc, 3);  // workers inherit the trap
      expect_finite_metrics(serial);
      ASSERT_EQ(serial.runs.size(), 6u);
      for (std::size_t i = 0; i < serial.runs.size(); ++i)
        EXPECT_EQ(serial.runs[i].result.trace.theta_rad, threaded.runs[i].result.trace.theta_rad);
    }
  }
}

TEST(FpeTrapped, DegenerateStepsStayFinite) {
  // A zero-height step and a step already reached at t = 0: the metrics must
  // not divide by the step size.
  for (const char* reference : {"[reference]\ntype = \"step\"\namplitude_rad = 0.0",
                                "[reference]\ntype = \"step\"\namplitude_rad = 0.0\noffset_rad = 0.2"}) {
    SCOPED_TRACE(reference);
    const eostab::Scenario sc = eostab::load_scenario_string(coverage_scenario("none", reference), "fpe.toml");
    const FpeTrap trap;
    const eostab::ScenarioRun run = eostab::run_scenario(sc, 1);
    for (const eostab::ControllerRun& r : run.runs) {
      EXPECT_FALSE(r.result.diverged) << r.result.controller;
      EXPECT_TRUE(std::isfinite(r.metrics.iae)) << r.result.controller;
    }
  }
}

TEST(FpeTrapped, ShippedScenariosSimulateWithoutInvalidOrDivideByZero) {
  namespace fs = std::filesystem;
  int ran = 0;
  for (const auto& e : fs::directory_iterator(EOSTAB_SCENARIO_DIR)) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().find("[[controller]]") == std::string::npos) continue;  // a claims file, not a scenario
    SCOPED_TRACE(e.path().string());
    const eostab::Scenario sc = eostab::load_scenario_file(e.path().string());
    if (sc.gimbal.two_axis) {  // the two-axis loop (docs/two-axis.md), on its first 2 s
      const eostab::Scenario short_sc = eostab::load_scenario_file(e.path().string(), {"duration_s=2"});
      const FpeTrap trap;
      const eostab::GimbalScenarioRun run = eostab::run_gimbal_scenario(short_sc, 0);
      for (const eostab::GimbalRun& r : run.runs) {
        EXPECT_TRUE(std::isfinite(r.pitch.metrics.iae)) << r.controller;
        EXPECT_TRUE(std::isfinite(r.yaw.metrics.iae)) << r.controller;
      }
      ++ran;
      continue;
    }
    const FpeTrap trap;
    const eostab::ScenarioRun run = eostab::run_scenario(sc, 0);
    for (const eostab::ControllerRun& r : run.runs) {
      EXPECT_TRUE(std::isfinite(r.metrics.iae)) << r.result.controller;
      EXPECT_TRUE(std::isfinite(r.metrics.control_rms_V)) << r.result.controller;
    }
    ++ran;
  }
  EXPECT_GE(ran, 3) << "expected at least the paper's three scenarios in " << EOSTAB_SCENARIO_DIR;
}

}  // namespace
