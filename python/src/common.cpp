// eostab Python bindings: conversions, exception types, GIL and Ctrl-C helpers.
#include "common.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <cstdint>
#include <sstream>
#include <string_view>
#include <utility>
#include <variant>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/io/input.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"

namespace eostab::python {

namespace {

// The exception types, created once by bind_errors and owned by the module
// for the life of the interpreter.
PyObject* g_scenario_error = nullptr;
PyObject* g_sweep_error = nullptr;
PyObject* g_output_error = nullptr;

PyObject* new_exception(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("eostab.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module holds a reference; this one stays ours
  return type;
}

/// The engine's messages name the command line's flags where a remedy needs
/// one; a Python caller reads the argument of the same meaning instead. One
/// row per phrase the bound engines write (longest first where one contains
/// another); tests/python/test_pythonic.py checks that none is left over.
constexpr std::pair<std::string_view, std::string_view> kFlagToArgument[] = {
    {"`eostab sweep SWEEP.toml --shard I/N --resume --out DIR`", "`eostab.sweep(SWEEP, shard=(I, N), resume=True, out=DIR)`"},
    {"pass --resume to continue it, or choose another --out", "pass resume=True to continue it, or choose another out folder"},
    {"finish it with --resume", "finish it with resume=True"},
    {"--shard: expected I/N with 0 <= I < N, e.g. 0/4", "shard: expected \"I/N\" or (I, N) with 0 <= I < N, e.g. \"0/4\""},
    {"split the sweep with --shard I/N", "split the sweep with shard=(I, N)"},
    {"split the sweep with --shard", "split the sweep with shard=(I, N)"},
    {"choose another --out", "choose another out folder"},
    {"lower --jobs", "lower jobs"},
    {"(--jobs ", "(jobs="},
};

std::string python_message(std::string text) {
  for (const auto& [flag, argument] : kFlagToArgument) {
    for (std::size_t at = text.find(flag); at != std::string::npos; at = text.find(flag, at + argument.size()))
      text.replace(at, flag.size(), argument);
  }
  return text;
}

/// Raises `type` (one of the module's exceptions) with the message and the
/// location of `e`: file, line, column and key, None where unknown.
void raise_located(PyObject* type, const InputError& e) {
  py::object inst = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", python_message(e.what()).c_str()));
  if (!inst) return;  // the call set the error
  inst.attr("file") = !e.file().empty() ? py::object(py::str(e.file())) : py::object(py::none());
  inst.attr("line") = e.line() > 0 ? py::object(py::int_(e.line())) : py::object(py::none());
  inst.attr("column") = e.line() > 0 ? py::object(py::int_(e.column())) : py::object(py::none());
  inst.attr("key") = e.key().empty() ? py::object(py::none()) : py::object(py::str(e.key()));
  PyErr_SetObject(type, inst.ptr());
}

void raise_scenario_error(const InputError& e) { raise_located(g_scenario_error, e); }

[[noreturn]] void fail_value(const std::string& source, const std::string& path, const std::string& message) {
  throw ScenarioError(source, 0, 0, path, message);
}

std::string type_name(py::handle v) { return py::str(py::type::handle_of(v).attr("__name__")); }

bool is_numpy_bool(py::handle v) {
  static PyObject* np_bool = [] {
    py::object t = py::module_::import("numpy").attr("bool_");
    return t.release().ptr();
  }();
  return PyObject_IsInstance(v.ptr(), np_bool) == 1;
}

bool is_mapping(py::handle v) {
  if (PyDict_Check(v.ptr())) return true;
  static PyObject* abc_mapping = [] {
    py::object t = py::module_::import("collections.abc").attr("Mapping");
    return t.release().ptr();
  }();
  return PyObject_IsInstance(v.ptr(), abc_mapping) == 1;
}

using TomlValue = std::variant<bool, std::int64_t, double, std::string, toml::table, toml::array>;

toml::table table_of(py::handle mapping, const std::string& path, const std::string& source, int depth);

[[noreturn]] void too_deep(const std::string& source, const std::string& path) {
  fail_value(source, path,
             "tables and arrays nested deeper than " + std::to_string(io::kMaxTomlDepth) +
                 " levels (the limit of every TOML input)");
}

/// The TOML form of v, `depth` tables/arrays down.
TomlValue toml_value(py::handle v, const std::string& path, const std::string& source, int depth) {
  if (PyBool_Check(v.ptr()) || is_numpy_bool(v)) return PyObject_IsTrue(v.ptr()) == 1;
  if (PyLong_Check(v.ptr()) || (PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr()))) {
    py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(v.ptr()));
    if (!i) throw py::error_already_set();
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow != 0)
      fail_value(source, path, "expected an integer that fits in 64 bits (got " + std::string(py::str(i)) + ")");
    return static_cast<std::int64_t>(x);
  }
  if (PyFloat_Check(v.ptr())) return PyFloat_AsDouble(v.ptr());
  if (PyUnicode_Check(v.ptr())) return v.cast<std::string>();
  if (is_mapping(v)) return table_of(v, path, source, depth + 1);
  if (PyList_Check(v.ptr()) || PyTuple_Check(v.ptr())) {
    if (depth + 1 > io::kMaxTomlDepth) too_deep(source, path);
    toml::array arr;
    std::size_t i = 0;
    for (py::handle item : v) {
      std::visit([&arr](auto&& x) { arr.push_back(std::move(x)); },
                 toml_value(item, path + "." + std::to_string(i++), source, depth + 1));
    }
    return arr;
  }
  if (PyObject_HasAttrString(v.ptr(), "__float__") == 1 && !PyBytes_Check(v.ptr())) {
    const double x = PyFloat_AsDouble(v.ptr());  // numpy.float32 and friends
    if (x == -1.0 && PyErr_Occurred()) throw py::error_already_set();
    return x;
  }
  fail_value(source, path,
             "expected a TOML value: a number, string, boolean, table (dict) or array (list) (got " +
                 (v.is_none() ? std::string("None; leave the key out for its default") : type_name(v)) + ")");
}

