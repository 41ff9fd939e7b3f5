/* contacts_cost.c — what the contact network (output.contacts) costs: the run loop
 * (dl_run, into a run folder, series and frames as `dilato run` writes them) stepping
 * the same cycles with the option off and on, side by side in one process, rounds
 * alternating, so that the machine's drift of the moment hits both alike. Prints each
 * round's times and series sizes, the median ratio on/off, the bytes each contact adds
 * to the series (size on − size off over the contacts stored) and the contacts of the
 * first frame (the packing as given: settled). The difference of two whole runs is noisy
 * on a shared machine, so what one frame costs is also measured directly on the first
 * frame's state: taking the network (dl__sim_contacts) and appending the frame to a
 * series with and without it (medians of 7), against a cycle of the paper (75000 steps
 * at the rate measured with the option off). Checks that both runs end on one state
 * digest.
 *
 * usage: contacts_cost PACKING.csv SCENE.cfg [--n N] [--cycles C] [--spc S] [--rounds R]
 *                      [--threads T] [--dir DIR]
 * The scene is SCENE.cfg with grains from the packing's lowest N grains (default all),
 * deposition and relaxation off, cycling from step 0 with S steps per cycle (default
 * 2000: the frames, one per cycle, are 37 times as frequent as the paper's, so that their
 * cost shows), C cycles (default 4), output.contacts off/on, no checkpoints. Runs go to
 * DIR/off and DIR/on (default /tmp/dl_contacts_cost), removed before each round. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bench_util.h"
#include "contacts.h"
#include "dilato/dilato.h"
#include "dilato/run.h"
#include "dilato/series.h"

static int make_scene(const char *scene_path, const struct pack *p, long n, long spc, struct dl_scene *sc) {
  struct dl_error err = {0};
  if (dl_scene_load(scene_path, sc, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s\n", err.msg);
    return -1;
  }
  bench_lowest_grains(p, n, sc);
  sc->steps_per_cycle = spc;
  sc->cycles = 1000000;
  sc->snapshot_every = 1;
  sc->snapshot_subframes = 0;
  sc->checkpoint_every = 0;
  sc->checkpoint_minutes = 0;
  sc->report_seconds = 1e9;
  return 0;
}

static long long file_size(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 ? (long long)sb.st_size : -1;
}

/* One run of `steps` steps into dir; returns its wall time; *digest, *frames. */
static double one_run(const struct dl_scene *sc, const char *dir, int threads, int64_t steps, uint64_t *digest,
                      long *frames) {
  char cmd[4200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) exit(1);
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = threads;
  struct dl_run *R = NULL;
  struct dl_error err = {0};
  if (dl_run_open(sc, dir, &o, &R, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s: %s\n", dir, err.msg);
    exit(1);
  }
  const double t0 = bench_now();
  if (dl_run_advance(R, steps, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s: %s\n", dir, err.msg);
    exit(1);
  }
  const double t1 = bench_now();
  *digest = dl_sim_state_digest(dl_run_sim(R), 0);
  if (dl_run_close(R, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s: %s\n", dir, err.msg);
    exit(1);
  }
  char series[4200];
  snprintf(series, sizeof series, "%s/series.h5", dir);
  struct dl_series *s = NULL;
  *frames = dl_series_open(series, &s, &err) == DL_OK ? dl_series_nframes(s) : -1;
  dl_series_free(s);
  return t1 - t0;
}

/* The contacts of every frame of a series and of its first frame. */
static long stored_contacts(const char *series, long *first) {
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  long total = 0;
  if (dl_series_open(series, &s, &err) != DL_OK) return -1;
  for (long f = 0; f < dl_series_nframes(s); f++) {
    struct dl_series_contact *c = NULL;
    long m = 0;
    if (dl_series_read_contacts(s, f, &c, &m, &err) != DL_OK) total = -1;
    else if (total >= 0) total += m;
    if (f == 0) *first = m;
    free(c);
  }
  dl_series_free(s);
  return total;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: contacts_cost PACKING.csv SCENE.cfg [--n N] [--cycles C] [--spc S] [--rounds R] "
                    "[--threads T] [--dir DIR]\n");
    return 2;
  }
  long n = 1L << 40, cycles = 4, spc = 2000;
  int rounds = 3, threads = 1;
  const char *dir = "/tmp/dl_contacts_cost";
  for (int a = 3; a + 1 < argc; a += 2) {
    if (!strcmp(argv[a], "--n")) n = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--cycles")) cycles = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--spc")) spc = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--rounds")) rounds = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--threads")) threads = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--dir")) dir = argv[a + 1];
    else {
      fprintf(stderr, "contacts_cost: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  struct pack p;
  struct dl_scene off, on;
  if (read_pack(argv[1], &p) || make_scene(argv[2], &p, n, spc, &off) || make_scene(argv[2], &p, n, spc, &on)) {
    fprintf(stderr, "contacts_cost: cannot read %s or %s\n", argv[1], argv[2]);
    return 1;
  }
  off.contacts = 0;
  on.contacts = 1;
  char doff[4096], don[4096], soff[4200], son[4200];
  snprintf(doff, sizeof doff, "%s/off", dir);
  snprintf(don, sizeof don, "%s/on", dir);
  snprintf(soff, sizeof soff, "%s/series.h5", doff);
  snprintf(son, sizeof son, "%s/series.h5", don);
  mkdir(dir, 0777);
  const int64_t steps = (int64_t)cycles * spc;
  printf("# contacts_cost %s %s: %ld grains, %ld cycles of %ld steps (a frame per cycle), %d threads, %s (%s)\n",
         argv[1], argv[2], on.init.n, cycles, spc, threads, dl_version(), dl_git_hash());
  printf("# round  off_s  on_s  on/off  frames  size_off_B  size_on_B  contacts  B/contact  same_digest\n");
  double *ratio = malloc((size_t)rounds * sizeof *ratio), *dtf = malloc((size_t)rounds * sizeof *dtf);
  double *bpc = malloc((size_t)rounds * sizeof *bpc), toff = 0.0;
  long frames = 0, ncont = 0, first = 0;
  int same = 1;
  for (int r = 0; r < rounds; r++) {
    uint64_t da, db;
    long fa, fb;
    const double a = one_run(&off, doff, threads, steps, &da, &fa);
    const double b = one_run(&on, don, threads, steps, &db, &fb);
    const long long sa = file_size(soff), sb = file_size(son);
    ncont = stored_contacts(son, &first);
    frames = fb;
    same &= da == db && fa == fb;
    ratio[r] = b / a;
    dtf[r] = (b - a) / (double)fb;
    bpc[r] = ncont > 0 ? (double)(sb - sa) / (double)ncont : NAN;
    toff += a;
    printf("%d\t%.3f\t%.3f\t%.3f\t%ld\t%lld\t%lld\t%ld\t%.1f\t%s\n", r, a, b, ratio[r], fb, sa, sb, ncont, bpc[r],
           da == db ? "yes" : "NO");
  }
  /* one frame directly: the first frame's state (the packing at step 0), its network
   * taken and the frame appended to a series without and with it, 7 times alternating */
  struct dl_sim *sim = NULL;
  struct dl_error err = {0};
  if (dl_sim_create(&on, &sim, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s\n", err.msg);
    return 1;
  }
  enum { K = 7 };
  double tc[K], ta[K], tb[K];
  long m = 0;
  const long ng = dl_sim_ngrains(sim);
  double *pos = malloc(sizeof *pos * 2 * (size_t)ng), *r0 = malloc(sizeof *r0 * (size_t)ng);
  dl_sim_get_positions(sim, pos);
  dl_sim_get_rest_radii(sim, r0);
  struct dl_series_params sp = {.n = ng, .width = on.width, .dt = on.dt, .steps_per_cycle = spc,
                                .amplitude = on.amplitude, .scene_text = ""};
  char pa[4300], pb[4300];
  snprintf(pa, sizeof pa, "%s/append-off.h5", dir);
  snprintf(pb, sizeof pb, "%s/append-on.h5", dir);
  remove(pa);
  remove(pb);
  struct dl_series_writer *wa = NULL, *wb = NULL;
  if (dl_series_create(pa, &sp, r0, 0, &wa, &err) != DL_OK || dl_series_create(pb, &sp, r0, 0, &wb, &err) != DL_OK) {
    fprintf(stderr, "contacts_cost: %s\n", err.msg);
    return 1;
  }
  for (int k = 0; k < K; k++) {
    struct dl_series_contact *c = NULL;
    double t0 = bench_now();
    if (dl__sim_contacts(sim, &c, &m, &err) != DL_OK) return 1;
    tc[k] = bench_now() - t0;
    struct dl_series_obs oa = {.cycle = k}, ob = {.cycle = k, .contacts = c, .ncontacts = m};
    t0 = bench_now();
    if (dl_series_append(wa, k + 1, 0.1 * (k + 1), pos, NULL, &oa, &err) != DL_OK) return 1;
    const double t1 = bench_now();
    if (dl_series_append(wb, k + 1, 0.1 * (k + 1), pos, NULL, &ob, &err) != DL_OK) return 1;
    tb[k] = bench_now() - t1;
    ta[k] = t1 - t0;
    free(c);
  }
  if (dl_series_close(wa, &err) != DL_OK || dl_series_close(wb, &err) != DL_OK) return 1;
  const double rate = (double)steps * rounds * (double)on.init.n / toff; /* p-steps/s, off */
  const double cycle75 = 75000.0 * (double)on.init.n / rate;             /* a paper cycle [s] */
  const double mc = bench_median(tc, K), ma = bench_median(ta, K), mb = bench_median(tb, K);
  const double per_frame = mc + mb - ma;
  printf("contacts: %ld in the first frame (the packing as given), %.0f per frame over the runs; bytes per "
         "contact in the series %.1f (median of the runs; raw %d)\n",
         first, frames > 0 ? (double)ncont / (double)frames : 0.0, bench_median(bpc, rounds), 16 + 16 + 8 + 8 + 16 + 1);
  printf("a frame of the first state: network %.2f ms, append %.2f ms without it, %.2f ms with it (medians of "
         "%d): %.2f ms more per frame\n", 1e3 * mc, 1e3 * ma, 1e3 * mb, K, 1e3 * per_frame);
  printf("runs: median on/off %.3f, (on - off) per frame %.1f ms (median); off %.3g p-steps/s, so a 75000-step "
         "cycle takes %.1f s: one frame a cycle with the network costs %.4f %% of it; digests %s\n",
         bench_median(ratio, rounds), 1e3 * bench_median(dtf, rounds), rate, cycle75, 100.0 * per_frame / cycle75,
         same ? "equal" : "DIFFER");
  free(pos);
  free(r0);
  dl_sim_free(sim);
  dl_scene_free(&off);
  dl_scene_free(&on);
  free(ratio);
  free(dtf);
  free(bpc);
  return same ? 0 : 1;
}
