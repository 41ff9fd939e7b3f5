/* pdf.c — normalised distribution σ·P(Δx/σ) of displacements and its shape (Fig. 3d).
 *
 * The histogram of u = (Δx − mean)/σ is a density in u; it is compared with the unit-
 * variance Gaussian g(u) = exp(−u²/2)/√(2π) and the unit-variance two-sided exponential
 * e(u) = exp(−√2 |u|)/√2 by the L1 distance over the histogram range, with the kurtosis
 * m4/σ⁴ (3 Gaussian, 6 exponential) beside it. The shape is called from the distances
 * only: the nearer reference, when it is nearer by more than DL_PDF_MARGIN_SE standard
 * errors of the difference (a moving-block bootstrap over frames, since the samples of
 * one frame and of neighbouring frames are correlated) and nearer than half the
 * distance between the two references; otherwise "undecided" or "neither". The
 * kurtosis decides nothing: a histogram can sit between 3 and 6 and be nearer the
 * exponential over the whole range (docs/analysis.md §4). */
#include "dilato/analysis.h"

#include <gsl/gsl_histogram.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>

double dl_pdf_gauss(double u) { return exp(-0.5 * u * u) / sqrt(2.0 * 3.14159265358979323846); }
double dl_pdf_expo(double u) { return exp(-sqrt(2.0) * fabs(u)) / sqrt(2.0); }

enum dl_status dl_pdf_scaled(const double *dx, long n, long nbins, double umax, double *u,
                             double *p, struct dl_pdf_stats *st, struct dl_error *err) {
  if (!dx || !u || !p || !st) return dl_error_set(err, DL_ERR_ARG, "pdf: null argument");
  if (n < 4) return dl_error_set(err, DL_ERR_ARG, "pdf: %ld sample(s), need >= 4", n);
  if (nbins < 1 || !(umax > 0))
    return dl_error_set(err, DL_ERR_ARG, "pdf: nbins = %ld, umax = %g must be > 0", nbins, umax);
  double mean = gsl_stats_mean(dx, 1, (size_t)n);
  double sd = gsl_stats_sd_m(dx, 1, (size_t)n, mean);
  if (!(sd > 0) || !isfinite(sd))
    return dl_error_set(err, DL_ERR_ARG, "pdf: standard deviation %g of %ld samples is not > 0",
                        sd, n);
  /* kurtosis about the mean with the same σ: gsl returns the excess m4/σ⁴ − 3 */
  double kurt = gsl_stats_kurtosis_m_sd(dx, 1, (size_t)n, mean, sd) + 3.0;
  gsl_histogram *hist = gsl_histogram_alloc((size_t)nbins);
  if (!hist) return dl_error_set(err, DL_ERR_NOMEM, "pdf: out of memory");
  gsl_histogram_set_ranges_uniform(hist, -umax, umax);
  long outside = 0;
  for (long i = 0; i < n; i++) {
    double v = (dx[i] - mean) / sd;
    if (gsl_histogram_increment(hist, v) != 0) outside++;
  }
  double du = 2 * umax / (double)nbins, l1g = 0, l1e = 0;
  for (long k = 0; k < nbins; k++) {
    double lo, hi;
    gsl_histogram_get_range(hist, (size_t)k, &lo, &hi);
    u[k] = 0.5 * (lo + hi);
    p[k] = gsl_histogram_get(hist, (size_t)k) / ((double)n * du);
    l1g += fabs(p[k] - dl_pdf_gauss(u[k])) * du;
    l1e += fabs(p[k] - dl_pdf_expo(u[k])) * du;
  }
  gsl_histogram_free(hist);
  st->n = n;
  st->mean = mean;
  st->sd = sd;
  st->kurtosis = kurt;
  st->l1_gauss = l1g;
  st->l1_expo = l1e;
  st->outside = outside;
  st->l1_gauss_err = st->l1_expo_err = st->l1_diff_err = st->kurtosis_err = NAN;
  st->nboot = 0;
  return DL_OK;
}

const char *dl_pdf_shape_str(enum dl_pdf_shape s) {
  switch (s) {
    case DL_PDF_UNDECIDED: return "undecided";
    case DL_PDF_GAUSSIAN: return "gaussian";
    case DL_PDF_EXPONENTIAL: return "exponential";
    case DL_PDF_NEITHER: return "neither";
  }
  return "unknown";
}

double dl_pdf_ref_distance(long nbins, double umax) {
  if (nbins < 1 || !(umax > 0)) return NAN;
  double du = 2 * umax / (double)nbins, d = 0;
  for (long k = 0; k < nbins; k++) {
    double u = -umax + du * ((double)k + 0.5);
    d += fabs(dl_pdf_gauss(u) - dl_pdf_expo(u)) * du;
  }
  return d;
}

enum dl_pdf_shape dl_pdf_shape_call(const struct dl_pdf_stats *st, double margin_se, double max_dist) {
  if (!st || !isfinite(st->l1_diff_err) || !isfinite(st->l1_gauss) || !isfinite(st->l1_expo))
    return DL_PDF_UNDECIDED;
  double diff = st->l1_gauss - st->l1_expo;
  if (!(fabs(diff) > margin_se * st->l1_diff_err)) return DL_PDF_UNDECIDED;
  double win = diff < 0 ? st->l1_gauss : st->l1_expo;
  if (!(win < max_dist)) return DL_PDF_NEITHER;
  return diff < 0 ? DL_PDF_GAUSSIAN : DL_PDF_EXPONENTIAL;
}

