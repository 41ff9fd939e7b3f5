/* export_h5md.h — the H5MD writer of `dilato export --format h5md3` (export_h5md.c). */
#ifndef DILATO_EXPORT_H5MD_H
#define DILATO_EXPORT_H5MD_H

#include "dilato/series.h"

/* Write frames a <= k < b of s to out (created or truncated) as 3-D H5MD 1.1 that
 * MDAnalysis opens as it is. */
enum dl_status dl__export_h5md(const char *out, const struct dl_series *s, long a, long b,
                               struct dl_error *err);

#endif
