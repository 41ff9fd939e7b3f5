/* force.c — the force pass: walls and grain–grain contacts.
 *
 * The pass is contact-centric and deterministic at any thread count. Memory slots are
 * cut into DL_NBLOCK fixed blocks. Each grain's sum starts with its body forces
 * (gravity, drag), written by the kick-drift sweep (integrator.c). For each block, one thread
 * (a) adds the wall contacts of the block's grains, then (b) walks the block's pairs
 * (i in the block, i < j) in list order, adding each contact force to i and, when j is
 * in the same block, to j; a pair whose j lies in a later block stores its force on j in
 * a cross-pair slot instead. After all blocks, (c) the cross-pair forces are added in
 * pair order. Every grain's force is therefore summed in an order fixed by the pair list
 * alone, whichever thread ran which block.
 *
 * The scene's effects choose one of the kernel variants below once, at set-up
 * (dl__force_select): an effect that is absent is compiled out, not tested per contact.
 * Every variant exists once per instruction-set path (isa.h), chosen at the same time. */
#include <math.h>
#include <string.h>

#include "contact_law.h"
#include "force.h"
#include "isa.h"
#include "sim.h"

/* The flags `fl` of a kernel variant are the scene's effects themselves (DL_EFFECT_*,
 * dilato/scene.h), those of them the force kernels read: see dl__force_flags. */

/* One wall's contact with grain k (wall a compile-time constant once inlined): its force
 * and torque added to the grain's sums, its spring advanced (or cleared out of contact),
 * the largest overlap kept; the law and its geometry from contact_law.h. */
static inline __attribute__((always_inline)) void dl__wall_one(
    struct dl_sim *restrict s, long k, const int wall, const double x, const double y,
    const double r, const double rdot, double *fx, double *fy, double *tq, double *dmax,
    double *zw, const int fl) {
  const int damp = fl & DL_EFFECT_NORMAL_DAMPING, clamp = fl & DL_EFFECT_CLAMP;
  const int wfric = fl & DL_EFFECT_WALL_FRICTION, cut = !(fl & DL_EFFECT_SLIP_NEVER);
  const int ktr = fl & DL_EFFECT_KT_REFF;
  const double d = dl_law_wall_overlap(wall, x, y, r, s->scene.width);
  if (d > 0.0) {
    if (d > *dmax) *dmax = d;
    const double fn = dl_law_normal(s->derived.kn2R, s->derived.etaR2, r, d,
                                    dl_law_wall_normal_rate(wall, s->state.vx[k], s->state.vy[k], rdot),
                                    damp, clamp);
    dl_law_wall_add_normal(wall, fn, fx, fy); /* dl_law_wall_add in its two parts */
    if (wfric) {
      /* k_t, or 2 k_t r_eff / R with the wall's r_eff = r (contact.kt_scaling) */
      const double ft = dl_law_tangential(dl_law_tangential_stiffness(s->derived.kt, s->derived.kt2R, r, ktr),
                                          s->derived.muw, fn, &zw[wall],
                                          dl_law_wall_tangential_velocity(wall, s->state.vx[k], s->state.vy[k],
                                                                          s->state.w[k], r),
                                          s->derived.dt, cut);
      dl_law_wall_add_tangential(wall, ft, r, fx, fy, tq);
    }
  } else if (wfric) {
    zw[wall] = 0.0;
  }
}

/* Wall contacts of grain k, added to its body forces (only grains of the wall list,
 * those that can reach a wall before the next neighbour build): the floor, the left wall,
 * the right wall, in this order (the summation order). */
