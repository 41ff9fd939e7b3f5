/* cmd_restart.c — `dilato inspect FILE.h5` and `dilato diff A.h5 B.h5`.
 *
 * inspect prints a checkpoint's header (schema, code version, git hash), its protocol
 * position (step, cycle, phase, stage), sizes (grains, pairs, contacts), the stored
 * scene text and whether every checksum verifies: exit 0 when the file is valid, 1 when
 * not. diff compares two checkpoints dataset by dataset and names the first differing
 * field and its largest difference: exit 0 only when every state dataset is
 * bit-identical, DL_EXIT_DIFFERENT otherwise, DL_EXIT_FAIL when a file is unreadable. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "dilato/checkpoint.h"
#include "dilato/series.h"

static const char *dl__stage_text(int stage) { return dl_sim_stage_name(stage); }

int dl_cli_inspect(int argc, char **argv) {
  if (argc != 2 || !strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
    fprintf(argc == 2 ? stdout : stderr,
            "usage: dilato inspect FILE.h5\n"
            "  print a checkpoint's header, protocol position, sizes and scene, and verify\n"
            "  every checksum (exit 0 valid, 1 damaged or not a checkpoint)\n");
    return argc == 2 ? DL_EXIT_OK : DL_EXIT_USAGE;
  }
  struct dl_ckpt_info info;
  struct dl_error err = {0};
  enum dl_status st = dl_checkpoint_inspect(argv[1], &info, &err);
  if (info.schema_version > 0) {
    printf("file:           %s\n", argv[1]);
    printf("schema version: %d\n", info.schema_version);
    printf("code version:   %s\n", info.code_version);
    printf("git hash:       %s\n", info.git_hash);
    printf("step:           %lld\n", (long long)info.step);
    printf("cycle:          %ld\n", info.cycle);
    printf("phase:          %.6f\n", info.phase);
    printf("stage:          %d (%s)\n", info.stage, dl__stage_text(info.stage));
    printf("slip rule:      %s\n", (info.effects & DL_EFFECT_FRICTION) || (info.effects & DL_EFFECT_WALL_FRICTION)
                                       ? ((info.effects & DL_EFFECT_SLIP_NEVER) ? "never (the spring is never cut; "
                                                                                 "only the force is capped)"
                                                                               : "cut (the spring is cut back to the "
                                                                                 "Coulomb cap)")
                                       : "none (no friction)");
    printf("k_t scaling:    %s\n", (info.effects & DL_EFFECT_FRICTION) || (info.effects & DL_EFFECT_WALL_FRICTION)
                                       ? ((info.effects & DL_EFFECT_KT_REFF) ? "reff (k_t,eff = 2 k_t r_eff / R, "
                                                                              "with r_eff as the normal force)"
                                                                            : "constant (k_t for every contact)")
                                       : "none (no friction)");
    printf("grains (N):     %ld\n", info.n);
    printf("pairs:          %ld\n", info.npair);
    printf("contacts:       %ld\n", info.ncontact);
    printf("series frames:  %ld\n", info.series_frames);
    if (info.scene_text) {
      size_t l = strlen(info.scene_text);
      printf("scene:\n%s%s", info.scene_text, l > 0 && info.scene_text[l - 1] == '\n' ? "" : "\n");
    }
  }
  if (st == DL_OK) {
    printf("checksums:      ok (every checksum and every check of the loader pass)\n");
  } else {
    /* "BAD" only for a checkpoint whose header was read: a missing file, a file that is
     * no HDF5 or no checkpoint has no checksums to speak of, only the error */
    if (info.schema_version > 0) printf("checksums:      BAD\n");
    fprintf(stderr, "dilato inspect: %s\n", err.msg);
    struct dl_series *s = NULL;
    struct dl_error serr = {0};
    /* is it a series? asked first in a forked child (dl_checkpoint_series_check), like
     * every read of a file that may be damaged: HDF5 may crash on it, and inspect must not */
    long nfr = 0;
    if (info.schema_version <= 0 && dl_checkpoint_series_check(argv[1], 0, -1, &nfr, &serr) == DL_OK &&
        dl_series_open(argv[1], &s, &serr) == DL_OK) {
      fprintf(stderr,
              "dilato inspect: %s is a snapshot series (%ld frames of %ld grains), not a "
              "checkpoint: read it with the analysis tools (dilato-msd …), `dilato export` "
              "or h5py (docs/series.md)\n",
              argv[1], dl_series_nframes(s), dl_series_ngrains(s));
      dl_series_free(s);
    }
  }
  dl_ckpt_info_free(&info);
  return st == DL_OK ? DL_EXIT_OK : DL_EXIT_FAIL;
}

int dl_cli_diff(int argc, char **argv) {
  if (argc == 2 && (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help"))) {
    printf("usage: dilato diff A.h5 B.h5\n"
           "  compare two checkpoints field by field; exit 0 when bit-identical,\n"
           "  4 when they differ, 1 when a file cannot be read\n");
    return DL_EXIT_OK;
  }
  if (argc != 3) {
    fprintf(stderr, "usage: dilato diff A.h5 B.h5\n");
    return DL_EXIT_USAGE;
  }
  char report[8192];
  int same = 0;
  struct dl_error err = {0};
  enum dl_status st = dl_checkpoint_diff(argv[1], argv[2], &same, report, sizeof report, &err);
  if (st != DL_OK) {
    fprintf(stderr, "dilato diff: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  fputs(report, stdout);
  return same ? DL_EXIT_OK : DL_EXIT_DIFFERENT;
}
