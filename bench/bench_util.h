/* bench_util.h — timing and statistics shared by the benchmarks (header-only). */
#ifndef DILATO_BENCH_UTIL_H
#define DILATO_BENCH_UTIL_H
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dilato/scene.h"

/* Wall-clock seconds (monotonic). */
static inline double bench_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds of the whole process (all threads). */
static inline double bench_cpu_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static inline int bench_cmpd(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median of v[0..n-1] (sorts v). */
static inline double bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmpd);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
/* A cached packing (bench/make_packing's CSV: id,x,y,r,…, one header line): the grains'
 * positions and rest radii, grown as the file is read. */
struct pack {
  long n;
  double *x, *y, *r;
};

static inline int read_pack(const char *path, struct pack *p) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char line[1024];
  long cap = 1024;
  p->n = 0;
  p->x = malloc(cap * sizeof(double));
  p->y = malloc(cap * sizeof(double));
  p->r = malloc(cap * sizeof(double));
  if (!fgets(line, sizeof line, f)) return -1;
  while (fgets(line, sizeof line, f)) {
    long id;
    double x, y, r;
    if (sscanf(line, "%ld,%lf,%lf,%lf", &id, &x, &y, &r) != 4) continue;
    if (p->n == cap) {
      cap *= 2;
      p->x = realloc(p->x, cap * sizeof(double));
      p->y = realloc(p->y, cap * sizeof(double));
      p->r = realloc(p->r, cap * sizeof(double));
    }
    p->x[p->n] = x;
    p->y[p->n] = y;
    p->r[p->n] = r;
    p->n++;
  }
  fclose(f);
  return 0;
}

/* The scene's grains: the lowest n of the packing p (by height), at rest, in that order as
 * ids 0..n-1; n is capped at the packing's size. The benchmarks start from these without a
 * deposition or a relaxation. */
static inline void bench_lowest_grains(const struct pack *p, long n, struct dl_scene *sc) {
  if (n > p->n) n = p->n;
  double *key = malloc((size_t)p->n * 2 * sizeof *key);
  for (long k = 0; k < p->n; k++) {
    key[2 * k] = p->y[k];
    key[2 * k + 1] = (double)k;
  }
  qsort(key, (size_t)p->n, 2 * sizeof *key, bench_cmpd);
  struct dl_grains_init *g = &sc->init;
  g->n = n;
  g->id = malloc((size_t)n * sizeof *g->id);
  g->x = malloc((size_t)n * sizeof(double));
  g->y = malloc((size_t)n * sizeof(double));
  g->r = malloc((size_t)n * sizeof(double));
  g->vx = calloc((size_t)n, sizeof(double));
  g->vy = calloc((size_t)n, sizeof(double));
  g->omega = calloc((size_t)n, sizeof(double));
  for (long q = 0; q < n; q++) {
    const long s = (long)key[2 * q + 1];
    g->id[q] = q;
    g->x[q] = p->x[s];
    g->y[q] = p->y[s];
    g->r[q] = p->r[s];
  }
  free(key);
  sc->n_grains = n;
  sc->deposit = 0;
  sc->relax_steps = 0;
}

#endif
