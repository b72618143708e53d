/* Weak default implementations of the HAL (mbgen_hal.h): a board overrides any of them with an
   ordinary definition. In-memory mailboxes let one image play every module. No heap, no stdio. */
#include "mbgen_hal.h"

#include <math.h>

#if defined(__GNUC__) || defined(__clang__)
#define MBGEN_WEAK __attribute__((weak))
#else
#define MBGEN_WEAK
#endif

/* Room for one report from every module plus one setpoint to every module, twice over, for
   any shape the firmware holds (MBGEN_FW_MAX_MODULES). */
#define MBGEN_HAL_MAILBOX (4 * MBGEN_FW_MAX_MODULES + 4)

typedef struct {
  mbgen_message slots[MBGEN_HAL_MAILBOX];
  int head;    /* the oldest message */
  int count;
} mbgen_mailbox;

static mbgen_mailbox mbgen_hal_mailboxes[MBGEN_FW_MAX_MODULES];
static mbgen_scalar mbgen_hal_motor_commands[MBGEN_FW_MAX_MODULES];
static int mbgen_hal_error;

static int mbgen_hal_valid(int module) { return module >= 0 && module < MBGEN_FW_MAX_MODULES; }

MBGEN_WEAK mbgen_scalar mbgen_hal_read_hinge_angle(int module) {
  (void)module;
  return (mbgen_scalar)0;
}

MBGEN_WEAK void mbgen_hal_set_joint_torque(int module, mbgen_scalar torque) {
  const double effort = mbgen_fw_module_effort(module);
  double command = (double)torque;
  if (effort > 0.0 && effort < HUGE_VAL) {
    command /= effort;
    if (command > 1.0) command = 1.0;
    if (command < -1.0) command = -1.0;
  }
  mbgen_hal_set_motor_command(module, (mbgen_scalar)command);
}

MBGEN_WEAK void mbgen_hal_set_motor_command(int module, mbgen_scalar command) {
  if (mbgen_hal_valid(module)) mbgen_hal_motor_commands[module] = command;
}

MBGEN_WEAK mbgen_scalar mbgen_hal_last_motor_command(int module) {
  return mbgen_hal_valid(module) ? mbgen_hal_motor_commands[module] : (mbgen_scalar)0;
}

MBGEN_WEAK int mbgen_hal_link_send(int from_module, int to_module,
                                   const mbgen_message* message) {
  mbgen_mailbox* box;
  (void)from_module;
  if (!mbgen_hal_valid(to_module) || !message) return -1;
  box = &mbgen_hal_mailboxes[to_module];
  if (box->count == MBGEN_HAL_MAILBOX) return -1;
  box->slots[(box->head + box->count) % MBGEN_HAL_MAILBOX] = *message;
  ++box->count;
  return 0;
}

MBGEN_WEAK int mbgen_hal_link_receive(int module, mbgen_message* message) {
  mbgen_mailbox* box;
  if (!mbgen_hal_valid(module) || !message) return 0;
  box = &mbgen_hal_mailboxes[module];
  if (box->count == 0) return 0;
  *message = box->slots[box->head];
  box->head = (box->head + 1) % MBGEN_HAL_MAILBOX;
  --box->count;
  return 1;
}

MBGEN_WEAK void mbgen_hal_wait_for_tick(void) {}

MBGEN_WEAK void mbgen_hal_report_error(int code) { mbgen_hal_error = code; }

MBGEN_WEAK int mbgen_hal_last_error(void) { return mbgen_hal_error; }
