/* physics_util.h — helpers shared by the physics tests (tests/test_*.c of physics.cmake).
 *
 * pu_scene(): parse a scene from a string, then switch it to explicit grains filled in
 * code (sc.init, ids 0..n-1, arrays allocated here and owned by the scene: dl_scene_free
 * frees them) with deposition and relaxation off, so the run is in the cycle stage from
 * step 0. The text must name `grains.count = n` (the parser needs a count when there is
 * no grains.file) and, because rain-in is the parser's default, the "gravity" effect;
 * a test that wants no gravity writes `gravity = 0` (the body force is then −m·0 = 0). */
#ifndef DL_PHYSICS_UTIL_H
#define DL_PHYSICS_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/dilato.h"
#include "dilato/scene.h"
#include "dl_test.h"

/* Parse `text` into *sc and allocate sc->init for n grains (all zero, ids 0..n-1). */
static inline void pu_scene(const char *text, long n, struct dl_scene *sc) {
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_scene_parse(text, "physics.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "scene refused: %s\n--- scene:\n%s\n", err.msg, text);
    exit(99);
  }
  struct dl_grains_init *g = &sc->init;
  g->n = n;
  g->id = calloc((size_t)n, sizeof *g->id);
  g->x = calloc((size_t)n, sizeof *g->x);
  g->y = calloc((size_t)n, sizeof *g->y);
  g->r = calloc((size_t)n, sizeof *g->r);
  g->vx = calloc((size_t)n, sizeof *g->vx);
  g->vy = calloc((size_t)n, sizeof *g->vy);
  g->omega = calloc((size_t)n, sizeof *g->omega);
  if (!g->id || !g->x || !g->y || !g->r || !g->vx || !g->vy || !g->omega) {
    fprintf(stderr, "out of memory\n");
    exit(99);
  }
  for (long k = 0; k < n; k++) g->id[k] = k;
  sc->n_grains = n;
  sc->deposit = 0;
  sc->relax_steps = 0;
}

static inline void pu_grain(struct dl_scene *sc, long k, double x, double y, double r, double vx,
                     double vy, double w) {
  struct dl_grains_init *g = &sc->init;
  g->x[k] = x;
  g->y[k] = y;
  g->r[k] = r;
  g->vx[k] = vx;
  g->vy[k] = vy;
  g->omega[k] = w;
}

static inline struct dl_sim *pu_create(const struct dl_scene *sc) {
  struct dl_error err;
  memset(&err, 0, sizeof err);
  struct dl_sim *s = NULL;
  if (dl_sim_create(sc, &s, &err) != DL_OK) {
    fprintf(stderr, "dl_sim_create: %s\n", err.msg);
    exit(99);
  }
  return s;
}

static inline int pu_advance(struct dl_sim *s, long n) {
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_sim_advance(s, n, &err) != DL_OK) {
    fprintf(stderr, "dl_sim_advance: %s\n", err.msg);
    return -1;
  }
  return 0;
}

/* Mass of a disk of radius r in the default 2D density 4/π. */
static inline double pu_mass(double r) { return 4.0 / M_PI * M_PI * r * r; }

/* Containment: every grain inside the container up to `tol` (an overlap with a wall is
 * allowed, an escape is not): x−r ≥ −tol, x+r ≤ L+tol, y−r ≥ −tol. Returns the number
 * of grains outside; scratch arrays are allocated per call (tests only). */
static inline long pu_outside(const struct dl_sim *s, double tol) {
  long n = dl_sim_ngrains(s), bad = 0;
  double L = dl_sim_scene(s)->width;
  double *xy = malloc((size_t)(2 * n + 1) * sizeof *xy), *r = malloc((size_t)(n + 1) * sizeof *r);
  dl_sim_get_positions(s, xy);
  dl_sim_get_radii(s, r);
  for (long k = 0; k < n; k++) {
    double x = xy[2 * k], y = xy[2 * k + 1];
    if (!(x - r[k] >= -tol && x + r[k] <= L + tol && y - r[k] >= -tol)) {
      if (bad < 5)
        fprintf(stderr, "grain %ld outside the container: x=%.17g y=%.17g r=%.17g L=%g\n", k, x, y,
                r[k], L);
      bad++;
    }
  }
  free(xy);
  free(r);
  return bad;
}

/* Default containment tolerance: 2 % of a mean diameter (far above any wall overlap of
 * these tests, far below an escape). */
#define PU_WALL_TOL 0.02

#endif
