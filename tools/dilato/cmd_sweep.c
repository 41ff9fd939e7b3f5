/* cmd_sweep.c — `dilato sweep`: parameter sweeps and plans of sweeps, run on this machine
 * or under Slurm.
 *
 *   expand SWEEP.cfg --out DIR       validate every point, write DIR/points/<p>/scene.cfg
 *                                    and DIR/index.tsv (src/sweep.c)
 *   slurm  SWEEP.cfg --out DIR ...   expand, then write DIR/sweep.sbatch: a job array, one
 *                                    task per point, that checkpoints on a signal before
 *                                    the walltime and requeues itself (exit 75)
 *   local  SWEEP.cfg --out DIR -j K  expand, then run the points here, K at a time
 *   status DIR                       one line per point: parameters, cycles done/planned,
 *                                    state, last checkpoint
 *   plan run|status|pin PLAN.cfg     several sweeps as one campaign (src/sweep_plan.c):
 *                                    priority order, dependencies, a pinned build
 *   attempt POINT_DIR                one attempt at one point (what the Slurm script runs)
 *
 * Every attempt at a point, local, planned or under Slurm, is the same command
 * `dilato run POINT/scene.cfg --out POINT`, which resumes from POINT/restart/, started by
 * the one scheduler below (dl__sched_run): `local` and `plan run` give it many points,
 * `attempt` one. It records each attempt through the point protocol of src/sweep_dir.c
 * (POINT/running while it runs, POINT/exit when it ends, a banner in POINT/run.log) and
 * `status` reads it back through the same functions. A point folder is a run folder, so
 * the one writer of a point is the holder of its lock and lease (src/lock.h): `status`
 * asks the lease first, the scheduler does not start a point whose lease is held, and an
 * attempt refused because another process writes the point (exit 5) records nothing. The
 * runner names itself to the lease through DILATO_RUNNER. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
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
    "usage: dilato sweep <expand|slurm|local|status|plan|attempt> ...\n"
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
    "  dilato sweep plan pin PLAN.cfg [--from BUILD_DIR]\n"
    "      Copy a build (default: this dilato) into a folder beside the plan, the plan's\n"
    "      `build` (default build-COMMIT, then added to the plan file), with BUILD/PIN\n"
    "      recording the programs' sizes, CRC-32 and version. A pin is never replaced.\n"
    "  dilato sweep plan run PLAN.cfg --out DIR [-j K] [--update] [--dry-run]\n"
    "      Check the pinned build (its files against BUILD/PIN, and against DIR/build.pin\n"
    "      from the folder's first run), expand every sweep of the plan with it into\n"
    "      DIR/OUT, and run the points that are not done: K at a time (default: the plan's\n"
    "      jobs), in priority order (the plan's order, then the point order), each at the\n"
    "      plan's nice level, never one whose dependency is not done (the point it branches\n"
    "      from, else every point of the sweeps in its `after`). Points another runner holds\n"
    "      are waited for, not run twice. SIGINT/SIGTERM/SIGUSR1 make every running point\n"
    "      checkpoint (exit 75); the same command continues. --dry-run lists the points in\n"
    "      their order with what each waits for, and runs nothing.\n"
    "  dilato sweep plan status PLAN.cfg --out DIR\n"
    "      Per sweep of the plan: points pending, running, stopped, done, failed, the\n"
    "      particle-steps left and an ETA from the points' progress and rates.\n"
    "  dilato sweep attempt POINT_DIR [--threads N] [--slurm]\n"
    "      One attempt at one point, as every runner makes it: banner in POINT/run.log,\n"
    "      POINT/running, `dilato run`, POINT/exit; exits with the run's status. The\n"
    "      Slurm script runs it with --slurm (the job and task come from SLURM_*).\n"
    "\n"
    "Sweep and plan file formats, cluster recipe: docs/sweep.md.\n"
    "Exit status: 0 ok (local, plan run: every point done), 1 error or a point failed,\n"
    "2 usage, 5 local: the points not done are being run by another process (their lease\n"
    "is held), 75 local or plan run stopped by a signal (points checkpointed).\n";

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
  const char *out, *partition, *time, *from;
  int threads, jobs, jobs_set, update, submit, slurm, dry_run;
  long signal_seconds;
};

static int dl__parse(int argc, char **argv, struct dl__sopt *o) {
  static const struct option lo[] = {{"out", 1, 0, 'o'},     {"partition", 1, 0, 'p'},
                                     {"time", 1, 0, 'T'},    {"threads", 1, 0, 't'},
                                     {"jobs", 1, 0, 'j'},    {"update", 0, 0, 'U'},
                                     {"submit", 0, 0, 'S'},  {"signal-seconds", 1, 0, 's'},
                                     {"slurm", 0, 0, 'L'},   {"from", 1, 0, 'F'},
                                     {"dry-run", 0, 0, 'n'},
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
      case 'F': o->from = optarg; break;
      case 't':
        o->threads = (int)strtol(optarg, &end, 10);
        if (*end || o->threads < 1 || o->threads > 1024)
          return dl__usage_err("--threads %s: must be an integer in [1, 1024]", optarg);
        break;
      case 'j':
        o->jobs = (int)strtol(optarg, &end, 10);
        if (*end || o->jobs < 1 || o->jobs > 4096)
          return dl__usage_err("-j %s: must be an integer in [1, 4096]", optarg);
        o->jobs_set = 1;
        break;
      case 's':
        o->signal_seconds = strtol(optarg, &end, 10);
        if (*end || o->signal_seconds < 1 || o->signal_seconds > 65535)
          return dl__usage_err("--signal-seconds %s: must be an integer in [1, 65535]", optarg);
        break;
      case 'U': o->update = 1; break;
      case 'S': o->submit = 1; break;
      case 'L': o->slurm = 1; break;
      case 'n': o->dry_run = 1; break;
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
  char real[PATH_MAX];      /* the same, resolved (to match grains.from)               */
  const char *bin;          /* the program that runs it                                */
  int launcher;             /* bin blocks the stop signals until the program's handler */
  int threads, nice, group; /* group: its plan entry (for the entry's `jobs`)          */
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
  int wait_others;          /* wait for points other runners hold (plan), or skip them  */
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