static inline __attribute__((always_inline)) double dl__wall_grain(struct dl_sim *restrict s,
                                                                   long k, const double sdot,
                                                                   const int fl) {
  /* the variant's effects (compile-time constants once inlined) */
  const int dil = fl & DL_EFFECT_DILATION, wfric = fl & DL_EFFECT_WALL_FRICTION;
  double dmax = 0.0;
  const double x = s->state.x[k], y = s->state.y[k], r = s->derived.r[k];
  const double rdot = dil ? dl_law_wall_growth(s->state.r0[k], sdot) : 0.0;
  double fx = s->scratch.f4[k][0], fy = s->scratch.f4[k][1], tq = s->scratch.f4[k][2];
  double *zw = wfric ? s->state.zw + 3 * k : NULL;
  dl__wall_one(s, k, DL_LAW_FLOOR, x, y, r, rdot, &fx, &fy, &tq, &dmax, zw, fl);
  dl__wall_one(s, k, DL_LAW_LEFT, x, y, r, rdot, &fx, &fy, &tq, &dmax, zw, fl);
  dl__wall_one(s, k, DL_LAW_RIGHT, x, y, r, rdot, &fx, &fy, &tq, &dmax, zw, fl);
  s->scratch.f4[k] = (dl_v4){fx, fy, tq, 0.0};
  return dmax;
}

/* v where keep is 1, +0.0 where it is 0 (a select on the bits). */
static inline __attribute__((always_inline)) double dl__keep(double v, int keep) {
  int64_t b;
  memcpy(&b, &v, sizeof b);
  b &= -(int64_t)keep;
  memcpy(&v, &b, sizeof v);
  return v;
}

/* Pass 1 of dl__pairs: the force of every candidate pair p0..p1-1 of the Verlet list,
 * zero for a pair out of contact (its spring is cleared). Straight-line arithmetic with
 * selects on restrict pointers, so the compiler vectorises it (the grain data is
 * gathered through the pair's ends); IEEE sqrt, division and selects are exact per lane,
 * so the bits do not depend on the vector width. Out-of-contact lanes give +0.0, and
 * adding +0.0 to a force sum changes no bit (a sum that starts at +0.0 or a nonzero value
 * is never -0.0 in round-to-nearest), so the sums equal those over the contacts alone. */
static inline __attribute__((always_inline)) int64_t dl__pair_forces_g(
    long p0, long p1, const int32_t *restrict pi, const int32_t *restrict pj,
    const double *restrict x, const double *restrict y, const double *restrict r,
    const double *restrict vx, const double *restrict vy, const double *restrict w,
    const double *restrict r0, const double *restrict preff, const double *restrict pireff,
    double *restrict zeta, double *restrict oti, double *restrict otj, double *restrict ofx,
    double *restrict ofy, long *restrict ncontact, const double sf, const double isf,
    const double sdot, const double kn2R, const double etaR2, const double mu, const double kt,
    const double kt2R, const double dt, const int fl) {
  const int damp = fl & DL_EFFECT_NORMAL_DAMPING, clamp = fl & DL_EFFECT_CLAMP;
  const int dil = fl & DL_EFFECT_DILATION, fric = fl & DL_EFFECT_FRICTION;
  const int cut = !(fl & DL_EFFECT_SLIP_NEVER), ktr = fl & DL_EFFECT_KT_REFF;
  int64_t m = 0; /* largest overlap, as the bits of a positive double (monotone) */
  long nc = 0;
  for (long p = p0; p < p1; p++) {
    const long u = p - p0, i = pi[p], j = pj[p];
    /* with dilation r = r0 · s exactly (the drift sets it so): recomputed from the
     * r0 the damping term reads anyway, two element loads fewer per pair */
    const double r0i = dil ? r0[i] : 0.0, r0j = dil ? r0[j] : 0.0;
    const double ri = dil ? r0i * sf : r[i], rj = dil ? r0j * sf : r[j];
    const double dx = x[j] - x[i], dy = y[j] - y[i], rs = ri + rj;
    double nx, ny, delta;
    const int in = dl_law_pair_geometry(dx, dy, rs, &nx, &ny, &delta);
    double dvx = 0.0, dvy = 0.0, ddelta = 0.0;
    if (damp || fric) {
      dvx = vx[j] - vx[i];
      dvy = vy[j] - vy[i];
    }
    if (damp) ddelta = dl_law_pair_normal_rate(dvx, dvy, nx, ny, r0i, r0j, sdot, dil);
    /* r_eff = r0_eff · s and 1/r_eff = (1/r0_eff) · (1/s), per pair from neighbor.c */
    const double fn = dl_law_pair_normal(kn2R, etaR2, preff[p], pireff[p], sf, isf, delta, ddelta, damp, clamp);
    double fjx, fjy; /* the force on j: dl_law_pair_force in its two parts */
    dl_law_pair_normal_force(fn, nx, ny, &fjx, &fjy);
    if (fric) {
      const double vt = dl_law_pair_tangential_velocity(dvx, dvy, nx, ny, w[i], ri, w[j], rj);
      double z = zeta[p]; /* a local: a pointer into zeta would cost the vectorisation */
      /* k_t, or 2 k_t r_eff / R with the normal law's r_eff = r0_eff · s (kt_scaling) */
      const double kte = dl_law_tangential_stiffness(kt, kt2R, dl_law_pair_reff(preff[p], sf), ktr);
      const double ft = dl_law_tangential(kte, mu, fn, &z, vt, dt, cut);
      zeta[p] = in ? z : 0.0;
      dl_law_pair_add_tangential(ft, nx, ny, &fjx, &fjy);
      oti[u] = in ? dl_law_pair_torque(ri, ft) : 0.0;
      otj[u] = in ? dl_law_pair_torque(rj, ft) : 0.0;
    }
    /* "in ? f : +0.0" done on the bits (x & -1 = x, x & 0 = +0.0): written as a ternary,
     * gcc 12 pushed the condition into the velocity gathers of the frictionless variants
     * (masked gathers it cannot emulate) and left them scalar */
    ofx[u] = dl__keep(fjx, in);
    ofy[u] = dl__keep(fjy, in);
    int64_t bits;
    memcpy(&bits, &delta, sizeof bits);
    bits = in ? bits : 0;
    m = bits > m ? bits : m;
    nc += in;
  }
  *ncontact = nc;
  return m;
}

