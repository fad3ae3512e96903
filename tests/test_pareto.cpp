// eostab pareto on a small budget: the front is monotone (a looser bound never
// gives a worse optimum), every point satisfies its bound, the shipped point
// and each front point are reproduced by a plain run, the same seed gives the
// same fronts, and bad input is located, exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_harness.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/output.hpp"
#include "eostab/pareto/report.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_json.hpp"

namespace {

namespace fs = std::filesystem;
using namespace eostab;
using eostab::testing::run_cli;
using eostab::testing::TempDir;

std::string scenario_path(const std::string& name) { return std::string(EOSTAB_SCENARIO_DIR) + "/" + name; }

pareto::ParetoProblem small_problem() {
  pareto::ParetoProblem pb;
  pb.scenario_source = scenario_path("step-disturbed.toml");
  pb.scenario_text = io::read_input(pb.scenario_source, io::kScenarioFile);
  pb.controllers = {"smc", "nftsmc-fixed"};
  pb.bounds[pareto::EffortKind::kPeak] = {0.3, 0.15, 0.2};  // sorted by the engine
  pb.bounds[pareto::EffortKind::kRms] = {0.07, 0.1};
  pb.joint = {{0.3, 0.1, 2000}};  // peak, RMS and chattering together
  return pb;
}

pareto::ParetoOptions small_options() {
  pareto::ParetoOptions o;
  o.evaluations = 8;
  o.starts = 1;
  o.jobs = 1;
  return o;
}

const pareto::ParetoResult& small_result() {
  static const pareto::ParetoResult r = pareto::pareto(small_problem(), small_options());
  return r;
}

TEST(Pareto, FrontIsMonotoneAndEveryPointMeetsItsBound) {
  const pareto::ParetoResult& r = small_result();
  ASSERT_EQ(r.fronts.size(), 6u);  // 2 controllers x (peak, RMS, joint)
  EXPECT_EQ(r.objective, "settling_time_s");
  for (const pareto::Front& f : r.fronts) {
    SCOPED_TRACE(f.controller + " " + pareto::effort_name(f.kind));
    for (std::size_t i = 1; i < f.points.size(); ++i) EXPECT_LT(f.points[i - 1].bound, f.points[i].bound);
    std::optional<double> prev;
    for (const pareto::Point& p : f.points) {
      EXPECT_LE(p.evaluations, 8u);
      // the limits: the one bounded effort, or all three for the joint series
      for (pareto::EffortKind k : pareto::kEffortKinds) {
        const bool bounded = f.kind == pareto::EffortKind::kJoint || f.kind == k;
        EXPECT_EQ(std::isfinite(p.limits[static_cast<std::size_t>(k)]), bounded) << pareto::effort_name(k);
      }
      if (f.kind == pareto::EffortKind::kJoint) {
        EXPECT_EQ(p.limits, (pareto::Limits{0.3, 0.1, 2000}));
        EXPECT_EQ(p.bound, 0.3);
      } else {
        EXPECT_EQ(p.limits[static_cast<std::size_t>(f.kind)], p.bound);
      }
      if (!p.feasible) continue;
      // every point reports all three efforts, those of its run, each within its limit
      for (pareto::EffortKind k : pareto::kEffortKinds) {
        const std::size_t i = static_cast<std::size_t>(k);
        EXPECT_EQ(p.efforts[i], p.metrics[pareto::effort_metric(k)].get<double>()) << pareto::effort_name(k);
        EXPECT_LE(p.efforts[i], p.limits[i]) << pareto::effort_name(k);
      }
      const char* metric = pareto::effort_metric(f.kind == pareto::EffortKind::kJoint ? pareto::EffortKind::kPeak : f.kind);
      EXPECT_LE(p.effort, p.bound);
      EXPECT_EQ(p.metrics[metric].get<double>(), p.effort);
      EXPECT_EQ(p.metrics["settling_time_s"].get<double>(), p.objective);
      if (prev) {
        EXPECT_LE(p.objective, *prev) << "looser bound " << p.bound << " gave a worse optimum";
      }
      prev = p.objective;
    }
    EXPECT_TRUE(prev.has_value()) << "no feasible point at all";
  }
  // Every point records its objective at half its budget (in this same run,
  // so that no other test process pays for the fronts again).
  std::size_t feasible = 0;
  for (const pareto::Front& f : r.fronts)
    for (const pareto::Point& p : f.points) {
      SCOPED_TRACE(f.controller + " " + pareto::effort_name(f.kind) + " " + std::to_string(p.bound));
      EXPECT_GE(p.half_evaluations, 1u);
      EXPECT_LE(p.half_evaluations, 4u);  // half of 8
      EXPECT_LE(p.half_evaluations, p.evaluations);
      EXPECT_EQ(p.converged, pareto::converged(p.half_objective, p.feasible ? std::optional(p.objective) : std::nullopt));
      if (!p.half_objective) continue;
      ASSERT_TRUE(p.feasible) << "feasible at half the budget, then not";
      EXPECT_GE(*p.half_objective, p.objective);  // the second search starts from the first's optimum
      ++feasible;
    }
  EXPECT_GT(feasible, 0u);
}

TEST(Pareto, ShippedAndFrontPointsAreReproducedByAPlainRun) {
  const pareto::ParetoResult& r = small_result();
  const pareto::ParetoProblem pb = small_problem();
  const Scenario sc = load_scenario_string(pb.scenario_text, pb.scenario_source);
  const ScenarioRun run = run_scenario(sc, 1);
  for (const pareto::Shipped& s : r.shipped) {
    bool found = false;
    for (const ControllerRun& c : run.runs)
      if (c.result.controller == s.controller) {
        found = true;
        EXPECT_EQ(s.metrics, metrics_json(c)) << s.controller;
        EXPECT_EQ(*s.objective, *c.metrics.settling_time_s);
      }
    EXPECT_TRUE(found) << s.controller;
  }
  // SMC's shipped values c = 4.5, switching_gain = 1.3, λ = 0 (scenarios/step-disturbed.toml)
  ASSERT_EQ(r.shipped.size(), 2u);  // in the scenario's order: nftsmc-fixed, smc
  EXPECT_EQ(r.shipped[0].controller, "nftsmc-fixed");
  EXPECT_EQ(r.shipped[0].values, (std::vector<double>{3.0, 5.0, 1.5}));  // alpha, beta, epsilon
  EXPECT_EQ(r.shipped[1].controller, "smc");
  EXPECT_EQ(r.shipped[1].values, (std::vector<double>{4.5, 1.3, 0.0}));  // c, switching_gain, reaching_rate
  // every law on its full set of gains (the keys' declarations mark them); the
  // boundary layer only where the switching function uses one (here: sign)
  ASSERT_FALSE(r.fronts.empty());
  for (const pareto::Front& f : r.fronts) {
    std::vector<std::string> keys;
    for (const tune::Parameter& p : f.parameters) keys.push_back(p.key);
    if (f.type == "smc") {
      EXPECT_EQ(keys, (std::vector<std::string>{"c", "switching_gain", "reaching_rate"}));
    }
    if (f.type == "nftsmc-fixed") {
      EXPECT_EQ(keys, (std::vector<std::string>{"alpha", "beta", "epsilon"}));
    }
  }
  // a front point, run as a scenario with its overrides, gives its metrics
  for (const pareto::Front& f : r.fronts)
    for (const pareto::Point& p : f.points) {
      if (!p.feasible) continue;
      const Scenario tuned = load_scenario_string(pb.scenario_text, pb.scenario_source, p.overrides);
      for (const ControllerSpec& c : tuned.controllers)
        if (c.name == f.controller) {
          ControllerRun cr;
          cr.result = simulate(tuned, c);
          cr.metrics = compute_metrics(cr.result, metrics_options(tuned));
          cr.result.controller = c.name;
          cr.samples = cr.result.trace.size();
          EXPECT_EQ(metrics_json(cr), p.metrics) << f.controller << " at " << p.bound;
        }
    }
}

TEST(Pareto, ConvergedIsTheDocumentedRule) {
  // converged: half - full < 1 % of |half| (docs/pareto.md)
  EXPECT_TRUE(pareto::converged(2.0, 2.0));     // the second half found nothing better
  EXPECT_TRUE(pareto::converged(2.0, 1.985));   // moved by 0.015 < 0.02
  EXPECT_FALSE(pareto::converged(2.0, 1.97));   // moved by 0.03 >= 0.02
  EXPECT_FALSE(pareto::converged(1.0, 0.99));   // moved by exactly 1 %: not less than it
  EXPECT_FALSE(pareto::converged(std::nullopt, 1.0));  // nothing feasible at half the budget
  EXPECT_FALSE(pareto::converged(2.0, std::nullopt));
  EXPECT_TRUE(pareto::containment_holds(1.5, 1.6));
  EXPECT_TRUE(pareto::containment_holds(1.6, 1.6));
  EXPECT_FALSE(pareto::containment_holds(1.7, 1.6));
  EXPECT_FALSE(pareto::containment_holds(std::nullopt, 1.6));  // the contained law feasible, the law not
  EXPECT_TRUE(pareto::containment_holds(std::nullopt, std::nullopt));
}

TEST(Pareto, JsonReadsBackToTheSameReport) {
  // pareto.json carries everything pareto.md says: read back, it renders the
  // same page (docs/pareto.md's tables are checked this way against a shipped file)
  const pareto::ParetoResult& r = small_result();
  const nlohmann::json j = pareto::pareto_json(small_problem(), small_options(), r);
  const pareto::ParetoResult back = pareto::result_from_json(nlohmann::json::parse(j.dump(2)));
  EXPECT_EQ(pareto::pareto_markdown(back), pareto::pareto_markdown(r));
  EXPECT_EQ(pareto::pareto_csv(back), pareto::pareto_csv(r));
  const std::string md = pareto::pareto_markdown(r);
  // "equal effort" only where all three efforts are bounded
  EXPECT_NE(md.find("## At equal peak (`max_abs_u_V` <= bound; RMS and chattering free)"), std::string::npos) << md;
  EXPECT_NE(md.find("## At equal effort (peak, RMS and chattering bounded together"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.3 V, 0.1 V, 2000 V/s |"), std::string::npos) << md;
  EXPECT_THROW((void)pareto::result_from_json(nlohmann::json::parse(R"({"fronts": [{"controller": "smc"}]})")),
               pareto::ParetoError);
}

TEST(Pareto, JointBoundsAreParsedAndChecked) {
  EXPECT_EQ(pareto::parse_joint("0.4:0.12:1500"), (pareto::Limits{0.4, 0.12, 1500}));
  EXPECT_EQ(pareto::parse_joint(" 0.4 : 0.12 : 1e3 "), (pareto::Limits{0.4, 0.12, 1000}));
  EXPECT_EQ(pareto::bound_text(pareto::EffortKind::kJoint, {0.4, 0.12, 1500}), "0.4:0.12:1500");
  const auto message = [](const std::string& text) {
    try {
      (void)pareto::parse_joint(text);
    } catch (const pareto::ParetoError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("0.4:0.12"), "--joint \"0.4:0.12\": expected PEAK:RMS:TV, three bounds separated by colons, e.g. 0.4:0.12:1500");
  EXPECT_EQ(message("0.4:0.12:1500:2"), "--joint \"0.4:0.12:1500:2\": expected PEAK:RMS:TV, three bounds separated by colons, e.g. 0.4:0.12:1500");
  EXPECT_EQ(message("0.4:abc:1500"), "--joint \"0.4:abc:1500\": RMS must be a finite number > 0 (got \"abc\")");
  EXPECT_EQ(message("0:0.1:1"), "--joint \"0:0.1:1\": PEAK must be a finite number > 0 (got \"0\")");
  EXPECT_EQ(message("0.4:0.1:inf"), "--joint \"0.4:0.1:inf\": TV must be a finite number > 0 (got \"inf\")");
  // the default joint series is a chain: no bound tighter than the one before in any effort
  const std::vector<pareto::Limits> d = pareto::default_joint_bounds();
  ASSERT_GE(d.size(), 2u);
  for (std::size_t i = 1; i < d.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) EXPECT_LE(d[i - 1][k], d[i][k]) << i << " " << k;
}

TEST(Pareto, NoLawIsBeatenByALawItContains) {
  // A short run: the paper's step, two bounds, 8 candidates a point.
  pareto::ParetoProblem pb;
  pb.scenario_source = scenario_path("step.toml");
  pb.scenario_text = io::read_input(pb.scenario_source, io::kScenarioFile);
  pb.controllers = {"i-nftsmc", "nftsmc-fixed"};
  pb.bounds[pareto::EffortKind::kPeak] = {0.4, 0.6};
  pareto::ParetoOptions o = small_options();
  const pareto::ParetoResult r = pareto::pareto(pb, o);
  ASSERT_EQ(r.containment.size(), 2u);  // one check per bound
  const pareto::Front* fixed = nullptr;
  for (const pareto::Front& f : r.fronts)
    if (f.controller == "nftsmc-fixed") fixed = &f;
  ASSERT_NE(fixed, nullptr);
  for (std::size_t i = 0; i < r.containment.size(); ++i) {
    const pareto::ContainmentCheck& k = r.containment[i];
    SCOPED_TRACE(k.bound);
    EXPECT_EQ(k.law, "i-nftsmc");
    EXPECT_EQ(k.contained, "nftsmc-fixed");
    EXPECT_TRUE(k.exact) << k.note;
    ASSERT_TRUE(k.contained_objective.has_value()) << "the fixed gain found nothing feasible";
    EXPECT_EQ(*k.contained_objective, fixed->points[i].objective);
    // The I-NFTSMC with F = 0, N = 0 and the fixed law's gains runs the same
    // commands: its score at that start is the fixed law's optimum, bit for bit.
    ASSERT_TRUE(k.mapped_objective.has_value());
    EXPECT_EQ(*k.mapped_objective, *k.contained_objective);
    ASSERT_TRUE(k.law_objective.has_value());
    EXPECT_LE(*k.law_objective, *k.contained_objective);
    EXPECT_TRUE(k.holds);
  }
  // the same containment from a plain run: the I-NFTSMC at (F, N) = (0, 0)
  // with the fixed optimum's gains gives the fixed optimum's metrics
  std::vector<std::string> o2 = pb.overrides;
  for (const std::string& ov : fixed->points[0].overrides) {
    const std::string key = ov.substr(std::string("controller.nftsmc-fixed.").size());
    o2.push_back("controller.i-nftsmc." + key);
  }
  o2.insert(o2.end(), {"controller.i-nftsmc.F=0", "controller.i-nftsmc.N=0"});
  const Scenario sc = load_scenario_string(pb.scenario_text, pb.scenario_source, o2);
  for (const ControllerSpec& c : sc.controllers)
    if (c.name == "i-nftsmc") {
      const SimResult res = simulate(sc, c);
      const Metrics m = compute_metrics(res, metrics_options(sc));
      ASSERT_TRUE(m.settling_time_s.has_value());
      EXPECT_EQ(*m.settling_time_s, fixed->points[0].objective);
    }
  const nlohmann::json j = pareto::pareto_json(pb, o, r);
  EXPECT_EQ(j["containment"]["holds"], true);
  EXPECT_EQ(j["containment"]["checks"].size(), 2u);
  EXPECT_EQ(j["containment"]["inclusions"][0]["fixed"]["F"], 0.0);
  const std::string md = pareto::pareto_markdown(r);
  EXPECT_NE(md.find("Containment holds at 2 of 2 checks"), std::string::npos) << md;
}

TEST(Pareto, SameSeedSameFrontsAtAnyJobs) {
  pareto::ParetoProblem pb = small_problem();
  pb.bounds.erase(pareto::EffortKind::kRms);
  pareto::ParetoOptions o = small_options();
  o.starts = 2;
  o.jobs = 1;
  const pareto::ParetoResult a = pareto::pareto(pb, o);
  o.jobs = 2;
  const pareto::ParetoResult b = pareto::pareto(pb, o);
  nlohmann::json ja = pareto::pareto_json(pb, o, a), jb = pareto::pareto_json(pb, o, b);
  ja.erase("seconds");
  jb.erase("seconds");
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(pareto::pareto_csv(a), pareto::pareto_csv(b));
}

TEST(Pareto, PlanBeyondTheLimitIsRefusedBeforeWork) {
  pareto::ParetoProblem pb = small_problem();
  pb.joint.clear();
  pareto::ParetoOptions o = small_options();
  o.evaluations = 5000;
  // 2 controllers x 5 bounds x 5000 = 50000: at the limit, accepted
  EXPECT_EQ(pareto::plan_evaluations(pb, o), 50000u);
  EXPECT_NO_THROW(pareto::validate(pb, o));
  pb.bounds[pareto::EffortKind::kChattering] = {50};
  EXPECT_EQ(pareto::plan_evaluations(pb, o), 60000u);
  try {
    pareto::validate(pb, o);
    FAIL() << "a plan of 60000 candidates was accepted";
  } catch (const pareto::ParetoError& e) {
    EXPECT_NE(std::string(e.what()).find("up to 60000 candidates"), std::string::npos) << e.what();
  }
}

TEST(ParetoCli, BadInputIsLocatedExitsTwoAndWritesNothing) {
  const TempDir ws;
  const std::string sc = scenario_path("step-disturbed.toml");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"--peak", "0.2,abc"}, "--peak \"0.2,abc\": item 2 is not a finite number (got \"abc\")"},
      {{"--rms", "0.1,,0.2"}, "--rms \"0.1,,0.2\": item 2 is empty"},
      {{"--peak", "-0.1"}, "--peak \"-0.1\": item 1 must lie in"},
      {{"--controller", "lqr"},
       "--controller lqr: the scenario has no such controller (it has i-nftsmc, nftsmc-fixed, smc, adrc, pid)"},
      {{"--add-law", "lqr"}, "--add-law lqr: not a controller type with gains"},
      {{"--param", "smc.c=1:0"}, "--param"},
      {{"--param", "smc.zeta=1:2"}, "zeta"},
      {{"--evaluations", "5000"}, "above the limit of 50000"},
      {{"--objective", "setling_time_s"}, "did you mean \"settling_time_s\""},
      {{"--joint", "0.4:abc:1500"}, "--joint \"0.4:abc:1500\": RMS must be a finite number > 0 (got \"abc\")"},
      {{"--joint", "0.4:0.12"}, "--joint \"0.4:0.12\": expected PEAK:RMS:TV"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"pareto", sc, "--out", "o", "--no-figures"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(ws.path(), args);
    EXPECT_EQ(r.status, 2) << c.args.front() << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(ws / "o")) << c.args.front();
  }
}

TEST(ParetoCli, WritesTheFrontsThroughTheTransaction) {
  const TempDir ws;
  const auto r = run_cli(ws.path(), {"pareto", scenario_path("step-disturbed.toml"), "--out", "o", "--controller", "smc",
                                     "--peak", "0.2,0.3", "--evaluations", "6", "--starts", "1", "--jobs", "1"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"pareto.json", "pareto.csv", "pareto.md", "scenario.toml", "figures/pareto-peak.png",
                        "figures/pareto-peak.svg"})
    EXPECT_TRUE(fs::exists(ws / "o" / f)) << f;
  const auto j = nlohmann::json::parse(eostab::testing::read_text(ws / "o" / "pareto.json"));
  ASSERT_EQ(j["fronts"].size(), 1u);
  EXPECT_EQ(j["fronts"][0]["points"].size(), 2u);
  EXPECT_EQ(j["options"]["evaluations_per_point"], 6);
  EXPECT_EQ(j["options"]["half_budget"], 3);
  EXPECT_EQ(j["added_laws"], (nlohmann::json{"adrc", "pid"}));  // the default --add-law
  for (const auto& p : j["fronts"][0]["points"]) {
    ASSERT_TRUE(p.contains("converged"));
    if (p["half_objective"].is_number() && p["objective"].is_number()) {
      EXPECT_EQ(p["converged"].get<bool>(),
                pareto::converged(p["half_objective"].get<double>(), p["objective"].get<double>()));
    }
  }
  // the added laws are in the scenario as tuned: it loads, with them
  const Scenario tuned = load_scenario_string(eostab::testing::read_text(ws / "o" / "scenario.toml"), "scenario.toml");
  ASSERT_EQ(tuned.controllers.size(), 5u);
  EXPECT_EQ(tuned.controllers[3].type, "adrc");
  EXPECT_EQ(tuned.controllers[4].type, "pid");
  // the CSV has a header and one row per point
  EXPECT_EQ(eostab::testing::lines_of(eostab::testing::read_text(ws / "o" / "pareto.csv")).size(), 3u);
}

}  // namespace
