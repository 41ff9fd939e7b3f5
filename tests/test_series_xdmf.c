/* test_series_xdmf.c — the XDMF sidecar that lets ParaView open a snapshot series.
 *
 * The sidecar must be well-formed XML (checked by tests/series/xml_check.h, and by
 * `xmllint --noout` when it is installed), hold one grid per frame with the frame's
 * time, and every HDF5 data item it names must exist with exactly the dimensions it
 * states; the geometry's selection ("file:/path|start:stride:count:dataspace", the form
 * ParaView's default Xdmf3 reader reads) must pick frame k of position/value. It is rewritten at flush,
 * close and reopen, so after a resume it names the kept frames only. */
#include <hdf5.h>
#include <stdlib.h>

#include "dl_test.h"
#include "series/fixture.h"
#include "series/xml_check.h"

struct walk {
  hid_t file;             /* the .h5 the sidecar points at   */
  const char *h5base;     /* expected file part ("x.h5")     */
  long grids, times_ok, topo_ok, hdf_items, hdf_ok, slabs, slab_ok;
  long frame;             /* frame of the current grid       */
  double want_time[16];
};

static int parse_dims(const char *s, hsize_t *d) {
  int n = 0;
  char *end;
  while (n < 4) {
    unsigned long long v = strtoull(s, &end, 10);
    if (end == s) break;
    d[n++] = v;
    s = end;
  }
  return n;
}

static void on_element(const char *name, const struct xml_attr *a, int na, const char *text,
                       void *user) {
  struct walk *w = user;
  if (!strcmp(name, "Grid") && xml_attr_get(a, na, "GridType") &&
      !strcmp(xml_attr_get(a, na, "GridType"), "Uniform")) {
    w->frame = w->grids++;
  } else if (!strcmp(name, "Time")) {
    const char *v = xml_attr_get(a, na, "Value");
    if (v && w->frame < 16 && strtod(v, NULL) == w->want_time[w->frame]) w->times_ok++;
  } else if (!strcmp(name, "Topology")) {
    const char *t = xml_attr_get(a, na, "TopologyType"), *ne = xml_attr_get(a, na, "NumberOfElements");
    if (t && ne && !strcmp(t, "Polyvertex") && atol(ne) == FX_N) w->topo_ok++;
  } else if (!strcmp(name, "DataItem")) {
    const char *dims = xml_attr_get(a, na, "Dimensions"), *fmt = xml_attr_get(a, na, "Format");
    if (fmt && !strcmp(fmt, "HDF")) {
      /* "file.h5:/path" — dims must match the dataset. */
      w->hdf_items++;
      char buf[512];
      snprintf(buf, sizeof buf, "%s", text);
      char *colon = strchr(buf, ':');
      if (!colon) return;
      *colon = '\0';
      /* text holds the escaped form; the file name must be the series's own. */
      if (strcmp(buf, w->h5base) != 0) return;
      /* a selection "|start:stride:count:dataspace" (Xdmf3's form, which ParaView's
       * default reader reads; a HyperSlab item crashed it) must pick frame k of
       * position/value, all grains, x and y: start k 0 0, stride 1 1 1, count 1 N 2 = the
       * item's Dimensions N 2, dataspace = the dataset's shape */
      char *bar = strchr(colon + 1, '|');
      hsize_t want[4], got[4];
      int nw = parse_dims(dims ? dims : "", want);
      if (bar) {
        *bar = '\0';
        w->slabs++;
        hsize_t st[4], sd[4], ct[4];
        char *p1 = strchr(bar + 1, ':'), *p2 = p1 ? strchr(p1 + 1, ':') : NULL;
        char *p3 = p2 ? strchr(p2 + 1, ':') : NULL;
        if (!p3) return;
        *p1 = *p2 = *p3 = '\0';
        int ns = parse_dims(bar + 1, st), nd = parse_dims(p1 + 1, sd), nc = parse_dims(p2 + 1, ct);
        int item_ok = nw == 2 && want[0] == FX_N && want[1] == 2; /* Dimensions "N 2" */
        int nspace = parse_dims(p3 + 1, want);
        if (item_ok && ns == 3 && nd == 3 && nc == 3 && nspace == 3 && (long)st[0] == w->frame &&
            st[1] == 0 && st[2] == 0 && sd[0] == 1 && sd[1] == 1 && sd[2] == 1 && ct[0] == 1 &&
            ct[1] == FX_N && ct[2] == 2 && want[1] == FX_N && want[2] == 2 &&
            !strcmp(colon + 1, "/particles/grains/position/value"))
          w->slab_ok++;
        nw = nspace;
      }
      hid_t d = H5Dopen2(w->file, colon + 1, H5P_DEFAULT);
      if (d < 0) return;
      hid_t sp = H5Dget_space(d);
      int ng = H5Sget_simple_extent_ndims(sp);
      H5Sget_simple_extent_dims(sp, got, NULL);
      if (ng == nw && memcmp(got, want, sizeof(hsize_t) * (size_t)ng) == 0) w->hdf_ok++;
      H5Sclose(sp);
      H5Dclose(d);
    }
  }
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  rewind(f);
  char *buf = malloc((size_t)n + 1);
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    free(buf);
    buf = NULL;
  }
  if (buf) buf[n] = '\0';
  fclose(f);
  return buf;
}

