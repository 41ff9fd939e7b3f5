/* test_slip.c — the slip rule contact.slip and the tangential stiffness contact.kt_scaling
 * in the force pass and in a whole column (the kernel alone: test_law.c `test_slip_loop`):
 *   * one contact of the force pass — a pair of unequal radii (0.4 and 0.6 d) and a grain
 *     of radius 0.6 d on the floor, both dilated by s = 1.004 — driven tangentially past
 *     the Coulomb cap and back, 0 → A → −A → A → 0 (A = 3 μ F_n / k_t,eff), against the
 *     analytic force–displacement loop of each rule with k_t,eff = 2 k_t r_eff / R
 *     ("reff": r_eff = 0.24 s for the pair, 0.6 s for the wall) or k_t ("constant");
 *   * "never" is in effect in the force pass, for pairs and for walls: after cycling, some
 *     grain–grain and some grain–wall springs stand beyond μ F_n / k_t, where "cut" keeps
 *     every one of them within it (up to one step's rounding), and the two runs differ;
 *   * "never" gives the same bits at 1 and 2 threads and on every instruction-set path this
 *     CPU has (DILATO_ISA, src/isa.h), like "cut" (test_determinism, isa_path.*);
 *     and so do "reff" under either rule;
 *   * a "never" run, and "reff" runs under either rule, checkpointed mid-cycle, loaded and
 *     run on give the straight run's state digest at 1 and at 2 threads, and the file keeps
 *     the rule and the scaling (bits of its effects, schemas 3 and 5; inspect shows them);
 *   * a scene that names the other rule, or the other scaling, than the checkpoint's is
 *     refused as a physics mismatch naming contact.slip, or contact.kt_scaling. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "dilato/checkpoint.h"
#include "dl_test.h"
#include "force.h"
#include "integrator.h"
#include "physics_util.h"
#include "sim.h"

#define SCENE_HEAD                                                                               \
  "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", "      \
  "\"dilation\"];\n"                                                                             \
  "gravity = 9.81;\n"                                                                            \
  "grains = { count = 120; seed = 42; };\n"                                                      \
  "container = { width = 10; };\n"                                                               \
  "deposition = { settle_ke = 1.0; batch = 60; relax_steps = 500; max_steps = 400000; };\n"      \
  "cycling = { amplitude = 5e-3; steps_per_cycle = 500; cycles = 4; };\n"

/* The column under rule `slip` and k_t scaling `kt`. */
static void parse_kt(const char *slip, const char *kt, struct dl_scene *sc) {
  char text[2048];
  snprintf(text, sizeof text, SCENE_HEAD "contact = { slip = \"%s\"; kt_scaling = \"%s\"; };\n", slip, kt);
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_scene_parse(text, "slip.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    exit(99);
  }
}
static void parse(const char *slip, struct dl_scene *sc) { parse_kt(slip, "constant", sc); }

/* Run to the end of the scene (or `stop` steps when > 0) at `threads`. */
static struct dl_sim *run(const struct dl_scene *sc, int threads, int64_t stop) {
  struct dl_sim *s = pu_create(sc);
  dl_sim_set_threads(s, threads);
  if (stop > 0) {
    DL_CHECK(pu_advance(s, stop) == 0);
    return s;
  }
  for (int it = 0; it < 200 && dl_sim_stage(s) != DL_STAGE_DONE; it++)
    if (pu_advance(s, 1000)) break;
  DL_CHECK(dl_sim_stage(s) == DL_STAGE_DONE);
  return s;
}

/* The largest k_t |ζ| / (μ F_n) over the grain–grain contacts and over the wall contacts
 * (F_n from the state with contact_law.h, as observe.c computes it). */
