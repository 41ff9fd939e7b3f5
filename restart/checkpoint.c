/* checkpoint.c — restart files: the writer, reader, verifier, diff, and the
 * checkpoint-folder helpers (latest, prune, names).
 *
 * The state field table of the core (dl__ckfields[], src/state_fields.h) lists every
 * dataset of a checkpoint with its element type, count expression, units, doc and the
 * struct dl_sim member it comes from; write, load, inspect (verify) and diff all walk
 * that table and nothing else, so a field added to the table is saved, restored,
 * verified and compared at once (STYLE.md convention 8). This file maps the table's
 * element types to HDF5's and decides which rows a file of each schema version holds.
 * Per-grain arrays are stored in grain-id order (docs/model.md §7 rule 4), and the memory
 * order (`id` in memory order) is stored too, so a load puts every grain back into the
 * very slot it had and the force sums run in the same order. Pair ends are stored as
 * grain ids in list order. Layout and rules: restart/SCHEMA.md.
 *
 * Writing is atomic: PATH.tmp is written, the `complete` marker set last, flushed,
 * closed, fsync'ed and renamed onto PATH, then the folder is fsync'ed. The environment
 * variable DILATO_FAULT_CKPT=abort-after-dataset:K kills the writer (SIGKILL) after K
 * datasets of the temp file, for tests that prove an old checkpoint survives. */
#include "dilato/checkpoint.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dl_space.h"
#include "h5.h"
#include "isolate.h"
#include "sim.h"
#include "state_fields.h"
#include "validate.h"

#define DL__CK_FORMAT "dilato-checkpoint"
#define DL__CK_TEXT_MAX ((size_t)16 << 20) /* largest scene text read (bytes)         */
#define DL__CK_MAX_SLICES 1000000L         /* stress slices: a column 1e6 d tall      */
#define DL__CK_PAIRS_PER_GRAIN 64L         /* Verlet pairs per grain, far above any packing */

/* ---------------------------------------------------------------- the table ----- */
/* The table is the core's (src/state_fields.h, state_fields.c); this layer maps its
 * element types to HDF5's and adds what a file is: a schema version holding each field. */
static enum dl__h5_elem dl__ck_h5(enum dl__ck_elem e) {
  switch (e) {
  case CKE_I64: return DL__H5_I64;
  case CKE_F64: return DL__H5_F64;
  case CKE_U8: return DL__H5_U8;
  }
  return DL__H5_U8;
}

/* Sizes the count expressions depend on (-1: any size accepted). */
struct dl__ckdims {
  long n, npair, nslices;
  unsigned effects;
  long rng_size, text_len;
};

static int dl__ck_present(const struct dl__ckfield *f, unsigned effects, int version) {
  return f->since <= version && dl__ckfield_on(f, effects);
}

static long dl__ck_count(const struct dl__ckfield *f, const struct dl__ckdims *d) {
  switch (f->kind) {
  case CK_SCALAR: return 1;
  case CK_ORDER: return d->n;
  case CK_GRAIN: return d->n * f->ncomp;
  case CK_PAIRID:
  case CK_PAIR: return d->npair;
  case CK_SLICE: return d->nslices;
  case CK_RNG: return d->rng_size;
  case CK_TEXT: return d->text_len;
  }
  return -1;
}

/* ---------------------------------------------------------------- pack/unpack --- */
/* File-order buffer of field f (malloc'd, >= 1 byte); count elements. */
static enum dl_status dl__ck_pack(const struct dl_sim *s, const struct dl__ckfield *f, void **out,
                                  long *count, struct dl_error *err) {
  struct dl__ckdims d = {s->state.n, s->state.npair, s->state.acc_nslices, s->scene.effects,
                         (long)gsl_rng_size((const gsl_rng *)s->state.rng),
                         s->scene.text ? (long)strlen(s->scene.text) : 0};
  long c = dl__ck_count(f, &d);
  size_t es = dl__h5_elem_size(dl__ck_h5(f->elem));
  void *b = malloc((size_t)(c > 0 ? c : 1) * es);
  if (!b) return dl_error_set(err, DL_ERR_NOMEM, "checkpoint: out of memory for '%s'", f->name);
  void *m = dl__ckfield_member(s, f);
  switch (f->kind) {
  case CK_SCALAR:
    if (f->elem == CKE_F64) {
      *(double *)b = *(const double *)m;
    } else {
      int64_t v = f->ctype == C_INT ? *(const int *)m : f->ctype == C_LONG ? *(const long *)m : *(const int64_t *)m;
      *(int64_t *)b = v;
    }
    break;
  case CK_ORDER:
    if (c > 0) memcpy(b, s->state.id, (size_t)c * sizeof(int64_t));
    break;
  case CK_GRAIN: {
    const double *a = *(double *const *)m;
    double *o = b;
    const int nc = f->ncomp;
    for (long k = 0; k < s->state.n; k++)
      for (int q = 0; q < nc; q++) o[s->state.id[k] * nc + q] = a[k * nc + q];
    break;
  }
  case CK_PAIRID: {
    const int32_t *a = *(int32_t *const *)m;
    int64_t *o = b;
    for (long p = 0; p < s->state.npair; p++) o[p] = s->state.id[a[p]];
    break;
  }
  case CK_PAIR:
  case CK_SLICE:
    if (c > 0) memcpy(b, *(double *const *)m, (size_t)c * sizeof(double));
    break;
  case CK_RNG:
    memcpy(b, gsl_rng_state((const gsl_rng *)s->state.rng), (size_t)c);
    break;
  case CK_TEXT:
    if (c > 0) memcpy(b, s->scene.text, (size_t)c);
    break;
  }
  *out = b;
  *count = c;
  return DL_OK;
}

/* Load-time context: id -> slot map of the file's memory order. */
struct dl__ckload {
  const char *path;
  int64_t *slot; /* [n] */
};

/* The generator state is copied into GSL as is, so it must be one GSL can reach: for
 * mt19937 (struct dl__mt_state, state_fields.h) the index in [0, 624] (an index outside
 * reads out of bounds on the next draw) and every word a 32-bit value (a larger one
 * would make gsl_rng_uniform return values >= 1). */

static enum dl_status dl__ck_rng_check(const gsl_rng *r, const void *b, const char *path, struct dl_error *err) {
  if (strcmp(gsl_rng_name(r), "mt19937") || gsl_rng_size(r) != sizeof(struct dl__mt_state))
    return dl_error_set(err, DL_ERR_MISMATCH, "%s: dataset 'rng_state': this dilato cannot check a '%s' state",
                        path, gsl_rng_name(r));
  struct dl__mt_state m;
  memcpy(&m, b, sizeof m);
  if (m.mti < 0 || m.mti > 624)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'rng_state': mt19937 index %d is outside [0, 624]",
                        path, m.mti);
  for (int k = 0; k < 624; k++)
    if (m.mt[k] > 0xffffffffUL)
      return dl_error_set(err, DL_ERR_CORRUPT,
                          "%s: dataset 'rng_state': mt19937 word %d = %#lx is not a 32-bit value", path, k, m.mt[k]);
  return DL_OK;
}

