// Sweeps: statistics, the summary (results.csv, summary.json, summary.md) and
// the figures, all added to one output transaction (eostab/analysis/sweep.hpp).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "eostab/io/input.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/sim/scenario.hpp"
#include "sweep_internal.hpp"

namespace eostab::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- statistics ---------------------------------------------------------------

double percentile(const std::vector<double>& x, double p) noexcept {
  if (x.empty()) return std::nan("");
  if (x.size() == 1) return x.front();
  // h = (n - 1) p/100;  x[⌊h⌋] + (h - ⌊h⌋)(x[⌊h⌋+1] - x[⌊h⌋])
  const double h = static_cast<double>(x.size() - 1) * std::clamp(p, 0.0, 100.0) / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

Stat statistics(std::vector<std::pair<double, std::uint64_t>> v) {
  Stat s;
  s.n = v.size();
  if (v.empty()) {
    s.mean = s.std = s.p5 = s.p50 = s.p95 = s.min = s.worst = std::nan("");
    return s;
  }
  // Sorted by value, then run: the same input set gives the same answer in any order.
  std::sort(v.begin(), v.end());
  std::vector<double> x(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) x[i] = v[i].first;
  double sum = 0;
  for (double a : x) sum += a;
  s.mean = sum / static_cast<double>(x.size());
  double ss = 0;
  for (double a : x) ss += (a - s.mean) * (a - s.mean);
  s.std = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0.0;
  s.p5 = percentile(x, 5);
  s.p50 = percentile(x, 50);
  s.p95 = percentile(x, 95);
  s.min = x.front();
  s.worst = x.back();
  // The worst run: the largest value, the smallest run index among ties.
  std::uint64_t wr = v.back().second;
  for (auto it = v.rbegin(); it != v.rend() && it->first == s.worst; ++it) wr = std::min(wr, it->second);
  s.worst_run = wr;
  return s;
}

namespace {

std::string g4(double v) {
  char buf[32];
  if (!std::isfinite(v)) return "-";
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string param_text(const json& params) {
  std::string out;
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!out.empty()) out += ", ";
    std::string v = it.value().is_string() ? it.value().get<std::string>() : "";
    if (it.value().is_number()) v = g4(it.value().get<double>());
    if (it.value().is_boolean()) v = it.value().get<bool>() ? "true" : "false";
    out += it.key() + " = " + v;
  }
  return out;
}

}  // namespace

namespace {
// Renders the figures (one gnuplot process each, ~0.15 s) on up to all hardware
// threads, into the transaction's staging folder (each figure has its own
// files, so the order does not matter). The first error is rethrown once every
// thread has stopped.
void render_figures(const std::vector<std::pair<Figure, std::string>>& queue, io::OutputTransaction& out) {
  const unsigned threads =
      std::min<unsigned>(std::max(1u, std::thread::hardware_concurrency()), static_cast<unsigned>(queue.size()));
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::exception_ptr error;
  const auto worker = [&] {
    for (std::size_t i = next++; i < queue.size(); i = next++) {
      try {
        add_figure(queue[i].first, out, queue[i].second);
      } catch (...) {
        const std::lock_guard<std::mutex> lk(mu);
        if (!error) error = std::current_exception();
        next = queue.size();
      }
    }
  };
  std::vector<std::thread> pool;
  try {
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  } catch (...) {  // no thread to be had: the ones started still finish (and are joined)
  }
  worker();
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}
}  // namespace

