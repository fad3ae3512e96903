// eostab pareto: the fronts as data (pareto.json, pareto.csv), as figures (one
// per effort kind: the time metric against the effort, one curve per
// controller, the shipped points marked) and as Markdown (pareto.md).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/pareto/pareto.hpp"

namespace eostab::pareto {

[[nodiscard]] nlohmann::json pareto_json(const ParetoProblem& problem, const ParetoOptions& options,
                                         const ParetoResult& result);
/// One row per front point: controller, type, effort, metric, bound, feasible,
/// carried, objective, effort value, evaluations, the tuned values (KEY=VALUE;...)
/// and every metric of the optimum's run.
[[nodiscard]] std::string pareto_csv(const ParetoResult& result);
[[nodiscard]] Figure front_figure(const ParetoResult& result, EffortKind kind);
/// A ParetoResult read back from pareto_json()'s output (what the Markdown
/// needs: plan counts, shipped points, fronts, containment; not the scenario
/// text). pareto_markdown(result_from_json(pareto_json(..., r))) ==
/// pareto_markdown(r). Throws ParetoError on a file of another shape.
[[nodiscard]] ParetoResult result_from_json(const nlohmann::json& j);
/// The whole Markdown page: plan, verdicts, fronts.
[[nodiscard]] std::string pareto_markdown(const ParetoResult& result, int heading_level = 1);

/// Adds pareto.json, pareto.csv, pareto.md and (with `figures`)
/// figures/pareto-KIND.{png,svg} under `rel_dir` of an open transaction.
void add_pareto_outputs(const ParetoProblem& problem, const ParetoOptions& options, const ParetoResult& result,
                        io::OutputTransaction& tx, const std::string& rel_dir, bool figures);

/// The same in one transaction on `dir`, committed. Throws OutputError.
void write_pareto_outputs(const ParetoProblem& problem, const ParetoOptions& options, const ParetoResult& result,
                          const std::string& dir, bool figures);

}  // namespace eostab::pareto
