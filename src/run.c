/* run.c — a whole run in a run folder (include/dilato/run.h): fresh start or resume,
 * the output schedule, checkpoints, the stop flag, progress reports.
 *
 * The loop advances the simulation to its next event and handles it: the series starts
 * at the first cycle boundary of the run (cycle 0, or the cycle a branch starts at), a
 * frame is written at phase 0 of every snapshot_every-th cycle and at the sub-cycle
 * phases, the stress profile is sampled at 50 fixed phases per cycle, a checkpoint is
 * written every checkpoint_every cycles, every checkpoint_minutes of wall time, at the
 * end and on a stop request, a post-mortem state when the run becomes unstable. Every
 * event is tied to a step number of the saved state, so a resumed run writes what a run
 * that never stopped writes; how the steps are cut into calls of dl_sim_advance does not
 * change the bits.
 *
 * The checkpoint transaction (dl__checkpoint). HDF5 files are not crash-safe: a kill -9
 * in the middle of a frame write can leave series.h5 unreadable. So a checkpoint is
 * written together with a copy of the series, in this order:
 *   1. flush the series: series.h5 is a complete HDF5 file holding F frames;
 *   2. refuse early, writing nothing, when the disk cannot hold another checkpoint of the
 *      last one's size (the writers then reserve their exact bytes: src/dl_space.h);
 *   3. copy series.h5 to restart/series-backup.h5 atomically (backup.tmp, fsync, rename,
 *      fsync of the folder); skipped with a warning when there is no room for both
 *      (the checkpoint matters more);
 *   4. write restart/ckpt-STEP.h5 atomically (temp file, fsync, rename, fsync of the
 *      folder), recording F;
 *   5. prune the checkpoints to the newest checkpoint_keep.
 * What a crash leaves: before the rename of 3, the previous copy and the previous
 * checkpoints, which agree (the copy holds at least the frames the newest checkpoint
 * counts); between 3 and 4, a copy with more frames than the newest checkpoint counts
 * (a resume cuts them back: dl_series_reopen); after 4, the new pair, and at worst a
 * checkpoint too many until the next prune. A post-mortem state is written without the
 * copy and is never resumed from on its own.
 * How dl_run_open recovers: it takes the newest checkpoint that verifies (damaged ones
 * are skipped and named), then checks, in a forked child, the copy and then series.h5
 * for the frames the checkpoint counts; the first that passes is continued (series.h5
 * as it was is kept as series.h5.before-resume when the copy is used). When neither
 * passes the open is refused with a message saying what to put back. This is also the
 * protocol of docs/robustness.md ("Checkpoint and series copy"). */
#include "dilato/run.h"
#include "team.h"
#include "timing.h"

#include <errno.h>
#include <math.h>
#include <limits.h>
#include <omp.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

#include "dilato/checkpoint.h"
#include "dilato/series.h"
#include "contacts.h"
#include "dl_fs.h"
#include "sim.h"
#include "run_rate.h"
#include "lock.h"

#define DL__RUN_STRESS_SAMPLES 50 /* stress samples per cycle (fixed phases)            */
#define DL__RUN_CHUNK 2000        /* most steps per dl_sim_advance between event checks */
#define DL__RUN_GRAINS_PER_THREAD 2000

struct dl_run {
  char out[PATH_MAX], restart_dir[PATH_MAX], series_path[PATH_MAX];
  struct dl_run_options opt;
  struct dl_scene scene; /* the caller's scene with the run's cycle count: a shallow copy,
                            read only by dl_run_open (the simulation keeps a deep one)  */
  struct dl_sim *sim;
  struct dl_series_writer *series;
  struct dl_lock *lock; /* one writer per run folder (src/lock.h), from open to close */
  volatile sig_atomic_t stop; /* 0, a signal number, or -1 (a stop that is no signal)   */
  int done;
  int mem;                   /* a run in memory (out_dir NULL): no folder, nothing written */
  int64_t obs_step;          /* the step of the last observer call (-1: none yet)       */
  double t_start, t_last_report, t_last_ckpt;
  double ckpt_cost;          /* wall time of the last checkpoint transaction [s]        */
  int64_t step_last_report;
  double rate_last;          /* the last rate measured over at least 1 s (0: none yet) */
  double *frame;                      /* one block holding the five buffers below   */
  double *pos, *vel, *sxx, *syy, *sxy; /* a frame: [n][2], [n][2], 3 × [nslices]      */
  int64_t last_ckpt_step;
  char last_ckpt[PATH_MAX + 64]; /* the last good checkpoint: loaded or written ("" none) */
  long long last_ckpt_bytes; /* size of the last checkpoint written (0: none yet)   */
  double t_rain0;            /* progress report: first report of the rain-in …       */
  long n_rain0;              /* … and the grains present then (ETA of the rain-in)   */
};

/* A message to the caller's callback (never printed here). */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void dl__say(const struct dl_run *R, enum dl_run_level level, const char *fmt, ...) {
  if (!R->opt.message) return;
  char buf[DL_ERROR_MSG_MAX + PATH_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  R->opt.message(R->opt.user, level, buf);
}

/* End a call with an error: the message goes to the callback and into err. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static enum dl_status dl__fail(const struct dl_run *R, struct dl_error *err, enum dl_status st,
                               const char *fmt, ...) {
  char buf[DL_ERROR_MSG_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (st == DL_ERR_NOSPACE) { /* what is safe, and what to do */
    size_t n = strlen(buf);
    if (R->last_ckpt[0]) {
      snprintf(buf + n, sizeof buf - n, ". The run stopped; nothing is lost: the last good checkpoint is %.1500s "
               "and the series holds every frame it counts; rerun the same command where the disk has "
               "room, and the run resumes from it", R->last_ckpt);
    } else {
      snprintf(buf + n, sizeof buf - n, ". The run stopped before its first checkpoint: no checkpoint to "
               "resume from, and nothing written before is touched; rerun the same command where the disk "
               "has room, and the run starts again");
    }
  }
  dl_error_set(err, st, "%s", buf);
  if (R->opt.message) R->opt.message(R->opt.user, DL_RUN_NOTE, buf);
  return st;
}

