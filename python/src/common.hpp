// eostab Python bindings: what every area's bind_<area>() shares. Conversions
// between Python values, JSON and TOML, the exception types, and the helper
// that releases the GIL around engine calls while polling for Ctrl-C.
//
// The bindings convert types and release the GIL; they hold no control logic
// (docs/python.md). Every number comes from the same library the command line
// uses.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "eostab/io/input.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::python {

namespace py = pybind11;

// ---- areas (one file each, mirroring include/eostab/<area>/) -----------------
void bind_errors(py::module_& m);    // common.cpp: ScenarioError, SweepError, OutputError
void bind_sim(py::module_& m);       // sim.cpp: Scenario, load, simulate, simulate_many, compare, Run, Result
void bind_analysis(py::module_& m);  // analysis.cpp: metrics, Sweep, sweep, merge
void bind_core(py::module_& m);      // core.cpp: Controller, ControllerStatus
void bind_io(py::module_& m);        // io.cpp: keys (the scenario key table)
void bind_report(py::module_& m);    // report.cpp: paper
void bind_ident(py::module_& m);     // ident.cpp: identify, excite (Identification, Excitation)
void bind_freq(py::module_& m);      // freq.cpp: freq, margins, jitter (FrequencyResponse, Margins, Jitter)
void bind_tune(py::module_& m);      // tune.cpp: tune, theory, robustness (TuneResult, ...)
void bind_pareto(py::module_& m);    // pareto.cpp: pareto (ParetoResult), controller_style

// ---- conversions ---------------------------------------------------------------

/// JSON -> Python (null -> None, integers -> int, numbers -> float, objects -> dict).
[[nodiscard]] py::object to_python(const nlohmann::json& j);
/// TOML -> Python (tables -> dict, arrays -> list, dates -> their TOML text).
[[nodiscard]] py::object to_python(const toml::node& n);

/// A Python mapping as a TOML table. `path` names the position for messages
/// ("plant.inertia_kg_m2"). A value with no TOML form (None, an object)
/// raises ScenarioError("<dict>", key) with what was expected.
[[nodiscard]] toml::table to_toml_table(py::handle mapping, const std::string& path, const std::string& source);

/// The `set=` argument of load/from_dict/with_set as --set strings: a mapping
/// {KEY: value} (value written as TOML: 0.7, true, "tanh") or a sequence of
/// "KEY=VALUE" strings exactly as the CLI takes them.
[[nodiscard]] std::vector<std::string> overrides_of(py::handle set);

/// Re-raises a ScenarioError located in generated text (a dict turned into
/// TOML) as one that names only `source` and the key: the line and column of
/// text the user never saw would mislead.
[[noreturn]] void relocate(const ScenarioError& e, const std::string& source);

/// Text of an input file through the one door in (io/input.hpp: regular
/// files only, the kind's size limit, the CLI's messages).
[[nodiscard]] std::string read_text_file(const std::string& path, const io::InputKind& kind = io::kScenarioFile);

/// The program's data folder (scenarios/, log-formats/) found from the
/// module's own file, as the program finds it from its executable;
/// ScenarioError ending with `remedy` when there is none.
[[nodiscard]] std::filesystem::path module_data_dir(const char* remedy);

/// The path of a str or os.PathLike argument; TypeError otherwise.
[[nodiscard]] std::string path_of(py::handle p, const char* argument);

// ---- the GIL and Ctrl-C --------------------------------------------------------

/// For an engine's keep_going hook, called on the thread that released the
/// GIL: takes the GIL, runs the signal handlers, and returns false when one
/// raised (KeyboardInterrupt is then the pending Python error).
[[nodiscard]] bool python_keep_going();

/// Runs `work` (the engine call) on a thread of its own with the GIL
/// released. Meanwhile the calling thread, every 100 ms, takes the GIL, runs
/// Python's signal handlers and calls progress(status()) when `progress` is
/// not None (status() builds the dict, with the GIL held); once more when the
/// work is done. When either raises (KeyboardInterrupt from Ctrl-C or from
/// the callback), `cancel` is set (the engine's stop hook), the work is
/// awaited, and that Python error is raised. An exception of the work is
/// rethrown otherwise.
void run_released(const std::function<void()>& work, py::handle progress, const std::function<py::dict()>& status,
                  std::atomic<bool>& cancel);

/// A progress= argument: None or a callable (TypeError naming `progress` otherwise).
void check_progress(py::handle progress);

/// A library option's field (OptionError::key(), or the CLI flag an engine's
/// own check names, e.g. "--delay-max") and the Python argument of the same
/// meaning.
struct ArgOf {
  const char* field;
  const char* argument;
};
/// `text` with each CLI flag of `table` ("--duration") written as its argument ("duration_s").
[[nodiscard]] std::string flags_as_arguments(std::string text, std::initializer_list<ArgOf> table);

/// Runs `body`; an InputError whose key or location is a field of `table`
/// is raised as ValueError "ARGUMENT: what was expected (got ...)", the
/// argument named as Python calls it (the check is the library's own), and
/// the flags of the table its remedy names written as their arguments.
template <class F>
auto with_arguments(std::initializer_list<ArgOf> table, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const InputError& e) {
    for (const ArgOf& a : table)
      if (e.key() == a.field || (e.line() == 0 && e.file() == a.field))
        throw py::value_error(std::string(a.argument) + ": " + flags_as_arguments(e.message(), table));
    throw;
  }
}

/// After an engine call that returned early because python_keep_going said
/// so: raises the pending Python error (KeyboardInterrupt), or RuntimeError.
[[noreturn]] void raise_interrupted(const char* what);

// ---- arrays ----------------------------------------------------------------------

/// A read-only 1-D float64 array viewing `data` without a copy; `owner`
/// keeps the memory alive for as long as the array (or a view of it) lives.
[[nodiscard]] py::array view_of(const std::vector<double>& data, std::shared_ptr<const void> owner);

/// A 1-D float64 array copied from `data` (writeable, owned by numpy).
[[nodiscard]] py::array copy_of(const std::vector<double>& data);

/// An argument as a 1-D vector of finite doubles: any 1-D array or sequence
/// of real numbers (float or integer dtypes; bool, complex and object arrays
/// raise TypeError). `name` appears in the messages: "y[17]: expected a
/// finite number (got nan)".
[[nodiscard]] std::vector<double> real_vector(py::handle values, const char* name);

/// A number as Python prints it (repr of a float), for messages.
[[nodiscard]] std::string num(double v);

}  // namespace eostab::python