/// TOML text of a Python value, for a --set string (floats by repr: the
/// shortest text that reads back to the same double).
std::string toml_text(py::handle v, const std::string& key, int depth = 0) {
  if (depth > io::kMaxTomlDepth) too_deep("--set " + key, "");
  if (PyBool_Check(v.ptr()) || is_numpy_bool(v)) return PyObject_IsTrue(v.ptr()) == 1 ? "true" : "false";
  if (PyLong_Check(v.ptr()) || (PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr()))) {
    py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
    if (!i) throw py::error_already_set();
    return py::str(i);
  }
  if (PyFloat_Check(v.ptr()) ||
      (PyObject_HasAttrString(v.ptr(), "__float__") == 1 && !PyUnicode_Check(v.ptr()) && !PyBytes_Check(v.ptr()) &&
       !is_mapping(v) && !PyList_Check(v.ptr()) && !PyTuple_Check(v.ptr()))) {
    const double x = PyFloat_AsDouble(v.ptr());
    if (x == -1.0 && PyErr_Occurred()) throw py::error_already_set();
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    return py::repr(py::float_(x));
  }
  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static const py::handle dumps = py::object(py::module_::import("json").attr("dumps")).release();
  if (PyUnicode_Check(v.ptr())) return py::str(dumps(v, py::arg("ensure_ascii") = false));  // a TOML basic string
  if (PyList_Check(v.ptr()) || PyTuple_Check(v.ptr())) {
    std::string out = "[";
    for (py::handle item : v) out += (out.size() > 1 ? ", " : "") + toml_text(item, key, depth + 1);
    return out + "]";
  }
  if (is_mapping(v)) {
    std::string out = "{";
    for (py::handle k : v) {
      if (!PyUnicode_Check(k.ptr()))
        fail_value("--set " + key, "", "table keys must be strings (got " + type_name(k) + ")");
      out += std::string(out.size() > 1 ? ", " : " ") + std::string(py::str(dumps(k))) + " = " +
             toml_text(v[k], key, depth + 1);
    }
    return out + " }";
  }
  fail_value("--set " + key, "",
             "expected a TOML value: a number, string, boolean, table (dict) or array (list) (got " +
                 (v.is_none() ? std::string("None") : type_name(v)) + ")");
}

}  // namespace

void bind_errors(py::module_& m) {
  g_scenario_error = new_exception(m, "ScenarioError", PyExc_ValueError,
                                   "A scenario (or trace) that is not valid, with the CLI's one-line message\n"
                                   "'FILE:LINE:COL: KEY: what was expected (got VALUE)'.\n\n"
                                   "Attributes: file (the file, '--set KEY=VALUE' or '<dict>'), line and column\n"
                                   "(None when there is no place in a file), key (None when the error is not\n"
                                   "about one key).");
  for (const char* a : {"file", "line", "column", "key"})
    PyObject_SetAttrString(g_scenario_error, a, Py_None);  // defaults for instances made by hand
  g_sweep_error = new_exception(m, "SweepError", PyExc_ValueError,
                                "A bad sweep file, a shard mismatch or an incomplete merge (the CLI's exit status 2).\n\n"
                                "Attributes: file, line, column, key, as ScenarioError's (None when unknown).");
  g_output_error = new_exception(m, "OutputError", PyExc_OSError,
                                 "An output folder or file that cannot be written (the CLI's exit status 2).\n\n"
                                 "Attributes: file, line, column, key, as ScenarioError's (None when unknown).");
  for (PyObject* type : {g_sweep_error, g_output_error})
    for (const char* a : {"file", "line", "column", "key"}) PyObject_SetAttrString(type, a, Py_None);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      raise_scenario_error(e);
    } catch (const sweep::SweepError& e) {
      raise_located(g_sweep_error, e);
    } catch (const OutputError& e) {
      raise_located(g_output_error, e);
    } catch (const io::FileError& e) {  // a scenario or trace file that cannot be read: located at the file
      raise_scenario_error(e);
    } catch (const InputError& e) {  // any other bad input (eostab/io/error.hpp)
      PyErr_SetString(PyExc_ValueError, python_message(e.what()).c_str());
    } catch (const RunCancelled& e) {
      if (!PyErr_Occurred()) PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
}

