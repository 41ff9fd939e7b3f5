/* series.c — the snapshot series: writer, reader and XDMF sidecar (H5MD 1.1 layout).
 *
 * Every HDF5 call goes through the library's one HDF5 module (src/h5.c). A series is
 * one HDF5 file per run holding, per frame, the positions (and optionally velocities)
 * of all grains in id order and a few observables; docs/series.md documents every
 * object. The writer appends one frame at a time to datasets that grow along an
 * unlimited frame axis (position/velocity chunked one frame per chunk, shuffle +
 * deflate); a resumed run reopens the file and cuts every per-frame dataset back to
 * the frames the checkpoint knew about, so the series has no gap and no duplicate. The
 * reader validates the layout once at open and then reads frames by index.
 *
 * Conventions: every HDF5 id and status is checked; each function has one cleanup
 * path (`goto fail`); the HDF5 error stack is silenced inside the public functions
 * (and restored after) and its innermost message is copied into struct dl_error, so
 * the library never prints. The per-frame elements come from one table (el_defs)
 * that drives create, append, reopen and read; the stored run parameters come from
 * another (param_fields) that drives write and read. */
#include "dilato/series.h"

#include "dilato/dilato.h" /* DILATO_VERSION (macro only, no link dependency) */
#include "dl_space.h"      /* full disk: room reserved before every write */

#include "h5.h" /* the HDF5 module of series and checkpoints */

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

/* The H5MD `unit` attribute of a dataset, in the reduced units of docs/scene.md (d,
 * mass, time; "d time-1" is d/time). NULL: dimensionless, no attribute. */
static herr_t set_unit(hid_t loc, const char *dset, const char *unit) {
  if (!unit) return 0;
  hid_t d = dl__h5_dset_open(loc, dset);
  if (d < 0) return -1;
  herr_t rc = dl__h5_attr_strings(d, "unit", &unit, 0);
  dl__h5_close_id(&d);
  return rc;
}


/* ------------------------------------------------------------------------------------
 * The tables: per-frame elements and stored parameters.
 * ---------------------------------------------------------------------------------- */

enum el_kind { K_VEC, K_SCALAR_D, K_SCALAR_I, K_PROFILE, K_EDGES, K_RANGE };

enum {
  EL_POS,
  EL_VEL,
  EL_PHI,
  EL_KE,
  EL_COORD,
  EL_HEIGHT,
  EL_CYCLE,
  EL_PHASE,
  EL_TOP,
  EL_SXX,
  EL_SYY,
  EL_SXY,
  EL_EDGES, /* box edge vectors per frame; 0.1.0 wrote one dataset [L, H] instead */
  /* the energy budget (output.energy_budget): present from the first frame or never */
  EL_EN_DRIVE,
  EL_EN_DAMP,
  EL_EN_TPAIRS,
  EL_EN_TWALLS,
  EL_EN_DRAG,
  EL_EN_UG,
  EL_EN_UN,
  EL_EN_UTPAIRS,
  EL_EN_UTWALLS,
  EL_EN_TDPAIRS, /* the tangential springs' part of drive: contact.kt_scaling = "reff" only */
  EL_EN_TDWALLS,
  /* the contact network (output.contacts): present from the first frame or never; the
   * per-frame (offset, count) into the flat datasets of ct_defs */
  EL_CT_RANGE,
  EL_COUNT,
  EL_BASE = EL_EDGES + 1 /* the elements before the energy budget's (the space reservations) */
};

struct el_def {
  const char *path;  /* H5MD element group                                  */
  const char *name;  /* name in the read API ("phi", "stress_xx", …)        */
  enum el_kind kind;
  const char *unit;  /* `unit` attribute of value (docs/series.md); NULL: none */
};

static const struct el_def el_defs[EL_COUNT] = {
    [EL_POS] = {"/particles/grains/position", "position", K_VEC, "d"},
    [EL_VEL] = {"/particles/grains/velocity", "velocity", K_VEC, "d time-1"},
    [EL_PHI] = {"/observables/phi", "phi", K_SCALAR_D, NULL},
    [EL_KE] = {"/observables/ke", "ke", K_SCALAR_D, "mass d+2 time-2"},
    [EL_COORD] = {"/observables/coordination", "coordination", K_SCALAR_D, NULL},
    [EL_HEIGHT] = {"/observables/height", "height", K_SCALAR_D, "d"},
    [EL_CYCLE] = {"/observables/cycle", "cycle", K_SCALAR_I, NULL},
    [EL_PHASE] = {"/observables/phase", "phase", K_SCALAR_D, NULL},
    [EL_TOP] = {"/observables/top_bound", "top_bound", K_SCALAR_D, "d"},
    [EL_SXX] = {"/observables/stress_xx", "stress_xx", K_PROFILE, "mass time-2"},
    [EL_SYY] = {"/observables/stress_yy", "stress_yy", K_PROFILE, "mass time-2"},
    [EL_SXY] = {"/observables/stress_xy", "stress_xy", K_PROFILE, "mass time-2"},
    [EL_EDGES] = {"/particles/grains/box/edges", "box_edges", K_EDGES, "d"},
#define DL__EN_UNIT "mass d+2 time-2"
    [EL_EN_DRIVE] = {"/observables/energy/drive", "energy_drive", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_DAMP] = {"/observables/energy/damping", "energy_damping", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_TPAIRS] = {"/observables/energy/tangential_pairs", "energy_tangential_pairs", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_TWALLS] = {"/observables/energy/tangential_walls", "energy_tangential_walls", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_DRAG] = {"/observables/energy/drag", "energy_drag", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_UG] = {"/observables/energy/gravity", "energy_gravity", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_UN] = {"/observables/energy/normal_springs", "energy_normal_springs", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_UTPAIRS] = {"/observables/energy/tangential_springs_pairs", "energy_tangential_springs_pairs", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_UTWALLS] = {"/observables/energy/tangential_springs_walls", "energy_tangential_springs_walls", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_TDPAIRS] = {"/observables/energy/drive_tangential_pairs", "energy_drive_tangential_pairs", K_SCALAR_D, DL__EN_UNIT},
    [EL_EN_TDWALLS] = {"/observables/energy/drive_tangential_walls", "energy_drive_tangential_walls", K_SCALAR_D, DL__EN_UNIT},
#undef DL__EN_UNIT
    [EL_CT_RANGE] = {"/contacts/range", "contact_range", K_RANGE, NULL},
};

/* The flat datasets of the contact network: one row per contact, the frames one after
 * the other (frame k: rows offset … offset+count−1 of /contacts/range/value[k]). They
 * have no step/time (a row is no frame), so they are not elements of el_defs. */
enum { CT_IJ, CT_FORCE, CT_FN, CT_FT, CT_POINT, CT_SLIDING, CT_COUNT };
enum ct_type { CT_I64, CT_F64, CT_I8 };
static const struct ct_def {
  const char *path;
  int cols;          /* 0: [M]; 2: [M][2]                                 */
  enum ct_type type;
  const char *unit;  /* `unit` attribute (docs/series.md); NULL: none      */
} ct_defs[CT_COUNT] = {
    [CT_IJ] = {"/contacts/ij", 2, CT_I64, NULL},
    [CT_FORCE] = {"/contacts/force", 2, CT_F64, "mass d time-2"},
    [CT_FN] = {"/contacts/fn", 0, CT_F64, "mass d time-2"},
    [CT_FT] = {"/contacts/ft", 0, CT_F64, "mass d time-2"},
    [CT_POINT] = {"/contacts/point", 2, CT_F64, "d"},
    [CT_SLIDING] = {"/contacts/sliding", 0, CT_I8, NULL},
};
#define CT_CHUNK 4096 /* contacts per chunk: 64 KiB of a [M][2] float64 dataset */
/* Bytes of one contact in the flat datasets (raw, before deflate). */
#define CT_ROW_BYTES (16 + 16 + 8 + 8 + 16 + 1)
static hid_t ct_ftype(int c) {
  return ct_defs[c].type == CT_I64 ? H5T_STD_I64LE : ct_defs[c].type == CT_F64 ? H5T_IEEE_F64LE : H5T_STD_I8LE;
}
static hid_t ct_mtype(int c) {
  return ct_defs[c].type == CT_I64 ? H5T_NATIVE_INT64 : ct_defs[c].type == CT_F64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT8;
}

/* Scalars readable through dl_series_read_scalar (a subset of the table). */
static int is_energy_el(int e) { return e >= EL_EN_DRIVE && e <= EL_EN_TDWALLS; }
static int is_drive_t_el(int e) { return e == EL_EN_TDPAIRS || e == EL_EN_TDWALLS; }
static int is_scalar_el(int e) { return (e >= EL_PHI && e <= EL_TOP) || is_energy_el(e); }
static int is_profile_el(int e) { return e >= EL_SXX && e <= EL_SXY; }

/* Row shape of an element's value dataset (rank returned). */
static int el_row(int e, long n, long nslices, hsize_t *row) {
  switch (el_defs[e].kind) {
  case K_VEC: row[0] = (hsize_t)n; row[1] = 2; return 2;
  case K_PROFILE: row[0] = (hsize_t)nslices; return 1;
  case K_EDGES: row[0] = row[1] = 2; return 2; /* the box matrix [[L, 0], [0, H]] */
  case K_RANGE: row[0] = 2; return 1;           /* (offset, count) */
  default: return 0;
  }
}

static int el_is_int(int e) { return el_defs[e].kind == K_SCALAR_I || el_defs[e].kind == K_RANGE; }
static hid_t el_ftype(int e) { return el_is_int(e) ? H5T_STD_I64LE : H5T_IEEE_F64LE; }
static hid_t el_mtype(int e) { return el_is_int(e) ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE; }

/* Frames per chunk: position/velocity one frame per chunk; small rows batched so a
 * chunk is about 64 KiB (at most 1024 frames) instead of a few bytes. */
