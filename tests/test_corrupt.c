/* test_corrupt.c — the corruption matrix and the forged checkpoints.
 *
 * A valid schema-2 checkpoint (the v1 fixture's state, written again) is damaged in
 * every class of its bytes — superblock, object headers (the root group's attributes
 * included), layout messages (every dataset's rank byte set to 0: the SIGFPE of HDF5
 * 1.10's H5D__chunk_set_info), B-tree nodes, heaps, chunk data — and truncated at every
 * class boundary and at evenly spaced sizes. Each damaged copy must be refused with a
 * message naming the file, or accepted with exactly the original state (state hash at
 * load and after 200 further steps, series frames, step, cycle, phase). A sample is
 * also put beside an older valid checkpoint: the search for the newest valid one must
 * then find one (never blocked), and `dilato inspect` must exit 0 or 1 (never >= 128).
 * Then checksum-consistent forgeries (sizes, ranges, permutations, pair ends, RNG,
 * counters, attributes) must each be refused with the expected message.
 *
 * Usage: test_corrupt [matrix|forged|all] [--stride K]  (K = 1: every metadata byte;
 * the label-`slow` variant).  Prints the numbers: cases, refused, accepted, crashes
 * contained in the verifier, crashes, hangs (> 10 s), peak memory. */
#define _GNU_SOURCE
#include <errno.h>
#include <hdf5.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dl_test.h"

/* Under AddressSanitizer (the CI's sanitizer pass) a verifier child that HDF5 crashes dies
 * by SIGABRT (ASan turns the fault into an abort), and the shadow memory makes the resident
 * size meaningless: the signal number and the memory bar are then not asserted. */
#if defined(__SANITIZE_ADDRESS__)
#define DL_UNDER_ASAN 1
#else
#define DL_UNDER_ASAN 0
#endif
#define DL_FPE_SIGNAL (DL_UNDER_ASAN ? "(signal 6" : "(signal 8")
/* The slowest case must stay below this: a hang would take far longer. Under ASan a case
 * that HDF5 crashes writes a report and its child is slow to die; on a loaded 2-core machine
 * (two simulations beside the sanitizer pass) one took 11.2 s against the 10 s bar. */
#define DL_HANG_S (DL_UNDER_ASAN ? 60.0 : 10.0)

static char T[PATH_MAX];           /* scratch folder                 */
static char ORIG[PATH_MAX + 32];   /* the valid checkpoint           */
static unsigned char *img;         /* its bytes                      */
static long img_len;
static uint64_t h_load, h_after;   /* reference hashes               */
static long frames0;
static int64_t step0;
static long cycle0;
static double phase0;
#define AFTER_STEPS 200

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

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

static int spit(const char *p, const unsigned char *b, long len) {
  FILE *f = fopen(p, "wb");
  if (!f) return -1;
  int bad = fwrite(b, 1, (size_t)len, f) != (size_t)len;
  bad |= fclose(f) != 0;
  return bad ? -1 : 0;
}

/* ---------------------------------------------------------------- the classes --- */
enum cls { C_SUPER, C_OHDR, C_ROOT, C_LAYOUT, C_RANK, C_BTREE, C_HEAP, C_DATA, C_TRUNC, C_NCLS };
static const char *cls_name[C_NCLS] = {"superblock", "object header", "root attributes", "layout message",
                                       "rank byte = 0", "B-tree node", "heap", "chunk data", "truncation"};

struct mcase {
  enum cls c;
  long off;          /* byte offset (or the new length for a truncation) */
  unsigned char xr;  /* XOR mask; 0 with C_RANK: set the byte to 0       */
};
static struct mcase *cases;
static long ncases, capcases;

static void add(enum cls c, long off, unsigned char xr) {
  if (off < 0 || off >= img_len) return;
  if (ncases == capcases) {
    capcases = capcases ? 2 * capcases : 1024;
    cases = realloc(cases, (size_t)capcases * sizeof *cases);
  }
  cases[ncases++] = (struct mcase){c, off, xr};
}

static unsigned rd16(long at) { return (unsigned)img[at] | (unsigned)img[at + 1] << 8; }
static unsigned long rd32(long at) { return (unsigned long)rd16(at) | (unsigned long)rd16(at + 2) << 16; }

static const char *DSETS[64];
static int ndsets;
static herr_t collect(hid_t g, const char *name, const H5L_info_t *li, void *op) {
  (void)g, (void)li, (void)op;
  if (ndsets < 64) DSETS[ndsets++] = strdup(name);
  return 0;
}

