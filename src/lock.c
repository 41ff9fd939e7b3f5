/* lock.c — one writer per run folder (lock.h): a kernel lock on DIR/lock, backed by a
 * lease in DIR/lease that a heartbeat thread keeps fresh.
 *
 * The kernel lock is flock(2) on DIR/lock, taken without waiting. The kernel drops it
 * when the process dies, however it dies, so a SIGKILL leaves no stale lock on a local
 * disk. It is not HDF5's file locking (which HDF5_USE_FILE_LOCKING=FALSE switches off):
 * it is our own file and our own call. On NFS (Linux turns flock into a POSIX lock that
 * the server arbitrates) and on Lustre mounted with `flock` it holds across nodes; on
 * Lustre with `localflock` it holds only within a node, and with `noflock` (or an NFS
 * mount without a lock manager) flock fails. So the lease: DIR/lease names the holder
 * (host, pid, the pid's start time, when it took the folder, its heartbeat, its state)
 * and is checked by every writer whether or not the kernel lock was granted:
 *   - no lease: the writer creates one with O_EXCL (atomic on local disks, NFS v3+ and
 *     Lustre), so of two writers that both got past the kernel lock only one wins;
 *   - a lease from this host: its holder lives if its pid exists with the same start
 *     time (a reused pid does not count);
 *   - a lease from another host: its holder lives if its heartbeat advances: a live
 *     holder rewrites the lease every DILATO_LEASE_BEAT seconds (default 5) from a
 *     thread, so watching it for two beats tells; a heartbeat older than twelve beats
 *     plus a minute (clock skew) is dead without watching.
 * A live holder refuses the new writer (DL_ERR_BUSY, naming pid, host and start time),
 * except when it is "stopping" (writing its last checkpoint after a signal, which is
 * what a Slurm requeue races): then the new writer waits up to DILATO_LOCK_WAIT seconds
 * (default 120) for it to finish. A holder still "running" is watched for a second
 * first (a signal sent a moment ago has not reached its lease yet). A dead holder's lease is moved to DIR/lease.stale and
 * the folder taken over. At release the lease is removed and the lock dropped. */
#include "lock.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <dirent.h>

#include "dl_fs.h"

#define DL__LOCK_PATH_MAX 4096

struct dl_lock {
  char dir[DL__LOCK_PATH_MAX];
  char lock_path[DL__LOCK_PATH_MAX + 16], lease_path[DL__LOCK_PATH_MAX + 16];
  int fd;                         /* DIR/lock, flock'ed when kernel_lock              */
  int kernel_lock;
  int created;                    /* DIR did not exist before                          */
  struct dl_lease me;
  volatile sig_atomic_t stopping; /* set by dl__lock_stopping (a signal handler)       */
  volatile int quit;              /* tells the heartbeat thread to end                 */
  int have_thread;
  pthread_t thread;
};

/* A forked child (the verifier of restart/isolate.c, a sweep's point before its exec)
 * shares the lock file's open description, and with it the flock: a child that outlived
 * a killed parent would keep the folder locked. So children close the lock files at
 * fork (the parent's descriptor keeps the lock). The one piece of process-wide state
 * here: the descriptors to close, registered under a mutex. */
#define DL__LOCK_MAX_OPEN 64
static int dl__lock_fds[DL__LOCK_MAX_OPEN];
static int dl__lock_nfds = 0, dl__lock_atfork = 0;
static pthread_mutex_t dl__lock_mu = PTHREAD_MUTEX_INITIALIZER;

static void dl__lock_in_child(void) {
  for (int k = 0; k < dl__lock_nfds; k++)
    if (dl__lock_fds[k] >= 0) close(dl__lock_fds[k]);
  dl__lock_nfds = 0;
}

static void dl__lock_register(int fd, int add) {
  pthread_mutex_lock(&dl__lock_mu);
  if (!dl__lock_atfork) dl__lock_atfork = pthread_atfork(NULL, NULL, dl__lock_in_child) == 0;
  if (add && dl__lock_nfds < DL__LOCK_MAX_OPEN) {
    dl__lock_fds[dl__lock_nfds++] = fd;
  } else if (!add) {
    for (int k = 0; k < dl__lock_nfds; k++)
      if (dl__lock_fds[k] == fd) dl__lock_fds[k] = dl__lock_fds[--dl__lock_nfds];
  }
  pthread_mutex_unlock(&dl__lock_mu);
}

