/* dilato-pdf — σ·P(Δx/σ) of horizontal displacements between frames, per height band
 * (Fig. 3d), with Gaussian and exponential references and the kurtosis of each band.
 * A grain contributes Δx = x(f+lag) − x(f) to a band when its height at frame f lies in
 * [h − w/2, h + w/2); frames f >= --skip. The shape of each band is called from the L1
 * distances to the two references and their bootstrap error (docs/analysis.md §4). */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

#define MAXB 32

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-pdf [options] SERIES.h5 [SERIES.h5 ...]\n"
          "Normalised distributions sigma*P(dx/sigma) of horizontal displacements per band.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --no-plot        write tables only\n"
          "  --heights LIST   band centres [d], comma-separated (default: 0.1,0.3,0.5,0.7,0.9\n"
          "                   of the highest grain centre)\n"
          "  --band W         band width [d] (default 1)\n"
          "  --lag N          frames between the two positions (default 1)\n"
          "  --skip N         ignore the first N frames (default 20)\n"
          "  --bins N         histogram bins over [-umax, umax] (default 60)\n"
          "  --umax U         histogram half-range in units of sigma (default 6)\n"
          "  --boot N         bootstrap replicates for the errors of the distances and the\n"
          "                   kurtosis (default 200; 0: no errors, every shape undecided)\n"
          "  --boot-block F   frames drawn together by the bootstrap (default 10)\n"
          "  --seed S         bootstrap seed (default 1)\n"
          "  --keep-rattlers  keep the displacements of rattlers (loose and moving > 5 x\n"
          "                   their neighbours over the pair of frames, docs/analysis.md)\n"
          "                   in the bands; by default they are counted apart\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Tables: pdf_RUN.tsv (u, one sigmaP column per band, gauss, expo), pdf_summary.tsv\n"
          "(L1 distances to the Gaussian and the exponential of unit variance with bootstrap\n"
          "errors; shape: the nearer reference when nearer by more than %.0f standard errors\n"
          "of the difference and nearer than %.3f (half the distance between the two\n"
          "references), else 'undecided' or 'neither'; the kurtosis (3 Gaussian, 6\n"
          "exponential) is reported beside it and decides nothing; rattler_samples and\n"
          "kurtosis_with_rattlers say what the rattlers set apart would change).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n", DL_PDF_MARGIN_SE, 0.5 * dl_pdf_ref_distance(60, 6.0));
}

struct opts {
  const char *out;
  int plot;
  double heights[MAXB], band, umax;
  long nh, lag, skip, bins, boot, boot_block;
  unsigned long seed;
  int keep_rattlers;
};

