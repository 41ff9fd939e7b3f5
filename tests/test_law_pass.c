/* test_law_pass.c — the law of src/contact_law.h is the library's law, bit for bit.
 *
 * For random contacts — two or three grains of random radii in a container of random
 * width, overlapping each other and the floor and side walls by random amounts (some
 * pairs of the list out of contact), with random velocities, spins and springs (below
 * and beyond the Coulomb cap), a random dilation factor and rate — under every
 * combination of the effects the force kernels read (normal damping, clamp, dilation,
 * friction, wall friction, the slip rules "cut" and "never", the tangential stiffness
 * "constant" and "reff"):
 *   * one force pass of the library (the kernel variant the scene selects, on every
 *     instruction-set path this CPU has) gives every grain the force and torque that the
 *     test composes from contact_law.h's functions alone — geometry, normal law (walls:
 *     ÷ r_eff; pairs: × 1/r_eff), tangential law, force and torque on the bodies —
 *     summed in the pass's documented order (body force, walls floor/left/right, the
 *     block's pairs in list order, then the cross-block pairs in pair order), and leaves
 *     every spring as the law advanced it: the same bits (memcmp);
 *   * the observables take the same law: dl_sim_stats' elastic energy (at v(n)),
 *     dl_sim_energy's spring energies (at v(n−½)), the contact network (output.contacts:
 *     n, F_n, F_t, force, contact point, sliding flag) and, over one step of
 *     dl_sim_energy_advance, the energy budget's powers (drive, damping, tangential on
 *     pairs and walls, and under "reff" the tangential springs' drive) equal the law's,
 *     bit for bit;
 *   * the comparison is sharp: the pairs' force computed with the walls' form of the
 *     damping term (÷ r_eff instead of × 1/r_eff) differs from the pass's in some trial
 *     (and equals it without damping), the other slip rule leaves other springs, and the
 *     other k_t scaling other forces. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "contacts.h"
#include "dilato/dilato.h"
#include "dl_test.h"
#include "force.h"
#include "integrator.h"
#include "isa.h"
#include "physics_util.h"
#include "sim.h"

#define NG 3         /* grains at most */
#define TRIALS 24    /* random states per combination of effects */
#define NCOMBO 128   /* damping, clamp, dilation, friction, wall friction, "never", "reff" */
#define SLIDE_TOL 1e-12 /* contacts.c's sliding tolerance (docs/series.md) */

/* ------------------------------------------------------------------ random numbers */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static double urand(void) { /* uniform in [0, 1), splitmix64 */
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return (double)(z >> 11) * 0x1.0p-53;
}
static double urange(double a, double b) { return a + (b - a) * urand(); }

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* the effects of combination c */
struct fx {
  int damp, clamp, dil, fric, wfric, never, reff;
};
static struct fx combo(int c) {
  return (struct fx){c & 1, (c >> 1) & 1, (c >> 2) & 1, (c >> 3) & 1, (c >> 4) & 1, (c >> 5) & 1, (c >> 6) & 1};
}

/* ------------------------------------------------------------------ the scene */
/* A random configuration of n grains, built as a chain from the lower left: grain 0 near
 * the floor and the left wall, each next one at a random angle from the previous one at
 * a random gap (−0.019 … 0.012: overlapping or not), kept inside the container; a chain
 * pushed back from the right wall into an overlap beyond 0.019 d is drawn again. */
static struct dl_sim *make_sim(const struct fx *e, long n, struct dl_scene *sc) {
  char text[2048];
  const double L = urange(2.45, 2.9); /* the scene needs L > 2 x the largest diameter, 2.4 */
  snprintf(text, sizeof text,
           "effects = [\"gravity\"%s%s%s%s];\n"
           "gravity = 9.81;\n"
           "container = { width = %.17g; };\n"
           "grains = { count = %ld; };\n"
           "contact = { clamp_normal = %s; slip = \"%s\"; kt_scaling = \"%s\"; };\n"
           "cycling = { amplitude = 1e-2; steps_per_cycle = 200; cycles = 50; };\n",
           e->damp ? ", \"normal_damping\"" : "", e->fric ? ", \"friction\"" : "",
           e->wfric ? ", \"wall_friction\"" : "", e->dil ? ", \"dilation\"" : "", L, n,
           e->clamp ? "true" : "false", e->never ? "never" : "cut", e->reff ? "reff" : "constant");
  pu_scene(text, n, sc);
  double x[NG], y[NG], r[NG];
  for (int ok = 0; !ok;) { /* until no two grains overlap by more than 0.019 d */
    for (long k = 0; k < n; k++) r[k] = urange(0.4, 0.6);
    x[0] = urand() < 0.6 ? r[0] - urange(0.0, 0.019) : r[0] + urange(0.0, 0.3);
    y[0] = urand() < 0.7 ? r[0] - urange(0.0, 0.019) : r[0] + urange(0.0, 0.2);
    for (long k = 1; k < n; k++) {
      const double th = urange(-1.2, 1.2), gap = urange(-0.019, 0.012);
      const double dist = r[k - 1] + r[k] + gap;
      x[k] = x[k - 1] + dist * cos(th);
      y[k] = y[k - 1] + dist * sin(th);
      if (y[k] < r[k] - 0.019) y[k] = r[k] - urange(0.0, 0.019);
      if (x[k] > L - r[k] + 0.019) x[k] = L - r[k] + urange(0.0, 0.019);
    }
    ok = 1;
    for (long i = 0; i < n; i++)
      for (long j = i + 1; j < n; j++) ok &= hypot(x[j] - x[i], y[j] - y[i]) > r[i] + r[j] - 0.019;
  }
  for (long k = 0; k < n; k++)
    pu_grain(sc, k, x[k], y[k], r[k], urange(-0.5, 0.5), urange(-0.5, 0.5), urange(-3.0, 3.0));
  return pu_create(sc);
}

