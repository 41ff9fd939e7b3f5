/* observe.c — observables computed from the state: energies, contacts, overlaps, packing
 * fraction, column height, the Love–Weber stress profile and the energy budget.
 *
 * None of this runs in the step loop: the run driver calls it when it reports or writes
 * a frame, so a scene that asks for no stress profile never pays for one. Contact forces
 * are recomputed from the saved state (positions, velocities, radii, tangential springs)
 * with the same kernels as the force pass. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "protocol.h"
#include "sim.h"

/* Area of a disk (centre height yc, radius r) below the line y = h. */
static double dl__area_below(double yc, double r, double h) {
  if (h <= yc - r) return 0.0;
  if (h >= yc + r) return M_PI * r * r;
  double u = (h - yc) / r;
  return r * r * (M_PI - acos(u) + u * sqrt(1.0 - u * u));
}

/* Column height: mean top (y + r) of the grains whose top is within one mean diameter
 * of the highest top. */
static double dl__height(const struct dl_sim *s, double *ymax_out) {
  double ymax = 0.0;
  for (long k = 0; k < s->state.n; k++)
    if (s->state.y[k] + s->derived.r[k] > ymax) ymax = s->state.y[k] + s->derived.r[k];
  double sum = 0.0;
  long cnt = 0;
  for (long k = 0; k < s->state.n; k++) {
    double t = s->state.y[k] + s->derived.r[k];
    if (t >= ymax - s->scene.diameter) {
      sum += t;
      cnt++;
    }
  }
  if (ymax_out) *ymax_out = ymax;
  return cnt ? sum / (double)cnt : 0.0;
}

double dl_sim_bulk_phi(const struct dl_sim *s) {
  const double d = s->scene.diameter;
  double H = dl__height(s, NULL);
  double a = 5.0 * d, b = H - 5.0 * d;
  if (b <= a) return 0.0;
  double area = 0.0;
  for (long k = 0; k < s->state.n; k++) {
    if (s->state.y[k] + s->derived.r[k] <= a || s->state.y[k] - s->derived.r[k] >= b) continue;
    area += dl__area_below(s->state.y[k], s->derived.r[k], b) -
            dl__area_below(s->state.y[k], s->derived.r[k], a);
  }
  return area / (s->scene.width * (b - a));
}

/* The tangential stiffness of pair p and of the wall contacts of grain k (contact.kt_scaling:
 * k_t, or 2 k_t r_eff / R with the r_eff of the normal law, r0_eff · s and r), and their rates
 * under dilation (0 under "constant"). */
static int dl__kt_scaled(const struct dl_sim *s) { return (s->scene.effects & DL_EFFECT_KT_REFF) != 0; }
static double dl__kt_pair(const struct dl_sim *s, long p) {
  return dl_law_tangential_stiffness(s->derived.kt, s->derived.kt2R, dl_law_pair_reff(s->nbr.preff0[p], s->derived.s),
                                     dl__kt_scaled(s));
}
static double dl__kt_wall(const struct dl_sim *s, long k) {
  return dl_law_tangential_stiffness(s->derived.kt, s->derived.kt2R, s->derived.r[k], dl__kt_scaled(s));
}

/* Contact forces of pair p with the law and geometry of the force pass (contact_law.h;
 * ζ read, not advanced), at the state's velocities v(n). Returns 0 when not in contact. */
static int dl__pair_force(const struct dl_sim *s, long p, double *fjx, double *fjy,
                          double *nx_o, double *ny_o, double *delta_o, double *fn_o,
                          double *ft_o) {
  const struct dl_scene *sc = &s->scene;
  const struct dl__state *g = &s->state;
  const long i = g->pi[p], j = g->pj[p];
  double nx, ny, delta;
  if (!dl_law_pair_geometry(g->x[j] - g->x[i], g->y[j] - g->y[i], s->derived.r[i] + s->derived.r[j],
                            &nx, &ny, &delta))
    return 0;
  const double dvx = g->vx[j] - g->vx[i], dvy = g->vy[j] - g->vy[i];
  const double ddelta =
      dl_law_pair_normal_rate(dvx, dvy, nx, ny, g->r0[i], g->r0[j], s->derived.sdot, 1);
  const int damp = (sc->effects & DL_EFFECT_NORMAL_DAMPING) != 0;
  const int clamp = (sc->effects & DL_EFFECT_CLAMP) != 0;
  const int fric = (sc->effects & DL_EFFECT_FRICTION) != 0;
  const double fn = dl_law_pair_normal(s->derived.kn2R, s->derived.etaR2, s->nbr.preff0[p], s->nbr.pireff0[p],
                                       s->derived.s, s->derived.inv_s, delta, ddelta, damp, clamp);
  const double ft = fric ? dl_law_tangential_force(dl__kt_pair(s, p), s->derived.mu, fn, g->zeta[p]) : 0.0;
  dl_law_pair_force(fn, ft, nx, ny, fjx, fjy, fric);
  *nx_o = nx;
  *ny_o = ny;
  *delta_o = delta;
  *fn_o = fn;
  *ft_o = ft;
  return 1;
}

