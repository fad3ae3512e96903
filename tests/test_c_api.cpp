// The C API: every invalid parameter is rejected with its own error code, and
// a valid controller computes the same commands as core::Controller<float>.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "eostab/core/controller.hpp"
#include "eostab/eostab_ctrl.h"

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

eostab_ctrl_params defaults(int kind) {
  eostab_ctrl_params p;
  EXPECT_EQ(eostab_ctrl_default_params(&p, kind), EOSTAB_CTRL_OK);
  return p;
}

struct BadCase {
  const char* what;
  int kind;
  std::function<void(eostab_ctrl_params&)> spoil;
  eostab_ctrl_error expected;
};

std::vector<BadCase> bad_cases() {
  using P = eostab_ctrl_params;
  const int I = EOSTAB_CTRL_I_NFTSMC, S = EOSTAB_CTRL_SMC, D = EOSTAB_CTRL_PID;
  return {
      {"a NaN", I, [](P& p) { p.model_a_per_s = kNaN; }, EOSTAB_CTRL_ERR_MODEL_A},
      {"b zero", I, [](P& p) { p.model_b_rad_s2_per_V = 0.0f; }, EOSTAB_CTRL_ERR_MODEL_B},
      {"l zero", I, [](P& p) { p.observer_gain_per_s = 0.0f; }, EOSTAB_CTRL_ERR_OBSERVER_GAIN},
      {"alpha < 0", I, [](P& p) { p.alpha = -3.0f; }, EOSTAB_CTRL_ERR_ALPHA},
      {"beta 0", I, [](P& p) { p.beta = 0.0f; }, EOSTAB_CTRL_ERR_BETA},
      {"g even", I, [](P& p) { p.g = 4; }, EOSTAB_CTRL_ERR_G},
      {"h even", I, [](P& p) { p.h = 2; }, EOSTAB_CTRL_ERR_H},
      {"p even", I, [](P& p) { p.p = 6; }, EOSTAB_CTRL_ERR_P},
      {"q negative", I, [](P& p) { p.q = -5; }, EOSTAB_CTRL_ERR_Q},
      {"p/q = 9/5 ok, 11/5 > 2", I, [](P& p) { p.p = 11; }, EOSTAB_CTRL_ERR_P_OVER_Q},
      {"g/h = 1 < p/q", I, [](P& p) { p.g = 3; }, EOSTAB_CTRL_ERR_G_OVER_H},
      {"epsilon 0", I, [](P& p) { p.epsilon = 0.0f; }, EOSTAB_CTRL_ERR_EPSILON},
      {"k 0", I, [](P& p) { p.k_per_s = 0.0f; }, EOSTAB_CTRL_ERR_K},
      {"N < 0", I, [](P& p) { p.n_rad_s3 = -1.0f; }, EOSTAB_CTRL_ERR_N},
      {"F < 0", I, [](P& p) { p.f_rad_s2 = -0.5f; }, EOSTAB_CTRL_ERR_F},
      {"threshold < 0", I, [](P& p) { p.sigma_threshold = -1e-3f; }, EOSTAB_CTRL_ERR_SIGMA_THRESHOLD},
      {"tanh with phi 0", I,
       [](P& p) {
         p.nftsmc_switching = EOSTAB_CTRL_SWITCH_TANH;
         p.nftsmc_boundary_layer = 0.0f;
       },
       EOSTAB_CTRL_ERR_BOUNDARY_LAYER},
      {"switching 9", I, [](P& p) { p.nftsmc_switching = 9; }, EOSTAB_CTRL_ERR_SWITCHING},
      {"smc c 0", S, [](P& p) { p.smc_c_per_s = 0.0f; }, EOSTAB_CTRL_ERR_SMC_C},
      {"smc K < 0", S, [](P& p) { p.smc_switching_gain = -1.0f; }, EOSTAB_CTRL_ERR_SMC_GAIN},
      {"smc lambda < 0", S, [](P& p) { p.smc_reaching_rate_per_s = -2.0f; }, EOSTAB_CTRL_ERR_SMC_REACHING_RATE},
      {"pid angle kp 0", D, [](P& p) { p.pid_angle_kp = 0.0f; }, EOSTAB_CTRL_ERR_PID_ANGLE_KP},
      {"pid angle ki < 0", D, [](P& p) { p.pid_angle_ki = -1.0f; }, EOSTAB_CTRL_ERR_PID_ANGLE_KI},
      {"pid rate kp inf", D, [](P& p) { p.pid_rate_kp = kInf; }, EOSTAB_CTRL_ERR_PID_RATE_KP},
      {"pid rate ki < 0", D, [](P& p) { p.pid_rate_ki = -10.0f; }, EOSTAB_CTRL_ERR_PID_RATE_KI},
      {"pid rate kd NaN", D, [](P& p) { p.pid_rate_kd = kNaN; }, EOSTAB_CTRL_ERR_PID_RATE_KD},
      {"pid rate limit < 0", D, [](P& p) { p.pid_rate_limit_rad_s = -1.0f; }, EOSTAB_CTRL_ERR_PID_RATE_LIMIT},
      {"pid tau_d < 0", D, [](P& p) { p.pid_derivative_filter_s = -1e-3f; }, EOSTAB_CTRL_ERR_PID_DERIVATIVE_FILTER},
      {"output limit < 0", I, [](P& p) { p.output_limit_V = -24.0f; }, EOSTAB_CTRL_ERR_OUTPUT_LIMIT},
      {"kind 4", I, [](P& p) { p.kind = 4; }, EOSTAB_CTRL_ERR_KIND},
      {"observer discretisation 2", S, [](P& p) { p.observer_discretization = 2; }, EOSTAB_CTRL_ERR_OBSERVER_KIND},
      {"period 0", I, [](P& p) { p.control_period_s = 0.0f; }, EOSTAB_CTRL_ERR_CONTROL_PERIOD},
      {"period NaN", D, [](P& p) { p.control_period_s = kNaN; }, EOSTAB_CTRL_ERR_CONTROL_PERIOD},
  };
}

