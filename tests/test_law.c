/* test_law.c — the pure contact-law kernels of src/contact_law.h (the only place the
 * force pass, the walls and the observables take the law from) against the formulas of
 * docs/model.md §2, written out independently here:
 *   F_n = 2 k_n (r_eff/R) δ + η (R/(2 r_eff)) dδ/dt   (optionally clamped at 0)
 *   ζ ← ζ + v_t dt,  F_t = −sgn(ζ) min(k_t|ζ|, μ max(F_n, 0)),  ζ cut to μF_n/k_t at the cap
 * (slip rule "cut"), or never cut (slip rule "never"), with k_t constant or k_t,eff =
 * 2 k_t r_eff / R (contact.kt_scaling = "reff"), and the tangential springs' drive
 * ½ k̇_t ζ_el² of the energy budget. */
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
  /* two mean disks: r_eff = R/2, so F_n = k_n δ + η dδ/dt exactly as in docs/model.md §2 */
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
    double f = dl_law_tangential(kt, mu, fn, &z, 0.5, dt, 1);
    DL_CHECK_NEAR(z, 0.5 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * 0.5 * dt, 1e-12);
    f = dl_law_tangential(kt, mu, fn, &z, 0.25, dt, 1); /* accumulates */
    DL_CHECK_NEAR(z, 0.75 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * 0.75 * dt, 1e-12);
    f = dl_law_tangential(kt, mu, fn, &z, -1.0, dt, 1); /* reverses through zero */
    DL_CHECK_NEAR(z, -0.25 * dt, 1e-20);
    DL_CHECK_NEAR(f, kt * 0.25 * dt, 1e-12);
  }
  /* slide: above the cap |F| = μ F_n, ζ cut back to μ F_n / k_t with its sign */
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    double z = 0.0, fn = 2.0;
    double vt = sgn * 3.0; /* k_t v dt = 9.9 > μ F_n = 0.6 */
    double f = dl_law_tangential(kt, mu, fn, &z, vt, dt, 1);
    DL_CHECK_NEAR(f, -sgn * mu * fn, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * fn / kt, 1e-20);
    /* keep sliding the same way: stays at the cap */
    f = dl_law_tangential(kt, mu, fn, &z, vt, dt, 1);
    DL_CHECK_NEAR(f, -sgn * mu * fn, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * fn / kt, 1e-20);
    /* a smaller F_n lowers the cap: ζ follows it down */
    f = dl_law_tangential(kt, mu, 1.0, &z, 0.0, dt, 1);
    DL_CHECK_NEAR(f, -sgn * mu * 1.0, 1e-15);
    DL_CHECK_NEAR(z, sgn * mu * 1.0 / kt, 1e-20);
    /* reverse a little: back below the cap, the spring unloads elastically */
    double z0 = z;
    f = dl_law_tangential(kt, mu, 1.0, &z, -sgn * 0.1, dt, 1);
    DL_CHECK_NEAR(z, z0 - sgn * 0.1 * dt, 1e-20);
    DL_CHECK_NEAR(f, -kt * z, 1e-12);
    DL_CHECK(fabs(f) < mu * 1.0);
  }
  /* exactly at the cap boundary: F = μ F_n either way */
  {
    double fn = 1.0, z = mu * fn / kt;
    double f = dl_law_tangential(kt, mu, fn, &z, 0.0, dt, 1);
    DL_CHECK_NEAR(fabs(f), mu * fn, 1e-15);
  }
  /* F_n <= 0 (unclamped tension or no load): zero tangential force and ζ cut to 0 */
  {
    const double fns[] = {0.0, -1.0, -1e-12};
    for (int q = 0; q < 3; q++) {
      double z = 1e-5;
      double f = dl_law_tangential(kt, mu, fns[q], &z, 1.0, dt, 1);
      DL_CHECK(f == 0.0);
      DL_CHECK(z == 0.0);
    }
  }
  /* μ = 0: frictionless, no force */
  {
    double z = 0.0;
    double f = dl_law_tangential(kt, 0.0, 5.0, &z, 1.0, dt, 1);
    DL_CHECK(f == 0.0);
    DL_CHECK(z == 0.0);
  }
  /* an accumulated history: sum of v dt over a sequence of steps below the cap */
  {
    double z = 0.0, sum = 0.0;
    for (int k = 0; k < 100; k++) {
      double vt = 0.01 * sin(0.1 * k);
      sum += vt * dt;
      double f = dl_law_tangential(kt, mu, 100.0, &z, vt, dt, 1);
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
    const double f = dl_law_tangential(kt, mu, 4.0, &z, vts[q], 1e-4, 1);
    DL_CHECK_NEAR(dl_law_tangential_force(kt, mu, 4.0, z), f, 1e-15 * fabs(f) + 1e-300);
  }
}

