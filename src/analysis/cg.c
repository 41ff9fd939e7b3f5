/* cg.c — coarse-grained continuum fields of one frame (Goldhirsch 2010; Weinhart et al.
 * 2012, "From discrete particles to continuum fields near a boundary").
 *
 * Every field is a sum over grains or contacts smoothed by a Gaussian kernel of standard
 * deviation w: φ(r) = exp(−|r|²/2w²) / (2π w²) for the 2-D maps, and its integral over x,
 * g(y) = exp(−y²/2w²) / (√(2π) w), for the profiles, which are the maps integrated across
 * the container and divided by its width L (so a profile is the width average of the map,
 * exactly). The contact stress of a contact is carried along a segment: for a pair from the
 * centre of j to the centre of i, for a wall from the contact point to the centre of the
 * grain, with the force f on i:
 *     σ_ab(r) = Σ_segments f_a Δ_b ∫_0^1 φ(r − P − sΔ) ds       (Δ = Q − P, compression > 0)
 * The segment integrals are exact (error functions). Then ∂_b σ_ab = Σ_i (m_i g_a − m_i
 * a_i) φ(r − r_i) + Σ_walls f_a φ(r − c): the momentum balance
 *     ∂σ_yx/∂x + ∂σ_yy/∂y = −ρ g + t_y,
 * with t the walls' force density (floor and side walls), holds to the grains' inertia at
 * every point, walls included. Integrated across the width: dσ̄_yy/dy = −ρ̄ g + t̄_y, the
 * Janssen balance with the side walls' friction in t̄_y. */
#include "dilato/analysis.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the kernel's reach: beyond this many w a contribution is < exp(−28) = 7e-13 of the peak */
#define DL_CG_REACH 7.5

/* erf(a) − erf(b) without the cancellation of two values near ±1 */
static double erf_diff(double a, double b) {
  if (a > 0 && b > 0) return erfc(b) - erfc(a);
  if (a < 0 && b < 0) return erfc(-a) - erfc(-b);
  return erf(a) - erf(b);
}

/* ∫_0^1 G(u − s ℓ) ds for the unit-mass 1-D Gaussian G of std w (ℓ may be < 0). */
static double seg_gauss_1d(double u, double l, double w) {
  const double s2w = M_SQRT2 * w;
  if (fabs(l) < 1e-9 * w) return exp(-0.5 * (u - 0.5 * l) * (u - 0.5 * l) / (w * w)) / (sqrt(2.0 * M_PI) * w);
  return 0.5 * erf_diff(u / s2w, (u - l) / s2w) / l;
}

static double gauss_1d(double u, double w) {
  return exp(-0.5 * u * u / (w * w)) / (sqrt(2.0 * M_PI) * w);
}

enum dl_status dl_cg_check(const struct dl_cg_frame *fr, double w, struct dl_error *err) {
  if (!fr || fr->n < 1 || !fr->pos || !fr->mass || !fr->area)
    return dl_error_set(err, DL_ERR_ARG, "cg: a frame needs grains (positions, masses, areas)");
  if (fr->ncontacts < 0 || (fr->ncontacts > 0 && !fr->contacts))
    return dl_error_set(err, DL_ERR_ARG, "cg: %ld contacts without a list", fr->ncontacts);
  if (!(w > 0) || !isfinite(w)) return dl_error_set(err, DL_ERR_ARG, "cg: kernel width %g must be > 0", w);
  if (!(fr->width > 0)) return dl_error_set(err, DL_ERR_ARG, "cg: container width %g must be > 0", fr->width);
  for (long k = 0; k < fr->ncontacts; k++) {
    const struct dl_cg_contact *c = &fr->contacts[k];
    if (c->i < 0 || c->i >= fr->n || c->j >= fr->n || c->j < -3 || c->j == c->i)
      return dl_error_set(err, DL_ERR_ARG, "cg: contact %ld joins grain %ld and %ld (grains 0..%ld, walls -1..-3)",
                          k, c->i, c->j, fr->n - 1);
  }
  return DL_OK;
}

/* the segment of contact c: from P to Q (Q the centre of i), force f on i */
static void contact_segment(const struct dl_cg_frame *fr, const struct dl_cg_contact *c, double *px,
                            double *py, double *qx, double *qy) {
  *qx = fr->pos[2 * c->i];
  *qy = fr->pos[2 * c->i + 1];
  if (c->j >= 0) {
    *px = fr->pos[2 * c->j];
    *py = fr->pos[2 * c->j + 1];
  } else {
    *px = c->cx;
    *py = c->cy;
  }
}

/* ------------------------------------------------------------------ profiles */

