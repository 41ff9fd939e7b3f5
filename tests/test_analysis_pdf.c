/* test_analysis_pdf.c — σP(Δx/σ): Gaussian samples give kurtosis 3 and a histogram close
 * to the Gaussian reference; Laplace samples give 6 and the exponential reference. The
 * shape call (nearer reference by 2 bootstrap standard errors, and nearer than half the
 * distance between the references): Gaussian and Laplace samples are called so; a
 * Laplace law cut at 4 b has a kurtosis of 3.75 (the kurtosis split at 4.5 called it
 * Gaussian) and is called exponential; an even mixture of the two is undecided; a
 * uniform law is neither; samples repeated in groups (correlated, as the samples of one
 * frame are) get larger errors when the bootstrap draws the groups whole. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { NSAMP = 100000, NB = 60 };

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 3UL);
  static double dx[NSAMP];
  double u[NB], p[NB];
  struct dl_pdf_stats st;
  struct dl_error err = {0};
  /* Gaussian, σ = 0.03 around 0.01: sample kurtosis SE = sqrt(96/n) ≈ 0.031 -> 4 SE */
  for (int i = 0; i < NSAMP; i++) dx[i] = 0.01 + gsl_ran_gaussian(r, 0.03);
  DL_CHECK(dl_pdf_scaled(dx, NSAMP, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK_NEAR(st.kurtosis, 3.0, 0.125);
  DL_CHECK_REL(st.sd, 0.03, 0.01);
  DL_CHECK_MSG(st.l1_gauss < 0.04, "L1 to Gaussian %.4f", st.l1_gauss);
  DL_CHECK(st.l1_gauss < 0.5 * st.l1_expo);
  DL_CHECK_NEAR(p[NB / 2], dl_pdf_gauss(u[NB / 2]), 0.02);
  DL_CHECK(isnan(st.l1_diff_err) && st.nboot == 0);
  DL_CHECK(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, 0.14) == DL_PDF_UNDECIDED); /* no error: no call */
  const double maxd = 0.5 * dl_pdf_ref_distance(NB, 6.0);
  DL_CHECK_NEAR(2 * maxd, 0.2761, 1e-4);
  DL_CHECK(dl_pdf_bootstrap(dx, NSAMP, NULL, 0, 1, 50, 1UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK(st.nboot == 50 && st.l1_diff_err > 0 && st.l1_diff_err < 0.02);
  DL_CHECK_MSG(st.kurtosis_err > 0.015 && st.kurtosis_err < 0.06, "Gaussian kurtosis error %.3f (0.031)",
               st.kurtosis_err);
  DL_CHECK(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd) == DL_PDF_GAUSSIAN);
  /* Laplace of variance 2b²: kurtosis 6, SE = sqrt((μ8 − μ4²)/n)/σ⁴ ≈ 0.16 -> 4 SE */
  for (int i = 0; i < NSAMP; i++) dx[i] = gsl_ran_laplace(r, 0.02);
  DL_CHECK(dl_pdf_scaled(dx, NSAMP, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK_NEAR(st.kurtosis, 6.0, 0.64);
  DL_CHECK_MSG(st.l1_expo < 0.06, "L1 to exponential %.4f", st.l1_expo);
  DL_CHECK(st.l1_expo < 0.5 * st.l1_gauss);
  DL_CHECK(dl_pdf_bootstrap(dx, NSAMP, NULL, 0, 1, 50, 2UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd) == DL_PDF_EXPONENTIAL);
  DL_CHECK(!strcmp(dl_pdf_shape_str(DL_PDF_EXPONENTIAL), "exponential"));
  /* density integrates to the fraction inside the range */
  double integ = 0;
  for (int k = 0; k < NB; k++) integ += p[k] * 12.0 / NB;
  DL_CHECK_NEAR(integ, 1.0 - (double)st.outside / NSAMP, 1e-12);
  DL_CHECK_NEAR(dl_pdf_expo(0.3), exp(-sqrt(2) * 0.3) / sqrt(2), 1e-16);
  /* Laplace cut at |dx| < 4 b: lighter tails than the exponential, kurtosis 3.75, yet
   * nearer the exponential than the Gaussian over the whole range */
  for (int i = 0; i < NSAMP;) {
    double v = gsl_ran_laplace(r, 1.0);
    if (fabs(v) < 4.0) dx[i++] = v;
  }
  DL_CHECK(dl_pdf_scaled(dx, NSAMP, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_bootstrap(dx, NSAMP, NULL, 0, 1, 50, 3UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK_MSG(st.kurtosis > 3.5 && st.kurtosis < 4.0, "cut Laplace: kurtosis %.2f", st.kurtosis);
  DL_CHECK_MSG(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd) == DL_PDF_EXPONENTIAL,
               "cut Laplace: %.3f ± %.3f vs %.3f", st.l1_gauss, st.l1_diff_err, st.l1_expo);
  /* an even mixture of a Gaussian and a Laplace law of unit variance, 20000 samples: the
   * two distances differ by less than their error */
  for (int i = 0; i < 20000; i++)
    dx[i] = gsl_rng_uniform(r) < 0.5 ? gsl_ran_laplace(r, sqrt(0.5)) : gsl_ran_gaussian(r, 1.0);
  DL_CHECK(dl_pdf_scaled(dx, 20000, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_bootstrap(dx, 20000, NULL, 0, 1, 100, 4UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK_MSG(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd) == DL_PDF_UNDECIDED,
               "mixture: %.3f vs %.3f ± %.3f", st.l1_gauss, st.l1_expo, st.l1_diff_err);
  /* a uniform law: far nearer the Gaussian, but farther from it than maxd */
  for (int i = 0; i < NSAMP; i++) dx[i] = gsl_rng_uniform(r);
  DL_CHECK(dl_pdf_scaled(dx, NSAMP, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_bootstrap(dx, NSAMP, NULL, 0, 1, 50, 5UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd) == DL_PDF_NEITHER);
  /* 2000 groups of 20 equal samples: drawn whole, the groups give the error of 2000
   * samples, about sqrt(20) = 4.5 times that of 40000 independent ones */
  static long start[2001];
  for (int g = 0; g < 2000; g++) {
    double v = gsl_ran_gaussian(r, 1.0);
    start[g] = 20L * g;
    for (int k = 0; k < 20; k++) dx[20 * g + k] = v;
  }
  start[2000] = 40000;
  DL_CHECK(dl_pdf_scaled(dx, 40000, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK(dl_pdf_bootstrap(dx, 40000, NULL, 0, 1, 100, 6UL, NB, 6.0, &st, &err) == DL_OK);
  double indep = st.kurtosis_err;
  DL_CHECK(dl_pdf_bootstrap(dx, 40000, start, 2000, 1, 100, 6UL, NB, 6.0, &st, &err) == DL_OK);
  DL_CHECK_MSG(st.kurtosis_err > 3.0 * indep && st.kurtosis_err < 7.0 * indep,
               "grouped kurtosis error %.4f, independent %.4f", st.kurtosis_err, indep);
  DL_CHECK(dl_pdf_bootstrap(dx, 40000, start, 2000, 10, 20, 6UL, NB, 6.0, &st, &err) == DL_OK);
  /* bad groups and arguments are refused with what is wrong */
  start[2000] = 39999;
  DL_CHECK(dl_pdf_bootstrap(dx, 40000, start, 2000, 1, 20, 6UL, NB, 6.0, &st, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "not the 40000 samples");
  DL_CHECK(dl_pdf_bootstrap(dx, 40000, NULL, 0, 1, 1, 6UL, NB, 6.0, &st, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "replicates = 1");
  /* degenerate input */
  for (int i = 0; i < 10; i++) dx[i] = 1.0;
  DL_CHECK(dl_pdf_scaled(dx, 10, NB, 6.0, u, p, &st, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "standard deviation");
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