static void beyond_cap(const struct dl_sim *s, double *pairs, double *walls) {
  const int damp = 1, clamp = 0;
  *pairs = 0.0;
  *walls = 0.0;
  for (long p = 0; p < s->state.npair; p++) {
    if (s->state.zeta[p] == 0.0) continue;
    const long i = s->state.pi[p], j = s->state.pj[p];
    const double dx = s->state.x[j] - s->state.x[i], dy = s->state.y[j] - s->state.y[i];
    const double dist = sqrt(dx * dx + dy * dy), nx = dx / dist, ny = dy / dist;
    const double delta = s->derived.r[i] + s->derived.r[j] - dist;
    const double ddelta = -((s->state.vx[j] - s->state.vx[i]) * nx + (s->state.vy[j] - s->state.vy[i]) * ny) +
                          (s->state.r0[i] + s->state.r0[j]) * s->derived.sdot;
    const double fn = dl_law_normal_inv(s->derived.kn2R, s->derived.etaR2, s->nbr.preff0[p] * s->derived.s,
                                        s->nbr.pireff0[p] * s->derived.inv_s, delta, ddelta, damp, clamp);
    if (fn <= 0.0) continue;
    const double q = s->derived.kt * fabs(s->state.zeta[p]) / (s->derived.mu * fn);
    if (q > *pairs) *pairs = q;
  }
  for (long k = 0; k < s->state.n; k++) {
    const double r = s->derived.r[k], y = s->state.y[k], x = s->state.x[k];
    const double rdot = s->state.r0[k] * s->derived.sdot;
    const double d[3] = {r - y, r - x, r - (s->scene.width - x)};
    const double v[3] = {-s->state.vy[k], -s->state.vx[k], s->state.vx[k]};
    for (int w = 0; w < 3; w++) {
      if (d[w] <= 0.0 || s->state.zw[3 * k + w] == 0.0) continue;
      const double fn = dl_law_normal(s->derived.kn2R, s->derived.etaR2, r, d[w], rdot + v[w], damp, clamp);
      if (fn <= 0.0) continue;
      const double q = s->derived.kt * fabs(s->state.zw[3 * k + w]) / (s->derived.muw * fn);
      if (q > *walls) *walls = q;
    }
  }
}

/* ---------------------------------------------------------------- one driven contact */
/* The analytic loop (test_law.c): "never" F(u) = −sgn(u) min(k |u|, c); "cut" from the last
 * turning point u_p, where the spring stood at ζ_p: ζ = clamp(ζ_p + (u − u_p), ±c/k), F = −k ζ. */
static double ref_force(int cut, double k, double c, double u, double up, double zp) {
  if (!cut) {
    const double f = k * fabs(u);
    return -copysign(f < c ? f : c, u);
  }
  double z = zp + (u - up);
  if (z > c / k) z = c / k;
  if (z < -c / k) z = -c / k;
  return -k * z;
}

/* One force pass of the library (the variant the scene selected) at the dilation factor fc. */
static void force_pass(struct dl_sim *s, const struct dl__fac *fc) {
  dl__body_init(s, 0, s->state.n, 0);
  for (int b = 0; b < DL_NBLOCK; b++) {
    s->derived.grain_force(s, b, fc);
    s->derived.pair_force(s, b, fc);
  }
  dl__force_cross(s);
}

/* A pair (wall = 0: grains of radii 0.4 and 0.6 side by side, n = +x, driven by v_y of the
 * second) or a grain on the floor (wall = 1: radius 0.6, driven by v_x), overlapping by
 * δ = 0.01 at the dilation factor s = 1.004, no gravity: the tangential force of every pass
 * along the path 0 → A → −A → A → 0 against the analytic loop with k = 2 k_t r_eff / R or
 * k_t; the loop of the other stiffness (k_t, or 2 k_t r_eff / R) must be off it (k_t,eff /
 * k_t = 0.96 s for the pair, 2.4 s for the wall). */
