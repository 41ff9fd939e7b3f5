/* profile.c — vertical profiles of Fig. 2: δr(h), slices, and the two-regime breakpoint.
 *
 * Heights are binned in slices [h0 + k·dh, h0 + (k+1)·dh) (dh = one diameter in the
 * paper). The characteristic height h_c is the breakpoint of a continuous two-segment
 * least-squares fit y = a + b·u(h) + c·s + e·s², s = max(0, h − h_c) (u = sqrt h or h
 * below h_c, or a power law fitted in log space; for a plateau, u = 0 and e = 0:
 * constant, then straight; the hinge terms make the upper segment continuous with the
 * lower one), chosen among the profile's points and midpoints by least residual
 * (gsl_multifit_linear), with a profile interval [hc_lo, hc_hi] from the residuals.
 * The Janssen fit σ∞ (1 − exp(−(H − h)/λ)) gives the screening length λ, a second
 * measure of where σ_yy saturates that needs no breakpoint (docs/analysis.md). */
#include "dilato/analysis.h"

#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdlib.h>

long dl_profile_slice(double y, double h0, double dh, long nslices) {
  if (!isfinite(y) || !(dh > 0)) return -1;
  double k = floor((y - h0) / dh);
  if (k < 0 || k >= (double)nslices) return -1;
  return (long)k;
}

enum dl_status dl_profile_displacement_add(const double *p0, const double *p1, long n, double h0,
                                           double dh, long nslices, double *sum, long *count,
                                           struct dl_error *err) {
  if (!p0 || !p1 || !sum || !count || n < 0 || nslices < 1 || !(dh > 0))
    return dl_error_set(err, DL_ERR_ARG, "displacement profile: bad arguments (n = %ld, "
                        "nslices = %ld, dh = %g)", n, nslices, dh);
  for (long i = 0; i < n; i++) {
    long k = dl_profile_slice(p0[2 * i + 1], h0, dh, nslices);
    if (k < 0) continue;
    double dx = p1[2 * i] - p0[2 * i], dy = p1[2 * i + 1] - p0[2 * i + 1];
    sum[k] += sqrt(dx * dx + dy * dy);
    count[k]++;
  }
  return DL_OK;
}

static double hinge_u(enum dl_hinge_lower lower, double h) {
  switch (lower) {
    case DL_HINGE_SQRT: return sqrt(h > 0 ? h : 0);
    case DL_HINGE_LINEAR: return h;
    case DL_HINGE_POWER: return log10(h);
    case DL_HINGE_CONST: break;
  }
  return 0;
}

