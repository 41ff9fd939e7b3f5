/* test_contacts.c — the contact network of the series (output.contacts; src/contacts.c,
 * the /contacts group of src/series.c, docs/series.md "Contacts"), on a column of 120
 * grains rained in, relaxed and branched (grains.from) into cycles at ΔT = 5e-3, where
 * contacts slide, under both slip rules:
 *   * the forces balance: at states inside and at the end of a cycle, for every grain,
 *     the contact forces on it (both ends of every pair, the walls) plus gravity equal the
 *     force the integrator used (F of the state) and r·ft sums to its torque, to
 *     round-off; the pairs are exactly the force pass's contacts (its count); every fn,
 *     ft is the projection of (fx, fy) on n, t of the documented conventions, every
 *     contact point lies where documented, sliding flags |ft| at the cap; the floor and
 *     both side walls carry contacts and some contacts slide; and the check itself
 *     fails when one contact is left out or one ft has the wrong sign;
 *   * the run loop (dl_run): the series of a run with the option holds those contacts
 *     (the last frame balances against the final checkpoint's forces), the same bytes at
 *     1 and 2 threads; a run without it has the same state and positions and no
 *     /contacts (DL_ERR_NOTFOUND naming output.contacts); a run stopped mid-cycle and
 *     resumed, also with the option then switched off, writes the straight run's contacts;
 *   * the series layer: contacts round-trip, frames with 0 contacts, refusals of bad
 *     input (naming the problem), dl_series_reopen cutting the flat datasets, a frame
 *     whose contacts are not all stored not counted (and not resumed from), an
 *     inconsistent range or row refused with DL_ERR_SERIES, older series (the 0.1.0
 *     fixture) without contacts.
 * Usage: test_contacts (in a scratch folder; DILATO_SOURCE_DIR: the fixtures). */
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "contacts.h"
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
#define S 400 /* steps per cycle of the branches */

static char g_start[4096]; /* the deposited packing at the start of cycle 0 */

static void parse(const char *text, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_parse(text, "contacts.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "test_contacts: %s\n", err.msg);
    exit(99);
  }
}

/* Rain in, relax, stop at the first step of cycling and save that state. */
static void make_start(void) {
  struct dl_scene sc;
  parse(EFFECTS "grains = { count = 120; seed = 42; };\n"
                "deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; batch = 60; relax_steps = 2000; };\n"
                "cycling = { amplitude = 5e-3; steps_per_cycle = 500; cycles = 4; };\n",
        &sc);
  struct dl_sim *s = pu_create(&sc);
  for (int it = 0; it < 1000 && dl_sim_stage(s) != DL_STAGE_CYCLE; it++) {
    int64_t k = dl_sim_steps_to_cycle_end(s);
    if (pu_advance(s, k > 0 && k < 5000 ? k : 5000)) break;
  }
  DL_CHECK(dl_sim_stage(s) == DL_STAGE_CYCLE && dl_sim_phase(s) == 0.0);
  char cwd[2048];
  DL_CHECK(getcwd(cwd, sizeof cwd) != NULL);
  mkdir("contacts_test", 0777);
  snprintf(g_start, sizeof g_start, "%s/contacts_test/start.h5", cwd);
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_checkpoint_write(s, g_start, 0, &err) == DL_OK, "%s", err.msg);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* The branch of the start state: rule slip, output.contacts = on, `out` more output keys. */
static void branch_scene(const char *slip, int on, const char *out, struct dl_scene *sc) {
  char text[8192];
  snprintf(text, sizeof text,
           EFFECTS "grains = { count = 120; seed = 42; from = \"%s\"; };\n"
                   "contact = { slip = \"%s\"; };\n"
                   "cycling = { amplitude = 5e-3; steps_per_cycle = %d; cycles = 3; };\n"
                   "output = { contacts = %s; %s };\n",
           g_start, slip, S, on ? "true" : "false", out ? out : "");
  parse(text, sc);
}

/* ------------------------------------------------------------------ the balance */

/* The contact forces and torques on every grain of s against the integrator's F − gravity
 * and τ, per grain id, to tol relative to the sum of the magnitudes involved; plus the
 * geometry and sign conventions of every contact. Returns the number of failures (printed
 * when verbose); *worst: the largest relative force mismatch. */