static int analyse(const char *path, const struct opts *o, const char *dir, FILE *sf, int first) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *p0 = NULL, *p1 = NULL, *dx[MAXB] = {0}, *u = NULL, *pb = NULL, kurt[MAXB], *disp = NULL;
  long nd[MAXB] = {0}, nrs[MAXB] = {0}, cap = 0, *gst[MAXB] = {0}, ngr[MAXB] = {0};
  const char *shp[MAXB];
  int *nc0 = NULL, *nc1 = NULL, use_r = !o->keep_rattlers;
  unsigned char *cand = NULL, *ratt = NULL;
  int rc = DL_TOOL_FAIL;
  if (dl_tool_open_series(path, o->skip + o->lag + 1, &s, &err) != DL_OK) goto fail;
  const struct dl_series_params *p = dl_series_get_params(s);
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s);
  p0 = malloc((size_t)n * 2 * sizeof *p0);
  p1 = malloc((size_t)n * 2 * sizeof *p1);
  disp = malloc((size_t)n * sizeof *disp);
  nc0 = malloc((size_t)n * sizeof *nc0);
  nc1 = malloc((size_t)n * sizeof *nc1);
  cand = malloc((size_t)n);
  ratt = calloc((size_t)n, 1);
  if (!p0 || !p1 || !disp || !nc0 || !nc1 || !cand || !ratt) goto nomem;
  const double *rad = dl_series_radii(s);
  if (!rad) use_r = 0;
  double hts[MAXB];
  long nh = o->nh;
  memcpy(hts, o->heights, sizeof hts);
  if (nh == 0) {
    if (dl_series_read_positions(s, o->skip, p0, &err) != DL_OK) goto fail;
    double ymax = 0;
    for (long i = 0; i < n; i++) ymax = fmax(ymax, p0[2 * i + 1]);
    nh = 5;
    for (int k = 0; k < 5; k++) hts[k] = floor((0.1 + 0.2 * k) * ymax) + 0.5;
  }
  cap = (F - o->skip - o->lag) * n;
  for (long b = 0; b < nh; b++) {
    dx[b] = malloc((size_t)(cap > 0 ? cap : 1) * sizeof *dx[b]);
    gst[b] = malloc((size_t)(F + 1) * sizeof *gst[b]);
    if (!dx[b] || !gst[b]) goto nomem;
  }
  for (long f = o->skip; f + o->lag < F; f++) {
    if (dl_series_read_positions(s, f, p0, &err) != DL_OK) goto fail;
    if (dl_series_read_positions(s, f + o->lag, p1, &err) != DL_OK) goto fail;
    if (use_r) { /* rattlers of this pair of frames (rattlers.c): their samples kept apart */
      if (dl_contacts_count(p0, rad, n, p->width, nc0, &err) != DL_OK ||
          dl_contacts_count(p1, rad, n, p->width, nc1, &err) != DL_OK)
        goto fail;
      long loaded = 0;
      for (long i = 0; i < n; i++) {
        cand[i] = nc0[i] <= DL_RATTLER_MAX_CONTACTS || nc1[i] <= DL_RATTLER_MAX_CONTACTS;
        loaded += nc0[i] > DL_RATTLER_MAX_CONTACTS;
        disp[i] = hypot(p1[2 * i] - p0[2 * i], p1[2 * i + 1] - p0[2 * i + 1]);
      }
      if (2 * loaded < n) {
        fprintf(stderr, "dilato-pdf: %s: only %ld of %ld grains have >= 2 contacts at frame %ld "
                        "(not a packing at rest): rattlers not set apart\n", path, loaded, n, f);
        use_r = 0;
        memset(ratt, 0, (size_t)n);
      } else if (dl_rattlers_outliers(p0, rad, n, disp, DL_RATTLER_FACTOR, DL_RATTLER_SHELL, cand,
                                      ratt, &err) != DL_OK) {
        goto fail;
      }
    }
    /* band samples from the front of dx[b], rattler samples from its back; each frame
     * pair's samples are one group of the bootstrap */
    for (long b = 0; b < nh; b++) gst[b][ngr[b]++] = nd[b];
    for (long i = 0; i < n; i++)
      for (long b = 0; b < nh; b++)
        if (fabs(p0[2 * i + 1] - hts[b]) * 2 < o->band || p0[2 * i + 1] == hts[b] - 0.5 * o->band) {
          if (ratt[i]) dx[b][cap - 1 - nrs[b]++] = p1[2 * i] - p0[2 * i];
          else dx[b][nd[b]++] = p1[2 * i] - p0[2 * i];
        }
  }
  u = malloc((size_t)o->bins * sizeof *u);
  pb = malloc((size_t)o->bins * (size_t)nh * sizeof *pb);
  if (!u || !pb) goto nomem;
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  for (long b = 0; b < nh; b++) gst[b][ngr[b]] = nd[b];
  const double maxd = 0.5 * dl_pdf_ref_distance(o->bins, o->umax);
  if (first)
    fprintf(sf, "run\tamplitude\th_d\tsamples\tsigma_d\tkurtosis\tl1_gauss\tl1_expo\tshape\t"
                "rattler_samples\tkurtosis_with_rattlers\tkurtosis_err\tl1_gauss_err\tl1_expo_err\t"
                "l1_diff\tl1_diff_err\tboot\tboot_block_frames\tmax_dist\n");
  for (long b = 0; b < nh; b++) {
    struct dl_pdf_stats st;
    struct dl_error e2 = {0};
    if (dl_pdf_scaled(dx[b], nd[b], o->bins, o->umax, u, pb + b * o->bins, &st, &e2) != DL_OK) {
      fprintf(stderr, "dilato-pdf: %s: band h = %g: %s\n", path, hts[b], e2.msg);
      for (long k = 0; k < o->bins; k++) pb[b * o->bins + k] = NAN;
      fprintf(sf, "%s\t%g\t%g\t%ld\tnan\tnan\tnan\tnan\tnone\t%ld\tnan\tnan\tnan\tnan\tnan\tnan\t0\t%ld\t%.4g\n",
              run, p->amplitude, hts[b], nd[b], nrs[b], o->boot_block, maxd);
      kurt[b] = NAN;
      shp[b] = "none";
      continue;
    }
    long blk = o->boot_block < ngr[b] ? o->boot_block : ngr[b];
    if (o->boot >= 2 &&
        dl_pdf_bootstrap(dx[b], nd[b], gst[b], ngr[b], blk, o->boot, o->seed, o->bins, o->umax, &st,
                         &e2) != DL_OK) {
      fprintf(stderr, "dilato-pdf: %s: band h = %g: %s (shape left undecided)\n", path, hts[b], e2.msg);
    }
    /* kurtosis of all samples, rattlers included: how much they weigh in the tails */
    double mu = 0, m2 = 0, m4 = 0;
    long na = nd[b] + nrs[b];
    for (long k = 0; k < nd[b]; k++) mu += dx[b][k];
    for (long k = 0; k < nrs[b]; k++) mu += dx[b][cap - 1 - k];
    mu /= (double)na;
    for (long k = 0; k < na; k++) {
      double v = (k < nd[b] ? dx[b][k] : dx[b][cap - 1 - (k - nd[b])]) - mu;
      m2 += v * v;
      m4 += v * v * v * v;
    }
    /* as gsl_stats_kurtosis + 3: fourth moment over n, variance over n − 1 */
    double var = na > 1 ? m2 / (double)(na - 1) : 0;
    double kall = var > 0 ? (m4 / (double)na) / (var * var) : NAN;
    enum dl_pdf_shape sc = dl_pdf_shape_call(&st, DL_PDF_MARGIN_SE, maxd);
    shp[b] = dl_pdf_shape_str(sc);
    fprintf(sf, "%s\t%g\t%g\t%ld\t%.6g\t%.5g\t%.4g\t%.4g\t%s\t%ld\t%.5g", run, p->amplitude, hts[b],
            st.n, st.sd, st.kurtosis, st.l1_gauss, st.l1_expo, shp[b], nrs[b], kall);
    fprintf(sf, "\t%.3g\t%.3g\t%.3g\t%.4g\t%.3g\t%ld\t%ld\t%.4g\n", st.kurtosis_err, st.l1_gauss_err,
            st.l1_expo_err, st.l1_gauss - st.l1_expo, st.l1_diff_err, st.nboot, blk, maxd);
    fprintf(stderr, "dilato-pdf: %s: h = %g d: L1 to Gaussian %.3f ± %.3f, to exponential %.3f ± %.3f, "
                    "difference %.3f ± %.3f: %s (kurtosis %.2f ± %.2f)\n", run, hts[b], st.l1_gauss,
            st.l1_gauss_err, st.l1_expo, st.l1_expo_err, st.l1_gauss - st.l1_expo, st.l1_diff_err, shp[b],
            st.kurtosis, st.kurtosis_err);
    kurt[b] = st.kurtosis;
  }
  snprintf(name, sizeof name, "pdf_%s.tsv", run);
  FILE *f = dl_tool_open(dir, name, &err);
  if (!f) goto fail;
  fprintf(f, "u_sigma");
  for (long b = 0; b < nh; b++) fprintf(f, "\tsigmaP_h%g", hts[b]);
  fprintf(f, "\tgauss\texpo\n");
  for (long k = 0; k < o->bins; k++) {
    fprintf(f, "%.6g", u[k]);
    for (long b = 0; b < nh; b++) fprintf(f, "\t%.8g", pb[b * o->bins + k]);
    fprintf(f, "\t%.8g\t%.8g\n", dl_pdf_gauss(u[k]), dl_pdf_expo(u[k]));
  }
  if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;
  if (o->plot) {
    /* band k shifted by 10^k; every band has its Gaussian (solid) and exponential (dashed)
     * reference shifted with it; the key names each band once and each reference once */
    static char body[32768];
    int k0 = snprintf(body, sizeof body,
                      "set output 'pdf_%s.png'\n@LOGY\nset xlabel 'Δx / σ'\n"
                      "set ylabel 'σ P(Δx/σ), band k shifted up by k decades'\nset key top left\n"
                      "set xrange [%g:%g]\nset yrange [1e-4:*]\n"
                      "set title 'ΔT = %g: horizontal displacement over %ld frame(s), bands of %g d'\n"
                      "plot ",
                      run, -o->umax, o->umax, p->amplitude, o->lag, o->band);
    for (long b = 0; b < nh && k0 > 0 && (size_t)k0 < sizeof body; b++)
      k0 += snprintf(body + k0, sizeof body - (size_t)k0,
                     "'pdf_%s.tsv' using 1:($%ld > 0 ? $%ld * 10**%ld : NaN) with points lt %ld "
                     "title sprintf('h = %g d, kurtosis %%.2f, %s', %.4g), "
                     "'' using 1:($%ld * 10**%ld) with lines lt %ld lw 1 notitle, "
                     "'' using 1:($%ld * 10**%ld) with lines lt %ld lw 1 dt 2 notitle, ",
                     run, b + 2, b + 2, b, b + 1, hts[b], shp[b], kurt[b], nh + 2, b, b + 1, nh + 3, b, b + 1);
    if (k0 > 0 && (size_t)k0 < sizeof body)
      snprintf(body + k0, sizeof body - (size_t)k0,
               "NaN with lines lt 11 title 'Gaussian (kurtosis 3)', "
               "NaN with lines lt 11 dt 2 title 'exponential (kurtosis 6)'\n");
    snprintf(name, sizeof name, "pdf_%s", run);
    if (dl_tool_gnuplot(dir, name, body, &err) != DL_OK) goto fail;
  }
  rc = DL_TOOL_OK;
  goto fail;
