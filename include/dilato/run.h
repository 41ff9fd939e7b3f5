/* dilato/run.h — a whole run in a run folder: the library's run loop.
 *
 * A run folder OUT holds OUT/series.h5 (+ .xdmf), OUT/restart/ckpt-STEP.h5 (the
 * checkpoints), OUT/restart/series-backup.h5 (the copy of the series taken with each
 * checkpoint), OUT/restart/postmortem-STEP.h5 (the state of a run that became
 * unstable) and OUT/status.txt (rewritten with every progress report). A struct dl_run
 * owns all of it: the simulation, the series writer, the output schedule (a frame at
 * phase 0 of every snapshot_every-th cycle and at the sub-cycle phases, the stress
 * profile sampled at 50 fixed phases per cycle, checkpoints every K cycles, every M
 * minutes, at the end and on a stop request, keeping the newest few), the decision to
 * start fresh or to resume, and a stop flag a signal handler may set.
 *
 *   struct dl_run_options o;
 *   dl_run_options_init(&o);
 *   struct dl_run *run;
 *   if (dl_run_open(&scene, "out/quick", &o, &run, &err) != DL_OK) ...;
 *   enum dl_status st = dl_run_advance(run, 0, &err);   // 0: until done or stopped
 *   dl_run_close(run, &err);
 *
 * Every event happens at a step fixed by the saved state (never by wall time, except
 * *when* a timed checkpoint is taken, which does not change the trajectory), so a run
 * reopened from any of its checkpoints writes exactly the frames and states of a run
 * that never stopped. `dilato run` and `dilato resume` are this loop plus option
 * parsing, signal handlers and printing.
 *
 * In memory: out_dir NULL runs the same loop with no folder at all — no lock, series,
 * checkpoints or status file; the run starts fresh (or from options.checkpoint, read only)
 * and is seen through options.observe. This is how the tools measure a state without
 * touching the run it came from (`dilato mobilisation`).
 *
 * Observers: options.observe is called with read access to the simulation after every
 * stretch of steps, and at the events of the cycle: each cycle boundary (phase 0; also
 * the first one a run reaches or starts at) and, with options.observe_samples = K > 0, the
 * phases q/K, q = 1 … K−1, of every cycle (the step floor(S q / K) into a cycle of S
 * steps). The run cuts its stretches of steps at those phases, which changes no bit.
 *
 * Messages: the library never prints. Each note, warning and the message of an error
 * that ends a call goes, as it happens, to options.message (when set) with its level;
 * err gets the ending error as well. */
#ifndef DILATO_RUN_H
#define DILATO_RUN_H

#include <stddef.h>
#include <stdint.h>

#include "dilato/dilato.h"
#include "dilato/scene.h"
#include "dilato/status.h"