void dl_run_checkpoint_folder(const char *ckpt, char *buf, size_t size) {
  /* CHECKPOINT is DIR/restart/ckpt-*.h5: DIR is the run folder it belongs to */
  snprintf(buf, size, "%s", ckpt);
  char *sl = strrchr(buf, '/');
  if (sl) *sl = 0; else snprintf(buf, size, ".");
  size_t L = strlen(buf);
  if (L >= 8 && !strcmp(buf + L - 8, "/restart")) buf[L - 8] = 0;
  else if (!strcmp(buf, "restart")) snprintf(buf, size, ".");
}

/* grains.from names a checkpoint, or a run folder: then its newest valid checkpoint
 * (DIR/restart/ckpt-*.h5, as a resume would pick it). */
static enum dl_status dl__branch_source_file(const char *from, char *file, size_t size, struct dl_error *err) {
  struct stat st;
  if (stat(from, &st) != 0 || !S_ISDIR(st.st_mode)) {
    snprintf(file, size, "%s", from);
    return DL_OK;
  }
  char dir[PATH_MAX], skipped[2048] = "";
  snprintf(dir, sizeof dir, "%s/restart", from);
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) snprintf(dir, sizeof dir, "%s", from);
  enum dl_status r = dl_checkpoint_latest(dir, file, size, skipped, sizeof skipped, err);
  if (r == DL_ERR_NOTFOUND)
    return dl_error_set(err, DL_ERR_NOTFOUND, "no valid checkpoint in the run folder %s%s%s", dir,
                        skipped[0] ? " (skipped: " : "", skipped[0] ? skipped : "");
  return r;
}

/* The public dl_sim_create (include/dilato/dilato.h) lives in the run layer, because a
 * branch (grains.from) starts from a checkpoint file: it is found and loaded here, and the
 * core applies the scene to the loaded state (dl__branch_apply, src/branch.c). Without
 * grains.from it is the core's own creation (dl__sim_create_fresh, src/sim.c). */
enum dl_status dl_sim_create(const struct dl_scene *sc, struct dl_sim **out, struct dl_error *err) {
  if (!sc || !out) return dl_error_set(err, DL_ERR_ARG, "dl_sim_create: NULL argument");
  if (!sc->grains_from) return dl__sim_create_fresh(sc, out, err);
  *out = NULL;
  struct dl_sim *s = NULL;
  char file[PATH_MAX];
  enum dl_status st = dl__branch_source_file(sc->grains_from, file, sizeof file, err);
  if (st == DL_OK) st = dl_checkpoint_load(file, NULL, &s, NULL, err);
  if (st != DL_OK) {
    dl_error_prefix(err, "%s: grains.from = \"%.300s\": cannot read the source", sc->path ? sc->path : "(scene)",
                    sc->grains_from);
    return st;
  }
  char full[PATH_MAX], writer[128] = "unknown";
  const char *where = realpath(file, full) ? full : file;
  struct dl_ckpt_info info;
  struct dl_error e2 = {0};
  memset(&info, 0, sizeof info);
  if (dl_checkpoint_inspect(file, &info, &e2) == DL_OK)
    snprintf(writer, sizeof writer, "%s (%s)", info.code_version, info.git_hash);
  dl_ckpt_info_free(&info);
  return dl__branch_apply(sc, where, writer, s, out, err);
}

void dl_run_options_init(struct dl_run_options *o) {
  memset(o, 0, sizeof *o);
  o->until_cycle = -1;
}

void dl_run_request_stop(struct dl_run *run, int sig) {
  if (run) run->stop = sig ? sig : -1;
  if (run) dl__lock_stopping(run->lock); /* a new writer waits for our last checkpoint */
}

int dl_run_done(const struct dl_run *run) { return run && run->done; }
const struct dl_sim *dl_run_sim(const struct dl_run *run) { return run ? run->sim : NULL; }

/* ---------------------------------------------------------------- checkpoints ---- */

static void dl__series_backup_path(const struct dl_run *R, char *out, size_t len) {
  snprintf(out, len, "%s/series-backup.h5", R->restart_dir);
}

/* The checkpoint transaction of the header comment. kind: "periodic", "timed", "final",
 * "signal" or "postmortem" (no series copy, no pruning, its own file name). */
static enum dl_status dl__checkpoint(struct dl_run *R, const char *kind, struct dl_error *err) {
  if (R->mem) return DL_OK; /* a run in memory writes nothing */
  struct dl_error e = {0};
  const double t0 = dl__clock();
  char path[PATH_MAX + 64];
  const int postmortem = !strcmp(kind, "postmortem");
  if (R->series && dl_series_flush(R->series, &e) != DL_OK) return dl__fail(R, err, e.status, "%s", e.msg);
  long frames = R->series ? dl_series_writer_frames(R->series) : 0;
  if (postmortem)
    snprintf(path, sizeof path, "%s/postmortem-%012lld.h5", R->restart_dir, (long long)dl_sim_step(R->sim));
  else
    dl_checkpoint_name(R->restart_dir, dl_sim_step(R->sim), path, sizeof path);
  /* A full disk (HDF5 1.10 does not survive ENOSPC): the checkpoint writer and the
   * series writer reserve their bytes before HDF5 writes any (dl_space.h), so a write
   * either completes or leaves its file as it was. Here, before the library's exact
   * check, a cheap refusal from the last checkpoint's size. */
  struct statvfs vfs;
  long long avail = -1;
  if (statvfs(R->restart_dir, &vfs) == 0) avail = (long long)vfs.f_bavail * (long long)vfs.f_frsize;
  const long long ck = R->last_ckpt_bytes;
  const long long need = ck > 0 ? ck + ck / 4 + 65536 : dl_checkpoint_size_bound(R->sim);
  if (ck > 0 && avail >= 0 && avail < need)
    return dl__fail(R, err, DL_ERR_NOSPACE,
                    "no space for a checkpoint in %s: %lld bytes free, about %lld needed "
                    "(the last one took %lld)", R->restart_dir, avail, need, ck);
  /* The flushed series is a complete HDF5 file: keep a copy of it before the checkpoint
   * that counts its frames. A checkpoint matters more than the copy: without room for
   * both, the copy is skipped (a resume then continues from series.h5 itself, which a
   * failed append no longer damages; it is checked first). */
  if (R->series && !postmortem) {
    char bpath[PATH_MAX + 32];
    dl__series_backup_path(R, bpath, sizeof bpath);
    struct stat sst;
    long long sb = stat(R->series_path, &sst) == 0 ? (long long)sst.st_size : 0;
    const char *kept = dl__path_exists(bpath) ? "the previous copy is kept; it serves only a resume from an "
                                                "older checkpoint" : "there is no copy yet";
    if (avail >= 0 && avail < sb + need + 65536)
      dl__say(R, DL_RUN_NOTE, "warning: no room for a copy of the series (%lld bytes) beside the "
              "checkpoint in %s; %s", sb, R->restart_dir, kept);
    else if (dl__copy_atomic(R->series_path, bpath))
      dl__say(R, DL_RUN_NOTE, "warning: cannot copy the series to %s: %s (%s)", bpath, strerror(errno), kept);
  }
  if (dl_checkpoint_write(R->sim, path, frames, &e) != DL_OK) {
    if (e.status == DL_ERR_NOSPACE || strstr(e.msg, "no space left"))
      return dl__fail(R, err, DL_ERR_NOSPACE, "no space for the checkpoint %s: %s; nothing of it was written",
                      path, e.msg);
    return dl__fail(R, err, e.status, "writing checkpoint %s: %s", path, e.msg);
  }
  R->t_last_ckpt = dl__clock();
  R->last_ckpt_step = dl_sim_step(R->sim);
  if (!postmortem) snprintf(R->last_ckpt, sizeof R->last_ckpt, "%s", path);
  struct stat cst;
  if (stat(path, &cst) == 0) R->last_ckpt_bytes = (long long)cst.st_size;
  dl__say(R, DL_RUN_INFO, "%s checkpoint %s", kind, path);
  if (!postmortem && dl_checkpoint_prune(R->restart_dir, dl_sim_scene(R->sim)->checkpoint_keep, &e) != DL_OK)
    dl__say(R, DL_RUN_NOTE, "warning: pruning old checkpoints: %s", e.msg);
  /* the timed schedule counts from the end of the whole transaction (copy, write, prune) */
  R->t_last_ckpt = dl__clock();
  R->ckpt_cost = R->t_last_ckpt - t0;
  return DL_OK;
}

