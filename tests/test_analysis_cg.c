/* test_analysis_cg.c — coarse-grained fields (src/analysis/cg.c) on frames whose every
 * grain is in exact force balance, so the momentum balance must close to round-off:
 *   - a vertical stack on the floor (profile and map),
 *   - a disk held up by the friction of both side walls (the walls' force density),
 *   - random grains with random pair forces, each grain closed by a wall force (every
 *     component of the 2-D balance, the x one included);
 * the profile is the width average of the map; mass and area integrate to the totals;
 * invalid frames are refused; the width plateau of a hand-made scan. The settled column
 * of a real run: test_cg_column (tests/cg_column.c). */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { NR = 60, NCR = 200 };
static const double G = 9.81;

/* max over q of |balance| on [q0, q1), relative to the largest scale of its terms; the
 * derivative of σ_yy by central differences (a check of the stress itself), and the same
 * residual with the exact divergence (dl_cg_balance) folded in by the larger of the two */
static double profile_residual(const struct dl_cg_fields *f, const struct dl_cg_grid1 *gr, long q0, long q1) {
  double worst = 0, scale = 0;
  for (long q = q0; q < q1; q++) {
    const double dsyy = (f->syy[q + 1] - f->syy[q - 1]) / (2.0 * gr->dy), t = f->tfy[q] + f->twy[q];
    double sc, ra = dl_cg_balance(f, G, q, &sc);
    worst = fmax(worst, fmax(fabs(dsyy + f->rho[q] * G - t), fabs(ra)));
    scale = fmax(scale, sc);
  }
  return worst / scale;
}

/* the map's balance at (x, y), central differences of step h: returns the larger of the
 * x and y residuals relative to their scale */
static double map_residual(const struct dl_cg_frame *fr, double w, double x, double y, double h) {
  struct dl_cg_grid2 g = {x - h, h, y - h, h, 3, 3};
  struct dl_cg_fields f;
  struct dl_error err = {0};
  if (dl_cg_fields_alloc(&f, 9, &err) != DL_OK || dl_cg_map(fr, w, &g, &f, &err) != DL_OK) return INFINITY;
  const long c = 4, e = 5, wst = 3, n = 7, s = 1;
  const double dsyx = (f.syx[e] - f.syx[wst]) / (2 * h), dsyy = (f.syy[n] - f.syy[s]) / (2 * h);
  const double dsxx = (f.sxx[e] - f.sxx[wst]) / (2 * h), dsxy = (f.sxy[n] - f.sxy[s]) / (2 * h);
  const double ty = f.tfy[c] + f.twy[c], tx = f.tfx[c] + f.twx[c];
  const double ry = dsyx + dsyy + f.rho[c] * G - ty, rx = dsxx + dsxy - tx;
  /* the exact divergence agrees with the differences */
  const double ey = fabs(f.divy[c] - dsyx - dsyy), ex = fabs(f.divx[c] - dsxx - dsxy);
  const double sy = fabs(dsyx) + fabs(dsyy) + fabs(f.rho[c] * G) + fabs(ty) + 1e-300;
  const double sx = fabs(dsxx) + fabs(dsxy) + fabs(tx) + 1e-300;
  dl_cg_fields_free(&f);
  return fmax(fmax(fabs(ry) / sy, fabs(rx) / sx), fmax(ey / sy, ex / sx));
}

static double stack_pos[10][2], stack_m[10], stack_a[10];
static struct dl_cg_contact stack_c[10];
static double rpos[NR][2], rm[NR], ra[NR];
static struct dl_cg_contact rc[NCR + NR];

