/* export_contacts.c — `dilato export --format vtk|lammps-data`: the grains of a frame and
 * its contact network (output.contacts; docs/series.md, "Contacts") as one file per frame
 * for ParaView and OVITO.
 *
 *   vtk          legacy VTK polydata (ASCII), "<prefix>_<frame>.vtk": the grains are the
 *                points 0 … N−1 (point = grain id) with point data radius (current) and
 *                id; each wall contact adds a point at its contact point on the wall (id
 *                −1 floor, −2 left, −3 right; radius 0); each contact is a line cell
 *                (a pair: centre to centre; a wall contact: centre to its point) with
 *                cell data fn, ft, sliding, i, j and the vector force (fx, fy, 0).
 *                Legacy files hold one dataset each, hence one file per frame, and
 *                "<prefix>.vtk.series", ParaView's file-series meta-file (JSON: each
 *                file with its frame's time), so that File > Open of it gives the frames
 *                at the series' times (the numbered files opened as a group get the
 *                frame index as time); field data TimeValue, STEP and CYCLE carry the
 *                frame's time, step and cycle in each file. A .pvd collection would have
 *                to point at XML (.vtp) files, which need base64/appended binary to be
 *                compact: the legacy text is what VTK, ParaView and VisIt all read, and
 *                17 significant digits read back exactly.
 *   lammps-data  a LAMMPS data file per frame, "<prefix>_<frame>.data", atom style bond
 *                ("Atoms # bond": id molecule type x y z): grains are atoms of type 1
 *                (id = grain id + 1), each wall contact adds an atom of type 2 at its
 *                contact point (a wall is no particle, so a wall contact cannot be a bond
 *                otherwise); every contact is a bond, type 1, or type 2 when it slides.
 *                Atom style bond has no per-atom radius: OVITO draws the types' radii
 *                (the LAMMPS dump export carries the radius per grain). LAMMPS itself
 *                reads it with `atom_style bond`, `dimension 2`, `boundary f f p`.
 * Both put the grains at z = 0 in the box [0, L] × [0, H] × [−d/2, d/2] of the other
 * exports (H: the series' running bound on the grain tops); the data file's box is that
 * box widened by 1e-6 d in x and y, so that LAMMPS keeps the wall points on its faces. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export_contacts.h"

/* "<prefix>_<k>.<ext>", the extension dropped from prefix when it has it. */
/* The length of prefix without a trailing ".<ext>". */
static size_t dl__net_stem(const char *prefix, const char *ext) {
  size_t len = strlen(prefix), el = strlen(ext);
  if (len > el + 1 && prefix[len - el - 1] == '.' && !strcmp(prefix + len - el, ext)) len -= el + 1;
  return len;
}

void dl__net_name(char *out, size_t size, const char *prefix, const char *ext, long k) {
  snprintf(out, size, "%.*s_%06ld.%s", (int)dl__net_stem(prefix, ext), prefix, k, ext);
}

/* "<prefix>.vtk.series" (ParaView's file-series meta-file) for frames a … b−1: the file
 * names relative to the meta-file's folder (where they are) and the frames' times. */
static enum dl_status dl__vtk_series(const char *prefix, const struct dl_series *s, long a, long b,
                                     struct dl_error *err) {
  char meta[4096], name[4096];
  snprintf(meta, sizeof meta, "%.*s.vtk.series", (int)dl__net_stem(prefix, "vtk"), prefix);
  FILE *f = fopen(meta, "w");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot create: %s", meta, strerror(errno));
  fputs("{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n", f);
  for (long k = a; k < b; k++) {
    dl__net_name(name, sizeof name, prefix, "vtk", k);
    const char *base = strrchr(name, '/');
    fputs("    {\"name\": \"", f);
    for (const char *p = base ? base + 1 : name; *p; p++) { /* a JSON string */
      if (*p == '"' || *p == '\\') fputc('\\', f);
      if ((unsigned char)*p >= 0x20) fputc(*p, f);
    }
    fprintf(f, "\", \"time\": %.17g}%s\n", dl_series_frame_time(s, k), k + 1 < b ? "," : "");
  }
  fputs("  ]\n}\n", f);
  const int bad = ferror(f) != 0;
  if (fclose(f) != 0 || bad) return dl_error_set(err, DL_ERR_IO, "%s: write failed: %s", meta, strerror(errno));
  return DL_OK;
}

