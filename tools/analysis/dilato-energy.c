/* dilato-energy — the energy budget per cycle of a run made with output.energy_budget
 * (docs/analysis.md, "The energy budget"): from the series' cumulative works and the
 * energies at the frames of phase 0, one row per cycle (per snapshot interval) with the
 * work of the dilation drive, of gravity, of normal damping and of friction (pairs and
 * walls apart), the changes of kinetic and spring energies, the friction dissipation and
 * the residual of the balance; and a summary over a window of cycles. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/series.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-energy [options] SERIES.h5 [...]\n"
          "The energy budget per cycle of a run made with output.energy_budget = true.\n"
          "  --out DIR        output folder (default: folder of the first series)\n"
          "  --from C         first cycle of the summary window (default 0)\n"
          "  --to C           end of the summary window, exclusive (default: the last cycle)\n"
          "  -h, --help       this text\n"
          "  -V, --version    version and commit of this build\n"
          "Table: energy_RUN.tsv, one row per cycle between two frames at phase 0 (a row\n"
          "spans snapshot_every cycles), printed on stdout too:\n"
          "  cycle ncycles W_drive W_g D_damp W_t_pairs W_t_walls dKE dU_n dU_t_pairs dU_t_walls\n"
          "  D_fric_pairs D_fric_walls residual residual/W_drive\n"
          "W are works done on the grains over the row, W_g = -dU_g, D_damp the energy the\n"
          "normal damping dissipated, D_fric = W_drive_t - W_t - dU_t the energy friction\n"
          "dissipated, W_drive_t the part of W_drive the tangential springs took (with\n"
          "contact.kt_scaling = \"reff\", whose k_t changes with the dilation; 0 otherwise);\n"
          "residual = dKE + dU_n + dU_t_pairs + dU_t_walls + dU_g - (W_drive - D_damp\n"
          "- D_fric_pairs - D_fric_walls + W_drag): the discretisation error.\n"
          "Energy unit: mass d^2 / time^2 (the series' units). Then a line\n"
          "  summary cycles FROM-TO ... the same columns summed over the window.\n"
          "Exit: 0 ok, 1 error (a series without the budget: run it with\n"
          "output.energy_budget = true), 2 bad arguments.\n");
}

struct opts {
  const char *out;
  long from, to; /* to < 0: the last cycle */
};

enum { C_DRIVE, C_DAMP, C_TP, C_TW, C_DRAG, C_UG, C_UN, C_UTP, C_UTW, C_KE, C_TDP, C_TDW, NCH };
static const char *const CH[NCH] = {"energy_drive",
                                    "energy_damping",
                                    "energy_tangential_pairs",
                                    "energy_tangential_walls",
                                    "energy_drag",
                                    "energy_gravity",
                                    "energy_normal_springs",
                                    "energy_tangential_springs_pairs",
                                    "energy_tangential_springs_walls",
                                    "ke",
                                    /* with contact.kt_scaling = "reff" only (else 0) */
                                    "energy_drive_tangential_pairs",
                                    "energy_drive_tangential_walls"};
#define NCH_REQUIRED C_TDP
enum { R_DRIVE, R_WG, R_DAMP, R_TP, R_TW, R_DKE, R_DUN, R_DUTP, R_DUTW, R_DFP, R_DFW, R_RES, NR };

/* The columns of the interval from frame a to frame b (v[C_TDP], v[C_TDW] NULL: the series
 * has no tangential drive: its k_t was constant, and the formulas drop those terms). */
static void row(double *const v[NCH], long a, long b, double *r) {
  const int td = v[C_TDP] != NULL;
#define D(c) (v[c][b] - v[c][a])
  r[R_DRIVE] = D(C_DRIVE);
  r[R_WG] = -D(C_UG);
  r[R_DAMP] = D(C_DAMP);
  r[R_TP] = D(C_TP);
  r[R_TW] = D(C_TW);
  r[R_DKE] = D(C_KE);
  r[R_DUN] = D(C_UN);
  r[R_DUTP] = D(C_UTP);
  r[R_DUTW] = D(C_UTW);
  r[R_DFP] = -D(C_TP) - D(C_UTP);
  r[R_DFW] = -D(C_TW) - D(C_UTW);
  if (td) { /* D_fric = W_drive_t - W_t - dU_t */
    r[R_DFP] += D(C_TDP);
    r[R_DFW] += D(C_TDW);
  }
  /* = dKE + dU_n + dU_t + dU_g - (W_drive - D_damp - D_fric + W_drag) */
  const double wdn = td ? D(C_DRIVE) - D(C_TDP) - D(C_TDW) : D(C_DRIVE); /* the normal springs' part */
  r[R_RES] = D(C_KE) + D(C_UN) + D(C_UG) - (wdn - D(C_DAMP) + D(C_TP) + D(C_TW) + D(C_DRAG));
#undef D
}

