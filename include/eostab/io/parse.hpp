// eostab: parsing structured text (TOML, JSON) with bounded nesting.
//
// toml++ recurses once per key component and per nested table or array (a
// header `[a.a.a...]` of 50,000 components overflows the stack), and a deep
// JSON value is as deep to destroy. Every TOML and JSON text eostab parses
// goes through these functions, which first scan the text (a small lexer that
// knows strings, comments, headers, keys and values) and refuse anything
// nested deeper than the limit with a located error, before the parser sees it.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace eostab::io {

/// Key components plus table/array nesting along one path of a TOML document
/// (a scenario needs 4: [plant.actual], controller arrays, inline values).
inline constexpr int kMaxTomlDepth = 64;
/// Nesting of JSON arrays and objects (results.jsonl needs 3).
inline constexpr int kMaxJsonDepth = 64;

/// Throws ScenarioError "SOURCE:LINE:COL: malformed TOML: ..." at the first
/// place that nests deeper than kMaxTomlDepth.
void check_toml_depth(std::string_view text, const std::string& source);

/// check_toml_depth, then toml::parse; a parse error becomes ScenarioError
/// "SOURCE:LINE:COL: malformed TOML: DESCRIPTION".
[[nodiscard]] toml::table parse_toml(std::string_view text, const std::string& source);

/// JSON of one document (or one line of a JSONL file: `line` > 0 locates the
/// errors there). Throws ScenarioError "SOURCE[:LINE]: malformed JSON: ...".
[[nodiscard]] nlohmann::json parse_json(std::string_view text, const std::string& source, long long line = 0);

}  // namespace eostab::io