/* A spring: zero (a new contact) one time in ten, else up to about twice the cap of a
 * typical contact (μ F_n / k_t ≈ 5e-3), of either sign. */
static double random_spring(void) { return urand() < 0.1 ? 0.0 : urange(-1e-2, 1e-2); }

/* ------------------------------------------------------------------ the law's pass */
/* The force pass composed from contact_law.h: every grain's (fx, fy, τ) from the body
 * forces `start` on, in the pass's order, and the springs as the law leaves them.
 * reff_div: the pairs' damping term in the walls' form (the sharpness check). */
struct law_out {
  double f[NG][3];
  double zeta[NG * NG], zw[3 * NG];
};

static void law_pass(const struct dl_sim *s, const struct fx *e, const struct dl__fac *fc,
                     const double (*start)[3], int reff_div, struct law_out *o) {
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const long n = g->n;
  const int damp = e->damp, clamp = e->clamp, dil = e->dil, fric = e->fric, wfric = e->wfric;
  const int cut = !e->never;
  const double kn2R = dl_law_kn2R(s->scene.kn, 0.5 * s->scene.diameter);
  const double etaR2 = dl_law_etaR2(s->scene.eta, 0.5 * s->scene.diameter);
  const double kt = s->scene.kt, mu = s->scene.mu, muw = s->scene.wall_friction, dt = s->scene.dt;
  const double kt2R = dl_law_kt2R(kt, 0.5 * s->scene.diameter);
  const double L = s->scene.width;
  if (fric) memcpy(o->zeta, g->zeta, (size_t)g->npair * sizeof *o->zeta); /* no spring array without friction */
  memcpy(o->zw, g->zw, 3 * (size_t)n * sizeof *o->zw);
  for (long k = 0; k < n; k++)
    for (int a = 0; a < 3; a++) o->f[k][a] = start[k][a];
  /* walls of the grains of the wall list: floor, left, right */
  for (long q = s->nbr.wstart[0]; q < s->nbr.wstart[DL_NBLOCK]; q++) {
    const long k = s->nbr.wl[q];
    const double r = dv->r[k], rdot = dil ? dl_law_wall_growth(g->r0[k], fc->sdot) : 0.0;
    for (int w = DL_LAW_FLOOR; w <= DL_LAW_RIGHT; w++) {
      const double d = dl_law_wall_overlap(w, g->x[k], g->y[k], r, L);
      if (d > 0.0) {
        const double fn = dl_law_normal(kn2R, etaR2, r, d, dl_law_wall_normal_rate(w, g->vx[k], g->vy[k], rdot),
                                        damp, clamp);
        double ft = 0.0;
        if (wfric)
          ft = dl_law_tangential(dl_law_tangential_stiffness(kt, kt2R, r, e->reff), muw, fn, &o->zw[3 * k + w],
                                 dl_law_wall_tangential_velocity(w, g->vx[k], g->vy[k], g->w[k], r), dt, cut);
        dl_law_wall_add(w, fn, ft, r, &o->f[k][0], &o->f[k][1], &o->f[k][2], wfric);
      } else if (wfric) {
        o->zw[3 * k + w] = 0.0;
      }
    }
  }
  /* every candidate pair's row (force on j, torques on i and j; +0 out of contact) */
  double row[NG * NG][4];
  for (long p = 0; p < g->npair; p++) {
    const long i = g->pi[p], j = g->pj[p];
    const double ri = dil ? g->r0[i] * fc->s : dv->r[i], rj = dil ? g->r0[j] * fc->s : dv->r[j];
    double nx, ny, delta;
    const int in = dl_law_pair_geometry(g->x[j] - g->x[i], g->y[j] - g->y[i], ri + rj, &nx, &ny, &delta);
    const double dvx = g->vx[j] - g->vx[i], dvy = g->vy[j] - g->vy[i];
    const double ddelta =
        damp ? dl_law_pair_normal_rate(dvx, dvy, nx, ny, g->r0[i], g->r0[j], fc->sdot, dil) : 0.0;
    const double r0eff = dl_law_reff(g->r0[i], g->r0[j]), ir0eff = dl_law_inv_reff(g->r0[i], g->r0[j]);
    const double fn =
        reff_div ? dl_law_normal(kn2R, etaR2, dl_law_pair_reff(r0eff, fc->s), delta, ddelta, damp, clamp)
                 : dl_law_pair_normal(kn2R, etaR2, r0eff, ir0eff, fc->s, fc->inv_s, delta, ddelta, damp, clamp);
    double ft = 0.0;
    if (fric) {
      double z = o->zeta[p];
      ft = dl_law_tangential(dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(r0eff, fc->s), e->reff), mu, fn, &z,
                             dl_law_pair_tangential_velocity(dvx, dvy, nx, ny, g->w[i], ri, g->w[j], rj), dt, cut);
      o->zeta[p] = in ? z : 0.0;
    }
    double fx, fy;
    dl_law_pair_force(fn, ft, nx, ny, &fx, &fy, fric);
    row[p][0] = in ? fx : 0.0;
    row[p][1] = in ? fy : 0.0;
    row[p][2] = fric && in ? dl_law_pair_torque(ri, ft) : 0.0;
    row[p][3] = fric && in ? dl_law_pair_torque(rj, ft) : 0.0;
  }
  /* the block's pairs in list order (i gets −f and τ_i, j in the same block +f and τ_j),
   * then the cross-block pairs' share of j in pair order */
  for (long p = 0; p < g->npair; p++) {
    const long i = g->pi[p], j = g->pj[p];
    o->f[i][0] += -row[p][0];
    o->f[i][1] += -row[p][1];
    o->f[i][2] += row[p][2];
    if (s->nbr.cslot[p] < 0) {
      o->f[j][0] += row[p][0];
      o->f[j][1] += row[p][1];
      o->f[j][2] += row[p][3];
    }
  }
  for (long p = 0; p < g->npair; p++) {
    if (s->nbr.cslot[p] < 0) continue;
    const long j = g->pj[p];
    o->f[j][0] += row[p][0];
    o->f[j][1] += row[p][1];
    o->f[j][2] += row[p][3];
  }
}

