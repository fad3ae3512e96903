// eostab: one colour and one dash per controller name, in every figure (the
// gnuplot figures of the CLI, the paper's, the fronts', the Bode plots) and on
// the page (the server sends each controller's colour with its run). The one
// table: kControllerStyles; a name it does not list gets a colour of
// kExtraColours chosen from the name alone (FNV-1a), so it too is the same in
// every figure.
#pragma once

#include <string>
#include <string_view>

namespace eostab::io {

struct LineStyle {
  const char* name;    ///< controller name ("" for a fallback style)
  const char* colour;  ///< "#rrggbb"
  int dash;            ///< gnuplot dashtype: 1 solid, 2 dashed, 3 dotted, 4 dash-dot, 5 dash-dot-dot
};

/// The shipped controllers' names (Okabe-Ito colours: told apart with any colour vision).
inline constexpr LineStyle kControllerStyles[] = {
    {"i-nftsmc", "#0072b2", 1},      // blue, solid: the paper's law
    {"nftsmc-fixed", "#009e73", 4},  // bluish green, dash-dot
    {"smc", "#d55e00", 2},           // vermillion, dashed
    {"adrc", "#cc79a7", 5},          // reddish purple, dash-dot-dot
    {"pid", "#e69f00", 3},           // orange, dotted
    {"replay", "#56b4e9", 1},        // sky blue, solid
};
/// Colours for other names (solid), none of them a colour of the table.
inline constexpr const char* kExtraColours[] = {"#1b3a6b", "#8c564b", "#7f7f7f", "#bcbd22", "#17becf", "#6a3d9a"};
/// The reference θ_d: black, dashed.
inline constexpr LineStyle kReferenceStyle{"reference", "#000000", 2};

/// The style of a controller name: its row of kControllerStyles, else a colour
/// of kExtraColours by the name's FNV-1a hash, solid.
[[nodiscard]] LineStyle controller_style(std::string_view name) noexcept;

/// A gnuplot "with" clause drawing `name`'s series: `with` ("lines lw 2",
/// "linespoints lw 2 pt 7 ps 0.6", "points pt 7 ps 1.6") with its colour, and
/// its dash for lines.
[[nodiscard]] std::string gnuplot_style(std::string_view name, std::string_view with = "lines lw 2");

}  // namespace eostab::io
