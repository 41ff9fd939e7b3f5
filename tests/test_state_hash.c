/* test_state_hash.c — what dl_sim_state_digest covers (dilato.h), on the v2 fixture
 * (240 grains in the cycling stage, every effect on, a stress accumulator of 16 slices):
 *   - one ulp (one bit, or one unit) of any one field of every group the checkpoint
 *     stores changes the digest, in both of its modes, and putting it back restores it;
 *   - a checkpoint written and loaded again has the same digest (it covers what the file
 *     holds, nothing a load does not restore);
 *   - runs at 1 and 2 threads, with the force blocks split at random, reach one digest;
 *   - the same state in another memory order: the same DL_DIGEST_ANY_ORDER digest, and
 *     another full digest (the memory order fixes the force summation order);
 *   - dl_sim_state_hash covers exactly what dilato.h says: it sees a change of the
 *     fields it lists and none of those it names as left out. */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dl_test.h"
#include "sim.h"

static struct dl_sim *load_fixture(void) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  char h5[4096];
  snprintf(h5, sizeof h5, "%s/restart/fixtures/v2-cycle.h5", src ? src : "..");
  struct dl_sim *s = NULL;
  struct dl_error err = {0};
  if (dl_checkpoint_load(h5, NULL, &s, NULL, &err) != DL_OK) {
    fprintf(stderr, "test_state_hash: %s\n", err.msg);
    exit(1);
  }
  return s;
}

struct digests {
  uint64_t all, any, hash;
};
static struct digests digests(const struct dl_sim *s) {
  return (struct digests){dl_sim_state_digest(s, 0), dl_sim_state_digest(s, DL_DIGEST_ANY_ORDER),
                          dl_sim_state_hash(s)};
}

/* After a change of field `what`: both digests differ from d0; the state hash differs iff
 * `in_hash` (its documented coverage). */
static void check_changed(const struct dl_sim *s, const struct digests *d0, const char *what,
                          int in_hash) {
  const struct digests d = digests(s);
  DL_CHECK_MSG(d.all != d0->all, "%s: full digest unchanged", what);
  DL_CHECK_MSG(d.any != d0->any, "%s: any-order digest unchanged", what);
  DL_CHECK_MSG((d.hash != d0->hash) == in_hash, "%s: dl_sim_state_hash %s", what,
               in_hash ? "unchanged" : "changed, but dilato.h says it leaves this out");
}
static void check_restored(const struct dl_sim *s, const struct digests *d0, const char *what) {
  const struct digests d = digests(s);
  DL_CHECK_MSG(d.all == d0->all && d.any == d0->any && d.hash == d0->hash,
               "%s: put back, the digests differ", what);
}

static void flip_double(double *v) { *v = nextafter(*v, INFINITY); }
static void add_count(void *v, int is64, int d) {
  if (is64)
    *(int64_t *)v += d;
  else
    *(long *)v += d;
}

