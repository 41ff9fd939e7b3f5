/* msd_speed.c — time of the per-slice FFT MSD (dl_msd_slices) on synthetic random walks.
 * Usage: bench_msd_speed [N FRAMES REPEATS] (default 7500 1000 5; the paper's run size).
 * Prints the machine, the commit and the median wall time of REPEATS runs; for a small
 * series also the direct O(T²) sum for comparison. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/utsname.h>
#include <time.h>

#include "dilato/analysis.h"

#include "dilato_githash.h" /* generated at build time: DILATO_GIT_HASH */

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  long N = argc > 1 ? atol(argv[1]) : 7500, T = argc > 2 ? atol(argv[2]) : 1000;
  int R = argc > 3 ? atoi(argv[3]) : 5;
  if (N < 1 || T < 2 || R < 1 || R > 100) {
    fprintf(stderr, "usage: bench_msd_speed [N FRAMES REPEATS]\n");
    return 2;
  }
  double *xs = malloc((size_t)N * (size_t)T * sizeof *xs), *h = malloc((size_t)N * sizeof *h);
  long ns = 250;
  double *msd = malloc((size_t)ns * (size_t)T * sizeof *msd);
  long *count = malloc((size_t)ns * sizeof *count);
  if (!xs || !h || !msd || !count) return 1;
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  for (long i = 0; i < N; i++) {
    h[i] = (double)(i % ns) + 0.5;
    double x = 0;
    for (long t = 0; t < T; t++) xs[i * T + t] = (x += gsl_ran_gaussian(r, 0.01));
  }
  struct utsname u;
  uname(&u);
  printf("# machine %s %s, commit %s\n", u.machine, u.release, DILATO_GIT_HASH);
  printf("# %-8s %-8s %-8s %-12s %-12s\n", "grains", "frames", "slices", "fft_median_s", "direct_s");
  double t[100];
  struct dl_error err;
  for (int k = 0; k < R; k++) {
    double t0 = now();
    if (dl_msd_slices(xs, h, N, T, 0.0, 1.0, ns, msd, count, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
    t[k] = now() - t0;
  }
  qsort(t, (size_t)R, sizeof *t, cmp);
  /* direct sum on 50 grains, scaled to N (it is far too slow for all of them) */
  long nd = N < 50 ? N : 50;
  double t0 = now();
  for (long i = 0; i < nd; i++) dl_msd_direct(xs + i * T, 1, T, msd);
  double td = (now() - t0) * (double)N / (double)nd;
  printf("  %-8ld %-8ld %-8ld %-12.3f %-12.1f (direct: extrapolated from %ld grains)\n", N, T, ns,
         t[R / 2], td, nd);
  gsl_rng_free(r);
  free(xs), free(h), free(msd), free(count);
  return 0;
}