static void driven_contact(int wall, int cut, int reff) {
  const double sf = 1.004, delta = 0.01, dt = 0x1p-14;
  char text[2048];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"friction\", \"wall_friction\", \"dilation\"];\n"
           "gravity = 0;\n grains = { count = %d; };\n container = { width = 4; };\n"
           "contact = { slip = \"%s\"; kt_scaling = \"%s\"; };\n integration = { dt = %.17g; };\n",
           wall ? 1 : 2, cut ? "cut" : "never", reff ? "reff" : "constant", dt);
  struct dl_scene sc;
  pu_scene(text, wall ? 1 : 2, &sc);
  double reff0;
  if (wall) {
    const double r0 = 0.6;
    pu_grain(&sc, 0, 2.0, r0 * sf - delta, r0, 0.0, 0.0, 0.0);
    reff0 = r0; /* a wall: r_eff = r */
  } else {
    const double r0a = 0.4, r0b = 0.6;
    pu_grain(&sc, 0, 1.0, 1.5, r0a, 0.0, 0.0, 0.0);
    pu_grain(&sc, 1, 1.0 + (r0a + r0b) * sf - delta, 1.5, r0b, 0.0, 0.0, 0.0);
    reff0 = r0a * r0b / (r0a + r0b); /* 0.24 */
  }
  struct dl_sim *s = pu_create(&sc);
  DL_CHECK(wall || s->state.npair == 1);
  const struct dl__fac fc = {sf, 1.0 / sf, 0.0};
  for (long k = 0; k < s->state.n; k++) s->derived.r[k] = s->state.r0[k] * sf; /* the walls read r */
  if (s->state.zeta) s->state.zeta[0] = 0.0;
  for (long k = 0; k < 3 * s->state.n; k++) s->state.zw[k] = 0.0;
  const double R = 0.5 * sc.diameter, re = reff0 * sf; /* the r_eff of the normal law at s */
  const double k = reff ? 2.0 * sc.kt * re / R : sc.kt, ko = reff ? sc.kt : 2.0 * sc.kt * re / R;
  const double fn = 2.0 * sc.kn * re / R * delta, mu = wall ? sc.wall_friction : sc.mu, c = mu * fn;
  const double v = c / k / 16.0 / dt; /* 16 steps per u_c = c / k, 48 per A = 3 u_c */
  const int nleg = 48, legs[] = {+1, -1, -1, +1, +1, -1};
  const long drv = wall ? 0 : 1;
  double u = 0.0, up = 0.0, zp = 0.0, zpo = 0.0, fprev = 0.0, foprev = 0.0, fnmax = 0.0;
  int dirprev = +1, bad = 0, slid = 0, other = 0;
  for (size_t L = 0; L < sizeof legs / sizeof *legs; L++) {
    const int dir = legs[L];
    if (dir != dirprev) { /* a turning point */
      up = u;
      zp = cut ? -fprev / k : u;
      zpo = cut ? -foprev / ko : u;
      dirprev = dir;
    }
    for (int q = 0; q < nleg; q++) {
      if (wall)
        s->state.vx[drv] = dir * v;
      else
        s->state.vy[drv] = dir * v;
      force_pass(s, &fc);
      u += dir * v * dt; /* the spring's own sum: v_t dt per pass */
      /* the tangential force: on the floor grain along +x, on the pair's second grain along t = +y */
      const double ft = wall ? s->scratch.f4[0][0] : s->scratch.f4[drv][1];
      const double fnor = wall ? s->scratch.f4[0][1] : s->scratch.f4[drv][0];
      const double want = ref_force(cut, k, c, u, up, zp), wo = ref_force(cut, ko, c, u, up, zpo);
      other += fabs(ft - wo) > 1e-9 * c;
      foprev = wo;
      if (fabs(ft - want) > 1e-9 * c) {
        if (bad < 3)
          fprintf(stderr, "%s %s %s, leg %zu step %d: F_t %.17g, analytic %.17g (k %.6g, cap %.6g)\n",
                  wall ? "wall" : "pair", cut ? "cut" : "never", reff ? "reff" : "constant", L, q, ft, want, k, c);
        bad++;
      }
      if (fabs(fnor - fn) > 1e-12 * fn) bad++; /* the normal force: 2 k_n (r_eff / R) δ */
      if (fabs(fnor) > fnmax) fnmax = fabs(fnor);
      slid += fabs(fabs(ft) - c) < 1e-12 * c;
      fprev = ft;
    }
  }
  printf("driven %s, %s, %s: k_t,eff %.6g (k_t %g), cap %.6g: %d of %d passes at the cap, %d off the analytic "
         "loop, %d off the other stiffness's\n",
         wall ? "wall" : "pair", cut ? "cut" : "never", reff ? "reff" : "constant", k, sc.kt, c, slid, 6 * nleg, bad,
         other);
  DL_CHECK_MSG(bad == 0, "driven %s, %s, %s: %d passes off the analytic loop", wall ? "wall" : "pair",
               cut ? "cut" : "never", reff ? "reff" : "constant", bad);
  DL_CHECK(slid > 50 && fabs(u) < 1e-15 && fnmax > 0.0); /* past the cap and back */
  DL_CHECK_MSG(other > 50, "driven %s: the other stiffness's loop is as close (%d passes off it)",
               wall ? "wall" : "pair", other);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_driven_contact(void) {
  for (int wall = 0; wall <= 1; wall++)
    for (int cut = 0; cut <= 1; cut++)
      for (int reff = 0; reff <= 1; reff++) driven_contact(wall, cut, reff);
}

