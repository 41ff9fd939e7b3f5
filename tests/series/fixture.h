/* fixture.h — known frames for the snapshot-series tests.
 *
 * fx_frame() fills one frame (positions, velocities, observables, stress profiles) from
 * the frame index and a variant number with values that are not round in binary (sines,
 * thirds), so a read-back compared with memcmp proves the bits survive. fx_write()
 * creates a series of N grains and nframes frames with them. */
#ifndef DL_TEST_SERIES_FIXTURE_H
#define DL_TEST_SERIES_FIXTURE_H
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "dilato/series.h"

#define FX_N 50
#define FX_NSLICES 8
#define FX_SCENE "# test scene\ngrains = { n = 50; };\ncontact = { kn = 1e5; };\n"

struct fx_frame {
  double pos[FX_N][2], vel[FX_N][2];
  double sxx[FX_NSLICES], syy[FX_NSLICES], sxy[FX_NSLICES];
  struct dl_series_obs obs;
  long step;
  double time;
};

static void fx_params(struct dl_series_params *p, long nslices) {
  memset(p, 0, sizeof *p);
  p->n = FX_N;
  p->width = 10.0 / 3.0;
  p->dt = 1.4444e-4;
  p->steps_per_cycle = 40000;
  p->amplitude = 1e-3 / 3.0;
  p->kn = 1e5;
  p->kt = 3.3e4;
  p->mu = 0.3;
  p->eta = 100;
  p->gravity = 9.81;
  p->density = 4.0 / M_PI;
  p->diameter = 1.0;
  p->wall_friction = 0.25;
  p->slice_height = 1.5;
  p->nslices = nslices;
  p->scene_text = FX_SCENE;
}

static void fx_radii(double *r) {
  for (int i = 0; i < FX_N; i++) r[i] = 0.4 + 0.2 * (0.5 + 0.5 * sin(1.7 * i));
}

/* Frame f of variant v (v = 0: the first run, v = 1: the resumed run). step is
 * 1000 (f + 1) for v = 0 and 1000 (f + 1) + 500 for v = 1. */
static void fx_frame(struct fx_frame *x, long f, int v, int with_stress) {
  for (int i = 0; i < FX_N; i++) {
    x->pos[i][0] = 0.5 + (i % 3) + sin(0.1 * i + 0.01 * f + v) / 3.0;
    x->pos[i][1] = 0.5 + i / 3 + cos(0.2 * i - 0.03 * f + v) / 7.0;
    x->vel[i][0] = sin(i * 1.3 + f + 10.0 * v) * 1e-3;
    x->vel[i][1] = cos(i * 0.7 - f + 10.0 * v) / 3e3;
  }
  for (int k = 0; k < FX_NSLICES; k++) {
    x->sxx[k] = (k + 1) / 3.0 + f + 0.1 * v;
    x->syy[k] = (k + 1) / 7.0 - f + 0.1 * v;
    x->sxy[k] = sin(k + f + v);
  }
  memset(&x->obs, 0, sizeof x->obs);
  x->obs.cycle = f + 100 * v;
  x->obs.phase = fmod(f / 3.0, 1.0);
  x->obs.phi = 0.8 + f / 3e3 + v / 7e3;
  x->obs.ke = 1e-3 / (f + 1.0) + v;
  x->obs.coordination = 3.9 + f / 30.0 - v;
  x->obs.height = 17.0 + f / 11.0 + v;
  if (with_stress) {
    x->obs.sxx = x->sxx;
    x->obs.syy = x->syy;
    x->obs.sxy = x->sxy;
  }
  x->step = 1000 * (f + 1) + 500 * v;
  x->time = x->step * 1.4444e-4;
}

/* Remove a series and its sidecar left over from an earlier run of the test. */
static void fx_remove(const char *h5) {
  char x[512];
  snprintf(x, sizeof x, "%.*s.xdmf", (int)(strlen(h5) - 3), h5);
  unlink(h5);
  unlink(x);
}

static enum dl_status fx_write(const char *path, long nframes, int with_vel, int with_stress,
                               struct dl_error *err) {
  struct dl_series_params p;
  double r[FX_N];
  struct dl_series_writer *w;
  struct fx_frame x;
  fx_params(&p, with_stress ? FX_NSLICES : 0);
  fx_radii(r);
  enum dl_status st = dl_series_create(path, &p, r, with_vel, &w, err);
  if (st != DL_OK) return st;
  for (long f = 0; f < nframes && st == DL_OK; f++) {
    fx_frame(&x, f, 0, with_stress);
    st = dl_series_append(w, x.step, x.time, &x.pos[0][0], with_vel ? &x.vel[0][0] : NULL, &x.obs,
                          err);
  }
  struct dl_error e2;
  enum dl_status st2 = dl_series_close(w, &e2);
  if (st == DL_OK && st2 != DL_OK) {
    if (err) *err = e2;
    st = st2;
  }
  return st;
}

#endif
