/* dilato-hotspots — the most mobile grains per window of frames and their clustering (Fig. 5).
 * Windows [f, f + W] for f = skip, skip + W, …; hot: displacement over the window > factor ×
 * the mean over all grains; clustering: nearest-neighbour ratio against random grains and
 * largest connected cluster (docs/analysis.md). Rattlers (at most one contact at the
 * window's first or last frame, contacts from positions and rest radii, and moving more
 * than 5 × their neighbours: rattlers.c) are set apart:
 * they do not enter the mean, are never hot, and those that moved more than FACTOR × the
 * mean are listed and drawn separately. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-hotspots [options] SERIES.h5 [SERIES.h5 ...]\n"
          "Grains moving more than FACTOR x the mean over windows of frames, and their clustering.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --no-plot        write tables only\n"
          "  --window W       frames per window (default 5)\n"
          "  --factor F       hot: displacement > F x mean (default 5)\n"
          "  --contact C      link distance of the cluster measure [d] (default 1.2)\n"
          "  --samples N      random draws of the nearest-neighbour reference (default 20)\n"
          "  --seed S         seed of those draws (default 1)\n"
          "  --skip N         first frame of the first window (default 0)\n"
          "  --keep-rattlers  do not set rattlers apart (rattler: <= 1 contact at the window's\n"
          "                   first or last frame, contacts from the stored positions and rest\n"
          "                   radii, walls included, and a displacement > %g x the mean of its\n"
          "                   neighbours within r_i + r_j + %g d)\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Tables: hotspots_RUN.tsv (one line per window), hot_RUN.tsv (the hot grains, class\n"
          "'hot', and the rattlers that moved as far, class 'rattler').\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n", DL_RATTLER_FACTOR, DL_RATTLER_SHELL);
}

struct opts {
  const char *out;
  int plot;
  long window, samples, skip;
  int keep_rattlers;
  double factor, contact;
  unsigned long seed;
};

/* 1 when the hot-grain table has a data line */
static int exists_hot(const char *dir, const char *name) {
  char path[DL_TOOL_PATH_MAX], line[256];
  if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path) return 0;
  FILE *f = fopen(path, "r");
  int n = 0;
  while (f && n < 2 && fgets(line, sizeof line, f)) n++;
  if (f) fclose(f);
  return n >= 2;
}

