/* test_series.c — snapshot series: exact round trip, H5MD layout, chunking and filters,
 * resume by reopen (no gap, no duplicate), and the writer's argument checks.
 *
 * N = 50 grains × 7 frames of known values (tests/series/fixture.h) with velocities and
 * stress profiles are written, read back through the public reader and compared with
 * memcmp; the file is then inspected with raw HDF5 calls for the layout the header and
 * docs/series.md promise. Every HDF5 id the library opened must be closed afterwards. */
#include <hdf5.h>

#include "dl_test.h"
#include "series/fixture.h"

static int no_open_ids(void) { return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0; }

/* Compare frame f of the reader with fx_frame(f, v). */
static void check_frame(const struct dl_series *s, long f, int v, int with_vel, int with_stress) {
  struct fx_frame x;
  double buf[FX_N][2], prof[FX_NSLICES];
  struct dl_error err;
  fx_frame(&x, f, v, with_stress);
  DL_CHECK(dl_series_frame_step(s, f) == x.step);
  DL_CHECK(memcmp(&(double){dl_series_frame_time(s, f)}, &x.time, sizeof x.time) == 0);
  DL_CHECK(dl_series_read_positions(s, f, &buf[0][0], &err) == DL_OK);
  DL_CHECK_MSG(memcmp(buf, x.pos, sizeof buf) == 0, "positions of frame %ld differ", f);
  if (with_vel) {
    DL_CHECK(dl_series_read_velocities(s, f, &buf[0][0], &err) == DL_OK);
    DL_CHECK_MSG(memcmp(buf, x.vel, sizeof buf) == 0, "velocities of frame %ld differ", f);
  }
  if (with_stress) {
    const char *names[3] = {"stress_xx", "stress_yy", "stress_xy"};
    const double *want[3] = {x.sxx, x.syy, x.sxy};
    for (int k = 0; k < 3; k++) {
      DL_CHECK(dl_series_read_profile(s, names[k], f, prof, &err) == DL_OK);
      DL_CHECK_MSG(memcmp(prof, want[k], sizeof prof) == 0, "%s of frame %ld differs", names[k], f);
    }
  }
}

/* Scalars over all frames; v_of(f) gives the variant of frame f. */
static void check_scalars(const struct dl_series *s, long nf, long v_from) {
  double got[16];
  struct dl_error err;
  const char *names[6] = {"phi", "ke", "coordination", "height", "cycle", "phase"};
  for (int k = 0; k < 6; k++) {
    DL_CHECK(dl_series_read_scalar(s, names[k], got, &err) == DL_OK);
    for (long f = 0; f < nf; f++) {
      struct fx_frame x;
      fx_frame(&x, f, f >= v_from, 0);
      double want[6] = {x.obs.phi, x.obs.ke, x.obs.coordination, x.obs.height,
                        (double)x.obs.cycle, x.obs.phase};
      DL_CHECK_MSG(memcmp(&got[f], &want[k], sizeof(double)) == 0, "%s frame %ld: %.17g vs %.17g",
                   names[k], f, got[f], want[k]);
    }
  }
}

