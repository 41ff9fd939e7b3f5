/* force.h — internal interface of the force pass (force.c) and neighbour list (neighbor.c). */
#ifndef DILATO_FORCE_H
#define DILATO_FORCE_H

#include "sim.h"

/* Kernel flags for the scene's effects (body forces are not the kernels': integrator.c). */
unsigned dl__force_flags(const struct dl_sim *s);
/* The kernel variants compiled for exactly those flags and the instruction-set path isa
 * (isa.h): the wall pass and the pair pass of a block (on the sums in s->scratch.f4, started
 * with the body forces by the kick-drift sweep); a block runs walls, then pairs. */
void dl__force_select(unsigned flags, int isa, dl__force_fn *grains, dl__force_fn *pairs);
/* Add the cross-block pair forces in pair order (after every block ran). */
void dl__force_cross(struct dl_sim *s);
/* The same for the grains of block b only (blocks are independent). */
void dl__force_cross_block(struct dl_sim *s, int b);

/* Rebuild the neighbour structure: sort grains by cell, rebuild the Verlet pair list
 * carrying the tangential springs over, reset the reference positions. */
enum dl_status dl__neighbor_build(struct dl_sim *s, struct dl_error *err);
/* Recompute pstart / cross list / blocks from (pi, pj) after a checkpoint load. */
enum dl_status dl__neighbor_index(struct dl_sim *s, struct dl_error *err);
/* True when some pair not in the list could touch before the next check, at the
 * step whose dilation factor is sfac. */
int dl__neighbor_stale(const struct dl_sim *s, double sfac, double maxdisp2);

#endif