/* Put a verified file-order buffer of field f into s (s->state.n, s->state.npair already set). */
static enum dl_status dl__ck_unpack(struct dl_sim *s, struct dl__ckload *L, const struct dl__ckfield *f,
                                    const void *b, struct dl_error *err) {
  void *m = dl__ckfield_member(s, f);
  switch (f->kind) {
  case CK_SCALAR:
    if (f->elem == CKE_F64) {
      *(double *)m = *(const double *)b;
    } else {
      int64_t v = *(const int64_t *)b;
      if (f->ctype == C_INT) {
        if (v < -1000000 || v > 1000000)
          return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' = %lld is out of range", L->path,
                              f->name, (long long)v);
        *(int *)m = (int)v;
      } else if (f->ctype == C_LONG) {
        *(long *)m = (long)v;
      } else {
        *(int64_t *)m = v;
      }
    }
    break;
  case CK_ORDER: {
    const int64_t *a = b;
    for (long k = 0; k < s->state.n; k++) L->slot[k] = -1;
    for (long k = 0; k < s->state.n; k++) {
      if (a[k] < 0 || a[k] >= s->state.n || L->slot[a[k]] != -1)
        return dl_error_set(err, DL_ERR_CORRUPT,
                            "%s: dataset 'memory_order': slot %ld holds grain id %lld, which is out of "
                            "range [0, %ld) or repeated", L->path, k, (long long)a[k], s->state.n);
      L->slot[a[k]] = k;
      s->state.id[k] = a[k];
    }
    break;
  }
  case CK_GRAIN: {
    double *a = *(double **)m;
    const double *in = b;
    const int nc = f->ncomp;
    for (long k = 0; k < s->state.n; k++)
      for (int q = 0; q < nc; q++) a[k * nc + q] = in[s->state.id[k] * nc + q];
    break;
  }
  case CK_PAIRID: {
    int32_t *a = *(int32_t **)m;
    const int64_t *in = b;
    for (long p = 0; p < s->state.npair; p++) {
      if (in[p] < 0 || in[p] >= s->state.n)
        return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s': pair %ld names grain %lld, not present",
                            L->path, f->name, p, (long long)in[p]);
      a[p] = (int32_t)L->slot[in[p]];
    }
    break;
  }
  case CK_PAIR:
    if (s->state.npair > 0) memcpy(*(double **)m, b, (size_t)s->state.npair * sizeof(double));
    break;
  case CK_SLICE:
    if (s->state.acc_nslices > 0) memcpy(*(double **)m, b, (size_t)s->state.acc_nslices * sizeof(double));
    break;
  case CK_RNG: {
    enum dl_status st = dl__ck_rng_check((const gsl_rng *)s->state.rng, b, L->path, err);
    if (st) return st;
    memcpy(gsl_rng_state((gsl_rng *)s->state.rng), b, gsl_rng_size((gsl_rng *)s->state.rng));
    break;
  }
  case CK_TEXT: /* read before the sim exists (the scene comes from it) */
    break;
  }
  return DL_OK;
}

/* ---------------------------------------------------------------- header -------- */
struct dl__ckheader {
  int64_t version, series_frames, effects, cycle;
  double phase;
  char code_version[32], git_hash[64], scene_path[1024];
};

/* CRC32 of the root attributes as the reader sees them (schema 2): a fixed text of every
 * attribute the future depends on or `inspect` shows; the double as its bits. */
static uint32_t dl__ck_header_crc(const struct dl__ckheader *h) {
  char buf[1536];
  uint64_t pb;
  memcpy(&pb, &h->phase, sizeof pb);
  int len = snprintf(buf, sizeof buf,
                     "schema_version=%lld\ncode_version=%s\ngit_hash=%s\nseries_frames=%lld\n"
                     "effects=%lld\ncycle=%lld\nphase=%016llx\nscene_path=%s\n",
                     (long long)h->version, h->code_version, h->git_hash, (long long)h->series_frames,
                     (long long)h->effects, (long long)h->cycle, (unsigned long long)pb, h->scene_path);
  if (len < 0) len = 0;
  if ((size_t)len >= sizeof buf) len = (int)sizeof buf - 1;
  return dl__h5_crc32(buf, (size_t)len);
}

static enum dl_status dl__ck_header(hid_t f, const char *path, struct dl__ckheader *h,
                                    struct dl_error *err) {
  char fmt[64];
  struct dl_error e2;
  memset(h, 0, sizeof *h);
  if (dl__h5_attr_read_str(f, path, "/", "format", fmt, sizeof fmt, &e2) != DL_OK || strcmp(fmt, DL__CK_FORMAT))
    return dl_error_set(err, DL_ERR_SCHEMA,
                        "%s: not a dilato checkpoint (an HDF5 file without the root attribute "
                        "format = \"" DL__CK_FORMAT "\")", path);
  enum dl_status st;
  if ((st = dl__h5_attr_read_i64(f, path, "/", "schema_version", &h->version, err)))
    return dl_error_set(err, DL_ERR_SCHEMA, "%s: root attribute 'schema_version' is missing or unreadable", path);
  if (h->version > DL_CHECKPOINT_SCHEMA_VERSION)
    return dl_error_set(err, DL_ERR_SCHEMA,
                        "%s: schema_version = %lld is newer than this dilato %s reads (1..%d): "
                        "resume it with a newer dilato", path, (long long)h->version, dl_version(),
                        DL_CHECKPOINT_SCHEMA_VERSION);
  if (h->version < 1)
    return dl_error_set(err, DL_ERR_SCHEMA, "%s: schema_version = %lld is not a valid version", path,
                        (long long)h->version);
  int64_t complete = 0;
  if (dl__h5_attr_read_i64(f, path, "/", "complete", &complete, &e2) != DL_OK || complete != 1)
    return dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: incomplete checkpoint: the completion marker (root attribute "
                        "'complete' = 1) is missing; the writer was interrupted", path);
  const char *need[] = {"code_version", "git_hash", "scene_path"};
  char *dst[] = {h->code_version, h->git_hash, h->scene_path};
  size_t sz[] = {sizeof h->code_version, sizeof h->git_hash, sizeof h->scene_path};
  for (int k = 0; k < 3; k++)
    if ((st = dl__h5_attr_read_str(f, path, "/", need[k], dst[k], sz[k], err))) {
      err->status = DL_ERR_CORRUPT;
      return DL_ERR_CORRUPT;
    }
  if ((st = dl__h5_attr_read_i64(f, path, "/", "series_frames", &h->series_frames, err)) ||
      (st = dl__h5_attr_read_i64(f, path, "/", "effects", &h->effects, err)) ||
      (st = dl__h5_attr_read_i64(f, path, "/", "cycle", &h->cycle, err)) ||
      (st = dl__h5_attr_read_f64(f, path, "/", "phase", &h->phase, err))) {
    err->status = DL_ERR_CORRUPT;
    return DL_ERR_CORRUPT;
  }
  if (h->version >= 2) {
    int64_t crc = 0;
    if (dl__h5_attr_read_i64(f, path, "/", "header_crc32", &crc, &e2) != DL_OK)
      return dl_error_set(err, DL_ERR_CORRUPT, "%s: root attribute 'header_crc32' is missing or unreadable",
                          path);
    uint32_t want = dl__ck_header_crc(h);
    if ((int64_t)want != crc)
      return dl_error_set(err, DL_ERR_CORRUPT,
                          "%s: root attributes: CRC32 mismatch (header_crc32 = 0x%08llx, the attributes "
                          "give 0x%08lx): an attribute is corrupted", path, (unsigned long long)crc,
                          (unsigned long)want);
  }
  if (h->series_frames < 0)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: root attribute 'series_frames' = %lld is negative", path,
                        (long long)h->series_frames);
  /* an effect bit the file's schema does not have: no dilato wrote it (restart/SCHEMA.md) */
  static const struct {
    unsigned bit;
    int since;
  } newer[] = {{DL_EFFECT_SLIP_NEVER, 3}, {DL_EFFECT_KT_REFF, 5}};
  for (size_t k = 0; k < sizeof newer / sizeof newer[0]; k++)
    if ((h->effects & (int64_t)newer[k].bit) && h->version < newer[k].since)
      return dl_error_set(err, DL_ERR_CORRUPT,
                          "%s: root attribute 'effects' = %lld holds %s (bit 0x%x), which files of "
                          "schema %lld cannot hold (it exists since schema %d)", path,
                          (long long)h->effects, dl_effect_name(newer[k].bit), newer[k].bit,
                          (long long)h->version, newer[k].since);
  return DL_OK;
}