py::object to_python(const nlohmann::json& j) {
  using V = nlohmann::json::value_t;
  switch (j.type()) {
    case V::null: return py::none();
    case V::boolean: return py::bool_(j.get<bool>());
    case V::number_integer: return py::int_(j.get<std::int64_t>());
    case V::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case V::number_float: return py::float_(j.get<double>());
    case V::string: return py::str(j.get_ref<const std::string&>());
    case V::array: {
      py::list l;
      for (const nlohmann::json& e : j) l.append(to_python(e));
      return l;
    }
    case V::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    case V::binary:
    case V::discarded: break;
  }
  return py::none();
}

py::object to_python(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    py::dict d;
    for (auto&& [k, v] : *t) d[py::str(std::string(k.str()))] = to_python(v);
    return d;
  }
  if (const auto* a = n.as_array()) {
    py::list l;
    for (const toml::node& e : *a) l.append(to_python(e));
    return l;
  }
  if (const auto* s = n.as_string()) return py::str(s->get());
  if (const auto* i = n.as_integer()) return py::int_(i->get());
  if (const auto* f = n.as_floating_point()) return py::float_(f->get());
  if (const auto* b = n.as_boolean()) return py::bool_(b->get());
  std::ostringstream os;  // date, time, date-time: the TOML text
  if (const auto* d = n.as_date()) os << d->get();
  else if (const auto* tm = n.as_time()) os << tm->get();
  else if (const auto* dt = n.as_date_time()) os << dt->get();
  return py::str(os.str());
}

namespace {
toml::table table_of(py::handle mapping, const std::string& path, const std::string& source, int depth) {
  if (depth > io::kMaxTomlDepth) too_deep(source, path);
  if (!is_mapping(mapping)) fail_value(source, path, "expected a table (a dict) (got " + type_name(mapping) + ")");
  toml::table t;
  py::object items = mapping.attr("items")();
  for (py::handle kv : items) {
    py::handle k = kv[py::int_(0)];
    if (!PyUnicode_Check(k.ptr()))
      fail_value(source, path,
                 "table keys must be strings (got " + type_name(k) + " " + std::string(py::repr(k)) + ")");
    const std::string key = k.cast<std::string>();
    const std::string child = path.empty() ? key : path + "." + key;
    std::visit([&t, &key](auto&& x) { t.insert_or_assign(key, std::move(x)); },
               toml_value(kv[py::int_(1)], child, source, depth));
  }
  return t;
}
}  // namespace

toml::table to_toml_table(py::handle mapping, const std::string& path, const std::string& source) {
  return table_of(mapping, path, source, 0);
}

std::vector<std::string> overrides_of(py::handle set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (is_mapping(set)) {
    py::object items = set.attr("items")();
    for (py::handle kv : items) {
      py::handle k = kv[py::int_(0)];
      if (!PyUnicode_Check(k.ptr()))
        throw py::type_error("set: keys must be strings like \"plant.inertia_kg_m2\" (got " + type_name(k) + ")");
      const std::string key = k.cast<std::string>();
      out.push_back(key + "=" + toml_text(kv[py::int_(1)], key));
    }
    return out;
  }
  if (PyList_Check(set.ptr()) || PyTuple_Check(set.ptr())) {
    for (py::handle s : set) {
      if (!PyUnicode_Check(s.ptr()))
        throw py::type_error("set: expected \"KEY=VALUE\" strings in the list (got " + type_name(s) + ")");
      out.push_back(s.cast<std::string>());
    }
    return out;
  }
  throw py::type_error("set: expected a dict {\"KEY\": value} or a list of \"KEY=VALUE\" strings (got " +
                       type_name(set) + ")");
}

