/* Instruction counts of the model's functions and the firmware's pieces on the emulated
   Cortex-M4 (QEMU -icount; see cycle_counter.h). The counter is calibrated here, by timing a
   loop of a known instruction count, rather than assumed: ticks per instruction = 2^N ns x the
   SysTick clock. Output lines: "calibration ...", then "<name> <instructions>" per function
   (the numeric fallback's, mbgen_numeric.h, as numeric_<name> at the same state), then
   "stack control_step <bytes>" (the stack one control step used, measured by painting),
   then "done". MBGEN_MODEL_HEADER and MBGEN_PREFIX come from the board's CMakeLists.
   Every measurement is bracketed by calls of mbgen_mix_begin and mbgen_mix_end, which QEMU's
   execution trace shows: what runs between them is one measured call, whose instructions the
   host weighs by their cycle counts (docs/targets.md). The first, "overhead", measures nothing
   and is what each other one's bracket costs. */
#include <stdint.h>

#include "cycle_counter.h"
#include "mbgen_firmware.h"
#include "mbgen_numeric.h"
#include "semihosting.h"
#include MBGEN_MODEL_HEADER

#define MBGEN_CAT2(a, b) a##b
#define MBGEN_CAT(a, b) MBGEN_CAT2(a, b)
#define MODEL_FN(name) MBGEN_CAT(MBGEN_PREFIX, name)

enum { kDof = MBGEN_FW_DOF, kWarmSteps = 20 };
enum { kCalibrationIterations = 100000, kCheckIterations = 50000 };

static mbgen_scalar q_[kDof], qd_[kDof], qdd_[kDof], tau_[kDof], y_[kDof];
static mbgen_scalar M_[kDof * kDof], C_[kDof * kDof], b_[kDof];
static mbgen_scalar dq_[kDof * kDof], dqd_[kDof * kDof];

static uint64_t overhead_ = 0;                 /* ticks of an empty measurement */
static uint64_t calibration_ticks_ = 1;        /* ticks of the calibration loop ... */
static const uint64_t kCalibrationInsns = 2u * kCalibrationIterations;   /* ... and its count */

static long instructions(uint64_t ticks) {
  uint64_t net = ticks > overhead_ ? ticks - overhead_ : 0;
  return (long)((net * kCalibrationInsns + calibration_ticks_ / 2) / calibration_ticks_);
}

static void report(const char* name, uint64_t ticks) {
  sh_write(name);
  sh_write(" ");
  sh_write_dec(instructions(ticks));
  sh_newline();
}

/* Not inlined, and distinct (the empty asm keeps them from being merged): their entry
   addresses mark the trace. */
__attribute__((noinline)) void mbgen_mix_begin(void) { __asm__ volatile("" ::: "memory"); }
__attribute__((noinline)) void mbgen_mix_end(void) { __asm__ volatile("nop" ::: "memory"); }

#define MEASURE(name, call)                          \
  do {                                               \
    uint64_t start_, end_;                           \
    mbgen_mix_begin();                               \
    start_ = cycle_counter_now();                    \
    call;                                            \
    end_ = cycle_counter_now();                      \
    mbgen_mix_end();                                 \
    report(name, end_ - start_);                     \
  } while (0)

static void calibrate(void) {
  uint64_t start, ticks;
  int repeat;
  overhead_ = ~(uint64_t)0;
  for (repeat = 0; repeat < 3; ++repeat) {   /* the smallest: no SysTick wrap inside */
    start = cycle_counter_now();
    ticks = cycle_counter_now() - start;
    if (ticks < overhead_) overhead_ = ticks;
  }
  start = cycle_counter_now();
  cycle_counter_loop2(kCalibrationIterations);
  ticks = cycle_counter_now() - start;
  calibration_ticks_ = ticks > overhead_ ? ticks - overhead_ : 1;
  sh_write("calibration ticks_per_1000_instructions ");
  sh_write_dec((long)(calibration_ticks_ * 1000u / kCalibrationInsns));
  sh_newline();
  /* A second loop of another shape and length, counted with that calibration. */
  start = cycle_counter_now();
  cycle_counter_loop4(kCheckIterations);
  ticks = cycle_counter_now() - start;
  sh_write("calibration check_known ");
  sh_write_dec(4L * kCheckIterations);
  sh_write(" check_measured ");
  sh_write_dec(instructions(ticks));
  sh_newline();
}

int main(void) {
  long k;
  int i;
  cycle_counter_start();
  calibrate();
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
