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
  std::vector<double> s;
  std::vector<double> d;      ///< true lumped disturbance D of eq. (2) w.r.t. the nominal model [rad/s^2]
  std::vector<double> d_hat;  ///< observer estimate D̂ [rad/s^2]
  std::vector<double> gamma;

  void reserve(std::size_t n);
  [[nodiscard]] std::size_t size() const noexcept { return t_s.size(); }
  [[nodiscard]] bool empty() const noexcept { return t_s.empty(); }
};

/// The CSV header written by `eostab run` (one column per Trace member).
inline constexpr const char* kTraceCsvHeader = "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma";

/// CSV text of a trace with the header above, full double precision (%.17g).
[[nodiscard]] std::string trace_to_csv(const Trace& trace);
/// Appends the CSV rows [begin, end) of a trace (no header) to `out`: for
/// writers that stream a long trace in pieces (eostab::write_trace_csv).
void append_trace_csv_rows(const Trace& trace, std::size_t begin, std::size_t end, std::string& out);
/// Every `stride`-th sample and the last one, with stride = ceil(n / max_points)
/// (the decimation of the figures), for keeping a plot's worth of a long trace.
[[nodiscard]] Trace decimate(const Trace& trace, std::size_t max_points);
/// Parse a trace CSV (same header, finite values, increasing t_s, >= 2 rows);
/// throws eostab::ScenarioError naming the file, line and column.
[[nodiscard]] Trace trace_from_csv(const std::string& text, const std::string& source_name);

}  // namespace eostab
