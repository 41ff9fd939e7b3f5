/* dilato-cg — coarse-grained continuum fields of a series' frames (src/analysis/cg.c):
 * density, packing fraction, displacement and the contact stress tensor, wall forces
 * included, as width-averaged profiles and as 2-D maps (TSV, an XDMF grid for ParaView,
 * PNG), with the vertical momentum balance checked on every profile and a scan of the
 * kernel width for its plateau. The stress needs the series' contact network
 * (output.contacts = true); without it only density and displacement are given. */
#include <getopt.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/analysis.h"
#include "tool.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: dilato-cg [options] SERIES.h5\n"
          "Coarse-grained fields of a frame: density, packing fraction, displacement, contact\n"
          "stress (walls included), by a Gaussian kernel of standard deviation W.\n"
          "  --out DIR          output folder (default: folder of the series)\n"
          "  --no-plot          write tables (and the map file) only\n"
          "  --frame K          the frame (default: the last); K < 0 counts from the end\n"
          "  --frames A:B       every frame A..B (profiles in one table; maps as a time series)\n"
          "  --width W          kernel standard deviation [d] (default 1)\n"
          "  --dy H             profile spacing [d] (default W/4)\n"
          "  --map              also 2-D maps on a grid of spacing --dx (default W/4)\n"
          "  --dx H             map spacing [d]\n"
          "  --ref R            displacement since: 'cycle' (the frame one cycle earlier at the\n"
          "                     same phase; default), 'previous' (the frame before), or a frame\n"
          "  --scan-width A:B:N sigma_yy of the map at 8 x 24 points in the middle half of the\n"
          "                     column (width and height) at N widths from A to B (log-spaced, N <=\n"
          "                     200); the plateau is the longest run of widths whose relative change\n"
          "                     per unit of ln W is below --threshold\n"
          "  --threshold T      plateau threshold (default 0.05)\n"
          "  -h, --help         this text\n"
          "  -V, --version      version and commit of this build\n"
          "Tables: cg_profile_RUN.tsv (frame, cycle, y and the width-averaged fields: rho, phi,\n"
          "ux, uy, sxx, sxy, syx, syy, the floor's and the side walls' vertical force density,\n"
          "and the balance residual dsyy/dy + rho g - t_y), cg_width_RUN.tsv (--scan-width),\n"
          "cg_map_RUN.tsv (the last frame's map) with cg_map_RUN.h5 + cg_map_RUN.xdmf (every\n"
          "map, for ParaView). Stress: compression > 0, sigma_ab = sum f_a branch_b (a: force).\n"
          "Plots: NAME.png drawn by gnuplot from NAME.gp (shared preamble dilato.gp); without\n"
          "gnuplot on PATH the tables and scripts are written, one warning is printed, exit 0.\n"
          "Exit: 0 ok, 1 error, 2 bad arguments.\n");
}

struct opts {
  const char *out;
  int plot, map;
  long frame, fa, fb; /* frame; fa..fb when --frames (fb >= 0) */
  int frame_set;
  double w, dy, dx;
  const char *ref;
  double sa, sb;
  long sn; /* --scan-width */
  double threshold;
};

struct frame_data {
  long n, nc;
  double *pos, *ref, *disp, *mass, *area;
  struct dl_cg_contact *c;
  double height; /* the frame's column height */
  long cycle;
  double phase;
};

/* the frame one cycle before f at the same phase, else the previous frame (-1: none) */
static long ref_frame(const double *cyc, const double *ph, long F, long f, const char *ref, long *kind) {
  if (ref && strcmp(ref, "cycle") && strcmp(ref, "previous")) {
    long k = strtol(ref, NULL, 10);
    *kind = 2;
    return k < 0 ? k + F : k;
  }
  if (!ref || !strcmp(ref, "cycle")) {
    for (long g = f - 1; g >= 0; g--)
      if (cyc[g] == cyc[f] - 1 && ph[g] == ph[f]) {
        *kind = 0;
        return g;
      }
  }
  *kind = 1;
  return f - 1;
}