static long check_network(const struct dl_sim *s, const struct dl_series_contact *c, long m, int verbose,
                          double *worst) {
  const long n = s->state.n;
  const double L = s->scene.width, g = s->scene.gravity;
  double *sum = calloc((size_t)(4 * n + 1), sizeof *sum), *mag = calloc((size_t)(2 * n + 1), sizeof *mag);
  double *xy = malloc((size_t)(2 * n + 1) * sizeof *xy), *r = malloc((size_t)(n + 1) * sizeof *r);
  double *f = malloc((size_t)(2 * n + 1) * sizeof *f), *tq = malloc((size_t)(n + 1) * sizeof *tq);
  dl_sim_get_positions(s, xy);
  dl_sim_get_radii(s, r);
  dl_sim_get_forces(s, f);
  dl_sim_get_torques(s, tq);
  long bad = 0;
  *worst = 0.0;
#define BAD(...)                                                                                   \
  do {                                                                                             \
    if (verbose && bad < 8) fprintf(stderr, __VA_ARGS__);                                          \
    bad++;                                                                                         \
  } while (0)
  const double mu = s->scene.mu, muw = s->scene.wall_friction;
  for (long k = 0; k < m; k++) {
    const struct dl_series_contact *q = &c[k];
    const long i = (long)q->i, j = (long)q->j;
    /* n from the centre of i towards j (the wall), t = (−n_y, n_x) */
    double nx, ny, dist = 0.0, delta = 0.0;
    if (j >= 0) {
      const double dx = xy[2 * j] - xy[2 * i], dy = xy[2 * j + 1] - xy[2 * i + 1];
      dist = sqrt(dx * dx + dy * dy);
      nx = dx / dist;
      ny = dy / dist;
      delta = r[i] + r[j] - dist;
    } else {
      nx = j == DL_CONTACT_LEFT ? -1.0 : j == DL_CONTACT_RIGHT ? 1.0 : 0.0;
      ny = j == DL_CONTACT_FLOOR ? -1.0 : 0.0;
    }
    const double tx = -ny, ty = nx, fm = hypot(q->fx, q->fy) + 1e-300;
    if (fabs(q->fn - -(q->fx * nx + q->fy * ny)) > 1e-12 * fm || fabs(q->ft - (q->fx * tx + q->fy * ty)) > 1e-12 * fm)
      BAD("contact (%ld, %ld): fn %.17g ft %.17g are not the components of (%.17g, %.17g) on -n, t\n", i, j, q->fn,
          q->ft, q->fx, q->fy);
    /* the contact point */
    double ex, ey;
    if (j >= 0) {
      ex = xy[2 * i] + (r[i] - 0.5 * delta) * nx;
      ey = xy[2 * i + 1] + (r[i] - 0.5 * delta) * ny;
      if (!(delta > 0.0)) BAD("pair (%ld, %ld) listed without overlap (%.3g)\n", i, j, delta);
    } else {
      ex = j == DL_CONTACT_FLOOR ? xy[2 * i] : j == DL_CONTACT_LEFT ? 0.0 : L;
      ey = j == DL_CONTACT_FLOOR ? 0.0 : xy[2 * i + 1];
    }
    if (fabs(q->cx - ex) > 1e-12 || fabs(q->cy - ey) > 1e-12)
      BAD("contact (%ld, %ld): point (%.17g, %.17g), expected (%.17g, %.17g)\n", i, j, q->cx, q->cy, ex, ey);
    /* the Coulomb cap and the sliding flag */
    const double cap = (j >= 0 ? mu : muw) * fmax(q->fn, 0.0);
    if (fabs(q->ft) > cap * (1.0 + 1e-12) + 1e-300)
      BAD("contact (%ld, %ld): |ft| %.17g above the cap %.17g\n", i, j, fabs(q->ft), cap);
    if (q->sliding != (cap > 0.0 && fabs(q->ft) >= cap * (1.0 - 1e-12)))
      BAD("contact (%ld, %ld): sliding %d with |ft|/cap = %.17g\n", i, j, (int)q->sliding, fabs(q->ft) / cap);
    /* force and torque on i; on j (a pair) the opposite force and r_j ft */
    sum[4 * i] += q->fx;
    sum[4 * i + 1] += q->fy;
    sum[4 * i + 2] += r[i] * q->ft;
    mag[2 * i] += fm;
    mag[2 * i + 1] += r[i] * fabs(q->ft);
    if (j >= 0) {
      sum[4 * j] -= q->fx;
      sum[4 * j + 1] -= q->fy;
      sum[4 * j + 2] += r[j] * q->ft;
      mag[2 * j] += fm;
      mag[2 * j + 1] += r[j] * fabs(q->ft);
    }
  }
  for (long k = 0; k < n; k++) {
    const long slot = (long)s->derived.slot[k];
    const double mg = s->state.m[slot] * g, scale = mag[2 * k] + mg;
    const double ex = f[2 * k] - sum[4 * k], ey = f[2 * k + 1] - (sum[4 * k + 1] - mg);
    const double et = tq[k] - sum[4 * k + 2];
    const double rel = fmax(fabs(ex), fabs(ey)) / scale;
    if (rel > *worst) *worst = rel;
    if (rel > 1e-11)
      BAD("grain %ld: F = (%.17g, %.17g), contacts + gravity (%.17g, %.17g): off by %.3g of %.3g\n", k, f[2 * k],
          f[2 * k + 1], sum[4 * k], sum[4 * k + 1] - mg, fmax(fabs(ex), fabs(ey)), scale);
    if (fabs(et) > 1e-11 * (mag[2 * k + 1] + 1e-300) && fabs(et) > 1e-14)
      BAD("grain %ld: torque %.17g, contacts %.17g\n", k, tq[k], sum[4 * k + 2]);
  }
#undef BAD
  free(sum);
  free(mag);
  free(xy);
  free(r);
  free(f);
  free(tq);
  return bad;
}

