/* Instruction counts of the model's functions and the firmware's pieces on the emulated
   Cortex-M4 (QEMU -icount; see cycle_counter.h). The counter is calibrated here, by timing a
   loop of a known instruction count, rather than assumed: ticks per instruction = 2^N ns x the
   SysTick clock (measure.h). Output lines: "calibration ...", then "<name> <instructions>" per function
   (the numeric fallback's, mbgen_numeric.h, as numeric_<name> at the same state), then
   "stack control_step <bytes>" (the stack one control step used, measured by painting),
   then "done". MBGEN_MODEL_HEADER and MBGEN_PREFIX come from the board's CMakeLists.
   Every measurement is bracketed by calls of mbgen_mix_begin and mbgen_mix_end, which QEMU's
   execution trace shows: what runs between them is one measured call, whose instructions the
   host weighs by their cycle counts (docs/targets.md). The first, "overhead", measures nothing
   and is what each other one's bracket costs. */
#include <stdint.h>

#include "mbgen_firmware.h"
#include "measure.h"
#include "mbgen_numeric.h"
#include "semihosting.h"
#include MBGEN_MODEL_HEADER

#define MBGEN_CAT2(a, b) a##b
#define MBGEN_CAT(a, b) MBGEN_CAT2(a, b)
#define MODEL_FN(name) MBGEN_CAT(MBGEN_PREFIX, name)

enum { kDof = MBGEN_FW_DOF, kWarmSteps = 20 };

static mbgen_scalar q_[kDof], qd_[kDof], qdd_[kDof], tau_[kDof], y_[kDof];
static mbgen_scalar M_[kDof * kDof], C_[kDof * kDof], b_[kDof];
static mbgen_scalar dq_[kDof * kDof], dqd_[kDof * kDof];

int main(void) {
  long k;
  int i;
  measure_calibrate();
  if (mbgen_fw_init() != 0) {
    sh_write("error mbgen_fw_init failed");
    sh_newline();
    sh_exit(1);
  }
  /* Warm up: a small motion away from zero, so the EKF has a history and a non-trivial P. */
  for (k = 0; k < kWarmSteps; ++k) {
    for (i = 0; i < kDof; ++i) y_[i] = (mbgen_scalar)(0.002 * (double)(k * (i + 1) % 7));
    mbgen_fw_control_step(k, y_, tau_);
  }
  for (i = 0; i < kDof; ++i) {
    q_[i] = mbgen_fw_estimated_q()[i];
    qd_[i] = mbgen_fw_estimated_qd()[i];
  }
  MODEL_FN(_forward_dynamics)(q_, qd_, tau_, qdd_);

  MEASURE("overhead", (void)0);
  MEASURE("mass_matrix", MODEL_FN(_mass_matrix)(q_, M_));
  MEASURE("bias", MODEL_FN(_bias)(q_, qd_, b_));
  MEASURE("coriolis", MODEL_FN(_coriolis)(q_, qd_, C_));
  MEASURE("inverse_dynamics_derivatives",
          MODEL_FN(_inverse_dynamics_derivatives)(q_, qd_, qdd_, dq_, dqd_));
  MEASURE("forward_dynamics", MODEL_FN(_forward_dynamics)(q_, qd_, tau_, qdd_));
  if (mbgen_numeric_init() != 0) {
    sh_write("error mbgen_numeric_init failed");
    sh_newline();
    sh_exit(1);
  }
  MEASURE("numeric_mass_matrix", mbgen_numeric_mass_matrix(q_, M_));
  MEASURE("numeric_bias", mbgen_numeric_bias(q_, qd_, b_));
  MEASURE("numeric_coriolis", mbgen_numeric_coriolis(q_, qd_, C_));
  MEASURE("numeric_inverse_dynamics_derivatives",
          mbgen_numeric_inverse_dynamics_derivatives(q_, qd_, qdd_, dq_, dqd_));
  MEASURE("numeric_forward_dynamics", mbgen_numeric_forward_dynamics(q_, qd_, tau_, qdd_));
  MEASURE("ekf_predict", mbgen_fw_ekf_predict());
  MEASURE("ekf_correct", mbgen_fw_ekf_correct(y_));
  MEASURE("control_step", mbgen_fw_control_step(kWarmSteps, y_, tau_));
  /* The stack one control step really uses: paint the region below the current stack
     pointer, step, find the deepest word overwritten. No interrupt may run meanwhile (SysTick
     would push its frame there). The painting loop is inline here, so nothing of it lies
     below the stack pointer. */
  cycle_counter_stop();
  {
    enum { kPaintWords = 16384 };   /* 64 KB */
    static const uint32_t kPattern = 0xA5C3E187u;
    volatile uint32_t* sp;
    long w, used = 0;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (w = 1; w <= kPaintWords; ++w) sp[-w] = kPattern;
    mbgen_fw_control_step(kWarmSteps + 1, y_, tau_);
    for (w = kPaintWords; w >= 1; --w) {
      if (sp[-w] != kPattern) {
        used = 4 * w;
        break;
      }
    }
    sh_write("stack control_step ");
    sh_write_dec(used);
    sh_write(w == kPaintWords ? " overflow" : "");
    sh_newline();
  }
  /* Keep the outputs alive. */
  sh_write("checksum ");
  sh_write_dec((long)(M_[0] * 1000 + b_[0] + C_[0] + dq_[0] + dqd_[0] + tau_[0]));
  sh_newline();
  sh_write("done");
  sh_newline();
  sh_exit(0);
}
