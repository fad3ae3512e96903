// The `eostab` subcommands on good input, through the real binary, checked
// against the library computing the same thing in-process.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/version.hpp"
#include "eostab/analysis/run_json.hpp"

namespace {

namespace fs = std::filesystem;
using eostab::testing::CliResult;
using eostab::testing::lines_of;
using eostab::testing::read_text;
using eostab::testing::run_cli;
using eostab::testing::snapshot;
using eostab::testing::TempDir;
using eostab::testing::write_text;

// 0.5 s at dt 1e-4: 5000 steps, 501 logged samples per controller.
const char* const kScenario = R"(name = "cli-good"
duration_s = 0.5

[reference]
type = "step"
amplitude_rad = 0.2

[[disturbance]]
type = "constant"
value_rad_s2 = 0.05

[simulation]
dt_s = 1e-4
control_period_s = 2e-4
log_period_s = 1e-3

[metrics]
transient_s = 0.3

[[controller]]
type = "i-nftsmc"

[[controller]]
type = "smc"
c = 4.0
switching_gain = 2.0

[[controller]]
type = "pid"
name = "firmware-pid"
)";

// |θ| passes 0.05 rad on the way to 0.2 rad: "fast" diverges by the bound;
// "weak" (0.01 V) never gets there and runs to the end.
const char* const kDiverging = R"(name = "cli-diverge"
duration_s = 0.5
[reference]
type = "step"
amplitude_rad = 0.2
[simulation]
dt_s = 1e-4
divergence_bound_rad = 0.05
[[controller]]
type = "smc"
name = "fast"
c = 4.0
[[controller]]
type = "pid"
name = "weak"
output_limit_V = 0.01
)";

struct Workspace {
  TempDir dir;
  Workspace() {
    write_text(dir / "scenario.toml", kScenario);
    write_text(dir / "diverge.toml", kDiverging);
  }
  [[nodiscard]] eostab::ScenarioRun in_process(const std::string& file,
                                               const std::vector<std::string>& sets = {}) const {
    return eostab::run_scenario(eostab::load_scenario_file((dir / file).string(), sets), 1);
  }
};

/// Without the scenario path (the CLI got it relative, the library absolute).
nlohmann::json without_source(nlohmann::json j) {
  j.erase("source");
  if (j.contains("provenance")) j["provenance"].erase("scenario_source");
  return j;
}

