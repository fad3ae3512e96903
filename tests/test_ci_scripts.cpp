// Issue 8, classes 12 and 13: the test command's trap (scripts/paper.sh
// configures build/ with the tests off, CMake keeps it, and the Release stage
// then ran ctest on nothing and passed), and the stage times of the CI run.
// cmake and ctest are replaced by stand-ins that log their arguments, so the
// scripts run in a second and build nothing.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_harness.hpp"

namespace {

namespace fs = std::filesystem;
using eostab::testing::lines_of;
using eostab::testing::read_text;
using eostab::testing::TempDir;
using eostab::testing::write_text;

const fs::path kRoot = fs::path(EOSTAB_SCENARIO_DIR).parent_path();

struct Shell {
  int status{-1};
  std::string out;
};

/// Runs `command` with /bin/sh, stdout and stderr together.
Shell sh(const std::string& command) {
  Shell r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int w = ::pclose(p);
  r.status = WIFEXITED(w) ? WEXITSTATUS(w) : 128;
  return r;
}

void executable(const fs::path& p, const std::string& body) {
  write_text(p, "#!/bin/sh\n" + body);
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
}

/// cmake and ctest stand-ins logging to $EOSTAB_FAKE_LOG; `cmake --build DIR`
/// leaves a DIR/eostab that echoes its arguments.
fs::path fake_tools(const TempDir& d) {
  const fs::path bin = d / "bin";
  fs::create_directories(bin);
  executable(bin / "cmake",
             "echo \"cmake $*\" >> \"$EOSTAB_FAKE_LOG\"\n"
             "if [ \"$1\" = --build ]; then mkdir -p \"$2\"; printf '#!/bin/sh\\necho fake-eostab \"$@\"\\n' > "
             "\"$2/eostab\"; chmod +x \"$2/eostab\"; fi\nexit 0\n");
  executable(bin / "ctest", "echo \"ctest $*\" >> \"$EOSTAB_FAKE_LOG\"\nexit 0\n");
  return bin;
}

std::vector<std::string> containing(const std::vector<std::string>& lines, const std::string& what) {
  std::vector<std::string> out;
  for (const std::string& l : lines)
    if (l.find(what) != std::string::npos) out.push_back(l);
  return out;
}

TEST(CiScripts, AfterPaperShTheReleaseStageStillConfiguresAndRunsEveryTest) {
  const TempDir d;
  const fs::path bin = fake_tools(d);
  const std::string env = "PATH='" + bin.string() + "':\"$PATH\" EOSTAB_FAKE_LOG='" + (d / "log").string() +
                          "' EOSTAB_BUILD='" + (d / "build").string() + "' ";
  const Shell paper = sh(env + "bash '" + (kRoot / "scripts" / "paper.sh").string() + "' --out /tmp/x");
  ASSERT_EQ(paper.status, 0) << paper.out;
  EXPECT_NE(paper.out.find("fake-eostab paper --out /tmp/x"), std::string::npos) << paper.out;
  const Shell release = sh(env + "bash '" + (kRoot / ".ci" / "release.sh").string() + "'");
  ASSERT_EQ(release.status, 0) << release.out;
  const std::vector<std::string> log = lines_of(read_text(d / "log"));
  const std::vector<std::string> configures = containing(log, " -S ");
  ASSERT_EQ(configures.size(), 2u) << read_text(d / "log");
  // Both scripts say every option that matters, so neither inherits the other's cache.
  for (const char* opt : {"-DCMAKE_BUILD_TYPE=Release", "-DEOSTAB_SANITIZE=OFF", "-DEOSTAB_FUZZ=OFF"}) {
    EXPECT_NE(configures[0].find(opt), std::string::npos) << configures[0];
    EXPECT_NE(configures[1].find(opt), std::string::npos) << configures[1];
  }
  EXPECT_NE(configures[0].find("-DEOSTAB_BUILD_TESTS=OFF"), std::string::npos) << configures[0];
  EXPECT_NE(configures[1].find("-DEOSTAB_BUILD_TESTS=ON"), std::string::npos) << configures[1];
  EXPECT_NE(configures[1].find("-DEOSTAB_BUILD_BENCH=ON"), std::string::npos) << configures[1];
  const std::vector<std::string> ctests = containing(log, "ctest ");
  ASSERT_EQ(ctests.size(), 1u);
  EXPECT_NE(ctests[0].find("--no-tests=error"), std::string::npos) << ctests[0];
  EXPECT_NE(ctests[0].find("--test-dir " + (d / "build").string()), std::string::npos) << ctests[0];
}

TEST(CiScripts, CtestFailsWhenItFindsNoTestWithTheStagesFlag) {
  // The real ctest on a build folder without tests (what paper.sh configures).
  const TempDir d;
  write_text(d / "CTestTestfile.cmake", "# no tests\n");
  const Shell plain = sh("ctest --test-dir '" + d.path().string() + "'");
  EXPECT_EQ(plain.status, 0) << plain.out;  // the trap: "No tests were found!!!" and success
  const Shell strict = sh("ctest --test-dir '" + d.path().string() + "' --no-tests=error");
  EXPECT_NE(strict.status, 0) << strict.out;
  EXPECT_NE(strict.out.find("No tests were found"), std::string::npos) << strict.out;
}

TEST(CiScripts, TheTestCommandPrintsEveryStagesWallTimeAtTheEnd) {
  const TempDir d;
  executable(d / "first.sh", "sleep 1\necho first ran\n");
  executable(d / "second.sh", "echo second fails >&2\nexit 3\n");
  executable(d / "third.sh", "echo third ran\n");
  write_text(d / "stages", "# a comment line\n" + (d / "first.sh").string() + "   # trailing comment\n\n" +
                               (d / "second.sh").string() + "\n" + (d / "third.sh").string() + "\n");
  const Shell r = sh("EOSTAB_CI_STAGES='" + (d / "stages").string() + "' bash '" +
                     (kRoot / "scripts" / "test.sh").string() + "'");
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("first ran"), std::string::npos);
  EXPECT_EQ(r.out.find("third ran"), std::string::npos);  // stops at the failing stage
  const std::vector<std::string> lines = lines_of(r.out);
  const auto at = std::find(lines.begin(), lines.end(), "== stage wall times");
  ASSERT_NE(at, lines.end()) << r.out;
  ASSERT_GE(lines.end() - at, 6) << r.out;
  // "  STAGE  0 min 01 s  ok": first.sh sleeps 1 s (1 or 2 s of wall time on a loaded machine).
  EXPECT_EQ(at[1].find((d / "first.sh").string()), 2u) << at[1];
  EXPECT_TRUE(at[1].find("0 min 01 s  ok") != std::string::npos || at[1].find("0 min 02 s  ok") != std::string::npos)
      << at[1];
  EXPECT_NE(at[2].find((d / "second.sh").string()), std::string::npos) << at[2];
  EXPECT_NE(at[2].find("FAILED (exit 3)"), std::string::npos) << at[2];
  EXPECT_NE(at[3].find((d / "third.sh").string()), std::string::npos) << at[3];
  EXPECT_NE(at[3].find("not run"), std::string::npos) << at[3];
  EXPECT_EQ(at[4].rfind("  total", 0), 0u) << at[4];
  EXPECT_EQ(at[5], "== a test stage failed");
}