/* One block: grains bstart[b]..bstart[b+1]-1. dl__grains adds the wall contacts to the
 * sums (started with the body forces by the kick-drift sweep); dl__pairs then walks the
 * block's pairs (i in the block, i < j) in chunks of DL_CHUNK grains, in two passes per
 * chunk:
 *   1. every candidate pair's force and torques (vectorised, dl__pair_forces_g);
 *   2. their accumulation onto the grains in list order — the fixed summation order.
 * A pair whose j lies in a later block leaves its force on j in a cross slot. */
static inline __attribute__((always_inline)) void dl__grains(struct dl_sim *restrict s, int b,
                                                             const struct dl__fac *fc,
                                                             const int fl) {
  double dw = 0.0;
  for (long q = s->nbr.wstart[b]; q < s->nbr.wstart[b + 1]; q++) {
    double d = dl__wall_grain(s, s->nbr.wl[q], fc->sdot, fl);
    if (d > dw) dw = d;
  }
  s->scratch.bwall[b] = dw;
}

typedef double dl_v4u __attribute__((vector_size(32), aligned(8))); /* unaligned loads */
typedef int64_t dl_m4 __attribute__((vector_size(32)));

/* One pair's force on its ends, from its row (f_x, f_y, τ_i, τ_j) (the force on j):
 * i gets (−f_x, −f_y, τ_i), j (f_x, f_y, τ_j), or j's share goes to the pair's cross
 * slot when j lies in a later block. The padding lane of the sums collects the other
 * torque: finite, never read. */
static inline __attribute__((always_inline)) void dl__accumulate(
    dl_v4 *restrict f4, const dl_v4 row, const long i, const long j, const long k1,
    const int32_t *restrict cs,
    double *restrict cfx, double *restrict cfy, double *restrict ctq) {
  const dl_m4 neg = {INT64_MIN, INT64_MIN, 0, 0};
  f4[i] += (dl_v4)((dl_m4)row ^ neg); /* exact negation of f_x, f_y (a sign flip) */
  if (j < k1) {
    f4[j] += __builtin_shufflevector(row, row, 0, 1, 3, 2);
  } else {
    const long c = *cs;
    cfx[c] = row[0];
    cfy[c] = row[1];
    ctq[c] = row[3];
  }
}

