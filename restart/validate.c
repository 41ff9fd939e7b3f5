/* validate.c — what the physics allows of a loaded state (validate.h).
 *
 * The loader (restart/checkpoint.c) has checked the file: shapes, checksums, counters,
 * permutation, pair ends and order, the RNG, the stored scene. A file forged with
 * consistent checksums can still hold a state no run produces; this refuses it before
 * anything is derived from it, naming the dataset and the grain (by id) or the pair:
 *   - every value finite (positions, velocities, forces, torques, reference positions,
 *     wall and pair springs, stress sums, the dilation factor of the last build);
 *   - rest radii > 0 and narrower than the container, masses ρ π r0² (to 1e-12);
 *   - positions inside the container within the overlap limit the step loop stops at
 *     (0.25 d into a wall, src/integrator.c), measured with the rest radius (the current
 *     radius is larger, so this is the looser test), and below 1e9 (the neighbour grid's
 *     bound);
 *   - pair ends in range, i < j, no pair twice;
 *   - under the slip rule "cut" (contact.slip), every tangential spring within what the
 *     Coulomb cap allows: |ζ| <= μ F_n / k_t with F_n bounded generously (the elastic
 *     force at twice the overlap limit, the damping at twice the closing speed the state
 *     holds, radii at their largest) and k_t at its smallest (contact.kt_scaling = "reff":
 *     2 k_t r_eff / R at the rest radii, the smallest r_eff a cycle gives), plus the
 *     contact's diameter; under "never" (the spring keeps the whole sliding distance) only
 *     finite;
 *   - the cycle phase in [0, 1).
 * A post-mortem state (postmortem-STEP.h5, written when a run became unstable) is the
 * record of an impossible state by design: it is not checked here, so `dilato inspect`
 * shows it; it is never resumed from on its own. */
#include "validate.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "sim.h"

#define DL__VALID_OVERLAP 0.25 /* d: the overlap at which the step loop stops (integrator.c) */
#define DL__VALID_YMAX 1e9     /* d: the neighbour grid's height bound (neighbor.c)        */

static enum dl_status dl__bad(struct dl_error *err, const char *path, const char *field, long long id,
                              const char *what, double v, const char *rule) {
  return dl_error_set(err, DL_ERR_CORRUPT,
                      "%s: dataset '%s': grain %lld: %s = %.17g: %s (an impossible state, though the "
                      "checksums agree)", path, field, id, what, v, rule);
}

static int dl__u64cmp(const void *a, const void *b) {
  uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
  return x < y ? -1 : x > y;
}

