/* effects.c — what each effect of the paper scene costs: throughput of the same settled
 * packing with effects switched off one by one, against the full set.
 *
 * docs/architecture.md: the step is composed from the effects a scene names, once, at set-up, so
 * an effect that is absent costs nothing in the hot loop (no per-contact branch, no
 * history arrays for a frictionless scene). This benchmark shows the saving: the scene is
 * SCENE.cfg (the paper scene) with explicit grains from PACKING.csv (bench/make_packing),
 * deposition off, cycling from step 0, and sc.effects set to
 *   full            every effect of the scene file
 *   no friction     without "friction" (grain–grain tangential spring and its history)
 *   no dilation     without "dilation" (fixed radii)
 *   no wall fric.   without "wall_friction"
 *   no damping      without "normal_damping" (elastic normal law)
 *   all off         gravity (and the deposition drag, idle here) only
 * Each variant is timed REPS times, round robin (variant 1..6, then again), after a
 * warm-up of 2000 steps, on THREADS threads; the table gives the median particle-steps
 * per second, the ratio to the full set, and the contact number z and largest overlap at
 * the end (switching an effect off changes the dynamics, hence z, overlaps and the
 * neighbour-list rebuilds: the ratio is the whole effect of the change, not only the
 * removed arithmetic).
 *
 * usage: effects PACKING.csv SCENE.cfg [--steps K] [--reps R] [--threads T] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
int gethostname(char *name, size_t len);

#include "dilato/dilato.h"
#include "bench_util.h"





/* Scene from SCENE.cfg with the grains of PACKING.csv (id,x,y,r,vx,vy,omega). */
static int load_scene(const char *csv, const char *cfg, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_load(cfg, sc, &err) != DL_OK) {
    fprintf(stderr, "effects: %s\n", err.msg);
    return -1;
  }
  FILE *f = fopen(csv, "r");
  if (!f) {
    perror(csv);
    return -1;
  }
  struct dl_grains_init *g = &sc->init;
  long cap = 8192;
  g->n = 0;
  g->id = malloc((size_t)cap * sizeof *g->id);
  double **col[6] = {&g->x, &g->y, &g->r, &g->vx, &g->vy, &g->omega};
  for (int c = 0; c < 6; c++) *col[c] = malloc((size_t)cap * sizeof(double));
  char line[1024];
  while (fgets(line, sizeof line, f)) {
    long id;
    double v[6];
    if (sscanf(line, "%ld,%lf,%lf,%lf,%lf,%lf,%lf", &id, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) != 7)
      continue; /* header */
    if (g->n == cap) {
      cap *= 2;
      g->id = realloc(g->id, (size_t)cap * sizeof *g->id);
      for (int c = 0; c < 6; c++) *col[c] = realloc(*col[c], (size_t)cap * sizeof(double));
    }
    g->id[g->n] = id;
    for (int c = 0; c < 6; c++) (*col[c])[g->n] = v[c];
    g->n++;
  }
  fclose(f);
  if (g->n == 0) {
    fprintf(stderr, "effects: no grains in %s\n", csv);
    return -1;
  }
  sc->n_grains = g->n;
  sc->deposit = 0;
  sc->relax_steps = 0;
  sc->cycles = 1000000;
  return 0;
}

