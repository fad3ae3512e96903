// eostab scenario loading, internal to src/sim: what the reader, the overrides,
// the plant import, the loader and the writer share. Every error is located:
// file, line, column and key (eostab/io/error.hpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "eostab/io/schema.hpp"
#include "eostab/io/text.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::detail {

using schema::Param;
using schema::Section;
using schema::Type;
using io::number_text;

/// A value for a message: a quoted string, a number as written, "a table", ...
[[nodiscard]] std::string describe_node(const toml::node& n);

/// Location of a node: "file:line:col", or the --set text for overridden values.
struct Where {
  std::string file;
  int line{0};
  int column{0};
};

/// Nodes put in place by --set, with the argument that did it: toml++ does
/// not copy source regions when a node is inserted, so errors about an
/// overridden value are located by this table (filled by apply_override,
/// valid while one load_scenario_string runs on this thread).
extern thread_local std::map<const toml::node*, std::string> t_set_nodes;
/// Nodes copied in from a plant file (`[plant] from = ...`), with their place
/// in that file (the copies lose their source regions, like --set nodes).
extern thread_local std::map<const toml::node*, Where> t_imported_nodes;

[[nodiscard]] Where where_of(const toml::node* n, const std::string& file);
[[noreturn]] void fail_at(const toml::node* n, const std::string& file, const std::string& key, const std::string& msg);
/// "FILE:LINE:COL" of a node, for messages that point at a second place.
[[nodiscard]] std::string place_of(const toml::node* n, const std::string& file);
/// The table at `key` of `root`, or nullptr; a located error if it is not a table.
[[nodiscard]] const toml::table* sub_table(const toml::table& root, const std::string& key, const std::string& file);
/// The array of tables [[key]], or nullptr; `key = []` is an empty array.
[[nodiscard]] const toml::array* array_of_tables(const toml::table& root, const std::string& key, const std::string& file);
/// The `type` of a typed table (controller, disturbance, reference), checked against the registry.
[[nodiscard]] std::string type_of(const toml::table& t, const std::string& family, const std::string& key_path,
                                  const std::string& file, const char* fallback);

/// Reads one table against one schema section.
class Reader {
 public:
  Reader(const toml::table& t, const Section& s, std::string prefix, const std::string& file)
      : t_(t), s_(s), prefix_(std::move(prefix)), file_(file) {
    check_unknown();
  }

