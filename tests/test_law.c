/* test_law.c — the pure contact-law kernels of src/contact_law.h (the only place the
 * force pass, the walls and the observables take the law from) against the formulas of
 * DESIGN.md §1, written out independently here:
 *   F_n = 2 k_n (r_eff/R) δ + η (R/(2 r_eff)) dδ/dt   (optionally clamped at 0)
 *   ζ ← ζ + v_t dt,  F_t = −sgn(ζ) min(k_t|ζ|, μ max(F_n, 0)),  ζ cut to μF_n/k_t at the cap. */
#include "contact_law.h"
#include "dl_test.h"

static double ref_normal(double kn, double eta, double R, double reff, double d, double dd) {
  return 2.0 * kn * (reff / R) * d + eta * (R / (2.0 * reff)) * dd;
}

static void test_normal(void) {
  const double kn = 1e5, eta = 100, R = 0.5;
  const double kn2R = 2.0 * kn / R, etaR2 = eta * R / 2.0;
  const double reffs[] = {0.25, 0.24, 0.2, 0.5, 0.6 * 0.4 / 1.0, 1e-3, 50.0};
  const double deltas[] = {0.0, 1e-9, 1e-4, 3e-3, 0.1};
  const double dds[] = {-3.0, -1e-3, 0.0, 2e-2, 5.0};
  for (size_t a = 0; a < sizeof reffs / sizeof *reffs; a++)
    for (size_t b = 0; b < sizeof deltas / sizeof *deltas; b++)
      for (size_t c = 0; c < sizeof dds / sizeof *dds; c++) {
        double re = reffs[a], d = deltas[b], dd = dds[c];
        double ref = ref_normal(kn, eta, R, re, d, dd);
        double tol = 4e-16 * (fabs(2.0 * kn * re / R * d) + fabs(eta * R / (2 * re) * dd)) + 1e-300;
        DL_CHECK_NEAR(dl_law_normal(kn2R, etaR2, re, d, dd, 1, 0), ref, tol);
        /* no damping: the elastic term alone, whatever dδ/dt */
        DL_CHECK_NEAR(dl_law_normal(kn2R, etaR2, re, d, dd, 0, 0), 2.0 * kn * re / R * d,
                      4e-16 * fabs(2.0 * kn * re / R * d));
        /* clamp: max(F_n, 0) */
        double fc = dl_law_normal(kn2R, etaR2, re, d, dd, 1, 1);
        DL_CHECK_NEAR(fc, ref > 0 ? ref : 0.0, tol);
        DL_CHECK(fc >= 0.0);
        /* the pair form (1/r_eff precomputed) is the same law: the same checks */
        const double ire = 1.0 / re;
        DL_CHECK_NEAR(dl_law_normal_inv(kn2R, etaR2, re, ire, d, dd, 1, 0), ref, tol);
        DL_CHECK_NEAR(dl_law_normal_inv(kn2R, etaR2, re, ire, d, dd, 0, 0), 2.0 * kn * re / R * d,
                      4e-16 * fabs(2.0 * kn * re / R * d));
        double fci = dl_law_normal_inv(kn2R, etaR2, re, ire, d, dd, 1, 1);
        DL_CHECK_NEAR(fci, ref > 0 ? ref : 0.0, tol);
        DL_CHECK(fci >= 0.0);
        /* the elastic term is written identically in both forms: equal bits */
        DL_CHECK(dl_law_normal_inv(kn2R, etaR2, re, ire, d, dd, 0, 0) ==
                 dl_law_normal(kn2R, etaR2, re, d, dd, 0, 0));
      }
  /* the two forms of the damping term differ in rounding only (η dδ/dt / r_eff against
   * η dδ/dt · (1/r_eff)): the reason both are kept (contact_law.h); find a case where
   * they differ, so that a change of either form shows up here */
  {
    int differ = 0;
    for (int q = 1; q < 200 && !differ; q++) {
      const double re = 0.2 + 0.001 * q, dd = 0.37 + 0.01 * q;
      differ = dl_law_normal(kn2R, etaR2, re, 0.0, dd, 1, 0) !=
               dl_law_normal_inv(kn2R, etaR2, re, 1.0 / re, 0.0, dd, 1, 0);
    }
    DL_CHECK(differ);
  }
  /* two mean disks: r_eff = R/2, so F_n = k_n δ + η dδ/dt exactly as in DESIGN.md */
  DL_CHECK_NEAR(dl_law_normal(kn2R, etaR2, 0.25, 1e-3, 0.5, 1, 0), 1e5 * 1e-3 + 100 * 0.5, 1e-12);
  /* wall (r_eff = r = R): F_n = 2 k_n δ + (η/2) dδ/dt */
  DL_CHECK_NEAR(dl_law_normal(kn2R, etaR2, 0.5, 1e-3, 0.5, 1, 0), 2e5 * 1e-3 + 50 * 0.5, 1e-12);
  /* unclamped law pulls (negative) while separating fast with small δ */
  DL_CHECK(dl_law_normal(kn2R, etaR2, 0.25, 1e-6, -1.0, 1, 0) < 0.0);
  DL_CHECK(dl_law_normal(kn2R, etaR2, 0.25, 1e-6, -1.0, 1, 1) == 0.0);
}

