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
 *   attempt POINT_DIR                one attempt at one point (what the Slurm script runs)
 *
 * Every attempt at a point, local or under Slurm, is the same command
 * `dilato run POINT/scene.cfg --out POINT`, which resumes from POINT/restart/, started by
 * the one scheduler below (dl__sched_run): `local` gives it many points, `attempt`
 * one. It records each attempt through the point protocol of src/sweep_dir.c
 * (POINT/running while it runs, POINT/exit when it ends, a banner in POINT/run.log) and
 * `status` reads it back through the same functions. A point folder is a run folder, so
 * the one writer of a point is the holder of its lock and lease (src/lock.h): `status`
 * asks the lease first, the scheduler does not start a point whose lease is held, and an
 * attempt refused because another process writes the point (exit 5) records nothing. The
 * runner names itself to the lease through DILATO_RUNNER. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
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
    "usage: dilato sweep <expand|slurm|local|status|attempt> ...\n"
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
    "      running `dilato sweep attempt POINT` (which runs `dilato run POINT/scene.cfg\n"
    "      --out POINT`); Slurm signals the task S seconds (default 120) before its time\n"
    "      limit, dilato checkpoints and exits 75, and the task requeues itself and\n"
    "      resumes. --submit runs sbatch on it.\n"
    "  dilato sweep local SWEEP.cfg --out DIR [-j K] [--threads N]\n"
    "      Expand, then run the points that are not done on this machine, K at a time\n"
    "      (default 1), N threads each (default 1). Rerun to continue; SIGINT/SIGTERM\n"
    "      make every running point checkpoint (exit 75).\n"
    "  dilato sweep status DIR\n"
    "      Table of points: parameters, cycles done / planned, state (pending, running,\n"
    "      stopped, done, failed and its message), time of the last checkpoint.\n"
    "  dilato sweep attempt POINT_DIR [--threads N] [--slurm]\n"
    "      One attempt at one point, as every runner makes it: banner in POINT/run.log,\n"
    "      POINT/running, `dilato run`, POINT/exit; exits with the run's status. The\n"
    "      Slurm script runs it with --slurm (the job and task come from SLURM_*).\n"
    "\n"
    "Sweep file format, cluster recipe: docs/sweep.md.\n"
    "Exit status: 0 ok (local: every point done), 1 error or a point failed,\n"
    "2 usage, 5 local: the points not done are being run by another process (their lease\n"
    "is held), 75 local run stopped by a signal (points checkpointed).\n";

static int dl__usage_err(const char *fmt, const char *arg) {
  fprintf(stderr, "dilato sweep: ");
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n(see `dilato sweep --help`)\n");
  return DL_EXIT_USAGE;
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
  int threads, jobs, update, submit, slurm;
  long signal_seconds;
};

