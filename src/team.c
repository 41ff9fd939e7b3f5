/* team.c — the thread team that runs a batch of steps: how many threads (the set
 * count, fewer for a small system), and which of the fixed force blocks each of them runs
 * (the load balance). None of it changes a bit: the blocks are fixed and each one sums
 * its forces in the same order whichever thread runs it (docs/model.md §7 rule 2), so the
 * balance is free to follow the measured speed of the cores. The barrier's fast path is
 * inline, in team.h; its sleep (a Linux futex, else a condition variable) is here, with
 * the count of CPUs this process may use (affinity mask, cgroup CPU quota). */
#include "team.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#if DL__HAVE_FUTEX
#include <linux/futex.h>
#include <sys/syscall.h>
#endif

/* ---------------------------------------------------------------- barrier -------- */

/* The spin length of the teams of s: DILATO_BARRIER_SPIN_NS (ns, >= 0) when set, else
 * DL_BAR_SPIN_NS; a team larger than the usable CPUs spins DL_BAR_SPIN_OVER_NS at most. */
static long dl__spin_ns(struct dl_sim *s, int nt) {
  if (s->team.spin_ns == 0) {
    const char *v = getenv("DILATO_BARRIER_SPIN_NS");
    char *end = NULL;
    long x = v && *v ? strtol(v, &end, 10) : -1;
    s->team.spin_ns = (x >= 0 && end && *end == '\0') ? x + 1 : DL_BAR_SPIN_NS + 1; /* +1: set */
    s->team.spin_env = x >= 0 && end && *end == '\0';
  }
  long ns = s->team.spin_ns - 1;
  if (!s->team.spin_env && nt > dl__team_cpus(s) && ns > DL_BAR_SPIN_OVER_NS) ns = DL_BAR_SPIN_OVER_NS;
  return ns;
}

void dl__bar_init(struct dl__barrier *b, const struct dl_sim *s, int nt) {
  (void)nt;
  b->spin_ns = s->team.bar_spin_ns;
  b->adapt = !s->team.spin_env;
  for (int t = 0; t < DL_MAX_TEAM; t++) {
    atomic_init(&b->flag[t].e, 0);
    atomic_init(&b->flag[t].sleepers, 0);
    b->flag[t].spin = b->spin_ns;
  }
  b->sleeps = 0;
#if !DL__HAVE_FUTEX
  pthread_mutex_init(&b->mu, NULL);
  pthread_cond_init(&b->cv, NULL);
#endif
}

void dl__bar_fini(struct dl__barrier *b, struct dl_sim *s) {
  if (s) s->team.sleeps += b->sleeps;
#if !DL__HAVE_FUTEX
  pthread_mutex_destroy(&b->mu);
  pthread_cond_destroy(&b->cv);
#endif
}

void dl__bar_sleep(struct dl__barrier *b, int k, int32_t e) {
  struct dl__flag *f = &b->flag[k];
#if DL__HAVE_FUTEX
  atomic_fetch_add_explicit(&f->sleepers, 1, memory_order_seq_cst);
  for (;;) {
    const int32_t cur = atomic_load_explicit(&f->e, memory_order_seq_cst);
    if (cur >= e) break;
    /* returns at once (EAGAIN) when the flag moved on since the load */
    syscall(SYS_futex, (int32_t *)&f->e, FUTEX_WAIT_PRIVATE, cur, NULL, NULL, 0);
  }
  atomic_fetch_sub_explicit(&f->sleepers, 1, memory_order_relaxed);
#else
  pthread_mutex_lock(&b->mu);
  atomic_fetch_add_explicit(&f->sleepers, 1, memory_order_seq_cst);
  while (atomic_load_explicit(&f->e, memory_order_seq_cst) < e) pthread_cond_wait(&b->cv, &b->mu);
  atomic_fetch_sub_explicit(&f->sleepers, 1, memory_order_relaxed);
  pthread_mutex_unlock(&b->mu);
#endif
  __atomic_fetch_add(&b->sleeps, 1, __ATOMIC_RELAXED);
}