/* Wall contacts of grain k (walls in the pass's order: floor, left, right), with the law
 * and geometry of the wall pass (at the state's velocities v(n)): per wall in contact its
 * normal n from the wall into the grain, overlap, the force on the grain and its normal
 * and tangential parts. */
struct dl__wall_contact {
  double nx, ny, delta, fx, fy, fn, ft;
};
static int dl__wall_contacts(const struct dl_sim *s, long k, struct dl__wall_contact *wc) {
  const struct dl_scene *sc = &s->scene;
  int nw = 0;
  const double x = s->state.x[k], y = s->state.y[k], r = s->derived.r[k];
  const double rdot = dl_law_wall_growth(s->state.r0[k], s->derived.sdot);
  const int damp = (sc->effects & DL_EFFECT_NORMAL_DAMPING) != 0;
  const int clamp = (sc->effects & DL_EFFECT_CLAMP) != 0;
  const int wf = (sc->effects & DL_EFFECT_WALL_FRICTION) != 0;
  for (int q = DL_LAW_FLOOR; q <= DL_LAW_RIGHT; q++) {
    const double d = dl_law_wall_overlap(q, x, y, r, sc->width);
    if (d <= 0.0) continue;
    const double fn = dl_law_normal(s->derived.kn2R, s->derived.etaR2, r, d,
                                    dl_law_wall_normal_rate(q, s->state.vx[k], s->state.vy[k], rdot),
                                    damp, clamp);
    const double ft =
        wf ? dl_law_tangential_force(dl__kt_wall(s, k), s->derived.muw, fn, s->state.zw[3 * k + q]) : 0.0;
    dl_law_wall_normal(q, &wc[nw].nx, &wc[nw].ny);
    dl_law_wall_force(q, fn, ft, &wc[nw].fx, &wc[nw].fy);
    wc[nw].delta = d;
    wc[nw].fn = fn;
    wc[nw].ft = ft;
    nw++;
  }
  return nw;
}

void dl_sim_stats(const struct dl_sim *s, struct dl_sim_stats *st) {
  memset(st, 0, sizeof *st);
  const struct dl_scene *sc = &s->scene;
  for (long k = 0; k < s->state.n; k++) {
    double I = 0.5 * s->state.m[k] * s->state.r0[k] * s->state.r0[k];
    st->ke +=
        0.5 * s->state.m[k] * (s->state.vx[k] * s->state.vx[k] + s->state.vy[k] * s->state.vy[k]) +
        0.5 * I * s->state.w[k] * s->state.w[k];
    if (sc->effects & DL_EFFECT_GRAVITY) st->pe_grav += s->state.m[k] * sc->gravity * s->state.y[k];
    struct dl__wall_contact wc[3];
    int nw = dl__wall_contacts(s, k, wc);
    for (int q = 0; q < nw; q++) {
      st->nwall++;
      if (wc[q].delta > st->max_overlap) st->max_overlap = wc[q].delta;
      /* the law's energies: ½ k δ², and F_t² / (2 k_t) of the wall spring */
      st->pe_elastic += dl_law_normal_energy(dl_law_stiffness(s->derived.kn2R, s->derived.r[k]), wc[q].delta);
      if (sc->effects & DL_EFFECT_WALL_FRICTION)
        st->pe_elastic += dl_law_tangential_energy(dl__kt_wall(s, k), wc[q].ft);
    }
  }
  for (long p = 0; p < s->state.npair; p++) {
    double fjx, fjy, nx, ny, delta, fn, ft;
    if (!dl__pair_force(s, p, &fjx, &fjy, &nx, &ny, &delta, &fn, &ft)) continue;
    const double reff = dl_law_pair_reff(s->nbr.preff0[p], s->derived.s);
    st->ncontact++;
    if (delta > st->max_overlap) st->max_overlap = delta;
    st->pe_elastic += dl_law_normal_energy(dl_law_stiffness(s->derived.kn2R, reff), delta);
    if (sc->effects & DL_EFFECT_FRICTION) st->pe_elastic += dl_law_tangential_energy(dl__kt_pair(s, p), ft);
  }
  st->max_overlap /= sc->diameter;
  st->coordination =
      s->state.n > 0 ? (2.0 * (double)st->ncontact + (double)st->nwall) / (double)s->state.n : 0.0;
  st->height = dl__height(s, &st->ymax);
  st->phi = dl_sim_bulk_phi(s);
}