/* Object header (v1) of `obj`: every message; layout messages classed on their own. */
static void header_cases(hid_t f, const char *obj, int stride, int full_layout) {
  H5O_info_t oi;
  if (H5Oget_info_by_name2(f, obj, &oi, H5O_INFO_BASIC | H5O_INFO_HDR, H5P_DEFAULT) < 0) return;
  long a = (long)oi.addr, total = (long)oi.hdr.space.total;
  int root = !strcmp(obj, "/");
  if (a <= 0 || a + 16 > img_len || img[a] != 1) { /* not a v1 header: opaque bytes */
    for (long k = 0; k < total; k += stride) add(root ? C_ROOT : C_OHDR, a + k, 0xff);
    return;
  }
  for (long k = 0; k < 16; k++) add(root ? C_ROOT : C_OHDR, a + k, 0xff);
  long hsz = (long)rd32(a + 8);
  long reg[16][2] = {{a + 16, a + 16 + hsz}};
  int nreg = 1;
  for (int r = 0; r < nreg; r++) {
   long p = reg[r][0], end = reg[r][1] < img_len ? reg[r][1] : img_len;
   while (p + 8 <= end) {
    unsigned type = rd16(p), size = rd16(p + 2);
    if (type == 0x0010 && size >= 16 && nreg < 16) { /* continuation: offset, length */
      long co = (long)(rd32(p + 8) | (unsigned long)rd32(p + 12) << 32);
      long cl = (long)(rd32(p + 16) | (unsigned long)rd32(p + 20) << 32);
      if (co > 0 && co < img_len) {
        reg[nreg][0] = co;
        reg[nreg][1] = co + cl;
        nreg++;
      }
    }
    for (long k = 0; k < 8; k++) add(root ? C_ROOT : C_OHDR, p + k, 0xff); /* message header */
    if (type == 0x0008) {
      long len = (long)size < 40 ? (long)size : 40;
      for (long k = 0; k < len; k += full_layout ? 1 : 2) {
        add(C_LAYOUT, p + 8 + k, 0xff);
        add(C_LAYOUT, p + 8 + k, 0x01);
      }
      if (img[p + 8] == 3 && img[p + 9] == 2) add(C_RANK, p + 10, 0); /* v3 chunked: dimensionality */
    } else {
      for (long k = 0; k < (long)size; k += root ? 1 + stride / 4 : stride) add(root ? C_ROOT : C_OHDR, p + 8 + k, 0xff);
    }
    p += 8 + (long)size;
   }
  }
}

