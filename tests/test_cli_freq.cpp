// `eostab freq`, `eostab margins`, `eostab jitter` through the real binary:
// the outputs and their exact header, several amplitudes, marked rows for
// diverged points (exit 3), bad input (exit 2, nothing written), and LOS
// metrics in `eostab compare`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

using eostab::testing::lines_of;
using eostab::testing::read_text;
using eostab::testing::run_cli;
using eostab::testing::snapshot;
using eostab::testing::TempDir;
using eostab::testing::write_text;

namespace {
/// A CSV's lines: the header first (no '#' line), its provenance file beside it naming a format.
std::vector<std::string> data_lines(const std::string& text) {
  const std::vector<std::string> all = lines_of(text);
  EXPECT_FALSE(all.empty() || all.front().rfind('#', 0) == 0) << "a CSV starts with its header";
  return all;
}
/// tests/data/pid-10k.toml and a second, softer PID.
const std::string kPid = eostab::testing::fixture("pid-10k.toml") + R"(
[[controller]]
name = "soft"
type = "pid"
angle_kp = 5.0
rate_kp = 4.0
rate_ki = 20.0
)";
std::string scenario(const char* f) { return std::string(EOSTAB_SCENARIO_DIR) + "/" + f; }
}  // namespace

TEST(CliFreq, WritesCsvJsonAndBode) {
  const TempDir dir;
  write_text(dir / "pid.toml", kPid);
  const auto r = run_cli(dir.path(), {"freq", "pid.toml", "--out", "o", "--from-hz", "0.5", "--to-hz", "40", "--points",
                                      "5", "--settle-min-s", "1", "--jobs", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> csv = data_lines(read_text(dir / "o/pid.frf.csv"));
  ASSERT_EQ(csv.size(), 6u);
  const nlohmann::json side = nlohmann::json::parse(read_text(dir / "o/pid.frf.provenance.json"));
  EXPECT_EQ(side["file"], "pid.frf.csv");
  EXPECT_EQ(side["provenance"]["format"], "eostab.frf-points");
  EXPECT_EQ(side["provenance"]["format_version"], 2);
  EXPECT_EQ(side["provenance"]["scenario_source"], "pid.toml");
  EXPECT_EQ(csv[0], "frequency_hz,gain_db,phase_deg,coherence,thd");
  EXPECT_EQ(csv[1].rfind("0.5,", 0), 0u) << csv[1];
  EXPECT_TRUE(std::filesystem::exists(dir / "o/soft.frf.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "o/bode_reference_angle.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "o/bode_reference_angle.svg"));
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "o/frf.json"));
  EXPECT_EQ(j["input"]["kind"], "reference");
  EXPECT_EQ(j["output"]["unit"], "rad");
  const nlohmann::json& pid = j["controllers"]["pid"][0];
  EXPECT_EQ(pid["points"].size(), 5u);
  EXPECT_TRUE(pid["derived"]["bandwidth_hz"].is_number());  // the PID rolls off below 40 Hz
  EXPECT_NE(r.out.find("pid: bandwidth (-3 dB)"), std::string::npos) << r.out;
}

TEST(CliFreq, SeveralAmplitudesNameTheirFilesAndBaseRateGivesIsolation) {
  const TempDir dir;
  write_text(dir / "pid.toml", kPid);
  const auto r = run_cli(dir.path(), {"freq", "pid.toml", "--out", "o", "--input", "base-rate", "--output", "rate",
                                      "--frequencies-hz", "2,8", "--amplitude", "1e-3,1e-2", "--controller", "pid",
                                      "--isolation-hz", "1,5", "--settle-min-s", "1", "--no-figures"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "o/pid.a0.001.frf.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "o/pid.a0.01.frf.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o/soft.a0.01.frf.csv"));
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "o/frf.json"));
  const nlohmann::json& iso = j["controllers"]["pid"][1]["derived"]["isolation"];
  ASSERT_EQ(iso.size(), 2u);
  EXPECT_DOUBLE_EQ(iso[0]["frequency_hz"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(iso[1]["frequency_hz"].get<double>(), 5.0);
  // Without friction the base does not reach the payload: rate/base-rate = 0 (-inf dB, null).
  EXPECT_TRUE(iso[0]["isolation_db"].is_null());
}

TEST(CliFreq, DivergedPointsAreNanRowsAndExitThree) {
  const TempDir dir;
  write_text(dir / "pid.toml", std::string(kPid) + "");
  const auto r = run_cli(dir.path(), {"freq", "pid.toml", "--out", "o", "--frequencies-hz", "0.5,5,40", "--amplitude",
                                      "0.48", "--controller", "pid", "--set", "simulation.divergence_bound_rad=0.5",
                                      "--settle-min-s", "1", "--no-figures"});
  EXPECT_EQ(r.status, 3) << r.err;
  const std::vector<std::string> csv = data_lines(read_text(dir / "o/pid.frf.csv"));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[2], "5,nan,nan,nan,nan");
  EXPECT_EQ(csv[3].find("nan"), std::string::npos);  // the sweep went on
  EXPECT_NE(r.err.find("eostab: pid at 5 Hz: controller pid diverged at t ="), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "o/frf.json"));
  EXPECT_EQ(j["controllers"]["pid"][0]["points"][1]["status"], "diverged");
  EXPECT_EQ(j["controllers"]["pid"][0]["diverged_points"], 1);
}