static inline __attribute__((always_inline)) void dl__pairs(struct dl_sim *restrict s, int b,
                                                            const struct dl__fac *fc,
                                                            const int fl) {
  const long k0 = s->nbr.bstart[b], k1 = s->nbr.bstart[b + 1];

  const double *restrict x = s->state.x, *restrict y = s->state.y, *restrict r = s->derived.r;
  const double *restrict vx = s->state.vx, *restrict vy = s->state.vy, *restrict w = s->state.w;
  const double *restrict r0 = s->state.r0;
  const double *restrict preff = s->nbr.preff0, *restrict pireff = s->nbr.pireff0;
  double *restrict zeta = s->state.zeta;
  const int32_t *restrict pi = s->state.pi, *restrict pj = s->state.pj;
  const int32_t *restrict pstart = s->nbr.pstart, *restrict cslot = s->nbr.cslot;
  double *restrict cfx = s->scratch.cfx, *restrict cfy = s->scratch.cfy,
                   *restrict ctq = s->scratch.ctq;
  const double kn2R = s->derived.kn2R, etaR2 = s->derived.etaR2, kt = s->derived.kt,
               kt2R = s->derived.kt2R, mu = s->derived.mu, dt = s->derived.dt;
  const double sdot = fc->sdot, sf = fc->s, isf = fc->inv_s;
  const long q0 = (long)b * s->scratch.c_cap;
  /* this block's scratch: the forces of one chunk's pairs */
  double *restrict ofx = s->scratch.c_fx + q0, *restrict ofy = s->scratch.c_fy + q0;
  double *restrict oti = s->scratch.c_ti + q0, *restrict otj = s->scratch.c_tj + q0;

  /* the block's force sums, packed (fx, fy, tq, 0) per grain: one vector add per pair end
   * instead of three scalar read-modify-writes (lane-wise IEEE adds: the same bits;
   * a - b and a + (-b) are the same operation) */
  dl_v4 *restrict f4 = s->scratch.f4; /* started by dl__grains (body forces and walls) */

  const int fric = fl & DL_EFFECT_FRICTION;
  int64_t maxbits = 0;
  long ncontact = 0;
  for (long g0 = k0; g0 < k1; g0 += DL_CHUNK) {
    const long g1 = g0 + DL_CHUNK < k1 ? g0 + DL_CHUNK : k1;
    const long p0 = pstart[g0], p1 = pstart[g1];
    long nc;
    const int64_t mb = dl__pair_forces_g(p0, p1, pi, pj, x, y, r, vx, vy, w, r0, preff, pireff,
                                         zeta, oti, otj, ofx, ofy, &nc, sf, isf, sdot, kn2R,
                                         etaR2, mu, kt, kt2R, dt, fl);
    if (mb > maxbits) maxbits = mb;
    ncontact += nc;
    /* accumulate in list order (force on j: +f, on i: -f), on the packed sums: four
     * pairs at a time, their (f_x, f_y, τ_i, τ_j) rows made by a 4×4 transpose of the
     * scratch vectors (shuffles are exact: the same values as element loads) */
    long p = p0;
    for (; p + 4 <= p1; p += 4) {
      const long u = p - p0;
      const dl_v4 X = *(const dl_v4u *)&ofx[u], Y = *(const dl_v4u *)&ofy[u];
      const dl_v4 TI = fric ? *(const dl_v4u *)&oti[u] : (dl_v4){0.0, 0.0, 0.0, 0.0};
      const dl_v4 TJ = fric ? *(const dl_v4u *)&otj[u] : (dl_v4){0.0, 0.0, 0.0, 0.0};
      const dl_v4 t0 = __builtin_shufflevector(X, Y, 0, 4, 2, 6);   /* x0 y0 x2 y2 */
      const dl_v4 t1 = __builtin_shufflevector(X, Y, 1, 5, 3, 7);   /* x1 y1 x3 y3 */
      const dl_v4 t2 = __builtin_shufflevector(TI, TJ, 0, 4, 2, 6); /* i0 j0 i2 j2 */
      const dl_v4 t3 = __builtin_shufflevector(TI, TJ, 1, 5, 3, 7); /* i1 j1 i3 j3 */
      const dl_v4 row[4] = {__builtin_shufflevector(t0, t2, 0, 1, 4, 5),
                            __builtin_shufflevector(t1, t3, 0, 1, 4, 5),
                            __builtin_shufflevector(t0, t2, 2, 3, 6, 7),
                            __builtin_shufflevector(t1, t3, 2, 3, 6, 7)};
      for (int q = 0; q < 4; q++)
        dl__accumulate(f4, row[q], pi[p + q], pj[p + q], k1, cslot + p + q, cfx, cfy, ctq);
    }
    for (; p < p1; p++) {
      const long u = p - p0;
      const double ti = fric ? oti[u] : 0.0, tj = fric ? otj[u] : 0.0;
      dl__accumulate(f4, (dl_v4){ofx[u], ofy[u], ti, tj}, pi[p], pj[p], k1, cslot + p, cfx, cfy,
                     ctq);
    }
  }
  double maxd;
  memcpy(&maxd, &maxbits, sizeof maxd);
  s->scratch.bcontact[b] = ncontact;
  s->scratch.bmaxd[b] = maxd;
}

