/* scene.c — reads a libconfig scene file into a validated struct dl_scene.
 *
 * One table (dl__fields below) lists every scene key with its type, place in the
 * struct, allowed range and whether it is physics; it drives parsing, range checks,
 * the unknown-key check (with a "did you mean" hint) and dl_scene_physics_diff, so a
 * new field cannot be forgotten in one of them. Parsing walks the file in order and
 * refuses the first problem with "FILE:LINE: field = value: problem"; then defaults
 * that depend on other fields are derived (dt, wall friction, spin drag, batch), the
 * grains CSV is read (its own "CSV:LINE: column = value: problem" messages), and the
 * cross-field checks run. docs/scene.md is the user-facing copy of the table.
 *
 * Formulas (docs/model.md §2, §4), written in contact_law.h: t_c = π/ω for two mean disks
 * (Schäfer et al. 1996 law), the velocity-Verlet limit dt < 2/ω_max (e.g. Allen &
 * Tildesley, 2nd ed., §3.2.2) and ΔT_c = (m g/R)·sqrt(μ/(k_n k_t)) (the paper, eq. for
 * ΔT_c). */
#include "dilato/scene.h"
#include "contact_law.h"

#include <ctype.h>
#include <errno.h>
#include <libconfig.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ field table */

enum dl__ftype { F_DOUBLE, F_LONG, F_INT, F_BOOL, F_U64, F_STRING, F_EFFECTS, F_CHOICE };

/* Range flags: which bounds apply, and whether they are open. */
#define R_NONE 0u
#define R_LO 1u      /* value >= lo               */
#define R_LO_OPEN 2u /* value >  lo (with R_LO)   */
#define R_HI 4u      /* value <= hi               */
#define R_HI_OPEN 8u /* value <  hi (with R_HI)   */

/* A key whose value is one of a few names (F_CHOICE), stored as the name's index in an
 * int: index 0 is the default, index 1 sets an effect bit of its own (not a name in
 * `effects`), so that the kernels and the checkpoint see the choice where they see the
 * effects (DL_EFFECT_SLIP_NEVER, DL_EFFECT_KT_REFF). */
struct dl__choice {
  const char *const *names; /* the values, in enum order                         */
  int n;
  unsigned bit;             /* the effect bit of value 1                          */
  const char *noun;         /* "slip rule": "… = 7: not a slip rule (known: …)"   */
  const char *bitnoun;      /* "slip": "… disagrees with the slip bit of effects" */
  const char *known;        /* the unknown-value message, the values explained    */
};

struct dl__field {
  const char *name; /* dotted key, "contact.kn"; top-level keys have no dot */
  enum dl__ftype type;
  size_t off;      /* offset in struct dl_scene                              */
  unsigned range;  /* R_* flags                                              */
  double lo, hi;
  int physics;     /* compared by dl_scene_physics_diff                      */
};

static const char *const dl__slip_names[] = {"cut", "never"};
static const struct dl__choice dl__slip_choice = {
    dl__slip_names, 2, DL_EFFECT_SLIP_NEVER, "slip rule", "slip",
    "unknown slip rule (known: \"cut\": the spring is cut back to the Coulomb cap, the "
    "default; \"never\": the spring is never cut, only the force is capped)"};
static const char *const dl__kt_scaling_names[] = {"constant", "reff"};
static const struct dl__choice dl__kt_scaling_choice = {
    dl__kt_scaling_names, 2, DL_EFFECT_KT_REFF, "tangential stiffness scaling", "k_t scaling",
    "unknown tangential stiffness scaling (known: \"constant\": k_t for every contact, the "
    "default; \"reff\": 2 k_t r_eff / R, scaled with r_eff as the normal force is)"};
/* The values of an F_CHOICE field (the table's F_CHOICE rows are these two). */
static const struct dl__choice *field_choice(const struct dl__field *f) {
  if (f->off == offsetof(struct dl_scene, slip)) return &dl__slip_choice;
  if (f->off == offsetof(struct dl_scene, kt_scaling)) return &dl__kt_scaling_choice;
  return NULL;
}

#define OFF(f) offsetof(struct dl_scene, f)
static const struct dl__field dl__fields[] = {
    {"grains.count", F_LONG, OFF(n_grains), R_LO | R_HI, 1, 1e7, 1},
    {"grains.diameter", F_DOUBLE, OFF(diameter), R_LO | R_LO_OPEN | R_HI, 0, 100, 1},
    {"grains.polydispersity", F_DOUBLE, OFF(polydispersity), R_LO | R_HI, 0, 0.9, 1},
    {"grains.density", F_DOUBLE, OFF(density), R_LO | R_LO_OPEN, 0, 0, 1},
    {"grains.seed", F_U64, OFF(seed), R_LO, 0, 0, 1},
    {"grains.file", F_STRING, OFF(grains_file), R_NONE, 0, 0, 1},
    {"grains.from", F_STRING, OFF(grains_from), R_NONE, 0, 0, 1},
    {"container.width", F_DOUBLE, OFF(width), R_LO | R_LO_OPEN, 0, 0, 1},
    {"container.wall_friction", F_DOUBLE, OFF(wall_friction), R_LO, 0, 0, 1},
    {"contact.kn", F_DOUBLE, OFF(kn), R_LO | R_LO_OPEN, 0, 0, 1},
    {"contact.eta", F_DOUBLE, OFF(eta), R_LO, 0, 0, 1},
    {"contact.kt", F_DOUBLE, OFF(kt), R_LO | R_LO_OPEN, 0, 0, 1},
    {"contact.mu", F_DOUBLE, OFF(mu), R_LO, 0, 0, 1},
    {"contact.clamp_normal", F_BOOL, OFF(clamp_normal), R_NONE, 0, 0, 1},
    {"contact.slip", F_CHOICE, OFF(slip), R_NONE, 0, 0, 1},
    {"contact.kt_scaling", F_CHOICE, OFF(kt_scaling), R_NONE, 0, 0, 1},
    {"effects", F_EFFECTS, OFF(effects), R_NONE, 0, 0, 1},
    {"gravity", F_DOUBLE, OFF(gravity), R_LO, 0, 0, 1},
    {"integration.dt", F_DOUBLE, OFF(dt), R_LO | R_LO_OPEN, 0, 0, 1},
    {"neighbor.skin", F_DOUBLE, OFF(skin), R_LO | R_LO_OPEN | R_HI, 0, 2, 1},
    {"deposition.enabled", F_BOOL, OFF(deposit), R_NONE, 0, 0, 1},
    {"deposition.drag", F_DOUBLE, OFF(drag), R_LO, 0, 0, 1},
    {"deposition.spin_drag", F_DOUBLE, OFF(spin_drag), R_LO, 0, 0, 1},
    {"deposition.settle_ke", F_DOUBLE, OFF(settle_ke), R_LO | R_LO_OPEN, 0, 0, 1},
    {"deposition.batch", F_LONG, OFF(batch), R_LO | R_HI, 1, 1e7, 1},
    {"deposition.max_steps", F_LONG, OFF(max_steps), R_LO, 1, 0, 1},
    {"deposition.relax_steps", F_LONG, OFF(relax_steps), R_LO, 0, 0, 1},
    {"cycling.amplitude", F_DOUBLE, OFF(amplitude), R_LO | R_HI, 0, 0.05, 1},
    {"cycling.steps_per_cycle", F_LONG, OFF(steps_per_cycle), R_LO, 2, 0, 1},
    {"cycling.cycles", F_LONG, OFF(cycles), R_LO, 0, 0, 0},
    {"output.snapshot_every", F_LONG, OFF(snapshot_every), R_LO, 0, 0, 0},
    {"output.snapshot_subframes", F_LONG, OFF(snapshot_subframes), R_LO, 0, 0, 0},
    {"output.snapshot_velocities", F_BOOL, OFF(snapshot_velocities), R_NONE, 0, 0, 0},
    {"output.checkpoint_every", F_LONG, OFF(checkpoint_every), R_LO, 0, 0, 0},
    {"output.checkpoint_minutes", F_DOUBLE, OFF(checkpoint_minutes), R_LO, 0, 0, 0},
    {"output.checkpoint_keep", F_INT, OFF(checkpoint_keep), R_LO | R_HI, 1, 1000, 0},
    {"output.report_seconds", F_DOUBLE, OFF(report_seconds), R_LO, 0, 0, 0},
    {"output.stress_profile", F_BOOL, OFF(stress_profile), R_NONE, 0, 0, 0},
    {"output.energy_budget", F_BOOL, OFF(energy_budget), R_NONE, 0, 0, 0},
    {"output.contacts", F_BOOL, OFF(contacts), R_NONE, 0, 0, 0},
};
#undef OFF
#define NFIELDS ((int)(sizeof dl__fields / sizeof dl__fields[0]))