TEST(CliFreq, BadInputExitsTwoAndWritesNothing) {
  const TempDir dir;
  write_text(dir / "pid.toml", kPid);
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"--to-hz", "6000"},
       "eostab: --to-hz: expected a frequency in (0, 5000) Hz, below the Nyquist rate of the "
       "scenario's control rate (got 6000)\n"},
      {{"--from-hz", "0"}, "eostab: --from-hz: expected a frequency in (0, 5000) Hz"},
      {{"--frequencies-hz", "5,2"}, "eostab: --frequencies-hz: expected increasing frequencies (got 2 after 5)\n"},
      {{"--amplitude", "0"}, "eostab: --amplitude: expected finite non-zero amplitudes [rad] (got 0)\n"},
      {{"--amplitude", "x"}, "eostab: Could not convert: --amplitude = x"},
      {{"--input", "torque"},
       "eostab: --input: expected reference, base-rate, disturbance or plant-input (got \"torque\")\n"},
      {{"--output", "loop"},
       "eostab: --output: loop (L = -u_c/u_p) needs the input plant-input (got the input reference)\n"},
      {{"--controller", "nope"}, "eostab: --controller: no controller \"nope\" in pid.toml\n"},
      {{"--points", "0"}, "eostab: --points: expected 1..1000 (got 0)\n"},
  };
  const auto before = snapshot(dir.path());
  for (const Case& c : cases) {
    std::vector<std::string> args{"freq", "pid.toml", "--out", "o"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(dir.path(), args);
    EXPECT_EQ(r.status, 2) << c.args[0] << ": " << r.err;
    EXPECT_EQ(r.err.rfind(c.message, 0), 0u) << r.err;
    EXPECT_EQ(snapshot(dir.path()), before) << c.args[0];
  }
}

