// eostab serve without a socket: decimation, ranking, sliders, the parameter
// list, request parsing, limits, file access, export, result reuse and the
// per-client gate (eostab/serve/api.hpp, session.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "cli_harness.hpp"
#include "eostab/signal/signals.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/serve/api.hpp"
#include "eostab/serve/session.hpp"
#include "eostab/analysis/run_json.hpp"

using namespace eostab;
using namespace eostab::serve;
using nlohmann::json;

namespace {



/// The ApiError a callable throws (fails the test if it throws none).
template <class F>
ApiError api_error(F&& f) {
  try {
    f();
  } catch (const ApiError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an ApiError";
  return ApiError(0, "");
}

/// A short scenario with two controllers (0.5 s at 10 kHz).
/// A short scenario with two controllers (tests/data/small-step.toml).
const std::string kSmall = eostab::testing::fixture("small-step.toml");

}  // namespace

// ---- decimation -------------------------------------------------------------

TEST(ServeDecimate, MinAndMaxOfEveryColumnInTheOrderTheyOccur) {
  // 100 samples, t = 0.1 i; y is 0 but y[37] = 5 and y[42] = -3.
  std::vector<double> t(100), y(100, 0.0), z(55);
  for (std::size_t i = 0; i < 100; ++i) t[i] = 0.1 * static_cast<double>(i);
  y[37] = 5.0;
  y[42] = -3.0;
  for (std::size_t i = 0; i < 55; ++i) z[i] = static_cast<double>(i);  // a run that stopped at sample 54
  const Decimated d = decimate_minmax(t, {y, z}, 0.0, 9.9, 10);       // 10 columns of 10 samples
  ASSERT_EQ(d.t_s.size(), 20u);
  for (std::size_t b = 0; b < 10; ++b) {
    EXPECT_DOUBLE_EQ(d.t_s[2 * b], t[10 * b]);
    EXPECT_DOUBLE_EQ(d.t_s[2 * b + 1], t[10 * b + 9]);
  }
  // Column 3 (samples 30-39): min 0 first (at 30), then max 5 (at 37).
  EXPECT_EQ(d.series[0][6], 0.0);
  EXPECT_EQ(d.series[0][7], 5.0);
  // Column 4 (40-49): max 0 at 40 comes before min -3 at 42.
  EXPECT_EQ(d.series[0][8], 0.0);
  EXPECT_EQ(d.series[0][9], -3.0);
  // The short series: column 5 holds samples 50-54 only, columns 6-9 nothing.
  EXPECT_EQ(d.series[1][10], 50.0);
  EXPECT_EQ(d.series[1][11], 54.0);
  for (std::size_t k = 12; k < 20; ++k) EXPECT_TRUE(std::isnan(d.series[1][k])) << k;
}

TEST(ServeDecimate, AWindowAndASmallTraceAreReturnedSampleBySample) {
  std::vector<double> t(100), y(100);
  for (std::size_t i = 0; i < 100; ++i) {
    t[i] = 0.1 * static_cast<double>(i);
    y[i] = std::sin(t[i]);
  }
  // [2.0, 2.95] holds samples 20..29: 10 samples for 5 columns = 2 per column, kept as they are.
  const Decimated d = decimate_minmax(t, {y}, 2.0, 2.95, 5);
  ASSERT_EQ(d.t_s.size(), 10u);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(d.t_s[k], t[20 + k]);
    EXPECT_EQ(d.series[0][k], y[20 + k]);
  }
  // An empty window gives nothing.
  EXPECT_TRUE(decimate_minmax(t, {y}, 20.0, 30.0, 5).t_s.empty());
}

TEST(ServeDecimate, EveryExtremeOfTheFullTraceSurvives) {
  // A noisy trace of 20001 samples onto 777 columns, checked against a brute-force scan.
  const std::size_t n = 20001, columns = 777;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> t(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = 1e-3 * static_cast<double>(i);
    y[i] = std::sin(t[i]) + 0.1 * noise(rng);
  }
  y[12345] = 9.0;  // a single-sample spike
  const Decimated d = decimate_minmax(t, {y}, 0.0, 20.0, columns);
  ASSERT_EQ(d.t_s.size(), 2 * columns);
  for (std::size_t b = 0; b < columns; ++b) {
    const std::size_t lo = b * n / columns, hi = (b + 1) * n / columns;
    double mn = y[lo], mx = y[lo];
    for (std::size_t i = lo; i < hi; ++i) {
      mn = std::min(mn, y[i]);
      mx = std::max(mx, y[i]);
    }
    const double a = d.series[0][2 * b], c = d.series[0][2 * b + 1];
    EXPECT_EQ(std::min(a, c), mn) << b;
    EXPECT_EQ(std::max(a, c), mx) << b;
  }
  EXPECT_EQ(*std::max_element(d.series[0].begin(), d.series[0].end()), 9.0);
}

// ---- ranking, metric columns -------------------------------------------------

TEST(ServeBest, LowestWinsTiesAreSharedDivergedAndUndefinedTakeNoPart) {
  const auto run = [](const std::string& name, double iae, std::optional<double> settling, double overshoot,
                      bool diverged) {
    auto r = std::make_shared<ControllerRun>();
    r->result.controller = name;
    r->result.diverged = diverged;
    r->metrics.iae = iae;
    r->metrics.settling_time_s = settling;
    r->metrics.overshoot_pct = overshoot;
    return std::shared_ptr<const ControllerRun>(r);
  };
  const json best = best_per_metric({run("a", 0.5, 2.0, 1.0, false), run("b", 0.25, std::nullopt, 1.0, false),
                                     run("c", 0.1, 1.0, 0.0, true)});
  EXPECT_EQ(best["iae_rad_s"], json({"b"}));               // c is lower but diverged
  EXPECT_EQ(best["settling_time_s"], json({"a"}));         // b never settled
  EXPECT_EQ(best["overshoot_pct"], json({"a", "b"}));      // a tie
  EXPECT_FALSE(best.contains("peak_rad"));                 // no "better" direction
  EXPECT_EQ(best["rise_time_s"], json::array());           // undefined for all
}

