// scenario_toml(): the scenario text with --set overrides written in loads to
// the same scenario as the overrides applied at load.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "eostab/analysis/run.hpp"
#include "eostab/sim/scenario.hpp"

using namespace eostab;

namespace {
std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(ScenarioToml, OverridesWrittenInLoadToTheSameRun) {
  const std::string path = std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml";
  const std::vector<std::string> sets{"controller.i-nftsmc.F=3.25", "plant.inertia_kg_m2=0.7", "duration_s=2",
                                      "friction.coulomb_Nm=0.05"};
  const Scenario direct = load_scenario_string(read(path), path, sets);
  const std::string text = scenario_toml(read(path), path, sets);
  EXPECT_NE(text.find("F = 3.25"), std::string::npos) << text;
  const Scenario reloaded = load_scenario_string(text, "written.toml");
  ASSERT_EQ(direct.controllers.size(), reloaded.controllers.size());
  EXPECT_EQ(reloaded.controllers[0].params.nftsmc.f_rad_s2, 3.25);
  EXPECT_EQ(reloaded.nominal.inertia_kg_m2, 0.7);
  // The strongest check: the two scenarios simulate to the same bits.
  const ScenarioRun a = run_scenario(direct, 1);
  const ScenarioRun b = run_scenario(reloaded, 1);
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].result.trace.theta_rad, b.runs[i].result.trace.theta_rad) << a.runs[i].result.controller;
    EXPECT_EQ(a.runs[i].result.trace.u_V, b.runs[i].result.trace.u_V);
  }
  // Writing the written text again changes nothing (a fixed point).
  EXPECT_EQ(scenario_toml(text, "written.toml"), text);
}

TEST(ScenarioToml, AnInvalidOverrideIsRejectedLikeALoad) {
  const std::string path = std::string(EOSTAB_SCENARIO_DIR) + "/step.toml";
  try {
    (void)scenario_toml(read(path), path, {"controller.i-nftsmc.p=6"});
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("--set controller.i-nftsmc.p=6"), std::string::npos) << e.what();
  }
}