/* The analytic force of one contact whose tangential displacement u follows a prescribed
 * path, under each slip rule, at a constant cap c = μ F_n (u_c = c / k_t):
 *   "never": ζ = u, so F(u) = −sgn(u) min(k_t |u|, c): one curve, no hysteresis;
 *   "cut":   the elastic–perfectly-plastic loop: from the last turning point u_p, where the
 *            spring stood at ζ_p, ζ = clamp(ζ_p + (u − u_p), −u_c, u_c) and F = −k_t ζ. */
static double ref_cut_force(double kt, double c, double zp, double du) {
  const double uc = c / kt;
  double z = zp + du;
  if (z > uc) z = uc;
  if (z < -uc) z = -uc;
  return -kt * z;
}
static double ref_never_force(double kt, double c, double u) {
  const double f = kt * fabs(u);
  return -copysign(f < c ? f : c, u);
}

/* One contact driven past the cap and back, several times (0 → +A → −A → +A → 0 with
 * A = 3 u_c), in steps of exact binary size so that the sum of v_t dt is exact: the kernel
 * against the analytic loop of each rule at every step, and the work of the loop: the cut
 * spring dissipates 4 c (A − u_c) per full loop, the uncut one nothing (its force is a
 * function of u). Then the same closed path with a cap that is low on the way out and high
 * on the way back (what a dilation cycle does to a contact's F_n): the uncut spring does
 * positive net work on the grains, the cut one still dissipates. */