struct variant {
  const char *name;
  unsigned off; /* effect bits cleared from the full set */
};

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: effects PACKING.csv SCENE.cfg [--steps K] [--reps R] [--threads T]\n");
    return 2;
  }
  long steps = 20000;
  int reps = 3, threads = 1;
  for (int a = 3; a < argc; a++) {
    if (!strcmp(argv[a], "--steps") && a + 1 < argc) steps = atol(argv[++a]);
    else if (!strcmp(argv[a], "--reps") && a + 1 < argc) reps = atoi(argv[++a]);
    else if (!strcmp(argv[a], "--threads") && a + 1 < argc) threads = atoi(argv[++a]);
    else {
      fprintf(stderr, "effects: unknown argument '%s'\n", argv[a]);
      return 2;
    }
  }
  if (steps < 1 || reps < 1 || reps > 64 || threads < 1) {
    fprintf(stderr, "effects: need --steps >= 1, 1 <= --reps <= 64, --threads >= 1\n");
    return 2;
  }
  struct dl_scene sc;
  if (load_scene(argv[1], argv[2], &sc)) return 1;
  const unsigned full = sc.effects;
  const struct variant var[] = {
      {"full", 0},
      {"no friction", DL_EFFECT_FRICTION},
      {"no dilation", DL_EFFECT_DILATION},
      {"no wall friction", DL_EFFECT_WALL_FRICTION},
      {"no damping", DL_EFFECT_NORMAL_DAMPING},
      {"all off", DL_EFFECT_FRICTION | DL_EFFECT_DILATION | DL_EFFECT_WALL_FRICTION |
                      DL_EFFECT_NORMAL_DAMPING},
  };
  enum { NV = sizeof var / sizeof var[0] };
  char host[256] = "?";
  gethostname(host, sizeof host);
  time_t tt = time(NULL);
  char date[64];
  strftime(date, sizeof date, "%Y-%m-%d %H:%M %Z", localtime(&tt));
  printf("# effects: dilato %s (commit %s) on %s, %s; %ld-grain packing %s, scene %s\n",
         dl_version(), dl_git_hash(), host, date, sc.init.n, argv[1], argv[2]);
  printf("# %ld timed steps after 2000 warm-up steps, %d thread(s), median of %d runs "
         "taken round robin\n",
         steps, threads, reps);
  double psps[NV][64], cpus[NV][64], pcpu[NV][64], z[NV] = {0}, ovl[NV] = {0};
  /* per-phase profile: pair-kernel ns per candidate pair, rebuilds, other phases */
  double npair[NV][64], ngrain[NV][64], nreb[NV][64], nkd[NV][64], rebuilds[NV], cand[NV];
  for (int r = 0; r < reps; r++)
    for (int v = 0; v < NV; v++) {
      sc.effects = full & ~var[v].off;
      struct dl_error err = {0};
      struct dl_sim *s;
      if (dl_sim_create(&sc, &s, &err) != DL_OK) {
        fprintf(stderr, "effects: %s: %s\n", var[v].name, err.msg);
        return 1;
      }
      dl_sim_set_threads(s, threads);
      if (dl_sim_advance(s, 2000, &err) != DL_OK) {
        fprintf(stderr, "effects: %s: %s\n", var[v].name, err.msg);
        return 1;
      }
      dl_sim_profile(s, 1);
      double t0 = bench_now(), c0 = bench_cpu_now();
      if (dl_sim_advance(s, steps, &err) != DL_OK) {
        fprintf(stderr, "effects: %s: %s\n", var[v].name, err.msg);
        return 1;
      }
      double t = bench_now() - t0, c = bench_cpu_now() - c0;
      double ps = (double)steps * (double)dl_sim_ngrains(s);
      psps[v][r] = ps / t;
      cpus[v][r] = 100.0 * c / t / threads;
      pcpu[v][r] = ps / c * threads; /* per CPU-second of one thread */
      struct dl_sim_profile pf;
      dl_sim_profile_get(s, &pf);
      npair[v][r] = 1e9 * pf.seconds[DL_PHASE_PAIRS] / ((double)pf.steps * (double)(pf.pairs > 0 ? pf.pairs : 1));
      ngrain[v][r] = 1e9 * pf.seconds[DL_PHASE_GRAINS] / ps;
      nreb[v][r] = 1e9 * pf.seconds[DL_PHASE_NEIGHBOR] / ps;
      nkd[v][r] = 1e9 * pf.seconds[DL_PHASE_KICK_DRIFT] / ps;
      if (r == 0) {
        rebuilds[v] = (double)pf.builds;
        cand[v] = (double)pf.pairs / (double)dl_sim_ngrains(s);
      }
      struct dl_sim_stats st;
      dl_sim_stats(s, &st);
      z[v] = st.coordination;
      ovl[v] = st.max_overlap;
      fprintf(stderr, "effects: rep %d %-16s %.4g p-steps/s (%.1f s, cpu %.0f %%)\n", r + 1,
              var[v].name, psps[v][r], t, cpus[v][r]);
      dl_sim_free(s);
    }
  double med[NV], medc[NV];
  for (int v = 0; v < NV; v++) {
    med[v] = bench_median(psps[v], reps);
    medc[v] = bench_median(pcpu[v], reps);
  }
  printf("%-18s %-12s %-8s %-8s %-14s %-10s %-8s %-8s %s\n", "effects", "p-steps/s", "ratio", "ns/p-st",
         "p-steps/CPU-s", "ratio(CPU)", "cpu%", "z(end)", "max overlap/d (end)");
  for (int v = 0; v < NV; v++) {
    double cm = bench_median(cpus[v], reps);
    printf("%-18s %-12.4g %-8.3f %-8.2f %-14.4g %-10.3f %-8.0f %-8.3f %.3e\n", var[v].name, med[v],
           med[v] / med[0], 1e9 / med[v], medc[v], medc[v] / medc[0], cm, z[v], ovl[v]);
  }
  printf("\n# where it goes (dl_sim_profile, medians): the pair kernel per candidate pair is the\n"
         "# arithmetic an effect adds, free of the changed dynamics (contacts, rebuilds)\n");
  printf("%-18s %-14s %-10s %-12s %-12s %-12s %-10s %s\n", "effects", "pairs ns/cand", "ratio",
         "grains ns/p", "kick ns/p", "rebuild ns/p", "rebuilds", "candidates/grain (end)");
  const double np0 = bench_median(npair[0], reps);
  for (int v = 0; v < NV; v++) {
    const double np = bench_median(npair[v], reps);
    printf("%-18s %-14.3f %-10.3f %-12.3f %-12.3f %-12.3f %-10.0f %.3f\n", var[v].name, np, np0 / np,
           bench_median(ngrain[v], reps), bench_median(nkd[v], reps), bench_median(nreb[v], reps),
           rebuilds[v], cand[v]);
  }
  printf("# ratio = pair-kernel cost per candidate of the full set / of the variant (> 1: the "
         "absent effect's arithmetic is not done); rebuilds in the first repetition's timed segment\n");
  printf("# ratio = median p-steps/s (wall clock) of the variant / that of the full set (> 1: the "
         "absent effect saved time); p-steps/CPU-s and ratio(CPU) = the same per CPU second of the "
         "process (less sensitive to other work on a shared machine); cpu%% = CPU time / wall time "
         "/ threads (< 100: the cores were shared)\n");
  sc.effects = full;
  dl_scene_free(&sc);
  return 0;
}