static void dl__vtk_frame(FILE *f, const struct dl_series *s, long k, const double *pos, const double *rad,
                          const struct dl_series_contact *c, long m, long cycle) {
  const long n = dl_series_ngrains(s);
  long nw = 0;
  for (long q = 0; q < m; q++) nw += c[q].j < 0;
  fprintf(f, "# vtk DataFile Version 3.0\n");
  fprintf(f, "dilato frame %ld: %ld grains, %ld contacts (%ld with walls)\n", k, n, m, nw);
  fprintf(f, "ASCII\nDATASET POLYDATA\n");
  fprintf(f, "FIELD FieldData 3\nTimeValue 1 1 double\n%.17g\nSTEP 1 1 long\n%ld\nCYCLE 1 1 long\n%ld\n",
          dl_series_frame_time(s, k), dl_series_frame_step(s, k), cycle);
  fprintf(f, "POINTS %ld double\n", n + nw);
  for (long i = 0; i < n; i++) fprintf(f, "%.17g %.17g 0\n", pos[2 * i], pos[2 * i + 1]);
  for (long q = 0; q < m; q++)
    if (c[q].j < 0) fprintf(f, "%.17g %.17g 0\n", c[q].cx, c[q].cy);
  if (m > 0) {
    fprintf(f, "LINES %ld %ld\n", m, 3 * m);
    long w = n;
    for (long q = 0; q < m; q++) fprintf(f, "2 %lld %lld\n", (long long)c[q].i, c[q].j >= 0 ? (long long)c[q].j : (long long)w++);
  }
  fprintf(f, "POINT_DATA %ld\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n + nw);
  for (long i = 0; i < n; i++) fprintf(f, "%.17g\n", rad[i]);
  for (long q = 0; q < nw; q++) fputs("0\n", f);
  fprintf(f, "SCALARS id int 1\nLOOKUP_TABLE default\n");
  for (long i = 0; i < n; i++) fprintf(f, "%ld\n", i);
  for (long q = 0; q < m; q++)
    if (c[q].j < 0) fprintf(f, "%lld\n", (long long)c[q].j);
  if (m == 0) return; /* no cells: no cell data */
  fprintf(f, "CELL_DATA %ld\n", m);
  static const char *const names[3] = {"fn", "ft", "sliding"};
  for (int a = 0; a < 3; a++) {
    fprintf(f, "SCALARS %s %s 1\nLOOKUP_TABLE default\n", names[a], a == 2 ? "int" : "double");
    for (long q = 0; q < m; q++) {
      if (a == 2) fprintf(f, "%d\n", (int)c[q].sliding);
      else fprintf(f, "%.17g\n", a == 0 ? c[q].fn : c[q].ft);
    }
  }
  fprintf(f, "SCALARS i int 1\nLOOKUP_TABLE default\n");
  for (long q = 0; q < m; q++) fprintf(f, "%lld\n", (long long)c[q].i);
  fprintf(f, "SCALARS j int 1\nLOOKUP_TABLE default\n");
  for (long q = 0; q < m; q++) fprintf(f, "%lld\n", (long long)c[q].j);
  fprintf(f, "VECTORS force double\n");
  for (long q = 0; q < m; q++) fprintf(f, "%.17g %.17g 0\n", c[q].fx, c[q].fy);
}

static void dl__lammps_frame(FILE *f, const struct dl_series *s, long k, const double *pos, double H,
                             const struct dl_series_contact *c, long m) {
  const struct dl_series_params *p = dl_series_get_params(s);
  const long n = dl_series_ngrains(s);
  long nw = 0;
  for (long q = 0; q < m; q++) nw += c[q].j < 0;
  const double R = 0.5 * p->diameter, mass = p->density * acos(-1.0) * R * R;
  fprintf(f, "LAMMPS data file: dilato frame %ld, step %ld, time %.17g: grains type 1 (id = grain id + 1), "
             "wall contact points type 2, contacts as bonds (type 2: sliding)\n\n",
          k, dl_series_frame_step(s, k), dl_series_frame_time(s, k));
  fprintf(f, "%ld atoms\n2 atom types\n%ld bonds\n2 bond types\n\n", n + nw, m);
  /* the wall points lie on the container's faces: LAMMPS drops an atom on the upper face
   * of its box (half-open), so the box is the container widened by 1e-6 d */
  const double pad = 1e-6 * p->diameter;
  fprintf(f, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n", -pad, p->width + pad, -pad,
          H + pad, -R, R);
  fprintf(f, "Masses\n\n1 %.17g\n2 %.17g\n\nAtoms # bond\n\n", mass, mass);
  for (long i = 0; i < n; i++) fprintf(f, "%ld 0 1 %.17g %.17g 0\n", i + 1, pos[2 * i], pos[2 * i + 1]);
  long w = n + 1;
  for (long q = 0; q < m; q++)
    if (c[q].j < 0) fprintf(f, "%ld 0 2 %.17g %.17g 0\n", w++, c[q].cx, c[q].cy);
  if (m == 0) return;
  fprintf(f, "\nBonds\n\n");
  w = n + 1;
  for (long q = 0; q < m; q++)
    fprintf(f, "%ld %d %lld %lld\n", q + 1, c[q].sliding ? 2 : 1, (long long)c[q].i + 1,
            c[q].j >= 0 ? (long long)c[q].j + 1 : (long long)w++);
}

enum dl_status dl__export_network(const char *prefix, enum dl__net_format fmt, const struct dl_series *s,
                                  long a, long b, long *files, long *contacts, int *with_contacts,
                                  struct dl_error *err) {
  *files = 0;
  *contacts = 0;
  *with_contacts = dl_series_has_contacts(s);
  const long n = dl_series_ngrains(s), nf = dl_series_nframes(s);
  const struct dl_series_params *p = dl_series_get_params(s);
  const char *ext = fmt == DL__NET_VTK ? "vtk" : "data";
  enum dl_status st = DL_OK;
  double *pos = malloc(sizeof *pos * 2 * (size_t)n), *rad = malloc(sizeof *rad * (size_t)n);
  double *top = malloc(sizeof *top * (size_t)(nf + 1)), *phase = malloc(sizeof *phase * (size_t)(nf + 1));
  double *cyc = malloc(sizeof *cyc * (size_t)(nf + 1));
  struct dl_series_contact *c = NULL;
  if (!pos || !rad || !top || !phase || !cyc) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory for %ld grains", n);
    goto done;
  }
  if ((st = dl_series_read_scalar(s, "top_bound", top, err)) || (st = dl_series_read_scalar(s, "phase", phase, err)) ||
      (st = dl_series_read_scalar(s, "cycle", cyc, err)))
    goto done;
  const double *r0 = dl_series_radii(s), pi = acos(-1.0);
  double H = 0.0; /* the box top: the running bound on the grain tops (as box/edges) */
  for (long k = 0; k < a; k++) H = fmax(H, top[k]);
  for (long k = a; k < b; k++) {
    H = fmax(H, top[k]);
    long m = 0;
    if ((st = dl_series_read_positions(s, k, pos, err))) goto done;
    if (*with_contacts && (st = dl_series_read_contacts(s, k, &c, &m, err))) goto done;
    /* the dilation factor of the frame (docs/model.md §3; libm's cos: a display value) */
    const double sf = 1.0 + p->amplitude * 0.5 * (1.0 - cos(2.0 * pi * phase[k]));
    for (long i = 0; i < n; i++) rad[i] = r0[i] * sf;
    char name[4096];
    dl__net_name(name, sizeof name, prefix, ext, k);
    FILE *f = fopen(name, "w");
    if (!f) {
      st = dl_error_set(err, DL_ERR_IO, "%s: cannot create: %s", name, strerror(errno));
      goto done;
    }
    if (fmt == DL__NET_VTK) dl__vtk_frame(f, s, k, pos, rad, c, m, (long)cyc[k]);
    else dl__lammps_frame(f, s, k, pos, H, c, m);
    const int bad = ferror(f) != 0;
    if (fclose(f) != 0 || bad) {
      st = dl_error_set(err, DL_ERR_IO, "%s: write failed: %s", name, strerror(errno));
      goto done;
    }
    free(c);
    c = NULL;
    (*files)++;
    *contacts += m;
  }
  if (fmt == DL__NET_VTK) st = dl__vtk_series(prefix, s, a, b, err);
done:
  free(c);
  free(pos);
  free(rad);
  free(top);
  free(phase);
  free(cyc);
  return st;
}