/* ---------------------------------------------------------------- write --------- */
static long dl__ck_fault_after(void) {
  const char *e = getenv("DILATO_FAULT_CKPT");
  const char *pre = "abort-after-dataset:";
  if (!e || strncmp(e, pre, strlen(pre))) return -1;
  return strtol(e + strlen(pre), NULL, 10);
}

static enum dl_status dl__fsync_path(const char *p, int dir, struct dl_error *err) {
  int fd = open(p, dir ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) return dl_error_set(err, DL_ERR_IO, "%s: cannot open for fsync: %s", p, strerror(errno));
  int rc = fsync(fd);
  int e = errno;
  close(fd);
  if (rc != 0 && !(dir && (e == EINVAL || e == EBADF)))
    return dl_error_set(err, DL_ERR_IO, "%s: fsync failed: %s", p, strerror(e));
  return DL_OK;
}

static void dl__dirname(const char *path, char *dir, size_t size) {
  snprintf(dir, size, "%s", path);
  char *sl = strrchr(dir, '/');
  if (!sl)
    snprintf(dir, size, ".");
  else if (sl == dir)
    dir[1] = '\0';
  else
    *sl = '\0';
}

/* Bytes a checkpoint of s can take on disk, generously: the raw data (deflate may not
 * shrink it) plus the metadata of every dataset (object header, attributes, chunk index). */
long long dl_checkpoint_size_bound(const struct dl_sim *s) {
  struct dl__ckdims d = {s->state.n, s->state.npair, s->state.acc_nslices, s->scene.effects,
                         (long)gsl_rng_size((const gsl_rng *)s->state.rng),
                         s->scene.text ? (long)strlen(s->scene.text) : 0};
  long long raw = 0;
  for (size_t q = 0; q < dl__nckfields; q++)
    raw += (long long)dl__ck_count(&dl__ckfields[q], &d) *
           (long long)dl__h5_elem_size(dl__ck_h5(dl__ckfields[q].elem));
  return raw + raw / 10 + 3072LL * (long long)dl__nckfields + 8192; /* 2.6 kB a dataset measured */
}

static enum dl_status dl__ck_write_file(const struct dl_sim *s, const char *tmp, long series_frames,
                                        struct dl_error *err) {
  enum dl_status st = DL_OK;
  void *buf = NULL;
  /* a full disk is refused before HDF5 meets it (dl_space.h): the free space first, then
   * the bytes reserved in the new file itself */
  const long long need = dl_checkpoint_size_bound(s);
  if ((st = dl__space_check(tmp, need, err))) return st;
  hid_t f = dl__h5_create(tmp, err);
  if (f < 0) return DL_ERR_IO;
  if ((st = dl__space_reserve(tmp, need, err))) {
    dl__h5_file_close(&f);
    return st;
  }
  const long fault = dl__ck_fault_after();
  long written = 0;
  const struct dl_scene *sc = &s->scene;
  if ((st = dl__h5_attr_write_str(f, tmp, "/", "format", DL__CK_FORMAT, err)) ||
      (st = dl__h5_attr_write_i64(f, tmp, "/", "schema_version", DL_CHECKPOINT_SCHEMA_VERSION, err)) ||
      (st = dl__h5_attr_write_str(f, tmp, "/", "code_version", dl_version(), err)) ||
      (st = dl__h5_attr_write_str(f, tmp, "/", "git_hash", dl_git_hash(), err)) ||
      (st = dl__h5_attr_write_i64(f, tmp, "/", "series_frames", series_frames, err)) ||
      (st = dl__h5_attr_write_i64(f, tmp, "/", "effects", (int64_t)sc->effects, err)) ||
      (st = dl__h5_attr_write_i64(f, tmp, "/", "cycle", dl_sim_cycle(s), err)) ||
      (st = dl__h5_attr_write_f64(f, tmp, "/", "phase", dl_sim_phase(s), err)) ||
      (st = dl__h5_attr_write_str(f, tmp, "/", "scene_path", sc->path ? sc->path : "", err)))
    goto fail;
  {
    struct dl__ckheader h;
    memset(&h, 0, sizeof h);
    h.version = DL_CHECKPOINT_SCHEMA_VERSION;
    h.series_frames = series_frames;
    h.effects = (int64_t)sc->effects;
    h.cycle = dl_sim_cycle(s);
    h.phase = dl_sim_phase(s);
    snprintf(h.code_version, sizeof h.code_version, "%s", dl_version());
    snprintf(h.git_hash, sizeof h.git_hash, "%s", dl_git_hash());
    snprintf(h.scene_path, sizeof h.scene_path, "%s", sc->path ? sc->path : "");
    if ((st = dl__h5_attr_write_i64(f, tmp, "/", "header_crc32", (int64_t)dl__ck_header_crc(&h), err)))
      goto fail;
  }
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (!dl__ck_present(fd, sc->effects, DL_CHECKPOINT_SCHEMA_VERSION)) continue;
    long c = 0;
    if ((st = dl__ck_pack(s, fd, &buf, &c, err))) goto fail;
    hsize_t dims[2] = {(hsize_t)c, 1};
    int rank = 1;
    if (fd->kind == CK_GRAIN && fd->ncomp > 1) {
      rank = 2;
      dims[0] = (hsize_t)(c / fd->ncomp);
      dims[1] = (hsize_t)fd->ncomp;
    }
    if ((st = dl__h5_write_array(f, tmp, fd->name, dl__ck_h5(fd->elem), rank, dims, buf, fd->units, fd->doc, err)))
      goto fail;
    if (fd->kind == CK_RNG &&
        (st = dl__h5_attr_write_str(f, tmp, fd->name, "gsl_rng_name", gsl_rng_name((const gsl_rng *)s->state.rng), err)))
      goto fail;
    free(buf);
    buf = NULL;
    if (++written == fault) {
      raise(SIGKILL); /* fault injection: a kill in the middle of writing */
      _exit(137);
    }
  }
  /* the completion marker, after everything else */
  if ((st = dl__h5_attr_write_i64(f, tmp, "/", "complete", 1, err))) goto fail;
  if ((st = dl__h5_flush(f, tmp, err))) goto fail;
  st = dl__h5_close(f, tmp, err);
  f = H5I_INVALID_HID;
  if (st) goto fail;
  dl__space_release(tmp);
  return dl__fsync_path(tmp, 0, err);
fail:
  free(buf);
  dl__h5_file_close(&f);
  return st;
}

enum dl_status dl_checkpoint_write(const struct dl_sim *s, const char *path, long series_frames,
                                   struct dl_error *err) {
  if (!s || !path) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_write: NULL argument");
  size_t lp = strlen(path);
  char *tmp = malloc(lp + 5), dir[4096];
  if (!tmp) return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
  memcpy(tmp, path, lp);
  memcpy(tmp + lp, ".tmp", 5);
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  unlink(tmp);
  enum dl_status st = dl__ck_write_file(s, tmp, series_frames, err);
  if (st == DL_OK && rename(tmp, path) != 0)
    st = dl_error_set(err, DL_ERR_IO, "%s: cannot rename %s onto it: %s", path, tmp, strerror(errno));
  if (st == DL_OK) {
    dl__dirname(path, dir, sizeof dir);
    st = dl__fsync_path(dir, 1, err);
  } else {
    unlink(tmp);
  }
  dl__h5_loud(&q);
  free(tmp);
  return st;
}

