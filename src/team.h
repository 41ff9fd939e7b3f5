/* team.h — the thread team of a batch of steps (team.c): its size, its barrier and the
 * split of the fixed force blocks between its threads. The barrier and the balance's tick
 * are inline: the step loop (integrator.c) calls them several times a step. */
#ifndef DILATO_TEAM_H
#define DILATO_TEAM_H

#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>

#include "sim.h"
#include "timing.h"

/* the split between threads is revised every this many steps */
#define DL_BALANCE_EVERY 64

/* One thread's barrier flag, on its own cache line. */
struct dl__flag {
  _Alignas(64) _Atomic int64_t e;
};

/* Barrier of a team of nt threads: publish the new epoch, wait for everyone's (a
 * release store and acquire loads: writes before it happen before reads after it).
 * Spins, then yields when the wait is long (an oversubscribed machine). */
static inline void dl__bar(struct dl__flag *flag, int t, int nt, int64_t *epoch) {
  if (nt == 1) return;
  const int64_t e = ++*epoch;
  atomic_store_explicit(&flag[t].e, e, memory_order_release);
  for (int k = 0; k < nt; k++) {
    if (k == t) continue;
    long spins = 0;
    while (atomic_load_explicit(&flag[k].e, memory_order_acquire) < e) {
      if (++spins < 1000) { /* about 20 µs; then give the core away (oversubscribed) */
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        sched_yield();
      }
    }
  }
}

/* A cheap clock for the load balance (any unit). */
static inline double dl__ticks(void) {
#if defined(__x86_64__) || defined(__i386__)
  return (double)__builtin_ia32_rdtsc();
#else
  return dl__clock();
#endif
}

/* The threads a batch of steps asks for: the set thread count, fewer while there are
 * fewer grains than the set minimum per thread, at most DL_MAX_TEAM. */
int dl__team_size(const struct dl_sim *s);
/* The block split of a batch's first step for a team of nt threads into split[0..nt]
 * (an even split when the team is new). */
void dl__team_begin(struct dl_sim *s, int nt, int *split);
/* Keep the split of the step after a batch; `same_team`: the batch ran with the team it
 * asked for (otherwise the next batch starts even). */
void dl__team_end(struct dl_sim *s, const int *split, int same_team);
/* Even split of the blocks among nt threads. */
void dl__split_even(int *split, int nt);
/* The master's revision of the split `next` of a team of nt threads (team.c). */
void dl__rebalance(struct dl_sim *s, int *next, int nt);

#endif
