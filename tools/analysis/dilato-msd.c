/* dilato-msd — horizontal mean square displacement per slice (Fig. 3a,b and Fig. 4).
 *
 * For every series: ⟨Δx²⟩(τ) per horizontal slice (FFT method, all time origins after
 * --skip frames), power-law exponents α1 (short window) and α2 (long window) with
 * standard errors, D from MSD = 2Dτ + c over the long window, and D·|σ_yy| against
 * (hΔT/L)^4 k_n d. Methods: docs/analysis.md. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-msd [options] SERIES.h5 [SERIES.h5 ...]\n"
          "Horizontal MSD <dx^2>(tau) per slice, exponents alpha1/alpha2, diffusion D.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --no-plot        write tables only\n"
          "  --skip N         ignore the first N frames (default 20)\n"
          "  --slice H        slice height [d] (default 1)\n"
          "  --assign MODE    slice of a grain: 'mean' height over the frames used (default)\n"
          "                   or 'first' (height at the first frame used)\n"
          "  --short A:B      lag window [frames] of alpha1 (default 1:10)\n"
          "  --long A:B       lag window [frames] of alpha2 and D (default T/10:T/4,\n"
          "                   T = frames used)\n"
          "  --min-grains N   slices with fewer grains are not fitted (default 5)\n"
          "  --rattler-frac F rattler: <= 1 contact (overlap > 0 from positions and rest\n"
          "                   radii, walls included) in >= F of the frames used (default 0.1)\n"
          "                   and a path length > 5 x the mean of its neighbours (within\n"
          "                   r_i + r_j + 0.5 d); its MSD goes to msd_rattlers_RUN.tsv\n"
          "  --keep-rattlers  keep rattlers in the slice MSD\n"
          "  --diameters A:B  only the grains of rest diameter in [A, B) (a size class of the\n"
          "                   polydisperse packing: D per class against d)\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Tables: msd_RUN.tsv (tau and one MSD column per slice), msd_rattlers_RUN.tsv,\n"
          "msd_fits.tsv (D_resolved = 1 when D > 2 x its standard error).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct opts {
  const char *out;
  int plot, assign_first;
  long skip, min_grains;
  double dh, s0, s1, l0, l1, rattler_frac;
  int have_long, keep_rattlers;
  double dmin, dmax; /* --diameters: rest diameters in [dmin, dmax) only (dmax 0: all) */
};

/* plot lists of the summary plots over all series (filled by analyse) */
static char plot_D[16384], plot_alpha[16384];
static int nplot;

