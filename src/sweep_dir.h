/* sweep_dir.h — internal helpers of the sweep folder module (src/sweep_dir.c) shared with
 * the sweep writer (src/sweep.c) and the plan reader (src/sweep_plan.c). */
#ifndef DILATO_SWEEP_DIR_H
#define DILATO_SWEEP_DIR_H

#include <stddef.h>

#include "dilato/status.h"

/* Write text to path atomically (path.tmp-PID, fsync, rename): a reader, or a second
 * runner writing the same file, sees the old file or the whole new one. */
enum dl_status dl__sweep_write_atomic(const char *path, const char *text, struct dl_error *err);

/* The folder of a path ("a/b/c.cfg" -> "a/b", "c.cfg" -> "."), made absolute (realpath)
 * when it exists. */
void dl__sweep_dirname_abs(const char *path, char *buf, size_t size);

#endif