/* Groups allowed at the top level, in the order docs/scene.md lists them. */
static const char *const dl__groups[] = {"grains",      "container", "contact",
                                         "integration", "neighbor",  "deposition",
                                         "cycling",     "output"};
#define NGROUPS ((int)(sizeof dl__groups / sizeof dl__groups[0]))

static const char *const dl__effect_names[DL_EFFECT_COUNT] = {
    "gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"};

const char *dl_effect_name(unsigned bit) {
  for (int k = 0; k < DL_EFFECT_COUNT; k++)
    if (bit == (1u << k)) return dl__effect_names[k];
  if (bit == DL_EFFECT_CLAMP) return "clamp_normal";
  if (bit == DL_EFFECT_SLIP_NEVER) return "slip_never";
  if (bit == DL_EFFECT_KT_REFF) return "kt_reff";
  return NULL;
}

static const char *choice_name(const struct dl__choice *ch, int v) {
  return v >= 0 && v < ch->n ? ch->names[v] : NULL;
}
const char *dl_slip_name(int slip) { return choice_name(&dl__slip_choice, slip); }
const char *dl_kt_scaling_name(int kt_scaling) { return choice_name(&dl__kt_scaling_choice, kt_scaling); }

static int field_index(const char *name) {
  for (int k = 0; k < NFIELDS; k++)
    if (strcmp(dl__fields[k].name, name) == 0) return k;
  return -1;
}

#define FLD(sc, f, T) ((T *)((char *)(sc) + (f)->off))
#define CFLD(sc, f, T) ((const T *)((const char *)(sc) + (f)->off))

/* ------------------------------------------------------------------ defaults */

void dl_scene_defaults(struct dl_scene *sc) {
  memset(sc, 0, sizeof *sc);
  sc->n_grains = 0;
  sc->diameter = 1.0;
  sc->polydispersity = 0.2;
  sc->density = 4.0 / M_PI;
  sc->seed = 1;
  sc->width = 0.0; /* required */
  sc->kn = 1e5;
  sc->eta = 100.0;
  sc->kt = 3.3e4;
  sc->mu = 0.3;
  sc->wall_friction = sc->mu;
  sc->clamp_normal = 0;
  sc->effects = 0;
  sc->gravity = 9.81;
  sc->skin = 0.15;
  sc->deposit = 1;
  sc->drag = 3.0;
  sc->spin_drag = sc->drag;
  sc->settle_ke = 1e-7;
  sc->batch = 0; /* derived from width and count at parse time */
  sc->max_steps = 50000000L;
  sc->relax_steps = 20000;
  sc->amplitude = 1e-3;
  sc->steps_per_cycle = 75000;
  sc->cycles = 10;
  sc->snapshot_every = 1;
  sc->snapshot_subframes = 0;
  sc->snapshot_velocities = 0;
  sc->checkpoint_every = 10;
  sc->checkpoint_minutes = 30.0;
  sc->checkpoint_keep = 3;
  sc->report_seconds = 2.0;
  sc->stress_profile = 1;
  sc->energy_budget = 0;
  sc->contacts = 0;
  sc->dt = dl_scene_collision_time(sc) / 50.0;
}

static void init_free(struct dl_grains_init *g) {
  free(g->id);
  free(g->x);
  free(g->y);
  free(g->r);
  free(g->vx);
  free(g->vy);
  free(g->omega);
  memset(g, 0, sizeof *g);
}

void dl_scene_free(struct dl_scene *sc) {
  if (!sc) return;
  free(sc->path);
  free(sc->text);
  free(sc->grains_file);
  free(sc->grains_from);
  init_free(&sc->init);
  dl_scene_defaults(sc);
}

/* ------------------------------------------------------------------ derived physics */

/* Mass of a disk of radius r. */
static double disk_mass(const struct dl_scene *sc, double r) { return sc->density * M_PI * r * r; }

double dl_scene_collision_time(const struct dl_scene *sc) {
  const double R = 0.5 * sc->diameter;
  const double mred = 0.5 * disk_mass(sc, R);
  /* two mean disks, r_eff = R/2: stiffness k_n and damping coefficient η exactly */
  const double eta = (sc->effects & DL_EFFECT_NORMAL_DAMPING) ? sc->eta : 0.0;
  return dl_law_collision_time(sc->kn, eta, mred); /* NaN: overdamped, no bounce */
}

/* Smallest rest radius of the scene: from the CSV if there is one, else R(1 - p). */
static double min_radius(const struct dl_scene *sc) {
  if (sc->init.n > 0) {
    double rmin = sc->init.r[0];
    for (long i = 1; i < sc->init.n; i++)
      if (sc->init.r[i] < rmin) rmin = sc->init.r[i];
    return rmin;
  }
  return 0.5 * sc->diameter * (1.0 - sc->polydispersity);
}

static double max_radius(const struct dl_scene *sc) {
  if (sc->init.n > 0) {
    double rmax = sc->init.r[0];
    for (long i = 1; i < sc->init.n; i++)
      if (sc->init.r[i] > rmax) rmax = sc->init.r[i];
    return rmax;
  }
  return 0.5 * sc->diameter * (1.0 + sc->polydispersity);
}

double dl_scene_dt_limit(const struct dl_scene *sc) {
  const double r = min_radius(sc);
  return dl_law_dt_limit(sc->kn, 0.5 * sc->diameter, r, disk_mass(sc, r));
}

double dl_scene_critical_amplitude(const struct dl_scene *sc) {
  if (sc->kt == 0.0) return INFINITY; /* no tangential spring: no elastic regime to leave */
  return dl_law_critical_amplitude(sc->density, sc->diameter, sc->gravity, sc->kn, sc->kt, sc->mu);
}

/* ------------------------------------------------------------------ messages */

/* Shortest %g form that reads back to the same double. */
static void fmt_double(char *buf, size_t n, double v) {
  snprintf(buf, n, "%.15g", v);
  if (strtod(buf, NULL) != v) snprintf(buf, n, "%.17g", v);
}

/* The value of a setting as the user would write it (strings quoted, short). */
static void fmt_setting(char *buf, size_t n, const config_setting_t *s) {
  switch (config_setting_type(s)) {
  case CONFIG_TYPE_INT:
  case CONFIG_TYPE_INT64:
    snprintf(buf, n, "%lld", config_setting_get_int64(s));
    break;
  case CONFIG_TYPE_FLOAT:
    fmt_double(buf, n, config_setting_get_float(s));
    break;
  case CONFIG_TYPE_BOOL:
    snprintf(buf, n, "%s", config_setting_get_bool(s) ? "true" : "false");
    break;
  case CONFIG_TYPE_STRING:
    snprintf(buf, n, "\"%.200s%s\"", config_setting_get_string(s),
             strlen(config_setting_get_string(s)) > 200 ? "..." : "");
    break;
  case CONFIG_TYPE_GROUP:
    snprintf(buf, n, "{ ... }");
    break;
  case CONFIG_TYPE_ARRAY:
    snprintf(buf, n, "[ ... ]");
    break;
  case CONFIG_TYPE_LIST:
    snprintf(buf, n, "( ... )");
    break;
  default:
    snprintf(buf, n, "?");
  }
}

