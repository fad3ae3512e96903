#include "eostab/io/text.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>

#include <fmt/format.h>

namespace eostab::io {

namespace {

/// One decoded code point and its length in bytes (invalid: 0xFFFD, 1 byte).
struct Decoded {
  char32_t cp;
  std::size_t len;
};

Decoded decode(std::string_view s, std::size_t i) noexcept {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const auto cont = [&](std::size_t k) { return i + k < s.size() && (b(k) & 0xC0U) == 0x80U; };
  if (c < 0x80U) return {c, 1};
  if ((c & 0xE0U) == 0xC0U && c >= 0xC2U && cont(1)) return {static_cast<char32_t>(((c & 0x1FU) << 6) | (b(1) & 0x3FU)), 2};
  if ((c & 0xF0U) == 0xE0U && cont(1) && cont(2)) {
    const char32_t cp = ((c & 0x0FU) << 12) | ((b(1) & 0x3FU) << 6) | (b(2) & 0x3FU);
    if (cp >= 0x800 && (cp < 0xD800 || cp > 0xDFFF)) return {cp, 3};
  }
  if ((c & 0xF8U) == 0xF0U && cont(1) && cont(2) && cont(3)) {
    const char32_t cp = ((c & 0x07U) << 18) | ((b(1) & 0x3FU) << 12) | ((b(2) & 0x3FU) << 6) | (b(3) & 0x3FU);
    if (cp >= 0x10000 && cp <= 0x10FFFF) return {cp, 4};
  }
  return {0xFFFD, 1};
}

struct Range {
  char32_t lo, hi;
};

bool in(char32_t cp, const Range* r, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; ++k)
    if (cp >= r[k].lo && cp <= r[k].hi) return true;
  return false;
}

// Combining marks (general category Mn/Me in the blocks that hold them) and zero-width characters.
constexpr Range kZero[] = {{0x0300, 0x036F}, {0x0483, 0x0489}, {0x0591, 0x05BD}, {0x0610, 0x061A},
                           {0x064B, 0x065F}, {0x0E31, 0x0E31}, {0x0E34, 0x0E3A}, {0x1AB0, 0x1AFF},
                           {0x1DC0, 0x1DFF}, {0x200B, 0x200F}, {0x202A, 0x202E}, {0x2060, 0x2064},
                           {0x20D0, 0x20FF}, {0xFE00, 0xFE0F}, {0xFE20, 0xFE2F}, {0xFEFF, 0xFEFF}};
// East Asian wide and fullwidth, and the emoji blocks.
constexpr Range kWide[] = {{0x1100, 0x115F},   {0x2E80, 0x303E},   {0x3041, 0x33FF},  {0x3400, 0x4DBF},
                           {0x4E00, 0x9FFF},   {0xA000, 0xA4CF},   {0xAC00, 0xD7A3},  {0xF900, 0xFAFF},
                           {0xFE30, 0xFE4F},   {0xFF00, 0xFF60},   {0xFFE0, 0xFFE6},  {0x1F300, 0x1F64F},
                           {0x1F900, 0x1F9FF}, {0x20000, 0x2FFFD}, {0x30000, 0x3FFFD}};

std::size_t width_of(char32_t cp) noexcept {
  if (cp < 0x20 || (cp >= 0x7F && cp < 0xA0)) return 0;
  if (in(cp, kZero, std::size(kZero))) return 0;
  if (in(cp, kWide, std::size(kWide))) return 2;
  return 1;
}

}  // namespace

std::size_t display_width(std::string_view s) noexcept {
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.size();) {
    const Decoded d = decode(s, i);
    w += width_of(d.cp);
    i += d.len;
  }
  return w;
}

std::string pad_right(std::string_view s, std::size_t width) {
  const std::size_t w = display_width(s);
  return fmt::format("{}{:{}}", s, "", w < width ? width - w : 0);
}

std::string pad_left(std::string_view s, std::size_t width) {
  const std::size_t w = display_width(s);
  return fmt::format("{:{}}{}", "", w < width ? width - w : 0, s);
}

std::string truncate_to_width(std::string_view s, std::size_t width) {
  if (display_width(s) <= width) return std::string(s);
  const std::size_t keep = width > 3 ? width - 3 : 0;
  std::size_t w = 0, i = 0;
  while (i < s.size()) {
    const Decoded d = decode(s, i);
    const std::size_t cw = width_of(d.cp);
    if (w + cw > keep) break;
    w += cw;
    i += d.len;
  }
  return std::string(s.substr(0, i)) + std::string(std::min<std::size_t>(3, width), '.');
}

std::string render_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                         const std::vector<Align>& align) {
  const std::size_t nc = header.size();
  std::vector<std::size_t> w(nc, 0);
  for (std::size_t c = 0; c < nc; ++c) w[c] = display_width(header[c]);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size() && c < nc; ++c) w[c] = std::max(w[c], display_width(r[c]));
  const auto right = [&](std::size_t c) {
    if (c < align.size()) return align[c] == Align::kRight;
    return c != 0 && c + 1 != nc;
  };
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (std::size_t c = 0; c < cells.size() && c < nc; ++c) {
      if (c) out += "  ";
      out += right(c) ? pad_left(cells[c], w[c]) : pad_right(cells[c], w[c]);
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out + "\n";
  };
  std::string out = line(header);
  std::size_t total = 0;
  for (std::size_t c = 0; c < nc; ++c) total += w[c] + (c ? 2 : 0);
  out += std::string(total, '-') + "\n";
  for (const auto& r : rows) out += line(r);
  return out;
}

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string shortest_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string in_quotes(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  out += s;
  out += '"';
  return out;
}

}  // namespace eostab::io
