/* test_analysis_compaction.c — jump classifier (staircase vs ramp vs flat noise), ΔT_c,
 * and the Δφ/Δφ_p normalisation of Fig. 1(c). */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { N = 1001 };

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 7UL);
  static double stair[N], ramp[N], flat[N];
  const long at[8] = {50, 170, 240, 400, 410, 630, 777, 950};
  for (long n = 0; n < N; n++) {
    double s = 0.81;
    for (int j = 0; j < 8; j++)
      if (n >= at[j]) s += 2e-3;
    stair[n] = s + gsl_ran_gaussian(r, 1e-6);
    ramp[n] = 0.81 + 1.6e-5 * (double)n + gsl_ran_gaussian(r, 1e-6);
    flat[n] = 0.81 + gsl_ran_gaussian(r, 1e-6);
  }
  struct dl_jumps js, jr, jf;
  struct dl_error err = {0};
  DL_CHECK(dl_compaction_classify(stair, N, NULL, &js, &err) == DL_OK);
  DL_CHECK(dl_compaction_classify(ramp, N, NULL, &jr, &err) == DL_OK);
  DL_CHECK(dl_compaction_classify(flat, N, NULL, &jf, &err) == DL_OK);
  DL_CHECK_MSG(js.regime == DL_COMPACTION_JUMPS, "staircase: %s, share %.3f",
               dl_compaction_regime_str(js.regime), js.top_share);
  DL_CHECK_MSG(jr.regime == DL_COMPACTION_CONTINUOUS, "ramp: %s, share %.3f",
               dl_compaction_regime_str(jr.regime), jr.top_share);
  DL_CHECK_MSG(jf.regime == DL_COMPACTION_NONE, "flat: %s", dl_compaction_regime_str(jf.regime));
  DL_CHECK(js.njumps == 8);
  DL_CHECK(jr.njumps == 0);
  DL_CHECK_NEAR(js.total, 8 * 2e-3, 1e-5);
  DL_CHECK_NEAR(jr.total, 1.6e-2, 1e-5);
  DL_CHECK_NEAR(js.noise, sqrt(2.0) * 1e-6, 0.3e-6); /* increments of N(0,1e-6) noise */
  DL_CHECK(js.ntop == 50);
  /* the same staircase without noise and a noise-free ramp */
  for (long n = 0; n < N; n++) ramp[n] = 0.81 + 1e-5 * (double)n;
  DL_CHECK(dl_compaction_classify(ramp, N, NULL, &jr, &err) == DL_OK);
  DL_CHECK(jr.regime == DL_COMPACTION_CONTINUOUS);
  DL_CHECK_NEAR(jr.top_share, 0.05, 1e-9);
  struct dl_jump_opts bad = dl_jump_opts_default();
  bad.top_frac = 0;
  DL_CHECK(dl_compaction_classify(ramp, N, &bad, &jr, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "top_frac");
  DL_CHECK(dl_compaction_classify(ramp, 2, NULL, &jr, &err) == DL_ERR_ARG);

  /* ΔT_c for the default grains (DESIGN.md §1): m = 1, R = 0.5, g = 9.81 -> 1.87e-4 */
  double dtc = dl_compaction_dtc(4.0 / M_PI, 1.0, 9.81, 1e5, 3.3e4, 0.3);
  DL_CHECK_REL(dtc, 2 * 9.81 * sqrt(0.3 / (1e5 * 3.3e4)), 1e-14);
  DL_CHECK_NEAR(dtc, 1.871e-4, 0.001e-4);
  DL_CHECK(isnan(dl_compaction_dtc(1, 1, 9.81, -1, 1, 1)));

  /* normalisation: the two lowest amplitudes (within 1.5× of the smallest) define Δφ_p */
  const double x[5] = {0.05, 0.07, 0.5, 3, 20}, dphi[5] = {0.002, 0.004, 0.006, 0.03, 0.06};
  double out[5], p;
  long nlow;
  DL_CHECK(dl_compaction_normalize(x, dphi, 5, 1.5, out, &p, &nlow, &err) == DL_OK);
  DL_CHECK(nlow == 2);
  DL_CHECK_REL(p, 0.003, 1e-14);
  DL_CHECK_REL(out[4], 20.0, 1e-14);
  const double zero[5] = {0};
  DL_CHECK(dl_compaction_normalize(x, zero, 5, 1.5, out, &p, &nlow, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "cannot normalise");

  /* Δφ_p against its noise: the flat run's Δφ is a few noise units at most, so its Δφ_p
   * must be flagged unresolved and the divisor becomes k × its noise; the ramp's is
   * resolved and divides as in the paper */
  DL_CHECK(dl_compaction_classify(flat, N, NULL, &jf, &err) == DL_OK);
  DL_CHECK_REL(jf.total_err, 1e-6 * sqrt(2.0) * sqrt(N - 1.0), 0.1); /* sd of N(0,1e-6) increments */
  /* 8 equal jumps: total/total_err ≈ sqrt(8), the counting error of 8 events */
  DL_CHECK_REL(js.total / js.total_err, sqrt(8.0), 0.05);
  for (long n = 0; n < N; n++) ramp[n] = 0.81 + 1.6e-5 * (double)n + gsl_ran_gaussian(r, 1e-6);
  DL_CHECK(dl_compaction_classify(ramp, N, NULL, &jr, &err) == DL_OK);
  const double xs[3] = {0.1, 3, 13};
  double dp3[3] = {jf.total, jr.total, 10 * jr.total}, de3[3] = {jf.total_err, jr.total_err, jr.total_err};
  struct dl_dphi_ref ref;
  DL_CHECK(dl_compaction_reference(xs, dp3, de3, 3, 1.5, 5.0, &ref, &err) == DL_OK);
  DL_CHECK_MSG(!ref.resolved, "flat run: dphi_p = %g +- %g flagged resolved", ref.dphi_p, ref.dphi_p_err);
  DL_CHECK(ref.nlow == 1);
  DL_CHECK_REL(ref.norm, 5.0 * jf.total_err, 1e-14);
  dp3[0] = jr.total; /* a lowest-amplitude run that does compact */
  de3[0] = jr.total_err;
  DL_CHECK(dl_compaction_reference(xs, dp3, de3, 3, 1.5, 5.0, &ref, &err) == DL_OK);
  DL_CHECK(ref.resolved && ref.norm == jr.total);
  /* a negative Δφ_p (the paper-scale case of issue 12: −1.7e-5) is never resolved */
  dp3[0] = -1.7e-5;
  de3[0] = 2e-6;
  DL_CHECK(dl_compaction_reference(xs, dp3, de3, 3, 1.5, 5.0, &ref, &err) == DL_OK);
  DL_CHECK(!ref.resolved);
  DL_CHECK_REL(ref.norm, 1e-5, 1e-12);
  de3[0] = 0;
  DL_CHECK(dl_compaction_reference(xs, dp3, de3, 3, 1.5, 5.0, &ref, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "can normalise");
  DL_CHECK(!ref.resolved && isnan(ref.norm));
  /* a family whose lowest run is at ΔT = 0 (an aging control) has no limit to form: every
   * field is written, NaN, never left as it was (the tool printed 2.2e-319 for dphi_p) */
  ref = (struct dl_dphi_ref){.dphi_p = 1, .dphi_p_err = 1, .nlow = 7, .resolved = 1, .norm = 1};
  const double x0[3] = {0, 3, 13};
  DL_CHECK(dl_compaction_reference(x0, dp3, de3, 3, 1.5, 5.0, &ref, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "smallest");
  DL_CHECK(isnan(ref.dphi_p) && isnan(ref.dphi_p_err) && isnan(ref.norm) && ref.nlow == 0 && !ref.resolved);
  /* Δφ of a family at another family's ΔT/ΔT_c: a power law Δφ = 1e-5 x^1.5 is
   * recovered exactly between runs (log-log interpolation), a run within tol is taken
   * as it is, outside the range or through a non-positive Δφ there is no value */
  const double fx[4] = {13, 1, 3, 0.1}; /* unsorted on purpose */
  double fd[4];
  for (int i = 0; i < 4; i++) fd[i] = 1e-5 * pow(fx[i], 1.5);
  DL_CHECK_REL(dl_compaction_at(fx, fd, 4, 5.3, 0.05), 1e-5 * pow(5.3, 1.5), 1e-12);
  DL_CHECK_REL(dl_compaction_at(fx, fd, 4, 2.0, 0.05), 1e-5 * pow(2.0, 1.5), 1e-12);
  DL_CHECK(dl_compaction_at(fx, fd, 4, 3.1, 0.05) == fd[2]); /* within 5 %: the run itself */
  DL_CHECK(isnan(dl_compaction_at(fx, fd, 4, 27, 0.05)));    /* above the family's range */
  DL_CHECK(isnan(dl_compaction_at(fx, fd, 4, 0.05, 0.05)));  /* below it */
  fd[3] = -2e-8;                                              /* 0.1: does not compact */
  DL_CHECK(isnan(dl_compaction_at(fx, fd, 4, 0.3, 0.05)));
  DL_CHECK(isnan(dl_compaction_at(fx, fd, 4, 0.1, 0.05)));
  DL_CHECK(isfinite(dl_compaction_at(fx, fd, 4, 1.5, 0.05)));
  DL_CHECK(isnan(dl_compaction_at(fx, fd, 0, 1, 0.05)) && isnan(dl_compaction_at(fx, fd, 4, 1, -1)));
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
