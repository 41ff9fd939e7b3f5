/* run.c — `dilato run` and `dilato resume`: the long-run driver.
 *
 * Owns everything around the step loop: resuming from the newest valid checkpoint,
 * the snapshot series (a frame at phase 0 of every n-th cycle, optional sub-cycle
 * frames, the cycle-averaged stress profile sampled at 50 fixed phases per cycle),
 * checkpoints every K cycles / M minutes / at the end / on SIGTERM, SIGINT or SIGUSR1,
 * a post-mortem checkpoint when the run becomes unstable, and the progress line.
 *
 * Every event happens at a step number fixed by the saved state (never by wall time,
 * except *when* a checkpoint is taken, which does not change the trajectory), so a run
 * resumed from any checkpoint writes exactly the frames and states of a run that never
 * stopped. Output folder layout: DIR/series.h5 (+ .xdmf), DIR/restart/ckpt-*.h5,
 * DIR/restart/postmortem-*.h5. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <omp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/series.h"
#include "dl_fs.h"

#define DL_STRESS_SAMPLES 50 /* stress samples per cycle (fixed phases) */

static volatile sig_atomic_t dl__stop_signal = 0;
static void dl__on_signal(int sig) { dl__stop_signal = sig; }

static double dl__now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

struct dl__run {
  const char *out;
  char restart_dir[PATH_MAX], series_path[PATH_MAX];
  int threads, quiet;
  long until_cycle;     /* -1: the scene's cycles */
  struct dl_sim *sim;
  struct dl_series_writer *series;
  double t_start, t_last_report, t_last_ckpt;
  int64_t step_last_report;
  double *pos, *vel, *sxx, *syy, *sxy;
  int64_t last_ckpt_step;
  long long last_ckpt_bytes; /* size of the last checkpoint written (0: none yet)   */
  double t_rain0;            /* progress report: first report of the rain-in …       */
  long n_rain0;              /* … and the grains present then (ETA of the rain-in)   */
};

static void dl__free_run(struct dl__run *R) {
  if (R->series) {
    struct dl_error e = {0};
    dl_series_close(R->series, &e);
  }
  dl_sim_free(R->sim);
  free(R->pos);
  free(R->vel);
  free(R->sxx);
  free(R->syy);
  free(R->sxy);
}

/* The copy of the series taken at each checkpoint (HDF5 files are not crash-safe: a
 * kill -9 in the middle of a frame write can leave the series unreadable). */
static void dl__series_backup_path(const struct dl__run *R, char *out, size_t len) {
  snprintf(out, len, "%s/series-backup.h5", R->restart_dir);
}

