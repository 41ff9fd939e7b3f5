/* accuracy.c — what accuracy costs in time: "how small must dt be, and how many steps
 * per cycle do I need?"
 *
 * (a) Time step, dt = t_c/10, /20, /50, /100, /200 (t_c = π/ω of two mean disks):
 *     * restitution e and contact duration of a head-on collision of two mean disks
 *       (normal_damping only, no gravity) against the analytic reference of the unclamped
 *       law, e = exp(−πγ/ω), t_c = π/ω (docs/model.md §2, §4), averaged over NPHASE contact start
 *       phases — the method of tests/test_collision.c: the velocity-Verlet e of one
 *       collision depends on where contact start and end fall inside a step, so the
 *       initial gap is shifted by fractions of u·dt; the single-phase spread is printed;
 *     * energy drift in the elastic limit (gravity only, no damping, no friction):
 *       max_t |E(t) − E(0)|/E(0) over a fixed span T = 1 for a gas of 36 polydisperse disks
 *       thrown around a box 6 d wide and a heap of 30 disks dropped onto each other, the
 *       mean over seeds (the method of tests/test_energy.c);
 *     * stability: every run above and a dense frictional packing (the seed-1 column of
 *       (b), all paper effects) advanced over T_PACK must end without DL_ERR_UNSTABLE and
 *       with every grain inside the container;
 *     * cost: wall seconds per unit of simulated time of that packing (median of 3).
 * (b) Steps per cycle S (default 5000, 10000, 25000, 75000) at the default dt = t_c/50, on
 *     a small column (N grains, width W, all paper effects, ΔT = 2.5e-3) deposited once per
 *     seed (grains.seed = 1, 2, 3: three different packings, cached as CSV), relaxed, then
 *     C cycles: Δφ = φ(after C cycles) − φ(start) of the bulk band, and the mean per-cycle
 *     displacement ⟨|x(c) − x(c−1)|⟩ over grains and cycles 2..C (cycle 1 holds the start
 *     transient of a packing reloaded without its tangential histories), each as mean ± sd
 *     over seeds, and the paired difference from the finest S (same start packing per
 *     seed). A packing is chaotic: these are statistics, not trajectories.
 * (c) Cost per cycle of each S (wall seconds per cycle of the N-grain column, and the
 *     throughput it ran at), then a recommendation: the cheapest setting within the stated
 *     tolerances of the finest one.
 *
 * Writes PREFIX-dt.tsv and PREFIX-spc.tsv for bench/accuracy.gp (bench/run_accuracy.sh).
 * --quick (≤ 1 min, ctest, LABELS bench): dt = t_c/10 … t_c/100, fewer phases and seeds,
 * a 200-grain column, S = 5000, 10000, 2 cycles; exits 1 unless the phase-averaged e error
 * shrinks as dt shrinks, is within 1 % at t_c/50, the energy drift at t_c/100 is below a
 * quarter of that at t_c/20 (second order would give 1/25), every run stays stable and the
 * column's observables are finite.
 *
 * usage: accuracy [--quick] [--cache DIR] [--data PREFIX] [--threads T] [--cycles C]
 *                 [--grains N] [--width W] [--seeds K] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
int gethostname(char *name, size_t len);

#include <gsl/gsl_rng.h>

#include "dilato/dilato.h"
#include "bench_util.h"

#define MAXS 8
#define MAXSEED 8




static void mean_sd(const double *v, int n, double *m, double *sd) {
  double s = 0, q = 0;
  for (int k = 0; k < n; k++) s += v[k];
  *m = s / n;
  for (int k = 0; k < n; k++) q += (v[k] - *m) * (v[k] - *m);
  *sd = n > 1 ? sqrt(q / (n - 1)) : 0.0;
}

static int g_fail = 0; /* a check of --quick failed */
static int g_threads = 1;

static void check(int ok, const char *what) {
  printf("check: %-72s %s\n", what, ok ? "ok" : "FAILED");
  if (!ok) g_fail = 1;
}

/* Parse a scene from text and give it n explicit grains (zeroed, ids 0..n-1) with
 * deposition and relaxation off. Exits on a refused scene (a bug of this file). */
