/* dl_space.h — room on disk before HDF5 writes (full-disk safety), shared by the series
 * writer (src/series.c) and the checkpoint writer (restart/checkpoint.c).
 *
 * HDF5 1.10 does not survive ENOSPC: a failed write leaves a file that cannot be flushed
 * or closed, and the library then crashes at exit (seen: SIGSEGV on a 64 KiB tmpfs).
 * So a writer first reserves the bytes it is about to write: on Linux, fallocate with
 * FALLOC_FL_KEEP_SIZE allocates blocks past the end of the file without changing its
 * size (HDF5 sees nothing), so the writes that follow cannot run out of space; elsewhere,
 * or where the file system cannot preallocate, the free space is compared instead.
 * dl__space_release gives back what the writes did not use. Header-only (static
 * inline): the series library and the simulation library are linked separately. */
#ifndef DILATO_SPACE_H
#define DILATO_SPACE_H

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>
#if defined(__linux__)
#include <sys/syscall.h>
#endif

#include "dilato/status.h"

/* Test hooks (for tests where no small file system can be mounted):
 * DILATO_FAULT_SPACE=N makes every reservation of more than N bytes fail as if the disk
 * were full; DILATO_FAULT_SPACE=append:K makes the append of series frame K (0-based)
 * fail so. */
static inline long long dl__space_fault_limit(void) {
  const char *e = getenv("DILATO_FAULT_SPACE");
  return e && *e >= '0' && *e <= '9' ? atoll(e) : -1;
}
static inline int dl__space_fault_append(long frame) {
  const char *e = getenv("DILATO_FAULT_SPACE");
  return e && !strncmp(e, "append:", 7) && atol(e + 7) == frame;
}

/* Reserve `bytes` from offset `from` (-1: the current end) of the existing file `path`
 * (HDF5 writes up to its end of allocated space, which can be past the end of the file:
 * pass that as `from`). DL_ERR_NOSPACE with "no space left on the device of DIR: need about N
 * MB, M MB free" when they are not there; the file is not changed. */
static inline enum dl_status dl__space_reserve_at(const char *path, long long from, long long bytes,
                                                  struct dl_error *err) {
  if (bytes <= 0) return DL_OK;
  int fd = open(path, O_WRONLY);
  if (fd < 0) return dl_error_set(err, DL_ERR_IO, "%s: cannot open to reserve space: %s", path, strerror(errno));
  struct stat st;
  struct statvfs vfs;
  int have_vfs = fstatvfs(fd, &vfs) == 0;
  long long avail = have_vfs ? (long long)vfs.f_bavail * (long long)vfs.f_frsize : -1;
  int full = 0;
  long long lim = dl__space_fault_limit();
  if (lim >= 0 && bytes > lim) {
    full = 1;
  } else if (fstat(fd, &st) == 0) {
    int rc = -1, e = EOPNOTSUPP;
#if defined(__linux__) && defined(SYS_fallocate)
    off_t at = from >= 0 && from > (long long)st.st_size ? (off_t)from : (off_t)st.st_size;
    /* from the end of the file: the blocks before it exist (or are holes HDF5 never fills) */
    off_t len = (off_t)bytes + (at - (off_t)st.st_size);
    rc = (int)syscall(SYS_fallocate, fd, 1 /* FALLOC_FL_KEEP_SIZE */, (off_t)st.st_size, len);
    e = errno;
#endif
    if (rc != 0) {
      if (e == ENOSPC || e == EDQUOT || e == EFBIG)
        full = 1;
      else /* cannot preallocate here: compare with the free space */
        full = avail >= 0 && avail < bytes;
    }
  }
  close(fd);
  if (!full) return DL_OK;
  char dir[4096];
  snprintf(dir, sizeof dir, "%s", path);
  char *sl = strrchr(dir, '/');
  if (sl) *sl = '\0'; else snprintf(dir, sizeof dir, ".");
  return dl_error_set(err, DL_ERR_NOSPACE, "no space left on the device of %s: need about %.2f MB, %.2f MB free "
                      "(writing %s)", dir, (double)bytes / 1e6, avail >= 0 ? (double)avail / 1e6 : 0.0, path);
}

static inline enum dl_status dl__space_reserve(const char *path, long long bytes, struct dl_error *err) {
  return dl__space_reserve_at(path, -1, bytes, err);
}

/* Before creating a file in the folder of `path`: are `bytes` free there? Same message. */
static inline enum dl_status dl__space_check(const char *path, long long bytes, struct dl_error *err) {
  char dir[4096];
  snprintf(dir, sizeof dir, "%s", path);
  char *sl = strrchr(dir, '/');
  if (sl) *sl = '\0'; else snprintf(dir, sizeof dir, ".");
  struct statvfs vfs;
  long long avail = statvfs(dir, &vfs) == 0 ? (long long)vfs.f_bavail * (long long)vfs.f_frsize : -1;
  long long lim = dl__space_fault_limit();
  if ((lim >= 0 && bytes > lim) || (avail >= 0 && avail < bytes))
    return dl_error_set(err, DL_ERR_NOSPACE, "no space left on the device of %s: need about %.2f MB, %.2f MB free "
                        "(writing %s)", dir, (double)bytes / 1e6, avail >= 0 ? (double)avail / 1e6 : 0.0, path);
  return DL_OK;
}

/* Give back the blocks reserved past the end of `path` (growing the size by one byte and
 * shrinking it back frees everything beyond the end). */
static inline void dl__space_release(const char *path) {
  struct stat st;
  if (stat(path, &st) != 0) return;
  if (truncate(path, st.st_size + 1) == 0) {
    int rc = truncate(path, st.st_size);
    (void)rc;
  }
}

#endif
