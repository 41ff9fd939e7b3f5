/* throughput.c — particle-steps per second of the cycling phase, at 1 and 2 threads,
 * and against N.
 *
 * The packing comes from a settled deposition cached as a CSV (bench/make_packing);
 * the benchmark scene is the packing's scene with grains.file = that CSV, deposition off,
 * all of its effects on, cycling from step 0. Each configuration is timed `reps` times
 * (after a warm-up of 2000 steps) and the median is printed, with the speed-up of 2
 * threads and the bit-identity check of the two thread counts.
 *
 * usage: throughput PACKING.csv SCENE.cfg [--steps K] [--reps R] [--threads 1|2|1,2] [--profile]
 *                   [--scale]      N = 1e3 … 1e5 built from the packing (see below)
 * --scale: N ≈ 1e3 takes the lowest 1000 grains; larger N place copies of the packing
 * side by side in a container of k·L (the seam overlaps are those of a wall). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
int gethostname(char *name, size_t len);

#include "dilato/dilato.h"
#include "bench_util.h"


static double g_cpu_psps; /* last run: particle-steps per CPU second (all threads) */



/* Build a scene from SCENE.cfg's text with explicit grains (copies side by side). */
static int make_scene(const char *scene_path, const struct pack *p, long nwant, int copies,
                      struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_load(scene_path, sc, &err) != DL_OK) {
    fprintf(stderr, "throughput: %s\n", err.msg);
    return -1;
  }
  double L = sc->width;
  long n = copies > 1 ? p->n * copies : (nwant < p->n ? nwant : p->n);
  /* lowest grains first when taking a subset */
  long *idx = malloc((size_t)p->n * sizeof *idx);
  for (long k = 0; k < p->n; k++) idx[k] = k;
  if (copies <= 1 && n < p->n) {
    /* sort indices by height (insertion into a simple qsort on pairs) */
    double *key = malloc((size_t)p->n * 2 * sizeof *key);
    for (long k = 0; k < p->n; k++) {
      key[2 * k] = p->y[k];
      key[2 * k + 1] = (double)k;
    }
    qsort(key, (size_t)p->n, 2 * sizeof *key, bench_cmpd);
    for (long k = 0; k < p->n; k++) idx[k] = (long)key[2 * k + 1];
    free(key);
  }
  struct dl_grains_init *g = &sc->init;
  g->n = n;
  g->id = malloc((size_t)n * sizeof *g->id);
  g->x = malloc((size_t)n * sizeof(double));
  g->y = malloc((size_t)n * sizeof(double));
  g->r = malloc((size_t)n * sizeof(double));
  g->vx = calloc((size_t)n, sizeof(double));
  g->vy = calloc((size_t)n, sizeof(double));
  g->omega = calloc((size_t)n, sizeof(double));
  long q = 0;
  int nc = copies > 1 ? copies : 1;
  for (int c = 0; c < nc; c++)
    for (long k = 0; k < p->n && q < n; k++) {
      long s = idx[k];
      g->id[q] = q;
      g->x[q] = p->x[s] + c * L;
      g->y[q] = p->y[s];
      g->r[q] = p->r[s];
      q++;
    }
  free(idx);
  sc->width = L * nc;
  sc->n_grains = n;
  sc->deposit = 0;
  sc->relax_steps = 0;
  sc->cycles = 1000000;
  return 0;
}

/* A simulation of the scene at `threads` threads after the 2000 warm-up steps. */
static struct dl_sim *start_sim(const struct dl_scene *sc, int threads) {
  struct dl_error err = {0};
  struct dl_sim *s;
  if (dl_sim_create(sc, &s, &err) != DL_OK) {
    fprintf(stderr, "throughput: %s\n", err.msg);
    exit(1);
  }
  dl_sim_set_threads(s, threads);
  if (dl_sim_advance(s, 2000, &err) != DL_OK) {
    fprintf(stderr, "throughput: %s\n", err.msg);
    exit(1);
  }
  return s;
}

