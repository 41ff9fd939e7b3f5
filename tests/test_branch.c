/* test_branch.c — runs that start from another run's checkpoint (grains.from, src/branch.c).
 *
 * Run as `test_branch GROUP`; tests/restart.cmake registers one ctest entry per group.
 *   equal   a branch whose physics equals the source's continues it bit for bit, from a
 *           checkpoint at a cycle boundary and from one in the middle of a cycle
 *   resume  a branched run checkpointed and loaded again (with its scene, and with the
 *           stored one, which leaves grains.count to the source) continues bit for bit,
 *           without the source file; the provenance lines stay in its scene text
 *   change  a branch at another amplitude and another steps-per-cycle starts at the
 *           source's cycle, with the state of the source and the new radii
 *   refuse  what must agree with the source (grains, width, friction, a settled source, a
 *           cycle boundary when the cycle changes) is refused with a message naming it */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dl_test.h"

/* 150 grains, every effect on; settles near step 60k, 200 relax steps, cycles of 400. */
#define EFFECTS "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
#define SOURCE_BODY                                                                         \
  "container = { width = 8.0; };\n"                                                         \
  "deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 200; batch = 50; };\n"       \
  "cycling = { amplitude = 4e-3; steps_per_cycle = 400; cycles = 6; };\n"
static const char *SOURCE = EFFECTS "grains = { count = 150; seed = 5; };\n" SOURCE_BODY;

static char tmpdir[256];

static void scene_from(const char *text, const char *name, struct dl_scene *sc) {
  struct dl_error err;
  if (dl_scene_parse(text, name, NULL, sc, &err) != DL_OK) {
    fprintf(stderr, "scene: %s\n", err.msg);
    exit(99);
  }
}

static struct dl_sim *create_or_die(const char *text) {
  struct dl_scene sc;
  scene_from(text, "scene.cfg", &sc);
  struct dl_sim *s;
  struct dl_error err;
  if (dl_sim_create(&sc, &s, &err) != DL_OK) {
    fprintf(stderr, "create: %s\n", err.msg);
    exit(99);
  }
  dl_scene_free(&sc);
  return s;
}

static void advance_or_die(struct dl_sim *s, int64_t k) {
  struct dl_error err;
  if (k > 0 && dl_sim_advance(s, k, &err) != DL_OK) {
    fprintf(stderr, "advance: %s\n", err.msg);
    exit(99);
  }
}

/* Advance until cycling has begun and `cycles` cycles are complete (phase 0). */
static void to_cycle(struct dl_sim *s, long cycles) {
  while (dl_sim_stage(s) < 2) {
    int64_t k = dl_sim_steps_to_cycle_end(s);
    advance_or_die(s, k > 0 ? k : 1);
  }
  while (dl_sim_cycle(s) < cycles) advance_or_die(s, dl_sim_steps_to_cycle_end(s));
}

static void write_or_die(const struct dl_sim *s, const char *path) {
  struct dl_error err;
  if (dl_checkpoint_write(s, path, 0, &err) != DL_OK) {
    fprintf(stderr, "write %s: %s\n", path, err.msg);
    exit(99);
  }
}

/* The scene of a branch: SOURCE's physics with grains.from = path and `extra` settings. */
static char *branch_text(const char *path, const char *grains, const char *body) {
  static char buf[4096];
  snprintf(buf, sizeof buf, EFFECTS "grains = { from = \"%s\"; %s };\n%s", path, grains, body);
  return buf;
}

/* The source run: deposited, relaxed, 2 cycles; checkpoints at cycle 2 (phase 0) and
 * 150 steps into cycle 3. The straight continuation to cycle 6 gives the reference. */
static void make_source(char *at_cycle, char *mid_cycle, uint64_t *hash6, int64_t *step6) {
  snprintf(at_cycle, 512, "%s/src-cycle2.h5", tmpdir);
  snprintf(mid_cycle, 512, "%s/src-mid.h5", tmpdir);
  struct dl_sim *s = create_or_die(SOURCE);
  to_cycle(s, 2);
  write_or_die(s, at_cycle);
  advance_or_die(s, 150);
  write_or_die(s, mid_cycle);
  to_cycle(s, 6);
  *hash6 = dl_sim_state_hash(s);
  *step6 = dl_sim_step(s);
  dl_sim_free(s);
}

