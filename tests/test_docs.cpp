// The documents cannot drift from the code: the README's example scenario loads.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eostab/sim/scenario.hpp"

TEST(Docs, ReadmeExampleScenarioIsValid) {
  std::ifstream in(std::string(EOSTAB_SCENARIO_DIR) + "/../README.md");
  ASSERT_TRUE(in) << "README.md not found";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  const std::size_t start = md.find("```toml\n");
  ASSERT_NE(start, std::string::npos);
  const std::size_t body = start + 8;
  const std::size_t end = md.find("```", body);
  ASSERT_NE(end, std::string::npos);
  const eostab::Scenario sc = eostab::load_scenario_string(md.substr(body, end - body), "README.md");
  EXPECT_EQ(sc.name, "sine-disturbed");
  ASSERT_EQ(sc.controllers.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.actual.inertia_kg_m2, 0.72);
  EXPECT_DOUBLE_EQ(sc.nominal.inertia_kg_m2, 0.6);
  EXPECT_DOUBLE_EQ(sc.controllers[1].params.smc.c_per_s, 4.5);
}