static void test_slip_loop(void) {
  const double kt = 4096.0, mu = 0.5, fn = 2.0, c = mu * fn, uc = c / kt; /* u_c = 2^-12 */
  const double A = 3.0 * uc, dt = 1.0 / 1024.0, v = uc / 16.0 / dt; /* 16 steps per u_c */
  const int nleg = (int)(A / (v * dt) + 0.5);                        /* steps per A */
  const int legs[] = {+1, -1, -1, +1, +1, -1}; /* 0→A, A→0→−A, −A→0→A, A→0 */
  for (int cut = 0; cut <= 1; cut++) {
    double zeta = 0.0, u = 0.0, up = 0.0, zp = 0.0, work = 0.0, fprev = 0.0;
    int dirprev = +1, bad = 0;
    for (size_t L = 0; L < sizeof legs / sizeof *legs; L++) {
      const int dir = legs[L];
      if (dir != dirprev) { /* a turning point: the cut loop restarts from here */
        up = u;
        zp = cut ? -fprev / kt : u;
        dirprev = dir;
      }
      for (int k = 0; k < nleg; k++) {
        const double vt = dir * v;
        const double f = dl_law_tangential(kt, mu, fn, &zeta, vt, dt, cut);
        u += vt * dt;
        const double ref = cut ? ref_cut_force(kt, c, zp, u - up) : ref_never_force(kt, c, u);
        if (fabs(f - ref) > 1e-12 * c) bad++;
        if (!cut && zeta != u) bad++; /* "never" keeps the whole displacement */
        if (cut && fabs(zeta) > uc * (1 + 1e-15)) bad++;
        work += 0.5 * (f + fprev) * vt * dt; /* power F v_t on the grains, trapezoid */
        fprev = f;
      }
    }
    DL_CHECK_MSG(bad == 0, "slip rule %s: %d steps off the analytic loop", cut ? "cut" : "never", bad);
    DL_CHECK_NEAR(u, 0.0, 1e-18);
    /* the work of the loop on the grains, from the analytic loop: with A = 3 u_c the cut
     * spring stores c u_c / 2 on the first u_c, slides A − u_c, then on each of the legs
     * A→−A and −A→A crosses back elastically over 2 u_c (no net work) and slides
     * 2A − 2 u_c, and on A→0 slides A − 2 u_c, ending at ζ = −u_c: W = −c u_c/2 −
     * c (6A − 7 u_c). The kinks fall on step boundaries (u_c is 16 steps), so the
     * trapezoid is exact up to rounding. The uncut spring's force is a function of u: a
     * closed path does no work. */
    const double want = cut ? -0.5 * c * uc - c * (6.0 * A - 7.0 * uc) : 0.0;
    DL_CHECK_MSG(fabs(work - want) < 1e-9 * c * A, "slip rule %s: loop work %.17g, analytic %.17g",
                 cut ? "cut" : "never", work, want);
  }
  /* the same contact out to A under a cap c/2 and back to 0 under the cap c: the uncut
   * spring gives back more than it took (W = c (A − u_c/2) − c1 (A − u1/2) > 0, with c1 = c/2,
   * u1 = c1/k_t); the cut one dissipates (W = −c1 (A − u1/2) + c1 u1/2 − c u_c/2 −
   * c (A − u1 − u_c) < 0) */
  for (int cut = 0; cut <= 1; cut++) {
    const double fn1 = 0.5 * fn, c1 = mu * fn1, u1 = c1 / kt;
    double zeta = 0.0, work = 0.0, fprev = 0.0;
    for (int leg = 0; leg < 2; leg++) {
      const double vt = leg ? -v : v, f_n = leg ? fn : fn1;
      for (int k = 0; k < nleg; k++) {
        double f = dl_law_tangential(kt, mu, f_n, &zeta, vt, dt, cut);
        /* the force at the start of the leg under the new cap (the cap changes at the turn) */
        const double f0 = k == 0 && leg ? dl_law_tangential_force(kt, mu, f_n, zeta - vt * dt) : fprev;
        work += 0.5 * (f + f0) * vt * dt;
        fprev = f;
      }
    }
    const double want = cut ? -c1 * (A - u1 / 2) + c1 * u1 / 2 - c * uc / 2 - c * (A - u1 - uc)
                            : c * (A - uc / 2) - c1 * (A - u1 / 2);
    DL_CHECK_MSG(fabs(work - want) < 1e-9 * c * A, "slip rule %s, cap raised at the turn: work %.17g, "
                 "analytic %.17g", cut ? "cut" : "never", work, want);
    DL_CHECK(cut ? work < 0.0 : work > 0.0);
  }
}

/* The tangential stiffness: k_t under "constant" whatever r_eff; 2 k_t r_eff / R under
 * "reff", so k_t itself for two disks of the mean radius (exactly, with R = 1/2: 4 k_t ·
 * 1/4), 0.96 k_t for radii 0.4 and 0.6, 2.4 k_t for a disk of 0.6 on a wall; its rate
 * 2 k_t r0_eff ṡ / R (0 under "constant"). The drive ½ k̇ ζ_el² with ζ_el = F_t / k: ½ k̇ ζ²
 * below the cap, ½ k̇ (μ F_n / k)² at it; with ζ held, it is d(F_t² / (2 k))/dt as k changes. */
