/* cmd_movie.c — `dilato movie`: frames of a snapshot series drawn as a PNG, or as an MP4
 * (H.264) or GIF movie encoded by ffmpeg.
 *
 * The drawing is src/analysis/movie.c and raster.c (no library beyond zlib); this file reads
 * the series, chooses each grain's colour (its displacement since the previous frame, the
 * hot-spot rule of src/analysis/hotspots.c, its id, or none), gathers the contact network
 * when the series has one, and streams the frames as raw rgb24 to ffmpeg's standard input
 * (fork and exec, no shell). Nothing ever appears under the output's name but a complete
 * file: ffmpeg (or the PNG writer) writes to a temporary name in the same folder, which is
 * renamed at success and removed on failure or on a signal. docs/movie.md describes the
 * options and what a frame shows. */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "dilato/analysis.h"
#include "dilato/series.h"
#include "frame_range.h"
#include "movie.h"

static const char *dl__movie_help =
    "usage: dilato movie SERIES.h5 --out FILE [--frames A:B | --frame K] [options]\n"
    "\n"
    "Draws frames of a snapshot series: every grain as a disk of its current radius in the\n"
    "container (floor and side walls), a counter \"cycle C  frame K/N\" (K the frame, N the\n"
    "series' last frame) and, for a colour scale, its colour bar. FILE's ending chooses:\n"
    "  .mp4  an H.264 movie (yuv420p: both sizes rounded up to even), encoded by ffmpeg\n"
    "  .gif  an animated GIF (ffmpeg's palettegen and paletteuse)\n"
    "  .png  one frame (--frame K, default the last), written without ffmpeg\n"
    "ffmpeg is the Debian package ffmpeg (apt-get install ffmpeg); the frames are streamed to\n"
    "it as raw RGB. The output appears only when complete (a temporary name in the same\n"
    "folder is renamed at the end, removed on failure).\n"
    "\n"
    "options:\n"
    "  --out FILE             the output, ending in .mp4, .gif or .png (required)\n"
    "  --frames A:B           frames A <= k < B (negative: counted from the end; an empty\n"
    "                         side is the start or the end); --frames K: frame K only\n"
    "                         (default: every frame; for a .png, the last)\n"
    "  --frame K              the frame of a .png (the same as --frames K)\n"
    "  --color MODE           what a grain's colour shows (default displacement):\n"
    "      displacement       |Δr| since the previous frame [d]: the cubehelix map,\n"
    "                         pale to dark (grey at frame 0)\n"
    "      hotspots           the hot-spot rule of dilato-hotspots from the previous\n"
    "                         frame to this one: hot grains (|Δr| > FACTOR x the mean)\n"
    "                         vermilion, rattlers (set apart by the same rule) that\n"
    "                         moved as far sky blue, the others grey\n"
    "      id                 the grain id (the same map, 0 to N-1)\n"
    "      none               every grain grey\n"
    "  --log                  displacement on a log scale\n"
    "  --range LO:HI          the displacement scale [d] (default: 0 (log: the 1st\n"
    "                         percentile) to the 99th percentile of |Δr| over the frames\n"
    "                         drawn); larger values take the end colour\n"
    "  --factor F             hotspots: hot when |Δr| > F x the mean (default 5)\n"
    "  --contacts             draw the contact-force network (a series written with\n"
    "                         output.contacts = true): a line from centre to centre (to the\n"
    "                         contact point for a wall), width proportional to the normal\n"
    "                         force (the largest force of the first frame drawn 0.5 d wide,\n"
    "                         at most 0.8 d), sliding contacts (at the Coulomb cap) in orange\n"
    "  --width PIXELS         width of a frame, 64 ... 16384 (default 800); the height\n"
    "                         follows the column's aspect ratio (its height: the highest\n"
    "                         grain top bound of the frames drawn)\n"
    "  --fps N                frames per second of a movie, 0.1 ... 240 (default 10)\n"
    "  --quiet                no progress bar and no summary line (the progress bar is\n"
    "                         shown only when standard error is a terminal)\n"
    "  --help                 this text\n"
    "\n"
    "Exit status: 0 written, 1 error (unreadable or empty series, no contact network,\n"
    "ffmpeg missing or failing, unwritable output), 2 usage (also frames outside the\n"
    "series; nothing is written then), 75 stopped by a signal (nothing written).\n";

static int dl__movie_usage(const char *fmt, const char *arg) {
  fprintf(stderr, "dilato movie: ");
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n(see `dilato help movie`)\n");
  return DL_EXIT_USAGE;
}

enum dl__movie_kind { DL__MOVIE_PNG, DL__MOVIE_MP4, DL__MOVIE_GIF };
enum dl__movie_color { DL__COLOR_DISP, DL__COLOR_HOT, DL__COLOR_ID, DL__COLOR_NONE };

/* ---------------------------------------------------------------- temporary output, signals */

