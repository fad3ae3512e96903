#include "eostab/io/output.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "eostab/io/provenance.hpp"

namespace eostab {

namespace fs = std::filesystem;

void check_output_dir(const std::string& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st)) throw OutputError(dir + ": output path exists and is not a directory");
  // Walk up to the first existing ancestor: it must be a directory.
  fs::path p = fs::absolute(fs::path(dir), ec);
  while (!p.empty() && !fs::exists(p, ec)) {
    const fs::path parent = p.parent_path();
    if (parent == p) break;
    p = parent;
  }
  if (!p.empty() && fs::exists(p, ec) && !fs::is_directory(p, ec))
    throw OutputError(dir + ": " + p.string() + " is not a directory");
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    io::OutputFile f(tmp, path);
    f.write(content);
    f.close();
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot rename the temporary file (" + why + ")");
  }
}

namespace {
nlohmann::json opt(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// The metric keys, then "samples" (the keys of every metrics JSON object).
nlohmann::json metric_fields(const Metrics& m, std::size_t samples) {
  nlohmann::json j;
  j["step_time_s"] = opt(m.step_time_s);
  j["initial_value_rad"] = opt(m.initial_value_rad);
  j["final_value_rad"] = opt(m.final_value_rad);
  j["rise_time_s"] = opt(m.rise_time_s);
  j["settling_time_s"] = opt(m.settling_time_s);
  j["settling_min_rad"] = opt(m.settling_min_rad);
  j["settling_max_rad"] = opt(m.settling_max_rad);
  j["overshoot_pct"] = opt(m.overshoot_pct);
  j["undershoot_pct"] = opt(m.undershoot_pct);
  j["peak_rad"] = opt(m.peak_rad);
  j["peak_time_s"] = opt(m.peak_time_s);
  j["steady_state_error_rad"] = opt(m.steady_state_error_rad);
  j["convergence_time_s"] = opt(m.convergence_time_s);
  j["iae_rad_s"] = json_number(m.iae);
  j["ise_rad2_s"] = json_number(m.ise);
  j["itae_rad_s2"] = json_number(m.itae);
  j["rms_error_rad"] = json_number(m.rms_error_rad);
  j["max_abs_error_rad"] = json_number(m.max_abs_error_rad);
  j["max_observer_error_rad_s2"] = json_number(m.max_observer_error);
  j["u_tv_V_per_s"] = opt(m.u_tv_V_per_s);  // from every control tick (null for a recorded trace)
  j["u_sign_changes_per_s"] = opt(m.u_sign_changes_per_s);
  j["u_hf_rms_V"] = opt(m.u_hf_rms_V);
  j["logged_u_tv_V_per_s"] = json_number(m.logged_u_tv_V_per_s);  // on the logged samples: aliased for a fast switching law
  j["control_rms_V"] = json_number(m.control_rms_V);
  j["max_abs_u_V"] = json_number(m.max_abs_u_V);
  if (m.los_rms_urad) {  // only when the scenario asks ([metrics] los_window_s)
    j["los_rms_urad"] = json_number(*m.los_rms_urad);
    j["los_peak_urad"] = json_number(*m.los_peak_urad);
    j["los_mean_urad"] = json_number(*m.los_mean_urad);
  }
  j["samples"] = samples;
  return j;
}

/// The one metrics shape: the metric keys, "samples", and the run's status
/// (a recorded trace, `result` null, reads as a run that ended normally).
nlohmann::json metrics_shape(const Metrics& m, std::size_t samples, const SimResult* result) {
  nlohmann::json j = metric_fields(m, samples);
  const bool diverged = result != nullptr && result->diverged;
  j["diverged"] = diverged;
  j["diverged_time_s"] = diverged ? nlohmann::json(result->diverged_time_s) : nlohmann::json(nullptr);
  j["message"] = result != nullptr ? result->message : std::string();
  j["status"] = run_status_name(result != nullptr ? result->status : RunStatus::kOk);
  j["signal"] =
      result == nullptr || result->signal.empty() ? nlohmann::json(nullptr) : nlohmann::json(result->signal);
  return j;
}
}  // namespace

nlohmann::json metrics_json(const ControllerRun& run) {
  return metrics_shape(run.metrics, run.result.trace.empty() ? run.samples : run.result.trace.size(), &run.result);
}

nlohmann::json trace_metrics_json(const Trace& trace, const Metrics& metrics) {
  return metrics_shape(metrics, trace.size(), nullptr);
}

nlohmann::json scenario_json(const ScenarioRun& run) {
  nlohmann::json j;
  j["provenance"] = provenance(kMetricsFormat, kMetricsFormatVersion, &run.scenario);
  j["scenario"] = run.scenario.name;
  j["source"] = run.scenario.source;
  j["duration_s"] = run.scenario.duration_s;
  nlohmann::json c = nlohmann::json::object();
  for (const ControllerRun& r : run.runs) c[r.result.controller] = metrics_json(r);
  j["controllers"] = c;
  return j;
}

std::string trace_csv_comments(const Scenario* sc) {
  return provenance_csv_comments(provenance(kTraceFormat, kTraceFormatVersion, sc));
}

void write_trace_csv(const Trace& trace, io::OutputFile& file, const Scenario* sc) {
  std::string chunk = trace_csv_comments(sc);
  chunk += kTraceCsvHeader;
  chunk += '\n';
  constexpr std::size_t kRows = 4096;
  for (std::size_t i = 0; i < trace.size(); i += kRows) {
    append_trace_csv_rows(trace, i, i + kRows, chunk);
    file.write(chunk);
    chunk.clear();
  }
  if (!chunk.empty()) file.write(chunk);
}

std::string trace_file_name(const ControllerRun& run) { return run.result.controller + ".csv"; }

void add_controller_outputs(const Scenario& sc, const ControllerRun& r, io::OutputTransaction& out) {
  io::OutputFile& f = out.open_file(trace_file_name(r));
  write_trace_csv(r.result.trace, f, &sc);
  f.close();
  // [simulation] measured_log: NAME.measured.csv (a name cannot hold a dot, so it never meets another's NAME.csv)
  if (sc.simulation.measured_log)
    out.write_file(r.result.controller + ".measured.csv",
                   provenance_csv_comments(provenance(kMeasuredFormat, 1, &sc)) + measured_log_to_csv(r.result.measured));
}

void add_run_outputs(const ScenarioRun& run, io::OutputTransaction& out) {
  for (const ControllerRun& r : run.runs) add_controller_outputs(run.scenario, r, out);
  out.write_file("metrics.json", scenario_json(run).dump(2) + "\n");
}

void write_run_outputs(const ScenarioRun& run, const std::string& dir) {
  io::OutputTransaction tx(dir);
  add_run_outputs(run, tx);
  tx.commit();
}

}  // namespace eostab