TEST(ServeBest, TheMetricColumnsAreTheKeysOfMetricsJson) {
  ControllerRun r;
  const json m = metrics_json(r);
  for (const json& c : metric_columns_json()) EXPECT_TRUE(m.contains(c["key"].get<std::string>())) << c["key"];
}

// ---- sliders and the parameter list -------------------------------------------

TEST(ServeSlider, DerivedFromTheKeyTablesRange) {
  const schema::Section& nft = schema::section("controller.i-nftsmc");
  // F >= 0, at 4: a decade either side on a log scale.
  const json f = slider_json(*schema::find(nft, "F"), 4.0);
  EXPECT_EQ(f["scale"], "log");
  EXPECT_DOUBLE_EQ(f["min"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(f["max"].get<double>(), 40.0);
  // N >= 0 at 0 (off): linear from 0 to 4 (4 x max(value, default, 1)).
  const json n = slider_json(*schema::find(nft, "N"), 0.0);
  EXPECT_EQ(n["scale"], "linear");
  EXPECT_EQ(n["min"], 0.0);
  EXPECT_EQ(n["max"], 4.0);
  // g, an odd integer at 5: 1 .. 11 in steps of 2.
  const json g = slider_json(*schema::find(nft, "g"), 5.0);
  EXPECT_EQ(g["min"], 1.0);
  EXPECT_EQ(g["max"], 11.0);
  EXPECT_EQ(g["step"], 2.0);
  // settling_band in (0, 1): the open range, pulled in by 1/1000 of it.
  const json band = slider_json(*schema::find(schema::section("metrics"), "settling_band"), 0.02);
  EXPECT_DOUBLE_EQ(band["min"].get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(band["max"].get<double>(), 0.999);
  // phase_rad, any real, at 2: value ± 2|value|.
  const json phase = slider_json(*schema::find(schema::section("reference.sine"), "phase_rad"), 2.0);
  EXPECT_EQ(phase["min"], -2.0);
  EXPECT_EQ(phase["max"], 6.0);
  // computation_delay_samples, integers 0..64: the whole range.
  const json delay = slider_json(*schema::find(schema::section("simulation"), "computation_delay_samples"), 0.0);
  EXPECT_EQ(delay["min"], 0.0);
  EXPECT_EQ(delay["max"], 64.0);
  EXPECT_EQ(delay["step"], 1.0);
}

TEST(ServeParameters, EveryTunableKeyOfTheScenarioWithItsValueUnitAndRange) {
  const json p = parameters_json({eostab::testing::shipped_scenario("sine-disturbed.toml"), "sine-disturbed.toml", {}}, Limits{});
  std::vector<std::string> ids;
  for (const json& g : p["groups"]) ids.push_back(g["id"]);
  EXPECT_EQ(ids, (std::vector<std::string>{"controller.i-nftsmc", "controller.nftsmc-fixed", "controller.smc", "plant",
                                            "friction", "reference", "disturbance.0", "metrics"}));
  const json& nft = p["groups"][0];
  const schema::Section& sec = schema::section("controller.i-nftsmc");
  std::size_t expected = 0;
  for (const schema::Param& k : sec.params)
    if (k.type != schema::Type::kString && k.key != "type") ++expected;
  ASSERT_EQ(nft["params"].size(), expected);
  for (const json& e : nft["params"]) {
    const schema::Param* k = schema::find(sec, e["key"].get<std::string>());
    ASSERT_NE(k, nullptr) << e["key"];
    EXPECT_EQ(e["set"], "controller.i-nftsmc." + k->key);
    EXPECT_EQ(e["unit"], k->unit);
    EXPECT_EQ(e["range"], schema::range_text(*k));
    EXPECT_EQ(e["description"], k->description);
  }
  const auto value = [](const json& group, const std::string& key) {
    for (const json& e : group["params"])
      if (e["key"] == key) return e;
    return json();
  };
  EXPECT_EQ(value(nft, "F")["value"], 4.0);  // from the file
  EXPECT_EQ(value(nft, "F")["in_file"], true);
  EXPECT_EQ(value(nft, "boundary_layer")["value"], 0.01);  // the key table's default
  EXPECT_EQ(value(nft, "boundary_layer")["in_file"], false);
  EXPECT_EQ(value(nft, "switching")["value"], "sign");
  EXPECT_EQ(value(p["groups"][6], "amplitude_rad_s2")["value"], 0.1);
  EXPECT_EQ(value(p["groups"][6], "amplitude_rad_s2")["set"], "disturbance.0.amplitude_rad_s2");
}

TEST(ServeParameters, TheTruePlantInheritsTheNominalValues) {
  const std::string text = std::string(kSmall) + "[plant]\ninertia_kg_m2 = 0.7\n[plant.actual]\nresistance_ohm = 9.0\n";
  const json p = parameters_json({text, "x.toml", {}}, Limits{});
  const json* actual = nullptr;
  for (const json& g : p["groups"])
    if (g["id"] == "plant.actual") actual = &g;
  ASSERT_NE(actual, nullptr);
  for (const json& e : (*actual)["params"]) {
    if (e["key"] == "resistance_ohm") {
      EXPECT_EQ(e["value"], 9.0);
    } else if (e["key"] == "inertia_kg_m2") {
      EXPECT_EQ(e["value"], 0.7);  // [plant]'s
    } else if (e["key"] == "amplifier_gain") {
      EXPECT_EQ(e["value"], 11.0);  // the table default, via [plant]
    }
  }
}

// ---- requests, errors, limits ---------------------------------------------------

TEST(ServeRequest, MalformedJsonUnknownKeysAndWrongTypesAre400s) {
  const Limits lim;
  EXPECT_EQ(std::string(api_error([] { (void)parse_body("{\"scenario\": "); }).what()).rfind(
                "request body: malformed JSON: parse error at line 1, column 14", 0),
            0u);
  EXPECT_STREQ(api_error([] { (void)parse_body("[1]"); }).what(), "request body: expected a JSON object (got an array)");
  EXPECT_STREQ(api_error([] { (void)parse_body(""); }).what(), "request body: empty (expected a JSON object)");
  const auto sim = [&](const json& body) { return api_error([&] { (void)parse_simulate_request(body, lim); }); };
  EXPECT_STREQ(sim({{"scenario", "x"}, {"scenaro", 1}}).what(),
               "request body: unknown key \"scenaro\" (expected: scenario, source, overrides, client, seq, points, "
               "window, preview, lookahead, format, dtype)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"preview", 1}}).what(), "request body: preview: expected true or false (got 1)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"lookahead", "yes"}}).what(),
               "request body: lookahead: expected true or false (got \"yes\")");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"dtype", "int8"}}).what(),
               "request body: dtype: expected \"float32\" or \"float64\" (got \"int8\")");
  EXPECT_TRUE(parse_simulate_request({{"scenario", "x"}, {"preview", true}}, lim).preview);
  EXPECT_EQ(parse_simulate_request({{"scenario", "x"}, {"format", "binary"}, {"dtype", "float64"}}, lim).dtype,
            Dtype::kFloat64);
  EXPECT_EQ(parse_simulate_request({{"scenario", "x"}}, lim).format, Format::kJson);  // JSON is the default
  EXPECT_STREQ(sim({{"source", "a"}}).what(), "request body: missing key \"scenario\" (the scenario's TOML text)");
  EXPECT_STREQ(sim({{"scenario", 3}}).what(), "request body: scenario: expected the TOML text as a string (got a number)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"overrides", "F=1"}}).what(),
               "request body: overrides: expected an array of \"KEY=VALUE\" strings (got a string)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"points", 5}}).what(),
               "request body: points: expected an integer in [16, 4096] (got 5)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"client", "a b"}, {"seq", 1}}).what(),
               "request body: client: expected 1 to 64 characters of A-Z a-z 0-9 - _ . (got \"a b\")");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"client", "a"}}).what(),
               "request body: seq: required with \"client\" (a number that increases with every request)");
  EXPECT_STREQ(sim({{"scenario", "x"}, {"window", {2, 1}}}).what(),
               "request body: window: expected [t0_s, t1_s] with t0_s < t1_s, or null (got [2,1])");
  const SimulateRequest ok = parse_simulate_request(
      {{"scenario", "x"}, {"source", "/home/me/my.toml"}, {"client", "p-1"}, {"seq", 7}, {"points", 640}}, lim);
  EXPECT_EQ(ok.scenario.source, "my.toml");  // a label: the last component only
  EXPECT_EQ(ok.seq, 7u);
  EXPECT_EQ(ok.points, 640u);
}

