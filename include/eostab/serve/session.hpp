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
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/serve/api.hpp"

namespace eostab::serve {

/// The last run of one client, with what it was computed from.
struct RunCache {
  std::string base_key;                      ///< scenario text + the overrides outside any controller
  std::vector<std::string> controller_keys;  ///< per controller: its name + its own overrides
  std::vector<std::shared_ptr<const ControllerRun>> runs;
};

/// Runs every controller of `sc`, taking from `cache` the results whose keys
/// are unchanged (simulation is deterministic, so a reused result is the one a
/// new run would give, bit for bit) and storing the new ones in it. `reused`
/// receives the names of the controllers not simulated again. cache may be
/// null. Results are shared with the cache, not copied.
[[nodiscard]] PageRun run_with_reuse(const Scenario& sc, const ScenarioInput& in, RunCache* cache, unsigned jobs,
                                     std::vector<std::string>* reused = nullptr);

class SimulationGate {
 public:
  enum class Outcome {
    kRun,         ///< go ahead; call leave() afterwards
    kSuperseded,  ///< a newer request of the same client arrived while this one waited (409)
    kStale,       ///< seq is not newer than one this client already sent (409)
    kBusy,        ///< max_running simulations are running, or too many clients (503)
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

  /// Waits while the same client's previous simulation runs (anonymous
  /// clients, "", never wait), then admits or refuses the request.
  [[nodiscard]] Decision enter(const std::string& client, std::uint64_t seq);
  /// Ends an admitted request.
  void leave(const std::string& client);
  /// The client's cache, for the admitted request only (nullptr for anonymous clients).
  [[nodiscard]] RunCache* cache(const std::string& client);
  /// Wakes every waiting request with kBusy; later requests get kBusy.
  void shutdown();

  [[nodiscard]] unsigned running() const;
  /// Requests waiting for their client's running one (at most one each, but
  /// for the moment a newer one arrives and the older one leaves).
  [[nodiscard]] unsigned waiting() const;
  [[nodiscard]] std::size_t clients() const;
  [[nodiscard]] unsigned max_running() const noexcept { return max_running_; }

 private:
  struct Client {
    std::uint64_t newest_seq{0};
    bool seen{false};  ///< newest_seq is a seq this client sent
    bool running{false};
    int waiting{0};
    std::chrono::steady_clock::time_point last_used;
    RunCache cache;
  };
  bool make_room();   ///< drops the least recently used idle client; false if none is idle
  void forget_idle();  ///< drops the clients idle for longer than idle_expiry_

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, Client> clients_;
  unsigned running_{0};
  unsigned max_running_;
  std::size_t max_clients_;
  std::chrono::steady_clock::duration idle_expiry_;
  bool shut_down_{false};
};

}  // namespace eostab::serve
