// docs/pareto.md's verdict is written by a run, not by hand (issue 22 item
// 10): the page quotes, between two markers, exactly what pareto_markdown()
// renders from the shipped result scenarios/fronts/step-disturbed.json, and
// every point of that file is what this build computes: a plain run of each
// point's overrides reproduces its metrics bit for bit. A change of the
// simulator or of the report that moves a number fails here until the file is
// regenerated (scripts/update-fronts.sh), so the prose cannot outlive the numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <utility>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/io/input.hpp"
#include "eostab/pareto/report.hpp"
#include "eostab/sim/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eostab;

const std::string kShippedFront = std::string(EOSTAB_SCENARIO_DIR) + "/fronts/step-disturbed.json";
const std::string kFrontsBegin = "<!-- begin: pareto_markdown(scenarios/fronts/step-disturbed.json) -->\n";
const std::string kFrontsEnd = "<!-- end: pareto_markdown(scenarios/fronts/step-disturbed.json) -->\n";

std::string read_front_file(const std::string& path) { return io::read_input(path, io::kParetoResult); }

/// The page's block between the markers (nullopt when a marker is missing).
std::optional<std::string> quoted_block(const std::string& page) {
  const std::size_t b = page.find(kFrontsBegin);
  const std::size_t e = page.find(kFrontsEnd);
  if (b == std::string::npos || e == std::string::npos || e < b) return std::nullopt;
  const std::size_t from = b + kFrontsBegin.size();
  return page.substr(from, e - from);
}

TEST(ParetoDocs, ThePageQuotesTheShippedFrontsVerbatim) {
  const nlohmann::json j = nlohmann::json::parse(read_front_file(kShippedFront));
  const std::string rendered = "```\n" + pareto::pareto_markdown(pareto::result_from_json(j), 3) + "```\n";
  const std::string page = eostab::testing::read_text(fs::path(EOSTAB_SOURCE_DIR) / "docs" / "pareto.md");
  const std::optional<std::string> block = quoted_block(page);
  ASSERT_TRUE(block.has_value()) << "docs/pareto.md lacks the markers " << kFrontsBegin << kFrontsEnd;
  if (*block != rendered) {
    const fs::path want = fs::temp_directory_path() / "eostab-pareto-docs-block.md";
    std::ofstream(want) << rendered;
    ADD_FAILURE() << "docs/pareto.md's quoted fronts differ from pareto_markdown() of " << kShippedFront
                  << "; the expected block is in " << want.string() << " (scripts/update-fronts.sh splices it in)";
  }
}

TEST(ParetoDocs, TheShippedFrontsAreTheDefaultRunAndThisBuildsNumbers) {
  const nlohmann::json j = nlohmann::json::parse(read_front_file(kShippedFront));
  // the default run of `eostab pareto scenarios/step-disturbed.toml`: its budget, seed, laws and series
  EXPECT_EQ(j["options"]["evaluations_per_point"].get<std::size_t>(), pareto::ParetoOptions{}.evaluations);
  EXPECT_EQ(j["options"]["seed"].get<std::uint64_t>(), pareto::ParetoOptions{}.seed);
  EXPECT_EQ(j["options"]["starts"].get<unsigned>(), pareto::ParetoOptions{}.starts);
  std::vector<std::string> laws;
  for (const char* t : pareto::kDefaultAddedLaws) laws.emplace_back(t);
  EXPECT_EQ(j["added_laws"].get<std::vector<std::string>>(), laws);
  EXPECT_TRUE(j["overrides"].empty());
  const pareto::ParetoResult r = pareto::result_from_json(j);
  std::map<std::string, std::size_t> points_of;  // "controller kind" -> points
  for (const pareto::Front& f : r.fronts) {
    const std::size_t n = f.kind == pareto::EffortKind::kJoint ? pareto::default_joint_bounds().size()
                                                                : pareto::default_bounds(f.kind).size();
    EXPECT_EQ(f.points.size(), n) << f.controller << " " << pareto::effort_name(f.kind);
    for (std::size_t i = 0; i < f.points.size() && i < n; ++i) {
      const pareto::Limits want = f.kind == pareto::EffortKind::kJoint
                                      ? pareto::default_joint_bounds()[i]
                                      : pareto::single_limits(f.kind, pareto::default_bounds(f.kind)[i]);
      EXPECT_EQ(f.points[i].limits, want) << f.controller << " " << pareto::effort_name(f.kind) << " " << i;
    }
  }
  EXPECT_EQ(r.fronts.size(), 5u * std::size(pareto::kSeriesKinds));  // the scenario's 3 laws and the 2 added

  // Each point (and each shipped point) again, from the scenario as tuned.
  pareto::ParetoProblem pb;
  pb.scenario_source = std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml";
  pb.scenario_text = io::read_input(pb.scenario_source, io::kScenarioFile);
  pb.add_laws = laws;
  std::vector<std::string> added;
  const std::string text = pareto::scenario_as_tuned(pb, added);
  EXPECT_EQ(added, laws);
  const auto plain_run = [&](const std::string& controller, const std::vector<std::string>& overrides) {
    const Scenario sc = load_scenario_string(text, pb.scenario_source, overrides);
    for (const ControllerSpec& c : sc.controllers)
      if (c.name == controller) {
        ControllerRun run;
        run.result = simulate(sc, c);
        run.metrics = compute_metrics(run.result, metrics_options(sc));
        run.result.controller = c.name;
        run.samples = run.result.trace.size();
        return metrics_json(run);
      }
    ADD_FAILURE() << "no controller " << controller;
    return nlohmann::json();
  };
  for (const pareto::Shipped& s : r.shipped) EXPECT_EQ(plain_run(s.controller, {}), s.metrics) << s.controller;
  std::size_t checked = 0;
  for (const pareto::Front& f : r.fronts)
    for (const pareto::Point& p : f.points) {
      if (p.overrides.empty() || !p.metrics.is_object()) continue;
      EXPECT_EQ(plain_run(f.controller, p.overrides), p.metrics)
          << f.controller << " " << pareto::effort_name(f.kind) << " "
          << pareto::bound_text(f.kind, p.limits);
      ++checked;
    }
  EXPECT_GT(checked, 40u);
}

