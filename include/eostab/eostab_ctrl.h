/*
 * eostab C API: the gimbal-axis controllers of eostab (I-NFTSMC + NDOB, the
 * fixed-gain NFTSMC, the linear-surface SMC and the cascaded PID) for C
 * firmware, in single precision.
 *
 * The controller behind this API is eostab::core::Controller<float>, the very
 * same header-only core the host simulator runs as Controller<double>.
 *
 * Real-time safe: eostab_ctrl_step() allocates nothing, throws nothing, calls
 * nothing from an operating system, and has a constant, data-independent cost
 * (no state-dependent loops). eostab_ctrl_init() validates every parameter and
 * returns a distinct error code for each invalid one; it never aborts.
 *
 * Typical use (1 kHz loop, see examples/firmware/):
 *
 *     static eostab_ctrl ctrl;
 *     eostab_ctrl_params p;
 *     eostab_ctrl_default_params(&p, EOSTAB_CTRL_I_NFTSMC);
 *     p.control_period_s = 0.001f;
 *     if (eostab_ctrl_init(&ctrl, &p) != EOSTAB_CTRL_OK) { ... }
 *     // in the timer interrupt:
 *     float u_V = eostab_ctrl_step(&ctrl, theta_rad, omega_rad_s,
 *                                  ref_rad, ref_dot_rad_s, ref_ddot_rad_s2);
 *
 * Units are in the names: [rad], [rad/s], [rad/s^2], [V], [s].
 */
#ifndef EOSTAB_EOSTAB_CTRL_H
#define EOSTAB_EOSTAB_CTRL_H