/* ---------------------------------------------------------------- the series ----- */

static enum dl_status dl__write_frame(struct dl_run *R, int with_cycle_stress, struct dl_error *err) {
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  struct dl_error e = {0};
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  dl_sim_get_positions(s, R->pos);
  if (sc->snapshot_velocities) dl_sim_get_velocities(s, R->vel);
  struct dl_series_obs obs = {.cycle = dl_sim_cycle(s), .phase = dl_sim_phase(s), .phi = st.phi,
                              .ke = st.ke, .coordination = st.coordination, .height = st.height};
  struct dl_sim_energy en;
  struct dl_series_energy sen;
  dl_sim_energy(s, &en);
  if (en.on) { /* the budget started with this series (dl__open_series) */
    sen = (struct dl_series_energy){.w_drive = en.w_drive, .d_damp = en.d_damp,
                                    .w_t_pairs = en.w_t_pairs, .w_t_walls = en.w_t_walls,
                                    .w_drag = en.w_drag, .u_g = en.u_g, .u_n = en.u_n,
                                    .u_t_pairs = en.u_t_pairs, .u_t_walls = en.u_t_walls,
                                    .has_drive_t = (sc->effects & DL_EFFECT_KT_REFF) != 0,
                                    .w_drive_t_pairs = en.w_drive_t_pairs,
                                    .w_drive_t_walls = en.w_drive_t_walls};
    obs.energy = &sen;
  }
  if (sc->stress_profile) {
    long ns = dl_sim_stress_nslices(s);
    if (with_cycle_stress)
      dl_sim_stress_take(s, R->sxx, R->syy, R->sxy);
    else
      dl_sim_stress_profile(s, sc->diameter, ns, R->sxx, R->syy, R->sxy);
    obs.sxx = R->sxx;
    obs.syy = R->syy;
    obs.sxy = R->sxy;
  }
  /* the contact network: as the series started (a new series: output.contacts) */
  const int wc = dl_series_writer_contacts(R->series);
  struct dl_series_contact *ct = NULL;
  if (wc == 1 || (wc < 0 && sc->contacts)) {
    enum dl_status cs = dl__sim_contacts(s, &ct, &obs.ncontacts, &e);
    if (cs != DL_OK) return dl__fail(R, err, cs, "%s", e.msg);
    obs.contacts = ct;
  }
  const enum dl_status as = dl_series_append(R->series, dl_sim_step(s), dl_sim_time(s), R->pos,
                                             sc->snapshot_velocities ? R->vel : NULL, &obs, &e);
  free(ct);
  if (as != DL_OK) return dl__fail(R, err, e.status, "%s", e.msg);
  return DL_OK;
}

/* Buffers of one frame: positions, velocities [n][2], stress profiles [nslices]. */
static enum dl_status dl__frame_buffers(struct dl_run *R, struct dl_error *err) {
  long n = dl_sim_ngrains(R->sim), ns = dl_sim_stress_nslices(R->sim);
  size_t nv = (size_t)(2 * n), nsz = (size_t)(ns > 0 ? ns : 1);
  free(R->frame);
  if (!(R->frame = calloc(2 * nv + 3 * nsz, sizeof(double)))) return dl__fail(R, err, DL_ERR_NOMEM, "out of memory");
  R->pos = R->frame;
  R->vel = R->pos + nv;
  R->sxx = R->vel + nv;
  R->syy = R->sxx + nsz;
  R->sxy = R->syy + nsz;
  return DL_OK;
}

/* Start the series when cycling begins (its first frame = the settled packing, or the
 * source's state for a branch). */