static void group_equal(void) {
  char at[512], mid[512];
  uint64_t h6;
  int64_t step6;
  make_source(at, mid, &h6, &step6);
  /* a run folder names its newest valid checkpoint: here the one mid-cycle */
  char folder[512], cmd[4096];
  snprintf(folder, sizeof folder, "%s/run", tmpdir);
  snprintf(cmd, sizeof cmd, "mkdir -p %s/restart && cp %s %s/restart/ckpt-000000000001.h5 && cp %s %s/restart/ckpt-000000000002.h5",
           folder, at, folder, mid, folder);
  DL_CHECK(system(cmd) == 0);
  const char *sources[3] = {at, mid, folder};
  for (int q = 0; q < 3; q++) {
    /* the source's physics; only deposition.enabled differs (a branch does not rain in) */
    struct dl_sim *b = create_or_die(branch_text(sources[q], "",
        "container = { width = 8.0; };\n"
        "deposition = { enabled = false; drag = 3.0; settle_ke = 1e-3; relax_steps = 200; batch = 50; };\n"
        "cycling = { amplitude = 4e-3; steps_per_cycle = 400; cycles = 6; };\n"));
    DL_CHECK(dl_sim_ngrains(b) == 150);
    DL_CHECK(dl_sim_cycle(b) == 2);
    DL_CHECK_MSG(q == 0 || dl_sim_phase(b) > 0.0, "phase %g", dl_sim_phase(b));
    DL_CHECK_MSG(q != 0 || dl_sim_phase(b) == 0.0, "phase %g", dl_sim_phase(b));
    if (q == 2) DL_CHECK_STR_CONTAINS(dl_sim_scene(b)->text, "run/restart/ckpt-000000000002.h5\" step");
    to_cycle(b, 6);
    DL_CHECK(dl_sim_step(b) == step6);
    DL_CHECK_MSG(dl_sim_state_hash(b) == h6, "branch %d: hash %016llx, straight run %016llx", q,
                 (unsigned long long)dl_sim_state_hash(b), (unsigned long long)h6);
    dl_sim_free(b);
  }
}

static void group_resume(void) {
  char at[512], mid[512], ck[512], moved[600];
  uint64_t h6;
  int64_t step6;
  make_source(at, mid, &h6, &step6);
  /* a branch at another amplitude, stopping at cycle 4 with a checkpoint, then straight on */
  const char *body = "container = { width = 8.0; };\n"
                     "cycling = { amplitude = 1e-3; steps_per_cycle = 400; cycles = 6; };\n";
  char text[4096];
  snprintf(text, sizeof text, "%s", branch_text(at, "", body));
  struct dl_sim *b = create_or_die(text);
  const char *t0 = dl_sim_scene(b)->text;
  DL_CHECK_STR_CONTAINS(t0, "# dilato branch: from \"");
  DL_CHECK_STR_CONTAINS(t0, "src-cycle2.h5\" step ");
  DL_CHECK_STR_CONTAINS(t0, "physics that differs from the source: cycling.amplitude\n");
  DL_CHECK_STR_CONTAINS(t0, "(written by dilato 0.");
  to_cycle(b, 4);
  snprintf(ck, sizeof ck, "%s/branch-cycle4.h5", tmpdir);
  write_or_die(b, ck);
  {
    /* a branch of the branch carries both provenances, the source's marked as such */
    char t2[4096];
    snprintf(t2, sizeof t2, "%s", branch_text(ck, "", body));
    struct dl_sim *bb = create_or_die(t2);
    const char *tt = dl_sim_scene(bb)->text;
    DL_CHECK_STR_CONTAINS(tt, "branch-cycle4.h5\" step ");
    DL_CHECK_STR_CONTAINS(tt, "# dilato branch: the source's: from \"");
    DL_CHECK_STR_CONTAINS(tt, "src-cycle2.h5\" step ");
    DL_CHECK(dl_sim_cycle(bb) == 4);
    dl_sim_free(bb);
  }
  to_cycle(b, 6);
  const uint64_t hb = dl_sim_state_hash(b);
  dl_sim_free(b);
  /* the source is gone: a branched run resumes from its own checkpoints */
  snprintf(moved, sizeof moved, "%s.moved", at);
  DL_CHECK(rename(at, moved) == 0);
  for (int with_scene = 0; with_scene < 2; with_scene++) {
    struct dl_scene sc;
    scene_from(text, "scene.cfg", &sc);
    struct dl_sim *r = NULL;
    struct dl_error err;
    enum dl_status st = dl_checkpoint_load(ck, with_scene ? &sc : NULL, &r, NULL, &err);
    DL_CHECK_MSG(st == DL_OK, "load (%s): %s", with_scene ? "scene" : "stored", err.msg);
    if (st == DL_OK) {
      DL_CHECK(dl_sim_ngrains(r) == 150);
      DL_CHECK(dl_sim_cycle(r) == 4);
      DL_CHECK_STR_CONTAINS(dl_sim_scene(r)->text, "# dilato branch: from \"");
      to_cycle(r, 6);
      DL_CHECK_MSG(dl_sim_state_hash(r) == hb, "resumed branch (%s scene) differs",
                   with_scene ? "given" : "stored");
      dl_sim_free(r);
    }
    dl_scene_free(&sc);
  }
  /* and a new branch needs the source: the message names grains.from and the file */
  struct dl_scene sc;
  scene_from(text, "scene.cfg", &sc);
  struct dl_sim *x = NULL;
  struct dl_error err;
  DL_CHECK(dl_sim_create(&sc, &x, &err) != DL_OK && x == NULL);
  DL_CHECK_STR_CONTAINS(err.msg, "grains.from = \"");
  DL_CHECK_STR_CONTAINS(err.msg, "src-cycle2.h5\": cannot read the source");
  dl_scene_free(&sc);
  rename(moved, at);
}

