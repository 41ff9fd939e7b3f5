/* fuzz_checkpoint.c — libFuzzer target for the checkpoint reader.
 *
 * The input bytes are written to a file, which is then verified by the one verifier
 * (dl_checkpoint_verify: every check of the loader, in a forked child, so this process
 * must survive whatever HDF5 does with the file) and, when it passes, loaded into a
 * simulation in this process (dl_checkpoint_load with the stored scene) and stepped
 * once: a file the verifier passes must load and step without a sanitizer report (sizes
 * that disagree, a pair list pointing past the grains, an RNG state out of range).
 * With DILATO_FUZZ_INPROCESS=1 the verifier runs in this process instead, so that
 * libFuzzer sees (and minimises) the crashes the forked child contains.
 * Seed corpus: tests/fuzz/corpus_checkpoint (small valid checkpoints, and the v1 fixture
 * in restart/fixtures). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "fuzz_util.h"
#include "isolate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fz_write(data, size, ".h5");
  if (!path) return 0;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  struct dl_ckpt_info info;
  memset(&info, 0, sizeof info);
  const char *inproc = getenv("DILATO_FUZZ_INPROCESS");
  enum dl_status st = inproc && *inproc == '1' ? dl__checkpoint_check_inprocess(path, NULL, &info, &err)
                                               : dl_checkpoint_verify(path, NULL, &info, &err);
  dl_ckpt_info_free(&info);
  if (st != DL_OK) return 0;
  struct dl_sim *sim = NULL;
  long frames = 0;
  if (dl_checkpoint_load(path, NULL, &sim, &frames, &err) == DL_OK && sim) {
    dl_sim_set_threads(sim, 1);
    dl_sim_advance(sim, 1, &err);
    dl_sim_free(sim);
  }
  return 0;
}
