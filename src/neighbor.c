/* neighbor.c — cell grid, spatial sort and the Verlet pair list with tangential history.
 *
 * At every rebuild the grains are re-ordered in memory by cell (row-major, stable
 * counting sort, so the new order is a pure function of the old order and the
 * positions), and the pair list is rebuilt with a half stencil (own cell, right cell,
 * the three cells above) so that every pair has i < j and each grain's pairs come out
 * in increasing j. Contacts that carry a tangential spring (ζ ≠ 0) are moved over to
 * the new list by a bucket merge in O(N + contacts); a contact whose ζ is 0 needs no
 * carrying since a new contact starts from ζ = 0 (ζ is symmetric under i ↔ j).
 *
 * The list stays valid while no pair outside it can touch: a pair outside was at least
 * `skin` apart (surface to surface) at the build; it can close by twice the largest
 * displacement plus the growth of both radii, so the list is stale once
 *     2 max|x − x_ref| + 2 r0_max (s − s_build) >= skin.
 * The blocks and cross-pair list of the deterministic force pass (force.c) are derived
 * from the pair list here too. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact_law.h"
#include "force.h"
#include "sim.h"

static int dl__grow(void **p, long *cap, long need, size_t elem) {
  if (need <= *cap) return 0;
  long nc = *cap > 0 ? *cap : 1024;
  while (nc < need) nc *= 2;
  void *q = realloc(*p, (size_t)nc * elem);
  if (!q) return -1;
  *p = q;
  *cap = nc;
  return 0;
}

int dl__neighbor_stale(const struct dl_sim *s, double sfac, double maxdisp2) {
  double grow = sfac > s->state.s_build ? 2.0 * s->derived.rmax0 * (sfac - s->state.s_build) : 0.0;
  return 2.0 * sqrt(maxdisp2) + grow >= s->scene.skin;
}

/* Permute one per-grain double array into the new order. */
static void dl__permute_d(double *a, double *tmp, const int32_t *order, long n) {
  if (n <= 0) return;
  for (long k = 0; k < n; k++) tmp[k] = a[order[k]];
  memcpy(a, tmp, (size_t)n * sizeof *a);
}

/* The force block holding memory slot k. */
static int dl__block_of(const struct dl_sim *s, long k) {
  int b = 0;
  while (b + 1 < DL_NBLOCK && k >= s->nbr.bstart[b + 1]) b++;
  return b;
}