static double dl__now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void dl__nap(double s) {
  struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

static double dl__env_seconds(const char *name, double dflt, double lo, double hi) {
  const char *v = getenv(name);
  if (!v || !*v) return dflt;
  char *end;
  double x = strtod(v, &end);
  return (*end || !(x >= lo && x <= hi)) ? dflt : x;
}

static double dl__beat(void) { return dl__env_seconds("DILATO_LEASE_BEAT", 5.0, 0.05, 3600.0); }

/* Start time of a process in clock ticks since boot (/proc/PID/stat field 22), -1 if
 * there is no such process. */
static long long dl__pid_start(long pid) {
  char path[64], buf[1024];
  snprintf(path, sizeof path, "/proc/%ld/stat", pid);
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  ssize_t n = read(fd, buf, sizeof buf - 1);
  close(fd);
  if (n <= 0) return -1;
  buf[n] = 0;
  char *p = strrchr(buf, ')'); /* the command name may hold spaces and parentheses */
  if (!p) return -1;
  p++;
  for (int field = 3; field < 22 && p; field++) p = strchr(p + 1, ' '); /* field 3 follows ") " */
  return p ? strtoll(p + 1, NULL, 10) : -1;
}

/* The lease as text: key = value lines, like status.txt. */
static int dl__lease_text(const struct dl_lease *l, char *buf, size_t size) {
  char when[64];
  time_t t = (time_t)l->start;
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return snprintf(buf, size,
                  "# dilato run-folder lease: the process that writes this folder (docs/robustness.md)\n"
                  "host = %s\npid = %ld\npid_start = %lld\nstart = %.3f\nstart_utc = %s\n"
                  "heartbeat = %.3f\nbeat = %.3f\nstate = %s\nkernel_lock = %d\nrunner = %s\n",
                  l->host, l->pid, l->pid_start, l->start, when, l->heartbeat, l->beat, l->state,
                  l->kernel_lock, l->runner);
}

/* Read a lease: 1 read, 0 missing, -1 unreadable or not a lease (treated as missing by
 * the caller only after it has been moved aside). */
static int dl__lease_read(const char *path, struct dl_lease *l) {
  memset(l, 0, sizeof *l);
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? 0 : -1;
  char buf[4096];
  ssize_t n = read(fd, buf, sizeof buf - 1);
  close(fd);
  if (n <= 0) return -1;
  buf[n] = 0;
  int got = 0;
  for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) {
    char key[32], val[512];
    if (line[0] == '#' || sscanf(line, "%31s = %511[^\n]", key, val) != 2) continue;
    if (!strcmp(key, "host")) snprintf(l->host, sizeof l->host, "%.255s", val), got |= 1;
    else if (!strcmp(key, "pid")) l->pid = strtol(val, NULL, 10), got |= 2;
    else if (!strcmp(key, "pid_start")) l->pid_start = strtoll(val, NULL, 10);
    else if (!strcmp(key, "start")) l->start = strtod(val, NULL), got |= 4;
    else if (!strcmp(key, "heartbeat")) l->heartbeat = strtod(val, NULL), got |= 8;
    else if (!strcmp(key, "beat")) l->beat = strtod(val, NULL);
    else if (!strcmp(key, "state")) snprintf(l->state, sizeof l->state, "%.15s", val);
    else if (!strcmp(key, "kernel_lock")) l->kernel_lock = atoi(val);
    else if (!strcmp(key, "runner")) snprintf(l->runner, sizeof l->runner, "%.255s", val);
  }
  if (!(l->beat > 0)) l->beat = 5.0;
  return got == 15 ? 1 : -1;
}

void dl__lease_describe(const struct dl_lease *l, char *buf, size_t size) {
  char when[64];
  time_t t = (time_t)l->start;
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm);
  double age = dl__now() - l->heartbeat;
  snprintf(buf, size, "pid %ld on %s, started %s, heartbeat %.0f s ago%s%s%s%s", l->pid, l->host, when,
           age > 0 ? age : 0, l->state[0] && strcmp(l->state, "running") ? ", " : "",
           l->state[0] && strcmp(l->state, "running") ? l->state : "", l->runner[0] ? ", runner " : "",
           l->runner);
}

static void dl__hostname(char *buf, size_t size) {
  if (gethostname(buf, size - 1) != 0 || !buf[0]) snprintf(buf, size, "unknown-host");
  buf[size - 1] = 0;
  for (char *p = buf; *p; p++)
    if (*p == ' ' || *p == '\n') *p = '_';
}

