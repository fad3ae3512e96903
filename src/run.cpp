#include "eostab/analysis/run.hpp"

#include <algorithm>
#include <atomic>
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

MetricsOptions metrics_options(const Scenario& sc) noexcept {
  MetricsOptions o;
  o.step_response = sc.reference.kind == ReferenceKind::kStep;
  o.settling_band = sc.metrics.settling_band;
  o.convergence_threshold_rad = sc.metrics.convergence_threshold_rad;
  o.transient_s = sc.metrics.transient_s;
  return o;
}

ScenarioRun run_scenario(const Scenario& sc, unsigned jobs) {
  ScenarioRun out;
  out.scenario = sc;
  out.runs.resize(sc.controllers.size());
  const MetricsOptions mo = metrics_options(sc);
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i = next++; i < sc.controllers.size(); i = next++) {
      out.runs[i].result = simulate(sc, sc.controllers[i]);
      out.runs[i].metrics = compute_metrics(out.runs[i].result.trace, mo);
    }
  };
  unsigned n = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  n = std::min<unsigned>(n, static_cast<unsigned>(sc.controllers.size()));
  if (n <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  return out;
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
        r.metrics = compute_metrics(r.result.trace, options[i]);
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
