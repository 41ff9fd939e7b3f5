/* team.c — the thread team that runs a batch of steps: how many threads (the set
 * count, fewer for a small system), and which of the fixed force blocks each of them runs
 * (the load balance). None of it changes a bit: the blocks are fixed and each one sums
 * its forces in the same order whichever thread runs it (DESIGN.md §3 rule 2), so the
 * balance is free to follow the measured speed of the cores. The barrier is inline, in
 * team.h. */
#include <stdatomic.h>
#include <string.h>

#include "team.h"

void dl_sim_set_threads(struct dl_sim *s, int nthreads) {
  s->team.nthreads = nthreads < 1 ? 1 : nthreads;
}

void dl_sim_set_balance(struct dl_sim *s, enum dl_balance mode) {
  s->team.mode = mode;
  s->team.nt = 0; /* start again from an even split */
}

void dl_sim_set_min_grains_per_thread(struct dl_sim *s, long grains) {
  s->team.min_per_thread = grains > 0 ? grains : 0;
}

/* Even split of the blocks among nt threads. */
void dl__split_even(int *split, int nt) {
  for (int t = 0; t <= nt; t++) split[t] = t * DL_NBLOCK / nt;
}

/* The master's revision of the block split, from each block's force-pass time over the
 * last DL_BALANCE_EVERY steps as measured on the core that ran it: cut the blocks into
 * runs of equal time (a slow core's blocks measure longer, so it gets fewer of them; the
 * revision repeats until the runs agree). Adopted only when it shortens the predicted
 * step by 3 % (no flapping on noise). The split of step n+1 is written during step n
 * into the other parity's slot: the threads read it only after the barrier that ends
 * step n, and nobody reads that slot during step n. */
void dl__rebalance(struct dl_sim *s, int *next, int nt) {
  if (s->team.mode == DL_BALANCE_EVEN || nt > DL_NBLOCK) return;
  if (s->team.mode == DL_BALANCE_SHUFFLE) { /* any split with a block or more per thread */
    next[0] = 0;
    for (int t = 1; t < nt; t++) {
      s->team.draw = s->team.draw * 6364136223846793005ull + 1442695040888963407ull;
      const int room = DL_NBLOCK - (nt - t) - next[t - 1]; /* blocks this cut may pass */
      next[t] = next[t - 1] + 1 + (int)((s->team.draw >> 33) % (uint64_t)room);
    }
    next[nt] = DL_NBLOCK;
    return;
  }
  double m[DL_NBLOCK], pre[DL_NBLOCK + 1];
  pre[0] = 0.0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    const double v = atomic_load_explicit(&s->team.ticks[b], memory_order_relaxed);
    m[b] = v - s->team.ticks0[b];
    s->team.ticks0[b] = v;
    if (!(m[b] > 0.0)) return; /* a block not measured yet */
    pre[b + 1] = pre[b] + m[b];
  }
  const double W = pre[DL_NBLOCK];
  int cand[DL_MAX_TEAM + 1];
  cand[0] = 0;
  for (int t = 1; t < nt; t++) {
    const double goal = W * t / nt;
    int e = cand[t - 1] + 1;
    while (e < DL_NBLOCK && pre[e + 1] <= goal) e++;
    if (e < DL_NBLOCK && goal - pre[e] > pre[e + 1] - goal) e++; /* the nearer cut */
    if (e > DL_NBLOCK - (nt - t)) e = DL_NBLOCK - (nt - t);       /* room for the rest */
    cand[t] = e;
  }
  cand[nt] = DL_NBLOCK;
  double now = 0.0, then = 0.0;
  for (int t = 0; t < nt; t++) {
    const double a = pre[next[t + 1]] - pre[next[t]], b = pre[cand[t + 1]] - pre[cand[t]];
    if (a > now) now = a;
    if (b > then) then = b;
  }
  if (then < 0.97 * now) memcpy(next, cand, (size_t)(nt + 1) * sizeof *next);
}

int dl__team_size(const struct dl_sim *s) {
  int nt = s->team.nthreads;
  if (nt > 1 && s->team.min_per_thread > 0 && s->state.n < (long)nt * s->team.min_per_thread)
    nt = s->state.n / s->team.min_per_thread > 1 ? (int)(s->state.n / s->team.min_per_thread) : 1;
  if (nt > DL_MAX_TEAM) nt = DL_MAX_TEAM;
  return nt;
}

void dl__team_begin(struct dl_sim *s, int nt, int *split) {
  if (nt != s->team.nt) { /* a new team: start even */
    dl__split_even(s->team.split, nt);
    for (int b = 0; b < DL_NBLOCK; b++)
      s->team.ticks0[b] = atomic_load_explicit(&s->team.ticks[b], memory_order_relaxed);
    s->team.nt = nt;
  }
  memcpy(split, s->team.split, sizeof s->team.split);
}

void dl__team_end(struct dl_sim *s, const int *split, int same_team) {
  memcpy(s->team.split, split, sizeof s->team.split); /* the split of the next step */
  if (!same_team) s->team.nt = 0; /* it was for another team: start even next time */
}
