/* test_budget.c — the energy budget (output.energy_budget; docs/analysis.md, "The energy
 * budget"; observe.c), on a column of 120 grains rained in, relaxed and then branched
 * (grains.from) into 2 cycles at ΔT = 5e-3, where contacts slide, with either slip rule
 * and either tangential stiffness (contact.kt_scaling "constant" and "reff"):
 *   * the budget closes: per cycle, residual = ΔKE + ΔU_n + ΔU_t + ΔU_g − (W_drive −
 *     D_damp − D_fric + W_drag) = ΔKE + ΔU_n + ΔU_g − (W_drive − W_drive,t − D_damp +
 *     W_t,pairs + W_t,walls + W_drag) is small against W_drive and D_damp, and shrinks
 *     with dt at the order stated in docs/physics-tests.md (measured at dt0, dt0/2, dt0/4,
 *     the cycle kept in time: S, 2S, 4S steps);
 *   * under "cut" the friction dissipation D_fric = W_drive,t − W_t − ΔU_t of every cycle
 *     is not negative (pairs and walls apart); under "never" it is printed (it may be);
 *     W_drive,t, the part of the drive the tangential springs take as their stiffness
 *     2 k_t r_eff / R changes ("reff"), is 0 under "constant" and not under "reff";
 *   * one grain rocking on the floor on its tangential spring, below the cap, through a
 *     cycle at ΔT = 0.05: its friction dissipation D_fric = W_drive,t − W_t − ΔU_t is zero
 *     to the integrator's error, over each half of the cycle, under "reff" (where
 *     W_drive,t is what the stiffening spring took: without it, −W_t − ΔU_t = −W_drive,t)
 *     and "constant" (W_drive,t = 0);
 *   * the budget changes no bit of the state: dl_sim_energy_advance and dl_sim_advance
 *     reach one dl_sim_state_digest and dl_sim_state_hash, at 1 and 2 threads, both rules;
 *   * the sums go through a checkpoint: a run checkpointed mid-cycle, loaded and run on
 *     ends with the straight run's sums and digest, bit for bit; the run loop (dl_run)
 *     stopped mid-cycle and resumed writes the straight run's energy series bit for bit,
 *     and a run without the budget writes none (DL_ERR_NOTFOUND);
 *   * checkpoints of schemas 1 and 2 (restart/fixtures) load with the budget off and zero.
 *   * dilato-energy makes its table of those runs (a row per cycle, a summary) and refuses
 *     a series without the budget.
 * Usage: test_budget [DILATO_ENERGY] (in a scratch folder; DILATO_SOURCE_DIR: fixtures). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/run.h"
#include "dilato/series.h"
#include "dl_test.h"
#include "physics_util.h"
#include "sim.h"

#define EFFECTS                                                                                  \
  "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", "      \
  "\"dilation\"];\n"                                                                             \
  "gravity = 9.81;\n"                                                                            \
  "container = { width = 10; };\n"
#define S0 4000  /* steps per cycle at dt0 */
#define NCYC 2   /* cycles measured        */
#define AMP "5e-3"

static char g_start[4096]; /* the deposited packing at the start of cycle 0 */
static double g_dt0;

static void parse(const char *text, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_parse(text, "budget.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "test_budget: %s\n", err.msg);
    exit(99);
  }
}

/* Rain in, relax, stop at the first step of cycling and save that state. */
static void make_start(void) {
  struct dl_scene sc;
  parse(EFFECTS "grains = { count = 120; seed = 42; };\n"
                "deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; batch = 60; relax_steps = 2000; };\n"
                "cycling = { amplitude = " AMP "; steps_per_cycle = 500; cycles = 4; };\n",
        &sc);
  g_dt0 = sc.dt;
  struct dl_sim *s = pu_create(&sc);
  for (int it = 0; it < 1000 && dl_sim_stage(s) != DL_STAGE_CYCLE; it++) {
    int64_t k = dl_sim_steps_to_cycle_end(s);
    if (pu_advance(s, k > 0 && k < 5000 ? k : 5000)) break;
  }
  DL_CHECK(dl_sim_stage(s) == DL_STAGE_CYCLE && dl_sim_phase(s) == 0.0);
  char cwd[2048];
  DL_CHECK(getcwd(cwd, sizeof cwd) != NULL);
  mkdir("budget_test", 0777);
  snprintf(g_start, sizeof g_start, "%s/budget_test/start.h5", cwd);
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_checkpoint_write(s, g_start, 0, &err) == DL_OK, "%s", err.msg);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* The branch of the start state with rule `slip`, tangential stiffness `kt` ("constant" or
 * "reff"), dt0/2^h, cycles of S0·2^h steps. */
