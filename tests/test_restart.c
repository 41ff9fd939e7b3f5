/* test_restart.c — restart files: round trip, bit-identical resume, refusal of bad files,
 * the checkpoint folder (latest, prune), the fault-injection kill and the v1 fixture.
 *
 * Run as `test_restart GROUP`; tests/restart.cmake registers one ctest entry per group.
 * Resume tests demand exact equality (docs/model.md §7 rule 5): a straight run to step n and
 * a run checkpointed at k, freed, loaded and continued to n must give the same state
 * hash, the same id-ordered arrays (memcmp) and checkpoint files whose every state
 * dataset is bit-identical (dl_checkpoint_diff, which also covers the pair list, the
 * memory order and the RNG state). */
#include <errno.h>
#include <hdf5.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dl_test.h"

/* 240 grains, every effect on: deposition in 4 batches (~28k steps each), settles at
 * step ~110k, 300 relax steps, then cycles of 400 steps. */
static const char *TEST_SCENE =
    "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
    "grains = { count = 240; seed = 7; };\n"
    "container = { width = 10.0; };\n"
    "deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };\n"
    "cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 1000; };\n";

static char tmpdir[256];

static void mkpath(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tmpdir, name); }

static void scene_from(const char *text, struct dl_scene *sc) {
  struct dl_error err;
  if (dl_scene_parse(text, "test.cfg", NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "scene: %s\n", err.msg);
    exit(99);
  }
}

static struct dl_sim *fresh(void) {
  struct dl_scene sc;
  scene_from(TEST_SCENE, &sc);
  struct dl_sim *s;
  struct dl_error err;
  if (dl_sim_create(&sc, &s, &err) != DL_OK) {
    fprintf(stderr, "create: %s\n", err.msg);
    exit(99);
  }
  dl_scene_free(&sc);
  return s;
}

static void advance_to(struct dl_sim *s, int64_t step) {
  struct dl_error err;
  int64_t k = step - dl_sim_step(s);
  if (k > 0 && dl_sim_advance(s, k, &err) != DL_OK) {
    fprintf(stderr, "advance: %s\n", err.msg);
    exit(99);
  }
  if (dl_sim_step(s) != step) {
    fprintf(stderr, "advance: reached step %lld, not %lld\n", (long long)dl_sim_step(s), (long long)step);
    exit(99);
  }
}

static void write_or_die(const struct dl_sim *s, const char *path, long frames) {
  struct dl_error err;
  if (dl_checkpoint_write(s, path, frames, &err) != DL_OK) {
    fprintf(stderr, "write %s: %s\n", path, err.msg);
    exit(99);
  }
}

static struct dl_sim *load_or_die(const char *path, const struct dl_scene *expect) {
  struct dl_error err;
  struct dl_sim *s;
  if (dl_checkpoint_load(path, expect, &s, NULL, &err) != DL_OK) {
    fprintf(stderr, "load %s: %s\n", path, err.msg);
    exit(99);
  }
  return s;
}

/* Everything in id order, memcmp, plus hash and digest, plus a checkpoint diff of all
 * fields. */
static int same_state(const struct dl_sim *a, const struct dl_sim *b, const char *tag) {
  int ok = 1;
  if (dl_sim_state_hash(a) != dl_sim_state_hash(b)) ok = 0;
  if (dl_sim_state_digest(a, 0) != dl_sim_state_digest(b, 0)) ok = 0;
  long n = dl_sim_ngrains(a);
  if (n != dl_sim_ngrains(b) || dl_sim_step(a) != dl_sim_step(b)) return 0;
  double *p = malloc((size_t)(2 * n + 1) * sizeof *p), *q = malloc((size_t)(2 * n + 1) * sizeof *q);
  void (*get2[])(const struct dl_sim *, double *) = {dl_sim_get_positions, dl_sim_get_velocities,
                                                     dl_sim_get_forces};
  for (int k = 0; k < 3; k++) {
    get2[k](a, p);
    get2[k](b, q);
    if (memcmp(p, q, (size_t)(2 * n) * sizeof *p)) ok = 0;
  }
  void (*get1[])(const struct dl_sim *, double *) = {dl_sim_get_omegas, dl_sim_get_torques, dl_sim_get_radii};
  for (int k = 0; k < 3; k++) {
    get1[k](a, p);
    get1[k](b, q);
    if (memcmp(p, q, (size_t)n * sizeof *p)) ok = 0;
  }
  free(p);
  free(q);
  char pa[512], pb[512], rep[4096];
  mkpath(pa, sizeof pa, "cmp-a.h5");
  mkpath(pb, sizeof pb, "cmp-b.h5");
  write_or_die(a, pa, 0);
  write_or_die(b, pb, 0);
  int ident = 0;
  struct dl_error err;
  if (dl_checkpoint_diff(pa, pb, &ident, rep, sizeof rep, &err) != DL_OK) {
    fprintf(stderr, "%s: diff failed: %s\n", tag, err.msg);
    ok = 0;
  } else if (!ident) {
    fprintf(stderr, "%s: checkpoints differ:\n%s", tag, rep);
    ok = 0;
  }
  return ok;
}

