// Sweeps: per-run sampling and records, shards, the manifest, the journal
// (results.jsonl) with resume, and the parallel streaming runner
// (eostab/analysis/sweep.hpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <thread>

#include "eostab/analysis/run.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/sim/random.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_json.hpp"
#include "sweep_internal.hpp"

namespace eostab::sweep {

namespace fs = std::filesystem;
using detail::num17;
using nlohmann::json;

namespace {

json text_to_json(const std::string& text) {
  if (!text.empty() && text.front() == '"') return json(text.substr(1, text.size() - 2));
  if (text == "true") return json(true);
  if (text == "false") return json(false);
  return json(std::stod(text));
}

}  // namespace

std::uint64_t run_seed(std::uint64_t sweep_seed, std::uint64_t index) noexcept {
  return derive_seed(sweep_seed, index) >> 11;
}

std::uint64_t run_seed(const SweepSpec& spec, std::uint64_t index) noexcept { return run_seed(spec.seed, index); }

std::vector<std::pair<std::string, std::string>> sample_run(const SweepSpec& spec, std::uint64_t index) {
  std::vector<std::pair<std::string, std::string>> out;
  out.reserve(spec.vary.size());
  if (spec.mode == Mode::kGrid) {
    // Mixed radix, the last [[vary]] varying fastest.
    std::vector<std::size_t> digit(spec.vary.size());
    std::uint64_t rest = index;
    for (std::size_t k = spec.vary.size(); k-- > 0;) {
      const std::uint64_t n = spec.vary[k].values.size();
      digit[k] = static_cast<std::size_t>(rest % n);
      rest /= n;
    }
    for (std::size_t k = 0; k < spec.vary.size(); ++k)
      out.emplace_back(spec.vary[k].key, spec.vary[k].values[digit[k]]);
    return out;
  }
  // Monte Carlo: one generator per run, seeded from the run seed (stream 3),
  // drawing the [[vary]] entries in file order.
  Rng rng(derive_seed(run_seed(spec, index), 3));
  for (const Variation& v : spec.vary) {
    switch (v.distribution) {
      case Distribution::kValues: {
        auto k = static_cast<std::size_t>(rng.uniform01() * static_cast<double>(v.values.size()));
        if (k >= v.values.size()) k = v.values.size() - 1;
        out.emplace_back(v.key, v.values[k]);
        break;
      }
      case Distribution::kUniform: out.emplace_back(v.key, num17(rng.uniform(v.min, v.max))); break;
      case Distribution::kNormal: {
        // Truncated normal by rejection (bounded), clamped after 1000 tries.
        double x = v.mean + v.std * rng.normal();
        for (int tries = 0; v.bounded && (x < v.min || x > v.max) && tries < 1000; ++tries)
          x = v.mean + v.std * rng.normal();
        if (v.bounded) x = std::clamp(x, v.min, v.max);
        out.emplace_back(v.key, num17(x));
        break;
      }
    }
  }
  return out;
}

namespace detail {

json record_start(const SweepSpec& spec, std::uint64_t index, std::optional<Scenario>& sc) {
  json rec;
  rec["run"] = index;
  const std::uint64_t seed = run_seed(spec, index);
  rec["seed"] = seed;
  const auto sample = sample_run(spec, index);
  json params = json::object();
  std::vector<std::string> overrides = spec.fixed;
  overrides.push_back("seed=" + std::to_string(seed));
  for (const auto& [k, v] : sample) {
    params[k] = text_to_json(v);
    overrides.push_back(k + "=" + v);
  }
  rec["params"] = params;
  try {
    sc = load_scenario_string(spec.scenario_text, spec.scenario_path, overrides);
  } catch (const ScenarioError& e) {  // an invalid sampled scenario is a failed run, anything else stops the sweep
    rec["error"] = e.what();
    sc.reset();
  }
  return rec;
}

void record_controller(const SweepSpec& spec, const Scenario& sc, const ControllerSpec& c, ControllerRun& r,
                       json& ctrls, json& env) {
  r.metrics = compute_metrics(r.result, metrics_options(sc));
  json m = metrics_json(r);
  m.erase("message");
  m.erase("samples");
  if (r.result.status == RunStatus::kOk) {  // the record of a good run is as it always was
    m.erase("status");
    m.erase("signal");
  }
  ctrls[c.name] = std::move(m);
  if (spec.envelope_points > 1) {
    // e(t) at t_j = j T/(P-1), the nearest logged sample; null after a divergence.
    const Trace& tr = r.result.trace;
    json e = json::array();
    const double log_dt = sc.simulation.log_period_s;
    for (std::size_t j = 0; j < spec.envelope_points; ++j) {
      const double t = sc.duration_s * static_cast<double>(j) / static_cast<double>(spec.envelope_points - 1);
      const auto k = static_cast<std::size_t>(std::llround(t / log_dt));
      if (k < tr.size()) e.push_back(static_cast<float>(tr.error_rad[k]));
      else e.push_back(nullptr);
    }
    env[c.name] = std::move(e);
  }
}

void record_finish(const SweepSpec& spec, const Scenario& sc, json& rec, json ctrls, json env) {
  rec["controllers"] = std::move(ctrls);
  if (spec.envelope_points > 1) {
    rec["envelope_t_s"] = json::array({0.0, sc.duration_s});
    rec["envelope"] = std::move(env);
  }
}

}  // namespace detail

json run_record(const SweepSpec& spec, std::uint64_t index) {
  std::optional<Scenario> sc;
  json rec = detail::record_start(spec, index, sc);
  if (!sc) return rec;
  json ctrls = json::object();
  json env = json::object();
  // Each worker thread keeps one trace's storage for all its runs: a fresh
  // 10-column trace per simulation would be allocated, page-faulted in and
  // returned to the kernel every time (docs/performance.md).
  thread_local ControllerRun r;
  for (const ControllerSpec& c : sc->controllers) {
    simulate_into(*sc, c, r.result);
    detail::record_controller(spec, *sc, c, r, ctrls, env);
  }
  detail::record_finish(spec, *sc, rec, std::move(ctrls), std::move(env));
  return rec;
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t p1 = 0, p2 = 0;
    const unsigned long long i = std::stoull(text.substr(0, slash), &p1);
    const unsigned long long n = std::stoull(text.substr(slash + 1), &p2);
    if (p1 != slash || p2 != text.size() - slash - 1 || n < 1 || i >= n) throw std::invalid_argument("");
    return {i, n};
  } catch (const std::logic_error&) {
    throw SweepError("--shard: expected I/N with 0 <= I < N, e.g. 0/4 (got \"" + text + "\")");
  }
}