static enum dl_status dl__open_series(struct dl_run *R, struct dl_error *err) {
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  struct dl_error e = {0};
  long n = dl_sim_ngrains(s);
  if (dl_sim_stress_nslices(s) == 0) {
    struct dl_sim_stats st;
    dl_sim_stats(s, &st);
    long nsl = (long)(st.ymax / sc->diameter) + 3;
    if (dl_sim_stress_set_slices(s, nsl) != DL_OK) return dl__fail(R, err, DL_ERR_NOMEM, "out of memory");
  }
  long ns = dl_sim_stress_nslices(s);
  enum dl_status st;
  if ((st = dl__frame_buffers(R, err))) return st;
  double *r0 = malloc((size_t)n * sizeof(double));
  if (!r0) return dl__fail(R, err, DL_ERR_NOMEM, "out of memory");
  dl_sim_get_rest_radii(s, r0);
  struct dl_series_params p = {.n = n, .width = sc->width, .dt = sc->dt,
                               .steps_per_cycle = sc->steps_per_cycle, .amplitude = sc->amplitude,
                               .kn = sc->kn, .kt = sc->kt, .mu = sc->mu, .eta = sc->eta,
                               .gravity = sc->gravity, .density = sc->density,
                               .diameter = sc->diameter, .wall_friction = sc->wall_friction,
                               .slice_height = sc->diameter, .nslices = ns,
                               .scene_text = sc->text};
  if (dl__path_exists(R->series_path)) {
    /* a series without a checkpoint that covers it: keep it aside, never delete it */
    char bak[PATH_MAX + 32];
    snprintf(bak, sizeof bak, "%s.old-%ld", R->series_path, (long)time(NULL));
    if (rename(R->series_path, bak)) {
      free(r0);
      return dl__fail(R, err, DL_ERR_IO, "cannot move old series %s aside: %s", R->series_path, strerror(errno));
    }
    dl__say(R, DL_RUN_NOTE, "no checkpoint covers the existing %s: moved it to %s", R->series_path, bak);
  }
  st = dl_series_create(R->series_path, &p, r0, sc->snapshot_velocities, &R->series, &e);
  free(r0);
  if (st != DL_OK) return dl__fail(R, err, st, "%s", e.msg);
  /* the energy budget starts with the series (a branch's too, whatever its source's) */
  dl_sim_energy_start(s, sc->energy_budget);
  return DL_OK;
}

/* ---------------------------------------------------------------- progress ------- */

/* DIR/status.txt, rewritten (tmp + rename, so a reader never sees half a file) with each
 * progress report: what `dilato status DIR` shows while the run goes on. key = value
 * lines; docs/series.md ("Watching a running run"). Best effort: a failure is ignored. */
static void dl__status_file(const struct dl_run *R, const struct dl_run_progress *P, double t) {
  if (R->mem) return;
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  char path[PATH_MAX + 32], tmp[PATH_MAX + 48], host[256] = "", ck[PATH_MAX + 64] = "";
  snprintf(path, sizeof path, "%s/status.txt", R->out);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  gethostname(host, sizeof host - 1);
  if (R->last_ckpt_step >= 0 && R->t_last_ckpt > 0)
    dl_checkpoint_name(R->restart_dir, R->last_ckpt_step, ck, sizeof ck);
  FILE *f = fopen(tmp, "w");
  if (!f) return;
  fprintf(f, "# dilato run status, rewritten with every progress report (dilato status DIR)\n");
  struct timespec wall; /* the times in the file are Unix times (t is monotonic) */
  clock_gettime(CLOCK_REALTIME, &wall);
  const double unix_now = (double)wall.tv_sec + 1e-9 * (double)wall.tv_nsec;
  fprintf(f, "pid = %ld\nhost = %s\nupdated = %.3f\nstarted = %.3f\n", (long)getpid(), host,
          unix_now, unix_now - (t - R->t_start));
  fprintf(f, "report_seconds = %g\n", sc->report_seconds);
  fprintf(f, "stage = %s\nstep = %lld\ncycle = %ld\ncycles = %ld\nphase = %.6f\n",
          dl_sim_stage_name(P->stage), (long long)P->step, P->cycle, P->cycles, P->phase);
  fprintf(f, "grains = %ld\ngrains_total = %ld\nphi = %.6f\nke = %.6e\n", P->grains, P->grains_total,
          P->stats.phi, P->stats.ke);
  fprintf(f, "rate = %.6g\neta_seconds = %.1f\neta_of = %s\n", P->rate, P->eta_seconds, P->eta_of);
  fprintf(f, "last_checkpoint = %s\n", ck);
  int bad = ferror(f);
  if (fclose(f) != 0 || bad || rename(tmp, path) != 0) remove(tmp);
}

/* Every output.report_seconds (force: now): status.txt and the progress callback. */
static void dl__report(struct dl_run *R, int force) {
  double t = dl__clock();
  const struct dl_scene *sc = dl_sim_scene(R->sim);
  if (!force && t - R->t_last_report < sc->report_seconds) return;
  struct dl_sim *s = R->sim;
  struct dl_run_progress P = {.stage = dl_sim_stage(s), .step = dl_sim_step(s), .cycle = dl_sim_cycle(s),
                              .cycles = sc->cycles, .phase = dl_sim_phase(s), .grains = dl_sim_ngrains(s),
                              .grains_total = sc->grains_file ? sc->init.n : sc->n_grains,
                              .eta_seconds = -1.0, .eta_of = ""};
  dl_sim_stats(s, &P.stats);
  dl_sim_team_get(s, &P.team);
  /* over the interval since the last report, or the last rate measured over at least a
   * second when the interval is shorter (run_rate.h) */
  P.rate = dl__run_rate(P.step - R->step_last_report, P.grains, t - R->t_last_report, &R->rate_last);
  if (P.stage == 2 && P.rate > 0) {
    P.eta_seconds = ((double)P.cycles - P.cycle - P.phase) * (double)sc->steps_per_cycle * (double)P.grains / P.rate;
    P.eta_of = "cycles";
  } else if (P.stage == 0) {
    /* the rain-in: grains arrive in batches at a rate measured since the first report
     * of this run; the settling after the last batch has no estimate */
    if (R->t_rain0 <= 0) {
      R->t_rain0 = t;
      R->n_rain0 = P.grains;
    } else if (P.grains < P.grains_total && P.grains > R->n_rain0 && t > R->t_rain0) {
      P.eta_seconds = (double)(P.grains_total - P.grains) * (t - R->t_rain0) / (double)(P.grains - R->n_rain0);
      P.eta_of = "rain-in";
    } else if (P.grains >= P.grains_total) {
      P.settling = 1;
    }
  }
  dl__status_file(R, &P, t);
  R->t_last_report = t;
  R->step_last_report = P.step;
  if (R->opt.progress) R->opt.progress(R->opt.user, &P);
}

/* ---------------------------------------------------------------- open ----------- */

/* `resume CKPT --out NEWDIR`: the resumed run appends to NEWDIR/series.h5, so when
 * NEWDIR has no series yet, the frames the checkpoint covers are carried over from the
 * run folder the checkpoint belongs to (its copy taken at the checkpoint, else its
 * series.h5, whichever passes dl_checkpoint_series_check). When neither does, nothing is
 * created and the message says what to copy. */