/* one replicate's statistics from the groups gs[0..nb-1] (each a run of `block` groups) */
static void boot_stats(const double *dx, const long *start, long nb, const long *gs, long block,
                       long nbins, double umax, double *hist, double *l1g, double *l1e, double *kurt) {
  double s = 0, m = 0;
  long cnt = 0;
  for (long b = 0; b < nb; b++)
    for (long g = gs[b]; g < gs[b] + block; g++)
      for (long i = start ? start[g] : g; i < (start ? start[g + 1] : g + 1); i++) s += dx[i], cnt++;
  *l1g = *l1e = *kurt = NAN;
  if (cnt < 4) return;
  m = s / (double)cnt;
  double m2 = 0, m4 = 0;
  for (long b = 0; b < nb; b++)
    for (long g = gs[b]; g < gs[b] + block; g++)
      for (long i = start ? start[g] : g; i < (start ? start[g + 1] : g + 1); i++) {
        double v = dx[i] - m;
        m2 += v * v;
        m4 += v * v * v * v;
      }
  double var = m2 / (double)(cnt - 1); /* as gsl_stats_sd_m and gsl_stats_kurtosis_m_sd */
  if (!(var > 0)) return;
  double sd = sqrt(var), du = 2 * umax / (double)nbins;
  *kurt = (m4 / (double)cnt) / (var * var);
  for (long k = 0; k < nbins; k++) hist[k] = 0;
  for (long b = 0; b < nb; b++)
    for (long g = gs[b]; g < gs[b] + block; g++)
      for (long i = start ? start[g] : g; i < (start ? start[g + 1] : g + 1); i++) {
        double v = (dx[i] - m) / sd;
        if (v >= -umax && v < umax) {
          long k = (long)floor((v + umax) / du);
          if (k >= nbins) k = nbins - 1;
          hist[k] += 1;
        }
      }
  double a = 0, e = 0;
  for (long k = 0; k < nbins; k++) {
    double u = -umax + du * ((double)k + 0.5), p = hist[k] / ((double)cnt * du);
    a += fabs(p - dl_pdf_gauss(u)) * du;
    e += fabs(p - dl_pdf_expo(u)) * du;
  }
  *l1g = a, *l1e = e;
}

enum dl_status dl_pdf_bootstrap(const double *dx, long n, const long *start, long ngroups,
                                long block, long nboot, unsigned long seed, long nbins,
                                double umax, struct dl_pdf_stats *st, struct dl_error *err) {
  if (!dx || !st) return dl_error_set(err, DL_ERR_ARG, "pdf bootstrap: null argument");
  if (!start) ngroups = n;
  if (n < 4 || ngroups < 1 || block < 1 || block > ngroups || nboot < 2 || nbins < 1 || !(umax > 0))
    return dl_error_set(err, DL_ERR_ARG,
                        "pdf bootstrap: n = %ld, groups = %ld, block = %ld, replicates = %ld, "
                        "bins = %ld, umax = %g: need n >= 4, 1 <= block <= groups, replicates >= 2",
                        n, ngroups, block, nboot, nbins, umax);
  if (start && (start[0] != 0 || start[ngroups] != n))
    return dl_error_set(err, DL_ERR_ARG, "pdf bootstrap: groups cover %ld … %ld, not the %ld samples",
                        start[0], start[ngroups], n);
  long nb = (ngroups + block - 1) / block;
  long *gs = malloc((size_t)nb * sizeof *gs);
  double *hist = malloc((size_t)nbins * sizeof *hist);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  if (!gs || !hist || !r) {
    free(gs), free(hist);
    if (r) gsl_rng_free(r);
    return dl_error_set(err, DL_ERR_NOMEM, "pdf bootstrap: out of memory");
  }
  gsl_rng_set(r, seed);
  double sg = 0, sg2 = 0, se = 0, se2 = 0, sd_ = 0, sd2 = 0, sk = 0, sk2 = 0;
  long ok = 0;
  for (long t = 0; t < nboot; t++) {
    for (long b = 0; b < nb; b++) gs[b] = (long)gsl_rng_uniform_int(r, (unsigned long)(ngroups - block + 1));
    double g, e, k;
    boot_stats(dx, start, nb, gs, block, nbins, umax, hist, &g, &e, &k);
    if (!isfinite(g) || !isfinite(e) || !isfinite(k)) continue;
    sg += g, sg2 += g * g, se += e, se2 += e * e, sd_ += g - e, sd2 += (g - e) * (g - e), sk += k, sk2 += k * k;
    ok++;
  }
  gsl_rng_free(r);
  free(gs), free(hist);
  if (ok < 2) return dl_error_set(err, DL_ERR_ARG, "pdf bootstrap: %ld usable replicate(s) of %ld", ok, nboot);
#define DL__SD(s, s2) sqrt(fmax(0.0, ((s2) - (s) * (s) / (double)ok) / (double)(ok - 1)))
  st->l1_gauss_err = DL__SD(sg, sg2);
  st->l1_expo_err = DL__SD(se, se2);
  st->l1_diff_err = DL__SD(sd_, sd2);
  st->kurtosis_err = DL__SD(sk, sk2);
#undef DL__SD
  st->nboot = ok;
  return DL_OK;
}
