// `eostab metrics` on recorded traces: known answers, and the same numbers as
// the simulation's own metrics.json for a trace written by `eostab run`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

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
  const nlohmann::json j = nlohmann::json::parse(r.out)["rec.csv"];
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
  const nlohmann::json rec = nlohmann::json::parse(r.out)["o/i-nftsmc.csv"];
  for (const char* k : {"rise_time_s", "settling_time_s", "overshoot_pct", "iae_rad_s", "rms_error_rad",
                        "max_observer_error_rad_s2", "logged_u_tv_V_per_s"})
    EXPECT_EQ(rec[k].get<double>(), sim[k].get<double>()) << k;  // bit-exact CSV round trip
  // The control-rate command metrics need every control tick: only the simulation has them.
  for (const char* k : {"u_tv_V_per_s", "u_sign_changes_per_s", "u_hf_rms_V"}) {
    EXPECT_TRUE(sim[k].is_number()) << k;
    EXPECT_FALSE(rec.contains(k)) << k;
  }
}

TEST(CliMetrics, BadCsvIsALocatedOneLineError) {
  const TempDir dir;
  write_text(dir / "bad.csv",
             "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n0,0,1,-1,0,0,0,0,0,0\n"
             "0.1,x,1,-1,0,0,0,0,0,0\n");
  const auto r = run_cli(dir.path(), {"metrics", "bad.csv"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: bad.csv:3:5: column 2 is not a number\n");
  EXPECT_TRUE(r.out.empty());
  write_text(dir / "back.csv",
             "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n0.2,0,1,-1,0,0,0,0,0,0\n"
             "0.1,0,1,-1,0,0,0,0,0,0\n");
  const auto b = run_cli(dir.path(), {"metrics", "back.csv"});
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("back.csv:3:1: t_s must increase"), std::string::npos) << b.err;
}
