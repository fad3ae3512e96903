#include "eostab/analysis/run.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

namespace eostab {

bool ScenarioRun::any_diverged() const noexcept {
  return std::any_of(runs.begin(), runs.end(), [](const ControllerRun& r) { return r.result.diverged; });
}

bool ScenarioRun::any_non_finite() const noexcept {
  return std::any_of(runs.begin(), runs.end(),
                     [](const ControllerRun& r) { return r.result.status == RunStatus::kNonFinite; });
}

MetricsOptions metrics_options(const Scenario& sc) noexcept {
  MetricsOptions o;
  o.step_response = sc.reference.kind == ReferenceKind::kStep;
  o.settling_band = sc.metrics.settling_band;
  o.convergence_threshold_rad = sc.metrics.convergence_threshold_rad;
  o.transient_s = sc.metrics.transient_s;
  o.los_window_s = sc.metrics.los_window_s;
  return o;
}

Metrics compute_metrics(const SimResult& result, const MetricsOptions& options) {
  Metrics m = compute_metrics(result.trace, options);
  if (result.command.ticks > 0) {
    const bool undefined = std::isnan(m.iae);  // non-finite or no samples: every metric undefined
    const double nan = std::nan("");
    m.u_tv_V_per_s = undefined ? nan : result.command.u_tv_V_per_s;
    m.u_sign_changes_per_s = undefined ? nan : result.command.u_sign_changes_per_s;
    m.u_hf_rms_V = undefined ? nan : result.command.u_hf_rms_V;
  }
  return m;
}

void run_on_threads(unsigned n, const std::function<void()>& worker, std::atomic<std::size_t>& next,
                    std::size_t count) {
  if (n <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(n);
  try {
    for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
  } catch (...) {
    next = count;  // the started workers stop taking work
    for (auto& th : pool) th.join();
    throw;
  }
  for (auto& th : pool) th.join();
}

unsigned run_threads(unsigned jobs, std::size_t controllers) noexcept {
  const unsigned n = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  return static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(n, controllers)));
}

ScenarioRun run_scenario(const Scenario& sc, unsigned jobs) {
  ScenarioRunOptions o;
  o.jobs = jobs;
  return run_scenario(sc, o);
}

ScenarioRun run_scenario(const Scenario& sc, const ScenarioRunOptions& options) {
  ScenarioRun out;
  out.scenario = sc;
  out.runs.resize(sc.controllers.size());
  const MetricsOptions mo = metrics_options(sc);
  std::atomic<std::size_t> next{0};
  std::mutex mu;  // serializes on_done and guards `error`
  std::exception_ptr error;
  const std::size_t count = sc.controllers.size();
  const auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        ControllerRun& r = out.runs[i];
        r.result = simulate(sc, sc.controllers[i]);
        r.metrics = compute_metrics(r.result, mo);
        r.samples = r.result.trace.size();
        const std::lock_guard<std::mutex> lk(mu);
        if (error) return;
        if (options.on_done) options.on_done(r);
        if (!options.keep_traces) r.result.trace = Trace{};
      } catch (...) {
        // std::bad_alloc in a thread would otherwise be std::terminate().
        const std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        next = count;
        return;
      }
    }
  };
  run_on_threads(run_threads(options.jobs, count), worker, next, count);
  if (error) std::rethrow_exception(error);
  return out;
}

std::uint64_t trace_samples(const Scenario& sc) noexcept {
  const std::int64_t n = step_count(sc);
  const auto r = static_cast<std::int64_t>(std::llround(sc.simulation.log_period_s / sc.simulation.dt_s));
  return static_cast<std::uint64_t>(std::max<std::int64_t>(n, 0) / std::max<std::int64_t>(r, 1) + 2);
}

