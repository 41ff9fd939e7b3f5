/* team.h — the thread team of a batch of steps (team.c): its size, its barrier and the
 * split of the fixed force blocks between its threads, and the CPUs this process may use.
 * The barrier's fast path and the balance's tick are inline: the step loop (integrator.c)
 * calls them several times a step. */
#ifndef DILATO_TEAM_H
#define DILATO_TEAM_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#if defined(__linux__) && !defined(DL_BAR_NO_FUTEX)
#define DL__HAVE_FUTEX 1
#else
#define DL__HAVE_FUTEX 0
#include <pthread.h>
#endif

#include "sim.h"
#include "timing.h"

/* the split between threads is revised every this many steps */
#define DL_BALANCE_EVERY 64

/* How long a barrier spins before it sleeps, in ns: at most DL_BAR_SPIN_NS, halved (down
 * to DL_BAR_SPIN_MIN_NS) after each wait that ended asleep, grown back by a sixteenth of
 * the maximum after each wait that did not. Measured on the 2-core host
 * (docs/DESIGN-notes.md, "The barrier"): a quiet 2-thread wait at the paper scene ends
 * well within the maximum, so a quiet team never sleeps; beside busy processes a spin
 * burns the time slice the scheduler would otherwise give back at the wake-up, and the
 * shortest spin was the fastest there. DILATO_BARRIER_SPIN_NS fixes the spin (no
 * adaptation; 0: sleep at once) for such measurements. */
#define DL_BAR_SPIN_NS 50000
#define DL_BAR_SPIN_MIN_NS 1000
/* A team larger than the CPUs it may use spins this long at most (its peers are mostly
 * off-CPU). */
#define DL_BAR_SPIN_OVER_NS 2000

/* One thread's barrier flag, on its own cache line: the epoch it reached (a 32-bit futex
 * word; a batch has far fewer than 2^31 barriers) and how many threads sleep on it. */
struct dl__flag {
  _Alignas(64) _Atomic int32_t e;
  _Atomic int32_t sleepers;
  long spin; /* this thread's current spin, ns (only it reads and writes it) */
};

/* The barrier of one batch's team: a flag per thread, the spin length, and (where there
 * is no futex) the mutex and condition variable the sleepers wait on. */
struct dl__barrier {
  struct dl__flag flag[DL_MAX_TEAM];
  long spin_ns;   /* the longest spin before sleeping (dl__bar_init)                */
  int adapt;      /* 1: each thread's spin adapts (halved when it slept); 0: fixed   */
  long sleeps;    /* waits that ended asleep, all threads (relaxed; reporting only)  */
#if !DL__HAVE_FUTEX
  pthread_mutex_t mu;
  pthread_cond_t cv;
#endif
};

/* Set up the barrier of a team of nt threads for a batch (zeroed flags, the spin length of
 * s, the fallback's mutex); dl__bar_fini releases what it set up. */
void dl__bar_init(struct dl__barrier *b, const struct dl_sim *s, int nt);
void dl__bar_fini(struct dl__barrier *b, struct dl_sim *s); /* s (may be NULL) counts the sleeps */
/* The slow path of dl__bar: sleep until flag k reaches e (team.c). */
void dl__bar_sleep(struct dl__barrier *b, int k, int32_t e);
/* Wake whoever sleeps on flag t (team.c). */
void dl__bar_wake(struct dl__barrier *b, int t);

/* Barrier of a team of nt threads: publish the new epoch, wait for everyone's (a
 * release store and acquire loads: writes before it happen before reads after it).
 * Spins up to its current spin (DL_BAR_SPIN_NS), then sleeps (futex, or the condition
 * variable) until woken by the thread it waits for: a thread that lost its core costs
 * its own time, not the team's. The store of the flag and the load of its sleepers are sequentially
 * consistent, as are a sleeper's count and its load of the flag: either the waker sees
 * the sleeper or the sleeper sees the new epoch (no lost wake-up). */
static inline void dl__bar(struct dl__barrier *b, int t, int nt, int64_t *epoch) {
  if (nt == 1) return;
  const int32_t e = (int32_t)++*epoch;
  atomic_store_explicit(&b->flag[t].e, e, memory_order_seq_cst);
  if (atomic_load_explicit(&b->flag[t].sleepers, memory_order_seq_cst) > 0) dl__bar_wake(b, t);
  double t_end = -1.0; /* the spin's deadline, taken at the first wait */
  const long spin = b->flag[t].spin;
  int slept = 0;
  for (int k = 0; k < nt; k++) {
    if (k == t) continue;
    unsigned spins = 0;
    while (atomic_load_explicit(&b->flag[k].e, memory_order_acquire) < e) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if ((++spins & 15) != 0) continue; /* the clock every 16 pauses (tens of ns) */
      const double now = dl__clock();
      if (t_end < 0.0) t_end = now + 1e-9 * (double)spin;
      if (now >= t_end) {
        dl__bar_sleep(b, k, e);
        slept = 1;
        break;
      }
    }
  }
  if (b->adapt) {
    if (slept)
      b->flag[t].spin = spin / 2 > DL_BAR_SPIN_MIN_NS ? spin / 2 : DL_BAR_SPIN_MIN_NS;
    else if (spin < b->spin_ns)
      b->flag[t].spin = spin + b->spin_ns / 16 < b->spin_ns ? spin + b->spin_ns / 16 : b->spin_ns;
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
/* The CPUs this process may use: the affinity mask's (omp_get_num_procs), capped by the
 * tightest cgroup CPU quota of its cgroup and their ancestors (v2 cpu.max, v1
 * cpu.cfs_quota_us; rounded up). why (may be NULL) gets a line saying what decided it.
 * DILATO_CGROUP_ROOT replaces /sys/fs/cgroup (tests). */
int dl__cpus_usable(char *why, size_t len);
/* The quota (CPUs, 0: none) that the cgroup file proc_cgroup (as /proc/self/cgroup)
 * names under the cgroup mount root; where (may be NULL) gets the folder that sets it. */
double dl__cgroup_cpus(const char *proc_cgroup, const char *root, char *where, size_t len);
/* dl__cpus_usable of s, counted once. */
int dl__team_cpus(struct dl_sim *s);
/* The team a batch of *K steps runs, of the nt that dl__team_size asks for: nt, or one
 * thread while one thread is measured to be faster (a busy machine; team.c). A probe of
 * the other size lowers *K to its own length (the caller runs the rest after it). */
int dl__team_pick(struct dl_sim *s, int nt, int64_t *K);
/* After a batch of `done` steps picked by dl__team_pick: its measured rate. */
void dl__team_account(struct dl_sim *s, int ran, int64_t done);
/* The decision of dl__team_account, without the clock (tests drive it): a batch of `done`
 * steps ran with `ran` threads at `rate` particle-steps/s, its barriers slept `slept` times.
 * Sets the next batch's size (T->one) and the probe plan (T->probe_in, T->probe_every). */
struct dl__team;
void dl__team_decide(struct dl__team *T, int ran, int64_t done, double rate, long slept);
/* Even split of the blocks among nt threads. */
void dl__split_even(int *split, int nt);
/* The master's revision of the split `next` of a team of nt threads (team.c). */
void dl__rebalance(struct dl_sim *s, int *next, int nt);

#endif
