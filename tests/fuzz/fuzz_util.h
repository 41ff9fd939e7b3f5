/* fuzz_util.h — shared by the file-reader fuzz targets: put the fuzz input in a file.
 *
 * The checkpoint and series readers take a path (HDF5 opens files by name), so each
 * input is written to one per-process scratch file under $TMPDIR (default /tmp),
 * overwritten for every input and removed at exit. */
#ifndef DL_FUZZ_UTIL_H
#define DL_FUZZ_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char fz_path[512];

static void fz_cleanup(void) {
  if (fz_path[0]) unlink(fz_path);
}

/* Write data to the scratch file; returns its path, or NULL when it cannot be written. */
static const char *fz_write(const uint8_t *data, size_t size, const char *suffix) {
  if (!fz_path[0]) {
    const char *tmp = getenv("TMPDIR");
    snprintf(fz_path, sizeof fz_path, "%s/dilato-fuzz-%ld%s", tmp && *tmp ? tmp : "/tmp",
             (long)getpid(), suffix);
    atexit(fz_cleanup);
  }
  FILE *f = fopen(fz_path, "wb");
  if (!f) return NULL;
  size_t w = size ? fwrite(data, 1, size, f) : 0;
  if (fclose(f) != 0 || w != size) return NULL;
  return fz_path;
}

#endif
