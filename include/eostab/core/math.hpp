// eostab core: sign-correct fractional powers and switching functions.
//
// Freestanding: no heap, no exceptions, no RTTI, no iostreams. Templated on the
// scalar so that the firmware build can use `float` and the simulator `double`.
#pragma once

#include <cmath>
#include <limits>

#include "eostab/core/param.hpp"

namespace eostab::core {

/// sign(x) in {-1, 0, +1}.
template <class T>
[[nodiscard]] constexpr T sign(T x) noexcept {
  return x > T(0) ? T(1) : (x < T(0) ? T(-1) : T(0));
}

/// |x|^r for r > 0. Never NaN for finite x: the base is made non-negative first.
/// Used for the even-numerator powers e^(g/h-1) and ė^(p/q-1) (docs/reproduction.md, "where it slips").
template <class T>
[[nodiscard]] inline T abs_pow(T x, T r) noexcept {
  const T ax = std::fabs(x);
  return ax > T(0) ? T(std::pow(ax, r)) : T(0);
}

/// sig(x)^r = sign(x)·|x|^r, the real odd root of x^r for r = (odd)/(odd).
/// std::pow of a negative base with a fractional exponent returns NaN; this
/// keeps the sign instead (docs/reproduction.md, "where it slips").
template <class T>
[[nodiscard]] inline T sig_pow(T x, T r) noexcept {
  return sign(x) * abs_pow(x, r);
}

/// ρ = |x|^(1/d) of ax = |x| >= 0, d a positive odd integer: ax for d = 1,
/// std::cbrt for d = 3, std::pow(ax, 1/d) otherwise (issue 26, item 5: one root
/// per base serves all the powers of that base with denominator d).
template <class T>
[[nodiscard]] inline T unit_root(T ax, int d) noexcept {
  if (d == 1) return ax;
  if (d == 3) return T(std::cbrt(ax));
  return T(std::pow(ax, T(1) / T(d)));
}

/// ρ^k for a small k >= 1, multiplied left to right (ρ·ρ·…·ρ); 1 for k <= 0.
template <class T>
[[nodiscard]] inline T int_pow(T root, int k) noexcept {
  T v = T(1);
  for (int i = 0; i < k; ++i) v *= root;
  return v;
}

/// Powers of one base by roots and products when the numerator's remainder
/// needs at most this many factors of the root (more: std::pow, so the error
/// stays a few ulp: each product adds at most half an ulp, the root's error is
/// multiplied by the remainder; tests/test_core_math.cpp bounds it).
inline constexpr int kMaxRootFactors = 5;

/// How the discontinuous sgn(s) of a sliding-mode law is realised.
enum class SwitchingFunction : int {
  kSign = 0,        ///< sgn(s): the paper's law, chattering included
  kSaturation = 1,  ///< sat(s/φ): linear inside the boundary layer |s| < φ
  kTanh = 2,        ///< tanh(s/φ)
};

/// The names of the switching functions in a scenario file.
inline constexpr Choice<SwitchingFunction> kSwitchingChoices[] = {
    {"sign", SwitchingFunction::kSign}, {"saturation", SwitchingFunction::kSaturation}, {"tanh", SwitchingFunction::kTanh}};

/// The switching function and its boundary layer: one pair of keys shared by
/// the sliding-mode laws (their members `switching` and `boundary_layer`).
template <class V, class T>
constexpr void describe_switching(V& v, SwitchingFunction& switching, T& boundary_layer) {
  v.choice(switching, "switching",
           Key{.key = "switching",
               .symbol = "sw",
               .label = "switching function",
               .description = "realisation of sgn(s): the paper's sign, sat(s/φ) or tanh(s/φ)"},
           kSwitchingChoices);
  v.number(boundary_layer, "boundary_layer",
           Key{.key = "boundary_layer",
               .symbol = "φ",
               .label = "boundary layer",
               .description = "φ of sat(s/φ) and tanh(s/φ)",
               .min = 0,
               .min_bound = Bound::kOpen,
               .applies_when = "switching=saturation,tanh",
               .scale = Scale::kLog,
               .tune_low = 1e-3,
               .tune_high = 1.0,
               .tuned = true});  // where it applies (eostab pareto drops it for sign switching)
}

/// sgn(s), sat(s/φ) or tanh(s/φ); φ = boundary_layer (> 0 for the smooth ones).
template <class T>
[[nodiscard]] inline T switching(SwitchingFunction fn, T s, T boundary_layer) noexcept {
  switch (fn) {
    case SwitchingFunction::kSaturation: {
      const T v = s / boundary_layer;
      return v > T(1) ? T(1) : (v < T(-1) ? T(-1) : v);
    }
    case SwitchingFunction::kTanh: return T(std::tanh(s / boundary_layer));
    case SwitchingFunction::kSign:
    default: return sign(s);
  }
}

/// Clamp x to [-limit, limit]; limit <= 0 means "no limit".
template <class T>
[[nodiscard]] constexpr T clamp_symmetric(T x, T limit) noexcept {
  if (!(limit > T(0))) return x;
  return x > limit ? limit : (x < -limit ? -limit : x);
}

/// True when x is finite (no NaN, no infinity), without <cmath> classification
/// macros that some freestanding libraries lack.
template <class T>
[[nodiscard]] constexpr bool is_finite(T x) noexcept {
  // Quiet comparisons only: inf - inf would raise FE_INVALID where it is trapped.
  constexpr T kInf = std::numeric_limits<T>::infinity();
  return x == x && x != kInf && x != -kInf;
}

}  // namespace eostab::core
