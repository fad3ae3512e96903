// eostab: the one table of scenario keys. Each key has a type, a unit, a
// default, a valid range and a description. The scenario loader validates
// against it, `eostab list` and `--help` print it, and docs/scenario-format.md
// is generated from it, so the three cannot drift.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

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
/// Types of a typed array ("controller", "disturbance", "reference").
[[nodiscard]] std::vector<std::string> types_of(std::string_view family);
/// Markdown text of docs/scenario-format.md.
[[nodiscard]] std::string markdown();
/// Plain-text table of one section for `eostab list` / `--help`.
[[nodiscard]] std::string text_table(const Section& s);
/// Closest candidate by edit distance (for "did you mean"), or "" if none is close.
[[nodiscard]] std::string suggest(std::string_view bad, const std::vector<std::string>& candidates);

}  // namespace eostab::schema
