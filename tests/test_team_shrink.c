/* test_team_shrink.c — the measured shrink's plan (src/team.c, dl__team_decide), driven
 * with made-up batches: which batches are probes of the other team size, and when one
 * thread takes over and hands back.
 *   - a team whose barriers never sleep (quiet cores) is never probed, however long it runs;
 *   - a team held up from its first batch (a neighbour took a core) probes at its second
 *     batch and, one thread being faster, runs one thread from its third;
 *   - one thread keeps probing the team at doubling intervals and hands back when the team
 *     is faster again (the neighbour left); calm again, the team is not probed any more;
 *   - a held-up team that is still faster than one thread is probed at doubling intervals
 *     (up to 256 batches) counted in held-up batches only;
 *   - a team that flickers between calm and held-up batches is not probed at every flicker.
 * The pick of the batch size is pick's rule: a probe when probe_in <= 0 (the other size). */
#include "dl_test.h"
#include "sim.h"
#include "team.h"

#include <string.h>

#define BATCH 2048

/* The state dl__team_pick gives a new team at its first timed batch. */
static void fresh(struct dl__team *T) {
  memset(T, 0, sizeof *T);
  T->shrink = 1;
  T->mode = DL_BALANCE_MEASURED;
  T->probe_every = T->probe_in = 4;
  T->calm = 1;
}

/* One batch: the threads pick runs (1 or 2), then the decision from the rates and the
 * sleeps of the machine as it is (team rate, one-thread rate, sleeps of a team batch). */
static int batch(struct dl__team *T, double rate_team, double rate_one, long team_sleeps, int *was_probe) {
  const int probe = T->probe_in <= 0;
  const int one = probe ? !T->one : T->one;
  const int ran = one ? 1 : 2;
  *was_probe = probe;
  dl__team_decide(T, ran, BATCH, ran == 1 ? rate_one : rate_team, ran == 1 ? 0 : team_sleeps);
  return ran;
}

int main(void) {
  struct dl__team T;
  int pr, probes;

  /* quiet: 0 sleeps, the team twice as fast: 100000 batches (200 M steps), no probe */
  fresh(&T);
  probes = 0;
  for (int b = 0; b < 100000; b++) {
    DL_CHECK(batch(&T, 1.4e8, 7.2e7, 0, &pr) == 2);
    probes += pr;
  }
  DL_CHECK(probes == 0);
  DL_CHECK(T.one == 0 && T.shrunk == 0);
  /* a few sleeps, under one in DL__CALM_STEPS (8) steps, are still calm */
  for (int b = 0; b < 1000; b++) {
    batch(&T, 1.4e8, 7.2e7, BATCH / 8 - 1, &pr);
    DL_CHECK(!pr);
  }

  /* a neighbour from the first batch: the team sleeps, one thread is faster */
  fresh(&T);
  DL_CHECK(batch(&T, 4.0e7, 7.0e7, 500, &pr) == 2 && !pr);
  DL_CHECK(batch(&T, 4.0e7, 7.0e7, 500, &pr) == 1 && pr); /* the probe, at the second batch */
  DL_CHECK(T.one == 1);
  for (int b = 0; b < 3; b++) DL_CHECK(batch(&T, 4.0e7, 7.0e7, 500, &pr) == 1 && !pr);
  /* one thread probes the team at doubling intervals: 4, 8, 16 ... batches */
  int last = 2, gaps[6], ng = 0;
  for (int b = 6; b < 300 && ng < 6; b++) {
    const int ran = batch(&T, 4.0e7, 7.0e7, 500, &pr);
    if (pr) {
      DL_CHECK(ran == 2);
      gaps[ng++] = b - last;
      last = b;
    }
  }
  DL_CHECK(ng == 6);
  /* a gap is the interval's batches plus the probe itself: 9, 17, 33, ... */
  for (int k = 2; k < ng; k++) DL_CHECK(gaps[k] - 1 == 2 * (gaps[k - 1] - 1) || gaps[k] - 1 == 256);
  DL_CHECK(T.one == 1);
  /* the neighbour leaves: the next probe finds the team faster and hands back */
  int back = -1;
  for (int b = 0; b < 600 && back < 0; b++) {
    batch(&T, 1.4e8, 7.2e7, 0, &pr);
    if (pr) back = b;
  }
  DL_CHECK(back >= 0);
  DL_CHECK(T.one == 0);
  /* calm again: the team is not probed any more */
  probes = 0;
  for (int b = 0; b < 10000; b++) {
    DL_CHECK(batch(&T, 1.4e8, 7.2e7, 0, &pr) == 2);
    probes += pr;
  }
  DL_CHECK(probes == 0);

  /* held up but still faster than one thread: probes at 2, then 4, 8, ..., 256 held-up
   * batches apart; calm batches between them do not count */
  fresh(&T);
  probes = 0;
  int at[12], na = 0;
  for (int b = 0; b < 4000; b++) {
    const long sl = (b % 2) ? 0 : 500; /* every other batch calm */
    DL_CHECK(batch(&T, 1.0e8, 7.0e7, sl, &pr) == (pr ? 1 : 2));
    if (pr && na < 12) at[na++] = b;
    probes += pr;
  }
  DL_CHECK(T.one == 0);
  DL_CHECK(na >= 6);
  DL_CHECK(at[0] <= 2); /* brought forward: the second or third batch */
  /* 4000 batches of which 2000 held up: intervals 8, 16, ..., 256 -> at most about 15 probes */
  DL_CHECK(probes <= 16);
  DL_CHECK(probes >= 8);

  /* DL__PICK_MARGIN: one thread 3 % faster does not take over */
  fresh(&T);
  for (int b = 0; b < 200; b++) batch(&T, 7.0e7, 7.2e7, 500, &pr);
  DL_CHECK(T.one == 0);
  DL_TEST_MAIN_END();
}
