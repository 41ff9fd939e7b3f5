/* test_analysis_profile.c — displacement profile binning and the two-regime breakpoint
 * h_c on synthetic δr(h) (sqrt below, faster above) and σ_yy(h) (constant below), and the
 * Janssen fit of σ_yy(h) (screened, and hydrostatic where it must not converge). */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { NS = 60 };

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 11UL);
  struct dl_error err = {0};
  double h[NS], y[NS];
  for (int k = 0; k < NS; k++) h[k] = k + 0.5; /* slice centres, dh = 1 */

  /* δr: 1e-2 sqrt(h) below hc = 37, plus a quadratic rise above (not the fit's model),
   * with 1 % multiplicative noise */
  const double hc = 37.0;
  for (int k = 0; k < NS; k++) {
    double v = 1e-2 * sqrt(h[k]);
    if (h[k] > hc) v += 4e-4 * (h[k] - hc) * (h[k] - hc) + 2e-3 * (h[k] - hc);
    y[k] = v * (1 + gsl_ran_gaussian(r, 0.01));
  }
  struct dl_hinge_fit f;
  DL_CHECK(dl_profile_breakpoint(h, y, NS, DL_HINGE_SQRT, 4, &f, &err) == DL_OK);
  DL_CHECK_MSG(fabs(f.hc - hc) <= 1.0, "delta_r: hc = %.2f, planted %.2f", f.hc, hc);
  DL_CHECK(f.npts == NS);

  /* σ_yy: constant −25 below hc = 22.5, then rising linearly to ≈ 0 at the top; 1 % noise;
   * plus two empty slices (NaN) that must be skipped */
  const double hs = 22.5;
  for (int k = 0; k < NS; k++) {
    double v = h[k] < hs ? -25.0 : -25.0 * (1 - (h[k] - hs) / (NS - hs));
    y[k] = v + gsl_ran_gaussian(r, 0.25);
  }
  y[3] = NAN;
  y[50] = NAN;
  DL_CHECK(dl_profile_breakpoint(h, y, NS, DL_HINGE_CONST, 3, &f, &err) == DL_OK);
  DL_CHECK_MSG(fabs(f.hc - hs) <= 1.0, "sigma: hc = %.2f, planted %.2f", f.hc, hs);
  DL_CHECK(f.npts == NS - 2);
  DL_CHECK_NEAR(f.a, -25.0, 0.3);

  /* exact model, linear lower regime: recovered to the grid */
  for (int k = 0; k < NS; k++) y[k] = 1 + 0.1 * h[k] + (h[k] > 30.5 ? 0.7 * (h[k] - 30.5) : 0);
  DL_CHECK(dl_profile_breakpoint(h, y, NS, DL_HINGE_LINEAR, 3, &f, &err) == DL_OK);
  DL_CHECK_NEAR(f.hc, 30.5, 1e-12);
  DL_CHECK_NEAR(f.c, 0.7, 1e-9);
  DL_CHECK(f.rss < 1e-18);

  DL_CHECK(dl_profile_breakpoint(h, y, 5, DL_HINGE_SQRT, 3, &f, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "need >= 6");
  double hb[4] = {0, 2, 1, 3}, yb[4] = {0};
  DL_CHECK(dl_profile_breakpoint(hb, yb, 4, DL_HINGE_CONST, 2, &f, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "not increasing");

  /* the paper's scale: δr = 2e-5 sqrt(h) below h_c = 140 d, then rising faster
   * (exponentially, not the fit's model) over 250 slices, with 5 % multiplicative noise.
   * A fit in linear y is dominated by the top decade; the power-law fit in log space
   * must find h_c within 2 slices, the exponent 1/2 and an interval that holds h_c */
  {
    enum { NP = 250 };
    double hp[NP], yp[NP];
    const double hcp = 140.0;
    for (int k = 0; k < NP; k++) {
      hp[k] = k + 0.5;
      double v = 2e-5 * sqrt(hp[k]);
      if (hp[k] > hcp) v *= exp((hp[k] - hcp) / 25.0);
      yp[k] = v * (1 + gsl_ran_gaussian(r, 0.05));
    }
    yp[0] = -1; /* a non-positive value is skipped in log space */
    DL_CHECK(dl_profile_breakpoint(hp, yp, NP, DL_HINGE_POWER, 5, &f, &err) == DL_OK);
    DL_CHECK_MSG(fabs(f.hc - hcp) <= 2.0, "power: hc = %.2f, planted %.2f", f.hc, hcp);
    DL_CHECK_MSG(fabs(f.b - 0.5) < 0.05, "power: exponent below hc %.3f, planted 0.5", f.b);
    DL_CHECK_MSG(f.hc_lo <= hcp && f.hc_hi >= hcp - 1, "power: interval [%.1f, %.1f]", f.hc_lo,
                 f.hc_hi);
    DL_CHECK(f.npts == NP - 1 && f.lower == DL_HINGE_POWER && !f.at_edge);
    DL_CHECK_REL(dl_hinge_eval(&f, 50.5), 2e-5 * sqrt(50.5), 0.03);
    /* a flat bulk (exponent 0) is reported as such, not as sqrt */
    for (int k = 0; k < NP; k++) {
      double v = 3e-5;
      if (hp[k] > hcp) v *= exp((hp[k] - hcp) / 25.0);
      yp[k] = v * (1 + gsl_ran_gaussian(r, 0.05));
    }
    DL_CHECK(dl_profile_breakpoint(hp, yp, NP, DL_HINGE_POWER, 5, &f, &err) == DL_OK);
    DL_CHECK_MSG(fabs(f.hc - hcp) <= 2.0, "flat+exp: hc = %.2f", f.hc);
    DL_CHECK_MSG(fabs(f.b) < 0.05, "flat+exp: exponent %.3f, planted 0", f.b);
    /* one regime all the way (an exponential rise from the floor): the best breakpoint
     * sits at the edge of the candidates and is flagged as undetermined */
    for (int k = 0; k < NP; k++) yp[k] = 1e-5 * exp(hp[k] / 40.0) * (1 + gsl_ran_gaussian(r, 0.05));
    DL_CHECK(dl_profile_breakpoint(hp, yp, NP, DL_HINGE_POWER, 5, &f, &err) == DL_OK);
    DL_CHECK_MSG(f.at_edge, "single regime: hc = %.1f not flagged", f.hc);
  }

  /* Janssen screening at the paper's scale: σ∞ = 900, λ = 88 d, H = 244 d, 250 slices of
   * 1 d (the top ones above H hold NaN, as empty slices do), 2 % noise: λ within 3 %, σ∞
   * within 1 %, an interval that holds λ; the exact form is recovered to 1e-6 */
  {
    enum { NJ = 250 };
    double hj[NJ], yj[NJ];
    const double Hj = 244.0, lam = 88.0, sinf = 900.0;
    for (int k = 0; k < NJ; k++) {
      hj[k] = k + 0.5;
      yj[k] = hj[k] < Hj ? sinf * (1 - exp(-(Hj - hj[k]) / lam)) : NAN;
    }
    struct dl_janssen_fit j;
    DL_CHECK(dl_profile_janssen(hj, yj, NJ, Hj, 0.5, 2440, &j, &err) == DL_OK);
    DL_CHECK_REL(j.lambda, lam, 1e-6);
    DL_CHECK_REL(j.sigma_inf, sinf, 1e-6);
    DL_CHECK(j.npts == 244 && !j.at_edge);
    DL_CHECK_REL(dl_janssen_eval(&j, 100.5), sinf * (1 - exp(-143.5 / lam)), 1e-6);
    DL_CHECK(dl_janssen_eval(&j, 245) == 0);
    for (int k = 0; k < NJ; k++) if (isfinite(yj[k])) yj[k] *= 1 + gsl_ran_gaussian(r, 0.02);
    DL_CHECK(dl_profile_janssen(hj, yj, NJ, Hj, 0.5, 2440, &j, &err) == DL_OK);
    DL_CHECK_MSG(fabs(j.lambda / lam - 1) < 0.03, "Janssen: lambda = %.2f, planted %.0f", j.lambda, lam);
    DL_CHECK_MSG(fabs(j.sigma_inf / sinf - 1) < 0.01, "Janssen: sigma_inf = %.1f", j.sigma_inf);
    DL_CHECK_MSG(j.lambda_lo <= lam && j.lambda_hi >= lam && j.lambda_hi / j.lambda_lo < 1.2,
                 "Janssen: interval [%.1f, %.1f]", j.lambda_lo, j.lambda_hi);
    /* hydrostatic (no screening: σ ∝ H − h): the best λ runs to the end of the range */
    for (int k = 0; k < NJ; k++) yj[k] = hj[k] < Hj ? 10.0 * (Hj - hj[k]) : NAN;
    DL_CHECK(dl_profile_janssen(hj, yj, NJ, Hj, 0.5, 2440, &j, &err) == DL_OK);
    DL_CHECK_MSG(j.at_edge, "hydrostatic: lambda = %.1f not flagged", j.lambda);
    DL_CHECK(dl_profile_janssen(hj, yj, 2, Hj, 0.5, 2440, &j, &err) == DL_ERR_ARG);
    DL_CHECK_STR_CONTAINS(err.msg, "need 3");
    DL_CHECK(dl_profile_janssen(hj, yj, NJ, Hj, 5, 1, &j, &err) == DL_ERR_ARG);
  }

  /* displacement binning by start height */
  const double p0[8] = {1, 0.2, 2, 0.9, 3, 1.5, 4, 7.0}; /* last grain above the slices */
  const double p1[8] = {1.3, 0.6, 2, 0.9, 3, 2.5, 0, 0};
  double sum[3] = {0};
  long cnt[3] = {0};
  DL_CHECK(dl_profile_displacement_add(p0, p1, 4, 0.0, 1.0, 3, sum, cnt, &err) == DL_OK);
  DL_CHECK(cnt[0] == 2 && cnt[1] == 1 && cnt[2] == 0);
  DL_CHECK_NEAR(sum[0], 0.5, 1e-15);
  DL_CHECK_NEAR(sum[1], 1.0, 1e-15);
  DL_CHECK(dl_profile_slice(-0.1, 0, 1, 3) == -1 && dl_profile_slice(2.999, 0, 1, 3) == 2);
  long ids[4], nsel;
  dl_select_band(p0, 4, 0.5, 2.0, ids, &nsel);
  DL_CHECK(nsel == 2 && ids[0] == 1 && ids[1] == 2);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
