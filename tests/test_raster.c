/* test_raster.c — the raster module of `dilato movie` (src/analysis/raster.c, movie.c):
 *   PNG: a canvas that makes every PNG row filter win somewhere, and a drawing of flat disks
 *     (which the writer stores unfiltered), are encoded, then decoded back by a reader
 *     written here from the standard (chunk lengths and CRCs, IHDR fields, zlib inflate, the
 *     five filters undone): the same pixels, bit for bit;
 *   coverage: the summed coverage of a disk is π r² and that of a segment length × width
 *     (tolerances below, from the box filter's lattice-sum error);
 *   colour: cubehelix's grey value is λ (Green 2011: a transcription error in a coefficient
 *     breaks it), its CIE L* is monotone, the map's 8-bit colours too (to a quantisation
 *     step);
 *   font: a glyph lands dot for dot, widths add up, the movie's labels have glyphs;
 *   frame: layout sizes (even when asked), a grain's centre pixel has its colour, the walls
 *     are drawn outside the column. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "dl_test.h"
#include "movie.h"
#include "raster.h"

/* ------------------------------------------------------------ a minimal PNG reader */

static uint32_t rd32(const unsigned char *p) {
  return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int paeth(int a, int b, int c) {
  int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

/* decode an 8-bit RGB, non-interlaced PNG; returns the pixels (malloc) or NULL with why;
 * used[f] counts the rows filtered with filter f */
static unsigned char *png_decode(const unsigned char *buf, size_t n, int *w, int *h, int used[5],
                                 const char **why) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  *why = "ok";
  if (n < 8 || memcmp(buf, sig, 8)) return *why = "bad signature", NULL;
  size_t at = 8, zn = 0;
  unsigned char *z = NULL;
  int seen_ihdr = 0, seen_iend = 0;
  while (at + 12 <= n && !seen_iend) {
    uint32_t len = rd32(buf + at);
    if (at + 12 + len > n) return free(z), *why = "chunk past the end", NULL;
    const unsigned char *type = buf + at + 4, *data = buf + at + 8;
    uLong crc = crc32(crc32(0L, Z_NULL, 0), type, len + 4);
    if (crc != rd32(data + len)) return free(z), *why = "CRC mismatch", NULL;
    if (!memcmp(type, "IHDR", 4)) {
      if (seen_ihdr || len != 13 || at != 8) return free(z), *why = "IHDR not first or wrong size", NULL;
      *w = (int)rd32(data);
      *h = (int)rd32(data + 4);
      if (data[8] != 8 || data[9] != 2 || data[10] || data[11] || data[12])
        return free(z), *why = "not 8-bit RGB deflate/adaptive/non-interlaced", NULL;
      seen_ihdr = 1;
    } else if (!memcmp(type, "IDAT", 4)) {
      if (!seen_ihdr) return free(z), *why = "IDAT before IHDR", NULL;
      unsigned char *nz = realloc(z, zn + len + 1);
      if (!nz) return free(z), *why = "memory", NULL;
      z = nz;
      memcpy(z + zn, data, len);
      zn += len;
    } else if (!memcmp(type, "IEND", 4)) {
      if (len) return free(z), *why = "IEND with data", NULL;
      seen_iend = 1;
    } else if (!(type[0] & 0x20)) {
      return free(z), *why = "unknown critical chunk", NULL;
    }
    at += 12 + len;
  }
  if (!seen_iend || at != n) return free(z), *why = "no IEND at the end", NULL;
  const size_t stride = 3 * (size_t)*w;
  uLongf rawn = (uLongf)((stride + 1) * (size_t)*h);
  unsigned char *raw = malloc(rawn), *px = malloc(stride * (size_t)*h);
  uLongf got = rawn;
  if (!raw || !px || uncompress(raw, &got, z, (uLong)zn) != Z_OK || got != rawn) {
    free(raw), free(px), free(z);
    return *why = "inflate failed or wrong length", NULL;
  }
  free(z);
  for (int j = 0; j < *h; j++) {
    const unsigned char *src = raw + (stride + 1) * (size_t)j;
    unsigned char *cur = px + stride * (size_t)j, *prev = j ? cur - stride : NULL;
    int f = src[0];
    if (f > 4) return free(raw), free(px), *why = "bad filter type", NULL;
    used[f]++;
    for (size_t k = 0; k < stride; k++) {
      int a = k >= 3 ? cur[k - 3] : 0, b = prev ? prev[k] : 0, c = k >= 3 && prev ? prev[k - 3] : 0;
      int p = f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : f == 4 ? paeth(a, b, c) : 0;
      cur[k] = (unsigned char)(src[1 + k] + p);
    }
  }
  free(raw);
  return px;
}

static void test_png(void) {
  const int W = 97, H = 64;
  const unsigned char black[3] = {0, 0, 0};
  struct dl__canvas c;
  struct dl_error err = {0};
  DL_CHECK(dl__canvas_init(&c, W, H, black, &err) == DL_OK);
  uint32_t s = 12345;
  for (int j = 0; j < H; j++)
    for (int i = 0; i < W; i++) {
      unsigned char *p = c.rgb + 3 * (j * W + i);
      if (j < 12) { /* noise: no filter helps */
        for (int k = 0; k < 3; k++) p[k] = (unsigned char)((s = s * 1664525u + 1013904223u) >> 24);
      } else if (j < 24) { /* a horizontal ramp: sub */
        p[0] = (unsigned char)(7 * i), p[1] = (unsigned char)(3 * i + 1), p[2] = (unsigned char)(200 - i);
      } else if (j < 36) { /* rows that repeat noise of the row above: up */
        if (j == 24)
          for (int k = 0; k < 3; k++) p[k] = (unsigned char)((s = s * 1664525u + 1013904223u) >> 24);
        else
          memcpy(p, p - 3 * W, 3);
      } else { /* a smooth 2-D field: average or Paeth */
        p[0] = (unsigned char)(i * j / 9), p[1] = (unsigned char)(i + 2 * j), p[2] = (unsigned char)(3 * j);
      }
    }
  const unsigned char red[3] = {230, 40, 10};
  dl__raster_disk_px(&c, 70.3, 50.7, 9.2, red, 0.8);
  unsigned char *png = NULL;
  size_t n = 0;
  DL_CHECK(dl__png_encode(&c, 9, &png, &n, &err) == DL_OK);
  int w = 0, h = 0, used[5] = {0};
  const char *why;
  unsigned char *px = png ? png_decode(png, n, &w, &h, used, &why) : NULL;
  DL_CHECK_MSG(px != NULL, "decoding our PNG: %s", px ? "" : why);
  if (px) {
    DL_CHECK(w == W && h == H);
    DL_CHECK_MSG(!memcmp(px, c.rgb, (size_t)W * H * 3), "decoded pixels differ from the canvas");
    int kinds = 0;
    for (int f = 0; f < 5; f++) kinds += used[f] > 0;
    DL_CHECK_MSG(kinds >= 3, "only %d filter types used (none %d sub %d up %d avg %d paeth %d)", kinds,
                 used[0], used[1], used[2], used[3], used[4]);
    printf("png: %d x %d, %zu bytes; rows by filter: none %d sub %d up %d average %d paeth %d\n", W, H, n,
           used[0], used[1], used[2], used[3], used[4]);
  }
  /* a flipped bit anywhere in a chunk is caught by its CRC */
  if (png) {
    png[40] ^= 0x10;
    unsigned char *bad = png_decode(png, n, &w, &h, used, &why);
    DL_CHECK_MSG(bad == NULL && !strcmp(why, "CRC mismatch"), "a corrupted byte: %s", why);
    free(bad);
  }
  /* written to a file (zlib level 6): it decodes to the same pixels */
  DL_CHECK(dl__png_write(&c, "test_raster.png", &err) == DL_OK);
  FILE *f = fopen("test_raster.png", "rb");
  unsigned char *back = malloc(1 << 20);
  size_t m = f && back ? fread(back, 1, 1 << 20, f) : 0;
  unsigned char *px2 = m ? png_decode(back, m, &w, &h, used, &why) : NULL;
  DL_CHECK_MSG(px2 && w == W && h == H && !memcmp(px2, c.rgb, (size_t)W * H * 3), "the PNG file: %s", why);
  if (f) fclose(f);
  free(back);
  free(px2);
  /* a drawing of flat disks, which deflates smaller unfiltered: that path decodes too */
  {
    struct dl__canvas d;
    const unsigned char white[3] = {255, 255, 255}, col[2][3] = {{20, 120, 220}, {200, 40, 40}};
    DL_CHECK(dl__canvas_init(&d, 120, 90, white, &err) == DL_OK);
    for (int k = 0; k < 30; k++) dl__raster_disk_px(&d, 10 + 17.3 * (k % 6), 10 + 16.1 * (k / 6), 7.7, col[k % 2], 1.0);
    unsigned char *q = NULL;
    size_t qn = 0;
    int u2[5] = {0};
    DL_CHECK(dl__png_encode(&d, 9, &q, &qn, &err) == DL_OK);
    unsigned char *qp = q ? png_decode(q, qn, &w, &h, u2, &why) : NULL;
    DL_CHECK_MSG(qp && w == 120 && h == 90 && !memcmp(qp, d.rgb, 120 * 90 * 3), "flat disks: %s", why);
    printf("png of flat disks: %zu bytes; rows by filter: none %d sub %d up %d average %d paeth %d\n", qn, u2[0],
           u2[1], u2[2], u2[3], u2[4]);
    free(q);
    free(qp);
    dl__canvas_free(&d);
  }
  DL_CHECK(dl__png_write(&c, "no/such/folder/x.png", &err) == DL_ERR_IO);
  DL_CHECK_STR_CONTAINS(err.msg, "no/such/folder/x.png: cannot create");
  free(px);
  free(png);
  dl__canvas_free(&c);
}

/* ------------------------------------------------------------ coverage */

/* summed coverage of channel 0 (white on black) in pixels; *touched (may be NULL): the
 * pixels partly covered, each of which carries up to half an 8-bit step of rounding */
static double covered_n(const struct dl__canvas *c, long *touched) {
  double s = 0;
  long t = 0;
  for (long k = 0; k < (long)c->w * c->h; k++) {
    s += c->rgb[3 * k] / 255.0;
    t += c->rgb[3 * k] > 0 && c->rgb[3 * k] < 255;
  }
  if (touched) *touched = t;
  return s;
}
static double covered(const struct dl__canvas *c) { return covered_n(c, NULL); }

static void test_disk_area(void) {
  const unsigned char black[3] = {0, 0, 0}, white[3] = {255, 255, 255};
  struct dl__canvas c;
  struct dl_error err = {0};
  DL_CHECK(dl__canvas_init(&c, 128, 128, black, &err) == DL_OK);
  static const double radii[] = {1.5, 2.5, 4.0, 7.3, 12.0, 25.5, 50.0};
  double worst_rel = 0, worst_abs = 0, bias = 0;
  int ndraw = 0;
  for (size_t k = 0; k < sizeof radii / sizeof radii[0]; k++)
    for (int off = 0; off < 8; off++) {
      const double r = radii[k], cx = 64 + 0.137 * off, cy = 64 + 0.291 * off;
      dl__canvas_clear(&c, black);
      dl__raster_disk_px(&c, cx, cy, r, white, 1.0);
      long touched;
      const double a = covered_n(&c, &touched), want = M_PI * r * r, d = fabs(a - want);
      /* the 8-bit rounding of the edge pixels (half a step each) and 0.1 px² for the
       * tangent-edge approximation (measured: within 0.06 px² of that rounding bound) */
      DL_CHECK_MSG(d <= 0.1 + touched * 0.5 / 255, "disk r = %g at (%g, %g): %.4f px², pi r² = %.4f", r, cx,
                   cy, a, want);
      bias += a - want;
      ndraw++;
      if (d / want > worst_rel) worst_rel = d / want;
      if (d > worst_abs) worst_abs = d;
    }
  bias /= ndraw;
  /* the rounding averages out over the draws; a systematic excess (π/12 = 0.26 px² without
   * the radius correction) would not */
  DL_CHECK_MSG(fabs(bias) < 0.05, "mean of sum - pi r^2 over the disks: %.4f px^2", bias);
  printf("disk area: worst |sum - pi r^2| = %.3f px^2, worst relative %.2e (r = 1.5 ... 50 px), "
         "mean %+.4f px^2\n", worst_abs, worst_rel, bias);
  /* in world units through a view: 10 px per d, a disk of radius 0.8 d has 64 pi px² */
  dl__canvas_clear(&c, black);
  dl__canvas_view(&c, 10.0, 20.0, 100.0);
  dl__raster_disk(&c, 4.0, 4.0, 0.8, white, 1.0);
  DL_CHECK_REL(covered(&c), M_PI * 64.0, 5e-3);
  DL_CHECK(c.rgb[3 * (60 * 128 + 60)] == 255); /* its centre (px 60, py 60) fully covered */
  /* alpha 0.5: half the coverage */
  dl__canvas_clear(&c, black);
  dl__raster_disk(&c, 4.0, 4.0, 0.8, white, 0.5);
  DL_CHECK_REL(covered(&c), 0.5 * M_PI * 64.0, 5e-3);
  dl__canvas_free(&c);
}

static void test_line_coverage(void) {
  const unsigned char black[3] = {0, 0, 0}, white[3] = {255, 255, 255};
  struct dl__canvas c;
  struct dl_error err = {0};
  DL_CHECK(dl__canvas_init(&c, 160, 160, black, &err) == DL_OK);
  static const double ang[] = {0, 17, 30, 45, 62, 90, 123};
  static const double wid[] = {0.5, 1.0, 2.0, 3.3, 8.0};
  double worst = 0;
  for (size_t a = 0; a < sizeof ang / sizeof ang[0]; a++)
    for (size_t k = 0; k < sizeof wid / sizeof wid[0]; k++) {
      const double len = 57.3, th = ang[a] * M_PI / 180, x0 = 52.21, y0 = 61.77;
      dl__canvas_clear(&c, black);
      dl__raster_line_px(&c, x0, y0, x0 + len * cos(th), y0 + len * sin(th), wid[k], white, 1.0);
      long touched;
      const double got = covered_n(&c, &touched), want = len * wid[k], d = fabs(got - want), rel = d / want;
      /* exact to the 8-bit rounding (half a step per edge pixel) when axis-aligned; at an
       * angle only the four corner pixels are approximate: 0.5 px² more */
      DL_CHECK_MSG(d <= touched * 0.5 / 255 + (fmod(ang[a], 90) == 0 ? 1e-9 : 0.5),
                   "line at %g deg, width %g: %.3f px², want %.3f", ang[a], wid[k], got, want);
      if (rel > worst) worst = rel;
    }
  printf("line coverage: worst |sum - length x width| / (length x width) = %.2e\n", worst);
  /* the same through the view: a wall 0.25 d thick, 4 d long at 10 px per d = 100 px² */
  dl__canvas_clear(&c, black);
  dl__canvas_view(&c, 10.0, 30.0, 150.0);
  dl__raster_line(&c, 1.0, 1.0, 1.0, 5.0, 0.25, white, 1.0);
  DL_CHECK_REL(covered(&c), 100.0, 2e-3);
  /* a zero-length or zero-width segment draws nothing */
  dl__canvas_clear(&c, black);
  dl__raster_line(&c, 1.0, 1.0, 1.0, 1.0, 0.5, white, 1.0);
  dl__raster_line(&c, 1.0, 1.0, 3.0, 1.0, 0.0, white, 1.0);
  DL_CHECK(covered(&c) == 0.0);
  dl__canvas_free(&c);
}

/* ------------------------------------------------------------ colour */

static void test_colour(void) {
  /* cubehelix's grey value is lambda wherever the helix stays in the cube (Green's
   * defaults stay in it for every lambda) */
  double worst = 0;
  for (int k = 0; k <= 1000; k++) {
    double rgb[3], l = k / 1000.0;
    dl__cubehelix(l, 0.5, -1.5, 1.0, 1.0, rgb);
    double g = 0.30 * rgb[0] + 0.59 * rgb[1] + 0.11 * rgb[2];
    if (fabs(g - l) > worst) worst = fabs(g - l);
  }
  DL_CHECK_MSG(worst < 2e-5, "grey value of cubehelix departs from lambda by %.2e", worst);
  double rgb[3];
  dl__cubehelix(0, 0.5, -1.5, 1, 1, rgb);
  DL_CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
  dl__cubehelix(1, 0.5, -1.5, 1, 1, rgb);
  DL_CHECK(fabs(rgb[0] - 1) < 1e-12 && fabs(rgb[1] - 1) < 1e-12 && fabs(rgb[2] - 1) < 1e-12);
  /* the helix turns: not a grey ramp (hue present at mid lambda) */
  dl__cubehelix(0.5, 0.5, -1.5, 1, 1, rgb);
  DL_CHECK(fmax(rgb[0], fmax(rgb[1], rgb[2])) - fmin(rgb[0], fmin(rgb[1], rgb[2])) > 0.2);
  /* perceptual order: CIE L* strictly increases with lambda */
  double prev = -1, min_step = 1e9;
  for (int k = 0; k <= 1000; k++) {
    dl__cubehelix(k / 1000.0, 0.5, -1.5, 1, 1, rgb);
    const double L = dl__lightness(rgb);
    if (k) min_step = fmin(min_step, L - prev);
    prev = L;
  }
  DL_CHECK_MSG(min_step > 0, "L* of cubehelix not increasing: smallest step %.3g", min_step);
  /* the movie's map, as 8-bit colours: L* decreases from t = 0 to 1 by at least 75 in all,
   * and never rises by more than a quantisation step (0.3) */
  double first = 0, last = 0, worst_rise = 0;
  prev = 1e9;
  for (int k = 0; k <= 256; k++) {
    unsigned char c8[3];
    dl__colormap(k / 256.0, c8);
    const double v[3] = {c8[0] / 255.0, c8[1] / 255.0, c8[2] / 255.0}, L = dl__lightness(v);
    if (k == 0) first = L;
    last = L;
    worst_rise = fmax(worst_rise, L - prev);
    prev = L;
  }
  DL_CHECK_MSG(first - last > 75, "the map spans L* %.1f ... %.1f only", first, last);
  DL_CHECK_MSG(worst_rise <= 0.3, "the map's L* rises by %.3f somewhere", worst_rise);
  printf("colour map: L* from %.1f (t = 0) to %.1f (t = 1), largest 8-bit rise %.3f\n", first, last, worst_rise);
  /* lightness of known colours (sRGB white 100, black 0, mid grey 0.5 -> 53.39) */
  const double white[3] = {1, 1, 1}, black[3] = {0, 0, 0}, grey[3] = {0.5, 0.5, 0.5};
  DL_CHECK_NEAR(dl__lightness(white), 100.0, 1e-6);
  DL_CHECK_NEAR(dl__lightness(black), 0.0, 1e-12);
  DL_CHECK_NEAR(dl__lightness(grey), 53.389, 1e-2);
}

/* ------------------------------------------------------------ font and colour bar */

static void test_font(void) {
  const unsigned char bg[3] = {255, 255, 255}, ink[3] = {0, 0, 0};
  struct dl__canvas c;
  struct dl_error err = {0};
  DL_CHECK(dl__canvas_init(&c, 64, 24, bg, &err) == DL_OK);
  /* "1" at dot size 2 from (3, 4): row 0 ..#.., row 6 .###. */
  int w = dl__raster_text(&c, 3, 4, 2, "1", ink);
  DL_CHECK(w == 10 && w == dl__raster_text_width("1", 2));
  static const char *one[7] = {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."};
  int bad = 0;
  for (int r = 0; r < 7; r++)
    for (int k = 0; k < 5; k++)
      for (int dy = 0; dy < 2; dy++)
        for (int dx = 0; dx < 2; dx++) {
          const unsigned char *p = c.rgb + 3 * ((4 + 2 * r + dy) * 64 + 3 + 2 * k + dx);
          bad += (one[r][k] == '#') != (p[0] == 0);
        }
  DL_CHECK_MSG(bad == 0, "%d pixels of the glyph '1' wrong", bad);
  /* widths: n characters (UTF-8 counted as characters) take (6 n − 1) dots */
  DL_CHECK(dl__raster_text_width("cycle 12  frame 3/16", 1) == 20 * 6 - 1);
  DL_CHECK(dl__raster_text_width("|Δr|", 3) == (4 * 6 - 1) * 3);
  DL_CHECK(dl__raster_text_width("", 2) == 0);
  /* every character the movie writes has a glyph (a missing one would be drawn as a box) */
  const char *labels = "cycle 0123456789 frame / phase |Δr| since the previous frame [d], log scale "
                       "hot: > 5 x mean (rattler, others) grain id contact width ∝ F_n sliding no previous "
                       "frame: grey ABCDEFGHIJKLMNOPQRSTUVWXYZ abcdefghijklmnopqrstuvwxyz +-=%.:;<>_*^!?'·≥μ";
  const unsigned char *p = (const unsigned char *)labels;
  int missing = 0;
  while (*p) {
    unsigned long cp = *p++;
    if (cp >= 0xC0) { /* the few multi-byte characters above */
      int more = cp >= 0xE0 ? 2 : 1;
      cp &= more == 2 ? 0x0F : 0x1F;
      while (more-- && *p) cp = cp << 6 | (*p++ & 0x3F);
    }
    if (!dl__raster_has_glyph(cp)) {
      missing++;
      fprintf(stderr, "no glyph for U+%04lX\n", cp);
    }
  }
  DL_CHECK(missing == 0);
  DL_CHECK(!dl__raster_has_glyph('@'));
  /* a character outside the font is a hollow box: its corner dots are set, its centre not */
  dl__canvas_clear(&c, bg);
  dl__raster_text(&c, 0, 0, 1, "@", ink);
  DL_CHECK(c.rgb[0] == 0 && c.rgb[3 * 4] == 0 && c.rgb[3 * (3 * 64 + 2)] == 255);
  dl__canvas_free(&c);

  /* the colour bar: its ends show the map's ends, its ticks are labelled below it */
  struct dl__canvas b;
  DL_CHECK(dl__canvas_init(&b, 220, 40, bg, &err) == DL_OK);
  const int used = dl__raster_colorbar(&b, 10, 5, 200, 8, 1e-4, 1e-1, 1, dl__colormap, 1, ink);
  DL_CHECK(used == dl__raster_colorbar(NULL, 10, 5, 200, 8, 1e-4, 1e-1, 1, dl__colormap, 1, ink));
  unsigned char m0[3], m1[3];
  dl__colormap(0.5 / 200, m0);
  dl__colormap(199.5 / 200, m1);
  DL_CHECK(!memcmp(b.rgb + 3 * (9 * 220 + 10), m0, 3) && !memcmp(b.rgb + 3 * (9 * 220 + 209), m1, 3));
  int inked = 0; /* label dots below the bar */
  for (int j = 5 + 8 + 2; j < 40; j++)
    for (int i = 0; i < 220; i++) inked += b.rgb[3 * (j * 220 + i)] == 0;
  DL_CHECK_MSG(inked > 60, "only %d dots of tick labels under the bar", inked);
  dl__canvas_free(&b);
}

/* ------------------------------------------------------------ a frame */

static void test_frame(void) {
  struct dl__movie_layout ly;
  struct dl_error err = {0};
  struct dl__movie_header hd = {.bar_label = "|Δr| since the previous frame [d]", .lo = 0, .hi = 0.1, .log = 0,
                                .map = dl__colormap, .nlegend = 0};
  DL_CHECK(dl__movie_layout(&ly, 20.0, 45.0, 801, 1, &hd, &err) == DL_OK);
  DL_CHECK(ly.width == 802 && ly.height % 2 == 0);
  DL_CHECK(ly.height > ly.header + (int)(45.0 * ly.scale));
  DL_CHECK(dl__movie_layout(&ly, 20.0, 45.0, 801, 0, &hd, &err) == DL_OK);
  DL_CHECK(ly.width == 801);
  DL_CHECK_NEAR(ly.scale * 20.0 + 2 * ly.wall * ly.scale + 2 * ly.pad, 801.0, 1e-9);
  DL_CHECK(dl__movie_layout(&ly, 20.0, 45.0, 10, 0, &hd, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "width 10 px");
  DL_CHECK(dl__movie_layout(&ly, 30.0, 5000.0, 800, 0, &hd, &err) == DL_ERR_ARG);
  DL_CHECK_STR_CONTAINS(err.msg, "give a smaller width");

  /* a label too wide for the frame wraps at spaces: one more text line in the header */
  {
    struct dl__movie_layout narrow, short_narrow, wide, short_wide;
    struct dl__movie_header lh = hd;
    lh.bar_label = "|Δr| since the previous frame [d], log scale"; /* 44 characters: 263 px */
    DL_CHECK(dl__movie_layout(&narrow, 20.0, 45.0, 260, 0, &lh, &err) == DL_OK);
    DL_CHECK(dl__movie_layout(&wide, 20.0, 45.0, 600, 0, &lh, &err) == DL_OK);
    lh.bar_label = "short";
    DL_CHECK(dl__movie_layout(&short_narrow, 20.0, 45.0, 260, 0, &lh, &err) == DL_OK);
    DL_CHECK(dl__movie_layout(&short_wide, 20.0, 45.0, 600, 0, &lh, &err) == DL_OK);
    DL_CHECK(narrow.header == short_narrow.header + DL__FONT_LINE * narrow.text);
    DL_CHECK(wide.header == short_wide.header);
  }
  DL_CHECK(dl__movie_layout(&ly, 10.0, 10.0, 400, 1, &hd, &err) == DL_OK);
  struct dl__canvas c;
  DL_CHECK(dl__canvas_init(&c, ly.width, ly.height, dl__movie_paper, &err) == DL_OK);
  const double pos[3][2] = {{1.0, 0.5}, {5.0, 5.0}, {NAN, 2.0}}, rad[3] = {0.5, 0.6, 0.5};
  const unsigned char rgb[3][3] = {{200, 30, 30}, {20, 120, 220}, {0, 0, 0}};
  struct dl__movie_segment seg = {.x0 = 1.0, .y0 = 0.5, .x1 = 5.0, .y1 = 5.0, .width = 0.2, .sliding = 1};
  dl__movie_draw(&c, &ly, &hd, "cycle 3  frame 3/16", 3, &pos[0][0], rad, &rgb[0][0], 1.0, &seg, 0);
  const unsigned char *p0 = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, 0.5)) * c.w + (size_t)floor(dl__canvas_px(&c, 1.0)));
  const unsigned char *p1 = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, 5.0)) * c.w + (size_t)floor(dl__canvas_px(&c, 5.0)));
  DL_CHECK_MSG(!memcmp(p0, rgb[0], 3), "grain 0's centre is %d %d %d", p0[0], p0[1], p0[2]);
  DL_CHECK_MSG(!memcmp(p1, rgb[1], 3), "grain 1's centre is %d %d %d", p1[0], p1[1], p1[2]);
  /* the left wall just outside x = 0, the floor just below y = 0, the paper above the
   * column's left corner outside it */
  const unsigned char *wl = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, 5.0)) * c.w + (size_t)floor(dl__canvas_px(&c, -0.5 * ly.wall)));
  const unsigned char *fl = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, -0.5 * ly.wall)) * c.w + (size_t)floor(dl__canvas_px(&c, 5.0)));
  DL_CHECK(!memcmp(wl, dl__movie_wall, 3) && !memcmp(fl, dl__movie_wall, 3));
  const unsigned char *out = c.rgb + 3 * ((size_t)(ly.height - 1) * c.w + 0);
  DL_CHECK(!memcmp(out, dl__movie_paper, 3));
  /* the counter is drawn in the header: ink in its first text line */
  int ink = 0;
  for (int j = ly.pad; j < ly.pad + DL__FONT_ASCENT * ly.text; j++)
    for (int i = ly.pad; i < ly.pad + dl__raster_text_width("cycle 3  frame 3/16", ly.text); i++)
      ink += !memcmp(c.rgb + 3 * ((size_t)j * c.w + i), dl__movie_ink, 3);
  DL_CHECK_MSG(ink > 80, "only %d dots of the counter", ink);
  /* with a segment: the midpoint of the contact shows the sliding colour over the grains */
  dl__movie_draw(&c, &ly, &hd, "x", 3, &pos[0][0], rad, &rgb[0][0], 0.4, &seg, 1);
  const unsigned char *pm = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, 2.75)) * c.w + (size_t)floor(dl__canvas_px(&c, 3.0)));
  DL_CHECK_MSG(abs(pm[0] - dl__movie_sliding[0]) < 30 && abs(pm[1] - dl__movie_sliding[1]) < 30 &&
                   abs(pm[2] - dl__movie_sliding[2]) < 30,
               "the sliding contact's midpoint is %d %d %d", pm[0], pm[1], pm[2]);
  /* faded grains: grain 1's centre between its colour and the paper */
  p1 = c.rgb + 3 * ((size_t)floor(dl__canvas_py(&c, 5.0)) * c.w + (size_t)floor(dl__canvas_px(&c, 5.6 - 0.2)));
  DL_CHECK(p1[0] > rgb[1][0] && p1[0] < 255);
  dl__canvas_free(&c);
}

int main(void) {
  test_png();
  test_disk_area();
  test_line_coverage();
  test_colour();
  test_font();
  test_frame();
  DL_TEST_MAIN_END();
}
