/* test_determinism.c — docs/model.md §7 rules 2 and 3.
 *   * The same scene and seed give bit-identical state at 1 and at 2 threads, and from
 *     run to run, and at 3 and 4 threads (more threads than this machine's cores: the
 *     barriers must yield) with the force blocks split between the threads at random
 *     every 64 steps (DL_BALANCE_SHUFFLE), so no split changes a bit: dl_sim_state_hash, dl_sim_state_digest and memcmp of positions, velocities, omegas, forces,
 *     torques and radii, at an early step (mid-deposition) and at the end. The scene rains
 *     120 grains in (deposition, drag, batches), relaxes and runs 3 short dilation cycles.
 *   * The build uses no fast-math and no FP contraction: this file is compiled with the
 *     project's flags (dilato_flags via the library); a·b + c with volatile operands where
 *     the fused result differs from the two-rounding one must give the two-rounding one,
 *     and __FAST_MATH__ must not be defined. */
#include <stdint.h>

#include "physics_util.h"
#include "timing.h"

#ifdef __FAST_MATH__
#error "built with -ffast-math: docs/model.md §7 rule 3 forbids it"
#endif

static const char *SCENE =
    "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
    "gravity = 9.81;\n"
    "grains = { count = 120; seed = 42; };\n"
    "container = { width = 10; };\n"
    "deposition = { settle_ke = 1.0; batch = 60; relax_steps = 500; max_steps = 400000; };\n"
    "cycling = { amplitude = 2.5e-3; steps_per_cycle = 500; cycles = 3; };\n";

struct snap {
  uint64_t hash;
  uint64_t digest; /* dl_sim_state_digest: the whole stored state, memory order too */
  int64_t step;
  long n;
  double *a; /* xy, v, w, f, tq, r concatenated */
};

static void take(const struct dl_sim *s, struct snap *o) {
  long n = dl_sim_ngrains(s);
  o->hash = dl_sim_state_hash(s);
  o->digest = dl_sim_state_digest(s, 0);
  o->step = dl_sim_step(s);
  o->n = n;
  o->a = malloc((size_t)(9 * n + 1) * sizeof(double));
  dl_sim_get_positions(s, o->a);
  dl_sim_get_velocities(s, o->a + 2 * n);
  dl_sim_get_omegas(s, o->a + 4 * n);
  dl_sim_get_forces(s, o->a + 5 * n);
  dl_sim_get_torques(s, o->a + 7 * n);
  dl_sim_get_radii(s, o->a + 8 * n);
}

/* Run the scene at `threads`; snapshots after 600 steps and at the end. */
static void run(int threads, enum dl_balance bal, struct snap *early, struct snap *end,
                int *stage_seen) {
  struct dl_scene sc;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_scene_parse(SCENE, "determinism.cfg", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    exit(99);
  }
  const double t0 = dl__clock();
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, threads);
  dl_sim_set_balance(s, bal);
  DL_CHECK(pu_advance(s, 600) == 0);
  take(s, early);
  int seen = 0;
  for (int it = 0; it < 60 && dl_sim_stage(s) != 3; it++) { /* at most 60k steps */
    if (pu_advance(s, 1000)) break;
    if (!(seen & (1 << dl_sim_stage(s))) && threads == 1) printf("stage %d by step %lld\n", dl_sim_stage(s), (long long)dl_sim_step(s));
    seen |= 1 << dl_sim_stage(s);
  }
  *stage_seen = seen;
  take(s, end);
  DL_CHECK(dl_sim_stage(s) == 3);
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
  printf("%d thread%s (%s): %lld steps in %.3f s\n", threads, threads > 1 ? "s" : "",
         bal == DL_BALANCE_SHUFFLE ? "shuffled splits" : "measured balance", (long long)end->step,
         dl__clock() - t0);
}

static void same(const char *what, const struct snap *a, const struct snap *b) {
  DL_CHECK_MSG(a->step == b->step && a->n == b->n, "%s: step %lld/%lld, n %ld/%ld", what,
               (long long)a->step, (long long)b->step, a->n, b->n);
  if (a->n != b->n) return;
  DL_CHECK_MSG(a->hash == b->hash, "%s: state hash %016llx != %016llx", what,
               (unsigned long long)a->hash, (unsigned long long)b->hash);
  DL_CHECK_MSG(a->digest == b->digest, "%s: state digest %016llx != %016llx", what,
               (unsigned long long)a->digest, (unsigned long long)b->digest);
  DL_CHECK_MSG(memcmp(a->a, b->a, (size_t)(9 * a->n) * sizeof(double)) == 0,
               "%s: state arrays differ", what);
}

/* a·b + c evaluated in this translation unit under the project's flags */
static double mul_add(double a, double b, double c) { return a * b + c; }

static void test_fp_flags(void) {
  volatile double a = 1.0 + 0x1p-30, b = 1.0 - 0x1p-30, c = -1.0;
  /* exact a·b = 1 − 2^-60: rounds to 1, so two roundings give 0, the fused result −2^-60 */
  double r = mul_add(a, b, c);
  double direct = a * b + c;
  printf("a*b+c = %.17g (two roundings 0, fused %.17g), fma() = %.17g\n", r, -0x1p-60, fma(a, b, c));
  DL_CHECK_MSG(r == 0.0, "a*b+c = %.17g: contracted into an FMA", r);
  DL_CHECK_MSG(direct == 0.0, "inline a*b+c = %.17g: contracted into an FMA", direct);
  DL_CHECK(fma(a, b, c) == -0x1p-60); /* the operands do discriminate */
  /* fast-math would also break IEEE NaN and signed-zero semantics */
  volatile double z = 0.0, nan = z / z;
  DL_CHECK(nan != nan);
  DL_CHECK(signbit(-z * 1.0));
}

int main(void) {
  test_fp_flags();
  struct snap e1, f1, e2, f2, e3, f3;
  int seen1, seen2, seen3;
  struct snap e4, f4, e5, f5;
  int seen4, seen5;
  run(1, DL_BALANCE_MEASURED, &e1, &f1, &seen1);
  run(2, DL_BALANCE_MEASURED, &e2, &f2, &seen2);
  run(1, DL_BALANCE_MEASURED, &e3, &f3, &seen3);
  run(3, DL_BALANCE_SHUFFLE, &e4, &f4, &seen4);
  run(4, DL_BALANCE_SHUFFLE, &e5, &f5, &seen5);
  printf("end step %lld, %ld grains, hash %016llx; stages seen %#x\n", (long long)f1.step, f1.n,
         (unsigned long long)f1.hash, seen1);
  DL_CHECK(f1.n == 120);
  DL_CHECK(e1.step == 600 && e1.n > 0 && e1.n < 120); /* still depositing at step 600 */
  DL_CHECK(seen1 & (1 << 2));                          /* it did cycle */
  same("early, 1 vs 2 threads", &e1, &e2);
  same("end, 1 vs 2 threads", &f1, &f2);
  same("early, run to run", &e1, &e3);
  same("end, run to run", &f1, &f3);
  same("early, 1 vs 3 threads, shuffled splits", &e1, &e4);
  same("end, 1 vs 3 threads, shuffled splits", &f1, &f4);
  same("early, 1 vs 4 threads, shuffled splits", &e1, &e5);
  same("end, 1 vs 4 threads, shuffled splits", &f1, &f5);
  struct snap *all[] = {&e1, &f1, &e2, &f2, &e3, &f3, &e4, &f4, &e5, &f5};
  for (int q = 0; q < 10; q++) free(all[q]->a);
  DL_TEST_MAIN_END();
}
