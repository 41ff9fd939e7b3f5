/* sim.c — the simulation object: creation, the protocol, the time step, state access.
 *
 * One step is velocity Verlet in kick–drift–kick form (DESIGN.md §1):
 *   v ← v + (dt/2) F/m,  ω ← ω + (dt/2) τ/I,  x ← x + dt v          (first half)
 *   step ← step + 1; radii ← r0 · s(step); neighbour list rebuilt if stale
 *   F, τ ← forces at the new positions with the half-step velocities
 *   v ← v + (dt/2) F/m,  ω ← ω + (dt/2) τ/I                          (second half)
 * so the state between steps (x, v, ω, F, τ) is everything the next step reads.
 * The protocol (deposition → relaxation → cycles) is a small state machine advanced
 * between steps; its decisions depend only on saved state, so a resumed run takes the
 * same decisions at the same steps. Time is always step · dt. */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <omp.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dilation.h"
#include "force.h"
#include "isa.h"
#include "sim.h"

#include "dilato_githash.h" /* generated at build time: DILATO_GIT_HASH */

const char *dl_version(void) { return DILATO_VERSION; }
const char *dl_git_hash(void) { return DILATO_GIT_HASH; }

/* Deposition checks run every this many steps (a fixed schedule: deterministic). */
#define DL_DEPOSIT_CHECK 200
/* A run stops as unstable when an overlap exceeds this fraction of the mean diameter. */
#define DL_OVERLAP_LIMIT 0.25

