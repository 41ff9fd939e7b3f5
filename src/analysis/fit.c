/* fit.c — straight-line least-squares fits over a window of points.
 *
 * One helper behind every fitted number of the analysis: power-law exponents of the
 * MSD (log–log), the diffusion coefficient (linear), anything else that is a line.
 * It wraps gsl_fit_linear, whose covariance is estimated from the scatter of the
 * points about the fitted line. */
#include "dilato/analysis.h"

#include <gsl/gsl_fit.h>
#include <math.h>
#include <stdlib.h>

enum dl_status dl_fit_line_window(const double *x, const double *y, long n, double xmin,
                                  double xmax, int loglog, struct dl_fit_line *out,
                                  struct dl_error *err) {
  if (!x || !y || !out || n < 0)
    return dl_error_set(err, DL_ERR_ARG, "dl_fit_line_window: null array or n < 0");
  if (!(xmin <= xmax))
    return dl_error_set(err, DL_ERR_ARG, "fit window [%g, %g] is empty", xmin, xmax);
  double *xs = malloc((size_t)(n > 0 ? n : 1) * sizeof *xs);
  double *ys = malloc((size_t)(n > 0 ? n : 1) * sizeof *ys);
  if (!xs || !ys) {
    free(xs);
    free(ys);
    return dl_error_set(err, DL_ERR_NOMEM, "dl_fit_line_window: out of memory");
  }
  long m = 0;
  for (long i = 0; i < n; i++) {
    if (!(x[i] >= xmin && x[i] <= xmax) || !isfinite(y[i])) continue;
    if (loglog) {
      if (!(x[i] > 0.0 && y[i] > 0.0)) continue;
      xs[m] = log10(x[i]);
      ys[m] = log10(y[i]);
    } else {
      xs[m] = x[i];
      ys[m] = y[i];
    }
    m++;
  }
  enum dl_status st = DL_OK;
  if (m < 2) {
    st = dl_error_set(err, DL_ERR_ARG, "fit window [%g, %g] holds %ld usable point(s), need >= 2",
                      xmin, xmax, m);
  } else {
    double c0, c1, cov00, cov01, cov11, sumsq;
    gsl_fit_linear(xs, 1, ys, 1, (size_t)m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    out->intercept = c0;
    out->slope = c1;
    out->intercept_err = m >= 3 ? sqrt(cov00) : NAN;
    out->slope_err = m >= 3 ? sqrt(cov11) : NAN;
    out->sumsq = sumsq;
    out->npts = m;
  }
  free(xs);
  free(ys);
  return st;
}
