/* test_analysis_msd.c — FFT MSD against the direct sum, a random walk of known D, and a
 * caged walk (harmonic trap around a slowly diffusing centre) with a plateau. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "dilato/analysis.h"
#include "dl_test.h"

static void test_fft_equals_direct(gsl_rng *r) {
  enum { T = 257 }; /* not a power of two */
  double x[T], a[T], b[T];
  x[0] = 1000.0; /* large offset: the FFT path must centre the series */
  for (int t = 1; t < T; t++) x[t] = x[t - 1] + gsl_ran_gaussian(r, 1.0);
  struct dl_msd_work *w = NULL;
  struct dl_error err = {0};
  DL_CHECK(dl_msd_work_new(T, &w, &err) == DL_OK);
  dl_msd_fft(w, x, 1, a);
  dl_msd_direct(x, 1, T, b);
  double worst = 0;
  for (int m = 1; m < T; m++) {
    double rel = fabs(a[m] - b[m]) / fabs(b[m]);
    if (rel > worst) worst = rel;
  }
  DL_CHECK_MSG(worst < 1e-10, "max relative FFT/direct difference %.3e", worst);
  DL_CHECK(a[0] == 0.0);
  /* strided input (column of a [T][2] array) gives the same numbers */
  static double xy[T][2];
  for (int t = 0; t < T; t++) xy[t][0] = x[t], xy[t][1] = -1.0;
  dl_msd_fft(w, &xy[0][0], 2, b);
  for (int m = 1; m < T; m++) DL_CHECK_REL(b[m], a[m], 1e-15);
  dl_msd_work_free(w);
  DL_CHECK(dl_msd_work_new(0, &w, &err) == DL_ERR_ARG);
}

/* Random walk with steps N(0, 2D): D from the long-lag fit within 3 standard errors.
 * The honest error: the least-squares slope is linear in the MSD values, so the slope
 * of the grain-averaged MSD equals the mean of the per-grain slopes, and grains are
 * independent -> SE = sd(per-grain D)/sqrt(N). (GSL's fit error, from the scatter of
 * strongly correlated lags, is much smaller and is not used for the check.) */
