// eostab: a scenario file (TOML), validated into plain structs whose fields
// mirror the file keys one to one. The key table lives in eostab/io/schema.hpp
// and drives validation, `eostab list`, `--help` and docs/scenario-format.md.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "eostab/core/controller.hpp"
#include "eostab/io/error.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/sim/plant.hpp"
#include "eostab/sim/actuator.hpp"
#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/gimbal_spec.hpp"
#include "eostab/sim/reference.hpp"
#include "eostab/sim/replay.hpp"
#include "eostab/sim/sensors.hpp"

namespace eostab {

enum class Integrator : int { kRk4 = 0, kEuler = 1 };

struct SimulationSpec {
  double dt_s{1e-4};              ///< integration step [s]
  double control_period_s{1e-4};  ///< controller period, a multiple of dt_s [s]
  double log_period_s{1e-3};      ///< logging period, a multiple of dt_s [s]
  Integrator integrator{Integrator::kRk4};
  double divergence_bound_rad{1e3};  ///< |θ| beyond this stops the run [rad]
  int computation_delay_samples{0};  ///< the command of tick k is applied at tick k + d
  bool measured_log{false};          ///< `eostab run` also writes <controller>.measured.csv
};

struct MetricsSpec {
  double settling_band{0.02};              ///< fraction of the step size
  double convergence_threshold_rad{1e-3};  ///< |e| threshold of convergence time [rad]
  double transient_s{5.0};                 ///< window excluded from steady-state metrics [s]
  double los_window_s{0.0};                ///< LOS jitter over the run's last los_window_s, 0 = off [s]
  double hf_cutoff_hz{100.0};              ///< cut-off of u_hf_rms_V's high-pass (CommandMetrics) [Hz]
};

struct ControllerSpec {
  std::string name;  ///< `name` key, else the type
  std::string type;  ///< "i-nftsmc", "nftsmc-fixed", "smc", "pid", "replay"
  core::ControllerParams<double> params;  ///< unused by "replay"
  /// "replay": the command file played open loop (shared, immutable).
  std::shared_ptr<const CommandProfile> replay;
  /// The yaw axis's parameters in a two-axis gimbal (`params` are the pitch
  /// axis's): the entry's keys, then [controller.yaw]'s, with the yaw
  /// axis's nominal model. Equal to `params` (but for the model) otherwise.
  core::ControllerParams<double> yaw_params;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  ///< file path (or "<string>")
  double duration_s{0.0};
  MotorConstants nominal;  ///< [plant]: what controller and observer use
  MotorConstants actual;   ///< [plant.actual]: the true plant (defaults to nominal)
  double initial_angle_rad{0.0};
  double initial_rate_rad_s{0.0};
  FrictionParams friction;
  std::vector<Disturbance> disturbances;
  ReferenceSpec reference;
  SimulationSpec simulation;
  MetricsSpec metrics;
  std::vector<ControllerSpec> controllers;
  std::uint64_t seed{0};       ///< top-level `seed`: all random inputs derive from it
  SensorSpec sensors;          ///< [sensors]: ideal unless set
  ActuatorSpec actuator;       ///< [actuator]: ideal unless set
  BaseMotionSpec base_motion;  ///< [base_motion]: fixed base unless set
  GimbalSpec gimbal;           ///< [gimbal], [axis.yaw]: a single pitch axis unless set (docs/two-axis.md)
  /// Every other file the load read (a base-rate profile CSV), as opened:
  /// what a sweep hashes so that --resume and merge notice a change.
  std::vector<std::string> input_files;
  /// "fnv1a64:<16 hex>" of the canonical TOML after the overrides (what
  /// scenario_toml() writes): the scenario_hash of every output's provenance.
  std::string hash;
  /// The overrides (--set KEY=VALUE) applied by the load, in order.
  std::vector<std::string> overrides;
};


/// Whether a load may open the files a scenario names (the [base_motion]
/// `file`). The page server (eostab/serve) loads text received in a request
/// with kDeny: a path written in a request is never opened; such a scenario
/// gets a ScenarioError at the `file` key instead.
enum class FileAccess { kAllow, kDeny };

/// Load and validate a scenario. `overrides` are "KEY=VALUE" strings (the CLI's
/// --set), applied before validation: "plant.inertia_kg_m2=0.7",
/// "controller.i-nftsmc.k=2.5" (controller by name), "disturbance.0.amplitude_rad_s2=0.2".
/// Throws ScenarioError.
[[nodiscard]] Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides = {});
[[nodiscard]] Scenario load_scenario_string(std::string_view text, const std::string& source_name,
                                            const std::vector<std::string>& overrides = {},
                                            FileAccess files = FileAccess::kAllow);

