/* dilato/analysis.h — offline analysis of snapshot series: pure functions on plain arrays.
 *
 * Every function here works on caller-owned arrays (positions [n][2] by grain id, time
 * series, profiles), allocates only scratch memory it frees before returning (or in a
 * work object the caller frees), never prints and never touches HDF5: the command-line
 * tools in tools/analysis read the series through dilato/series.h and hand the numbers
 * to these functions. Methods, windows and criteria are documented in docs/analysis.md;
 * the paper is Percier, Divoux & Taberlet, "Insights on the local dynamics induced by
 * thermal cycling in granular matter" (figure numbers below refer to it). */
#ifndef DILATO_ANALYSIS_H
#define DILATO_ANALYSIS_H

#include "dilato/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ===================================================================== fits (fit.c) */

/* A straight-line least-squares fit y = intercept + slope·x (gsl_fit_linear). The
 * standard errors come from the scatter of the points about the line (GSL's cov
 * estimate); they ignore correlations between points (e.g. the lags of one MSD). */
struct dl_fit_line {
  double slope, intercept;
  double slope_err, intercept_err; /* standard errors (NaN when npts < 3)          */
  double sumsq;                    /* residual sum of squares                      */
  long npts;                       /* points used                                  */
};

/* Fit the points with xmin <= x <= xmax (and, if loglog, x > 0 and y > 0, fitting
 * log10 y vs log10 x: then slope is the power-law exponent). Needs >= 2 points. */
enum dl_status dl_fit_line_window(const double *x, const double *y, long n, double xmin,
                                  double xmax, int loglog, struct dl_fit_line *out,
                                  struct dl_error *err);

/* =========================================================== compaction (compaction.c) */

enum dl_compaction_regime {
  DL_COMPACTION_NONE = 0,   /* no significant increase of φ                      */
  DL_COMPACTION_JUMPS,      /* increase carried by isolated steps (step_share >=
                             * jump_threshold)                                   */
  DL_COMPACTION_CONTINUOUS, /* increase spread over many cycles (step_share <
                             * continuous_threshold)                             */
  DL_COMPACTION_UNDECIDED   /* between the two thresholds: neither description
                             * carries the increase ("cannot tell")              */
};
const char *dl_compaction_regime_str(enum dl_compaction_regime r);

struct dl_jump_opts {
  double top_frac;       /* fraction of the increments counted as "largest" (0.05);
                          * top_share is reported, it decides nothing               */
  double jump_threshold; /* step_share at or above which: jumps (0.5)              */
  double noise_k;        /* jump = increment > median + noise_k·noise (5); also the
                          * "none" test                                             */
  double step_k;         /* step = increment > step_k × its local scale (10)       */
  long step_window;      /* local scale: median |increment| of the step_window
                          * cycles on each side, the cycle itself left out (10)     */
  double continuous_threshold; /* step_share below which: continuous (0.25)        */
};
/* Defaults listed above. */
struct dl_jump_opts dl_jump_opts_default(void);

struct dl_jumps {
  double total;        /* φ[n-1] − φ[0]                                             */
  double positive;     /* sum of the positive per-cycle increments                  */
  double top_share;    /* (sum of the ntop largest increments) / positive           */
  long ntop;           /* max(1, round(top_frac·(n−1)))                             */
  double noise;        /* per-cycle noise: 1.4826·MAD of the increments             */
  long njumps;         /* increments above median + noise_k·noise                   */
  double total_err;    /* sd·sqrt(n−1), sd the standard deviation of the increments
                        * about their mean: the standard error of total if the
                        * increments were independent draws (total/total_err is the t
                        * statistic of a mean increment > 0). Jumps count as noise here:
                        * k jumps of one size give total/total_err ≈ sqrt(k), the
                        * counting error of k events                                  */
  enum dl_compaction_regime regime;
  /* the statistic that decides the regime (docs/analysis.md §1): a *step* is an
   * increment d_i > step_k · max(ℓ_i, noise), ℓ_i the median |d_j| over the step_window
   * cycles on each side of i (i itself left out): an increment that stands out from
   * its own neighbourhood. A decelerating but smooth compaction has large early
   * increments whose neighbours are large too, so they are not steps (the top share
   * above calls such a run "jumps": it decides nothing any more)                  */
  long nsteps;         /* steps found                                               */
  double step_share;   /* (sum of the steps) / positive                             */
  double largest_share;/* (largest single increment) / positive                     */
  double wait_median;  /* median number of cycles between consecutive steps (NaN
                        * with < 2 steps)                                           */
  double wait_cv;      /* standard deviation / mean of those waiting times (1 for a
                        * Poisson sequence of steps, > 1 bursty; NaN with < 3 steps) */
};