static void test_fields(void) {
  struct dl_sim *s = load_fixture();
  DL_CHECK(s->state.n == 240 && s->state.npair > 0 && s->state.acc_nslices == 16);
  const struct digests d0 = digests(s);
  DL_CHECK(d0.all != d0.any);
  const long k = s->state.n / 2, p = s->state.npair / 2; /* a grain and a pair in the middle */

  /* per-grain arrays (memory slot k: the grain id[k]) and the per-pair, per-slice ones */
  struct dl__state *g = &s->state;
  struct {
    const char *name;
    double *v;
    int in_hash;
  } dv[] = {
      {"x", &g->x[k], 1},           {"y", &g->y[k], 1},          {"vx", &g->vx[k], 1},
      {"vy", &g->vy[k], 1},         {"omega", &g->w[k], 1},      {"fx", &g->fx[k], 1},
      {"fy", &g->fy[k], 1},         {"torque", &g->tq[k], 1},    {"r0", &g->r0[k], 1},
      {"mass", &g->m[k], 1},        {"xref", &g->xref[k], 0},    {"yref", &g->yref[k], 0},
      {"zw", &g->zw[3 * k + 1], 1}, {"zeta", &g->zeta[p], 1},    {"acc_sxx", &g->acc_sxx[3], 0},
      {"acc_syy", &g->acc_syy[3], 0}, {"acc_sxy", &g->acc_sxy[3], 0},
      {"s_build", &g->s_build, 0},  {"max_overlap", &g->max_overlap, 0},
  };
  for (size_t q = 0; q < sizeof dv / sizeof dv[0]; q++) {
    const double keep = *dv[q].v;
    flip_double(dv[q].v);
    check_changed(s, &d0, dv[q].name, dv[q].in_hash);
    *dv[q].v = keep;
    check_restored(s, &d0, dv[q].name);
  }
  /* a zero spring made -0.0: one bit */
  {
    long pz = -1;
    for (long q = 0; q < s->state.npair && pz < 0; q++)
      if (s->state.zeta[q] == 0.0 && !signbit(s->state.zeta[q])) pz = q;
    DL_CHECK(pz >= 0);
    if (pz >= 0) {
      s->state.zeta[pz] = -0.0;
      check_changed(s, &d0, "zeta = -0", 1);
      s->state.zeta[pz] = 0.0;
      check_restored(s, &d0, "zeta = -0");
    }
  }
  /* counters and stage fields: one unit (down: every array stays large enough) */
  struct {
    const char *name;
    void *v;
    int is64; /* int64_t, else long */
    int in_hash;
  } cv[] = {{"step", &g->step, 1, 1},           {"stage_step", &g->stage_step, 1, 0},
            {"cycle_step0", &g->cycle_step0, 1, 0}, {"batch_step", &g->batch_step, 1, 0},
            {"n", &g->n, 0, 1},                 {"npair", &g->npair, 0, 1},
            {"inserted", &g->inserted, 0, 0},   {"last_build", &g->last_build, 0, 0},
            {"ncontact", &g->ncontact, 0, 0},   {"acc_nslices", &g->acc_nslices, 0, 0},
            {"acc_samples", &g->acc_samples, 0, 0}};
  for (size_t q = 0; q < sizeof cv / sizeof cv[0]; q++) {
    add_count(cv[q].v, cv[q].is64, -1);
    check_changed(s, &d0, cv[q].name, cv[q].in_hash);
    add_count(cv[q].v, cv[q].is64, 1);
    check_restored(s, &d0, cv[q].name);
  }
  s->state.stage += 1;
  check_changed(s, &d0, "stage", 1);
  s->state.stage -= 1;
  check_restored(s, &d0, "stage");
  /* a pair end moved to another grain */
  {
    const int32_t keep = s->state.pj[p];
    s->state.pj[p] = keep + 1 < s->state.n ? keep + 1 : keep - 1;
    check_changed(s, &d0, "pair_j", 1);
    s->state.pj[p] = keep;
    check_restored(s, &d0, "pair_j");
  }
  /* the generator: one bit of one state word, then one draw (it moves the index) */
  {
    unsigned long *mt = gsl_rng_state(s->state.rng);
    mt[100] ^= 1ul;
    check_changed(s, &d0, "rng_state word", 0);
    mt[100] ^= 1ul;
    check_restored(s, &d0, "rng_state word");
    (void)gsl_rng_get(s->state.rng);
    check_changed(s, &d0, "rng_state draw", 0);
  }
  dl_sim_free(s);
}

/* A checkpoint holds what the digest covers: written and loaded, the same digests. */
static void test_roundtrip(void) {
  struct dl_sim *s = load_fixture();
  struct dl_error err = {0};
  DL_CHECK(dl_sim_advance(s, 137, &err) == DL_OK);
  char path[] = "/tmp/dl_state_hash_XXXXXX";
  int fd = mkstemp(path);
  DL_CHECK(fd >= 0);
  if (fd >= 0) close(fd);
  DL_CHECK_MSG(dl_checkpoint_write(s, path, 0, &err) == DL_OK, "%s", err.msg);
  struct dl_sim *r = NULL;
  DL_CHECK_MSG(dl_checkpoint_load(path, NULL, &r, NULL, &err) == DL_OK, "%s", err.msg);
  if (r) {
    const struct digests a = digests(s), b = digests(r);
    DL_CHECK(a.all == b.all && a.any == b.any && a.hash == b.hash);
    /* and they continue alike */
    DL_CHECK(dl_sim_advance(s, 300, &err) == DL_OK && dl_sim_advance(r, 300, &err) == DL_OK);
    DL_CHECK(dl_sim_state_digest(s, 0) == dl_sim_state_digest(r, 0));
    dl_sim_free(r);
  }
  unlink(path);
  dl_sim_free(s);
}