static enum dl_status dl__carry_series(const struct dl_run *R, const char *ckpt, struct dl_error *err) {
  char srcdir[PATH_MAX];
  dl_run_checkpoint_folder(ckpt, srcdir, sizeof srcdir);
  const char *out = R->out;
  char dst[PATH_MAX + 16], dstb[PATH_MAX + 40];
  snprintf(dst, sizeof dst, "%s/series.h5", out);
  snprintf(dstb, sizeof dstb, "%s/restart/series-backup.h5", out);
  if (dl__path_exists(dst) || dl__path_exists(dstb)) return DL_OK; /* NEWDIR has its own series */
  struct dl_ckpt_info info;
  struct dl_error e = {0};
  if (dl_checkpoint_inspect(ckpt, &info, &e) != DL_OK) {
    dl_ckpt_info_free(&info);
    return dl__fail(R, err, e.status, "%s", e.msg);
  }
  long frames = info.series_frames;
  int64_t step = info.step;
  dl_ckpt_info_free(&info);
  if (frames <= 0) return DL_OK; /* no series yet: the run starts one when cycling begins */
  char cand[2][PATH_MAX + 40];
  snprintf(cand[0], sizeof cand[0], "%s/restart/series-backup.h5", srcdir);
  snprintf(cand[1], sizeof cand[1], "%s/series.h5", srcdir);
  char why[2][DL_ERROR_MSG_MAX];
  for (int k = 0; k < 2; k++) {
    struct dl_error e2 = {0};
    snprintf(why[k], sizeof why[k], "%.2000s: missing", cand[k]);
    if (!dl__path_exists(cand[k])) continue;
    if (dl_checkpoint_series_check(cand[k], frames, step, NULL, &e2) != DL_OK) {
      snprintf(why[k], sizeof why[k], "%s", e2.msg);
      continue;
    }
    if (dl__mkdir_p(out, NULL) || dl__copy_atomic(cand[k], dst))
      return dl__fail(R, err, DL_ERR_IO, "cannot copy the series %s to %s: %s", cand[k], dst, strerror(errno));
    dl__say(R, DL_RUN_NOTE, "series carried over: %s copied to %s (the checkpoint covers %ld frames)",
            cand[k], dst, frames);
    return DL_OK;
  }
  return dl__fail(R, err, DL_ERR_SERIES,
                  "%s covers %ld frames of a snapshot series, and neither %s nor %s holds them (%s; %s); "
                  "copy the run's series.h5 to %s, or resume without --out",
                  ckpt, frames, cand[0], cand[1], why[0], why[1], dst);
}

/* A resume that counts `frames` frames: continue the series from the copy taken at the
 * checkpoint when it is sound, else from series.h5 (the recovery of the header comment). */
static enum dl_status dl__resume_series(struct dl_run *R, const char *ckpt, long frames, struct dl_error *err) {
  /* A series that was open for writing when the process died can be damaged in ways
   * a reopen does not see (seen: the reopen passed, a later append failed). So when
   * the copy taken at the checkpoints holds the frames this resume keeps, continue
   * from it; the series as it was is kept as series.h5.before-resume (one file,
   * replaced at each resume; what it holds beyond the checkpoint is written again). */
  char bpath[PATH_MAX + 32], prev[PATH_MAX + 32];
  dl__series_backup_path(R, bpath, sizeof bpath);
  snprintf(prev, sizeof prev, "%s.before-resume", R->series_path);
  /* both candidates are checked in a forked child: a damaged series is a refusal
   * with a message, never a crash of this process */
  int use_copy = 0;
  const int64_t ck_step = dl_sim_step(R->sim);
  struct dl_error e2 = {0};
  if (dl__path_exists(bpath)) {
    use_copy = dl_checkpoint_series_check(bpath, frames, ck_step, NULL, &e2) == DL_OK;
    if (!use_copy) dl__say(R, DL_RUN_NOTE, "warning: the series copy cannot be used: %s", e2.msg);
  }
  const int present = dl__path_exists(R->series_path);
  if (!use_copy) {
    if (!present)
      return dl__fail(R, err, DL_ERR_SERIES, "%s is missing and no copy taken at a checkpoint holds the %ld "
                      "frames %s covers; put the run's series back at %s and rerun", R->series_path, frames,
                      ckpt, R->series_path);
    if (dl_checkpoint_series_check(R->series_path, frames, ck_step, NULL, &e2) != DL_OK)
      return dl__fail(R, err, e2.status, "cannot continue the series: %s (no copy taken at a checkpoint "
                      "holds its %ld frames; the checkpoint %s itself is valid)", e2.msg, frames, ckpt);
  }
  if (use_copy) {
    if (present && rename(R->series_path, prev))
      return dl__fail(R, err, DL_ERR_IO, "cannot keep %s as %s: %s", R->series_path, prev, strerror(errno));
    if (dl__copy_atomic(bpath, R->series_path)) {
      enum dl_status st = dl__fail(R, err, DL_ERR_IO, "cannot copy %s to %s: %s", bpath, R->series_path,
                                   strerror(errno));
      if (present) rename(prev, R->series_path);
      return st;
    }
    if (!present)
      dl__say(R, DL_RUN_NOTE, "warning: %s was missing: series continued from %s, the copy "
              "taken at the checkpoint", R->series_path, bpath);
    else
      dl__say(R, DL_RUN_INFO, "series continued from %s, the copy taken at the checkpoint "
              "(the previous file is kept as %s)", bpath, prev);
  }
  struct dl_error e = {0};
  if (dl_series_reopen(R->series_path, frames, &R->series, &e) != DL_OK) {
    enum dl_status st = dl__fail(R, err, e.status, "%s", e.msg);
    if (use_copy && present) rename(prev, R->series_path); /* leave the folder as it was */
    return st;
  }
  return dl__frame_buffers(R, err);
}

/* Does the run's series.h5 (and its XDMF sidecar) hold exactly what a finished run wrote:
 * the `frames` frames the checkpoint counts, up to its step? */
static int dl__series_complete(const struct dl_run *R, long frames) {
  char x[PATH_MAX + 32];
  snprintf(x, sizeof x, "%.*s.xdmf", (int)(strlen(R->series_path) - 3), R->series_path);
  struct dl_error e = {0};
  long n = 0;
  return dl__path_exists(x) && dl__path_exists(R->series_path) &&
         dl_checkpoint_series_check(R->series_path, frames, dl_sim_step(R->sim), &n, &e) == DL_OK && n == frames;
}

