/*
 * eostab C API: the gimbal-axis controllers of eostab (I-NFTSMC + NDOB, the
 * fixed-gain NFTSMC, the linear-surface SMC, the cascaded PID and the linear
 * ADRC) for C firmware, in single precision.
 *
 * The controller behind this API is eostab::core::Controller<float>, the very
 * same header-only core the host simulator runs as Controller<double>.
 *
 * Real-time safe: eostab_ctrl_step() allocates nothing, throws nothing, calls
 * nothing from an operating system, and has a constant, data-independent cost
 * (no state-dependent loops). eostab_ctrl_init() validates every parameter
 * (eostab_ctrl_check() names the one that is wrong); it never aborts.
 *
 * Typical use (1 kHz loop, see examples/firmware/):
 *
 *     static eostab_ctrl ctrl;
 *     eostab_ctrl_params p;
 *     eostab_ctrl_default_params(&p, EOSTAB_CTRL_I_NFTSMC);
 *     p.control_period_s = 0.001f;
 *     p.nftsmc.f_rad_s2 = 4.0f;
 *     if (eostab_ctrl_init(&ctrl, &p) != EOSTAB_CTRL_OK) { ... }
 *     // in the timer interrupt:
 *     float u_V = eostab_ctrl_step(&ctrl, theta_rad, omega_rad_s,
 *                                  ref_rad, ref_dot_rad_s, ref_ddot_rad_s2);
 *
 * Units are in the names: [rad], [rad/s], [rad/s^2], [V], [s].
 */
