// eostab metrics TRACE.csv... : the metrics of recorded traces (a simulated
// run's CSV, or data logged from a real gimbal in the same columns), so that
// bench data and simulation are measured by the same code.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common.hpp"
#include "eostab/analysis/metrics.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct MetricsCmdOptions {
  std::vector<std::string> traces;
  std::string step{"auto"};
  double settling_band{0.02};
  double threshold_rad{1e-3};
  double transient_s{5.0};
  std::string format{"table"};
};


std::string opt_text(const std::optional<double>& v) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v);
  return buf;
}

int metrics_command(const MetricsCmdOptions& o) {
  if (!(o.settling_band > 0.0 && o.settling_band < 1.0))
    throw ScenarioError("--settling-band", 0, 0, "",
                        "expected a fraction in (0, 1) (got " + std::to_string(o.settling_band) + ")");
  if (!(o.threshold_rad > 0.0) || !std::isfinite(o.threshold_rad))
    throw ScenarioError("--threshold", 0, 0, "", "expected > 0 [rad] (got " + std::to_string(o.threshold_rad) + ")");
  if (!(o.transient_s >= 0.0) || !std::isfinite(o.transient_s))
    throw ScenarioError("--transient", 0, 0, "", "expected >= 0 [s] (got " + std::to_string(o.transient_s) + ")");
  // Read and validate every file before printing anything.
  std::vector<Trace> traces;
  for (const std::string& f : o.traces) traces.push_back(trace_from_csv(io::read_input(f, io::kTraceCsv), f));
  nlohmann::json all = nlohmann::json::object();
  std::string table =
      "trace                          rise [s]  settling [s]  overshoot [%]  convergence [s]  IAE [rad*s]  RMS e [rad] "
      " max |e| [rad]  max |D-D^|  logged u TV [V/s]\n";
  for (std::size_t i = 0; i < traces.size(); ++i) {
    MetricsOptions mo;
    mo.step_response = o.step == "on" || (o.step == "auto" && is_single_step(traces[i]));
    mo.settling_band = o.settling_band;
    mo.convergence_threshold_rad = o.threshold_rad;
    mo.transient_s = o.transient_s;
    ControllerRun run;
    run.result.controller = o.traces[i];
    run.result.trace = traces[i];
    run.metrics = compute_metrics(traces[i], mo);
    all[o.traces[i]] = trace_metrics_json(run.result.trace, run.metrics);
    const Metrics& m = run.metrics;
    char line[400];
    std::snprintf(
        line, sizeof line, "%-30s %8s  %12s  %13s  %15s  %11.4g  %11.3e  %13.3e  %10.3e  %17.4g\n",
        o.traces[i].size() > 30 ? ("..." + o.traces[i].substr(o.traces[i].size() - 27)).c_str() : o.traces[i].c_str(),
        opt_text(m.rise_time_s).c_str(), opt_text(m.settling_time_s).c_str(), opt_text(m.overshoot_pct).c_str(),
        opt_text(m.convergence_time_s).c_str(), m.iae, m.rms_error_rad, m.max_abs_error_rad, m.max_observer_error,
        m.logged_u_tv_V_per_s);
    table += line;
  }
  // Checked: `eostab metrics ... --format json > full-disk/m.json` fails.
  if (o.format == "json") io::write_stdout(all.dump(2) + "\n");
  else io::write_stdout(table);
  return kExitOk;
}

}  // namespace

static Command add_metrics_command(CLI::App& root) {
  auto o = std::make_shared<MetricsCmdOptions>();
  CLI::App* app = root.add_subcommand(
      "metrics", "metrics of recorded traces (CSV with the columns `eostab run` writes), e.g. from a real gimbal");
  app->add_option("TRACE", o->traces,
                  "trace CSV files: t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma")
      ->required()
      ->type_name("CSV...");
  app->add_option("--step", o->step, "step-response metrics: auto (when the reference is a single step), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  app->add_option("--settling-band", o->settling_band, "settling band as a fraction of the step size")
      ->capture_default_str();
  app->add_option("--threshold", o->threshold_rad, "|e| threshold of the convergence time [rad]")
      ->capture_default_str();
  app->add_option("--transient", o->transient_s, "window excluded from the steady-state metrics [s]")
      ->capture_default_str();
  app->add_option("--format", o->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  app->footer(
      "Columns you do not have (s, d, d_hat, gamma) may be written as 0.\n"
      "Example:\n"
      "  eostab run scenarios/step.toml --out out/step && eostab metrics out/step/i-nftsmc.csv --format json\n"
      "Exit status: 0 ok, 2 bad input (file, line and column named).");
  return {app, [o] { return metrics_command(*o); }};
}

const CommandRegistration kRegistration{80, add_metrics_command};

}  // namespace eostab::cli