static double run_once(const struct dl_scene *sc, int threads, long steps, uint64_t *hash,
                       double *z) {
  struct dl_error err = {0};
  struct dl_sim *s = start_sim(sc, threads);
  double t0 = bench_now(), c0 = bench_cpu_now();
  if (dl_sim_advance(s, steps, &err) != DL_OK) {
    fprintf(stderr, "throughput: %s\n", err.msg);
    exit(1);
  }
  double t = bench_now() - t0;
  g_cpu_psps = (double)steps * (double)dl_sim_ngrains(s) / (bench_cpu_now() - c0);
  if (hash) *hash = dl_sim_state_hash(s);
  if (z) {
    struct dl_sim_stats st;
    dl_sim_stats(s, &st);
    *z = st.coordination;
  }
  double psps = (double)steps * (double)dl_sim_ngrains(s) / t;
  if (threads > 1) { /* what the team did (bench/contention reads it) */
    struct dl_sim_team tm;
    dl_sim_team_get(s, &tm);
    printf("# team %d: %ld one-thread batches, %s now; %ld split moves, %ld barrier sleeps\n", threads,
           tm.one_batches, tm.one ? "one thread" : "the team", tm.moves, tm.sleeps);
  }
  dl_sim_free(s);
  return psps;
}

/* Where the time of a step goes: a profiled segment (dl_sim_profile) after the warm-up. */
static void profile_once(const struct dl_scene *sc, int threads, long steps) {
  struct dl_error err = {0};
  struct dl_sim *s = start_sim(sc, threads);
  dl_sim_profile(s, 1);
  double t0 = bench_now();
  if (dl_sim_advance(s, steps, &err) != DL_OK) {
    fprintf(stderr, "throughput: %s\n", err.msg);
    exit(1);
  }
  double wall = bench_now() - t0;
  struct dl_sim_profile p;
  dl_sim_profile_get(s, &p);
  const double ps = (double)p.steps * (double)dl_sim_ngrains(s);
  printf("# profile, %d thread(s), %lld steps, %lld rebuilds; per grain: %.3f candidate pairs, "
         "%.3f contacts, %.3f on the wall list; %ld cross-block pairs\n",
         threads, (long long)p.steps, (long long)p.builds, (double)p.pairs / dl_sim_ngrains(s),
         (double)p.contacts / dl_sim_ngrains(s), (double)p.wall_candidates / dl_sim_ngrains(s),
         p.cross_pairs);
  printf("%-14s %12s %8s\n", "phase", "ns/p-step", "share");
  double tot = 0;
  for (int q = 0; q < DL_NPHASE; q++) tot += p.seconds[q];
  for (int q = 0; q < DL_NPHASE; q++)
    printf("%-14s %12.2f %7.1f%%\n", dl_phase_name(q), 1e9 * p.seconds[q] / ps, 100 * p.seconds[q] / tot);
  printf("%-14s %12.2f   (wall %.2f ns/p-step%s)\n", "sum", 1e9 * tot / ps, 1e9 * wall / ps,
         threads > 1 ? "; force phases are CPU time of all threads" : "");
  /* force work of each fixed block, summed over threads */
  printf("# force blocks (ns/p-step):");
  for (int b = 0; b < p.nblocks; b++) printf(" %.2f", 1e9 * p.block_seconds[b] / ps);
  printf("\n");
  if (threads > 1) {
    printf("# compute time per thread (ns/p-step, waits excluded) and mean blocks per step:");
    for (int t = 0; t < p.nthreads; t++) printf(" %.2f (%.2f)", 1e9 * p.thread_busy[t] / ps, p.thread_blocks[t]);
    printf("\n");
  }
  dl_sim_free(s);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: throughput PACKING.csv SCENE.cfg [--steps K] [--reps R] [--threads 1|2|1,2] [--profile] [--scale]\n");
    return 2;
  }
  long steps = 20000;
  int reps = 3, scale = 0, tmin = 1, tmax = 2, prof = 0;
  for (int a = 3; a < argc; a++) {
    if (!strcmp(argv[a], "--steps") && a + 1 < argc) steps = atol(argv[++a]);
    else if (!strcmp(argv[a], "--threads") && a + 1 < argc) { /* 1, 2 (alone: bench/contention) or 1,2 */
      a++;
      tmin = strcmp(argv[a], "2") ? 1 : 2;
      tmax = strcmp(argv[a], "1") ? 2 : 1;
    }
    else if (!strcmp(argv[a], "--reps") && a + 1 < argc) reps = atoi(argv[++a]);
    else if (!strcmp(argv[a], "--scale")) scale = 1;
    else if (!strcmp(argv[a], "--profile")) prof = 1;
  }
  struct pack p;
  if (read_pack(argv[1], &p)) {
    fprintf(stderr, "throughput: cannot read packing %s\n", argv[1]);
    return 1;
  }
  char host[256] = "?";
  gethostname(host, sizeof host);
  printf("# dilato %s (%s) on %s, %ld-grain packing %s, %ld timed steps, median of %d\n",
         dl_version(), dl_git_hash(), host, p.n, argv[1], steps, reps);
  if (!scale) {
    struct dl_scene sc;
    if (make_scene(argv[2], &p, p.n, 1, &sc)) return 1;
    printf("%-8s %-8s %-14s %-10s %s\n", "N", "threads", "p-steps/s", "z", "state hash");
    double med[3] = {0};
    uint64_t h[3] = {0};
    for (int t = tmin; t <= tmax; t++) {
      double v[32], z = 0;
      for (int r = 0; r < reps && r < 32; r++) v[r] = run_once(&sc, t, steps, &h[t], &z);
      qsort(v, (size_t)reps, sizeof v[0], bench_cmpd);
      med[t] = v[reps / 2];
      printf("%-8ld %-8d %-14.4g %-10.3f %016llx\n", sc.init.n, t, med[t], z, (unsigned long long)h[t]);
    }
    if (prof)
      for (int t = tmin; t <= tmax; t++) profile_once(&sc, t, steps);
    if (tmin == tmax) {
      dl_scene_free(&sc);
      return 0;
    }
    printf("speed-up 2/1 threads: %.2f; bit-identical: %s\n", med[2] / med[1], h[1] == h[2] ? "yes" : "NO");
    double hours = 7500.0 * 75000.0 * 1000.0 / med[2] / 3600.0;
    printf("paper run (7500 grains x 75000 steps x 1000 cycles) at 2 threads: %.2f hours\n", hours);
    dl_scene_free(&sc);
    return h[1] == h[2] ? 0 : 1;
  }
  printf("%-8s %-8s %-14s %-14s %-14s\n", "N", "width", "p-steps/s(1)", "ns/p-step", "per-CPU-s");
  long ns[] = {1000, 0, 4, 13};
  for (int q = 0; q < 4; q++) {
    struct dl_scene sc;
    if (q == 0 ? make_scene(argv[2], &p, ns[0], 1, &sc)
               : make_scene(argv[2], &p, p.n, q == 1 ? 1 : (int)ns[q], &sc))
      return 1;
    long st = steps * 7500 / sc.init.n;
    if (st < 200) st = 200;
    double v[32], cv[32];
    for (int r = 0; r < reps && r < 32; r++) {
      v[r] = run_once(&sc, 1, st, NULL, NULL);
      cv[r] = g_cpu_psps;
    }
    qsort(v, (size_t)reps, sizeof v[0], bench_cmpd);
    qsort(cv, (size_t)reps, sizeof cv[0], bench_cmpd);
    printf("%-8ld %-8g %-14.4g %-14.2f %-14.4g\n", sc.init.n, sc.width, v[reps / 2], 1e9 / v[reps / 2], cv[reps / 2]);
    dl_scene_free(&sc);
  }
  return 0;
}
