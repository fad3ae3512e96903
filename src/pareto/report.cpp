// eostab pareto: pareto.json, pareto.csv, the figures and the verdicts.
#include "eostab/pareto/report.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <cstdio>
#include <algorithm>
#include <map>
#include <set>

#include "eostab/tune/objective.hpp"
#include "eostab/io/style.hpp"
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

/// {"max_abs_u_V": x, ...} of the finite entries of limits or efforts.
json effort_object(const std::array<double, 3>& v) {
  json o = json::object();
  for (EffortKind k : kEffortKinds)
    if (std::isfinite(v[static_cast<std::size_t>(k)])) o[effort_metric(k)] = v[static_cast<std::size_t>(k)];
  return o;
}

std::array<double, 3> effort_array(const json& o, double missing) {
  std::array<double, 3> v{missing, missing, missing};
  for (EffortKind k : kEffortKinds)
    if (o.is_object() && o.contains(effort_metric(k)) && o[effort_metric(k)].is_number())
      v[static_cast<std::size_t>(k)] = o[effort_metric(k)].get<double>();
  return v;
}

/// "0.2 / 0.0612 / 1.46e+03": the three efforts (peak V / RMS V / chattering V/s).
std::string efforts_text(const Efforts& e) {
  std::string t;
  for (std::size_t i = 0; i < e.size(); ++i) t += (i ? " / " : "") + (std::isfinite(e[i]) ? g(e[i]) : std::string("-"));
  return t;
}

/// The bound column: "0.4" or "0.4 V, 0.12 V, 1500 V/s".
std::string bound_cell(EffortKind kind, const Limits& l) {
  if (kind != EffortKind::kJoint) return g(l[static_cast<std::size_t>(kind)], "%.4g");
  std::string t;
  for (EffortKind k : kEffortKinds)
    t += (t.empty() ? "" : ", ") + g(l[static_cast<std::size_t>(k)], "%.4g") + " " + effort_unit(k);
  return t;
}

std::string heading_of(EffortKind kind) {
  if (kind == EffortKind::kJoint)
    return "At equal effort (peak, RMS and chattering bounded together: `max_abs_u_V`, `control_rms_V` and "
           "`u_tv_V_per_s` <= their bounds)";
  const auto shown = [](EffortKind k) { return k == EffortKind::kRms ? std::string("RMS") : std::string(effort_name(k)); };
  std::string free;
  for (EffortKind k : kEffortKinds)
    if (k != kind) free += (free.empty() ? "" : " and ") + shown(k);
  return "At equal " + shown(kind) + " (`" + effort_metric(kind) + "` <= bound; " + free +
         " free)";
}

std::optional<EffortKind> kind_named(const std::string& name) {
  for (EffortKind k : kSeriesKinds)
    if (name == effort_name(k)) return k;
  return std::nullopt;
}

