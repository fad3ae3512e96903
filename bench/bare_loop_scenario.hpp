// eostab benchmarks: the numbers of a loaded Scenario and one of its I-NFTSMC
// controllers in the bare loop's plain struct (bare_loop.hpp). Only values are
// read; the loop itself uses nothing of the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bare_loop.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::bare {

/// The bare loop covers what the paper's sine and step scenarios use; anything
/// else is refused here, so a figure measured with it is never of other math.
inline BareParams params_from(const Scenario& sc, const ControllerSpec& spec) {
  const auto refuse = [&](const std::string& what) {
    throw std::invalid_argument("bare loop: " + sc.name + "/" + spec.name + ": " + what + " is not covered");
  };
  const core::ControllerParams<double>& c = spec.params;
  if (c.kind != core::ControllerKind::kINftsmc) refuse("a law other than i-nftsmc");
  if (!c.use_observer || c.observer.discretization != core::ObserverDiscretization::kExactZoh ||
      c.observer.rate_filter_hz != 0.0)
    refuse("an observer other than the exact-ZOH NDOB");
  if (c.nftsmc.switching != core::SwitchingFunction::kSign || c.nftsmc.gain_schedule != core::GainSchedule::kFromStart)
    refuse("a switching function or gain schedule other than the paper's");
  const core::NftsmcParams<double>& n = c.nftsmc;
  if (!(n.g < 2 * n.h && n.g - n.h <= 5 && n.p - n.q <= 5 && 2 * n.q - n.p <= 5))
    refuse("exponents other than h < g < 2h with small remainders (the paper's 5/3 and 7/5)");
  if (sc.friction.model != FrictionModel::kCoulombViscous || !(sc.friction.smoothing_rad_s > 0.0))
    refuse("friction other than tanh-smoothed Coulomb + viscous");
  if (sc.disturbances.size() != 1 || sc.disturbances[0].kind != DisturbanceKind::kAccelSine ||
      sc.disturbances[0].start_time_s > 0.0)
    refuse("a disturbance list other than one acceleration sine from t = 0");
  const ReferenceSpec& ref = sc.reference;
  if ((ref.kind != ReferenceKind::kSine && ref.kind != ReferenceKind::kStep) || ref.offset_rad != 0.0 ||
      ref.start_time_s != 0.0)
    refuse("a reference other than a sine or a step from t = 0");
  if (sc.sensors.enabled() || sc.actuator.enabled() || sc.base_motion.kind != BaseMotionKind::kNone ||
      sc.simulation.computation_delay_samples != 0 || sc.actual.input_delay_s != 0.0 ||
      sc.simulation.integrator != Integrator::kRk4)
    refuse("sensors, actuator, base motion, delay or an integrator other than RK4");
  BareParams p;
  p.a = sc.actual.a_per_s();
  p.b = sc.actual.b_rad_s2_per_V();
  p.inv_j = 1.0 / sc.actual.inertia_kg_m2;
  p.coulomb_Nm = sc.friction.coulomb_Nm;
  p.viscous_Nm_s_per_rad = sc.friction.viscous_Nm_s_per_rad;
  p.smoothing_rad_s = sc.friction.smoothing_rad_s;
  p.dist_amp = sc.disturbances[0].amplitude;
  p.dist_w = sc.disturbances[0].frequency_rad_s;
  p.dist_ph = sc.disturbances[0].phase_rad;
  p.ref_sine = ref.kind == ReferenceKind::kSine;
  p.ref_amp = ref.amplitude_rad;
  p.ref_w = ref.frequency_rad_s;
  p.ref_ph = ref.phase_rad;
  p.dt = sc.simulation.dt_s;
  p.theta0 = sc.initial_angle_rad;
  p.omega0 = sc.initial_rate_rad_s;
  p.n = step_count(sc);
  p.m = std::max<std::int64_t>(1, std::llround(sc.simulation.control_period_s / p.dt));
  p.r = std::max<std::int64_t>(1, std::llround(sc.simulation.log_period_s / p.dt));
  p.a_nom = c.model.a_per_s;
  p.b_nom = c.model.b_rad_s2_per_V;
  p.l = c.observer.gain_per_s;
  p.alpha = c.nftsmc.alpha;
  p.beta = c.nftsmc.beta;
  p.g = c.nftsmc.g;
  p.h = c.nftsmc.h;
  p.p = c.nftsmc.p;
  p.q = c.nftsmc.q;
  p.epsilon = c.nftsmc.epsilon;
  p.k = c.nftsmc.k_per_s;
  p.n_gain = c.nftsmc.n_rad_s3;
  p.f_gain = c.nftsmc.f_rad_s2;
  p.sigma_threshold = c.nftsmc.sigma_threshold;
  p.output_limit_V = c.output_limit_V;
  return p;
}

}  // namespace eostab::bare
