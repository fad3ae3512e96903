// eostab: text tables for terminals, aligned by display width (the columns a
// terminal shows), not by bytes: "rad·s", "rad/s²" and "D̂" are 5, 6 and 1
// columns wide although they take 6, 7 and 3 bytes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace eostab::io {

/// The columns `utf8` takes in a terminal: 1 per code point, 0 for combining
/// marks, zero-width characters and C0/C1 controls, 2 for East Asian wide and
/// fullwidth characters and emoji. Invalid UTF-8 counts 1 per bad byte.
[[nodiscard]] std::size_t display_width(std::string_view utf8) noexcept;

/// `s` padded with spaces to `width` display columns (left-aligned text), or
/// right-aligned; unchanged when it is already as wide.
[[nodiscard]] std::string pad_right(std::string_view s, std::size_t width);
[[nodiscard]] std::string pad_left(std::string_view s, std::size_t width);

/// `s` cut to at most `width` display columns, ending in "..." when cut
/// (never inside a UTF-8 sequence, combining marks stay with their base).
[[nodiscard]] std::string truncate_to_width(std::string_view s, std::size_t width);

/// `v` with 10 significant digits ("%.10g"), for messages.
[[nodiscard]] std::string number_text(double v);

/// The shortest text that reads back as `v` (std::to_chars).
[[nodiscard]] std::string shortest_text(double v);

/// `s` between double quotes, for messages.
[[nodiscard]] std::string in_quotes(std::string_view s);

enum class Align : int { kLeft = 0, kRight = 1 };

/// An aligned table: the header, a rule of '-' under it, the rows; columns
/// separated by two spaces; trailing spaces removed. `align` gives each
/// column's alignment (missing entries: the first and last column left, the
/// others right).
[[nodiscard]] std::string render_table(const std::vector<std::string>& header,
                                       const std::vector<std::vector<std::string>>& rows,
                                       const std::vector<Align>& align = {});

}  // namespace eostab::io
