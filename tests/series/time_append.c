/* time_append.c — how long one dl_series_append of N grains takes (not a test: it
 * asserts nothing about time; run it by hand, e.g. `time_append 7500 200`).
 *
 * Writes a series of N grains (positions + velocities, 100 stress slices) with F
 * frames of jittered lattice positions, and prints the median and mean wall time of one
 * append, the flush + close time and the file size per frame. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dilato/series.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  long n = argc > 1 ? atol(argv[1]) : 7500, nf = argc > 2 ? atol(argv[2]) : 100;
  const char *path = "time_append.h5";
  unlink(path);
  unlink("time_append.xdmf");
  struct dl_series_params p;
  memset(&p, 0, sizeof p);
  p.n = n;
  p.width = 75;
  p.dt = 1e-4;
  p.steps_per_cycle = 10000;
  p.slice_height = 1;
  p.nslices = 100;
  p.scene_text = "";
  double *r = malloc(sizeof *r * n), *pos = malloc(sizeof *pos * 2 * n), *vel = malloc(sizeof *vel * 2 * n);
  double *dt = malloc(sizeof *dt * nf), s[100];
  for (long i = 0; i < n; i++) r[i] = 0.4 + 0.2 * (double)rand() / RAND_MAX;
  for (int k = 0; k < 100; k++) s[k] = k;
  struct dl_series_obs obs = {.sxx = s, .syy = s, .sxy = s};
  struct dl_series_writer *w;
  struct dl_error err;
  if (dl_series_create(path, &p, r, 1, &w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  for (long f = 0; f < nf; f++) {
    for (long i = 0; i < n; i++) {
      pos[2 * i] = (i % 75) + 0.5 + 1e-3 * (double)rand() / RAND_MAX;
      pos[2 * i + 1] = (i / 75) * 0.87 + 0.5 + 1e-3 * (double)rand() / RAND_MAX;
      vel[2 * i] = 1e-4 * (double)rand() / RAND_MAX;
      vel[2 * i + 1] = 1e-4 * (double)rand() / RAND_MAX;
    }
    double t0 = now();
    if (dl_series_append(w, (f + 1) * 10000, (f + 1) * 1.0, pos, vel, &obs, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
    dt[f] = now() - t0;
  }
  double t0 = now();
  if (dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  double tclose = now() - t0, sum = 0;
  for (long f = 0; f < nf; f++) sum += dt[f];
  qsort(dt, nf, sizeof *dt, cmp);
  struct stat sb;
  stat(path, &sb);
  printf("N = %ld, frames = %ld (positions + velocities + 100-slice stress)\n", n, nf);
  printf("append: median %.3f ms, mean %.3f ms, max %.3f ms; close %.3f ms\n", 1e3 * dt[nf / 2],
         1e3 * sum / nf, 1e3 * dt[nf - 1], 1e3 * tclose);
  printf("file: %.1f KiB per frame (raw positions+velocities %.1f KiB)\n",
         sb.st_size / 1024.0 / nf, 32.0 * n / 1024.0);
  free(r);
  free(pos);
  free(vel);
  free(dt);
  return 0;
}
