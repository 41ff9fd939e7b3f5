/* sweep_plan.c — plans (include/dilato/sweep.h, "Plans"): the plan file, read and checked
 * before anything runs, and the pinned build a plan runs with (BUILD/PIN).
 *
 * A plan is an ordered list of sweep entries. An entry names a sweep file, the folder its
 * points run in, the entries it waits for (`after`) and, optionally, the subset of its
 * points it runs and in which order (so one sweep can be split into entries of different
 * priority, as a campaign takes the depositions it needs first). Everything that can be
 * checked without running is checked here, with the plan file, line and field in the
 * message: keys, types, ranges, the sweep files' presence, names, folders shared by two
 * entries, and the dependency graph (no unknown name, no cycle). What needs the expanded
 * points — which point a branch starts from — is resolved by the scheduler
 * (tools/dilato/cmd_sweep.c) after `sweep expand`.
 *
 * The pin: a plan names a build folder of its own (`build`, beside the plan) holding
 * copies of the programs, and BUILD/PIN records their sizes, CRC-32 (zlib) and the
 * `--version` line. CRC-32 catches a rebuilt or overwritten program, not a deliberate
 * forgery; the system's shared libraries (HDF5, GSL, libconfig) are not part of it. */
#include "dilato/sweep.h"

#include <errno.h>
#include <libconfig.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "dl_fs.h"
#include "sweep_dir.h"

static char *dl__dup(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* ------------------------------------------------------------------ the plan file */

void dl_sweep_plan_free(struct dl_sweep_plan *pl) {
  if (!pl) return;
  for (int e = 0; e < pl->nentries && pl->entries; e++) {
    struct dl_sweep_plan_entry *E = &pl->entries[e];
    free(E->name);
    free(E->sweep);
    free(E->out);
    free(E->after);
    for (int k = 0; k < E->npoints && E->points; k++) free(E->points[k]);
    free(E->points);
  }
  free(pl->entries);
  free(pl->path);
  free(pl->dir);
  free(pl->build);
  memset(pl, 0, sizeof *pl);
}

/* An integer setting in [lo, hi]. */
static enum dl_status dl__plan_int(const char *file, const config_setting_t *m, const char *what, int lo,
                                   int hi, int *out, struct dl_error *err) {
  int t = config_setting_type(m);
  long long v = t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64 ? config_setting_get_int64(m) : LLONG_MIN;
  if (v < lo || v > hi)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be an integer in [%d, %d]", file,
                        config_setting_source_line(m), what, lo, hi);
  *out = (int)v;
  return DL_OK;
}

/* A non-empty string setting. */
static enum dl_status dl__plan_str(const char *file, const config_setting_t *m, const char *what,
                                   const char *hint, const char **out, struct dl_error *err) {
  if (config_setting_type(m) != CONFIG_TYPE_STRING || !config_setting_get_string(m)[0])
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be %s", file, config_setting_source_line(m),
                        what, hint);
  *out = config_setting_get_string(m);
  return DL_OK;
}

/* A list of non-empty strings, each once. */
static enum dl_status dl__plan_names(const char *file, const config_setting_t *m, const char *what,
                                     char ***out, int *n, struct dl_error *err) {
  int line = config_setting_source_line(m);
  if (!config_setting_is_aggregate(m) || config_setting_is_group(m))
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be a list of names [\"a\", \"b\"]", file, line, what);
  int len = config_setting_length(m);
  *out = calloc((size_t)len + 1, sizeof **out);
  if (!*out) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  for (int k = 0; k < len; k++) {
    const config_setting_t *x = config_setting_get_elem(m, (unsigned)k);
    if (config_setting_type(x) != CONFIG_TYPE_STRING || !config_setting_get_string(x)[0])
      return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s[%d]: must be a name in quotes", file, line, what, k);
    const char *s = config_setting_get_string(x);
    for (int j = 0; j < *n; j++)
      if (!strcmp((*out)[j], s))
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: \"%s\" is listed twice", file, line, what, s);
    if (!((*out)[(*n)++] = dl__dup(s))) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  }
  return DL_OK;
}

