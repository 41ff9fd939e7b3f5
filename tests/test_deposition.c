/* test_deposition.c — the rain-in protocol on the quick scene (examples/quick/quick.cfg,
 * found through DILATO_SOURCE_DIR) must deposit to a bulk packing fraction
 * φ0 = dl_sim_bulk_phi (band 5 d ≤ y ≤ H − 5 d, dilato.h) in [0.79, 0.83], the range the
 * paper reports after settling (docs/model.md §5). The run stops as soon as the stage leaves
 * deposition (dl_sim_stage ≥ 1); a cap of 2e6 steps (the scene's max_steps) bounds it. */
#include "physics_util.h"

int main(void) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  char path[4096];
  snprintf(path, sizeof path, "%s/examples/quick/quick.cfg", src ? src : "..");
  struct dl_scene sc;
  struct dl_error err;
  memset(&err, 0, sizeof err);
  if (dl_scene_load(path, &sc, &err) != DL_OK) {
    fprintf(stderr, "%s\n", err.msg);
    return 99;
  }
  struct dl_sim *s = pu_create(&sc);
  dl_sim_set_threads(s, 1);
  int ok = 1;
  while (dl_sim_stage(s) == 0 && dl_sim_step(s) < 2000000) {
    if (pu_advance(s, 2000)) {
      ok = 0;
      break;
    }
  }
  DL_CHECK(ok);
  DL_CHECK(dl_sim_stage(s) >= 1);
  DL_CHECK(dl_sim_ngrains(s) == sc.n_grains);
  double phi = dl_sim_bulk_phi(s);
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  printf("quick scene: settled at step %lld, %ld grains, height %.3f d, phi0 = %.4f, "
         "max overlap %.2e d, coordination %.3f\n",
         (long long)dl_sim_step(s), dl_sim_ngrains(s), st.height, phi, st.max_overlap, st.coordination);
  DL_CHECK_MSG(phi >= 0.79 && phi <= 0.83, "phi0 = %.4f outside [0.79, 0.83]", phi);
  DL_CHECK(pu_outside(s, PU_WALL_TOL) == 0);
  dl_sim_free(s);
  dl_scene_free(&sc);
  DL_TEST_MAIN_END();
}