/* A field's current value in the struct, formatted like fmt_setting. */
static void fmt_field(char *buf, size_t n, const struct dl_scene *sc, const struct dl__field *f) {
  switch (f->type) {
  case F_DOUBLE:
    fmt_double(buf, n, *CFLD(sc, f, double));
    break;
  case F_LONG:
    snprintf(buf, n, "%ld", *CFLD(sc, f, long));
    break;
  case F_INT:
    snprintf(buf, n, "%d", *CFLD(sc, f, int));
    break;
  case F_BOOL:
    snprintf(buf, n, "%s", *CFLD(sc, f, int) ? "true" : "false");
    break;
  case F_U64:
    snprintf(buf, n, "%llu", (unsigned long long)*CFLD(sc, f, uint64_t));
    break;
  case F_STRING: {
    const char *s = *CFLD(sc, f, char *);
    if (s)
      snprintf(buf, n, "\"%.200s\"", s);
    else
      snprintf(buf, n, "(none)");
    break;
  }
  case F_CHOICE: {
    const char *nm = choice_name(field_choice(f), *CFLD(sc, f, int));
    if (nm)
      snprintf(buf, n, "\"%s\"", nm);
    else
      snprintf(buf, n, "%d", *CFLD(sc, f, int));
    break;
  }
  case F_EFFECTS: {
    unsigned e = *CFLD(sc, f, unsigned);
    size_t used = 0;
    buf[0] = '\0';
    used += (size_t)snprintf(buf, n, "[");
    int first = 1;
    for (int k = 0; k < DL_EFFECT_COUNT && used < n; k++)
      if (e & (1u << k)) {
        used += (size_t)snprintf(buf + used, n - used, "%s\"%s\"", first ? "" : ", ",
                                 dl__effect_names[k]);
        first = 0;
      }
    if (used < n) snprintf(buf + used, n - used, "]");
    break;
  }
  }
}

/* Where messages point: file name for messages, the parsed config for line look-ups. */
struct dl__ctx {
  const char *name;     /* FILE in "FILE:LINE: ..."                    */
  const config_t *cfg;  /* parsed text, or NULL (hand-built struct)    */
  struct dl_scene *sc;
  const char *text;     /* the scene text (for the integer-wrap check) */
};

/* Line of a dotted key in the file, or of its group, or 0 when unknown. */
static unsigned line_of(const struct dl__ctx *c, const char *dotted) {
  if (!c->cfg) return 0;
  const config_setting_t *s = config_lookup(c->cfg, dotted);
  if (s) return config_setting_source_line(s);
  const char *dot = strchr(dotted, '.');
  if (dot) {
    char group[64];
    size_t len = (size_t)(dot - dotted);
    if (len >= sizeof group) len = sizeof group - 1;
    memcpy(group, dotted, len);
    group[len] = '\0';
    s = config_lookup(c->cfg, group);
    if (s) return config_setting_source_line(s);
  }
  return 1;
}

/* "FILE:LINE: " (or "FILE: " without a line) into buf. */
static void where(char *buf, size_t n, const char *name, unsigned line) {
  if (line)
    snprintf(buf, n, "%s:%u: ", name, line);
  else
    snprintf(buf, n, "%s: ", name);
}

/* Error "FILE:LINE: dotted = value: problem" at a setting of the file. */
#if defined(__GNUC__)
__attribute__((format(printf, 5, 6)))
#endif
static enum dl_status err_setting(struct dl_error *err, const struct dl__ctx *c,
                                  const config_setting_t *s, const char *dotted,
                                  const char *fmt, ...) {
  char w[512], val[256], prob[1024];
  where(w, sizeof w, c->name, config_setting_source_line(s));
  fmt_setting(val, sizeof val, s);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(prob, sizeof prob, fmt, ap);
  va_end(ap);
  return dl_error_set(err, DL_ERR_SCENE, "%s%s = %s: %s", w, dotted, val, prob);
}

/* Error "FILE:LINE: field = value: problem" about a field of the struct. LINE is the
 * field's line, or when the field was left at its default, the line of `fallback` (the
 * setting that made the default wrong), or of the field's group. */
#if defined(__GNUC__)
__attribute__((format(printf, 5, 6)))
#endif
static enum dl_status err_field_at(struct dl_error *err, const struct dl__ctx *c, const char *field,
                                   const char *fallback, const char *fmt, ...) {
  char w[512], val[256], prob[1024];
  int k = field_index(field);
  unsigned line = line_of(c, field);
  if (fallback && c->cfg && !config_lookup(c->cfg, field) && config_lookup(c->cfg, fallback))
    line = line_of(c, fallback);
  where(w, sizeof w, c->name, line);
  if (k >= 0)
    fmt_field(val, sizeof val, c->sc, &dl__fields[k]);
  else
    snprintf(val, sizeof val, "?");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(prob, sizeof prob, fmt, ap);
  va_end(ap);
  return dl_error_set(err, DL_ERR_SCENE, "%s%s = %s: %s", w, field, val, prob);
}

#define err_field(err, c, field, ...) err_field_at(err, c, field, NULL, __VA_ARGS__)

/* "must be > 0", "must be in [0, 0.9]", ... for a range, or NULL when v is inside. */
static const char *range_problem(const struct dl__field *f, double v, char *buf, size_t n) {
  int lo_ok = !(f->range & R_LO) || ((f->range & R_LO_OPEN) ? v > f->lo : v >= f->lo);
  int hi_ok = !(f->range & R_HI) || ((f->range & R_HI_OPEN) ? v < f->hi : v <= f->hi);
  if (lo_ok && hi_ok && !isnan(v)) return NULL;
  char lo[64], hi[64];
  fmt_double(lo, sizeof lo, f->lo);
  fmt_double(hi, sizeof hi, f->hi);
  if ((f->range & R_LO) && (f->range & R_HI))
    snprintf(buf, n, "must be in %c%s, %s%c", (f->range & R_LO_OPEN) ? '(' : '[', lo, hi,
             (f->range & R_HI_OPEN) ? ')' : ']');
  else if (f->range & R_LO)
    snprintf(buf, n, "must be %s %s", (f->range & R_LO_OPEN) ? ">" : ">=", lo);
  else
    snprintf(buf, n, "must be %s %s", (f->range & R_HI_OPEN) ? "<" : "<=", hi);
  return buf;
}

/* Edit distance (for "did you mean"), on short strings only. */
static int edit_distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 63 || lb > 63) return 99;
  int prev[64], cur[64];
  for (size_t j = 0; j <= lb; j++) prev[j] = (int)j;
  for (size_t i = 1; i <= la; i++) {
    cur[0] = (int)i;
    for (size_t j = 1; j <= lb; j++) {
      int sub = prev[j - 1] + (a[i - 1] != b[j - 1]);
      int del = prev[j] + 1, ins = cur[j - 1] + 1;
      cur[j] = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
    }
    memcpy(prev, cur, sizeof(int) * (lb + 1));
  }
  return prev[lb];
}

/* Nearest known dotted name (key, group or field) to `dotted`, or NULL. */
static const char *suggest(const char *dotted) {
  const char *best = NULL;
  int bestd = 99;
  const char *key = strrchr(dotted, '.');
  key = key ? key + 1 : dotted;
  for (int k = 0; k < NFIELDS + NGROUPS; k++) {
    const char *cand = k < NFIELDS ? dl__fields[k].name : dl__groups[k - NFIELDS];
    int d = edit_distance(dotted, cand);
    const char *ckey = strrchr(cand, '.');
    ckey = ckey ? ckey + 1 : cand;
    if (strcmp(key, ckey) == 0 && d > 1) d = 1; /* right key, wrong group */
    if (d < bestd) {
      bestd = d;
      best = cand;
    }
  }
  int len = (int)strlen(dotted);
  int limit = len / 4 > 2 ? len / 4 : 2;
  return bestd <= limit ? best : NULL;
}

/* ------------------------------------------------------------------ parsing */

