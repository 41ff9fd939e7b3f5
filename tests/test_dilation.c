/* test_dilation.c — thermal cycling of the radii (docs/model.md §3):
 *   r_i = r_i0 · (1 + ΔT (1 − cos 2πθ)/2),  θ = (step mod S)/S.
 * Every step of a run with dilation on, every radius (dl_sim_get_radii) is compared with
 * the formula evaluated with libm's cosl (long double) within 4 ulp relative, and equals
 * its rest radius exactly (==) at phase 0. dl_cossin_2pi_frac (src/dilation.h) is compared
 * with cosl/sinl of 2πk/S for many k and S within 4e-16 absolute (2 ulp of 1); the
 * long-double reference has ~1e-19 error, so the bound measures the engine's error. */
#include <float.h>
#include <stdint.h>

#include "dilation.h"
#include "physics_util.h"

static const long double PI_L = 3.14159265358979323846264338327950288L;

static void test_cossin(void) {
  const int64_t Ss[] = {2, 3, 4, 5, 6, 7, 8, 12, 16, 100, 360, 1000, 4999, 5000, 75000, 1000003, 1LL << 40};
  double maxc = 0, maxs = 0;
  long cnt = 0;
  for (size_t q = 0; q < sizeof Ss / sizeof *Ss; q++) {
    int64_t S = Ss[q];
    int64_t stride = S <= 5000 ? 1 : S / 4999;
    for (int64_t k = 0; k < S; k += stride) {
      double c, s;
      dl_cossin_2pi_frac(k, S, &c, &s);
      long double a = 2.0L * PI_L * (long double)k / (long double)S;
      double ec = fabs((double)((long double)c - cosl(a))), es = fabs((double)((long double)s - sinl(a)));
      if (ec > maxc) maxc = ec;
      if (es > maxs) maxs = es;
      cnt++;
      if (k == 0) DL_CHECK(c == 1.0 && s == 0.0);
    }
    /* exact quadrant points */
    if (S % 4 == 0) {
      double c, s;
      dl_cossin_2pi_frac(S / 4, S, &c, &s);
      DL_CHECK_NEAR(c, 0.0, 4e-16);
      DL_CHECK(s == 1.0);
      dl_cossin_2pi_frac(S / 2, S, &c, &s);
      DL_CHECK(c == -1.0);
      DL_CHECK_NEAR(s, 0.0, 4e-16);
    }
  }
  /* k outside [0, S): reduced mod S */
  {
    double c1, s1, c2, s2;
    dl_cossin_2pi_frac(7, 100, &c1, &s1);
    dl_cossin_2pi_frac(307, 100, &c2, &s2);
    DL_CHECK(c1 == c2 && s1 == s2);
    dl_cossin_2pi_frac(-93, 100, &c2, &s2);
    DL_CHECK(c1 == c2 && s1 == s2);
  }
  printf("dl_cossin_2pi_frac: %ld points, max |cos err| = %.3e, max |sin err| = %.3e\n", cnt, maxc, maxs);
  DL_CHECK(maxc <= 4e-16);
  DL_CHECK(maxs <= 4e-16);
}

static void test_radii(void) {
  const long n = 5, S = 100;
  const double A = 0.01;
  struct dl_scene sc;
  char text[512];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"dilation\"];\n"
           "gravity = 9.81;\n grains = { count = %ld; };\n container = { width = 8; };\n"
           "cycling = { amplitude = %.17g; steps_per_cycle = %ld; cycles = 4; };\n",
           n, A, S);
  pu_scene(text, n, &sc);
  const double r0s[] = {0.41, 0.5, 0.55, 0.6, 0.47};
  for (long k = 0; k < n; k++) pu_grain(&sc, k, 0.8 + 1.5 * k, 0.8, r0s[k], 0, 0, 0);
  struct dl_sim *s = pu_create(&sc);
  DL_CHECK(dl_sim_stage(s) == 2); /* cycle stage from step 0 */
  double r[8], rr[8];
  dl_sim_get_rest_radii(s, rr);
  for (long k = 0; k < n; k++) DL_CHECK(rr[k] == r0s[k]);
  double maxrel = 0;
  long zeros = 0;
  for (long step = 0; step <= 4 * S; step++) {
    if (step > 0 && pu_advance(s, 1)) break;
    dl_sim_get_radii(s, r);
    long kk = dl_sim_step(s) % S;
    long double th = (long double)kk / (long double)S;
    for (long k = 0; k < n; k++) {
      long double ref = (long double)r0s[k] * (1.0L + (long double)A * (1.0L - cosl(2.0L * PI_L * th)) / 2.0L);
      double rel = fabs((double)(((long double)r[k] - ref) / ref));
      if (rel > maxrel) maxrel = rel;
      if (kk == 0) {
        DL_CHECK_MSG(r[k] == r0s[k], "step %ld: r = %.17g != r0 = %.17g at phase 0", step, r[k], r0s[k]);
        zeros++;
      }
    }
    if (kk == S / 2) /* peak: r0 (1 + ΔT) */
      for (long k = 0; k < n; k++) DL_CHECK_REL(r[k], r0s[k] * (1 + A), 4 * DBL_EPSILON);
  }
  printf("radii: %ld steps, max rel err vs cosl formula = %.3e (%.2f ulp), %ld phase-0 checks\n",
         4 * S, maxrel, maxrel / DBL_EPSILON, zeros);
  DL_CHECK(maxrel <= 4 * DBL_EPSILON);
  DL_CHECK(zeros == 5 * n);
  DL_CHECK(dl_sim_stage(s) == 3); /* done after 4 cycles */
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

int main(void) {
  DL_CHECK(LDBL_MANT_DIG >= 64); /* the long-double reference must be more precise */
  test_cossin();
  test_radii();
  DL_TEST_MAIN_END();
}
