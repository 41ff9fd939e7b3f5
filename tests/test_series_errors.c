/* test_series_errors.c — the snapshot series refuses what it must, with messages that
 * name the file and the problem: overwriting, a missing file, a file that is not HDF5,
 * an HDF5 file of another program, a series missing an object, a frame out of range,
 * an interrupted append. It also checks that the library never lets HDF5 print its
 * error stack and restores the caller's HDF5 error handler. */
#include <hdf5.h>

#include "dl_test.h"
#include "series/fixture.h"

static int handler_calls = 0;
static herr_t counting_handler(hid_t stack, void *data) {
  (void)stack;
  (void)data;
  handler_calls++;
  return 0;
}

static void test_overwrite(void) {
  const char *path = "series_errors_exists.h5";
  struct dl_error err = {0};
  fx_remove(path);
  DL_CHECK_MSG(fx_write(path, 2, 0, 0, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(fx_write(path, 1, 0, 0, &err) == DL_ERR_IO);
  DL_CHECK_STR_CONTAINS(err.msg, "series_errors_exists.h5: snapshot series already exists; "
                                 "refusing to overwrite it");
  struct dl_series *s = NULL;
  DL_CHECK(dl_series_open(path, &s, &err) == DL_OK);
  DL_CHECK(dl_series_nframes(s) == 2); /* untouched */
  dl_series_free(s);

  /* A directory that does not exist: the HDF5 reason is passed on. */
  struct dl_series_params p;
  double r[FX_N];
  struct dl_series_writer *w = NULL;
  fx_params(&p, 0);
  fx_radii(r);
  DL_CHECK(dl_series_create("no/such/dir/run.h5", &p, r, 0, &w, &err) == DL_ERR_HDF5);
  DL_CHECK(w == NULL);
  DL_CHECK_STR_CONTAINS(err.msg, "no/such/dir/run.h5: file: cannot create snapshot series");
  p.n = 0;
  DL_CHECK(dl_series_create("series_errors_n0.h5", &p, r, 0, &w, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "n = 0 grains");
  DL_CHECK(access("series_errors_n0.h5", F_OK) != 0);
}

static void test_bad_files(void) {
  struct dl_error err = {0};
  struct dl_series *s = (struct dl_series *)&err; /* must be reset to NULL on failure */
  struct dl_series_writer *w = NULL;

  DL_CHECK(dl_series_open("series_errors_missing.h5", &s, &err) == DL_ERR_IO);
  DL_CHECK(s == NULL);
  DL_CHECK_STR_CONTAINS(err.msg, "series_errors_missing.h5: cannot open snapshot series: No such "
                                 "file or directory");
  DL_CHECK(dl_series_reopen("series_errors_missing.h5", 0, &w, &err) == DL_ERR_IO);

  FILE *f = fopen("series_errors_text.h5", "w");
  fputs("step,x,y\n0,1,2\n", f);
  fclose(f);
  DL_CHECK(dl_series_open("series_errors_text.h5", &s, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "series_errors_text.h5: not an HDF5 file");
  DL_CHECK(dl_series_reopen("series_errors_text.h5", 0, &w, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "not an HDF5 file");

  /* An HDF5 file written by some other program. */
  hid_t h = H5Fcreate("series_errors_other.h5", H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hid_t g = H5Gcreate2(h, "results_q7", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(g);
  H5Fclose(h);
  DL_CHECK(dl_series_open("series_errors_other.h5", &s, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "series_errors_other.h5: not a dilato snapshot series (H5MD "
                                 "1.1): missing /h5md");
  DL_CHECK(dl_series_reopen("series_errors_other.h5", 0, &w, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "missing /h5md");

  /* An H5MD file without our particles group. */
  h = H5Fcreate("series_errors_h5md.h5", H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  g = H5Gcreate2(h, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(H5Gcreate2(g, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Gclose(g);
  H5Gclose(H5Gcreate2(h, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(h);
  DL_CHECK(dl_series_open("series_errors_h5md.h5", &s, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "missing /particles/grains");

  /* Our series with one object removed. */
  const char *path = "series_errors_noradius.h5";
  fx_remove(path);
  DL_CHECK(fx_write(path, 2, 0, 0, &err) == DL_OK);
  h = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(h, "/particles/grains/position/value", H5P_DEFAULT);
  H5Fclose(h);
  DL_CHECK(dl_series_open(path, &s, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "missing /particles/grains/position/value");
  DL_CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0);
}

/* A writer killed in the middle of an append leaves datasets of unequal length: the
 * reader shows the complete frames, reopen cuts the rest. */
static void test_interrupted_append(void) {
  const char *path = "series_errors_torn.h5";
  struct dl_error err = {0};
  fx_remove(path);
  DL_CHECK(fx_write(path, 3, 0, 0, &err) == DL_OK);
  hid_t h = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t d = H5Dopen2(h, "/particles/grains/position/value", H5P_DEFAULT);
  hsize_t ext[3] = {4, FX_N, 2};
  DL_CHECK(H5Dset_extent(d, ext) >= 0);
  H5Dclose(d);
  H5Fclose(h);
  struct dl_series *s = NULL;
  DL_CHECK(dl_series_open(path, &s, &err) == DL_OK);
  DL_CHECK(dl_series_nframes(s) == 3);
  dl_series_free(s);
  struct dl_series_writer *w = NULL;
  DL_CHECK(dl_series_reopen(path, 4, &w, &err) == DL_ERR_SERIES);
  DL_CHECK_STR_CONTAINS(err.msg, "holds only 3 complete frames");
  DL_CHECK_MSG(dl_series_reopen(path, 3, &w, &err) == DL_OK, "%s", err.msg);
  DL_CHECK(dl_series_close(w, &err) == DL_OK);
  h = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  d = H5Dopen2(h, "/particles/grains/position/value", H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  H5Sget_simple_extent_dims(sp, ext, NULL);
  DL_CHECK(ext[0] == 3);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(h);
}

static void test_error_stack_quiet(void) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  H5Eset_auto2(H5E_DEFAULT, counting_handler, NULL);
  DL_CHECK(dl_series_open("series_errors_other.h5", &s, &err) == DL_ERR_SERIES);
  DL_CHECK(dl_series_open("series_errors_text.h5", &s, &err) == DL_ERR_SERIES);
  struct dl_series_params p;
  double r[FX_N];
  struct dl_series_writer *w = NULL;
  fx_params(&p, 0);
  fx_radii(r);
  DL_CHECK(dl_series_create("no/such/dir/run.h5", &p, r, 0, &w, &err) == DL_ERR_HDF5);
  DL_CHECK_MSG(handler_calls == 0, "HDF5 error handler called %d times", handler_calls);
  H5E_auto2_t func = NULL;
  void *data = &err;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  DL_CHECK(func == counting_handler && data == NULL);
  /* The caller's own failing call still reaches its handler. */
  H5Fopen("series_errors_missing.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
  DL_CHECK(handler_calls == 1);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static void test_args(void) {
  struct dl_error err = {0};
  struct dl_series_writer *w = NULL;
  struct dl_series *s = NULL;
  DL_CHECK(dl_series_create(NULL, NULL, NULL, 0, &w, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_open(NULL, &s, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_append(NULL, 0, 0, NULL, NULL, NULL, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_flush(NULL, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_close(NULL, &err) == DL_OK);
  DL_CHECK(dl_series_read_positions(NULL, 0, NULL, &err) == DL_ERR_ARG);
  DL_CHECK(dl_series_nframes(NULL) == 0);
  dl_series_free(NULL);
  /* err may be NULL. */
  DL_CHECK(dl_series_open("series_errors_missing.h5", &s, NULL) == DL_ERR_IO);
}

int main(void) {
  test_overwrite();
  test_bad_files();
  test_interrupted_append();
  test_error_stack_quiet();
  test_args();
  DL_TEST_MAIN_END();
}
