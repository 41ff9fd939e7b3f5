/* test_hard.c — the stability suite: hard parameters and awkward geometries stay sane.
 *
 * Every case starts from a prepared packing built in code (explicit grains on a loose
 * grid, then settled under the case's own contact law with damping and no dilation),
 * then runs a few thermal cycles. At every check point (10 per cycle, and through the
 * settling) it asserts, with the bounds stated in docs/robustness.md:
 *   * every position, velocity and angular velocity is finite;
 *   * no grain outside the container (x − r ≥ −tol, x + r ≤ L + tol, y − r ≥ −tol,
 *     tol = PU_WALL_TOL = 0.02 d);
 *   * energy: E(t) = KE + PE_grav + PE_el never exceeds E(0) + W(t) + tol_E, where W(t)
 *     bounds the work the dilation can inject — per started cycle, lifting the column
 *     (2 M g H ΔT) plus compressing at most 3n contacts by the growth of two radii
 *     (k_n (δ_0 + 2 r_max ΔT)² each, δ_0 the largest overlap when cycling starts),
 *     and tol_E = 1e-3 (|E(0)| + M g d) covers velocity Verlet's bounded energy error;
 *   * maximum overlap (grain–grain and grain–wall) below HARD_OVERLAP_FRAC of d;
 *   * contact counts: grain–grain contacts ≤ 3n − 6 (the contact graph of disks is
 *     planar), and in the last cycle the largest mean coordination z = (2 n_c + n_w)/n lies
 *     in [1.5, 6.5] (most grains touch something; 6 is the triangular crystal; the short
 *     settling leaves some grains still moving, so the isostatic z ≈ 3–4 is not demanded).
 * Small geometries (exactly touching, cell boundaries, corners, a grain resting on two
 * others, identical centres) have their own exact checks.
 * Full sizes (N = 2e4, L = 25, longer runs) live in bench/hard/. Groups are ctest entries
 * (tests/hard.cmake); `test_hard all` runs every one. */
#include <gsl/gsl_rng.h>

#include "physics_util.h"
#include "sim.h" /* read-only: the cell size, for the cell-boundary case */

/* the cases below override fields of the HC() defaults in designated initialisers */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Woverride-init"
#elif defined(__clang__)
#pragma clang diagnostic ignored "-Winitializer-overrides"
#endif

#define HARD_OVERLAP_FRAC 0.1 /* max overlap / d allowed in every case (engine stops at 0.25) */

struct hcase {
  const char *name;
  long n;          /* grains                                         */
  double L;        /* container width [d]                            */
  double poly;     /* polydispersity p                               */
  double kn, kt, mu;
  double eta;      /* 0: scaled with k_n so the restitution stays 0.486: 100 sqrt(kn/1e5) */
  double amp;      /* ΔT                                             */
  double dt_frac;  /* 0: the scene's default dt (t_c/50); else this fraction of the limit */
  long S, cycles;  /* steps per cycle, cycles                        */
  double settle_t; /* settling time [time units]                     */
  double ovl;      /* max overlap / d allowed (0: HARD_OVERLAP_FRAC)  */
};

struct hstats {
  double e0, mgd_tot, h0, ovl0; /* ovl0: largest overlap [d] when cycling starts */
  long checks;
  double max_ovl, max_ke;
  double zmax; /* largest mean coordination seen in the current cycle */
};

static long hard_fail_before;

static void make_text(const struct hcase *c, int dilation, double dt, char *text, size_t n) {
  double eta = c->eta > 0 ? c->eta : 100.0 * sqrt(c->kn / 1e5);
  if (!dilation) eta *= 3; /* settling: nearly critical damping (e ≈ 0.02), same dt */
  char dts[96] = "";
  if (dt > 0) snprintf(dts, sizeof dts, "integration = { dt = %.17g; };\n", dt);
  snprintf(text, n,
           "effects = [\"gravity\", \"normal_damping\"%s%s];\n gravity = 9.81;\n"
           "grains = { count = %ld; polydispersity = %.17g; };\n container = { width = %.17g; };\n"
           "contact = { kn = %.17g; kt = %.17g; mu = %.17g; eta = %.17g; };\n"
           "cycling = { amplitude = %.17g; steps_per_cycle = %ld; cycles = %ld; };\n%s",
           c->mu > 0 ? ", \"friction\", \"wall_friction\"" : "", dilation ? ", \"dilation\"" : "",
           c->n, c->poly, c->L, c->kn, c->kt, c->mu, eta, c->amp, c->S,
           dilation ? c->cycles : 100000000L, dts); /* settling must not end as "done" */
}