enum dl_status dl__validate_state(const struct dl_sim *s, const char *path, struct dl_error *err) {
  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  if (!strncmp(base, "postmortem-", 11)) return DL_OK;
  const struct dl_scene *sc = &s->scene;
  const struct dl__state *st = &s->state;
  const long n = st->n;
  const double L = sc->width, lim = DL__VALID_OVERLAP * sc->diameter;
  const double grow = 1.0 + fabs(sc->amplitude);
  /* the fastest radius growth of the cycles: d/dt of ΔT (1 - cos 2πθ)/2 per unit rest radius */
  const double rdot = (sc->steps_per_cycle > 0 && sc->dt > 0)
                          ? fabs(sc->amplitude) * M_PI / ((double)sc->steps_per_cycle * sc->dt)
                          : 0.0;
  const double R = 0.5 * sc->diameter, kn2R = dl_law_kn2R(sc->kn, R), etaR2 = dl_law_etaR2(sc->eta, R);
  const double kt2R = dl_law_kt2R(sc->kt, R);
  const int cut = sc->slip == DL_SLIP_CUT, scaled = (sc->effects & DL_EFFECT_KT_REFF) != 0;
  const int friction = (sc->effects & DL_EFFECT_FRICTION) != 0;
  const int wall_friction = (sc->effects & DL_EFFECT_WALL_FRICTION) != 0;
  if (!isfinite(st->s_build) || !(st->s_build > 0))
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 's_build': %.17g: the dilation factor must be finite "
                        "and > 0 (an impossible state, though the checksums agree)", path, st->s_build);
  if (!isfinite(st->max_overlap))
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset 'max_overlap': %.17g: not finite (an impossible state, "
                        "though the checksums agree)", path, st->max_overlap);
  for (long k = 0; k < n; k++) {
    const long long id = (long long)st->id[k];
    const double v[] = {st->x[k],  st->y[k],  st->vx[k],   st->vy[k],   st->w[k],
                        st->fx[k], st->fy[k], st->tq[k],   st->xref[k], st->yref[k]};
    static const char *const nm[] = {"x", "y", "vx", "vy", "omega", "fx", "fy", "torque", "xref", "yref"};
    for (int a = 0; a < 10; a++)
      if (!isfinite(v[a])) return dl__bad(err, path, nm[a], id, nm[a], v[a], "must be finite");
    const double r0 = st->r0[k];
    if (!isfinite(r0) || !(r0 > 0)) return dl__bad(err, path, "r0", id, "r0", r0, "a rest radius must be > 0");
    if (!(2.0 * r0 * grow < L))
      return dl__bad(err, path, "r0", id, "r0", r0, "a grain must be narrower than the container");
    const double m = st->m[k], m_expect = sc->density * M_PI * r0 * r0;
    if (!isfinite(m) || !(fabs(m - m_expect) <= 1e-12 * m_expect))
      return dl__bad(err, path, "mass", id, "mass", m, "must be density * pi * r0^2");
    if (st->x[k] < r0 - lim)
      return dl__bad(err, path, "x", id, "x", st->x[k], "outside the container (beyond the overlap limit "
                     "into the left wall)");
    if (st->x[k] > L - r0 + lim)
      return dl__bad(err, path, "x", id, "x", st->x[k], "outside the container (beyond the overlap limit "
                     "into the right wall)");
    if (st->y[k] < r0 - lim)
      return dl__bad(err, path, "y", id, "y", st->y[k], "outside the container (beyond the overlap limit "
                     "into the floor)");
    if (!(st->y[k] < DL__VALID_YMAX))
      return dl__bad(err, path, "y", id, "y", st->y[k], "above the height any run reaches (1e9 d)");
    static const char *const wn[3] = {"zw (floor)", "zw (left wall)", "zw (right wall)"};
    const double rmax = r0 * grow;
    const double vmag = sqrt(st->vx[k] * st->vx[k] + st->vy[k] * st->vy[k]) + r0 * rdot;
    const double fmax = kn2R * rmax * 2.0 * lim + etaR2 / r0 * 2.0 * vmag;
    const double ktmin = dl_law_tangential_stiffness(sc->kt, kt2R, r0, scaled); /* a wall: r_eff = r >= r0 */
    const double zbound = wall_friction && ktmin > 0 ? 2.0 * sc->wall_friction * fmax / ktmin + 2.0 * rmax
                                                     : INFINITY;
    for (int q = 0; q < 3; q++) {
      const double z = st->zw[3 * k + q];
      if (!isfinite(z)) return dl__bad(err, path, "zw", id, wn[q], z, "a wall spring must be finite");
      if (cut && fabs(z) > zbound)
        return dl__bad(err, path, "zw", id, wn[q], z, "beyond what the Coulomb cap of the slip rule \"cut\" "
                       "allows for this grain");
    }
  }
  if (n > 0 && st->npair > 0) {
    uint64_t *key = malloc((size_t)st->npair * sizeof *key);
    if (!key) return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory for %ld pairs", path, st->npair);
    for (long p = 0; p < st->npair; p++) {
      const long i = st->pi[p], j = st->pj[p];
      if (i < 0 || j < 0 || i >= n || j >= n || i >= j) {
        free(key);
        return dl_error_set(err, DL_ERR_CORRUPT, "%s: datasets 'pair_i'/'pair_j': pair %ld: slots %ld, %ld: "
                            "out of range or not i < j (an impossible state, though the checksums agree)",
                            path, p, i, j);
      }
      key[p] = (uint64_t)i << 32 | (uint64_t)j;
      if (!friction || !st->zeta) continue;
      const double z = st->zeta[p];
      const long long idi = (long long)st->id[i], idj = (long long)st->id[j];
      if (!isfinite(z) || cut) {
        const double ri = st->r0[i] * grow, rj = st->r0[j] * grow;
        const double reff_max = dl_law_reff(ri, rj), reff_min = dl_law_reff(st->r0[i], st->r0[j]);
        const double dvx = st->vx[j] - st->vx[i], dvy = st->vy[j] - st->vy[i];
        const double vc = sqrt(dvx * dvx + dvy * dvy) + (st->r0[i] + st->r0[j]) * rdot;
        const double fmax = kn2R * reff_max * 2.0 * lim + etaR2 / reff_min * 2.0 * vc;
        const double ktmin = dl_law_tangential_stiffness(sc->kt, kt2R, reff_min, scaled);
        const double bound = ktmin > 0 ? 2.0 * sc->mu * fmax / ktmin + (ri + rj) : INFINITY;
        if (!isfinite(z) || fabs(z) > bound) {
          free(key);
          return dl_error_set(err, DL_ERR_CORRUPT,
                              "%s: dataset 'zeta': pair %ld (grains %lld and %lld): zeta = %.17g: %s (an "
                              "impossible state, though the checksums agree)", path, p, idi, idj, z,
                              !isfinite(z) ? "a tangential spring must be finite"
                                           : "beyond what the Coulomb cap of the slip rule \"cut\" allows");
        }
      }
    }
    qsort(key, (size_t)st->npair, sizeof *key, dl__u64cmp);
    for (long p = 1; p < st->npair; p++)
      if (key[p] == key[p - 1]) {
        const long i = (long)(key[p] >> 32), j = (long)(key[p] & 0xffffffffu);
        const long long idi = (long long)st->id[i], idj = (long long)st->id[j];
        free(key);
        return dl_error_set(err, DL_ERR_CORRUPT, "%s: datasets 'pair_i'/'pair_j': the pair of grains %lld and "
                            "%lld is listed twice (an impossible state, though the checksums agree)",
                            path, idi, idj);
      }
    free(key);
  }
  for (long q = 0; q < st->acc_nslices; q++) {
    const double a[3] = {st->acc_sxx[q], st->acc_syy[q], st->acc_sxy[q]};
    static const char *const an[3] = {"acc_sxx", "acc_syy", "acc_sxy"};
    for (int c = 0; c < 3; c++)
      if (!isfinite(a[c]))
        return dl_error_set(err, DL_ERR_CORRUPT, "%s: dataset '%s': slice %ld: %.17g: not finite (an impossible "
                            "state, though the checksums agree)", path, an[c], q, a[c]);
  }
  const double ph = dl_sim_phase(s);
  if (!(ph >= 0.0 && ph < 1.0))
    return dl_error_set(err, DL_ERR_CORRUPT, "%s: cycle phase %.17g (from 'step' and 'cycle_step0'): must be in "
                        "[0, 1) (an impossible state, though the checksums agree)", path, ph);
  return DL_OK;
}