json summarize(const json& man_json, const std::string& results, io::OutputTransaction& out, bool figures) {
  const detail::Manifest man0 = detail::check_manifest(man_json, "sweep.json");
  const json& man = man0.json;
  const std::uint64_t begin = man0.begin;
  const std::uint64_t end = man0.end;
  const std::vector<std::string> ctrl_names = man["controllers"].get<std::vector<std::string>>();
  const std::vector<std::string> vary_keys = man["vary"].get<std::vector<std::string>>();
  const std::size_t env_points = man["envelope_points"].get<std::size_t>();
  // summary.json, summary.md and results.csv: the manifest's input, this build.
  const ProvenanceInput input = provenance_input(man_json.contains("provenance") ? man_json["provenance"] : json());
  const json prov = provenance("eostab.sweep-summary", 1, input);
  constexpr std::uint64_t kEnvelopeRunCap = 20000;  // envelope percentiles use the first 20,000 runs

  std::vector<std::string> metric_names;  // in record order
  // per controller: metric -> (value, run)
  std::map<std::string, std::map<std::string, std::vector<std::pair<double, std::uint64_t>>>> vals;
  std::map<std::string, std::vector<std::uint64_t>> diverged;    // every failed run (diverged: true)
  std::map<std::string, std::vector<std::uint64_t>> non_finite;  // of which status "non-finite"
  std::map<std::uint64_t, std::string> non_finite_text;          // run -> "signal s at t = 0.1 s"
  std::map<std::string, std::vector<std::vector<float>>> env;    // controller -> per time point values
  std::map<std::uint64_t, json> params_of;  // only for runs that end up worst (filled in a 2nd pass)
  std::vector<std::pair<std::uint64_t, std::string>> failed;
  double env_t1 = 0;
  std::uint64_t count = 0;
  {
    io::InputFile in(results, io::kSweepJournal);
    std::string line;
    // results.csv: "eostab.sweep-results" 2, its header first and its block in
    // results.provenance.json (1: the summary's block as '#' lines before the header).
    out.write_file(provenance_sidecar_name("results.csv"),
                   provenance_sidecar("results.csv", provenance("eostab.sweep-results", 2, input)));
    // results.csv is written in the same pass.
    io::OutputFile& csv = out.open_file("results.csv");
    std::string row;
    bool header = false;
    while (in.read_line(line)) {
      if (line.empty()) continue;
      const long long lineno = static_cast<long long>(in.line_number());
      const json r = io::parse_json(line, results, lineno);
      try {
        const std::uint64_t run = r.at("run").get<std::uint64_t>();
        if (run < begin || run >= end) continue;
        ++count;
        if (r.contains("error")) {
          failed.emplace_back(run, r["error"].get<std::string>());
          continue;
        }
        const json& cs = r.at("controllers");
        if (metric_names.empty() && !cs.empty()) {
          for (auto it = cs.begin().value().begin(); it != cs.begin().value().end(); ++it)
            if (it.key() != "diverged" && it.key() != "diverged_time_s" && it.key() != "status" &&
                it.key() != "signal")
              metric_names.push_back(it.key());
        }
        if (!header) {
          row = "run,seed,controller";
          for (const std::string& k : vary_keys) row += "," + k;
          row += ",diverged";
          for (const std::string& m : metric_names) row += "," + m;
          row += "\n";
          csv.write(row);
          header = true;
        }
        for (const std::string& c : ctrl_names) {
          if (!cs.contains(c)) continue;
          const json& m = cs[c];
          const bool div = m.value("diverged", false);
          if (div) diverged[c].push_back(run);
          if (m.value("status", "ok") == "non-finite") {
            non_finite[c].push_back(run);
            if (!non_finite_text.count(run))
              non_finite_text[run] = "signal " + m.value("signal", std::string("?")) + " at t = " +
                                     g4(m.value("diverged_time_s", std::nan(""))) + " s";
          }
          row = std::to_string(run) + "," + std::to_string(r.at("seed").get<std::uint64_t>()) + "," + c;
          for (const std::string& k : vary_keys) {
            const json& p = r.at("params").contains(k) ? r["params"][k] : json(nullptr);
            row += "," + (p.is_string() ? p.get<std::string>() : p.dump());
          }
          row += std::string(",") + (div ? "true" : "false");
          for (const std::string& name : metric_names) {
            const json& v = m.contains(name) ? m[name] : json(nullptr);
            row += "," + (v.is_number() ? v.dump() : std::string());
            if (!div && v.is_number()) vals[c][name].emplace_back(v.get<double>(), run);
          }
          row += "\n";
          csv.write(row);
          if (env_points > 1 && run - begin < kEnvelopeRunCap && r.contains("envelope") && r["envelope"].contains(c)) {
            const json& e = r["envelope"][c];
            auto& cols = env[c];
            if (cols.empty()) cols.resize(e.size());
            for (std::size_t j = 0; j < e.size() && j < cols.size(); ++j)
              if (e[j].is_number()) cols[j].push_back(e[j].get<float>());
            env_t1 = r.at("envelope_t_s").at(1).get<double>();
          }
        }
      } catch (const json::exception& e) {
        throw SweepError(results + ":" + std::to_string(lineno) + ": not a sweep record (" + e.what() + ")");
      }
    }
    csv.close();
  }
  json summary;
  summary["provenance"] = prov;
  summary["sweep"] = man["name"];
  summary["hash"] = man["hash"];
  summary["runs"] = count;
  summary["failed_runs"] = failed.size();
  json cj = json::object();
  std::map<std::string, std::map<std::string, Stat>> stats;
  for (const std::string& c : ctrl_names) {
    for (const std::string& m : metric_names) stats[c][m] = statistics(vals[c][m]);
    for (const auto& [m, st] : stats[c]) params_of[st.worst_run] = nullptr;
  }
  for (std::uint64_t r : [&] {
         std::vector<std::uint64_t> v;
         for (const auto& [c, d] : diverged)
           for (std::size_t i = 0; i < d.size() && i < 5; ++i) v.push_back(d[i]);
         return v;
       }())
    params_of[r] = nullptr;
  {
    io::InputFile in(results, io::kSweepJournal);
    std::string line;
    while (in.read_line(line)) {
      if (line.empty()) continue;
      const json r = io::parse_json(line, results, static_cast<long long>(in.line_number()));
      if (!r.is_object() || !r.contains("run") || !r["run"].is_number_unsigned()) continue;
      const auto run = r["run"].get<std::uint64_t>();
      auto it = params_of.find(run);
      if (it != params_of.end() && r.contains("params")) it->second = r["params"];
    }
  }
  for (const std::string& c : ctrl_names) {
    json cm = json::object();
    for (const std::string& m : metric_names) {
      const Stat& s = stats[c][m];
      if (s.n == 0) continue;
      cm[m] = {{"n", s.n},
               {"mean", s.mean},
               {"std", s.std},
               {"p5", s.p5},
               {"p50", s.p50},
               {"p95", s.p95},
               {"min", s.min},
               {"worst", s.worst},
               {"worst_run", s.worst_run},
               {"worst_params", params_of[s.worst_run]}};
    }
    json dj = json::array();
    for (std::uint64_t r : diverged[c]) dj.push_back(r);
    json nj = json::array();
    for (std::uint64_t r : non_finite[c]) nj.push_back(r);
    cj[c] = {{"diverged_runs", dj}, {"non_finite_runs", nj}, {"metrics", cm}};
  }
  summary["controllers"] = cj;
  out.write_file("summary.json", summary.dump(2) + "\n");

  // summary.md
  std::ostringstream md;
  md << "# Sweep `" << man["name"].get<std::string>() << "`\n\n"
     << provenance_markdown(summary["provenance"]) << "\n"
     << count << " runs (" << man["mode"].get<std::string>() << ", seed " << man["seed"].get<std::uint64_t>()
     << ") of `" << man["scenario"].get<std::string>() << "`";
  if (!vary_keys.empty()) {
    md << ", varying";
    for (std::size_t i = 0; i < vary_keys.size(); ++i) md << (i ? ", `" : " `") << vary_keys[i] << "`";
  }
  md << ".\n";
  if (!man["set"].empty()) {
    md << "Fixed:";
    for (const auto& s : man["set"]) md << " `" << s.get<std::string>() << "`";
    md << ".\n";
  }
  md << "\nStatistics over the runs that did not diverge; std is the sample standard deviation,"
        " percentiles interpolate linearly between ranks, worst is the largest value.\n";
  if (!failed.empty()) {
    md << "\n**" << failed.size() << " runs had an invalid sampled scenario**, first: run " << failed.front().first
       << ": " << failed.front().second << "\n";
  }
  for (const std::string& c : ctrl_names) {
    md << "\n## " << c << "\n\n";
    md << "Diverged: " << diverged[c].size() << " of " << (count - failed.size()) << " runs";
    for (std::size_t i = 0; i < diverged[c].size() && i < 5; ++i)
      md << (i ? "; " : " (") << "run " << diverged[c][i] << ": " << param_text(params_of[diverged[c][i]]);
    md << (diverged[c].empty() ? "" : ")") << ".\n\n";
    if (!non_finite[c].empty()) {
      md << "Non-finite (a NaN or infinite reference, surface, command or observer value stopped the run): "
         << non_finite[c].size() << " of the " << diverged[c].size() << " failed runs";
      for (std::size_t i = 0; i < non_finite[c].size() && i < 5; ++i)
        md << (i ? "; " : " (") << "run " << non_finite[c][i] << ": " << non_finite_text[non_finite[c][i]];
      md << ").\n\n";
    }
    md << "| metric | mean | std | p5 | p50 | p95 | worst | worst run |\n|---|---|---|---|---|---|---|---|\n";
    for (const std::string& m : metric_names) {
      const Stat& s = stats[c][m];
      if (s.n == 0) continue;
      md << "| `" << m << "` | " << g4(s.mean) << " | " << g4(s.std) << " | " << g4(s.p5) << " | " << g4(s.p50) << " | "
         << g4(s.p95) << " | " << g4(s.worst) << " | " << s.worst_run << ": " << param_text(params_of[s.worst_run])
         << " |\n";
    }
  }
  out.write_file("summary.md", md.str());

  if (figures && count > 0) {
    if (!have_gnuplot()) {
      std::fprintf(stderr, "eostab sweep: gnuplot not found, figures skipped (apt-get install gnuplot-nox)\n");
      return summary;
    }
    const fs::path fig = "figures";
    // The figures are built here and rendered by gnuplot afterwards, on all cores.
    std::vector<std::pair<Figure, std::string>> queue;
    std::vector<std::string> wanted = man["metrics"].get<std::vector<std::string>>();
    if (wanted.empty()) wanted = metric_names;
    for (const std::string& c : ctrl_names) {
      for (const std::string& m : wanted) {
        std::vector<std::pair<double, std::uint64_t>>& v = vals[c][m];
        if (v.empty()) continue;
        std::vector<double> x;
        for (const auto& [a, r] : v) x.push_back(a);
        std::sort(x.begin(), x.end());
        const std::size_t bins = std::clamp<std::size_t>(
            static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(x.size())))), 5, 40);
        const double lo = x.front();
        const double hi = x.back() > lo ? x.back() : lo + (lo != 0 ? std::fabs(lo) * 1e-6 : 1e-12);
        const double w = (hi - lo) / static_cast<double>(bins);
        std::vector<double> cx(bins), cy(bins, 0.0);
        for (std::size_t b = 0; b < bins; ++b) cx[b] = lo + (static_cast<double>(b) + 0.5) * w;
        for (double a : x) cy[std::min(bins - 1, static_cast<std::size_t>((a - lo) / w))] += 1.0;
        Figure f;
        f.title = man["name"].get<std::string>() + ": " + c + ", " + m + " (" + std::to_string(x.size()) + " runs)";
        f.xlabel = m;
        f.ylabel = "runs";
        f.series.push_back({c, cx, cy, "boxes fs solid 0.5 lc rgb '#4060a0'"});
        queue.emplace_back(std::move(f), (fig / ("hist_" + c + "_" + m)).string());
      }
    }
    // Envelope: the p5-p95 band and the median of e(t), per controller and together.
    Figure all;
    all.title = man["name"].get<std::string>() + ": tracking error envelope (p5-p95 band, median)";
    all.xlabel = "time t [s]";
    all.ylabel = "error e = θ - θ_d [rad]";
    const char* colors[] = {"#d04040", "#4060c0", "#30a050", "#a050c0", "#c08020"};
    std::size_t ci = 0;
    for (const std::string& c : ctrl_names) {
      auto& cols = env[c];
      if (cols.empty()) continue;
      std::vector<double> t, p5, p50, p95;
      for (std::size_t j = 0; j < cols.size(); ++j) {
        std::vector<double> x(cols[j].begin(), cols[j].end());
        if (x.empty()) continue;
        std::sort(x.begin(), x.end());
        t.push_back(env_t1 * static_cast<double>(j) / static_cast<double>(cols.size() - 1));
        p5.push_back(percentile(x, 5));
        p50.push_back(percentile(x, 50));
        p95.push_back(percentile(x, 95));
      }
      // The band as one closed polygon: p95 forward, p5 backward.
      std::vector<double> bx(t), by(p95);
      for (std::size_t j = t.size(); j-- > 0;) {
        bx.push_back(t[j]);
        by.push_back(p5[j]);
      }
      const std::string col = colors[ci++ % 5];
      const Series band{c + " p5-p95", bx, by, "filledcurves closed fs transparent solid 0.25 lc rgb '" + col + "'"};
      const Series med{c + " median", t, p50, "lines lw 2 lc rgb '" + col + "'"};
      Figure f;
      f.title = man["name"].get<std::string>() + ": " + c + " tracking error envelope";
      f.xlabel = all.xlabel;
      f.ylabel = all.ylabel;
      f.series = {band, med};
      queue.emplace_back(std::move(f), (fig / ("envelope_" + c)).string());
      all.series.push_back(band);
      all.series.push_back(med);
    }
    if (!all.series.empty()) queue.emplace_back(all, (fig / "envelope").string());
    // The same band after the transient window, where the steady-state error lives.
    const double t0 = man.value("transient_s", 0.0);
    if (!all.series.empty() && t0 > 0) {
      Figure steady = all;
      steady.title = man["name"].get<std::string>() + ": tracking error envelope after t = " + g4(t0) + " s";
      for (Series& se : steady.series) {
        Series kept{se.title, {}, {}, se.style};
        for (std::size_t j = 0; j < se.x.size(); ++j)
          if (se.x[j] >= t0) {
            kept.x.push_back(se.x[j]);
            kept.y.push_back(se.y[j]);
          }
        se = std::move(kept);
      }
      // Runs shorter than the transient window have no steady state to draw.
      const bool any = std::any_of(steady.series.begin(), steady.series.end(),
                                   [](const Series& se) { return !se.x.empty(); });
      if (any) queue.emplace_back(std::move(steady), (fig / "envelope_steady").string());
    }
    render_figures(queue, out);
  }
  return summary;
}

