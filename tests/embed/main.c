/* main.c — a program outside dilato that runs a tiny scene through the public API:
 * a scene from text, 60 grains rained in, 3000 steps; prints the step, the grains
 * present and the library version. Then the same scene as a run in a run folder
 * (dl_run): 1500 steps, a stop (a checkpoint), reopened from the folder at that step.
 * Exits 0 when both went as expected. */
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dilato/dilato.h>
#include <dilato/run.h>
#include <dilato/scene.h>

/* dl_run: open a run folder, 1500 steps, stop; reopen: it resumes at the stop's step. */
static int run_folder(const struct dl_scene *sc) {
  char dir[] = "/tmp/dilato-embed-XXXXXX";
  if (!mkdtemp(dir)) return 0;
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;
  struct dl_run *run = NULL;
  struct dl_error err = {0};
  int ok = dl_run_open(sc, dir, &o, &run, &err) == DL_OK && dl_run_advance(run, 1500, &err) == DL_OK;
  long long step = ok ? (long long)dl_sim_step(dl_run_sim(run)) : -1;
  if (ok) {
    dl_run_request_stop(run, 0);
    ok = dl_run_advance(run, 0, &err) == DL_INTERRUPTED;
  }
  dl_run_close(run, NULL);
  run = NULL;
  ok = ok && dl_run_open(sc, dir, &o, &run, &err) == DL_OK && dl_sim_step(dl_run_sim(run)) == step;
  if (!ok) fprintf(stderr, "user: run folder %s: %s\n", dir, err.msg);
  else printf("dilato run folder %s: stopped and reopened at step %lld\n", dir, step);
  dl_run_close(run, NULL);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (ok && system(cmd) != 0) ok = 0;
  return ok && step == 1500;
}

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
  int ok = step == 3000 && n > 0 && !strcmp(dl_version(), DILATO_VERSION) && run_folder(&sc);
  dl_sim_free(sim);
  dl_scene_free(&sc);
  return ok ? 0 : 1;
}
