#include "eostab/io/plot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "eostab/io/output.hpp"

namespace eostab {

namespace fs = std::filesystem;

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void run_gnuplot(const std::string& script_path) {
  const std::string cmd = "gnuplot " + script_path + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) throw OutputError("cannot start gnuplot");
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int rc = ::pclose(p);
  if (rc != 0) throw OutputError("gnuplot failed: " + out.substr(0, 400));
}

}  // namespace

namespace {

// A point gnuplot can draw on the figure's axes.
bool drawable(const Figure& f, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  if (f.logscale_x && !(x > 0.0)) return false;
  if (f.logscale_y && !(y > 0.0)) return false;
  return true;
}

// Writes the series of every panel as consecutive gnuplot data blocks (two
// blank lines apart; block k of the file = the k-th series overall).
void write_data(const std::vector<Figure>& panels, const std::string& path, std::size_t max_points) {
  std::ofstream d(path);
  for (const Figure& fig : panels)
    for (const Series& s : fig.series) {
      std::vector<std::size_t> keep;
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (drawable(fig, s.x[i], s.y[i])) keep.push_back(i);
      const std::size_t n = keep.size();
      const std::size_t stride = n > max_points ? (n + max_points - 1) / max_points : 1;
      char line[96];
      for (std::size_t i = 0; i < n; i += stride) {
        std::snprintf(line, sizeof line, "%.9g %.9g\n", s.x[keep[i]], s.y[keep[i]]);
        d << line;
      }
      if (n > 0 && (n - 1) % stride != 0) {
        std::snprintf(line, sizeof line, "%.9g %.9g\n", s.x[keep[n - 1]], s.y[keep[n - 1]]);
        d << line;
      }
      if (n == 0) d << "nan nan\n";  // keep the block, so that the indices stay in step
      d << "\n\n";
    }
  if (!d) throw OutputError(path + ": cannot write");
}

// The settings and plot command of one panel whose first series is data block `first`.
std::string panel_script(const Figure& fig, const std::string& data, std::size_t first) {
  std::ostringstream gp;
  gp << "set title " << quote(fig.title) << "\n"
     << "set xlabel " << quote(fig.xlabel) << "\n"
     << "set ylabel " << quote(fig.ylabel) << "\n"
     << (fig.logscale_y ? "set logscale y\n" : "unset logscale y\n")
     << (fig.logscale_x ? "set logscale x\n" : "unset logscale x\n") << "plot ";
  for (std::size_t k = 0; k < fig.series.size(); ++k) {
    if (k) gp << ", ";
    gp << quote(data) << " index " << first + k << " using 1:2 with "
       << (fig.series[k].style.empty() ? std::string("lines lw 2") : fig.series[k].style) << " title "
       << quote(fig.series[k].title);
  }
  gp << "\n";
  return gp.str();
}

void render(const std::vector<Figure>& panels, const std::string& title, const std::string& stem,
            std::size_t max_points) {
  if (!have_gnuplot()) throw OutputError("gnuplot not found (apt-get install gnuplot-nox) while writing " + stem);
  const std::string tag = ".tmp." + std::to_string(::getpid());
  const std::string data = stem + tag + ".dat";
  const std::string script = stem + tag + ".gp";
  write_data(panels, data, max_points);
  const auto plots = [&] {
    std::string c;
    if (panels.size() > 1) c += "set multiplot layout " + std::to_string(panels.size()) + ",1 title " + quote(title) + "\n";
    std::size_t first = 0;
    for (const Figure& f : panels) {
      c += panel_script(f, data, first);
      first += f.series.size();
    }
    if (panels.size() > 1) c += "unset multiplot\n";
    return c;
  };
  const int height = panels.size() > 1 ? 420 * static_cast<int>(panels.size()) : 620;
  std::ostringstream gp;
  gp << "set encoding utf8\n"
     << "set grid\nset key outside right top box\nset format y '%g'\n"
     << "set terminal pngcairo size 1100," << height << " enhanced font 'DejaVu Sans,11' noenhanced\n"
     << "set output " << quote(stem + tag + ".png") << "\n"
     << plots() << "unset output\n"
     << "set terminal svg size 1100," << height << " dynamic font 'DejaVu Sans,11' noenhanced\n"
     << "set output " << quote(stem + tag + ".svg") << "\n"
     << plots() << "unset output\n";
  {
    std::ofstream s(script);
    s << gp.str();
  }
  try {
    run_gnuplot(script);
  } catch (...) {
    std::remove(data.c_str());
    std::remove(script.c_str());
    std::remove((stem + tag + ".png").c_str());
    std::remove((stem + tag + ".svg").c_str());
    throw;
  }
  std::remove(data.c_str());
  std::remove(script.c_str());
  for (const char* ext : {".png", ".svg"}) {
    if (std::rename((stem + tag + ext).c_str(), (stem + ext).c_str()) != 0)
      throw OutputError(stem + ext + ": cannot rename the temporary figure");
  }
}

}  // namespace

void write_figure(const Figure& fig, const std::string& stem, std::size_t max_points) {
  render({fig}, fig.title, stem, max_points);
}

void write_figure_stack(const std::vector<Figure>& panels, const std::string& title, const std::string& stem,
                        std::size_t max_points) {
  render(panels, title, stem, max_points);
}

void write_comparison_figures(const ScenarioRun& run, const std::string& dir) {
  make_output_dir(dir);
  const auto make = [&](const std::string& name, const std::string& title, const std::string& ylabel, auto column,
                        bool with_ref) {
    Figure f;
    f.title = run.scenario.name + ": " + title;
    f.xlabel = "time t [s]";
    f.ylabel = ylabel;
    if (with_ref && !run.runs.empty()) {
      const Trace& t0 = run.runs.front().result.trace;
      f.series.push_back({"reference", t0.t_s, t0.theta_ref_rad, "lines lw 2 dt 2 lc rgb 'black'"});
    }
    for (const ControllerRun& r : run.runs) {
      const Trace& t = r.result.trace;
      f.series.push_back({r.result.controller, t.t_s, column(t), ""});
    }
    write_figure(f, (fs::path(dir) / name).string());
  };
  make(
      "tracking", "angle tracking", "pitch angle θ [rad]", [](const Trace& t) { return t.theta_rad; }, true);
  make(
      "error", "tracking error", "error e = θ - θ_d [rad]", [](const Trace& t) { return t.error_rad; }, false);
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

}  // namespace eostab
