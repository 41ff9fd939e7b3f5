/* state_hash.c — the state hash of 0.1.0 (dl_sim_state_hash) and the FNV-1a hash it is
 * made of (dl__fnv, which the checkpoint's state digest, dl_sim_state_digest in
 * restart/checkpoint.c, also uses: the digest walks the checkpoint's field table, so it
 * lives with the table). The hash's byte sequence is fixed: fixtures, goldens and recorded
 * runs store its values (include/dilato/dilato.h says what it covers). */
#include "sim.h"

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

