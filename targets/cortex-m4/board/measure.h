/* Measuring calls on the emulated Cortex-M4 (QEMU -icount, cycle_counter.h), shared by the
   test images that count instructions (profile.c, reconfigure.cpp). measure_calibrate() times
   a loop of a known instruction count to get the SysTick ticks per instruction (rather than
   assuming 2^N ns x the SysTick clock) and prints the "calibration ..." lines; MEASURE(name,
   call) then prints "<name> <instructions>" for one call. Every measurement is bracketed by
   calls of mbgen_mix_begin and mbgen_mix_end, which QEMU's execution trace shows: the host
   weighs what runs between them by its cycle counts (docs/targets.md). The first measurement
   an image makes must be "overhead", of nothing: what each other one's bracket costs. */
#ifndef MBGEN_MEASURE_H
#define MBGEN_MEASURE_H

#include <stdint.h>

#include "cycle_counter.h"
#include "semihosting.h"

#ifdef __cplusplus
extern "C" {
#endif

void measure_calibrate(void);             /* starts the counter, prints the calibration lines */
long measure_instructions(uint64_t ticks);   /* net of an empty measurement */
void measure_report(const char* name, uint64_t ticks);
void mbgen_mix_begin(void);
void mbgen_mix_end(void);

#ifdef __cplusplus
}
#endif

#define MEASURE(name, call)                          \
  do {                                               \
    uint64_t start_, end_;                           \
    mbgen_mix_begin();                               \
    start_ = cycle_counter_now();                    \
    call;                                            \
    end_ = cycle_counter_now();                      \
    mbgen_mix_end();                                 \
    measure_report(name, end_ - start_);             \
  } while (0)

#endif
