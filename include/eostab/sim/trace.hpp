// eostab: a recorded run, column by column. Metrics read only this, so they
// also work on data recorded from a real gimbal (see eostab::read_trace_csv).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace eostab {

struct Trace {
  std::vector<double> t_s;
  std::vector<double> theta_rad;
  std::vector<double> theta_ref_rad;
  std::vector<double> error_rad;  ///< e = θ - θ_ref
  std::vector<double> omega_rad_s;
  std::vector<double> u_V;
  std::vector<double> s;      ///< sliding variable [rad] (eq. 7; the `smc` law's c e + ė is in rad/s)
  std::vector<double> d;      ///< true lumped disturbance D of eq. (2) w.r.t. the nominal model [rad/s^2]
  std::vector<double> d_hat;  ///< observer estimate D̂ [rad/s^2]
  std::vector<double> gamma;  ///< time-varying switching gain γ of eq. (9) [rad/s^2]

  void reserve(std::size_t n);
  [[nodiscard]] std::size_t size() const noexcept { return t_s.size(); }
  [[nodiscard]] bool empty() const noexcept { return t_s.empty(); }
};

/// The CSV header written by `eostab run` (one column per Trace member, the
/// unit in every name). Format "eostab.trace" version 3: the header is the
/// first line and the provenance is in NAME.provenance.json beside it;
/// version 2 had the provenance as '#' lines before the header, version 1 had
/// s,d,d_hat,gamma without units; both are still read.
inline constexpr const char* kTraceCsvHeader =
    "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s_rad,d_rad_s2,d_hat_rad_s2,gamma_rad_s2";
inline constexpr const char* kTraceFormat = "eostab.trace";
inline constexpr int kTraceFormatVersion = 3;

/// CSV text of a trace: `comments` (lines to put first; empty for the files
/// eostab writes, which start with their header), the header above, then the
/// rows in the shortest text that reads back to the same double.
[[nodiscard]] std::string trace_to_csv(const Trace& trace, const std::string& comments = {});
/// Appends the CSV rows [begin, end) of a trace (no header) to `out`: for
/// writers that stream a long trace in pieces (eostab::add_trace_csv).
void append_trace_csv_rows(const Trace& trace, std::size_t begin, std::size_t end, std::string& out);
/// Every `stride`-th sample and the last one, with stride = ceil(n / max_points)
/// (the decimation of the figures), for keeping a plot's worth of a long trace.
[[nodiscard]] Trace decimate(const Trace& trace, std::size_t max_points);
/// Parse a trace CSV (leading '#' lines skipped; the header above or version
/// 1's; finite values, increasing t_s, >= 2 rows; the error column equal to
/// θ - θ_ref, see eostab/sim/trace_log.hpp); throws eostab::ScenarioError
/// naming the file, line and column.
[[nodiscard]] Trace trace_from_csv(const std::string& text, const std::string& source_name);

}  // namespace eostab
