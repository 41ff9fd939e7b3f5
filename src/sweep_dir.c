/* sweep_dir.c — the layout of a sweep folder (include/dilato/sweep.h, "Sweep folders"):
 * DIR/index.tsv, DIR/points/<name>/ (one run folder per point) and DIR/analysis/.
 *
 * The one place that knows it. The sweep writer (src/sweep.c), `dilato sweep` and the
 * analysis tools (src/analysis/tool.c, which expand a sweep folder into its points'
 * series and put their output in DIR/analysis) all go through these functions. It is
 * compiled into the series library, not beside sweep.c in the simulation library:
 * the analysis tools link only the series library (docs/DESIGN-notes.md). */
#include "dilato/sweep.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dl_fs.h"

#define DL__SWEEP_PATH_MAX 4096

static char *dl__strdup(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

int dl_sweep_point_dir(const char *dir, const char *name, char *buf, size_t size) {
  int n = snprintf(buf, size, "%s/" DL_SWEEP_POINTS "/%s", dir, name);
  return n >= 0 && (size_t)n < size ? 0 : -1;
}

int dl_sweep_is_folder(const char *path) {
  struct stat sb;
  char ix[DL__SWEEP_PATH_MAX];
  if (stat(path, &sb) != 0 || !S_ISDIR(sb.st_mode)) return 0;
  if (snprintf(ix, sizeof ix, "%s/" DL_SWEEP_INDEX, path) >= (int)sizeof ix) return 0;
  return stat(ix, &sb) == 0;
}

int dl_sweep_point_of(const char *path, const char **name, size_t *name_len, size_t *dir_len) {
  static const char tail[] = "/series.h5";
  static const char mid[] = "/" DL_SWEEP_POINTS "/";
  const size_t L = strlen(path), T = sizeof tail - 1, M = sizeof mid - 1;
  if (L <= T || strcmp(path + L - T, tail)) return 0;
  const char *end = path + L - T, *s = end;
  while (s > path && s[-1] != '/') s--;
  if (s == end) return 0;
  if ((size_t)(s - path) == M - 1 && !strncmp(path, mid + 1, M - 1)) {
    *dir_len = 0;
  } else if ((size_t)(s - path) > M && !strncmp(s - M, mid, M)) {
    *dir_len = (size_t)(s - M - path);
  } else {
    return 0;
  }
  *name = s;
  *name_len = (size_t)(end - s);
  return 1;
}

void dl_sweep_index_free(struct dl_sweep_index *ix) {
  if (!ix) return;
  for (int k = 0; k < ix->nkeys && ix->keys; k++) free(ix->keys[k]);
  for (long p = 0; p < ix->npoints; p++) {
    if (ix->names) free(ix->names[p]);
    if (ix->folders) free(ix->folders[p]);
    for (int k = 0; ix->values && ix->values[p] && k < ix->nkeys; k++) free(ix->values[p][k]);
    if (ix->values) free(ix->values[p]);
  }
  free(ix->keys);
  free(ix->names);
  free(ix->folders);
  free(ix->values);
  memset(ix, 0, sizeof *ix);
}

/* Split line at tabs into at most max fields (strdup'ed); returns the count. */
static int dl__split(char *line, char **f, int max) {
  int n = 0;
  char *s = line;
  for (;;) {
    char *t = strchr(s, '\t');
    if (t) *t = 0;
    if (n < max) f[n] = s;
    n++;
    if (!t) break;
    s = t + 1;
  }
  return n;
}

enum dl_status dl_sweep_index_read(const char *dir, struct dl_sweep_index *ix, struct dl_error *err) {
  memset(ix, 0, sizeof *ix);
  char path[DL__SWEEP_PATH_MAX + 16];
  snprintf(path, sizeof path, "%s/" DL_SWEEP_INDEX, dir);
  if (access(path, F_OK))
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s: not a sweep folder (no index.tsv)", dir);
  char *text = NULL;
  enum dl_status st = dl__read_file(path, &text, err);
  if (st) return st;
  char *save = NULL;
  char *line = strtok_r(text, "\n", &save);
  char *f[260];
  int nf = line ? dl__split(line, f, 260) : 0;
  if (nf < 2 || nf > 258 || strcmp(f[0], "point") || strcmp(f[1], "folder")) {
    free(text);
    return dl_error_set(err, DL_ERR_CORRUPT, "%s:1: header must start with point<TAB>folder", path);
  }
  ix->nkeys = nf - 2;
  ix->keys = calloc((size_t)(ix->nkeys + 1), sizeof *ix->keys);
  for (int k = 0; ix->keys && k < ix->nkeys; k++) ix->keys[k] = dl__strdup(f[k + 2]);
  long cap = 0, lineno = 1;
  while ((line = strtok_r(NULL, "\n", &save))) {
    lineno++;
    if (!line[0]) continue;
    if (dl__split(line, f, 260) != nf) {
      st = dl_error_set(err, DL_ERR_CORRUPT, "%s:%ld: expected %d columns", path, lineno, nf);
      break;
    }
    if (ix->npoints == cap) {
      cap = cap ? 2 * cap : 16;
      char **a = realloc(ix->names, (size_t)cap * sizeof *a);
      if (a) ix->names = a;
      char **b = realloc(ix->folders, (size_t)cap * sizeof *b);
      if (b) ix->folders = b;
      char ***c = realloc(ix->values, (size_t)cap * sizeof *c);
      if (c) ix->values = c;
      if (!a || !b || !c) {
        st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
        break;
      }
    }
    long p = ix->npoints++;
    ix->names[p] = dl__strdup(f[0]);
    ix->folders[p] = dl__strdup(f[1]);
    ix->values[p] = calloc((size_t)(ix->nkeys + 1), sizeof **ix->values);
    for (int k = 0; ix->values[p] && k < ix->nkeys; k++) ix->values[p][k] = dl__strdup(f[k + 2]);
  }
  free(text);
  if (st) dl_sweep_index_free(ix);
  return st;
}