static void scene_with_grains(const char *text, long n, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_parse(text, "accuracy.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "accuracy: scene refused: %s\n%s\n", err.msg, text);
    exit(2);
  }
  struct dl_grains_init *g = &sc->init;
  g->n = n;
  g->id = calloc((size_t)n, sizeof *g->id);
  g->x = calloc((size_t)n, sizeof(double));
  g->y = calloc((size_t)n, sizeof(double));
  g->r = calloc((size_t)n, sizeof(double));
  g->vx = calloc((size_t)n, sizeof(double));
  g->vy = calloc((size_t)n, sizeof(double));
  g->omega = calloc((size_t)n, sizeof(double));
  for (long k = 0; k < n; k++) g->id[k] = k;
  sc->n_grains = n;
  sc->deposit = 0;
  sc->relax_steps = 0;
}

static struct dl_sim *create(const struct dl_scene *sc) {
  struct dl_error err = {0};
  struct dl_sim *s = NULL;
  if (dl_sim_create(sc, &s, &err) != DL_OK) {
    fprintf(stderr, "accuracy: dl_sim_create: %s\n", err.msg);
    exit(2);
  }
  dl_sim_set_threads(s, g_threads);
  return s;
}

/* Every grain inside the container (2 % of a diameter of wall overlap allowed). */
static int inside(const struct dl_sim *s) {
  long n = dl_sim_ngrains(s);
  double L = dl_sim_scene(s)->width;
  double *xy = malloc((size_t)(2 * n + 1) * sizeof *xy), *r = malloc((size_t)(n + 1) * sizeof *r);
  dl_sim_get_positions(s, xy);
  dl_sim_get_radii(s, r);
  int ok = 1;
  for (long k = 0; k < n && ok; k++)
    ok = isfinite(xy[2 * k]) && xy[2 * k] - r[k] >= -0.02 && xy[2 * k] + r[k] <= L + 0.02 &&
         xy[2 * k + 1] - r[k] >= -0.02;
  free(xy);
  free(r);
  return ok;
}

/* ------------------------------------------------------------- (a) collisions --- */
static const double KN = 1e5, ETA = 100;

/* One head-on collision of two mean disks approaching at u = 1 with initial surface gap
 * (3 + phase) u dt; e and contact duration from the exactly linear free flight before and
 * after. Returns 0, or -1 when the run went unstable / never separated. */
static int collision(double dt, double phase, double *e, double *tc) {
  char text[1024];
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\"];\n gravity = 0;\n"
           "grains = { count = 2; };\n container = { width = 10.0; };\n"
           "contact = { kn = %.17g; eta = %.17g; };\n integration = { dt = %.17g; };\n",
           KN, ETA, dt);
  struct dl_scene sc;
  scene_with_grains(text, 2, &sc);
  const double r = 0.5, u = 1.0, gap = (3.0 + phase) * u * dt;
  struct dl_grains_init *g = &sc.init;
  g->x[0] = 5.0 - r - 0.5 * gap;
  g->x[1] = 5.0 + r + 0.5 * gap;
  g->y[0] = g->y[1] = 5.0;
  g->r[0] = g->r[1] = r;
  g->vx[0] = 0.5 * u;
  g->vx[1] = -0.5 * u;
  struct dl_sim *s = create(&sc);
  double xy[4], v[4];
  int touched = 0, rc = -1;
  struct dl_error err = {0};
  for (long n = 0; n < 100000; n++) {
    if (dl_sim_advance(s, 1, &err) != DL_OK) break;
    dl_sim_get_positions(s, xy);
    double gp = xy[2] - xy[0] - 2 * r;
    if (gp < 0.0) touched = 1;
    if (touched && gp > 0.0) {
      dl_sim_get_velocities(s, v);
      double uout = v[2] - v[0];
      *e = uout / u;
      *tc = dl_sim_time(s) - gp / uout - gap / u;
      rc = 0;
      break;
    }
  }
  dl_sim_free(s);
  dl_scene_free(&sc);
  return rc;
}