/* ---------------------------------------------------------------- scene copy ---- */
static char *dl__strdup(const char *s) {
  if (!s) return NULL;
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static void *dl__dup(const void *p, size_t n) {
  if (!p || n == 0) return NULL;
  void *d = malloc(n);
  if (d) memcpy(d, p, n);
  return d;
}

int dl__scene_copy(struct dl_scene *dst, const struct dl_scene *src) {
  *dst = *src;
  dst->path = dl__strdup(src->path);
  dst->text = dl__strdup(src->text);
  dst->grains_file = dl__strdup(src->grains_file);
  dst->grains_from = dl__strdup(src->grains_from);
  const struct dl_grains_init *a = &src->init;
  struct dl_grains_init *b = &dst->init;
  size_t nd = (size_t)a->n * sizeof(double);
  b->id = dl__dup(a->id, (size_t)a->n * sizeof(int64_t));
  b->x = dl__dup(a->x, nd);
  b->y = dl__dup(a->y, nd);
  b->r = dl__dup(a->r, nd);
  b->vx = dl__dup(a->vx, nd);
  b->vy = dl__dup(a->vy, nd);
  b->omega = dl__dup(a->omega, nd);
  if ((src->path && !dst->path) || (src->text && !dst->text) ||
      (src->grains_file && !dst->grains_file) || (src->grains_from && !dst->grains_from) ||
      (a->n > 0 && !(b->id && b->x && b->y && b->r && b->vx && b->vy && b->omega)))
    return -1;
  return 0;
}

/* ---------------------------------------------------------------- allocation ---- */
static int dl__draw_radii(struct dl_sim *s);
static void dl__body_init(struct dl_sim *s, long k0, long k1, int dr);
static void dl__f4_store(struct dl_sim *s);
static int dl__drag_on(const struct dl_sim *s);

enum dl_status dl__sim_reserve(struct dl_sim *s, long cap, long pair_cap) {
  if (cap > s->cap) {
    double **d[] = {&s->x, &s->y, &s->vx, &s->vy, &s->w, &s->fx, &s->fy, &s->tq, &s->r0,
                    &s->m, &s->r, &s->inv_m, &s->inv_I, &s->xref, &s->yref};
    for (size_t a = 0; a < sizeof d / sizeof d[0]; a++) {
      double *q = realloc(*d[a], (size_t)cap * sizeof(double));
      if (!q) return DL_ERR_NOMEM;
      memset(q + s->cap, 0, (size_t)(cap - s->cap) * sizeof(double));
      *d[a] = q;
    }
    dl_v4 *f4 = aligned_alloc(32, (size_t)cap * sizeof *f4);
    if (!f4) return DL_ERR_NOMEM;
    free(s->f4);
    s->f4 = f4;
    int64_t *q = realloc(s->id, (size_t)cap * sizeof *q);
    if (!q) return DL_ERR_NOMEM;
    s->id = q;
    double *z = realloc(s->zw, (size_t)(3 * cap) * sizeof *z);
    if (!z) return DL_ERR_NOMEM;
    memset(z + 3 * s->cap, 0, (size_t)(3 * (cap - s->cap)) * sizeof *z);
    s->zw = z;
    s->cap = cap;
  }
  if (pair_cap > s->pair_cap) {
    int32_t *a = realloc(s->pi, (size_t)pair_cap * sizeof *a);
    if (!a) return DL_ERR_NOMEM;
    s->pi = a;
    a = realloc(s->pj, (size_t)pair_cap * sizeof *a);
    if (!a) return DL_ERR_NOMEM;
    s->pj = a;
    if (s->scene.effects & DL_EFFECT_FRICTION) {
      double *z = realloc(s->zeta, (size_t)pair_cap * sizeof *z);
      if (!z) return DL_ERR_NOMEM;
      s->zeta = z;
    }
    s->pair_cap = pair_cap;
  }
  return DL_OK;
}

enum dl_status dl__sim_alloc(const struct dl_scene *sc, struct dl_sim **out,
                             struct dl_error *err) {
  *out = NULL;
  struct dl_sim *s = calloc(1, sizeof *s);
  if (!s) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  if (dl__scene_copy(&s->scene, sc)) {
    dl_sim_free(s);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  }
  s->n_total = sc->init.n > 0 ? sc->init.n : sc->n_grains;
  s->nthreads = 1;
  s->s = s->s_build = 1.0;
  s->rng = gsl_rng_alloc(gsl_rng_mt19937);
  s->slot = malloc((size_t)(s->n_total > 0 ? s->n_total : 1) * sizeof *s->slot);
  if (!s->rng || !s->slot || dl__sim_reserve(s, s->n_total > 0 ? s->n_total : 1, 0) != DL_OK) {
    dl_sim_free(s);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory for %ld grains", s->n_total);
  }
  gsl_rng_set(s->rng, (unsigned long)sc->seed + 1ul);
  for (long k = 0; k < s->n_total; k++) s->slot[k] = -1;
  if (dl__draw_radii(s)) {
    dl_sim_free(s);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory for %ld grains", s->n_total);
  }
  *out = s;
  return DL_OK;
}

void dl_sim_free(struct dl_sim *s) {
  if (!s) return;
  void *p[] = {s->id, s->x, s->y, s->vx, s->vy, s->w, s->fx, s->fy, s->tq, s->r0, s->m,
               s->r, s->inv_m, s->inv_I, s->zw, s->xref, s->yref, s->slot, s->pi, s->pj,
               s->zeta, s->pstart, s->cross, s->cfx, s->cfy, s->ctq, s->cell_start,
               s->gcell, s->order, s->newslot, s->dtmp, s->bk_start, s->bk_b, s->bk_z, s->pending_r0,
               s->acc_sxx, s->acc_syy, s->acc_sxy, s->cslot, s->preff0, s->pireff0,
               s->c_fx, s->c_fy, s->c_ti, s->c_tj, s->wl, s->f4, s->xdst, s->xdst_j, s->fac};
  for (size_t a = 0; a < sizeof p / sizeof p[0]; a++) free(p[a]);
  if (s->rng) gsl_rng_free(s->rng);
  dl_scene_free(&s->scene);
  free(s);
}

/* ---------------------------------------------------------------- derived state -- */
/* The dilation factor of a step: a function of the step number and the stage alone. */
static void dl__factor_at(const struct dl_sim *s, int64_t step, struct dl__fac *f) {
  const struct dl_scene *sc = &s->scene;
  if ((sc->effects & DL_EFFECT_DILATION) && s->stage == DL_STAGE_CYCLE) {
    int64_t k = (step - s->cycle_step0) % sc->steps_per_cycle;
    dl_dilation_factor(k, sc->steps_per_cycle, sc->amplitude, sc->dt, &f->s, &f->sdot);
  } else {
    f->s = 1.0;
    f->sdot = 0.0;
  }
  f->inv_s = 1.0 / f->s;
}

static void dl__update_factor(struct dl_sim *s) {
  struct dl__fac f;
  dl__factor_at(s, s->step, &f);
  s->s = f.s;
  s->inv_s = f.inv_s;
  s->sdot = f.sdot;
}

enum dl_status dl__sim_derive(struct dl_sim *s, struct dl_error *err) {
  const struct dl_scene *sc = &s->scene;
  const double R = 0.5 * sc->diameter;
  s->kn2R = 2.0 * sc->kn / R;
  s->etaR2 = sc->eta * R / 2.0;
  s->kt = sc->kt;
  s->mu = sc->mu;
  s->muw = sc->wall_friction;
  s->dt = sc->dt;
  s->hdt = 0.5 * sc->dt;
  s->g = sc->gravity;
  s->drag = sc->drag;
  s->spin_drag = sc->spin_drag;
  s->gneg = (sc->effects & DL_EFFECT_GRAVITY) ? -sc->gravity : 0.0;
  dl__update_factor(s);
  s->rmax0 = 0.0;
  for (long k = 0; k < s->n_total; k++) s->slot[k] = -1;
  for (long k = 0; k < s->n; k++) {
    s->inv_m[k] = 1.0 / s->m[k];
    s->inv_I[k] = 1.0 / (0.5 * s->m[k] * s->r0[k] * s->r0[k]);
    s->r[k] = s->r0[k] * s->s;
    if (s->r0[k] > s->rmax0) s->rmax0 = s->r0[k];
    if (s->id[k] < 0 || s->id[k] >= s->n_total || s->slot[s->id[k]] != -1)
      return dl_error_set(err, DL_ERR_CORRUPT, "grain id %lld at slot %ld is out of range or repeated",
                          (long long)s->id[k], k);
    s->slot[s->id[k]] = k;
  }
  /* the largest rest radius of grains still to be inserted counts too */
  double rmax_all = s->rmax0;
  if (sc->init.n > 0) {
    for (long k = 0; k < sc->init.n; k++)
      if (sc->init.r[k] > rmax_all) rmax_all = sc->init.r[k];
  } else if (s->pending_r0) { /* NULL for a branch: every grain is present */
    for (long k = 0; k < s->n_total; k++)
      if (s->pending_r0[k] > rmax_all) rmax_all = s->pending_r0[k];
  }
  double amp = (sc->effects & DL_EFFECT_DILATION) ? sc->amplitude : 0.0;
  s->cell = 2.0 * rmax_all * (1.0 + amp) + sc->skin;
  s->isa = dl__isa_detect();
  dl__force_select(dl__force_flags(s), s->isa, &s->grain_force, &s->pair_force);
  return dl__neighbor_index(s, err);
}

/* ---------------------------------------------------------------- creation ------ */
static void dl__place(struct dl_sim *s, long id, double x, double y, double r0, double vx,
                      double vy, double w) {
  long k = s->n++;
  s->id[k] = id;
  s->x[k] = x;
  s->y[k] = y;
  s->vx[k] = vx;
  s->vy[k] = vy;
  s->w[k] = w;
  s->r0[k] = r0;
  s->m[k] = s->scene.density * M_PI * r0 * r0;
  s->fx[k] = 0.0;
  s->fy[k] = (s->scene.effects & DL_EFFECT_GRAVITY) ? -s->m[k] * s->scene.gravity : 0.0;
  s->tq[k] = 0.0;
  s->zw[3 * k] = s->zw[3 * k + 1] = s->zw[3 * k + 2] = 0.0;
}

/* Rest radius of the rained-in grain `id` (drawn at set-up, see dl__draw_radii). */
static double dl__pending_radius(const struct dl_sim *s, long id) { return s->pending_r0[id]; }

/* The rest radii of rained-in grains are the first n draws, in id order, of their own
 * generator (mt19937 seeded with grains.seed): a pure function of the scene, so they
 * need no storage in checkpoints. Insertion positions come from the main generator
 * (seed + 1), whose state is saved. */
static int dl__draw_radii(struct dl_sim *s) {
  const struct dl_scene *sc = &s->scene;
  if (sc->init.n > 0 || s->n_total <= 0 || sc->grains_from) return 0; /* no rain-in */
  s->pending_r0 = malloc((size_t)s->n_total * sizeof *s->pending_r0);
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  if (!s->pending_r0 || !g) {
    if (g) gsl_rng_free(g);
    return -1;
  }
  gsl_rng_set(g, (unsigned long)sc->seed);
  for (long k = 0; k < s->n_total; k++)
    s->pending_r0[k] = 0.5 * sc->diameter * (1.0 + sc->polydispersity * (2.0 * gsl_rng_uniform(g) - 1.0));
  gsl_rng_free(g);
  return 0;
}

/* Forces and torques of the initial state, so that the first half kick uses them: the
 * regular force pass with k_t = 0 (every spring starts at ζ = 0, so F_t = 0), after
 * which the springs it touched are reset to zero. */
static void dl__initial_forces(struct dl_sim *s) {
  const double kt = s->kt;
  s->kt = 0.0;
  const struct dl__fac fc = {s->s, s->inv_s, s->sdot};
  dl__body_init(s, 0, s->n, dl__drag_on(s));
  for (int b = 0; b < DL_NBLOCK; b++) {
    s->grain_force(s, b, &fc);
    s->pair_force(s, b, &fc);
  }
  dl__force_cross(s);
  dl__f4_store(s);
  s->kt = kt;
  if (s->zeta)
    for (long p = 0; p < s->npair; p++) s->zeta[p] = 0.0;
  for (long k = 0; k < 3 * s->n; k++) s->zw[k] = 0.0;
}

enum dl_status dl_sim_create(const struct dl_scene *sc, struct dl_sim **out,
                             struct dl_error *err) {
  if (!sc || !out) return dl_error_set(err, DL_ERR_ARG, "dl_sim_create: NULL argument");
  if (sc->grains_from) return dl__branch_create(sc, out, err);
  struct dl_sim *s;
  enum dl_status st = dl__sim_alloc(sc, &s, err);
  if (st != DL_OK) return st;
  if (sc->init.n > 0) {
    const struct dl_grains_init *g = &sc->init;
    /* insert in id order so that slot = id before the first sort */
    long *byid = malloc((size_t)(g->n > 0 ? g->n : 1) * sizeof *byid);
    if (!byid) {
      dl_sim_free(s);
      return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    }
    for (long k = 0; k < g->n; k++) byid[g->id[k]] = k;
    for (long q = 0; q < g->n; q++) {
      long k = byid[q];
      dl__place(s, q, g->x[k], g->y[k], g->r[k], g->vx[k], g->vy[k], g->omega[k]);
    }
    free(byid);
    s->inserted = g->n;
  }
  if (sc->deposit) {
    s->stage = DL_STAGE_DEPOSIT;
  } else if (sc->relax_steps > 0) {
    s->stage = DL_STAGE_RELAX;
  } else {
    s->stage = DL_STAGE_CYCLE;
  }
  s->stage_step = 0;
  s->cycle_step0 = 0;
  st = dl__sim_derive(s, err);
  if (st == DL_OK) st = dl__neighbor_build(s, err);
  if (st == DL_OK) dl__initial_forces(s);
  if (st != DL_OK) {
    dl_sim_free(s);
    return st;
  }
  *out = s;
  return DL_OK;
}

void dl_sim_set_threads(struct dl_sim *s, int nthreads) {
  s->nthreads = nthreads < 1 ? 1 : nthreads;
}

void dl_sim_set_balance(struct dl_sim *s, enum dl_balance mode) {
  s->bal_mode = mode;
  s->bal_nt = 0; /* start again from an even split */
}

void dl_sim_set_min_grains_per_thread(struct dl_sim *s, long grains) {
  s->min_per_thread = grains > 0 ? grains : 0;
}

/* ---------------------------------------------------------------- deposition ---- */
static double dl__max_speed2(const struct dl_sim *s) {
  double m = 0.0;
  for (long k = 0; k < s->n; k++) {
    double v2 = s->vx[k] * s->vx[k] + s->vy[k] * s->vy[k];
    if (v2 > m) m = v2;
  }
  return m;
}

static double dl__ke(const struct dl_sim *s) {
  double e = 0.0;
  for (long k = 0; k < s->n; k++) {
    double I = 0.5 * s->m[k] * s->r0[k] * s->r0[k];
    e += 0.5 * s->m[k] * (s->vx[k] * s->vx[k] + s->vy[k] * s->vy[k]) + 0.5 * I * s->w[k] * s->w[k];
  }
  return e;
}

static double dl__fall_speed(const struct dl_sim *s) {
  const struct dl_scene *sc = &s->scene;
  double g = sc->gravity > 0 ? sc->gravity : 1.0;
  double vt = ((sc->effects & DL_EFFECT_DRAG) && sc->drag > 0) ? g / sc->drag : sqrt(g * sc->diameter);
  double vmax = sqrt(2.0 * g * sc->diameter);
  return vt < vmax ? vt : vmax;
}

/* Insert the next batch on a loose lattice just above the current free surface. */
static enum dl_status dl__insert_batch(struct dl_sim *s, struct dl_error *err) {
  const struct dl_scene *sc = &s->scene;
  const double L = sc->width, dmax = sc->diameter * (1.0 + sc->polydispersity);
  double top = 0.0;
  for (long k = 0; k < s->n; k++)
    if (s->y[k] + s->r[k] > top) top = s->y[k] + s->r[k];
  long ncol = (long)floor(L / (1.25 * dmax));
  if (ncol < 1) ncol = 1;
  const double sx = L / (double)ncol;
  long count = sc->batch;
  if (count > s->n_total - s->inserted) count = s->n_total - s->inserted;
  const double v0 = dl__fall_speed(s);
  for (long q = 0; q < count; q++) {
    long id = s->inserted + q;
    double r0 = dl__pending_radius(s, id);
    long row = q / ncol, col = q % ncol;
    double slack = 0.5 * (sx - 2.0 * r0);
    double x = (col + 0.5) * sx + slack * (2.0 * gsl_rng_uniform(s->rng) - 1.0) * 0.8;
    double y = top + dmax + row * 1.25 * dmax + 0.1 * dmax * gsl_rng_uniform(s->rng);
    dl__place(s, id, x, y, r0, 0.0, -v0, 0.0);
    s->r[s->n - 1] = r0 * s->s;
    s->inv_m[s->n - 1] = 1.0 / s->m[s->n - 1];
    s->inv_I[s->n - 1] = 1.0 / (0.5 * s->m[s->n - 1] * r0 * r0);
    s->slot[id] = s->n - 1;
    if (r0 > s->rmax0) s->rmax0 = r0;
  }
  s->inserted += count;
  s->batch_step = s->step;
  return dl__neighbor_build(s, err);
}

/* Protocol decisions between steps; only at fixed step numbers, from saved state. */
static enum dl_status dl__protocol(struct dl_sim *s, struct dl_error *err) {
  const struct dl_scene *sc = &s->scene;
  if (s->stage == DL_STAGE_DEPOSIT) {
    int64_t since = s->step - s->stage_step;
    if (since % DL_DEPOSIT_CHECK != 0) return DL_OK;
    if (s->inserted < s->n_total) {
      double v0 = dl__fall_speed(s);
      if (s->n == 0 || dl__max_speed2(s) < 0.04 * v0 * v0) return dl__insert_batch(s, err);
    } else {
      double mgd = sc->density * M_PI * 0.25 * sc->diameter * sc->diameter *
                   (sc->gravity > 0 ? sc->gravity : 1.0) * sc->diameter;
      if (dl__ke(s) < sc->settle_ke * mgd * (double)(s->n > 0 ? s->n : 1)) {
        s->stage = sc->relax_steps > 0 ? DL_STAGE_RELAX : DL_STAGE_CYCLE;
        s->stage_step = s->step;
        s->cycle_step0 = s->step;
        return DL_OK;
      }
    }
    if (since > sc->max_steps)
      return dl_error_set(err, DL_ERR_UNSTABLE,
                          "deposition did not settle within deposition.max_steps = %ld steps "
                          "(step %lld, %ld of %ld grains inserted)",
                          sc->max_steps, (long long)s->step, s->inserted, s->n_total);
  } else if (s->stage == DL_STAGE_RELAX) {
    if (s->step - s->stage_step >= sc->relax_steps) {
      s->stage = DL_STAGE_CYCLE;
      s->stage_step = s->step;
      s->cycle_step0 = s->step;
    }
  }
  return DL_OK;
}

/* ---------------------------------------------------------------- the step ------ */
static enum dl_status dl__unstable(struct dl_sim *s, struct dl_error *err) {
  const double L = s->scene.width;
  for (long k = 0; k < s->n; k++) {
    double v[] = {s->x[k], s->y[k], s->vx[k], s->vy[k], s->w[k]};
    const char *nm[] = {"x", "y", "vx", "vy", "omega"};
    for (int a = 0; a < 5; a++)
      if (!isfinite(v[a]))
        return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld, cycle %ld: grain %lld: %s = %g is not finite",
                            (long long)s->step, dl_sim_cycle(s), (long long)s->id[k], nm[a], v[a]);
    if (s->x[k] < -s->r[k] || s->x[k] > L + s->r[k] || s->y[k] < -s->r[k])
      return dl_error_set(err, DL_ERR_UNSTABLE,
                          "step %lld, cycle %ld: grain %lld escaped the container at (%g, %g)",
                          (long long)s->step, dl_sim_cycle(s), (long long)s->id[k], s->x[k], s->y[k]);
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: state became unstable", (long long)s->step);
}

static enum dl_status dl__wall_overlap_error(struct dl_sim *s, double maxw, struct dl_error *err) {
  const double L = s->scene.width;
  for (long k = 0; k < s->n; k++) {
    const double d[3] = {s->r[k] - s->y[k], s->r[k] - s->x[k], s->r[k] - (L - s->x[k])};
    const char *nm[3] = {"floor", "left wall", "right wall"};
    for (int q = 0; q < 3; q++)
      if (d[q] >= maxw)
        return dl_error_set(err, DL_ERR_UNSTABLE,
                            "step %lld, cycle %ld: grain %lld overlaps the %s by %.4g d (limit %.2g d)",
                            (long long)s->step, dl_sim_cycle(s), (long long)s->id[k], nm[q],
                            d[q] / s->scene.diameter, DL_OVERLAP_LIMIT);
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: wall overlap %.4g d beyond the limit",
                      (long long)s->step, maxw / s->scene.diameter);
}

static enum dl_status dl__overlap_error(struct dl_sim *s, double maxd, struct dl_error *err) {
  /* find the pair for the message */
  for (long p = 0; p < s->npair; p++) {
    long i = s->pi[p], j = s->pj[p];
    double dx = s->x[j] - s->x[i], dy = s->y[j] - s->y[i];
    double d = s->r[i] + s->r[j] - sqrt(dx * dx + dy * dy);
    if (d >= maxd)
      return dl_error_set(err, DL_ERR_UNSTABLE,
                          "step %lld, cycle %ld: grains %lld and %lld overlap by %.4g d (limit %.2g d)",
                          (long long)s->step, dl_sim_cycle(s), (long long)s->id[i],
                          (long long)s->id[j], d / s->scene.diameter, DL_OVERLAP_LIMIT);
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: overlap %.4g d beyond the limit",
                      (long long)s->step, maxd / s->scene.diameter);
}

/* Kick–drift of the grains of block b. With `pending`, the second half kick of the
 * previous step is done here first (fused: the same additions in the same order as two
 * separate passes, so the same bits, one sweep over the arrays instead of two).
 * Written so that the compiler vectorises it: the largest displacement² is reduced as
 * the bits of a non-negative double (monotone as an integer; a NaN sets `bad`). */
/* The body forces (gravity, drag) of a grain of mass m, rest radius r0 and velocity
 * (vx, vy, w) into its sum out[0..3]. m·(−g) is −(m g) bit for bit; +0 without gravity. */
static inline __attribute__((always_inline)) void dl__body(
    const double m, const double r0, const double vx, const double vy, const double w,
    const double gneg, const double drag, const double spin_drag, const int dr,
    double *out) {
  double bx = 0.0, by = m * gneg, bt = 0.0;
  if (dr) {
    bx -= drag * m * vx;
    by -= drag * m * vy;
    bt -= spin_drag * (0.5 * m * r0 * r0) * w;
  }
  out[0] = bx;
  out[1] = by;
  out[2] = bt;
  out[3] = 0.0;
}

static inline __attribute__((always_inline)) void dl__kick_drift_g(
    long k0, long k1, const double dt, const double hdt, const double L, const double fs,
    double *restrict x, double *restrict y, double *restrict vx, double *restrict vy,
    double *restrict w, double *restrict r, double *restrict f4d, const double *restrict im,
    const double *restrict iI, const double *restrict r0, const double *restrict m_,
    const double *restrict xr, const double *restrict yr, const double gneg, const double drag,
    const double spin_drag, double *restrict d2out, int *restrict badout, const int pending,
    const int dil, const int dr) {
  int64_t mx = 0;
  int bad = 0;
  for (long k = k0; k < k1; k++) {
    const double fx = f4d[4 * k], fy = f4d[4 * k + 1], tq = f4d[4 * k + 2];
    const double kx = hdt * fx * im[k], ky = hdt * fy * im[k], kw = hdt * tq * iI[k];
    double a = vx[k] + kx, c = vy[k] + ky, o = w[k] + kw;
    if (pending) {
      a = a + kx;
      c = c + ky;
      o = o + kw;
    }
    vx[k] = a;
    vy[k] = c;
    w[k] = o;
    const double xn = x[k] + dt * a, yn = y[k] + dt * c;
    x[k] = xn;
    y[k] = yn;
    if (dil) r[k] = r0[k] * fs;
    /* the body forces that start the next force pass's sums: drag reads the velocities
     * just kicked, which is what the force pass would read */
    dl__body(m_[k], r0[k], a, c, o, gneg, drag, spin_drag, dr, f4d + 4 * k);
    const double ex = xn - xr[k], ey = yn - yr[k];
    const double d2 = ex * ex + ey * ey;
    int64_t bits;
    memcpy(&bits, &d2, sizeof bits);
    mx = bits > mx ? bits : mx;
    bad |= !(xn > -1.0) | !(xn < L + 1.0) | !(yn > -1.0) | !(d2 < 1e18) | !(fabs(o) < 1e300);
  }
  memcpy(d2out, &mx, sizeof mx);
  *badout = bad;
}

static inline __attribute__((always_inline)) void dl__kick_drift(struct dl_sim *s, int b,
                                                                 const double fs,
                                                                 const int pending,
                                                                 const int dil, const int dr) {
  dl__kick_drift_g(s->bstart[b], s->bstart[b + 1], s->dt, s->hdt, s->scene.width, fs, s->x,
                   s->y, s->vx, s->vy, s->w, s->r, (double *)s->f4, s->inv_m, s->inv_I, s->r0,
                   s->m, s->xref, s->yref, s->gneg, s->drag, s->spin_drag, &s->bdisp2[b],
                   &s->bbad[b], pending, dil, dr);
}

/* the variant for the step's flags (pending kick, dilation, drag), compiled once per
 * instruction-set path (isa.h) */
#define DL__KICK_DRIFT_B(name, T)                                                          \
  T static void name(struct dl_sim *s, int b, int pending, int dil, int dr, double fs) {    \
    switch ((pending ? 4 : 0) | (dil ? 2 : 0) | (dr ? 1 : 0)) {                            \
    case 0: dl__kick_drift(s, b, fs, 0, 0, 0); break;                                      \
    case 1: dl__kick_drift(s, b, fs, 0, 0, 1); break;                                      \
    case 2: dl__kick_drift(s, b, fs, 0, 1, 0); break;                                      \
    case 3: dl__kick_drift(s, b, fs, 0, 1, 1); break;                                      \
    case 4: dl__kick_drift(s, b, fs, 1, 0, 0); break;                                      \
    case 5: dl__kick_drift(s, b, fs, 1, 0, 1); break;                                      \
    case 6: dl__kick_drift(s, b, fs, 1, 1, 0); break;                                      \
    default: dl__kick_drift(s, b, fs, 1, 1, 1); break;                                     \
    }                                                                                      \
  }
DL__KICK_DRIFT_B(dl__kick_drift_base, )
#if DL_ISA_DISPATCH
DL__KICK_DRIFT_B(dl__kick_drift_avx2, DL_TARGET_AVX2)
DL__KICK_DRIFT_B(dl__kick_drift_avx512, DL_TARGET_AVX512)
#endif
static void dl__kick_drift_b(struct dl_sim *s, int b, int pending, int dil, int dr,
                             double fs) {
#if DL_ISA_DISPATCH
  if (s->isa == DL_ISA_AVX512) {
    dl__kick_drift_avx512(s, b, pending, dil, dr, fs);
    return;
  }
  if (s->isa == DL_ISA_AVX2) {
    dl__kick_drift_avx2(s, b, pending, dil, dr, fs);
    return;
  }
#endif
  dl__kick_drift_base(s, b, pending, dil, dr, fs);
}

/* The body forces of grains k0..k1-1 into the sums, as the kick-drift sweep writes them
 * (after a rebuild has reordered the grains, and for the initial forces). */
static void dl__body_init(struct dl_sim *s, long k0, long k1, int dr) {
  for (long k = k0; k < k1; k++)
    dl__body(s->m[k], s->r0[k], s->vx[k], s->vy[k], s->w[k], s->gneg, s->drag, s->spin_drag, dr,
             (double *)&s->f4[k]);
}

/* The force arrays (state) to and from the packed sums the step works on. */
static void dl__f4_load(struct dl_sim *s) {
  for (long k = 0; k < s->n; k++) s->f4[k] = (dl_v4){s->fx[k], s->fy[k], s->tq[k], 0.0};
}
static void dl__f4_store(struct dl_sim *s) {
  for (long k = 0; k < s->n; k++) {
    s->fx[k] = s->f4[k][0];
    s->fy[k] = s->f4[k][1];
    s->tq[k] = s->f4[k][2];
  }
}

/* Kernel-flag question the step loop asks: drag only while depositing. */
static int dl__drag_on(const struct dl_sim *s) {
  return s->stage == DL_STAGE_DEPOSIT && (s->scene.effects & DL_EFFECT_DRAG);
}

/* Second half kick of block b. */
static inline __attribute__((always_inline)) void dl__kick_g(
    long k0, long k1, const double hdt, double *restrict vx, double *restrict vy,
    double *restrict w, const double *restrict fx, const double *restrict fy,
    const double *restrict tq, const double *restrict im, const double *restrict iI) {
  for (long k = k0; k < k1; k++) {
    vx[k] += hdt * fx[k] * im[k];
    vy[k] += hdt * fy[k] * im[k];
    w[k] += hdt * tq[k] * iI[k];
  }
}
static void dl__kick(struct dl_sim *s, int b) {
  dl__kick_g(s->bstart[b], s->bstart[b + 1], s->hdt, s->vx, s->vy, s->w, s->fx, s->fy, s->tq,
             s->inv_m, s->inv_I);
}

static inline double dl__clock(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Apply a second half kick left pending by a fused step (before anything reads v). */
static void dl__flush_kick(struct dl_sim *s) {
  if (!s->kick_pending) return;
  double t0 = s->prof_on ? dl__clock() : 0.0;
  for (int b = 0; b < DL_NBLOCK; b++) dl__kick(s, b);
  s->kick_pending = 0;
  if (s->prof_on) s->prof.seconds[DL_PHASE_KICK] += dl__clock() - t0;
}

/* ---- the step loop: batches of steps in one parallel region ----
 *
 * A batch runs K consecutive steps between two protocol events (the protocol does
 * nothing inside a batch: see dl__steps_to_event) in one parallel region, with two
 * barriers per step:
 *   A  every block: the previous step's cross-block forces, then kick–drift, which also
 *      writes the next force pass's body forces (all on the block's own grains, so no
 *      barrier between them);
 *   -- barrier --
 *      every thread reads all blocks' displacements and takes the same decision:
 *      stop (a non-finite or escaped grain), rebuild (one thread, between two more
 *      barriers: rare), or go on;
 *   B  every block: walls, pairs (a thread's blocks in reverse order);
 *   -- barrier --
 *      every thread reads all blocks' overlaps and takes the same decision.
 * The blocks are fixed and each loop over them is independent, so the bits do not
 * depend on the thread count. The barriers are our own (two 64-byte flags per thread,
 * release/acquire): libgomp's cost 1.5 µs each on the 2-core benchmark host, a fork
 * 3 µs, i.e. 9 µs of a 77 µs step with four barriers and a region per step
 * (docs/DESIGN-notes.md, "The step loop"). Dilation factors of the batch's steps are
 * computed before the region and passed to the kernels, so no thread reads a factor
 * that another one is moving on. */
#define DL_BATCH 2048
/* the split between threads is revised every this many steps */
#define DL_BALANCE_EVERY 64

struct dl__flag {
  _Alignas(64) _Atomic int64_t e;
};

struct dl__batch {
  int64_t K, step0;
  int nt, team; /* threads the split is for; the team that ran (when smaller) */
  int pending0, dil, prof, drag;
  int stop;     /* set by the master: 0 none, 1 unstable, 2 rebuild failed, 3 overlap */
  int64_t done; /* steps begun (set by the master) */
  enum dl_status st;
  struct dl_error *err;
  const struct dl__fac *fac;
  int split[2][DL_MAX_TEAM + 1]; /* block split of even and odd steps (see dl__rebalance) */
  struct dl__flag flag[DL_MAX_TEAM];
};

/* Even split of the blocks among nt threads. */
static void dl__split_even(int *split, int nt) {
  for (int t = 0; t <= nt; t++) split[t] = t * DL_NBLOCK / nt;
}

/* Barrier of a team of nt threads: publish the new epoch, wait for everyone's (a
 * release store and acquire loads: writes before it happen before reads after it).
 * Spins, then yields when the wait is long (an oversubscribed machine). */
static void dl__bar(struct dl__batch *bx, int t, int nt, int64_t *epoch) {
  if (nt == 1) return;
  const int64_t e = ++*epoch;
  atomic_store_explicit(&bx->flag[t].e, e, memory_order_release);
  for (int k = 0; k < nt; k++) {
    if (k == t) continue;
    long spins = 0;
    while (atomic_load_explicit(&bx->flag[k].e, memory_order_acquire) < e) {
      if (++spins < 1000) { /* about 20 µs; then give the core away (oversubscribed) */
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        sched_yield();
      }
    }
  }
}

/* A cheap clock for the load balance (any unit). */
static inline double dl__ticks(void) {
#if defined(__x86_64__) || defined(__i386__)
  return (double)__builtin_ia32_rdtsc();
#else
  return dl__clock();
#endif
}

/* The master's revision of the block split, from each block's force-pass time over the
 * last DL_BALANCE_EVERY steps as measured on the core that ran it: cut the blocks into
 * runs of equal time (a slow core's blocks measure longer, so it gets fewer of them; the
 * revision repeats until the runs agree). Adopted only when it shortens the predicted
 * step by 3 % (no flapping on noise). The split of step n+1 is written during step n
 * into the other parity's slot: the threads read it only after the barrier that ends
 * step n, and nobody reads that slot during step n. */
static void dl__rebalance(struct dl_sim *s, int *next, int nt) {
  if (s->bal_mode == DL_BALANCE_EVEN || nt > DL_NBLOCK) return;
  if (s->bal_mode == DL_BALANCE_SHUFFLE) { /* any split with a block or more per thread */
    next[0] = 0;
    for (int t = 1; t < nt; t++) {
      s->bal_draw = s->bal_draw * 6364136223846793005ull + 1442695040888963407ull;
      const int room = DL_NBLOCK - (nt - t) - next[t - 1]; /* blocks this cut may pass */
      next[t] = next[t - 1] + 1 + (int)((s->bal_draw >> 33) % (uint64_t)room);
    }
    next[nt] = DL_NBLOCK;
    return;
  }
  double m[DL_NBLOCK], pre[DL_NBLOCK + 1];
  pre[0] = 0.0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    const double v = atomic_load_explicit(&s->bal_ticks[b], memory_order_relaxed);
    m[b] = v - s->bal_ticks0[b];
    s->bal_ticks0[b] = v;
    if (!(m[b] > 0.0)) return; /* a block not measured yet */
    pre[b + 1] = pre[b] + m[b];
  }
  const double W = pre[DL_NBLOCK];
  int cand[DL_MAX_TEAM + 1];
  cand[0] = 0;
  for (int t = 1; t < nt; t++) {
    const double goal = W * t / nt;
    int e = cand[t - 1] + 1;
    while (e < DL_NBLOCK && pre[e + 1] <= goal) e++;
    if (e < DL_NBLOCK && goal - pre[e] > pre[e + 1] - goal) e++; /* the nearer cut */
    if (e > DL_NBLOCK - (nt - t)) e = DL_NBLOCK - (nt - t);       /* room for the rest */
    cand[t] = e;
  }
  cand[nt] = DL_NBLOCK;
  double now = 0.0, then = 0.0;
  for (int t = 0; t < nt; t++) {
    const double a = pre[next[t + 1]] - pre[next[t]], b = pre[cand[t + 1]] - pre[cand[t]];
    if (a > now) now = a;
    if (b > then) then = b;
  }
  if (then < 0.97 * now) memcpy(next, cand, (size_t)(nt + 1) * sizeof *next);
}

static void dl__batch_run(struct dl_sim *s, struct dl__batch *bx, const int t, const int nt) {
  const int master = t == 0, dil = bx->dil, prof = bx->prof;
  int64_t epoch = 0, it;
  if (nt != bx->nt) { /* a smaller team than asked for (OMP_THREAD_LIMIT, dynamic teams) */
    if (master) {
      dl__split_even(bx->split[0], nt);
      dl__split_even(bx->split[1], nt);
      bx->team = nt;
    }
    dl__bar(bx, t, nt, &epoch);
  }
  const dl__force_fn gk = s->grain_force, pk = s->pair_force;
  const double lim = DL_OVERLAP_LIMIT * s->scene.diameter;
  int stop = 0;
  double t0 = prof && master ? dl__clock() : 0.0, t1;
  for (it = 0; it < bx->K; it++) {
    const struct dl__fac *fc = &bx->fac[it];
    const int pending = it > 0 ? 1 : bx->pending0;
    const int *split = bx->split[it & 1];
    const int b0 = split[t], b1 = split[t + 1];
    const double ca = prof ? dl__clock() : 0.0;
    for (int b = b0; b < b1; b++) {
      if (it > 0) dl__force_cross_block(s, b);
      dl__kick_drift_b(s, b, pending, dil, bx->drag, fc->s);
    }
    const double cb = prof ? dl__clock() : 0.0;
    dl__bar(bx, t, nt, &epoch);
    if (prof && master) {
      t1 = dl__clock();
      s->prof.seconds[DL_PHASE_KICK_DRIFT] += t1 - t0;
      t0 = t1;
    }
    if (master) {
      int *next = bx->split[(it + 1) & 1];
      memcpy(next, split, (size_t)(nt + 1) * sizeof *next);
      if (nt > 1 && (bx->step0 + it) % DL_BALANCE_EVERY == DL_BALANCE_EVERY - 1)
        dl__rebalance(s, next, nt);
    }
    double maxd2 = 0.0;
    int bad = 0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      if (s->bdisp2[b] > maxd2) maxd2 = s->bdisp2[b];
      bad |= s->bbad[b];
    }
    if (bad) {
      stop = 1;
      break;
    }
    if (dl__neighbor_stale(s, fc->s, maxd2)) {
      dl__bar(bx, t, nt, &epoch); /* everyone has read what the rebuild moves */
      if (master) {
        s->step = bx->step0 + it + 1;
        s->s = fc->s;
        s->inv_s = fc->inv_s;
        s->sdot = fc->sdot;
        bx->st = dl__neighbor_build(s, bx->err);
        if (bx->st == DL_OK) dl__body_init(s, 0, s->n, bx->drag); /* in the new order */
        s->prof.builds++;
      }
      dl__bar(bx, t, nt, &epoch);
      if (bx->st != DL_OK) {
        stop = 2;
        break;
      }
    }
    if (prof && master) {
      t1 = dl__clock();
      s->prof.seconds[DL_PHASE_NEIGHBOR] += t1 - t0;
      t0 = t1;
    }
    const double cc = prof ? dl__clock() : 0.0;
    const int meas = nt > 1 && ((bx->step0 + it) & 3) == 0; /* time blocks 1 step in 4 */
    /* the blocks in reverse order: the kick-drift sweep ended with the last one, whose
     * data is the freshest in cache (blocks are independent: the order changes no bit) */
    for (int b = b1 - 1; b >= b0; b--) {
      const double ta = meas ? dl__ticks() : 0.0;
      if (prof) {
        double a = dl__clock();
        gk(s, b, fc);
        double c = dl__clock();
        pk(s, b, fc);
        s->prof_block[b][0] += c - a;
        s->prof_block[b][1] += dl__clock() - c;
      } else {
        gk(s, b, fc);
        pk(s, b, fc);
      }
      if (meas)
        atomic_store_explicit(&s->bal_ticks[b],
                              atomic_load_explicit(&s->bal_ticks[b], memory_order_relaxed) +
                                  (dl__ticks() - ta),
                              memory_order_relaxed);
    }
    if (prof && nt > 1) {
      s->prof_thread[t][0] += (cb - ca) + (dl__clock() - cc);
      s->prof_thread[t][1] += b1 - b0;
    }
    if (prof && master) t0 = dl__clock();
    dl__bar(bx, t, nt, &epoch);
    double maxd = 0.0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      if (s->bmaxd[b] > maxd) maxd = s->bmaxd[b];
      if (s->bwall[b] > maxd) maxd = s->bwall[b];
    }
    if (prof && master) {
      t1 = dl__clock();
      s->prof.seconds[DL_PHASE_REDUCE] += t1 - t0;
      t0 = t1;
    }
    if (maxd > lim) {
      stop = 3;
      break;
    }
  }
  if (master) {
    bx->stop = stop;
    bx->done = stop ? it + 1 : it;
  }
}

