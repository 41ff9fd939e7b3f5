/* test_analysis_rattlers.c — contacts counted from positions and rest radii (against a
 * brute-force double loop and hand-counted cases), the rattler rule (<= 1 contact), and
 * hot-spot detection that sets a planted rattler apart instead of calling it hot. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { NX = 20, NY = 20, NG = NX * NY, NR = 600 };

static double pos[NG][2], p1[NG][2], rad[NG];
static double rpos[NR][2], rrad[NR];
static int nc[NR], ref[NR];
static unsigned char ratt[NG], hot[NG];

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 3UL);
  struct dl_error err = {0};

  /* random disks in a 20-wide box: the cell grid agrees with the double loop */
  for (int i = 0; i < NR; i++) {
    rrad[i] = 0.4 + 0.2 * gsl_rng_uniform(r);
    rpos[i][0] = 20 * gsl_rng_uniform(r);
    rpos[i][1] = 25 * gsl_rng_uniform(r);
  }
  for (int i = 0; i < NR; i++) {
    ref[i] = (rpos[i][1] < rrad[i]) + (rpos[i][0] < rrad[i]) + (20 - rpos[i][0] < rrad[i]);
    for (int j = 0; j < NR; j++) {
      double dx = rpos[j][0] - rpos[i][0], dy = rpos[j][1] - rpos[i][1];
      if (j != i && sqrt(dx * dx + dy * dy) < rrad[i] + rrad[j]) ref[i]++;
    }
  }
  DL_CHECK(dl_contacts_count(&rpos[0][0], rrad, NR, 20, nc, &err) == DL_OK);
  int same = 1;
  for (int i = 0; i < NR; i++) same &= nc[i] == ref[i];
  DL_CHECK_MSG(same, "cell-grid contacts differ from the double loop");

  /* a square lattice with overlaps 1e-3 d: 4 contacts inside and at the walls, 3 on top */
  for (int j = 0; j < NY; j++)
    for (int i = 0; i < NX; i++) {
      int g = j * NX + i;
      rad[g] = 0.5005;
      pos[g][0] = i + 0.5;
      pos[g][1] = j + 0.5;
    }
  /* plant a rattler: a small grain loose in its cage (0 contacts) */
  const int rg = 10 * NX + 10, hg = 5 * NX + 4;
  rad[rg] = 0.3;
  static int c[NG];
  DL_CHECK(dl_contacts_count(&pos[0][0], rad, NG, NX, c, &err) == DL_OK);
  DL_CHECK(c[0] == 4 && c[NX + 1] == 4 && c[(NY - 1) * NX + 5] == 3 && c[NG - 1] == 3);
  DL_CHECK(c[rg] == 0 && c[rg + 1] == 3 && c[rg - NX] == 3);
  DL_CHECK(dl_rattlers_mark(c, NG, ratt) == 1 && ratt[rg]);
  /* one contact is still a rattler, two are not */
  int one[2], two[2];
  const double a[4] = {3, 5, 3.9, 5}, ra[2] = {0.5, 0.5}; /* a floating overlapping pair */
  const double b[4] = {3, 0.49, 3.95, 0.49};              /* a pair resting on the floor  */
  unsigned char m2[2];
  DL_CHECK(dl_contacts_count(a, ra, 2, 10, one, &err) == DL_OK);
  DL_CHECK(one[0] == 1 && one[1] == 1 && dl_rattlers_mark(one, 2, m2) == 2);
  DL_CHECK(dl_contacts_count(b, ra, 2, 10, two, &err) == DL_OK);
  DL_CHECK(two[0] == 2 && two[1] == 2 && dl_rattlers_mark(two, 2, m2) == 0);

  /* hot spots: every grain jitters by ~0.01 d, the rattler and one caged grain move 0.8 d.
   * Unmasked both are hot; with the rattler set apart only the caged grain is hot and the
   * rattler's displacement is still reported (above factor × the mean of the others) */
  for (int g = 0; g < NG; g++) {
    p1[g][0] = pos[g][0] + gsl_ran_gaussian(r, 0.01);
    p1[g][1] = pos[g][1] + gsl_ran_gaussian(r, 0.01);
  }
  p1[rg][0] += 0.8;
  p1[hg][1] += 0.8;
  long nhot;
  double mean, disp[NG];
  DL_CHECK(dl_hotspots_detect(&pos[0][0], &p1[0][0], NG, 5, hot, NULL, &nhot, &mean, &err) == DL_OK);
  DL_CHECK(nhot == 2 && hot[rg] && hot[hg]);
  double mean_all = mean;
  DL_CHECK(dl_hotspots_detect_masked(&pos[0][0], &p1[0][0], NG, 5, ratt, hot, disp, &nhot, &mean,
                                     &err) == DL_OK);
  DL_CHECK_MSG(nhot == 1 && hot[hg] && !hot[rg], "masked: nhot %ld", nhot);
  DL_CHECK(mean < mean_all && disp[rg] > 5 * mean);
  DL_CHECK_NEAR(disp[rg], 0.8, 0.05);

  /* the full rule: a loose grain that moves 0.8 d among neighbours that move 0.01 d is a
   * rattler; loose grains in a fluidised region, all moving ~0.5 d, are not */
  static unsigned char cand[NG], full[NG];
  for (int g = 0; g < NG; g++) cand[g] = 0;
  cand[rg] = 1;
  DL_CHECK(dl_rattlers_outliers(&pos[0][0], rad, NG, disp, DL_RATTLER_FACTOR, DL_RATTLER_SHELL,
                                cand, full, &err) == DL_OK);
  DL_CHECK(full[rg] == 1);
  long nfull = 0;
  for (int g = 0; g < NG; g++) nfull += full[g];
  DL_CHECK(nfull == 1);
  for (int g = 0; g < NG; g++) {
    int top = g / NX >= 15; /* the top 5 rows: every grain loose and moving */
    cand[g] = (unsigned char)top;
    if (top) disp[g] = 0.4 + 0.2 * gsl_rng_uniform(r);
  }
  cand[rg] = 1;
  DL_CHECK(dl_rattlers_outliers(&pos[0][0], rad, NG, disp, DL_RATTLER_FACTOR, DL_RATTLER_SHELL,
                                cand, full, &err) == DL_OK);
  nfull = 0;
  for (int g = 0; g < NG; g++) nfull += full[g];
  DL_CHECK_MSG(nfull == 1 && full[rg], "fluidised top: %ld rattler(s)", nfull);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