static enum dl_status unknown_key(struct dl_error *err, const struct dl__ctx *c,
                                  const config_setting_t *s, const char *dotted,
                                  const char *group) {
  const char *hint = suggest(dotted);
  if (hint) return err_setting(err, c, s, dotted, "unknown key (did you mean %s?)", hint);
  char list[512];
  size_t used = 0;
  list[0] = '\0';
  for (int k = 0; k < NFIELDS; k++) {
    const char *name = dl__fields[k].name;
    const char *dot = strchr(name, '.');
    const char *key;
    if (group) {
      size_t gl = strlen(group);
      if (!dot || (size_t)(dot - name) != gl || strncmp(name, group, gl) != 0) continue;
      key = dot + 1;
    } else {
      if (dot) continue;
      key = name;
    }
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", used ? ", " : "", key);
    if (used >= sizeof list) break;
  }
  if (!group)
    for (int g = 0; g < NGROUPS && used < sizeof list; g++)
      used += (size_t)snprintf(list + used, sizeof list - used, ", %s", dl__groups[g]);
  return err_setting(err, c, s, dotted, "unknown key (known %s%s: %s)", group ? "in " : "",
                     group ? group : "at top level", list);
}

/* Parse the `effects` list: strings among the effect names, each at most once. */
static enum dl_status parse_effects(struct dl_error *err, const struct dl__ctx *c,
                                    const config_setting_t *s, unsigned *out) {
  if (config_setting_type(s) != CONFIG_TYPE_ARRAY && config_setting_type(s) != CONFIG_TYPE_LIST)
    return err_setting(err, c, s, "effects", "must be a list of effect names, e.g. [\"gravity\"]");
  unsigned e = 0;
  int n = config_setting_length(s);
  for (int i = 0; i < n; i++) {
    const config_setting_t *el = config_setting_get_elem(s, (unsigned)i);
    char name[32];
    snprintf(name, sizeof name, "effects[%d]", i);
    if (config_setting_type(el) != CONFIG_TYPE_STRING)
      return err_setting(err, c, el, name, "must be a string (an effect name)");
    const char *v = config_setting_get_string(el);
    int k = 0;
    while (k < DL_EFFECT_COUNT && strcmp(v, dl__effect_names[k]) != 0) k++;
    if (k == DL_EFFECT_COUNT) {
      const char *best = NULL;
      int bestd = 3;
      for (int j = 0; j < DL_EFFECT_COUNT; j++) {
        int d = edit_distance(v, dl__effect_names[j]);
        if (d < bestd) bestd = d, best = dl__effect_names[j];
      }
      if (best) return err_setting(err, c, el, name, "unknown effect (did you mean \"%s\"?)", best);
      return err_setting(err, c, el, name,
                         "unknown effect (known: gravity, normal_damping, friction, "
                         "wall_friction, drag, dilation)");
    }
    if (e & (1u << k)) return err_setting(err, c, el, name, "effect named twice");
    e |= 1u << k;
  }
  *out = e;
  return DL_OK;
}

/* libconfig 1.5 silently wraps a plain integer literal above 2^31 - 1 (without the L
 * suffix) into an int. Read the literal back from the text and compare; returns 1 and
 * the literal's value when it was wrapped. */
static int int_wrapped(const struct dl__ctx *c, const config_setting_t *s, long long *literal) {
  if (!c->text || config_setting_type(s) != CONFIG_TYPE_INT) return 0;
  const char *p = c->text;
  for (unsigned line = 1; line < config_setting_source_line(s) && p; line++) {
    p = strchr(p, '\n');
    if (p) p++;
  }
  if (!p) return 0;
  const char *eol = strchr(p, '\n');
  if (!eol) eol = p + strlen(p);
  const char *name = config_setting_name(s);
  size_t ln = strlen(name);
  for (const char *q = p; q + ln <= eol; q++) {
    if (strncmp(q, name, ln) != 0) continue;
    if (q > p && (isalnum((unsigned char)q[-1]) || q[-1] == '_' || q[-1] == '-' || q[-1] == '*'))
      continue;
    const char *v = q + ln;
    while (v < eol && (*v == ' ' || *v == '\t')) v++;
    if (v >= eol || (*v != '=' && *v != ':')) continue;
    v++;
    while (v < eol && (*v == ' ' || *v == '\t')) v++;
    const char *digits = (*v == '-' || *v == '+') ? v + 1 : v;
    int base = (digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) ? 16 : 10;
    char *end;
    errno = 0;
    long long x = strtoll(v, &end, base);
    if (end == v) return 0;
    if (errno == ERANGE || x != (long long)config_setting_get_int(s)) {
      *literal = x;
      return 1;
    }
    return 0;
  }
  return 0;
}

/* Store one scalar setting into its field after checking type and range. */
static enum dl_status parse_value(struct dl_error *err, const struct dl__ctx *c,
                                  const config_setting_t *s, const struct dl__field *f) {
  struct dl_scene *sc = c->sc;
  int t = config_setting_type(s);
  int is_int = t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64;
  char rb[160];
  const char *prob;
  long long literal;
  if (is_int && int_wrapped(c, s, &literal)) {
    char w[512];
    where(w, sizeof w, c->name, config_setting_source_line(s));
    return dl_error_set(err, DL_ERR_SCENE,
                        "%s%s = %lld: too large for a plain integer (libconfig wraps it): write "
                        "%lldL, or %lld.0 for a real number", w, f->name, literal, literal, literal);
  }
  switch (f->type) {
  case F_DOUBLE: {
    if (!is_int && t != CONFIG_TYPE_FLOAT) return err_setting(err, c, s, f->name, "must be a number");
    double v = is_int ? (double)config_setting_get_int64(s) : config_setting_get_float(s);
    if (!isfinite(v)) return err_setting(err, c, s, f->name, "must be finite");
    if ((prob = range_problem(f, v, rb, sizeof rb))) return err_setting(err, c, s, f->name, "%s", prob);
    *FLD(sc, f, double) = v;
    return DL_OK;
  }
  case F_LONG:
  case F_INT:
  case F_U64: {
    if (!is_int) {
      if (t == CONFIG_TYPE_FLOAT)
        return err_setting(err, c, s, f->name, "must be an integer (write it without '.' or 'e')");
      return err_setting(err, c, s, f->name, "must be an integer");
    }
    long long v = config_setting_get_int64(s);
    if ((prob = range_problem(f, (double)v, rb, sizeof rb)))
      return err_setting(err, c, s, f->name, "%s", prob);
    if (f->type == F_LONG) {
      if (v > LONG_MAX || v < LONG_MIN) return err_setting(err, c, s, f->name, "too large");
      *FLD(sc, f, long) = (long)v;
    } else if (f->type == F_INT) {
      if (v > INT_MAX || v < INT_MIN) return err_setting(err, c, s, f->name, "too large");
      *FLD(sc, f, int) = (int)v;
    } else {
      *FLD(sc, f, uint64_t) = (uint64_t)v;
    }
    return DL_OK;
  }
  case F_BOOL:
    if (t != CONFIG_TYPE_BOOL) return err_setting(err, c, s, f->name, "must be true or false");
    *FLD(sc, f, int) = config_setting_get_bool(s) ? 1 : 0;
    return DL_OK;
  case F_STRING: {
    if (t != CONFIG_TYPE_STRING) return err_setting(err, c, s, f->name, "must be a string");
    const char *v = config_setting_get_string(s);
    if (!v[0]) return err_setting(err, c, s, f->name, "must not be empty");
    char *copy = strdup(v);
    if (!copy) return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", c->name);
    free(*FLD(sc, f, char *));
    *FLD(sc, f, char *) = copy;
    return DL_OK;
  }
  case F_EFFECTS:
    return parse_effects(err, c, s, FLD(sc, f, unsigned));
  case F_CHOICE: {
    const struct dl__choice *ch = field_choice(f);
    if (t != CONFIG_TYPE_STRING) { /* "must be a string: \"cut\" or \"never\"" */
      char list[160];
      size_t u = 0;
      list[0] = '\0';
      for (int k = 0; k < ch->n && u < sizeof list; k++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s\"%s\"",
                              k == 0 ? "" : k == ch->n - 1 ? " or " : ", ", ch->names[k]);
      return err_setting(err, c, s, f->name, "must be a string: %s", list);
    }
    const char *v = config_setting_get_string(s);
    int k = 0;
    while (k < ch->n && strcmp(v, ch->names[k]) != 0) k++;
    if (k == ch->n) return err_setting(err, c, s, f->name, "%s", ch->known);
    *FLD(sc, f, int) = k;
    return DL_OK;
  }
  }
  return DL_OK;
}

