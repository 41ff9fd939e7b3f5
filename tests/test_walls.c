/* test_walls.c — the wall law of force.c (a wall is a body of infinite radius and mass:
 * r_eff = r, so F_n = 2 k_n (r/R) δ + η (R/(2r)) dδ/dt) against statics:
 *   * a disk resting on the floor sits at δ = m g R / (2 k_n r) once the damped
 *     oscillation has decayed;
 *   * three disks of radius r in a row in L = 6r − ε (the outer ones in the corners,
 *     pressed against the side wall and the neighbour): horizontal balance
 *     2k_n(r/R)δ_w = 2k_n(r/2R)δ_p with 2δ_w + 2δ_p = ε gives δ_w = ε/6, δ_p = ε/3;
 *     vertically each rests at the floor δ;
 *   * containment: a violent jumble of disks never leaves the container
 *     (x − r ≥ −tol, x + r ≤ L + tol, y − r ≥ −tol at every step checked).
 * Group `initial_force` (a separate ctest entry): a disk created at its equilibrium
 * overlap must feel zero net force at step 0 (velocity Verlet's first half-kick uses the
 * force of the initial state). */
#include <gsl/gsl_rng.h>

#include "physics_util.h"

static const double G = 9.81, KN = 1e5, R = 0.5;

static double floor_delta(double r) { return pu_mass(r) * G * R / (2.0 * KN * r); }

static void test_rest(void) {
  const double radii[] = {0.5, 0.6, 0.41};
  for (int q = 0; q < 3; q++) {
    double r = radii[q];
    struct dl_scene sc;
    pu_scene("effects = [\"gravity\", \"normal_damping\"];\n gravity = 9.81;\n"
             "grains = { count = 1; };\n container = { width = 5; };\n",
             1, &sc);
    pu_grain(&sc, 0, 2.5, r, r, 0, 0, 0); /* touching, at rest: falls into the floor */
    struct dl_sim *s = pu_create(&sc);
    pu_advance(s, (long)(2.0 / sc.dt));
    double xy[2], v[2];
    dl_sim_get_positions(s, xy);
    dl_sim_get_velocities(s, v);
    double d = r - xy[1], dref = floor_delta(r);
    printf("rest r = %.2f: delta = %.10e (ref %.10e, rel err %.2e), |v| = %.1e\n", r, d, dref,
           d / dref - 1, hypot(v[0], v[1]));
    DL_CHECK_REL(d, dref, 1e-6);
    DL_CHECK(hypot(v[0], v[1]) < 1e-8);
    DL_CHECK_NEAR(xy[0], 2.5, 0.0);
    DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
    dl_sim_free(s);
    dl_scene_free(&sc);
  }
}

static void test_corners(void) {
  /* three equal disks in a row in L = 6r − ε: δ_w = ε/6 at each side wall, δ_p = ε/3 */
  const double r = 0.5, eps = 3e-4, L = 6 * r - eps;
  struct dl_scene sc;
  char text[512];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\"];\n gravity = 9.81;\n"
           "grains = { count = 3; polydispersity = 0; };\n container = { width = %.17g; };\n", L);
  pu_scene(text, 3, &sc);
  pu_grain(&sc, 0, r, r, r, 0, 0, 0);
  pu_grain(&sc, 1, 0.5 * L, r, r, 0, 0, 0);
  pu_grain(&sc, 2, L - r, r, r, 0, 0, 0);
  struct dl_sim *s = pu_create(&sc);
  pu_advance(s, (long)(2.0 / sc.dt));
  double xy[6];
  dl_sim_get_positions(s, xy);
  double dw0 = r - xy[0], dw1 = r - (L - xy[4]);
  double dp0 = 2 * r - (xy[2] - xy[0]), dp1 = 2 * r - (xy[4] - xy[2]);
  printf("corners: wall overlaps %.6e %.6e (ref %.6e), pair overlaps %.6e %.6e (ref %.6e), "
         "floor %.6e (ref %.6e)\n", dw0, dw1, eps / 6, dp0, dp1, eps / 3, r - xy[1], floor_delta(r));
  DL_CHECK_REL(dw0, eps / 6, 1e-6);
  DL_CHECK_REL(dw1, eps / 6, 1e-6);
  DL_CHECK_REL(dp0, eps / 3, 1e-6);
  DL_CHECK_REL(dp1, eps / 3, 1e-6);
  for (int k = 0; k < 3; k++) DL_CHECK_REL(r - xy[2 * k + 1], floor_delta(r), 1e-6);
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_containment(void) {
  const long n = 40;
  struct dl_scene sc;
  pu_scene("effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\"];\n"
           "gravity = 9.81;\n grains = { count = 40; };\n container = { width = 8; };\n",
           n, &sc);
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(g, 5);
  for (long k = 0; k < n; k++) {
    double r = 0.5 * (1 + 0.2 * (2 * gsl_rng_uniform(g) - 1));
    double x = 0.6 + (k % 6) * 1.35, y = 0.7 + (k / 6) * 1.3;
    double a = 2 * M_PI * gsl_rng_uniform(g);
    pu_grain(&sc, k, x, y, r, 4 * cos(a), 4 * sin(a), 40 * (2 * gsl_rng_uniform(g) - 1));
  }
  gsl_rng_free(g);
  struct dl_sim *s = pu_create(&sc);
  long bad = 0, nst = (long)(1.5 / sc.dt);
  double maxov = 0;
  for (long k = 0; k < nst; k += 5) {
    if (pu_advance(s, 5)) {
      bad++;
      break;
    }
    bad += pu_outside(s, PU_WALL_TOL);
    struct dl_sim_stats st;
    dl_sim_stats(s, &st);
    if (st.max_overlap > maxov) maxov = st.max_overlap;
  }
  printf("containment: %ld escapes, max overlap %.3e d\n", bad, maxov);
  DL_CHECK(bad == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_initial_force(void) {
  const double r = 0.5, m = pu_mass(r);
  struct dl_scene sc;
  pu_scene("effects = [\"gravity\", \"normal_damping\"];\n gravity = 9.81;\n"
           "grains = { count = 1; };\n container = { width = 5; };\n",
           1, &sc);
  pu_grain(&sc, 0, 2.5, r - floor_delta(r), r, 0, 0, 0);
  struct dl_sim *s = pu_create(&sc);
  double f[2], v[2];
  dl_sim_get_forces(s, f);
  printf("initial force of a disk at its rest overlap: (%.3e, %.3e) (ref 0, weight %.3e)\n", f[0], f[1], m * G);
  DL_CHECK_MSG(fabs(f[1]) < 1e-9 * m * G,
               "dl_sim_create leaves F = %.6g (gravity only) instead of the contact + body force 0", f[1]);
  pu_advance(s, 1);
  dl_sim_get_velocities(s, v);
  DL_CHECK_MSG(fabs(v[1]) < 1e-9, "after one step vy = %.3e (expected 0: the disk is in equilibrium)", v[1]);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

int main(int argc, char **argv) {
  const char *group = argc > 1 ? argv[1] : "main";
  if (!strcmp(group, "initial_force")) {
    test_initial_force();
  } else {
    test_rest();
    test_corners();
    test_containment();
  }
  DL_TEST_MAIN_END();
}
