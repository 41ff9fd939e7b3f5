/* protocol.h — the protocol's answers the rest of the library asks for (protocol.c): the
 * dilation factor of a step, and whether drag is on. */
#ifndef DILATO_PROTOCOL_H
#define DILATO_PROTOCOL_H

#include <stdint.h>

#include "sim.h"

/* The dilation factor of a step: a function of the step number and the stage alone. */
void dl__factor_at(const struct dl_sim *s, int64_t step, struct dl__fac *f);
/* s, inv_s and sdot of the current step (after create or load). */
void dl__update_factor(struct dl_sim *s);
/* Kernel-flag question the step loop asks: drag only while depositing. */
int dl__drag_on(const struct dl_sim *s);

#endif