TEST(ServeRequest, AScenarioProblemIsTheCliMessageLocatedAtTheOverride) {
  const std::string text = eostab::testing::shipped_scenario("sine-disturbed.toml");
  const ApiError e = api_error([&] { (void)load_checked({text, "sine-disturbed.toml", {"controller.i-nftsmc.F=-1"}}, {}); });
  EXPECT_EQ(e.status(), 400);
  const json b = e.body();
  EXPECT_EQ(b["set"], "controller.i-nftsmc.F=-1");
  EXPECT_EQ(b["set_key"], "controller.i-nftsmc.F");
  // The same line `eostab run` prints after "eostab: ".
  const eostab::testing::TempDir dir;
  const eostab::testing::CliResult run =
      eostab::testing::run_cli(dir.path(), {"run", std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml", "--set",
                                    "controller.i-nftsmc.F=-1", "--out", (dir / "o").string()});
  EXPECT_EQ(run.status, 2);
  EXPECT_EQ("eostab: " + b["error"].get<std::string>() + "\n", run.err);
  // An unknown key and a malformed file are located too.
  const json unknown = api_error([&] { (void)load_checked({text, "s.toml", {"plant.inertia_kg_m=1"}}, {}); }).body();
  EXPECT_EQ(unknown["error"],
            "--set plant.inertia_kg_m=1: unknown key \"inertia_kg_m\" in [plant]; did you mean \"inertia_kg_m2\"?");
  const json malformed = api_error([] { (void)load_checked({"name = \"x\"\nduration_s = ", "mine.toml", {}}, {}); }).body();
  EXPECT_EQ(malformed["file"], "mine.toml");
  EXPECT_EQ(malformed["line"], 2);
}

