#include "eostab/io/plot.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace eostab {

namespace fs = std::filesystem;

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  const std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  for (;;) {
    const std::size_t colon = dirs.find(':', start);
    const std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const std::string exe = (dir.empty() ? std::string(1, '.') : dir) + "/gnuplot";
    struct stat st {};
    if (::stat(exe.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(exe.c_str(), X_OK) == 0) return exe;
    if (colon == std::string::npos) return "";
    start = colon + 1;
  }
}

bool have_gnuplot() { return !find_gnuplot().empty(); }

int gnuplot_timeout_s() {
  const char* v = std::getenv("EOSTAB_GNUPLOT_TIMEOUT_S");
  if (v == nullptr || *v == '\0') return kGnuplotTimeoutS;
  char* end = nullptr;
  const long s = std::strtol(v, &end, 10);
  if (end == nullptr || *end != '\0' || s < 1 || s > 3600) return kGnuplotTimeoutS;
  return static_cast<int>(s);
}

namespace {

/// A gnuplot single-quoted string: '' is the only escape; control characters
/// (which would end a command) become spaces.
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

/// gnuplot's output on one line: whitespace runs folded to one space, at most
/// 600 characters (its first complaint is the one that matters).
std::string fold(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool space = c == '\n' || c == '\r' || c == '\t' || c == ' ';
    if (space) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else if (static_cast<unsigned char>(c) >= 0x20) {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  if (out.size() > 600) out = out.substr(0, 600) + " ...";
  return out;
}

/// Blocks SIGPIPE in this thread while it writes to gnuplot's stdin (a gnuplot
/// that exits early then gives EPIPE instead of killing eostab), and discards
/// a SIGPIPE left pending before the mask is restored.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_, &saved_);
  }
  ~SigpipeBlock() {
    sigset_t pending;
    sigemptyset(&pending);
    if (sigpending(&pending) == 0 && sigismember(&pending, SIGPIPE) == 1) {
      const timespec zero{0, 0};
      (void)sigtimedwait(&pipe_, nullptr, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &saved_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

 private:
  sigset_t pipe_{};
  sigset_t saved_{};
};

/// Runs gnuplot in `cwd` with `script` on stdin; throws OutputError naming `what`.
void run_gnuplot(const std::string& script, const std::string& cwd, const std::string& what) {
  const std::string exe = find_gnuplot();
  if (exe.empty())
    throw OutputError(what + ": gnuplot is not on the PATH (apt-get install gnuplot-nox); nothing was written");
  int in[2] = {-1, -1};
  int err[2] = {-1, -1};
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
    const int e = errno;
    for (int fd : {in[0], in[1], err[0], err[1]})
      if (fd >= 0) ::close(fd);
    throw OutputError(what + ": cannot start gnuplot (" + std::strerror(e) + ")");
  }
  char arg0[] = "gnuplot";
  char* const argv[] = {arg0, nullptr};
  const SigpipeBlock block;
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {in[0], in[1], err[0], err[1]}) ::close(fd);
    throw OutputError(what + ": cannot start gnuplot (" + std::strerror(e) + ")");
  }
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::dup2(in[0], STDIN_FILENO);
    ::dup2(err[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::execv(exe.c_str(), argv);
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(err[1]);
  (void)::fcntl(in[1], F_SETFL, O_NONBLOCK);
  (void)::fcntl(err[0], F_SETFL, O_NONBLOCK);
  std::string output;  // gnuplot's stderr and stdout (the tail is kept)
  std::size_t sent = 0;
  bool writing = true;
  bool reading = true;
  bool timed_out = false;
  const int timeout_s = gnuplot_timeout_s();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  if (script.empty()) {
    ::close(in[1]);
    writing = false;
  }
  while (writing || reading) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd fds[2];
    nfds_t nfds = 0;
    int wi = -1;
    int ri = -1;
    if (writing) {
      fds[nfds] = {in[1], POLLOUT, 0};
      wi = static_cast<int>(nfds++);
    }
    if (reading) {
      fds[nfds] = {err[0], POLLIN, 0};
      ri = static_cast<int>(nfds++);
    }
    const int pr = ::poll(fds, nfds, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (pr < 0 && errno != EINTR) break;
    if (pr <= 0) continue;
    if (wi >= 0 && fds[wi].revents != 0) {
      const ssize_t w = ::write(in[1], script.data() + sent, script.size() - sent);
      if (w > 0) sent += static_cast<std::size_t>(w);
      if ((w < 0 && errno != EAGAIN && errno != EINTR) || sent == script.size()) {
        ::close(in[1]);  // EOF: gnuplot runs what it read and exits (EPIPE: it already exited)
        writing = false;
      }
    }
    if (ri >= 0 && fds[ri].revents != 0) {
      char buf[4096];
      const ssize_t r = ::read(err[0], buf, sizeof buf);
      if (r > 0) {
        if (output.size() < 8192) output.append(buf, static_cast<std::size_t>(std::min<ssize_t>(r, 8192)));
      } else if (r == 0 || (errno != EAGAIN && errno != EINTR)) {
        reading = false;
      }
    }
  }
  if (writing) ::close(in[1]);
  ::close(err[0]);
  int wstatus = 0;
  if (timed_out) {
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
    }
    throw OutputError(what + ": gnuplot did not finish within " + std::to_string(timeout_s) +
                      " s and was killed" + (output.empty() ? std::string() : " (it said: " + fold(output) + ")"));
  }
  // gnuplot closed its output; give it the rest of the time to exit.
  for (;;) {
    const pid_t w = ::waitpid(pid, &wstatus, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
      }
      throw OutputError(what + ": gnuplot did not exit within " + std::to_string(timeout_s) +
                        " s and was killed");
    }
    ::usleep(2000);
  }
  const std::string said = output.empty() ? std::string() : ": " + fold(output);
  if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) return;
  if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 127)
    throw OutputError(what + ": cannot run " + exe + " (exit status 127)" + said);
  if (WIFEXITED(wstatus))
    throw OutputError(what + ": gnuplot failed (exit status " + std::to_string(WEXITSTATUS(wstatus)) + ")" + said);
  throw OutputError(what + ": gnuplot was killed by signal " + std::to_string(WTERMSIG(wstatus)) + said);
}

