/* QEMU replay test: run the float controller core through the C API on the
 * measurement sequence recorded from a host simulation, and compare every
 * command with the host's float result. Verdict via semihosting; the exit
 * status is 0 on PASS, 1 on a mismatch, 2 when a controller fails to init.
 *
 * Comparison rule (docs/firmware.md): a command must be bit-identical to the
 * host's, or else within EOSTAB_REPLAY_TOL_REL of it (relative to the command
 * scale). Bit-identity is expected because the image is built with
 * -ffp-contract=off and the only non-IEEE-exact operations, powf/expf/expm1f/
 * tanhf, are counted separately: any difference there comes from newlib's libm
 * versus glibc's, and is reported as "within tolerance" with its size. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "cycles.h"
#include "eostab/eostab_ctrl.h"
#include "replay_vectors.h"
#include "semihost.h"

#ifndef EOSTAB_REPLAY_TOL_REL
#define EOSTAB_REPLAY_TOL_REL 1e-6f
#endif
/* |Δu| <= TOL_REL * (|u_host| + U_SCALE): U_SCALE keeps near-zero commands
 * from demanding a relative match finer than the libm difference allows. */
#define EOSTAB_REPLAY_U_SCALE_V 1.0f

static uint32_t bits_of(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  return b;
}

/* Distance in units in the last place between two finite floats. */
static uint32_t ulp_distance(float a, float b) {
  int32_t ia = (int32_t)bits_of(a), ib = (int32_t)bits_of(b);
  if (ia < 0) ia = (int32_t)0x80000000 - ia;
  if (ib < 0) ib = (int32_t)0x80000000 - ib;
  const int64_t d = (int64_t)ia - (int64_t)ib;
  return (uint32_t)(d < 0 ? -d : d);
}

static float absf(float x) { return x < 0.0f ? -x : x; }

/* Instructions per SysTick count, measured on a block of 4000 NOPs. */
static float calibrate_instructions_per_count(uint32_t* overhead_counts) {
  uint32_t t0 = eostab_cycles_now();
  uint32_t t1 = eostab_cycles_now();
  *overhead_counts = eostab_cycles_elapsed(t0, t1);
  t0 = eostab_cycles_now();
  __asm volatile(".rept 4000\n\tnop\n\t.endr" ::: "memory");
  t1 = eostab_cycles_now();
  const uint32_t c = eostab_cycles_elapsed(t0, t1);
  return c > 0u ? 4000.0f / (float)c : 0.0f;
}

