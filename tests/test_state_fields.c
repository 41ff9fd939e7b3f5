/* test_state_fields.c — the state field table (src/state_fields.h) against the struct it
 * describes and the document that describes it:
 *   - names: non-empty, unique, usable as dataset names;
 *   - each row's kind, file element type, C type and count agree (what the digest, writer
 *     and reader assume of a kind); one scene text row, not state; since in
 *     1..DL_CHECKPOINT_SCHEMA_VERSION;
 *   - order: the scalars first, the memory order before the arrays that need it, the
 *     count scalars (n, npair, acc_nslices) present;
 *   - the struct: every row's member lies inside the state group of struct dl_sim,
 *     aligned, no two rows overlap, and the rows with the two unsaved members (cap,
 *     pair_cap) cover the whole group but alignment padding, so a member added to
 *     struct dl__state without a row fails;
 *   - each row on a member of the group (listed here by name) of the size its C type
 *     gives, and each member but the capacities in one row;
 *   - per-grain arrays: the wall springs have one component per wall, every other
 *     per-grain array one;
 *   - restart/SCHEMA.md's dataset table lists exactly the table's datasets, each once,
 *     with its row's element type and shape. */
#include <stdalign.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dilato/checkpoint.h"
#include "dl_test.h"
#include "sim.h"
#include "state_fields.h"

static const char *elem_name(enum dl__ck_elem e) {
  return e == CKE_I64 ? "int64" : e == CKE_F64 ? "float64" : e == CKE_U8 ? "uint8" : "?";
}

/* Bytes and alignment of the struct dl_sim member of row f (0: the row has none, or a
 * scalar of a C type no scalar can have). */
static size_t member_size(const struct dl__ckfield *f, size_t *align) {
  *align = 0;
  if (f->kind == CK_TEXT) return 0;
  if (f->kind != CK_SCALAR) { /* a pointer to the array (or to the generator) */
    *align = alignof(void *);
    return sizeof(void *);
  }
  switch (f->ctype) {
  case C_INT: *align = alignof(int); return sizeof(int);
  case C_LONG: *align = alignof(long); return sizeof(long);
  case C_I64: *align = alignof(int64_t); return sizeof(int64_t);
  case C_DBL: *align = alignof(double); return sizeof(double);
  default: return 0;
  }
}

/* The count expression of row f, as the table writes it. */
static void want_count(const struct dl__ckfield *f, char *buf, size_t size) {
  switch (f->kind) {
  case CK_SCALAR: snprintf(buf, size, "1"); break;
  case CK_ORDER: snprintf(buf, size, "n"); break;
  case CK_GRAIN:
    if (f->ncomp == 1)
      snprintf(buf, size, "n");
    else
      snprintf(buf, size, "n x %d", f->ncomp);
    break;
  case CK_PAIRID:
  case CK_PAIR: snprintf(buf, size, "npair"); break;
  case CK_SLICE: snprintf(buf, size, "acc_nslices"); break;
  case CK_RNG: snprintf(buf, size, "gsl_rng_size"); break;
  case CK_TEXT: snprintf(buf, size, "strlen"); break;
  }
}

static const struct dl__ckfield *find(const char *name) {
  for (size_t q = 0; q < dl__nckfields; q++)
    if (!strcmp(dl__ckfields[q].name, name)) return &dl__ckfields[q];
  return NULL;
}