// A point gnuplot can draw on the figure's axes (log axes need positive values).
bool drawable(const Figure& f, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  if (f.logscale_x && !(x > 0.0)) return false;
  if (f.logscale_y && !(y > 0.0)) return false;
  return true;
}

// Series s of figure f as datablock $dK, decimated to at most max_points (the
// last point always kept). On linear axes a non-finite sample is written as
// NaN (a gap in the line); on a log axis a point it cannot show is left out.
void data_block(std::ostringstream& os, const Figure& f, const Series& s, std::size_t k, std::size_t max_points) {
  os << "$d" << k << " << EOD\n";
  const bool log_axes = f.logscale_x || f.logscale_y;
  std::vector<std::size_t> keep;
  const std::size_t all = std::min(s.x.size(), s.y.size());
  keep.reserve(all);
  for (std::size_t i = 0; i < all; ++i)
    if (!log_axes || drawable(f, s.x[i], s.y[i])) keep.push_back(i);
  const std::size_t n = keep.size();
  const std::size_t stride = max_points > 0 && n > max_points ? (n + max_points - 1) / max_points : 1;
  char line[96];
  const auto put = [&](std::size_t i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) std::snprintf(line, sizeof line, "%.9g %.9g\n", s.x[i], s.y[i]);
    else std::snprintf(line, sizeof line, "NaN NaN\n");
    os << line;
  };
  for (std::size_t i = 0; i < n; i += stride) put(keep[i]);
  if (n > 0 && (n - 1) % stride != 0) put(keep[n - 1]);
  if (n == 0) os << "NaN NaN\n";  // an empty block would make gnuplot stop
  os << "EOD\n";
}

// A text of a figure, quoted, typeset by gnuplot's enhanced mode only where
// it asks for it with a subscript or superscript group ("θ_{d}"); every other
// text is literal (a controller named "a_b" keeps its underscore).
std::string text(const std::string& s) {
  const bool markup = s.find("_{") != std::string::npos || s.find("^{") != std::string::npos;
  return quote(s) + (markup ? " enhanced" : " noenhanced");
}

// The x range shared by stacked panels: the finite data (positive on a log
// axis) of every panel, so that the panels' axes match and stop at the data.
bool shared_x_range(const std::vector<Figure>& panels, double& lo, double& hi) {
  bool any = false;
  for (const Figure& f : panels)
    for (const Series& s : f.series)
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!drawable(f, s.x[i], s.y[i])) continue;
        lo = any ? std::min(lo, s.x[i]) : s.x[i];
        hi = any ? std::max(hi, s.x[i]) : s.x[i];
        any = true;
      }
  return any && hi > lo;
}

