// The batch engine's time loop (include/eostab/sim/batch.hpp), written once
// for a vector type V of W doubles (GCC vector extensions) and instantiated in
// src/sim/batch_isa.cpp for W = 2 (SSE2), 4 (AVX2) and 8 (AVX-512F), each in
// a function with its target attribute. Every function here is always_inline,
// so no copy of it is compiled for another target (no ODR mix of instruction
// sets) and no vector crosses a call boundary but the libmvec calls.
//
// Each expression is the scalar engine's (src/sim/simulator.cpp and the laws
// of include/eostab/core), operand for operand, so that with BatchMath::kStrict
// the lanes are bit-identical to simulate(). Branches become masks:
// sign/saturation switching, the amplifier and the controller limits, zero
// bases of the powers, non-finite values, and lanes that end early (a
// finished lane's state is set to 0 and its outputs are no longer written).
// Internal header: included by batch.cpp (the job) and batch_isa.cpp (the loop).
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "eostab/core/math.hpp"
#include "eostab/core/types.hpp"
#include "eostab/sim/command_metrics.hpp"
#include "eostab/sim/reference.hpp"
#include "eostab/sim/sensors.hpp"

namespace eostab::batch_detail {

inline constexpr int kMaxLanes = 8;

enum class Law : int { kINftsmc = 0, kNftsmcFixed = 1, kSmc = 2 };
enum class Switch : int { kSign = 0, kSaturation = 1, kTanh = 2 };
enum class Fric : int { kNone = 0, kCoulombTanh = 1, kCoulombSign = 2 };

/// Per-lane constants (structure of arrays, kMaxLanes wide; lanes past
/// `lanes` repeat lane 0 and are inactive from the start).
struct LaneConstants {
  double a[kMaxLanes], b[kMaxLanes], inv_j[kMaxLanes];    // true plant, eq. (1)-(2)
  double tc[kMaxLanes], bv[kMaxLanes], phi_f[kMaxLanes];  // Coulomb, viscous, smoothing φ
  double sine_amp[kMaxLanes];                             // the one acceleration sine's amplitude
  double x0[kMaxLanes], x1[kMaxLanes];                    // initial θ, ω
  double sat_V[kMaxLanes];                                // [actuator] saturation_V, 0 = none
  double log_a[kMaxLanes], log_b[kMaxLanes];              // sc.nominal: the trace's D column
  double ctl_a[kMaxLanes], ctl_b[kMaxLanes];              // the controller's model
  double limit_V[kMaxLanes];                              // output_limit_V
  double ob_phi[kMaxLanes], ob_inv_gamma[kMaxLanes], ob_decay[kMaxLanes], ob_one_minus[kMaxLanes];
  double alpha[kMaxLanes], beta[kMaxLanes], eq_coef[kMaxLanes], gh_coef[kMaxLanes], epsilon[kMaxLanes];
  double sigma_th[kMaxLanes], gamma0[kMaxLanes], g_inf[kMaxLanes], g_decay[kMaxLanes];
  double c[kMaxLanes], k_sw[kMaxLanes], lambda[kMaxLanes], layer[kMaxLanes];
};

/// How a lane ended (kRunning: it reached the end).
enum class LaneEnd : int { kRunning = 0, kDiverged = 1, kNonFinite = 2 };

struct LaneOutcome {
  LaneEnd end{LaneEnd::kRunning};
  double t_s{0};
  unsigned flags{0};
  core::Status<double> status{};
  core::Reference<double> ref{};
  double x0{0}, x1{0};
  std::size_t logged{0};
};

/// Everything one batch run needs; filled by batch.cpp, run by batch_isa.cpp.
struct Job {
  int lanes{0};  ///< active lanes, <= W
  Law law{Law::kINftsmc};
  Switch sw{Switch::kSign};
  Fric fric{Fric::kNone};
  bool one_sine{false};
  double sine_w{0}, sine_ph{0};
  bool observer{true};
  bool strict{false};
  int h{3}, q{5}, gh_k{2}, pq_k{2}, pq2_k{3};  // roots 1/h, 1/q and the factor counts g-h, p-q, 2q-p
  double dt{0}, control_dt{0}, theta_bound{0};
  std::int64_t n{0}, m{1}, r{1};
  const ReferenceSpec* reference{nullptr};
  Sensors* sensors[kMaxLanes]{};  ///< nullptr: ideal sensors
  CommandMetricsAccumulator* stats[kMaxLanes]{};
  double* cols[kMaxLanes][10]{};  ///< t, θ, θ_ref, e, ω, u, s, D, D̂, γ (sized n/r + 2)
  LaneConstants k{};
  LaneOutcome out[kMaxLanes]{};
};

/// Whether this build has the 4- and 8-lane loops. GCC builds them under
/// target attributes; clang (the fuzzers' build) refuses a 32- or 64-byte
/// vector argument to libmvec from a function not itself compiled for AVX
/// ("changes the ABI"), and the kernel's always-inline helpers are not, so a
/// clang build has the 2-lane (SSE2) loop only.
#if defined(__clang__)
inline constexpr bool kWideLoops = false;
#else
inline constexpr bool kWideLoops = true;
#endif

/// The loop for W lanes (batch_isa.cpp); returns nothing, fills job.out.
void run_w2(Job& job) noexcept;
#if !defined(__clang__)
void run_w4(Job& job) noexcept;
void run_w8(Job& job) noexcept;
#endif

}  // namespace eostab::batch_detail
