// eostab Python bindings: the types of the sim area that other areas use
// (a Scenario argument, a Run result).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "eostab/analysis/run.hpp"

namespace eostab::python {

/// eostab.Scenario: the TOML text it came from, its source and overrides (so
/// that with_set, to_toml and pickling reload the same text the same way,
/// with errors located in the user's file), and the validated Scenario.
struct PyScenario {
  std::string text;
  std::string source;  ///< file path, "<string>" or "<dict>"
  std::vector<std::string> overrides;
  std::shared_ptr<const Scenario> scenario;
};

/// Validates text + overrides; for generated text (a dict), errors name only the key.
[[nodiscard]] PyScenario make_scenario(std::string text, std::string source, std::vector<std::string> overrides);

/// A Scenario argument: an eostab.Scenario, or a path that is loaded.
[[nodiscard]] PyScenario scenario_arg(py::handle s);

/// The scenario argument with `set` (the CLI's --set: a mapping or KEY=VALUE
/// strings) applied after its own overrides.
[[nodiscard]] PyScenario scenario_with_set(py::handle scenario, py::handle set);

/// What a Run and its Results share (kept alive by every array viewing it).
struct RunData {
  ScenarioRun run;
  PyScenario scenario;
  std::vector<std::vector<ControlTick>> ticks;  ///< per controller; empty unless recorded
};

struct PyRun {
  std::shared_ptr<const RunData> data;
};

}  // namespace eostab::python
