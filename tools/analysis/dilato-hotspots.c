/* dilato-hotspots — the most mobile grains per window of frames and their clustering (Fig. 5).
 * Windows [f, f + W] for f = skip, skip + W, …; hot: displacement over the window > factor ×
 * the mean over all grains; clustering: nearest-neighbour ratio against random grains and
 * largest connected cluster (docs/analysis.md). */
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
          "  --help           this text\n"
          "  --version        version and commit of this build\n"
          "Tables: hotspots_RUN.tsv (one line per window), hot_RUN.tsv (the hot grains).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct opts {
  const char *out;
  int plot;
  long window, samples, skip;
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
  double *p0 = NULL, *p1 = NULL, *disp = NULL;
  unsigned char *hot = NULL;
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
  if (!p0 || !p1 || !disp || !hot) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  if (!(fw = dl_tool_open(dir, nw, &err)) || !(fh = dl_tool_open(dir, nhn, &err))) goto fail;
  fprintf(fw, "window\tframe0\tframe1\tnhot\tmean_disp_d\tmean_hot_h_d\tnn_hot_d\tnn_random_d\t"
              "nn_random_sd_d\tnn_ratio\tnn_z\tlargest\tlargest_fraction\n");
  fprintf(fh, "window\tid\tx_d\ty_d\tdisp_d\n");
  long w = 0, measured = 0;
  for (long f = o->skip; f + o->window < F; f += o->window, w++) {
    if (dl_series_read_positions(s, f, p0, &err) != DL_OK) goto fail;
    if (dl_series_read_positions(s, f + o->window, p1, &err) != DL_OK) goto fail;
    long nhot;
    double mean;
    if (dl_hotspots_detect(p0, p1, n, o->factor, hot, disp, &nhot, &mean, &err) != DL_OK) goto fail;
    double hm = 0;
    for (long i = 0; i < n; i++)
      if (hot[i]) {
        hm += p0[2 * i + 1] / (double)nhot;
        fprintf(fh, "%ld\t%ld\t%.8g\t%.8g\t%.6g\n", w, i, p0[2 * i], p0[2 * i + 1], disp[i]);
      }
    struct dl_cluster_stats cs;
    struct dl_error e2 = {0};
    if (nhot >= 2 &&
        dl_hotspots_cluster(p0, n, hot, o->contact, o->samples, o->seed, &cs, &e2) == DL_OK &&
        ++measured)
      fprintf(fw, "%ld\t%ld\t%ld\t%ld\t%.6g\t%.6g\t%.6g\t%.6g\t%.4g\t%.4g\t%.3g\t%ld\t%.4g\n", w, f,
              f + o->window, nhot, mean, hm, cs.nn_hot, cs.nn_random, cs.nn_random_sd, cs.ratio,
              cs.z, cs.largest, cs.largest_fraction);
    else
      fprintf(fw, "%ld\t%ld\t%ld\t%ld\t%.6g\t%.6g\tnan\tnan\tnan\tnan\tnan\t%ld\tnan\n", w, f,
              f + o->window, nhot, mean, nhot ? hm : NAN, nhot);
  }
  dl_tool_close(fh, dir, nhn, &err);
  fh = NULL;
  if (dl_tool_close(fw, dir, nw, &err) != DL_OK) {
    fw = NULL;
    goto fail;
  }
  fw = NULL;
  if (o->plot) {
    const struct dl_series_params *p = dl_series_get_params(s);
    char body[4096], name[512];
    if (w > 0 && !measured && !exists_hot(dir, nhn)) {
      fprintf(stderr, "dilato-hotspots: %s: no hot grain in any window; no plot\n", path);
      rc = DL_TOOL_OK;
      goto fail;
    }
    snprintf(body, sizeof body,
             "set output 'hot_%s.png'\nset size ratio -1\nset xrange [0:%g]\n"
             "set xlabel 'x [d]'\nset ylabel 'y [d]'\nset cblabel 'window'\n"
             "set title '%s: hot grains (disp > %g x mean over %ld frames)'\n"
             "plot 'hot_%s.tsv' using 3:4:1 with points pt 7 ps 0.5 lc palette notitle\n"
             "set output 'hotspots_%s.png'\nset size noratio\nset autoscale\nset xlabel 'window'\n"
             "set ylabel 'hot grains'\nset y2label 'clustering'\nset y2tics\n"
             "plot 'hotspots_%s.tsv' using 1:4 with linespoints title 'hot grains'%s\n",
             run, p->width > 0 ? p->width : 30.0, run, o->factor, o->window, run, run, run,
             measured ? ", '' using 1:10 axes x1y2 with linespoints title 'nn ratio (<1 clustered)', "
                        "'' using 1:13 axes x1y2 with linespoints title 'largest cluster fraction'" : "");
    snprintf(name, sizeof name, "hotspots_%s", run);
    if (dl_tool_gnuplot(dir, name, body, &err) != DL_OK) goto fail;
  }
  rc = DL_TOOL_OK;
fail:
  if (fh) fclose(fh);
  if (fw) fclose(fw);
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-hotspots: %s\n", err.msg);
  free(p0), free(p1), free(disp), free(hot);
  dl_series_free(s);
  return rc;
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .window = 5, .samples = 20, .factor = 5, .contact = 1.2, .seed = 1};
  static const struct option lo[] = {{"out", 1, 0, 'o'},     {"no-plot", 0, 0, 'n'}, {"window", 1, 0, 'w'},
                                     {"factor", 1, 0, 'f'},  {"contact", 1, 0, 'c'}, {"samples", 1, 0, 'N'},
                                     {"seed", 1, 0, 'S'},    {"skip", 1, 0, 's'},    {"help", 0, 0, 'H'}, {"version", 0, 0, 'V'},
                                     {0, 0, 0, 0}};
  int c, li = 0;
  long seed = 1;
  while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
    int bad = 0;
    switch (c) {
      case 'o': o.out = optarg; break;
      case 'n': o.plot = 0; break;
      case 'w': bad = dl_tool_parse_long(optarg, &o.window) || o.window < 1; break;
      case 'f': bad = dl_tool_parse_double(optarg, &o.factor) || !(o.factor > 0); break;
      case 'c': bad = dl_tool_parse_double(optarg, &o.contact) || !(o.contact > 0); break;
      case 'N': bad = dl_tool_parse_long(optarg, &o.samples) || o.samples < 2; break;
      case 'S': bad = dl_tool_parse_long(optarg, &seed) || seed < 0; o.seed = (unsigned long)seed; break;
      case 's': bad = dl_tool_parse_long(optarg, &o.skip) || o.skip < 0; break;
      case 'H': usage(stdout); return DL_TOOL_OK;
      case 'V': dl_tool_version("dilato-hotspots", stdout); return DL_TOOL_OK;
      default: usage(stderr); return DL_TOOL_USAGE;
    }
    if (bad) {
      fprintf(stderr, "dilato-hotspots: bad value '%s' for --%s\n", optarg, lo[li].name);
      return DL_TOOL_USAGE;
    }
  }
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-hotspots", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  return rc;
}