static void counts(const struct dl_series_contact *c, long m, long *pairs, long *walls /* [3] */, long *slide) {
  *pairs = *slide = 0;
  walls[0] = walls[1] = walls[2] = 0;
  for (long k = 0; k < m; k++) {
    if (c[k].j >= 0) (*pairs)++;
    else walls[-1 - c[k].j]++;
    *slide += c[k].sliding;
  }
}

/* At 8 states of the second cycle (phases 1/8 … 1), both rules: the network balances,
 * is sorted, counts the force pass's pairs; s is not changed by taking it. */
static void test_balance(const char *slip) {
  struct dl_scene sc;
  branch_scene(slip, 1, NULL, &sc);
  struct dl_sim *s = pu_create(&sc);
  DL_CHECK(pu_advance(s, S) == 0);
  long tot_walls[3] = {0, 0, 0}, tot_slide = 0, tot_pairs = 0;
  double worst = 0.0;
  for (int q = 1; q <= 8; q++) {
    DL_CHECK(pu_advance(s, S / 8) == 0);
    const uint64_t d0 = dl_sim_state_digest(s, 0);
    struct dl_series_contact *c = NULL;
    long m = 0;
    struct dl_error err = {0};
    DL_CHECK_MSG(dl__sim_contacts(s, &c, &m, &err) == DL_OK, "%s", err.msg);
    if (!c) continue;
    DL_CHECK_MSG(dl_sim_state_digest(s, 0) == d0, "%s: taking the network changed the state", slip);
    double w;
    const long bad = check_network(s, c, m, 1, &w);
    DL_CHECK_MSG(bad == 0, "%s, phase %d/8: %ld failures", slip, q, bad);
    if (w > worst) worst = w;
    long pairs, walls[3], slide;
    counts(c, m, &pairs, walls, &slide);
    DL_CHECK_MSG(pairs == s->state.ncontact, "%s: %ld pairs, the force pass counted %ld", slip, pairs,
                 s->state.ncontact);
    for (long k = 1; k < m; k++)
      DL_CHECK(c[k - 1].i < c[k].i || (c[k - 1].i == c[k].i && c[k - 1].j < c[k].j));
    for (int a = 0; a < 3; a++) tot_walls[a] += walls[a];
    tot_slide += slide;
    tot_pairs += pairs;
    /* the check can fail: one contact left out, one ft of the wrong sign */
    if (q == 4 && m > 2) {
      long big = 0, bigt = -1;
      for (long k = 0; k < m; k++) {
        if (fabs(c[k].fn) > fabs(c[big].fn)) big = k;
        if (c[k].j < 0 && (bigt < 0 || fabs(c[k].ft) > fabs(c[bigt].ft))) bigt = k;
      }
      struct dl_series_contact *d = malloc(sizeof *d * (size_t)m);
      memcpy(d, c, sizeof *d * (size_t)m);
      memmove(d + big, d + big + 1, sizeof *d * (size_t)(m - big - 1));
      DL_CHECK_MSG(check_network(s, d, m - 1, 0, &w) > 0, "%s: a missing contact is not seen", slip);
      memcpy(d, c, sizeof *d * (size_t)m);
      DL_CHECK(bigt >= 0 && fabs(d[bigt].ft) > 1e-6);
      if (bigt >= 0) {
        d[bigt].ft = -d[bigt].ft;
        DL_CHECK_MSG(check_network(s, d, m, 0, &w) > 0, "%s: a wrong ft sign is not seen", slip);
      }
      free(d);
    }
    free(c);
  }
  printf("%s: %ld pairs, floor %ld, left %ld, right %ld wall contacts, %ld sliding over 8 states; "
         "largest force mismatch %.2e of the forces on the grain\n",
         slip, tot_pairs, tot_walls[0], tot_walls[1], tot_walls[2], tot_slide, worst);
  DL_CHECK(tot_walls[0] > 0 && tot_walls[1] > 0 && tot_walls[2] > 0);
  DL_CHECK_MSG(tot_slide > 0, "%s: no contact slides at ΔT = 5e-3", slip);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

/* ------------------------------------------------------------------ the run loop */

static struct dl_run *open_run(const struct dl_scene *sc, const char *dir, int threads) {
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = threads;
  struct dl_run *R = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_run_open(sc, dir, &o, &R, &err) == DL_OK, "%s: %s", dir, err.msg);
  return R;
}