enum dl_status dl_profile_breakpoint(const double *h, const double *y, long n,
                                     enum dl_hinge_lower lower, long min_points,
                                     struct dl_hinge_fit *out, struct dl_error *err) {
  if (!h || !y || !out || n < 1)
    return dl_error_set(err, DL_ERR_ARG, "breakpoint: empty profile");
  if (lower != DL_HINGE_CONST && lower != DL_HINGE_SQRT && lower != DL_HINGE_LINEAR &&
      lower != DL_HINGE_POWER)
    return dl_error_set(err, DL_ERR_ARG, "breakpoint: unknown lower regime %d", (int)lower);
  /* a plateau below h_c is followed by a straight segment (the unscreened, nearly
   * hydrostatic top: a free curvature there lets the fit bend the whole Janssen profile
   * and pull h_c down to the noisy bottom slices); the other regimes keep c·s + e·s² */
  const int quad = lower != DL_HINGE_CONST;
  size_t p = lower == DL_HINGE_CONST ? 2 : 4;
  if (min_points < (long)p - 1) min_points = (long)p - 1; /* >= parameters per side */
  double *hs = malloc((size_t)n * sizeof *hs), *ys = malloc((size_t)n * sizeof *ys);
  if (!hs || !ys) {
    free(hs);
    free(ys);
    return dl_error_set(err, DL_ERR_NOMEM, "breakpoint: out of memory");
  }
  long m = 0;
  for (long i = 0; i < n; i++) {
    if (!isfinite(y[i]) || !isfinite(h[i])) continue;
    if (lower == DL_HINGE_POWER && !(y[i] > 0 && h[i] > 0)) continue;
    if (m > 0 && !(h[i] > hs[m - 1])) {
      free(hs);
      free(ys);
      return dl_error_set(err, DL_ERR_ARG, "breakpoint: heights not increasing at h[%ld] = %g",
                          i, h[i]);
    }
    hs[m] = h[i];
    ys[m] = lower == DL_HINGE_POWER ? log10(y[i]) : y[i];
    m++;
  }
  if (m < 2 * min_points) {
    free(hs);
    free(ys);
    return dl_error_set(err, DL_ERR_ARG,
                        "breakpoint: %ld finite point(s), need >= %ld (%ld per regime)", m,
                        2 * min_points, min_points);
  }
  gsl_matrix *X = gsl_matrix_alloc((size_t)m, p), *cov = gsl_matrix_alloc(p, p);
  gsl_vector *yv = gsl_vector_alloc((size_t)m), *c = gsl_vector_alloc(p);
  gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)m, p);
  enum dl_status st = DL_OK;
  if (!X || !cov || !yv || !c || !ws) {
    st = dl_error_set(err, DL_ERR_NOMEM, "breakpoint: out of memory");
    goto done;
  }
  for (long i = 0; i < m; i++) gsl_vector_set(yv, (size_t)i, ys[i]);
  double best = INFINITY;
  /* rss of every candidate, for the profile interval of h_c */
  long ncand = 2 * (m - 2 * min_points + 1) + 2, nc = 0;
  double *crss = malloc((size_t)(ncand > 0 ? ncand : 1) * sizeof *crss);
  double *chc = malloc((size_t)(ncand > 0 ? ncand : 1) * sizeof *chc);
  if (!crss || !chc) {
    free(crss);
    free(chc);
    st = dl_error_set(err, DL_ERR_NOMEM, "breakpoint: out of memory");
    goto done;
  }
  /* candidates: point j and the midpoint after it; lower side holds points 0..j */
  for (long j = min_points - 1; j <= m - min_points - 1; j++) {
    for (int half = 0; half < 2; half++) {
      double hc = half ? 0.5 * (hs[j] + hs[j + 1]) : hs[j];
      for (long i = 0; i < m; i++) {
        size_t col = 0;
        gsl_matrix_set(X, (size_t)i, col++, 1.0);
        if (p == 4) gsl_matrix_set(X, (size_t)i, col++, hinge_u(lower, hs[i]));
        double dh = hs[i] > hc ? hs[i] - hc : 0.0;
        gsl_matrix_set(X, (size_t)i, col++, dh);
        if (quad) gsl_matrix_set(X, (size_t)i, col, dh * dh);
      }
      double chisq;
      if (gsl_multifit_linear(X, yv, c, cov, &chisq, ws) != 0) continue;
      crss[nc] = chisq;
      chc[nc++] = hc;
      if (chisq < best) {
        best = chisq;
        out->hc = hc;
        out->a = gsl_vector_get(c, 0);
        out->b = p == 4 ? gsl_vector_get(c, 1) : 0.0;
        out->c = gsl_vector_get(c, quad ? p - 2 : p - 1);
        out->e = quad ? gsl_vector_get(c, p - 1) : 0.0;
        out->rss = chisq;
        out->npts = m;
        out->lower = lower;
      }
    }
  }
  if (!isfinite(best)) {
    st = dl_error_set(err, DL_ERR_ARG, "breakpoint: no candidate could be fitted");
  } else {
    /* one extra parameter (h_c) beyond the p linear ones */
    double dof = (double)m - (double)p - 1.0, var = dof > 0 ? best / dof : 0.0;
    out->hc_lo = out->hc_hi = out->hc;
    for (long q = 0; q < nc; q++)
      if (crss[q] - best <= 4.0 * var) {
        if (chc[q] < out->hc_lo) out->hc_lo = chc[q];
        if (chc[q] > out->hc_hi) out->hc_hi = chc[q];
      }
    out->at_edge = nc > 0 && (out->hc_lo <= chc[0] || out->hc_hi >= chc[nc - 1]);
  }
  free(crss);
  free(chc);
done:
  gsl_multifit_linear_free(ws);
  gsl_vector_free(c);
  gsl_vector_free(yv);
  gsl_matrix_free(cov);
  gsl_matrix_free(X);
  free(hs);
  free(ys);
  return st;
}

double dl_hinge_eval(const struct dl_hinge_fit *f, double h) {
  if (!f || !isfinite(f->hc)) return NAN;
  double s = h > f->hc ? h - f->hc : 0.0;
  double Y = f->a + (f->lower == DL_HINGE_CONST ? 0.0 : f->b * hinge_u(f->lower, h)) + f->c * s +
             f->e * s * s;
  return f->lower == DL_HINGE_POWER ? pow(10.0, Y) : Y;
}

