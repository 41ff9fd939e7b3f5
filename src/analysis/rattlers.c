/* rattlers.c — contacts counted from what a series holds, and the rattler rule.
 *
 * A series stores positions and rest radii, not the contact table. At a frame taken at
 * cycle phase 0 every radius is its rest radius, so the contacts the simulation had at
 * that instant are exactly the pairs with overlap δ = r_i + r_j − |x_j − x_i| > 0 and the
 * walls with δ = r_i − (distance to the wall) > 0 (docs/model.md §2). A grain with at most one
 * contact carries no load: it is a rattler, its motion is not slaved to its neighbours',
 * and a few of them can dominate a mean displacement (docs/analysis.md). Contact alone is
 * not enough where the packing is fluidised at phase 0 (well above ΔT_c the top of the
 * column holds many grains with <= 1 contact that move with their neighbours), so a
 * rattler must also move more than FACTOR × the mean of its neighbours (grains within
 * r_i + r_j + shell): its motion is not slaved to the local mean. Pairs are found with a
 * cell grid of cell size >= 2 r_max (+ shell): O(n). */
#include "dilato/analysis.h"

#include <math.h>
#include <stdlib.h>

/* A linked-cell grid of the grains: head[c] the first grain of cell c, next[i] the next one.
 * Cells are at least `cs` wide; a sparse spread (grains far apart) gets larger cells, not a
 * huge grid. */
struct dl__cells {
  double xmin, ymin, cs;
  long nx, ny;
  long *head, *next;
};

static void dl__cell_of(const struct dl__cells *g, const double *pos, long i, long *cx, long *cy) {
  *cx = (long)floor((pos[2 * i] - g->xmin) / g->cs);
  *cy = (long)floor((pos[2 * i + 1] - g->ymin) / g->cs);
  if (*cx >= g->nx) *cx = g->nx - 1;
  if (*cy >= g->ny) *cy = g->ny - 1;
}

static enum dl_status dl__cells_build(struct dl__cells *g, const double *pos, long n, double cs,
                                      const char *what, struct dl_error *err) {
  double ymin = INFINITY, ymax = -INFINITY, xmin = INFINITY, xmax = -INFINITY;
  for (long i = 0; i < n; i++) {
    xmin = fmin(xmin, pos[2 * i]);
    xmax = fmax(xmax, pos[2 * i]);
    ymin = fmin(ymin, pos[2 * i + 1]);
    ymax = fmax(ymax, pos[2 * i + 1]);
  }
  long nx, ny;
  for (;;) {
    nx = (long)floor((xmax - xmin) / cs) + 1;
    ny = (long)floor((ymax - ymin) / cs) + 1;
    if ((double)nx * (double)ny <= 4.0 * (double)n + 64) break;
    cs *= 2;
  }
  g->xmin = xmin;
  g->ymin = ymin;
  g->cs = cs;
  g->nx = nx;
  g->ny = ny;
  g->head = malloc((size_t)(nx * ny) * sizeof *g->head);
  g->next = malloc((size_t)n * sizeof *g->next);
  if (!g->head || !g->next) {
    free(g->head);
    free(g->next);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", what);
  }
  for (long c = 0; c < nx * ny; c++) g->head[c] = -1;
  for (long i = 0; i < n; i++) {
    long cx, cy;
    dl__cell_of(g, pos, i, &cx, &cy);
    g->next[i] = g->head[cy * nx + cx];
    g->head[cy * nx + cx] = i;
  }
  return DL_OK;
}

