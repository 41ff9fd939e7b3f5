/* integrator.c — the time step: velocity Verlet in kick–drift–kick form (docs/model.md §4)
 *   v ← v + (dt/2) F/m,  ω ← ω + (dt/2) τ/I,  x ← x + dt v          (first half)
 *   step ← step + 1; radii ← r0 · s(step); neighbour list rebuilt if stale
 *   F, τ ← forces at the new positions with the half-step velocities
 *   v ← v + (dt/2) F/m,  ω ← ω + (dt/2) τ/I                          (second half)
 * so the state between steps (x, v, ω, F, τ) is everything the next step reads. It owns
 * the kick–drift kernels (one per instruction-set path), the fusion of a step's second
 * half kick with the next step's first, the batch of steps run in one parallel region
 * by the thread team (team.c), and the stop checks with their messages (a non-finite or
 * escaped grain, an overlap beyond the limit). Forces come from force.c, the list from
 * neighbor.c, the dilation factors from the protocol (protocol.c). */
#include <math.h>
#include <stdio.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "force.h"
#include "integrator.h"
#include "isa.h"
#include "protocol.h"
#include "sim.h"
#include "team.h"
#include "timing.h"

/* A run stops as unstable when an overlap exceeds this fraction of the mean diameter. */
#define DL_OVERLAP_LIMIT 0.25

/* ---------------------------------------------------------------- the step ------ */
static enum dl_status dl__unstable(struct dl_sim *s, struct dl_error *err) {
  const double L = s->scene.width;
  for (long k = 0; k < s->state.n; k++) {
    double v[] = {s->state.x[k], s->state.y[k], s->state.vx[k], s->state.vy[k], s->state.w[k]};
    const char *nm[] = {"x", "y", "vx", "vy", "omega"};
    for (int a = 0; a < 5; a++)
      if (!isfinite(v[a]))
        return dl_error_set(
            err, DL_ERR_UNSTABLE, "step %lld, cycle %ld: grain %lld: %s = %g is not finite",
            (long long)s->state.step, dl_sim_cycle(s), (long long)s->state.id[k], nm[a], v[a]);
    if (s->state.x[k] < -s->derived.r[k] || s->state.x[k] > L + s->derived.r[k] ||
        s->state.y[k] < -s->derived.r[k])
      return dl_error_set(err, DL_ERR_UNSTABLE,
                          "step %lld, cycle %ld: grain %lld escaped the container at (%g, %g)",
                          (long long)s->state.step, dl_sim_cycle(s), (long long)s->state.id[k],
                          s->state.x[k], s->state.y[k]);
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: state became unstable",
                      (long long)s->state.step);
}

/* What an overlap beyond the limit is, for its message: the elastic normal force in units
 * of the mean grain's weight (m g, mass 1 for the mean disk) and whether the bodies still
 * close fast (an impact, a grain thrown) or are nearly at rest against each other, loaded
 * slowly past the limit (a static overload: the contact law too soft for the stress it
 * carries). The test: the kinetic energy of the approach, m_red vn² / 2, is below a tenth
 * of the elastic energy k δ² / 2 stored at this overlap (so momentum did not make it).
 * vn > 0: approaching. */
static void dl__overlap_why(const struct dl_sim *s, double reff, double m_red, double delta,
                            double vn, char *buf, size_t size) {
  const double k = dl_law_stiffness(s->derived.kn2R, reff), f = k * delta, g = s->derived.g;
  const char *kind = m_red * vn * vn < 0.1 * k * delta * delta
                         ? "nearly at rest against each other: a static overload, k_n too soft "
                           "for the stress carried here"
                         : "an impact";
  if (g > 0)
    snprintf(buf, size, "; elastic force %.3g m g, closing at %.3g d per unit time: %s", f / g, vn, kind);
  else
    snprintf(buf, size, "; elastic force %.3g, closing at %.3g d per unit time: %s", f, vn, kind);
}

