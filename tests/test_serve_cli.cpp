// `eostab serve` as a command: it prints its URL, answers, stops on SIGTERM,
// and refuses a startup it could not serve with exit status 2 and one line.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <regex>
#include <thread>

#include <httplib.h>

#include "cli_harness.hpp"
#include "eostab/serve/server.hpp"

using namespace eostab;
using eostab::testing::read_text;
using nlohmann::json;

namespace {
const std::string kSine = std::string(EOSTAB_SCENARIO_DIR) + "/sine-disturbed.toml";
}

TEST(ServeCli, PrintsItsUrlAnswersAndStopsOnSigterm) {
  const eostab::testing::TempDir dir;
  const eostab::testing::CliChild child = eostab::testing::start_cli(
      dir.path(), {"serve", kSine, "--port", "0", "--set", "controller.i-nftsmc.F=5"});
  // The first line names the URL, flushed at once.
  std::smatch m;
  std::string out;
  const std::regex url("eostab serve: http://127\\.0\\.0\\.1:([0-9]+)/ \\(scenario .*sine-disturbed\\.toml; Ctrl-C stops\\)\n");
  for (int i = 0; i < 10000 && !std::regex_search(out, m, url); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    out = read_text(child.out_path);
  }
  ASSERT_TRUE(std::regex_search(out, m, url)) << out << read_text(child.err_path);
  httplib::Client c("127.0.0.1", std::stoi(m[1]));
  const auto r = c.Get("/api/scenarios");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const json s = json::parse(r->body);
  EXPECT_EQ(s["startup"]["overrides"], json({"controller.i-nftsmc.F=5"}));
  EXPECT_EQ(s["startup"]["text"], read_text(kSine));
  ::kill(child.pid, SIGTERM);
  const eostab::testing::CliResult done = eostab::testing::wait_cli(child);
  EXPECT_EQ(done.status, 0) << done.err;
  EXPECT_NE(done.out.find("eostab serve: stopped (SIGTERM)\n"), std::string::npos) << done.out;
  EXPECT_EQ(done.err, "");
}

TEST(ServeCli, AStartupItCouldNotServeIsExitStatus2WithOneLine) {
  const eostab::testing::TempDir dir;
  const auto run = [&](const std::vector<std::string>& args) { return eostab::testing::run_cli(dir.path(), args); };
  auto r = run({"serve", "missing.toml", "--port", "0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: missing.toml: cannot open the file (missing or unreadable)\n");
  r = run({"serve", kSine, "--port", "0", "--set", "controller.i-nftsmc.F=-1"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: --set controller.i-nftsmc.F=-1: controller.i-nftsmc.F: expected >= 0 (got -1)\n");
  r = run({"serve", kSine, "--port", "0", "--max-duration", "5"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: " + kSine +
                       ": duration_s: at most 5 s of simulated time per request in eostab serve (--max-duration) "
                       "(got 20)\n");
  r = run({"serve", "--host", "0.0.0.0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--host"), std::string::npos) << r.err;
  // A scenario that reads a file cannot be served (the page would send that path back).
  eostab::testing::write_text(dir / "rate.csv", "t_s,rate_rad_s\n0,0\n1,0\n");
  eostab::testing::write_text(dir / "csv.toml", read_text(kSine) + "\n[base_motion]\nprofile = \"csv\"\nfile = \"rate.csv\"\n");
  r = run({"serve", "csv.toml", "--port", "0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("csv.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("base_motion.file: this scenario may not open files"), std::string::npos) << r.err;
  EXPECT_EQ(run({"validate", "csv.toml"}).status, 0);  // the file itself is fine
}

TEST(ServeCli, APortInUseIsExitStatus2) {
  serve::ServerOptions o;
  o.port = 0;
  serve::Server taken(o);
  taken.start();
  const eostab::testing::TempDir dir;
  const auto r = eostab::testing::run_cli(dir.path(), {"serve", "--port", std::to_string(taken.port())});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "eostab: cannot listen on 127.0.0.1:" + std::to_string(taken.port()) +
                       " (in use? `--port 0` picks a free port)\n");
}