static enum dl_status load_frame(struct dl_series *s, long f, long fr, const double *cyc, const double *ph,
                                 const double *hgt, struct frame_data *d, struct dl_error *err) {
  const struct dl_series_params *p = dl_series_get_params(s);
  const double *r0 = dl_series_radii(s);
  const long n = d->n;
  enum dl_status st = dl_series_read_positions(s, f, d->pos, err);
  if (st != DL_OK) return st;
  if (fr >= 0) {
    if ((st = dl_series_read_positions(s, fr, d->ref, err)) != DL_OK) return st;
    for (long i = 0; i < 2 * n; i++) d->disp[i] = d->pos[i] - d->ref[i];
  }
  d->cycle = (long)cyc[f];
  d->phase = ph[f];
  d->height = hgt ? hgt[f] : NAN;
  const double grow = 1.0 + p->amplitude * (1.0 - cos(2.0 * M_PI * d->phase)) / 2.0;
  for (long i = 0; i < n; i++) {
    d->mass[i] = p->density * M_PI * r0[i] * r0[i];
    d->area[i] = M_PI * r0[i] * r0[i] * grow * grow;
  }
  free(d->c);
  d->c = NULL;
  d->nc = 0;
  if (!dl_series_has_contacts(s)) return DL_OK;
  struct dl_series_contact *sc = NULL;
  long nc = 0;
  if ((st = dl_series_read_contacts(s, f, &sc, &nc, err)) != DL_OK) return st;
  d->c = malloc((size_t)(nc ? nc : 1) * sizeof *d->c);
  if (!d->c) {
    free(sc);
    return dl_error_set(err, DL_ERR_NOMEM, "out of memory (%ld contacts)", nc);
  }
  for (long k = 0; k < nc; k++)
    d->c[k] = (struct dl_cg_contact){(long)sc[k].i, (long)sc[k].j, sc[k].fx, sc[k].fy, sc[k].cx, sc[k].cy};
  d->nc = nc;
  free(sc);
  return DL_OK;
}

/* ---- the map file: one group per frame, 2-D datasets [ny][nx]; the XDMF beside it ---- */
static const char *const map_names[] = {"rho", "phi", "ux", "uy", "sxx", "sxy", "syx", "syy",
                                        "floor_fx", "floor_fy", "wall_fx", "wall_fy"};
enum { NMAP = 12 };

static double *map_field(const struct dl_cg_fields *f, int k) {
  double *a[NMAP] = {f->rho, f->phi, f->ux, f->uy, f->sxx, f->sxy, f->syx, f->syy, f->tfx, f->tfy, f->twx, f->twy};
  return a[k];
}

static enum dl_status map_write_h5(hid_t file, long f, const struct dl_cg_grid2 *g, const struct dl_cg_fields *m,
                                   const char *path, struct dl_error *err) {
  char name[64];
  snprintf(name, sizeof name, "frame_%06ld", f);
  hid_t grp = H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (grp < 0) return dl_error_set(err, DL_ERR_HDF5, "%s: cannot create group %s", path, name);
  hsize_t dims[2] = {(hsize_t)g->ny, (hsize_t)g->nx};
  hid_t sp = H5Screate_simple(2, dims, NULL);
  enum dl_status st = DL_OK;
  for (int k = 0; k < NMAP && st == DL_OK; k++) {
    hid_t ds = H5Dcreate2(grp, map_names[k], H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0 || H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, map_field(m, k)) < 0)
      st = dl_error_set(err, DL_ERR_HDF5, "%s: cannot write %s/%s", path, name, map_names[k]);
    if (ds >= 0) H5Dclose(ds);
  }
  H5Sclose(sp);
  H5Gclose(grp);
  return st;
}