void dl_sim_stress_profile(const struct dl_sim *s, double dh, long nslices, double *sxx,
                           double *syy, double *sxy) {
  memset(sxx, 0, (size_t)nslices * sizeof *sxx);
  memset(syy, 0, (size_t)nslices * sizeof *syy);
  memset(sxy, 0, (size_t)nslices * sizeof *sxy);
  /* σ_ab(slice) = −(1/A) Σ_grains in slice Σ_contacts F_a x_b, F the force on the grain,
   * x the contact point relative to the grain centre (compression positive). */
#define DL__SLICE(k) ((long)floor(s->state.y[k] / dh))
  for (long p = 0; p < s->state.npair; p++) {
    double fjx, fjy, nx, ny, delta, fn, ft;
    if (!dl__pair_force(s, p, &fjx, &fjy, &nx, &ny, &delta, &fn, &ft)) continue;
    long i = s->state.pi[p], j = s->state.pj[p];
    long si = DL__SLICE(i), sj = DL__SLICE(j);
    /* grain i: F = −fj, x = r_i n → −F⊗x = fj ⊗ n r_i ; grain j: F = fj, x = −r_j n */
    if (si >= 0 && si < nslices) {
      sxx[si] += fjx * nx * s->derived.r[i];
      syy[si] += fjy * ny * s->derived.r[i];
      sxy[si] += fjx * ny * s->derived.r[i];
    }
    if (sj >= 0 && sj < nslices) {
      sxx[sj] += fjx * nx * s->derived.r[j];
      syy[sj] += fjy * ny * s->derived.r[j];
      sxy[sj] += fjx * ny * s->derived.r[j];
    }
  }
  for (long k = 0; k < s->state.n; k++) {
    long sk = DL__SLICE(k);
    if (sk < 0 || sk >= nslices) continue;
    struct dl__wall_contact wc[3];
    int nw = dl__wall_contacts(s, k, wc);
    for (int q = 0; q < nw; q++) {
      /* contact point x = −r n (n from the wall into the grain): −F⊗x = r F⊗n */
      sxx[sk] += wc[q].fx * wc[q].nx * s->derived.r[k];
      syy[sk] += wc[q].fy * wc[q].ny * s->derived.r[k];
      sxy[sk] += wc[q].fx * wc[q].ny * s->derived.r[k];
    }
  }
#undef DL__SLICE
  const double A = s->scene.width * dh;
  for (long q = 0; q < nslices; q++) {
    sxx[q] /= A;
    syy[q] /= A;
    sxy[q] /= A;
  }
}

void dl_sim_mobilisation_profile(const struct dl_sim *s, double dh, long nslices, double threshold,
                                 struct dl_mobilisation *out) {
  memset(out, 0, (size_t)nslices * sizeof *out);
  const struct dl_scene *sc = &s->scene;
  if (sc->effects & DL_EFFECT_FRICTION) {
    const double mu = s->derived.mu;
    for (long p = 0; p < s->state.npair; p++) {
      double fjx, fjy, nx, ny, delta, fn, ft;
      if (!dl__pair_force(s, p, &fjx, &fjy, &nx, &ny, &delta, &fn, &ft)) continue;
      const double cap = dl_law_coulomb_cap(mu, fn);
      if (!(cap > 0.0)) continue;
      long i = s->state.pi[p];
      /* the contact point, at the middle of the overlap */
      long k = (long)floor((s->state.y[i] + dl_law_contact_arm(s->derived.r[i], delta) * ny) / dh);
      if (k < 0 || k >= nslices) continue;
      const double m = fabs(ft) / cap;
      out[k].contacts++;
      out[k].mobilised += m >= threshold;
      out[k].ratio_sum += m;
    }
  }
  if (sc->effects & DL_EFFECT_WALL_FRICTION) {
    const double muw = s->derived.muw;
    for (long g = 0; g < s->state.n; g++) {
      long k = (long)floor(s->state.y[g] / dh);
      if (k < 0 || k >= nslices) continue;
      struct dl__wall_contact wc[3];
      int nw = dl__wall_contacts(s, g, wc);
      for (int q = 0; q < nw; q++) {
        const double cap = dl_law_coulomb_cap(muw, wc[q].fn);
        if (!(cap > 0.0)) continue;
        const double m = fabs(wc[q].ft) / cap;
        out[k].wall_contacts++;
        out[k].wall_mobilised += m >= threshold;
        out[k].wall_ratio_sum += m;
      }
    }
  }
}