static int analyse(const char *path, const struct opts *o, const char *dir, FILE *fits,
                   int first, char *plot_master, size_t pm_size) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *xs = NULL, *h = NULL, *pos = NULL, *msd = NULL, *tau = NULL, *syy = NULL, *prof = NULL;
  double *hr = NULL, *msdr = NULL, *pool = NULL, *plen = NULL, *pos0 = NULL, *prev = NULL;
  unsigned char *cand = NULL, *isr = NULL;
  long *count = NULL, *countr = NULL, *nratt = NULL;
  int *nc = NULL;
  int rc = DL_TOOL_FAIL;
  if (dl_tool_open_series(path, o->skip + 4, &s, &err) != DL_OK) goto fail;
  const struct dl_series_params *p = dl_series_get_params(s);
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s), T = F - o->skip;
  xs = malloc((size_t)n * (size_t)T * sizeof *xs);
  h = calloc((size_t)n, sizeof *h);
  pos = malloc((size_t)n * 2 * sizeof *pos);
  tau = malloc((size_t)T * sizeof *tau);
  nratt = calloc((size_t)n, sizeof *nratt);
  nc = malloc((size_t)n * sizeof *nc);
  hr = malloc((size_t)n * sizeof *hr);
  plen = calloc((size_t)n, sizeof *plen);
  pos0 = malloc((size_t)n * 2 * sizeof *pos0);
  prev = malloc((size_t)n * 2 * sizeof *prev);
  cand = malloc((size_t)n);
  isr = calloc((size_t)n, 1);
  if (!xs || !h || !pos || !tau || !nratt || !nc || !hr || !plen || !pos0 || !prev || !cand || !isr) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory (%ld grains x %ld frames)", path, n, T);
    goto fail;
  }
  double ymax = 0;
  const double *rad = dl_series_radii(s);
  int use_r = !o->keep_rattlers && rad;
  long loaded0 = 0;
  for (long t = 0; t < T; t++) {
    if (dl_series_read_positions(s, o->skip + t, pos, &err) != DL_OK) goto fail;
    if (use_r) { /* rattler frames of every grain: <= 1 contact (rattlers.c) */
      if (dl_contacts_count(pos, rad, n, p->width, nc, &err) != DL_OK) goto fail;
      for (long i = 0; i < n; i++) {
        nratt[i] += nc[i] <= DL_RATTLER_MAX_CONTACTS;
        if (t == 0) loaded0 += nc[i] > DL_RATTLER_MAX_CONTACTS;
      }
      if (t == 0 && 2 * loaded0 < n) {
        fprintf(stderr, "dilato-msd: %s: only %ld of %ld grains have >= 2 contacts at frame %ld "
                        "(positions and radii are not a packing at rest): rattlers not set apart\n",
                path, loaded0, n, o->skip);
        use_r = 0;
      }
    }
    for (long i = 0; i < n; i++) { /* path length: the mobility compared with neighbours */
      if (t == 0) {
        pos0[2 * i] = pos[2 * i];
        pos0[2 * i + 1] = pos[2 * i + 1];
      } else {
        plen[i] += hypot(pos[2 * i] - prev[2 * i], pos[2 * i + 1] - prev[2 * i + 1]);
      }
      prev[2 * i] = pos[2 * i];
      prev[2 * i + 1] = pos[2 * i + 1];
    }
    for (long i = 0; i < n; i++) {
      xs[(size_t)i * (size_t)T + (size_t)t] = pos[2 * i];
      if (o->assign_first ? t == 0 : 1) h[i] += pos[2 * i + 1];
      if (pos[2 * i + 1] > ymax) ymax = pos[2 * i + 1];
    }
  }
  if (!o->assign_first)
    for (long i = 0; i < n; i++) h[i] /= (double)T;
  long ns = (long)ceil((ymax + 1e-9) / o->dh);
  if (ns < 1) ns = 1;
  msd = malloc((size_t)ns * (size_t)T * sizeof *msd);
  count = malloc((size_t)ns * sizeof *count);
  msdr = malloc((size_t)ns * (size_t)T * sizeof *msdr);
  countr = malloc((size_t)ns * sizeof *countr);
  pool = calloc((size_t)T, sizeof *pool);
  if (!msd || !count || !msdr || !countr || !pool) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory (%ld slices)", path, ns);
    goto fail;
  }
  /* a grain that is a rattler in >= rattler_frac of the frames used is set apart: its
   * slice MSD is computed separately (h = NaN takes a grain out of dl_msd_slices) */
  long nr_tot = 0;
  if (use_r) { /* loose often enough, and a path > 5 x its neighbours' (rattlers.c) */
    for (long i = 0; i < n; i++) cand[i] = (double)nratt[i] >= o->rattler_frac * (double)T;
    if (dl_rattlers_outliers(pos0, rad, n, plen, DL_RATTLER_FACTOR, DL_RATTLER_SHELL, cand, isr,
                             &err) != DL_OK)
      goto fail;
  }
  long nsel = n;
  if (o->dmax > 0) { /* a size class: the others leave every slice (h = NaN) */
    if (!rad) {
      dl_error_set(&err, DL_ERR_SERIES, "%s: --diameters: the series has no radius dataset", path);
      goto fail;
    }
    nsel = 0;
    for (long i = 0; i < n; i++) {
      const int in = 2 * rad[i] >= o->dmin && 2 * rad[i] < o->dmax;
      if (!in) h[i] = NAN, isr[i] = 0;
      nsel += in;
    }
    fprintf(stderr, "dilato-msd: %s: %ld of %ld grains have a rest diameter in [%g, %g)\n", path, nsel, n,
            o->dmin, o->dmax);
    if (!nsel) {
      dl_error_set(&err, DL_ERR_ARG, "%s: --diameters %g:%g: no grain of that size", path, o->dmin, o->dmax);
      goto fail;
    }
  }
  for (long i = 0; i < n; i++) {
    int r = isr[i];
    hr[i] = r ? h[i] : NAN;
    if (r) {
      h[i] = NAN;
      nr_tot++;
    }
  }
  if (dl_msd_slices(xs, h, n, T, 0.0, o->dh, ns, msd, count, &err) != DL_OK) goto fail;
  if (dl_msd_slices(xs, hr, n, T, 0.0, o->dh, ns, msdr, countr, &err) != DL_OK) goto fail;
  for (long k = 0, c = 0; k < ns; k++) /* all rattlers pooled, for the plot */
    if (countr[k] > 0) {
      c += countr[k];
      for (long m = 0; m < T; m++)
        pool[m] += (msdr[(size_t)k * (size_t)T + (size_t)m] - pool[m]) * (double)countr[k] / (double)c;
    }
  if (use_r)
    fprintf(stderr, "dilato-msd: %s: %ld rattler(s) (<= %d contact in >= %g of the frames used and a "
                    "path > %g x the neighbours') set apart (msd_rattlers_*.tsv)\n", path, nr_tot,
            DL_RATTLER_MAX_CONTACTS, o->rattler_frac, DL_RATTLER_FACTOR);
  for (long m = 0; m < T; m++) tau[m] = (double)m;
  /* stress profile averaged over the frames used (optional) */
  if (p->nslices > 0 && p->slice_height > 0) {
    syy = calloc((size_t)p->nslices, sizeof *syy);
    prof = malloc((size_t)p->nslices * sizeof *prof);
    if (!syy || !prof) {
      dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
      goto fail;
    }
    for (long f = o->skip; f < F; f++) {
      enum dl_status st = dl_series_read_profile(s, "stress_yy", f, prof, &err);
      if (st == DL_ERR_NOTFOUND) {
        free(syy);
        syy = NULL;
        break;
      }
      if (st != DL_OK) goto fail;
      for (long k = 0; k < p->nslices; k++) syy[k] += prof[k] / (double)T;
    }
  }
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(name, sizeof name, "msd_%s.tsv", run);
  FILE *f = dl_tool_open(dir, name, &err);
  if (!f) goto fail;
  fprintf(f, "tau_frames");
  for (long k = 0; k < ns; k++) fprintf(f, "\tmsd_h%.3g_d2", (k + 0.5) * o->dh);
  fputc('\n', f);
  for (long m = 1; m < T; m++) {
    fprintf(f, "%ld", m);
    for (long k = 0; k < ns; k++) fprintf(f, "\t%.10g", msd[(size_t)k * (size_t)T + (size_t)m]);
    fputc('\n', f);
  }
  if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;
  snprintf(name, sizeof name, "msd_rattlers_%s.tsv", run);
  f = dl_tool_open(dir, name, &err);
  if (!f) goto fail;
  fprintf(f, "tau_frames\tmsd_all_rattlers_d2");
  for (long k = 0; k < ns; k++)
    if (countr[k] > 0) fprintf(f, "\tmsd_h%.3g_d2", (k + 0.5) * o->dh);
  fputc('\n', f);
  for (long m = 1; m < T; m++) {
    fprintf(f, "%ld\t%.10g", m, nr_tot ? pool[m] : NAN);
    for (long k = 0; k < ns; k++)
      if (countr[k] > 0) fprintf(f, "\t%.10g", msdr[(size_t)k * (size_t)T + (size_t)m]);
    fputc('\n', f);
  }
  if (dl_tool_close(f, dir, name, &err) != DL_OK) goto fail;

  double s0 = o->s0, s1 = o->s1, l0 = o->l0, l1 = o->l1;
  if (!o->have_long) {
    l0 = floor(T / 10.0);
    l1 = floor(T / 4.0);
  }
  if (first)
    fprintf(fits, "run\tamplitude\twidth_d\tslice\th_d\tngrains\talpha1\talpha1_err\talpha2\t"
                  "alpha2_err\tD_d2_per_frame\tD_err\tplateau_d2\tsigma_yy\tx_scaled\tD_sigma\t"
                  "D_resolved\tnrattlers\trattler_msd_lag1_d2\tmsd_lag1_d2\n");
  long fitted = 0, unresolved = 0;
  for (long k = 0; k < ns; k++) {
    if (count[k] < o->min_grains) continue;
    const double *row = msd + (size_t)k * (size_t)T;
    struct dl_fit_line a1 = {0}, a2 = {0};
    struct dl_diffusion dif = {0};
    struct dl_error e2 = {0};
    int ok1 = dl_fit_line_window(tau, row, T, s0, s1, 1, &a1, &e2) == DL_OK;
    int ok2 = dl_fit_line_window(tau, row, T, l0, l1, 1, &a2, &e2) == DL_OK;
    int okd = dl_msd_diffusion(tau, row, T, l0, l1, &dif, &e2) == DL_OK;
    double hk = (k + 0.5) * o->dh, sig = NAN;
    if (syy) {
      long j = dl_profile_slice(hk, 0.0, p->slice_height, p->nslices);
      if (j >= 0) sig = syy[j];
    }
    double xsc = pow(hk * p->amplitude / p->width, 4) * p->kn * p->diameter;
    /* D is resolved when the slope is above twice its standard error (a D <= 0 is not a
     * diffusion coefficient: the long window is then noise or a plateau) */
    int dres = okd && dif.D > 2 * dif.D_err;
    if (okd && !dres) unresolved++;
    fprintf(fits, "%s\t%g\t%g\t%ld\t%g\t%ld\t%.6g\t%.3g\t%.6g\t%.3g\t%.6g\t%.3g\t%.6g\t%.6g\t%.6g\t%.6g"
                  "\t%d\t%ld\t%.6g\t%.6g\n",
            run, p->amplitude, p->width, k, hk, count[k], ok1 ? a1.slope : NAN,
            ok1 ? a1.slope_err : NAN, ok2 ? a2.slope : NAN, ok2 ? a2.slope_err : NAN,
            okd ? dif.D : NAN, okd ? dif.D_err : NAN, okd ? dif.c : NAN, sig, xsc,
            okd ? dif.D * fabs(sig) : NAN, dres, countr[k],
            countr[k] > 0 && T > 1 ? msdr[(size_t)k * (size_t)T + 1] : NAN, T > 1 ? row[1] : NAN);
    fitted++;
  }
  if (fitted == 0)
    fprintf(stderr, "dilato-msd: %s: no slice holds >= %ld grains; nothing fitted\n", path,
            o->min_grains);
  fprintf(stderr, "dilato-msd: %s: %ld grains, %ld frames used, %ld slices, windows short %g:%g "
                  "long %g:%g frames\n", path, n, T, ns, s0, s1, l0, l1);
  if (unresolved)
    fprintf(stderr, "dilato-msd: %s: D not resolved (D <= 2 x its error) in %ld slice(s): "
                    "D_resolved = 0, left out of the D plots\n", path, unresolved);
  if (l0 < 100)
    fprintf(stderr, "dilato-msd: %s: note: the long window starts at tau = %g frames; the paper "
                    "fits alpha2 and D at tau >~ 100 cycles (%ld frames used: 1000 cycles give "
                    "98:245)\n", path, l0, T);
  double fpc = dl_tool_frames_per_cycle(s);
  if (isfinite(fpc) && fabs(fpc - 1) > 1e-9)
    fprintf(stderr, "dilato-msd: %s: note: %.3g frames per cycle (tau is in frames)\n", path, fpc);
  if (o->plot) {
    /* about 12 slices from bottom to top, coloured by height (palette, with its key) */
    static char body[65536];
    long stepk = ns > 12 ? (ns + 11) / 12 : 1;
    int k0 = snprintf(body, sizeof body,
                      "set output 'msd_%s.png'\n@LOGXY\nset xlabel 'τ [%s]'\n"
                      "set ylabel '⟨Δx²⟩ [d²]'\nset autoscale xfix\nset cblabel 'h [d] (slice centre)'\n"
                      "set cbrange [0:%g]\nset key bottom right\n"
                      "set title 'ΔT = %g: horizontal MSD per slice of %g d (one slice in %ld)'\n"
                      "set arrow 1 from %g, graph 0 to %g, graph 1 nohead dt 3 lc rgb 'grey50'\n"
                      "set arrow 2 from %g, graph 0 to %g, graph 1 nohead dt 3 lc rgb 'grey50'\n"
                      "set arrow 3 from %g, graph 0 to %g, graph 1 nohead dt 2 lc rgb 'grey30'\n"
                      "set arrow 4 from %g, graph 0 to %g, graph 1 nohead dt 2 lc rgb 'grey30'\n"
                      "plot ",
                      run, isfinite(fpc) && fabs(fpc - 1) > 1e-9 ? "frames" : "cycles", ns * o->dh,
                      p->amplitude, o->dh, stepk, s0, s0, s1, s1, l0, l0, l1, l1);
    for (long k = 0; k < ns && k0 > 0 && (size_t)k0 < sizeof body; k += stepk) {
      if (count[k] < o->min_grains) continue;
      k0 += snprintf(body + k0, sizeof body - (size_t)k0,
                     "'msd_%s.tsv' using 1:%ld with lines lw 2 lc palette cb %g notitle, ", run, k + 2,
                     (k + 0.5) * o->dh);
    }
    if (k0 > 0 && (size_t)k0 < sizeof body)
      snprintf(body + k0, sizeof body - (size_t)k0,
               "NaN with lines lt 8 dt 3 title 'fit windows: α1 (dotted), α2 and D (dashed)'%s%s%s\n",
               nr_tot ? ", 'msd_rattlers_" : "", nr_tot ? run : "",
               nr_tot ? ".tsv' using 1:2 with lines lw 2 dt 2 lc rgb 'black' title 'rattlers, all heights'" : "");
    snprintf(name, sizeof name, "msd_%s", run);
    if (dl_tool_gnuplot(dir, name, body, &err) != DL_OK) goto fail;
    size_t used = strlen(plot_master);
    snprintf(plot_master + used, pm_size - used,
             "%s'msd_fits.tsv' using (strcol(1) eq '%s' && $17 == 1 ? $15 : NaN):16 with points "
             "title 'ΔT = %g'", used ? ", " : "", run, p->amplitude);
    used = strlen(plot_D);
    snprintf(plot_D + used, sizeof plot_D - used,
             "%s'msd_fits.tsv' using (strcol(1) eq '%s' && $17 == 1 ? $5 : NaN):11:12 with "
             "yerrorbars title 'ΔT = %g'", used ? ", " : "", run, p->amplitude);
    used = strlen(plot_alpha);
    snprintf(plot_alpha + used, sizeof plot_alpha - used,
             "%s'msd_fits.tsv' using (strcol(1) eq '%s' ? $5 : NaN):7:8 with yerrorbars lt %d "
             "title 'α1, ΔT = %g', '' using (strcol(1) eq '%s' ? $5 : NaN):9:10 with yerrorbars lt %d "
             "pt 6 title 'α2, ΔT = %g'", used ? ", " : "", run, 2 * nplot + 1, p->amplitude, run,
             2 * nplot + 2, p->amplitude);
    nplot++;
  }
  rc = DL_TOOL_OK;
