/* compaction.c — the global dynamics of Fig. 1: φ(n), jumps vs continuous, ΔT_c.
 *
 * The regime criterion (docs/analysis.md §1): a step is a per-cycle increment of φ
 * that stands out from its own neighbourhood (step_k times the median |increment| of
 * the step_window cycles on either side); the share of the positive increase the steps
 * carry decides: jumps at or above jump_threshold, continuous below
 * continuous_threshold, undecided between. A run whose increase does not beat a random
 * walk of its own per-cycle noise is "none". The older statistic, the share of the
 * largest top_frac of the increments, is still reported but decides nothing: a smooth
 * compaction that slows down puts most of its increase in its first cycles and scored
 * as "jumps" on it. */
#include "dilato/analysis.h"
#include "../contact_law.h" /* ΔT_c: the law's, in one place */

#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

const char *dl_compaction_regime_str(enum dl_compaction_regime r) {
  switch (r) {
    case DL_COMPACTION_NONE: return "none";
    case DL_COMPACTION_JUMPS: return "jumps";
    case DL_COMPACTION_CONTINUOUS: return "continuous";
    case DL_COMPACTION_UNDECIDED: return "undecided";
  }
  return "unknown";
}

struct dl_jump_opts dl_jump_opts_default(void) {
  return (struct dl_jump_opts){.top_frac = 0.05, .jump_threshold = 0.5, .noise_k = 5.0,
                               .step_k = 10.0, .step_window = 10, .continuous_threshold = 0.25};
}

enum dl_status dl_compaction_classify(const double *phi, long n, const struct dl_jump_opts *opts,
                                      struct dl_jumps *out, struct dl_error *err) {
  struct dl_jump_opts o = opts ? *opts : dl_jump_opts_default();
  if (!phi || !out) return dl_error_set(err, DL_ERR_ARG, "dl_compaction_classify: null argument");
  if (n < 3) return dl_error_set(err, DL_ERR_ARG, "compaction: %ld cycle(s), need >= 3", n);
  if (!(o.top_frac > 0 && o.top_frac <= 1) || !(o.jump_threshold > 0 && o.jump_threshold <= 1) ||
      !(o.noise_k >= 0))
    return dl_error_set(err, DL_ERR_ARG,
                        "compaction: top_frac = %g, jump_threshold = %g must be in (0,1], "
                        "noise_k = %g >= 0", o.top_frac, o.jump_threshold, o.noise_k);
  if (!(o.step_k > 1) || o.step_window < 1 ||
      !(o.continuous_threshold > 0 && o.continuous_threshold <= o.jump_threshold))
    return dl_error_set(err, DL_ERR_ARG,
                        "compaction: step_k = %g must be > 1, step_window = %ld >= 1, "
                        "continuous_threshold = %g in (0, jump_threshold = %g]", o.step_k,
                        o.step_window, o.continuous_threshold, o.jump_threshold);
  long m = n - 1;
  double *d = malloc((size_t)m * sizeof *d), *a = malloc((size_t)m * sizeof *a);
  double *raw = malloc((size_t)m * sizeof *raw), *loc = malloc((size_t)(2 * o.step_window) * sizeof *loc);
  long *at = malloc((size_t)m * sizeof *at);
  if (!d || !a || !raw || !loc || !at) {
    free(d), free(a), free(raw), free(loc), free(at);
    return dl_error_set(err, DL_ERR_NOMEM, "compaction: out of memory");
  }
  double positive = 0;
  for (long i = 0; i < m; i++) {
    d[i] = phi[i + 1] - phi[i];
    raw[i] = d[i];
    if (!isfinite(d[i])) {
      free(d), free(a), free(raw), free(loc), free(at);
      return dl_error_set(err, DL_ERR_ARG, "compaction: phi[%ld] or phi[%ld] is not finite", i,
                          i + 1);
    }
    if (d[i] > 0) positive += d[i];
  }
  gsl_sort(d, 1, (size_t)m); /* ascending */
  double med = gsl_stats_median_from_sorted_data(d, 1, (size_t)m);
  for (long i = 0; i < m; i++) a[i] = fabs(d[i] - med);
  gsl_sort(a, 1, (size_t)m);
  double noise = 1.4826 * gsl_stats_median_from_sorted_data(a, 1, (size_t)m);
  long ntop = lround(o.top_frac * (double)m);
  if (ntop < 1) ntop = 1;
  double top = 0;
  for (long i = m - 1; i >= m - ntop; i--)
    if (d[i] > 0) top += d[i];
  long njumps = 0;
  for (long i = 0; i < m; i++)
    if (d[i] > med + o.noise_k * noise && d[i] > 0) njumps++;
  out->total = phi[n - 1] - phi[0];
  out->positive = positive;
  out->top_share = positive > 0 ? top / positive : 0.0;
  out->ntop = ntop;
  out->noise = noise;
  out->njumps = njumps;
  {
    double mu = 0, v = 0;
    for (long i = 0; i < m; i++) mu += d[i] / (double)m;
    for (long i = 0; i < m; i++) v += (d[i] - mu) * (d[i] - mu);
    out->total_err = m > 1 ? sqrt(v / (double)(m - 1)) * sqrt((double)m) : NAN;
  }
  /* steps: increments that stand out from their neighbourhood, in cycle order */
  long nsteps = 0;
  double steps = 0, largest = 0;
  for (long i = 0; i < m; i++) {
    if (raw[i] > largest) largest = raw[i];
    if (!(raw[i] > 0)) continue;
    long k = 0;
    for (long j = i - o.step_window; j <= i + o.step_window; j++)
      if (j >= 0 && j < m && j != i) loc[k++] = fabs(raw[j]);
    double scale = noise;
    if (k > 0) {
      gsl_sort(loc, 1, (size_t)k);
      double lm = gsl_stats_median_from_sorted_data(loc, 1, (size_t)k);
      if (lm > scale) scale = lm;
    }
    if (raw[i] > o.step_k * scale) {
      at[nsteps++] = i;
      steps += raw[i];
    }
  }
  out->nsteps = nsteps;
  out->step_share = positive > 0 ? steps / positive : 0.0;
  out->largest_share = positive > 0 ? largest / positive : 0.0;
  out->wait_median = NAN;
  out->wait_cv = NAN;
  if (nsteps >= 2) { /* waiting times between consecutive steps, in cycles (into a[]) */
    long nw = nsteps - 1;
    double mw = 0, vw = 0;
    for (long q = 0; q < nw; q++) {
      a[q] = (double)(at[q + 1] - at[q]);
      mw += a[q] / (double)nw;
    }
    for (long q = 0; q < nw; q++) vw += (a[q] - mw) * (a[q] - mw);
    gsl_sort(a, 1, (size_t)nw);
    out->wait_median = gsl_stats_median_from_sorted_data(a, 1, (size_t)nw);
    if (nw >= 2 && mw > 0) out->wait_cv = sqrt(vw / (double)(nw - 1)) / mw;
  }
  if (positive <= 0 || out->total <= o.noise_k * noise * sqrt((double)m))
    out->regime = DL_COMPACTION_NONE;
  else if (out->step_share >= o.jump_threshold)
    out->regime = DL_COMPACTION_JUMPS;
  else if (out->step_share < o.continuous_threshold)
    out->regime = DL_COMPACTION_CONTINUOUS;
  else
    out->regime = DL_COMPACTION_UNDECIDED;
  free(d), free(a), free(raw), free(loc), free(at);
  return DL_OK;
}

