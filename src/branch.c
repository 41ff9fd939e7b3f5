/* branch.c — a run that starts from the saved state of another run (`grains.from`).
 *
 * The paper's protocol is one deposited packing and many amplitudes. A scene with
 * grains.from = "RUN/restart/ckpt-….h5" (or a run folder RUN: its newest valid checkpoint)
 * starts from everything that checkpoint holds:
 * grains (rest radii, masses, positions, velocities, spins, last forces and torques),
 * the tangential springs of pairs and walls, the Verlet list with its reference
 * positions and memory order, the RNG and the protocol position (step, stage, cycle).
 * Nothing is moved, lifted or re-seated. The new scene's physics (contact law, dt,
 * cycling, effects) applies from the branch point on; run length and output are its own.
 *
 * What must agree with the source, checked here with a message naming the field:
 * the grains (count, mean diameter, density, and polydispersity and seed where the
 * branch states them), the container width, and the friction effect (it decides whether
 * the pair springs exist). The source must have finished its deposition. A branch that
 * changes the cycle (amplitude, steps per cycle, dt or the dilation effect) must start at
 * a cycle boundary: the source must be at phase 0 (a deposited packing always is), and
 * the cycle count carries over. A changed skin rebuilds the Verlet list at the branch.
 *
 * With every physics field equal (and the same skin), the branch continues the source
 * bit for bit: the state is loaded exactly as a resume loads it (tests/test_branch.c).
 *
 * Provenance: the branch's scene text (stored in its checkpoints and its series) gets
 * comment lines "# dilato branch: …" naming the source file, its step, cycle and state
 * hash, the code that wrote it and the physics fields that differ, then the source's own
 * provenance lines if it is a branch too ("# dilato branch: the source's: …"). libconfig ignores
 * comments, so they change nothing in the run; a resume keeps them (restart/checkpoint.c).
 *
 * This file reads no file: the run layer (src/run.c, dl_sim_create) finds the source
 * checkpoint, loads it and hands the loaded state here (dl__branch_apply). */
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "contact_law.h"
#include "force.h"
#include "sim.h"

