/* test_analysis_pdf.c — σP(Δx/σ): Gaussian samples give kurtosis 3 and a histogram close
 * to the Gaussian reference; Laplace samples give 6 and the exponential reference. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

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
  DL_CHECK(st.kurtosis < DL_PDF_KURTOSIS_SPLIT);
  /* Laplace of variance 2b²: kurtosis 6, SE = sqrt((μ8 − μ4²)/n)/σ⁴ ≈ 0.16 -> 4 SE */
  for (int i = 0; i < NSAMP; i++) dx[i] = gsl_ran_laplace(r, 0.02);
  DL_CHECK(dl_pdf_scaled(dx, NSAMP, NB, 6.0, u, p, &st, &err) == DL_OK);
  DL_CHECK_NEAR(st.kurtosis, 6.0, 0.64);
  DL_CHECK_MSG(st.l1_expo < 0.06, "L1 to exponential %.4f", st.l1_expo);
  DL_CHECK(st.l1_expo < 0.5 * st.l1_gauss);
  DL_CHECK(st.kurtosis > DL_PDF_KURTOSIS_SPLIT);
  /* density integrates to the fraction inside the range */
  double integ = 0;
  for (int k = 0; k < NB; k++) integ += p[k] * 12.0 / NB;
  DL_CHECK_NEAR(integ, 1.0 - (double)st.outside / NSAMP, 1e-12);
  DL_CHECK_NEAR(dl_pdf_expo(0.3), exp(-sqrt(2) * 0.3) / sqrt(2), 1e-16);
  /* degenerate input */
  for (int i = 0; i < 10; i++) dx[i] = 1.0;
  DL_CHECK(dl_pdf_scaled(dx, 10, NB, 6.0, u, p, &st, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "standard deviation");
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