/* Is the holder of a lease from this host alive? */
static int dl__local_alive(const struct dl_lease *l) {
  if (l->pid <= 0) return 0;
  if (kill((pid_t)l->pid, 0) != 0 && errno == ESRCH) return 0;
  long long s = dl__pid_start(l->pid);
  if (s < 0) return kill((pid_t)l->pid, 0) == 0 || errno == EPERM; /* no /proc: the pid alone */
  return l->pid_start <= 0 || s == l->pid_start;
}

/* The heartbeat rule of a lease from another host, for a reader: fresh enough? */
static int dl__remote_fresh(const struct dl_lease *l) {
  return dl__now() - l->heartbeat <= 12.0 * l->beat + 60.0;
}

int dl__lock_probe(const char *dir, struct dl_lease *holder) {
  char path[DL__LOCK_PATH_MAX + 16], host[256];
  struct dl_lease l;
  if (holder) memset(holder, 0, sizeof *holder);
  if (snprintf(path, sizeof path, "%s/" DL_LEASE_FILE, dir) >= (int)sizeof path) return 0;
  if (dl__lease_read(path, &l) != 1) return 0;
  if (holder) *holder = l;
  dl__hostname(host, sizeof host);
  return !strcmp(l.host, host) ? dl__local_alive(&l) : dl__remote_fresh(&l);
}

/* The same holder (start is written to the millisecond)? */
static int dl__same_holder(const struct dl_lease *a, const struct dl_lease *b) {
  return a->pid == b->pid && !strcmp(a->host, b->host) && a->start - b->start < 0.002 &&
         b->start - a->start < 0.002;
}

/* Write our lease over the current one (tmp + rename; a heartbeat needs no fsync). */
static int dl__lease_rewrite(struct dl_lock *lk) {
  char tmp[DL__LOCK_PATH_MAX + 48], text[2048];
  snprintf(tmp, sizeof tmp, "%s.tmp-%ld", lk->lease_path, lk->me.pid);
  int n = dl__lease_text(&lk->me, text, sizeof text);
  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  int bad = write(fd, text, (size_t)n) != (ssize_t)n;
  bad |= close(fd) != 0;
  if (bad || rename(tmp, lk->lease_path) != 0) {
    unlink(tmp);
    return -1;
  }
  return 0;
}

static void *dl__heartbeat(void *arg) {
  struct dl_lock *lk = arg;
  const double beat = lk->me.beat, slice = beat < 0.05 ? beat : 0.05;
  double last = dl__now();
  int stopping = 0;
  while (!lk->quit) {
    dl__nap(slice);
    const double t = dl__now();
    if (lk->stopping && !stopping) {
      stopping = 1;
      snprintf(lk->me.state, sizeof lk->me.state, "stopping");
    } else if (t - last < beat) {
      continue;
    }
    /* still ours? (a writer on another node that judged us dead has taken over: then
     * leave its lease alone) */
    struct dl_lease cur;
    if (dl__lease_read(lk->lease_path, &cur) == 1 && !dl__same_holder(&cur, &lk->me)) continue;
    lk->me.heartbeat = t;
    dl__lease_rewrite(lk);
    last = t;
  }
  return NULL;
}

void dl__lock_stopping(struct dl_lock *lk) {
  if (lk) lk->stopping = 1;
}

/* Is the lease at lk->lease_path (just read into *l) held by a live process? For
 * another host, watch its heartbeat for two beats. */
static int dl__holder_alive(struct dl_lock *lk, struct dl_lease *l) {
  if (!strcmp(l->host, lk->me.host)) {
    if (l->pid == lk->me.pid) /* this process (another run of a program that embeds dl_run), or a reused pid */
      return l->pid_start > 0 && l->pid_start == lk->me.pid_start;
    return dl__local_alive(l);
  }
  if (!dl__remote_fresh(l)) return 0;
  const double until = dl__now() + 2.0 * l->beat + 1.0;
  while (dl__now() < until) {
    dl__nap(0.1);
    struct dl_lease again;
    int r = dl__lease_read(lk->lease_path, &again);
    if (r != 1) return 1; /* released or replaced meanwhile: look again from the start */
    if (again.heartbeat != l->heartbeat || again.pid != l->pid || strcmp(again.host, l->host)) {
      *l = again;
      return 1;
    }
  }
  return 0;
}

static void dl__lock_free(struct dl_lock *lk) {
  if (lk->fd >= 0) {
    dl__lock_register(lk->fd, 0);
    close(lk->fd);
  }
  free(lk);
}