/// The feasible point of `controller`'s front of `kind` at bound index i (nullptr: none).
const pareto::Point* front_point(const pareto::ParetoResult& r, const std::string& controller, pareto::EffortKind kind,
                                 std::size_t i) {
  for (const pareto::Front& f : r.fronts)
    if (f.controller == controller && f.kind == kind && i < f.points.size() && f.points[i].feasible)
      return &f.points[i];
  return nullptr;
}

/// The fastest feasible law at bound index i of a series, and its point.
std::pair<std::string, const pareto::Point*> fastest_at(const pareto::ParetoResult& r, pareto::EffortKind kind,
                                                        std::size_t i) {
  std::pair<std::string, const pareto::Point*> best{"", nullptr};
  for (const pareto::Front& f : r.fronts) {
    const pareto::Point* p = front_point(r, f.controller, kind, i);
    if (f.kind == kind && p != nullptr && (best.second == nullptr || p->objective < best.second->objective))
      best = {f.controller, p};
  }
  return best;
}

TEST(ParetoDocs, TheProseHoldsOnTheShippedFronts) {
  // docs/pareto.md, "What the run shows": each bullet, computed from the file
  const nlohmann::json j = nlohmann::json::parse(read_front_file(kShippedFront));
  const pareto::ParetoResult r = pareto::result_from_json(j);
  using K = pareto::EffortKind;
  // containment holds at every check
  EXPECT_EQ(j["containment"]["holds"], true);
  EXPECT_EQ(r.containment.size(), 14u);
  for (const pareto::ContainmentCheck& k : r.containment) EXPECT_TRUE(k.holds && k.exact) << k.bound;
  const std::size_t joint = pareto::default_joint_bounds().size();
  double largest_joint_peak = 0;
  for (std::size_t i = 0; i < joint; ++i) {
    SCOPED_TRACE(i);
    largest_joint_peak = std::max(largest_joint_peak, pareto::default_joint_bounds()[i][0]);
    // at equal effort the I-NFTSMC is faster than the SMC and the fixed-gain law at every bound
    const pareto::Point* inftsmc = front_point(r, "i-nftsmc", K::kJoint, i);
    const pareto::Point* smc = front_point(r, "smc", K::kJoint, i);
    const pareto::Point* fixed = front_point(r, "nftsmc-fixed", K::kJoint, i);
    ASSERT_TRUE(inftsmc != nullptr && smc != nullptr && fixed != nullptr);
    EXPECT_LT(inftsmc->objective, smc->objective);
    EXPECT_LT(inftsmc->objective, fixed->objective);
    // the ADRC is fastest at every joint bound, and none of its joint points is converged
    const auto [name, best] = fastest_at(r, K::kJoint, i);
    EXPECT_EQ(name, "adrc");
    ASSERT_NE(best, nullptr);
    EXPECT_FALSE(best->converged);
  }
  // ... and at every bound of the peak and RMS series
  for (K kind : {K::kPeak, K::kRms})
    for (std::size_t i = 0; i < pareto::default_bounds(kind).size(); ++i)
      EXPECT_EQ(fastest_at(r, kind, i).first, "adrc") << pareto::effort_name(kind) << " " << i;
  // equal chattering alone: every winner spends more than ten times the largest joint peak bound
  for (std::size_t i = 0; i < pareto::default_bounds(K::kChattering).size(); ++i) {
    const auto [name, best] = fastest_at(r, K::kChattering, i);
    ASSERT_NE(best, nullptr);
    EXPECT_GT(best->efforts[0], 10 * largest_joint_peak) << name << " at chattering bound " << i;
  }
}

}  // namespace
