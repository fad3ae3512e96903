// eostab serve: the per-client queue of one, the global limit on running
// simulations, and result reuse between a client's requests
// (eostab/serve/session.hpp).
#include "eostab/serve/session.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>

namespace eostab::serve {

namespace {

/// The controller an override addresses, "controller.NAME.KEY" -> NAME, when
/// it touches that controller only (not its name or type, which can change
/// which controller later overrides address).
std::optional<std::string> controller_of(const std::string& override_text) {
  const std::string prefix = "controller.";
  if (override_text.rfind(prefix, 0) != 0) return std::nullopt;
  const std::size_t eq = override_text.find('=');
  const std::string key = override_text.substr(prefix.size(), eq == std::string::npos ? std::string::npos
                                                                                       : eq - prefix.size());
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos || key.find('.', dot + 1) != std::string::npos) return std::nullopt;
  const std::string leaf = key.substr(dot + 1);
  if (leaf == "name" || leaf == "type") return std::nullopt;
  return key.substr(0, dot);
}

}  // namespace

namespace {

/// One controller's result key in the look-ahead store: the base key (length-prefixed) and its own key.
std::string store_key(const std::string& base_key, const std::string& controller_key) {
  return std::to_string(base_key.size()) + ':' + base_key + controller_key;
}

/// Puts a result at the front of the store (replacing one of the same key) and trims the store
/// to its capacity, dropping the least recently used.
void remember(RunCache& c, std::string key, std::shared_ptr<const ControllerRun> run) {
  for (auto it = c.recent.begin(); it != c.recent.end(); ++it)
    if (it->key == key) {
      c.recent.erase(it);
      break;
    }
  c.recent.push_front({std::move(key), std::move(run)});
  while (c.recent.size() > c.capacity) c.recent.pop_back();
}

}  // namespace

Scenario preview_scenario(const Scenario& sc) {
  Scenario p = sc;
  const double period = std::max(sc.simulation.control_period_s, sc.simulation.log_period_s);
  p.simulation.dt_s = period;
  p.simulation.control_period_s = period;
  p.simulation.log_period_s = period;
  return p;
}