/* Steps to the next protocol event (the protocol does nothing before it). */
static int64_t dl__steps_to_event(const struct dl_sim *s) {
  if (s->stage == DL_STAGE_CYCLE)
    return (int64_t)s->scene.cycles * s->scene.steps_per_cycle - (s->step - s->cycle_step0);
  return dl_sim_steps_to_cycle_end(s);
}

/* K steps (1 <= K <= DL_BATCH, no protocol event among them). The second half kick of
 * the last one is left pending (dl__flush_kick). */
static enum dl_status dl__steps(struct dl_sim *s, int64_t K, struct dl_error *err) {
  int nt = s->nthreads;
  if (nt > 1 && s->min_per_thread > 0 && s->n < (long)nt * s->min_per_thread)
    nt = s->n / s->min_per_thread > 1 ? (int)(s->n / s->min_per_thread) : 1;
  if (nt > DL_MAX_TEAM) nt = DL_MAX_TEAM;
  if (!s->fac) {
    s->fac = malloc(DL_BATCH * sizeof *s->fac);
    if (!s->fac) return dl_error_set(err, DL_ERR_NOMEM, "out of memory for the step batch");
  }
  for (int64_t k = 0; k < K; k++) dl__factor_at(s, s->step + 1 + k, &s->fac[k]);
  struct dl__batch *bx = aligned_alloc(64, sizeof *bx);
  if (!bx) return dl_error_set(err, DL_ERR_NOMEM, "out of memory for the step batch");
  memset(bx, 0, sizeof *bx);
  bx->K = K;
  bx->step0 = s->step;
  bx->pending0 = s->kick_pending;
  bx->dil = (s->scene.effects & DL_EFFECT_DILATION) != 0;
  bx->prof = s->prof_on;
  bx->drag = dl__drag_on(s);
  bx->st = DL_OK;
  bx->err = err;
  bx->fac = s->fac;
  if (nt != s->bal_nt) { /* a new team: start even */
    dl__split_even(s->bsplit, nt);
    for (int b = 0; b < DL_NBLOCK; b++)
      s->bal_ticks0[b] = atomic_load_explicit(&s->bal_ticks[b], memory_order_relaxed);
    s->bal_nt = nt;
  }
  memcpy(bx->split[0], s->bsplit, sizeof bx->split[0]);
  bx->nt = bx->team = nt;
  dl__f4_load(s); /* the step works on the packed sums; fx, fy, tq again at the end */
  if (nt > 1) {
#pragma omp parallel num_threads(nt)
    dl__batch_run(s, bx, omp_get_thread_num(), omp_get_num_threads());
  } else {
    dl__batch_run(s, bx, 0, 1);
  }
  memcpy(s->bsplit, bx->split[bx->done & 1], sizeof s->bsplit); /* the split of the next step */
  if (bx->team != nt) s->bal_nt = 0; /* it was for another team: start even next time */
  const int stop = bx->stop;
  const int64_t done = bx->done, bx_step0 = bx->step0; /* the master's rebuilds set s->step */
  const enum dl_status bst = bx->st;
  free(bx);
  s->step = bx_step0 + done;
  if (done > 0) {
    s->s = s->fac[done - 1].s;
    s->inv_s = s->fac[done - 1].inv_s;
    s->sdot = s->fac[done - 1].sdot;
  }
  s->kick_pending = 0;
  if (s->prof_on) s->prof.steps += done;
  /* stopped before its force pass (unstable, failed rebuild): fx, fy, tq keep the forces
   * of the batch's start (the sums hold body forces only); the state is a post-mortem */
  if (stop == 1) return dl__unstable(s, err);
  if (stop == 2) return bst;
  dl__force_cross(s); /* the last step's cross-block forces */
  dl__f4_store(s);
  double maxd = 0.0, maxw = 0.0;
  long nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    if (s->bmaxd[b] > maxd) maxd = s->bmaxd[b];
    if (s->bwall[b] > maxw) maxw = s->bwall[b];
    nc += s->bcontact[b];
  }
  s->ncontact = nc;
  s->max_overlap = maxd > maxw ? maxd : maxw;
  if (maxd > DL_OVERLAP_LIMIT * s->scene.diameter) return dl__overlap_error(s, maxd, err);
  if (maxw > DL_OVERLAP_LIMIT * s->scene.diameter) return dl__wall_overlap_error(s, maxw, err);
  s->kick_pending = 1;
  return DL_OK;
}

