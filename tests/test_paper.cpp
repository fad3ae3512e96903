// The shipped scenarios and the paper's reproduction, end to end.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "eostab/analysis/run.hpp"
#include "eostab/paper/paper.hpp"

using namespace eostab;
namespace fs = std::filesystem;

namespace {
std::string dir() { return EOSTAB_SCENARIO_DIR; }
const ControllerRun& by_name(const ScenarioRun& r, const std::string& n) {
  for (const auto& c : r.runs)
    if (c.result.controller == n) return c;
  throw std::runtime_error("no controller " + n);
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The basis of each of the paper's rows under the shipped reading (claims
/// without a section, one row per scenario), read from paper.toml here, not by
/// load_claims(): a string for every scenario, or a table by scenario.
std::vector<std::string> shipped_bases_in_the_toml() {
  const toml::table root = toml::parse_file(dir() + "/paper.toml");
  std::vector<std::string> out;
  for (const toml::node& n : *root["claim"].as_array()) {
    const toml::table& c = *n.as_table();
    if (c.contains("section")) continue;
    for (const toml::node& sn : *c["scenarios"].as_array()) {
      const std::string scenario = *sn.value<std::string>();
      const toml::node& b = *c.get("basis");
      out.push_back(b.is_string() ? *b.value<std::string>() : *b.as_table()->get(scenario)->value<std::string>());
    }
  }
  return out;
}
}  // namespace

TEST(ShippedScenarios, StepIsOvershootFreeAndSettles) {
  const Scenario sc = load_scenario_file(dir() + "/step.toml");
  const ScenarioRun run = run_scenario(sc);
  const ControllerRun& i = by_name(run, "i-nftsmc");
  ASSERT_FALSE(i.result.diverged);
  ASSERT_TRUE(i.metrics.settling_time_s.has_value());
  EXPECT_LT(*i.metrics.settling_time_s, sc.duration_s);
  EXPECT_LT(*i.metrics.overshoot_pct, 1e-3);
  EXPECT_NEAR(i.result.trace.theta_rad.back(), 1.0, 1e-4);
  // no disturbance: D̂ stays (numerically) 0, σ(D̂) = 0, so γ never acts and
  // the I-NFTSMC equals the fixed-gain law sample for sample
  EXPECT_EQ(i.result.trace.theta_rad, by_name(run, "nftsmc-fixed").result.trace.theta_rad);
}

TEST(ShippedScenarios, StepDisturbedHitsThePapersSettlingTimes) {
  const ScenarioRun run = run_scenario(load_scenario_file(dir() + "/step-disturbed.toml"));
  const Metrics& i = by_name(run, "i-nftsmc").metrics;
  const Metrics& s = by_name(run, "smc").metrics;
  EXPECT_NEAR(*i.settling_time_s, 2.08, 0.05 * 2.08);
  EXPECT_NEAR(*s.settling_time_s, 3.63, 0.05 * 3.63);
  EXPECT_LT(*i.overshoot_pct, 0.1);
  EXPECT_LT(*s.overshoot_pct, 0.1);
}

TEST(ShippedScenarios, ControllerBlocksAreIdenticalAcrossThePaperScenarios) {
  const auto block = [](const std::string& text) { return text.substr(text.find("# The three controllers")); };
  const std::string a = block(slurp(dir() + "/step.toml"));
  EXPECT_EQ(a, block(slurp(dir() + "/step-disturbed.toml")));
  EXPECT_EQ(a, block(slurp(dir() + "/sine-disturbed.toml")));
}

// A basis outside the four is a located error naming the key and the value;
// so is a table that leaves a scenario out, or names one the claim does not run.
TEST(PaperClaims, BasisIsValidatedWithItsKeyAndValue) {
  const fs::path d = fs::temp_directory_path() / ("eostab-basis-" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string shipped = slurp(dir() + "/paper.toml");
  const auto load_with = [&](const std::string& from, const std::string& to) -> std::string {
    std::string text = shipped;
    const std::size_t at = text.find(from);
    if (at == std::string::npos) return "(not found: " + from + ")";
    text.replace(at, from.size(), to);
    const std::string path = (d / "paper.toml").string();
    std::ofstream(path) << text;
    try {
      (void)load_claims(path);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "(loaded)";
  };
  const std::string bad = load_with("basis = \"independent\"", "basis = \"guess\"");
  EXPECT_NE(bad.find("paper.toml:"), std::string::npos) << bad;
  EXPECT_NE(bad.find(": claim.basis: expected one of: independent, calibrated, derived, own-threshold (got \"guess\")"),
            std::string::npos)
      << bad;
  const std::string bad_row = load_with("basis.step-disturbed = \"calibrated\"", "basis.step-disturbed = \"calibrated\"\n"
                                        "basis.\"sine-disturbed\" = \"derived\"");
  EXPECT_NE(bad_row.find(": claim.basis.sine-disturbed: expected a key SCENARIO or SCENARIO@VARIANT"), std::string::npos)
      << bad_row;
  const std::string missing = load_with("basis.step-disturbed = \"calibrated\"\n", "");
  EXPECT_NE(missing.find(": claim.basis.step-disturbed: missing"), std::string::npos) << missing;
  const std::string none = load_with("basis = \"own-threshold\"\n", "");
  EXPECT_NE(none.find(": claim.basis: missing required key"), std::string::npos) << none;
  fs::remove_all(d);
}

TEST(PaperReproduction, WritesEveryOutput) {
  const fs::path out = fs::temp_directory_path() / ("eostab-paper-" + std::to_string(::getpid()));
  fs::remove_all(out);
  PaperOptions o;
  o.scenario_dir = dir();
  o.out_dir = out.string();
  const PaperSummary s = run_paper(o);
  EXPECT_FALSE(s.any_diverged);
  EXPECT_GE(s.claims, 16);
  for (const char* f : {"metrics.json", "report.md", "step/i-nftsmc.csv", "step/smc.csv", "step/nftsmc-fixed.csv",
                        "step-disturbed/i-nftsmc.csv", "sine-disturbed/smc.csv"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  for (const char* fig :
       {"fig2_step_tracking", "fig3_step_error", "fig4_sine_tracking", "fig5_sine_error", "fig6_observer_error"}) {
    EXPECT_GT(fs::file_size(out / "figures" / (std::string(fig) + ".png")), 1000u) << fig;
    EXPECT_GT(fs::file_size(out / "figures" / (std::string(fig) + ".svg")), 1000u) << fig;
  }
  const nlohmann::json j = nlohmann::json::parse(slurp((out / "metrics.json").string()));
  const double st = j["scenarios"]["step-disturbed"]["controllers"]["i-nftsmc"]["settling_time_s"];
  EXPECT_NEAR(st, 2.08, 0.104);
  EXPECT_TRUE(j["scenarios"]["sine-disturbed"]["controllers"]["smc"]["rise_time_s"].is_null());
  const std::string md = slurp((out / "report.md").string());
  EXPECT_NE(md.find("| paper | ours | difference |"), std::string::npos);
  EXPECT_NE(md.find("2.08 s"), std::string::npos);
  EXPECT_NE(md.find("3.63 s"), std::string::npos);
  // The theory headline says what the bound's check rests on.
  EXPECT_NE(md.find("the check compares the simulated loop against the same closed loop"), std::string::npos);
  EXPECT_NE(md.find("the bound is conditional on the simulated run: its D̄ takes the run's Ḋ_max"), std::string::npos);
  // The tally by basis: the counts of paper.toml's own rows, and the held rows
  // among them as metrics.json's rows say.
  const std::vector<std::string> bases = shipped_bases_in_the_toml();
  ASSERT_EQ(static_cast<int>(bases.size()), s.claims);
  std::map<std::string, int> rows_of, held_of;
  std::size_t k = 0;
  for (const nlohmann::json& row : j["claims"]) {
    if (!row["variant"].is_null() || !row["section"].is_null()) continue;
    ASSERT_LT(k, bases.size());
    EXPECT_EQ(row["basis"], bases[k]) << row["claim"] << " " << row["scenario"];
    ++rows_of[bases[k]];
    if (row["holds"].get<bool>()) ++held_of[bases[k]];
    ++k;
  }
  EXPECT_EQ(k, bases.size());
  for (const char* b : {"independent", "calibrated", "derived", "own-threshold"}) {
    EXPECT_EQ(j["basis_tally"][b]["rows"].get<int>(), rows_of[b]) << b;
    EXPECT_EQ(j["basis_tally"][b]["hold"].get<int>(), held_of[b]) << b;
  }
  // The shipped file's counts (docs/reproduction.md quotes this line).
  EXPECT_EQ(rows_of["independent"], 10);
  EXPECT_EQ(rows_of["calibrated"], 6);
  EXPECT_EQ(rows_of["derived"], 2);
  EXPECT_EQ(rows_of["own-threshold"], 1);
  const std::string line = std::to_string(held_of["independent"]) + " of " + std::to_string(bases.size()) +
                           " rows confirm the paper independently; " + std::to_string(rows_of["calibrated"]) +
                           " are calibrated to it (" + std::to_string(held_of["calibrated"]) + " hold); ";
  EXPECT_NE(md.find("\n" + line), std::string::npos) << line;
  EXPECT_NE(md.find("6 of 19 rows confirm the paper independently; 6 are calibrated to it (6 hold); 2 are derived from "
                    "other rows (0 hold); 1 is checked against a threshold of our own (1 holds); 4 independent rows do "
                    "not hold.\n"),
            std::string::npos);
  EXPECT_NE(slurp(dir() + "/../docs/reproduction.md")
                .find("\"6 of 19 rows confirm the paper independently; 6\nare calibrated to it (6 hold); 2 are derived "
                      "from other rows (0 hold); 1 is\nchecked against a threshold of our own (1 holds); 4 independent "
                      "rows do not\nhold.\""),
            std::string::npos);
  // No leftover temporary files
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(out);
}