static enum dl_status dl__wall_overlap_error(struct dl_sim *s, double maxw, struct dl_error *err) {
  const double L = s->scene.width;
  for (long k = 0; k < s->state.n; k++) {
    const char *nm[3] = {"floor", "left wall", "right wall"};
    for (int q = DL_LAW_FLOOR; q <= DL_LAW_RIGHT; q++) {
      const double d = dl_law_wall_overlap(q, s->state.x[k], s->state.y[k], s->derived.r[k], L);
      if (d >= maxw) {
        /* the closing speed into the wall: dδ/dt without the radius growth */
        const double vin = dl_law_wall_normal_rate(q, s->state.vx[k], s->state.vy[k], 0.0);
        char why[256];
        dl__overlap_why(s, s->derived.r[k], 1.0 / s->derived.inv_m[k], d, vin, why, sizeof why);
        return dl_error_set(
            err, DL_ERR_UNSTABLE,
            "step %lld, cycle %ld: grain %lld overlaps the %s by %.4g d (limit %.2g d)%s",
            (long long)s->state.step, dl_sim_cycle(s), (long long)s->state.id[k], nm[q],
            d / s->scene.diameter, DL_OVERLAP_LIMIT, why);
      }
    }
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: wall overlap %.4g d beyond the limit",
                      (long long)s->state.step, maxw / s->scene.diameter);
}

static enum dl_status dl__overlap_error(struct dl_sim *s, double maxd, struct dl_error *err) {
  /* find the pair for the message */
  for (long p = 0; p < s->state.npair; p++) {
    const long i = s->state.pi[p], j = s->state.pj[p];
    const double ri = s->derived.r[i], rj = s->derived.r[j];
    double nx, ny, d;
    dl_law_pair_geometry(s->state.x[j] - s->state.x[i], s->state.y[j] - s->state.y[i], ri + rj, &nx, &ny, &d);
    if (d >= maxd) {
      if (isnan(nx) || isnan(ny)) nx = 0.0, ny = 1.0; /* the centres coincide: no normal */
      /* the closing speed: dδ/dt without the radius growth */
      const double vn = dl_law_pair_normal_rate(s->state.vx[j] - s->state.vx[i], s->state.vy[j] - s->state.vy[i],
                                                nx, ny, 0.0, 0.0, 0.0, 0);
      char why[256];
      dl__overlap_why(s, dl_law_reff(ri, rj), 1.0 / (s->derived.inv_m[i] + s->derived.inv_m[j]), d, vn,
                      why, sizeof why);
      return dl_error_set(
          err, DL_ERR_UNSTABLE,
          "step %lld, cycle %ld: grains %lld and %lld overlap by %.4g d (limit %.2g d)%s",
          (long long)s->state.step, dl_sim_cycle(s), (long long)s->state.id[i],
          (long long)s->state.id[j], d / s->scene.diameter, DL_OVERLAP_LIMIT, why);
    }
  }
  return dl_error_set(err, DL_ERR_UNSTABLE, "step %lld: overlap %.4g d beyond the limit",
                      (long long)s->state.step, maxd / s->scene.diameter);
}

/* Kick–drift of the grains of block b. With `pending`, the second half kick of the
 * previous step is done here first (fused: the same additions in the same order as two
 * separate passes, so the same bits, one sweep over the arrays instead of two).
 * Written so that the compiler vectorises it: the largest displacement² is reduced as
 * the bits of a non-negative double (monotone as an integer; a NaN sets `bad`). */
/* The body forces (gravity, drag) of a grain of mass m, rest radius r0 and velocity
 * (vx, vy, w) into its sum out[0..3]. m·(−g) is −(m g) bit for bit; +0 without gravity. */
static inline __attribute__((always_inline)) void dl__body(
    const double m, const double r0, const double vx, const double vy, const double w,
    const double gneg, const double drag, const double spin_drag, const int dr,
    double *out) {
  double bx = 0.0, by = m * gneg, bt = 0.0;
  if (dr) {
    bx -= drag * m * vx;
    by -= drag * m * vy;
    bt -= spin_drag * (0.5 * m * r0 * r0) * w;
  }
  out[0] = bx;
  out[1] = by;
  out[2] = bt;
  out[3] = 0.0;
}