/* A loose grid of grains (spacing 2 r_max · 1.02, odd rows shifted by a quarter spacing, or
 * by half for a monodisperse triangular start), radii uniform in R[1−p, 1+p]. */
static void place_grid(struct dl_scene *sc, const struct hcase *c, unsigned long seed) {
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, seed);
  double rmax = 0.5 * (1 + c->poly), a = 2 * rmax * 1.02;
  long ncol = (long)((c->L - a / 2) / a);
  if (ncol < 1) ncol = 1;
  for (long k = 0; k < c->n; k++) {
    long row = k / ncol, col = k % ncol;
    double shift = (row % 2) ? (c->poly == 0 ? a / 2 : a / 4) : 0;
    double x = a / 2 + col * a + shift;
    if (x > c->L - a / 2) x = c->L - a / 2;
    double r = 0.5 * (1 + c->poly * (2 * gsl_rng_uniform(rng) - 1));
    pu_grain(sc, k, x, a / 2 + row * a * (c->poly == 0 ? 0.9 : 1.0), r, 0, 0, 0);
  }
  gsl_rng_free(rng);
}

/* Containment and finiteness of the whole state; returns problems found. */
static long check_state_tol(const struct dl_sim *s, const char *name, double tol);
static long check_state(const struct dl_sim *s, const char *name) {
  return check_state_tol(s, name, PU_WALL_TOL);
}
static long check_state_tol(const struct dl_sim *s, const char *name, double tol) {
  long n = dl_sim_ngrains(s), bad = 0;
  double *xy = malloc((size_t)(2 * n) * sizeof *xy), *v = malloc((size_t)(2 * n) * sizeof *v);
  double *w = malloc((size_t)n * sizeof *w);
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  dl_sim_get_omegas(s, w);
  for (long k = 0; k < n; k++)
    if (!isfinite(xy[2 * k]) || !isfinite(xy[2 * k + 1]) || !isfinite(v[2 * k]) ||
        !isfinite(v[2 * k + 1]) || !isfinite(w[k])) {
      if (bad++ < 3) fprintf(stderr, "%s: grain %ld not finite\n", name, k);
    }
  free(xy);
  free(v);
  free(w);
  return bad + pu_outside(s, tol);
}

static void check_point(const struct dl_sim *s, const struct hcase *c, struct hstats *h,
                        long cycles_started, const char *stage) {
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  long n = dl_sim_ngrains(s);
  double E = st.ke + st.pe_grav + st.pe_elastic;
  /* work the dilation can inject per cycle: lifting the column (M g H ΔT, twice) plus
   * compressing every contact (at most 3n of them) by the growth of two radii */
  double grow = h->ovl0 + 2.0 * 0.5 * (1.0 + c->poly) * c->amp;
  double W = (double)cycles_started *
             (2.0 * h->mgd_tot * h->h0 * c->amp + 3.0 * (double)n * c->kn * grow * grow);
  double tolE = 1e-3 * (fabs(h->e0) + h->mgd_tot);
  h->checks++;
  if (st.max_overlap > h->max_ovl) h->max_ovl = st.max_overlap;
  if (st.ke > h->max_ke) h->max_ke = st.ke;
  if (st.coordination > h->zmax) h->zmax = st.coordination;
  double ovl = c->ovl > 0 ? c->ovl : HARD_OVERLAP_FRAC;
  /* containment: a wall overlap is bounded like any overlap (PU_WALL_TOL at least) */
  DL_CHECK_MSG(check_state_tol(s, c->name, ovl > PU_WALL_TOL ? ovl : PU_WALL_TOL) == 0,
               "%s %s step %lld: bad state", c->name, stage,
               (long long)dl_sim_step(s));
  DL_CHECK_MSG(E <= h->e0 + W + tolE, "%s %s step %lld: E = %.9g > E0 + W + tol = %.9g + %.3g + %.3g",
               c->name, stage, (long long)dl_sim_step(s), E, h->e0, W, tolE);
  DL_CHECK_MSG(st.max_overlap < ovl, "%s %s step %lld: max overlap %.4g d >= %.2g d",
               c->name, stage, (long long)dl_sim_step(s), st.max_overlap, ovl);
  DL_CHECK_MSG(n < 3 || st.ncontact <= 3 * n - 6, "%s %s: %ld contacts for %ld grains (> 3n - 6)",
               c->name, stage, st.ncontact, n);
}

/* Settle the grid under the case's law (no dilation), then cycle. Returns the final sim
 * (caller frees) and fills *out_sc with its scene. */