/* ---------------------------------------------------------------- round trip ---- */
static void t_roundtrip(void) {
  struct dl_sim *s = fresh();
  char a[512], b[512], c[512];
  mkpath(a, sizeof a, "rt-a.h5");
  mkpath(b, sizeof b, "rt-b.h5");
  mkpath(c, sizeof c, "rt-c.h5");
  advance_to(s, 30123); /* mid-deposition, 2 batches in */
  /* the cycle stress accumulator is state too: fill it with two samples */
  DL_CHECK(dl_sim_stress_set_slices(s, 12) == DL_OK);
  dl_sim_stress_accumulate(s);
  dl_sim_stress_accumulate(s);
  write_or_die(s, a, 17);
  long frames = -1;
  struct dl_error err;
  struct dl_sim *r = NULL;
  DL_CHECK(dl_checkpoint_load(a, NULL, &r, &frames, &err) == DL_OK);
  DL_CHECK(frames == 17);
  DL_CHECK(dl_sim_state_hash(r) == dl_sim_state_hash(s));
  DL_CHECK(dl_sim_state_digest(r, 0) == dl_sim_state_digest(s, 0));
  DL_CHECK(dl_sim_stress_nslices(r) == 12);
  write_or_die(r, b, 17);
  {
    double sa[3][12], sb[3][12];
    DL_CHECK(dl_sim_stress_take(s, sa[0], sa[1], sa[2]) == 2);
    DL_CHECK(dl_sim_stress_take(r, sb[0], sb[1], sb[2]) == 2);
    DL_CHECK(!memcmp(sa, sb, sizeof sa));
    DL_CHECK(sa[1][0] != 0.0);
  }
  int ident = 0;
  char rep[4096];
  DL_CHECK(dl_checkpoint_diff(a, b, &ident, rep, sizeof rep, &err) == DL_OK);
  DL_CHECK_MSG(ident == 1, "save-load-save differs: %s", rep);
  /* a third save of the same object is identical too, and a diff of a changed state
   * names the first differing field and its largest difference */
  advance_to(r, 30124);
  write_or_die(r, c, 17);
  DL_CHECK(dl_checkpoint_diff(a, c, &ident, rep, sizeof rep, &err) == DL_OK);
  DL_CHECK(ident == 0);
  DL_CHECK_STR_CONTAINS(rep, "first differing field: step");
  DL_CHECK_STR_CONTAINS(rep, "largest |difference|");
  DL_CHECK_STR_CONTAINS(rep, "x: ");
  struct dl_ckpt_info info;
  DL_CHECK(dl_checkpoint_inspect(a, &info, &err) == DL_OK);
  DL_CHECK(info.schema_version == DL_CHECKPOINT_SCHEMA_VERSION && info.checksums_ok == 1);
  DL_CHECK(info.step == 30123 && info.n == dl_sim_ngrains(s) && info.stage == 0);
  DL_CHECK(info.series_frames == 17);
  DL_CHECK(!strcmp(info.code_version, dl_version()) && !strcmp(info.git_hash, dl_git_hash()));
  DL_CHECK(info.scene_text && !strcmp(info.scene_text, TEST_SCENE));
  dl_ckpt_info_free(&info);
  dl_sim_free(r);
  dl_sim_free(s);
}

/* ---------------------------------------------------------------- resume -------- */
/* straight run base → n vs base → k, write, load, continue → n (threads ta, tb). */
static void resume_case(const char *base, int64_t k, int64_t n, int ta, int tb, const char *tag) {
  struct dl_sim *s = load_or_die(base, NULL);
  dl_sim_set_threads(s, ta);
  advance_to(s, n);
  struct dl_sim *r = load_or_die(base, NULL);
  dl_sim_set_threads(r, ta);
  advance_to(r, k);
  char p[512];
  mkpath(p, sizeof p, "resume-k.h5");
  write_or_die(r, p, 0);
  dl_sim_free(r);
  r = load_or_die(p, NULL);
  dl_sim_set_threads(r, tb);
  advance_to(r, n);
  DL_CHECK_MSG(same_state(s, r, tag), "%s: resumed state differs from the straight run", tag);
  dl_sim_free(r);
  dl_sim_free(s);
}

static void t_deposit(void) {
  /* from creation: k mid-deposition, continuing across a batch insertion (RNG draws) */
  struct dl_sim *s = fresh();
  advance_to(s, 61000);
  struct dl_sim *r = fresh();
  advance_to(r, 29999);
  char p[512];
  mkpath(p, sizeof p, "dep.h5");
  write_or_die(r, p, 0);
  dl_sim_free(r);
  r = load_or_die(p, NULL);
  DL_CHECK(dl_sim_stage(r) == 0);
  advance_to(r, 61000);
  DL_CHECK(dl_sim_ngrains(r) == 180);
  DL_CHECK_MSG(same_state(s, r, "deposit"), "resume during deposition differs");
  dl_sim_free(r);
  dl_sim_free(s);
}

