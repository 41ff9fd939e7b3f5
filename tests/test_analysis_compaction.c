/* test_analysis_compaction.c — jump classifier (staircase, Poisson steps, smooth ramp,
 * a smooth compaction that slows down, ramp plus steps, flat noise), ΔT_c, and the
 * Δφ/Δφ_p normalisation of Fig. 1(c). */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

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
  /* the decisive statistic on the same series: the staircase's 8 steps carry nearly all
   * of the increase, the ramp has no step; the waiting times between the steps are the
   * gaps between their cycles (steps at increments at[j] − 1) */
  DL_CHECK_MSG(js.nsteps == 8 && js.step_share > 0.95, "staircase: %ld steps, share %.3f", js.nsteps,
               js.step_share);
  {
    double w[7], mw = 0, vw = 0;
    for (int j = 0; j < 7; j++) mw += (w[j] = (double)(at[j + 1] - at[j])) / 7.0;
    for (int j = 0; j < 7; j++) vw += (w[j] - mw) * (w[j] - mw) / 6.0;
    DL_CHECK(js.wait_median == 147.0); /* 10 70 120 147 160 173 220 */
    DL_CHECK_REL(js.wait_cv, sqrt(vw) / mw, 1e-12);
  }
  /* a compaction that is smooth but slows down (an exponential approach to a plateau
   * over 20 cycles, the shape of the paper-scale runs at 27 and 53 ΔT_c): its largest
   * 5 % of increments are its first cycles and carry nearly all of the increase, so the
   * top share, which used to decide, says "jumps"; no increment stands out from its
   * neighbours, so it is continuous */
  static double relax[N], logc[N], pois[N], mixed[N];
  for (long n = 0; n < N; n++) {
    relax[n] = 0.81 + 2e-3 * (1 - exp(-(double)n / 20.0)) + gsl_ran_gaussian(r, 1e-6);
    logc[n] = 0.81 + 4e-4 * log1p((double)n / 5.0) + gsl_ran_gaussian(r, 1e-7);
    mixed[n] = 0.81 + 1.2e-5 * (double)n + gsl_ran_gaussian(r, 1e-6);
    pois[n] = 0.81 + gsl_ran_gaussian(r, 1e-7);
  }
  struct dl_jumps jx;
  DL_CHECK(dl_compaction_classify(relax, N, NULL, &jx, &err) == DL_OK);
  DL_CHECK_MSG(jx.top_share >= 0.5, "relaxation: top share %.3f (the old rule's jumps)", jx.top_share);
  DL_CHECK_MSG(jx.regime == DL_COMPACTION_CONTINUOUS, "relaxation: %s, %ld steps carry %.3f",
               dl_compaction_regime_str(jx.regime), jx.nsteps, jx.step_share);
  DL_CHECK(dl_compaction_classify(logc, N, NULL, &jx, &err) == DL_OK);
  DL_CHECK_MSG(jx.regime == DL_COMPACTION_CONTINUOUS, "logarithmic: %s, %ld steps carry %.3f",
               dl_compaction_regime_str(jx.regime), jx.nsteps, jx.step_share);
  /* rare steps at random cycles (a Poisson sequence, sizes 5e-5 + exponential) over a
   * still column: jumps, every step found (the positive noise increments are the rest
   * of the positive sum: a few %), waiting times of a Poisson sequence */
  long tstep[12];
  for (int j = 0; j < 12; j++) {
    tstep[j] = 1 + (long)gsl_rng_uniform_int(r, N - 1);
    double size = 5e-5 + gsl_ran_exponential(r, 5e-5);
    for (long n = tstep[j]; n < N; n++) pois[n] += size;
  }
  long distinct = 0;
  for (int j = 0; j < 12; j++) {
    int dup = 0;
    for (int q = 0; q < j; q++) dup |= tstep[q] == tstep[j];
    distinct += !dup;
  }
  DL_CHECK(dl_compaction_classify(pois, N, NULL, &jx, &err) == DL_OK);
  DL_CHECK_MSG(jx.regime == DL_COMPACTION_JUMPS && jx.nsteps == distinct && jx.step_share > 0.9,
               "Poisson steps: %s, %ld of %ld steps, share %.3f", dl_compaction_regime_str(jx.regime),
               jx.nsteps, distinct, jx.step_share);
  DL_CHECK_MSG(jx.wait_cv > 0.4 && jx.wait_cv < 2.0, "Poisson waiting times: cv %.2f", jx.wait_cv);
  /* a ramp carrying 60 % and four steps 40 %: neither description carries it */
  for (long n = 0; n < N; n++)
    for (int j = 0; j < 4; j++)
      if (n >= 100 + 250 * j) mixed[n] += 2e-3;
  DL_CHECK(dl_compaction_classify(mixed, N, NULL, &jx, &err) == DL_OK);
  DL_CHECK_MSG(jx.regime == DL_COMPACTION_UNDECIDED && jx.nsteps == 4, "ramp + steps: %s, %ld steps, share %.3f",
               dl_compaction_regime_str(jx.regime), jx.nsteps, jx.step_share);
  DL_CHECK_NEAR(jx.step_share, 0.4, 0.01);
  DL_CHECK(!strcmp(dl_compaction_regime_str(jx.regime), "undecided"));
  struct dl_jump_opts bad = dl_jump_opts_default();
  bad.step_k = 1;
  DL_CHECK(dl_compaction_classify(ramp, N, &bad, &jr, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "step_k = 1");
  bad = dl_jump_opts_default();
  bad.continuous_threshold = 0.6;
  DL_CHECK(dl_compaction_classify(ramp, N, &bad, &jr, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "continuous_threshold = 0.6");
  bad = dl_jump_opts_default();
  bad.top_frac = 0;
  DL_CHECK(dl_compaction_classify(ramp, N, &bad, &jr, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "top_frac");
  DL_CHECK(dl_compaction_classify(ramp, 2, NULL, &jr, &err) == DL_ERR_ARG);

  /* ΔT_c for the default grains (docs/model.md): m = 1, R = 0.5, g = 9.81 -> 1.87e-4 */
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
  /* a negative Δφ_p (the paper-scale case of 0.2: −1.7e-5) is never resolved */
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
  /* ensembles over packings: 1, 2, 4 (x 1e-4): mean 7/3, sample sd sqrt(7/3), the log10
   * statistics those of 0, log10 2, log10 4 (mean log10 2, sd log10 2) */
  const double ev[3] = {4e-4, 1e-4, 2e-4};
  struct dl_ensemble en;
  DL_CHECK(dl_compaction_ensemble(ev, 3, &en, &err) == DL_OK);
  DL_CHECK(en.n == 3 && en.npos == 3);
  DL_CHECK_REL(en.mean, 7e-4 / 3, 1e-13);
  DL_CHECK_REL(en.sd, 1e-4 * sqrt(7.0 / 3.0), 1e-12);
  DL_CHECK_REL(en.se, 1e-4 * sqrt(7.0 / 9.0), 1e-12);
  DL_CHECK(en.median == 2e-4 && en.min == 1e-4 && en.max == 4e-4);
  DL_CHECK_REL(en.lmean, log10(2e-4), 1e-13);
  DL_CHECK_REL(en.lsd, log10(2.0), 1e-12);
  DL_CHECK_REL(en.lse, log10(2.0) / sqrt(3.0), 1e-12);
  /* a member that does not compact: no logarithmic statistics (NaN), the linear ones stay */
  const double eneg[3] = {4e-4, -1e-5, 2e-4};
  struct dl_ensemble en2;
  DL_CHECK(dl_compaction_ensemble(eneg, 3, &en2, &err) == DL_OK);
  DL_CHECK(en2.npos == 2 && isnan(en2.lmean) && isnan(en2.lse) && isfinite(en2.se));
  /* one member: a mean, no scatter */
  DL_CHECK(dl_compaction_ensemble(ev, 1, &en2, &err) == DL_OK && en2.mean == 4e-4 && isnan(en2.se));
  /* refused: nothing, or a member that is not a number */
  const double enan[2] = {1e-4, NAN};
  DL_CHECK(dl_compaction_ensemble(ev, 0, &en2, &err) == DL_ERR_ARG);
  DL_CHECK(dl_compaction_ensemble(enan, 2, &en2, &err) == DL_ERR_ARG);
  /* the distance of two ensembles: the same one shifted by a factor 10 is 1 decade away */
  const double ev10[3] = {4e-3, 1e-3, 2e-3};
  struct dl_ensemble en10;
  DL_CHECK(dl_compaction_ensemble(ev10, 3, &en10, &err) == DL_OK);
  struct dl_ensemble_distance dd;
  dl_compaction_distance(&en10, &en, &dd);
  DL_CHECK_REL(dd.ld, 1.0, 1e-12);
  DL_CHECK_REL(dd.lse, sqrt(2.0) * log10(2.0) / sqrt(3.0), 1e-12);
  DL_CHECK_REL(dd.lz, dd.ld / dd.lse, 1e-14);
  DL_CHECK_REL(dd.d, 10 * en.mean - en.mean, 1e-12);
  DL_CHECK_REL(dd.se, sqrt(101.0) * en.se, 1e-12);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