static hsize_t el_chunk_frames(int e, long nslices) {
  if (el_defs[e].kind == K_VEC) return 1;
  if (el_defs[e].kind == K_PROFILE) {
    hsize_t f = 65536 / ((hsize_t)(nslices > 0 ? nslices : 1) * 8);
    return f < 1 ? 1 : f > 1024 ? 1024 : f;
  }
  return 1024;
}

/* Open handles of one element (-1 when absent). */
struct el_ids {
  hid_t step, time, value;
};

#define PF_L(f) {#f, 1, offsetof(struct dl_series_params, f)}
#define PF_D(f) {#f, 0, offsetof(struct dl_series_params, f)}
static const struct param_field {
  const char *name;
  int is_long;
  size_t off;
} param_fields[] = {
    PF_L(n),        PF_D(width),   PF_D(dt),      PF_L(steps_per_cycle), PF_D(amplitude),
    PF_D(kn),       PF_D(kt),      PF_D(mu),      PF_D(eta),             PF_D(gravity),
    PF_D(density),  PF_D(diameter), PF_D(wall_friction), PF_D(slice_height), PF_L(nslices),
};
#define NPARAM (sizeof param_fields / sizeof param_fields[0])

/* ------------------------------------------------------------------------------------
 * Shared: open + validate a series file.
 * ---------------------------------------------------------------------------------- */

/* Objects every series has; the first missing one is named in the error. */
static const char *const required_objects[] = {
    "/h5md",
    "/h5md/creator",
    "/particles/grains/position/step",
    "/particles/grains/position/time",
    "/particles/grains/position/value",
    "/particles/grains/radius",
    "/particles/grains/box/edges",
    "/parameters",
    "/parameters/scene",
};

static enum dl_status open_series_file(const char *path, unsigned flags, hid_t *out,
                                       struct dl_error *err) {
  struct stat sb;
  *out = H5I_INVALID_HID;
  if (stat(path, &sb) != 0)
    return dl_error_set(err, DL_ERR_IO, "%s: cannot open snapshot series: %s", path,
                        strerror(errno));
  if (!S_ISREG(sb.st_mode))
    return dl_error_set(err, DL_ERR_IO, "%s: cannot open snapshot series: not a regular file",
                        path);
  htri_t is = dl__h5_is_hdf5(path);
  if (is == 0)
    return dl_error_set(err, DL_ERR_SERIES,
                        "%s: not an HDF5 file (no HDF5 signature), so not a snapshot series",
                        path);
  if (is < 0) return dl__h5_fail(err, path, "file", "cannot check the HDF5 signature");
  hid_t f = dl__h5_file_open_plain(path, flags);
  if (f < 0)
    return dl__h5_fail(err, path, "file",
                   flags == H5F_ACC_RDWR ? "cannot open for appending" : "cannot open");
  hid_t g = H5I_INVALID_HID;
  enum dl_status st = DL_OK;
  for (size_t i = 0; i < sizeof required_objects / sizeof required_objects[0]; i++) {
    char missing[256] = "";
    htri_t r = dl__h5_path_exists(f, required_objects[i], missing, sizeof missing);
    if (r < 0) {
      st = dl__h5_fail(err, path, required_objects[i], "cannot check for object");
      goto fail;
    }
    if (r == 0) {
      st = dl_error_set(err, DL_ERR_SERIES,
                        "%s: not a dilato snapshot series (H5MD 1.1): missing %s", path, missing);
      goto fail;
    }
  }
  int version[2];
  if ((g = dl__h5_group_open(f, "/h5md")) < 0) {
    st = dl__h5_fail(err, path, "/h5md", "cannot open group");
    goto fail;
  }
  herr_t rc = dl__h5_attr_get(g, "version", H5T_NATIVE_INT, 2, version);
  if (rc < 0 || version[0] != 1) {
    if (rc == -1) dl__h5_clear();
    st = dl_error_set(err, DL_ERR_SERIES,
                      "%s: /h5md: attribute version is missing or not H5MD 1.x (expected [1,1])",
                      path);
    goto fail;
  }
  dl__h5_close_id(&g);
  *out = f;
  return DL_OK;
fail:
  dl__h5_close_id(&g);
  dl__h5_close_id(&f);
  return st;
}

/* Read the /parameters attributes into p (scene_text not touched). */
static enum dl_status read_params(hid_t file, const char *path, struct dl_series_params *p,
                                  struct dl_error *err) {
  hid_t g = dl__h5_group_open(file, "/parameters");
  enum dl_status st = DL_OK;
  if (g < 0) return dl__h5_fail(err, path, "/parameters", "cannot open group");
  for (size_t i = 0; i < NPARAM; i++) {
    const struct param_field *pf = &param_fields[i];
    herr_t rc;
    if (pf->is_long) {
      int64_t v;
      rc = dl__h5_attr_get(g, pf->name, H5T_NATIVE_INT64, 0, &v);
      if (rc == 0) *(long *)((char *)p + pf->off) = (long)v;
    } else {
      rc = dl__h5_attr_get(g, pf->name, H5T_NATIVE_DOUBLE, 0, (char *)p + pf->off);
    }
    if (rc < 0) {
      char d[DL__H5_DETAIL_MAX];
      st = dl_error_set(err, DL_ERR_SERIES, "%s: /parameters: attribute %s missing or unreadable (%s)",
                        path, pf->name, rc == -2 ? "not a scalar" : dl__h5_detail(d));
      goto fail;
    }
  }
fail:
  dl__h5_close_id(&g);
  return st;
}

/* Is /particles/grains/box/edges one time-independent dataset [2] (the 0.1.0 layout)
 * rather than an element? (Called with the error stack silenced.) */
static int box_edges_legacy(hid_t file) { return dl__h5_dset_opens(file, "/particles/grains/box/edges"); }

/* Open the step/time/value datasets of an element and report its frame count (the
 * smallest of the three). present: 0 if the element group does not exist. */
static enum dl_status open_element(hid_t file, const char *path, int e, long n, long nslices,
                                   struct el_ids *ids, int *present, long *frames,
                                   struct dl_error *err) {
  char name[300];
  enum dl_status st = DL_ERR_SERIES;
  const char *sub[3] = {"step", "time", "value"};
  hid_t *slot[3] = {&ids->step, &ids->time, &ids->value};
  ids->step = ids->time = ids->value = H5I_INVALID_HID;
  *present = 0;
  *frames = 0;
  htri_t r = dl__h5_path_exists(file, el_defs[e].path, NULL, 0);
  if (r < 0) return dl__h5_fail(err, path, el_defs[e].path, "cannot check for group");
  if (r == 0) return DL_OK;
  if (e == EL_EDGES && box_edges_legacy(file)) return DL_OK; /* a 0.1.0 series */
  long fmin = -1;
  for (int k = 0; k < 3; k++) {
    snprintf(name, sizeof name, "%s/%s", el_defs[e].path, sub[k]);
    if ((*slot[k] = dl__h5_dset_open(file, name)) < 0) {
      char d[DL__H5_DETAIL_MAX];
      st = dl_error_set(err, DL_ERR_SERIES, "%s: %s: missing or unreadable dataset (%s)", path, name,
                   dl__h5_detail(d));
      goto fail;
    }
    int rank;
    hsize_t dims[4], row[2];
    int rrank = k == 2 ? el_row(e, n, nslices, row) : 0;
    if (dl__h5_dset_shape(*slot[k], &rank, dims) < 0) {
      st = dl__h5_fail(err, path, name, "cannot read the shape");
      goto fail;
    }
    int ok = rank == rrank + 1;
    for (int j = 0; ok && j < rrank; j++) ok = dims[j + 1] == row[j];
    if (!ok) {
      st = dl_error_set(err, DL_ERR_SERIES, "%s: %s: wrong shape (rank %d; expected [frames]%s)", path,
                   name, rank,
                   e == EL_EDGES ? "[2][2]" : e == EL_CT_RANGE ? "[2]" : rrank == 2 ? "[N][2]"
                   : rrank == 1 ? "[nslices]" : "");
      goto fail;
    }
    if (fmin < 0 || (long)dims[0] < fmin) fmin = (long)dims[0];
  }
  *present = 1;
  *frames = fmin;
  return DL_OK;
fail:
  for (int k = 0; k < 3; k++) dl__h5_close_id(slot[k]);
  return st;
}

static void close_element(struct el_ids *ids) {
  dl__h5_close_id(&ids->step);
  dl__h5_close_id(&ids->time);
  dl__h5_close_id(&ids->value);
}

/* The end offset + count of a frame's contact range; INT64_MAX when the range is no
 * range (negative, or an end past int64: a damaged file). */
static int64_t range_end(int64_t off, int64_t cnt) {
  return off < 0 || cnt < 0 || off > INT64_MAX - cnt ? INT64_MAX : off + cnt;
}

static void close_contacts(hid_t *ids) {
  for (int c = 0; c < CT_COUNT; c++) dl__h5_close_id(&ids[c]);
}

/* Open the flat datasets of the contact network (a series with /contacts/range) into
 * ids [CT_COUNT] and check their shapes; *rows: the smallest row count among them (a
 * writer stopped in the middle of a frame leaves them of unequal length). */
static enum dl_status open_contacts(hid_t file, const char *path, hid_t *ids, int64_t *rows,
                                    struct dl_error *err) {
  enum dl_status st = DL_OK;
  int64_t m = -1;
  for (int c = 0; c < CT_COUNT; c++) ids[c] = H5I_INVALID_HID;
  for (int c = 0; c < CT_COUNT; c++) {
    const struct ct_def *d = &ct_defs[c];
    if ((ids[c] = dl__h5_dset_open(file, d->path)) < 0) {
      char det[DL__H5_DETAIL_MAX];
      st = dl_error_set(err, DL_ERR_SERIES, "%s: %s: missing or unreadable dataset (%s; the series has "
                        "/contacts/range, so it needs every contact dataset)", path, d->path,
                        dl__h5_detail(det));
      goto fail;
    }
    int rank;
    hsize_t dims[4];
    if (dl__h5_dset_shape(ids[c], &rank, dims) < 0) {
      st = dl__h5_fail(err, path, d->path, "cannot read the shape");
      goto fail;
    }
    if (rank != (d->cols ? 2 : 1) || (d->cols && dims[1] != (hsize_t)d->cols)) {
      st = dl_error_set(err, DL_ERR_SERIES, "%s: %s: wrong shape (rank %d; expected [contacts]%s)", path,
                        d->path, rank, d->cols ? "[2]" : "");
      goto fail;
    }
    if (m < 0 || (int64_t)dims[0] < m) m = (int64_t)dims[0];
  }
  *rows = m;
  return DL_OK;
fail:
  close_contacts(ids);
  return st;
}

