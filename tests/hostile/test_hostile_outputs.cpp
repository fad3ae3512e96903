// Issue 20, classes 1 (an output replaced whatever stood in its place), 6
// (locks only at publish) and 12 (an output over its own input).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <thread>

#include "eostab/io/transaction.hpp"
#include "hostile.hpp"

namespace eostab::hostile {
namespace {

/// Three shards of a six-run sweep of the tiny scenario in DIR/shx/0..2.
void make_shards(const fs::path& dir) {
  write_text(dir / "tiny.toml", kTinyScenario);
  write_text(dir / "sw.toml", R"([sweep]
name = "x"
scenario = "tiny.toml"
runs = 6
seed = 3
envelope_points = 5
[[vary]]
key = "plant.actual.inertia_kg_m2"
distribution = "uniform"
relative = 0.1
)");
  for (int i = 0; i < 3; ++i) {
    const CliResult r = run_cli(dir, {"sweep", "sw.toml", "--shard", std::to_string(i) + "/3", "--out",
                                      "shx/" + std::to_string(i), "--no-figures", "--jobs", "1"});
    ASSERT_EQ(r.status, 0) << r.err;
  }
}

// Class 1: a device, a FIFO, a socket, a symbolic link (/dev/stdout) where a
// file output goes are refused, untouched; "-" is standard output.
TEST(Hostile01Outputs, NothingButARegularFileIsReplaced) {
  TempDir t;
  ASSERT_EQ(::mkfifo((t / "ff").c_str(), 0644), 0);
  const int sock = bind_unix_socket(t / "sock");
  ASSERT_GE(sock, 0);
  write_text(t / "target.csv", "keep me\n");
  fs::create_symlink("target.csv", t / "link.csv");
  // A device where one can be made (root); the /dev/null node otherwise is not ours to test on.
  const bool device = ::mknod((t / "devnull").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0;
  const auto before = snapshot(t.path());
  std::vector<std::pair<std::string, std::string>> cases{
      {"ff", "a FIFO"}, {"sock", "a socket"}, {"link.csv", "a symbolic link"}};
  if (device) cases.emplace_back("devnull", "a character device");
  for (const auto& [name, kind] : cases) {
    const CliResult r = run_cli(t.path(), {"excite", "--out", name, "--duration", "1", "--band", "2:20"});
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_EQ(message(r), name + ": exists and is " + kind +
                              ", not a regular file; eostab replaces only regular files it could have written (use - "
                              "for standard output)");
  }
  EXPECT_EQ(snapshot(t.path()), before);
  // /dev/stdout itself (root could rename over it): refused, still the link it
  // was. Not against an older program ($EOSTAB_HOSTILE_CLI): it would replace
  // this machine's /dev/stdout.
  if (std::getenv("EOSTAB_HOSTILE_CLI") == nullptr) {
    struct stat st {};
    const CliResult r = run_cli(t.path(), {"excite", "--out", "/dev/stdout", "--duration", "1", "--band", "2:20"});
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(message(r), "/dev/stdout: exists and is a symbolic link, not a regular file; eostab replaces only "
                          "regular files it could have written (use - for standard output)");
    ASSERT_EQ(::lstat("/dev/stdout", &st), 0);
    EXPECT_TRUE(S_ISLNK(st.st_mode));
  }
  // "-": the CSV on standard output, the report on standard error.
  const CliResult dash = run_cli(t.path(), {"excite", "--out", "-", "--duration", "1", "--band", "2:20"});
  EXPECT_EQ(dash.status, 0) << dash.err;
  EXPECT_EQ(dash.out.rfind("t_s,u_V\n0,", 0), 0u);  // the header first, no provenance file
  EXPECT_NE(dash.err.find("-> standard output"), std::string::npos) << dash.err;
  EXPECT_EQ(snapshot(t.path()), before);
  ::close(sock);
}

// Class 1 for a folder output: `run --out D` with a FIFO D/smc.csv and a
// socket D/metrics.json refuses before the first rename; D is as it was.
TEST(Hostile01Outputs, AFolderOutputRefusesANonRegularFileInItsPlace) {
  TempDir t;
  write_text(t / "tiny.toml", kTinyScenario);
  fs::create_directory(t / "D");
  ASSERT_EQ(::mkfifo((t / "D" / "smc.csv").c_str(), 0644), 0);
  const int sock = bind_unix_socket(t / "D" / "metrics.json");
  ASSERT_GE(sock, 0);
  const auto before = snapshot(t.path());
  const CliResult r = run_cli(t.path(), {"run", "tiny.toml", "--out", "D"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(message(r), "D/metrics.json: exists and is a socket, not a regular file; eostab replaces only regular "
                        "files, so nothing was changed");
  EXPECT_EQ(snapshot(t.path()), before);
  ::close(sock);
}

// Class 6: with the lock of --out held (here by this process), every writing
// command fails at once with the holder's pid, before any work: an invalid
// input would otherwise be what it reports (identify's log is not a CSV).
TEST(Hostile06Locks, EveryWritingCommandTakesTheLockBeforeAnyWork) {
  TempDir t;
  write_text(t / "tiny.toml", kTinyScenario);
  write_text(t / "not-a-log.csv", "this is not a log\n");
  write_text(t / "sw.toml", "[sweep]\nname = \"x\"\nscenario = \"tiny.toml\"\nruns = 2\n[[vary]]\n"
                            "key = \"plant.actual.inertia_kg_m2\"\ndistribution = \"uniform\"\nrelative = 0.1\n");
  fs::create_directories(t / "shard");
  const io::OutputClaim claim((t / "OUT").string());
  const std::string held = "OUT: another eostab (pid " + std::to_string(::getpid()) + ") is writing into this folder";
  const std::vector<std::vector<std::string>> commands{
      {"run", "tiny.toml", "--out", "OUT"},
      {"compare", "tiny.toml", "--out", "OUT"},
      {"sweep", "sw.toml", "--out", "OUT", "--no-figures"},
      {"tune", "tiny.toml", "--out", "OUT", "--controller", "smc", "--param", "c=1:10", "--objective",
       "rms_error_rad", "--no-figures"},
      {"pareto", "tiny.toml", "--out", "OUT", "--no-figures"},
      {"merge", "shard", "--out", "OUT", "--no-figures"},
      {"theory", "tiny.toml", "--out", "OUT"},
      {"identify", "not-a-log.csv", "--out", "OUT", "--no-figures"},
      {"excite", "--out", "OUT"},
      {"freq", "tiny.toml", "--out", "OUT", "--no-figures"},
      {"margins", "tiny.toml", "--out", "OUT", "--no-figures"},
      {"jitter", "tiny.toml", "--out", "OUT", "--no-figures"},
      {"paper", "--out", "OUT"},
  };
  for (const auto& args : commands) {
    const auto t0 = std::chrono::steady_clock::now();
    const CliResult r = run_cli(t.path(), args);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    EXPECT_EQ(r.err.find(held), 8u) << args[0] << ": " << r.err;
    EXPECT_LT(s, 5.0) << args[0];
    EXPECT_FALSE(fs::exists(t / "OUT")) << args[0];
  }
}

// Class 6, the probe's case: a second tune into the --out of a running one
// exits 2 at once with the first one's pid, and does not wait for it.
TEST(Hostile06Locks, ASecondTuneIntoTheSameFolderFailsWhileTheFirstRuns) {
  TempDir t;
  write_text(t / "long.toml", "name = \"long\"\nduration_s = 20.0\n[reference]\ntype = \"step\"\n"
                              "[simulation]\nlog_period_s = 0.01\n[[controller]]\ntype = \"smc\"\n");
  const std::vector<std::string> args{"tune", "long.toml", "--out", "TJ", "--controller", "smc", "--param", "c=1:10",
                                      "--objective", "rms_error_rad", "--evaluations", "400", "--starts", "1",
                                      "--no-figures", "--jobs", "1"};
  const testing::CliChild first = start_cli(t.path(), args);
  // Its lock file holds its pid as soon as it starts (before its first simulation).
  bool locked = false;
  for (int i = 0; i < 400 && !locked; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    locked = fs::exists(t / ".TJ.lock") && read_text(t / ".TJ.lock") == std::to_string(first.pid) + "\n";
  }
  EXPECT_TRUE(locked) << "the first tune holds no lock while it runs";
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult second = run_cli(t.path(), args, 10.0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
  EXPECT_EQ(second.status, 2);
  EXPECT_EQ(message(second), "TJ: another eostab (pid " + std::to_string(first.pid) +
                                 ") is writing into this folder (lock file " + (t / ".TJ.lock").string() +
                                 "); wait for it to finish or choose another --out");
  ::kill(first.pid, SIGKILL);
  (void)testing::wait_cli(first);
}

// Class 12: an --out that is, or holds, an input is refused before anything
// is read or written, by file identity (a symbolic link is no way around it).
TEST(Hostile12OutOverInputs, AnOutputThatIsOrHoldsAnInputIsRefused) {
  TempDir t;
  make_shards(t.path());
  fs::create_directory(t / "selfdir");
  write_text(t / "selfdir" / "identification.json", "{\"keep\": true}\n");
  fs::create_directory_symlink("shx/0", t / "alias");
  const auto before = snapshot(t.path());
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {{"merge", "shx/0", "shx/1", "shx/2", "--out", "shx/0", "--no-figures"},
       "--out shx/0: is the input shx/0; the outputs would replace what they are made from. Choose an --out that is "
       "not an input and holds none; nothing was written"},
      {{"merge", "shx/0", "shx/1", "shx/2", "--out", "alias", "--no-figures"},
       "--out alias: is the input shx/0; the outputs would replace what they are made from. Choose an --out that is "
       "not an input and holds none; nothing was written"},
      {{"merge", "shx/0", "shx/1", "shx/2", "--out", "shx", "--no-figures"},
       "--out shx: holds the input shx/0, which the outputs could replace. Choose an --out that holds none of the "
       "inputs; nothing was written"},
      {{"identify", "selfdir/identification.json", "--out", "selfdir", "--no-figures"},
       "--out selfdir: holds the input selfdir/identification.json, which the outputs could replace. Choose an --out "
       "that holds none of the inputs; nothing was written"},
      {{"run", "tiny.toml", "--out", "."},
       "--out .: holds the input tiny.toml, which the outputs could replace. Choose an --out that holds none of the "
       "inputs; nothing was written"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli(t.path(), c.args);
    EXPECT_EQ(r.status, 2) << c.args[0] << ": " << r.err;
    EXPECT_EQ(message(r), c.message);
  }
  EXPECT_EQ(snapshot(t.path()), before);
  // An input reached through a scenario (its base-rate profile) where an
  // output goes is not replaced either: refused at publish, nothing changed.
  fs::create_directory(t / "D");
  write_text(t / "D" / "metrics.json", "t_s,rate_rad_s\n0,0\n1,0.001\n");
  write_text(t / "s.toml", std::string(kTinyScenario) +
                               "[base_motion]\nprofile = \"csv\"\nfile = \"D/metrics.json\"\n");
  const auto with_profile = snapshot(t.path());
  const CliResult over = run_cli(t.path(), {"run", "s.toml", "--out", "D"});
  EXPECT_EQ(over.status, 2) << over.err;
  EXPECT_EQ(message(over), "D/metrics.json: is one of this command's inputs, which an output never replaces; choose "
                           "another --out (nothing was changed)");
  EXPECT_EQ(snapshot(t.path()), with_profile);
  // The merge into a folder of its own still works, and is a full sweep.
  const CliResult ok = run_cli(t.path(), {"merge", "shx/0", "shx/1", "shx/2", "--out", "merged", "--no-figures"});
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(testing::lines_of(read_text(t / "merged" / "results.jsonl")).size(), 6u);
}

}  // namespace
}  // namespace eostab::hostile
