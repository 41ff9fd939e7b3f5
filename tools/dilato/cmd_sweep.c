/* cmd_sweep.c — `dilato sweep`: parameter sweeps on this machine or under Slurm.
 *
 *   expand SWEEP.cfg --out DIR       validate every point, write DIR/points/<p>/scene.cfg
 *                                    and DIR/index.tsv (src/sweep.c)
 *   slurm  SWEEP.cfg --out DIR ...   expand, then write DIR/sweep.sbatch: a job array, one
 *                                    task per point, that checkpoints on a signal before
 *                                    the walltime and requeues itself (exit 75)
 *   local  SWEEP.cfg --out DIR -j K  expand, then run the points here, K at a time
 *   status DIR                       one line per point: parameters, cycles done/planned,
 *                                    state, last checkpoint
 *
 * Every attempt at a point, local or under Slurm, is the same command
 * `dilato run POINT/scene.cfg --out POINT`, which resumes from POINT/restart/. Each
 * attempt appends to POINT/run.log; POINT/running says who runs it (removed at the end)
 * and POINT/exit holds the exit status of the last attempt ("STATUS EPOCH WHERE"). A
 * point folder is a run folder, so the one writer of a point is the holder of its lock
 * and lease (src/lock.h): `status` asks the lease first, `local` skips a point whose
 * lease is held, and an attempt refused because another process writes the point (exit
 * 5) records nothing. The runner names itself to the lease through DILATO_RUNNER. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#pragma GCC diagnostic ignored "-Wformat-truncation" /* paths are bounded by PATH_MAX */
#include "cli.h"
#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/sweep.h"
#include "dl_fs.h"
#include "lock.h"

static const char *dl__sweep_help =
    "usage: dilato sweep <expand|slurm|local|status> ...\n"
    "\n"
    "  dilato sweep expand SWEEP.cfg --out DIR [--update]\n"
    "      Validate every point of the sweep and write DIR/points/<point>/scene.cfg and\n"
    "      DIR/index.tsv (point, folder, varied parameters). An invalid point is refused\n"
    "      before anything is written. Expanding again into DIR keeps every run: identical\n"
    "      scenes are left alone; a changed scene is refused, unless only run-length/output\n"
    "      settings changed and --update is given.\n"
    "  dilato sweep slurm SWEEP.cfg --out DIR [--partition P] [--time T] [--threads N]\n"
    "                     [--signal-seconds S] [--submit]\n"
    "      Expand, then write DIR/sweep.sbatch: a job array with one task per point, each\n"
    "      running `dilato run POINT/scene.cfg --out POINT`; Slurm signals the task S\n"
    "      seconds (default 120) before its time limit, dilato checkpoints and exits 75,\n"
    "      and the task requeues itself and resumes. --submit runs sbatch on it.\n"
    "  dilato sweep local SWEEP.cfg --out DIR [-j K] [--threads N]\n"
    "      Expand, then run the points that are not done on this machine, K at a time\n"
    "      (default 1), N threads each (default 1). Rerun to continue; SIGINT/SIGTERM\n"
    "      make every running point checkpoint (exit 75).\n"
    "  dilato sweep status DIR\n"
    "      Table of points: parameters, cycles done / planned, state (pending, running,\n"
    "      stopped, done, failed and its message), time of the last checkpoint.\n"
    "\n"
    "Sweep file format, cluster recipe: docs/sweep.md.\n"
    "Exit status: 0 ok (local: every point done), 1 error or a point failed, 2 usage,\n"
    "5 local: the points not done are being run by another process (their lease is held),\n"
    "75 local run stopped by a signal (points checkpointed).\n";

static int dl__usage_err(const char *fmt, const char *arg) {
  fprintf(stderr, "dilato sweep: ");
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n(see `dilato sweep --help`)\n");
  return DL_EXIT_USAGE;
}

/* First line of a small file into buf ("" when missing). */
static void dl__read_line(const char *path, char *buf, size_t n) {
  buf[0] = 0;
  FILE *f = fopen(path, "r");
  if (!f) return;
  if (!fgets(buf, (int)n, f)) buf[0] = 0;
  fclose(f);
  buf[strcspn(buf, "\n")] = 0;
}

/* The last error line of a run log: the last "dilato: " line that is not a routine
 * checkpoint/resume/done line. */
