/* cmd_mobilisation.c — `dilato mobilisation SCENE.cfg`: how much of the friction the
 * dilation mobilises, and how reversible the motion is, per height, in a cycling state.
 *
 * The scene is normally a branch (grains.from = a run folder or checkpoint of a cycling
 * run, docs/scene.md): the state is loaded exactly as a run loads it and advanced in
 * memory over --cycles cycles. --samples times per cycle (at phases 1/K, 2/K, …, 1) the
 * library's dl_sim_mobilisation_profile gives, per slice, the loaded contacts, those at
 * their Coulomb cap (fully mobilised) and the mean |F_t|/(μ F_n), grain–grain and wall
 * contacts apart; per grain, the distance from its position at the cycle's start is
 * followed, so that each slice also gets the net displacement over a cycle and the
 * largest excursion within it (their ratio: how irreversible a cycle is). The state
 * advanced is the one a run of the same scene computes (the same dl_sim_advance, cut at
 * the sample steps, which changes no bit: tests/test_run.c). Nothing is written but
 *   OUT/mobilisation_samples.tsv  one row per sample and slice
 *   OUT/mobilisation_profile.tsv  one row per slice: means over all samples and cycles
 * and a summary on stdout. The source run is not touched. docs/analysis.md. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dilato/dilato.h"
#include "dilato/run.h"
#include "dilato/scene.h"
#include "dl_fs.h"

static const char *dl__mob_help =
    "usage: dilato mobilisation SCENE.cfg [--skip J] [--cycles N] [--samples K] [--slice H]\n"
    "                           [--threshold M] [--threads T] [--out DIR]\n"
    "\n"
    "Advances the scene's starting state (normally a branch: grains.from = a run folder\n"
    "or checkpoint at a cycle boundary) in memory for J cycles unmeasured (default 0: a\n"
    "branch that changes the amplitude starts with a transient), then N cycles (default 1)\n"
    "and, K times\n"
    "per cycle (default 20, at phases 1/K ... 1), measures per horizontal slice of H mean\n"
    "diameters (default 5) how close the contacts are to their Coulomb cap,\n"
    "m = |F_t| / (mu F_n); a contact with m >= M (default 0.999) is fully mobilised.\n"
    "Per slice it also gives the grains' net displacement over a cycle and their largest\n"
    "excursion within it (from the cycle's start, at the samples).\n"
    "Writes DIR/mobilisation_samples.tsv (per sample and slice) and\n"
    "DIR/mobilisation_profile.tsv (per slice, over all samples); DIR defaults to '.'.\n"
    "The scene's cycling.cycles must leave J + N cycles after the start. Nothing else is\n"
    "written; the source run is not touched.\n"
    "\n"
    "Exit status: 0 done, 1 error (message on stderr), 2 usage, 3 the state went unstable.\n";

static int dl__parse_long(const char *opt, const char *v, long lo, long hi, long *out) {
  char *e;
  errno = 0;
  long x = strtol(v, &e, 10);
  if (errno || *e || e == v || x < lo || x > hi) {
    fprintf(stderr, "dilato mobilisation: %s: '%s' is not an integer in [%ld, %ld]\n", opt, v, lo, hi);
    return -1;
  }
  *out = x;
  return 0;
}
static int dl__parse_double(const char *opt, const char *v, double lo, double hi, double *out) {
  char *e;
  errno = 0;
  double x = strtod(v, &e);
  if (errno || *e || e == v || !(x >= lo && x <= hi)) {
    fprintf(stderr, "dilato mobilisation: %s: '%s' is not a number in [%g, %g]\n", opt, v, lo, hi);
    return -1;
  }
  *out = x;
  return 0;
}

/* fopen of PATH.tmp; dl__close_table renames it over PATH when everything was written. */
static FILE *dl__open_table(const char *path, char *tmp, size_t n) {
  snprintf(tmp, n, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f) fprintf(stderr, "dilato mobilisation: %s: cannot create: %s\n", tmp, strerror(errno));
  return f;
}
static int dl__close_table(FILE *f, const char *tmp, const char *path) {
  int bad = ferror(f);
  if (fclose(f) != 0) bad = 1;
  if (bad || rename(tmp, path) != 0) {
    fprintf(stderr, "dilato mobilisation: %s: write error: %s\n", path, strerror(errno ? errno : EIO));
    remove(tmp);
    return -1;
  }
  return 0;
}

