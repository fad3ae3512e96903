// eostab: figures through gnuplot (Debian's gnuplot-nox), as PNG and SVG.
#pragma once

#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"

namespace eostab {

struct Series {
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  std::string style;  ///< gnuplot "with" clause, "" = lines
};

struct Figure {
  std::string title;
  std::string xlabel;  ///< with unit, e.g. "time t [s]"
  std::string ylabel;
  std::vector<Series> series;
  bool logscale_y{false};
  bool logscale_x{false};  ///< points with x <= 0 (y <= 0 under logscale_y) or non-finite are left out
};

/// Writes STEM.png and STEM.svg (atomically). Throws OutputError when gnuplot
/// is missing or fails. Long series are decimated to at most `max_points`.
void write_figure(const Figure& fig, const std::string& stem, std::size_t max_points = 4000);

/// Panels stacked vertically in one figure sharing its width (a Bode plot:
/// magnitude above phase), with an overall title; otherwise as write_figure.
void write_figure_stack(const std::vector<Figure>& panels, const std::string& title, const std::string& stem,
                        std::size_t max_points = 4000);

/// Overlay figures of every controller of a run, in DIR: tracking, error,
/// control (u), sliding variable (s), observer error (D - D̂).
void write_comparison_figures(const ScenarioRun& run, const std::string& dir);

/// Whether a usable gnuplot is on the PATH.
[[nodiscard]] bool have_gnuplot();

}  // namespace eostab
