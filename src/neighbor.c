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
  double grow = sfac > s->s_build ? 2.0 * s->rmax0 * (sfac - s->s_build) : 0.0;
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
  while (b + 1 < DL_NBLOCK && k >= s->bstart[b + 1]) b++;
  return b;
}

enum dl_status dl__neighbor_index(struct dl_sim *s, struct dl_error *err) {
  const long n = s->n;
  if (dl__grow((void **)&s->pstart, &s->pstart_cap, n + 1, sizeof *s->pstart))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  long p = 0;
  for (long i = 0; i <= n; i++) {
    while (p < s->npair && s->pi[p] < i) p++;
    s->pstart[i] = (int32_t)p;
  }
  for (int b = 0; b <= DL_NBLOCK; b++) s->bstart[b] = (long)((int64_t)n * b / DL_NBLOCK);
  long nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    long end = s->bstart[b + 1];
    for (long q = s->pstart[s->bstart[b]]; q < s->pstart[end]; q++)
      if (s->pj[q] >= end) nc++;
  }
  /* pair-force scratch of the force pass: one chunk of DL_CHUNK grains per block at a
   * time, sized for the chunk with the most candidate pairs (so that it stays in L1) */
  {
    long cmax = 1;
    for (int b = 0; b < DL_NBLOCK; b++)
      for (long g0 = s->bstart[b]; g0 < s->bstart[b + 1]; g0 += DL_CHUNK) {
        long g1 = g0 + DL_CHUNK < s->bstart[b + 1] ? g0 + DL_CHUNK : s->bstart[b + 1];
        long c = s->pstart[g1] - s->pstart[g0];
        if (c > cmax) cmax = c;
      }
    if (cmax > s->c_cap) {
      long c2 = cmax + cmax / 4 + 16;
      double **dv[] = {&s->c_fx, &s->c_fy, &s->c_ti, &s->c_tj};
      for (size_t q = 0; q < sizeof dv / sizeof dv[0]; q++) {
        double *v = realloc(*dv[q], (size_t)(c2 * DL_NBLOCK) * sizeof *v);
        if (!v) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
        *dv[q] = v;
      }
      s->c_cap = c2;
    }
  }
  if (dl__grow((void **)&s->cross, &s->cross_cap, nc > 0 ? nc : 1, sizeof *s->cross))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  long cc = s->cross_cap;
  if (dl__grow((void **)&s->cfx, &s->cf_cap, cc, sizeof(double)) ||
      !(s->cfy = realloc(s->cfy, (size_t)s->cf_cap * sizeof(double))) ||
      !(s->ctq = realloc(s->ctq, (size_t)s->cf_cap * sizeof(double))))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  if (s->npair >= s->pderiv_cap) {
    long c2 = s->pair_cap > s->npair ? s->pair_cap : s->npair + 1;
    int32_t *cs = realloc(s->cslot, (size_t)c2 * sizeof *cs);
    if (cs) s->cslot = cs;
    double *a = realloc(s->preff0, (size_t)c2 * sizeof *a);
    if (a) s->preff0 = a;
    double *b2 = realloc(s->pireff0, (size_t)c2 * sizeof *b2);
    if (b2) s->pireff0 = b2;
    if (!cs || !a || !b2) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
    s->pderiv_cap = c2;
  }
  for (long q = 0; q < s->npair; q++) {
    double a = s->r0[s->pi[q]], b2 = s->r0[s->pj[q]];
    s->preff0[q] = a * b2 / (a + b2);
    s->pireff0[q] = (a + b2) / (a * b2);
    s->cslot[q] = -1;
  }
  /* wall list from the reference positions (saved state), so it is the same after a
   * resume: a grain outside it stays clear of the walls until the list is stale */
  if (dl__grow((void **)&s->wl, &s->wl_cap, n > 0 ? n : 1, sizeof *s->wl))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
  {
    const double L = s->scene.width, skin = s->scene.skin;
    const double grow = 1.0 + ((s->scene.effects & DL_EFFECT_DILATION) ? s->scene.amplitude : 0.0);
    long nw = 0;
    for (int b = 0; b < DL_NBLOCK; b++) {
      s->wstart[b] = nw;
      for (long k = s->bstart[b]; k < s->bstart[b + 1]; k++) {
        double rr = s->r0[k] * grow;
        if (s->xref[k] - rr < skin || L - s->xref[k] - rr < skin || s->yref[k] - rr < skin)
          s->wl[nw++] = (int32_t)k;
      }
    }
    s->wstart[DL_NBLOCK] = nw;
  }
  nc = 0;
  for (int b = 0; b < DL_NBLOCK; b++) {
    long end = s->bstart[b + 1];
    for (long q = s->pstart[s->bstart[b]]; q < s->pstart[end]; q++)
      if (s->pj[q] >= end) {
        s->cslot[q] = (int32_t)nc;
        s->cross[nc++] = (int32_t)q;
      }
  }
  s->ncross = nc;
  /* cross slots by the block of j (stable counting sort) */
  {
    int32_t *xd = realloc(s->xdst, (size_t)s->cross_cap * sizeof *xd);
    if (xd) s->xdst = xd;
    int32_t *xj = realloc(s->xdst_j, (size_t)s->cross_cap * sizeof *xj);
    if (xj) s->xdst_j = xj;
    if (!xd || !xj) return dl_error_set(err, DL_ERR_NOMEM, "neighbour index: out of memory");
    long cnt[DL_NBLOCK + 1] = {0};
    for (long c = 0; c < nc; c++) cnt[dl__block_of(s, s->pj[s->cross[c]]) + 1]++;
    for (int b = 0; b < DL_NBLOCK; b++) cnt[b + 1] += cnt[b];
    for (int b = 0; b <= DL_NBLOCK; b++) s->xdst_start[b] = cnt[b];
    for (long c = 0; c < nc; c++) {
      const long j = s->pj[s->cross[c]];
      const long q = cnt[dl__block_of(s, j)]++;
      xj[q] = (int32_t)j;
      xd[q] = (int32_t)c;
    }
  }
  return DL_OK;
}