/* One force pass of the library on instruction-set path isa, from the springs z0, zw0. */
static void lib_pass(struct dl_sim *s, int isa, const struct dl__fac *fc, const double *z0,
                     const double *zw0) {
  dl__force_fn gf, pf;
  dl__force_select(dl__force_flags(s), isa, &gf, &pf);
  if (s->state.zeta) memcpy(s->state.zeta, z0, (size_t)s->state.npair * sizeof *z0);
  memcpy(s->state.zw, zw0, 3 * (size_t)s->state.n * sizeof *zw0);
  dl__body_init(s, 0, s->state.n, 0);
  for (int b = 0; b < DL_NBLOCK; b++) {
    gf(s, b, fc);
    pf(s, b, fc);
  }
  dl__force_cross(s);
}

/* ------------------------------------------------------------------ the law's observables */
/* The tangential stiffness of pair p and of grain k's walls, from the scene (k_t, or
 * 2 k_t r_eff / R with r_eff = r0_eff s and r), and its rate. */
static int law_reff(const struct dl_sim *s) { return (s->scene.effects & DL_EFFECT_KT_REFF) != 0; }
static double law_kt2R(const struct dl_sim *s) { return dl_law_kt2R(s->scene.kt, 0.5 * s->scene.diameter); }
static double law_kt_pair(const struct dl_sim *s, long p) {
  const struct dl__state *g = &s->state;
  return dl_law_tangential_stiffness(s->scene.kt, law_kt2R(s),
                                     dl_law_pair_reff(dl_law_reff(g->r0[g->pi[p]], g->r0[g->pj[p]]), s->derived.s),
                                     law_reff(s));
}
static double law_kt_wall(const struct dl_sim *s, long k) {
  return dl_law_tangential_stiffness(s->scene.kt, law_kt2R(s), s->derived.r[k], law_reff(s));
}
/* The normal force and the standing spring's force of pair p and of wall w of grain k, by
 * the law, at the velocities (vx, vy) (the state's v(n) or v(n−½)); the normal rates with
 * the growth always added (the observables' convention). */