enum dl_status dl_sim_stress_set_slices(struct dl_sim *s, long nslices) {
  if (nslices < 1) return DL_ERR_ARG;
  double *a = calloc((size_t)nslices, sizeof *a), *b = calloc((size_t)nslices, sizeof *b),
         *c = calloc((size_t)nslices, sizeof *c);
  if (!a || !b || !c) {
    free(a);
    free(b);
    free(c);
    return DL_ERR_NOMEM;
  }
  free(s->state.acc_sxx);
  free(s->state.acc_syy);
  free(s->state.acc_sxy);
  s->state.acc_sxx = a;
  s->state.acc_syy = b;
  s->state.acc_sxy = c;
  s->state.acc_nslices = nslices;
  s->state.acc_samples = 0;
  return DL_OK;
}

long dl_sim_stress_nslices(const struct dl_sim *s) { return s->state.acc_nslices; }

void dl_sim_stress_accumulate(struct dl_sim *s) {
  const long ns = s->state.acc_nslices;
  if (ns < 1) return;
  double *t = malloc(3 * (size_t)ns * sizeof *t);
  if (!t) return;
  dl_sim_stress_profile(s, s->scene.diameter, ns, t, t + ns, t + 2 * ns);
  for (long q = 0; q < ns; q++) {
    s->state.acc_sxx[q] += t[q];
    s->state.acc_syy[q] += t[ns + q];
    s->state.acc_sxy[q] += t[2 * ns + q];
  }
  s->state.acc_samples++;
  free(t);
}

long dl_sim_stress_take(struct dl_sim *s, double *sxx, double *syy, double *sxy) {
  const long ns = s->state.acc_nslices, m = s->state.acc_samples;
  for (long q = 0; q < ns; q++) {
    sxx[q] = m ? s->state.acc_sxx[q] / (double)m : 0.0;
    syy[q] = m ? s->state.acc_syy[q] / (double)m : 0.0;
    sxy[q] = m ? s->state.acc_sxy[q] / (double)m : 0.0;
    s->state.acc_sxx[q] = s->state.acc_syy[q] = s->state.acc_sxy[q] = 0.0;
  }
  s->state.acc_samples = 0;
  return m;
}

/* ---------------------------------------------------------------- the energy budget */
/* Powers and spring energies of the state now (docs/analysis.md, "The energy budget"):
 * every contact of the force pass, recomputed as dl__pair_force and dl__wall_contacts do
 * (positions, velocities, ω and springs of the full step, the step's s and ds/dt), in
 * memory and list order, so a pure function of the state's bits. The spring energies
 * only when `energies` (a frame), not at every step. */
struct dl__budget {
  double drive, damp, tpair, twall, drag; /* powers                                 */
  double tdpair, tdwall;                  /* the tangential parts of drive ("reff") */
  double un, utpair, utwall;              /* spring energies                        */
};

