/* The calibration and the brackets of measure.h. */
#include "measure.h"

enum { kCalibrationIterations = 100000, kCheckIterations = 50000 };

static uint64_t overhead_ = 0;                 /* ticks of an empty measurement */
static uint64_t calibration_ticks_ = 1;        /* ticks of the calibration loop ... */
static const uint64_t kCalibrationInsns = 2u * kCalibrationIterations;   /* ... and its count */

long measure_instructions(uint64_t ticks) {
  uint64_t net = ticks > overhead_ ? ticks - overhead_ : 0;
  return (long)((net * kCalibrationInsns + calibration_ticks_ / 2) / calibration_ticks_);
}

void measure_report(const char* name, uint64_t ticks) {
  sh_write(name);
  sh_write(" ");
  sh_write_dec(measure_instructions(ticks));
  sh_newline();
}

/* Not inlined, and distinct (the empty asm keeps them from being merged): their entry
   addresses mark the trace. */
__attribute__((noinline)) void mbgen_mix_begin(void) { __asm__ volatile("" ::: "memory"); }
__attribute__((noinline)) void mbgen_mix_end(void) { __asm__ volatile("nop" ::: "memory"); }

void measure_calibrate(void) {
  uint64_t start, ticks;
  int repeat;
  cycle_counter_start();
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
  sh_write_dec(measure_instructions(ticks));
  sh_newline();
}
