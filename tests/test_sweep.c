/* test_sweep.c — sweep files (src/sweep.c) without running anything: expansion order
 * and values (cross, zip, logspace, linspace), the type rules, refusal of bad sweep
 * files and of invalid points with the point and the scene message, and the rules for
 * writing into an existing sweep folder (identical: untouched; changed: refused, and
 * nothing written; run length only: accepted with update); the sweep folder layout
 * (src/sweep_dir.c): a point's folder, a point's series recognised, a sweep folder. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dilato/sweep.h"
#include "dl_test.h"

static char W[256];

static void put(const char *name, const char *text) {
  char p[512];
  snprintf(p, sizeof p, "%s/%s", W, name);
  FILE *f = fopen(p, "w");
  fputs(text, f);
  fclose(f);
}

static const char *BASE =
    "# a tiny base scene\n"
    "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
    "grains = { count = 100; seed = 3; };\n"
    "container = { width = 8; };\n"
    "cycling = { amplitude = 1e-3; steps_per_cycle = 400; cycles = 4; };\n";

static enum dl_status load(const char *text, struct dl_sweep *sw, struct dl_error *err) {
  put("s.cfg", text);
  char p[512];
  snprintf(p, sizeof p, "%s/s.cfg", W);
  memset(err, 0, sizeof *err);
  return dl_sweep_load(p, sw, err);
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "r");
  if (!f) return NULL;
  static char buf[1 << 16];
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  buf[n] = 0;
  fclose(f);
  return buf;
}

static void test_cross_zip(void) {
  struct dl_sweep sw;
  struct dl_error err;
  /* the brief's syntax: a mixed-type [first, last, count] array */
  enum dl_status st = load("base = \"base.cfg\"; mode = \"cross\";\n"
                           "vary = ( { key = \"cycling.amplitude\"; values = [1e-4, 2e-3]; },\n"
                           "         { key = \"contact.mu\"; logspace = [0.1, 1.0, 3]; } );\n",
                           &sw, &err);
  DL_CHECK_MSG(st == DL_OK, "%s", err.msg);
  if (st != DL_OK) return;
  DL_CHECK(sw.npoints == 6 && sw.nkeys == 2);
  DL_CHECK(!strcmp(sw.points[0].name, "p000") && !strcmp(sw.points[5].name, "p005"));
  /* the first key varies slowest */
  DL_CHECK(!strcmp(sw.points[0].values[0], "0.0001") && !strcmp(sw.points[2].values[0], "0.0001"));
  DL_CHECK(!strcmp(sw.points[3].values[0], "0.002"));
  DL_CHECK(!strcmp(sw.points[0].values[1], "0.1") && !strcmp(sw.points[2].values[1], "1"));
  DL_CHECK_MSG(!strcmp(sw.points[1].values[1], "0.316227766016838"), "%s", sw.points[1].values[1]);
  /* the scene text carries the override, and the base settings */
  DL_CHECK(strstr(sw.points[4].text, "amplitude = 0.002;") != NULL);
  DL_CHECK(strstr(sw.points[4].text, "mu = 0.316227766016838;") != NULL);
  DL_CHECK(strstr(sw.points[4].text, "steps_per_cycle = 400;") != NULL);
  dl_sweep_free(&sw);

  st = load("base = \"base.cfg\"; mode = \"zip\";\n"
            "vary = ( { key = \"cycling.amplitude\"; linspace = [1e-3, 3e-3, 3]; },\n"
            "         { key = \"grains.seed\"; values = [7, 8, 9]; } );\n", &sw, &err);
  DL_CHECK_MSG(st == DL_OK, "%s", err.msg);
  if (st == DL_OK) {
    DL_CHECK(sw.npoints == 3);
    DL_CHECK(!strcmp(sw.points[1].values[0], "0.002") && !strcmp(sw.points[1].values[1], "8"));
    DL_CHECK(strstr(sw.points[2].text, "seed = 9;") != NULL);
    dl_sweep_free(&sw);
  }
  st = load("base = \"base.cfg\"; mode = \"zip\";\n"
            "vary = ( { key = \"cycling.amplitude\"; values = [1e-3, 2e-3]; },\n"
            "         { key = \"grains.seed\"; values = [7, 8, 9]; } );\n", &sw, &err);
  DL_CHECK(st != DL_OK && strstr(err.msg, "zip") && strstr(err.msg, "s.cfg:3:"));
}