TEST(ServeRequest, LimitsOnDurationStepsSamplesAndControllers) {
  Limits lim;
  lim.max_duration_s = 1.0;
  const json d = api_error([&] { (void)load_checked({kSmall, "s.toml", {"duration_s=2"}}, lim); }).body();
  EXPECT_EQ(d["error"],
            "s.toml: duration_s: at most 1 s of simulated time per request in eostab serve (--max-duration) (got 2)");
  lim = Limits{};
  lim.max_steps = 9999;  // 0.5 s at 1e-4 s = 5000 steps x 2 controllers = 10000
  const json s = api_error([&] { (void)load_checked({kSmall, "s.toml", {}}, lim); }).body();
  EXPECT_EQ(s["key"], "simulation.dt_s");
  EXPECT_NE(s["error"].get<std::string>().find("5000 steps of 0.0001 s x 2 controllers = 10000"), std::string::npos)
      << s["error"];
  lim.max_steps = 10000;
  EXPECT_NO_THROW((void)load_checked({kSmall, "s.toml", {}}, lim));
  lim.max_samples = 1001;  // 501 logged samples (1 ms) x 2
  EXPECT_EQ(api_error([&] { (void)load_checked({kSmall, "s.toml", {}}, lim); }).body()["key"], "simulation.log_period_s");
  lim = Limits{};
  lim.max_controllers = 1;
  EXPECT_EQ(api_error([&] { (void)load_checked({kSmall, "s.toml", {}}, lim); }).body()["key"], "controller");
}

TEST(ServeRequest, AFileNamedInARequestIsNeverOpened) {
  // A real, valid base-rate profile: loading with file access reads it, the server's load refuses.
  const eostab::testing::TempDir dir;
  eostab::testing::write_text(dir / "rate.csv", "t_s,rate_rad_s\n0,0\n1,0.1\n");
  const std::string path = (dir / "rate.csv").string();
  const std::string text = std::string(kSmall) + "[base_motion]\nprofile = \"csv\"\nfile = \"" + path + "\"\n";
  EXPECT_NO_THROW((void)load_scenario_string(text, "x.toml"));
  const json e = api_error([&] { (void)load_checked({text, "x.toml", {}}, {}); }).body();
  EXPECT_EQ(e["key"], "base_motion.file");
  EXPECT_NE(e["error"].get<std::string>().find("may not open files"), std::string::npos) << e["error"];
  // The same through overrides, and through the export.
  const std::vector<std::string> sets{"base_motion.profile=csv", "base_motion.file=" + path};
  EXPECT_EQ(api_error([&] { (void)load_checked({kSmall, "x.toml", sets}, {}); }).status(), 400);
  EXPECT_EQ(api_error([&] { (void)export_json({kSmall, "x.toml", sets}, {}); }).status(), 400);
}

TEST(ServeExport, TheExportedFileRunsToTheSameBits) {
  const std::string text = eostab::testing::shipped_scenario("step-disturbed.toml");
  const std::vector<std::string> sets{"controller.i-nftsmc.F=5.25", "plant.inertia_kg_m2=0.7", "duration_s=2"};
  const json e = export_json({text, "step-disturbed.toml", sets}, {});
  EXPECT_EQ(e["filename"], "step-disturbed-tuned.toml");
  EXPECT_EQ(export_json({text, "step-disturbed.toml", {}}, {})["filename"], "step-disturbed.toml");
  const std::string toml = e["toml"];
  EXPECT_EQ(toml.rfind("# Exported by eostab serve from step-disturbed.toml\n#   --set controller.i-nftsmc.F=5.25\n", 0), 0u);
  const ScenarioRun a = run_scenario(load_scenario_string(text, "a", sets), 1);
  const ScenarioRun b = run_scenario(load_scenario_string(toml, "b"), 1);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].result.trace.theta_rad, b.runs[i].result.trace.theta_rad);
    EXPECT_EQ(metrics_json(a.runs[i]), metrics_json(b.runs[i]));
  }
}

// ---- result reuse ------------------------------------------------------------------

TEST(ServeReuse, OnlyTheControllerWhoseParametersChangedIsSimulatedAgain) {
  RunCache cache;
  const auto run = [&](const std::vector<std::string>& sets, std::vector<std::string>& reused) {
    const ScenarioInput in{kSmall, "s.toml", sets};
    return run_with_reuse(load_checked(in, {}), in, &cache, 1, &reused);
  };
  std::vector<std::string> reused;
  (void)run({"controller.i-nftsmc.F=5"}, reused);
  EXPECT_TRUE(reused.empty());
  reused.clear();
  const PageRun second = run({"controller.i-nftsmc.F=6"}, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"smc"});
  // Reused or not, every result is what a fresh run gives, bit for bit.
  const ScenarioRun fresh = run_scenario(load_scenario_string(kSmall, "s.toml", {"controller.i-nftsmc.F=6"}), 1);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(second.runs[i]->result.trace.theta_rad, fresh.runs[i].result.trace.theta_rad);
    EXPECT_EQ(metrics_json(*second.runs[i]), metrics_json(fresh.runs[i]));
  }
  reused.clear();
  const PageRun third = run({"controller.i-nftsmc.F=6", "controller.smc.c=3"}, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"i-nftsmc"});
  // `second` still holds its smc result: it was not lent out for the new smc run.
  EXPECT_EQ(second.runs[1]->result.trace.theta_rad, fresh.runs[1].result.trace.theta_rad);
  reused.clear();
  (void)run({"controller.i-nftsmc.F=6", "controller.smc.c=3", "plant.inertia_kg_m2=0.7"}, reused);
  EXPECT_TRUE(reused.empty());  // the plant is everyone's
  reused.clear();
  (void)run({"controller.i-nftsmc.F=6", "controller.smc.c=3", "plant.inertia_kg_m2=0.7"}, reused);
  EXPECT_EQ(reused, (std::vector<std::string>{"i-nftsmc", "smc"}));
  reused.clear();
  const std::vector<std::string> renamed{"controller.i-nftsmc.F=6", "controller.smc.c=3", "plant.inertia_kg_m2=0.7",
                                         "controller.smc.name=s"};
  const double* lent = cache.runs[0]->result.trace.theta_rad.data();
  const PageRun last = run(renamed, reused);
  EXPECT_EQ(last.runs[0]->result.trace.theta_rad.data(), lent);  // the same storage, written again
  EXPECT_TRUE(reused.empty());  // a rename changes which controller later overrides address
  // Both ran into storage lent by cached results nothing else held: still the bits of a fresh run.
  const ScenarioRun fresh_last = run_scenario(load_scenario_string(kSmall, "s.toml", renamed), 1);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(last.runs[i]->result.trace.theta_rad, fresh_last.runs[i].result.trace.theta_rad);
    EXPECT_EQ(metrics_json(*last.runs[i]), metrics_json(fresh_last.runs[i]));
  }
  EXPECT_EQ(third.runs[1]->result.controller, "smc");  // what `third` holds is untouched
}

