/* protocol.c — the protocol: deposition (grains rained in by batches just above the free
 * surface, with drag, until they settle), relaxation, and the thermal cycles with their
 * dilation schedule (docs/model.md §3). It is a small state machine advanced between steps;
 * its decisions depend only on saved state (step, stage, stage_step, cycle_step0,
 * inserted, the generator), so a resumed run takes the same decisions at the same steps.
 * dl_sim_advance alternates protocol events with batches of steps (integrator.c) that
 * stop short of the next event. */
#include <gsl/gsl_rng.h>
#include <math.h>

#include "dilation.h"
#include "force.h"
#include "integrator.h"
#include "protocol.h"
#include "sim.h"

/* Deposition checks run every this many steps (a fixed schedule: deterministic). */
#define DL_DEPOSIT_CHECK 200

/* ---------------------------------------------------------------- dilation ------ */
void dl__factor_at(const struct dl_sim *s, int64_t step, struct dl__fac *f) {
  const struct dl_scene *sc = &s->scene;
  if ((sc->effects & DL_EFFECT_DILATION) && s->state.stage == DL_STAGE_CYCLE) {
    int64_t k = (step - s->state.cycle_step0) % sc->steps_per_cycle;
    dl_dilation_factor(k, sc->steps_per_cycle, sc->amplitude, sc->dt, &f->s, &f->sdot);
  } else {
    f->s = 1.0;
    f->sdot = 0.0;
  }
  f->inv_s = 1.0 / f->s;
}

void dl__update_factor(struct dl_sim *s) {
  struct dl__fac f;
  dl__factor_at(s, s->state.step, &f);
  s->derived.s = f.s;
  s->derived.inv_s = f.inv_s;
  s->derived.sdot = f.sdot;
}

/* Rest radius of the rained-in grain `id` (drawn at set-up, see dl__draw_radii in sim.c). */
static double dl__pending_radius(const struct dl_sim *s, long id) {
  return s->derived.pending_r0[id];
}

/* ---------------------------------------------------------------- deposition ---- */
static double dl__max_speed2(const struct dl_sim *s) {
  double m = 0.0;
  for (long k = 0; k < s->state.n; k++) {
    double v2 = s->state.vx[k] * s->state.vx[k] + s->state.vy[k] * s->state.vy[k];
    if (v2 > m) m = v2;
  }
  return m;
}