/* Classify the compaction of one run from φ at consecutive cycles (n >= 3).
 * NONE when total <= noise_k·noise·sqrt(n−1) (not above a random walk of the
 * per-cycle noise) or positive == 0; else JUMPS when step_share >= jump_threshold,
 * CONTINUOUS when step_share < continuous_threshold, UNDECIDED between.
 * opts NULL: defaults. */
enum dl_status dl_compaction_classify(const double *phi, long n, const struct dl_jump_opts *opts,
                                      struct dl_jumps *out, struct dl_error *err);

/* Critical amplitude ΔT_c = (m g / R)·sqrt(μ/(k_n k_t)) (paper, eq. in "Global
 * dynamics") for the mean disk: m = density·π·(d/2)², R = d/2. NaN if invalid. */
double dl_compaction_dtc(double density, double diameter, double gravity, double kn, double kt,
                         double mu);

/* Fig. 1(c): out[i] = dphi[i] / Δφ_p with Δφ_p the mean Δφ of the lowest-amplitude
 * runs, i.e. those with x[i] <= low_factor · min(x) (x = ΔT/ΔT_c; low_factor >= 1,
 * e.g. 1.5). Fails if Δφ_p == 0. dphi_p (may be NULL) receives Δφ_p. */
enum dl_status dl_compaction_normalize(const double *x, const double *dphi, long nruns,
                                       double low_factor, double *out, double *dphi_p,
                                       long *nlow, struct dl_error *err);

/* Fig. 1(c) with the noise taken into account. Δφ_p = mean Δφ of the lowest-amplitude
 * runs (x[i] <= low_factor·min x, as dl_compaction_normalize), its noise
 * dphi_p_err = sqrt(Σ dphi_err[i]²)/nlow over those runs (dphi_err: total_err of
 * dl_compaction_classify). Δφ_p is *resolved* when Δφ_p > k·dphi_p_err (the tool's
 * default k = 3). Then norm = Δφ_p and Δφ/norm is the paper's Δφ/Δφ_p. Otherwise Δφ_p is
 * compatible with 0 (or negative) and the ratio is meaningless; norm = k·dphi_p_err,
 * the largest Δφ_p the data allow, so |Δφ|/norm is a lower bound of |Δφ/Δφ_p|.
 * Fails when neither is usable (Δφ_p not above a zero noise); *out is always written,
 * and on failure its norm is NaN (dphi_p, dphi_p_err NaN too when no Δφ_p was formed). */
struct dl_dphi_ref {
  double dphi_p, dphi_p_err; /* mean Δφ of the lowest-amplitude runs and its noise   */
  long nlow;                 /* runs averaged                                         */
  int resolved;              /* 1: dphi_p > k·dphi_p_err                              */
  double norm;               /* divisor for Fig. 1(c): dphi_p or k·dphi_p_err         */
};
enum dl_status dl_compaction_reference(const double *x, const double *dphi, const double *dphi_err,
                                       long nruns, double low_factor, double k,
                                       struct dl_dphi_ref *out, struct dl_error *err);

/* An ensemble of runs that differ only by their packing (the same law, slip rule and
 * amplitude; its members are other seeds): the statistics of a figure of merit v over
 * them. sd is the sample standard deviation (n − 1), se = sd/√n (NaN for n < 2); the
 * logarithmic ones are of log10 v over the members with v > 0 (npos of them) and are NaN
 * unless every member is positive (a mean of the logarithms of some members only would
 * be biased). */
struct dl_ensemble {
  long n, npos;
  double mean, sd, se, median, min, max;
  double lmean, lsd, lse; /* of log10 v */
};
enum dl_status dl_compaction_ensemble(const double *v, long n, struct dl_ensemble *out, struct dl_error *err);

