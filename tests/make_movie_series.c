/* make_movie_series.c — the series of tests/movie.sh, written with the public series writer:
 * 142 grains of radius 0.5 on a triangular lattice of spacing 0.999 d (8 rows of 9, 7 rows
 * of 10: every grain touches its neighbours, a packing at rest) in a column 10 d wide;
 * frames at cycles 0 … 5, every grain moving by 1e-4 … 2e-4 d per frame, except grain HOT,
 * which moves 0.05 d in frame 3 (a hot spot by the rule of dilato-hotspots: > 5 × the mean).
 * Prints "L H HOT X Y" (width, the series' top bound, the hot grain and its position in
 * frame 3) on stdout.
 * Usage: make_movie_series OUT.h5 [EMPTY.h5]   (EMPTY.h5: a series with no frame) */
#include <math.h>
#include <stdio.h>

#include "dilato/series.h"

#define ROWS 15
#define N (8 * 9 + 7 * 10)
#define FRAMES 6
#define HOT 77

int main(int argc, char **argv) {
  if (argc != 2 && argc != 3) {
    fprintf(stderr, "usage: make_movie_series OUT.h5 [EMPTY.h5]\n");
    return 2;
  }
  struct dl_series_params p = {.n = N, .width = 10, .dt = 1e-4, .steps_per_cycle = 100, .amplitude = 1e-3,
                               .kn = 1e5, .kt = 3.3e4, .mu = 0.3, .eta = 100, .gravity = 9.81,
                               .density = 1.2732395447351628, .diameter = 1, .wall_friction = 0.3,
                               .slice_height = 1, .nslices = 0, .scene_text = "# the series of tests/movie.sh\n"};
  double radius[N], pos[N][2];
  long n = 0;
  const double a = 0.999;
  for (int k = 0; k < ROWS; k++) {
    const int per = k % 2 ? 9 : 10;
    for (int i = 0; i < per; i++, n++) {
      radius[n] = 0.5;
      pos[n][0] = 0.5 + a * i + (k % 2 ? 0.5 * a : 0.0);
      pos[n][1] = 0.5 + k * a * sqrt(0.75);
    }
  }
  struct dl_error err = {0};
  struct dl_series_writer *w = NULL;
  remove(argv[1]);
  if (dl_series_create(argv[1], &p, radius, 0, &w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  double hx = 0, hy = 0;
  for (int f = 0; f < FRAMES; f++) {
    if (f > 0)
      for (long i = 0; i < N; i++) { /* small deterministic moves, in turn along x and y */
        const double d = 1e-4 * (1.0 + (double)((i * 37 + f * 11) % 100) / 100.0);
        pos[i][(i + f) % 2] += (i + f) % 3 ? d : -d;
      }
    if (f == 3) pos[HOT][0] += 0.05;
    if (f == 3) hx = pos[HOT][0], hy = pos[HOT][1];
    struct dl_series_obs o = {.cycle = f, .phase = 0.0, .phi = 0.8, .ke = 0, .coordination = 4, .height = 12.0};
    if (dl_series_append(w, 100L * f, 100.0 * f * p.dt, &pos[0][0], NULL, &o, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
  }
  if (dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  /* the top bound the series stores: max y + r (1 + |ΔT|) */
  double top = 0;
  for (long i = 0; i < N; i++) top = fmax(top, pos[i][1] + radius[i] * (1 + p.amplitude));
  printf("%g %.9g %d %.9g %.9g\n", p.width, top, HOT, hx, hy);
  if (argc == 3) {
    remove(argv[2]);
    if (dl_series_create(argv[2], &p, radius, 0, &w, &err) != DL_OK || dl_series_close(w, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
  }
  return 0;
}