/* `out` stays inside the folder the plan runs in: relative, no ".." component. */
static int dl__plan_out_ok(const char *out) {
  if (out[0] == '/') return 0;
  for (const char *p = out; *p;) {
    const char *q = strchr(p, '/');
    size_t L = q ? (size_t)(q - p) : strlen(p);
    if (L == 2 && !strncmp(p, "..", 2)) return 0;
    if (!q) break;
    p = q + 1;
  }
  return 1;
}

static enum dl_status dl__plan_entry(struct dl_sweep_plan *pl, const config_setting_t *g, int idx,
                                     char **after_names[], int after_n[], int after_line[],
                                     struct dl_error *err) {
  const char *file = pl->path;
  struct dl_sweep_plan_entry *E = &pl->entries[idx];
  E->line = config_setting_source_line(g);
  char what[96];
  if (!config_setting_is_group(g))
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d]: must be a group { sweep = \"...\"; ... }",
                        file, E->line, idx);
  const char *name = NULL, *sweep = NULL, *out = NULL;
  enum dl_status st;
  for (int k = 0; k < config_setting_length(g); k++) {
    const config_setting_t *m = config_setting_get_elem(g, (unsigned)k);
    const char *nm = config_setting_name(m);
    snprintf(what, sizeof what, "sweeps[%d].%s", idx, nm);
    if (!strcmp(nm, "name")) st = dl__plan_str(file, m, what, "a name in quotes", &name, err);
    else if (!strcmp(nm, "sweep")) st = dl__plan_str(file, m, what, "the path of a sweep file", &sweep, err);
    else if (!strcmp(nm, "out")) st = dl__plan_str(file, m, what, "a folder in quotes", &out, err);
    else if (!strcmp(nm, "jobs")) st = dl__plan_int(file, m, what, 1, 4096, &E->jobs, err);
    else if (!strcmp(nm, "threads")) st = dl__plan_int(file, m, what, 1, 1024, &E->threads, err);
    else if (!strcmp(nm, "nice")) st = dl__plan_int(file, m, what, 0, 19, &E->nice, err);
    else if (!strcmp(nm, "after")) {
      after_line[idx] = config_setting_source_line(m);
      st = dl__plan_names(file, m, what, &after_names[idx], &after_n[idx], err);
    } else if (!strcmp(nm, "points")) {
      E->points_line = config_setting_source_line(m);
      st = dl__plan_names(file, m, what, &E->points, &E->npoints, err);
      if (!st && E->npoints == 0)
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: an empty list runs nothing (leave `points` out "
                          "to run every point)", file, E->points_line, what);
    } else
      st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: unknown key (a plan entry has sweep, and optionally "
                        "name, out, after, points, jobs, threads, nice)", file,
                        config_setting_source_line(m), what);
    if (st) return st;
  }
  if (!sweep)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d]: sweep = \"FILE.sweep\"; is missing", file,
                        E->line, idx);
  char path[2 * PATH_MAX + 2];
  if (sweep[0] == '/') snprintf(path, sizeof path, "%s", sweep);
  else snprintf(path, sizeof path, "%s/%s", pl->dir, sweep);
  int sline = config_setting_source_line(config_setting_get_member(g, "sweep"));
  struct stat sb;
  if (stat(path, &sb) != 0 || access(path, R_OK) != 0)
    return dl_error_set(err, DL_ERR_NOTFOUND, "%s:%d: sweeps[%d].sweep = \"%s\": cannot read %s: %s", file,
                        sline, idx, sweep, path, strerror(errno));
  if (!S_ISREG(sb.st_mode))
    return dl_error_set(err, DL_ERR_ARG, "%s:%d: sweeps[%d].sweep = \"%s\": %s is not a file", file, sline,
                        idx, sweep, path);
  char real[PATH_MAX];
  if (!(E->sweep = dl__dup(realpath(path, real) ? real : path))) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  /* STEM: the sweep file's name without its extension */
  const char *base = strrchr(E->sweep, '/');
  base = base ? base + 1 : E->sweep;
  char stem[256];
  snprintf(stem, sizeof stem, "%s", base);
  char *dot = strrchr(stem, '.');
  if (dot && dot != stem) *dot = 0;
  E->name = dl__dup(name ? name : stem);
  char dflt[300];
  snprintf(dflt, sizeof dflt, "runs/%s", stem);
  E->out = dl__dup(out ? out : dflt);
  if (!E->name || !E->out) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  if (!dl__plan_out_ok(E->out))
    return dl_error_set(err, DL_ERR_ARG, "%s:%d: sweeps[%d].out = \"%s\": must be a folder inside the plan's "
                        "run folder (relative, without \"..\")", file,
                        config_setting_source_line(config_setting_get_member(g, "out")), idx, E->out);
  return DL_OK;
}

