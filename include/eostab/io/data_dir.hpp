// eostab: where the data files of this eostab are (the paper's scenarios), found
// from the executable's own location, never from a path baked in at build time.
//
//   installed:   <prefix>/bin/eostab  ->  <prefix>/share/eostab/scenarios
//   build tree:  build/eostab         ->  the folder named in build/eostab-data-dir.txt
//                                         (the source tree, written by CMake)
//
// The installed form is relative, so a prefix can be moved or copied whole.
#pragma once

#include <filesystem>

namespace eostab {

/// The build tree's locator: a one-line text file next to the executable that
/// names the folder holding scenarios/ (CMake writes it; it is never installed).
inline constexpr const char* kDataDirLocator = "eostab-data-dir.txt";

/// The folder holding scenarios/ for an eostab executable at `executable`:
/// first the folder named by kDataDirLocator next to it (a build tree; a
/// relative name is taken from the executable's folder), then
/// `<dir of executable>/<bin-to-data>` (the installed layout, e.g.
/// ../share/eostab). Returns an empty path when neither has a scenarios/ folder.
[[nodiscard]] std::filesystem::path data_dir_for_executable(const std::filesystem::path& executable);

/// The same search for any installed file of eostab (the Python module, say):
/// kDataDirLocator in `folder` first, then `folder/<installed_relative>`.
/// Returns an empty path when neither has a scenarios/ folder.
[[nodiscard]] std::filesystem::path data_dir_from(const std::filesystem::path& folder,
                                                  const std::filesystem::path& installed_relative);

/// `<bin-to-data>`: the installed data folder relative to the installed
/// executable's folder ("../share/eostab" for the default GNU layout).
[[nodiscard]] const char* installed_data_dir_from_bin() noexcept;

/// The running program's path (/proc/self/exe on Linux); empty where the
/// platform does not say.
[[nodiscard]] std::filesystem::path current_executable();

}  // namespace eostab
