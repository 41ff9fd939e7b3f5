/* run_rate.h — the progress rate of the run driver (run.c, dl__report): particle-steps
 * per second over the interval since the last report. A forced report right after another
 * (a checkpoint's, the final one) has too short an interval to measure anything — the
 * steps of one batch over microseconds gave an ETA of 00:00:00 with cycles left — so it
 * keeps the last rate measured over at least a second. A pure function, so that the rule
 * is tested alone (tests/test_run_rate.c). */
#ifndef DILATO_RUN_RATE_H
#define DILATO_RUN_RATE_H

#include <stdint.h>

#define DL__RATE_MIN_SPAN 1.0 /* seconds an interval must last to set the rate */

/* The rate to report for `steps` steps of `grains` grains over `span` seconds; *last holds
 * the last rate measured over at least DL__RATE_MIN_SPAN (0: none yet) and is updated. */
static inline double dl__run_rate(int64_t steps, long grains, double span, double *last) {
  const double r = (double)steps * (double)grains / (span > 0 ? span : 1e-9);
  if (span >= DL__RATE_MIN_SPAN) {
    *last = r;
    return r;
  }
  return *last > 0 ? *last : r;
}

#endif