static inline __attribute__((always_inline)) void dl__kick_drift_g(
    long k0, long k1, const double dt, const double hdt, const double L, const double fs,
    double *restrict x, double *restrict y, double *restrict vx, double *restrict vy,
    double *restrict w, double *restrict r, double *restrict f4d, const double *restrict im,
    const double *restrict iI, const double *restrict r0, const double *restrict m_,
    const double *restrict xr, const double *restrict yr, const double gneg, const double drag,
    const double spin_drag, double *restrict d2out, int *restrict badout, const int pending,
    const int dil, const int dr) {
  int64_t mx = 0;
  int bad = 0;
  for (long k = k0; k < k1; k++) {
    const double fx = f4d[4 * k], fy = f4d[4 * k + 1], tq = f4d[4 * k + 2];
    const double kx = hdt * fx * im[k], ky = hdt * fy * im[k], kw = hdt * tq * iI[k];
    double a = vx[k] + kx, c = vy[k] + ky, o = w[k] + kw;
    if (pending) {
      a = a + kx;
      c = c + ky;
      o = o + kw;
    }
    vx[k] = a;
    vy[k] = c;
    w[k] = o;
    const double xn = x[k] + dt * a, yn = y[k] + dt * c;
    x[k] = xn;
    y[k] = yn;
    if (dil) r[k] = r0[k] * fs;
    /* the body forces that start the next force pass's sums: drag reads the velocities
     * just kicked, which is what the force pass would read */
    dl__body(m_[k], r0[k], a, c, o, gneg, drag, spin_drag, dr, f4d + 4 * k);
    const double ex = xn - xr[k], ey = yn - yr[k];
    const double d2 = ex * ex + ey * ey;
    int64_t bits;
    memcpy(&bits, &d2, sizeof bits);
    mx = bits > mx ? bits : mx;
    bad |= !(xn > -1.0) | !(xn < L + 1.0) | !(yn > -1.0) | !(d2 < 1e18) | !(fabs(o) < 1e300);
  }
  memcpy(d2out, &mx, sizeof mx);
  *badout = bad;
}

static inline __attribute__((always_inline)) void dl__kick_drift(struct dl_sim *s, int b,
                                                                 const double fs,
                                                                 const int pending,
                                                                 const int dil, const int dr) {
  dl__kick_drift_g(s->nbr.bstart[b], s->nbr.bstart[b + 1], s->derived.dt, s->derived.hdt,
                   s->scene.width, fs, s->state.x, s->state.y, s->state.vx, s->state.vy, s->state.w,
                   s->derived.r, (double *)s->scratch.f4, s->derived.inv_m, s->derived.inv_I,
                   s->state.r0, s->state.m, s->state.xref, s->state.yref, s->derived.gneg,
                   s->derived.drag, s->derived.spin_drag, &s->scratch.bdisp2[b],
                   &s->scratch.bbad[b], pending, dil, dr);
}

/* the variant for the step's flags (pending kick, dilation, drag), compiled once per
 * instruction-set path (isa.h) */
#define DL__KICK_DRIFT_B(name, T)                                                          \
  T static void name(struct dl_sim *s, int b, int pending, int dil, int dr, double fs) {    \
    switch ((pending ? 4 : 0) | (dil ? 2 : 0) | (dr ? 1 : 0)) {                            \
    case 0: dl__kick_drift(s, b, fs, 0, 0, 0); break;                                      \
    case 1: dl__kick_drift(s, b, fs, 0, 0, 1); break;                                      \
    case 2: dl__kick_drift(s, b, fs, 0, 1, 0); break;                                      \
    case 3: dl__kick_drift(s, b, fs, 0, 1, 1); break;                                      \
    case 4: dl__kick_drift(s, b, fs, 1, 0, 0); break;                                      \
    case 5: dl__kick_drift(s, b, fs, 1, 0, 1); break;                                      \
    case 6: dl__kick_drift(s, b, fs, 1, 1, 0); break;                                      \
    default: dl__kick_drift(s, b, fs, 1, 1, 1); break;                                     \
    }                                                                                      \
  }
DL__KICK_DRIFT_B(dl__kick_drift_base, )
#if DL_ISA_DISPATCH
DL__KICK_DRIFT_B(dl__kick_drift_avx2, DL_TARGET_AVX2)
DL__KICK_DRIFT_B(dl__kick_drift_avx512, DL_TARGET_AVX512)
#endif
static void dl__kick_drift_b(struct dl_sim *s, int b, int pending, int dil, int dr,
                             double fs) {
#if DL_ISA_DISPATCH
  if (s->derived.isa == DL_ISA_AVX512) {
    dl__kick_drift_avx512(s, b, pending, dil, dr, fs);
    return;
  }
  if (s->derived.isa == DL_ISA_AVX2) {
    dl__kick_drift_avx2(s, b, pending, dil, dr, fs);
    return;
  }
#endif
  dl__kick_drift_base(s, b, pending, dil, dr, fs);
}

/* The body forces of grains k0..k1-1 into the sums, as the kick-drift sweep writes them
 * (after a rebuild has reordered the grains, and for the initial forces). */
