/* make_movie_series.c — the series of tests/movie.sh, written with the public series writer:
 * 142 grains of radius 0.5 on a triangular lattice of spacing 0.999 d (8 rows of 9, 7 rows
 * of 10: every grain touches its neighbours, a packing at rest) in a column 10 d wide;
 * frames at cycles 0 … 5, every grain moving by 1e-4 … 2e-4 d per frame, except grain HOT,
 * which moves 0.05 d in frame 3 (a hot spot by the rule of dilato-hotspots: > 5 × the mean).
 * OUT.h5 has a contact network (every grain with its right neighbour in its row, the
 * bottom row with the floor; the pair SLIDE, SLIDE + 1 sliding with the largest normal
 * force), PLAIN.h5 the same frames without it, EMPTY.h5 no frame.
 * Prints "L H HOT X Y SX SY" (width, the series' top bound, the hot grain and its position
 * in frame 3, the sliding contact's midpoint at frame 0) on stdout.
 * Usage: make_movie_series OUT.h5 PLAIN.h5 EMPTY.h5 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dilato/series.h"

#define ROWS 15
#define N (8 * 10 + 7 * 9) /* 8 rows of 10 (k even) and 7 of 9 */
#define FRAMES 6
#define HOT 77
#define SLIDE 30

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: make_movie_series OUT.h5 PLAIN.h5 EMPTY.h5\n");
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
  /* the contact network of a frame: every grain with its right-hand neighbour in its row
   * (fn growing with depth), the bottom row with the floor; the pair (SLIDE, SLIDE + 1)
   * sliding with the largest force */
  static struct dl_series_contact con[2 * N];
  long nc = 0;
  for (long i = 0; i < N; i++) {
    const int bottom = pos[i][1] < 1.0;
    if (bottom) {
      con[nc] = (struct dl_series_contact){.i = i, .j = DL_CONTACT_FLOOR, .fn = 20.0, .fy = 20.0,
                                           .cx = pos[i][0], .cy = 0.0};
      nc++;
    }
    if (i + 1 < N && fabs(pos[i + 1][1] - pos[i][1]) < 1e-9) {
      const double fn = i == SLIDE ? 30.0 : 20.0 - pos[i][1];
      con[nc] = (struct dl_series_contact){.i = i, .j = i + 1, .fn = fn, .fx = -fn, .ft = 0.0,
                                           .cx = 0.5 * (pos[i][0] + pos[i + 1][0]), .cy = pos[i][1],
                                           .sliding = i == SLIDE};
      nc++;
    }
  }
  struct dl_error err = {0};
  double hx = 0, hy = 0;
  for (int with = 1; with >= 0; with--) {
    const char *out = with ? argv[1] : argv[2];
    struct dl_series_writer *w = NULL;
    remove(out);
    if (dl_series_create(out, &p, radius, 0, &w, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
    double q[N][2];
    memcpy(q, pos, sizeof q);
    for (int f = 0; f < FRAMES; f++) {
      if (f > 0)
        for (long i = 0; i < N; i++) { /* small deterministic moves, in turn along x and y */
          const double d = 1e-4 * (1.0 + (double)((i * 37 + f * 11) % 100) / 100.0);
          q[i][(i + f) % 2] += (i + f) % 3 ? d : -d;
        }
      if (f == 3) q[HOT][0] += 0.05;
      if (f == 3) hx = q[HOT][0], hy = q[HOT][1];
      struct dl_series_obs o = {.cycle = f, .phase = 0.0, .phi = 0.8, .ke = 0, .coordination = 4, .height = 12.0,
                                .contacts = with ? con : NULL, .ncontacts = with ? nc : 0};
      if (dl_series_append(w, 100L * f, 100.0 * f * p.dt, &q[0][0], NULL, &o, &err) != DL_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
      }
    }
    if (dl_series_close(w, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
  }
  /* the top bound the series stores: max y + r (1 + |ΔT|) */
  double top = 0;
  for (long i = 0; i < N; i++) top = fmax(top, pos[i][1] + radius[i] * (1 + p.amplitude));
  printf("%g %.9g %d %.9g %.9g %.9g %.9g\n", p.width, top, HOT, hx, hy, 0.5 * (pos[SLIDE][0] + pos[SLIDE + 1][0]),
         pos[SLIDE][1]);
  struct dl_series_writer *w = NULL;
  remove(argv[3]);
  if (dl_series_create(argv[3], &p, radius, 0, &w, &err) != DL_OK || dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  return 0;
}