static void branch_scene(const char *slip, const char *kt, int h, int budget, struct dl_scene *sc) {
  char text[8192];
  snprintf(text, sizeof text,
           EFFECTS "grains = { count = 120; seed = 42; from = \"%s\"; };\n"
                   "contact = { slip = \"%s\"; kt_scaling = \"%s\"; };\n"
                   "integration = { dt = %.17g; };\n"
                   "cycling = { amplitude = " AMP "; steps_per_cycle = %d; cycles = %d; };\n"
                   "output = { energy_budget = %s; };\n",
           g_start, slip, kt, g_dt0 / (double)(1 << h), S0 << h, NCYC + 2, budget ? "true" : "false");
  parse(text, sc);
}

struct cycle_budget {
  double w_drive, d_damp, w_tp, w_tw, w_drag, w_dtp, w_dtw, dke, dun, dug, dutp, dutw, res;
};

/* Budget of cycles 0..NCYC-1 of a branch at dt0/2^h. */
static void measure(const char *slip, const char *kt, int h, struct cycle_budget *cb) {
  struct dl_scene sc;
  branch_scene(slip, kt, h, 1, &sc);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_energy_start(s, 1);
  struct dl_sim_energy a, b;
  dl_sim_energy(s, &a);
  for (int c = 0; c < NCYC; c++) {
    struct dl_error err = {0};
    DL_CHECK_MSG(dl_sim_energy_advance(s, (int64_t)S0 << h, &err) == DL_OK, "%s", err.msg);
    dl_sim_energy(s, &b);
    struct cycle_budget *q = &cb[c];
    q->w_drive = b.w_drive - a.w_drive;
    q->d_damp = b.d_damp - a.d_damp;
    q->w_tp = b.w_t_pairs - a.w_t_pairs;
    q->w_tw = b.w_t_walls - a.w_t_walls;
    q->w_drag = b.w_drag - a.w_drag;
    q->w_dtp = b.w_drive_t_pairs - a.w_drive_t_pairs;
    q->w_dtw = b.w_drive_t_walls - a.w_drive_t_walls;
    q->dke = b.ke - a.ke;
    q->dun = b.u_n - a.u_n;
    q->dug = b.u_g - a.u_g;
    q->dutp = b.u_t_pairs - a.u_t_pairs;
    q->dutw = b.u_t_walls - a.u_t_walls;
    q->res = q->dke + q->dun + q->dug -
             (q->w_drive - q->w_dtp - q->w_dtw - q->d_damp + q->w_tp + q->w_tw + q->w_drag);
    a = b;
  }
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_closes(const char *slip, const char *kt) {
  struct cycle_budget cb[3][NCYC];
  double R[3] = {0, 0, 0};
  const int reff = !strcmp(kt, "reff");
  for (int h = 0; h < 3; h++) {
    measure(slip, kt, h, cb[h]);
    for (int c = 0; c < NCYC; c++) {
      const struct cycle_budget *q = &cb[h][c];
      const double dfp = q->w_dtp - q->w_tp - q->dutp, dfw = q->w_dtw - q->w_tw - q->dutw;
      printf("%s %s dt0/%d cycle %d: W_drive %.6e (tangential pairs %.3e walls %.3e) D_damp %.6e "
             "W_t pairs %.6e walls %.6e dKE %.3e dU_n %.3e dU_g %.6e D_fric pairs %.6e walls %.6e "
             "residual %.3e (%.2e W_drive, %.2e D_damp)\n",
             slip, kt, 1 << h, c, q->w_drive, q->w_dtp, q->w_dtw, q->d_damp, q->w_tp, q->w_tw, q->dke,
             q->dun, q->dug, dfp, dfw, q->res, q->res / q->w_drive, q->res / q->d_damp);
      /* contacts slide: friction dissipates as much as the damping, or more */
      DL_CHECK_MSG(dfp > 0.1 * q->d_damp && dfw > 0.01 * q->d_damp,
                   "%s %s dt0/%d cycle %d: too little sliding for the test", slip, kt, 1 << h, c);
      DL_CHECK(q->w_drag == 0.0); /* no drag while cycling */
      /* the tangential springs' drive: none with a constant k_t, some with "reff" */
      if (reff) /* small here (6e-5 W_drive: ΔT/2 of the springs' energy), but above the
                 * residual at dt0/4, so the order test below sees it (test_stuck_spring too) */
        DL_CHECK_MSG(fabs(q->w_dtp) > 1e-5 * q->w_drive && fabs(q->w_dtw) > 0.0,
                     "%s reff dt0/%d cycle %d: no tangential drive (%.3e, %.3e)", slip, 1 << h, c, q->w_dtp,
                     q->w_dtw);
      else
        DL_CHECK(q->w_dtp == 0.0 && q->w_dtw == 0.0);
      /* closes: the residual is small against the drive and the damping */
      const double tol = 1e-3 / (double)(1 << (2 * h));
      DL_CHECK_MSG(fabs(q->res) < tol * q->w_drive && fabs(q->res) < tol * q->d_damp,
                   "%s %s dt0/%d cycle %d: residual %.3e against W_drive %.3e, D_damp %.3e (bound %.1e)",
                   slip, kt, 1 << h, c, q->res, q->w_drive, q->d_damp, tol);
      /* "cut": the friction dissipation of a cycle is not negative (pairs and walls apart) */
      if (!strcmp(slip, "cut"))
        DL_CHECK_MSG(dfp > -1e-9 * fabs(q->w_tp) && dfw > -1e-9 * fabs(q->w_tw),
                     "cut %s dt0/%d cycle %d: D_fric pairs %.3e, walls %.3e < 0", kt, 1 << h, c, dfp, dfw);
      R[h] += fabs(q->res);
    }
  }
  const double o1 = log2(R[0] / R[1]), o2 = log2(R[1] / R[2]), o = 0.5 * log2(R[0] / R[2]);
  printf("%s %s: sum over %d cycles of |residual| at dt0, dt0/2, dt0/4: %.3e %.3e %.3e; order %.2f, "
         "%.2f (over both halvings %.2f)\n", slip, kt, NCYC, R[0], R[1], R[2], o1, o2, o);
  /* second order (docs/physics-tests.md); the column is chaotic, so the runs at the three
   * dt part ways and one halving scatters: each halving >= 1.3, both together in [1.6, 2.6] */
  DL_CHECK_MSG(o1 >= 1.3 && o2 >= 1.3 && o >= 1.6 && o <= 2.6, "%s %s: residual order %.2f, %.2f (%.2f)",
               slip, kt, o1, o2, o);
}

/* One grain on the floor, at its rest overlap, thrown sideways so slowly that its floor
 * spring rocks it (translation and spin, ω_t = √(3 k_t,eff / m)) at a fifth of the Coulomb
 * cap, through one slow dilation cycle at ΔT = 0.05 (1.44 time units: the floor never lets
 * go; dt = t_c/400, about 800 steps a rocking period): nothing slides, so the friction
 * dissipation of each half cycle must vanish to the integrator's error, which is far
 * below what the stiffening spring takes under "reff" (ΔT/2 of its energy). */
static void test_stuck_spring(const char *kt) {
  const double r = 0.5, m = pu_mass(r), g = 9.81, kn = 1e5, S = 80000;
  const double y = r - m * g / (2.0 * kn * r / 0.5);
  char text[2048];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"dilation\"];\n"
           "gravity = 9.81;\n grains = { count = 1; };\n container = { width = 4; };\n"
           "contact = { kt_scaling = \"%s\"; };\n integration = { dt = 1.8e-5; };\n"
           "cycling = { amplitude = 0.05; steps_per_cycle = %d; cycles = 1; };\n",
           kt, (int)S);
  struct dl_scene sc;
  pu_scene(text, 1, &sc);
  const double kte = 2.0 * sc.kt * (strcmp(kt, "reff") ? 0.5 : r / 0.5); /* 2 k_t r_eff / R, a wall: r_eff = r */
  const double cap = sc.wall_friction * m * g / kte, v0 = 0.2 * cap * sqrt(3.0 * kte / m);
  pu_grain(&sc, 0, 2.0, y, r, v0, 0.0, 0.0);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_energy_start(s, 1);
  struct dl_sim_energy a, b;
  dl_sim_energy(s, &a);
  double zmax = 0.0;
  for (int half = 0; half < 2; half++) {
    struct dl_error err = {0};
    for (int k = 0; k < (int)S / 2; k += 10) {
      DL_CHECK_MSG(dl_sim_energy_advance(s, 10, &err) == DL_OK, "%s", err.msg);
      if (fabs(s->state.zw[0]) > zmax) zmax = fabs(s->state.zw[0]);
    }
    dl_sim_energy(s, &b);
    const double wdt = b.w_drive_t_walls - a.w_drive_t_walls, wt = b.w_t_walls - a.w_t_walls;
    const double dut = b.u_t_walls - a.u_t_walls, dfric = wdt - wt - dut;
    const double res = (b.ke - a.ke) + (b.u_n - a.u_n) + (b.u_g - a.u_g) -
                       ((b.w_drive - a.w_drive) - wdt - (b.d_damp - a.d_damp) + wt + (b.w_drag - a.w_drag));
    printf("one grain, %s, half cycle %d: W_drive,t %.6e W_t %.6e dU_t %.6e D_fric %.3e (without W_drive,t "
           "%.3e); spring energy %.3e; residual %.3e of W_drive %.3e\n",
           kt, half, wdt, wt, dut, dfric, -wt - dut, 0.5 * kte * zmax * zmax, res, b.w_drive - a.w_drive);
    if (!strcmp(kt, "reff")) { /* the spring stiffens in the first half, softens in the second */
      DL_CHECK_MSG(half == 0 ? wdt > 0.0 : wdt < 0.0, "reff half %d: W_drive,t = %.3e", half, wdt);
      DL_CHECK_MSG(fabs(dfric) < 1e-2 * fabs(wdt), "reff half %d: D_fric %.3e against W_drive,t %.3e", half,
                   dfric, wdt);
    } else {
      DL_CHECK(wdt == 0.0);
    }
    /* against the rocking's energy ½ k_t,eff ζ_max² */
    const double et = 0.5 * kte * zmax * zmax;
    DL_CHECK_MSG(fabs(dfric) < 1e-4 * et, "%s half %d: D_fric %.3e against the spring's energy %.3e", kt, half,
                 dfric, et);
    a = b;
  }
  /* nothing slid: the spring stayed well below the cap, which did not move much */
  DL_CHECK_MSG(zmax > 0.1 * cap && zmax < 0.5 * cap, "%s: largest spring %.3e, cap %.3e", kt, zmax, cap);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* The budget changes no state bit: dl_sim_energy_advance with the budget on and
 * dl_sim_advance reach one state, at 1 and 2 threads. */
static void test_same_bits(const char *slip, const char *kt, int threads) {
  struct dl_scene sc;
  branch_scene(slip, kt, 0, 1, &sc);
  struct dl_sim *a = pu_create(&sc), *b = pu_create(&sc);
  dl_sim_set_threads(a, threads);
  dl_sim_set_threads(b, threads);
  dl_sim_energy_start(a, 1);
  struct dl_error err = {0};
  const int64_t n = 3 * S0 / 2; /* 1.5 cycles */
  DL_CHECK_MSG(dl_sim_energy_advance(a, n, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(pu_advance(b, n) == 0);
  struct dl_sim_energy e;
  dl_sim_energy(a, &e);
  DL_CHECK(e.on == 1 && e.w_drive != 0.0 && e.d_damp > 0.0 && dl_sim_step(a) == dl_sim_step(b));
  DL_CHECK_MSG(dl_sim_state_digest(a, 0) == dl_sim_state_digest(b, 0) &&
                   dl_sim_state_hash(a) == dl_sim_state_hash(b),
               "%s %s, %d threads: the budget changed the state", slip, kt, threads);
  dl_sim_free(a);
  dl_sim_free(b);
  dl_scene_free(&sc);
}

/* The sums go through a checkpoint written mid-cycle: the loaded run goes on to the
 * straight run's sums and state, bit for bit. */
static void test_checkpoint(const char *slip, const char *kt) {
  struct dl_scene sc;
  branch_scene(slip, kt, 0, 1, &sc);
  struct dl_sim *a = pu_create(&sc), *b = pu_create(&sc), *c = NULL;
  dl_sim_energy_start(a, 1);
  dl_sim_energy_start(b, 1);
  struct dl_error err = {0};
  DL_CHECK(dl_sim_energy_advance(a, 3 * S0 / 2, &err) == DL_OK);
  DL_CHECK(dl_sim_energy_advance(b, S0 / 2 + 37, &err) == DL_OK);
  DL_CHECK_MSG(dl_checkpoint_write(b, "budget_test/mid.h5", 0, &err) == DL_OK, "%s", err.msg);
  DL_CHECK_MSG(dl_checkpoint_load("budget_test/mid.h5", &sc, &c, NULL, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(dl_sim_energy_advance(c, 3 * S0 / 2 - (S0 / 2 + 37), &err) == DL_OK);
  struct dl_sim_energy ea, ec;
  dl_sim_energy(a, &ea);
  dl_sim_energy(c, &ec);
  DL_CHECK_MSG(memcmp(&ea, &ec, sizeof ea) == 0, "%s %s: resumed sums differ (W_drive %.17g vs %.17g)",
               slip, kt, ea.w_drive, ec.w_drive);
  if (!strcmp(kt, "reff")) DL_CHECK(ec.w_drive_t_pairs != 0.0 && ec.w_drive_t_walls != 0.0);
  DL_CHECK(ea.step0 == ec.step0 && ec.on == 1);
  DL_CHECK(dl_sim_state_digest(a, 0) == dl_sim_state_digest(c, 0));
  dl_sim_free(a);
  dl_sim_free(b);
  dl_sim_free(c);
  dl_scene_free(&sc);
}

/* The run loop: a run stopped mid-cycle and resumed writes the straight run's energy
 * series bit for bit; a run without the budget writes none. The last two channels are
 * there under contact.kt_scaling = "reff" only. */
static const char *const CHANNELS[] = {
    "energy_drive", "energy_damping", "energy_tangential_pairs", "energy_tangential_walls",
    "energy_drag", "energy_gravity", "energy_normal_springs", "energy_tangential_springs_pairs",
    "energy_tangential_springs_walls", "energy_drive_tangential_pairs", "energy_drive_tangential_walls"};
#define NCH (int)(sizeof CHANNELS / sizeof CHANNELS[0])
#define NCH_CONSTANT (NCH - 2)

static void run_scene(int budget, const char *kt, struct dl_scene *sc) {
  char text[8192];
  snprintf(text, sizeof text,
           EFFECTS "grains = { count = 120; seed = 42; from = \"%s\"; };\n"
                   "contact = { kt_scaling = \"%s\"; };\n"
                   "cycling = { amplitude = " AMP "; steps_per_cycle = 400; cycles = 3; };\n"
                   "output = { energy_budget = %s; snapshot_subframes = 1; checkpoint_every = 0;\n"
                   "  checkpoint_minutes = 0; report_seconds = 1000; };\n",
           g_start, kt, budget ? "true" : "false");
  parse(text, sc);
}

static struct dl_run *open_run(const struct dl_scene *sc, const char *dir) {
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;
  struct dl_run *R = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_run_open(sc, dir, &o, &R, &err) == DL_OK, "%s: %s", dir, err.msg);
  return R;
}

/* The energy channels of a series (nch of CHANNELS); a "constant" series has no
 * tangential drive, and says why. */
static void read_energy(const char *path, int nch, long *nf, double *out /* [NCH][64] */) {
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  *nf = dl_series_nframes(s);
  DL_CHECK(*nf > 0 && *nf <= 64);
  for (int c = 0; c < nch && *nf <= 64; c++)
    DL_CHECK_MSG(dl_series_read_scalar(s, CHANNELS[c], out + 64 * c, &err) == DL_OK, "%s", err.msg);
  if (nch < NCH && *nf <= 64) {
    DL_CHECK(dl_series_read_scalar(s, CHANNELS[nch], out + 64 * nch, &err) == DL_ERR_NOTFOUND);
    DL_CHECK_STR_CONTAINS(err.msg, "contact.kt_scaling");
  }
  dl_series_free(s);
}

/* A / B: straight and stopped-and-resumed runs of k_t scaling kt (folders DIR_A, DIR_B);
 * C: no budget. */
static void test_run_series(const char *kt, const char *dir_a, const char *dir_b) {
  struct dl_scene sc, off;
  run_scene(1, kt, &sc);
  run_scene(0, kt, &off);
  const int nch = strcmp(kt, "reff") ? NCH_CONSTANT : NCH;
  struct dl_error err = {0};
  struct dl_run *A = open_run(&sc, dir_a);
  DL_CHECK(A && dl_run_advance(A, 0, &err) == DL_OK);
  DL_CHECK(dl_run_close(A, &err) == DL_OK);
  struct dl_run *B = open_run(&sc, dir_b);
  DL_CHECK(B && dl_run_advance(B, 400 + 123, &err) == DL_OK); /* into cycle 1 */
  dl_run_request_stop(B, 0);
  DL_CHECK(dl_run_advance(B, 0, &err) == DL_INTERRUPTED);
  DL_CHECK(dl_run_close(B, &err) == DL_OK);
  B = open_run(&sc, dir_b);
  DL_CHECK(B && dl_run_advance(B, 0, &err) == DL_OK);
  DL_CHECK(dl_run_close(B, &err) == DL_OK);
  static double ea[NCH * 64], eb[NCH * 64];
  long fa = 0, fb = 0;
  char pa[512], pb[512];
  snprintf(pa, sizeof pa, "%s/series.h5", dir_a);
  snprintf(pb, sizeof pb, "%s/series.h5", dir_b);
  read_energy(pa, nch, &fa, ea);
  read_energy(pb, nch, &fb, eb);
  DL_CHECK_MSG(fa == 7 && fb == fa, "frames %ld and %ld (want 7)", fa, fb);
  for (int c = 0; c < nch; c++)
    DL_CHECK_MSG(memcmp(ea + 64 * c, eb + 64 * c, (size_t)fa * sizeof(double)) == 0,
                 "%s %s: the resumed run's series differs", kt, CHANNELS[c]);
  DL_CHECK(ea[0] == 0.0 && ea[fa - 1] != 0.0); /* W_drive: 0 at the first frame */
  if (nch == NCH) /* the tangential springs' drive: 0 at the first frame, then not */
    DL_CHECK(ea[64 * (NCH - 2)] == 0.0 && ea[64 * (NCH - 2) + fa - 1] != 0.0 && ea[64 * (NCH - 1) + fa - 1] != 0.0);
  /* without the budget: no energy in the series, the same state as with it */
  char dir_c[512];
  snprintf(dir_c, sizeof dir_c, "%s-off", dir_a);
  struct dl_run *C = open_run(&off, dir_c);
  DL_CHECK(C && dl_run_advance(C, 0, &err) == DL_OK);
  const uint64_t dc = dl_sim_state_digest(dl_run_sim(C), 0);
  DL_CHECK(dl_run_close(C, &err) == DL_OK);
  struct dl_sim *a = NULL;
  char ck[4096];
  char restart[600];
  snprintf(restart, sizeof restart, "%s/restart", dir_a);
  DL_CHECK(dl_checkpoint_latest_for(restart, &sc, ck, sizeof ck, NULL, 0, &err) == DL_OK);
  DL_CHECK_MSG(dl_checkpoint_load(ck, &sc, &a, NULL, &err) == DL_OK, "%s", err.msg);
  DL_CHECK_MSG(a && dl_sim_state_digest(a, 0) == dc, "the budget changed the run's state");
  dl_sim_free(a);
  struct dl_series *s = NULL;
  char pc[600];
  snprintf(pc, sizeof pc, "%s/series.h5", dir_c);
  DL_CHECK(dl_series_open(pc, &s, &err) == DL_OK);
  double buf[64];
  DL_CHECK(s && dl_series_read_scalar(s, "energy_drive", buf, &err) == DL_ERR_NOTFOUND &&
           strstr(err.msg, "output.energy_budget"));
  dl_series_free(s);
  dl_scene_free(&sc);
  dl_scene_free(&off);
}

/* Checkpoints of schemas 1 and 2 load with the budget off and its sums zero. */
static void test_old_fixtures(void) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  for (int v = 1; v <= 2; v++) {
    char h5[4096];
    snprintf(h5, sizeof h5, "%s/restart/fixtures/v%d-cycle.h5", src ? src : "../..", v);
    struct dl_sim *s = NULL;
    struct dl_error err = {0};
    DL_CHECK_MSG(dl_checkpoint_load(h5, NULL, &s, NULL, &err) == DL_OK, "%s", err.msg);
    if (!s) continue;
    struct dl_sim_energy e;
    dl_sim_energy(s, &e);
    DL_CHECK_MSG(e.on == 0 && e.step0 == 0 && e.w_drive == 0.0 && e.d_damp == 0.0 &&
                     e.w_t_pairs == 0.0 && e.w_t_walls == 0.0 && e.w_drag == 0.0,
                 "v%d fixture: the budget is not off and zero", v);
    DL_CHECK(e.ke > 0.0 && e.u_n > 0.0);
    dl_sim_free(s);
  }
}

/* dilato-energy on the runs of test_run_series (folder DIR): a row per cycle whose residual
 * is small, a summary line; a series without the budget is refused naming
 * output.energy_budget. */
static void test_tool(const char *tool, const char *dir) {
  char cmd[8192], tsv[600];
  snprintf(cmd, sizeof cmd, "'%s' %s/series.h5 --out %s-tool > budget_test/tool.txt "
           "2> budget_test/tool.err", tool, dir, dir);
  DL_CHECK_MSG(system(cmd) == 0, "%s failed", cmd);
  snprintf(tsv, sizeof tsv, "%s-tool/energy_series.tsv", dir);
  FILE *f = fopen(tsv, "r");
  DL_CHECK(f != NULL);
  if (!f) return;
  char line[4096];
  int rows = 0;
  DL_CHECK(fgets(line, sizeof line, f) && !strncmp(line, "cycle\tncycles\tW_drive\tW_g\tD_damp\t", 33));
  while (fgets(line, sizeof line, f)) {
    double v[15];
    int n = 0;
    for (char *p = line, *e; n < 15; p = e, n++) {
      v[n] = strtod(p, &e);
      if (e == p) break;
    }
    DL_CHECK_MSG(n == 15 && v[0] == rows && v[1] == 1.0, "row %d: %d columns", rows, n);
    DL_CHECK_MSG(n == 15 && fabs(v[14]) < 1e-3 && v[2] > 0.0 && v[4] > 0.0, "%s row %d: residual/W_drive %g",
                 dir, rows, v[14]);
    printf("dilato-energy %s, cycle %d: W_drive %g D_damp %g D_fric pairs %g walls %g residual/W_drive %g\n",
           dir, rows, v[2], v[4], v[11], v[12], v[14]);
    rows++;
  }
  fclose(f);
  DL_CHECK_MSG(rows == 3, "%d rows (want 3)", rows);
  f = fopen("budget_test/tool.txt", "r");
  int summary = 0;
  while (f && fgets(line, sizeof line, f)) summary += !strncmp(line, "summary cycles 0-3\t3\t", 21);
  if (f) fclose(f);
  DL_CHECK(summary == 1);
  snprintf(cmd, sizeof cmd, "'%s' %s-off/series.h5 --out %s-tool 2> budget_test/tool.err "
           "> /dev/null; test $? = 1 && grep -q 'output.energy_budget = true' budget_test/tool.err", tool, dir, dir);
  DL_CHECK_MSG(system(cmd) == 0, "a series without the budget: not refused as documented");
}

int main(int argc, char **argv) {
  DL_CHECK(system("rm -rf budget_test") == 0); /* a scratch folder of its own */
  make_start();
  static const char *const rules[] = {"cut", "never"}, *const kts[] = {"constant", "reff"};
  for (int k = 0; k < 2; k++)
    for (int r = 0; r < 2; r++) {
      test_closes(rules[r], kts[k]);
      test_same_bits(rules[r], kts[k], 1);
      test_same_bits(rules[r], kts[k], 2);
      test_checkpoint(rules[r], kts[k]);
    }
  test_stuck_spring("constant");
  test_stuck_spring("reff");
  test_run_series("constant", "budget_test/A", "budget_test/B");
  test_run_series("reff", "budget_test/D", "budget_test/E");
  test_old_fixtures();
  if (argc > 1) {
    test_tool(argv[1], "budget_test/A");
    test_tool(argv[1], "budget_test/D");
  }
  DL_TEST_MAIN_END();
}