enum dl_status dl_compaction_ensemble(const double *v, long n, struct dl_ensemble *out, struct dl_error *err) {
  memset(out, 0, sizeof *out);
  out->mean = out->sd = out->se = out->median = out->min = out->max = NAN;
  out->lmean = out->lsd = out->lse = NAN;
  if (!v || n < 1) return dl_error_set(err, DL_ERR_ARG, "compaction ensemble: no member");
  for (long i = 0; i < n; i++)
    if (!isfinite(v[i])) return dl_error_set(err, DL_ERR_ARG, "compaction ensemble: member %ld is %g", i, v[i]);
  double *w = malloc((size_t)n * sizeof *w);
  if (!w) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  memcpy(w, v, (size_t)n * sizeof *w);
  gsl_sort(w, 1, (size_t)n);
  out->n = n;
  out->mean = gsl_stats_mean(w, 1, (size_t)n);
  out->median = gsl_stats_median_from_sorted_data(w, 1, (size_t)n);
  out->min = w[0], out->max = w[n - 1];
  if (n > 1) {
    out->sd = gsl_stats_sd_m(w, 1, (size_t)n, out->mean);
    out->se = out->sd / sqrt((double)n);
  }
  long np = 0;
  for (long i = 0; i < n; i++)
    if (v[i] > 0) w[np++] = log10(v[i]);
  out->npos = np;
  if (np == n) {
    out->lmean = gsl_stats_mean(w, 1, (size_t)n);
    if (n > 1) {
      out->lsd = gsl_stats_sd_m(w, 1, (size_t)n, out->lmean);
      out->lse = out->lsd / sqrt((double)n);
    }
  }
  free(w);
  return DL_OK;
}

void dl_compaction_distance(const struct dl_ensemble *a, const struct dl_ensemble *b, struct dl_ensemble_distance *out) {
  out->d = a->mean - b->mean;
  out->se = sqrt(a->se * a->se + b->se * b->se);
  out->z = out->se > 0 ? out->d / out->se : NAN;
  out->ld = a->lmean - b->lmean;
  out->lse = sqrt(a->lse * a->lse + b->lse * b->lse);
  out->lz = out->lse > 0 ? out->ld / out->lse : NAN;
}