/* The temporary file and the encoder while one runs, for the signal handler. */
static char dl__movie_tmp[4096];
static volatile sig_atomic_t dl__movie_tmp_set = 0;
static volatile pid_t dl__movie_child = 0;

static void dl__movie_on_signal(int sig) {
  (void)sig;
  if (dl__movie_child > 0) kill(dl__movie_child, SIGTERM);
  if (dl__movie_tmp_set) unlink(dl__movie_tmp);
  static const char msg[] = "dilato movie: stopped by a signal; nothing written\n";
  ssize_t w = write(2, msg, sizeof msg - 1);
  (void)w;
  _exit(DL_EXIT_SIGNALLED);
}

static void dl__movie_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = dl__movie_on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
  signal(SIGPIPE, SIG_IGN); /* an encoder that dies shows as EPIPE, not as our death */
}

/* DIR/.NAME.partial-PID next to out */
static int dl__movie_tmpname(const char *out, char *buf, size_t size) {
  const char *slash = strrchr(out, '/');
  const int dirlen = slash ? (int)(slash - out + 1) : 0;
  const int n = snprintf(buf, size, "%.*s.%s.partial-%ld", dirlen, out, slash ? slash + 1 : out, (long)getpid());
  return n > 0 && (size_t)n < size;
}

/* ---------------------------------------------------------------- ffmpeg */

/* 1 when prog is an executable file on PATH (or a path to one) */
static int dl__on_path(const char *prog) {
  if (strchr(prog, '/')) return access(prog, X_OK) == 0;
  const char *path = getenv("PATH");
  if (!path) return 0;
  char buf[4096];
  for (const char *p = path;;) {
    const char *e = strchr(p, ':');
    const int len = e ? (int)(e - p) : (int)strlen(p);
    snprintf(buf, sizeof buf, "%.*s/%s", len ? len : 1, len ? p : ".", prog);
    struct stat st;
    if (stat(buf, &st) == 0 && S_ISREG(st.st_mode) && access(buf, X_OK) == 0) return 1;
    if (!e) return 0;
    p = e + 1;
  }
}

/* Start ffmpeg reading raw rgb24 frames of w x h on a pipe and writing path as kind. Returns
 * the pipe's write end (and *pid) or -1 with why in err. */
static int dl__ffmpeg_start(enum dl__movie_kind kind, int w, int h, double fps, const char *path, pid_t *pid,
                            char *err, size_t errsize) {
  char size[64], rate[64];
  snprintf(size, sizeof size, "%dx%d", w, h);
  snprintf(rate, sizeof rate, "%.6g", fps);
  const char *argv[48];
  int n = 0;
  const char *head[] = {"ffmpeg", "-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo",
                        "-pix_fmt", "rgb24", "-video_size", size, "-framerate", rate, "-i", "pipe:0"};
  for (size_t k = 0; k < sizeof head / sizeof head[0]; k++) argv[n++] = head[k];
  if (kind == DL__MOVIE_MP4) {
    const char *tail[] = {"-c:v", "libx264", "-preset", "medium", "-crf", "18", "-pix_fmt", "yuv420p",
                          "-movflags", "+faststart", "-f", "mp4"};
    for (size_t k = 0; k < sizeof tail / sizeof tail[0]; k++) argv[n++] = tail[k];
  } else {
    const char *tail[] = {"-filter_complex", "[0:v]split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse",
                          "-loop", "0", "-f", "gif"};
    for (size_t k = 0; k < sizeof tail / sizeof tail[0]; k++) argv[n++] = tail[k];
  }
  argv[n++] = path;
  argv[n] = NULL;
  int fd[2];
  if (pipe(fd) != 0) {
    snprintf(err, errsize, "cannot make a pipe to ffmpeg: %s", strerror(errno));
    return -1;
  }
  /* exec failure is reported through a close-on-exec pipe: nothing read means exec worked */
  int ex[2];
  if (pipe(ex) != 0) {
    snprintf(err, errsize, "cannot make a pipe: %s", strerror(errno));
    close(fd[0]);
    close(fd[1]);
    return -1;
  }
  fcntl(ex[1], F_SETFD, FD_CLOEXEC);
  fcntl(fd[1], F_SETFD, FD_CLOEXEC);
  pid_t p = fork();
  if (p < 0) {
    snprintf(err, errsize, "cannot start ffmpeg: fork: %s", strerror(errno));
    close(fd[0]), close(fd[1]), close(ex[0]), close(ex[1]);
    return -1;
  }
  if (p == 0) {
    close(ex[0]);
    if (dup2(fd[0], 0) < 0) _exit(127);
    close(fd[0]);
    /* the signals the parent catches are the default again in ffmpeg */
    signal(SIGPIPE, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, NULL);
    execvp("ffmpeg", (char *const *)argv);
    int e = errno;
    ssize_t wr = write(ex[1], &e, sizeof e);
    (void)wr;
    _exit(127);
  }
  close(fd[0]);
  close(ex[1]);
  int e = 0;
  ssize_t r;
  do r = read(ex[0], &e, sizeof e);
  while (r < 0 && errno == EINTR);
  close(ex[0]);
  if (r == (ssize_t)sizeof e) {
    waitpid(p, NULL, 0);
    close(fd[1]);
    snprintf(err, errsize, "cannot run ffmpeg: %s (Debian package ffmpeg: apt-get install ffmpeg)", strerror(e));
    return -1;
  }
  *pid = p;
  dl__movie_child = p;
  return fd[1];
}

