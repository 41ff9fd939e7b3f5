/* msd.c — mean square horizontal displacement per grain and per slice (Fig. 3a, Fig. 4).
 *
 * The time-origin average of one series of length T is
 *   MSD(m) = 1/(T−m) Σ_t (x_{t+m} − x_t)² = S1(m) − 2 S2(m)/(T−m),
 * with S1 a running sum of squares and S2 the autocorrelation Σ_t x_t x_{t+m}, which we
 * get by Wiener–Khinchin: real radix-2 FFT of x zero-padded to P >= 2T (no wrap-around),
 * |X|², inverse FFT (Calandrini et al., "nMoldyn", J. Chim. Phys. 2011; Kneller 1995).
 * The series mean is subtracted first (the MSD does not change; rounding does). */
#include "dilato/analysis.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct dl_msd_work {
  long T;      /* series length                                    */
  size_t P;    /* padded FFT length, power of 2 >= 2T             */
  double *buf; /* [P] FFT buffer                                   */
  double *sq;  /* [T] squares of the centred series               */
};

enum dl_status dl_msd_work_new(long T, struct dl_msd_work **out, struct dl_error *err) {
  if (!out || T < 1) return dl_error_set(err, DL_ERR_ARG, "msd: series length %ld < 1", T);
  struct dl_msd_work *w = calloc(1, sizeof *w);
  if (!w) return dl_error_set(err, DL_ERR_NOMEM, "msd: out of memory");
  w->T = T;
  w->P = 2;
  while (w->P < 2 * (size_t)T) w->P *= 2;
  w->buf = malloc(w->P * sizeof *w->buf);
  w->sq = malloc((size_t)T * sizeof *w->sq);
  if (!w->buf || !w->sq) {
    dl_msd_work_free(w);
    return dl_error_set(err, DL_ERR_NOMEM, "msd: out of memory (T = %ld)", T);
  }
  *out = w;
  return DL_OK;
}

void dl_msd_work_free(struct dl_msd_work *w) {
  if (!w) return;
  free(w->buf);
  free(w->sq);
  free(w);
}

void dl_msd_fft(struct dl_msd_work *w, const double *x, long stride, double *msd) {
  const long T = w->T;
  const size_t P = w->P;
  double mean = 0;
  for (long t = 0; t < T; t++) mean += x[t * stride];
  mean /= (double)T;
  double tot = 0;
  for (long t = 0; t < T; t++) {
    double v = x[t * stride] - mean;
    w->buf[t] = v;
    w->sq[t] = v * v;
    tot += v * v;
  }
  memset(w->buf + T, 0, (P - (size_t)T) * sizeof *w->buf);
  gsl_fft_real_radix2_transform(w->buf, 1, P); /* halfcomplex: re_k at k, im_k at P-k */
  w->buf[0] *= w->buf[0];
  w->buf[P / 2] *= w->buf[P / 2];
  for (size_t k = 1; k < P / 2; k++) {
    double re = w->buf[k], im = w->buf[P - k];
    w->buf[k] = re * re + im * im;
    w->buf[P - k] = 0;
  }
  gsl_fft_halfcomplex_radix2_inverse(w->buf, 1, P); /* buf[m] = Σ_t x_t x_{t+m} */
  double q = 2 * tot;
  msd[0] = 0;
  for (long m = 1; m < T; m++) {
    q -= w->sq[m - 1] + w->sq[T - m];
    double v = (q - 2 * w->buf[m]) / (double)(T - m);
    msd[m] = v > 0 ? v : 0; /* rounding can leave -1e-17 where the MSD is 0 */
  }
}

void dl_msd_direct(const double *x, long stride, long T, double *msd) {
  msd[0] = 0;
  for (long m = 1; m < T; m++) {
    double s = 0;
    for (long t = 0; t + m < T; t++) {
      double d = x[(t + m) * stride] - x[t * stride];
      s += d * d;
    }
    msd[m] = s / (double)(T - m);
  }
}

enum dl_status dl_msd_slices(const double *xs, const double *h, long n, long T, double h0,
                             double dh, long nslices, double *msd, long *count,
                             struct dl_error *err) {
  if (!xs || !h || !msd || !count || n < 0 || nslices < 1 || !(dh > 0))
    return dl_error_set(err, DL_ERR_ARG, "msd slices: bad arguments (n = %ld, nslices = %ld, "
                        "dh = %g)", n, nslices, dh);
  struct dl_msd_work *w = NULL;
  enum dl_status st = dl_msd_work_new(T, &w, err);
  if (st != DL_OK) return st;
  double *one = malloc((size_t)T * sizeof *one);
  if (!one) {
    dl_msd_work_free(w);
    return dl_error_set(err, DL_ERR_NOMEM, "msd slices: out of memory");
  }
  memset(msd, 0, (size_t)nslices * (size_t)T * sizeof *msd);
  memset(count, 0, (size_t)nslices * sizeof *count);
  for (long i = 0; i < n; i++) {
    long k = dl_profile_slice(h[i], h0, dh, nslices);
    if (k < 0) continue;
    dl_msd_fft(w, xs + (size_t)i * (size_t)T, 1, one);
    double *row = msd + (size_t)k * (size_t)T;
    for (long m = 0; m < T; m++) row[m] += one[m];
    count[k]++;
  }
  for (long k = 0; k < nslices; k++) {
    double *row = msd + (size_t)k * (size_t)T;
    for (long m = 0; m < T; m++) row[m] = count[k] > 0 ? row[m] / (double)count[k] : NAN;
  }
  free(one);
  dl_msd_work_free(w);
  return DL_OK;
}

enum dl_status dl_msd_diffusion(const double *tau, const double *msd, long n, double tmin,
                                double tmax, struct dl_diffusion *out, struct dl_error *err) {
  struct dl_fit_line f;
  enum dl_status st = dl_fit_line_window(tau, msd, n, tmin, tmax, 0, &f, err);
  if (st != DL_OK) return st;
  out->D = 0.5 * f.slope;
  out->D_err = 0.5 * f.slope_err;
  out->c = f.intercept;
  out->c_err = f.intercept_err;
  out->npts = f.npts;
  return DL_OK;
}