/* ---------------------------------------------------------------- load ---------- */
static enum dl_status dl__ck_read_text(hid_t f, const char *path, char **text, struct dl_error *err) {
  const struct dl__ckfield *ft = NULL;
  for (size_t q = 0; q < dl__nckfields; q++)
    if (dl__ckfields[q].kind == CK_TEXT) ft = &dl__ckfields[q];
  int rank;
  hsize_t dims[2];
  void *b;
  size_t c;
  enum dl_status st = dl__h5_read_array(f, path, ft->name, dl__ck_h5(ft->elem), DL__H5_ANY, DL__CK_TEXT_MAX, &rank,
                                        dims, &b, &c, err);
  if (st) return st;
  char *t = realloc(b, c + 1);
  if (!t) {
    free(b);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
  }
  t[c] = '\0';
  if (strlen(t) != c) {
    free(t);
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'scene_text' contains a NUL byte", path);
  }
  *text = t;
  return DL_OK;
}

/* The counters must describe a reachable state: every step counter in [0, step] (a
 * cycle start after `step` makes the cycle count negative and a resume never ends),
 * contacts at most pairs, the pair list and the stress slices bounded by the grains.
 * None of these is ever violated by a state the engine writes. */
static enum dl_status dl__ck_check_counters(const struct dl_sim *s, const char *path, struct dl_error *err) {
  if (s->state.n < 0 || s->state.n > s->derived.n_total || s->state.inserted < s->state.n || s->state.inserted > s->derived.n_total)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: n = %ld, inserted = %ld do not fit the scene's %ld grains",
                        path, s->state.n, s->state.inserted, s->derived.n_total);
  if (s->state.npair < 0 || (double)s->state.npair > 0.5 * (double)s->state.n * (double)s->state.n ||
      s->state.npair > DL__CK_PAIRS_PER_GRAIN * s->state.n + DL__CK_PAIRS_PER_GRAIN)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: npair = %ld is impossible for n = %ld", path, s->state.npair, s->state.n);
  if (s->state.stage < DL_STAGE_DEPOSIT || s->state.stage > DL_STAGE_DONE)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: stage = %d is not a protocol stage", path, s->state.stage);
  if (s->state.stage > DL_STAGE_DEPOSIT && s->state.inserted != s->derived.n_total)
    return dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: stage = %d (%s) but only %ld of the scene's %ld grains were inserted", path,
                        s->state.stage, dl_sim_stage_name(s->state.stage), s->state.inserted, s->derived.n_total);
  const struct {
    const char *name;
    int64_t v;
  } st[] = {{"stage_step", s->state.stage_step}, {"cycle_step0", s->state.cycle_step0}, {"batch_step", s->state.batch_step},
            {"last_build", (int64_t)s->state.last_build}};
  if (s->state.step < 0)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'step' = %lld is negative", path, (long long)s->state.step);
  for (size_t k = 0; k < sizeof st / sizeof st[0]; k++)
    if (st[k].v < 0 || st[k].v > s->state.step)
      return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' = %lld is outside [0, step = %lld]", path,
                          st[k].name, (long long)st[k].v, (long long)s->state.step);
  if (s->state.ncontact < 0 || s->state.ncontact > s->state.npair)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'ncontact' = %ld is outside [0, npair = %ld]", path,
                        s->state.ncontact, s->state.npair);
  if (s->state.acc_nslices < 0 || s->state.acc_nslices > DL__CK_MAX_SLICES || s->state.acc_samples < 0 ||
      s->state.acc_samples > s->state.step + 1)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: acc_nslices = %ld, acc_samples = %ld are impossible", path,
                        s->state.acc_nslices, s->state.acc_samples);
  if (!(s->state.s_build > 0.0) || !isfinite(s->state.s_build))
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 's_build' = %g is not a dilation factor", path,
                        s->state.s_build);
  return DL_OK;
}

/* Load file f. info (may be NULL) receives the header and the counters as soon as they
 * are read, so a caller describing a bad file can show how far it got. */
