// eostab Python bindings, ident area: identify (the axis model from logs) and
// excite (an excitation command), calling the library entry points
// `eostab identify` and `eostab excite` call (app/cmd_identify.cpp,
// app/cmd_excite.cpp), with their options as keyword arguments and the log
// reader's flags (app/log_flags.cpp) as the same keywords.
#include <atomic>
#include <chrono>
#include <optional>

#include "common.hpp"
#include "eostab/ident/excite.hpp"
#include "eostab/ident/identify.hpp"
#include "eostab/ident/log_data.hpp"
#include "eostab/ident/report.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/io/log/dialect.hpp"
#include "eostab/io/log/format.hpp"
#include "eostab/io/log/log.hpp"
#include "eostab/io/log/table.hpp"
#include "eostab/io/log/transform.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab::python {

namespace {

struct IdentData {
  ident::IdentResult result;
  nlohmann::json extra;  ///< the options identification.json records beside the library's
};

struct PyIdent {
  std::shared_ptr<const IdentData> data;
  [[nodiscard]] const ident::IdentResult& r() const { return data->result; }
};

struct PyLogFit {
  std::shared_ptr<const IdentData> data;
  std::size_t index{0};
  [[nodiscard]] const ident::LogFit& f() const { return data->result.logs[index]; }
};

const char* fit_name(ident::FitOutput f) {
  return f == ident::FitOutput::kAngle ? "angle" : f == ident::FitOutput::kBoth ? "both" : "rate";
}

/// The log reader's arguments (as `eostab identify`'s and `eostab metrics`' log flags).
struct LogArgs {
  py::handle log_format, delimiter, decimal, where, join, join_time, resample_hz, command_scale, command_offset,
      quaternion, axis;
};

constexpr std::initializer_list<ArgOf> kLogArgs{
    {"delimiter", "delimiter"},     {"decimal", "decimal"},       {"where", "where"},
    {"resample_hz", "resample_hz"}, {"command_scale", "command_scale_V_per_unit"},
    {"command_offset", "command_offset_V"}, {"quaternion", "quaternion"}, {"axis", "axis"},
    {"log_format", "log_format"},   {"--time", "time_column"},    {"--command", "command_column"},
    {"--rate", "rate_column"},      {"--angle", "angle_column"},  {"--time-unit", "time_unit"},
    {"--command-unit", "command_unit"}, {"--rate-unit", "rate_unit"}, {"--angle-unit", "angle_unit"},
    {"--quaternion", "quaternion"},
};

std::vector<std::string> strings_arg(py::handle v, const char* what) {
  if (v.is_none()) return {};
  if (PyUnicode_Check(v.ptr()) || PyObject_HasAttrString(v.ptr(), "__fspath__") == 1) return {path_of(v, what)};
  std::vector<std::string> out;
  for (py::handle x : v) out.push_back(path_of(x, what));
  return out;
}

io::log::LogRequest identify_request(py::handle time_column, py::handle command_column, py::handle rate_column,
                                     py::handle angle_column, py::handle time_unit, py::handle command_unit,
                                     py::handle rate_unit, py::handle angle_unit, const LogArgs& l) {
  io::log::LogRequest r;
  // As `eostab identify`: the roles, named by the Python arguments in messages.
  r.time = {"t_s", "s", true, false, "time_column", "time_unit", ""};
  r.command = {"u_V", "V", true, false, "command_column", "command_unit", ""};
  r.rate = {"omega_rad_s", "rad/s", false, false, "rate_column", "rate_unit", ""};
  r.angle = {"theta_rad", "rad", false, false, "angle_column", "angle_unit", ""};
  with_arguments(kLogArgs, [&] {
    if (!l.log_format.is_none())
      io::log::apply_format(io::log::load_log_format(path_of(l.log_format, "log_format"),
                                                     module_data_dir("give log_format as a FILE.toml")),
                            r);
    const auto str = [](py::handle h) { return h.cast<std::string>(); };
    if (!time_column.is_none()) r.time.column = str(time_column);
    if (!command_column.is_none()) r.command.column = str(command_column);
    if (!rate_column.is_none()) r.rate.column = str(rate_column);
    if (!angle_column.is_none()) r.angle.column = str(angle_column);  // "" = not read (the CLI's --angle none)
    const auto unit = [&](io::log::RoleColumn& role, py::handle u) {
      if (u.is_none()) return;
      role.unit = str(u);
      role.unit_given = true;
    };
    unit(r.time, time_unit);
    unit(r.command, command_unit);
    unit(r.rate, rate_unit);
    unit(r.angle, angle_unit);
    r.rate.required = !rate_column.is_none();
    r.angle.required = !angle_column.is_none() && !r.angle.column.empty();
    if (!l.quaternion.is_none() && !angle_column.is_none())
      throw py::value_error("quaternion: give either angle_column or quaternion (W, X, Y, Z), not both");
    if (!l.delimiter.is_none()) r.dialect.delimiter = io::log::parse_delimiter(str(l.delimiter));
    if (!l.decimal.is_none()) {
      const std::string d = str(l.decimal);
      if (d != "." && d != ",") throw OptionError("decimal", "expected \".\" or \",\" (got \"" + d + "\")");
      r.dialect.decimal = d[0];
    }
    if (!l.where.is_none()) {
      r.where.clear();
      for (const std::string& w : strings_arg(l.where, "where")) r.where.push_back(io::log::parse_filter(w));
    }
    if (!l.join.is_none()) r.join = strings_arg(l.join, "join");
    if (!l.join_time.is_none()) r.join_time = str(l.join_time);
    if (!l.resample_hz.is_none()) r.resample_hz = l.resample_hz.cast<double>();
    if (!l.command_scale.is_none()) r.command_scale_V_per_unit = l.command_scale.cast<double>();
    if (!l.command_offset.is_none()) r.command_offset_V = l.command_offset.cast<double>();
    if (!l.quaternion.is_none()) r.quaternion = strings_arg(l.quaternion, "quaternion");
    if (!l.axis.is_none()) r.axis = io::log::parse_axis(str(l.axis));
    io::log::validate(r);
  });
  if (!r.quaternion.empty()) r.angle.required = true;
  return r;
}

template <class E>
E choice(const std::string& v, const char* arg, std::initializer_list<std::pair<const char*, E>> table) {
  std::string names;
  for (const auto& [n, e] : table) {
    if (v == n) return e;
    names += std::string(names.empty() ? "" : ", ") + n;
  }
  throw py::value_error(std::string(arg) + ": expected one of " + names + " (got \"" + v + "\")");
}

constexpr std::initializer_list<ArgOf> kIdentArgs{
    {"--delay-max", "delay_max_s"},
    {"--friction-smoothing", "friction_smoothing_rad_s"},
    {"--estimation-fraction", "estimation_fraction"},
    {"--inertia", "inertia_kg_m2"},
    {"--max-iterations", "max_iterations"},
    {"--substeps", "substeps"},
    {"--max-jitter", "max_jitter"},
    {"--saturation-V", "saturation_V"},
};

PyIdent identify_py(py::handle logs_arg, py::handle validate_arg, py::handle time_column, py::handle command_column,
                    py::handle rate_column, py::handle angle_column, py::handle time_unit, py::handle command_unit,
                    py::handle rate_unit, py::handle angle_unit, const std::string& friction,
                    double friction_smoothing_rad_s, bool offset, bool delay, double delay_max_s,
                    std::optional<double> estimation_fraction, const std::string& fit,
                    std::optional<double> inertia_kg_m2, int max_iterations, int substeps, double max_jitter,
                    const std::string& delay_search, std::optional<double> saturation_V, bool saturation_detect,
                    py::handle log_format, py::handle delimiter, py::handle decimal, py::handle where,
                    py::handle join, py::handle join_time, py::handle resample_hz, py::handle command_scale_V_per_unit,
                    py::handle command_offset_V, py::handle quaternion, py::handle axis, py::handle out, bool figures,
                    py::handle progress) {
  if (!out.is_none()) io::forget_reads();  // a writing call is a command of its own (io/input.hpp)
  const std::vector<std::string> logs = strings_arg(logs_arg, "logs");
  const std::vector<std::string> validation = strings_arg(validate_arg, "validate");
  if (logs.empty()) throw py::value_error("logs: expected at least one CSV log");
  check_progress(progress);
  ident::IdentOptions io;
  using FF = ident::FrictionForm;
  using FO = ident::FitOutput;
  io.friction = choice<FF>(friction, "friction",
                           {{"none", FF::kNone}, {"coulomb", FF::kCoulomb}, {"coulomb-stribeck", FF::kCoulombStribeck}});
  io.fit = choice<FO>(fit, "fit", {{"auto", FO::kAuto}, {"rate", FO::kRate}, {"angle", FO::kAngle}, {"both", FO::kBoth}});
  io.delay_search = choice<ident::DelaySearch>(
      delay_search, "delay_search", {{"profile", ident::DelaySearch::kProfile}, {"local", ident::DelaySearch::kLocal}});
  io.smoothing_rad_s = friction_smoothing_rad_s;
  io.offset = offset;
  io.delay = delay;
  io.delay_max_s = delay_max_s;
  // As the CLI: with separate validation logs the estimation logs are used whole, unless told otherwise.
  io.estimation_fraction = estimation_fraction ? *estimation_fraction : (!validation.empty() ? 1.0 : 0.7);
  io.inertia_kg_m2 = inertia_kg_m2;
  io.max_iterations = max_iterations;
  io.substeps = substeps;
  io.max_jitter = max_jitter;
  io.saturation_V = saturation_V;
  io.detect_saturation = saturation_detect;
  with_arguments(kIdentArgs, [&] { ident::validate(io); });
  {  // memory and computing before a log is parsed, as the CLI estimates them
    const io::InputKind log_kind{"a CSV log", io::kMaxCsvInputBytes};
    std::uint64_t rows = 0;
    for (const std::string& f : logs) rows += io::count_lines(f, log_kind);
    for (const std::string& f : validation) rows += io::count_lines(f, log_kind);
    io::check_estimate(io::estimate_rows(rows, 600, 8 * static_cast<std::uint64_t>(std::max(io.max_iterations, 1)),
                                         "the identification", "identify a shorter or decimated log"),
                       nullptr);
  }
  const io::log::LogRequest request =
      identify_request(time_column, command_column, rate_column, angle_column, time_unit, command_unit, rate_unit,
                       angle_unit,
                       {log_format, delimiter, decimal, where, join, join_time, resample_hz, command_scale_V_per_unit,
                        command_offset_V, quaternion, axis});
  io.time_unit_given = request.time.unit_given;
  std::optional<std::string> dir;
  if (!out.is_none()) {
    dir = path_of(out, "out");
    check_output_dir(*dir);
    if (figures && !have_gnuplot())
      throw OutputError(*dir + ": the figures need gnuplot, which is not on the PATH (apt-get install gnuplot-nox, "
                               "or figures=False); nothing was written");
  }
  auto data = std::make_shared<IdentData>();
  std::vector<ident::LogData> ld;
  std::atomic<bool> cancel{false};
  io.cancel = &cancel;
  const auto t0 = std::chrono::steady_clock::now();
  run_released(
      [&] {
        for (const auto& [files, v] : {std::pair{&logs, false}, std::pair{&validation, true}})
          for (const std::string& f : *files) ld.push_back(ident::log_data_from(io::log::read_log(f, request), request, v));
        data->result = ident::identify(ld, io);
      },
      progress,
      [&] {
        py::dict d;
        d["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return d;
      },
      cancel);
  data->result.options.cancel = nullptr;  // the result outlives the flag
  // What the CLI records beside the library's options (its column and unit flags, as given or defaulted).
  const auto given = [](py::handle h, const char* dflt) { return h.is_none() ? std::string(dflt) : h.cast<std::string>(); };
  const std::string angle = angle_column.is_none() ? "theta_rad" : angle_column.cast<std::string>();
  data->extra = {{"columns",
                  {{"time", given(time_column, "t_s")},
                   {"command", given(command_column, "u_V")},
                   {"rate", given(rate_column, "omega_rad_s")},
                   {"angle", angle.empty() ? std::string("none") : angle}}},
                 {"units",
                  {{"time", given(time_unit, "s")},
                   {"command", given(command_unit, "V")},
                   {"rate", given(rate_unit, "rad/s")},
                   {"angle", given(angle_unit, "rad")}}},
                 {"logs", logs},
                 {"validation_logs", validation}};
  if (dir) {
    const py::gil_scoped_release nogil;
    io::OutputTransaction tx(*dir);
    tx.write_file("identification.json", ident::identification_json(data->result, data->extra).dump(2) + "\n");
    tx.write_file("identified.toml", ident::identified_toml(data->result));
    if (figures) ident::write_identification_figures(data->result, tx);
    tx.commit();
  }
  return PyIdent{data};
}

py::dict estimates_dict(const std::vector<ident::Estimate>& es, int what) {
  py::dict d;
  for (const ident::Estimate& e : es) d[py::str(e.key)] = what == 0 ? e.value : what == 1 ? e.std_hac : e.std;
  return d;
}

struct PyExcitation {
  std::shared_ptr<const ident::Excitation> x;
  ident::ExciteOptions options;
};

}  // namespace

void bind_ident(py::module_& m) {
  py::class_<PyLogFit>(m, "LogFit", "The fit of one log of an identification: measured and simulated channels.")
      .def_property_readonly("source", [](const PyLogFit& f) { return f.f().source; })
      .def_property_readonly("validation_only", [](const PyLogFit& f) { return f.f().validation_only; })
      .def_property_readonly("sample_period_s", [](const PyLogFit& f) { return f.f().sample_period_s; })
      .def_property_readonly("split", [](const PyLogFit& f) { return f.f().split - f.f().first; },
                             "Index into t_s where the validation part begins.")
      .def_property_readonly("t_s", [](const PyLogFit& f) { return view_of(f.f().t_s, f.data); })
      .def_property_readonly("measured_rate_rad_s", [](const PyLogFit& f) { return view_of(f.f().measured_rate, f.data); })
      .def_property_readonly("simulated_rate_rad_s", [](const PyLogFit& f) { return view_of(f.f().simulated_rate, f.data); })
      .def_property_readonly("measured_angle_rad", [](const PyLogFit& f) { return view_of(f.f().measured_angle, f.data); })
      .def_property_readonly("simulated_angle_rad", [](const PyLogFit& f) { return view_of(f.f().simulated_angle, f.data); })
      .def_property_readonly("estimation_rate_pct", [](const PyLogFit& f) { return f.f().estimation_rate_pct; })
      .def_property_readonly("validation_rate_pct", [](const PyLogFit& f) { return f.f().validation_rate_pct; })
      .def_property_readonly("estimation_angle_pct", [](const PyLogFit& f) { return f.f().estimation_angle_pct; })
      .def_property_readonly("validation_angle_pct", [](const PyLogFit& f) { return f.f().validation_angle_pct; })
      .def("__repr__", [](const PyLogFit& f) { return "<eostab.LogFit " + f.f().source + ">"; });

  py::class_<PyIdent>(m, "Identification",
                      "The result of eostab.identify: the axis model w' = a w + b u(t - delay) - f(w) + d0\n"
                      "(docs/identify.md). parameters/std map each estimated key (a_per_s, b_rad_s2_per_V,\n"
                      "coulomb_rad_s2, ..., delay_s) to its value and Newey-West standard error.")
      .def_property_readonly("parameters", [](const PyIdent& p) { return estimates_dict(p.r().parameters, 0); })
      .def_property_readonly("std", [](const PyIdent& p) { return estimates_dict(p.r().parameters, 1); })
      .def_property_readonly("std_white", [](const PyIdent& p) { return estimates_dict(p.r().parameters, 2); })
      .def_property_readonly("units",
                             [](const PyIdent& p) {
                               py::dict d;
                               for (const auto& e : p.r().parameters) d[py::str(e.key)] = e.unit;
                               return d;
                             })
      .def_property_readonly("at_bound",
                             [](const PyIdent& p) {
                               std::vector<std::string> v;
                               for (const auto& e : p.r().parameters)
                                 if (e.at_bound) v.push_back(e.key);
                               return v;
                             })
      .def_property_readonly("a_per_s", [](const PyIdent& p) { return p.r().value_or("a_per_s", 0.0); })
      .def_property_readonly("b_rad_s2_per_V", [](const PyIdent& p) { return p.r().value_or("b_rad_s2_per_V", 0.0); })
      .def_property_readonly("delay_s", [](const PyIdent& p) { return p.r().value_or("delay_s", 0.0); })
      .def_property_readonly("fitted", [](const PyIdent& p) { return std::string(fit_name(p.r().fitted)); })
      .def_property_readonly("noise_rate_rad_s", [](const PyIdent& p) { return p.r().noise_rate_rad_s; })
      .def_property_readonly("noise_angle_rad", [](const PyIdent& p) { return p.r().noise_angle_rad; })
      .def_property_readonly("estimation_rate_pct", [](const PyIdent& p) { return p.r().estimation_rate_pct; })
      .def_property_readonly("validation_rate_pct", [](const PyIdent& p) { return p.r().validation_rate_pct; })
      .def_property_readonly("estimation_angle_pct", [](const PyIdent& p) { return p.r().estimation_angle_pct; })
      .def_property_readonly("validation_angle_pct", [](const PyIdent& p) { return p.r().validation_angle_pct; })
      .def_property_readonly("iterations", [](const PyIdent& p) { return p.r().iterations; })
      .def_property_readonly("residuals", [](const PyIdent& p) { return p.r().residuals; })
      .def_property_readonly("condition_number", [](const PyIdent& p) { return p.r().condition_number; })
      .def_property_readonly("warnings", [](const PyIdent& p) { return p.r().warnings; })
      .def_property_readonly("correlation", [](const PyIdent& p) { return p.r().correlation_hac; })
      .def_property_readonly("logs",
                             [](const PyIdent& p) {
                               std::vector<PyLogFit> v;
                               for (std::size_t i = 0; i < p.r().logs.size(); ++i) v.push_back({p.data, i});
                               return v;
                             })
      .def("to_dict", [](const PyIdent& p) { return to_python(ident::identification_json(p.r(), p.data->extra)); },
           "identification.json of `eostab identify` as a dict (the same builder).")
      .def("to_toml", [](const PyIdent& p) { return ident::identified_toml(p.r()); },
           "identified.toml: the plant section a scenario takes with `[plant] from = \"identified.toml\"`.")
      .def("__repr__", [](const PyIdent& p) {
        return "<eostab.Identification a_per_s=" + num(p.r().value_or("a_per_s", 0.0)) +
               " b_rad_s2_per_V=" + num(p.r().value_or("b_rad_s2_per_V", 0.0)) + ">";
      });

  const ident::IdentOptions d;
  m.def("identify", &identify_py, py::arg("logs"), py::kw_only(), py::arg("validate") = py::none(),
        py::arg("time_column") = py::none(), py::arg("command_column") = py::none(),
        py::arg("rate_column") = py::none(), py::arg("angle_column") = py::none(), py::arg("time_unit") = py::none(),
        py::arg("command_unit") = py::none(), py::arg("rate_unit") = py::none(), py::arg("angle_unit") = py::none(),
        py::arg("friction") = "coulomb", py::arg("friction_smoothing_rad_s") = d.smoothing_rad_s,
        py::arg("offset") = false, py::arg("delay") = false, py::arg("delay_max_s") = d.delay_max_s,
        py::arg("estimation_fraction") = py::none(), py::arg("fit") = "auto", py::arg("inertia_kg_m2") = py::none(),
        py::arg("max_iterations") = d.max_iterations, py::arg("substeps") = d.substeps,
        py::arg("max_jitter") = d.max_jitter, py::arg("delay_search") = "profile",
        py::arg("saturation_V") = py::none(), py::arg("saturation_detect") = true, py::arg("log_format") = py::none(),
        py::arg("delimiter") = py::none(), py::arg("decimal") = py::none(), py::arg("where") = py::none(),
        py::arg("join") = py::none(), py::arg("join_time") = py::none(), py::arg("resample_hz") = py::none(),
        py::arg("command_scale_V_per_unit") = py::none(), py::arg("command_offset_V") = py::none(),
        py::arg("quaternion") = py::none(), py::arg("axis") = py::none(), py::arg("out") = py::none(),
        py::arg("figures") = false, py::arg("progress") = py::none(),
        "Identify the axis model from recorded logs (a path or a list), as `eostab identify`: the options\n"
        "are its flags (--rate COL -> rate_column, --inertia -> inertia_kg_m2, --no-saturation-detect ->\n"
        "saturation_detect=False, --angle none -> angle_column=\"\", the log reader's --log-format ...\n"
        "--axis alike). out writes identification.json and identified.toml (figures=True: the fit figures).\n"
        "Returns an Identification; to_lti() gives the identified plant for scipy.signal. The GIL is\n"
        "released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress callback raising) stops\n"
        "the fit before its next solver run with KeyboardInterrupt.");

  py::class_<PyExcitation>(m, "Excitation", "The result of eostab.excite: the command t_s, u_V to play on the axis.")
      .def_property_readonly("t_s", [](const PyExcitation& e) { return view_of(e.x->t_s, e.x); })
      .def_property_readonly("u_V", [](const PyExcitation& e) { return view_of(e.x->u_V, e.x); })
      .def_property_readonly("period_s", [](const PyExcitation& e) { return e.x->period_s; })
      .def_property_readonly("periods", [](const PyExcitation& e) { return e.x->periods; })
      .def_property_readonly("band_lo_hz", [](const PyExcitation& e) { return e.x->band_lo_hz; })
      .def_property_readonly("band_hi_hz", [](const PyExcitation& e) { return e.x->band_hi_hz; })
      .def_property_readonly("prbs_order", [](const PyExcitation& e) { return e.x->prbs_order; })
      .def_property_readonly("hold_samples", [](const PyExcitation& e) { return e.x->hold_samples; })
      .def_property_readonly("crest_factor", [](const PyExcitation& e) { return e.x->crest_factor; })
      .def_property_readonly("rms_V", [](const PyExcitation& e) { return e.x->rms_V; })
      .def("to_csv", [](const PyExcitation& e) { return ident::excitation_csv(*e.x); },
           "The CSV body `eostab excite` writes after its provenance comments (header t_s,u_V).")
      .def("__repr__", [](const PyExcitation& e) {
        return "<eostab.Excitation " + std::to_string(e.x->u_V.size()) + " samples, " + num(e.x->period_s) +
               " s period>";
      });

  const ident::ExciteOptions xo;
  m.def(
      "excite",
      [](const std::string& signal, double amplitude_V, double mean_V, py::handle band_hz, double duration_s,
         double sample_rate_hz, int periods, int lines, std::uint64_t seed, double limit_V) {
        ident::ExciteOptions e;
        e.signal = choice<ident::ExciteSignal>(
            signal, "signal", {{"prbs", ident::ExciteSignal::kPrbs}, {"multisine", ident::ExciteSignal::kMultisine}});
        const std::vector<double> band = real_vector(band_hz, "band_hz");
        if (band.size() != 2) throw py::value_error("band_hz: expected (LOW, HIGH) in Hz, e.g. (0.1, 20)");
        e.f_lo_hz = band[0];
        e.f_hi_hz = band[1];
        e.amplitude_V = amplitude_V;
        e.mean_V = mean_V;
        e.duration_s = duration_s;
        e.sample_rate_hz = sample_rate_hz;
        e.periods = periods;
        e.lines = lines;
        e.seed = seed;
        e.limit_V = limit_V;
        const std::initializer_list<ArgOf> args{{"--amplitude", "amplitude_V"}, {"--mean", "mean_V"},
                                                {"--band", "band_hz"},          {"--duration", "duration_s"},
                                                {"--sample-rate", "sample_rate_hz"}, {"--periods", "periods"},
                                                {"--lines", "lines"},           {"--seed", "seed"},
                                                {"--limit", "limit_V"}};
        auto x = with_arguments(args, [&] { return std::make_shared<const ident::Excitation>(ident::make_excitation(e)); });
        return PyExcitation{std::move(x), e};
      },
      py::kw_only(), py::arg("signal") = "prbs", py::arg("amplitude_V") = xo.amplitude_V, py::arg("mean_V") = xo.mean_V,
      py::arg("band_hz") = py::make_tuple(xo.f_lo_hz, xo.f_hi_hz), py::arg("duration_s") = xo.duration_s,
      py::arg("sample_rate_hz") = xo.sample_rate_hz, py::arg("periods") = xo.periods, py::arg("lines") = xo.lines,
      py::arg("seed") = xo.seed, py::arg("limit_V") = xo.limit_V,
      "An excitation command (PRBS or multisine) as `eostab excite` writes it (--amplitude -> amplitude_V,\n"
      "--band LOW:HIGH -> band_hz=(LOW, HIGH), ...). Returns an Excitation (t_s, u_V arrays, to_csv()).");
}

}  // namespace eostab::python