static int dl__checkpoint(struct dl__run *R, const char *kind) {
  struct dl_error err = {0};
  char path[PATH_MAX + 64];
  if (R->series && dl_series_flush(R->series, &err) != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    return -1;
  }
  long frames = R->series ? dl_series_writer_frames(R->series) : 0;
  if (!strcmp(kind, "postmortem")) {
    snprintf(path, sizeof path, "%s/postmortem-%012lld.h5", R->restart_dir,
             (long long)dl_sim_step(R->sim));
  } else {
    dl_checkpoint_name(R->restart_dir, dl_sim_step(R->sim), path, sizeof path);
  }
  /* A full disk (HDF5 1.10 does not survive ENOSPC): the checkpoint writer and the
   * series writer reserve their bytes before HDF5 writes any (dl_space.h), so a write
   * either completes or leaves its file as it was. Here, before the library's exact
   * check, a cheap refusal from the last checkpoint's size. */
  struct statvfs vfs;
  long long avail = -1;
  if (statvfs(R->restart_dir, &vfs) == 0) avail = (long long)vfs.f_bavail * (long long)vfs.f_frsize;
  const long long ck = R->last_ckpt_bytes;
  const long long need = ck > 0 ? ck + ck / 4 + 65536 : dl_checkpoint_size_bound(R->sim);
  if (ck > 0 && avail >= 0 && avail < need) {
    fprintf(stderr, "dilato: no space for a checkpoint in %s: %lld bytes free, about %lld needed "
            "(the last one took %lld); the last good checkpoint and the series are kept\n",
            R->restart_dir, avail, need, ck);
    return -1;
  }
  /* The flushed series is a complete HDF5 file: keep a copy of it before the checkpoint
   * that counts its frames, so a resume can return to a readable series even after a
   * kill -9 in the middle of a later frame. A checkpoint matters more than the copy:
   * without room for both, the copy is skipped (a resume then continues from series.h5
   * itself, which a failed append no longer damages; it is checked first). */
  if (R->series && strcmp(kind, "postmortem")) {
    char bpath[PATH_MAX + 32];
    dl__series_backup_path(R, bpath, sizeof bpath);
    struct stat sst;
    long long sb = stat(R->series_path, &sst) == 0 ? (long long)sst.st_size : 0;
    const char *kept = dl__path_exists(bpath) ? "the previous copy is kept; it serves only a resume from an "
                                           "older checkpoint" : "there is no copy yet";
    if (avail >= 0 && avail < sb + need + 65536)
      fprintf(stderr, "dilato: warning: no room for a copy of the series (%lld bytes) beside the "
              "checkpoint in %s; %s\n", sb, R->restart_dir, kept);
    else if (dl__copy_atomic(R->series_path, bpath))
      fprintf(stderr, "dilato: warning: cannot copy the series to %s: %s (%s)\n", bpath, strerror(errno), kept);
  }
  if (dl_checkpoint_write(R->sim, path, frames, &err) != DL_OK) {
    if (strstr(err.msg, "no space left"))
      fprintf(stderr, "dilato: no space for a checkpoint: %s; nothing was written: the last good checkpoint "
              "and the series are kept (rerun on a roomier disk to resume from them)\n", err.msg);
    else
      fprintf(stderr, "dilato: writing checkpoint %s: %s\n", path, err.msg);
    return -1;
  }
  R->t_last_ckpt = dl__now();
  R->last_ckpt_step = dl_sim_step(R->sim);
  struct stat cst;
  if (stat(path, &cst) == 0) R->last_ckpt_bytes = (long long)cst.st_size;
  if (!R->quiet) fprintf(stderr, "dilato: %s checkpoint %s\n", kind, path);
  if (strcmp(kind, "postmortem")) {
    if (dl_checkpoint_prune(R->restart_dir, dl_sim_scene(R->sim)->checkpoint_keep, &err) != DL_OK)
      fprintf(stderr, "dilato: warning: pruning old checkpoints: %s\n", err.msg);
  }
  return 0;
}

static int dl__write_frame(struct dl__run *R, int with_cycle_stress) {
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  struct dl_error err = {0};
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  dl_sim_get_positions(s, R->pos);
  if (sc->snapshot_velocities) dl_sim_get_velocities(s, R->vel);
  struct dl_series_obs obs = {.cycle = dl_sim_cycle(s), .phase = dl_sim_phase(s), .phi = st.phi,
                              .ke = st.ke, .coordination = st.coordination, .height = st.height};
  if (sc->stress_profile) {
    long ns = dl_sim_stress_nslices(s);
    if (with_cycle_stress) {
      dl_sim_stress_take(s, R->sxx, R->syy, R->sxy);
    } else {
      dl_sim_stress_profile(s, sc->diameter, ns, R->sxx, R->syy, R->sxy);
    }
    obs.sxx = R->sxx;
    obs.syy = R->syy;
    obs.sxy = R->sxy;
  }
  if (dl_series_append(R->series, dl_sim_step(s), dl_sim_time(s), R->pos,
                       sc->snapshot_velocities ? R->vel : NULL, &obs, &err) != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    return -1;
  }
  return 0;
}