/* Straight from creation into cycling; base.h5 written at relax, resumed across the
 * relax → cycle switch; then resume cases at the cycle stage. */
static void t_cycle(int threads_a, int threads_b) {
  struct dl_sim *s = fresh();
  struct dl_error err;
  while (dl_sim_stage(s) == 0) { /* to the next deposition check, exactly */
    if (dl_sim_advance(s, dl_sim_steps_to_cycle_end(s), &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      exit(99);
    }
  }
  DL_CHECK(dl_sim_stage(s) == 1);
  char base[512];
  mkpath(base, sizeof base, "base.h5");
  write_or_die(s, base, 0);
  dl_sim_free(s);
  /* cross relax → cycle */
  s = load_or_die(base, NULL);
  int64_t t0 = dl_sim_step(s) + dl_sim_steps_to_cycle_end(s); /* stage switch */
  dl_sim_free(s);
  resume_case(base, t0 - 50, t0 + 700, threads_a, threads_b, "relax->cycle");
  /* base at the cycle stage */
  s = load_or_die(base, NULL);
  advance_to(s, t0 + 1);
  DL_CHECK(dl_sim_stage(s) == 2);
  int64_t c0 = t0; /* cycle_step0 */
  write_or_die(s, base, 0);
  dl_sim_free(s);
  const int64_t S = 400;
  resume_case(base, c0 + S + 137, c0 + 3 * S + 11, threads_a, threads_b, "mid-cycle");
  resume_case(base, c0 + 2 * S, c0 + 3 * S + 200, threads_a, threads_b, "cycle boundary");
  {
    struct dl_sim *r = load_or_die(base, NULL);
    advance_to(r, c0 + 2 * S);
    DL_CHECK(dl_sim_phase(r) == 0.0 && dl_sim_cycle(r) == 2);
    dl_sim_free(r);
  }
  /* a chain of several restarts, alternating thread counts */
  s = load_or_die(base, NULL);
  dl_sim_set_threads(s, threads_a);
  int64_t end = c0 + 4 * S + 3;
  advance_to(s, end);
  struct dl_sim *r = load_or_die(base, NULL);
  int64_t ks[] = {c0 + 97, c0 + S, c0 + S + 1, c0 + 2 * S + 250, c0 + 3 * S + 399};
  char p[512];
  for (size_t q = 0; q < sizeof ks / sizeof ks[0]; q++) {
    dl_sim_set_threads(r, q % 2 ? threads_b : threads_a);
    advance_to(r, ks[q]);
    snprintf(p, sizeof p, "%s/chain-%zu.h5", tmpdir, q);
    write_or_die(r, p, 0);
    dl_sim_free(r);
    r = load_or_die(p, NULL);
  }
  dl_sim_set_threads(r, threads_b);
  advance_to(r, end);
  DL_CHECK_MSG(same_state(s, r, "chain"), "a chain of 5 restarts differs from the straight run");
  dl_sim_free(r);
  dl_sim_free(s);
}

/* ---------------------------------------------------------------- bad files ----- */
static void copy_file(const char *a, const char *b) {
  FILE *f = fopen(a, "rb"), *g = fopen(b, "wb");
  char buf[65536];
  size_t n;
  while (f && g && (n = fread(buf, 1, sizeof buf, f)) > 0) fwrite(buf, 1, n, g);
  if (f) fclose(f);
  if (g) fclose(g);
}

static long file_size(const char *p) {
  struct stat st;
  return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

/* Byte offset and size of the first chunk of dataset `name`. */
static int chunk_of(const char *path, const char *name, haddr_t *addr, hsize_t *size) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hsize_t off[2] = {0, 0};
  unsigned mask;
  herr_t e = H5Dget_chunk_info_by_coord(d, off, &mask, addr, size);
  H5Dclose(d);
  H5Fclose(f);
  return e < 0 ? -1 : 0;
}

static void flip_byte(const char *path, long at) {
  FILE *f = fopen(path, "r+b");
  fseek(f, at, SEEK_SET);
  int c = fgetc(f);
  fseek(f, at, SEEK_SET);
  fputc(c ^ 0x20, f);
  fclose(f);
}

static enum dl_status try_load(const char *path, const struct dl_scene *expect, struct dl_error *err) {
  struct dl_sim *s = NULL;
  memset(err, 0, sizeof *err);
  enum dl_status st = dl_checkpoint_load(path, expect, &s, NULL, err);
  if (st == DL_OK) dl_sim_free(s);
  return st;
}

/* Rewrite one value of a dataset through HDF5 (Fletcher32 then matches; CRC32 not). */
static void poke_f64(const char *path, const char *name, double v) {
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  hsize_t n = (hsize_t)H5Sget_simple_extent_npoints(sp);
  double *b = malloc(n * sizeof *b);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, b);
  b[n / 2] = v;
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, b);
  free(b);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
}