static void build_cases(int stride) {
  ncases = 0;
  for (long k = 0; k < 136; k++) {
    add(C_SUPER, k, 0xff);
    add(C_SUPER, k, 0x01);
  }
  hid_t f = H5Fopen(ORIG, H5F_ACC_RDONLY, H5P_DEFAULT);
  ndsets = 0;
  H5Literate(f, H5_INDEX_NAME, H5_ITER_INC, NULL, collect, NULL);
  header_cases(f, "/", stride, 1);
  for (int q = 0; q < ndsets; q++) {
    int full = stride == 1 || !strcmp(DSETS[q], "n") || !strcmp(DSETS[q], "x") || !strcmp(DSETS[q], "zw") ||
               !strcmp(DSETS[q], "pair_i") || !strcmp(DSETS[q], "rng_state");
    header_cases(f, DSETS[q], stride, full);
    hid_t d = H5Dopen2(f, DSETS[q], H5P_DEFAULT);
    hid_t sp = H5Dget_space(d);
    hsize_t nch = 0;
    H5Dget_num_chunks(d, sp, &nch);
    for (hsize_t c = 0; c < nch; c++) {
      hsize_t off[2];
      unsigned mask;
      haddr_t addr;
      hsize_t size;
      if (H5Dget_chunk_info(d, sp, c, off, &mask, &addr, &size) < 0) continue;
      long a = (long)addr, s = (long)size;
      long at[] = {a, a + s / 3, a + s / 2, a + s - 5, a + s - 1}; /* ... and the Fletcher32 at the end */
      for (int k = 0; k < 5; k++) add(C_DATA, at[k], k % 2 ? 0x01 : 0x80);
      if (stride == 1)
        for (long k = 0; k < s; k += 16) add(C_DATA, a + k, 0x10);
    }
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Fclose(f);
  /* B-tree nodes and heaps by their signatures */
  for (long p = 0; p + 4 <= img_len; p++) {
    if (!memcmp(img + p, "TREE", 4)) {
      for (long k = 0; k < 24; k++) add(C_BTREE, p + k, 0xff);
      for (long k = 24; k < 96; k += stride > 1 ? 3 : 1) add(C_BTREE, p + k, 0xff);
    } else if (!memcmp(img + p, "HEAP", 4) || !memcmp(img + p, "SNOD", 4)) {
      for (long k = 0; k < 64; k += stride > 1 ? 2 : 1) add(C_HEAP, p + k, 0xff);
    }
  }
  /* truncations: at the start of every class sample, and evenly spaced */
  long nt = ncases;
  for (long k = 0; k < nt; k += 97) add(C_TRUNC, cases[k].off, 0);
  for (int k = 0; k < 60; k++) add(C_TRUNC, (long)((double)img_len * k / 60.0), 0);
  add(C_TRUNC, img_len - 1, 0);
}

/* The quick matrix: at most cap[c] cases of class c, evenly spread over its list. */
static void thin_cases(void) {
  static const long cap[C_NCLS] = {100, 200, 120, 140, 1000, 120, 40, 60, 60};
  long have[C_NCLS] = {0}, keep[C_NCLS] = {0};
  for (long k = 0; k < ncases; k++) have[cases[k].c]++;
  long m = 0, seen[C_NCLS] = {0};
  for (long k = 0; k < ncases; k++) {
    enum cls c = cases[k].c;
    long i = seen[c]++;
    /* keep case i of have[c] when it is the next of cap[c] evenly spaced picks */
    long want = have[c] <= cap[c] ? i : (keep[c] * have[c]) / cap[c];
    if (i == want && keep[c] < cap[c]) {
      keep[c]++;
      cases[m++] = cases[k];
    }
  }
  ncases = m;
}

/* ---------------------------------------------------------------- one case ------ */
struct tally {
  long n, refused, accepted, contained, cli_runs, cli_bad, latest_runs, latest_bad, wrong_state, no_msg, flaky;
  double tmax;
  long per[C_NCLS][3]; /* cases, refused, contained */
};

static int state_matches(const char *p, char *why, size_t wsz) {
  struct dl_sim *s = NULL;
  struct dl_error err = {0};
  long frames = -1;
  if (dl_checkpoint_load(p, NULL, &s, &frames, &err) != DL_OK) {
    snprintf(why, wsz, "verify passed but load refused: %s", err.msg);
    return 0;
  }
  int ok = dl_sim_state_hash(s) == h_load && frames == frames0 && dl_sim_step(s) == step0;
  if (ok && dl_sim_advance(s, AFTER_STEPS, &err) == DL_OK)
    ok = dl_sim_state_hash(s) == h_after;
  else
    ok = 0;
  if (!ok) snprintf(why, wsz, "accepted with a different state (frames %ld)", frames);
  dl_sim_free(s);
  return ok;
}

static int run_cli_inspect(const char *bin, const char *p, int *status_out) {
  char cmd[3 * PATH_MAX];
  snprintf(cmd, sizeof cmd, "'%s' inspect '%s' >/dev/null 2>'%s/cli.err'", bin, p, T);
  int rc = system(cmd);
  *status_out = rc;
  if (rc == -1 || !WIFEXITED(rc)) return 0;
  int ex = WEXITSTATUS(rc);
  if (ex == 0) return 1;
  if (ex != 1) return 0;
  char ep[PATH_MAX + 16];
  snprintf(ep, sizeof ep, "%s/cli.err", T);
  long el = 0;
  unsigned char *e = slurp(ep, &el);
  int named = e && el > 0 && memmem(e, (size_t)el, p, strlen(p)) != NULL;
  free(e);
  return named;
}

static void one_case(const struct mcase *mc, long idx, const char *bin, struct tally *ty) {
  char p[PATH_MAX + 32];
  snprintf(p, sizeof p, "%s/case.h5", T);
  long len = img_len;
  unsigned char saved = 0;
  if (mc->c == C_TRUNC) {
    len = mc->off;
  } else {
    saved = img[mc->off];
    img[mc->off] = mc->c == C_RANK ? 0 : (unsigned char)(img[mc->off] ^ mc->xr);
  }
  spit(p, img, len);
  if (mc->c != C_TRUNC) img[mc->off] = saved;
  double t0 = now();
  struct dl_ckpt_info info;
  struct dl_error err = {0};
  enum dl_status st = dl_checkpoint_verify(p, NULL, &info, &err);
  dl_ckpt_info_free(&info);
  ty->n++;
  ty->per[mc->c][0]++;
  int contained = st != DL_OK && strstr(err.msg, "(signal ") != NULL;
  if (st != DL_OK) {
    ty->refused++;
    ty->per[mc->c][1]++;
    if (contained) {
      ty->contained++;
      ty->per[mc->c][2]++;
    }
    if (!err.msg[0] || !strstr(err.msg, p)) {
      ty->no_msg++;
      fprintf(stderr, "case %ld (%s at %ld): refused without a message naming the file: '%s'\n", idx,
              cls_name[mc->c], mc->off, err.msg);
    }
  } else {
    ty->accepted++;
    char why[2300];
    if (!state_matches(p, why, sizeof why)) {
      ty->wrong_state++;
      fprintf(stderr, "case %ld (%s at %ld ^ %#x): %s\n", idx, cls_name[mc->c], mc->off, mc->xr, why);
    }
  }
  /* never blocked: beside an older valid checkpoint, the newest valid one is found */
  if (idx % 6 == 0 || contained) {
    char d[PATH_MAX + 32], a[PATH_MAX + 64], b[PATH_MAX + 64], got[PATH_MAX + 64];
    snprintf(d, sizeof d, "%s/run", T);
    snprintf(a, sizeof a, "%s/ckpt-000000000001.h5", d);
    snprintf(b, sizeof b, "%s/ckpt-000099999999.h5", d);
    spit(b, img, len);
    if (mc->c != C_TRUNC) {
      unsigned char *c2 = slurp(p, &len);
      spit(b, c2, len);
      free(c2);
    }
    struct dl_error e2 = {0};
    ty->latest_runs++;
    enum dl_status ls = dl_checkpoint_latest(d, got, sizeof got, NULL, 0, &e2);
    if (ls == DL_OK && st == DL_OK && !strcmp(got, a)) {
      /* accepted (with the original state) once, refused the second time: counted, not
       * a failure — a valid checkpoint was found and the damaged file was not used */
      ty->flaky++;
      fprintf(stderr, "case %ld (%s at %ld): verdict changed between two verifications\n", idx,
              cls_name[mc->c], mc->off);
    } else if (ls != DL_OK || (st != DL_OK && strcmp(got, a)) || (st == DL_OK && strcmp(got, b))) {
      ty->latest_bad++;
      fprintf(stderr, "case %ld (%s at %ld): latest: %s (%s)\n", idx, cls_name[mc->c], mc->off,
              ls == DL_OK ? got : "none", e2.msg);
    }
    unlink(b);
  }
  if (bin && (idx % 16 == 0 || contained)) {
    int rc;
    ty->cli_runs++;
    if (!run_cli_inspect(bin, p, &rc)) {
      ty->cli_bad++;
      fprintf(stderr, "case %ld (%s at %ld): dilato inspect: status %d %s\n", idx, cls_name[mc->c], mc->off,
              WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc), WIFEXITED(rc) ? "" : "(signal)");
    }
  }
  double dt = now() - t0;
  if (dt > ty->tmax) ty->tmax = dt;
}

