/* state_hash.c — the state hash of 0.1.0 (dl_sim_state_hash), the state digest
 * (dl_sim_state_digest, which walks the state field table of state_fields.c: a field
 * added to the table is in the digest at once) and the FNV-1a hash both are made of
 * (dl__fnv). The hash's byte sequence is fixed: fixtures, goldens and recorded runs store
 * its values (include/dilato/dilato.h says what each of them covers). */
#include <gsl/gsl_rng.h>
#include <stddef.h>
#include <string.h>

#include "sim.h"
#include "state_fields.h"

uint64_t dl__fnv(uint64_t h, const void *p, size_t n) {
  const unsigned char *c = p;
  for (size_t k = 0; k < n; k++) {
    h ^= c[k];
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t dl_sim_state_hash(const struct dl_sim *s) {
  uint64_t h = DL__FNV_BASIS;
  const size_t nd = (size_t)s->state.n * sizeof(double);
  h = dl__fnv(h, &s->state.step, sizeof s->state.step);
  h = dl__fnv(h, &s->state.stage, sizeof s->state.stage);
  h = dl__fnv(h, &s->state.n, sizeof s->state.n);
  h = dl__fnv(h, s->state.id, (size_t)s->state.n * sizeof *s->state.id);
  const double *a[] = {s->state.x,  s->state.y,  s->state.vx, s->state.vy, s->state.w,
                       s->state.fx, s->state.fy, s->state.tq, s->state.r0, s->state.m};
  for (size_t q = 0; q < sizeof a / sizeof a[0]; q++) h = dl__fnv(h, a[q], nd);
  if (s->scene.effects & DL_EFFECT_WALL_FRICTION) h = dl__fnv(h, s->state.zw, 3 * nd);
  h = dl__fnv(h, &s->state.npair, sizeof s->state.npair);
  h = dl__fnv(h, s->state.pi, (size_t)s->state.npair * sizeof *s->state.pi);
  h = dl__fnv(h, s->state.pj, (size_t)s->state.npair * sizeof *s->state.pj);
  if (s->scene.effects & DL_EFFECT_FRICTION)
    h = dl__fnv(h, s->state.zeta, (size_t)s->state.npair * sizeof *s->state.zeta);
  return h;
}

/* ---------------------------------------------------------------- the digest ---- */
/* A strong 64-bit mix (the splitmix64 finaliser), so that a sum of mixed per-pair hashes
 * is a hash of the set of pairs whatever their order. */
static uint64_t dl__mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/* dl_sim_state_digest (dilato.h): the state field table walked as the checkpoint writer
 * walks it, with the values the writer would store (ids for slots, id order for grains),
 * hashed in place. Every row a state of these effects holds counts: every row has
 * since <= the current schema version (test_state_fields), so these are the rows a new
 * checkpoint holds. */
uint64_t dl_sim_state_digest(const struct dl_sim *s, unsigned flags) {
  const int any_order = (flags & DL_DIGEST_ANY_ORDER) != 0;
  uint64_t h = DL__FNV_BASIS;
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *f = &dl__ckfields[q];
    if ((f->flags & (CKF_META | CKF_BUDGET)) || !dl__ckfield_on(f, s->scene.effects)) continue;
    const void *m = dl__ckfield_member(s, f);
    if (any_order && (f->kind == CK_ORDER || f->kind == CK_PAIR ||
                      (f->kind == CK_PAIRID && f->off != offsetof(struct dl_sim, state.pi))))
      continue; /* the memory order is left out; ζ and pair_j go with pair_i below */
    h = dl__fnv(h, f->name, strlen(f->name) + 1);
    switch (f->kind) {
    case CK_SCALAR:
      if (f->elem == CKE_F64) {
        h = dl__fnv(h, m, sizeof(double));
      } else {
        const int64_t v = f->ctype == C_INT ? *(const int *)m
                          : f->ctype == C_LONG ? *(const long *)m : *(const int64_t *)m;
        h = dl__fnv(h, &v, sizeof v);
      }
      break;
    case CK_ORDER:
      h = dl__fnv(h, s->state.id, (size_t)s->state.n * sizeof *s->state.id);
      break;
    case CK_GRAIN: {
      const double *a = *(double *const *)m;
      const size_t nc = (size_t)f->ncomp;
      for (long id = 0; id < s->state.n; id++) h = dl__fnv(h, a + (size_t)s->derived.slot[id] * nc, nc * sizeof *a);
      break;
    }
    case CK_PAIRID: {
      const int32_t *a = *(int32_t *const *)m;
      if (!any_order) {
        for (long p = 0; p < s->state.npair; p++) h = dl__fnv(h, &s->state.id[a[p]], sizeof *s->state.id);
        break;
      }
      /* the pairs as a set: the sum of a mixed hash of each (lower id, higher id, ζ) */
      const int fric = (s->scene.effects & DL_EFFECT_FRICTION) != 0;
      uint64_t sum = 0;
      for (long p = 0; p < s->state.npair; p++) {
        const int64_t a0 = s->state.id[s->state.pi[p]], a1 = s->state.id[s->state.pj[p]];
        const int64_t e[2] = {a0 < a1 ? a0 : a1, a0 < a1 ? a1 : a0};
        uint64_t hp = dl__fnv(DL__FNV_BASIS, e, sizeof e);
        if (fric) hp = dl__fnv(hp, &s->state.zeta[p], sizeof *s->state.zeta);
        sum += dl__mix64(hp);
      }
      h = dl__fnv(h, &sum, sizeof sum);
      break;
    }
    case CK_PAIR:
    case CK_SLICE: {
      const long c = f->kind == CK_PAIR ? s->state.npair : s->state.acc_nslices;
      if (c > 0) h = dl__fnv(h, *(double *const *)m, (size_t)c * sizeof(double));
      break;
    }
    case CK_RNG: {
      const gsl_rng *r = s->state.rng;
      if (!strcmp(gsl_rng_name(r), "mt19937") && gsl_rng_size(r) == sizeof(struct dl__mt_state)) {
        const struct dl__mt_state *mt = gsl_rng_state(r);
        h = dl__fnv(h, mt->mt, sizeof mt->mt);
        h = dl__fnv(h, &mt->mti, sizeof mt->mti);
      } else {
        h = dl__fnv(h, gsl_rng_state(r), gsl_rng_size(r));
      }
      break;
    }
    case CK_TEXT:
      break;
    }
  }
  return h;
}
