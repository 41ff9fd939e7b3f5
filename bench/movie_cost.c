/* movie_cost.c — what a frame of `dilato movie` costs at the paper scene's size: the
 * packing of a cached CSV (bench/cache/paper.csv: 7500 grains, L = 30) drawn at --width px
 * with the displacement colours, then
 *   in this process, per frame (median of --reps rounds of --frames frames): drawing
 *     (dl__movie_draw), PNG encoding (dl__png_encode, the .png path);
 *   the program itself on a series of --frames frames written here (the same packing,
 *     every grain moved a little each frame): `dilato movie` to .png (one frame), .mp4 and
 *     .gif, wall time per frame (median of --reps runs), ffmpeg's encoding included.
 * Prints a table with the machine, the commit, the load and the medians.
 *
 * usage: movie_cost DILATO PACKING.csv [--width W] [--frames F] [--reps R] [--dir DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "bench_util.h"
#include "dilato/dilato.h"
#include "dilato/series.h"
#include "movie.h"

static double run(const char *cmd) {
  const double t0 = bench_now();
  int rc = system(cmd);
  const double t = bench_now() - t0;
  if (rc != 0) {
    fprintf(stderr, "movie_cost: failed (%d): %s\n", rc, cmd);
    exit(1);
  }
  return t;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: movie_cost DILATO PACKING.csv [--width W] [--frames F] [--reps R] [--dir DIR]\n");
    return 2;
  }
  const char *dilato = argv[1], *pack_path = argv[2], *dir = "/tmp";
  int width = 800, frames = 20, reps = 5;
  for (int a = 3; a + 1 < argc; a += 2) {
    if (!strcmp(argv[a], "--width")) width = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--frames")) frames = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--reps")) reps = atoi(argv[a + 1]);
    else if (!strcmp(argv[a], "--dir")) dir = argv[a + 1];
    else {
      fprintf(stderr, "movie_cost: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  if (frames < 2 || reps < 1 || reps > 64) {
    fprintf(stderr, "movie_cost: --frames >= 2, --reps 1 ... 64\n");
    return 2;
  }
  struct pack pk;
  if (read_pack(pack_path, &pk) != 0 || pk.n < 1) {
    fprintf(stderr, "movie_cost: cannot read %s (bench/make_packing writes it; bench/README.md)\n", pack_path);
    return 1;
  }
  const long n = pk.n;
  const double L = 30.0;
  double *pos = malloc(sizeof *pos * 2 * (size_t)n), *rad = malloc(sizeof *rad * (size_t)n);
  unsigned char *rgb = malloc(3 * (size_t)n);
  double H = 0;
  for (long i = 0; i < n; i++) {
    pos[2 * i] = pk.x[i];
    pos[2 * i + 1] = pk.y[i];
    rad[i] = pk.r[i];
    H = fmax(H, pk.y[i] + pk.r[i]);
  }
  struct dl_error err = {0};
  struct dl__movie_header hd = {.bar_label = "|Δr| since the previous frame [d], log scale", .lo = 1e-5,
                                .hi = 1e-2, .log = 1, .map = dl__colormap};
  struct dl__movie_layout ly;
  struct dl__canvas cv;
  if (dl__movie_layout(&ly, L, H, width, 1, &hd, &err) != DL_OK ||
      dl__canvas_init(&cv, ly.width, ly.height, dl__movie_paper, &err) != DL_OK) {
    fprintf(stderr, "movie_cost: %s\n", err.msg);
    return 1;
  }
  struct utsname u;
  uname(&u);
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = NAN;
  printf("# movie_cost (dilato %s, %s): %ld grains, L = %g, H = %.1f d, %d x %d px, %d frames, %d reps; "
         "%s %s, %ld CPUs, load %.2f (a shared machine: other processes ran beside)\n",
         dl_version(), dl_git_hash(), n, L, H, ly.width, ly.height, frames, reps, u.nodename, u.machine,
         sysconf(_SC_NPROCESSORS_ONLN), load[0]);

  /* ---- in process: drawing and PNG per frame */
  double tdraw[64], tpng[64];
  size_t png_bytes = 0;
  for (int r = 0; r < reps; r++) {
    double d = 0, p = 0;
    for (int f = 0; f < frames; f++) {
      for (long i = 0; i < n; i++) /* a colour per grain that changes with the frame */
        dl__colormap(fmod(0.37 * (double)i + 0.11 * f, 1.0), rgb + 3 * i);
      double t0 = bench_now();
      dl__movie_draw(&cv, &ly, &hd, "cycle 1000  frame 1000/1000", n, pos, rad, rgb, 1.0, NULL, 0);
      d += bench_now() - t0;
      unsigned char *buf;
      t0 = bench_now();
      if (dl__png_encode(&cv, 6, &buf, &png_bytes, &err) != DL_OK) {
        fprintf(stderr, "movie_cost: %s\n", err.msg);
        return 1;
      }
      p += bench_now() - t0;
      free(buf);
    }
    tdraw[r] = d / frames;
    tpng[r] = p / frames;
  }

  /* ---- the program on a series of `frames` frames */
  char series[1024], cmd[4096];
  snprintf(series, sizeof series, "%s/movie_cost-%ld.h5", dir, (long)getpid());
  struct dl_series_params prm = {.n = n, .width = L, .dt = 1e-4, .steps_per_cycle = 100, .amplitude = 1e-3,
                                 .kn = 1e5, .kt = 3.3e4, .mu = 0.3, .eta = 100, .gravity = 9.81,
                                 .density = 1.2732395447351628, .diameter = 1, .wall_friction = 0.3,
                                 .slice_height = 1, .nslices = 0, .scene_text = "# bench/movie_cost.c\n"};
  struct dl_series_writer *w;
  if (dl_series_create(series, &prm, rad, 0, &w, &err) != DL_OK) {
    fprintf(stderr, "movie_cost: %s\n", err.msg);
    return 1;
  }
  for (int f = 0; f < frames; f++) {
    for (long i = 0; i < n; i++) pos[2 * i + (i + f) % 2] += 1e-4 * (1.0 + (double)((i * 37 + f) % 100));
    struct dl_series_obs o = {.cycle = f, .phi = 0.8, .coordination = 4, .height = H};
    if (dl_series_append(w, 100L * (f + 1), 100.0 * (f + 1) * prm.dt, pos, NULL, &o, &err) != DL_OK) {
      fprintf(stderr, "movie_cost: %s\n", err.msg);
      return 1;
    }
  }
  if (dl_series_close(w, &err) != DL_OK) {
    fprintf(stderr, "movie_cost: %s\n", err.msg);
    return 1;
  }
  double tp[64], tm[64], tg[64];
  for (int r = 0; r < reps; r++) {
    snprintf(cmd, sizeof cmd, "'%s' movie '%s' --out '%s/movie_cost.png' --log --width %d --quiet", dilato, series,
             dir, width);
    tp[r] = run(cmd);
    snprintf(cmd, sizeof cmd, "'%s' movie '%s' --out '%s/movie_cost.mp4' --log --width %d --quiet", dilato, series,
             dir, width);
    tm[r] = run(cmd) / frames;
    snprintf(cmd, sizeof cmd, "'%s' movie '%s' --out '%s/movie_cost.gif' --log --width %d --quiet", dilato, series,
             dir, width);
    tg[r] = run(cmd) / frames;
  }
  remove(series);
  snprintf(cmd, sizeof cmd, "%s/movie_cost.png", dir), remove(cmd);
  snprintf(cmd, sizeof cmd, "%s/movie_cost.mp4", dir), remove(cmd);
  snprintf(cmd, sizeof cmd, "%s/movie_cost.gif", dir), remove(cmd);
  char xdmf[1100];
  snprintf(xdmf, sizeof xdmf, "%s/movie_cost-%ld.xdmf", dir, (long)getpid());
  remove(xdmf);
  printf("# %-46s %10s  (median of %d; min .. max)\n", "what", "ms/frame", reps);
  double v[64];
#define ROW(name, arr, scale)                                                                          \
  do {                                                                                                 \
    double lo = 1e300, hi = 0;                                                                         \
    for (int r = 0; r < reps; r++) v[r] = arr[r] * (scale), lo = fmin(lo, v[r]), hi = fmax(hi, v[r]); \
    printf("%-48s %10.1f  (%.1f .. %.1f)\n", name, bench_median(v, reps), lo, hi);                     \
  } while (0)
  ROW("draw a frame (in process)", tdraw, 1e3);
  ROW("PNG-encode a frame (in process)", tpng, 1e3);
  ROW("dilato movie --out F.png (1 frame, whole run)", tp, 1e3);
  ROW("dilato movie --out F.mp4 (per frame)", tm, 1e3);
  ROW("dilato movie --out F.gif (per frame)", tg, 1e3);
  printf("# PNG of one frame: %zu bytes\n", png_bytes);
  dl__canvas_free(&cv);
  free(pos);
  free(rad);
  free(rgb);
  return 0;
}