std::pair<std::uint64_t, std::uint64_t> shard_range(std::uint64_t runs, Shard s) noexcept {
  // Block I = [floor(I R / N), floor((I+1) R / N)), written as q I + floor(r I / N)
  // with R = q N + r so that nothing overflows.
  const auto at = [&](std::uint64_t i) {
    const std::uint64_t q = runs / s.count, r = runs % s.count;
    return q * i + (r * i) / s.count;
  };
  return {at(s.index), at(s.index + 1)};
}

json manifest(const SweepSpec& spec, Shard shard) {
  json m;
  m["format"] = "eostab-sweep-1";
  // The base scenario with the sweep's `set`: what every run starts from.
  const Scenario base = load_scenario_string(spec.scenario_text, spec.scenario_path, spec.fixed);
  m["provenance"] = provenance("eostab.sweep-manifest", 1, &base);
  m["name"] = spec.name;
  m["hash"] = spec.hash;
  m["scenario"] = spec.scenario_path;
  m["mode"] = spec.mode == Mode::kGrid ? "grid" : "monte-carlo";
  m["runs"] = spec.runs;
  m["seed"] = spec.seed;
  m["set"] = spec.fixed;
  json keys = json::array();
  for (const Variation& v : spec.vary) keys.push_back(v.key);
  m["vary"] = keys;
  m["sampling"] = detail::sampling_json(spec);  // what merge recomputes each record's sampled values from
  m["controllers"] = spec.controllers;
  m["metrics"] = spec.metrics;
  m["envelope_points"] = spec.envelope_points;
  m["transient_s"] = spec.transient_s;
  const auto [b, e] = shard_range(spec.runs, shard);
  m["shard"] = {{"index", shard.index}, {"count", shard.count}, {"begin", b}, {"end", e}};
  return m;
}

// ---- manifest and journal -------------------------------------------------------

