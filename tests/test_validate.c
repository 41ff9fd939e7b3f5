/* test_validate.c — physically impossible states with consistent checksums are refused
 * (restart/validate.c), naming the dataset and the grain; genuine states pass.
 *
 * A 240-grain column is deposited and cycled under each slip rule; checkpoints along the
 * way must all verify (the spring bound of the rule "cut" holds for states a run makes).
 * Then one checkpoint is forged dataset by dataset, each value written back with its
 * CRC32 and Fletcher32 consistent (as test_corrupt's forgeries): a negative rest radius,
 * a NaN wall spring, a pair end out of range, a pair listed twice, a position outside the
 * container, a grain at 1e300, a NaN velocity, a mass that is not ρ π r0², a tangential
 * spring of 1000 d. Each must be refused by dl_checkpoint_verify and dl_checkpoint_load
 * with the dataset and the grain in the message; under the rule "never" the 1000 d
 * spring is a legitimate state and must load. Under contact.kt_scaling = "reff" the
 * states of a "cut" column verify too, and the spring bound of a pair takes the smallest
 * k_t,eff (2 k_t r0_eff / R at the rest radii): for two disks of 0.4 d its ζ part is 1.25
 * times that of the constant k_t (found by bisection on the verifier itself).
 * Usage: test_validate */
#include <hdf5.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dl_test.h"
#include "physics_util.h"
#include "sim.h"
#include "validate.h"

#define SCENE(slip) SCENE_KT(slip, "")
#define SCENE_KT(slip, more)                                                                         \
  "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n" \
  "grains = { count = 240; seed = 7; };\n"                                                           \
  "container = { width = 10.0; };\n"                                                                 \
  "contact = { slip = \"" slip "\";" more " };\n"                                                    \
  "deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };\n" \
  "cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 1000; };\n"

static char T[256];

static unsigned char *slurp(const char *p, long *len) {
  FILE *f = fopen(p, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  *len = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char *b = malloc((size_t)*len);
  if (b && fread(b, 1, (size_t)*len, f) != (size_t)*len) {
    free(b);
    b = NULL;
  }
  fclose(f);
  return b;
}

static void spit(const char *p, const unsigned char *b, long len) {
  FILE *f = fopen(p, "wb");
  if (!f || fwrite(b, 1, (size_t)len, f) != (size_t)len) exit(99);
  fclose(f);
}

/* Rewrite dataset `name` with `count` values from buf (element size es) and a matching
 * crc32 attribute: Fletcher32 and CRC32 both consistent. */
static void forge(const char *p, const char *name, const void *buf, hsize_t count, int es) {
  hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t t = H5Dget_type(d);
  hid_t mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
  if (count > 0) H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, buf, (uInt)(count * (hsize_t)es));
  int64_t c64 = (int64_t)crc;
  hid_t a = H5Aopen(d, "crc32", H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &c64);
  H5Aclose(a);
  H5Tclose(mt);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
}

static void *read_all(const char *p, const char *name, hsize_t *count, int es) {
  hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  *count = (hsize_t)H5Sget_simple_extent_npoints(sp);
  void *b = malloc((size_t)(*count * (hsize_t)es) + 8);
  hid_t t = H5Dget_type(d);
  hid_t mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
  H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, b);
  H5Tclose(mt);
  H5Tclose(t);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
  return b;
}

/* A cycling checkpoint of the scene with this slip rule, after `cycles` cycles; every
 * checkpoint written on the way (each 400 steps) must verify. */
static void make(const char *text, const char *path, int cycles, int *genuine) {
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_parse(text, "validate.cfg", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "scene: %s\n", err.msg);
    exit(99);
  }
  struct dl_sim *s = NULL;
  if (dl_sim_create(&sc, &s, &err) != DL_OK) {
    fprintf(stderr, "create: %s\n", err.msg);
    exit(99);
  }
  dl_scene_free(&sc);
  while (dl_sim_stage(s) < 2)
    if (dl_sim_advance(s, 2000, &err) != DL_OK) {
      fprintf(stderr, "advance: %s\n", err.msg);
      exit(99);
    }
  for (int c = 0; c < 4 * cycles; c++) {
    if (dl_sim_advance(s, 100, &err) != DL_OK || dl_checkpoint_write(s, path, 0, &err) != DL_OK) {
      fprintf(stderr, "advance/write: %s\n", err.msg);
      exit(99);
    }
    struct dl_ckpt_info info;
    enum dl_status st = dl_checkpoint_verify(path, NULL, &info, &err);
    dl_ckpt_info_free(&info);
    DL_CHECK_MSG(st == DL_OK, "a genuine state at step %lld was refused: %s", (long long)dl_sim_step(s), err.msg);
    (*genuine)++;
  }
  dl_sim_free(s);
}