/* The distance of two ensembles A and B: d = mean A − mean B with se = √(se_A² + se_B²),
 * and the same for the means of log10 (ld, lse; NaN unless both logarithmic means are
 * defined). z = d / se tells how many standard errors apart they are (NaN when se is). */
struct dl_ensemble_distance {
  double d, se, z, ld, lse, lz;
};
void dl_compaction_distance(const struct dl_ensemble *a, const struct dl_ensemble *b, struct dl_ensemble_distance *out);

/* Fig. 1(c) compared without Δφ_p: the Δφ of one material family at ΔT/ΔT_c = xq, from
 * its n runs (x[i], dphi[i], any order). A run with |ln(x[i]/xq)| <= ln(1 + tol) is taken
 * as it is (the closest such run); otherwise Δφ is interpolated linearly in (ln x, ln Δφ)
 * between the nearest runs below and above xq. NaN when neither exists (xq outside the
 * family's range) or a Δφ used is <= 0 (no logarithm; such a family does not compact
 * there, which the tables show, and a ratio to it would be meaningless). tol >= 0. */
double dl_compaction_at(const double *x, const double *dphi, long n, double xq, double tol);

/* ============================================================= profiles (profile.c) */

/* Slice index of height y for slices [h0 + k·dh, h0 + (k+1)·dh), or -1 if outside. */
long dl_profile_slice(double y, double h0, double dh, long nslices);

/* Fig. 2(a): add |r1 − r0| of every grain to sum[k] and 1 to count[k], k = slice of the
 * grain's height at the start (p0). p0, p1: positions [n][2]. */
enum dl_status dl_profile_displacement_add(const double *p0, const double *p1, long n, double h0,
                                           double dh, long nslices, double *sum, long *count,
                                           struct dl_error *err);

/* Lower-regime shape of a two-regime profile. */
enum dl_hinge_lower {
  DL_HINGE_CONST = 0, /* y = a                  below h_c (σ_yy, Fig. 2b)             */
  DL_HINGE_SQRT,      /* y = a + b·sqrt(h)      below h_c                             */
  DL_HINGE_LINEAR,    /* y = a + b·h            below h_c                             */
  DL_HINGE_POWER      /* log10 y = a + b·log10 h below h_c (y ∝ h^b; δr, Fig. 2a), and the
                       * upper terms c·s + e·s² act on log10 y: the fit is in log space,
                       * where every slice counts by its relative deviation; points with
                       * y <= 0 or h <= 0 are skipped                                  */
};

struct dl_hinge_fit {
  double hc;         /* breakpoint                                                  */
  double a, b, c, e; /* Y = a + b·u(h) + c·s + e·s², s = max(0, h − hc) (b = 0: CONST;
                      * Y = log10 y and u = log10 h for POWER)                       */
  double rss;        /* residual sum of squares at the optimum (of Y)               */
  long npts;         /* finite points used                                          */
  double hc_lo, hc_hi; /* candidates whose rss exceeds the best by < 4 × the residual
                        * variance rss/(npts − p): a 2σ profile interval for h_c if the
                        * residuals were independent (they are not quite: a lower bound
                        * of the uncertainty)                                          */
  enum dl_hinge_lower lower; /* the model fitted                                   */
  int at_edge;       /* 1: the interval [hc_lo, hc_hi] reaches the lowest or highest
                      * candidate allowed: the data do not exclude a "break" at the end
                      * of the profile (one regime could fit all of it), so h_c is not
                      * determined                                                    */
};

/* Characteristic height by a continuous two-segment fit: for each candidate hc (every
 * point h[i] and every midpoint, keeping >= min_points points on each side) fit
 * Y = a + b·u(h) + c·s + e·s², s = max(0, h − hc) (the upper regime may curve: "faster
 * than below") by linear least squares and keep the hc of least residual. Points with
 * non-finite y are skipped. h must be increasing. */
enum dl_status dl_profile_breakpoint(const double *h, const double *y, long n,
                                     enum dl_hinge_lower lower, long min_points,
                                     struct dl_hinge_fit *out, struct dl_error *err);