namespace detail {

Manifest check_manifest(const json& j, const std::string& where) {
  const auto bad = [&](const std::string& what) -> Manifest {
    throw SweepError(where + ": not a sweep manifest (" + what + ")");
  };
  if (!j.is_object()) return bad("expected a JSON object");
  const auto u64 = [&](const json& v, const char* key) -> std::uint64_t {
    if (!v.contains(key) || !(v[key].is_number_unsigned() || (v[key].is_number_integer() && v[key].get<std::int64_t>() >= 0)))
      bad(std::string("\"") + key + "\" must be an integer >= 0");
    return v[key].get<std::uint64_t>();
  };
  Manifest m;
  m.json = j;
  if (!j.contains("hash") || !j["hash"].is_string()) return bad("\"hash\" must be a string");
  m.hash = j["hash"].get<std::string>();
  m.runs = u64(j, "runs");
  m.seed = u64(j, "seed");
  if (!j.contains("shard") || !j["shard"].is_object()) return bad("\"shard\" must be an object");
  const json& sh = j["shard"];
  m.begin = u64(sh, "begin");
  m.end = u64(sh, "end");
  m.shard_index = u64(sh, "index");
  m.shard_count = u64(sh, "count");
  if (m.begin > m.end || m.end > m.runs || m.shard_count == 0 || m.shard_index >= m.shard_count)
    return bad("inconsistent shard range");
  for (const char* key : {"name", "scenario", "mode"})
    if (!j.contains(key) || !j[key].is_string()) return bad(std::string("\"") + key + "\" must be a string");
  for (const char* key : {"controllers", "vary", "metrics", "set"}) {
    if (!j.contains(key) || !j[key].is_array()) return bad(std::string("\"") + key + "\" must be a list");
    for (const json& e : j[key])
      if (!e.is_string()) return bad(std::string("\"") + key + "\" must be a list of strings");
  }
  u64(j, "envelope_points");
  if (j.contains("sampling") && !j["sampling"].is_array()) return bad("\"sampling\" must be a list");
  return m;
}

Manifest read_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / "sweep.json").string();
  return check_manifest(io::parse_json(io::read_input(path, io::kSweepManifest), path), path);
}

std::uint64_t record_bytes_bound(const SweepSpec& spec) {
  // {"controllers":{NAME:{16 metrics},...},"envelope":{NAME:[P floats]},"envelope_t_s":[0,T],"params":{...},"run":N,"seed":S}
  std::uint64_t b = 256;
  for (const Variation& v : spec.vary) {
    std::uint64_t longest = 32;
    for (const std::string& t : v.values) longest = std::max<std::uint64_t>(longest, t.size() + 8);
    b = io::sat_add(b, v.key.size() + 8 + longest);
  }
  for (const std::string& c : spec.controllers) {
    // 16 number or null fields (key <= 28 bytes, value <= 24), diverged, status, signal
    b = io::sat_add(b, 2 * c.size() + 16 * 56 + 96);
    // envelope: floats of up to 15 characters, or null, and a comma
    b = io::sat_add(b, io::sat_mul(spec.envelope_points, 16));
  }
  return b;
}

std::uint64_t csv_row_bytes_bound(const SweepSpec& spec) {
  std::uint64_t b = 64;
  for (const Variation& v : spec.vary) {
    std::uint64_t longest = 32;
    for (const std::string& t : v.values) longest = std::max<std::uint64_t>(longest, t.size() + 2);
    b = io::sat_add(b, longest);
  }
  std::uint64_t name = 0;
  for (const std::string& c : spec.controllers) name = std::max<std::uint64_t>(name, c.size());
  return io::sat_add(b, name + 16 * 25);
}

}  // namespace detail

namespace {

std::string fmt_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
  return buf;
}

void progress_line(std::uint64_t done, std::uint64_t total, double elapsed, std::uint64_t computed) {
  const int width = 30;
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar += std::string(static_cast<std::size_t>(width - fill), '.');
  const double rate = elapsed > 0 ? static_cast<double>(computed) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : -1;
  std::fprintf(stderr, "\r[%s] %llu/%llu %3.0f%%  %.1f runs/s  ETA %s   ", bar.c_str(),
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), 100 * frac, rate,
               fmt_duration(eta).c_str());
  std::fflush(stderr);
}

/// results.jsonl opened for appending: every write(2) checked, fsync at the end.
class Journal {
 public:
  explicit Journal(std::string path, std::string shown) : path_(std::move(path)), shown_(std::move(shown)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
    if (fd_ < 0) fail("cannot open for writing");
  }
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  /// One whole line per write(2): an interruption tears at most the last line.
  void append(const std::string& line) {
    std::size_t off = 0;
    while (off < line.size()) {
      const ssize_t r = ::write(fd_, line.data() + off, line.size() - off);
      if (r < 0) {
        if (errno == EINTR) continue;
        fail("write failed");
      }
      off += static_cast<std::size_t>(r);
    }
  }
  void close() {
    if (fd_ < 0) return;
    if (::fsync(fd_) != 0) fail("write failed (fsync)");
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("write failed (close)");
  }

 private:
  [[noreturn]] void fail(const char* what) {
    const int err = errno;
    throw OutputError(shown_ + ": " + what + ": " + std::strerror(err));
  }
  std::string path_;
  std::string shown_;
  int fd_{-1};
};

}  // namespace