void dl__body_init(struct dl_sim *s, long k0, long k1, int dr) {
  for (long k = k0; k < k1; k++)
    dl__body(s->state.m[k], s->state.r0[k], s->state.vx[k], s->state.vy[k], s->state.w[k],
             s->derived.gneg, s->derived.drag, s->derived.spin_drag, dr,
             (double *)&s->scratch.f4[k]);
}

/* The force arrays (state) to and from the packed sums the step works on. */
static void dl__f4_load(struct dl_sim *s) {
  for (long k = 0; k < s->state.n; k++)
    s->scratch.f4[k] = (dl_v4){s->state.fx[k], s->state.fy[k], s->state.tq[k], 0.0};
}
void dl__f4_store(struct dl_sim *s) {
  for (long k = 0; k < s->state.n; k++) {
    s->state.fx[k] = s->scratch.f4[k][0];
    s->state.fy[k] = s->scratch.f4[k][1];
    s->state.tq[k] = s->scratch.f4[k][2];
  }
}

/* Second half kick of block b. */
static inline __attribute__((always_inline)) void dl__kick_g(
    long k0, long k1, const double hdt, double *restrict vx, double *restrict vy,
    double *restrict w, const double *restrict fx, const double *restrict fy,
    const double *restrict tq, const double *restrict im, const double *restrict iI) {
  for (long k = k0; k < k1; k++) {
    vx[k] += hdt * fx[k] * im[k];
    vy[k] += hdt * fy[k] * im[k];
    w[k] += hdt * tq[k] * iI[k];
  }
}
static void dl__kick(struct dl_sim *s, int b) {
  dl__kick_g(s->nbr.bstart[b], s->nbr.bstart[b + 1], s->derived.hdt, s->state.vx, s->state.vy,
             s->state.w, s->state.fx, s->state.fy, s->state.tq, s->derived.inv_m, s->derived.inv_I);
}

void dl__flush_kick(struct dl_sim *s) {
  if (!s->scratch.kick_pending) return;
  double t0 = s->prof.on ? dl__clock() : 0.0;
  for (int b = 0; b < DL_NBLOCK; b++) dl__kick(s, b);
  s->scratch.kick_pending = 0;
  if (s->prof.on) s->prof.sum.seconds[DL_PHASE_KICK] += dl__clock() - t0;
}

/* ---- the step loop: batches of steps in one parallel region ----
 *
 * A batch runs K consecutive steps between two protocol events (the protocol does
 * nothing inside a batch: see dl__steps_to_event) in one parallel region, with two
 * barriers per step:
 *   A  every block: the previous step's cross-block forces, then kick–drift, which also
 *      writes the next force pass's body forces (all on the block's own grains, so no
 *      barrier between them);
 *   -- barrier --
 *      every thread reads all blocks' displacements and takes the same decision:
 *      stop (a non-finite or escaped grain), rebuild (one thread, between two more
 *      barriers: rare), or go on;
 *   B  every block: walls, pairs (a thread's blocks in reverse order);
 *   -- barrier --
 *      every thread reads all blocks' overlaps and takes the same decision.
 * The blocks are fixed and each loop over them is independent, so the bits do not
 * depend on the thread count. The barriers are our own (a 64-byte flag per thread,
 * release/acquire; a short spin, then a futex sleep: team.h): libgomp's cost 1.5 µs each
 * on the 2-core benchmark host, a fork 3 µs, i.e. 9 µs of a 77 µs step with four
 * barriers and a region per step (docs/DESIGN-notes.md, "The step loop", "The
 * barrier"). Dilation factors of the batch's steps are
 * computed before the region and passed to the kernels, so no thread reads a factor
 * that another one is moving on. */

struct dl__batch {
  int64_t K, step0;
  int nt, team; /* threads the split is for; the team that ran (when smaller) */
  int pending0, dil, prof, drag;
  int stop;     /* set by the master: 0 none, 1 unstable, 2 rebuild failed, 3 overlap */
  int64_t done; /* steps begun (set by the master) */
  enum dl_status st;
  struct dl_error *err;
  const struct dl__fac *fac;
  int split[2][DL_MAX_TEAM + 1]; /* block split of even and odd steps (see dl__rebalance) */
  struct dl__barrier bar;
};