TEST(CApi, DefaultsAreValidForEveryKind) {
  for (int kind = EOSTAB_CTRL_I_NFTSMC; kind <= EOSTAB_CTRL_PID; ++kind) {
    eostab_ctrl ctrl;
    const eostab_ctrl_params p = defaults(kind);
    EXPECT_EQ(p.kind, kind);
    EXPECT_FLOAT_EQ(p.control_period_s, 1e-3f);
    // a = -Km Ce/(J R) = -7.2/4.662, b = Ku Km/(J R) = 66/4.662   (eq. 2)
    EXPECT_FLOAT_EQ(p.model_a_per_s, -1.5444015f);
    EXPECT_FLOAT_EQ(p.model_b_rad_s2_per_V, 14.157014f);
    EXPECT_EQ(p.g, 5);
    EXPECT_EQ(p.h, 3);
    EXPECT_EQ(p.p, 7);
    EXPECT_EQ(p.q, 5);
    EXPECT_FLOAT_EQ(p.epsilon, 1.5f);
    EXPECT_FLOAT_EQ(p.observer_gain_per_s, 100.0f);
    EXPECT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
    EXPECT_EQ(ctrl.initialised, 1);
  }
}

TEST(CApi, EachInvalidParameterHasItsOwnCode) {
  std::set<int> seen;
  for (const BadCase& c : bad_cases()) {
    eostab_ctrl ctrl;
    eostab_ctrl_params p = defaults(c.kind);
    c.spoil(p);
    EXPECT_EQ(eostab_ctrl_init(&ctrl, &p), c.expected) << c.what;
    EXPECT_EQ(ctrl.initialised, 0) << c.what;
    // Not initialised: step returns 0, never garbage.
    EXPECT_EQ(eostab_ctrl_step(&ctrl, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f), 0.0f) << c.what;
    seen.insert(c.expected);
  }
  // Null pointers have their code too.
  eostab_ctrl ctrl;
  const eostab_ctrl_params p = defaults(EOSTAB_CTRL_I_NFTSMC);
  EXPECT_EQ(eostab_ctrl_init(nullptr, &p), EOSTAB_CTRL_ERR_NULL);
  EXPECT_EQ(eostab_ctrl_init(&ctrl, nullptr), EOSTAB_CTRL_ERR_NULL);
  EXPECT_EQ(eostab_ctrl_default_params(nullptr, 0), EOSTAB_CTRL_ERR_NULL);
  seen.insert(EOSTAB_CTRL_ERR_NULL);
  // Every code 1..33 is reached by exactly the parameter it names.
  for (int code = EOSTAB_CTRL_ERR_MODEL_A; code <= EOSTAB_CTRL_ERR_CONTROL_PERIOD; ++code)
    EXPECT_TRUE(seen.count(code) == 1) << "code " << code << " never produced";
}