void dl__bar_wake(struct dl__barrier *b, int t) {
#if DL__HAVE_FUTEX
  syscall(SYS_futex, (int32_t *)&b->flag[t].e, FUTEX_WAKE_PRIVATE, INT_MAX, NULL, NULL, 0);
#else
  (void)t;
  pthread_mutex_lock(&b->mu); /* a sleeper between its count and its wait holds it */
  pthread_cond_broadcast(&b->cv);
  pthread_mutex_unlock(&b->mu);
#endif
}

/* ---------------------------------------------------------------- CPUs ----------- */

/* The CPU quota of one cgroup folder: cpu.max (v2: "QUOTA PERIOD" or "max PERIOD") or
 * cpu.cfs_quota_us / cpu.cfs_period_us (v1; -1: none), as CPUs; 0 where there is none. */
static double dl__cgroup_quota_at(const char *dir, int v2) {
  char path[2 * PATH_MAX + 32];
  double q = -1.0, p = 0.0;
  if (v2) {
    snprintf(path, sizeof path, "%s/cpu.max", dir);
    FILE *f = fopen(path, "r");
    if (!f) return 0.0;
    char qs[32] = "";
    if (fscanf(f, "%31s %lf", qs, &p) == 2 && strcmp(qs, "max") != 0) q = strtod(qs, NULL);
    fclose(f);
  } else {
    snprintf(path, sizeof path, "%s/cpu.cfs_quota_us", dir);
    FILE *f = fopen(path, "r");
    if (!f) return 0.0;
    if (fscanf(f, "%lf", &q) != 1) q = -1.0;
    fclose(f);
    snprintf(path, sizeof path, "%s/cpu.cfs_period_us", dir);
    if (!(f = fopen(path, "r"))) return 0.0;
    if (fscanf(f, "%lf", &p) != 1) p = 0.0;
    fclose(f);
  }
  return q > 0.0 && p > 0.0 ? q / p : 0.0;
}

double dl__cgroup_cpus(const char *proc_cgroup, const char *root, char *where, size_t len) {
  FILE *f = fopen(proc_cgroup, "r");
  if (!f) return 0.0;
  char line[PATH_MAX + 128];
  double best = 0.0;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\n")] = '\0';
    char *c1 = strchr(line, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c2) continue;
    *c1 = *c2 = '\0';
    const char *ctl = c1 + 1, *cg = c2 + 1;
    int v2 = ctl[0] == '\0', v1 = 0;
    if (!v2) /* v1: a hierarchy whose controllers include "cpu" */
      for (const char *q = ctl; *q;) {
        size_t n = strcspn(q, ",");
        if (n == 3 && !strncmp(q, "cpu", 3)) v1 = 1;
        q += n + (q[n] == ',');
      }
    if (!v2 && !v1) continue;
    /* the cgroup's own folder and each ancestor's: the tightest quota binds */
    char mount[PATH_MAX + 16];
    if (v2) { /* the unified mount: the root itself, or root/unified on a hybrid system */
      snprintf(mount, sizeof mount, "%s/unified/cgroup.controllers", root);
      if (access(mount, F_OK) == 0) snprintf(mount, sizeof mount, "%s/unified", root);
      else snprintf(mount, sizeof mount, "%s", root);
    } else { /* root/<its controllers> ("cpu,cpuacct"), else root/cpu */
      snprintf(mount, sizeof mount, "%s/%s", root, ctl);
      if (access(mount, F_OK) != 0) snprintf(mount, sizeof mount, "%s/cpu", root);
    }
    char dir[2 * PATH_MAX + 8];
    snprintf(dir, sizeof dir, "%s%s", mount, strcmp(cg, "/") ? cg : "");
    for (;;) {
      const double q = dl__cgroup_quota_at(dir, v2);
      if (q > 0.0 && (best == 0.0 || q < best)) {
        best = q;
        if (where) snprintf(where, len, "%s", dir);
      }
      char *slash = strrchr(dir, '/');
      if (!slash || (size_t)(slash - dir) < strlen(mount)) break;
      *slash = '\0';
    }
  }
  fclose(f);
  return best;
}