static void test_random_walk(gsl_rng *r) {
  const long N = 400, T = 1000;
  const double D = 0.5;
  double *xs = malloc((size_t)(N * T) * sizeof *xs), *h = malloc((size_t)N * sizeof *h);
  double *msd = malloc((size_t)T * sizeof *msd), *one = malloc((size_t)T * sizeof *one);
  double *tau = malloc((size_t)T * sizeof *tau), *Dg = malloc((size_t)N * sizeof *Dg);
  for (long m = 0; m < T; m++) tau[m] = (double)m;
  double s1 = 0;
  for (long i = 0; i < N; i++) {
    h[i] = 0.5;
    xs[i * T] = 0;
    for (long t = 1; t < T; t++) {
      double step = gsl_ran_gaussian(r, sqrt(2 * D));
      xs[i * T + t] = xs[i * T + t - 1] + step;
      s1 += step * step;
    }
  }
  long count = 0;
  struct dl_error err = {0};
  DL_CHECK(dl_msd_slices(xs, h, N, T, 0.0, 1.0, 1, msd, &count, &err) == DL_OK);
  DL_CHECK(count == N);
  /* lag 1 is the mean squared step: 2D within 4 SE, SE = 2D·sqrt(2/(N(T-1))) */
  DL_CHECK_NEAR(msd[1], 2 * D, 4 * 2 * D * sqrt(2.0 / (double)(N * (T - 1))));
  DL_CHECK_REL(msd[1], s1 / (double)(N * (T - 1)), 1e-10);
  const double tmin = T / 10.0, tmax = T / 4.0;
  struct dl_diffusion dif;
  DL_CHECK(dl_msd_diffusion(tau, msd, T, tmin, tmax, &dif, &err) == DL_OK);
  struct dl_msd_work *w = NULL;
  dl_msd_work_new(T, &w, &err);
  for (long i = 0; i < N; i++) {
    struct dl_diffusion di;
    dl_msd_fft(w, xs + i * T, 1, one);
    dl_msd_diffusion(tau, one, T, tmin, tmax, &di, &err);
    Dg[i] = di.D;
  }
  dl_msd_work_free(w);
  double mean = gsl_stats_mean(Dg, 1, (size_t)N);
  double se = gsl_stats_sd_m(Dg, 1, (size_t)N, mean) / sqrt((double)N);
  DL_CHECK_REL(mean, dif.D, 1e-10); /* slope of the mean = mean of the slopes */
  DL_CHECK_MSG(fabs(dif.D - D) < 3 * se, "D = %.5f, expected %.5f ± 3·%.5f", dif.D, D, se);
  DL_CHECK_MSG(se < 0.1 * D, "standard error %.4f is not small", se);
  /* a pure walk has no plateau: intercept small against MSD(tmin) = 2 D tmin */
  DL_CHECK_MSG(fabs(dif.c) < 0.2 * 2 * D * tmin, "intercept %.3f", dif.c);
  struct dl_fit_line f;
  DL_CHECK(dl_fit_line_window(tau, msd, T, 1, 10, 1, &f, &err) == DL_OK);
  DL_CHECK_NEAR(f.slope, 1.0, 0.05);
  DL_CHECK(f.npts == 10 && f.slope_err > 0);
  DL_CHECK(dl_fit_line_window(tau, msd, T, 2000, 3000, 1, &f, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "0 usable point");
  free(xs), free(h), free(msd), free(one), free(tau), free(Dg);
}

/* x_{t+1} = x_t − k (x_t − c_t) + ξ, c_{t+1} = c_t + η; ξ ~ N(0, σ²), η ~ N(0, s²).
 * y = x − c is AR(1), ρ = 1−k, var y = (σ² + s²)/(1 − ρ²), cov(Δc, Δy) = −s²(1−ρ^τ)/k, so
 *   MSD(τ) = s² τ + (1 − ρ^τ)·c0,  c0 = 2 var y − 2 s²/k   (exact),
 * a cage plateau c0 reached after ~1/k steps, then diffusion with D = s²/2. */
static void test_caged_walk(gsl_rng *r) {
  const long N = 200, T = 5000;
  const double k = 0.5, sig = 1.0, s = 0.5;
  double *xs = malloc((size_t)(N * T) * sizeof *xs), *h = malloc((size_t)N * sizeof *h);
  double *msd = malloc((size_t)(2 * T) * sizeof *msd), *tau = malloc((size_t)T * sizeof *tau);
  for (long m = 0; m < T; m++) tau[m] = (double)m;
  for (long i = 0; i < N; i++) {
    h[i] = i < N / 2 ? 0.2 : 1.7; /* two slices, same physics */
    double x = 0, c = 0;
    for (long t = 0; t < 200; t++) { /* equilibrate in the cage */
      x += -k * (x - c) + gsl_ran_gaussian(r, sig);
    }
    for (long t = 0; t < T; t++) {
      xs[i * T + t] = x;
      double cn = c + gsl_ran_gaussian(r, s);
      x += -k * (x - c) + gsl_ran_gaussian(r, sig);
      c = cn;
    }
  }
  long count[2];
  struct dl_error err = {0};
  DL_CHECK(dl_msd_slices(xs, h, N, T, 0.0, 1.0, 2, msd, count, &err) == DL_OK);
  DL_CHECK(count[0] == N / 2 && count[1] == N / 2);
  for (long m = 0; m < T; m++) msd[m] = 0.5 * (msd[m] + msd[T + m]);
  struct dl_fit_line a1, a2;
  DL_CHECK(dl_fit_line_window(tau, msd, T, 1, 10, 1, &a1, &err) == DL_OK);
  DL_CHECK(dl_fit_line_window(tau, msd, T, 300, 1000, 1, &a2, &err) == DL_OK);
  DL_CHECK_MSG(a1.slope < 0.6, "alpha1 = %.3f", a1.slope);
  DL_CHECK_MSG(fabs(a2.slope - 1) < 0.06, "alpha2 = %.3f (expected 0.98)", a2.slope);
  struct dl_diffusion dif;
  DL_CHECK(dl_msd_diffusion(tau, msd, T, 300, 1000, &dif, &err) == DL_OK);
  double vary = (sig * sig + s * s) / (1 - (1 - k) * (1 - k));
  double c0 = 2 * vary - 2 * s * s / k;
  DL_CHECK_MSG(fabs(dif.D - 0.5 * s * s) < 0.1 * 0.5 * s * s, "D = %.4f", dif.D);
  /* the whole short-lag curve against the exact formula (statistical error < 1 %) */
  double worst = 0;
  for (long m = 1; m <= 50; m++) {
    double ex = s * s * (double)m + (1 - pow(1 - k, (double)m)) * c0;
    double rel = fabs(msd[m] - ex) / ex;
    if (rel > worst) worst = rel;
  }
  DL_CHECK_MSG(worst < 0.03, "caged MSD deviates from the exact curve by %.3f", worst);
  DL_CHECK_NEAR(msd[20] - s * s * 20, c0, 0.1 * c0); /* the plateau height */
  /* the plateau itself: between lags 5 and 20 the MSD grows far slower than linearly */
  struct dl_fit_line mid;
  dl_fit_line_window(tau, msd, T, 5, 20, 1, &mid, &err);
  DL_CHECK_MSG(mid.slope < 0.6, "local slope at the plateau %.3f", mid.slope);
  free(xs), free(h), free(msd), free(tau);
}

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 20240601UL);
  test_fft_equals_direct(r);
  test_random_walk(r);
  test_caged_walk(r);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