/* Walk the file in order: every setting must be a known group or key. */
static enum dl_status parse_settings(struct dl_error *err, const struct dl__ctx *c, char *set) {
  const config_setting_t *root = config_root_setting(c->cfg);
  int n = config_setting_length(root);
  for (int i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(root, (unsigned)i);
    const char *name = config_setting_name(s);
    int g = 0;
    while (g < NGROUPS && strcmp(name, dl__groups[g]) != 0) g++;
    if (g < NGROUPS) {
      if (!config_setting_is_group(s))
        return err_setting(err, c, s, name, "must be a group: %s = { ... };", name);
      int m = config_setting_length(s);
      for (int j = 0; j < m; j++) {
        const config_setting_t *e = config_setting_get_elem(s, (unsigned)j);
        char dotted[256];
        snprintf(dotted, sizeof dotted, "%s.%s", name, config_setting_name(e));
        int k = field_index(dotted);
        if (k < 0) return unknown_key(err, c, e, dotted, name);
        enum dl_status st = parse_value(err, c, e, &dl__fields[k]);
        if (st) return st;
        set[k] = 1;
      }
      continue;
    }
    int k = field_index(name);
    if (k < 0) return unknown_key(err, c, s, name, NULL);
    enum dl_status st = parse_value(err, c, s, &dl__fields[k]);
    if (st) return st;
    set[k] = 1;
  }
  return DL_OK;
}

/* ------------------------------------------------------------------ grains CSV */

