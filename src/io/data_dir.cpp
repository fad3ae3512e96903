// eostab::data_dir_for_executable(): the executable's folder, then either the
// installed relative layout or the build tree's locator file.
#include "eostab/io/data_dir.hpp"

#include <fstream>
#include <string>
#include <system_error>

#ifndef EOSTAB_BIN_TO_DATA_DIR
#error "EOSTAB_BIN_TO_DATA_DIR (the installed data folder relative to the bin folder) is set by CMakeLists.txt"
#endif

namespace eostab {

namespace fs = std::filesystem;

namespace {

bool has_scenarios(const fs::path& dir) {
  std::error_code ec;
  return !dir.empty() && fs::is_directory(dir / "scenarios", ec);
}

/// The first line of the locator, without trailing spaces or CR; empty if absent.
fs::path read_locator(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) return {};
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  return fs::path(line);
}

}  // namespace

const char* installed_data_dir_from_bin() noexcept { return EOSTAB_BIN_TO_DATA_DIR; }

fs::path data_dir_from(const fs::path& folder, const fs::path& installed_relative) {
  if (folder.empty()) return {};
  // The locator first: it exists only in a build tree, and a build folder may
  // well sit inside a prefix that has an installed eostab of its own.
  fs::path located = read_locator(folder / kDataDirLocator);
  if (!located.empty() && located.is_relative()) located = folder / located;
  if (has_scenarios(located)) return located.lexically_normal();
  const fs::path installed = (folder / installed_relative).lexically_normal();
  if (has_scenarios(installed)) return installed;
  return {};
}

fs::path data_dir_for_executable(const fs::path& executable) {
  if (executable.empty()) return {};
  return data_dir_from(executable.parent_path(), installed_data_dir_from_bin());
}

fs::path current_executable() {
#if defined(__linux__)
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return p;
#endif
  return {};
}

}  // namespace eostab