static struct dl_sim *run_case(const struct hcase *c, struct dl_scene *out_sc) {
  char text[2048];
  struct dl_scene sc;
  /* the dt of the cycled scene: its default (t_c/50) or a fraction of its limit */
  make_text(c, 1, 0, text, sizeof text);
  pu_scene(text, c->n, &sc);
  place_grid(&sc, c, 7); /* the limit depends on the smallest grain */
  double dt = c->dt_frac > 0 ? c->dt_frac * dl_scene_dt_limit(&sc) : sc.dt;
  dl_scene_free(&sc);
  make_text(c, 0, dt, text, sizeof text);
  pu_scene(text, c->n, &sc);
  place_grid(&sc, c, 7);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, 1);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  struct hstats h = {0};
  h.mgd_tot = (double)c->n * 1.0 * 9.81 * 1.0;
  h.e0 = st.ke + st.pe_grav + st.pe_elastic;
  h.h0 = st.ymax;
  /* settling: 40 chunks; after each of the first 30 every grain that moves against the
   * force on it (v·F < 0) is stopped, and every spin against its torque (the sim is
   * re-created from the state: no tangential history) — a crude FIRE-like minimisation
   * that stands in for the settling drag and lets falling grains keep falling. The last
   * 10 chunks run free, so the cycles start from a packing at rest under its own law. */
  long nset = (long)(c->settle_t / sc.dt), chunk = nset / 40 > 0 ? nset / 40 : 1;
  double *pxy = malloc((size_t)(2 * c->n) * sizeof *pxy), *pv = malloc((size_t)(2 * c->n) * sizeof *pv);
  double *pf = malloc((size_t)(2 * c->n) * sizeof *pf), *pw = malloc((size_t)c->n * sizeof *pw);
  double *pt = malloc((size_t)c->n * sizeof *pt);
  for (int q = 0; q < 40; q++) {
    if (pu_advance(s, chunk)) {
      DL_CHECK_MSG(0, "%s: settling stopped", c->name);
      break;
    }
    check_point(s, c, &h, 0, "settle");
    if (q < 30) {
      dl_sim_get_positions(s, pxy);
      dl_sim_get_velocities(s, pv);
      dl_sim_get_forces(s, pf);
      dl_sim_get_omegas(s, pw);
      dl_sim_get_torques(s, pt);
      for (long k = 0; k < c->n; k++) {
        int stop = pv[2 * k] * pf[2 * k] + pv[2 * k + 1] * pf[2 * k + 1] < 0;
        pu_grain(&sc, k, pxy[2 * k], pxy[2 * k + 1], sc.init.r[k], stop ? 0 : pv[2 * k],
                 stop ? 0 : pv[2 * k + 1], pw[k] * pt[k] < 0 ? 0 : pw[k]);
      }
      dl_sim_free(s);
      s = pu_create(&sc);
      dl_sim_set_threads(s, 1);
    }
  }
  free(pxy);
  free(pv);
  free(pf);
  free(pw);
  free(pt);
  /* the settled packing becomes the initial state of the cycled scene */
  long n = c->n;
  double *xy = malloc((size_t)(2 * n) * sizeof *xy), *v = malloc((size_t)(2 * n) * sizeof *v);
  double *w = malloc((size_t)n * sizeof *w), *r0 = malloc((size_t)n * sizeof *r0);
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  dl_sim_get_omegas(s, w);
  dl_sim_get_rest_radii(s, r0);
  dl_sim_free(s);
  dl_scene_free(&sc);
  make_text(c, 1, dt, text, sizeof text);
  pu_scene(text, n, out_sc);
  for (long k = 0; k < n; k++) pu_grain(out_sc, k, xy[2 * k], xy[2 * k + 1], r0[k], v[2 * k], v[2 * k + 1], w[k]);
  free(xy);
  free(v);
  free(w);
  free(r0);
  s = pu_create(out_sc);
  dl_sim_set_threads(s, 1);
  dl_sim_stats(s, &st);
  h.e0 = st.ke + st.pe_grav + st.pe_elastic;
  h.h0 = st.ymax;
  h.ovl0 = st.max_overlap;
  for (long cyc = 0; cyc < c->cycles; cyc++) {
    h.zmax = 0;
    for (int q = 0; q < 10; q++) {
      if (pu_advance(s, c->S / 10)) {
        DL_CHECK_MSG(0, "%s: cycling stopped at cycle %ld", c->name, cyc);
        return s;
      }
      check_point(s, c, &h, cyc + 1, "cycle");
    }
  }
  dl_sim_stats(s, &st);
  printf("%-10s n %5ld L %5.1f kn %.0e kt %.2g mu %.2g dT %.0e dt %.3e (limit %.3e): %ld checks, "
         "max overlap %.3e d, max KE %.3e, end KE/grain %.3e, z %.2f (max in the last cycle %.2f), phi %.3f\n",
         c->name, n, c->L, c->kn, c->kt, c->mu, c->amp, out_sc->dt, dl_scene_dt_limit(out_sc),
         h.checks, h.max_ovl, h.max_ke, st.ke / (double)n, st.coordination, h.zmax, st.phi);
  /* at phase 0 the radii are back at rest: with a large ΔT contacts open, so z is taken
   * as the largest of the last cycle's check points */
  DL_CHECK_MSG(h.zmax >= 1.5 && h.zmax <= 6.5, "%s: z = %.3f", c->name, h.zmax);
  return s;
}