/* The address space a run needs, measured with Debian's HDF5 1.10 and glibc (VmPeak of
 * runs of 7500 and 200000 grains at 1 and 2 threads, series and checkpoints on): about
 * 52 MiB of libraries and buffers, the 8 MiB stack of each thread, 590 bytes per grain;
 * and the room the forked checks of checkpoints and series are given (restart/isolate.c:
 * 32 MiB and more), so 80 MiB before threads and grains. */
static unsigned long long dl__memory_need(long grains, int threads) {
  if (threads < 1) threads = 1;
  return (80ULL << 20) + (8ULL << 20) * (unsigned long long)threads + 640ULL * (unsigned long long)(grains > 0 ? grains : 0);
}

/* Refuse, before anything is read or written, a run the address-space limit (ulimit -v)
 * cannot hold: it would fail part way (an HDF5 call, a thread start), or worse, crash.
 * DILATO_MEMORY_CHECK=0 skips the check. */
static enum dl_status dl__memory_check(const struct dl_run *R, int threads, struct dl_error *err) {
  const char *env = getenv("DILATO_MEMORY_CHECK");
  if (env && !strcmp(env, "0")) return DL_OK;
  struct rlimit rl;
  if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return DL_OK;
  const long n = R->scene.n_grains > 0 ? R->scene.n_grains : R->scene.init.n;
  const unsigned long long need = dl__memory_need(n, threads);
  if ((unsigned long long)rl.rlim_cur >= need) return DL_OK;
  return dl_error_set(err, DL_ERR_NOMEM,
                      "the run needs about %.0f MiB of address space (%ld grains, %d thread%s: 80 MiB of "
                      "libraries, buffers and room for the checks of its files, 8 MiB a thread, 640 bytes "
                      "a grain), but the limit is %.0f MiB "
                      "(ulimit -v %llu): raise it, or run with fewer threads; nothing was read or written",
                      (double)need / 1048576.0, n, threads, threads == 1 ? "" : "s",
                      (double)rl.rlim_cur / 1048576.0,
                      (unsigned long long)rl.rlim_cur / 1024ULL);
}

/* The run folder: its lock, its restart/ folder, and the decision to resume from its
 * newest valid checkpoint (or `ckpt`) or to start afresh. A folder whose checkpoint is at
 * the run's end is left as it is (R->done). */
static enum dl_status dl__open_folder(struct dl_run *R, const char *out_dir, const char *ckpt,
                                      struct dl_error *err) {
  struct dl_error e = {0};
  enum dl_status st;
  if (strlen(out_dir) > PATH_MAX - 64)
    return dl__fail(R, err, DL_ERR_ARG, "output folder path too long: %s", out_dir);
  snprintf(R->out, sizeof R->out, "%s", out_dir);
  snprintf(R->restart_dir, sizeof R->restart_dir, "%.*s/restart", PATH_MAX - 64, out_dir);
  snprintf(R->series_path, sizeof R->series_path, "%.*s/series.h5", PATH_MAX - 64, out_dir);
  char note[DL_ERROR_MSG_MAX]; /* the folder's lock before anything in it is touched */
  if ((st = dl__lock_take(out_dir, &R->lock, note, sizeof note, &e))) return dl__fail(R, err, st, "%s", e.msg);
  if (note[0]) dl__say(R, DL_RUN_NOTE, "%s", note);
  if (ckpt && R->opt.carry_series && (st = dl__carry_series(R, ckpt, err))) return st;
  if (dl__mkdir_p(R->restart_dir, NULL))
    return dl__fail(R, err, DL_ERR_IO, "cannot create output folder %s: %s", R->restart_dir, strerror(errno));
  if (access(R->out, W_OK) || access(R->restart_dir, W_OK))
    return dl__fail(R, err, DL_ERR_IO, "output folder %s is not writable", R->out);
  char latest[PATH_MAX];
  long frames = 0;
  if (!ckpt) {
    char skipped[4096] = "";
    st = dl_checkpoint_latest_for(R->restart_dir, &R->scene, latest, sizeof latest, skipped, sizeof skipped, &e);
    if (skipped[0]) dl__say(R, DL_RUN_NOTE, "skipped bad checkpoint(s): %s", skipped);
    if (st == DL_OK)
      ckpt = latest;
    else if (st != DL_ERR_NOTFOUND)
      return dl__fail(R, err, st, "%s", e.msg);
  }
  if (!ckpt) {
    if ((st = dl_sim_create(&R->scene, &R->sim, &e)) != DL_OK) return dl__fail(R, err, st, "%s", e.msg);
    return DL_OK;
  }
  if ((st = dl_checkpoint_load(ckpt, &R->scene, &R->sim, &frames, &e)) != DL_OK)
    return dl__fail(R, err, st, "%s", e.msg);
  R->last_ckpt_step = dl_sim_step(R->sim);
  snprintf(R->last_ckpt, sizeof R->last_ckpt, "%s", ckpt);
  /* A checkpoint at the end of the run (a second runner that came after the first one
   * finished, a requeue of a finished job): nothing to do, and nothing is touched as
   * long as the series holds the frames the checkpoint counts; a missing or damaged
   * series goes the recovery way below. */
  if (dl_sim_stage(R->sim) == 3 && (frames == 0 || dl__series_complete(R, frames))) {
    R->done = 1;
    dl__say(R, DL_RUN_INFO, "%s is complete: %s is at its end (step %lld, cycle %ld, %ld frames); nothing to do",
            R->out, ckpt, (long long)dl_sim_step(R->sim), dl_sim_cycle(R->sim), frames);
    return DL_OK;
  }
  dl__say(R, DL_RUN_INFO, "resuming from %s (step %lld, cycle %ld, %ld frames)", ckpt,
          (long long)dl_sim_step(R->sim), dl_sim_cycle(R->sim), frames);
  if (frames > 0 && (st = dl__resume_series(R, ckpt, frames, err))) return st;
  struct dl_sim_energy en;
  dl_sim_energy(R->sim, &en);
  if (frames > 0 && !en.on != !dl_sim_scene(R->sim)->energy_budget)
    dl__say(R, DL_RUN_NOTE, "output.energy_budget = %s, but the series was started %s it: the "
            "series goes on %s (a new series, or a branch, starts the budget as asked)",
            dl_sim_scene(R->sim)->energy_budget ? "true" : "false", en.on ? "with" : "without",
            en.on ? "with it" : "without");
  const int wc = R->series ? dl_series_writer_contacts(R->series) : -1;
  if (frames > 0 && wc >= 0 && wc != (dl_sim_scene(R->sim)->contacts != 0))
    dl__say(R, DL_RUN_NOTE, "output.contacts = %s, but the series was started %s the contact network: "
            "the series goes on %s (a new series, or a branch, stores it as asked)",
            dl_sim_scene(R->sim)->contacts ? "true" : "false", wc ? "with" : "without",
            wc ? "with it" : "without");
  return DL_OK;
}

