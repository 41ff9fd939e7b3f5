/* sweep.c — parameter sweeps (include/dilato/sweep.h): reads a sweep file, builds and
 * validates every point's scene, and lays the points out in a sweep folder.
 *
 * A point's scene is the base scene parsed with libconfig, the varied settings set
 * (groups created when the base leaves them at their defaults), written back with
 * config_write (comments are not kept; floats are written with 15 significant digits,
 * so the value a point runs with is the one written in its scene.cfg and in index.tsv)
 * and parsed by dl_scene_parse, the same validation `dilato run` does. A relative
 * grains.file and grains.from are made absolute, since the point's scene lives in another folder.
 *
 * Types: a value keeps its own libconfig type, except that an integer value for a key
 * the base has as a float becomes a float, an integral float for a key the base has as
 * an integer becomes an integer, and `integer = true` in a vary entry rounds every value
 * to the nearest integer (for log-spaced grain counts, seeds, steps). The scene parser
 * then refuses what does not fit, with its usual message. */
#include "dilato/sweep.h"

#include <ctype.h>
#include <errno.h>
#include <libconfig.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <dirent.h>

#include "dilato/scene.h"
#include "dl_fs.h"
#include "sweep_dir.h"

/* ------------------------------------------------------------------ small helpers */

struct dl__val {
  int type;     /* CONFIG_TYPE_INT (also INT64), FLOAT, BOOL or STRING */
  long long i;
  double f;
  int b;
  char *s;
};

struct dl__vary {
  char *key;
  int integer; /* round to integers */
  int line;
  long n;
  struct dl__val *v;
};

static char *dl__strdup(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

static void dl__val_text(const struct dl__val *v, char *buf, size_t n) {
  switch (v->type) {
    case CONFIG_TYPE_INT: snprintf(buf, n, "%lld", v->i); break;
    case CONFIG_TYPE_FLOAT: snprintf(buf, n, "%.15g", v->f); break;
    case CONFIG_TYPE_BOOL: snprintf(buf, n, "%s", v->b ? "true" : "false"); break;
    default: snprintf(buf, n, "%s", v->s); break;
  }
}

/* ------------------------------------------------------------------ the sweep file */

static enum dl_status dl__scalar(const char *file, const config_setting_t *s, struct dl__val *v,
                                 const char *what, struct dl_error *err) {
  memset(v, 0, sizeof *v);
  switch (config_setting_type(s)) {
    case CONFIG_TYPE_INT:
    case CONFIG_TYPE_INT64:
      v->type = CONFIG_TYPE_INT;
      v->i = config_setting_get_int64(s);
      v->f = (double)v->i;
      return DL_OK;
    case CONFIG_TYPE_FLOAT:
      v->type = CONFIG_TYPE_FLOAT;
      v->f = config_setting_get_float(s);
      if (!isfinite(v->f))
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: not a finite number", file,
                            config_setting_source_line(s), what);
      return DL_OK;
    case CONFIG_TYPE_BOOL:
      v->type = CONFIG_TYPE_BOOL;
      v->b = config_setting_get_bool(s);
      return DL_OK;
    case CONFIG_TYPE_STRING:
      v->type = CONFIG_TYPE_STRING;
      v->s = dl__strdup(config_setting_get_string(s));
      return v->s ? DL_OK : dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    default:
      return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be a number, bool or string", file,
                          config_setting_source_line(s), what);
  }
}

