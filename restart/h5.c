/* h5.c — the HDF5 helper layer of restart files: file open/create/close, checksummed
 * array datasets and scalar attributes.
 *
 * This file owns every HDF5 call the checkpoint code makes. Each function checks every
 * id, releases its handles on one cleanup path (`fail:`) and reports problems as
 * "PATH: dataset 'NAME': problem". Arrays are chunked (needed by the filters), shuffled,
 * deflated and Fletcher32-checksummed by HDF5, and carry a CRC32 (zlib) of their raw
 * little-endian bytes in the attribute `crc32`, so a damaged file is caught either by
 * HDF5 while decoding a chunk or by the CRC afterwards. */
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
  if (fapl >= 0) H5Pclose(fapl);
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
    if (fapl >= 0) H5Pclose(fapl);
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
  if ((o = dl__obj_open(file, obj)) < 0) goto fail;
  if ((sp = H5Screate(H5S_SCALAR)) < 0) goto fail;
  htri_t ex = H5Aexists(o, name);
  if (ex < 0) goto fail;
  if (ex > 0 && H5Adelete(o, name) < 0) goto fail;
  if ((a = H5Acreate2(o, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT)) < 0) goto fail;
  if (H5Awrite(a, mtype, v) < 0) goto fail;
  H5Aclose(a);
  H5Sclose(sp);
  H5Oclose(o);
  return DL_OK;
fail:
  if (a >= 0) H5Aclose(a);
  if (sp >= 0) H5Sclose(sp);
  if (o >= 0) H5Oclose(o);
  return dl_error_set(err, DL_ERR_HDF5, "%s: %s: cannot write attribute '%s'", path, obj, name);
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
    if (t >= 0) H5Tclose(t);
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
  if ((t = H5Aget_type(a)) < 0 || H5Tget_class(t) != cls) goto bad;
  if ((sp = H5Aget_space(a)) < 0 || H5Sget_simple_extent_npoints(sp) != 1) goto bad;
  if (H5Aread(a, mtype, v) < 0) goto bad;
  H5Sclose(sp);
  H5Tclose(t);
  H5Aclose(a);
  H5Oclose(o);
  return DL_OK;
bad:
  if (sp >= 0) H5Sclose(sp);
  if (t >= 0) H5Tclose(t);
  H5Aclose(a);
  H5Oclose(o);
  return dl_error_set(err, DL_ERR_CORRUPT, "%s: %s: attribute '%s' has the wrong type or shape",
                      path, obj, name);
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
  if (mt >= 0) H5Tclose(mt);
  if (t >= 0) H5Tclose(t);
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
  H5Dclose(d);
  d = H5I_INVALID_HID;
  H5Pclose(dcpl);
  dcpl = H5I_INVALID_HID;
  H5Sclose(sp);
  sp = H5I_INVALID_HID;
  enum dl_status st;
  int64_t crc = (int64_t)dl__h5_crc32(buf, count * dl__h5_elem_size(e));
  if ((st = dl__h5_attr_write_i64(file, path, name, "crc32", crc, err))) return st;
  if ((st = dl__h5_attr_write_str(file, path, name, "units", units ? units : "", err))) return st;
  if ((st = dl__h5_attr_write_str(file, path, name, "doc", doc ? doc : "", err))) return st;
  return DL_OK;
fail:
  if (d >= 0) H5Dclose(d);
  if (dcpl >= 0) H5Pclose(dcpl);
  if (sp >= 0) H5Sclose(sp);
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
  H5Pclose(dcpl);
  dcpl = H5I_INVALID_HID;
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
  H5Sclose(sp);
  sp = H5I_INVALID_HID;
  H5Tclose(t);
  t = H5I_INVALID_HID;
  H5Dclose(d);
  d = H5I_INVALID_HID;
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
  if (dcpl >= 0) H5Pclose(dcpl);
  if (sp >= 0) H5Sclose(sp);
  if (t >= 0) H5Tclose(t);
  if (d >= 0) H5Dclose(d);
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
  if (sp >= 0) H5Sclose(sp);
  if (d >= 0) H5Dclose(d);
  if (r < 1 || r > 2 || dd[0] > ((hsize_t)1 << 40) || dd[1] > 64)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s' has a damaged dataspace", path, name);
  *count = (size_t)dd[0] * (size_t)(r == 2 ? dd[1] : 1);
  return DL_OK;
}