int64_t dl_sim_steps_to_cycle_end(const struct dl_sim *s) {
  if (s->stage == DL_STAGE_CYCLE) {
    int64_t S = s->scene.steps_per_cycle;
    return S - (s->step - s->cycle_step0) % S;
  }
  if (s->stage == DL_STAGE_DEPOSIT) return DL_DEPOSIT_CHECK - (s->step - s->stage_step) % DL_DEPOSIT_CHECK;
  if (s->stage == DL_STAGE_RELAX) return s->scene.relax_steps - (s->step - s->stage_step);
  return 0;
}

static int dl__done(const struct dl_sim *s) {
  return s->stage == DL_STAGE_CYCLE &&
         s->step - s->cycle_step0 >= (int64_t)s->scene.cycles * s->scene.steps_per_cycle;
}

/* The protocol reads velocities only while depositing: elsewhere consecutive steps
 * fuse their half kicks, also across batches. Every return leaves a complete state. */
enum dl_status dl_sim_advance(struct dl_sim *s, int64_t nsteps, struct dl_error *err) {
  enum dl_status st = DL_OK;
  int64_t it = 0;
  while (it < nsteps) {
    if (s->stage == DL_STAGE_DEPOSIT) dl__flush_kick(s);
    st = dl__protocol(s, err);
    if (st != DL_OK || dl__done(s)) break;
    int64_t k = nsteps - it, e = dl__steps_to_event(s);
    if (k > e) k = e;
    if (k > DL_BATCH) k = DL_BATCH;
    if (k < 1) k = 1;
    st = dl__steps(s, k, err);
    if (st != DL_OK) break;
    it += k;
  }
  dl__flush_kick(s);
  if (st != DL_OK) return st;
  return dl__protocol(s, err);
}