/* Depth-first search for a cycle through `after`; on finding one, path holds it. */
static int dl__plan_cycle(const struct dl_sweep_plan *pl, int e, int *mark, int *stack, int depth,
                          int *cyc, int *ncyc) {
  mark[e] = 1; /* on the stack */
  stack[depth] = e;
  const struct dl_sweep_plan_entry *E = &pl->entries[e];
  for (int k = 0; k < E->nafter; k++) {
    int d = E->after[k];
    if (mark[d] == 1) { /* back edge: the cycle is stack[from d .. depth], then d */
      int from = 0;
      while (stack[from] != d) from++;
      *ncyc = 0;
      for (int j = from; j <= depth; j++) cyc[(*ncyc)++] = stack[j];
      cyc[(*ncyc)++] = d;
      return 1;
    }
    if (mark[d] == 0 && dl__plan_cycle(pl, d, mark, stack, depth + 1, cyc, ncyc)) return 1;
  }
  mark[e] = 2;
  return 0;
}

enum dl_status dl_sweep_plan_load(const char *path, struct dl_sweep_plan *pl, struct dl_error *err) {
  memset(pl, 0, sizeof *pl);
  if (!path) return dl_error_set(err, DL_ERR_ARG, "no plan file");
  config_t cfg;
  config_init(&cfg);
  char *text = NULL, ***after_names = NULL;
  int *after_n = NULL, *after_line = NULL, *mark = NULL, *stack = NULL, *cyc = NULL, n = 0;
  enum dl_status st = DL_OK;
  pl->path = dl__dup(path);
  pl->jobs = 1;
  pl->threads = 1;
  char d[PATH_MAX];
  dl__sweep_dirname_abs(path, d, sizeof d);
  pl->dir = dl__dup(d);
  if (!pl->path || !pl->dir) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  if ((st = dl__read_file(path, &text, err))) goto fail;
  if (config_read_string(&cfg, text) != CONFIG_TRUE) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s", path, config_error_line(&cfg), config_error_text(&cfg));
    goto fail;
  }
  config_setting_t *root = config_root_setting(&cfg), *sweeps = NULL;
  const char *build = NULL;
  for (int k = 0; k < config_setting_length(root); k++) {
    config_setting_t *m = config_setting_get_elem(root, (unsigned)k);
    const char *nm = config_setting_name(m);
    if (!strcmp(nm, "build")) {
      st = dl__plan_str(path, m, "build", "the folder of the pinned build (dilato sweep plan pin)", &build, err);
      pl->build_line = config_setting_source_line(m);
    } else if (!strcmp(nm, "jobs")) st = dl__plan_int(path, m, "jobs", 1, 4096, &pl->jobs, err);
    else if (!strcmp(nm, "threads")) st = dl__plan_int(path, m, "threads", 1, 1024, &pl->threads, err);
    else if (!strcmp(nm, "nice")) st = dl__plan_int(path, m, "nice", 0, 19, &pl->nice, err);
    else if (!strcmp(nm, "sweeps")) sweeps = m;
    else
      st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: unknown key (a plan has sweeps, build, jobs, threads, nice)",
                        path, config_setting_source_line(m), nm);
    if (st) goto fail;
  }
  if (build) {
    char b[2 * PATH_MAX + 2];
    if (build[0] == '/') snprintf(b, sizeof b, "%s", build);
    else snprintf(b, sizeof b, "%s/%s", pl->dir, build);
    if (!(pl->build = dl__dup(b))) {
      st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      goto fail;
    }
  }
  if (!sweeps || !config_setting_is_list(sweeps) || config_setting_length(sweeps) < 1) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps = ( { sweep = \"...\"; }, ... ); is missing or empty",
                      path, sweeps ? config_setting_source_line(sweeps) : 1);
    goto fail;
  }
  n = config_setting_length(sweeps);
  pl->entries = calloc((size_t)n, sizeof *pl->entries);
  after_names = calloc((size_t)n, sizeof *after_names);
  after_n = calloc((size_t)n, sizeof *after_n);
  after_line = calloc((size_t)n, sizeof *after_line);
  mark = calloc((size_t)n, sizeof *mark);
  stack = calloc((size_t)n + 1, sizeof *stack);
  cyc = calloc((size_t)n + 2, sizeof *cyc);
  if (!pl->entries || !after_names || !after_n || !after_line || !mark || !stack || !cyc) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  for (int e = 0; e < n; e++) {
    pl->nentries = e + 1;
    if ((st = dl__plan_entry(pl, config_setting_get_elem(sweeps, (unsigned)e), e, after_names, after_n,
                             after_line, err)))
      goto fail;
  }
  for (int e = 0; e < n; e++) {
    struct dl_sweep_plan_entry *E = &pl->entries[e];
    if (!E->threads) E->threads = pl->threads;
    if (!config_setting_get_member(config_setting_get_elem(sweeps, (unsigned)e), "nice")) E->nice = pl->nice;
    for (int j = 0; j < e; j++) {
      const struct dl_sweep_plan_entry *J = &pl->entries[j];
      if (!strcmp(J->name, E->name)) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].name: \"%s\" is already the name of sweeps[%d] "
                          "(line %d): give each entry its own name", path, E->line, e, E->name, j, J->line);
        goto fail;
      }
      if (strcmp(J->out, E->out)) continue;
      if (strcmp(J->sweep, E->sweep)) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].out: \"%s\" is also the folder of sweeps[%d] "
                          "(%s), with another sweep file (%s)", path, E->line, e, E->out, j, J->name, J->sweep);
        goto fail;
      }
      if (!J->npoints || !E->npoints) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d]: \"%s\" is also the folder of sweeps[%d] (%s): "
                          "entries that share a sweep need a `points` list each, with no point in two",
                          path, E->line, e, E->out, j, J->name);
        goto fail;
      }
      for (int a = 0; a < E->npoints; a++)
        for (int b = 0; b < J->npoints; b++)
          if (!strcmp(E->points[a], J->points[b])) {
            st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].points: %s of %s is also run by sweeps[%d] (%s)",
                              path, E->points_line, e, E->points[a], E->out, j, J->name);
            goto fail;
          }
    }
  }
  for (int e = 0; e < n; e++) { /* after: names to indices */
    struct dl_sweep_plan_entry *E = &pl->entries[e];
    E->after = calloc((size_t)after_n[e] + 1, sizeof *E->after);
    if (!E->after) {
      st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      goto fail;
    }
    for (int k = 0; k < after_n[e]; k++) {
      int j = 0;
      while (j < n && strcmp(pl->entries[j].name, after_names[e][k])) j++;
      if (j == n) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].after: \"%s\" is not the name of an entry of "
                          "the plan", path, after_line[e], e, after_names[e][k]);
        goto fail;
      }
      if (j == e) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].after: \"%s\" waits for itself", path,
                          after_line[e], e, E->name);
        goto fail;
      }
      E->after[E->nafter++] = j;
    }
  }
  for (int e = 0; e < n; e++) {
    int ncyc = 0;
    if (mark[e] || !dl__plan_cycle(pl, e, mark, stack, 0, cyc, &ncyc)) continue;
    char chain[1024] = "";
    for (int k = 0; k < ncyc; k++) {
      size_t L = strlen(chain);
      snprintf(chain + L, sizeof chain - L, "%s%s", k ? " -> " : "", pl->entries[cyc[k]].name);
    }
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: sweeps[%d].after: a dependency cycle: %s (each waits for "
                      "the next)", path, after_line[cyc[0]], cyc[0], chain);
    goto fail;
  }
  goto done;
