/* raster.h — an RGB canvas with anti-aliased disks and lines, a bitmap font, a colour map,
 * a colour bar and a PNG writer: what `dilato movie` draws its frames with (internal to
 * dilato; not part of the installed API, hence the dl__ names).
 *
 * Pixels: row 0 at the top, 3 bytes (R, G, B) per pixel, pixel (i, j) covering
 * [i, i + 1) × [j, j + 1) with its centre at (i + 0.5, j + 0.5). Shapes in world units
 * (grain diameters d) go through the canvas' view: px = ox + scale·x, py = oy − scale·y
 * (y up). A shape is drawn by its coverage of each pixel (the fraction of the pixel's area
 * inside it, by a box filter across its edge), blended as dst += (src − dst)·alpha·coverage,
 * so the coverage summed over the canvas is the shape's area in pixels (tests/test_raster.c
 * measures how close). The colour map is D. A. Green's cubehelix (Bull. Astr. Soc. India
 * 39, 289, 2011): its lightness is monotone by construction, so it reads in grey and to
 * colour-blind viewers. The PNG writer is PNG 1.2 / ISO 15948 (IHDR, IDAT, IEND; 8-bit RGB,
 * no interlace) with zlib's deflate and CRC-32. */
#ifndef DILATO_ANALYSIS_RASTER_H
#define DILATO_ANALYSIS_RASTER_H

#include <stddef.h>

#include "dilato/status.h"

struct dl__canvas {
  int w, h;           /* size [px]                                                  */
  unsigned char *rgb; /* [h][w][3], row 0 at the top                                */
  double scale;       /* view: pixels per world unit (1)                            */
  double ox, oy;      /* view: pixel position of the world origin (0, 0): y is up   */
};

/* A canvas of w × h pixels filled with bg (w, h in 1 … 32768). */
enum dl_status dl__canvas_init(struct dl__canvas *c, int w, int h, const unsigned char bg[3],
                               struct dl_error *err);
void dl__canvas_free(struct dl__canvas *c);
void dl__canvas_clear(struct dl__canvas *c, const unsigned char bg[3]);
/* The view: world (x, y) lands at pixel (ox + scale·x, oy − scale·y). */
void dl__canvas_view(struct dl__canvas *c, double scale, double ox, double oy);
static inline double dl__canvas_px(const struct dl__canvas *c, double x) { return c->ox + c->scale * x; }
static inline double dl__canvas_py(const struct dl__canvas *c, double y) { return c->oy - c->scale * y; }

/* ---- shapes in world units, through the view ---- */
/* A filled disk of centre (x, y) and radius r. */
void dl__raster_disk(struct dl__canvas *c, double x, double y, double r, const unsigned char rgb[3],
                     double alpha);
/* The same in pixel coordinates (the view not applied): centre (cx, cy), radius rp [px]. */
void dl__raster_disk_px(struct dl__canvas *c, double cx, double cy, double rp, const unsigned char rgb[3],
                        double alpha);
/* A straight segment from (x0, y0) to (x1, y1) of the given width, square (butt) ends: the
 * rectangle of length |p1 − p0| and that width centred on the segment. */
void dl__raster_line(struct dl__canvas *c, double x0, double y0, double x1, double y1, double width,
                     const unsigned char rgb[3], double alpha);
/* The same in pixel coordinates (the view not applied). */
void dl__raster_line_px(struct dl__canvas *c, double x0, double y0, double x1, double y1,
                        double width, const unsigned char rgb[3], double alpha);
/* An axis-aligned rectangle [x0, x1) × [y0, y1) in pixel coordinates, opaque, whole pixels. */
void dl__raster_fill_px(struct dl__canvas *c, int x0, int y0, int x1, int y1, const unsigned char rgb[3]);

/* ---- text: a 5 × 7 bitmap font (digits, ASCII letters, + - . , : ; / = % ( ) [ ] | < > _ * ^
 * ! ? ' and the UTF-8 characters Δ ≥ · ∝ μ), each dot a size × size block ---- */
#define DL__FONT_W 5         /* dots per glyph, across                                  */
#define DL__FONT_ADVANCE 6   /* dots from one glyph to the next                          */
#define DL__FONT_ASCENT 7    /* dots above the baseline (capitals, digits)               */
#define DL__FONT_LINE 10     /* dots from one line to the next (2 for descenders, 1 gap) */
/* Draws UTF-8 text with its top-left corner at pixel (x, y); characters outside the font
 * are drawn as a hollow box. Returns the width drawn [px]. */
int dl__raster_text(struct dl__canvas *c, int x, int y, int size, const char *text,
                    const unsigned char rgb[3]);
/* The width text would take [px]. */
int dl__raster_text_width(const char *text, int size);
/* 1 when the font has a glyph for the Unicode code point cp. */
int dl__raster_has_glyph(unsigned long cp);

/* ---- colour ---- */
/* Green's cubehelix at fraction lambda in [0, 1] (clamped): start colour s, rotations r,
 * hue (saturation) h, gamma g; rgb in [0, 1] (clipped where the helix leaves the cube). Its
 * grey value 0.30 R + 0.59 G + 0.11 B equals lambda^g wherever nothing is clipped. */
void dl__cubehelix(double lambda, double s, double r, double h, double g, double rgb[3]);
/* The map of `dilato movie`: cubehelix with Green's parameters (s = 0.5, r = −1.5, h = 1,
 * g = 1) over lambda = 0.92 … 0.08, so t = 0 is pale and t = 1 dark (on a white page the
 * large values stand out); t clamped to [0, 1]. */
void dl__colormap(double t, unsigned char rgb[3]);
/* CIE 1976 lightness L* (0 … 100) of an sRGB colour (components in [0, 1]; IEC 61966-2-1
 * transfer function, D65 luminance weights). */
double dl__lightness(const double rgb[3]);

/* A horizontal colour bar at pixel (x, y), w × h, from lo (left) to hi (right) (log: a
 * log10 axis, lo > 0), with a 1-px frame, ticks and their labels below it in text of the
 * given size; map(t, rgb) gives the colour at fraction t. Returns the height used [px]
 * (bar, ticks and labels); with c NULL draws nothing and only returns it. */
int dl__raster_colorbar(struct dl__canvas *c, int x, int y, int w, int h, double lo, double hi,
                        int log, void (*map)(double t, unsigned char rgb[3]), int text_size,
                        const unsigned char fg[3]);

/* ---- PNG ---- */
/* The canvas as a PNG file in memory (*out malloc'ed, free() it; *size its length):
 * signature, IHDR (8-bit RGB), IDAT (the rows either each filtered by the PNG filter of
 * least sum of absolute differences or all unfiltered, whichever deflates smaller at the
 * given zlib level 0 … 9), IEND. */
enum dl_status dl__png_encode(const struct dl__canvas *c, int level, unsigned char **out,
                              size_t *size, struct dl_error *err);
/* The same at zlib level 6 (level 9 takes 5 times as long for 2 % less) written to path
 * (created or replaced; the caller chooses a temporary name when a partial file must
 * never appear under the final one). */
enum dl_status dl__png_write(const struct dl__canvas *c, const char *path, struct dl_error *err);

#endif