static enum dl_status map_write_xdmf(const char *dir, const char *xname, const char *h5name,
                                     const struct dl_cg_grid2 *g, const long *frames, const double *times,
                                     long nf, struct dl_error *err) {
  FILE *x = dl_tool_open(dir, xname, err);
  if (!x) return err->status;
  fprintf(x, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
             "  <Grid Name=\"cg\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (long k = 0; k < nf; k++) {
    /* one layer of a 3-D mesh (XDMF orders z y x): a 2DCoRectMesh would put the map in
     * ParaView's y-z plane */
    fprintf(x, "   <Grid Name=\"frame_%06ld\" GridType=\"Uniform\">\n    <Time Value=\"%.17g\"/>\n"
               "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"1 %ld %ld\"/>\n"
               "    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
               "     <DataItem Dimensions=\"3\" Format=\"XML\">0 %.17g %.17g</DataItem>\n"
               "     <DataItem Dimensions=\"3\" Format=\"XML\">1 %.17g %.17g</DataItem>\n    </Geometry>\n",
            frames[k], times[k], g->ny, g->nx, g->y0, g->x0, g->dy, g->dx);
    for (int q = 0; q < NMAP; q++)
      fprintf(x, "    <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                 "     <DataItem Dimensions=\"1 %ld %ld\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                 "%s:/frame_%06ld/%s</DataItem>\n    </Attribute>\n",
              map_names[q], g->ny, g->nx, h5name, frames[k], map_names[q]);
    fprintf(x, "   </Grid>\n");
  }
  fprintf(x, "  </Grid>\n </Domain>\n</Xdmf>\n");
  return dl_tool_close(x, dir, xname, err);
}

/* mean |a − b| / mean |b| over [q0, q1) */
static double rel_change(const double *a, const double *b, long q0, long q1) {
  double s = 0, t = 0;
  for (long q = q0; q < q1; q++) {
    s += fabs(a[q] - b[q]);
    t += fabs(b[q]);
  }
  return t > 0 ? s / t : NAN;
}

