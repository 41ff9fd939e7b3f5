/* run.c — `dilato run` and `dilato resume`: option parsing, signals and printing.
 *
 * The run itself (resume decision, snapshot series, output schedule, checkpoints and
 * their series copy, the stop flag) is the library's dl_run (include/dilato/run.h,
 * src/run.c). This file turns the command line into a scene and dl_run_options, sends
 * SIGTERM, SIGINT and SIGUSR1 to dl_run_request_stop, prints the library's messages as
 * "dilato: …" (routine ones not with --quiet) and the progress line, and maps the
 * outcome to the exit status. */
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/run.h"

/* The run the signal handler stops (set once the run is open). */
static struct dl_run *volatile dl__signal_run = NULL;
static void dl__on_signal(int sig) {
  struct dl_run *r = dl__signal_run;
  if (r) dl_run_request_stop(r, sig);
}

struct dl__cli_run {
  int quiet;
};

static void dl__on_message(void *user, enum dl_run_level level, const char *text) {
  const struct dl__cli_run *C = user;
  if (level == DL_RUN_INFO && C->quiet) return;
  fprintf(stderr, "dilato: %s\n", text);
}

/* "HH:MM:SS" of a duration in seconds. */
static void dl__hms(char *buf, size_t len, double sec) {
  if (sec < 0) sec = 0;
  snprintf(buf, len, "%02ld:%02d:%02d", (long)(sec / 3600), (int)(sec / 60) % 60, (int)sec % 60);
}

static void dl__on_progress(void *user, const struct dl_run_progress *p) {
  const struct dl__cli_run *C = user;
  if (C->quiet) return;
  char eta[64] = "", hms[32];
  if (!strcmp(p->eta_of, "cycles")) {
    dl__hms(hms, sizeof hms, p->eta_seconds);
    snprintf(eta, sizeof eta, " ETA %s", hms);
  } else if (!strcmp(p->eta_of, "rain-in")) {
    dl__hms(hms, sizeof hms, p->eta_seconds);
    snprintf(eta, sizeof eta, " ETA rain-in %s", hms);
  } else if (p->settling) {
    snprintf(eta, sizeof eta, " settling");
  }
  /* the team: its split of the force blocks follows the threads' measured speed, so a
   * thread that keeps losing its core to another process shows fewer blocks */
  char team[200] = "";
  if (p->team.one) {
    snprintf(team, sizeof team, " team %d: 1 thread now (%.3g vs %.3g p-steps/s measured)", p->team.team,
             p->team.rate_one, p->team.rate_team);
  } else if (p->team.threads > 1 && p->team.blocks[0] >= 0) {
    int n = snprintf(team, sizeof team, " team %d", p->team.threads);
    for (int k = 0; k < p->team.threads && k < 8 && n < (int)sizeof team - 8; k++)
      n += snprintf(team + n, sizeof team - (size_t)n, "%c%d", k ? '+' : ' ', p->team.blocks[k]);
    snprintf(team + n, sizeof team - (size_t)n, "%s blocks, %ld moves, %ld sleeps", p->team.threads > 8 ? "…" : "",
             p->team.moves, p->team.sleeps);
  }
  fprintf(stderr,
          "%-7s step %lld cycle %ld/%ld phase %.3f grains %ld phi %.4f KE %.3e overlap/d %.4f "
          "z %.2f %.3g p-steps/s%s%s\n",
          dl_sim_stage_name(p->stage), (long long)p->step, p->cycle, p->cycles, p->phase, p->grains,
          p->stats.phi, p->stats.ke, p->stats.max_overlap, p->stats.coordination, p->rate, team, eta);
}

/* The exit status of a run that ended with st (`dilato --help`). */
static int dl__exit_of(enum dl_status st) {
  switch (st) {
    case DL_OK: return DL_EXIT_OK;
    case DL_INTERRUPTED: return DL_EXIT_SIGNALLED;
    case DL_ERR_UNSTABLE: return DL_EXIT_UNSTABLE;
    case DL_ERR_BUSY: return DL_EXIT_BUSY;
    case DL_ERR_NOSPACE: return DL_EXIT_NOSPACE;
    default: return DL_EXIT_FAIL;
  }
}

