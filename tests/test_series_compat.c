/* test_series_compat.c — the series layout that outside readers load, and the reader's
 * compatibility with older series (docs/series.md):
 *   v010      tests/series/v0.1.0.h5 (written by 0.1.0: box/edges one dataset,
 *             /observables/slice_edges, ASCII-labelled strings) reads with every value
 *             exact, and a copy resumes (reopen + append) in the old layout;
 *   layout    a new series: UTF-8 strings, `unit` attributes, box/edges a time-dependent
 *             element, slice_edges under /parameters, author from the passwd entry when
 *             $USER is unset;
 *   running   a series held open for writing by another process is read from the run's
 *             copy restart/series-backup.h5, and dl_series_path says so. */
#include <hdf5.h>
#include <math.h>
#include <pwd.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dilato/series.h"
#include "dl_test.h"
#include "series/v010.h"

static char fixture[1024];

static int copy_file(const char *from, const char *to) {
  FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
  int ok = a && b;
  char buf[65536];
  size_t n;
  while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0) ok = fwrite(buf, 1, n, b) == n;
  if (a) fclose(a);
  if (b && fclose(b) != 0) ok = 0;
  return ok ? 0 : -1;
}

static void check_v010_contents(struct dl_series *s, long frames) {
  struct dl_error err = {0};
  DL_CHECK(dl_series_ngrains(s) == V010_N);
  DL_CHECK(dl_series_nframes(s) == frames);
  const struct dl_series_params *p = dl_series_get_params(s);
  DL_CHECK(p->nslices == V010_NSLICES && p->width == 4.0 && p->amplitude == 2.5e-3);
  DL_CHECK(strcmp(p->scene_text, V010_SCENE) == 0);
  const double *r = dl_series_radii(s);
  int ok = 1;
  for (long i = 0; i < V010_N; i++) ok &= r[i] == v010_radius(i);
  DL_CHECK(ok);
  double pos[2 * V010_N], vel[2 * V010_N], phi[16], syy[V010_NSLICES];
  DL_CHECK(dl_series_read_scalar(s, "phi", phi, &err) == DL_OK);
  for (long f = 0; f < V010_FRAMES && f < frames; f++) {
    DL_CHECK(dl_series_frame_step(s, f) == v010_step(f));
    DL_CHECK(dl_series_read_positions(s, f, pos, &err) == DL_OK);
    DL_CHECK(dl_series_read_velocities(s, f, vel, &err) == DL_OK);
    DL_CHECK(dl_series_read_profile(s, "stress_yy", f, syy, &err) == DL_OK);
    ok = phi[f] == v010_phi(f);
    for (long i = 0; i < V010_N; i++)
      ok &= pos[2 * i] == v010_x(f, i) && pos[2 * i + 1] == v010_y(f, i) && vel[2 * i] == v010_v(f, i);
    for (long k = 0; k < V010_NSLICES; k++) ok &= syy[k] == v010_syy(f, k);
    DL_CHECK_MSG(ok, "frame %ld differs from tests/series/v010.h", f);
  }
}

static void test_v010(void) {
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open(fixture, &s, &err) == DL_OK, "%s", err.msg);
  if (!s) return;
  check_v010_contents(s, V010_FRAMES);
  DL_CHECK(strcmp(dl_series_path(s), fixture) == 0);
  dl_series_free(s);

  /* resume a 0.1.0 series: cut to 2 frames, append one more; it keeps its own layout */
  const char *cp = "compat-v010-copy.h5";
  remove(cp);
  remove("compat-v010-copy.xdmf");
  DL_CHECK(copy_file(fixture, cp) == 0);
  struct dl_series_writer *w = NULL;
  DL_CHECK_MSG(dl_series_reopen(cp, 2, &w, &err) == DL_OK, "%s", err.msg);
  if (w) {
    double pos[2 * V010_N], vel[2 * V010_N], sl[V010_NSLICES];
    for (long i = 0; i < V010_N; i++) {
      pos[2 * i] = v010_x(2, i);
      pos[2 * i + 1] = v010_y(2, i);
      vel[2 * i] = vel[2 * i + 1] = v010_v(2, i);
    }
    for (long k = 0; k < V010_NSLICES; k++) sl[k] = v010_syy(2, k);
    struct dl_series_obs o = {.cycle = 3, .phi = v010_phi(2), .sxx = sl, .syy = sl, .sxy = sl};
    DL_CHECK_MSG(dl_series_append(w, v010_step(2), 3.0, pos, vel, &o, &err) == DL_OK, "%s", err.msg);
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  s = NULL;
  DL_CHECK_MSG(dl_series_open(cp, &s, &err) == DL_OK, "%s", err.msg);
  if (s) {
    check_v010_contents(s, 3);
    dl_series_free(s);
  }
  hid_t f = H5Fopen(cp, H5F_ACC_RDONLY, H5P_DEFAULT);
  H5O_info_t oi;
  DL_CHECK(f >= 0 && H5Oget_info_by_name(f, "/particles/grains/box/edges", &oi, H5P_DEFAULT) >= 0 &&
           oi.type == H5O_TYPE_DATASET);
  DL_CHECK(H5Lexists(f, "/parameters/slice_edges", H5P_DEFAULT) == 0);
  if (f >= 0) H5Fclose(f);
}