static void set_root_i64(const char *path, const char *name, int64_t v, int remove) {
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  if (remove) {
    H5Adelete(f, name);
  } else {
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &v);
    H5Aclose(a);
  }
  H5Fclose(f);
}

static void t_bad(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  struct dl_sim *s = fresh();
  advance_to(s, 30000);
  char good[512], p[512];
  mkpath(good, sizeof good, "good.h5");
  mkpath(p, sizeof p, "bad.h5");
  write_or_die(s, good, 0);
  struct dl_error err;
  enum dl_status st;

  /* truncated */
  copy_file(good, p);
  DL_CHECK(truncate(p, file_size(good) / 2) == 0);
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, p);
  DL_CHECK_STR_CONTAINS(err.msg, "truncated");

  /* a flipped byte inside the data of 'x' (Fletcher32 catches it) */
  copy_file(good, p);
  haddr_t addr = 0;
  hsize_t csz = 0;
  DL_CHECK(chunk_of(p, "x", &addr, &csz) == 0 && csz > 8);
  flip_byte(p, (long)(addr + csz / 2));
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, p);
  DL_CHECK_STR_CONTAINS(err.msg, "dataset 'x'");
  DL_CHECK_STR_CONTAINS(err.msg, "corrupted");
  struct dl_ckpt_info info;
  DL_CHECK(dl_checkpoint_inspect(p, &info, &err) == DL_ERR_CORRUPT);
  DL_CHECK(info.checksums_ok == 0);
  DL_CHECK_STR_CONTAINS(info.first_bad, "dataset 'x'");
  dl_ckpt_info_free(&info);

  /* a changed value with a consistent Fletcher32: the CRC32 catches it */
  copy_file(good, p);
  poke_f64(p, "vy", 123.0);
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, "dataset 'vy': CRC32 mismatch");

  /* a missing dataset */
  copy_file(good, p);
  {
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "omega", H5P_DEFAULT);
    H5Fclose(f);
  }
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, "dataset 'omega' is missing");
  DL_CHECK(dl_checkpoint_inspect(p, &info, &err) == DL_ERR_CORRUPT);
  dl_ckpt_info_free(&info);

  /* not HDF5 at all */
  {
    FILE *f = fopen(p, "w");
    fputs("effects = [\"gravity\"];\n", f);
    fclose(f);
  }
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, "not an HDF5 file");
  /* empty file */
  {
    FILE *f = fopen(p, "w");
    fclose(f);
  }
  DL_CHECK(try_load(p, NULL, &err) == DL_ERR_CORRUPT);

  /* another program's HDF5 file */
  {
    hid_t f = H5Fcreate(p, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t d = 4;
    hid_t sp = H5Screate_simple(1, &d, NULL);
    hid_t ds = H5Dcreate2(f, "x", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    double v[4] = {1, 2, 3, 4};
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(ds);
    H5Sclose(sp);
    H5Fclose(f);
  }
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_SCHEMA);
  DL_CHECK_STR_CONTAINS(err.msg, "not a dilato checkpoint");

  /* a newer schema version */
  copy_file(good, p);
  set_root_i64(p, "schema_version", DL_CHECKPOINT_SCHEMA_VERSION + 1, 0);
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_SCHEMA);
  {
    char want[64];
    snprintf(want, sizeof want, "schema_version = %d is newer", DL_CHECKPOINT_SCHEMA_VERSION + 1);
    DL_CHECK_STR_CONTAINS(err.msg, want);
  }

  /* no completion marker */
  copy_file(good, p);
  set_root_i64(p, "complete", 0, 1);
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, "incomplete checkpoint");

  /* a scene whose physics differ: the message names every differing field */
  {
    char text[2048];
    snprintf(text, sizeof text, "%scontact = { kn = 2e5; };\n", TEST_SCENE);
    char *q = strstr(text, "seed = 7");
    q[7] = '8';
    struct dl_scene sc;
    scene_from(text, &sc);
    st = try_load(good, &sc, &err);
    DL_CHECK(st == DL_ERR_MISMATCH);
    DL_CHECK_STR_CONTAINS(err.msg, good);
    DL_CHECK_STR_CONTAINS(err.msg, "contact.kn");
    DL_CHECK_STR_CONTAINS(err.msg, "grains.seed");
    dl_scene_free(&sc);
  }
  /* run-length and output fields may change: they are taken from expect */
  {
    char text[2048];
    snprintf(text, sizeof text, "%soutput = { checkpoint_keep = 7; };\n", TEST_SCENE);
    char *q = strstr(text, "cycles = 1000");
    memcpy(q, "cycles = 2000", 13);
    struct dl_scene sc;
    scene_from(text, &sc);
    struct dl_sim *r = NULL;
    DL_CHECK(dl_checkpoint_load(good, &sc, &r, NULL, &err) == DL_OK);
    if (r) {
      DL_CHECK(dl_sim_scene(r)->cycles == 2000 && dl_sim_scene(r)->checkpoint_keep == 7);
      DL_CHECK(dl_sim_state_hash(r) == dl_sim_state_hash(s));
      dl_sim_free(r);
    }
    dl_scene_free(&sc);
  }
  /* a state that passes the checksums but is not a valid state (repeated grain id) */
  copy_file(good, p);
  {
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "memory_order", H5P_DEFAULT);
    int64_t ids[512];
    H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids);
    ids[1] = ids[0];
    H5Dwrite(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids);
    /* fix the CRC so only the content check can refuse it */
    hid_t sp = H5Dget_space(d);
    long n = (long)H5Sget_simple_extent_npoints(sp);
    H5Sclose(sp);
    H5Dclose(d);
    H5Fclose(f);
    int64_t crc = (int64_t)crc32(crc32(0L, Z_NULL, 0), (const unsigned char *)ids, (uInt)(n * 8));
    f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t o = H5Oopen(f, "memory_order", H5P_DEFAULT);
    hid_t a = H5Aopen(o, "crc32", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &crc);
    H5Aclose(a);
    H5Oclose(o);
    H5Fclose(f);
  }
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_CORRUPT);
  DL_CHECK_STR_CONTAINS(err.msg, "memory_order");
  DL_CHECK_STR_CONTAINS(err.msg, "repeated");

  /* a missing file */
  mkpath(p, sizeof p, "does-not-exist.h5");
  st = try_load(p, NULL, &err);
  DL_CHECK(st == DL_ERR_IO);
  DL_CHECK_STR_CONTAINS(err.msg, "does-not-exist.h5");
  dl_sim_free(s);
}