static void test_roundtrip(void) {
  const char *path = "series_roundtrip.h5";
  struct dl_error err = {0};
  fx_remove(path);
  DL_CHECK_MSG(fx_write(path, 7, 1, 1, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(no_open_ids());

  struct dl_series *s = NULL;
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  DL_CHECK(dl_series_nframes(s) == 7);
  DL_CHECK(dl_series_ngrains(s) == FX_N);
  struct dl_series_params want;
  fx_params(&want, FX_NSLICES);
  const struct dl_series_params *p = dl_series_get_params(s);
  DL_CHECK(p->n == want.n && p->steps_per_cycle == want.steps_per_cycle &&
           p->nslices == want.nslices);
  const double *wd[] = {&want.width, &want.dt, &want.amplitude, &want.kn, &want.kt, &want.mu,
                        &want.eta, &want.gravity, &want.density, &want.diameter,
                        &want.wall_friction, &want.slice_height};
  const double *gd[] = {&p->width, &p->dt, &p->amplitude, &p->kn, &p->kt, &p->mu,
                        &p->eta, &p->gravity, &p->density, &p->diameter,
                        &p->wall_friction, &p->slice_height};
  for (size_t k = 0; k < sizeof wd / sizeof wd[0]; k++)
    DL_CHECK_MSG(memcmp(wd[k], gd[k], sizeof(double)) == 0, "parameter %zu differs", k);
  DL_CHECK(p->scene_text && strcmp(p->scene_text, FX_SCENE) == 0);
  double r[FX_N];
  fx_radii(r);
  DL_CHECK(memcmp(dl_series_radii(s), r, sizeof r) == 0);
  for (long f = 0; f < 7; f++) check_frame(s, f, 0, 1, 1);
  check_scalars(s, 7, 99);

  /* Bounds. */
  double buf[FX_N][2];
  DL_CHECK(dl_series_read_positions(s, 7, &buf[0][0], &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "frame 7 out of range (the series has 7 frames: 0..6)");
  DL_CHECK_STR_CONTAINS(err.msg, path);
  DL_CHECK(dl_series_read_velocities(s, -1, &buf[0][0], &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "frame -1 out of range");
  DL_CHECK(dl_series_read_profile(s, "stress_yy", 9, &buf[0][0], &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_read_scalar(s, "temperature", &buf[0][0], &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "unknown scalar observable 'temperature'");
  DL_CHECK(dl_series_frame_step(s, 7) == -1);
  DL_CHECK(isnan(dl_series_frame_time(s, -1)));
  dl_series_free(s);
  DL_CHECK(no_open_ids());
}

/* Raw-HDF5 look at the layout: H5MD metadata, box, chunks, filters, shapes. */
static void test_layout(void) {
  const char *path = "series_roundtrip.h5";
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  DL_CHECK(f >= 0);
  if (f < 0) return;
  int version[2] = {0, 0}, dim = 0;
  hid_t a = H5Aopen_by_name(f, "/h5md", "version", H5P_DEFAULT, H5P_DEFAULT);
  DL_CHECK(a >= 0 && H5Aread(a, H5T_NATIVE_INT, version) >= 0);
  H5Aclose(a);
  DL_CHECK(version[0] == 1 && version[1] == 1);
  char name[64] = "";
  a = H5Aopen_by_name(f, "/h5md/creator", "name", H5P_DEFAULT, H5P_DEFAULT);
  hid_t t = H5Aget_type(a);
  DL_CHECK(H5Tget_class(t) == H5T_STRING && H5Tget_size(t) < sizeof name);
  DL_CHECK(H5Aread(a, t, name) >= 0 && strcmp(name, "dilato") == 0);
  H5Tclose(t);
  H5Aclose(a);
  DL_CHECK(H5Aexists_by_name(f, "/h5md/creator", "version", H5P_DEFAULT) > 0);
  DL_CHECK(H5Aexists_by_name(f, "/h5md/author", "name", H5P_DEFAULT) > 0);
  a = H5Aopen_by_name(f, "/particles/grains/box", "dimension", H5P_DEFAULT, H5P_DEFAULT);
  DL_CHECK(a >= 0 && H5Aread(a, H5T_NATIVE_INT, &dim) >= 0 && dim == 2);
  H5Aclose(a);
  char boundary[2][5] = {"", ""};
  a = H5Aopen_by_name(f, "/particles/grains/box", "boundary", H5P_DEFAULT, H5P_DEFAULT);
  t = H5Aget_type(a);
  DL_CHECK(H5Tget_size(t) == 5 && H5Aread(a, t, boundary) >= 0);
  DL_CHECK(strcmp(boundary[0], "none") == 0 && strcmp(boundary[1], "none") == 0);
  H5Tclose(t);
  H5Aclose(a);

  /* edges = [L, bound on every grain top of every frame]: the diagonal of the last
   * frame's box matrix in the time-dependent box/edges element (a single dataset [2] in
   * 0.1.0 series). */
  double edges_all[7][2][2], edges[2] = {0, 0}, wantL = 10.0 / 3.0, r[FX_N], top = 0;
  hid_t d = H5Dopen2(f, "/particles/grains/box/edges/value", H5P_DEFAULT);
  DL_CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges_all) >= 0);
  H5Dclose(d);
  edges[0] = edges_all[6][0][0];
  edges[1] = edges_all[6][1][1];
  fx_radii(r);
  for (long fr = 0; fr < 7; fr++) {
    struct fx_frame x;
    fx_frame(&x, fr, 0, 0);
    for (int i = 0; i < FX_N; i++) top = fmax(top, x.pos[i][1] + r[i]);
  }
  DL_CHECK(edges[0] == wantL);
  DL_CHECK_MSG(edges[1] >= top && edges[1] < top + 0.01, "edges[1] = %g, top = %g", edges[1], top);

  /* Per-frame datasets: shape, unlimited frames, chunks, shuffle + deflate. */
  struct {
    const char *path;
    int rank;
    hsize_t dims[3], chunk0;
  } want[] = {
      {"/particles/grains/position/value", 3, {7, FX_N, 2}, 1},
      {"/particles/grains/velocity/value", 3, {7, FX_N, 2}, 1},
      {"/particles/grains/position/step", 1, {7}, 0},
      {"/particles/grains/position/time", 1, {7}, 0},
      {"/observables/phi/value", 1, {7}, 0},
      {"/observables/cycle/value", 1, {7}, 0},
      {"/observables/stress_xy/value", 2, {7, FX_NSLICES}, 0},
      {"/observables/stress_xx/step", 1, {7}, 0},
  };
  for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
    hsize_t dims[3] = {0}, maxd[3] = {0}, chunk[3] = {0};
    d = H5Dopen2(f, want[k].path, H5P_DEFAULT);
    DL_CHECK_MSG(d >= 0, "%s missing", want[k].path);
    if (d < 0) continue;
    hid_t sp = H5Dget_space(d), pl = H5Dget_create_plist(d);
    DL_CHECK(H5Sget_simple_extent_ndims(sp) == want[k].rank);
    H5Sget_simple_extent_dims(sp, dims, maxd);
    DL_CHECK_MSG(memcmp(dims, want[k].dims, sizeof(hsize_t) * (size_t)want[k].rank) == 0,
                 "%s: dims", want[k].path);
    DL_CHECK(maxd[0] == H5S_UNLIMITED);
    DL_CHECK(H5Pget_layout(pl) == H5D_CHUNKED);
    DL_CHECK(H5Pget_chunk(pl, 3, chunk) == want[k].rank);
    if (want[k].chunk0) {
      DL_CHECK_MSG(chunk[0] == 1 && chunk[1] == FX_N && chunk[2] == 2,
                   "%s: one frame per chunk expected", want[k].path);
    }
    int shuffle = 0, deflate = -1;
    int nf = H5Pget_nfilters(pl);
    for (int i = 0; i < nf; i++) {
      unsigned flags, cd[4];
      size_t ncd = 4;
      char fname[64];
      H5Z_filter_t id = H5Pget_filter2(pl, (unsigned)i, &flags, &ncd, cd, sizeof fname, fname, NULL);
      if (id == H5Z_FILTER_SHUFFLE) shuffle = 1;
      if (id == H5Z_FILTER_DEFLATE && ncd >= 1) deflate = (int)cd[0];
    }
    DL_CHECK_MSG(shuffle && deflate == 4, "%s: shuffle %d, deflate level %d", want[k].path, shuffle,
                 deflate);
    H5Pclose(pl);
    H5Sclose(sp);
    H5Dclose(d);
  }
  /* Types: steps and cycles are 64-bit integers, values doubles. */
  d = H5Dopen2(f, "/particles/grains/position/step", H5P_DEFAULT);
  t = H5Dget_type(d);
  DL_CHECK(H5Tget_class(t) == H5T_INTEGER && H5Tget_size(t) == 8);
  H5Tclose(t);
  H5Dclose(d);
  d = H5Dopen2(f, "/observables/cycle/value", H5P_DEFAULT);
  t = H5Dget_type(d);
  DL_CHECK(H5Tget_class(t) == H5T_INTEGER && H5Tget_size(t) == 8);
  H5Tclose(t);
  H5Dclose(d);
  /* Slice edges and ids. */
  double se[FX_NSLICES + 1];
  d = H5Dopen2(f, "/parameters/slice_edges", H5P_DEFAULT); /* /observables/ in 0.1.0 */
  DL_CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, se) >= 0);
  H5Dclose(d);
  DL_CHECK(se[0] == 0 && se[FX_NSLICES] == 1.5 * FX_NSLICES);
  long long ids[FX_N];
  d = H5Dopen2(f, "/particles/grains/id", H5P_DEFAULT);
  DL_CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids) >= 0);
  H5Dclose(d);
  DL_CHECK(ids[0] == 0 && ids[FX_N - 1] == FX_N - 1);
  /* Every field of struct dl_series_params is an attribute of /parameters. */
  const char *pnames[] = {"n", "width", "dt", "steps_per_cycle", "amplitude", "kn", "kt", "mu",
                          "eta", "gravity", "density", "diameter", "wall_friction",
                          "slice_height", "nslices"};
  for (size_t k = 0; k < sizeof pnames / sizeof pnames[0]; k++)
    DL_CHECK_MSG(H5Aexists_by_name(f, "/parameters", pnames[k], H5P_DEFAULT) > 0, "%s", pnames[k]);
  DL_CHECK(H5Lexists(f, "/parameters/scene", H5P_DEFAULT) > 0);
  H5Fclose(f);
}

