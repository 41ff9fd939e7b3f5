/* sweep_dir.c — the layout of a sweep folder (include/dilato/sweep.h, "Sweep folders"):
 * DIR/index.tsv, DIR/points/<name>/ (one run folder per point) and DIR/analysis/, and
 * the point protocol: the files a point's runners write about its attempts
 * (POINT/running, POINT/exit, the banners of POINT/run.log) and read back, with
 * POINT/status.txt, to say where it stands.
 *
 * The one place that knows them. The sweep writer (src/sweep.c), `dilato sweep` (expand,
 * local, plan, status, and `attempt`, which the Slurm script calls) and the analysis tools
 * (src/analysis/tool.c, which expand a sweep folder into its points' series and put their
 * output in DIR/analysis) all go through these functions. It is compiled into the series
 * library, not beside sweep.c in the simulation library: the analysis tools link only the
 * series library (docs/DESIGN-notes.md). */
#include "dilato/sweep.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dl_fs.h"
#include "sweep_dir.h"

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

/* ------------------------------------------------------------------ the point protocol */

enum dl_status dl__sweep_write_atomic(const char *path, const char *text, struct dl_error *err) {
  char tmp[DL__SWEEP_PATH_MAX + 32];
  snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid());
  FILE *f = fopen(tmp, "w");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot write: %s", tmp, strerror(errno));
  int bad = fputs(text, f) < 0;
  bad |= fflush(f) != 0;
  bad |= fsync(fileno(f)) != 0;
  bad |= fclose(f) != 0;
  if (bad || rename(tmp, path)) {
    int e = errno;
    unlink(tmp);
    return dl_error_set(err, DL_ERR_IO, "%s: write failed: %s", path, strerror(e));
  }
  return DL_OK;
}

void dl__sweep_dirname_abs(const char *path, char *buf, size_t size) {
  char d[DL__SWEEP_PATH_MAX];
  const char *sl = strrchr(path, '/');
  if (!sl) snprintf(d, sizeof d, ".");
  else if (sl == path) snprintf(d, sizeof d, "/");
  else snprintf(d, sizeof d, "%.*s", (int)(sl - path), path);
  char r[PATH_MAX];
  if (realpath(d, r)) snprintf(buf, size, "%s", r);
  else snprintf(buf, size, "%s", d);
}

static void dl__point_file(const char *pdir, const char *name, char *buf, size_t size) {
  snprintf(buf, size, "%s/%s", pdir, name);
}

/* The first line of a small file, without its newline; "" when missing. */
static void dl__first_line(const char *path, char *buf, size_t size) {
  buf[0] = 0;
  FILE *f = fopen(path, "r");
  if (!f) return;
  if (!fgets(buf, (int)size, f)) buf[0] = 0;
  fclose(f);
  buf[strcspn(buf, "\n")] = 0;
}

static void dl__attempt_text(const struct dl_sweep_attempt *a, char *buf, size_t size) {
  if (!strcmp(a->kind, "slurm"))
    snprintf(buf, size, "slurm %s %s %s %ld\n", a->job, a->task, a->host, a->start);
  else
    snprintf(buf, size, "local %ld %s %ld\n", a->pid, a->host, a->start);
}

enum dl_status dl_sweep_point_begin(const char *pdir, const struct dl_sweep_attempt *a, struct dl_error *err) {
  char path[DL__SWEEP_PATH_MAX + 16], text[512];
  dl__point_file(pdir, DL_SWEEP_RUNNING, path, sizeof path);
  dl__attempt_text(a, text, sizeof text);
  return dl__sweep_write_atomic(path, text, err);
}

enum dl_status dl_sweep_point_end(const char *pdir, const struct dl_sweep_attempt *a, int status,
                                  struct dl_error *err) {
  char path[DL__SWEEP_PATH_MAX + 16], text[160];
  if (!strcmp(a->kind, "slurm"))
    snprintf(text, sizeof text, "%d %ld slurm %s\n", status, (long)time(NULL), a->job);
  else
    snprintf(text, sizeof text, "%d %ld local\n", status, (long)time(NULL));
  dl__point_file(pdir, DL_SWEEP_EXIT, path, sizeof path);
  enum dl_status st = dl__sweep_write_atomic(path, text, err);
  dl__point_file(pdir, DL_SWEEP_RUNNING, path, sizeof path);
  unlink(path);
  return st;
}

