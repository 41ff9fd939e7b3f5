/* isolate.c — checks of untrusted files in a forked child (see isolate.h).
 *
 * HDF5 1.10 trusts the metadata it reads: one flipped bit in a chunked dataset's layout
 * message makes it divide by zero (SIGFPE in H5D__chunk_set_info), and other damage
 * makes it read wild pointers or loop. The verifier of checkpoints and of series files
 * therefore runs in a child process: whatever happens there, the parent gets a status
 * and a message back, and a candidate that crashes the reader is just one more bad file
 * ("unreadable (signal N)") that the search for a valid checkpoint skips.
 *
 * Protocol on the pipe: int32 status, uint32 message length, uint64 payload length, the
 * message bytes, the payload bytes. The child exits with _exit (no atexit handlers, no
 * stdio flush, no HDF5 shutdown of the parent's open files). */
#include "isolate.h"

#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

struct dl__iso_head {
  int32_t status;
  uint32_t msg_len;
  uint64_t out_len;
};

static int dl__write_all(int fd, const void *buf, size_t n) {
  const char *p = buf;
  while (n > 0) {
    ssize_t w = write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return -1;
    p += w;
    n -= (size_t)w;
  }
  return 0;
}

/* Reads up to n bytes; returns the count read (< n only at end of file or error). */
static size_t dl__read_all(int fd, void *buf, size_t n) {
  char *p = buf;
  size_t got = 0;
  while (got < n) {
    ssize_t r = read(fd, p + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += (size_t)r;
  }
  return got;
}

/* Test hook: DILATO_FAULT_VERIFY=signal:N makes the child raise signal N first. */
static int dl__fault_signal(void) {
  const char *e = getenv("DILATO_FAULT_VERIFY");
  if (!e || strncmp(e, "signal:", 7)) return 0;
  return atoi(e + 7);
}

/* Address space of this process now (bytes; 0 if unknown). */
static unsigned long long dl__vm_bytes(void) {
  FILE *f = fopen("/proc/self/statm", "r");
  unsigned long long pages = 0;
  if (f) {
    if (fscanf(f, "%llu", &pages) != 1) pages = 0;
    fclose(f);
  }
  return pages * (unsigned long long)sysconf(_SC_PAGESIZE);
}

#if defined(__SANITIZE_ADDRESS__)
#define DL__ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DL__ASAN 1
#endif
#endif

/* The least address space a check of a checkpoint or series needs beside what the
 * process holds: 32 MiB and 4 times the file (measured: checks of a 1.2 MB checkpoint of
 * 7500 grains failed in HDF5 with up to 16 MiB to spare and passed with 20 MiB). */
#define DL__ISO_MIN_ROOM (32ULL << 20)

static void dl__child(int fd, dl__isolated_fn fn, void *arg, const char *what, long cpu_seconds,
                      size_t out_cap, unsigned long long mem_bytes) {
  signal(SIGTERM, SIG_IGN);
  signal(SIGINT, SIG_IGN);
  signal(SIGUSR1, SIG_IGN);
  signal(SIGPIPE, SIG_DFL);
  if (cpu_seconds > 0) {
    struct rlimit rl = {(rlim_t)cpu_seconds, (rlim_t)cpu_seconds + 1};
    setrlimit(RLIMIT_CPU, &rl);
  }
#ifndef DL__ASAN /* ASan reserves terabytes of address space up front */
  /* HDF5 sizes some buffers from the file (seen by fuzzing: malloc(8 GB) for a damaged
   * object header): cap what the check may add to the address space it inherited */
  if (mem_bytes > 0) {
    unsigned long long vm = dl__vm_bytes();
    if (vm > 0) {
      struct rlimit rl = {(rlim_t)(vm + mem_bytes), (rlim_t)(vm + mem_bytes)};
      setrlimit(RLIMIT_AS, &rl);
    }
  }
#else
  (void)mem_bytes;
#endif
  /* A limit the check cannot be given room under (ulimit -v sets the hard limit too): a
   * check with too little memory fails in HDF5 like a damaged file would, so it is not
   * attempted; the caller gets DL_ERR_NOMEM, which says nothing about the file. */
  {
    struct rlimit cur;
    struct stat fst;
    const unsigned long long vm = dl__vm_bytes();
    const unsigned long long room =
        DL__ISO_MIN_ROOM + (what && stat(what, &fst) == 0 ? 4ULL * (unsigned long long)fst.st_size : 0);
    if (vm > 0 && getrlimit(RLIMIT_AS, &cur) == 0 && cur.rlim_cur != RLIM_INFINITY &&
        (unsigned long long)cur.rlim_cur < vm + room) {
      struct dl_error e = {0};
      dl_error_set(&e, DL_ERR_NOMEM, "the memory limit (%.0f MiB of address space, ulimit -v) leaves %.0f MiB "
                   "beside the %.0f MiB in use, and a check of the file needs at least %.0f MiB",
                   (double)cur.rlim_cur / 1048576.0,
                   (double)cur.rlim_cur > (double)vm ? ((double)cur.rlim_cur - (double)vm) / 1048576.0 : 0.0,
                   (double)vm / 1048576.0, (double)room / 1048576.0);
      struct dl__iso_head h = {(int32_t)DL_ERR_NOMEM, (uint32_t)strnlen(e.msg, sizeof e.msg), 0};
      int bad = dl__write_all(fd, &h, sizeof h) || dl__write_all(fd, e.msg, h.msg_len);
      _exit(bad ? 3 : 0);
    }
  }
  int fs = dl__fault_signal();
  if (fs > 0) {
    signal(fs, SIG_DFL);
    raise(fs);
  }
  struct dl_error err = {0};
  void *out = malloc(out_cap > 0 ? out_cap : 1);
  size_t len = 0;
  enum dl_status st = out ? fn(arg, out, &len, &err)
                          : dl_error_set(&err, DL_ERR_NOMEM, "verifier: out of memory");
  if (len > out_cap) len = out_cap;
  struct dl__iso_head h = {(int32_t)st, (uint32_t)strnlen(err.msg, sizeof err.msg), (uint64_t)len};
  int bad = dl__write_all(fd, &h, sizeof h) || dl__write_all(fd, err.msg, h.msg_len) ||
            (len > 0 && dl__write_all(fd, out, len));
  _exit(bad ? 3 : 0);
}

enum dl_status dl__isolated(dl__isolated_fn fn, void *arg, const char *what, long cpu_seconds,
                            unsigned long long mem_bytes, void *out, size_t out_cap, size_t *out_len,
                            int *signal_out, struct dl_error *err) {
  *out_len = 0;
  if (signal_out) *signal_out = 0;
  int p[2];
  if (pipe(p) != 0) return fn(arg, out, out_len, err);
  fflush(NULL); /* nothing buffered is written twice */
  /* the stop signals stay blocked across the fork until the child ignores them: a
   * job-wide SIGTERM must reach the parent's handler, never end the child's check */
  sigset_t stop, old;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGUSR1);
  sigprocmask(SIG_BLOCK, &stop, &old);
  pid_t pid = fork();
  if (pid < 0) { /* no fork: check in-process, as before */
    sigprocmask(SIG_SETMASK, &old, NULL);
    close(p[0]);
    close(p[1]);
    return fn(arg, out, out_len, err);
  }
  if (pid == 0) {
    close(p[0]);
    signal(SIGTERM, SIG_IGN);
    signal(SIGINT, SIG_IGN);
    signal(SIGUSR1, SIG_IGN);
    sigprocmask(SIG_SETMASK, &old, NULL);
    dl__child(p[1], fn, arg, what, cpu_seconds, out_cap, mem_bytes);
  }
  sigprocmask(SIG_SETMASK, &old, NULL);
  close(p[1]);
  struct dl__iso_head h;
  char msg[DL_ERROR_MSG_MAX];
  size_t got = dl__read_all(p[0], &h, sizeof h);
  int complete = 0;
  if (got == sizeof h && h.msg_len < sizeof msg && h.out_len <= out_cap) {
    size_t m = dl__read_all(p[0], msg, h.msg_len);
    size_t o = h.out_len > 0 ? dl__read_all(p[0], out, (size_t)h.out_len) : 0;
    complete = m == h.msg_len && o == h.out_len;
    msg[m] = '\0';
  }
  /* drain whatever is left so the child can finish */
  char sink[4096];
  while (dl__read_all(p[0], sink, sizeof sink) == sizeof sink) {
  }
  close(p[0]);
  int status = 0;
  pid_t w;
  do {
    w = waitpid(pid, &status, 0);
  } while (w < 0 && errno == EINTR);
  if (w < 0) return dl_error_set(err, DL_ERR_IO, "%s: verifier: waitpid failed: %s", what, strerror(errno));
  if (WIFSIGNALED(status)) {
    int sig = WTERMSIG(status);
    if (signal_out) *signal_out = sig;
    if (sig == SIGXCPU || sig == SIGKILL)
      return dl_error_set(err, DL_ERR_CORRUPT,
                          "%s: unreadable: reading it did not finish within %ld s of CPU time "
                          "(signal %d, %s)", what, cpu_seconds, sig, strsignal(sig));
    return dl_error_set(err, DL_ERR_CORRUPT,
                        "%s: unreadable: reading it crashed the HDF5 library (signal %d, %s); "
                        "the file is damaged", what, sig, strsignal(sig));
  }
  if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: unreadable: the verifier stopped without a verdict (exit %d)",
                        what, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  *out_len = (size_t)h.out_len;
  if (h.status != DL_OK) return dl_error_set(err, (enum dl_status)h.status, "%s", msg);
  if (err) {
    err->status = DL_OK;
    err->msg[0] = '\0';
  }
  return DL_OK;
}
