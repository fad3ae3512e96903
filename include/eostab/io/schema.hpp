// eostab: the table of scenario keys. Each key has a type, a unit, a default,
// a valid range, a description, a display label and symbol, and a default
// tuning range. The scenario loader validates against it, `eostab list`,
// `--help`, docs/scenario-format.md, the page's sliders and Python's
// docstrings print it, so none of them can drift.
//
// The controllers' sections are not written here: they are derived from the
// one declaration of each key in the core (describe() beside each Params
// struct, eostab/core/param.hpp) and from the controller registry
// (core::kLaws); tests/test_schema.cpp pins every derived copy.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace eostab::schema {

enum class Type { kReal, kInteger, kOddInteger, kString, kChoice, kBool };

struct Param {
  std::string key;
  Type type{Type::kReal};
  std::string unit;  ///< "" when dimensionless
  std::string description;
  double default_value{0.0};  ///< for kReal/kInteger/kOddInteger/kBool (0/1)
  std::string default_text;   ///< what the docs print as the default ("required" when required)
  bool required{false};
  double min{-std::numeric_limits<double>::infinity()};
  double max{std::numeric_limits<double>::infinity()};
  bool min_open{false};  ///< min excluded
  bool max_open{false};
  std::vector<std::string> choices;  ///< kChoice
  // Display and search (from the core's declaration for a controller key).
  std::string label;          ///< "initial switching gain F" (the key when empty)
  std::string symbol;         ///< "F", "α", "ω_o"
  std::string member;         ///< the C++ member / C field ("f_rad_s2"); "" for keys of no core struct
  std::string group;          ///< the C API sub-struct of the member ("nftsmc"); "" at the top level
  std::string applies_when;   ///< "" (always) or "KEY=V1,V2": only then does the key matter
  bool derived{false};        ///< computed from other keys unless given (a, b from R, Km, Ce, Ku, J)
  std::string derived_from;   ///< those keys, comma-separated ("resistance_ohm,torque_constant_Nm_per_A,...")
  bool log_scale{false};      ///< a slider's and a search's natural scale
  double tune_low{0};         ///< default tuning range, tune_low < tune_high when tunable
  double tune_high{0};
  bool tuned{false};          ///< in the default set of keys `eostab pareto` tunes
  [[nodiscard]] bool tunable() const noexcept { return tune_low < tune_high; }
};

struct Section {
  std::string path;   ///< "plant", "controller.i-nftsmc", "disturbance.sine", "" (top level)
  std::string title;  ///< how the file spells it: "[plant]", "[[controller]] type = \"i-nftsmc\""
  std::string description;
  std::vector<Param> params;
  std::vector<std::string> subtables;  ///< nested tables that are sections of their own
};

/// Every section, in documentation order.
[[nodiscard]] const std::vector<Section>& sections();
/// The section with this path; throws std::logic_error if there is none (a bug).
[[nodiscard]] const Section& section(std::string_view path);
/// The key in a section, or nullptr.
[[nodiscard]] const Param* find(const Section& s, std::string_view key);
/// "> 0", "[0, 1)", "one of: sign, saturation, tanh", ...
[[nodiscard]] std::string range_text(const Param& p);
/// Whether v lies in the key's range.
[[nodiscard]] bool in_range(const Param& p, double v);
/// Whether the key matters given the other values of its section: its
/// applies_when condition evaluated with `value_of(KEY)` (the current value of
/// a choice key, as text).
[[nodiscard]] bool applies(const Param& p, const std::function<std::string(const std::string&)>& value_of);
/// Types of a typed array ("controller", "disturbance", "reference").
[[nodiscard]] std::vector<std::string> types_of(std::string_view family);
/// One key as JSON: key, type, unit, description, default, required, range
/// (text), min, max (null when unbounded), min_open, max_open, choices, label,
/// symbol, member, group, applies_when, derived, derived_from, scale ("linear"/"log") and
/// tune (null, or {low, high, default: whether pareto tunes it}).
[[nodiscard]] nlohmann::json to_json(const Param& p);
/// The whole table (`eostab list --format json`): {"format": "eostab.keys",
/// "format_version": 1, "sections": [{path, title, description, subtables, params}]}.
[[nodiscard]] nlohmann::json table_json();
/// Markdown text of docs/scenario-format.md.
[[nodiscard]] std::string markdown();
/// Plain-text table of one section for `eostab list` / `--help`.
[[nodiscard]] std::string text_table(const Section& s);
/// Closest candidate by edit distance (for "did you mean"), or "" if none is close.
[[nodiscard]] std::string suggest(std::string_view bad, const std::vector<std::string>& candidates);

}  // namespace eostab::schema
