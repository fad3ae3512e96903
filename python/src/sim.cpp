// eostab Python bindings, sim area: Scenario (load, from_dict, to_dict,
// to_toml, with_set), simulate / simulate_many / compare, and the Run and
// Result objects whose trace columns are numpy views of the C++ trace.
#include "sim.hpp"

#include <array>
#include <filesystem>
#include <sstream>

#include "eostab/io/input.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/sim/simulator.hpp"
#include "eostab/analysis/run_json.hpp"
#include "eostab/report/run_outputs.hpp"

namespace eostab::python {

namespace {

// ---- trace columns ------------------------------------------------------------

/// The trace columns in CSV order, named as kTraceCsvHeader names them: the
/// Python attribute names follow the CSV header (one source for both).
struct Column {
  std::string name;
  std::vector<double> Trace::*member;
};

constexpr std::size_t header_columns() {
  std::size_t n = 1;
  for (const char* p = kTraceCsvHeader; *p != '\0'; ++p) n += *p == ',' ? 1 : 0;
  return n;
}
static_assert(header_columns() == 10, "the trace has 10 columns: update the member list below with the header");

const std::vector<Column>& columns() {
  static const std::vector<Column> cols = [] {
    const std::array<std::vector<double> Trace::*, 10> members{
        &Trace::t_s, &Trace::theta_rad, &Trace::theta_ref_rad, &Trace::error_rad, &Trace::omega_rad_s, &Trace::u_V,
        &Trace::s,   &Trace::d,         &Trace::d_hat,         &Trace::gamma};
    std::vector<Column> out;
    std::stringstream header(kTraceCsvHeader);
    std::string name;
    for (std::size_t i = 0; std::getline(header, name, ','); ++i) out.push_back({name, members.at(i)});
    return out;
  }();
  return cols;
}

struct PyResult {
  std::shared_ptr<const RunData> data;
  std::size_t index{0};
  [[nodiscard]] const ControllerRun& run() const { return data->run.runs[index]; }
};

py::array column(const PyResult& r, const Column& c) { return view_of(r.run().result.trace.*c.member, r.data); }

py::dict ticks_dict(const std::vector<ControlTick>& ticks) {
  const auto col = [&ticks](auto get) {
    std::vector<double> v(ticks.size());
    for (std::size_t i = 0; i < ticks.size(); ++i) v[i] = get(ticks[i]);
    return copy_of(v);
  };
  py::dict d;
  d["t_s"] = col([](const ControlTick& k) { return k.t_s; });
  d["theta_rad"] = col([](const ControlTick& k) { return k.measurement.theta_rad; });
  d["omega_rad_s"] = col([](const ControlTick& k) { return k.measurement.omega_rad_s; });
  d["theta_ref_rad"] = col([](const ControlTick& k) { return k.reference.theta_rad; });
  d["omega_ref_rad_s"] = col([](const ControlTick& k) { return k.reference.omega_rad_s; });
  d["alpha_ref_rad_s2"] = col([](const ControlTick& k) { return k.reference.alpha_rad_s2; });
  d["u_V"] = col([](const ControlTick& k) { return k.status.u_V; });
  d["s"] = col([](const ControlTick& k) { return k.status.s; });
  d["gamma"] = col([](const ControlTick& k) { return k.status.gamma; });
  d["d_hat"] = col([](const ControlTick& k) { return k.status.d_hat; });
  d["sigma"] = col([](const ControlTick& k) { return k.status.sigma; });
  return d;
}

py::object pandas() {
  try {
    return py::module_::import("pandas");
  } catch (const py::error_already_set&) {
    throw py::import_error("to_pandas() needs pandas (Debian: apt-get install python3-pandas)");
  }
}

// ---- running ----------------------------------------------------------------------

std::shared_ptr<RunData> wrap(ScenarioRun run, PyScenario sc, std::vector<std::vector<ControlTick>> ticks = {}) {
  auto d = std::make_shared<RunData>();
  d->run = std::move(run);
  d->scenario = std::move(sc);
  d->ticks = std::move(ticks);
  return d;
}

std::vector<PyRun> run_many(const std::vector<PyScenario>& scs, unsigned jobs) {
  std::vector<Scenario> in;
  in.reserve(scs.size());
  for (const PyScenario& s : scs) in.push_back(*s.scenario);
  std::vector<ScenarioRun> runs;
  bool interrupted = false;
  {
    const py::gil_scoped_release nogil;
    try {
      runs = run_scenarios(in, jobs, python_keep_going);
    } catch (const RunCancelled&) {
      interrupted = true;
    }
  }
  if (interrupted) raise_interrupted("simulate");
  std::vector<PyRun> out;
  for (std::size_t i = 0; i < runs.size(); ++i) out.push_back({wrap(std::move(runs[i]), scs[i])});
  return out;
}

/// With the control ticks recorded (SimOptions::ticks): one controller after
/// the other, the same simulate + compute_metrics as run_scenario.
PyRun run_with_ticks(const PyScenario& ps) {
  const Scenario& sc = *ps.scenario;
  ScenarioRun run;
  run.scenario = sc;
  run.runs.resize(sc.controllers.size());
  std::vector<std::vector<ControlTick>> ticks(sc.controllers.size());
  bool interrupted = false;
  {
    const py::gil_scoped_release nogil;
    const MetricsOptions mo = metrics_options(sc);
    for (std::size_t i = 0; i < sc.controllers.size() && !interrupted; ++i) {
      SimOptions so;
      so.ticks = &ticks[i];
      run.runs[i].result = simulate(sc, sc.controllers[i], so);
      run.runs[i].metrics = compute_metrics(run.runs[i].result, mo);
      interrupted = !python_keep_going();
    }
  }
  if (interrupted) raise_interrupted("simulate");
  return {wrap(std::move(run), ps, std::move(ticks))};
}

unsigned jobs_arg(int jobs) {
  if (jobs < 0)
    throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) +
                          ")");
  return static_cast<unsigned>(jobs);
}