// ---- the gate: a queue of one per client, a limit over all --------------------------

namespace {
template <class Pred>
bool eventually(Pred p) {
  for (int i = 0; i < 5000; ++i) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}
}  // namespace

TEST(ServeGate, AnonymousRequestsRunOrGet503AtTheLimit) {
  SimulationGate g(1, 4);
  EXPECT_EQ(g.enter("", 0).outcome, SimulationGate::Outcome::kRun);
  EXPECT_EQ(g.enter("", 0).outcome, SimulationGate::Outcome::kBusy);
  EXPECT_EQ(g.enter("page", 1).outcome, SimulationGate::Outcome::kBusy);
  g.leave("");
  EXPECT_EQ(g.enter("", 0).outcome, SimulationGate::Outcome::kRun);
  g.leave("");
  EXPECT_EQ(g.running(), 0u);
}

TEST(ServeGate, ANewerRequestReplacesTheWaitingOneAndAnOlderSeqIsStale) {
  SimulationGate g(2, 4);
  ASSERT_EQ(g.enter("p", 1).outcome, SimulationGate::Outcome::kRun);
  SimulationGate::Decision second, third;
  std::thread t2([&] { second = g.enter("p", 2); });
  ASSERT_TRUE(eventually([&] { return g.waiting() == 1; }));
  std::thread t3([&] { third = g.enter("p", 3); });
  t2.join();  // replaced by 3 at once
  EXPECT_EQ(second.outcome, SimulationGate::Outcome::kSuperseded);
  EXPECT_EQ(second.newest_seq, 3u);
  ASSERT_TRUE(eventually([&] { return g.waiting() == 1; }));
  EXPECT_EQ(g.running(), 1u);  // 3 waits for 1
  g.leave("p");
  t3.join();
  EXPECT_EQ(third.outcome, SimulationGate::Outcome::kRun);
  EXPECT_EQ(g.enter("p", 2).outcome, SimulationGate::Outcome::kStale);
  EXPECT_EQ(g.enter("p", 3).outcome, SimulationGate::Outcome::kStale);
  g.leave("p");
  EXPECT_EQ(g.enter("p", 4).outcome, SimulationGate::Outcome::kRun);
  g.leave("p");
}

TEST(ServeGate, TooManyActiveClientsGet503AndIdleOnesMakeRoom) {
  SimulationGate g(8, 2);
  ASSERT_EQ(g.enter("a", 1).outcome, SimulationGate::Outcome::kRun);
  ASSERT_EQ(g.enter("b", 1).outcome, SimulationGate::Outcome::kRun);
  EXPECT_EQ(g.enter("c", 1).outcome, SimulationGate::Outcome::kBusy);  // a and b are running
  g.leave("a");
  EXPECT_EQ(g.enter("c", 1).outcome, SimulationGate::Outcome::kRun);  // a was idle: dropped
  EXPECT_EQ(g.clients(), 2u);
  g.leave("b");
  g.leave("c");
}

TEST(ServeGate, IdleClientsAreForgottenWithTheirCache) {
  SimulationGate g(2, 8, std::chrono::milliseconds(0));
  ASSERT_EQ(g.enter("a", 5).outcome, SimulationGate::Outcome::kRun);
  g.leave("a");
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(g.enter("b", 1).outcome, SimulationGate::Outcome::kRun);  // forgets a
  EXPECT_EQ(g.clients(), 1u);
  g.leave("b");
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(g.enter("a", 1).outcome, SimulationGate::Outcome::kRun);  // a new client: seq 1 is not stale
  g.leave("a");
}

TEST(ServeGate, ShutdownReleasesTheWaitingRequests) {
  SimulationGate g(2, 4);
  ASSERT_EQ(g.enter("p", 1).outcome, SimulationGate::Outcome::kRun);
  SimulationGate::Decision waiting;
  std::thread t([&] { waiting = g.enter("p", 2); });
  ASSERT_TRUE(eventually([&] { return g.waiting() == 1; }));
  g.shutdown();
  t.join();
  EXPECT_EQ(waiting.outcome, SimulationGate::Outcome::kBusy);
  g.leave("p");
}

// ---- preview, binary answers, the look-ahead store (issue 24) ------------------------

