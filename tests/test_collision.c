/* test_collision.c — binary head-on collision of two disks (no gravity, effect
 * normal_damping only) against independent references:
 *   * two mean disks, unclamped law: e = exp(−πγ/ω), t_c = π/ω (γ = η/(2 m_red),
 *     ω² = k/m_red − γ², k = k_n) — docs/model.md §2, §4, e = 0.4864;
 *   * unequal radii (0.4, 0.6) and the clamped law (F_n ≥ 0, e ≈ 0.539 for mean disks):
 *     a gsl_odeiv2 (rk8pd, tolerance 1e-13) solution of the same contact ODE
 *     m_red δ'' = −F_n(δ, δ'), F_n = 2k_n (r_eff/R) δ + η (R/(2r_eff)) δ', ended by the
 *     event δ = 0 (unclamped) or F_n = 0 (clamped: the disks then fly apart freely).
 * The velocity-Verlet e of one collision depends on where contact start and end fall in
 * a step (the unclamped force jumps there), so e and t_c are averaged over NPHASE start
 * phases (the initial gap shifted by fractions of u·dt); the mean-disk e is compared at
 * dt = t_c/50 within 0.7 % (docs/model.md §2, §4), the ODE cases at dt = t_c/200 within 0.25 %,
 * and every error must roughly halve when dt halves (first order, from the jump). */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "physics_util.h"
#include "sim.h"

#define NPHASE 64

/* ---------------------------------------------------------------- ODE reference --- */
struct ode_par {
  double k, c, mred;
  int clamp;
};

static double ode_fn(const double *y, const struct ode_par *p) {
  double f = p->k * y[0] + p->c * y[1];
  if (p->clamp && f < 0.0) f = 0.0;
  return f;
}

static int ode_rhs(double t, const double y[], double dydt[], void *params) {
  (void)t;
  const struct ode_par *p = params;
  dydt[0] = y[1];
  dydt[1] = -ode_fn(y, p) / p->mred;
  return GSL_SUCCESS;
}

/* event function: δ (unclamped) or F_n (clamped) */
static double ode_event(const double *y, const struct ode_par *p) {
  return p->clamp ? ode_fn(y, p) : y[0];
}

/* Integrate the contact from δ = 0, δ' = u to the event; returns e and the contact
 * duration (for the clamp: event time + free flight until δ = 0). */
static void ode_collision(double r1, double r2, double kn, double eta, int clamp, double u,
                          double *e, double *tc) {
  const double R = 0.5, rho = 4.0 / M_PI;
  double m1 = rho * M_PI * r1 * r1, m2 = rho * M_PI * r2 * r2;
  double reff = r1 * r2 / (r1 + r2);
  struct ode_par p = {2.0 * kn * reff / R, eta * R / (2.0 * reff), m1 * m2 / (m1 + m2), clamp};
  gsl_odeiv2_system sys = {ode_rhs, NULL, 2, &p};
  double w0 = sqrt(p.k / p.mred);
  double h = (M_PI / w0) / 4000.0;
  gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, h / 10, 1e-13, 1e-13);
  double t = 0.0, y[2] = {0.0, u};
  /* first step off the start (where δ = 0 itself) */
  double ta = t, ya[2];
  for (int it = 0; it < 1000000; it++) {
    ta = t;
    ya[0] = y[0];
    ya[1] = y[1];
    if (gsl_odeiv2_driver_apply(d, &t, t + h, y) != GSL_SUCCESS) break;
    if (ode_event(y, &p) <= 0.0) break;
  }
  /* bisect the event in [ta, t] re-integrating from the saved state at ta */
  double lo = ta, hi = t;
  double ylo[2] = {ya[0], ya[1]}, yev[2] = {y[0], y[1]};
  for (int it = 0; it < 80 && hi - lo > 1e-16; it++) {
    double mid = 0.5 * (lo + hi), tt = lo, ym[2] = {ylo[0], ylo[1]};
    gsl_odeiv2_driver_reset(d);
    gsl_odeiv2_driver_apply(d, &tt, mid, ym);
    if (ode_event(ym, &p) > 0.0) {
      lo = mid;
      ylo[0] = ym[0];
      ylo[1] = ym[1];
    } else {
      hi = mid;
      yev[0] = ym[0];
      yev[1] = ym[1];
    }
  }
  gsl_odeiv2_driver_free(d);
  double tev = 0.5 * (lo + hi);
  double vend = yev[1];
  *e = -vend / u;
  *tc = clamp ? tev + (yev[0] > 0 ? yev[0] / (-vend) : 0.0) : tev;
}

/* ---------------------------------------------------------------- DEM collision --- */
static char scene_text[1024];

