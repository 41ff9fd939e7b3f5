/* test_mobilisation.c — dl_sim_mobilisation_profile against the analytic mechanics of a
 * solid disk on the floor (the cases of test_tangential.c) and of two disks pressed
 * against each other by gravity:
 *   A. slide → roll: while a disk launched at v0 slides, its floor contact is at the
 *      Coulomb cap: m = |F_t|/(μ_w F_n) = 1 to 1e-9, and fully mobilised; once it rolls
 *      the spring left at the cap oscillates elastically below it (m < 1 − 1e-6: the
 *      contact no longer slides).
 *   B. stick: a small v0 keeps the contact in its spring, m(t) = k_t |ζ(t)| / (μ_w m g),
 *      ζ the analytic ζ(t) = (v0/ω_t) sin(ω_t t) (to 2 %), never mobilised at 0.999.
 *   C. slices and counts: one grain–grain contact (a disk resting on another, on the
 *      floor, away from the side walls) is counted in the slice of
 *      its contact point, the floor contact in the slice of the lower centre; without the
 *      friction effects every count is zero. */
#include "dilato/dilato.h"
#include "physics_util.h"
#include "sim.h"

/* the wall friction differs from the grains' so that the wall contacts must use μ_w */
static const double G = 9.81, MU = 0.3, MUW = 0.5, KN = 1e5, KT = 3.3e4;

/* A solid disk of radius R0 resting on the floor of a box L wide (at its equilibrium
 * overlap under its weight), launched along the floor at v0; sc is the scene it runs. */
static const double R0 = 0.5;
static struct dl_sim *floor_disk(struct dl_scene *sc, double L, double v0) {
  char text[1024];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\"];\n"
           " gravity = %.17g;\n grains = { count = 1; };\n"
           " container = { width = %g; wall_friction = %g; };\n"
           "contact = { kn = %g; kt = %g; mu = %g; };\n",
           G, L, MUW, KN, KT, MU);
  pu_scene(text, 1, sc);
  const double deq = pu_mass(R0) * G * R0 / (2.0 * KN * R0); /* mean radius R = 0.5 */
  pu_grain(sc, 0, 5.0, R0 - deq, R0, v0, 0.0, 0.0);
  return pu_create(sc);
}

