// libFuzzer target for the trace-CSV reader (eostab::trace_from_csv) and the
// metrics of what it accepts (what `eostab metrics FILE.csv` runs).
//
// The property, checked on every input:
//  1. the reader never crashes, hangs or trips ASan/UBSan, and throws nothing
//     but a ScenarioError located in the file (FILE:LINE:COL);
//  2. an accepted trace has at least two rows, ten equal-length columns of
//     finite values and strictly increasing t_s;
//  3. its metrics compute without crashing; when every value is within
//     ±1e150 (no sum or square can overflow) they are all finite, and the
//     step metrics, when defined, are >= 0.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eostab/analysis/metrics.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/trace.hpp"

namespace {

[[noreturn]] void violated(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_trace: accepted trace violates: %s %s\n", what, detail.c_str());
  std::abort();
}

#define REQUIRE(cond, detail)               \
  do {                                      \
    if (!(cond)) violated(#cond, (detail)); \
  } while (0)

bool moderate(const std::vector<double>& v) {
  for (double x : v)
    if (!(std::fabs(x) <= 1e150)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  eostab::Trace t;
  try {
    t = eostab::trace_from_csv(text, "fuzz.csv");
  } catch (const eostab::ScenarioError& e) {
    REQUIRE(e.file() == "fuzz.csv" && e.line() >= 1 && e.column() >= 1, e.what());
    return 0;
  }
  const std::size_t n = t.size();
  REQUIRE(n >= 2, std::to_string(n));
  for (const auto* c : {&t.t_s, &t.theta_rad, &t.theta_ref_rad, &t.error_rad, &t.omega_rad_s, &t.u_V, &t.s, &t.d,
                        &t.d_hat, &t.gamma}) {
    REQUIRE(c->size() == n, "column size");
    for (double v : *c) REQUIRE(std::isfinite(v), "non-finite value accepted");
  }
  for (std::size_t i = 1; i < n; ++i) REQUIRE(t.t_s[i] > t.t_s[i - 1], std::to_string(i));
  for (const bool step : {false, true}) {
    eostab::MetricsOptions o;
    o.step_response = step;
    o.transient_s = 0.5 * (t.t_s.back() - t.t_s.front());
    const eostab::Metrics m = eostab::compute_metrics(t, o);
    REQUIRE(m.non_finite_samples == 0, "finite trace counted non-finite");
    const bool small = moderate(t.t_s) && moderate(t.theta_rad) && moderate(t.theta_ref_rad) &&
                       moderate(t.error_rad) && moderate(t.u_V) && moderate(t.d) && moderate(t.d_hat);
    if (!small) continue;
    for (double v : {m.iae, m.ise, m.itae, m.rms_error_rad, m.max_abs_error_rad, m.max_observer_error,
                     m.logged_u_tv_V_per_s, m.control_rms_V, m.max_abs_u_V})
      REQUIRE(std::isfinite(v) && v >= 0.0, "metric");
    for (const auto& o2 : {m.rise_time_s, m.settling_time_s, m.overshoot_pct, m.convergence_time_s})
      if (o2) REQUIRE(std::isfinite(*o2) && *o2 >= 0.0, "step metric");
  }
  return 0;
}