static void dl__batch_run(struct dl_sim *s, struct dl__batch *bx, const int t, const int nt) {
  const int master = t == 0, dil = bx->dil, prof = bx->prof;
  int64_t epoch = 0, it;
  if (nt != bx->nt) { /* a smaller team than asked for (OMP_THREAD_LIMIT, dynamic teams) */
    if (master) {
      dl__split_even(bx->split[0], nt);
      dl__split_even(bx->split[1], nt);
      bx->team = nt;
    }
    dl__bar(&bx->bar, t, nt, &epoch);
  }
  const dl__force_fn gk = s->derived.grain_force, pk = s->derived.pair_force;
  const double lim = DL_OVERLAP_LIMIT * s->scene.diameter;
  int stop = 0;
  double t0 = prof && master ? dl__clock() : 0.0, t1;
  for (it = 0; it < bx->K; it++) {
    const struct dl__fac *fc = &bx->fac[it];
    const int pending = it > 0 ? 1 : bx->pending0;
    const int *split = bx->split[it & 1];
    const int b0 = split[t], b1 = split[t + 1];
    const double ca = prof ? dl__clock() : 0.0;
    for (int b = b0; b < b1; b++) {
      if (it > 0) dl__force_cross_block(s, b);
      dl__kick_drift_b(s, b, pending, dil, bx->drag, fc->s);
    }
    const double cb = prof ? dl__clock() : 0.0;
    dl__bar(&bx->bar, t, nt, &epoch);
    if (prof && master) {
      t1 = dl__clock();
      s->prof.sum.seconds[DL_PHASE_KICK_DRIFT] += t1 - t0;
      t0 = t1;
    }
    if (master) {
      int *next = bx->split[(it + 1) & 1];
      memcpy(next, split, (size_t)(nt + 1) * sizeof *next);
      if (nt > 1 && (bx->step0 + it) % DL_BALANCE_EVERY == DL_BALANCE_EVERY - 1)
        dl__rebalance(s, next, nt);
    }
    double maxd2 = 0.0;
    int bad = 0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      if (s->scratch.bdisp2[b] > maxd2) maxd2 = s->scratch.bdisp2[b];
      bad |= s->scratch.bbad[b];
    }
    if (bad) {
      stop = 1;
      break;
    }
    if (dl__neighbor_stale(s, fc->s, maxd2)) {
      dl__bar(&bx->bar, t, nt, &epoch); /* everyone has read what the rebuild moves */
      if (master) {
        s->state.step = bx->step0 + it + 1;
        s->derived.s = fc->s;
        s->derived.inv_s = fc->inv_s;
        s->derived.sdot = fc->sdot;
        bx->st = dl__neighbor_build(s, bx->err);
        if (bx->st == DL_OK) dl__body_init(s, 0, s->state.n, bx->drag); /* in the new order */
        s->prof.sum.builds++;
      }
      dl__bar(&bx->bar, t, nt, &epoch);
      if (bx->st != DL_OK) {
        stop = 2;
        break;
      }
    }
    if (prof && master) {
      t1 = dl__clock();
      s->prof.sum.seconds[DL_PHASE_NEIGHBOR] += t1 - t0;
      t0 = t1;
    }
    const double cc = prof ? dl__clock() : 0.0;
    const int meas = nt > 1 && ((bx->step0 + it) & 3) == 0; /* time blocks 1 step in 4 */
    /* the blocks in reverse order: the kick-drift sweep ended with the last one, whose
     * data is the freshest in cache (blocks are independent: the order changes no bit) */
    for (int b = b1 - 1; b >= b0; b--) {
      const double ta = meas ? dl__ticks() : 0.0;
      if (prof) {
        double a = dl__clock();
        gk(s, b, fc);
        double c = dl__clock();
        pk(s, b, fc);
        s->prof.block[b][0] += c - a;
        s->prof.block[b][1] += dl__clock() - c;
      } else {
        gk(s, b, fc);
        pk(s, b, fc);
      }
      if (meas)
        atomic_store_explicit(&s->team.ticks[b],
                              atomic_load_explicit(&s->team.ticks[b], memory_order_relaxed) +
                                  (dl__ticks() - ta),
                              memory_order_relaxed);
    }
    if (prof && nt > 1) {
      s->prof.thread[t][0] += (cb - ca) + (dl__clock() - cc);
      s->prof.thread[t][1] += b1 - b0;
    }
    if (prof && master) t0 = dl__clock();
    dl__bar(&bx->bar, t, nt, &epoch);
    double maxd = 0.0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      if (s->scratch.bmaxd[b] > maxd) maxd = s->scratch.bmaxd[b];
      if (s->scratch.bwall[b] > maxd) maxd = s->scratch.bwall[b];
    }
    if (prof && master) {
      t1 = dl__clock();
      s->prof.sum.seconds[DL_PHASE_REDUCE] += t1 - t0;
      t0 = t1;
    }
    if (maxd > lim) {
      stop = 3;
      break;
    }
  }
  if (master) {
    bx->stop = stop;
    bx->done = stop ? it + 1 : it;
  }
}

