// eostab serve: what the page's API routes compute, as plain functions over
// request JSON, so they are tested without a socket (tests/test_serve_api.cpp)
// and the HTTP layer (eostab/serve/server.hpp) only moves bytes. Every input
// is validated here; a problem is an ApiError with its HTTP status and a
// message shaped like the CLI's (a scenario problem is ScenarioError's what(),
// a page value is named `--set KEY=VALUE` as on the command line).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eostab/analysis/run.hpp"
#include "eostab/io/error.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::serve {

/// What one request may ask of the simulator (docs/serve.md, "Limits").
struct Limits {
  std::size_t max_body_bytes{1u << 20};    ///< request body [bytes]; 413 beyond
  double max_duration_s{120.0};            ///< simulated time per scenario [s]
  std::int64_t max_steps{4'000'000};       ///< integration steps per request, summed over controllers
  std::int64_t max_samples{1'000'000};     ///< logged samples per request, summed over controllers
  std::size_t max_controllers{8};          ///< [[controller]] blocks per scenario
  std::size_t max_overrides{256};          ///< entries of "overrides"
  std::size_t min_points{16};              ///< pixel columns a request may ask for
  std::size_t max_points{4096};
};

/// An API failure: the HTTP status and the JSON body {"error": message, ...}.
class ApiError : public InputError {
 public:
  ApiError(int status, const std::string& message, nlohmann::json detail = nlohmann::json::object());
  [[nodiscard]] int status() const noexcept { return status_; }
  /// {"error": what(), "status": status, plus the detail's members}.
  [[nodiscard]] nlohmann::json body() const;

 private:
  int status_;
  nlohmann::json detail_;
};

/// The JSON body of a 400 for a ScenarioError: "error" is e.what() (the line
/// the CLI prints after "eostab: "), plus "file", "line", "column", "key" and,
/// when the culprit is an override, "set" ("KEY=VALUE") and "set_key" (KEY), so
/// the page can show the message beside that field.
[[nodiscard]] ApiError scenario_error(const ScenarioError& e);

/// A scenario as the page holds it: the TOML text (never a path), a label for
/// messages (the file name the browser read, or the startup file) and the
/// overrides, "KEY=VALUE" exactly as `--set` takes them.
struct ScenarioInput {
  std::string text;
  std::string source{"page.toml"};
  std::vector<std::string> overrides;
};

/// What a simulation request computed: the scenario and one result per
/// controller, in the scenario's order (shared with the client's cache).
struct PageRun {
  Scenario scenario;
  std::vector<std::shared_ptr<const ControllerRun>> runs;
};

/// How POST /api/simulate answers: JSON (the default), or the binary layout
/// of docs/serve.md ("Binary answers", version kBinaryVersion).
enum class Format { kJson, kBinary };
/// The element type of a binary answer's arrays.
enum class Dtype { kFloat32, kFloat64 };
/// The version of the binary layout (bytes 4-5 of an answer).
inline constexpr int kBinaryVersion = 1;

/// A simulation request (POST /api/simulate).
struct SimulateRequest {
  ScenarioInput scenario;
  std::string client;         ///< the page's id; "" = anonymous (no coalescing, no reuse)
  std::uint64_t seq{0};       ///< increases with every request of a client
  std::size_t points{800};    ///< pixel columns of the plots: min/max per column
  std::optional<double> t0_s;  ///< plotted window; the whole run when absent
  std::optional<double> t1_s;
  /// A preview: simulated at one coarse period (preview_scenario()), answered
  /// without metrics and labelled "preview": true; the exact run follows it.
  bool preview{false};
  /// A look-ahead: simulated into the client's store for a later revisit,
  /// answered without traces ({"lookahead": true, "simulated", "reused"}).
  bool lookahead{false};
  Format format{Format::kJson};
  Dtype dtype{Dtype::kFloat32};
};

/// Parses a body as JSON (400 "request body: malformed JSON ..." otherwise).
[[nodiscard]] nlohmann::json parse_body(const std::string& body);
/// {"scenario", "source", "overrides"} of a body; unknown members are a 400
/// unless listed in `also_allowed`.
[[nodiscard]] ScenarioInput parse_scenario_input(const nlohmann::json& body, const Limits& limits,
                                                 const std::vector<std::string>& also_allowed = {});
[[nodiscard]] SimulateRequest parse_simulate_request(const nlohmann::json& body, const Limits& limits);

