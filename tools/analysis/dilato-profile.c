/* dilato-profile — vertical profiles of Fig. 2: δr(h), σ_yy(h), h_c^(ΔT), h_c^(σ), H − h_c.
 *
 * δr(h): mean |r(f+1) − r(f)| over consecutive frames f >= --skip, grains binned by their
 * height at frame f. σ_yy(h): the stored stress_yy profile averaged over the same frames.
 * h_c: breakpoint of a continuous two-segment fit (a power law h^b fitted in log space
 * below for δr, the paper's b = 1/2 reported as measured; constant below for σ_yy;
 * docs/analysis.md), drawn over the profiles. H: mean of the "height" observable. */
#include <getopt.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-profile [options] SERIES.h5 [SERIES.h5 ...]\n"
          "Displacement and stress profiles along the column and their characteristic heights.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --no-plot        write tables only\n"
          "  --skip N         ignore the first N frames (default 20)\n"
          "  --slice H        slice height of delta_r [d] (default 1)\n"
          "  --min-grains N   slices with fewer grain-frames are left out of the fit (default 5)\n"
          "  --min-points N   points per regime in the breakpoint fit (default 3)\n"
          "  --dr-model M     lower regime of the delta_r fit: 'power' (default: log delta_r =\n"
          "                   a + b log h, b reported, fitted in log space) or 'sqrt'\n"
          "                   (delta_r = a + b sqrt(h), fitted in linear space)\n"
          "  --between A:B    instead: per slice of --slice H (default here 20) of the height at\n"
          "                   cycle A, the grains' displacement between the frames at phase 0\n"
          "                   of cycles A and B (grains, those moved over 0.1 d, median\n"
          "                   |displacement|, median vertical displacement):\n"
          "                   displacement_RUN_A-B.tsv; --label L names the run in its header\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Tables: profile_dr_RUN.tsv, profile_sigma_RUN.tsv (data and fitted curve),\n"
          "profile_summary.tsv (h_c with its profile interval, exponent of delta_r below h_c,\n"
          "Janssen screening length lambda of sigma_yy = s_inf (1 - exp(-(H - h)/lambda))).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

/* "set arrow" lines of h_c for the two profile plots, one per run (filled by analyse) */
static char arrows_dr[16384], arrows_sg[16384];
/* over all runs, for the summary plots: runs with both h_c determined and not; the
 * largest plotted value of Fig. 2d (its y range: set by the values, not by one error bar) */
static long nhc_det, nhc_und;
static double hhc_ymax, hhc_lmax;

struct opts {
  const char *out;
  int plot;
  long skip, min_grains, min_points;
  double dh;
  int dh_set;
  enum dl_hinge_lower dr_model;
  long ca, cb;       /* --between A:B (cb < 0: not asked) */
  const char *label; /* --label */
};

static double median_of(double *v, long n) { /* sorts v */
  gsl_sort(v, 1, (size_t)n);
  return gsl_stats_median_from_sorted_data(v, 1, (size_t)n);
}

/* The frame at phase 0 of cycle c (the 'cycle' and 'phase' observables), or -1. */
static long frame_of_cycle(const double *cyc, const double *phase, long F, long c) {
  for (long f = 0; f < F; f++)
    if (cyc[f] == (double)c && (!phase || phase[f] == 0.0)) return f;
  return -1;
}

/* --between A:B: where in the column the grains moved between two cycles (a collapse
 * located by height). */