#ifdef __cplusplus
extern "C" {
#endif

struct dl_run;

enum dl_run_level {
  DL_RUN_INFO = 0, /* routine: resuming, a checkpoint written, done (a quiet front end drops it) */
  DL_RUN_NOTE = 1  /* warnings, refusals, errors, a stop: always worth showing                 */
};

/* What an observer is told (options.observe). */
enum dl_run_event_kind {
  DL_RUN_EVENT_STEPS = 0,  /* a stretch of steps is done (any stage), no event of the cycle   */
  DL_RUN_EVENT_SAMPLE = 1, /* phase q/K of a cycle reached (options.observe_samples = K)       */
  DL_RUN_EVENT_CYCLE = 2   /* a cycle boundary: phase 0 of cycle `cycle` (cycles completed)    */
};
struct dl_run_event {
  enum dl_run_event_kind kind;
  int stage;                /* 0 deposit, 1 relax, 2 cycle, 3 done                          */
  int64_t step;
  long cycle;               /* completed cycles                                             */
  long sample;              /* DL_RUN_EVENT_SAMPLE: q in 1 … K−1; else 0                      */
  double phase;             /* θ in [0,1)                                                   */
  const struct dl_sim *sim; /* the state now (read only: dl_sim_get_*, dl_sim_stats, …)     */
};

/* What a progress report says (every scene output.report_seconds, and at the end). */
struct dl_run_progress {
  int stage;                 /* 0 deposit, 1 relax, 2 cycle, 3 done                        */
  int64_t step;
  long cycle, cycles;        /* completed cycles / cycles the run stops after              */
  double phase;              /* θ in [0,1)                                                 */
  long grains, grains_total; /* grains present / grains the scene has in the end           */
  struct dl_sim_stats stats; /* φ, kinetic energy, overlap, coordination, heights          */
  double rate;               /* particle-steps per second since the previous report        */
  double eta_seconds;        /* estimated seconds to the end of eta_of; -1: no estimate    */
  const char *eta_of;        /* "cycles", "rain-in", or "" (no estimate)                   */
  int settling;              /* 1: rain-in over, the deposition settles (no estimate)      */
  struct dl_sim_team team;   /* threads, their split of the force blocks, moves of the split */
};

struct dl_run_options {
  const char *checkpoint; /* NULL: resume from the newest valid checkpoint of OUT/restart, else
                             start fresh; a path: resume from that checkpoint       (NULL) */
  int carry_series;       /* with checkpoint: when OUT has no series of its own, copy the frames
                             the checkpoint covers from the run folder it belongs to
                             (`dilato resume CKPT --out NEWDIR`)                       (0) */
  long until_cycle;       /* stop after this cycle instead of the scene's cycling.cycles (-1) */
  int threads;            /* threads of the force pass; 0: the CPUs this process may use
                             (affinity mask, cgroup CPU quota; at most one per 2000 grains
                             present); the bits are the same for every count          (0) */
  void (*message)(void *user, enum dl_run_level level, const char *text); /* (NULL) */
  void (*progress)(void *user, const struct dl_run_progress *p);           /* (NULL) */
  /* called as the struct dl_run_event above says; a nonzero return stops the run as
     dl_run_request_stop does (a checkpoint, DL_INTERRUPTED; in memory, no checkpoint)  */
  int (*observe)(void *user, const struct dl_run_event *ev);                 /* (NULL) */
  long observe_samples;   /* K: also observe phases q/K of each cycle                  (0) */
  void *user;             /* passed to message, progress and observe              (NULL) */
};

/* The defaults above. */
void dl_run_options_init(struct dl_run_options *o);

/* Open the run folder out_dir (created when missing; NULL: a run in memory, above) for the scene sc (read during the
 * call only: the simulation keeps its own copy) and decide fresh vs resume: opt->checkpoint, else the newest valid
 * checkpoint in out_dir/restart (the scene's physics must match it), else a fresh
 * simulation. A resume continues the series from the copy taken at the checkpoint when
 * that one is sound, else from series.h5 itself (both checked in a forked child); an
 * existing series that no checkpoint covers is moved aside, never deleted. opt may be
 * NULL (defaults). Nothing is stepped yet. */
enum dl_status dl_run_open(const struct dl_scene *sc, const char *out_dir, const struct dl_run_options *opt,
                           struct dl_run **out, struct dl_error *err);

/* Step the run, writing frames, stress samples and checkpoints on schedule, for at most
 * max_steps steps (<= 0: no limit). Returns
 *   DL_OK            max_steps done, or the run finished (dl_run_done: a final checkpoint
 *                    is written and the series closed);
 *   DL_INTERRUPTED   a stop was requested: a checkpoint of the step reached is written;
 *                    the run may be advanced again or closed;
 *   DL_ERR_UNSTABLE  the simulation became unstable: its state is kept as
 *                    out_dir/restart/postmortem-STEP.h5, the last good checkpoint is untouched;
 *   another error    nothing more can be done with this run (close it). */
enum dl_status dl_run_advance(struct dl_run *run, int64_t max_steps, struct dl_error *err);

/* Ask the run to stop at the end of the current stretch of steps (at most a couple of
 * thousand), write a checkpoint and return DL_INTERRUPTED. sig: the signal number, or 0
 * for a stop that is no signal. Async-signal-safe: it only stores a sig_atomic_t. */
void dl_run_request_stop(struct dl_run *run, int sig);

/* 1 when the run has finished (every cycle done), else 0. */
int dl_run_done(const struct dl_run *run);

/* The simulation (read-only: state, statistics, dl_sim_state_hash). */
const struct dl_sim *dl_run_sim(const struct dl_run *run);

/* The run folder a checkpoint belongs to: DIR for DIR/restart/ckpt-STEP.h5 (else the
 * checkpoint's own folder, "." for a bare file name). */
void dl_run_checkpoint_folder(const char *ckpt, char *buf, size_t size);

/* Close the series and free everything; NULL is fine. A run that was not finished can be
 * reopened from its checkpoints. Returns the status of closing the series. */
enum dl_status dl_run_close(struct dl_run *run, struct dl_error *err);

#ifdef __cplusplus
}
#endif

#endif