static void dl__budget_eval(const struct dl_sim *s, struct dl__budget *b, const int energies) {
  memset(b, 0, sizeof *b);
  const struct dl_scene *sc = &s->scene;
  const struct dl__state *g = &s->state;
  const int damp = (sc->effects & DL_EFFECT_NORMAL_DAMPING) != 0;
  const int clamp = (sc->effects & DL_EFFECT_CLAMP) != 0;
  const int fric = (sc->effects & DL_EFFECT_FRICTION) != 0;
  const int wf = (sc->effects & DL_EFFECT_WALL_FRICTION) != 0;
  const int ktr = dl__kt_scaled(s);
  const double kn2R = s->derived.kn2R, etaR2 = s->derived.etaR2, kt2R = s->derived.kt2R;
  const double sf = s->derived.s, isf = s->derived.inv_s, sdot = s->derived.sdot;
  const double *r = s->derived.r;
  /* the force pass of step n read the half-step velocities v(n−½) = v(n) − (dt/2) F(n)/m
   * (integrator.c): the normal force the grains felt is the law at those, recomputed
   * here from the state's v(n) and F(n); the powers on the grains take v(n) */
  const double hdt = s->derived.hdt, *im = s->derived.inv_m;
#define DL__VH(v, f, k) ((v)[k] - hdt * (f)[k] * im[k])
  for (long p = 0; p < g->npair; p++) {
    const long i = g->pi[p], j = g->pj[p];
    double nx, ny, delta;
    if (!dl_law_pair_geometry(g->x[j] - g->x[i], g->y[j] - g->y[i], r[i] + r[j], &nx, &ny, &delta)) continue;
    const double r0eff = s->nbr.preff0[p];
    const double dvx = g->vx[j] - g->vx[i], dvy = g->vy[j] - g->vy[i];
    const double gdot = dl_law_pair_growth(g->r0[i], g->r0[j], sdot);
    const double ddelta = dl_law_pair_normal_rate(dvx, dvy, nx, ny, g->r0[i], g->r0[j], sdot, 1);
    const double hx = DL__VH(g->vx, g->fx, j) - DL__VH(g->vx, g->fx, i);
    const double hy = DL__VH(g->vy, g->fy, j) - DL__VH(g->vy, g->fy, i);
    const double fn = dl_law_pair_normal(kn2R, etaR2, r0eff, s->nbr.pireff0[p], sf, isf, delta,
                                         dl_law_pair_normal_rate(hx, hy, nx, ny, g->r0[i], g->r0[j], sdot, 1), damp, clamp);
    const double k = dl_law_stiffness(kn2R, dl_law_pair_reff(r0eff, sf));
    const double kdot = dl_law_stiffness_rate(kn2R, r0eff, sdot);
    b->drive += dl_law_drive_power(fn, gdot, kdot, delta);
    b->damp += dl_law_damping_rate(fn, k, delta, ddelta);
    if (energies) b->un += dl_law_normal_energy(k, delta);
    if (fric) {
      const double kte = dl__kt_pair(s, p);
      const double ft = dl_law_tangential_force(kte, s->derived.mu, fn, g->zeta[p]);
      const double vt = dl_law_pair_tangential_velocity(dvx, dvy, nx, ny, g->w[i], r[i], g->w[j], r[j]);
      b->tpair += ft * vt;
      if (ktr) { /* the spring's stiffness changes with the dilation: ½ k̇_t ζ_el² */
        const double pt = dl_law_tangential_drive_power(dl_law_tangential_stiffness_rate(kt2R, r0eff, sdot, 1), kte, ft);
        b->drive += pt;
        b->tdpair += pt;
      }
      if (energies) b->utpair += dl_law_tangential_energy(kte, ft);
    }
  }
  const double L = sc->width;
  for (long q = 0; q < g->n; q++) {
    const double x = g->x[q], y = g->y[q], rq = r[q], r0 = g->r0[q];
    const double gdot = dl_law_wall_growth(r0, sdot), k = dl_law_stiffness(kn2R, rq);
    const double kdot = dl_law_stiffness_rate(kn2R, r0, sdot);
    const double hx = DL__VH(g->vx, g->fx, q), hy = DL__VH(g->vy, g->fy, q);
    /* floor, left wall, right wall: overlap, its rate (at v(n) and v(n−½)) and the
     * tangential velocity of the contact point, as the wall pass (force.c) has them */
    for (int c = DL_LAW_FLOOR; c <= DL_LAW_RIGHT; c++) {
      const double del = dl_law_wall_overlap(c, x, y, rq, L);
      if (!(del > 0.0)) continue;
      const double fn = dl_law_normal(kn2R, etaR2, rq, del, dl_law_wall_normal_rate(c, hx, hy, gdot), damp, clamp);
      b->drive += dl_law_drive_power(fn, gdot, kdot, del);
      b->damp += dl_law_damping_rate(fn, k, del, dl_law_wall_normal_rate(c, g->vx[q], g->vy[q], gdot));
      if (energies) b->un += dl_law_normal_energy(k, del);
      if (wf) {
        const double kte = dl__kt_wall(s, q);
        const double ft = dl_law_tangential_force(kte, s->derived.muw, fn, g->zw[3 * q + c]);
        b->twall += ft * dl_law_wall_tangential_velocity(c, g->vx[q], g->vy[q], g->w[q], rq);
        if (ktr) {
          const double pt = dl_law_tangential_drive_power(dl_law_tangential_stiffness_rate(kt2R, r0, sdot, 1), kte, ft);
          b->drive += pt;
          b->tdwall += pt;
        }
        if (energies) b->utwall += dl_law_tangential_energy(kte, ft);
      }
    }
  }
#undef DL__VH
  if (dl__drag_on(s)) /* the body forces of integrator.c: −drag m v, −spin_drag I ω */
    for (long q = 0; q < g->n; q++) {
      const double m = g->m[q], I = 0.5 * m * g->r0[q] * g->r0[q];
      b->drag -= s->derived.drag * m * (g->vx[q] * g->vx[q] + g->vy[q] * g->vy[q]) +
                 s->derived.spin_drag * I * g->w[q] * g->w[q];
    }
}