fail:
  dl_sweep_plan_free(pl);
done:
  for (int e = 0; after_names && e < n; e++) {
    for (int k = 0; after_names[e] && k < after_n[e]; k++) free(after_names[e][k]);
    free(after_names[e]);
  }
  free(after_names);
  free(after_n);
  free(after_line);
  free(mark);
  free(stack);
  free(cyc);
  free(text);
  config_destroy(&cfg);
  return st;
}

/* ------------------------------------------------------------------ the pinned build */

/* Size and CRC-32 of a file; -1 when it cannot be read. */
static int dl__file_crc(const char *path, long long *size, unsigned long *crc) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  unsigned char *buf = malloc(1 << 20);
  if (!buf) {
    fclose(f);
    return -1;
  }
  uLong c = crc32(0L, Z_NULL, 0);
  long long total = 0;
  size_t n;
  while ((n = fread(buf, 1, 1 << 20, f)) > 0) {
    c = crc32(c, buf, (uInt)n);
    total += (long long)n;
  }
  int bad = ferror(f);
  fclose(f);
  free(buf);
  if (bad) return -1;
  *size = total;
  *crc = (unsigned long)c;
  return 0;
}

static int dl__pin_text(const struct dl_sweep_pin *pin, char *buf, size_t size) {
  int n = snprintf(buf, size,
                   "# dilato pinned build: the programs a plan runs with, as `dilato sweep plan pin` copied\n"
                   "# them (docs/sweep.md, \"Plans\"); every plan run checks the files against these lines\n"
                   "version = %s\ncommit = %s\npinned = %s\nfrom = %s\n",
                   pin->version, pin->commit, pin->pinned, pin->from);
  for (int k = 0; k < pin->nfiles && n > 0 && (size_t)n < size; k++)
    n += snprintf(buf + n, size - (size_t)n, "file = %s %lld %08lx\n", pin->file[k], pin->size[k], pin->crc[k]);
  return n;
}

