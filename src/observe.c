/* observe.c — observables computed from the state: energies, contacts, overlaps, packing
 * fraction, column height and the Love–Weber stress profile.
 *
 * None of this runs in the step loop: the run driver calls it when it reports or writes
 * a frame, so a scene that asks for no stress profile never pays for one. Contact forces
 * are recomputed from the saved state (positions, velocities, radii, tangential springs)
 * with the same kernels as the force pass. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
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
  for (long k = 0; k < s->n; k++)
    if (s->y[k] + s->r[k] > ymax) ymax = s->y[k] + s->r[k];
  double sum = 0.0;
  long cnt = 0;
  for (long k = 0; k < s->n; k++) {
    double t = s->y[k] + s->r[k];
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
  for (long k = 0; k < s->n; k++) {
    if (s->y[k] + s->r[k] <= a || s->y[k] - s->r[k] >= b) continue;
    area += dl__area_below(s->y[k], s->r[k], b) - dl__area_below(s->y[k], s->r[k], a);
  }
  return area / (s->scene.width * (b - a));
}

/* Contact forces of pair p as the force pass computes them (ζ read, not advanced).
 * Returns 0 when not in contact. */
static int dl__pair_force(const struct dl_sim *s, long p, double *fjx, double *fjy,
                          double *nx_o, double *ny_o, double *delta_o, double *fn_o,
                          double *ft_o) {
  const struct dl_scene *sc = &s->scene;
  long i = s->pi[p], j = s->pj[p];
  double dx = s->x[j] - s->x[i], dy = s->y[j] - s->y[i];
  double rs = s->r[i] + s->r[j];
  double d2 = dx * dx + dy * dy;
  if (d2 >= rs * rs) return 0;
  double dist = sqrt(d2), nx = dx / dist, ny = dy / dist;
  double delta = rs - dist, reff = s->preff0[p] * s->s;
  double dvx = s->vx[j] - s->vx[i], dvy = s->vy[j] - s->vy[i];
  double ddelta = -(dvx * nx + dvy * ny) + (s->r0[i] + s->r0[j]) * s->sdot;
  const int damp = (sc->effects & DL_EFFECT_NORMAL_DAMPING) != 0;
  const int clamp = (sc->effects & DL_EFFECT_CLAMP) != 0;
  double fn = dl_law_normal_inv(s->kn2R, s->etaR2, reff, s->pireff0[p] * s->inv_s, delta, ddelta,
                                damp, clamp);
  double ft = 0.0;
  if (sc->effects & DL_EFFECT_FRICTION) ft = dl_law_tangential_force(s->kt, s->mu, fn, s->zeta[p]);
  *fjx = fn * nx - ft * ny;
  *fjy = fn * ny + ft * nx;
  *nx_o = nx;
  *ny_o = ny;
  *delta_o = delta;
  *fn_o = fn;
  *ft_o = ft;
  return 1;
}

/* Wall contacts of grain k: calls back per wall in contact with normal (nx, ny) from the
 * wall into the grain, overlap, normal and tangential force components on the grain. */
struct dl__wall_contact {
  double nx, ny, delta, fx, fy;
};
static int dl__wall_contacts(const struct dl_sim *s, long k, struct dl__wall_contact *wc) {
  const struct dl_scene *sc = &s->scene;
  int nw = 0;
  double x = s->x[k], y = s->y[k], r = s->r[k];
  double rdot = s->r0[k] * s->sdot;
  const int damp = (sc->effects & DL_EFFECT_NORMAL_DAMPING) != 0;
  const int clamp = (sc->effects & DL_EFFECT_CLAMP) != 0;
  const int wf = (sc->effects & DL_EFFECT_WALL_FRICTION) != 0;
  const double dv[3] = {rdot - s->vy[k], rdot - s->vx[k], rdot + s->vx[k]};
  const double del[3] = {r - y, r - x, r - (sc->width - x)};
  const double nxs[3] = {0, 1, -1}, nys[3] = {1, 0, 0};
  for (int q = 0; q < 3; q++) {
    if (del[q] <= 0.0) continue;
    /* a wall: r_eff = r */
    double fn = dl_law_normal(s->kn2R, s->etaR2, r, del[q], dv[q], damp, clamp);
    double ft = wf ? dl_law_tangential_force(s->kt, s->muw, fn, s->zw[3 * k + q]) : 0.0;
    /* tangents: floor +x, walls +y */
    wc[nw].nx = nxs[q];
    wc[nw].ny = nys[q];
    wc[nw].delta = del[q];
    wc[nw].fx = fn * nxs[q] + (q == 0 ? ft : 0.0);
    wc[nw].fy = fn * nys[q] + (q == 0 ? 0.0 : ft);
    nw++;
  }
  return nw;
}

