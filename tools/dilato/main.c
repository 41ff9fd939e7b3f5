/* main.c — the `dilato` program: dispatches sub-commands and prints top-level help.
 *
 * Signals from the first instruction: SIGTERM, SIGINT and SIGUSR1 are caught before
 * main runs (a constructor); the static launcher `dilato` blocks them before it execs
 * this program, so that the dynamic loader's few milliseconds are covered too. Until the step loop takes them over (run.c: finish the
 * step, write a checkpoint, exit 75), a signal means there is nothing new to save: the
 * handler says so and exits 75 at once, so a Slurm requeue reruns the same command,
 * which starts afresh or resumes from the last checkpoint. Everything written before
 * that point is written kill-safely (atomic renames), as for a kill -9. */
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "dilato/dilato.h"

static const char *dl__usage =
    "usage: dilato <command> [options]\n"
    "\n"
    "Simulates a 2D granular column under thermal cycling (Percier, Divoux & Taberlet)\n"
    "with checkpointed, bit-identically resumable long runs.\n"
    "\n"
    "commands:\n"
    "  run SCENE.cfg [--out DIR] [--threads N] [--quiet] ...\n"
    "                      run a scene; resumes from DIR/restart/ when it holds checkpoints\n"
    "  resume CHECKPOINT.h5 [--until-cycle N] [--out DIR] ...\n"
    "                      continue from a named checkpoint\n"
    "  inspect FILE.h5     print a checkpoint's schema, step, cycle, scene, checksums\n"
    "  diff A.h5 B.h5      compare two checkpoints; exit 0 only if bit-identical\n"
    "  check SCENE.cfg...  validate scene files and print derived quantities\n"
    "  sweep expand|slurm|local|status|plan ...\n"
    "                      parameter sweeps: one scene per point, run here or as a Slurm array\n"
    "  status RUN_DIR...   stage, cycle, φ, rate, ETA and last checkpoint of a run, also\n"
    "                      while it is running\n"
    "  export SERIES.h5 --format lammps|xyz|h5md3|vtk|lammps-data [--frames A:B] --out FILE\n"
    "                      write frames as a LAMMPS dump, extended XYZ (OVITO, VMD, ASE)\n"
    "                      or 3-D H5MD (MDAnalysis); the contact network as VTK line cells\n"
    "                      (ParaView) or a LAMMPS data file with bonds (OVITO)\n"
    "  mobilisation SCENE.cfg [--cycles N] [--samples K] [--out DIR]\n"
    "                      friction mobilised per height over cycles of a branch: contacts\n"
    "                      at their Coulomb cap (sliding), mean |F_t|/(mu F_n)\n"
    "  movie SERIES.h5 --out FILE.mp4|FILE.gif|FILE.png [--frames A:B] [--color MODE] ...\n"
    "                      draw the column: a PNG frame, or an MP4 or GIF movie (ffmpeg),\n"
    "                      grains coloured by displacement, hot spots or id, force chains\n"
    "  help COMMAND        explain a command's options (the same as COMMAND --help)\n"
    "  --version           print the version, the git hash and the kernels' instruction set\n"
    "\n"
    "`dilato help <command>` (or `dilato <command> --help`) explains each command's\n"
    "options; `man dilato` after `cmake --install`.\n"
    "\n"
    "exit status: 0 done, 1 error, 2 bad command line, 3 run became unstable (post-mortem\n"
    "checkpoint kept), 4 diff: states differ, 5 run/resume: another process writes the run\n"
    "folder (nothing touched), 6 run/resume: no space left on the disk (the last good\n"
    "checkpoint and the series are kept; rerun where there is room), 75 stopped by\n"
    "SIGTERM/SIGINT/SIGUSR1 after\n"
    "writing a checkpoint (rerun the same command to continue).\n";