TEST(CliVersion, PrintsTheProjectVersion) {
  // The commit part is checked against git in test_package.cpp.
  const TempDir dir;
  const CliResult r = run_cli(dir.path(), {"--version"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, eostab::version_line() + "\n");
  EXPECT_EQ(r.out.rfind(std::string("eostab ") + EOSTAB_TEST_PROJECT_VERSION + " (git ", 0), 0u) << r.out;
}

TEST(CliHelp, EverySubcommandHasHelpWithAnExample) {
  const TempDir dir;
  for (const char* cmd : {"run", "compare", "validate", "list", "paper"}) {
    const CliResult r = run_cli(dir.path(), {cmd, "--help"});
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.out.find(std::string("Usage: eostab ") + cmd), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Example"), std::string::npos) << cmd;
    EXPECT_NE(r.out.find(std::string("  eostab ") + cmd + " "), std::string::npos) << cmd << ": no example line";
  }
  const CliResult top = run_cli(dir.path(), {"--help"});
  EXPECT_EQ(top.status, 0);
  for (const char* cmd : {"run", "compare", "validate", "list", "paper"})
    EXPECT_NE(top.out.find(std::string("  ") + cmd + " "), std::string::npos) << cmd;
}

TEST(CliValidate, PrintsASummaryAndWritesNothing) {
  const Workspace ws;
  const auto before = snapshot(ws.dir.path());
  const CliResult r = run_cli(ws.dir.path(), {"validate", "scenario.toml"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out,
            "ok: cli-good (3 controllers: i-nftsmc, smc, firmware-pid; 0.5 s = 5000 steps of 0.0001 s; "
            "reference step; 1 disturbance)\n");
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(snapshot(ws.dir.path()), before);
  const CliResult set = run_cli(ws.dir.path(), {"validate", "scenario.toml", "--set", "duration_s=1.5"});
  EXPECT_EQ(set.status, 0);
  EXPECT_NE(set.out.find("1.5 s = 15000 steps"), std::string::npos) << set.out;
}

TEST(CliRun, WritesMetricsAndTracesThatMatchTheLibrary) {
  const Workspace ws;
  const CliResult r = run_cli(ws.dir.path(), {"run", "scenario.toml", "--out", "out/step", "--jobs", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress bar, no warnings: stderr is not a terminal
  const auto out_lines = lines_of(r.out);
  ASSERT_EQ(out_lines.size(), 4u) << r.out;
  EXPECT_EQ(out_lines[0].rfind("i-nftsmc: ", 0), 0u);
  EXPECT_NE(out_lines[0].find("-> out/step/i-nftsmc.csv"), std::string::npos);
  EXPECT_EQ(out_lines[2].rfind("firmware-pid: ", 0), 0u);
  EXPECT_EQ(out_lines[3], "wrote out/step/metrics.json");

  const eostab::ScenarioRun lib = ws.in_process("scenario.toml");
  const nlohmann::json cli = nlohmann::json::parse(read_text(ws.dir / "out/step/metrics.json"));
  EXPECT_EQ(without_source(cli), without_source(eostab::scenario_json(lib)));
  EXPECT_EQ(cli["controllers"]["smc"]["samples"], 501);
  EXPECT_EQ(cli["controllers"]["smc"]["diverged"], false);
  // Bit-identical traces: the CLI and the library run the same simulation.
  for (const eostab::ControllerRun& c : lib.runs) {
    const std::string csv = read_text(ws.dir / ("out/step/" + c.result.controller + ".csv"));
    // The header first, so the default readers read it; nothing but the header and the rows.
    EXPECT_EQ(csv, eostab::trace_to_csv(c.result.trace)) << c.result.controller;
    EXPECT_EQ(lines_of(csv).front(), eostab::kTraceCsvHeader);
    EXPECT_EQ(lines_of(csv).size(), 502u);  // header + 501 samples
    // The provenance beside it: format, build, the scenario's hash (the library's own load).
    const nlohmann::json side =
        nlohmann::json::parse(read_text(ws.dir / ("out/step/" + c.result.controller + ".provenance.json")));
    EXPECT_EQ(side["file"], c.result.controller + ".csv");
    EXPECT_EQ(side["provenance"]["format"], "eostab.trace");
    EXPECT_EQ(side["provenance"]["format_version"], 3);
    EXPECT_EQ(side["provenance"]["eostab_version"], eostab::version());
    EXPECT_EQ(side["provenance"]["scenario_hash"], lib.scenario.hash);
    // One writer (provenance()), two files: the block of metrics.json but for the format.
    nlohmann::json expected = cli["provenance"];
    expected["format"] = "eostab.trace";
    expected["format_version"] = 3;
    EXPECT_EQ(side["provenance"], expected);
  }
  // Atomic writes leave no temporary files behind.
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(ws.dir / "out/step")) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"firmware-pid.csv", "firmware-pid.provenance.json", "i-nftsmc.csv",
                                          "i-nftsmc.provenance.json", "metrics.json", "smc.csv", "smc.provenance.json"}));
}

TEST(CliRun, SetOverridesChangeTheResultExactlyAsTheLibraryDoes) {
  const Workspace ws;
  const std::vector<std::string> sets{"controller.smc.c=8", "plant.inertia_kg_m2=0.7"};
  const CliResult r =
      run_cli(ws.dir.path(), {"run", "scenario.toml", "--out", "o", "--set", sets[0], "--set", sets[1]});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json cli = nlohmann::json::parse(read_text(ws.dir / "o/metrics.json"));
  const eostab::ScenarioRun with = ws.in_process("scenario.toml", sets);
  const eostab::ScenarioRun without = ws.in_process("scenario.toml");
  EXPECT_EQ(without_source(cli), without_source(eostab::scenario_json(with)));
  EXPECT_NE(without_source(cli), without_source(eostab::scenario_json(without)));
  EXPECT_NE(with.runs[1].metrics.iae, without.runs[1].metrics.iae);
}

TEST(CliRun, JobsDoNotChangeTheOutput) {
  const Workspace ws;
  ASSERT_EQ(run_cli(ws.dir.path(), {"run", "scenario.toml", "--out", "a", "--jobs", "1"}).status, 0);
  ASSERT_EQ(run_cli(ws.dir.path(), {"run", "scenario.toml", "--out", "b", "--jobs", "3"}).status, 0);
  for (const char* f : {"i-nftsmc.csv", "smc.csv", "firmware-pid.csv", "metrics.json"})
    EXPECT_EQ(read_text(ws.dir / "a" / f), read_text(ws.dir / "b" / f)) << f;
}