/* ---------------------------------------------------------------- folder -------- */
static void t_latest(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  struct dl_sim *s = fresh();
  char dir[512], p[1024], got[1024], skipped[2048];
  mkpath(dir, sizeof dir, "restart");
  mkdir(dir, 0777);
  struct dl_error err;
  DL_CHECK(dl_checkpoint_latest(dir, got, sizeof got, skipped, sizeof skipped, &err) == DL_ERR_NOTFOUND);
  int64_t steps[] = {1000, 2000, 3000};
  for (int k = 0; k < 3; k++) {
    advance_to(s, steps[k]);
    dl_checkpoint_name(dir, steps[k], p, sizeof p);
    write_or_die(s, p, k);
  }
  dl_checkpoint_name(dir, 2000, p, sizeof p);
  DL_CHECK_STR_CONTAINS(p, "restart/ckpt-000000002000.h5");
  DL_CHECK(dl_checkpoint_latest(dir, got, sizeof got, skipped, sizeof skipped, &err) == DL_OK);
  DL_CHECK_STR_CONTAINS(got, "ckpt-000000003000.h5");
  DL_CHECK(skipped[0] == '\0');
  /* corrupt the newest: latest skips it and says why */
  dl_checkpoint_name(dir, 3000, p, sizeof p);
  haddr_t addr;
  hsize_t csz;
  DL_CHECK(chunk_of(p, "y", &addr, &csz) == 0);
  flip_byte(p, (long)(addr + csz / 3));
  /* an unrelated file and a stale temp file are ignored */
  snprintf(got, sizeof got, "%s/notes.txt", dir);
  FILE *f = fopen(got, "w");
  fputs("x", f);
  fclose(f);
  snprintf(got, sizeof got, "%s/ckpt-000000009000.h5.tmp", dir);
  f = fopen(got, "w");
  fputs("partial", f);
  fclose(f);
  DL_CHECK(dl_checkpoint_latest(dir, got, sizeof got, skipped, sizeof skipped, &err) == DL_OK);
  DL_CHECK_STR_CONTAINS(got, "ckpt-000000002000.h5");
  DL_CHECK_STR_CONTAINS(skipped, "ckpt-000000003000.h5");
  DL_CHECK_STR_CONTAINS(skipped, "dataset 'y'");
  struct dl_sim *r = load_or_die(got, NULL);
  DL_CHECK(dl_sim_step(r) == 2000);
  dl_sim_free(r);
  /* prune keeping 1: the newest valid (2000) stays, 1000 goes, the damaged newer one is
   * left for inspection, the stale temp file is removed */
  DL_CHECK(dl_checkpoint_prune(dir, 1, &err) == DL_OK);
  dl_checkpoint_name(dir, 1000, p, sizeof p);
  DL_CHECK(file_size(p) < 0);
  dl_checkpoint_name(dir, 2000, p, sizeof p);
  DL_CHECK(file_size(p) > 0);
  snprintf(got, sizeof got, "%s/ckpt-000000009000.h5.tmp", dir);
  DL_CHECK(file_size(got) < 0);
  /* keep 3 with four good files: the oldest goes */
  for (int64_t st = 4000; st <= 6000; st += 1000) {
    advance_to(s, st);
    dl_checkpoint_name(dir, st, p, sizeof p);
    write_or_die(s, p, 0);
  }
  DL_CHECK(dl_checkpoint_prune(dir, 3, &err) == DL_OK);
  dl_checkpoint_name(dir, 2000, p, sizeof p);
  DL_CHECK(file_size(p) < 0);
  dl_checkpoint_name(dir, 4000, p, sizeof p);
  DL_CHECK(file_size(p) > 0);
  /* all damaged → NOTFOUND, each one described */
  char d2[512];
  mkpath(d2, sizeof d2, "restart2");
  mkdir(d2, 0777);
  dl_checkpoint_name(d2, 5, p, sizeof p);
  f = fopen(p, "w");
  fputs("junk", f);
  fclose(f);
  DL_CHECK(dl_checkpoint_latest(d2, got, sizeof got, skipped, sizeof skipped, &err) == DL_ERR_NOTFOUND);
  DL_CHECK_STR_CONTAINS(skipped, "not an HDF5 file");
  dl_sim_free(s);
}