double dl_compaction_dtc(double density, double diameter, double gravity, double kn, double kt,
                         double mu) {
  return dl_law_critical_amplitude(density, diameter, gravity, kn, kt, mu);
}

enum dl_status dl_compaction_normalize(const double *x, const double *dphi, long nruns,
                                       double low_factor, double *out, double *dphi_p,
                                       long *nlow, struct dl_error *err) {
  if (!x || !dphi || !out || nruns < 1)
    return dl_error_set(err, DL_ERR_ARG, "compaction normalise: no runs");
  if (!(low_factor >= 1))
    return dl_error_set(err, DL_ERR_ARG, "compaction normalise: low_factor = %g must be >= 1",
                        low_factor);
  double xmin = INFINITY;
  for (long i = 0; i < nruns; i++)
    if (x[i] < xmin) xmin = x[i];
  if (!isfinite(xmin) || !(xmin > 0))
    return dl_error_set(err, DL_ERR_ARG, "compaction normalise: smallest ΔT/ΔT_c = %g", xmin);
  double s = 0;
  long k = 0;
  for (long i = 0; i < nruns; i++)
    if (x[i] <= low_factor * xmin) {
      s += dphi[i];
      k++;
    }
  double p = s / (double)k;
  if (!(p != 0) || !isfinite(p))
    return dl_error_set(err, DL_ERR_ARG,
                        "compaction normalise: Δφ_p = %g (mean over %ld lowest-amplitude run(s))"
                        " cannot normalise", p, k);
  for (long i = 0; i < nruns; i++) out[i] = dphi[i] / p;
  if (dphi_p) *dphi_p = p;
  if (nlow) *nlow = k;
  return DL_OK;
}

enum dl_status dl_compaction_reference(const double *x, const double *dphi, const double *dphi_err,
                                       long nruns, double low_factor, double k,
                                       struct dl_dphi_ref *out, struct dl_error *err) {
  if (out) *out = (struct dl_dphi_ref){.dphi_p = NAN, .dphi_p_err = NAN, .nlow = 0, .resolved = 0, .norm = NAN};
  if (!x || !dphi || !dphi_err || !out || nruns < 1)
    return dl_error_set(err, DL_ERR_ARG, "compaction reference: no runs");
  if (!(low_factor >= 1) || !(k > 0))
    return dl_error_set(err, DL_ERR_ARG, "compaction reference: low_factor = %g must be >= 1, "
                        "k = %g > 0", low_factor, k);
  double xmin = INFINITY;
  for (long i = 0; i < nruns; i++)
    if (x[i] < xmin) xmin = x[i];
  if (!isfinite(xmin) || !(xmin > 0))
    return dl_error_set(err, DL_ERR_ARG, "compaction reference: smallest ΔT/ΔT_c = %g", xmin);
  double s = 0, v = 0;
  long n = 0;
  for (long i = 0; i < nruns; i++)
    if (x[i] <= low_factor * xmin) {
      s += dphi[i];
      v += dphi_err[i] * dphi_err[i];
      n++;
    }
  out->nlow = n;
  out->dphi_p = s / (double)n;
  out->dphi_p_err = sqrt(v) / (double)n;
  out->resolved = out->dphi_p > k * out->dphi_p_err && isfinite(out->dphi_p_err);
  out->norm = out->resolved ? out->dphi_p : k * out->dphi_p_err;
  if (!(out->norm > 0) || !isfinite(out->norm)) {
    out->norm = NAN;
    return dl_error_set(err, DL_ERR_ARG,
                        "compaction reference: Δφ_p = %g ± %g (%ld lowest-amplitude run(s)): "
                        "neither Δφ_p nor its noise can normalise", out->dphi_p, out->dphi_p_err, n);
  }
  return DL_OK;
}

double dl_compaction_at(const double *x, const double *dphi, long n, double xq, double tol) {
  if (!x || !dphi || n < 1 || !(xq > 0) || !(tol >= 0)) return NAN;
  long lo = -1, hi = -1, near = -1;
  double dnear = log1p(tol);
  for (long i = 0; i < n; i++) {
    if (!(x[i] > 0) || !isfinite(x[i])) continue;
    double d = fabs(log(x[i] / xq));
    if (d <= dnear) {
      dnear = d;
      near = i;
    }
    if (x[i] < xq && (lo < 0 || x[i] > x[lo])) lo = i;
    if (x[i] > xq && (hi < 0 || x[i] < x[hi])) hi = i;
  }
  if (near >= 0) return dphi[near] > 0 ? dphi[near] : NAN;
  if (lo < 0 || hi < 0 || !(dphi[lo] > 0) || !(dphi[hi] > 0)) return NAN;
  double t = log(xq / x[lo]) / log(x[hi] / x[lo]);
  return exp((1 - t) * log(dphi[lo]) + t * log(dphi[hi]));
}