TEST(CliRun, DivergenceExitsThreeNamesControllerAndTimeAndKeepsTheOthers) {
  const Workspace ws;
  const CliResult r = run_cli(ws.dir.path(), {"run", "diverge.toml", "--out", "d"});
  EXPECT_EQ(r.status, 3);
  const eostab::ScenarioRun lib = ws.in_process("diverge.toml");
  ASSERT_TRUE(lib.runs[0].result.diverged);
  ASSERT_FALSE(lib.runs[1].result.diverged);
  const double t_div = lib.runs[0].result.diverged_time_s;
  EXPECT_GT(t_div, 0.0);
  EXPECT_LT(t_div, 0.5);
  char msg[200];
  std::snprintf(msg, sizeof msg,
                "eostab: controller fast diverged at t = %.6g s: |theta| exceeded the divergence bound "
                "(|theta| bound 0.05 rad)\n",
                t_div);
  EXPECT_EQ(r.err, msg);
  const nlohmann::json j = nlohmann::json::parse(read_text(ws.dir / "d/metrics.json"));
  EXPECT_EQ(j["controllers"]["fast"]["diverged"], true);
  EXPECT_DOUBLE_EQ(j["controllers"]["fast"]["diverged_time_s"].get<double>(), t_div);
  EXPECT_EQ(j["controllers"]["weak"]["diverged"], false);
  EXPECT_EQ(j["controllers"]["weak"]["samples"], 501);  // ran to the end
  // The diverged trace is kept up to the divergence.
  const auto fast = lines_of(read_text(ws.dir / "d/fast.csv"));
  EXPECT_EQ(fast.size(), lib.runs[0].result.trace.size() + 1);
  EXPECT_LT(lib.runs[0].result.trace.t_s.back(), t_div + 1e-12);
  const CliResult cmp = run_cli(ws.dir.path(), {"compare", "diverge.toml"});
  EXPECT_EQ(cmp.status, 3);
  EXPECT_EQ(cmp.err, msg);
  EXPECT_NE(cmp.out.find("DIVERGED at"), std::string::npos) << cmp.out;
}

// The row of `controller` in the compare table, split on runs of spaces.
std::vector<std::string> table_row(const std::string& table, const std::string& controller) {
  for (const std::string& line : lines_of(table)) {
    if (line.rfind(controller + " ", 0) != 0) continue;
    std::vector<std::string> cells;
    std::string cur;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      const bool gap = i == line.size() || (line[i] == ' ' && i + 1 < line.size() && line[i + 1] == ' ');
      if (gap) {
        if (!cur.empty()) cells.push_back(cur);
        cur.clear();
        while (i + 1 < line.size() && line[i + 1] == ' ') ++i;
      } else {
        cur += line[i];
      }
    }
    return cells;
  }
  return {};
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

