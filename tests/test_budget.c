/* test_budget.c — the energy budget (output.energy_budget; docs/analysis.md, "The energy
 * budget"; observe.c), on a column of 120 grains rained in, relaxed and then branched
 * (grains.from) into 2 cycles at ΔT = 5e-3, where contacts slide, with either slip rule:
 *   * the budget closes: per cycle, residual = ΔKE + ΔU_n + ΔU_g − (W_drive − D_damp +
 *     W_t,pairs + W_t,walls + W_drag) is small against W_drive and D_damp, and shrinks
 *     with dt at the order stated in docs/physics-tests.md (measured at dt0, dt0/2, dt0/4,
 *     the cycle kept in time: S, 2S, 4S steps);
 *   * under "cut" the friction dissipation D_fric = −W_t − ΔU_t of every cycle is not
 *     negative (pairs and walls apart); under "never" it is printed (it may be);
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

/* The branch of the start state with rule `slip`, dt0/2^h, cycles of S0·2^h steps. */
static void branch_scene(const char *slip, int h, int budget, struct dl_scene *sc) {
  char text[8192];
  snprintf(text, sizeof text,
           EFFECTS "grains = { count = 120; seed = 42; from = \"%s\"; };\n"
                   "contact = { slip = \"%s\"; };\n"
                   "integration = { dt = %.17g; };\n"
                   "cycling = { amplitude = " AMP "; steps_per_cycle = %d; cycles = %d; };\n"
                   "output = { energy_budget = %s; };\n",
           g_start, slip, g_dt0 / (double)(1 << h), S0 << h, NCYC + 2, budget ? "true" : "false");
  parse(text, sc);
}

struct cycle_budget {
  double w_drive, d_damp, w_tp, w_tw, w_drag, dke, dun, dug, dutp, dutw, res;
};

/* Budget of cycles 0..NCYC-1 of a branch at dt0/2^h. */
static void measure(const char *slip, int h, struct cycle_budget *cb) {
  struct dl_scene sc;
  branch_scene(slip, h, 1, &sc);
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
    q->dke = b.ke - a.ke;
    q->dun = b.u_n - a.u_n;
    q->dug = b.u_g - a.u_g;
    q->dutp = b.u_t_pairs - a.u_t_pairs;
    q->dutw = b.u_t_walls - a.u_t_walls;
    q->res = q->dke + q->dun + q->dug - (q->w_drive - q->d_damp + q->w_tp + q->w_tw + q->w_drag);
    a = b;
  }
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void test_closes(const char *slip) {
  struct cycle_budget cb[3][NCYC];
  double R[3] = {0, 0, 0};
  for (int h = 0; h < 3; h++) {
    measure(slip, h, cb[h]);
    for (int c = 0; c < NCYC; c++) {
      const struct cycle_budget *q = &cb[h][c];
      const double dfp = -q->w_tp - q->dutp, dfw = -q->w_tw - q->dutw;
      printf("%s dt0/%d cycle %d: W_drive %.6e D_damp %.6e W_t pairs %.6e walls %.6e dKE %.3e "
             "dU_n %.3e dU_g %.6e D_fric pairs %.6e walls %.6e residual %.3e (%.2e W_drive, "
             "%.2e D_damp)\n",
             slip, 1 << h, c, q->w_drive, q->d_damp, q->w_tp, q->w_tw, q->dke, q->dun, q->dug, dfp,
             dfw, q->res, q->res / q->w_drive, q->res / q->d_damp);
      /* contacts slide: friction dissipates as much as the damping, or more */
      DL_CHECK_MSG(dfp > 0.1 * q->d_damp && dfw > 0.01 * q->d_damp,
                   "%s dt0/%d cycle %d: too little sliding for the test", slip, 1 << h, c);
      DL_CHECK(q->w_drag == 0.0); /* no drag while cycling */
      /* closes: the residual is small against the drive and the damping */
      const double tol = 1e-3 / (double)(1 << (2 * h));
      DL_CHECK_MSG(fabs(q->res) < tol * q->w_drive && fabs(q->res) < tol * q->d_damp,
                   "%s dt0/%d cycle %d: residual %.3e against W_drive %.3e, D_damp %.3e (bound %.1e)",
                   slip, 1 << h, c, q->res, q->w_drive, q->d_damp, tol);
      /* "cut": the friction dissipation of a cycle is not negative (pairs and walls apart) */
      if (!strcmp(slip, "cut"))
        DL_CHECK_MSG(dfp > -1e-9 * fabs(q->w_tp) && dfw > -1e-9 * fabs(q->w_tw),
                     "cut dt0/%d cycle %d: D_fric pairs %.3e, walls %.3e < 0", 1 << h, c, dfp, dfw);
      R[h] += fabs(q->res);
    }
  }
  const double o1 = log2(R[0] / R[1]), o2 = log2(R[1] / R[2]), o = 0.5 * log2(R[0] / R[2]);
  printf("%s: sum over %d cycles of |residual| at dt0, dt0/2, dt0/4: %.3e %.3e %.3e; order %.2f, "
         "%.2f (over both halvings %.2f)\n", slip, NCYC, R[0], R[1], R[2], o1, o2, o);
  /* second order (docs/physics-tests.md); the column is chaotic, so the runs at the three
   * dt part ways and one halving scatters: each halving >= 1.3, both together in [1.6, 2.6] */
  DL_CHECK_MSG(o1 >= 1.3 && o2 >= 1.3 && o >= 1.6 && o <= 2.6, "%s: residual order %.2f, %.2f (%.2f)",
               slip, o1, o2, o);
}