/* Rest radii [n]; checks the shape. */
static enum dl_status read_radii(hid_t file, const char *path, long n, double **out,
                                 struct dl_error *err) {
  enum dl_status st = DL_OK;
  hid_t d = H5I_INVALID_HID;
  double *r = NULL;
  int rank;
  hsize_t dims[4];
  *out = NULL;
  if ((d = dl__h5_dset_open(file, "/particles/grains/radius")) < 0 ||
      dl__h5_dset_shape(d, &rank, dims) < 0) {
    st = dl__h5_fail(err, path, "/particles/grains/radius", "cannot open");
    goto fail;
  }
  if (rank != 1 || (long)dims[0] != n) {
    st = dl_error_set(err, DL_ERR_SERIES,
                      "%s: /particles/grains/radius: shape does not match /parameters n = %ld", path,
                      n);
    goto fail;
  }
  if (!(r = malloc(sizeof *r * (size_t)n))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: radii of %ld grains", path, n);
    goto fail;
  }
  if (dl__h5_read_all(d, H5T_NATIVE_DOUBLE, r) < 0) {
    st = dl__h5_fail(err, path, "/particles/grains/radius", "cannot read");
    goto fail;
  }
  *out = r;
  r = NULL;
fail:
  free(r);
  dl__h5_close_id(&d);
  return st;
}

/* ------------------------------------------------------------------------------------
 * Writer.
 * ---------------------------------------------------------------------------------- */

struct dl_series_writer {
  char *path;             /* the .h5 file                                        */
  char *xdmf;             /* sidecar path                                        */
  hid_t file, edges;      /* open file; /particles/grains/box/edges              */
  long n, nslices;        /* grains; slices of the stress profiles               */
  long frames, cap;       /* frames written; capacity of times                   */
  double width, amplitude, slice_height;
  double top;             /* running max of top_bound (box edges[1])             */
  int64_t last_step;      /* step of the last frame                              */
  int with_velocity;
  int stress;             /* -1 not decided yet (no frame), 0 off, 1 on          */
  int energy;             /* the energy budget's elements: as stress             */
  int contacts;           /* the contact network (/contacts): as stress          */
  hid_t ct[CT_COUNT];     /* its flat datasets (ct_defs)                         */
  int64_t ct_len;         /* rows of the flat datasets (contacts of every frame) */
  int broken;             /* a failed append left datasets of unequal length     */
  double *radius;         /* rest radii [n]                                      */
  double *times;          /* time of every frame (for the XDMF sidecar)          */
  struct el_ids el[EL_COUNT];
};

static char *dup_str(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* "<path minus .h5/.hdf5>.xdmf" */
static char *xdmf_path_of(const char *path) {
  size_t len = strlen(path), cut = len;
  if (len > 3 && strcmp(path + len - 3, ".h5") == 0) cut = len - 3;
  else if (len > 5 && strcmp(path + len - 5, ".hdf5") == 0) cut = len - 5;
  char *x = malloc(cut + 6);
  if (!x) return NULL;
  memcpy(x, path, cut);
  memcpy(x + cut, ".xdmf", 6);
  return x;
}

static void writer_free(struct dl_series_writer *w) {
  if (!w) return;
  for (int e = 0; e < EL_COUNT; e++) close_element(&w->el[e]);
  close_contacts(w->ct);
  dl__h5_close_id(&w->edges);
  dl__h5_close_id(&w->file);
  free(w->path);
  free(w->xdmf);
  free(w->radius);
  free(w->times);
  free(w);
}

static struct dl_series_writer *writer_new(const char *path) {
  struct dl_series_writer *w = calloc(1, sizeof *w);
  if (!w) return NULL;
  w->file = w->edges = H5I_INVALID_HID;
  for (int e = 0; e < EL_COUNT; e++)
    w->el[e].step = w->el[e].time = w->el[e].value = H5I_INVALID_HID;
  for (int c = 0; c < CT_COUNT; c++) w->ct[c] = H5I_INVALID_HID;
  w->path = dup_str(path);
  w->xdmf = xdmf_path_of(path);
  if (!w->path || !w->xdmf) {
    writer_free(w);
    return NULL;
  }
  return w;
}

static void xml_escaped(FILE *f, const char *s) {
  for (; *s; s++) {
    switch (*s) {
    case '&': fputs("&amp;", f); break;
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '"': fputs("&quot;", f); break;
    case '\'': fputs("&apos;", f); break;
    default: fputc(*s, f);
    }
  }
}

/* Rewrite the whole XDMF sidecar (tmp file + rename, so a reader never sees half). */
static enum dl_status write_xdmf(const struct dl_series_writer *w, struct dl_error *err) {
  size_t len = strlen(w->xdmf);
  char *tmp = malloc(len + 5);
  if (!tmp) return dl_error_set(err, DL_ERR_NOMEM, "%s: XDMF sidecar path", w->xdmf);
  memcpy(tmp, w->xdmf, len);
  memcpy(tmp + len, ".tmp", 5);
  const char *base = strrchr(w->path, '/');
  base = base ? base + 1 : w->path;
  FILE *f = fopen(tmp, "w");
  if (!f) {
    enum dl_status st = dl_error_set(err, DL_ERR_IO, "%s: cannot write XDMF sidecar: %s", tmp,
                                     strerror(errno));
    free(tmp);
    return st;
  }
  long n = w->n, nf = w->frames;
  fputs("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
        "<!-- Written by dilato next to the snapshot series; rewritten at each flush. -->\n"
        "<Xdmf Version=\"3.0\">\n <Domain>\n"
        "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
        f);
  for (long k = 0; k < nf; k++) {
    fprintf(f, "   <Grid Name=\"frame_%ld\" GridType=\"Uniform\">\n", k);
    fprintf(f, "    <Time Value=\"%.17g\"/>\n", w->times[k]);
    fprintf(f, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%ld\" "
               "NodesPerElement=\"1\"/>\n", n);
    /* frame k of position/value as an HDF5 selection in the data item itself
     * ("file:/path|start:stride:count:dataspace"), which ParaView's default reader (Xdmf3)
     * reads; it cannot read a HyperSlab item (crashed 5.11 in vtkXdmf3DataSet::CopyShape) */
    fprintf(f, "    <Geometry GeometryType=\"XY\">\n"
               "     <DataItem Dimensions=\"%ld 2\" NumberType=\"Float\" Precision=\"8\" "
               "Format=\"HDF\">", n);
    xml_escaped(f, base);
    fprintf(f, ":/particles/grains/position/value|%ld 0 0:1 1 1:1 %ld 2:%ld %ld 2</DataItem>\n"
               "    </Geometry>\n", k, n, nf, n);
    fprintf(f, "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
               "     <DataItem Dimensions=\"%ld\" NumberType=\"Float\" Precision=\"8\" "
               "Format=\"HDF\">", n);
    xml_escaped(f, base);
    fputs(":/particles/grains/radius</DataItem>\n    </Attribute>\n", f);
    fprintf(f, "    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
               "     <DataItem Dimensions=\"%ld\" NumberType=\"Int\" Precision=\"8\" "
               "Format=\"HDF\">", n);
    xml_escaped(f, base);
    fputs(":/particles/grains/id</DataItem>\n    </Attribute>\n   </Grid>\n", f);
  }
  fputs("  </Grid>\n </Domain>\n</Xdmf>\n", f);
  int bad = ferror(f) || fflush(f) != 0 || fsync(fileno(f)) != 0;
  int e1 = errno;
  if (fclose(f) != 0 && !bad) {
    bad = 1;
    e1 = errno;
  }
  if (!bad && rename(tmp, w->xdmf) != 0) {
    bad = 1;
    e1 = errno;
  }
  enum dl_status st = DL_OK;
  if (bad) {
    st = dl_error_set(err, DL_ERR_IO, "%s: cannot write XDMF sidecar: %s", w->xdmf, strerror(e1));
    remove(tmp);
  }
  free(tmp);
  return st;
}

/* Create the group and the three empty, extendible datasets of element e. */
static enum dl_status create_element(struct dl_series_writer *w, int e, struct dl_error *err) {
  enum dl_status st = DL_OK;
  const char *path = w->path;
  hid_t g = H5I_INVALID_HID;
  char name[300];
  if ((g = dl__h5_group_create(w->file, el_defs[e].path, 1)) < 0) {
    st = dl__h5_fail(err, path, el_defs[e].path, "cannot create group");
    goto fail;
  }
  for (int k = 0; k < 3; k++) {
    hsize_t dims[3] = {0, 0, 0}, maxd[3], chunk[3], row[2];
    int rrank = k == 2 ? el_row(e, w->n, w->nslices, row) : 0;
    maxd[0] = H5S_UNLIMITED;
    chunk[0] = k == 2 ? el_chunk_frames(e, w->nslices) : 1024;
    for (int j = 0; j < rrank; j++) dims[j + 1] = maxd[j + 1] = chunk[j + 1] = row[j];
    hid_t ftype = k == 0 ? H5T_STD_I64LE : k == 1 ? H5T_IEEE_F64LE : el_ftype(e);
    snprintf(name, sizeof name, "%s/%s", el_defs[e].path, k == 0 ? "step" : k == 1 ? "time" : "value");
    hid_t *slot = k == 0 ? &w->el[e].step : k == 1 ? &w->el[e].time : &w->el[e].value;
    if ((*slot = dl__h5_create_growing(w->file, name, ftype, rrank + 1, dims, maxd, chunk)) < 0) {
      st = dl__h5_fail(err, path, name, "cannot create dataset");
      goto fail;
    }
    const char *unit = k == 1 ? "time" : k == 2 ? el_defs[e].unit : NULL;
    if (set_unit(w->file, name, unit) < 0) {
      st = dl__h5_fail(err, path, name, "cannot write the unit attribute");
      goto fail;
    }
  }
fail:
  dl__h5_close_id(&g);
  return st;
}

/* The group /contacts (attribute `walls`: the names of j = −1, −2, −3), its empty flat
 * datasets and the element /contacts/range: with the first frame that has contacts. */
static enum dl_status create_contacts(struct dl_series_writer *w, struct dl_error *err) {
  enum dl_status st = DL_OK;
  static const char *const walls[3] = {"floor", "left", "right"};
  hid_t g = dl__h5_group_create(w->file, "/contacts", 0);
  if (g < 0) return dl__h5_fail(err, w->path, "/contacts", "cannot create group");
  if (dl__h5_attr_strings(g, "walls", walls, 3) < 0) {
    st = dl__h5_fail(err, w->path, "/contacts", "cannot write the attribute walls");
    goto fail;
  }
  for (int c = 0; c < CT_COUNT; c++) {
    const struct ct_def *d = &ct_defs[c];
    const int rank = d->cols ? 2 : 1;
    hsize_t dims[2] = {0, (hsize_t)d->cols}, maxd[2] = {H5S_UNLIMITED, (hsize_t)d->cols},
            chunk[2] = {CT_CHUNK, (hsize_t)d->cols};
    if ((w->ct[c] = dl__h5_create_growing(w->file, d->path, ct_ftype(c), rank, dims, maxd, chunk)) < 0) {
      st = dl__h5_fail(err, w->path, d->path, "cannot create dataset");
      goto fail;
    }
    if (set_unit(w->file, d->path, d->unit) < 0) {
      st = dl__h5_fail(err, w->path, d->path, "cannot write the unit attribute");
      goto fail;
    }
  }
  st = create_element(w, EL_CT_RANGE, err);
fail:
  dl__h5_close_id(&g);
  return st;
}

/* Is the contact list of a frame what the reader will accept: ids in range, pairs with
 * i < j, walls −1 … −3, sliding 0 or 1, sorted by (i, j) without repeats? */
static enum dl_status check_contacts(const struct dl_series_writer *w, const struct dl_series_contact *c,
                                     long m, struct dl_error *err) {
  for (long k = 0; k < m; k++) {
    const int64_t i = c[k].i, j = c[k].j;
    const int ok_ij = i >= 0 && i < w->n && ((j > i && j < w->n) || (j <= DL_CONTACT_FLOOR && j >= DL_CONTACT_RIGHT));
    if (!ok_ij || (c[k].sliding != 0 && c[k].sliding != 1))
      return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: contact %ld (i = %lld, j = %lld, sliding = %d): "
                          "i must be a grain id in [0, %ld), j a larger id or a wall (-1, -2, -3), "
                          "sliding 0 or 1", w->path, w->frames, k, (long long)i, (long long)j,
                          (int)c[k].sliding, w->n);
    if (k > 0 && (c[k - 1].i > i || (c[k - 1].i == i && c[k - 1].j >= j)))
      return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: contacts %ld and %ld ((%lld, %lld), then "
                          "(%lld, %lld)) are not sorted by (i, j), or repeat", w->path, w->frames, k - 1,
                          k, (long long)c[k - 1].i, (long long)c[k - 1].j, (long long)i, (long long)j);
  }
  return DL_OK;
}