static void group_change(void) {
  char at[512], mid[512];
  uint64_t h6;
  int64_t step6;
  make_source(at, mid, &h6, &step6);
  struct dl_sim *src = NULL;
  struct dl_error err;
  DL_CHECK(dl_checkpoint_load(at, NULL, &src, NULL, &err) == DL_OK);
  const long n = dl_sim_ngrains(src);
  double *p0 = malloc(16 * (size_t)n), *p1 = malloc(16 * (size_t)n), *r0 = malloc(8 * (size_t)n),
         *r1 = malloc(8 * (size_t)n);
  dl_sim_get_positions(src, p0);
  dl_sim_get_rest_radii(src, r0);
  /* another steps-per-cycle and amplitude: the cycle count carries over, phase 0, the
   * grains exactly where they were */
  struct dl_sim *b = create_or_die(branch_text(at, "count = 150;",
      "container = { width = 8.0; };\n"
      "contact = { kt = 3300.0; };\n"
      "cycling = { amplitude = 2e-3; steps_per_cycle = 300; cycles = 5; };\n"));
  DL_CHECK(dl_sim_cycle(b) == 2);
  DL_CHECK(dl_sim_phase(b) == 0.0);
  DL_CHECK(dl_sim_step(b) == dl_sim_step(src));
  DL_CHECK(dl_sim_steps_to_cycle_end(b) == 300);
  dl_sim_get_positions(b, p1);
  dl_sim_get_rest_radii(b, r1);
  DL_CHECK(memcmp(p0, p1, 16 * (size_t)n) == 0);
  DL_CHECK(memcmp(r0, r1, 8 * (size_t)n) == 0);
  DL_CHECK_STR_CONTAINS(dl_sim_scene(b)->text, "differs from the source: contact.kt, cycling.amplitude, cycling.steps_per_cycle\n");
  to_cycle(b, 5);
  DL_CHECK(dl_sim_step(b) == dl_sim_step(src) + 3 * 300);
  struct dl_sim_stats st;
  dl_sim_stats(b, &st);
  DL_CHECK_MSG(st.max_overlap < 0.05, "max overlap %g", st.max_overlap);
  dl_sim_free(b);
  dl_sim_free(src);
  free(p0); free(p1); free(r0); free(r1);
}

