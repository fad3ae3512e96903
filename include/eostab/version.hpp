// eostab: which eostab this is. The values are fixed at build time (the git
// commit by cmake/eostab-build-info.cmake), so outputs can name the exact build
// that made them.
#pragma once

#include <string>

namespace eostab {

/// The release, "MAJOR.MINOR.PATCH" (the CMake project version), e.g. "0.1.0".
[[nodiscard]] const char* version() noexcept;

/// The git commit the library was built from (full hex), or "unknown" when it
/// was built without git metadata (a source tarball, or sources vendored
/// inside another repository).
[[nodiscard]] const char* git_commit() noexcept;

/// True when tracked files differed from git_commit() at build time.
[[nodiscard]] bool git_dirty() noexcept;

/// What `eostab --version` prints: "eostab 0.1.0 (git 1a2b3c4d)",
/// "eostab 0.1.0 (git 1a2b3c4d, dirty)" or "eostab 0.1.0 (git unknown)".
/// The commit is abbreviated to 8 hex digits.
[[nodiscard]] std::string version_line();

}  // namespace eostab