enum dl_status dl__neighbor_index(struct dl_sim *s, struct dl_error *err) {
  const long n = s->state.n;
  if (dl__grow((void **)&s->nbr.pstart, &s->nbr.pstart_cap, n + 1, sizeof *s->nbr.pstart))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  long p = 0;
  for (long i = 0; i <= n; i++) {
    while (p < s->state.npair && s->state.pi[p] < i) p++;
    s->nbr.pstart[i] = (int32_t)p;
  }
  for (int b = 0; b <= DL_NBLOCK; b++) s->nbr.bstart[b] = (long)((int64_t)n * b / DL_NBLOCK);
  long nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    long end = s->nbr.bstart[b + 1];
    for (long q = s->nbr.pstart[s->nbr.bstart[b]]; q < s->nbr.pstart[end]; q++)
      if (s->state.pj[q] >= end) nc++;
  }
  /* pair-force scratch of the force pass: one chunk of DL_CHUNK grains per block at a
   * time, sized for the chunk with the most candidate pairs (so that it stays in L1) */
  {
    long cmax = 1;
    for (int b = 0; b < DL_NBLOCK; b++)
      for (long g0 = s->nbr.bstart[b]; g0 < s->nbr.bstart[b + 1]; g0 += DL_CHUNK) {
        long g1 = g0 + DL_CHUNK < s->nbr.bstart[b + 1] ? g0 + DL_CHUNK : s->nbr.bstart[b + 1];
        long c = s->nbr.pstart[g1] - s->nbr.pstart[g0];
        if (c > cmax) cmax = c;
      }
    if (cmax > s->scratch.c_cap) {
      long c2 = cmax + cmax / 4 + 16;
      double **dv[] = {&s->scratch.c_fx, &s->scratch.c_fy, &s->scratch.c_ti, &s->scratch.c_tj};
      for (size_t q = 0; q < sizeof dv / sizeof dv[0]; q++) {
        double *v = realloc(*dv[q], (size_t)(c2 * DL_NBLOCK) * sizeof *v);
        if (!v) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
        *dv[q] = v;
      }
      s->scratch.c_cap = c2;
    }
  }
  if (dl__grow((void **)&s->nbr.cross, &s->nbr.cross_cap, nc > 0 ? nc : 1, sizeof *s->nbr.cross))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  long cc = s->nbr.cross_cap;
  if (dl__grow((void **)&s->scratch.cfx, &s->scratch.cf_cap, cc, sizeof(double)) ||
      !(s->scratch.cfy = realloc(s->scratch.cfy, (size_t)s->scratch.cf_cap * sizeof(double))) ||
      !(s->scratch.ctq = realloc(s->scratch.ctq, (size_t)s->scratch.cf_cap * sizeof(double))))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  if (s->state.npair >= s->nbr.pderiv_cap) {
    long c2 = s->state.pair_cap > s->state.npair ? s->state.pair_cap : s->state.npair + 1;
    int32_t *cs = realloc(s->nbr.cslot, (size_t)c2 * sizeof *cs);
    if (cs) s->nbr.cslot = cs;
    double *a = realloc(s->nbr.preff0, (size_t)c2 * sizeof *a);
    if (a) s->nbr.preff0 = a;
    double *b2 = realloc(s->nbr.pireff0, (size_t)c2 * sizeof *b2);
    if (b2) s->nbr.pireff0 = b2;
    if (!cs || !a || !b2) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
    s->nbr.pderiv_cap = c2;
  }
  for (long q = 0; q < s->state.npair; q++) {
    double a = s->state.r0[s->state.pi[q]], b2 = s->state.r0[s->state.pj[q]];
    s->nbr.preff0[q] = dl_law_reff(a, b2);
    s->nbr.pireff0[q] = dl_law_inv_reff(a, b2);
    s->nbr.cslot[q] = -1;
  }
  /* wall list from the reference positions (saved state), so it is the same after a
   * resume: a grain outside it stays clear of the walls until the list is stale */
  if (dl__grow((void **)&s->nbr.wl, &s->nbr.wl_cap, n > 0 ? n : 1, sizeof *s->nbr.wl))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  {
    const double L = s->scene.width, skin = s->scene.skin;
    const double grow = 1.0 + ((s->scene.effects & DL_EFFECT_DILATION) ? s->scene.amplitude : 0.0);
    long nw = 0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      s->nbr.wstart[b] = nw;
      for (long k = s->nbr.bstart[b]; k < s->nbr.bstart[b + 1]; k++) {
        double rr = s->state.r0[k] * grow;
        if (s->state.xref[k] - rr < skin || L - s->state.xref[k] - rr < skin ||
            s->state.yref[k] - rr < skin)
          s->nbr.wl[nw++] = (int32_t)k;
      }
    }
    s->nbr.wstart[DL_NBLOCK] = nw;
  }
  nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    long end = s->nbr.bstart[b + 1];
    for (long q = s->nbr.pstart[s->nbr.bstart[b]]; q < s->nbr.pstart[end]; q++)
      if (s->state.pj[q] >= end) {
        s->nbr.cslot[q] = (int32_t)nc;
        s->nbr.cross[nc++] = (int32_t)q;
      }
  }
  s->nbr.ncross = nc;
  /* cross slots by the block of j (stable counting sort) */
  {
    int32_t *xd = realloc(s->nbr.xdst, (size_t)s->nbr.cross_cap * sizeof *xd);
    if (xd) s->nbr.xdst = xd;
    int32_t *xj = realloc(s->nbr.xdst_j, (size_t)s->nbr.cross_cap * sizeof *xj);
    if (xj) s->nbr.xdst_j = xj;
    if (!xd || !xj) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
    long cnt[DL_NBLOCK + 1] = {0};
    for (long c = 0; c < nc; c++) cnt[dl__block_of(s, s->state.pj[s->nbr.cross[c]]) + 1]++;
    for (int b = 0; b < DL_NBLOCK; b++) cnt[b + 1] += cnt[b];
    for (int b = 0; b <= DL_NBLOCK; b++) s->nbr.xdst_start[b] = cnt[b];
    for (long c = 0; c < nc; c++) {
      const long j = s->state.pj[s->nbr.cross[c]];
      const long q = cnt[dl__block_of(s, j)]++;
      xj[q] = (int32_t)j;
      xd[q] = (int32_t)c;
    }
  }
  return DL_OK;
}

enum dl_status dl__neighbor_build(struct dl_sim *s, struct dl_error *err) {
  const long n = s->state.n;
  const double L = s->scene.width, cell = s->nbr.cell, skin = s->scene.skin;
  const int fric = (s->scene.effects & DL_EFFECT_FRICTION) != 0;