enum dl_status dl_sweep_pin_write(const char *path, const struct dl_sweep_pin *pin, struct dl_error *err) {
  char text[4096];
  int n = dl__pin_text(pin, text, sizeof text);
  if (n < 0 || (size_t)n >= sizeof text) return dl_error_set(err, DL_ERR_ARG, "%s: pin record too long", path);
  return dl__sweep_write_atomic(path, text, err);
}

enum dl_status dl_sweep_pin_read(const char *path, struct dl_sweep_pin *pin, struct dl_error *err) {
  memset(pin, 0, sizeof *pin);
  char file[PATH_MAX + 16];
  struct stat sb;
  if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) snprintf(file, sizeof file, "%s/" DL_SWEEP_PIN, path);
  else snprintf(file, sizeof file, "%s", path);
  FILE *f = fopen(file, "r");
  if (!f) return dl_error_set(err, DL_ERR_NOTFOUND, "%s: cannot read: %s", file, strerror(errno));
  char line[2048];
  int lineno = 0;
  enum dl_status st = DL_OK;
  while (!st && fgets(line, sizeof line, f)) {
    lineno++;
    line[strcspn(line, "\n")] = 0;
    if (!line[0] || line[0] == '#') continue;
    char *eq = strstr(line, " = ");
    if (!eq) {
      st = dl_error_set(err, DL_ERR_CORRUPT, "%s:%d: not a `key = value` line", file, lineno);
      break;
    }
    *eq = 0;
    const char *key = line, *val = eq + 3;
    if (!strcmp(key, "version")) snprintf(pin->version, sizeof pin->version, "%s", val);
    else if (!strcmp(key, "commit")) snprintf(pin->commit, sizeof pin->commit, "%s", val);
    else if (!strcmp(key, "pinned")) snprintf(pin->pinned, sizeof pin->pinned, "%s", val);
    else if (!strcmp(key, "from")) snprintf(pin->from, sizeof pin->from, "%s", val);
    else if (!strcmp(key, "file")) {
      int k = pin->nfiles;
      if (k == DL_SWEEP_PIN_FILES ||
          sscanf(val, "%31s %lld %lx", pin->file[k], &pin->size[k], &pin->crc[k]) != 3) {
        st = dl_error_set(err, DL_ERR_CORRUPT, "%s:%d: file = NAME BYTES CRC32 expected", file, lineno);
        break;
      }
      pin->nfiles++;
    }
  }
  fclose(f);
  if (!st && (!pin->version[0] || !pin->nfiles))
    st = dl_error_set(err, DL_ERR_CORRUPT, "%s: not a pin record (no version or no file line)", file);
  return st;
}

