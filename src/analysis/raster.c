/* raster.c — the canvas, its anti-aliased shapes, the bitmap font, cubehelix, the colour
 * bar and the PNG writer (raster.h says what each draws and why).
 *
 * Coverage. A pixel's coverage by a half-plane is exact in closed form (dl__edge_cover:
 * the pixel's area projected on the edge's normal is a trapezoid). A segment is the product
 * of two strips, across it and along it: exact for an axis-aligned one (a wall), exact
 * along its sides at any angle, approximate only in its four corner pixels. A disk's edge
 * pixel is covered as by the half-plane tangent to the disk at the point nearest the
 * pixel's centre; that overestimates a convex edge by the footprint's variance times the
 * curvature, which summed over the edge is π/12 px² whatever the radius (the footprint's
 * variance is 1/12 at every angle), so the radius drawn is r' = √(r² − 1/12) and the summed
 * coverage is π r² (tests/test_raster.c measures how close). Colours blend in the stored
 * (sRGB-encoded) values, as most renderers do.
 *
 * PNG (ISO/IEC 15948): 8-byte signature, then chunks of length (4 bytes, big-endian), type,
 * data and the CRC-32 of type and data (zlib's crc32, the PNG polynomial). IDAT holds one
 * zlib stream of the rows, each prefixed by its filter type (0 none, 1 sub, 2 up, 3 average,
 * 4 Paeth): either the standard's heuristic (per row, the filter whose output has the least
 * sum of absolute values as signed bytes) or no filter, whichever deflates smaller. */
#include "raster.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

/* ================================================================= canvas */

enum dl_status dl__canvas_init(struct dl__canvas *c, int w, int h, const unsigned char bg[3],
                               struct dl_error *err) {
  memset(c, 0, sizeof *c);
  if (w < 1 || h < 1 || w > 32768 || h > 32768)
    return dl_error_set(err, DL_ERR_ARG, "canvas of %d x %d pixels: each side must be 1 ... 32768", w, h);
  c->rgb = malloc((size_t)w * (size_t)h * 3);
  if (!c->rgb) return dl_error_set(err, DL_ERR_NOMEM, "canvas of %d x %d pixels: out of memory", w, h);
  c->w = w;
  c->h = h;
  c->scale = 1.0;
  dl__canvas_clear(c, bg);
  return DL_OK;
}

void dl__canvas_free(struct dl__canvas *c) {
  free(c->rgb);
  c->rgb = NULL;
  c->w = c->h = 0;
}

void dl__canvas_clear(struct dl__canvas *c, const unsigned char bg[3]) {
  const size_t n = (size_t)c->w * (size_t)c->h;
  for (size_t k = 0; k < n; k++) memcpy(c->rgb + 3 * k, bg, 3);
}

void dl__canvas_view(struct dl__canvas *c, double scale, double ox, double oy) {
  c->scale = scale;
  c->ox = ox;
  c->oy = oy;
}

/* dst += (src − dst)·a, a in (0, 1] */
static inline void dl__blend(unsigned char *p, const unsigned char rgb[3], double a) {
  if (a >= 1.0) {
    p[0] = rgb[0];
    p[1] = rgb[1];
    p[2] = rgb[2];
    return;
  }
  for (int k = 0; k < 3; k++) {
    double v = p[k] + ((double)rgb[k] - p[k]) * a;
    p[k] = (unsigned char)(v + 0.5);
  }
}

void dl__raster_fill_px(struct dl__canvas *c, int x0, int y0, int x1, int y1, const unsigned char rgb[3]) {
  if (x0 < 0) x0 = 0;
  if (y0 < 0) y0 = 0;
  if (x1 > c->w) x1 = c->w;
  if (y1 > c->h) y1 = c->h;
  for (int j = y0; j < y1; j++)
    for (int i = x0; i < x1; i++) memcpy(c->rgb + 3 * ((size_t)j * (size_t)c->w + (size_t)i), rgb, 3);
}

/* ================================================================= shapes */