static enum dl_status dl__open(struct dl_run *R, const char *out_dir, struct dl_error *err) {
  struct dl_error e = {0};
  enum dl_status st;
  const char *ckpt = R->opt.checkpoint;
  R->obs_step = -1;
  R->last_ckpt_step = -1;
  char why[2 * PATH_MAX + 96]; /* the default team: the CPUs this process may use (team.c) */
  const int cpus = dl__cpus_usable(why, sizeof why);
  const int threads = R->opt.threads > 0 ? R->opt.threads : cpus;
  if ((st = dl__memory_check(R, threads, &e))) return dl__fail(R, err, st, "%s", e.msg);
  if (out_dir) {
    if ((st = dl__open_folder(R, out_dir, ckpt, err))) return st;
    if (R->done) return DL_OK; /* complete: nothing to run */
  } else { /* in memory: the simulation only, fresh or from opt.checkpoint (read only) */
    R->mem = 1;
    if (ckpt) {
      if ((st = dl_checkpoint_load(ckpt, &R->scene, &R->sim, NULL, &e)) != DL_OK)
        return dl__fail(R, err, st, "%s", e.msg);
      dl__say(R, DL_RUN_INFO, "in memory, from %s (step %lld, cycle %ld)", ckpt, (long long)dl_sim_step(R->sim),
              dl_sim_cycle(R->sim));
    } else if ((st = dl_sim_create(&R->scene, &R->sim, &e)) != DL_OK) {
      return dl__fail(R, err, st, "%s", e.msg);
    }
    if (dl_sim_stage(R->sim) == 3) R->done = 1;
  }
  dl_sim_set_threads(R->sim, threads);
  if (R->opt.threads > cpus) /* said once, when the run opens */
    dl__say(R, DL_RUN_NOTE,
            "%d threads, but this process may use %d CPU%s (%s): the team waits for its "
            "descheduled threads; --threads %d is faster, with the same results",
            R->opt.threads, cpus, cpus == 1 ? "" : "s", why, cpus);
  /* at most one thread per 2000 grains present (a rain-in starts with few grains) */
  dl_sim_set_min_grains_per_thread(R->sim, DL__RUN_GRAINS_PER_THREAD);
  R->t_start = R->t_last_report = R->t_last_ckpt = dl__clock();
  R->step_last_report = dl_sim_step(R->sim);
  return DL_OK;
}

enum dl_status dl_run_open(const struct dl_scene *sc, const char *out_dir, const struct dl_run_options *opt,
                           struct dl_run **out, struct dl_error *err) {
  *out = NULL;
  if (!sc) return dl_error_set(err, DL_ERR_ARG, "dl_run_open: a scene is required");
  struct dl_run *R = calloc(1, sizeof *R);
  if (!R) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  if (opt)
    R->opt = *opt;
  else
    dl_run_options_init(&R->opt);
  /* the run length is the run's, not the scene's: a copy with it (the simulation makes
   * its own deep copy of whatever it is given) */
  R->scene = *sc;
  if (R->opt.until_cycle >= 0) R->scene.cycles = R->opt.until_cycle;
  enum dl_status st = dl__open(R, out_dir, err);
  if (st != DL_OK) {
    dl_run_close(R, NULL);
    return st;
  }
  *out = R;
  return DL_OK;
}

/* ---------------------------------------------------------------- the loop ------- */

/* The end of the run: a last report, the final checkpoint, the series closed. */
static enum dl_status dl__finish(struct dl_run *R, struct dl_error *err) {
  struct dl_sim *s = R->sim;
  struct dl_error e = {0};
  enum dl_status st;
  dl__report(R, 1);
  if (R->last_ckpt_step != dl_sim_step(s) || !dl__path_exists(R->restart_dir))
    if ((st = dl__checkpoint(R, "final", err))) return st;
  if (R->series) {
    st = dl_series_close(R->series, &e);
    R->series = NULL;
    if (st != DL_OK) return dl__fail(R, err, st, "%s", e.msg);
  }
  R->done = 1;
  if (R->mem) return DL_OK;
  dl__say(R, DL_RUN_INFO, "done: %ld cycles, step %lld, %.1f s wall", dl_sim_cycle(s), (long long)dl_sim_step(s),
          dl__clock() - R->t_start);
  return DL_OK;
}

/* The observer's sample phases: step floor(S q / K) into a cycle of S steps, q = 1 … K−1.
 * Returns the steps from `into` to the next one (0: none left in this cycle) and its q. */
static int64_t dl__to_sample(int64_t S, long K, int64_t into, long *q_out) {
  if (K < 2) return 0;
  long q = (long)((into * (int64_t)K) / S);
  for (; q < K; q++) {
    const int64_t at = (S * (int64_t)q) / (int64_t)K;
    if (q >= 1 && at > into) {
      if (q_out) *q_out = q;
      return at - into;
    }
  }
  return 0;
}

/* Tell the observer what the step just reached is; once per step. A nonzero return is a
 * stop request. */
static void dl__observe(struct dl_run *R) {
  if (!R->opt.observe) return;
  struct dl_sim *s = R->sim;
  const int64_t step = dl_sim_step(s);
  if (step == R->obs_step) return;
  R->obs_step = step;
  struct dl_run_event ev = {DL_RUN_EVENT_STEPS, dl_sim_stage(s), step, dl_sim_cycle(s), 0, dl_sim_phase(s), s};
  if (ev.stage == 2 || ev.stage == 3) {
    const int64_t S = dl_sim_scene(s)->steps_per_cycle;
    const int64_t into = ev.stage == 3 ? 0 : S - dl_sim_steps_to_cycle_end(s);
    long q = 0;
    if (into == 0) {
      ev.kind = DL_RUN_EVENT_CYCLE;
    } else if (R->opt.observe_samples > 1 && dl__to_sample(S, R->opt.observe_samples, into - 1, &q) == 1) {
      ev.kind = DL_RUN_EVENT_SAMPLE;
      ev.sample = q;
    }
  }
  if (ev.stage == 3 && ev.kind != DL_RUN_EVENT_CYCLE) return;
  if (R->opt.observe(R->opt.user, &ev) && !R->stop) R->stop = -1;
}