int dl__cpus_usable(char *why, size_t len) {
  const int mask = omp_get_num_procs(); /* the affinity mask's CPUs (libgomp reads it) */
  char where[2 * PATH_MAX + 8] = "";
  const char *root = getenv("DILATO_CGROUP_ROOT"); /* tests point it at a made-up tree */
  const double quota = dl__cgroup_cpus("/proc/self/cgroup", root && *root ? root : "/sys/fs/cgroup",
                                       where, sizeof where);
  int n = mask > 0 ? mask : 1;
  /* a quota of 1.5 CPUs lets 2 threads run 75 % of the time each: round up */
  const int qn = quota > 0.0 ? (int)ceil(quota - 1e-9) : 0;
  if (qn > 0 && qn < n) n = qn;
  if (why) {
    if (qn > 0)
      snprintf(why, len, "%d in the affinity mask, a CPU quota of %.3g (%s)", mask, quota, where);
    else
      snprintf(why, len, "%d in the affinity mask, no CPU quota", mask);
  }
  return n;
}

int dl__team_cpus(struct dl_sim *s) {
  if (s->team.cpus <= 0) s->team.cpus = dl__cpus_usable(NULL, 0);
  return s->team.cpus;
}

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
  if (then < 0.97 * now) {
    memcpy(next, cand, (size_t)(nt + 1) * sizeof *next);
    s->team.moves++;
  }
}

/* ---------------------------------------------------------------- shrink --------- */

/* A batch shorter than this is not timed (its fork and barriers dominate). */
#define DL__PICK_MIN_STEPS 256
/* A probe of the other team size runs this many steps (about 50 ms of the paper scene on
 * one thread: many time slices of a busy machine). */
#define DL__PROBE_STEPS 512
/* The probes are counted in batches; each probe that confirms the size in use doubles
 * the interval (up to DL__PROBE_MAX), a switch resets it to DL__PROBE_FIRST. A team batch
 * counts only when its barriers were held up: at least one wait in DL__CALM_STEPS steps
 * ended asleep (a thread waited past its spin, so a peer had lost its core). A team that
 * is never held up is never probed: on quiet cores it pays nothing (a probe there costs
 * about 230 two-thread steps). The first held-up batch after calm ones brings the probe
 * forward to the next batch while no probe has confirmed the team since the last switch,
 * so a neighbour that starts is answered within two batches. */
#define DL__PROBE_FIRST 4
#define DL__PROBE_MAX 256
#define DL__CALM_STEPS 8
/* One thread takes over only when it is this much faster than the whole team. */
#define DL__PICK_MARGIN 1.05

int dl__team_pick(struct dl_sim *s, int nt, int64_t *K) {
  struct dl__team *T = &s->team;
  T->pick_nt = nt;
  T->t_batch = dl__clock();
  if (T->shrink == 0) {
    const char *v = getenv("DILATO_TEAM_SHRINK");
    T->shrink = v && !strcmp(v, "0") ? 2 : 1;
  }
  if (nt < 2 || T->shrink != 1 || T->mode != DL_BALANCE_MEASURED) return nt;
  if (*K < DL__PICK_MIN_STEPS) return T->one ? 1 : nt; /* too short to time: no probe */
  if (T->probe_every == 0) {
    T->probe_every = T->probe_in = DL__PROBE_FIRST;
    T->calm = 1;
  }
  T->sleeps0 = T->sleeps;
  int one = T->one;
  if (T->probe_in <= 0) { /* a probe of the other size, DL__PROBE_STEPS long */
    one = !one;
    if (*K > DL__PROBE_STEPS) *K = DL__PROBE_STEPS;
  }
  return one ? 1 : nt;
}