/* ---------------------------------------------------------------- fault --------- */
static void t_fault(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  struct dl_sim *s = fresh();
  advance_to(s, 500);
  char dir[512], old[512], tmp[520];
  mkpath(dir, sizeof dir, "fault");
  mkdir(dir, 0777);
  dl_checkpoint_name(dir, 500, old, sizeof old);
  write_or_die(s, old, 0);
  uint64_t h_old = dl_sim_state_hash(s);
  advance_to(s, 700);
  int ks[] = {1, 3, 12, 20, 31};
  for (size_t q = 0; q < sizeof ks / sizeof ks[0]; q++) {
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
      char v[64];
      snprintf(v, sizeof v, "abort-after-dataset:%d", ks[q]);
      setenv("DILATO_FAULT_CKPT", v, 1);
      struct dl_error err;
      /* overwrite the old checkpoint's very path: it must survive the kill */
      dl_checkpoint_write(s, old, 0, &err);
      _exit(0);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    DL_CHECK_MSG(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL, "K = %d: writer was not killed", ks[q]);
    snprintf(tmp, sizeof tmp, "%s.tmp", old);
    DL_CHECK(file_size(tmp) >= 0); /* the half-written temp file is there ... */
    struct dl_error err;
    DL_CHECK(try_load(tmp, NULL, &err) != DL_OK); /* ... and refused */
    struct dl_sim *r = NULL;
    DL_CHECK(dl_checkpoint_load(old, NULL, &r, NULL, &err) == DL_OK);
    DL_CHECK(r && dl_sim_state_hash(r) == h_old && dl_sim_step(r) == 500);
    dl_sim_free(r);
    char got[512];
    DL_CHECK(dl_checkpoint_latest(dir, got, sizeof got, NULL, 0, &err) == DL_OK && !strcmp(got, old));
  }
  /* without the fault the same write replaces the file and removes the temp file */
  struct dl_error err;
  DL_CHECK(dl_checkpoint_write(s, old, 0, &err) == DL_OK);
  DL_CHECK(file_size(tmp) < 0);
  struct dl_sim *r = load_or_die(old, NULL);
  DL_CHECK(dl_sim_step(r) == 700 && dl_sim_state_hash(r) == dl_sim_state_hash(s));
  dl_sim_free(r);
  dl_sim_free(s);
}

/* ---------------------------------------------------------------- fixture ------- */
static unsigned long long fixture_bits(double x) {
  unsigned long long u;
  memcpy(&u, &x, sizeof u);
  return u;
}

/* The header_crc32 of a file's root attributes as the reader computes it (restart/SCHEMA.md):
 * rewritten after a root attribute was changed on purpose, so that the change itself is
 * what a reader meets. */