/* Open, run to the end or to a stop, close: the exit status. */
static int dl__run(const struct dl_scene *sc, const char *out, const struct dl_run_options *o) {
  struct dl_run *run = NULL;
  struct dl_error err = {0};
  enum dl_status ost = dl_run_open(sc, out, o, &run, &err); /* message printed */
  if (ost != DL_OK) return dl__exit_of(ost);
  dl__signal_run = run;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  enum dl_status st = dl_run_advance(run, 0, &err);
  dl__signal_run = NULL;
  dl_run_close(run, NULL);
  return dl__exit_of(st);
}

static const char *dl__run_help =
    "usage: dilato run SCENE.cfg [options]\n"
    "\n"
    "Runs a scene: deposition (rain-in with drag until settled), relaxation, then the\n"
    "dilation cycles. Writes DIR/series.h5 (+ .xdmf) and checkpoints in DIR/restart/.\n"
    "When DIR/restart/ holds checkpoints, the run resumes from the newest valid one\n"
    "(the scene's physics must match it; run length and output settings may change),\n"
    "so a killed or requeued job reruns the very same command.\n"
    "\n"
    "options:\n"
    "  --out DIR              output folder (default: out/<scene name>)\n"
    "  --threads N            threads of the force pass (default: the CPUs this process may\n"
    "                         use: affinity mask, cgroup CPU quota; at most one per 2000\n"
    "                         grains present); results are bit-identical for every N\n"
    "  --until-cycle N        stop after cycle N instead of the scene's cycling.cycles\n"
    "  --checkpoint-every K   checkpoint every K cycles (overrides output.checkpoint_every)\n"
    "  --checkpoint-minutes M and every M minutes of wall time (output.checkpoint_minutes)\n"
    "  --keep K               keep the newest K checkpoints (output.checkpoint_keep)\n"
    "  --quiet                no progress lines on stderr\n"
    "  --help                 this text\n"
    "\n"
    "Progress (stderr, every output.report_seconds): stage, step, cycle, phase, grains,\n"
    "bulk packing fraction, kinetic energy, max overlap/d, mean contacts per grain,\n"
    "particle-steps per second and the estimated time to finish.\n"
    "SIGTERM, SIGINT, SIGUSR1: finish the step, write a checkpoint, exit 75.\n"
    "One writer per run folder: DIR/lock and DIR/lease (host, pid, start, heartbeat) keep a\n"
    "second run out; it exits 5 naming the holder, or, when the holder is writing its last\n"
    "checkpoint after a signal (a requeue racing the old job), waits for it up to\n"
    "DILATO_LOCK_WAIT seconds (default 120) and continues from that checkpoint.\n"
    "Exit status: 0 done, 1 error, 2 usage, 3 unstable (post-mortem checkpoint kept in\n"
    "DIR/restart/postmortem-STEP.h5; the last good checkpoint is untouched), 5 another\n"
    "process writes DIR (nothing touched), 75 signalled.\n";

static const char *dl__resume_help =
    "usage: dilato resume CHECKPOINT.h5 [options]\n"
    "\n"
    "Continues the run stored in a checkpoint (its own scene text is used unless --scene\n"
    "is given). The output folder defaults to the folder that holds restart/.\n"
    "\n"
    "options:\n"
    "  --scene SCENE.cfg      use this scene's run length and output settings (physics\n"
    "                         must match the checkpoint's)\n"
    "  --out DIR              output folder (default: CHECKPOINT's DIR/restart/..)\n"
    "  --until-cycle N        stop after cycle N\n"
    "  --threads N, --checkpoint-every K, --checkpoint-minutes M, --keep K, --quiet\n"
    "                         as for `dilato run`\n";