  /* ---- grid extent ---- */
  double ymin = 0.0, ymax = 0.0;
  for (long k = 0; k < n; k++) {
    if (s->state.y[k] < ymin) ymin = s->state.y[k];
    if (s->state.y[k] > ymax) ymax = s->state.y[k];
  }
  if (!(ymax - ymin < 1e9))
    return dl_error_set(err, DL_ERR_UNSTABLE, "neighbour build: grain height %g is not finite or too large", ymax);
  long ncx = (long)floor(L / cell);
  if (ncx < 1) ncx = 1;
  const double cw = L / (double)ncx;
  long ncy = (long)floor((ymax - ymin) / cell) + 1;
  long ncell = ncx * ncy;
  if (ncy > INT32_MAX / ncx - 1) /* cell indices are int32: a grid that tall would overflow them */
    return dl_error_set(err, DL_ERR_UNSTABLE, "neighbour build: grain height %g needs a grid of %ld x %ld cells, "
                        "more than it can index", ymax, ncx, ncy);
  if (dl__grow((void **)&s->nbr.cell_start, &s->nbr.ncell_cap, ncell + 1,
               sizeof *s->nbr.cell_start))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory (%ld cells)", ncell);
  s->nbr.ncx = ncx;
  s->nbr.ncy = ncy;

  /* ---- stable counting sort by cell ---- */
  if (dl__grow((void **)&s->nbr.gcell, &s->nbr.gscratch_cap, n, sizeof *s->nbr.gcell) ||
      dl__grow((void **)&s->nbr.order, &s->nbr.order_cap, n, sizeof *s->nbr.order) ||
      dl__grow((void **)&s->nbr.newslot, &s->nbr.newslot_cap, n, sizeof *s->nbr.newslot) ||
      dl__grow((void **)&s->nbr.dtmp, &s->nbr.dtmp_cap, 3 * n, sizeof *s->nbr.dtmp))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
  int32_t *cs = s->nbr.cell_start;
  memset(cs, 0, (size_t)(ncell + 1) * sizeof *cs);
  for (long k = 0; k < n; k++) {
    long cx = (long)(s->state.x[k] / cw), cy = (long)((s->state.y[k] - ymin) / cell);
    if (cx < 0) cx = 0;
    if (cx >= ncx) cx = ncx - 1;
    if (cy < 0) cy = 0;
    if (cy >= ncy) cy = ncy - 1;
    s->nbr.gcell[k] = (int32_t)(cy * ncx + cx);
    cs[s->nbr.gcell[k] + 1]++;
  }
  for (long c = 0; c < ncell; c++) cs[c + 1] += cs[c];
  /* order[new] = old; newslot[old] = new (cell_start used as a running cursor) */
  for (long k = 0; k < n; k++) {
    int32_t c = s->nbr.gcell[k];
    long dst = cs[c]++;
    s->nbr.order[dst] = (int32_t)k;
    s->nbr.newslot[k] = (int32_t)dst;
  }
  for (long c = ncell; c > 0; c--) cs[c] = cs[c - 1];
  cs[0] = 0;

  /* ---- permute the per-grain arrays ---- */
  double *tmp = s->nbr.dtmp;
  double *arrs[] = {s->state.x,   s->state.y,       s->state.vx,     s->state.vy, s->state.w,
                    s->state.fx,  s->state.fy,      s->state.tq,     s->state.r0, s->state.m,
                    s->derived.r, s->derived.inv_m, s->derived.inv_I};
  for (size_t a = 0; a < sizeof arrs / sizeof arrs[0]; a++)
    dl__permute_d(arrs[a], tmp, s->nbr.order, n);
  {
    int64_t *it = (int64_t *)tmp;
    for (long k = 0; k < n; k++) it[k] = s->state.id[s->nbr.order[k]];
    if (n > 0) memcpy(s->state.id, it, (size_t)n * sizeof *s->state.id);
    for (long k = 0; k < n; k++) s->derived.slot[s->state.id[k]] = k;
  }
  if (s->scene.effects & DL_EFFECT_WALL_FRICTION) {
    for (long k = 0; k < n; k++)
      for (int q = 0; q < 3; q++) tmp[3 * k + q] = s->state.zw[3 * s->nbr.order[k] + q];
    if (n > 0) memcpy(s->state.zw, tmp, (size_t)(3 * n) * sizeof *tmp);
  }

