// What a user who installs, cites or embeds eostab is promised:
//  - the version and git commit the build names (checked against git itself);
//  - the program finds its scenarios relative to its own location (installed
//    layout, build-tree locator, a moved copy), never through a compiled-in path;
//  - the documents point only at files that are in the repository, and name
//    the licence and the reproduced paper as CITATION.cff does.
// The install manifest and the downstream builds are checked by .ci/downstream.sh.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli_harness.hpp"
#include "eostab/io/data_dir.hpp"
#include "eostab/version.hpp"

namespace {

namespace fs = std::filesystem;
using eostab::testing::CliResult;
using eostab::testing::lines_of;
using eostab::testing::read_text;
using eostab::testing::TempDir;
using eostab::testing::write_text;

/// Runs the program `exe` (a copy of the built eostab) with `args` in `cwd`.
CliResult run_program(const fs::path& exe, const fs::path& cwd, const std::vector<std::string>& args) {
  eostab::testing::CliOptions opt;
  opt.program = exe.string();
  return eostab::testing::run_cli(cwd, args, opt);
}

const fs::path kSource = fs::canonical(EOSTAB_SOURCE_DIR);
constexpr const char* kPaperTitle =
    "Improved Sliding Mode Control for Airborne Electro-Optical Stabilized Platforms Based on Disturbance Observer";

// ---- Version and commit -----------------------------------------------------

/// `git -C <source> ARGS` through the shell; the exit status and stdout.
std::pair<int, std::string> git(const std::string& args) {
  const std::string git_exe = EOSTAB_TEST_GIT;
  if (git_exe.empty()) return {-1, ""};
  const std::string cmd = "'" + git_exe + "' -C '" + kSource.string() + "' " + args + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, ""};
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Whether the source folder is the top of its own git checkout (as
/// cmake/eostab-build-info.cmake requires before it reports a commit).
bool source_is_git_checkout() {
  const auto [rc, top] = git("rev-parse --show-toplevel");
  std::error_code ec;
  return rc == 0 && fs::equivalent(top, kSource, ec);
}

TEST(Version, IsTheProjectVersion) {
  EXPECT_STREQ(eostab::version(), EOSTAB_TEST_PROJECT_VERSION);
  EXPECT_TRUE(std::regex_match(eostab::version(), std::regex(R"(\d+\.\d+\.\d+)"))) << eostab::version();
}

TEST(Version, CommitIsThisCheckoutsHeadOrAnAncestorOfIt) {
  const std::string commit = eostab::git_commit();
  if (!source_is_git_checkout()) {
    EXPECT_EQ(commit, "unknown") << "built outside a git checkout, yet a commit is named";
    EXPECT_FALSE(eostab::git_dirty());
    return;
  }
  ASSERT_TRUE(std::regex_match(commit, std::regex("[0-9a-f]{40}"))) << commit;
  // HEAD when the suite runs right after the build; an ancestor when commits
  // were made since (the build then still names the commit it was made from).
  EXPECT_EQ(git("cat-file -e " + commit + "^{commit}").first, 0) << commit << " is not a commit of " << kSource;
  EXPECT_EQ(git("merge-base --is-ancestor " + commit + " HEAD").first, 0) << commit << " is not HEAD or before it";
}

TEST(Version, LineAbbreviatesTheCommitAndMarksADirtyTree) {
  const std::string line = eostab::version_line();
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m, std::regex(R"(eostab (\S+) \(git ([0-9a-f]{8}|unknown)(, dirty)?\))"))) << line;
  EXPECT_EQ(m[1].str(), eostab::version());
  EXPECT_EQ(m[2].str(), std::string(eostab::git_commit()).substr(0, 8));
  EXPECT_EQ(m[3].matched, eostab::git_dirty());
}

