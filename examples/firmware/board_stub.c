/* Stub board for QEMU: the "encoder" and "gyro" read a simulated pitch axis,
 * eq. (2) x2' = a x2 + b U + D with the paper's motor and the sine test's
 * added disturbance D = 0.1 sin(pi t), integrated over each 1 ms period when
 * the command is written (20 Euler sub-steps of 50 us). Replace this file with
 * your drivers on a real board; nothing else changes. */
#include "board.h"

#include <math.h>

#include "semihost.h"

static float g_theta_rad = 0.0f;
static float g_omega_rad_s = 0.0f;
static uint32_t g_ticks = 0u;

float board_read_encoder_rad(void) { return g_theta_rad; }
float board_read_gyro_rad_s(void) { return g_omega_rad_s; }

void board_write_motor_V(float u_V) {
  const float a = -1.5444015f; /* -Km Ce / (J R) [1/s] */
  const float b = 14.157014f;  /* Ku Km / (J R) [rad/s^2 per V] */
  const float h = 0.001f / 20.0f;
  for (int i = 0; i < 20; ++i) {
    const float t = ((float)g_ticks * 20.0f + (float)i) * h;
    const float d = 0.1f * sinf(3.14159265f * t);
    const float alpha = a * g_omega_rad_s + b * u_V + d;
    g_theta_rad += h * g_omega_rad_s;
    g_omega_rad_s += h * alpha;
  }
  ++g_ticks;
}

void board_fault(int code) {
  eostab_fw_puts("EXAMPLE FAIL: controller init error ");
  eostab_fw_put_i32(code);
  eostab_fw_puts("\n");
  eostab_fw_exit(code);
}
