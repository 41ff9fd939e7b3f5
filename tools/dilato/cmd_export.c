/* cmd_export.c — `dilato export`: frames of a snapshot series as text that particle
 * viewers open: a LAMMPS dump (OVITO, VMD, MDAnalysis, LAMMPS's own tools) or extended
 * XYZ (OVITO, ASE; VMD reads its first four columns). The series is 2-D; the exports
 * put every grain at z = 0 in a slab of thickness one diameter, with 1-based ids (LAMMPS
 * convention: id = grain id + 1), the current radius (rest radius × the frame's dilation
 * factor) and, when the series stores them, velocities. Values are printed with 17
 * significant digits, so they read back exactly. The contact network of a series made
 * with output.contacts goes to ParaView (vtk: line cells) and OVITO (lammps-data: bonds),
 * one file per frame (export_contacts.c). Reads a running run's series from its
 * checkpoint copy (dl_series_open). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dilato/series.h"
#include "export_contacts.h"
#include "export_h5md.h"
#include "frame_range.h"

static const char *dl__export_help =
    "usage: dilato export SERIES.h5 --format lammps|xyz|h5md3|vtk|lammps-data --out FILE\n"
    "                     [--frames A:B]\n"
    "\n"
    "Writes frames of a snapshot series as text for particle viewers:\n"
    "  lammps  a LAMMPS dump (ITEM: TIMESTEP / NUMBER OF ATOMS / BOX BOUNDS ff ff pp /\n"
    "          ATOMS id type x y z radius [vx vy vz]): OVITO, VMD, MDAnalysis\n"
    "  xyz     extended XYZ (Lattice, Properties=species:S:1:pos:R:3:radius:R:1:id:I:1\n"
    "          [:velo:R:3], Time, Step): OVITO, ASE; VMD reads the first four columns;\n"
    "          the species is X (ASE's dummy element: any grain)\n"
    "  h5md3   a 3-D H5MD 1.1 copy (z = 0, box edges [[L,0,0],[0,H,0],[0,0,d]], the current\n"
    "          radius per frame, the scalar observables) that MDAnalysis opens as it is:\n"
    "          mda.Universe(\"run.h5md\"); lengths in d and time in the scene's unit are\n"
    "          labelled Angstrom and ps, MDAnalysis's own units, so it converts nothing\n"
    "  vtk     the contact network for ParaView: one legacy VTK polydata file per frame,\n"
    "          FILE_<frame>.vtk, and FILE.vtk.series, ParaView's file-series list of\n"
    "          them with the frames' times (open that one in ParaView):\n"
    "          points = the grains (point data radius, id) and one point per wall contact\n"
    "          on the wall (id -1 floor, -2 left, -3 right); a line cell per contact\n"
    "          (centre to centre; centre to the wall point) with cell data fn, ft,\n"
    "          sliding, i, j and the vector force\n"
    "  lammps-data\n"
    "          the contact network for OVITO: one LAMMPS data file per frame,\n"
    "          FILE_<frame>.data, atom style bond: grains are atoms of type 1, each wall\n"
    "          contact an atom of type 2 at its point on the wall (a wall is no atom, so a\n"
    "          wall contact is a bond to it), every contact a bond (type 2: sliding); no\n"
    "          per-grain radius (atom style bond has none)\n"
    "          vtk and lammps-data need a series made with output.contacts = true for\n"
    "          the contacts; of another series they write the grains alone (a note says so)\n"
    "\n"
    "The column is 2-D: every grain is at z = 0, the box is [0, L] x [0, H] x [-d/2, d/2]\n"
    "with H the series' bound on the grain tops; ids are grain id + 1 (vtk: the grain\n"
    "id); radius is the current radius (rest radius x the frame's dilation factor);\n"
    "units are the reduced units of the series (docs/series.md; the contacts' fields\n"
    "and sign conventions: its section \"Contacts\").\n"
    "\n"
    "options:\n"
    "  --format lammps|xyz|h5md3|vtk|lammps-data\n"
    "                         output format (required)\n"
    "  --out FILE             output file; - for standard output (lammps, xyz;\n"
    "                         required); name an h5md3 file *.h5md for MDAnalysis;\n"
    "                         for vtk and lammps-data the prefix of the per-frame files\n"
    "                         (FILE_000000.vtk …, numbered by the series' frame index; a\n"
    "                         FILE ending in .vtk / .data loses that extension)\n"
    "  --frames A:B           frames A <= k < B (negative: counted from the end; an\n"
    "                         empty side is the start or the end); --frames K: frame K\n"
    "                         only (default: every frame); a range that selects no\n"
    "                         frame of the series is refused\n"
    "  --help                 this text\n"
    "\n"
    "Exit status: 0 written, 1 error (unreadable or empty series, unwritable file), 2 usage\n"
    "(also --frames outside the series; nothing is written then).\n";

static int dl__export_usage(const char *msg, const char *arg) {
  fprintf(stderr, "dilato export: ");
  fprintf(stderr, msg, arg);
  fprintf(stderr, "\n(see `dilato help export`)\n");
  return DL_EXIT_USAGE;
}

int dl_cli_export(int argc, char **argv) {
  const char *format = NULL, *out = NULL, *frames = NULL;
  static const struct option opts[] = {{"format", required_argument, 0, 'f'},
                                       {"out", required_argument, 0, 'o'},
                                       {"frames", required_argument, 0, 'r'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  optind = 1;
  opterr = 0;
  int c;
  while ((c = getopt_long(argc, argv, "f:o:r:h", opts, NULL)) != -1) {
    switch (c) {
    case 'f': format = optarg; break;
    case 'o': out = optarg; break;
    case 'r': frames = optarg; break;
    case 'h': fputs(dl__export_help, stdout); return DL_EXIT_OK;
    default: return dl__export_usage("unknown or incomplete option %s", argv[optind - 1]);
    }
  }
  if (optind != argc - 1) return dl__export_usage("%s", "needs exactly one SERIES.h5");
  if (!format) return dl__export_usage("%s", "--format lammps|xyz|h5md3|vtk|lammps-data is required");
  int lammps = !strcmp(format, "lammps"), h5md = !strcmp(format, "h5md3");
  int vtk = !strcmp(format, "vtk"), ldata = !strcmp(format, "lammps-data");
  if (!lammps && !h5md && !vtk && !ldata && strcmp(format, "xyz"))
    return dl__export_usage("--format %s: must be lammps, xyz or h5md3 (grains), or vtk or lammps-data (the "
                            "contact network)", format);
  if (!out) return dl__export_usage("%s", "--out FILE is required");
  if (h5md && !strcmp(out, "-"))
    return dl__export_usage("%s", "--format h5md3 writes a file: --out - (standard output) is for the text formats");
  if ((vtk || ldata) && !strcmp(out, "-"))
    return dl__export_usage("--format %s writes one file per frame: --out names their prefix, not - (standard "
                            "output)", format);
  const char *path = argv[optind];

  struct dl_series *s = NULL;
  struct dl_error err = {0};
  if (dl_series_open(path, &s, &err) != DL_OK) {
    fprintf(stderr, "dilato export: %s\n", err.msg);
    return DL_EXIT_FAIL;
  }
  if (strcmp(dl_series_path(s), path))
    fprintf(stderr, "dilato export: %s is being written; reading the run's copy %s\n", path,
            dl_series_path(s));
  const long n = dl_series_ngrains(s), nf = dl_series_nframes(s);
  const struct dl_series_params *p = dl_series_get_params(s);
  long a = 0, b = nf;
  if (nf == 0) {
    fprintf(stderr, "dilato export: %s: the series holds no frame yet\n", dl_series_path(s));
    dl_series_free(s);
    return DL_EXIT_FAIL;
  }
  if (frames) {
    char why[160];
    int ok = dl__frame_range(frames, nf, &a, &b, why, sizeof why);
    if (ok <= 0) {
      dl_series_free(s);
      if (!ok) return dl__export_usage("--frames %s: expected A:B, A:, :B or K (frame indices)", frames);
      fprintf(stderr, "dilato export: --frames %s: %s: %s has %ld frames, 0..%ld (negative "
              "indices count from the end)\n(see `dilato help export`)\n", frames, why, path, nf, nf - 1);
      return DL_EXIT_USAGE;
    }
  }
  if (h5md) {
    enum dl_status hs = dl__export_h5md(out, s, a, b, &err);
    if (hs != DL_OK) fprintf(stderr, "dilato export: %s\n", err.msg);
    else
      fprintf(stderr, "dilato export: %s: frames %ld..%ld of %ld (%ld grains, H5MD 3-D)\n", out, a,
              b - 1, nf, n);
    dl_series_free(s);
    return hs == DL_OK ? DL_EXIT_OK : DL_EXIT_FAIL;
  }
  if (vtk || ldata) {
    long files = 0, ncont = 0;
    int with_c = 0;
    enum dl_status ns = dl__export_network(out, vtk ? DL__NET_VTK : DL__NET_LAMMPS_DATA, s, a, b, &files, &ncont,
                                           &with_c, &err);
    if (ns != DL_OK) {
      fprintf(stderr, "dilato export: %s\n", err.msg);
    } else {
      if (!with_c)
        fprintf(stderr, "dilato export: note: %s stores no contact network (the run had output.contacts = "
                "false): the files hold the grains only\n", dl_series_path(s));
      char first[4096], last[4096];
      dl__net_name(first, sizeof first, out, vtk ? "vtk" : "data", a);
      dl__net_name(last, sizeof last, out, vtk ? "vtk" : "data", b - 1);
      fprintf(stderr, "dilato export: %s%s%s: frames %ld..%ld of %ld (%ld file%s, %ld grains, %ld contacts, %s)\n",
              first, files > 1 ? " … " : "", files > 1 ? last : "", a, b - 1, nf, files, files == 1 ? "" : "s", n, ncont,
              vtk ? "legacy VTK" : "LAMMPS data");
    }
    dl_series_free(s);
    return ns == DL_OK ? DL_EXIT_OK : DL_EXIT_FAIL;
  }
  int rc = DL_EXIT_FAIL;
  double *pos = malloc(sizeof *pos * 2 * (size_t)n), *vel = malloc(sizeof *vel * 2 * (size_t)n);
  double *top = malloc(sizeof *top * (size_t)(nf + 1)), *phase = malloc(sizeof *phase * (size_t)(nf + 1));
  FILE *f = !strcmp(out, "-") ? stdout : fopen(out, "w");
  if (!f) {
    fprintf(stderr, "dilato export: %s: cannot create: %s\n", out, strerror(errno));
    goto done;
  }
  if (!pos || !vel || !top || !phase) {
    fprintf(stderr, "dilato export: out of memory for %ld grains\n", n);
    goto done;
  }
  if (dl_series_read_scalar(s, "top_bound", top, &err) != DL_OK ||
      dl_series_read_scalar(s, "phase", phase, &err) != DL_OK) {
    fprintf(stderr, "dilato export: %s\n", err.msg);
    goto done;
  }
  int with_v = nf > 0 && dl_series_read_velocities(s, 0, vel, &err) == DL_OK;
  const double *r0 = dl_series_radii(s), pi = acos(-1.0);
  const double zlo = -0.5 * p->diameter, zhi = 0.5 * p->diameter;
  double H = 0.0; /* the box top: the running bound on the grain tops (as box/edges) */
  for (long k = 0; k < a && k < nf; k++) H = fmax(H, top[k]);
  for (long k = a; k < b; k++) {
    H = fmax(H, top[k]);
    if (dl_series_read_positions(s, k, pos, &err) != DL_OK ||
        (with_v && dl_series_read_velocities(s, k, vel, &err) != DL_OK)) {
      fprintf(stderr, "dilato export: %s\n", err.msg);
      goto done;
    }
    /* the dilation factor of the frame (docs/model.md §3; libm's cos: a display value) */
    const double sf = 1.0 + p->amplitude * 0.5 * (1.0 - cos(2.0 * pi * phase[k]));
    const long step = dl_series_frame_step(s, k);
    const double time = dl_series_frame_time(s, k);
    if (lammps) {
      fprintf(f, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%ld\n", step, n);
      fprintf(f, "ITEM: BOX BOUNDS ff ff pp\n%.17g %.17g\n%.17g %.17g\n%.17g %.17g\n", 0.0,
              p->width, 0.0, H, zlo, zhi);
      fprintf(f, "ITEM: ATOMS id type x y z radius%s\n", with_v ? " vx vy vz" : "");
      for (long i = 0; i < n; i++) {
        fprintf(f, "%ld 1 %.17g %.17g 0 %.17g", i + 1, pos[2 * i], pos[2 * i + 1], r0[i] * sf);
        if (with_v) fprintf(f, " %.17g %.17g 0", vel[2 * i], vel[2 * i + 1]);
        fputc('\n', f);
      }
    } else {
      fprintf(f, "%ld\n", n);
      fprintf(f,
              "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 %.17g\" Origin=\"0 0 %.17g\" "
              "Properties=species:S:1:pos:R:3:radius:R:1:id:I:1%s Time=%.17g Step=%ld "
              "pbc=\"F F F\"\n",
              p->width, H, zhi - zlo, zlo, with_v ? ":velo:R:3" : "", time, step);
      for (long i = 0; i < n; i++) {
        fprintf(f, "X %.17g %.17g 0 %.17g %ld", pos[2 * i], pos[2 * i + 1], r0[i] * sf, i + 1);
        if (with_v) fprintf(f, " %.17g %.17g 0", vel[2 * i], vel[2 * i + 1]);
        fputc('\n', f);
      }
    }
  }
  if (ferror(f) || fflush(f) != 0) {
    fprintf(stderr, "dilato export: %s: write failed: %s\n", out, strerror(errno));
    goto done;
  }
  if (f != stdout)
    fprintf(stderr, "dilato export: %s: frames %ld..%ld of %ld (%ld grains, %s)\n", out, a, b - 1,
            nf, n, lammps ? "LAMMPS dump" : "extended XYZ");
  rc = DL_EXIT_OK;
done:
  if (f && f != stdout && fclose(f) != 0 && rc == DL_EXIT_OK) {
    fprintf(stderr, "dilato export: %s: %s\n", out, strerror(errno));
    rc = DL_EXIT_FAIL;
  }
  free(pos);
  free(vel);
  free(top);
  free(phase);
  dl_series_free(s);
  return rc;
}
