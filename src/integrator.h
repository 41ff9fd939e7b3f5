/* integrator.h — the time step (integrator.c): velocity Verlet in kick–drift–kick form,
 * run in batches of steps between two protocol events. */
#ifndef DILATO_INTEGRATOR_H
#define DILATO_INTEGRATOR_H

#include <stdint.h>

#include "sim.h"

/* Most steps of one batch. */
#define DL_BATCH 2048

/* K steps (1 <= K <= DL_BATCH, no protocol event among them). The second half kick of
 * the last one is left pending (dl__flush_kick). */
enum dl_status dl__steps(struct dl_sim *s, int64_t K, struct dl_error *err);
/* Apply a second half kick left pending by a fused step (before anything reads v). */
void dl__flush_kick(struct dl_sim *s);
/* The body forces of grains k0..k1-1 into the packed sums f4 (dr: drag on). */
void dl__body_init(struct dl_sim *s, long k0, long k1, int dr);
/* The packed sums f4 back into the force arrays fx, fy, tq (state). */
void dl__f4_store(struct dl_sim *s);

#endif
