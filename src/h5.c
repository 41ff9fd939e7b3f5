/* h5.c — the one HDF5 module of the library (STYLE.md convention 7): every HDF5
 * call of the checkpoints (restart/checkpoint.c) and of the snapshot series
 * (src/series.c) is made here.
 *
 * Two families. For checkpoints: file open/create/close, checksummed array datasets and
 * scalar attributes; each function checks every id, releases its handles on one cleanup
 * path (`fail:`) and reports problems as "PATH: dataset 'NAME': problem". Arrays are
 * chunked (needed by the filters), shuffled, deflated and Fletcher32-checksummed by
 * HDF5, and carry a CRC32 (zlib) of their raw little-endian bytes in the attribute
 * `crc32`, so a damaged file is caught either by HDF5 while decoding a chunk or by the
 * CRC afterwards. For the series: the H5MD building blocks (UTF-8 string attributes,
 * rows appended to datasets chunked along the frame axis, hyperslab reads, the error
 * detail of the HDF5 stack) and thin wrappers of single calls; these return HDF5's
 * negative values and leave the message to the caller, which names the object. It lives
 * in src/ and in the series library, which the simulation library links, since both
 * file kinds use it (docs/DESIGN-notes.md). */
#include "h5.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#define DL__H5_CHUNK 16384 /* elements per chunk (first dimension) */
#define DL__H5_DEFLATE 4

size_t dl__h5_elem_size(enum dl__h5_elem e) { return e == DL__H5_U8 ? 1 : 8; }
const char *dl__h5_elem_name(enum dl__h5_elem e) {
  return e == DL__H5_I64 ? "int64" : e == DL__H5_F64 ? "float64" : "uint8";
}
static hid_t dl__ftype(enum dl__h5_elem e) {
  return e == DL__H5_I64 ? H5T_STD_I64LE : e == DL__H5_F64 ? H5T_IEEE_F64LE : H5T_STD_U8LE;
}
static hid_t dl__mtype(enum dl__h5_elem e) {
  return e == DL__H5_I64 ? H5T_NATIVE_INT64 : e == DL__H5_F64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_UINT8;
}

void dl__h5_quiet(struct dl__h5_quiet *q) {
  q->func = NULL;
  q->data = NULL;
  H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}
void dl__h5_loud(const struct dl__h5_quiet *q) { H5Eset_auto2(H5E_DEFAULT, q->func, q->data); }

uint32_t dl__h5_crc32(const void *buf, size_t nbytes) {
  uLong c = crc32(0L, Z_NULL, 0);
  const unsigned char *p = buf;
  while (nbytes > 0) { /* zlib takes uInt lengths */
    uInt chunk = nbytes > (1u << 30) ? (1u << 30) : (uInt)nbytes;
    c = crc32(c, p, chunk);
    p += chunk;
    nbytes -= chunk;
  }
  return (uint32_t)c;
}

hid_t dl__h5_create(const char *path, struct dl_error *err) {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), file = H5I_INVALID_HID;
  if (fapl < 0 || H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0) goto fail;
  file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (file < 0) goto fail;
  H5Pclose(fapl);
  return file;
fail:
  dl__h5_close_id(&fapl);
  dl_error_set(err, DL_ERR_IO, "%s: cannot create the HDF5 file", path);
  return H5I_INVALID_HID;
}

hid_t dl__h5_open(const char *path, int writable, struct dl_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    dl_error_set(err, DL_ERR_IO, "%s: cannot open: no such file or not readable", path);
    return H5I_INVALID_HID;
  }
  fclose(f);
  htri_t is = H5Fis_hdf5(path);
  if (is <= 0) {
    dl_error_set(err, DL_ERR_CORRUPT, "%s: not an HDF5 file (no HDF5 signature)", path);
    return H5I_INVALID_HID;
  }
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), file = H5I_INVALID_HID;
  if (fapl < 0 || H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0) {
    dl__h5_close_id(&fapl);
    dl_error_set(err, DL_ERR_HDF5, "%s: cannot set up file access", path);
    return H5I_INVALID_HID;
  }
  file = H5Fopen(path, writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (file < 0)
    dl_error_set(err, DL_ERR_CORRUPT,
                 "%s: truncated or damaged HDF5 file (HDF5 cannot open it: its end of file "
                 "or metadata does not match)", path);
  return file;
}

enum dl_status dl__h5_flush(hid_t file, const char *path, struct dl_error *err) {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) return dl_error_set(err, DL_ERR_IO, "%s: H5Fflush failed", path);
  return DL_OK;
}

