/* Layout of the replay vectors. The data itself (replay_vectors.c) is
 * generated at build time by eostab_record_replay (firmware/tools/) from a host
 * simulation of scenarios/sine-disturbed.toml and is never committed. */
#ifndef EOSTAB_FW_REPLAY_VECTORS_H
#define EOSTAB_FW_REPLAY_VECTORS_H

#include <stdint.h>

#include "eostab/eostab_ctrl.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One control tick: what the host simulation measured and referenced (rounded
 * to float), and the command the host's float core computed from it. */
typedef struct eostab_replay_tick {
  float theta_rad;
  float omega_rad_s;
  float ref_rad;
  float ref_dot_rad_s;
  float ref_ddot_rad_s2;
  float u_host_V;
} eostab_replay_tick;

typedef struct eostab_replay_case {
  const char* name;          /* controller name in the scenario */
  eostab_ctrl_params params; /* as given to eostab_ctrl_init() on the host */
  uint32_t n_ticks;
  const eostab_replay_tick* ticks;
} eostab_replay_case;

/* powf(x, r) as computed on the host, to compare newlib's libm with glibc's. */
typedef struct eostab_replay_pow_probe {
  float x;
  float r;
  float host_pow;
} eostab_replay_pow_probe;

extern const eostab_replay_case eostab_replay_cases[];
extern const eostab_replay_pow_probe eostab_replay_pow_probes[];
extern const uint32_t eostab_replay_pow_probe_count;
extern const uint32_t eostab_replay_case_count;
extern const char eostab_replay_source[]; /* scenario file it came from */

#ifdef __cplusplus
}
#endif

#endif