static enum dl_status dl__range(const char *file, const config_setting_t *r, int logsp,
                                struct dl__vary *vy, const char *what, struct dl_error *err) {
  int line = config_setting_source_line(r);
  if (!config_setting_is_aggregate(r) || config_setting_length(r) != 3)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be [first, last, count]", file, line, what);
  struct dl__val a, b, c;
  enum dl_status st;
  if ((st = dl__scalar(file, config_setting_get_elem(r, 0), &a, what, err)) ||
      (st = dl__scalar(file, config_setting_get_elem(r, 1), &b, what, err)) ||
      (st = dl__scalar(file, config_setting_get_elem(r, 2), &c, what, err)))
    return st;
  if (a.type == CONFIG_TYPE_STRING || a.type == CONFIG_TYPE_BOOL || b.type == CONFIG_TYPE_STRING ||
      b.type == CONFIG_TYPE_BOOL)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: first and last must be numbers", file, line, what);
  if (c.type == CONFIG_TYPE_FLOAT && c.f == floor(c.f) && fabs(c.f) <= DL_SWEEP_MAX_POINTS) {
    c.type = CONFIG_TYPE_INT;
    c.i = (long long)c.f;
  }
  if (c.type != CONFIG_TYPE_INT || c.i < 1 || c.i > DL_SWEEP_MAX_POINTS)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: count must be an integer in [1, %d]", file,
                        line, what, DL_SWEEP_MAX_POINTS);
  if (logsp && !(a.f > 0 && b.f > 0))
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s = [%g, %g, %lld]: first and last must be > 0",
                        file, line, what, a.f, b.f, c.i);
  if (c.i == 1 && a.f != b.f)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: count 1 needs first = last", file, line, what);
  vy->n = (long)c.i;
  vy->v = calloc((size_t)vy->n, sizeof *vy->v);
  if (!vy->v) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  for (long k = 0; k < vy->n; k++) {
    double t = vy->n > 1 ? (double)k / (double)(vy->n - 1) : 0.0, x;
    if (k == 0) x = a.f;
    else if (k == vy->n - 1) x = b.f; /* the end points exactly as written */
    else if (logsp) x = exp(log(a.f) + t * (log(b.f) - log(a.f)));
    else x = a.f + t * (b.f - a.f);
    vy->v[k].type = CONFIG_TYPE_FLOAT;
    vy->v[k].f = x;
  }
  return DL_OK;
}

static enum dl_status dl__read_vary(const char *file, const config_setting_t *e, int idx,
                                    struct dl__vary *vy, struct dl_error *err) {
  int line = config_setting_source_line(e);
  char what[96];
  if (!config_setting_is_group(e))
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d]: must be a group { key = ...; values = [...]; }",
                        file, line, idx);
  vy->line = line;
  int nsrc = 0;
  for (int k = 0; k < config_setting_length(e); k++) {
    const config_setting_t *m = config_setting_get_elem(e, (unsigned)k);
    const char *nm = config_setting_name(m);
    int ml = config_setting_source_line(m);
    snprintf(what, sizeof what, "vary[%d].%s", idx, nm);
    if (!strcmp(nm, "key")) {
      if (config_setting_type(m) != CONFIG_TYPE_STRING || !config_setting_get_string(m)[0])
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be a scene key such as \"contact.mu\"",
                            file, ml, what);
      vy->key = dl__strdup(config_setting_get_string(m));
    } else if (!strcmp(nm, "integer")) {
      if (config_setting_type(m) != CONFIG_TYPE_BOOL)
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be true or false", file, ml, what);
      vy->integer = config_setting_get_bool(m);
    } else if (!strcmp(nm, "values")) {
      nsrc++;
      if (!config_setting_is_aggregate(m) || config_setting_length(m) < 1)
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: must be a non-empty list [a, b, ...]",
                            file, ml, what);
      vy->n = config_setting_length(m);
      free(vy->v);
      vy->v = calloc((size_t)vy->n, sizeof *vy->v);
      if (!vy->v) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      for (long j = 0; j < vy->n; j++) {
        enum dl_status st = dl__scalar(file, config_setting_get_elem(m, (unsigned)j), &vy->v[j], what, err);
        if (st) return st;
      }
    } else if (!strcmp(nm, "logspace") || !strcmp(nm, "linspace")) {
      nsrc++;
      free(vy->v);
      vy->v = NULL;
      enum dl_status st = dl__range(file, m, nm[1] == 'o', vy, what, err);
      if (st) return st;
    } else {
      return dl_error_set(err, DL_ERR_SCENE,
                          "%s:%d: %s: unknown key (a vary entry has key, values | logspace | "
                          "linspace, and optionally integer)", file, ml, what);
    }
  }
  if (!vy->key)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d]: key = \"...\" is missing", file, line, idx);
  if (nsrc != 1)
    return dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d] (%s): give exactly one of values, logspace, linspace",
                        file, line, idx, vy->key);
  if (vy->integer) {
    for (long j = 0; j < vy->n; j++) {
      struct dl__val *v = &vy->v[j];
      if (v->type != CONFIG_TYPE_INT && v->type != CONFIG_TYPE_FLOAT)
        return dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d] (%s): integer = true needs numbers",
                            file, line, idx, vy->key);
      if (v->type == CONFIG_TYPE_FLOAT) {
        if (!(fabs(v->f) < 9e18))
          return dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d] (%s): %g is too large for an integer",
                              file, line, idx, vy->key, v->f);
        v->i = llround(v->f);
        v->type = CONFIG_TYPE_INT;
      }
    }
  }
  return DL_OK;
}

