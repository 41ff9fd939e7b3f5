/* fsrec.c — an LD_PRELOAD shim that records every file-system operation a process makes
 * under one folder, with the bytes it writes, for the crash-state enumeration
 * (tests/crash/crash_replay.c, docs/robustness.md "Crash states of a checkpoint
 * transaction").
 *
 * Environment: DL_FSREC_ROOT, the folder to watch (it need not exist yet: a run creates
 * it), and DL_FSREC_LOG, the log file (outside the folder). Nothing is recorded without
 * both. The log is a sequence of records (struct dl_fsrec_head, then the path, the second
 * path and the data), each appended with one write() to a file opened O_APPEND, so the
 * records of threads and forked children never interleave within a record.
 *
 * What is recorded, for paths under the root only: open (with its flags and whether it
 * created the file; every open, read-only ones too, since a folder is fsync'ed through a
 * read-only descriptor), write/pwrite (offset and bytes), ftruncate/truncate, fallocate
 * (also through syscall(SYS_fallocate), which is how src/dl_space.h calls it),
 * fsync/fdatasync, close, mkdir, rmdir, unlink, rename, and dup'ed descriptors (mapped to
 * the same handle, nothing logged). A descriptor gets a handle number at its open; the
 * records that act on a descriptor name that handle.
 *
 * stdio: glibc's fwrite and fclose reach write(2) and close(2) through internal aliases
 * that a shim cannot interpose. So fopen under the root is done here (open(2), recorded,
 * then fdopen), and the bytes a stream wrote are found at its next fflush, fsync or fclose
 * by comparing the file with a shadow copy of what was recorded for it; they are recorded
 * then, as one write from the first changed byte. A crash between stdio's own write(2)
 * and that point is a crash state with that write dropped, which the enumeration holds.
 *
 * A forked child's records carry its pid and a child mark; what it changes is also marked
 * DL_FSREC_CHILD_MUTATION (a verifier child should change nothing: the replayer refuses
 * a recorded run in which one did; its opens count as reads). Errors of the shim
 * itself never change what the program sees: errno is kept, and a failed log write only
 * marks the log as incomplete (a record DL_FSREC_LOST, or a short log the replayer
 * refuses). */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include "fsrec.h"

#define DL__FSREC_MAXFD 65536
#define DL__FSREC_MAXSTREAM 64

/* the real functions */
static int (*r_open)(const char *, int, ...);
static int (*r_openat)(int, const char *, int, ...);
static FILE *(*r_fopen)(const char *, const char *);
static FILE *(*r_fdopen)(int, const char *);
static int (*r_fclose)(FILE *);
static int (*r_fflush)(FILE *);
static int (*r_close)(int);
static ssize_t (*r_write)(int, const void *, size_t);
static ssize_t (*r_pwrite)(int, const void *, size_t, off_t);
static ssize_t (*r_pwrite64)(int, const void *, size_t, off_t);
static ssize_t (*r_writev)(int, const struct iovec *, int);
static ssize_t (*r_pread)(int, void *, size_t, off_t);
static int (*r_ftruncate)(int, off_t);
static int (*r_ftruncate64)(int, off_t);
static int (*r_truncate)(const char *, off_t);
static int (*r_fsync)(int);
static int (*r_fdatasync)(int);
static int (*r_fallocate)(int, int, off_t, off_t);
static int (*r_posix_fallocate)(int, off_t, off_t);
static long (*r_syscall)(long, ...);
static int (*r_rename)(const char *, const char *);
static int (*r_renameat)(int, const char *, int, const char *);
static int (*r_unlink)(const char *);
static int (*r_unlinkat)(int, const char *, int);
static int (*r_remove)(const char *);
static int (*r_mkdir)(const char *, mode_t);
static int (*r_rmdir)(const char *);
static int (*r_dup)(int);
static int (*r_dup2)(int, int);
static int (*r_dup3)(int, int, int);
static int (*r_fcntl)(int, int, ...);

static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
static char root[PATH_MAX];
static size_t rootlen;
static int logfd = -1;
static int in_child;
static int32_t next_handle = 1;
static int32_t fd_handle[DL__FSREC_MAXFD]; /* 0: not under the root */