std::optional<double> opt_number(const json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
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
    if (f.kind == EffortKind::kJoint) {
      x["metrics"] = json::array();
      for (EffortKind k : kEffortKinds) x["metrics"].push_back(effort_metric(k));
    }
    x["parameters"] = json::array();
    for (const tune::Parameter& p : f.parameters)
      x["parameters"].push_back(
          {{"key", p.key}, {"low", p.low}, {"high", p.high}, {"scale", p.scale == tune::Scale::kLog ? "log" : "linear"}});
    x["points"] = json::array();
    for (const Point& p : f.points)
      x["points"].push_back({{"bound", f.kind == EffortKind::kJoint ? json(bound_text(f.kind, p.limits)) : json(p.bound)},
                             {"bounds", effort_object(p.limits)},
                             {"efforts", p.metrics.is_object() ? effort_object(p.efforts) : json(nullptr)},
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
                           {"bound", k.kind == EffortKind::kJoint ? json(bound_text(k.kind, k.limits)) : json(k.bound)},
                           {"bounds", effort_object(k.limits)},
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
      "converged,values";  // bound: PEAK:RMS:TV for a joint point; every effort is also a metric column
  for (const std::string& n : names) s += "," + n;
  s += "\n";
  for (const Front& f : r.fronts)
    for (const Point& p : f.points) {
      s += f.controller + "," + f.type + "," + effort_name(f.kind) + "," + effort_metric(f.kind) + "," +
           bound_text(f.kind, p.limits) + "," + (p.feasible ? "true" : "false") + "," + (p.carried ? "true" : "false") + "," +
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
  fig.title = r.scenario + ": " + r.objective +
              (kind == EffortKind::kJoint ? std::string(" at equal effort (peak, RMS and chattering bounded)")
                                          : std::string(" at equal ") + effort_name(kind));
  fig.xlabel = effort_label(kind);
  fig.ylabel = r.objective + " [s]";
  fig.empty_note = "no feasible point at any bound, and no shipped point with a defined " + r.objective;
  for (const Front& f : r.fronts) {
    if (f.kind != kind) continue;
    Series s;
    s.title = f.controller + " (tuned)";
    s.style = io::gnuplot_style(f.controller, "linespoints lw 2 pt 7 ps 0.8");
    for (const Point& p : f.points)
      if (p.feasible) {
        s.x.push_back(p.effort);
        s.y.push_back(p.objective);
      }
    if (!s.x.empty()) fig.series.push_back(s);
    const Shipped* sh = shipped_of(r, f.controller);
    const char* metric = effort_metric(kind == EffortKind::kJoint ? EffortKind::kPeak : kind);
    if (sh != nullptr && sh->objective && sh->metrics.contains(metric) && sh->metrics[metric].is_number()) {
      Series m;
      m.title = f.controller + " shipped";
      m.style = io::gnuplot_style(f.controller, "points pt 5 ps 1.6");  // its colour, a square
      m.x.push_back(sh->metrics[metric].get<double>());
      m.y.push_back(*sh->objective);
      fig.series.push_back(m);
    }
  }
  return fig;
}

namespace {

/// Each pair of laws at equal effort: at how many bounds of the joint series
/// each is faster, over all bounds where both are feasible and over those
/// where both points are converged (the verdicts more search would not move).
std::string pairs_markdown(const std::vector<const Front*>& fr, const std::vector<Limits>& bounds) {
  std::string md =
      "Pairs at equal effort (the joint series): at how many bounds each law of a pair is faster, where both are "
      "feasible, and where both points are also converged.\n\n"
      "| first | second | both feasible | first faster | second faster | both converged | first faster | second "
      "faster |\n|---|---|---|---|---|---|---|---|\n";
  const auto at = [](const Front* f, const Limits& b) -> const Point* {
    for (const Point& q : f->points)
      if (q.limits == b && q.feasible) return &q;
    return nullptr;
  };
  for (std::size_t i = 0; i < fr.size(); ++i)
    for (std::size_t k = i + 1; k < fr.size(); ++k) {
      int both = 0, first = 0, second = 0, conv = 0, conv_first = 0, conv_second = 0;
      for (const Limits& b : bounds) {
        const Point* p = at(fr[i], b);
        const Point* q = at(fr[k], b);
        if (p == nullptr || q == nullptr) continue;
        ++both;
        first += p->objective < q->objective ? 1 : 0;
        second += q->objective < p->objective ? 1 : 0;
        if (!p->converged || !q->converged) continue;
        ++conv;
        conv_first += p->objective < q->objective ? 1 : 0;
        conv_second += q->objective < p->objective ? 1 : 0;
      }
      md += "| " + fr[i]->controller + " | " + fr[k]->controller + " | " + std::to_string(both) + " | " +
            std::to_string(first) + " | " + std::to_string(second) + " | " + std::to_string(conv) + " | " +
            std::to_string(conv_first) + " | " + std::to_string(conv_second) + " |\n";
    }
  return md + "\n";
}

}  // namespace

std::string verdict_markdown(const ParetoResult& r, int level) {
  const std::string h(static_cast<std::size_t>(level), '#');
  std::string md;
  for (EffortKind kind : kinds_of(r)) {
    std::vector<const Front*> fr;
    for (const Front& f : r.fronts)
      if (f.kind == kind) fr.push_back(&f);
    md += h + " " + heading_of(kind) + "\n\n";
    md += kind == EffortKind::kJoint ? "| bound (peak, RMS, chattering) |" : "| bound |";
    for (const Front* f : fr) md += " " + f->controller + " |";
    md += " fastest |\n|---|";
    for (std::size_t i = 0; i < fr.size(); ++i) md += "---|";
    md += "---|\n";
    std::vector<Limits> bounds;  // in the series' order (every front of a kind runs the same series)
    for (const Front* f : fr)
      for (const Point& p : f->points)
        if (std::find(bounds.begin(), bounds.end(), p.limits) == bounds.end()) bounds.push_back(p.limits);
    std::sort(bounds.begin(), bounds.end());
    std::map<std::string, int> wins;
    int cells = 0, converged_cells = 0, decided = 0;
    for (const Limits& b : bounds) {
      md += "| " + bound_cell(kind, b) + " |";
      const Front* best = nullptr;
      double best_v = 0;
      bool best_converged = false;
      for (const Front* f : fr) {
        const Point* p = nullptr;
        for (const Point& q : f->points)
          if (q.limits == b) p = &q;
        if (p == nullptr || !p->feasible) {
          md += " none feasible |";
          continue;
        }
        md += ' ';
        md += g(p->objective, "%.3f");
        md += " s (";
        md += efforts_text(p->efforts);
        md += p->converged ? ") |" : ")† |";
        ++cells;
        if (p->converged) ++converged_cells;
        if (best == nullptr || p->objective < best_v) {
          best = f;
          best_v = p->objective;
          best_converged = p->converged;
        }
      }
      md += ' ';
      md += best != nullptr ? best->controller : std::string("-");
      if (best != nullptr && !best_converged) md += "†";
      md += " |\n";
      if (best) ++wins[best->controller];
      if (best && best_converged) ++decided;
    }
    md += "\nShipped points (peak V / RMS V / chattering V/s): ";
    bool first = true;
    for (const Front* f : fr) {
      const Shipped* sh = shipped_of(r, f->controller);
      if (sh == nullptr) continue;
      if (!first) md += "; ";
      md += f->controller + " " + (sh->objective ? g(*sh->objective, "%.3f") + " s" : std::string("undefined")) +
            " at " + efforts_text(efforts_of(sh->metrics));
      first = false;
    }
    md += ". Fastest at " + std::to_string(bounds.size()) + " bounds:";
    for (const auto& [name, n] : wins) md += " " + name + " " + std::to_string(n) + ";";
    md += " with a converged winner at " + std::to_string(decided) + ". Converged (the second half of the budget "
          "moved the objective by less than " +
          g(100 * kConvergedRelative, "%.3g") + " %): " + std::to_string(converged_cells) + " of " +
          std::to_string(cells) + " feasible points; † marks the others.\n\n";
    if (kind == EffortKind::kJoint && fr.size() >= 2) md += pairs_markdown(fr, bounds);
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
    md += "| " + k.law + " | " + k.contained + " | " + effort_name(k.kind) + " | " + bound_cell(k.kind, k.limits) + " | " +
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
  std::string md = h + " Fronts at bounded effort: `" + r.scenario + "`\n\n";
  md += "Each controller's gains tuned (`eostab tune`'s engine) to minimise `" + r.objective +
        "` under each effort bound; a cell is the optimum's " + r.objective +
        " and (its three efforts: peak |u| V / RMS u V / chattering V/s). A series bounds one effort and leaves the "
        "others free, except the joint series, which bounds all three: only there is the effort equal. Each point is two searches of half its budget, the second from the first's optimum. " +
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

ParetoResult result_from_json(const json& j) {
  const auto fail = [](const std::string& what) { throw ParetoError("pareto.json: " + what); };
  if (!j.is_object() || !j.contains("fronts") || !j["fronts"].is_array()) fail("expected an object with \"fronts\"");
  ParetoResult r;
  try {
    r.scenario = j.at("scenario").get<std::string>();
    r.scenario_text.clear();
    r.objective = j.at("objective").get<std::string>();
    r.added_laws = j.value("added_laws", std::vector<std::string>{});
    r.evaluations = j.at("evaluations").get<std::size_t>();
    r.simulations = j.at("simulations").get<std::size_t>();
    r.seconds = j.at("seconds").get<double>();
    r.cancelled = j.value("cancelled", false);
    for (const json& x : j.at("shipped")) {
      Shipped sh;
      sh.controller = x.at("controller").get<std::string>();
      sh.type = x.at("type").get<std::string>();
      sh.values = x.at("values").get<std::vector<double>>();
      sh.objective = opt_number(x.at("objective"));
      sh.metrics = x.at("metrics");
      r.shipped.push_back(std::move(sh));
    }
    for (const json& x : j.at("fronts")) {
      Front f;
      f.controller = x.at("controller").get<std::string>();
      f.type = x.at("type").get<std::string>();
      const std::optional<EffortKind> kind = kind_named(x.at("effort").get<std::string>());
      if (!kind) fail("front " + f.controller + ": unknown effort " + x.at("effort").dump());
      f.kind = *kind;
      for (const json& q : x.at("parameters")) {
        tune::Parameter par;
        par.key = q.at("key").get<std::string>();
        par.low = q.at("low").get<double>();
        par.high = q.at("high").get<double>();
        par.scale = q.at("scale").get<std::string>() == "log" ? tune::Scale::kLog : tune::Scale::kLinear;
        f.parameters.push_back(par);
      }
      for (const json& q : x.at("points")) {
        Point p;
        p.limits = effort_array(q.at("bounds"), std::numeric_limits<double>::infinity());
        p.bound = f.kind == EffortKind::kJoint ? p.limits[0] : q.at("bound").get<double>();
        const std::string status = q.at("status").get<std::string>();
        for (tune::Status st : {tune::Status::kFeasible, tune::Status::kInfeasible, tune::Status::kNoValid})
          if (status == tune::status_name(st)) p.status = st;
        p.feasible = q.at("feasible").get<bool>();
        p.carried = q.at("carried").get<bool>();
        p.values = q.at("values").get<std::vector<double>>();
        p.overrides = q.at("overrides").get<std::vector<std::string>>();
        p.objective = opt_number(q.at("objective")).value_or(0.0);
        p.effort = opt_number(q.at("effort")).value_or(0.0);
        p.evaluations = q.at("evaluations").get<std::size_t>();
        p.half_objective = opt_number(q.at("half_objective"));
        p.half_evaluations = q.at("half_evaluations").get<std::size_t>();
        p.converged = q.at("converged").get<bool>();
        p.metrics = q.at("metrics");
        p.efforts = efforts_of(p.metrics);
        f.points.push_back(std::move(p));
      }
      r.fronts.push_back(std::move(f));
    }
    if (j.contains("containment"))
      for (const json& x : j["containment"].at("checks")) {
        ContainmentCheck k;
        k.law = x.at("law").get<std::string>();
        k.contained = x.at("contained").get<std::string>();
        const std::optional<EffortKind> kind = kind_named(x.at("effort").get<std::string>());
        if (!kind) fail("containment check: unknown effort " + x.at("effort").dump());
        k.kind = *kind;
        k.limits = effort_array(x.at("bounds"), std::numeric_limits<double>::infinity());
        k.bound = k.kind == EffortKind::kJoint ? k.limits[0] : x.at("bound").get<double>();
        k.exact = x.at("exact").get<bool>();
        k.note = x.at("note").get<std::string>();
        k.law_objective = opt_number(x.at("law_objective"));
        k.contained_objective = opt_number(x.at("contained_objective"));
        k.mapped_objective = opt_number(x.at("mapped_objective"));
        k.holds = x.at("holds").get<bool>();
        for (const Front& f : r.fronts) {
          if (f.controller == k.law) k.law_type = f.type;
          if (f.controller == k.contained) k.contained_type = f.type;
        }
        r.containment.push_back(std::move(k));
      }
  } catch (const json::exception& e) {
    fail(std::string("not a pareto.json of this version (") + e.what() + ")");
  }
  return r;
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