/* add value·g(y_k − y0) to out[k*stride] over the grid points within reach */
static void add_point_1d(const struct dl_cg_grid1 *gr, double y0, double value, double w, double *out,
                         long stride) {
  const double reach = DL_CG_REACH * w;
  long k0 = (long)ceil((y0 - reach - gr->y0) / gr->dy), k1 = (long)floor((y0 + reach - gr->y0) / gr->dy);
  if (k0 < 0) k0 = 0;
  if (k1 > gr->ny - 1) k1 = gr->ny - 1;
  for (long k = k0; k <= k1; k++) out[k * stride] += value * gauss_1d(gr->y0 + k * gr->dy - y0, w);
}

enum dl_status dl_cg_profile(const struct dl_cg_frame *fr, double w, const struct dl_cg_grid1 *gr,
                             struct dl_cg_fields *out, struct dl_error *err) {
  enum dl_status st = dl_cg_check(fr, w, err);
  if (st != DL_OK) return st;
  if (!gr || gr->ny < 1 || !(gr->dy > 0)) return dl_error_set(err, DL_ERR_ARG, "cg: empty profile grid");
  const long ny = gr->ny;
  double *mv = calloc((size_t)ny * 2, sizeof *mv); /* Σ m Δr g: momentum-like sums */
  if (!mv) return dl_error_set(err, DL_ERR_NOMEM, "cg: out of memory (%ld points)", ny);
  dl_cg_fields_zero(out, ny);
  const double L = fr->width;
  for (long i = 0; i < fr->n; i++) {
    const double y = fr->pos[2 * i + 1];
    if (!isfinite(y)) continue;
    add_point_1d(gr, y, fr->mass[i] / L, w, out->rho, 1);
    add_point_1d(gr, y, fr->area[i] / L, w, out->phi, 1);
    if (fr->disp) {
      add_point_1d(gr, y, fr->mass[i] * fr->disp[2 * i] / L, w, mv, 2);
      add_point_1d(gr, y, fr->mass[i] * fr->disp[2 * i + 1] / L, w, mv + 1, 2);
    }
  }
  const double reach = DL_CG_REACH * w;
  for (long k = 0; k < fr->ncontacts; k++) {
    const struct dl_cg_contact *c = &fr->contacts[k];
    double px, py, qx, qy;
    contact_segment(fr, c, &px, &py, &qx, &qy);
    const double dx = qx - px, dy = qy - py;
    const double lo = fmin(py, qy) - reach, hi = fmax(py, qy) + reach;
    long k0 = (long)ceil((lo - gr->y0) / gr->dy), k1 = (long)floor((hi - gr->y0) / gr->dy);
    if (k0 < 0) k0 = 0;
    if (k1 > ny - 1) k1 = ny - 1;
    for (long q = k0; q <= k1; q++) {
      const double I = seg_gauss_1d(gr->y0 + q * gr->dy - py, dy, w) / L;
      out->sxx[q] += c->fx * dx * I;
      out->sxy[q] += c->fx * dy * I;
      out->syx[q] += c->fy * dx * I;
      out->syy[q] += c->fy * dy * I;
    }
    /* ∂/∂y of σ_ay: f_a (g(y − P_y) − g(y − Q_y)) / L, exactly */
    add_point_1d(gr, py, c->fx / L, w, out->divx, 1);
    add_point_1d(gr, qy, -c->fx / L, w, out->divx, 1);
    add_point_1d(gr, py, c->fy / L, w, out->divy, 1);
    add_point_1d(gr, qy, -c->fy / L, w, out->divy, 1);
    if (c->j < 0) {
      double *tx = c->j == DL_CG_FLOOR ? out->tfx : out->twx, *ty = c->j == DL_CG_FLOOR ? out->tfy : out->twy;
      add_point_1d(gr, c->cy, c->fx / L, w, tx, 1);
      add_point_1d(gr, c->cy, c->fy / L, w, ty, 1);
    }
  }
  for (long q = 0; q < ny; q++) {
    out->ux[q] = out->rho[q] > 0 ? mv[2 * q] / out->rho[q] : NAN;
    out->uy[q] = out->rho[q] > 0 ? mv[2 * q + 1] / out->rho[q] : NAN;
    if (!fr->disp) out->ux[q] = out->uy[q] = NAN;
  }
  free(mv);
  return DL_OK;
}

/* ------------------------------------------------------------------ maps */

static double gauss_2d(double rx, double ry, double w) {
  return exp(-0.5 * (rx * rx + ry * ry) / (w * w)) / (2.0 * M_PI * w * w);
}

/* ∫_0^1 φ(r − P − sΔ) ds, r − P = (ux, uy) */
static double seg_gauss_2d(double ux, double uy, double dx, double dy, double w) {
  const double l = sqrt(dx * dx + dy * dy);
  if (l < 1e-9 * w) return gauss_2d(ux - 0.5 * dx, uy - 0.5 * dy, w);
  const double ex = dx / l, ey = dy / l;
  const double u = ux * ex + uy * ey, v = ux * ey - uy * ex;
  const double s2w = M_SQRT2 * w;
  return exp(-0.5 * v * v / (w * w)) / (2.0 * M_PI * w * w) * w * sqrt(M_PI / 2.0) *
         erf_diff(u / s2w, (u - l) / s2w) / l;
}