TEST(Version, ProgramPrintsTheCommit) {
  const TempDir dir;
  const CliResult r = eostab::testing::run_cli(dir.path(), {"--version"});
  ASSERT_EQ(r.status, 0) << r.err;
  if (source_is_git_checkout()) {
    EXPECT_EQ(r.out.rfind(std::string("eostab ") + EOSTAB_TEST_PROJECT_VERSION + " (git " +
                              std::string(eostab::git_commit()).substr(0, 8),
                          0),
              0u)
        << r.out;
  }
  EXPECT_EQ(r.out, eostab::version_line() + "\n");
}

// ---- Data folder --------------------------------------------------------------

fs::path make_scenarios(const fs::path& data_dir) {
  fs::create_directories(data_dir / "scenarios");
  return fs::canonical(data_dir);
}

TEST(DataDir, InstalledLayoutIsRelativeToTheExecutable) {
  const TempDir tmp;
  const fs::path rel = eostab::installed_data_dir_from_bin();
  EXPECT_TRUE(rel.is_relative()) << rel << ": an absolute data folder would not move with the prefix";
  EXPECT_EQ(rel.filename(), "eostab");
  fs::create_directories(tmp / "prefix/bin");
  const fs::path data = make_scenarios((tmp / "prefix/bin" / rel).lexically_normal());
  EXPECT_EQ(eostab::data_dir_for_executable(tmp / "prefix/bin/eostab"), data);
  // The same prefix moved elsewhere is found there.
  fs::rename(tmp / "prefix", tmp / "moved");
  EXPECT_EQ(eostab::data_dir_for_executable(tmp / "moved/bin/eostab"), (tmp / "moved/bin" / rel).lexically_normal());
}

TEST(DataDir, BuildTreeLocatorNamesTheSourceTree) {
  const TempDir tmp;
  const fs::path src = make_scenarios(tmp / "src");
  fs::create_directories(tmp / "build");
  write_text(tmp / "build" / eostab::kDataDirLocator, src.string() + " \r\n");  // trailing blanks, CRLF
  EXPECT_EQ(eostab::data_dir_for_executable(tmp / "build/eostab"), src);
  // A relative locator is taken from the executable's folder.
  write_text(tmp / "build" / eostab::kDataDirLocator, "../src\n");
  EXPECT_EQ(eostab::data_dir_for_executable(tmp / "build/eostab"), (tmp / "src").lexically_normal());
}

TEST(DataDir, LocatorWinsOverAnInstalledLayoutAroundTheBuildFolder) {
  const TempDir tmp;
  const fs::path src = make_scenarios(tmp / "src");
  fs::create_directories(tmp / "prefix/bin");
  make_scenarios((tmp / "prefix/bin" / eostab::installed_data_dir_from_bin()).lexically_normal());
  write_text(tmp / "prefix/bin" / eostab::kDataDirLocator, src.string() + "\n");
  EXPECT_EQ(eostab::data_dir_for_executable(tmp / "prefix/bin/eostab"), src);
}

TEST(DataDir, NothingFoundIsEmpty) {
  const TempDir tmp;
  fs::create_directories(tmp / "bin");
  EXPECT_TRUE(eostab::data_dir_for_executable(tmp / "bin/eostab").empty());
  // A locator naming a folder without scenarios/ does not count.
  fs::create_directories(tmp / "empty");
  write_text(tmp / "bin" / eostab::kDataDirLocator, (tmp / "empty").string() + "\n");
  EXPECT_TRUE(eostab::data_dir_for_executable(tmp / "bin/eostab").empty());
  EXPECT_TRUE(eostab::data_dir_for_executable("").empty());
}

TEST(DataDir, CurrentExecutableIsThisTestProgram) {
  const fs::path exe = eostab::current_executable();
  ASSERT_FALSE(exe.empty());
  EXPECT_EQ(exe.filename().string().rfind("eostab_", 0), 0u) << exe;
  EXPECT_TRUE(fs::is_regular_file(exe)) << exe;
}

/// The `--scenarios DIR=...` default that `eostab paper --help` shows.
std::string help_default_scenarios(const CliResult& help) {
  std::smatch m;
  const std::regex re(R"(--scenarios DIR=(\S+))");
  return std::regex_search(help.out, m, re) ? m[1].str() : std::string("<no default shown>");
}