/* libconfig arrays hold one type, so `logspace = [0.05, 1.0, 5]` or `values = [0, 1e-3]`
 * would not parse: the brackets after values/logspace/linspace become list parentheses
 * (same length, so line numbers stay). Strings and comments are skipped. */
static void dl__arrays_to_lists(char *t) {
  static const char *names[] = {"values", "logspace", "linspace"};
  for (char *p = t; *p; p++) {
    if (*p == '"') { /* skip a string */
      for (p++; *p && *p != '"'; p++)
        if (*p == '\\' && p[1]) p++;
      if (!*p) return;
      continue;
    }
    if (*p == '#' || (*p == '/' && p[1] == '/')) { /* skip a line comment */
      while (*p && *p != '\n') p++;
      if (!*p) return;
      continue;
    }
    if (*p == '/' && p[1] == '*') {
      char *e = strstr(p + 2, "*/");
      if (!e) return;
      p = e + 1;
      continue;
    }
    for (size_t k = 0; k < 3; k++) {
      size_t L = strlen(names[k]);
      if (strncmp(p, names[k], L) || (p > t && (isalnum((unsigned char)p[-1]) || p[-1] == '_')))
        continue;
      char *q = p + L;
      while (*q == ' ' || *q == '\t') q++;
      if (*q != '=' && *q != ':') continue;
      q++;
      while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r') q++;
      if (*q != '[') continue;
      char *open = q;
      int instr = 0;
      for (q++; *q; q++) {
        if (instr) {
          if (*q == '\\' && q[1]) q++;
          else if (*q == '"') instr = 0;
        } else if (*q == '"') {
          instr = 1;
        } else if (*q == ']') {
          *open = '(';
          *q = ')';
          break;
        } else if (*q == '[' || *q == '{' || *q == '(') {
          break; /* not a flat array: leave it to libconfig */
        }
      }
      p = q > p ? q - 1 : p;
      break;
    }
  }
}

/* ------------------------------------------------------------------ building points */