static void test_rows(void) {
  DL_CHECK(dl__nckfields > 0);
  int ntext = 0;
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *f = &dl__ckfields[q];
    DL_CHECK_MSG(f->name && f->name[0] && !strchr(f->name, '/') && !strchr(f->name, '`'),
                 "row %zu: a bad dataset name", q);
    if (!f->name) continue;
    for (size_t r = q + 1; r < dl__nckfields; r++)
      DL_CHECK_MSG(strcmp(f->name, dl__ckfields[r].name), "'%s' is in the table twice (rows %zu, %zu)", f->name,
                   q, r);
    DL_CHECK_MSG(f->since >= 1 && f->since <= DL_CHECKPOINT_SCHEMA_VERSION,
                 "'%s': since = %d is not a schema version 1..%d", f->name, f->since, DL_CHECKPOINT_SCHEMA_VERSION);
    DL_CHECK_MSG(f->units && f->doc && f->count && f->doc[0], "'%s': units, doc or count missing", f->name);
    /* what the walkers of a kind take for granted */
    int ok = 0;
    switch (f->kind) {
    case CK_SCALAR:
      ok = (f->elem == CKE_F64 && f->ctype == C_DBL) ||
           (f->elem == CKE_I64 && (f->ctype == C_INT || f->ctype == C_LONG || f->ctype == C_I64));
      break;
    case CK_ORDER: ok = f->elem == CKE_I64 && f->ctype == C_I64; break;
    case CK_GRAIN:
    case CK_PAIR:
    case CK_SLICE: ok = f->elem == CKE_F64 && f->ctype == C_DBL; break;
    case CK_PAIRID: ok = f->elem == CKE_I64 && f->ctype == C_I32; break;
    case CK_RNG: ok = f->elem == CKE_U8 && f->ctype == C_NONE; break;
    case CK_TEXT:
      ok = f->elem == CKE_U8 && f->ctype == C_NONE && (f->flags & CKF_META) && f->off == 0;
      ntext++;
      break;
    }
    DL_CHECK_MSG(ok, "'%s': kind %d with element %s and C type %d do not go together", f->name, (int)f->kind,
                 elem_name(f->elem), (int)f->ctype);
    DL_CHECK_MSG(f->kind == CK_TEXT || !(f->flags & CKF_META), "'%s': only the scene text is not state", f->name);
    DL_CHECK_MSG(f->ncomp >= 1 && (f->kind == CK_GRAIN || f->ncomp == 1), "'%s': ncomp = %d", f->name, f->ncomp);
    char cnt[64];
    want_count(f, cnt, sizeof cnt);
    DL_CHECK_MSG(f->count && !strcmp(f->count, cnt), "'%s': count \"%s\", its kind and ncomp say \"%s\"",
                 f->name, f->count ? f->count : "(null)", cnt);
  }
  DL_CHECK_MSG(ntext == 1, "%d scene text rows", ntext);
}

/* The loader reads the scalars first and sizes everything else from them; the per-grain
 * and pair arrays are put in place through the memory order, so it comes before them. */
static void test_order(void) {
  size_t last_scalar = 0, first_array = dl__nckfields, order = dl__nckfields, first_user = dl__nckfields;
  for (size_t q = 0; q < dl__nckfields; q++) {
    const enum dl__ck_kind k = dl__ckfields[q].kind;
    if (k == CK_SCALAR) last_scalar = q;
    else if (first_array == dl__nckfields) first_array = q;
    if (k == CK_ORDER) order = q;
    if ((k == CK_GRAIN || k == CK_PAIRID || k == CK_PAIR) && first_user == dl__nckfields) first_user = q;
  }
  DL_CHECK_MSG(last_scalar < first_array, "a scalar (row %zu) after an array (row %zu)", last_scalar, first_array);
  DL_CHECK_MSG(order < first_user, "the memory order (row %zu) after an array that needs it (row %zu)", order,
               first_user);
  const char *counts[] = {"n", "npair", "acc_nslices"};
  const size_t offs[] = {offsetof(struct dl_sim, state.n), offsetof(struct dl_sim, state.npair),
                         offsetof(struct dl_sim, state.acc_nslices)};
  for (int k = 0; k < 3; k++) {
    const struct dl__ckfield *f = find(counts[k]);
    DL_CHECK_MSG(f && f->kind == CK_SCALAR && f->off == offs[k] && f->need == 0 && f->since == 1,
                 "the count '%s' is not the scalar of state.%s in every file", counts[k], counts[k]);
  }
}

struct range {
  size_t lo, hi, align;
  const char *name;
};
static int range_cmp(const void *a, const void *b) {
  const struct range *x = a, *y = b;
  return x->lo < y->lo ? -1 : x->lo > y->lo;
}
static size_t round_up(size_t v, size_t a) { return a ? (v + a - 1) / a * a : v; }

