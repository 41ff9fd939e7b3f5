/* h5.h — the one HDF5 module of checkpoints and snapshot series (STYLE.md
 * convention 7; src/h5.c says what it holds).
 *
 * Checkpoint functions check every id they get, close their handles on one cleanup path
 * and turn a failure into an enum dl_status with a message naming the file, the dataset
 * and the problem. Arrays are written chunked with shuffle + deflate + Fletcher32 and
 * carry their own CRC32 (zlib) as the attribute `crc32`; reading verifies both. HDF5's
 * own error printing is switched off while these run (dl__h5_quiet / dl__h5_loud) — the
 * library never prints. */
#ifndef DILATO_H5_H
#define DILATO_H5_H

#include <hdf5.h>
#include <stddef.h>
#include <stdint.h>

#include "dilato/status.h"

/* Element types stored in checkpoints (file type is always little-endian). */
enum dl__h5_elem { DL__H5_I64 = 0, DL__H5_F64 = 1, DL__H5_U8 = 2 };
size_t dl__h5_elem_size(enum dl__h5_elem e);
const char *dl__h5_elem_name(enum dl__h5_elem e);

/* Silence HDF5's automatic error printing; restore the previous handler after. */
struct dl__h5_quiet {
  H5E_auto2_t func;
  void *data;
};
void dl__h5_quiet(struct dl__h5_quiet *q);
void dl__h5_loud(const struct dl__h5_quiet *q);

/* CRC32 (zlib) of a buffer of any length. */
uint32_t dl__h5_crc32(const void *buf, size_t nbytes);

/* Create / open a file. `path` names it in messages. Return a valid id or H5I_INVALID_HID
 * with err set. Open distinguishes "not an HDF5 file" from "truncated or damaged". */
hid_t dl__h5_create(const char *path, struct dl_error *err);
hid_t dl__h5_open(const char *path, int writable, struct dl_error *err);
enum dl_status dl__h5_close(hid_t file, const char *path, struct dl_error *err);
enum dl_status dl__h5_flush(hid_t file, const char *path, struct dl_error *err);

/* Write an array dataset of `rank` (1 or 2) and `dims`, element type e, from buf (native
 * layout, little-endian host assumed for the CRC: see SCHEMA.md), with attributes
 * crc32, units and doc. */
enum dl_status dl__h5_write_array(hid_t file, const char *path, const char *name,
                                  enum dl__h5_elem e, int rank, const hsize_t *dims,
                                  const void *buf, const char *units, const char *doc,
                                  struct dl_error *err);

/* Does the dataset exist? 1 yes, 0 no, <0 error (damaged link table). */
int dl__h5_exists(hid_t file, const char *name);

/* Read an array dataset: checks the element type is e, the rank is 1..2, the declared
 * element count against `want` (DL__H5_ANY: any count up to `max`) and the chunk shape
 * against the writer's, all *before* allocating; then reads all (Fletcher32 verified by
 * HDF5) and checks the CRC32 attribute. *buf is malloc'd (at least one byte) and owned
 * by the caller; dims[0..rank) filled, *count = element count.
 * DL_ERR_CORRUPT with "PATH: dataset 'NAME': problem" on any failure, also when missing. */
#define DL__H5_ANY ((size_t)-1)
enum dl_status dl__h5_read_array(hid_t file, const char *path, const char *name,
                                 enum dl__h5_elem e, size_t want, size_t max, int *rank,
                                 hsize_t dims[2], void **buf, size_t *count, struct dl_error *err);

/* Declared shape of a dataset without reading it: element count (rank 1 or 2). */
enum dl_status dl__h5_declared_count(hid_t file, const char *path, const char *name, size_t *count,
                                     struct dl_error *err);

/* Attributes on an object (the root group "/" or a dataset name). */
enum dl_status dl__h5_attr_write_i64(hid_t file, const char *path, const char *obj,
                                     const char *name, int64_t v, struct dl_error *err);
enum dl_status dl__h5_attr_write_f64(hid_t file, const char *path, const char *obj,
                                     const char *name, double v, struct dl_error *err);
enum dl_status dl__h5_attr_write_str(hid_t file, const char *path, const char *obj,
                                     const char *name, const char *v, struct dl_error *err);
/* Readers: return DL_ERR_NOTFOUND (message set) when the attribute is absent. */
enum dl_status dl__h5_attr_read_i64(hid_t file, const char *path, const char *obj,
                                    const char *name, int64_t *v, struct dl_error *err);
enum dl_status dl__h5_attr_read_f64(hid_t file, const char *path, const char *obj,
                                    const char *name, double *v, struct dl_error *err);
enum dl_status dl__h5_attr_read_str(hid_t file, const char *path, const char *obj,
                                    const char *name, char *v, size_t size, struct dl_error *err);

/* ---- Building blocks of the snapshot series (src/series.c) ----
 * They return a negative value on failure and leave the HDF5 error stack for the caller,
 * which turns it into a dl_error naming the file and the object (dl__h5_fail). Each
 * closes what it opened on its one cleanup path. */
