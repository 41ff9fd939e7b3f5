/* fuzz_series.c — libFuzzer target for the snapshot-series reader (dilato/series.h).
 *
 * The input bytes are written to a file and opened with dl_series_open; an opened series
 * is read through every public call (parameters, radii, frame steps and times, positions
 * and velocities of the first and last frame, every scalar and profile observable). A
 * damaged file must be refused with a status, never crash, read out of bounds or leak.
 * Seed corpus: tests/fuzz/corpus_series (small valid series files). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/series.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fz_write(data, size, ".h5");
  if (!path) return 0;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  struct dl_series *s = NULL;
  if (dl_series_open(path, &s, &err) != DL_OK || !s) return 0;
  long nf = dl_series_nframes(s), n = dl_series_ngrains(s);
  const struct dl_series_params *p = dl_series_get_params(s);
  volatile double sink = p ? p->width + (p->scene_text ? p->scene_text[0] : 0) : 0;
  const double *r = dl_series_radii(s);
  if (r && n > 0) sink += r[0] + r[n - 1];
  sink += (double)dl_series_frame_step(s, 0) + dl_series_frame_time(s, nf - 1) +
          (double)dl_series_frame_step(s, -1) + dl_series_frame_time(s, nf);
  if (n > 0 && n < (1L << 24) && nf >= 0 && nf < (1L << 24)) {
    long ns = p && p->nslices > 0 && p->nslices < (1L << 24) ? p->nslices : 1;
    double *buf = malloc((size_t)(2 * n) * sizeof(double));
    double *sc = malloc((size_t)(nf > 0 ? nf : 1) * sizeof(double));
    double *prof = malloc((size_t)ns * sizeof(double));
    if (buf && sc && prof) {
      long frames[] = {0, nf - 1, nf};
      for (int k = 0; k < 3; k++) {
        dl_series_read_positions(s, frames[k], buf, &err);
        dl_series_read_velocities(s, frames[k], buf, &err);
        static const char *prof_names[] = {"stress_xx", "stress_yy", "stress_xy", "nope"};
        for (int q = 0; q < 4; q++) dl_series_read_profile(s, prof_names[q], frames[k], prof, &err);
      }
      static const char *names[] = {"phi", "ke", "coordination", "height", "cycle",
                                    "phase", "top_bound", "nope"};
      for (int q = 0; q < 8; q++) dl_series_read_scalar(s, names[q], sc, &err);
    }
    free(buf);
    free(sc);
    free(prof);
  }
  (void)sink;
  dl_series_free(s);
  return 0;
}
