// How a run's failure is written into its SimResult: one text for the scalar
// simulator (simulator.cpp) and the batch engine (batch.cpp). Internal header.
#pragma once

#include "eostab/core/types.hpp"
#include "eostab/sim/simulator.hpp"

namespace eostab::sim_detail {

/// Ends a run on a non-finite value at time t (status kNonFinite, the signal
/// and the message from the first flag).
void fail_non_finite(SimResult& result, double t, unsigned flags, const core::Status<double>& status,
                     const core::Reference<double>& ref);

/// Ends a run whose state (x0 = θ, x1 = ω, z) left the bound or is not finite at t.
void fail_diverged(SimResult& result, double t, double x0, double x1, double z, double bound_rad);

}  // namespace eostab::sim_detail