static int between(const char *path, const struct opts *o, const char *dir) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *cyc = NULL, *phase = NULL, *pa = NULL, *pb = NULL, *d = NULL, *dy = NULL, *obs = NULL;
  int rc = DL_TOOL_FAIL;
  const double dh = o->dh_set ? o->dh : 20.0;
  if (dl_tool_open_series(path, 2, &s, &err) != DL_OK || dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK)
    goto fail;
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s);
  struct dl_error e2 = {0};
  if (dl_tool_scalar(s, "phase", 0, &phase, &e2) != DL_OK) phase = NULL;
  long fa = frame_of_cycle(cyc, phase, F, o->ca), fb = frame_of_cycle(cyc, phase, F, o->cb);
  if (fa < 0 || fb < 0) {
    double lo = cyc[0], hi = cyc[0];
    for (long f = 1; f < F; f++) lo = fmin(lo, cyc[f]), hi = fmax(hi, cyc[f]);
    fprintf(stderr, "dilato-profile: %s: no frame at phase 0 of cycle %ld (cycles %.0f..%.0f)\n", path,
            fa < 0 ? o->ca : o->cb, lo, hi);
    goto out;
  }
  pa = malloc((size_t)n * 2 * sizeof *pa);
  pb = malloc((size_t)n * 2 * sizeof *pb);
  d = malloc((size_t)n * sizeof *d);
  dy = malloc((size_t)n * sizeof *dy);
  if (!pa || !pb || !d || !dy) {
    fprintf(stderr, "dilato-profile: out of memory\n");
    goto out;
  }
  if (dl_series_read_positions(s, fa, pa, &err) != DL_OK || dl_series_read_positions(s, fb, pb, &err) != DL_OK)
    goto fail;
  char run[256], name[600];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(name, sizeof name, "displacement_%s_%ld-%ld.tsv", run, o->ca, o->cb);
  FILE *f = dl_tool_open(dir, name, &err);
  if (!f) goto fail;
  fprintf(f, "# %s: grain displacement between the frames of cycles %ld and %ld, per %g d slice of the height "
             "at cycle %ld\n", o->label ? o->label : path, o->ca, o->cb, dh, o->ca);
  static const char *obsname[3] = {"height", "coordination", "phi"};
  char val[3][2][32];
  for (int k = 0; k < 3; k++) {
    free(obs);
    obs = NULL;
    if (dl_tool_scalar(s, obsname[k], 0, &obs, &e2) == DL_OK) {
      snprintf(val[k][0], sizeof val[k][0], "%g", obs[fa]);
      snprintf(val[k][1], sizeof val[k][1], "%g", obs[fb]);
    } else {
      snprintf(val[k][0], sizeof val[k][0], "nan");
      snprintf(val[k][1], sizeof val[k][1], "nan");
    }
  }
  fprintf(f, "# column height %s -> %s d, coordination %s -> %s, phi %s -> %s\n", val[0][0], val[0][1], val[1][0],
          val[1][1], val[2][0], val[2][1]);
  fprintf(f, "h_lo\th_hi\tgrains\tmoved_over_0.1d\tmedian_displacement_d\tmedian_dy_d\n");
  double ymax = -INFINITY;
  for (long i = 0; i < n; i++) ymax = fmax(ymax, pa[2 * i + 1]);
  for (long k = 0; (double)k * dh <= ymax; k++) {
    long m = 0, moved = 0;
    for (long i = 0; i < n; i++) {
      const double y = pa[2 * i + 1];
      if (!(y >= (double)k * dh && y < (double)(k + 1) * dh)) continue;
      const double ddx = pb[2 * i] - pa[2 * i], ddy = pb[2 * i + 1] - pa[2 * i + 1];
      d[m] = hypot(ddx, ddy);
      dy[m] = ddy;
      if (d[m] > 0.1) moved++;
      m++;
    }
    if (m == 0) continue;
    fprintf(f, "%g\t%g\t%ld\t%ld\t%.4g\t%.4g\n", (double)k * dh, (double)(k + 1) * dh, m, moved, median_of(d, m),
            median_of(dy, m));
  }
  if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;
  fprintf(stderr, "dilato-profile: %s: displacement between cycles %ld and %ld per %g d slice: %s/%s\n", path,
          o->ca, o->cb, dh, dir, name);
  rc = DL_TOOL_OK;
  goto out;
fail:
  fprintf(stderr, "dilato-profile: %s\n", err.msg);