/* write all of buf; 0 on success, errno on failure */
static int dl__write_all(int fd, const unsigned char *buf, size_t n) {
  while (n > 0) {
    ssize_t w = write(fd, buf, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    buf += w;
    n -= (size_t)w;
  }
  return 0;
}

/* ---------------------------------------------------------------- progress */

static double dl__now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

struct dl__progress {
  int on;          /* stderr is a terminal and not --quiet */
  double t0, last; /* start, last redraw */
  long total;
};

static void dl__progress_draw(struct dl__progress *p, long done, int final) {
  if (!p->on) return;
  const double now = dl__now();
  if (!final && now - p->last < 0.2) return;
  p->last = now;
  const int width = 30, fill = p->total > 0 ? (int)((double)width * (double)done / (double)p->total) : width;
  char bar[64];
  for (int k = 0; k < width; k++) bar[k] = k < fill ? '#' : '.';
  bar[width] = 0;
  const double el = now - p->t0, eta = done > 0 ? el * (double)(p->total - done) / (double)done : 0;
  fprintf(stderr, "\rdilato movie: [%s] %ld/%ld frames  %.1f s", bar, done, p->total, el);
  if (!final && done > 0) fprintf(stderr, "  ETA %.0f s ", eta);
  else fputs("          ", stderr);
  if (final) fputc('\n', stderr);
  fflush(stderr);
}

/* ---------------------------------------------------------------- colours */

static const unsigned char dl__grey[3] = {200, 200, 200}, dl__hot[3] = {213, 94, 0},
                           dl__rattler[3] = {86, 180, 233};

static int dl__cmp_float(const void *a, const void *b) {
  const float x = *(const float *)a, y = *(const float *)b;
  return (x > y) - (x < y);
}

/* t in [0, 1] of value v on the scale [lo, hi] (log: log10 axis) */
static double dl__scale_t(double v, double lo, double hi, int log) {
  if (log) return v > 0 ? (log10(v) - log10(lo)) / (log10(hi) - log10(lo)) : 0.0;
  return (v - lo) / (hi - lo);
}

/* The default displacement scale: |Δr| of every grain over the frames k in [a, b) with
 * k >= 1 (sampled down to at most 2^22 values): 0 (log: the 1st percentile of the positive
 * ones) to the 99th percentile. */
static enum dl_status dl__disp_range(const struct dl_series *s, long a, long b, int log, double *lo,
                                     double *hi, struct dl_error *err) {
  const long n = dl_series_ngrains(s), k0 = a > 1 ? a : 1;
  *lo = log ? 1e-4 : 0.0;
  *hi = 1.0;
  if (k0 >= b) return DL_OK; /* only frame 0: nothing moved yet */
  const double total = (double)(b - k0) * (double)n, cap = 4194304.0;
  const long stride = total > cap ? (long)ceil(total / cap) : 1;
  const size_t nmax = (size_t)(total / (double)stride) + 2;
  double *p0 = malloc(sizeof *p0 * 2 * (size_t)n), *p1 = malloc(sizeof *p1 * 2 * (size_t)n);
  float *v = malloc(sizeof *v * nmax);
  enum dl_status st = DL_OK;
  if (!p0 || !p1 || !v) {
    st = dl_error_set(err, DL_ERR_NOMEM, "displacement scale: out of memory");
    goto done;
  }
  if ((st = dl_series_read_positions(s, k0 - 1, p0, err)) != DL_OK) goto done;
  size_t m = 0;
  long count = 0;
  for (long k = k0; k < b; k++) {
    if ((st = dl_series_read_positions(s, k, p1, err)) != DL_OK) goto done;
    for (long i = 0; i < n; i++, count++) {
      if (count % stride) continue;
      const double dx = p1[2 * i] - p0[2 * i], dy = p1[2 * i + 1] - p0[2 * i + 1], d = sqrt(dx * dx + dy * dy);
      if (isfinite(d) && m < nmax) v[m++] = (float)d;
    }
    double *t = p0;
    p0 = p1;
    p1 = t;
  }
  if (m == 0) goto done;
  qsort(v, m, sizeof *v, dl__cmp_float);
  const double top = v[(size_t)floor(0.99 * (double)(m - 1))];
  *hi = top > 0 ? top : (v[m - 1] > 0 ? v[m - 1] : 1.0);
  if (log) {
    size_t first = 0;
    while (first < m && !(v[first] > 0)) first++;
    *lo = first < m ? v[first + (size_t)floor(0.01 * (double)(m - 1 - first))] : *hi / 1e3;
    if (!(*lo < *hi)) *lo = *hi / 10;
  }
done:
  free(p0);
  free(p1);
  free(v);
  return st;
}

/* ---------------------------------------------------------------- contacts */

/* The contacts of frame k as segments (pos: the frame's positions). wscale [d per force]: 0
 * on the first call, when it is set from this frame's largest normal force. */
static enum dl_status dl__contacts_segments(const struct dl_series *s, long k, const double *pos,
                                            struct dl__movie_segment **seg, long *nseg, double *wscale,
                                            struct dl_error *err) {
  struct dl_series_contact *c = NULL;
  long nc = 0;
  enum dl_status st = dl_series_read_contacts(s, k, &c, &nc, err);
  if (st != DL_OK) return st;
  struct dl__movie_segment *g = realloc(*seg, sizeof *g * (size_t)(nc > 0 ? nc : 1));
  if (!g) {
    free(c);
    return dl_error_set(err, DL_ERR_NOMEM, "frame %ld: %ld contacts: out of memory", k, nc);
  }
  *seg = g;
  if (!(*wscale > 0)) { /* the largest normal force of the first frame drawn: 0.5 d wide */
    double top = 0;
    for (long q = 0; q < nc; q++)
      if (isfinite(c[q].fn)) top = fmax(top, c[q].fn);
    *wscale = top > 0 ? 0.5 / top : 0;
  }
  const long ng = dl_series_ngrains(s);
  long m = 0;
  for (long q = 0; q < nc; q++) {
    const long i = (long)c[q].i, j = (long)c[q].j;
    if (!(c[q].fn > 0) || i < 0 || i >= ng || j >= ng) continue;
    g[m].x0 = pos[2 * i];
    g[m].y0 = pos[2 * i + 1];
    g[m].x1 = j >= 0 ? pos[2 * j] : c[q].cx;
    g[m].y1 = j >= 0 ? pos[2 * j + 1] : c[q].cy;
    g[m].width = fmin(c[q].fn * *wscale, 0.8);
    g[m].sliding = c[q].sliding != 0;
    m++;
  }
  *nseg = m;
  free(c);
  return DL_OK;
}

/* ---------------------------------------------------------------- the command */

struct dl__movie_opts {
  const char *out, *frames, *frame, *range;
  enum dl__movie_kind kind;
  enum dl__movie_color color;
  int log, contacts, quiet, width;
  double fps, factor, lo, hi;
};

/* a number that is the whole string */
static int dl__num(const char *s, double *v) {
  char *e;
  errno = 0;
  *v = strtod(s, &e);
  return e != s && !*e && !errno && isfinite(*v);
}

static int dl__ends_with(const char *s, const char *tail) {
  const size_t n = strlen(s), m = strlen(tail);
  if (n <= m) return 0;
  for (size_t k = 0; k < m; k++)
    if (tolower((unsigned char)s[n - m + k]) != tail[k]) return 0;
  return 1;
}

int dl_cli_movie(int argc, char **argv) {
  struct dl__movie_opts o = {.color = DL__COLOR_DISP, .width = 800, .fps = 10, .factor = 5};
  const char *color = NULL, *fps = NULL, *width = NULL, *factor = NULL;
  static const struct option opts[] = {{"out", required_argument, 0, 'o'},    {"frames", required_argument, 0, 'r'},
                                       {"frame", required_argument, 0, 'k'},  {"color", required_argument, 0, 'c'},
                                       {"colour", required_argument, 0, 'c'}, {"log", no_argument, 0, 'l'},
                                       {"range", required_argument, 0, 'R'},  {"factor", required_argument, 0, 'F'},
                                       {"contacts", no_argument, 0, 'C'},     {"width", required_argument, 0, 'w'},
                                       {"fps", required_argument, 0, 'f'},    {"quiet", no_argument, 0, 'q'},
                                       {"help", no_argument, 0, 'h'},         {0, 0, 0, 0}};
  optind = 1;
  opterr = 0;
  int c;
  while ((c = getopt_long(argc, argv, "o:r:k:c:lR:F:Cw:f:qh", opts, NULL)) != -1) {
    switch (c) {
    case 'o': o.out = optarg; break;
    case 'r': o.frames = optarg; break;
    case 'k': o.frame = optarg; break;
    case 'c': color = optarg; break;
    case 'l': o.log = 1; break;
    case 'R': o.range = optarg; break;
    case 'F': factor = optarg; break;
    case 'C': o.contacts = 1; break;
    case 'w': width = optarg; break;
    case 'f': fps = optarg; break;
    case 'q': o.quiet = 1; break;
    case 'h': fputs(dl__movie_help, stdout); return DL_EXIT_OK;
    default: return dl__movie_usage("unknown or incomplete option %s", argv[optind - 1]);
    }
  }
  if (optind != argc - 1) return dl__movie_usage("%s", "needs exactly one SERIES.h5");
  if (!o.out) return dl__movie_usage("%s", "--out FILE is required (FILE.mp4, FILE.gif or FILE.png)");
  if (dl__ends_with(o.out, ".mp4")) o.kind = DL__MOVIE_MP4;
  else if (dl__ends_with(o.out, ".gif")) o.kind = DL__MOVIE_GIF;
  else if (dl__ends_with(o.out, ".png")) o.kind = DL__MOVIE_PNG;
  else return dl__movie_usage("--out %s: must end in .mp4, .gif or .png", o.out);
  if (color) {
    if (!strcmp(color, "displacement")) o.color = DL__COLOR_DISP;
    else if (!strcmp(color, "hotspots")) o.color = DL__COLOR_HOT;
    else if (!strcmp(color, "id")) o.color = DL__COLOR_ID;
    else if (!strcmp(color, "none")) o.color = DL__COLOR_NONE;
    else return dl__movie_usage("--color %s: must be displacement, hotspots, id or none", color);
  }
  if ((o.log || o.range) && o.color != DL__COLOR_DISP)
    return dl__movie_usage("%s", "--log and --range set the displacement scale: they go with --color displacement");
  if (factor && o.color != DL__COLOR_HOT) return dl__movie_usage("%s", "--factor goes with --color hotspots");
  double v;
  if (factor && (!dl__num(factor, &o.factor) || !(o.factor > 0)))
    return dl__movie_usage("--factor %s: must be a number > 0", factor);
  if (width) {
    if (!dl__num(width, &v) || v != floor(v) || v < 64 || v > 16384)
      return dl__movie_usage("--width %s: must be a whole number of pixels, 64 ... 16384", width);
    o.width = (int)v;
  }
  if (fps) {
    if (o.kind == DL__MOVIE_PNG) return dl__movie_usage("--fps %s: a .png is one frame; --fps is for .mp4 and .gif", fps);
    if (!dl__num(fps, &o.fps) || !(o.fps >= 0.1 && o.fps <= 240))
      return dl__movie_usage("--fps %s: must be a number, 0.1 ... 240", fps);
  }
  if (o.range) {
    const char *colon = strchr(o.range, ':');
    char lo[64];
    if (!colon || colon - o.range >= (long)sizeof lo) return dl__movie_usage("--range %s: expected LO:HI", o.range);
    snprintf(lo, sizeof lo, "%.*s", (int)(colon - o.range), o.range);
    if (!dl__num(lo, &o.lo) || !dl__num(colon + 1, &o.hi) || !(o.hi > o.lo) || o.lo < 0)
      return dl__movie_usage("--range %s: expected LO:HI with 0 <= LO < HI [d]", o.range);
    if (o.log && !(o.lo > 0)) return dl__movie_usage("--range %s: a log scale needs LO > 0", o.range);
  }
  if (o.frame && o.frames) return dl__movie_usage("%s", "give --frame K or --frames A:B, not both");
  if (o.frame && o.kind != DL__MOVIE_PNG)
    return dl__movie_usage("--frame %s is for a .png; a movie takes --frames A:B", o.frame);
  if (o.kind != DL__MOVIE_PNG && !dl__on_path("ffmpeg")) {
    fprintf(stderr, "dilato movie: %s: a movie is encoded by ffmpeg, which is not on PATH (Debian package "
            "ffmpeg: apt-get install ffmpeg); a .png frame needs no ffmpeg\n", o.out);
    return DL_EXIT_FAIL;
  }

  const char *path = argv[optind];
  struct dl_series *s = NULL;
  struct dl_error err = {0};
  if (dl_series_open(path, &s, &err) != DL_OK) {
    fprintf(stderr, "dilato movie: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  if (strcmp(dl_series_path(s), path))
    fprintf(stderr, "dilato movie: %s is being written; reading the run's copy %s\n", path, dl_series_path(s));
  const long n = dl_series_ngrains(s), nf = dl_series_nframes(s);
  const struct dl_series_params *prm = dl_series_get_params(s);
  if (nf == 0) {
    fprintf(stderr, "dilato movie: %s: the series holds no frame yet\n", dl_series_path(s));
    dl_series_free(s);
    return DL_EXIT_FAIL;
  }
  long a = o.kind == DL__MOVIE_PNG ? nf - 1 : 0, b = nf;
  const char *sel = o.frame ? o.frame : o.frames;
  if (sel) {
    char why[160];
    int ok = dl__frame_range(sel, nf, &a, &b, why, sizeof why);
    if (ok <= 0) {
      dl_series_free(s);
      if (!ok) return dl__movie_usage(o.frame ? "--frame %s: expected a frame index K" :
                                              "--frames %s: expected A:B, A:, :B or K (frame indices)", sel);
      fprintf(stderr, "dilato movie: %s %s: %s: %s has %ld frames, 0..%ld (negative indices count from the "
              "end)\n(see `dilato help movie`)\n", o.frame ? "--frame" : "--frames", sel, why, path, nf, nf - 1);
      return DL_EXIT_USAGE;
    }
    if (o.kind == DL__MOVIE_PNG && b - a != 1) {
      dl_series_free(s);
      return dl__movie_usage("--frames %s: a .png holds one frame: give --frame K", sel);
    }
  }
  if (o.contacts && !dl_series_has_contacts(s)) {
    fprintf(stderr, "dilato movie: --contacts: %s has no contact network (a run writes it with output.contacts "
            "= true)\n", dl_series_path(s));
    dl_series_free(s);
    return DL_EXIT_FAIL;
  }

  int rc = DL_EXIT_FAIL, fd = -1;
  pid_t pid = 0;
  double *pos = malloc(sizeof *pos * 2 * (size_t)n), *prev = malloc(sizeof *prev * 2 * (size_t)n);
  double *rad = malloc(sizeof *rad * (size_t)n), *disp = malloc(sizeof *disp * (size_t)n);
  double *top = malloc(sizeof *top * (size_t)nf), *phase = malloc(sizeof *phase * (size_t)nf);
  double *cyc = malloc(sizeof *cyc * (size_t)nf);
  unsigned char *rgb = malloc(3 * (size_t)n), *hot = malloc((size_t)n), *ratt = calloc((size_t)n, 1);
  int *nc0 = malloc(sizeof *nc0 * (size_t)n), *nc1 = malloc(sizeof *nc1 * (size_t)n);
  struct dl__movie_segment *seg = NULL;
  long nseg = 0;
  double wscale = 0; /* contact width per unit normal force, set at the first frame drawn */
  struct dl__canvas cv = {0};
  if (!pos || !prev || !rad || !disp || !top || !phase || !cyc || !rgb || !hot || !ratt || !nc0 || !nc1) {
    fprintf(stderr, "dilato movie: out of memory for %ld grains\n", n);
    goto done;
  }
  if (dl_series_read_scalar(s, "top_bound", top, &err) != DL_OK ||
      dl_series_read_scalar(s, "phase", phase, &err) != DL_OK ||
      dl_series_read_scalar(s, "cycle", cyc, &err) != DL_OK) {
    fprintf(stderr, "dilato movie: %s\n", err.msg);
    goto done;
  }
  /* the column drawn: [0, L] x [0, H], H the highest bound on the grain tops of the frames drawn */
  double H = 0;
  for (long k = a; k < b; k++)
    if (isfinite(top[k])) H = fmax(H, top[k]);
  if (!(H > 0)) H = prm->width;
  /* the colour scale and the header */
  struct dl__movie_header hd = {.map = dl__colormap};
  if (o.color == DL__COLOR_DISP) {
    if (o.range) {
      hd.lo = o.lo;
      hd.hi = o.hi;
    } else if (dl__disp_range(s, a, b, o.log, &hd.lo, &hd.hi, &err) != DL_OK) {
      fprintf(stderr, "dilato movie: %s\n", err.msg);
      goto done;
    }
    hd.log = o.log;
    hd.bar_label = o.log ? "|Δr| since the previous frame [d], log scale" : "|Δr| since the previous frame [d]";
  } else if (o.color == DL__COLOR_ID) {
    hd.lo = 0;
    hd.hi = n > 1 ? (double)(n - 1) : 1.0;
    hd.bar_label = "grain id";
  }
  char hot_text[96];
  if (o.color == DL__COLOR_HOT) {
    snprintf(hot_text, sizeof hot_text, "hot: |Δr| > %g x mean", o.factor);
    hd.nlegend = 3;
    memcpy(hd.legend[0].rgb, dl__hot, 3);
    hd.legend[0].text = hot_text;
    memcpy(hd.legend[1].rgb, dl__rattler, 3);
    hd.legend[1].text = "rattler moving as far";
    memcpy(hd.legend[2].rgb, dl__grey, 3);
    hd.legend[2].text = "others";
  }
  if (o.contacts) {
    memcpy(hd.legend[hd.nlegend].rgb, dl__movie_contact, 3);
    hd.legend[hd.nlegend].line = 1;
    hd.legend[hd.nlegend++].text = "contact, width ∝ F_n";
    memcpy(hd.legend[hd.nlegend].rgb, dl__movie_sliding, 3);
    hd.legend[hd.nlegend].line = 1;
    hd.legend[hd.nlegend++].text = "sliding";
  }
  struct dl__movie_layout ly;
  if (dl__movie_layout(&ly, prm->width, H, o.width, o.kind == DL__MOVIE_MP4, &hd, &err) != DL_OK ||
      dl__canvas_init(&cv, ly.width, ly.height, dl__movie_paper, &err) != DL_OK) {
    fprintf(stderr, "dilato movie: %s\n", err.msg);
    goto done;
  }
  /* the output, under a temporary name until complete */
  if (!dl__movie_tmpname(o.out, dl__movie_tmp, sizeof dl__movie_tmp)) {
    fprintf(stderr, "dilato movie: %s: name too long\n", o.out);
    goto done;
  }
  dl__movie_signals();
  {
    /* the temporary file made here, so that an unwritable folder is named at once (ffmpeg
     * and the PNG writer then replace it) */
    const int t = open(dl__movie_tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (t < 0) {
      const char *slash = strrchr(o.out, '/');
      fprintf(stderr, "dilato movie: %s: cannot write in the folder %.*s: %s\n", o.out,
              slash ? (int)(slash - o.out) : 1, slash ? o.out : ".", strerror(errno));
      goto done;
    }
    close(t);
  }
  dl__movie_tmp_set = 1;
  if (o.kind != DL__MOVIE_PNG) {
    char why[512];
    fd = dl__ffmpeg_start(o.kind, ly.width, ly.height, o.fps, dl__movie_tmp, &pid, why, sizeof why);
    if (fd < 0) {
      fprintf(stderr, "dilato movie: %s: %s\n", o.out, why);
      goto done;
    }
  }
  struct dl__progress pg = {.on = !o.quiet && isatty(2), .t0 = dl__now(), .total = b - a};
  const double pi = acos(-1.0);
  const double *r0 = dl_series_radii(s);
  int have_prev = 0, broken_errno = 0;
  long broken = -1; /* the frame ffmpeg did not take */
  if (a > 0 && o.color != DL__COLOR_ID && o.color != DL__COLOR_NONE) {
    if (dl_series_read_positions(s, a - 1, prev, &err) != DL_OK) {
      fprintf(stderr, "dilato movie: %s\n", err.msg);
      goto done;
    }
    have_prev = 1;
  }
  for (long k = a; k < b; k++) {
    if (dl_series_read_positions(s, k, pos, &err) != DL_OK) {
      fprintf(stderr, "dilato movie: %s\n", err.msg);
      goto done;
    }
    /* the current radius: the rest radius times the frame's dilation factor (docs/model.md §3) */
    const double sf = 1.0 + prm->amplitude * 0.5 * (1.0 - cos(2.0 * pi * phase[k]));
    for (long i = 0; i < n; i++) rad[i] = r0[i] * sf;
    char counter[160], extra[64] = "";
    long nhot = -1;
    switch (o.color) {
    case DL__COLOR_DISP:
      for (long i = 0; i < n; i++) {
        if (!have_prev) {
          memcpy(rgb + 3 * i, dl__grey, 3);
          continue;
        }
        const double dx = pos[2 * i] - prev[2 * i], dy = pos[2 * i + 1] - prev[2 * i + 1];
        dl__colormap(dl__scale_t(sqrt(dx * dx + dy * dy), hd.lo, hd.hi, hd.log), rgb + 3 * i);
      }
      break;
    case DL__COLOR_HOT: {
      if (!have_prev) {
        for (long i = 0; i < n; i++) memcpy(rgb + 3 * i, dl__grey, 3);
        break;
      }
      /* the rule of dilato-hotspots (docs/analysis.md §5) over the window (k - 1, k):
       * rattlers, <= 1 contact at either end and moving > 5 x their neighbours, are set
       * apart unless the frame is no packing at rest (fewer than half the grains with >= 2
       * contacts) */
      memset(ratt, 0, (size_t)n);
      for (long i = 0; i < n; i++) {
        const double dx = pos[2 * i] - prev[2 * i], dy = pos[2 * i + 1] - prev[2 * i + 1];
        disp[i] = sqrt(dx * dx + dy * dy);
      }
      if (r0) {
        if (dl_contacts_count(prev, r0, n, prm->width, nc0, &err) != DL_OK ||
            dl_contacts_count(pos, r0, n, prm->width, nc1, &err) != DL_OK) {
          fprintf(stderr, "dilato movie: frame %ld: %s\n", k, err.msg);
          goto done;
        }
        long loaded = 0;
        for (long i = 0; i < n; i++) {
          hot[i] = nc0[i] <= DL_RATTLER_MAX_CONTACTS || nc1[i] <= DL_RATTLER_MAX_CONTACTS; /* candidates */
          loaded += nc0[i] > DL_RATTLER_MAX_CONTACTS;
        }
        if (2 * loaded >= n &&
            dl_rattlers_outliers(prev, r0, n, disp, DL_RATTLER_FACTOR, DL_RATTLER_SHELL, hot, ratt, &err) != DL_OK) {
          fprintf(stderr, "dilato movie: frame %ld: %s\n", k, err.msg);
          goto done;
        }
      }
      double mean = 0;
      if (dl_hotspots_detect_masked(prev, pos, n, o.factor, ratt, hot, disp, &nhot, &mean, &err) != DL_OK) {
        fprintf(stderr, "dilato movie: frame %ld: %s\n", k, err.msg);
        goto done;
      }
      for (long i = 0; i < n; i++)
        memcpy(rgb + 3 * i, hot[i] ? dl__hot : (ratt[i] && disp[i] > o.factor * mean) ? dl__rattler : dl__grey, 3);
      snprintf(extra, sizeof extra, "  %ld hot", nhot);
      break;
    }
    case DL__COLOR_ID:
      for (long i = 0; i < n; i++) dl__colormap(n > 1 ? (double)i / (double)(n - 1) : 0.0, rgb + 3 * i);
      break;
    case DL__COLOR_NONE:
      for (long i = 0; i < n; i++) memcpy(rgb + 3 * i, dl__grey, 3);
      break;
    }
    if (!have_prev && (o.color == DL__COLOR_DISP || o.color == DL__COLOR_HOT))
      snprintf(extra, sizeof extra, "  (no previous frame: grey)");
    if (o.contacts && dl__contacts_segments(s, k, pos, &seg, &nseg, &wscale, &err) != DL_OK) {
      fprintf(stderr, "dilato movie: %s\n", err.msg);
      goto done;
    }
    if (phase[k] > 0)
      snprintf(counter, sizeof counter, "cycle %.0f  phase %.2f  frame %ld/%ld%s", cyc[k], phase[k], k, nf - 1, extra);
    else
      snprintf(counter, sizeof counter, "cycle %.0f  frame %ld/%ld%s", cyc[k], k, nf - 1, extra);
    dl__movie_draw(&cv, &ly, &hd, counter, n, pos, rad, rgb, o.contacts ? 0.45 : 1.0, seg, o.contacts ? nseg : 0);
    if (o.kind == DL__MOVIE_PNG) {
      if (dl__png_write(&cv, dl__movie_tmp, &err) != DL_OK) {
        fprintf(stderr, "dilato movie: %s\n", err.msg);
        goto done;
      }
    } else {
      int e = dl__write_all(fd, cv.rgb, (size_t)cv.w * (size_t)cv.h * 3);
      if (e) { /* ffmpeg has gone: its exit status says why (below) */
        broken = k;
        broken_errno = e;
        break;
      }
    }
    double *t = prev;
    prev = pos;
    pos = t;
    have_prev = 1;
    dl__progress_draw(&pg, k - a + 1, 0);
  }
  if (fd >= 0) {
    close(fd);
    fd = -1;
    int status = 0;
    pid_t w;
    do w = waitpid(pid, &status, 0);
    while (w < 0 && errno == EINTR);
    pid = 0;
    dl__movie_child = 0;
    if (w < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      if (w >= 0 && WIFSIGNALED(status))
        fprintf(stderr, "dilato movie: %s: ffmpeg was killed by signal %d; nothing written\n", o.out, WTERMSIG(status));
      else
        fprintf(stderr, "dilato movie: %s: ffmpeg failed (exit status %d, its message above); nothing written\n",
                o.out, w < 0 ? -1 : WEXITSTATUS(status));
      goto done;
    }
    if (broken >= 0) {
      fprintf(stderr, "dilato movie: %s: ffmpeg stopped reading frames at frame %ld (%s); nothing written\n",
              o.out, broken, strerror(broken_errno));
      goto done;
    }
  }
  if (rename(dl__movie_tmp, o.out) != 0) {
    fprintf(stderr, "dilato movie: %s: cannot rename %s to it: %s\n", o.out, dl__movie_tmp, strerror(errno));
    goto done;
  }
  dl__movie_tmp_set = 0;
  dl__progress_draw(&pg, b - a, 1);
  if (!o.quiet) {
    char which[64];
    if (b - a == 1) snprintf(which, sizeof which, "frame %ld", a);
    else snprintf(which, sizeof which, "frames %ld..%ld", a, b - 1);
    fprintf(stderr, "dilato movie: %s: %s of 0..%ld, %d x %d px%s\n", o.out, which, nf - 1, ly.width, ly.height,
            o.kind == DL__MOVIE_MP4 ? ", H.264" : o.kind == DL__MOVIE_GIF ? ", GIF" : "");
  }
  rc = DL_EXIT_OK;
done:
  if (fd >= 0) close(fd);
  if (pid > 0) {
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    dl__movie_child = 0;
  }
  if (dl__movie_tmp_set) {
    unlink(dl__movie_tmp);
    dl__movie_tmp_set = 0;
  }
  dl__canvas_free(&cv);
  free(pos);
  free(prev);
  free(rad);
  free(disp);
  free(top);
  free(phase);
  free(cyc);
  free(rgb);
  free(hot);
  free(ratt);
  free(nc0);
  free(nc1);
  free(seg);
  dl_series_free(s);
  return rc;
}