static void run_to_end(const struct dl_scene *sc, const char *dir, int threads) {
  struct dl_error err = {0};
  struct dl_run *R = open_run(sc, dir, threads);
  DL_CHECK_MSG(R && dl_run_advance(R, 0, &err) == DL_OK, "%s: %s", dir, err.msg);
  DL_CHECK(dl_run_close(R, &err) == DL_OK);
}

/* Every contact of every frame equal, field by field (the ids, the flag, the doubles'
 * bits); positions of every frame too. Returns 0 when the same, prints the first difference. */
static int series_differ(const char *pa, const char *pb, int contacts) {
  struct dl_series *a = NULL, *b = NULL;
  struct dl_error err = {0};
  if (dl_series_open(pa, &a, &err) || dl_series_open(pb, &b, &err)) {
    fprintf(stderr, "%s\n", err.msg);
    dl_series_free(a);
    return 1;
  }
  int bad = dl_series_nframes(a) != dl_series_nframes(b) || dl_series_nframes(a) < 1;
  const long n = dl_series_ngrains(a);
  double *xa = malloc(sizeof *xa * 2 * (size_t)n), *xb = malloc(sizeof *xb * 2 * (size_t)n);
  for (long f = 0; !bad && f < dl_series_nframes(a); f++) {
    bad = dl_series_read_positions(a, f, xa, &err) || dl_series_read_positions(b, f, xb, &err) ||
          memcmp(xa, xb, sizeof *xa * 2 * (size_t)n) != 0;
    if (bad) fprintf(stderr, "%s, %s: frame %ld: positions differ\n", pa, pb, f);
    if (bad || !contacts) continue;
    struct dl_series_contact *ca = NULL, *cb = NULL;
    long na = 0, nb = 0;
    bad = dl_series_read_contacts(a, f, &ca, &na, &err) || dl_series_read_contacts(b, f, &cb, &nb, &err) || na != nb;
    for (long k = 0; !bad && k < na; k++) {
      const struct dl_series_contact *x = &ca[k], *y = &cb[k];
      bad = x->i != y->i || x->j != y->j || x->sliding != y->sliding || memcmp(&x->fx, &y->fx, sizeof x->fx) ||
            memcmp(&x->fy, &y->fy, sizeof x->fy) || memcmp(&x->fn, &y->fn, sizeof x->fn) ||
            memcmp(&x->ft, &y->ft, sizeof x->ft) || memcmp(&x->cx, &y->cx, sizeof x->cx) ||
            memcmp(&x->cy, &y->cy, sizeof x->cy);
      if (bad) fprintf(stderr, "%s, %s: frame %ld, contact %ld differs\n", pa, pb, f, k);
    }
    if (bad && na != nb) fprintf(stderr, "%s, %s: frame %ld: %ld vs %ld contacts (%s)\n", pa, pb, f, na, nb, err.msg);
    free(ca);
    free(cb);
  }
  free(xa);
  free(xb);
  dl_series_free(a);
  dl_series_free(b);
  return bad;
}