void dl_sim_energy(const struct dl_sim *s, struct dl_sim_energy *e) {
  memset(e, 0, sizeof *e);
  const struct dl__state *g = &s->state;
  e->on = g->energy_on;
  e->step0 = g->energy_step0;
  e->w_drive = g->energy_drive;
  e->d_damp = g->energy_damp;
  e->w_t_pairs = g->energy_tpair;
  e->w_t_walls = g->energy_twall;
  e->w_drag = g->energy_drag;
  e->w_drive_t_pairs = g->energy_tdpair;
  e->w_drive_t_walls = g->energy_tdwall;
  struct dl__budget b;
  dl__budget_eval(s, &b, 1);
  e->u_n = b.un;
  e->u_t_pairs = b.utpair;
  e->u_t_walls = b.utwall;
  const int grav = (s->scene.effects & DL_EFFECT_GRAVITY) != 0;
  for (long k = 0; k < g->n; k++) {
    const double m = g->m[k], I = 0.5 * m * g->r0[k] * g->r0[k];
    e->ke += 0.5 * m * (g->vx[k] * g->vx[k] + g->vy[k] * g->vy[k]) + 0.5 * I * g->w[k] * g->w[k];
    if (grav) e->u_g += m * s->scene.gravity * g->y[k];
  }
}

void dl_sim_energy_start(struct dl_sim *s, int on) {
  struct dl__state *g = &s->state;
  g->energy_on = on != 0;
  g->energy_step0 = g->step;
  g->energy_drive = g->energy_damp = g->energy_tpair = g->energy_twall = g->energy_drag = 0.0;
  g->energy_tdpair = g->energy_tdwall = 0.0;
}

enum dl_status dl_sim_energy_advance(struct dl_sim *s, int64_t nsteps, struct dl_error *err) {
  int64_t it = 0;
  while (it < nsteps) {
    if (!s->state.energy_on || dl_sim_stage(s) != DL_STAGE_CYCLE) {
      /* no budget here: the steps to the next protocol event in one call */
      if (!s->state.energy_on || dl_sim_stage(s) == DL_STAGE_DONE) return dl_sim_advance(s, nsteps - it, err);
      int64_t k = dl_sim_steps_to_cycle_end(s);
      if (k < 1 || k > nsteps - it) k = nsteps - it;
      const int64_t step = s->state.step;
      enum dl_status st = dl_sim_advance(s, k, err);
      if (st != DL_OK) return st;
      if (s->state.step == step) return DL_OK;
      it += s->state.step - step;
      continue;
    }
    struct dl__budget p0, p1;
    dl__budget_eval(s, &p0, 0); /* a pure function of the state: the same bits as carried */
    const double h = 0.5 * s->scene.dt;
    while (it < nsteps && dl_sim_stage(s) == DL_STAGE_CYCLE) {
      const int64_t step = s->state.step;
      enum dl_status st = dl_sim_advance(s, 1, err);
      if (st != DL_OK) return st; /* a failed step adds nothing (its state is a post-mortem) */
      if (s->state.step == step) return DL_OK;
      dl__budget_eval(s, &p1, 0);
      struct dl__state *g = &s->state;
      g->energy_drive += h * (p0.drive + p1.drive);
      g->energy_damp += h * (p0.damp + p1.damp);
      g->energy_tpair += h * (p0.tpair + p1.tpair);
      g->energy_twall += h * (p0.twall + p1.twall);
      g->energy_drag += h * (p0.drag + p1.drag);
      if (s->scene.effects & DL_EFFECT_KT_REFF) { /* (no sums to add to otherwise) */
        g->energy_tdpair += h * (p0.tdpair + p1.tdpair);
        g->energy_tdwall += h * (p0.tdwall + p1.tdwall);
      }
      p0 = p1;
      it++;
    }
    if (dl_sim_stage(s) == DL_STAGE_DONE) return DL_OK;
  }
  return DL_OK;
}