/* Append m contacts as rows ct_len … ct_len+m−1 of the flat datasets. */
static enum dl_status write_contacts(struct dl_series_writer *w, const struct dl_series_contact *c, long m,
                                     struct dl_error *err) {
  if (m == 0) return DL_OK;
  void *buf = malloc((size_t)m * 2 * sizeof(double));
  if (!buf) return dl_error_set(err, DL_ERR_NOMEM, "%s: frame %ld: %ld contacts", w->path, w->frames, m);
  int64_t *bi = buf;
  double *bd = buf;
  int8_t *b8 = buf;
  enum dl_status st = DL_OK;
  for (int q = 0; q < CT_COUNT; q++) {
    for (long k = 0; k < m; k++) {
      switch (q) {
      case CT_IJ: bi[2 * k] = c[k].i; bi[2 * k + 1] = c[k].j; break;
      case CT_FORCE: bd[2 * k] = c[k].fx; bd[2 * k + 1] = c[k].fy; break;
      case CT_FN: bd[k] = c[k].fn; break;
      case CT_FT: bd[k] = c[k].ft; break;
      case CT_POINT: bd[2 * k] = c[k].cx; bd[2 * k + 1] = c[k].cy; break;
      case CT_SLIDING: b8[k] = (int8_t)c[k].sliding; break;
      }
    }
    const hsize_t row = (hsize_t)ct_defs[q].cols;
    if (dl__h5_write_rows(w->ct[q], ct_mtype(q), row ? 1 : 0, &row, (hsize_t)w->ct_len, (hsize_t)m, buf) < 0) {
      char what[80];
      snprintf(what, sizeof what, "cannot append the contacts of frame %ld", w->frames);
      st = dl__h5_fail(err, w->path, ct_defs[q].path, what);
      break;
    }
  }
  free(buf);
  return st;
}

/* /parameters/slice_edges [nslices+1] = k · slice_height (0.1.0 wrote it as
 * /observables/slice_edges, where H5MD readers expect only time series). */
#define SLICE_EDGES "/parameters/slice_edges"
#define SLICE_EDGES_010 "/observables/slice_edges"
static enum dl_status write_slice_edges(struct dl_series_writer *w, struct dl_error *err) {
  double *edges = malloc(sizeof *edges * (size_t)(w->nslices + 1));
  if (!edges) return dl_error_set(err, DL_ERR_NOMEM, "%s: slice edges", w->path);
  for (long k = 0; k <= w->nslices; k++) edges[k] = (double)k * w->slice_height;
  hsize_t dims = (hsize_t)(w->nslices + 1);
  enum dl_status st = DL_OK;
  if (dl__h5_write_fixed(w->file, SLICE_EDGES, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &dims, edges) < 0 ||
      set_unit(w->file, SLICE_EDGES, "d") < 0)
    st = dl__h5_fail(err, w->path, SLICE_EDGES, "cannot write");
  free(edges);
  return st;
}

/* Box edges [L, top bound] of a 0.1.0 series being resumed (one time-independent
 * dataset); a newer series stores them per frame (EL_EDGES) and has no such dataset. */
static enum dl_status write_edges(struct dl_series_writer *w, struct dl_error *err) {
  if (w->edges < 0) return DL_OK;
  double e[2] = {w->width, w->top};
  if (dl__h5_write_all(w->edges, H5T_NATIVE_DOUBLE, e) < 0)
    return dl__h5_fail(err, w->path, "/particles/grains/box/edges", "cannot write");
  return DL_OK;
}

/* The time-independent part of a new file: /h5md, box, radius, id, /parameters. */
static enum dl_status write_header(struct dl_series_writer *w, const struct dl_series_params *p,
                                   const double *radius, struct dl_error *err) {
  enum dl_status st = DL_OK;
  const char *path = w->path, *obj = "/h5md";
  hid_t g = H5I_INVALID_HID, g2 = H5I_INVALID_HID, sp = H5I_INVALID_HID;
  int64_t *ids = NULL;
  int version[2] = {1, 1}, dim = 2;
  /* author: $USER, else the passwd entry of the user running (batch jobs and containers
   * often have no $USER), else the numeric uid */
  const char *author = getenv("USER");
  char uidname[32];
  if (!author || !*author) {
    const struct passwd *pw = getpwuid(geteuid());
    if (pw && pw->pw_name && *pw->pw_name) {
      author = pw->pw_name;
    } else {
      snprintf(uidname, sizeof uidname, "uid %ld", (long)geteuid());
      author = uidname;
    }
  }
  const char *creator_name = "dilato", *creator_version = DILATO_VERSION;
  const char *boundary[2] = {"none", "none"};
#define CHK(expr, o)                                       \
  do {                                                     \
    obj = (o);                                             \
    if ((expr) < 0) {                                      \
      st = dl__h5_fail(err, path, obj, "cannot write");        \
      goto fail;                                           \
    }                                                      \
  } while (0)
  CHK(g = dl__h5_group_create(w->file, "/h5md", 0), "/h5md");
  CHK(dl__h5_attr_put(g, "version", H5T_STD_I32LE, H5T_NATIVE_INT, 2, version), "/h5md version");
  CHK(g2 = dl__h5_group_create(g, "author", 0), "/h5md/author");
  CHK(dl__h5_attr_strings(g2, "name", &author, 0), "/h5md/author name");
  dl__h5_close_id(&g2);
  CHK(g2 = dl__h5_group_create(g, "creator", 0), "/h5md/creator");
  CHK(dl__h5_attr_strings(g2, "name", &creator_name, 0), "/h5md/creator name");
  CHK(dl__h5_attr_strings(g2, "version", &creator_version, 0), "/h5md/creator version");
  dl__h5_close_id(&g2);
  dl__h5_close_id(&g);

  CHK(g = dl__h5_group_create(w->file, "/particles/grains/box", 1), "/particles/grains/box");
  CHK(dl__h5_attr_put(g, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, 0, &dim),
      "/particles/grains/box dimension");
  CHK(dl__h5_attr_strings(g, "boundary", boundary, 2), "/particles/grains/box boundary");
  dl__h5_close_id(&g); /* box/edges is an element, written with each frame (create_element) */

  hsize_t n = (hsize_t)p->n;
  CHK(dl__h5_write_fixed(w->file, "/particles/grains/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &n,
                  radius), "/particles/grains/radius");
  CHK(set_unit(w->file, "/particles/grains/radius", "d"), "/particles/grains/radius unit");
  if (!(ids = malloc(sizeof *ids * (size_t)p->n))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: grain ids", path);
    goto fail;
  }
  for (long i = 0; i < p->n; i++) ids[i] = i;
  CHK(dl__h5_write_fixed(w->file, "/particles/grains/id", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &n, ids),
      "/particles/grains/id");

  CHK(g = dl__h5_group_create(w->file, "/parameters", 0), "/parameters");
  for (size_t i = 0; i < NPARAM; i++) {
    const struct param_field *pf = &param_fields[i];
    char o[80];
    snprintf(o, sizeof o, "/parameters %s", pf->name);
    if (pf->is_long) {
      int64_t v = *(const long *)((const char *)p + pf->off);
      CHK(dl__h5_attr_put(g, pf->name, H5T_STD_I64LE, H5T_NATIVE_INT64, 0, &v), o);
    } else {
      CHK(dl__h5_attr_put(g, pf->name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0,
                     (const char *)p + pf->off), o);
    }
  }
  const char *scene = p->scene_text ? p->scene_text : "";
  hid_t st_type = H5I_INVALID_HID;
  CHK(st_type = dl__h5_str_type(strlen(scene)), "/parameters/scene");
  herr_t rc = dl__h5_write_fixed(g, "scene", st_type, st_type, 0, NULL, scene);
  dl__h5_close_id(&st_type);
  CHK(rc, "/parameters/scene");
  dl__h5_close_id(&g);
#undef CHK
fail:
  free(ids);
  dl__h5_close_id(&sp);
  dl__h5_close_id(&g2);
  dl__h5_close_id(&g);
  return st;
}