PageRun run_with_reuse(const Scenario& sc, const ScenarioInput& in, RunCache* cache, unsigned jobs,
                       std::vector<std::string>* reused, Keep keep, MetricsMode metrics) {
  // What each result is computed from: a controller's run depends on the
  // scenario outside [[controller]] (text + the other overrides) and on its
  // own table (text + its overrides), not on the other controllers.
  std::string base_key = in.text;
  std::vector<std::string> keys(sc.controllers.size());
  for (std::size_t i = 0; i < sc.controllers.size(); ++i) keys[i] = sc.controllers[i].name;
  for (const std::string& o : in.overrides) {
    const std::optional<std::string> c = controller_of(o);
    std::size_t hit = keys.size();
    if (c)
      for (std::size_t i = 0; i < sc.controllers.size(); ++i)
        if (sc.controllers[i].name == *c) hit = i;
    if (hit < keys.size()) keys[hit] += '\0' + o;
    else base_key += '\0' + o;
  }
  const std::size_t n = sc.controllers.size();
  PageRun out;
  out.scenario = sc;
  out.runs.resize(n);
  std::vector<bool> fresh(n, true);
  // The runs to do, each into a result of its own. A result nothing else holds
  // any more lends its trace storage (simulate_into): a 20 s run logged at
  // 1 kHz is 1.6 MB per controller, whose fresh pages cost about a tenth of the
  // run (docs/performance.md).
  std::vector<std::shared_ptr<ControllerRun>> slots(n);
  std::vector<std::size_t> todo;
  if (cache != nullptr) {
    const std::lock_guard lock(cache->mu);
    const bool same_base = cache->base_key == base_key && cache->runs.size() == n;
    for (std::size_t i = 0; i < n; ++i) {
      if (same_base && cache->controller_keys[i] == keys[i] && cache->runs[i]) {
        out.runs[i] = cache->runs[i];
        fresh[i] = false;
        continue;
      }
      const std::string k = store_key(base_key, keys[i]);
      for (auto it = cache->recent.begin(); it != cache->recent.end(); ++it)
        if (it->key == k) {
          out.runs[i] = it->run;
          fresh[i] = false;
          cache->recent.splice(cache->recent.begin(), cache->recent, it);  // most recently used
          break;
        }
    }
    if (keep == Keep::kLast) {
      // The last run is valid again once this run has completed, and a result
      // of it nothing else holds (not the store either) is written over.
      cache->base_key.clear();
      for (std::size_t i = 0; i < n; ++i)
        if (fresh[i] && i < cache->runs.size() && cache->runs[i] && cache->runs[i].use_count() == 1)
          slots[i] = std::const_pointer_cast<ControllerRun>(std::move(cache->runs[i]));  // made non-const, held once
    } else {
      // A full store makes room now: its least recently used entry, if nothing else holds it,
      // lends its storage to the new run (so the store never holds more than `capacity`).
      for (std::size_t i = 0; i < n; ++i) {
        if (!fresh[i] || cache->recent.empty() || cache->recent.size() < cache->capacity) continue;
        std::shared_ptr<const ControllerRun> old = std::move(cache->recent.back().run);
        cache->recent.pop_back();
        if (old && old.use_count() == 1) slots[i] = std::const_pointer_cast<ControllerRun>(std::move(old));
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!fresh[i]) continue;
    todo.push_back(i);
    if (!slots[i]) slots[i] = std::make_shared<ControllerRun>();
  }
  // On up to `jobs` threads, as run_scenario() does; an exception reaches the caller.
  const MetricsOptions mo = metrics_options(sc);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mu;
  const auto worker = [&] {
    for (std::size_t k = next++; k < todo.size(); k = next++) {
      try {
        ControllerRun& r = *slots[todo[k]];
        simulate_into(sc, sc.controllers[todo[k]], r.result);
        if (metrics == MetricsMode::kCompute) r.metrics = compute_metrics(r.result, mo);
        else r.metrics = Metrics{};
      } catch (...) {
        const std::lock_guard lock(error_mu);
        if (!error) error = std::current_exception();
      }
    }
  };
  unsigned threads = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  threads = std::min<unsigned>(threads, static_cast<unsigned>(todo.size()));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
  for (std::size_t i = 0; i < n; ++i) {
    if (fresh[i]) out.runs[i] = std::move(slots[i]);
    else if (reused != nullptr) reused->push_back(sc.controllers[i].name);
  }
  if (cache != nullptr) {
    const std::lock_guard lock(cache->mu);
    if (keep == Keep::kLast) {
      cache->base_key = std::move(base_key);
      cache->controller_keys = std::move(keys);
      cache->runs = out.runs;
    } else {
      for (std::size_t i = 0; i < n; ++i)
        if (fresh[i]) remember(*cache, store_key(base_key, keys[i]), out.runs[i]);
    }
  }
  return out;
}

SimulationGate::SimulationGate(unsigned max_running, std::size_t max_clients,
                               std::chrono::steady_clock::duration idle_expiry)
    : max_running_(std::max(1u, max_running)),
      max_clients_(std::max<std::size_t>(1, max_clients)),
      idle_expiry_(idle_expiry) {}

void SimulationGate::forget_idle() {
  const auto now = std::chrono::steady_clock::now();
  for (auto it = clients_.begin(); it != clients_.end();) {
    const Client& c = it->second;
    if (c.idle() && now - c.last_used > idle_expiry_) it = clients_.erase(it);
    else ++it;
  }
}

bool SimulationGate::make_room() {
  auto victim = clients_.end();
  for (auto it = clients_.begin(); it != clients_.end(); ++it) {
    if (!it->second.idle()) continue;
    if (victim == clients_.end() || it->second.last_used < victim->second.last_used) victim = it;
  }
  if (victim == clients_.end()) return false;
  clients_.erase(victim);
  return true;
}

SimulationGate::Decision SimulationGate::enter(const std::string& client, std::uint64_t seq, Lane lane) {
  std::unique_lock lock(mu_);
  if (shut_down_) return {Outcome::kBusy, 0, "the server is stopping"};
  // An input (exact or preview) counts the simulations of other inputs only: a look-ahead
  // never makes one busy. A look-ahead runs only while fewer than max_running simulations do.
  const unsigned counted = lane == Lane::kAhead ? running_ : running_ - ahead_running_;
  if (client.empty()) {
    if (counted >= max_running_)
      return {Outcome::kBusy, 0, std::to_string(running_) + " simulations are running (the limit)"};
    ++running_;
    return {Outcome::kRun, 0, ""};
  }
  forget_idle();
  auto it = clients_.find(client);
  if (it == clients_.end()) {
    if (clients_.size() >= max_clients_ && !make_room())
      return {Outcome::kBusy, 0, std::to_string(clients_.size()) + " clients are active (the limit)"};
    it = clients_.try_emplace(client).first;
  }
  Client& c = it->second;
  LaneState& l = c.lanes[static_cast<std::size_t>(lane)];
  c.last_used = std::chrono::steady_clock::now();
  if (l.seen && seq <= l.newest_seq)
    return {Outcome::kStale, l.newest_seq,
            "seq " + std::to_string(seq) + " is not newer than " + std::to_string(l.newest_seq)};
  if (lane == Lane::kAhead && l.running)
    return {Outcome::kOccupied, l.newest_seq, "a look-ahead of the same client is running"};
  l.seen = true;
  l.newest_seq = seq;
  if (l.running) {
    // The queue of one: wait for the running request; a newer request replaces this one.
    ++l.waiting;
    cv_.notify_all();
    cv_.wait(lock, [&] { return shut_down_ || l.newest_seq != seq || !l.running; });
    --l.waiting;
    if (shut_down_) return {Outcome::kBusy, l.newest_seq, "the server is stopping"};
    if (l.newest_seq != seq)
      return {Outcome::kSuperseded, l.newest_seq,
              "superseded by request " + std::to_string(l.newest_seq) + " of the same client"};
  }
  if ((lane == Lane::kAhead ? running_ : running_ - ahead_running_) >= max_running_)
    return {Outcome::kBusy, l.newest_seq, std::to_string(running_) + " simulations are running (the limit)"};
  l.running = true;
  ++running_;
  if (lane == Lane::kAhead) ++ahead_running_;
  return {Outcome::kRun, l.newest_seq, ""};
}

void SimulationGate::leave(const std::string& client, Lane lane) {
  {
    const std::lock_guard lock(mu_);
    if (running_ > 0) --running_;
    if (lane == Lane::kAhead && !client.empty() && ahead_running_ > 0) --ahead_running_;
    if (!client.empty())
      if (auto it = clients_.find(client); it != clients_.end()) {
        it->second.lanes[static_cast<std::size_t>(lane)].running = false;
        it->second.last_used = std::chrono::steady_clock::now();
      }
  }
  cv_.notify_all();
}

RunCache* SimulationGate::cache(const std::string& client, Lane lane) {
  if (client.empty()) return nullptr;
  const std::lock_guard lock(mu_);
  const auto it = clients_.find(client);
  if (it == clients_.end() || !it->second.lanes[static_cast<std::size_t>(lane)].running) return nullptr;
  return lane == Lane::kPreview ? &it->second.preview_cache : &it->second.cache;
}

void SimulationGate::shutdown() {
  {
    const std::lock_guard lock(mu_);
    shut_down_ = true;
  }
  cv_.notify_all();
}

unsigned SimulationGate::running() const {
  const std::lock_guard lock(mu_);
  return running_;
}

unsigned SimulationGate::waiting() const {
  const std::lock_guard lock(mu_);
  unsigned n = 0;
  for (const auto& [id, c] : clients_)
    for (const LaneState& l : c.lanes) n += static_cast<unsigned>(l.waiting);
  return n;
}

std::size_t SimulationGate::clients() const {
  const std::lock_guard lock(mu_);
  return clients_.size();
}

}  // namespace eostab::serve