/* Set key (dotted) in cfg to v, following the type rules at the top of the file. */
static enum dl_status dl__set(config_t *cfg, const char *key, const struct dl__val *v0,
                              struct dl__val *used, struct dl_error *err, const char *where) {
  char path[256];
  if (snprintf(path, sizeof path, "%s", key) >= (int)sizeof path)
    return dl_error_set(err, DL_ERR_SCENE, "%s: key %s: too long", where, key);
  config_setting_t *parent = config_root_setting(cfg);
  char *save = NULL, *comp = strtok_r(path, ".", &save);
  while (comp) {
    char *next = strtok_r(NULL, ".", &save);
    if (!next) break;
    config_setting_t *g = config_setting_get_member(parent, comp);
    if (!g) g = config_setting_add(parent, comp, CONFIG_TYPE_GROUP);
    if (!g || !config_setting_is_group(g))
      return dl_error_set(err, DL_ERR_SCENE, "%s: key %s: '%s' is not a group in the base scene",
                          where, key, comp);
    parent = g;
    comp = next;
  }
  if (!comp) return dl_error_set(err, DL_ERR_SCENE, "%s: key '%s': not a scene key", where, key);
  config_setting_t *s = config_setting_get_member(parent, comp);
  int have = s ? config_setting_type(s) : CONFIG_TYPE_NONE;
  if (s && config_setting_is_aggregate(s))
    return dl_error_set(err, DL_ERR_SCENE, "%s: key %s: the base scene has a list or group here; "
                        "only single values can be varied", where, key);
  struct dl__val v = *v0;
  int base_int = have == CONFIG_TYPE_INT || have == CONFIG_TYPE_INT64;
  if (v.type == CONFIG_TYPE_INT && have == CONFIG_TYPE_FLOAT) {
    v.type = CONFIG_TYPE_FLOAT;
    v.f = (double)v.i;
  } else if (v.type == CONFIG_TYPE_FLOAT && base_int && v.f == floor(v.f) && fabs(v.f) < 9e18) {
    v.type = CONFIG_TYPE_INT;
    v.i = (long long)v.f;
  }
  int want = v.type;
  if (want == CONFIG_TYPE_INT && (v.i > INT_MAX || v.i < INT_MIN || have == CONFIG_TYPE_INT64))
    want = CONFIG_TYPE_INT64;
  if (s && have != want) {
    config_setting_remove(parent, comp);
    s = NULL;
  }
  if (!s) s = config_setting_add(parent, comp, want);
  if (!s) return dl_error_set(err, DL_ERR_SCENE, "%s: key %s: cannot be set", where, key);
  int ok = CONFIG_FALSE;
  switch (want) {
    case CONFIG_TYPE_INT: ok = config_setting_set_int(s, (int)v.i); break;
    case CONFIG_TYPE_INT64: ok = config_setting_set_int64(s, v.i); break;
    case CONFIG_TYPE_FLOAT: ok = config_setting_set_float(s, v.f); break;
    case CONFIG_TYPE_BOOL: ok = config_setting_set_bool(s, v.b); break;
    default: ok = config_setting_set_string(s, v.s); break;
  }
  if (!ok) return dl_error_set(err, DL_ERR_SCENE, "%s: key %s: cannot be set", where, key);
  *used = v;
  return DL_OK;
}

