/* dilato-compaction — global dynamics of Fig. 1 across runs: φ(n) − φ0, Δφ after n cycles,
 * jumps vs continuous, ΔT_c from each run's parameters, and Δφ/Δφ_p vs ΔT/ΔT_c. */
#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-compaction [options] SERIES.h5|compaction_RUN.tsv ...\n"
          "Packing fraction vs cycles, compaction regime, dphi/dphi_p vs dT/dT_c across runs.\n"
          "dphi_p (per material family: k_n, k_t, mu, slip rule and k_t scaling) is the mean\n"
          "dphi of the family's lowest amplitudes; when it is not above SIG x its noise (noise\n"
          "of a run's dphi: standard deviation of the per-cycle increments x sqrt(cycles)) the\n"
          "tool says so and divides by SIG x that noise instead, so the plotted dphi/ref is a\n"
          "lower bound of |dphi/dphi_p| (docs/analysis.md).\n"
          "  --out DIR          output folder (default: folder of the first series)\n"
          "  --no-plot          write tables only\n"
          "  --cycles N         dphi after N cycles from the first frame (default: last frame)\n"
          "  Regime (docs/analysis.md 1): a step is an increment > STEP-K x the median\n"
          "  |increment| of the WINDOW cycles on each side (itself left out); jumps when the\n"
          "  steps carry >= S of the positive increase, continuous below C, undecided between;\n"
          "  none when the increase is not above a random walk of K x the per-cycle noise.\n"
          "  --step-k F         (default 10)\n"
          "  --step-window N    (default 10)\n"
          "  --jump-threshold S (default 0.5)\n"
          "  --continuous-threshold C (default 0.25)\n"
          "  --top-frac F       share of increments whose share top_share is reported\n"
          "                     (default 0.05; it decides nothing)\n"
          "  --noise-k K        njumps counts increments > median + K x noise; the K of\n"
          "                     'none' (default 5)\n"
          "  --sig SIG          dphi_p is resolved when > SIG x its noise (default 3)\n"
          "  --low-factor X     dphi_p = mean dphi of runs with dT/dT_c <= X x the smallest\n"
          "                     (default 1.5)\n"
          "  -h, --help         this text\n"
          "  -V, --version      version and commit of this build\n"
          "An input compaction_RUN.tsv (a table of an earlier analysis, series elsewhere)\n"
          "joins as the run RUN: phi per cycle from it, its parameters from the\n"
          "compaction_summary.tsv of its folder; everything is recomputed as for a series.\n"
          "Tables: compaction_RUN.tsv, compaction_summary.tsv; with two runs of one experiment\n"
          "compaction_ensemble.tsv: the runs of a family (k_n, k_t, mu, the slip rule and the\n"
          "k_t scaling) at one amplitude and cycle count are packings of one experiment: mean,\n"
          "sd, standard error of dphi, of log10 dphi and of the last quarter's compaction;\n"
          "compaction_distance.tsv: two such ensembles at one amplitude apart in standard\n"
          "errors. With two families or more\n"
          "compaction_spread.tsv: each run's dphi against every other family's at the same\n"
          "dT/dT_c, and at the same dT (log-log interpolation between that family's runs).\n"
          "When a run's contact.kt_scaling is \"reff\", the tables end with a kt_scaling column\n"
          "(kt_scaling_a, kt_scaling_b in compaction_distance.tsv); without such a run they have\n"
          "none.\n"
          "Frames are taken as cycles\n"
          "(the 'cycle' observable labels them when stored).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct run {
  char name[256];
  double amp, dtc, x, phi0, dphi, dphi_err, norm;
  double late; /* φ(N) − φ(3N/4): the compaction of the last quarter */
  long ncyc;
  struct dl_jumps j;
  double kn, kt, mu;
  int never; /* the slip rule "never" (contact.slip of the run's scene), else "cut" */
  int reff;  /* the k_t scaling "reff" (contact.kt_scaling), else "constant" */
};

/* Does a scene text set `key` (contact.slip: "slip") to `value` ("\"never\"") outside
 * comments (libconfig: '#' and '//' lines; the branch provenance lines are comments that
 * may name it)? */
static int scene_sets(const char *t, const char *key, const char *value) {
  const size_t lk = strlen(key), lv = strlen(value);
  for (const char *l = t; l && *l;) {
    const char *e = strchr(l, '\n');
    const char *p = l;
    while (p < (e ? e : l + strlen(l)) && (*p == ' ' || *p == '\t')) p++;
    if (*p != '#' && strncmp(p, "//", 2)) {
      for (const char *q = p; (q = strstr(q, key)) && (!e || q < e); q += lk) {
        if (q > l && (isalnum((unsigned char)q[-1]) || q[-1] == '_')) continue;
        const char *r = q + lk;
        while (*r == ' ' || *r == '\t') r++;
        if (*r != '=' && *r != ':') continue;
        r++;
        while (*r == ' ' || *r == '\t') r++;
        if (!strncmp(r, value, lv)) return 1;
      }
    }
    l = e ? e + 1 : NULL;
  }
  return 0;
}
static int scene_slip_never(const char *t) { return scene_sets(t, "slip", "\"never\""); }
static int scene_kt_reff(const char *t) { return scene_sets(t, "kt_scaling", "\"reff\""); }