/* Thread counts and block splits change no bit: one digest. */
static void test_threads(void) {
  uint64_t d[3];
  for (int q = 0; q < 3; q++) {
    struct dl_sim *s = load_fixture();
    struct dl_error err = {0};
    dl_sim_set_threads(s, q == 0 ? 1 : 2);
    if (q == 2) dl_sim_set_balance(s, DL_BALANCE_SHUFFLE);
    DL_CHECK(dl_sim_advance(s, 700, &err) == DL_OK);
    d[q] = dl_sim_state_digest(s, 0);
    dl_sim_free(s);
  }
  DL_CHECK_MSG(d[0] == d[1] && d[0] == d[2], "digests %016llx %016llx %016llx",
               (unsigned long long)d[0], (unsigned long long)d[1], (unsigned long long)d[2]);
}

/* Swap the memory slots of two grains: every per-grain array, the id <-> slot maps and
 * the pair ends (the list may then break its i < j rule: this state is hashed only,
 * never advanced). */
static void swap_slots(struct dl_sim *s, long a, long b) {
  struct dl__state *g = &s->state;
  struct dl__derived *dv = &s->derived;
  double *arr[] = {g->x, g->y, g->vx, g->vy, g->w, g->fx, g->fy, g->tq, g->r0, g->m, dv->r,
                   dv->inv_m, dv->inv_I, g->xref, g->yref};
  for (size_t q = 0; q < sizeof arr / sizeof arr[0]; q++) {
    const double t = arr[q][a];
    arr[q][a] = arr[q][b];
    arr[q][b] = t;
  }
  for (int c = 0; c < 3; c++) {
    const double t = g->zw[3 * a + c];
    g->zw[3 * a + c] = g->zw[3 * b + c];
    g->zw[3 * b + c] = t;
  }
  const int64_t t = g->id[a];
  g->id[a] = g->id[b];
  g->id[b] = t;
  dv->slot[g->id[a]] = a;
  dv->slot[g->id[b]] = b;
  for (long p = 0; p < g->npair; p++) {
    if (g->pi[p] == a) g->pi[p] = (int32_t)b; else if (g->pi[p] == b) g->pi[p] = (int32_t)a;
    if (g->pj[p] == a) g->pj[p] = (int32_t)b; else if (g->pj[p] == b) g->pj[p] = (int32_t)a;
  }
}

static void test_memory_order(void) {
  struct dl_sim *s = load_fixture();
  const struct digests d0 = digests(s);
  swap_slots(s, 3, s->state.n - 5);
  const struct digests d = digests(s);
  DL_CHECK_MSG(d.any == d0.any, "another memory order: any-order digest changed");
  DL_CHECK_MSG(d.all != d0.all, "another memory order: full digest unchanged");
  DL_CHECK(d.hash != d0.hash);
  swap_slots(s, 3, s->state.n - 5);
  check_restored(s, &d0, "memory order");
  /* the order of the pair list alone */
  {
    const long p = 0, q = s->state.npair - 1;
    int32_t ti = s->state.pi[p], tj = s->state.pj[p];
    double tz = s->state.zeta[p];
    s->state.pi[p] = s->state.pi[q], s->state.pj[p] = s->state.pj[q],
    s->state.zeta[p] = s->state.zeta[q];
    s->state.pi[q] = ti, s->state.pj[q] = tj, s->state.zeta[q] = tz;
    const struct digests e = digests(s);
    DL_CHECK_MSG(e.any == d0.any, "another pair-list order: any-order digest changed");
    DL_CHECK_MSG(e.all != d0.all, "another pair-list order: full digest unchanged");
  }
  dl_sim_free(s);
}

int main(void) {
  test_fields();
  test_roundtrip();
  test_threads();
  test_memory_order();
  DL_TEST_MAIN_END();
}