fail:
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-msd: %s\n", err.msg);
  free(xs), free(h), free(pos), free(msd), free(tau), free(count), free(syy), free(prof);
  free(hr), free(msdr), free(pool), free(countr), free(nratt), free(nc), free(plen), free(pos0),
      free(prev), free(cand), free(isr);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  switch (c) {
    case 's': return dl_tool_parse_long(arg, &o->skip) || o->skip < 0;
    case 'D': return dl_tool_parse_double(arg, &o->dh) || !(o->dh > 0);
    case 'a':
      if (!strcmp(arg, "first")) o->assign_first = 1;
      else if (!strcmp(arg, "mean")) o->assign_first = 0;
      else return 1;
      return 0;
    case 'S': return dl_tool_parse_range(arg, &o->s0, &o->s1) || !(o->s0 > 0);
    case 'L': o->have_long = 1; return dl_tool_parse_range(arg, &o->l0, &o->l1) || !(o->l0 > 0);
    case 'm': return dl_tool_parse_long(arg, &o->min_grains) || o->min_grains < 1;
    case 'R': return dl_tool_parse_double(arg, &o->rattler_frac) || !(o->rattler_frac > 0 && o->rattler_frac <= 1);
    case 'K': o->keep_rattlers = 1; return 0;
    case 'd': return dl_tool_parse_range(arg, &o->dmin, &o->dmax) || !(o->dmin >= 0 && o->dmax > o->dmin);
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .skip = 20, .min_grains = 5, .dh = 1, .s0 = 1, .s1 = 10,
                   .rattler_frac = 0.1};
  static const struct option lo[] = {{"skip", 1, 0, 's'}, {"slice", 1, 0, 'D'}, {"assign", 1, 0, 'a'},
                                     {"short", 1, 0, 'S'}, {"long", 1, 0, 'L'}, {"min-grains", 1, 0, 'm'},
                                     {"rattler-frac", 1, 0, 'R'}, {"keep-rattlers", 0, 0, 'K'},
                                     {"diameters", 1, 0, 'd'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-msd", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  char dir[DL_TOOL_PATH_MAX];
  struct dl_error err = {0};
  int st0 = dl_tool_start("dilato-msd", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  FILE *fits = dl_tool_open(dir, "msd_fits.tsv", &err);
  if (!fits) {
    fprintf(stderr, "dilato-msd: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  int rc = DL_TOOL_OK;
  static char master[16384];
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir, fits, a == optind, master, sizeof master) != DL_TOOL_OK)
      rc = DL_TOOL_FAIL;
  if (dl_tool_close(fits, dir, "msd_fits.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-msd: %s\n", err.msg);
    return DL_TOOL_FAIL;
  }
  if (o.plot && master[0]) {
    static char body[60000];
    snprintf(body, sizeof body,
             "set output 'msd_alpha.png'\nset xlabel 'h [d]'\nset ylabel 'MSD exponent'\n"
             "set key top left\nset yrange [-0.2:2.2]\n"
             "set title 'Fig. 3b: α1 (short lags, filled) and α2 (long lags, open) per slice'\n"
             "plot %s, 1 with lines lt 11 dt 2 notitle\nset autoscale\n"
             "set output 'msd_D.png'\n@LOGY\nset ylabel 'D [d²/cycle]'\n"
             "set title 'Fig. 4 inset: D per slice (resolved slices: D > 2 × its error)'\n"
             "plot %s\n"
             "set output 'msd_master.png'\n@LOGXY\nset key top left\n"
             "set xlabel '(h ΔT / L)⁴ k_n d [m d/τ²]'\nset ylabel 'D · |σ_yy| [d²/cycle · m/τ²]'\n"
             "set title 'Fig. 4: diffusion rescaled by the pressure'\nplot %s\n",
             plot_alpha, plot_D, master);
    if (dl_tool_gnuplot(dir, "msd_fits", body, &err) != DL_OK) {
      fprintf(stderr, "dilato-msd: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    }
  }
  return rc;
}