static enum dl_status dl__build_point(const struct dl_sweep *sw, const char *base_text,
                                      const char *base_dir, struct dl__vary *vy, const long *pick,
                                      struct dl_sweep_point *pt, struct dl_error *err) {
  config_t cfg;
  config_init(&cfg);
  enum dl_status st = DL_OK;
  char *buf = NULL, params[1024] = "", where[1200];
  size_t blen = 0;
  FILE *mem = NULL;
  if (config_read_string(&cfg, base_text) != CONFIG_TRUE) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s", sw->base, config_error_line(&cfg),
                      config_error_text(&cfg));
    goto done;
  }
  pt->values = calloc((size_t)sw->nkeys, sizeof *pt->values);
  if (!pt->values) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto done;
  }
  for (int k = 0; k < sw->nkeys; k++) {
    char t[256];
    dl__val_text(&vy[k].v[pick[k]], t, sizeof t);
    size_t L = strlen(params);
    snprintf(params + L, sizeof params - L, "%s%s = %s", k ? ", " : "", sw->keys[k], t);
  }
  snprintf(where, sizeof where, "%s: point %s (%s)", sw->path, pt->name, params);
  for (int k = 0; k < sw->nkeys; k++) {
    struct dl__val used = {0};
    if ((st = dl__set(&cfg, sw->keys[k], &vy[k].v[pick[k]], &used, err, where))) goto done;
    char t[256];
    dl__val_text(&used, t, sizeof t);
    if (!(pt->values[k] = dl__strdup(t))) {
      st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      goto done;
    }
  }
  /* a relative grains.file or grains.from is relative to the base scene's folder: make it
   * absolute */
  static const char *const rel_keys[] = {"grains.file", "grains.from"};
  for (int q = 0; q < 2; q++) {
    config_setting_t *gf = config_lookup(&cfg, rel_keys[q]);
    if (gf && config_setting_type(gf) == CONFIG_TYPE_STRING && config_setting_get_string(gf)[0] != '/') {
      char full[2 * PATH_MAX + 2];
      snprintf(full, sizeof full, "%s/%s", base_dir, config_setting_get_string(gf));
      config_setting_set_string(gf, full);
    }
  }
  mem = open_memstream(&buf, &blen);
  if (!mem) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto done;
  }
  fprintf(mem, "# dilato sweep point %s: %s\n# (the base scene with these settings; written by "
               "`dilato sweep expand`)\n", pt->name, params);
  config_write(&cfg, mem);
  if (fclose(mem)) {
    mem = NULL;
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto done;
  }
  mem = NULL;
  char name[64];
  snprintf(name, sizeof name, "%s/scene.cfg", pt->name);
  struct dl_scene sc;
  if (dl_scene_parse(buf, name, base_dir, &sc, err) != DL_OK) {
    dl_error_prefix(err, "%s", where);
    st = err ? err->status : DL_ERR_SCENE;
    goto done;
  }
  dl_scene_free(&sc);
  pt->text = buf;
  buf = NULL;
done:
  if (mem) fclose(mem);
  free(buf);
  config_destroy(&cfg);
  return st;
}

void dl_sweep_free(struct dl_sweep *sw) {
  if (!sw) return;
  for (long p = 0; p < sw->npoints && sw->points; p++) {
    free(sw->points[p].text);
    for (int k = 0; k < sw->nkeys && sw->points[p].values; k++) free(sw->points[p].values[k]);
    free(sw->points[p].values);
  }
  free(sw->points);
  for (int k = 0; k < sw->nkeys && sw->keys; k++) free(sw->keys[k]);
  free(sw->keys);
  free(sw->path);
  free(sw->base);
  memset(sw, 0, sizeof *sw);
}