struct stream {
  FILE *f;
  int fd;
  int32_t handle;
  unsigned char *shadow; /* what the records say the file holds */
  size_t len, cap;
};
static struct stream streams[DL__FSREC_MAXSTREAM];

/* (through a void ** so that -Wpedantic accepts the object-to-function pointer) */
#define REAL(name) \
  do { \
    if (!r_##name) *(void **)(&r_##name) = dlsym(RTLD_NEXT, #name); \
  } while (0)

static int loaded;
static void load_all(void) {
  if (loaded) return;
  REAL(open); REAL(openat); REAL(fopen); REAL(fdopen); REAL(fclose); REAL(fflush); REAL(close); REAL(write);
  REAL(pwrite); REAL(pwrite64); REAL(writev); REAL(pread); REAL(ftruncate); REAL(ftruncate64);
  REAL(truncate); REAL(fsync); REAL(fdatasync); REAL(fallocate); REAL(posix_fallocate);
  REAL(syscall); REAL(rename); REAL(renameat); REAL(unlink); REAL(unlinkat); REAL(remove);
  REAL(mkdir); REAL(rmdir); REAL(dup); REAL(dup2); REAL(dup3); REAL(fcntl);
  loaded = 1;
}

static void at_prepare(void) { pthread_mutex_lock(&mu); }
static void at_parent(void) { pthread_mutex_unlock(&mu); }
static void at_child(void) {
  pthread_mutex_init(&mu, NULL);
  in_child = 1;
}

/* The lexically normalised form of `p` ("." and ".." resolved, no double slash). */
static void normalise(char *p) {
  char out[PATH_MAX];
  size_t o = 0;
  const char *s = p;
  while (*s) {
    while (*s == '/') s++;
    if (!*s) break;
    const char *e = strchr(s, '/');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    if (n == 1 && s[0] == '.') {
    } else if (n == 2 && s[0] == '.' && s[1] == '.') {
      while (o > 0 && out[o - 1] != '/') o--;
      if (o > 0) o--;
    } else if (o + 1 + n < sizeof out) {
      out[o++] = '/';
      memcpy(out + o, s, n);
      o += n;
    }
    s += n;
  }
  if (o == 0) out[o++] = '/';
  out[o] = 0;
  memcpy(p, out, o + 1);
}

/* dst = a "/" b (b NULL: a alone); -1 when it does not fit */
static int join(char *dst, size_t size, const char *a, const char *b) {
  size_t la = strlen(a), lb = b ? strlen(b) : 0;
  if (la + 1 + lb + 1 > size) return -1;
  memcpy(dst, a, la);
  if (b) {
    dst[la] = '/';
    memcpy(dst + la + 1, b, lb);
    dst[la + 1 + lb] = 0;
  } else {
    dst[la] = 0;
  }
  return 0;
}

__attribute__((constructor)) static void fsrec_init(void) {
  load_all();
  const char *r = getenv("DL_FSREC_ROOT"), *l = getenv("DL_FSREC_LOG");
  if (!r || !l || !*r || !*l) return;
  char abs[PATH_MAX], cwd[PATH_MAX];
  if (r[0] == '/' ? join(abs, sizeof abs, r, NULL) : (!getcwd(cwd, sizeof cwd) || join(abs, sizeof abs, cwd, r)))
    return;
  normalise(abs);
  /* the root's parent exists: resolve its symbolic links once, so that the paths the
   * program passes (resolved the same way below) compare */
  char *sl = strrchr(abs, '/'), rp[PATH_MAX];
  if (sl && sl != abs) {
    *sl = 0;
    char *ok = realpath(abs, rp);
    *sl = '/';
    if (ok && join(root, sizeof root, strcmp(rp, "/") ? rp : "", sl + 1)) return;
    if (!ok && join(root, sizeof root, abs, NULL)) return;
  } else if (join(root, sizeof root, abs, NULL)) {
    return;
  }
  rootlen = strlen(root);
  logfd = r_open(l, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (logfd < 0) return;
  /* keep the log's descriptor out of the program's way */
  int hi = r_fcntl(logfd, F_DUPFD_CLOEXEC, 1000);
  if (hi >= 0) {
    r_close(logfd);
    logfd = hi;
  }
  pthread_atfork(at_prepare, at_parent, at_child);
}

/* The path relative to the root ("." for the root itself), or NULL when `p` is not under
 * it. dirfd: AT_FDCWD or a descriptor (resolved through /proc/self/fd). */
static const char *rel_path(int dirfd, const char *p, char *buf, size_t size) {
  if (logfd < 0 || !p) return NULL;
  char abs[PATH_MAX];
  if (p[0] == '/') {
    if (join(abs, sizeof abs, p, NULL)) return NULL;
  } else {
    char base[PATH_MAX];
    if (dirfd == AT_FDCWD) {
      if (!getcwd(base, sizeof base)) return NULL;
    } else {
      char lk[64];
      snprintf(lk, sizeof lk, "/proc/self/fd/%d", dirfd);
      ssize_t n = readlink(lk, base, sizeof base - 1);
      if (n < 0) return NULL;
      base[n] = 0;
    }
    if (join(abs, sizeof abs, base, p)) return NULL;
  }
  normalise(abs);
  if (strncmp(abs, root, rootlen)) return NULL;
  if (abs[rootlen] == 0) return join(buf, size, ".", NULL) ? NULL : buf;
  if (abs[rootlen] != '/') return NULL;
  return join(buf, size, abs + rootlen + 1, NULL) ? NULL : buf;
}

/* One record, one write(2). Called with mu held. */
static void emit(uint32_t op, int32_t handle, int64_t a, int64_t b, int32_t flags, const char *p1,
                 const char *p2, const void *data, uint64_t dlen) {
  if (logfd < 0) return;
  struct dl_fsrec_head h;
  memset(&h, 0, sizeof h);
  h.magic = DL_FSREC_MAGIC;
  h.op = op;
  h.pid = (int32_t)getpid();
  h.child = in_child;
  h.handle = handle;
  h.flags = flags;
  h.a = a;
  h.b = b;
  h.len1 = p1 ? (uint32_t)strlen(p1) : 0;
  h.len2 = p2 ? (uint32_t)strlen(p2) : 0;
  h.dlen = dlen;
  size_t total = sizeof h + h.len1 + h.len2 + dlen;
  unsigned char stackbuf[8192], *buf = total <= sizeof stackbuf ? stackbuf : malloc(total);
  if (!buf) { /* cannot record this one: say so, the replayer refuses the trace */
    h.op = DL_FSREC_LOST;
    h.len1 = h.len2 = 0;
    h.dlen = 0;
    r_write(logfd, &h, sizeof h);
    return;
  }
  memcpy(buf, &h, sizeof h);
  size_t o = sizeof h;
  if (h.len1) memcpy(buf + o, p1, h.len1), o += h.len1;
  if (h.len2) memcpy(buf + o, p2, h.len2), o += h.len2;
  if (dlen) memcpy(buf + o, data, dlen);
  size_t done = 0;
  while (done < total) {
    ssize_t w = r_write(logfd, buf + done, total - done);
    if (w <= 0) {
      if (w < 0 && errno == EINTR) continue;
      break;
    }
    done += (size_t)w;
  }
  if (buf != stackbuf) free(buf);
}

static int32_t handle_of(int fd) { return fd >= 0 && fd < DL__FSREC_MAXFD ? fd_handle[fd] : 0; }

static struct stream *stream_of(FILE *f) {
  for (int k = 0; k < DL__FSREC_MAXSTREAM; k++)
    if (f && streams[k].f == f) return &streams[k];
  return NULL;
}
static struct stream *stream_of_fd(int fd) {
  for (int k = 0; k < DL__FSREC_MAXSTREAM; k++)
    if (streams[k].f && streams[k].fd == fd) return &streams[k];
  return NULL;
}

/* What a stream wrote since its last sync point: the file compared with the shadow. */
static void stream_sync(struct stream *s) {
  char lk[64];
  snprintf(lk, sizeof lk, "/proc/self/fd/%d", s->fd);
  int rd = r_open(lk, O_RDONLY | O_CLOEXEC);
  if (rd < 0) return;
  struct stat st;
  if (fstat(rd, &st) != 0) {
    r_close(rd);
    return;
  }
  size_t n = (size_t)st.st_size;
  unsigned char *cur = malloc(n + 1);
  size_t got = 0;
  while (cur && got < n) {
    ssize_t r = r_pread(rd, cur + got, n - got, (off_t)got);
    if (r <= 0) break;
    got += (size_t)r;
  }
  r_close(rd);
  if (!cur) return;
  n = got;
  size_t first = 0, common = n < s->len ? n : s->len;
  while (first < common && cur[first] == s->shadow[first]) first++;
  if (first < n || n != s->len) {
    if (n < s->len) emit(DL_FSREC_TRUNC, s->handle, (int64_t)n, 0, 0, NULL, NULL, NULL, 0);
    if (first < n) emit(DL_FSREC_WRITE, s->handle, (int64_t)first, 0, 0, NULL, NULL, cur + first, n - first);
    if (n > s->cap) {
      unsigned char *q = realloc(s->shadow, n);
      if (!q) {
        free(cur);
        return;
      }
      s->shadow = q;
      s->cap = n;
    }
    memcpy(s->shadow, cur, n);
    s->len = n;
  }
  free(cur);
}

/* At exit glibc flushes the streams still open from inside, where the shim cannot see
 * it: flush and record them first (destructors run before that flush). */
__attribute__((destructor)) static void fsrec_fini(void) {
  if (logfd < 0) return;
  for (int k = 0; k < DL__FSREC_MAXSTREAM; k++)
    if (streams[k].f) {
      r_fflush(streams[k].f);
      pthread_mutex_lock(&mu);
      stream_sync(&streams[k]);
      pthread_mutex_unlock(&mu);
    }
}

/* ---------------------------------------------------------------- open ---------- */

static int do_open(int dirfd, const char *path, int flags, mode_t mode) {
  char rb[PATH_MAX];
  const char *rel = rel_path(dirfd, path, rb, sizeof rb);
  if (!rel) return dirfd == AT_FDCWD ? r_open(path, flags, mode) : r_openat(dirfd, path, flags, mode);
  int saved;
  pthread_mutex_lock(&mu);
  struct stat st;
  int existed = (dirfd == AT_FDCWD ? stat(path, &st) : fstatat(dirfd, path, &st, 0)) == 0;
  int fd = dirfd == AT_FDCWD ? r_open(path, flags, mode) : r_openat(dirfd, path, flags, mode);
  saved = errno;
  if (fd >= 0 && fd < DL__FSREC_MAXFD) {
    int32_t h = next_handle++;
    fd_handle[fd] = h;
    int32_t fl = 0;
    int acc = flags & O_ACCMODE;
    if (acc == O_WRONLY || acc == O_RDWR) fl |= DL_FSREC_F_WRITE;
    if (flags & O_CREAT) fl |= DL_FSREC_F_CREAT;
    if (flags & O_TRUNC) fl |= DL_FSREC_F_TRUNC;
    if (flags & O_EXCL) fl |= DL_FSREC_F_EXCL;
    if (flags & O_APPEND) fl |= DL_FSREC_F_APPEND;
    if (flags & O_DIRECTORY) fl |= DL_FSREC_F_DIR;
    if ((flags & O_CREAT) && !existed) fl |= DL_FSREC_F_CREATED;
    if (fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) fl |= DL_FSREC_F_DIR;
    if (in_child && (fl & (DL_FSREC_F_CREATED | DL_FSREC_F_TRUNC)))
      emit(DL_FSREC_CHILD_MUTATION, h, 0, 0, fl, rel, NULL, NULL, 0);
    emit(DL_FSREC_OPEN, h, (int64_t)fd, 0, fl, rel, NULL, NULL, 0);
  }
  pthread_mutex_unlock(&mu);
  errno = saved;
  return fd;
}

static mode_t va_mode(int flags, va_list ap) {
  return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE ? (mode_t)va_arg(ap, int) : 0;
}

int open(const char *path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  mode_t m = va_mode(flags, ap);
  va_end(ap);
  load_all();
  return do_open(AT_FDCWD, path, flags, m);
}
int open64(const char *path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  mode_t m = va_mode(flags, ap);
  va_end(ap);
  load_all();
  return do_open(AT_FDCWD, path, flags | O_LARGEFILE, m);
}
int openat(int dirfd, const char *path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  mode_t m = va_mode(flags, ap);
  va_end(ap);
  load_all();
  return do_open(dirfd, path, flags, m);
}
int openat64(int dirfd, const char *path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  mode_t m = va_mode(flags, ap);
  va_end(ap);
  load_all();
  return do_open(dirfd, path, flags | O_LARGEFILE, m);
}
int __open_2(const char *path, int flags) {
  load_all();
  return do_open(AT_FDCWD, path, flags, 0);
}
int __open64_2(const char *path, int flags) {
  load_all();
  return do_open(AT_FDCWD, path, flags | O_LARGEFILE, 0);
}
int __openat_2(int dirfd, const char *path, int flags) {
  load_all();
  return do_open(dirfd, path, flags, 0);
}
int __openat64_2(int dirfd, const char *path, int flags) {
  load_all();
  return do_open(dirfd, path, flags | O_LARGEFILE, 0);
}
int creat(const char *path, mode_t mode) {
  load_all();
  return do_open(AT_FDCWD, path, O_WRONLY | O_CREAT | O_TRUNC, mode);
}
int creat64(const char *path, mode_t mode) {
  load_all();
  return do_open(AT_FDCWD, path, O_WRONLY | O_CREAT | O_TRUNC | O_LARGEFILE, mode);
}

static FILE *do_fopen(const char *path, const char *mode) {
  load_all();
  char rb[PATH_MAX];
  if (!rel_path(AT_FDCWD, path, rb, sizeof rb)) return r_fopen(path, mode);
  int flags, plus = strchr(mode, '+') != NULL;
  switch (mode[0]) {
  case 'r': flags = plus ? O_RDWR : O_RDONLY; break;
  case 'w': flags = (plus ? O_RDWR : O_WRONLY) | O_CREAT | O_TRUNC; break;
  case 'a': flags = (plus ? O_RDWR : O_WRONLY) | O_CREAT | O_APPEND; break;
  default: errno = EINVAL; return NULL;
  }
  if (strchr(mode, 'x')) flags |= O_EXCL;
  if (strchr(mode, 'e')) flags |= O_CLOEXEC;
  int fd = do_open(AT_FDCWD, path, flags, 0666);
  if (fd < 0) return NULL;
  FILE *f = r_fdopen(fd, mode);
  if (!f) {
    int e = errno;
    close(fd);
    errno = e;
    return NULL;
  }
  if ((flags & O_ACCMODE) != O_RDONLY) {
    pthread_mutex_lock(&mu);
    struct stream *s = NULL;
    for (int k = 0; k < DL__FSREC_MAXSTREAM && !s; k++)
      if (!streams[k].f) s = &streams[k];
    if (s) {
      *s = (struct stream){.f = f, .fd = fd, .handle = handle_of(fd)};
      struct stat st; /* a stream that keeps what the file holds: shadow that */
      if (!(flags & O_TRUNC) && fstat(fd, &st) == 0 && st.st_size > 0 &&
          (s->shadow = malloc((size_t)st.st_size))) {
        char lk[64];
        snprintf(lk, sizeof lk, "/proc/self/fd/%d", fd);
        int rd = r_open(lk, O_RDONLY | O_CLOEXEC);
        ssize_t got = rd >= 0 ? r_pread(rd, s->shadow, (size_t)st.st_size, 0) : -1;
        if (rd >= 0) r_close(rd);
        s->len = s->cap = got > 0 ? (size_t)got : 0;
      }
    } else {
      emit(DL_FSREC_LOST, handle_of(fd), 0, 0, 0, "too many streams", NULL, NULL, 0);
    }
    pthread_mutex_unlock(&mu);
  }
  return f;
}
FILE *fopen(const char *path, const char *mode) { return do_fopen(path, mode); }
FILE *fopen64(const char *path, const char *mode) { return do_fopen(path, mode); }

int fflush(FILE *f) {
  load_all();
  int rc = r_fflush(f);
  int e = errno;
  pthread_mutex_lock(&mu);
  for (int k = 0; k < DL__FSREC_MAXSTREAM; k++)
    if (streams[k].f && (!f || streams[k].f == f)) stream_sync(&streams[k]);
  pthread_mutex_unlock(&mu);
  errno = e;
  return rc;
}

int fclose(FILE *f) {
  load_all();
  pthread_mutex_lock(&mu);
  struct stream *s = stream_of(f);
  pthread_mutex_unlock(&mu);
  if (s) r_fflush(f);
  int fd = f ? fileno(f) : -1;
  pthread_mutex_lock(&mu);
  if (s) {
    stream_sync(s);
    free(s->shadow);
    memset(s, 0, sizeof *s);
  }
  int32_t h = handle_of(fd);
  if (h) {
    emit(DL_FSREC_CLOSE, h, fd, 0, 0, NULL, NULL, NULL, 0);
    fd_handle[fd] = 0;
  }
  int rc = r_fclose(f);
  int e = errno;
  pthread_mutex_unlock(&mu);
  errno = e;
  return rc;
}

int close(int fd) {
  load_all();
  pthread_mutex_lock(&mu);
  int32_t h = handle_of(fd);
  if (h) {
    emit(DL_FSREC_CLOSE, h, fd, 0, 0, NULL, NULL, NULL, 0);
    fd_handle[fd] = 0;
  }
  int rc = r_close(fd);
  int e = errno;
  pthread_mutex_unlock(&mu);
  errno = e;
  return rc;
}

/* ---------------------------------------------------------------- data ---------- */

ssize_t write(int fd, const void *buf, size_t n) {
  load_all();
  if (!handle_of(fd) || fd == logfd) return r_write(fd, buf, n);
  pthread_mutex_lock(&mu);
  int fl = r_fcntl(fd, F_GETFL);
  off_t at;
  if (fl >= 0 && (fl & O_APPEND)) {
    struct stat st;
    at = fstat(fd, &st) == 0 ? st.st_size : -1;
  } else {
    at = lseek(fd, 0, SEEK_CUR);
  }
  ssize_t w = r_write(fd, buf, n);
  int e = errno;
  if (w > 0) emit(DL_FSREC_WRITE, handle_of(fd), (int64_t)at, 0, 0, NULL, NULL, buf, (uint64_t)w);
  pthread_mutex_unlock(&mu);
  errno = e;
  return w;
}

static ssize_t do_pwrite(int fd, const void *buf, size_t n, off_t off, int is64) {
  load_all();
  ssize_t (*real)(int, const void *, size_t, off_t) = is64 ? r_pwrite64 : r_pwrite;
  if (!handle_of(fd)) return real(fd, buf, n, off);
  pthread_mutex_lock(&mu);
  ssize_t w = real(fd, buf, n, off);
  int e = errno;
  if (w > 0) emit(DL_FSREC_WRITE, handle_of(fd), (int64_t)off, 0, 0, NULL, NULL, buf, (uint64_t)w);
  pthread_mutex_unlock(&mu);
  errno = e;
  return w;
}
ssize_t pwrite(int fd, const void *buf, size_t n, off_t off) { return do_pwrite(fd, buf, n, off, 0); }
ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off) { return do_pwrite(fd, buf, n, off, 1); }

ssize_t writev(int fd, const struct iovec *iov, int cnt) {
  load_all();
  if (!handle_of(fd)) return r_writev(fd, iov, cnt);
  /* as consecutive writes: the same bytes at the same offsets */
  ssize_t total = 0;
  for (int k = 0; k < cnt; k++) {
    if (!iov[k].iov_len) continue;
    ssize_t w = write(fd, iov[k].iov_base, iov[k].iov_len);
    if (w < 0) return total > 0 ? total : w;
    total += w;
    if ((size_t)w < iov[k].iov_len) break;
  }
  return total;
}

static int do_ftruncate(int fd, off_t len, int is64) {
  load_all();
  int (*real)(int, off_t) = is64 ? r_ftruncate64 : r_ftruncate;
  if (!handle_of(fd)) return real(fd, len);
  pthread_mutex_lock(&mu);
  int rc = real(fd, len);
  int e = errno;
  if (rc == 0) {
    emit(DL_FSREC_TRUNC, handle_of(fd), (int64_t)len, 0, 0, NULL, NULL, NULL, 0);
    if (in_child) emit(DL_FSREC_CHILD_MUTATION, handle_of(fd), 0, 0, 0, NULL, NULL, NULL, 0);
  }
  pthread_mutex_unlock(&mu);
  errno = e;
  return rc;
}
int ftruncate(int fd, off_t len) { return do_ftruncate(fd, len, 0); }
int ftruncate64(int fd, off_t len) { return do_ftruncate(fd, len, 1); }

int truncate(const char *path, off_t len) {
  load_all();
  char rb[PATH_MAX];
  const char *rel = rel_path(AT_FDCWD, path, rb, sizeof rb);
  if (!rel) return r_truncate(path, len);
  /* as open + ftruncate + close: the records act on a handle */
  int fd = do_open(AT_FDCWD, path, O_WRONLY, 0);
  if (fd < 0) return -1;
  int rc = do_ftruncate(fd, len, 0);
  int e = errno;
  close(fd);
  errno = e;
  return rc;
}

static int log_falloc(int fd, int mode, off_t off, off_t len, int rc) {
  if (rc == 0 && handle_of(fd)) {
    int e = errno;
    pthread_mutex_lock(&mu);
    emit(DL_FSREC_FALLOC, handle_of(fd), (int64_t)off, (int64_t)len, mode, NULL, NULL, NULL, 0);
    pthread_mutex_unlock(&mu);
    errno = e;
  }
  return rc;
}
int fallocate(int fd, int mode, off_t off, off_t len) {
  load_all();
  return log_falloc(fd, mode, off, len, r_fallocate(fd, mode, off, len));
}
int fallocate64(int fd, int mode, off_t off, off_t len) { return fallocate(fd, mode, off, len); }
int posix_fallocate(int fd, off_t off, off_t len) {
  load_all();
  int rc = r_posix_fallocate(fd, off, len); /* returns the error, errno untouched */
  return rc == 0 ? log_falloc(fd, 0, off, len, 0) : rc;
}
int posix_fallocate64(int fd, off_t off, off_t len) { return posix_fallocate(fd, off, len); }

long syscall(long nr, ...) {
  va_list ap;
  va_start(ap, nr);
  long a1 = va_arg(ap, long), a2 = va_arg(ap, long), a3 = va_arg(ap, long);
  long a4 = va_arg(ap, long), a5 = va_arg(ap, long), a6 = va_arg(ap, long);
  va_end(ap);
  load_all();
  long rc = r_syscall(nr, a1, a2, a3, a4, a5, a6);
#ifdef SYS_fallocate
  if (nr == SYS_fallocate && rc == 0) log_falloc((int)a1, (int)a2, (off_t)a3, (off_t)a4, 0);
#endif
  return rc;
}

static int do_sync(int fd, int data_only) {
  load_all();
  int (*real)(int) = data_only ? r_fdatasync : r_fsync;
  if (!handle_of(fd)) return real(fd);
  pthread_mutex_lock(&mu);
  struct stream *s = stream_of_fd(fd);
  if (s) stream_sync(s); /* what the stream flushed before this fsync */
  pthread_mutex_unlock(&mu);
  int rc = real(fd); /* outside the lock: an fsync may take long */
  int e = errno;
  if (rc == 0) {
    pthread_mutex_lock(&mu);
    emit(DL_FSREC_FSYNC, handle_of(fd), data_only, 0, 0, NULL, NULL, NULL, 0);
    pthread_mutex_unlock(&mu);
  }
  errno = e;
  return rc;
}
int fsync(int fd) { return do_sync(fd, 0); }
int fdatasync(int fd) { return do_sync(fd, 1); }

/* ---------------------------------------------------------------- names --------- */

static int name_op(uint32_t op, int rc, const char *r1, const char *r2, int32_t flags) {
  if (rc == 0 && (r1 || r2)) {
    int e = errno;
    pthread_mutex_lock(&mu);
    emit(op, 0, 0, 0, flags, r1 ? r1 : "", r2, NULL, 0);
    if (in_child) emit(DL_FSREC_CHILD_MUTATION, 0, 0, 0, (int32_t)op, r1 ? r1 : "", r2, NULL, 0);
    pthread_mutex_unlock(&mu);
    errno = e;
  }
  return rc;
}

int rename(const char *a, const char *b) {
  load_all();
  char ra[PATH_MAX], rbb[PATH_MAX];
  const char *x = rel_path(AT_FDCWD, a, ra, sizeof ra), *y = rel_path(AT_FDCWD, b, rbb, sizeof rbb);
  int rc = r_rename(a, b);
  if (rc == 0 && (!x) != (!y)) { /* a move across the root's border: as a create or an unlink */
    int e = errno;
    pthread_mutex_lock(&mu);
    emit(DL_FSREC_LOST, 0, 0, 0, 0, x ? x : y, NULL, NULL, 0);
    pthread_mutex_unlock(&mu);
    errno = e;
    return rc;
  }
  return name_op(DL_FSREC_RENAME, rc, x, y, 0);
}
int renameat(int da, const char *a, int db, const char *b) {
  load_all();
  char ra[PATH_MAX], rbb[PATH_MAX];
  const char *x = rel_path(da, a, ra, sizeof ra), *y = rel_path(db, b, rbb, sizeof rbb);
  int rc = r_renameat(da, a, db, b);
  if (rc == 0 && (!x) != (!y)) return name_op(DL_FSREC_LOST, rc, x ? x : y, NULL, 0);
  return name_op(DL_FSREC_RENAME, rc, x, y, 0);
}
int unlink(const char *p) {
  load_all();
  char rb[PATH_MAX];
  const char *x = rel_path(AT_FDCWD, p, rb, sizeof rb);
  return name_op(DL_FSREC_UNLINK, r_unlink(p), x, NULL, 0);
}
int unlinkat(int d, const char *p, int fl) {
  load_all();
  char rb[PATH_MAX];
  const char *x = rel_path(d, p, rb, sizeof rb);
  return name_op(fl & AT_REMOVEDIR ? DL_FSREC_RMDIR : DL_FSREC_UNLINK, r_unlinkat(d, p, fl), x, NULL, 0);
}
int remove(const char *p) {
  load_all();
  char rb[PATH_MAX];
  const char *x = rel_path(AT_FDCWD, p, rb, sizeof rb);
  struct stat st;
  int isdir = x && lstat(p, &st) == 0 && S_ISDIR(st.st_mode);
  return name_op(isdir ? DL_FSREC_RMDIR : DL_FSREC_UNLINK, r_remove(p), x, NULL, 0);
}
int mkdir(const char *p, mode_t m) {
  load_all();
  char rb[PATH_MAX];
  const char *x = rel_path(AT_FDCWD, p, rb, sizeof rb);
  return name_op(DL_FSREC_MKDIR, r_mkdir(p, m), x, NULL, 0);
}
int rmdir(const char *p) {
  load_all();
  char rb[PATH_MAX];
  const char *x = rel_path(AT_FDCWD, p, rb, sizeof rb);
  return name_op(DL_FSREC_RMDIR, r_rmdir(p), x, NULL, 0);
}

/* ---------------------------------------------------------------- descriptors --- */

static int mapped(int from, int to) {
  if (to >= 0 && to < DL__FSREC_MAXFD) {
    pthread_mutex_lock(&mu);
    int32_t h = handle_of(from);
    if (fd_handle[to] && fd_handle[to] != h) emit(DL_FSREC_CLOSE, fd_handle[to], to, 0, 0, NULL, NULL, NULL, 0);
    fd_handle[to] = h;
    pthread_mutex_unlock(&mu);
  }
  return to;
}
int dup(int fd) {
  load_all();
  int n = r_dup(fd);
  int e = errno;
  if (n >= 0) mapped(fd, n);
  errno = e;
  return n;
}
int dup2(int fd, int to) {
  load_all();
  int n = r_dup2(fd, to);
  int e = errno;
  if (n >= 0 && n != fd) mapped(fd, n);
  errno = e;
  return n;
}
int dup3(int fd, int to, int fl) {
  load_all();
  int n = r_dup3(fd, to, fl);
  int e = errno;
  if (n >= 0) mapped(fd, n);
  errno = e;
  return n;
}
int fcntl(int fd, int cmd, ...) {
  va_list ap;
  va_start(ap, cmd);
  void *arg = va_arg(ap, void *);
  va_end(ap);
  load_all();
  int rc = r_fcntl(fd, cmd, arg);
  int e = errno;
  if (rc >= 0 && (cmd == F_DUPFD || cmd == F_DUPFD_CLOEXEC)) mapped(fd, rc);
  errno = e;
  return rc;
}
int fcntl64(int fd, int cmd, ...) {
  va_list ap;
  va_start(ap, cmd);
  void *arg = va_arg(ap, void *);
  va_end(ap);
  return fcntl(fd, cmd, arg);
}