static double dl__ke(const struct dl_sim *s) {
  double e = 0.0;
  for (long k = 0; k < s->state.n; k++) {
    double I = 0.5 * s->state.m[k] * s->state.r0[k] * s->state.r0[k];
    e += 0.5 * s->state.m[k] * (s->state.vx[k] * s->state.vx[k] + s->state.vy[k] * s->state.vy[k]) +
         0.5 * I * s->state.w[k] * s->state.w[k];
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
  for (long k = 0; k < s->state.n; k++)
    if (s->state.y[k] + s->derived.r[k] > top) top = s->state.y[k] + s->derived.r[k];
  long ncol = (long)floor(L / (1.25 * dmax));
  if (ncol < 1) ncol = 1;
  const double sx = L / (double)ncol;
  long count = sc->batch;
  if (count > s->derived.n_total - s->state.inserted)
    count = s->derived.n_total - s->state.inserted;
  const double v0 = dl__fall_speed(s);
  for (long q = 0; q < count; q++) {
    long id = s->state.inserted + q;
    double r0 = dl__pending_radius(s, id);
    long row = q / ncol, col = q % ncol;
    double slack = 0.5 * (sx - 2.0 * r0);
    double x = (col + 0.5) * sx + slack * (2.0 * gsl_rng_uniform(s->state.rng) - 1.0) * 0.8;
    double y = top + dmax + row * 1.25 * dmax + 0.1 * dmax * gsl_rng_uniform(s->state.rng);
    dl__sim_place(s, id, x, y, r0, 0.0, -v0, 0.0);
    s->derived.r[s->state.n - 1] = r0 * s->derived.s;
    s->derived.inv_m[s->state.n - 1] = 1.0 / s->state.m[s->state.n - 1];
    s->derived.inv_I[s->state.n - 1] = 1.0 / (0.5 * s->state.m[s->state.n - 1] * r0 * r0);
    s->derived.slot[id] = s->state.n - 1;
    if (r0 > s->derived.rmax0) s->derived.rmax0 = r0;
  }
  s->state.inserted += count;
  s->state.batch_step = s->state.step;
  return dl__neighbor_build(s, err);
}

/* Protocol decisions between steps; only at fixed step numbers, from saved state. */
static enum dl_status dl__protocol(struct dl_sim *s, struct dl_error *err) {
  const struct dl_scene *sc = &s->scene;
  if (s->state.stage == DL_STAGE_DEPOSIT) {
    int64_t since = s->state.step - s->state.stage_step;
    if (since % DL_DEPOSIT_CHECK != 0) return DL_OK;
    if (s->state.inserted < s->derived.n_total) {
      double v0 = dl__fall_speed(s);
      if (s->state.n == 0 || dl__max_speed2(s) < 0.04 * v0 * v0) return dl__insert_batch(s, err);
    } else {
      double mgd = sc->density * M_PI * 0.25 * sc->diameter * sc->diameter *
                   (sc->gravity > 0 ? sc->gravity : 1.0) * sc->diameter;
      if (dl__ke(s) < sc->settle_ke * mgd * (double)(s->state.n > 0 ? s->state.n : 1)) {
        s->state.stage = sc->relax_steps > 0 ? DL_STAGE_RELAX : DL_STAGE_CYCLE;
        s->state.stage_step = s->state.step;
        s->state.cycle_step0 = s->state.step;
        return DL_OK;
      }
    }
    if (since > sc->max_steps)
      return dl_error_set(err, DL_ERR_UNSTABLE,
                          "deposition did not settle within deposition.max_steps = %ld steps "
                          "(step %lld, %ld of %ld grains inserted)",
                          sc->max_steps, (long long)s->state.step, s->state.inserted,
                          s->derived.n_total);
  } else if (s->state.stage == DL_STAGE_RELAX) {
    if (s->state.step - s->state.stage_step >= sc->relax_steps) {
      s->state.stage = DL_STAGE_CYCLE;
      s->state.stage_step = s->state.step;
      s->state.cycle_step0 = s->state.step;
    }
  }
  return DL_OK;
}

/* ---------------------------------------------------------------- stages -------- */
int dl__drag_on(const struct dl_sim *s) {
  return s->state.stage == DL_STAGE_DEPOSIT && (s->scene.effects & DL_EFFECT_DRAG);
}

/* Steps to the next protocol event (the protocol does nothing before it). */
static int64_t dl__steps_to_event(const struct dl_sim *s) {
  if (s->state.stage == DL_STAGE_CYCLE)
    return (int64_t)s->scene.cycles * s->scene.steps_per_cycle -
           (s->state.step - s->state.cycle_step0);
  return dl_sim_steps_to_cycle_end(s);
}

int64_t dl_sim_steps_to_cycle_end(const struct dl_sim *s) {
  if (s->state.stage == DL_STAGE_CYCLE) {
    int64_t S = s->scene.steps_per_cycle;
    return S - (s->state.step - s->state.cycle_step0) % S;
  }
  if (s->state.stage == DL_STAGE_DEPOSIT)
    return DL_DEPOSIT_CHECK - (s->state.step - s->state.stage_step) % DL_DEPOSIT_CHECK;
  if (s->state.stage == DL_STAGE_RELAX)
    return s->scene.relax_steps - (s->state.step - s->state.stage_step);
  return 0;
}

static int dl__done(const struct dl_sim *s) {
  return s->state.stage == DL_STAGE_CYCLE &&
         s->state.step - s->state.cycle_step0 >=
             (int64_t)s->scene.cycles * s->scene.steps_per_cycle;
}

/* The protocol reads velocities only while depositing: elsewhere consecutive steps
 * fuse their half kicks, also across batches. Every return leaves a complete state. */
enum dl_status dl_sim_advance(struct dl_sim *s, int64_t nsteps, struct dl_error *err) {
  enum dl_status st = DL_OK;
  int64_t it = 0;
  while (it < nsteps) {
    if (s->state.stage == DL_STAGE_DEPOSIT) dl__flush_kick(s);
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

/* ---------------------------------------------------------------- accessors ----- */
int dl_sim_stage(const struct dl_sim *s) { return dl__done(s) ? DL_STAGE_DONE : s->state.stage; }
const char *dl_sim_stage_name(int stage) {
  static const char *nm[] = {"deposit", "relax", "cycle", "done"};
  return stage >= 0 && stage <= 3 ? nm[stage] : "?";
}
long dl_sim_cycle(const struct dl_sim *s) {
  if (s->state.stage != DL_STAGE_CYCLE) return 0;
  return (long)((s->state.step - s->state.cycle_step0) / s->scene.steps_per_cycle);
}
double dl_sim_phase(const struct dl_sim *s) {
  if (s->state.stage != DL_STAGE_CYCLE) return 0.0;
  int64_t S = s->scene.steps_per_cycle;
  return (double)((s->state.step - s->state.cycle_step0) % S) / (double)S;
}
