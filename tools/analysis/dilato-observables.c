/* dilato-observables — the scalar observables of a snapshot series frame by frame (φ, the
 * kinetic energy, the coordination, the height, …, and the energy-budget channels when
 * the run stored them), as a table, and their medians and means over a window of cycles
 * chosen on the command line, one row per run: what a study reads to follow a run or to
 * compare runs, without reading the HDF5 file itself. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

/* Every scalar a series may hold, in table order; those a series lacks are left out of
 * its table (the first ones are always there since dilato 0.1). */
static const char *const names[] = {"cycle",        "phase",          "phi",
                                    "ke",           "coordination",   "height",
                                    "top_bound",    "energy_drive",   "energy_damping",
                                    "energy_tangential_pairs",        "energy_tangential_walls",
                                    "energy_drag",  "energy_kinetic", "energy_gravity",
                                    "energy_normal", "energy_spring_pairs", "energy_spring_walls",
                                    "energy_drive_tangential_pairs",  "energy_drive_tangential_walls"};
#define NNAMES ((int)(sizeof names / sizeof names[0]))

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-observables [options] SERIES.h5 [SERIES.h5 ...]\n"
          "The scalar observables of each series frame by frame, and their median and mean\n"
          "over a window of cycles.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --from C         first cycle of the window (default 0)\n"
          "  --to C           last cycle of the window (default: the last frame's)\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Tables: observables_RUN.tsv (frame, step, time and every scalar the series holds:\n"
          "cycle, phase, phi, ke, coordination, height, top_bound, and the energy_* channels\n"
          "of a run with output.energy_budget; docs/series.md), observables_summary.tsv (one\n"
          "row per run: the window, its frame count, then median and mean of each of phi,\n"
          "ke, coordination and height over the frames whose cycle is in the window).\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct opts {
  const char *out;
  long from, to;
  int have_to;
};

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median and mean of v[k] over the frames k with sel[k]; NaN when none. */
static void stats(const double *v, const int *sel, long F, double *tmp, double *med, double *mean) {
  long m = 0;
  double sum = 0.0;
  for (long k = 0; k < F; k++)
    if (sel[k]) {
      tmp[m++] = v[k];
      sum += v[k];
    }
  if (m == 0) {
    *med = *mean = NAN;
    return;
  }
  qsort(tmp, (size_t)m, sizeof *tmp, cmp_double);
  *med = m % 2 ? tmp[m / 2] : 0.5 * (tmp[m / 2 - 1] + tmp[m / 2]);
  *mean = sum / (double)m;
}

static int analyse(const char *path, const struct opts *o, const char *dir, FILE *summary) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *col[NNAMES] = {0}, *tmp = NULL;
  int *sel = NULL, rc = DL_TOOL_FAIL;
  FILE *f = NULL;
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(name, sizeof name, "observables_%s.tsv", run);
  if (dl_tool_open_series(path, 1, &s, &err) != DL_OK) goto fail;
  const long F = dl_series_nframes(s);
  /* cycle falls back to the frame index in a series without the observable */
  if (dl_tool_scalar(s, "cycle", 1, &col[0], &err) != DL_OK) goto fail;
  for (int q = 1; q < NNAMES; q++) {
    double *v = malloc((size_t)F * sizeof *v);
    if (!v) {
      dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
      goto fail;
    }
    struct dl_error e2 = {0};
    if (dl_series_read_scalar(s, names[q], v, &e2) == DL_OK)
      col[q] = v;
    else
      free(v); /* not in this series */
  }
  if (!(f = dl_tool_open(dir, name, &err))) goto fail;
  fprintf(f, "frame\tstep\ttime");
  for (int q = 0; q < NNAMES; q++)
    if (col[q]) fprintf(f, "\t%s", names[q]);
  fprintf(f, "\n");
  for (long k = 0; k < F; k++) {
    fprintf(f, "%ld\t%ld\t%.10g", k, dl_series_frame_step(s, k), dl_series_frame_time(s, k));
    for (int q = 0; q < NNAMES; q++)
      if (col[q]) fprintf(f, q == 0 ? "\t%.0f" : "\t%.10g", col[q][k]);
    fprintf(f, "\n");
  }
  enum dl_status cs = dl_tool_close(f, dir, name, &err);
  f = NULL;
  if (cs != DL_OK) goto fail;
  /* the window */
  sel = calloc((size_t)F, sizeof *sel);
  tmp = malloc((size_t)F * sizeof *tmp);
  if (!sel || !tmp) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  const long to = o->have_to ? o->to : (long)col[0][F - 1];
  long nsel = 0;
  for (long k = 0; k < F; k++) {
    sel[k] = col[0][k] >= (double)o->from && col[0][k] <= (double)to;
    nsel += sel[k];
  }
  if (nsel == 0) {
    dl_error_set(&err, DL_ERR_ARG, "%s: no frame with a cycle in [%ld, %ld] (the series has cycles %.0f to %.0f)",
                 path, o->from, to, col[0][0], col[0][F - 1]);
    goto fail;
  }
  fprintf(summary, "%s\t%ld\t%ld\t%ld", run, o->from, to, nsel);
  const int want[] = {2, 3, 4, 5}; /* phi, ke, coordination, height */
  for (int w = 0; w < 4; w++) {
    double med = NAN, mean = NAN;
    if (col[want[w]]) stats(col[want[w]], sel, F, tmp, &med, &mean);
    fprintf(summary, "\t%.10g\t%.10g", med, mean);
  }
  fprintf(summary, "\n");
  fprintf(stderr, "dilato-observables: %s: %ld frames, %ld in cycles %ld..%ld\n", path, F, nsel, o->from, to);
  rc = DL_TOOL_OK;
fail:
  if (f) fclose(f);
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-observables: %s\n", err.msg);
  for (int q = 0; q < NNAMES; q++) free(col[q]);
  free(sel);
  free(tmp);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  int bad = 1;
  const char *name = c == 'f' ? "from" : "to";
  if (c == 'f') bad = dl_tool_parse_long(arg, &o->from) || o->from < 0;
  if (c == 't') bad = dl_tool_parse_long(arg, &o->to) || o->to < 0, o->have_to = 1;
  if (!bad) return 0;
  fprintf(stderr, "dilato-observables: bad value '%s' for --%s (a cycle: an integer >= 0)\n", arg, name);
  return 2;
}

int main(int argc, char **argv) {
  struct opts o = {0};
  static const struct option lo[] = {{"from", 1, 0, 'f'}, {"to", 1, 0, 't'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-observables", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, NULL);
  if (pr >= 0) return pr;
  if (o.have_to && o.to < o.from) {
    fprintf(stderr, "dilato-observables: --to %ld is before --from %ld\n", o.to, o.from);
    return DL_TOOL_USAGE;
  }
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-observables", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  struct dl_error err = {0};
  FILE *summary = dl_tool_open(dir, "observables_summary.tsv", &err);
  if (!summary) {
    fprintf(stderr, "dilato-observables: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  fprintf(summary, "run\tfrom\tto\tframes\tphi_median\tphi_mean\tke_median\tke_mean\tcoordination_median\t"
                   "coordination_mean\theight_median\theight_mean\n");
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir, summary) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  if (dl_tool_close(summary, dir, "observables_summary.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-observables: %s\n", err.msg);
    rc = DL_TOOL_FAIL;
  }
  return rc;
}