static void test_struct(void) {
  const size_t g0 = offsetof(struct dl_sim, state), g1 = g0 + sizeof(struct dl__state);
  struct range *r = calloc(dl__nckfields + 2, sizeof *r);
  size_t nr = 0;
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *f = &dl__ckfields[q];
    size_t al;
    const size_t sz = member_size(f, &al);
    if (f->kind == CK_TEXT) continue; /* the scene text: no member of the state group */
    DL_CHECK_MSG(sz > 0, "'%s': a scalar of C type %d", f->name, (int)f->ctype);
    if (!sz) continue;
    DL_CHECK_MSG(f->off >= g0 && f->off + sz <= g1,
                 "'%s': offset %zu size %zu is outside the state group [%zu, %zu) of struct dl_sim", f->name, f->off,
                 sz, g0, g1);
    DL_CHECK_MSG(f->off % al == 0, "'%s': offset %zu is not aligned for its C type (%zu)", f->name, f->off, al);
    r[nr++] = (struct range){f->off, f->off + sz, al, f->name};
  }
  /* the two members that are not saved (sim.h: the capacities of the arrays) */
  r[nr++] = (struct range){offsetof(struct dl_sim, state.cap), offsetof(struct dl_sim, state.cap) + sizeof(long),
                           alignof(long), "cap (not saved)"};
  r[nr++] = (struct range){offsetof(struct dl_sim, state.pair_cap),
                           offsetof(struct dl_sim, state.pair_cap) + sizeof(long), alignof(long),
                           "pair_cap (not saved)"};
  qsort(r, nr, sizeof *r, range_cmp);
  DL_CHECK_MSG(nr > 0 && r[0].lo == g0, "the state group's first %zu bytes are in no row", nr ? r[0].lo - g0 : 0);
  for (size_t k = 0; k + 1 < nr; k++) {
    DL_CHECK_MSG(r[k].hi <= r[k + 1].lo, "'%s' [%zu, %zu) and '%s' [%zu, %zu) overlap", r[k].name, r[k].lo,
                 r[k].hi, r[k + 1].name, r[k + 1].lo, r[k + 1].hi);
    DL_CHECK_MSG(r[k].hi > r[k + 1].lo || round_up(r[k].hi, r[k + 1].align) == r[k + 1].lo,
                 "bytes [%zu, %zu) of the state group between '%s' and '%s' are in no row (a member without a "
                 "row in state_fields.c?)", r[k].hi - g0, r[k + 1].lo - g0, r[k].name, r[k + 1].name);
  }
  if (nr > 0)
    DL_CHECK_MSG(round_up(r[nr - 1].hi, alignof(struct dl__state)) == g1,
                 "bytes [%zu, %zu) at the end of the state group are in no row", r[nr - 1].hi - g0, g1 - g0);
  free(r);
}

/* The members of the state group by name, with their own sizes: each row must sit on one
 * of them with the size its C type gives (a long saved as an int would fit the layout
 * checks above), and each member but the capacities must have a row. */
struct member {
  const char *name;
  size_t off, size;
};
#define M(f) {#f, offsetof(struct dl_sim, state.f), sizeof(((struct dl_sim *)0)->state.f)}
static const struct member members[] = {
  M(n), M(npair), M(step), M(stage), M(stage_step), M(cycle_step0), M(inserted), M(batch_step),
  M(last_build), M(s_build), M(ncontact), M(acc_nslices), M(acc_samples), M(max_overlap), M(energy_on),
  M(energy_step0), M(energy_drive), M(energy_damp), M(energy_tpair), M(energy_twall), M(energy_drag),
  M(energy_tdpair), M(energy_tdwall),
  M(id), M(x), M(y), M(vx), M(vy), M(w), M(fx), M(fy), M(tq), M(r0), M(m), M(xref), M(yref), M(zw),
  M(pi), M(pj), M(zeta), M(acc_sxx), M(acc_syy), M(acc_sxy), M(rng),
};
#undef M

static void test_members(void) {
  const size_t nm = sizeof members / sizeof members[0];
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *f = &dl__ckfields[q];
    if (f->kind == CK_TEXT) continue;
    size_t al;
    const size_t sz = member_size(f, &al);
    const struct member *m = NULL;
    for (size_t k = 0; k < nm; k++)
      if (members[k].off == f->off) m = &members[k];
    DL_CHECK_MSG(m != NULL, "'%s': offset %zu is no member of the state group this test knows", f->name,
                 f->off - offsetof(struct dl_sim, state));
    if (m)
      DL_CHECK_MSG(m->size == sz, "'%s': state.%s has %zu bytes, the row's C type %zu", f->name, m->name, m->size,
                   sz);
  }
  for (size_t k = 0; k < nm; k++) {
    int rows = 0;
    for (size_t q = 0; q < dl__nckfields; q++)
      rows += dl__ckfields[q].kind != CK_TEXT && dl__ckfields[q].off == members[k].off;
    DL_CHECK_MSG(rows == 1, "state.%s is in %d rows of the field table", members[k].name, rows);
  }
}

/* One wall spring per wall (floor, left, right: force.c, the wall kernels); every other
 * per-grain array has one value per grain. */
static void test_components(void) {
  int seen_zw = 0;
  for (size_t q = 0; q < dl__nckfields; q++) {
    const struct dl__ckfield *f = &dl__ckfields[q];
    if (f->kind != CK_GRAIN) continue;
    const int want = !strcmp(f->name, "zw") ? 3 : 1;
    seen_zw |= want == 3;
    DL_CHECK_MSG(f->ncomp == want, "'%s': ncomp = %d, the state has %d per grain", f->name, f->ncomp, want);
  }
  const struct dl__ckfield *zw = find("zw");
  DL_CHECK_MSG(seen_zw && zw && zw->off == offsetof(struct dl_sim, state.zw), "the wall springs are not a row");
}

/* ---- restart/SCHEMA.md ---- */
struct doc_row {
  char name[64], type[32], shape[64];
};