// The settings and plot command of one panel whose first series is datablock `first`.
std::string panel_script(const Figure& fig, std::size_t first) {
  std::string c = "set title " + text(fig.title) + "\nset xlabel " + text(fig.xlabel) + "\nset ylabel " +
                  text(fig.ylabel) + "\n" + (fig.logscale_y ? "set logscale y\n" : "unset logscale y\n") +
                  (fig.logscale_x ? "set logscale x\n" : "unset logscale x\n");
  if (fig.series.empty())  // gnuplot has no empty plot command: a frame with the note
    return c + "set label 1 " + quote(fig.empty_note) +
           " at graph 0.5,0.5 center noenhanced\nset xrange [0:1]\nset yrange [0:1]\nplot NaN notitle\nunset label 1\n"
           "set autoscale\n";
  c += "plot ";
  for (std::size_t k = 0; k < fig.series.size(); ++k) {
    if (k) c += ", ";
    c += "$d" + std::to_string(first + k) + " using 1:2 with " +
         (fig.series[k].style.empty() ? std::string("lines lw 2") : fig.series[k].style) + " title " +
         text(fig.series[k].title);
  }
  return c + "\n";
}

}  // namespace

std::string figure_stack_script(const std::vector<Figure>& panels, const std::string& title,
                                const std::string& stem_name, std::size_t max_points) {
  std::ostringstream gp;
  gp << "set encoding utf8\n";
  std::size_t k = 0;
  for (const Figure& f : panels)
    for (const Series& s : f.series) data_block(gp, f, s, k++, max_points);
  const bool stacked = panels.size() > 1;
  double x_lo = 0, x_hi = 0;
  const bool shared_x = stacked && shared_x_range(panels, x_lo, x_hi);
  const auto plots = [&] {
    std::string c;
    if (stacked) {
      c += "set multiplot layout " + std::to_string(panels.size()) + ",1 title " + text(title) + "\n";
      // every panel's plot area at the same place, whatever its tick labels and
      // key take, and one x range cut to the data: the panels' x axes align
      c += "set lmargin at screen 0.09\nset rmargin at screen 0.76\n";
      if (shared_x) {
        char range[96];
        std::snprintf(range, sizeof range, "set xrange [%.9g:%.9g]\n", x_lo, x_hi);
        c += range;
      }
    } else if (!panels.empty() && panels.front().logscale_x) {
      c += "set autoscale xfix\n";  // a log axis stops at the data, not at the next decade
    }
    std::size_t first = 0;
    for (const Figure& f : panels) {
      c += panel_script(f, first);
      first += f.series.size();
    }
    if (stacked) c += "unset multiplot\nunset lmargin\nunset rmargin\nset autoscale x\n";
    return c;
  };
  const int height = stacked ? 420 * static_cast<int>(panels.size()) : 620;
  gp << "set grid\nset key outside right top box\nset format y '%g'\n"
     << "set terminal pngcairo size 1100," << height << " enhanced font 'DejaVu Sans,11'\n"
     << "set output " << quote(stem_name + ".png") << "\n"
     << plots() << "unset output\n"
     << "set terminal svg size 1100," << height << " dynamic enhanced font 'DejaVu Sans,11'\n"
     << "set output " << quote(stem_name + ".svg") << "\n"
     << plots() << "unset output\n";
  return gp.str();
}

std::string figure_script(const Figure& fig, const std::string& stem_name, std::size_t max_points) {
  return figure_stack_script({fig}, fig.title, stem_name, max_points);
}

void add_figure_stack(const std::vector<Figure>& panels, const std::string& title, io::OutputTransaction& out,
                      const std::string& rel_stem, std::size_t max_points) {
  const std::string png = out.staging_path(rel_stem + ".png");
  (void)out.staging_path(rel_stem + ".svg");
  const fs::path staged(png);
  run_gnuplot(figure_stack_script(panels, title, staged.stem().string(), max_points), staged.parent_path().string(),
              out.shown(rel_stem + ".png"));
}

void add_figure(const Figure& fig, io::OutputTransaction& out, const std::string& rel_stem, std::size_t max_points) {
  const std::string png = out.staging_path(rel_stem + ".png");
  (void)out.staging_path(rel_stem + ".svg");
  const fs::path staged(png);
  run_gnuplot(figure_script(fig, staged.stem().string(), max_points), staged.parent_path().string(),
              out.shown(rel_stem + ".png"));
}

void write_figure(const Figure& fig, const std::string& stem, std::size_t max_points) {
  const fs::path p(stem);
  io::OutputTransaction tx(p.has_parent_path() ? p.parent_path().string() : std::string("."));
  add_figure(fig, tx, p.filename().string(), max_points);
  tx.commit();
}

}  // namespace eostab