/* ----------------------------------------------------------- (a) energy drift --- */
/* Max relative energy error over T of the gas (column = 0) or the heap (column = 1). */
static double energy_drift(int column, int seed, double dt, double T, int *stable) {
  const long n = column ? 30 : 36;
  char text[512];
  snprintf(text, sizeof text,
           "effects = [\"gravity\"];\n gravity = 9.81;\n grains = { count = %ld; };\n"
           "container = { width = 6; };\n integration = { dt = %.17g; };\n",
           n, dt);
  struct dl_scene sc;
  scene_with_grains(text, n, &sc);
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, (unsigned long)(100 * column + seed + 1));
  struct dl_grains_init *g = &sc.init;
  for (long k = 0; k < n; k++) {
    long row = k / 5, col = k % 5;
    double r = 0.5 * (1.0 + 0.2 * (2 * gsl_rng_uniform(rng) - 1));
    g->r[k] = r;
    g->x[k] = 0.6 + col * 1.2 + (0.6 - r) * (2 * gsl_rng_uniform(rng) - 1); /* no overlap */
    g->y[k] = 0.7 + row * 1.3 + (column ? 0.0 : 0.5);
    g->vx[k] = column ? 0.0 : 2.0 * (2 * gsl_rng_uniform(rng) - 1);
    g->vy[k] = column ? 0.0 : 2.0 * (2 * gsl_rng_uniform(rng) - 1);
  }
  gsl_rng_free(rng);
  struct dl_sim *s = create(&sc);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  double E0 = st.ke + st.pe_grav + st.pe_elastic, maxerr = 0;
  long nsteps = (long)llround(T / dt);
  struct dl_error err = {0};
  *stable = 1;
  for (long k = 0; k < nsteps; k++) {
    if (dl_sim_advance(s, 1, &err) != DL_OK) {
      *stable = 0;
      break;
    }
    dl_sim_stats(s, &st);
    double e = fabs(st.ke + st.pe_grav + st.pe_elastic - E0) / E0;
    if (!(e <= maxerr)) maxerr = e; /* NaN propagates */
  }
  if (*stable) *stable = inside(s) && isfinite(maxerr) && maxerr < 0.1;
  dl_sim_free(s);
  dl_scene_free(&sc);
  return maxerr;
}

/* ----------------------------------------------------- (b) the small columns ---- */
struct column {
  long n;
  double *x, *y, *r, *vx, *vy, *w;
};

static const char *column_text(long n, double width, int seed, double dt, long S, long cycles,
                               long relax, char *buf, size_t len) {
  char dts[64] = "";
  if (dt > 0) snprintf(dts, sizeof dts, "integration = { dt = %.17g; };\n", dt);
  snprintf(buf, len,
           "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", "
           "\"dilation\"];\n gravity = 9.81;\n"
           "grains = { count = %ld; polydispersity = 0.2; seed = %d; };\n"
           "container = { width = %.17g; wall_friction = 0.3; };\n"
           "contact = { kn = 1e5; eta = 100.0; kt = 3.3e4; mu = 0.3; };\n%s"
           "deposition = { drag = 3.0; settle_ke = 1e-7; relax_steps = %ld; };\n"
           "cycling = { amplitude = 2.5e-3; steps_per_cycle = %ld; cycles = %ld; };\n",
           n, seed, width, dts, relax, S, cycles);
  return buf;
}

static int read_column(const char *path, struct column *c) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  long cap = 1024;
  c->n = 0;
  double **a[6] = {&c->x, &c->y, &c->r, &c->vx, &c->vy, &c->w};
  for (int q = 0; q < 6; q++) *a[q] = malloc((size_t)cap * sizeof(double));
  char line[1024];
  while (fgets(line, sizeof line, f)) {
    long id;
    double v[6];
    if (sscanf(line, "%ld,%lf,%lf,%lf,%lf,%lf,%lf", &id, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) != 7)
      continue;
    if (id != c->n) {
      fclose(f);
      return -1;
    }
    if (c->n == cap) {
      cap *= 2;
      for (int q = 0; q < 6; q++) *a[q] = realloc(*a[q], (size_t)cap * sizeof(double));
    }
    for (int q = 0; q < 6; q++) (*a[q])[c->n] = v[q];
    c->n++;
  }
  fclose(f);
  return c->n > 0 ? 0 : -1;
}