/// The nesting of the text and of each override's value, bounded (io/parse.hpp)
/// before toml++ recurses into them; throws ScenarioError.
void check_depth(const ScenarioInput& in);
/// Loads a scenario from page input: check_depth, never opens a file
/// (FileAccess::kDeny), then applies the limits (400 naming the key and the limit).
[[nodiscard]] Scenario load_checked(const ScenarioInput& in, const Limits& limits);
/// The same limits on an already loaded scenario (the startup check of `eostab serve`).
void check_limits(const Scenario& sc, const Limits& limits);

/// GET /api/schema: every section and key of the key table (the same table as
/// `eostab list`), the metric columns of the table on the page, and the limits.
[[nodiscard]] nlohmann::json schema_json(const Limits& limits);

/// POST /api/parameters: the scenario's tunable parameters, grouped (each
/// controller by name, plant, friction, reference, each disturbance, ...), each
/// with its override key, value (from the text, else the key table default),
/// unit, valid range and the slider it gets (derived from the key table's
/// range: log scale for a positive real, docs/serve.md).
[[nodiscard]] nlohmann::json parameters_json(const ScenarioInput& in, const Limits& limits);

/// The values of the derived keys (schema::Param::derived: the plant's a and b
/// when computed from R, Km, Ce, Ku and J), by override key ("plant.a_per_s"),
/// computed by the simulator's own functions (MotorConstants::a_per_s(),
/// b_rad_s2_per_V(), eq. 2); a plant whose file gives a and b has none.
/// /api/parameters shows them read-only; every /api/simulate answer carries
/// them as "derived", for the scenario with its overrides.
[[nodiscard]] nlohmann::json derived_json(const Scenario& sc);

/// The slider of one key, given its current value: {"min", "max", "scale": "log"|"linear", "step"}.
[[nodiscard]] nlohmann::json slider_json(const schema::Param& p, double value);

/// The metric columns: key (as in metrics.json), label, unit, "better"
/// ("lower" or "none") and the printed format {"kind": "fixed"|"sci"|"general", "digits"}.
[[nodiscard]] nlohmann::json metric_columns_json();

/// For every metric with a "better" direction: the controllers with the best
/// value (ties all listed; diverged runs and undefined values take no part).
[[nodiscard]] nlohmann::json best_per_metric(const std::vector<std::shared_ptr<const ControllerRun>>& runs);

/// Min/max decimation of sampled signals for a plot `columns` pixels wide:
/// each column of the window [t0_s, t1_s] gives two points, its first and last
/// sample time, carrying the column's minimum and maximum in the order they
/// occur, so every extreme of the full trace stays visible. Windows with no more
/// than 2 samples per column are returned as they are. A series shorter than
/// `t_s` (a diverged run) gets NaN where it has no samples; non-finite samples
/// are skipped.
/// The window of the moving RMS of u sent with each controller ("u_rms_V",
/// eq. M1 of eostab/signal/signals.hpp, trailing): 20 ms, two decades above
/// the 10 kHz switching and short against the loop's ~1 s transient.
inline constexpr double kUEnvelopeWindowS = 0.02;

struct Decimated {
  std::vector<double> t_s;
  std::vector<std::vector<double>> series;
};
[[nodiscard]] Decimated decimate_minmax(std::span<const double> t_s, const std::vector<std::span<const double>>& series,
                                        double t0_s, double t1_s, std::size_t columns);

/// The body of a 200 from POST /api/simulate: the decimated traces (shared
/// time axis "t_s", "reference_rad", and per controller theta_rad, error_rad,
/// u_V, d, d_hat, u_rms_V: u's moving RMS over kUEnvelopeWindowS), each controller's metrics (metrics_json, full precision:
/// computed from the full trace), "best" and "seq". Plot values carry 6
/// significant digits. Written as text: JSON built without a DOM per sample.
/// A preview's answer has no "metrics" and no "best", and carries
/// "preview": true. With req.format == kBinary the answer is the binary layout
/// (docs/serve.md): "EOSB", the version (uint16 LE), the element size in bytes
/// (uint16 LE, 4 or 8), the header's length H (uint32 LE), H bytes of JSON
/// (this answer without its arrays, plus "binary": {"version", "dtype",
/// "length", "arrays"}, padded with spaces so that 12 + H is a multiple of 8), then each
/// array of "arrays" in that order, "length" little-endian values, NaN where
/// JSON has null, at full precision (float64) or rounded to float32.
[[nodiscard]] std::string simulate_response(const PageRun& run, const SimulateRequest& req,
                                            const nlohmann::json& extra = nlohmann::json::object());

/// POST /api/export: {"toml": scenario_toml(text, source, overrides) after a
/// comment header naming the source and the overrides, "filename":
/// "<name>-tuned.toml" ("<name>.toml" without overrides)}.
[[nodiscard]] nlohmann::json export_json(const ScenarioInput& in, const Limits& limits);

}  // namespace eostab::serve
