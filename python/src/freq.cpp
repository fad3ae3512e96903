// eostab Python bindings, freq area: freq (stepped-sine FRF), margins and
// jitter, calling the library entry points `eostab freq`, `eostab margins` and
// `eostab jitter` call (app/cmd_freq.cpp, cmd_margins.cpp, cmd_jitter.cpp),
// with their options as keyword arguments. The GIL is released around the
// work; freq reports progress and stops on KeyboardInterrupt.
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>

#include "common.hpp"
#include "eostab/freq/jitter.hpp"
#include "eostab/freq/margins.hpp"
#include "eostab/freq/report.hpp"
#include "eostab/freq/stepped_sine.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"
#include "sim.hpp"

namespace eostab::python {

namespace {

// ---- freq ------------------------------------------------------------------------

struct FrfData {
  PyScenario scenario;
  freq::SteppedSineRequest request;
  std::vector<freq::FrequencyResponse> responses;
};

/// One controller's (and amplitude's) response, viewing the sweep's data.
struct PyFrf {
  std::shared_ptr<const FrfData> data;
  std::size_t index{0};
  [[nodiscard]] const freq::FrequencyResponse& r() const { return data->responses[index]; }
};

struct PyFrfSweep {
  std::shared_ptr<const FrfData> data;
};

constexpr std::initializer_list<ArgOf> kFreqArgs{
    {"frequencies_hz", "frequencies_hz"},
    {"from_hz", "from_hz"},
    {"to_hz", "to_hz"},
    {"points", "points"},
    {"amplitudes", "amplitudes"},
    {"isolation_hz", "isolation_hz"},
    {"controllers", "controllers"},
    {"output", "output"},
    {"settings.settle_min_s", "settle_min_s"},
    {"settings.settle_periods", "settle_periods"},
    {"settings.measure_periods", "measure_periods"},
    {"settings.measure_min_s", "measure_min_s"},
    {"settings.settle_tolerance", "settle_tolerance"},
    {"settings.max_settle_doublings", "max_settle_doublings"},
    {"settings.harmonics", "harmonics"},
};

/// A column of the points as a new float64 array.
template <class F>
py::array points_column(const std::vector<freq::FrequencyPoint>& points, F&& field) {
  std::vector<double> v;
  v.reserve(points.size());
  for (const freq::FrequencyPoint& p : points) v.push_back(field(p));
  return copy_of(v);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

py::object opt(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::dict derived_dict(const PyFrf& f) {
  const freq::DerivedFigures d = freq::derive_figures(f.r(), f.data->request.input, f.data->request.output);
  py::dict out;
  out["peak_gain_db"] = opt(d.peak_gain_db);
  out["peak_gain_hz"] = opt(d.peak_gain_hz);
  out["bandwidth_hz"] = opt(d.bandwidth_hz);
  out["low_frequency_gain_db"] = opt(d.low_frequency_gain_db);
  out["peak_sensitivity"] = opt(d.peak_sensitivity);
  out["peak_sensitivity_db"] = opt(d.peak_sensitivity_db);
  out["peak_sensitivity_hz"] = opt(d.peak_sensitivity_hz);
  out["sensitivity_crossover_hz"] = opt(d.sensitivity_crossover_hz);
  py::list iso;
  for (const auto& i : d.isolation) {
    py::dict e;
    e["frequency_hz"] = i.frequency_hz;
    e["isolation_db"] = opt(i.isolation_db);
    e["coherence"] = i.coherence;
    e["status"] = freq::name(i.status);
    iso.append(e);
  }
  out["isolation"] = iso;
  return out;
}

/// The complex ratio output/input of each point (NaN for a diverged one).
py::array_t<std::complex<double>> ratios(const std::vector<freq::FrequencyPoint>& points) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(points.size()));
  auto w = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < points.size(); ++i)
    w(static_cast<py::ssize_t>(i)) = points[i].valid() ? points[i].ratio() : std::complex<double>(kNaN, kNaN);
  return a;
}

void bind_frf_classes(py::module_& m) {
  py::class_<PyFrf>(m, "FrequencyResponse",
                    "One controller's stepped-sine response at one amplitude (a row of frf.json). The arrays\n"
                    "are per point, in the order of the requested frequencies; `response` is the complex\n"
                    "first-harmonic ratio output/input (|response| = 10**(gain_db/20), angle = phase_deg).")
      .def_property_readonly("controller", [](const PyFrf& f) { return f.r().controller; })
      .def_property_readonly("amplitude", [](const PyFrf& f) { return f.r().amplitude; })
      .def_property_readonly("input", [](const PyFrf& f) { return std::string(freq::name(f.data->request.input)); })
      .def_property_readonly("output", [](const PyFrf& f) { return std::string(freq::name(f.data->request.output)); })
      .def_property_readonly("frequency_hz",
                             [](const PyFrf& f) { return points_column(f.r().points, [](auto& p) { return p.frequency_hz; }); })
      .def_property_readonly("requested_hz",
                             [](const PyFrf& f) { return points_column(f.r().points, [](auto& p) { return p.requested_hz; }); })
      .def_property_readonly("gain_db", [](const PyFrf& f) {
        return points_column(f.r().points, [](auto& p) { return p.valid() ? p.gain_db : kNaN; });
      })
      .def_property_readonly("phase_deg", [](const PyFrf& f) {
        return points_column(f.r().points, [](auto& p) { return p.valid() ? p.phase_deg : kNaN; });
      })
      .def_property_readonly("coherence", [](const PyFrf& f) {
        return points_column(f.r().points, [](auto& p) { return p.valid() ? p.coherence : kNaN; });
      })
      .def_property_readonly("thd", [](const PyFrf& f) {
        return points_column(f.r().points, [](auto& p) { return p.valid() ? p.thd : kNaN; });
      })
      .def_property_readonly("response", [](const PyFrf& f) { return ratios(f.r().points); })
      .def_property_readonly("input_phasor", [](const PyFrf& f) {
        py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(f.r().points.size()));
        auto w = a.mutable_unchecked<1>();
        for (std::size_t i = 0; i < f.r().points.size(); ++i) w(static_cast<py::ssize_t>(i)) = f.r().points[i].input;
        return a;
      })
      .def_property_readonly("output_phasor", [](const PyFrf& f) {
        py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(f.r().points.size()));
        auto w = a.mutable_unchecked<1>();
        for (std::size_t i = 0; i < f.r().points.size(); ++i) w(static_cast<py::ssize_t>(i)) = f.r().points[i].output;
        return a;
      })
      .def_property_readonly("status",
                             [](const PyFrf& f) {
                               std::vector<std::string> s;
                               for (const auto& p : f.r().points) s.emplace_back(freq::name(p.status));
                               return s;
                             })
      .def_property_readonly("isolation_response", [](const PyFrf& f) { return ratios(f.r().isolation); })
      .def_property_readonly("isolation_hz", [](const PyFrf& f) {
        return points_column(f.r().isolation, [](auto& p) { return p.frequency_hz; });
      })
      .def_property_readonly("figures", &derived_dict,
                             "The derived figures of `eostab freq`: bandwidth_hz, peak gain, peak |S|, isolation.")
      .def("__repr__", [](const PyFrf& f) {
        return "<eostab.FrequencyResponse " + f.r().controller + " " + freq::name(f.data->request.input) + " -> " +
               freq::name(f.data->request.output) + ": " + std::to_string(f.r().points.size()) + " points>";
      });

  py::class_<PyFrfSweep>(m, "FrequencySweep",
                         "The result of eostab.freq: one FrequencyResponse per controller and amplitude.")
      .def_property_readonly("responses",
                             [](const PyFrfSweep& s) {
                               std::vector<PyFrf> v;
                               for (std::size_t i = 0; i < s.data->responses.size(); ++i) v.push_back({s.data, i});
                               return v;
                             })
      .def_property_readonly("controllers",
                             [](const PyFrfSweep& s) {
                               std::vector<std::string> v;
                               for (const auto& r : s.data->responses)
                                 if (v.empty() || v.back() != r.controller) v.push_back(r.controller);
                               return v;
                             })
      .def_property_readonly("input", [](const PyFrfSweep& s) { return std::string(freq::name(s.data->request.input)); })
      .def_property_readonly("output",
                             [](const PyFrfSweep& s) { return std::string(freq::name(s.data->request.output)); })
      .def_property_readonly("frequencies_hz", [](const PyFrfSweep& s) { return copy_of(s.data->request.frequencies_hz); })
      .def(
          "__getitem__",
          [](const PyFrfSweep& s, const std::string& name) {
            for (std::size_t i = 0; i < s.data->responses.size(); ++i)
              if (s.data->responses[i].controller == name) return PyFrf{s.data, i};
            throw py::key_error(name);
          },
          py::arg("controller"), "The (first amplitude's) response of a controller, by name.")
      .def("__len__", [](const PyFrfSweep& s) { return s.data->responses.size(); })
      .def(
          "to_dict",
          [](const PyFrfSweep& s) {
            return to_python(freq::frf_json(*s.data->scenario.scenario, s.data->request, s.data->responses));
          },
          "frf.json of `eostab freq` as a dict (the same builder).")
      .def("__repr__", [](const PyFrfSweep& s) {
        return "<eostab.FrequencySweep " + std::string(freq::name(s.data->request.input)) + " -> " +
               freq::name(s.data->request.output) + ": " + std::to_string(s.data->responses.size()) + " responses of " +
               std::to_string(s.data->request.frequencies_hz.size()) + " points>";
      });
}

