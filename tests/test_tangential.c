/* test_tangential.c — the Cundall–Strack tangential law in the engine against analytic
 * mechanics of a solid disk (I = m r²/2) on the floor (wall friction):
 *   A. slide → roll: a disk at rest height with v0, ω = 0 slides with friction μ m g:
 *      v = v0 − μ g t, ω = −2 μ g t / r, until rolling sets in at t* = v0/(3μg) with
 *      v = 2 v0 / 3; then it rolls (v + ω r = 0 on average).
 *   B. stick: a small v0 (spring force far below the cap) never slides; the contact
 *      point oscillates in the spring: ζ(t) = (v0/ω_t) sin(ω_t t), ω_t² = 3 k_t / m.
 *   C. history: a spinning disk dropped on the floor bounces: the floor spring ζ is
 *      non-zero only while in contact and exactly zero after each separation; torque
 *      and spin stay consistent: I ω − m r v_x is conserved to round-off (the only
 *      horizontal force is friction at the contact point), so the final rolling state
 *      is ω = ω0/3, v = −ω0 r/3.
 *   D. grain–grain: an oblique collision of two spinning disks: ζ ≠ 0 during contact,
 *      0 after; forces opposite, torques τ_i/r_i = τ_j/r_j = −F_t. */
#include "physics_util.h"
#include "sim.h"

static const double G = 9.81, MU = 0.3, KN = 1e5, KT = 3.3e4;

static void floor_scene(struct dl_scene *sc, double L, int damping) {
  char text[1024];
  snprintf(text, sizeof text,
           "effects = [\"gravity\"%s, \"wall_friction\"];\n gravity = %.17g;\n"
           "grains = { count = 1; };\n container = { width = %g; };\n"
           "contact = { kn = %g; kt = %g; mu = %g; };\n",
           damping ? ", \"normal_damping\"" : "", G, L, KN, KT, MU);
  pu_scene(text, 1, sc);
}

/* zw[0] of grain id 0 (the floor spring) */
static double floor_zeta(const struct dl_sim *s) { return s->state.zw[3 * s->derived.slot[0]]; }

