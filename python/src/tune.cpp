// eostab Python bindings, tune area and the scenario checks: tune, theory and
// robustness, calling the library entry points `eostab tune`, `eostab theory`
// and `eostab robustness` call (app/cmd_tune.cpp, cmd_theory.cpp,
// cmd_robustness.cpp), with their options as keyword arguments. tune releases
// the GIL, reports progress and stops on KeyboardInterrupt (its cancel hook).
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>

#include "common.hpp"
#include "eostab/analysis/robustness.hpp"
#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/number_list.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/theory/theory.hpp"
#include "eostab/tune/report.hpp"
#include "eostab/tune/tune.hpp"
#include "sim.hpp"

namespace eostab::python {

namespace {

struct TuneData {
  tune::TuneProblem problem;
  tune::TuneOptions options;
  tune::TuneResult result;
};

struct PyTune {
  std::shared_ptr<const TuneData> data;
  [[nodiscard]] const tune::TuneResult& r() const { return data->result; }
};

/// params: "KEY=LOW:HIGH[:log]" strings (the CLI's --param), or a dict
/// {KEY: (LOW, HIGH) | (LOW, HIGH, "log") | None (the key's default range)}.
std::vector<tune::Parameter> params_arg(py::handle params) {
  std::vector<std::string> texts;
  if (PyUnicode_Check(params.ptr())) {
    texts.push_back(params.cast<std::string>());
  } else if (PyDict_Check(params.ptr())) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(params)) {
      std::string t = py::str(k);
      if (!v.is_none()) {
        const py::tuple r = py::tuple(py::reinterpret_borrow<py::object>(v));
        if (r.size() != 2 && r.size() != 3)
          throw py::value_error("params[" + t + "]: expected (LOW, HIGH) or (LOW, HIGH, \"log\") (got " +
                                std::string(py::repr(v)) + ")");
        // Appended piece by piece: GCC 12's -Wrestrict misfires on "=" + std::string (its PR 105329).
        t.append("=").append(num(r[0].cast<double>())).append(":").append(num(r[1].cast<double>()));
        if (r.size() == 3) t.append(":").append(r[2].cast<std::string>());
      }
      texts.push_back(t);
    }
  } else {
    texts = params.cast<std::vector<std::string>>();
  }
  if (texts.empty()) throw py::value_error("params: expected at least one key to tune");
  std::vector<tune::Parameter> out;
  for (const std::string& t : texts) out.push_back(tune::parse_parameter(t));
  return out;
}

std::vector<std::string> strings_of(py::handle v) {
  if (v.is_none()) return {};
  if (PyUnicode_Check(v.ptr())) return {v.cast<std::string>()};
  return v.cast<std::vector<std::string>>();
}

/// The messages of tune's own checks name the CLI's flags; the Python arguments instead.
std::string tune_message(std::string text) {
  static const std::pair<const char*, const char*> kRename[] = {
      {"--robust-runs", "robust_runs"}, {"--robust-statistic", "robust_statistic"}, {"--robust", "robust"},
      {"--param", "params"},           {"--objective", "objective"},               {"--constraint", "constraints"},
      {"--controller", "controller"},  {"--evaluations", "evaluations"},           {"--time-limit", "time_limit_s"},
      {"--starts", "starts"},          {"--global-fraction", "global_fraction"},   {"--global", "global_method"},
      {"--local", "local_method"},     {"--seed", "seed"},                         {"--jobs", "jobs"},
      {"--set", "set"}};
  for (const auto& [flag, arg] : kRename)
    for (std::size_t at = text.find(flag); at != std::string::npos; at = text.find(flag, at + std::strlen(arg)))
      text.replace(at, std::strlen(flag), arg);
  return text;
}

