/* hotspots.c — the most mobile grains over a window of frames and their clustering (Fig. 5).
 *
 * A grain is hot when its displacement over the window exceeds factor (5) times the mean
 * displacement of all grains. Clustering is measured twice: the mean nearest-neighbour
 * distance of the hot grains divided by that of the same number of grains drawn at random
 * among all grains (Clark–Evans-like ratio against the real packing, so walls and the
 * free surface do not bias it: < 1 clustered, ≈ 1 random), and the largest connected
 * cluster of hot grains linked when closer than a contact distance. Rattlers (grains with
 * at most one contact, rattlers.c) can be set apart: they do not enter the mean and are
 * never hot, and the tool shows the ones that moved far separately. */
#include "dilato/analysis.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>

enum dl_status dl_hotspots_detect(const double *p0, const double *p1, long n, double factor,
                                  unsigned char *hot, double *disp, long *nhot,
                                  double *mean_disp, struct dl_error *err) {
  return dl_hotspots_detect_masked(p0, p1, n, factor, NULL, hot, disp, nhot, mean_disp, err);
}

enum dl_status dl_hotspots_detect_masked(const double *p0, const double *p1, long n, double factor,
                                         const unsigned char *exclude, unsigned char *hot,
                                         double *disp, long *nhot, double *mean_disp,
                                         struct dl_error *err) {
  if (!p0 || !p1 || !hot || !nhot || n < 1)
    return dl_error_set(err, DL_ERR_ARG, "hotspots: no grains");
  if (!(factor > 0)) return dl_error_set(err, DL_ERR_ARG, "hotspots: factor = %g must be > 0", factor);
  double *d = disp ? disp : malloc((size_t)n * sizeof *d);
  if (!d) return dl_error_set(err, DL_ERR_NOMEM, "hotspots: out of memory");
  double s = 0, sall = 0;
  long m = 0;
  for (long i = 0; i < n; i++) {
    double dx = p1[2 * i] - p0[2 * i], dy = p1[2 * i + 1] - p0[2 * i + 1];
    d[i] = sqrt(dx * dx + dy * dy);
    sall += d[i];
    if (exclude && exclude[i]) continue;
    s += d[i];
    m++;
  }
  double mean = m >= 2 ? s / (double)m : sall / (double)n;
  long k = 0;
  for (long i = 0; i < n; i++) {
    hot[i] = d[i] > factor * mean && !(exclude && exclude[i]);
    k += hot[i];
  }
  *nhot = k;
  if (mean_disp) *mean_disp = mean;
  if (!disp) free(d);
  return DL_OK;
}

/* mean over the k points idx[] of the distance to the nearest other point */
static double mean_nn(const double *pos, const long *idx, long k) {
  double s = 0;
  for (long a = 0; a < k; a++) {
    double best = INFINITY;
    const double *pa = pos + 2 * idx[a];
    for (long b = 0; b < k; b++) {
      if (b == a) continue;
      double dx = pos[2 * idx[b]] - pa[0], dy = pos[2 * idx[b] + 1] - pa[1];
      double r2 = dx * dx + dy * dy;
      if (r2 < best) best = r2;
    }
    s += sqrt(best);
  }
  return s / (double)k;
}

static long uf_find(long *parent, long a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

enum dl_status dl_hotspots_cluster(const double *pos, long n, const unsigned char *hot,
                                   double contact, long nsamples, unsigned long seed,
                                   struct dl_cluster_stats *out, struct dl_error *err) {
  if (!pos || !hot || !out || n < 2) return dl_error_set(err, DL_ERR_ARG, "hot-spot clustering: no grains");
  if (!(contact > 0) || nsamples < 2)
    return dl_error_set(err, DL_ERR_ARG, "hot-spot clustering: contact = %g must be > 0, "
                        "nsamples = %ld >= 2", contact, nsamples);
  long k = 0;
  for (long i = 0; i < n; i++) k += hot[i] != 0;
  if (k < 2) return dl_error_set(err, DL_ERR_ARG, "hot-spot clustering: %ld hot grain(s), need >= 2", k);
  long *idx = malloc((size_t)k * sizeof *idx), *all = malloc((size_t)n * sizeof *all);
  long *parent = malloc((size_t)k * sizeof *parent), *size = calloc((size_t)k, sizeof *size);
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  enum dl_status st = DL_OK;
  if (!idx || !all || !parent || !size || !rng) {
    st = dl_error_set(err, DL_ERR_NOMEM, "hot-spot clustering: out of memory");
    goto done;
  }
  k = 0;
  for (long i = 0; i < n; i++) {
    all[i] = i;
    if (hot[i]) idx[k++] = i;
  }
  out->nhot = k;
  out->nn_hot = mean_nn(pos, idx, k);
  /* random reference: k grains drawn without replacement, nsamples times */
  gsl_rng_set(rng, seed);
  double s = 0, s2 = 0;
  long *draw = parent; /* reuse as scratch before union-find */
  for (long r = 0; r < nsamples; r++) {
    gsl_ran_choose(rng, draw, (size_t)k, all, (size_t)n, sizeof *all);
    double v = mean_nn(pos, draw, k);
    s += v;
    s2 += v * v;
  }
  out->nn_random = s / (double)nsamples;
  double var = (s2 - s * s / (double)nsamples) / (double)(nsamples - 1);
  out->nn_random_sd = var > 0 ? sqrt(var) : 0;
  out->ratio = out->nn_hot / out->nn_random;
  out->z = out->nn_random_sd > 0 ? (out->nn_hot - out->nn_random) / out->nn_random_sd : 0;
  /* largest connected cluster */
  for (long a = 0; a < k; a++) parent[a] = a;
  double c2 = contact * contact;
  for (long a = 0; a < k; a++)
    for (long b = a + 1; b < k; b++) {
      double dx = pos[2 * idx[b]] - pos[2 * idx[a]], dy = pos[2 * idx[b] + 1] - pos[2 * idx[a] + 1];
      if (dx * dx + dy * dy < c2) {
        long ra = uf_find(parent, a), rb = uf_find(parent, b);
        if (ra != rb) parent[ra] = rb;
      }
    }
  long largest = 0;
  for (long a = 0; a < k; a++) {
    long r = uf_find(parent, a);
    if (++size[r] > largest) largest = size[r];
  }
  out->largest = largest;
  out->largest_fraction = (double)largest / (double)k;
done:
  gsl_rng_free(rng);
  free(idx);
  free(all);
  free(parent);
  free(size);
  return st;
}
