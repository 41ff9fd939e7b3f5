/* series_check.c — is a snapshot series fit to resume from? Checked in a forked child
 * (isolate.h), like checkpoints: a series left damaged by a crash or a full disk must be
 * a refusal with a message, never a crash of the resuming run.
 *
 * The child opens the series read-only, counts its frames and reads every dataset of
 * the frames around the cut a resume makes (the last frame it keeps and the first it
 * drops, their rows of the contact network included), since those are the chunks
 * dl_series_reopen touches; it returns the frame count and the steps of those two
 * frames, so the caller can check them against the checkpoint's step (a lowered
 * `series_frames` would otherwise drop frames silently). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/checkpoint.h"
#include "dilato/series.h"
#include "isolate.h"

struct dl__sc_arg {
  const char *path;
  long frames;
};

struct dl__sc_out {
  long nframes;
  int64_t last_step, next_step;
};

static enum dl_status dl__sc_read_frame(const struct dl_series *s, const char *path, long fr, double *buf,
                                        double *prof, struct dl_error *err) {
  enum dl_status st = dl_series_read_positions(s, fr, buf, err);
  if (st) return st;
  st = dl_series_read_velocities(s, fr, buf, err);
  if (st && st != DL_ERR_NOTFOUND) return st;
  static const char *pn[] = {"stress_xx", "stress_yy", "stress_xy"};
  for (int k = 0; k < 3 && prof; k++) {
    st = dl_series_read_profile(s, pn[k], fr, prof, err);
    if (st && st != DL_ERR_NOTFOUND) return st;
  }
  if (dl_series_has_contacts(s)) { /* the contact network's rows of the frame (output.contacts) */
    struct dl_series_contact *c = NULL;
    long nc = 0;
    st = dl_series_read_contacts(s, fr, &c, &nc, err);
    free(c);
    if (st) return st;
  }
  (void)path;
  return DL_OK;
}

static enum dl_status dl__sc_child(void *arg, void *out, size_t *out_len, struct dl_error *err) {
  const struct dl__sc_arg *a = arg;
  struct dl__sc_out o = {0, -1, -1};
  struct dl_series *s = NULL;
  double *buf = NULL, *prof = NULL, *sc = NULL;
  enum dl_status st = dl_series_open(a->path, &s, err);
  if (st) goto done;
  o.nframes = dl_series_nframes(s);
  long n = dl_series_ngrains(s);
  long ns = dl_series_get_params(s)->nslices;
  if (n < 0 || ns < 0 || !(buf = malloc((size_t)(2 * n + 2) * sizeof *buf)) ||
      !(prof = malloc((size_t)(ns + 1) * sizeof *prof)) ||
      !(sc = malloc((size_t)(o.nframes + 1) * sizeof *sc))) {
    st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory checking the series", a->path);
    goto done;
  }
  static const char *scal[] = {"phi", "ke", "coordination", "height", "cycle", "phase"};
  for (size_t k = 0; k < sizeof scal / sizeof scal[0]; k++)
    if ((st = dl_series_read_scalar(s, scal[k], sc, err)) && st != DL_ERR_NOTFOUND) goto done;
  st = DL_OK;
  if (a->frames > 0 && a->frames <= o.nframes) {
    if ((st = dl__sc_read_frame(s, a->path, a->frames - 1, buf, ns > 0 ? prof : NULL, err))) goto done;
    o.last_step = dl_series_frame_step(s, a->frames - 1);
  }
  if (a->frames < o.nframes) {
    if ((st = dl__sc_read_frame(s, a->path, a->frames, buf, ns > 0 ? prof : NULL, err))) goto done;
    o.next_step = dl_series_frame_step(s, a->frames);
  }
done:
  free(buf);
  free(prof);
  free(sc);
  if (s) dl_series_free(s);
  memcpy(out, &o, sizeof o);
  *out_len = sizeof o;
  return st;
}

enum dl_status dl_checkpoint_series_check(const char *path, long frames, int64_t ckpt_step, long *nframes,
                                          struct dl_error *err) {
  if (nframes) *nframes = 0;
  if (!path) return dl_error_set(err, DL_ERR_ARG, "dl_checkpoint_series_check: path is NULL");
  struct dl__sc_arg a = {path, frames};
  struct dl__sc_out o = {0, -1, -1};
  size_t len = 0;
  enum dl_status st = dl__isolated(dl__sc_child, &a, path, 600, 8ULL << 30, &o, sizeof o, &len, NULL, err);
  if (len == sizeof o && nframes) *nframes = o.nframes;
  if (st) return st;
  if (o.nframes < frames)
    return dl_error_set(err, DL_ERR_SERIES, "%s: holds %ld frames, the checkpoint covers %ld", path, o.nframes,
                        frames);
  if (ckpt_step >= 0 && ((frames > 0 && o.last_step > ckpt_step) || (o.next_step >= 0 && o.next_step <= ckpt_step)))
    return dl_error_set(err, DL_ERR_SERIES,
                        "%s: frame %ld is at step %lld and frame %ld at step %lld, but the checkpoint (step "
                        "%lld) says it covers %ld frames: the checkpoint's series_frames is wrong", path,
                        frames - 1, (long long)o.last_step, frames, (long long)o.next_step, (long long)ckpt_step,
                        frames);
  return DL_OK;
}
