/* fuzz_checkpoint.c — libFuzzer target for the checkpoint reader.
 *
 * The input bytes are written to a file, which is then inspected (header, every
 * dataset's CRC32 and Fletcher32: dl_checkpoint_inspect) and loaded into a simulation
 * (dl_checkpoint_load with the stored scene). A damaged file must be refused with a
 * status, never crash, read out of bounds, allocate without bound or leak. A file that
 * loads is stepped once, so a state that passes every check but is inconsistent (sizes
 * that disagree, a pair list pointing past the grains) is caught by the sanitizers too.
 * Seed corpus: tests/fuzz/corpus_checkpoint (small valid checkpoints, and the v1 fixture
 * in restart/fixtures). */
#include <stdint.h>
#include <string.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fz_write(data, size, ".h5");
  if (!path) return 0;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  struct dl_ckpt_info info;
  memset(&info, 0, sizeof info);
  dl_checkpoint_inspect(path, &info, &err);
  dl_ckpt_info_free(&info);
  struct dl_sim *sim = NULL;
  long frames = 0;
  if (dl_checkpoint_load(path, NULL, &sim, &frames, &err) == DL_OK && sim) {
    dl_sim_set_threads(sim, 1);
    dl_sim_advance(sim, 1, &err);
    dl_sim_free(sim);
  }
  return 0;
}