  /* ---- carry the tangential springs: bucket old contacts by new first slot ---- */
  long nz = 0;
  if (fric) {
    for (long p = 0; p < s->state.npair; p++)
      if (s->state.zeta[p] != 0.0) nz++;
    if (dl__grow((void **)&s->nbr.bk_start, &s->nbr.bk_start_cap, n + 1, sizeof *s->nbr.bk_start) ||
        dl__grow((void **)&s->nbr.bk_b, &s->nbr.bk_cap, nz, sizeof *s->nbr.bk_b) ||
        !(s->nbr.bk_z = realloc(s->nbr.bk_z, (size_t)(s->nbr.bk_cap > 0 ? s->nbr.bk_cap : 1) *
                                                 sizeof *s->nbr.bk_z)))
      return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
    int32_t *bs = s->nbr.bk_start;
    memset(bs, 0, (size_t)(n + 1) * sizeof *bs);
    for (long p = 0; p < s->state.npair; p++) {
      if (s->state.zeta[p] == 0.0) continue;
      int32_t a = s->nbr.newslot[s->state.pi[p]], b = s->nbr.newslot[s->state.pj[p]];
      bs[(a < b ? a : b) + 1]++;
    }
    for (long k = 0; k < n; k++) bs[k + 1] += bs[k];
    for (long p = 0; p < s->state.npair; p++) {
      if (s->state.zeta[p] == 0.0) continue;
      int32_t a = s->nbr.newslot[s->state.pi[p]], b = s->nbr.newslot[s->state.pj[p]];
      int32_t lo = a < b ? a : b, hi = a < b ? b : a;
      long dst = bs[lo]++;
      s->nbr.bk_b[dst] = hi;
      s->nbr.bk_z[dst] = s->state.zeta[p];
    }
    for (long k = n; k > 0; k--) bs[k] = bs[k - 1];
    bs[0] = 0;
    /* each bucket sorted by partner (they are few: insertion sort) */
    for (long k = 0; k < n; k++) {
      for (long u = bs[k] + 1; u < bs[k + 1]; u++) {
        int32_t bb = s->nbr.bk_b[u];
        double zz = s->nbr.bk_z[u];
        long v = u - 1;
        while (v >= bs[k] && s->nbr.bk_b[v] > bb) {
          s->nbr.bk_b[v + 1] = s->nbr.bk_b[v];
          s->nbr.bk_z[v + 1] = s->nbr.bk_z[v];
          v--;
        }
        s->nbr.bk_b[v + 1] = bb;
        s->nbr.bk_z[v + 1] = zz;
      }
    }
  }

  /* ---- new pair list, half stencil, increasing j ---- */
  long np = 0;
  const double *x = s->state.x, *y = s->state.y, *r = s->derived.r;
  for (long i = 0; i < n; i++) {
    long c = s->nbr.gcell[s->nbr.order[i]];
    long cx = c % ncx, cy = c / ncx;
    long cells[5];
    int nc = 0;
    cells[nc++] = c;
    if (cx + 1 < ncx) cells[nc++] = c + 1;
    if (cy + 1 < ncy) {
      if (cx >= 1) cells[nc++] = c + ncx - 1;
      cells[nc++] = c + ncx;
      if (cx + 1 < ncx) cells[nc++] = c + ncx + 1;
    }
    long zq = fric ? s->nbr.bk_start[i] : 0, zq1 = fric ? s->nbr.bk_start[i + 1] : 0;
    for (int q = 0; q < nc; q++) {
      long j0 = cs[cells[q]], j1 = cs[cells[q] + 1];
      if (q == 0) j0 = i + 1;
      for (long j = j0; j < j1; j++) {
        double dx = x[j] - x[i], dy = y[j] - y[i];
        double cut = r[i] + r[j] + skin;
        if (dx * dx + dy * dy >= cut * cut) continue;
        if (np >= s->state.pair_cap) {
          long nc2 = s->state.pair_cap > 0 ? 2 * s->state.pair_cap : 4 * n + 1024;
          int32_t *a = realloc(s->state.pi, (size_t)nc2 * sizeof *a);
          if (!a) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
          s->state.pi = a;
          a = realloc(s->state.pj, (size_t)nc2 * sizeof *a);
          if (!a) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
          s->state.pj = a;
          if (fric) {
            double *z = realloc(s->state.zeta, (size_t)nc2 * sizeof *z);
            if (!z) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
            s->state.zeta = z;
          }
          s->state.pair_cap = nc2;
        }
        s->state.pi[np] = (int32_t)i;
        s->state.pj[np] = (int32_t)j;
        if (fric) {
          double z = 0.0;
          while (zq < zq1 && s->nbr.bk_b[zq] < j) zq++;
          if (zq < zq1 && s->nbr.bk_b[zq] == j) z = s->nbr.bk_z[zq++];
          s->state.zeta[np] = z;
        }
        np++;
      }
    }
  }
  s->state.npair = np;

  if (n > 0) {
    memcpy(s->state.xref, s->state.x, (size_t)n * sizeof *s->state.x);
    memcpy(s->state.yref, s->state.y, (size_t)n * sizeof *s->state.y);
  }
  s->state.s_build = s->derived.s;
  s->state.last_build = s->state.step;
  return dl__neighbor_index(s, err);
}
