// eostab serve: lookup in the embedded files (eostab/serve/assets.hpp); the
// files themselves are in the source CMake generates (cmake/embed.cmake).
#include "eostab/serve/assets.hpp"

namespace eostab::serve {

const Asset* find_asset(std::span<const Asset> assets, std::string_view path) {
  for (const Asset& a : assets)
    if (a.path == path) return &a;
  return nullptr;
}

}  // namespace eostab::serve