static void test_slide_roll(void) {
  struct dl_scene sc;
  floor_scene(&sc, 40.0, 1);
  const double r = 0.5, m = pu_mass(r), v0 = 1.0, R = 0.5;
  const double deq = m * G * R / (2.0 * KN * r);
  pu_grain(&sc, 0, 5.0, r - deq, r, v0, 0.0, 0.0);
  struct dl_sim *s = pu_create(&sc);
  const double dt = sc.dt, tstar = v0 / (3 * MU * G);
  /* least-squares slopes of v(t) and ω(t) in the sliding phase 0.1 t* .. 0.9 t* */
  double st = 0, st2 = 0, sv = 0, stv = 0, sw = 0, stw = 0;
  long cnt = 0;
  double vavg = 0, slipavg = 0;
  long navg = 0;
  double v[2], w, xy[2];
  long nsteps = (long)(3.0 * tstar / dt);
  double t_roll = -1;
  for (long k = 1; k <= nsteps; k++) {
    pu_advance(s, 1);
    double t = dl_sim_time(s);
    dl_sim_get_velocities(s, v);
    dl_sim_get_omegas(s, &w);
    if (t > 0.1 * tstar && t < 0.9 * tstar) {
      st += t;
      st2 += t * t;
      sv += v[0];
      stv += t * v[0];
      sw += w;
      stw += t * w;
      cnt++;
    }
    if (t_roll < 0 && v[0] + w * r <= 0.0) t_roll = t;
    if (t > 1.5 * tstar) {
      vavg += v[0];
      slipavg += v[0] + w * r;
      navg++;
    }
  }
  double den = cnt * st2 - st * st;
  double av = (cnt * stv - st * sv) / den, aw = (cnt * stw - st * sw) / den;
  vavg /= navg;
  slipavg /= navg;
  printf("slide: dv/dt = %.6f (ref %.6f, rel err %.2e), domega/dt = %.6f (ref %.6f, rel err %.2e)\n",
         av, -MU * G, av / (-MU * G) - 1, aw, -2 * MU * G / r, aw / (-2 * MU * G / r) - 1);
  printf("roll: onset t = %.5f (ref t* = %.5f), <v> = %.6f (ref %.6f, rel err %.2e), <v + w r> = %.2e\n",
         t_roll, tstar, vavg, 2 * v0 / 3, vavg / (2 * v0 / 3) - 1, slipavg);
  DL_CHECK_REL(av, -MU * G, 0.005);
  DL_CHECK_REL(aw, -2 * MU * G / r, 0.005);
  DL_CHECK_NEAR(t_roll, tstar, 0.01 * tstar);
  DL_CHECK_REL(vavg, 2 * v0 / 3, 0.005);
  DL_CHECK_NEAR(slipavg, 0.0, 0.003 * v0);
  dl_sim_get_positions(s, xy);
  DL_CHECK_NEAR(xy[1], r - deq, 0.05 * deq); /* still resting on the floor */
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_stick(void) {
  struct dl_scene sc;
  floor_scene(&sc, 10.0, 1);
  const double r = 0.5, m = pu_mass(r), v0 = 0.005, R = 0.5;
  const double deq = m * G * R / (2.0 * KN * r);
  pu_grain(&sc, 0, 5.0, r - deq, r, v0, 0.0, 0.0);
  struct dl_sim *s = pu_create(&sc);
  const double dt = sc.dt, wt = sqrt(3.0 * KT / m), amp = v0 / wt;
  const double cap = MU * m * G;
  long nsteps = (long)(5 * 2 * M_PI / wt / dt);
  double maxz = 0, maxdev = 0, maxratio = 0, vsum = 0;
  for (long k = 1; k <= nsteps; k++) {
    pu_advance(s, 1);
    double t = dl_sim_time(s);
    double z = floor_zeta(s);
    if (fabs(z) > maxz) maxz = fabs(z);
    double dev = fabs(z - amp * sin(wt * t));
    if (dev > maxdev) maxdev = dev;
    double ratio = KT * fabs(z) / cap;
    if (ratio > maxratio) maxratio = ratio;
    double v[2];
    dl_sim_get_velocities(s, v);
    vsum += v[0];
  }
  /* ζ follows the analytic stick oscillation */
  printf("stick: max|zeta| = %.6e (ref %.6e), max |zeta - ref| / amp = %.2e, max k_t|zeta|/(mu m g) = %.3f\n",
         maxz, amp, maxdev / amp, maxratio);
  DL_CHECK_REL(maxz, amp, 0.01);
  DL_CHECK(maxdev <= 0.02 * amp);
  DL_CHECK(maxratio < 0.5); /* never at the cap: never slides */
  /* the mean velocity over whole periods is the rolling velocity 2 v0/3 */
  DL_CHECK_REL(vsum / nsteps, 2 * v0 / 3, 0.02);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_history_bounce(void) {
  struct dl_scene sc;
  floor_scene(&sc, 30.0, 1);
  const double r = 0.5, m = pu_mass(r), I = 0.5 * m * r * r, w0 = 20.0;
  pu_grain(&sc, 0, 20.0, r + 0.05, r, 0.0, 0.0, w0);
  struct dl_sim *s = pu_create(&sc);
  const double L0 = I * w0;
  long nsteps = (long)(2.5 / sc.dt);
  long in_contact = 0, nonzero = 0, bad_after = 0, separations = 0;
  int was = 0;
  double maxdL = 0;
  for (long k = 1; k <= nsteps; k++) {
    pu_advance(s, 1);
    double xy[2], v[2], w, f[2], tq;
    dl_sim_get_positions(s, xy);
    dl_sim_get_velocities(s, v);
    dl_sim_get_omegas(s, &w);
    dl_sim_get_forces(s, f);
    dl_sim_get_torques(s, &tq);
    double z = floor_zeta(s);
    int now = xy[1] < r;
    if (now) {
      in_contact++;
      if (z != 0.0) nonzero++;
      /* the floor contact: F_x = F_t and τ = r F_t, exactly */
      DL_CHECK_MSG(tq == r * f[0], "step %ld: torque %.17g != r F_x = %.17g", k, tq, r * f[0]);
    } else {
      if (z != 0.0) bad_after++;
      DL_CHECK_MSG(f[0] == 0.0 && tq == 0.0, "step %ld: force/torque without contact", k);
    }
    if (was && !now) separations++;
    was = now;
    double dL = fabs(I * w - m * r * v[0] - L0);
    if (dL > maxdL) maxdL = dL;
  }
  double v[2], w;
  dl_sim_get_velocities(s, v);
  dl_sim_get_omegas(s, &w);
  printf("bounce: %ld contact steps (%ld with zeta != 0), %ld separations, %ld non-zero zeta "
         "out of contact; max |dL|/L0 = %.2e; final v = %.5f (ref %.5f), w = %.5f (ref %.5f)\n",
         in_contact, nonzero, separations, bad_after, maxdL / L0, v[0], -w0 * r / 3, w, w0 / 3);
  DL_CHECK(separations >= 2); /* it bounced */
  DL_CHECK(nonzero > 0);
  DL_CHECK(bad_after == 0);
  DL_CHECK(maxdL <= 1e-12 * L0);
  DL_CHECK_REL(v[0], -w0 * r / 3, 0.01);
  DL_CHECK_REL(w, w0 / 3, 0.01);
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_pair_history(void) {
  struct dl_scene sc;
  pu_scene("effects = [\"gravity\", \"normal_damping\", \"friction\"];\n gravity = 0;\n"
           "grains = { count = 2; };\n container = { width = 20; };\n"
           "contact = { mu = 0.3; };\n",
           2, &sc);
  const double r1 = 0.45, r2 = 0.55;
  /* oblique impact: relative offset 0.4 d in y, spins opposite */
  pu_grain(&sc, 0, 9.0, 5.0, r1, 1.0, 0.0, 15.0);
  pu_grain(&sc, 1, 10.2, 5.4, r2, -1.0, 0.0, -5.0);
  struct dl_sim *s = pu_create(&sc);
  long contact_steps = 0, nonzero = 0, bad_after = 0;
  int was = 0, sep = 0;
  for (long k = 1; k <= 3000; k++) {
    pu_advance(s, 1);
    double xy[4], f[4], tq[2];
    dl_sim_get_positions(s, xy);
    dl_sim_get_forces(s, f);
    dl_sim_get_torques(s, tq);
    double dx = xy[2] - xy[0], dy = xy[3] - xy[1];
    double dist = sqrt(dx * dx + dy * dy);
    int now = dist < r1 + r2;
    double z = 0.0;
    for (long p = 0; p < s->state.npair; p++) z += fabs(s->state.zeta[p]);
    if (now) {
      contact_steps++;
      if (z != 0.0) nonzero++;
      DL_CHECK(f[0] == -f[2] && f[1] == -f[3]); /* action = reaction */
      /* τ_i/r_i = τ_j/r_j = −F_t with F_t the tangential force on j along t = (−n_y, n_x) */
      double nx = dx / dist, ny = dy / dist, ft = -f[2] * ny + f[3] * nx;
      double ftol = 1e-12 * hypot(f[2], f[3]);
      DL_CHECK_NEAR(tq[0] / r1, -ft, ftol);
      DL_CHECK_NEAR(tq[1] / r2, -ft, ftol);
    } else {
      if (z != 0.0) bad_after++;
      DL_CHECK(tq[0] == 0.0 && tq[1] == 0.0);
    }
    if (was && !now) sep = 1;
    was = now;
  }
  printf("pair: %ld contact steps (%ld with zeta != 0), separated = %d, non-zero zeta after: %ld\n",
         contact_steps, nonzero, sep, bad_after);
  DL_CHECK(contact_steps > 10 && nonzero > 0 && sep && bad_after == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

int main(void) {
  test_slide_roll();
  test_stick();
  test_history_bounce();
  test_pair_history();
  DL_TEST_MAIN_END();
}