enum dl_status dl_sweep_load(const char *path, struct dl_sweep *sw, struct dl_error *err) {
  memset(sw, 0, sizeof *sw);
  if (!path) return dl_error_set(err, DL_ERR_ARG, "no sweep file");
  config_t cfg;
  config_init(&cfg);
  struct dl__vary *vy = NULL;
  int nvy = 0;
  char *base_text = NULL;
  long *pick = NULL;
  enum dl_status st = DL_OK;
  sw->path = dl__strdup(path);
  if (!sw->path) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  char *sweep_text = NULL;
  if ((st = dl__read_file(path, &sweep_text, err))) goto fail;
  dl__arrays_to_lists(sweep_text);
  int ok = config_read_string(&cfg, sweep_text);
  free(sweep_text);
  if (ok != CONFIG_TRUE) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s", path, config_error_line(&cfg),
                      config_error_text(&cfg));
    goto fail;
  }
  config_setting_t *root = config_root_setting(&cfg);
  const char *base = NULL;
  config_setting_t *vary = NULL;
  for (int k = 0; k < config_setting_length(root); k++) {
    config_setting_t *m = config_setting_get_elem(root, (unsigned)k);
    const char *nm = config_setting_name(m);
    int ml = config_setting_source_line(m);
    if (!strcmp(nm, "base")) {
      if (config_setting_type(m) != CONFIG_TYPE_STRING || !config_setting_get_string(m)[0]) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: base: must be the path of a scene file", path, ml);
        goto fail;
      }
      base = config_setting_get_string(m);
    } else if (!strcmp(nm, "mode")) {
      const char *mo = config_setting_type(m) == CONFIG_TYPE_STRING ? config_setting_get_string(m) : "";
      if (!strcmp(mo, "cross")) sw->mode = DL_SWEEP_CROSS;
      else if (!strcmp(mo, "zip")) sw->mode = DL_SWEEP_ZIP;
      else {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: mode: must be \"cross\" or \"zip\"", path, ml);
        goto fail;
      }
    } else if (!strcmp(nm, "vary")) {
      vary = m;
    } else {
      st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s: unknown key (a sweep file has base, vary, mode)",
                        path, ml, nm);
      goto fail;
    }
  }
  if (!base) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:1: base = \"scene.cfg\"; is missing", path);
    goto fail;
  }
  if (!vary || !config_setting_is_aggregate(vary) || config_setting_length(vary) < 1) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary = ( { key = ...; values = [...]; }, ... ); is "
                      "missing or empty", path, vary ? config_setting_source_line(vary) : 1);
    goto fail;
  }
  /* the base scene, relative to the sweep file's folder */
  char sdir[PATH_MAX];
  dl__sweep_dirname_abs(path, sdir, sizeof sdir);
  char bpath[2 * PATH_MAX + 2];
  if (base[0] == '/') snprintf(bpath, sizeof bpath, "%s", base);
  else snprintf(bpath, sizeof bpath, "%s/%s", sdir, base);
  sw->base = dl__strdup(bpath);
  if (!sw->base) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  if ((st = dl__read_file(sw->base, &base_text, err))) {
    dl_error_prefix(err, "%s:%d: base", path, config_setting_source_line(config_lookup(&cfg, "base")));
    goto fail;
  }
  char bdir[PATH_MAX];
  dl__sweep_dirname_abs(sw->base, bdir, sizeof bdir);

  nvy = config_setting_length(vary);
  vy = calloc((size_t)nvy, sizeof *vy);
  sw->keys = calloc((size_t)nvy, sizeof *sw->keys);
  if (!vy || !sw->keys) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  sw->nkeys = nvy;
  long total = 1;
  for (int k = 0; k < nvy; k++) {
    if ((st = dl__read_vary(path, config_setting_get_elem(vary, (unsigned)k), k, &vy[k], err))) goto fail;
    for (int j = 0; j < k; j++)
      if (!strcmp(vy[j].key, vy[k].key)) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d]: key %s is already varied by vary[%d]",
                          path, vy[k].line, k, vy[k].key, j);
        goto fail;
      }
    if (!(sw->keys[k] = dl__strdup(vy[k].key))) {
      st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      goto fail;
    }
    if (sw->mode == DL_SWEEP_ZIP) {
      if (k > 0 && vy[k].n != vy[0].n) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: vary[%d] (%s): %ld values, but vary[0] (%s) has %ld; "
                          "mode \"zip\" needs the same number", path, vy[k].line, k, vy[k].key,
                          vy[k].n, vy[0].key, vy[0].n);
        goto fail;
      }
      total = vy[0].n;
    } else {
      if (total > DL_SWEEP_MAX_POINTS / vy[k].n) {
        st = dl_error_set(err, DL_ERR_SCENE, "%s: more than %d points", path, DL_SWEEP_MAX_POINTS);
        goto fail;
      }
      total *= vy[k].n;
    }
  }
  sw->points = calloc((size_t)total, sizeof *sw->points);
  pick = calloc((size_t)nvy, sizeof *pick);
  if (!sw->points || !pick) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  int width = 3;
  for (long t = total - 1; t >= 1000; t /= 10) width++;
  for (long p = 0; p < total; p++) {
    long rest = p;
    for (int k = nvy - 1; k >= 0; k--) { /* cross: the first key varies slowest */
      if (sw->mode == DL_SWEEP_ZIP) {
        pick[k] = p;
      } else {
        pick[k] = rest % vy[k].n;
        rest /= vy[k].n;
      }
    }
    snprintf(sw->points[p].name, sizeof sw->points[p].name, "p%0*ld", width & 15, p);
    sw->npoints = p + 1;
    if ((st = dl__build_point(sw, base_text, bdir, vy, pick, &sw->points[p], err))) goto fail;
  }
  goto done;
