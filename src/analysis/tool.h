/* tool.h — shared plumbing of the analysis command-line tools (tools/analysis/dilato-*.c).
 *
 * Output folders, run names, TSV files, gnuplot scripts, number parsing and reading a
 * series' frames into plain arrays. Nothing here prints: failures come back as
 * enum dl_status with a message in struct dl_error that names the file and problem; the
 * tools print it and choose the exit status (1 error, 2 usage). */
#ifndef DILATO_ANALYSIS_TOOL_H
#define DILATO_ANALYSIS_TOOL_H

#include <stddef.h>
#include <stdio.h>

#include "dilato/series.h"
#include "dilato/status.h"

enum { DL_TOOL_OK = 0, DL_TOOL_FAIL = 1, DL_TOOL_USAGE = 2 };

#define DL_TOOL_PATH_MAX 4096

/* Output folder: out if given, else the folder of series_path (for a sweep point
 * DIR/points/NAME/series.h5: DIR/analysis). Created if missing. */
enum dl_status dl_tool_outdir(const char *out, const char *series_path, char *buf, size_t size,
                              struct dl_error *err);
/* Run name: the series file name without folder and extension ("runs/a.h5" -> "a");
 * for a sweep point "DIR/points/p003/series.h5" the point name "p003". */
void dl_tool_run_name(const char *series_path, char *buf, size_t size);
/* Open dir/name for writing. */
FILE *dl_tool_open(const char *dir, const char *name, struct dl_error *err);
/* Close a file opened by dl_tool_open, checking for write errors. */
enum dl_status dl_tool_close(FILE *f, const char *dir, const char *name, struct dl_error *err);
/* Write dir/dilato.gp (the shared preamble: terminal, fonts, palettes, key, the log-axis
 * macros @LOGX @LOGY @LOGXY @NOLOG) and dir/name.gp (which loads it, then body: the
 * body sets output to a file in dir and plots data files by their name relative to dir),
 * then run gnuplot in dir. Without gnuplot on PATH: the scripts are written, a warning
 * is printed once per process, no PNG is drawn and DL_OK is returned. */
enum dl_status dl_tool_gnuplot(const char *dir, const char *name, const char *body,
                               struct dl_error *err);
/* The preamble text written as dilato.gp. */
const char *dl_tool_gnuplot_preamble(void);
/* 1 when an executable gnuplot is on PATH (looked up once). */
int dl_tool_have_gnuplot(void);
/* `TOOL --version` (-V): "TOOL VERSION (HASH)", the form of the first line of
 * `dilato --version` (what dl_version() and dl_git_hash() return, without linking the
 * simulation library). */
void dl_tool_version(const char *tool, FILE *f);

/* Numbers from the command line: whole string must parse; returns 0 on success. */
int dl_tool_parse_double(const char *s, double *out);
int dl_tool_parse_long(const char *s, long *out);
/* "a:b" -> a, b (a <= b). */
int dl_tool_parse_range(const char *s, double *a, double *b);
/* comma-separated list of doubles, at most max; *n receives the count. */
int dl_tool_parse_list(const char *s, double *out, long max, long *n);

/* Sweep folders (`dilato sweep expand`, docs/sweep.md) given where series are expected:
 * every argument from argv[first] on that is a folder holding index.tsv is replaced by
 * the series of its points (DIR/<folder>/series.h5, in index order; points without a
 * series yet are left out, none at all is an error). argc/argv are replaced only when a
 * sweep folder was given. The run name of a point's series is the point's name, and
 * the default output folder is DIR/analysis. */
enum dl_status dl_tool_expand_sweeps(int *argc, char ***argv, int first, struct dl_error *err);
extern char **dl_tool_expanded_argv; /* the expanded list (kept reachable until exit) */
/* The common start of every tool once its options are parsed: at least one series must
 * follow (else "TOOL: no series given", the usage, DL_TOOL_USAGE); sweep folders among
 * argv[first..] are expanded to their points' series, and the output folder is resolved
 * (created) from `out` or the first series. Prints "TOOL: message" on failure and
 * returns DL_TOOL_FAIL; DL_TOOL_OK otherwise. */
int dl_tool_start(const char *tool, int *argc, char ***argv, int first, const char *out, char *dir,
                  size_t dirsize, void (*usage)(FILE *));

/* Open a series and check it has at least min_frames frames. */
enum dl_status dl_tool_open_series(const char *path, long min_frames, struct dl_series **out,
                                   struct dl_error *err);
/* Scalar observable into a fresh array [nframes] (free()); if the series lacks it and
 * fallback_index, the frame index. */
enum dl_status dl_tool_scalar(const struct dl_series *s, const char *name, int fallback_index,
                              double **out, struct dl_error *err);
/* Frames per cycle implied by the stored steps (NaN when unknown). */
double dl_tool_frames_per_cycle(const struct dl_series *s);

/* ---- the command line every tool shares ----
 * --out DIR, --no-plot (tools with plots), -h/--help, -V/--version, and the tool's own
 * long options, parsed by one getopt_long loop. A tool's handler takes one of its options:
 * it returns 0 (taken), 1 (bad value: the skeleton prints "TOOL: bad value 'V' for --NAME")
 * or 2 (refused, the handler printed why). */
struct option;
struct dl_tool_cli {
  const char *name;             /* "dilato-msd"                                             */
  void (*usage)(FILE *);
  const struct option *options; /* the tool's own, {0}-terminated; codes other than o n H V */
  int (*option)(void *ctx, int code, const char *arg);
  void *ctx;
};
/* Parse argv: *out receives --out (else NULL); plot, for a tool with plots (NULL: no
 * --no-plot option), receives 0 after --no-plot, else 1. Returns -1 when the tool goes on
 * (optind is at the first input), else its exit status: 0 after --help or --version,
 * DL_TOOL_USAGE on a bad option. */
int dl_tool_parse(const struct dl_tool_cli *cli, int argc, char **argv, const char **out, int *plot);

#endif