enum dl_status dl_series_create(const char *path, const struct dl_series_params *p,
                                const double *radius, int with_velocity,
                                struct dl_series_writer **out, struct dl_error *err) {
  if (out) *out = NULL;
  if (!path || !p || !radius || !out)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_create: path, params, radius and out must "
                                         "not be NULL");
  if (p->n < 1)
    return dl_error_set(err, DL_ERR_ARG, "%s: cannot create series: n = %ld grains (must be >= 1)",
                        path, p->n);
  if (p->nslices < 0)
    return dl_error_set(err, DL_ERR_ARG, "%s: cannot create series: nslices = %ld (must be >= 0)",
                        path, p->nslices);
  struct stat sb;
  if (stat(path, &sb) == 0)
    return dl_error_set(err, DL_ERR_IO,
                        "%s: snapshot series already exists; refusing to overwrite it (resume "
                        "appends with dl_series_reopen, or remove the file)", path);
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  struct dl_series_writer *w = writer_new(path);
  if (!w) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: series writer", path);
    goto fail;
  }
  w->n = p->n;
  w->nslices = p->nslices;
  w->width = p->width;
  w->amplitude = p->amplitude;
  w->slice_height = p->slice_height;
  w->with_velocity = with_velocity != 0;
  w->stress = -1;
  w->energy = -1;
  w->contacts = -1;
  if (!(w->radius = malloc(sizeof *w->radius * (size_t)p->n))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: radii", path);
    goto fail;
  }
  memcpy(w->radius, radius, sizeof *w->radius * (size_t)p->n);
  /* full disk: the header's bytes (radii, scene text, every dataset's metadata) must be
   * free before HDF5 writes any of them (dl_space.h) */
  const long long need = 8LL * p->n + (p->scene_text ? (long long)strlen(p->scene_text) : 0) +
                         4096LL * EL_BASE * 3 + 65536;
  if ((st = dl__space_check(path, need, err)) != DL_OK) goto fail;
  /* H5F_ACC_EXCL also refuses a file created between the stat() and here. */
  if ((w->file = dl__h5_file_create_new(path)) < 0) {
    st = dl__h5_fail(err, path, "file", "cannot create snapshot series");
    goto fail;
  }
  if ((st = dl__space_reserve(path, need, err)) != DL_OK) goto fail;
  if ((st = write_header(w, p, radius, err)) != DL_OK) goto fail;
  for (int e = 0; e < EL_COUNT; e++) {
    if (is_profile_el(e) || is_energy_el(e) || e == EL_CT_RANGE || (e == EL_VEL && !w->with_velocity))
      continue;
    if ((st = create_element(w, e, err)) != DL_OK) goto fail;
  }
  if (dl__h5_file_flush(w->file) < 0) {
    st = dl__h5_fail(err, path, "file", "cannot flush");
    goto fail;
  }
  if ((st = write_xdmf(w, err)) != DL_OK) goto fail;
  dl__h5_loud(&q);
  *out = w;
  return DL_OK;
fail:
  writer_free(w);
  dl__h5_loud(&q);
  return st;
}

enum dl_status dl_series_reopen(const char *path, long keep_frames, struct dl_series_writer **out,
                                struct dl_error *err) {
  if (out) *out = NULL;
  if (!path || !out)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_reopen: path and out must not be NULL");
  if (keep_frames < 0)
    return dl_error_set(err, DL_ERR_ARG, "%s: keep_frames = %ld (must be >= 0)", path,
                        keep_frames);
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  struct dl_series_params p;
  struct dl_series_writer *w = writer_new(path);
  double *tops = NULL;
  int64_t last = 0;
  memset(&p, 0, sizeof p);
  if (!w) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: series writer", path);
    goto fail;
  }
  if ((st = open_series_file(path, H5F_ACC_RDWR, &w->file, err)) != DL_OK) goto fail;
  if ((st = read_params(w->file, path, &p, err)) != DL_OK) goto fail;
  w->n = p.n;
  w->nslices = p.nslices;
  w->width = p.width;
  w->amplitude = p.amplitude;
  w->slice_height = p.slice_height;
  if ((st = read_radii(w->file, path, p.n, &w->radius, err)) != DL_OK) goto fail;
  if (box_edges_legacy(w->file) &&
      (w->edges = dl__h5_dset_open(w->file, "/particles/grains/box/edges")) < 0) {
    st = dl__h5_fail(err, path, "/particles/grains/box/edges", "cannot open");
    goto fail;
  }
  /* Every element present must hold at least keep_frames frames; then cut to it. */
  for (int e = 0; e < EL_COUNT; e++) {
    int present;
    long nf;
    if ((st = open_element(w->file, path, e, w->n, w->nslices, &w->el[e], &present, &nf, err)) !=
        DL_OK)
      goto fail;
    if (!present) {
      if (e == EL_VEL || is_profile_el(e) || is_energy_el(e) || e == EL_CT_RANGE ||
          (e == EL_EDGES && w->edges >= 0))
        continue;
      st = dl_error_set(err, DL_ERR_SERIES, "%s: not a dilato snapshot series: missing %s", path,
                        el_defs[e].path);
      goto fail;
    }
    if (e == EL_VEL) w->with_velocity = 1;
    if (is_profile_el(e)) w->stress = 1;
    if (is_energy_el(e)) w->energy = 1;
    if (e == EL_CT_RANGE) w->contacts = 1;
    if (nf < keep_frames) {
      st = dl_error_set(err, DL_ERR_SERIES,
                        "%s: cannot resume at frame %ld: the series holds only %ld complete "
                        "frames (%s); frames are missing, so appending would leave a gap — "
                        "resume from an earlier checkpoint or start a new series",
                        path, keep_frames, nf, el_defs[e].path);
      goto fail;
    }
  }
  if (w->stress != 1) w->stress = keep_frames > 0 ? 0 : -1;
  if (w->energy != 1) w->energy = keep_frames > 0 ? 0 : -1;
  if (w->contacts != 1) w->contacts = keep_frames > 0 ? 0 : -1;
  if (w->contacts == 1) {
    /* the flat datasets must hold every contact of the kept frames; cut to them */
    int64_t rows = 0, rg[2] = {0, 0};
    if ((st = open_contacts(w->file, path, w->ct, &rows, err)) != DL_OK) goto fail;
    if (keep_frames > 0 && dl__h5_read_rows(w->el[EL_CT_RANGE].value, H5T_NATIVE_INT64, 1, (const hsize_t[]){2},
                                            (hsize_t)keep_frames - 1, 1, rg) < 0) {
      st = dl__h5_fail(err, path, "/contacts/range", "cannot read the last kept frame");
      goto fail;
    }
    const int64_t end = range_end(rg[0], rg[1]);
    if (end > rows) {
      st = dl_error_set(err, DL_ERR_SERIES,
                        "%s: cannot resume at frame %ld: /contacts/range gives frame %ld the contacts "
                        "%lld … %lld, but the contact datasets hold %lld; frames are missing, so "
                        "appending would leave a gap — resume from an earlier checkpoint or start a "
                        "new series", path, keep_frames, keep_frames - 1, (long long)rg[0],
                        (long long)(rg[0] + rg[1] - 1), (long long)rows);
      goto fail;
    }
    for (int c = 0; c < CT_COUNT; c++) {
      const hsize_t ext[2] = {(hsize_t)end, (hsize_t)ct_defs[c].cols};
      if (dl__h5_set_extent(w->ct[c], ext) < 0) {
        st = dl__h5_fail(err, path, ct_defs[c].path, "cannot cut the series back to keep_frames");
        goto fail;
      }
    }
    w->ct_len = end;
  }
  for (int e = 0; e < EL_COUNT; e++) {
    if (w->el[e].value < 0) continue;
    hid_t *ds[3] = {&w->el[e].step, &w->el[e].time, &w->el[e].value};
    for (int k = 0; k < 3; k++) {
      hsize_t ext[3], row[2];
      int rrank = k == 2 ? el_row(e, w->n, w->nslices, row) : 0;
      ext[0] = (hsize_t)keep_frames;
      for (int j = 0; j < rrank; j++) ext[j + 1] = row[j];
      if (dl__h5_set_extent(*ds[k], ext) < 0) {
        st = dl__h5_fail(err, path, el_defs[e].path, "cannot cut the series back to keep_frames");
        goto fail;
      }
    }
  }
  w->frames = w->cap = keep_frames;
  if (!(w->times = malloc(sizeof *w->times * (size_t)(keep_frames + 1))) ||
      !(tops = malloc(sizeof *tops * (size_t)(keep_frames + 1)))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: %ld frame times", path, keep_frames);
    goto fail;
  }
  if (dl__h5_read_rows(w->el[EL_POS].time, H5T_NATIVE_DOUBLE, 0, NULL, 0, (hsize_t)keep_frames,
                w->times) < 0 ||
      (keep_frames > 0 && dl__h5_read_rows(w->el[EL_POS].step, H5T_NATIVE_INT64, 0, NULL,
                                    (hsize_t)keep_frames - 1, 1, &last) < 0) ||
      dl__h5_read_rows(w->el[EL_TOP].value, H5T_NATIVE_DOUBLE, 0, NULL, 0, (hsize_t)keep_frames, tops) <
          0) {
    st = dl__h5_fail(err, path, "/particles/grains/position", "cannot read the kept frames");
    goto fail;
  }
  w->last_step = last;
  w->top = 0;
  for (long k = 0; k < keep_frames; k++) w->top = fmax(w->top, tops[k]);
  if ((st = write_edges(w, err)) != DL_OK) goto fail;
  if (dl__h5_file_flush(w->file) < 0) {
    st = dl__h5_fail(err, path, "file", "cannot flush");
    goto fail;
  }
  if ((st = write_xdmf(w, err)) != DL_OK) goto fail;
  free(tops);
  free((char *)p.scene_text);
  dl__h5_loud(&q);
  *out = w;
  return DL_OK;
