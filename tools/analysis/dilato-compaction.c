/* dilato-compaction — global dynamics of Fig. 1 across runs: φ(n) − φ0, Δφ after n cycles,
 * jumps vs continuous, ΔT_c from each run's parameters, and Δφ/Δφ_p vs ΔT/ΔT_c. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-compaction [options] SERIES.h5 [SERIES.h5 ...]\n"
          "Packing fraction vs cycles, compaction regime, dphi/dphi_p vs dT/dT_c across runs.\n"
          "  --out DIR          output folder (default: folder of the first series)\n"
          "  --no-plot          write tables only\n"
          "  --cycles N         dphi after N cycles from the first frame (default: last frame)\n"
          "  --top-frac F       share of increments counted as the largest (default 0.05)\n"
          "  --jump-threshold S jumps when the largest carry >= S of the increase (default 0.5)\n"
          "  --noise-k K        jump = increment > median + K x noise (default 5)\n"
          "  --low-factor X     dphi_p = mean dphi of runs with dT/dT_c <= X x the smallest\n"
          "                     (default 1.5)\n"
          "  --help             this text\n"
          "Tables: compaction_RUN.tsv, compaction_summary.tsv. Frames are taken as cycles\n"
          "(the 'cycle' observable labels them when stored).\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct run {
  char name[256];
  double amp, dtc, x, phi0, dphi, norm;
  long ncyc;
  struct dl_jumps j;
  double kn, kt, mu;
};

int main(int argc, char **argv) {
  const char *out = NULL;
  int plot = 1;
  long cycles = -1;
  double low = 1.5;
  struct dl_jump_opts jo = dl_jump_opts_default();
  static const struct option lo[] = {{"out", 1, 0, 'o'},        {"no-plot", 0, 0, 'n'},
                                     {"cycles", 1, 0, 'c'},     {"top-frac", 1, 0, 't'},
                                     {"jump-threshold", 1, 0, 'j'}, {"noise-k", 1, 0, 'k'},
                                     {"low-factor", 1, 0, 'l'}, {"help", 0, 0, 'H'},
                                     {0, 0, 0, 0}};
  int c, li = 0;
  while ((c = getopt_long(argc, argv, "", lo, &li)) != -1) {
    int bad = 0;
    switch (c) {
      case 'o': out = optarg; break;
      case 'n': plot = 0; break;
      case 'c': bad = dl_tool_parse_long(optarg, &cycles) || cycles < 2; break;
      case 't': bad = dl_tool_parse_double(optarg, &jo.top_frac) || !(jo.top_frac > 0 && jo.top_frac <= 1); break;
      case 'j': bad = dl_tool_parse_double(optarg, &jo.jump_threshold) || !(jo.jump_threshold > 0 && jo.jump_threshold <= 1); break;
      case 'k': bad = dl_tool_parse_double(optarg, &jo.noise_k) || !(jo.noise_k >= 0); break;
      case 'l': bad = dl_tool_parse_double(optarg, &low) || !(low >= 1); break;
      case 'H': usage(stdout); return DL_TOOL_OK;
      default: usage(stderr); return DL_TOOL_USAGE;
    }
    if (bad) {
      fprintf(stderr, "dilato-compaction: bad value '%s' for --%s\n", optarg, lo[li].name);
      return DL_TOOL_USAGE;
    }
  }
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
    if (dl_tool_open_series(path, 3, &s, &err) != DL_OK ||
        dl_tool_scalar(s, "phi", 0, &phi, &err) != DL_OK ||
        dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
      free(phi);
      dl_series_free(s);
      continue;
    }
    const struct dl_series_params *p = dl_series_get_params(s);
    long F = dl_series_nframes(s), last = F - 1;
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
    dl_tool_run_name(path, r->name, sizeof r->name);
    r->amp = p->amplitude;
    r->kn = p->kn, r->kt = p->kt, r->mu = p->mu;
    r->dtc = dl_compaction_dtc(p->density, p->diameter, p->gravity, p->kn, p->kt, p->mu);
    r->x = r->amp / r->dtc;
    r->phi0 = phi[0];
    r->dphi = phi[last] - phi[0];
    r->ncyc = last;
    if (dl_compaction_classify(phi, last + 1, &jo, &r->j, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s: %s\n", path, err.msg);
      rc = DL_TOOL_FAIL;
      free(phi), free(cyc);
      dl_series_free(s);
      continue;
    }
    char name[512];
    snprintf(name, sizeof name, "compaction_%s.tsv", r->name);
    FILE *f = dl_tool_open(dir, name, &err);
    if (f) {
      fprintf(f, "frame\tcycle\tphi\tphi_minus_phi0\n");
      for (long fr = 0; fr < F; fr++)
        fprintf(f, "%ld\t%.0f\t%.10g\t%.6g\n", fr, cyc[fr], phi[fr], phi[fr] - phi[0]);
    }
    if (!f || dl_tool_close(f, dir, name, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    } else if (plot) {
      size_t u = strlen(plotphi);
      snprintf(plotphi + u, sizeof plotphi - u, "%s'%s' using 2:4 with lines title '%s (%s)'",
               u ? ", " : "", name, r->name, dl_compaction_regime_str(r->j.regime));
    }
    ok++;
    free(phi), free(cyc);
    dl_series_free(s);
  }
  double *x = malloc((size_t)(ok ? ok : 1) * sizeof *x), *dp = malloc((size_t)(ok ? ok : 1) * sizeof *dp);
  double *nm = malloc((size_t)(ok ? ok : 1) * sizeof *nm), pp = NAN;
  long nlow = 0;
  for (long i = 0; i < ok; i++) x[i] = runs[i].x, dp[i] = runs[i].dphi, nm[i] = NAN;
  if (ok > 0 && dl_compaction_normalize(x, dp, ok, low, nm, &pp, &nlow, &err) != DL_OK)
    fprintf(stderr, "dilato-compaction: %s (dphi/dphi_p left NaN)\n", err.msg);
  FILE *sf = dl_tool_open(dir, "compaction_summary.tsv", &err);
  if (!sf) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    free(runs), free(x), free(dp), free(nm);
    return DL_TOOL_FAIL;
  }
  fprintf(sf, "run\tamplitude\tkn\tkt\tmu\tdTc\tdT_over_dTc\tphi0\tn_cycles\tdphi\tdphi_over_dphi_p\t"
              "top_share\tnjumps\tnoise\tregime\n");
  for (long i = 0; i < ok; i++) {
    struct run *r = &runs[i];
    fprintf(sf, "%s\t%g\t%g\t%g\t%g\t%.6g\t%.6g\t%.8g\t%ld\t%.6g\t%.6g\t%.4g\t%ld\t%.3g\t%s\n",
            r->name, r->amp, r->kn, r->kt, r->mu, r->dtc, r->x, r->phi0, r->ncyc, r->dphi, nm[i],
            r->j.top_share, r->j.njumps, r->j.noise, dl_compaction_regime_str(r->j.regime));
  }
  if (dl_tool_close(sf, dir, "compaction_summary.tsv", &err) != DL_OK) {
    fprintf(stderr, "dilato-compaction: %s\n", err.msg);
    rc = DL_TOOL_FAIL;
  }
  if (ok > 0) fprintf(stderr, "dilato-compaction: %ld run(s); dphi_p = %g from %ld lowest-amplitude run(s)\n", ok, pp, nlow);
  if (plot && plotphi[0]) {
    static char body[20000];
    snprintf(body, sizeof body,
             "set output 'compaction_phi.png'\nset xlabel 'n [cycles]'\nset ylabel 'phi - phi0'\n"
             "plot %s\n"
             "set output 'compaction_master.png'\nset logscale x\nset xlabel 'dT / dT_c'\n"
             "set ylabel 'dphi / dphi_p'\nset arrow from 1, graph 0 to 1, graph 1 nohead dt 2\n"
             "plot 'compaction_summary.tsv' using 7:11 with points pt 7 title 'runs'\n",
             plotphi);
    if (dl_tool_gnuplot(dir, "compaction", body, &err) != DL_OK) {
      fprintf(stderr, "dilato-compaction: %s\n", err.msg);
      rc = DL_TOOL_FAIL;
    }
  }
  free(runs), free(x), free(dp), free(nm);
  return rc;
}
