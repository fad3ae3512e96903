// Sign-correct fractional powers and the I-NFTSMC equations (7)-(13).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "eostab/core/controller.hpp"

using namespace eostab::core;

TEST(SignCorrectPowers, NegativeInputsKeepTheSign) {
  // (-8)^(1/3) = -2 as a real odd root; std::pow would give NaN.
  EXPECT_TRUE(std::isnan(std::pow(-8.0, 1.0 / 3.0)));
  EXPECT_DOUBLE_EQ(sig_pow(-8.0, 1.0 / 3.0), -2.0);
  EXPECT_DOUBLE_EQ(sig_pow(8.0, 1.0 / 3.0), 2.0);
  // e^(5/3) at e = -1 is -1; at e = -8 it is -(8^(5/3)) = -32.
  EXPECT_NEAR(sig_pow(-8.0, 5.0 / 3.0), -32.0, 1e-12);
  // Even numerator: e^(2/3) = |e|^(2/3) >= 0; (-8)^(2/3) = 4.
  EXPECT_NEAR(abs_pow(-8.0, 2.0 / 3.0), 4.0, 1e-12);
  // 3/5 keeps the sign: (-32)^(3/5) = -8.
  EXPECT_NEAR(sig_pow(-32.0, 3.0 / 5.0), -8.0, 1e-12);
}

TEST(SignCorrectPowers, ZeroGivesZeroNeverNaN) {
  EXPECT_EQ(sig_pow(0.0, 0.6), 0.0);
  EXPECT_EQ(abs_pow(0.0, 0.4), 0.0);
  EXPECT_EQ(sig_pow(-0.0, 1.4), 0.0);
  EXPECT_EQ(sig_pow(0.0f, 0.6f), 0.0f);
}

TEST(SignCorrectPowers, NeverNaNForFiniteInputs) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mag(-300.0, 300.0);
  const double exps[] = {5.0 / 3.0, 2.0 / 3.0, 7.0 / 5.0, 2.0 / 5.0, 3.0 / 5.0};
  for (int i = 0; i < 20000; ++i) {
    const double x = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, mag(rng) / 10.0);
    for (double r : exps) {
      const double a = sig_pow(x, r);
      const double b = abs_pow(x, r);
      ASSERT_FALSE(std::isnan(a)) << x << "^" << r;
      ASSERT_FALSE(std::isnan(b)) << x << "^" << r;
      ASSERT_GE(b, 0.0);
      ASSERT_EQ(sign(a), sign(x));
      ASSERT_NEAR(std::fabs(a), std::pow(std::fabs(x), r), 1e-12 * std::pow(std::fabs(x), r) + 1e-300);
    }
  }
}