const char *dl_phase_name(int phase) {
  static const char *nm[DL_NPHASE] = {"kick+drift", "neighbour", "grains+walls", "pairs", "reduce", "kick"};
  return phase >= 0 && phase < DL_NPHASE ? nm[phase] : "?";
}

void dl_sim_profile(struct dl_sim *s, int on) {
  if (on) {
    memset(&s->prof, 0, sizeof s->prof);
    memset(s->prof_block, 0, sizeof s->prof_block);
    memset(s->prof_thread, 0, sizeof s->prof_thread);
  }
  s->prof_on = on != 0;
}

void dl_sim_profile_get(const struct dl_sim *s, struct dl_sim_profile *p) {
  *p = s->prof;
  p->nblocks = DL_NBLOCK;
  for (int b = 0; b < DL_NBLOCK; b++) {
    p->seconds[DL_PHASE_GRAINS] += s->prof_block[b][0];
    p->seconds[DL_PHASE_PAIRS] += s->prof_block[b][1];
    p->block_seconds[b] = s->prof_block[b][0] + s->prof_block[b][1];
  }
  p->nthreads = 0;
  for (int t = 0; t < DL_MAX_TEAM && t < DL_PROFILE_MAXTHREAD; t++) {
    p->thread_busy[t] = s->prof_thread[t][0];
    p->thread_blocks[t] = p->steps > 0 ? s->prof_thread[t][1] / (double)p->steps : 0.0;
    if (s->prof_thread[t][1] > 0) p->nthreads = t + 1;
  }
  p->pairs = s->npair;
  p->contacts = s->ncontact;
  p->wall_candidates = s->wstart[DL_NBLOCK];
  p->cross_pairs = s->ncross;
}