static void simple_case(const struct hcase *c) {
  struct dl_scene sc;
  struct dl_sim *s = run_case(c, &sc);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* defaults of the cases: N = 120 in L = 10, paper law, ΔT = 1e-3 */
#define HC(nm) .name = nm, .n = 120, .L = 10, .poly = 0.2, .kn = 1e5, .kt = 3.3e4, .mu = 0.3, \
               .amp = 1e-3, .S = 2000, .cycles = 3, .settle_t = 5.0

static void t_stiff(void) { simple_case(&(struct hcase){HC("stiff"), .kn = 1e7, .kt = 3.3e6, .S = 10000, .cycles = 2}); }
static void t_soft(void) { /* k_n = 1e3: the hydrostatic overlap at the bottom of ~7 layers is ~7 m g / k_n ≈ 0.07 d */
  simple_case(&(struct hcase){HC("soft"), .n = 60, .kn = 1e3, .kt = 330, .S = 500, .settle_t = 10, .ovl = 0.2}); }
static void t_dt_near(void) {
  /* 0.5 x the single-contact limit: a grain with several contacts feels a stiffer spring
   * than the one dl_scene_dt_limit assumes (see docs/robustness.md) */
  simple_case(&(struct hcase){HC("dt_near"), .dt_frac = 0.5});
}
static void t_dt_edge(void) {
  /* 0.95 x the limit: accepted by the scene, and the run must either stay sane or stop
   * loudly (DL_ERR_UNSTABLE with step, cycle, grain) — never continue with garbage */
  struct hcase c = {HC("dt_edge"), .dt_frac = 0.95};
  char text[2048];
  struct dl_scene sc;
  make_text(&c, 0, 0, text, sizeof text);
  pu_scene(text, c.n, &sc);
  place_grid(&sc, &c, 7);
  double dt = 0.95 * dl_scene_dt_limit(&sc);
  dl_scene_free(&sc);
  make_text(&c, 1, dt, text, sizeof text);
  pu_scene(text, c.n, &sc);
  place_grid(&sc, &c, 7);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, 1);
  struct dl_error err = {DL_OK, ""};
  enum dl_status st = DL_OK;
  long steps = 0;
  for (; steps < 40000 && st == DL_OK; steps += 500) {
    st = dl_sim_advance(s, 500, &err);
    if (st == DL_OK) DL_CHECK(check_state(s, "dt_edge") == 0);
  }
  printf("dt_edge    dt = 0.95 x limit = %.4e: %s after %ld steps%s%s\n", dt,
         st == DL_OK ? "stayed finite and inside" : "stopped", steps, st ? ": " : "", st ? err.msg : "");
  DL_CHECK(st == DL_OK || st == DL_ERR_UNSTABLE);
  if (st == DL_ERR_UNSTABLE) {
    DL_CHECK_STR_CONTAINS(err.msg, "step ");
    DL_CHECK_STR_CONTAINS(err.msg, "grain");
  }
  dl_sim_free(s);
  dl_scene_free(&sc);
}
static void t_dt_past(void) {
  /* just past the limit: refused at parse time, the message states the limit */
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  const char *base = "effects = [\"gravity\"];\ngrains = { count = 10; };\ncontainer = { width = 10; };\n";
  DL_CHECK(dl_scene_parse(base, "q.cfg", NULL, &sc, &err) == DL_OK);
  double lim = dl_scene_dt_limit(&sc);
  dl_scene_free(&sc);
  char text[1024], num[64];
  snprintf(num, sizeof num, "%.6g", lim);
  for (int k = 0; k < 2; k++) {
    double dt = k == 0 ? lim : nextafter(lim, 1) * 1.0001;
    snprintf(text, sizeof text, "%sintegration = { dt = %.17g; };\n", base, dt);
    DL_CHECK(dl_scene_parse(text, "q.cfg", NULL, &sc, &err) == DL_ERR_SCENE);
    DL_CHECK_STR_CONTAINS(err.msg, "integration.dt");
    DL_CHECK_STR_CONTAINS(err.msg, num);
  }
  snprintf(text, sizeof text, "%sintegration = { dt = %.17g; };\n", base, nextafter(lim, 0));
  DL_CHECK(dl_scene_parse(text, "q.cfg", NULL, &sc, &err) == DL_OK);
  dl_scene_free(&sc);
}
static void t_dT_large(void) { simple_case(&(struct hcase){HC("dT_1e-2"), .amp = 1e-2, .cycles = 4}); }
static void t_dT_small(void) { simple_case(&(struct hcase){HC("dT_1e-5"), .amp = 1e-5}); }
static void t_mu0(void) { simple_case(&(struct hcase){HC("mu_0"), .mu = 0}); }
static void t_mu1(void) { simple_case(&(struct hcase){HC("mu_1"), .mu = 1}); }
static void t_kt100(void) { simple_case(&(struct hcase){HC("kt_100"), .kt = 100}); }
static void t_ktkn(void) { simple_case(&(struct hcase){HC("kt_kn"), .kt = 1e5}); }
static void t_mono(void) { simple_case(&(struct hcase){HC("mono"), .poly = 0}); }
static void t_poly50(void) { simple_case(&(struct hcase){HC("poly_0.5"), .poly = 0.5}); }

