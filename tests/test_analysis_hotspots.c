/* test_analysis_hotspots.c — planted hot grains are found, and the clustering measures
 * tell a planted compact cluster from the same number of grains placed at random. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "dilato/analysis.h"
#include "dl_test.h"

enum { NX = 60, NY = 60, NG = NX * NY, NHOT = 16 };

static double p0[NG][2], p1[NG][2];
static unsigned char hot[NG], planted[NG];

static void make(gsl_rng *r, int clustered) {
  for (int j = 0; j < NY; j++)
    for (int i = 0; i < NX; i++) {
      int g = j * NX + i;
      p0[g][0] = i + 0.5;
      p0[g][1] = j + 0.5;
      p1[g][0] = p0[g][0] + gsl_ran_gaussian(r, 0.01);
      p1[g][1] = p0[g][1] + gsl_ran_gaussian(r, 0.01);
      planted[g] = 0;
    }
  int k = 0;
  while (k < NHOT) {
    int g = clustered ? (30 + k / 4) * NX + 20 + k % 4 : (int)gsl_rng_uniform_int(r, NG);
    if (planted[g]) continue;
    planted[g] = 1;
    p1[g][0] += 0.8;
    p1[g][1] += 0.6;
    k++;
  }
}

int main(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 5UL);
  struct dl_error err = {0};
  struct dl_cluster_stats cs, rs;
  long nhot;
  double mean, disp[NG];

  make(r, 1);
  DL_CHECK(dl_hotspots_detect(&p0[0][0], &p1[0][0], NG, 5.0, hot, disp, &nhot, &mean, &err) == DL_OK);
  DL_CHECK(nhot == NHOT);
  DL_CHECK(memcmp(hot, planted, NG) == 0);
  DL_CHECK_NEAR(disp[30 * NX + 20], 1.0, 0.05);
  DL_CHECK(dl_hotspots_cluster(&p0[0][0], NG, hot, 1.2, 50, 1UL, &cs, &err) == DL_OK);
  DL_CHECK_NEAR(cs.nn_hot, 1.0, 1e-12); /* a 4×4 block of the unit lattice */
  DL_CHECK_MSG(cs.ratio < 0.3, "cluster ratio %.3f", cs.ratio);
  DL_CHECK(cs.z < -5);
  DL_CHECK(cs.largest == NHOT && cs.largest_fraction == 1.0);
  /* random reference: nn distance of 16 points in a 60×60 square ≈ 0.5·60/4 = 7.5 */
  DL_CHECK_MSG(cs.nn_random > 5 && cs.nn_random < 11, "random nn %.2f", cs.nn_random);

  make(r, 0);
  DL_CHECK(dl_hotspots_detect(&p0[0][0], &p1[0][0], NG, 5.0, hot, NULL, &nhot, &mean, &err) == DL_OK);
  DL_CHECK(nhot == NHOT && memcmp(hot, planted, NG) == 0);
  DL_CHECK(dl_hotspots_cluster(&p0[0][0], NG, hot, 1.2, 50, 1UL, &rs, &err) == DL_OK);
  DL_CHECK_MSG(rs.ratio > 0.6 && rs.ratio < 1.5, "random ratio %.3f", rs.ratio);
  DL_CHECK_MSG(fabs(rs.z) < 3.5, "random z %.2f", rs.z);
  DL_CHECK(rs.largest_fraction < 0.5);
  DL_CHECK(rs.ratio > 3 * cs.ratio);

  memset(hot, 0, NG);
  hot[7] = 1;
  DL_CHECK(dl_hotspots_cluster(&p0[0][0], NG, hot, 1.2, 50, 1UL, &rs, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "1 hot grain");
  DL_CHECK(dl_hotspots_detect(&p0[0][0], &p1[0][0], NG, 0.0, hot, NULL, &nhot, &mean, &err) == DL_ERR_ARG);
  gsl_rng_free(r);
  DL_TEST_MAIN_END();
}
