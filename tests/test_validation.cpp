// Each invalid controller parameter is rejected at load, with a message that
// names the key, the location and the bad value.
#include <gtest/gtest.h>

#include <cctype>
#include <ostream>
#include <string>

#include "eostab/sim/scenario.hpp"

using namespace eostab;

namespace {
struct Bad {
  const char* type;
  const char* line;    ///< the offending key = value, on line 6 of the file
  const char* key;     ///< the key the message must name
  const char* expect;  ///< a fragment of the message
};

std::string file_with(const Bad& b) {
  return std::string("name = \"v\"\nduration_s = 1.0\n[reference]\ntype = \"step\"\n[[controller]]\n") + b.line +
         "\ntype = \"" + b.type + "\"\n";
}

// gtest prints a parameter with this (not as the bytes of the struct).
void PrintTo(const Bad& b, std::ostream* os) { *os << b.type << ": " << b.line; }

/// The test's name: its index, the controller type and the key (gtest allows
/// only letters, digits and '_').
std::string bad_name(const ::testing::TestParamInfo<Bad>& info) {
  std::string n = std::to_string(info.index) + "_" + info.param.type + "_" + info.param.key;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class InvalidControllerParameter : public ::testing::TestWithParam<Bad> {};

TEST_P(InvalidControllerParameter, IsRejectedWithItsKeyAndLocation) {
  const Bad& b = GetParam();
  try {
    (void)load_scenario_string(file_with(b), "bad.toml");
    FAIL() << "accepted: " << b.line;
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), "bad.toml");
    EXPECT_EQ(e.line(), 6) << what;
    EXPECT_EQ(e.key(), std::string("controller.") + b.type + "." + b.key) << what;
    EXPECT_NE(what.find(b.expect), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryParameter, InvalidControllerParameter,
    ::testing::Values(
        Bad{"i-nftsmc", "alpha = -3.0", "alpha", "expected > 0 (got -3)"},
        Bad{"i-nftsmc", "beta = 0.0", "beta", "expected > 0 (got 0)"},
        Bad{"i-nftsmc", "g = 4", "g", "positive odd integer"}, Bad{"i-nftsmc", "h = -3", "h", "positive odd integer"},
        Bad{"i-nftsmc", "p = 6", "p", "positive odd integer"}, Bad{"i-nftsmc", "q = 2", "q", "positive odd integer"},
        Bad{"i-nftsmc", "q = 1.5", "q", "positive odd integer (got 1.5)"},
        Bad{"i-nftsmc", "p = 11", "p", "p/q must lie in (1, 2) (got p/q = 11/5)"},
        Bad{"i-nftsmc", "p = 5", "p", "p/q must lie in (1, 2) (got p/q = 5/5)"},
        Bad{"i-nftsmc", "g = 7\nh = 5", "g", "g/h must be greater than p/q"},
        Bad{"i-nftsmc", "epsilon = 0.0", "epsilon", "expected > 0"}, Bad{"i-nftsmc", "k = 0.0", "k", "expected > 0"},
        Bad{"i-nftsmc", "N = -1.0", "N", "expected >= 0 (got -1)"}, Bad{"i-nftsmc", "F = -0.5", "F", "expected >= 0"},
        Bad{"i-nftsmc", "sigma_threshold = -1e-3", "sigma_threshold", "expected >= 0"},
        Bad{"i-nftsmc", "observer_gain = 0", "observer_gain", "expected > 0 (got 0)"},
        Bad{"i-nftsmc", "switching = \"sgn\"", "switching", "did you mean \"sign\"?"},
        Bad{"i-nftsmc", "boundary_layer = 0.0", "boundary_layer", "expected > 0"},
        Bad{"nftsmc-fixed", "alpha = 0", "alpha", "expected > 0"}, Bad{"nftsmc-fixed", "k = 1.0", "k", "unknown key"},
        Bad{"smc", "c = 0.0", "c", "expected > 0"}, Bad{"smc", "switching_gain = -1", "switching_gain", "expected > 0"},
        Bad{"smc", "reaching_rate = -0.1", "reaching_rate", "expected >= 0"},
        Bad{"smc", "observer = \"yes\"", "observer", "expected one of: ndob, none"},
        Bad{"pid", "angle_kp = 0", "angle_kp", "expected > 0"}, Bad{"pid", "rate_kp = -2", "rate_kp", "expected > 0"},
        Bad{"pid", "rate_ki = -1", "rate_ki", "expected >= 0"},
        Bad{"pid", "output_limit_V = -12", "output_limit_V", "expected >= 0"},
        Bad{"pid", "rate_feedforward = 1", "rate_feedforward", "expected true or false"},
        Bad{"i-nftsmc", "alpha = nan", "alpha", "expected a finite number"},
        Bad{"i-nftsmc", "alpha = \"three\"", "alpha", "expected a number"}),
    bad_name);

}  // namespace

TEST(Validation, TheConstraintEdgesThatAreValid) {
  // p/q = 9/5 < 2 and g/h = 2 > 9/5 are valid; so is every paper value.
  const Scenario sc = load_scenario_string(
      "name = \"ok\"\nduration_s = 1.0\n[[controller]]\ntype = \"i-nftsmc\"\np = 9\nq = 5\ng = 7\nh = 3\n", "ok.toml");
  EXPECT_EQ(sc.controllers[0].params.nftsmc.p, 9);
  EXPECT_EQ(sc.controllers[0].params.nftsmc.g, 7);
}

TEST(Validation, NominalModelComesFromThePlantSection) {
  const Scenario sc = load_scenario_string(
      "name = \"m\"\nduration_s = 1.0\n[plant]\ninertia_kg_m2 = 1.2\n[plant.actual]\ninertia_kg_m2 = 0.6\n"
      "[[controller]]\ntype = \"smc\"\n",
      "m.toml");
  // b = Ku Km / (J R) with the nominal J = 1.2
  EXPECT_NEAR(sc.controllers[0].params.model.b_rad_s2_per_V, 11.0 * 6.0 / (1.2 * 7.77), 1e-12);
  EXPECT_DOUBLE_EQ(sc.actual.inertia_kg_m2, 0.6);
  EXPECT_DOUBLE_EQ(sc.actual.resistance_ohm, 7.77);  // defaults to the nominal value
}