/* ------------------------------------------------------------------ plans */

/* The first line of `BIN --version` into buf. 0, or -1 (it could not be run). */
static int dl__version_of(const char *bin, char *buf, size_t size) {
  buf[0] = 0;
  int fd[2];
  if (pipe(fd) != 0) return -1;
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    dup2(fd[1], 1);
    int nul = open("/dev/null", O_WRONLY);
    if (nul >= 0) dup2(nul, 2);
    execl(bin, "dilato", "--version", (char *)NULL);
    _exit(127);
  }
  close(fd[1]);
  if (pid < 0) {
    close(fd[0]);
    return -1;
  }
  char text[4096];
  size_t n = 0;
  ssize_t r;
  while (n < sizeof text - 1 && ((r = read(fd[0], text + n, sizeof text - 1 - n)) > 0 || (r < 0 && errno == EINTR)))
    if (r > 0) n += (size_t)r;
  text[n] = 0;
  close(fd[0]);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  text[strcspn(text, "\n")] = 0;
  snprintf(buf, size, "%s", text);
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 && buf[0] ? 0 : -1;
}

/* path resolved as far as it exists (realpath), the rest appended with "." and ".."
 * taken lexically: a checkpoint a branch names may not exist yet, its folder does. */
static void dl__resolve(const char *path, char *out, size_t size) {
  char head[PATH_MAX], rest[PATH_MAX] = "", r[PATH_MAX];
  snprintf(head, sizeof head, "%s", path);
  while (!realpath(head, r)) {
    char *sl = strrchr(head, '/');
    if (!sl || sl == head) {
      snprintf(out, size, "%s", path);
      return;
    }
    char t[PATH_MAX];
    snprintf(t, sizeof t, "%s%s", sl, rest);
    snprintf(rest, sizeof rest, "%s", t);
    *sl = 0;
  }
  snprintf(out, size, "%s", r);
  for (char *c = strtok(rest, "/"); c; c = strtok(NULL, "/")) {
    if (!strcmp(c, ".")) continue;
    if (!strcmp(c, "..")) {
      char *sl = strrchr(out, '/');
      if (sl && sl != out) *sl = 0;
      continue;
    }
    size_t L = strlen(out);
    snprintf(out + L, size - L, "/%s", c);
  }
}

/* A plan and where it runs. */
struct dl__plan {
  struct dl_sweep_plan pl;
  char dir[PATH_MAX];          /* the folder it runs in (--out), absolute          */
  char bin[PATH_MAX + 16];     /* the pinned dilato                                */
  int launcher;                /* the pinned build has a launcher                  */
  struct dl_sweep_pin pin;
  int pin_ok;                  /* the pinned build is as pinned                    */
  char pin_msg[DL_ERROR_MSG_MAX + 64]; /* what is wrong with it, when it is not     */
  struct dl_sweep_index *ix;   /* [nentries] the sweep folder of each entry        */
  int *have_ix;                /* [nentries] laid out                               */
  int *first, *count;          /* [nentries] its jobs in the scheduler             */
  int *source;                 /* [njobs] the job each branches from, or -1        */
};

