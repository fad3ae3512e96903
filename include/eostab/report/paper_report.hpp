// eostab: what `eostab paper` reports, and how it is formatted. The claims
// file's content (what the paper says, and how each number is checked), the
// rows as measured, and the writers of report.md, metrics.json, the trace
// CSVs and the figures. Nothing here runs a simulation: the runner
// (eostab/paper/paper.hpp) fills a PaperSummary and hands it over.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "eostab/analysis/run.hpp"
#include "eostab/io/transaction.hpp"

namespace eostab {

/// A figure of the paper: one signal of every controller of one scenario.
struct FigureSpec {
  std::string id, title, scenario, signal;
  std::string label;  ///< the caption's label in report.md ("Fig. 2"), "" for none
};

/// How a row's number arose (paper.toml's `basis`): only an independent row
/// that holds confirms the paper; a calibrated one holds by construction.
enum class ClaimBasis : int {
  kIndependent = 0,   ///< "independent": nothing chosen to produce this number
  kCalibrated = 1,    ///< "calibrated": an open value was chosen so that it comes out
  kDerived = 2,       ///< "derived": computed from other rows' runs, not a calibration target
  kOwnThreshold = 3,  ///< "own-threshold": the paper gives no number; the bound is ours
};
inline constexpr std::array<ClaimBasis, 4> kClaimBases{ClaimBasis::kIndependent, ClaimBasis::kCalibrated,
                                                       ClaimBasis::kDerived, ClaimBasis::kOwnThreshold};
/// The file's and metrics.json's spelling: "independent", "calibrated", "derived", "own-threshold".
[[nodiscard]] const char* basis_name(ClaimBasis b) noexcept;
/// The basis spelled `text`, or nullopt.
[[nodiscard]] std::optional<ClaimBasis> parse_basis(std::string_view text) noexcept;

/// One number of the paper and how it is checked (a [[claim]] of paper.toml).
struct Claim {
  std::string text, source, kind, controller, baseline, metric, unit;
  std::vector<std::string> scenarios;
  std::vector<std::string> overrides;
  double paper{0};
  bool has_paper{false};
  double tolerance_pct{5.0};
  double tolerance_abs{0.0};
  std::string reason_all;
  std::map<std::string, std::string> reason_by_scenario;  ///< key "SCENARIO" or "SCENARIO@VARIANT"
  /// The basis of each row, by "SCENARIO" and "SCENARIO@VARIANT" (every
  /// row's key is present: load_claims() fills a variant's from its scenario's).
  std::map<std::string, ClaimBasis> basis_by_row;
  std::vector<std::string> variants;  ///< ids of [[variant]]s evaluated beside each row
  std::string section;                ///< id of a [[section]]: reported apart, not in the paper's tally
  /// claim.front: the row's gains are the controller's and the baseline's
  /// optima at one bound of one series of a shipped pareto.json (a path
  /// relative to the claims file's folder); the row holds only where both
  /// points are converged (docs/reproduction.md, "Equal effort").
  struct FrontRef {
    std::string file, effort, bound;  ///< bound as pareto::bound_text() writes it ("0.4:0.12:1500")
    int line{0}, column{0};
  };
  std::optional<FrontRef> front;
};

/// Another reading of an open choice, run beside the shipped one.
struct Variant {
  std::string id, title, controller, note;
  std::vector<std::string> overrides;
};

/// A table of rows beyond the paper's own comparison.
struct ClaimSection {
  std::string id, title, note;
};

/// A value the paper does not give, disclosed on the report's face.
struct Chosen {
  std::string what, scenario, key, value, unit, how;
  int line{0}, column{0};  ///< where the claims file gives it (for messages)
};

/// The claims file (scenarios/paper.toml), validated.
struct ClaimsFile {
  std::string path;
  std::vector<std::string> scenario_files;
  std::vector<FigureSpec> figures;
  std::vector<Claim> claims;
  std::vector<Variant> variants;
  std::vector<ClaimSection> sections;
  std::vector<Chosen> chosen;
};

struct ClaimRow {
  std::string text;
  std::string source;
  std::string scenario;  ///< scenario name (with the variant's overrides, if any)
  std::string unit;
  double paper{0};
  bool has_paper{false};
  double ours{0};
  bool has_ours{false};
  std::string difference;
  bool held{false};
  std::string reason;
  ClaimBasis basis{ClaimBasis::kIndependent};
  std::string variant;  ///< the [[variant]] id of a row run under another reading, empty = shipped
  std::string section;  ///< the [[section]] id of a row beyond the paper's comparison, empty = the paper's
};

struct PaperSummary {
  std::vector<ScenarioRun> runs;
  std::vector<ClaimRow> rows;
  std::string report_markdown;
  int claims{0};  ///< the paper's rows under the shipped reading
  int held{0};
  /// Rows and held rows per variant id and per section id.
  std::map<std::string, std::pair<int, int>> tally;
  /// The paper's rows under the shipped reading by basis: rows and held rows
  /// (every basis present, 0 when none).
  std::map<ClaimBasis, std::pair<int, int>> basis_tally;
  bool any_diverged{false};
};

/// What the report shows beyond the rows: the claims file, each run's label
/// (the scenario's name, or "NAME --set ..." for a variant's run), the runs
/// each variant compares, each chosen value as the scenario gives it, and the
/// sections other engines wrote (the theory check, the equal-effort fronts).
struct PaperReport {
  const ClaimsFile* claims{nullptr};
  const PaperSummary* summary{nullptr};
  std::string scenario_dir;             ///< provenance: where the scenarios came from
  std::vector<std::string> overrides;   ///< --set, applied to every scenario
  bool figures{true};
  std::vector<std::string> run_labels;  ///< one per summary->runs
  std::vector<bool> run_is_shipped;     ///< a scenario's own run (its traces are written), not a variant's
  std::map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> variant_runs;  ///< id -> (shipped, variant) runs
  std::vector<std::string> chosen_values;  ///< one per claims->chosen, as shown
  std::string engine_sections;             ///< Markdown of the theory and Pareto sections
};

/// The provenance block of every output of `eostab paper`.
[[nodiscard]] nlohmann::json paper_provenance(const std::string& scenario_dir, const std::vector<std::string>& overrides);

/// report.md.
[[nodiscard]] std::string paper_markdown(const PaperReport& report);

/// metrics.json, the shipped runs' traces (<scenario>/<controller>.csv), the
/// figures (figures/<id>.{png,svg}, when report.figures) and report.md, into `tx`.
void add_paper_outputs(const PaperReport& report, io::OutputTransaction& tx);

/// The tally by basis, one sentence: "6 of 19 rows confirm the paper
/// independently; 6 are calibrated to it (6 hold); ...".
[[nodiscard]] std::string basis_tally_line(const PaperSummary& summary);

/// The claims table as aligned plain text (for the terminal).
[[nodiscard]] std::string claims_text_table(const PaperSummary& summary);

/// A number as the report prints it: 4 significant digits, or %.3e when
/// below 1e-2 or from 1e5 (0 as "0").
[[nodiscard]] std::string paper_number(double v);

/// "E1" for the first row of section "equal-effort".
[[nodiscard]] std::string section_label(const std::string& section, int k);

}  // namespace eostab