/* Check the sidecar of h5 (escaped base name h5esc) describes nframes frames. */
static void check_sidecar(const char *h5, const char *xdmf, const char *h5esc, long nframes,
                          int resumed_from) {
  char *doc = slurp(xdmf);
  DL_CHECK_MSG(doc != NULL, "%s missing", xdmf);
  if (!doc) return;
  struct walk w;
  memset(&w, 0, sizeof w);
  w.file = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
  w.h5base = h5esc;
  w.frame = -1;
  for (long f = 0; f < nframes && f < 16; f++) {
    struct fx_frame x;
    fx_frame(&x, f, resumed_from >= 0 && f >= resumed_from, 0);
    w.want_time[f] = x.time;
  }
  char why[256];
  int rc = xml_walk(doc, on_element, &w, why, sizeof why);
  DL_CHECK_MSG(rc == 0, "%s is not well-formed XML: %s", xdmf, why);
  DL_CHECK_MSG(w.grids == nframes, "%ld grids, %ld frames", w.grids, nframes);
  DL_CHECK(w.times_ok == nframes);
  DL_CHECK(w.topo_ok == nframes);
  DL_CHECK(w.slabs == nframes && w.slab_ok == nframes);
  DL_CHECK_MSG(w.hdf_items == 3 * nframes && w.hdf_ok == w.hdf_items,
               "%ld HDF items, %ld match their datasets", w.hdf_items, w.hdf_ok);
  H5Fclose(w.file);
  free(doc);

  if (system("command -v xmllint >/dev/null 2>&1") == 0) {
    char cmd[600];
    snprintf(cmd, sizeof cmd, "xmllint --noout '%s'", xdmf);
    DL_CHECK_MSG(system(cmd) == 0, "xmllint rejects %s", xdmf);
  } else {
    printf("note: xmllint not installed; checked with the built-in XML checker only\n");
  }
}

int main(void) {
  const char *h5 = "series_xdmf_a&b.h5", *xdmf = "series_xdmf_a&b.xdmf";
  const char *esc = "series_xdmf_a&amp;b.h5";
  struct dl_error err = {0};
  fx_remove(h5);
  DL_CHECK_MSG(fx_write(h5, 7, 0, 1, &err) == DL_OK, "%s", err.msg);
  check_sidecar(h5, xdmf, esc, 7, -1);
  DL_CHECK(access("series_xdmf_a&b.xdmf.tmp", F_OK) != 0);

  /* After a resume the sidecar names the kept frames, then grows at flush. */
  struct dl_series_writer *w = NULL;
  DL_CHECK_MSG(dl_series_reopen(h5, 4, &w, &err) == DL_OK, "%s", err.msg);
  if (w) {
    check_sidecar(h5, xdmf, esc, 4, -1);
    struct fx_frame x;
    fx_frame(&x, 4, 1, 1);
    DL_CHECK(dl_series_append(w, x.step, x.time, &x.pos[0][0], NULL, &x.obs, &err) == DL_OK);
    DL_CHECK(dl_series_flush(w, &err) == DL_OK);
    check_sidecar(h5, xdmf, esc, 5, 4);
    DL_CHECK(dl_series_close(w, &err) == DL_OK);
  }
  /* A file name without .h5 gets ".xdmf" appended. */
  fx_remove("series_xdmf_plain.h5");
  unlink("series_xdmf_plain.series");
  unlink("series_xdmf_plain.series.xdmf");
  DL_CHECK(fx_write("series_xdmf_plain.series", 2, 0, 0, &err) == DL_OK);
  check_sidecar("series_xdmf_plain.series", "series_xdmf_plain.series.xdmf",
                "series_xdmf_plain.series", 2, -1);
  DL_TEST_MAIN_END();
}
