/* dilato/sweep.h — parameter sweeps: one base scene, several parameters to vary.
 *
 * A sweep file (libconfig, docs/sweep.md) names a base scene and the scene keys to
 * vary, each with a list of values or a log- or linearly spaced range, combined as a
 * cross product ("cross", the first key varies slowest) or element by element ("zip"):
 *
 *   base = "../quick/quick.cfg";          # relative to the sweep file
 *   mode = "cross";
 *   vary = ( { key = "cycling.amplitude"; values = [1e-4, 1e-3]; },
 *            { key = "contact.mu"; logspace = [0.05, 1.0, 5]; } );
 *
 * dl_sweep_load() reads the sweep file and the base scene, builds every point's scene
 * text (the base parsed with libconfig, the overrides set, written back with
 * config_write) and validates each with the scene parser: an invalid point is refused
 * with its name, its parameters and the scene message before anything is written.
 * dl_sweep_write() lays the points out as DIR/points/<name>/scene.cfg plus
 * DIR/index.tsv (point, folder, one column per varied key). Writing again over an
 * existing sweep folder keeps every run: identical scenes are left alone, a changed
 * scene is refused (or, with `update`, accepted when only run-length/output fields
 * changed), and a point folder the new sweep does not define is refused.
 *
 * Below: the sweep folder's layout and the point protocol (src/sweep_dir.c: what every
 * runner of a point records about its attempts), and plans (src/sweep_plan.c: several
 * sweeps in priority order with their dependencies and a pinned build). */
#ifndef DILATO_SWEEP_H
#define DILATO_SWEEP_H

#include <stddef.h>

#include "dilato/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DL_SWEEP_MAX_POINTS 100000

enum dl_sweep_mode { DL_SWEEP_CROSS = 0, DL_SWEEP_ZIP = 1 };

struct dl_sweep_point {
  char name[32];  /* "p000", "p001", … (zero-padded to the number of points)        */
  char *text;     /* the point's scene text, as written to points/<name>/scene.cfg */
  char **values;  /* [nkeys] the value of each varied key, as text ("0.001")       */
};

struct dl_sweep {
  char *path;              /* the sweep file                                      */
  char *base;              /* the base scene, resolved against the sweep's folder  */
  enum dl_sweep_mode mode; /* cross (default) or zip                               */
  int nkeys;               /* number of varied keys                                */
  char **keys;             /* [nkeys] dotted scene keys ("contact.mu")             */
  long npoints;
  struct dl_sweep_point *points; /* [npoints], in index order                     */
};

/* Read and validate a sweep file and all its points. Messages name the sweep file and
 * line ("sweep.cfg:4: vary[1].logspace: ...") or the point ("sweep.cfg: point p003
 * (cycling.amplitude = 0.1): FILE:LINE: cycling.amplitude = 0.1: must be ..."). */
enum dl_status dl_sweep_load(const char *path, struct dl_sweep *sw, struct dl_error *err);

/* Write DIR/points/<name>/scene.cfg and DIR/index.tsv. Everything is checked before
 * the first file is written. report (may be NULL) receives one line per point that
 * was written or updated and a summary ("3 written, 2 unchanged"). */
enum dl_status dl_sweep_write(const struct dl_sweep *sw, const char *dir, int update, char *report,
                              size_t report_size, struct dl_error *err);

void dl_sweep_free(struct dl_sweep *sw);

/* ---- Sweep folders: the layout, owned by src/sweep_dir.c ----
 * DIR/index.tsv         point<TAB>folder<TAB>one column per varied key
 * DIR/points/<name>/    one run folder per point (scene.cfg, series.h5, restart/, run.log,
 *                       running, exit: docs/sweep.md)
 * DIR/analysis/         where the analysis tools write when given a sweep's series */
#define DL_SWEEP_INDEX "index.tsv"
#define DL_SWEEP_POINTS "points"
#define DL_SWEEP_ANALYSIS "analysis"

/* buf = "DIR/points/NAME" (a point's run folder); -1 when it does not fit in size. */
int dl_sweep_point_dir(const char *dir, const char *name, char *buf, size_t size);

/* Is path a sweep folder (a folder holding index.tsv)? 1 yes, 0 no. */
int dl_sweep_is_folder(const char *path);

/* Is path "[DIR/]points/NAME/series.h5", a point's series? Then *name, *name_len give
 * NAME and *dir_len the length of DIR (0: the current folder). 1 yes, 0 no. */
int dl_sweep_point_of(const char *path, const char **name, size_t *name_len, size_t *dir_len);

