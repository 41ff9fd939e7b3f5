/* movie.c — the layout of a `dilato movie` frame and its drawing (movie.h).
 *
 * Sizes follow the canvas width W: margins of W/100 px (at least 4), the font's dot
 * round(W/450) px (at least 1: 7 px capitals at W = 400, 14 px at 800), walls W/160 px thick
 * (at least 3). The column's scale is what is left across, (W − 2 margins − 2 walls) / L, and
 * the canvas height follows from it. Grains are drawn opaque, each with a rim of 0.05 d
 * (0.6 … 2 px) in a darker shade of its own colour, so neighbours stay apart in any colour;
 * the contact network's segments are drawn over them. */
#include "movie.h"

#include <math.h>
#include <string.h>

const unsigned char dl__movie_ink[3] = {20, 20, 20};
const unsigned char dl__movie_paper[3] = {255, 255, 255};
const unsigned char dl__movie_wall[3] = {64, 64, 64};
/* Okabe & Ito's colour-blind-safe set: black for a contact, orange for a sliding one */
const unsigned char dl__movie_contact[3] = {0, 0, 0};
const unsigned char dl__movie_sliding[3] = {230, 159, 0};

/* text at (x, y) broken at spaces into lines no wider than maxw (a word wider than that
 * stands alone), drawn on c when c is not NULL; returns the lines used */
static int dl__movie_text(struct dl__canvas *c, int x, int y, int ts, const char *text, int maxw) {
  char line[256];
  int lines = 0;
  const char *p = text;
  while (*p) {
    /* the longest run of whole words from p that fits */
    size_t best = 0, k = 0;
    for (;;) {
      while (p[k] && p[k] != ' ') k++;
      if (k >= sizeof line) break;
      memcpy(line, p, k);
      line[k] = 0;
      if (best && dl__raster_text_width(line, ts) > maxw) break;
      best = k;
      if (!p[k]) break;
      k++;
    }
    if (!best) best = strlen(p) < sizeof line - 1 ? strlen(p) : sizeof line - 1;
    memcpy(line, p, best);
    line[best] = 0;
    if (c) dl__raster_text(c, x, y + lines * DL__FONT_LINE * ts, ts, line, dl__movie_ink);
    lines++;
    p += best;
    while (*p == ' ') p++;
  }
  return lines ? lines : 1;
}

/* The header: drawn on c, or only measured when c is NULL. Returns its height [px]. */
static int dl__movie_header_draw(struct dl__canvas *c, int width, int pad, int ts,
                                 const struct dl__movie_header *hd, const char *counter) {
  const int line = DL__FONT_LINE * ts;
  int y = pad;
  const int maxw = width - 2 * pad;
  /* the counter changes from frame to frame and the header's height must not: one line
   * (the label below wraps at spaces) */
  if (c && counter) dl__raster_text(c, pad, y, ts, counter, dl__movie_ink);
  y += line;
  if (hd && hd->nlegend > 0) {
    int x = pad;
    const int sw = DL__FONT_ASCENT * ts, gap = 3 * DL__FONT_ADVANCE * ts;
    for (int k = 0; k < hd->nlegend && k < DL__MOVIE_LEGEND_MAX; k++) {
      const char *t = hd->legend[k].text ? hd->legend[k].text : "";
      const int iw = sw + 2 * ts + dl__raster_text_width(t, ts);
      if (x > pad && x + iw > width - pad) { /* the next line */
        x = pad;
        y += line;
      }
      if (c) {
        if (hd->legend[k].line)
          dl__raster_line_px(c, x, y + 0.5 * sw, x + sw, y + 0.5 * sw, 1.5 * ts, hd->legend[k].rgb, 1.0);
        else
          dl__raster_disk_px(c, x + 0.5 * sw, y + 0.5 * sw, 0.5 * sw, hd->legend[k].rgb, 1.0);
        dl__raster_text(c, x + sw + 2 * ts, y, ts, t, dl__movie_ink);
      }
      x += iw + gap;
    }
    y += line;
  }
  if (hd && hd->bar_label) {
    y += line * dl__movie_text(c, pad, y, ts, hd->bar_label, maxw);
    const int bh = 5 * ts + 2;
    y += 1 + dl__raster_colorbar(c, pad + 1, y + 1, width - 2 * pad - 2, bh, hd->lo, hd->hi, hd->log,
                                 hd->map ? hd->map : dl__colormap, ts, dl__movie_ink);
  }
  return y + pad / 2;
}