static void dl__last_error(const char *log, char *buf, size_t n) {
  buf[0] = 0;
  FILE *f = fopen(log, "r");
  if (!f) return;
  char line[2048];
  static const char *routine[] = {"dilato: periodic checkpoint", "dilato: timed checkpoint",
                                  "dilato: final checkpoint", "dilato: signal checkpoint",
                                  "dilato: postmortem checkpoint", "dilato: resuming from",
                                  "dilato: done:", "dilato: skipped bad"};
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "dilato: ", 8)) continue;
    int skip = 0;
    for (size_t k = 0; k < sizeof routine / sizeof *routine; k++)
      if (!strncmp(line, routine[k], strlen(routine[k]))) skip = 1;
    if (skip) continue;
    line[strcspn(line, "\n")] = 0;
    snprintf(buf, n, "%s", line + 8);
  }
  fclose(f);
}

/* Load + expand (shared by expand, slurm, local). */
static int dl__expand(const char *sweep, const char *out, int update, int quiet, struct dl_sweep *sw) {
  struct dl_error err = {0};
  if (dl_sweep_load(sweep, sw, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  if (dl__mkdir_p(out, NULL)) {
    fprintf(stderr, "dilato sweep: cannot create %s: %s\n", out, strerror(errno));
    dl_sweep_free(sw);
    return DL_EXIT_FAIL;
  }
  static char report[1 << 16];
  if (dl_sweep_write(sw, out, update, report, sizeof report, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep: %s\n", err.msg);
    dl_sweep_free(sw);
    return DL_EXIT_FAIL;
  }
  if (!quiet) fputs(report, stdout);
  return DL_EXIT_OK;
}

/* Options shared by the sub-commands. */
struct dl__sopt {
  const char *out, *partition, *time;
  int threads, jobs, update, submit;
  long signal_seconds;
};

static int dl__parse(int argc, char **argv, struct dl__sopt *o) {
  static const struct option lo[] = {{"out", 1, 0, 'o'},     {"partition", 1, 0, 'p'},
                                     {"time", 1, 0, 'T'},    {"threads", 1, 0, 't'},
                                     {"jobs", 1, 0, 'j'},    {"update", 0, 0, 'U'},
                                     {"submit", 0, 0, 'S'},  {"signal-seconds", 1, 0, 's'},
                                     {"help", 0, 0, 'h'},    {0, 0, 0, 0}};
  memset(o, 0, sizeof *o);
  o->threads = 1;
  o->jobs = 1;
  o->signal_seconds = 120;
  optind = 1;
  opterr = 0;
  int c;
  char *end;
  while ((c = getopt_long(argc, argv, "o:j:h", lo, NULL)) != -1) {
    switch (c) {
      case 'o': o->out = optarg; break;
      case 'p': o->partition = optarg; break;
      case 'T': o->time = optarg; break;
      case 't':
        o->threads = (int)strtol(optarg, &end, 10);
        if (*end || o->threads < 1 || o->threads > 1024)
          return dl__usage_err("--threads %s: must be an integer in [1, 1024]", optarg);
        break;
      case 'j':
        o->jobs = (int)strtol(optarg, &end, 10);
        if (*end || o->jobs < 1 || o->jobs > 4096)
          return dl__usage_err("-j %s: must be an integer in [1, 4096]", optarg);
        break;
      case 's':
        o->signal_seconds = strtol(optarg, &end, 10);
        if (*end || o->signal_seconds < 1 || o->signal_seconds > 65535)
          return dl__usage_err("--signal-seconds %s: must be an integer in [1, 65535]", optarg);
        break;
      case 'U': o->update = 1; break;
      case 'S': o->submit = 1; break;
      case 'h': fputs(dl__sweep_help, stdout); return -1;
      default: return dl__usage_err("unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  return 0;
}

/* ------------------------------------------------------------------ slurm */

static int dl__shell_safe(const char *s) {
  return !strpbrk(s, "'\n");
}

/* The program a point runs: the launcher that started us (it blocks the stop signals
 * before the dynamic loader runs: tools/launcher/launcher.c), else this binary. */
static char *dl__self(char *buf) {
  const char *l = getenv("DILATO_LAUNCHER");
  if (l && *l && access(l, X_OK) == 0 && realpath(l, buf)) return buf;
  return realpath("/proc/self/exe", buf);
}

static int dl__slurm(const char *sweep, struct dl__sopt *o) {
  struct dl_sweep sw;
  int rc = dl__expand(sweep, o->out, o->update, 0, &sw);
  if (rc) return rc;
  char dir[PATH_MAX], self[PATH_MAX], path[PATH_MAX + 32];
  if (!realpath(o->out, dir) || !dl__self(self)) {
    fprintf(stderr, "dilato sweep: cannot resolve %s or the dilato binary: %s\n", o->out, strerror(errno));
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  if (!dl__shell_safe(dir) || !dl__shell_safe(self) || (o->partition && strpbrk(o->partition, " \n'")) ||
      (o->time && strpbrk(o->time, " \n'"))) {
    fprintf(stderr, "dilato sweep: a path or option holds a quote, space or newline: not written\n");
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  snprintf(path, sizeof path, "%s/slurm", dir);
  dl__mkdir_p(path, NULL);
  snprintf(path, sizeof path, "%s/sweep.sbatch", dir);
  FILE *f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "dilato sweep: cannot write %s: %s\n", path, strerror(errno));
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  fprintf(f,
          "#!/bin/bash\n"
          "# sweep.sbatch — written by `dilato sweep slurm %s`: one array task per point.\n"
          "# Every attempt runs the same `dilato run POINT/scene.cfg --out POINT`, which resumes\n"
          "# from POINT/restart/. Slurm sends USR1 to this script %ld s before the time limit\n"
          "# (--signal=B:USR1@%ld); the script passes it on, dilato finishes its step, writes a\n"
          "# checkpoint and exits 75, and the script requeues its own task. SIGTERM (scancel,\n"
          "# preemption) is passed on too but does not requeue: a preempted job is requeued by\n"
          "# Slurm (--requeue), a cancelled one stays cancelled. Submit: sbatch %s\n"
          "#SBATCH --job-name=dilato-sweep\n"
          "#SBATCH --array=0-%ld\n"
          "#SBATCH --output=%s/slurm/%%A_%%a.out\n"
          "#SBATCH --open-mode=append\n"
          "#SBATCH --signal=B:USR1@%ld\n"
          "#SBATCH --requeue\n"
          "#SBATCH --ntasks=1\n"
          "#SBATCH --cpus-per-task=%d\n",
          sweep, o->signal_seconds, o->signal_seconds, path, sw.npoints - 1, dir, o->signal_seconds,
          o->threads);
  if (o->partition) fprintf(f, "#SBATCH --partition=%s\n", o->partition);
  if (o->time) fprintf(f, "#SBATCH --time=%s\n", o->time);
  fprintf(f, "set -u\nDILATO='%s'\nSWEEP='%s'\nTHREADS=%d\nPOINTS=(", self, dir, o->threads);
  for (long p = 0; p < sw.npoints; p++) fprintf(f, "%s%s", p ? " " : "", sw.points[p].name);
  fprintf(f,
          ")\n"
          "P=\"$SWEEP/points/${POINTS[$SLURM_ARRAY_TASK_ID]}\"\n"
          "task=\"${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"\n"
          "got=''\n"
          "pid=''\n"
          "trap 'got=USR1; [ -n \"$pid\" ] && kill -USR1 $pid 2>/dev/null' USR1\n"
          "trap 'got=TERM; [ -n \"$pid\" ] && kill -TERM $pid 2>/dev/null' TERM\n"
          "export DILATO_RUNNER=\"slurm $SLURM_JOB_ID $task\"\n"
          "echo \"slurm $SLURM_JOB_ID $task $(hostname) $(date +%%s)\" > \"$P/running\"\n"
          "echo \"=== $(date '+%%F %%T') slurm job $SLURM_JOB_ID (task $task, restart "
          "${SLURM_RESTART_COUNT:-0}) on $(hostname)\" >> \"$P/run.log\"\n"
          "\"$DILATO\" run \"$P/scene.cfg\" --out \"$P\" --threads \"$THREADS\" >> \"$P/run.log\" 2>&1 &\n"
          "pid=$!\n"
          "[ -n \"$got\" ] && kill -$got $pid 2>/dev/null\n"
          "while kill -0 $pid 2>/dev/null; do wait $pid; done\n"
          "wait $pid\n"
          "rc=$?\n"
          "if [ $rc -eq 5 ]; then\n"
          "  echo \"=== another process writes $P (exit 5): this attempt touched nothing\" >> \"$P/run.log\"\n"
          "  exit 5\n"
          "fi\n"
          "rm -f \"$P/running\"\n"
          "echo \"$rc $(date +%%s) slurm $SLURM_JOB_ID\" > \"$P/exit\"\n"
          "if [ $rc -eq 75 ] && [ \"$got\" != TERM ]; then\n"
          "  echo \"=== checkpointed (exit 75): requeueing job $SLURM_JOB_ID\" >> \"$P/run.log\"\n"
          "  scontrol requeue \"$SLURM_JOB_ID\" && exit 0\n"
          "  echo \"=== scontrol requeue failed: rerun this task by hand\" >> \"$P/run.log\"\n"
          "fi\n"
          "exit $rc\n");
  int bad = ferror(f);
  if (fclose(f) || bad) {
    fprintf(stderr, "dilato sweep: writing %s failed\n", path);
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  chmod(path, 0755);
  printf("wrote %s (%ld array tasks)\n", path, sw.npoints);
  dl_sweep_free(&sw);
  if (!o->submit) {
    printf("submit with: sbatch %s\n", path);
    return DL_EXIT_OK;
  }
  fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    execlp("sbatch", "sbatch", path, (char *)NULL);
    fprintf(stderr, "dilato sweep: cannot run sbatch: %s\n", strerror(errno));
    _exit(127);
  }
  int st = 0;
  if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st)) {
    fprintf(stderr, "dilato sweep: sbatch %s failed\n", path);
    return DL_EXIT_FAIL;
  }
  return DL_EXIT_OK;
}

/* ------------------------------------------------------------------ local */

static volatile sig_atomic_t dl__sweep_signal = 0;
static void dl__sweep_on_signal(int sig) { dl__sweep_signal = sig; }

static int dl__local(const char *sweep, struct dl__sopt *o) {
  struct dl_sweep sw;
  int rc = dl__expand(sweep, o->out, o->update, 0, &sw);
  if (rc) return rc;
  char self[PATH_MAX], host[256] = "localhost";
  if (!dl__self(self)) {
    fprintf(stderr, "dilato sweep: cannot find the dilato binary: %s\n", strerror(errno));
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  gethostname(host, sizeof host - 1);
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__sweep_on_signal; /* no SA_RESTART: waitpid returns EINTR */
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  pid_t *pids = calloc((size_t)sw.npoints, sizeof *pids);
  double *t0 = calloc((size_t)sw.npoints, sizeof *t0);
  if (!pids || !t0) {
    free(pids);
    free(t0);
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  long next = 0, running = 0, ndone = 0, nfail = 0, nstop = 0, nskip = 0, nbusy = 0;
  int forwarded = 0;
  char path[PATH_MAX + 64], line[256];
  for (;;) {
    if (dl__sweep_signal && !forwarded) {
      for (long p = 0; p < sw.npoints; p++)
        if (pids[p] > 0) kill(pids[p], dl__sweep_signal);
      forwarded = (int)dl__sweep_signal; /* which signal, for the points it ends */
      fprintf(stderr, "dilato sweep: signal %d: running points checkpoint and stop\n",
              (int)dl__sweep_signal);
    }
    while (!dl__sweep_signal && running < o->jobs && next < sw.npoints) {
      long p = next++;
      const char *nm = sw.points[p].name;
      snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/exit", o->out, nm);
      dl__read_line(path, line, sizeof line);
      if (line[0] == '0' && line[1] == ' ') {
        nskip++;
        continue;
      }
      char scene[PATH_MAX + 64], pdir[PATH_MAX + 64], log[PATH_MAX + 64], th[16];
      dl_sweep_point_dir(o->out, nm, pdir, sizeof pdir);
      struct dl_lease holder;
      if (dl__lock_probe(pdir, &holder)) { /* another runner has it: leave it alone */
        char who[1200];
        dl__lease_describe(&holder, who, sizeof who);
        printf("%s: being run by another process (%s): skipped\n", nm, who);
        fflush(stdout);
        nbusy++;
        continue;
      }
      snprintf(scene, sizeof scene, "%s/scene.cfg", pdir);
      snprintf(log, sizeof log, "%s/run.log", pdir);
      snprintf(th, sizeof th, "%d", o->threads);
      FILE *lf = fopen(log, "a");
      if (lf) {
        time_t now = time(NULL);
        char ts[64];
        strftime(ts, sizeof ts, "%F %T", localtime(&now));
        fprintf(lf, "=== %s local run on %s\n", ts, host);
        fclose(lf);
      }
      fflush(NULL);
      /* the child starts with the stop signals blocked (its program unblocks them once
       * its handler is in place), so one we pass on at once is not lost or fatal */
      sigset_t stopset, oldset;
      sigemptyset(&stopset);
      sigaddset(&stopset, SIGTERM);
      sigaddset(&stopset, SIGINT);
      sigaddset(&stopset, SIGUSR1);
      sigprocmask(SIG_BLOCK, &stopset, &oldset);
      pid_t pid = fork();
      if (pid != 0) sigprocmask(SIG_SETMASK, &oldset, NULL);
      if (pid == 0) {
        signal(SIGINT, SIG_DFL);
        char runner[300];
        snprintf(runner, sizeof runner, "local sweep %ld on %s", (long)getppid(), host);
        setenv("DILATO_RUNNER", runner, 1);
        FILE *l = freopen(log, "a", stdout);
        if (l) dup2(fileno(stdout), 2);
        execl(self, "dilato", "run", scene, "--out", pdir, "--threads", th, (char *)NULL);
        fprintf(stderr, "dilato: cannot run %s: %s\n", self, strerror(errno));
        _exit(127);
      }
      if (pid < 0) {
        fprintf(stderr, "dilato sweep: fork: %s\n", strerror(errno));
        nfail++;
        continue;
      }
      pids[p] = pid;
      struct timespec ts;
      clock_gettime(CLOCK_MONOTONIC, &ts);
      t0[p] = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
      running++;
      snprintf(path, sizeof path, "%s/running", pdir);
      FILE *rf = fopen(path, "w");
      if (rf) {
        fprintf(rf, "local %ld %s %ld\n", (long)pid, host, (long)time(NULL));
        fclose(rf);
      }
      printf("%s: started (%s)\n", nm, sw.points[p].text ? pdir : "");
      fflush(stdout);
    }
    if (running == 0) break;
    int st = 0;
    pid_t w = waitpid(-1, &st, 0);
    if (w < 0) {
      if (errno == EINTR) continue;
      break;
    }
    long p = 0;
    while (p < sw.npoints && pids[p] != w) p++;
    if (p == sw.npoints) continue;
    pids[p] = 0;
    running--;
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    const char *nm = sw.points[p].name;
    if (code == DL_EXIT_BUSY) { /* another runner took the point first: its record, not ours */
      nbusy++;
      printf("%s: being run by another process (its run refused this one): skipped\n", nm);
      fflush(stdout);
      continue;
    }
    snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/running", o->out, nm);
    unlink(path);
    snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/exit", o->out, nm);
    FILE *ef = fopen(path, "w");
    if (ef) {
      fprintf(ef, "%d %ld local\n", code, (long)time(NULL));
      fclose(ef);
    }
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double secs = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec - t0[p];
    if (code == 0) {
      ndone++;
      printf("%s: done (%.1f s)\n", nm, secs);
    } else if (code == DL_EXIT_SIGNALLED) {
      nstop++;
      printf("%s: stopped with a checkpoint (exit 75, %.1f s): rerun to continue\n", nm, secs);
    } else if (forwarded && WIFSIGNALED(st) && WTERMSIG(st) == forwarded) {
      /* the signal we passed on reached a point that had just started, before dilato run
       * could install its handler: stopped, not failed (it resumes from its last
       * checkpoint, or starts again, on the rerun) */
      nstop++;
      printf("%s: stopped by signal %d before it could checkpoint (%.1f s): rerun to continue\n",
             nm, forwarded, secs);
    } else if (code == DL_EXIT_NOSPACE) { /* counted as failed: a rerun needs room first */
      nfail++;
      printf("%s: stopped: no space left on the disk (exit 6, %.1f s); its last good checkpoint and "
             "series are kept: make room and rerun to continue (log %s/" DL_SWEEP_POINTS "/%s/run.log)\n",
             nm, secs, o->out, nm);
    } else {
      nfail++;
      char msg[1024], log[PATH_MAX + 64];
      snprintf(log, sizeof log, "%s/" DL_SWEEP_POINTS "/%s/run.log", o->out, nm);
      dl__last_error(log, msg, sizeof msg);
      printf("%s: FAILED (exit %d, %.1f s): %s (log %s)\n", nm, code, secs, msg[0] ? msg : "?", log);
    }
    fflush(stdout);
  }
  long left = sw.npoints - next;
  printf("sweep %s: %ld done now, %ld done before, %ld stopped, %ld failed, %ld run elsewhere, "
         "%ld not started\n", o->out, ndone, nskip, nstop, nfail, nbusy, left);
  free(pids);
  free(t0);
  dl_sweep_free(&sw);
  if (nfail) return DL_EXIT_FAIL;
  if (dl__sweep_signal || nstop || left) return DL_EXIT_SIGNALLED;
  return nbusy ? DL_EXIT_BUSY : DL_EXIT_OK;
}

/* ------------------------------------------------------------------ status */

static int dl__status(const char *dir) {
  struct dl_sweep_index ix;
  struct dl_error err = {0};
  if (dl_sweep_index_read(dir, &ix, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  long n = ix.npoints, count[5] = {0}; /* pending running stopped done failed */
  static const char *state_names[] = {"pending", "running", "stopped", "done", "failed"};
  char **cyc = calloc((size_t)n + 1, sizeof *cyc), **state = calloc((size_t)n + 1, sizeof *state),
       **when = calloc((size_t)n + 1, sizeof *when);
  int wname = 5, wcyc = 6, wwhen = 15;
  int *wk = calloc((size_t)ix.nkeys + 1, sizeof *wk);
  for (int k = 0; k < ix.nkeys; k++) wk[k] = (int)strlen(ix.keys[k]);
  for (long p = 0; p < n; p++) {
    char pdir[PATH_MAX + 64], path[PATH_MAX + 128], buf[1200], line[256];
    snprintf(pdir, sizeof pdir, "%s/%s", dir, ix.folders[p]);
    if ((int)strlen(ix.names[p]) > wname) wname = (int)strlen(ix.names[p]);
    for (int k = 0; k < ix.nkeys; k++)
      if ((int)strlen(ix.values[p][k]) > wk[k]) wk[k] = (int)strlen(ix.values[p][k]);
    /* planned cycles from the scene; done from the newest checkpoint */
    long planned = -1, done = 0;
    const char *stage = "";
    struct dl_scene sc;
    struct dl_error e2 = {0};
    snprintf(path, sizeof path, "%s/scene.cfg", pdir);
    if (dl_scene_load(path, &sc, &e2) == DL_OK) {
      planned = sc.cycles;
      dl_scene_free(&sc);
    }
    char ck[PATH_MAX + 64], restart[PATH_MAX + 64];
    snprintf(restart, sizeof restart, "%s/restart", pdir);
    char whenbuf[64] = "-";
    int have_ck = 0;
    if (dl_checkpoint_latest(restart, ck, sizeof ck, NULL, 0, &e2) == DL_OK) {
      struct dl_ckpt_info info;
      if (dl_checkpoint_inspect(ck, &info, &e2) == DL_OK) {
        done = info.cycle;
        if (info.stage < 2) stage = info.stage == 0 ? " (deposit)" : " (relax)";
        have_ck = 1;
      }
      dl_ckpt_info_free(&info);
      struct stat stt;
      if (stat(ck, &stt) == 0) strftime(whenbuf, sizeof whenbuf, "%F %T", localtime(&stt.st_mtime));
    }
    snprintf(buf, sizeof buf, "%ld/%ld%s", done, planned, stage);
    cyc[p] = strdup(buf);
    when[p] = strdup(whenbuf);
    /* state */
    int s = 0;
    char exitline[256], runline[256];
    snprintf(path, sizeof path, "%s/exit", pdir);
    dl__read_line(path, exitline, sizeof exitline);
    snprintf(path, sizeof path, "%s/running", pdir);
    dl__read_line(path, runline, sizeof runline);
    buf[0] = 0;
    struct dl_lease holder;
    if (dl__lock_probe(pdir, &holder)) { /* the point's writer, whoever started it */
      s = 1;
      snprintf(buf, sizeof buf, "running (pid %ld on %s%s%s)", holder.pid, holder.host,
               holder.runner[0] ? ", " : "", holder.runner);
    } else if (runline[0]) {
      char kind[16] = "", where[256] = "", id[64] = "";
      long pid = 0;
      if (sscanf(runline, "local %ld %255s", &pid, where) == 2) {
        if (!strcmp(where, host) && kill((pid_t)pid, 0) != 0 && errno == ESRCH) {
          s = 2;
          snprintf(buf, sizeof buf, "stopped (its runner, pid %ld, is gone)", pid);
        } else {
          s = 1;
          snprintf(buf, sizeof buf, "running (pid %ld on %s)", pid, where);
        }
      } else if (sscanf(runline, "%15s %*s %63s %255s", kind, id, where) == 3) {
        s = 1;
        snprintf(buf, sizeof buf, "running (slurm %s on %s)", id, where);
      } else {
        s = 1;
        snprintf(buf, sizeof buf, "running");
      }
    } else if (exitline[0]) {
      int code = atoi(exitline);
      if (code == 0) {
        s = 3;
        snprintf(buf, sizeof buf, "done");
      } else if (code == DL_EXIT_SIGNALLED) {
        s = 2;
        snprintf(buf, sizeof buf, "stopped (checkpointed on a signal; requeue or rerun continues)");
      } else {
        s = 4;
        snprintf(line, sizeof line, "%s/run.log", pdir);
        char msg[1024];
        dl__last_error(line, msg, sizeof msg);
        snprintf(buf, sizeof buf, "failed (exit %d): %s", code, msg[0] ? msg : "see run.log");
      }
    } else if (have_ck) {
      s = 2;
      snprintf(buf, sizeof buf, "stopped (no exit recorded; rerun continues)");
    } else {
      snprintf(buf, sizeof buf, "pending");
    }
    count[s]++;
    state[p] = strdup(buf);
    if ((int)strlen(cyc[p]) > wcyc) wcyc = (int)strlen(cyc[p]);
  }
  printf("%-*s", wname, "point");
  for (int k = 0; k < ix.nkeys; k++) printf("  %-*s", wk[k], ix.keys[k]);
  printf("  %-*s  %-*s  %s\n", wcyc, "cycles", wwhen + 4, "last checkpoint", "state");
  for (long p = 0; p < n; p++) {
    printf("%-*s", wname, ix.names[p]);
    for (int k = 0; k < ix.nkeys; k++) printf("  %-*s", wk[k], ix.values[p][k]);
    printf("  %-*s  %-*s  %s\n", wcyc, cyc[p], wwhen + 4, when[p], state[p]);
    free(cyc[p]);
    free(when[p]);
    free(state[p]);
  }
  printf("%ld points:", n);
  for (int s = 0; s < 5; s++) printf("%s %ld %s", s ? "," : "", count[s], state_names[s]);
  printf("\n");
  free(cyc);
  free(state);
  free(when);
  free(wk);
  dl_sweep_index_free(&ix);
  return DL_EXIT_OK;
}

/* ------------------------------------------------------------------ dispatch */

int dl_cli_sweep(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    fputs(dl__sweep_help, argc < 2 ? stderr : stdout);
    return argc < 2 ? DL_EXIT_USAGE : DL_EXIT_OK;
  }
  const char *sub = argv[1];
  struct dl__sopt o;
  int r = dl__parse(argc - 1, argv + 1, &o);
  if (r < 0) return DL_EXIT_OK;
  if (r) return r;
  int nargs = argc - 1 - optind;
  char **args = argv + 1 + optind;
  if (!strcmp(sub, "status")) {
    if (nargs != 1) return dl__usage_err("status: expected exactly one sweep folder%s", "");
    return dl__status(args[0]);
  }
  if (strcmp(sub, "expand") && strcmp(sub, "slurm") && strcmp(sub, "local"))
    return dl__usage_err("unknown sub-command '%s'", sub);
  if (nargs != 1) return dl__usage_err("%s: expected exactly one SWEEP.cfg", sub);
  if (!o.out) return dl__usage_err("%s: --out DIR is required", sub);
  if (!strcmp(sub, "expand")) {
    struct dl_sweep sw;
    int rc = dl__expand(args[0], o.out, o.update, 0, &sw);
    if (!rc) dl_sweep_free(&sw);
    return rc;
  }
  if (!strcmp(sub, "slurm")) return dl__slurm(args[0], &o);
  return dl__local(args[0], &o);
}
