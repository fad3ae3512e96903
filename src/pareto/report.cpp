// eostab pareto: pareto.json, pareto.csv, the figures and the verdicts.
#include "eostab/pareto/report.hpp"

#include <charconv>
#include <cstdio>
#include <algorithm>
#include <map>
#include <set>

#include "eostab/tune/objective.hpp"
#include "eostab/io/text.hpp"

namespace eostab::pareto {

namespace {

using nlohmann::json;

using io::shortest_text;
std::string g(double v, const char* f = "%.3g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string values_text(const std::vector<tune::Parameter>& params, const std::vector<double>& values) {
  std::string s;
  for (std::size_t i = 0; i < params.size() && i < values.size(); ++i) {
    if (i > 0) s += ';';
    s += params[i].key;
    s += '=';
    s += shortest_text(values[i]);
  }
  return s;
}

std::vector<EffortKind> kinds_of(const ParetoResult& r) {
  std::vector<EffortKind> k;
  for (const Front& f : r.fronts)
    if (std::find(k.begin(), k.end(), f.kind) == k.end()) k.push_back(f.kind);
  return k;
}

const Shipped* shipped_of(const ParetoResult& r, const std::string& name) {
  for (const Shipped& s : r.shipped)
    if (s.controller == name) return &s;
  return nullptr;
}

}  // namespace

json pareto_json(const ParetoProblem& problem, const ParetoOptions& options, const ParetoResult& r) {
  json j;
  j["scenario"] = r.scenario;
  j["source"] = problem.scenario_source;
  j["overrides"] = problem.overrides;
  j["objective"] = r.objective;
  j["options"] = {{"seed", options.seed},
                  {"evaluations_per_point", options.evaluations},
                  {"half_budget", options.evaluations / 2},
                  {"converged_relative", kConvergedRelative},
                  {"starts", options.starts},
                  {"jobs", options.jobs}};
  j["evaluations"] = r.evaluations;
  j["simulations"] = r.simulations;
  j["seconds"] = r.seconds;
  j["cancelled"] = r.cancelled;
  j["added_laws"] = r.added_laws;
  {
    std::size_t points = 0, conv = 0;
    for (const Front& f : r.fronts)
      for (const Point& p : f.points) {
        ++points;
        conv += p.converged ? 1 : 0;
      }
    j["converged_points"] = conv;
    j["points"] = points;
  }
  j["shipped"] = json::array();
  for (const Shipped& s : r.shipped)
    j["shipped"].push_back({{"controller", s.controller},
                            {"type", s.type},
                            {"values", s.values},
                            {"objective", s.objective ? json(*s.objective) : json(nullptr)},
                            {"metrics", s.metrics}});
  j["fronts"] = json::array();
  for (const Front& f : r.fronts) {
    json x;
    x["controller"] = f.controller;
    x["type"] = f.type;
    x["effort"] = effort_name(f.kind);
    x["metric"] = effort_metric(f.kind);
    x["parameters"] = json::array();
    for (const tune::Parameter& p : f.parameters)
      x["parameters"].push_back(
          {{"key", p.key}, {"low", p.low}, {"high", p.high}, {"scale", p.scale == tune::Scale::kLog ? "log" : "linear"}});
    x["points"] = json::array();
    for (const Point& p : f.points)
      x["points"].push_back({{"bound", p.bound},
                             {"status", tune::status_name(p.status)},
                             {"feasible", p.feasible},
                             {"carried", p.carried},
                             {"values", p.values},
                             {"overrides", p.overrides},
                             {"objective", p.feasible ? json(p.objective) : json(nullptr)},
                             {"effort", p.feasible ? json(p.effort) : json(nullptr)},
                             {"evaluations", p.evaluations},
                             {"half_objective", p.half_objective ? json(*p.half_objective) : json(nullptr)},
                             {"half_evaluations", p.half_evaluations},
                             {"converged", p.converged},
                             {"metrics", p.metrics}});
    j["fronts"].push_back(x);
  }
  json c;
  c["inclusions"] = json::array();
  for (const Inclusion& inc : kInclusions) {
    json fixed = json::object();
    for (const KeyValue& kv : inc.fixed) fixed[kv.key] = kv.value;
    c["inclusions"].push_back({{"law", inc.law}, {"contains", inc.contained}, {"fixed", fixed}, {"why", inc.why}});
  }
  c["checks"] = json::array();
  bool holds = true;
  for (const ContainmentCheck& k : r.containment) {
    holds = holds && k.holds;
    const auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
    c["checks"].push_back({{"law", k.law},
                           {"contained", k.contained},
                           {"effort", effort_name(k.kind)},
                           {"bound", k.bound},
                           {"exact", k.exact},
                           {"note", k.note},
                           {"law_objective", opt(k.law_objective)},
                           {"contained_objective", opt(k.contained_objective)},
                           {"mapped_objective", opt(k.mapped_objective)},
                           {"holds", k.holds}});
  }
  c["holds"] = holds;
  j["containment"] = c;
  return j;
}

std::string pareto_csv(const ParetoResult& r) {
  const std::vector<std::string>& names = tune::metric_names();
  std::string s =
      "controller,type,effort,metric,bound,feasible,carried,objective,effort_value,evaluations,half_objective,"
      "converged,values";
  for (const std::string& n : names) s += "," + n;
  s += "\n";
  for (const Front& f : r.fronts)
    for (const Point& p : f.points) {
      s += f.controller + "," + f.type + "," + effort_name(f.kind) + "," + effort_metric(f.kind) + "," +
           shortest_text(p.bound) + "," + (p.feasible ? "true" : "false") + "," + (p.carried ? "true" : "false") + "," +
           (p.feasible ? shortest_text(p.objective) : "") + "," + (p.feasible ? shortest_text(p.effort) : "") + "," +
           std::to_string(p.evaluations) + "," + (p.half_objective ? shortest_text(*p.half_objective) : "") + "," +
           (p.converged ? "true" : "false") + "," + values_text(f.parameters, p.values);
      for (const std::string& n : names) {
        s += ",";
        if (p.metrics.is_object() && p.metrics.contains(n) && p.metrics[n].is_number())
          s += shortest_text(p.metrics[n].get<double>());
      }
      s += "\n";
    }
  return s;
}

Figure front_figure(const ParetoResult& r, EffortKind kind) {
  Figure fig;
  fig.title = r.scenario + ": " + r.objective + " at equal " + effort_name(kind) + " effort";
  fig.xlabel = effort_label(kind);
  fig.ylabel = r.objective + " [s]";
  fig.empty_note = "no feasible point at any bound, and no shipped point with a defined " + r.objective;
  for (const Front& f : r.fronts) {
    if (f.kind != kind) continue;
    Series s;
    s.title = f.controller + " (tuned)";
    s.style = "linespoints";
    for (const Point& p : f.points)
      if (p.feasible) {
        s.x.push_back(p.effort);
        s.y.push_back(p.objective);
      }
    if (!s.x.empty()) fig.series.push_back(s);
    const Shipped* sh = shipped_of(r, f.controller);
    const char* metric = effort_metric(kind);
    if (sh != nullptr && sh->objective && sh->metrics.contains(metric) && sh->metrics[metric].is_number()) {
      Series m;
      m.title = f.controller + " shipped";
      m.style = "points pt 7 ps 1.6";
      m.x.push_back(sh->metrics[metric].get<double>());
      m.y.push_back(*sh->objective);
      fig.series.push_back(m);
    }
  }
  return fig;
}

std::string verdict_markdown(const ParetoResult& r, int level) {
  const std::string h(static_cast<std::size_t>(level), '#');
  std::string md;
  for (EffortKind kind : kinds_of(r)) {
    std::vector<const Front*> fr;
    for (const Front& f : r.fronts)
      if (f.kind == kind) fr.push_back(&f);
    md += h + " At equal " + effort_name(kind) + " (`" + effort_metric(kind) + "` <= bound)\n\n";
    md += "| bound |";
    for (const Front* f : fr) md += " " + f->controller + " |";
    md += " fastest |\n|---|";
    for (std::size_t i = 0; i < fr.size(); ++i) md += "---|";
    md += "---|\n";
    std::set<double> bounds;
    for (const Front* f : fr)
      for (const Point& p : f->points) bounds.insert(p.bound);
    std::map<std::string, int> wins;
    int cells = 0, converged_cells = 0;
    for (double b : bounds) {
      md += "| " + g(b, "%.4g") + " |";
      const Front* best = nullptr;
      double best_v = 0;
      for (const Front* f : fr) {
        const Point* p = nullptr;
        for (const Point& q : f->points)
          if (q.bound == b) p = &q;
        if (p == nullptr || !p->feasible) {
          md += " none feasible |";
          continue;
        }
        md += ' ';
        md += g(p->objective, "%.3f");
        md += " s (";
        md += g(p->effort, "%.3g");
        md += p->converged ? ") |" : ")† |";
        ++cells;
        if (p->converged) ++converged_cells;
        if (best == nullptr || p->objective < best_v) {
          best = f;
          best_v = p->objective;
        }
      }
      md += " " + (best ? best->controller : std::string("-")) + " |\n";
      if (best) ++wins[best->controller];
    }
    md += "\nShipped points: ";
    bool first = true;
    for (const Front* f : fr) {
      const Shipped* sh = shipped_of(r, f->controller);
      if (sh == nullptr) continue;
      const char* metric = effort_metric(kind);
      if (!first) md += "; ";
      md += f->controller + " " +
            (sh->objective ? g(*sh->objective, "%.3f") + " s" : std::string("undefined")) + " at " +
            (sh->metrics.contains(metric) && sh->metrics[metric].is_number() ? g(sh->metrics[metric].get<double>())
                                                                             : std::string("-"));
      first = false;
    }
    md += ". Fastest at " + std::to_string(bounds.size()) + " bounds:";
    for (const auto& [name, n] : wins) md += " " + name + " " + std::to_string(n) + ";";
    md += " Converged (the second half of the budget moved the objective by less than " +
          g(100 * kConvergedRelative, "%.3g") + " %): " + std::to_string(converged_cells) + " of " +
          std::to_string(cells) + " feasible points; † marks the others.\n\n";
  }
  return md;
}

std::string containment_markdown(const ParetoResult& r, int level) {
  const std::string h(static_cast<std::size_t>(level), '#');
  std::string md = h + " Containment: no law beaten by a law it contains\n\n";
  if (r.containment.empty()) {
    md += "No pair of the table (";
    for (const Inclusion& inc : kInclusions) md += std::string(inc.law) + " contains " + inc.contained + "; ";
    md += ") is on these fronts: nothing to check.\n\n";
    return md;
  }
  md += "| law | contains | effort | bound | law | contained | law at the contained optimum | holds |\n"
        "|---|---|---|---|---|---|---|---|\n";
  int fails = 0, inexact = 0;
  const auto cell = [](const std::optional<double>& v) { return v ? g(*v, "%.4f") + " s" : std::string("none feasible"); };
  for (const ContainmentCheck& k : r.containment) {
    fails += k.holds ? 0 : 1;
    inexact += k.exact ? 0 : 1;
    md += "| " + k.law + " | " + k.contained + " | " + effort_name(k.kind) + " | " + g(k.bound, "%.4g") + " | " +
          cell(k.law_objective) + " | " + cell(k.contained_objective) + " | " +
          (k.exact ? cell(k.mapped_objective) : "not exact: " + k.note) + " | " + (k.holds ? "yes" : "**no**") +
          " |\n";
  }
  md += "\n";
  for (const Inclusion& inc : kInclusions) md += "* " + std::string(inc.law) + " contains " + inc.contained + ": " + inc.why + ".\n";
  md += "\n" + std::string(fails == 0 ? "Containment holds" : "Containment FAILS") + " at " +
        std::to_string(r.containment.size() - static_cast<std::size_t>(fails)) + " of " +
        std::to_string(r.containment.size()) + " checks";
  if (inexact > 0) md += " (" + std::to_string(inexact) + " with an inexact start)";
  md += ": each law started from the optimum of the law it contains at the same bound.\n\n";
  return md;
}

std::string pareto_markdown(const ParetoResult& r, int level) {
  const std::string h(static_cast<std::size_t>(level), '#');
  std::string md = h + " Equal-effort fronts: `" + r.scenario + "`\n\n";
  md += "Each controller's gains tuned (`eostab tune`'s engine) to minimise `" + r.objective +
        "` under each effort bound; a cell is the optimum's " + r.objective +
        " and (its effort). Each point is two searches of half its budget, the second from the first's optimum. " +
        std::to_string(r.evaluations) + " candidates, " + std::to_string(r.simulations) + " simulations, " +
        g(r.seconds, "%.1f") + " s.";
  if (!r.added_laws.empty()) {
    md += " Added with their default parameters:";
    for (const std::string& t : r.added_laws) md += " `" + t + "`";
    md += " (scenario.toml is the scenario as tuned).";
  }
  md += "\n\n";
  md += verdict_markdown(r, level + 1);
  md += containment_markdown(r, level + 1);
  return md;
}

void add_pareto_outputs(const ParetoProblem& problem, const ParetoOptions& options, const ParetoResult& result,
                        io::OutputTransaction& tx, const std::string& rel_dir, bool figures) {
  const std::string d = rel_dir.empty() ? "" : rel_dir + "/";
  tx.write_file(d + "pareto.json", pareto_json(problem, options, result).dump(2) + "\n");
  tx.write_file(d + "pareto.csv", pareto_csv(result));
  tx.write_file(d + "pareto.md", pareto_markdown(result));
  tx.write_file(d + "scenario.toml", result.scenario_text);  // the scenario as tuned (with the added laws)
  if (figures)
    for (EffortKind k : kinds_of(result)) add_figure(front_figure(result, k), tx, d + "figures/pareto-" + effort_name(k));
}

void write_pareto_outputs(const ParetoProblem& problem, const ParetoOptions& options, const ParetoResult& result,
                          const std::string& dir, bool figures) {
  io::OutputTransaction tx(dir);
  add_pareto_outputs(problem, options, result, tx, "", figures);
  tx.commit();
}

}  // namespace eostab::pareto