fail:
  dl_sweep_free(sw);
done:
  for (int k = 0; vy && k < nvy; k++) {
    for (long j = 0; j < vy[k].n && vy[k].v; j++) free(vy[k].v[j].s);
    free(vy[k].v);
    free(vy[k].key);
  }
  free(vy);
  free(pick);
  free(base_text);
  config_destroy(&cfg);
  return st;
}

/* ------------------------------------------------------------------ the sweep folder */

/* The scene text without its leading comment lines (the header names the point). */
static const char *dl__body(const char *t) {
  while (*t == '#') {
    const char *nl = strchr(t, '\n');
    if (!nl) return t + strlen(t);
    t = nl + 1;
  }
  return t;
}

enum dl_status dl_sweep_write(const struct dl_sweep *sw, const char *dir, int update, char *report,
                              size_t report_size, struct dl_error *err) {
  enum dl_status st = DL_OK;
  char path[PATH_MAX + 64];
  int *action = calloc((size_t)(sw->npoints ? sw->npoints : 1), sizeof *action); /* 0 new 1 same 2 update */
  if (!action) return dl_error_set(err, DL_ERR_NOMEM, "out of memory");
  if (report && report_size) report[0] = 0;
  /* 1. check everything before writing anything */
  snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS, dir);
  DIR *d = opendir(path);
  if (d) {
    struct dirent *e;
    while ((e = readdir(d))) {
      if (e->d_name[0] == '.') continue;
      int known = 0;
      for (long p = 0; p < sw->npoints && !known; p++) known = !strcmp(sw->points[p].name, e->d_name);
      if (!known) {
        /* the message first: e->d_name lives in the DIR that closedir frees */
        dl_error_set(err, DL_ERR_ARG,
                     "%s/" DL_SWEEP_POINTS "/%s: this sweep (%ld points) does not define that point: the "
                     "folder holds another sweep; choose another --out", dir, e->d_name,
                     sw->npoints);
        closedir(d);
        free(action);
        return DL_ERR_ARG;
      }
    }
    closedir(d);
  }
  for (long p = 0; p < sw->npoints; p++) {
    const struct dl_sweep_point *pt = &sw->points[p];
    snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/scene.cfg", dir, pt->name);
    char *old = NULL;
    if (access(path, F_OK)) continue;
    if ((st = dl__read_file(path, &old, err))) goto out;
    if (!strcmp(dl__body(old), dl__body(pt->text))) {
      action[p] = 1;
      free(old);
      continue;
    }
    struct dl_scene a, b;
    struct dl_error e2 = {0};
    char diff[512] = "";
    int nd = -1;
    if (dl_scene_parse(old, path, NULL, &a, &e2) == DL_OK) {
      if (dl_scene_parse(pt->text, pt->name, NULL, &b, &e2) == DL_OK) {
        nd = dl_scene_physics_diff(&a, &b, diff, sizeof diff);
        dl_scene_free(&b);
      }
      dl_scene_free(&a);
    }
    free(old);
    if (nd == 0 && update) {
      action[p] = 2;
      continue;
    }
    if (nd == 0)
      st = dl_error_set(err, DL_ERR_MISMATCH,
                        "%s: differs from point %s of %s in run-length/output settings only: "
                        "pass --update to rewrite it (its run continues from its checkpoints)",
                        path, pt->name, sw->path);
    else
      st = dl_error_set(err, DL_ERR_MISMATCH,
                        "%s: differs from point %s of %s in physics (%s): the run in that folder "
                        "belongs to another scene; nothing was written (choose another --out)",
                        path, pt->name, sw->path, nd > 0 ? diff : "the old scene does not parse");
    goto out;
  }
  /* 2. write */
  long nnew = 0, nsame = 0, nupd = 0;
  for (long p = 0; p < sw->npoints; p++) {
    const struct dl_sweep_point *pt = &sw->points[p];
    if (action[p] == 1) {
      nsame++;
      continue;
    }
    dl_sweep_point_dir(dir, pt->name, path, sizeof path);
    if (dl__mkdir_p(path, NULL)) {
      st = dl_error_set(err, DL_ERR_IO, "%s: cannot create folder: %s", path, strerror(errno));
      goto out;
    }
    snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/scene.cfg", dir, pt->name);
    if ((st = dl__sweep_write_atomic(path, pt->text, err))) goto out;
    if (action[p] == 2) {
      /* the run length changed: the point is no longer "done" */
      snprintf(path, sizeof path, "%s/" DL_SWEEP_POINTS "/%s/exit", dir, pt->name);
      unlink(path);
      nupd++;
    } else {
      nnew++;
    }
    if (report && report_size) {
      size_t L = strlen(report);
      snprintf(report + L, report_size - L, "%s %s/" DL_SWEEP_POINTS "/%s/scene.cfg\n",
               action[p] == 2 ? "updated" : "wrote", dir, pt->name);
    }
  }
  /* index.tsv: point, folder, one column per key */
  char *ix = NULL;
  size_t ixn = 0;
  FILE *m = open_memstream(&ix, &ixn);
  if (!m) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto out;
  }
  fprintf(m, "point\tfolder");
  for (int k = 0; k < sw->nkeys; k++) fprintf(m, "\t%s", sw->keys[k]);
  fputc('\n', m);
  for (long p = 0; p < sw->npoints; p++) {
    fprintf(m, "%s\t" DL_SWEEP_POINTS "/%s", sw->points[p].name, sw->points[p].name);
    for (int k = 0; k < sw->nkeys; k++) fprintf(m, "\t%s", sw->points[p].values[k]);
    fputc('\n', m);
  }
  fclose(m);
  snprintf(path, sizeof path, "%s/" DL_SWEEP_INDEX, dir);
  st = dl__sweep_write_atomic(path, ix, err);
  free(ix);
  if (st) goto out;
  if (report && report_size) {
    size_t L = strlen(report);
    snprintf(report + L, report_size - L, "%s: %ld points (%ld written, %ld updated, %ld unchanged); "
             "index %s/" DL_SWEEP_INDEX "\n", dir, sw->npoints, nnew, nupd, nsame, dir);
  }
out:
  free(action);
  return st;
}

/* ------------------------------------------------------------------ a point's source */

enum dl_status dl_sweep_point_source(const char *pdir, char *buf, size_t size, struct dl_error *err) {
  char path[PATH_MAX + 16];
  if (size) buf[0] = 0;
  snprintf(path, sizeof path, "%s/scene.cfg", pdir);
  config_t cfg;
  config_init(&cfg);
  if (config_read_file(&cfg, path) != CONFIG_TRUE) {
    enum dl_status st = config_error_type(&cfg) == CONFIG_ERR_FILE_IO
                            ? dl_error_set(err, DL_ERR_IO, "%s: cannot read: %s", path, strerror(errno))
                            : dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s", path, config_error_line(&cfg),
                                           config_error_text(&cfg));
    config_destroy(&cfg);
    return st;
  }
  const char *from = NULL;
  if (config_lookup_string(&cfg, "grains.from", &from) == CONFIG_TRUE && from &&
      snprintf(buf, size, "%s", from) >= (int)size) {
    config_destroy(&cfg);
    return dl_error_set(err, DL_ERR_ARG, "%s: grains.from: path too long", path);
  }
  config_destroy(&cfg);
  return DL_OK;
}
