#include "eostab/io/output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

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

void make_output_dir(const std::string& dir) {
  check_output_dir(dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir + ": cannot create the output directory: " + ec.message());
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw OutputError(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot rename the temporary file (" + why + ")");
  }
}

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

/// The metric keys, then "samples" (the keys of every metrics JSON object).
nlohmann::json metric_fields(const Metrics& m, std::size_t samples) {
  nlohmann::json j;
  j["rise_time_s"] = opt(m.rise_time_s);
  j["settling_time_s"] = opt(m.settling_time_s);
  j["overshoot_pct"] = opt(m.overshoot_pct);
  j["peak_rad"] = opt(m.peak_rad);
  j["peak_time_s"] = opt(m.peak_time_s);
  j["convergence_time_s"] = opt(m.convergence_time_s);
  j["iae_rad_s"] = m.iae;
  j["ise_rad2_s"] = m.ise;
  j["itae_rad_s2"] = m.itae;
  j["rms_error_rad"] = m.rms_error_rad;
  j["max_abs_error_rad"] = m.max_abs_error_rad;
  j["max_observer_error_rad_s2"] = m.max_observer_error;
  j["chattering_V_per_s"] = m.chattering_V_per_s;
  j["control_rms_V"] = m.control_rms_V;
  j["max_abs_u_V"] = m.max_abs_u_V;
  j["samples"] = samples;
  return j;
}
}  // namespace

nlohmann::json metrics_json(const ControllerRun& run) {
  nlohmann::json j = metric_fields(run.metrics, run.result.trace.size());
  j["diverged"] = run.result.diverged;
  j["diverged_time_s"] = run.result.diverged ? nlohmann::json(run.result.diverged_time_s) : nlohmann::json(nullptr);
  j["message"] = run.result.message;
  return j;
}

nlohmann::json trace_metrics_json(const Trace& trace, const Metrics& metrics) {
  return metric_fields(metrics, trace.size());
}

nlohmann::json scenario_json(const ScenarioRun& run) {
  nlohmann::json j;
  j["scenario"] = run.scenario.name;
  j["source"] = run.scenario.source;
  j["duration_s"] = run.scenario.duration_s;
  nlohmann::json c = nlohmann::json::object();
  for (const ControllerRun& r : run.runs) c[r.result.controller] = metrics_json(r);
  j["controllers"] = c;
  return j;
}

void write_run_outputs(const ScenarioRun& run, const std::string& dir) {
  make_output_dir(dir);
  for (const ControllerRun& r : run.runs)
    write_file_atomic((fs::path(dir) / (r.result.controller + ".csv")).string(), trace_to_csv(r.result.trace));
  write_file_atomic((fs::path(dir) / "metrics.json").string(), scenario_json(run).dump(2) + "\n");
}

}  // namespace eostab