static void test_types(void) {
  struct dl_sweep sw;
  struct dl_error err;
  /* integral floats for an integer key become integers; integer = true rounds */
  enum dl_status st = load("base = \"base.cfg\";\n"
                           "vary = ( { key = \"grains.count\"; logspace = [100, 200, 3]; integer = true; },\n"
                           "         { key = \"container.width\"; values = [8, 9.5]; } );\n",
                           &sw, &err);
  DL_CHECK_MSG(st == DL_OK, "%s", err.msg);
  if (st == DL_OK) {
    DL_CHECK_MSG(!strcmp(sw.points[2].values[0], "141"), "%s", sw.points[2].values[0]);
    DL_CHECK(strstr(sw.points[2].text, "count = 141;") != NULL);
    DL_CHECK(strstr(sw.points[1].text, "width = 9.5;") != NULL);
    dl_sweep_free(&sw);
  }
  /* without integer = true, a non-integral count reaches the scene parser, which refuses it */
  st = load("base = \"base.cfg\";\nvary = ( { key = \"grains.count\"; logspace = [100, 200, 3]; } );\n",
            &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "point p001") && strstr(err.msg, "grains.count"), "%s", err.msg);
  /* a group the base leaves out is created */
  st = load("base = \"base.cfg\";\nvary = ( { key = \"integration.dt\"; values = [1e-4]; } );\n", &sw, &err);
  DL_CHECK_MSG(st == DL_OK, "%s", err.msg);
  if (st == DL_OK) {
    DL_CHECK(strstr(sw.points[0].text, "integration") && strstr(sw.points[0].text, "dt = 0.0001;"));
    dl_sweep_free(&sw);
  }
}