TEST(CApi, UnusedFieldsOfOtherKindsAreNotValidated) {
  // A PID does not care about a broken NFTSMC block, and vice versa.
  eostab_ctrl ctrl;
  eostab_ctrl_params p = defaults(EOSTAB_CTRL_PID);
  p.g = 4;
  p.observer_gain_per_s = -1.0f;
  EXPECT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
  p = defaults(EOSTAB_CTRL_I_NFTSMC);
  p.pid_rate_kp = -1.0f;
  p.smc_c_per_s = 0.0f;
  EXPECT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
  // Without the observer its gain is not looked at.
  p.use_observer = 0;
  p.observer_gain_per_s = 0.0f;
  EXPECT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
}

TEST(CApi, UnknownKindInDefaultsIsReported) {
  eostab_ctrl_params p;
  EXPECT_EQ(eostab_ctrl_default_params(&p, 17), EOSTAB_CTRL_ERR_KIND);
  EXPECT_EQ(p.kind, EOSTAB_CTRL_I_NFTSMC);
}

TEST(CApi, ErrorNamesAreDistinctAndNeverNull) {
  std::set<std::string> names;
  for (int code = 0; code <= EOSTAB_CTRL_ERR_CONTROL_PERIOD; ++code) {
    const char* n = eostab_ctrl_error_name(code);
    ASSERT_NE(n, nullptr);
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 34u);
  EXPECT_STREQ(eostab_ctrl_error_name(EOSTAB_CTRL_ERR_G), "g must be a positive odd integer");
  EXPECT_STREQ(eostab_ctrl_error_name(-1), "unknown error");
  EXPECT_STREQ(eostab_ctrl_error_name(99), "unknown error");
}

TEST(CApi, StepEqualsTheFloatCoreBitForBit) {
  // The C API is a thin shell: same inputs, same float operations, same bits.
  for (int kind = EOSTAB_CTRL_I_NFTSMC; kind <= EOSTAB_CTRL_PID; ++kind) {
    const eostab_ctrl_params p = defaults(kind);
    eostab_ctrl ctrl;
    ASSERT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
    eostab::core::ControllerParams<float> cp{};
    cp.kind = static_cast<eostab::core::ControllerKind>(kind);
    cp.model = {p.model_a_per_s, p.model_b_rad_s2_per_V};
    eostab::core::Controller<float> core;
    ASSERT_EQ(core.init(cp), eostab::core::ParamError::kOk);
    for (int k = 0; k < 5000; ++k) {
      const float t = static_cast<float>(k) * 1e-3f;
      const float ref = std::sin(0.5f * t);
      const float theta = ref + 0.2f * std::cos(3.0f * t) * std::exp(-t);
      const float omega = 0.5f * std::cos(0.5f * t) - 0.6f * std::sin(3.0f * t) * std::exp(-t);
      eostab_ctrl_status st;
      const float u = eostab_ctrl_step_status(&ctrl, theta, omega, ref, 0.5f * std::cos(0.5f * t), -0.25f * ref, &st);
      const auto cs = core.step({theta, omega}, {ref, 0.5f * std::cos(0.5f * t), -0.25f * ref}, 1e-3f);
      ASSERT_EQ(std::memcmp(&u, &cs.u_V, sizeof u), 0) << "kind " << kind << " tick " << k;
      ASSERT_EQ(st.u_V, u);
      ASSERT_EQ(std::memcmp(&st.d_hat, &cs.d_hat, sizeof u), 0);
      ASSERT_EQ(std::memcmp(&st.s, &cs.s, sizeof u), 0);
      ASSERT_EQ(st.gamma, cs.gamma);
    }
  }
}