#define DL__H5_DETAIL_MAX 320

/* Innermost message of the HDF5 error stack, into buf [DL__H5_DETAIL_MAX] (then clears
 * the stack). */
const char *dl__h5_detail(char *buf);
/* err = DL_ERR_HDF5 "file: object: what (HDF5: detail)". */
enum dl_status dl__h5_fail(struct dl_error *err, const char *file, const char *obj, const char *what);
/* Close any id (file, group, dataset, dataspace, datatype, attribute, property list) and
 * set it to H5I_INVALID_HID; an invalid id is left alone. */
void dl__h5_close_id(hid_t *id);

/* Fixed-length, NUL-terminated UTF-8 string type of len+1 bytes. */
hid_t dl__h5_str_type(size_t len);
/* Attribute of count values (0: scalar) of file type ftype from buf (memory type mtype). */
herr_t dl__h5_attr_put(hid_t obj, const char *name, hid_t ftype, hid_t mtype, hsize_t count,
                       const void *buf);
/* UTF-8 string attribute: count 0 a scalar string s[0], else an array of count strings. */
herr_t dl__h5_attr_strings(hid_t obj, const char *name, const char *const *s, size_t count);
/* A scalar variable-length UTF-8 string attribute (h5py reads it as str, not bytes). */
herr_t dl__h5_attr_vlstring(hid_t obj, const char *name, const char *s);
/* Read a numeric attribute of exactly count values (0: scalar); -2: another shape. */
herr_t dl__h5_attr_get(hid_t obj, const char *name, hid_t mtype, hsize_t count, void *buf);

/* Dataset creation list: chunk shape `chunk`, shuffle + deflate. */
hid_t dl__h5_chunked_dcpl(int rank, const hsize_t *chunk);
/* A contiguous dataset of rank (0: scalar) and dims, written whole from buf. */
herr_t dl__h5_write_fixed(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                          const hsize_t *dims, const void *buf);
/* Rank (at most 4) and shape of a dataset. */
herr_t dl__h5_dset_shape(hid_t d, int *rank, hsize_t *dims /* [4] */);
/* Write row f (row shape rowdims of rank rrank) of a dataset growing along axis 0. */
herr_t dl__h5_append_row(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f,
                         const void *buf);
/* Write rows f0 .. f0+nf-1 of such a dataset from buf (grown to f0+nf rows first). */
herr_t dl__h5_write_rows(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f0,
                         hsize_t nf, const void *buf);
/* Read rows f0 .. f0+nf-1 of such a dataset into buf. */
herr_t dl__h5_read_rows(hid_t d, hid_t mtype, int rrank, const hsize_t *rowdims, hsize_t f0,
                        hsize_t nf, void *buf);
/* 1: every component of the absolute path p exists; 0: one is missing (its prefix copied
 * to missing); <0: error. */
htri_t dl__h5_path_exists(hid_t file, const char *p, char *missing, size_t cap);

/* Thin wrappers of single HDF5 calls (default property lists), so that series.c calls
 * only this module; each returns what the HDF5 call returns. */
hid_t dl__h5_dset_open(hid_t loc, const char *name);
hid_t dl__h5_group_open(hid_t loc, const char *name);
/* A group; parents: create missing intermediate groups too. */
hid_t dl__h5_group_create(hid_t loc, const char *name, int parents);
/* 1 when dataset name opens (it is then closed again), else 0 (error stack cleared). */
int dl__h5_dset_opens(hid_t loc, const char *name);
void dl__h5_clear(void); /* clear the HDF5 error stack */
htri_t dl__h5_is_hdf5(const char *path);
hid_t dl__h5_file_open_plain(const char *path, unsigned flags);
hid_t dl__h5_file_create_new(const char *path); /* fails when path exists */
herr_t dl__h5_file_flush(hid_t file);
herr_t dl__h5_file_size(hid_t file, hsize_t *size);
herr_t dl__h5_file_close(hid_t *file); /* *file = H5I_INVALID_HID after */
herr_t dl__h5_read_all(hid_t d, hid_t mtype, void *buf);
herr_t dl__h5_write_all(hid_t d, hid_t mtype, const void *buf);
herr_t dl__h5_set_extent(hid_t d, const hsize_t *dims);
/* An empty dataset of rank and dims that may grow to maxd, chunked `chunk`, shuffle +
 * deflate (dl__h5_chunked_dcpl). */
hid_t dl__h5_create_growing(hid_t loc, const char *name, hid_t ftype, int rank, const hsize_t *dims,
                            const hsize_t *maxd, const hsize_t *chunk);
/* A fixed-length string dataset, read whole into *out (malloc'd, NUL-terminated) with the
 * file's own character set; DL_ERR_SERIES when it is no fixed-length string. */
enum dl_status dl__h5_read_string(hid_t file, const char *path, const char *name, char **out,
                                  struct dl_error *err);

#endif