static void t_matrix(const char *bin, int stride) {
  build_cases(stride);
  if (stride > 1) thin_cases();
  char d[PATH_MAX + 32], a[PATH_MAX + 64];
  snprintf(d, sizeof d, "%s/run", T);
  mkdir(d, 0777);
  snprintf(a, sizeof a, "%s/ckpt-000000000001.h5", d);
  spit(a, img, img_len);
  struct tally ty;
  memset(&ty, 0, sizeof ty);
  double t0 = now();
  for (long k = 0; k < ncases; k++) one_case(&cases[k], k, bin, &ty);
  printf("corruption matrix of a %ld-byte checkpoint (stride %d): %ld cases in %.1f s\n", img_len, stride, ty.n,
         now() - t0);
  printf("  %-16s %7s %8s %10s\n", "class", "cases", "refused", "contained");
  for (int c = 0; c < C_NCLS; c++)
    printf("  %-16s %7ld %8ld %10ld\n", cls_name[c], ty.per[c][0], ty.per[c][1], ty.per[c][2]);
  printf("  refused %ld (with a message naming the file: %ld), accepted %ld (state differs: %ld)\n", ty.refused,
         ty.refused - ty.no_msg, ty.accepted, ty.wrong_state);
  printf("  crashes inside HDF5 contained by the forked verifier: %ld; crashes of dilato: 0 (this process "
         "ran every case)\n", ty.contained);
  printf("  newest-valid search beside an older valid checkpoint: %ld runs, %ld blocked or wrong, %ld where "
         "an accepted file was refused the second time\n", ty.latest_runs, ty.latest_bad, ty.flaky);
  printf("  dilato inspect: %ld runs, %ld with a status other than 0/1 or without the file in the message\n",
         ty.cli_runs, ty.cli_bad);
  printf("  slowest case %.2f s (a hang would be > %g s)\n", ty.tmax, DL_HANG_S);
  DL_CHECK(ty.n > 500);
  DL_CHECK(ty.wrong_state == 0);
  DL_CHECK(ty.no_msg == 0);
  DL_CHECK(ty.latest_bad == 0);
  DL_CHECK(ty.cli_bad == 0);
  DL_CHECK(ty.tmax < DL_HANG_S);
  DL_CHECK_MSG(ty.per[C_RANK][2] > 0, "no rank-byte case crashed HDF5: the containment is not exercised");
  DL_CHECK(ty.per[C_RANK][1] == ty.per[C_RANK][0]);
  unlink(a);
  rmdir(d);
}