/* dl_sim_create of text must fail with a message holding each of the needles. */
static void refused(const char *text, const char *n1, const char *n2) {
  struct dl_scene sc;
  struct dl_error err;
  enum dl_status st = dl_scene_parse(text, "branch.cfg", NULL, &sc, &err);
  if (st == DL_OK) {
    struct dl_sim *s = NULL;
    st = dl_sim_create(&sc, &s, &err);
    DL_CHECK(s == NULL || st == DL_OK);
    if (st == DL_OK) dl_sim_free(s);
    dl_scene_free(&sc);
  }
  DL_CHECK_MSG(st != DL_OK, "accepted: %s", text);
  if (st != DL_OK) {
    DL_CHECK_STR_CONTAINS(err.msg, n1);
    if (n2) DL_CHECK_STR_CONTAINS(err.msg, n2);
  }
}

static void group_refuse(void) {
  char at[512], mid[512], dep[512];
  uint64_t h6;
  int64_t step6;
  make_source(at, mid, &h6, &step6);
  const char *cyc = "cycling = { amplitude = 4e-3; steps_per_cycle = 400; cycles = 6; };\n";
  char body[1024];
  snprintf(body, sizeof body, "container = { width = 8.0; };\n%s", cyc);
  refused(branch_text(at, "count = 149;", body), "branch.cfg: grains.count: cannot branch from grains.from",
          "149 here, but the source holds 150 grains");
  refused(branch_text(at, "diameter = 1.1;", body), "grains.diameter", "1.1000000000000001 here, 1 in the source");
  refused(branch_text(at, "seed = 6;", body), "grains.seed", "6 here, 5 in the source");
  refused(branch_text(at, "polydispersity = 0.1;", body), "grains.polydispersity", "leave it out");
  refused(branch_text(at, "density = 2.0;", body), "grains.density", "the masses are the source's");
  char w[1024];
  snprintf(w, sizeof w, "container = { width = 9.0; };\n%s", cyc);
  refused(branch_text(at, "", w), "container.width", "9 here, 8 in the source");
  char nofric[2048];
  snprintf(nofric, sizeof nofric,
           "effects = [\"gravity\", \"normal_damping\", \"wall_friction\", \"dilation\"];\n"
           "grains = { from = \"%s\"; };\n%s", at, body);
  refused(nofric, "effects", "\"friction\" is off here and on in the source");
  /* the cycle changes in the middle of a cycle */
  refused(branch_text(mid, "", "container = { width = 8.0; };\n"
                      "cycling = { amplitude = 1e-3; steps_per_cycle = 400; cycles = 6; };\n"),
          "cycling: cannot branch", "150 steps into cycle 2");
  /* a source still depositing */
  snprintf(dep, sizeof dep, "%s/src-deposit.h5", tmpdir);
  struct dl_sim *s = create_or_die(SOURCE);
  advance_or_die(s, 4000);
  write_or_die(s, dep);
  dl_sim_free(s);
  refused(branch_text(dep, "", body), "grains.from", "the source is still depositing");
  /* scene-level refusals, before any file is read */
  char both[2048];
  snprintf(both, sizeof both, EFFECTS "grains = { from = \"%s\"; file = \"pack.csv\"; };\n%s", at, body);
  refused(both, "grains.from", "not both");
  char dep_on[4200];
  snprintf(dep_on, sizeof dep_on, "%sdeposition = { enabled = true; };\n", branch_text(at, "", body));
  refused(dep_on, "deposition.enabled", "must be false with grains.from");
  refused(branch_text("no-such-checkpoint.h5", "", body), "grains.from = \"no-such-checkpoint.h5\": cannot read the source",
          NULL);
  /* not a checkpoint at all */
  char bogus[512];
  snprintf(bogus, sizeof bogus, "%s/bogus.h5", tmpdir);
  FILE *f = fopen(bogus, "w");
  fputs("not hdf5\n", f);
  fclose(f);
  refused(branch_text(bogus, "", body), "cannot read the source", "not an HDF5 file");
}

int main(int argc, char **argv) {
  const char *group = argc > 1 ? argv[1] : "equal";
  snprintf(tmpdir, sizeof tmpdir, "branch-%s.tmp", group);
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", tmpdir, tmpdir);
  if (system(cmd) != 0) return 99;
  if (!strcmp(group, "equal")) group_equal();
  else if (!strcmp(group, "resume")) group_resume();
  else if (!strcmp(group, "change")) group_change();
  else if (!strcmp(group, "refuse")) group_refuse();
  else {
    fprintf(stderr, "test_branch: unknown group %s\n", group);
    return 99;
  }
  DL_TEST_MAIN_END();
}
