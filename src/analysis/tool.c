/* tool.c — shared plumbing of the analysis command-line tools (see tool.h). */
#include "tool.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dilato/dilato.h" /* DILATO_VERSION (macro only: no link to the simulation) */
#include "dilato_githash.h" /* generated at build time: DILATO_GIT_HASH */
#include "dilato/sweep.h"     /* the sweep folder layout (series library) */
#include "../dl_fs.h"       /* dl__mkdir_p (series library: no link to the simulation) */

enum dl_status dl_tool_outdir(const char *out, const char *series_path, char *buf, size_t size,
                              struct dl_error *err) {
  const char *pn;
  size_t pl, dl;
  if (out) {
    if (snprintf(buf, size, "%s", out) >= (int)size)
      return dl_error_set(err, DL_ERR_ARG, "--out %s: path too long", out);
  } else if (dl_sweep_point_of(series_path, &pn, &pl, &dl)) { /* a sweep: DIR/analysis */
    if (snprintf(buf, size, "%.*s%s" DL_SWEEP_ANALYSIS, (int)dl, series_path, dl ? "/" : "") >= (int)size)
      return dl_error_set(err, DL_ERR_ARG, "%s: path too long", series_path);
  } else {
    const char *slash = strrchr(series_path, '/');
    if (!slash)
      snprintf(buf, size, ".");
    else if (snprintf(buf, size, "%.*s", (int)(slash - series_path), series_path) >= (int)size)
      return dl_error_set(err, DL_ERR_ARG, "%s: path too long", series_path);
    if (!buf[0]) snprintf(buf, size, "/");
  }
  return dl__mkdir_p(buf, err);
}

void dl_tool_run_name(const char *series_path, char *buf, size_t size) {
  const char *pn;
  size_t pl, dl;
  if (dl_sweep_point_of(series_path, &pn, &pl, &dl)) { /* a sweep point: its name, not "series" */
    snprintf(buf, size, "%.*s", (int)pl, pn);
    return;
  }
  const char *base = strrchr(series_path, '/');
  base = base ? base + 1 : series_path;
  snprintf(buf, size, "%s", base);
  char *dot = strrchr(buf, '.');
  if (dot && dot != buf) *dot = 0;
}

FILE *dl_tool_open(const char *dir, const char *name, struct dl_error *err) {
  char path[DL_TOOL_PATH_MAX];
  if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path) {
    dl_error_set(err, DL_ERR_ARG, "%s/%s: path too long", dir, name);
    return NULL;
  }
  FILE *f = fopen(path, "w");
  if (!f) dl_error_set(err, DL_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
  return f;
}

enum dl_status dl_tool_close(FILE *f, const char *dir, const char *name, struct dl_error *err) {
  int bad = ferror(f);
  if (fclose(f) != 0) bad = 1;
  if (bad) return dl_error_set(err, DL_ERR_IO, "%s/%s: write failed", dir, name);
  return DL_OK;
}

/* The shared gnuplot preamble (written as dir/dilato.gp, loaded by every script the tools
 * write and by study/paper-scale/figures/plot.sh): terminal, fonts, UTF-8, a 12-colour line
 * palette, a continuous palette for curves coloured by height, key placement inside the
 * plot, and macros that switch log axes on with 1e%T tick labels. A script may set
 * dl_size ("W,H" in pixels) and dl_font ("Sans,11") before loading it. */
