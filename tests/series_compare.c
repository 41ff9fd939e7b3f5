/* series_compare.c — are two snapshot series the same, frame by frame and bit by bit?
 *
 * h5diff 1.10 exits 0 for datasets it finds "not comparable" (60 vs 61 frames), so a
 * missing or extra frame passes it. This helper reads both files through the public
 * series reader and compares what a user would read: the frame count, the grains, and
 * for every frame its step, time, positions, velocities, every scalar observable and
 * every stress profile (memcmp of the doubles), and the contact network when stored
 * (every contact's ids, sliding flag and doubles).
 * Usage: series_compare A.h5 B.h5   exit 0 same, 1 different (the first difference on
 * stderr), 2 unreadable. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/series.h"

static int differ(const char *what, long frame, const double *a, const double *b, long n) {
  for (long k = 0; k < n; k++)
    if (memcmp(&a[k], &b[k], sizeof a[k])) {
      fprintf(stderr, "series differ: %s, frame %ld, element %ld: %.17g vs %.17g\n", what, frame, k, a[k], b[k]);
      return 1;
    }
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: series_compare A.h5 B.h5\n");
    return 2;
  }
  struct dl_series *s[2] = {NULL, NULL};
  struct dl_error err = {0};
  for (int k = 0; k < 2; k++)
    if (dl_series_open(argv[1 + k], &s[k], &err) != DL_OK) {
      fprintf(stderr, "%s\n", err.msg);
      return 2;
    }
  long nf[2] = {dl_series_nframes(s[0]), dl_series_nframes(s[1])};
  long ng[2] = {dl_series_ngrains(s[0]), dl_series_ngrains(s[1])};
  long ns = dl_series_get_params(s[0])->nslices;
  int bad = 0;
  if (nf[0] != nf[1] || ng[0] != ng[1] || ns != dl_series_get_params(s[1])->nslices) {
    fprintf(stderr, "series differ: %ld vs %ld frames, %ld vs %ld grains\n", nf[0], nf[1], ng[0], ng[1]);
    bad = 1;
  }
  long n = ng[0], F = nf[0];
  double *a = malloc((size_t)(2 * n + F + ns + 1) * sizeof *a), *b = malloc((size_t)(2 * n + F + ns + 1) * sizeof *b);
  if (!a || !b) return 2;
  static const char *scal[] = {"phi", "ke", "coordination", "height", "cycle", "phase", "top_bound"};
  for (size_t q = 0; !bad && q < sizeof scal / sizeof scal[0]; q++) {
    enum dl_status x = dl_series_read_scalar(s[0], scal[q], a, &err);
    enum dl_status y = dl_series_read_scalar(s[1], scal[q], b, &err);
    if (x != y) {
      fprintf(stderr, "series differ: observable %s present in one only\n", scal[q]);
      bad = 1;
    } else if (x == DL_OK) {
      bad = differ(scal[q], -1, a, b, F);
    }
  }
  for (long f = 0; !bad && f < F; f++) {
    if (dl_series_frame_step(s[0], f) != dl_series_frame_step(s[1], f)) {
      fprintf(stderr, "series differ: frame %ld at step %ld vs %ld\n", f, dl_series_frame_step(s[0], f),
              dl_series_frame_step(s[1], f));
      bad = 1;
      break;
    }
    double ta = dl_series_frame_time(s[0], f), tb = dl_series_frame_time(s[1], f);
    if ((bad = differ("time", f, &ta, &tb, 1))) break;
    if (dl_series_read_positions(s[0], f, a, &err) || dl_series_read_positions(s[1], f, b, &err)) {
      fprintf(stderr, "%s\n", err.msg);
      return 2;
    }
    if ((bad = differ("positions", f, a, b, 2 * n))) break;
    enum dl_status x = dl_series_read_velocities(s[0], f, a, &err), y = dl_series_read_velocities(s[1], f, b, &err);
    if (x != y) {
      fprintf(stderr, "series differ: velocities in one only\n");
      bad = 1;
      break;
    }
    if (x == DL_OK && (bad = differ("velocities", f, a, b, 2 * n))) break;
    static const char *pn[] = {"stress_xx", "stress_yy", "stress_xy"};
    for (int q = 0; q < 3 && !bad; q++) {
      x = dl_series_read_profile(s[0], pn[q], f, a, &err);
      y = dl_series_read_profile(s[1], pn[q], f, b, &err);
      if (x != y) {
        fprintf(stderr, "series differ: %s in one only\n", pn[q]);
        bad = 1;
      } else if (x == DL_OK) {
        bad = differ(pn[q], f, a, b, ns);
      }
    }
  }
  /* the contact network (output.contacts): in both or in neither, every field equal */
  if (!bad && dl_series_has_contacts(s[0]) != dl_series_has_contacts(s[1])) {
    fprintf(stderr, "series differ: the contact network in one only\n");
    bad = 1;
  }
  long ncont = 0;
  for (long f = 0; !bad && dl_series_has_contacts(s[0]) && f < F; f++) {
    struct dl_series_contact *ca = NULL, *cb = NULL;
    long na = 0, nb = 0;
    if (dl_series_read_contacts(s[0], f, &ca, &na, &err) || dl_series_read_contacts(s[1], f, &cb, &nb, &err)) {
      fprintf(stderr, "%s\n", err.msg);
      return 2;
    }
    if (na != nb) {
      fprintf(stderr, "series differ: frame %ld has %ld vs %ld contacts\n", f, na, nb);
      bad = 1;
    }
    for (long k = 0; !bad && k < na; k++) {
      const struct dl_series_contact *x = &ca[k], *y = &cb[k];
      const double dx[6] = {x->fx, x->fy, x->fn, x->ft, x->cx, x->cy};
      const double dy[6] = {y->fx, y->fy, y->fn, y->ft, y->cx, y->cy};
      if (x->i != y->i || x->j != y->j || x->sliding != y->sliding) {
        fprintf(stderr, "series differ: frame %ld, contact %ld: (%lld, %lld, sliding %d) vs (%lld, %lld, sliding %d)\n",
                f, k, (long long)x->i, (long long)x->j, (int)x->sliding, (long long)y->i, (long long)y->j,
                (int)y->sliding);
        bad = 1;
      } else {
        bad = differ("contact fx fy fn ft cx cy", f, dx, dy, 6);
      }
    }
    ncont += na;
    free(ca);
    free(cb);
  }
  if (!bad && dl_series_has_contacts(s[0])) printf("contacts identical: %ld in all\n", ncont);
  if (!bad) printf("series identical: %ld frames of %ld grains\n", F, n);
  free(a);
  free(b);
  dl_series_free(s[0]);
  dl_series_free(s[1]);
  return bad;
}