static void test_run(void) {
  static const char *const OUT = "snapshot_subframes = 1; checkpoint_every = 0; checkpoint_minutes = 0; "
                                 "report_seconds = 1000;";
  struct dl_scene on, off;
  branch_scene("cut", 1, OUT, &on);
  branch_scene("cut", 0, OUT, &off);
  run_to_end(&on, "contacts_test/A", 1);
  run_to_end(&on, "contacts_test/A2", 2);
  run_to_end(&off, "contacts_test/C", 1);
  /* B: stopped in cycle 1 (a checkpoint), resumed; B2: the same, resumed with the option off */
  for (int k = 0; k < 2; k++) {
    const char *dir = k ? "contacts_test/B2" : "contacts_test/B";
    struct dl_error err = {0};
    struct dl_run *R = open_run(&on, dir, 1);
    DL_CHECK(R && dl_run_advance(R, S + 123, &err) == DL_OK);
    dl_run_request_stop(R, 0);
    DL_CHECK(dl_run_advance(R, 0, &err) == DL_INTERRUPTED);
    DL_CHECK(dl_run_close(R, &err) == DL_OK);
    run_to_end(k ? &off : &on, dir, 2);
  }
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open("contacts_test/A/series.h5", &s, &err) == DL_OK, "%s", err.msg);
  if (s) {
    DL_CHECK(dl_series_has_contacts(s) == 1);
    const long nf = dl_series_nframes(s);
    DL_CHECK_MSG(nf == 7, "%ld frames (want 7: phase 0 and 1/2 of 3 cycles, and the last)", nf);
    long total = 0;
    for (long f = 0; f < nf; f++) {
      struct dl_series_contact *c = NULL;
      long m = -1;
      /* at phase 0 of these fast cycles (S = 400 steps) the shrunk grains have not
       * settled back yet: fewer contacts than at phase 1/2 */
      DL_CHECK_MSG(dl_series_read_contacts(s, f, &c, &m, &err) == DL_OK && m > 10, "frame %ld: %ld contacts", f, m);
      printf("%s%ld", f ? " " : "run: contacts per frame ", m);
      total += m;
      free(c);
    }
    /* the last frame against the final checkpoint's state (the same step) */
    char ck[4096];
    struct dl_sim *fin = NULL;
    DL_CHECK(dl_checkpoint_latest_for("contacts_test/A/restart", &on, ck, sizeof ck, NULL, 0, &err) == DL_OK);
    DL_CHECK_MSG(dl_checkpoint_load(ck, &on, &fin, NULL, &err) == DL_OK, "%s", err.msg);
    struct dl_series_contact *c = NULL;
    long m = 0;
    DL_CHECK(dl_series_read_contacts(s, nf - 1, &c, &m, &err) == DL_OK);
    if (fin && c) {
      DL_CHECK(dl_series_frame_step(s, nf - 1) == dl_sim_step(fin));
      double w;
      DL_CHECK_MSG(check_network(fin, c, m, 1, &w) == 0, "the series' last frame does not balance the final state");
      printf("\nrun: %ld frames, %ld contacts; last frame against the final checkpoint: mismatch %.2e\n", nf, total, w);
    }
    free(c);
    /* out of range, NULL arguments */
    DL_CHECK(dl_series_read_contacts(s, nf, &c, &m, &err) == DL_ERR_ARG && strstr(err.msg, "out of range"));
    DL_CHECK(dl_series_read_contacts(s, 0, NULL, &m, &err) == DL_ERR_ARG);
    dl_sim_free(fin);
    dl_series_free(s);
  }
  DL_CHECK_MSG(series_differ("contacts_test/A/series.h5", "contacts_test/A2/series.h5", 1) == 0,
               "1 and 2 threads: the contacts differ");
  DL_CHECK_MSG(series_differ("contacts_test/A/series.h5", "contacts_test/B/series.h5", 1) == 0,
               "stopped and resumed: the contacts differ");
  DL_CHECK_MSG(series_differ("contacts_test/A/series.h5", "contacts_test/B2/series.h5", 1) == 0,
               "resumed with output.contacts = false: the series did not go on with its contacts");
  DL_CHECK_MSG(series_differ("contacts_test/A/series.h5", "contacts_test/C/series.h5", 0) == 0,
               "the option changed the positions");
  /* read-only: the final states of A (with) and C (without) are one state */
  struct dl_sim *a = NULL, *cc = NULL;
  char ck[4096];
  DL_CHECK(dl_checkpoint_latest_for("contacts_test/A/restart", &on, ck, sizeof ck, NULL, 0, &err) == DL_OK &&
           dl_checkpoint_load(ck, &on, &a, NULL, &err) == DL_OK);
  DL_CHECK(dl_checkpoint_latest_for("contacts_test/C/restart", &off, ck, sizeof ck, NULL, 0, &err) == DL_OK &&
           dl_checkpoint_load(ck, &off, &cc, NULL, &err) == DL_OK);
  DL_CHECK_MSG(a && cc && dl_sim_state_digest(a, 0) == dl_sim_state_digest(cc, 0),
               "output.contacts changed the trajectory");
  dl_sim_free(a);
  dl_sim_free(cc);
  DL_CHECK(dl_series_open("contacts_test/C/series.h5", &s, &err) == DL_OK);
  if (s) {
    struct dl_series_contact *c = NULL;
    long m = 0;
    DL_CHECK(dl_series_has_contacts(s) == 0);
    DL_CHECK(dl_series_read_contacts(s, 0, &c, &m, &err) == DL_ERR_NOTFOUND && strstr(err.msg, "output.contacts"));
    dl_series_free(s);
  }
  /* without the option, not a byte: no /contacts group in the file */
  hid_t f = H5Fopen("contacts_test/C/series.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
  DL_CHECK(f >= 0 && H5Lexists(f, "/contacts", H5P_DEFAULT) == 0);
  if (f >= 0) H5Fclose(f);
  dl_scene_free(&on);
  dl_scene_free(&off);
}