static void map_bounds(const struct dl_cg_grid2 *g, double xlo, double xhi, double ylo, double yhi, long *i0,
                       long *i1, long *j0, long *j1) {
  *i0 = (long)ceil((xlo - g->x0) / g->dx);
  *i1 = (long)floor((xhi - g->x0) / g->dx);
  *j0 = (long)ceil((ylo - g->y0) / g->dy);
  *j1 = (long)floor((yhi - g->y0) / g->dy);
  if (*i0 < 0) *i0 = 0;
  if (*j0 < 0) *j0 = 0;
  if (*i1 > g->nx - 1) *i1 = g->nx - 1;
  if (*j1 > g->ny - 1) *j1 = g->ny - 1;
}

enum dl_status dl_cg_map(const struct dl_cg_frame *fr, double w, const struct dl_cg_grid2 *g,
                         struct dl_cg_fields *out, struct dl_error *err) {
  enum dl_status st = dl_cg_check(fr, w, err);
  if (st != DL_OK) return st;
  if (!g || g->nx < 1 || g->ny < 1 || !(g->dx > 0) || !(g->dy > 0))
    return dl_error_set(err, DL_ERR_ARG, "cg: empty map grid");
  const long np = g->nx * g->ny;
  double *mv = calloc((size_t)np * 2, sizeof *mv);
  if (!mv) return dl_error_set(err, DL_ERR_NOMEM, "cg: out of memory (%ld points)", np);
  dl_cg_fields_zero(out, np);
  const double reach = DL_CG_REACH * w;
  long i0, i1, j0, j1;
  for (long p = 0; p < fr->n; p++) {
    const double x = fr->pos[2 * p], y = fr->pos[2 * p + 1];
    if (!isfinite(x) || !isfinite(y)) continue;
    map_bounds(g, x - reach, x + reach, y - reach, y + reach, &i0, &i1, &j0, &j1);
    for (long j = j0; j <= j1; j++)
      for (long i = i0; i <= i1; i++) {
        const long q = j * g->nx + i;
        const double ph = gauss_2d(g->x0 + i * g->dx - x, g->y0 + j * g->dy - y, w);
        out->rho[q] += fr->mass[p] * ph;
        out->phi[q] += fr->area[p] * ph;
        if (fr->disp) {
          mv[2 * q] += fr->mass[p] * fr->disp[2 * p] * ph;
          mv[2 * q + 1] += fr->mass[p] * fr->disp[2 * p + 1] * ph;
        }
      }
  }
  for (long k = 0; k < fr->ncontacts; k++) {
    const struct dl_cg_contact *c = &fr->contacts[k];
    double px, py, qx, qy;
    contact_segment(fr, c, &px, &py, &qx, &qy);
    const double dx = qx - px, dy = qy - py;
    map_bounds(g, fmin(px, qx) - reach, fmax(px, qx) + reach, fmin(py, qy) - reach, fmax(py, qy) + reach, &i0,
               &i1, &j0, &j1);
    for (long j = j0; j <= j1; j++)
      for (long i = i0; i <= i1; i++) {
        const long q = j * g->nx + i;
        const double I = seg_gauss_2d(g->x0 + i * g->dx - px, g->y0 + j * g->dy - py, dx, dy, w);
        out->sxx[q] += c->fx * dx * I;
        out->sxy[q] += c->fx * dy * I;
        out->syx[q] += c->fy * dx * I;
        out->syy[q] += c->fy * dy * I;
        /* ∂_b σ_ab = f_a (φ(r − P) − φ(r − Q)), exactly */
        const double rx = g->x0 + i * g->dx, ry = g->y0 + j * g->dy;
        const double dphi = gauss_2d(rx - px, ry - py, w) - gauss_2d(rx - qx, ry - qy, w);
        out->divx[q] += c->fx * dphi;
        out->divy[q] += c->fy * dphi;
        if (c->j < 0) {
          const double ph = gauss_2d(g->x0 + i * g->dx - c->cx, g->y0 + j * g->dy - c->cy, w);
          if (c->j == DL_CG_FLOOR) {
            out->tfx[q] += c->fx * ph;
            out->tfy[q] += c->fy * ph;
          } else {
            out->twx[q] += c->fx * ph;
            out->twy[q] += c->fy * ph;
          }
        }
      }
  }
  for (long q = 0; q < np; q++) {
    out->ux[q] = fr->disp && out->rho[q] > 0 ? mv[2 * q] / out->rho[q] : NAN;
    out->uy[q] = fr->disp && out->rho[q] > 0 ? mv[2 * q + 1] / out->rho[q] : NAN;
  }
  free(mv);
  return DL_OK;
}