enum dl_status dl__h5_close(hid_t file, const char *path, struct dl_error *err) {
  if (file < 0) return DL_OK;
  if (H5Fclose(file) < 0) return dl_error_set(err, DL_ERR_IO, "%s: closing the HDF5 file failed", path);
  return DL_OK;
}

int dl__h5_exists(hid_t file, const char *name) {
  htri_t e = H5Lexists(file, name, H5P_DEFAULT);
  if (e < 0) return -1;
  return e > 0 ? 1 : 0;
}

/* ---------------------------------------------------------------- attributes ---- */
static hid_t dl__obj_open(hid_t file, const char *obj) {
  return H5Oopen(file, obj, H5P_DEFAULT);
}

static enum dl_status dl__attr_write(hid_t file, const char *path, const char *obj,
                                     const char *name, hid_t ftype, hid_t mtype, const void *v,
                                     struct dl_error *err) {
  hid_t o = H5I_INVALID_HID, sp = H5I_INVALID_HID, a = H5I_INVALID_HID;
  enum dl_status st = DL_ERR_HDF5;
  if ((o = dl__obj_open(file, obj)) < 0) goto fail;
  if ((sp = H5Screate(H5S_SCALAR)) < 0) goto fail;
  htri_t ex = H5Aexists(o, name);
  if (ex < 0) goto fail;
  if (ex > 0 && H5Adelete(o, name) < 0) goto fail;
  if ((a = H5Acreate2(o, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto fail;
  if (H5Awrite(a, mtype, v) < 0) goto fail;
  st = DL_OK;
fail:
  dl__h5_close_id(&a);
  dl__h5_close_id(&sp);
  dl__h5_close_id(&o);
  if (st) dl_error_set(err, st, "%s: %s: cannot write attribute '%s'", path, obj, name);
  return st;
}

enum dl_status dl__h5_attr_write_i64(hid_t file, const char *path, const char *obj,
                                     const char *name, int64_t v, struct dl_error *err) {
  return dl__attr_write(file, path, obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, err);
}
enum dl_status dl__h5_attr_write_f64(hid_t file, const char *path, const char *obj,
                                     const char *name, double v, struct dl_error *err) {
  return dl__attr_write(file, path, obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, err);
}
enum dl_status dl__h5_attr_write_str(hid_t file, const char *path, const char *obj,
                                     const char *name, const char *v, struct dl_error *err) {
  hid_t t = H5Tcopy(H5T_C_S1);
  size_t len = strlen(v);
  if (t < 0 || H5Tset_size(t, len > 0 ? len : 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLPAD) < 0) {
    dl__h5_close_id(&t);
    return dl_error_set(err, DL_ERR_HDF5, "%s: %s: cannot make a string type for '%s'", path, obj, name);
  }
  char one[1] = {0};
  enum dl_status st = dl__attr_write(file, path, obj, name, t, t, len > 0 ? v : one, err);
  H5Tclose(t);
  return st;
}

/* Open attribute `name` of `obj`; DL_ERR_NOTFOUND when absent. */
static enum dl_status dl__attr_open(hid_t file, const char *path, const char *obj, const char *name,
                                    hid_t *o, hid_t *a, struct dl_error *err) {
  *o = *a = H5I_INVALID_HID;
  if ((*o = dl__obj_open(file, obj)) < 0)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: object '%s' is missing or damaged", path, obj);
  htri_t ex = H5Aexists(*o, name);
  if (ex <= 0) {
    H5Oclose(*o);
    *o = H5I_INVALID_HID;
    if (ex < 0) return dl_error_set(err, DL_ERR_CORRUPT, "%s: %s: attribute table is damaged", path, obj);
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: %s: attribute '%s' is missing", path, obj, name);
  }
  if ((*a = H5Aopen(*o, name, H5P_DEFAULT)) < 0) {
    H5Oclose(*o);
    *o = H5I_INVALID_HID;
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: %s: attribute '%s' cannot be opened", path, obj, name);
  }
  return DL_OK;
}

static enum dl_status dl__attr_read_num(hid_t file, const char *path, const char *obj,
                                        const char *name, H5T_class_t cls, hid_t mtype, void *v,
                                        struct dl_error *err) {
  hid_t o, a, t = H5I_INVALID_HID, sp = H5I_INVALID_HID;
  enum dl_status st = dl__attr_open(file, path, obj, name, &o, &a, err);
  if (st) return st;
  st = DL_ERR_CORRUPT;
  if ((t = H5Aget_type(a)) < 0 || H5Tget_class(t) != cls) goto bad;
  if ((sp = H5Aget_space(a)) < 0 || H5Sget_simple_extent_npoints(sp) != 1) goto bad;
  if (H5Aread(a, mtype, v) < 0) goto bad;
  st = DL_OK;
bad:
  dl__h5_close_id(&sp);
  dl__h5_close_id(&t);
  dl__h5_close_id(&a);
  dl__h5_close_id(&o);
  if (st)
    dl_error_set(err, DL_ERR_CORRUPT, "%s: %s: attribute '%s' has the wrong type or shape", path, obj, name);
  return st;
}

enum dl_status dl__h5_attr_read_i64(hid_t file, const char *path, const char *obj,
                                    const char *name, int64_t *v, struct dl_error *err) {
  return dl__attr_read_num(file, path, obj, name, H5T_INTEGER, H5T_NATIVE_INT64, v, err);
}
enum dl_status dl__h5_attr_read_f64(hid_t file, const char *path, const char *obj,
                                    const char *name, double *v, struct dl_error *err) {
  return dl__attr_read_num(file, path, obj, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v, err);
}

enum dl_status dl__h5_attr_read_str(hid_t file, const char *path, const char *obj,
                                    const char *name, char *v, size_t size, struct dl_error *err) {
  hid_t o, a, t = H5I_INVALID_HID, mt = H5I_INVALID_HID;
  char *tmp = NULL;
  enum dl_status st = dl__attr_open(file, path, obj, name, &o, &a, err);
  if (st) return st;
  if ((t = H5Aget_type(a)) < 0 || H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) != 0) goto bad;
  size_t len = H5Tget_size(t);
  if (len == 0 || len > (1u << 20)) goto bad;
  if ((mt = H5Tcopy(H5T_C_S1)) < 0 || H5Tset_size(mt, len + 1) < 0 ||
      H5Tset_strpad(mt, H5T_STR_NULLTERM) < 0)
    goto bad;
  if (!(tmp = calloc(1, len + 1))) goto bad;
  if (H5Aread(a, mt, tmp) < 0) goto bad;
  snprintf(v, size, "%s", tmp);
  free(tmp);
  H5Tclose(mt);
  H5Tclose(t);
  H5Aclose(a);
  H5Oclose(o);
  return DL_OK;
bad:
  free(tmp);
  dl__h5_close_id(&mt);
  dl__h5_close_id(&t);
  H5Aclose(a);
  H5Oclose(o);
  return dl_error_set(err, DL_ERR_CORRUPT, "%s: %s: attribute '%s' is not a readable string", path, obj, name);
}

/* ---------------------------------------------------------------- arrays -------- */
enum dl_status dl__h5_write_array(hid_t file, const char *path, const char *name,
                                  enum dl__h5_elem e, int rank, const hsize_t *dims,
                                  const void *buf, const char *units, const char *doc,
                                  struct dl_error *err) {
  hid_t sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID, d = H5I_INVALID_HID;
  hsize_t maxd[2] = {H5S_UNLIMITED, H5S_UNLIMITED}, chunk[2];
  size_t count = 1;
  for (int k = 0; k < rank; k++) count *= (size_t)dims[k];
  if (rank < 1 || rank > 2) goto fail;
  if (rank == 2) maxd[1] = dims[1];
  chunk[0] = dims[0] < 1 ? 1 : (dims[0] > DL__H5_CHUNK ? DL__H5_CHUNK : dims[0]);
  if (rank == 2) chunk[1] = dims[1] < 1 ? 1 : dims[1];
  if (rank == 2 && dims[1] < 1) goto fail;
  if ((sp = H5Screate_simple(rank, dims, maxd)) < 0) goto fail;
  if ((dcpl = H5Pcreate(H5P_DATASET_CREATE)) < 0) goto fail;
  if (H5Pset_chunk(dcpl, rank, chunk) < 0 || H5Pset_shuffle(dcpl) < 0 ||
      H5Pset_deflate(dcpl, DL__H5_DEFLATE) < 0 || H5Pset_fletcher32(dcpl) < 0 ||
      H5Pset_obj_track_times(dcpl, 0) < 0)
    goto fail;
  if ((d = H5Dcreate2(file, name, dl__ftype(e), sp, H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0) goto fail;
  if (count > 0 && H5Dwrite(d, dl__mtype(e), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) goto fail;
  dl__h5_close_id(&d);
  dl__h5_close_id(&dcpl);
  dl__h5_close_id(&sp);
  enum dl_status st;
  int64_t crc = (int64_t)dl__h5_crc32(buf, count * dl__h5_elem_size(e));
  if ((st = dl__h5_attr_write_i64(file, path, name, "crc32", crc, err))) return st;
  if ((st = dl__h5_attr_write_str(file, path, name, "units", units ? units : "", err))) return st;
  if ((st = dl__h5_attr_write_str(file, path, name, "doc", doc ? doc : "", err))) return st;
  return DL_OK;
fail:
  dl__h5_close_id(&d);
  dl__h5_close_id(&dcpl);
  dl__h5_close_id(&sp);
  return dl_error_set(err, DL_ERR_HDF5, "%s: cannot write dataset '%s'", path, name);
}

enum dl_status dl__h5_read_array(hid_t file, const char *path, const char *name,
                                 enum dl__h5_elem e, size_t want, size_t max, int *rank,
                                 hsize_t dims[2], void **buf, size_t *count, struct dl_error *err) {
  hid_t d = H5I_INVALID_HID, t = H5I_INVALID_HID, sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID;
  void *b = NULL;
  const char *why = "cannot be opened";
  char whybuf[160];
  *buf = NULL;
  *count = 0;
  int ex = dl__h5_exists(file, name);
  if (ex <= 0) {
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' is missing%s", path, name,
                        ex < 0 ? " (link table damaged)" : "");
  }
  if ((d = H5Dopen2(file, name, H5P_DEFAULT)) < 0) goto fail;
  why = "has the wrong element type";
  if ((t = H5Dget_type(d)) < 0) goto fail;
  H5T_class_t cls = H5Tget_class(t);
  H5T_class_t want_cls = e == DL__H5_F64 ? H5T_FLOAT : H5T_INTEGER;
  if (cls != want_cls || H5Tget_size(t) != dl__h5_elem_size(e)) {
    snprintf(whybuf, sizeof whybuf, "has the wrong element type (expected %s)", dl__h5_elem_name(e));
    why = whybuf;
    goto fail;
  }
  why = "has a damaged dataspace";
  if ((sp = H5Dget_space(d)) < 0) goto fail;
  int r = H5Sget_simple_extent_ndims(sp);
  if (r < 1 || r > 2) {
    why = "has a rank other than 1 or 2";
    goto fail;
  }
  hsize_t dd[2] = {0, 1};
  if (H5Sget_simple_extent_dims(sp, dd, NULL) < 0) goto fail;
  /* Sizes come from the file: compare them with what the caller expects before
   * allocating anything (a small forged file must not cost gigabytes). */
  if (dd[0] > ((hsize_t)1 << 40) || (r == 2 && (dd[1] < 1 || dd[1] > 64))) {
    why = "declares an impossible shape";
    goto fail;
  }
  size_t n = (size_t)dd[0] * (size_t)(r == 2 ? dd[1] : 1);
  size_t nbytes = n * dl__h5_elem_size(e);
  if (want != DL__H5_ANY && n != want) {
    snprintf(whybuf, sizeof whybuf, "has %zu elements, expected %zu", n, want);
    why = whybuf;
    goto fail;
  }
  if (n > max) {
    snprintf(whybuf, sizeof whybuf, "declares %zu elements, more than the %zu this file can hold", n, max);
    why = whybuf;
    goto fail;
  }
  /* HDF5 allocates a whole chunk to decode one: the chunk shape must be the writer's
   * (at most DL__H5_CHUNK rows, the full second dimension). */
  why = "has a damaged or foreign storage layout";
  if ((dcpl = H5Dget_create_plist(d)) < 0 || H5Pget_layout(dcpl) != H5D_CHUNKED) goto fail;
  {
    hsize_t ch[2] = {0, 0};
    if (H5Pget_chunk(dcpl, 2, ch) != r || ch[0] < 1 || ch[0] > DL__H5_CHUNK ||
        (r == 2 && ch[1] != dd[1]))
      goto fail;
  }
  dl__h5_close_id(&dcpl);
  /* deflate cannot shrink data more than 1032:1: a declared size far beyond what the
   * chunks stored in the file can hold is a forgery (and would cost memory for nothing) */
  {
    hsize_t stored = H5Dget_storage_size(d);
    if (nbytes > 65536 && (hsize_t)nbytes / 1100 > stored) {
      snprintf(whybuf, sizeof whybuf, "declares %zu bytes in %llu bytes of storage: more than deflate can hold",
               nbytes, (unsigned long long)stored);
      why = whybuf;
      goto fail;
    }
  }
  why = "is too large to read";
  if (!(b = malloc(nbytes > 0 ? nbytes : 1))) goto fail;
  why = "cannot be read: Fletcher32 checksum or decompression failed (the data are corrupted)";
  if (n > 0 && H5Dread(d, dl__mtype(e), H5S_ALL, H5S_ALL, H5P_DEFAULT, b) < 0) goto fail;
  dl__h5_close_id(&sp);
  dl__h5_close_id(&t);
  dl__h5_close_id(&d);
  int64_t stored = 0;
  struct dl_error e2;
  enum dl_status st = dl__h5_attr_read_i64(file, path, name, "crc32", &stored, &e2);
  if (st) {
    free(b);
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s': CRC32 attribute missing or unreadable", path, name);
  }
  uint32_t crc = dl__h5_crc32(b, nbytes);
  if ((int64_t)crc != stored) {
    free(b);
    return dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: dataset '%s': CRC32 mismatch (stored 0x%08llx, data give 0x%08lx): the data are corrupted",
                        path, name, (unsigned long long)stored, (unsigned long)crc);
  }
  *rank = r;
  dims[0] = dd[0];
  dims[1] = r == 2 ? dd[1] : 1;
  *buf = b;
  *count = n;
  return DL_OK;
fail:
  free(b);
  dl__h5_close_id(&dcpl);
  dl__h5_close_id(&sp);
  dl__h5_close_id(&t);
  dl__h5_close_id(&d);
  return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' %s", path, name, why);
}

enum dl_status dl__h5_declared_count(hid_t file, const char *path, const char *name, size_t *count,
                                     struct dl_error *err) {
  hid_t d = H5I_INVALID_HID, sp = H5I_INVALID_HID;
  *count = 0;
  int ex = dl__h5_exists(file, name);
  if (ex <= 0)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' is missing%s", path, name,
                        ex < 0 ? " (link table damaged)" : "");
  hsize_t dd[2] = {0, 1};
  int r = -1;
  if ((d = H5Dopen2(file, name, H5P_DEFAULT)) >= 0 && (sp = H5Dget_space(d)) >= 0)
    r = H5Sget_simple_extent_ndims(sp);
  if (r >= 1 && r <= 2 && H5Sget_simple_extent_dims(sp, dd, NULL) < 0) r = -1;
  dl__h5_close_id(&sp);
  dl__h5_close_id(&d);
  if (r < 1 || r > 2 || dd[0] > ((hsize_t)1 << 40) || dd[1] > 64)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' has a damaged dataspace", path, name);
  *count = (size_t)dd[0] * (size_t)(r == 2 ? dd[1] : 1);
  return DL_OK;
}

/* ------------------------------------------------- series building blocks -------- */

static herr_t detail_cb(unsigned n, const H5E_error2_t *e, void *data) {
  char *buf = data;
  if (n == 0) {
    char minor[160] = "";
    if (H5Eget_msg(e->min_num, NULL, minor, sizeof minor) < 0) minor[0] = '\0';
    snprintf(buf, DL__H5_DETAIL_MAX, "%s%s%s", e->desc ? e->desc : "", minor[0] ? ": " : "", minor);
  }
  return 0;
}

/* Innermost message of the HDF5 error stack (then clears the stack). */
const char *dl__h5_detail(char *buf) {
  buf[0] = '\0';
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, detail_cb, buf);
  H5Eclear2(H5E_DEFAULT);
  if (!buf[0]) snprintf(buf, DL__H5_DETAIL_MAX, "no detail from HDF5");
  return buf;
}

/* "file: object: what failed (HDF5 detail)". */
enum dl_status dl__h5_fail(struct dl_error *err, const char *file, const char *obj,
                              const char *what) {
  char d[DL__H5_DETAIL_MAX];
  return dl_error_set(err, DL_ERR_HDF5, "%s: %s: %s (HDF5: %s)", file, obj, what, dl__h5_detail(d));
}

void dl__h5_close_id(hid_t *id) {
  if (*id < 0) return;
  switch (H5Iget_type(*id)) {
  case H5I_FILE: H5Fclose(*id); break;
  case H5I_GROUP: H5Gclose(*id); break;
  case H5I_DATASET: H5Dclose(*id); break;
  case H5I_DATASPACE: H5Sclose(*id); break;
  case H5I_DATATYPE: H5Tclose(*id); break;
  case H5I_ATTR: H5Aclose(*id); break;
  case H5I_GENPROP_LST: H5Pclose(*id); break;
  default: break;
  }
  *id = H5I_INVALID_HID;
}

/* Fixed-length, NUL-terminated UTF-8 string type of size len+1 bytes (the scene text
 * holds UTF-8: ΔT, σ; 0.1.0 wrote the same bytes labelled ASCII, which the reader still
 * reads: the character set does not change the bytes read). */
hid_t dl__h5_str_type(size_t len) {
  hid_t t = H5Tcopy(H5T_C_S1);
  if (t < 0) return t;
  if (H5Tset_size(t, len + 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
    H5Tclose(t);
    return H5I_INVALID_HID;
  }
  return t;
}

/* Attribute holding count values (count 0 = scalar). */
herr_t dl__h5_attr_put(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
                         const void *buf) {
  herr_t rc = -1;
  hid_t sp = H5I_INVALID_HID, a = H5I_INVALID_HID;
  if ((sp = count ? H5Screate_simple(1, &count, NULL) : H5Screate(H5S_SCALAR)) < 0) goto done;
  if ((a = H5Acreate2(obj, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto done;
  if (H5Awrite(a, mtype, buf) < 0) goto done;
  rc = 0;
done:
  dl__h5_close_id(&a);
  dl__h5_close_id(&sp);
  return rc;
}

/* Read a numeric attribute of exactly count values (count 0: scalar). -2: wrong shape. */
herr_t dl__h5_attr_get(hid_t obj, const char *name, hid_t mtype, hsize_t count, void *buf) {
  herr_t rc = -1;
  hid_t a = H5I_INVALID_HID, sp = H5I_INVALID_HID;
  if ((a = H5Aopen(obj, name, H5P_DEFAULT)) < 0) goto done;
  if ((sp = H5Aget_space(a)) < 0) goto done;
  hssize_t np = H5Sget_simple_extent_npoints(sp);
  if (np < 0) goto done;
  if ((hsize_t)np != (count ? count : 1)) {
    rc = -2;
    goto done;
  }
  if (H5Aread(a, mtype, buf) < 0) goto done;
  rc = 0;
done:
  dl__h5_close_id(&sp);
  dl__h5_close_id(&a);
  return rc;
}

/* Dataset creation property list: chunked along the frame axis, shuffle + deflate. */
hid_t dl__h5_chunked_dcpl(int rank, const hsize_t *chunk) {
  hid_t p = H5Pcreate(H5P_DATASET_CREATE);
  if (p < 0) return p;
  if (H5Pset_chunk(p, rank, chunk) < 0 || H5Pset_shuffle(p) < 0 || H5Pset_deflate(p, DL__H5_DEFLATE) < 0) {
    H5Pclose(p);
    return H5I_INVALID_HID;
  }
  return p;
}

/* A dataset of rank dims, written whole from buf (contiguous, time-independent). */
herr_t dl__h5_write_fixed(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                          const hsize_t *dims, const void *buf) {
  herr_t rc = -1;
  hid_t sp = H5I_INVALID_HID, d = H5I_INVALID_HID;
  if ((sp = rank ? H5Screate_simple(rank, dims, NULL) : H5Screate(H5S_SCALAR)) < 0) goto done;
  if ((d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto done;
  if (H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) goto done;
  rc = 0;
done:
  dl__h5_close_id(&d);
  dl__h5_close_id(&sp);
  return rc;
}

/* Size of a dataset's axis 0 (frames) and, optionally, its full shape. */
herr_t dl__h5_dset_shape(hid_t d, int *rank, hsize_t *dims /* [4] */) {
  hid_t sp = H5Dget_space(d);
  if (sp < 0) return -1;
  int r = H5Sget_simple_extent_ndims(sp);
  herr_t rc = -1;
  if (r < 0 || r > 4) goto done;
  if (r > 0 && H5Sget_simple_extent_dims(sp, dims, NULL) < 0) goto done;
  *rank = r;
  rc = 0;
done:
  H5Sclose(sp);
  return rc;
}

/* Rows f0 .. f0+nf-1 (row shape rowdims, rank rrank) of a dataset along axis 0: read
 * into buf, or written from it after growing the dataset to f0+nf rows. */
static herr_t dl__h5_rows(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f0,
                          hsize_t nf, void *buf, int write) {
  herr_t rc = -1;
  hid_t fs = H5I_INVALID_HID, ms = H5I_INVALID_HID;
  hsize_t ext[4], start[4] = {0}, count[4];
  ext[0] = f0 + nf;
  start[0] = f0;
  count[0] = nf;
  for (int k = 0; k < rrank; k++) ext[k + 1] = count[k + 1] = rowdims[k];
  if (nf == 0) return 0;
  if (write && H5Dset_extent(d, ext) < 0) goto done;
  if ((fs = H5Dget_space(d)) < 0) goto done;
  if (H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0) goto done;
  if ((ms = H5Screate_simple(rrank + 1, count, NULL)) < 0) goto done;
  if ((write ? H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, buf) : H5Dread(d, mtype, ms, fs, H5P_DEFAULT, buf)) < 0)
    goto done;
  rc = 0;
done:
  dl__h5_close_id(&ms);
  dl__h5_close_id(&fs);
  return rc;
}

herr_t dl__h5_append_row(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f,
                         const void *buf) {
  return dl__h5_rows(d, mtype, rrank, rowdims, f, 1, (void *)buf, 1);
}

herr_t dl__h5_write_rows(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f0,
                         hsize_t nf, const void *buf) {
  return dl__h5_rows(d, mtype, rrank, rowdims, f0, nf, (void *)buf, 1);
}

herr_t dl__h5_read_rows(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f0,
                        hsize_t nf, void *buf) {
  return dl__h5_rows(d, mtype, rrank, rowdims, f0, nf, buf, 0);
}

/* 1: every component of the absolute path p exists; 0: one is missing (its prefix
 * copied to missing); <0: error. */
htri_t dl__h5_path_exists(hid_t file, const char *p, char *missing, size_t cap) {
  char buf[256];
  size_t len = strlen(p);
  if (len >= sizeof buf) return -1;
  for (size_t i = 1; i <= len; i++) {
    if (p[i] != '/' && p[i] != '\0') continue;
    memcpy(buf, p, i);
    buf[i] = '\0';
    htri_t r = H5Lexists(file, buf, H5P_DEFAULT);
    if (r <= 0) {
      if (r == 0 && missing) snprintf(missing, cap, "%s", buf);
      return r;
    }
  }
  return 1;
}

/* String attribute (count 0: scalar string; else an array of count strings). */
herr_t dl__h5_attr_strings(hid_t obj, const char *name, const char *const *s, size_t count) {
  herr_t rc = -1;
  size_t len = 0, nstr = count ? count : 1;
  char *buf = NULL;
  hid_t t = H5I_INVALID_HID;
  for (size_t i = 0; i < nstr; i++)
    if (strlen(s[i]) > len) len = strlen(s[i]);
  if (!(buf = calloc(nstr, len + 1))) goto done;
  for (size_t i = 0; i < nstr; i++) memcpy(buf + i * (len + 1), s[i], strlen(s[i]));
  if ((t = dl__h5_str_type(len)) < 0) goto done;
  rc = dl__h5_attr_put(obj, name, t, t, count, buf);
done:
  dl__h5_close_id(&t);
  free(buf);
  return rc;
}

/* A scalar variable-length UTF-8 string attribute (readers such as MDAnalysis compare an
 * attribute with a Python str, which h5py gives for variable-length strings only). */
herr_t dl__h5_attr_vlstring(hid_t obj, const char *name, const char *s) {
  herr_t rc = -1;
  hid_t t = H5I_INVALID_HID, sp = H5I_INVALID_HID, a = H5I_INVALID_HID;
  if ((t = H5Tcopy(H5T_C_S1)) < 0 || H5Tset_size(t, H5T_VARIABLE) < 0 ||
      H5Tset_cset(t, H5T_CSET_UTF8) < 0)
    goto done;
  if ((sp = H5Screate(H5S_SCALAR)) < 0) goto done;
  if ((a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto done;
  if (H5Awrite(a, t, &s) < 0) goto done;
  rc = 0;
done:
  dl__h5_close_id(&a);
  dl__h5_close_id(&sp);
  dl__h5_close_id(&t);
  return rc;
}

/* Thin checked wrappers, so that series.c makes no HDF5 call of its own. */
hid_t dl__h5_dset_open(hid_t loc, const char *name) { return H5Dopen2(loc, name, H5P_DEFAULT); }
hid_t dl__h5_group_open(hid_t loc, const char *name) { return H5Gopen2(loc, name, H5P_DEFAULT); }

hid_t dl__h5_group_create(hid_t loc, const char *name, int parents) {
  hid_t lcpl = H5P_DEFAULT, g = H5I_INVALID_HID;
  if (parents) {
    if ((lcpl = H5Pcreate(H5P_LINK_CREATE)) < 0) return H5I_INVALID_HID;
    if (H5Pset_create_intermediate_group(lcpl, 1) < 0) goto done;
  }
  g = H5Gcreate2(loc, name, lcpl, H5P_DEFAULT, H5P_DEFAULT);
done:
  if (parents) H5Pclose(lcpl);
  return g;
}

int dl__h5_dset_opens(hid_t loc, const char *name) {
  hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
  if (d < 0) {
    H5Eclear2(H5E_DEFAULT);
    return 0;
  }
  H5Dclose(d);
  return 1;
}

void dl__h5_clear(void) { H5Eclear2(H5E_DEFAULT); }
htri_t dl__h5_is_hdf5(const char *path) { return H5Fis_hdf5(path); }
hid_t dl__h5_file_open_plain(const char *path, unsigned flags) { return H5Fopen(path, flags, H5P_DEFAULT); }
hid_t dl__h5_file_create_new(const char *path) { return H5Fcreate(path, H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT); }
herr_t dl__h5_file_flush(hid_t file) { return H5Fflush(file, H5F_SCOPE_GLOBAL); }
herr_t dl__h5_file_size(hid_t file, hsize_t *size) { return H5Fget_filesize(file, size); }

herr_t dl__h5_file_close(hid_t *file) {
  herr_t rc = *file >= 0 ? H5Fclose(*file) : 0;
  *file = H5I_INVALID_HID;
  return rc;
}

herr_t dl__h5_read_all(hid_t d, hid_t mtype, void *buf) {
  return H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
}
herr_t dl__h5_write_all(hid_t d, hid_t mtype, const void *buf) {
  return H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
}
herr_t dl__h5_set_extent(hid_t d, const hsize_t *dims) { return H5Dset_extent(d, dims); }

hid_t dl__h5_create_growing(hid_t loc, const char *name, hid_t ftype, int rank, const hsize_t *dims,
                            const hsize_t *maxd, const hsize_t *chunk) {
  hid_t sp = H5I_INVALID_HID, dcpl = H5I_INVALID_HID, d = H5I_INVALID_HID;
  if ((sp = H5Screate_simple(rank, dims, maxd)) < 0) goto done;
  if ((dcpl = dl__h5_chunked_dcpl(rank, chunk)) < 0) goto done;
  d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
done:
  dl__h5_close_id(&dcpl);
  dl__h5_close_id(&sp);
  return d;
}

/* A fixed-length string dataset (malloc'd, NUL-terminated): the scene text. */
enum dl_status dl__h5_read_string(hid_t file, const char *path, const char *name,
                                  char **out, struct dl_error *err) {
  enum dl_status st = DL_OK;
  hid_t d = H5I_INVALID_HID, t = H5I_INVALID_HID, mt = H5I_INVALID_HID;
  char *buf = NULL;
  *out = NULL;
  if ((d = dl__h5_dset_open(file, name)) < 0) {
    st = dl__h5_fail(err, path, name, "cannot open dataset");
    goto fail;
  }
  if ((t = H5Dget_type(d)) < 0) {
    st = dl__h5_fail(err, path, name, "cannot get type");
    goto fail;
  }
  if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) != 0) {
    st = dl_error_set(err, DL_ERR_SERIES, "%s: %s: not a fixed-length string", path, name);
    goto fail;
  }
  size_t sz = H5Tget_size(t);
  if (sz == 0 || !(buf = calloc(sz + 1, 1))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: %s: cannot allocate %zu bytes", path, name, sz + 1);
    goto fail;
  }
  /* the memory type takes the file's character set: HDF5 converts no string between
   * character sets, and a 0.1.0 series labelled its UTF-8 text ASCII */
  if ((mt = dl__h5_str_type(sz - 1)) < 0 || H5Tset_cset(mt, H5Tget_cset(t)) < 0 ||
      H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
    st = dl__h5_fail(err, path, name, "cannot read");
    goto fail;
  }
  *out = buf;
  buf = NULL;
fail:
  free(buf);
  dl__h5_close_id(&mt);
  dl__h5_close_id(&t);
  dl__h5_close_id(&d);
  return st;
}