TEST(CliMargins, JsonHasEveryMarginAndTheirDefinitions) {
  const TempDir dir;
  write_text(dir / "pid.toml", kPid);
  const auto r = run_cli(dir.path(), {"margins", "pid.toml", "--controller", "pid", "--format", "json", "--loop-points",
                                      "12", "--loop-from-hz", "1", "--probe-duration-s", "3", "--jobs", "2",
                                      "--amplitude-delays-s", "0,0.00123"});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& c = j["controllers"]["pid"];
  EXPECT_EQ(c["gain_margin"]["status"], "found");
  EXPECT_GT(c["gain_margin"]["factor"].get<double>(), 1.0);
  EXPECT_EQ(c["delay_at_limit_cycle_search"]["status"], "found");
  EXPECT_DOUBLE_EQ(c["delay_at_limit_cycle_search"]["resolution_s"].get<double>(), 1e-4);
  // The threshold it names: RMS of the probe's error above floor_fraction x |step| (1e-3 x 0.01 rad).
  EXPECT_DOUBLE_EQ(c["delay_at_limit_cycle_search"]["rms_threshold_rad"].get<double>(), 1e-5);
  const double at = c["delay_at_limit_cycle_s"].get<double>();
  EXPECT_GT(at, c["delay_at_limit_cycle_search"]["stable_at_s"].get<double>());
  EXPECT_LT(at, c["delay_at_limit_cycle_search"]["unstable_at_s"].get<double>());
  EXPECT_TRUE(c["classical"]["pm_over_wc_s"].is_number());
  // One name per quantity: the old keys are gone.
  EXPECT_FALSE(c.contains("delay_margin"));
  EXPECT_FALSE(c["classical"].contains("delay_margin_s"));
  EXPECT_EQ(j["provenance"]["format_version"], 2);
  // The limit cycle's amplitude at the requested delays (rounded to dt = 1e-4 s).
  const nlohmann::json& amp = c["limit_cycle_amplitude"];
  ASSERT_EQ(amp.size(), 2u);
  EXPECT_EQ(amp[0]["added_delay_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(amp[1]["added_delay_s"].get<double>(), 12 * 1e-4);
  EXPECT_EQ(amp[0]["verdict"], "stable");
  EXPECT_TRUE(amp[1]["rms_rad"].is_number());
  EXPECT_TRUE(c["classical"]["phase_margin_deg"].is_number());
  EXPECT_FALSE(j["controllers"].contains("soft"));
  EXPECT_NE(j["probe"]["definition"].get<std::string>().find("sustain_ratio"), std::string::npos);
  const auto bad = run_cli(dir.path(), {"margins", "pid.toml", "--sustain-ratio", "1.5"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "eostab: --sustain-ratio: expected a ratio in (0, 1] (got 1.5)\n");
}

TEST(CliJitter, TableJsonAndFiguresAndCompareColumns) {
  const TempDir dir;
  const std::vector<std::string> sets{"--set", "duration_s=4",         "--set", "metrics.los_window_s=3",
                                      "--set", "metrics.transient_s=1"};
  std::vector<std::string> args{"jitter", scenario("jitter.toml"), "--out", "j", "--controller", "pid", "--jobs", "2"};
  args.insert(args.end(), sets.begin(), sets.end());
  const auto r = run_cli(dir.path(), args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("LOS jitter over the last 3 s"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "j/jitter.json"));
  EXPECT_GT(j["controllers"]["pid"]["los_rms_urad"].get<double>(), 0.0);
  EXPECT_TRUE(j["base_motion"]["octave_bands"].is_array());
  EXPECT_EQ(data_lines(read_text(dir / "j/pid.los_psd.csv"))[0], "frequency_hz,psd_urad2_per_hz,cumulative_rms_urad");
  EXPECT_EQ(data_lines(read_text(dir / "j/base_psd.csv"))[0],
            "frequency_hz,profile_psd_rad2_s2_per_hz,synthesized_psd_rad2_s2_per_hz");
  for (const auto& [csv, format] : {std::pair{"pid.los_psd", "eostab.los-psd"}, std::pair{"base_psd", "eostab.base-psd"}}) {
    const nlohmann::json side = nlohmann::json::parse(read_text(dir / "j" / (std::string(csv) + ".provenance.json")));
    EXPECT_EQ(side["file"], std::string(csv) + ".csv");
    EXPECT_EQ(side["provenance"]["format"], format);
    EXPECT_EQ(side["provenance"]["format_version"], 2);
  }
  for (const char* f : {"los_psd.png", "los_cumulative_rms.svg", "base_psd.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / "j" / f)) << f;
  EXPECT_NE(r.out.find("wrote j/jitter.json, <controller>.los_psd.csv, base_psd.csv, figures (PNG + SVG)\n"),
            std::string::npos)
      << r.out;
  // Without figures, none are written and none are said to be.
  std::vector<std::string> bare{"jitter", scenario("jitter.toml"), "--out", "k", "--controller", "pid", "--no-figures"};
  bare.insert(bare.end(), sets.begin(), sets.end());
  const auto nf = run_cli(dir.path(), bare);
  ASSERT_EQ(nf.status, 0) << nf.err;
  EXPECT_NE(nf.out.find("wrote k/jitter.json, <controller>.los_psd.csv, base_psd.csv\n"), std::string::npos) << nf.out;
  EXPECT_EQ(nf.out.find("figures"), std::string::npos) << nf.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "k" / "los_psd.png"));
  // The same jitter in `compare`: JSON keys and table columns.
  std::vector<std::string> cmp{"compare", scenario("jitter.toml"), "--format", "json"};
  cmp.insert(cmp.end(), sets.begin(), sets.end());
  const auto c = run_cli(dir.path(), cmp);
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json m = nlohmann::json::parse(c.out)["controllers"]["pid"];
  EXPECT_DOUBLE_EQ(m["los_rms_urad"].get<double>(), j["controllers"]["pid"]["los_rms_urad"].get<double>());
  cmp[3] = "table";
  EXPECT_NE(run_cli(dir.path(), cmp).out.find("LOS RMS [urad]"), std::string::npos);
}

TEST(CliJitter, BadPsdProfileIsALocatedError) {
  const TempDir dir;
  write_text(dir / "p.csv", "frequency_hz,psd_rad2_s2_per_hz\n1,1e-6\n5,-2e-6\n");
  write_text(dir / "s.toml", std::string(kPid) + "[base_motion]\nprofile = \"psd\"\nfile = \"p.csv\"\n");
  const auto r = run_cli(dir.path(), {"jitter", "s.toml"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("base_motion.file: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("p.csv:3: the PSD must be >= 0 (got -2e-06)"), std::string::npos) << r.err;
}
