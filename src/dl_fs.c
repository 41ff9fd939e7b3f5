/* dl_fs.c — folder creation, existence, whole-file reads and atomic whole-file copies
 * (dl_fs.h). */
#include "dl_fs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define DL__FS_PATH_MAX 4096

enum dl_status dl__mkdir_p(const char *path, struct dl_error *err) {
  char tmp[DL__FS_PATH_MAX];
  if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp) {
    errno = ENAMETOOLONG;
    return dl_error_set(err, DL_ERR_ARG, "%s: path too long", path);
  }
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = 0;
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) {
      int e = errno;
      dl_error_set(err, DL_ERR_IO, "%s: cannot create folder: %s", tmp, strerror(e));
      errno = e;
      return DL_ERR_IO;
    }
    *p = '/';
  }
  if (mkdir(tmp, 0777) != 0 && errno != EEXIST) {
    int e = errno;
    dl_error_set(err, DL_ERR_IO, "%s: cannot create folder: %s", tmp, strerror(e));
    errno = e;
    return DL_ERR_IO;
  }
  struct stat sb;
  if (stat(tmp, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
    errno = ENOTDIR;
    return dl_error_set(err, DL_ERR_IO, "%s: not a folder", tmp);
  }
  return DL_OK;
}

int dl__path_exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

int dl__copy_atomic(const char *src, const char *dst) {
  char tmp[DL__FS_PATH_MAX + 8];
  snprintf(tmp, sizeof tmp, "%s.tmp", dst);
  FILE *in = fopen(src, "rb");
  if (!in) return -1;
  FILE *out = fopen(tmp, "wb");
  if (!out) {
    int e = errno;
    fclose(in);
    errno = e;
    return -1;
  }
  char *buf = malloc(1 << 20);
  int bad = buf == NULL;
  size_t n;
  while (!bad && (n = fread(buf, 1, 1 << 20, in)) > 0)
    if (fwrite(buf, 1, n, out) != n) bad = 1;
  free(buf);
  bad |= ferror(in);
  fclose(in);
  bad |= fflush(out) != 0 || fsync(fileno(out)) != 0;
  bad |= fclose(out) != 0;
  if (bad || rename(tmp, dst)) {
    int e = errno;
    unlink(tmp);
    errno = e;
    return -1;
  }
  char dir[DL__FS_PATH_MAX];
  snprintf(dir, sizeof dir, "%s", dst);
  char *slash = strrchr(dir, '/');
  if (slash) *slash = '\0';
  FILE *d = fopen(slash ? dir : ".", "r");
  if (d) {
    fsync(fileno(d));
    fclose(d);
  }
  return 0;
}

enum dl_status dl__read_file(const char *path, char **out, struct dl_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot read: %s", path, strerror(errno));
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  for (;;) {
    if (!buf) {
      fclose(f);
      return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    }
    size_t got = fread(buf + len, 1, cap - len - 1, f);
    len += got;
    if (got == 0) break;
    if (len + 1 == cap) {
      cap *= 2;
      char *nb = realloc(buf, cap);
      if (!nb) free(buf);
      buf = nb;
    }
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(buf);
    return dl_error_set(err, DL_ERR_IO, "%s: read error", path);
  }
  buf[len] = 0;
  *out = buf;
  return DL_OK;
}