TEST(Switching, SignSaturationTanh) {
  EXPECT_EQ(switching(SwitchingFunction::kSign, -0.3, 0.1), -1.0);
  EXPECT_EQ(switching(SwitchingFunction::kSign, 0.0, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(switching(SwitchingFunction::kSaturation, 0.05, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(switching(SwitchingFunction::kSaturation, -0.5, 0.1), -1.0);
  EXPECT_DOUBLE_EQ(switching(SwitchingFunction::kTanh, 0.1, 0.1), std::tanh(1.0));
}

namespace {
NftsmcParams<double> paper_params() {
  NftsmcParams<double> p;  // α = 3, β = 5, g = 5, h = 3, p = 7, q = 5, ε = 1.5
  p.k_per_s = 1.0;
  p.n_rad_s3 = 0.5;
  p.f_rad_s2 = 4.0;
  return p;
}
}  // namespace

TEST(Nftsmc, SurfaceByHand) {
  const NftsmcParams<double> c = paper_params();
  const NftsmcExponents<double> x = exponents(c);
  // e = -1, ė = 0: s = -1 + (-1)^(5/3)/3 = -1 - 1/3
  EXPECT_NEAR(nftsmc_surface(c, x, -1.0, 0.0), -4.0 / 3.0, 1e-15);
  // e = 0, ė = -32: s = (-32)^(7/5)/5 = -(2^7)/5 = -25.6
  EXPECT_NEAR(nftsmc_surface(c, x, 0.0, -32.0), -25.6, 1e-12);
  EXPECT_NEAR(x.two_minus_p_over_q, 0.6, 1e-15);
  EXPECT_NEAR(x.g_over_h_minus_1, 2.0 / 3.0, 1e-15);
}

// With D̂ = D, substituting law (9) into (8) gives
// ṡ = -(p/(βq)) |ė|^(p/q-1) (ε + σγ) sgn(s)   (eq. 12-13).
TEST(Nftsmc, LawGivesReachingDynamicsWithPerfectEstimate) {
  const NftsmcParams<double> c = paper_params();
  const NftsmcExponents<double> x = exponents(c);
  const Model<double> m{-1.5444015444015444, 14.157014157014157};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 5000; ++i) {
    const double e = u(rng), ed = u(rng), xd_dot = u(rng), xd_ddot = u(rng), d = u(rng);
    const double gamma = std::fabs(u(rng));
    const double x2 = ed + xd_dot;
    const double s = nftsmc_surface(c, x, e, ed);
    const double gain = c.epsilon + 1.0 * gamma;  // σ = 1
    const double U = nftsmc_law(c, x, m, e, ed, x2, xd_ddot, d, gain, s);
    const double x2dot = m.a_per_s * x2 + m.b_rad_s2_per_V * U + d;  // eq. (2)
    const double sdot = nftsmc_surface_rate(c, x, e, ed, x2dot - xd_ddot);
    const double expected = -(7.0 / 25.0) * std::pow(std::fabs(ed), 0.4) * gain * sign(s);
    ASSERT_NEAR(sdot, expected, 1e-9 * (1.0 + std::fabs(expected))) << "e=" << e << " ed=" << ed;
  }
}

TEST(Nftsmc, GainFollowsClosedForm) {
  // γ(t) = F e^(-kt) + (N/k)(1 - e^(-kt))   (eq. 15)
  NftsmcParams<double> c = paper_params();
  const Model<double> m{-1.5, 14.0};
  Nftsmc<double> ctl(c, m);
  Status<double> st{};
  const double dt = 1e-3;
  for (int i = 0; i < 2000; ++i) {
    const double t = i * dt;
    (void)ctl.step({0.1, 0.0}, {}, 1.0, dt, st);
    const double expected = 4.0 * std::exp(-t) + 0.5 * (1.0 - std::exp(-t));
    ASSERT_NEAR(st.gamma, expected, 1e-12) << "t=" << t;
  }
}

TEST(Nftsmc, SigmaIsZeroBelowThresholdSoGammaIsOff) {
  NftsmcParams<double> c = paper_params();
  c.sigma_threshold = 1e-3;
  EXPECT_EQ(sigma_of(0.0, c.sigma_threshold), 0.0);  // eq. (10): D̂ = 0 -> 0
  EXPECT_EQ(sigma_of(5e-4, c.sigma_threshold), 0.0);
  EXPECT_EQ(sigma_of(-2e-3, c.sigma_threshold), 1.0);
  EXPECT_EQ(sigma_of(1e-12, 0.0), 1.0);  // threshold 0 is the literal D̂ != 0
}

TEST(Smc, LawByHand) {
  // s = c e + ė with c = 2, e = 0.5, ė = -0.25: s = 0.75
  SmcParams<double> p;
  p.c_per_s = 2.0;
  p.switching_gain = 3.0;
  const Model<double> m{-1.0, 10.0};
  // U = (1/b)(-c ė + ẍd - a x2 - D̂ - K sgn(s)) = (0.5 + 0.1 + (-0.25) - 0.2 - 3)/10 = -0.285
  const double U = smc_law(p, m, -0.25, -0.25, 0.1, 0.2, 0.75);
  EXPECT_NEAR(U, -0.285, 1e-15);
}

TEST(Pid, ProportionalStepByHand) {
  PidParams<double> p;
  p.angle_kp = 10.0;
  p.angle_ki = 0.0;
  p.rate_kp = 2.0;
  p.rate_ki = 0.0;
  p.rate_feedforward = false;
  Pid<double> pid(p);
  Status<double> st{};
  // e_θ = 1 - 0.9 = 0.1 -> ω_cmd = 1; e_ω = 1 - 0.25 = 0.75 -> U = 1.5
  EXPECT_NEAR(pid.step({0.9, 0.25}, {1.0, 0.0, 0.0}, 1e-3, 0.0, st), 1.5, 1e-15);
  // with a 1 V limit the output clamps
  Pid<double> pid2(p);
  EXPECT_DOUBLE_EQ(pid2.step({0.9, 0.25}, {1.0, 0.0, 0.0}, 1e-3, 1.0, st), 1.0);
}

TEST(Pid, AntiWindupFreezesTheIntegratorInSaturation) {
  PidParams<double> p;
  p.angle_kp = 10.0;
  p.rate_kp = 1.0;
  p.rate_ki = 100.0;
  Pid<double> pid(p);
  Status<double> st{};
  for (int i = 0; i < 1000; ++i) (void)pid.step({0.0, 0.0}, {1.0, 0.0, 0.0}, 1e-3, 2.0, st);
  // e_ω = 10 throughout, U saturated at 2: the rate integrator never grows.
  EXPECT_EQ(pid.state().rate_integral, 0.0);
}

TEST(Controller, NeverEmitsNaNForHugeErrors) {
  ControllerParams<double> p;
  p.model = {-1.5444, 14.157};
  Controller<double> c;
  ASSERT_TRUE(c.init(p).ok());
  const double big = std::numeric_limits<double>::max() / 4;
  const Status<double> st = c.step({big, -big}, {0.0, 0.0, 0.0}, 1e-4);
  EXPECT_FALSE(std::isnan(st.u_V));
}

// Issue 26, item 5: the law's powers as roots and products (nftsmc_powers),
// against an independent reference: long double powl with the exponent n/d
// formed in long double (x86-64: a 64-bit significand, so its own error is
// below 1e-18 relative here). The bound is the error analysis of the roots:
// each product adds half an ulp, each factor of the root carries the root's
// error (glibc's cbrt is not correctly rounded: 2.09 eps relative at most over
// these 6001 points, measured against cbrtl, so 3 eps; the fifth root
// std::pow(x, fl(1/5)): 1 eps plus the rounding of 1/5 in the exponent,
// |ln x| |fl(1/q) q - 1| / q relative). eps = 2^-52.
TEST(RootPowers, NftsmcPowersAgreeWithALongDoubleReference) {
  const NftsmcParams<double> c = paper_params();  // g/h = 5/3, p/q = 7/5
  const NftsmcExponents<double> x = exponents(c);
  constexpr long double kUlp = std::numeric_limits<double>::epsilon();
  const long double fifth_rounding = std::fabs(static_cast<long double>(1.0 / 5.0) * 5.0L - 1.0L) / 5.0L;
  double worst_ulps = 0.0;
  for (int i = -3000; i <= 3000; ++i) {
    const double mag = std::pow(10.0, i / 100.0);  // 1e-30 .. 1e30
    for (const double v : {mag, -mag}) {
      const NftsmcPowers<double> pw = nftsmc_powers(c, x, v, v, true);
      const long double a = std::fabs(static_cast<long double>(v));
      const long double root_err_q = kUlp + std::fabs(std::log(a)) * fifth_rounding;
      struct Case {
        double got;
        long double want;
        int rest;   // factors of the root
        int whole;  // factors of |x|
        long double root_err;
      };
      const Case cases[] = {{pw.e_gh, std::pow(a, 5.0L / 3.0L), 2, 1, 3 * kUlp},
                            {pw.e_gh1, std::pow(a, 2.0L / 3.0L), 2, 0, 3 * kUlp},
                            {pw.ed_pq, std::pow(a, 7.0L / 5.0L), 2, 1, root_err_q},
                            {pw.ed_pq1, std::pow(a, 2.0L / 5.0L), 2, 0, root_err_q},
                            {pw.ed_pq2, std::pow(a, 3.0L / 5.0L), 3, 0, root_err_q}};
      for (const Case& k : cases) {
        const long double rel = std::fabs(static_cast<long double>(k.got) - k.want) / k.want;
        const long double bound = k.rest * k.root_err + (k.rest + k.whole) * 0.5L * kUlp;
        ASSERT_LE(rel, bound) << "|x| = " << a << ", rest " << k.rest;
        worst_ulps = std::max(worst_ulps, static_cast<double>(rel / kUlp));
      }
    }
  }
  // Within 1e-30..1e30 every power is within 12 eps of the exact value (measured
  // 11.7, at |ė| = 1e±30 from the rounding of 1/5; |ln x| is small for physical
  // errors): far inside the 1e-12 that SignCorrectPowers documents for std::pow.
  EXPECT_LT(worst_ulps, 12.0);
}

TEST(RootPowers, ClosedFormsAndZero) {
  const NftsmcParams<double> c = paper_params();
  const NftsmcExponents<double> x = exponents(c);
  // (-8)^(5/3) = -32, |-8|^(2/3) = 4 (cbrt(8) = 2 exactly); 32^(7/5) = 128, 32^(3/5) = 8, 32^(2/5) = 4.
  const NftsmcPowers<double> pw = nftsmc_powers(c, x, -8.0, 32.0, true);
  EXPECT_EQ(pw.e_gh, 32.0);
  EXPECT_EQ(pw.e_gh1, 4.0);
  EXPECT_EQ(pw.ed_pq, 128.0);
  EXPECT_EQ(pw.ed_pq2, 8.0);
  EXPECT_EQ(pw.ed_pq1, 4.0);
  EXPECT_EQ(nftsmc_surface(c, x, -8.0, 0.0), -8.0 - 32.0 / 3.0);
  const NftsmcPowers<double> zero = nftsmc_powers(c, x, 0.0, -0.0, true);
  EXPECT_EQ(zero.e_gh, 0.0);
  EXPECT_EQ(zero.e_gh1, 0.0);
  EXPECT_EQ(zero.ed_pq, 0.0);
  EXPECT_EQ(zero.ed_pq2, 0.0);
  // Exponents beyond the roots' reach keep std::pow: g/h = 7/3 (g >= 2h).
  NftsmcParams<double> big = c;
  big.g = 7;
  const NftsmcPowers<double> far = nftsmc_powers(big, exponents(big), 2.0, 0.0);
  EXPECT_EQ(far.e_gh, std::pow(2.0, 7.0 / 3.0));
  EXPECT_EQ(far.e_gh1, std::pow(2.0, 4.0 / 3.0));
}