static enum dl_status dl__ck_load_file(hid_t f, const char *path, const struct dl_scene *expect,
                                       struct dl_sim **out, long *series_frames,
                                       struct dl_ckpt_info *info, struct dl_error *err) {
  struct dl__ckheader h;
  struct dl_scene stored;
  int have_stored = 0;
  struct dl_sim *s = NULL, *sc0 = NULL;
  struct dl_scene counted; /* a branch's scene with the file's grain count */
  int have_counted = 0;
  char *text = NULL, *name = NULL;
  void *b = NULL;
  struct dl__ckload L = {path, NULL};
  enum dl_status st = dl__ck_header(f, path, &h, err);
  if (st) goto fail;
  if (info) {
    info->schema_version = (int)h.version;
    snprintf(info->code_version, sizeof info->code_version, "%s", h.code_version);
    snprintf(info->git_hash, sizeof info->git_hash, "%s", h.git_hash);
    info->series_frames = (long)h.series_frames;
    info->cycle = (long)h.cycle;
    info->phase = h.phase;
    info->effects = h.effects;
  }
  if ((st = dl__ck_read_text(f, path, &text, err))) goto fail;
  if (info) info->scene_text = strdup(text);
  /* the stored scene */
  char basedir[1024];
  if (h.scene_path[0])
    dl__dirname(h.scene_path, basedir, sizeof basedir);
  else
    snprintf(basedir, sizeof basedir, ".");
  size_t ln = strlen(path) + 16;
  if (!(name = malloc(ln))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  snprintf(name, ln, "%s:scene_text", path);
  if ((st = dl_scene_parse(text, name, basedir, &stored, err))) {
    dl_error_prefix(err, "%s: the stored scene cannot be used", path);
    st = err->status = DL_ERR_CORRUPT;
    goto fail;
  }
  have_stored = 1;
  if (expect) {
    char diff[1024];
    int nd = dl_scene_physics_diff(&stored, expect, diff, sizeof diff);
    if (nd > 0) {
      st = dl_error_set(err, DL_ERR_MISMATCH,
                        "%s: the scene differs from the one stored in the checkpoint in %d physics "
                        "field%s: %s (resume with the original physics, or start a new run)",
                        path, nd, nd > 1 ? "s" : "", diff);
      goto fail;
    }
  }
  const struct dl_scene *use = expect ? expect : &stored;
  /* a branched run whose scene leaves grains.count to the source: the count is the file's */
  if (use->grains_from && use->n_grains <= 0) {
    int rank;
    hsize_t dims[2];
    size_t c;
    if ((st = dl__h5_read_array(f, path, "n", DL__H5_I64, 1, 1, &rank, dims, &b, &c, err))) goto fail;
    int64_t nfile = c == 1 ? *(const int64_t *)b : -1;
    free(b);
    b = NULL;
    if (nfile < 1 || nfile > 10000000) {
      st = dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'n' = %lld is out of range [1, 1e7]", path,
                        (long long)nfile);
      goto fail;
    }
    if (dl__scene_copy(&counted, use)) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
      goto fail;
    }
    have_counted = 1;
    counted.n_grains = (long)nfile;
    use = &counted;
  }
  if ((int64_t)use->effects != h.effects && (int64_t)stored.effects != h.effects) {
    st = dl_error_set(err, DL_ERR_CORRUPT, "%s: root attribute 'effects' = %lld does not match the stored scene",
                      path, (long long)h.effects);
    goto fail;
  }
  const int version = (int)h.version;
  /* pass 1: scalars, into a bare struct, checked before anything is sized from the scene
   * or from them (a forged scene of 10^7 grains must not cost gigabytes to refuse) */
  if (!(sc0 = calloc(1, sizeof *sc0))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
    goto fail;
  }
  sc0->derived.n_total = use->init.n > 0 ? use->init.n : use->n_grains; /* as dl__sim_alloc */
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (fd->kind != CK_SCALAR || !dl__ck_present(fd, use->effects, version)) continue;
    int rank;
    hsize_t dims[2];
    size_t c;
    if ((st = dl__h5_read_array(f, path, fd->name, dl__ck_h5(fd->elem), 1, 1, &rank, dims, &b, &c, err))) goto fail;
    if ((st = dl__ck_unpack(sc0, &L, fd, b, err))) goto fail;
    free(b);
    b = NULL;
  }
  if (info) {
    info->step = sc0->state.step;
    info->stage = sc0->state.stage;
    info->n = sc0->state.n;
    info->npair = sc0->state.npair;
    info->ncontact = sc0->state.ncontact;
  }
  if ((st = dl__ck_check_counters(sc0, path, err))) goto fail;
  st = dl__sim_alloc(use, &s, err);
  if (have_counted) {
    dl_scene_free(&counted);
    have_counted = 0;
    if (st == DL_OK) use = &s->scene; /* the sim's copy of it */
  }
  if (st) goto fail;
  /* a branch's provenance lines (src/branch.c) stay with the run when it resumes from a
   * scene file that does not hold them */
  if (expect && s->scene.text && strstr(text, DL__BRANCH_MARK) && !strstr(s->scene.text, DL__BRANCH_MARK)) {
    const char *prov = strstr(text, DL__BRANCH_MARK);
    while (prov > text && prov[-1] != '\n') prov--;
    size_t la = strlen(s->scene.text), lp = strlen(prov);
    char *t = malloc(la + lp + 2);
    if (!t) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
      goto fail;
    }
    memcpy(t, s->scene.text, la);
    size_t at = la;
    if (la > 0 && t[la - 1] != '\n') t[at++] = '\n';
    memcpy(t + at, prov, lp + 1);
    free(s->scene.text);
    s->scene.text = t;
  }
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (fd->kind != CK_SCALAR || !dl__ck_present(fd, use->effects, version)) continue;
    size_t sz = fd->ctype == C_INT ? sizeof(int) : fd->ctype == C_LONG ? sizeof(long) : 8;
    memcpy((char *)s + fd->off, (const char *)sc0 + fd->off, sz);
  }
  if ((int64_t)h.series_frames > s->state.step + 1) {
    st = dl_error_set(err, DL_ERR_CORRUPT, "%s: root attribute 'series_frames' = %lld: more frames than steps (%lld)",
                      path, (long long)h.series_frames, (long long)s->state.step);
    goto fail;
  }
  struct dl__ckdims d = {s->state.n, s->state.npair, s->state.acc_nslices, use->effects, (long)gsl_rng_size((gsl_rng *)s->state.rng), -1};
  /* every array's declared size, before anything is allocated from the counters */
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (fd->kind == CK_SCALAR || fd->kind == CK_TEXT || !dl__ck_present(fd, use->effects, version)) continue;
    size_t c;
    long want = dl__ck_count(fd, &d);
    if ((st = dl__h5_declared_count(f, path, fd->name, &c, err))) goto fail;
    if ((long)c != want) {
      st = dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' has %zu elements, expected %s = %ld", path,
                        fd->name, c, fd->count, want);
      goto fail;
    }
  }
  if ((st = dl__sim_reserve(s, s->state.cap, s->state.npair > 0 ? s->state.npair : 1)) ||
      !(L.slot = malloc((size_t)(s->state.n > 0 ? s->state.n : 1) * sizeof *L.slot))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory for %ld pairs", path, s->state.npair);
    goto fail;
  }
  if (s->state.acc_nslices > 0) { /* allocates the sums (and zeroes the sample count) */
    long samples = s->state.acc_samples;
    if (dl_sim_stress_set_slices(s, s->state.acc_nslices) != DL_OK) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory for %ld stress slices", path, s->state.acc_nslices);
      goto fail;
    }
    s->state.acc_samples = samples;
  }
  /* pass 2: arrays, in table order (memory order before the arrays that need it) */
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (fd->kind == CK_SCALAR || fd->kind == CK_TEXT || !dl__ck_present(fd, use->effects, version)) continue;
    int rank;
    hsize_t dims[2];
    size_t c;
    long want = dl__ck_count(fd, &d);
    if ((st = dl__h5_read_array(f, path, fd->name, dl__ck_h5(fd->elem), (size_t)want, (size_t)want, &rank, dims, &b,
                                &c, err)))
      goto fail;
    if ((long)c != want || (fd->kind == CK_GRAIN && fd->ncomp > 1 && (rank != 2 || (int)dims[1] != fd->ncomp))) {
      st = dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' has %zu elements, expected %s = %ld", path,
                        fd->name, c, fd->count, want);
      goto fail;
    }
    if (fd->kind == CK_RNG) {
      char rn[64];
      if ((st = dl__h5_attr_read_str(f, path, fd->name, "gsl_rng_name", rn, sizeof rn, err))) {
        st = err->status = DL_ERR_CORRUPT;
        goto fail;
      }
      if (strcmp(rn, gsl_rng_name((gsl_rng *)s->state.rng))) {
        st = dl_error_set(err, DL_ERR_MISMATCH, "%s: dataset 'rng_state': generator '%s', but this dilato uses '%s'",
                          path, rn, gsl_rng_name((gsl_rng *)s->state.rng));
        goto fail;
      }
    }
    if ((st = dl__ck_unpack(s, &L, fd, b, err))) goto fail;
    free(b);
    b = NULL;
  }
  /* the pair list must be what the neighbour code builds: sorted by i, i < j */
  for (long p = 0; p < s->state.npair; p++) {
    if (s->state.pi[p] >= s->state.pj[p] || (p > 0 && s->state.pi[p] < s->state.pi[p - 1])) {
      st = dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: datasets 'pair_i'/'pair_j': pair %ld is out of list order (slots %d, %d)",
                        path, p, (int)s->state.pi[p], (int)s->state.pj[p]);
      goto fail;
    }
  }
  if ((st = dl__validate_state(s, path, err))) goto fail; /* what the physics allows */
  if ((st = dl__sim_derive(s, err))) {
    dl_error_prefix(err, "%s", path);
    goto fail;
  }
  /* the informational attributes must be what the state says (schema 1 has no CRC on them) */
  {
    long cyc = dl_sim_cycle(s);
    double ph = dl_sim_phase(s);
    if ((int64_t)cyc != h.cycle || memcmp(&ph, &h.phase, sizeof ph)) {
      st = dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: root attributes 'cycle' = %lld, 'phase' = %.17g do not match the state "
                        "(cycle %ld, phase %.17g): the attributes are corrupted", path, (long long)h.cycle,
                        h.phase, cyc, ph);
      goto fail;
    }
  }
  if (series_frames) *series_frames = (long)h.series_frames;
  free(sc0);
  free(L.slot);
  free(text);
  free(name);
  dl_scene_free(&stored);
  *out = s;
  return DL_OK;
fail:
  free(b);
  free(sc0);
  if (have_counted) dl_scene_free(&counted);
  free(L.slot);
  free(text);
  free(name);
  if (have_stored) dl_scene_free(&stored);
  dl_sim_free(s);
  return st;
}

