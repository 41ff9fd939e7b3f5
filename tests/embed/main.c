/* main.c — a program outside dilato that runs a tiny scene through the public API:
 * a scene from text, 60 grains rained in, 3000 steps; prints the step, the grains
 * present and the library version, and exits 0 when the run went as expected. */
#include <stdio.h>
#include <string.h>

#include <dilato/dilato.h>
#include <dilato/scene.h>

static const char scene_text[] =
    "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\"];\n"
    "gravity = 9.81;\n"
    "grains = { count = 60; seed = 3; };\n"
    "container = { width = 6.0; };\n"
    "deposition = { batch = 30; };\n";

int main(void) {
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_parse(scene_text, "embedded", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "user: %s\n", err.msg);
    return 1;
  }
  struct dl_sim *sim = NULL;
  if (dl_sim_create(&sc, &sim, &err) != DL_OK || dl_sim_advance(sim, 3000, &err) != DL_OK) {
    fprintf(stderr, "user: %s\n", err.msg);
    return 1;
  }
  long n = dl_sim_ngrains(sim);
  long long step = (long long)dl_sim_step(sim);
  printf("dilato %s: step %lld, %ld grains, stage %s, kernels %s\n", dl_version(), step, n,
         dl_sim_stage_name(dl_sim_stage(sim)), dl_kernel_isa());
  int ok = step == 3000 && n > 0 && !strcmp(dl_version(), DILATO_VERSION);
  dl_sim_free(sim);
  dl_scene_free(&sc);
  return ok ? 0 : 1;
}