/* The fraction of a unit pixel on the near side of a straight edge at signed distance u from
 * the pixel's centre (u > 0: the centre is inside), for an edge whose normal makes angles with
 * the axes of cosines a >= b >= 0 (a² + b² = 1): the pixel's area projected on the normal is a
 * trapezoid of width a + b and plateau a − b, and this is its integral up to u. Exact for a
 * half-plane; a strip (a segment's sides, or its ends) is the difference of two. */
static inline double dl__edge_cover(double u, double a, double b) {
  const double h = 0.5 * (a + b);
  if (u >= h) return 1.0;
  if (u <= -h) return 0.0;
  const double x = u + h; /* from the footprint's start */
  if (b < 1e-9) return x / a; /* axis-aligned: a box, a = 1 */
  if (x <= b) return x * x / (2.0 * a * b);
  if (x >= a) {
    const double y = 2.0 * h - x;
    return 1.0 - y * y / (2.0 * a * b);
  }
  return (x - 0.5 * b) / a;
}

/* a >= b >= 0 of the direction (nx, ny), a unit vector */
static inline void dl__edge_ab(double nx, double ny, double *a, double *b) {
  nx = fabs(nx);
  ny = fabs(ny);
  *a = nx > ny ? nx : ny;
  *b = nx > ny ? ny : nx;
}

void dl__raster_disk(struct dl__canvas *c, double x, double y, double r, const unsigned char rgb[3],
                     double alpha) {
  dl__raster_disk_px(c, dl__canvas_px(c, x), dl__canvas_py(c, y), r * c->scale, rgb, alpha);
}

void dl__raster_disk_px(struct dl__canvas *c, double cx, double cy, double rp, const unsigned char rgb[3],
                        double alpha) {
  if (!(rp > 0) || !isfinite(cx) || !isfinite(cy) || !(alpha > 0)) return;
  if (alpha > 1) alpha = 1;
  /* r' with π r'² + π/12 = π r² (the box filter's bias, see the head of the file); below
   * r = 0.5 px the whole disk is at most one or two pixels: its area is spread as coverage
   * capped by π r² */
  const double r2 = rp * rp - 1.0 / 12.0, re = r2 > 0.25 ? sqrt(r2) : 0.5;
  const double cap = M_PI * rp * rp < 1.0 ? M_PI * rp * rp : 1.0;
  const double hmax = 0.70711; /* half the widest pixel footprint, √2/2 */
  const double in2 = re > hmax ? (re - hmax) * (re - hmax) : -1.0, out2 = (re + hmax) * (re + hmax);
  int i0 = (int)floor(cx - re - 1), i1 = (int)ceil(cx + re + 1);
  int j0 = (int)floor(cy - re - 1), j1 = (int)ceil(cy + re + 1);
  if (i0 < 0) i0 = 0;
  if (j0 < 0) j0 = 0;
  if (i1 > c->w) i1 = c->w;
  if (j1 > c->h) j1 = c->h;
  for (int j = j0; j < j1; j++) {
    const double dy = j + 0.5 - cy, dy2 = dy * dy;
    if (dy2 >= out2) continue;
    unsigned char *row = c->rgb + 3 * (size_t)j * (size_t)c->w;
    for (int i = i0; i < i1; i++) {
      const double dx = i + 0.5 - cx, d2 = dx * dx + dy2;
      if (d2 >= out2) continue;
      double cov = 1.0;
      if (d2 > in2) { /* the edge pixels: the disk's edge as a straight one, normal radial */
        const double rho = sqrt(d2);
        double a = 1.0, b = 0.0;
        if (rho > 0) dl__edge_ab(dx / rho, dy / rho, &a, &b);
        cov = dl__edge_cover(re - rho, a, b);
      }
      if (cov > cap) cov = cap;
      if (cov <= 0) continue;
      dl__blend(row + 3 * i, rgb, alpha * cov);
    }
  }
}