enum dl_status dl_sweep_pin_check(const char *build, const struct dl_sweep_pin *pin, struct dl_error *err) {
  for (int k = 0; k < pin->nfiles; k++) {
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", build, pin->file[k]);
    long long size = 0;
    unsigned long crc = 0;
    if (dl__file_crc(path, &size, &crc) != 0)
      return dl_error_set(err, DL_ERR_MISMATCH, "%s: cannot read: %s: the pinned build is incomplete", path,
                          strerror(errno));
    if (size != pin->size[k] || crc != pin->crc[k])
      return dl_error_set(err, DL_ERR_MISMATCH, "%s: %lld bytes, CRC-32 %08lx, but %s/" DL_SWEEP_PIN " records "
                          "%lld bytes, %08lx: the pinned build has changed since it was pinned", path, size, crc,
                          build, pin->size[k], pin->crc[k]);
  }
  return DL_OK;
}

int dl_sweep_pin_same(const struct dl_sweep_pin *a, const struct dl_sweep_pin *b) {
  if (a->nfiles != b->nfiles || strcmp(a->version, b->version)) return 0;
  for (int k = 0; k < a->nfiles; k++)
    if (strcmp(a->file[k], b->file[k]) || a->size[k] != b->size[k] || a->crc[k] != b->crc[k]) return 0;
  return 1;
}

enum dl_status dl_sweep_pin_make(const char *build, const char *launcher, const char *program,
                                 const char *version, const char *from, struct dl_sweep_pin *pin,
                                 struct dl_error *err) {
  memset(pin, 0, sizeof *pin);
  if (dl__path_exists(build))
    return dl_error_set(err, DL_ERR_ARG, "%s exists already: a pinned build is never replaced (remove it, or "
                        "name another folder in the plan's `build`)", build);
  snprintf(pin->version, sizeof pin->version, "%s", version);
  /* the commit is what the parentheses of "dilato 0.2.0 (1ba7c6906d7e)" hold */
  const char *o = strchr(version, '('), *c = o ? strchr(o, ')') : NULL;
  if (o && c) snprintf(pin->commit, sizeof pin->commit, "%.*s", (int)(c - o - 1), o + 1);
  else snprintf(pin->commit, sizeof pin->commit, "unknown");
  time_t now = time(NULL);
  struct tm tm;
  gmtime_r(&now, &tm);
  strftime(pin->pinned, sizeof pin->pinned, "%Y-%m-%d %H:%M:%S UTC", &tm);
  snprintf(pin->from, sizeof pin->from, "%s", from);
  char path[PATH_MAX + 64];
  snprintf(path, sizeof path, "%s/libexec", build);
  if (dl__mkdir_p(launcher ? path : build, NULL))
    return dl_error_set(err, DL_ERR_IO, "%s: cannot create folder: %s", launcher ? path : build, strerror(errno));
  const char *src[2] = {launcher ? launcher : program, program};
  const char *dst[2] = {"dilato", "libexec/dilato"};
  pin->nfiles = launcher ? 2 : 1;
  for (int k = 0; k < pin->nfiles; k++) {
    snprintf(path, sizeof path, "%s/%s", build, dst[k]);
    if (dl__copy_atomic(src[k], path) != 0)
      return dl_error_set(err, DL_ERR_IO, "cannot copy %s to %s: %s", src[k], path, strerror(errno));
    chmod(path, 0555); /* read-only: a build step or a cp that reaches it by mistake fails */
    snprintf(pin->file[k], sizeof pin->file[k], "%s", dst[k]);
    if (dl__file_crc(path, &pin->size[k], &pin->crc[k]) != 0)
      return dl_error_set(err, DL_ERR_IO, "%s: cannot read back: %s", path, strerror(errno));
  }
  snprintf(path, sizeof path, "%s/" DL_SWEEP_PIN, build);
  enum dl_status st = dl_sweep_pin_write(path, pin, err);
  if (!st) chmod(path, 0444);
  return st;
}