/* ---------------------------------------------------------------- accessors ----- */
int64_t dl_sim_step(const struct dl_sim *s) { return s->step; }
double dl_sim_time(const struct dl_sim *s) { return (double)s->step * s->scene.dt; }
int dl_sim_stage(const struct dl_sim *s) { return dl__done(s) ? DL_STAGE_DONE : s->stage; }
const char *dl_sim_stage_name(int stage) {
  static const char *nm[] = {"deposit", "relax", "cycle", "done"};
  return stage >= 0 && stage <= 3 ? nm[stage] : "?";
}
long dl_sim_cycle(const struct dl_sim *s) {
  if (s->stage != DL_STAGE_CYCLE) return 0;
  return (long)((s->step - s->cycle_step0) / s->scene.steps_per_cycle);
}
double dl_sim_phase(const struct dl_sim *s) {
  if (s->stage != DL_STAGE_CYCLE) return 0.0;
  int64_t S = s->scene.steps_per_cycle;
  return (double)((s->step - s->cycle_step0) % S) / (double)S;
}
long dl_sim_ngrains(const struct dl_sim *s) { return s->n; }
const struct dl_scene *dl_sim_scene(const struct dl_sim *s) { return &s->scene; }

static void dl__get2(const struct dl_sim *s, const double *a, const double *b, double *out) {
  for (long k = 0; k < s->n; k++) {
    out[2 * s->id[k]] = a[k];
    out[2 * s->id[k] + 1] = b[k];
  }
}
static void dl__get1(const struct dl_sim *s, const double *a, double *out) {
  for (long k = 0; k < s->n; k++) out[s->id[k]] = a[k];
}
void dl_sim_get_positions(const struct dl_sim *s, double *xy) { dl__get2(s, s->x, s->y, xy); }
void dl_sim_get_velocities(const struct dl_sim *s, double *v) { dl__get2(s, s->vx, s->vy, v); }
void dl_sim_get_forces(const struct dl_sim *s, double *f) { dl__get2(s, s->fx, s->fy, f); }
void dl_sim_get_omegas(const struct dl_sim *s, double *w) { dl__get1(s, s->w, w); }
void dl_sim_get_radii(const struct dl_sim *s, double *r) { dl__get1(s, s->r, r); }
void dl_sim_get_rest_radii(const struct dl_sim *s, double *r) { dl__get1(s, s->r0, r); }
void dl_sim_get_torques(const struct dl_sim *s, double *t) { dl__get1(s, s->tq, t); }

