// A block of sweep runs through the batch engine (docs/batch.md): each
// controller of the block's runs is one lane set of eostab::simulate_lanes(),
// which runs what it covers in SIMD lanes and the rest on the scalar engine,
// saying why. The records are those run_record() writes.
#include <algorithm>
#include <optional>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/sim/batch.hpp"
#include "sweep_internal.hpp"

namespace eostab::sweep {

using nlohmann::json;

namespace detail {

void merge_engine_uses(std::vector<EngineUse>& total, const std::vector<EngineUse>& more) {
  for (const EngineUse& u : more) {
    bool found = false;
    for (EngineUse& t : total) {
      if (t.controller == u.controller && t.batch == u.batch && t.reason == u.reason) {
        t.runs += u.runs;
        t.first_run = std::min(t.first_run, u.first_run);
        found = true;
        break;
      }
    }
    if (!found) total.push_back(u);
  }
}

}  // namespace detail

std::vector<json> run_records(const SweepSpec& spec, std::uint64_t begin, std::uint64_t count, Engine engine,
                              BatchMath math, std::vector<EngineUse>& uses) {
  std::vector<json> recs;
  if (engine == Engine::kScalar) {
    for (std::uint64_t j = 0; j < count; ++j) {
      recs.push_back(run_record(spec, begin + j));
      if (recs.back().contains("error")) continue;
      std::vector<EngineUse> one;
      for (const std::string& c : spec.controllers) one.push_back({c, false, "--engine scalar", 1, begin + j});
      detail::merge_engine_uses(uses, one);
    }
    return recs;
  }
  std::vector<std::optional<Scenario>> scs(count);
  std::vector<json> ctrls(count, json::object()), envs(count, json::object());
  for (std::uint64_t j = 0; j < count; ++j) recs.push_back(detail::record_start(spec, begin + j, scs[j]));
  // One lane set per controller position; a sampled scenario keeps the base's controllers.
  std::size_t controllers = 0;
  for (const auto& sc : scs)
    if (sc) controllers = std::max(controllers, sc->controllers.size());
  thread_local std::vector<SimResult> results;
  thread_local ControllerRun r;
  for (std::size_t c = 0; c < controllers; ++c) {
    std::vector<BatchLane> lanes;
    std::vector<std::uint64_t> run_of;
    for (std::uint64_t j = 0; j < count; ++j) {
      if (!scs[j] || c >= scs[j]->controllers.size()) continue;
      lanes.push_back({&*scs[j], c});
      run_of.push_back(j);
    }
    const std::vector<LaneEngine> eng = simulate_lanes(lanes, results, math);
    std::vector<EngineUse> mine;
    for (std::size_t l = 0; l < lanes.size(); ++l) {
      const std::uint64_t j = run_of[l];
      const Scenario& sc = *scs[j];
      const ControllerSpec& spec_c = sc.controllers[c];
      std::swap(r.result, results[l]);  // keeps both storages for the next block
      detail::record_controller(spec, sc, spec_c, r, ctrls[j], envs[j]);
      std::swap(r.result, results[l]);
      mine.push_back({spec_c.name, eng[l].batch, eng[l].reason, 1, begin + j});
    }
    detail::merge_engine_uses(uses, mine);
  }
  for (std::uint64_t j = 0; j < count; ++j)
    if (scs[j]) detail::record_finish(spec, *scs[j], recs[j], std::move(ctrls[j]), std::move(envs[j]));
  return recs;
}

}  // namespace eostab::sweep