TEST(DataDir, BuildTreeProgramUsesTheSourceScenarios) {
  const TempDir dir;
  const CliResult r = eostab::testing::run_cli(dir.path(), {"paper", "--help"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(help_default_scenarios(r), (kSource / "scenarios").string());
}

TEST(DataDir, ACopiedPrefixUsesItsOwnScenarios) {
  // The program copied into a prefix with the installed layout, without the
  // build tree's locator, uses the prefix's scenarios, not the source tree's.
  const TempDir tmp;
  const fs::path root = fs::canonical(tmp.path());
  fs::create_directories(root / "prefix/bin");
  fs::copy_file(EOSTAB_CLI_PATH, root / "prefix/bin/eostab");
  const fs::path data = (root / "prefix/bin" / eostab::installed_data_dir_from_bin()).lexically_normal();
  fs::create_directories(data);
  fs::copy(kSource / "scenarios", data / "scenarios", fs::copy_options::recursive);
  fs::create_directories(root / "work");
  const CliResult help = run_program(root / "prefix/bin/eostab", root / "work", {"paper", "--help"});
  ASSERT_EQ(help.status, 0) << help.err;
  EXPECT_EQ(help_default_scenarios(help), (data / "scenarios").string());
  const CliResult run = run_program(root / "prefix/bin/eostab", root / "work", {"paper", "--out", "p", "--jobs", "2"});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(fs::is_regular_file(root / "work/p/report.md"));
  EXPECT_NE(run.out.find("claims held"), std::string::npos) << run.out;
}

TEST(DataDir, NoScenariosFoundIsALocatedErrorAndNothingIsWritten) {
  const TempDir tmp;
  const fs::path root = fs::canonical(tmp.path());
  fs::create_directories(root / "lonely");
  fs::copy_file(EOSTAB_CLI_PATH, root / "lonely/eostab");
  const CliResult r = run_program(root / "lonely/eostab", root, {"paper", "--out", "p"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("eostab: --scenarios: no scenario folder found next to this program", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(root / "p"));
  // --scenarios still works for such a copy.
  const CliResult ok = run_program(root / "lonely/eostab", root,
                                   {"paper", "--out", "p", "--scenarios", (kSource / "scenarios").string()});
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// ---- Documents ------------------------------------------------------------------

/// Folders that hold outputs, not sources: a document may name them
/// (paper-results/report.md) without them being in the repository.
bool is_output_folder(const std::string& first) {
  return first.rfind("build", 0) == 0 || first == "paper-results" || first == "results" || first == "out" ||
         first == ".git";
}

/// Every Markdown file of the repository: the top level, docs/, examples/.
std::vector<fs::path> markdown_files() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kSource))
    if (e.is_regular_file() && e.path().extension() == ".md") out.push_back(e.path());
  for (const char* dir : {"docs", "examples"})
    for (const auto& e : fs::recursive_directory_iterator(kSource / dir))
      if (e.is_regular_file() && e.path().extension() == ".md") out.push_back(e.path());
  return out;
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to '-'.
std::string slug(const std::string& heading) {
  std::string s;
  for (const char c : heading) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80 || std::isalnum(u) || c == '-' || c == '_') s += static_cast<char>(u < 0x80 ? std::tolower(u) : u);
    else if (c == ' ') s += '-';
  }
  return s;
}

std::set<std::string> anchors_of(const fs::path& md) {
  std::set<std::string> out;
  std::map<std::string, int> seen;
  bool fenced = false;
  for (const std::string& line : lines_of(read_text(md))) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const std::size_t text = line.find_first_not_of('#');
    if (text == std::string::npos) continue;
    std::string base = slug(line.substr(line.find_first_not_of(" ", text)));
    const int n = seen[base]++;
    out.insert(n == 0 ? base : base + "-" + std::to_string(n));
  }
  return out;
}