static int law_pair(const struct dl_sim *s, long p, const double *vx, const double *vy, double *nx,
                    double *ny, double *delta, double *fn, double *ft) {
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const long i = g->pi[p], j = g->pj[p];
  if (!dl_law_pair_geometry(g->x[j] - g->x[i], g->y[j] - g->y[i], dv->r[i] + dv->r[j], nx, ny, delta)) return 0;
  const int damp = (s->scene.effects & DL_EFFECT_NORMAL_DAMPING) != 0, clamp = (s->scene.effects & DL_EFFECT_CLAMP) != 0;
  const double dd = dl_law_pair_normal_rate(vx[j] - vx[i], vy[j] - vy[i], *nx, *ny, g->r0[i], g->r0[j], dv->sdot, 1);
  *fn = dl_law_pair_normal(dv->kn2R, dv->etaR2, dl_law_reff(g->r0[i], g->r0[j]), dl_law_inv_reff(g->r0[i], g->r0[j]),
                           dv->s, dv->inv_s, *delta, dd, damp, clamp);
  *ft = (s->scene.effects & DL_EFFECT_FRICTION) ? dl_law_tangential_force(law_kt_pair(s, p), dv->mu, *fn, g->zeta[p])
                                                 : 0.0;
  return 1;
}
static int law_wall(const struct dl_sim *s, long k, int w, const double *vx, const double *vy, double *delta,
                    double *fn, double *ft) {
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  *delta = dl_law_wall_overlap(w, g->x[k], g->y[k], dv->r[k], s->scene.width);
  if (!(*delta > 0.0)) return 0;
  const int damp = (s->scene.effects & DL_EFFECT_NORMAL_DAMPING) != 0, clamp = (s->scene.effects & DL_EFFECT_CLAMP) != 0;
  *fn = dl_law_normal(dv->kn2R, dv->etaR2, dv->r[k], *delta,
                      dl_law_wall_normal_rate(w, vx[k], vy[k], dl_law_wall_growth(g->r0[k], dv->sdot)), damp, clamp);
  *ft = (s->scene.effects & DL_EFFECT_WALL_FRICTION)
            ? dl_law_tangential_force(law_kt_wall(s, k), dv->muw, *fn, g->zw[3 * k + w])
            : 0.0;
  return 1;
}

/* The half-step velocities v(n−½) = v(n) − (dt/2) F(n)/m the observables reconstruct. */
static void half_step(const struct dl_sim *s, double hdt, double *vx, double *vy) {
  for (long k = 0; k < s->state.n; k++) {
    vx[k] = s->state.vx[k] - hdt * s->state.fx[k] * s->derived.inv_m[k];
    vy[k] = s->state.vy[k] - hdt * s->state.fy[k] * s->derived.inv_m[k];
  }
}

/* dl_sim_stats' elastic energy by the law, in its order (grains: walls; then pairs). */
static double law_pe_elastic(const struct dl_sim *s) {
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const int fric = (s->scene.effects & DL_EFFECT_FRICTION) != 0, wf = (s->scene.effects & DL_EFFECT_WALL_FRICTION) != 0;
  double pe = 0.0, nx, ny, delta, fn, ft;
  for (long k = 0; k < g->n; k++)
    for (int w = DL_LAW_FLOOR; w <= DL_LAW_RIGHT; w++)
      if (law_wall(s, k, w, g->vx, g->vy, &delta, &fn, &ft)) {
        pe += dl_law_normal_energy(dl_law_stiffness(dv->kn2R, dv->r[k]), delta);
        if (wf) pe += dl_law_tangential_energy(law_kt_wall(s, k), ft);
      }
  for (long p = 0; p < g->npair; p++)
    if (law_pair(s, p, g->vx, g->vy, &nx, &ny, &delta, &fn, &ft)) {
      const double reff = dl_law_pair_reff(dl_law_reff(g->r0[g->pi[p]], g->r0[g->pj[p]]), dv->s);
      pe += dl_law_normal_energy(dl_law_stiffness(dv->kn2R, reff), delta);
      if (fric) pe += dl_law_tangential_energy(law_kt_pair(s, p), ft);
    }
  return pe;
}

/* The energy budget's powers and spring energies by the law (docs/analysis.md, "The
 * energy budget"), in its order (pairs in list order, then every grain's walls). */