/* The largest pair spring the verifier accepts for pair 0 of s, by bisection on it. */
static double zeta_bound(struct dl_sim *s) {
  double lo = 0.0, hi = 1e3;
  struct dl_error err = {0};
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; it++) {
    const double mid = 0.5 * (lo + hi);
    s->state.zeta[0] = mid;
    if (dl__validate_state(s, "mem.h5", &err) == DL_OK)
      lo = mid;
    else
      hi = mid;
  }
  s->state.zeta[0] = 0.0;
  return lo;
}

/* Two disks of 0.4 d in contact, cycled at ΔT = 5e-3 under "cut": the bound of their
 * spring is 2 μ F_max / k_t,min + (r_i + r_j)(1 + ΔT); with "reff" k_t,min = 2 k_t r0_eff / R
 * = 0.8 k_t, so the part beyond the diameters is 1.25 times the constant k_t's. */
static void test_reff_bound(void) {
  struct dl_scene sc;
  pu_scene("effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"dilation\"];\n"
           "gravity = 9.81;\n grains = { count = 2; };\n container = { width = 10; };\n"
           "cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 1; };\n",
           2, &sc);
  pu_grain(&sc, 0, 4.0, 0.39, 0.4, 0.0, 0.0, 0.0);
  pu_grain(&sc, 1, 4.79, 0.39, 0.4, 0.1, 0.0, 0.0);
  struct dl_sim *s = pu_create(&sc);
  DL_CHECK(s->state.npair == 1 && s->state.zeta);
  const double tc = zeta_bound(s);
  s->scene.kt_scaling = DL_KT_REFF;
  s->scene.effects |= DL_EFFECT_KT_REFF;
  const double tr = zeta_bound(s);
  const double diam = (0.4 + 0.4) * (1.0 + 5e-3);
  printf("a pair of 0.4 d disks: largest spring accepted %.6g d (constant), %.6g d (reff): beyond the diameters "
         "%.6g times\n", tc, tr, (tr - diam) / (tc - diam));
  DL_CHECK_MSG(tc > diam && fabs((tr - diam) / (tc - diam) - 1.25) < 1e-9, "bounds %.17g, %.17g", tc, tr);
  dl_sim_free(s);
  dl_scene_free(&sc);
}

static int nrefused = 0;

static void expect_refused(const char *what, const char *p, const char *field, const char *grain) {
  struct dl_ckpt_info info;
  struct dl_error err = {0};
  enum dl_status st = dl_checkpoint_verify(p, NULL, &info, &err);
  dl_ckpt_info_free(&info);
  DL_CHECK_MSG(st != DL_OK, "forged %s was accepted", what);
  DL_CHECK_MSG(strstr(err.msg, field) != NULL, "forged %s: message '%s' lacks '%s'", what, err.msg, field);
  DL_CHECK_MSG(strstr(err.msg, grain) != NULL, "forged %s: message '%s' lacks '%s'", what, err.msg, grain);
  DL_CHECK_MSG(strstr(err.msg, p) != NULL, "forged %s: message '%s' does not name the file", what, err.msg);
  struct dl_sim *s = NULL;
  DL_CHECK_MSG(dl_checkpoint_load(p, NULL, &s, NULL, &err) != DL_OK, "forged %s was loaded", what);
  dl_sim_free(s);
  if (st != DL_OK) nrefused++;
  printf("  %-40s refused: %s\n", what, err.msg + strlen(p) + 2);
}