const char* kScenarioDoc =
    "A validated scenario: the same key table, validation and messages as the CLI.\n\n"
    "Make one with eostab.load(path, set=...), Scenario.from_toml(text) or\n"
    "Scenario.from_dict(d). It is immutable: with_set() returns a new one.";

}  // namespace

PyScenario make_scenario(std::string text, std::string source, std::vector<std::string> overrides) {
  PyScenario s{std::move(text), std::move(source), std::move(overrides), nullptr};
  try {
    s.scenario = std::make_shared<const Scenario>(load_scenario_string(s.text, s.source, s.overrides));
  } catch (const ScenarioError& e) {
    if (s.source == "<dict>") relocate(e, s.source);
    throw;
  }
  return s;
}

PyScenario scenario_arg(py::handle s) {
  if (py::isinstance<PyScenario>(s)) return s.cast<PyScenario>();
  const std::string path = path_of(s, "scenario");
  PyScenario out;
  out.scenario = std::make_shared<const Scenario>(load_scenario_file(path));  // the CLI's checks and messages
  out.text = read_text_file(path);
  out.source = path;
  return out;
}

PyScenario scenario_with_set(py::handle scenario, py::handle set) {
  PyScenario sc = scenario_arg(scenario);
  if (set.is_none()) return sc;
  std::vector<std::string> ov = sc.overrides;
  for (std::string& s : overrides_of(set)) ov.push_back(std::move(s));
  return make_scenario(sc.text, sc.source, ov);
}