enum dl_status dl__movie_layout(struct dl__movie_layout *ly, double L, double H, int width_px,
                                int even, const struct dl__movie_header *hd, struct dl_error *err) {
  memset(ly, 0, sizeof *ly);
  if (width_px < 64 || width_px > 16384)
    return dl_error_set(err, DL_ERR_ARG, "width %d px: must be 64 ... 16384", width_px);
  if (!(L > 0) || !(H > 0) || !isfinite(L) || !isfinite(H))
    return dl_error_set(err, DL_ERR_ARG, "column of %g x %g d: both sides must be finite and > 0", L, H);
  if (even && width_px % 2) width_px++;
  ly->width = width_px;
  ly->pad = width_px / 100 > 4 ? width_px / 100 : 4;
  ly->text = (int)lround(width_px / 450.0);
  if (ly->text < 1) ly->text = 1;
  const int wall_px = width_px / 160 > 3 ? width_px / 160 : 3;
  ly->L = L;
  ly->H = H;
  ly->scale = (double)(width_px - 2 * ly->pad - 2 * wall_px) / L;
  ly->header = dl__movie_header_draw(NULL, width_px, ly->pad, ly->text, hd, NULL);
  ly->ox = ly->pad + wall_px;
  ly->oy = ly->header + ly->scale * H;
  const double h = ceil(ly->oy + wall_px + ly->pad);
  if (h > 32768)
    return dl_error_set(err, DL_ERR_ARG,
                        "a column of %g x %g d at %d px across would be %.0f px tall (at most 32768): "
                        "give a smaller width", L, H, width_px, h);
  ly->height = (int)h;
  if (even && ly->height % 2) ly->height++;
  ly->wall = wall_px / ly->scale;
  ly->rim = 0.05;
  if (ly->rim * ly->scale < 0.6) ly->rim = 0.6 / ly->scale;
  if (ly->rim * ly->scale > 2.0) ly->rim = 2.0 / ly->scale;
  return DL_OK;
}

void dl__movie_draw(struct dl__canvas *c, const struct dl__movie_layout *ly,
                    const struct dl__movie_header *hd, const char *counter, long n,
                    const double *pos, const double *radius, const unsigned char *rgb,
                    double grain_alpha, const struct dl__movie_segment *seg, long nseg) {
  dl__canvas_clear(c, dl__movie_paper);
  dl__canvas_view(c, 1.0, 0.0, 0.0);
  dl__movie_header_draw(c, ly->width, ly->pad, ly->text, hd, counter);
  dl__canvas_view(c, ly->scale, ly->ox, ly->oy);
  /* the container: floor and both side walls, outside the column; open at the top */
  const double t = ly->wall, L = ly->L, H = ly->H;
  dl__raster_line(c, -0.5 * t, -t, -0.5 * t, H, t, dl__movie_wall, 1.0);
  dl__raster_line(c, L + 0.5 * t, -t, L + 0.5 * t, H, t, dl__movie_wall, 1.0);
  dl__raster_line(c, 0.0, -0.5 * t, L, -0.5 * t, t, dl__movie_wall, 1.0);
  if (!(grain_alpha > 0)) grain_alpha = 0;
  if (grain_alpha > 1) grain_alpha = 1;
  for (long i = 0; i < n; i++) {
    const double x = pos[2 * i], y = pos[2 * i + 1], r = radius[i];
    if (!isfinite(x) || !isfinite(y) || !(r > 0) || !isfinite(r)) continue;
    unsigned char fill[3], rim[3];
    for (int k = 0; k < 3; k++) {
      const double v = dl__movie_paper[k] + (rgb[3 * i + k] - (double)dl__movie_paper[k]) * grain_alpha;
      fill[k] = (unsigned char)(v + 0.5);
      rim[k] = (unsigned char)(0.55 * v + 0.5);
    }
    dl__raster_disk(c, x, y, r, rim, 1.0);
    if (r > ly->rim) dl__raster_disk(c, x, y, r - ly->rim, fill, 1.0);
  }
  for (int pass = 0; pass < 2; pass++) /* the sliding contacts over the others */
    for (long k = 0; k < nseg; k++)
      if (!!seg[k].sliding == pass)
        dl__raster_line(c, seg[k].x0, seg[k].y0, seg[k].x1, seg[k].y1, seg[k].width,
                        pass ? dl__movie_sliding : dl__movie_contact, 0.9);
}
