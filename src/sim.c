/* sim.c — the simulation object: the scene copy, allocation and release, the derived
 * fields (dl__sim_derive), creation with the initial forces, and the public accessors.
 * The rest of the simulation lives in one file per concept: the protocol and its
 * dilation schedule (protocol.c), the time step and its batches (integrator.c), the
 * thread team and its load balance (team.c), the profiling counters (timing.c), the
 * state hash (state_hash.c); sim.h says which file may touch which part of struct dl_sim. */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "force.h"
#include "integrator.h"
#include "isa.h"
#include "protocol.h"
#include "sim.h"

#include "dilato_githash.h" /* generated at build time: DILATO_GIT_HASH */

const char *dl_version(void) { return DILATO_VERSION; }
const char *dl_git_hash(void) { return DILATO_GIT_HASH; }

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

enum dl_status dl__sim_reserve(struct dl_sim *s, long cap, long pair_cap) {
  if (cap > s->state.cap) {
    double **d[] = {&s->state.x,       &s->state.y,    &s->state.vx,  &s->state.vy,
                    &s->state.w,       &s->state.fx,   &s->state.fy,  &s->state.tq,
                    &s->state.r0,      &s->state.m,    &s->derived.r, &s->derived.inv_m,
                    &s->derived.inv_I, &s->state.xref, &s->state.yref};
    for (size_t a = 0; a < sizeof d / sizeof d[0]; a++) {
      double *q = realloc(*d[a], (size_t)cap * sizeof(double));
      if (!q) return DL_ERR_NOMEM;
      memset(q + s->state.cap, 0, (size_t)(cap - s->state.cap) * sizeof(double));
      *d[a] = q;
    }
    dl_v4 *f4 = aligned_alloc(32, (size_t)cap * sizeof *f4);
    if (!f4) return DL_ERR_NOMEM;
    free(s->scratch.f4);
    s->scratch.f4 = f4;
    int64_t *q = realloc(s->state.id, (size_t)cap * sizeof *q);
    if (!q) return DL_ERR_NOMEM;
    s->state.id = q;
    double *z = realloc(s->state.zw, (size_t)(3 * cap) * sizeof *z);
    if (!z) return DL_ERR_NOMEM;
    memset(z + 3 * s->state.cap, 0, (size_t)(3 * (cap - s->state.cap)) * sizeof *z);
    s->state.zw = z;
    s->state.cap = cap;
  }
  if (pair_cap > s->state.pair_cap) {
    int32_t *a = realloc(s->state.pi, (size_t)pair_cap * sizeof *a);
    if (!a) return DL_ERR_NOMEM;
    s->state.pi = a;
    a = realloc(s->state.pj, (size_t)pair_cap * sizeof *a);
    if (!a) return DL_ERR_NOMEM;
    s->state.pj = a;
    if (s->scene.effects & DL_EFFECT_FRICTION) {
      double *z = realloc(s->state.zeta, (size_t)pair_cap * sizeof *z);
      if (!z) return DL_ERR_NOMEM;
      s->state.zeta = z;
    }
    s->state.pair_cap = pair_cap;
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
  s->derived.n_total = sc->init.n > 0 ? sc->init.n : sc->n_grains;
  s->team.nthreads = 1;
  s->derived.s = s->state.s_build = 1.0;
  s->state.rng = gsl_rng_alloc(gsl_rng_mt19937);
  s->derived.slot =
      malloc((size_t)(s->derived.n_total > 0 ? s->derived.n_total : 1) * sizeof *s->derived.slot);
  if (!s->state.rng || !s->derived.slot ||
      dl__sim_reserve(s, s->derived.n_total > 0 ? s->derived.n_total : 1, 0) != DL_OK) {
    dl_sim_free(s);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory for %ld grains", s->derived.n_total);
  }
  gsl_rng_set(s->state.rng, (unsigned long)sc->seed + 1ul);
  for (long k = 0; k < s->derived.n_total; k++) s->derived.slot[k] = -1;
  if (dl__draw_radii(s)) {
    dl_sim_free(s);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory for %ld grains", s->derived.n_total);
  }
  *out = s;
  return DL_OK;
}

void dl_sim_free(struct dl_sim *s) {
  if (!s) return;
  const struct dl__state *st = &s->state;
  const struct dl__derived *dv = &s->derived;
  const struct dl__nbr *nb = &s->nbr;
  const struct dl__scratch *scr = &s->scratch;
  void *p[] = {st->id, st->x, st->y, st->vx, st->vy, st->w, st->fx, st->fy, st->tq, st->r0,
               st->m, st->zw, st->xref, st->yref, st->pi, st->pj, st->zeta, st->acc_sxx,
               st->acc_syy, st->acc_sxy,
               dv->r, dv->inv_m, dv->inv_I, dv->slot, dv->pending_r0,
               nb->pstart, nb->cross, nb->cslot, nb->xdst, nb->xdst_j, nb->preff0, nb->pireff0,
               nb->wl, nb->cell_start, nb->gcell, nb->order, nb->newslot, nb->dtmp, nb->bk_start,
               nb->bk_b, nb->bk_z,
               scr->f4, scr->fac, scr->c_fx, scr->c_fy, scr->c_ti, scr->c_tj, scr->cfx, scr->cfy,
               scr->ctq};
  for (size_t a = 0; a < sizeof p / sizeof p[0]; a++) free(p[a]);
  if (s->state.rng) gsl_rng_free(s->state.rng);
  dl_scene_free(&s->scene);
  free(s);
}

/* ---------------------------------------------------------------- derived state -- */
enum dl_status dl__sim_derive(struct dl_sim *s, struct dl_error *err) {
  const struct dl_scene *sc = &s->scene;
  const double R = 0.5 * sc->diameter;
  s->derived.kn2R = dl_law_kn2R(sc->kn, R);
  s->derived.etaR2 = dl_law_etaR2(sc->eta, R);
  s->derived.kt = sc->kt;
  s->derived.kt2R = dl_law_kt2R(sc->kt, R);
  s->derived.mu = sc->mu;
  s->derived.muw = sc->wall_friction;
  s->derived.dt = sc->dt;
  s->derived.hdt = 0.5 * sc->dt;
  s->derived.g = sc->gravity;
  s->derived.drag = sc->drag;
  s->derived.spin_drag = sc->spin_drag;
  s->derived.gneg = (sc->effects & DL_EFFECT_GRAVITY) ? -sc->gravity : 0.0;
  dl__update_factor(s);
  s->derived.rmax0 = 0.0;
  for (long k = 0; k < s->derived.n_total; k++) s->derived.slot[k] = -1;
  for (long k = 0; k < s->state.n; k++) {
    s->derived.inv_m[k] = 1.0 / s->state.m[k];
    s->derived.inv_I[k] = 1.0 / (0.5 * s->state.m[k] * s->state.r0[k] * s->state.r0[k]);
    s->derived.r[k] = s->state.r0[k] * s->derived.s;
    if (s->state.r0[k] > s->derived.rmax0) s->derived.rmax0 = s->state.r0[k];
    if (s->state.id[k] < 0 || s->state.id[k] >= s->derived.n_total ||
        s->derived.slot[s->state.id[k]] != -1)
      return dl_error_set(err, DL_ERR_CORRUPT,
                          "grain id %lld at slot %ld is out of range or repeated",
                          (long long)s->state.id[k], k);
    s->derived.slot[s->state.id[k]] = k;
  }
  /* the largest rest radius of grains still to be inserted counts too */
  double rmax_all = s->derived.rmax0;
  if (sc->init.n > 0) {
    for (long k = 0; k < sc->init.n; k++)
      if (sc->init.r[k] > rmax_all) rmax_all = sc->init.r[k];
  } else if (s->derived.pending_r0) { /* NULL for a branch: every grain is present */
    for (long k = 0; k < s->derived.n_total; k++)
      if (s->derived.pending_r0[k] > rmax_all) rmax_all = s->derived.pending_r0[k];
  }
  double amp = (sc->effects & DL_EFFECT_DILATION) ? sc->amplitude : 0.0;
  s->nbr.cell = 2.0 * rmax_all * (1.0 + amp) + sc->skin;
  s->derived.isa = dl__isa_detect();
  dl__force_select(dl__force_flags(s), s->derived.isa, &s->derived.grain_force,
                   &s->derived.pair_force);
  return dl__neighbor_index(s, err);
}

/* ---------------------------------------------------------------- creation ------ */
void dl__sim_place(struct dl_sim *s, long id, double x, double y, double r0, double vx,
                   double vy, double w) {
  long k = s->state.n++;
  s->state.id[k] = id;
  s->state.x[k] = x;
  s->state.y[k] = y;
  s->state.vx[k] = vx;
  s->state.vy[k] = vy;
  s->state.w[k] = w;
  s->state.r0[k] = r0;
  s->state.m[k] = s->scene.density * M_PI * r0 * r0;
  s->state.fx[k] = 0.0;
  s->state.fy[k] = (s->scene.effects & DL_EFFECT_GRAVITY) ? -s->state.m[k] * s->scene.gravity : 0.0;
  s->state.tq[k] = 0.0;
  s->state.zw[3 * k] = s->state.zw[3 * k + 1] = s->state.zw[3 * k + 2] = 0.0;
}

/* The rest radii of rained-in grains are the first n draws, in id order, of their own
 * generator (mt19937 seeded with grains.seed): a pure function of the scene, so they
 * need no storage in checkpoints. Insertion positions come from the main generator
 * (seed + 1), whose state is saved. */
static int dl__draw_radii(struct dl_sim *s) {
  const struct dl_scene *sc = &s->scene;
  if (sc->init.n > 0 || s->derived.n_total <= 0 || sc->grains_from) return 0; /* no rain-in */
  s->derived.pending_r0 = malloc((size_t)s->derived.n_total * sizeof *s->derived.pending_r0);
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  if (!s->derived.pending_r0 || !g) {
    if (g) gsl_rng_free(g);
    return -1;
  }
  gsl_rng_set(g, (unsigned long)sc->seed);
  for (long k = 0; k < s->derived.n_total; k++)
    s->derived.pending_r0[k] =
        0.5 * sc->diameter * (1.0 + sc->polydispersity * (2.0 * gsl_rng_uniform(g) - 1.0));
  gsl_rng_free(g);
  return 0;
}

/* Forces and torques of the initial state, so that the first half kick uses them: the
 * regular force pass with k_t = 0 (every spring starts at ζ = 0, so F_t = 0; under
 * contact.kt_scaling = "reff" its kt2R = 0 too), after which the springs it touched are
 * reset to zero. */
static void dl__initial_forces(struct dl_sim *s) {
  const double kt = s->derived.kt, kt2R = s->derived.kt2R;
  s->derived.kt = 0.0;
  s->derived.kt2R = 0.0;
  const struct dl__fac fc = {s->derived.s, s->derived.inv_s, s->derived.sdot};
  dl__body_init(s, 0, s->state.n, dl__drag_on(s));
  for (int b = 0; b < DL_NBLOCK; b++) {
    s->derived.grain_force(s, b, &fc);
    s->derived.pair_force(s, b, &fc);
  }
  dl__force_cross(s);
  dl__f4_store(s);
  s->derived.kt = kt;
  s->derived.kt2R = kt2R;
  if (s->state.zeta)
    for (long p = 0; p < s->state.npair; p++) s->state.zeta[p] = 0.0;
  for (long k = 0; k < 3 * s->state.n; k++) s->state.zw[k] = 0.0;
}

enum dl_status dl__sim_create_fresh(const struct dl_scene *sc, struct dl_sim **out, struct dl_error *err) {
  if (!sc || !out) return dl_error_set(err, DL_ERR_ARG, "dl_sim_create: NULL argument");
  if (sc->grains_from) /* the run layer loads a branch's source (dl_sim_create, src/run.c) */
    return dl_error_set(err, DL_ERR_ARG, "dl_sim_create: grains.from is the run layer's (src/run.c)");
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
      dl__sim_place(s, q, g->x[k], g->y[k], g->r[k], g->vx[k], g->vy[k], g->omega[k]);
    }
    free(byid);
    s->state.inserted = g->n;
  }
  if (sc->deposit) {
    s->state.stage = DL_STAGE_DEPOSIT;
  } else if (sc->relax_steps > 0) {
    s->state.stage = DL_STAGE_RELAX;
  } else {
    s->state.stage = DL_STAGE_CYCLE;
  }
  s->state.stage_step = 0;
  s->state.cycle_step0 = 0;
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