TEST(CiScripts, CiRunsExactlyTheTestCommandAndTheStageListNamesEveryStage) {
  const std::string run = read_text(kRoot / ".ci" / "run");
  EXPECT_EQ(run.substr(run.size() - std::string("scripts/test.sh\n").size()), "scripts/test.sh\n");
  std::vector<std::string> stages;
  for (const std::string& line : lines_of(read_text(kRoot / ".ci" / "stages"))) {
    const std::string s = line.substr(0, line.find('#'));
    const std::size_t b = s.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    const std::string name = s.substr(b, s.find_first_of(" \t", b) - b);
    EXPECT_TRUE(fs::exists(kRoot / name)) << name;
    stages.push_back(name);
  }
  // The Release stage first (the firmware stage reuses its build); every stage script of .ci/ is listed once.
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), ".ci/release.sh");
  std::vector<std::string> scripts;
  for (const auto& entry : fs::directory_iterator(kRoot / ".ci"))
    if (entry.path().extension() == ".sh") scripts.push_back(".ci/" + entry.path().filename().string());
  std::sort(scripts.begin(), scripts.end());
  std::vector<std::string> listed = stages;
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, scripts);
}

TEST(CiScripts, EveryTestTheSanitizerStageLeavesToTheReleaseStageExistsOnce) {
  // sanitize.sh's release_only lines: '^(A.B' then '|C.D|E.F' ... ')$'. A
  // renamed test would otherwise leave a name that excludes nothing.
  std::string alternatives;
  for (const std::string& line : lines_of(read_text(kRoot / ".ci" / "sanitize.sh"))) {
    if (line.rfind("release_only", 0) != 0) continue;
    const std::size_t q = line.find('\'');
    ASSERT_NE(q, std::string::npos) << line;
    alternatives += line.substr(q + 1, line.rfind('\'') - q - 1);
  }
  ASSERT_EQ(alternatives.substr(0, 2), "^(");
  ASSERT_EQ(alternatives.substr(alternatives.size() - 2), ")$");
  alternatives = alternatives.substr(2, alternatives.size() - 4);
  std::vector<std::string> names;
  for (std::size_t b = 0;;) {
    const std::size_t e = alternatives.find('|', b);
    std::string n = alternatives.substr(b, e - b);
    n.erase(std::remove(n.begin(), n.end(), '\\'), n.end());  // the escaped dots
    names.push_back(n);
    if (e == std::string::npos) break;
    b = e + 1;
  }
  EXPECT_EQ(names.size(), 15u);
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  for (const std::string& n : names) {
    int found = 0;
    for (int i = 0; i < unit.total_test_suite_count(); ++i) {
      const ::testing::TestSuite& suite = *unit.GetTestSuite(i);
      for (int j = 0; j < suite.total_test_count(); ++j)
        found += std::string(suite.name()) + "." + suite.GetTestInfo(j)->name() == n;
    }
    EXPECT_EQ(found, 1) << n;
  }
}

}  // namespace