/* The fitted model at height h, in the units of y (10^Y for POWER). */
double dl_hinge_eval(const struct dl_hinge_fit *f, double h);

/* Janssen screening of Fig. 2b: σ_yy(h) = σ∞ (1 − exp(−(H − h)/λ)) (Janssen 1895; the
 * paper's saturation of σ_yy with depth below the free surface H). */
struct dl_janssen_fit {
  double lambda;     /* screening length [length of h]; the depth H − h where σ_yy reaches
                      * 1 − 1/e of σ∞                                                  */
  double sigma_inf;  /* saturation value [units of y]                                 */
  double H;          /* the free surface the fit was given                            */
  double rss;        /* residual sum of squares at the optimum                        */
  long npts;         /* finite points used (h < H)                                    */
  double lambda_lo, lambda_hi; /* λ whose rss exceeds the best by < 4 × rss/(npts − 2):
                                * the profile interval, as for dl_hinge_fit          */
  int at_edge;       /* 1: the interval reaches the end of the λ range scanned (the
                      * profile does not saturate in the column: λ not determined)  */
};
/* Least squares of the Janssen form over the points with finite y and h < H: σ∞ in closed
 * form for each λ, λ by a scan of lam_min … lam_max on a logarithmic grid refined by golden
 * section. Needs at least 3 such points and 0 < lam_min < lam_max. */
enum dl_status dl_profile_janssen(const double *h, const double *y, long n, double H,
                                  double lam_min, double lam_max, struct dl_janssen_fit *out,
                                  struct dl_error *err);
/* The fitted Janssen profile at height h (0 above H). */
double dl_janssen_eval(const struct dl_janssen_fit *f, double h);

/* Ids of grains whose height (pos[i][1]) lies in [y0, y1): ids[0..*nsel-1]. */
void dl_select_band(const double *pos, long n, double y0, double y1, long *ids, long *nsel);

/* ====================================================================== MSD (msd.c) */

/* Scratch for the FFT MSD of series of length T (padded length: power of 2 >= 2T). */
struct dl_msd_work;
enum dl_status dl_msd_work_new(long T, struct dl_msd_work **out, struct dl_error *err);
void dl_msd_work_free(struct dl_msd_work *w);

/* Time-origin-averaged MSD of one series x[t·stride], t = 0..T-1:
 *   msd[m] = 1/(T−m) Σ_{t=0}^{T−m−1} (x[t+m] − x[t])²,  m = 0..T-1,
 * computed as S1(m) − 2·S2(m) with the autocorrelation S2 by Wiener–Khinchin on a
 * zero-padded radix-2 real FFT: O(T log T). T must equal the work's T. */
void dl_msd_fft(struct dl_msd_work *w, const double *x, long stride, double *msd);

/* The same by the direct O(T²) double sum (reference for tests). */
void dl_msd_direct(const double *x, long stride, long T, double *msd);

/* MSD per horizontal slice: xs is grain-major [n][T] (xs[i·T + t]), h[i] the height that
 * assigns grain i to slice floor((h − h0)/dh) (grains outside [h0, h0 + nslices·dh) are
 * skipped). msd [nslices][T] receives the mean over the slice's grains of their
 * time-origin-averaged MSD (NaN where a slice is empty); count[k] the grain count. */
enum dl_status dl_msd_slices(const double *xs, const double *h, long n, long T, double h0,
                             double dh, long nslices, double *msd, long *count,
                             struct dl_error *err);

/* Fit MSD = 2·D·τ + c over tmin <= τ <= tmax (unweighted least squares). */
struct dl_diffusion {
  double D, D_err;   /* D = slope/2 and its standard error (scatter about the line) */
  double c, c_err;   /* intercept: the cage plateau when there is one               */
  long npts;
};
enum dl_status dl_msd_diffusion(const double *tau, const double *msd, long n, double tmin,
                                double tmax, struct dl_diffusion *out, struct dl_error *err);

/* ======================================================================= P(Δx) (pdf.c) */