#ifdef __cplusplus
extern "C" {
#endif

/* Which control law. Values match eostab::core::ControllerKind. */
typedef enum eostab_ctrl_kind {
  EOSTAB_CTRL_I_NFTSMC = 0,     /* eq. (7), (9), (10) with the time-varying gain γ(t) */
  EOSTAB_CTRL_NFTSMC_FIXED = 1, /* eq. (9) with the fixed switching gain ε only */
  EOSTAB_CTRL_SMC = 2,          /* linear surface s = c e + ė */
  EOSTAB_CTRL_PID = 3           /* cascaded angle/rate PID */
} eostab_ctrl_kind;

/* How sgn(s) is realised. Values match eostab::core::SwitchingFunction. */
typedef enum eostab_ctrl_switching {
  EOSTAB_CTRL_SWITCH_SIGN = 0,       /* sgn(s), the paper's law */
  EOSTAB_CTRL_SWITCH_SATURATION = 1, /* sat(s/φ) */
  EOSTAB_CTRL_SWITCH_TANH = 2        /* tanh(s/φ) */
} eostab_ctrl_switching;

/* Discretisation of the observer, eq. (3). Values match
 * eostab::core::ObserverDiscretization. */
typedef enum eostab_ctrl_observer {
  EOSTAB_CTRL_OBSERVER_EXACT_ZOH = 0, /* exact for a ZOH-driven plant, any period */
  EOSTAB_CTRL_OBSERVER_EULER = 1      /* forward Euler of eq. (3) */
} eostab_ctrl_observer;

/* Result of eostab_ctrl_init(): one code per invalid parameter. Values 0..32
 * match eostab::core::ParamError; 33 is the C API's own control period. */
typedef enum eostab_ctrl_error {
  EOSTAB_CTRL_OK = 0,
  EOSTAB_CTRL_ERR_MODEL_A = 1,                /* model_a_per_s not finite */
  EOSTAB_CTRL_ERR_MODEL_B = 2,                /* model_b_rad_s2_per_V not finite or 0 */
  EOSTAB_CTRL_ERR_OBSERVER_GAIN = 3,          /* observer_gain_per_s <= 0 or not finite */
  EOSTAB_CTRL_ERR_ALPHA = 4,                  /* alpha <= 0 */
  EOSTAB_CTRL_ERR_BETA = 5,                   /* beta <= 0 */
  EOSTAB_CTRL_ERR_G = 6,                      /* g not a positive odd integer */
  EOSTAB_CTRL_ERR_H = 7,                      /* h not a positive odd integer */
  EOSTAB_CTRL_ERR_P = 8,                      /* p not a positive odd integer */
  EOSTAB_CTRL_ERR_Q = 9,                      /* q not a positive odd integer */
  EOSTAB_CTRL_ERR_P_OVER_Q = 10,              /* p/q outside (1, 2) */
  EOSTAB_CTRL_ERR_G_OVER_H = 11,              /* g/h <= p/q */
  EOSTAB_CTRL_ERR_EPSILON = 12,               /* epsilon <= 0 */
  EOSTAB_CTRL_ERR_K = 13,                     /* k_per_s <= 0 */
  EOSTAB_CTRL_ERR_N = 14,                     /* n_rad_s3 < 0 */
  EOSTAB_CTRL_ERR_F = 15,                     /* f_rad_s2 < 0 */
  EOSTAB_CTRL_ERR_SIGMA_THRESHOLD = 16,       /* sigma_threshold < 0 */
  EOSTAB_CTRL_ERR_BOUNDARY_LAYER = 17,        /* boundary_layer <= 0 with sat/tanh */
  EOSTAB_CTRL_ERR_SWITCHING = 18,             /* unknown switching function */
  EOSTAB_CTRL_ERR_SMC_C = 19,                 /* smc_c_per_s <= 0 */
  EOSTAB_CTRL_ERR_SMC_GAIN = 20,              /* smc_switching_gain <= 0 */
  EOSTAB_CTRL_ERR_SMC_REACHING_RATE = 21,     /* smc_reaching_rate_per_s < 0 */
  EOSTAB_CTRL_ERR_PID_ANGLE_KP = 22,          /* pid_angle_kp <= 0 */
  EOSTAB_CTRL_ERR_PID_ANGLE_KI = 23,          /* pid_angle_ki < 0 */
  EOSTAB_CTRL_ERR_PID_RATE_KP = 24,           /* pid_rate_kp <= 0 */
  EOSTAB_CTRL_ERR_PID_RATE_KI = 25,           /* pid_rate_ki < 0 */
  EOSTAB_CTRL_ERR_PID_RATE_KD = 26,           /* pid_rate_kd < 0 */
  EOSTAB_CTRL_ERR_PID_RATE_LIMIT = 27,        /* pid_rate_limit_rad_s < 0 */
  EOSTAB_CTRL_ERR_PID_DERIVATIVE_FILTER = 28, /* pid_derivative_filter_s < 0 */
  EOSTAB_CTRL_ERR_OUTPUT_LIMIT = 29,          /* output_limit_V < 0 or not finite */
  EOSTAB_CTRL_ERR_KIND = 30,                  /* unknown kind */
  EOSTAB_CTRL_ERR_OBSERVER_KIND = 31,         /* unknown observer_discretization */
  EOSTAB_CTRL_ERR_NULL = 32,                  /* a null pointer was passed */
  EOSTAB_CTRL_ERR_CONTROL_PERIOD = 33         /* control_period_s <= 0 or not finite */
} eostab_ctrl_error;

/* All parameters, flat. Fields a kind does not use are ignored (and not
 * validated). eostab_ctrl_default_params() fills the paper's values. */
typedef struct eostab_ctrl_params {
  int kind;               /* eostab_ctrl_kind */
  float control_period_s; /* T, time between two eostab_ctrl_step() calls [s] */
  float output_limit_V;   /* |U| limit, 0 = none [V] */

  /* Nominal model, eq. (2): x2' = a x2 + b U + D */
  float model_a_per_s;        /* a = -Km Ce / (J R) [1/s] */
  float model_b_rad_s2_per_V; /* b = Ku Km / (J R) [rad/s^2 per V] */

  /* Observer, eq. (3) (sliding-mode kinds only) */
  int use_observer;            /* 0 = D̂ forced to 0 */
  float observer_gain_per_s;   /* l [1/s] */
  int observer_discretization; /* eostab_ctrl_observer */

  /* I-NFTSMC / fixed-gain NFTSMC, eq. (7)-(10) */
  float alpha;                 /* α > 0 */
  float beta;                  /* β > 0 */
  int g, h, p, q;              /* positive odd, 1 < p/q < 2, g/h > p/q */
  float epsilon;               /* ε > 0 [rad/s^2] */
  float k_per_s;               /* k of γ' = -kγ + N [1/s] */
  float n_rad_s3;              /* N [rad/s^3] */
  float f_rad_s2;              /* F = γ(0) [rad/s^2] */
  float sigma_threshold;       /* σ(D̂) = 1 when |D̂| > threshold [rad/s^2] */
  int nftsmc_switching;        /* eostab_ctrl_switching */
  float nftsmc_boundary_layer; /* φ */

  /* Linear-surface SMC */
  float smc_c_per_s;             /* c > 0 [1/s] */
  float smc_switching_gain;      /* K > 0 [rad/s^2] */
  float smc_reaching_rate_per_s; /* λ >= 0 [1/s] */
  int smc_switching;             /* eostab_ctrl_switching */
  float smc_boundary_layer;      /* φ */

  /* Cascaded PID */
  float pid_angle_kp;            /* [1/s] */
  float pid_angle_ki;            /* [1/s^2] */
  float pid_rate_kp;             /* [V s/rad] */
  float pid_rate_ki;             /* [V/rad] */
  float pid_rate_kd;             /* [V s^2/rad] */
  float pid_rate_limit_rad_s;    /* 0 = none */
  float pid_derivative_filter_s; /* τ_d [s] */
  int pid_rate_feedforward;      /* add ẋd to the rate command */
} eostab_ctrl_params;

/* Bytes reserved for the C++ controller; checked by static_assert in
 * src/c_api/eostab_ctrl.cpp against sizeof(eostab::core::Controller<float>). */
#define EOSTAB_CTRL_STORAGE_BYTES 512

/* The controller: plain C storage, place it anywhere (static, stack, a struct
 * member). Treat every field as private. */
typedef struct eostab_ctrl {
  union {
    unsigned char bytes[EOSTAB_CTRL_STORAGE_BYTES];
    double align_double;
    long long align_ll;
    void* align_ptr;
  } storage;
  float control_period_s;
  int initialised; /* 1 after a successful eostab_ctrl_init() */
} eostab_ctrl;

/* Bits of eostab_ctrl_status.flags: what was not finite in one step. The
 * command is still finite (0 V when the law's is not) and D̂ keeps its last
 * finite value; firmware should treat any bit as a fault. */
#define EOSTAB_CTRL_FLAG_MEASUREMENT 0x01u /* θ or ω measured */
#define EOSTAB_CTRL_FLAG_REFERENCE 0x02u   /* reference or its derivatives */
#define EOSTAB_CTRL_FLAG_OBSERVER 0x04u    /* the new D̂ (rejected) */
#define EOSTAB_CTRL_FLAG_SURFACE 0x08u     /* s */
#define EOSTAB_CTRL_FLAG_GAIN 0x10u        /* γ */
#define EOSTAB_CTRL_FLAG_COMMAND 0x20u     /* the law's command (replaced by 0) */

/* What one step reports besides the command. */
typedef struct eostab_ctrl_status {
  float u_V;   /* command, after the output limit [V] */
  float s;     /* sliding variable (PID: angle error) */
  float gamma; /* γ (0 when unused) [rad/s^2] */
  float d_hat; /* observer estimate D̂ [rad/s^2] */
  float sigma; /* σ(D̂), 0 or 1 */
  unsigned int flags; /* EOSTAB_CTRL_FLAG_* bits, 0 when every value was finite */
} eostab_ctrl_status;

/* Fill *params with the defaults for `kind`: the paper's motor (a ≈ -1.5444,
 * b ≈ 14.157), l = 100, α = 3, β = 5, g/h = 5/3, p/q = 7/5, ε = 1.5,
 * T = 1 ms. Returns EOSTAB_CTRL_ERR_NULL or EOSTAB_CTRL_ERR_KIND on bad
 * arguments (then *params holds the I-NFTSMC defaults if non-null). */
eostab_ctrl_error eostab_ctrl_default_params(eostab_ctrl_params* params, int kind);

/* Validate *params and set up *ctrl. On error *ctrl is left not initialised
 * and the code names the first invalid parameter. Never aborts. */
eostab_ctrl_error eostab_ctrl_init(eostab_ctrl* ctrl, const eostab_ctrl_params* params);

/* Back to the initial state (observer, γ, integrators), parameters kept. */
void eostab_ctrl_reset(eostab_ctrl* ctrl);

/* One control tick: measured angle and rate, reference and its first two
 * derivatives. Returns the command [V]; 0 when ctrl is null or not
 * initialised. Never NaN for finite inputs. */
float eostab_ctrl_step(eostab_ctrl* ctrl, float theta_meas_rad, float omega_meas_rad_s, float ref_rad,
                       float ref_dot_rad_s, float ref_ddot_rad_s2);

/* Same as eostab_ctrl_step(), and fills *status (may be null). */
float eostab_ctrl_step_status(eostab_ctrl* ctrl, float theta_meas_rad, float omega_meas_rad_s, float ref_rad,
                              float ref_dot_rad_s, float ref_ddot_rad_s2, eostab_ctrl_status* status);

/* Static English text of an error code, never null. */
const char* eostab_ctrl_error_name(int error);

#ifdef __cplusplus
}
#endif

#endif /* EOSTAB_EOSTAB_CTRL_H */