json summarize(const json& man, const std::string& out_dir, bool figures) {
  io::OutputTransaction tx(out_dir);
  const json summary = summarize(man, (fs::path(tx.target_path()) / "results.jsonl").string(), tx, figures);
  tx.commit();
  return summary;
}

}  // namespace eostab::sweep

namespace eostab::sweep::detail {

io::Estimate summary_estimate(const SweepSpec& spec, std::uint64_t runs, bool figures) {
  io::Estimate e;
  const std::uint64_t controllers = spec.controllers.size();
  const std::uint64_t metrics = metric_names().size();
  // The statistics hold a (value, run) pair of 16 bytes per run, controller and
  // metric (x2 for vector growth); the envelope a float per point of the first
  // 20,000 runs (x2).
  const std::uint64_t pairs = io::sat_mul(io::sat_mul(runs, controllers), metrics);
  const std::uint64_t envelope =
      io::sat_mul(io::sat_mul(std::min<std::uint64_t>(runs, 20000), controllers), spec.envelope_points);
  e.memory_bytes = io::sat_add(io::sat_mul(pairs, 32), io::sat_mul(envelope, 8));
  e.memory_what = "memory for the summary of " + io::count_text(runs) + " runs";
  e.memory_remedy = "split the sweep with --shard I/N, or lower envelope_points";
  const std::uint64_t csv = io::sat_mul(io::sat_mul(runs, controllers), csv_row_bytes_bound(spec));
  const std::uint64_t plotted = spec.metrics.empty() ? metrics : spec.metrics.size();
  const std::uint64_t figure_files = figures ? 2 * (controllers * plotted + controllers + 2) : 0;
  e.disk_bytes = io::sat_add(io::sat_add(csv, io::kMiB), io::sat_mul(figure_files, io::kFigureFileBytes));
  e.disk_what = "results.csv, the summary" + std::string(figures ? " and " + std::to_string(figure_files) + " figure files" : "");
  e.disk_remedy = "split the sweep with --shard I/N";
  return e;
}

}  // namespace eostab::sweep::detail