enum dl_status dl_run_advance(struct dl_run *R, int64_t max_steps, struct dl_error *err) {
  if (!R) return dl_error_set(err, DL_ERR_ARG, "dl_run_advance: no run");
  if (R->done) return DL_OK;
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  const int64_t S = sc->steps_per_cycle;
  const int64_t samp = S / DL__RUN_STRESS_SAMPLES > 0 ? S / DL__RUN_STRESS_SAMPLES : 1;
  const int64_t sub = sc->snapshot_subframes > 0 ? S / (sc->snapshot_subframes + 1) : 0;
  const int64_t step0 = dl_sim_step(s);
  struct dl_error e = {0};
  enum dl_status st;
  for (;;) {
    int stage = dl_sim_stage(s);
    /* the series starts at the first cycle boundary of the run: cycle 0, or the cycle a
     * branch (grains.from) starts at */
    if (stage == 2 && !R->series && !R->mem && dl_sim_steps_to_cycle_end(s) == S) {
      if ((st = dl__open_series(R, err)) || (st = dl__write_frame(R, 0, err))) return st;
    }
    if (stage >= 2) dl__observe(R); /* the first cycle boundary the run starts at or reaches */
    if (stage == 3) break;
    if (R->stop) {
      const int sig = R->stop;
      R->stop = 0;
      if (R->mem)
        return dl_error_set(err, DL_INTERRUPTED, "stopped at step %lld (a run in memory: nothing written)",
                            (long long)dl_sim_step(s));
      if (sig > 0)
        dl__say(R, DL_RUN_NOTE, "caught signal %d at step %lld: writing a checkpoint", sig, (long long)dl_sim_step(s));
      else
        dl__say(R, DL_RUN_NOTE, "stop requested at step %lld: writing a checkpoint", (long long)dl_sim_step(s));
      if ((st = dl__checkpoint(R, "signal", err))) return st;
      return dl_error_set(err, DL_INTERRUPTED, "stopped at step %lld after a checkpoint", (long long)dl_sim_step(s));
    }
    const int64_t done = dl_sim_step(s) - step0;
    if (max_steps > 0 && done >= max_steps) return DL_OK;
    int64_t chunk = DL__RUN_CHUNK;
    if (max_steps > 0 && max_steps - done < chunk) chunk = max_steps - done;
    int64_t to_end = dl_sim_steps_to_cycle_end(s);
    if (to_end > 0 && to_end < chunk) chunk = to_end;
    if (stage == 2) {
      int64_t ph = S - to_end; /* steps into the cycle */
      int64_t to_samp = samp - ph % samp;
      if (sc->stress_profile && to_samp < chunk) chunk = to_samp;
      if (sub > 0) {
        int64_t to_sub = sub - ph % sub;
        if (to_sub < chunk) chunk = to_sub;
      }
      const int64_t to_obs = R->opt.observe ? dl__to_sample(S, R->opt.observe_samples, ph, NULL) : 0;
      if (to_obs > 0 && to_obs < chunk) chunk = to_obs;
    }
    /* with the energy budget on, one step per dl_sim_advance while cycling (the same
     * bits); otherwise dl_sim_advance itself */
    st = dl_sim_energy_advance(s, chunk, &e);
    if (st == DL_ERR_UNSTABLE) {
      struct dl_error e2 = {0};
      dl__say(R, DL_RUN_NOTE, "run stopped: %s", e.msg);
      if (R->series) dl_series_flush(R->series, &e2);
      dl__checkpoint(R, "postmortem", &e2);
      return dl_error_set(err, st, "run stopped: %s", e.msg);
    }
    if (st != DL_OK) return dl__fail(R, err, st, "%s", e.msg);
    if (dl_sim_stage(s) >= 2 && R->series) {
      /* events of the step just reached */
      int64_t into = S - dl_sim_steps_to_cycle_end(s); /* 0 at a cycle boundary */
      if (sc->stress_profile && into % samp == 0) dl_sim_stress_accumulate(s);
      if (into == 0) {
        long c = dl_sim_cycle(s);
        if (sc->snapshot_every > 0 && c % sc->snapshot_every == 0) {
          if ((st = dl__write_frame(R, 1, err))) return st;
        } else if (sc->stress_profile) {
          dl_sim_stress_take(s, R->sxx, R->syy, R->sxy); /* the average belongs to one cycle */
        }
        if (sc->checkpoint_every > 0 && c % sc->checkpoint_every == 0 && dl_sim_stage(s) != 3)
          if ((st = dl__checkpoint(R, "periodic", err))) return st;
      } else if (sub > 0 && into % sub == 0 && into / sub <= sc->snapshot_subframes) {
        if ((st = dl__write_frame(R, 0, err))) return st;
      }
    }
    /* timed checkpoints: every checkpoint_minutes, but never closer than 4 times what the
     * last one cost, so that a slow disk (or a sanitizer build) with a short interval still
     * spends most of its time stepping instead of checkpointing after every event */
    if (sc->checkpoint_minutes > 0 &&
        dl__clock() - R->t_last_ckpt > fmax(60.0 * sc->checkpoint_minutes, 4.0 * R->ckpt_cost))
      if ((st = dl__checkpoint(R, "timed", err))) return st;
    /* after the frame and checkpoint of the step (the run's end: at the loop's top) */
    if (dl_sim_stage(s) < 3) dl__observe(R);
    dl__report(R, 0);
  }
  return dl__finish(R, err);
}

enum dl_status dl_run_close(struct dl_run *R, struct dl_error *err) {
  if (!R) return DL_OK;
  enum dl_status st = DL_OK;
  if (R->series) st = dl_series_close(R->series, err);
  dl_sim_free(R->sim);
  dl__lock_release(R->lock);
  free(R->frame);
  free(R);
  return st;
}