/* A 3-frame series of 5 grains with stress profiles, written with $USER unset. */
static void write_small(const char *path) {
  remove(path);
  char x[512];
  snprintf(x, sizeof x, "%.*s.xdmf", (int)(strlen(path) - 3), path);
  remove(x);
  struct dl_series_params p;
  memset(&p, 0, sizeof p);
  p.n = 5;
  p.width = 3.0;
  p.dt = 0.5;
  p.slice_height = 1.0;
  p.nslices = 2;
  p.scene_text = "# ΔT = 2.5e-3 (UTF-8)\n";
  double r[5] = {0.5, 0.5, 0.5, 0.5, 0.5}, pos[10], s2[2] = {1.0, 2.0};
  struct dl_series_writer *w = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_create(path, &p, r, 0, &w, &err) == DL_OK, "%s", err.msg);
  for (long f = 0; w && f < 3; f++) {
    for (int i = 0; i < 5; i++) {
      pos[2 * i] = 0.5 + 0.5 * i;
      pos[2 * i + 1] = 0.5 + (double)f;
    }
    struct dl_series_obs o = {.phi = 0.8, .sxx = s2, .syy = s2, .sxy = s2};
    DL_CHECK(dl_series_append(w, 10 * (f + 1), 5.0 * (f + 1), pos, NULL, &o, &err) == DL_OK);
  }
  if (w) DL_CHECK(dl_series_close(w, &err) == DL_OK);
}

static int read_str_attr(hid_t f, const char *obj, const char *name, char *buf, size_t cap,
                         H5T_cset_t *cset) {
  hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) return -1;
  hid_t t = H5Aget_type(a);
  *cset = H5Tget_cset(t);
  size_t sz = H5Tget_size(t);
  int rc = -1;
  if (sz < cap) {
    memset(buf, 0, cap);
    rc = H5Aread(a, t, buf) < 0 ? -1 : 0;
  }
  H5Tclose(t);
  H5Aclose(a);
  return rc;
}