/* ---------------------------------------------------------------- accessors ----- */
int64_t dl_sim_step(const struct dl_sim *s) { return s->state.step; }
double dl_sim_time(const struct dl_sim *s) { return (double)s->state.step * s->scene.dt; }

long dl_sim_ngrains(const struct dl_sim *s) { return s->state.n; }
const struct dl_scene *dl_sim_scene(const struct dl_sim *s) { return &s->scene; }

static void dl__get2(const struct dl_sim *s, const double *a, const double *b, double *out) {
  for (long k = 0; k < s->state.n; k++) {
    out[2 * s->state.id[k]] = a[k];
    out[2 * s->state.id[k] + 1] = b[k];
  }
}
static void dl__get1(const struct dl_sim *s, const double *a, double *out) {
  for (long k = 0; k < s->state.n; k++) out[s->state.id[k]] = a[k];
}
void dl_sim_get_positions(const struct dl_sim *s, double *xy) {
  dl__get2(s, s->state.x, s->state.y, xy);
}
void dl_sim_get_velocities(const struct dl_sim *s, double *v) {
  dl__get2(s, s->state.vx, s->state.vy, v);
}
void dl_sim_get_forces(const struct dl_sim *s, double *f) {
  dl__get2(s, s->state.fx, s->state.fy, f);
}
void dl_sim_get_omegas(const struct dl_sim *s, double *w) { dl__get1(s, s->state.w, w); }
void dl_sim_get_radii(const struct dl_sim *s, double *r) { dl__get1(s, s->derived.r, r); }
void dl_sim_get_rest_radii(const struct dl_sim *s, double *r) { dl__get1(s, s->state.r0, r); }
void dl_sim_get_torques(const struct dl_sim *s, double *t) { dl__get1(s, s->state.tq, t); }