fail:
  free(tops);
  writer_free(w);
  dl__h5_loud(&q);
  return st;
}

enum dl_status dl_series_append(struct dl_series_writer *w, long step, double time,
                                const double *pos, const double *vel,
                                const struct dl_series_obs *obs, struct dl_error *err) {
  if (!w || !pos || !obs)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_append: writer, pos and obs must not be NULL");
  if (w->broken)
    return dl_error_set(err, DL_ERR_IO,
                        "%s: an earlier append failed and left the frame incomplete; reopen the "
                        "series with dl_series_reopen", w->path);
  if (w->with_velocity && !vel)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: series stores velocities but vel is NULL",
                        w->path, w->frames);
  if (w->frames > 0 && (int64_t)step <= w->last_step)
    return dl_error_set(err, DL_ERR_ARG,
                        "%s: frame %ld: step %ld is not after the last frame's step %lld "
                        "(steps must increase strictly)",
                        w->path, w->frames, step, (long long)w->last_step);
  int has = obs->sxx != NULL, all = obs->sxx && obs->syy && obs->sxy;
  if ((obs->sxx || obs->syy || obs->sxy) && !all)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: stress profiles sxx, syy, sxy must be all "
                                         "given or all NULL", w->path, w->frames);
  if (has && w->nslices < 1)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: stress profiles given but nslices = %ld",
                        w->path, w->frames, w->nslices);
  if (w->stress == 1 && !has)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: the series stores stress profiles, so "
                                         "every frame needs them (sxx is NULL)", w->path, w->frames);
  if (w->stress == 0 && has)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: stress profiles given, but the series "
                                         "has none from its first frame", w->path, w->frames);
  const int has_en = obs->energy != NULL;
  if (w->energy == 1 && !has_en)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: the series stores the energy budget, so "
                                         "every frame needs it (energy is NULL)", w->path, w->frames);
  if (w->energy == 0 && has_en)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: an energy budget given, but the series "
                                         "has none from its first frame", w->path, w->frames);
  if (w->energy == 1 && has_en && (w->el[EL_EN_TDPAIRS].value >= 0) != (obs->energy->has_drive_t != 0))
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: the tangential springs' drive %s, but the series "
                                         "%s it from its first frame", w->path, w->frames,
                        obs->energy->has_drive_t ? "given" : "not given", obs->energy->has_drive_t ? "has not" : "stores");
  const int has_ct = obs->contacts != NULL;
  const long nct = has_ct ? obs->ncontacts : 0;
  if (w->contacts == 1 && !has_ct)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: the series stores the contact network, so "
                                         "every frame needs it (contacts is NULL)", w->path, w->frames);
  if (w->contacts == 0 && has_ct)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: contacts given, but the series has none "
                                         "from its first frame", w->path, w->frames);
  if (nct < 0)
    return dl_error_set(err, DL_ERR_ARG, "%s: frame %ld: ncontacts = %ld (must be >= 0)", w->path,
                        w->frames, nct);
  if (has_ct) {
    enum dl_status cs = check_contacts(w, obs->contacts, nct, err);
    if (cs != DL_OK) return cs;
  }
  /* Full disk: reserve the frame's bytes first (raw data, a chunk-index share of every
   * dataset, slack) past HDF5's end of allocated space, so HDF5 never meets ENOSPC
   * half-way through a frame or at the next flush (metadata is written then, below that
   * end); when they are not there the series is left exactly as it was (dl_space.h). The
   * reservation stands until dl_series_flush or dl_series_close gives back what was not
   * used (everything is on disk then). */
  long long need = (long long)(w->with_velocity ? 4 : 2) * w->n * 8 + 3LL * w->nslices * 8 +
                   (long long)nct * CT_ROW_BYTES;
  /* + 1 kB a dataset (value, step, time) and 16 kB: measured, a frame of a 3-grain series
   * grows the file by 1.8 kB on average and 9.4 kB at most (B-tree nodes, rewritten chunks) */
  const int nel = EL_BASE + (w->energy == 1 || has_en ? EL_CT_RANGE - EL_BASE : 0) + /* budget: with it */
                  (w->contacts == 1 || has_ct ? 1 + CT_COUNT : 0);                 /* contacts: the same */
  need += need / 10 + 3LL * nel * 1024 + 16384;
  hsize_t eoa = 0;
  if (dl__h5_file_size(w->file, &eoa) < 0) eoa = 0;
  enum dl_status st = dl__space_fault_append(w->frames)
                          ? dl_error_set(err, DL_ERR_NOSPACE, "no space left on the device of %s (fault injected by "
                                         "DILATO_FAULT_SPACE)", w->path)
                          : dl__space_reserve_at(w->path, (long long)eoa, need, err);
  if (st) return st;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  if (w->frames == w->cap) {
    long cap = w->cap ? 2 * w->cap : 64;
    double *t = realloc(w->times, sizeof *t * (size_t)cap);
    if (!t) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: frame times", w->path);
      goto out;
    }
    w->times = t;
    w->cap = cap;
  }
  if (w->stress == -1) {
    if (has) {
      if (dl__h5_path_exists(w->file, SLICE_EDGES, NULL, 0) == 0 &&
          dl__h5_path_exists(w->file, SLICE_EDGES_010, NULL, 0) == 0 &&
          (st = write_slice_edges(w, err)) != DL_OK)
        goto out;
      for (int e = EL_SXX; e <= EL_SXY; e++)
        if (w->el[e].value < 0 && (st = create_element(w, e, err)) != DL_OK) goto out;
    }
    w->stress = has;
  }
  if (w->energy == -1) {
    if (has_en)
      for (int e = EL_EN_DRIVE; e <= EL_EN_TDWALLS; e++)
        if (w->el[e].value < 0 && (!is_drive_t_el(e) || obs->energy->has_drive_t) &&
            (st = create_element(w, e, err)) != DL_OK)
          goto out;
    w->energy = has_en;
  }
  if (w->contacts == -1) {
    if (has_ct && (st = create_contacts(w, err)) != DL_OK) {
      w->broken = 1; /* a part of /contacts may be there: a retry would meet it */
      goto out;
    }
    w->contacts = has_ct;
  }
  /* the frame's contacts first: its row of /contacts/range, written with the other
   * elements below, then points at rows that are there */
  const int64_t range[2] = {w->ct_len, nct};
  if (has_ct && (st = write_contacts(w, obs->contacts, nct, err)) != DL_OK) {
    w->broken = 1;
    goto out;
  }
  /* Highest possible grain top in this frame (NaN positions are skipped by fmax). */
  double top = 0, grow = 1 + fabs(w->amplitude);
  for (long i = 0; i < w->n; i++) top = fmax(top, pos[2 * i + 1] + w->radius[i] * grow);
  /* box of the frame: H5MD's edge-vector matrix [[L, 0], [0, H]], H the largest top bound
   * of every frame so far (the matrix form, legal for any box, is the one MDAnalysis
   * reads; the vector form [L, H] would be read as no box) */
  const double edges[2][2] = {{w->width, 0.0}, {0.0, fmax(w->top, top)}};
  int64_t step64 = step, cycle = obs->cycle;
  const void *vals[EL_COUNT] = {
      [EL_POS] = pos,           [EL_VEL] = vel,          [EL_PHI] = &obs->phi,
      [EL_KE] = &obs->ke,       [EL_COORD] = &obs->coordination,
      [EL_HEIGHT] = &obs->height, [EL_CYCLE] = &cycle,   [EL_PHASE] = &obs->phase,
      [EL_TOP] = &top,          [EL_SXX] = obs->sxx,     [EL_SYY] = obs->syy,
      [EL_SXY] = obs->sxy,      [EL_EDGES] = edges,
  };
  if (has_en) {
    const struct dl_series_energy *en = obs->energy;
    vals[EL_EN_DRIVE] = &en->w_drive;
    vals[EL_EN_DAMP] = &en->d_damp;
    vals[EL_EN_TPAIRS] = &en->w_t_pairs;
    vals[EL_EN_TWALLS] = &en->w_t_walls;
    vals[EL_EN_DRAG] = &en->w_drag;
    vals[EL_EN_UG] = &en->u_g;
    vals[EL_EN_UN] = &en->u_n;
    vals[EL_EN_UTPAIRS] = &en->u_t_pairs;
    vals[EL_EN_UTWALLS] = &en->u_t_walls;
    vals[EL_EN_TDPAIRS] = &en->w_drive_t_pairs;
    vals[EL_EN_TDWALLS] = &en->w_drive_t_walls;
  }
  vals[EL_CT_RANGE] = range;
  hsize_t f = (hsize_t)w->frames;
  for (int e = 0; e < EL_COUNT; e++) {
    if (w->el[e].value < 0) continue;
    hsize_t row[2];
    int rrank = el_row(e, w->n, w->nslices, row);
    if (dl__h5_append_row(w->el[e].value, el_mtype(e), rrank, row, f, vals[e]) < 0 ||
        dl__h5_append_row(w->el[e].step, H5T_NATIVE_INT64, 0, NULL, f, &step64) < 0 ||
        dl__h5_append_row(w->el[e].time, H5T_NATIVE_DOUBLE, 0, NULL, f, &time) < 0) {
      char what[80];
      snprintf(what, sizeof what, "cannot append frame %ld", w->frames);
      st = dl__h5_fail(err, w->path, el_defs[e].path, what);
      w->broken = 1;
      goto out;
    }
  }
  if (top > w->top) {
    w->top = top;
    if ((st = write_edges(w, err)) != DL_OK) goto out;
  }
  w->times[w->frames++] = time;
  w->last_step = step64;
  w->ct_len += nct;
