// eostab: run every controller of a scenario and compute its metrics.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "eostab/analysis/metrics.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab {

struct ControllerRun {
  SimResult result;
  Metrics metrics;
  std::size_t samples{0};  ///< logged samples (kept when the trace itself was released)
};

struct ScenarioRun {
  Scenario scenario;
  std::vector<ControllerRun> runs;  ///< in the scenario's controller order
  [[nodiscard]] bool any_diverged() const noexcept;  ///< any failed run (diverged or non-finite)
  [[nodiscard]] bool any_non_finite() const noexcept;
};

/// The metric options a scenario asks for (step metrics when the reference is a step).
[[nodiscard]] MetricsOptions metrics_options(const Scenario& sc) noexcept;

/// How run_scenario runs.
struct ScenarioRunOptions {
  unsigned jobs{0};  ///< threads, 0 = hardware threads; the result does not depend on it
  /// Called once per controller as soon as its trace and metrics are complete,
  /// from the worker thread that ran it (calls are serialized): e.g. to stream
  /// the trace to a file. May be empty. An exception stops the run and is
  /// rethrown by run_scenario.
  std::function<void(ControllerRun&)> on_done;
  /// false: each trace is released after on_done, so that at most one trace
  /// per thread is in memory (metrics, result and `samples` are kept).
  bool keep_traces{true};
};

/// Simulate all controllers, on up to `jobs` threads (0 = hardware threads).
/// The result does not depend on `jobs`. An exception in a worker thread
/// (std::bad_alloc, an error of on_done) is rethrown here after every thread
/// stopped.
[[nodiscard]] ScenarioRun run_scenario(const Scenario& sc, unsigned jobs = 0);
[[nodiscard]] ScenarioRun run_scenario(const Scenario& sc, const ScenarioRunOptions& options);

/// The metrics of a simulated run: compute_metrics(result.trace) with the
/// control-rate command metrics of result.command (NaN when the trace's are).
[[nodiscard]] Metrics compute_metrics(const SimResult& result, const MetricsOptions& options);

/// Threads run_scenario uses for `controllers` controllers.
[[nodiscard]] unsigned run_threads(unsigned jobs, std::size_t controllers) noexcept;
/// `worker` on `n` threads (inline when n <= 1), joined; a thread that cannot
/// start sets `next` to `count` (the running workers take no more work) and
/// its exception is rethrown after the join. The workers' own errors are theirs.
void run_on_threads(unsigned n, const std::function<void()>& worker, std::atomic<std::size_t>& next,
                    std::size_t count);

/// Samples the simulator allocates for one controller's trace.
[[nodiscard]] std::uint64_t trace_samples(const Scenario& sc) noexcept;

/// What running `sc` needs: `held_traces` traces in memory at once; on disk
/// (with `csv`) one trace CSV per controller, metrics.json and `figure_files`
/// figure files.
[[nodiscard]] io::Estimate estimate_run(const Scenario& sc, std::size_t held_traces, bool csv,
                                        std::size_t figure_files);

/// run_scenarios stopped because keep_going returned false.
class RunCancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Polled on the calling thread while the workers simulate; false stops the run.
using KeepGoing = std::function<bool()>;

/// Every controller of every scenario as one pool of (scenario, controller)
/// simulations on up to `jobs` threads (0 = hardware threads). Each result is
/// run_scenario(scenarios[i]).runs[j] bit for bit, whatever `jobs` is.
/// With `keep_going`, the workers run on their own threads and the calling
/// thread calls keep_going() about every `poll_ms` milliseconds; when it
/// returns false (or throws), no further simulation starts, the running ones
/// finish, and RunCancelled (or its exception) is thrown. A single simulation
/// is never interrupted: cancellation is honoured between simulations.
[[nodiscard]] std::vector<ScenarioRun> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs = 0,
                                                     const KeepGoing& keep_going = {}, unsigned poll_ms = 100);

}  // namespace eostab