void dl__team_account(struct dl_sim *s, int ran, int64_t done) {
  struct dl__team *T = &s->team;
  const int nt = T->pick_nt;
  if (nt < 2 || T->shrink != 1 || T->mode != DL_BALANCE_MEASURED || done < DL__PICK_MIN_STEPS) return;
  const double dt = dl__clock() - T->t_batch;
  if (!(dt > 0.0)) return;
  dl__team_decide(T, ran, done, (double)done * (double)s->state.n / dt, T->sleeps - T->sleeps0);
}

void dl__team_decide(struct dl__team *T, int ran, int64_t done, double rate, long slept) {
  const int probe = T->probe_in <= 0;
  if (ran == 1) {
    T->rate_one = rate;
    T->shrunk++;
  } else {
    T->rate_team = rate;
  }
  if (!probe && ran > 1) { /* a team batch: was it held up? */
    if (slept * DL__CALM_STEPS < done) { /* calm: no probe is due */
      T->calm = 1;
      return;
    }
    if (T->calm && T->probe_every == DL__PROBE_FIRST) T->probe_in = 1; /* probe next */
    T->calm = 0;
  }
  if (probe) { /* compare the two sizes, measured a batch apart */
    const int one = T->rate_team > 0.0 && T->rate_one > DL__PICK_MARGIN * T->rate_team;
    if (one == T->one) {
      T->probe_every = T->probe_every * 2 < DL__PROBE_MAX ? T->probe_every * 2 : DL__PROBE_MAX;
    } else {
      T->one = one;
      T->probe_every = DL__PROBE_FIRST;
    }
    T->probe_in = T->probe_every;
  } else {
    T->probe_in--;
  }
}

void dl_sim_team_get(const struct dl_sim *s, struct dl_sim_team *t) {
  memset(t, 0, sizeof *t);
  const int nt = s->team.last_nt > 0 ? s->team.last_nt : 1;
  t->threads = nt;
  t->cpus = s->team.cpus > 0 ? s->team.cpus : dl__cpus_usable(NULL, 0);
  for (int k = 0; k < nt && k < DL_PROFILE_MAXTHREAD; k++)
    t->blocks[k] = s->team.nt == nt ? s->team.split[k + 1] - s->team.split[k] : -1;
  t->moves = s->team.moves;
  t->sleeps = s->team.sleeps;
  t->one = s->team.one && s->team.pick_nt > 1;
  t->team = s->team.pick_nt > 1 ? s->team.pick_nt : nt;
  t->one_batches = s->team.shrunk;
  t->rate_team = s->team.rate_team;
  t->rate_one = s->team.rate_one;
}

int dl__team_size(const struct dl_sim *s) {
  int nt = s->team.nthreads;
  if (nt > 1 && s->team.min_per_thread > 0 && s->state.n < (long)nt * s->team.min_per_thread)
    nt = s->state.n / s->team.min_per_thread > 1 ? (int)(s->state.n / s->team.min_per_thread) : 1;
  if (nt > DL_MAX_TEAM) nt = DL_MAX_TEAM;
  return nt;
}

void dl__team_begin(struct dl_sim *s, int nt, int *split) {
  s->team.bar_spin_ns = nt > 1 ? dl__spin_ns(s, nt) : 0;
  s->team.last_nt = nt;
  if (nt == 1 && s->team.nt > 1) { /* one thread for a while: the team's split is kept */
    dl__split_even(split, 1);
    return;
  }
  if (nt != s->team.nt) { /* a new team: start even */
    dl__split_even(s->team.split, nt);
    for (int b = 0; b < DL_NBLOCK; b++)
      s->team.ticks0[b] = atomic_load_explicit(&s->team.ticks[b], memory_order_relaxed);
    s->team.nt = nt;
  }
  memcpy(split, s->team.split, sizeof s->team.split);
}

void dl__team_end(struct dl_sim *s, const int *split, int same_team) {
  if (s->team.last_nt == 1 && s->team.nt > 1) return; /* the team's split stays */
  memcpy(s->team.split, split, sizeof s->team.split); /* the split of the next step */
  if (!same_team) s->team.nt = 0; /* it was for another team: start even next time */
}