/* Deposit (and relax) the seed's column once; cached as CSV in cache_dir. */
static int get_column(const char *cache_dir, long n, double width, int seed, struct column *c) {
  char path[4096], text[2048];
  snprintf(path, sizeof path, "%s/accuracy-N%ld-L%g-seed%d.csv", cache_dir, n, width, seed);
  if (read_column(path, c) == 0 && c->n == n) return 0;
  fprintf(stderr, "accuracy: depositing column N = %ld, L = %g, seed %d -> %s\n", n, width, seed, path);
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_parse(column_text(n, width, seed, 0, 75000, 0, 20000, text, sizeof text),
                     "accuracy-column.cfg", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "accuracy: %s\n", err.msg);
    exit(2);
  }
  struct dl_sim *s = create(&sc);
  while (dl_sim_stage(s) < 2)
    if (dl_sim_advance(s, 20000, &err) != DL_OK) {
      fprintf(stderr, "accuracy: deposition: %s\n", err.msg);
      exit(2);
    }
  long m = dl_sim_ngrains(s);
  double *xy = malloc(16 * (size_t)m), *v = malloc(16 * (size_t)m), *w = malloc(8 * (size_t)m),
         *r = malloc(8 * (size_t)m);
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  dl_sim_get_omegas(s, w);
  dl_sim_get_rest_radii(s, r);
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    perror(tmp);
    exit(2);
  }
  fprintf(f, "id,x,y,r,vx,vy,omega\n");
  for (long k = 0; k < m; k++)
    fprintf(f, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, xy[2 * k], xy[2 * k + 1], r[k], v[2 * k],
            v[2 * k + 1], w[k]);
  if (fclose(f) || rename(tmp, path)) {
    perror(path);
    exit(2);
  }
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  fprintf(stderr, "accuracy: seed %d settled at step %lld: phi0 = %.4f, H = %.2f\n", seed,
          (long long)dl_sim_step(s), st.phi, st.height);
  free(xy);
  free(v);
  free(w);
  free(r);
  dl_sim_free(s);
  dl_scene_free(&sc);
  return read_column(path, c);
}

/* Scene of the column with its cached grains, S steps per cycle, C cycles. */
static void column_scene(const struct column *c, double width, int seed, double dt, long S,
                         long cycles, long relax, struct dl_scene *sc) {
  char text[2048];
  scene_with_grains(column_text(c->n, width, seed, dt, S, cycles, relax, text, sizeof text), c->n, sc);
  struct dl_grains_init *g = &sc->init;
  memcpy(g->x, c->x, (size_t)c->n * sizeof(double));
  memcpy(g->y, c->y, (size_t)c->n * sizeof(double));
  memcpy(g->r, c->r, (size_t)c->n * sizeof(double));
  memcpy(g->vx, c->vx, (size_t)c->n * sizeof(double));
  memcpy(g->vy, c->vy, (size_t)c->n * sizeof(double));
  memcpy(g->omega, c->w, (size_t)c->n * sizeof(double));
  sc->relax_steps = relax;
}

struct cyc_result {
  double dphi, disp, sec_per_cycle, psps;
  int stable;
};

static struct cyc_result run_cycles(const struct column *c, double width, int seed, long S, long C) {
  struct cyc_result res = {NAN, NAN, NAN, NAN, 0};
  struct dl_scene sc;
  column_scene(c, width, seed, 0, S, C, 5000, &sc);
  struct dl_sim *s = create(&sc);
  struct dl_error err = {0};
  long n = c->n;
  double *prev = malloc(16 * (size_t)n), *cur = malloc(16 * (size_t)n);
  if (dl_sim_advance(s, dl_sim_steps_to_cycle_end(s), &err) != DL_OK || dl_sim_stage(s) != 2) goto out;
  double phi0 = dl_sim_bulk_phi(s);
  dl_sim_get_positions(s, prev);
  double dsum = 0, t0 = bench_now();
  long dcount = 0;
  for (long k = 1; k <= C; k++) {
    if (dl_sim_advance(s, S, &err) != DL_OK) {
      fprintf(stderr, "accuracy: S = %ld seed %d: %s\n", S, seed, err.msg);
      goto out;
    }
    if (dl_sim_cycle(s) != k || dl_sim_phase(s) != 0.0) {
      fprintf(stderr, "accuracy: S = %ld: not at a cycle boundary after cycle %ld\n", S, k);
      goto out;
    }
    dl_sim_get_positions(s, cur);
    if (k >= 2) {
      for (long q = 0; q < n; q++) dsum += hypot(cur[2 * q] - prev[2 * q], cur[2 * q + 1] - prev[2 * q + 1]);
      dcount += n;
    }
    memcpy(prev, cur, 16 * (size_t)n);
  }
  double t = bench_now() - t0; /* observables at phase 0 only: O(N) per cycle, negligible */
  res.dphi = dl_sim_bulk_phi(s) - phi0;
  res.disp = dcount ? dsum / (double)dcount : NAN;
  res.sec_per_cycle = t / (double)C;
  res.psps = (double)S * (double)C * (double)n / t;
  res.stable = inside(s) && isfinite(res.dphi);
out:
  free(prev);
  free(cur);
  dl_sim_free(s);
  dl_scene_free(&sc);
  return res;
}