struct law_budget {
  double drive, damp, tpair, twall, tdpair, tdwall, un, utpair, utwall;
};
static void law_budget(const struct dl_sim *s, struct law_budget *b) {
  memset(b, 0, sizeof *b);
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const int fric = (s->scene.effects & DL_EFFECT_FRICTION) != 0, wf = (s->scene.effects & DL_EFFECT_WALL_FRICTION) != 0;
  double hx[NG], hy[NG], nx, ny, delta, fn, ft;
  half_step(s, dv->hdt, hx, hy);
  for (long p = 0; p < g->npair; p++) {
    if (!law_pair(s, p, hx, hy, &nx, &ny, &delta, &fn, &ft)) continue;
    const long i = g->pi[p], j = g->pj[p];
    const double r0eff = dl_law_reff(g->r0[i], g->r0[j]);
    const double gdot = dl_law_pair_growth(g->r0[i], g->r0[j], dv->sdot);
    const double dvx = g->vx[j] - g->vx[i], dvy = g->vy[j] - g->vy[i];
    const double k = dl_law_stiffness(dv->kn2R, dl_law_pair_reff(r0eff, dv->s));
    b->drive += dl_law_drive_power(fn, gdot, dl_law_stiffness_rate(dv->kn2R, r0eff, dv->sdot), delta);
    b->damp += dl_law_damping_rate(fn, k, delta, dl_law_pair_normal_rate(dvx, dvy, nx, ny, g->r0[i], g->r0[j], dv->sdot, 1));
    b->un += dl_law_normal_energy(k, delta);
    if (fric) {
      b->tpair += ft * dl_law_pair_tangential_velocity(dvx, dvy, nx, ny, g->w[i], dv->r[i], g->w[j], dv->r[j]);
      if (law_reff(s)) { /* ½ k̇_t ζ_el², into the drive and its own sum */
        const double pt = dl_law_tangential_drive_power(
            dl_law_tangential_stiffness_rate(law_kt2R(s), r0eff, dv->sdot, 1), law_kt_pair(s, p), ft);
        b->drive += pt;
        b->tdpair += pt;
      }
      b->utpair += dl_law_tangential_energy(law_kt_pair(s, p), ft);
    }
  }
  for (long q = 0; q < g->n; q++)
    for (int w = DL_LAW_FLOOR; w <= DL_LAW_RIGHT; w++) {
      if (!law_wall(s, q, w, hx, hy, &delta, &fn, &ft)) continue;
      const double gdot = dl_law_wall_growth(g->r0[q], dv->sdot), k = dl_law_stiffness(dv->kn2R, dv->r[q]);
      b->drive += dl_law_drive_power(fn, gdot, dl_law_stiffness_rate(dv->kn2R, g->r0[q], dv->sdot), delta);
      b->damp += dl_law_damping_rate(fn, k, delta, dl_law_wall_normal_rate(w, g->vx[q], g->vy[q], gdot));
      b->un += dl_law_normal_energy(k, delta);
      if (wf) {
        b->twall += ft * dl_law_wall_tangential_velocity(w, g->vx[q], g->vy[q], g->w[q], dv->r[q]);
        if (law_reff(s)) {
          const double pt = dl_law_tangential_drive_power(
              dl_law_tangential_stiffness_rate(law_kt2R(s), g->r0[q], dv->sdot, 1), law_kt_wall(s, q), ft);
          b->drive += pt;
          b->tdwall += pt;
        }
        b->utwall += dl_law_tangential_energy(law_kt_wall(s, q), ft);
      }
    }
}

/* The contact network by the law (docs/series.md "Contacts": the force on i, n from i to
 * j or the wall, t = (−n_y, n_x), F_n at v(n−½) of the force pass's variant). */