/// Problems with one link target seen from `md`, or "" if it is fine.
std::string check_target(const fs::path& md, const std::string& target) {
  if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) return "";
  const std::size_t hash = target.find('#');
  const std::string file = target.substr(0, hash);
  const fs::path resolved = file.empty() ? md : (md.parent_path() / file).lexically_normal();
  const fs::path rel = resolved.lexically_relative(kSource);
  if (rel.empty() || *rel.begin() == "..") return "points outside the repository";
  if (is_output_folder(rel.begin()->string())) return "points into a build/output folder";
  if (!fs::exists(resolved)) return "does not exist";
  if (hash != std::string::npos && resolved.extension() == ".md") {
    const std::string anchor = target.substr(hash + 1);
    if (anchors_of(resolved).count(anchor) == 0) return "has no heading for #" + anchor;
  }
  return "";
}

TEST(Docs, EveryRelativeLinkAndRepositoryPathExists) {
  // Markdown links [text](target) and [ref]: target, outside code blocks; and
  // `paths` in backticks whose first component is a folder of the repository
  // (scenarios/step.toml, include/eostab/core/) or an include path
  // (eostab/sim/random.hpp -> include/eostab/sim/random.hpp).
  std::set<std::string> top_dirs;
  for (const auto& e : fs::directory_iterator(kSource))
    if (e.is_directory() && !is_output_folder(e.path().filename().string()))
      top_dirs.insert(e.path().filename().string());
  const std::regex link(R"(\]\(([^)\s]+)(?:\s+"[^"]*")?\))");
  const std::regex ref_def(R"(^\s*\[[^\]]+\]:\s+(\S+))");
  const std::regex code_span("`([^`]+)`");
  std::vector<std::string> problems;
  int links = 0, paths = 0;
  for (const fs::path& md : markdown_files()) {
    const std::string name = md.lexically_relative(kSource).string();
    bool fenced = false;
    int line_no = 0;
    for (const std::string& line : lines_of(read_text(md))) {
      ++line_no;
      if (line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0) fenced = !fenced;
      if (fenced) continue;
      const std::string where = name + ":" + std::to_string(line_no) + ": ";
      std::vector<std::string> targets;
      for (std::sregex_iterator it(line.begin(), line.end(), link), end; it != end; ++it) targets.push_back((*it)[1]);
      std::smatch def;
      if (std::regex_search(line, def, ref_def)) targets.push_back(def[1]);
      for (const std::string& t : targets) {
        ++links;
        if (const std::string why = check_target(md, t); !why.empty()) problems.push_back(where + t + " " + why);
      }
      for (std::sregex_iterator it(line.begin(), line.end(), code_span), end; it != end; ++it) {
        const std::string token = (*it)[1];
        if (token.find('/') == std::string::npos || token.find_first_of(" <>{}*$…=|,") != std::string::npos) continue;
        const std::string first = token.substr(0, token.find('/'));
        fs::path p;
        if (top_dirs.count(first) != 0) {
          p = kSource / token;
        } else if (first == "eostab" && fs::exists(kSource / "include/eostab")) {
          p = kSource / "include" / token;
        } else {
          continue;
        }
        ++paths;
        if (!fs::exists(p)) problems.push_back(where + "`" + token + "` is not in the repository");
      }
    }
  }
  EXPECT_GE(links, 10);
  EXPECT_GE(paths, 20);
  for (const std::string& p : problems) ADD_FAILURE() << p;
}

