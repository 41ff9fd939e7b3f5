/* test_analysis_tools.c — end to end: write a tiny synthetic series with the writer API,
 * run every analysis tool on it with --no-plot and check exit codes, tables and a few
 * numbers with known answers; bad arguments exit 2, a missing file exits 1 naming it.
 *
 * argv[1..6]: paths of dilato-compaction, -profile, -msd, -pdf, -hotspots, -trajectory.
 * The series: 100 grains on a 10×10 lattice (spacing 1) in a column of width 10; x does a
 * random walk with D = 1e-4 d²/frame, y stays put; φ rises by 8 jumps; σ_yy = −20 below
 * h = 4 and rises linearly above; grain 0 moves +0.5 in x during frames 30..35. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dilato/dilato.h" /* DILATO_VERSION */
#include "dilato/series.h"
#include "dl_test.h"

enum { NX = 10, NG = NX * NX, NF = 80, NSL = 12 };

static int run(const char *fmt, const char *a, const char *b) {
  char cmd[4096];
  snprintf(cmd, sizeof cmd, fmt, a, b);
  int rc = system(cmd);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int exists(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && sb.st_size > 0;
}

/* read the first data line's column col (0-based) of a TSV whose first column is key */
static double tsv_value(const char *path, const char *col_name, int line) {
  FILE *f = fopen(path, "r");
  if (!f) return NAN;
  char buf[8192];
  int col = -1, k = 0;
  if (fgets(buf, sizeof buf, f)) {
    char *save, *tok = strtok_r(buf, "\t\n", &save);
    for (; tok; tok = strtok_r(NULL, "\t\n", &save), k++)
      if (!strcmp(tok, col_name)) col = k;
  }
  double v = NAN;
  for (int l = 0; col >= 0 && l <= line && fgets(buf, sizeof buf, f); l++) {
    if (l < line) continue;
    char *save, *tok = strtok_r(buf, "\t\n", &save);
    for (k = 0; tok && k < col; k++) tok = strtok_r(NULL, "\t\n", &save);
    if (tok) v = strtod(tok, NULL);
  }
  fclose(f);
  return v;
}

/* the whole of a small text file (for messages a tool printed) */
static void slurp(const char *path, char *buf, size_t size) {
  buf[0] = 0;
  FILE *f = fopen(path, "r");
  if (!f) return;
  size_t got = fread(buf, 1, size - 1, f);
  buf[got] = 0;
  fclose(f);
}

static int count_str(const char *hay, const char *needle) {
  int n = 0;
  for (const char *p = strstr(hay, needle); p; p = strstr(p + 1, needle)) n++;
  return n;
}

/* packed = 1: a lattice with overlaps 1e-3 d (every grain has 3-4 contacts, walls
 * included), x jitter 1e-5 d per frame; grain 55 is shrunk to a loose grain (radius 0.3)
 * and rattles +0.03 d per frame in frames 30..35; the 2×2 block of grains 22, 23, 32, 33
 * moves as far, together (each keeps its contacts inside the block): the first is a
 * rattler, the block is hot. packed = 0: the series described at the top. */
/* the material family and compaction of the series written next (a second family for
 * the comparison at equal ΔT/ΔT_c of dilato-compaction) */
static double g_kt = 3.3e4, g_amp = 1e-3, g_jump = 1e-3;
static const char *g_scene = "# synthetic series of test_analysis_tools\n"; /* its scene text */

static int write_series_k(const char *path, int packed) {
  struct dl_series_params p = {.n = NG, .width = NX, .dt = 1e-4, .steps_per_cycle = 100,
                               .amplitude = g_amp, .kn = 1e5, .kt = g_kt, .mu = 0.3, .eta = 100,
                               .gravity = 9.81, .density = 4 / M_PI, .diameter = 1,
                               .wall_friction = 0.3, .slice_height = 1, .nslices = NSL,
                               .scene_text = g_scene};
  double radius[NG], pos[NG][2], sxx[NSL], syy[NSL], sxy[NSL];
  for (int i = 0; i < NG; i++) {
    radius[i] = packed ? 0.5005 : 0.5;
    pos[i][0] = i % NX + 0.5;
    pos[i][1] = i / NX + 0.5;
  }
  for (int k = 0; k < NSL; k++) {
    double h = k + 0.5;
    sxx[k] = sxy[k] = 0;
    syy[k] = h < 4 ? -20 : -20 + 3.0 * (h - 4);
  }
  if (packed) radius[55] = 0.3;
  struct dl_error err = {0};
  struct dl_series_writer *w = NULL;
  remove(path);
  if (dl_series_create(path, &p, radius, 0, &w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return -1;
  }
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 99UL);
  double phi = 0.81;
  for (long f = 0; f < NF; f++) {
    if (f % 10 == 5) phi += g_jump;
    struct dl_series_obs o = {.cycle = f, .phase = 0, .phi = phi, .ke = 0, .coordination = 4,
                              .height = NX, .sxx = sxx, .syy = syy, .sxy = sxy};
    if (dl_series_append(w, f * p.steps_per_cycle, (double)f * p.steps_per_cycle * p.dt,
                         &pos[0][0], NULL, &o, &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return -1;
    }
    for (int i = 0; i < NG; i++) pos[i][0] += gsl_ran_gaussian(r, packed ? 1e-5 : sqrt(2e-4));
    if (!packed && f >= 30 && f < 35) pos[0][0] += 0.1;
    if (packed && f >= 30 && f < 35) {
      pos[55][0] += 0.03;
      pos[22][0] += 0.03, pos[23][0] += 0.03, pos[32][0] += 0.03, pos[33][0] += 0.03;
    }
  }
  gsl_rng_free(r);
  if (dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return -1;
  }
  return 0;
}

static int write_series(const char *path) { return write_series_k(path, 0); }

int main(int argc, char **argv) {
  if (argc < 7) {
    fprintf(stderr, "usage: test_analysis_tools COMPACTION PROFILE MSD PDF HOTSPOTS TRAJECTORY\n");
    return 100;
  }
  const char *comp = argv[1], *prof = argv[2], *msd = argv[3], *pdf = argv[4], *hot = argv[5],
             *traj = argv[6];
  DL_CHECK(write_series("ana_e2e.h5") == 0);
  mkdir("ana_out", 0777);

  remove("ana_out/compaction_spread.tsv");
  DL_CHECK(run("%s --no-plot --out ana_out ana_e2e.h5 %s", comp, "") == 0);
  DL_CHECK(exists("ana_out/compaction_ana_e2e.tsv"));
  DL_CHECK_NEAR(tsv_value("ana_out/compaction_summary.tsv", "dphi", 0), 8e-3, 1e-12);
  DL_CHECK_REL(tsv_value("ana_out/compaction_summary.tsv", "dTc", 0), 1.87082e-4, 1e-4);
  DL_CHECK_NEAR(tsv_value("ana_out/compaction_summary.tsv", "njumps", 0), 8, 0);
  /* a second family (k_t 3300: ΔT_c √10 larger) at the same ΔT/ΔT_c that compacts twice
   * as much: the spread table has both ratios, the summary says neither family's lowest
   * run is in the low-amplitude limit; one family alone writes no spread table */
  g_kt = 3300, g_amp = 1e-3 * sqrt(10.0), g_jump = 2e-3;
  DL_CHECK(write_series("ana_fam.h5") == 0);
  g_amp = 1e-3, g_jump = 4e-3; /* the same family at the first one's ΔT (not its ΔT/ΔT_c) */
  DL_CHECK(write_series("ana_fam3.h5") == 0);
  g_kt = 3.3e4, g_amp = 1e-3, g_jump = 1e-3;
  DL_CHECK(!exists("ana_out/compaction_spread.tsv"));
  DL_CHECK(run("%s --no-plot --out ana_out ana_e2e.h5 ana_fam.h5 2> %s", comp, "ana_out/fam.err") == 0);
  char fmsg[8192];
  slurp("ana_out/fam.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(count_str(fmsg, "not in the low-amplitude limit") == 2, "%s", fmsg);
  DL_CHECK_MSG(strstr(fmsg, "at equal dT/dT_c: 2 comparison(s), dphi ratio 0.5 to 2") != NULL, "%s", fmsg);
  DL_CHECK_MSG(strstr(fmsg, "at equal dT: no comparison") != NULL, "%s", fmsg);
  DL_CHECK_REL(tsv_value("ana_out/compaction_spread.tsv", "ratio", 0), 2.0, 1e-9);
  DL_CHECK_REL(tsv_value("ana_out/compaction_spread.tsv", "ratio", 1), 0.5, 1e-9);
  DL_CHECK_REL(tsv_value("ana_out/compaction_spread.tsv", "dT_over_dTc", 0),
               tsv_value("ana_out/compaction_summary.tsv", "dT_over_dTc", 0), 1e-9);
  DL_CHECK_REL(tsv_value("ana_out/compaction_summary.tsv", "family_min_x", 1), 5.345, 1e-3);
  DL_CHECK(isnan(tsv_value("ana_out/compaction_spread.tsv", "ratio_at_dT", 0)));
  /* with the third run, equal ΔT compares too: 8e-3 against 3.2e-2 at ΔT = 1e-3 */
  DL_CHECK(run("%s --no-plot --out ana_out ana_e2e.h5 ana_fam.h5 ana_fam3.h5 2> %s", comp, "ana_out/fam.err") == 0);
  slurp("ana_out/fam.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "at equal dT/dT_c: 2 comparison(s), dphi ratio 0.5 to 2") != NULL, "%s", fmsg);
  DL_CHECK_MSG(strstr(fmsg, "at equal dT: 2 comparison(s), dphi ratio 0.25 to 4") != NULL, "%s", fmsg);
  /* ensembles over packings: two "cut" runs and two "never" runs of one law and amplitude
   * (Δφ = 8 jumps: 8e-3, 1.6e-2 and 2.4e-2, 3.2e-2) are two families, each an ensemble of
   * 2; a comment that names the rule does not set it */
  g_scene = "# dilato branch: physics that differs from the source: contact.slip = \"never\"\n"
            "contact = { kn = 1e5; slip = \"cut\"; };\n";
  g_jump = 1e-3;
  DL_CHECK(write_series("ens_c1.h5") == 0);
  g_jump = 2e-3;
  DL_CHECK(write_series("ens_c2.h5") == 0);
  g_scene = "contact = { kn = 1e5;\n  slip = \"never\"; };\n";
  g_jump = 3e-3;
  DL_CHECK(write_series("ens_n1.h5") == 0);
  g_jump = 4e-3;
  DL_CHECK(write_series("ens_n2.h5") == 0);
  g_scene = "# synthetic series of test_analysis_tools\n", g_jump = 1e-3;
  mkdir("ana_ens", 0777);
  DL_CHECK(run("%s --no-plot --out ana_ens ens_c1.h5 ens_n1.h5 ens_c2.h5 ens_n2.h5 2> %s", comp, "ana_ens/e.err") == 0);
  slurp("ana_ens/e.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "4 run(s) in 2 material families") != NULL, "%s", fmsg);
  DL_CHECK_MSG(strstr(fmsg, "2 ensemble(s) over packings") != NULL, "%s", fmsg);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_ensemble.tsv", "runs", 0), 2, 0);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_ensemble.tsv", "dphi_mean", 0), 1.2e-2, 1e-9);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_ensemble.tsv", "dphi_mean", 1), 2.8e-2, 1e-9);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_ensemble.tsv", "dphi_se", 0), 4e-3, 1e-6);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_ensemble.tsv", "log10_dphi_mean", 0), log10(sqrt(8e-3 * 1.6e-2)), 1e-4);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_distance.tsv", "dphi_a_minus_b", 0), -1.6e-2, 1e-9);
  DL_CHECK_REL(tsv_value("ana_ens/compaction_distance.tsv", "z", 0), -1.6e-2 / sqrt(2 * 16e-6), 2e-3); /* 3 digits */
  char ens[4096];
  slurp("ana_ens/compaction_ensemble.tsv", ens, sizeof ens);
  DL_CHECK_MSG(strstr(ens, "\tcut\t") && strstr(ens, "\tnever\t") && strstr(ens, "ens_c1,ens_c2") &&
                   strstr(ens, "ens_n1,ens_n2"), "%s", ens);
  DL_CHECK_MSG(!strstr(ens, "kt_scaling"), "a constant-k_t analysis has no kt_scaling column: %s", ens);
  /* the k_t scaling is part of the family too: two "reff" runs of the same law, rule and
   * amplitude are an ensemble of their own, and the tables say which is which */
  g_scene = "# dilato branch: physics that differs from the source: contact.kt_scaling\n"
            "contact = { kn = 1e5;\n  kt_scaling = \"reff\"; };\n";
  g_jump = 3e-3;
  DL_CHECK(write_series("ens_r1.h5") == 0);
  g_jump = 4e-3;
  DL_CHECK(write_series("ens_r2.h5") == 0);
  g_scene = "# synthetic series of test_analysis_tools\n", g_jump = 1e-3;
  mkdir("ana_ens_kt", 0777);
  DL_CHECK(run("%s --no-plot --out ana_ens_kt ens_c1.h5 ens_r1.h5 ens_c2.h5 ens_r2.h5 2> %s", comp,
               "ana_ens_kt/e.err") == 0);
  slurp("ana_ens_kt/e.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "4 run(s) in 2 material families") != NULL, "%s", fmsg);
  DL_CHECK_MSG(strstr(fmsg, "2 ensemble(s) over packings") != NULL, "%s", fmsg);
  DL_CHECK_REL(tsv_value("ana_ens_kt/compaction_ensemble.tsv", "dphi_mean", 1), 2.8e-2, 1e-9);
  slurp("ana_ens_kt/compaction_ensemble.tsv", ens, sizeof ens);
  DL_CHECK_MSG(strstr(ens, "members\tkt_scaling\n") && strstr(ens, "ens_c1,ens_c2\tconstant\n") &&
                   strstr(ens, "ens_r1,ens_r2\treff\n"), "%s", ens);
  slurp("ana_ens_kt/compaction_distance.tsv", ens, sizeof ens);
  DL_CHECK_MSG(strstr(ens, "late_z\tkt_scaling_a\tkt_scaling_b\n") && strstr(ens, "\tconstant\treff\n"), "%s", ens);
  slurp("ana_ens_kt/compaction_summary.tsv", ens, sizeof ens);
  DL_CHECK_MSG(strstr(ens, "\tlate_dphi\tkt_scaling\n") && strstr(ens, "\treff\n") && strstr(ens, "\tconstant\n"),
               "%s", ens);
  /* an earlier analysis's per-run table in place of its series (series on another
   * machine): the same numbers, the parameters from the summary next to it; refused
   * where it would overwrite that summary or cannot find the run's row */
  mkdir("ana_tab", 0777);
  remove("ana_tab/compaction_summary.tsv");
  DL_CHECK(run("%s --no-plot --out ana_tab ana_out/compaction_ana_e2e.tsv ana_fam.h5 ana_fam3.h5 2> %s", comp,
               "ana_tab/tab.err") == 0);
  slurp("ana_tab/tab.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "at equal dT: 2 comparison(s), dphi ratio 0.25 to 4") != NULL, "%s", fmsg);
  static const char *same[] = {"amplitude", "dTc", "dT_over_dTc", "phi0", "dphi", "njumps", "dphi_err", "top_share"};
  for (int q = 0; q < 8; q++)
    DL_CHECK_MSG(tsv_value("ana_tab/compaction_summary.tsv", same[q], 0) ==
                     tsv_value("ana_out/compaction_summary.tsv", same[q], 0),
                 "%s from the table differs from the series", same[q]);
  DL_CHECK(run("%s --no-plot ana_out/compaction_ana_e2e.tsv 2> %s", comp, "ana_tab/tab.err") == 2);
  slurp("ana_tab/tab.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "would overwrite: give --out another folder") != NULL, "%s", fmsg);
  DL_CHECK(run("%s --no-plot --out ana_out ana_tab/compaction_ana_fam.tsv 2> %s", comp, "ana_tab/tab.err") == 0);
  DL_CHECK(run("%s --no-plot --out ana_tab ana_out/compaction_summary.tsv 2> %s", comp, "ana_tab/tab.err") == 1);
  slurp("ana_tab/tab.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "give the per-run table compaction_RUN.tsv") != NULL, "%s", fmsg);
  FILE *tf = fopen("ana_tab/compaction_lone.tsv", "w"); /* a run the summary has no row for */
  DL_CHECK(tf != NULL);
  fprintf(tf, "frame\tcycle\tphi\tphi_minus_phi0\n0\t0\t0.81\t0\n1\t1\t0.82\t0.01\n2\t2\t0.83\t0.02\n");
  fclose(tf);
  DL_CHECK(run("%s --no-plot --out ana_out ana_tab/compaction_lone.tsv 2> %s", comp, "ana_tab/tab.err") == 1);
  slurp("ana_tab/tab.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "ana_tab/compaction_summary.tsv: no row for run lone") != NULL, "%s", fmsg);
  tf = fopen("ana_tab/compaction_ana_fam3.tsv", "a"); /* a damaged line */
  fprintf(tf, "81\t81\tx\t0\n");
  fclose(tf);
  DL_CHECK(run("%s --no-plot --out ana_out ana_tab/compaction_ana_fam3.tsv 2> %s", comp, "ana_tab/tab.err") == 1);
  slurp("ana_tab/tab.err", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "compaction_ana_fam3.tsv:82: cycle or phi is not a number") != NULL, "%s", fmsg);
  /* an aging control at ΔT = 0 alone: no low-amplitude limit can be formed; the summary
   * says so with NaN and reference `none` (it printed a denormal dphi_p), and the
   * Fig. 1c plot is drawn empty with a label instead of failing in gnuplot */
  g_amp = 0;
  DL_CHECK(write_series("ana_zero.h5") == 0);
  g_amp = 1e-3;
  mkdir("ana_zero", 0777);
  const int gp = system("gnuplot --version >/dev/null 2>&1") == 0;
  DL_CHECK(run(gp ? "%s --out ana_zero ana_zero.h5 2> %s" : "%s --no-plot --out ana_zero ana_zero.h5 2> %s",
               comp, "ana_zero/err.txt") == 0);
  slurp("ana_zero/err.txt", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "smallest ΔT/ΔT_c = 0 (normalised columns left NaN)") != NULL, "%s", fmsg);
  DL_CHECK(isnan(tsv_value("ana_zero/compaction_summary.tsv", "dphi_p", 0)));
  DL_CHECK(isnan(tsv_value("ana_zero/compaction_summary.tsv", "dphi_p_err", 0)));
  DL_CHECK(isnan(tsv_value("ana_zero/compaction_summary.tsv", "dphi_over_ref", 0)));
  slurp("ana_zero/compaction_summary.tsv", fmsg, sizeof fmsg);
  DL_CHECK_MSG(strstr(fmsg, "\tnan\tnan\tnone\tnan\t") != NULL, "%s", fmsg);
  if (gp) DL_CHECK(exists("ana_zero/compaction_master.png") && exists("ana_zero/compaction_phi.png"));

  DL_CHECK(run("%s --no-plot --skip 0 --out ana_out ana_e2e.h5 %s", prof, "") == 0);
  DL_CHECK(exists("ana_out/profile_dr_ana_e2e.tsv") && exists("ana_out/profile_sigma_ana_e2e.tsv"));
  DL_CHECK_NEAR(tsv_value("ana_out/profile_summary.tsv", "hc_sigma_d", 0), 4.0, 1.0);
  DL_CHECK_NEAR(tsv_value("ana_out/profile_summary.tsv", "H_d", 0), 10.0, 1e-12);

  DL_CHECK(run("%s --no-plot --out ana_out ana_e2e.h5 %s", msd, "") == 0);
  DL_CHECK(exists("ana_out/msd_ana_e2e.tsv"));
  /* 60 frames used: lag 1 of slice 5 (10 grains) = 2D within its ~14 % statistical error */
  DL_CHECK_NEAR(tsv_value("ana_out/msd_ana_e2e.tsv", "msd_h5.5_d2", 0), 2e-4, 0.5e-4);
  DL_CHECK_NEAR(tsv_value("ana_out/msd_fits.tsv", "alpha1", 5), 1.0, 0.3);

  DL_CHECK(run("%s --no-plot --heights 2.5,7.5 --band 5 --out ana_out ana_e2e.h5 %s", pdf, "") == 0);
  DL_CHECK_NEAR(tsv_value("ana_out/pdf_summary.tsv", "kurtosis", 1), 3.0, 0.6);

  DL_CHECK(run("%s --no-plot --out ana_out ana_e2e.h5 %s", hot, "") == 0);
  DL_CHECK(exists("ana_out/hot_ana_e2e.tsv"));
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_e2e.tsv", "id", 0), 0, 0); /* grain 0, window 6 */
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_e2e.tsv", "window", 0), 6, 0);

  /* a packing with a planted rattler: set apart, listed with class 'rattler' */
  DL_CHECK(write_series_k("ana_pack.h5", 1) == 0);
  DL_CHECK(run("%s --no-plot --out ana_out ana_pack.h5 2>/dev/null %s", hot, "") == 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_pack.tsv", "id", 0), 22, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_pack.tsv", "window", 0), 6, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_pack.tsv", "id", 3), 33, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_pack.tsv", "id", 4), 55, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hot_ana_pack.tsv", "contacts", 4), 0, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hotspots_ana_pack.tsv", "nhot", 6), 4, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hotspots_ana_pack.tsv", "nrattlers", 6), 1, 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hotspots_ana_pack.tsv", "nhot_rattlers", 6), 1, 0);
  {
    char cls[64] = "";
    FILE *hf = fopen("ana_out/hot_ana_pack.tsv", "r");
    char line[512];
    int l = 0;
    while (hf && fgets(line, sizeof line, hf))
      if (l++ == 5) sscanf(line, "%*s %*s %*s %*s %*s %*s %63s", cls);
    if (hf) fclose(hf);
    DL_CHECK_MSG(!strcmp(cls, "rattler"), "class of grain 55: '%s'", cls);
  }
  /* the same packing without the rule: both grains hot */
  DL_CHECK(run("%s --no-plot --keep-rattlers --out ana_out ana_pack.h5 2>/dev/null %s", hot, "") == 0);
  DL_CHECK_NEAR(tsv_value("ana_out/hotspots_ana_pack.tsv", "nhot", 6), 5, 0);

  DL_CHECK(run("%s --no-plot --id 0,5 --out ana_out ana_e2e.h5 %s", traj, "") == 0);
  DL_CHECK_NEAR(tsv_value("ana_out/trajectory_ana_e2e.tsv", "y_d", 0), 0.5, 1e-12);
  DL_CHECK(run("%s --no-plot --height 3.5 --out ana_out ana_e2e.h5 %s", traj, "") == 0);

  /* --help exits 0; bad arguments exit 2; a missing series exits 1 and names the file */
  const char *tools[6] = {comp, prof, msd, pdf, hot, traj};
  for (int t = 0; t < 6; t++) {
    DL_CHECK(run("%s --help >/dev/null %s", tools[t], "") == 0);
    DL_CHECK(run("%s -h >/dev/null %s", tools[t], "") == 0); /* as dilato -h */
    DL_CHECK(run("%s --no-such-option ana_e2e.h5 2>/dev/null %s", tools[t], "") == 2);
    DL_CHECK(run("%s 2>/dev/null %s", tools[t], "") == 2);
  }
  /* --version: the version and commit, exit 0 */
  static char vbuf[8192];
  for (int t = 0; t < 6; t++) {
    DL_CHECK(run("%s --version >ana_out/version.txt %s", tools[t], "") == 0);
    slurp("ana_out/version.txt", vbuf, sizeof vbuf);
    DL_CHECK_STR_CONTAINS(vbuf, " " DILATO_VERSION " ("); /* as dilato --version */
    DL_CHECK(run("%s -V >/dev/null %s", tools[t], "") == 0);
  }
  /* without gnuplot on PATH: tables and scripts written, one warning, exit 0 */
  mkdir("ana_nognu", 0777);
  DL_CHECK(run("PATH=/nonexistent-dilato-dir %s --out ana_nognu ana_e2e.h5 2>ana_nognu/err.txt %s",
               msd, "") == 0);
  DL_CHECK(exists("ana_nognu/msd_fits.tsv") && exists("ana_nognu/msd_fits.gp") &&
           exists("ana_nognu/dilato.gp"));
  DL_CHECK(!exists("ana_nognu/msd_fits.png") && !exists("ana_nognu/msd_ana_e2e.png"));
  slurp("ana_nognu/err.txt", vbuf, sizeof vbuf);
  DL_CHECK_MSG(count_str(vbuf, "gnuplot not found") == 1, "stderr: %s", vbuf);
  DL_CHECK(run("PATH=/nonexistent-dilato-dir %s --out ana_nognu ana_e2e.h5 2>/dev/null %s", comp,
               "") == 0);
  DL_CHECK(exists("ana_nognu/compaction_summary.tsv") && !exists("ana_nognu/compaction_phi.png"));
  DL_CHECK(run("%s --skip -3 ana_e2e.h5 2>/dev/null %s", msd, "") == 2);
  DL_CHECK(run("%s --no-plot --out ana_out missing_series.h5 2>ana_out/err.txt %s", msd, "") == 1);
  FILE *f = fopen("ana_out/err.txt", "r");
  char msg[4096] = {0};
  if (f) {
    size_t got = fread(msg, 1, sizeof msg - 1, f);
    msg[got] = 0;
    fclose(f);
  }
  DL_CHECK_STR_CONTAINS(msg, "missing_series.h5");
  DL_CHECK(run("%s --no-plot --skip 100 --out ana_out ana_e2e.h5 2>ana_out/err.txt %s", msd, "") == 1);
  /* with plots: the PNGs appear (gnuplot is a dependency of the tools) */
  if (gp) {
    DL_CHECK(run("%s --out ana_out ana_e2e.h5 %s", msd, "") == 0);
    DL_CHECK(exists("ana_out/msd_ana_e2e.png") && exists("ana_out/msd_master.png"));
    DL_CHECK(run("%s --out ana_out ana_e2e.h5 %s", hot, "") == 0);
    DL_CHECK(exists("ana_out/hot_ana_e2e.png"));
  }
  DL_TEST_MAIN_END();
}
