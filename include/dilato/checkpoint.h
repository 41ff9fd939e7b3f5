/* dilato/checkpoint.h — restart files: versioned HDF5 checkpoints that resume
 * bit-identically (docs/model.md §7, §8; layout in restart/SCHEMA.md).
 *
 * A checkpoint holds every STATE field of the simulation (grain arrays in grain-id
 * order plus the memory order, the Verlet pair list with tangential springs, counters,
 * the RNG state) and the full scene text. It is written atomically (temp file, flush,
 * fsync, rename, fsync of the folder) and every dataset carries a CRC32 and HDF5's
 * Fletcher32; readers verify both and refuse damaged, foreign or newer files with a
 * message naming the file, the dataset and the problem. */
#ifndef DILATO_CHECKPOINT_H
#define DILATO_CHECKPOINT_H

#include <stdint.h>

#include "dilato/dilato.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DL_CHECKPOINT_SCHEMA_VERSION 5

/* What `dilato inspect` shows; filled by dl_checkpoint_inspect. */
struct dl_ckpt_info {
  int schema_version;
  char code_version[32]; /* dl_version() of the writer            */
  char git_hash[64];     /* dl_git_hash() of the writer           */
  int64_t step;
  long cycle;            /* completed cycles (0 outside cycling)  */
  double phase;          /* θ in [0,1)                            */
  int stage;             /* enum dl_stage of src/sim.h            */
  long n;                /* grains present                        */
  long npair;            /* pairs in the Verlet list              */
  long ncontact;         /* grain–grain contacts of the last force pass */
  long series_frames;    /* frames of the snapshot series at the checkpoint */
  int checksums_ok;      /* 1 iff the file verified: every checksum and every check of the loader */
  char *scene_text;      /* owned; free with dl_ckpt_info_free    */
  char first_bad[256];   /* first problem found ("" when ok)       */
  int64_t effects;       /* enum dl_effect bits of the stored scene (slip rule, k_t scaling, clamp, …) */
};

/* Write the full state to `path` atomically (path.tmp, flush, fsync, rename, fsync of
 * the folder); an existing file at path is untouched until the new one is complete. */
enum dl_status dl_checkpoint_write(const struct dl_sim *s, const char *path, long series_frames,
                                   struct dl_error *err);

/* Bytes a checkpoint of s can take on disk at most (raw data + 10 % + the metadata of
 * every dataset): what dl_checkpoint_write reserves before HDF5 writes anything. */
long long dl_checkpoint_size_bound(const struct dl_sim *s);

/* Load a checkpoint. expect: the scene the user runs now (NULL = the stored one). Its
 * physics fields must match the stored scene (DL_ERR_MISMATCH names the differing
 * fields); run-length/output fields are taken from expect. *series_frames may be NULL. */
enum dl_status dl_checkpoint_load(const char *path, const struct dl_scene *expect,
                                  struct dl_sim **out, long *series_frames, struct dl_error *err);

/* The one verifier (used by inspect, load, latest, prune and diff): DL_OK iff the file
 * loads, i.e. passes every check of dl_checkpoint_load — the header and its CRC32, every
 * dataset's shape, Fletcher32 and CRC32, the counters and their ranges, the memory order
 * (a permutation), the pair ends and their order, the RNG's name, size and state, the
 * stored scene, and with `expect` (may be NULL) its physics. It runs in a forked child,
 * so a file that crashes the HDF5 library gives DL_ERR_CORRUPT "PATH: unreadable: ...
 * (signal N, ...)" instead of killing the caller. info (may be NULL) gets what could be
 * read, checksums_ok and first_bad; free it with dl_ckpt_info_free in every case. */
enum dl_status dl_checkpoint_verify(const char *path, const struct dl_scene *expect,
                                    struct dl_ckpt_info *info, struct dl_error *err);

/* dl_checkpoint_verify(path, NULL, info, err): what `dilato inspect` shows. Returns DL_OK
 * when the file is a valid checkpoint; on a bad file it still fills what it could, sets
 * checksums_ok = 0 and first_bad, and returns the error. */
enum dl_status dl_checkpoint_inspect(const char *path, struct dl_ckpt_info *info,
                                     struct dl_error *err);
void dl_ckpt_info_free(struct dl_ckpt_info *info);

/* Compare two checkpoints field by field. *identical = 1 iff every state dataset is
 * bit-identical; report names the first differing field and the largest difference
 * (scene-text differences are reported but are not state). */
enum dl_status dl_checkpoint_diff(const char *a, const char *b, int *identical, char *report,
                                  unsigned long report_size, struct dl_error *err);

/* Checkpoint files in DIR are named ckpt-<step, 12 digits>.h5. Newest valid one (each
 * candidate is verified; bad ones are skipped and described in `skipped`, which may be
 * NULL); DL_ERR_NOTFOUND if there is none. */
enum dl_status dl_checkpoint_latest(const char *dir, char *path, unsigned long path_size,
                                    char *skipped, unsigned long skipped_size,
                                    struct dl_error *err);
/* The same with the scene the user runs now (NULL = each file's stored one): the newest
 * file that dl_checkpoint_load(path, expect) would accept. When every candidate is
 * refused and one of them because the scene's physics differ, returns that
 * DL_ERR_MISMATCH. */
enum dl_status dl_checkpoint_latest_for(const char *dir, const struct dl_scene *expect, char *path,
                                        unsigned long path_size, char *skipped, unsigned long skipped_size,
                                        struct dl_error *err);
void dl_checkpoint_name(const char *dir, int64_t step, char *path, unsigned long size);

/* Is the snapshot series at `path` fit to continue a run resumed from a checkpoint that
 * covers `frames` frames at step `ckpt_step` (-1: do not check steps)? Checked in a
 * forked child (a damaged series must not crash the caller): it opens, holds at least
 * `frames` frames, every dataset of the last kept and the first dropped frame reads,
 * and frame frames-1 is at or before ckpt_step while frame `frames` is after it.
 * *nframes (may be NULL) = frames the series holds. DL_ERR_SERIES / DL_ERR_CORRUPT
 * with a message naming the file otherwise. */
enum dl_status dl_checkpoint_series_check(const char *path, long frames, int64_t ckpt_step, long *nframes,
                                          struct dl_error *err);

/* Keep the newest `keep` valid checkpoints in dir and delete older ones (and stale
 * *.h5.tmp files); the newest valid one is never deleted. */
enum dl_status dl_checkpoint_prune(const char *dir, int keep, struct dl_error *err);

#ifdef __cplusplus
}
#endif

#endif