TEST(CApi, FirstStepHandComputed) {
  // I-NFTSMC, first tick: D̂ = 0, σ = 0, γ(0) = F = 1 not used, e = 0.1, ė = 0:
  //   s = e + e^(5/3)/3 = 0.1 + 0.0215443/3 = 0.1071814
  //   U = (1/b)[ -(β q/p)(1 + (g/(α h)) |e|^(2/3)) · sig(0)^(3/5) + 0 - a·0 - 0 - ε sgn(s) ]
  //     = -1.5/14.157014 = -0.1059545 V
  eostab_ctrl ctrl;
  const eostab_ctrl_params p = defaults(EOSTAB_CTRL_I_NFTSMC);
  ASSERT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
  eostab_ctrl_status st;
  const float u = eostab_ctrl_step_status(&ctrl, 0.1f, 0.0f, 0.0f, 0.0f, 0.0f, &st);
  EXPECT_NEAR(u, -0.1059545f, 1e-6f);
  EXPECT_NEAR(st.s, 0.1071814f, 1e-6f);
  EXPECT_EQ(st.d_hat, 0.0f);
  EXPECT_EQ(st.sigma, 0.0f);
  EXPECT_EQ(st.gamma, 1.0f);
  // Output limit applies: 0.05 V.
  eostab_ctrl_params q = p;
  q.output_limit_V = 0.05f;
  ASSERT_EQ(eostab_ctrl_init(&ctrl, &q), EOSTAB_CTRL_OK);
  EXPECT_EQ(eostab_ctrl_step(&ctrl, 0.1f, 0.0f, 0.0f, 0.0f, 0.0f), -0.05f);
  // Reset brings the first-tick result back.
  (void)eostab_ctrl_step(&ctrl, -3.0f, 2.0f, 0.0f, 0.0f, 0.0f);
  eostab_ctrl_reset(&ctrl);
  ASSERT_EQ(eostab_ctrl_init(&ctrl, &p), EOSTAB_CTRL_OK);
  (void)eostab_ctrl_step(&ctrl, -3.0f, 2.0f, 0.0f, 0.0f, 0.0f);
  eostab_ctrl_reset(&ctrl);
  EXPECT_NEAR(eostab_ctrl_step(&ctrl, 0.1f, 0.0f, 0.0f, 0.0f, 0.0f), -0.1059545f, 1e-6f);
}

TEST(CApi, NullAndUninitialisedAreHarmless) {
  EXPECT_EQ(eostab_ctrl_step(nullptr, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f), 0.0f);
  eostab_ctrl_reset(nullptr);
  eostab_ctrl ctrl{};
  eostab_ctrl_status st{1, 1, 1, 1, 1, 1};
  EXPECT_EQ(eostab_ctrl_step_status(&ctrl, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, &st), 0.0f);
  EXPECT_EQ(st.u_V, 0.0f);
  EXPECT_EQ(st.d_hat, 0.0f);
}

TEST(CApi, StorageFitsTheCore) {
  EXPECT_LE(sizeof(eostab::core::Controller<float>), sizeof(eostab_ctrl{}.storage));
  EXPECT_EQ(sizeof(eostab_ctrl{}.storage), static_cast<std::size_t>(EOSTAB_CTRL_STORAGE_BYTES));
  EXPECT_GE(alignof(eostab_ctrl), alignof(eostab::core::Controller<float>));
}

}  // namespace