static enum dl_status dl__steps_team(struct dl_sim *s, int64_t K, int nt, struct dl_error *err);

/* K steps with the team dl__team_pick chooses; a probe of the other team size runs the
 * first steps only, the rest with the size in use (where a batch is cut changes no bit:
 * dl_sim_advance cuts batches at every protocol event). */
enum dl_status dl__steps(struct dl_sim *s, int64_t K, struct dl_error *err) {
  int64_t k = K;
  const int nt = dl__team_pick(s, dl__team_size(s), &k);
  enum dl_status st = dl__steps_team(s, k, nt, err);
  if (st != DL_OK || k == K) return st;
  k = K - k;
  return dl__steps_team(s, k, dl__team_pick(s, dl__team_size(s), &k), err);
}

static enum dl_status dl__steps_team(struct dl_sim *s, int64_t K, const int nt, struct dl_error *err) {
  if (!s->scratch.fac) {
    s->scratch.fac = malloc(DL_BATCH * sizeof *s->scratch.fac);
    if (!s->scratch.fac) return dl_error_set(err, DL_ERR_NOMEM, "out of memory for the step batch");
  }
  for (int64_t k = 0; k < K; k++) dl__factor_at(s, s->state.step + 1 + k, &s->scratch.fac[k]);
  struct dl__batch *bx = aligned_alloc(64, sizeof *bx);
  if (!bx) return dl_error_set(err, DL_ERR_NOMEM, "out of memory for the step batch");
  memset(bx, 0, sizeof *bx);
  bx->K = K;
  bx->step0 = s->state.step;
  bx->pending0 = s->scratch.kick_pending;
  bx->dil = (s->scene.effects & DL_EFFECT_DILATION) != 0;
  bx->prof = s->prof.on;
  bx->drag = dl__drag_on(s);
  bx->st = DL_OK;
  bx->err = err;
  bx->fac = s->scratch.fac;
  dl__team_begin(s, nt, bx->split[0]);
  dl__bar_init(&bx->bar, s, nt);
  bx->nt = bx->team = nt;
  dl__f4_load(s); /* the step works on the packed sums; fx, fy, tq again at the end */
  if (nt > 1) {
#pragma omp parallel num_threads(nt)
    dl__batch_run(s, bx, omp_get_thread_num(), omp_get_num_threads());
  } else {
    dl__batch_run(s, bx, 0, 1);
  }
  dl__team_end(s, bx->split[bx->done & 1], bx->team == nt);
  dl__bar_fini(&bx->bar, s);
  dl__team_account(s, nt, bx->done);
  const int stop = bx->stop;
  const int64_t done = bx->done, bx_step0 = bx->step0; /* the master's rebuilds set s->state.step */
  const enum dl_status bst = bx->st;
  free(bx);
  s->state.step = bx_step0 + done;
  if (done > 0) {
    s->derived.s = s->scratch.fac[done - 1].s;
    s->derived.inv_s = s->scratch.fac[done - 1].inv_s;
    s->derived.sdot = s->scratch.fac[done - 1].sdot;
  }
  s->scratch.kick_pending = 0;
  if (s->prof.on) s->prof.sum.steps += done;
  /* stopped before its force pass (unstable, failed rebuild): fx, fy, tq keep the forces
   * of the batch's start (the sums hold body forces only); the state is a post-mortem */
  if (stop == 1) return dl__unstable(s, err);
  if (stop == 2) return bst;
  dl__force_cross(s); /* the last step's cross-block forces */
  dl__f4_store(s);
  double maxd = 0.0, maxw = 0.0;
  long nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    if (s->scratch.bmaxd[b] > maxd) maxd = s->scratch.bmaxd[b];
    if (s->scratch.bwall[b] > maxw) maxw = s->scratch.bwall[b];
    nc += s->scratch.bcontact[b];
  }
  s->state.ncontact = nc;
  s->state.max_overlap = maxd > maxw ? maxd : maxw;
  if (maxd > DL_OVERLAP_LIMIT * s->scene.diameter) return dl__overlap_error(s, maxd, err);
  if (maxw > DL_OVERLAP_LIMIT * s->scene.diameter) return dl__wall_overlap_error(s, maxw, err);
  s->scratch.kick_pending = 1;
  return DL_OK;
}

