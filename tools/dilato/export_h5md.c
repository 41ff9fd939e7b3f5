/* export_h5md.c — `dilato export --format h5md3`: frames of a snapshot series as a 3-D
 * H5MD 1.1 file that MDAnalysis opens as it is (`mda.Universe("run.h5md")`).
 *
 * MDAnalysis's H5MD reader (2.4) accepts only 3-D boxes and only the unit names of
 * molecular dynamics, so the copy differs from the series in exactly that: positions and
 * velocities get z = 0, the box is dimension 3 with edges [[L,0,0],[0,H,0],[0,0,d]] per
 * frame (H as in the series' box/edges, d the mean diameter: the slab of the LAMMPS
 * dump), and the units are written as MDAnalysis's own base units, "Angstrom" for the
 * length unit d and "ps" for the time unit τ, so that its unit conversion is the
 * identity and every number reads back as written. /parameters keeps the run
 * parameters and the scene text, and its attribute `units` says what the labels stand
 * for; unit strings are variable-length (MDAnalysis compares them with a Python str, and
 * h5py gives bytes for fixed-length ones). The particle group is named "trajectory",
 * not "grains" as in the series: MDAnalysis builds its minimal topology (a Universe
 * without a topology file) only from particles/trajectory. Besides position (and
 * velocity), particles/trajectory holds the current radius of
 * every frame (an element, like position) and the ids; observables/ holds the scalar
 * observables of the series, each an element that MDAnalysis puts in ts.data. Every
 * HDF5 call goes through src/h5.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/dilato.h"
#include "export_h5md.h"
#include "h5.h"

#define DL__X_LEN "Angstrom"      /* stands for d   */
#define DL__X_TIME "ps"           /* stands for τ   */
#define DL__X_VEL "Angstrom ps-1" /* stands for d/τ */

static const char *const dl__x_scalars[] = {"phi", "ke", "coordination", "height",
                                            "cycle", "phase", "top_bound"};
#define DL__X_NSCALARS (sizeof dl__x_scalars / sizeof dl__x_scalars[0])

/* One H5MD element being written: the group's step, time and value datasets. */
struct dl__x_elem {
  hid_t g, step, time, value;
  int rrank;          /* rank of one value row       */
  hsize_t rowdims[2]; /* its shape                   */
  hid_t mtype;        /* memory type of a value row  */
};

static void dl__x_elem_close(struct dl__x_elem *e) {
  dl__h5_close_id(&e->value);
  dl__h5_close_id(&e->time);
  dl__h5_close_id(&e->step);
  dl__h5_close_id(&e->g);
}

/* Create element `name` under loc with a value row of rrank/rowdims (file type ftype,
 * memory type mtype) and the unit attribute `unit` (NULL: none). Returns <0 on failure. */
static int dl__x_elem_create(hid_t loc, const char *name, int rrank, const hsize_t *rowdims,
                             hid_t ftype, hid_t mtype, const char *unit, struct dl__x_elem *e) {
  hsize_t dims[3] = {0}, maxd[3] = {H5S_UNLIMITED}, chunk[3] = {1024};
  e->rrank = rrank;
  e->mtype = mtype;
  for (int k = 0; k < rrank; k++) e->rowdims[k] = rowdims[k];
  if ((e->g = dl__h5_group_create(loc, name, 1)) < 0) return -1;
  if ((e->step = dl__h5_create_growing(e->g, "step", H5T_STD_I64LE, 1, dims, maxd, chunk)) < 0 ||
      (e->time = dl__h5_create_growing(e->g, "time", H5T_IEEE_F64LE, 1, dims, maxd, chunk)) < 0)
    return -1;
  if (dl__h5_attr_vlstring(e->time, "unit", DL__X_TIME) < 0) return -1;
  for (int k = 0; k < rrank; k++) dims[k + 1] = maxd[k + 1] = chunk[k + 1] = rowdims[k];
  if (rrank > 0) chunk[0] = 1; /* a frame per chunk, as the series */
  if ((e->value = dl__h5_create_growing(e->g, "value", ftype, rrank + 1, dims, maxd, chunk)) < 0)
    return -1;
  if (unit && dl__h5_attr_vlstring(e->value, "unit", unit) < 0) return -1;
  return 0;
}