/* ---------------------------------------------------------------- hash ---------- */
uint64_t dl__fnv(uint64_t h, const void *p, size_t n) {
  const unsigned char *c = p;
  for (size_t k = 0; k < n; k++) {
    h ^= c[k];
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t dl_sim_state_hash(const struct dl_sim *s) {
  uint64_t h = DL__FNV_BASIS;
  const size_t nd = (size_t)s->n * sizeof(double);
  h = dl__fnv(h, &s->step, sizeof s->step);
  h = dl__fnv(h, &s->stage, sizeof s->stage);
  h = dl__fnv(h, &s->n, sizeof s->n);
  h = dl__fnv(h, s->id, (size_t)s->n * sizeof *s->id);
  const double *a[] = {s->x, s->y, s->vx, s->vy, s->w, s->fx, s->fy, s->tq, s->r0, s->m};
  for (size_t q = 0; q < sizeof a / sizeof a[0]; q++) h = dl__fnv(h, a[q], nd);
  if (s->scene.effects & DL_EFFECT_WALL_FRICTION) h = dl__fnv(h, s->zw, 3 * nd);
  h = dl__fnv(h, &s->npair, sizeof s->npair);
  h = dl__fnv(h, s->pi, (size_t)s->npair * sizeof *s->pi);
  h = dl__fnv(h, s->pj, (size_t)s->npair * sizeof *s->pj);
  if (s->scene.effects & DL_EFFECT_FRICTION) h = dl__fnv(h, s->zeta, (size_t)s->npair * sizeof *s->zeta);
  return h;
}