static int dl__same_double(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* "the branch's 1 (default) vs the source's 1.2" */
static enum dl_status dl__branch_refuse(struct dl_error *err, const struct dl_scene *sc,
                                        const char *field, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static enum dl_status dl__branch_refuse(struct dl_error *err, const struct dl_scene *sc,
                                        const char *field, const char *fmt, ...) {
  char what[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  return dl_error_set(err, DL_ERR_MISMATCH, "%s: %s: cannot branch from grains.from = \"%.300s\": %s",
                      sc->path ? sc->path : "(scene)", field, sc->grains_from, what);
}

/* The state of the source must be usable as the start of the branch. */
static enum dl_status dl__branch_check(const struct dl_scene *sc, const struct dl_sim *src,
                                       struct dl_error *err) {
  const struct dl_scene *ss = &src->scene;
  if (src->state.stage == DL_STAGE_DEPOSIT)
    return dl__branch_refuse(err, sc, "grains.from",
                             "the source is still depositing (step %" PRId64 ", %ld of %ld grains "
                             "inserted): branch from a checkpoint written after it settled",
                             src->state.step, src->state.inserted, src->derived.n_total);
  if (src->state.n != src->derived.n_total)
    return dl__branch_refuse(err, sc, "grains.from", "the source holds %ld of its %ld grains",
                             src->state.n, src->derived.n_total);
  if ((sc->grains_set & DL_GRAINS_SET_COUNT) && sc->n_grains != src->state.n)
    return dl__branch_refuse(err, sc, "grains.count", "%ld here, but the source holds %ld grains",
                             sc->n_grains, src->state.n);
  if (!dl__same_double(sc->diameter, ss->diameter))
    return dl__branch_refuse(err, sc, "grains.diameter",
                             "%.17g here%s, %.17g in the source (the contact law scales with it): "
                             "set grains.diameter = %.17g", sc->diameter,
                             (sc->grains_set & DL_GRAINS_SET_DIAMETER) ? "" : " (default)",
                             ss->diameter, ss->diameter);
  if (!dl__same_double(sc->density, ss->density))
    return dl__branch_refuse(err, sc, "grains.density", "%.17g here%s, %.17g in the source (the masses "
                             "are the source's)", sc->density,
                             (sc->grains_set & DL_GRAINS_SET_DENSITY) ? "" : " (default)", ss->density);
  if ((sc->grains_set & DL_GRAINS_SET_POLYDISPERSITY) && !dl__same_double(sc->polydispersity, ss->polydispersity))
    return dl__branch_refuse(err, sc, "grains.polydispersity",
                             "%.17g here, %.17g in the source (the grains are the source's: leave it out)",
                             sc->polydispersity, ss->polydispersity);
  if ((sc->grains_set & DL_GRAINS_SET_SEED) && sc->seed != ss->seed)
    return dl__branch_refuse(err, sc, "grains.seed",
                             "%llu here, %llu in the source (the grains are the source's: leave it out)",
                             (unsigned long long)sc->seed, (unsigned long long)ss->seed);
  if (!dl__same_double(sc->width, ss->width))
    return dl__branch_refuse(err, sc, "container.width", "%.17g here, %.17g in the source", sc->width,
                             ss->width);
  if ((sc->effects ^ ss->effects) & DL_EFFECT_FRICTION)
    return dl__branch_refuse(err, sc, "effects",
                             "\"friction\" is %s here and %s in the source (the pair springs of the "
                             "state depend on it)", (sc->effects & DL_EFFECT_FRICTION) ? "on" : "off",
                             (ss->effects & DL_EFFECT_FRICTION) ? "on" : "off");
  for (long k = 0; k < src->state.n; k++) { /* the limit of the scene was for its nominal radii */
    if (!(src->state.r0[k] > 0))
      return dl__branch_refuse(err, sc, "grains.from", "grain %" PRId64 " has rest radius %g",
                               src->state.id[k], src->state.r0[k]);
  }
  return DL_OK;
}

/* Does the branch change the dilation cycle of the source? */
static int dl__cycle_changes(const struct dl_scene *a, const struct dl_scene *b) {
  return a->steps_per_cycle != b->steps_per_cycle || !dl__same_double(a->amplitude, b->amplitude) ||
         !dl__same_double(a->dt, b->dt) ||
         ((a->effects ^ b->effects) & DL_EFFECT_DILATION) != 0;
}

/* The physics fields the branch changes, as "contact.kt, cycling.amplitude": those that
 * act from the branch point on (the deposition settings and the drag effect do not once
 * the source settled, except relax_steps while it relaxes; grains.from is the branch). */
static void dl__branch_changed(const struct dl_scene *src, const struct dl_scene *br, int stage,
                               char *buf, size_t size) {
  char all[2048];
  dl_scene_physics_diff(src, br, all, sizeof all);
  size_t used = 0;
  buf[0] = '\0';
  for (char *tok = strtok(all, ", "); tok; tok = strtok(NULL, ", ")) {
    if (!strcmp(tok, "grains.from")) continue;
    if (!strcmp(tok, "effects") && !((src->effects ^ br->effects) & ~(unsigned)DL_EFFECT_DRAG)) continue;
    if (!strncmp(tok, "deposition.", 11) && !(stage == DL_STAGE_RELAX && !strcmp(tok, "deposition.relax_steps")))
      continue;
    int w = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", tok);
    if (w < 0 || (size_t)w >= size - used) break;
    used += (size_t)w;
  }
}

/* The scene text of the branch: the file's text and the provenance comment lines (where:
 * the source checkpoint's absolute path; writer: the code that wrote it). */
static char *dl__branch_text(const struct dl_scene *sc, const char *where, const char *writer,
                             const struct dl_sim *src, const char *changed) {
  const char *base = sc->text ? sc->text : "";
  const size_t lb = strlen(base);
  /* the source's own provenance, when it is a branch too: its lines, marked as the source's */
  const char *anc = src->scene.text ? strstr(src->scene.text, DL__BRANCH_MARK) : NULL;
  size_t la = 0;
  char *ancestry = NULL;
  if (anc) {
    la = strlen(anc) + 64 * 4;
    ancestry = malloc(la);
    if (!ancestry) return NULL;
    size_t used = 0;
    for (const char *l = anc; l && *l;) {
      const char *e = strchr(l, '\n');
      size_t n = e ? (size_t)(e - l) : strlen(l);
      if (!strncmp(l, DL__BRANCH_MARK, strlen(DL__BRANCH_MARK))) {
        const char *rest = l + strlen(DL__BRANCH_MARK);
        int w = snprintf(ancestry + used, la - used, DL__BRANCH_MARK "the source's: %.*s\n",
                         (int)(n - strlen(DL__BRANCH_MARK)), rest);
        if (w < 0 || (size_t)w >= la - used) break;
        used += (size_t)w;
      }
      l = e ? e + 1 : NULL;
    }
  }
  char line[2400];
  int w = snprintf(
      line, sizeof line,
      "%s" DL__BRANCH_MARK "from \"%.900s\" step %" PRId64 " cycle %ld phase %.6f state "
      "hash %016" PRIx64 " (written by dilato %s)\n" DL__BRANCH_MARK
      "physics that differs from the source: %.600s\n",
      (lb > 0 && base[lb - 1] != '\n') ? "\n" : "", where, src->state.step, dl_sim_cycle(src),
      dl_sim_phase(src), dl_sim_state_hash(src), writer, changed[0] ? changed : "none");
  if (w < 0) {
    free(ancestry);
    return NULL;
  }
  const size_t lan = ancestry ? strlen(ancestry) : 0;
  char *t = malloc(lb + (size_t)w + lan + 1);
  if (t) {
    memcpy(t, base, lb);
    memcpy(t + lb, line, (size_t)w);
    if (lan) memcpy(t + lb + (size_t)w, ancestry, lan);
    t[lb + (size_t)w + lan] = '\0';
  }
  free(ancestry);
  return t;
}

enum dl_status dl__branch_apply(const struct dl_scene *sc, const char *where, const char *writer, struct dl_sim *s,
                                struct dl_sim **out, struct dl_error *err) {
  *out = NULL;
  enum dl_status st;
  if ((st = dl__branch_check(sc, s, err))) goto fail;
  struct dl_scene *ss = &s->scene;
  const int cycle_changes = dl__cycle_changes(ss, sc);
  if (s->state.stage == DL_STAGE_CYCLE && cycle_changes) {
    const int64_t S = ss->steps_per_cycle, into = (s->state.step - s->state.cycle_step0) % S;
    if (into != 0) {
      st = dl__branch_refuse(err, sc, "cycling",
                             "the source is %" PRId64 " steps into cycle %ld (phase %.4f), and this "
                             "scene changes its cycle (amplitude, steps per cycle, dt or dilation): "
                             "branch from a checkpoint at a cycle boundary (phase 0)",
                             into, dl_sim_cycle(s), dl_sim_phase(s));
      goto fail;
    }
  }
  struct dl_scene nsc;
  if (dl__scene_copy(&nsc, sc)) {
    st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
    goto fail;
  }
  nsc.n_grains = s->state.n; /* inherited where the branch does not state them */
  if (!(sc->grains_set & DL_GRAINS_SET_POLYDISPERSITY)) nsc.polydispersity = ss->polydispersity;
  if (!(sc->grains_set & DL_GRAINS_SET_SEED)) nsc.seed = ss->seed;
  {
    char changed[1024];
    dl__branch_changed(ss, &nsc, s->state.stage, changed, sizeof changed);
    char *text = dl__branch_text(sc, where, writer, s, changed);
    if (!text) {
      dl_scene_free(&nsc);
      st = dl_error_set(err, DL_ERR_NOMEM, "out of memory");
      goto fail;
    }
    free(nsc.text);
    nsc.text = text;
  }
  /* the scene's dt limit was for its nominal smallest grain: check it for the real ones */
  {
    double rmin = s->state.r0[0];
    for (long k = 1; k < s->state.n; k++)
      if (s->state.r0[k] < rmin) rmin = s->state.r0[k];
    const double R = 0.5 * nsc.diameter, m = nsc.density * M_PI * rmin * rmin;
    const double lim = dl_law_dt_limit(nsc.kn, R, rmin, m);
    if (!(nsc.dt < lim)) {
      st = dl__branch_refuse(err, sc, "integration.dt",
                             "%.6g is at or above the stability limit %.6g of the source's smallest "
                             "grain (r0 = %.6g)", nsc.dt, lim, rmin);
      dl_scene_free(&nsc);
      goto fail;
    }
  }
  const int rebuild = !dl__same_double(ss->skin, sc->skin);
  /* the cycle count carries over: cycle c of the source at phase 0 is cycle c here */
  if (s->state.stage == DL_STAGE_CYCLE && cycle_changes) {
    const long c = dl_sim_cycle(s);
    s->state.cycle_step0 = s->state.step - (int64_t)c * nsc.steps_per_cycle;
  }
  dl_scene_free(ss);
  *ss = nsc;
  /* every grain is present: no radii of grains still to rain in */
  free(s->derived.pending_r0);
  s->derived.pending_r0 = NULL;
  if ((st = dl__sim_derive(s, err))) goto fail;
  if (rebuild && (st = dl__neighbor_build(s, err))) goto fail;
  *out = s;
  return DL_OK;
fail:
  dl_sim_free(s);
  return st;
}