int main(void) {
  eostab_cycles_start();
  uint32_t overhead = 0;
  const float ipc = calibrate_instructions_per_count(&overhead);

  eostab_fw_puts("eostab QEMU replay (Cortex-M4F, mps2-an386)\nsource: ");
  eostab_fw_puts(eostab_replay_source);
  eostab_fw_puts("\nSysTick calibration: ");
  eostab_fw_put_f32(ipc);
  eostab_fw_puts(" instructions per count\n");

  uint32_t total = 0, total_exact = 0, total_tol = 0, total_bad = 0;
  int init_failed = 0;
  static eostab_ctrl ctrl;

  for (uint32_t c = 0; c < eostab_replay_case_count; ++c) {
    const eostab_replay_case* rc = &eostab_replay_cases[c];
    const eostab_ctrl_error err = eostab_ctrl_init(&ctrl, &rc->params);
    eostab_fw_puts("case ");
    eostab_fw_puts(rc->name);
    if (err != EOSTAB_CTRL_OK) {
      eostab_fw_puts(": init failed: ");
      eostab_fw_puts(eostab_ctrl_error_name(err));
      eostab_fw_puts("\n");
      init_failed = 1;
      continue;
    }
    uint32_t exact = 0, tol = 0, bad = 0, max_ulp = 0;
    float max_abs = 0.0f;
    uint64_t counts = 0;
    uint32_t cmin = 0xFFFFFFFFu, cmax = 0;
    for (uint32_t k = 0; k < rc->n_ticks; ++k) {
      const eostab_replay_tick* t = &rc->ticks[k];
      const uint32_t t0 = eostab_cycles_now();
      const float u =
          eostab_ctrl_step(&ctrl, t->theta_rad, t->omega_rad_s, t->ref_rad, t->ref_dot_rad_s, t->ref_ddot_rad_s2);
      const uint32_t t1 = eostab_cycles_now();
      const uint32_t dc = eostab_cycles_elapsed(t0, t1);
      counts += dc;
      if (dc < cmin) cmin = dc;
      if (dc > cmax) cmax = dc;

      if (bits_of(u) == bits_of(t->u_host_V)) {
        ++exact;
        continue;
      }
      const float diff = absf(u - t->u_host_V);
      const uint32_t ulps = ulp_distance(u, t->u_host_V);
      if (diff > max_abs) max_abs = diff;
      if (ulps > max_ulp) max_ulp = ulps;
      if (u == u && diff <= EOSTAB_REPLAY_TOL_REL * (absf(t->u_host_V) + EOSTAB_REPLAY_U_SCALE_V)) {
        ++tol;
      } else {
        if (bad < 5u) {
          eostab_fw_puts(bad == 0u ? "\n  MISMATCH tick " : "\n  MISMATCH tick ");
          eostab_fw_put_u32(k);
          eostab_fw_puts(": target ");
          eostab_fw_put_f32(u);
          eostab_fw_puts(" host ");
          eostab_fw_put_f32(t->u_host_V);
        }
        ++bad;
      }
    }
    const float mean_counts = rc->n_ticks ? (float)counts / (float)rc->n_ticks : 0.0f;
    const float mean_instr = (mean_counts - (float)overhead) * ipc;
    eostab_fw_puts(bad ? "\n  " : ": ");
    eostab_fw_put_u32(rc->n_ticks);
    eostab_fw_puts(" commands, bit-identical ");
    eostab_fw_put_u32(exact);
    eostab_fw_puts(", within tolerance ");
    eostab_fw_put_u32(tol);
    eostab_fw_puts(", mismatched ");
    eostab_fw_put_u32(bad);
    eostab_fw_puts(", max |du| ");
    eostab_fw_put_f32(max_abs);
    eostab_fw_puts(" V (");
    eostab_fw_put_u32(max_ulp);
    eostab_fw_puts(" ulp)\n  cost: ");
    eostab_fw_put_f32(mean_instr);
    eostab_fw_puts(" instructions/step mean, min ");
    eostab_fw_put_f32((float)(cmin > overhead ? cmin - overhead : 0u) * ipc);
    eostab_fw_puts(", max ");
    eostab_fw_put_f32((float)(cmax > overhead ? cmax - overhead : 0u) * ipc);
    eostab_fw_puts(" (SysTick resolution ");
    eostab_fw_put_f32(ipc);
    eostab_fw_puts("); at 168 MHz, 1 instr/cycle: ");
    eostab_fw_put_f32(mean_instr / 168.0f);
    eostab_fw_puts(" us\n");
    total += rc->n_ticks;
    total_exact += exact;
    total_tol += tol;
    total_bad += bad;
  }

  /* Where the non-identical commands come from: newlib powf vs glibc powf. */
  uint32_t pow_diff = 0, pow_max_ulp = 0;
  for (uint32_t i = 0; i < eostab_replay_pow_probe_count; ++i) {
    const eostab_replay_pow_probe* pp = &eostab_replay_pow_probes[i];
    const float y = powf(pp->x, pp->r);
    if (bits_of(y) != bits_of(pp->host_pow)) {
      ++pow_diff;
      const uint32_t d = ulp_distance(y, pp->host_pow);
      if (d > pow_max_ulp) pow_max_ulp = d;
    }
  }
  eostab_fw_puts("libm probe: newlib powf differs from the host's (glibc) powf in ");
  eostab_fw_put_u32(pow_diff);
  eostab_fw_puts(" of ");
  eostab_fw_put_u32(eostab_replay_pow_probe_count);
  eostab_fw_puts(" samples, by at most ");
  eostab_fw_put_u32(pow_max_ulp);
  eostab_fw_puts(" ulp\n");

  eostab_fw_puts(total_bad == 0u && !init_failed && total > 0u ? "REPLAY PASS" : "REPLAY FAIL");
  eostab_fw_puts(": ");
  eostab_fw_put_u32(total);
  eostab_fw_puts(" commands compared, ");
  eostab_fw_put_u32(total_exact);
  eostab_fw_puts(" bit-identical, ");
  eostab_fw_put_u32(total_tol);
  eostab_fw_puts(" within tolerance, ");
  eostab_fw_put_u32(total_bad);
  eostab_fw_puts(" mismatched\n");
  if (init_failed) return 2;
  return (total_bad == 0u && total > 0u) ? 0 : 1;
}