void dl__raster_line_px(struct dl__canvas *c, double x0, double y0, double x1, double y1,
                        double width, const unsigned char rgb[3], double alpha) {
  const double dx = x1 - x0, dy = y1 - y0, len = sqrt(dx * dx + dy * dy);
  if (!(len > 0) || !(width > 0) || !isfinite(len) || !(alpha > 0)) return;
  if (alpha > 1) alpha = 1;
  const double ux = dx / len, uy = dy / len, hw = 0.5 * width;
  double a, b;
  dl__edge_ab(ux, uy, &a, &b); /* the same for the sides and the ends (perpendicular) */
  const double reach = 0.5 * (a + b);
  /* the bounding box of the rectangle, one pixel wider */
  const double ex = fabs(uy) * hw + 1, ey = fabs(ux) * hw + 1;
  int i0 = (int)floor(fmin(x0, x1) - ex), i1 = (int)ceil(fmax(x0, x1) + ex);
  int j0 = (int)floor(fmin(y0, y1) - ey), j1 = (int)ceil(fmax(y0, y1) + ey);
  if (i0 < 0) i0 = 0;
  if (j0 < 0) j0 = 0;
  if (i1 > c->w) i1 = c->w;
  if (j1 > c->h) j1 = c->h;
  for (int j = j0; j < j1; j++) {
    const double qy = j + 0.5 - y0;
    unsigned char *row = c->rgb + 3 * (size_t)j * (size_t)c->w;
    for (int i = i0; i < i1; i++) {
      const double qx = i + 0.5 - x0;
      const double t = qx * ux + qy * uy, s = -qx * uy + qy * ux; /* along, across */
      if (t <= -reach || t >= len + reach || s <= -hw - reach || s >= hw + reach) continue;
      const double cov = (dl__edge_cover(len - t, a, b) - dl__edge_cover(-t, a, b)) *
                         (dl__edge_cover(hw - s, a, b) - dl__edge_cover(-hw - s, a, b));
      if (cov > 0) dl__blend(row + 3 * i, rgb, alpha * cov);
    }
  }
}

void dl__raster_line(struct dl__canvas *c, double x0, double y0, double x1, double y1, double width,
                     const unsigned char rgb[3], double alpha) {
  dl__raster_line_px(c, dl__canvas_px(c, x0), dl__canvas_py(c, y0), dl__canvas_px(c, x1),
                     dl__canvas_py(c, y1), width * c->scale, rgb, alpha);
}

/* ================================================================= font */

/* Each glyph: its code point and 9 rows of 5 dots ('#' set), rows 0–6 above the baseline,
 * 7–8 the descender; rows left out are blank. Drawn for this project. */
struct dl__glyph {
  unsigned long cp;
  const char *row[9];
};

