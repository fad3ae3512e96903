// eostab: the batch engine (issue 26). W runs that differ only in parameter
// values (plant constants, friction, gains, disturbance amplitude, sensor
// noise and seed, initial state) step together, one run per SIMD lane, their
// state held as structure-of-arrays. The scalar simulator (simulator.hpp)
// stays the reference: the batch engine writes the same SimResult (trace,
// command metrics, status and message) for each lane, and what it does not
// cover it hands to the scalar simulator, saying why (batch_coverage()).
//
// Arithmetic: every equation is written once, in src/sim/batch_kernel.hpp,
// in the order of the scalar code's, without fused multiply-adds. The only
// differences from the scalar engine are the transcendentals of the loop
// (tanh of the friction and of the tanh switching function, cbrt and pow of
// the I-NFTSMC's powers): with BatchMath::kVector they come from glibc's
// libmvec (at most 4 ulp, docs/batch.md); with BatchMath::kStrict each lane
// calls the scalar libm and the result is bit-identical to simulate().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab {

/// Which engine a command runs (`--engine`).
enum class Engine : int {
  kScalar = 0,  ///< simulate(), one run at a time: the reference
  kBatch = 1,   ///< the batch engine where it covers the run, else scalar (with the reason)
  kAuto = 2,    ///< the same as kBatch (batch where covered); what the default may become
};

/// "scalar", "batch", "auto".
[[nodiscard]] const char* engine_name(Engine engine) noexcept;
/// Parses an --engine value; false for any other text.
[[nodiscard]] bool parse_engine(std::string_view text, Engine& engine) noexcept;
/// What is wrong with a bad --engine value (the command line prefixes "--engine: ").
[[nodiscard]] std::string engine_value_error(std::string_view text);

/// How the batch engine evaluates tanh, cbrt and pow.
enum class BatchMath : int {
  kVector = 0,  ///< glibc libmvec, W lanes per call
  kStrict = 1,  ///< the scalar libm per lane: bit-identical to simulate()
};

/// The lane count W of the batch engine on this machine: 8 with AVX-512F,
/// 4 with AVX2, else 2 (SSE2, the x86-64 baseline); chosen once at run time
/// from the CPU (each width is compiled with its own target attribute).
/// The environment variable EOSTAB_BATCH_LANES = 2 or 4 narrows it (benchmarks).
[[nodiscard]] int batch_lanes() noexcept;
/// "avx512f", "avx2" or "sse2": the instruction set of batch_lanes().
[[nodiscard]] const char* batch_isa() noexcept;

/// "" when the batch engine covers `controller` of `sc`, else why not
/// (one feature named: "controller type pid", "friction model lugre", ...).
[[nodiscard]] std::string batch_coverage(const Scenario& sc, const ControllerSpec& controller);

/// "" when lanes a and b can share a batch (they differ only in parameter
/// values: the same step, periods, duration, reference, friction model,
/// disturbance frequency and phase, controller type, switching function and
/// exponents), else the first difference.
[[nodiscard]] std::string batch_compatible(const Scenario& a, const ControllerSpec& ca, const Scenario& b,
                                           const ControllerSpec& cb);

/// One lane's input: a scenario and the index of its controller.
struct BatchLane {
  const Scenario* scenario{nullptr};
  std::size_t controller{0};
};

/// Which engine ran one lane, and why scalar when it was.
struct LaneEngine {
  bool batch{false};
  std::string reason;  ///< "" when batch; else why the scalar simulator ran it
};

/// Simulates every lane: those the batch engine covers and that share the
/// structure of the first covered lane, W at a time in the batch engine; every
/// other lane with simulate_into(). out[i] receives lane i's result (its
/// storage reused, as simulate_into() does). Returns which engine ran each.
std::vector<LaneEngine> simulate_lanes(const std::vector<BatchLane>& lanes, std::vector<SimResult>& out,
                                       BatchMath math = BatchMath::kVector);

}  // namespace eostab