static int analyse(const char *path, const struct opts *o, const char *dir) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *p0 = NULL, *p1 = NULL, *disp = NULL, *cyc = NULL;
  unsigned char *hot = NULL, *ratt = NULL;
  int *nc0 = NULL, *nc1 = NULL;
  FILE *fw = NULL, *fh = NULL;
  int rc = DL_TOOL_FAIL;
  char run[256], nw[512], nhn[512];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(nw, sizeof nw, "hotspots_%s.tsv", run);
  snprintf(nhn, sizeof nhn, "hot_%s.tsv", run);
  if (dl_tool_open_series(path, o->skip + o->window + 1, &s, &err) != DL_OK) goto fail;
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s);
  p0 = malloc((size_t)n * 2 * sizeof *p0);
  p1 = malloc((size_t)n * 2 * sizeof *p1);
  disp = malloc((size_t)n * sizeof *disp);
  hot = malloc((size_t)n);
  ratt = calloc((size_t)n, 1);
  nc0 = malloc((size_t)n * sizeof *nc0);
  nc1 = malloc((size_t)n * sizeof *nc1);
  if (!p0 || !p1 || !disp || !hot || !ratt || !nc0 || !nc1) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  if (dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK) goto fail;
  if (!(fw = dl_tool_open(dir, nw, &err)) || !(fh = dl_tool_open(dir, nhn, &err))) goto fail;
  fprintf(fw, "window\tframe0\tframe1\tnhot\tmean_disp_d\tmean_hot_h_d\tnn_hot_d\tnn_random_d\t"
              "nn_random_sd_d\tnn_ratio\tnn_z\tlargest\tlargest_fraction\tcycle0\tnrattlers\t"
              "nhot_rattlers\tmean_hot_rattler_h_d\n");
  fprintf(fh, "window\tid\tx_d\ty_d\tdisp_d\tcycle0\tclass\tcontacts\n");
  const struct dl_series_params *prm = dl_series_get_params(s);
  const double *rad = dl_series_radii(s);
  long w = 0, measured = 0, rule_off = 0, tot_rh = 0;
  double ymax = 0;
  for (long f = o->skip; f + o->window < F; f += o->window, w++) {
    if (dl_series_read_positions(s, f, p0, &err) != DL_OK) goto fail;
    if (dl_series_read_positions(s, f + o->window, p1, &err) != DL_OK) goto fail;
    for (long i = 0; i < n; i++) ymax = fmax(ymax, p0[2 * i + 1]);
    long nratt = 0;
    if (!o->keep_rattlers && rad) {
      if (dl_contacts_count(p0, rad, n, prm->width, nc0, &err) != DL_OK ||
          dl_contacts_count(p1, rad, n, prm->width, nc1, &err) != DL_OK)
        goto fail;
      long loaded = 0;
      for (long i = 0; i < n; i++) {
        hot[i] = nc0[i] <= DL_RATTLER_MAX_CONTACTS || nc1[i] <= DL_RATTLER_MAX_CONTACTS;
        loaded += nc0[i] > DL_RATTLER_MAX_CONTACTS;
        double dx = p1[2 * i] - p0[2 * i], dy = p1[2 * i + 1] - p0[2 * i + 1];
        disp[i] = sqrt(dx * dx + dy * dy);
      }
      /* loose (<= 1 contact) and moving more than FACTOR x its neighbours */
      if (dl_rattlers_outliers(p0, rad, n, disp, DL_RATTLER_FACTOR, DL_RATTLER_SHELL, hot, ratt,
                               &err) != DL_OK)
        goto fail;
      for (long i = 0; i < n; i++) nratt += ratt[i];
      if (2 * loaded < n) { /* not a packing at rest: the rule means nothing here */
        if (!rule_off++)
          fprintf(stderr, "dilato-hotspots: %s: only %ld of %ld grains have >= 2 contacts at frame "
                          "%ld (positions and radii are not a packing at rest): rattlers not set "
                          "apart\n", path, loaded, n, f);
        memset(ratt, 0, (size_t)n);
        nratt = 0;
      }
    } else {
      for (long i = 0; i < n; i++) nc0[i] = -1;
    }
    long nhot;
    double mean;
    if (dl_hotspots_detect_masked(p0, p1, n, o->factor, ratt, hot, disp, &nhot, &mean, &err) != DL_OK)
      goto fail;
    double hm = 0, hr = 0;
    long nrh = 0;
    for (long i = 0; i < n; i++)
      if (hot[i] || (ratt[i] && disp[i] > o->factor * mean)) {
        int is_r = !hot[i];
        if (is_r) {
          nrh++;
          hr += p0[2 * i + 1];
        } else {
          hm += p0[2 * i + 1] / (double)nhot;
        }
        fprintf(fh, "%ld\t%ld\t%.8g\t%.8g\t%.6g\t%.0f\t%s\t%d\n", w, i, p0[2 * i], p0[2 * i + 1],
                disp[i], cyc[f], is_r ? "rattler" : "hot", nc0[i]);
      }
    tot_rh += nrh;
    struct dl_cluster_stats cs;
    struct dl_error e2 = {0};
    if (nhot >= 2 &&
        dl_hotspots_cluster(p0, n, hot, o->contact, o->samples, o->seed, &cs, &e2) == DL_OK &&
        ++measured)
      fprintf(fw, "%ld\t%ld\t%ld\t%ld\t%.6g\t%.6g\t%.6g\t%.6g\t%.4g\t%.4g\t%.3g\t%ld\t%.4g", w, f,
              f + o->window, nhot, mean, hm, cs.nn_hot, cs.nn_random, cs.nn_random_sd, cs.ratio,
              cs.z, cs.largest, cs.largest_fraction);
    else
      fprintf(fw, "%ld\t%ld\t%ld\t%ld\t%.6g\t%.6g\tnan\tnan\tnan\tnan\tnan\t%ld\tnan", w, f,
              f + o->window, nhot, mean, nhot ? hm : NAN, nhot);
    fprintf(fw, "\t%.0f\t%ld\t%ld\t%.6g\n", cyc[f], nratt, nrh, nrh ? hr / (double)nrh : NAN);
  }
  fprintf(stderr, "dilato-hotspots: %s: %ld window(s) of %ld frames; rattlers %s%s\n", path, w,
          o->window, o->keep_rattlers ? "kept among the grains (--keep-rattlers)"
                     : rule_off ? "not set apart (no packing)" : "set apart",
          !o->keep_rattlers && !rule_off && tot_rh ? " (some moved > FACTOR x mean: class 'rattler' in the hot table)" : "");
  dl_tool_close(fh, dir, nhn, &err);
  fh = NULL;
  if (dl_tool_close(fw, dir, nw, &err) != DL_OK) {
    fw = NULL;
    goto fail;
  }
  fw = NULL;
  if (o->plot) {
    char body[12288], name[512];
    if (w > 0 && !measured && !exists_hot(dir, nhn)) {
      fprintf(stderr, "dilato-hotspots: %s: no hot grain in any window; no plot\n", path);
      rc = DL_TOOL_OK;
      goto fail;
    }
    double c0 = cyc[o->skip], c1 = cyc[o->skip + (w > 0 ? w - 1 : 0) * o->window];
    char xt[64] = "set xtics autofreq"; /* a tick per window when there are few */
    const double Lw = prm->width > 0 ? prm->width : 30.0;
    double xstep = pow(10, floor(log10(Lw / 3))); /* about 3 x ticks across the width */
    {
      double m = Lw / 3 / xstep;
      xstep *= m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10;
    }
    if (xstep >= Lw) xstep = Lw / 2;
    if (w > 1 && w <= 12) snprintf(xt, sizeof xt, "set xtics %g", (c1 - c0) / (double)(w - 1));
    /* the hot grains' colour: with a few windows one key entry (and colour) per window, a
     * colour bar of cycles only for many; the key below the map, not above its title */
    char hotplot[2400], hotcb[256];
    const long wdisc = 8;
    if (w >= 1 && w <= wdisc) {
      int nn = 0;
      for (long k = 0; k < w && nn < (int)sizeof hotplot - 300; k++) {
        const double ck = cyc[o->skip + k * o->window];
        nn += snprintf(hotplot + nn, sizeof hotplot - (size_t)nn,
                       "%s'hot_%s.tsv' using (strcol(7) eq 'hot' && $1 == %ld ? $3 : NaN):4:(0.5) "
                       "with circles lt %ld fs solid 0.9 noborder title 'hot, window from cycle %.0f'",
                       k ? ", " : "", run, k, k + 1, ck);
      }
      snprintf(hotcb, sizeof hotcb, "unset colorbox\n");
    } else {
      snprintf(hotplot, sizeof hotplot,
               "'hot_%s.tsv' using (strcol(7) eq 'hot' ? $3 : NaN):4:(0.5):6 with circles lc palette "
               "fs solid 0.9 noborder title 'hot grains (colour: cycle)'", run);
      snprintf(hotcb, sizeof hotcb,
               "set colorbox user origin graph 1.15, graph 0.05 size graph 0.08, graph 0.5\n"
               "set cblabel 'cycle at the window start'\nset cbrange [%g:%g]\n", c0, c1 > c0 ? c1 : c0 + 1);
    }
    /* rattlers that moved as far: a curve at 0 in every window lies on the x axis and
     * reads as no curve; then the key says none */
    const char *rattcurve = tot_rh ? "'' using 14:16 with linespoints lt 11 title 'rattlers as mobile'"
                                   : "NaN with linespoints lt 11 title 'rattlers as mobile: none in any window'";
    snprintf(body, sizeof body,
             "dl_size = '700,900'\nload 'dilato.gp'\n"
             "set output 'hot_%s.png'\nset size ratio -1\nset xrange [0:%g]\nset yrange [0:%g]\n"
             "set xtics %g\n%s"
             "set xlabel 'x [d]'\nset ylabel 'h [d]'\n"
             "set key outside right top vertical Left reverse width -4 font ',9'\n"
             "set title \"ΔT = %g: hot grains\\n(displacement over %ld frames > %g × mean)\"\n"
             "plot %s, "
             "'hot_%s.tsv' using (strcol(7) eq 'rattler' ? $3 : NaN):4:(0.5) with circles lc rgb 'black' lw 1.5 "
             "title 'rattlers (≤ 1 contact) that moved as far'\n"
             "dl_size = '900,650'\nload 'dilato.gp'\n"
             "set output 'hotspots_%s.png'\nset size noratio\nset autoscale\nset xlabel 'cycle at the window start'\n"
             "%s\nset format x '%%.0f'\nset key outside bottom center horizontal\nset bmargin 7\nset yrange [0:*]\n"
             "set ylabel 'grains'\nset y2label 'clustering (ratio, fraction)'\nset y2tics\nset y2range [0:*]\n"
             "set title 'ΔT = %g: hot grains per window of %ld frames'\n"
             "plot 'hotspots_%s.tsv' using 14:4 with linespoints title 'hot grains', %s%s\n",
             run, Lw, ceil(ymax + 1), xstep, hotcb,
             prm->amplitude, o->window, o->factor, hotplot, run, run, xt, prm->amplitude,
             o->window, run, rattcurve,
             measured ? ", '' using 14:10 axes x1y2 with linespoints title 'nn ratio (< 1: clustered)', "
                        "'' using 14:13 axes x1y2 with linespoints title 'largest cluster fraction'" : "");
    snprintf(name, sizeof name, "hotspots_%s", run);
    if (dl_tool_gnuplot(dir, name, body, &err) != DL_OK) goto fail;
  }
  rc = DL_TOOL_OK;