/* One collision: disks r1 (left), r2 (right) approaching at relative speed u; the
 * initial surface gap is (3 + phase) u dt. Returns e and the contact duration t_c
 * (contact start and end from the exactly linear free flight before and after). */
static void dem_collision(double r1, double r2, int clamp, double dtfrac, double phase,
                          double *e, double *tc) {
  const double kn = 1e5, eta = 100, u = 1.0;
  struct dl_scene sc;
  /* dt from the mean-disk collision time (the same law as dl_scene_collision_time) */
  double w = sqrt(kn / 0.5 - (eta / 1.0) * (eta / 1.0));
  double dt = (M_PI / w) * dtfrac;
  snprintf(scene_text, sizeof scene_text,
           "effects = [\"gravity\", \"normal_damping\"];\n gravity = 0;\n"
           "grains = { count = 2; };\n container = { width = 10.0; };\n"
           "contact = { kn = %.17g; eta = %.17g; clamp_normal = %s; };\n"
           "integration = { dt = %.17g; };\n",
           kn, eta, clamp ? "true" : "false", dt);
  pu_scene(scene_text, 2, &sc);
  double m1 = pu_mass(r1), m2 = pu_mass(r2);
  double gap = (3.0 + phase) * u * dt;
  pu_grain(&sc, 0, 5.0 - r1 - 0.5 * gap, 5.0, r1, u * m2 / (m1 + m2), 0, 0);
  pu_grain(&sc, 1, 5.0 + r2 + 0.5 * gap, 5.0, r2, -u * m1 / (m1 + m2), 0, 0);
  struct dl_sim *s = pu_create(&sc);
  double xy[4], v[4];
  double tstart = gap / u; /* free flight: the gap closes linearly */
  int touched = 0;
  long nstep = 0;
  for (;;) {
    pu_advance(s, 1);
    nstep++;
    dl_sim_get_positions(s, xy);
    double g = xy[2] - xy[0] - r1 - r2;
    if (g < 0.0) touched = 1;
    if (touched && g > 0.0) {
      dl_sim_get_velocities(s, v);
      double uout = v[2] - v[0];
      *e = uout / u;
      *tc = dl_sim_time(s) - g / uout - tstart;
      break;
    }
    if (nstep > 100000) {
      *e = *tc = NAN;
      break;
    }
  }
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* Mean e and t_c over NPHASE start phases. */
static void dem_mean(double r1, double r2, int clamp, double dtfrac, double *e, double *tc,
                     double *emin, double *emax) {
  double se = 0, st = 0;
  *emin = 1e300;
  *emax = -1e300;
  for (int q = 0; q < NPHASE; q++) {
    double ee, tt;
    dem_collision(r1, r2, clamp, dtfrac, (double)q / NPHASE, &ee, &tt);
    se += ee;
    st += tt;
    if (ee < *emin) *emin = ee;
    if (ee > *emax) *emax = ee;
  }
  *e = se / NPHASE;
  *tc = st / NPHASE;
}

/* e and t_c at dt = t_c/50, /100, /200 against (eref, tref). Checks: every single-phase
 * e within 3 % at t_c/50 (docs/model.md §2, §4's measured spread); the phase-averaged e within
 * tol50 at t_c/50 (mean disks: 0.7 %, docs/model.md §4) or, for the ODE cases, within tol200 at
 * t_c/200; the phase-averaged t_c within 0.3 % at t_c/200; and both errors shrinking by
 * 1.5..3 per halving of dt (first order: 2). */
static void convergence(const char *name, double r1, double r2, int clamp, double eref,
                        double tref, double tol50, double tol200) {
  const double fr[3] = {1.0 / 50, 1.0 / 100, 1.0 / 200};
  double ee[3], et[3];
  for (int a = 0; a < 3; a++) {
    double e, tc, emin, emax;
    dem_mean(r1, r2, clamp, fr[a], &e, &tc, &emin, &emax);
    ee[a] = fabs(e / eref - 1.0);
    et[a] = fabs(tc / tref - 1.0);
    printf("%-22s dt = t_c/%-3.0f  e = %.6f (ref %.6f, err %.3e; single-phase range "
           "%+.2f%%..%+.2f%%)  t_c = %.6e (ref %.6e, err %.3e)\n",
           name, 1.0 / fr[a], e, eref, ee[a], 100 * (emin / eref - 1),
           100 * (emax / eref - 1), tc, tref, et[a]);
    if (a == 0)
      DL_CHECK_MSG(fabs(emin / eref - 1) <= 0.03 && fabs(emax / eref - 1) <= 0.03,
                   "%s: a single collision's e is off by more than 3 %% at t_c/50", name);
  }
  if (tol50 > 0)
    DL_CHECK_MSG(ee[0] <= tol50, "%s: phase-averaged e error %.3e > %.3e at dt = t_c/50", name,
                 ee[0], tol50);
  if (tol200 > 0)
    DL_CHECK_MSG(ee[2] <= tol200, "%s: phase-averaged e error %.3e > %.3e at dt = t_c/200", name,
                 ee[2], tol200);
  DL_CHECK_MSG(et[2] <= 0.003, "%s: phase-averaged t_c error %.3e > 0.3 %% at dt = t_c/200", name,
               et[2]);
  for (int a = 0; a < 2; a++) {
    double re = ee[a] / ee[a + 1], rt = et[a] / et[a + 1];
    printf("%-22s error ratio (t_c/%.0f)/(t_c/%.0f): e %.3f, t_c %.3f\n", name, 1 / fr[a],
           1 / fr[a + 1], re, rt);
    DL_CHECK_MSG(re > 1.5 && re < 3.0, "%s: e error did not halve with dt: ratio %.3f", name, re);
    DL_CHECK_MSG(rt > 1.5 && rt < 3.0, "%s: t_c error did not halve with dt: ratio %.3f", name, rt);
  }
}

int main(void) {
  gsl_set_error_handler_off();
  const double kn = 1e5, eta = 100;
  /* analytic reference for two mean disks */
  double mred = 0.5, k = kn, gam = eta / (2 * mred);
  double w = sqrt(k / mred - gam * gam);
  double e_an = exp(-M_PI * gam / w), tc_an = M_PI / w;
  printf("analytic mean disks: e = %.6f, t_c = %.6e\n", e_an, tc_an);
  DL_CHECK_NEAR(e_an, 0.4864, 5e-5); /* docs/model.md §2's number */

  /* the ODE reference reproduces the analytic answer (checks the reference itself) */
  double e_ode, tc_ode;
  ode_collision(0.5, 0.5, kn, eta, 0, 1.0, &e_ode, &tc_ode);
  printf("ODE mean disks: e = %.12f (analytic %.12f), t_c = %.12e (analytic %.12e)\n", e_ode,
         e_an, tc_ode, tc_an);
  DL_CHECK_REL(e_ode, e_an, 1e-9);
  DL_CHECK_REL(tc_ode, tc_an, 1e-9);
  /* and the linear contact gives e independent of the impact speed */
  double e2, t2;
  ode_collision(0.5, 0.5, kn, eta, 0, 3.0, &e2, &t2);
  DL_CHECK_REL(e2, e_an, 1e-9);

  /* the scene library's collision time is the same t_c */
  {
    struct dl_scene sc;
    pu_scene("effects = [\"gravity\", \"normal_damping\"]; grains = { count = 1; }; "
             "container = { width = 5; };",
             1, &sc);
    DL_CHECK_REL(dl_scene_collision_time(&sc), tc_an, 1e-14);
    dl_scene_free(&sc);
  }

  /* 1. two mean disks vs the analytic formula */
  convergence("mean disks", 0.5, 0.5, 0, e_an, tc_an, 0.007, 0.0025);

  /* 2. unequal radii vs the ODE */
  double e_u, tc_u;
  ode_collision(0.4, 0.6, kn, eta, 0, 1.0, &e_u, &tc_u);
  printf("ODE r = 0.4, 0.6: e = %.6f, t_c = %.6e\n", e_u, tc_u);
  convergence("r = 0.4 / 0.6", 0.4, 0.6, 0, e_u, tc_u, 0, 0.0025);

  /* 3. clamped law: mean disks (e ≈ 0.539) and unequal radii vs the ODE */
  double e_c, tc_c;
  ode_collision(0.5, 0.5, kn, eta, 1, 1.0, &e_c, &tc_c);
  printf("ODE clamped mean disks: e = %.6f, t_c = %.6e\n", e_c, tc_c);
  DL_CHECK_NEAR(e_c, 0.539, 0.001);
  convergence("clamped mean disks", 0.5, 0.5, 1, e_c, tc_c, 0, 0.0025);
  double e_cu, tc_cu;
  ode_collision(0.4, 0.6, kn, eta, 1, 1.0, &e_cu, &tc_cu);
  printf("ODE clamped r = 0.4, 0.6: e = %.6f, t_c = %.6e\n", e_cu, tc_cu);
  convergence("clamped r = 0.4 / 0.6", 0.4, 0.6, 1, e_cu, tc_cu, 0, 0.0025);

  DL_TEST_MAIN_END();
}