struct dl__mob_acc { /* per slice, over samples */
  double contacts, mob, ratio, wall_contacts, wall_mob, wall_ratio, frac_max;
  double net, excursion; /* Σ over grains and cycles of |r(end) − r(start)|, max_t |r(t) − r(start)| */
  long grain_cycles;
  double net_all; /* Σ over grains of |r(end of the N cycles) − r(start of the first)| */
  long grains;
};

/* What the observer of the in-memory run keeps between its calls. */
struct dl__mob {
  const struct dl_scene *S;
  const char *path;
  long c0, cycles, samples;
  double slice, threshold, dh, H0;
  long n, ns, nsamp;
  int started, finished, failed;
  struct dl__mob_acc *acc;
  struct dl_mobilisation *m;
  double *xy0, *xy, *xys, *exc, *per_cycle, *since;
  long *slice0;
  FILE *fs;
  char tmp_s[4200], tmp_p[4200], ps[4096], pp[4096];
};

/* The first measured cycle starts: the slices, from the column as it stands. */
static int dl__mob_start(struct dl__mob *M, const struct dl_sim *s) {
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  M->dh = M->slice * M->S->diameter;
  M->H0 = st.height;
  M->n = dl_sim_ngrains(s);
  /* slices up to well above the column: grains rise little while cycling */
  M->ns = (long)ceil((st.ymax + 10.0 * M->S->diameter) / M->dh);
  const size_t n = (size_t)M->n, ns = (size_t)M->ns, nc = (size_t)M->cycles;
  M->acc = calloc(ns, sizeof *M->acc);
  M->m = calloc(ns, sizeof *M->m);
  M->xy0 = malloc(2 * n * sizeof *M->xy0);
  M->xy = malloc(2 * n * sizeof *M->xy);
  M->xys = malloc(2 * n * sizeof *M->xys);
  M->exc = malloc(n * sizeof *M->exc);
  M->slice0 = malloc(n * sizeof *M->slice0);
  M->per_cycle = malloc(nc * sizeof *M->per_cycle);
  M->since = malloc(nc * sizeof *M->since);
  if (!M->acc || !M->m || !M->xy0 || !M->xy || !M->xys || !M->exc || !M->slice0 || !M->per_cycle || !M->since) {
    fprintf(stderr, "dilato mobilisation: out of memory\n");
    return -1;
  }
  dl_sim_get_positions(s, M->xys);
  M->started = 1;
  return 0;
}

/* A measured cycle begins at its phase 0. */
static void dl__mob_cycle_begin(struct dl__mob *M, const struct dl_sim *s) {
  dl_sim_get_positions(s, M->xy0);
  for (long g = 0; g < M->n; g++) {
    M->exc[g] = 0.0;
    M->slice0[g] = (long)floor(M->xy0[2 * g + 1] / M->dh);
  }
}

/* Sample q of K of the measured cycle cy (q = K: its end). */
static void dl__mob_sample(struct dl__mob *M, const struct dl_sim *s, long cy, long q) {
  const long n = M->n, ns = M->ns;
  dl_sim_get_positions(s, M->xy);
  for (long g = 0; g < n; g++) {
    double d = hypot(M->xy[2 * g] - M->xy0[2 * g], M->xy[2 * g + 1] - M->xy0[2 * g + 1]);
    if (d > M->exc[g]) M->exc[g] = d;
  }
  struct dl_mobilisation *m = M->m;
  dl_sim_mobilisation_profile(s, M->dh, ns, M->threshold, m);
  M->nsamp++;
  for (long k = 0; k < ns; k++) {
    if (m[k].contacts == 0 && m[k].wall_contacts == 0) continue;
    fprintf(M->fs, "%ld\t%.6f\t%g\t%g\t%ld\t%ld\t%.6g\t%ld\t%ld\t%.6g\n", M->c0 + cy,
            (double)q / (double)M->samples, k * M->slice, (k + 1) * M->slice, m[k].contacts, m[k].mobilised,
            m[k].contacts ? m[k].ratio_sum / (double)m[k].contacts : NAN, m[k].wall_contacts,
            m[k].wall_mobilised, m[k].wall_contacts ? m[k].wall_ratio_sum / (double)m[k].wall_contacts : NAN);
    struct dl__mob_acc *A = &M->acc[k];
    A->contacts += (double)m[k].contacts;
    A->mob += (double)m[k].mobilised;
    A->ratio += m[k].ratio_sum;
    A->wall_contacts += (double)m[k].wall_contacts;
    A->wall_mob += (double)m[k].wall_mobilised;
    A->wall_ratio += m[k].wall_ratio_sum;
    if (m[k].contacts) {
      double f = (double)m[k].mobilised / (double)m[k].contacts;
      if (f > A->frac_max) A->frac_max = f;
    }
  }
}

