/* The board interface the 1 kHz example needs. On a real gimbal, implement
 * these four functions for your MCU (see README.md); board_stub.c implements
 * them for QEMU mps2-an386 with a simulated pitch axis behind the "sensors". */
#ifndef EOSTAB_EXAMPLE_BOARD_H
#define EOSTAB_EXAMPLE_BOARD_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Core clock feeding SysTick [Hz]. mps2-an386 (QEMU): 25 MHz. An STM32F407
 * at full speed: 168 MHz. */
#ifndef EOSTAB_CORE_CLOCK_HZ
#define EOSTAB_CORE_CLOCK_HZ 25000000u
#endif

/* Pitch angle from the encoder [rad]. Called once per control tick. */
float board_read_encoder_rad(void);
/* Pitch rate from the gyro [rad/s]. Called once per control tick. */
float board_read_gyro_rad_s(void);
/* Command to the torque-motor amplifier [V] (the paper's U). */
void board_write_motor_V(float u_V);
/* Called when the controller cannot start: the motor must stay off. */
void board_fault(int code);

#ifdef __cplusplus
}
#endif

#endif
