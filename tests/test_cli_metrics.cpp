// `eostab metrics` on recorded traces: known answers, and the same numbers as
// the simulation's own metrics.json for a trace written by `eostab run`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "eostab/io/text.hpp"

using eostab::testing::read_text;
using eostab::testing::run_cli;
using eostab::testing::TempDir;
using eostab::testing::write_text;

TEST(CliMetrics, FirstOrderStepFromARecordedCsv) {
  const TempDir dir;
  // y = 1 - e^(-t/τ), τ = 0.5 s, sampled at 1 ms: rise = τ ln 9, settling = τ ln 50
  std::string csv = "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n";
  char line[256];
  for (int i = 0; i <= 8000; ++i) {
    const double t = i * 1e-3, y = 1.0 - std::exp(-t / 0.5);
    std::snprintf(line, sizeof line, "%.17g,%.17g,1,%.17g,0,0,0,0,0,0\n", t, y, y - 1.0);
    csv += line;
  }
  write_text(dir / "rec.csv", csv);
  const auto r = run_cli(dir.path(), {"metrics", "rec.csv", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["logs"]["rec.csv"];
  EXPECT_NEAR(j["rise_time_s"].get<double>(), 0.5 * std::log(9.0), 2e-3);
  EXPECT_NEAR(j["settling_time_s"].get<double>(), 0.5 * std::log(50.0), 2e-3);
  EXPECT_EQ(j["overshoot_pct"].get<double>(), 0.0);
}

TEST(CliMetrics, RecordedTraceGivesTheSimulationsOwnMetrics) {
  const TempDir dir;
  const auto run =
      run_cli(dir.path(), {"run", std::string(EOSTAB_SCENARIO_DIR) + "/step-disturbed.toml", "--out", "o"});
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json sim = nlohmann::json::parse(read_text(dir / "o/metrics.json"))["controllers"]["i-nftsmc"];
  const auto r = run_cli(dir.path(), {"metrics", "o/i-nftsmc.csv", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json rec = nlohmann::json::parse(r.out)["logs"]["o/i-nftsmc.csv"];
  for (const char* k : {"rise_time_s", "settling_time_s", "overshoot_pct", "iae_rad_s", "rms_error_rad",
                        "max_observer_error_rad_s2", "logged_u_tv_V_per_s"})
    EXPECT_EQ(rec[k].get<double>(), sim[k].get<double>()) << k;  // bit-exact CSV round trip
  // The control-rate command metrics need every control tick: only the
  // simulation has them; a log's metrics keep the keys (one JSON shape) as null.
  for (const char* k : {"u_tv_V_per_s", "u_sign_changes_per_s", "u_hf_rms_V"}) {
    EXPECT_TRUE(sim[k].is_number()) << k;
    ASSERT_TRUE(rec.contains(k)) << k;
    EXPECT_TRUE(rec[k].is_null()) << k;
  }
}

TEST(CliMetrics, BadCsvIsALocatedOneLineError) {
  const TempDir dir;
  write_text(dir / "bad.csv",
             "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n0,0,1,-1,0,0,0,0,0,0\n"
             "0.1,x,1,-1,0,0,0,0,0,0\n");
  const auto r = run_cli(dir.path(), {"metrics", "bad.csv"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: bad.csv:3:5: theta_rad: expected a number (got \"x\")\n");
  EXPECT_TRUE(r.out.empty());
  write_text(dir / "back.csv",
             "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n0.2,0,1,-1,0,0,0,0,0,0\n"
             "0.1,0,1,-1,0,0,0,0,0,0\n");
  const auto b = run_cli(dir.path(), {"metrics", "back.csv"});
  EXPECT_EQ(b.status, 2);
  EXPECT_EQ(b.err, "eostab: back.csv:3:1: t_s: time must increase from row to row (got 0.1 after 0.2 on line 2)\n");
}

namespace {
/// A bench log with named columns: time in ms, angles in degrees, an unrelated
/// column, a comment line and quoted names. y = 10° (1 - e^(-(t-1)/τ)) after a
/// 10° step of the reference at t = 1 s, τ = 0.5 s, sampled every 1 ms.
std::string bench_log_deg_ms() {
  std::string csv = "# recorded on the bench\n\"time_ms\",temp_C,pitch_deg,cmd_deg,u_V\n";
  char line[256];
  for (int i = 0; i <= 8000; ++i) {
    const double t = i * 1e-3;
    const double y = t < 1.0 ? 0.0 : 10.0 * (1.0 - std::exp(-(t - 1.0) / 0.5));
    std::snprintf(line, sizeof line, "%.17g,21.5,%.17g,%g,%g\n", t * 1000.0, y, t < 1.0 ? 0.0 : 10.0,
                  i % 2 == 0 ? 0.5 : -0.5);
    csv += line;
  }
  return csv;
}
const std::vector<std::string> kBenchArgs{"--time", "time_ms", "--time-unit", "ms", "--output", "pitch_deg",
                                          "--reference", "cmd_deg", "--angle-unit", "deg"};
}  // namespace

TEST(CliMetrics, NamedColumnsInDegreesAndMilliseconds) {
  const TempDir dir;
  write_text(dir / "bench.csv", bench_log_deg_ms());
  std::vector<std::string> args{"metrics", "bench.csv", "--format", "json", "--command", "u_V"};
  args.insert(args.end(), kBenchArgs.begin(), kBenchArgs.end());
  const auto r = run_cli(dir.path(), args);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["provenance"]["format"], "eostab.log-metrics");
  const nlohmann::json j = doc["logs"]["bench.csv"];
  const double deg = 3.14159265358979323846 / 180.0, tau = 0.5;
  // Times from the step at 1 s, in seconds; angles in rad.
  EXPECT_DOUBLE_EQ(j["step_time_s"].get<double>(), 1.0);
  EXPECT_NEAR(j["rise_time_s"].get<double>(), tau * std::log(9.0), 1e-6);
  EXPECT_NEAR(j["settling_time_s"].get<double>(), tau * std::log(50.0), 1e-6);
  EXPECT_NEAR(j["final_value_rad"].get<double>(), 10.0 * deg, 1e-15);
  EXPECT_NEAR(j["peak_rad"].get<double>(), 10.0 * deg * (1.0 - std::exp(-7.0 / tau)), 1e-15);
  EXPECT_EQ(j["overshoot_pct"].get<double>(), 0.0);
  // u = ±0.5 V alternating: |Δu| = 1 V per sample over 8 s.
  EXPECT_NEAR(j["logged_u_tv_V_per_s"].get<double>(), 8000.0 / 8.0, 1e-9);
  EXPECT_DOUBLE_EQ(j["control_rms_V"].get<double>(), 0.5);
  EXPECT_TRUE(j["max_observer_error_rad_s2"].is_null());  // no D, D̂ in a bench log
  // Without --command the control metrics are undefined (null), not 0.
  std::vector<std::string> no_u{"metrics", "bench.csv", "--format", "json"};
  no_u.insert(no_u.end(), kBenchArgs.begin(), kBenchArgs.end());
  const auto r2 = run_cli(dir.path(), no_u);
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_TRUE(nlohmann::json::parse(r2.out)["logs"]["bench.csv"]["logged_u_tv_V_per_s"].is_null());
}

TEST(CliMetrics, ReferenceValueStepTimeInitialValueAndRiseLimits) {
  const TempDir dir;
  // y = 1 - e^(-t/τ) from t = 0 and a set point of 1, given as a value.
  std::string csv = "t_s,y_rad\n";
  char line[128];
  for (int i = 0; i <= 6000; ++i) {
    const double t = i * 1e-3;
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", t, 1.0 - std::exp(-t / 0.5));
    csv += line;
  }
  write_text(dir / "y.csv", csv);
  const auto get = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{"metrics", "y.csv", "--format", "json", "--output", "y_rad", "--reference-value", "1"};
    a.insert(a.end(), extra.begin(), extra.end());
    const auto r = run_cli(dir.path(), a);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["logs"]["y.csv"];
  };
  const double tau = 0.5;
  EXPECT_NEAR(get({})["rise_time_s"].get<double>(), tau * std::log(9.0), 1e-6);
  EXPECT_NEAR(get({"--rise-limits", "0.05,0.95"})["rise_time_s"].get<double>(), tau * std::log(19.0), 1e-6);
  EXPECT_NEAR(get({"--settling-band", "0.05"})["settling_time_s"].get<double>(), tau * std::log(20.0), 1e-6);
  const nlohmann::json s = get({"--step-time", "1"});  // the rest of a first order is one again
  EXPECT_DOUBLE_EQ(s["step_time_s"].get<double>(), 1.0);
  EXPECT_NEAR(s["initial_value_rad"].get<double>(), 1.0 - std::exp(-2.0), 1e-15);
  EXPECT_NEAR(s["rise_time_s"].get<double>(), tau * std::log(9.0), 1e-6);
  const nlohmann::json iv = get({"--initial-value", "-0.25"});  // step 1.25: 10 % at y = -0.125 < y(0)
  EXPECT_DOUBLE_EQ(iv["initial_value_rad"].get<double>(), -0.25);
  EXPECT_NEAR(iv["rise_time_s"].get<double>(), -tau * std::log(1.0 - (-0.25 + 0.9 * 1.25)), 1e-6);
}

TEST(CliMetrics, VersionOneTracesAndCommentLinesAreRead) {
  const TempDir dir;
  const auto run = run_cli(dir.path(), {"run", std::string(EOSTAB_SCENARIO_DIR) + "/step.toml", "--out", "o", "--set",
                                        "duration_s=2"});
  ASSERT_EQ(run.status, 0) << run.err;
  // The same rows under the version-1 header (s,d,d_hat,gamma) and without the comments.
  std::string csv = read_text(dir / "o/smc.csv");
  const std::size_t header = csv.find("t_s,");
  ASSERT_NE(header, std::string::npos);
  std::string v1 = "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma" +
                   csv.substr(csv.find('\n', header));
  write_text(dir / "v1.csv", v1);
  const auto a = run_cli(dir.path(), {"metrics", "o/smc.csv", "--format", "json"});
  const auto b = run_cli(dir.path(), {"metrics", "v1.csv", "--format", "json"});
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["logs"]["o/smc.csv"], nlohmann::json::parse(b.out)["logs"]["v1.csv"]);
}

TEST(CliMetrics, AnInconsistentErrorColumnIsALocatedError) {
  const TempDir dir;
  write_text(dir / "e.csv",
             "# a trace\nt_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s_rad,d_rad_s2,d_hat_rad_s2,gamma_rad_s2\n"
             "0,0,1,-1,0,0,0,0,0,0\n0.1,0.5,1,-0.5,0,0,0,0,0,0\n0.2,0.75,1,0.25,0,0,0,0,0,0\n");
  const auto r = run_cli(dir.path(), {"metrics", "e.csv"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "eostab: e.csv:5:1: error_rad: inconsistent with the output and reference columns: expected theta_rad - "
            "theta_ref_rad = -0.25 (got 0.25)\n");
  EXPECT_TRUE(r.out.empty());
  // A named log with an error column in degrees is checked in its unit.
  write_text(dir / "d.csv", "t_s,th,ref,error_rad\n0,0,10,-10\n1,5,10,-4\n");
  const auto d = run_cli(dir.path(), {"metrics", "d.csv", "--output", "th", "--reference", "ref", "--angle-unit", "deg"});
  EXPECT_EQ(d.status, 2);
  EXPECT_EQ(d.err,
            "eostab: d.csv:3:1: error_rad: inconsistent with the output and reference columns: expected th - ref = -5 "
            "(got -4)\n");
}

TEST(CliMetrics, BadOptionsAndLogsAreOneLineMessagesWithNothingPrinted) {
  const TempDir dir;
  write_text(dir / "bench.csv", bench_log_deg_ms());
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{"metrics", "bench.csv"};
    a.insert(a.end(), kBenchArgs.begin(), kBenchArgs.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  struct Case {
    std::vector<std::string> args;
    std::string err;
  };
  const std::vector<Case> cases{
      {{"metrics", "bench.csv", "--output", "pitch_deg", "--angle-unit", "grad"},
       "eostab: --angle-unit: expected one of: rad, deg, mrad (got \"grad\"); did you mean \"rad\"?"},
      {{"metrics", "bench.csv", "--output", "pitch_deg", "--time-unit", "min"},
       "eostab: --time-unit: expected one of: s, ms, us (got \"min\"); did you mean \"ms\"?"},
      {with({"--rise-limits", "0.9,0.1"}), "eostab: --rise-limits: expected 0 <= LOW < HIGH <= 1 (got \"0.9,0.1\")"},
      {with({"--rise-limits", "ten"}),
       "eostab: --rise-limits: expected LOW,HIGH fractions of the step, e.g. 0.1,0.9 (got \"ten\")"},
      {with({"--step-time", "9000"}),
       "eostab: --step-time: expected a time within bench.csv (0 to 8000 ms) (got 9000)"},
      {with({"--reference-value", "1"}),
       "eostab: --reference-value: give either --reference COL or --reference-value X, not both"},
      {with({"--settling-band", "1.5"}), "eostab: --settling-band: expected a fraction in (0, 1) (got 1.5)"},
      {with({"--command", "volts"}),
       "eostab: bench.csv:2:1: volts: missing column (the header has: time_ms, temp_C, pitch_deg, cmd_deg, u_V); "
       "check --command COL"},
      {{"metrics", "bench.csv", "--time", "time_ms", "--output", "pitch"},
       "eostab: bench.csv:2:1: pitch: missing column (the header has: time_ms, temp_C, pitch_deg, cmd_deg, u_V); "
       "choose it with --output COL"},
      {{"metrics", "bench.csv"},
       "eostab: bench.csv:2:1: t_s: missing column (the header has: time_ms, temp_C, pitch_deg, cmd_deg, u_V); did "
       "you mean \"u_V\"?; an eostab trace has the header "
       "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s_rad,d_rad_s2,d_hat_rad_s2,gamma_rad_s2; name the "
       "columns of another log with --time, --output and --reference"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(dir.path(), c.args);
    EXPECT_EQ(r.status, 2) << c.err;
    EXPECT_EQ(r.err, c.err + "\n");
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // A bad value in a named column: file, line, column and its name.
  write_text(dir / "bad.csv", "time_ms,pitch_deg,cmd_deg\n0,0,1\n1, x ,1\n");
  const auto b = run_cli(dir.path(), {"metrics", "bad.csv", "--time", "time_ms", "--time-unit", "ms", "--output",
                                      "pitch_deg", "--reference", "cmd_deg"});
  EXPECT_EQ(b.status, 2);
  EXPECT_EQ(b.err, "eostab: bad.csv:3:4: pitch_deg: expected a number (got \"x\")\n");
  EXPECT_TRUE(b.out.empty());
}

TEST(CliMetrics, TableAlignsByDisplayWidth) {
  const TempDir dir;
  write_text(dir / "bench.csv", bench_log_deg_ms());
  std::vector<std::string> args{"metrics", "bench.csv"};
  args.insert(args.end(), kBenchArgs.begin(), kBenchArgs.end());
  const auto r = run_cli(dir.path(), args);
  ASSERT_EQ(r.status, 0) << r.err;
  // Header (with "rad·s" and "D̂" and "²"), rule and the row are equally wide on screen.
  std::vector<std::string> l;
  for (std::size_t p = 0, n; (n = r.out.find('\n', p)) != std::string::npos; p = n + 1) l.push_back(r.out.substr(p, n - p));
  ASSERT_GE(l.size(), 3u);
  EXPECT_NE(l[0].find("IAE [rad·s]"), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("max |D-D̂| [rad/s²]"), std::string::npos) << l[0];
  EXPECT_EQ(eostab::io::display_width(l[0]), l[1].size());
  EXPECT_EQ(eostab::io::display_width(l[2]), l[1].size());
}