void bind_sim(py::module_& m) {
  py::class_<PyScenario> scn(m, "Scenario", kScenarioDoc);
  scn.def_static(
         "from_toml",
         [](const std::string& text, const std::string& source, py::handle set) {
           return make_scenario(text, source, overrides_of(set));
         },
         py::arg("text"), py::kw_only(), py::arg("source") = "<string>", py::arg("set") = py::none(),
         "A scenario from TOML text; errors are located as SOURCE:LINE:COL.")
      .def_static(
          "from_dict",
          [](py::handle d, py::handle set) {
            const toml::table t = to_toml_table(d, "", "<dict>");
            std::ostringstream os;
            os << toml::toml_formatter(t);
            return make_scenario(os.str(), "<dict>", overrides_of(set));
          },
          py::arg("d"), py::kw_only(), py::arg("set") = py::none(),
          "A scenario from a dict shaped like the TOML file (tables as dicts, [[controller]] as a list of dicts).\n"
          "Errors name '<dict>' and the key: '<dict>: plant.inertia_kg_m2: expected a number ...'.")
      .def(
          "to_dict",
          [](const PyScenario& s) {
            return to_python(io::parse_toml(scenario_toml(s.text, s.source, s.overrides), s.source));
          },
          "The scenario as a dict (overrides written in); from_dict(to_dict()) gives the same scenario.")
      .def(
          "to_toml", [](const PyScenario& s) { return scenario_toml(s.text, s.source, s.overrides); },
          "The scenario as TOML text with the overrides written in (scenario_toml: comments are not kept).")
      .def(
          "with_set",
          [](const PyScenario& s, py::handle set) {
            std::vector<std::string> o = s.overrides;
            for (std::string& x : overrides_of(set)) o.push_back(std::move(x));
            return make_scenario(s.text, s.source, std::move(o));
          },
          py::arg("set"), "A new scenario with more overrides, as --set applies them (validated; the same messages).")
      .def_property_readonly("name", [](const PyScenario& s) { return s.scenario->name; })
      .def_property_readonly("description", [](const PyScenario& s) { return s.scenario->description; })
      .def_property_readonly("source", [](const PyScenario& s) { return s.source; })
      .def_property_readonly("overrides", [](const PyScenario& s) { return s.overrides; })
      .def_property_readonly("duration_s", [](const PyScenario& s) { return s.scenario->duration_s; })
      .def_property_readonly("dt_s", [](const PyScenario& s) { return s.scenario->simulation.dt_s; })
      .def_property_readonly("seed", [](const PyScenario& s) { return s.scenario->seed; })
      .def_property_readonly("controllers",
                             [](const PyScenario& s) {
                               std::vector<std::string> names;
                               for (const ControllerSpec& c : s.scenario->controllers) names.push_back(c.name);
                               return names;
                             })
      .def(
          "__eq__",
          [](const PyScenario& a, py::handle b) {
            if (!py::isinstance<PyScenario>(b)) return false;
            const PyScenario& o = b.cast<const PyScenario&>();
            return scenario_toml(a.text, a.source, a.overrides) == scenario_toml(o.text, o.source, o.overrides);
          },
          py::arg("other"))
      .def("__repr__",
           [](const PyScenario& s) {
             std::string names;
             for (const ControllerSpec& c : s.scenario->controllers) names += (names.empty() ? "" : ", ") + c.name;
             return "<eostab.Scenario " + s.scenario->name + " from " + s.source + ": " +
                    std::string(py::repr(py::float_(s.scenario->duration_s))) + " s, controllers " + names +
                    (s.overrides.empty() ? "" : ", " + std::to_string(s.overrides.size()) + " overrides") + ">";
           })
      .def(py::pickle([](const PyScenario& s) { return py::make_tuple(s.text, s.source, s.overrides); },
                      [](const py::tuple& t) {
                        if (t.size() != 3) throw py::value_error("Scenario: bad pickle state");
                        return make_scenario(t[0].cast<std::string>(), t[1].cast<std::string>(),
                                             t[2].cast<std::vector<std::string>>());
                      }));
  scn.attr("__hash__") = py::none();

  m.def(
      "load",
      [](py::handle path, py::handle set) {
        const std::string p = path_of(path, "path");
        const std::vector<std::string> o = overrides_of(set);
        PyScenario s;
        s.scenario = std::make_shared<const Scenario>(load_scenario_file(p, o));  // the CLI's checks and messages
        s.text = read_text_file(p);
        s.source = p;
        s.overrides = o;
        return s;
      },
      py::arg("path"), py::kw_only(), py::arg("set") = py::none(),
      "Load and validate a scenario file, like `eostab run PATH --set KEY=VALUE ...`.\n"
      "set: {\"plant.inertia_kg_m2\": 0.7} or [\"plant.inertia_kg_m2=0.7\"]. Raises ScenarioError.");

  // ---- results -------------------------------------------------------------------
  py::class_<PyResult> res(m, "Result",
                           "One controller's run: the trace columns as read-only float64 numpy arrays that view\n"
                           "the C++ trace (no copy), the metrics dict of metrics.json, and the status.");
  for (const Column& c : columns()) {
    res.def_property_readonly(
        c.name.c_str(), [&c](const PyResult& r) { return column(r, c); },
        ("trace column " + c.name + " (read-only view, float64)").c_str());
  }
  res.def_property_readonly(
         "columns",
         [](const PyResult&) {
           py::list names;
           for (const Column& c : columns()) names.append(c.name);
           return py::tuple(names);
         },
         "The column names, in the order of the CSV header of `eostab run`.")
      .def(
          "__getitem__",
          [](const PyResult& r, const std::string& name) {
            for (const Column& c : columns())
              if (c.name == name) return column(r, c);
            std::string have;
            for (const Column& c : columns()) have += (have.empty() ? "" : ", ") + c.name;
            throw py::key_error("no trace column \"" + name + "\" (have: " + have + ")");
          },
          py::arg("column"))
      .def("__iter__",
           [](const PyResult& r) { return py::iter(py::make_tuple(column(r, columns()[0]), column(r, columns()[1]))); })
      .def_property_readonly("controller", [](const PyResult& r) { return r.run().result.controller; })
      .def_property_readonly("type", [](const PyResult& r) { return r.data->run.scenario.controllers[r.index].type; })
      .def_property_readonly("samples", [](const PyResult& r) { return r.run().result.trace.size(); })
      .def_property_readonly(
          "metrics", [](const PyResult& r) { return to_python(metrics_json(r.run())); },
          "The metrics as `eostab run` writes them into metrics.json (same keys, same values).")
      .def_property_readonly(
          "status", [](const PyResult& r) { return r.run().result.diverged ? "diverged" : "ok"; },
          "\"ok\" or \"diverged\" (then diverged_time_s and message say when and why).")
      .def_property_readonly("diverged", [](const PyResult& r) { return r.run().result.diverged; })
      .def_property_readonly("diverged_time_s",
                             [](const PyResult& r) -> py::object {
                               if (!r.run().result.diverged) return py::none();
                               return py::float_(r.run().result.diverged_time_s);
                             })
      .def_property_readonly("message", [](const PyResult& r) { return r.run().result.message; })
      .def_property_readonly(
          "ticks",
          [](const PyResult& r) -> py::object {
            if (r.data->ticks.empty()) return py::none();
            return ticks_dict(r.data->ticks[r.index]);
          },
          "With simulate(..., ticks=True): what the controller saw and did at each control tick, as a dict of\n"
          "float64 arrays (copies); otherwise None.")
      .def(
          "to_csv",
          [](const PyResult& r) {
            return trace_to_csv(r.run().result.trace);
          },
          "The trace as the CSV text `eostab run` writes (<controller>.csv): the header, then the rows (the\n"
          "provenance goes beside it, in <controller>.provenance.json).")
      .def(
          "to_pandas",
          [](const PyResult& r) {
            py::dict cols;
            for (const Column& c : columns()) cols[py::str(c.name)] = column(r, c);
            return pandas().attr("DataFrame")(cols);
          },
          "The trace as a pandas DataFrame, one column per trace column (pandas copies the data).")
      .def("__repr__", [](const PyResult& r) {
        return "<eostab.Result " + r.run().result.controller + ": " + std::to_string(r.run().result.trace.size()) +
               " samples, " + (r.run().result.diverged ? "diverged" : "ok") + ">";
      });

  py::class_<PyRun>(m, "Run",
                    "The runs of every controller of one scenario, in the scenario's order:\n"
                    "run[0], run[\"i-nftsmc\"], `for result in run`, len(run).")
      .def("__len__", [](const PyRun& r) { return r.data->run.runs.size(); })
      .def(
          "__getitem__",
          [](const PyRun& r, py::handle key) {
            const auto& runs = r.data->run.runs;
            if (PyUnicode_Check(key.ptr())) {
              const std::string name = key.cast<std::string>();
              for (std::size_t i = 0; i < runs.size(); ++i)
                if (runs[i].result.controller == name) return PyResult{r.data, i};
              std::string have;
              for (const ControllerRun& c : runs) have += (have.empty() ? "" : ", ") + c.result.controller;
              throw py::key_error("no controller \"" + name + "\" in this run (have: " + have + ")");
            }
            auto i = key.cast<py::ssize_t>();
            const auto n = static_cast<py::ssize_t>(runs.size());
            if (i < 0) i += n;
            if (i < 0 || i >= n) throw py::index_error("controller index out of range");
            return PyResult{r.data, static_cast<std::size_t>(i)};
          },
          py::arg("key"))
      .def("__iter__",
           [](const PyRun& r) {
             py::list l;
             for (std::size_t i = 0; i < r.data->run.runs.size(); ++i) l.append(PyResult{r.data, i});
             return py::iter(l);
           })
      .def_property_readonly("scenario", [](const PyRun& r) { return r.data->scenario; })
      .def_property_readonly("controllers",
                             [](const PyRun& r) {
                               std::vector<std::string> names;
                               for (const ControllerRun& c : r.data->run.runs) names.push_back(c.result.controller);
                               return names;
                             })
      .def_property_readonly("diverged", [](const PyRun& r) { return r.data->run.any_diverged(); })
      .def_property_readonly(
          "metrics",
          [](const PyRun& r) {
            py::dict d;
            for (const ControllerRun& c : r.data->run.runs)
              d[py::str(c.result.controller)] = to_python(metrics_json(c));
            return d;
          },
          "{controller: metrics} as in metrics.json.")
      .def(
          "to_dict", [](const PyRun& r) { return to_python(scenario_json(r.data->run)); },
          "The content of metrics.json (`eostab run`) and of `eostab compare --format json`.")
      .def(
          "write",
          [](const PyRun& r, py::handle out) {
            const std::string dir = path_of(out, "out");
            const py::gil_scoped_release nogil;
            io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
            write_run_outputs(r.data->run, dir);
          },
          py::arg("out"), "Write OUT/metrics.json and OUT/<controller>.csv, the files of `eostab run --out OUT`.")
      .def(
          "to_pandas",
          [](const PyRun& r) {
            py::dict rows;
            for (const ControllerRun& c : r.data->run.runs)
              rows[py::str(c.result.controller)] = to_python(metrics_json(c));
            return pandas().attr("DataFrame").attr("from_dict")(rows, py::arg("orient") = "index");
          },
          "The metrics table (one row per controller) as a pandas DataFrame.")
      .def("__repr__", [](const PyRun& r) {
        std::string names;
        for (const ControllerRun& c : r.data->run.runs)
          names += (names.empty() ? "" : ", ") + c.result.controller + (c.result.diverged ? " (diverged)" : "");
        return "<eostab.Run " + r.data->run.scenario.name + ": " + names + ">";
      });

  m.def(
      "simulate",
      [](py::handle scenario, int jobs, bool ticks) {
        const PyScenario sc = scenario_arg(scenario);
        if (ticks) return run_with_ticks(sc);
        return run_many({sc}, jobs_arg(jobs)).front();
      },
      py::arg("scenario"), py::kw_only(), py::arg("jobs") = 0, py::arg("ticks") = false,
      "Simulate every controller of the scenario (an eostab.Scenario or a path), on up to `jobs` threads\n"
      "(0 = one per core), with the GIL released. The result does not depend on `jobs`. ticks=True also\n"
      "records every control tick (Result.ticks; runs the controllers one after the other).");
  m.def(
      "simulate_many",
      [](const py::sequence& scenarios, int jobs) {
        std::vector<PyScenario> scs;
        for (py::handle s : scenarios) scs.push_back(scenario_arg(s));
        return run_many(scs, jobs_arg(jobs));
      },
      py::arg("scenarios"), py::kw_only(), py::arg("jobs") = 0,
      "Simulate many scenarios as one pool of simulations on `jobs` threads inside the engine (GIL released);\n"
      "each Run is identical to simulate(scenario) run alone.");
  m.def(
      "read_trace",
      [](py::handle path, bool as_frame) {
        const std::string p = path_of(path, "path");
        const std::string text = read_text_file(p, io::kTraceCsv);  // the one door in: a regular file, the size limit
        // The provenance: NAME.provenance.json beside it, or (a trace of format version 2) its '#' lines.
        const std::string side = provenance_sidecar_name(p);
        std::error_code ec;
        const bool has_side = std::filesystem::exists(side, ec);
        const std::string side_text = has_side ? read_text_file(side, io::kProvenanceFile) : std::string();
        Trace tr;
        nlohmann::json block;
        {
          const py::gil_scoped_release nogil;
          tr = trace_from_csv(text, p);  // the reader of `eostab metrics`: checks and messages
          block = has_side ? provenance_from_sidecar(side_text, side) : provenance_from_csv_comments(text);
        }
        // One record per sample, one float64 field per column, in the header's order (80-byte records).
        py::list fields;
        for (const Column& c : columns()) fields.append(py::make_tuple(c.name, "<f8"));
        const py::object numpy = py::module_::import("numpy");
        py::array table = numpy.attr("empty")(tr.size(), py::arg("dtype") = numpy.attr("dtype")(fields));
        auto* out = static_cast<double*>(table.mutable_data());
        const std::vector<Column>& cols = columns();
        for (std::size_t i = 0; i < tr.size(); ++i)
          for (std::size_t k = 0; k < cols.size(); ++k) out[i * cols.size() + k] = (tr.*cols[k].member)[i];
        py::object provenance = to_python(block);
        if (!as_frame) return py::make_tuple(table, provenance);
        py::object frame = pandas().attr("DataFrame")(table);
        frame.attr("attrs")["provenance"] = provenance;
        return py::make_tuple(frame, provenance);
      },
      py::arg("path"), py::kw_only(), py::arg("as_frame") = false,
      "Read a trace CSV (<controller>.csv of `eostab run`, `paper`, `tune`; docs/output-format.md) as\n"
      "(table, provenance): the table a numpy structured array with one float64 field per column (t_s,\n"
      "theta_rad, ..., gamma_rad_s2; a version-1 header's columns get these names), or with as_frame=True a\n"
      "pandas DataFrame (its attrs[\"provenance\"] holds the block too); provenance the '#' lines as a dict\n"
      "(format, format_version, eostab_version, git_commit, git_dirty, scenario, scenario_hash,\n"
      "scenario_source, set). Raises ScenarioError as `eostab metrics` refuses the file.");
  m.def(
      "compare",
      [](py::handle scenario, int jobs) {
        return to_python(scenario_json(run_many({scenario_arg(scenario)}, jobs_arg(jobs)).front().data->run));
      },
      py::arg("scenario"), py::kw_only(), py::arg("jobs") = 0,
      "The output of `eostab compare SCENARIO --format json` as a dict: {scenario, source, duration_s,\n"
      "controllers: {name: metrics}}.");
}

}  // namespace eostab::python
