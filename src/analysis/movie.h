/* movie.h — one frame of `dilato movie`: the column's layout on a canvas and the drawing of a
 * frame from plain arrays (internal to dilato, hence the dl__ names; tools/dilato/cmd_movie.c
 * reads the series, chooses the colours and streams the frames).
 *
 * A frame is a header (the counter "cycle C  frame K/N", the legend and, for a colour
 * scale, its label and colour bar) above the column: the container walls (floor and both
 * sides, drawn outside [0, L] × [0, H]), every grain as a disk of its current radius with a
 * thin darker rim, and, optionally, segments (the contact network) over the grains. The
 * layout is fixed for a whole movie, so frames do not jump. */
#ifndef DILATO_ANALYSIS_MOVIE_H
#define DILATO_ANALYSIS_MOVIE_H

#include "raster.h"

/* What the header shows besides the counter. */
#define DL__MOVIE_LEGEND_MAX 4
struct dl__movie_header {
  const char *bar_label;  /* the colour bar's label, or NULL: no colour bar       */
  double lo, hi;          /* the bar's range (lo > 0 with log)                     */
  int log;                /* 1: log10 axis                                         */
  void (*map)(double t, unsigned char rgb[3]); /* the bar's colours (dl__colormap) */
  int nlegend;            /* swatches, one line each                               */
  struct {
    unsigned char rgb[3];
    int line;             /* 1: a line sample (a contact), 0: a disk               */
    const char *text;
  } legend[DL__MOVIE_LEGEND_MAX];
};

struct dl__movie_layout {
  int width, height;      /* canvas [px]                                          */
  int text;               /* font dot size [px]                                   */
  int pad;                /* margin [px]                                          */
  int header;             /* header height [px]                                   */
  double L, H;            /* the world drawn: x in [0, L], y in [0, H] [d]        */
  double scale;           /* px per d                                             */
  double ox, oy;          /* pixel of the world origin                            */
  double wall;            /* wall thickness [d]                                   */
  double rim;             /* rim of a grain [d]                                   */
};

/* The layout of a column of width L and height H [d] at width_px pixels across (>= 64),
 * the height following the column's aspect ratio; even: both sizes rounded up to even
 * (H.264 in yuv420p needs them). */
enum dl_status dl__movie_layout(struct dl__movie_layout *ly, double L, double H, int width_px,
                                int even, const struct dl__movie_header *hd, struct dl_error *err);

/* A segment of the contact network in world units, drawn width wide. */
struct dl__movie_segment {
  double x0, y0, x1, y1;
  double width;           /* [d]                                                   */
  int sliding;            /* drawn in the sliding colour                           */
};
extern const unsigned char dl__movie_ink[3], dl__movie_paper[3], dl__movie_wall[3],
    dl__movie_contact[3], dl__movie_sliding[3];

/* Draw one frame on c (initialised to ly's size; its view is set to ly's): the header with
 * the counter text, the walls, grain i at pos [i][0..1] with radius radius[i] in colour
 * rgb[i][0..2] blended with the paper by grain_alpha (1: opaque; grains with a non-finite
 * position or radius are skipped), then the segments. */
void dl__movie_draw(struct dl__canvas *c, const struct dl__movie_layout *ly,
                    const struct dl__movie_header *hd, const char *counter, long n,
                    const double *pos, const double *radius, const unsigned char *rgb,
                    double grain_alpha, const struct dl__movie_segment *seg, long nseg);

#endif