out:
  free(cyc), free(phase), free(pa), free(pb), free(d), free(dy), free(obs);
  dl_series_free(s);
  return rc;
}

static int analyse(const char *path, const struct opts *o, const char *dir, FILE *sum_f,
                   int first, char *pl_dr, char *pl_sig, size_t plsz) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *p0 = NULL, *p1 = NULL, *sum = NULL, *hh = NULL, *dr = NULL, *syy = NULL, *prof = NULL,
         *hs = NULL, *H = NULL;
  long *cnt = NULL;
  int rc = DL_TOOL_FAIL;
  if (dl_tool_open_series(path, o->skip + 2, &s, &err) != DL_OK) goto fail;
  const struct dl_series_params *p = dl_series_get_params(s);
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s);
  p0 = malloc((size_t)n * 2 * sizeof *p0);
  p1 = malloc((size_t)n * 2 * sizeof *p1);
  if (!p0 || !p1) goto nomem;
  /* column top over the frames used, to size the slices */
  double ymax = 0;
  if (dl_series_read_positions(s, o->skip, p0, &err) != DL_OK) goto fail;
  for (long i = 0; i < n; i++) ymax = fmax(ymax, p0[2 * i + 1]);
  long ns = (long)ceil((ymax + 1.0) / o->dh) + 1;
  sum = calloc((size_t)ns, sizeof *sum);
  cnt = calloc((size_t)ns, sizeof *cnt);
  hh = malloc((size_t)ns * sizeof *hh);
  dr = malloc((size_t)ns * sizeof *dr);
  if (!sum || !cnt || !hh || !dr) goto nomem;
  for (long f = o->skip; f + 1 < F; f++) {
    if (dl_series_read_positions(s, f + 1, p1, &err) != DL_OK) goto fail;
    if (dl_profile_displacement_add(p0, p1, n, 0.0, o->dh, ns, sum, cnt, &err) != DL_OK) goto fail;
    double *t = p0;
    p0 = p1;
    p1 = t;
  }
  for (long k = 0; k < ns; k++) {
    hh[k] = (k + 0.5) * o->dh;
    dr[k] = cnt[k] >= o->min_grains ? sum[k] / (double)cnt[k] : NAN;
  }
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  struct dl_hinge_fit fdr = {.hc = NAN, .hc_lo = NAN, .hc_hi = NAN, .b = NAN},
                      fsg = {.hc = NAN, .hc_lo = NAN, .hc_hi = NAN};
  struct dl_error e2 = {0};
  if (dl_profile_breakpoint(hh, dr, ns, o->dr_model, o->min_points, &fdr, &e2) != DL_OK) {
    fprintf(stderr, "dilato-profile: %s: delta_r: %s\n", path, e2.msg);
    fdr.hc = fdr.hc_lo = fdr.hc_hi = fdr.b = NAN;
  }
  snprintf(name, sizeof name, "profile_dr_%s.tsv", run);
  FILE *f = dl_tool_open(dir, name, &err);
  if (!f) goto fail;
  fprintf(f, "h_d\tgrain_frames\tdelta_r_d\tdelta_r_fit_d\n");
  for (long k = 0; k < ns; k++)
    fprintf(f, "%g\t%ld\t%.10g\t%.6g\n", hh[k], cnt[k], dr[k],
            isfinite(dr[k]) ? dl_hinge_eval(&fdr, hh[k]) : NAN);
  if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;
  double Hm = NAN;
  if (dl_tool_scalar(s, "height", 0, &H, &e2) == DL_OK) {
    Hm = 0;
    for (long fr = o->skip; fr < F; fr++) Hm += H[fr] / (double)(F - o->skip);
  } else {
    Hm = ymax;
    fprintf(stderr, "dilato-profile: %s: no 'height' observable; H = highest grain centre %g\n",
            path, ymax);
  }
  /* stress */
  struct dl_janssen_fit fj = {.lambda = NAN, .lambda_lo = NAN, .lambda_hi = NAN,
                              .sigma_inf = NAN, .H = Hm};
  long nsl = p->nslices;
  if (nsl > 0 && p->slice_height > 0) {
    syy = calloc((size_t)nsl, sizeof *syy);
    prof = malloc((size_t)nsl * sizeof *prof);
    hs = malloc((size_t)nsl * sizeof *hs);
    if (!syy || !prof || !hs) goto nomem;
    long used = 0;
    for (long fr = o->skip; fr < F; fr++) {
      enum dl_status st = dl_series_read_profile(s, "stress_yy", fr, prof, &err);
      if (st == DL_ERR_NOTFOUND) break;
      if (st != DL_OK) goto fail;
      for (long k = 0; k < nsl; k++) syy[k] += prof[k];
      used++;
    }
    if (used == 0) {
      free(syy);
      syy = NULL;
      fprintf(stderr, "dilato-profile: %s: no stress_yy profile stored; h_c^(sigma) skipped\n", path);
    } else {
      for (long k = 0; k < nsl; k++) {
        syy[k] /= (double)used;
        hs[k] = (k + 0.5) * p->slice_height;
      }
      /* fit only inside the column: slices below the top grain */
      long nin = 0;
      while (nin < nsl && hs[nin] <= ymax) nin++;
      if (dl_profile_breakpoint(hs, syy, nin, DL_HINGE_CONST, o->min_points, &fsg, &e2) != DL_OK) {
        fprintf(stderr, "dilato-profile: %s: sigma_yy: %s\n", path, e2.msg);
        fsg.hc = fsg.hc_lo = fsg.hc_hi = NAN;
      }
      /* the screening length, from one slice to ten column heights */
      if (dl_profile_janssen(hs, syy, nin, Hm, p->slice_height, 10 * Hm, &fj, &e2) != DL_OK) {
        fprintf(stderr, "dilato-profile: %s: sigma_yy Janssen fit: %s\n", path, e2.msg);
        fj = (struct dl_janssen_fit){.lambda = NAN, .lambda_lo = NAN, .lambda_hi = NAN,
                                     .sigma_inf = NAN, .H = Hm};
      }
      snprintf(name, sizeof name, "profile_sigma_%s.tsv", run);
      f = dl_tool_open(dir, name, &err);
      if (!f) goto fail;
      fprintf(f, "h_d\tsigma_yy\tsigma_yy_fit\tsigma_yy_janssen\n");
      /* the fit's plateau (h < h_c^(σ)) only where h_c^(σ) is determined: else the plateau
       * is one or two slices and draws a vertical tail below the slope */
      const int sg_und = !isfinite(fsg.hc) || fsg.at_edge;
      for (long k = 0; k < nsl; k++)
        fprintf(f, "%g\t%.10g\t%.6g\t%.6g\n", hs[k], syy[k],
                k < nin && !(sg_und && hs[k] < fsg.hc) ? dl_hinge_eval(&fsg, hs[k]) : NAN,
                k < nin && isfinite(fj.lambda) ? dl_janssen_eval(&fj, hs[k]) : NAN);
      if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;
    }
  }
  if (first)
    fprintf(sum_f, "run\tamplitude\twidth_d\tngrains\tH_d\thc_dr_d\thc_sigma_d\tH_minus_hc_dr_d\t"
                   "H_minus_hc_sigma_d\thc_dr_lo_d\thc_dr_hi_d\tdr_exponent_below\tdr_model\t"
                   "hc_sigma_lo_d\thc_sigma_hi_d\tframes_used\thc_dr_undetermined\thc_sigma_undetermined\t"
                   "janssen_lambda_d\tjanssen_lambda_lo_d\tjanssen_lambda_hi_d\tjanssen_sigma_inf\t"
                   "janssen_lambda_over_L\tjanssen_undetermined\n");
  int und_dr = !isfinite(fdr.hc) || fdr.at_edge, und_sg = !isfinite(fsg.hc) || fsg.at_edge;
  int und_j = !isfinite(fj.lambda) || fj.at_edge;
  if (!und_dr && !und_sg) nhc_det++;
  else nhc_und++;
  hhc_lmax = fmax(hhc_lmax, p->width);
  const double hv[3] = {Hm - fdr.hc, Hm - fsg.hc, und_j ? NAN : fj.lambda};
  for (int k = 0; k < 3; k++)
    if (isfinite(hv[k])) hhc_ymax = fmax(hhc_ymax, hv[k]);
  fprintf(sum_f, "%s\t%g\t%g\t%ld\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.4g\t%s\t%.6g\t%.6g\t%ld\t%d\t%d"
                 "\t%.5g\t%.5g\t%.5g\t%.6g\t%.4g\t%d\n",
          run, p->amplitude, p->width, n, Hm, fdr.hc, fsg.hc, Hm - fdr.hc, Hm - fsg.hc, fdr.hc_lo,
          fdr.hc_hi, o->dr_model == DL_HINGE_POWER ? fdr.b : NAN,
          o->dr_model == DL_HINGE_POWER ? "power" : "sqrt", fsg.hc_lo, fsg.hc_hi, F - o->skip, und_dr,
          und_sg, fj.lambda, fj.lambda_lo, fj.lambda_hi, fj.sigma_inf,
          p->width > 0 ? fj.lambda / p->width : NAN, und_j);
  if (isfinite(fj.lambda))
    fprintf(stderr, "dilato-profile: %s: Janssen screening length lambda = %.4g d [%.4g, %.4g] "
                    "= %.3g L%s\n", path, fj.lambda, fj.lambda_lo, fj.lambda_hi,
            p->width > 0 ? fj.lambda / p->width : NAN,
            fj.at_edge ? " (not determined: the profile does not saturate)" : "");
  if (isfinite(fdr.hc) && und_dr)
    fprintf(stderr, "dilato-profile: %s: h_c^(dT) not determined: its interval [%.4g, %.4g] reaches "
                    "the end of the profile (one regime fits as well)\n", path, fdr.hc_lo, fdr.hc_hi);
  if (isfinite(fsg.hc) && und_sg)
    fprintf(stderr, "dilato-profile: %s: h_c^(sigma) not determined: its interval [%.4g, %.4g] "
                    "reaches the end of the profile\n", path, fsg.hc_lo, fsg.hc_hi);
  fprintf(stderr, "dilato-profile: %s: H = %.4g d, h_c^(dT) = %.4g d [%.4g, %.4g]%s%.3g, "
                  "h_c^(sigma) = %.4g d [%.4g, %.4g]\n", path, Hm, fdr.hc, fdr.hc_lo, fdr.hc_hi,
          o->dr_model == DL_HINGE_POWER ? ", delta_r ~ h^" : ", sqrt fit b = ", fdr.b, fsg.hc,
          fsg.hc_lo, fsg.hc_hi);
  if (o->plot) {
    /* data as points, the fit as a line, h_c as a dashed horizontal line; one colour per run */
    static long nrun;
    long lt = ++nrun;
    size_t u = strlen(pl_dr);
    snprintf(pl_dr + u, plsz - u,
             "%s'profile_dr_%s.tsv' using 3:1 with points lt %ld title 'ΔT = %g, L = %g', "
             "'' using 4:1 with lines lt %ld lw 2 notitle, "
             "NaN with lines lt %ld dt 2 title 'h_c^(ΔT) = %.0f d [%.0f, %.0f]%s'",
             u ? ", " : "", run, lt, p->amplitude, p->width, lt, lt, fdr.hc, fdr.hc_lo, fdr.hc_hi,
             und_dr ? ", not determined" : "");
    if (isfinite(fdr.hc)) {
      u = strlen(arrows_dr);
      snprintf(arrows_dr + u, sizeof arrows_dr - u,
               "set arrow from graph 0, first %g to graph 1, first %g nohead lt %ld dt 2\n", fdr.hc,
               fdr.hc, lt);
    }
    if (syy) {
      u = strlen(pl_sig);
      snprintf(pl_sig + u, plsz - u,
               "%s'profile_sigma_%s.tsv' using 2:1 with points lt %ld title 'ΔT = %g, L = %g', "
               "'' using 3:1 with lines lt %ld lw 2 notitle, "
               "NaN with lines lt %ld dt 2 title 'h_c^(σ) = %.0f d [%.0f, %.0f]%s', "
               "'' using 4:1 with lines lt %ld lw 1 dt 4 title 'Janssen: λ = %.0f d = %.3g L%s'",
               u ? ", " : "", run, lt, p->amplitude, p->width, lt, lt, fsg.hc, fsg.hc_lo, fsg.hc_hi,
               und_sg ? ", not determined: no plateau drawn" : "", lt, fj.lambda,
               p->width > 0 ? fj.lambda / p->width : NAN, und_j ? ", not determined" : "");
      if (isfinite(fsg.hc)) {
        u = strlen(arrows_sg);
        snprintf(arrows_sg + u, sizeof arrows_sg - u,
                 "set arrow from graph 0, first %g to graph 1, first %g nohead lt %ld dt 2\n",
                 fsg.hc, fsg.hc, lt);
      }
    }
  }
  rc = DL_TOOL_OK;
  goto fail;