static int contact_cmp(const void *a, const void *b) {
  const struct dl_series_contact *x = a, *y = b;
  if (x->i != y->i) return x->i < y->i ? -1 : 1;
  return (x->j > y->j) - (x->j < y->j);
}
static int32_t law_sliding(int fric, double mu, double fn, double ft) {
  const double cap = dl_law_coulomb_cap(mu, fn);
  return fric && cap > 0.0 && fabs(ft) >= cap * (1.0 - SLIDE_TOL);
}
static long law_network(const struct dl_sim *s, const struct fx *e, struct dl_series_contact *c) {
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const int damp = e->damp, clamp = e->clamp, dil = e->dil, fric = e->fric, wfric = e->wfric;
  double hx[NG], hy[NG];
  half_step(s, g->step > 0 ? dv->hdt : 0.0, hx, hy);
  long m = 0;
  for (long p = 0; p < g->npair; p++) {
    const long a = g->pi[p], b = g->pj[p];
    const double ra = dil ? g->r0[a] * dv->s : dv->r[a], rb = dil ? g->r0[b] * dv->s : dv->r[b];
    double nx, ny, delta;
    if (!dl_law_pair_geometry(g->x[b] - g->x[a], g->y[b] - g->y[a], ra + rb, &nx, &ny, &delta)) continue;
    const double dd =
        damp ? dl_law_pair_normal_rate(hx[b] - hx[a], hy[b] - hy[a], nx, ny, g->r0[a], g->r0[b], dv->sdot, dil)
             : 0.0;
    const double fn = dl_law_pair_normal(dv->kn2R, dv->etaR2, dl_law_reff(g->r0[a], g->r0[b]),
                                         dl_law_inv_reff(g->r0[a], g->r0[b]), dv->s, dv->inv_s, delta, dd, damp, clamp);
    const double ft = fric ? dl_law_tangential_force(law_kt_pair(s, p), dv->mu, fn, g->zeta[p]) : 0.0;
    double fx, fy;
    dl_law_pair_force(fn, ft, nx, ny, &fx, &fy, fric);
    const int af = g->id[a] < g->id[b];
    const long i = af ? a : b;
    const double ri = af ? ra : rb, sg = af ? 1.0 : -1.0;
    struct dl_series_contact *q = &c[m++];
    memset(q, 0, sizeof *q);
    q->i = g->id[i];
    q->j = g->id[af ? b : a];
    q->fx = af ? -fx : fx;
    q->fy = af ? -fy : fy;
    q->fn = fn;
    q->ft = -ft;
    q->cx = g->x[i] + dl_law_contact_arm(ri, delta) * (sg * nx);
    q->cy = g->y[i] + dl_law_contact_arm(ri, delta) * (sg * ny);
    q->sliding = law_sliding(fric, dv->mu, fn, q->ft);
  }
  for (long w = s->nbr.wstart[0]; w < s->nbr.wstart[DL_NBLOCK]; w++) {
    const long k = s->nbr.wl[w];
    const double r = dv->r[k], rdot = dil ? dl_law_wall_growth(g->r0[k], dv->sdot) : 0.0;
    for (int wall = DL_LAW_FLOOR; wall <= DL_LAW_RIGHT; wall++) {
      const double d = dl_law_wall_overlap(wall, g->x[k], g->y[k], r, s->scene.width);
      if (!(d > 0.0)) continue;
      const double fn = dl_law_normal(dv->kn2R, dv->etaR2, r, d, dl_law_wall_normal_rate(wall, hx[k], hy[k], rdot), damp,
                                      clamp);
      const double ft = wfric ? dl_law_tangential_force(law_kt_wall(s, k), dv->muw, fn, g->zw[3 * k + wall]) : 0.0;
      struct dl_series_contact *q = &c[m++];
      memset(q, 0, sizeof *q);
      q->i = g->id[k];
      q->j = wall == DL_LAW_FLOOR ? DL_CONTACT_FLOOR : wall == DL_LAW_LEFT ? DL_CONTACT_LEFT : DL_CONTACT_RIGHT;
      q->fn = fn;
      dl_law_wall_force(wall, fn, ft, &q->fx, &q->fy);
      q->ft = wall == DL_LAW_LEFT ? -ft : ft;
      q->cx = wall == DL_LAW_FLOOR ? g->x[k] : wall == DL_LAW_LEFT ? 0.0 : s->scene.width;
      q->cy = wall == DL_LAW_FLOOR ? 0.0 : g->y[k];
      q->sliding = law_sliding(wfric, dv->muw, fn, q->ft);
    }
  }
  qsort(c, (size_t)m, sizeof *c, contact_cmp);
  return m;
}

/* ------------------------------------------------------------------ the trials */
static long n_pair_contacts, n_wall_contacts, n_sliding, n_isa_runs;
static long n_div_differs, n_div_checked, n_rule_differs, n_kt_differs, n_tdrive;

static int isa_supported(int isa) {
#if DL_ISA_DISPATCH
  __builtin_cpu_init();
  if (isa == DL_ISA_AVX2) return __builtin_cpu_supports("avx2");
  if (isa == DL_ISA_AVX512)
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512cd");
  return isa == DL_ISA_BASE;
#else
  return isa == DL_ISA_BASE;
#endif
}

