// eostab: the controllers' line styles (eostab/io/style.hpp).
#include "eostab/io/style.hpp"

#include <cstdint>
#include <iterator>

namespace eostab::io {

LineStyle controller_style(std::string_view name) noexcept {
  for (const LineStyle& s : kControllerStyles)
    if (name == s.name) return s;
  std::uint32_t h = 2166136261u;  // FNV-1a, 32 bits
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 16777619u;
  }
  return {"", kExtraColours[h % std::size(kExtraColours)], 1};
}

std::string gnuplot_style(std::string_view name, std::string_view with) {
  const LineStyle s = controller_style(name);
  std::string out(with);
  out += " lc rgb '";
  out += s.colour;
  out += "'";
  if (with.substr(0, 5) == "lines") out += " dt " + std::to_string(s.dash);  // lines and linespoints
  return out;
}

}  // namespace eostab::io
