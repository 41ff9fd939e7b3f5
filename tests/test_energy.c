/* test_energy.c — energy conservation of velocity Verlet in the elastic limit.
 *
 * Effects: gravity only (no normal damping, no friction, no drag): the force is
 * conservative, F_n = 2 k_n (r_eff/R) δ with energy k_n (r_eff/R) δ² (walls: r_eff = r),
 * so E = KE + Σ m g y + Σ elastic (dl_sim_stats) is a constant of the exact motion.
 * Velocity Verlet is symplectic and second order: the energy error stays bounded and
 * scales like dt². Each system runs over a fixed time span at dt, dt/2, dt/4 (dt = t_c/50
 * of two mean disks) and the max relative error max_t |E(t) − E(0)| / E(0) is compared:
 *   * chain: 12 polydisperse disks on a line between the side walls (g = 0), not
 *     chaotic: ratio 4 within 15 % at the finer halving, 16 in [12, 24] over two;
 *   * gas: 36 polydisperse disks thrown around a box 6 d wide under gravity, and
 *   * column: 30 disks dropped onto each other into a bouncing heap — chaotic, so the
 *     error is averaged over 8 seeds and the ratio over two halvings must be 16 within a
 *     factor 2 ([8, 32]; first order would give 4); bound 1e-4 at t_c/50.
 * Starts have no contact (x jittered by at most 0.6 − r on a 1.2 d lattice), so the
 * initial force (gravity) is exact: dl_sim_create does not compute contact forces, and a
 * start in contact adds a first-order error (test_walls initial_force, docs/physics-tests.md). */
#include <gsl/gsl_rng.h>

#include "physics_util.h"

static double energy(const struct dl_sim *s) {
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  return st.ke + st.pe_grav + st.pe_elastic;
}

/* Advance s by nsteps single steps; return the largest |E - E0|/E0 and count the contacts
 * (grain–grain and wall) every `every` steps into *ncont; check that no grain left the
 * container, then free s and the scene. */
static double track_energy(struct dl_sim *s, struct dl_scene *sc, long nsteps, long every,
                           long *ncont) {
  double E0 = energy(s), maxerr = 0.0;
  long nc = 0;
  for (long k = 0; k < nsteps; k++) {
    pu_advance(s, 1);
    double err = fabs(energy(s) - E0) / E0;
    if (err > maxerr) maxerr = err;
    if (k % every == 0) {
      struct dl_sim_stats st;
      dl_sim_stats(s, &st);
      nc += st.ncontact + st.nwall;
    }
  }
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(sc);
  *ncont = nc;
  return maxerr;
}

/* Max relative energy error over time span T at dt = dt0 / div; also the number of
 * grain–grain and wall contacts seen (to show the test exercises them). */
static double run(int column, int seed, int div, double T, long *ncont) {
  const long n = column ? 30 : 36;
  const double L = 6.0;
  struct dl_scene sc;
  char text[512];
  double tc = M_PI / sqrt(1e5 / 0.5); /* undamped t_c of two mean disks */
  snprintf(text, sizeof text,
           "effects = [\"gravity\"];\n gravity = 9.81;\n grains = { count = %ld; };\n"
           "container = { width = %g; };\n integration = { dt = %.17g; };\n",
           n, L, tc / 50.0 / div);
  pu_scene(text, n, &sc);
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(g, (unsigned long)(100 * column + seed + 1));
  for (long k = 0; k < n; k++) {
    long row = k / 5, col = k % 5;
    double r = 0.5 * (1.0 + 0.2 * (2 * gsl_rng_uniform(g) - 1));
    double x = 0.6 + col * 1.2 + (0.6 - r) * (2 * gsl_rng_uniform(g) - 1); /* no overlap */
    double y = 0.7 + row * 1.3 + (column ? 0.0 : 0.5);
    double vx = column ? 0.0 : 2.0 * (2 * gsl_rng_uniform(g) - 1);
    double vy = column ? 0.0 : 2.0 * (2 * gsl_rng_uniform(g) - 1);
    pu_grain(&sc, k, x, y, r, vx, vy, 0.0);
  }
  gsl_rng_free(g);
  struct dl_sim *s = pu_create(&sc);
  return track_energy(s, &sc, (long)llround(T / sc.dt), 50, ncont);
}


