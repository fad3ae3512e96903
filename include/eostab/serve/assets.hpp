// eostab serve: the files built into the binary. The page's bundle
// (web/dist/, built from web/src/ by esbuild) and the example scenarios
// (scenarios/*.toml) are turned into byte arrays by CMake
// (cmake/embed.cmake) when eostab is built, so `eostab serve` needs neither
// npm nor the source tree at run time.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace eostab::serve {

struct Asset {
  std::string_view path;          ///< URL path ("/", "/app.js") or example file name ("step.toml")
  std::string_view content_type;  ///< "" for examples
  std::string_view bytes;
};

/// The page: "/" (index.html), "/app.js", "/app.css".
[[nodiscard]] std::span<const Asset> page_assets();
/// The example scenarios offered by the page, by file name.
[[nodiscard]] std::span<const Asset> example_scenarios();
/// The asset with this path, or nullptr.
[[nodiscard]] const Asset* find_asset(std::span<const Asset> assets, std::string_view path);

}  // namespace eostab::serve