/* ------------------------------------------------------------------ the series layer */

static struct dl_series_contact ct(int64_t i, int64_t j, double v, int sl) {
  struct dl_series_contact c;
  memset(&c, 0, sizeof c);
  c.i = i;
  c.j = j;
  c.fx = v;
  c.fy = -2 * v;
  c.fn = 3 * v;
  c.ft = -v / 7;
  c.cx = v + 0.5;
  c.cy = v + 0.25;
  c.sliding = sl;
  return c;
}

/* frame k of the synthetic series: k+1 contacts, none for k = 1 */
static long frame_contacts(long k, struct dl_series_contact *c) {
  if (k == 1) return 0;
  long m = 0;
  c[m++] = ct(0, DL_CONTACT_RIGHT, 10 * k + 1, 0);
  c[m++] = ct(0, 3, 10 * k + 2, 1);
  for (long q = 2; q <= k; q++) c[m++] = ct(q - 1, DL_CONTACT_FLOOR, 10 * k + q + 1, (int)(q & 1));
  return m;
}

static int same(const struct dl_series_contact *a, const struct dl_series_contact *b) {
  return a->i == b->i && a->j == b->j && a->fx == b->fx && a->fy == b->fy && a->fn == b->fn && a->ft == b->ft &&
         a->cx == b->cx && a->cy == b->cy && a->sliding == b->sliding;
}

static void check_frames(const char *path, long want, double tag) {
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  DL_CHECK_MSG(dl_series_nframes(s) == want, "%ld frames, want %ld", dl_series_nframes(s), want);
  for (long k = 0; k < dl_series_nframes(s); k++) {
    struct dl_series_contact e[16], *c = NULL;
    long m = -1, me = frame_contacts(k, e);
    for (long q = 0; q < me && k >= 2 && tag != 0; q++) e[q].fx += tag; /* frames written after a reopen */
    DL_CHECK_MSG(dl_series_read_contacts(s, k, &c, &m, &err) == DL_OK, "%s", err.msg);
    DL_CHECK_MSG(m == me, "frame %ld: %ld contacts, want %ld", k, m, me);
    for (long q = 0; c && q < m && q < me; q++) DL_CHECK_MSG(same(&c[q], &e[q]), "frame %ld contact %ld", k, q);
    free(c);
  }
  dl_series_free(s);
}

