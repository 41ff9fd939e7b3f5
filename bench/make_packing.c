/* make_packing.c — deposit a scene once and write the settled grains as a CSV
 * (id,x,y,r,vx,vy,omega) that benchmarks and tests load with grains.file.
 * usage: make_packing SCENE.cfg OUT.csv [threads] */
#include <stdio.h>
#include <stdlib.h>

#include "dilato/dilato.h"

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: make_packing SCENE.cfg OUT.csv [threads]\n");
    return 2;
  }
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_load(argv[1], &sc, &err) != DL_OK) {
    fprintf(stderr, "make_packing: %s\n", err.msg);
    return 1;
  }
  struct dl_sim *s;
  if (dl_sim_create(&sc, &s, &err) != DL_OK) {
    fprintf(stderr, "make_packing: %s\n", err.msg);
    return 1;
  }
  dl_sim_set_threads(s, argc > 3 ? atoi(argv[3]) : 1);
  while (dl_sim_stage(s) == 0) {
    if (dl_sim_advance(s, 20000, &err) != DL_OK) {
      fprintf(stderr, "make_packing: %s\n", err.msg);
      return 1;
    }
    fprintf(stderr, "make_packing: step %lld, %ld grains\n", (long long)dl_sim_step(s), dl_sim_ngrains(s));
  }
  long n = dl_sim_ngrains(s);
  double *xy = malloc(16 * (size_t)n), *v = malloc(16 * (size_t)n), *w = malloc(8 * (size_t)n),
         *r = malloc(8 * (size_t)n);
  dl_sim_get_positions(s, xy);
  dl_sim_get_velocities(s, v);
  dl_sim_get_omegas(s, w);
  dl_sim_get_rest_radii(s, r);
  char tmp[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp", argv[2]);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    perror(tmp);
    return 1;
  }
  fprintf(f, "id,x,y,r,vx,vy,omega\n");
  for (long k = 0; k < n; k++)
    fprintf(f, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, xy[2 * k], xy[2 * k + 1], r[k],
            v[2 * k], v[2 * k + 1], w[k]);
  if (fclose(f) || rename(tmp, argv[2])) {
    perror(argv[2]);
    return 1;
  }
  struct dl_sim_stats st;
  dl_sim_stats(s, &st);
  fprintf(stderr, "make_packing: %ld grains settled at step %lld: phi0 = %.4f, H = %.2f\n", n,
          (long long)dl_sim_step(s), st.phi, st.height);
  free(xy); free(v); free(w); free(r);
  dl_sim_free(s);
  dl_scene_free(&sc);
  return 0;
}
