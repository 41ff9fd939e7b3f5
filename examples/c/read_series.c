/* read_series.c — read a run's snapshot series with the public reader.
 *
 *   read_series SERIES.h5
 *
 * A series (H5MD 1.1, docs/series.md) holds one frame per snapshot: every grain's
 * position by grain id, and per-frame observables (φ, kinetic energy, coordination,
 * height, cycle, phase). The read-only API of dilato/series.h is all that the analysis
 * tools link against; it needs no simulation, so a series can be read on another
 * machine long after the run. While a run is still writing the file, dl_series_open
 * reads the copy the run took at its last checkpoint instead (dl_series_path says which).
 *
 * Output: the run's parameters, then per frame "frame F step N cycle C phi X height H
 * upper U": U counts the grains whose centre lies in the upper half of the column,
 * computed here from the positions. With the contact network (output.contacts = true,
 * docs/series.md "Contacts") each frame's line ends with "contacts K sliding S support F
 * weight W": F is the vertical force the floor and the side walls exert on the grains
 * (the sum of fy over the wall contacts), W the column's weight Σ m g — a column at rest
 * is carried by its container, F = W (in tiny.cfg's first frame to 3 %; its fast cycles,
 * 400 steps at 27 ΔT_c, then lift the column off: F falls to 0 within four cycles). */
#include <stdio.h>
#include <stdlib.h>

#include <dilato/series.h>

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: read_series SERIES.h5\n");
    return 2;
  }
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  if (dl_series_open(argv[1], &s, &err) != DL_OK) {
    fprintf(stderr, "read_series: %s\n", err.msg);
    return 1;
  }
  const struct dl_series_params *p = dl_series_get_params(s);
  long nf = dl_series_nframes(s), n = dl_series_ngrains(s);
  printf("%s: %ld frames, %ld grains, width %g, amplitude %g, %ld steps per cycle\n",
         dl_series_path(s), nf, n, p->width, p->amplitude, p->steps_per_cycle);

  /* scalar observables come as one array over all frames; positions frame by frame */
  double *phi = malloc(sizeof *phi * (size_t)(nf > 0 ? nf : 1));
  double *cycle = malloc(sizeof *cycle * (size_t)(nf > 0 ? nf : 1));
  double *height = malloc(sizeof *height * (size_t)(nf > 0 ? nf : 1));
  double *xy = malloc(sizeof *xy * 2 * (size_t)(n > 0 ? n : 1)); /* [n][2], by grain id */
  int ok = phi && cycle && height && xy && dl_series_read_scalar(s, "phi", phi, &err) == DL_OK &&
           dl_series_read_scalar(s, "cycle", cycle, &err) == DL_OK &&
           dl_series_read_scalar(s, "height", height, &err) == DL_OK;
  /* the column's weight: masses from the rest radii (ρ π r0²; π written out: strict C17
   * has no M_PI) */
  const double pi = 3.14159265358979323846, *r0 = dl_series_radii(s);
  double weight = 0;
  for (long i = 0; i < n; i++) weight += p->density * pi * r0[i] * r0[i] * p->gravity;
  for (long f = 0; ok && f < nf; f++) {
    ok = dl_series_read_positions(s, f, xy, &err) == DL_OK;
    long upper = 0;
    for (long i = 0; ok && i < n; i++)
      if (xy[2 * i + 1] > 0.5 * height[f]) upper++;
    if (ok)
      printf("frame %ld step %ld cycle %.0f phi %.9f height %.3f upper %ld", f,
             dl_series_frame_step(s, f), cycle[f], phi[f], height[f], upper);
    if (ok && dl_series_has_contacts(s)) {
      /* every contact of the frame: force on grain i by j, or by a wall when j < 0 */
      struct dl_series_contact *c = NULL;
      long nc = 0, sliding = 0;
      ok = dl_series_read_contacts(s, f, &c, &nc, &err) == DL_OK;
      double support = 0;
      for (long k = 0; ok && k < nc; k++) {
        sliding += c[k].sliding;
        if (c[k].j < 0) support += c[k].fy; /* DL_CONTACT_FLOOR, _LEFT, _RIGHT */
      }
      free(c);
      if (ok) printf(" contacts %ld sliding %ld support %.6g weight %.6g", nc, sliding, support, weight);
    }
    if (ok) printf("\n");
  }
  if (!ok) fprintf(stderr, "read_series: %s\n", err.msg[0] ? err.msg : "out of memory");
  free(phi);
  free(cycle);
  free(height);
  free(xy);
  dl_series_free(s);
  return ok ? 0 : 1;
}