/* A 1D chain: 12 polydisperse disks on the line y = 5 between the side walls (g = 0,
 * so vy stays exactly 0), random vx: every collision is two- or few-body along x, the
 * motion is not chaotic, and the runs at dt, dt/2, dt/4 follow the same collision
 * sequence. Max relative error over T = 1 (E0 = KE0). */
static double run_chain(int div, long *ncont) {
  const long n = 12;
  struct dl_scene sc;
  char text[512];
  double tc = M_PI / sqrt(1e5 / 0.5);
  snprintf(text, sizeof text,
           "effects = [\"gravity\"];\n gravity = 0;\n grains = { count = %ld; };\n"
           "container = { width = 20; };\n integration = { dt = %.17g; };\n",
           n, tc / 50.0 / div);
  pu_scene(text, n, &sc);
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(g, 11);
  for (long k = 0; k < n; k++) {
    double r = 0.5 * (1.0 + 0.2 * (2 * gsl_rng_uniform(g) - 1));
    pu_grain(&sc, k, 0.8 + 1.6 * k, 5.0, r, 3.0 * (2 * gsl_rng_uniform(g) - 1), 0.0, 0.0);
  }
  gsl_rng_free(g);
  struct dl_sim *s = pu_create(&sc);
  return track_energy(s, &sc, (long)llround(1.0 / sc.dt), 20, ncont);
}

static void chain_convergence(void) {
  double e[3];
  long nc[3];
  for (int a = 0; a < 3; a++) {
    e[a] = run_chain(1 << a, &nc[a]);
    printf("chain  dt = t_c/%-3d  max |dE|/E0 = %.3e  (contacts sampled: %ld)\n", 50 << a, e[a], nc[a]);
  }
  DL_CHECK(nc[0] > 30);
  DL_CHECK_MSG(e[0] < 1e-3, "chain: energy error %.3e at t_c/50", e[0]);
  for (int a = 0; a < 2; a++) printf("chain  ratio (dt)/(dt/2) = %.3f\n", e[a] / e[a + 1]);
  printf("chain  ratio (dt)/(dt/4) = %.3f\n", e[0] / e[2]);
  /* asymptotic halving t_c/100 -> t_c/200: 4 within 15 %; over two halvings 16 within
   * [12, 24] (first order would give 4, third order 64) */
  DL_CHECK_MSG(e[1] / e[2] > 3.4 && e[1] / e[2] < 4.6, "chain: energy error ratio %.3f is not 4", e[1] / e[2]);
  DL_CHECK_MSG(e[0] / e[2] > 12 && e[0] / e[2] < 24, "chain: energy error ratio %.3f is not 16", e[0] / e[2]);
}

static double TSPAN = 0.5;
#define NSEED 8
static void convergence(int column) {
  const char *name = column ? "column" : "gas";
  const double T = TSPAN;
  double e[3];
  long nc[3];
  for (int a = 0; a < 3; a++) {
    e[a] = 0;
    nc[a] = 0;
    for (int seed = 0; seed < NSEED; seed++) {
      long c;
      e[a] += run(column, seed, 1 << a, T, &c) / NSEED;
      nc[a] += c;
    }
    printf("%-6s dt = t_c/%-3d  <max |dE|/E0> = %.3e  (contacts sampled: %ld)\n", name, 50 << a,
           e[a], nc[a]);
  }
  DL_CHECK(nc[0] > 100); /* the span has many contacts */
  DL_CHECK_MSG(e[0] < 1e-4, "%s: energy error %.3e at t_c/50", name, e[0]);
  for (int a = 0; a < 2; a++) printf("%-6s ratio (dt)/(dt/2) = %.3f\n", name, e[a] / e[a + 1]);
  printf("%-6s ratio (dt)/(dt/4) = %.3f\n", name, e[0] / e[2]);
  /* chaotic: the runs at different dt decorrelate, so each halving alone is noisy (3..5
   * measured); over two halvings the seed-averaged ratio must be 16 within a factor 2
   * ([8, 32]); first order would give 4. */
  DL_CHECK_MSG(e[0] / e[2] > 8 && e[0] / e[2] < 32, "%s: energy error ratio %.3f over dt/4 is not ~16", name, e[0] / e[2]);
}

int main(int argc, char **argv) {
  if (argc > 1) TSPAN = atof(argv[1]);
  chain_convergence();
  convergence(0);
  convergence(1);
  DL_TEST_MAIN_END();
}
