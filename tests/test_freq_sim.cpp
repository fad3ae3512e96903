// The simulator's hooks for the frequency engines: the added command delay in
// integration steps, the plant-input injection and the tick probe.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "eostab/sim/simulator.hpp"

using namespace eostab;

namespace {
Scenario base(const std::string& sim) {
  return load_scenario_string(R"(
name = "hooks"
duration_s = 0.6
[reference]
type = "sine"
amplitude_rad = 0.2
frequency_rad_s = 6.0
[friction]
model = "coulomb-viscous"
coulomb_Nm = 0.05
viscous_Nm_s_per_rad = 0.05
)" + sim + R"(
[[controller]]
type = "i-nftsmc"
[[controller]]
type = "pid"
)",
                              "<test>");
}

struct Recorder final : TickProbe {
  std::vector<TickSignals> ticks;
  void on_tick(const TickSignals& s) noexcept override { ticks.push_back(s); }
};
}  // namespace

TEST(SimHooks, AddedDelayOfWholeControlPeriodsEqualsTheComputationDelay) {
  // 1 kHz control on a 1e-4 s step: 20 added steps = 2 control periods.
  for (const char* sim : {"[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-4\nlog_period_s = 1e-4\n",
                          "[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-4\n"}) {
    const Scenario a = base(sim);
    Scenario b = a;
    const std::int64_t m = std::llround(a.simulation.control_period_s / a.simulation.dt_s);
    b.simulation.computation_delay_samples = 2;
    SimOptions opt;
    opt.added_delay_steps = 2 * m;
    for (const ControllerSpec& c : a.controllers) {
      const SimResult x = simulate(a, c, opt);
      const SimResult y = simulate(b, c);
      EXPECT_EQ(x.trace.theta_rad, y.trace.theta_rad) << c.name;  // bit-identical
      EXPECT_EQ(x.trace.u_V, y.trace.u_V) << c.name;
    }
  }
}

TEST(SimHooks, AddedDelayBetweenTicksSwitchesMidPeriod) {
  // 1 kHz control, 5 added steps: the command of tick k reaches the plant at
  // k T + 0.5 ms; the applied u (logged every step) switches there.
  const Scenario sc = base("[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-4\n");
  SimOptions opt;
  opt.added_delay_steps = 5;
  const SimResult r = simulate(sc, sc.controllers[1], opt);
  const SimResult ref = simulate(sc, sc.controllers[1]);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(r.trace.u_V[i], 0.0);  // nothing applied yet
  // Over the first 0.1 s the delayed command is the undelayed one 5 steps later (the loop reacts later, so
  // the two runs drift apart slowly; their first commands are identical: tick 0 sees the same state).
  EXPECT_EQ(r.trace.u_V[5], ref.trace.u_V[0]);
  EXPECT_EQ(r.trace.u_V[14], ref.trace.u_V[9]);
}

TEST(SimHooks, ConstantInjectionIsAnAccelerationDisturbanceOfBTimesIt) {
  // v = A sin(0 t + π/2) = A at every tick, added at the plant input: x2' gains b A.
  const Scenario sc = base("[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-4\n");
  SimOptions opt;
  opt.injection = {0.3, 0.0, 0.5 * std::numbers::pi};
  Scenario d = sc;
  Disturbance k;
  k.kind = DisturbanceKind::kAccelConstant;
  k.value = 0.3 * sc.actual.b_rad_s2_per_V();
  d.disturbances.push_back(k);
  const SimResult x = simulate(sc, sc.controllers[1], opt);
  const SimResult y = simulate(d, sc.controllers[1]);
  ASSERT_EQ(x.trace.size(), y.trace.size());
  for (std::size_t i = 0; i < x.trace.size(); ++i) EXPECT_NEAR(x.trace.theta_rad[i], y.trace.theta_rad[i], 1e-12);
  EXPECT_NEAR(x.trace.u_V.back() - y.trace.u_V.back(), 0.3, 1e-9);  // the trace logs the applied u_p
}

TEST(SimHooks, ProbeSeesEveryControlTick) {
  const Scenario sc =
      base("[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-3\ncomputation_delay_samples = 1\n");
  Recorder rec;
  SimOptions opt;
  opt.probe = &rec;
  opt.injection = {0.1, 50.0, 0.0};
  const SimResult r = simulate(sc, sc.controllers[0], opt);
  ASSERT_EQ(rec.ticks.size(), r.trace.size());  // a tick at every logged sample, 0..0.6 s
  for (std::size_t k = 0; k < rec.ticks.size(); ++k) {
    const TickSignals& s = rec.ticks[k];
    EXPECT_EQ(s.tick, static_cast<std::int64_t>(k));
    EXPECT_EQ(s.t_s, r.trace.t_s[k]);
    EXPECT_EQ(s.theta_rad, r.trace.theta_rad[k]);
    EXPECT_EQ(s.reference.theta_rad, r.trace.theta_ref_rad[k]);
    EXPECT_EQ(s.plant_input_V, r.trace.u_V[k]);  // ideal amplifier: what the plant gets
    EXPECT_EQ(s.plant_input_V, s.loop_command_V + 0.1 * std::sin(50.0 * s.t_s));
    if (k > 0) {
      EXPECT_EQ(s.loop_command_V, rec.ticks[k - 1].command_V);  // one sample of computation delay
    }
  }
}
