/* branch_run.c — start a new run from another run's checkpoint, with another amplitude.
 *
 *   branch_run SOURCE_DIR OUT_DIR AMPLITUDE CYCLES
 *
 * SOURCE_DIR is a finished run folder (run_cycles writes one). The program finds its
 * newest valid checkpoint (dl_checkpoint_latest verifies every candidate), reads what
 * the checkpoint holds (dl_checkpoint_inspect: step, cycle, phase, the stored scene),
 * and writes a branch scene: `grains.from` names that checkpoint, so the run starts from
 * its exact state — grains, velocities, spins, tangential springs, protocol position
 * (docs/scene.md, "Branching") — and goes on with its own cycling.amplitude. A branch
 * that changes the cycle must start at phase 0; the cycle count carries on from the
 * source's, so CYCLES counts from the source's cycle 0. `dilato run` does the same for a
 * scene file with `grains = { from = "..."; };`.
 *
 * Output: "branch from FILE step N cycle C", then "cycle C step N phi X" per cycle. */
#include <stdio.h>
#include <stdlib.h>

#include <dilato/checkpoint.h>
#include <dilato/dilato.h>
#include <dilato/run.h>
#include <dilato/scene.h>

int main(int argc, char **argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: branch_run SOURCE_DIR OUT_DIR AMPLITUDE CYCLES\n");
    return 2;
  }
  struct dl_error err = {0};
  char restart[4096], ckpt[4096], text[8192];
  snprintf(restart, sizeof restart, "%s/restart", argv[1]);
  if (dl_checkpoint_latest(restart, ckpt, sizeof ckpt, NULL, 0, &err) != DL_OK) {
    fprintf(stderr, "branch_run: %s\n", err.msg);
    return 1;
  }
  struct dl_ckpt_info info = {0};
  struct dl_scene src;      /* the source's scene, as stored in its checkpoint */
  int ok = dl_checkpoint_inspect(ckpt, &info, &err) == DL_OK &&
           dl_scene_parse(info.scene_text, ckpt, NULL, &src, &err) == DL_OK;
  if (!ok) {
    fprintf(stderr, "branch_run: %s\n", err.msg);
    dl_ckpt_info_free(&info);
    return 1;
  }
  printf("branch from %s step %lld cycle %ld (source amplitude %g)\n", ckpt, (long long)info.step,
         info.cycle, src.amplitude);
  /* The branch scene: its own cycling and the source's width (it must match; the
   * grains, their sizes and the seed come from the checkpoint). Friction must be on in
   * both; the drag is left out, it only acts while depositing. */
  snprintf(text, sizeof text,
           "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"dilation\"];\n"
           "grains = { from = \"%s\"; };\n"
           "container = { width = %.17g; };\n"
           "cycling = { amplitude = %s; steps_per_cycle = %ld; cycles = %s; };\n"
           "output = { checkpoint_every = 0; checkpoint_minutes = 0.0; };\n",
           ckpt, src.width, argv[3], src.steps_per_cycle, argv[4]);
  dl_scene_free(&src);
  dl_ckpt_info_free(&info);
  struct dl_scene sc;
  if (dl_scene_parse(text, "branch", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "branch_run: %s\n", err.msg);
    return 1;
  }
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;
  struct dl_run *run = NULL;
  enum dl_status st = dl_run_open(&sc, argv[2], &o, &run, &err); /* loads the source's state */
  dl_scene_free(&sc);
  const struct dl_sim *sim = st == DL_OK ? dl_run_sim(run) : NULL;
  long printed = -1;
  while (st == DL_OK) { /* one cycle per call, as in run_cycles.c */
    if (dl_sim_cycle(sim) != printed) {
      struct dl_sim_stats s;
      dl_sim_stats(sim, &s);
      printed = dl_sim_cycle(sim);
      printf("cycle %ld step %lld phi %.9f\n", printed, (long long)dl_sim_step(sim), s.phi);
    }
    if (dl_run_done(run)) break;
    int64_t n = dl_sim_steps_to_cycle_end(sim);
    st = dl_run_advance(run, n > 0 ? n : 1, &err);
  }
  if (st != DL_OK) fprintf(stderr, "branch_run: %s\n", err.msg);
  enum dl_status cst = dl_run_close(run, &err);
  return st == DL_OK && cst == DL_OK ? 0 : 1;
}