/* Kernel variants. The pair passes depend on 6 effects (damping, friction, dilation,
 * clamp, slip rule, k_t scaling), the wall passes on 6 (damping, wall friction, dilation,
 * clamp, slip rule, k_t scaling): variant k (0..63) has the flags DL__KFL(k, its friction
 * effect). This macro is the one mapping between variant numbers and flags: the variants
 * are compiled from it and dl__force_select looks the scene's flags up in it. The slip
 * rule and the k_t scaling are properties of the spring, so a pass without friction has
 * neither: its variants with those bits are not compiled (their slots hold NULL) and
 * dl__kernel_index drops the bits first, which leaves 8 frictionless and 32 frictional
 * variants per pass and path. A block runs its wall variant, then its pair variant: the
 * summation order of DESIGN-notes.md. */
#define DL__KFL(k, fric)                                                                   \
  (((k)&1 ? DL_EFFECT_NORMAL_DAMPING : 0u) | ((k)&2 ? (fric) : 0u) |                       \
   ((k)&4 ? DL_EFFECT_DILATION : 0u) | ((k)&8 ? DL_EFFECT_CLAMP : 0u) |                    \
   ((k)&16 ? DL_EFFECT_SLIP_NEVER : 0u) | ((k)&32 ? DL_EFFECT_KT_REFF : 0u))
#define DL__NVAR 64
#define DL__PV(k, I, T)                                                                    \
  T static void dl__pairs_##I##k(struct dl_sim *s, int b, const struct dl__fac *fc) {       \
    dl__pairs(s, b, fc, DL__KFL(k, DL_EFFECT_FRICTION));                                   \
  }
#define DL__GV(k, I, T)                                                                    \
  T static void dl__grains_##I##k(struct dl_sim *s, int b, const struct dl__fac *fc) {      \
    dl__grains(s, b, fc, DL__KFL(k, DL_EFFECT_WALL_FRICTION));                             \
  }
/* Names are octal literals 00..077, after the instruction-set path (isa.h): the low digit
 * holds damping (1), friction (2) and dilation (4), the high one clamp (1), the slip rule
 * (2) and the k_t scaling (4). Without friction (low digit 0, 1, 4, 5) only the clamp
 * varies; with it (2, 3, 6, 7) everything. */
#define DL__NOFRIC(M, a, I, T) M(a##0, I, T) M(a##1, I, T) M(a##4, I, T) M(a##5, I, T)
#define DL__FRIC(M, a, I, T) M(a##2, I, T) M(a##3, I, T) M(a##6, I, T) M(a##7, I, T)
#define DL__XV(M, I, T)                                                                    \
  DL__NOFRIC(M, 0, I, T) DL__NOFRIC(M, 01, I, T) DL__FRIC(M, 0, I, T) DL__FRIC(M, 01, I, T) \
  DL__FRIC(M, 02, I, T) DL__FRIC(M, 03, I, T) DL__FRIC(M, 04, I, T) DL__FRIC(M, 05, I, T)   \
  DL__FRIC(M, 06, I, T) DL__FRIC(M, 07, I, T)
