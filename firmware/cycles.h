/* SysTick as a free-running 24-bit down counter on the core clock. Under QEMU
 * with `-icount shift=0` one instruction advances virtual time by 1 ns and the
 * mps2 system clock is 25 MHz, so one SysTick count = 40 instructions; the
 * replay calibrates that factor at run time with a block of known length. */
#ifndef EOSTAB_FW_CYCLES_H
#define EOSTAB_FW_CYCLES_H

#include <stdint.h>

#define EOSTAB_SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define EOSTAB_SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define EOSTAB_SYST_CVR (*(volatile uint32_t*)0xE000E018u)

static inline void eostab_cycles_start(void) {
  EOSTAB_SYST_CSR = 0u;
  EOSTAB_SYST_RVR = 0x00FFFFFFu;
  EOSTAB_SYST_CVR = 0u;
  EOSTAB_SYST_CSR = 0x5u; /* ENABLE | CLKSOURCE = core clock, no interrupt */
}

static inline uint32_t eostab_cycles_now(void) { return EOSTAB_SYST_CVR; }

/* Elapsed counts between two readings (down counter, 24 bits). */
static inline uint32_t eostab_cycles_elapsed(uint32_t before, uint32_t after) { return (before - after) & 0x00FFFFFFu; }

#endif