/* Wall seconds per unit simulated time of the column at dt (median of 3), and stability. */
static double pack_cost(const struct column *c, double width, double dt, double T, int *stable) {
  double v[3];
  *stable = 1;
  for (int r = 0; r < 3; r++) {
    struct dl_scene sc;
    column_scene(c, width, 1, dt, 75000, 1000, 0, &sc);
    struct dl_sim *s = create(&sc);
    struct dl_error err = {0};
    long nsteps = (long)llround(T / dt);
    double t0 = bench_now();
    if (dl_sim_advance(s, nsteps, &err) != DL_OK) {
      fprintf(stderr, "accuracy: packing at dt = %g: %s\n", dt, err.msg);
      *stable = 0;
    }
    v[r] = (bench_now() - t0) / T;
    if (*stable) *stable = inside(s);
    dl_sim_free(s);
    dl_scene_free(&sc);
  }
  return bench_median(v, 3);
}

/* ------------------------------------------------------------------- main ------- */
int main(int argc, char **argv) {
  int quick = 0;
  const char *cache = "bench/cache", *data = NULL;
  long cycles = -1, ngr = -1;
  double width = -1;
  int nseed = -1;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "--quick")) quick = 1;
    else if (!strcmp(argv[a], "--cache") && a + 1 < argc) cache = argv[++a];
    else if (!strcmp(argv[a], "--data") && a + 1 < argc) data = argv[++a];
    else if (!strcmp(argv[a], "--threads") && a + 1 < argc) g_threads = atoi(argv[++a]);
    else if (!strcmp(argv[a], "--cycles") && a + 1 < argc) cycles = atol(argv[++a]);
    else if (!strcmp(argv[a], "--grains") && a + 1 < argc) ngr = atol(argv[++a]);
    else if (!strcmp(argv[a], "--width") && a + 1 < argc) width = atof(argv[++a]);
    else if (!strcmp(argv[a], "--seeds") && a + 1 < argc) nseed = atoi(argv[++a]);
    else {
      fprintf(stderr, "usage: accuracy [--quick] [--cache DIR] [--data PREFIX] [--threads T] "
                      "[--cycles C] [--grains N] [--width W] [--seeds K]\n");
      return 2;
    }
  }
  if (cycles < 0) cycles = quick ? 2 : 10;
  if (ngr < 0) ngr = quick ? 200 : 600;
  if (width < 0) width = quick ? 10 : 20;
  if (nseed < 0) nseed = quick ? 1 : 3;
  if (cycles < 2 || ngr < 10 || nseed < 1 || nseed > MAXSEED || g_threads < 1) {
    fprintf(stderr, "accuracy: need --cycles >= 2, --grains >= 10, 1 <= --seeds <= %d\n", MAXSEED);
    return 2;
  }
  mkdir(cache, 0777);
  double wall0 = bench_now();
  char host[256] = "?";
  gethostname(host, sizeof host);
  time_t tt = time(NULL);
  char date[64];
  strftime(date, sizeof date, "%Y-%m-%d %H:%M %Z", localtime(&tt));
  double la[3] = {0};
  FILE *lf = fopen("/proc/loadavg", "r");
  if (lf) {
    if (fscanf(lf, "%lf %lf %lf", &la[0], &la[1], &la[2]) != 3) la[0] = NAN;
    fclose(lf);
  }
  printf("# accuracy%s: dilato %s (commit %s) on %s, %s, %d thread(s); load average %.2f %.2f %.2f "
         "at start\n",
         quick ? " --quick" : "", dl_version(), dl_git_hash(), host, date, g_threads, la[0], la[1], la[2]);

  /* reference: two mean disks, unclamped law */
  const double mred = 0.5, gam = ETA / (2 * mred), om = sqrt(KN / mred - gam * gam);
  const double e_an = exp(-M_PI * gam / om), tc_an = M_PI / om;
  const int nphase = quick ? 32 : 64, nes = quick ? 2 : 4;
  const double fr_full[] = {10, 20, 50, 100, 200}, fr_quick[] = {10, 20, 50, 100};
  const double *fr = quick ? fr_quick : fr_full;
  const int nfr = quick ? 4 : 5;
  printf("\n## (a) time step: two mean disks, analytic e = %.6f, t_c = %.6e; %d start phases; energy "
         "drift over T = 1, mean of %d seeds\n",
         e_an, tc_an, nphase, nes);

  struct column col[MAXSEED];
  for (int q = 0; q < nseed; q++)
    if (get_column(cache, ngr, width, q + 1, &col[q])) {
      fprintf(stderr, "accuracy: cannot read or make the column of seed %d\n", q + 1);
      return 2;
    }
  const double TPACK = quick ? 0.1 : 0.5;
  printf("# cost and stability: the seed-1 column (%ld grains, L = %g, all paper effects) over "
         "T = %g, median of 3\n",
         ngr, width, TPACK);
  printf("%-8s %-10s %-10s %-22s %-10s %-10s %-10s %-9s %-7s %s\n", "dt", "dt value", "e",
         "e err (phase range)", "t_c err", "drift gas", "drift heap", "stable", "s/time", "");
  double ee[8], et[8], eg[8], eh[8], cost[8];
  int stab[8];
  FILE *fd = NULL;
  if (data) {
    char p[4096];
    snprintf(p, sizeof p, "%s-dt.tsv", data);
    fd = fopen(p, "w");
    if (fd) fprintf(fd, "# dtfrac\tdt\te_err\ttc_err\tdrift_gas\tdrift_heap\tstable\twall_s_per_time\n");
  }
  for (int a = 0; a < nfr; a++) {
    double dt = tc_an / fr[a], se = 0, st = 0, emin = 1e300, emax = -1e300;
    int ok = 1;
    for (int q = 0; q < nphase; q++) {
      double e, tc;
      if (collision(dt, (double)q / nphase, &e, &tc)) {
        ok = 0;
        continue;
      }
      se += e;
      st += tc;
      if (e < emin) emin = e;
      if (e > emax) emax = e;
    }
    ee[a] = fabs(se / nphase / e_an - 1);
    et[a] = fabs(st / nphase / tc_an - 1);
    double dg = 0, dh = 0;
    for (int q = 0; q < nes; q++) {
      int s1, s2;
      dg += energy_drift(0, q, dt, 1.0, &s1) / nes;
      dh += energy_drift(1, q, dt, 1.0, &s2) / nes;
      ok &= s1 && s2;
    }
    eg[a] = dg;
    eh[a] = dh;
    int sp;
    cost[a] = pack_cost(&col[0], width, dt, TPACK, &sp);
    stab[a] = ok && sp;
    char rng[64];
    snprintf(rng, sizeof rng, "%.2e (%+.1f..%+.1f%%)", ee[a], 100 * (emin / e_an - 1), 100 * (emax / e_an - 1));
    printf("t_c/%-4.0f %-10.3e %-10.5f %-22s %-10.2e %-10.2e %-10.2e %-9s %-7.2f\n", fr[a], dt,
           se / nphase, rng, et[a], eg[a], eh[a], stab[a] ? "yes" : "NO", cost[a]);
    if (fd)
      fprintf(fd, "%g\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%d\t%.6e\n", fr[a], dt, ee[a], et[a], eg[a], eh[a],
              stab[a], cost[a]);
  }
  if (fd) fclose(fd);
  printf("# e err = |<e>/e_an - 1| (phase average; in brackets the range of single collisions), t_c err "
         "likewise; drift = max_t |E(t)-E(0)|/E(0), elastic law; s/time = wall seconds per unit "
         "of simulated time for the %ld-grain column (1 time unit = %.0f steps at t_c/50)\n",
         ngr, 50.0 / tc_an);
  /* recommendation (a): the largest dt meeting all tolerances */
  const double TOL_E = 0.01, TOL_T = 0.01, TOL_DRIFT = 1e-3;
  int best_a = -1;
  for (int a = 0; a < nfr; a++)
    if (stab[a] && ee[a] <= TOL_E && et[a] <= TOL_T && eg[a] <= TOL_DRIFT && eh[a] <= TOL_DRIFT) {
      best_a = a;
      break;
    }

  /* (b) steps per cycle */
  const long S_full[] = {5000, 10000, 25000, 75000}, S_quick[] = {5000, 10000};
  const long *Sv = quick ? S_quick : S_full;
  const int nS = quick ? 2 : 4;
  printf("\n## (b) steps per cycle at dt = t_c/50: %ld-grain columns, L = %g, all paper effects, "
         "ΔT = 2.5e-3, %ld cycles, %d seed(s) (grains.seed 1..%d)\n",
         ngr, width, cycles, nseed, nseed);
  struct cyc_result R[MAXS][MAXSEED];
  for (int q = 0; q < nseed; q++)
    for (int i = 0; i < nS; i++) {
      R[i][q] = run_cycles(&col[q], width, q + 1, Sv[i], cycles);
      fprintf(stderr, "accuracy: S = %ld seed %d: dphi %.3e, disp %.4f, %.2f s/cycle\n", Sv[i], q + 1,
              R[i][q].dphi, R[i][q].disp, R[i][q].sec_per_cycle);
    }
  printf("%-7s %-22s %-22s %-22s %-22s %-10s %-10s %s\n", "S", "dphi mean ± sd", "disp/cycle mean ± sd",
         "dphi - finest (paired)", "disp - finest (paired)", "s/cycle", "p-steps/s", "stable");
  FILE *fs = NULL;
  if (data) {
    char p[4096];
    snprintf(p, sizeof p, "%s-spc.tsv", data);
    fs = fopen(p, "w");
    if (fs)
      fprintf(fs, "# S\tdphi_mean\tdphi_sd\tdisp_mean\tdisp_sd\tddphi_mean\tddphi_sd\tddisp_rel_mean\t"
                  "ddisp_rel_sd\ts_per_cycle\tpsps\tstable\n");
  }
  const int F = nS - 1; /* finest */
  double dpm[MAXS], dps[MAXS], dsm[MAXS], dss[MAXS], ddpm[MAXS], ddps[MAXS], ddsm[MAXS], ddss[MAXS],
      spc[MAXS];
  int stS[MAXS];
  for (int i = 0; i < nS; i++) {
    double a1[MAXSEED], a2[MAXSEED], a3[MAXSEED], a4[MAXSEED], a5[MAXSEED], a6[MAXSEED];
    stS[i] = 1;
    for (int q = 0; q < nseed; q++) {
      a1[q] = R[i][q].dphi;
      a2[q] = R[i][q].disp;
      a3[q] = R[i][q].dphi - R[F][q].dphi;
      a4[q] = R[i][q].disp / R[F][q].disp - 1;
      a5[q] = R[i][q].sec_per_cycle;
      a6[q] = R[i][q].psps;
      stS[i] &= R[i][q].stable;
    }
    mean_sd(a1, nseed, &dpm[i], &dps[i]);
    mean_sd(a2, nseed, &dsm[i], &dss[i]);
    mean_sd(a3, nseed, &ddpm[i], &ddps[i]);
    mean_sd(a4, nseed, &ddsm[i], &ddss[i]);
    spc[i] = bench_median(a5, nseed);
    double ps = bench_median(a6, nseed);
    char c1[64], c2[64], c3[64], c4[64];
    snprintf(c1, sizeof c1, "%+.2e ± %.1e", dpm[i], dps[i]);
    snprintf(c2, sizeof c2, "%.4f ± %.4f", dsm[i], dss[i]);
    snprintf(c3, sizeof c3, "%+.2e ± %.1e", ddpm[i], ddps[i]);
    snprintf(c4, sizeof c4, "%+.1f%% ± %.1f%%", 100 * ddsm[i], 100 * ddss[i]);
    printf("%-7ld %-22s %-22s %-22s %-22s %-10.2f %-10.3g %s\n", Sv[i], c1, c2, c3, c4, spc[i], ps,
           stS[i] ? "yes" : "NO");
    if (fs)
      fprintf(fs, "%ld\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%.6e\t%d\n", Sv[i], dpm[i],
              dps[i], dsm[i], dss[i], ddpm[i], ddps[i], ddsm[i], ddss[i], spc[i], ps, stS[i]);
  }
  if (fs) fclose(fs);
  printf("# dphi = phi(after %ld cycles) - phi(start), bulk band 5 d .. H-5 d; disp = mean |x(c)-x(c-1)| "
         "over grains and cycles 2..%ld [d]; paired = per seed against S = %ld from the same packing; "
         "± = sd over seeds; s/cycle = median wall seconds per cycle of the %ld-grain column "
         "(%d thread(s))\n",
         cycles, cycles, Sv[F], ngr, g_threads);

  /* recommendation (b): cheapest S whose mean displacement is within TOL_DISP of the finest
   * and whose dphi is within 2 standard errors (seed spread of both settings) of it */
  const double TOL_DISP = 0.10;
  int best_b = -1;
  for (int i = 0; i < nS; i++) {
    double se = sqrt((dps[i] * dps[i] + dps[F] * dps[F]) / nseed);
    if (stS[i] && fabs(dsm[i] / dsm[F] - 1) <= TOL_DISP && fabs(dpm[i] - dpm[F]) <= 2 * se + 1e-12) {
      best_b = i;
      break;
    }
  }
  printf("\n## (c) recommendation\n");
  if (best_a >= 0)
    printf("time step: dt = t_c/%.0f (%.3e) is the largest tested dt with |e err| <= %.0f %%, |t_c err| <= "
           "%.0f %%, elastic energy drift <= %.0e over T = 1 and a stable packing; it costs %.2f s per "
           "unit of simulated time on the %ld-grain column (t_c/%.0f: %.2f s)\n",
           fr[best_a], tc_an / fr[best_a], 100 * TOL_E, 100 * TOL_T, TOL_DRIFT, cost[best_a], ngr,
           fr[nfr - 1], cost[nfr - 1]);
  else
    printf("time step: no tested dt meets |e err| <= 1 %%, |t_c err| <= 1 %%, drift <= 1e-3\n");
  if (best_b >= 0)
    printf("steps per cycle: S = %ld is the cheapest tested setting whose mean per-cycle displacement is "
           "within %.0f %% of S = %ld (%+.1f %%) and whose dphi after %ld cycles is within 2 standard "
           "errors of it (%+.2e vs %+.2e, %d seeds); a cycle costs %.2f s vs %.2f s at S = %ld "
           "(%.1f x cheaper)\n",
           Sv[best_b], 100 * TOL_DISP, Sv[F], 100 * (dsm[best_b] / dsm[F] - 1), cycles, dpm[best_b], dpm[F],
           nseed, spc[best_b], spc[F], Sv[F], spc[F] / spc[best_b]);
  else
    printf("steps per cycle: no setting but the finest meets the tolerances\n");
  if (nseed < 3)
    printf("# (only %d seed(s): the statistical comparison is indicative only)\n", nseed);

  if (quick) {
    printf("\n## --quick checks\n");
    int mono = 1;
    for (int a = 0; a + 1 < nfr; a++) mono &= ee[a + 1] < ee[a];
    check(mono, "phase-averaged restitution error shrinks at every halving-or-more of dt");
    check(ee[2] <= 0.01, "phase-averaged restitution error at dt = t_c/50 within 1 %");
    check(et[3] < et[1], "contact-duration error at t_c/100 below that at t_c/20");
    check(eg[3] < 0.25 * eg[1] && eh[3] < 0.25 * eh[1],
          "elastic energy drift at t_c/100 below 1/4 of that at t_c/20 (gas and heap)");
    int all = 1;
    for (int a = 0; a < nfr; a++) all &= stab[a];
    check(all, "every dt run stable (collisions, elastic gas and heap, packing)");
    int fin = 1;
    for (int i = 0; i < nS; i++)
      for (int q = 0; q < nseed; q++)
        fin &= R[i][q].stable && isfinite(R[i][q].disp) && R[i][q].disp > 0 && isfinite(R[i][q].dphi);
    check(fin, "column cycles stable with finite dphi and positive per-cycle displacement");
  }
  printf("# total wall time %.0f s\n", bench_now() - wall0);
  for (int q = 0; q < nseed; q++) {
    free(col[q].x);
    free(col[q].y);
    free(col[q].r);
    free(col[q].vx);
    free(col[q].vy);
    free(col[q].w);
  }
  return g_fail;
}