io::Estimate estimate_run(const Scenario& sc, std::size_t held_traces, bool csv, std::size_t figure_files) {
  io::Estimate e;
  const std::uint64_t samples = trace_samples(sc);
  const std::uint64_t per_trace = io::sat_mul(samples, io::kTraceSampleBytes);
  e.memory_bytes = io::sat_mul(per_trace, held_traces);
  e.memory_what = "trace memory for " + std::to_string(held_traces) +
                  (held_traces == 1 ? " controller" : " controllers") + " at once, " + io::count_text(samples) +
                  " samples x 10 columns x 8 bytes each";
  e.memory_remedy = "raise simulation.log_period_s, shorten duration_s or lower --jobs";
  const std::uint64_t steps = static_cast<std::uint64_t>(std::max<std::int64_t>(step_count(sc), 1));
  e.steps = io::sat_mul(steps, sc.controllers.size());
  e.steps_what = std::to_string(sc.controllers.size()) + (sc.controllers.size() == 1 ? " controller" : " controllers") +
                 " x " + io::count_text(steps) + " steps";
  e.steps_remedy = "raise simulation.dt_s or shorten duration_s";
  if (csv) {
    const std::uint64_t per_csv = io::sat_add(io::sat_mul(samples, io::kTraceCsvRowBytes), 128);
    e.disk_bytes = io::sat_mul(per_csv, sc.controllers.size());
    e.disk_bytes = io::sat_add(e.disk_bytes, io::sat_add(64 * io::kKiB, io::sat_mul(figure_files, io::kFigureFileBytes)));
    e.disk_what = std::to_string(sc.controllers.size()) + " trace CSVs of " + io::count_text(samples) +
                  " rows (up to " + std::to_string(io::kTraceCsvRowBytes) + " bytes each), metrics.json" +
                  (figure_files > 0 ? " and " + std::to_string(figure_files) + " figure files" : "");
    e.disk_remedy = "raise simulation.log_period_s or shorten duration_s";
  }
  return e;
}

std::vector<ScenarioRun> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs,
                                       const KeepGoing& keep_going, unsigned poll_ms) {
  std::vector<ScenarioRun> out(scenarios.size());
  std::vector<MetricsOptions> options;
  std::vector<std::pair<std::size_t, std::size_t>> tasks;  // (scenario, controller)
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    out[i].scenario = scenarios[i];
    out[i].runs.resize(scenarios[i].controllers.size());
    options.push_back(metrics_options(scenarios[i]));
    for (std::size_t j = 0; j < scenarios[i].controllers.size(); ++j) tasks.emplace_back(i, j);
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::condition_variable done_cv;
  unsigned finished = 0;
  std::exception_ptr error;
  bool cancelled = false;
  // The same two calls as run_scenario, so each result is bit-identical to it.
  const auto worker = [&] {
    try {
      for (std::size_t k = next++; k < tasks.size() && !stop.load(); k = next++) {
        const auto [i, j] = tasks[k];
        ControllerRun& r = out[i].runs[j];
        r.result = simulate(scenarios[i], scenarios[i].controllers[j]);
        r.metrics = compute_metrics(r.result, options[i]);
        r.samples = r.result.trace.size();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lk(mu);
      if (!error) error = std::current_exception();
      stop = true;
    }
    const std::lock_guard<std::mutex> lk(mu);
    ++finished;
    done_cv.notify_all();
  };
  unsigned n = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  n = static_cast<unsigned>(std::min<std::size_t>(n, tasks.size()));
  if (!keep_going && n <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
    if (keep_going) {
      std::unique_lock<std::mutex> lk(mu);
      while (!done_cv.wait_for(lk, std::chrono::milliseconds(poll_ms), [&] { return finished == n; })) {
        if (stop) continue;  // stopping: only wait for the running simulations
        lk.unlock();
        bool go = true;
        std::exception_ptr poll_error;
        try {
          go = keep_going();
        } catch (...) {
          poll_error = std::current_exception();
        }
        lk.lock();
        if (poll_error && !error) error = poll_error;
        if (poll_error || !go) {
          cancelled = cancelled || !go;
          stop = true;
        }
      }
    }
    for (std::thread& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
  if (cancelled) throw RunCancelled("run cancelled before all simulations finished");
  return out;
}

}  // namespace eostab