/* ---------------------------------------------------------------- the verifier -- */
/* The one verifier of `inspect`, `resume` and `run`: a checkpoint is valid iff it loads,
 * i.e. passes every check the loader applies (header and its CRC, every dataset's
 * shape, Fletcher32 and CRC32, counters, permutation, pair ends and order, the RNG's
 * name, size and state, the stored scene, with `expect` its physics). In-process. */
static enum dl_status dl__ck_check(const char *path, const struct dl_scene *expect, struct dl_ckpt_info *info,
                                   struct dl_error *err) {
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st;
  struct dl_sim *s = NULL;
  hid_t f = dl__h5_open(path, 0, err);
  if (f < 0) {
    st = err->status;
  } else {
    st = dl__ck_load_file(f, path, expect, &s, NULL, info, err);
    dl__h5_file_close(&f);
  }
  if (st == DL_OK && info) {
    info->cycle = dl_sim_cycle(s);
    info->phase = dl_sim_phase(s);
  }
  dl_sim_free(s);
  dl__h5_loud(&q);
  if (info) {
    info->checksums_ok = st == DL_OK;
    if (st != DL_OK) snprintf(info->first_bad, sizeof info->first_bad, "%.255s", err->msg);
  }
  return st;
}

/* Isolated (forked) run of dl__ck_check; the info travels back as the struct followed
 * by the scene text. */
struct dl__ck_check_arg {
  const char *path;
  const struct dl_scene *expect;
};

static enum dl_status dl__ck_check_child(void *arg, void *out, size_t *out_len, struct dl_error *err) {
  const struct dl__ck_check_arg *a = arg;
  struct dl_ckpt_info info;
  memset(&info, 0, sizeof info);
  enum dl_status st = dl__ck_check(a->path, a->expect, &info, err);
  size_t tl = info.scene_text ? strlen(info.scene_text) : 0;
  if (tl > DL__CK_TEXT_MAX) tl = DL__CK_TEXT_MAX;
  char *o = out;
  char *text = info.scene_text;
  info.scene_text = NULL;
  memcpy(o, &info, sizeof info);
  if (tl > 0) memcpy(o + sizeof info, text, tl);
  free(text);
  *out_len = sizeof info + tl;
  return st;
}

static long dl__ck_file_mb(const char *path) {
  FILE *fp = fopen(path, "rb");
  long mb = 0;
  if (fp) {
    if (fseek(fp, 0, SEEK_END) == 0) mb = ftell(fp) >> 20;
    fclose(fp);
  }
  return mb;
}
/* generous: caps on loops and runaway allocations, not budgets (a deposition-stage file
 * of a 10^7-grain scene is small and needs about 3 GB) */
static long dl__ck_cpu_limit(const char *path) { return 60 + 4 * dl__ck_file_mb(path); }
static unsigned long long dl__ck_mem_limit(const char *path) {
  return (6ULL << 30) + 32ULL * ((unsigned long long)dl__ck_file_mb(path) << 20);
}

static enum dl_status dl__ck_check_isolated(const char *path, const struct dl_scene *expect,
                                            struct dl_ckpt_info *info, struct dl_error *err) {
  struct dl__ck_check_arg a = {path, expect};
  size_t cap = sizeof *info + DL__CK_TEXT_MAX, len = 0;
  char *buf = malloc(cap);
  if (!buf) return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
  int sig = 0;
  enum dl_status st = dl__isolated(dl__ck_check_child, &a, path, dl__ck_cpu_limit(path), dl__ck_mem_limit(path),
                                   buf, cap, &len, &sig, err);
  if (info) {
    memset(info, 0, sizeof *info);
    if (len >= sizeof *info) {
      memcpy(info, buf, sizeof *info);
      info->scene_text = NULL;
      if (len > sizeof *info) {
        size_t tl = len - sizeof *info;
        if ((info->scene_text = malloc(tl + 1))) {
          memcpy(info->scene_text, buf + sizeof *info, tl);
          info->scene_text[tl] = '\0';
        }
      }
    }
    info->first_bad[sizeof info->first_bad - 1] = '\0';
    info->code_version[sizeof info->code_version - 1] = '\0';
    info->git_hash[sizeof info->git_hash - 1] = '\0';
    info->checksums_ok = st == DL_OK;
    if (st != DL_OK) snprintf(info->first_bad, sizeof info->first_bad, "%.255s", err ? err->msg : "");
  }
  free(buf);
  return st;
}

enum dl_status dl__checkpoint_check_inprocess(const char *path, const struct dl_scene *expect,
                                              struct dl_ckpt_info *info, struct dl_error *err) {
  struct dl_error e2;
  if (!err) err = &e2;
  if (info) memset(info, 0, sizeof *info);
  return dl__ck_check(path, expect, info, err);
}

enum dl_status dl_checkpoint_verify(const char *path, const struct dl_scene *expect, struct dl_ckpt_info *info,
                                    struct dl_error *err) {
  if (info) memset(info, 0, sizeof *info);
  if (!path) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_verify: path is NULL");
  struct dl_error e2;
  if (!err) err = &e2;
  return dl__ck_check_isolated(path, expect, info, err);
}

enum dl_status dl_checkpoint_load(const char *path, const struct dl_scene *expect,
                                  struct dl_sim **out, long *series_frames, struct dl_error *err) {
  if (!out) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_load: out is NULL");
  *out = NULL;
  if (!path) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_load: path is NULL");
  struct dl_error e2;
  if (!err) err = &e2;
  /* first in a child: a file that crashes the HDF5 library is refused, not fatal */
  enum dl_status st = dl__ck_check_isolated(path, expect, NULL, err);
  if (st) return st;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  hid_t f = dl__h5_open(path, 0, err);
  if (f < 0) {
    st = err->status;
  } else {
    st = dl__ck_load_file(f, path, expect, out, series_frames, NULL, err);
    dl__h5_file_close(&f);
  }
  dl__h5_loud(&q);
  return st;
}

/* ---------------------------------------------------------------- inspect ------- */
void dl_ckpt_info_free(struct dl_ckpt_info *info) {
  if (!info) return;
  free(info->scene_text);
  info->scene_text = NULL;
}

/* Read (and verify) every dataset of file f for diff; scalars go into *tmp (a zeroed sim
 * used only for its scalar members). On the first bad dataset returns its error. */
static enum dl_status dl__ck_verify(hid_t f, const char *path, const struct dl__ckheader *h,
                                    struct dl_sim *tmp, char **text, struct dl_error *err) {
  void *b = NULL;
  struct dl__ckload L = {path, NULL};
  struct dl__ckdims d = {0, 0, 0, (unsigned)h->effects, -1, -1};
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *fd = &dl__ckfields[q];
    if (!dl__ck_present(fd, (unsigned)h->effects, (int)h->version)) continue;
    if (fd->kind == CK_TEXT) {
      enum dl_status st = dl__ck_read_text(f, path, text, err);
      if (st) return st;
      continue;
    }
    int rank;
    hsize_t dims[2];
    size_t c;
    long want = dl__ck_count(fd, &d);
    enum dl_status st = dl__h5_read_array(f, path, fd->name, dl__ck_h5(fd->elem),
                                          want >= 0 ? (size_t)want : DL__H5_ANY,
                                          want >= 0 ? (size_t)want : (size_t)1 << 24, &rank, dims, &b, &c, err);
    if (st) return st;
    if (fd->kind == CK_SCALAR) {
      st = dl__ck_unpack(tmp, &L, fd, b, err);
      d.n = tmp->state.n;
      d.npair = tmp->state.npair;
      d.nslices = tmp->state.acc_nslices;
    }
    free(b);
    b = NULL;
    if (st) return st;
  }
  return DL_OK;
}