struct dl_pdf_stats {
  long n;            /* samples                                                    */
  double mean, sd;   /* σ = sample standard deviation                              */
  double kurtosis;   /* m4/σ⁴ (3 for a Gaussian, 6 for a Laplace/exponential law)  */
  double l1_gauss;   /* ∫|σP(u) − g(u)| du over the histogram range                */
  double l1_expo;    /* ∫|σP(u) − e(u)| du                                         */
  long outside;      /* samples with |u| > umax (counted in n, not in a bin)       */
  /* standard errors from dl_pdf_bootstrap (NaN until it has run)                      */
  double l1_gauss_err, l1_expo_err;
  double l1_diff_err;  /* of l1_gauss − l1_expo, the statistic the shape call uses     */
  double kurtosis_err;
  long nboot;          /* bootstrap replicates behind the errors (0: none)           */
};

/* The shape of σP(u) as the tools call it (docs/analysis.md §4). */
enum dl_pdf_shape {
  DL_PDF_UNDECIDED = 0, /* neither distance smaller by the margin, or no error known   */
  DL_PDF_GAUSSIAN,      /* l1_gauss smaller by the margin, and itself < max_dist       */
  DL_PDF_EXPONENTIAL,   /* l1_expo likewise                                            */
  DL_PDF_NEITHER        /* one wins by the margin but is still >= max_dist from it     */
};
const char *dl_pdf_shape_str(enum dl_pdf_shape s);
/* Margin of the shape call: the winning distance must be smaller than the other by more
 * than DL_PDF_MARGIN_SE standard errors of their difference. */
#define DL_PDF_MARGIN_SE 2.0
/* L1 distance between the two unit-variance references over the histogram's bins
 * (0.276 for 60 bins over [−6, 6]); the tools' max_dist is half of it: a histogram
 * farther than that from its nearer reference is not called that reference's shape. */
double dl_pdf_ref_distance(long nbins, double umax);
/* The call from st's distances and l1_diff_err: UNDECIDED when |l1_gauss − l1_expo| <=
 * margin_se·l1_diff_err or that error is not finite; else the nearer reference, or
 * NEITHER when its distance is >= max_dist. */
enum dl_pdf_shape dl_pdf_shape_call(const struct dl_pdf_stats *st, double margin_se, double max_dist);
/* Standard errors of st's kurtosis and distances by a moving-block bootstrap: the n
 * samples form ngroups consecutive groups (group g: indices start[g] … start[g+1] − 1,
 * start[ngroups] = n; the tools group by frame, so that the samples of one frame pair,
 * and of `block` consecutive frames, which are correlated, are drawn together); each of
 * nboot replicates draws ceil(ngroups/block) runs of `block` consecutive groups with
 * replacement and recomputes σ, the histogram, both distances and the kurtosis. start
 * NULL: every sample its own group (independent samples). Deterministic for a seed
 * (mt19937). Fills the *_err fields and nboot of st (the other fields are left as
 * dl_pdf_scaled set them). nboot >= 2, 1 <= block <= ngroups. */
enum dl_status dl_pdf_bootstrap(const double *dx, long n, const long *start, long ngroups,
                                long block, long nboot, unsigned long seed, long nbins,
                                double umax, struct dl_pdf_stats *st, struct dl_error *err);

/* Reference densities of unit variance: Gaussian and two-sided exponential (Laplace). */
double dl_pdf_gauss(double u);
double dl_pdf_expo(double u);

/* σ·P(Δx/σ): histogram of u = (dx − mean)/σ over [−umax, umax] in nbins bins (gsl_histogram),
 * normalised as a density in u (so it is comparable with dl_pdf_gauss/expo). u, p:
 * [nbins] bin centres and densities. n >= 4, sd > 0. */
enum dl_status dl_pdf_scaled(const double *dx, long n, long nbins, double umax, double *u,
                             double *p, struct dl_pdf_stats *st, struct dl_error *err);


/* ================================================================ hot spots (hotspots.c) */

/* Fig. 5: grain i is hot when |p1_i − p0_i| > factor · mean_j |p1_j − p0_j| (p0, p1 the
 * positions at the start and end of a window of frames). hot [n] receives 0/1, disp [n]
 * (may be NULL) the displacements. */
enum dl_status dl_hotspots_detect(const double *p0, const double *p1, long n, double factor,
                                  unsigned char *hot, double *disp, long *nhot,
                                  double *mean_disp, struct dl_error *err);