SweepOutcome run_sweep(const SweepSpec& spec, const SweepOptions& opt) {
  SweepOutcome out;
  out.out_dir = opt.out_dir.empty() ? (fs::path("results") / "sweeps" / spec.name).string() : opt.out_dir;
  // The lock is held, and the derived outputs staged, for the whole sweep;
  // the journal (sweep.json, results.jsonl) lives in the folder itself.
  io::OutputTransaction tx(out.out_dir);
  const fs::path dir(tx.target_path());
  const std::string results = (dir / "results.jsonl").string();
  const std::string shown_results = tx.shown("results.jsonl");
  const std::string man_path = (dir / "sweep.json").string();
  const json man = manifest(spec, opt.shard);
  // Plain variables, not a structured binding: the workers' lambdas capture
  // `end`, which clang 14 does not allow for bindings.
  const std::pair<std::uint64_t, std::uint64_t> range = shard_range(spec.runs, opt.shard);
  const std::uint64_t begin = range.first;
  const std::uint64_t end = range.second;
  out.begin = begin;
  out.end = end;

  std::uint64_t start = begin;
  std::uint64_t keep_bytes = 0;
  bool have_journal = false;
  if (::access(results.c_str(), F_OK) == 0) {
    if (!opt.resume)
      throw OutputError(shown_results + ": already exists; pass --resume to continue it, or choose another --out");
    detail::Manifest old;
    try {
      old = detail::read_manifest(dir.string());
    } catch (const std::exception& e) {
      throw OutputError(out.out_dir + ": cannot resume, no valid sweep.json (" + e.what() + ")");
    }
    if (old.hash != spec.hash || old.json["shard"] != man["shard"])
      throw OutputError(out.out_dir +
                        ": cannot resume, it holds a different sweep or shard, or the sweep file, its scenario or a "
                        "file they read changed since (sweep.json hash " +
                        old.hash + ", this sweep " + spec.hash + ")");
    // Messages name the journal as the user gave the folder.
    const detail::JournalScan scan = detail::scan_journal(shown_results, begin, end, detail::record_shape(spec));
    start = begin + scan.count;
    keep_bytes = scan.bytes;
    have_journal = true;
    out.resumed = scan.count;
  }

  unsigned jobs = opt.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : opt.jobs;
  const std::uint64_t remaining = end - start;
  if (remaining < jobs) jobs = static_cast<unsigned>(std::max<std::uint64_t>(1, remaining));
  const std::uint64_t window = 4ULL * jobs + 4;  // reorder window: memory stays flat
  // The batch engine takes blocks of batch_lanes() consecutive runs (one lane each).
  const std::uint64_t block = opt.engine == Engine::kScalar ? 1 : static_cast<std::uint64_t>(batch_lanes());

  // Memory and disk, before the first run.
  {
    const std::uint64_t line = detail::record_bytes_bound(spec);
    io::Estimate e = detail::summary_estimate(spec, end - begin, opt.figures);
    const std::uint64_t traces =
        io::sat_mul(io::sat_mul(spec.max_trace_samples, io::kTraceSampleBytes), io::sat_mul(jobs, block));
    e.memory_bytes = io::sat_add(io::sat_add(e.memory_bytes, traces), io::sat_mul(window, line));
    e.memory_what = "memory: " + std::to_string(jobs) + (jobs == 1 ? " trace" : " traces") + " of " +
                    io::count_text(spec.max_trace_samples) + " samples (--jobs " + std::to_string(jobs) +
                    "), and the summary's values of " + io::count_text(end - begin) + " runs";
    e.memory_remedy = "lower --jobs, raise simulation.log_period_s, lower envelope_points or split the sweep with --shard";
    const std::uint64_t journal = io::sat_mul(line, remaining);
    e.disk_bytes = io::sat_add(e.disk_bytes, journal);
    e.disk_what = "results.jsonl (" + io::count_text(remaining) + " runs of up to " + io::byte_text(line) +
                  "), results.csv, the summary" + (opt.figures ? " and the figures" : "");
    e.disk_remedy = "split the sweep with --shard I/N (each shard is estimated on its own) or lower envelope_points";
    const Scenario base = load_scenario_string(spec.scenario_text, spec.scenario_path, spec.fixed);
    const std::uint64_t steps = static_cast<std::uint64_t>(std::max<std::int64_t>(step_count(base), 1));
    e.steps = io::sat_mul(io::sat_mul(remaining, base.controllers.size()), steps);
    e.steps_what = io::count_text(remaining) + " runs x " + std::to_string(base.controllers.size()) +
                   " controllers x " + io::count_text(steps) + " steps";
    e.steps_remedy = "split the sweep with --shard I/N (each shard is estimated on its own)";
    io::check_estimate(e, &tx);
  }

  if (have_journal && ::truncate(results.c_str(), static_cast<off_t>(keep_bytes)) != 0)
    throw OutputError(shown_results + ": cannot drop the torn last line (" + std::strerror(errno) + ")");
  if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST)
    throw OutputError(out.out_dir + ": cannot create the output folder (" + std::strerror(errno) + ")");
  write_file_atomic(man_path, man.dump(2) + "\n");
  Journal journal(results, shown_results);

  const bool tty = opt.progress && ::isatty(STDERR_FILENO) == 1;
  std::mutex mu;
  std::condition_variable cv_ready, cv_room;
  std::map<std::uint64_t, std::string> ready;
  std::uint64_t written = start;
  std::atomic<std::uint64_t> next{start};
  std::exception_ptr error;
  bool stop = false;
  bool stopped = false;  // by a hook: the runs in flight are written, then no more
  const auto t0 = std::chrono::steady_clock::now();
  // Runs a hook (without the lock); false or an exception asks for the orderly stop.
  const auto hook = [&](const auto& f) {
    bool go = false;
    try {
      go = f();
    } catch (...) {
      const std::lock_guard<std::mutex> lk(mu);
      if (!error) error = std::current_exception();
    }
    if (!go) {
      const std::lock_guard<std::mutex> lk(mu);
      stopped = true;
      stop = true;
      cv_room.notify_all();
    }
    return go;
  };

  std::vector<EngineUse> uses;  // under mu
  const auto worker = [&] {
    for (;;) {
      const std::uint64_t i = next.fetch_add(block);
      if (i >= end) return;
      const std::uint64_t count = std::min(block, end - i);
      {
        std::unique_lock<std::mutex> lk(mu);
        cv_room.wait(lk, [&] { return stop || i < written + window; });
        if (stop) return;
      }
      std::vector<std::string> lines;
      std::vector<EngineUse> mine;
      try {
        for (const json& rec : run_records(spec, i, count, opt.engine, opt.math, mine)) lines.push_back(rec.dump());
      } catch (...) {  // std::bad_alloc too: rethrown by the main thread, never std::terminate
        std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        stop = true;
        cv_ready.notify_all();
        cv_room.notify_all();
        return;
      }
      std::lock_guard<std::mutex> lk(mu);
      for (std::uint64_t j = 0; j < count; ++j) ready.emplace(i + j, std::move(lines[j]));
      detail::merge_engine_uses(uses, mine);
      cv_ready.notify_all();
    }
  };
  std::vector<std::thread> pool;
  const auto stop_all = [&] {
    {
      const std::lock_guard<std::mutex> lk(mu);
      stop = true;
    }
    cv_room.notify_all();
    for (auto& th : pool) th.join();
  };
  try {
    for (unsigned t = 0; t < jobs && remaining > 0; ++t) pool.emplace_back(worker);
    std::unique_lock<std::mutex> lk(mu);
    while (written < end && !stop) {
      cv_ready.wait_for(lk, std::chrono::milliseconds(250), [&] { return stop || ready.count(written) > 0; });
      while (!ready.empty() && ready.begin()->first == written) {
        std::string line = std::move(ready.begin()->second);
        ready.erase(ready.begin());
        lk.unlock();
        line += '\n';
        try {
          journal.append(line);
        } catch (...) {
          lk.lock();
          if (!error) error = std::current_exception();
          stop = true;
          break;
        }
        lk.lock();
        ++written;
        cv_room.notify_all();
        if (opt.on_record) {
          lk.unlock();
          const bool go =
              hook([&] { return opt.on_record(written - 1, std::string_view(line).substr(0, line.size() - 1)); });
          lk.lock();
          if (!go) break;
        }
      }
      if (opt.keep_going && !stop) {
        lk.unlock();
        const bool go = hook(opt.keep_going);
        lk.lock();
        if (!go) break;
      }
      if (tty) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress_line(written - begin, end - begin, el, written - start);
      }
    }
    stop = stop || written >= end;
    lk.unlock();
    cv_room.notify_all();
  } catch (...) {
    stop_all();
    throw;
  }
  for (auto& th : pool) th.join();
  if (tty) std::fputc('\n', stderr);
  if (error) std::rethrow_exception(error);
  journal.close();
  out.computed = written - start;
  out.engines = std::move(uses);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stopped = stopped && written < end;
  if (out.stopped) return out;  // the journal holds what was run; --resume continues it
  summarize(man, results, tx, opt.figures);
  tx.commit();
  return out;
}

}  // namespace eostab::sweep