static void dl__plan_free(struct dl__plan *P) {
  for (int e = 0; P->ix && e < P->pl.nentries; e++) dl_sweep_index_free(&P->ix[e]);
  free(P->ix);
  free(P->have_ix);
  free(P->first);
  free(P->count);
  free(P->source);
  dl_sweep_plan_free(&P->pl);
}

/* Read the plan, resolve --out, check the pinned build (record: the folder's first plan
 * run writes DIR/build.pin; a later one must match it). Prints the refusal; 0 or 1. */
static int dl__plan_open(struct dl__plan *P, const char *file, const char *out, int record) {
  memset(P, 0, sizeof *P);
  struct dl_error err = {0};
  if (dl_sweep_plan_load(file, &P->pl, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep plan: %s\n", err.msg);
    return 1;
  }
  const struct dl_sweep_plan *pl = &P->pl;
  if (record && dl__mkdir_p(out, NULL)) {
    fprintf(stderr, "dilato sweep plan: cannot create %s: %s\n", out, strerror(errno));
    return 1;
  }
  if (!realpath(out, P->dir)) snprintf(P->dir, sizeof P->dir, "%s", out);
  int n = pl->nentries;
  P->ix = calloc((size_t)n, sizeof *P->ix);
  P->have_ix = calloc((size_t)n, sizeof *P->have_ix);
  P->first = calloc((size_t)n, sizeof *P->first);
  P->count = calloc((size_t)n, sizeof *P->count);
  if (!P->ix || !P->have_ix || !P->first || !P->count) return 1;
  /* the pin */
  P->pin_ok = 0;
  if (!pl->build) {
    snprintf(P->pin_msg, sizeof P->pin_msg, "%s: the plan pins no build (no `build = ...;`): make one with "
             "`dilato sweep plan pin %s` (docs/sweep.md, \"Plans\")", pl->path, pl->path);
  } else if (dl_sweep_pin_read(pl->build, &P->pin, &err) != DL_OK) {
    snprintf(P->pin_msg, sizeof P->pin_msg, "%s:%d: build: %s: not a pinned build (make one with `dilato sweep "
             "plan pin %s`)", pl->path, pl->build_line, err.msg, pl->path);
  } else if (dl_sweep_pin_check(pl->build, &P->pin, &err) != DL_OK) {
    snprintf(P->pin_msg, sizeof P->pin_msg, "%s:%d: build: %s", pl->path, pl->build_line, err.msg);
  } else {
    char v[256];
    snprintf(P->bin, sizeof P->bin, "%s/dilato", pl->build);
    snprintf(v, sizeof v, "%s/libexec/dilato", pl->build);
    P->launcher = access(v, X_OK) == 0;
    if (dl__version_of(P->bin, v, sizeof v) != 0 || strcmp(v, P->pin.version))
      snprintf(P->pin_msg, sizeof P->pin_msg, "%s:%d: build: %s --version says \"%s\", %s/" DL_SWEEP_PIN
               " records \"%s\"", pl->path, pl->build_line, P->bin, v, pl->build, P->pin.version);
    else
      P->pin_ok = 1;
  }
  if (P->pin_ok) { /* the folder's record of the build it was run with */
    char rec[PATH_MAX + 32];
    snprintf(rec, sizeof rec, "%s/" DL_SWEEP_PIN_RECORD, P->dir);
    struct dl_sweep_pin was;
    if (dl__path_exists(rec)) {
      if (dl_sweep_pin_read(rec, &was, &err) != DL_OK) {
        P->pin_ok = 0;
        snprintf(P->pin_msg, sizeof P->pin_msg, "%s", err.msg);
      } else if (!dl_sweep_pin_same(&was, &P->pin)) {
        char what[512];
        snprintf(what, sizeof what, "another version: %s", P->pin.version);
        for (int k = 0; !strcmp(was.version, P->pin.version) && k < was.nfiles; k++)
          if (k >= P->pin.nfiles || strcmp(was.file[k], P->pin.file[k]) || was.size[k] != P->pin.size[k] ||
              was.crc[k] != P->pin.crc[k]) {
            snprintf(what, sizeof what, "the same version, but its %s is another file (%lld bytes, CRC-32 %08lx; "
                     "the folder's: %lld bytes, %08lx)", was.file[k], k < P->pin.nfiles ? P->pin.size[k] : 0LL,
                     k < P->pin.nfiles ? P->pin.crc[k] : 0UL, was.size[k], was.crc[k]);
            break;
          }
        P->pin_ok = 0;
        snprintf(P->pin_msg, sizeof P->pin_msg, "%s: %s was run with %s (pinned %s from %s); this plan's build %s is "
                 "%s: a campaign's build never changes under it: pin that build, or run in another folder",
                 rec, P->dir, was.version, was.pinned, was.from, pl->build, what);
      }
    } else if (record && dl_sweep_pin_write(rec, &P->pin, &err) != DL_OK) {
      fprintf(stderr, "dilato sweep plan: %s\n", err.msg);
      return 1;
    }
  }
  if (record && !P->pin_ok) {
    fprintf(stderr, "dilato sweep plan: %s\n", P->pin_msg);
    return 1;
  }
  return 0;
}

/* Lay every sweep of the plan out with the pinned build (`sweep expand`), as the plan
 * run's first step. 0 or 1. */
static int dl__plan_expand(struct dl__plan *P, int update) {
  const struct dl_sweep_plan *pl = &P->pl;
  for (int e = 0; e < pl->nentries; e++) {
    const struct dl_sweep_plan_entry *E = &pl->entries[e];
    int again = 0;
    for (int j = 0; j < e; j++) again |= !strcmp(pl->entries[j].out, E->out);
    if (again) continue;
    char out[PATH_MAX + 300];
    snprintf(out, sizeof out, "%s/%s", P->dir, E->out);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
      int nul = open("/dev/null", O_WRONLY);
      if (nul >= 0) dup2(nul, 1);
      if (update) execl(P->bin, "dilato", "sweep", "expand", E->sweep, "--out", out, "--update", (char *)NULL);
      else execl(P->bin, "dilato", "sweep", "expand", E->sweep, "--out", out, (char *)NULL);
      fprintf(stderr, "dilato sweep plan: cannot run %s: %s\n", P->bin, strerror(errno));
      _exit(127);
    }
    int st = 0;
    while (pid > 0 && waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (pid < 0 || !WIFEXITED(st) || WEXITSTATUS(st)) {
      fprintf(stderr, "dilato sweep plan: %s:%d: sweeps[%d] (%s): `%s sweep expand %s --out %s` failed (above)\n",
              pl->path, E->line, e, E->name, P->bin, E->sweep, out);
      return 1;
    }
  }
  return 0;
}

/* The scheduler's jobs: each entry's points in its order; what each waits for. strict
 * (plan run): every entry laid out, and a branch whose source is a point of an entry
 * not in its `after` refused. 0 or 1. */
static int dl__plan_jobs(struct dl__plan *P, struct dl__sched *S, int strict) {
  const struct dl_sweep_plan *pl = &P->pl;
  struct dl_error err = {0};
  int njobs = 0;
  for (int e = 0; e < pl->nentries; e++) {
    const struct dl_sweep_plan_entry *E = &pl->entries[e];
    char out[PATH_MAX + 300];
    snprintf(out, sizeof out, "%s/%s", P->dir, E->out);
    P->have_ix[e] = dl_sweep_index_read(out, &P->ix[e], &err) == DL_OK;
    if (!P->have_ix[e] && strict) {
      fprintf(stderr, "dilato sweep plan: %s\n", err.msg);
      return 1;
    }
    P->first[e] = njobs;
    P->count[e] = P->have_ix[e] ? (E->npoints ? E->npoints : (int)P->ix[e].npoints) : 0;
    njobs += P->count[e];
  }
  if (dl__sched_alloc(S, njobs, pl->nentries)) return 1;
  P->source = calloc((size_t)njobs + 1, sizeof *P->source);
  if (!P->source) return 1;
  for (int e = 0; e < pl->nentries; e++) {
    const struct dl_sweep_plan_entry *E = &pl->entries[e];
    const struct dl_sweep_index *ix = &P->ix[e];
    S->group_cap[e] = E->jobs;
    for (int k = 0; k < P->count[e]; k++) {
      struct dl__job *J = &S->job[P->first[e] + k];
      const char *name = E->npoints ? E->points[k] : ix->names[k];
      long p = 0;
      while (p < ix->npoints && strcmp(ix->names[p], name)) p++;
      if (p == ix->npoints) {
        fprintf(stderr, "dilato sweep plan: %s:%d: sweeps[%d].points: \"%s\" is not a point of %s (%ld points%s%s%s%s)\n",
                pl->path, E->points_line, e, name, E->out, ix->npoints, ix->npoints ? ": " : "",
                ix->npoints ? ix->names[0] : "", ix->npoints > 1 ? " … " : "",
                ix->npoints > 1 ? ix->names[ix->npoints - 1] : "");
        return 1;
      }
      char out[PATH_MAX + 300];
      snprintf(out, sizeof out, "%s/%s", P->dir, E->out);
      snprintf(J->label, sizeof J->label, "%s/%s", E->name, name);
      snprintf(J->pdir, sizeof J->pdir, "%s/%s", out, ix->folders[p]);
      if (!realpath(J->pdir, J->real)) snprintf(J->real, sizeof J->real, "%s", J->pdir);
      J->bin = P->bin;
      J->launcher = P->launcher;
      J->threads = E->threads;
      J->nice = E->nice;
      J->group = e;
    }
  }
  /* dependencies: the point a branch starts from (grains.from), when it is a point of the
   * plan; else every point of the entries in `after` */
  for (int e = 0; e < pl->nentries; e++) {
    const struct dl_sweep_plan_entry *E = &pl->entries[e];
    int nafter_jobs = 0;
    for (int a = 0; a < E->nafter; a++) nafter_jobs += P->count[E->after[a]];
    for (int k = 0; k < P->count[e]; k++) {
      int j = P->first[e] + k;
      struct dl__job *J = &S->job[j];
      P->source[j] = -1;
      char src[PATH_MAX], rsrc[PATH_MAX];
      if (dl_sweep_point_source(J->pdir, src, sizeof src, &err) != DL_OK) {
        fprintf(stderr, "dilato sweep plan: %s\n", err.msg);
        if (strict) return 1;
        continue;
      }
      int q = -1;
      if (src[0]) {
        dl__resolve(src, rsrc, sizeof rsrc);
        for (int i = 0; i < S->njobs && q < 0; i++) {
          size_t L = strlen(S->job[i].real);
          if (!strncmp(rsrc, S->job[i].real, L) && (rsrc[L] == 0 || rsrc[L] == '/')) q = i;
        }
      }
      if (q == j) {
        fprintf(stderr, "dilato sweep plan: %s:%d: sweeps[%d] (%s): point %s branches from itself\n", pl->path,
                E->line, e, E->name, J->label);
        if (strict) return 1;
        continue;
      }
      if (q >= 0) {
        int f = S->job[q].group, listed = f == e;
        for (int a = 0; a < E->nafter; a++) listed |= E->after[a] == f;
        if (!listed) {
          if (strict) {
            fprintf(stderr, "dilato sweep plan: %s:%d: sweeps[%d] (%s): point %s branches from %s, a point of "
                    "sweeps[%d] (%s), which it does not wait for: add \"%s\" to sweeps[%d].after\n", pl->path,
                    E->line, e, E->name, J->label, S->job[q].label, f, pl->entries[f].name, pl->entries[f].name, e);
            return 1;
          }
        }
        P->source[j] = q;
        J->deps = malloc(sizeof *J->deps);
        if (!J->deps) return 1;
        J->deps[0] = q;
        J->ndeps = 1;
        continue;
      }
      if (src[0] && strict && !strncmp(rsrc, P->dir, strlen(P->dir)))
        printf("note: %s branches from %s, which no entry of the plan runs\n", J->label, rsrc);
      if (!nafter_jobs) continue;
      J->deps = malloc((size_t)nafter_jobs * sizeof *J->deps);
      if (!J->deps) return 1;
      for (int a = 0; a < E->nafter; a++)
        for (int i = 0; i < P->count[E->after[a]]; i++) J->deps[J->ndeps++] = P->first[E->after[a]] + i;
    }
  }
  return 0;
}

static int dl__plan_run(const char *file, struct dl__sopt *o) {
  struct dl__plan P;
  struct dl__sched S;
  memset(&S, 0, sizeof S);
  int rc = DL_EXIT_FAIL;
  if (dl__plan_open(&P, file, o->out, 1) || dl__plan_expand(&P, o->update) || dl__plan_jobs(&P, &S, 1))
    goto out;
  const struct dl_sweep_plan *pl = &P.pl;
  S.jobs = o->jobs_set ? o->jobs : pl->jobs;
  S.wait_others = 1;
  snprintf(S.runner, sizeof S.runner, "sweep plan %ld on %s", (long)getpid(), S.host);
  snprintf(S.banner, sizeof S.banner, " (plan %s, build %s)", pl->path, P.pin.commit);
  printf("plan %s: %d points in %d sweeps, %d at a time, nice %d; build %s (%s)\n", pl->path, S.njobs,
         pl->nentries, S.jobs, pl->nice, P.pin.version, pl->build);
  if (o->dry_run) { /* the order and what each point waits for; nothing runs */
    for (int j = 0; j < S.njobs; j++) {
      const struct dl__job *J = &S.job[j];
      struct dl_sweep_record r;
      dl_sweep_point_read(J->pdir, &r);
      printf("%4d  %-*s  %s", j + 1, 40, J->label, r.ended && r.status == 0 ? "done" : "to run");
      if (P.source[j] >= 0) printf(", after %s (its source)", S.job[P.source[j]].label);
      else if (J->ndeps) printf(", after the %d points of its `after`", J->ndeps);
      printf("\n");
    }
    rc = DL_EXIT_OK;
    goto out;
  }
  fflush(stdout);
  rc = dl__sched_run(&S);
  char what[PATH_MAX + 16];
  snprintf(what, sizeof what, "plan %s", pl->path);
  dl__sched_summary(&S, what);
out:
  dl__sched_free(&S);
  dl__plan_free(&P);
  return rc;
}

static void dl__eta_text(double secs, char *buf, size_t size) {
  if (!(secs >= 0)) snprintf(buf, size, "?");
  else if (secs < 60) snprintf(buf, size, "< 1 min");
  else snprintf(buf, size, "%ld h %02ld min", (long)(secs / 3600), (long)(secs / 60) % 60);
}

static int dl__cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* `plan status`: per entry, its points' states and the particle-steps left; the ETA of
 * each entry assumes the points run in plan order at the total rate seen now. */
static int dl__plan_status(const char *file, struct dl__sopt *o) {
  struct dl__plan P;
  struct dl__sched S;
  memset(&S, 0, sizeof S);
  int rc = DL_EXIT_FAIL;
  if (dl__plan_open(&P, file, o->out, 0) || dl__plan_jobs(&P, &S, 0)) goto out;
  const struct dl_sweep_plan *pl = &P.pl;
  printf("plan %s in %s\n", pl->path, P.dir);
  if (P.pin_ok) printf("build: %s (%s): its files as pinned\n", pl->build, P.pin.version);
  else printf("build: NOT AS PINNED: %s\n", P.pin_msg);
  int n = S.njobs;
  double *left = calloc((size_t)n + 1, sizeof *left), *rates = calloc((size_t)n + 1, sizeof *rates);
  long *grains = calloc((size_t)n + 1, sizeof *grains);
  int *state = calloc((size_t)n + 1, sizeof *state);
  if (!left || !rates || !grains || !state) {
    free(left), free(rates), free(grains), free(state);
    goto out;
  }
  double rate = 0;
  int nrates = 0, nrunning = 0, nleft_points = 0;
  struct dl_sweep_progress *prog = calloc((size_t)n + 1, sizeof *prog);
  long *S_of = calloc((size_t)n + 1, sizeof *S_of), *C_of = calloc((size_t)n + 1, sizeof *C_of);
  for (int j = 0; prog && S_of && C_of && j < n; j++) {
    struct dl__job *J = &S.job[j];
    long ckc = 0;
    const char *stage;
    char when[64], buf[1200], path[PATH_MAX + 16];
    int have_ck = dl__point_ckpt(J->pdir, &ckc, &stage, when, sizeof when);
    state[j] = dl__point_state(J->pdir, S.host, have_ck, buf, sizeof buf);
    int have = dl_sweep_point_progress(J->pdir, &prog[j]);
    struct dl_scene sc;
    struct dl_error e2 = {0};
    snprintf(path, sizeof path, "%s/scene.cfg", J->pdir);
    if (dl_scene_load(path, &sc, &e2) == DL_OK) {
      S_of[j] = sc.steps_per_cycle;
      C_of[j] = sc.cycles;
      grains[j] = sc.n_grains;
      dl_scene_free(&sc);
    }
    if (have && prog[j].grains_total > 0) grains[j] = prog[j].grains_total;
    if (have && prog[j].rate > 0) rates[nrates++] = prog[j].rate;
    if (state[j] == DL__PRUNNING && have && prog[j].rate > 0) {
      rate += prog[j].rate;
      nrunning++;
    }
  }
  for (int j = 0; prog && S_of && C_of && j < n; j++) {
    if (state[j] == DL__PDONE || state[j] == DL__PFAILED) continue;
    long g = grains[j];
    if (g <= 0 && P.source[j] >= 0) g = grains[P.source[j]]; /* a branch: its source's grains */
    double done_c = 0;
    if (!strcmp(prog[j].stage, "cycle")) done_c = (double)prog[j].cycle + prog[j].phase;
    else if (!strcmp(prog[j].stage, "done")) done_c = (double)C_of[j];
    double c = (double)C_of[j] - done_c;
    left[j] = c > 0 && g > 0 ? (double)g * (double)S_of[j] * c : 0;
    nleft_points++;
  }
  free(prog);
  free(S_of);
  free(C_of);
  const char *assumed = "";
  char note[256] = "";
  if (rate <= 0 && nrates > 0) { /* nothing runs: the points' last rates, as many as the plan runs at once */
    qsort(rates, (size_t)nrates, sizeof *rates, dl__cmp_double);
    int k = pl->jobs < nleft_points ? pl->jobs : nleft_points;
    rate = rates[nrates / 2] * (k > 0 ? k : 1);
    assumed = " assumed";
    snprintf(note, sizeof note, " (no point running: %d at %.3g p-steps/s each, the median of the points' last rates)",
             k > 0 ? k : 1, rates[nrates / 2]);
  }
  int wn = 5, wo = 6;
  for (int e = 0; e < pl->nentries; e++) {
    if ((int)strlen(pl->entries[e].name) > wn) wn = (int)strlen(pl->entries[e].name);
    if ((int)strlen(pl->entries[e].out) > wo) wo = (int)strlen(pl->entries[e].out);
  }
  printf("%-*s  %-*s  points  pending  running  stopped  done  failed  left [p-steps]  ETA\n", wn, "sweep", wo,
         "folder");
  long total[5] = {0};
  double cum = 0, all = 0;
  int unlaid = 0;
  for (int e = 0; e < pl->nentries; e++) {
    const struct dl_sweep_plan_entry *E = &pl->entries[e];
    if (!P.have_ix[e]) {
      printf("%-*s  %-*s  not laid out yet (the next `plan run` lays it out; not in the ETA)\n", wn, E->name, wo,
             E->out);
      unlaid++;
      continue;
    }
    long c[5] = {0};
    double l = 0;
    for (int k = 0; k < P.count[e]; k++) {
      int j = P.first[e] + k;
      c[state[j]]++;
      total[state[j]]++;
      l += left[j];
    }
    cum += l;
    all += l;
    char eta[64] = "-";
    if (c[DL__PDONE] < P.count[e]) {
      if (rate > 0) dl__eta_text(cum / rate, eta, sizeof eta);
      else snprintf(eta, sizeof eta, "?");
    }
    printf("%-*s  %-*s  %6d  %7ld  %7ld  %7ld  %4ld  %6ld  %14.3g  %s\n", wn, E->name, wo, E->out, P.count[e],
           c[0], c[1], c[2], c[3], c[4], l, eta);
  }
  printf("%d points:", n);
  for (int s = 0; s < 5; s++) printf("%s %ld %s", s ? "," : "", total[s], dl__state_names[s]);
  if (total[DL__PDONE] + total[DL__PFAILED] == n && !unlaid) {
    printf("; nothing left to run%s\n", total[DL__PFAILED] ? " (a rerun retries the failed points)" : "");
  } else {
    char eta[64] = "?";
    if (rate > 0) dl__eta_text(all / rate, eta, sizeof eta);
    printf("; left %.3g particle-steps (cycling) at%s %.3g p-steps/s (%d point%s running): ETA %s%s%s\n", all,
           assumed, rate, nrunning, nrunning == 1 ? "" : "s", eta, note,
           unlaid ? " (sweeps not laid out yet are not counted)" : "");
  }
  free(left);
  free(rates);
  free(grains);
  free(state);
  rc = DL_EXIT_OK;
out:
  dl__sched_free(&S);
  dl__plan_free(&P);
  return rc;
}

/* `plan pin`: copy a build beside the plan and record it. */
static int dl__plan_pin(const char *file, struct dl__sopt *o) {
  struct dl_sweep_plan pl;
  struct dl_error err = {0};
  if (dl_sweep_plan_load(file, &pl, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep plan pin: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  int rc = DL_EXIT_FAIL;
  char launcher[PATH_MAX] = "", program[PATH_MAX] = "", from[PATH_MAX] = "", path[PATH_MAX + 32];
  if (o->from) {
    struct stat sb;
    if (stat(o->from, &sb) != 0 || !realpath(o->from, from)) {
      fprintf(stderr, "dilato sweep plan pin: --from %s: %s\n", o->from, strerror(errno));
      goto out;
    }
    /* FROM/dilato (or FROM itself), followed through links: beside a launcher lies
     * libexec/dilato, the program; a build without a launcher has the program alone */
    snprintf(path, sizeof path, S_ISDIR(sb.st_mode) ? "%s/dilato" : "%s", from);
    char real[PATH_MAX];
    if (!realpath(path, real)) {
      fprintf(stderr, "dilato sweep plan pin: %s: %s\n", path, strerror(errno));
      goto out;
    }
    snprintf(path, sizeof path, "%s", real);
    char *sl = strrchr(path, '/');
    snprintf(sl ? sl + 1 : path, sizeof path - (size_t)(sl ? sl + 1 - path : 0), "libexec/dilato");
    if (access(path, X_OK) == 0) {
      snprintf(launcher, sizeof launcher, "%s", real);
      snprintf(program, sizeof program, "%s", path);
    } else {
      snprintf(program, sizeof program, "%s", real);
    }
  } else {
    const char *l = getenv("DILATO_LAUNCHER");
    if (l && *l && access(l, X_OK) == 0 && realpath(l, launcher)) {
      snprintf(from, sizeof from, "%s", launcher);
      char *sl = strrchr(from, '/');
      if (sl) *sl = 0;
    }
    if (!realpath("/proc/self/exe", program)) {
      fprintf(stderr, "dilato sweep plan pin: cannot find this program: %s\n", strerror(errno));
      goto out;
    }
    if (!from[0]) snprintf(from, sizeof from, "%s", program);
  }
  if (access(program, X_OK) != 0 || (launcher[0] && access(launcher, X_OK) != 0)) {
    fprintf(stderr, "dilato sweep plan pin: %s: no dilato program there (%s)\n", from, strerror(errno));
    goto out;
  }
  char version[256], commit[64] = "unknown";
  if (dl__version_of(launcher[0] ? launcher : program, version, sizeof version) != 0) {
    fprintf(stderr, "dilato sweep plan pin: %s --version failed\n", launcher[0] ? launcher : program);
    goto out;
  }
  const char *op = strchr(version, '('), *cp = op ? strchr(op, ')') : NULL;
  if (op && cp) snprintf(commit, sizeof commit, "%.*s", (int)(cp - op - 1), op + 1);
  char build[PATH_MAX + 80];
  if (pl.build) snprintf(build, sizeof build, "%s", pl.build);
  else snprintf(build, sizeof build, "%s/build-%s", pl.dir, commit);
  struct dl_sweep_pin pin;
  if (dl__path_exists(build)) {
    if (dl_sweep_pin_read(build, &pin, &err) != DL_OK || dl_sweep_pin_check(build, &pin, &err) != DL_OK) {
      fprintf(stderr, "dilato sweep plan pin: %s\n", err.msg);
      goto out;
    }
    if (strcmp(pin.version, version)) {
      fprintf(stderr, "dilato sweep plan pin: %s is pinned to %s; the build in %s is %s: a pin is never "
              "replaced (name another folder in `build`, for another campaign)\n", build, pin.version, from, version);
      goto out;
    }
    printf("%s: pinned already (%s, pinned %s from %s), its files as pinned\n", build, pin.version, pin.pinned,
           pin.from);
    rc = DL_EXIT_OK;
    goto out;
  }
  const char *base = strrchr(build, '/');
  base = base ? base + 1 : build;
  if (!strncmp(base, "build-", 6) && base[6] && strncmp(base + 6, commit, strlen(base + 6)) &&
      strncmp(commit, base + 6, strlen(commit))) {
    fprintf(stderr, "dilato sweep plan pin: %s:%d: build = \"%s\": the name says commit %s, but the build in %s "
            "is %s\n", pl.path, pl.build_line, base, base + 6, from, version);
    goto out;
  }
  if (dl_sweep_pin_make(build, launcher[0] ? launcher : NULL, program, version, from, &pin, &err) != DL_OK) {
    fprintf(stderr, "dilato sweep plan pin: %s\n", err.msg);
    goto out;
  }
  printf("pinned %s: %s (", version, build);
  for (int k = 0; k < pin.nfiles; k++) printf("%s%s %lld bytes", k ? ", " : "", pin.file[k], pin.size[k]);
  printf("), copied from %s\n", from);
  if (!pl.build) { /* name it in the plan: one line appended, the rest of the file untouched */
    FILE *f = fopen(pl.path, "a");
    int bad = !f;
    if (f) {
      bad |= fprintf(f, "\n# pinned by `dilato sweep plan pin` on %s: %s\nbuild = \"build-%s\";\n", pin.pinned,
                     version, commit) < 0;
      bad |= fclose(f) != 0;
    }
    if (bad) {
      fprintf(stderr, "dilato sweep plan pin: cannot add the build to %s: %s; add `build = \"build-%s\";` by "
              "hand\n", pl.path, strerror(errno), commit);
      goto out;
    }
    printf("%s: added build = \"build-%s\";\n", pl.path, commit);
  }
  if (strstr(commit, "dirty"))
    printf("warning: %s was built from a tree with uncommitted changes: its commit does not say all it runs\n",
           from);
  rc = DL_EXIT_OK;
out:
  dl_sweep_plan_free(&pl);
  return rc;
}

/* ------------------------------------------------------------------ dispatch */

int dl_cli_sweep(int argc, char **argv) {
  int plan = argc >= 2 && !strcmp(argv[1], "plan"); /* `plan VERB`: the verb is the sub-command */
  argc -= plan;
  argv += plan;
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
  if (plan) {
    if (strcmp(sub, "run") && strcmp(sub, "status") && strcmp(sub, "pin"))
      return dl__usage_err("plan: unknown verb '%s' (run, status or pin)", sub);
    if (nargs != 1) return dl__usage_err("plan %s: expected exactly one PLAN.cfg", sub);
    if (!strcmp(sub, "pin")) return dl__plan_pin(args[0], &o);
    if (!o.out) return dl__usage_err("plan %s: --out DIR is required", sub);
    return !strcmp(sub, "status") ? dl__plan_status(args[0], &o) : dl__plan_run(args[0], &o);
  }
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