TEST(CliCompare, TablePrintsOneAlignedRowPerControllerWithUnits) {
  const Workspace ws;
  const auto before = snapshot(ws.dir.path());
  const CliResult r = run_cli(ws.dir.path(), {"compare", "scenario.toml"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(snapshot(ws.dir.path()), before);  // no --out: nothing written
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 8u) << r.out;  // 2 notes, blank, header, rule, 3 rows
  const std::string& header = lines[3];
  for (const char* col : {"controller", "rise [s]", "settling [s]", "overshoot [%]", "convergence [s]", "IAE [rad·s]",
                          "RMS e [rad]", "max |e| [rad]", "max |D-D̂| [rad/s²]", "u TV [V/s]", "u sign changes [1/s]", "u HF RMS [V]",
                          "u RMS [V]"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  // Aligned: every row is as long as the header's columns (status last).
  EXPECT_EQ(lines[4], std::string(lines[4].size(), '-'));
  const eostab::ScenarioRun lib = ws.in_process("scenario.toml");
  ASSERT_EQ(lib.runs.size(), 3u);
  for (const eostab::ControllerRun& c : lib.runs) {
    const auto cells = table_row(r.out, c.result.controller);
    ASSERT_EQ(cells.size(), 14u) << c.result.controller;
    const eostab::Metrics& m = c.metrics;
    EXPECT_EQ(cells[1], m.rise_time_s ? fmt("%.3f", *m.rise_time_s) : "-");
    EXPECT_EQ(cells[2], m.settling_time_s ? fmt("%.3f", *m.settling_time_s) : "-");
    EXPECT_EQ(cells[3], m.overshoot_pct ? fmt("%.2f", *m.overshoot_pct) : "-");
    EXPECT_EQ(cells[5], fmt("%.4g", m.iae));
    EXPECT_EQ(cells[6], fmt("%.2e", m.rms_error_rad));
    EXPECT_EQ(cells[7], fmt("%.2e", m.max_abs_error_rad));
    EXPECT_EQ(cells[8], fmt("%.2e", m.max_observer_error));
    ASSERT_TRUE(m.u_tv_V_per_s && m.u_sign_changes_per_s && m.u_hf_rms_V);
    EXPECT_EQ(cells[9], fmt("%.4g", *m.u_tv_V_per_s));
    EXPECT_EQ(cells[10], fmt("%.4g", *m.u_sign_changes_per_s));
    EXPECT_EQ(cells[11], fmt("%.4g", *m.u_hf_rms_V));
    EXPECT_EQ(cells[12], fmt("%.4g", m.control_rms_V));
    EXPECT_EQ(cells[13], "ok");
  }
  // Right-aligned: every row's "rise [s]" cell ends where the header's does.
  const std::size_t rise_end = header.find("rise [s]") + 7;
  for (std::size_t i = 5; i < lines.size(); ++i) {
    ASSERT_GT(lines[i].size(), rise_end + 1) << lines[i];
    EXPECT_NE(lines[i][rise_end], ' ') << lines[i];
    EXPECT_EQ(lines[i][rise_end + 1], ' ') << lines[i];
  }
  // In 0.5 s the PID settles (a number) and the I-NFTSMC does not yet ("-"):
  // both cases of the column are exercised.
  EXPECT_TRUE(lib.runs[2].metrics.settling_time_s.has_value());
  EXPECT_EQ(table_row(r.out, "i-nftsmc").at(2), "-");
}

TEST(CliCompare, JsonIsTheScenarioJson) {
  const Workspace ws;
  const CliResult r =
      run_cli(ws.dir.path(), {"compare", "scenario.toml", "--format", "json", "--set", "controller.smc.c=6"});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json cli = nlohmann::json::parse(r.out);
  const eostab::ScenarioRun lib = ws.in_process("scenario.toml", {"controller.smc.c=6"});
  EXPECT_EQ(without_source(cli), without_source(eostab::scenario_json(lib)));
  EXPECT_EQ(cli["scenario"], "cli-good");
  EXPECT_EQ(cli["controllers"].size(), 3u);
}

TEST(CliCompare, OutWritesRunOutputsAndOverlayFigures) {
  if (!eostab::have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const Workspace ws;
  const CliResult r = run_cli(ws.dir.path(), {"compare", "scenario.toml", "--out", "cmp"});
  ASSERT_EQ(r.status, 0) << r.err;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(ws.dir / "cmp")) names.insert(e.path().filename().string());
  std::set<std::string> expected{"metrics.json", "i-nftsmc.csv", "smc.csv", "firmware-pid.csv", "i-nftsmc.provenance.json",
                                 "smc.provenance.json", "firmware-pid.provenance.json"};
  for (const char* fig : {"tracking", "error", "control", "sliding", "observer_error"}) {
    expected.insert(std::string(fig) + ".png");
    expected.insert(std::string(fig) + ".svg");
  }
  EXPECT_EQ(names, expected);
  const std::string png = read_text(ws.dir / "cmp/tracking.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string svg = read_text(ws.dir / "cmp/tracking.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("firmware-pid"), std::string::npos);  // the legend names every controller
}

TEST(CliList, ShowsEveryTypeAndKeyWithUnitDefaultAndRange) {
  const TempDir dir;
  const CliResult r = run_cli(dir.path(), {"list"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("controller  i-nftsmc, nftsmc-fixed, smc, pid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("observer    ndob, none"), std::string::npos);
  EXPECT_NE(r.out.find("friction    none, coulomb-viscous, stribeck, lugre"), std::string::npos);
  EXPECT_NE(r.out.find("reference   step, sine, ramp"), std::string::npos);
  EXPECT_NE(r.out.find("disturbance sine, constant, torque-sine, torque-constant"), std::string::npos);
  for (const eostab::schema::Section& s : eostab::schema::sections())
    EXPECT_NE(r.out.find(eostab::schema::text_table(s)), std::string::npos) << s.path;
  // One key spelled out: name, unit, default, range.
  const auto row = [&] {
    for (const std::string& line : lines_of(r.out))
      if (line.rfind("  inertia_kg_m2 ", 0) == 0) return line;
    return std::string();
  }();
  EXPECT_NE(row.find("kg·m²"), std::string::npos) << row;
  EXPECT_NE(row.find("0.6"), std::string::npos) << row;
  EXPECT_NE(row.find("> 0"), std::string::npos) << row;
}

TEST(CliList, SelectsSectionsAndRejectsUnknownOnes) {
  const TempDir dir;
  const CliResult one = run_cli(dir.path(), {"list", "i-nftsmc"});
  ASSERT_EQ(one.status, 0);
  EXPECT_EQ(one.out, eostab::schema::text_table(eostab::schema::section("controller.i-nftsmc")));
  const CliResult bad = run_cli(dir.path(), {"list", "i-nftsmx"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "eostab: list: unknown section \"i-nftsmx\"; did you mean \"i-nftsmc\"?\n");
}

TEST(CliList, MarkdownIsTheCommittedScenarioFormatDoc) {
  const TempDir dir;
  const CliResult r = run_cli(dir.path(), {"list", "--markdown"});
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out, eostab::schema::markdown());
  const std::string committed = read_text(fs::path(EOSTAB_SOURCE_DIR) / "docs/scenario-format.md");
  EXPECT_EQ(committed, r.out) << "docs/scenario-format.md is stale: regenerate it with\n"
                                 "  eostab list --markdown > docs/scenario-format.md";
}

}  // namespace
