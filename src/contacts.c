/* contacts.c — the contact network of the state: every grain–grain and grain–wall contact
 * with the force the force pass applied to make this state (output.contacts; the series
 * stores it per frame, docs/series.md, "Contacts").
 *
 * The force pass (force.c) does not keep per-contact forces (its hot loop would pay for
 * every step); they are recomputed here, at a frame, from the state alone, with the
 * kernels of contact_law.h written in the order force.c writes them:
 *   - the candidates are the pass's own: the Verlet pair list (a pair is in contact when
 *     d² < (r_i + r_j)², the pass's test) and the wall list;
 *   - positions, radii (r0 · s with dilation) and the step's s, 1/s, ds/dt are the state's;
 *   - the pass read the half-step velocities v(n−½) (integrator.c), which the state holds
 *     as v(n) and F(n): v(n−½) = v(n) − (dt/2) F(n)/m (the energy budget of observe.c does
 *     the same), rounded once more, so the damping term agrees to round-off; the state of
 *     a simulation that has taken no step (step 0) had its forces from v(0) itself;
 *   - the springs ζ of the state are the pass's, advanced and (rule "cut") cut back: the
 *     tangential force is dl_law_tangential_force of them, with the pass's stiffness (k_t,
 *     or 2 k_t r_eff / R under contact.kt_scaling = "reff"), which is the pass's force
 *     exactly under "never" and to round-off (k_t · (cap / k_t)) under "cut".
 * So the forces on each grain sum, with gravity (and drag while depositing), to the force
 * the integrator used, to round-off; tests/test_contacts.c checks it per grain.
 *
 * Sign conventions of struct dl_series_contact (dilato/series.h): the force on grain i;
 * n the unit vector from the centre of i towards j (for a wall, towards the wall); its
 * normal component fn > 0 when repulsive (the force is −fn n + ft t), t = (−n_y, n_x).
 * In the law's terms (force.c), the force on j of a pair is F_n n + F_t t with F_t the
 * value of dl_law_tangential: on i it is the opposite, so fn = F_n and ft = −F_t; the
 * torque the pass applies to i is r_i ft, to j r_j ft (the law's lever is the radius).
 * Walls: floor n = (0, −1), t = (1, 0), ft = F_t (force.c adds F_t along +x); left wall
 * n = (−1, 0), t = (0, −1), ft = −F_t (F_t along +y); right wall n = (1, 0), t = (0, 1),
 * ft = F_t. The torque on the grain is again r ft. The contact point of a pair is on the
 * line of centres at the middle of the overlap, x_i + (r_i − δ/2) n; of a wall, on the
 * wall: (x, 0), (0, y), (L, y). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "contacts.h"
#include "force.h"

/* |ft| at the Coulomb cap μ max(fn, 0) to this relative tolerance: sliding. */
#define DL__SLIDE_TOL 1e-12

static int32_t dl__sliding(int fric, double mu, double fn, double ft) {
  if (!fric) return 0;
  const double cap = dl_law_coulomb_cap(mu, fn);
  return cap > 0.0 && fabs(ft) >= cap * (1.0 - DL__SLIDE_TOL);
}

static int dl__contact_cmp(const void *a, const void *b) {
  const struct dl_series_contact *x = a, *y = b;
  if (x->i != y->i) return x->i < y->i ? -1 : 1;
  return (x->j > y->j) - (x->j < y->j);
}

