// eostab::version_line(); version(), git_commit() and git_dirty() are in the
// generated eostab_build_info.cpp (cmake/eostab-build-info.cmake).
#include "eostab/version.hpp"

#include <string>

namespace eostab {

std::string version_line() {
  const std::string commit = git_commit();
  std::string line = std::string("eostab ") + version() + " (git " + commit.substr(0, 8);
  if (git_dirty()) line += ", dirty";
  return line + ")";
}

}  // namespace eostab