static void trial(int c) {
  const struct fx e = combo(c);
  struct dl_scene sc;
  const long n = urand() < 0.25 ? 2 : 3;
  struct dl_sim *s = make_sim(&e, n, &sc);
  struct dl__state *g = &s->state;
  struct dl__derived *dv = &s->derived;
  /* the dilation factor and rate of a step (as the protocol would set them) */
  struct dl__fac fc = {1.0, 1.0, 0.0};
  if (e.dil) {
    fc.s = 1.0 + urange(0.0, 1e-2);
    fc.inv_s = 1.0 / fc.s;
    fc.sdot = urange(-0.5, 0.5);
    for (long k = 0; k < g->n; k++) dv->r[k] = g->r0[k] * fc.s;
  }
  dv->s = fc.s, dv->inv_s = fc.inv_s, dv->sdot = fc.sdot;
  /* random springs, also on listed pairs out of contact (the pass clears those) */
  DL_CHECK(g->npair <= NG * NG && (g->zeta != NULL) == e.fric);
  double z0[NG * NG], zw0[3 * NG];
  for (long p = 0; p < g->npair; p++) z0[p] = e.fric ? (g->zeta[p] = random_spring()) : 0.0;
  for (long k = 0; k < 3 * g->n; k++) zw0[k] = g->zw[k] = e.wfric ? random_spring() : 0.0;

  /* the body forces the pass starts from */
  double start[NG][3];
  dl__body_init(s, 0, g->n, 0);
  for (long k = 0; k < g->n; k++)
    for (int a = 0; a < 3; a++) start[k][a] = s->scratch.f4[k][a];
  struct law_out want, div, other;
  law_pass(s, &e, &fc, (const double(*)[3])start, 0, &want);
  law_pass(s, &e, &fc, (const double(*)[3])start, 1, &div);
  struct fx eo = e;
  eo.never = !e.never;
  law_pass(s, &eo, &fc, (const double(*)[3])start, 0, &other);
  struct law_out okt;
  struct fx ek = e;
  ek.reff = !e.reff;
  law_pass(s, &ek, &fc, (const double(*)[3])start, 0, &okt);

  for (int isa = 0; isa < DL_NISA; isa++) {
    if (!isa_supported(isa)) continue;
    lib_pass(s, isa, &fc, z0, zw0);
    n_isa_runs++;
    for (long k = 0; k < g->n; k++)
      for (int a = 0; a < 3; a++)
        DL_CHECK_MSG(same_bits(s->scratch.f4[k][a], want.f[k][a]),
                     "combo %d (damp %d clamp %d dil %d fric %d wfric %d never %d reff %d), %s: grain slot %ld, "
                     "%s: pass %.17g, law %.17g",
                     c, e.damp, e.clamp, e.dil, e.fric, e.wfric, e.never, e.reff, dl__isa_name(isa), k,
                     a == 0 ? "fx" : a == 1 ? "fy" : "torque", s->scratch.f4[k][a], want.f[k][a]);
    for (long p = 0; p < (e.fric ? g->npair : 0); p++)
      DL_CHECK_MSG(same_bits(g->zeta[p], want.zeta[p]), "combo %d, %s: pair %ld: zeta pass %.17g, law %.17g", c,
                   dl__isa_name(isa), p, g->zeta[p], want.zeta[p]);
    for (long k = 0; k < 3 * g->n; k++)
      DL_CHECK_MSG(same_bits(g->zw[k], want.zw[k]), "combo %d, %s: wall spring %ld: pass %.17g, law %.17g", c,
                   dl__isa_name(isa), k, g->zw[k], want.zw[k]);
  }
  /* the sharpness of the comparison: the other r_eff form, the other slip rule */
  int div_same = 1, rule_same = 1;
  for (long k = 0; k < g->n; k++)
    for (int a = 0; a < 3; a++) div_same &= same_bits(div.f[k][a], want.f[k][a]);
  for (long p = 0; p < (e.fric ? g->npair : 0); p++) rule_same &= same_bits(other.zeta[p], want.zeta[p]);
  for (long k = 0; k < 3 * g->n; k++) rule_same &= same_bits(other.zw[k], want.zw[k]);
  if (!e.damp) DL_CHECK_MSG(div_same, "combo %d: without damping the two r_eff forms must agree", c);
  n_div_checked += e.damp;
  n_div_differs += e.damp && !div_same;
  n_rule_differs += !rule_same;
  int kt_same = 1;
  for (long k = 0; k < g->n; k++)
    for (int a = 0; a < 3; a++) kt_same &= same_bits(okt.f[k][a], want.f[k][a]);
  if (!e.fric && !e.wfric) DL_CHECK_MSG(kt_same, "combo %d: without a spring the k_t scaling cannot matter", c);
  n_kt_differs += !kt_same;

  /* the observables of this state: F(n) the pass's forces, a step > 0 (so that the contact
   * network reconstructs v(n−½) too) */
  dl__f4_store(s);
  g->step = 5;
  {
    struct dl_sim_stats st;
    dl_sim_stats(s, &st);
    const double pe = law_pe_elastic(s);
    DL_CHECK_MSG(same_bits(st.pe_elastic, pe), "combo %d: dl_sim_stats pe_elastic %.17g, law %.17g", c,
                 st.pe_elastic, pe);
    struct dl_sim_energy en;
    dl_sim_energy(s, &en);
    struct law_budget lb;
    law_budget(s, &lb);
    DL_CHECK_MSG(same_bits(en.u_n, lb.un) && same_bits(en.u_t_pairs, lb.utpair) && same_bits(en.u_t_walls, lb.utwall),
                 "combo %d: dl_sim_energy u_n %.17g u_t_pairs %.17g u_t_walls %.17g, law %.17g %.17g %.17g", c, en.u_n,
                 en.u_t_pairs, en.u_t_walls, lb.un, lb.utpair, lb.utwall);
  }
  {
    struct dl_series_contact *got = NULL, lw[NG * NG + 3 * NG];
    long ng = 0;
    struct dl_error err = {0};
    DL_CHECK_MSG(dl__sim_contacts(s, &got, &ng, &err) == DL_OK, "%s", err.msg);
    const long nl = law_network(s, &e, lw);
    DL_CHECK_MSG(ng == nl, "combo %d: the network has %ld contacts, the law %ld", c, ng, nl);
    for (long q = 0; q < ng && q < nl; q++) {
      const struct dl_series_contact *a = &got[q], *b = &lw[q];
      DL_CHECK_MSG(a->i == b->i && a->j == b->j && same_bits(a->fn, b->fn) && same_bits(a->ft, b->ft) &&
                       same_bits(a->fx, b->fx) && same_bits(a->fy, b->fy) && same_bits(a->cx, b->cx) &&
                       same_bits(a->cy, b->cy) && a->sliding == b->sliding,
                   "combo %d: contact (%lld, %lld): network fn %.17g ft %.17g f (%.17g, %.17g) at (%.17g, %.17g) "
                   "sliding %d; law (%lld, %lld) fn %.17g ft %.17g f (%.17g, %.17g) at (%.17g, %.17g) sliding %d",
                   c, (long long)a->i, (long long)a->j, a->fn, a->ft, a->fx, a->fy, a->cx, a->cy, (int)a->sliding,
                   (long long)b->i, (long long)b->j, b->fn, b->ft, b->fx, b->fy, b->cx, b->cy, (int)b->sliding);
      if (b->j >= 0)
        n_pair_contacts++;
      else
        n_wall_contacts++;
      n_sliding += b->sliding;
    }
    free(got);
  }
  /* the budget's powers over one step: W = 0 + (dt/2)(P(n) + P(n+1)) */
  {
    struct law_budget p0, p1;
    law_budget(s, &p0);
    dl_sim_energy_start(s, 1);
    struct dl_error err = {0};
    DL_CHECK_MSG(dl_sim_energy_advance(s, 1, &err) == DL_OK, "combo %d: %s", c, err.msg);
    DL_CHECK(g->step == 6);
    law_budget(s, &p1);
    struct dl_sim_energy en;
    dl_sim_energy(s, &en);
    const double h = 0.5 * s->scene.dt;
    const double wd = 0.0 + h * (p0.drive + p1.drive), dd = 0.0 + h * (p0.damp + p1.damp);
    const double wp = 0.0 + h * (p0.tpair + p1.tpair), ww = 0.0 + h * (p0.twall + p1.twall);
    const double wdp = e.reff ? 0.0 + h * (p0.tdpair + p1.tdpair) : 0.0;
    const double wdw = e.reff ? 0.0 + h * (p0.tdwall + p1.tdwall) : 0.0;
    DL_CHECK_MSG(same_bits(en.w_drive_t_pairs, wdp) && same_bits(en.w_drive_t_walls, wdw),
                 "combo %d: the tangential springs' drive over a step %.17g %.17g; law %.17g %.17g", c,
                 en.w_drive_t_pairs, en.w_drive_t_walls, wdp, wdw);
    n_tdrive += e.reff && (wdp != 0.0 || wdw != 0.0);
    DL_CHECK_MSG(same_bits(en.w_drive, wd) && same_bits(en.d_damp, dd) && same_bits(en.w_t_pairs, wp) &&
                     same_bits(en.w_t_walls, ww),
                 "combo %d: budget over a step: drive %.17g damp %.17g t_pairs %.17g t_walls %.17g; law %.17g %.17g "
                 "%.17g %.17g",
                 c, en.w_drive, en.d_damp, en.w_t_pairs, en.w_t_walls, wd, dd, wp, ww);
  }
  dl_sim_free(s);
  dl_scene_free(&sc);
}

int main(void) {
  for (int c = 0; c < NCOMBO; c++)
    for (int t = 0; t < TRIALS; t++) trial(c);
  printf("%ld pair contacts, %ld wall contacts (%ld sliding) compared; %ld passes over %d combinations of "
         "effects; the other r_eff form differed in %ld of %ld damped trials, the other slip rule in %ld, the "
         "other k_t scaling in %ld; a tangential drive in %ld \"reff\" budget steps\n",
         n_pair_contacts, n_wall_contacts, n_sliding, n_isa_runs, NCOMBO, n_div_differs, n_div_checked,
         n_rule_differs, n_kt_differs, n_tdrive);
  /* the random states hold what the comparison is about */
  DL_CHECK(n_pair_contacts > 500 && n_wall_contacts > 500 && n_sliding > 100);
  DL_CHECK(n_isa_runs >= (long)NCOMBO * TRIALS);
  DL_CHECK(n_div_differs > 0);
  DL_CHECK(n_rule_differs > 0);
  DL_CHECK(n_kt_differs > 0);
  DL_CHECK(n_tdrive > 0);
  DL_TEST_MAIN_END();
}