static void t_tall(void) {
  /* reduced tall column: 600 grains in L = 6 (about 100 rows); the deepest overlaps are
   * at the bottom: mean overlap of the bottom fifth > 2 x that of the top fifth */
  struct hcase c = {HC("tall"), .n = 600, .L = 6, .cycles = 1, .settle_t = 12};
  struct dl_scene sc;
  struct dl_sim *s = run_case(&c, &sc);
  long n = dl_sim_ngrains(s);
  double *xy = malloc((size_t)(2 * n) * sizeof *xy), *r = malloc((size_t)n * sizeof *r);
  dl_sim_get_positions(s, xy);
  dl_sim_get_radii(s, r);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  double H = st.ymax, sum[2] = {0, 0};
  long cnt[2] = {0, 0};
  for (long i = 0; i < n; i++)
    for (long j = i + 1; j < n; j++) {
      double dx = xy[2 * j] - xy[2 * i], dy = xy[2 * j + 1] - xy[2 * i + 1];
      double d = r[i] + r[j] - sqrt(dx * dx + dy * dy);
      if (d <= 0) continue;
      double yc = 0.5 * (xy[2 * i + 1] + xy[2 * j + 1]);
      int band = yc < 0.2 * H ? 0 : yc > 0.8 * H ? 1 : -1;
      if (band >= 0) {
        sum[band] += d;
        cnt[band]++;
      }
    }
  double mb = cnt[0] ? sum[0] / cnt[0] : 0, mt = cnt[1] ? sum[1] / cnt[1] : 0;
  printf("tall       H = %.1f: mean overlap bottom fifth %.3e (%ld contacts), top fifth %.3e (%ld)\n",
         H, mb, cnt[0], mt, cnt[1]);
  DL_CHECK(H > 60);
  DL_CHECK(cnt[0] > 0 && cnt[1] > 0 && mb > 2 * mt);
  free(xy);
  free(r);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* ---- small geometries ---- */
static const char *SMALL = "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"dilation\"];\n"
                           " gravity = 9.81;\n grains = { count = %ld; polydispersity = 0; };\n"
                           " container = { width = %.17g; };\n cycling = { steps_per_cycle = 2000; };\n";

static struct dl_sim *small_run(struct dl_scene *sc, long steps, const char *name) {
  struct dl_sim *s = pu_create(sc);
  dl_sim_set_threads(s, 1);
  struct dl_error err = {DL_OK, ""};
  for (long k = 0; k < steps; k += 1000) {
    enum dl_status st = dl_sim_advance(s, 1000, &err);
    DL_CHECK_MSG(st == DL_OK, "%s: %s", name, err.msg);
    if (st) break;
    DL_CHECK(check_state(s, name) == 0);
    struct dl_sim_stats ss;
    dl_sim_stats(s, &ss);
    DL_CHECK_MSG(ss.max_overlap < 0.01, "%s: overlap %.3g", name, ss.max_overlap);
  }
  return s;
}

static void t_touching(void) {
  /* (1) a row of grains exactly touching each other and the side walls' neighbours
   * (distance r_i + r_j exactly), no gravity, no dilation: a contact at δ = 0 carries no
   * force, so nothing moves at all — positions bit-identical, velocities exactly 0, no
   * contact counted. (2) with gravity and dilation, the row with a grain stacked exactly on
   * top stays finite, contained, with small overlaps (the stack may topple: it is an
   * unstable equilibrium once the dilation pushes the row apart). */
  struct dl_scene sc;
  char text[1024];
  pu_scene("effects = [\"gravity\", \"normal_damping\", \"friction\"];\n gravity = 0;\n"
           "grains = { count = 6; polydispersity = 0; };\n container = { width = 6; };\n", 6, &sc);
  for (int k = 0; k < 6; k++) pu_grain(&sc, k, 0.5 + k, 3.0, 0.5, 0, 0, 0);
  struct dl_sim *s = pu_create(&sc);
  double xy0[12], xy[12], v[12];
  dl_sim_get_positions(s, xy0);
  pu_advance(s, 5000);
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  int same = memcmp(xy0, xy, sizeof xy) == 0, still = 1;
  for (int k = 0; k < 12; k++) still &= v[k] == 0.0;
  printf("touching   row of 6 at delta = 0, walls touched: moved %s, velocities %s, contacts %ld, walls %ld\n",
         same ? "no" : "YES", still ? "0" : "NONZERO", st.ncontact, st.nwall);
  DL_CHECK(same && still);
  DL_CHECK(st.ncontact == 0 && st.nwall == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);

  snprintf(text, sizeof text, SMALL, 6L, 6.0);
  pu_scene(text, 6, &sc);
  for (int k = 0; k < 5; k++) pu_grain(&sc, k, 0.5 + k, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 5, 2.5, 1.5, 0.5, 0, 0, 0); /* exactly on top of grain 2 */
  s = small_run(&sc, 20000, "touching");
  dl_sim_get_positions(s, xy);
  dl_sim_stats(s, &st);
  printf("touching   stacked grain ends at (%.6f, %.6f), contacts %ld, walls %ld, max overlap %.3e d\n",
         xy[10], xy[11], st.ncontact, st.nwall, st.max_overlap);
  DL_CHECK(xy[11] > 0.5 && xy[11] < 1.5);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void t_cellbound(void) {
  /* grains whose centres lie exactly on a cell corner (x = (3k+1)·cell, y = 2·cell), each
   * overlapping by 0.01 d three neighbours in the adjacent cells (right, above, below-left),
   * no gravity: the contact count at creation is exactly 3 per block, and every pair
   * pushes apart (a contact missed across a boundary would leave its pair at 0.99) */
  struct dl_scene sc;
  const char *txt = "effects = [\"gravity\", \"normal_damping\"];\n gravity = 0;\n"
                    "grains = { count = %ld; polydispersity = 0; };\n container = { width = 10; };\n";
  char text[1024];
  snprintf(text, sizeof text, txt, 2L);
  pu_scene(text, 2, &sc);
  pu_grain(&sc, 0, 1, 1, 0.5, 0, 0, 0);
  pu_grain(&sc, 1, 3, 1, 0.5, 0, 0, 0);
  struct dl_sim *probe = pu_create(&sc);
  double cell = probe->nbr.cell;
  dl_sim_free(probe);
  dl_scene_free(&sc);
  long nb = 0;
  while ((3.0 * (double)nb + 1.0) * cell + 1.5 <= 10.0) nb++;
  long n = 4 * nb;
  snprintf(text, sizeof text, txt, n);
  pu_scene(text, n, &sc);
  const double q = 0.99 / sqrt(2.0);
  for (long k = 0; k < nb; k++) {
    double xb = (3.0 * (double)k + 1.0) * cell, yb = 2.0 * cell;
    pu_grain(&sc, 4 * k, xb, yb, 0.5, 0, 0, 0);
    pu_grain(&sc, 4 * k + 1, xb + 0.99, yb, 0.5, 0, 0, 0);
    pu_grain(&sc, 4 * k + 2, xb, yb + 0.99, 0.5, 0, 0, 0);
    pu_grain(&sc, 4 * k + 3, xb - q, yb - q, 0.5, 0, 0, 0);
  }
  struct dl_sim *s = pu_create(&sc);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  long nc0 = st.ncontact;
  pu_advance(s, 2000);
  double *xy = malloc((size_t)(2 * n) * sizeof *xy);
  dl_sim_get_positions(s, xy);
  long apart = 0;
  for (long k = 0; k < nb; k++)
    for (int j = 1; j < 4; j++) {
      long a = 4 * k, b = 4 * k + j;
      apart += hypot(xy[2 * b] - xy[2 * a], xy[2 * b + 1] - xy[2 * a + 1]) > 0.995;
    }
  printf("cellbound  cell %.4f, %ld blocks on cell corners: %ld contacts at creation (expect %ld), "
         "%ld of %ld pairs pushed apart\n", cell, nb, nc0, 3 * nb, apart, 3 * nb);
  DL_CHECK(nc0 == 3 * nb);
  DL_CHECK(apart == 3 * nb);
  DL_CHECK(check_state(s, "cellbound") == 0);
  free(xy);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void t_corners(void) {
  /* grains exactly in both bottom corners (touching floor and side wall), with a third
   * dropped into each corner on top: walls + floor at once, no escape */
  struct dl_scene sc;
  char text[1024];
  snprintf(text, sizeof text, SMALL, 4L, 4.0);
  pu_scene(text, 4, &sc);
  pu_grain(&sc, 0, 0.5, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 1, 3.5, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 2, 0.5, 2.5, 0.5, -2, -3, 5); /* thrown into the left corner */
  pu_grain(&sc, 3, 3.5, 2.5, 0.5, 2, -3, -5);
  struct dl_sim *s = small_run(&sc, 30000, "corners");
  double xy[8];
  dl_sim_get_positions(s, xy);
  DL_CHECK(fabs(xy[0] - 0.5) < 1e-2 && fabs(xy[2] - 3.5) < 1e-2);
  printf("corners    left (%.4f, %.4f) right (%.4f, %.4f)\n", xy[0], xy[1], xy[2], xy[3]);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void t_resting(void) {
  /* a grain resting on two others with zero velocity (no friction, no dilation): statics
   * give each of its contacts F = m g / (2 cos α) and δ = F / k_n (r_eff = R/2), α the
   * angle of the contact from the vertical (30° for a closed triangle). The lower two
   * stand in the corners, 0.02 d apart, held by the walls. */
  struct dl_scene sc;
  const double L = 2.02; /* the walls must be > 2 diameters apart: a gap of 0.02 d below */
  pu_scene("effects = [\"gravity\", \"normal_damping\"];\n gravity = 9.81;\n"
           "grains = { count = 3; polydispersity = 0; };\n container = { width = 2.02; };\n",
           3, &sc);
  pu_grain(&sc, 0, 0.5, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 1, L - 0.5, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 2, 0.5 * L, 0.5 + sqrt(1.0 - 0.25 * (L - 1) * (L - 1)), 0.5, 0, 0, 0);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, 1);
  pu_advance(s, (long)(3.0 / sc.dt));
  double xy[6], v[6];
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  double d = 1.0 - hypot(xy[4] - xy[0], xy[5] - xy[1]);
  const double m = pu_mass(0.5);
  double F = m * 9.81 / (2 * cos(M_PI / 6));
  /* the lower grains are pushed apart into the walls: the angle opens a little; compare
   * with the contact force from the actual angle */
  double c = (xy[5] - xy[1]) / hypot(xy[4] - xy[0], xy[5] - xy[1]);
  double Fa = m * 9.81 / (2 * c), dref = Fa / 1e5;
  printf("resting    top x %.12f, overlap %.6e (statics %.6e, at 30 deg %.6e), |v| %.1e\n", xy[4], d,
         dref, F / 1e5, hypot(v[4], v[5]));
  DL_CHECK_NEAR(xy[4], 0.5 * L, 1e-9);
  DL_CHECK_REL(d, dref, 1e-3);
  DL_CHECK(hypot(v[4], v[5]) < 1e-6);
  DL_CHECK(check_state(s, "resting") == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static void t_same_pos(void) {
  /* identical centres: the CSV reader refuses them with both lines, and a scene built in
   * code is refused by dl_scene_validate before anything runs */
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/tests/scenes/bad", getenv("DILATO_SOURCE_DIR") ? getenv("DILATO_SOURCE_DIR") : ".");
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  DL_CHECK(dl_scene_parse("effects = [\"gravity\"];\ngrains = { file = \"csv_same_pos.csv\"; };\n"
                          "container = { width = 10; };\ndeposition = { enabled = false; };\n",
                          "q.cfg", dir, &sc, &err) == DL_ERR_CSV);
  DL_CHECK_STR_CONTAINS(err.msg, "same position as the grain at line");
  char text[1024];
  snprintf(text, sizeof text, SMALL, 3L, 6.0);
  pu_scene(text, 3, &sc);
  pu_grain(&sc, 0, 1.0, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 1, 3.0, 0.5, 0.5, 0, 0, 0);
  pu_grain(&sc, 2, 3.0, 0.5, 0.4, 0, 0, 0);
  DL_CHECK(dl_scene_validate(&sc, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "grains 1 and 2");
  DL_CHECK_STR_CONTAINS(err.msg, "same position");
  /* and outside the container */
  pu_grain(&sc, 2, 5.8, 0.5, 0.4, 0, 0, 0);
  DL_CHECK(dl_scene_validate(&sc, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "grain 2");
  DL_CHECK_STR_CONTAINS(err.msg, "outside the container");
  pu_grain(&sc, 2, 5.0, 0.5, 0.4, 0, 0, 0);
  DL_CHECK_MSG(dl_scene_validate(&sc, &err) == DL_OK, "%s", err.msg);
  dl_scene_free(&sc);
}

/* A run that goes wrong in the middle of a batch of steps stops at the same step, with
 * the same message and the same state, at 1, 2 and 3 threads (the threads take the stop
 * decision each from the blocks' flags: none may run on). Two ways to go wrong: a grain
 * shot into a resting heap (grain–grain overlap beyond 0.25 d) and one shot at the right
 * wall (wall overlap); the first also rebuilds the neighbour list inside the batch. */
static void stop_run(int threads, double vx, double vy, enum dl_status *st, char *msg,
                     int64_t *step, uint64_t *hash) {
  const char *text = "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\"];\n"
                     "gravity = 9.81;\ngrains = { count = 41; };\ncontainer = { width = 10; };\n";
  struct dl_scene sc;
  pu_scene(text, 41, &sc);
  for (long k = 0; k < 40; k++) /* 4 rows of 10, touching, on the floor */
    pu_grain(&sc, k, 0.5 + (double)(k % 10), 0.5 + (double)(k / 10), 0.5, 0, 0, 0);
  pu_grain(&sc, 40, 4.3, 8.0, 0.5, vx, vy, 0);
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, threads);
  dl_sim_set_balance(s, DL_BALANCE_SHUFFLE);
  struct dl_error err = {DL_OK, ""};
  *st = dl_sim_advance(s, 20000, &err);
  snprintf(msg, 512, "%s", err.msg);
  *step = dl_sim_step(s);
  *hash = dl_sim_state_hash(s);
  dl_sim_free(s);
  dl_scene_free(&sc);
}
static void t_stop_threads(void) {
  const double v[2][2] = {{0.0, -600.0}, {4000.0, 0.0}};
  const char *want[2] = {"overlap by", "right wall"};
  for (int c = 0; c < 2; c++) {
    enum dl_status st1, st;
    char m1[512], m[512];
    int64_t step1, step;
    uint64_t h1, h;
    stop_run(1, v[c][0], v[c][1], &st1, m1, &step1, &h1);
    printf("stop       %s: step %lld: %s\n", want[c], (long long)step1, m1);
    DL_CHECK_MSG(st1 == DL_ERR_UNSTABLE, "case %d: status %d", c, (int)st1);
    DL_CHECK_STR_CONTAINS(m1, want[c]);
    DL_CHECK_MSG(step1 > 1 && step1 < 20000, "case %d: stopped at step %lld", c, (long long)step1);
    for (int nt = 2; nt <= 3; nt++) {
      stop_run(nt, v[c][0], v[c][1], &st, m, &step, &h);
      DL_CHECK_MSG(st == st1 && step == step1 && h == h1 && !strcmp(m, m1),
                   "case %d, %d threads: status %d step %lld hash %016llx '%s' vs 1 thread: %d %lld "
                   "%016llx '%s'", c, nt, (int)st, (long long)step, (unsigned long long)h, m, (int)st1,
                   (long long)step1, (unsigned long long)h1, m1);
    }
  }
}

static const struct {
  const char *name;
  void (*fn)(void);
} groups[] = {{"stop_threads", t_stop_threads},{"stiff", t_stiff},       {"soft", t_soft},         {"dt_near", t_dt_near},
              {"dt_edge", t_dt_edge},   {"dt_past", t_dt_past},   {"dT_large", t_dT_large},
              {"dT_small", t_dT_small}, {"mu0", t_mu0},           {"mu1", t_mu1},
              {"kt100", t_kt100},       {"ktkn", t_ktkn},         {"mono", t_mono},
              {"poly50", t_poly50},     {"tall", t_tall},         {"touching", t_touching},
              {"cellbound", t_cellbound}, {"corners", t_corners}, {"resting", t_resting},
              {"same_pos", t_same_pos}};

int main(int argc, char **argv) {
  const char *g = argc > 1 ? argv[1] : "all";
  int ran = 0;
  for (size_t k = 0; k < sizeof groups / sizeof groups[0]; k++)
    if (!strcmp(g, "all") || !strcmp(g, groups[k].name)) {
      hard_fail_before = dl_test_fail;
      groups[k].fn();
      ran++;
    }
  if (!ran) {
    fprintf(stderr, "test_hard: unknown group '%s'\n", g);
    return 2;
  }
  DL_TEST_MAIN_END();
}
