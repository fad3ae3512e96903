// eostab serve: request parsing, limits, errors and the simulate/export
// bodies (eostab/serve/api.hpp).
#include "eostab/serve/api.hpp"

#include "eostab/signal/signals.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "eostab/io/output.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/analysis/run_json.hpp"

namespace eostab::serve {

namespace {

using nlohmann::json;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string kind_of(const json& j) {
  switch (j.type()) {
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::null: return "null";
    case json::value_t::discarded: return "nothing";
    default: return "a number";
  }
}

[[noreturn]] void bad_request(const std::string& message) { throw ApiError(400, "request body: " + message); }

void check_members(const json& body, const std::vector<std::string>& allowed) {
  for (auto it = body.begin(); it != body.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    bad_request("unknown key \"" + it.key() + "\" (expected: " + list + ")");
  }
}

/// A label for messages: the last path component, printable, at most 200 bytes.
std::string source_label(const std::string& s) {
  const std::size_t slash = s.find_last_of("/\\");
  std::string base = slash == std::string::npos ? s : s.substr(slash + 1);
  if (base.size() > 200) bad_request("source: expected a file name of at most 200 bytes (got " +
                                     std::to_string(base.size()) + ")");
  for (const char c : base)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) bad_request("source: expected a printable file name");
  return base.empty() ? std::string("page.toml") : base;
}

/// Appends a number with 6 significant digits (null when not finite): a plot 1000 px
/// tall needs 3 or 4; 6 keeps a zoomed axis smooth.
void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  out.append(buf, r.ptr);
}

void append_array(std::string& out, const std::vector<double>& v) {
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    append_number(out, v[i]);
  }
  out += ']';
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace

ApiError::ApiError(int status, const std::string& message, nlohmann::json detail)
    : InputError(message), status_(status), detail_(std::move(detail)) {}

nlohmann::json ApiError::body() const {
  json j = detail_.is_object() ? detail_ : json::object();
  j["error"] = what();
  j["status"] = status_;
  return j;
}

ApiError scenario_error(const ScenarioError& e) {
  json d = json::object();
  d["file"] = e.file();
  d["line"] = e.line();
  d["column"] = e.column();
  d["key"] = e.key();
  const std::string prefix = "--set ";
  if (e.file().rfind(prefix, 0) == 0) {
    const std::string set = e.file().substr(prefix.size());
    d["set"] = set;
    d["set_key"] = set.substr(0, set.find('='));
  }
  return ApiError(400, e.what(), d);
}

nlohmann::json parse_body(const std::string& body) {
  if (body.empty()) bad_request("empty (expected a JSON object)");
  json j;
  try {
    j = io::parse_json(body, "request body");  // nesting bounded before the parser recurses
  } catch (const ScenarioError& e) {
    // "request body: malformed JSON: [json.exception.parse_error.101] parse error at ..." -> without the bracket
    std::string what = e.what();
    const std::size_t tag = what.find("[json.exception.");
    const std::size_t end = tag == std::string::npos ? tag : what.find("] ", tag);
    if (end != std::string::npos) what.erase(tag, end + 2 - tag);
    throw ApiError(400, what);
  }
  if (!j.is_object()) bad_request("expected a JSON object (got " + kind_of(j) + ")");
  return j;
}

ScenarioInput parse_scenario_input(const nlohmann::json& body, const Limits& limits,
                                   const std::vector<std::string>& also_allowed) {
  std::vector<std::string> allowed{"scenario", "source", "overrides"};
  allowed.insert(allowed.end(), also_allowed.begin(), also_allowed.end());
  check_members(body, allowed);
  ScenarioInput in;
  const auto sc = body.find("scenario");
  if (sc == body.end()) bad_request("missing key \"scenario\" (the scenario's TOML text)");
  if (!sc->is_string()) bad_request("scenario: expected the TOML text as a string (got " + kind_of(*sc) + ")");
  in.text = sc->get<std::string>();
  if (const auto src = body.find("source"); src != body.end()) {
    if (!src->is_string()) bad_request("source: expected a string (got " + kind_of(*src) + ")");
    in.source = source_label(src->get<std::string>());
  }
  if (const auto ov = body.find("overrides"); ov != body.end()) {
    if (!ov->is_array()) bad_request("overrides: expected an array of \"KEY=VALUE\" strings (got " + kind_of(*ov) + ")");
    if (ov->size() > limits.max_overrides)
      bad_request("overrides: at most " + std::to_string(limits.max_overrides) + " entries (got " +
                  std::to_string(ov->size()) + ")");
    for (const json& o : *ov) {
      if (!o.is_string()) bad_request("overrides: expected \"KEY=VALUE\" strings (got " + kind_of(o) + ")");
      if (o.get_ref<const std::string&>().size() > 1024)
        bad_request("overrides: expected entries of at most 1024 bytes (got " +
                    std::to_string(o.get_ref<const std::string&>().size()) + ")");
      in.overrides.push_back(o.get<std::string>());
    }
  }
  return in;
}