struct dl_cluster_stats {
  long nhot;
  double nn_hot;          /* mean nearest-neighbour distance among the hot grains     */
  double nn_random;       /* same for nhot grains drawn at random among all n (mean)  */
  double nn_random_sd;    /* its standard deviation over the random draws             */
  double ratio;           /* nn_hot / nn_random: < 1 clustered, ≈ 1 random            */
  double z;               /* (nn_hot − nn_random) / nn_random_sd                      */
  long largest;           /* largest connected cluster of hot grains (link < contact) */
  double largest_fraction;/* largest / nhot                                           */
};

/* The same with some grains set apart (exclude[i] != 0, e.g. rattlers; exclude NULL: none):
 * the mean runs over the other grains only and an excluded grain is never hot; its
 * displacement is still written to disp, so the caller can show the excluded grains that
 * moved more than factor × mean separately. With fewer than 2 grains left the mean runs
 * over all grains (and excluded grains still are not hot). */
enum dl_status dl_hotspots_detect_masked(const double *p0, const double *p1, long n, double factor,
                                         const unsigned char *exclude, unsigned char *hot,
                                         double *disp, long *nhot, double *mean_disp,
                                         struct dl_error *err);

/* Clustering of the hot grains (needs nhot >= 2): nearest-neighbour ratio against
 * nsamples random draws (GSL mt19937, seed), and the largest cluster with links between
 * hot grains closer than contact (centre distance). */
enum dl_status dl_hotspots_cluster(const double *pos, long n, const unsigned char *hot,
                                   double contact, long nsamples, unsigned long seed,
                                   struct dl_cluster_stats *out, struct dl_error *err);

/* ================================================================ rattlers (rattlers.c) */

/* Contacts of each grain at one frame, from positions [n][2] and rest radii (exact at
 * phase 0, where radii are at rest): pairs with r_i + r_j − |x_j − x_i| > 0, plus the
 * floor y = 0 and, if width > 0, the side walls x = 0 and x = width. O(n) (cell grid). */
enum dl_status dl_contacts_count(const double *pos, const double *radius, long n, double width,
                                 int *ncontacts, struct dl_error *err);

/* The rattler rule (docs/analysis.md): at most this many contacts (grains and walls). */
#define DL_RATTLER_MAX_CONTACTS 1
/* rattler[i] = ncontacts[i] <= DL_RATTLER_MAX_CONTACTS; returns the number of rattlers. */
long dl_rattlers_mark(const int *ncontacts, long n, unsigned char *rattler);

/* The full rule: rattler[i] = candidate[i] (e.g. <= 1 contact) and disp[i] > factor × the
 * mean disp of its neighbours, the grains j with centre distance < r_i + r_j + shell at
 * pos (a candidate without neighbours is a rattler). disp is any per-grain mobility (the
 * displacement over a window, the path length over a series). Well above ΔT_c the top of
 * a column is fluidised at phase 0: many grains there have <= 1 contact yet move with
 * their neighbours, and they are not rattlers. */
enum dl_status dl_rattlers_outliers(const double *pos, const double *radius, long n,
                                    const double *disp, double factor, double shell,
                                    const unsigned char *candidate, unsigned char *rattler,
                                    struct dl_error *err);
/* Defaults of the tools: the hot-spot factor and half a diameter of shell. */
#define DL_RATTLER_FACTOR 5.0
#define DL_RATTLER_SHELL 0.5


/* ================================================================ coarse graining (cg.c) */

/* Continuum fields of one frame by Gaussian coarse graining (docs/analysis.md, "Coarse-
 * grained fields"): kernel φ(r) = exp(−|r|²/2w²)/(2πw²), w its standard deviation. Maps are
 * fields at points (x, y); profiles are the maps integrated across the container and
 * divided by its width L (width averages), computed exactly with the 1-D kernel. Stress
 * convention of the series: compression > 0. */