int main(void) {
  snprintf(T, sizeof T, "/tmp/dl_validate_XXXXXX");
  if (!mkdtemp(T)) return 99;
  char cut[300], nev[300], reff[300], p[300];
  snprintf(cut, sizeof cut, "%s/cut.h5", T);
  snprintf(nev, sizeof nev, "%s/never.h5", T);
  snprintf(reff, sizeof reff, "%s/reff.h5", T);
  snprintf(p, sizeof p, "%s/forged.h5", T);
  int genuine = 0;
  make(SCENE("cut"), cut, 3, &genuine);
  make(SCENE("never"), nev, 3, &genuine);
  make(SCENE_KT("cut", " kt_scaling = \"reff\";"), reff, 3, &genuine);
  printf("genuine states (slip rules cut and never, and cut with k_t scaled by r_eff, every 100 steps of 3 "
         "cycles): %d, all verified\n", genuine);
  test_reff_bound();
  long len = 0;
  unsigned char *img = slurp(cut, &len);
  if (!img) return 99;
  hsize_t n, c;
  double *x = read_all(cut, "x", &n, 8);
  int64_t *pi = read_all(cut, "pair_i", &c, 8), *pj = read_all(cut, "pair_j", &c, 8);
  DL_CHECK(n == 240 && c > 2);
  double *buf = malloc((size_t)(3 * n + c + 8) * sizeof *buf);
  int64_t *ib = malloc((size_t)(c + 8) * sizeof *ib);
  char grain[64];
#define FRESH() spit(p, img, len)
#define EDIT(name, k, v)                                        \
  do {                                                          \
    hsize_t m_;                                                 \
    double *a_ = read_all(cut, name, &m_, 8);                   \
    a_[k] = (v);                                                \
    FRESH();                                                    \
    forge(p, name, a_, m_, 8);                                  \
    free(a_);                                                   \
  } while (0)
  printf("impossible states, checksums consistent:\n");
  EDIT("r0", 3, -0.5);
  expect_refused("rest radius -0.5", p, "dataset 'r0'", "grain 3");
  EDIT("r0", 4, 0.0);
  expect_refused("rest radius 0", p, "dataset 'r0'", "grain 4");
  EDIT("zw", 3 * 5 + 1, NAN);
  expect_refused("NaN wall spring", p, "dataset 'zw'", "grain 5");
  EDIT("zw", 3 * 6, 1e6);
  expect_refused("wall spring of 1e6 d", p, "dataset 'zw'", "grain 6");
  EDIT("x", 7, -3.0);
  expect_refused("x = -3 (left of the wall)", p, "dataset 'x'", "grain 7");
  EDIT("x", 8, 13.0);
  expect_refused("x = 13 (right of the wall at 10)", p, "dataset 'x'", "grain 8");
  EDIT("y", 9, -2.0);
  expect_refused("y = -2 (below the floor)", p, "dataset 'y'", "grain 9");
  EDIT("y", 10, 1e300);
  expect_refused("y = 1e300", p, "dataset 'y'", "grain 10");
  EDIT("vx", 11, NAN);
  expect_refused("NaN velocity", p, "dataset 'vx'", "grain 11");
  EDIT("omega", 12, INFINITY);
  expect_refused("infinite angular velocity", p, "dataset 'omega'", "grain 12");
  EDIT("mass", 13, 2.0 * x[0] * 0 + 5.0);
  expect_refused("mass not rho pi r0^2", p, "dataset 'mass'", "grain 13");
  EDIT("xref", 14, NAN);
  expect_refused("NaN reference position", p, "dataset 'xref'", "grain 14");
  /* pairs: ends are grain ids in the file */
  memcpy(ib, pi, c * sizeof *ib);
  ib[0] = 240 + 5;
  FRESH();
  forge(p, "pair_i", ib, c, 8);
  expect_refused("pair end out of range (grain 245)", p, "pair_i", "pair 0");
  memcpy(ib, pi, c * sizeof *ib);
  ib[1] = pi[0];
  FRESH();
  forge(p, "pair_i", ib, c, 8);
  memcpy(ib, pj, c * sizeof *ib);
  ib[1] = pj[0];
  forge(p, "pair_j", ib, c, 8);
  snprintf(grain, sizeof grain, "grains %lld and %lld", (long long)pi[0], (long long)pj[0]);
  expect_refused("the same pair twice", p, "listed twice", grain);
  EDIT("zeta", 2, 1000.0);
  snprintf(grain, sizeof grain, "pair 2 (grains %lld and %lld)", (long long)pi[2], (long long)pj[2]);
  expect_refused("tangential spring 1000 d (rule cut)", p, "dataset 'zeta'", grain);
  EDIT("zeta", 2, NAN);
  expect_refused("NaN tangential spring", p, "dataset 'zeta'", grain);
  /* under the rule "never" the spring keeps the whole sliding distance: 1000 d is a state */
  {
    long ln = 0;
    unsigned char *im2 = slurp(nev, &ln);
    hsize_t m;
    double *z = read_all(nev, "zeta", &m, 8);
    z[2] = 1000.0;
    spit(p, im2, ln);
    forge(p, "zeta", z, m, 8);
    struct dl_sim *s = NULL;
    struct dl_error err = {0};
    enum dl_status st = dl_checkpoint_load(p, NULL, &s, NULL, &err);
    DL_CHECK_MSG(st == DL_OK, "rule never: a 1000 d spring was refused: %s", err.msg);
    dl_sim_free(s);
    z[2] = NAN;
    spit(p, im2, ln);
    forge(p, "zeta", z, m, 8);
    expect_refused("NaN tangential spring (rule never)", p, "dataset 'zeta'", "pair 2");
    printf("  rule never: a 1000 d spring loads (the rule keeps the whole sliding distance)\n");
    free(z);
    free(im2);
  }
  printf("%d impossible states refused\n", nrefused);
  free(x);
  free(pi);
  free(pj);
  free(buf);
  free(ib);
  free(img);
  unlink(cut);
  unlink(nev);
  unlink(reff);
  unlink(p);
  rmdir(T);
  DL_TEST_MAIN_END();
}