static int dl__parse(int argc, char **argv, struct dl__sopt *o) {
  static const struct option lo[] = {{"out", 1, 0, 'o'},     {"partition", 1, 0, 'p'},
                                     {"time", 1, 0, 'T'},    {"threads", 1, 0, 't'},
                                     {"jobs", 1, 0, 'j'},    {"update", 0, 0, 'U'},
                                     {"submit", 0, 0, 'S'},  {"signal-seconds", 1, 0, 's'},
                                     {"slurm", 0, 0, 'L'},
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
      case 'L': o->slurm = 1; break;
      case 'h': fputs(dl__sweep_help, stdout); return -1;
      default: return dl__usage_err("unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  return 0;
}

/* The program a point runs: the launcher that started us (it blocks the stop signals
 * before the dynamic loader runs: tools/launcher/launcher.c), else this binary. */
static char *dl__self(char *buf) {
  const char *l = getenv("DILATO_LAUNCHER");
  if (l && *l && access(l, X_OK) == 0 && realpath(l, buf)) return buf;
  return realpath("/proc/self/exe", buf);
}

static double dl__mono(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------------------------ the scheduler */

/* One point to run. */
enum dl__jstate {
  DL__TODO,        /* not done: to run when its dependencies are                        */
  DL__RUNNING,     /* an attempt of ours runs it                                        */
  DL__DONE,        /* done by an attempt of ours                                        */
  DL__DONE_BEFORE, /* its last attempt had ended with exit 0 when we first looked       */
  DL__DONE_OTHER,  /* done by another runner while we were running                      */
  DL__STOPPED,     /* our attempt stopped with a checkpoint (exit 75): not again this run */
  DL__FAILED,      /* our attempt, or another runner's, failed: not again this run      */
  DL__BLOCKED,     /* a point it waits for failed: not started this run                 */
  DL__HELD,        /* a point it waits for stopped: not started this run                */
  DL__BUSY         /* another runner holds its lease                                    */
};

struct dl__job {
  char label[160];          /* how messages name it: "p003", "deposit/p003"            */
  char pdir[PATH_MAX];      /* its run folder                                          */
  const char *bin;          /* the program that runs it                                */
  int launcher;             /* bin blocks the stop signals until the program's handler */
  int threads, nice, group; /* group: a set of jobs with a limit of its own, or -1     */
  int ndeps, *deps;         /* the jobs it waits for                                   */
  enum dl__jstate state;
  int looked;               /* its folder has been looked at once                      */
  pid_t pid;
  double t0;
  int code;                 /* exit status of our last attempt                         */
  struct dl_sweep_attempt att;
};

struct dl__sched {
  struct dl__job *job;
  int njobs, jobs;          /* points, points at once                                   */
  int ngroups, *group_cap, *group_run;
  int wait_others;          /* wait for points other runners hold, or skip them         */
  int slurm;                /* the attempts are a Slurm task's (`attempt --slurm`)      */
  char runner[320];         /* DILATO_RUNNER for the runs                               */
  char banner[1024];        /* added to every attempt's banner in run.log               */
  char host[256];
  long ndone, nbefore, nother, nstop, nfail, nblocked, nbusy;
};

static volatile sig_atomic_t dl__sweep_signal = 0;
static void dl__sweep_on_signal(int sig) { dl__sweep_signal = sig; }
static void dl__sweep_on_child(int sig) { (void)sig; }

static void dl__sched_handlers(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__sweep_on_signal; /* no SA_RESTART: waitpid and nanosleep return EINTR */
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  sa.sa_handler = dl__sweep_on_child;
  sa.sa_flags = SA_NOCLDSTOP;
  sigaction(SIGCHLD, &sa, NULL);
}

/* The attempt record of a Slurm task, from its environment. */
static void dl__slurm_attempt(struct dl_sweep_attempt *a, char *restart, size_t rsize) {
  const char *job = getenv("SLURM_JOB_ID"), *ajob = getenv("SLURM_ARRAY_JOB_ID"),
             *task = getenv("SLURM_ARRAY_TASK_ID"), *rc = getenv("SLURM_RESTART_COUNT");
  snprintf(a->kind, sizeof a->kind, "slurm");
  snprintf(a->job, sizeof a->job, "%s", job ? job : "?");
  snprintf(a->task, sizeof a->task, "%s_%s", ajob ? ajob : a->job, task ? task : "0");
  snprintf(restart, rsize, "%s", rc ? rc : "0");
}

/* Start an attempt at job J: banner, fork, exec `dilato run`, POINT/running. 0, or -1
 * (J failed). */
static int dl__job_start(struct dl__sched *S, struct dl__job *J) {
  char scene[PATH_MAX + 16], log[PATH_MAX + 16], th[16], ts[64], banner[2048], restart[32] = "0";
  snprintf(scene, sizeof scene, "%s/scene.cfg", J->pdir);
  snprintf(log, sizeof log, "%s/" DL_SWEEP_LOG, J->pdir);
  snprintf(th, sizeof th, "%d", J->threads);
  memset(&J->att, 0, sizeof J->att);
  snprintf(J->att.host, sizeof J->att.host, "%s", S->host);
  time_t now = time(NULL);
  J->att.start = (long)now;
  strftime(ts, sizeof ts, "%F %T", localtime(&now));
  if (S->slurm) {
    dl__slurm_attempt(&J->att, restart, sizeof restart);
    snprintf(banner, sizeof banner, "%s slurm job %s (task %s, restart %s) on %s%s", ts, J->att.job, J->att.task,
             restart, S->host, S->banner);
  } else {
    snprintf(J->att.kind, sizeof J->att.kind, "local");
    snprintf(banner, sizeof banner, "%s local run on %s%s", ts, S->host, S->banner);
  }
  struct dl_error err = {0};
  if (dl_sweep_point_log(J->pdir, banner, &err) != DL_OK) fprintf(stderr, "dilato sweep: %s\n", err.msg);
  char runner[400];
  if (S->slurm) snprintf(runner, sizeof runner, "slurm %s %s", J->att.job, J->att.task);
  else snprintf(runner, sizeof runner, "%s", S->runner);
  fflush(NULL);
  /* the child starts with the stop signals blocked (its program unblocks them once its
   * handler is in place), so one we pass on at once is not lost or fatal */
  sigset_t stopset, oldset;
  sigemptyset(&stopset);
  sigaddset(&stopset, SIGTERM);
  sigaddset(&stopset, SIGINT);
  sigaddset(&stopset, SIGUSR1);
  sigprocmask(SIG_BLOCK, &stopset, &oldset);
  pid_t pid = fork();
  if (pid == 0) {
    signal(SIGCHLD, SIG_DFL);
    signal(SIGINT, SIG_DFL);
    if (!J->launcher) sigprocmask(SIG_UNBLOCK, &stopset, NULL); /* a program that may not unblock them */
    setenv("DILATO_RUNNER", runner, 1);
    if (J->nice > getpriority(PRIO_PROCESS, 0)) setpriority(PRIO_PROCESS, 0, J->nice);
    FILE *l = freopen(log, "a", stdout);
    if (l) dup2(fileno(stdout), 2);
    execl(J->bin, "dilato", "run", scene, "--out", J->pdir, "--threads", th, (char *)NULL);
    fprintf(stderr, "dilato: cannot run %s: %s\n", J->bin, strerror(errno));
    _exit(127);
  }
  sigprocmask(SIG_SETMASK, &oldset, NULL);
  if (pid < 0) {
    fprintf(stderr, "dilato sweep: %s: fork: %s\n", J->label, strerror(errno));
    return -1;
  }
  J->pid = pid;
  J->att.pid = (long)pid;
  J->t0 = dl__mono();
  if (dl_sweep_point_begin(J->pdir, &J->att, &err) != DL_OK) fprintf(stderr, "dilato sweep: %s\n", err.msg);
  printf("%s: started (%s)\n", J->label, J->pdir);
  fflush(stdout);
  return 0;
}

/* Job J's attempt ended with wait status st. */
static void dl__job_end(struct dl__sched *S, struct dl__job *J, int st, int forwarded) {
  J->pid = 0;
  int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  J->code = code;
  double secs = dl__mono() - J->t0;
  if (code == DL_EXIT_BUSY) { /* another runner took the point first: its record, not ours */
    dl_sweep_point_withdraw(J->pdir, &J->att);
    char note[PATH_MAX + 96];
    snprintf(note, sizeof note, "another process writes %s (exit 5): this attempt touched nothing", J->pdir);
    dl_sweep_point_log(J->pdir, note, NULL);
    J->state = DL__BUSY;
    printf("%s: being run by another process (its run refused this one): %s\n", J->label,
           S->wait_others ? "waiting for it" : "skipped");
    fflush(stdout);
    return;
  }
  struct dl_error err = {0};
  if (dl_sweep_point_end(J->pdir, &J->att, code, &err) != DL_OK) fprintf(stderr, "dilato sweep: %s\n", err.msg);
  if (code == 0) {
    J->state = DL__DONE;
    S->ndone++;
    printf("%s: done (%.1f s)\n", J->label, secs);
  } else if (code == DL_EXIT_SIGNALLED) {
    J->state = DL__STOPPED;
    S->nstop++;
    printf("%s: stopped with a checkpoint (exit 75, %.1f s): rerun to continue\n", J->label, secs);
  } else if (forwarded && WIFSIGNALED(st) && WTERMSIG(st) == forwarded) {
    /* the signal we passed on reached a point that had just started, before dilato run
     * could install its handler: stopped, not failed (it resumes from its last
     * checkpoint, or starts again, on the rerun) */
    J->state = DL__STOPPED;
    S->nstop++;
    printf("%s: stopped by signal %d before it could checkpoint (%.1f s): rerun to continue\n", J->label,
           forwarded, secs);
  } else if (code == DL_EXIT_NOSPACE) { /* counted as failed: a rerun needs room first */
    J->state = DL__FAILED;
    S->nfail++;
    printf("%s: stopped: no space left on the disk (exit 6, %.1f s); its last good checkpoint and "
           "series are kept: make room and rerun to continue (log %s/" DL_SWEEP_LOG ")\n",
           J->label, secs, J->pdir);
  } else {
    J->state = DL__FAILED;
    S->nfail++;
    char msg[1024], log[PATH_MAX + 16];
    snprintf(log, sizeof log, "%s/" DL_SWEEP_LOG, J->pdir);
    dl__last_error(log, msg, sizeof msg);
    printf("%s: FAILED (exit %d, %.1f s): %s (log %s)\n", J->label, code, secs, msg[0] ? msg : "?", log);
  }
  fflush(stdout);
}

static int dl__is_done(enum dl__jstate s) {
  return s == DL__DONE || s == DL__DONE_BEFORE || s == DL__DONE_OTHER;
}

/* What the folders say now: points done (or failed) by another runner, points freed. */
static void dl__sched_refresh(struct dl__sched *S) {
  for (int j = 0; j < S->njobs; j++) {
    struct dl__job *J = &S->job[j];
    if (J->state != DL__TODO && J->state != DL__BUSY) continue;
    if (J->state == DL__BUSY) {
      if (!S->wait_others || dl__lock_probe(J->pdir, NULL)) continue;
      J->state = DL__TODO; /* its writer let go: see how it left it */
      struct dl_sweep_record r;
      dl_sweep_point_read(J->pdir, &r);
      if (r.ended && r.status != 0 && r.status != DL_EXIT_SIGNALLED) {
        J->state = DL__FAILED;
        S->nfail++;
        printf("%s: FAILED under another runner (exit %d): not retried in this run\n", J->label, r.status);
        fflush(stdout);
        continue;
      }
    }
    struct dl_sweep_record r;
    dl_sweep_point_read(J->pdir, &r);
    if (r.ended && r.status == 0) {
      if (J->looked) {
        J->state = DL__DONE_OTHER;
        S->nother++;
        printf("%s: done by another runner\n", J->label);
        fflush(stdout);
      } else {
        J->state = DL__DONE_BEFORE;
        S->nbefore++;
      }
    }
    J->looked = 1;
  }
  /* a point whose dependency failed or stopped will not start in this run, nor will its
   * own dependents: propagate until nothing changes */
  for (int changed = 1; changed;) {
    changed = 0;
    for (int j = 0; j < S->njobs; j++) {
      struct dl__job *J = &S->job[j];
      if (J->state != DL__TODO) continue;
      for (int k = 0; k < J->ndeps; k++) {
        const struct dl__job *D = &S->job[J->deps[k]];
        if (D->state == DL__FAILED || D->state == DL__BLOCKED) {
          J->state = DL__BLOCKED;
          S->nblocked++;
          printf("%s: not started: it waits for %s, which failed\n", J->label, D->label);
          fflush(stdout);
        } else if (D->state == DL__STOPPED || D->state == DL__HELD) {
          J->state = DL__HELD;
        } else {
          continue;
        }
        changed = 1;
        break;
      }
    }
  }
}

/* Start what may start, in priority order. Returns the number of jobs running. */
static int dl__sched_start(struct dl__sched *S, int running) {
  for (int j = 0; j < S->njobs && !dl__sweep_signal; j++) {
    struct dl__job *J = &S->job[j];
    if (J->state != DL__TODO || running >= S->jobs) continue;
    int ready = 1;
    for (int k = 0; k < J->ndeps && ready; k++) ready = dl__is_done(S->job[J->deps[k]].state);
    if (!ready) continue;
    if (J->group >= 0 && S->group_cap[J->group] && S->group_run[J->group] >= S->group_cap[J->group]) continue;
    struct dl_lease holder;
    if (dl__lock_probe(J->pdir, &holder)) { /* another runner has it: leave it alone */
      char who[1200];
      dl__lease_describe(&holder, who, sizeof who);
      printf("%s: being run by another process (%s): %s\n", J->label, who,
             S->wait_others ? "waiting for it" : "skipped");
      fflush(stdout);
      J->state = DL__BUSY;
      continue;
    }
    if (dl__job_start(S, J) != 0) {
      J->state = DL__FAILED;
      J->code = DL_EXIT_FAIL;
      S->nfail++;
      continue;
    }
    J->state = DL__RUNNING;
    if (J->group >= 0) S->group_run[J->group]++;
    running++;
  }
  return running;
}

/* Run the jobs: K at a time, in priority order, each when the jobs it waits for are
 * done; signals are passed on to the running points. Returns the exit status. */
static int dl__sched_run(struct dl__sched *S) {
  dl__sched_handlers();
  int running = 0, forwarded = 0;
  for (;;) {
    if (dl__sweep_signal && !forwarded) {
      for (int j = 0; j < S->njobs; j++)
        if (S->job[j].state == DL__RUNNING && S->job[j].pid > 0) kill(S->job[j].pid, dl__sweep_signal);
      forwarded = (int)dl__sweep_signal; /* which signal, for the points it ends */
      fprintf(stderr, "dilato sweep: signal %d: running points checkpoint and stop\n", (int)dl__sweep_signal);
    }
    dl__sched_refresh(S);
    running = dl__sched_start(S, running);
    int busy = 0;
    for (int j = 0; j < S->njobs; j++) busy += S->job[j].state == DL__BUSY;
    int poll = S->wait_others && busy && !dl__sweep_signal;
    if (running == 0 && !poll) break;
    int st = 0;
    pid_t w = waitpid(-1, &st, poll ? WNOHANG : 0);
    if (w == 0 || (w < 0 && errno == ECHILD && poll)) {
      /* points held by another runner: look again in a second (a child's end or a stop
       * signal cuts the wait short) */
      struct timespec one = {1, 0};
      nanosleep(&one, NULL);
      continue;
    }
    if (w < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int j = 0; j < S->njobs; j++) {
      struct dl__job *J = &S->job[j];
      if (J->state != DL__RUNNING || J->pid != w) continue;
      running--;
      if (J->group >= 0) S->group_run[J->group]--;
      dl__job_end(S, J, st, forwarded);
      break;
    }
  }
  long left = 0, held = 0;
  for (int j = 0; j < S->njobs; j++) {
    left += S->job[j].state == DL__TODO;
    held += S->job[j].state == DL__HELD;
    S->nbusy += S->job[j].state == DL__BUSY;
  }
  if (S->nfail || S->nblocked) return DL_EXIT_FAIL;
  if (dl__sweep_signal || S->nstop || left || held) return DL_EXIT_SIGNALLED;
  return S->nbusy ? DL_EXIT_BUSY : DL_EXIT_OK;
}

static void dl__sched_summary(const struct dl__sched *S, const char *what) {
  long left = 0, held = 0;
  for (int j = 0; j < S->njobs; j++) {
    left += S->job[j].state == DL__TODO;
    held += S->job[j].state == DL__HELD;
  }
  printf("%s: %ld done now, %ld done before, %ld stopped, %ld failed, %ld run elsewhere, %ld not started",
         what, S->ndone, S->nbefore, S->nstop, S->nfail, S->nother + S->nbusy, left + held + S->nblocked);
  if (S->nblocked || held)
    printf(" (%ld waiting for a failed point, %ld for a stopped one)", S->nblocked, held);
  printf("\n");
  fflush(stdout);
}

static int dl__sched_alloc(struct dl__sched *S, int njobs, int ngroups) {
  memset(S, 0, sizeof *S);
  S->job = calloc((size_t)njobs + 1, sizeof *S->job);
  S->group_cap = calloc((size_t)ngroups + 1, sizeof *S->group_cap);
  S->group_run = calloc((size_t)ngroups + 1, sizeof *S->group_run);
  S->njobs = njobs;
  S->ngroups = ngroups;
  S->jobs = 1;
  gethostname(S->host, sizeof S->host - 1);
  if (!S->host[0]) snprintf(S->host, sizeof S->host, "localhost");
  for (int j = 0; S->job && j < njobs; j++) S->job[j].group = -1;
  return S->job && S->group_cap && S->group_run ? 0 : -1;
}

static void dl__sched_free(struct dl__sched *S) {
  for (int j = 0; S->job && j < S->njobs; j++) free(S->job[j].deps);
  free(S->job);
  free(S->group_cap);
  free(S->group_run);
  memset(S, 0, sizeof *S);
}

/* ------------------------------------------------------------------ slurm */

static int dl__shell_safe(const char *s) {
  return !strpbrk(s, "'\n");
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
          "# Every attempt runs the same `dilato sweep attempt POINT`, which records the attempt\n"
          "# (POINT/running, POINT/exit, run.log) and runs `dilato run POINT/scene.cfg --out POINT`,\n"
          "# which resumes from POINT/restart/. Slurm sends USR1 to this script %ld s before the time limit\n"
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
          "got=''\n"
          "pid=''\n"
          "trap 'got=USR1; [ -n \"$pid\" ] && kill -USR1 $pid 2>/dev/null' USR1\n"
          "trap 'got=TERM; [ -n \"$pid\" ] && kill -TERM $pid 2>/dev/null' TERM\n"
          "\"$DILATO\" sweep attempt \"$P\" --threads \"$THREADS\" --slurm &\n"
          "pid=$!\n"
          "[ -n \"$got\" ] && kill -$got $pid 2>/dev/null\n"
          "while kill -0 $pid 2>/dev/null; do wait $pid; done\n"
          "wait $pid\n"
          "rc=$?\n"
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

/* ------------------------------------------------------------------ local, attempt */

static int dl__local(const char *sweep, struct dl__sopt *o) {
  struct dl_sweep sw;
  int rc = dl__expand(sweep, o->out, o->update, 0, &sw);
  if (rc) return rc;
  char self[PATH_MAX];
  if (!dl__self(self)) {
    fprintf(stderr, "dilato sweep: cannot find the dilato binary: %s\n", strerror(errno));
    dl_sweep_free(&sw);
    return DL_EXIT_FAIL;
  }
  struct dl__sched S;
  if (dl__sched_alloc(&S, (int)sw.npoints, 0)) {
    dl_sweep_free(&sw);
    dl__sched_free(&S);
    return DL_EXIT_FAIL;
  }
  S.jobs = o->jobs;
  snprintf(S.runner, sizeof S.runner, "local sweep %ld on %s", (long)getpid(), S.host);
  for (long p = 0; p < sw.npoints; p++) {
    struct dl__job *J = &S.job[p];
    snprintf(J->label, sizeof J->label, "%s", sw.points[p].name);
    dl_sweep_point_dir(o->out, sw.points[p].name, J->pdir, sizeof J->pdir);
    J->bin = self;
    J->launcher = 1; /* this program: it unblocks the stop signals once its handler is in */
    J->threads = o->threads;
  }
  rc = dl__sched_run(&S);
  char what[PATH_MAX + 16];
  snprintf(what, sizeof what, "sweep %s", o->out);
  dl__sched_summary(&S, what);
  dl__sched_free(&S);
  dl_sweep_free(&sw);
  return rc;
}

/* One attempt at one point (the Slurm script's task): the scheduler with one job; exits
 * with the run's own status (5 when another process writes the point, 0 when it was
 * done already). */
static int dl__attempt(const char *pdir, struct dl__sopt *o) {
  char self[PATH_MAX], scene[PATH_MAX + 16];
  snprintf(scene, sizeof scene, "%s/scene.cfg", pdir);
  if (access(scene, R_OK) != 0) {
    fprintf(stderr, "dilato sweep attempt: %s: not a sweep point (no readable scene.cfg: %s)\n", pdir,
            strerror(errno));
    return DL_EXIT_FAIL;
  }
  if (!dl__self(self)) {
    fprintf(stderr, "dilato sweep attempt: cannot find the dilato binary: %s\n", strerror(errno));
    return DL_EXIT_FAIL;
  }
  struct dl__sched S;
  if (dl__sched_alloc(&S, 1, 0)) {
    dl__sched_free(&S);
    return DL_EXIT_FAIL;
  }
  S.slurm = o->slurm;
  snprintf(S.runner, sizeof S.runner, "sweep attempt %ld on %s", (long)getpid(), S.host);
  struct dl__job *J = &S.job[0];
  const char *nm = strrchr(pdir, '/');
  snprintf(J->label, sizeof J->label, "%s", nm && nm[1] ? nm + 1 : pdir);
  snprintf(J->pdir, sizeof J->pdir, "%s", pdir);
  J->bin = self;
  J->launcher = 1;
  J->threads = o->threads;
  int rc = dl__sched_run(&S);
  switch (J->state) {
    case DL__DONE_BEFORE:
      printf("%s: done already (its last attempt exited 0): nothing to do\n", J->label);
      rc = DL_EXIT_OK;
      break;
    case DL__BUSY: rc = DL_EXIT_BUSY; break;
    case DL__DONE: case DL__STOPPED: case DL__FAILED: rc = J->code; break;
    default: break;
  }
  dl__sched_free(&S);
  return rc;
}

/* ------------------------------------------------------------------ status */

enum { DL__PENDING, DL__PRUNNING, DL__PSTOPPED, DL__PDONE, DL__PFAILED };
static const char *const dl__state_names[] = {"pending", "running", "stopped", "done", "failed"};

/* Where a point stands, from its lease, its attempt records and (have_ck) whether it has
 * a checkpoint: one of the five states, and a line that says it (buf). */
static int dl__point_state(const char *pdir, const char *host, int have_ck, char *buf, size_t size) {
  struct dl_lease holder;
  if (dl__lock_probe(pdir, &holder)) { /* the point's writer, whoever started it */
    snprintf(buf, size, "running (pid %ld on %s%s%s)", holder.pid, holder.host, holder.runner[0] ? ", " : "",
             holder.runner);
    return DL__PRUNNING;
  }
  struct dl_sweep_record r;
  dl_sweep_point_read(pdir, &r);
  if (r.running) {
    const struct dl_sweep_attempt *a = &r.attempt;
    if (!strcmp(a->kind, "local")) {
      if (!strcmp(a->host, host) && kill((pid_t)a->pid, 0) != 0 && errno == ESRCH) {
        snprintf(buf, size, "stopped (its runner, pid %ld, is gone)", a->pid);
        return DL__PSTOPPED;
      }
      snprintf(buf, size, "running (pid %ld on %s)", a->pid, a->host);
    } else if (!strcmp(a->kind, "slurm")) {
      snprintf(buf, size, "running (slurm %s on %s)", a->task, a->host);
    } else {
      snprintf(buf, size, "running");
    }
    return DL__PRUNNING;
  }
  if (r.ended) {
    if (r.status == 0) {
      snprintf(buf, size, "done");
      return DL__PDONE;
    }
    if (r.status == DL_EXIT_SIGNALLED) {
      snprintf(buf, size, "stopped (checkpointed on a signal; requeue or rerun continues)");
      return DL__PSTOPPED;
    }
    char log[PATH_MAX + 16], msg[1024];
    snprintf(log, sizeof log, "%s/" DL_SWEEP_LOG, pdir);
    dl__last_error(log, msg, sizeof msg);
    snprintf(buf, size, "failed (exit %d): %s", r.status, msg[0] ? msg : "see run.log");
    return DL__PFAILED;
  }
  if (have_ck) {
    snprintf(buf, size, "stopped (no exit recorded; rerun continues)");
    return DL__PSTOPPED;
  }
  snprintf(buf, size, "pending");
  return DL__PENDING;
}

/* A point's newest valid checkpoint: cycles done, stage, its time. 1 found, 0 none. */
static int dl__point_ckpt(const char *pdir, long *cycles, const char **stage, char *when, size_t wsize) {
  char ck[PATH_MAX + 64], restart[PATH_MAX + 16];
  struct dl_error e = {0};
  snprintf(restart, sizeof restart, "%s/restart", pdir);
  *stage = "";
  *cycles = 0;
  snprintf(when, wsize, "-");
  if (dl_checkpoint_latest(restart, ck, sizeof ck, NULL, 0, &e) != DL_OK) return 0;
  int have = 0;
  struct dl_ckpt_info info;
  if (dl_checkpoint_inspect(ck, &info, &e) == DL_OK) {
    *cycles = info.cycle;
    if (info.stage < 2) *stage = info.stage == 0 ? " (deposit)" : " (relax)";
    have = 1;
  }
  dl_ckpt_info_free(&info);
  struct stat stt;
  if (stat(ck, &stt) == 0) strftime(when, wsize, "%F %T", localtime(&stt.st_mtime));
  return have;
}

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
  char **cyc = calloc((size_t)n + 1, sizeof *cyc), **state = calloc((size_t)n + 1, sizeof *state),
       **when = calloc((size_t)n + 1, sizeof *when);
  int wname = 5, wcyc = 6, wwhen = 15;
  int *wk = calloc((size_t)ix.nkeys + 1, sizeof *wk);
  for (int k = 0; k < ix.nkeys; k++) wk[k] = (int)strlen(ix.keys[k]);
  for (long p = 0; p < n; p++) {
    char pdir[PATH_MAX + 64], path[PATH_MAX + 128], buf[1200];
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
    char whenbuf[64];
    int have_ck = dl__point_ckpt(pdir, &done, &stage, whenbuf, sizeof whenbuf);
    snprintf(buf, sizeof buf, "%ld/%ld%s", done, planned, stage);
    cyc[p] = strdup(buf);
    when[p] = strdup(whenbuf);
    int s = dl__point_state(pdir, host, have_ck, buf, sizeof buf);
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
  for (int s = 0; s < 5; s++) printf("%s %ld %s", s ? "," : "", count[s], dl__state_names[s]);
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
  if (!strcmp(sub, "attempt")) {
    if (nargs != 1) return dl__usage_err("attempt: expected exactly one point folder%s", "");
    return dl__attempt(args[0], &o);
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
