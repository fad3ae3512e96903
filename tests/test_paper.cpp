// The shipped scenarios and the paper's reproduction, end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "eostab/analysis/run.hpp"
#include "eostab/io/style.hpp"
#include "eostab/paper/paper.hpp"
#include "eostab/pareto/pareto.hpp"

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

// A row from a front: its table is validated where the claims file is read,
// and its bound where the front is (before anything runs), with the bounds it has.
TEST(PaperClaims, FrontRowsAreLocatedAndNameWhatTheFrontHas) {
  const fs::path d = fs::temp_directory_path() / ("eostab-front-rows-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "fronts");
  for (const char* f : {"step.toml", "step-disturbed.toml", "sine-disturbed.toml", "fronts/step-disturbed.json"})
    fs::copy_file(dir() + "/" + f, d / f);
  const std::string shipped = slurp(dir() + "/paper.toml");
  const auto run_with = [&](const std::string& from, const std::string& to, bool run) -> std::string {
    std::string text = shipped;
    const std::size_t at = text.find(from);
    if (at == std::string::npos) return "(not found: " + from + ")";
    text.replace(at, from.size(), to);
    std::ofstream((d / "paper.toml").string()) << text;
    try {
      if (!run) {
        (void)load_claims((d / "paper.toml").string());
      } else {
        PaperOptions o;
        o.scenario_dir = d.string();
        o.out_dir = (d / "out").string();
        (void)run_paper(o);
      }
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const std::string effort = run_with("effort = \"joint\", bound = \"0.3:0.08:1000\"",
                                      "effort = \"speed\", bound = \"0.3:0.08:1000\"", false);
  EXPECT_NE(effort.find(": claim.front.effort: expected one of: peak, rms, chattering, joint (got \"speed\")"),
            std::string::npos)
      << effort;
  const std::string bound = run_with("bound = \"0.3:0.08:1000\"", "bound = \"0.3:0.08:999\"", true);
  EXPECT_NE(bound.find("paper.toml:"), std::string::npos) << bound;
  EXPECT_NE(bound.find(": claim.front.bound: no point at \"0.3:0.08:999\" on the joint front of i-nftsmc in "),
            std::string::npos)
      << bound;
  EXPECT_NE(bound.find("(it has: 0.3:0.08:1000, 0.4:0.12:1500, 0.6:0.12:3000)"), std::string::npos) << bound;
  EXPECT_FALSE(fs::exists(d / "out"));  // refused before anything ran or was written
  fs::remove_all(d);
}

// `eostab paper --pareto` runs `eostab pareto` with its own defaults (the
// four series, the added laws; one budget, declared once) on each scenario.
// A small budget and short runs here: the numbers are the engine's, tested in
// test_pareto.cpp; this checks what the section runs and reports.
TEST(PaperReproduction, ParetoSectionRunsParetosDefaults) {
  EXPECT_EQ(PaperOptions{}.pareto_evaluations, pareto::ParetoOptions{}.evaluations);
  const fs::path out = fs::temp_directory_path() / ("eostab-paper-pareto-" + std::to_string(::getpid()));
  fs::remove_all(out);
  PaperOptions o;
  o.scenario_dir = dir();
  o.out_dir = out.string();
  o.overrides = {"duration_s=3"};
  o.figures = false;
  o.pareto = true;
  o.pareto_evaluations = 4;
  o.jobs = 1;
  (void)run_paper(o);
  const std::string md = slurp((out / "report.md").string());
  EXPECT_NE(md.find("## Bounded-effort comparison"), std::string::npos);
  for (const char* scenario : {"step", "step-disturbed", "sine-disturbed"}) {
    SCOPED_TRACE(scenario);
    const nlohmann::json j =
        nlohmann::json::parse(slurp((out / "pareto" / scenario / "pareto.json").string()));
    EXPECT_EQ(j["options"]["evaluations_per_point"], 4);
    EXPECT_EQ(j["added_laws"], (nlohmann::json{"adrc", "pid"}));  // pareto::kDefaultAddedLaws
    std::map<std::string, std::size_t> points;
    for (const nlohmann::json& f : j["fronts"]) points[f["effort"].get<std::string>()] = f["points"].size();
    EXPECT_EQ(points["peak"], pareto::default_bounds(pareto::EffortKind::kPeak).size());
    EXPECT_EQ(points["rms"], pareto::default_bounds(pareto::EffortKind::kRms).size());
    EXPECT_EQ(points["chattering"], pareto::default_bounds(pareto::EffortKind::kChattering).size());
    EXPECT_EQ(points["joint"], pareto::default_joint_bounds().size());
  }
  // each scenario's tables, its joint series among them, and its containment check
  std::size_t joint = 0, containment = 0;
  for (std::size_t at = md.find("#### At equal effort (peak, RMS and chattering bounded together"); at != std::string::npos;
       at = md.find("#### At equal effort (peak, RMS and chattering bounded together", at + 1))
    ++joint;
  for (std::size_t at = md.find("#### Containment: no law beaten"); at != std::string::npos;
       at = md.find("#### Containment: no law beaten", at + 1))
    ++containment;
  EXPECT_EQ(joint, 3u);
  EXPECT_EQ(containment, 3u);
  fs::remove_all(out);
}

// The report's numbers: an undefined one (NaN, an after-transient metric of
// a run shorter than the transient) reads "-", without raising FE_INVALID.
TEST(PaperReport, NumbersUndefinedOrInfiniteAreWordsNotTraps) {
  EXPECT_EQ(paper_number(std::numeric_limits<double>::quiet_NaN()), "-");
  EXPECT_EQ(paper_number(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(paper_number(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(paper_number(2.0968), "2.097");
  EXPECT_EQ(paper_number(1.8e-13), "1.800e-13");
  EXPECT_EQ(paper_number(0.0), "0");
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
  // One colour per controller in every figure (io/style.hpp): the SVG path
  // after each controller's <title> is drawn in its colour, in Figs. 2 and 5;
  // the figures carry no "Fig. N" (the captions are report.md's).
  {
    const auto rgb_of = [](const std::string& hex) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "rgb(%3d, %3d, %3d)", std::stoi(hex.substr(1, 2), nullptr, 16),
                    std::stoi(hex.substr(3, 2), nullptr, 16), std::stoi(hex.substr(5, 2), nullptr, 16));
      return std::string(buf);
    };
    const auto colour_in = [](const std::string& svg, const std::string& name) {
      const std::size_t t = svg.find("<title>" + name + "</title>");
      if (t == std::string::npos) return std::string("(no series " + name + ")");
      const std::size_t p = svg.find("<path stroke='", t);
      return p == std::string::npos ? std::string("(no path)") : svg.substr(p + 14, svg.find('\'', p + 14) - p - 14);
    };
    for (const char* fig : {"fig2_step_tracking", "fig5_sine_error"}) {
      const std::string svg = slurp((out / "figures" / (std::string(fig) + ".svg")).string());
      for (const char* name : {"i-nftsmc", "smc"})
        EXPECT_EQ(colour_in(svg, name), rgb_of(io::controller_style(name).colour)) << fig << " " << name;
      EXPECT_EQ(svg.find(">Fig. "), std::string::npos) << fig;
    }
    EXPECT_NE(md.find("**Fig. 2.** step response tracking (`step-disturbed`)."), std::string::npos);
    EXPECT_NE(md.find("**Fig. 5.** sine input tracking error (`sine-disturbed`); below, |e| on a log scale."),
              std::string::npos);
  }
  // The rows from the fronts: the settling times of the two laws' optima in
  // the shipped file (which ParetoDocs pins to this build), as the reduction,
  // holding only where both points are converged.
  {
    const nlohmann::json front = nlohmann::json::parse(slurp(dir() + "/fronts/step-disturbed.json"));
    const auto joint_point = [&](const std::string& controller, const std::string& bound) {
      for (const nlohmann::json& f : front["fronts"])
        if (f["controller"] == controller && f["effort"] == "joint")
          for (const nlohmann::json& p : f["points"])
            if (p["bound"] == bound) return p;
      return nlohmann::json();
    };
    int rows = 0;
    for (const nlohmann::json& row : j["claims"]) {
      const std::string sc = row["scenario"];
      const std::size_t at = sc.find("(joint ");
      if (sc.find("fronts/step-disturbed.json") == std::string::npos || at == std::string::npos) continue;
      const std::string bound = sc.substr(at + 7, sc.size() - at - 8);
      const nlohmann::json a = joint_point("i-nftsmc", bound), b = joint_point("smc", bound);
      ASSERT_TRUE(a.is_object() && b.is_object()) << bound;
      const double expected = 100.0 * (1.0 - a["objective"].get<double>() / b["objective"].get<double>());
      EXPECT_DOUBLE_EQ(row["ours"].get<double>(), expected) << bound;
      const bool both_converged = a["converged"].get<bool>() && b["converged"].get<bool>();
      if (!both_converged) EXPECT_FALSE(row["holds"].get<bool>()) << bound;
      else EXPECT_EQ(row["holds"].get<bool>(), std::fabs(expected - 42.0) <= 5.0) << bound;
      ++rows;
    }
    EXPECT_EQ(rows, 3);
  }
  // No leftover temporary files
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(out);
}