static void test_reopen(void) {
  const char *path = "series_reopen.h5";
  struct dl_error err = {0};
  struct dl_series_writer *w = NULL;
  fx_remove(path);
  DL_CHECK_MSG(fx_write(path, 7, 1, 1, &err) == DL_OK, "%s", err.msg);

  /* More frames than the file holds: refused, file untouched. */
  DL_CHECK(dl_series_reopen(path, 8, &w, &err) == DL_ERR_SERIES);
  DL_CHECK(w == NULL);
  DL_CHECK_STR_CONTAINS(err.msg, "cannot resume at frame 8: the series holds only 7");
  DL_CHECK_STR_CONTAINS(err.msg, "frames are missing");
  DL_CHECK(no_open_ids());
  DL_CHECK(dl_series_reopen(path, -1, &w, &err) == DL_ERR_ARG);

  /* Reopen and close without appending: exactly keep_frames frames remain. */
  DL_CHECK_MSG(dl_series_reopen(path, 6, &w, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(dl_series_close(w, &err) == DL_OK);
  struct dl_series *s6 = NULL;
  DL_CHECK(dl_series_open(path, &s6, &err) == DL_OK);
  DL_CHECK_MSG(dl_series_nframes(s6) == 6, "%ld frames after reopen(6)", dl_series_nframes(s6));
  for (long f = 0; f < 6; f++) check_frame(s6, f, 0, 1, 1);
  dl_series_free(s6);
  w = NULL;

  /* Resume after frame 3 (keep 4), append 3 frames of the second run. */
  DL_CHECK_MSG(dl_series_reopen(path, 4, &w, &err) == DL_OK, "%s", err.msg);
  if (!w) return;
  DL_CHECK(dl_series_writer_frames(w) == 4);
  struct fx_frame x;
  /* A duplicate of the last kept frame is refused. */
  fx_frame(&x, 3, 0, 1);
  DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], &x.vel[0][0], &x.obs, &err) ==
           DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "step 4000 is not after the last frame's step 4000");
  /* Stress profiles are required on every frame once the series has them. */
  fx_frame(&x, 4, 1, 0);
  DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], &x.vel[0][0], &x.obs, &err) ==
           DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "every frame needs them");
  DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], NULL, &x.obs, &err) == DL_ERR_ARG);
  for (long f = 4; f < 7; f++) {
    fx_frame(&x, f, 1, 1);
    DL_CHECK_MSG(dl_series_append(w, x.step, x.time, &x.pos[0][0], &x.vel[0][0], &x.obs, &err) ==
                     DL_OK, "%s", err.msg);
  }
  DL_CHECK(dl_series_writer_frames(w) == 7);
  DL_CHECK(dl_series_flush(w, &err) == DL_OK);
  DL_CHECK(dl_series_close(w, &err) == DL_OK);
  DL_CHECK(no_open_ids());

  struct dl_series *s = NULL;
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  DL_CHECK(dl_series_nframes(s) == 7);
  for (long f = 1; f < 7; f++) DL_CHECK(dl_series_frame_step(s, f) > dl_series_frame_step(s, f - 1));
  DL_CHECK(dl_series_frame_step(s, 3) == 4000 && dl_series_frame_step(s, 4) == 5500);
  for (long f = 0; f < 7; f++) check_frame(s, f, f >= 4, 1, 1);
  check_scalars(s, 7, 4);
  dl_series_free(s);

  /* Every per-frame dataset was cut back: no stale frame 7+ anywhere. */
  hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  const char *paths[] = {"/observables/stress_xx/value", "/observables/ke/time",
                         "/particles/grains/velocity/step", "/observables/top_bound/value"};
  for (size_t k = 0; k < 4; k++) {
    hid_t d = H5Dopen2(file, paths[k], H5P_DEFAULT), sp = H5Dget_space(d);
    hsize_t dims[3];
    H5Sget_simple_extent_dims(sp, dims, NULL);
    DL_CHECK_MSG(dims[0] == 7, "%s has %llu frames", paths[k], (unsigned long long)dims[0]);
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Fclose(file);

  /* keep_frames = 0 restarts the series from scratch in the same file. */
  DL_CHECK_MSG(dl_series_reopen(path, 0, &w, &err) == DL_OK, "%s", err.msg);
  if (w) {
    DL_CHECK(dl_series_writer_frames(w) == 0);
    fx_frame(&x, 0, 0, 1);
    DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], &x.vel[0][0], &x.obs, &err) ==
             DL_OK);
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  DL_CHECK(dl_series_open(path, &s, &err) == DL_OK);
  if (s) {
    DL_CHECK(dl_series_nframes(s) == 1);
    check_frame(s, 0, 0, 1, 1);
    dl_series_free(s);
  }
  DL_CHECK(no_open_ids());
}