out:
  dl__h5_loud(&q);
  return st;
}

long dl_series_writer_frames(const struct dl_series_writer *w) { return w ? w->frames : 0; }
int dl_series_writer_contacts(const struct dl_series_writer *w) { return w ? w->contacts : -1; }

enum dl_status dl_series_flush(struct dl_series_writer *w, struct dl_error *err) {
  if (!w) return dl_error_set(err, DL_ERR_ARG, "dl_series_flush: writer is NULL");
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  if (dl__h5_file_flush(w->file) < 0) {
    st = dl__h5_fail(err, w->path, "file", "cannot flush");
  } else {
    /* H5Fflush only hands the bytes to the kernel: fsync them, or a power loss after the
     * checkpoint that counts these frames can leave series.h5 without some of them (a run
     * found complete then keeps it as it is; the crash-state enumeration found such
     * states, docs/robustness.md) */
    int fd = open(w->path, O_RDONLY);
    int bad = fd < 0 || fsync(fd) != 0;
    int e = errno;
    if (fd >= 0) close(fd);
    if (bad) {
      st = dl_error_set(err, DL_ERR_IO, "%s: cannot fsync: %s", w->path, strerror(e));
    } else {
      dl__space_release(w->path); /* all on disk now: the next append reserves again */
      st = write_xdmf(w, err);
    }
  }
  dl__h5_loud(&q);
  return st;
}

enum dl_status dl_series_close(struct dl_series_writer *w, struct dl_error *err) {
  if (!w) return DL_OK;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = write_xdmf(w, err);
  for (int e = 0; e < EL_COUNT; e++) close_element(&w->el[e]);
  close_contacts(w->ct);
  dl__h5_close_id(&w->edges);
  if (dl__h5_file_close(&w->file) < 0 && st == DL_OK) st = dl__h5_fail(err, w->path, "file", "cannot close");
  w->file = H5I_INVALID_HID;
  dl__space_release(w->path); /* the reservation of the last append (dl_space.h) */
  writer_free(w);
  dl__h5_loud(&q);
  return st;
}

/* ------------------------------------------------------------------------------------
 * Reader.
 * ---------------------------------------------------------------------------------- */

struct dl_series {
  char *path;                 /* the file read (the run's copy for a running run) */
  hid_t file;
  struct dl_series_params p;  /* scene_text points to scene          */
  char *scene;
  double *radius;             /* [n]                                  */
  int64_t *steps;             /* [nframes]                            */
  double *times;              /* [nframes]                            */
  long n, nframes, nslices;
  struct el_ids el[EL_COUNT]; /* value datasets kept open for reading */
  hid_t ct[CT_COUNT];         /* the contact network's flat datasets (or invalid) */
  int64_t *ct_range;          /* [nframes][2] (offset, count), NULL without contacts */
  int64_t ct_rows;            /* rows every flat dataset holds                */
};

void dl_series_free(struct dl_series *s) {
  if (!s) return;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  for (int e = 0; e < EL_COUNT; e++) close_element(&s->el[e]);
  close_contacts(s->ct);
  dl__h5_close_id(&s->file);
  dl__h5_loud(&q);
  free(s->ct_range);
  free(s->path);
  free(s->scene);
  free(s->radius);
  free(s->steps);
  free(s->times);
  free(s);
}

/* Is path held open for writing by another process? HDF5 (1.10 and later) holds an
 * flock on a file open for writing, so a shared non-blocking lock is then refused. */
static int locked_by_writer(const char *path) {
  int fd = open(path, O_RDONLY);
  if (fd < 0) return 0;
  int locked = 0;
  if (flock(fd, LOCK_SH | LOCK_NB) != 0) locked = errno == EWOULDBLOCK || errno == EAGAIN;
  else flock(fd, LOCK_UN);
  close(fd);
  return locked;
}

/* DIR/restart/series-backup.h5 for DIR/NAME.h5: the copy `dilato run` makes of the
 * flushed series before every checkpoint (docs/series.md). When there is none next to
 * the path given, DIR is that of the file the path leads to, so that a symbolic link to
 * a running run's series (as the campaign scripts make) finds the run's copy.
 * malloc'd, or NULL. */
static char *backup_next_to(const char *p) {
  static const char tail[] = "restart/series-backup.h5";
  const char *slash = strrchr(p, '/');
  size_t dir = slash ? (size_t)(slash - p) + 1 : 0;
  char *b = malloc(dir + sizeof tail);
  if (b) {
    memcpy(b, p, dir);
    memcpy(b + dir, tail, sizeof tail);
  }
  return b;
}
static char *backup_of(const char *path) {
  char *b = backup_next_to(path);
  struct stat sb;
  if (!b || stat(b, &sb) == 0) return b;
  char *real = realpath(path, NULL);
  if (!real) return b;
  char *r = backup_next_to(real);
  free(real);
  if (!r) return b;
  free(b);
  return r;
}

const char *dl_series_path(const struct dl_series *s) { return s ? s->path : NULL; }

enum dl_status dl_series_open(const char *path, struct dl_series **out, struct dl_error *err) {
  if (out) *out = NULL;
  if (!path || !out) return dl_error_set(err, DL_ERR_ARG, "dl_series_open: path and out must not be NULL");
  /* A running run holds its series open for writing: it cannot be opened (HDF5's file
   * lock), and with the lock turned off it would be read between two writes. Read the
   * run's copy as of its last checkpoint instead, when there is one. */
  char *backup = NULL;
  struct stat sb;
  if (locked_by_writer(path) && (backup = backup_of(path)) && stat(backup, &sb) == 0 &&
      S_ISREG(sb.st_mode) && !locked_by_writer(backup)) {
    enum dl_status st = dl_series_open(backup, out, err);
    free(backup);
    return st;
  }
  free(backup);
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  struct dl_series *s = calloc(1, sizeof *s);
  if (!s || !(s->path = dup_str(path))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: series reader", path);
    if (s) {
      s->file = H5I_INVALID_HID;
      for (int e = 0; e < EL_COUNT; e++) s->el[e].step = s->el[e].time = s->el[e].value = H5I_INVALID_HID;
      for (int c = 0; c < CT_COUNT; c++) s->ct[c] = H5I_INVALID_HID;
    }
    goto fail;
  }
  s->file = H5I_INVALID_HID;
  for (int e = 0; e < EL_COUNT; e++) s->el[e].step = s->el[e].time = s->el[e].value = H5I_INVALID_HID;
  for (int c = 0; c < CT_COUNT; c++) s->ct[c] = H5I_INVALID_HID;
  if ((st = open_series_file(path, H5F_ACC_RDONLY, &s->file, err)) != DL_OK) goto fail;
  if ((st = read_params(s->file, path, &s->p, err)) != DL_OK) goto fail;
  if (s->p.n < 1 || s->p.nslices < 0) {
    st = dl_error_set(err, DL_ERR_SERIES, "%s: /parameters: n = %ld, nslices = %ld out of range",
                      path, s->p.n, s->p.nslices);
    goto fail;
  }
  s->n = s->p.n;
  s->nslices = s->p.nslices;
  if ((st = dl__h5_read_string(s->file, path, "/parameters/scene", &s->scene, err)) != DL_OK)
    goto fail;
  s->p.scene_text = s->scene;
  if ((st = read_radii(s->file, path, s->n, &s->radius, err)) != DL_OK) goto fail;
  /* Complete frames: the smallest frame count over every per-frame dataset. */
  long nframes = -1;
  for (int e = 0; e < EL_COUNT; e++) {
    int present;
    long nf;
    if ((st = open_element(s->file, path, e, s->n, s->nslices, &s->el[e], &present, &nf, err)) !=
        DL_OK)
      goto fail;
    if (present && (nframes < 0 || nf < nframes)) nframes = nf;
  }
  s->nframes = nframes < 0 ? 0 : nframes;
  if (s->el[EL_CT_RANGE].value >= 0) {
    /* the contact network: its ranges in memory; a frame whose contacts are not all in
     * the flat datasets (a writer stopped in the middle of the frame) is not complete */
    if ((st = open_contacts(s->file, path, s->ct, &s->ct_rows, err)) != DL_OK) goto fail;
    if (!(s->ct_range = malloc(sizeof *s->ct_range * 2 * (size_t)(s->nframes + 1)))) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: contact ranges of %ld frames", path, s->nframes);
      goto fail;
    }
    if (dl__h5_read_rows(s->el[EL_CT_RANGE].value, H5T_NATIVE_INT64, 1, (const hsize_t[]){2}, 0,
                         (hsize_t)s->nframes, s->ct_range) < 0) {
      st = dl__h5_fail(err, path, "/contacts/range/value", "cannot read");
      goto fail;
    }
    while (s->nframes > 0 && range_end(s->ct_range[2 * s->nframes - 2], s->ct_range[2 * s->nframes - 1]) > s->ct_rows)
      s->nframes--;
  }
  s->steps = malloc(sizeof *s->steps * (size_t)(s->nframes + 1));
  s->times = malloc(sizeof *s->times * (size_t)(s->nframes + 1));
  if (!s->steps || !s->times) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: steps and times of %ld frames", path, s->nframes);
    goto fail;
  }
  if (dl__h5_read_rows(s->el[EL_POS].step, H5T_NATIVE_INT64, 0, NULL, 0, (hsize_t)s->nframes, s->steps) <
          0 ||
      dl__h5_read_rows(s->el[EL_POS].time, H5T_NATIVE_DOUBLE, 0, NULL, 0, (hsize_t)s->nframes, s->times) <
          0) {
    st = dl__h5_fail(err, path, "/particles/grains/position/{step,time}", "cannot read");
    goto fail;
  }
  dl__h5_loud(&q);
  *out = s;
  return DL_OK;