/// The scenario text with the overrides written in: a TOML document that
/// loads to the same Scenario as load_scenario_string(text, source, overrides).
/// Validated like a load (throws ScenarioError); comments and key order of the
/// original are not kept. This is how eostab writes a scenario back out (a
/// tuned scenario, an exported page state) without a serializer per field.
[[nodiscard]] std::string scenario_toml(std::string_view text, const std::string& source,
                                        const std::vector<std::string>& overrides = {},
                                        FileAccess files = FileAccess::kAllow);

/// A scenario text written to be read from `to_file` instead of `from_source`:
/// every relative path (each key named `file`: the base-motion or PSD profile,
/// a replay command file; the key table's only path keys) is rebased from the
/// folder of `from_source` to the folder of `to_file`, so the written file
/// runs where it is (`eostab validate DIR/tuned.toml`). Absolute paths, and a
/// text without a folder (source "<string>"), are kept. The text is re-emitted
/// in canonical form (as scenario_toml() writes it). Throws ScenarioError for
/// a text that does not parse.
[[nodiscard]] std::string rebase_scenario_paths(std::string_view toml_text, const std::string& from_source,
                                                const std::string& to_file);

/// Longest name that becomes a file or folder name [bytes].
inline constexpr std::size_t kMaxNameBytes = 100;

/// Names that become file or folder names (controller names, scenario names,
/// sweep names, figure ids) must be 1 to kMaxNameBytes characters from
/// A-Z a-z 0-9 - _ + (and '.' when `allow_dot`), starting with a letter or a
/// digit: no NUL, '/', "..", control characters or spaces. Returns "" for a
/// valid name, else the expectation, for a message.
[[nodiscard]] std::string name_problem(const std::string& name, bool allow_dot = false);

/// A string for a one-line message: in double quotes, with '"', '\\' and
/// control characters escaped as in TOML ("a\u0000x"), and text longer than 80
/// bytes shortened to its first 60 ("..." and the length).
[[nodiscard]] std::string quoted_text(const std::string& text);

/// Whether the scenario is a two-axis gimbal ([gimbal] axes = ["yaw", "pitch"]).
[[nodiscard]] inline bool is_two_axis(const Scenario& sc) noexcept { return sc.gimbal.two_axis; }
/// Throws ScenarioError "SOURCE: gimbal.axes: ENGINE takes single-axis
/// scenarios only, ..." for a two-axis scenario: what each engine that does
/// not take one yet calls first, instead of silently using the pitch axis.
void require_single_axis(const Scenario& sc, const std::string& engine);

/// Number of integration steps in duration_s (rounded to the nearest step).
[[nodiscard]] std::int64_t step_count(const Scenario& sc) noexcept;

/// The input fields of a provenance block for a scenario (its name, source,
/// Scenario::hash and Scenario::overrides).
[[nodiscard]] ProvenanceInput provenance_input(const Scenario& sc);
/// The provenance block of an output made from `sc`; `sc` may be null for
/// outputs that come from no scenario (metrics of a recorded log).
[[nodiscard]] nlohmann::json provenance(std::string_view format, int format_version, const Scenario* sc);

}  // namespace eostab