/* Buffers of one frame: positions, velocities [n][2], stress profiles [nslices]. */
static int dl__frame_buffers(struct dl__run *R) {
  long n = dl_sim_ngrains(R->sim), ns = dl_sim_stress_nslices(R->sim);
  size_t nsz = (size_t)(ns > 0 ? ns : 1);
  R->pos = malloc((size_t)(2 * n) * sizeof(double));
  R->vel = malloc((size_t)(2 * n) * sizeof(double));
  R->sxx = calloc(nsz, sizeof(double));
  R->syy = calloc(nsz, sizeof(double));
  R->sxy = calloc(nsz, sizeof(double));
  return R->pos && R->vel && R->sxx && R->syy && R->sxy ? 0 : -1;
}

/* Start the series when cycling begins (its first frame = the settled packing, or the
 * source's state for a branch). */
static int dl__open_series(struct dl__run *R) {
  struct dl_sim *s = R->sim;
  const struct dl_scene *sc = dl_sim_scene(s);
  struct dl_error err = {0};
  long n = dl_sim_ngrains(s);
  if (dl_sim_stress_nslices(s) == 0) {
    struct dl_sim_stats st;
    dl_sim_stats(s, &st);
    long nsl = (long)(st.ymax / sc->diameter) + 3;
    if (dl_sim_stress_set_slices(s, nsl) != DL_OK) return -1;
  }
  long ns = dl_sim_stress_nslices(s);
  if (dl__frame_buffers(R)) return -1;
  double *r0 = malloc((size_t)n * sizeof(double));
  if (!r0) return -1;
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
      fprintf(stderr, "dilato: cannot move old series %s aside: %s\n", R->series_path, strerror(errno));
      free(r0);
      return -1;
    }
    fprintf(stderr, "dilato: no checkpoint covers the existing %s: moved it to %s\n", R->series_path, bak);
  }
  enum dl_status st = dl_series_create(R->series_path, &p, r0, sc->snapshot_velocities, &R->series, &err);
  free(r0);
  if (st != DL_OK) {
    fprintf(stderr, "dilato: %s\n", err.msg);
    return -1;
  }
  return 0;
}

/* "HH:MM:SS" of a duration in seconds. */
static void dl__hms(char *buf, size_t len, double sec) {
  if (sec < 0) sec = 0;
  snprintf(buf, len, "%02ld:%02d:%02d", (long)(sec / 3600), (int)(sec / 60) % 60, (int)sec % 60);
}

/* DIR/status.txt, rewritten (tmp + rename, so a reader never sees half a file) with each
 * progress report: what `dilato status DIR` shows while the run goes on. key = value
 * lines; docs/series.md ("Watching a running run"). Best effort: a failure is ignored. */
static void dl__status_file(const struct dl__run *R, const struct dl_sim_stats *st, double t,
                            double psps, double eta, const char *eta_of) {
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
  int stage = dl_sim_stage(s);
  fprintf(f, "# dilato run status, rewritten with every progress report (dilato status DIR)\n");
  struct timespec wall; /* the times in the file are Unix times (t is monotonic) */
  clock_gettime(CLOCK_REALTIME, &wall);
  const double unix_now = (double)wall.tv_sec + 1e-9 * (double)wall.tv_nsec;
  fprintf(f, "pid = %ld\nhost = %s\nupdated = %.3f\nstarted = %.3f\n", (long)getpid(), host,
          unix_now, unix_now - (t - R->t_start));
  fprintf(f, "report_seconds = %g\n", sc->report_seconds);
  fprintf(f, "stage = %s\nstep = %lld\ncycle = %ld\ncycles = %ld\nphase = %.6f\n",
          dl_sim_stage_name(stage), (long long)dl_sim_step(s), dl_sim_cycle(s),
          R->until_cycle >= 0 ? R->until_cycle : sc->cycles, dl_sim_phase(s));
  fprintf(f, "grains = %ld\ngrains_total = %ld\nphi = %.6f\nke = %.6e\n", dl_sim_ngrains(s),
          sc->grains_file ? sc->init.n : sc->n_grains, st->phi, st->ke);
  fprintf(f, "rate = %.6g\neta_seconds = %.1f\neta_of = %s\n", psps, eta, eta_of);
  fprintf(f, "last_checkpoint = %s\n", ck);
  int bad = ferror(f);
  if (fclose(f) != 0 || bad || rename(tmp, path) != 0) remove(tmp);
}