TEST(Docs, NothingPointsAtFilesOutsideTheRepository) {
  // The project's working notes live outside the repository; no document,
  // comment or data file may send a reader there. (The names are split so
  // that this file does not match itself.)
  const std::vector<std::string> outside{std::string("NOTES") + ".md", std::string("DESIGN") + ".md",
                                         std::string("COMMON") + ".md", std::string("shared/") + "paper",
                                         std::string("/work") + "/"};
  const std::set<std::string> text_ext{".md", ".cpp",  ".hpp", ".h",  ".c",  ".toml", ".txt", ".cmake",
                                       ".sh", ".json", ".cff", ".in", ".ld", ".py",   ".yml", ".yaml"};
  std::vector<std::string> problems;
  int files = 0;
  for (auto it = fs::recursive_directory_iterator(kSource); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory()) {
      if (it.depth() == 0 && is_output_folder(name)) it.disable_recursion_pending();
      continue;
    }
    const bool script = it->path().parent_path().filename() == ".ci";  // .ci/run has no extension
    if (!it->is_regular_file() || (text_ext.count(it->path().extension().string()) == 0 && !script)) continue;
    ++files;
    const std::vector<std::string> lines = lines_of(read_text(it->path()));
    for (std::size_t i = 0; i < lines.size(); ++i)
      for (const std::string& o : outside)
        if (lines[i].find(o) != std::string::npos)
          problems.push_back(it->path().lexically_relative(kSource).string() + ":" + std::to_string(i + 1) +
                             ": names " + o + ", which is not in the repository");
  }
  EXPECT_GE(files, 50);
  for (const std::string& p : problems) ADD_FAILURE() << p;
}

/// The value of a top-level `key: value` line of CITATION.cff, quotes removed.
std::string cff_value(const std::string& cff, const std::string& key) {
  for (const std::string& line : lines_of(cff)) {
    if (line.rfind(key + ":", 0) != 0) continue;
    std::string v = line.substr(key.size() + 1);
    v.erase(0, v.find_first_not_of(' '));
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    return v;
  }
  return "<no " + key + ">";
}

TEST(Docs, CitationNamesThisVersionTheLicenceAndThePaper) {
  const std::string cff = read_text(kSource / "CITATION.cff");
  EXPECT_EQ(cff_value(cff, "cff-version"), "1.2.0");
  EXPECT_EQ(cff_value(cff, "type"), "software");
  EXPECT_EQ(cff_value(cff, "version"), EOSTAB_TEST_PROJECT_VERSION) << "CITATION.cff version != CMake project version";
  EXPECT_EQ(cff_value(cff, "license"), "MIT");
  EXPECT_NE(cff.find("\nauthors:\n  - "), std::string::npos);
  // The paper, as a reference with its exact title.
  const std::size_t refs = cff.find("\nreferences:\n");
  ASSERT_NE(refs, std::string::npos);
  EXPECT_NE(cff.find(std::string("title: \"") + kPaperTitle + "\"", refs), std::string::npos);
  // The licence file is the MIT licence, and the README names it.
  const std::string license = read_text(kSource / "LICENSE");
  EXPECT_EQ(license.rfind("MIT License\n", 0), 0u);
  EXPECT_NE(license.find("Permission is hereby granted, free of charge"), std::string::npos);
  const std::string readme = read_text(kSource / "README.md");
  EXPECT_NE(readme.find("MIT licence ([LICENSE](LICENSE))"), std::string::npos);
  EXPECT_NE(readme.find("[CITATION.cff](CITATION.cff)"), std::string::npos);
}

/// The text with every run of blanks and line breaks made one space (a title
/// may be wrapped over two lines).
std::string one_line(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool blank = c == ' ' || c == '\n' || c == '\t' || c == '\r';
    if (!blank) out += c;
    else if (!out.empty() && out.back() != ' ') out += ' ';
  }
  return out;
}

TEST(Docs, ReadmeAndReproductionCiteThePaperByItsTitle) {
  for (const char* doc : {"README.md", "docs/reproduction.md"})
    EXPECT_NE(one_line(read_text(kSource / doc)).find(std::string("*") + kPaperTitle + "*"), std::string::npos)
        << doc << " does not cite the paper by its title";
}

TEST(Docs, ChangelogHasUnreleasedAndThisVersion) {
  const std::string log = read_text(kSource / "CHANGELOG.md");
  EXPECT_NE(log.find("\n## [Unreleased]\n"), std::string::npos);
  EXPECT_NE(log.find(std::string("\n## [") + EOSTAB_TEST_PROJECT_VERSION + "]"), std::string::npos)
      << "CHANGELOG.md has no section for the project version";
}

}  // namespace
