/* h5.h — the HDF5 helper layer of restart files (STYLE.md convention 7).
 *
 * Every HDF5 call of the checkpoint code goes through these functions: each checks every
 * id it gets, closes its handles on one cleanup path and turns a failure into an
 * enum dl_status with a message naming the file, the dataset and the problem. Arrays are
 * written chunked with shuffle + deflate + Fletcher32 and carry their own CRC32 (zlib)
 * as the attribute `crc32`; reading verifies both. HDF5's own error printing is switched
 * off while these run (dl__h5_quiet / dl__h5_loud) — the library never prints. */
#ifndef DILATO_RESTART_H5_H
#define DILATO_RESTART_H5_H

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

#endif