void relocate(const ScenarioError& e, const std::string& source) {
  if (e.file() != source || e.line() <= 0) throw e;
  // what() = "FILE:LINE:COL: " + (KEY ? "KEY: " : "") + message
  const std::string where = e.file() + ":" + std::to_string(e.line()) + ":" + std::to_string(e.column()) + ": ";
  std::string message = std::string(e.what()).substr(where.size());
  if (!e.key().empty() && message.rfind(e.key() + ": ", 0) == 0) message = message.substr(e.key().size() + 2);
  throw ScenarioError(source, 0, 0, e.key(), message);
}

std::string read_text_file(const std::string& path, const io::InputKind& kind) { return io::read_input(path, kind); }

std::string path_of(py::handle p, const char* argument) {
  if (PyUnicode_Check(p.ptr())) return p.cast<std::string>();
  if (PyObject_HasAttrString(p.ptr(), "__fspath__") == 1) {
    py::object s = p.attr("__fspath__")();
    if (PyUnicode_Check(s.ptr())) return s.cast<std::string>();
  }
  throw py::type_error(std::string(argument) + ": expected a path (str or os.PathLike) (got " + type_name(p) + ")");
}

bool python_keep_going() {
  const py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() == 0;
}

std::string flags_as_arguments(std::string text, std::initializer_list<ArgOf> table) {
  for (const ArgOf& a : table) {
    const std::string_view flag(a.field);
    if (flag.size() < 3 || flag.substr(0, 2) != "--") continue;
    for (std::size_t at = text.find(flag); at != std::string::npos; at = text.find(flag, at)) {
      const std::size_t end = at + flag.size();
      // a whole flag only: "--delay" is not the start of "--delay-max"
      if (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) != 0 || text[end] == '-')) {
        at = end;
        continue;
      }
      text.replace(at, flag.size(), a.argument);
      at += std::string_view(a.argument).size();
    }
  }
  return text;
}

void check_progress(py::handle progress) {
  if (!progress.is_none() && PyCallable_Check(progress.ptr()) == 0)
    throw py::type_error("progress: expected a callable taking one dict, or None (got " +
                         std::string(py::str(py::type::handle_of(progress).attr("__name__"))) + ")");
}

void run_released(const std::function<void()>& work, py::handle progress, const std::function<py::dict()>& status,
                  std::atomic<bool>& cancel) {
  check_progress(progress);
  std::exception_ptr error;
  std::optional<py::error_already_set> python_error;  // destroyed with the GIL held
  {
    const py::gil_scoped_release nogil;
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mu);
      done = true;
      cv.notify_all();
    });
    for (bool last = false; !last;) {
      {
        std::unique_lock<std::mutex> lock(mu);
        last = cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; });
      }
      if (python_error) continue;  // stopping: only wait for the work
      const py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!progress.is_none()) progress(status());
      } catch (py::error_already_set& e) {
        python_error.emplace(std::move(e));
        cancel.store(true);
      }
    }
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (error) std::rethrow_exception(error);
}

void raise_interrupted(const char* what) {
  if (PyErr_Occurred()) throw py::error_already_set();
  throw std::runtime_error(std::string(what) + " was stopped");
}

py::array view_of(const std::vector<double>& data, std::shared_ptr<const void> owner) {
  auto* keep = new std::shared_ptr<const void>(std::move(owner));
  const py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<const void>*>(p); });
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(data.size())},
              {static_cast<py::ssize_t>(sizeof(double))}, data.data(), base);
  a.attr("setflags")(py::arg("write") = false);  // results are records: no writes behind the metrics' back
  return a;
}

py::array copy_of(const std::vector<double>& data) {
  py::array_t<double> a(static_cast<py::ssize_t>(data.size()));
  std::copy(data.begin(), data.end(), a.mutable_data());
  return a;
}

std::vector<double> real_vector(py::handle values, const char* name) {
  py::array a = py::array::ensure(values);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected a 1-D array of real numbers (got " + type_name(values) + ")");
  }
  if (a.ndim() != 1) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw py::value_error(std::string(name) + ": expected a 1-D array (got shape (" + shape + "))");
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + ": expected real numbers (float or integer dtype) (got dtype " +
                         std::string(py::str(a.dtype())) + ")");
  const auto d = py::array_t<double, py::array::forcecast>::ensure(a);
  if (!d) throw py::error_already_set();
  std::vector<double> out(static_cast<std::size_t>(d.size()));
  const auto r = d.unchecked<1>();
  for (py::ssize_t i = 0; i < d.size(); ++i) {
    const double x = r(i);
    if (!std::isfinite(x)) {
      throw py::value_error(std::string(name) + "[" + std::to_string(i) + "]: expected a finite number (got " +
                            std::string(py::repr(py::float_(x))) + ")");
    }
    out[static_cast<std::size_t>(i)] = x;
  }
  return out;
}

std::string num(double v) { return py::repr(py::float_(v)); }

}  // namespace eostab::python