static const char preamble[] =
    "# dilato.gp: shared gnuplot preamble of the dilato analysis tools (written by them)\n"
    "if (!exists('dl_size')) dl_size = '900,650'\n"
    "if (!exists('dl_font')) dl_font = 'Sans,11'\n"
    "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    "  eval('set terminal pngcairo size '.dl_size.\" font '\".dl_font.\"' noenhanced\")\n"
    "} else {\n"
    "  eval('set terminal png size '.dl_size.' noenhanced')\n"
    "}\n"
    "set encoding utf8\n"
    "set datafile separator '\\t'\n"
    "set datafile missing 'nan'\n"
    "# 12 distinct line colours (Tableau 10 + 2), thicker lines, filled points\n"
    "set linetype 1 lc rgb '#1f77b4' lw 1.5 pt 7 ps 0.6\n"
    "set linetype 2 lc rgb '#d62728' lw 1.5 pt 5 ps 0.6\n"
    "set linetype 3 lc rgb '#2ca02c' lw 1.5 pt 9 ps 0.7\n"
    "set linetype 4 lc rgb '#ff7f0e' lw 1.5 pt 11 ps 0.7\n"
    "set linetype 5 lc rgb '#9467bd' lw 1.5 pt 13 ps 0.7\n"
    "set linetype 6 lc rgb '#8c564b' lw 1.5 pt 7 ps 0.6\n"
    "set linetype 7 lc rgb '#e377c2' lw 1.5 pt 5 ps 0.6\n"
    "set linetype 8 lc rgb '#7f7f7f' lw 1.5 pt 9 ps 0.7\n"
    "set linetype 9 lc rgb '#bcbd22' lw 1.5 pt 11 ps 0.7\n"
    "set linetype 10 lc rgb '#17becf' lw 1.5 pt 13 ps 0.7\n"
    "set linetype 11 lc rgb '#000000' lw 1.5 pt 6 ps 0.7\n"
    "set linetype 12 lc rgb '#aec7e8' lw 1.5 pt 4 ps 0.7\n"
    "set linetype cycle 12\n"
    "# curves coloured by height (bottom red ... top pink, as in the paper's Fig. 3)\n"
    "set palette defined (0 '#d62728', 0.2 '#ff7f0e', 0.4 '#bcbd22', 0.6 '#2ca02c', "
    "0.8 '#1f77b4', 1 '#e377c2')\n"
    "set key inside top left opaque box lc rgb 'grey70' samplen 2 spacing 1.1 font ',9'\n"
    "set grid back lc rgb 'grey90'\n"
    "set tics out nomirror\n"
    "set border 3\n"
    "LOGX = \"set logscale x; set format x '1e%T'\"\n"
    "LOGY = \"set logscale y; set format y '1e%T'\"\n"
    "LOGXY = \"set logscale xy; set format x '1e%T'; set format y '1e%T'\"\n"
    "NOLOG = \"unset logscale; set format x '% h'; set format y '% h'\"\n";

const char *dl_tool_gnuplot_preamble(void) { return preamble; }

static const char *tool_name = "dilato analysis"; /* set by dl_tool_start */
static int gnuplot_state = -1;                     /* -1 unknown, 0 absent, 1 found */

int dl_tool_have_gnuplot(void) {
  if (gnuplot_state >= 0) return gnuplot_state;
  gnuplot_state = 0;
  const char *path = getenv("PATH");
  if (!path) path = "/usr/bin:/bin";
  char dirbuf[DL_TOOL_PATH_MAX];
  for (const char *p = path; *p;) {
    const char *c = strchr(p, ':');
    size_t L = c ? (size_t)(c - p) : strlen(p);
    if (snprintf(dirbuf, sizeof dirbuf, "%.*s/gnuplot", (int)L, L ? p : ".") < (int)sizeof dirbuf &&
        access(dirbuf, X_OK) == 0) {
      gnuplot_state = 1;
      break;
    }
    if (!c) break;
    p = c + 1;
  }
  return gnuplot_state;
}

enum dl_status dl_tool_gnuplot(const char *dir, const char *name, const char *body,
                               struct dl_error *err) {
  if (strchr(dir, '\'') || strchr(name, '\''))
    return dl_error_set(err, DL_ERR_ARG, "%s: folder name with a quote: plot skipped", dir);
  char gp[512];
  snprintf(gp, sizeof gp, "%s.gp", name);
  FILE *f = dl_tool_open(dir, "dilato.gp", err);
  if (!f) return err ? err->status : DL_ERR_IO;
  fputs(preamble, f);
  enum dl_status st = dl_tool_close(f, dir, "dilato.gp", err);
  if (st != DL_OK) return st;
  f = dl_tool_open(dir, gp, err);
  if (!f) return err ? err->status : DL_ERR_IO;
  fprintf(f, "# written by %s; run in this folder: gnuplot %s\nload 'dilato.gp'\n%s", tool_name, gp,
          body);
  st = dl_tool_close(f, dir, gp, err);
  if (st != DL_OK) return st;
  if (!dl_tool_have_gnuplot()) {
    static int warned;
    if (!warned)
      fprintf(stderr, "%s: warning: gnuplot not found on PATH: tables and gnuplot scripts (*.gp) "
                      "written, no PNG drawn\n", tool_name);
    warned = 1;
    return DL_OK;
  }
  char cmd[DL_TOOL_PATH_MAX + 600];
  snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot '%s' 2>'%s.log'", dir, gp, name);
  int rc = system(cmd);
  if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0)
    return dl_error_set(err, DL_ERR_IO, "%s/%s: gnuplot failed (exit %d): see %s/%s.log", dir, gp,
                        rc == -1 ? -1 : WEXITSTATUS(rc), dir, name);
  return DL_OK;
}