namespace {

/// A binary answer (docs/serve.md, "Binary answers"), read back as the page reads it.
struct BinaryAnswer {
  json header;
  std::vector<std::vector<double>> arrays;  ///< in the header's "arrays" order
};

BinaryAnswer read_binary_answer(const std::string& bytes) {
  BinaryAnswer a;
  EXPECT_GE(bytes.size(), 12u);
  if (bytes.size() < 12) return a;
  const auto u = [&](std::size_t at, int n) {
    std::uint64_t v = 0;
    for (int b = n - 1; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(b)]);
    return v;
  };
  EXPECT_EQ(bytes.substr(0, 4), "EOSB");
  EXPECT_EQ(u(4, 2), static_cast<std::uint64_t>(kBinaryVersion));
  const std::size_t elem = u(6, 2);
  const std::size_t h = u(8, 4);
  const std::size_t offset = 12 + h;
  EXPECT_EQ(offset % 8, 0u);
  a.header = json::parse(bytes.substr(12, h));
  const std::size_t n = a.header["binary"]["length"];
  EXPECT_EQ(elem, a.header["binary"]["dtype"] == "float64" ? 8u : 4u);
  const std::size_t count = a.header["binary"]["arrays"].size();
  EXPECT_EQ(bytes.size(), offset + count * n * elem);
  for (std::size_t k = 0; k < count; ++k) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = offset + (k * n + i) * elem;
      if (elem == 8) {
        const std::uint64_t raw = u(at, 8);
        std::memcpy(&v[i], &raw, 8);
      } else {
        const auto raw = static_cast<std::uint32_t>(u(at, 4));
        float f = 0;
        std::memcpy(&f, &raw, 4);
        v[i] = f;
      }
    }
    a.arrays.push_back(std::move(v));
  }
  return a;
}

/// The JSON answer's array named as in a binary header ("t_s", "controllers[1].u_V").
const json& json_array_named(const json& answer, const std::string& name) {
  if (name.rfind("controllers[", 0) != 0) return answer[name];
  const std::size_t close = name.find(']');
  return answer["controllers"][std::stoul(name.substr(12, close - 12))][name.substr(close + 2)];
}

PageRun page_run(const std::string& text, const std::vector<std::string>& sets, bool preview) {
  const ScenarioInput in{text, "s.toml", sets};
  const Scenario sc = load_checked(in, {});
  return run_with_reuse(preview ? preview_scenario(sc) : sc, in, nullptr, 0, nullptr, Keep::kLast,
                        preview ? MetricsMode::kSkip : MetricsMode::kCompute);
}

}  // namespace

TEST(ServePreview, ThePreviewRunsAtTheCoarserOfTheControlAndLogPeriods) {
  const Scenario sc = load_checked({eostab::testing::shipped_scenario("sine-disturbed.toml"), "s.toml", {}}, {});
  ASSERT_EQ(sc.simulation.dt_s, 1e-4);
  ASSERT_EQ(sc.simulation.control_period_s, 1e-4);
  ASSERT_EQ(sc.simulation.log_period_s, 1e-3);
  const Scenario p = preview_scenario(sc);
  EXPECT_EQ(p.simulation.dt_s, 1e-3);  // 10 times fewer steps: 20,000 instead of 200,000
  EXPECT_EQ(p.simulation.control_period_s, 1e-3);
  EXPECT_EQ(p.simulation.log_period_s, 1e-3);
  EXPECT_EQ(step_count(p) * 10, step_count(sc));
  // A law slower than the log: the preview runs at the control period and logs at it.
  Scenario slow = sc;
  slow.simulation.control_period_s = 2e-3;
  EXPECT_EQ(preview_scenario(slow).simulation.dt_s, 2e-3);
  EXPECT_EQ(preview_scenario(slow).simulation.log_period_s, 2e-3);
}

TEST(ServePreview, LabelledWithoutMetricsAndItsThetaWithinABoundOfTheExactRun) {
  // The paper's sine scenario (20 s, law at 10 kHz): the preview runs it at 1 kHz.
  const std::string text = eostab::testing::shipped_scenario("sine-disturbed.toml");
  const PageRun exact = page_run(text, {}, false);
  const PageRun preview = page_run(text, {}, true);
  SimulateRequest req;
  req.points = 800;
  req.preview = true;
  const json p = json::parse(simulate_response(preview, req));
  req.preview = false;
  const json e = json::parse(simulate_response(exact, req));
  EXPECT_EQ(p["preview"], true);
  EXPECT_FALSE(e.contains("preview"));
  EXPECT_FALSE(p.contains("best"));
  EXPECT_TRUE(e.contains("best"));
  EXPECT_EQ(p["dt_s"], 1e-3);
  EXPECT_EQ(e["dt_s"], 1e-4);
  ASSERT_EQ(p["controllers"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(p["controllers"][i].contains("metrics")) << i;
    EXPECT_TRUE(e["controllers"][i].contains("metrics")) << i;
  }
  // Both log every 1 ms: the same 20,001 sample times, compared sample by sample.
  // Measured (Release, x86-64): max |θ_preview − θ_exact| is 9.1e-5 rad (I-NFTSMC),
  // 1.18e-4 rad (NFTSMC) and 1.12e-4 rad (SMC) on a θ range of 2 rad: at most
  // 0.013 px of a 210 px plot. The bound is 5e-4 rad (0.05 px), about 4 times that.
  for (std::size_t i = 0; i < 3; ++i) {
    const Trace& a = exact.runs[i]->result.trace;
    const Trace& b = preview.runs[i]->result.trace;
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), 20001u);
    double worst = 0.0, lo = a.theta_rad[0], hi = a.theta_rad[0];
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a.t_s[k], b.t_s[k], 1e-12);
      worst = std::max(worst, std::abs(a.theta_rad[k] - b.theta_rad[k]));
      lo = std::min(lo, a.theta_rad[k]);
      hi = std::max(hi, a.theta_rad[k]);
    }
    std::printf("preview %s: max |dtheta| = %.3g rad on a range of %.3g rad (%.3g px of 210)\n",
                a.theta_rad.empty() ? "" : exact.runs[i]->result.controller.c_str(), worst, hi - lo,
                worst / (hi - lo) * 210.0);
    EXPECT_LT(worst, 5e-4) << exact.runs[i]->result.controller;
    EXPECT_GT(hi - lo, 1.9);  // the sine's ±1 rad: the bound is relative to a real swing
  }
}

