/* dilato-trajectory — the trajectory of chosen grains (Fig. 3c): by id, or every grain whose
 * height at the first frame used lies in a band. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

#define MAXID 256

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-trajectory [options] (--id N[,N...] | --height H) SERIES.h5 [...]\n"
          "Positions of chosen grains frame by frame.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --no-plot        write tables only\n"
          "  --id LIST        grain ids (comma-separated, at most %d)\n"
          "  --height H       grains whose height at the first frame used is in [H-W/2, H+W/2)\n"
          "  --band W         band width [d] (default 1)\n"
          "  --skip N         first frame used (default 0)\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Table: trajectory_RUN.tsv (id, frame, cycle, x, y, x-x0, y-y0 in d).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n", MAXID);
}

struct opts {
  const char *out;
  int plot, by_height, have_sel; /* have_sel: how many of --id, --height were given */
  double ids[MAXID], height, band;
  long nid, skip;
};

static int analyse(const char *path, const struct opts *o, const char *dir) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *pos = NULL, *cyc = NULL, *x0 = NULL, *tr = NULL;
  long *sel = NULL, nsel = 0;
  int rc = DL_TOOL_FAIL;
  FILE *f = NULL;
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(name, sizeof name, "trajectory_%s.tsv", run);
  if (dl_tool_open_series(path, o->skip + 1, &s, &err) != DL_OK) goto fail;
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s);
  pos = malloc((size_t)n * 2 * sizeof *pos);
  sel = malloc((size_t)n * sizeof *sel);
  x0 = malloc((size_t)n * 2 * sizeof *x0);
  if (!pos || !sel || !x0) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  if (dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK) goto fail;
  if (dl_series_read_positions(s, o->skip, pos, &err) != DL_OK) goto fail;
  if (o->by_height) {
    dl_select_band(pos, n, o->height - 0.5 * o->band, o->height + 0.5 * o->band, sel, &nsel);
    if (nsel == 0) {
      dl_error_set(&err, DL_ERR_ARG, "%s: no grain at height %g ± %g at frame %ld", path, o->height,
                   0.5 * o->band, o->skip);
      goto fail;
    }
  } else {
    for (long k = 0; k < o->nid; k++) {
      long id = (long)o->ids[k];
      if (id < 0 || id >= n || (double)id != o->ids[k]) {
        dl_error_set(&err, DL_ERR_ARG, "%s: grain id %g out of range 0..%ld", path, o->ids[k], n - 1);
        goto fail;
      }
      sel[nsel++] = id;
    }
  }
  for (long k = 0; k < nsel; k++) {
    x0[2 * k] = pos[2 * sel[k]];
    x0[2 * k + 1] = pos[2 * sel[k] + 1];
  }
  const long T = F - o->skip;
  tr = malloc((size_t)nsel * (size_t)T * 2 * sizeof *tr);
  if (!tr) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory (%ld grains x %ld frames)", path, nsel, T);
    goto fail;
  }
  for (long fr = o->skip; fr < F; fr++) { /* one read per frame */
    if (dl_series_read_positions(s, fr, pos, &err) != DL_OK) goto fail;
    for (long k = 0; k < nsel; k++) {
      tr[2 * ((size_t)k * (size_t)T + (size_t)(fr - o->skip))] = pos[2 * sel[k]];
      tr[2 * ((size_t)k * (size_t)T + (size_t)(fr - o->skip)) + 1] = pos[2 * sel[k] + 1];
    }
  }
  if (!(f = dl_tool_open(dir, name, &err))) goto fail;
  fprintf(f, "id\tframe\tcycle\tx_d\ty_d\tdx_d\tdy_d\n");
  for (long k = 0; k < nsel; k++) {
    for (long t = 0; t < T; t++) {
      const double *q = tr + 2 * ((size_t)k * (size_t)T + (size_t)t);
      fprintf(f, "%ld\t%ld\t%.0f\t%.10g\t%.10g\t%.6g\t%.6g\n", sel[k], t + o->skip,
              cyc[t + o->skip], q[0], q[1], q[0] - x0[2 * k], q[1] - x0[2 * k + 1]);
    }
    fprintf(f, "\n\n"); /* gnuplot block separator: one index per grain */
  }
  enum dl_status cs = dl_tool_close(f, dir, name, &err);
  f = NULL;
  if (cs != DL_OK) goto fail;
  fprintf(stderr, "dilato-trajectory: %s: %ld grain(s), frames %ld..%ld\n", path, nsel, o->skip, F - 1);
  if (o->plot) {
    /* equal scales on both axes, at most ~6 ticks per axis (the x range of a cage is
     * tiny and its default ticks overprinted), start and end marked */
    char body[4096];
    const struct dl_series_params *p = dl_series_get_params(s);
    long shown = nsel < 50 ? nsel : 50;
    char lc[64];
    if (shown > 12) snprintf(lc, sizeof lc, "lc palette frac k / %ld.0", shown - 1);
    else snprintf(lc, sizeof lc, "lt (k %% 12) + 1");
    snprintf(body, sizeof body,
             "dl_size = '800,800'\nload 'dilato.gp'\n"
             "set output 'trajectory_%s.png'\nset size ratio -1\nset xlabel 'x − x0 [d]'\n"
             "set ylabel 'y − y0 [d]'\nset format x '%%.2g'\nset format y '%%.2g'\n"
             "set key outside bottom center horizontal\nset bmargin 7\n"
             "set title 'ΔT = %g: %ld grain(s), frames %ld–%ld%s'\n"
             "stats 'trajectory_%s.tsv' using 6:7 nooutput\n"
             "dl_r = STATS_max_x - STATS_min_x\n"
             "dl_ry = STATS_max_y - STATS_min_y\n"
             "# as many x ticks as the (equal-scale) axis is wide: 1.5 to 5\n"
             "dl_n = dl_ry > 0 ? dl_r / dl_ry * 6 : 5\ndl_n = dl_n < 1.5 ? 1.5 : dl_n > 5 ? 5 : dl_n\n"
             "if (dl_r > 0) { dl_p = 10**floor(log10(dl_r / dl_n)); dl_m = dl_r / dl_n / dl_p; "
             "set xtics dl_p * (dl_m < 2 ? 2 : dl_m < 5 ? 5 : 10) }\n"
             "%s"
             "plot for [k=0:%ld] 'trajectory_%s.tsv' index k using 6:7 with lines %s notitle, "
             "'' using ($2 == %ld ? $6 : NaN):7 with points pt 7 ps 1 lc rgb 'black' title 'start', "
             "'' using ($2 == %ld ? $6 : NaN):7 with points pt 6 ps 1.2 lc rgb 'black' title 'end'\n",
             run, p->amplitude, nsel, o->skip, F - 1, nsel > 50 ? " (first 50 drawn)" : "", run,
             /* the 12 line colours for up to 12 grains; more would repeat them (20 grains: 8
              * pairs alike), so then one hue each from a rainbow palette, in grain order */
             shown > 12 ? "set palette model HSV defined (0 0 0.85 0.85, 1 0.85 0.85 0.85)\n"
                          "unset colorbox\n" : "",
             shown - 1, run, lc,
             o->skip, F - 1);
    snprintf(name, sizeof name, "trajectory_%s", run);
    if (dl_tool_gnuplot(dir, name, body, &err) != DL_OK) goto fail;
  }
  rc = DL_TOOL_OK;
fail:
  if (f) fclose(f);
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-trajectory: %s\n", err.msg);
  free(pos), free(sel), free(x0), free(cyc), free(tr);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  switch (c) {
    case 'i': o->have_sel++; return dl_tool_parse_list(arg, o->ids, MAXID, &o->nid);
    case 'z': o->by_height = 1; o->have_sel++; return dl_tool_parse_double(arg, &o->height);
    case 'w': return dl_tool_parse_double(arg, &o->band) || !(o->band > 0);
    case 's': return dl_tool_parse_long(arg, &o->skip) || o->skip < 0;
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .band = 1};
  static const struct option lo[] = {{"id", 1, 0, 'i'}, {"height", 1, 0, 'z'}, {"band", 1, 0, 'w'},
                                     {"skip", 1, 0, 's'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-trajectory", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  const int have_sel = o.have_sel;
  if (have_sel != 1 || optind >= argc) {
    fprintf(stderr, "dilato-trajectory: give exactly one of --id, --height and at least one series\n");
    usage(stderr);
    return DL_TOOL_USAGE;
  }
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-trajectory", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  return rc;
}