static void test_kt_scaling(void) {
  const double kt = 3.3e4, R = 0.5, kt2R = dl_law_kt2R(kt, R);
  DL_CHECK(kt2R == 2.0 * kt / R);
  DL_CHECK(dl_law_tangential_stiffness(kt, kt2R, dl_law_reff(R, R), 1) == kt);
  const double reffs[] = {0.25, 0.24, 0.6, 1e-3, 40.0};
  for (size_t a = 0; a < sizeof reffs / sizeof *reffs; a++) {
    DL_CHECK(dl_law_tangential_stiffness(kt, kt2R, reffs[a], 0) == kt);
    DL_CHECK_NEAR(dl_law_tangential_stiffness(kt, kt2R, reffs[a], 1), 2.0 * kt * reffs[a] / R,
                  1e-15 * kt * reffs[a] / R);
  }
  DL_CHECK_NEAR(dl_law_tangential_stiffness(kt, kt2R, dl_law_reff(0.4, 0.6), 1), 0.96 * kt, 1e-11 * kt);
  DL_CHECK_NEAR(dl_law_tangential_stiffness(kt, kt2R, 0.6, 1), 2.4 * kt, 1e-11 * kt);
  /* under dilation r_eff = r0_eff s: the stiffness and its rate */
  const double r0eff = 0.24, sdot = 0.37, s0 = 1.002, h = 1e-7;
  DL_CHECK(dl_law_tangential_stiffness_rate(kt2R, r0eff, sdot, 0) == 0.0);
  const double kdot = dl_law_tangential_stiffness_rate(kt2R, r0eff, sdot, 1);
  DL_CHECK_NEAR(kdot, 2.0 * kt * r0eff * sdot / R, 1e-12 * kt);
  const double ka = dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(r0eff, s0 - h * sdot), 1);
  const double kb = dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(r0eff, s0 + h * sdot), 1);
  DL_CHECK_NEAR((kb - ka) / (2.0 * h), kdot, 1e-6 * kdot);
  /* the drive: below the cap (ζ = 1e-6, cap 1) ½ k̇ ζ², and d/dt of ½ k ζ² at ζ held */
  const double k = dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(r0eff, s0), 1), mu = 0.3, fn = 100.0;
  const double z = 1e-6, ft = dl_law_tangential_force(k, mu, fn, z);
  DL_CHECK_NEAR(dl_law_tangential_drive_power(kdot, k, ft), 0.5 * kdot * z * z, 1e-12 * kdot * z * z);
  const double ua = dl_law_tangential_energy(ka, dl_law_tangential_force(ka, mu, fn, z));
  const double ub = dl_law_tangential_energy(kb, dl_law_tangential_force(kb, mu, fn, z));
  DL_CHECK_NEAR((ub - ua) / (2.0 * h), dl_law_tangential_drive_power(kdot, k, ft), 1e-6 * kdot * z * z);
  /* at the cap (ζ = 1, far beyond μ F_n / k): ζ_el = μ F_n / k, so the drive is ½ k̇ (μ F_n / k)² */
  const double fc = dl_law_tangential_force(k, mu, fn, 1.0), zc = mu * fn / k;
  DL_CHECK(fc == -mu * fn);
  DL_CHECK_NEAR(dl_law_tangential_drive_power(kdot, k, fc), 0.5 * kdot * zc * zc, 1e-12 * kdot * zc * zc);
  /* no spring, no stiffness change: no drive */
  DL_CHECK(dl_law_tangential_drive_power(kdot, 0.0, 0.0) == 0.0);
  DL_CHECK(dl_law_tangential_drive_power(0.0, k, ft) == 0.0);
  DL_CHECK(dl_law_tangential_drive_power(-kdot, k, ft) < 0.0); /* a softening spring gives energy back */
}

int main(void) {
  test_normal();
  test_tangential();
  test_cap_and_standing_force();
  test_slip_loop();
  test_kt_scaling();
  DL_TEST_MAIN_END();
}
