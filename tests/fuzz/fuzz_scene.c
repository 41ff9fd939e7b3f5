/* fuzz_scene.c — libFuzzer target for the scene parser, dl_scene_parse().
 *
 * The input is scene text (any bytes; a NUL ends it early, as it would for a C string
 * read from a checkpoint). Any status may come back; what must not happen is a crash,
 * an out-of-bounds access, undefined behaviour or a leak (ASan + UBSan + LeakSanitizer).
 * Relative grains.file paths resolve against DILATO_FUZZ_BASEDIR (the seed corpus folder,
 * which holds three.csv), so the CSV reader is reached as well. Inputs that name device
 * or proc files are skipped: reading /dev/zero as a CSV would only test the fuzzer's
 * patience. Seed corpus: tests/fuzz/corpus_scene (and tests/scenes/corpus). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = 0;
  if (strstr(text, "/dev") || strstr(text, "/proc") || strstr(text, "/sys")) {
    free(text);
    return 0;
  }
  const char *basedir = getenv("DILATO_FUZZ_BASEDIR");
  struct dl_scene sc;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_scene_parse(text, "fuzz.cfg", basedir, &sc, &err) == DL_OK) {
    /* derived quantities of an accepted scene must be computable */
    volatile double t = dl_scene_collision_time(&sc) + dl_scene_dt_limit(&sc) +
                        dl_scene_critical_amplitude(&sc);
    (void)t;
    dl_scene_free(&sc);
  }
  free(text);
  return 0;
}