/* The end of measured cycle cy (its last sample holds the positions). One pass over the
 * grains: the cycle's net displacement and excursion (whole column and per slice of the
 * grain's height at the cycle's start), the distance from the first measured cycle's
 * start and, after the last cycle, that distance per slice of the grain's first height. */
static void dl__mob_cycle_end(struct dl__mob *M, long cy) {
  const int last = cy == M->cycles - 1;
  const double *xy = M->xy, *xy0 = M->xy0, *xys = M->xys;
  double cn = 0.0, ce = 0.0, ca = 0.0;
  for (long g = 0; g < M->n; g++) {
    const double net = hypot(xy[2 * g] - xy0[2 * g], xy[2 * g + 1] - xy0[2 * g + 1]);
    const double all = hypot(xy[2 * g] - xys[2 * g], xy[2 * g + 1] - xys[2 * g + 1]);
    cn += net;
    ce += M->exc[g];
    ca += all;
    long k = M->slice0[g];
    if (k >= 0 && k < M->ns) {
      M->acc[k].net += net;
      M->acc[k].excursion += M->exc[g];
      M->acc[k].grain_cycles++;
    }
    k = (long)floor(xys[2 * g + 1] / M->dh);
    if (last && k >= 0 && k < M->ns) {
      M->acc[k].net_all += all;
      M->acc[k].grains++;
    }
  }
  M->per_cycle[cy] = ce > 0 ? cn / ce : NAN;
  M->since[cy] = M->n > 0 ? ca / (double)M->n / M->S->diameter : NAN;
}

/* The observer (include/dilato/run.h): the cycles before c0 pass unmeasured; from c0 on,
 * the K samples of each cycle; it stops the run at the end of the last measured cycle. */
static int dl__mob_observe(void *user, const struct dl_run_event *ev) {
  struct dl__mob *M = user;
  if (M->failed || M->finished || !M->fs || ev->cycle < M->c0) return 0;
  const long cy = ev->cycle - M->c0; /* the measured cycle in progress (its end, at a boundary) */
  if (ev->kind == DL_RUN_EVENT_SAMPLE) {
    if (M->started && cy < M->cycles) dl__mob_sample(M, ev->sim, cy, ev->sample);
    return 0;
  }
  if (ev->kind != DL_RUN_EVENT_CYCLE) return 0;
  if (!M->started) {
    if (ev->cycle != M->c0) return 0;
    if (dl__mob_start(M, ev->sim)) {
      M->failed = 1;
      return 1;
    }
  } else {
    dl__mob_sample(M, ev->sim, cy - 1, M->samples); /* the end of the cycle before */
    dl__mob_cycle_end(M, cy - 1);
  }
  if (cy >= M->cycles) {
    M->finished = 1;
    return 1;
  }
  dl__mob_cycle_begin(M, ev->sim);
  return 0;
}