static void dl__startup_signal(int sig) {
  static const char msg[] =
      "dilato: stopped by a signal before the run loop: nothing to save yet; rerun the same "
      "command (it starts afresh, or resumes from the last checkpoint)\n";
  ssize_t w = write(2, msg, sizeof msg - 1);
  (void)w;
  (void)sig;
  _exit(DL_EXIT_SIGNALLED);
}

__attribute__((constructor)) static void dl__startup_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__startup_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  /* the launcher (tools/launcher/launcher.c) and `dilato sweep` start this program with
   * the three blocked, so that one sent while the dynamic loader worked is pending, not
   * fatal: with the handler in place it is delivered now (exit 75) */
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGUSR1);
  sigprocmask(SIG_UNBLOCK, &set, NULL);
}

int dl_cli_check(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    printf("usage: dilato check SCENE.cfg [SCENE.cfg ...]\n\n"
           "Parses and validates each scene file completely and sets it up as a run would\n"
           "(one step in memory, nothing is written: it refuses what `dilato run` refuses\n"
           "at set-up and at its first step), and prints t_c, the time step, its stability limit and ΔT_c.\n"
           "Exit status 0 when every file is valid, 1 otherwise.\n");
    return argc < 2 ? DL_EXIT_USAGE : DL_EXIT_OK;
  }
  int bad = 0;
  for (int a = 1; a < argc; a++) {
    struct dl_scene sc;
    struct dl_error err = {0};
    if (dl_scene_load(argv[a], &sc, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      bad = 1;
      continue;
    }
    long ngrains = sc.grains_file ? sc.init.n : sc.n_grains;
    /* set the scene up as a fresh run would (grains placed, the neighbour grid built; a
     * branch validated against its source), so that check refuses what run refuses */
    struct dl_sim *b = NULL;
    if (dl_sim_create(&sc, &b, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      dl_scene_free(&sc);
      bad = 1;
      continue;
    }
    if (sc.grains_from) {
      ngrains = dl_sim_ngrains(b);
      /* the checkpoint it resolved to is the first quoted path of its provenance line */
      const char *t = dl_sim_scene(b)->text, *mark = "# dilato branch: from \"";
      const char *p = t ? strstr(t, mark) : NULL, *q = p ? strchr(p + strlen(mark), '"') : NULL;
      printf("%s: branches from %.*s at step %lld, cycle %ld\n", argv[a],
             p && q ? (int)(q - p - strlen(mark)) : (int)strlen(sc.grains_from),
             p && q ? p + strlen(mark) : sc.grains_from, (long long)dl_sim_step(b), dl_sim_cycle(b));
    }
    /* one step, in memory: a state the step loop stops at once (grains a file places
     * overlapping beyond the limit) is refused here as `dilato run` refuses it */
    if (dl_sim_advance(b, 1, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s: a run stops at its first step: %s\n", argv[a], err.msg);
      dl_sim_free(b);
      dl_scene_free(&sc);
      bad = 1;
      continue;
    }
    dl_sim_free(b);
    /* ΔT/ΔT_c, or why there is no ΔT_c (μ = 0 or no gravity make it 0) */
    char rel[96];
    const double dtc = dl_scene_critical_amplitude(&sc);
    if (dtc > 0 && isfinite(dtc))
      snprintf(rel, sizeof rel, "%.3g ΔT_c", sc.amplitude / dtc);
    else
      snprintf(rel, sizeof rel, "no ΔT_c (ΔT_c = %g: μ = %g, k_t = %g, g = %g)", dtc, sc.mu, sc.kt, sc.gravity);
    /* the tangential spring's law: slip rule and stiffness (none without friction) */
    char law[128];
    if (sc.effects & (DL_EFFECT_FRICTION | DL_EFFECT_WALL_FRICTION))
      snprintf(law, sizeof law, "%s, k_t %s", dl_slip_name(sc.slip),
               sc.kt_scaling == DL_KT_REFF ? "reff (2 k_t r_eff / R)" : dl_kt_scaling_name(sc.kt_scaling));
    else
      snprintf(law, sizeof law, "none (no friction)");
    printf("%s: ok: %ld grains, L = %g, t_c = %.4g, dt = %.4g (t_c/%.1f, limit %.4g), "
           "ΔT = %g = %s, slip rule %s\n",
           argv[a], ngrains, sc.width,
           dl_scene_collision_time(&sc), sc.dt, dl_scene_collision_time(&sc) / sc.dt,
           dl_scene_dt_limit(&sc), sc.amplitude, rel, law);
    dl_scene_free(&sc);
  }
  return bad ? DL_EXIT_FAIL : DL_EXIT_OK;
}

/* DILATO_ISA picks a lower kernel path than the CPU's widest (README.md). A value that
 * names no path is an error (it was ignored silently before); one above what this CPU
 * runs, or any value in a build compiled for this CPU only, is said and then ignored. */
static int dl__check_isa_env(void) {
  const char *want = getenv("DILATO_ISA");
  if (!want || !*want) return 0;
  static const char *const names[] = {"x86-64", "sse2", "avx2", "avx512"};
  int known = 0;
  for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) known |= !strcmp(want, names[k]);
  if (!known) {
    fprintf(stderr, "dilato: DILATO_ISA=%s: not a kernel path: x86-64 (or sse2), avx2 or avx512; "
            "unset it to use the widest one this CPU has\n", want);
    return -1;
  }
  const char *got = dl_kernel_isa();
  if (!strcmp(got, "native"))
    fprintf(stderr, "dilato: DILATO_ISA=%s ignored: this build is compiled for its build "
            "machine only (-DDILATO_NATIVE=ON) and has one kernel path\n", want);
  else if (strcmp(got, want) && !(!strcmp(want, "sse2") && !strcmp(got, "x86-64")))
    fprintf(stderr, "dilato: DILATO_ISA=%s: this CPU does not run it; using %s\n", want, got);
  return 0;
}

int main(int argc, char **argv) {
  struct {
    const char *name;
    int (*fn)(int, char **);
  } cmds[] = {{"run", dl_cli_run},         {"resume", dl_cli_resume}, {"inspect", dl_cli_inspect},
              {"diff", dl_cli_diff},       {"check", dl_cli_check},   {"sweep", dl_cli_sweep},
              {"status", dl_cli_status},   {"export", dl_cli_export},
              {"mobilisation", dl_cli_mobilisation}, {"movie", dl_cli_movie}};
  const size_t ncmds = sizeof cmds / sizeof cmds[0];
  if (argc >= 3 && !strcmp(argv[1], "help")) { /* dilato help CMD = dilato CMD --help */
    if (!strcmp(argv[2], "help")) { /* help on help: the list of commands */
      fputs(dl__usage, stdout);
      return DL_EXIT_OK;
    }
    for (size_t k = 0; k < ncmds; k++)
      if (!strcmp(argv[2], cmds[k].name)) {
        char *sub[] = {argv[2], "--help", NULL};
        return cmds[k].fn(2, sub);
      }
    fprintf(stderr, "dilato: help: unknown command '%s'\n\n%s", argv[2], dl__usage);
    return DL_EXIT_USAGE;
  }
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    fputs(dl__usage, argc < 2 ? stderr : stdout);
    return argc < 2 ? DL_EXIT_USAGE : DL_EXIT_OK;
  }
  if (dl__check_isa_env() != 0) return DL_EXIT_USAGE;
  if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
    printf("dilato %s (%s)\nkernels: %s\n", dl_version(), dl_git_hash(), dl_kernel_isa());
    return DL_EXIT_OK;
  }
  for (size_t k = 0; k < ncmds; k++)
    if (!strcmp(argv[1], cmds[k].name)) return cmds[k].fn(argc - 1, argv + 1);
  fprintf(stderr, "dilato: unknown command '%s'\n\n%s", argv[1], dl__usage);
  return DL_EXIT_USAGE;
}