/* The budget changes no state bit: dl_sim_energy_advance with the budget on and
 * dl_sim_advance reach one state, at 1 and 2 threads. */
static void test_same_bits(const char *slip, int threads) {
  struct dl_scene sc;
  branch_scene(slip, 0, 1, &sc);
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
               "%s, %d threads: the budget changed the state", slip, threads);
  dl_sim_free(a);
  dl_sim_free(b);
  dl_scene_free(&sc);
}

/* The sums go through a checkpoint written mid-cycle: the loaded run goes on to the
 * straight run's sums and state, bit for bit. */
static void test_checkpoint(const char *slip) {
  struct dl_scene sc;
  branch_scene(slip, 0, 1, &sc);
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
  DL_CHECK_MSG(memcmp(&ea, &ec, sizeof ea) == 0, "%s: resumed sums differ (W_drive %.17g vs %.17g)",
               slip, ea.w_drive, ec.w_drive);
  DL_CHECK(ea.step0 == ec.step0 && ec.on == 1);
  DL_CHECK(dl_sim_state_digest(a, 0) == dl_sim_state_digest(c, 0));
  dl_sim_free(a);
  dl_sim_free(b);
  dl_sim_free(c);
  dl_scene_free(&sc);
}

/* The run loop: a run stopped mid-cycle and resumed writes the straight run's energy
 * series bit for bit; a run without the budget writes none. */
static const char *const CHANNELS[] = {
    "energy_drive", "energy_damping", "energy_tangential_pairs", "energy_tangential_walls",
    "energy_drag", "energy_gravity", "energy_normal_springs", "energy_tangential_springs_pairs",
    "energy_tangential_springs_walls"};
#define NCH (int)(sizeof CHANNELS / sizeof CHANNELS[0])