/* ---- A point's attempts: the point protocol, owned by src/sweep_dir.c ----
 * Every runner of a point — `dilato sweep local`, `dilato sweep plan run` and the Slurm
 * script (through `dilato sweep attempt`) — records its attempts with these functions, and
 * `dilato sweep status` and `plan status` read them back with dl_sweep_point_read; no other
 * code writes or parses these files (docs/sweep.md, "The sweep folder"):
 * POINT/running   while an attempt runs: "local PID HOST START" or "slurm JOBID TASK HOST START"
 * POINT/exit      the last attempt's end: "STATUS EPOCH local" or "STATUS EPOCH slurm JOBID"
 * POINT/run.log   every attempt's output, appended, each after a line "=== ..."
 * Who writes a point is its run's lock and lease (docs/robustness.md); these say who
 * started the attempts and how the last one ended. */
#define DL_SWEEP_RUNNING "running"
#define DL_SWEEP_EXIT "exit"
#define DL_SWEEP_LOG "run.log"

struct dl_sweep_attempt {
  char kind[8];   /* "local" or "slurm"                                               */
  long pid;       /* local: the process that runs the point (0 unknown)                */
  char job[64];   /* slurm: SLURM_JOB_ID                                               */
  char task[64];  /* slurm: the array task, "ARRAYJOBID_TASKID"                        */
  char host[256]; /* the host it runs on                                               */
  long start;     /* when it began [s since the epoch]                                 */
};

/* What a point's files say about its attempts. */
struct dl_sweep_record {
  int running;                     /* 1: POINT/running names an attempt               */
  struct dl_sweep_attempt attempt; /* that attempt                                   */
  int ended;                       /* 1: POINT/exit holds the end of the last attempt */
  int status;                      /* its exit status (0 done, 75 stopped, ...)       */
  long end;                        /* when it ended [s since the epoch]               */
  char where[8];                   /* "local" or "slurm"                              */
  char job[64];                    /* slurm: its job id, else ""                      */
};

/* An attempt begins: POINT/running names it (written atomically). */
enum dl_status dl_sweep_point_begin(const char *pdir, const struct dl_sweep_attempt *a, struct dl_error *err);

/* An attempt ended with exit status `status`: POINT/exit records it ("STATUS EPOCH KIND
 * [JOB]", atomically) and POINT/running is removed. */
enum dl_status dl_sweep_point_end(const char *pdir, const struct dl_sweep_attempt *a, int status,
                                  struct dl_error *err);

/* An attempt that another writer's lock refused (exit 5): it records nothing, and
 * POINT/running is removed if it still names this attempt. */
void dl_sweep_point_withdraw(const char *pdir, const struct dl_sweep_attempt *a);

/* Append "=== TEXT" to POINT/run.log (the banner before an attempt's output). */
enum dl_status dl_sweep_point_log(const char *pdir, const char *text, struct dl_error *err);

/* Read POINT/running and POINT/exit into *r. Missing or unreadable files leave their half
 * of *r at zero; always returns 0. */
int dl_sweep_point_read(const char *pdir, struct dl_sweep_record *r);

/* A point's progress: POINT/status.txt, as `dilato run` rewrites it with every report
 * (docs/series.md, "Watching a running run"). */
struct dl_sweep_progress {
  char stage[16];     /* "deposit", "relax", "cycle", "done"                          */
  long cycle, cycles; /* completed cycles, planned cycles                             */
  double phase;       /* phase of the current cycle, [0, 1)                           */
  long grains;        /* grains in the column now                                     */
  long grains_total;  /* grains the run will hold                                     */
  double rate;        /* particle-steps per second over the last report interval      */
  double updated;     /* when the file was written [s since the epoch]                */
};
/* 1 read, 0 no POINT/status.txt (or not one that names a stage). */
int dl_sweep_point_progress(const char *pdir, struct dl_sweep_progress *p);

/* A sweep folder's index.tsv, read back (for `dilato sweep status` and tools). */
struct dl_sweep_index {
  int nkeys;
  char **keys;    /* [nkeys]                                     */
  long npoints;
  char **names;   /* [npoints] point names                       */
  char **folders; /* [npoints] folders relative to the sweep dir */
  char ***values; /* [npoints][nkeys]                            */
};
/* DL_ERR_NOTFOUND when DIR/index.tsv does not exist. */
enum dl_status dl_sweep_index_read(const char *dir, struct dl_sweep_index *ix, struct dl_error *err);
void dl_sweep_index_free(struct dl_sweep_index *ix);

/* grains.from of a point's scene (DIR/points/NAME/scene.cfg: an absolute path, as `sweep
 * expand` writes it) into buf, or "" when the point does not branch. Read with libconfig. */
enum dl_status dl_sweep_point_source(const char *pdir, char *buf, size_t size, struct dl_error *err);