/* Error "CSV:LINE: column = value: problem". */
#if defined(__GNUC__)
__attribute__((format(printf, 6, 7)))
#endif
static enum dl_status err_csv(struct dl_error *err, const char *path, long line, const char *col,
                              const char *value, const char *fmt, ...) {
  char prob[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(prob, sizeof prob, fmt, ap);
  va_end(ap);
  return dl_error_set(err, DL_ERR_CSV, "%s:%ld: %s = %s: %s", path, line, col, value, prob);
}

static char *trim(char *s) {
  while (*s == ' ' || *s == '\t') s++;
  char *e = s + strlen(s);
  while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = '\0';
  return s;
}

/* Read the whole of `path` into a NUL-terminated buffer. */
static enum dl_status read_file(const char *path, char **out, size_t *len, struct dl_error *err,
                                const char *what) {
  FILE *f = fopen(path, "rb");
  if (!f) return dl_error_set(err, DL_ERR_IO, "%s: cannot open %s: %s", path, what, strerror(errno));
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  if (!buf) {
    fclose(f);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
  }
  for (;;) {
    if (n + 1 >= cap) {
      char *nb = realloc(buf, cap * 2);
      if (!nb) {
        free(buf);
        fclose(f);
        return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0) break;
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(buf);
    return dl_error_set(err, DL_ERR_IO, "%s: cannot read %s", path, what);
  }
  buf[n] = '\0';
  *out = buf;
  *len = n;
  return DL_OK;
}

/* Sort helper: indices ordered by (x, y); qsort has no context, so pack the keys. */
struct pos_key {
  double x, y;
  long row;
};
static int cmp_key(const void *pa, const void *pb) {
  const struct pos_key *a = pa, *b = pb;
  if (a->x != b->x) return a->x < b->x ? -1 : 1;
  if (a->y != b->y) return a->y < b->y ? -1 : 1;
  return a->row < b->row ? -1 : (a->row > b->row);
}

/* A CSV cell quoted for a message. */
static const char *qv(char *buf, size_t n, const char *cell) {
  snprintf(buf, n, "\"%.60s\"", cell);
  return buf;
}

static const char *const csv_cols[7] = {"id", "x", "y", "r", "vx", "vy", "omega"};

/* Read the grains CSV into sc->init; checks every row against the container. */
static enum dl_status read_grains_csv(struct dl_scene *sc, const char *path, struct dl_error *err) {
  char *text = NULL;
  size_t len = 0;
  enum dl_status st = read_file(path, &text, &len, err, "grains file");
  if (st) return st;
  if (memchr(text, '\0', len)) {
    free(text);
    return dl_error_set(err, DL_ERR_CSV, "%s: contains a NUL byte (not a text file)", path);
  }
  long *lines = NULL; /* source line of each row, for messages */
  struct dl_grains_init *g = &sc->init;
  init_free(g);
  long cap = 0, n = 0, lineno = 0;
  int have_header = 0;
  char *p = text;
  st = DL_OK;
  while (*p && !st) {
    char *eol = strchr(p, '\n');
    char *next = eol ? eol + 1 : p + strlen(p);
    if (eol) *eol = '\0';
    lineno++;
    char *line = trim(p);
    p = next;
    if (!line[0] || line[0] == '#') continue;
    if (!have_header) {
      char hdr[256];
      snprintf(hdr, sizeof hdr, "%s", line);
      char *q = hdr, *o = hdr; /* drop blanks around the commas */
      for (; *q; q++)
        if (*q != ' ' && *q != '\t') *o++ = *q;
      *o = '\0';
      if (strcmp(hdr, "id,x,y,r,vx,vy,omega") != 0)
      {
        char vb[128];
        snprintf(vb, sizeof vb, "\"%.100s\"", line);
        st = err_csv(err, path, lineno, "header", vb, "must be id,x,y,r,vx,vy,omega");
      }
      have_header = 1;
      continue;
    }
    if (n >= 10000000L) {
      st = err_csv(err, path, lineno, "rows", "10000001", "at most 10000000 grains");
      break;
    }
    if (n == cap) {
      long nc = cap ? 2 * cap : 1024;
      int ok = 1;
      void *t;
#define GROW(a, T)                                  \
  if ((t = realloc(a, (size_t)nc * sizeof(T))))     \
    a = t;                                          \
  else                                              \
    ok = 0;
      GROW(g->id, int64_t) GROW(g->x, double) GROW(g->y, double) GROW(g->r, double)
      GROW(g->vx, double) GROW(g->vy, double) GROW(g->omega, double) GROW(lines, long)
#undef GROW
      if (!ok) {
        st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
        break;
      }
      cap = nc;
    }
    /* split on commas */
    char *fields[8];
    int nf = 0;
    char *q = line;
    for (;;) {
      if (nf < 8) fields[nf] = q;
      nf++;
      char *comma = strchr(q, ',');
      if (!comma) break;
      *comma = '\0';
      q = comma + 1;
    }
    if (nf != 7) {
      char vb[32];
      snprintf(vb, sizeof vb, "%d", nf);
      st = err_csv(err, path, lineno, "columns", vb, "must be 7 (id,x,y,r,vx,vy,omega)");
      break;
    }
    double v[7];
    char vq[80];
    for (int k = 0; k < 7 && !st; k++) {
      char *f = trim(fields[k]);
      char *end;
      errno = 0;
      if (k == 0) {
        long long id = strtoll(f, &end, 10);
        if (!f[0] || *end || errno)
          st = err_csv(err, path, lineno, "id", qv(vq, sizeof vq, f), "must be an integer");
        g->id[n] = id;
        v[0] = (double)id;
      } else {
        v[k] = strtod(f, &end);
        if (!f[0] || *end)
          st = err_csv(err, path, lineno, csv_cols[k], qv(vq, sizeof vq, f), "not a number");
        else if (!isfinite(v[k]))
          st = err_csv(err, path, lineno, csv_cols[k], f, "must be finite");
      }
    }
    if (st) break;
    char vb[64];
    fmt_double(vb, sizeof vb, v[3]);
    if (!(v[3] > 0)) {
      st = err_csv(err, path, lineno, "r", vb, "must be > 0");
      break;
    }
    g->x[n] = v[1], g->y[n] = v[2], g->r[n] = v[3];
    g->vx[n] = v[4], g->vy[n] = v[5], g->omega[n] = v[6];
    lines[n] = lineno;
    n++;
  }
  free(text);
  g->n = n;
  if (!st && !have_header) st = err_csv(err, path, lineno ? lineno : 1, "header", "(missing)", "empty file");
  if (!st && n == 0) st = err_csv(err, path, lineno, "rows", "0", "need at least one grain");
  /* ids: exactly 0..n-1, each once */
  long *first = NULL;
  if (!st) {
    first = malloc((size_t)n * sizeof *first);
    if (!first) st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
    for (long i = 0; i < n && first; i++) first[i] = -1;
  }
  for (long i = 0; i < n && !st; i++) {
    int64_t id = g->id[i];
    char ib[32];
    snprintf(ib, sizeof ib, "%lld", (long long)id);
    if (id < 0 || id >= n)
      st = err_csv(err, path, lines[i], "id", ib, "ids must be exactly 0..%ld (the file has %ld rows)",
                   n - 1, n);
    else if (first[id] >= 0)
      st = err_csv(err, path, lines[i], "id", ib, "duplicate id (first at line %ld)",
                   lines[first[id]]);
    else
      first[id] = i;
  }
  free(first);
  /* inside the container */
  for (long i = 0; i < n && !st; i++) {
    char xb[64], yb[64], rb[64], lb[64];
    fmt_double(xb, sizeof xb, g->x[i]);
    fmt_double(yb, sizeof yb, g->y[i]);
    fmt_double(rb, sizeof rb, g->r[i]);
    fmt_double(lb, sizeof lb, sc->width);
    /* a settled packing presses into the walls (overlap ~ m g H / k_n): up to 5 % of
     * the radius is a contact, beyond that the grain is outside */
    const double tol = 0.05 * g->r[i];
    if (g->x[i] - g->r[i] < -tol)
      st = err_csv(err, path, lines[i], "x", xb,
                   "grain outside the container (x - r < -0.05 r with r = %s)", rb);
    else if (g->x[i] + g->r[i] > sc->width + tol)
      st = err_csv(err, path, lines[i], "x", xb,
                   "grain outside the container (x + r > container.width + 0.05 r = %s + 0.05 r "
                   "with r = %s)",
                   lb, rb);
    else if (g->y[i] - g->r[i] < -tol)
      st = err_csv(err, path, lines[i], "y", yb,
                   "grain outside the container (y - r < -0.05 r with r = %s)", rb);
  }
  /* no two grains at the same centre (the contact normal would be undefined) */
  if (!st && n > 1) {
    struct pos_key *keys = malloc((size_t)n * sizeof *keys);
    if (!keys) st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
    for (long i = 0; i < n && keys; i++) keys[i] = (struct pos_key){g->x[i], g->y[i], i};
    if (keys) {
      qsort(keys, (size_t)n, sizeof *keys, cmp_key);
      for (long i = 1; i < n && !st; i++)
        if (keys[i].x == keys[i - 1].x && keys[i].y == keys[i - 1].y) {
          long a = keys[i - 1].row, b = keys[i].row;
          char xb[64], yb[64], pb[140];
          fmt_double(xb, sizeof xb, g->x[b]);
          fmt_double(yb, sizeof yb, g->y[b]);
          snprintf(pb, sizeof pb, "%s, %s", xb, yb);
          st = err_csv(err, path, lines[b], "x, y", pb, "same position as the grain at line %ld",
                       lines[a]);
        }
      free(keys);
    }
  }
  free(lines);
  if (st) init_free(g);
  return st;
}

/* ------------------------------------------------------------------ validation */

/* Range checks of every field (for a hand-built struct; parsing checked them already). */
static enum dl_status check_ranges(struct dl_error *err, const struct dl__ctx *c) {
  char rb[160];
  for (int k = 0; k < NFIELDS; k++) {
    const struct dl__field *f = &dl__fields[k];
    double v;
    switch (f->type) {
    case F_DOUBLE:
      v = *CFLD(c->sc, f, double);
      break;
    case F_LONG:
      v = (double)*CFLD(c->sc, f, long);
      break;
    case F_INT:
      v = *CFLD(c->sc, f, int);
      break;
    default:
      continue;
    }
    if (f->off == offsetof(struct dl_scene, n_grains) && c->sc->n_grains == 0 && c->sc->init.n == 0) {
      if (c->sc->grains_from) continue; /* the source's count, checked when the branch starts */
      return err_field(err, c, f->name, "missing: grains.count is required unless grains.file or grains.from is set");
    }
    if (f->off == offsetof(struct dl_scene, width) && v == 0)
      return err_field(err, c, f->name, "missing: container.width is required");
    const char *prob = range_problem(f, v, rb, sizeof rb);
    if (!prob && f->type == F_DOUBLE && !isfinite(v)) prob = "must be finite";
    if (prob) return err_field(err, c, f->name, "%s", prob);
  }
  if (c->sc->effects & ~(unsigned)DL_EFFECT_ALL)
    return err_field(err, c, "effects", "unknown effect bits");
  if (!!(c->sc->effects & DL_EFFECT_CLAMP) != !!c->sc->clamp_normal)
    return err_field(err, c, "contact.clamp_normal", "disagrees with the clamp bit of effects");
  for (int k = 0; k < NFIELDS; k++) { /* the choices: a known value, and its effect bit */
    const struct dl__field *f = &dl__fields[k];
    if (f->type != F_CHOICE) continue;
    const struct dl__choice *ch = field_choice(f);
    const int v = *CFLD(c->sc, f, int);
    if (!choice_name(ch, v)) {
      char list[160];
      size_t u = 0;
      list[0] = '\0';
      for (int q = 0; q < ch->n && u < sizeof list; q++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s\"%s\"", q ? ", " : "", ch->names[q]);
      return err_field(err, c, f->name, "not a %s (known: %s)", ch->noun, list);
    }
    if (!!(c->sc->effects & ch->bit) != (v == 1))
      return err_field(err, c, f->name, "disagrees with the %s bit of effects", ch->bitnoun);
  }
  return DL_OK;
}

/* Explicit grains (sc->init, from grains.file or filled in code): finite values, r > 0,
 * inside the container, no two at the same centre. The CSV reader checks the same with
 * line numbers; this catches grains a program put into the struct itself. Messages name
 * the grain ids: "(scene): grains.init = 3 grains: grains 1 and 2: same position (3, 0.5)". */
static enum dl_status check_init(struct dl_error *err, const struct dl__ctx *c) {
  const struct dl_scene *sc = c->sc;
  const struct dl_grains_init *g = &sc->init;
  char w[512];
  where(w, sizeof w, c->name, line_of(c, "grains.file"));
  if (g->n <= 0) return DL_OK;
  if (!g->id || !g->x || !g->y || !g->r || !g->vx || !g->vy || !g->omega)
    return dl_error_set(err, DL_ERR_SCENE, "%sgrains.init = %ld grains: an array is missing", w, g->n);
  for (long i = 0; i < g->n; i++) {
    long long id = (long long)g->id[i];
    if (!isfinite(g->x[i]) || !isfinite(g->y[i]) || !isfinite(g->r[i]) || !isfinite(g->vx[i]) ||
        !isfinite(g->vy[i]) || !isfinite(g->omega[i]))
      return dl_error_set(err, DL_ERR_SCENE, "%sgrains.init = %ld grains: grain %lld: a value is not finite",
                          w, g->n, id);
    if (!(g->r[i] > 0))
      return dl_error_set(err, DL_ERR_SCENE, "%sgrains.init = %ld grains: grain %lld: r = %g: must be > 0",
                          w, g->n, id, g->r[i]);
    const double tol = 0.05 * g->r[i]; /* wall contacts of a settled packing, as in the CSV */
    if (g->x[i] - g->r[i] < -tol || g->x[i] + g->r[i] > sc->width + tol || g->y[i] - g->r[i] < -tol)
      return dl_error_set(err, DL_ERR_SCENE,
                          "%sgrains.init = %ld grains: grain %lld at (%g, %g) with r = %g: outside the "
                          "container (-0.05 r <= x - r, x + r <= %g + 0.05 r, -0.05 r <= y - r)",
                          w, g->n, id, g->x[i], g->y[i], g->r[i], sc->width);
  }
  struct pos_key *keys = malloc((size_t)g->n * sizeof *keys);
  if (!keys) return dl_error_set(err, DL_ERR_NOMEM, "%sout of memory", w);
  for (long i = 0; i < g->n; i++) keys[i] = (struct pos_key){g->x[i], g->y[i], i};
  qsort(keys, (size_t)g->n, sizeof *keys, cmp_key);
  enum dl_status st = DL_OK;
  for (long i = 1; i < g->n && !st; i++)
    if (keys[i].x == keys[i - 1].x && keys[i].y == keys[i - 1].y)
      st = dl_error_set(err, DL_ERR_SCENE,
                        "%sgrains.init = %ld grains: grains %lld and %lld: same position (%g, %g) (the "
                        "contact normal is undefined)",
                        w, g->n, (long long)g->id[keys[i - 1].row], (long long)g->id[keys[i].row],
                        keys[i].x, keys[i].y);
  free(keys);
  return st;
}

/* Cross-field checks: combinations that cannot run or cannot mean what they say. */
static enum dl_status check_cross(struct dl_error *err, const struct dl__ctx *c) {
  struct dl_scene *sc = c->sc;
  char a[64], b[64];
  double dmax = 2.0 * max_radius(sc);
  if (!(sc->width > 2.0 * dmax)) {
    fmt_double(a, sizeof a, 2.0 * dmax);
    return err_field(err, c, "container.width",
                     "must be > 2 x the largest diameter = %s (the column must hold two grains "
                     "side by side)", a);
  }
  if (sc->init.n > 0 && sc->n_grains != sc->init.n)
    return err_field_at(err, c, "grains.count", "grains.file", "grains.file has %ld grains", sc->init.n);
  if (sc->grains_file && sc->grains_from)
    return err_field_at(err, c, "grains.from", "grains.file",
                     "give one of grains.file (a CSV of grains) and grains.from (a checkpoint to "
                     "branch from), not both");
  if (sc->grains_from && sc->deposit)
    return err_field_at(err, c, "deposition.enabled", "grains.from",
                     "must be false with grains.from (a branch starts from the source's "
                     "settled state: there is nothing to rain in)");
  if (!sc->deposit && !sc->grains_file && !sc->grains_from && sc->init.n == 0)
    return err_field(err, c, "deposition.enabled",
                     "needs grains.file or grains.from (with no rain-in, the grains must come "
                     "from a file or a checkpoint)");
  if (sc->deposit && sc->grains_file)
    return err_field_at(err, c, "deposition.enabled", "grains.file",
                     "set it to false with grains.file (the file gives the initial grains; "
                     "there is nothing to rain in)");
  if (sc->deposit && !(sc->effects & DL_EFFECT_GRAVITY))
    return err_field_at(err, c, "deposition.enabled", "effects", "rain-in needs \"gravity\" in effects");
  if (sc->deposit && sc->batch > sc->n_grains)
    return err_field_at(err, c, "deposition.batch", "grains.count", "must be <= grains.count = %ld", sc->n_grains);
  if (sc->snapshot_subframes >= sc->steps_per_cycle)
    return err_field_at(err, c, "output.snapshot_subframes", "cycling.steps_per_cycle",
                     "must be < cycling.steps_per_cycle = %ld", sc->steps_per_cycle);
  double lim = dl_scene_dt_limit(sc);
  if (!(sc->dt < lim)) {
    snprintf(a, sizeof a, "%.6g", lim);
    snprintf(b, sizeof b, "%.3g", 0.2 * lim);
    return err_field_at(err, c, "integration.dt", "contact.kn",
                     "must be < the stability limit %s (= 2/omega_max of the stiffest contact, the "
                     "smallest disk on a wall); dt <= %s (0.2 x limit) is advised", a, b);
  }
  return DL_OK;
}

enum dl_status dl_scene_validate(struct dl_scene *sc, struct dl_error *err) {
  if (!sc) return dl_error_set(err, DL_ERR_ARG, "dl_scene_validate: scene is NULL");
  config_t cfg;
  int have_cfg = 0;
  struct dl__ctx c = {sc->path ? sc->path : "(scene)", NULL, sc, sc->text};
  if (sc->text) {
    config_init(&cfg);
    if (config_read_string(&cfg, sc->text) == CONFIG_TRUE) {
      have_cfg = 1;
      c.cfg = &cfg;
    } else {
      config_destroy(&cfg);
    }
  }
  enum dl_status st = check_ranges(err, &c);
  if (!st) st = check_cross(err, &c);
  if (!st) st = check_init(err, &c);
  if (have_cfg) config_destroy(&cfg);
  return st;
}

/* ------------------------------------------------------------------ entry points */

/* Refuse @include: the stored scene text must be the whole scene. */
static enum dl_status check_no_include(const char *text, const char *name, struct dl_error *err) {
  unsigned line = 1;
  const char *p = text;
  while (*p) {
    const char *q = p;
    while (*q == ' ' || *q == '\t') q++;
    if (strncmp(q, "@include", 8) == 0) {
      const char *e = strchr(q, '\n');
      int len = e ? (int)(e - q) : (int)strlen(q);
      if (len > 0 && q[len - 1] == '\r') len--;
      return dl_error_set(err, DL_ERR_SCENE,
                          "%s:%u: %.*s: not supported (a scene must be one self-contained file: "
                          "its text is stored in checkpoints)", name, line, len > 200 ? 200 : len, q);
    }
    const char *e = strchr(p, '\n');
    if (!e) break;
    p = e + 1;
    line++;
  }
  return DL_OK;
}

static char *join_path(const char *dir, const char *file) {
  if (file[0] == '/' || !dir || !dir[0]) return strdup(file);
  size_t ld = strlen(dir), lf = strlen(file);
  char *out = malloc(ld + lf + 2);
  if (!out) return NULL;
  memcpy(out, dir, ld);
  size_t k = ld;
  if (dir[ld - 1] != '/') out[k++] = '/';
  memcpy(out + k, file, lf + 1);
  return out;
}

enum dl_status dl_scene_parse(const char *text, const char *name, const char *basedir,
                              struct dl_scene *sc, struct dl_error *err) {
  if (!sc) return dl_error_set(err, DL_ERR_ARG, "dl_scene_parse: scene is NULL");
  dl_scene_defaults(sc);
  if (!text) return dl_error_set(err, DL_ERR_ARG, "dl_scene_parse: text is NULL");
  if (!name) name = "(scene)";
  enum dl_status st = check_no_include(text, name, err);
  if (st) return st;

  sc->text = strdup(text);
  sc->path = strdup(name);
  if (!sc->text || !sc->path) {
    dl_scene_free(sc);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", name);
  }

  config_t cfg;
  config_init(&cfg);
  if (config_read_string(&cfg, text) != CONFIG_TRUE) {
    st = dl_error_set(err, DL_ERR_SCENE, "%s:%d: %s", name, config_error_line(&cfg),
                      config_error_text(&cfg) ? config_error_text(&cfg) : "parse error");
    goto fail;
  }
  struct dl__ctx c = {name, &cfg, sc, text};
  char set[NFIELDS];
  memset(set, 0, sizeof set);
  if ((st = parse_settings(err, &c, set))) goto fail;

  /* required fields */
  if (!set[field_index("effects")]) {
    st = dl_error_set(err, DL_ERR_SCENE,
                      "%s:1: effects = (missing): required, e.g. effects = [\"gravity\", "
                      "\"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];",
                      name);
    goto fail;
  }
  if (!set[field_index("container.width")]) {
    char w[512];
    where(w, sizeof w, name, line_of(&c, "container.width"));
    st = dl_error_set(err, DL_ERR_SCENE, "%scontainer.width = (missing): required (column width L [d])", w);
    goto fail;
  }
  if (!set[field_index("grains.count")] && !set[field_index("grains.file")] &&
      !set[field_index("grains.from")]) {
    char w[512];
    where(w, sizeof w, name, line_of(&c, "grains.count"));
    st = dl_error_set(err, DL_ERR_SCENE,
                      "%sgrains.count = (missing): required unless grains.file or grains.from is set", w);
    goto fail;
  }
  if (sc->grains_file && sc->grains_from) {
    char w[512];
    where(w, sizeof w, name, line_of(&c, "grains.from"));
    st = dl_error_set(err, DL_ERR_SCENE,
                      "%sgrains.from = \"%.200s\": give one of grains.file (a CSV of grains) and "
                      "grains.from (a checkpoint to branch from), not both", w, sc->grains_from);
    goto fail;
  }
  sc->grains_set = (set[field_index("grains.count")] ? DL_GRAINS_SET_COUNT : 0u) |
                   (set[field_index("grains.diameter")] ? DL_GRAINS_SET_DIAMETER : 0u) |
                   (set[field_index("grains.polydispersity")] ? DL_GRAINS_SET_POLYDISPERSITY : 0u) |
                   (set[field_index("grains.density")] ? DL_GRAINS_SET_DENSITY : 0u) |
                   (set[field_index("grains.seed")] ? DL_GRAINS_SET_SEED : 0u);
  /* a branch: the source checkpoint is read when the run starts (dl_sim_create), not here,
   * so that a branched run resumes from its own checkpoints without the source. The
   * default of deposition.enabled is false there (an explicit true is refused below). */
  if (sc->grains_from) {
    char *full = join_path(basedir, sc->grains_from);
    if (!full) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", name);
      goto fail;
    }
    free(sc->grains_from);
    sc->grains_from = full;
    if (!set[field_index("deposition.enabled")]) sc->deposit = 0;
  }
  if (sc->clamp_normal) sc->effects |= DL_EFFECT_CLAMP;
  for (int k = 0; k < NFIELDS; k++) /* contact.slip, contact.kt_scaling: their effect bits */
    if (dl__fields[k].type == F_CHOICE && *CFLD(sc, &dl__fields[k], int) == 1)
      sc->effects |= field_choice(&dl__fields[k])->bit;

  /* grains from a file: resolve the path, read and check the rows */
  if (sc->grains_file) {
    char *full = join_path(basedir, sc->grains_file);
    if (!full) {
      st = dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", name);
      goto fail;
    }
    free(sc->grains_file);
    sc->grains_file = full;
    if (!(sc->width > 0)) { /* checked by the range pass, but the CSV check needs it */
      st = err_field(err, &c, "container.width", "must be > 0");
      goto fail;
    }
    if ((st = read_grains_csv(sc, full, err))) {
      if (st == DL_ERR_IO) {
        char w[512], msg[DL_ERROR_MSG_MAX];
        where(w, sizeof w, name, line_of(&c, "grains.file"));
        size_t lf = strlen(full); /* drop read_file's "PATH: ": the path is quoted already */
        const char *m = err->msg;
        if (strncmp(m, full, lf) == 0 && m[lf] == ':' && m[lf + 1] == ' ') m += lf + 2;
        snprintf(msg, sizeof msg, "%s", m);
        dl_error_set(err, DL_ERR_IO, "%sgrains.file = \"%.200s\": %s", w, full, msg);
      }
      goto fail;
    }
    if (!set[field_index("grains.count")]) sc->n_grains = sc->init.n;
  }

  /* defaults that follow other fields */
  if (!set[field_index("container.wall_friction")]) sc->wall_friction = sc->mu;
  if (!set[field_index("deposition.spin_drag")]) sc->spin_drag = sc->drag;
  if (!set[field_index("deposition.batch")]) {
    double rows = floor(4.0 * sc->width / sc->diameter);
    long b = rows < 1 ? 1 : (rows > 1e7 ? 10000000L : (long)rows);
    if (b > sc->n_grains) b = sc->n_grains;
    sc->batch = b < 1 ? 1 : b;
  }
  if (!set[field_index("integration.dt")]) {
    double tc = dl_scene_collision_time(sc);
    if (!isfinite(tc)) {
      st = err_field(err, &c, "contact.eta",
                     "two mean disks are overdamped (omega^2 = k/m - gamma^2 <= 0), so the "
                     "default dt = t_c/50 is undefined: set integration.dt");
      goto fail;
    }
    sc->dt = tc / 50.0;
  }

  if ((st = check_ranges(err, &c))) goto fail;
  if ((st = check_cross(err, &c))) goto fail;
  config_destroy(&cfg);
  return DL_OK;

fail:
  config_destroy(&cfg);
  dl_scene_free(sc);
  return st;
}

enum dl_status dl_scene_load(const char *path, struct dl_scene *sc, struct dl_error *err) {
  if (!sc) return dl_error_set(err, DL_ERR_ARG, "dl_scene_load: scene is NULL");
  dl_scene_defaults(sc);
  if (!path) return dl_error_set(err, DL_ERR_ARG, "dl_scene_load: path is NULL");
  char *text = NULL;
  size_t len = 0;
  enum dl_status st = read_file(path, &text, &len, err, "scene file");
  if (st) return st;
  if (memchr(text, '\0', len)) {
    free(text);
    return dl_error_set(err, DL_ERR_SCENE, "%s: contains a NUL byte (not a text file)", path);
  }
  char *dir = strdup(path);
  if (!dir) {
    free(text);
    return dl_error_set(err, DL_ERR_NOMEM, "%s: out of memory", path);
  }
  char *slash = strrchr(dir, '/');
  if (slash)
    slash[slash == dir ? 1 : 0] = '\0';
  else
    dir[0] = '\0';
  st = dl_scene_parse(text, path, dir, sc, err);
  free(dir);
  free(text);
  return st;
}

/* ------------------------------------------------------------------ diff */

static int init_equal(const struct dl_grains_init *a, const struct dl_grains_init *b) {
  if (a->n != b->n) return 0;
  if (a->n == 0) return 1;
  size_t n = (size_t)a->n;
  return !memcmp(a->id, b->id, n * sizeof *a->id) && !memcmp(a->x, b->x, n * sizeof(double)) &&
         !memcmp(a->y, b->y, n * sizeof(double)) && !memcmp(a->r, b->r, n * sizeof(double)) &&
         !memcmp(a->vx, b->vx, n * sizeof(double)) && !memcmp(a->vy, b->vy, n * sizeof(double)) &&
         !memcmp(a->omega, b->omega, n * sizeof(double));
}

/* Two spellings of one file: equal after dropping "./" parts, or the same real path. */
static const char *skip_dots(const char *p) {
  while (p[0] == '.' && p[1] == '/') {
    p += 2;
    while (*p == '/') p++;
  }
  return p;
}
static int same_path(const char *a, const char *b) {
  if (!strcmp(skip_dots(a), skip_dots(b))) return 1;
  char ra[PATH_MAX], rb[PATH_MAX];
  return realpath(a, ra) && realpath(b, rb) && !strcmp(ra, rb);
}

int dl_scene_physics_diff(const struct dl_scene *a, const struct dl_scene *b, char *buf,
                          unsigned long bufsize) {
  int count = 0;
  size_t used = 0;
  if (buf && bufsize) buf[0] = '\0';
  for (int k = 0; k < NFIELDS; k++) {
    const struct dl__field *f = &dl__fields[k];
    if (!f->physics) continue;
    int differ = 0;
    switch (f->type) {
    case F_DOUBLE:
      differ = memcmp(CFLD(a, f, double), CFLD(b, f, double), sizeof(double)) != 0;
      break;
    case F_LONG:
      differ = *CFLD(a, f, long) != *CFLD(b, f, long);
      break;
    case F_INT:
    case F_BOOL:
    case F_CHOICE:
      differ = *CFLD(a, f, int) != *CFLD(b, f, int);
      break;
    case F_U64:
      differ = *CFLD(a, f, uint64_t) != *CFLD(b, f, uint64_t);
      break;
    case F_STRING:
      if (f->off == offsetof(struct dl_scene, grains_from)) /* the source, by its path */
        differ = !!a->grains_from != !!b->grains_from ||
                 (a->grains_from && !same_path(a->grains_from, b->grains_from));
      else /* grains.file: the grains it gave, not where the file lies */
        differ = !init_equal(&a->init, &b->init);
      break;
    case F_EFFECTS: { /* the bits of contact.clamp_normal, .slip, .kt_scaling are theirs */
      const unsigned own = DL_EFFECT_CLAMP | DL_EFFECT_SLIP_NEVER | DL_EFFECT_KT_REFF;
      differ = (a->effects & ~own) != (b->effects & ~own);
      break;
    }
    }
    if (!differ) continue;
    count++;
    if (buf && bufsize && used < bufsize) {
      int w = snprintf(buf + used, bufsize - used, "%s%s", used ? ", " : "", f->name);
      if (w > 0) used += (size_t)w;
    }
  }
  return count;
}