enum dl_status dl__neighbor_build(struct dl_sim *s, struct dl_error *err) {
  const long n = s->n;
  const double L = s->scene.width, cell = s->cell, skin = s->scene.skin;
  const int fric = (s->scene.effects & DL_EFFECT_FRICTION) != 0;

  /* ---- grid extent ---- */
  double ymin = 0.0, ymax = 0.0;
  for (long k = 0; k < n; k++) {
    if (s->y[k] < ymin) ymin = s->y[k];
    if (s->y[k] > ymax) ymax = s->y[k];
  }
  if (!(ymax - ymin < 1e9))
    return dl_error_set(err, DL_ERR_UNSTABLE, "neighbour build: grain height %g is not finite or too large", ymax);
  long ncx = (long)floor(L / cell);
  if (ncx < 1) ncx = 1;
  const double cw = L / (double)ncx;
  long ncy = (long)floor((ymax - ymin) / cell) + 1;
  long ncell = ncx * ncy;
  if (dl__grow((void **)&s->cell_start, &s->ncell_cap, ncell + 1, sizeof *s->cell_start))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory (%ld cells)", ncell);
  s->ncx = ncx;
  s->ncy = ncy;

  /* ---- stable counting sort by cell ---- */
  if (dl__grow((void **)&s->gcell, &s->gscratch_cap, n, sizeof *s->gcell) ||
      dl__grow((void **)&s->order, &s->order_cap, n, sizeof *s->order) ||
      dl__grow((void **)&s->newslot, &s->newslot_cap, n, sizeof *s->newslot) ||
      dl__grow((void **)&s->dtmp, &s->dtmp_cap, 3 * n, sizeof *s->dtmp))
    return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
  int32_t *cs = s->cell_start;
  memset(cs, 0, (size_t)(ncell + 1) * sizeof *cs);
  for (long k = 0; k < n; k++) {
    long cx = (long)(s->x[k] / cw), cy = (long)((s->y[k] - ymin) / cell);
    if (cx < 0) cx = 0;
    if (cx >= ncx) cx = ncx - 1;
    if (cy < 0) cy = 0;
    if (cy >= ncy) cy = ncy - 1;
    s->gcell[k] = (int32_t)(cy * ncx + cx);
    cs[s->gcell[k] + 1]++;
  }
  for (long c = 0; c < ncell; c++) cs[c + 1] += cs[c];
  /* order[new] = old; newslot[old] = new (cell_start used as a running cursor) */
  for (long k = 0; k < n; k++) {
    int32_t c = s->gcell[k];
    long dst = cs[c]++;
    s->order[dst] = (int32_t)k;
    s->newslot[k] = (int32_t)dst;
  }
  for (long c = ncell; c > 0; c--) cs[c] = cs[c - 1];
  cs[0] = 0;

  /* ---- permute the per-grain arrays ---- */
  double *tmp = s->dtmp;
  double *arrs[] = {s->x, s->y, s->vx, s->vy, s->w, s->fx, s->fy, s->tq, s->r0, s->m, s->r,
                    s->inv_m, s->inv_I};
  for (size_t a = 0; a < sizeof arrs / sizeof arrs[0]; a++) dl__permute_d(arrs[a], tmp, s->order, n);
  {
    int64_t *it = (int64_t *)tmp;
    for (long k = 0; k < n; k++) it[k] = s->id[s->order[k]];
    if (n > 0) memcpy(s->id, it, (size_t)n * sizeof *s->id);
    for (long k = 0; k < n; k++) s->slot[s->id[k]] = k;
  }
  if (s->scene.effects & DL_EFFECT_WALL_FRICTION) {
    for (long k = 0; k < n; k++)
      for (int q = 0; q < 3; q++) tmp[3 * k + q] = s->zw[3 * s->order[k] + q];
    if (n > 0) memcpy(s->zw, tmp, (size_t)(3 * n) * sizeof *tmp);
  }

