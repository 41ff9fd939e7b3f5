/* make_slices_series.c — the series of targeted_slices.sh, written with the public series
 * writer: 40 grains on a vertical line at heights 0.5 … 39.5 d; frames at (cycle 0, phase
 * 0), (1, 0), (1, 0.5) and (2, 0); those above 20 d are lowered by 9 d in the phase-0.5
 * frame (not a cycle's frame) and by 0.5 d at cycle 2.
 * Usage: make_slices_series OUT.h5 */
#include <stdio.h>

#include "dilato/series.h"

#define N 40

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: make_slices_series OUT.h5\n");
    return 2;
  }
  struct dl_series_params p = {.n = N, .width = 2, .dt = 1e-4, .steps_per_cycle = 200, .amplitude = 1e-3,
                               .kn = 1e5, .kt = 3.3e4, .mu = 0.3, .eta = 100, .gravity = 9.81,
                               .density = 1.2732395447351628, .diameter = 1, .wall_friction = 0.3,
                               .slice_height = 1, .nslices = 0,
                               .scene_text = "# the series of targeted_slices.sh\n"};
  double radius[N], pos[N][2];
  for (int i = 0; i < N; i++) radius[i] = 0.5;
  struct dl_error err = {0};
  struct dl_series_writer *w = NULL;
  remove(argv[1]);
  if (dl_series_create(argv[1], &p, radius, 0, &w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  static const struct { long cycle; double phase, dy, height, phi; } fr[4] = {
      {0, 0.0, 0.0, 40.0, 0.8}, {1, 0.0, 0.0, 40.0, 0.8}, {1, 0.5, -9.0, 31.0, 0.9}, {2, 0.0, -0.5, 39.5, 0.81}};
  for (int f = 0; f < 4; f++) {
    for (int i = 0; i < N; i++) {
      pos[i][0] = 1.0;
      pos[i][1] = i + 0.5 + (i + 0.5 > 20 ? fr[f].dy : 0.0);
    }
    struct dl_series_obs o = {.cycle = fr[f].cycle, .phase = fr[f].phase, .phi = fr[f].phi, .ke = 0,
                              .coordination = 2, .height = fr[f].height};
    if (dl_series_append(w, 100L * f, 100.0 * f * p.dt, &pos[0][0], NULL, &o, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 1;
    }
  }
  if (dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  return 0;
}