static void test_rule_in_effect(void) {
  struct dl_scene cut, never;
  parse("cut", &cut);
  parse("never", &never);
  struct dl_sim *a = run(&cut, 1, 0), *b = run(&never, 1, 0);
  double pc, wc, pn, wn;
  beyond_cap(a, &pc, &wc);
  beyond_cap(b, &pn, &wn);
  printf("largest k_t|zeta| / (mu F_n): cut pairs %.6g walls %.6g; never pairs %.6g walls %.6g\n", pc, wc,
         pn, wn);
  /* "cut": within the cap of the step that cut it (F_n, recomputed here from the velocities
   * at the end of the step, moves by a few per cent within one step) */
  DL_CHECK_MSG(pc < 1.3 && wc < 1.3, "cut: a spring beyond the cap (%g, %g)", pc, wc);
  /* "never": far beyond it somewhere among the pairs (the walls: test_wall_slide) */
  DL_CHECK_MSG(pn > 10.0, "never: no pair spring beyond the cap (%g)", pn);
  (void)wn;
  DL_CHECK(dl_sim_state_digest(a, 0) != dl_sim_state_digest(b, 0));
  dl_sim_free(a);
  dl_sim_free(b);
  dl_scene_free(&cut);
  dl_scene_free(&never);
}

/* One grain sliding along the floor (thrown sideways at rest overlap, no spin): under
 * "never" its floor spring holds the whole distance slid since the contact began, under
 * "cut" it stays at μ F_n / k_t. (The side walls run the same kernel line with the same
 * rule; a grain cannot be held against them alone, since the container is wider than two
 * diameters: the column of test_rule_in_effect loads them.) */
static void test_wall_slide(void) {
  for (int cut = 0; cut <= 1; cut++) {
    struct dl_scene sc;
    char text[2048];
    const double r = 0.5, m = pu_mass(r), g = 9.81, kn = 1e5;
    const double y = r - m * g / (2.0 * kn * r / 0.5); /* the floor: 2 k_n (r/R) δ = m g */
    snprintf(text, sizeof text,
             "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\"];\n"
             "gravity = 9.81;\n grains = { count = 1; };\n container = { width = 4; };\n"
             "contact = { slip = \"%s\"; };\n",
             cut ? "cut" : "never");
    pu_scene(text, 1, &sc);
    pu_grain(&sc, 0, 1.0, y, r, 1.0, 0.0, 0.0);
    struct dl_sim *s = pu_create(&sc);
    const double x0 = s->state.x[0];
    DL_CHECK(pu_advance(s, 300) == 0);
    const double slid = s->state.x[0] - x0, z = s->state.zw[0];
    const double zcap = s->derived.muw * m * g / s->derived.kt;
    printf("floor, %s: slid %.6g, spring %.6g (mu m g / k_t = %.3g)\n", cut ? "cut" : "never", slid, z, zcap);
    DL_CHECK(slid > 0.02);
    if (cut) /* the contact point slides backwards relative to the floor: ζ > 0 at the cap */
      DL_CHECK_MSG(fabs(z) < 1.1 * zcap && fabs(z) > 0.9 * zcap, "floor, cut: spring %g, cap %g", z, zcap);
    else { /* the whole slide of the contact point: friction μ m g slows the centre
            * (v = v0 − μ g t) and spins the disk up (ω r = −2 μ g t), so the contact
            * point slides at v0 − 3 μ g t: ζ = v0 t − (3/2) μ g t² (the spring opposes it) */
      const double t = 300 * s->derived.dt, mu = s->derived.muw;
      const double want = 1.0 * t - 1.5 * mu * g * t * t;
      DL_CHECK_MSG(fabs(fabs(z) - want) < 0.01 * want, "floor, never: spring %g, analytic slide %g", z, want);
    }
    dl_sim_free(s);
    dl_scene_free(&sc);
  }
}

static void test_threads_and_paths(const char *slip, const char *kt) {
  struct dl_scene sc;
  parse_kt(slip, kt, &sc);
  struct dl_sim *s1 = run(&sc, 1, 0), *s2 = run(&sc, 2, 0), *s3 = run(&sc, 3, 0);
  const uint64_t d1 = dl_sim_state_digest(s1, 0);
  DL_CHECK_MSG(d1 == dl_sim_state_digest(s2, 0), "%s %s: 1 and 2 threads differ", slip, kt);
  DL_CHECK_MSG(d1 == dl_sim_state_digest(s3, 0), "%s %s: 1 and 3 threads differ", slip, kt);
  printf("%s %s: digest %016" PRIx64 " at 1, 2, 3 threads (kernels %s)\n", slip, kt, d1, dl_kernel_isa());
  dl_sim_free(s2);
  dl_sim_free(s3);
  /* every instruction-set path below the best one of this CPU */
  const char *paths[] = {"x86-64", "avx2"};
  const char *old = getenv("DILATO_ISA");
  char keep[64] = "";
  if (old) snprintf(keep, sizeof keep, "%s", old);
  const char *best = dl_kernel_isa();
  for (int k = 0; k < 2; k++) {
    if (!strcmp(paths[k], best)) break;
    setenv("DILATO_ISA", paths[k], 1);
    if (strcmp(dl_kernel_isa(), paths[k])) continue; /* this build has one path */
    struct dl_sim *sp = run(&sc, 2, 0);
    DL_CHECK_MSG(dl_sim_state_digest(sp, 0) == d1, "%s %s: kernels %s differ from %s", slip, kt, paths[k], best);
    printf("%s %s: kernels %s: same digest\n", slip, kt, paths[k]);
    dl_sim_free(sp);
  }
  if (old)
    setenv("DILATO_ISA", keep, 1);
  else
    unsetenv("DILATO_ISA");
  dl_sim_free(s1);
  dl_scene_free(&sc);
}