void dl_sweep_point_withdraw(const char *pdir, const struct dl_sweep_attempt *a) {
  char path[DL__SWEEP_PATH_MAX + 16], mine[512], now[512];
  dl__point_file(pdir, DL_SWEEP_RUNNING, path, sizeof path);
  dl__attempt_text(a, mine, sizeof mine);
  mine[strcspn(mine, "\n")] = 0;
  dl__first_line(path, now, sizeof now);
  if (!strcmp(now, mine)) unlink(path);
}

enum dl_status dl_sweep_point_log(const char *pdir, const char *text, struct dl_error *err) {
  char path[DL__SWEEP_PATH_MAX + 16];
  dl__point_file(pdir, DL_SWEEP_LOG, path, sizeof path);
  FILE *f = fopen(path, "a");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot append: %s", path, strerror(errno));
  int bad = fprintf(f, "=== %s\n", text) < 0;
  bad |= fclose(f) != 0;
  return bad ? dl_error_set(err, DL_ERR_IO, "%s: write failed", path) : DL_OK;
}

int dl_sweep_point_read(const char *pdir, struct dl_sweep_record *r) {
  char path[DL__SWEEP_PATH_MAX + 16], line[600];
  memset(r, 0, sizeof *r);
  dl__point_file(pdir, DL_SWEEP_RUNNING, path, sizeof path);
  dl__first_line(path, line, sizeof line);
  struct dl_sweep_attempt *a = &r->attempt;
  if (sscanf(line, "local %ld %255s %ld", &a->pid, a->host, &a->start) >= 2) {
    snprintf(a->kind, sizeof a->kind, "local");
    r->running = 1;
  } else if (sscanf(line, "slurm %63s %63s %255s %ld", a->job, a->task, a->host, &a->start) >= 3) {
    snprintf(a->kind, sizeof a->kind, "slurm");
    r->running = 1;
  } else if (line[0]) { /* a record of another form: someone runs it, who is not said */
    snprintf(a->kind, sizeof a->kind, "?");
    r->running = 1;
  }
  dl__point_file(pdir, DL_SWEEP_EXIT, path, sizeof path);
  dl__first_line(path, line, sizeof line);
  char where[8] = "";
  int n = sscanf(line, "%d %ld %7s %63s", &r->status, &r->end, where, r->job);
  if (n >= 1) {
    r->ended = 1;
    snprintf(r->where, sizeof r->where, "%s", where);
  } else {
    r->status = 0;
  }
  return 0;
}

int dl_sweep_point_progress(const char *pdir, struct dl_sweep_progress *p) {
  char path[DL__SWEEP_PATH_MAX + 16], line[1024];
  memset(p, 0, sizeof *p);
  dl__point_file(pdir, "status.txt", path, sizeof path);
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  while (fgets(line, sizeof line, f)) {
    char key[32], val[256];
    if (line[0] == '#' || sscanf(line, "%31s = %255s", key, val) != 2) continue;
    if (!strcmp(key, "stage")) snprintf(p->stage, sizeof p->stage, "%.15s", val);
    else if (!strcmp(key, "cycle")) p->cycle = strtol(val, NULL, 10);
    else if (!strcmp(key, "cycles")) p->cycles = strtol(val, NULL, 10);
    else if (!strcmp(key, "phase")) p->phase = strtod(val, NULL);
    else if (!strcmp(key, "grains")) p->grains = strtol(val, NULL, 10);
    else if (!strcmp(key, "grains_total")) p->grains_total = strtol(val, NULL, 10);
    else if (!strcmp(key, "rate")) p->rate = strtod(val, NULL);
    else if (!strcmp(key, "updated")) p->updated = strtod(val, NULL);
  }
  fclose(f);
  return p->stage[0] != 0;
}