static void put(FILE *f, const double *r) {
  for (int k = 0; k < NR; k++) fprintf(f, "\t%.9g", r[k]);
  fprintf(f, "\t%.4g\n", r[R_DRIVE] != 0.0 ? r[R_RES] / r[R_DRIVE] : NAN);
}

static int analyse(const char *path, const struct opts *o, const char *dir) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  double *v[NCH] = {0}, *cyc = NULL, *ph = NULL;
  int rc = DL_TOOL_FAIL;
  FILE *f = NULL;
  char run[256], name[512];
  dl_tool_run_name(path, run, sizeof run);
  snprintf(name, sizeof name, "energy_%s.tsv", run);
  if (dl_tool_open_series(path, 1, &s, &err) != DL_OK) goto fail;
  for (int c = 0; c < NCH; c++)
    if (dl_tool_scalar(s, CH[c], 0, &v[c], &err) != DL_OK) {
      if (err.status == DL_ERR_NOTFOUND && c >= NCH_REQUIRED) { /* a constant k_t: no such drive */
        v[c] = NULL;
        continue;
      }
      if (err.status == DL_ERR_NOTFOUND)
        dl_error_set(&err, DL_ERR_NOTFOUND, "%s: no energy budget in this series (%s missing): run "
                     "the scene with output.energy_budget = true", path, CH[c]);
      goto fail;
    }
  if (dl_tool_scalar(s, "cycle", 0, &cyc, &err) != DL_OK ||
      dl_tool_scalar(s, "phase", 0, &ph, &err) != DL_OK)
    goto fail;
  const long F = dl_series_nframes(s);
  long *at = malloc((size_t)F * sizeof *at), na = 0; /* frames at phase 0 */
  if (!at) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  for (long k = 0; k < F; k++)
    if (ph[k] == 0.0) at[na++] = k;
  if (na < 2) {
    free(at);
    dl_error_set(&err, DL_ERR_SERIES, "%s: %ld frame(s) at phase 0: a budget per cycle needs two", path, na);
    goto fail;
  }
  if (!(f = dl_tool_open(dir, name, &err))) {
    free(at);
    goto fail;
  }
  static const char *const head = "cycle\tncycles\tW_drive\tW_g\tD_damp\tW_t_pairs\tW_t_walls\tdKE\tdU_n"
                                  "\tdU_t_pairs\tdU_t_walls\tD_fric_pairs\tD_fric_walls\tresidual"
                                  "\tresidual/W_drive\n";
  fputs(head, f);
  printf("# %s\n%s", path, head);
  const long first = (long)cyc[at[0]], last = (long)cyc[at[na - 1]];
  const long from = o->from, to = o->to < 0 || o->to > last ? last : o->to;
  double sum[NR] = {0};
  long used = 0;
  for (long q = 0; q + 1 < na; q++) {
    double r[NR];
    const long a = at[q], b = at[q + 1], c0 = (long)cyc[a], c1 = (long)cyc[b];
    row(v, a, b, r);
    fprintf(f, "%ld\t%ld", c0, c1 - c0);
    put(f, r);
    printf("%ld\t%ld", c0, c1 - c0);
    put(stdout, r);
    if (c0 >= from && c1 <= to) {
      for (int k = 0; k < NR; k++) sum[k] += r[k];
      used += c1 - c0;
    }
  }
  free(at);
  enum dl_status cs = dl_tool_close(f, dir, name, &err);
  f = NULL;
  if (cs != DL_OK) goto fail;
  if (used == 0) {
    dl_error_set(&err, DL_ERR_ARG, "%s: no whole row in the window of cycles %ld-%ld (the series has "
                 "cycles %ld-%ld)", path, from, to, first, last);
    goto fail;
  }
  printf("summary cycles %ld-%ld\t%ld", from, to, used);
  put(stdout, sum);
  fprintf(stderr, "dilato-energy: %s: %s/%s\n", path, dir, name);
  rc = DL_TOOL_OK;
fail:
  if (f) fclose(f);
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-energy: %s\n", err.msg);
  for (int c = 0; c < NCH; c++) free(v[c]);
  free(cyc);
  free(ph);
  dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  switch (c) {
    case 'f': return dl_tool_parse_long(arg, &o->from) || o->from < 0;
    case 't': return dl_tool_parse_long(arg, &o->to) || o->to < 1;
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.from = 0, .to = -1};
  static const struct option lo[] = {{"from", 1, 0, 'f'}, {"to", 1, 0, 't'}, {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-energy", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, NULL);
  if (pr >= 0) return pr;
  if (o.to >= 0 && o.to <= o.from) {
    fprintf(stderr, "dilato-energy: --to %ld must exceed --from %ld\n", o.to, o.from);
    return DL_TOOL_USAGE;
  }
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-energy", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  int rc = DL_TOOL_OK;
  for (int a = optind; a < argc; a++)
    if (analyse(argv[a], &o, dir) != DL_TOOL_OK) rc = DL_TOOL_FAIL;
  return rc;
}
