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
  struct dl_sim *s = NULL;
  if (dl_sim_create(&sc, &s, &err) != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    dl_scene_free(&sc);
    return DL_EXIT_FAIL;
  }
  dl_scene_free(&sc);
  const struct dl_scene *S = dl_sim_scene(s);
  int rc = DL_EXIT_FAIL;
  struct dl__mob_acc *acc = NULL;
  struct dl_mobilisation *m = NULL;
  double *xy0 = NULL, *xy = NULL, *exc = NULL, *xys = NULL;
  long *slice0 = NULL;
  double *per_cycle = NULL, *since = NULL;
  FILE *fs = NULL, *fp = NULL;
  char tmp_s[4200], tmp_p[4200], ps[4096], pp[4096];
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
  dl_sim_set_threads(s, (int)threads);
  if (skip > 0 && dl_sim_advance(s, skip * S->steps_per_cycle, &err) != DL_OK) {
    fprintf(stderr, "dilato mobilisation: %s: %s\n", path, err.msg);
    rc = err.status == DL_ERR_UNSTABLE ? DL_EXIT_UNSTABLE : DL_EXIT_FAIL;
    goto done;
  }
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  const double dh = slice * S->diameter, H0 = st.height;
  const long n = dl_sim_ngrains(s);
  /* slices up to well above the column: grains rise little while cycling */
  const long ns = (long)ceil((st.ymax + 10.0 * S->diameter) / dh);
  acc = calloc((size_t)ns, sizeof *acc);
  m = calloc((size_t)ns, sizeof *m);
  xy0 = malloc(2 * (size_t)n * sizeof *xy0);
  xy = malloc(2 * (size_t)n * sizeof *xy);
  xys = malloc(2 * (size_t)n * sizeof *xys);
  exc = malloc((size_t)n * sizeof *exc);
  slice0 = malloc((size_t)n * sizeof *slice0);
  per_cycle = malloc((size_t)cycles * sizeof *per_cycle);
  since = malloc((size_t)cycles * sizeof *since);
  if (!acc || !m || !xy0 || !xy || !xys || !exc || !slice0 || !per_cycle || !since) {
    fprintf(stderr, "dilato mobilisation: out of memory\n");
    goto done;
  }
  snprintf(ps, sizeof ps, "%s/mobilisation_samples.tsv", out);
  snprintf(pp, sizeof pp, "%s/mobilisation_profile.tsv", out);
  if (!(fs = dl__open_table(ps, tmp_s, sizeof tmp_s))) goto done;
  fprintf(fs,
          "# dilato mobilisation %s: %s; %ld cycle(s) from cycle %ld, %ld samples per cycle, "
          "slices of %g d; m = |F_t|/(mu F_n), mobilised at m >= %g\n",
          dl_version(), path, cycles, c0, samples, slice, threshold);
  fprintf(fs, "cycle\tphase\th_lo_d\th_hi_d\tcontacts\tmobilised\tratio_mean\twall_contacts\t"
              "wall_mobilised\twall_ratio_mean\n");
  const int64_t P = S->steps_per_cycle, step0 = dl_sim_step(s);
  long nsamp = 0;
  dl_sim_get_positions(s, xys);
  for (long cy = 0; cy < cycles; cy++) {
    dl_sim_get_positions(s, xy0);
    for (long g = 0; g < n; g++) {
      exc[g] = 0.0;
      slice0[g] = (long)floor(xy0[2 * g + 1] / dh);
    }
    for (long q = 1; q <= samples; q++) {
      int64_t target = step0 + cy * P + (int64_t)((double)P * (double)q / (double)samples);
      if (q == samples) target = step0 + (cy + 1) * P;
      int64_t todo = target - dl_sim_step(s);
      if (todo > 0) {
        enum dl_status a = dl_sim_advance(s, todo, &err);
        if (a != DL_OK) {
          fprintf(stderr, "dilato mobilisation: %s: %s\n", path, err.msg);
          rc = a == DL_ERR_UNSTABLE ? DL_EXIT_UNSTABLE : DL_EXIT_FAIL;
          goto done;
        }
      }
      dl_sim_get_positions(s, xy);
      for (long g = 0; g < n; g++) {
        double d = hypot(xy[2 * g] - xy0[2 * g], xy[2 * g + 1] - xy0[2 * g + 1]);
        if (d > exc[g]) exc[g] = d;
      }
      dl_sim_mobilisation_profile(s, dh, ns, threshold, m);
      nsamp++;
      for (long k = 0; k < ns; k++) {
        if (m[k].contacts == 0 && m[k].wall_contacts == 0) continue;
        fprintf(fs, "%ld\t%.6f\t%g\t%g\t%ld\t%ld\t%.6g\t%ld\t%ld\t%.6g\n", c0 + cy,
                (double)q / (double)samples, k * slice, (k + 1) * slice, m[k].contacts, m[k].mobilised,
                m[k].contacts ? m[k].ratio_sum / (double)m[k].contacts : NAN, m[k].wall_contacts,
                m[k].wall_mobilised,
                m[k].wall_contacts ? m[k].wall_ratio_sum / (double)m[k].wall_contacts : NAN);
        acc[k].contacts += (double)m[k].contacts;
        acc[k].mob += (double)m[k].mobilised;
        acc[k].ratio += m[k].ratio_sum;
        acc[k].wall_contacts += (double)m[k].wall_contacts;
        acc[k].wall_mob += (double)m[k].wall_mobilised;
        acc[k].wall_ratio += m[k].wall_ratio_sum;
        if (m[k].contacts) {
          double f = (double)m[k].mobilised / (double)m[k].contacts;
          if (f > acc[k].frac_max) acc[k].frac_max = f;
        }
      }
    }
    /* the last sample is the cycle's end: xy holds it. One pass over the grains: the
     * cycle's net displacement and excursion (whole column and per slice of the grain's
     * height at the cycle's start), the distance from the first measured cycle's start
     * and, after the last cycle, that distance per slice of the grain's first height */
    const int last = cy == cycles - 1;
    double cn = 0.0, ce = 0.0, ca = 0.0;
    for (long g = 0; g < n; g++) {
      const double net = hypot(xy[2 * g] - xy0[2 * g], xy[2 * g + 1] - xy0[2 * g + 1]);
      const double all = hypot(xy[2 * g] - xys[2 * g], xy[2 * g + 1] - xys[2 * g + 1]);
      cn += net;
      ce += exc[g];
      ca += all;
      long k = slice0[g];
      if (k >= 0 && k < ns) {
        acc[k].net += net;
        acc[k].excursion += exc[g];
        acc[k].grain_cycles++;
      }
      k = (long)floor(xys[2 * g + 1] / dh);
      if (last && k >= 0 && k < ns) {
        acc[k].net_all += all;
        acc[k].grains++;
      }
    }
    per_cycle[cy] = ce > 0 ? cn / ce : NAN;
    since[cy] = n > 0 ? ca / (double)n / S->diameter : NAN;
  }
  int bad = dl__close_table(fs, tmp_s, ps);
  fs = NULL;
  if (bad) goto done;
  if (!(fp = dl__open_table(pp, tmp_p, sizeof tmp_p))) goto done;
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
  bad = dl__close_table(fp, tmp_p, pp);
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
  if (fs) {
    fclose(fs);
    remove(tmp_s);
  }
  if (fp) {
    fclose(fp);
    remove(tmp_p);
  }
  free(acc);
  free(m);
  free(xy0);
  free(xy);
  free(xys);
  free(exc);
  free(slice0);
  free(per_cycle);
  free(since);
  dl_sim_free(s);
  return rc;
}