#define DL_CG_FLOOR (-1)
#define DL_CG_LEFT (-2)
#define DL_CG_RIGHT (-3)
struct dl_cg_contact {
  long i, j;      /* grain i and grain j, or a wall: j = DL_CG_FLOOR, DL_CG_LEFT, DL_CG_RIGHT   */
  double fx, fy;  /* force on i by j (or the wall)                                            */
  double cx, cy;  /* contact point (used for walls: the segment runs from it to the centre)   */
};
struct dl_cg_frame {
  long n;
  double width;                       /* container width L                                 */
  const double *pos;                  /* [n][2] centres                                    */
  const double *mass;                 /* [n]                                               */
  const double *area;                 /* [n] π r² (r the radius of the frame)               */
  const double *disp;                 /* [n][2] displacement since a reference, or NULL    */
  const struct dl_cg_contact *contacts;
  long ncontacts;
};
/* Fields at npoints points; each array [npoints] (one allocation). */
struct dl_cg_fields {
  long npoints;
  double *rho;              /* mass density Σ m φ                                          */
  double *phi;              /* packing fraction Σ π r² φ                                   */
  double *ux, *uy;          /* mass-weighted displacement Σ m Δr φ / ρ (NaN without disp)  */
  double *sxx, *sxy, *syx, *syy; /* contact stress σ_ab = Σ f_a Δ_b ∫φ (a: force, b: branch) */
  double *tfx, *tfy;        /* force density of the floor Σ f φ(r − c)                     */
  double *twx, *twy;        /* force density of the side walls (their friction: twy)       */
  double *divx, *divy;      /* divergence over the branch index ∂_b σ_ab, exact: Σ f_a (φ(r −
                               P) − φ(r − Q)); in a profile, dσ_xy/dy and dσ_yy/dy          */
};
struct dl_cg_grid1 { double y0, dy; long ny; };                 /* y_k = y0 + k dy         */
struct dl_cg_grid2 { double x0, dx, y0, dy; long nx, ny; };     /* point (i, j): j*nx + i  */

enum dl_status dl_cg_fields_alloc(struct dl_cg_fields *f, long npoints, struct dl_error *err);
void dl_cg_fields_zero(struct dl_cg_fields *f, long npoints);
void dl_cg_fields_free(struct dl_cg_fields *f);
/* Checks a frame: grains, contacts' ends within 0..n−1 or walls, w > 0, L > 0. */
enum dl_status dl_cg_check(const struct dl_cg_frame *fr, double w, struct dl_error *err);
/* Width-averaged profiles on gr (out allocated for gr->ny points). */
enum dl_status dl_cg_profile(const struct dl_cg_frame *fr, double w, const struct dl_cg_grid1 *gr,
                             struct dl_cg_fields *out, struct dl_error *err);
/* Maps on g (out allocated for nx·ny points). */
enum dl_status dl_cg_map(const struct dl_cg_frame *fr, double w, const struct dl_cg_grid2 *g,
                         struct dl_cg_fields *out, struct dl_error *err);
/* Density, packing fraction and contact stress at npts points xy [npts][2] (out allocated
 * for npts; displacement, wall and divergence fields left 0): O(grains + contacts) per
 * point, for a few points at many kernel widths (the width scan). */
enum dl_status dl_cg_points(const struct dl_cg_frame *fr, double w, const double *xy, long npts,
                            struct dl_cg_fields *out, struct dl_error *err);
/* The vertical momentum balance at point q of a map or a profile: ∂_b σ_yb + ρ g − t_y
 * (floor and walls), which is −Σ m_i a_i,y φ(r − r_i): zero for grains at rest, whatever
 * the packing; what is left is the grains' inertia (and any force missing from the
 * contact list). *scale (if not NULL): |∂_b σ_yb| + |ρ g| + |t_y|. */
double dl_cg_balance(const struct dl_cg_fields *f, double gravity, long q, double *scale);
/* The plateau of a width scan: widths w[0..n−1] (increasing), sens[k] the field's relative
 * change from w[k] to w[k+1] per unit of ln w; the longest run of steps with sens below
 * threshold spans widths w[*lo] .. w[*hi] (both −1: no plateau). */
enum dl_status dl_cg_width_plateau(const double *w, const double *sens, long n, double threshold, long *lo,
                                   long *hi, struct dl_error *err);

#ifdef __cplusplus
}
#endif

#endif