enum dl_status dl_checkpoint_inspect(const char *path, struct dl_ckpt_info *info, struct dl_error *err) {
  if (!info) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_inspect: info is NULL");
  return dl_checkpoint_verify(path, NULL, info, err);
}

/* ---------------------------------------------------------------- diff ---------- */
static size_t dl__append(char *buf, size_t size, size_t used, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static size_t dl__append(char *buf, size_t size, size_t used, const char *fmt, ...) {
  if (!buf || used >= size) return used;
  va_list ap;
  va_start(ap, fmt);
  int w = vsnprintf(buf + used, size - used, fmt, ap);
  va_end(ap);
  if (w < 0) return used;
  return used + (size_t)w < size ? used + (size_t)w : size;
}

static const char *dl__ck_index_name(const struct dl__ckfield *f) {
  switch (f->kind) {
  case CK_GRAIN: return "grain";
  case CK_ORDER: return "slot";
  case CK_PAIRID:
  case CK_PAIR: return "pair";
  case CK_SLICE: return "slice";
  default: return "element";
  }
}

enum dl_status dl_checkpoint_diff(const char *a, const char *b, int *identical, char *report,
                                  unsigned long report_size, struct dl_error *err) {
  if (!a || !b || !identical) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_diff: NULL argument");
  *identical = 0;
  if (report && report_size) report[0] = '\0';
  struct dl_error e2;
  if (!err) err = &e2;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  const char *paths[2] = {a, b};
  hid_t f[2] = {H5I_INVALID_HID, H5I_INVALID_HID};
  struct dl__ckheader h[2];
  void *buf[2] = {NULL, NULL};
  struct dl_sim *tmp[2] = {calloc(1, sizeof(struct dl_sim)), calloc(1, sizeof(struct dl_sim))};
  char *text[2] = {NULL, NULL};
  enum dl_status st = DL_OK;
  size_t used = 0;
  int ndiff = 0, meta_diff = 0;
  if (!tmp[0] || !tmp[1]) {
    st = dl_error_set(err, DL_ERR_NOMEM, "diff: out of memory");
    goto done;
  }
  for (int k = 0; k < 2; k++) /* the one verifier first, isolated: a bad file is an error */
    if ((st = dl__ck_check_isolated(paths[k], NULL, NULL, err))) goto done;
  for (int k = 0; k < 2; k++) {
    if ((f[k] = dl__h5_open(paths[k], 0, err)) < 0) {
      st = err->status;
      goto done;
    }
    if ((st = dl__ck_header(f[k], paths[k], &h[k], err))) goto done;
    /* verify the whole file first: a damaged file is an error, not a difference */
    if ((st = dl__ck_verify(f[k], paths[k], &h[k], tmp[k], &text[k], err))) goto done;
  }
  for (size_t qf = 0; qf < dl__nckfields; qf++) {
    const struct dl__ckfield *fd = &dl__ckfields[qf];
    int pa = dl__ck_present(fd, (unsigned)h[0].effects, (int)h[0].version);
    int pb = dl__ck_present(fd, (unsigned)h[1].effects, (int)h[1].version);
    if (!pa && !pb) continue;
    if (pa != pb) {
      if (!(fd->flags & CKF_META)) ndiff++;
      used = dl__append(report, report_size, used, "%s%s: present only in %s\n",
                        ndiff == 1 ? "first differing field: " : "", fd->name, pa ? a : b);
      continue;
    }
    int rank[2];
    hsize_t dims[2][2];
    size_t c[2];
    for (int k = 0; k < 2; k++)
      if ((st = dl__h5_read_array(f[k], paths[k], fd->name, dl__ck_h5(fd->elem), DL__H5_ANY, DL__CK_TEXT_MAX,
                                  &rank[k], dims[k], &buf[k], &c[k], err)))
        goto done;
    size_t es = dl__h5_elem_size(dl__ck_h5(fd->elem));
    if (c[0] == c[1] && !memcmp(buf[0], buf[1], c[0] * es)) {
      free(buf[0]);
      free(buf[1]);
      buf[0] = buf[1] = NULL;
      continue;
    }
    if (fd->flags & CKF_META) {
      meta_diff = 1;
    } else {
      ndiff++;
    }
    const char *lead = (ndiff == 1 && !(fd->flags & CKF_META)) ? "first differing field: " : "";
    if (c[0] != c[1]) {
      used = dl__append(report, report_size, used, "%s%s: %zu elements vs %zu\n", lead, fd->name, c[0], c[1]);
    } else {
      size_t first = 0, nd = 0, at = 0;
      double big = -1.0;
      const int nc = fd->kind == CK_GRAIN ? fd->ncomp : 1;
      for (size_t e = 0; e < c[0]; e++) {
        double d;
        if (fd->elem == CKE_F64) {
          double x = ((double *)buf[0])[e], y = ((double *)buf[1])[e];
          if (!memcmp(&x, &y, sizeof x)) continue;
          d = fabs(x - y);
          if (!(d == d)) d = INFINITY;
        } else if (fd->elem == CKE_I64) {
          int64_t x = ((int64_t *)buf[0])[e], y = ((int64_t *)buf[1])[e];
          if (x == y) continue;
          d = fabs((double)x - (double)y);
        } else {
          unsigned char x = ((unsigned char *)buf[0])[e], y = ((unsigned char *)buf[1])[e];
          if (x == y) continue;
          d = fabs((double)x - (double)y);
        }
        if (nd++ == 0) first = e;
        if (d > big) {
          big = d;
          at = e;
        }
      }
      const char *ix = dl__ck_index_name(fd);
      if (fd->elem == CKE_F64) {
        used = dl__append(report, report_size, used,
                          "%s%s: %zu of %zu values differ; first at %s %zu: %.17g vs %.17g; "
                          "largest |difference| %.3e at %s %zu\n",
                          lead, fd->name, nd, c[0], ix, first / nc, ((double *)buf[0])[first],
                          ((double *)buf[1])[first], big, ix, at / nc);
      } else if (fd->kind == CK_TEXT) {
        used = dl__append(report, report_size, used, "%s: the scene texts differ (from byte %zu; not state)\n",
                          fd->name, first);
      } else if (fd->elem == CKE_I64) {
        used = dl__append(report, report_size, used,
                          "%s%s: %zu of %zu values differ; first at %s %zu: %lld vs %lld; largest "
                          "|difference| %.0f at %s %zu\n",
                          lead, fd->name, nd, c[0], ix, first / nc, (long long)((int64_t *)buf[0])[first],
                          (long long)((int64_t *)buf[1])[first], big, ix, at / nc);
      } else {
        used = dl__append(report, report_size, used, "%s%s: %zu of %zu bytes differ (first at byte %zu)\n",
                          lead, fd->name, nd, c[0], first);
      }
    }
    free(buf[0]);
    free(buf[1]);
    buf[0] = buf[1] = NULL;
  }
  /* the scene's effects: the physics a scene text difference may hide (not state; a
   * difference of a named effect also shows as a dataset present in one file only) */
  {
    const unsigned ea = (unsigned)h[0].effects, eb = (unsigned)h[1].effects, dx = ea ^ eb;
    static const struct {
      unsigned bit;
      const char *key, *on, *off;
    } own[] = {{DL_EFFECT_CLAMP, "contact.clamp_normal", "true", "false"},
               {DL_EFFECT_SLIP_NEVER, "contact.slip", "\"never\"", "\"cut\""},
               {DL_EFFECT_KT_REFF, "contact.kt_scaling", "\"reff\"", "\"constant\""}};
    for (size_t k = 0; k < sizeof own / sizeof own[0]; k++)
      if (dx & own[k].bit)
        used = dl__append(report, report_size, used, "scene: %s = %s vs %s (effects, not state)\n", own[k].key,
                          (ea & own[k].bit) ? own[k].on : own[k].off, (eb & own[k].bit) ? own[k].on : own[k].off);
    for (int k = 0; k < DL_EFFECT_COUNT; k++)
      if (dx & (1u << k))
        used = dl__append(report, report_size, used, "scene: effect \"%s\" only in %s (effects, not state)\n",
                          dl_effect_name(1u << k), (ea & (1u << k)) ? a : b);
  }
  *identical = ndiff == 0;
  if (ndiff == 0)
    used = dl__append(report, report_size, used, "identical: every state dataset is bit-identical%s\n",
                      meta_diff ? " (scene texts differ)" : "");
done:
  for (int k = 0; k < 2; k++) {
    free(buf[k]);
    free(tmp[k]);
    free(text[k]);
    dl__h5_file_close(&f[k]);
  }
  dl__h5_loud(&q);
  return st;
}

/* ---------------------------------------------------------------- folders ------- */
void dl_checkpoint_name(const char *dir, int64_t step, char *path, unsigned long size) {
  size_t ld = strlen(dir);
  snprintf(path, size, "%s%sckpt-%012lld.h5", dir, (ld > 0 && dir[ld - 1] == '/') ? "" : "/",
           (long long)step);
}

struct dl__ckent {
  int64_t step;
  char name[64];
};

static int dl__ckent_cmp(const void *pa, const void *pb) {
  const struct dl__ckent *a = pa, *b = pb;
  return a->step < b->step ? 1 : a->step > b->step ? -1 : 0; /* newest first */
}

/* Is `nm` "ckpt-<12 digits>.h5"? Sets *step. */
static int dl__ck_match(const char *nm, int64_t *step) {
  if (strlen(nm) != 5 + 12 + 3 || strncmp(nm, "ckpt-", 5) || strcmp(nm + 17, ".h5")) return 0;
  int64_t v = 0;
  for (int k = 5; k < 17; k++) {
    if (nm[k] < '0' || nm[k] > '9') return 0;
    v = v * 10 + (nm[k] - '0');
  }
  *step = v;
  return 1;
}

/* Checkpoint files of dir, newest first (*out malloc'd). */
static enum dl_status dl__ck_list(const char *dir, struct dl__ckent **out, long *count, struct dl_error *err) {
  *out = NULL;
  *count = 0;
  DIR *d = opendir(dir);
  if (!d) return dl_error_set(err, DL_ERR_NOTFOUND, "%s: no checkpoint folder (%s)", dir, strerror(errno));
  long n = 0, cap = 16;
  struct dl__ckent *e = malloc((size_t)cap * sizeof *e);
  struct dirent *de;
  while (e && (de = readdir(d))) {
    int64_t st;
    if (!dl__ck_match(de->d_name, &st)) continue;
    if (n == cap) {
      struct dl__ckent *q = realloc(e, (size_t)(cap *= 2) * sizeof *e);
      if (!q) {
        free(e);
        e = NULL;
        break;
      }
      e = q;
    }
    e[n].step = st;
    snprintf(e[n].name, sizeof e[n].name, "%s", de->d_name);
    n++;
  }
  closedir(d);
  if (!e) return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory listing checkpoints", dir);
  qsort(e, (size_t)n, sizeof *e, dl__ckent_cmp);
  *out = e;
  *count = n;
  return DL_OK;
}

static void dl__ck_join(const char *dir, const char *nm, char *path, size_t size) {
  size_t ld = strlen(dir);
  snprintf(path, size, "%s%s%s", dir, (ld > 0 && dir[ld - 1] == '/') ? "" : "/", nm);
}

enum dl_status dl_checkpoint_latest(const char *dir, char *path, unsigned long path_size,
                                    char *skipped, unsigned long skipped_size, struct dl_error *err) {
  return dl_checkpoint_latest_for(dir, NULL, path, path_size, skipped, skipped_size, err);
}

enum dl_status dl_checkpoint_latest_for(const char *dir, const struct dl_scene *expect, char *path,
                                        unsigned long path_size, char *skipped, unsigned long skipped_size,
                                        struct dl_error *err) {
  if (!dir || !path) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_latest: NULL argument");
  if (skipped && skipped_size) skipped[0] = '\0';
  path[0] = '\0';
  struct dl__ckent *e;
  long n;
  enum dl_status st = dl__ck_list(dir, &e, &n, err);
  if (st) return st;
  size_t used = 0;
  char full[4096];
  struct dl_error mismatch;
  mismatch.msg[0] = '\0';
  for (long k = 0; k < n; k++) {
    dl__ck_join(dir, e[k].name, full, sizeof full);
    struct dl_ckpt_info info;
    struct dl_error e2;
    enum dl_status s2 = dl_checkpoint_verify(full, expect, &info, &e2);
    dl_ckpt_info_free(&info);
    if (s2 == DL_OK) {
      snprintf(path, path_size, "%s", full);
      free(e);
      return DL_OK;
    }
    if (s2 == DL_ERR_NOMEM) { /* the check could not run: says nothing of the file */
      free(e);
      return dl_error_set(err, DL_ERR_NOMEM, "cannot check %s: out of memory (%s); no checkpoint was skipped: "
                          "raise the memory limit (ulimit -v) and rerun", full, e2.msg);
    }
    if (s2 == DL_ERR_MISMATCH && !mismatch.msg[0]) mismatch = e2;
    used = dl__append(skipped, skipped_size, used, "skipped %s: %s\n", e[k].name, e2.msg);
  }
  free(e);
  /* every candidate refused and one because the scene differs: that is the news */
  if (mismatch.msg[0]) return dl_error_set(err, DL_ERR_MISMATCH, "%s", mismatch.msg);
  return dl_error_set(err, DL_ERR_NOTFOUND, "%s: no valid checkpoint (%ld file%s named ckpt-*.h5%s)", dir, n,
                      n == 1 ? "" : "s", n > 0 ? ", all damaged or incomplete" : "");
}

enum dl_status dl_checkpoint_prune(const char *dir, int keep, struct dl_error *err) {
  if (!dir) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_prune: dir is NULL");
  if (keep < 1) keep = 1;
  struct dl__ckent *e;
  long n;
  enum dl_status st = dl__ck_list(dir, &e, &n, err);
  if (st) return st;
  char full[4096];
  int valid = 0;
  for (long k = 0; k < n; k++) {
    dl__ck_join(dir, e[k].name, full, sizeof full);
    if (valid >= keep) { /* older than the newest `keep` valid ones */
      if (unlink(full) != 0 && errno != ENOENT) {
        st = dl_error_set(err, DL_ERR_IO, "%s: cannot delete: %s", full, strerror(errno));
        break;
      }
      continue;
    }
    struct dl_ckpt_info info;
    struct dl_error e2;
    if (dl_checkpoint_inspect(full, &info, &e2) == DL_OK) valid++;
    dl_ckpt_info_free(&info);
  }
  free(e);
  /* stale temp files of interrupted writers */
  DIR *d = opendir(dir);
  struct dirent *de;
  while (st == DL_OK && d && (de = readdir(d))) {
    size_t l = strlen(de->d_name);
    int64_t step;
    char base[64];
    if (l < 4 || l >= sizeof base || strcmp(de->d_name + l - 4, ".tmp")) continue;
    memcpy(base, de->d_name, l - 4);
    base[l - 4] = '\0';
    if (!dl__ck_match(base, &step)) continue;
    dl__ck_join(dir, de->d_name, full, sizeof full);
    unlink(full);
  }
  if (d) closedir(d);
  return st;
}
