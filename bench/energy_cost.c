/* energy_cost.c — what the energy budget (output.energy_budget) costs: the cycling phase
 * stepped by dl_sim_advance (budget off) and by dl_sim_energy_advance with the budget on
 * (one step per dl_sim_advance, the powers recomputed after each), side by side in one
 * process, on the same state, rounds alternating, so that the machine's drift of the
 * moment (other processes on the cores) hits both alike; a third sim steps by single
 * calls of dl_sim_advance with the budget off (what the single steps alone cost). Prints
 * each round's times, the median ratios to "off", and checks that the sims end every
 * round on the same state digest.
 *
 * usage: energy_cost PACKING.csv SCENE.cfg [--n N] [--steps K] [--rounds R] [--threads T]
 * The scene is SCENE.cfg with grains.file = the packing's lowest N grains (default all),
 * deposition and relaxation off, cycling from step 0 (as bench/throughput). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/dilato.h"
#include "bench_util.h"


static int make_scene(const char *scene_path, const struct pack *p, long n, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_load(scene_path, sc, &err) != DL_OK) {
    fprintf(stderr, "energy_cost: %s\n", err.msg);
    return -1;
  }
  bench_lowest_grains(p, n, sc);
  sc->cycles = 1000000;
  return 0;
}

static struct dl_sim *start(const struct dl_scene *sc, int threads) {
  struct dl_error err = {0};
  struct dl_sim *s;
  if (dl_sim_create(sc, &s, &err) != DL_OK || dl_sim_advance(s, 2000, &err) != DL_OK) {
    fprintf(stderr, "energy_cost: %s\n", err.msg);
    exit(1);
  }
  dl_sim_set_threads(s, threads);
  return s;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: energy_cost PACKING.csv SCENE.cfg [--n N] [--steps K] [--rounds R] [--threads T]\n");
    return 2;
  }
  long n = 1L << 40, steps = 2000;
  int rounds = 5, threads = 1;
  for (int a = 3; a + 1 < argc; a += 2) {
    if (!strcmp(argv[a], "--n")) n = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--steps")) steps = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--rounds")) rounds = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--threads")) threads = atoi(argv[a + 1]);
    else {
      fprintf(stderr, "energy_cost: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  struct pack p;
  struct dl_scene sc;
  if (read_pack(argv[1], &p) || make_scene(argv[2], &p, n, &sc)) {
    fprintf(stderr, "energy_cost: cannot read %s or %s\n", argv[1], argv[2]);
    return 1;
  }
  struct dl_sim *off = start(&sc, threads), *on = start(&sc, threads), *one = start(&sc, threads);
  dl_sim_energy_start(on, 1);
  printf("# energy_cost %s %s: %ld grains, %ld steps per round, %d threads, %s\n", argv[1], argv[2],
         dl_sim_ngrains(off), steps, threads, dl_version());
  printf("# round  off_s  on_s  on/off  single_steps_s  single/off  same_digest\n");
  double *ratio = malloc((size_t)rounds * sizeof *ratio), toff = 0, ton = 0;
  double *r1 = malloc((size_t)rounds * sizeof *r1);
  int same = 1;
  for (int r = 0; r < rounds; r++) {
    struct dl_error err = {0};
    double t0 = bench_now();
    if (dl_sim_advance(off, steps, &err) != DL_OK) break;
    double t1 = bench_now();
    if (dl_sim_energy_advance(on, steps, &err) != DL_OK) break;
    double t2 = bench_now();
    for (long k = 0; k < steps; k++) /* the single steps alone: budget off, one step a call */
      if (dl_sim_advance(one, 1, &err) != DL_OK) break;
    double t3 = bench_now();
    r1[r] = (t3 - t2) / (t1 - t0);
    const int eq = dl_sim_state_digest(off, 0) == dl_sim_state_digest(on, 0) &&
                   dl_sim_state_digest(off, 0) == dl_sim_state_digest(one, 0);
    same &= eq;
    ratio[r] = (t2 - t1) / (t1 - t0);
    toff += t1 - t0;
    ton += t2 - t1;
    printf("%d\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%s\n", r, t1 - t0, t2 - t1, ratio[r], t3 - t2, r1[r],
           eq ? "yes" : "NO");
  }
  const double med = bench_median(ratio, rounds);
  printf("median single steps/off %.3f\n", bench_median(r1, rounds));
  printf("median on/off %.3f; off %.3g p-steps/s, on %.3g p-steps/s; digests %s\n", med,
         (double)steps * rounds * dl_sim_ngrains(off) / toff, (double)steps * rounds * dl_sim_ngrains(on) / ton,
         same ? "equal" : "DIFFER");
  dl_sim_free(off);
  dl_sim_free(on);
  dl_sim_free(one);
  dl_scene_free(&sc);
  return same ? 0 : 1;
}