/* Resume under rule `slip` and scaling `kt`; `other_slip`, `other_kt` name a scene that
 * differs from it in one of them, and `field` the key the refusal must name. */
static void test_resume(const char *slip, const char *kt, const char *other_slip, const char *other_kt,
                        const char *field) {
  struct dl_scene sc, other;
  parse_kt(slip, kt, &sc);
  parse_kt(other_slip, other_kt, &other);
  const int never = !strcmp(slip, "never"), reff = !strcmp(kt, "reff");
  struct dl_error err;
  /* where the run ends: dl_sim_advance stops at the end of the cycles */
  struct dl_sim *ref = run(&sc, 1, 0);
  const int64_t end = dl_sim_step(ref);
  dl_sim_free(ref);
  uint64_t want = 0;
  for (int threads = 1; threads <= 2; threads++) {
    /* checkpoint in the middle of the cycles (not at a cycle boundary); the straight run
     * goes on from the same point in the same calls (the calls of dl_sim_advance are the
     * run driver's schedule, a pure function of the step: docs/DESIGN-notes.md) */
    struct dl_sim *a = run(&sc, threads, end - 777);
    DL_CHECK(dl_sim_stage(a) == DL_STAGE_CYCLE);
    char path[256];
    snprintf(path, sizeof path, "test_slip_ckpt_%s_%s_%d.h5", slip, kt, threads);
    DL_CHECK(dl_checkpoint_write(a, path, 0, &err) == DL_OK);
    DL_CHECK(pu_advance(a, 777) == 0);
    if (threads == 1) want = dl_sim_state_digest(a, 0);
    DL_CHECK_MSG(dl_sim_state_digest(a, 0) == want, "%s %s: straight run at %d threads differs", slip, kt, threads);
    dl_sim_free(a);
    struct dl_ckpt_info info;
    DL_CHECK(dl_checkpoint_inspect(path, &info, &err) == DL_OK);
    DL_CHECK(info.schema_version == DL_CHECKPOINT_SCHEMA_VERSION && info.schema_version >= 5);
    DL_CHECK(!!(info.effects & DL_EFFECT_SLIP_NEVER) == never && !!(info.effects & DL_EFFECT_KT_REFF) == reff);
    dl_ckpt_info_free(&info);
    struct dl_sim *b = NULL;
    DL_CHECK(dl_checkpoint_load(path, &sc, &b, NULL, &err) == DL_OK);
    if (!b) continue;
    DL_CHECK(dl_sim_scene(b)->slip == (never ? DL_SLIP_NEVER : DL_SLIP_CUT));
    DL_CHECK(dl_sim_scene(b)->kt_scaling == (reff ? DL_KT_REFF : DL_KT_CONSTANT));
    dl_sim_set_threads(b, threads);
    DL_CHECK(pu_advance(b, 777) == 0);
    DL_CHECK(dl_sim_step(b) == end);
    DL_CHECK_MSG(dl_sim_state_digest(b, 0) == want, "%s %s: resumed at %d threads differs", slip, kt, threads);
    dl_sim_free(b);
    /* the other rule or scaling is a different physics: refused, naming the field */
    struct dl_sim *c = NULL;
    DL_CHECK(dl_checkpoint_load(path, &other, &c, NULL, &err) == DL_ERR_MISMATCH);
    DL_CHECK_STR_CONTAINS(err.msg, field);
    if (c) dl_sim_free(c);
    remove(path);
  }
  dl_scene_free(&sc);
  dl_scene_free(&other);
}

int main(void) {
  test_driven_contact();
  test_rule_in_effect();
  test_wall_slide();
  test_threads_and_paths("never", "constant");
  test_threads_and_paths("cut", "reff");
  test_threads_and_paths("never", "reff");
  test_resume("never", "constant", "cut", "constant", "contact.slip");
  test_resume("cut", "reff", "cut", "constant", "contact.kt_scaling");
  test_resume("never", "reff", "never", "constant", "contact.kt_scaling");
  DL_TEST_MAIN_END();
}
