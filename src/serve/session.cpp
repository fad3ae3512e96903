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

PageRun run_with_reuse(const Scenario& sc, const ScenarioInput& in, RunCache* cache, unsigned jobs,
                       std::vector<std::string>* reused) {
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
  std::vector<bool> fresh(sc.controllers.size(), true);
  if (cache != nullptr && cache->base_key == base_key && cache->runs.size() == sc.controllers.size())
    for (std::size_t i = 0; i < keys.size(); ++i) fresh[i] = cache->controller_keys[i] != keys[i];

  // The cache is valid again only once this run has completed.
  if (cache != nullptr) cache->base_key.clear();
  PageRun out;
  out.scenario = sc;
  out.runs.resize(sc.controllers.size());
  // The runs to do, each into a result of its own. A cached result that nothing
  // else holds any more lends its trace storage (simulate_into): a 20 s run logged
  // at 1 kHz is 1.6 MB per controller, whose fresh pages cost about a tenth of
  // the run (docs/performance.md).
  std::vector<std::size_t> todo;
  std::vector<std::shared_ptr<ControllerRun>> slots(sc.controllers.size());
  for (std::size_t i = 0; i < sc.controllers.size(); ++i) {
    if (!fresh[i]) continue;
    todo.push_back(i);
    if (cache != nullptr && i < cache->runs.size() && cache->runs[i] && cache->runs[i].use_count() == 1)
      slots[i] = std::const_pointer_cast<ControllerRun>(std::move(cache->runs[i]));  // made non-const, held once
    else
      slots[i] = std::make_shared<ControllerRun>();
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
        r.metrics = compute_metrics(r.result, mo);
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
  for (std::size_t i = 0; i < sc.controllers.size(); ++i) {
    if (fresh[i]) {
      out.runs[i] = std::move(slots[i]);
    } else {
      out.runs[i] = cache->runs[i];
      if (reused != nullptr) reused->push_back(sc.controllers[i].name);
    }
  }
  if (cache != nullptr) {
    cache->base_key = std::move(base_key);
    cache->controller_keys = std::move(keys);
    cache->runs = out.runs;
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
    if (!c.running && c.waiting == 0 && now - c.last_used > idle_expiry_) it = clients_.erase(it);
    else ++it;
  }
}

bool SimulationGate::make_room() {
  auto victim = clients_.end();
  for (auto it = clients_.begin(); it != clients_.end(); ++it) {
    if (it->second.running || it->second.waiting > 0) continue;
    if (victim == clients_.end() || it->second.last_used < victim->second.last_used) victim = it;
  }
  if (victim == clients_.end()) return false;
  clients_.erase(victim);
  return true;
}

SimulationGate::Decision SimulationGate::enter(const std::string& client, std::uint64_t seq) {
  std::unique_lock lock(mu_);
  if (shut_down_) return {Outcome::kBusy, 0, "the server is stopping"};
  if (client.empty()) {
    if (running_ >= max_running_)
      return {Outcome::kBusy, 0, std::to_string(running_) + " simulations are running (the limit)"};
    ++running_;
    return {Outcome::kRun, 0, ""};
  }
  forget_idle();
  auto it = clients_.find(client);
  if (it == clients_.end()) {
    if (clients_.size() >= max_clients_ && !make_room())
      return {Outcome::kBusy, 0, std::to_string(clients_.size()) + " clients are active (the limit)"};
    it = clients_.emplace(client, Client{}).first;
  }
  Client& c = it->second;
  c.last_used = std::chrono::steady_clock::now();
  if (c.seen && seq <= c.newest_seq)
    return {Outcome::kStale, c.newest_seq,
            "seq " + std::to_string(seq) + " is not newer than " + std::to_string(c.newest_seq)};
  c.seen = true;
  c.newest_seq = seq;
  if (c.running) {
    // The queue of one: wait for the running request; a newer request replaces this one.
    ++c.waiting;
    cv_.notify_all();
    cv_.wait(lock, [&] { return shut_down_ || c.newest_seq != seq || !c.running; });
    --c.waiting;
    if (shut_down_) return {Outcome::kBusy, c.newest_seq, "the server is stopping"};
    if (c.newest_seq != seq)
      return {Outcome::kSuperseded, c.newest_seq,
              "superseded by request " + std::to_string(c.newest_seq) + " of the same client"};
  }
  if (running_ >= max_running_)
    return {Outcome::kBusy, c.newest_seq, std::to_string(running_) + " simulations are running (the limit)"};
  c.running = true;
  ++running_;
  return {Outcome::kRun, c.newest_seq, ""};
}

void SimulationGate::leave(const std::string& client) {
  {
    const std::lock_guard lock(mu_);
    if (running_ > 0) --running_;
    if (!client.empty())
      if (auto it = clients_.find(client); it != clients_.end()) {
        it->second.running = false;
        it->second.last_used = std::chrono::steady_clock::now();
      }
  }
  cv_.notify_all();
}

RunCache* SimulationGate::cache(const std::string& client) {
  if (client.empty()) return nullptr;
  const std::lock_guard lock(mu_);
  const auto it = clients_.find(client);
  return it != clients_.end() && it->second.running ? &it->second.cache : nullptr;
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
  for (const auto& [id, c] : clients_) n += static_cast<unsigned>(c.waiting);
  return n;
}

std::size_t SimulationGate::clients() const {
  const std::lock_guard lock(mu_);
  return clients_.size();
}

}  // namespace eostab::serve