enum dl_status dl__sim_contacts(const struct dl_sim *s, struct dl_series_contact **out, long *n,
                                struct dl_error *err) {
  *out = NULL;
  *n = 0;
  const struct dl__state *g = &s->state;
  const struct dl__derived *dv = &s->derived;
  const unsigned fl = dl__force_flags(s); /* the pass's variant: what it computed */
  const int damp = (fl & DL_EFFECT_NORMAL_DAMPING) != 0, clamp = (fl & DL_EFFECT_CLAMP) != 0;
  const int dil = (fl & DL_EFFECT_DILATION) != 0, fric = (fl & DL_EFFECT_FRICTION) != 0;
  const int wfric = (fl & DL_EFFECT_WALL_FRICTION) != 0, ktr = (fl & DL_EFFECT_KT_REFF) != 0;
  const long nwall = s->nbr.wstart[DL_NBLOCK] - s->nbr.wstart[0];
  const size_t cap = (size_t)g->npair + 3 * (size_t)(nwall > 0 ? nwall : 0) + 1;
  struct dl_series_contact *c = calloc(cap, sizeof *c); /* padding zeroed: the bytes are defined */
  if (!c) return dl_error_set(err, DL_ERR_NOMEM, "contact network: out of memory (%zu contacts)", cap);
  const double kn2R = dv->kn2R, etaR2 = dv->etaR2, kt = dv->kt, kt2R = dv->kt2R;
  const double sf = dv->s, isf = dv->inv_s, sdot = dv->sdot;
  /* v(n−½) from v(n) and F(n) as the kick applied it (integrator.c: v + (dt/2)·F·(1/m)) */
  const double hdt = g->step > 0 ? dv->hdt : 0.0;
  const double *im = dv->inv_m;
#define DL__VH(v, f, k) ((v)[k] - hdt * (f)[k] * im[k])
  long m = 0;
  for (long p = 0; p < g->npair; p++) {
    const long a = g->pi[p], b = g->pj[p];
    const double r0a = g->r0[a], r0b = g->r0[b];
    const double ra = dil ? r0a * sf : dv->r[a], rb = dil ? r0b * sf : dv->r[b];
    double nx, ny, delta;
    if (!dl_law_pair_geometry(g->x[b] - g->x[a], g->y[b] - g->y[a], ra + rb, &nx, &ny, &delta)) continue;
    const double dvx = DL__VH(g->vx, g->fx, b) - DL__VH(g->vx, g->fx, a);
    const double dvy = DL__VH(g->vy, g->fy, b) - DL__VH(g->vy, g->fy, a);
    const double ddelta =
        damp ? dl_law_pair_normal_rate(dvx, dvy, nx, ny, r0a, r0b, sdot, dil) : 0.0;
    const double fn = dl_law_pair_normal(kn2R, etaR2, s->nbr.preff0[p], s->nbr.pireff0[p], sf, isf, delta,
                                         ddelta, damp, clamp);
    const double ktp = dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(s->nbr.preff0[p], sf), ktr);
    const double ftl = fric ? dl_law_tangential_force(ktp, dv->mu, fn, g->zeta[p]) : 0.0;
    double fjx, fjy; /* the force on b, as force.c sums it */
    dl_law_pair_force(fn, ftl, nx, ny, &fjx, &fjy, fric);
    struct dl_series_contact *q = &c[m++];
    const int a_first = g->id[a] < g->id[b];
    const long i = a_first ? a : b;
    const double ri = a_first ? ra : rb, sgn = a_first ? 1.0 : -1.0; /* n_i = sgn · n */
    q->i = g->id[i];
    q->j = g->id[a_first ? b : a];
    q->fx = a_first ? -fjx : fjx;
    q->fy = a_first ? -fjy : fjy;
    q->fn = fn;
    q->ft = -ftl;
    q->cx = g->x[i] + dl_law_contact_arm(ri, delta) * (sgn * nx);
    q->cy = g->y[i] + dl_law_contact_arm(ri, delta) * (sgn * ny);
    q->sliding = dl__sliding(fric, dv->mu, fn, q->ft);
  }
  const double L = s->scene.width, muw = dv->muw;
  for (long w = s->nbr.wstart[0]; w < s->nbr.wstart[DL_NBLOCK]; w++) {
    const long k = s->nbr.wl[w];
    const double x = g->x[k], y = g->y[k], r = dv->r[k];
    const double rdot = dil ? dl_law_wall_growth(g->r0[k], sdot) : 0.0;
    const double vhx = DL__VH(g->vx, g->fx, k), vhy = DL__VH(g->vy, g->fy, k);
    /* floor, left, right: the law's F_n and F_t → ft, fx, fy, contact point */
    for (int wall = DL_LAW_FLOOR; wall <= DL_LAW_RIGHT; wall++) {
      const double del = dl_law_wall_overlap(wall, x, y, r, L);
      if (!(del > 0.0)) continue;
      const double fn =
          dl_law_normal(kn2R, etaR2, r, del, dl_law_wall_normal_rate(wall, vhx, vhy, rdot), damp, clamp);
      const double ftl =
          wfric ? dl_law_tangential_force(dl_law_tangential_stiffness(kt, kt2R, r, ktr), muw, fn, g->zw[3 * k + wall])
                : 0.0;
      struct dl_series_contact *q = &c[m++];
      q->i = g->id[k];
      q->fn = fn;
      dl_law_wall_force(wall, fn, ftl, &q->fx, &q->fy);
      /* the series' t = (−n_y, n_x) with n towards the wall: the law's t, but reversed at
       * the left wall */
      q->ft = wall == DL_LAW_LEFT ? -ftl : ftl;
      switch (wall) {
      case DL_LAW_FLOOR:
        q->j = DL_CONTACT_FLOOR;
        q->cx = x;
        q->cy = 0.0;
        break;
      case DL_LAW_LEFT:
        q->j = DL_CONTACT_LEFT;
        q->cx = 0.0;
        q->cy = y;
        break;
      default:
        q->j = DL_CONTACT_RIGHT;
        q->cx = L;
        q->cy = y;
        break;
      }
      q->sliding = dl__sliding(wfric, muw, fn, q->ft);
    }
  }
#undef DL__VH
  /* every (i, j) appears once (one list entry per pair, one wall entry per grain): the
   * order is total, so qsort's result does not depend on its algorithm */
  qsort(c, (size_t)m, sizeof *c, dl__contact_cmp);
  *out = c;
  *n = m;
  return DL_OK;
}