static void run_scene(int budget, struct dl_scene *sc) {
  char text[8192];
  snprintf(text, sizeof text,
           EFFECTS "grains = { count = 120; seed = 42; from = \"%s\"; };\n"
                   "cycling = { amplitude = " AMP "; steps_per_cycle = 400; cycles = 3; };\n"
                   "output = { energy_budget = %s; snapshot_subframes = 1; checkpoint_every = 0;\n"
                   "  checkpoint_minutes = 0; report_seconds = 1000; };\n",
           g_start, budget ? "true" : "false");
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

static void read_energy(const char *path, long *nf, double *out /* [NCH][64] */) {
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  *nf = dl_series_nframes(s);
  DL_CHECK(*nf > 0 && *nf <= 64);
  for (int c = 0; c < NCH && *nf <= 64; c++)
    DL_CHECK_MSG(dl_series_read_scalar(s, CHANNELS[c], out + 64 * c, &err) == DL_OK, "%s", err.msg);
  dl_series_free(s);
}

static void test_run_series(void) {
  struct dl_scene sc, off;
  run_scene(1, &sc);
  run_scene(0, &off);
  struct dl_error err = {0};
  struct dl_run *A = open_run(&sc, "budget_test/A");
  DL_CHECK(A && dl_run_advance(A, 0, &err) == DL_OK);
  DL_CHECK(dl_run_close(A, &err) == DL_OK);
  struct dl_run *B = open_run(&sc, "budget_test/B");
  DL_CHECK(B && dl_run_advance(B, 400 + 123, &err) == DL_OK); /* into cycle 1 */
  dl_run_request_stop(B, 0);
  DL_CHECK(dl_run_advance(B, 0, &err) == DL_INTERRUPTED);
  DL_CHECK(dl_run_close(B, &err) == DL_OK);
  B = open_run(&sc, "budget_test/B");
  DL_CHECK(B && dl_run_advance(B, 0, &err) == DL_OK);
  DL_CHECK(dl_run_close(B, &err) == DL_OK);
  static double ea[NCH * 64], eb[NCH * 64];
  long fa = 0, fb = 0;
  read_energy("budget_test/A/series.h5", &fa, ea);
  read_energy("budget_test/B/series.h5", &fb, eb);
  DL_CHECK_MSG(fa == 7 && fb == fa, "frames %ld and %ld (want 7)", fa, fb);
  for (int c = 0; c < NCH; c++)
    DL_CHECK_MSG(memcmp(ea + 64 * c, eb + 64 * c, (size_t)fa * sizeof(double)) == 0,
                 "%s: the resumed run's series differs", CHANNELS[c]);
  DL_CHECK(ea[0] == 0.0 && ea[fa - 1] != 0.0); /* W_drive: 0 at the first frame */
  /* without the budget: no energy in the series, the same state as with it */
  struct dl_run *C = open_run(&off, "budget_test/C");
  DL_CHECK(C && dl_run_advance(C, 0, &err) == DL_OK);
  const uint64_t dc = dl_sim_state_digest(dl_run_sim(C), 0);
  DL_CHECK(dl_run_close(C, &err) == DL_OK);
  struct dl_sim *a = NULL;
  char ck[4096];
  DL_CHECK(dl_checkpoint_latest_for("budget_test/A/restart", &sc, ck, sizeof ck, NULL, 0, &err) == DL_OK);
  DL_CHECK_MSG(dl_checkpoint_load(ck, &sc, &a, NULL, &err) == DL_OK, "%s", err.msg);
  DL_CHECK_MSG(a && dl_sim_state_digest(a, 0) == dc, "the budget changed the run's state");
  dl_sim_free(a);
  struct dl_series *s = NULL;
  DL_CHECK(dl_series_open("budget_test/C/series.h5", &s, &err) == DL_OK);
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

/* dilato-energy on the runs of test_run_series: a row per cycle whose residual is small,
 * a summary line; a series without the budget is refused naming output.energy_budget. */
static void test_tool(const char *tool) {
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "'%s' budget_test/A/series.h5 --out budget_test/tool > budget_test/tool.txt "
           "2> budget_test/tool.err", tool);
  DL_CHECK_MSG(system(cmd) == 0, "%s failed", cmd);
  FILE *f = fopen("budget_test/tool/energy_series.tsv", "r");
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
    DL_CHECK_MSG(n == 15 && fabs(v[14]) < 1e-3 && v[2] > 0.0 && v[4] > 0.0, "row %d: residual/W_drive %g",
                 rows, v[14]);
    rows++;
  }
  fclose(f);
  DL_CHECK_MSG(rows == 3, "%d rows (want 3)", rows);
  f = fopen("budget_test/tool.txt", "r");
  int summary = 0;
  while (f && fgets(line, sizeof line, f)) summary += !strncmp(line, "summary cycles 0-3\t3\t", 21);
  if (f) fclose(f);
  DL_CHECK(summary == 1);
  snprintf(cmd, sizeof cmd, "'%s' budget_test/C/series.h5 --out budget_test/tool 2> budget_test/tool.err "
           "> /dev/null; test $? = 1 && grep -q 'output.energy_budget = true' budget_test/tool.err", tool);
  DL_CHECK_MSG(system(cmd) == 0, "a series without the budget: not refused as documented");
}

int main(int argc, char **argv) {
  DL_CHECK(system("rm -rf budget_test") == 0); /* a scratch folder of its own */
  make_start();
  test_closes("cut");
  test_closes("never");
  test_same_bits("cut", 1);
  test_same_bits("cut", 2);
  test_same_bits("never", 1);
  test_same_bits("never", 2);
  test_checkpoint("cut");
  test_checkpoint("never");
  test_run_series();
  test_old_fixtures();
  if (argc > 1) test_tool(argv[1]);
  DL_TEST_MAIN_END();
}
