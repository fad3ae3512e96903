#include "eostab/sim/trace.hpp"

#include <array>
#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "eostab/sim/scenario.hpp"

namespace eostab {

void Trace::reserve(std::size_t n) {
  for (auto* v : {&t_s, &theta_rad, &theta_ref_rad, &error_rad, &omega_rad_s, &u_V, &s, &d, &d_hat, &gamma})
    v->reserve(n);
}

void append_trace_csv_rows(const Trace& tr, std::size_t begin, std::size_t end, std::string& out) {
  const std::array<const std::vector<double>*, 10> cols{
      &tr.t_s, &tr.theta_rad, &tr.theta_ref_rad, &tr.error_rad, &tr.omega_rad_s, &tr.u_V,
      &tr.s,   &tr.d,         &tr.d_hat,         &tr.gamma};
  char buf[40];
  for (std::size_t i = begin; i < end && i < tr.size(); ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) out += ',';
      // Shortest text that reads back to the same double (bit-exact round trip).
      const auto res = std::to_chars(buf, buf + sizeof buf, (*cols[c])[i]);
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
}

std::string trace_to_csv(const Trace& tr) {
  std::string out;
  out.reserve(tr.size() * 160 + 80);
  out += kTraceCsvHeader;
  out += '\n';
  append_trace_csv_rows(tr, 0, tr.size(), out);
  return out;
}

Trace decimate(const Trace& tr, std::size_t max_points) {
  const std::size_t n = tr.size();
  if (max_points == 0 || n <= max_points) return tr;
  const std::size_t stride = (n + max_points - 1) / max_points;
  Trace out;
  out.reserve(n / stride + 2);
  const auto take = [&](std::size_t i) {
    out.t_s.push_back(tr.t_s[i]);
    out.theta_rad.push_back(tr.theta_rad[i]);
    out.theta_ref_rad.push_back(tr.theta_ref_rad[i]);
    out.error_rad.push_back(tr.error_rad[i]);
    out.omega_rad_s.push_back(tr.omega_rad_s[i]);
    out.u_V.push_back(tr.u_V[i]);
    out.s.push_back(tr.s[i]);
    out.d.push_back(tr.d[i]);
    out.d_hat.push_back(tr.d_hat[i]);
    out.gamma.push_back(tr.gamma[i]);
  };
  for (std::size_t i = 0; i < n; i += stride) take(i);
  if ((n - 1) % stride != 0) take(n - 1);
  return out;
}

Trace trace_from_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  Trace tr;
  int lineno = 0;
  if (!std::getline(in, line))
    throw ScenarioError(source, 1, 1, "", std::string("empty file, expected the header ") + kTraceCsvHeader);
  ++lineno;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kTraceCsvHeader)
    throw ScenarioError(source, 1, 1, "", "the header must be " + std::string(kTraceCsvHeader));
  std::array<std::vector<double>*, 10> cols{
      &tr.t_s, &tr.theta_rad, &tr.theta_ref_rad, &tr.error_rad, &tr.omega_rad_s, &tr.u_V,
      &tr.s,   &tr.d,         &tr.d_hat,         &tr.gamma};
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t c = 0; c < cols.size(); ++c) {
      double v = 0;
      const auto res = std::from_chars(p, end, v);
      if (res.ec != std::errc{})
        throw ScenarioError(source, lineno, static_cast<int>(p - line.data()) + 1, "",
                            "column " + std::to_string(c + 1) + " is not a number");
      cols[c]->push_back(v);
      p = res.ptr;
      if (c + 1 < cols.size()) {
        if (p == end || *p != ',')
          throw ScenarioError(source, lineno, static_cast<int>(p - line.data()) + 1, "",
                              "expected 10 comma-separated columns");
        ++p;
      }
    }
    if (p != end)
      throw ScenarioError(source, lineno, static_cast<int>(p - line.data()) + 1, "",
                          "trailing characters after the 10th column");
    const std::size_t n = tr.t_s.size();
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double v = (*cols[c])[n - 1];
      if (!(v == v) || v - v != 0.0)
        throw ScenarioError(source, lineno, 1, "", "column " + std::to_string(c + 1) + " is not finite");
    }
    if (n > 1 && !(tr.t_s[n - 1] > tr.t_s[n - 2]))
      throw ScenarioError(source, lineno, 1, "", "t_s must increase from row to row");
  }
  if (tr.size() < 2) throw ScenarioError(source, lineno, 1, "", "expected at least two samples");
  return tr;
}

}  // namespace eostab