TEST(ServeSimulate, EachControllerCarriesTheMovingRmsOfItsCommand) {
  // u_rms_V is eq. M1 over kUEnvelopeWindowS of every logged u, then decimated
  // as the other columns: with every sample sent, it is moving_rms itself
  const PageRun run = page_run(kSmall, {}, false);
  SimulateRequest req;
  req.points = 100000;  // more columns than samples: sample by sample
  const json j = json::parse(simulate_response(run, req));
  const double log_s = run.scenario.simulation.log_period_s;
  EXPECT_DOUBLE_EQ(j["u_rms_window_s"].get<double>(),
                   static_cast<double>(std::lround(kUEnvelopeWindowS / log_s)) * log_s);
  ASSERT_EQ(j["controllers"].size(), run.runs.size());
  for (std::size_t i = 0; i < run.runs.size(); ++i) {
    const Trace& t = run.runs[i]->result.trace;
    const std::vector<double> want =
        eostab::signal::moving_rms(t.u_V, static_cast<std::size_t>(std::lround(kUEnvelopeWindowS / log_s)));
    const json& got = j["controllers"][i]["u_rms_V"];
    ASSERT_EQ(got.size(), want.size()) << i;
    for (std::size_t k = 0; k < want.size(); ++k)
      EXPECT_NEAR(got[k].get<double>(), want[k], 1e-5 * std::max(1.0, std::fabs(want[k]))) << i << " " << k;  // 6 digits
  }
}

TEST(ServeBinary, TheBinaryAnswerCarriesTheJsonAnswersNumbers) {
  const PageRun run = page_run(kSmall, {"controller.i-nftsmc.F=5.5"}, false);
  SimulateRequest req;
  req.points = 100;
  req.seq = 7;
  const json extra{{"reused", json::array()}};
  const json j = json::parse(simulate_response(run, req, extra));
  req.format = Format::kBinary;
  req.dtype = Dtype::kFloat64;
  const BinaryAnswer b64 = read_binary_answer(simulate_response(run, req, extra));
  req.dtype = Dtype::kFloat32;
  const BinaryAnswer b32 = read_binary_answer(simulate_response(run, req, extra));
  // The header is the JSON answer without its arrays.
  EXPECT_EQ(b64.header["seq"], 7);
  EXPECT_EQ(b64.header["binary"]["version"], kBinaryVersion);
  EXPECT_EQ(b64.header["binary"]["dtype"], "float64");
  EXPECT_EQ(b32.header["binary"]["dtype"], "float32");
  EXPECT_EQ(b64.header["best"], j["best"]);
  ASSERT_EQ(b64.header["controllers"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(b64.header["controllers"][i]["metrics"], j["controllers"][i]["metrics"]);
    EXPECT_FALSE(b64.header["controllers"][i].contains("theta_rad"));
  }
  const json& names = b64.header["binary"]["arrays"];
  ASSERT_EQ(names.size(), 2u + 2u * 6u);  // t_s, reference_rad, 6 per controller (u_rms_V the sixth)
  EXPECT_EQ(names[0], "t_s");
  EXPECT_EQ(names[2], "controllers[0].theta_rad");
  EXPECT_EQ(b64.header["binary"]["length"], 200u);
  std::size_t compared = 0;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const json& col = json_array_named(j, names[k]);
    ASSERT_EQ(col.size(), b64.arrays[k].size()) << names[k];
    for (std::size_t i = 0; i < col.size(); ++i) {
      const double v64 = b64.arrays[k][i];
      if (col[i].is_null()) {
        EXPECT_TRUE(std::isnan(v64));
        continue;
      }
      // JSON prints 6 significant digits of the float64 value: exactly that.
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v64, std::chars_format::general, 6);
      EXPECT_EQ(std::strtod(std::string(buf, r.ptr).c_str(), nullptr), col[i].get<double>()) << names[k] << " " << i;
      // float32: the float64 value rounded to the nearest float, exactly.
      EXPECT_EQ(b32.arrays[k][i], static_cast<double>(static_cast<float>(v64))) << names[k] << " " << i;
      ++compared;
    }
  }
  EXPECT_EQ(compared, names.size() * 200u);
}