/* Does any run have the k_t scaling "reff"? (Then the tables carry a kt_scaling column.) */
static int any_reff(const struct run *runs, long n) {
  for (long i = 0; i < n; i++)
    if (runs[i].reff) return 1;
  return 0;
}
static const char *kt_name(const struct run *r) { return r->reff ? "reff" : "constant"; }

/* Below this ΔT/ΔT_c a family's lowest run is taken as the low-amplitude limit of Fig. 1c
 * (the paper's lowest points are at about 0.05-0.1); from it on the tool says it is not. */
#define DL_LOW_LIMIT 0.5
/* Two runs whose ΔT/ΔT_c differ by at most this factor minus 1 are compared as they are. */
#define DL_SAME_X 0.05

/* The collapse of Fig. 1c measured without Δφ_p: for every run and every other family,
 * that family's Δφ at the run's ΔT/ΔT_c (dl_compaction_at) and the ratio, and the same at
 * the run's ΔT (does ΔT_c collapse the families better than the bare amplitude?); then
 * the spreads on stderr. Written whether or not there is any overlap (a header only, and a message). */
static enum dl_status spread_table(const char *dir, const struct run *runs, const long *fam, long n,
                                   long nfam, struct dl_error *err) {
  double *fx = malloc((size_t)n * sizeof *fx), *fa = malloc((size_t)n * sizeof *fa);
  double *fd = malloc((size_t)n * sizeof *fd);
  FILE *f = fx && fa && fd ? dl_tool_open(dir, "compaction_spread.tsv", err) : NULL;
  if (!f) {
    free(fx), free(fa), free(fd);
    return fx && fa && fd ? err->status : dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  }
  fprintf(f, "run\tfamily\tkn\tkt\tmu\tamplitude\tdT_over_dTc\tdphi\tother_family\tother_kn\t"
             "other_kt\tother_mu\tother_dphi_at_x\tratio\tlog10_ratio\tother_dphi_at_dT\t"
             "ratio_at_dT\tlog10_ratio_at_dT\n");
  /* [0]: at equal ΔT/ΔT_c (the paper's claim), [1]: at equal ΔT (the alternative) */
  long k[2] = {0, 0};
  double lmax[2] = {0, 0}, rlo[2] = {INFINITY, INFINITY}, rhi[2] = {-INFINITY, -INFINITY};
  for (long g = 0; g < nfam; g++) {
    long m = 0, gi = -1;
    for (long i = 0; i < n; i++)
      if (fam[i] == g) {
        fx[m] = runs[i].x, fa[m] = runs[i].amp, fd[m] = runs[i].dphi, m++;
        gi = i;
      }
    for (long i = 0; i < n; i++) {
      if (fam[i] == g || !(runs[i].dphi > 0)) continue;
      double v[2] = {dl_compaction_at(fx, fd, m, runs[i].x, DL_SAME_X),
                     dl_compaction_at(fa, fd, m, runs[i].amp, DL_SAME_X)};
      if (!isfinite(v[0]) && !isfinite(v[1])) continue;
      double q[2];
      for (int b = 0; b < 2; b++) {
        q[b] = runs[i].dphi / v[b];
        if (!isfinite(v[b])) continue;
        k[b]++;
        lmax[b] = fmax(lmax[b], fabs(log10(q[b])));
        rlo[b] = fmin(rlo[b], q[b]), rhi[b] = fmax(rhi[b], q[b]);
      }
      fprintf(f, "%s\t%ld\t%g\t%g\t%g\t%g\t%.6g\t%.6g\t%ld\t%g\t%g\t%g\t%.6g\t%.6g\t%.4f\t%.6g\t%.6g\t%.4f\n",
              runs[i].name, fam[i], runs[i].kn, runs[i].kt, runs[i].mu, runs[i].amp, runs[i].x,
              runs[i].dphi, g, runs[gi].kn, runs[gi].kt, runs[gi].mu, v[0], q[0], log10(q[0]), v[1],
              q[1], log10(q[1]));
    }
  }
  free(fx), free(fa), free(fd);
  enum dl_status st = dl_tool_close(f, dir, "compaction_spread.tsv", err);
  if (st != DL_OK) return st;
  static const char *what[2] = {"dT/dT_c", "dT"};
  for (int b = 0; b < 2; b++)
    if (k[b])
      fprintf(stderr, "dilato-compaction: across families at equal %s: %ld comparison(s), dphi "
                      "ratio %.3g to %.3g (largest spread %.2f decades; compaction_spread.tsv)\n",
              what[b], k[b], rlo[b], rhi[b], lmax[b]);
    else
      fprintf(stderr, "dilato-compaction: across families at equal %s: no comparison (no family "
                      "compacts inside another's range of %s)\n", what[b], what[b]);
  return DL_OK;
}

/* Ensembles over packings: the runs of one family (law and slip rule) at one amplitude
 * and one cycle count are the same experiment on other packings. For every such group
 * of two runs or more, the statistics of Δφ and of the late compaction
 * (compaction_ensemble.tsv, dl_compaction_ensemble), and for every two ensembles at the
 * same amplitude their distance in standard errors (compaction_distance.tsv,
 * dl_compaction_distance): of Δφ, of log10 Δφ, of the late compaction. Nothing is
 * written when no group has two runs. */
