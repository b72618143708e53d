/* The hardware-abstraction interface the firmware calls, modelled on what the modules'
   middleware offers: read a hinge angle, set a joint's torque or a motor command, send and
   receive messages between the base module and the others over the inter-module link (by
   docking side), wait for the control tick. Every function has a weak default in
   mbgen_hal_default.c; a board defines the ones it has (an ordinary, strong definition wins).
   Plain C (C99); see ../README.md. */
#ifndef MBGEN_HAL_H
#define MBGEN_HAL_H

#include "mbgen_firmware.h"

/* Docking sides, numbered as the module library lists the docks (runtime/modules/library.json:
   front, rear, left, right are its names; the numbering goes round the cube, front = +x,
   left = +y, rear = -x, right = -y). */
enum {
  MBGEN_DOCK_FRONT = 0,
  MBGEN_DOCK_LEFT = 1,
  MBGEN_DOCK_REAR = 2,
  MBGEN_DOCK_RIGHT = 3
};

/* The two messages of the control step. */
enum { MBGEN_MESSAGE_HINGE_ANGLE = 1, MBGEN_MESSAGE_SETPOINT = 2 };

typedef struct {
  int kind;              /* MBGEN_MESSAGE_HINGE_ANGLE or MBGEN_MESSAGE_SETPOINT */
  int module;            /* the module it is about (the sender of a report, the receiver of a
                            setpoint) */
  long sample;           /* the sample counter k of the base */
  mbgen_scalar angle;    /* report: the hinge angle (rad) */
  mbgen_scalar q_d;      /* setpoint: desired angle (rad) and velocity (rad/s) */
  mbgen_scalar qd_d;
  mbgen_scalar tau;      /* setpoint: torque (N m), already within the effort limit */
} mbgen_message;

#ifdef __cplusplus
extern "C" {
#endif

/* The hinge angle of `module`'s joint (rad). Default: 0 (no sensor). */
mbgen_scalar mbgen_hal_read_hinge_angle(int module);

/* Applies a joint torque (N m). Default: converts it to a normalised motor command
   torque / effort limit (in [-1, 1]; the torque itself when the joint has no effort limit) and
   calls mbgen_hal_set_motor_command. */
void mbgen_hal_set_joint_torque(int module, mbgen_scalar torque);

/* Commands the motor of `module` (normalised, -1 .. 1). Default: records it (see
   mbgen_hal_last_motor_command). */
void mbgen_hal_set_motor_command(int module, mbgen_scalar command);
/* The default HAL's record of the last motor command of `module`. */
mbgen_scalar mbgen_hal_last_motor_command(int module);

/* Sends a message from one module to another over the inter-module link (route it along the
   docking sides of the module table). Returns 0 if it was sent, -1 if not. Default: an
   in-memory mailbox per module, so that one image plays the whole organism. */
int mbgen_hal_link_send(int from_module, int to_module, const mbgen_message* message);
/* Takes the oldest message waiting for `module`: 1 if there was one (written to *message), 0 if
   none. Default: the in-memory mailboxes. */
int mbgen_hal_link_receive(int module, mbgen_message* message);

/* A refused reconfiguration (mbgen_fw_reconfigure): its error code, a descriptor's
   (docs/descriptor.md, 1-25) or the firmware's MBGEN_FW_ERROR_* (mbgen_firmware.h). The old
   controller keeps running. Called from the base's context, between control steps. Default:
   records it (see mbgen_hal_last_error). */
void mbgen_hal_report_error(int code);
/* The default HAL's record of the last reported error code, 0 if none. */
int mbgen_hal_last_error(void);

/* Returns at the next control tick. Wire it to a timer at the firmware's rate
   (1 / mbgen_fw_sample_time()). Default: returns at once. */
void mbgen_hal_wait_for_tick(void);

#ifdef __cplusplus
}
#endif

#endif /* MBGEN_HAL_H */