SimulateRequest parse_simulate_request(const nlohmann::json& body, const Limits& limits) {
  SimulateRequest r;
  r.scenario = parse_scenario_input(body, limits, {"client", "seq", "points", "window", "preview", "lookahead", "format", "dtype"});
  for (const char* flag : {"preview", "lookahead"})
    if (const auto f = body.find(flag); f != body.end()) {
      if (!f->is_boolean()) bad_request(std::string(flag) + ": expected true or false (got " + dump(*f) + ")");
      (std::string(flag) == "preview" ? r.preview : r.lookahead) = f->get<bool>();
    }
  if (r.preview && r.lookahead) bad_request("preview and lookahead: expected one of them at most");

  if (const auto f = body.find("format"); f != body.end()) {
    if (!f->is_string() || (*f != "json" && *f != "binary"))
      bad_request("format: expected \"json\" or \"binary\" (got " + dump(*f) + ")");
    r.format = *f == "binary" ? Format::kBinary : Format::kJson;
  }
  if (const auto f = body.find("dtype"); f != body.end()) {
    if (!f->is_string() || (*f != "float32" && *f != "float64"))
      bad_request("dtype: expected \"float32\" or \"float64\" (got " + dump(*f) + ")");
    r.dtype = *f == "float64" ? Dtype::kFloat64 : Dtype::kFloat32;
  }
  if (const auto c = body.find("client"); c != body.end()) {
    if (!c->is_string()) bad_request("client: expected a string (got " + kind_of(*c) + ")");
    r.client = c->get<std::string>();
    const bool ok = !r.client.empty() && r.client.size() <= 64 &&
                    std::all_of(r.client.begin(), r.client.end(), [](char ch) {
                      return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                             ch == '-' || ch == '_' || ch == '.';
                    });
    if (!ok) bad_request("client: expected 1 to 64 characters of A-Z a-z 0-9 - _ . (got \"" + r.client + "\")");
  }
  if (const auto s = body.find("seq"); s != body.end()) {
    if (!s->is_number_integer() || (!s->is_number_unsigned() && s->get<std::int64_t>() < 0))
      bad_request("seq: expected a non-negative integer (got " + dump(*s) + ")");
    r.seq = s->get<std::uint64_t>();
  } else if (!r.client.empty()) {
    bad_request("seq: required with \"client\" (a number that increases with every request)");
  }
  if (const auto p = body.find("points"); p != body.end()) {
    if (!p->is_number_integer() || p->get<std::int64_t>() < static_cast<std::int64_t>(limits.min_points) ||
        p->get<std::int64_t>() > static_cast<std::int64_t>(limits.max_points))
      bad_request("points: expected an integer in [" + std::to_string(limits.min_points) + ", " +
                  std::to_string(limits.max_points) + "] (got " + dump(*p) + ")");
    r.points = static_cast<std::size_t>(p->get<std::int64_t>());
  }
  if (const auto w = body.find("window"); w != body.end() && !w->is_null()) {
    const bool ok = w->is_array() && w->size() == 2 && (*w)[0].is_number() && (*w)[1].is_number() &&
                    std::isfinite((*w)[0].get<double>()) && std::isfinite((*w)[1].get<double>()) &&
                    (*w)[0].get<double>() < (*w)[1].get<double>();
    if (!ok) bad_request("window: expected [t0_s, t1_s] with t0_s < t1_s, or null (got " + dump(*w) + ")");
    r.t0_s = (*w)[0].get<double>();
    r.t1_s = (*w)[1].get<double>();
  }
  if (r.lookahead && r.client.empty())
    bad_request("lookahead: requires \"client\" (a look-ahead fills that page's store)");
  return r;
}