/* ------------------------------------------------------------------ points */

enum dl_status dl_cg_points(const struct dl_cg_frame *fr, double w, const double *xy, long npts,
                            struct dl_cg_fields *out, struct dl_error *err) {
  enum dl_status st = dl_cg_check(fr, w, err);
  if (st != DL_OK) return st;
  if (!xy || npts < 1) return dl_error_set(err, DL_ERR_ARG, "cg: no points");
  dl_cg_fields_zero(out, npts);
  const double reach = DL_CG_REACH * w;
  for (long p = 0; p < fr->n; p++) {
    const double x = fr->pos[2 * p], y = fr->pos[2 * p + 1];
    for (long q = 0; q < npts; q++) {
      const double rx = xy[2 * q] - x, ry = xy[2 * q + 1] - y;
      if (fabs(rx) > reach || fabs(ry) > reach) continue;
      const double ph = gauss_2d(rx, ry, w);
      out->rho[q] += fr->mass[p] * ph;
      out->phi[q] += fr->area[p] * ph;
    }
  }
  for (long k = 0; k < fr->ncontacts; k++) {
    const struct dl_cg_contact *c = &fr->contacts[k];
    double px, py, qx, qy;
    contact_segment(fr, c, &px, &py, &qx, &qy);
    const double dx = qx - px, dy = qy - py;
    const double xlo = fmin(px, qx) - reach, xhi = fmax(px, qx) + reach;
    const double ylo = fmin(py, qy) - reach, yhi = fmax(py, qy) + reach;
    for (long q = 0; q < npts; q++) {
      const double rx = xy[2 * q], ry = xy[2 * q + 1];
      if (rx < xlo || rx > xhi || ry < ylo || ry > yhi) continue;
      const double I = seg_gauss_2d(rx - px, ry - py, dx, dy, w);
      out->sxx[q] += c->fx * dx * I;
      out->sxy[q] += c->fx * dy * I;
      out->syx[q] += c->fy * dx * I;
      out->syy[q] += c->fy * dy * I;
    }
  }
  for (long q = 0; q < npts; q++) out->ux[q] = out->uy[q] = NAN;
  return DL_OK;
}

/* ------------------------------------------------------------------ fields storage */

#define DL_CG_NFIELDS 14

enum dl_status dl_cg_fields_alloc(struct dl_cg_fields *f, long npoints, struct dl_error *err) {
  memset(f, 0, sizeof *f);
  double *b = calloc((size_t)npoints * DL_CG_NFIELDS, sizeof *b);
  if (!b) return dl_error_set(err, DL_ERR_NOMEM, "cg: out of memory (%ld points)", npoints);
  double **slot[DL_CG_NFIELDS] = {&f->rho, &f->phi, &f->ux,  &f->uy,  &f->sxx, &f->sxy,  &f->syx,
                                  &f->syy, &f->tfx, &f->tfy, &f->twx, &f->twy, &f->divx, &f->divy};
  for (int k = 0; k < DL_CG_NFIELDS; k++) *slot[k] = b + (size_t)k * (size_t)npoints;
  f->npoints = npoints;
  return DL_OK;
}

void dl_cg_fields_zero(struct dl_cg_fields *f, long npoints) {
  if (f->rho) memset(f->rho, 0, (size_t)npoints * DL_CG_NFIELDS * sizeof *f->rho);
}

void dl_cg_fields_free(struct dl_cg_fields *f) {
  free(f->rho);
  memset(f, 0, sizeof *f);
}

/* ------------------------------------------------------------------ the balance */

double dl_cg_balance(const struct dl_cg_fields *f, double gravity, long q, double *scale) {
  const double t = f->tfy[q] + f->twy[q];
  if (scale) *scale = fabs(f->rho[q] * gravity) + fabs(t) + fabs(f->divy[q]);
  return f->divy[q] + f->rho[q] * gravity - t;
}

/* ------------------------------------------------------------------ the width scan */

enum dl_status dl_cg_width_plateau(const double *w, const double *sens, long n, double threshold, long *lo,
                                   long *hi, struct dl_error *err) {
  if (!w || !sens || n < 2) return dl_error_set(err, DL_ERR_ARG, "cg: a width scan needs at least 2 widths");
  *lo = *hi = -1;
  long best = 0;
  for (long a = 0; a < n - 1; a++) {
    if (!(sens[a] < threshold)) continue;
    long b = a;
    while (b + 1 < n - 1 && sens[b + 1] < threshold) b++;
    /* the run of steps a..b spans widths w[a] .. w[b+1] */
    if (b - a + 1 > best) {
      best = b - a + 1;
      *lo = a;
      *hi = b + 1;
    }
    a = b;
  }
  return DL_OK;
}