/* ---------------------------------------------------------------- forgeries ----- */
/* Rewrite dataset `name` (int64 or float64 or uint8, by its type) with `count` values
 * from buf and a matching crc32: Fletcher32 and CRC32 both consistent. */
static void forge(const char *p, const char *name, const void *buf, hsize_t count, int es, hsize_t dim1) {
  hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t t = H5Dget_type(d);
  hid_t mt = H5Tget_native_type(t, H5T_DIR_ASCEND);
  hsize_t dims[2] = {dim1 > 1 ? count / dim1 : count, dim1};
  H5Dset_extent(d, dims);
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

static void set_i64(const char *p, const char *name, int64_t v) { forge(p, name, &v, 1, 8, 1); }

static void set_root_attr_i64(const char *p, const char *name, int64_t v) {
  hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  H5Fclose(f);
}

static void expect_refused(const char *what, const char *p, const char *needle, long *peak_case) {
  struct dl_ckpt_info info;
  struct dl_error err = {0};
  struct rusage r0;
  getrusage(RUSAGE_CHILDREN, &r0);
  enum dl_status st = dl_checkpoint_verify(p, NULL, &info, &err);
  dl_ckpt_info_free(&info);
  DL_CHECK_MSG(st != DL_OK, "forged %s was accepted", what);
  DL_CHECK_MSG(strstr(err.msg, needle) != NULL, "forged %s: message '%s' lacks '%s'", what, err.msg, needle);
  DL_CHECK_MSG(strstr(err.msg, p) != NULL, "forged %s: message '%s' does not name the file", what, err.msg);
  struct dl_sim *s = NULL;
  DL_CHECK_MSG(dl_checkpoint_load(p, NULL, &s, NULL, &err) != DL_OK, "forged %s was loaded", what);
  dl_sim_free(s);
  struct rusage r1;
  getrusage(RUSAGE_CHILDREN, &r1);
  if (r1.ru_maxrss > *peak_case) *peak_case = r1.ru_maxrss;
  printf("  forged %-44s refused: %s\n", what, err.msg + strlen(p) + 2);
}

static void t_forged(void) {
  char p[PATH_MAX + 32];
  snprintf(p, sizeof p, "%s/forged.h5", T);
  long peak = 0;
  hsize_t c;
#define FRESH() spit(p, img, img_len)
  printf("checksum-consistent forgeries:\n");
  FRESH(); set_i64(p, "n", (int64_t)1 << 20); expect_refused("n = 2^20", p, "n = 1048576", &peak);
  FRESH(); set_i64(p, "n", -1); expect_refused("n = -1", p, "n = -1", &peak);
  FRESH(); set_i64(p, "npair", -1); expect_refused("npair = -1", p, "npair = -1", &peak);
  FRESH(); set_i64(p, "npair", (int64_t)1 << 40); expect_refused("npair = 2^40", p, "npair", &peak);
  FRESH(); set_i64(p, "stage", 7); expect_refused("stage = 7", p, "stage = 7", &peak);
  FRESH(); set_i64(p, "stage", INT64_MIN); expect_refused("stage = INT64_MIN", p, "stage", &peak);
  FRESH(); set_i64(p, "inserted", 0); expect_refused("inserted = 0", p, "inserted = 0", &peak);
  FRESH(); set_i64(p, "acc_samples", -5); expect_refused("acc_samples = -5", p, "acc_samples = -5", &peak);
  FRESH(); set_i64(p, "acc_nslices", (int64_t)1 << 40); expect_refused("acc_nslices = 2^40", p, "acc_nslices", &peak);
  FRESH(); set_i64(p, "acc_nslices", 1 << 20); expect_refused("acc_nslices = 2^20 (data for 16)", p, "acc_nslices", &peak);
  FRESH(); set_i64(p, "cycle_step0", step0 + 1000); expect_refused("cycle_step0 = step + 1000", p, "cycle_step0", &peak);
  FRESH(); set_i64(p, "stage_step", -3); expect_refused("stage_step = -3", p, "stage_step", &peak);
  FRESH(); set_i64(p, "last_build", step0 + 1); expect_refused("last_build = step + 1", p, "last_build", &peak);
  FRESH(); set_i64(p, "step", -1); expect_refused("step = -1", p, "step", &peak);
  FRESH(); set_i64(p, "ncontact", 1 << 30); expect_refused("ncontact > npair", p, "ncontact", &peak);
  {
    double v = -1.0;
    FRESH(); forge(p, "s_build", &v, 1, 8, 1); expect_refused("s_build = -1", p, "s_build", &peak);
  }
  /* sizes: a dataset that declares far more elements than the counters */
  {
    double *x = read_all(p, "x", &c, 8);
    FRESH();
    {
      hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
      hid_t d = H5Dopen2(f, "x", H5P_DEFAULT);
      hsize_t big = (hsize_t)1 << 28;
      H5Dset_extent(d, &big);
      H5Dclose(d);
      H5Fclose(f);
    }
    expect_refused("x declared at 2^28 elements", p, "dataset 'x' has 268435456 elements", &peak);
    free(x);
  }
  /* permutation */
  {
    int64_t *mo = read_all(p, "memory_order", &c, 8);
    mo[1] = mo[0];
    FRESH(); forge(p, "memory_order", mo, c, 8, 1);
    expect_refused("memory_order with a repeated id", p, "memory_order", &peak);
    free(mo);
  }
  /* pair ends */
  {
    int64_t *pi = read_all(p, "pair_i", &c, 8);
    int64_t keep = pi[0];
    pi[0] = 100000;
    FRESH(); forge(p, "pair_i", pi, c, 8, 1);
    expect_refused("pair_i naming grain 100000", p, "pair_i", &peak);
    pi[0] = keep;
    int64_t *pj = read_all(p, "pair_j", &c, 8);
    FRESH(); forge(p, "pair_i", pj, c, 8, 1); forge(p, "pair_j", pi, c, 8, 1);
    expect_refused("pair ends swapped", p, "out of list order", &peak);
    free(pi);
    free(pj);
  }
  /* the RNG */
  {
    unsigned char *r = read_all(p, "rng_state", &c, 1);
    int *mti = (int *)(r + 624 * sizeof(unsigned long));
    int keep = *mti;
    *mti = INT_MIN;
    FRESH(); forge(p, "rng_state", r, c, 1, 1); expect_refused("mt19937 index INT_MIN", p, "index", &peak);
    *mti = -100000;
    FRESH(); forge(p, "rng_state", r, c, 1, 1); expect_refused("mt19937 index -100000", p, "index", &peak);
    *mti = 625;
    FRESH(); forge(p, "rng_state", r, c, 1, 1); expect_refused("mt19937 index 625", p, "index", &peak);
    *mti = keep;
    ((unsigned long *)r)[5] |= 1UL << 40;
    FRESH(); forge(p, "rng_state", r, c, 1, 1); expect_refused("mt19937 word above 2^32", p, "32-bit", &peak);
    ((unsigned long *)r)[5] &= 0xffffffffUL;
    FRESH(); forge(p, "rng_state", r, c - 8, 1, 1); expect_refused("rng_state 8 bytes short", p, "rng_state", &peak);
    free(r);
    FRESH();
    {
      hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
      hid_t d = H5Dopen2(f, "rng_state", H5P_DEFAULT);
      H5Adelete(d, "gsl_rng_name");
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 6);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(d, "gsl_rng_name", t, sp, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, t, "ranlux");
      H5Aclose(a);
      H5Sclose(sp);
      H5Tclose(t);
      H5Dclose(d);
      H5Fclose(f);
    }
    expect_refused("gsl_rng_name = ranlux", p, "generator 'ranlux'", &peak);
  }
  /* root attributes (schema 2: covered by header_crc32) */
  FRESH(); set_root_attr_i64(p, "series_frames", frames0 - 1); expect_refused("series_frames lowered", p, "header_crc32", &peak);
  FRESH(); set_root_attr_i64(p, "series_frames", 0); expect_refused("series_frames = 0", p, "header_crc32", &peak);
  FRESH(); set_root_attr_i64(p, "effects", 1); expect_refused("effects = 1", p, "header_crc32", &peak);
  FRESH(); set_root_attr_i64(p, "cycle", cycle0 + 1); expect_refused("cycle + 1", p, "header_crc32", &peak);
  {
    FRESH();
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t a = H5Aopen(f, "phase", H5P_DEFAULT);
    double v = phase0 + 1e300;
    H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
    H5Fclose(f);
    expect_refused("phase = 1e300", p, "header_crc32", &peak);
  }
  /* the stored scene must parse */
  {
    const char *bad = "grains = { count = -4; };\n";
    FRESH(); forge(p, "scene_text", bad, strlen(bad), 1, 1); expect_refused("scene_text that does not parse", p, "stored scene", &peak);
  }
  /* the same scene with 10^7 grains (the most a scene may have): the state's 240 grains
   * are then a deposition that has not finished, which a cycling stage cannot be */
  {
    hsize_t tl;
    FRESH();
    char *text = read_all(p, "scene_text", &tl, 1);
    text[tl] = '\0';
    char *q = strstr(text, "count = 240");
    if (q) {
      char big[4096];
      snprintf(big, sizeof big, "%.*scount = 10000000%s", (int)(q - text), text, q + strlen("count = 240"));
      FRESH(); forge(p, "scene_text", big, strlen(big), 1, 1);
      expect_refused("scene_text with 10^7 grains", p, "were inserted", &peak);
    }
    DL_CHECK(q != NULL);
    free(text);
  }
  /* schema 1 has no CRC on the root attributes: cycle and phase are checked against the
   * state (series_frames cannot be: the resume checks it against the series' steps) */
  {
    char fx[PATH_MAX];
    const char *src = getenv("DILATO_SOURCE_DIR");
    snprintf(fx, sizeof fx, "%s/restart/fixtures/v1-cycle.h5", src ? src : "..");
    long l1;
    unsigned char *v1 = slurp(fx, &l1);
    spit(p, v1, l1);
    set_root_attr_i64(p, "cycle", 12345678);
    expect_refused("v1 file, cycle = 12345678", p, "do not match the state", &peak);
    spit(p, v1, l1);
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    hid_t a = H5Aopen(f, "phase", H5P_DEFAULT);
    double v = 1e300;
    H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
    H5Fclose(f);
    expect_refused("v1 file, phase = 1e300", p, "do not match the state", &peak);
    free(v1);
  }
  printf("  peak resident memory of any verifier child so far: %.1f MiB\n", peak / 1024.0);
#undef FRESH
}