/// The optional output folder: checked, and the figures' gnuplot, before any work.
std::optional<std::string> out_arg(py::handle out, bool figures, const char* what) {
  if (out.is_none()) return std::nullopt;
  std::string o = path_of(out, "out");
  check_output_dir(o);
  if (figures && !have_gnuplot())
    throw OutputError(o + ": " + what + " needs gnuplot, which is not on the PATH (apt-get install gnuplot-nox, or "
                                        "figures=False); nothing was written");
  return o;
}

std::vector<std::string> names_arg(py::handle v, const char* what) {
  if (v.is_none()) return {};
  if (PyUnicode_Check(v.ptr())) return {v.cast<std::string>()};
  try {
    return v.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(what) + ": expected a name or a list of names");
  }
}

std::vector<double> numbers_arg(py::handle v, const char* what) {
  if (PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr())) return {v.cast<double>()};
  return real_vector(v, what);
}

PyFrfSweep freq_py(py::handle scenario, const std::string& input, const std::string& output, double from_hz,
                   double to_hz, int points, py::handle frequencies_hz, py::handle amplitudes, py::handle isolation_hz,
                   py::handle controllers, double settle_min_s, int settle_periods, int measure_periods,
                   double measure_min_s, double settle_tolerance, int max_settle_doublings, int harmonics,
                   bool keep_scenario_inputs, py::handle set, int jobs, py::handle out, bool figures,
                   py::handle progress) {
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  auto data = std::make_shared<FrfData>();
  data->scenario = scenario_with_set(scenario, set);
  const Scenario& sc = *data->scenario.scenario;
  freq::SteppedSineRequest& rq = data->request;
  const auto in = freq::parse_input(input);
  const auto o = freq::parse_output(output);
  if (!in) throw py::value_error("input: expected reference, base-rate, disturbance or plant-input (got \"" + input + "\")");
  if (!o) throw py::value_error("output: expected angle, error, rate, command or loop (got \"" + output + "\")");
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  rq.input = *in;
  rq.output = *o;
  rq.amplitudes = numbers_arg(amplitudes, "amplitudes");
  if (rq.input == freq::Input::kBaseRate) rq.isolation_hz = numbers_arg(isolation_hz, "isolation_hz");
  rq.controllers = names_arg(controllers, "controllers");
  rq.settings.settle_min_s = settle_min_s;
  rq.settings.settle_periods = settle_periods;
  rq.settings.measure_periods = measure_periods;
  rq.settings.measure_min_s = measure_min_s;
  rq.settings.settle_tolerance = settle_tolerance;
  rq.settings.max_settle_doublings = max_settle_doublings;
  rq.settings.harmonics = harmonics;
  rq.settings.keep_scenario_inputs = keep_scenario_inputs;
  rq.jobs = static_cast<unsigned>(jobs);
  const double nyq = freq::nyquist_hz(sc);
  with_arguments(kFreqArgs, [&] {
    rq.frequencies_hz = !frequencies_hz.is_none() ? real_vector(frequencies_hz, "frequencies_hz")
                                                  : freq::log_grid(from_hz, to_hz, points, nyq);
    freq::validate(sc, rq);
  });
  {  // the computing of every point at its longest, before any work (as the CLI)
    io::Estimate e;
    e.steps = freq::simulated_steps(sc, rq);
    e.steps_what = std::to_string(rq.frequencies_hz.size()) + " frequencies x " + std::to_string(rq.amplitudes.size()) +
                   " amplitudes x the controllers, each point at its longest";
    e.steps_remedy = "fewer points, a higher from_hz, fewer settling or measured periods";
    io::check_estimate(e, nullptr);
  }
  const std::optional<std::string> dir = out_arg(out, figures, "the Bode figure");
  std::atomic<bool> cancel{false};
  std::atomic<std::size_t> done{0};
  rq.cancel = &cancel;
  rq.points_done = &done;
  const std::size_t total = rq.frequencies_hz.size() * rq.amplitudes.size() *
                            (rq.controllers.empty() ? sc.controllers.size() : rq.controllers.size());
  const auto t0 = std::chrono::steady_clock::now();
  run_released([&] { data->responses = freq::stepped_sine(sc, rq); }, progress,
               [&] {
                 py::dict d;
                 d["done"] = done.load();
                 d["total"] = total;
                 d["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                 return d;
               },
               cancel);
  rq.cancel = nullptr;
  rq.points_done = nullptr;
  if (dir) {
    const py::gil_scoped_release nogil;
    io::OutputTransaction tx(*dir);
    freq::write_frf_outputs(tx, sc, rq, data->responses, figures);
    tx.commit();
  }
  return PyFrfSweep{data};
}

// ---- margins ---------------------------------------------------------------------

struct MarginsData {
  PyScenario scenario;
  freq::MarginsRequest request;
  std::vector<freq::ControllerMargins> results;
};

struct PyMargins {
  std::shared_ptr<const MarginsData> data;
};

constexpr std::initializer_list<ArgOf> kMarginsArgs{
    {"controllers", "controllers"},
    {"probe.step_rad", "probe_step_rad"},
    {"probe.duration_s", "probe_duration_s"},
    {"probe.sustain_ratio", "sustain_ratio"},
    {"probe.floor_fraction", "floor_fraction"},
    {"max_gain_factor", "max_gain"},
    {"gain_tolerance", "gain_tolerance"},
    {"max_delay_s", "max_delay_s"},
    {"coherence_threshold", "coherence_threshold"},
    {"from_hz", "loop_from_hz"},
    {"to_hz", "loop_to_hz"},
    {"points", "loop_points"},
    {"loop_frequencies_hz", "loop_from_hz"},
    {"injection_V", "injection_V"},
    {"amplitude_delays_s", "amplitude_delays_s"},
};

PyMargins margins_py(py::handle scenario, py::handle controllers, double probe_step_rad, double probe_duration_s,
                     double sustain_ratio, double floor_fraction, double max_gain, double gain_tolerance,
                     double max_delay_s, bool loop, double loop_from_hz, double loop_to_hz, int loop_points,
                     double injection_V, double coherence_threshold, py::handle amplitude_delays_s, py::handle set,
                     int jobs, py::handle out, bool figures, py::handle progress) {
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  auto data = std::make_shared<MarginsData>();
  data->scenario = scenario_with_set(scenario, set);
  const Scenario& sc = *data->scenario.scenario;
  freq::MarginsRequest& rq = data->request;
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  rq.controllers = names_arg(controllers, "controllers");
  rq.probe.step_rad = probe_step_rad;
  rq.probe.duration_s = probe_duration_s;
  rq.probe.sustain_ratio = sustain_ratio;
  rq.probe.floor_fraction = floor_fraction;
  rq.max_gain_factor = max_gain;
  rq.gain_tolerance = gain_tolerance;
  rq.max_delay_s = max_delay_s;
  rq.injection_V = injection_V;
  rq.coherence_threshold = coherence_threshold;
  if (!amplitude_delays_s.is_none()) rq.amplitude_delays_s = numbers_arg(amplitude_delays_s, "amplitude_delays_s");
  rq.jobs = static_cast<unsigned>(jobs);
  rq.loop_sweep = loop;
  with_arguments(kMarginsArgs, [&] {
    if (rq.loop_sweep) {
      const double nyq = freq::nyquist_hz(sc);
      rq.loop_frequencies_hz =
          freq::log_grid(loop_from_hz, loop_to_hz > 0.0 ? loop_to_hz : 0.9 * nyq, loop_points, nyq);
    }
    freq::validate(sc, rq);
  });
  io::check_estimate(freq::estimate(sc, rq), nullptr);
  const std::optional<std::string> dir = out_arg(out, figures && loop, "the loop figure");
  std::atomic<bool> cancel{false};
  rq.cancel = &cancel;
  const auto t0 = std::chrono::steady_clock::now();
  run_released([&] { data->results = freq::margins(sc, rq); }, progress,
               [&] {
                 py::dict d;
                 d["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                 return d;
               },
               cancel);
  rq.cancel = nullptr;
  if (dir) {
    const py::gil_scoped_release nogil;
    io::OutputTransaction tx(*dir);
    freq::write_margins_outputs(tx, sc, rq, data->results, figures);
    tx.commit();
  }
  return PyMargins{data};
}

// ---- jitter ----------------------------------------------------------------------

struct JitterData {
  PyScenario scenario;
  freq::JitterReport report;
};

struct PyJitter {
  std::shared_ptr<const JitterData> data;
};

PyJitter jitter_py(py::handle scenario, double window_s, std::size_t segment, double segment_s, py::handle controllers,
                   py::handle set, int jobs, py::handle out, bool figures) {
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  auto data = std::make_shared<JitterData>();
  data->scenario = scenario_with_set(scenario, set);
  if (jobs < 0) throw py::value_error("jobs: expected 0 (one thread per core) or a positive count (got " + std::to_string(jobs) + ")");
  freq::JitterSettings st;
  st.window_s = window_s;
  st.segment = segment;
  st.segment_s = segment_s;
  st.controllers = names_arg(controllers, "controllers");
  st.jobs = static_cast<unsigned>(jobs);
  const std::optional<std::string> dir = out_arg(out, figures, "the jitter figures");
  const Scenario& sc = *data->scenario.scenario;
  with_arguments({{"window_s", "window_s"}, {"segment", "segment"}, {"segment_s", "segment_s"}, {"controllers", "controllers"}},
                 [&] {
                   const py::gil_scoped_release nogil;
                   data->report = freq::analyze_jitter(sc, st);
                 });
  if (dir) {
    const py::gil_scoped_release nogil;
    io::OutputTransaction tx(*dir);
    freq::write_jitter_outputs(tx, sc, data->report, figures);
    tx.commit();
  }
  return PyJitter{data};
}

}  // namespace

void bind_freq(py::module_& m) {
  bind_frf_classes(m);
  const freq::SweepSettings ss;
  m.def("freq", &freq_py, py::arg("scenario"), py::kw_only(), py::arg("input") = "reference",
        py::arg("output") = "angle", py::arg("from_hz") = 0.1, py::arg("to_hz") = 50.0, py::arg("points") = 30,
        py::arg("frequencies_hz") = py::none(), py::arg("amplitudes") = 0.01,
        py::arg("isolation_hz") = std::vector<double>{1.0, 5.0, 10.0, 20.0}, py::arg("controllers") = py::none(),
        py::arg("settle_min_s") = ss.settle_min_s, py::arg("settle_periods") = ss.settle_periods,
        py::arg("measure_periods") = ss.measure_periods, py::arg("measure_min_s") = ss.measure_min_s,
        py::arg("settle_tolerance") = ss.settle_tolerance, py::arg("max_settle_doublings") = ss.max_settle_doublings,
        py::arg("harmonics") = ss.harmonics, py::arg("keep_scenario_inputs") = false, py::arg("set") = py::none(),
        py::arg("jobs") = 0, py::arg("out") = py::none(), py::arg("figures") = false,
        py::arg("progress") = py::none(),
        "Stepped-sine frequency response of every controller, as `eostab freq` (docs/freq.md): one\n"
        "simulation per frequency (and amplitude) on the scenario's real loop. The options are the\n"
        "command's (--from-hz -> from_hz, --amplitude -> amplitudes, --controller -> controllers, ...);\n"
        "out writes the command's files (frf.json, <controller>.frf.csv, with figures=True the Bode\n"
        "figure). The GIL is released; progress({done, total, elapsed_s}) is called about every 0.1 s;\n"
        "Ctrl-C (or a progress callback raising) stops the sweep with KeyboardInterrupt.");

  py::class_<PyMargins>(m, "Margins", "The result of eostab.margins (margins.json as typed fields).")
      .def_property_readonly("controllers",
                             [](const PyMargins& s) {
                               std::vector<std::string> v;
                               for (const auto& r : s.data->results) v.push_back(r.controller);
                               return v;
                             })
      .def(
          "__getitem__",
          [](const PyMargins& s, const std::string& name) {
            for (const auto& r : s.data->results)
              if (r.controller == name) {
                py::dict d;
                d["gain_margin_factor"] = r.gain.status == freq::SearchStatus::kFound ? py::object(py::float_(r.gain.factor)) : py::object(py::none());
                d["gain_status"] = freq::name(r.gain.status);
                d["delay_at_limit_cycle_s"] = r.delay_at_limit_cycle.status == freq::SearchStatus::kFound
                                                  ? py::object(py::float_(r.delay_at_limit_cycle.seconds))
                                                  : py::object(py::none());
                d["delay_status"] = freq::name(r.delay_at_limit_cycle.status);
                d["gain_margin_db"] = opt(r.classical.gain_margin_db);
                d["phase_margin_deg"] = opt(r.classical.phase_margin_deg);
                d["gain_crossover_hz"] = opt(r.classical.gain_crossover_hz);
                d["phase_crossover_hz"] = opt(r.classical.phase_crossover_hz);
                d["pm_over_wc_s"] = opt(r.classical.pm_over_wc_s);
                return d;
              }
            throw py::key_error(name);
          },
          py::arg("controller"), "One controller's margins: gain factor, delay at limit cycle, GM/PM.")
      .def(
          "loop",
          [](const PyMargins& s, const std::string& name) {
            for (const auto& r : s.data->results)
              if (r.controller == name) return ratios(r.classical.loop);
            throw py::key_error(name);
          },
          py::arg("controller"), "The measured loop L = -u_c/u_p (complex), at loop_frequency_hz(controller).")
      .def(
          "loop_frequency_hz",
          [](const PyMargins& s, const std::string& name) {
            for (const auto& r : s.data->results)
              if (r.controller == name) return points_column(r.classical.loop, [](auto& p) { return p.frequency_hz; });
            throw py::key_error(name);
          },
          py::arg("controller"))
      .def(
          "to_dict",
          [](const PyMargins& s) {
            return to_python(freq::margins_json(*s.data->scenario.scenario, s.data->request, s.data->results));
          },
          "margins.json of `eostab margins` (its --format json) as a dict.")
      .def("table",
           [](const PyMargins& s) {
             return freq::margins_table(*s.data->scenario.scenario, s.data->request, s.data->results);
           },
           "The text table `eostab margins` prints.");

  const freq::MarginsRequest mr;
  m.def("margins", &margins_py, py::arg("scenario"), py::kw_only(), py::arg("controllers") = py::none(),
        py::arg("probe_step_rad") = mr.probe.step_rad, py::arg("probe_duration_s") = mr.probe.duration_s,
        py::arg("sustain_ratio") = mr.probe.sustain_ratio, py::arg("floor_fraction") = mr.probe.floor_fraction,
        py::arg("max_gain") = mr.max_gain_factor, py::arg("gain_tolerance") = mr.gain_tolerance,
        py::arg("max_delay_s") = mr.max_delay_s, py::arg("loop") = true, py::arg("loop_from_hz") = 0.1,
        py::arg("loop_to_hz") = 0.0, py::arg("loop_points") = 40, py::arg("injection_V") = mr.injection_V,
        py::arg("coherence_threshold") = mr.coherence_threshold, py::arg("amplitude_delays_s") = py::none(),
        py::arg("set") = py::none(), py::arg("jobs") = 0, py::arg("out") = py::none(), py::arg("figures") = false,
        py::arg("progress") = py::none(),
        "Gain margin, delay at the limit cycle and the loop's GM/PM of every controller, as `eostab margins`\n"
        "(--no-loop -> loop=False, --max-gain -> max_gain, ...). out writes margins.json and the loop CSVs.\n"
        "The GIL is released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress callback\n"
        "raising) stops the search before its next probe run with KeyboardInterrupt.");

  py::class_<PyJitter>(m, "Jitter", "The result of eostab.jitter (jitter.json as typed fields).")
      .def_property_readonly("window_s", [](const PyJitter& j) { return j.data->report.window_s; })
      .def_property_readonly("controllers",
                             [](const PyJitter& j) {
                               std::vector<std::string> v;
                               for (const auto& c : j.data->report.controllers) v.push_back(c.controller);
                               return v;
                             })
      .def(
          "__getitem__",
          [](const PyJitter& j, const std::string& name) {
            for (const auto& c : j.data->report.controllers)
              if (c.controller == name) {
                py::dict d;
                d["diverged"] = c.diverged;
                d["rms_urad"] = c.rms_urad;
                d["peak_urad"] = c.peak_urad;
                d["mean_urad"] = c.mean_urad;
                d["frequency_hz"] = view_of(c.psd.frequency_hz, j.data);
                d["psd_urad2_per_hz"] = view_of(c.psd.density, j.data);
                d["cumulative_rms_urad"] = view_of(c.cumulative_rms_urad, j.data);
                d["variance_share_below_first_bin"] = c.variance_share_below_first_bin;
                return d;
              }
            throw py::key_error(name);
          },
          py::arg("controller"), "One controller's jitter: RMS, peak, PSD and cumulative RMS (numpy views).")
      .def("to_dict",
           [](const PyJitter& j) { return to_python(freq::jitter_json(*j.data->scenario.scenario, j.data->report)); },
           "jitter.json of `eostab jitter` (its --format json) as a dict.")
      .def("table", [](const PyJitter& j) { return freq::jitter_table(*j.data->scenario.scenario, j.data->report); });

  m.def("jitter", &jitter_py, py::arg("scenario"), py::kw_only(), py::arg("window_s") = 0.0, py::arg("segment") = 0,
        py::arg("segment_s") = 0.0, py::arg("controllers") = py::none(), py::arg("set") = py::none(),
        py::arg("jobs") = 0, py::arg("out") = py::none(), py::arg("figures") = false,
        "Line-of-sight jitter of every controller (RMS, PSD, cumulative RMS), as `eostab jitter`.");
}

}  // namespace eostab::python
