/* timing.c — the profiling counters of a simulation (dl_sim_profile, dl_sim_profile_get):
 * switching them on and off, resetting them, and the report that sums the per-block and
 * per-thread seconds into phases. The step loop (integrator.c) adds to the counters while
 * they are on; nothing here reads or writes simulation state, so profiling changes no bit.
 * (The analysis tool for stress profiles is src/analysis/profile.c, a different thing.) */
#include <string.h>

#include "sim.h"

const char *dl_phase_name(int phase) {
  static const char *nm[DL_NPHASE] = {"kick+drift", "neighbour", "grains+walls", "pairs", "reduce", "kick"};
  return phase >= 0 && phase < DL_NPHASE ? nm[phase] : "?";
}

void dl_sim_profile(struct dl_sim *s, int on) {
  if (on) {
    memset(&s->prof.sum, 0, sizeof s->prof.sum);
    memset(s->prof.block, 0, sizeof s->prof.block);
    memset(s->prof.thread, 0, sizeof s->prof.thread);
  }
  s->prof.on = on != 0;
}

void dl_sim_profile_get(const struct dl_sim *s, struct dl_sim_profile *p) {
  *p = s->prof.sum;
  p->nblocks = DL_NBLOCK;
  for (int b = 0; b < DL_NBLOCK; b++) {
    p->seconds[DL_PHASE_GRAINS] += s->prof.block[b][0];
    p->seconds[DL_PHASE_PAIRS] += s->prof.block[b][1];
    p->block_seconds[b] = s->prof.block[b][0] + s->prof.block[b][1];
  }
  p->nthreads = 0;
  for (int t = 0; t < DL_MAX_TEAM && t < DL_PROFILE_MAXTHREAD; t++) {
    p->thread_busy[t] = s->prof.thread[t][0];
    p->thread_blocks[t] = p->steps > 0 ? s->prof.thread[t][1] / (double)p->steps : 0.0;
    if (s->prof.thread[t][1] > 0) p->nthreads = t + 1;
  }
  p->pairs = s->state.npair;
  p->contacts = s->state.ncontact;
  p->wall_candidates = s->nbr.wstart[DL_NBLOCK];
  p->cross_pairs = s->nbr.ncross;
}

