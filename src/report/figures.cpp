// Overlay figures of a run's controllers (eostab/report/figures.hpp).
#include "eostab/report/figures.hpp"

#include <cmath>

#include "eostab/io/plot.hpp"
#include "eostab/io/style.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

std::string reference_style() {
  return std::string("lines lw 2 lc rgb '") + io::kReferenceStyle.colour + "' dt " +
         std::to_string(io::kReferenceStyle.dash);
}

std::vector<Figure> with_log_magnitude(const Figure& f) {
  Figure top = f;
  top.title.clear();  // the stack's title says it once
  return {top, log_magnitude_panel(f)};
}

Figure log_magnitude_panel(const Figure& f) {
  Figure m;
  m.title = "|e| on a log scale: the transient and the residual error at once";
  m.xlabel = f.xlabel;
  m.ylabel = "|e| [rad]";
  m.logscale_y = true;  // zeros are left out (docs: a log axis shows positive values only)
  for (const Series& s : f.series) {
    Series a = s;
    for (double& y : a.y) y = std::fabs(y);
    m.series.push_back(std::move(a));
  }
  return m;
}

void add_comparison_figures(const ScenarioRun& run, io::OutputTransaction& out, const std::string& rel_dir,
                            std::size_t max_points) {
  const std::string prefix = rel_dir.empty() ? "" : rel_dir + "/";
  const auto make = [&](const std::string& name, const std::string& title, const std::string& ylabel, auto column,
                        bool with_ref) {
    Figure f;
    f.title = run.scenario.name + ": " + title;
    f.xlabel = "time t [s]";
    f.ylabel = ylabel;
    if (with_ref && !run.runs.empty()) {
      const Trace& t0 = run.runs.front().result.trace;
      f.series.push_back({"reference θ_{d}", t0.t_s, t0.theta_ref_rad, reference_style()});
    }
    for (const ControllerRun& r : run.runs) {
      const Trace& t = r.result.trace;
      f.series.push_back({r.result.controller, t.t_s, column(t), io::gnuplot_style(r.result.controller)});
    }
    if (name == "error") add_figure_stack(with_log_magnitude(f), f.title, out, prefix + name, max_points);
    else add_figure(f, out, prefix + name, max_points);
  };
  make(
      "tracking", "angle tracking", "pitch angle θ [rad]", [](const Trace& t) { return t.theta_rad; }, true);
  make(
      "error", "tracking error", "error e = θ − θ_{d} [rad]", [](const Trace& t) { return t.error_rad; }, false);
  make(
      "control", "control effort", "command U [V]", [](const Trace& t) { return t.u_V; }, false);
  make(
      "sliding", "sliding variable", "sliding variable s [rad]", [](const Trace& t) { return t.s; }, false);
  make(
      "observer_error", "observer error", "D - D̂ [rad/s²]",
      [](const Trace& t) {
        std::vector<double> v(t.size());
        for (std::size_t i = 0; i < t.size(); ++i) v[i] = t.d[i] - t.d_hat[i];
        return v;
      },
      false);
}

void write_comparison_figures(const ScenarioRun& run, const std::string& dir) {
  io::OutputTransaction tx(dir);
  add_comparison_figures(run, tx);
  tx.commit();
}

}  // namespace eostab