fail:
  dl_series_free(s);
  dl__h5_loud(&q);
  return st;
}

long dl_series_nframes(const struct dl_series *s) { return s ? s->nframes : 0; }
long dl_series_ngrains(const struct dl_series *s) { return s ? s->n : 0; }
const struct dl_series_params *dl_series_get_params(const struct dl_series *s) {
  return s ? &s->p : NULL;
}
const double *dl_series_radii(const struct dl_series *s) { return s ? s->radius : NULL; }

long dl_series_frame_step(const struct dl_series *s, long frame) {
  if (!s || frame < 0 || frame >= s->nframes) return -1;
  return (long)s->steps[frame];
}

double dl_series_frame_time(const struct dl_series *s, long frame) {
  if (!s || frame < 0 || frame >= s->nframes) return NAN;
  return s->times[frame];
}

static enum dl_status check_frame(const struct dl_series *s, long frame, const void *out,
                                  const char *what, struct dl_error *err) {
  if (!s || !out) return dl_error_set(err, DL_ERR_ARG, "%s: series and out must not be NULL", what);
  if (frame < 0 || frame >= s->nframes)
    return dl_error_set(err, DL_ERR_ARG, "%s: %s: frame %ld out of range (the series has %ld "
                                         "frames: 0..%ld)", s->path, what, frame, s->nframes,
                        s->nframes - 1);
  return DL_OK;
}

static enum dl_status read_frame(const struct dl_series *s, int e, long frame, double *out,
                                 struct dl_error *err) {
  hsize_t row[2];
  int rrank = el_row(e, s->n, s->nslices, row);
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  if (dl__h5_read_rows(s->el[e].value, H5T_NATIVE_DOUBLE, rrank, row, (hsize_t)frame, 1, out) < 0) {
    char what[64];
    snprintf(what, sizeof what, "cannot read frame %ld", frame);
    st = dl__h5_fail(err, s->path, el_defs[e].path, what);
  }
  dl__h5_loud(&q);
  return st;
}

enum dl_status dl_series_read_positions(const struct dl_series *s, long frame, double *out,
                                        struct dl_error *err) {
  enum dl_status st = check_frame(s, frame, out, "positions", err);
  return st != DL_OK ? st : read_frame(s, EL_POS, frame, out, err);
}

enum dl_status dl_series_read_velocities(const struct dl_series *s, long frame, double *out,
                                         struct dl_error *err) {
  enum dl_status st = check_frame(s, frame, out, "velocities", err);
  if (st != DL_OK) return st;
  if (s->el[EL_VEL].value < 0)
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: the series stores no velocities", s->path);
  return read_frame(s, EL_VEL, frame, out, err);
}

static int find_el(const char *name, int (*pred)(int)) {
  for (int e = 0; e < EL_COUNT; e++)
    if (pred(e) && strcmp(el_defs[e].name, name) == 0) return e;
  return -1;
}

enum dl_status dl_series_read_scalar(const struct dl_series *s, const char *name, double *out,
                                     struct dl_error *err) {
  if (!s || !name || !out)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_read_scalar: series, name and out must not be NULL");
  int e = find_el(name, is_scalar_el);
  if (e < 0)
    return dl_error_set(err, DL_ERR_ARG, "%s: unknown scalar observable '%s' (known: phi, ke, "
                                         "coordination, height, cycle, phase, top_bound, and with "
                                         "an energy budget energy_drive, energy_damping, "
                                         "energy_tangential_pairs, energy_tangential_walls, "
                                         "energy_drag, energy_gravity, energy_normal_springs, "
                                         "energy_tangential_springs_pairs, "
                                         "energy_tangential_springs_walls, and with "
                                         "contact.kt_scaling = \"reff\" "
                                         "energy_drive_tangential_pairs, "
                                         "energy_drive_tangential_walls)",
                        s->path, name);
  if (s->el[e].value < 0)
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: %s not stored%s", s->path, el_defs[e].path,
                        is_drive_t_el(e) && s->el[EL_EN_DRIVE].value >= 0
                            ? " (the run's tangential springs had a constant k_t: contact.kt_scaling)"
                        : is_energy_el(e) ? " (the run had no energy budget: output.energy_budget)"
                                          : "");
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  enum dl_status st = DL_OK;
  if (dl__h5_read_rows(s->el[e].value, H5T_NATIVE_DOUBLE, 0, NULL, 0, (hsize_t)s->nframes, out) < 0)
    st = dl__h5_fail(err, s->path, el_defs[e].path, "cannot read");
  dl__h5_loud(&q);
  return st;
}

enum dl_status dl_series_read_profile(const struct dl_series *s, const char *name, long frame,
                                      double *out, struct dl_error *err) {
  if (!s || !name || !out)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_read_profile: series, name and out must not be NULL");
  int e = find_el(name, is_profile_el);
  if (e < 0)
    return dl_error_set(err, DL_ERR_ARG, "%s: unknown profile observable '%s' (known: stress_xx, "
                                         "stress_yy, stress_xy)", s->path, name);
  enum dl_status st = check_frame(s, frame, out, name, err);
  if (st != DL_OK) return st;
  if (s->el[e].value < 0)
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: %s not stored (the run asked for no stress "
                                              "profile)", s->path, el_defs[e].path);
  return read_frame(s, e, frame, out, err);
}

int dl_series_has_contacts(const struct dl_series *s) { return s && s->ct_range ? 1 : 0; }

enum dl_status dl_series_read_contacts(const struct dl_series *s, long frame,
                                       struct dl_series_contact **out, long *n,
                                       struct dl_error *err) {
  if (out) *out = NULL;
  if (n) *n = 0;
  if (!s || !out || !n)
    return dl_error_set(err, DL_ERR_ARG, "dl_series_read_contacts: series, out and n must not be NULL");
  enum dl_status st = check_frame(s, frame, out, "contacts", err);
  if (st != DL_OK) return st;
  if (!s->ct_range)
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: /contacts not stored (the run did not ask for the "
                                              "contact network: output.contacts)", s->path);
  /* frame k is rows off … off+cnt−1, right after frame k−1's */
  const int64_t off = s->ct_range[2 * frame], cnt = s->ct_range[2 * frame + 1];
  const int64_t want = frame > 0 ? range_end(s->ct_range[2 * frame - 2], s->ct_range[2 * frame - 1]) : 0;
  if (off != want || range_end(off, cnt) > s->ct_rows)
    return dl_error_set(err, DL_ERR_SERIES, "%s: /contacts/range/value: frame %ld: offset %lld, count %lld: "
                        "not the rows after frame %ld's (offset %lld expected) within the %lld rows of the "
                        "contact datasets", s->path, frame, (long long)off, (long long)cnt, frame - 1,
                        (long long)want, (long long)s->ct_rows);
  struct dl_series_contact *c = calloc((size_t)(cnt > 0 ? cnt : 1), sizeof *c); /* padding zeroed */
  void *buf = malloc((size_t)(cnt > 0 ? cnt : 1) * 2 * sizeof(double));
  if (!c || !buf) {
    free(c);
    free(buf);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: frame %ld: %lld contacts", s->path, frame, (long long)cnt);
  }
  const int64_t *bi = buf;
  const double *bd = buf;
  const int8_t *b8 = buf;
  struct dl__h5_quiet q;
  dl__h5_quiet(&q);
  for (int f = 0; f < CT_COUNT && st == DL_OK && cnt > 0; f++) {
    const hsize_t row = (hsize_t)ct_defs[f].cols;
    if (dl__h5_read_rows(s->ct[f], ct_mtype(f), row ? 1 : 0, &row, (hsize_t)off, (hsize_t)cnt, buf) < 0) {
      char what[64];
      snprintf(what, sizeof what, "cannot read the contacts of frame %ld", frame);
      st = dl__h5_fail(err, s->path, ct_defs[f].path, what);
      break;
    }
    for (int64_t k = 0; k < cnt; k++) {
      switch (f) {
      case CT_IJ: c[k].i = bi[2 * k]; c[k].j = bi[2 * k + 1]; break;
      case CT_FORCE: c[k].fx = bd[2 * k]; c[k].fy = bd[2 * k + 1]; break;
      case CT_FN: c[k].fn = bd[k]; break;
      case CT_FT: c[k].ft = bd[k]; break;
      case CT_POINT: c[k].cx = bd[2 * k]; c[k].cy = bd[2 * k + 1]; break;
      case CT_SLIDING: c[k].sliding = b8[k]; break;
      }
    }
  }
  dl__h5_loud(&q);
  for (int64_t k = 0; k < cnt && st == DL_OK; k++) {
    const int64_t i = c[k].i, j = c[k].j;
    if (!(i >= 0 && i < s->n && ((j > i && j < s->n) || (j <= DL_CONTACT_FLOOR && j >= DL_CONTACT_RIGHT))) ||
        (c[k].sliding != 0 && c[k].sliding != 1))
      st = dl_error_set(err, DL_ERR_SERIES, "%s: /contacts: frame %ld, row %lld: i = %lld, j = %lld, sliding "
                        "= %d: not a contact of %ld grains (i < j grain ids, or j = -1, -2, -3 a wall; "
                        "sliding 0 or 1)", s->path, frame, (long long)(off + k), (long long)i, (long long)j,
                        (int)c[k].sliding, s->n);
  }
  free(buf);
  if (st != DL_OK) {
    free(c);
    return st;
  }
  *out = c;
  *n = (long)cnt;
  return DL_OK;
}