static void dl__report(struct dl__run *R, int force) {
  double t = dl__now();
  const struct dl_scene *sc = dl_sim_scene(R->sim);
  if (!force && t - R->t_last_report < sc->report_seconds) return;
  struct dl_sim *s = R->sim;
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  double psps = (double)(dl_sim_step(s) - R->step_last_report) * (double)dl_sim_ngrains(s) /
                (t - R->t_last_report > 0 ? t - R->t_last_report : 1e-9);
  int stage = dl_sim_stage(s);
  long cycles = R->until_cycle >= 0 ? R->until_cycle : sc->cycles;
  char eta[64] = "", hms[32];
  double left = -1.0;
  const char *eta_of = "";
  if (stage == 2 && psps > 0) {
    left = ((double)cycles - dl_sim_cycle(s) - dl_sim_phase(s)) * (double)sc->steps_per_cycle *
           (double)dl_sim_ngrains(s) / psps;
    dl__hms(hms, sizeof hms, left);
    snprintf(eta, sizeof eta, " ETA %s", hms);
    eta_of = "cycles";
  } else if (stage == 0) {
    /* the rain-in: grains arrive in batches at a rate measured since the first report
     * of this process; the settling after the last batch has no estimate */
    long n = dl_sim_ngrains(s), total = sc->grains_file ? sc->init.n : sc->n_grains;
    if (R->t_rain0 <= 0) {
      R->t_rain0 = t;
      R->n_rain0 = n;
    } else if (n < total && n > R->n_rain0 && t > R->t_rain0) {
      left = (double)(total - n) * (t - R->t_rain0) / (double)(n - R->n_rain0);
      dl__hms(hms, sizeof hms, left);
      snprintf(eta, sizeof eta, " ETA rain-in %s", hms);
      eta_of = "rain-in";
    } else if (n >= total) {
      snprintf(eta, sizeof eta, " settling");
    }
  }
  dl__status_file(R, &st, t, psps, left, eta_of);
  R->t_last_report = t;
  R->step_last_report = dl_sim_step(s);
  if (R->quiet) return;
  fprintf(stderr,
          "%-7s step %lld cycle %ld/%ld phase %.3f grains %ld phi %.4f KE %.3e overlap/d %.4f "
          "z %.2f %.3g p-steps/s%s\n",
          dl_sim_stage_name(stage), (long long)dl_sim_step(s), dl_sim_cycle(s), cycles,
          dl_sim_phase(s), dl_sim_ngrains(s), st.phi, st.ke, st.max_overlap, st.coordination,
          psps, eta);
}