static void trim(char *s) {
  size_t a = 0, l = strlen(s);
  while (s[a] == ' ') a++;
  while (l > a && (s[l - 1] == ' ' || s[l - 1] == '\n' || s[l - 1] == '\r')) l--;
  memmove(s, s + a, l - a);
  s[l - a] = '\0';
}

/* Cell k (0-based) of a table line "| a | b | ..." into out. */
static int cell(const char *line, int k, char *out, size_t size) {
  const char *p = line;
  for (int j = 0; j <= k; j++) {
    p = strchr(p, '|');
    if (!p) return 0;
    p++;
  }
  const char *e = strchr(p, '|');
  if (!e) return 0;
  size_t l = (size_t)(e - p) < size - 1 ? (size_t)(e - p) : size - 1;
  memcpy(out, p, l);
  out[l] = '\0';
  trim(out);
  return 1;
}

/* Every dataset named in the first column of the table under "## Datasets" (a row may
 * name several: `x`, `y`), with its type and shape columns. */
static size_t read_schema(const char *path, struct doc_row *rows, size_t cap) {
  FILE *fp = fopen(path, "r");
  DL_CHECK_MSG(fp != NULL, "cannot open %s", path);
  if (!fp) return 0;
  char line[4096];
  int in = 0, header = 0;
  size_t n = 0;
  while (fgets(line, sizeof line, fp)) {
    if (!strncmp(line, "## ", 3)) {
      if (in) break;
      trim(line);
      in = !strcmp(line, "## Datasets");
      continue;
    }
    if (!in || line[0] != '|') continue;
    char first[1024], type[32], shape[64];
    if (!cell(line, 0, first, sizeof first) || !cell(line, 1, type, sizeof type) ||
        !cell(line, 2, shape, sizeof shape))
      continue;
    if (!strcmp(first, "dataset")) {
      header = 1;
      continue;
    }
    if (first[0] != '`') continue; /* the |---| rule */
    for (const char *p = first; (p = strchr(p, '`'));) {
      const char *e = strchr(p + 1, '`');
      if (!e) break;
      if (n < cap) {
        size_t l = (size_t)(e - p - 1) < sizeof rows[n].name - 1 ? (size_t)(e - p - 1) : sizeof rows[n].name - 1;
        memcpy(rows[n].name, p + 1, l);
        rows[n].name[l] = '\0';
        snprintf(rows[n].type, sizeof rows[n].type, "%s", type);
        snprintf(rows[n].shape, sizeof rows[n].shape, "%s", shape);
      }
      n++;
      p = e + 1;
    }
  }
  fclose(fp);
  DL_CHECK_MSG(header, "%s: no dataset table under \"## Datasets\"", path);
  DL_CHECK_MSG(n <= cap, "%s: more than %zu datasets", path, cap);
  return n < cap ? n : cap;
}

static void test_schema_md(void) {
  const char *src = getenv("DILATO_SOURCE_DIR");
  char path[4096];
  snprintf(path, sizeof path, "%s/restart/SCHEMA.md", src ? src : "..");
  struct doc_row rows[256];
  const size_t n = read_schema(path, rows, sizeof rows / sizeof rows[0]);
  DL_CHECK_MSG(n > 0, "%s: no datasets read", path);
  for (size_t k = 0; k < n; k++) {
    for (size_t j = k + 1; j < n; j++)
      DL_CHECK_MSG(strcmp(rows[k].name, rows[j].name), "SCHEMA.md lists '%s' twice", rows[k].name);
    const struct dl__ckfield *f = find(rows[k].name);
    DL_CHECK_MSG(f != NULL, "SCHEMA.md lists '%s', which is no row of the field table", rows[k].name);
    if (!f) continue;
    DL_CHECK_MSG(!strcmp(rows[k].type, elem_name(f->elem)), "'%s': SCHEMA.md says %s, the table %s", f->name,
                 rows[k].type, elem_name(f->elem));
    char shape[64];
    if (f->kind == CK_GRAIN && f->ncomp > 1)
      snprintf(shape, sizeof shape, "[n][%d]", f->ncomp);
    else
      snprintf(shape, sizeof shape, "[%s]", f->count);
    DL_CHECK_MSG(!strcmp(rows[k].shape, shape), "'%s': SCHEMA.md's shape %s, the table's %s", f->name,
                 rows[k].shape, shape);
  }
  for (size_t q = 0; q < dl__nckfields; q++) {
    int listed = 0;
    for (size_t k = 0; k < n; k++) listed |= !strcmp(rows[k].name, dl__ckfields[q].name);
    DL_CHECK_MSG(listed, "'%s' is a row of the field table but not in SCHEMA.md's dataset table",
                 dl__ckfields[q].name);
  }
}

int main(void) {
  test_rows();
  test_order();
  test_struct();
  test_members();
  test_components();
  test_schema_md();
  DL_TEST_MAIN_END();
}