static void append(struct dl_series_writer *w, long k, double tag) {
  double pos[10] = {1, 1, 2, 1, 3, 1, 4, 1, 5, 1};
  struct dl_series_contact c[16];
  long m = frame_contacts(k, c);
  for (long q = 0; q < m; q++) c[q].fx += tag;
  struct dl_series_obs o = {.cycle = k, .contacts = c, .ncontacts = m};
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_append(w, 10 * (k + 1), 0.1 * (double)(k + 1), pos, NULL, &o, &err) == DL_OK, "%s", err.msg);
}

static void test_series(void) {
  const char *path = "contacts_test/syn.h5";
  const double r[5] = {0.5, 0.5, 0.5, 0.5, 0.5};
  struct dl_series_params p = {.n = 5, .width = 6, .dt = 0.01, .steps_per_cycle = 10, .scene_text = "x = 1;"};
  struct dl_series_writer *w = NULL;
  struct dl_error err = {0};
  remove(path);
  DL_CHECK(dl_series_create(path, &p, r, 0, &w, &err) == DL_OK);
  if (!w) return;
  DL_CHECK(dl_series_writer_contacts(w) == -1);
  for (long k = 0; k < 4; k++) append(w, k, 0);
  DL_CHECK(dl_series_writer_contacts(w) == 1);
  /* refusals: a frame without the network, unsorted, a bad id, a bad flag */
  double pos[10] = {0};
  struct dl_series_obs o = {.cycle = 9};
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG && strstr(err.msg, "every frame needs it"));
  struct dl_series_contact bad[2] = {ct(1, 2, 1, 0), ct(0, 4, 1, 0)};
  o.contacts = bad;
  o.ncontacts = 2;
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG && strstr(err.msg, "not sorted"));
  bad[1] = ct(1, 5, 1, 0);
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG && strstr(err.msg, "j = 5"));
  bad[1] = ct(1, -4, 1, 0);
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG && strstr(err.msg, "j = -4"));
  bad[1] = ct(1, 3, 1, 2);
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG && strstr(err.msg, "sliding = 2"));
  o.ncontacts = -1;
  DL_CHECK(dl_series_append(w, 100, 1.0, pos, NULL, &o, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_close(w, &err) == DL_OK);
  check_frames(path, 4, 0);
  /* units and the walls attribute, as docs/series.md says */
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  DL_CHECK(f >= 0 && H5Aexists_by_name(f, "/contacts/force", "unit", H5P_DEFAULT) > 0 &&
           H5Aexists_by_name(f, "/contacts/point", "unit", H5P_DEFAULT) > 0 &&
           H5Aexists_by_name(f, "/contacts", "walls", H5P_DEFAULT) > 0 &&
           H5Aexists_by_name(f, "/contacts/range/time", "unit", H5P_DEFAULT) > 0);
  if (f >= 0) H5Fclose(f);
  /* reopen at 2 frames: frames 2, 3 and their contacts are cut; new ones appended */
  DL_CHECK(dl_series_reopen(path, 2, &w, &err) == DL_OK);
  if (w) {
    DL_CHECK(dl_series_writer_contacts(w) == 1);
    for (long k = 2; k < 5; k++) append(w, k, 0.5);
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  check_frames(path, 5, 0.5);
  f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t d = f >= 0 ? H5Dopen2(f, "/contacts/fn", H5P_DEFAULT) : -1;
  hsize_t dims[1] = {0};
  if (d >= 0) {
    hid_t sp = H5Dget_space(d);
    H5Sget_simple_extent_dims(sp, dims, NULL);
    H5Sclose(sp);
  }
  DL_CHECK_MSG(dims[0] == 2 + 0 + 3 + 4 + 5, "%llu rows after the reopen, want 14", (unsigned long long)dims[0]);
  /* a frame whose contacts are not all there (the last row lost) is not complete */
  dims[0] -= 1;
  DL_CHECK(d >= 0 && H5Dset_extent(d, dims) >= 0);
  if (d >= 0) H5Dclose(d);
  if (f >= 0) H5Fclose(f);
  check_frames(path, 4, 0.5);
  DL_CHECK(dl_series_reopen(path, 5, &w, &err) == DL_ERR_SERIES && strstr(err.msg, "cannot resume at frame 5"));
  DL_CHECK(dl_series_reopen(path, 4, &w, &err) == DL_OK);
  if (w) {
    append(w, 4, 0.5);
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  check_frames(path, 5, 0.5);
  /* an inconsistent range, a bad row: DL_ERR_SERIES from the reader */
  f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  int64_t rg[2] = {1, 1}; /* frame 1: offset 1, not 2 (frame 2 still follows it) */
  hid_t rv = f >= 0 ? H5Dopen2(f, "/contacts/range/value", H5P_DEFAULT) : -1;
  hid_t fs = rv >= 0 ? H5Dget_space(rv) : -1;
  hsize_t st[2] = {1, 0}, cn[2] = {1, 2};
  hid_t ms = H5Screate_simple(2, cn, NULL);
  DL_CHECK(fs >= 0 && H5Sselect_hyperslab(fs, H5S_SELECT_SET, st, NULL, cn, NULL) >= 0 &&
           H5Dwrite(rv, H5T_NATIVE_INT64, ms, fs, H5P_DEFAULT, rg) >= 0);
  hid_t sd = f >= 0 ? H5Dopen2(f, "/contacts/sliding", H5P_DEFAULT) : -1;
  hid_t fs2 = sd >= 0 ? H5Dget_space(sd) : -1;
  hsize_t st1[1] = {3}, cn1[1] = {1};
  int8_t seven = 7;
  hid_t ms1 = H5Screate_simple(1, cn1, NULL);
  DL_CHECK(fs2 >= 0 && H5Sselect_hyperslab(fs2, H5S_SELECT_SET, st1, NULL, cn1, NULL) >= 0 &&
           H5Dwrite(sd, H5T_NATIVE_INT8, ms1, fs2, H5P_DEFAULT, &seven) >= 0); /* row 3: frame 2 */
  H5Sclose(ms);
  H5Sclose(ms1);
  if (fs >= 0) H5Sclose(fs);
  if (fs2 >= 0) H5Sclose(fs2);
  if (rv >= 0) H5Dclose(rv);
  if (sd >= 0) H5Dclose(sd);
  if (f >= 0) H5Fclose(f);
  struct dl_series *s = NULL;
  DL_CHECK(dl_series_open(path, &s, &err) == DL_OK);
  if (s) {
    struct dl_series_contact *c = NULL;
    long m = 0;
    DL_CHECK(dl_series_read_contacts(s, 0, &c, &m, &err) == DL_OK && m == 2);
    free(c);
    c = NULL;
    DL_CHECK(dl_series_read_contacts(s, 1, &c, &m, &err) == DL_ERR_SERIES && strstr(err.msg, "frame 1: offset 1") && !c);
    DL_CHECK(dl_series_read_contacts(s, 2, &c, &m, &err) == DL_ERR_SERIES && strstr(err.msg, "sliding = 7") && !c);
    dl_series_free(s);
  }
  /* a series without the network: DL_ERR_NOTFOUND, and no contacts later */
  remove("contacts_test/plain.h5");
  DL_CHECK(dl_series_create("contacts_test/plain.h5", &p, r, 0, &w, &err) == DL_OK);
  if (w) {
    struct dl_series_obs o0 = {.cycle = 0};
    DL_CHECK(dl_series_append(w, 1, 0.01, pos, NULL, &o0, &err) == DL_OK);
    DL_CHECK(dl_series_writer_contacts(w) == 0);
    struct dl_series_contact one = ct(0, 1, 1, 0);
    o0.contacts = &one;
    o0.ncontacts = 1;
    DL_CHECK(dl_series_append(w, 2, 0.02, pos, NULL, &o0, &err) == DL_ERR_ARG &&
             strstr(err.msg, "has none from its first frame"));
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  /* the 0.1.0 fixture: no contacts, read as before */
  const char *src = getenv("DILATO_SOURCE_DIR");
  char fx[4096];
  snprintf(fx, sizeof fx, "%s/tests/series/v0.1.0.h5", src ? src : "../..");
  DL_CHECK_MSG(dl_series_open(fx, &s, &err) == DL_OK, "%s", err.msg);
  if (s) {
    struct dl_series_contact *c = NULL;
    long m = 0;
    DL_CHECK(dl_series_nframes(s) > 0 && dl_series_has_contacts(s) == 0);
    DL_CHECK(dl_series_read_contacts(s, 0, &c, &m, &err) == DL_ERR_NOTFOUND);
    dl_series_free(s);
  }
}

int main(void) {
  DL_CHECK(system("rm -rf contacts_test") == 0); /* a scratch folder of its own */
  make_start();
  test_balance("cut");
  test_balance("never");
  test_run();
  test_series();
  DL_TEST_MAIN_END();
}
