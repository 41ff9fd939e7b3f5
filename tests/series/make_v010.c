/* make_v010.c — writes tests/series/v0.1.0.h5 with the series writer it is linked with.
 * Run once with the 0.1.0 writer (commit de0f8f8) to make the fixture; kept to document
 * what the file holds (tests/series/v010.h). usage: make_v010 OUT.h5 */
#include <stdio.h>
#include <string.h>

#include "dilato/series.h"
#include "v010.h"

int main(int argc, char **argv) {
  if (argc != 2) return 2;
  struct dl_series_params p;
  memset(&p, 0, sizeof p);
  p.n = V010_N;
  p.width = 4.0;
  p.dt = 0.001;
  p.steps_per_cycle = 1000;
  p.amplitude = 2.5e-3;
  p.kn = 1e5;
  p.kt = 3.3e4;
  p.mu = 0.3;
  p.eta = 100;
  p.gravity = 9.81;
  p.density = 1.2732395447351628;
  p.diameter = 1.0;
  p.wall_friction = 0.3;
  p.slice_height = 1.0;
  p.nslices = V010_NSLICES;
  p.scene_text = V010_SCENE;
  double r[V010_N], pos[2 * V010_N], vel[2 * V010_N], sxx[V010_NSLICES], syy[V010_NSLICES],
      sxy[V010_NSLICES];
  for (long i = 0; i < V010_N; i++) r[i] = v010_radius(i);
  struct dl_series_writer *w;
  struct dl_error err;
  if (dl_series_create(argv[1], &p, r, 1, &w, &err) != DL_OK) goto fail;
  for (long f = 0; f < V010_FRAMES; f++) {
    for (long i = 0; i < V010_N; i++) {
      pos[2 * i] = v010_x(f, i);
      pos[2 * i + 1] = v010_y(f, i);
      vel[2 * i] = vel[2 * i + 1] = v010_v(f, i);
    }
    for (long k = 0; k < V010_NSLICES; k++) {
      sxx[k] = 0.5 * v010_syy(f, k);
      syy[k] = v010_syy(f, k);
      sxy[k] = 0.0;
    }
    struct dl_series_obs o = {.cycle = f + 1, .phase = 0.0, .phi = v010_phi(f), .ke = 0.5,
                              .coordination = 3.0, .height = 3.5, .sxx = sxx, .syy = syy,
                              .sxy = sxy};
    if (dl_series_append(w, v010_step(f), 0.001 * (double)v010_step(f), pos, vel, &o, &err) !=
        DL_OK)
      goto fail;
  }
  if (dl_series_close(w, &err) != DL_OK) goto fail;
  return 0;
fail:
  fprintf(stderr, "make_v010: %s\n", err.msg);
  return 1;
}
