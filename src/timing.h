/* timing.h — the wall clock of the profiling counters (timing.c) and of the load
 * balance's fallback tick (team.h). Inline: the step loop reads it between kernels. */
#ifndef DILATO_TIMING_H
#define DILATO_TIMING_H

#include <time.h>

/* Seconds on the monotonic clock. */
static inline double dl__clock(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