int dl_cli_mobilisation(int argc, char **argv) {
  long cycles = 1, samples = 20, threads = 1, skip = 0;
  double slice = 5.0, threshold = 0.999;
  const char *out = ".";
  static const struct option opts[] = {{"cycles", required_argument, 0, 'c'},
                                       {"skip", required_argument, 0, 'j'},
                                       {"samples", required_argument, 0, 'k'},
                                       {"slice", required_argument, 0, 's'},
                                       {"threshold", required_argument, 0, 'm'},
                                       {"threads", required_argument, 0, 't'},
                                       {"out", required_argument, 0, 'o'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "c:j:k:s:m:t:o:h", opts, NULL)) != -1) {
    switch (c) {
      case 'c': if (dl__parse_long("--cycles", optarg, 1, 100000, &cycles)) return DL_EXIT_USAGE; break;
      case 'j': if (dl__parse_long("--skip", optarg, 0, 100000, &skip)) return DL_EXIT_USAGE; break;
      case 'k': if (dl__parse_long("--samples", optarg, 1, 100000, &samples)) return DL_EXIT_USAGE; break;
      case 's': if (dl__parse_double("--slice", optarg, 1e-3, 1e6, &slice)) return DL_EXIT_USAGE; break;
      case 'm': if (dl__parse_double("--threshold", optarg, 0.0, 1.0, &threshold)) return DL_EXIT_USAGE; break;
      case 't': if (dl__parse_long("--threads", optarg, 1, 1024, &threads)) return DL_EXIT_USAGE; break;
      case 'o': out = optarg; break;
      case 'h': fputs(dl__mob_help, stdout); return DL_EXIT_OK;
      default: fputs(dl__mob_help, stderr); return DL_EXIT_USAGE;
    }
  }
  if (optind != argc - 1) {
    fprintf(stderr, "dilato mobilisation: expected one scene file\n\n%s", dl__mob_help);
    return DL_EXIT_USAGE;
  }
  const char *path = argv[optind];
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_load(path, &sc, &err) != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  /* the library's run loop, in memory (no folder: nothing written, the source untouched),
   * observed at the K phases of every cycle */
  struct dl__mob M = {0};
  M.samples = samples;
  M.slice = slice;
  M.threshold = threshold;
  M.cycles = cycles;
  M.path = path;
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = (int)threads;
  o.observe = dl__mob_observe;
  o.observe_samples = samples;
  o.user = &M;
  struct dl_run *run = NULL;
  if (dl_run_open(&sc, NULL, &o, &run, &err) != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    dl_scene_free(&sc);
    return DL_EXIT_FAIL;
  }
  dl_scene_free(&sc);
  const struct dl_sim *s = dl_run_sim(run);
  const struct dl_scene *S = dl_sim_scene(s);
  M.S = S;
  int rc = DL_EXIT_FAIL;
  FILE *fp = NULL;
  if (dl_sim_stage(s) != 2) {
    fprintf(stderr,
            "dilato mobilisation: %s: the state starts in stage '%s', not 'cycle': branch from a "
            "deposited or cycling run (grains.from = RUN_DIR)\n",
            path, dl_sim_stage_name(dl_sim_stage(s)));
    goto done;
  }
  if (dl_sim_phase(s) != 0.0) {
    fprintf(stderr,
            "dilato mobilisation: %s: the state starts at phase %.6f: branch from a checkpoint "
            "at a cycle boundary\n",
            path, dl_sim_phase(s));
    goto done;
  }
  const long cstart = dl_sim_cycle(s), c0 = cstart + skip;
  M.c0 = c0;
  if (S->cycles < c0 + cycles) {
    fprintf(stderr,
            "dilato mobilisation: %s: cycling.cycles: %ld leaves %ld cycle(s) after the start at "
            "cycle %ld; --skip %ld --cycles %ld needs at least %ld\n",
            path, S->cycles, S->cycles > cstart ? S->cycles - cstart : 0, cstart, skip, cycles,
            c0 + cycles);
    goto done;
  }
  if (dl__mkdir_p(out, &err) != DL_OK) {
    fprintf(stderr, "dilato mobilisation: %s\n", err.msg);
    goto done;
  }
  snprintf(M.ps, sizeof M.ps, "%s/mobilisation_samples.tsv", out);
  snprintf(M.pp, sizeof M.pp, "%s/mobilisation_profile.tsv", out);
  if (!(M.fs = dl__open_table(M.ps, M.tmp_s, sizeof M.tmp_s))) goto done;
  fprintf(M.fs,
          "# dilato mobilisation %s: %s; %ld cycle(s) from cycle %ld, %ld samples per cycle, "
          "slices of %g d; m = |F_t|/(mu F_n), mobilised at m >= %g\n",
          dl_version(), path, cycles, c0, samples, slice, threshold);
  fprintf(M.fs, "cycle\tphase\th_lo_d\th_hi_d\tcontacts\tmobilised\tratio_mean\twall_contacts\t"
                "wall_mobilised\twall_ratio_mean\n");
  enum dl_status a = dl_run_advance(run, 0, &err);
  if (M.failed) goto done;
  if (a != DL_OK && !(a == DL_INTERRUPTED && M.finished)) {
    fprintf(stderr, "dilato mobilisation: %s: %s\n", path, err.msg);
    rc = a == DL_ERR_UNSTABLE ? DL_EXIT_UNSTABLE : DL_EXIT_FAIL;
    goto done;
  }
  if (!M.finished) {
    fprintf(stderr, "dilato mobilisation: %s: the run ended before cycle %ld\n", path, c0 + cycles);
    goto done;
  }
  const long ns = M.ns, nsamp = M.nsamp;
  const double H0 = M.H0;
  struct dl__mob_acc *acc = M.acc;
  double *per_cycle = M.per_cycle, *since = M.since;
  const char *ps = M.ps, *pp = M.pp;
  int bad = dl__close_table(M.fs, M.tmp_s, M.ps);
  M.fs = NULL;
  if (bad) goto done;
  if (!(fp = dl__open_table(M.pp, M.tmp_p, sizeof M.tmp_p))) goto done;
  fprintf(fp,
          "# dilato mobilisation %s: %s; means over %ld samples (%ld cycle(s) from cycle %ld); column "
          "height H = %.3f d at the start; mobilised at m >= %g\n",
          dl_version(), path, nsamp, cycles, c0, H0 / S->diameter, threshold);
  fprintf(fp, "h_lo_d\th_hi_d\tdepth_mid_d\tcontacts_mean\tmobilised_fraction\tmobilised_fraction_max\t"
              "ratio_mean\twall_contacts_mean\twall_mobilised_fraction\twall_ratio_mean\tgrains\t"
              "net_displacement_d\texcursion_d\tirreversibility\tnet_displacement_all_d\n");
  for (long k = 0; k < ns; k++) {
    const struct dl__mob_acc *A = &acc[k];
    if (A->contacts == 0 && A->wall_contacts == 0 && A->grains == 0) continue;
    double mid = (k + 0.5) * slice;
    double gc = (double)A->grain_cycles;
    fprintf(fp, "%g\t%g\t%.3f\t%.3f\t%.6g\t%.6g\t%.6g\t%.3f\t%.6g\t%.6g\t%.3f\t%.6g\t%.6g\t%.6g\t%.6g\n", k * slice,
            (k + 1) * slice, H0 / S->diameter - mid, A->contacts / (double)nsamp,
            A->contacts ? A->mob / A->contacts : NAN, A->frac_max, A->contacts ? A->ratio / A->contacts : NAN,
            A->wall_contacts / (double)nsamp, A->wall_contacts ? A->wall_mob / A->wall_contacts : NAN,
            A->wall_contacts ? A->wall_ratio / A->wall_contacts : NAN, gc / (double)cycles,
            gc ? A->net / gc / S->diameter : NAN, gc ? A->excursion / gc / S->diameter : NAN,
            A->excursion > 0 ? A->net / A->excursion : NAN,
            A->grains ? A->net_all / (double)A->grains / S->diameter : NAN);
  }
  bad = dl__close_table(fp, M.tmp_p, M.pp);
  fp = NULL;
  if (bad) goto done;
  double tc = 0, tm = 0, wc = 0, wm = 0, tn = 0, te = 0;
  for (long k = 0; k < ns; k++) {
    tc += acc[k].contacts;
    tm += acc[k].mob;
    wc += acc[k].wall_contacts;
    wm += acc[k].wall_mob;
    tn += acc[k].net;
    te += acc[k].excursion;
  }
  printf("%s: %ld samples over %ld cycle(s) from cycle %ld; H = %.2f d\n", path, nsamp, cycles, c0,
         H0 / S->diameter);
  printf("  fully mobilised (m >= %g): %.4g of grain-grain contacts, %.4g of wall contacts\n", threshold,
         tc > 0 ? tm / tc : NAN, wc > 0 ? wm / wc : NAN);
  printf("  net displacement over a cycle / largest excursion within it = %.4g (whole column)\n",
         te > 0 ? tn / te : NAN);
  for (long cy = 0; cy < cycles; cy++)
    printf("    cycle %ld: %.4g; mean distance from the first measured cycle's start: %.4g d\n", c0 + cy + 1,
           per_cycle[cy], since[cy]);
  printf("  tables: %s, %s\n", ps, pp);
  rc = DL_EXIT_OK;
done:
  if (fp) {
    fclose(fp);
    remove(M.tmp_p);
  }
  if (M.fs) {
    fclose(M.fs);
    remove(M.tmp_s);
  }
  free(M.acc);
  free(M.m);
  free(M.xy0);
  free(M.xy);
  free(M.xys);
  free(M.exc);
  free(M.slice0);
  free(M.per_cycle);
  free(M.since);
  dl_run_close(run, NULL);
  return rc;
}
