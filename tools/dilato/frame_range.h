/* frame_range.h — the --frames A:B syntax of the series commands (`dilato movie`; the same
 * syntax and messages as `dilato export --frames`, docs/series.md). */
#ifndef DILATO_CLI_FRAME_RANGE_H
#define DILATO_CLI_FRAME_RANGE_H

#include <stddef.h>

/* "A:B", "A:", ":B", "K" -> [*a, *b) within nframes (negative: counted from the end; an
 * empty side is the start or the end). Returns 1 on success; 0 when malformed; -1 when the
 * range does not fit the series (a frame past either end, or no frame selected): msg then
 * says why. */
int dl__frame_range(const char *s, long nframes, long *a, long *b, char *msg, size_t size);

#endif
