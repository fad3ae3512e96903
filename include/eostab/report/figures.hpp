// eostab: the overlay figures of every controller of a run (gnuplot, PNG and SVG).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

/// The reference θ_d's gnuplot style (io::kReferenceStyle).
[[nodiscard]] std::string reference_style();
/// The panel under an error figure: the same series as |e| on a log axis, so
/// that a long run's axis does not hide the transient (issue 24).
[[nodiscard]] Figure log_magnitude_panel(const Figure& error_figure);
/// An error figure as a stack: the figure (its title moved to the stack's) over its log-|e| panel.
[[nodiscard]] std::vector<Figure> with_log_magnitude(const Figure& error_figure);

/// Overlay figures of every controller of a run: tracking, error (with its
/// log-|e| panel), control (u), sliding variable (s), observer error (D - D̂);
/// REL_DIR/NAME.{png,svg}. Each controller in its colour and dash (io/style.hpp).
void add_comparison_figures(const ScenarioRun& run, io::OutputTransaction& out, const std::string& rel_dir = "",
                            std::size_t max_points = 4000);

/// The same as one transaction on `dir`, committed.
void write_comparison_figures(const ScenarioRun& run, const std::string& dir);

}  // namespace eostab