PyTune tune_py(py::handle scenario, py::handle params, const std::string& objective, py::handle constraints,
               const std::string& controller, py::handle robust, std::uint64_t robust_runs,
               const std::string& robust_statistic, std::uint64_t seed, std::size_t evaluations, double time_limit_s,
               unsigned starts, const std::string& global_method, const std::string& local_method,
               double global_fraction, py::handle set, int jobs, py::handle out, bool figures, py::handle progress) {
  check_progress(progress);
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  auto data = std::make_shared<TuneData>();
  const PyScenario sc = scenario_with_set(scenario, set);
  tune::TuneProblem& pb = data->problem;
  tune::TuneOptions& opt = data->options;
  std::optional<std::string> dir;
  try {
    pb.scenario_text = sc.text;
    pb.scenario_source = sc.source;
    pb.overrides = sc.overrides;
    pb.controller = controller;
    pb.parameters = params_arg(params);
    pb.objective = objective;
    pb.constraints = strings_of(constraints);
    pb.statistic = tune::parse_statistic(robust_statistic);
    opt.seed = seed;
    opt.evaluations = evaluations;
    opt.time_limit_s = time_limit_s;
    opt.jobs = static_cast<unsigned>(jobs);
    opt.starts = starts;
    opt.global = tune::parse_global(global_method);
    opt.local = tune::parse_local(local_method);
    opt.global_fraction = global_fraction;
    std::optional<sweep::SweepSpec> spec;
    if (!robust.is_none()) {
      spec = sweep::load_sweep_file(path_of(robust, "robust"));
      if (robust_runs > spec->runs)
        throw tune::TuneError("--robust-runs: expected at most the sweep's " + std::to_string(spec->runs) +
                              " runs (got " + std::to_string(robust_runs) + ")");
    } else if (robust_runs != 0) {
      throw tune::TuneError("--robust-runs: needs --robust SWEEP.toml");
    }
    io::check_estimate(tune::estimate(*sc.scenario, spec ? &*spec : nullptr, robust_runs, opt, pb.constraints.size()),
                       nullptr);
    if (spec) pb.robust = tune::robust_set(*spec, robust_runs);
    tune::validate(pb, opt);
  } catch (const tune::TuneError& e) {
    throw py::value_error(tune_message(e.what()));
  }
  if (!out.is_none()) {
    dir = path_of(out, "out");
    check_output_dir(*dir);
    if (figures && !have_gnuplot())
      throw OutputError(*dir + ": the figures need gnuplot, which is not on the PATH (apt-get install gnuplot-nox, "
                               "or figures=False); nothing was written");
  }
  std::atomic<bool> cancel{false};
  std::mutex mu;
  tune::Progress last;
  last.budget = opt.evaluations;
  opt.cancel = &cancel;
  opt.progress = [&](const tune::Progress& p) {
    const std::lock_guard<std::mutex> lock(mu);
    last = p;
  };
  run_released([&] { data->result = tune::tune(pb, opt); }, progress,
               [&] {
                 tune::Progress p;
                 {
                   const std::lock_guard<std::mutex> lock(mu);
                   p = last;
                 }
                 py::dict d;
                 d["evaluations"] = p.evaluations;
                 d["budget"] = p.budget;
                 d["elapsed_s"] = p.elapsed_s;
                 d["best_objective"] = p.best_objective ? py::object(py::float_(*p.best_objective)) : py::object(py::none());
                 d["best_violation"] = p.best_violation ? py::object(py::float_(*p.best_violation)) : py::object(py::none());
                 return d;
               },
               cancel);
  opt.cancel = nullptr;
  opt.progress = nullptr;
  if (data->result.stop == tune::Stop::kCancelled) {  // cancelled from C++ without a Python error: as Ctrl-C
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (data->result.status != tune::Status::kFeasible)
    throw py::value_error(tune_message(tune::failure_message(pb, opt, data->result)));
  if (dir) {
    const py::gil_scoped_release nogil;
    tune::write_tune_outputs(pb, opt, data->result, *dir, figures);
  }
  return PyTune{data};
}

py::dict tuned_values(const tune::TuneResult& r, bool best) {
  py::dict d;
  for (const tune::TunedParameter& p : r.parameters) d[py::str(p.parameter.key)] = best ? p.best : p.original;
  return d;
}

// ---- theory and robustness -------------------------------------------------------

struct PyTheory {
  std::shared_ptr<const theory::TheoryResult> r;
};

PyTheory theory_py(py::handle scenario, py::handle errors_rad, double max_duration_s, py::handle set, int jobs,
                   py::handle out) {
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  const PyScenario sc = scenario_with_set(scenario, set);
  theory::TheoryOptions opt;
  if (!errors_rad.is_none()) {  // the CLI's check of --errors, on the same text
    std::string text;
    for (double e : real_vector(errors_rad, "errors_rad")) {
      if (!text.empty()) text.push_back(',');
      text.append(num(e));
    }
    opt.grid_errors_rad = io::parse_number_list("errors_rad", text, -100.0, 100.0, 64);
  }
  opt.overrides = sc.overrides;
  opt.max_duration_s = max_duration_s;
  opt.jobs = static_cast<unsigned>(jobs);
  if (!(opt.max_duration_s > 0) || opt.max_duration_s > 3600)
    throw py::value_error("max_duration_s: expected 0 < S <= 3600 (got " + num(max_duration_s) + ")");
  {  // as the CLI: every grid error of every controller, up to max_duration_s each
    const std::uint64_t per_run = static_cast<std::uint64_t>(std::ceil(opt.max_duration_s / sc.scenario->simulation.dt_s));
    io::Estimate e;
    e.steps = io::sat_mul(io::sat_mul(std::max<std::size_t>(opt.grid_errors_rad.size(), 1), sc.scenario->controllers.size()),
                          per_run);
    e.steps_what = std::to_string(opt.grid_errors_rad.size()) + " initial errors x " +
                   std::to_string(sc.scenario->controllers.size()) + " controllers x up to " + io::count_text(per_run) +
                   " steps";
    e.steps_remedy = "fewer errors_rad or a shorter max_duration_s";
    io::check_estimate(e, nullptr);
  }
  std::optional<std::string> dir;
  if (!out.is_none()) {
    dir = path_of(out, "out");
    check_output_dir(*dir);
  }
  std::shared_ptr<const theory::TheoryResult> r;
  {
    const py::gil_scoped_release nogil;
    r = std::make_shared<const theory::TheoryResult>(theory::analyse(sc.text, sc.source, opt));
    if (dir) {
      io::OutputTransaction tx(*dir);
      tx.write_file("theory.json", theory::theory_json(*r).dump(2) + "\n");
      tx.write_file("theory.md", theory::theory_markdown(*r, 1));
      tx.commit();
    }
  }
  return PyTheory{r};
}

struct PyRobustness {
  std::shared_ptr<const nlohmann::json> j;
};

PyRobustness robustness_py(py::handle scenario, double delay_max_s, double error_bound_rad, double rate_filter_hz,
                           double gyro_noise_density_rad_s_rtHz, double noise_control_period_s, py::handle set,
                           py::handle progress) {
  check_progress(progress);
  const auto positive = [](const char* arg, double v, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw py::value_error(std::string(arg) + ": expected a finite number > 0 [" + unit + "] (got " + num(v) + ")");
  };
  positive("gyro_noise_density_rad_s_rtHz", gyro_noise_density_rad_s_rtHz, "rad/s/sqrt(Hz)");
  positive("noise_control_period_s", noise_control_period_s, "s");
  const PyScenario sc = scenario_with_set(scenario, set);
  // The noisy scenario exactly as the CLI builds it (its --set text of the two values).
  std::vector<std::string> noisy_sets = sc.overrides;
  noisy_sets.push_back("sensors.gyro_noise_density_rad_s_rtHz=" + std::to_string(gyro_noise_density_rad_s_rtHz));
  noisy_sets.push_back("simulation.control_period_s=" + std::to_string(noise_control_period_s));
  const PyScenario noisy = make_scenario(sc.text, sc.source, noisy_sets);
  DelaySearchOptions dso;
  dso.max_delay_s = delay_max_s;
  dso.error_bound_rad = error_bound_rad;
  {  // as the CLI: the bisection's runs of every controller, before any run
    const double max_steps = std::max(1.0, delay_max_s / sc.scenario->simulation.dt_s);
    const std::uint64_t runs = 4 + 2 * static_cast<std::uint64_t>(std::ceil(std::log2(max_steps)));
    io::Estimate e = estimate_run(*sc.scenario, 1, false, 0);
    e.steps = io::sat_mul(e.steps, runs);
    e.steps_what = "up to " + std::to_string(runs) + " runs of " + e.steps_what;
    e.steps_remedy = "a smaller delay_max_s, or raise simulation.dt_s or shorten duration_s";
    io::check_estimate(e, nullptr);
  }
  const std::initializer_list<ArgOf> args{
      {"max_delay_s", "delay_max_s"}, {"error_bound_rad", "error_bound_rad"}, {"filter_hz", "rate_filter_hz"}};
  std::shared_ptr<const nlohmann::json> j;
  std::atomic<bool> cancel{false};  // the bisection has no stop hook: Ctrl-C is raised when it returns
  const auto t0 = std::chrono::steady_clock::now();
  with_arguments(args, [&] {
    run_released(
        [&] {
          const std::vector<DelaySearchResult> delays = divergence_delays(*sc.scenario, dso);
          const std::vector<ObserverErrorRow> obs = observer_error_with_filter(*noisy.scenario, rate_filter_hz);
          j = std::make_shared<const nlohmann::json>(robustness_json(
              *sc.scenario, delays, obs, error_bound_rad, gyro_noise_density_rad_s_rtHz, noise_control_period_s));
        },
        progress,
        [&] {
          py::dict d;
          d["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          return d;
        },
        cancel);
  });
  return PyRobustness{j};
}

}  // namespace

void bind_tune(py::module_& m) {
  py::class_<PyTune>(m, "TuneResult", "The result of eostab.tune (tune.json as typed fields).")
      .def_property_readonly("status", [](const PyTune& t) { return std::string(tune::status_name(t.r().status)); })
      .def_property_readonly("stop", [](const PyTune& t) { return std::string(tune::stop_name(t.r().stop)); })
      .def_property_readonly("controller", [](const PyTune& t) { return t.r().controller; })
      .def_property_readonly("best", [](const PyTune& t) { return tuned_values(t.r(), true); },
                             "The tuned values {KEY: value}.")
      .def_property_readonly("original", [](const PyTune& t) { return tuned_values(t.r(), false); })
      .def_property_readonly("best_objective", [](const PyTune& t) { return t.r().best.objective; })
      .def_property_readonly("original_objective", [](const PyTune& t) { return t.r().original.objective; })
      .def_property_readonly("best_constraints", [](const PyTune& t) { return copy_of(t.r().best.constraints); })
      .def_property_readonly("best_overrides", [](const PyTune& t) { return t.r().best_overrides; })
      .def_property_readonly("verified", [](const PyTune& t) { return t.r().verified; })
      .def_property_readonly("evaluations", [](const PyTune& t) { return t.r().evaluations; })
      .def_property_readonly("seconds", [](const PyTune& t) { return t.r().seconds; })
      .def_property_readonly("warnings", [](const PyTune& t) { return t.r().warnings; })
      .def_property_readonly("history_objective",
                             [](const PyTune& t) {
                               std::vector<double> v;
                               for (const auto& e : t.r().history) v.push_back(e.valid ? e.objective : std::nan(""));
                               return copy_of(v);
                             })
      .def_property_readonly("history_feasible",
                             [](const PyTune& t) {
                               std::vector<bool> v;
                               for (const auto& e : t.r().history) v.push_back(e.feasible);
                               return v;
                             })
      .def("to_toml", [](const PyTune& t) { return t.r().tuned_toml; }, "tuned.toml: the scenario with the tuned values.")
      .def("to_dict",
           [](const PyTune& t) { return to_python(tune::tune_json(t.data->problem, t.data->options, t.r())); },
           "tune.json of `eostab tune` as a dict (the same builder).")
      .def("summary",
           [](const PyTune& t) { return tune::summary_text(t.data->problem, t.data->options, t.r()); },
           "The text `eostab tune` prints.")
      .def("__repr__", [](const PyTune& t) {
        return "<eostab.TuneResult " + t.r().controller + " " + tune::status_name(t.r().status) +
               " objective=" + num(t.r().best.objective) + ">";
      });

  const tune::TuneOptions to;
  m.def("tune", &tune_py, py::arg("scenario"), py::kw_only(), py::arg("params"), py::arg("objective"),
        py::arg("constraints") = py::none(), py::arg("controller") = "", py::arg("robust") = py::none(),
        py::arg("robust_runs") = 0, py::arg("robust_statistic") = "p95", py::arg("seed") = to.seed,
        py::arg("evaluations") = to.evaluations, py::arg("time_limit_s") = to.time_limit_s,
        py::arg("starts") = to.starts, py::arg("global_method") = "isres", py::arg("local_method") = "cobyla",
        py::arg("global_fraction") = to.global_fraction, py::arg("set") = py::none(), py::arg("jobs") = 0,
        py::arg("out") = py::none(), py::arg("figures") = false, py::arg("progress") = py::none(),
        "Tune one controller's parameters as `eostab tune` (docs/tune.md): params are --param texts\n"
        "(\"F=0:10\", \"k=0.1:10:log\", \"F\") or a dict {KEY: (LOW, HIGH[, \"log\"]) or None}; --constraint ->\n"
        "constraints, --global/--local -> global_method/local_method, --robust SWEEP -> robust. out writes\n"
        "the command's files. The GIL is released; progress({evaluations, budget, elapsed_s, best_objective,\n"
        "best_violation}) about every 0.1 s; Ctrl-C (or a progress callback raising) stops the search with\n"
        "KeyboardInterrupt. No feasible candidate raises ValueError with the command's message.");

  py::class_<PyTheory>(m, "Theory", "The result of eostab.theory (theory.json as a dict, the tables as text).")
      .def_property_readonly("violations", [](const PyTheory& t) { return t.r->violations(); })
      .def_property_readonly("controllers",
                             [](const PyTheory& t) {
                               std::vector<std::string> v;
                               for (const auto& c : t.r->controllers) v.push_back(c.name);
                               return v;
                             })
      .def_property_readonly("skipped", [](const PyTheory& t) { return t.r->skipped; })
      .def("to_dict", [](const PyTheory& t) { return to_python(theory::theory_json(*t.r)); },
           "theory.json of `eostab theory` as a dict.")
      .def("table", [](const PyTheory& t) { return theory::theory_table(*t.r); })
      .def("markdown", [](const PyTheory& t) { return theory::theory_markdown(*t.r, 1); });

  m.def("theory", &theory_py, py::arg("scenario"), py::kw_only(), py::arg("errors_rad") = py::none(),
        py::arg("max_duration_s") = 120.0, py::arg("set") = py::none(), py::arg("jobs") = 0,
        py::arg("out") = py::none(),
        "The finite-time bounds of the surface-(7) controllers against simulation, as `eostab theory`\n"
        "(--errors -> errors_rad, a sequence; --max-duration -> max_duration_s).");

  py::class_<PyRobustness>(m, "Robustness", "The result of eostab.robustness.")
      .def_property_readonly("delays", [](const PyRobustness& r) { return to_python((*r.j)["delay"]); })
      .def_property_readonly("observer_error", [](const PyRobustness& r) { return to_python((*r.j)["observer_error"]); })
      .def("to_dict", [](const PyRobustness& r) { return to_python(*r.j); },
           "`eostab robustness --format json` as a dict (the same builder).");

  m.def("robustness", &robustness_py, py::arg("scenario"), py::kw_only(), py::arg("delay_max_s") = 0.05,
        py::arg("error_bound_rad") = 0.1, py::arg("rate_filter_hz") = 10.0,
        py::arg("gyro_noise_density_rad_s_rtHz") = 1e-4, py::arg("noise_control_period_s") = 1e-3,
        py::arg("set") = py::none(), py::arg("progress") = py::none(),
        "Delay at divergence and the observer's error with a rate filter, as `eostab robustness`\n"
        "(--delay-max -> delay_max_s, --gyro-noise -> gyro_noise_density_rad_s_rtHz, ...). The GIL is\n"
        "released; progress({elapsed_s}) about every 0.1 s; Ctrl-C raises KeyboardInterrupt when the\n"
        "bisection returns (it has no stop hook).");
}

}  // namespace eostab::python