void dl_tool_version(const char *tool, FILE *f) {
  /* the first line of `dilato --version`: NAME VERSION (COMMIT) */
  fprintf(f, "%s %s (%s)\n", tool, DILATO_VERSION, DILATO_GIT_HASH);
}

int dl_tool_parse_double(const char *s, double *out) {
  if (!s || !*s) return -1;
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (*end || errno || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

int dl_tool_parse_long(const char *s, long *out) {
  if (!s || !*s) return -1;
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (*end || errno) return -1;
  *out = v;
  return 0;
}

int dl_tool_parse_range(const char *s, double *a, double *b) {
  const char *c = s ? strchr(s, ':') : NULL;
  if (!c) return -1;
  char left[128];
  if ((size_t)(c - s) >= sizeof left) return -1;
  memcpy(left, s, (size_t)(c - s));
  left[c - s] = 0;
  if (dl_tool_parse_double(left, a) || dl_tool_parse_double(c + 1, b) || !(*a <= *b)) return -1;
  return 0;
}

int dl_tool_parse_list(const char *s, double *out, long max, long *n) {
  char buf[1024];
  if (!s || snprintf(buf, sizeof buf, "%s", s) >= (int)sizeof buf) return -1;
  long k = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (k >= max || dl_tool_parse_double(tok, &out[k])) return -1;
    k++;
  }
  if (k == 0) return -1;
  *n = k;
  return 0;
}

enum dl_status dl_tool_open_series(const char *path, long min_frames, struct dl_series **out,
                                   struct dl_error *err) {
  enum dl_status st = dl_series_open(path, out, err);
  if (st != DL_OK) {
    if (err && !strstr(err->msg, path)) dl_error_prefix(err, "%s", path);
    return st;
  }
  long nf = dl_series_nframes(*out);
  if (nf < min_frames) {
    dl_series_free(*out);
    *out = NULL;
    return dl_error_set(err, DL_ERR_SERIES, "%s: %ld frame(s), this analysis needs >= %ld", path,
                        nf, min_frames);
  }
  if (dl_series_ngrains(*out) < 1) {
    dl_series_free(*out);
    *out = NULL;
    return dl_error_set(err, DL_ERR_SERIES, "%s: no grains", path);
  }
  return DL_OK;
}

enum dl_status dl_tool_scalar(const struct dl_series *s, const char *name, int fallback_index,
                              double **out, struct dl_error *err) {
  long nf = dl_series_nframes(s);
  double *v = malloc((size_t)(nf > 0 ? nf : 1) * sizeof *v);
  if (!v) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  enum dl_status st = dl_series_read_scalar(s, name, v, err);
  if (st == DL_ERR_NOTFOUND && fallback_index) {
    for (long f = 0; f < nf; f++) v[f] = (double)f;
    st = DL_OK;
  }
  if (st != DL_OK) {
    free(v);
    return st;
  }
  *out = v;
  return DL_OK;
}

double dl_tool_frames_per_cycle(const struct dl_series *s) {
  const struct dl_series_params *p = dl_series_get_params(s);
  long nf = dl_series_nframes(s);
  if (!p || p->steps_per_cycle <= 0 || nf < 2) return NAN;
  long ds = dl_series_frame_step(s, nf - 1) - dl_series_frame_step(s, 0);
  if (ds <= 0) return NAN;
  return (double)(nf - 1) * (double)p->steps_per_cycle / (double)ds;
}

/* ------------------------------------------------------------------ sweep folders */

char **dl_tool_expanded_argv; /* see dl_tool_expand_sweeps */

static enum dl_status add_arg(char ***v, int *n, int *cap, const char *s, struct dl_error *err) {
  if (*n + 2 > *cap) {
    int nc = *cap ? 2 * *cap : 16;
    char **nv = realloc(*v, (size_t)nc * sizeof *nv);
    if (!nv) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    *v = nv;
    *cap = nc;
  }
  size_t L = strlen(s) + 1;
  char *d = malloc(L);
  if (!d) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  memcpy(d, s, L);
  (*v)[(*n)++] = d;
  (*v)[*n] = NULL;
  return DL_OK;
}

enum dl_status dl_tool_expand_sweeps(int *argc, char ***argv, int first, struct dl_error *err) {
  int any = 0;
  for (int a = first; a < *argc; a++) any |= dl_sweep_is_folder((*argv)[a]);
  if (!any) return DL_OK;
  char **v = NULL;
  int n = 0, cap = 0;
  enum dl_status st = DL_OK;
  for (int a = 0; a < *argc && st == DL_OK; a++) {
    const char *arg = (*argv)[a];
    if (a < first || !dl_sweep_is_folder(arg)) {
      st = add_arg(&v, &n, &cap, arg, err);
      continue;
    }
    struct dl_sweep_index ix;
    if ((st = dl_sweep_index_read(arg, &ix, err))) break;
    long found = 0, rows = ix.npoints;
    for (long p = 0; p < ix.npoints && st == DL_OK; p++) {
      char sp[DL_TOOL_PATH_MAX];
      struct stat sb;
      if (snprintf(sp, sizeof sp, "%s/%s/series.h5", arg, ix.folders[p]) >= (int)sizeof sp) {
        st = dl_error_set(err, DL_ERR_ARG, "%s: point %s: path too long", arg, ix.names[p]);
        break;
      }
      if (stat(sp, &sb) != 0) continue; /* a point that has not started cycling yet */
      found++;
      st = add_arg(&v, &n, &cap, sp, err);
    }
    dl_sweep_index_free(&ix);
    if (st == DL_OK && found == 0)
      st = dl_error_set(err, DL_ERR_NOTFOUND, "%s: sweep folder with %ld point(s), none has a "
                        "series.h5 yet", arg, rows);
  }
  if (st != DL_OK) {
    for (int k = 0; k < n; k++) free(v[k]);
    free(v);
    return st;
  }
  /* lives until the tool exits; an external global (a static that is only written
   * may be optimised away, and LeakSanitizer would then see the list as leaked) */
  dl_tool_expanded_argv = v;
  *argc = n;
  *argv = v;
  return DL_OK;
}

int dl_tool_start(const char *tool, int *argc, char ***argv, int first, const char *out, char *dir,
                  size_t dirsize, void (*usage)(FILE *)) {
  if (first >= *argc) {
    fprintf(stderr, "%s: no series given\n", tool);
    usage(stderr);
    return DL_TOOL_USAGE;
  }
  tool_name = tool;
  struct dl_error err = {0};
  if (dl_tool_expand_sweeps(argc, argv, first, &err) != DL_OK ||
      dl_tool_outdir(out, (*argv)[first], dir, dirsize, &err) != DL_OK) {
    fprintf(stderr, "%s: %s\n", tool, err.msg);
    return DL_TOOL_FAIL;
  }
  return DL_TOOL_OK;
}

/* ---------------------------------------------------------------- the command line */

int dl_tool_parse(const struct dl_tool_cli *cli, int argc, char **argv, const char **out, int *plot) {
  size_t k = 0;
  while (cli->options && cli->options[k].name) k++;
  struct option *all = calloc(k + 5, sizeof *all);
  if (!all) {
    fprintf(stderr, "%s: out of memory\n", cli->name);
    return DL_TOOL_FAIL;
  }
  if (k) memcpy(all, cli->options, k * sizeof *all);
  all[k++] = (struct option){"out", required_argument, 0, 'o'};
  if (plot) all[k++] = (struct option){"no-plot", no_argument, 0, 'n'};
  all[k++] = (struct option){"help", no_argument, 0, 'H'};
  all[k++] = (struct option){"version", no_argument, 0, 'V'};
  *out = NULL;
  if (plot) *plot = 1;
  tool_name = cli->name;
  int c, li = 0, rc = -1;
  while (rc < 0 && (c = getopt_long(argc, argv, "hV", all, &li)) != -1) {
    switch (c) {
      case 'o': *out = optarg; break;
      case 'n': *plot = 0; break;
      case 'h': /* -h as dilato -h */
      case 'H': cli->usage(stdout); rc = DL_TOOL_OK; break;
      case 'V': dl_tool_version(cli->name, stdout); rc = DL_TOOL_OK; break;
      case '?':
      case ':': cli->usage(stderr); rc = DL_TOOL_USAGE; break;
      default: {
        const int r = cli->option ? cli->option(cli->ctx, c, optarg) : 1;
        if (r == 1)
          fprintf(stderr, "%s: bad value '%s' for --%s\n", cli->name, optarg ? optarg : "", all[li].name);
        if (r) rc = DL_TOOL_USAGE;
      }
    }
  }
  free(all);
  return rc;
}