enum dl_status dl__lock_take(const char *dir, struct dl_lock **out, char *note, size_t note_size,
                             struct dl_error *err) {
  *out = NULL;
  if (note && note_size) note[0] = 0;
  struct dl_lock *lk = calloc(1, sizeof *lk);
  if (!lk) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  lk->fd = -1;
  if (snprintf(lk->dir, sizeof lk->dir, "%s", dir) >= (int)sizeof lk->dir) {
    free(lk);
    return dl_error_set(err, DL_ERR_ARG, "%s: path too long", dir);
  }
  snprintf(lk->lock_path, sizeof lk->lock_path, "%s/" DL_LOCK_FILE, dir);
  snprintf(lk->lease_path, sizeof lk->lease_path, "%s/" DL_LEASE_FILE, dir);
  lk->created = !dl__path_exists(dir);
  struct dl_error e = {0};
  if (dl__mkdir_p(dir, &e) != DL_OK) {
    int e2 = errno;
    free(lk);
    return dl_error_set(err, DL_ERR_IO, "cannot create output folder %s: %s", dir, strerror(e2));
  }
  dl__hostname(lk->me.host, sizeof lk->me.host);
  lk->me.pid = (long)getpid();
  lk->me.pid_start = dl__pid_start(lk->me.pid);
  lk->me.beat = dl__beat();
  snprintf(lk->me.state, sizeof lk->me.state, "running");
  const char *runner = getenv("DILATO_RUNNER");
  snprintf(lk->me.runner, sizeof lk->me.runner, "%s", runner ? runner : "");
  for (char *p = lk->me.runner; *p; p++)
    if (*p == '\n') *p = ' ';
  const double wait = dl__env_seconds("DILATO_LOCK_WAIT", 120.0, 0.0, 1e6);
  const double t0 = dl__now();
  char who[1024], kernel_why[256] = "", waited[1024] = "";
  double unnamed_since = -1; /* the kernel lock is held but no lease names its holder yet */
  for (;;) {
    /* 1. the kernel lock */
    if (lk->fd < 0 && (lk->fd = open(lk->lock_path, O_RDWR | O_CREAT | O_CLOEXEC, 0644)) >= 0)
      dl__lock_register(lk->fd, 1);
    if (lk->fd < 0) {
      enum dl_status st = dl_error_set(err, DL_ERR_IO, "%s: cannot open the run folder's lock file: %s",
                                       lk->lock_path, strerror(errno));
      dl__lock_release(lk);
      return st;
    }
    lk->kernel_lock = 0;
    int held = 0;
    if (!kernel_why[0]) {
      if (flock(lk->fd, LOCK_EX | LOCK_NB) == 0) {
        struct stat a, b; /* the file we locked must still be DIR/lock */
        if (fstat(lk->fd, &a) != 0 || stat(lk->lock_path, &b) != 0 || a.st_ino != b.st_ino ||
            a.st_dev != b.st_dev) {
          dl__lock_register(lk->fd, 0);
          close(lk->fd);
          lk->fd = -1;
          continue;
        }
        lk->kernel_lock = 1;
      } else if (errno == EWOULDBLOCK || errno == EINTR) {
        held = 1;
      } else { /* ENOLCK, EOPNOTSUPP, ENOSYS, EINVAL: no kernel lock here; the lease alone */
        snprintf(kernel_why, sizeof kernel_why, "%s", strerror(errno));
      }
    }
    lk->me.kernel_lock = lk->kernel_lock;
    /* 2. the lease */
    struct dl_lease l;
    int r = dl__lease_read(lk->lease_path, &l);
    int alive = 0;
    if (r == 1) alive = dl__holder_alive(lk, &l);
    if (held && (r != 1 || !alive)) {
      /* a holder between its kernel lock and its lease, or between removing its lease
       * and dropping the lock: look again for a few seconds */
      if (unnamed_since < 0) unnamed_since = dl__now();
      if (dl__now() - unnamed_since < 3.0) {
        dl__nap(0.05);
        continue;
      }
      snprintf(who, sizeof who, "a process that holds %.900s but names itself in no lease", lk->lock_path);
    } else if (alive) {
      dl__lease_describe(&l, who, sizeof who);
      alive = 1;
    }
    if (alive || held) {
      if (lk->kernel_lock) flock(lk->fd, LOCK_UN);
      lk->kernel_lock = 0;
      /* a holder that got its signal a moment ago has not said "stopping" yet: give it
       * a second before refusing */
      if (r == 1 && strcmp(l.state, "stopping") && dl__now() - t0 < 1.0 && wait > 0) {
        dl__nap(0.05);
        continue;
      }
      if (r == 1 && !strcmp(l.state, "stopping") && dl__now() - t0 < wait) {
        dl__nap(0.1); /* the holder is writing its last checkpoint: wait for it */
        snprintf(waited, sizeof waited, "%s", who);
        continue;
      }
      enum dl_status st =
          dl_error_set(err, DL_ERR_BUSY,
                       "%s is being written by another run (%s); nothing was touched. One writer per run "
                       "folder: wait for it to end (or stop it: it checkpoints and exits 75), then rerun%s",
                       dir, who, r == 1 && !strcmp(l.state, "stopping") ? " (waited for its last checkpoint; "
                       "DILATO_LOCK_WAIT sets how long)" : "");
      dl__lock_release(lk);
      return st;
    }
    if (r != 0) {
      /* a stale lease (its holder is gone) or an unreadable one: keep it aside */
      char stale[DL__LOCK_PATH_MAX + 32];
      snprintf(stale, sizeof stale, "%s.stale", lk->lease_path);
      if (rename(lk->lease_path, stale) != 0 && errno != ENOENT) {
        enum dl_status st = dl_error_set(err, DL_ERR_IO, "%s: cannot move a stale lease aside: %s",
                                         lk->lease_path, strerror(errno));
        dl__lock_release(lk);
        return st;
      }
      if (note && note_size) {
        if (r == 1) {
          dl__lease_describe(&l, who, sizeof who);
          snprintf(note, note_size, "the previous writer of %s (%s) is gone: taking the folder over "
                   "(its lease is kept as %s)", dir, who, stale);
        } else {
          snprintf(note, note_size, "%s was not a readable lease: moved to %s", lk->lease_path, stale);
        }
      }
    }
    /* 3. our lease, created exclusively: of two writers that got here, one wins */
    lk->me.start = lk->me.heartbeat = dl__now();
    int fd = open(lk->lease_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == EEXIST) { /* another writer just made one: judge it */
        if (lk->kernel_lock) flock(lk->fd, LOCK_UN);
        dl__nap(0.02);
        continue;
      }
      enum dl_status st = dl_error_set(err, DL_ERR_IO, "%s: cannot write the run folder's lease: %s",
                                       lk->lease_path, strerror(errno));
      dl__lock_release(lk);
      return st;
    }
    char text[2048];
    int n = dl__lease_text(&lk->me, text, sizeof text);
    int bad = write(fd, text, (size_t)n) != (ssize_t)n;
    bad |= fsync(fd) != 0 && errno != EINVAL;
    bad |= close(fd) != 0;
    if (bad) {
      int e2 = errno;
      unlink(lk->lease_path);
      enum dl_status st = dl_error_set(err, DL_ERR_IO, "%s: cannot write the run folder's lease: %s",
                                       lk->lease_path, strerror(e2 ? e2 : EIO));
      dl__lock_release(lk);
      return st;
    }
    break;
  }
  if (waited[0] && note && note_size && !note[0])
    snprintf(note, note_size, "waited %.1f s for the previous writer of %s (%s) to write its last checkpoint",
             dl__now() - t0, dir, waited);
  if (kernel_why[0] && note && note_size && !note[0])
    snprintf(note, note_size, "warning: no kernel lock on %s (flock: %s): the lease alone keeps a second "
             "writer out (docs/robustness.md)", lk->lock_path, kernel_why);
  if (pthread_create(&lk->thread, NULL, dl__heartbeat, lk) == 0) lk->have_thread = 1;
  *out = lk;
  return DL_OK;
}

/* Only "lock" (and perhaps our lease) in a folder we created? */
static int dl__only_lock_left(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return 0;
  struct dirent *e;
  int other = 0;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, DL_LOCK_FILE)) other = 1;
  closedir(d);
  return !other;
}

void dl__lock_release(struct dl_lock *lk) {
  if (!lk) return;
  if (lk->have_thread) {
    lk->quit = 1;
    pthread_join(lk->thread, NULL);
    lk->have_thread = 0;
  }
  if (lk->me.start > 0) { /* we wrote a lease: remove it if it is still ours */
    struct dl_lease cur;
    if (dl__lease_read(lk->lease_path, &cur) == 1 && dl__same_holder(&cur, &lk->me)) unlink(lk->lease_path);
  }
  if (lk->created && lk->me.start > 0 && dl__only_lock_left(lk->dir)) {
    /* a folder this lock created for a run that wrote nothing: leave no trace; a
     * writer that opened the lock file meanwhile sees another inode and retries */
    unlink(lk->lock_path);
    rmdir(lk->dir);
  }
  dl__lock_free(lk);
}
