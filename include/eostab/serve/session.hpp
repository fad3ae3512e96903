// eostab serve: who may simulate now. Each page is a client (an id it makes up
// at load) with a queue of one: while its simulation runs, its newest request
// waits and an older waiting one is dropped (superseded), so a dragged slider
// simulates only the latest value. Across clients at most `max_running`
// simulations run; a request that would exceed it gets a 503 at once. Each
// client also keeps its last results, so a request that changes only one
// controller's parameters re-simulates only that controller (docs/serve.md).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/serve/api.hpp"

namespace eostab::serve {

/// The last run of one client, with what it was computed from, and (when
/// `capacity` > 0) the look-ahead store: results of single controllers computed
/// ahead (Keep::kAhead), answered on a revisit. Its memory is bounded by a
/// count: at most `capacity` entries besides the last run (a full store lends
/// its least recently used entry's storage to a new look-ahead run).
/// The mutex is held by run_with_reuse() while it reads or writes the members,
/// never while it simulates, so two lanes of one page (an input and a
/// look-ahead) may share it.
struct RunCache {
  std::string base_key;                      ///< scenario text + the overrides outside any controller
  std::vector<std::string> controller_keys;  ///< per controller: its name + its own overrides
  std::vector<std::shared_ptr<const ControllerRun>> runs;
  std::size_t capacity{0};  ///< entries of `recent`; 0 = the last run only (its storage lent to the next)
  struct Entry {
    std::string key;  ///< what the run was computed from (base key and controller key)
    std::shared_ptr<const ControllerRun> run;
  };
  std::list<Entry> recent;  ///< most recently used first
  std::mutex mu;
};

/// What a run keeps: kLast makes it the client's last run (an input; the results
/// it replaces are dropped, or lend their storage); kAhead only adds its new
/// results to the look-ahead store (a precomputed neighbour).
enum class Keep { kLast, kAhead };
/// Metrics: computed from the full trace (kCompute), or not at all (kSkip: a preview).
enum class MetricsMode { kCompute, kSkip };

/// Runs every controller of `sc`, taking from `cache` the results whose keys
/// are unchanged (simulation is deterministic, so a reused result is the one a
/// new run would give, bit for bit) or found in its look-ahead store, and
/// storing the new ones in it. `reused` receives the names of the controllers
/// not simulated again. cache may be null. Results are shared with the cache,
/// not copied.
[[nodiscard]] PageRun run_with_reuse(const Scenario& sc, const ScenarioInput& in, RunCache* cache, unsigned jobs,
                                     std::vector<std::string>* reused = nullptr, Keep keep = Keep::kLast,
                                     MetricsMode metrics = MetricsMode::kCompute);

/// The scenario of a preview (docs/serve.md, "Preview"): integrated, controlled
/// and logged at one period, the coarser of the control and the log period
/// (1 ms for the paper's scenarios, whose law runs at 10 kHz and logs at 1 kHz).
[[nodiscard]] Scenario preview_scenario(const Scenario& sc);

class SimulationGate {
 public:
  enum class Outcome {
    kRun,         ///< go ahead; call leave() afterwards
    kSuperseded,  ///< a newer request of the same client arrived while this one waited (409)
    kStale,       ///< seq is not newer than one this client already sent (409)
    kBusy,        ///< max_running simulations are running, or too many clients (503)
    kOccupied,    ///< a look-ahead while the client's previous look-ahead runs (409)
  };
  struct Decision {
    Outcome outcome{Outcome::kBusy};
    std::uint64_t newest_seq{0};  ///< the client's newest seq when the decision was made
    std::string reason;
  };

  /// Clients idle for longer than `idle_expiry` are forgotten (with their cache).
  SimulationGate(unsigned max_running, std::size_t max_clients,
                 std::chrono::steady_clock::duration idle_expiry = std::chrono::minutes(10));
  SimulationGate(const SimulationGate&) = delete;
  SimulationGate& operator=(const SimulationGate&) = delete;

  /// The lanes of one page, each with its own queue of one and its own seq:
  /// an input's exact run, its preview (so a preview never waits for an exact
  /// run of the same page), and a look-ahead, which never waits: it is refused
  /// (kOccupied) while the page's previous look-ahead runs. A look-ahead runs
  /// only while fewer than max_running simulations do, and an input counts only
  /// the other inputs' simulations against max_running: a look-ahead never makes
  /// an input busy (so at most 2 x max_running simulations run, half of them
  /// look-aheads, one per page).
  enum class Lane { kExact = 0, kPreview = 1, kAhead = 2 };
  static constexpr std::size_t kLanes = 3;
  /// Look-ahead store entries per page (RunCache::capacity) for the exact and the preview lanes
  /// (a preview keeps its last run only: its results are not revisited).
  static constexpr std::size_t kExactStore = 6;
  static constexpr std::size_t kPreviewStore = 0;

  /// Waits while the same client's previous simulation in this lane runs
  /// (anonymous clients, "", never wait), then admits or refuses the request.
  [[nodiscard]] Decision enter(const std::string& client, std::uint64_t seq, Lane lane = Lane::kExact);
  /// Ends an admitted request.
  void leave(const std::string& client, Lane lane = Lane::kExact);
  /// The client's cache, for an admitted request only (nullptr for anonymous
  /// clients): the exact and look-ahead lanes share one (and its store), the
  /// preview lane has its own.
  [[nodiscard]] RunCache* cache(const std::string& client, Lane lane = Lane::kExact);
  /// Wakes every waiting request with kBusy; later requests get kBusy.
  void shutdown();

  [[nodiscard]] unsigned running() const;
  /// Requests waiting for their client's running one (at most one each, but
  /// for the moment a newer one arrives and the older one leaves).
  [[nodiscard]] unsigned waiting() const;
  [[nodiscard]] std::size_t clients() const;
  [[nodiscard]] unsigned max_running() const noexcept { return max_running_; }

 private:
  struct LaneState {
    std::uint64_t newest_seq{0};
    bool seen{false};  ///< newest_seq is a seq this client sent
    bool running{false};
    int waiting{0};
  };
  struct Client {
    Client() {
      cache.capacity = kExactStore;
      preview_cache.capacity = kPreviewStore;
    }
    LaneState lanes[kLanes];
    std::chrono::steady_clock::time_point last_used;
    RunCache cache;          ///< exact and look-ahead lanes
    RunCache preview_cache;  ///< preview lane
    [[nodiscard]] bool idle() const {
      for (const LaneState& l : lanes)
        if (l.running || l.waiting > 0) return false;
      return true;
    }
  };
  bool make_room();   ///< drops the least recently used idle client; false if none is idle
  void forget_idle();  ///< drops the clients idle for longer than idle_expiry_

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, Client> clients_;
  unsigned running_{0};
  unsigned ahead_running_{0};  ///< of running_: look-aheads (never counted against an input)
  unsigned max_running_;
  std::size_t max_clients_;
  std::chrono::steady_clock::duration idle_expiry_;
  bool shut_down_{false};
};

}  // namespace eostab::serve