enum dl_status dl_contacts_count(const double *pos, const double *radius, long n, double width,
                                 int *ncontacts, struct dl_error *err) {
  if (!pos || !radius || !ncontacts || n < 1)
    return dl_error_set(err, DL_ERR_ARG, "contacts: no grains");
  double rmax = 0;
  for (long i = 0; i < n; i++) {
    if (!(radius[i] > 0) || !isfinite(pos[2 * i]) || !isfinite(pos[2 * i + 1]))
      return dl_error_set(err, DL_ERR_ARG, "contacts: grain %ld: radius %g, position (%g, %g)", i,
                          radius[i], pos[2 * i], pos[2 * i + 1]);
    rmax = fmax(rmax, radius[i]);
  }
  struct dl__cells g;
  enum dl_status st = dl__cells_build(&g, pos, n, 2 * rmax, "contacts", err);
  if (st) return st;
  const long nx = g.nx, ny = g.ny, *head = g.head, *next = g.next;
  for (long i = 0; i < n; i++) {
    /* walls: floor y = 0, sides x = 0 and x = width (width <= 0: no side walls) */
    int k = 0;
    if (pos[2 * i + 1] < radius[i]) k++;
    if (width > 0 && pos[2 * i] < radius[i]) k++;
    if (width > 0 && width - pos[2 * i] < radius[i]) k++;
    ncontacts[i] = k;
  }
  for (long cy = 0; cy < ny; cy++)
    for (long cx = 0; cx < nx; cx++)
      for (long i = head[cy * nx + cx]; i >= 0; i = next[i])
        for (long dy = 0; dy <= 1; dy++)
          for (long dx = -1; dx <= 1; dx++) {
            if (dy == 0 && dx < 0) continue; /* each neighbouring cell pair once */
            long qx = cx + dx, qy = cy + dy;
            if (qx < 0 || qx >= nx || qy >= ny) continue;
            long start = head[qy * nx + qx];
            for (long j = start; j >= 0; j = next[j]) {
              if (dx == 0 && dy == 0 && j <= i) continue; /* same cell: each pair once (j > i) */
              double ddx = pos[2 * j] - pos[2 * i], ddy = pos[2 * j + 1] - pos[2 * i + 1];
              double rs = radius[i] + radius[j];
              if (ddx * ddx + ddy * ddy < rs * rs) {
                ncontacts[i]++;
                ncontacts[j]++;
              }
            }
          }
  free(g.head);
  free(g.next);
  return DL_OK;
}

long dl_rattlers_mark(const int *ncontacts, long n, unsigned char *rattler) {
  long k = 0;
  for (long i = 0; i < n; i++) {
    rattler[i] = ncontacts[i] <= DL_RATTLER_MAX_CONTACTS;
    k += rattler[i];
  }
  return k;
}

enum dl_status dl_rattlers_outliers(const double *pos, const double *radius, long n,
                                    const double *disp, double factor, double shell,
                                    const unsigned char *candidate, unsigned char *rattler,
                                    struct dl_error *err) {
  if (!pos || !radius || !disp || !candidate || !rattler || n < 1)
    return dl_error_set(err, DL_ERR_ARG, "rattlers: no grains");
  if (!(factor > 0) || !(shell >= 0))
    return dl_error_set(err, DL_ERR_ARG, "rattlers: factor = %g must be > 0, shell = %g >= 0",
                        factor, shell);
  double rmax = 0;
  for (long i = 0; i < n; i++) rmax = fmax(rmax, radius[i]);
  struct dl__cells g;
  enum dl_status st = dl__cells_build(&g, pos, n, 2 * rmax + shell, "rattlers", err);
  if (st) return st;
  const long nx = g.nx, ny = g.ny, *head = g.head, *next = g.next;
  for (long i = 0; i < n; i++) {
    rattler[i] = 0;
    if (!candidate[i]) continue;
    long cx, cy;
    dl__cell_of(&g, pos, i, &cx, &cy);
    double s = 0;
    long k = 0;
    for (long qy = cy - 1; qy <= cy + 1; qy++)
      for (long qx = cx - 1; qx <= cx + 1; qx++) {
        if (qx < 0 || qy < 0 || qx >= nx || qy >= ny) continue;
        for (long j = head[qy * nx + qx]; j >= 0; j = next[j]) {
          if (j == i) continue;
          double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
          double rs = radius[i] + radius[j] + shell;
          if (dx * dx + dy * dy < rs * rs) {
            s += disp[j];
            k++;
          }
        }
      }
    /* no neighbour at all: nothing it could be slaved to */
    rattler[i] = k == 0 || disp[i] > factor * (s / (double)k);
  }
  free(g.head);
  free(g.next);
  return DL_OK;
}