int main(void) {
  struct dl_error err = {0};

  /* ---- a stack of 10 disks (r = 0.5, m = 1) on the floor at x = 2 of a box 4 wide */
  const int K = 10;
  for (int k = 0; k < K; k++) {
    stack_pos[k][0] = 2.0;
    stack_pos[k][1] = 0.5 + k;
    stack_m[k] = 1.0;
    stack_a[k] = M_PI * 0.25;
  }
  stack_c[0] = (struct dl_cg_contact){0, DL_CG_FLOOR, 0.0, K * G, 2.0, 0.0};
  for (int k = 0; k + 1 < K; k++) /* on k+1 by k: the weight of the disks k+1 .. K−1 */
    stack_c[k + 1] = (struct dl_cg_contact){k + 1, k, 0.0, (K - k - 1) * G, 0, 0};
  struct dl_cg_frame st = {K, 4.0, &stack_pos[0][0], stack_m, stack_a, NULL, stack_c, K};
  const double w = 0.7;
  struct dl_cg_grid1 gr = {-5.0, 0.01, 2001};
  struct dl_cg_fields f;
  DL_CHECK(dl_cg_fields_alloc(&f, gr.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_profile(&st, w, &gr, &f, &err) == DL_OK);
  double worst = profile_residual(&f, &gr, 1, gr.ny - 1);
  DL_CHECK_MSG(worst < 1e-4, "stack: the profile's balance is off by %.3g of its scale", worst);
  /* the stress at mid-stack: the weight above y = 5 (5 disks) spread over the width 4 */
  DL_CHECK_REL(f.syy[1000], 5 * G / 4.0, 0.02);
  /* totals: ∫ρ L dy = Σ m, ∫φ L dy = Σ π r² */
  double mt = 0, at = 0;
  for (long q = 0; q < gr.ny; q++) {
    mt += f.rho[q] * 4.0 * gr.dy;
    at += f.phi[q] * 4.0 * gr.dy;
  }
  DL_CHECK_REL(mt, (double)K, 1e-10);
  DL_CHECK_REL(at, K * M_PI * 0.25, 1e-10);
  DL_CHECK(isnan(f.ux[1000])); /* no displacement given */
  /* the map of the stack closes too, at points on and off the axis, at the floor */
  double mw = 0;
  const double pts[][2] = {{2.0, 5.0}, {2.3, 3.2}, {1.4, 7.7}, {2.0, 0.1}, {2.6, -0.2}};
  for (int p = 0; p < 5; p++) mw = fmax(mw, map_residual(&st, w, pts[p][0], pts[p][1], 1e-4));
  DL_CHECK_MSG(mw < 1e-5, "stack: the map's balance is off by %.3g", mw);
  dl_cg_fields_free(&f);

  /* ---- one disk in a box 1 wide held by the friction of both walls */
  double dpos[2] = {0.5, 3.0}, dm = 1.0, da = M_PI * 0.25;
  struct dl_cg_contact dc[2] = {{0, DL_CG_LEFT, 40.0, 0.5 * G, 0.0, 3.0}, {0, DL_CG_RIGHT, -40.0, 0.5 * G, 1.0, 3.0}};
  struct dl_cg_frame df = {1, 1.0, dpos, &dm, &da, NULL, dc, 2};
  DL_CHECK(dl_cg_fields_alloc(&f, gr.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_profile(&df, w, &gr, &f, &err) == DL_OK);
  worst = profile_residual(&f, &gr, 1, gr.ny - 1);
  DL_CHECK_MSG(worst < 1e-6, "walls: the profile's balance is off by %.3g", worst);
  DL_CHECK_REL(f.twy[800], f.rho[800] * G, 1e-9); /* the walls carry the whole weight */
  DL_CHECK_NEAR(f.syy[800], 0.0, 1e-12);          /* no vertical branch: no σ_yy */
  DL_CHECK(f.sxx[800] > 0);                       /* the walls squeeze it: compression */
  dl_cg_fields_free(&f);

  /* ---- random grains, random pair forces, each grain closed by a wall force */
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 7UL);
  const double L = 6.0;
  for (int i = 0; i < NR; i++) {
    rpos[i][0] = 0.5 + (L - 1.0) * gsl_rng_uniform(r);
    rpos[i][1] = 0.5 + 12.0 * gsl_rng_uniform(r);
    rm[i] = 0.5 + gsl_rng_uniform(r);
    ra[i] = M_PI * rm[i] / 4.0;
  }
  double fsum[NR][2] = {{0}};
  long nc = 0;
  while (nc < NCR) {
    long i = (long)gsl_rng_uniform_int(r, NR), j = (long)gsl_rng_uniform_int(r, NR);
    double dx = rpos[i][0] - rpos[j][0], dy = rpos[i][1] - rpos[j][1];
    if (i == j || dx * dx + dy * dy > 4.0) continue;
    double fx = 10 * (gsl_rng_uniform(r) - 0.5), fy = 10 * (gsl_rng_uniform(r) - 0.5);
    rc[nc++] = (struct dl_cg_contact){i, j, fx, fy, 0, 0};
    fsum[i][0] += fx;
    fsum[i][1] += fy;
    fsum[j][0] -= fx;
    fsum[j][1] -= fy;
  }
  for (int i = 0; i < NR; i++) { /* the wall force that leaves grain i at rest */
    int wall = i % 3 == 0 ? DL_CG_FLOOR : i % 3 == 1 ? DL_CG_LEFT : DL_CG_RIGHT;
    double cx = wall == DL_CG_LEFT ? 0.0 : wall == DL_CG_RIGHT ? L : rpos[i][0];
    double cy = wall == DL_CG_FLOOR ? 0.0 : rpos[i][1];
    rc[nc++] = (struct dl_cg_contact){i, wall, -fsum[i][0], -fsum[i][1] + rm[i] * G, cx, cy};
  }
  struct dl_cg_frame rf = {NR, L, &rpos[0][0], rm, ra, NULL, rc, nc};
  mw = 0;
  for (int p = 0; p < 40; p++)
    mw = fmax(mw, map_residual(&rf, 0.6, -1.0 + (L + 2.0) * gsl_rng_uniform(r), -1.0 + 15.0 * gsl_rng_uniform(r),
                               1e-4));
  DL_CHECK_MSG(mw < 1e-5, "random: the map's balance is off by %.3g", mw);
  DL_CHECK(dl_cg_fields_alloc(&f, gr.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_profile(&rf, 0.6, &gr, &f, &err) == DL_OK);
  worst = profile_residual(&f, &gr, 1, gr.ny - 1);
  DL_CHECK_MSG(worst < 1e-4, "random: the profile's balance is off by %.3g", worst);
  /* a wrong sign anywhere breaks it: flip one wall force */
  rc[nc - 1].fy = -rc[nc - 1].fy;
  struct dl_cg_fields f2;
  DL_CHECK(dl_cg_fields_alloc(&f2, gr.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_profile(&rf, 0.6, &gr, &f2, &err) == DL_OK);
  DL_CHECK(profile_residual(&f2, &gr, 1, gr.ny - 1) > 1e-2);
  rc[nc - 1].fy = -rc[nc - 1].fy;
  dl_cg_fields_free(&f2);

  /* the profile is the width average of the map (trapezoid across x, far past the box) */
  struct dl_cg_grid2 g2 = {-6.0, 0.1, 2.0, 1.5, 181, 6};
  struct dl_cg_fields m;
  DL_CHECK(dl_cg_fields_alloc(&m, g2.nx * g2.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_map(&rf, 0.6, &g2, &m, &err) == DL_OK);
  double dev = 0;
  for (long j = 0; j < g2.ny; j++) {
    double s[3] = {0, 0, 0};
    for (long i = 0; i < g2.nx; i++) {
      long q = j * g2.nx + i;
      s[0] += m.rho[q] * g2.dx / L;
      s[1] += m.syy[q] * g2.dx / L;
      s[2] += m.sxy[q] * g2.dx / L;
    }
    long q1 = (long)lround((g2.y0 + j * g2.dy - gr.y0) / gr.dy);
    dev = fmax(dev, fabs(s[0] - f.rho[q1]) / (fabs(f.rho[q1]) + 1e-3));
    dev = fmax(dev, fabs(s[1] - f.syy[q1]) / (fabs(f.syy[q1]) + 1e-3));
    dev = fmax(dev, fabs(s[2] - f.sxy[q1]) / (fabs(f.sxy[q1]) + 1e-3));
  }
  DL_CHECK_MSG(dev < 1e-8, "the profile differs from the map's width average by %.3g", dev);
  dl_cg_fields_free(&m);
  dl_cg_fields_free(&f);

  /* displacement: a uniform shift is reproduced wherever there is mass */
  double disp[NR][2];
  for (int i = 0; i < NR; i++) disp[i][0] = 0.25, disp[i][1] = -0.125;
  rf.disp = &disp[0][0];
  DL_CHECK(dl_cg_fields_alloc(&f, gr.ny, &err) == DL_OK);
  DL_CHECK(dl_cg_profile(&rf, 0.6, &gr, &f, &err) == DL_OK);
  DL_CHECK_NEAR(f.ux[1100], 0.25, 1e-12);
  DL_CHECK_NEAR(f.uy[1100], -0.125, 1e-12);
  dl_cg_fields_free(&f);

  /* refusals */
  rc[0].j = NR + 5;
  DL_CHECK(dl_cg_check(&rf, 0.6, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "contact 0");
  rc[0].j = rc[0].i;
  DL_CHECK(dl_cg_check(&rf, 0.6, &err) == DL_ERR_ARG);
  DL_CHECK(dl_cg_check(&st, 0.0, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "kernel width");

  /* plateau: sensitivities 0.5 0.2 0.03 0.02 0.04 0.3 0.01 → widths 2 .. 5 */
  double ws[8] = {0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4, 12.8}, sens[7] = {0.5, 0.2, 0.03, 0.02, 0.04, 0.3, 0.01};
  long lo, hi;
  DL_CHECK(dl_cg_width_plateau(ws, sens, 8, 0.05, &lo, &hi, &err) == DL_OK);
  DL_CHECK(lo == 2 && hi == 5);
  double none[3] = {0.5, 0.6, 0.7};
  DL_CHECK(dl_cg_width_plateau(ws, none, 4, 0.05, &lo, &hi, &err) == DL_OK);
  DL_CHECK(lo == -1 && hi == -1);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