void check_limits(const Scenario& sc, const Limits& limits) {
  const auto fail = [&](const std::string& key, const std::string& msg) {
    throw scenario_error(ScenarioError(sc.source, 0, 0, key, msg));
  };
  if (sc.controllers.size() > limits.max_controllers)
    fail("controller", "at most " + std::to_string(limits.max_controllers) +
                           " controllers per scenario in eostab serve (got " + std::to_string(sc.controllers.size()) +
                           ")");
  if (sc.duration_s > limits.max_duration_s)
    fail("duration_s", "at most " + num(limits.max_duration_s) +
                           " s of simulated time per request in eostab serve (--max-duration) (got " +
                           num(sc.duration_s) + ")");
  const auto n = static_cast<std::int64_t>(sc.controllers.size());
  const std::int64_t steps = step_count(sc) * n;
  if (steps > limits.max_steps)
    fail("simulation.dt_s", "at most " + std::to_string(limits.max_steps) +
                                " integration steps per request in eostab serve (--max-steps) (got " +
                                std::to_string(step_count(sc)) + " steps of " + num(sc.simulation.dt_s) + " s x " +
                                std::to_string(n) + " controllers = " + std::to_string(steps) + ")");
  const auto samples = static_cast<std::int64_t>(std::floor(sc.duration_s / sc.simulation.log_period_s + 1e-9)) + 1;
  if (samples * n > limits.max_samples)
    fail("simulation.log_period_s", "at most " + std::to_string(limits.max_samples) +
                                        " logged samples per request in eostab serve (got " + std::to_string(samples) +
                                        " x " + std::to_string(n) + " controllers)");
}

void check_depth(const ScenarioInput& in) {
  io::check_toml_depth(in.text, in.source);
  for (const std::string& o : in.overrides) {
    const std::size_t eq = o.find('=');
    if (eq != std::string::npos) io::check_toml_depth("v = " + o.substr(eq + 1), "--set " + o);
  }
}

Scenario load_checked(const ScenarioInput& in, const Limits& limits) {
  Scenario sc;
  try {
    check_depth(in);
    sc = load_scenario_string(in.text, in.source, in.overrides, FileAccess::kDeny);
  } catch (const ScenarioError& e) {
    throw scenario_error(e);
  }
  check_limits(sc, limits);
  return sc;
}

namespace {

void append_le(std::string& out, std::uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) out += static_cast<char>((v >> (8 * b)) & 0xff);
}

template <class T>
void append_values(std::string& out, const std::vector<double>& v) {
  constexpr double kMax = std::numeric_limits<T>::max();
  constexpr T kInf = std::numeric_limits<T>::infinity();
  for (const double x : v) {
    // NaN stays NaN (tested first: an ordered comparison with NaN raises FE_INVALID, which the
    // sanitizer stage traps); beyond float's range is ±inf, without FE_OVERFLOW.
    const T y = std::isnan(x) ? std::numeric_limits<T>::quiet_NaN()
                : x > kMax    ? kInf
                : x < -kMax   ? -kInf
                              : static_cast<T>(x);
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &y, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
    out.append(reinterpret_cast<const char*>(raw), sizeof(T));
  }
}

}  // namespace