static void test_slide_roll(void) {
  struct dl_scene sc;
  const double v0 = 1.0;
  struct dl_sim *s = floor_disk(&sc, 40.0, v0);
  const double tstar = v0 / (3 * MUW * G);
  struct dl_mobilisation mob[4];
  long nsteps = (long)(3.0 * tstar / sc.dt), slide_checked = 0, roll_checked = 0;
  double worst_slide = 0.0, worst_roll = 0.0;
  for (long k = 1; k <= nsteps; k++) {
    pu_advance(s, 1);
    double t = dl_sim_time(s);
    if (k % 20) continue;
    dl_sim_mobilisation_profile(s, 1.0, 4, 0.999, mob);
    DL_CHECK(mob[0].wall_contacts == 1 && mob[1].wall_contacts == 0 && mob[0].contacts == 0);
    if (mob[0].wall_contacts != 1) break;
    if (t > 0.1 * tstar && t < 0.9 * tstar) {
      double e = fabs(mob[0].wall_ratio_sum - 1.0);
      if (e > worst_slide) worst_slide = e;
      DL_CHECK(mob[0].wall_mobilised == 1);
      slide_checked++;
    }
    if (t > 1.5 * tstar) {
      if (mob[0].wall_ratio_sum > worst_roll) worst_roll = mob[0].wall_ratio_sum;
      dl_sim_mobilisation_profile(s, 1.0, 4, 1.0 - 1e-6, mob);
      DL_CHECK(mob[0].wall_mobilised == 0);
      roll_checked++;
    }
  }
  printf("slide: %ld samples, max |m - 1| = %.2e; roll: %ld samples, max m = %.2e\n", slide_checked,
         worst_slide, roll_checked, worst_roll);
  DL_CHECK(slide_checked > 10 && roll_checked > 10);
  DL_CHECK(worst_slide < 1e-9);
  DL_CHECK(worst_roll < 1.0 - 1e-6);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_stick(void) {
  struct dl_scene sc;
  const double m = pu_mass(R0), v0 = 0.005;
  struct dl_sim *s = floor_disk(&sc, 10.0, v0);
  const double wt = sqrt(3.0 * KT / m), amp = v0 / wt;
  long nsteps = (long)(3 * 2 * M_PI / wt / sc.dt), n = 0;
  double maxdev = 0.0, maxm = 0.0;
  struct dl_mobilisation mob[2];
  for (long k = 1; k <= nsteps; k++) {
    pu_advance(s, 1);
    double t = dl_sim_time(s);
    dl_sim_mobilisation_profile(s, 1.0, 2, 0.999, mob);
    DL_CHECK(mob[0].wall_mobilised == 0);
    double ref = KT * amp * fabs(sin(wt * t)) / (MUW * m * G);
    double dev = fabs(mob[0].wall_ratio_sum - ref);
    if (dev > maxdev) maxdev = dev;
    if (mob[0].wall_ratio_sum > maxm) maxm = mob[0].wall_ratio_sum;
    n++;
  }
  double mref = KT * amp / (MUW * m * G);
  printf("stick: max m = %.4f (ref %.4f), max |m - ref| = %.2e over %ld steps\n", maxm, mref, maxdev, n);
  DL_CHECK_REL(maxm, mref, 0.02);
  DL_CHECK(maxdev < 0.02 * mref);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_pair_slices(void) {
  for (int friction = 1; friction >= 0; friction--) {
    struct dl_scene sc;
    char text[1024];
    snprintf(text, sizeof text,
             "effects = [\"gravity\", \"normal_damping\"%s];\n gravity = %.17g;\n"
             "grains = { count = 2; };\n container = { width = 2.5; };\n"
             "contact = { kn = %g; kt = %g; mu = %g; };\n",
             friction ? ", \"friction\", \"wall_friction\"" : "", G, KN, KT, MU);
    pu_scene(text, 2, &sc);
    /* two disks of radius 0.5 stacked in a box 2.5 wide: touching neither side wall */
    pu_grain(&sc, 0, 1.25, 0.5, 0.5, 0.0, 0.0, 0.0);
    pu_grain(&sc, 1, 1.25, 1.5, 0.5, 0.0, 0.0, 0.0);
    struct dl_sim *s = pu_create(&sc);
    pu_advance(s, 20000); /* settle: both contacts loaded by the weights */
    struct dl_mobilisation mob[5];
    /* slices of 0.4: the lower centre (0.5) in slice 1, the contact point (≈ 1.0) in slice 2 */
    dl_sim_mobilisation_profile(s, 0.4, 5, 0.999, mob);
    long tc = 0, tw = 0;
    for (int k = 0; k < 5; k++) {
      tc += mob[k].contacts;
      tw += mob[k].wall_contacts;
    }
    printf("stack (friction %d): contacts per slice %ld %ld %ld %ld %ld, walls %ld %ld\n", friction,
           mob[0].contacts, mob[1].contacts, mob[2].contacts, mob[3].contacts, mob[4].contacts,
           mob[0].wall_contacts, mob[1].wall_contacts);
    if (friction) {
      DL_CHECK(mob[2].contacts == 1 && tc == 1);
      DL_CHECK(mob[1].wall_contacts == 1 && tw == 1);
      /* resting straight on each other: no tangential load */
      DL_CHECK(mob[2].ratio_sum < 1e-6 && mob[2].mobilised == 0);
    } else {
      DL_CHECK(tc == 0 && tw == 0);
    }
    dl_sim_free(s);
    dl_scene_free(&sc);
  }
}

int main(void) {
  test_slide_roll();
  test_stick();
  test_pair_slices();
  DL_TEST_MAIN_END();
}