#define DL__PE(k, I, T) [k] = dl__pairs_##I##k,
#define DL__GE(k, I, T) [k] = dl__grains_##I##k,
DL__XV(DL__PV, base_, ) DL__XV(DL__GV, base_, )
#if DL_ISA_DISPATCH
DL__XV(DL__PV, avx2_, DL_TARGET_AVX2) DL__XV(DL__GV, avx2_, DL_TARGET_AVX2)
DL__XV(DL__PV, avx512_, DL_TARGET_AVX512) DL__XV(DL__GV, avx512_, DL_TARGET_AVX512)
static const dl__force_fn dl__pair_variants[DL_NISA][DL__NVAR] = {
    {DL__XV(DL__PE, base_, )}, {DL__XV(DL__PE, avx2_, )}, {DL__XV(DL__PE, avx512_, )}};
static const dl__force_fn dl__grain_variants[DL_NISA][DL__NVAR] = {
    {DL__XV(DL__GE, base_, )}, {DL__XV(DL__GE, avx2_, )}, {DL__XV(DL__GE, avx512_, )}};
#else
static const dl__force_fn dl__pair_variants[1][DL__NVAR] = {{DL__XV(DL__PE, base_, )}};
static const dl__force_fn dl__grain_variants[1][DL__NVAR] = {{DL__XV(DL__GE, base_, )}};
#endif

unsigned dl__force_flags(const struct dl_sim *s) {
  const unsigned read = DL__KFL(DL__NVAR - 1u, DL_EFFECT_FRICTION) | DL_EFFECT_WALL_FRICTION;
  unsigned fl = s->scene.effects & read;
  if (!(s->scene.eta > 0.0)) fl &= ~(unsigned)DL_EFFECT_NORMAL_DAMPING; /* η = 0: no term */
  return fl;
}

/* The variant whose flags are fl's, among those made with friction effect fric. */
static unsigned dl__kernel_index(unsigned fl, unsigned fric) {
  unsigned want = fl & DL__KFL(DL__NVAR - 1u, fric);
  if (!(want & fric)) /* no spring: no slip rule, no k_t scaling */
    want &= ~(unsigned)(DL_EFFECT_SLIP_NEVER | DL_EFFECT_KT_REFF);
  unsigned k = 0;
  while (k < DL__NVAR - 1u && DL__KFL(k, fric) != want) k++;
  return k;
}

void dl__force_select(unsigned fl, int isa, dl__force_fn *grains, dl__force_fn *pairs) {
  if (!DL_ISA_DISPATCH || isa < 0 || isa >= DL_NISA) isa = DL_ISA_BASE;
  *pairs = dl__pair_variants[isa][dl__kernel_index(fl, DL_EFFECT_FRICTION)];
  *grains = dl__grain_variants[isa][dl__kernel_index(fl, DL_EFFECT_WALL_FRICTION)];
}

/* Add the cross-block forces, in pair order (the summation order is part of the
 * numerical definition; see the file comment). */
void dl__force_cross(struct dl_sim *s) {
  for (int b = 0; b < DL_NBLOCK; b++) dl__force_cross_block(s, b);
}

/* The cross-block forces on the grains of block b, in pair order: the cross slots are
 * grouped by the block of j (stably), so blocks can be done in parallel and every grain
 * still receives them in the serial order. */
void dl__force_cross_block(struct dl_sim *s, int b) {
  const int32_t *restrict xd = s->nbr.xdst, *restrict xj = s->nbr.xdst_j;
  const double *restrict cfx = s->scratch.cfx, *restrict cfy = s->scratch.cfy,
                         *restrict ctq = s->scratch.ctq;
  dl_v4 *restrict f4 = s->scratch.f4;
  for (long q = s->nbr.xdst_start[b]; q < s->nbr.xdst_start[b + 1]; q++) {
    const long c = xd[q], j = xj[q];
    f4[j] += (dl_v4){cfx[c], cfy[c], ctq[c], 0.0};
  }
}