static void rewrite_header_crc(const char *path) {
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  char cv[32] = "", gh[64] = "", sp[1024] = "";
  int64_t ver = 0, sf = 0, ef = 0, cy = 0;
  double ph = 0.0;
  const char *sn[3] = {"code_version", "git_hash", "scene_path"};
  char *sd[3] = {cv, gh, sp};
  size_t ss[3] = {sizeof cv, sizeof gh, sizeof sp};
  for (int k = 0; k < 3; k++) {
    hid_t a = H5Aopen(f, sn[k], H5P_DEFAULT), t = H5Aget_type(a);
    char *v = NULL;
    if (H5Tis_variable_str(t) > 0) {
      hid_t m = H5Tcopy(H5T_C_S1);
      H5Tset_size(m, H5T_VARIABLE);
      H5Aread(a, m, &v);
      snprintf(sd[k], ss[k], "%s", v ? v : "");
      H5free_memory(v);
      H5Tclose(m);
    } else {
      const size_t n = H5Tget_size(t);
      char *b = calloc(n + 1, 1);
      H5Aread(a, t, b);
      snprintf(sd[k], ss[k], "%s", b);
      free(b);
    }
    H5Tclose(t);
    H5Aclose(a);
  }
  const char *in[4] = {"schema_version", "series_frames", "effects", "cycle"};
  int64_t *iv[4] = {&ver, &sf, &ef, &cy};
  for (int k = 0; k < 4; k++) {
    hid_t a = H5Aopen(f, in[k], H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_INT64, iv[k]);
    H5Aclose(a);
  }
  hid_t a = H5Aopen(f, "phase", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_DOUBLE, &ph);
  H5Aclose(a);
  uint64_t pb;
  memcpy(&pb, &ph, sizeof pb);
  char text[1536];
  int len = snprintf(text, sizeof text,
                     "schema_version=%lld\ncode_version=%s\ngit_hash=%s\nseries_frames=%lld\neffects=%lld\n"
                     "cycle=%lld\nphase=%016llx\nscene_path=%s\n",
                     (long long)ver, cv, gh, (long long)sf, (long long)ef, (long long)cy, (unsigned long long)pb, sp);
  const int64_t crc = (int64_t)crc32(crc32(0L, Z_NULL, 0), (const unsigned char *)text, (uInt)len);
  a = H5Aopen(f, "header_crc32", H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &crc);
  H5Aclose(a);
  H5Fclose(f);
}

/* A golden fixture of schema `version` loads and continues to the hash it records (and,
 * from schema 4 on, to the energy budget's sums it records; from schema 5 on, to the
 * tangential springs' drive). Files of schemas 1 to 4 have the constant k_t. */