/* ---- Plans: several sweeps run as one campaign (src/sweep_plan.c, docs/sweep.md "Plans") ----
 * A plan file (libconfig) lists sweeps in priority order, what each waits for, and the
 * pinned build that runs them:
 *
 *   build = "build-1ba7c6906d7e";    # the pinned build, beside the plan (dilato sweep plan pin)
 *   jobs = 2; threads = 1; nice = 10;
 *   sweeps = (
 *     { name = "deposit"; sweep = "deposit.sweep"; out = "runs/deposit"; },
 *     { name = "cut"; sweep = "cut.sweep"; after = ["deposit"]; points = ["p000", "p002"]; }
 *   );
 *
 * Paths: `build` and `sweep` relative to the plan file's folder, `out` (default
 * "runs/STEM", STEM the sweep file's name without its extension) relative to the folder a
 * plan runs in. dl_sweep_plan_load refuses, naming the plan file, line and field: unknown
 * keys, a missing or unreadable sweep file, two entries of one name, two entries of one
 * folder but different sweep files or overlapping points, an `after` that names no entry
 * or closes a cycle. */
struct dl_sweep_plan_entry {
  char *name;    /* unique in the plan; default: STEM                                */
  char *sweep;   /* the sweep file, absolute                                         */
  char *out;     /* its sweep folder, relative to the plan's run folder              */
  int line;      /* line of the entry in the plan file                               */
  int nafter;    /* entries it waits for                                              */
  int *after;    /* [nafter] their indices                                           */
  int npoints;   /* 0: every point of the sweep, in index order                       */
  char **points; /* [npoints] the points it runs, in this order                       */
  int points_line; /* line of `points` (for messages about a name the sweep lacks)    */
  int jobs;      /* at most this many of its points at once (0: no limit of its own) */
  int threads;   /* threads per point (default: the plan's)                          */
  int nice;      /* nice level of its points (default: the plan's)                   */
};

struct dl_sweep_plan {
  char *path;     /* the plan file                                                  */
  char *dir;      /* its folder, absolute                                           */
  char *build;    /* the pinned build folder, absolute; NULL when the plan names none */
  int build_line; /* line of `build` (0: none)                                       */
  int jobs;       /* points at once (default 1; `plan run -j K` overrides)            */
  int threads;    /* threads per point (default 1)                                   */
  int nice;       /* nice level of the points (default 0), 0..19                     */
  int nentries;
  struct dl_sweep_plan_entry *entries; /* [nentries], in priority order             */
};

enum dl_status dl_sweep_plan_load(const char *path, struct dl_sweep_plan *pl, struct dl_error *err);
void dl_sweep_plan_free(struct dl_sweep_plan *pl);

/* ---- The pinned build: BUILD/PIN (src/sweep_plan.c) ----
 * A pinned build is a folder of its own holding copies of the programs a plan runs —
 * `dilato` (the launcher) and `libexec/dilato` (the program; a build without a launcher
 * has only `dilato`) — and BUILD/PIN, which records their sizes and CRC-32 and the
 * program's `--version` line. dl_sweep_pin_check compares the files with the record
 * before every plan run; the folder a plan runs in keeps a copy of the record
 * (DIR/build.pin) from its first run, and a plan whose pin differs from it is refused:
 * a campaign's build never changes under it. */
#define DL_SWEEP_PIN "PIN"
#define DL_SWEEP_PIN_RECORD "build.pin"
#define DL_SWEEP_PIN_FILES 2

struct dl_sweep_pin {
  char version[256]; /* first line of `dilato --version`: "dilato 0.2.0 (1ba7c6906d7e)" */
  char commit[64];   /* the commit in it ("1ba7c6906d7e", "...-dirty")               */
  char pinned[64];   /* when the pin was made (UTC)                                  */
  char from[1024];   /* the folder the programs were copied from                     */
  int nfiles;
  char file[DL_SWEEP_PIN_FILES][32];        /* "dilato", "libexec/dilato"          */
  long long size[DL_SWEEP_PIN_FILES];       /* bytes                                */
  unsigned long crc[DL_SWEEP_PIN_FILES];    /* CRC-32 (zlib)                        */
};

/* Copy the programs into BUILD (created; refused when it exists) and write BUILD/PIN.
 * launcher may be NULL (a build without one: program is copied as BUILD/dilato). */
enum dl_status dl_sweep_pin_make(const char *build, const char *launcher, const char *program,
                                 const char *version, const char *from, struct dl_sweep_pin *pin,
                                 struct dl_error *err);
/* Read BUILD/PIN, or a copy of one (path names the file itself when it is not a folder). */
enum dl_status dl_sweep_pin_read(const char *path, struct dl_sweep_pin *pin, struct dl_error *err);
/* The files in BUILD are those BUILD/PIN records (size and CRC-32)? DL_ERR_MISMATCH names
 * the first that is not. */
enum dl_status dl_sweep_pin_check(const char *build, const struct dl_sweep_pin *pin, struct dl_error *err);
/* The same programs (files, sizes, CRC-32 and version)? 1 yes, 0 no. */
int dl_sweep_pin_same(const struct dl_sweep_pin *a, const struct dl_sweep_pin *b);
/* Write a pin record to path (atomically). */
enum dl_status dl_sweep_pin_write(const char *path, const struct dl_sweep_pin *pin, struct dl_error *err);

#ifdef __cplusplus
}
#endif

#endif