static const struct dl__glyph dl__font[] = {
    {'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
    {'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
    {'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
    {'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
    {'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
    {'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
    {'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
    {'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
    {'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
    {'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
    {'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
    {'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
    {'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
    {'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
    {'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
    {'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
    {'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
    {'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
    {'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
    {'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
    {'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
    {'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
    {'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
    {'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
    {'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
    {'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
    {'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
    {'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
    {'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
    {'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
    {'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
    {'a', {".....", ".....", ".###.", "....#", ".####", "#...#", ".####"}},
    {'b', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "####."}},
    {'c', {".....", ".....", ".###.", "#....", "#....", "#...#", ".###."}},
    {'d', {"....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####"}},
    {'e', {".....", ".....", ".###.", "#...#", "#####", "#....", ".###."}},
    {'f', {"..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."}},
    {'g', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
    {'h', {"#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
    {'i', {"..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."}},
    {'j', {"...#.", ".....", "..##.", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
    {'k', {"#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#."}},
    {'l', {".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
    {'m', {".....", ".....", "##.#.", "#.#.#", "#.#.#", "#.#.#", "#.#.#"}},
    {'n', {".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"}},
    {'o', {".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."}},
    {'p', {".....", ".....", "####.", "#...#", "#...#", "#...#", "####.", "#....", "#...."}},
    {'q', {".....", ".....", ".####", "#...#", "#...#", "#...#", ".####", "....#", "....#"}},
    {'r', {".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."}},
    {'s', {".....", ".....", ".####", "#....", ".###.", "....#", "####."}},
    {'t', {".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."}},
    {'u', {".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"}},
    {'v', {".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
    {'w', {".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#."}},
    {'x', {".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#"}},
    {'y', {".....", ".....", "#...#", "#...#", "#...#", "#...#", ".####", "....#", ".###."}},
    {'z', {".....", ".....", "#####", "...#.", "..#..", ".#...", "#####"}},
    {' ', {"....."}},
    {'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
    {',', {".....", ".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."}},
    {':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."}},
    {';', {".....", ".##..", ".##..", ".....", ".##..", "..#..", ".#..."}},
    {'/', {"....#", "....#", "...#.", "..#..", ".#...", "#....", "#...."}},
    {'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
    {'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."}},
    {'=', {".....", ".....", "#####", ".....", "#####", ".....", "....."}},
    {'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"}},
    {'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."}},
    {')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."}},
    {'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###."}},
    {']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###."}},
    {'|', {"..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
    {'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#."}},
    {'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#..."}},
    {'_', {".....", ".....", ".....", ".....", ".....", ".....", "#####"}},
    {'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", "....."}},
    {'^', {"..#..", ".#.#.", "#...#"}},
    {'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."}},
    {'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."}},
    {'\'', {"..#..", "..#..", ".#..."}},
    {0x394, {"..#..", "..#..", ".#.#.", ".#.#.", "#...#", "#...#", "#####"}},            /* Δ */
    {0x2265, {".#...", "..#..", "...#.", "..#..", ".#...", ".....", "#####"}},           /* ≥ */
    {0xB7, {".....", ".....", ".....", ".##..", ".##..", ".....", "....."}},             /* · */
    {0x221D, {".....", ".....", ".##.#", "#..#.", "#..#.", ".##.#", "....."}},           /* ∝ */
    {0x3BC, {".....", ".....", "#...#", "#...#", "#...#", "##.##", "#.#.#", "#....", "#...."}}, /* μ */
};

static const char *const dl__box_glyph[9] = {"#####", "#...#", "#...#", "#...#", "#...#", "#...#", "#####"};

static const struct dl__glyph *dl__glyph_of(unsigned long cp) {
  for (size_t k = 0; k < sizeof dl__font / sizeof dl__font[0]; k++)
    if (dl__font[k].cp == cp) return &dl__font[k];
  return NULL;
}

int dl__raster_has_glyph(unsigned long cp) { return dl__glyph_of(cp) != NULL; }

/* the next code point of UTF-8 text (an invalid byte counts as one character) */
static unsigned long dl__utf8_next(const unsigned char **s) {
  const unsigned char *p = *s;
  unsigned long cp = p[0];
  int more = 0;
  if (cp >= 0xF0 && cp < 0xF8) cp &= 0x07, more = 3;
  else if (cp >= 0xE0) cp &= 0x0F, more = 2;
  else if (cp >= 0xC0) cp &= 0x1F, more = 1;
  else if (cp >= 0x80) more = -1;
  p++;
  for (int k = 0; k < more; k++) {
    if ((*p & 0xC0) != 0x80) {
      cp = 0xFFFD;
      break;
    }
    cp = (cp << 6) | (*p++ & 0x3F);
  }
  if (more < 0) cp = 0xFFFD;
  *s = p;
  return cp;
}

int dl__raster_text_width(const char *text, int size) {
  const unsigned char *p = (const unsigned char *)text;
  int n = 0;
  while (*p) {
    dl__utf8_next(&p);
    n++;
  }
  return n ? (n * DL__FONT_ADVANCE - 1) * size : 0;
}

int dl__raster_text(struct dl__canvas *c, int x, int y, int size, const char *text,
                    const unsigned char rgb[3]) {
  const unsigned char *p = (const unsigned char *)text;
  int x0 = x;
  if (size < 1) size = 1;
  while (*p) {
    const struct dl__glyph *g = dl__glyph_of(dl__utf8_next(&p));
    const char *const *rows = g ? g->row : dl__box_glyph;
    for (int r = 0; r < 9 && rows[r]; r++)
      for (int k = 0; k < DL__FONT_W && rows[r][k]; k++)
        if (rows[r][k] == '#')
          dl__raster_fill_px(c, x + k * size, y + r * size, x + (k + 1) * size, y + (r + 1) * size, rgb);
    x += DL__FONT_ADVANCE * size;
  }
  return x > x0 ? x - x0 - size : 0;
}

/* ================================================================= colour */

void dl__cubehelix(double lambda, double s, double r, double h, double g, double rgb[3]) {
  if (!(lambda > 0)) lambda = 0; /* NaN too */
  if (lambda > 1) lambda = 1;
  /* Green (2011), eq. 2: the helix about the grey diagonal; the amplitude a vanishes at both
   * ends, so black and white are reached; the coefficients are the directions in RGB
   * perpendicular to the grey axis under the luminance weights (0.30, 0.59, 0.11) */
  const double lg = pow(lambda, g), a = h * lg * (1.0 - lg) / 2.0;
  const double phi = 2.0 * M_PI * (s / 3.0 + r * lambda), cp = cos(phi), sp = sin(phi);
  const double v[3] = {lg + a * (-0.14861 * cp + 1.78277 * sp), lg + a * (-0.29227 * cp - 0.90649 * sp),
                       lg + a * (1.97294 * cp)};
  for (int k = 0; k < 3; k++) rgb[k] = v[k] < 0 ? 0 : v[k] > 1 ? 1 : v[k];
}

void dl__colormap(double t, unsigned char rgb[3]) {
  if (!(t > 0)) t = 0;
  if (t > 1) t = 1;
  double v[3];
  dl__cubehelix(0.92 - 0.84 * t, 0.5, -1.5, 1.0, 1.0, v);
  for (int k = 0; k < 3; k++) rgb[k] = (unsigned char)(255.0 * v[k] + 0.5);
}

static double dl__srgb_linear(double v) {
  return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

double dl__lightness(const double rgb[3]) {
  const double y = 0.2126 * dl__srgb_linear(rgb[0]) + 0.7152 * dl__srgb_linear(rgb[1]) +
                   0.0722 * dl__srgb_linear(rgb[2]);
  const double e = 216.0 / 24389.0, k = 24389.0 / 27.0;
  return y > e ? 116.0 * cbrt(y) - 16.0 : k * y;
}

/* ================================================================= colour bar */

/* the tick label of value v: %g with 3 digits ("0.001", "2.5", "1e-05") */
static void dl__tick_label(double v, char *buf, size_t size) {
  if (fabs(v) < 1e-300) v = 0;
  snprintf(buf, size, "%.3g", v);
}

int dl__raster_colorbar(struct dl__canvas *c, int x, int y, int w, int h, double lo, double hi,
                        int log, void (*map)(double t, unsigned char rgb[3]), int text_size,
                        const unsigned char fg[3]) {
  const int tick_len = h / 3 > 2 * text_size ? 2 * text_size : (h / 3 > 1 ? h / 3 : 1);
  const int used = h + 2 + tick_len + (DL__FONT_ASCENT + 1) * text_size;
  if (!c) return used;
  if (w < 4 || h < 2 || !(hi > lo) || (log && !(lo > 0))) return used;
  unsigned char col[3];
  for (int i = 0; i < w; i++) {
    map((i + 0.5) / w, col);
    dl__raster_fill_px(c, x + i, y, x + i + 1, y + h, col);
  }
  /* the frame */
  dl__raster_fill_px(c, x - 1, y - 1, x + w + 1, y, fg);
  dl__raster_fill_px(c, x - 1, y + h, x + w + 1, y + h + 1, fg);
  dl__raster_fill_px(c, x - 1, y, x, y + h, fg);
  dl__raster_fill_px(c, x + w, y, x + w + 1, y + h, fg);
  /* ticks: decades (with 2 and 5 when the range spans less than 2 decades) on a log axis;
   * 1, 2 or 5 × 10^k steps giving 3 … 7 ticks on a linear one */
  double ticks[64];
  int nt = 0;
  if (log) {
    const double l0 = log10(lo), l1 = log10(hi);
    const int k0 = (int)floor(l0), k1 = (int)ceil(l1);
    const int fine = l1 - l0 < 2.0;
    for (int k = k0; k <= k1 && nt < 60; k++)
      for (int m = 1; m <= 5; m += (fine ? (m == 1 ? 1 : 3) : 5)) {
        const double v = (double)m * pow(10.0, k);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9) && nt < 60) ticks[nt++] = v;
      }
  } else {
    const double span = hi - lo, e = pow(10.0, floor(log10(span / 5.0)));
    double step = e;
    for (int k = 0; k < 3 && span / step > 7.0; k++) step = e * (k == 0 ? 2 : k == 1 ? 5 : 10);
    for (double v = ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step && nt < 60; v += step)
      ticks[nt++] = fabs(v) < 1e-12 * step ? 0.0 : v;
  }
  int last_right = -(1 << 30);
  for (int k = 0; k < nt; k++) {
    const double t = log ? (log10(ticks[k]) - log10(lo)) / (log10(hi) - log10(lo)) : (ticks[k] - lo) / (hi - lo);
    const int px = x + (int)floor(t * (w - 1) + 0.5);
    dl__raster_fill_px(c, px, y + h + 1, px + 1 + (text_size > 1), y + h + 1 + tick_len, fg);
    char lab[32];
    dl__tick_label(ticks[k], lab, sizeof lab);
    const int tw = dl__raster_text_width(lab, text_size);
    int lx = px - tw / 2;
    if (lx < x - 1) lx = x - 1;
    if (lx + tw > x + w + 1) lx = x + w + 1 - tw;
    if (lx <= last_right + 2 * text_size * DL__FONT_ADVANCE / 2) continue; /* would collide */
    dl__raster_text(c, lx, y + h + 2 + tick_len, text_size, lab, fg);
    last_right = lx + tw;
  }
  return used;
}

/* ================================================================= PNG */

static void dl__be32(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24);
  p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8);
  p[3] = (unsigned char)v;
}

/* one chunk at out (length, type, data, CRC); returns the bytes written */
static size_t dl__png_chunk(unsigned char *out, const char type[4], const unsigned char *data, size_t n) {
  dl__be32(out, (uint32_t)n);
  memcpy(out + 4, type, 4);
  if (n) memcpy(out + 8, data, n);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, out + 4, (uInt)(n + 4));
  dl__be32(out + 8 + n, (uint32_t)crc);
  return n + 12;
}

static inline int dl__paeth(int a, int b, int c) {
  const int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* filter row `cur` (prev: the row above, or NULL) with filter f into out[0 … n); returns
 * the sum of |out| as signed bytes */
static unsigned long dl__png_filter(int f, const unsigned char *cur, const unsigned char *prev, size_t n,
                                    unsigned char *out) {
  unsigned long sum = 0;
  for (size_t k = 0; k < n; k++) {
    const int a = k >= 3 ? cur[k - 3] : 0, b = prev ? prev[k] : 0, c = (k >= 3 && prev) ? prev[k - 3] : 0;
    int pred = 0;
    switch (f) {
    case 1: pred = a; break;
    case 2: pred = b; break;
    case 3: pred = (a + b) / 2; break;
    case 4: pred = dl__paeth(a, b, c); break;
    default: break;
    }
    const unsigned char v = (unsigned char)(cur[k] - pred);
    out[k] = v;
    sum += v < 128 ? v : 256u - v;
  }
  return sum;
}

/* the filtered rows of c into raw [(3 w + 1) h]: each row by the filter of least sum of
 * absolute values (adaptive = 1), or all unfiltered (adaptive = 0) */
static void dl__png_rows(const struct dl__canvas *c, int adaptive, unsigned char *raw, unsigned char *trial) {
  const size_t stride = 3 * (size_t)c->w;
  for (int j = 0; j < c->h; j++) {
    const unsigned char *cur = c->rgb + stride * (size_t)j, *prev = j ? cur - stride : NULL;
    unsigned char *dst = raw + (stride + 1) * (size_t)j;
    if (!adaptive) {
      dst[0] = 0;
      memcpy(dst + 1, cur, stride);
      continue;
    }
    unsigned long best = ~0ul;
    for (int f = 0; f < 5; f++) {
      const unsigned long s = dl__png_filter(f, cur, prev, stride, trial);
      if (s < best) {
        best = s;
        dst[0] = (unsigned char)f;
        memcpy(dst + 1, trial, stride);
      }
    }
  }
}

enum dl_status dl__png_encode(const struct dl__canvas *c, int level, unsigned char **out,
                              size_t *size, struct dl_error *err) {
  *out = NULL;
  *size = 0;
  if (!c->rgb || c->w < 1 || c->h < 1) return dl_error_set(err, DL_ERR_ARG, "PNG: empty canvas");
  if (level < 0 || level > 9) level = Z_DEFAULT_COMPRESSION;
  const size_t stride = 3 * (size_t)c->w, raw_n = (stride + 1) * (size_t)c->h;
  const uLong zmax = compressBound((uLong)raw_n);
  unsigned char *raw = malloc(raw_n), *trial = malloc(stride), *z = malloc((size_t)zmax);
  unsigned char *file = malloc((size_t)zmax + 8 + 25 + 12 + 12);
  if (!raw || !trial || !z || !file) {
    free(raw);
    free(trial);
    free(z);
    free(file);
    return dl_error_set(err, DL_ERR_NOMEM, "PNG of %d x %d pixels: out of memory", c->w, c->h);
  }
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  size_t n = 0;
  memcpy(file, sig, 8);
  n += 8;
  unsigned char ihdr[13];
  dl__be32(ihdr, (uint32_t)c->w);
  dl__be32(ihdr + 4, (uint32_t)c->h);
  ihdr[8] = 8;  /* bit depth     */
  ihdr[9] = 2;  /* colour: RGB   */
  ihdr[10] = 0; /* deflate       */
  ihdr[11] = 0; /* filter method */
  ihdr[12] = 0; /* no interlace  */
  n += dl__png_chunk(file + n, "IHDR", ihdr, sizeof ihdr);
  /* IDAT: both the adaptive filters and no filter at all are tried and the smaller stream
   * kept: drawings of flat disks with anti-aliased edges repeat whole runs of pixels, which
   * deflate finds unfiltered and filtering breaks up (15–25 % smaller on movie frames) */
  uLongf best = 0;
  int zr = Z_OK;
  for (int adaptive = 1; adaptive >= 0 && zr == Z_OK; adaptive--) {
    dl__png_rows(c, adaptive, raw, trial);
    uLongf zn = zmax;
    zr = compress2(z, &zn, raw, (uLong)raw_n, level);
    if (zr == Z_OK && (best == 0 || zn < best)) {
      best = zn;
      memcpy(file + n + 8, z, zn);
    }
  }
  free(raw);
  free(trial);
  free(z);
  if (zr != Z_OK) {
    free(file);
    return dl_error_set(err, DL_ERR_IO, "PNG: zlib compress2 failed (%d)", zr);
  }
  if (best > 0x7FFFFFFFul) {
    free(file);
    return dl_error_set(err, DL_ERR_ARG, "PNG: image data of %lu bytes exceeds one IDAT chunk", (unsigned long)best);
  }
  {
    unsigned char *p = file + n;
    dl__be32(p, (uint32_t)best);
    memcpy(p + 4, "IDAT", 4);
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, p + 4, (uInt)(best + 4));
    dl__be32(p + 8 + best, (uint32_t)crc);
    n += (size_t)best + 12;
  }
  n += dl__png_chunk(file + n, "IEND", NULL, 0);
  *out = file;
  *size = n;
  return DL_OK;
}

enum dl_status dl__png_write(const struct dl__canvas *c, const char *path, struct dl_error *err) {
  unsigned char *buf;
  size_t n;
  enum dl_status st = dl__png_encode(c, 6, &buf, &n, err);
  if (st != DL_OK) return st;
  FILE *f = fopen(path, "wb");
  if (!f) {
    st = dl_error_set(err, DL_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
    free(buf);
    return st;
  }
  const size_t w = fwrite(buf, 1, n, f);
  const int bad = w != n || ferror(f);
  const int e = errno;
  free(buf);
  if (fclose(f) != 0 || bad)
    return dl_error_set(err, DL_ERR_IO, "%s: write failed: %s", path, strerror(bad ? e : errno));
  return DL_OK;
}
