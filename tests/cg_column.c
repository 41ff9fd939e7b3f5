/* cg_column.c — the coarse-grained fields of a settled column written by `dilato run`
 * with output.contacts = true (tests/cg_column.sh makes it): usage cg_column SERIES.h5.
 *
 *  1. the vertical momentum balance dσ_yy/dy + ρ g − t_y = 0 closes over the column (3 W
 *     from the floor up to 3 W under its top) at every kernel width, walls' friction
 *     included, with dσ_yy/dy by differences of the stress (step W/40) and as the exact
 *     divergence; without the side walls' term it does not (the wall carries weight);
 *  2. the coarse-grained σ_yy tends to the series' slice profile (the Love–Weber sum per
 *     slice of height 1, assigned by grain centre) smoothed by the same kernel as the
 *     kernel widens: their relative rms difference falls with W and is small at W = 4;
 *  3. the packing fraction's width average in the bulk is the series' bulk φ to a few %.
 * Prints one line per width; exit 0 when every check holds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dilato/analysis.h"
#include "dilato/series.h"

static int fails = 0;
#define CHECK(c, ...)                                                                                          \
  do {                                                                                                         \
    if (!(c)) {                                                                                                \
      fprintf(stderr, "cg_column: check failed: " __VA_ARGS__);                                                \
      fputc('\n', stderr);                                                                                     \
      fails++;                                                                                                 \
    }                                                                                                          \
  } while (0)

static double Phi(double z) { return 0.5 * erfc(-z / M_SQRT2); }

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: cg_column SERIES.h5\n");
    return 2;
  }
  struct dl_error err = {0};
  struct dl_series *s;
  if (dl_series_open(argv[1], &s, &err) != DL_OK) {
    fprintf(stderr, "cg_column: %s\n", err.msg);
    return 1;
  }
  if (!dl_series_has_contacts(s)) {
    fprintf(stderr, "cg_column: %s has no contact network\n", argv[1]);
    return 1;
  }
  const struct dl_series_params *p = dl_series_get_params(s);
  const long n = dl_series_ngrains(s), F = dl_series_nframes(s), f = F - 1, ns = p->nslices;
  const double *r0 = dl_series_radii(s);
  double *pos = malloc((size_t)n * 2 * sizeof *pos), *m = malloc((size_t)n * sizeof *m);
  double *a = malloc((size_t)n * sizeof *a), *syy = malloc((size_t)(ns > 0 ? ns : 1) * sizeof *syy);
  double *H = malloc((size_t)F * sizeof *H), *phi = malloc((size_t)F * sizeof *phi);
  struct dl_series_contact *sc;
  long nc;
  if (dl_series_read_positions(s, f, pos, &err) != DL_OK || dl_series_read_contacts(s, f, &sc, &nc, &err) != DL_OK ||
      dl_series_read_profile(s, "stress_yy", f, syy, &err) != DL_OK ||
      dl_series_read_scalar(s, "height", H, &err) != DL_OK || dl_series_read_scalar(s, "phi", phi, &err) != DL_OK) {
    fprintf(stderr, "cg_column: %s\n", err.msg);
    return 1;
  }
  struct dl_cg_contact *c = malloc((size_t)(nc ? nc : 1) * sizeof *c);
  for (long k = 0; k < nc; k++) c[k] = (struct dl_cg_contact){sc[k].i, sc[k].j, sc[k].fx, sc[k].fy, sc[k].cx, sc[k].cy};
  for (long i = 0; i < n; i++) { /* ΔT = 0: the rest radii are the radii */
    m[i] = p->density * M_PI * r0[i] * r0[i];
    a[i] = M_PI * r0[i] * r0[i];
  }
  struct dl_cg_frame fr = {n, p->width, pos, m, a, NULL, c, nc};
  const double Hf = H[f], ws[4] = {0.5, 1.0, 2.0, 4.0};
  double rms[4];
  printf("cg_column: %ld grains, %ld contacts, H = %.3f d, %ld slices of %g d\n", n, nc, Hf, ns, p->slice_height);
  for (int k = 0; k < 4; k++) {
    const double w = ws[k];
    struct dl_cg_grid1 g = {-4 * w, w / 40, (long)ceil((Hf + 8 * w) / (w / 40)) + 1};
    struct dl_cg_fields cf;
    if (dl_cg_fields_alloc(&cf, g.ny, &err) != DL_OK || dl_cg_profile(&fr, w, &g, &cf, &err) != DL_OK) {
      fprintf(stderr, "cg_column: %s\n", err.msg);
      return 1;
    }
    /* 1. the balance, with and without the side walls' force density */
    double worst = 0, worst_exact = 0, worst_nowall = 0, rg = 0, d2 = 0, s2 = 0, phib = 0;
    long nb = 0, nphi = 0;
    for (long q = 1; q < g.ny - 1; q++) {
      const double y = g.y0 + q * g.dy;
      if (y < 3 * w || y > Hf - 3 * w) continue;
      const double dsyy = (cf.syy[q + 1] - cf.syy[q - 1]) / (2 * g.dy);
      const double b = dsyy + cf.rho[q] * p->gravity - cf.tfy[q] - cf.twy[q];
      worst = fmax(worst, fabs(b));
      worst_exact = fmax(worst_exact, fabs(dl_cg_balance(&cf, p->gravity, q, NULL)));
      worst_nowall = fmax(worst_nowall, fabs(b + cf.twy[q]));
      rg = fmax(rg, cf.rho[q] * p->gravity);
      /* 2. the slice profile smoothed by the same kernel */
      if (y > 5 && y < Hf - 5) {
        double sm = 0;
        for (long j = 0; j < ns; j++) {
          const double e0 = j * p->slice_height, e1 = e0 + p->slice_height;
          sm += syy[j] * (Phi((y - e0) / w) - Phi((y - e1) / w));
        }
        d2 += (cf.syy[q] - sm) * (cf.syy[q] - sm);
        s2 += sm * sm;
        nb++;
      }
      if (y > 0.25 * Hf && y < 0.75 * Hf) phib += cf.phi[q], nphi++;
    }
    rms[k] = nb ? sqrt(d2 / s2) : NAN;
    phib /= (double)nphi;
    printf("  W = %.2f d: balance residual %.3g of max rho g by differences, %.3g exact (without the walls' "
           "friction: %.3g); slice profile smoothed alike differs by %.3g rms; bulk phi %.4f (series %.4f)\n",
           w, worst / rg, worst_exact / rg, worst_nowall / rg, rms[k], phib, phi[f]);
    CHECK(worst < 2e-3 * rg, "W = %g: the balance is off by %.3g of rho g", w, worst / rg);
    CHECK(worst_exact < 1e-3 * rg, "W = %g: the exact balance is off by %.3g of rho g", w, worst_exact / rg);
    CHECK(worst_nowall > 20 * worst, "W = %g: the side walls carry no weight (%.3g vs %.3g)", w, worst_nowall, worst);
    CHECK(fabs(phib - phi[f]) < 0.03 * phi[f], "W = %g: bulk phi %.4f against the series' %.4f", w, phib, phi[f]);
    dl_cg_fields_free(&cf);
  }
  CHECK(rms[3] < rms[0] && rms[2] < rms[0], "the difference to the slice profile does not fall as W widens (%.3g %.3g %.3g %.3g)",
        rms[0], rms[1], rms[2], rms[3]);
  CHECK(rms[3] < 0.03, "at W = 4 the coarse-grained sigma_yy differs from the slice profile by %.3g rms", rms[3]);
  free(pos), free(m), free(a), free(syy), free(H), free(phi), free(sc), free(c);
  dl_series_free(s);
  return fails ? 1 : 0;
}