static int dl__x_elem_append(struct dl__x_elem *e, hsize_t f, int64_t step, double time,
                             const void *row) {
  if (dl__h5_append_row(e->step, H5T_NATIVE_INT64, 0, NULL, f, &step) < 0 ||
      dl__h5_append_row(e->time, H5T_NATIVE_DOUBLE, 0, NULL, f, &time) < 0 ||
      dl__h5_append_row(e->value, e->mtype, e->rrank, e->rowdims, f, row) < 0)
    return -1;
  return 0;
}

/* The author of the series (its /h5md/author name), into buf; "unknown" when absent. */
static void dl__x_author(const char *series, char *buf, size_t size) {
  struct dl_error e = {0};
  snprintf(buf, size, "unknown");
  hid_t f = dl__h5_open(series, 0, &e);
  if (f < 0) return;
  if (dl__h5_attr_read_str(f, series, "/h5md/author", "name", buf, size, &e) != DL_OK)
    snprintf(buf, size, "unknown");
  dl__h5_close(f, series, &e);
}

enum dl_status dl__export_h5md(const char *out, const struct dl_series *s, long a, long b,
                               struct dl_error *err) {
  const long n = dl_series_ngrains(s), nf = dl_series_nframes(s);
  const struct dl_series_params *p = dl_series_get_params(s);
  const double *r0 = dl_series_radii(s), pi = acos(-1.0);
  enum dl_status st = DL_OK;
  struct dl__h5_quiet q;
  struct dl__x_elem pos_e, vel_e, rad_e, box_e, obs_e[DL__X_NSCALARS];
  int nobs = 0;
  struct dl__x_elem *all[4 + DL__X_NSCALARS] = {&pos_e, &vel_e, &rad_e, &box_e};
  for (size_t k = 0; k < DL__X_NSCALARS; k++) all[4 + k] = &obs_e[k];
  for (size_t k = 0; k < sizeof all / sizeof all[0]; k++)
    all[k]->g = all[k]->step = all[k]->time = all[k]->value = H5I_INVALID_HID;
  hid_t file = H5I_INVALID_HID, g = H5I_INVALID_HID, box = H5I_INVALID_HID, t = H5I_INVALID_HID;
  const char *what = "";
  double *xy = malloc(sizeof *xy * 2 * (size_t)n), *v2 = malloc(sizeof *v2 * 2 * (size_t)n);
  double *xyz = malloc(sizeof *xyz * 3 * (size_t)n), *rad = malloc(sizeof *rad * (size_t)n);
  double *scal = malloc(sizeof *scal * DL__X_NSCALARS * (size_t)(nf + 1));
  int64_t *ids = malloc(sizeof *ids * (size_t)n);
  int valid[DL__X_NSCALARS] = {0};
  if (!xy || !v2 || !xyz || !rad || !scal || !ids) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory for %ld grains", out, n);
    goto done;
  }
  for (size_t k = 0; k < DL__X_NSCALARS; k++) {
    struct dl_error e2 = {0};
    valid[k] = dl_series_read_scalar(s, dl__x_scalars[k], scal + k * (size_t)(nf + 1), &e2) == DL_OK;
  }
  if (!valid[5] || !valid[6]) {
    st = dl_series_read_scalar(s, valid[5] ? "top_bound" : "phase", scal, err);
    goto done;
  }
  const double *phase = scal + 5 * (size_t)(nf + 1), *top = scal + 6 * (size_t)(nf + 1);
  struct dl_error ve = {0};
  const int with_v = dl_series_read_velocities(s, a, v2, &ve) == DL_OK;
  char author[256];
  dl__h5_quiet(&q);
  dl__x_author(dl_series_path(s), author, sizeof author);
  if ((file = dl__h5_create(out, err)) < 0) {
    st = err->status;
    goto loud;
  }