nomem:
  dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
fail:
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-pdf: %s\n", err.msg);
  for (int b = 0; b < MAXB; b++) free(dx[b]), free(gst[b]);
  free(p0), free(p1), free(u), free(pb), free(disp), free(nc0), free(nc1), free(cand), free(ratt);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  long sd;
  switch (c) {
    case 'z': return dl_tool_parse_list(arg, o->heights, MAXB, &o->nh);
    case 'w': return dl_tool_parse_double(arg, &o->band) || !(o->band > 0);
    case 'l': return dl_tool_parse_long(arg, &o->lag) || o->lag < 1;
    case 's': return dl_tool_parse_long(arg, &o->skip) || o->skip < 0;
    case 'b': return dl_tool_parse_long(arg, &o->bins) || o->bins < 2;
    case 'u': return dl_tool_parse_double(arg, &o->umax) || !(o->umax > 0);
    case 'K': o->keep_rattlers = 1; return 0;
    case 'B': return dl_tool_parse_long(arg, &o->boot) || o->boot < 0 || o->boot == 1;
    case 'L': return dl_tool_parse_long(arg, &o->boot_block) || o->boot_block < 1;
    case 'S':
      if (dl_tool_parse_long(arg, &sd) || sd < 0) return 1;
      o->seed = (unsigned long)sd;
      return 0;
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .band = 1, .umax = 6, .lag = 1, .skip = 20, .bins = 60, .boot = 200,
                   .boot_block = 10, .seed = 1};
  static const struct option lo[] = {{"heights", 1, 0, 'z'}, {"band", 1, 0, 'w'}, {"lag", 1, 0, 'l'},
                                     {"skip", 1, 0, 's'}, {"bins", 1, 0, 'b'}, {"umax", 1, 0, 'u'},
                                     {"keep-rattlers", 0, 0, 'K'}, {"boot", 1, 0, 'B'},
                                     {"boot-block", 1, 0, 'L'}, {"seed", 1, 0, 'S'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-pdf", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  char dir[DL_TOOL_PATH_MAX];
  struct dl_error err = {0};
  int st0 = dl_tool_start("dilato-pdf", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  FILE *sf = dl_tool_open(dir, "pdf_summary.tsv", &err);
  if (!sf) {
    fprintf(stderr, "dilato-pdf: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir, sf, a == optind) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  if (dl_tool_close(sf, dir, "pdf_summary.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-pdf: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  return rc;
}