/* A series without velocities or stress: those reads say "not stored". */
static void test_minimal(void) {
  const char *path = "series_minimal.h5";
  struct dl_error err = {0};
  fx_remove(path);
  DL_CHECK_MSG(fx_write(path, 3, 0, 0, &err) == DL_OK, "%s", err.msg);
  struct dl_series *s = NULL;
  DL_CHECK_MSG(dl_series_open(path, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  double buf[FX_N][2];
  DL_CHECK(dl_series_nframes(s) == 3);
  for (long f = 0; f < 3; f++) check_frame(s, f, 0, 0, 0);
  DL_CHECK(dl_series_read_velocities(s, 0, &buf[0][0], &err) == DL_ERR_NOTFOUND);
  DL_CHECK_STR_CONTAINS(err.msg, "no velocities");
  DL_CHECK(dl_series_read_profile(s, "stress_xx", 0, &buf[0][0], &err) == DL_ERR_NOTFOUND);
  DL_CHECK_STR_CONTAINS(err.msg, "/observables/stress_xx not stored");
  dl_series_free(s);

  /* A series started without stress profiles cannot get them later. */
  struct dl_series_writer *w = NULL;
  DL_CHECK(dl_series_reopen(path, 3, &w, &err) == DL_OK);
  if (w) {
    struct fx_frame x;
    fx_frame(&x, 3, 0, 1);
    DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], NULL, &x.obs, &err) == DL_ERR_ARG);
    DL_CHECK_STR_CONTAINS(err.msg, "nslices = 0");
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  DL_CHECK(no_open_ids());
}

int main(void) {
  test_roundtrip();
  test_layout();
  test_reopen();
  test_minimal();
  DL_TEST_MAIN_END();
}