static int run(const char *path, const struct opts *o, const char *dir) {
  struct dl_error err = {0};
  struct dl_series *s = NULL;
  int rc = DL_TOOL_FAIL;
  double *cyc = NULL, *ph = NULL, *hgt = NULL;
  struct frame_data d = {0};
  struct dl_cg_fields pf = {0}, mf = {0}, sf[2] = {{0}, {0}};
  FILE *fp = NULL, *fw = NULL;
  hid_t h5 = -1;
  long *mframes = NULL;
  double *mtimes = NULL;
  char run_name[256], np[512], nw[512], nm[512], nh[512], nx[512], fullh5[DL_TOOL_PATH_MAX + 600];
  dl_tool_run_name(path, run_name, sizeof run_name);
  snprintf(np, sizeof np, "cg_profile_%s.tsv", run_name);
  snprintf(nw, sizeof nw, "cg_width_%s.tsv", run_name);
  snprintf(nm, sizeof nm, "cg_map_%s.tsv", run_name);
  snprintf(nh, sizeof nh, "cg_map_%s.h5", run_name);
  snprintf(nx, sizeof nx, "cg_map_%s.xdmf", run_name);
  if (dl_tool_open_series(path, 1, &s, &err) != DL_OK) goto fail;
  const long F = dl_series_nframes(s), n = dl_series_ngrains(s);
  const struct dl_series_params *prm = dl_series_get_params(s);
  long fa = o->fb >= 0 ? o->fa : o->frame_set ? o->frame : F - 1, fb = o->fb >= 0 ? o->fb : fa;
  if (fa < 0) fa += F;
  if (o->fb < 0) fb = fa;
  if (fa < 0 || fb >= F || fa > fb) {
    dl_error_set(&err, DL_ERR_ARG, "%s: frames %ld..%ld are not in the series (frames 0..%ld)", path, fa, fb, F - 1);
    goto fail;
  }
  if (!(prm->width > 0)) {
    dl_error_set(&err, DL_ERR_SERIES, "%s: /parameters width = %g: no container width", path, prm->width);
    goto fail;
  }
  const int have_c = dl_series_has_contacts(s);
  if (!have_c)
    fprintf(stderr, "dilato-cg: %s: the series has no contact network (scene output.contacts = true): "
                    "density and displacement only, no stress\n", path);
  if (dl_tool_scalar(s, "cycle", 1, &cyc, &err) != DL_OK) goto fail;
  if (dl_tool_scalar(s, "phase", 0, &ph, &err) != DL_OK) {
    ph = calloc((size_t)F, sizeof *ph); /* series before cycling stored phase 0 */
    if (!ph) goto fail;
  }
  if (dl_tool_scalar(s, "height", 0, &hgt, &err) != DL_OK) hgt = NULL;
  d.n = n;
  d.pos = malloc((size_t)n * 2 * sizeof *d.pos);
  d.ref = malloc((size_t)n * 2 * sizeof *d.ref);
  d.disp = malloc((size_t)n * 2 * sizeof *d.disp);
  d.mass = malloc((size_t)n * sizeof *d.mass);
  d.area = malloc((size_t)n * sizeof *d.area);
  if (!d.pos || !d.ref || !d.disp || !d.mass || !d.area) {
    dl_error_set(&err, DL_ERR_NOMEM, "%s: out of memory (%ld grains)", path, n);
    goto fail;
  }
  /* the grids: the profile from below the floor to above the highest grain of any frame */
  double ytop = 0;
  for (long f = fa; f <= fb; f++) {
    if (dl_series_read_positions(s, f, d.pos, &err) != DL_OK) goto fail;
    for (long i = 0; i < n; i++)
      if (isfinite(d.pos[2 * i + 1])) ytop = fmax(ytop, d.pos[2 * i + 1] + 1.0);
  }
  const double dy = o->dy > 0 ? o->dy : o->w / 4, dx = o->dx > 0 ? o->dx : o->w / 4;
  struct dl_cg_grid1 g1 = {-3.0 * o->w, dy, (long)ceil((ytop + 6.0 * o->w) / dy) + 1};
  /* the map: square cells of side dx from 2 W outside the walls and below the floor */
  const double mx0 = -dx * ceil(2.0 * o->w / dx);
  struct dl_cg_grid2 g2 = {mx0, dx, mx0, dx, (long)ceil((prm->width + 2.0 * o->w - mx0) / dx) + 1,
                           (long)ceil((ytop + 2.0 * o->w - mx0) / dx) + 1};
  if (dl_cg_fields_alloc(&pf, g1.ny, &err) != DL_OK) goto fail;
  if (o->map && dl_cg_fields_alloc(&mf, g2.nx * g2.ny, &err) != DL_OK) goto fail;
  if (!(fp = dl_tool_open(dir, np, &err))) goto fail;
  fprintf(fp, "# dilato-cg %s: Gaussian kernel, standard deviation W = %g d; width-averaged fields; "
              "stress in m/tau^2, compression > 0%s\n",
          path, o->w, have_c ? "" : "; no contact network: stress columns are 0");
  fprintf(fp, "frame\tcycle\tref_frame\ty_d\trho\tphi\tux_d\tuy_d\tsxx\tsxy\tsyx\tsyy\tfloor_fy\twall_fy\tbalance\n");
  if (o->map) {
    snprintf(fullh5, sizeof fullh5, "%s/%s", dir, nh);
    h5 = H5Fcreate(fullh5, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    mframes = malloc((size_t)(fb - fa + 1) * sizeof *mframes);
    mtimes = malloc((size_t)(fb - fa + 1) * sizeof *mtimes);
    if (h5 < 0 || !mframes || !mtimes) {
      dl_error_set(&err, DL_ERR_IO, "%s: cannot create the map file", fullh5);
      goto fail;
    }
  }
  double worst = 0, wscale = 0;
  long nref_prev = 0;
  for (long f = fa; f <= fb; f++) {
    long kind, fr = ref_frame(cyc, ph, F, f, o->ref, &kind);
    if (fr >= F || fr < -1) {
      dl_error_set(&err, DL_ERR_ARG, "%s: --ref %s: frame %ld is not in the series", path, o->ref, fr);
      goto fail;
    }
    nref_prev += kind == 1 && (!o->ref || !strcmp(o->ref, "cycle"));
    if (load_frame(s, f, fr, cyc, ph, hgt, &d, &err) != DL_OK) goto fail;
    struct dl_cg_frame cf = {n, prm->width, d.pos, d.mass, d.area, fr >= 0 ? d.disp : NULL, d.c, d.nc};
    if (dl_cg_profile(&cf, o->w, &g1, &pf, &err) != DL_OK) goto fail;
    /* the balance over the column, away from its top by 3 W (the kernel's reach there)
     * and, without contacts, not at all */
    const double H = isfinite(d.height) ? d.height : ytop;
    for (long q = 0; q < g1.ny; q++) {
      const double y = g1.y0 + q * g1.dy;
      double bal = have_c ? dl_cg_balance(&pf, prm->gravity, q, NULL) : NAN;
      if (have_c && y > 3 * o->w && y < H - 3 * o->w) {
        worst = fmax(worst, fabs(bal));
        wscale = fmax(wscale, fabs(pf.rho[q] * prm->gravity));
      }
      fprintf(fp, "%ld\t%ld\t%ld\t%.6g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.8g\t%.4g\n", f,
              d.cycle, fr, y, pf.rho[q], pf.phi[q], pf.ux[q], pf.uy[q], pf.sxx[q], pf.sxy[q], pf.syx[q], pf.syy[q],
              pf.tfy[q], pf.twy[q], bal);
    }
    if (o->map) {
      if (dl_cg_map(&cf, o->w, &g2, &mf, &err) != DL_OK) goto fail;
      if (map_write_h5(h5, f, &g2, &mf, fullh5, &err) != DL_OK) goto fail;
      mframes[f - fa] = f;
      mtimes[f - fa] = dl_series_frame_time(s, f);
    }
  }
  if (dl_tool_close(fp, dir, np, &err) != DL_OK) {
    fp = NULL;
    goto fail;
  }
  fp = NULL;
  if (nref_prev)
    fprintf(stderr, "dilato-cg: %s: %ld frame(s) have no frame one cycle earlier: displacement since the "
                    "previous frame (column ref_frame)\n", path, nref_prev);
  if (have_c)
    printf("dilato-cg: %s: frames %ld..%ld, W = %g: vertical balance |dsyy/dy + rho g - t_y| <= %.3g of rho g "
           "over 3W < y < H - 3W\n", path, fa, fb, o->w, wscale > 0 ? worst / wscale : NAN);
  if (o->map) {
    if (H5Fclose(h5) < 0) {
      h5 = -1;
      dl_error_set(&err, DL_ERR_HDF5, "%s: cannot close", fullh5);
      goto fail;
    }
    h5 = -1;
    if (map_write_xdmf(dir, nx, nh, &g2, mframes, mtimes, fb - fa + 1, &err) != DL_OK) goto fail;
    FILE *fm = dl_tool_open(dir, nm, &err);
    if (!fm) goto fail;
    fprintf(fm, "# dilato-cg %s frame %ld, W = %g d (gnuplot: blank line between rows of y)\n", path, fb, o->w);
    fprintf(fm, "x_d\ty_d\trho\tphi\tux_d\tuy_d\tsxx\tsxy\tsyx\tsyy\twall_fy\n");
    for (long j = 0; j < g2.ny; j++) {
      for (long i = 0; i < g2.nx; i++) {
        const long q = j * g2.nx + i;
        fprintf(fm, "%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\n", g2.x0 + i * g2.dx,
                g2.y0 + j * g2.dy, mf.rho[q], mf.phi[q], mf.ux[q], mf.uy[q], mf.sxx[q], mf.sxy[q], mf.syx[q],
                mf.syy[q], mf.twy[q]);
      }
      fputc('\n', fm);
    }
    if (dl_tool_close(fm, dir, nm, &err) != DL_OK) goto fail;
  }
  /* ---- the width scan on the last frame */
  if (o->sn >= 2) {
    if (!have_c) {
      dl_error_set(&err, DL_ERR_NOTFOUND, "%s: --scan-width needs the contact network (output.contacts = true)",
                   path);
      goto fail;
    }
    /* the map's σ_yy at a lattice of points in the column's middle (a quarter of the width
     * and of the height from every side): grain-scale scatter at small W, the profile's own
     * variation at large W, and between them the plateau */
    const double H = isfinite(d.height) ? d.height : ytop;
    enum { NXS = 8, NYS = 24, NPS = NXS * NYS };
    double xy[2 * NPS], cv[200];
    for (long j = 0; j < NYS; j++)
      for (long i = 0; i < NXS; i++) {
        xy[2 * (j * NXS + i)] = prm->width * (0.25 + 0.5 * (i + 0.5) / NXS);
        xy[2 * (j * NXS + i) + 1] = H * (0.25 + 0.5 * (j + 0.5) / NYS);
      }
    const long q0 = 0, q1 = NPS;
    double *wv = malloc((size_t)o->sn * sizeof *wv), *sens = calloc((size_t)o->sn, sizeof *sens);
    double *mean = calloc((size_t)o->sn, sizeof *mean);
    if (!wv || !sens || !mean || dl_cg_fields_alloc(&sf[0], NPS, &err) != DL_OK ||
        dl_cg_fields_alloc(&sf[1], NPS, &err) != DL_OK) {
      free(wv), free(sens), free(mean);
      if (!err.status) dl_error_set(&err, DL_ERR_NOMEM, "out of memory");
      goto fail;
    }
    struct dl_cg_frame cf = {n, prm->width, d.pos, d.mass, d.area, NULL, d.c, d.nc};
    for (long k = 0; k < o->sn; k++) {
      wv[k] = o->sa * pow(o->sb / o->sa, (double)k / (double)(o->sn - 1));
      struct dl_cg_fields *cur = &sf[k % 2], *prev = &sf[(k + 1) % 2];
      if (dl_cg_points(&cf, wv[k], xy, NPS, cur, &err) != DL_OK) {
        free(wv), free(sens), free(mean);
        goto fail;
      }
      double s2 = 0;
      for (long q = q0; q < q1; q++) mean[k] += cur->syy[q] / (double)(q1 - q0);
      for (long q = q0; q < q1; q++) s2 += (cur->syy[q] - mean[k]) * (cur->syy[q] - mean[k]) / (double)(q1 - q0);
      cv[k] = sqrt(s2) / fabs(mean[k]);
      if (k > 0) sens[k - 1] = rel_change(cur->syy, prev->syy, q0, q1) / log(wv[k] / wv[k - 1]);
    }
    long lo, hi;
    dl_cg_width_plateau(wv, sens, o->sn, o->threshold, &lo, &hi, &err);
    if (!(fw = dl_tool_open(dir, nw, &err))) {
      free(wv), free(sens), free(mean);
      goto fail;
    }
    fprintf(fw, "# dilato-cg %s frame %ld: sigma_yy of the map at %d x %d points over %.4g < x < %.4g, "
                "%.4g < y < %.4g d at each kernel width; scatter = sd / mean over the points; sensitivity = "
                "mean |syy(W_k+1) - syy(W_k)| / mean |syy(W_k)| / ln(W_k+1/W_k); plateau: sensitivity < %g\n",
            path, fb, NXS, NYS, 0.25 * prm->width, 0.75 * prm->width, 0.25 * H, 0.75 * H, o->threshold);
    fprintf(fw, "width_d\tmean_syy\tscatter\tsensitivity\tin_plateau\n");
    for (long k = 0; k < o->sn; k++)
      fprintf(fw, "%.6g\t%.8g\t%.4g\t%.4g\t%d\n", wv[k], mean[k], cv[k], k + 1 < o->sn ? sens[k] : NAN,
              lo >= 0 && k >= lo && k <= hi);
    if (lo >= 0)
      printf("dilato-cg: %s: width plateau W = %.3g .. %.3g d (sensitivity < %g)\n", path, wv[lo], wv[hi],
             o->threshold);
    else
      printf("dilato-cg: %s: no width plateau between W = %g and %g d at sensitivity %g\n", path, o->sa, o->sb,
             o->threshold);
    long kmin = 0;
    for (long k = 1; k + 1 < o->sn; k++)
      if (sens[k] < sens[kmin]) kmin = k;
    printf("dilato-cg: %s: least sensitive from W = %.3g to %.3g d: %.3g per unit of ln W\n", path, wv[kmin],
           wv[kmin + 1], sens[kmin]);
    free(wv), free(sens), free(mean);
    if (dl_tool_close(fw, dir, nw, &err) != DL_OK) {
      fw = NULL;
      goto fail;
    }
    fw = NULL;
  }
  if (o->plot) {
    char body[4096];
    snprintf(body, sizeof body,
             "set output 'cg_profile_%s.png'\nset xlabel 'width-averaged stress [m/τ²]'\nset ylabel 'y [d]'\n"
             "set key inside top right\nset yrange [-1:%g]\nset title 'frame %ld, Gaussian kernel W = %g d'\n"
             "f = %ld\n"
             "plot 'cg_profile_%s.tsv' using ($1 == f ? $12 : NaN):4 with lines lw 2 title 'σ_yy', "
             "'' using ($1 == f ? $9 : NaN):4 with lines lw 2 title 'σ_xx', "
             "'' using ($1 == f ? $10 : NaN):4 with lines lw 2 title 'σ_xy', "
             "'' using ($1 == f ? $14 * %g : NaN):4 with lines lw 2 title 'side walls'' t_y × L'\n",
             run_name, ytop, fb, o->w, fb, run_name, prm->width);
    char gname[300];
    snprintf(gname, sizeof gname, "cg_profile_%s", run_name);
    if (dl_tool_gnuplot(dir, gname, body, &err) != DL_OK) goto fail;
    if (o->map) { /* two maps side by side, to scale: the terminal sized to the column */
      const double aspect = prm->width / fmax(ytop, 1.0);
      double xstep = pow(10, floor(log10(prm->width / 3))); /* about 3 x ticks across a narrow panel */
      const double m = prm->width / 3 / xstep;
      xstep *= m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10;
      const long hpx = 1200, wpx = 2 * ((long)fmax(150.0, hpx * aspect) + 160);
      snprintf(body, sizeof body,
               "dl_size = '%ld,%ld'\nload 'dilato.gp'\nset output 'cg_map_%s.png'\nset size ratio -1\nunset key\n"
               "set palette cubehelix start 0.5 cycles -1.5 saturation 1\nset xlabel 'x [d]'\nset ylabel 'y [d]'\n"
               "set xrange [0:%g]\nset xtics %g\nset yrange [0:%g]\n"
               "set multiplot layout 1,2 title 'frame %ld, Gaussian kernel W = %g d'\n"
               "set title 'packing fraction φ'\nplot 'cg_map_%s.tsv' using 1:2:4 with image notitle\n"
               "set title 'σ_yy [m/τ²], compression > 0'\nplot 'cg_map_%s.tsv' using 1:2:10 with image notitle\n"
               "unset multiplot\n",
               wpx, hpx, run_name, prm->width, xstep, ytop, fb, o->w, run_name, run_name);
      char gname[300];
      snprintf(gname, sizeof gname, "cg_map_%s", run_name);
      if (dl_tool_gnuplot(dir, gname, body, &err) != DL_OK) goto fail;
    }
  }
  rc = DL_TOOL_OK;
fail:
  if (rc != DL_TOOL_OK) fprintf(stderr, "dilato-cg: %s\n", err.msg[0] ? err.msg : "failed");
  if (fp) fclose(fp);
  if (fw) fclose(fw);
  if (h5 >= 0) H5Fclose(h5);
  free(mframes), free(mtimes);
  dl_cg_fields_free(&pf), dl_cg_fields_free(&mf), dl_cg_fields_free(&sf[0]), dl_cg_fields_free(&sf[1]);
  free(d.pos), free(d.ref), free(d.disp), free(d.mass), free(d.area), free(d.c);
  free(cyc), free(ph), free(hgt);
  if (s) dl_series_free(s);
  return rc;
}

static int take(void *ctx, int c, const char *arg) {
  struct opts *o = ctx;
  double a, b, v[3];
  long k, nv = 0;
  char buf[256];
  switch (c) {
    case 'f': o->frame_set = 1; return dl_tool_parse_long(arg, &o->frame);
    case 'F':
      if (dl_tool_parse_range(arg, &a, &b) || a < 0 || a != floor(a) || b != floor(b)) return 1;
      o->fa = (long)a, o->fb = (long)b;
      return 0;
    case 'w': return dl_tool_parse_double(arg, &o->w) || !(o->w > 0);
    case 'y': return dl_tool_parse_double(arg, &o->dy) || !(o->dy > 0);
    case 'm': o->map = 1; return 0;
    case 'x': return dl_tool_parse_double(arg, &o->dx) || !(o->dx > 0);
    case 'r':
      o->ref = arg;
      return strcmp(arg, "cycle") && strcmp(arg, "previous") && dl_tool_parse_long(arg, &k);
    case 's': /* A:B:N */
      snprintf(buf, sizeof buf, "%s", arg);
      for (char *q = buf; *q; q++)
        if (*q == ':') *q = ',';
      if (dl_tool_parse_list(buf, v, 3, &nv) || nv != 3 || !(v[0] > 0) || !(v[1] > v[0]) || v[2] < 2 ||
          v[2] != floor(v[2]) || v[2] > 200)
        return 1;
      o->sa = v[0], o->sb = v[1], o->sn = (long)v[2];
      return 0;
    case 't': return dl_tool_parse_double(arg, &o->threshold) || !(o->threshold > 0);
    default: return 1;
  }
}

int main(int argc, char **argv) {
  struct opts o = {.plot = 1, .fb = -1, .w = 1.0, .threshold = 0.05};
  static const struct option lo[] = {{"frame", 1, 0, 'f'}, {"frames", 1, 0, 'F'}, {"width", 1, 0, 'w'},
                                     {"dy", 1, 0, 'y'}, {"map", 0, 0, 'm'}, {"dx", 1, 0, 'x'},
                                     {"ref", 1, 0, 'r'}, {"scan-width", 1, 0, 's'}, {"threshold", 1, 0, 't'},
                                     {0, 0, 0, 0}};
  const struct dl_tool_cli cli = {"dilato-cg", usage, lo, take, &o};
  int pr = dl_tool_parse(&cli, argc, argv, &o.out, &o.plot);
  if (pr >= 0) return pr;
  if (o.fb >= 0 && o.frame_set) {
    fprintf(stderr, "dilato-cg: --frame and --frames exclude each other\n");
    return DL_TOOL_USAGE;
  }
  if (argc - optind > 1) {
    fprintf(stderr, "dilato-cg: one series at a time (%d given)\n", argc - optind);
    return DL_TOOL_USAGE;
  }
  char dir[DL_TOOL_PATH_MAX];
  int st0 = dl_tool_start("dilato-cg", &argc, &argv, optind, o.out, dir, sizeof dir, usage);
  if (st0 != DL_TOOL_OK) return st0;
  if (argc - optind != 1) {
    fprintf(stderr, "dilato-cg: one series at a time (a sweep folder gave %d)\n", argc - optind);
    return DL_TOOL_USAGE;
  }
  return run(argv[optind], &o, dir);
}