void dl_select_band(const double *pos, long n, double y0, double y1, long *ids, long *nsel) {
  long k = 0;
  for (long i = 0; i < n; i++)
    if (pos[2 * i + 1] >= y0 && pos[2 * i + 1] < y1) ids[k++] = i;
  *nsel = k;
}

/* rss of the Janssen form at screening length lam, with its best σ∞ (closed form) */
static double janssen_rss(const double *h, const double *y, long n, double H, double lam,
                          double *sinf) {
  double sgg = 0, sgy = 0;
  for (long i = 0; i < n; i++) {
    if (!isfinite(y[i]) || !(h[i] < H)) continue;
    double g = -expm1(-(H - h[i]) / lam);
    sgg += g * g;
    sgy += g * y[i];
  }
  double a = sgg > 0 ? sgy / sgg : 0, rss = 0;
  for (long i = 0; i < n; i++) {
    if (!isfinite(y[i]) || !(h[i] < H)) continue;
    double d = y[i] + a * expm1(-(H - h[i]) / lam);
    rss += d * d;
  }
  if (sinf) *sinf = a;
  return rss;
}

enum dl_status dl_profile_janssen(const double *h, const double *y, long n, double H,
                                  double lam_min, double lam_max, struct dl_janssen_fit *out,
                                  struct dl_error *err) {
  if (!h || !y || !out || n < 1 || !isfinite(H) || !(lam_min > 0) || !(lam_max > lam_min))
    return dl_error_set(err, DL_ERR_ARG, "Janssen fit: bad arguments (n = %ld, H = %g, "
                        "lambda range [%g, %g])", n, H, lam_min, lam_max);
  long m = 0;
  for (long i = 0; i < n; i++) m += isfinite(y[i]) && h[i] < H;
  if (m < 3)
    return dl_error_set(err, DL_ERR_ARG, "Janssen fit: %ld finite points below H = %g, need 3",
                        m, H);
  enum { NG = 2001 };
  double rg[NG];
  const double l0 = log(lam_min), dl = (log(lam_max) - l0) / (NG - 1);
  long best = 0;
  for (long k = 0; k < NG; k++) {
    rg[k] = janssen_rss(h, y, n, H, exp(l0 + dl * (double)k), NULL);
    if (rg[k] < rg[best]) best = k;
  }
  /* golden section in log λ between the grid neighbours of the best point */
  double a = l0 + dl * (double)(best > 0 ? best - 1 : 0);
  double b = l0 + dl * (double)(best < NG - 1 ? best + 1 : NG - 1);
  const double gr = 0.5 * (sqrt(5.0) - 1);
  double c = b - gr * (b - a), d = a + gr * (b - a);
  double fc = janssen_rss(h, y, n, H, exp(c), NULL), fd = janssen_rss(h, y, n, H, exp(d), NULL);
  for (int it = 0; it < 100 && b - a > 1e-12; it++) {
    if (fc < fd) { b = d; d = c; fd = fc; c = b - gr * (b - a); fc = janssen_rss(h, y, n, H, exp(c), NULL); }
    else         { a = c; c = d; fc = fd; d = a + gr * (b - a); fd = janssen_rss(h, y, n, H, exp(d), NULL); }
  }
  double lb = 0.5 * (a + b), sinf;
  double rss = janssen_rss(h, y, n, H, exp(lb), &sinf);
  if (rg[best] < rss) { lb = l0 + dl * (double)best; rss = janssen_rss(h, y, n, H, exp(lb), &sinf); }
  const double tol = rss + 4.0 * rss / (double)(m > 2 ? m - 2 : 1);
  long lo = best, hi = best;
  while (lo > 0 && rg[lo - 1] < tol) lo--;
  while (hi < NG - 1 && rg[hi + 1] < tol) hi++;
  *out = (struct dl_janssen_fit){.lambda = exp(lb), .sigma_inf = sinf, .H = H, .rss = rss,
                                 .npts = m, .lambda_lo = exp(l0 + dl * (double)lo),
                                 .lambda_hi = exp(l0 + dl * (double)hi),
                                 .at_edge = lo == 0 || hi == NG - 1};
  return DL_OK;
}

double dl_janssen_eval(const struct dl_janssen_fit *f, double h) {
  if (!(h < f->H)) return 0;
  return -f->sigma_inf * expm1(-(f->H - h) / f->lambda);
}
