#include "eostab/io/plot.hpp"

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

void write_figure(const Figure& fig, const std::string& stem, std::size_t max_points) {
  if (!have_gnuplot()) throw OutputError("gnuplot not found (apt-get install gnuplot-nox) while writing " + stem);
  const std::string tag = ".tmp." + std::to_string(::getpid());
  const std::string data = stem + tag + ".dat";
  const std::string script = stem + tag + ".gp";
  {
    std::ofstream d(data);
    for (std::size_t k = 0; k < fig.series.size(); ++k) {
      const Series& s = fig.series[k];
      const std::size_t n = s.x.size();
      const std::size_t stride = n > max_points ? (n + max_points - 1) / max_points : 1;
      char line[96];
      for (std::size_t i = 0; i < n; i += stride) {
        std::snprintf(line, sizeof line, "%.9g %.9g\n", s.x[i], s.y[i]);
        d << line;
      }
      if (n > 0 && (n - 1) % stride != 0) {
        std::snprintf(line, sizeof line, "%.9g %.9g\n", s.x[n - 1], s.y[n - 1]);
        d << line;
      }
      d << "\n\n";
    }
    if (!d) throw OutputError(data + ": cannot write");
  }
  const auto plot_cmd = [&] {
    std::string c = "plot ";
    for (std::size_t k = 0; k < fig.series.size(); ++k) {
      if (k) c += ", ";
      c += quote(data) + " index " + std::to_string(k) + " using 1:2 with " +
           (fig.series[k].style.empty() ? std::string("lines lw 2") : fig.series[k].style) + " title " +
           quote(fig.series[k].title);
    }
    return c + "\n";
  };
  std::ostringstream gp;
  gp << "set encoding utf8\n"
     << "set title " << quote(fig.title) << "\n"
     << "set xlabel " << quote(fig.xlabel) << "\n"
     << "set ylabel " << quote(fig.ylabel) << "\n"
     << "set grid\nset key outside right top box\nset format y '%g'\n";
  if (fig.logscale_y) gp << "set logscale y\n";
  gp << "set terminal pngcairo size 1100,620 enhanced font 'DejaVu Sans,11' noenhanced\n"
     << "set output " << quote(stem + tag + ".png") << "\n"
     << plot_cmd() << "unset output\n"
     << "set terminal svg size 1100,620 dynamic font 'DejaVu Sans,11' noenhanced\n"
     << "set output " << quote(stem + tag + ".svg") << "\n"
     << plot_cmd() << "unset output\n";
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