static enum dl_status ensemble_tables(const char *dir, const struct run *runs, const long *fam, long n,
                                      struct dl_error *err) {
  long *grp = malloc((size_t)n * sizeof *grp), *lead = malloc((size_t)n * sizeof *lead), ng = 0;
  double *v = malloc((size_t)n * sizeof *v);
  struct dl_ensemble *ed = calloc((size_t)n, sizeof *ed), *el = calloc((size_t)n, sizeof *el);
  if (!grp || !lead || !v || !ed || !el) {
    free(grp), free(lead), free(v), free(ed), free(el);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  }
  for (long i = 0; i < n; i++) {
    grp[i] = -1;
    for (long j = 0; j < i; j++)
      if (fam[j] == fam[i] && runs[j].amp == runs[i].amp && runs[j].ncyc == runs[i].ncyc) {
        grp[i] = grp[j];
        break;
      }
    if (grp[i] < 0) lead[ng] = i, grp[i] = ng++;
  }
  long nens = 0;
  enum dl_status st = DL_OK;
  for (long g = 0; g < ng && st == DL_OK; g++) {
    long m = 0;
    for (long i = 0; i < n; i++)
      if (grp[i] == g) v[m++] = runs[i].dphi;
    if (m < 2) continue;
    st = dl_compaction_ensemble(v, m, &ed[g], err);
    m = 0;
    for (long i = 0; i < n; i++)
      if (grp[i] == g) v[m++] = runs[i].late;
    if (st == DL_OK) st = dl_compaction_ensemble(v, m, &el[g], err);
    nens++;
  }
  if (st != DL_OK || nens == 0) {
    free(grp), free(lead), free(v), free(ed), free(el);
    return st;
  }
  FILE *f = dl_tool_open(dir, "compaction_ensemble.tsv", err);
  if (!f) {
    free(grp), free(lead), free(v), free(ed), free(el);
    return err->status;
  }
  const int ktc = any_reff(runs, n);
  fprintf(f, "family\tkn\tkt\tmu\tslip\tamplitude\tdT_over_dTc\tn_cycles\truns\tdphi_mean\tdphi_sd\t"
             "dphi_se\tdphi_median\tdphi_min\tdphi_max\tlog10_dphi_mean\tlog10_dphi_sd\tlog10_dphi_se\t"
             "late_mean\tlate_sd\tlate_se\tmembers%s\n", ktc ? "\tkt_scaling" : "");
  for (long g = 0; g < ng; g++) {
    if (ed[g].n < 2) continue;
    const struct run *r = &runs[lead[g]];
    fprintf(f, "%ld\t%g\t%g\t%g\t%s\t%.10g\t%.6g\t%ld\t%ld\t%.6g\t%.3g\t%.3g\t%.6g\t%.6g\t%.6g\t%.5g\t%.3g\t"
               "%.3g\t%.6g\t%.3g\t%.3g\t",
            fam[lead[g]], r->kn, r->kt, r->mu, r->never ? "never" : "cut", r->amp, r->x, r->ncyc, ed[g].n,
            ed[g].mean, ed[g].sd, ed[g].se, ed[g].median, ed[g].min, ed[g].max, ed[g].lmean, ed[g].lsd, ed[g].lse,
            el[g].mean, el[g].sd, el[g].se);
    int first = 1;
    for (long i = 0; i < n; i++)
      if (grp[i] == g) fprintf(f, "%s%s", first ? "" : ",", runs[i].name), first = 0;
    if (ktc) fprintf(f, "\t%s", kt_name(r));
    fprintf(f, "\n");
  }
  st = dl_tool_close(f, dir, "compaction_ensemble.tsv", err);
  long nd = 0;
  if (st == DL_OK && nens > 1 && (f = dl_tool_open(dir, "compaction_distance.tsv", err))) {
    fprintf(f, "family_a\tslip_a\tfamily_b\tslip_b\tamplitude\tn_cycles\truns_a\truns_b\tdphi_a_minus_b\tse\tz\t"
               "log10_dphi_a_minus_b\tlog10_se\tlog10_z\tlate_a_minus_b\tlate_se\tlate_z%s\n",
            ktc ? "\tkt_scaling_a\tkt_scaling_b" : "");
    for (long a = 0; a < ng; a++)
      for (long b = a + 1; b < ng; b++) {
        const struct run *ra = &runs[lead[a]], *rb = &runs[lead[b]];
        if (ed[a].n < 2 || ed[b].n < 2 || ra->amp != rb->amp || ra->ncyc != rb->ncyc) continue;
        struct dl_ensemble_distance d, dl;
        dl_compaction_distance(&ed[a], &ed[b], &d);
        dl_compaction_distance(&el[a], &el[b], &dl);
        fprintf(f, "%ld\t%s\t%ld\t%s\t%.10g\t%ld\t%ld\t%ld\t%.6g\t%.3g\t%.3g\t%.5g\t%.3g\t%.3g\t%.6g\t%.3g\t%.3g",
                fam[lead[a]], ra->never ? "never" : "cut", fam[lead[b]], rb->never ? "never" : "cut", ra->amp,
                ra->ncyc, ed[a].n, ed[b].n, d.d, d.se, d.z, d.ld, d.lse, d.lz, dl.d, dl.se, dl.z);
        if (ktc) fprintf(f, "\t%s\t%s", kt_name(ra), kt_name(rb));
        fprintf(f, "\n");
        nd++;
      }
    st = dl_tool_close(f, dir, "compaction_distance.tsv", err);
  } else if (st == DL_OK && nens > 1) {
    st = err->status;
  }
  if (st == DL_OK && nens > 1)
    fprintf(stderr, "dilato-compaction: %ld ensemble(s) over packings (compaction_ensemble.tsv), %ld distance(s) "
                    "between them at equal amplitude (compaction_distance.tsv)\n", nens, nd);
  else if (st == DL_OK)
    fprintf(stderr, "dilato-compaction: 1 ensemble over packings (compaction_ensemble.tsv)\n");
  free(grp), free(lead), free(v), free(ed), free(el);
  return st;
}