static void test_layout(void) {
  const char *path = "compat-layout.h5";
  unsetenv("USER");
  write_small(path);
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  DL_CHECK(f >= 0);
  if (f < 0) return;
  char buf[256];
  H5T_cset_t cs = H5T_CSET_ERROR;
  const struct passwd *pw = getpwuid(geteuid());
  DL_CHECK(read_str_attr(f, "/h5md/author", "name", buf, sizeof buf, &cs) == 0);
  DL_CHECK_MSG(pw ? strcmp(buf, pw->pw_name) == 0 : strncmp(buf, "uid ", 4) == 0,
               "author '%s' without $USER", buf);
  DL_CHECK(strcmp(buf, "unknown") != 0 && cs == H5T_CSET_UTF8);
  /* the scene text: UTF-8 character set, bytes as given */
  hid_t d = H5Dopen2(f, "/parameters/scene", H5P_DEFAULT), t = H5Dget_type(d);
  DL_CHECK(H5Tget_cset(t) == H5T_CSET_UTF8);
  char scene[64] = "";
  DL_CHECK(H5Tget_size(t) < sizeof scene && H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, scene) >= 0);
  DL_CHECK(strcmp(scene, "# ΔT = 2.5e-3 (UTF-8)\n") == 0);
  H5Tclose(t);
  H5Dclose(d);
  /* units in the reduced units of docs/scene.md */
  static const char *const units[][2] = {
      {"/particles/grains/position/value", "d"},      {"/particles/grains/position/time", "time"},
      {"/particles/grains/radius", "d"},              {"/particles/grains/box/edges/value", "d"},
      {"/observables/ke/value", "mass d+2 time-2"},   {"/observables/height/value", "d"},
      {"/observables/stress_yy/value", "mass time-2"}, {"/parameters/slice_edges", "d"},
  };
  for (size_t k = 0; k < sizeof units / sizeof units[0]; k++) {
    int ok = read_str_attr(f, units[k][0], "unit", buf, sizeof buf, &cs) == 0;
    DL_CHECK_MSG(ok && strcmp(buf, units[k][1]) == 0, "%s unit '%s', expected '%s'", units[k][0],
                 ok ? buf : "(none)", units[k][1]);
  }
  DL_CHECK(H5Aexists_by_name(f, "/observables/phi/value", "unit", H5P_DEFAULT) == 0);
  /* box/edges: an element, value [frames][2][2] = [[L, 0], [0, running bound of the tops]] */
  double e[3][2][2];
  d = H5Dopen2(f, "/particles/grains/box/edges/value", H5P_DEFAULT);
  DL_CHECK(d >= 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e) >= 0);
  if (d >= 0) H5Dclose(d);
  double grow = 1.0; /* amplitude 0 */
  DL_CHECK(e[0][0][0] == 3.0 && e[2][0][0] == 3.0 && e[1][0][1] == 0.0 && e[1][1][0] == 0.0);
  DL_CHECK(e[0][1][1] == 0.5 + 0.5 * grow && e[2][1][1] == 2.5 + 0.5 * grow);
  DL_CHECK(H5Lexists(f, "/parameters/slice_edges", H5P_DEFAULT) > 0);
  DL_CHECK(H5Lexists(f, "/observables/slice_edges", H5P_DEFAULT) == 0);
  H5Fclose(f);
  /* and our reader reads it */
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK(dl_series_open(path, &s, &err) == DL_OK && dl_series_nframes(s) == 3);
  dl_series_free(s);
  /* a resume cuts the box/edges element like every element */
  struct dl_series_writer *w = NULL;
  DL_CHECK(dl_series_reopen(path, 2, &w, &err) == DL_OK);
  if (w) DL_CHECK(dl_series_close(w, &err) == DL_OK);
  f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  d = H5Dopen2(f, "/particles/grains/box/edges/value", H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  hsize_t dims[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(sp, dims, NULL);
  DL_CHECK(dims[0] == 2 && dims[1] == 2 && dims[2] == 2);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
}

static void test_running(void) {
  /* run/series.h5 held open for writing by a child; run/restart/series-backup.h5 its copy */
  mkdir("compat-run", 0755);
  mkdir("compat-run/restart", 0755);
  write_small("compat-run/restart/series-backup.h5");
  const char *live = "compat-run/series.h5";
  int ready[2], go[2];
  DL_CHECK(pipe(ready) == 0 && pipe(go) == 0);
  pid_t pid = fork();
  if (pid == 0) {
    struct dl_series_params p;
    memset(&p, 0, sizeof p);
    p.n = 5;
    p.width = 3.0;
    p.dt = 0.5;
    p.scene_text = "";
    double r[5] = {0.5, 0.5, 0.5, 0.5, 0.5};
    struct dl_series_writer *w = NULL;
    struct dl_error err;
    remove(live);
    remove("compat-run/series.xdmf");
    char c = dl_series_create(live, &p, r, 0, &w, &err) == DL_OK ? 'y' : 'n';
    if (write(ready[1], &c, 1) != 1) _exit(2);
    if (read(go[0], &c, 1) != 1) _exit(2);
    dl_series_close(w, &err);
    _exit(0);
  }
  char c = 0;
  DL_CHECK(read(ready[0], &c, 1) == 1 && c == 'y');
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  DL_CHECK_MSG(dl_series_open(live, &s, &err) == DL_OK, "%s", err.msg);
  if (s) {
    DL_CHECK_MSG(strcmp(dl_series_path(s), "compat-run/restart/series-backup.h5") == 0,
                 "read %s", dl_series_path(s));
    DL_CHECK(dl_series_nframes(s) == 3);
    dl_series_free(s);
  }
  c = 'x';
  DL_CHECK(write(go[1], &c, 1) == 1);
  int status = 0;
  waitpid(pid, &status, 0);
  DL_CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  /* once the writer has closed it, the series itself is read */
  s = NULL;
  DL_CHECK(dl_series_open(live, &s, &err) == DL_OK);
  if (s) {
    DL_CHECK(strcmp(dl_series_path(s), live) == 0 && dl_series_nframes(s) == 0);
    dl_series_free(s);
  }
}

int main(void) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  snprintf(fixture, sizeof fixture, "%s/tests/series/v0.1.0.h5", src ? src : "..");
  test_v010();
  test_layout();
  test_running();
  DL_TEST_MAIN_END();
}