void dl_sim_stats(const struct dl_sim *s, struct dl_sim_stats *st) {
  memset(st, 0, sizeof *st);
  const struct dl_scene *sc = &s->scene;
  for (long k = 0; k < s->n; k++) {
    double I = 0.5 * s->m[k] * s->r0[k] * s->r0[k];
    st->ke += 0.5 * s->m[k] * (s->vx[k] * s->vx[k] + s->vy[k] * s->vy[k]) + 0.5 * I * s->w[k] * s->w[k];
    if (sc->effects & DL_EFFECT_GRAVITY) st->pe_grav += s->m[k] * sc->gravity * s->y[k];
    struct dl__wall_contact wc[3];
    int nw = dl__wall_contacts(s, k, wc);
    for (int q = 0; q < nw; q++) {
      st->nwall++;
      if (wc[q].delta > st->max_overlap) st->max_overlap = wc[q].delta;
      st->pe_elastic += 0.5 * s->kn2R * s->r[k] * wc[q].delta * wc[q].delta;
    }
  }
  /* tangential wall springs */
  if (sc->effects & DL_EFFECT_WALL_FRICTION)
    for (long k = 0; k < 3 * s->n; k++) st->pe_elastic += 0.5 * s->kt * s->zw[k] * s->zw[k];
  for (long p = 0; p < s->npair; p++) {
    double fjx, fjy, nx, ny, delta, fn, ft;
    if (!dl__pair_force(s, p, &fjx, &fjy, &nx, &ny, &delta, &fn, &ft)) continue;
    double reff = s->preff0[p] * s->s;
    st->ncontact++;
    if (delta > st->max_overlap) st->max_overlap = delta;
    st->pe_elastic += 0.5 * s->kn2R * reff * delta * delta;
    if (sc->effects & DL_EFFECT_FRICTION) st->pe_elastic += 0.5 * s->kt * s->zeta[p] * s->zeta[p];
  }
  st->max_overlap /= sc->diameter;
  st->coordination = s->n > 0 ? (2.0 * (double)st->ncontact + (double)st->nwall) / (double)s->n : 0.0;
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
#define DL__SLICE(k) ((long)floor(s->y[k] / dh))
  for (long p = 0; p < s->npair; p++) {
    double fjx, fjy, nx, ny, delta, fn, ft;
    if (!dl__pair_force(s, p, &fjx, &fjy, &nx, &ny, &delta, &fn, &ft)) continue;
    long i = s->pi[p], j = s->pj[p];
    long si = DL__SLICE(i), sj = DL__SLICE(j);
    /* grain i: F = −fj, x = r_i n → −F⊗x = fj ⊗ n r_i ; grain j: F = fj, x = −r_j n */
    if (si >= 0 && si < nslices) {
      sxx[si] += fjx * nx * s->r[i];
      syy[si] += fjy * ny * s->r[i];
      sxy[si] += fjx * ny * s->r[i];
    }
    if (sj >= 0 && sj < nslices) {
      sxx[sj] += fjx * nx * s->r[j];
      syy[sj] += fjy * ny * s->r[j];
      sxy[sj] += fjx * ny * s->r[j];
    }
  }
  for (long k = 0; k < s->n; k++) {
    long sk = DL__SLICE(k);
    if (sk < 0 || sk >= nslices) continue;
    struct dl__wall_contact wc[3];
    int nw = dl__wall_contacts(s, k, wc);
    for (int q = 0; q < nw; q++) {
      /* contact point x = −r n (n from the wall into the grain): −F⊗x = r F⊗n */
      sxx[sk] += wc[q].fx * wc[q].nx * s->r[k];
      syy[sk] += wc[q].fy * wc[q].ny * s->r[k];
      sxy[sk] += wc[q].fx * wc[q].ny * s->r[k];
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
  free(s->acc_sxx);
  free(s->acc_syy);
  free(s->acc_sxy);
  s->acc_sxx = a;
  s->acc_syy = b;
  s->acc_sxy = c;
  s->acc_nslices = nslices;
  s->acc_samples = 0;
  return DL_OK;
}

long dl_sim_stress_nslices(const struct dl_sim *s) { return s->acc_nslices; }

void dl_sim_stress_accumulate(struct dl_sim *s) {
  const long ns = s->acc_nslices;
  if (ns < 1) return;
  double *t = malloc(3 * (size_t)ns * sizeof *t);
  if (!t) return;
  dl_sim_stress_profile(s, s->scene.diameter, ns, t, t + ns, t + 2 * ns);
  for (long q = 0; q < ns; q++) {
    s->acc_sxx[q] += t[q];
    s->acc_syy[q] += t[ns + q];
    s->acc_sxy[q] += t[2 * ns + q];
  }
  s->acc_samples++;
  free(t);
}

long dl_sim_stress_take(struct dl_sim *s, double *sxx, double *syy, double *sxy) {
  const long ns = s->acc_nslices, m = s->acc_samples;
  for (long q = 0; q < ns; q++) {
    sxx[q] = m ? s->acc_sxx[q] / (double)m : 0.0;
    syy[q] = m ? s->acc_syy[q] / (double)m : 0.0;
    sxy[q] = m ? s->acc_sxy[q] / (double)m : 0.0;
    s->acc_sxx[q] = s->acc_syy[q] = s->acc_sxy[q] = 0.0;
  }
  s->acc_samples = 0;
  return m;
}
