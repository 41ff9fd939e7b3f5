/* dl_fs.h — the library's few file-system operations on folders and whole files.
 *
 * Internal (dl__): used by the run driver (src/run.c), the sweep writer (src/sweep.c),
 * the analysis tools' output folders (src/analysis/tool.c) and the `dilato sweep`
 * command. It lives in the series library (the base every other part links), so the
 * analysis tools can use it without linking the simulation. */
#ifndef DILATO_FS_H
#define DILATO_FS_H

#include "dilato/status.h"

/* Create a folder and its missing parents (mkdir -p). An existing folder is fine; an
 * existing non-folder is ENOTDIR. On failure errno says why, and err (may be NULL) gets
 * "PREFIX: cannot create folder: REASON", naming the first component that failed
 * (DL_ERR_ARG "PATH: path too long" for a path beyond 4095 bytes). */
enum dl_status dl__mkdir_p(const char *path, struct dl_error *err);

/* Does a file or folder exist at path? 1 yes, 0 no. */
int dl__path_exists(const char *path);

/* Copy src to dst atomically: dst.tmp, fsync, rename, fsync of dst's folder, so dst is
 * either the old copy or the complete new one whenever the process dies. 0, or -1 with
 * errno set (dst.tmp removed). */
int dl__copy_atomic(const char *src, const char *dst);

/* Read a whole file into *out (malloc'd, NUL-terminated, owned by the caller).
 * DL_ERR_IO "PATH: cannot read: REASON" or "PATH: read error". */
enum dl_status dl__read_file(const char *path, char **out, struct dl_error *err);

#endif
