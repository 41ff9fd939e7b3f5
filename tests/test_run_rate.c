/* test_run_rate.c — the progress rate of the run driver (src/run_rate.h): a report less
 * than a second after the last one keeps the last rate measured over at least a second,
 * so a forced report right after another no longer gives an inflated rate (an ETA of
 * 00:00:00 with cycles left); before any long interval the short one's own rate is used. */
#include "dl_test.h"
#include "run_rate.h"

int main(void) {
  double last = 0.0;
  /* the first report, 2 s after the start: 1e4 steps of 7500 grains */
  DL_CHECK_NEAR(dl__run_rate(10000, 7500, 2.0, &last), 3.75e7, 1e-3);
  DL_CHECK_NEAR(last, 3.75e7, 1e-3);
  /* a checkpoint's forced report 20 µs later, after one batch of 8 steps: the old rule
   * gave 3e9 p-steps/s (ETA about 0); the rate stays the last measured one */
  DL_CHECK_NEAR(dl__run_rate(8, 7500, 2e-5, &last), 3.75e7, 1e-3);
  DL_CHECK_NEAR(last, 3.75e7, 1e-3);
  /* no step and no time at all: still the last rate, not infinity or zero */
  DL_CHECK_NEAR(dl__run_rate(0, 7500, 0.0, &last), 3.75e7, 1e-3);
  /* a long interval sets a new rate */
  DL_CHECK_NEAR(dl__run_rate(6000, 7500, 1.5, &last), 3.0e7, 1e-3);
  DL_CHECK_NEAR(last, 3.0e7, 1e-3);
  /* before any long interval: the short interval's own rate (nothing better is known) */
  double none = 0.0;
  DL_CHECK_NEAR(dl__run_rate(100, 1000, 0.5, &none), 2e5, 1e-6);
  DL_CHECK(none == 0.0);
  DL_TEST_MAIN_END();
}