static void test_tangential(void) {
  const double kt = 3.3e4, mu = 0.3, dt = 1e-4;
  /* stick: below the cap the spring is the accumulated displacement, F = −k_t ζ */
  {
    double z = 0.0, fn = 10.0;
    double f = dl_law_tangential(kt, mu, fn, &z, 0.5, dt);
    DL_CHECK_NEAR(z, 0.5 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * 0.5 * dt, 1e-12);
    f = dl_law_tangential(kt, mu, fn, &z, 0.25, dt); /* accumulates */
    DL_CHECK_NEAR(z, 0.75 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * 0.75 * dt, 1e-12);
    f = dl_law_tangential(kt, mu, fn, &z, -1.0, dt); /* reverses through zero */
    DL_CHECK_NEAR(z, -0.25 * dt, 1e-20);
    DL_CHECK_NEAR(f, kt * 0.25 * dt, 1e-12);
  }
  /* slide: above the cap |F| = μ F_n, ζ cut back to μ F_n / k_t with its sign */
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    double z = 0.0, fn = 2.0;
    double vt = sgn * 3.0; /* k_t v dt = 9.9 > μ F_n = 0.6 */
    double f = dl_law_tangential(kt, mu, fn, &z, vt, dt);
    DL_CHECK_NEAR(f, -sgn * mu * fn, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * fn / kt, 1e-20);
    /* keep sliding the same way: stays at the cap */
    f = dl_law_tangential(kt, mu, fn, &z, vt, dt);
    DL_CHECK_NEAR(f, -sgn * mu * fn, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * fn / kt, 1e-20);
    /* a smaller F_n lowers the cap: ζ follows it down */
    f = dl_law_tangential(kt, mu, 1.0, &z, 0.0, dt);
    DL_CHECK_NEAR(f, -sgn * mu * 1.0, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * 1.0 / kt, 1e-20);
    /* reverse a little: back below the cap, the spring unloads elastically */
    double z0 = z;
    f = dl_law_tangential(kt, mu, 1.0, &z, -sgn * 0.1, dt);
    DL_CHECK_NEAR(z, z0 - sgn * 0.1 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * z, 1e-12);
    DL_CHECK(fabs(f) < mu * 1.0);
  }
  /* exactly at the cap boundary: F = μ F_n either way */
  {
    double fn = 1.0, z = mu * fn / kt;
    double f = dl_law_tangential(kt, mu, fn, &z, 0.0, dt);
    DL_CHECK_NEAR(fabs(f), mu * fn, 1e-15);
  }
  /* F_n <= 0 (unclamped tension or no load): zero tangential force and ζ cut to 0 */
  {
    const double fns[] = {0.0, -1.0, -1e-12};
    for (int q = 0; q < 3; q++) {
      double z = 1e-5;
      double f = dl_law_tangential(kt, mu, fns[q], &z, 1.0, dt);
      DL_CHECK(f == 0.0);
      DL_CHECK(z == 0.0);
    }
  }
  /* μ = 0: frictionless, no force */
  {
    double z = 0.0;
    double f = dl_law_tangential(kt, 0.0, 5.0, &z, 1.0, dt);
    DL_CHECK(f == 0.0);
    DL_CHECK(z == 0.0);
  }
  /* an accumulated history: sum of v dt over a sequence of steps below the cap */
  {
    double z = 0.0, sum = 0.0;
    for (int k = 0; k < 100; k++) {
      double vt = 0.01 * sin(0.1 * k);
      sum += vt * dt;
      double f = dl_law_tangential(kt, mu, 100.0, &z, vt, dt);
      DL_CHECK_NEAR(f, -kt * z, 1e-12);
    }
    DL_CHECK_NEAR(z, sum, 1e-18);
  }
}

/* The Coulomb cap and the force of a standing spring (what the observables read). */
static void test_cap_and_standing_force(void) {
  const double kt = 3.3e4, mu = 0.3;
  DL_CHECK(dl_law_coulomb_cap(mu, 2.0) == mu * 2.0);
  DL_CHECK(dl_law_coulomb_cap(mu, 0.0) == 0.0);
  DL_CHECK(dl_law_coulomb_cap(mu, -1.0) == 0.0);
  /* below the cap: −k_t ζ; above: −sgn(ζ) μ F_n; no load: 0 */
  DL_CHECK_NEAR(dl_law_tangential_force(kt, mu, 10.0, 1e-5), -kt * 1e-5, 1e-15);
  DL_CHECK_NEAR(dl_law_tangential_force(kt, mu, 10.0, -1e-5), kt * 1e-5, 1e-15);
  DL_CHECK(dl_law_tangential_force(kt, mu, 1.0, 1.0) == -mu * 1.0);
  DL_CHECK(dl_law_tangential_force(kt, mu, 1.0, -1.0) == mu * 1.0);
  DL_CHECK(dl_law_tangential_force(kt, mu, -1.0, 1e-5) == 0.0);
  /* the spring a step leaves gives the force that step returned (v_t = 0 next) */
  const double vts[] = {1e-3, -0.2, 3.0, -5.0};
  for (int q = 0; q < 4; q++) {
    double z = 2e-6;
    const double f = dl_law_tangential(kt, mu, 4.0, &z, vts[q], 1e-4);
    DL_CHECK_NEAR(dl_law_tangential_force(kt, mu, 4.0, z), f, 1e-15 * fabs(f) + 1e-300);
  }
}

int main(void) {
  test_normal();
  test_tangential();
  test_cap_and_standing_force();
  DL_TEST_MAIN_END();
}