/* ---------------------------------------------------------------- the CLI ------- */
/* Runs a shell command, stderr to T/cli.err; returns the exit status (128 + N for a
 * signal) and fills `msg` with stderr. */
static int sh(const char *cmd, char *msg, size_t msz) {
  char full[4 * PATH_MAX];
  snprintf(full, sizeof full, "%s 2>'%s/cli.err' >/dev/null", cmd, T);
  int rc = system(full);
  char ep[PATH_MAX + 16];
  snprintf(ep, sizeof ep, "%s/cli.err", T);
  long el = 0;
  unsigned char *e = slurp(ep, &el);
  snprintf(msg, msz, "%.*s", e ? (int)el : 0, e ? (const char *)e : "");
  free(e);
  if (rc == -1) return -1;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

/* The case through the binary: a run folder with a valid older checkpoint and a
 * newest one whose layout rank byte is 0 (HDF5 1.10: SIGFPE). inspect and resume refuse
 * it with exit 1, and `dilato run` skips it and resumes from the older one. */
static void t_cli(const char *bin) {
  if (!bin) {
    printf("skip: cli (DILATO_BIN not set)\n");
    return;
  }
  struct dl_sim *s = NULL;
  struct dl_error err = {0};
  DL_CHECK(dl_checkpoint_load(ORIG, NULL, &s, NULL, &err) == DL_OK);
  if (!s) return;
  char d[PATH_MAX + 32], rd[PATH_MAX + 48], good[PATH_MAX + 96], bad[PATH_MAX + 96], scene[PATH_MAX + 48];
  snprintf(d, sizeof d, "%s/clirun", T);
  snprintf(rd, sizeof rd, "%s/restart", d);
  mkdir(d, 0777);
  mkdir(rd, 0777);
  dl_checkpoint_name(rd, dl_sim_step(s), good, sizeof good);
  DL_CHECK(dl_checkpoint_write(s, good, 0, &err) == DL_OK); /* no series frames: the run needs none */
  snprintf(scene, sizeof scene, "%s/scene.cfg", T);
  FILE *f = fopen(scene, "w");
  fputs(dl_sim_scene(s)->text, f);
  fclose(f);
  dl_checkpoint_name(rd, dl_sim_step(s) + 100, bad, sizeof bad);
  /* the newest: the good one with the rank byte of x's layout message set to 0 */
  long len;
  unsigned char *b = slurp(good, &len);
  hid_t hf = H5Fopen(good, H5F_ACC_RDONLY, H5P_DEFAULT);
  H5O_info_t oi;
  H5Oget_info_by_name2(hf, "x", &oi, H5O_INFO_BASIC, H5P_DEFAULT);
  H5Fclose(hf);
  long a = (long)oi.addr, p = a + 16, end = a + 16 + (long)(b[a + 8] | b[a + 9] << 8 | b[a + 10] << 16);
  int done = 0;
  while (!done && p + 8 <= end && p + 11 < len) {
    unsigned type = b[p] | b[p + 1] << 8, size = b[p + 2] | b[p + 3] << 8;
    if (type == 8 && b[p + 8] == 3 && b[p + 9] == 2) {
      b[p + 10] = 0;
      done = 1;
    }
    p += 8 + (long)size;
  }
  DL_CHECK_MSG(done, "no chunked layout message found in x's object header");
  spit(bad, b, len);
  free(b);
  char cmd[4 * PATH_MAX], msg[8192];
  snprintf(cmd, sizeof cmd, "'%s' inspect '%s'", bin, bad);
  int rc = sh(cmd, msg, sizeof msg);
  DL_CHECK_MSG(rc == 1, "inspect of the rank-0 file: exit %d", rc);
  DL_CHECK_STR_CONTAINS(msg, "unreadable");
  DL_CHECK_STR_CONTAINS(msg, DL_FPE_SIGNAL);
  printf("  dilato inspect: exit %d: %s", rc, msg);
  snprintf(cmd, sizeof cmd, "'%s' resume '%s' --until-cycle 2 --quiet", bin, bad);
  rc = sh(cmd, msg, sizeof msg);
  DL_CHECK_MSG(rc == 1, "resume of the rank-0 file: exit %d", rc);
  DL_CHECK_STR_CONTAINS(msg, DL_FPE_SIGNAL);
  printf("  dilato resume: exit %d: %s", rc, msg);
  snprintf(cmd, sizeof cmd, "'%s' run '%s' --out '%s' --until-cycle 2 --threads 1", bin, scene, d);
  rc = sh(cmd, msg, sizeof msg);
  DL_CHECK_MSG(rc == 0, "run beside the rank-0 file: exit %d: %s", rc, msg);
  DL_CHECK_STR_CONTAINS(msg, "skipped");
  DL_CHECK_STR_CONTAINS(msg, DL_FPE_SIGNAL);
  DL_CHECK_STR_CONTAINS(msg, "resuming from");
  printf("  dilato run: exit %d: %.400s\n", rc, msg);
  /* the fault hook: a verifier child killed by any signal is a skipped file, not fatal */
  snprintf(cmd, sizeof cmd, "DILATO_FAULT_VERIFY=signal:11 '%s' inspect '%s'", bin, good);
  rc = sh(cmd, msg, sizeof msg);
  DL_CHECK_MSG(rc == 1, "inspect with a crashing verifier: exit %d", rc);
  DL_CHECK_STR_CONTAINS(msg, "(signal 11");
  dl_sim_free(s);
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", d);
  DL_CHECK(system(cmd) == 0);
}

int main(int argc, char **argv) {
  const char *what = argc > 1 ? argv[1] : "all";
  int stride = 23;
  for (int a = 1; a + 1 < argc; a++)
    if (!strcmp(argv[a], "--stride")) stride = atoi(argv[a + 1]);
  if (stride < 1) stride = 1;
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  const char *src = getenv("DILATO_SOURCE_DIR");
  const char *bin = getenv("DILATO_BIN");
  snprintf(T, sizeof T, "corrupt-%s-%d", what, (int)getpid());
  mkdir(T, 0777);
  char fx[PATH_MAX];
  snprintf(fx, sizeof fx, "%s/restart/fixtures/v1-cycle.h5", src ? src : "..");
  struct dl_error err = {0};
  struct dl_sim *s = NULL;
  if (dl_checkpoint_load(fx, NULL, &s, &frames0, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  snprintf(ORIG, sizeof ORIG, "%s/orig.h5", T);
  frames0 = 2;
  if (dl_checkpoint_write(s, ORIG, frames0, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 1;
  }
  h_load = dl_sim_state_hash(s);
  step0 = dl_sim_step(s);
  cycle0 = dl_sim_cycle(s);
  phase0 = dl_sim_phase(s);
  DL_CHECK(dl_sim_advance(s, AFTER_STEPS, &err) == DL_OK);
  h_after = dl_sim_state_hash(s);
  dl_sim_free(s);
  img = slurp(ORIG, &img_len);
  DL_CHECK(img != NULL);
  if (!img) DL_TEST_MAIN_END();
  if (!strcmp(what, "matrix") || !strcmp(what, "all")) t_matrix(bin, stride);
  if (!strcmp(what, "forged") || !strcmp(what, "all")) t_forged();
  if (!strcmp(what, "forged") || !strcmp(what, "cli") || !strcmp(what, "all")) t_cli(bin);
  struct rusage rc, rs;
  getrusage(RUSAGE_CHILDREN, &rc);
  getrusage(RUSAGE_SELF, &rs);
  printf("peak resident memory: verifier children and dilato processes %.1f MiB, this process %.1f MiB "
         "(bar: 64 MiB)\n", rc.ru_maxrss / 1024.0, rs.ru_maxrss / 1024.0);
  if (DL_UNDER_ASAN) {
    printf("(AddressSanitizer build: the memory bar is not asserted)\n");
  } else {
    DL_CHECK(rc.ru_maxrss < 64 * 1024);
    DL_CHECK(rs.ru_maxrss < 64 * 1024);
  }
  unlink(ORIG);
  char cp[PATH_MAX + 32];
  snprintf(cp, sizeof cp, "%s/case.h5", T);
  unlink(cp);
  snprintf(cp, sizeof cp, "%s/forged.h5", T);
  unlink(cp);
  snprintf(cp, sizeof cp, "%s/cli.err", T);
  unlink(cp);
  rmdir(T);
  DL_TEST_MAIN_END();
}