#define X_CHK(expr, obj)                                                                       \
  do {                                                                                         \
    what = (obj);                                                                              \
    if ((expr) < 0) goto h5fail;                                                               \
  } while (0)
  /* /h5md */
  X_CHK(g = dl__h5_group_create(file, "h5md", 0), "/h5md");
  int32_t ver[2] = {1, 1};
  X_CHK(dl__h5_attr_put(g, "version", H5T_STD_I32LE, H5T_NATIVE_INT32, 2, ver), "/h5md version");
  {
    hid_t au = H5I_INVALID_HID, cr = H5I_INVALID_HID;
    const char *an = author, *cn = "dilato export --format h5md3", *cv = DILATO_VERSION;
    au = dl__h5_group_create(g, "author", 0);
    cr = dl__h5_group_create(g, "creator", 0);
    int bad = au < 0 || cr < 0 || dl__h5_attr_strings(au, "name", &an, 0) < 0 ||
              dl__h5_attr_strings(cr, "name", &cn, 0) < 0 ||
              dl__h5_attr_strings(cr, "version", &cv, 0) < 0;
    dl__h5_close_id(&au);
    dl__h5_close_id(&cr);
    X_CHK(bad ? -1 : 0, "/h5md/author, /h5md/creator");
  }
  dl__h5_close_id(&g);

  /* /particles/trajectory */
  X_CHK(g = dl__h5_group_create(file, "particles/trajectory", 1), "/particles/trajectory");
  hsize_t row3[2] = {(hsize_t)n, 3}, row1[1] = {(hsize_t)n}, box33[2] = {3, 3};
  X_CHK(dl__x_elem_create(g, "position", 2, row3, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, DL__X_LEN,
                          &pos_e), "/particles/trajectory/position");
  if (with_v) {
    X_CHK(dl__x_elem_create(g, "velocity", 2, row3, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, DL__X_VEL,
                            &vel_e), "/particles/trajectory/velocity");
  }
  X_CHK(dl__x_elem_create(g, "radius", 1, row1, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, DL__X_LEN,
                          &rad_e), "/particles/trajectory/radius");
  for (long i = 0; i < n; i++) ids[i] = i;
  X_CHK(dl__h5_write_fixed(g, "id", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, row1, ids),
        "/particles/trajectory/id");
  X_CHK(box = dl__h5_group_create(g, "box", 0), "/particles/trajectory/box");
  int32_t dim = 3;
  const char *bnd[3] = {"none", "none", "none"};
  X_CHK(dl__h5_attr_put(box, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32, 0, &dim),
        "/particles/trajectory/box dimension");
  X_CHK(dl__h5_attr_strings(box, "boundary", bnd, 3), "/particles/trajectory/box boundary");
  X_CHK(dl__x_elem_create(box, "edges", 2, box33, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, DL__X_LEN,
                          &box_e), "/particles/trajectory/box/edges");
  dl__h5_close_id(&box);
  dl__h5_close_id(&g);

  /* /observables: the scalars the series holds */
  X_CHK(g = dl__h5_group_create(file, "observables", 0), "/observables");
  for (size_t k = 0; k < DL__X_NSCALARS; k++) {
    if (!valid[k]) continue;
    X_CHK(dl__x_elem_create(g, dl__x_scalars[k], 0, NULL, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, NULL,
                            &obs_e[nobs]), dl__x_scalars[k]);
    nobs++;
  }
  dl__h5_close_id(&g);

  /* /parameters: the run's parameters, what the unit labels stand for, the scene */
  X_CHK(g = dl__h5_group_create(file, "parameters", 0), "/parameters");
  {
    const struct { const char *name; double v; } f64[] = {
        {"width", p->width}, {"dt", p->dt}, {"amplitude", p->amplitude}, {"kn", p->kn},
        {"kt", p->kt}, {"mu", p->mu}, {"eta", p->eta}, {"gravity", p->gravity},
        {"density", p->density}, {"diameter", p->diameter}, {"wall_friction", p->wall_friction},
        {"slice_height", p->slice_height}};
    for (size_t k = 0; k < sizeof f64 / sizeof f64[0]; k++)
      X_CHK(dl__h5_attr_put(g, f64[k].name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, &f64[k].v),
            f64[k].name);
    const int64_t i64[3] = {p->n, p->steps_per_cycle, p->nslices};
    const char *in[3] = {"n", "steps_per_cycle", "nslices"};
    for (int k = 0; k < 3; k++)
      X_CHK(dl__h5_attr_put(g, in[k], H5T_STD_I64LE, H5T_NATIVE_INT64, 0, &i64[k]), in[k]);
    const char *units =
        "reduced units of dilato (docs/series.md): the label Angstrom stands for the mean grain "
        "diameter d and ps for the time unit of the scene; MDAnalysis converts nothing";
    X_CHK(dl__h5_attr_strings(g, "units", &units, 0), "/parameters units");
    const char *src = dl_series_path(s);
    X_CHK(dl__h5_attr_strings(g, "source", &src, 0), "/parameters source");
    const char *text = p->scene_text ? p->scene_text : "";
    X_CHK(t = dl__h5_str_type(strlen(text)), "/parameters/scene type");
    X_CHK(dl__h5_write_fixed(g, "scene", t, t, 0, NULL, text), "/parameters/scene");
    dl__h5_close_id(&t);
  }
  dl__h5_close_id(&g);

  /* the frames */
  double H = 0.0; /* the box top: the running bound on the grain tops (as box/edges) */
  for (long k = 0; k < a; k++) H = fmax(H, top[k]);
  for (long k = a; k < b; k++) {
    H = fmax(H, top[k]);
    if ((st = dl_series_read_positions(s, k, xy, err)) != DL_OK ||
        (with_v && (st = dl_series_read_velocities(s, k, v2, err)) != DL_OK))
      goto close;
    const hsize_t f = (hsize_t)(k - a);
    const int64_t step = dl_series_frame_step(s, k);
    const double time = dl_series_frame_time(s, k);
    for (long i = 0; i < n; i++) {
      xyz[3 * i] = xy[2 * i];
      xyz[3 * i + 1] = xy[2 * i + 1];
      xyz[3 * i + 2] = 0.0;
    }
    X_CHK(dl__x_elem_append(&pos_e, f, step, time, xyz), "/particles/trajectory/position");
    if (with_v) {
      for (long i = 0; i < n; i++) {
        xyz[3 * i] = v2[2 * i];
        xyz[3 * i + 1] = v2[2 * i + 1];
        xyz[3 * i + 2] = 0.0;
      }
      X_CHK(dl__x_elem_append(&vel_e, f, step, time, xyz), "/particles/trajectory/velocity");
    }
    /* the current radius (docs/model.md §3; libm's cos: a display value, as the text exports) */
    const double sf = 1.0 + p->amplitude * 0.5 * (1.0 - cos(2.0 * pi * phase[k]));
    for (long i = 0; i < n; i++) rad[i] = r0[i] * sf;
    X_CHK(dl__x_elem_append(&rad_e, f, step, time, rad), "/particles/trajectory/radius");
    const double edges[9] = {p->width, 0, 0, 0, H, 0, 0, 0, p->diameter};
    X_CHK(dl__x_elem_append(&box_e, f, step, time, edges), "/particles/trajectory/box/edges");
    for (size_t j = 0, o = 0; j < DL__X_NSCALARS; j++) {
      if (!valid[j]) continue;
      X_CHK(dl__x_elem_append(&obs_e[o++], f, step, time, &scal[j * (size_t)(nf + 1) + k]),
            dl__x_scalars[j]);
    }
  }
  goto close;
h5fail:
  st = dl__h5_fail(err, out, what, "cannot write");
close:
  for (size_t k = 0; k < sizeof all / sizeof all[0]; k++) dl__x_elem_close(all[k]);
  dl__h5_close_id(&t);
  dl__h5_close_id(&box);
  dl__h5_close_id(&g);
  if (file >= 0) {
    struct dl_error ce = {0};
    if (dl__h5_close(file, out, &ce) != DL_OK && st == DL_OK) {
      *err = ce;
      st = ce.status;
    }
  }
loud:
  dl__h5_loud(&q);
#undef X_CHK
done:
  free(xy);
  free(v2);
  free(xyz);
  free(rad);
  free(scal);
  free(ids);
  return st;
}
