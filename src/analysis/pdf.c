/* pdf.c — normalised distribution σ·P(Δx/σ) of displacements and its shape (Fig. 3d).
 *
 * The histogram of u = (Δx − mean)/σ is a density in u; it is compared with the unit-
 * variance Gaussian g(u) = exp(−u²/2)/√(2π) and the unit-variance two-sided exponential
 * e(u) = exp(−√2 |u|)/√2 by the L1 distance over the histogram range, and the shape is
 * summarised by the kurtosis m4/σ⁴ (3 Gaussian, 6 exponential). */
#include "dilato/analysis.h"

#include <gsl/gsl_histogram.h>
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
  return DL_OK;
}