static void t_fixture(int version) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  char h5[1024], txt[1024];
  snprintf(h5, sizeof h5, "%s/restart/fixtures/v%d-cycle.h5", src ? src : "..", version);
  snprintf(txt, sizeof txt, "%s/restart/fixtures/v%d-cycle.txt", src ? src : "..", version);
  FILE *f = fopen(txt, "r");
  DL_CHECK_MSG(f != NULL, "cannot open %s", txt);
  if (!f) return;
  long long steps = 0, e_step0 = -1;
  unsigned long long h_load = 0, h_after = 0, wd0 = 0, dd0 = 0, wd1 = 0, dd1 = 0;
  unsigned long long tp0 = 0, tw0 = 0, tp1 = 0, tw1 = 0;
  char line[256];
  while (fgets(line, sizeof line, f)) {
    sscanf(line, "steps = %lld", &steps);
    sscanf(line, "hash_at_load = %llx", &h_load);
    sscanf(line, "hash_after = %llx", &h_after);
    /* schema 4: the energy budget's sums, as the bits of the doubles */
    sscanf(line, "energy_step0 = %lld", &e_step0);
    sscanf(line, "w_drive_at_load = %llx", &wd0);
    sscanf(line, "d_damp_at_load = %llx", &dd0);
    sscanf(line, "w_drive_after = %llx", &wd1);
    sscanf(line, "d_damp_after = %llx", &dd1);
    /* schema 5: the tangential springs' drive, pairs and walls */
    sscanf(line, "w_drive_t_pairs_at_load = %llx", &tp0);
    sscanf(line, "w_drive_t_walls_at_load = %llx", &tw0);
    sscanf(line, "w_drive_t_pairs_after = %llx", &tp1);
    sscanf(line, "w_drive_t_walls_after = %llx", &tw1);
  }
  const int budget = version >= 4, reff = version >= 5;
  if (budget) DL_CHECK(e_step0 > 0 && wd0 && dd0 && wd1 && dd1);
  if (reff) DL_CHECK(tp0 && tw0 && tp1 && tw1 && tp1 != tp0 && tw1 != tw0);
  fclose(f);
  DL_CHECK(steps > 0 && h_load != 0 && h_after != 0);
  struct dl_ckpt_info info;
  struct dl_error err;
  DL_CHECK(dl_checkpoint_inspect(h5, &info, &err) == DL_OK);
  DL_CHECK(info.schema_version == version && info.checksums_ok);
  DL_CHECK(info.n >= 200);
  DL_CHECK(!!(info.effects & DL_EFFECT_KT_REFF) == reff);
  dl_ckpt_info_free(&info);
  struct dl_sim *s = NULL;
  DL_CHECK_MSG(dl_checkpoint_load(h5, NULL, &s, NULL, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  DL_CHECK(dl_sim_stress_nslices(s) == 16);
  DL_CHECK_MSG(dl_sim_state_hash(s) == h_load, "hash at load %016llx, fixture says %016llx",
               (unsigned long long)dl_sim_state_hash(s), h_load);
  if (budget) { /* the sums as they were written, and the rule */
    struct dl_sim_energy en;
    dl_sim_energy(s, &en);
    DL_CHECK(en.on && en.step0 == e_step0);
    DL_CHECK_MSG(fixture_bits(en.w_drive) == wd0 && fixture_bits(en.d_damp) == dd0,
                 "budget at load: drive %016llx damp %016llx", fixture_bits(en.w_drive), fixture_bits(en.d_damp));
    DL_CHECK(dl_sim_scene(s)->slip == DL_SLIP_NEVER);
    DL_CHECK_MSG(fixture_bits(en.w_drive_t_pairs) == tp0 && fixture_bits(en.w_drive_t_walls) == tw0,
                 "tangential drive at load: pairs %016llx walls %016llx", fixture_bits(en.w_drive_t_pairs),
                 fixture_bits(en.w_drive_t_walls));
  }
  /* the k_t scaling: "reff" in schema 5's fixture, "constant" in every older one */
  DL_CHECK(dl_sim_scene(s)->kt_scaling == (reff ? DL_KT_REFF : DL_KT_CONSTANT));
  DL_CHECK(!!(dl_sim_scene(s)->effects & DL_EFFECT_KT_REFF) == reff);
  uint64_t digest1 = 0;
  for (int th = 1; th <= 2; th++) {
    struct dl_sim *r = load_or_die(h5, NULL);
    dl_sim_set_threads(r, th);
    DL_CHECK(budget ? dl_sim_energy_advance(r, steps, &err) == DL_OK : dl_sim_advance(r, steps, &err) == DL_OK);
    if (budget) {
      struct dl_sim_energy en;
      dl_sim_energy(r, &en);
      DL_CHECK_MSG(fixture_bits(en.w_drive) == wd1 && fixture_bits(en.d_damp) == dd1,
                   "%d threads: budget after %lld steps: drive %016llx damp %016llx", th, steps,
                   fixture_bits(en.w_drive), fixture_bits(en.d_damp));
      DL_CHECK_MSG(fixture_bits(en.w_drive_t_pairs) == tp1 && fixture_bits(en.w_drive_t_walls) == tw1,
                   "%d threads: tangential drive after %lld steps: pairs %016llx walls %016llx", th, steps,
                   fixture_bits(en.w_drive_t_pairs), fixture_bits(en.w_drive_t_walls));
    }
    DL_CHECK_MSG(dl_sim_state_hash(r) == h_after, "%d threads: hash after %lld steps %016llx, fixture says %016llx",
                 th, steps, (unsigned long long)dl_sim_state_hash(r), h_after);
    /* the whole state (generator, accumulators, neighbour references too) */
    if (th == 1) digest1 = dl_sim_state_digest(r, 0);
    DL_CHECK_MSG(dl_sim_state_digest(r, 0) == digest1, "%d threads: state digest differs from 1 thread's", th);
    dl_sim_free(r);
  }
  dl_sim_free(s);
  if (reff) { /* the same file called schema 4 (its CRC made consistent): no dilato wrote that */
    char p[1024];
    mkpath(p, sizeof p, "v5-as-v4.h5");
    copy_file(h5, p);
    set_root_i64(p, "schema_version", 4, 0);
    rewrite_header_crc(p);
    struct dl_sim *r = NULL;
    DL_CHECK(dl_checkpoint_load(p, NULL, &r, NULL, &err) == DL_ERR_CORRUPT);
    DL_CHECK_STR_CONTAINS(err.msg, "holds kt_reff (bit 0x100), which files of schema 4 cannot hold");
    if (r) dl_sim_free(r);
    /* and with schema 5 put back, the same rewriting gives the file as it was */
    set_root_i64(p, "schema_version", 5, 0);
    rewrite_header_crc(p);
    DL_CHECK_MSG(dl_checkpoint_load(p, NULL, &r, NULL, &err) == DL_OK, "%s", err.msg);
    DL_CHECK(r && dl_sim_state_hash(r) == h_load);
    if (r) dl_sim_free(r);
  }
}

int main(int argc, char **argv) {
  const char *g = argc > 1 ? argv[1] : "roundtrip";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/dl_restart_%s_XXXXXX", g);
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 99;
  }
  if (!strcmp(g, "roundtrip")) t_roundtrip();
  else if (!strcmp(g, "deposit")) t_deposit();
  else if (!strcmp(g, "cycle1")) t_cycle(1, 1);
  else if (!strcmp(g, "cycle2")) t_cycle(2, 2);
  else if (!strcmp(g, "threads")) t_cycle(1, 2);
  else if (!strcmp(g, "bad")) t_bad();
  else if (!strcmp(g, "latest")) t_latest();
  else if (!strcmp(g, "fault")) t_fault();
  else if (!strcmp(g, "fixture")) t_fixture(1);
  else if (!strcmp(g, "fixture_v2")) t_fixture(2);
  else if (!strcmp(g, "fixture_v4")) t_fixture(4);
  else if (!strcmp(g, "fixture_v5")) t_fixture(5);
  else {
    fprintf(stderr, "unknown group %s\n", g);
    return 2;
  }
  if (!dl_test_fail) {
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd)) fprintf(stderr, "could not remove %s\n", tmpdir);
  } else {
    fprintf(stderr, "files kept in %s\n", tmpdir);
  }
  DL_TEST_MAIN_END();
}
