/* Semihosting output and exit for QEMU (-semihosting-config enable=on) or a
 * debugger. Tiny formatting helpers so that no newlib stdio is linked. */
#ifndef EOSTAB_FW_SEMIHOST_H
#define EOSTAB_FW_SEMIHOST_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

void eostab_fw_puts(const char* s); /* SYS_WRITE0, no newline added */
void eostab_fw_put_u32(uint32_t v); /* decimal */
void eostab_fw_put_i32(int32_t v);  /* decimal */
void eostab_fw_put_hex(uint32_t v); /* 0x%08x */
void eostab_fw_put_f32(float v);    /* %.6e-like */
/* SYS_EXIT: status 0 -> ADP_Stopped_ApplicationExit (QEMU exits 0); any other
 * status -> SYS_EXIT_EXTENDED with that exit code (QEMU exits with it). */
__attribute__((noreturn)) void eostab_fw_exit(int status);

#ifdef __cplusplus
}
#endif

#endif