  [[nodiscard]] std::string key_path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    const toml::node* n = t_.get(key);
    fail_at(n != nullptr ? n : &t_, file_, key_path(key), msg);
  }
  [[nodiscard]] bool has(const std::string& key) const { return t_.get(key) != nullptr; }
  /// Whether the value of `key` was put there by a --set.
  [[nodiscard]] bool from_set(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return n != nullptr && t_set_nodes.count(n) > 0;
  }
  /// Of several keys a constraint involves, the one to blame: one given by
  /// --set (the last change), else one written in the file, else the first.
  [[nodiscard]] std::string blame(const std::vector<std::string>& keys) const {
    for (const std::string& k : keys)
      if (from_set(k)) return k;
    for (const std::string& k : keys)
      if (has(k)) return k;
    return keys.front();
  }

  double real(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_value;
    double v = 0;
    if (n->is_floating_point()) v = *n->value<double>();
    else if (n->is_integer()) v = static_cast<double>(*n->value<std::int64_t>());
    else fail(key, "expected a number [" + p.unit + "], " + schema::range_text(p) + " (got " + describe_node(*n) + ")");
    if (!std::isfinite(v)) fail(key, "expected a finite number (got " + describe_node(*n) + ")");
    if (!schema::in_range(p, v)) fail(key, "expected " + schema::range_text(p) + " (got " + number_text(v) + ")");
    return v;
  }
  int odd(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return static_cast<int>(missing(p).default_value);
    if (!n->is_integer()) fail(key, "expected a positive odd integer (got " + describe_node(*n) + ")");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v <= 0 || v % 2 == 0 || v > 1000001)
      fail(key, "expected a positive odd integer up to 1000001 (got " + std::to_string(v) + ")");
    return static_cast<int>(v);
  }
  std::int64_t integer(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return static_cast<std::int64_t>(missing(p).default_value);
    if (!n->is_integer()) fail(key, "expected an integer, " + schema::range_text(p) + " (got " + describe_node(*n) + ")");
    const std::int64_t v = *n->value<std::int64_t>();
    if (!schema::in_range(p, static_cast<double>(v)))
      fail(key, "expected an integer " + schema::range_text(p) + " (got " + std::to_string(v) + ")");
    return v;
  }
  std::string str(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) {
      missing(p);
      return "";
    }
    if (!n->is_string()) fail(key, "expected a string (got " + describe_node(*n) + ")");
    return *n->value<std::string>();
  }
  std::string choice(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_text;
    if (!n->is_string()) fail(key, "expected " + schema::range_text(p) + " (got " + describe_node(*n) + ")");
    const std::string v = *n->value<std::string>();
    for (const std::string& c : p.choices)
      if (c == v) return v;
    const std::string hint = schema::suggest(v, p.choices);
    fail(key, "expected " + schema::range_text(p) + " (got \"" + v + "\")" +
                  (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
  }
  bool boolean(const std::string& key) const {
    const Param& p = param(key);
    const toml::node* n = t_.get(key);
    if (n == nullptr) return missing(p).default_value != 0.0;
    if (!n->is_boolean()) fail(key, "expected true or false (got " + describe_node(*n) + ")");
    return *n->value<bool>();
  }
  [[nodiscard]] const toml::table& table() const { return t_; }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  const Param& param(const std::string& key) const {
    const Param* p = schema::find(s_, key);
    if (p == nullptr) throw std::logic_error("schema lacks " + s_.path + "." + key);
    return *p;
  }
  const Param& missing(const Param& p) const {
    if (p.required)
      fail_at(&t_, file_, key_path(p.key),
              "missing required key (expected " + schema::range_text(p) + (p.unit.empty() ? "" : " [" + p.unit + "]") +
                  ")");
    return p;
  }
  void check_unknown() const {
    std::vector<std::string> known;
    for (const Param& p : s_.params) known.push_back(p.key);
    for (const std::string& sub : s_.subtables) known.push_back(sub);
    for (auto&& [k, node] : t_) {
      const std::string key(k.str());
      bool ok = false;
      for (const std::string& c : known) ok = ok || c == key;
      if (ok) continue;
      const std::string hint = schema::suggest(key, known);
      fail_at(&node, file_, key_path(key),
              "unknown key in " + (s_.path.empty() ? std::string("the top level") : s_.title) +
                  (hint.empty() ? "" : "; did you mean \"" + hint + "\"?"));
    }
  }

  const toml::table& t_;
  const Section& s_;
  std::string prefix_;
  const std::string& file_;
};

/// Applies one --set KEY=VALUE to the parsed document (overrides.cpp).
void apply_override(toml::table& root, const std::string& arg);
/// Resolves `[plant] from = "FILE"` (plant_import.cpp).
void import_plant_file(toml::table& root, const std::string& source, FileAccess files);
/// Parse, apply the overrides and resolve the plant file (scenario.cpp).
[[nodiscard]] toml::table prepared_root(std::string_view text, const std::string& source,
                                        const std::vector<std::string>& overrides, FileAccess files);
/// The validated Scenario of a prepared document (scenario.cpp).
[[nodiscard]] Scenario build(const toml::table& root, const std::string& file, FileAccess files);

/// One axis's plant and companion sections (scenario.cpp; docs there).
[[nodiscard]] AxisSpec read_axis(const toml::table* plant_table, const std::string& plant_section,
                                 const std::string& plant_path, const toml::table& holder, const std::string& at,
                                 const std::string& file);
/// A reference above the control Nyquist rate is refused (scenario.cpp).
void check_reference_band(const toml::table& holder, const std::string& at, const std::string& file,
                          const ReferenceSpec& ref, double control_period_s);
/// [base_motion] (scenario.cpp).
void read_base_motion(const toml::table& root, const std::string& file, FileAccess files, Scenario& sc);
/// Whether a base-rate CSV's first row that is no comment is the body-rate
/// header t_s,p_rad_s,q_rad_s,r_rad_s (gimbal_reader.cpp).
[[nodiscard]] bool body_rate_header(const std::string& text);
/// Parses a body-rate file into sc.gimbal.body; q also becomes sc.base_motion's profile (gimbal_reader.cpp).
void read_body_rates(const Reader& r, const std::string& text, const std::string& path, Scenario& sc);
/// [gimbal], [axis.yaw], [axis.pitch] (gimbal_reader.cpp), after [base_motion] and [simulation].
void read_gimbal(const toml::table& root, const std::string& file, FileAccess files, Scenario& sc);

/// Clears the location side tables around one load.
struct ClearSideTables {
  ClearSideTables() {
    t_set_nodes.clear();
    t_imported_nodes.clear();
  }
  ~ClearSideTables() {
    t_set_nodes.clear();
    t_imported_nodes.clear();
  }
  ClearSideTables(const ClearSideTables&) = delete;
  ClearSideTables& operator=(const ClearSideTables&) = delete;
};

}  // namespace eostab::detail