TEST(ServeLookahead, ANeighbourComputedAheadIsARevisitWithoutSimulation) {
  RunCache cache;
  cache.capacity = 4;
  const auto run = [&](const std::string& f, Keep keep, std::vector<std::string>& reused) {
    const ScenarioInput in{kSmall, "s.toml", {"controller.i-nftsmc.F=" + f}};
    return run_with_reuse(load_checked(in, {}), in, &cache, 1, &reused, keep);
  };
  std::vector<std::string> reused;
  (void)run("5", Keep::kLast, reused);
  EXPECT_TRUE(reused.empty());
  // The neighbours, while the user pauses: only the I-NFTSMC runs (the SMC is the last run's).
  reused.clear();
  (void)run("5.5", Keep::kAhead, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"smc"});
  reused.clear();
  (void)run("4.5", Keep::kAhead, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"smc"});
  EXPECT_EQ(cache.recent.size(), 2u);
  // The revisit: nothing simulated, and the bits of a fresh run.
  reused.clear();
  const PageRun up = run("5.5", Keep::kLast, reused);
  EXPECT_EQ(reused, (std::vector<std::string>{"i-nftsmc", "smc"}));
  const ScenarioRun fresh = run_scenario(load_scenario_string(kSmall, "s.toml", {"controller.i-nftsmc.F=5.5"}), 1);
  EXPECT_EQ(up.runs[0]->result.trace.theta_rad, fresh.runs[0].result.trace.theta_rad);
  EXPECT_EQ(metrics_json(*up.runs[0]), metrics_json(fresh.runs[0]));
  // Only what was computed ahead is kept: back to F = 5 (the replaced last run) simulates again.
  reused.clear();
  (void)run("5", Keep::kLast, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"smc"});
  EXPECT_EQ(cache.recent.size(), 2u);
  // The store is bounded by its count: ten more values (five of them computed ahead) keep at most 4 entries.
  for (int k = 0; k < 10; ++k) {
    reused.clear();
    (void)run(std::to_string(6 + k), k % 2 ? Keep::kAhead : Keep::kLast, reused);
    EXPECT_EQ(reused, std::vector<std::string>{"smc"}) << k;
    EXPECT_LE(cache.recent.size(), 4u);
  }
  EXPECT_EQ(cache.recent.size(), 4u);
  // A value that fell out of the store is simulated again, to the same bits.
  reused.clear();
  const PageRun back = run("4.5", Keep::kLast, reused);
  EXPECT_EQ(reused, std::vector<std::string>{"smc"});
  const ScenarioRun fresh45 = run_scenario(load_scenario_string(kSmall, "s.toml", {"controller.i-nftsmc.F=4.5"}), 1);
  EXPECT_EQ(back.runs[0]->result.trace.theta_rad, fresh45.runs[0].result.trace.theta_rad);
  EXPECT_EQ(metrics_json(*back.runs[0]), metrics_json(fresh45.runs[0]));
}

TEST(ServeGate, APreviewDoesNotWaitForTheExactRunAndALookaheadNeverWaits) {
  SimulationGate g(3, 4);
  using Lane = SimulationGate::Lane;
  ASSERT_EQ(g.enter("p", 1, Lane::kExact).outcome, SimulationGate::Outcome::kRun);
  // The next input's preview runs beside the exact run of the last one.
  EXPECT_EQ(g.enter("p", 2, Lane::kPreview).outcome, SimulationGate::Outcome::kRun);
  EXPECT_NE(g.cache("p", Lane::kPreview), g.cache("p", Lane::kExact));
  ASSERT_EQ(g.enter("p", 1, Lane::kAhead).outcome, SimulationGate::Outcome::kRun);
  EXPECT_EQ(g.cache("p", Lane::kAhead), g.cache("p", Lane::kExact));  // one store for inputs and look-aheads
  EXPECT_EQ(g.cache("p", Lane::kExact)->capacity, SimulationGate::kExactStore);
  EXPECT_EQ(g.cache("p", Lane::kPreview)->capacity, SimulationGate::kPreviewStore);
  // A second look-ahead is refused at once, not queued.
  EXPECT_EQ(g.enter("p", 2, Lane::kAhead).outcome, SimulationGate::Outcome::kOccupied);
  EXPECT_EQ(g.waiting(), 0u);
  EXPECT_EQ(g.running(), 3u);
  g.leave("p", Lane::kAhead);
  g.leave("p", Lane::kPreview);
  g.leave("p", Lane::kExact);
  EXPECT_EQ(g.cache("p", Lane::kExact), nullptr);  // for admitted requests only
  EXPECT_EQ(g.enter("p", 3, Lane::kAhead).outcome, SimulationGate::Outcome::kRun);
  g.leave("p", Lane::kAhead);
  EXPECT_EQ(g.running(), 0u);
}

TEST(ServeGate, ALookaheadNeverMakesAnInputBusyAndRunsOnlyBelowTheLimit) {
  SimulationGate g(1, 4);
  using Lane = SimulationGate::Lane;
  // A look-ahead runs while the machine is free ...
  ASSERT_EQ(g.enter("a", 1, Lane::kAhead).outcome, SimulationGate::Outcome::kRun);
  // ... and an input of any page still runs beside it (the limit of 1 counts inputs only).
  ASSERT_EQ(g.enter("b", 1, Lane::kPreview).outcome, SimulationGate::Outcome::kRun);
  EXPECT_EQ(g.running(), 2u);
  // Now the limit is reached by an input: another input and another look-ahead are busy.
  EXPECT_EQ(g.enter("c", 1, Lane::kExact).outcome, SimulationGate::Outcome::kBusy);
  EXPECT_EQ(g.enter("c", 1, Lane::kAhead).outcome, SimulationGate::Outcome::kBusy);
  EXPECT_EQ(g.enter("", 0).outcome, SimulationGate::Outcome::kBusy);
  g.leave("b", Lane::kPreview);
  // One look-ahead runs, no input: an input runs, a second look-ahead does not.
  EXPECT_EQ(g.enter("c", 2, Lane::kAhead).outcome, SimulationGate::Outcome::kBusy);
  ASSERT_EQ(g.enter("", 0).outcome, SimulationGate::Outcome::kRun);
  g.leave("");
  g.leave("a", Lane::kAhead);
  EXPECT_EQ(g.running(), 0u);
  ASSERT_EQ(g.enter("c", 3, Lane::kAhead).outcome, SimulationGate::Outcome::kRun);
  g.leave("c", Lane::kAhead);
  // A look-ahead needs a page to keep it for.
  EXPECT_STREQ(api_error([] { (void)parse_simulate_request({{"scenario", "x"}, {"lookahead", true}}, {}); }).what(),
               "request body: lookahead: requires \"client\" (a look-ahead fills that page's store)");
}
