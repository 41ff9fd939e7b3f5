/* frame_range.c — the --frames A:B syntax (frame_range.h): frames A <= k < B, negative
 * indices counted from the end, K alone one frame; a range that selects no frame of the
 * series, or reaches past it, is refused with the reason. */
#include "frame_range.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* a whole decimal index (sign allowed); 0 when s[0 … end) is not one */
static int dl__index(const char *s, const char *end, long *out) {
  char *e;
  errno = 0;
  long v = strtol(s, &e, 10);
  if (e == s || e != end || errno) return 0;
  *out = v;
  return 1;
}

int dl__frame_range(const char *s, long nframes, long *a, long *b, char *msg, size_t size) {
  const char *colon = strchr(s, ':');
  long lo = 0, hi = nframes;
  if (!colon) {
    if (!dl__index(s, s + strlen(s), &lo)) return 0;
    if (lo < 0) lo += nframes;
    if (lo < 0 || lo >= nframes) {
      snprintf(msg, size, "frame %s is outside the series", s);
      return -1;
    }
    hi = lo + 1;
  } else {
    if (strchr(colon + 1, ':')) return 0;
    if (colon != s) {
      if (!dl__index(s, colon, &lo)) return 0;
      if (lo < 0) lo += nframes;
    }
    if (colon[1]) {
      if (!dl__index(colon + 1, colon + 1 + strlen(colon + 1), &hi)) return 0;
      if (hi < 0) hi += nframes;
    }
    if (lo < 0 || lo >= nframes) {
      snprintf(msg, size, "its first frame %.*s is outside the series", (int)(colon - s), s);
      return -1;
    }
    if (hi > nframes) {
      snprintf(msg, size, "its end %s is past the last frame", colon + 1);
      return -1;
    }
    if (hi <= lo) {
      snprintf(msg, size, "it selects no frame (frames A <= k < B, and here B <= A)");
      return -1;
    }
  }
  *a = lo;
  *b = hi;
  return 1;
}
