// eostab Python bindings, pareto area: the bounded-effort fronts of
// `eostab pareto` (app/cmd_pareto.cpp), the same library entry points with
// its options as keyword arguments; the GIL released, Ctrl-C through the
// engine's cancel hook. And the controllers' line styles of every figure
// (include/eostab/io/style.hpp), for eostab.plot.
#include <atomic>
#include <chrono>
#include <cmath>

#include "common.hpp"
#include "eostab/io/number_list.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/style.hpp"
#include "eostab/pareto/pareto.hpp"
#include "eostab/pareto/report.hpp"
#include "sim.hpp"

namespace eostab::python {

namespace {

struct ParetoData {
  pareto::ParetoProblem problem;
  pareto::ParetoOptions options;
  pareto::ParetoResult result;
};

struct PyPareto {
  std::shared_ptr<const ParetoData> data;
};

/// The messages of pareto's own checks name the CLI's flags; the Python arguments instead.
std::string pareto_message(std::string text) {
  return flags_as_arguments(std::move(text), {{"--peak", "peak_V"},
                                              {"--rms", "rms_V"},
                                              {"--chattering", "chattering_V_s"},
                                              {"--joint", "joint"},
                                              {"--controller", "controllers"},
                                              {"--param", "params"},
                                              {"--add-law", "add_laws"},
                                              {"--evaluations", "evaluations"},
                                              {"--starts", "starts"},
                                              {"--objective", "objective"},
                                              {"--seed", "seed"}});
}

std::vector<double> bounds_arg(py::handle v, pareto::EffortKind k, const char* arg) {
  std::string text;
  for (double b : real_vector(v, arg)) {
    if (!text.empty()) text.push_back(',');
    text.append(num(b));
  }
  if (text.empty()) throw py::value_error(std::string(arg) + ": expected a list of bounds, e.g. [0.2, 0.3]; got an empty one");
  (void)k;
  return io::parse_number_list(arg, text, 1e-12, 1e12, 32);  // the CLI's check of the list
}

PyPareto pareto_py(py::handle scenario, const std::string& objective, py::handle peak_V, py::handle rms_V,
                   py::handle chattering_V_s, py::handle joint, py::handle controllers, py::handle params,
                   py::handle add_laws, std::uint64_t seed, std::size_t evaluations, unsigned starts, py::handle set,
                   int jobs, py::handle out, bool figures, py::handle progress) {
  check_progress(progress);
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  auto data = std::make_shared<ParetoData>();
  const PyScenario sc = scenario_with_set(scenario, set);
  pareto::ParetoProblem& pb = data->problem;
  pareto::ParetoOptions& opt = data->options;
  try {
    pb.scenario_text = sc.text;
    pb.scenario_source = sc.source;
    pb.overrides = sc.overrides;
    pb.objective = objective;
    if (!controllers.is_none())
      pb.controllers = PyUnicode_Check(controllers.ptr()) ? std::vector<std::string>{controllers.cast<std::string>()}
                                                          : controllers.cast<std::vector<std::string>>();
    if (add_laws.is_none()) {
      for (const char* t : pareto::kDefaultAddedLaws) pb.add_laws.emplace_back(t);
    } else {
      pb.add_laws = PyUnicode_Check(add_laws.ptr()) ? std::vector<std::string>{add_laws.cast<std::string>()}
                                                    : add_laws.cast<std::vector<std::string>>();
    }
    // As the CLI: with none of the series given, all four with their defaults; with some, only those.
    const py::handle lists[] = {peak_V, rms_V, chattering_V_s};
    const char* names[] = {"peak_V", "rms_V", "chattering_V_s"};
    const bool any = !peak_V.is_none() || !rms_V.is_none() || !chattering_V_s.is_none() || !joint.is_none();
    for (pareto::EffortKind k : pareto::kEffortKinds) {
      const int i = static_cast<int>(k);
      if (any && lists[i].is_none()) continue;
      pb.bounds[k] = lists[i].is_none() ? pareto::default_bounds(k) : bounds_arg(lists[i], k, names[i]);
    }
    if (!any) pb.joint = pareto::default_joint_bounds();
    if (!joint.is_none())
      for (py::handle j : joint) {
        if (PyUnicode_Check(j.ptr())) {
          pb.joint.push_back(pareto::parse_joint(j.cast<std::string>()));
        } else {
          const std::vector<double> v = real_vector(j, "joint");
          if (v.size() != 3) throw py::value_error("joint: expected (PEAK_V, RMS_V, CHATTERING_V_S) triples");
          pb.joint.push_back(pareto::parse_joint(num(v[0]) + ":" + num(v[1]) + ":" + num(v[2])));
        }
      }
    if (!params.is_none()) {
      std::vector<std::string> texts;
      if (PyDict_Check(params.ptr())) {  // {CONTROLLER: [KEY=LOW:HIGH[:log], ...]}
        for (const auto& [name, keys] : py::reinterpret_borrow<py::dict>(params)) {
          const std::vector<std::string> ks = PyUnicode_Check(keys.ptr()) ? std::vector<std::string>{keys.cast<std::string>()}
                                                                          : keys.cast<std::vector<std::string>>();
          for (const std::string& k : ks) texts.push_back(py::str(name).cast<std::string>() + "." + k);
        }
      } else {
        texts = PyUnicode_Check(params.ptr()) ? std::vector<std::string>{params.cast<std::string>()}
                                              : params.cast<std::vector<std::string>>();
      }
      for (const std::string& p : texts) {
        const std::size_t eq = p.find('=');
        const std::size_t dot = p.find('.');
        if (dot == std::string::npos || eq == std::string::npos || dot > eq || dot == 0)
          throw pareto::ParetoError("--param " + p + ": expected CONTROLLER.KEY=LOW:HIGH[:log], e.g. smc.c=0.5:20:log");
        pb.parameters[p.substr(0, dot)].push_back(tune::parse_parameter(p.substr(dot + 1)));
      }
    }
    opt.seed = seed;
    opt.evaluations = evaluations;
    opt.starts = starts;
    opt.jobs = static_cast<unsigned>(jobs);
    pareto::validate(pb, opt);
  } catch (const pareto::ParetoError& e) {
    throw py::value_error(pareto_message(e.what()));
  } catch (const tune::TuneError& e) {
    throw py::value_error(pareto_message(e.what()));
  }
  std::optional<std::string> dir;
  if (!out.is_none()) {
    dir = path_of(out, "out");
    check_output_dir(*dir);
    if (figures && !have_gnuplot())
      throw OutputError(*dir + ": the figures need gnuplot, which is not on the PATH (apt-get install gnuplot-nox, "
                               "or figures=False); nothing was written");
  }
  std::atomic<bool> cancel{false};
  opt.cancel = &cancel;
  const auto t0 = std::chrono::steady_clock::now();
  run_released([&] { data->result = pareto::pareto(pb, opt); }, progress,
               [&] {
                 py::dict d;
                 d["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                 return d;
               },
               cancel);
  opt.cancel = nullptr;
  if (data->result.cancelled) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (dir) {
    const py::gil_scoped_release nogil;
    pareto::write_pareto_outputs(pb, opt, data->result, *dir, figures);
  }
  return PyPareto{data};
}

py::list fronts_of(const PyPareto& p) {
  py::list out;
  for (const pareto::Front& f : p.data->result.fronts) {
    std::vector<double> bound, objective, effort;
    std::vector<bool> feasible;
    for (const pareto::Point& pt : f.points) {
      bound.push_back(pt.bound);
      objective.push_back(pt.feasible ? pt.objective : std::nan(""));
      effort.push_back(pt.feasible ? pt.effort : std::nan(""));
      feasible.push_back(pt.feasible);
    }
    py::dict d;
    d["controller"] = f.controller;
    d["type"] = f.type;
    d["effort"] = pareto::effort_name(f.kind);
    d["metric"] = pareto::effort_metric(f.kind);
    d["bound"] = copy_of(bound);
    d["objective"] = copy_of(objective);
    d["effort_value"] = copy_of(effort);
    d["feasible"] = feasible;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_pareto(py::module_& m) {
  py::class_<PyPareto>(m, "ParetoResult", "The result of eostab.pareto (pareto.json as typed fields).")
      .def_property_readonly("objective", [](const PyPareto& p) { return p.data->result.objective; })
      .def_property_readonly("added_laws", [](const PyPareto& p) { return p.data->result.added_laws; })
      .def_property_readonly("fronts", &fronts_of,
                             "One dict per front: controller, type, effort (peak, rms, chattering, joint), metric,\n"
                             "and per point bound, objective and effort_value (NaN where not feasible), feasible.")
      .def_property_readonly("evaluations", [](const PyPareto& p) { return p.data->result.evaluations; })
      .def("to_dict",
           [](const PyPareto& p) {
             return to_python(pareto::pareto_json(p.data->problem, p.data->options, p.data->result));
           },
           "pareto.json of `eostab pareto` as a dict (the same builder).")
      .def("to_csv", [](const PyPareto& p) { return pareto::pareto_csv(p.data->result); },
           "pareto.csv of `eostab pareto`: one row per front point.")
      .def("markdown", [](const PyPareto& p) { return pareto::pareto_markdown(p.data->result); },
           "pareto.md (what `eostab pareto` prints).");

  const pareto::ParetoOptions po;
  m.def("pareto", &pareto_py, py::arg("scenario"), py::kw_only(), py::arg("objective") = "",
        py::arg("peak_V") = py::none(), py::arg("rms_V") = py::none(), py::arg("chattering_V_s") = py::none(),
        py::arg("joint") = py::none(), py::arg("controllers") = py::none(), py::arg("params") = py::none(),
        py::arg("add_laws") = py::none(), py::arg("seed") = po.seed, py::arg("evaluations") = po.evaluations,
        py::arg("starts") = po.starts, py::arg("set") = py::none(), py::arg("jobs") = 0, py::arg("out") = py::none(),
        py::arg("figures") = false, py::arg("progress") = py::none(),
        "Bounded-effort fronts as `eostab pareto` (docs/pareto.md): --peak/--rms/--chattering LIST ->\n"
        "peak_V/rms_V/chattering_V_s (sequences), --joint P:R:T -> joint=[(P, R, T), ...], --param\n"
        "NAME.KEY=... -> params (texts, or {NAME: [KEY=LOW:HIGH, ...]}), --add-law -> add_laws (a list; []\n"
        "adds none). The GIL is released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress\n"
        "callback raising) stops it with KeyboardInterrupt (the engine's cancel hook).");

  m.def(
      "controller_style",
      [](const std::string& name) {
        const io::LineStyle s = name == io::kReferenceStyle.name ? io::kReferenceStyle : io::controller_style(name);
        py::dict d;
        d["colour"] = s.colour;
        d["dash"] = s.dash;
        return d;
      },
      py::arg("name"),
      "The colour (\"#rrggbb\") and gnuplot dash (1 solid, 2 dashed, 3 dotted, 4 dash-dot, 5 dash-dot-dot)\n"
      "of a controller name in every figure of the CLI (include/eostab/io/style.hpp); \"reference\" is\n"
      "the reference's.");
}

}  // namespace eostab::python