/* ---- an earlier analysis as input ------------------------------------------------------
 * A compaction_RUN.tsv written by this tool holds φ at every cycle (10 digits), which is all
 * the per-run analysis needs; the run's parameters are in the compaction_summary.tsv of the
 * same folder. So runs whose series are on another machine (or were deleted) can join a
 * comparison of families: everything is recomputed from φ(n) as for a series. */

/* column index of name in a tab-separated header line (modified in place), or -1 */
static int tsv_col(char *hdr, const char *name) {
  int k = 0;
  char *save = NULL;
  for (char *t = strtok_r(hdr, "\t\r\n", &save); t; t = strtok_r(NULL, "\t\r\n", &save), k++)
    if (!strcmp(t, name)) return k;
  return -1;
}

/* field col of a tab-separated line as a finite number (line is not modified) */
static int tsv_num(const char *line, int col, double *v) {
  const char *p = line;
  for (int k = 0; k < col && p; k++) {
    p = strchr(p, '\t');
    if (p) p++;
  }
  if (!p) return -1;
  char *end;
  *v = strtod(p, &end);
  return end == p || (*end != '\t' && *end != '\n' && *end != '\r' && *end != 0) ? -1 : 0;
}

static int is_table(const char *path) {
  size_t L = strlen(path);
  return L > 4 && !strcmp(path + L - 4, ".tsv");
}

/* name: RUN of DIR/compaction_RUN.tsv; phi, cyc: malloc'd, *nf values */
static enum dl_status read_table_run(const char *path, struct run *r, double **phi, double **cyc,
                                     long *nf, char *summary, size_t ssize, struct dl_error *err) {
  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  static const char pre[] = "compaction_";
  size_t bl = strlen(base);
  if (strncmp(base, pre, sizeof pre - 1) || bl <= sizeof pre - 1 + 4)
    return dl_error_set(err, DL_ERR_ARG, "%s: a table input must be a compaction_RUN.tsv written by "
                        "dilato-compaction", path);
  snprintf(r->name, sizeof r->name, "%.*s", (int)(bl - (sizeof pre - 1) - 4), base + sizeof pre - 1);
  if (!strcmp(r->name, "summary") || !strcmp(r->name, "spread"))
    return dl_error_set(err, DL_ERR_ARG, "%s: give the per-run table compaction_RUN.tsv, not the %s",
                        path, base);
  int dl = (int)(base - path);
  if (snprintf(summary, ssize, "%.*scompaction_summary.tsv", dl, path) >= (int)ssize)
    return dl_error_set(err, DL_ERR_ARG, "%s: path too long", path);
  static char line[65536];
  /* the run's parameters */
  FILE *f = fopen(summary, "r");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot open %s, which holds its parameters: %s", path,
                              summary, strerror(errno));
  if (!fgets(line, sizeof line, f)) {
    fclose(f);
    return dl_error_set(err, DL_ERR_CSV, "%s: empty", summary);
  }
  static const char *need[] = {"run", "amplitude", "kn", "kt", "mu", "dTc"};
  int col[6];
  for (int q = 0; q < 6; q++) {
    char hdr[sizeof line];
    memcpy(hdr, line, sizeof hdr);
    if ((col[q] = tsv_col(hdr, need[q])) < 0) {
      fclose(f);
      return dl_error_set(err, DL_ERR_CSV, "%s: no column '%s' in its header", summary, need[q]);
    }
  }
  int slipcol, ktcol;
  {
    char hdr[sizeof line];
    memcpy(hdr, line, sizeof hdr);
    slipcol = tsv_col(hdr, "slip");
    memcpy(hdr, line, sizeof hdr);
    ktcol = tsv_col(hdr, "kt_scaling");
  }
  int found = 0;
  long ln = 1;
  while (!found && fgets(line, sizeof line, f)) {
    ln++;
    const char *p = line;
    for (int k = 0; k < col[0] && p; k++) {
      p = strchr(p, '\t');
      if (p) p++;
    }
    size_t nl = strlen(r->name);
    if (!p || strncmp(p, r->name, nl) || (p[nl] != '\t' && p[nl] != '\n')) continue;
    double v[5];
    for (int q = 1; q < 6; q++)
      if (tsv_num(line, col[q], &v[q - 1])) {
        fclose(f);
        return dl_error_set(err, DL_ERR_CSV, "%s:%ld: run %s: %s is not a number", summary, ln, r->name,
                            need[q]);
      }
    r->amp = v[0], r->kn = v[1], r->kt = v[2], r->mu = v[3], r->dtc = v[4];
    if (slipcol >= 0) { /* written since 0.3; before, every run was "cut" */
      const char *q = line;
      for (int k = 0; k < slipcol && q; k++) {
        q = strchr(q, '\t');
        if (q) q++;
      }
      r->never = q && !strncmp(q, "never", 5);
    }
    if (ktcol >= 0) { /* written when a run of that analysis was "reff"; else every run was "constant" */
      const char *q = line;
      for (int k = 0; k < ktcol && q; k++) {
        q = strchr(q, '\t');
        if (q) q++;
      }
      r->reff = q && !strncmp(q, "reff", 4);
    }
    found = 1;
  }
  fclose(f);
  if (!found) return dl_error_set(err, DL_ERR_CSV, "%s: no row for run %s (the table %s)", summary, r->name, path);
  if (!(r->dtc > 0) || !(r->amp >= 0))
    return dl_error_set(err, DL_ERR_CSV, "%s: run %s: dTc = %g, amplitude = %g", summary, r->name, r->dtc, r->amp);
  r->x = r->amp / r->dtc;
  /* φ per cycle */
  f = fopen(path, "r");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: %s", path, strerror(errno));
  int cc = -1, pc = -1;
  if (fgets(line, sizeof line, f)) {
    char hdr[sizeof line];
    memcpy(hdr, line, sizeof hdr);
    cc = tsv_col(hdr, "cycle");
    memcpy(hdr, line, sizeof hdr);
    pc = tsv_col(hdr, "phi");
  }
  if (cc < 0 || pc < 0) {
    fclose(f);
    return dl_error_set(err, DL_ERR_CSV, "%s: no 'cycle' and 'phi' columns in its header", path);
  }
  long cap = 1024, n = 0;
  double *ph = malloc((size_t)cap * sizeof *ph), *cy = malloc((size_t)cap * sizeof *cy);
  enum dl_status st = ph && cy ? DL_OK : dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  ln = 1;
  while (st == DL_OK && fgets(line, sizeof line, f)) {
    ln++;
    if (line[0] == '\n') continue;
    if (n == cap) {
      cap *= 2;
      double *a = realloc(ph, (size_t)cap * sizeof *a);
      if (a) ph = a;
      double *b = a ? realloc(cy, (size_t)cap * sizeof *b) : NULL;
      if (b) cy = b;
      if (!a || !b) {
        st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
        break;
      }
    }
    if (tsv_num(line, cc, &cy[n]) || tsv_num(line, pc, &ph[n]) || !isfinite(ph[n]))
      st = dl_error_set(err, DL_ERR_CSV, "%s:%ld: cycle or phi is not a number", path, ln);
    else if (n > 0 && !(cy[n] > cy[n - 1]))
      st = dl_error_set(err, DL_ERR_CSV, "%s:%ld: cycle %g does not follow %g", path, ln, cy[n], cy[n - 1]);
    n++;
  }
  fclose(f);
  if (st == DL_OK && n < 3) st = dl_error_set(err, DL_ERR_CSV, "%s: %ld cycle(s), at least 3 needed", path, n);
  if (st != DL_OK) {
    free(ph), free(cy);
    return st;
  }
  *phi = ph, *cyc = cy, *nf = n;
  return DL_OK;
}