std::string simulate_response(const PageRun& run, const SimulateRequest& req, const nlohmann::json& extra) {
  // The time base: the longest trace (a diverged run stops early; all share the log period).
  const Trace* base = nullptr;
  for (const auto& r : run.runs)
    if (base == nullptr || r->result.trace.size() > base->size()) base = &r->result.trace;
  std::vector<std::span<const double>> series;
  if (base != nullptr) series.emplace_back(base->theta_ref_rad);
  // u's moving RMS over kUEnvelopeWindowS (eq. M1), from every logged sample
  // before decimation: a switching law's command reads as a level, not a band
  std::vector<std::vector<double>> envelopes;
  envelopes.reserve(run.runs.size());
  const double log_s = run.scenario.simulation.log_period_s;
  const std::size_t window =
      log_s > 0 ? std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kUEnvelopeWindowS / log_s))) : 1;
  for (const auto& r : run.runs) envelopes.push_back(signal::moving_rms(r->result.trace.u_V, window));
  for (std::size_t i = 0; i < run.runs.size(); ++i) {
    const Trace& t = run.runs[i]->result.trace;
    series.emplace_back(t.theta_rad);
    series.emplace_back(t.error_rad);
    series.emplace_back(t.u_V);
    series.emplace_back(t.d);
    series.emplace_back(t.d_hat);
    series.emplace_back(envelopes[i]);
  }
  const double t_end = run.scenario.duration_s;
  const double t0 = std::clamp(req.t0_s.value_or(0.0), 0.0, t_end);
  const double t1 = std::clamp(req.t1_s.value_or(t_end), 0.0, t_end);
  const Decimated d = base != nullptr ? decimate_minmax(base->t_s, series, t0, t1, req.points) : Decimated{};
  const bool binary = req.format == Format::kBinary;
  static const std::vector<double> kNone;
  // In binary, the arrays are listed in the header and follow it; in JSON, they are inline.
  std::vector<std::string> names;
  std::vector<const std::vector<double>*> arrays;
  const auto array = [&](std::string& out, const std::string& name, const std::vector<double>& v) {
    if (binary) {
      names.push_back(name);
      arrays.push_back(&v);
      return;
    }
    out += ",\"" + name.substr(name.rfind('.') + 1) + "\":";
    append_array(out, v);
  };

  std::string out;
  out.reserve(binary ? 4096 : 64 + (d.t_s.size() + 1) * 12 * (series.size() + 1));
  out += "{\"seq\":" + std::to_string(req.seq);
  if (req.preview) out += ",\"preview\":true";
  out += ",\"scenario\":" + dump(run.scenario.name);
  out += ",\"source\":" + dump(run.scenario.source);
  out += ",\"duration_s\":" + dump(t_end);  // full precision: the page compares windows
  out += ",\"dt_s\":" + dump(run.scenario.simulation.dt_s);
  out += ",\"window\":[" + dump(t0) + "," + dump(t1) + "]";
  out += ",\"u_rms_window_s\":" + dump(static_cast<double>(window) * log_s);
  out += ",\"points\":" + std::to_string(req.points);
  array(out, "t_s", d.t_s);
  array(out, "reference_rad", d.series.empty() ? kNone : d.series[0]);
  out += ",\"controllers\":[";
  static constexpr const char* kColumns[] = {"theta_rad", "error_rad", "u_V", "d", "d_hat", "u_rms_V"};
  constexpr std::size_t kPerController = std::size(kColumns);
  for (std::size_t i = 0; i < run.runs.size(); ++i) {
    const ControllerRun& r = *run.runs[i];
    if (i) out += ',';
    out += "{\"name\":" + dump(r.result.controller);
    out += ",\"type\":" + dump(i < run.scenario.controllers.size() ? run.scenario.controllers[i].type : "");
    for (std::size_t c = 0; c < kPerController; ++c)
      array(out, "controllers[" + std::to_string(i) + "]." + kColumns[c], d.series[1 + kPerController * i + c]);
    if (!req.preview) out += ",\"metrics\":" + dump(metrics_json(r));
    out += "}";
  }
  out += "]";
  if (!req.preview) out += ",\"best\":" + dump(best_per_metric(run.runs));
  out += ",\"derived\":" + dump(derived_json(run.scenario));
  for (auto it = extra.begin(); it != extra.end(); ++it) out += "," + dump(it.key()) + ":" + dump(it.value());
  if (!binary) return out + "}";

  const bool f64 = req.dtype == Dtype::kFloat64;
  const std::size_t elem = f64 ? 8 : 4;
  json b{{"version", kBinaryVersion}, {"dtype", f64 ? "float64" : "float32"}, {"length", d.t_s.size()}, {"arrays", names}};
  std::string h = out + ",\"binary\":" + dump(b) + "}";
  while ((12 + h.size()) % 8 != 0) h += ' ';  // the arrays start 8-aligned; JSON allows trailing spaces
  const std::size_t offset = 12 + h.size();
  std::string bin;
  bin.reserve(offset + arrays.size() * d.t_s.size() * elem);
  bin += "EOSB";
  append_le(bin, kBinaryVersion, 2);
  append_le(bin, elem, 2);
  append_le(bin, h.size(), 4);
  bin += h;
  for (const std::vector<double>* a : arrays) {
    // Every array has t_s's length (decimate_minmax pads a short series with NaN).
    if (a->size() != d.t_s.size()) throw std::logic_error("simulate_response: an array shorter than t_s");
    if (f64) append_values<double>(bin, *a);
    else append_values<float>(bin, *a);
  }
  return bin;
}

nlohmann::json export_json(const ScenarioInput& in, const Limits& limits) {
  (void)limits;  // an exported file is for `eostab run`, which has no page limits
  std::string text;
  Scenario sc;
  try {
    check_depth(in);
    sc = load_scenario_string(in.text, in.source, in.overrides, FileAccess::kDeny);
    text = scenario_toml(in.text, in.source, in.overrides, FileAccess::kDeny);
  } catch (const ScenarioError& e) {
    throw scenario_error(e);
  }
  // Provenance as comments (eostab ignores them); control characters cannot break a line.
  std::string head = "# Exported by eostab serve from " + in.source + "\n";
  for (const std::string& o : in.overrides) {
    std::string clean = o;
    for (char& c : clean)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    head += "#   --set " + clean + "\n";
  }
  json j;
  j["toml"] = head + "\n" + text;
  // Not the original's name: saving the download beside it must not read as the file itself.
  j["filename"] = sc.name + (in.overrides.empty() ? ".toml" : "-tuned.toml");
  return j;
}

}  // namespace eostab::serve