  /* ---- carry the tangential springs: bucket old contacts by new first slot ---- */
  long nz = 0;
  if (fric) {
    for (long p = 0; p < s->npair; p++)
      if (s->zeta[p] != 0.0) nz++;
    if (dl__grow((void **)&s->bk_start, &s->bk_start_cap, n + 1, sizeof *s->bk_start) ||
        dl__grow((void **)&s->bk_b, &s->bk_cap, nz, sizeof *s->bk_b) ||
        !(s->bk_z = realloc(s->bk_z, (size_t)(s->bk_cap > 0 ? s->bk_cap : 1) * sizeof *s->bk_z)))
      return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
    int32_t *bs = s->bk_start;
    memset(bs, 0, (size_t)(n + 1) * sizeof *bs);
    for (long p = 0; p < s->npair; p++) {
      if (s->zeta[p] == 0.0) continue;
      int32_t a = s->newslot[s->pi[p]], b = s->newslot[s->pj[p]];
      bs[(a < b ? a : b) + 1]++;
    }
    for (long k = 0; k < n; k++) bs[k + 1] += bs[k];
    for (long p = 0; p < s->npair; p++) {
      if (s->zeta[p] == 0.0) continue;
      int32_t a = s->newslot[s->pi[p]], b = s->newslot[s->pj[p]];
      int32_t lo = a < b ? a : b, hi = a < b ? b : a;
      long dst = bs[lo]++;
      s->bk_b[dst] = hi;
      s->bk_z[dst] = s->zeta[p];
    }
    for (long k = n; k > 0; k--) bs[k] = bs[k - 1];
    bs[0] = 0;
    /* each bucket sorted by partner (they are few: insertion sort) */
    for (long k = 0; k < n; k++) {
      for (long u = bs[k] + 1; u < bs[k + 1]; u++) {
        int32_t bb = s->bk_b[u];
        double zz = s->bk_z[u];
        long v = u - 1;
        while (v >= bs[k] && s->bk_b[v] > bb) {
          s->bk_b[v + 1] = s->bk_b[v];
          s->bk_z[v + 1] = s->bk_z[v];
          v--;
        }
        s->bk_b[v + 1] = bb;
        s->bk_z[v + 1] = zz;
      }
    }
  }

  /* ---- new pair list, half stencil, increasing j ---- */
  long np = 0;
  const double *x = s->x, *y = s->y, *r = s->r;
  for (long i = 0; i < n; i++) {
    long c = s->gcell[s->order[i]];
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
    long zq = fric ? s->bk_start[i] : 0, zq1 = fric ? s->bk_start[i + 1] : 0;
    for (int q = 0; q < nc; q++) {
      long j0 = cs[cells[q]], j1 = cs[cells[q] + 1];
      if (q == 0) j0 = i + 1;
      for (long j = j0; j < j1; j++) {
        double dx = x[j] - x[i], dy = y[j] - y[i];
        double cut = r[i] + r[j] + skin;
        if (dx * dx + dy * dy >= cut * cut) continue;
        if (np >= s->pair_cap) {
          long nc2 = s->pair_cap > 0 ? 2 * s->pair_cap : 4 * n + 1024;
          int32_t *a = realloc(s->pi, (size_t)nc2 * sizeof *a);
          if (!a) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
          s->pi = a;
          a = realloc(s->pj, (size_t)nc2 * sizeof *a);
          if (!a) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
          s->pj = a;
          if (fric) {
            double *z = realloc(s->zeta, (size_t)nc2 * sizeof *z);
            if (!z) return dl_error_set(err, DL_ERR_NOMEM, "neighbour build: out of memory");
            s->zeta = z;
          }
          s->pair_cap = nc2;
        }
        s->pi[np] = (int32_t)i;
        s->pj[np] = (int32_t)j;
        if (fric) {
          double z = 0.0;
          while (zq < zq1 && s->bk_b[zq] < j) zq++;
          if (zq < zq1 && s->bk_b[zq] == j) z = s->bk_z[zq++];
          s->zeta[np] = z;
        }
        np++;
      }
    }
  }
  s->npair = np;

  if (n > 0) {
    memcpy(s->xref, s->x, (size_t)n * sizeof *s->x);
    memcpy(s->yref, s->y, (size_t)n * sizeof *s->y);
  }
  s->s_build = s->s;
  s->last_build = s->step;
  return dl__neighbor_index(s, err);
}