static int dl__common(int argc, char **argv, int resume) {
  struct dl__cli_run C = {0};
  struct dl_run_options o;
  dl_run_options_init(&o); /* threads 0: chosen from the cores and the grain count */
  o.message = dl__on_message;
  o.progress = dl__on_progress;
  o.user = &C;
  const char *out = NULL, *scene_path = NULL;
  long ck_every = -1, keep = -1;
  double ck_min = -1;
  static const struct option opts[] = {
      {"out", required_argument, 0, 'o'},        {"threads", required_argument, 0, 't'},
      {"until-cycle", required_argument, 0, 'u'}, {"checkpoint-every", required_argument, 0, 'k'},
      {"checkpoint-minutes", required_argument, 0, 'm'}, {"keep", required_argument, 0, 'K'},
      {"quiet", no_argument, 0, 'q'},            {"scene", required_argument, 0, 's'},
      {"help", no_argument, 0, 'h'},             {0, 0, 0, 0}};
  optind = 1;
  opterr = 0;
  int c;
  char *end;
  while ((c = getopt_long(argc, argv, "o:t:u:k:m:K:qs:h", opts, NULL)) != -1) {
    switch (c) {
      case 'o': out = optarg; break;
      case 't':
        o.threads = (int)strtol(optarg, &end, 10);
        if (*end || o.threads < 1 || o.threads > 1024) {
          fprintf(stderr, "dilato: --threads %s: must be an integer in [1, 1024]\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'u':
        o.until_cycle = strtol(optarg, &end, 10);
        if (*end || o.until_cycle < 0) {
          fprintf(stderr, "dilato: --until-cycle %s: must be an integer >= 0\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'k':
        ck_every = strtol(optarg, &end, 10);
        if (*end || ck_every < 0) {
          fprintf(stderr, "dilato: --checkpoint-every %s: must be an integer >= 0\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'm':
        ck_min = strtod(optarg, &end);
        if (*end || !(ck_min >= 0)) {
          fprintf(stderr, "dilato: --checkpoint-minutes %s: must be a number >= 0\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'K':
        keep = strtol(optarg, &end, 10);
        if (*end || keep < 1) {
          fprintf(stderr, "dilato: --keep %s: must be an integer >= 1\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'q': C.quiet = 1; break;
      case 's': scene_path = optarg; break;
      case 'h': fputs(resume ? dl__resume_help : dl__run_help, stdout); return DL_EXIT_OK;
      default:
        fprintf(stderr, "dilato %s: unknown or incomplete option '%s'\n%s", resume ? "resume" : "run",
                argv[optind - 1], resume ? dl__resume_help : dl__run_help);
        return DL_EXIT_USAGE;
    }
  }
  if (optind != argc - 1) {
    fprintf(stderr, "dilato %s: expected exactly one %s\n%s", resume ? "resume" : "run",
            resume ? "CHECKPOINT.h5" : "SCENE.cfg", resume ? dl__resume_help : dl__run_help);
    return DL_EXIT_USAGE;
  }
  const char *arg = argv[optind];
  if (!resume && scene_path) {
    fprintf(stderr, "dilato run: --scene is an option of `dilato resume`\n");
    return DL_EXIT_USAGE;
  }
  struct dl_scene sc;
  struct dl_error err = {0};
  char outbuf[PATH_MAX];
  int have_scene = 0;
  if (!resume) scene_path = arg;
  if (scene_path) {
    if (dl_scene_load(scene_path, &sc, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    have_scene = 1;
  } else {
    struct dl_ckpt_info info;
    if (dl_checkpoint_inspect(arg, &info, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    enum dl_status st = dl_scene_parse(info.scene_text, arg, NULL, &sc, &err);
    dl_ckpt_info_free(&info);
    if (st != DL_OK) {
      fprintf(stderr, "dilato: scene stored in %s: %s\n", arg, err.msg);
      return DL_EXIT_FAIL;
    }
    have_scene = 1;
  }
  if (ck_every >= 0) sc.checkpoint_every = ck_every;
  if (ck_min >= 0) sc.checkpoint_minutes = ck_min;
  if (keep >= 1) sc.checkpoint_keep = (int)keep;
  char srcdir[PATH_MAX];
  if (resume) {
    dl_run_checkpoint_folder(arg, srcdir, sizeof srcdir);
    o.checkpoint = arg;
    o.carry_series = out != NULL; /* --out NEWDIR: carry the series over */
  }
  if (!out) {
    if (resume) {
      snprintf(outbuf, sizeof outbuf, "%s", srcdir);
    } else {
      const char *b = strrchr(arg, '/');
      b = b ? b + 1 : arg;
      snprintf(outbuf, sizeof outbuf, "out/%s", b);
      char *dot = strrchr(outbuf, '.');
      if (dot && dot > outbuf + 4) *dot = 0;
    }
    out = outbuf;
  }
  int rc = dl__run(&sc, out, &o);
  if (have_scene) dl_scene_free(&sc);
  return rc;
}

int dl_cli_run(int argc, char **argv) { return dl__common(argc, argv, 0); }
int dl_cli_resume(int argc, char **argv) { return dl__common(argc, argv, 1); }