nomem:
  dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
fail:
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-profile: %s\n", err.msg);
  free(p0), free(p1), free(sum), free(cnt), free(hh), free(dr), free(syy), free(prof), free(hs),
      free(H);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  switch (c) {
    case 's': return dl_tool_parse_long(arg, &o->skip) || o->skip < 0;
    case 'D': o->dh_set = 1; return dl_tool_parse_double(arg, &o->dh) || !(o->dh > 0);
    case 'B': {
      char *e = NULL, *e2 = NULL;
      o->ca = strtol(arg, &e, 10);
      int bad = !e || *e != ':' || e == arg;
      if (!bad) {
        o->cb = strtol(e + 1, &e2, 10);
        bad = !e2 || *e2 || e2 == e + 1 || o->ca < 0 || o->cb <= o->ca;
      }
      if (!bad) return 0;
      fprintf(stderr, "dilato-profile: --between A:B needs whole cycles 0 <= A < B, not '%s'\n", arg);
      return 2;
    }
    case 'L': o->label = arg; return 0;
    case 'm': return dl_tool_parse_long(arg, &o->min_grains) || o->min_grains < 1;
    case 'p': return dl_tool_parse_long(arg, &o->min_points) || o->min_points < 2;
    case 'M':
      if (!strcmp(arg, "power")) o->dr_model = DL_HINGE_POWER;
      else if (!strcmp(arg, "sqrt")) o->dr_model = DL_HINGE_SQRT;
      else return 1;
      return 0;
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .skip = 20, .min_grains = 5, .min_points = 3, .dh = 1,
                   .dr_model = DL_HINGE_POWER, .ca = -1, .cb = -1};
  static const struct option lo[] = {{"skip", 1, 0, 's'}, {"slice", 1, 0, 'D'}, {"min-grains", 1, 0, 'm'},
                                     {"min-points", 1, 0, 'p'}, {"dr-model", 1, 0, 'M'},
                                     {"between", 1, 0, 'B'}, {"label", 1, 0, 'L'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-profile", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  char dir[DL_TOOL_PATH_MAX];
  struct dl_error err = {0};
  int st0 = dl_tool_start("dilato-profile", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  if (o.cb >= 0) { /* --between: that table only */
    int rb = DL_TOOL_OK;
    for (int a = optind; a < argc; a++)
      if (between(argv[a], &o, dir) != DL_TOOL_OK) rb = DL_TOOL_FAIL;
    return rb;
  }
  FILE *sf = dl_tool_open(dir, "profile_summary.tsv", &err);
  if (!sf) {
    fprintf(stderr, "dilato-profile: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  static char pdr[65536], psg[65536];
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir, sf, a == optind, pdr, psg, sizeof pdr) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  if (dl_tool_close(sf, dir, "profile_summary.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-profile: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  if (o.plot && pdr[0]) {
    static char body[140000];
    int k = snprintf(body, sizeof body,
                     "set output 'profile_dr.png'\n@LOGX\nset xlabel 'δr: mean displacement per cycle [d]'\n"
                     "set ylabel 'h [d]'\nset key bottom right\n"
                     "set title 'Fig. 2a: δr(h); points: data, lines: two-regime fit, dashed: h_c^(ΔT)'\n"
                     "set autoscale xfix\n%splot %s\nunset arrow\n@NOLOG\nset autoscale\n"
                     "set output 'profile_hc.png'\nset xlabel 'h_c^(σ) [d]'\n"
                     "set ylabel 'h_c^(ΔT) [d]'\nset title 'Fig. 2c: the two characteristic heights'\nset key top left\n"
                     "stats 'profile_summary.tsv' using 5 nooutput\n"
                     "set xrange [0:STATS_max]\nset yrange [0:STATS_max]\nset size ratio -1\n"
                     "plot %s%s%sx with lines lt 11 title 'slope 1'\nset size noratio\n"
                     "set autoscale\n"
                     "set output 'profile_Hhc.png'\nset xlabel 'L [d]'\nset ylabel 'H − h_c, Janssen λ [d]'\n"
                     "set title 'Fig. 2d: extent of the unscreened top'\n"
                     "stats 'profile_summary.tsv' using 3 nooutput\nset xrange [0:1.4 * STATS_max]\n"
                     "set yrange [0:%g]\nset size noratio\n"
                     "plot 'profile_summary.tsv' using 3:8 with points pt 7 title 'H − h_c^(ΔT)', "
                     "'' using 3:9 with points pt 5 title 'H − h_c^(σ)', "
                     "'' using 3:($24 == 0 ? $19 : NaN):20:21 with yerrorbars lt 3 pt 9 "
                     "title 'Janssen λ (bars: interval)', 2.5*x with lines lt 11 title "
                     "'2.5 L (paper)'\nset autoscale\n",
                     arrows_dr, pdr,
                     /* a key entry only for a kind of run that is there */
                     nhc_det ? "'profile_summary.tsv' using 7:($17 + $18 == 0 ? $6 : NaN):14:15:10:11 "
                               "with xyerrorbars pt 7 title 'runs (bars: intervals of h_c)', " : "",
                     nhc_und ? "'profile_summary.tsv' using 7:($17 + $18 > 0 ? $6 : NaN):14:15:10:11 "
                               "with xyerrorbars lt 8 pt 6 title 'an h_c not determined (bars: its "
                               "interval)', " : "",
                     "",
                     /* the values and the 2.5 L line over the x range, with room; an error
                      * bar beyond it is cut at the border */
                     1.25 * fmax(hhc_ymax, 2.5 * 1.4 * hhc_lmax));
    if (psg[0] && k > 0 && (size_t)k < sizeof body)
      snprintf(body + k, sizeof body - (size_t)k,
               "set output 'profile_sigma.png'\nset xlabel 'σ_yy [m/τ²] (compressive > 0)'\n"
               "set ylabel 'h [d]'\nset key top right\n"
               "set title 'Fig. 2b: σ_yy(h) averaged over the width; lines: plateau + slope fit, "
               "dashed: h_c^(σ)'\nset autoscale xfix\n%splot %s\nunset arrow\n", arrows_sg, psg);
    if (dl_tool_gnuplot(dir, "profile", body, &err) != DL_OK) {
      fprintf(stderr, "dilato-profile: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    }
  }
  return rc;
}
