#include "semihost.h"

enum {
  SYS_WRITE0 = 0x04,
  SYS_EXIT = 0x18,
  SYS_EXIT_EXTENDED = 0x20,
  ADP_Stopped_ApplicationExit = 0x20026,
  ADP_Stopped_RunTimeErrorUnknown = 0x20023,
};

static uint32_t semihost_call(uint32_t op, const void* arg) {
  register uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void eostab_fw_puts(const char* s) { (void)semihost_call(SYS_WRITE0, s); }

void eostab_fw_put_u32(uint32_t v) {
  char buf[12];
  int i = 11;
  buf[i] = '\0';
  do {
    buf[--i] = (char)('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  eostab_fw_puts(&buf[i]);
}

void eostab_fw_put_i32(int32_t v) {
  if (v < 0) {
    eostab_fw_puts("-");
    eostab_fw_put_u32((uint32_t)(-(v + 1)) + 1u);
  } else {
    eostab_fw_put_u32((uint32_t)v);
  }
}

void eostab_fw_put_hex(uint32_t v) {
  static const char digits[] = "0123456789abcdef";
  char buf[11];
  buf[0] = '0';
  buf[1] = 'x';
  for (int i = 0; i < 8; ++i) buf[2 + i] = digits[(v >> (28 - 4 * i)) & 0xFu];
  buf[10] = '\0';
  eostab_fw_puts(buf);
}

void eostab_fw_put_f32(float v) {
  if (v != v) {
    eostab_fw_puts("nan");
    return;
  }
  if (v < 0.0f) {
    eostab_fw_puts("-");
    v = -v;
  }
  if (v - v != 0.0f) {
    eostab_fw_puts("inf");
    return;
  }
  if (v == 0.0f) {
    eostab_fw_puts("0.000000e+00");
    return;
  }
  /* Decimal scaling in double (software on this FPU; printing only). */
  double d = (double)v;
  int exp10 = 0;
  while (d >= 10.0) {
    d /= 10.0;
    ++exp10;
  }
  while (d < 1.0) {
    d *= 10.0;
    --exp10;
  }
  uint32_t digits = (uint32_t)(d * 1000000.0 + 0.5);
  if (digits >= 10000000u) {
    digits /= 10u;
    ++exp10;
  }
  char buf[16];
  buf[0] = (char)('0' + digits / 1000000u);
  buf[1] = '.';
  uint32_t rest = digits % 1000000u;
  for (int i = 7; i >= 2; --i) {
    buf[i] = (char)('0' + rest % 10u);
    rest /= 10u;
  }
  buf[8] = 'e';
  buf[9] = exp10 < 0 ? '-' : '+';
  int ae = exp10 < 0 ? -exp10 : exp10;
  buf[10] = (char)('0' + ae / 10);
  buf[11] = (char)('0' + ae % 10);
  buf[12] = '\0';
  eostab_fw_puts(buf);
}

void eostab_fw_exit(int status) {
  if (status == 0) {
    (void)semihost_call(SYS_EXIT, (const void*)(uintptr_t)ADP_Stopped_ApplicationExit);
  } else {
    const uint32_t block[2] = {ADP_Stopped_ApplicationExit, (uint32_t)status};
    (void)semihost_call(SYS_EXIT_EXTENDED, block);
    /* Fallback for hosts without SYS_EXIT_EXTENDED: a run-time error exits 1. */
    (void)semihost_call(SYS_EXIT, (const void*)(uintptr_t)ADP_Stopped_RunTimeErrorUnknown);
  }
  for (;;) {
  }
}
