// eostab: what made an output. Every file eostab writes (metrics.json,
// summary.json, the sweep manifest, report.md, the CSV traces) carries the
// same provenance block, built by provenance() alone:
//   format, format_version   the file's format (docs/output-format.md)
//   eostab_version, git_commit, git_dirty   the build (eostab/version.hpp)
//   scenario, scenario_source, scenario_hash, set   the input (null/[] when none)
// scenario_hash is "fnv1a64:" + 16 hex digits: FNV-1a 64 of the scenario's
// canonical TOML after every --set (what scenario_toml() writes), so the same
// scenario reached by different files or --set orders hashes the same.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace eostab {

namespace io {
class OutputTransaction;
}

/// FNV-1a 64 of `bytes`, continuing from `h` (the offset basis by default).
[[nodiscard]] std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL) noexcept;
/// "fnv1a64:" followed by the 16 lower-case hex digits of fnv1a64(text).
[[nodiscard]] std::string scenario_hash(std::string_view canonical_text);

/// The input side of a provenance block (empty fields become null).
struct ProvenanceInput {
  std::string scenario;         ///< its name
  std::string scenario_source;  ///< the file (or folder) it came from
  std::string scenario_hash;    ///< scenario_hash() of its canonical text
  std::vector<std::string> set; ///< every --set applied, in order
};
/// The input fields back from a block (for a file made from another's: a sweep
/// summary from its manifest); missing or null keys stay empty.
[[nodiscard]] ProvenanceInput provenance_input(const nlohmann::json& block);

/// The provenance block (a flat JSON object, keys as above).
[[nodiscard]] nlohmann::json provenance(std::string_view format, int format_version, const ProvenanceInput& in);

/// A CSV's provenance file (docs/output-format.md, "Provenance"): the name
/// of the file beside it, "NAME.csv" -> "NAME.provenance.json" (a folder in
/// the name is kept; a name without ".csv" gets ".provenance.json" appended).
/// A CSV eostab writes starts with its header, so that pandas' read_csv and
/// numpy's genfromtxt(names=True) read it with their defaults; what made it is
/// in this file.
[[nodiscard]] std::string provenance_sidecar_name(std::string_view csv_name);
/// The text of that file: {"file": the CSV's name without its folder,
/// "provenance": block}, as 2-space JSON with a final newline.
[[nodiscard]] std::string provenance_sidecar(std::string_view csv_name, const nlohmann::json& block);
/// The block of a provenance file's text (`source` names it in errors):
/// throws ScenarioError "SOURCE: ..." when it is not such a file.
[[nodiscard]] nlohmann::json provenance_from_sidecar(std::string_view text, const std::string& source);
/// Stages the CSV `name` (`text`: its header, then its rows) and its
/// provenance file in `tx`: how every writer of a whole CSV writes it.
void write_csv_with_provenance(io::OutputTransaction& tx, const std::string& name, std::string_view text,
                               const nlohmann::json& block);
/// The block as comment lines, one "# key: value" per key (one "# set:" line
/// per override), each ending in '\n': the header of a scenario file eostab
/// writes (tuned.toml), and of a CSV of the first layout (before the CSVs
/// started with their header; eostab's readers still read past them).
[[nodiscard]] std::string provenance_csv_comments(const nlohmann::json& block);
/// The inverse of provenance_csv_comments: the block of the '#' lines at the
/// top of a CSV text (reading stops at the first line that is not a comment).
/// Each "# key: value" line gives a key; the keys of the table above get
/// their types back (format_version an integer, git_dirty a boolean, "null"
/// for scenario, scenario_hash and scenario_source, every "# set:" line one
/// string of the array "set", [] when there is none); other values are JSON
/// literals (null, true, false, numbers) when they read as one, else strings.
/// Comment lines without "key: " are skipped. An empty object when the text
/// has no such line.
[[nodiscard]] nlohmann::json provenance_from_csv_comments(std::string_view text);
/// The block as a Markdown bullet list (for report.md and summary.md).
[[nodiscard]] std::string provenance_markdown(const nlohmann::json& block);

}  // namespace eostab