static void test_refusals(void) {
  struct dl_sweep sw;
  struct dl_error err;
  /* an invalid point: its name, parameters and the scene's message */
  enum dl_status st = load("base = \"base.cfg\";\nvary = ( { key = \"cycling.amplitude\"; values = [1e-3, 0.1]; } );\n",
                           &sw, &err);
  DL_CHECK_MSG(st == DL_ERR_SCENE && strstr(err.msg, "point p001 (cycling.amplitude = 0.1)") &&
                   strstr(err.msg, "cycling.amplitude = 0.1: must be"), "%s", err.msg);
  st = load("base = \"base.cfg\";\nvary = ( { key = \"contact.k_t\"; values = [1e4]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "contact.k_t") && strstr(err.msg, "contact.kt"), "%s", err.msg);
  st = load("base = \"missing.cfg\";\nvary = ( { key = \"contact.mu\"; values = [1]; } );\n", &sw, &err);
  DL_CHECK_MSG(st == DL_ERR_IO && strstr(err.msg, "missing.cfg"), "%s", err.msg);
  st = load("base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; valeus = [1]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "s.cfg:2:") && strstr(err.msg, "unknown key"), "%s", err.msg);
  st = load("base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; logspace = [0, 1, 3]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "> 0"), "%s", err.msg);
  st = load("base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; values = [1]; },\n"
            "{ key = \"contact.mu\"; values = [2]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "already varied"), "%s", err.msg);
  st = load("base = \"base.cfg\"; mode = \"diagonal\";\nvary = ( { key = \"contact.mu\"; values = [1]; } );\n",
            &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "mode"), "%s", err.msg);
  st = load("vary = ( { key = \"contact.mu\"; values = [1]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "base"), "%s", err.msg);
  st = load("base = \"base.cfg\";\nvary = ( { key = \"effects\"; values = [1]; } );\n", &sw, &err);
  DL_CHECK_MSG(st != DL_OK && strstr(err.msg, "single values"), "%s", err.msg);
}

static void test_folder(void) {
  struct dl_sweep sw;
  struct dl_error err;
  char dir[512], p[700], rep[4096];
  snprintf(dir, sizeof dir, "%s/out", W);
  const char *sweep = "base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; values = [0.2, 0.4]; } );\n";
  DL_CHECK(load(sweep, &sw, &err) == DL_OK);
  DL_CHECK_MSG(dl_sweep_write(&sw, dir, 0, rep, sizeof rep, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(strstr(rep, "2 written"));
  snprintf(p, sizeof p, "%s/index.tsv", dir);
  char *ix = slurp(p);
  DL_CHECK(ix && !strcmp(ix, "point\tfolder\tcontact.mu\np000\tpoints/p000\t0.2\np001\tpoints/p001\t0.4\n"));
  /* again: idempotent */
  DL_CHECK(dl_sweep_write(&sw, dir, 0, rep, sizeof rep, &err) == DL_OK && strstr(rep, "2 unchanged"));
  struct dl_sweep_index in;
  DL_CHECK(dl_sweep_index_read(dir, &in, &err) == DL_OK);
  DL_CHECK(in.npoints == 2 && in.nkeys == 1 && !strcmp(in.values[1][0], "0.4") &&
           !strcmp(in.folders[0], "points/p000"));
  dl_sweep_index_free(&in);
  dl_sweep_free(&sw);
  /* different physics for an existing point: refused, nothing written */
  DL_CHECK(load("base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; values = [0.2, 0.5, 0.6]; } );\n",
                &sw, &err) == DL_OK);
  enum dl_status st = dl_sweep_write(&sw, dir, 1, rep, sizeof rep, &err);
  DL_CHECK_MSG(st == DL_ERR_MISMATCH && strstr(err.msg, "p001") && strstr(err.msg, "contact.mu"), "%s", err.msg);
  snprintf(p, sizeof p, "%s/points/p002", dir);
  DL_CHECK(access(p, F_OK) != 0);
  dl_sweep_free(&sw);
  /* fewer points than the folder holds: refused */
  DL_CHECK(load("base = \"base.cfg\";\nvary = ( { key = \"contact.mu\"; values = [0.2]; } );\n", &sw, &err) == DL_OK);
  DL_CHECK(dl_sweep_write(&sw, dir, 0, rep, sizeof rep, &err) != DL_OK && strstr(err.msg, "points/p001"));
  dl_sweep_free(&sw);
  /* a longer run (cycles) only: refused without update, accepted with it; "exit" is reset */
  put("base.cfg", "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
                  "grains = { count = 100; seed = 3; };\ncontainer = { width = 8; };\n"
                  "cycling = { amplitude = 1e-3; steps_per_cycle = 400; cycles = 9; };\n");
  snprintf(p, sizeof p, "%s/points/p000/exit", dir);
  put("out/points/p000/exit", "0 1 local\n");
  DL_CHECK(load(sweep, &sw, &err) == DL_OK);
  st = dl_sweep_write(&sw, dir, 0, rep, sizeof rep, &err);
  DL_CHECK_MSG(st == DL_ERR_MISMATCH && strstr(err.msg, "--update"), "%s", err.msg);
  st = dl_sweep_write(&sw, dir, 1, rep, sizeof rep, &err);
  DL_CHECK_MSG(st == DL_OK && strstr(rep, "2 updated"), "%s %s", err.msg, rep);
  DL_CHECK(access(p, F_OK) != 0);
  dl_sweep_free(&sw);
}

/* The layout functions the analysis tools and `dilato sweep` use (src/sweep_dir.c). */
static void test_layout(void) {
  char buf[64], dir[512];
  DL_CHECK(dl_sweep_point_dir("S", "p003", buf, sizeof buf) == 0 && !strcmp(buf, "S/points/p003"));
  DL_CHECK(dl_sweep_point_dir("S", "p003", buf, 8) == -1); /* does not fit */
  const char *name = NULL;
  size_t nl = 0, dl = 99;
  DL_CHECK(dl_sweep_point_of("runs/S/points/p012/series.h5", &name, &nl, &dl) == 1);
  DL_CHECK(nl == 4 && !strncmp(name, "p012", 4) && dl == 6); /* "runs/S" */
  DL_CHECK(dl_sweep_point_of("points/p1/series.h5", &name, &nl, &dl) == 1 && dl == 0 && nl == 2);
  DL_CHECK(dl_sweep_point_of("runs/S/p012/series.h5", &name, &nl, &dl) == 0);   /* no points/ */
  DL_CHECK(dl_sweep_point_of("S/points/p012/other.h5", &name, &nl, &dl) == 0);   /* not the series */
  DL_CHECK(dl_sweep_point_of("S/mypoints/p012/series.h5", &name, &nl, &dl) == 0); /* not a component */
  DL_CHECK(dl_sweep_point_of("series.h5", &name, &nl, &dl) == 0);
  snprintf(dir, sizeof dir, "%s/out", W); /* written by test_folder */
  DL_CHECK(dl_sweep_is_folder(dir) == 1);
  DL_CHECK(dl_sweep_is_folder(W) == 0); /* no index.tsv */
  snprintf(dir, sizeof dir, "%s/out/index.tsv", W);
  DL_CHECK(dl_sweep_is_folder(dir) == 0); /* a file */
}

int main(void) {
  snprintf(W, sizeof W, "/tmp/dl_test_sweep_XXXXXX");
  if (!mkdtemp(W)) return 1;
  put("base.cfg", BASE);
  test_cross_zip();
  test_types();
  test_refusals();
  test_folder();
  test_layout();
  char cmd[300];
  if (!dl_test_fail) {
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", W);
    if (system(cmd)) {}
  } else {
    fprintf(stderr, "files kept in %s\n", W);
  }
  printf("%d passed, %d failed\n", dl_test_pass, dl_test_fail);
  return dl_test_fail ? 1 : 0;
}