/* the tool's own options */
struct cli_opts {
  long cycles;
  double low, sig;
  struct dl_jump_opts jo;
};

static int take(void *ctx, int c, const char *arg) {
  struct cli_opts *o = ctx;
  struct dl_jump_opts *jo = &o->jo;
  switch (c) {
    case 'c': return dl_tool_parse_long(arg, &o->cycles) || o->cycles < 2;
    case 't': return dl_tool_parse_double(arg, &jo->top_frac) || !(jo->top_frac > 0 && jo->top_frac <= 1);
    case 'j':
      return dl_tool_parse_double(arg, &jo->jump_threshold) || !(jo->jump_threshold > 0 && jo->jump_threshold <= 1);
    case 'k': return dl_tool_parse_double(arg, &jo->noise_k) || !(jo->noise_k >= 0);
    case 'K': return dl_tool_parse_double(arg, &jo->step_k) || !(jo->step_k > 1);
    case 'W': return dl_tool_parse_long(arg, &jo->step_window) || jo->step_window < 1;
    case 'C':
      return dl_tool_parse_double(arg, &jo->continuous_threshold) ||
             !(jo->continuous_threshold > 0 && jo->continuous_threshold <= 1);
    case 'l': return dl_tool_parse_double(arg, &o->low) || !(o->low >= 1);
    case 'g': return dl_tool_parse_double(arg, &o->sig) || !(o->sig > 0);
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct cli_opts co = {.cycles = -1, .low = 1.5, .sig = 3.0, .jo = dl_jump_opts_default()};
  static const struct option lo[] = {{"cycles", 1, 0, 'c'}, {"top-frac", 1, 0, 't'}, {"jump-threshold", 1, 0, 'j'},
                                     {"noise-k", 1, 0, 'k'}, {"low-factor", 1, 0, 'l'}, {"sig", 1, 0, 'g'},
                                     {"step-k", 1, 0, 'K'}, {"step-window", 1, 0, 'W'},
                                     {"continuous-threshold", 1, 0, 'C'}, {0, 0, 0, 0}};
  const char *out;
  int plot;
  const struct dl_tool_cli cli = {"dilato-compaction", usage, lo, take, &co};
  int pr = dl_tool_parse(&cli, argc, argv, &out, &plot);
  if (pr >= 0) return pr;
  const long cycles = co.cycles;
  const double low = co.low, sig = co.sig;
  const struct dl_jump_opts jo = co.jo;
  char dir[DL_TOOL_PATH_MAX];
  struct dl_error err = {0};
  int st0 = dl_tool_start("dilato-compaction", &argc, &argv, optind, out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  int rc = DL_TOOL_OK;
  long nr = argc - optind, ok = 0;
  struct run *runs = calloc((size_t)nr, sizeof *runs);
  if (!runs) return DL_TOOL_FAIL;
  static char plotphi[16384];
  for (long a = 0; a < nr; a++) {
    const char *path = argv[optind + a];
    struct dl_series *s = NULL;
    double *phi = NULL, *cyc = NULL;
    struct run *r = &runs[ok];
    long F = 0;
    char summary[DL_TOOL_PATH_MAX + 32];
    if (is_table(path)) {
      char *a1 = NULL, *a2 = NULL;
      if (read_table_run(path, r, &phi, &cyc, &F, summary, sizeof summary, &err) != DL_OK) {
        fprintf(stderr, "dilato-compaction: %s\n", err.msg);
        rc = DL_TOOL_FAIL;
        continue;
      }
      if ((a1 = realpath(summary, NULL)) && (a2 = realpath(dir, NULL)) &&
          !strncmp(a1, a2, strlen(a2)) && a1[strlen(a2)] == '/' && !strchr(a1 + strlen(a2) + 1, '/')) {
        fprintf(stderr, "dilato-compaction: %s: its parameters come from %s, which this analysis would "
                        "overwrite: give --out another folder\n", path, summary);
        free(a1), free(a2), free(phi), free(cyc);
        free(runs);
        return DL_TOOL_USAGE;
      }
      free(a1), free(a2);
    } else if (dl_tool_open_series(path, 3, &s, &err) != DL_OK ||
               dl_tool_scalar(s, "phi", 0, &phi, &err) != DL_OK ||
               dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
      free(phi);
      dl_series_free(s);
      continue;
    } else {
      const struct dl_series_params *p = dl_series_get_params(s);
      F = dl_series_nframes(s);
      dl_tool_run_name(path, r->name, sizeof r->name);
      r->amp = p->amplitude;
      r->kn = p->kn, r->kt = p->kt, r->mu = p->mu;
      r->never = p->scene_text ? scene_slip_never(p->scene_text) : 0;
      r->reff = p->scene_text ? scene_kt_reff(p->scene_text) : 0;
      r->dtc = dl_compaction_dtc(p->density, p->diameter, p->gravity, p->kn, p->kt, p->mu);
      r->x = r->amp / r->dtc;
    }
    long last = F - 1;
    if (cycles > 0) {
      if (cycles > F - 1) {
        fprintf(stderr, "dilato-compaction: %s: --cycles %ld but only %ld cycle(s) stored\n", path,
                cycles, F - 1);
        rc = DL_TOOL_FAIL;
        free(phi), free(cyc);
        dl_series_free(s);
        continue;
      }
      last = cycles;
    }
    r->phi0 = phi[0];
    r->dphi = phi[last] - phi[0];
    r->late = phi[last] - phi[last * 3 / 4];
    r->ncyc = last;
    if (dl_compaction_classify(phi, last + 1, &jo, &r->j, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s: %s\n", path, err.msg);
      rc = DL_TOOL_FAIL;
      free(phi), free(cyc);
      dl_series_free(s);
      continue;
    }
    r->dphi_err = r->j.total_err;
    fprintf(stderr, "dilato-compaction: %s: %s: %ld step(s) carry %.2f of the positive increase "
                    "(jumps >= %.2f, continuous < %.2f), largest increment %.2f, median wait %.3g "
                    "cycles\n", r->name, dl_compaction_regime_str(r->j.regime), r->j.nsteps,
            r->j.step_share, jo.jump_threshold, jo.continuous_threshold, r->j.largest_share,
            r->j.wait_median);
    char name[512];
    snprintf(name, sizeof name, "compaction_%s.tsv", r->name);
    FILE *f = dl_tool_open(dir, name, &err);
    if (f) {
      fprintf(f, "frame\tcycle\tphi\tphi_minus_phi0\n");
      for (long fr = 0; fr < F; fr++)
        fprintf(f, "%ld\t%.0f\t%.17g\t%.6g\n", fr, cyc[fr], phi[fr], phi[fr] - phi[0]);
    }
    if (!f || dl_tool_close(f, dir, name, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    } else if (plot) {
      size_t u = strlen(plotphi);
      snprintf(plotphi + u, sizeof plotphi - u,
               "%s'%s' using 2:4 with lines title '%s: ΔT = %g, %.3g ΔT_c (%s)'", u ? ", " : "", name,
               r->name, r->amp, r->x, dl_compaction_regime_str(r->j.regime));
    }
    ok++;
    free(phi), free(cyc);
    dl_series_free(s);
  }
  if (ok == 0) { /* nothing usable: the tables of an earlier analysis stay as they were */
    fprintf(stderr, "dilato-compaction: no run could be read: nothing written\n");
    free(runs);
    return DL_TOOL_FAIL;
  }
  /* Δφ_p per material family (k_n, k_t, μ): the paper normalises each family by its own
   * low-amplitude limit */
  double *x = malloc((size_t)(ok ? ok : 1) * sizeof *x), *dp = malloc((size_t)(ok ? ok : 1) * sizeof *dp);
  double *de = malloc((size_t)(ok ? ok : 1) * sizeof *de), *nm = malloc((size_t)(ok ? ok : 1) * sizeof *nm);
  double *ratio = malloc((size_t)(ok ? ok : 1) * sizeof *ratio);
  struct dl_dphi_ref *ref = calloc((size_t)(ok ? ok : 1), sizeof *ref);
  long *fam = malloc((size_t)(ok ? ok : 1) * sizeof *fam), nfam = 0;
  double *fxmin = malloc((size_t)(ok ? ok : 1) * sizeof *fxmin);
  if (!x || !dp || !de || !nm || !ratio || !ref || !fam || !fxmin) {
    fprintf(stderr, "dilato-compaction: out of memory\n");
    return DL_TOOL_FAIL;
  }
  for (long i = 0; i < ok; i++) {
    fam[i] = -1;
    for (long j = 0; j < i; j++)
      if (runs[j].kn == runs[i].kn && runs[j].kt == runs[i].kt && runs[j].mu == runs[i].mu &&
          runs[j].never == runs[i].never && runs[j].reff == runs[i].reff) { /* a family: one law */
        fam[i] = fam[j];
        break;
      }
    if (fam[i] < 0) fam[i] = nfam++;
    nm[i] = ratio[i] = NAN;
  }
  for (long fi = 0; fi < nfam; fi++) {
    long m = 0, first = -1;
    for (long i = 0; i < ok; i++)
      if (fam[i] == fi) {
        if (first < 0) first = i;
        x[m] = runs[i].x, dp[m] = runs[i].dphi, de[m] = runs[i].dphi_err;
        m++;
      }
    struct dl_dphi_ref rf;
    double xmin = INFINITY;
    for (long i = 0; i < m; i++) xmin = fmin(xmin, x[i]);
    for (long i = 0; i < ok; i++)
      if (fam[i] == fi) fxmin[i] = xmin;
    if (xmin >= DL_LOW_LIMIT)
      fprintf(stderr, "dilato-compaction: family k_n = %g, k_t = %g, mu = %g: its lowest run is at "
                      "dT/dT_c = %.3g, not in the low-amplitude limit (dT/dT_c < %g): its dphi_p is "
                      "not the paper's; compare it with the other families at equal dT/dT_c "
                      "(compaction_spread.tsv)\n", runs[first].kn, runs[first].kt, runs[first].mu,
              xmin, DL_LOW_LIMIT);
    if (dl_compaction_reference(x, dp, de, m, low, sig, &rf, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: family k_n = %g, k_t = %g, mu = %g: %s (normalised "
                      "columns left NaN)\n", runs[first].kn, runs[first].kt, runs[first].mu, err.msg);
    } else if (rf.resolved) {
      fprintf(stderr, "dilato-compaction: family k_n = %g, k_t = %g, mu = %g: dphi_p = %.3g +- %.2g "
                      "from %ld lowest-amplitude run(s): resolved (> %g x noise)\n", runs[first].kn,
              runs[first].kt, runs[first].mu, rf.dphi_p, rf.dphi_p_err, rf.nlow, sig);
    } else {
      fprintf(stderr, "dilato-compaction: family k_n = %g, k_t = %g, mu = %g: dphi_p = %.3g +- %.2g "
                      "from %ld lowest-amplitude run(s) is NOT above %g x its noise: dphi/dphi_p "
                      "is meaningless here (column left NaN); dphi is divided by %g x noise = %.3g "
                      "instead (dphi_over_ref, a lower bound of |dphi/dphi_p|)\n", runs[first].kn,
              runs[first].kt, runs[first].mu, rf.dphi_p, rf.dphi_p_err, rf.nlow, sig, sig, rf.norm);
    }
    for (long i = 0; i < ok; i++)
      if (fam[i] == fi) {
        ref[i] = rf;
        ratio[i] = runs[i].dphi / rf.norm;
        nm[i] = rf.resolved ? ratio[i] : NAN;
      }
  }
  FILE *sf = dl_tool_open(dir, "compaction_summary.tsv", &err);
  if (!sf) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    free(runs), free(x), free(dp), free(de), free(nm), free(ratio), free(ref), free(fam), free(fxmin);
    return DL_TOOL_FAIL;
  }
  fprintf(sf, "run\tamplitude\tkn\tkt\tmu\tdTc\tdT_over_dTc\tphi0\tn_cycles\tdphi\tdphi_over_dphi_p\t"
              "top_share\tnjumps\tnoise\tregime\tdphi_err\tfamily\tdphi_p\tdphi_p_err\treference\t"
              "dphi_over_ref\tfamily_min_x\tnsteps\tstep_share\tlargest_share\twait_median\twait_cv\tslip\t"
              "late_dphi%s\n", any_reff(runs, ok) ? "\tkt_scaling" : "");
  for (long i = 0; i < ok; i++) {
    struct run *r = &runs[i];
    fprintf(sf, "%s\t%.10g\t%.10g\t%.10g\t%.10g\t%.10g\t%.6g\t%.8g\t%ld\t%.6g\t%.6g\t%.4g\t%ld\t%.3g\t%s",
            r->name, r->amp, r->kn, r->kt, r->mu, r->dtc, r->x, r->phi0, r->ncyc, r->dphi, nm[i],
            r->j.top_share, r->j.njumps, r->j.noise, dl_compaction_regime_str(r->j.regime));
    fprintf(sf, "\t%.3g\t%ld\t%.6g\t%.3g\t%s\t%.6g\t%.6g", r->dphi_err, fam[i], ref[i].dphi_p,
            ref[i].dphi_p_err, ref[i].resolved ? "dphi_p" : isfinite(ref[i].norm) ? "noise_bound" : "none", ratio[i], fxmin[i]);
    fprintf(sf, "\t%ld\t%.4g\t%.4g\t%.4g\t%.3g\t%s\t%.6g", r->j.nsteps, r->j.step_share, r->j.largest_share,
            r->j.wait_median, r->j.wait_cv, r->never ? "never" : "cut", r->late);
    if (any_reff(runs, ok)) fprintf(sf, "\t%s", kt_name(r));
    fprintf(sf, "\n");
  }
  if (dl_tool_close(sf, dir, "compaction_summary.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    rc = DL_TOOL_FAIL;
  }
  if (ok > 0) fprintf(stderr, "dilato-compaction: %ld run(s) in %ld material famil%s\n", ok, nfam, nfam == 1 ? "y" : "ies");
  if (ensemble_tables(dir, runs, fam, ok, &err) != DL_OK) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    rc = DL_TOOL_FAIL;
  }
  if (nfam > 1 && spread_table(dir, runs, fam, ok, nfam, &err) != DL_OK) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    rc = DL_TOOL_FAIL;
  }
  if (plot && plotphi[0]) {
    static char body[20000];
    int anyres = 0, anybound = 0;
    for (long i = 0; i < ok; i++) {
      if (ref[i].resolved) anyres = 1;
      else if (isfinite(ratio[i])) anybound = 1;
    }
    const int nothing = !anyres && !anybound; /* no family to normalise: an empty, labelled plot */
    /* x range: the runs and ΔT_c = 1 with room on both sides */
    double xlo = 0.5, xhi = 2;
    for (long i = 0; i < ok; i++)
      if (isfinite(runs[i].x) && runs[i].x > 0) {
        xlo = fmin(xlo, runs[i].x / 2);
        xhi = fmax(xhi, runs[i].x * 2);
      }
    /* y range from the plotted ratios, with 0 and 1 in it: gnuplot's own range around a
     * single value (one run: its own reference, so exactly 1) is a meaningless
     * 0.99..1.01 axis. A family whose only resolved ratio is its reference says so. */
    double ylo = 0, yhi = 1;
    long nplotted = 0, nself = 0;
    for (long i = 0; i < ok; i++)
      if (isfinite(ratio[i])) {
        ylo = fmin(ylo, ratio[i]);
        yhi = fmax(yhi, ratio[i]);
        nplotted++;
        if (ref[i].resolved && ref[i].nlow == 1 && runs[i].x == fxmin[i]) nself++;
      }
    const double ypad = 0.1 * (yhi - ylo);
    char yset[400] = "";
    if (nplotted > 0)
      snprintf(yset, sizeof yset, "set yrange [%g:%g]\n%s", ylo - ypad, yhi + ypad,
               nplotted == nself ? "set label 3 'every run shown is its family''s own lowest-amplitude "
                                   "run: Δφ_p is its Δφ, so the ratio is 1 by construction' at graph "
                                   "0.5, graph 0.5 center\n" : "");
    char boundplot[512];
    snprintf(boundplot, sizeof boundplot,
             "'compaction_summary.tsv' using 7:(strcol(20) eq 'noise_bound' ? $21 : NaN) with points "
             "pt 8 ps 1.4 title 'Δφ_p below its noise σ_p: Δφ / (%g σ_p), a lower bound'", sig);
    snprintf(body, sizeof body,
             "set output 'compaction_phi.png'\nset key outside below center vertical maxcols 3 noopaque nobox\nset xlabel 'n [cycles]'\n"
             "set ylabel 'φ − φ0'\nset title 'packing fraction change per cycle (φ at phase 0)'\n"
             "plot %s\n"
             "set output 'compaction_master.png'\n@LOGX\nset xlabel 'ΔT / ΔT_c'\n"
             "set ylabel 'Δφ / Δφ_p  (open: Δφ / (%g σ_p))'\nset xrange [%g:%g]\n"
             "set title 'Fig. 1c: compaction after n cycles, normalised by the low-amplitude limit'\n"
             "set key inside top left\nset xzeroaxis lt -1\n%s%s"
             "set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 2 lc rgb 'black'\n"
             "set label 1 'ΔT_c' at 1, graph 0.95 offset 0.5,0\n"
             "plot %s%s%s%s\n",
             plotphi, sig, xlo, xhi, nothing ? "" : yset,
             nothing ? "set yrange [-1:1]\nset label 2 'no family has a Δφ_p or a noise bound to "
                       "normalise by (stderr says why)' at graph 0.5, graph 0.7 center\n" : "",
             anyres ? "'compaction_summary.tsv' using 7:(strcol(20) eq 'dphi_p' ? $21 : NaN) "
                      "with points pt 7 ps 1.2 title 'Δφ / Δφ_p'" : "",
             anyres && anybound ? ", " : "",
             anybound ? boundplot : "",
             nothing ? "0 notitle lt 0" : "");
    if (dl_tool_gnuplot(dir, "compaction", body, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    }
  }
  free(runs), free(x), free(dp), free(de), free(nm), free(ratio), free(ref), free(fam), free(fxmin);
  return rc;
}