#ifndef EOSTAB_EOSTAB_CTRL_H
#define EOSTAB_EOSTAB_CTRL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Which control law. Values match eostab::core::ControllerKind. */
typedef enum eostab_ctrl_kind {
  EOSTAB_CTRL_I_NFTSMC = 0,     /* eq. (7), (9), (10) with the time-varying gain γ(t) */
  EOSTAB_CTRL_NFTSMC_FIXED = 1, /* eq. (9) with the fixed switching gain ε only */
  EOSTAB_CTRL_SMC = 2,          /* linear surface s = c e + ė */
  EOSTAB_CTRL_PID = 3,          /* cascaded angle/rate PID */
  EOSTAB_CTRL_ADRC = 4          /* linear ADRC: extended state observer + PD (Gao 2003) */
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

/* When γ is re-armed to F. Values match eostab::core::GainSchedule. */
typedef enum eostab_ctrl_gain_schedule {
  EOSTAB_CTRL_GAIN_FROM_START = 0,          /* the paper: γ(0) = F, then γ' = -kγ + N */
  EOSTAB_CTRL_GAIN_ON_REFERENCE_CHANGE = 1, /* γ = F where the reference jumps by > rearm_reference_rad */
  EOSTAB_CTRL_GAIN_ON_ERROR = 2             /* γ = F where |s| rises above rearm_surface */
} eostab_ctrl_gain_schedule;

/* Result of eostab_ctrl_init() and eostab_ctrl_check(). Values match
 * eostab::core::ParamError; eostab_ctrl_check() names the field that is
 * wrong ("nftsmc.k_per_s", "observer.gain_per_s", ...). */
typedef enum eostab_ctrl_error {
  EOSTAB_CTRL_OK = 0,
  EOSTAB_CTRL_ERR_NULL = 1,          /* a null pointer was passed */
  EOSTAB_CTRL_ERR_KIND = 2,          /* unknown kind */
  EOSTAB_CTRL_ERR_MODEL = 3,         /* model_a_per_s not finite, or model_b_rad_s2_per_V not finite or 0 */
  EOSTAB_CTRL_ERR_RANGE = 4,         /* a field outside its valid range (or not a positive odd integer) */
  EOSTAB_CTRL_ERR_CHOICE = 5,        /* an enum field with an unknown value */
  EOSTAB_CTRL_ERR_CONSTRAINT = 6,    /* fields valid alone but not together: 1 < p/q < 2, g/h > p/q */
  EOSTAB_CTRL_ERR_CONTROL_PERIOD = 7 /* control_period_s <= 0 or not finite */
} eostab_ctrl_error;

/* The parameters of each law, one struct per law. Every field is a float
 * (a real number) or an int (an integer, an enum above, or 0/1 for a flag),
 * named as the C++ member of eostab::core::XxxParams and in the order of its
 * describe(): tests/test_c_api.cpp checks this header field by field against
 * that declaration, and the conversion to the core follows it. Units are in
 * the names; ranges and meanings are those of `eostab list controller.TYPE`. */

/* Observer, eq. (3) (sliding-mode kinds only): NdobParams */
typedef struct eostab_ctrl_observer_params {
  float gain_per_s;     /* l [1/s] */
  int discretization;   /* eostab_ctrl_observer */
  float rate_filter_hz; /* Q-filter bandwidth f_Q, 0 = off [Hz] */
} eostab_ctrl_observer_params;

/* I-NFTSMC / fixed-gain NFTSMC, eq. (7)-(10): NftsmcParams */
typedef struct eostab_ctrl_nftsmc_params {
  float alpha;               /* α > 0 */
  float beta;                /* β > 0 */
  int g, h, p, q;            /* positive odd, 1 < p/q < 2, g/h > p/q */
  float epsilon;             /* ε > 0 [rad/s^2] */
  float k_per_s;             /* k of γ' = -kγ + N [1/s] (I-NFTSMC) */
  float n_rad_s3;            /* N [rad/s^3] */
  float f_rad_s2;            /* F = γ(0) [rad/s^2] */
  float sigma_threshold;     /* σ(D̂) = 1 when |D̂| > threshold [rad/s^2] */
  int gain_schedule;         /* eostab_ctrl_gain_schedule */
  float rearm_reference_rad; /* reference jump that re-arms γ [rad] */
  float rearm_surface;       /* |s| that re-arms γ [rad] */
  int switching;             /* eostab_ctrl_switching */
  float boundary_layer;      /* φ */
} eostab_ctrl_nftsmc_params;

/* Linear-surface SMC: SmcParams */
typedef struct eostab_ctrl_smc_params {
  float c_per_s;             /* c > 0 [1/s] */
  float switching_gain;      /* K > 0 [rad/s^2] */
  float reaching_rate_per_s; /* λ >= 0 [1/s] */
  int switching;             /* eostab_ctrl_switching */
  float boundary_layer;      /* φ */
} eostab_ctrl_smc_params;

/* Cascaded PID: PidParams */
typedef struct eostab_ctrl_pid_params {
  float angle_kp;            /* [1/s] */
  float angle_ki;            /* [1/s^2] */
  float rate_kp;             /* [V s/rad] */
  float rate_ki;             /* [V/rad] */
  float rate_kd;             /* [V s^2/rad] */
  float rate_limit_rad_s;    /* 0 = none */
  float derivative_filter_s; /* τ_d [s] */
  int rate_feedforward;      /* add ẋd to the rate command */
} eostab_ctrl_pid_params;

/* Linear ADRC: AdrcParams */
typedef struct eostab_ctrl_adrc_params {
  float omega_c_rad_s;       /* ω_c, controller bandwidth [rad/s] */
  float omega_o_rad_s;       /* ω_o, observer bandwidth [rad/s] */
  float b0_scale;            /* b0 = b0_scale * model_b_rad_s2_per_V */
  int reference_feedforward; /* add the reference's derivatives to the PD */
} eostab_ctrl_adrc_params;

/* All parameters. Fields a kind does not use are ignored (and not
 * validated). eostab_ctrl_default_params() fills the defaults of the key
 * table (the paper's values where the paper gives them). */
typedef struct eostab_ctrl_params {
  int kind;               /* eostab_ctrl_kind */
  float control_period_s; /* T, time between two eostab_ctrl_step() calls [s] */
  float output_limit_V;   /* |U| limit, 0 = none [V] */

  /* Nominal model, eq. (2): x2' = a x2 + b U + D */
  float model_a_per_s;        /* a = -Km Ce / (J R) [1/s] */
  float model_b_rad_s2_per_V; /* b = Ku Km / (J R) [rad/s^2 per V] */

  int use_observer; /* 0 = D̂ forced to 0 (sliding-mode kinds) */
  eostab_ctrl_observer_params observer;
  eostab_ctrl_nftsmc_params nftsmc;
  eostab_ctrl_smc_params smc;
  eostab_ctrl_pid_params pid;
  eostab_ctrl_adrc_params adrc;
} eostab_ctrl_params;

/* Bytes reserved for the C++ controller; checked by static_assert in
 * src/c_api/c_api.cpp against sizeof(eostab::core::Controller<float>). */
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

/* Fill *params with the defaults for `kind`: the key table's (`eostab list`),
 * the paper's motor (a ≈ -1.5444, b ≈ 14.157), l = 100, α = 3, β = 5,
 * g/h = 5/3, p/q = 7/5, ε = 1.5, k = 1, T = 1 ms. Returns
 * EOSTAB_CTRL_ERR_NULL or EOSTAB_CTRL_ERR_KIND on bad arguments (then
 * *params holds the I-NFTSMC defaults if non-null). */
eostab_ctrl_error eostab_ctrl_default_params(eostab_ctrl_params* params, int kind);

/* Validate *params without initialising anything. When field is not null,
 * the invalid field's name is written there ("nftsmc.k_per_s",
 * "observer.gain_per_s", "control_period_s"; "" when all are valid), cut to
 * field_size bytes and always terminated (48 bytes hold every name). Never
 * aborts. */
eostab_ctrl_error eostab_ctrl_check(const eostab_ctrl_params* params, char* field, size_t field_size);

/* Validate *params and set up *ctrl. On error *ctrl is left not initialised
 * and the code says what is wrong (eostab_ctrl_check() names the field).
 * Never aborts. */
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
