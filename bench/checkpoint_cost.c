/* checkpoint_cost.c — time and size of one checkpoint of a paper-sized state.
 *
 * A synthetic state with the paper's N = 7500 grains (every effect on, so ζ and the wall
 * springs are stored) and a realistic Verlet list of 2.5 N pairs is filled directly in
 * struct dl_sim (positions on a jittered lattice, random velocities, forces and springs,
 * a shuffled memory order as after a spatial sort); then dl_checkpoint_write, _load and
 * _inspect are timed (median of several runs) and the file size reported.
 * Usage: bench_checkpoint_cost [DIR] (default /tmp). */
#include <gsl/gsl_rng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <time.h>

#include "dilato/checkpoint.h"
#include "sim.h"

#define NRUN 7

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
static int cmpd(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}
static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmpd);
  return v[n / 2];
}

int main(int argc, char **argv) {
  const char *dir = argc > 1 ? argv[1] : "/tmp";
  const long N = 7500, NP = (long)(2.5 * N);
  const char *text =
      "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
      "grains = { count = 7500; };\ncontainer = { width = 30.0; };\n";
  struct dl_scene sc;
  struct dl_error err;
  struct dl_sim *s;
  if (dl_scene_parse(text, "paper-size", NULL, &sc, &err) || dl_sim_create(&sc, &s, &err)) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  if (dl__sim_reserve(s, N, NP) != DL_OK) return 1;
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  s->state.n = s->state.inserted = N;
  for (long k = 0; k < N; k++) s->state.id[k] = k;
  for (long k = N - 1; k > 0; k--) { /* shuffled memory order */
    long j = (long)gsl_rng_uniform_int(g, (unsigned long)k + 1);
    int64_t t = s->state.id[k];
    s->state.id[k] = s->state.id[j];
    s->state.id[j] = t;
  }
  for (long k = 0; k < N; k++) {
    long id = s->state.id[k];
    s->state.x[k] = 0.5 + (double)(id % 30) + 0.01 * gsl_rng_uniform(g);
    s->state.y[k] = 0.5 + (double)(id / 30) * 0.87 + 0.01 * gsl_rng_uniform(g);
    s->state.vx[k] = 1e-3 * (gsl_rng_uniform(g) - 0.5);
    s->state.vy[k] = 1e-3 * (gsl_rng_uniform(g) - 0.5);
    s->state.w[k] = 1e-2 * (gsl_rng_uniform(g) - 0.5);
    s->state.fx[k] = gsl_rng_uniform(g) - 0.5;
    s->state.fy[k] = -9.81 + gsl_rng_uniform(g);
    s->state.tq[k] = 0.1 * (gsl_rng_uniform(g) - 0.5);
    s->state.r0[k] = 0.4 + 0.2 * gsl_rng_uniform(g);
    s->state.m[k] = sc.density * 3.141592653589793 * s->state.r0[k] * s->state.r0[k];
    s->state.xref[k] = s->state.x[k];
    s->state.yref[k] = s->state.y[k];
    for (int q = 0; q < 3; q++)
      s->state.zw[3 * k + q] = (id % 30 == 0 && q == 1) ? 1e-4 * gsl_rng_uniform(g) : 0.0;
  }
  long p = 0;
  for (long i = 0; i < N && p < NP; i++) /* ~2.5 partners ahead of each slot, i < j */
    for (long j = i + 1; j < N && j <= i + 3 && p < NP; j++) {
      if (j == i + 3 && (i % 2)) continue;
      s->state.pi[p] = (int32_t)i;
      s->state.pj[p] = (int32_t)j;
      s->state.zeta[p] = (p % 3) ? 1e-4 * (gsl_rng_uniform(g) - 0.5) : 0.0;
      p++;
    }
  s->state.npair = p;
  s->state.stage = DL_STAGE_CYCLE;
  s->state.step = 123456789;
  if (dl__sim_derive(s, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  char path[1024];
  snprintf(path, sizeof path, "%s/bench-ckpt.h5", dir);
  double tw[NRUN], tl[NRUN], ti[NRUN];
  for (int r = 0; r < NRUN; r++) {
    double t0 = now();
    if (dl_checkpoint_write(s, path, 0, &err)) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
    double t1 = now();
    struct dl_sim *q;
    if (dl_checkpoint_load(path, NULL, &q, NULL, &err)) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
    double t2 = now();
    if (dl_sim_state_hash(q) != dl_sim_state_hash(s)) fprintf(stderr, "hash mismatch!\n");
    dl_sim_free(q);
    struct dl_ckpt_info info;
    double t3 = now();
    dl_checkpoint_inspect(path, &info, &err);
    double t4 = now();
    dl_ckpt_info_free(&info);
    tw[r] = t1 - t0;
    tl[r] = t2 - t1;
    ti[r] = t4 - t3;
  }
  struct stat st;
  stat(path, &st);
  double raw = (double)N * (14 * 8 + 3 * 8) + (double)s->state.npair * 24 + 5000;
  struct utsname u;
  uname(&u);
  printf("# checkpoint cost: N = %ld grains, %ld pairs (%.2f N), every effect on\n", N,
         s->state.npair, (double)s->state.npair / (double)N);
  printf("# machine %s %s, dilato %s (%s), median of %d runs, file in %s\n", u.nodename, u.machine,
         dl_version(), dl_git_hash(), NRUN, dir);
  printf("%-28s %12s\n", "quantity", "value");
  printf("%-28s %12.2f\n", "write (ms, incl. fsync)", 1e3 * median(tw, NRUN));
  printf("%-28s %12.2f\n", "load (ms)", 1e3 * median(tl, NRUN));
  printf("%-28s %12.2f\n", "inspect/verify (ms)", 1e3 * median(ti, NRUN));
  printf("%-28s %12.1f\n", "file size (kB)", (double)st.st_size / 1024.0);
  printf("%-28s %12.1f\n", "raw state (kB)", raw / 1024.0);
  printf("%-28s %12.1f\n", "bytes per grain", (double)st.st_size / (double)N);
  remove(path);
  gsl_rng_free(g);
  dl_sim_free(s);
  dl_scene_free(&sc);
  return 0;
}