fail:
  if (fh) fclose(fh);
  if (fw) fclose(fw);
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-hotspots: %s\n", err.msg);
  free(p0), free(p1), free(disp), free(hot), free(ratt), free(nc0), free(nc1), free(cyc);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  long seed;
  switch (c) {
    case 'w': return dl_tool_parse_long(arg, &o->window) || o->window < 1;
    case 'f': return dl_tool_parse_double(arg, &o->factor) || !(o->factor > 0);
    case 'c': return dl_tool_parse_double(arg, &o->contact) || !(o->contact > 0);
    case 'N': return dl_tool_parse_long(arg, &o->samples) || o->samples < 2;
    case 'S':
      if (dl_tool_parse_long(arg, &seed) || seed < 0) return 1;
      o->seed = (unsigned long)seed;
      return 0;
    case 's': return dl_tool_parse_long(arg, &o->skip) || o->skip < 0;
    case 'K': o->keep_rattlers = 1; return 0;
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .window = 5, .samples = 20, .factor = 5, .contact = 1.2, .seed = 1};
  static const struct option lo[] = {{"window", 1, 0, 'w'}, {"factor", 1, 0, 'f'}, {"contact", 1, 0, 'c'},
                                     {"samples", 1, 0, 'N'}, {"seed", 1, 0, 'S'}, {"skip", 1, 0, 's'},
                                     {"keep-rattlers", 0, 0, 'K'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-hotspots", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-hotspots", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  return rc;
}