/* The loop: advance to the next event, handle it, repeat. */
static int dl__loop(struct dl__run *R) {
  struct dl_sim *s = R->sim;
  struct dl_scene *sc = (struct dl_scene *)dl_sim_scene(s);
  if (R->until_cycle >= 0) sc->cycles = R->until_cycle;
  const int64_t S = sc->steps_per_cycle;
  const int64_t samp = S / DL_STRESS_SAMPLES > 0 ? S / DL_STRESS_SAMPLES : 1;
  const int64_t sub = sc->snapshot_subframes > 0 ? S / (sc->snapshot_subframes + 1) : 0;
  struct dl_error err = {0};
  for (;;) {
    int stage = dl_sim_stage(s);
    /* the series starts at the first cycle boundary of the run: cycle 0, or the cycle a
     * branch (grains.from) starts at */
    if (stage == 2 && !R->series && dl_sim_steps_to_cycle_end(s) == S) {
      if (dl__open_series(R) || dl__write_frame(R, 0)) return DL_EXIT_FAIL;
    }
    if (stage == 3) break;
    if (dl__stop_signal) {
      fprintf(stderr, "dilato: caught signal %d at step %lld: writing a checkpoint\n",
              (int)dl__stop_signal, (long long)dl_sim_step(s));
      if (dl__checkpoint(R, "signal")) return DL_EXIT_FAIL;
      return DL_EXIT_SIGNALLED;
    }
    int64_t chunk = 2000;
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
    }
    enum dl_status st = dl_sim_advance(s, chunk, &err);
    if (st == DL_ERR_UNSTABLE) {
      fprintf(stderr, "dilato: run stopped: %s\n", err.msg);
      if (R->series) {
        struct dl_error e2 = {0};
        dl_series_flush(R->series, &e2);
      }
      dl__checkpoint(R, "postmortem");
      return DL_EXIT_UNSTABLE;
    }
    if (st != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    if (dl_sim_stage(s) >= 2 && R->series) {
      /* events of the step just reached */
      int64_t into = S - dl_sim_steps_to_cycle_end(s); /* 0 at a cycle boundary */
      if (sc->stress_profile && into % samp == 0) dl_sim_stress_accumulate(s);
      if (into == 0) {
        long c = dl_sim_cycle(s);
        if (sc->snapshot_every > 0 && c % sc->snapshot_every == 0) {
          if (dl__write_frame(R, 1)) return DL_EXIT_FAIL;
        } else if (sc->stress_profile) {
          dl_sim_stress_take(s, R->sxx, R->syy, R->sxy); /* the average belongs to one cycle */
        }
        if (sc->checkpoint_every > 0 && c % sc->checkpoint_every == 0 && dl_sim_stage(s) != 3)
          if (dl__checkpoint(R, "periodic")) return DL_EXIT_FAIL;
      } else if (sub > 0 && into % sub == 0 && into / sub <= sc->snapshot_subframes) {
        if (dl__write_frame(R, 0)) return DL_EXIT_FAIL;
      }
    }
    if (sc->checkpoint_minutes > 0 && dl__now() - R->t_last_ckpt > 60.0 * sc->checkpoint_minutes)
      if (dl__checkpoint(R, "timed")) return DL_EXIT_FAIL;
    dl__report(R, 0);
  }
  dl__report(R, 1);
  if (R->last_ckpt_step != dl_sim_step(s) || !dl__path_exists(R->restart_dir))
    if (dl__checkpoint(R, "final")) return DL_EXIT_FAIL;
  if (R->series) {
    if (dl_series_close(R->series, &err) != DL_OK) {
      R->series = NULL;
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    R->series = NULL;
  }
  if (!R->quiet)
    fprintf(stderr, "dilato: done: %ld cycles, step %lld, %.1f s wall\n", dl_sim_cycle(s),
            (long long)dl_sim_step(s), dl__now() - R->t_start);
  return DL_EXIT_OK;
}

static int dl__setup_and_loop(struct dl__run *R, const struct dl_scene *sc, const char *ckpt) {
  struct dl_error err = {0};
  if (strlen(R->out) > PATH_MAX - 64) {
    fprintf(stderr, "dilato: output folder path too long: %s\n", R->out);
    return DL_EXIT_FAIL;
  }
  snprintf(R->restart_dir, sizeof R->restart_dir, "%.*s/restart", PATH_MAX - 64, R->out);
  snprintf(R->series_path, sizeof R->series_path, "%.*s/series.h5", PATH_MAX - 64, R->out);
  if (dl__mkdir_p(R->restart_dir, NULL)) {
    fprintf(stderr, "dilato: cannot create output folder %s: %s\n", R->restart_dir, strerror(errno));
    return DL_EXIT_FAIL;
  }
  if (access(R->out, W_OK) || access(R->restart_dir, W_OK)) {
    fprintf(stderr, "dilato: output folder %s is not writable\n", R->out);
    return DL_EXIT_FAIL;
  }
  char latest[PATH_MAX];
  long frames = 0;
  if (!ckpt) {
    char skipped[4096] = "";
    enum dl_status st =
        dl_checkpoint_latest_for(R->restart_dir, sc, latest, sizeof latest, skipped, sizeof skipped, &err);
    if (skipped[0]) fprintf(stderr, "dilato: skipped bad checkpoint(s): %s\n", skipped);
    if (st == DL_OK) {
      ckpt = latest;
    } else if (st != DL_ERR_NOTFOUND) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
  }
  if (ckpt) {
    if (dl_checkpoint_load(ckpt, sc, &R->sim, &frames, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    if (!R->quiet)
      fprintf(stderr, "dilato: resuming from %s (step %lld, cycle %ld, %ld frames)\n", ckpt,
              (long long)dl_sim_step(R->sim), dl_sim_cycle(R->sim), frames);
    if (frames > 0) {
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
        if (!use_copy) fprintf(stderr, "dilato: warning: the series copy cannot be used: %s\n", e2.msg);
      }
      const int present = dl__path_exists(R->series_path);
      if (!use_copy) {
        if (!present) {
          fprintf(stderr, "dilato: %s is missing and no copy taken at a checkpoint holds the %ld frames "
                  "%s covers; put the run's series back at %s and rerun\n", R->series_path, frames, ckpt,
                  R->series_path);
          return DL_EXIT_FAIL;
        }
        if (dl_checkpoint_series_check(R->series_path, frames, ck_step, NULL, &e2) != DL_OK) {
          fprintf(stderr, "dilato: cannot continue the series: %s (no copy taken at a checkpoint holds its "
                  "%ld frames; the checkpoint %s itself is valid)\n", e2.msg, frames, ckpt);
          return DL_EXIT_FAIL;
        }
      }
      if (use_copy) {
        if (present && rename(R->series_path, prev)) {
          fprintf(stderr, "dilato: cannot keep %s as %s: %s\n", R->series_path, prev, strerror(errno));
          return DL_EXIT_FAIL;
        }
        if (dl__copy_atomic(bpath, R->series_path)) {
          fprintf(stderr, "dilato: cannot copy %s to %s: %s\n", bpath, R->series_path, strerror(errno));
          if (present) rename(prev, R->series_path);
          return DL_EXIT_FAIL;
        }
        if (!present)
          fprintf(stderr, "dilato: warning: %s was missing: series continued from %s, the copy "
                  "taken at the checkpoint\n", R->series_path, bpath);
        else if (!R->quiet)
          fprintf(stderr, "dilato: series continued from %s, the copy taken at the checkpoint "
                  "(the previous file is kept as %s)\n", bpath, prev);
      }
      if (dl_series_reopen(R->series_path, frames, &R->series, &err) != DL_OK) {
        fprintf(stderr, "dilato: %s\n", err.msg);
        if (use_copy && present) rename(prev, R->series_path); /* leave the folder as it was */
        return DL_EXIT_FAIL;
      }
      if (dl__frame_buffers(R)) return DL_EXIT_FAIL;
    }
    R->last_ckpt_step = dl_sim_step(R->sim);
  } else {
    if (dl_sim_create(sc, &R->sim, &err) != DL_OK) {
      fprintf(stderr, "dilato: %s\n", err.msg);
      return DL_EXIT_FAIL;
    }
    R->last_ckpt_step = -1;
  }
  if (R->threads <= 0) R->threads = omp_get_num_procs();
  dl_sim_set_threads(R->sim, R->threads);
  /* at most one thread per 2000 grains present (a rain-in starts with few grains) */
  dl_sim_set_min_grains_per_thread(R->sim, 2000);
  R->t_start = R->t_last_report = R->t_last_ckpt = dl__now();
  R->step_last_report = dl_sim_step(R->sim);
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  return dl__loop(R);
}

/* `resume CKPT --out NEWDIR`: the resumed run appends to NEWDIR/series.h5, so when
 * NEWDIR has no series yet, the frames the checkpoint covers are carried over from the
 * run folder the checkpoint belongs to (its copy taken at the checkpoint, else its
 * series.h5, whichever passes dl_checkpoint_series_check). When neither does, nothing is
 * created and the message says what to copy. Returns 0 when the resume may go on. */
static int dl__carry_series(const char *ckpt, const char *srcdir, const char *out) {
  char dst[PATH_MAX + 16], dstb[PATH_MAX + 40];
  snprintf(dst, sizeof dst, "%s/series.h5", out);
  snprintf(dstb, sizeof dstb, "%s/restart/series-backup.h5", out);
  if (dl__path_exists(dst) || dl__path_exists(dstb)) return 0; /* NEWDIR has its own series */
  struct dl_ckpt_info info;
  struct dl_error err = {0};
  if (dl_checkpoint_inspect(ckpt, &info, &err) != DL_OK) {
    dl_ckpt_info_free(&info);
    fprintf(stderr, "dilato: %s\n", err.msg);
    return -1;
  }
  long frames = info.series_frames;
  int64_t step = info.step;
  dl_ckpt_info_free(&info);
  if (frames <= 0) return 0; /* no series yet: the run starts one when cycling begins */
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
    if (dl__mkdir_p(out, NULL) || dl__copy_atomic(cand[k], dst)) {
      fprintf(stderr, "dilato: cannot copy the series %s to %s: %s\n", cand[k], dst, strerror(errno));
      return -1;
    }
    fprintf(stderr, "dilato: series carried over: %s copied to %s (the checkpoint covers %ld frames)\n",
            cand[k], dst, frames);
    return 0;
  }
  fprintf(stderr,
          "dilato: %s covers %ld frames of a snapshot series, and neither %s nor %s holds them (%s; %s); "
          "copy the run's series.h5 to %s, or resume without --out\n",
          ckpt, frames, cand[0], cand[1], why[0], why[1], dst);
  return -1;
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
    "  --threads N            threads of the force pass (default: all cores; at most one\n"
    "                         per 2000 grains present); results are bit-identical for every N\n"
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
    "Exit status: 0 done, 1 error, 2 usage, 3 unstable (post-mortem checkpoint kept in\n"
    "DIR/restart/postmortem-STEP.h5; the last good checkpoint is untouched), 75 signalled.\n";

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
  struct dl__run R;
  memset(&R, 0, sizeof R);
  R.threads = 0; /* 0: chosen from the cores and the grain count */
  R.until_cycle = -1;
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
        R.threads = (int)strtol(optarg, &end, 10);
        if (*end || R.threads < 1 || R.threads > 1024) {
          fprintf(stderr, "dilato: --threads %s: must be an integer in [1, 1024]\n", optarg);
          return DL_EXIT_USAGE;
        }
        break;
      case 'u':
        R.until_cycle = strtol(optarg, &end, 10);
        if (*end || R.until_cycle < 0) {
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
      case 'q': R.quiet = 1; break;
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
    /* CHECKPOINT is DIR/restart/ckpt-*.h5: DIR is the run folder it belongs to */
    snprintf(srcdir, sizeof srcdir, "%s", arg);
    char *sl = strrchr(srcdir, '/');
    if (sl) *sl = 0; else snprintf(srcdir, sizeof srcdir, ".");
    size_t L = strlen(srcdir);
    if (L >= 8 && !strcmp(srcdir + L - 8, "/restart")) srcdir[L - 8] = 0;
    else if (!strcmp(srcdir, "restart")) snprintf(srcdir, sizeof srcdir, ".");
  }
  if (resume && out && dl__carry_series(arg, srcdir, out)) {
    if (have_scene) dl_scene_free(&sc);
    return DL_EXIT_FAIL;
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
  R.out = out;
  int rc = dl__setup_and_loop(&R, &sc, resume ? arg : NULL);
  dl__free_run(&R);
  if (have_scene) dl_scene_free(&sc);
  return rc;
}

int dl_cli_run(int argc, char **argv) { return dl__common(argc, argv, 0); }
int dl_cli_resume(int argc, char **argv) { return dl__common(argc, argv, 1); }
