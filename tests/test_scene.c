/* test_scene.c — the scene parser: defaults, derived quantities, the example scenes,
 * and one group of checks per class of bad input, each asserting the exact message.
 *
 * Run with no argument for every group, or with a group name (ctest registers one
 * entry per group, see tests/scene.cmake). Fixtures live in tests/scenes/: good/ holds
 * valid scenes, bad/ holds one refused scene per case whose first line is
 * "# expect: STATUS MESSAGE" ({DIR} stands for the fixture folder). */
#include "dl_test.h"

#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dilato/scene.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *src_dir(void) {
  const char *d = getenv("DILATO_SOURCE_DIR");
  return d && d[0] ? d : ".";
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)n + 1);
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    free(buf);
    buf = NULL;
  }
  if (buf) buf[n] = '\0';
  fclose(f);
  return buf;
}

/* Parse `text` as file NAME with grains files relative to DIR; expect status and message. */
static void expect_parse(const char *text, const char *name, const char *dir, enum dl_status want,
                         const char *msg) {
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  enum dl_status st = dl_scene_parse(text, name, dir, &sc, &err);
  DL_CHECK_MSG(st == want, "%s: status %d (%s), want %d; message: %s", name, st, dl_status_str(st),
               want, err.msg);
  DL_CHECK_MSG(strcmp(err.msg, msg) == 0, "%s:\n   got  \"%s\"\n   want \"%s\"", name, err.msg, msg);
  /* a refused scene leaves a freed, defaults-only struct */
  DL_CHECK(sc.text == NULL && sc.path == NULL && sc.grains_file == NULL && sc.init.n == 0);
  dl_scene_free(&sc);
}

static enum dl_status parse_ok(const char *text, struct dl_scene *sc) {
  struct dl_error err = {DL_OK, ""};
  enum dl_status st = dl_scene_parse(text, "t.cfg", NULL, sc, &err);
  DL_CHECK_MSG(st == DL_OK, "unexpected error: %s", err.msg);
  return st;
}

#define EFF "effects = [\"gravity\"];\n"
#define BASE "effects = [\"gravity\"];\ngrains = { count = 10; };\ncontainer = { width = 10; };\n"

/* ------------------------------------------------------------------ groups */

static void t_defaults(void) {
  struct dl_scene sc;
  dl_scene_defaults(&sc);
  DL_CHECK(sc.path == NULL && sc.text == NULL && sc.grains_file == NULL && sc.init.n == 0);
  DL_CHECK(sc.n_grains == 0 && sc.effects == 0 && sc.width == 0);
  DL_CHECK(sc.diameter == 1.0 && sc.polydispersity == 0.2);
  DL_CHECK_REL(sc.density * M_PI * 0.25, 1.0, 1e-15); /* a d = 1 disk has mass 1 */
  DL_CHECK(sc.seed == 1);
  DL_CHECK(sc.kn == 1e5 && sc.eta == 100 && sc.kt == 3.3e4 && sc.mu == 0.3);
  DL_CHECK(sc.wall_friction == sc.mu && sc.clamp_normal == 0 && sc.gravity == 9.81);
  DL_CHECK(sc.skin == 0.15 && sc.deposit == 1 && sc.drag == 3 && sc.spin_drag == 3);
  DL_CHECK(sc.settle_ke == 1e-7 && sc.max_steps == 50000000L && sc.relax_steps == 20000);
  DL_CHECK(sc.amplitude == 1e-3 && sc.steps_per_cycle == 75000 && sc.cycles == 10);
  DL_CHECK(sc.snapshot_every == 1 && sc.snapshot_subframes == 0 && sc.snapshot_velocities == 0);
  DL_CHECK(sc.checkpoint_every == 10 && sc.checkpoint_minutes == 30 && sc.checkpoint_keep == 3);
  DL_CHECK(sc.report_seconds == 2 && sc.stress_profile == 1);
  dl_scene_free(&sc); /* safe on defaults, and twice */
  dl_scene_free(&sc);
  DL_CHECK(sc.path == NULL && sc.kn == 1e5);

  /* a minimal scene takes every default, and derives the dependent ones */
  DL_CHECK(parse_ok(BASE, &sc) == DL_OK);
  DL_CHECK(sc.n_grains == 10 && sc.width == 10 && sc.effects == DL_EFFECT_GRAVITY);
  DL_CHECK(sc.batch == 10); /* 4 L / d = 40 rows' worth, capped at the count */
  DL_CHECK(strcmp(sc.path, "t.cfg") == 0 && strcmp(sc.text, BASE) == 0);
  /* no normal_damping in effects: η counts as 0, t_c = π / sqrt(k / m_red) */
  DL_CHECK_REL(sc.dt, M_PI / sqrt(1e5 / 0.5) / 50.0, 1e-14);
  dl_scene_free(&sc);
  dl_scene_free(&sc);

  /* derived defaults follow the fields they copy */
  DL_CHECK(parse_ok("effects = [\"gravity\"];\ngrains = { count = 1000; };\n"
                    "container = { width = 50; };\ncontact = { mu = 0.7; };\n"
                    "deposition = { drag = 3; };\n", &sc) == DL_OK);
  DL_CHECK(sc.wall_friction == 0.7 && sc.spin_drag == 3 && sc.drag == 3);
  DL_CHECK(sc.batch == 200); /* 4 rows of L / d = 50 grains */
  dl_scene_free(&sc);
}

static void t_derived(void) {
  struct dl_scene sc;
  dl_scene_defaults(&sc);
  sc.effects = DL_EFFECT_GRAVITY | DL_EFFECT_NORMAL_DAMPING;
  /* independent: m = ρ π R² = 1, m_red = 1/2, γ = η / (2 m_red) = 100,
   * ω² = k_n / m_red − γ² = 2e5 − 1e4 */
  double w = sqrt(2e5 - 1e4);
  double tc = dl_scene_collision_time(&sc);
  DL_CHECK_REL(tc, M_PI / w, 1e-14);
  DL_CHECK_NEAR(tc, 7.2e-3, 0.05e-3);
  /* restitution of that collision: e = exp(−π γ / ω) = 0.4864 (docs/model.md §2) */
  DL_CHECK_NEAR(exp(-100.0 * tc), 0.4864, 1e-4);
  /* ΔT_c = (m g / R) sqrt(μ / (k_n k_t)) = 2 · 9.81 · sqrt(0.3 / 3.3e9) */
  double dtc = dl_scene_critical_amplitude(&sc);
  DL_CHECK_REL(dtc, 2.0 * 9.81 * sqrt(0.3 / (1e5 * 3.3e4)), 1e-14);
  DL_CHECK_NEAR(dtc, 1.87e-4, 0.005e-4);
  /* stiffest contact: r = 0.4 on a wall, k = 2 k_n r / R = 1.6e5, m = 0.64: ω = 500 */
  DL_CHECK_REL(dl_scene_dt_limit(&sc), 2.0 / 500.0, 1e-14);
  /* overdamped: no collision time */
  sc.eta = 1000;
  DL_CHECK(isnan(dl_scene_collision_time(&sc)));
  dl_scene_free(&sc);
  /* a scene with all effects takes dt = t_c / 50 */
  DL_CHECK(parse_ok("effects = [\"gravity\", \"normal_damping\"];\ngrains = { count = 10; };\n"
                    "container = { width = 10; };\n", &sc) == DL_OK);
  DL_CHECK_REL(sc.dt, M_PI / w / 50.0, 1e-14);
  dl_scene_free(&sc);
}

/* Load every .cfg under DIR (recursively), expecting success. Returns how many. */
static int load_all(const char *dir) {
  int count = 0;
  DIR *d = opendir(dir);
  DL_CHECK_MSG(d != NULL, "cannot open %s", dir);
  if (!d) return 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (e->d_name[0] == '.') continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    struct stat stt;
    if (stat(path, &stt) != 0) continue;
    if (S_ISDIR(stt.st_mode)) {
      /* examples/sweep holds sweep files (base scene + parameters), tested by test_sweep */
      if (strcmp(e->d_name, "sweep") == 0) continue;
      count += load_all(path);
      continue;
    }
    size_t n = strlen(e->d_name);
    if (n < 4 || strcmp(e->d_name + n - 4, ".cfg") != 0) continue;
    struct dl_scene sc;
    struct dl_error err = {DL_OK, ""};
    enum dl_status st = dl_scene_load(path, &sc, &err);
    DL_CHECK_MSG(st == DL_OK, "%s: %s", path, err.msg);
    if (st == DL_OK) {
      DL_CHECK(strcmp(sc.path, path) == 0);
      DL_CHECK(sc.dt < 0.2 * dl_scene_dt_limit(&sc)); /* examples stay well inside */
      /* the stored text parses to the same scene */
      struct dl_scene again;
      char dirbuf[4096];
      snprintf(dirbuf, sizeof dirbuf, "%s", dir);
      st = dl_scene_parse(sc.text, path, dirbuf, &again, &err);
      DL_CHECK_MSG(st == DL_OK, "%s (from text): %s", path, err.msg);
      char diff[512];
      if (st == DL_OK) DL_CHECK_MSG(dl_scene_physics_diff(&sc, &again, diff, sizeof diff) == 0, "%s", diff);
      dl_scene_free(&again);
    }
    dl_scene_free(&sc);
    count++;
  }
  closedir(d);
  return count;
}

static void t_examples(void) {
  char dir[4096];
  snprintf(dir, sizeof dir, "%s/examples", src_dir());
  int n = load_all(dir);
  DL_CHECK_MSG(n >= 3, "only %d example scenes found under %s", n, dir);
  /* the paper-scale study's scenes (deposit.cfg, branch.cfg, targeted/) parse too */
  snprintf(dir, sizeof dir, "%s/study/paper-scale", src_dir());
  n = load_all(dir);
  DL_CHECK_MSG(n >= 6, "only %d study scenes found under %s", n, dir);
  snprintf(dir, sizeof dir, "%s/tests/scenes/good", src_dir());
  DL_CHECK(load_all(dir) >= 3);

  /* the two scenes the README and the paper name */
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  unsigned all = DL_EFFECT_GRAVITY | DL_EFFECT_NORMAL_DAMPING | DL_EFFECT_FRICTION |
                 DL_EFFECT_WALL_FRICTION | DL_EFFECT_DRAG | DL_EFFECT_DILATION;
  snprintf(dir, sizeof dir, "%s/examples/quick/quick.cfg", src_dir());
  if (dl_scene_load(dir, &sc, &err) == DL_OK) {
    DL_CHECK(sc.n_grains == 1000 && sc.width == 20 && sc.effects == all);
    DL_CHECK(sc.amplitude == 2.5e-3 && sc.steps_per_cycle == 10000 && sc.cycles == 16);
    DL_CHECK(sc.checkpoint_every == 4 && sc.snapshot_every == 1);
    DL_CHECK(sc.kn == 1e5 && sc.eta == 100 && sc.kt == 3.3e4 && sc.mu == 0.3 && !sc.clamp_normal);
  } else {
    DL_CHECK_MSG(0, "%s", err.msg);
  }
  dl_scene_free(&sc);
  snprintf(dir, sizeof dir, "%s/examples/paper/paper.cfg", src_dir());
  if (dl_scene_load(dir, &sc, &err) == DL_OK) {
    DL_CHECK(sc.n_grains == 7500 && sc.width == 30 && sc.polydispersity == 0.2 && sc.effects == all);
    DL_CHECK(sc.kn == 1e5 && sc.eta == 100 && sc.kt == 3.3e4 && sc.mu == 0.3);
    DL_CHECK(sc.wall_friction == 0.3 && sc.gravity == 9.81);
    DL_CHECK(sc.steps_per_cycle == 75000 && sc.cycles == 1000 && sc.amplitude == 2.5e-3);
    DL_CHECK(sc.checkpoint_every == 10);
    DL_CHECK(sc.amplitude > dl_scene_critical_amplitude(&sc));
  } else {
    DL_CHECK_MSG(0, "%s", err.msg);
  }
  dl_scene_free(&sc);
}

static void t_good(void) {
  char path[4096];
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  snprintf(path, sizeof path, "%s/tests/scenes/good/all_keys.cfg", src_dir());
  if (dl_scene_load(path, &sc, &err) == DL_OK) {
    DL_CHECK(sc.gravity == 1 && sc.n_grains == 200 && sc.polydispersity == 0.1);
    DL_CHECK(sc.seed == 12345678901234ULL && sc.width == 12 && sc.wall_friction == 0.5);
    DL_CHECK(sc.kn == 2e5 && sc.eta == 50 && sc.kt == 5e4 && sc.mu == 0.5 && sc.clamp_normal == 1);
    DL_CHECK(sc.effects & DL_EFFECT_CLAMP);
    DL_CHECK(sc.dt == 1e-4 && sc.skin == 0.2 && sc.drag == 5 && sc.spin_drag == 2);
    DL_CHECK(sc.settle_ke == 1e-6 && sc.batch == 30 && sc.max_steps == 3000000000L);
    DL_CHECK(sc.relax_steps == 100 && sc.amplitude == 0.01 && sc.steps_per_cycle == 2000);
    DL_CHECK(sc.cycles == 3 && sc.snapshot_every == 2 && sc.snapshot_subframes == 4);
    DL_CHECK(sc.snapshot_velocities == 1 && sc.checkpoint_every == 1 && sc.checkpoint_minutes == 0);
    DL_CHECK(sc.checkpoint_keep == 5 && sc.report_seconds == 0.5 && sc.stress_profile == 0);
  } else {
    DL_CHECK_MSG(0, "%s", err.msg);
  }
  dl_scene_free(&sc);

  snprintf(path, sizeof path, "%s/tests/scenes/good/from_file.cfg", src_dir());
  if (dl_scene_load(path, &sc, &err) == DL_OK) {
    DL_CHECK(sc.init.n == 3 && sc.n_grains == 3 && sc.deposit == 0);
    char want[8192];
    snprintf(want, sizeof want, "%s/tests/scenes/good/three.csv", src_dir());
    DL_CHECK_MSG(strcmp(sc.grains_file, want) == 0, "%s", sc.grains_file);
    /* rows kept in file order: ids 2, 0, 1 */
    DL_CHECK(sc.init.id[0] == 2 && sc.init.id[1] == 0 && sc.init.id[2] == 1);
    DL_CHECK(sc.init.x[1] == 1.0 && sc.init.r[1] == 0.45 && sc.init.vx[1] == 0.25);
    DL_CHECK(sc.init.vy[1] == -1 && sc.init.omega[1] == 2 && sc.init.r[2] == 0.55);
    /* the limit uses the smallest disk of the file: r = 0.45 */
    double r = 0.45, k = 2 * 1e5 * r / 0.5, m = 4.0 / M_PI * M_PI * r * r;
    DL_CHECK_REL(dl_scene_dt_limit(&sc), 2.0 / sqrt(k / m), 1e-14);
  } else {
    DL_CHECK_MSG(0, "%s", err.msg);
  }
  dl_scene_free(&sc);
  dl_scene_free(&sc);
}

/* Every fixture in tests/scenes/bad is refused with the message on its first line. */
static void t_fixtures(void) {
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/tests/scenes/bad", src_dir());
  DIR *d = opendir(dir);
  DL_CHECK_MSG(d != NULL, "cannot open %s", dir);
  if (!d) return;
  int count = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    size_t n = strlen(e->d_name);
    if (n < 4 || strcmp(e->d_name + n - 4, ".cfg") != 0) continue;
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    char *text = slurp(path);
    DL_CHECK(text != NULL);
    if (!text) continue;
    char stname[64] = "", want[4096] = "";
    const char *p = text;
    int ok = sscanf(p, "# expect: %63s", stname) == 1;
    DL_CHECK_MSG(ok, "%s: no '# expect:' line", path);
    if (ok) {
      p = strstr(p, stname) + strlen(stname) + 1;
      size_t k = 0;
      while (*p && *p != '\n' && k + 1 < sizeof want) {
        if (strncmp(p, "{DIR}", 5) == 0) {
          k += (size_t)snprintf(want + k, sizeof want - k, "%s", dir);
          p += 5;
        } else {
          want[k++] = *p++;
        }
      }
      want[k] = '\0';
      enum dl_status st = strcmp(stname, "DL_ERR_CSV") == 0  ? DL_ERR_CSV
                          : strcmp(stname, "DL_ERR_IO") == 0 ? DL_ERR_IO
                                                              : DL_ERR_SCENE;
      expect_parse(text, e->d_name, dir, st, want);
      /* dl_scene_load gives the same message, with the path as given */
      struct dl_scene sc;
      struct dl_error err = {DL_OK, ""};
      DL_CHECK(dl_scene_load(path, &sc, &err) == st);
      DL_CHECK_STR_CONTAINS(err.msg, st == DL_ERR_CSV ? dir : path);
      dl_scene_free(&sc);
      count++;
    }
    free(text);
  }
  closedir(d);
  DL_CHECK_MSG(count >= 30, "only %d bad fixtures", count);
}

static void t_unknown_key(void) {
  expect_parse(BASE "grain = { count = 5; };\n", "quick.cfg", NULL, DL_ERR_SCENE,
               "quick.cfg:4: grain = { ... }: unknown key (did you mean grains?)");
  expect_parse(BASE "tempo = 3;\n", "quick.cfg", NULL, DL_ERR_SCENE,
               "quick.cfg:4: tempo = 3: unknown key (known at top level: effects, gravity, grains, "
               "container, contact, integration, neighbor, deposition, cycling, output)");
  expect_parse(BASE "output = { movie = true; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: output.movie = true: unknown key (known in output: snapshot_every, "
               "snapshot_subframes, snapshot_velocities, checkpoint_every, checkpoint_minutes, "
               "checkpoint_keep, report_seconds, stress_profile, energy_budget, contacts)");
  /* nested groups are unknown keys too */
  expect_parse(BASE "contact = { law = { kn = 1; }; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.law = { ... }: unknown key (known in contact: kn, eta, kt, mu, "
               "clamp_normal, slip, kt_scaling)");
}

static void t_misspelled(void) {
  expect_parse(BASE "contact = {\n  kn = 1e5;\n  k_t = 3e4;\n};\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:6: contact.k_t = 30000: unknown key (did you mean contact.kt?)");
  expect_parse(BASE "cycling = { amplitud = 1e-3; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: cycling.amplitud = 0.001: unknown key (did you mean cycling.amplitude?)");
  expect_parse(EFF "container = { width = 10; };\ngrains = { width = 3; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.width = 3: unknown key (did you mean container.width?)");
}

static void t_wrong_type(void) {
  struct dl_scene sc;
  /* an integer is accepted where a float is expected */
  DL_CHECK(parse_ok(BASE "contact = { kn = 200000; eta = 0; };\n", &sc) == DL_OK);
  DL_CHECK(sc.kn == 2e5 && sc.eta == 0);
  dl_scene_free(&sc);
  /* a 64-bit integer where a long is expected */
  DL_CHECK(parse_ok(BASE "deposition = { max_steps = 5000000000L; };\n", &sc) == DL_OK);
  DL_CHECK(sc.max_steps == 5000000000L);
  dl_scene_free(&sc);
  /* libconfig wraps a plain literal above 2^31 - 1: refused, with the fix */
  expect_parse(BASE "deposition = { relax_steps = 5; max_steps = 3000000000; };\n", "q.cfg", NULL,
               DL_ERR_SCENE,
               "q.cfg:4: deposition.max_steps = 3000000000: too large for a plain integer "
               "(libconfig wraps it): write 3000000000L, or 3000000000.0 for a real number");
  expect_parse(BASE "contact = { kn = 10000000000; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.kn = 10000000000: too large for a plain integer (libconfig "
               "wraps it): write 10000000000L, or 10000000000.0 for a real number");
  DL_CHECK(parse_ok(BASE "deposition = { max_steps = 0x7fffffff; relax_steps = 010; };\n", &sc) == DL_OK);
  DL_CHECK(sc.max_steps == 2147483647L && sc.relax_steps == 10);
  dl_scene_free(&sc);
  expect_parse(BASE "cycling = { steps_per_cycle = 7.5e4; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: cycling.steps_per_cycle = 75000: must be an integer (write it without "
               "'.' or 'e')");
  expect_parse(BASE "cycling = { cycles = \"ten\"; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: cycling.cycles = \"ten\": must be an integer");
  expect_parse(BASE "contact = { mu = \"0.3\"; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.mu = \"0.3\": must be a number");
  expect_parse(BASE "contact = { clamp_normal = 0; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.clamp_normal = 0: must be true or false");
  expect_parse(BASE "output = { snapshot_velocities = \"yes\"; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: output.snapshot_velocities = \"yes\": must be true or false");
  expect_parse(EFF "container = { width = 10; };\ngrains = { file = 7; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.file = 7: must be a string");
  expect_parse(BASE "neighbor = [0.1];\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: neighbor = [ ... ]: must be a group: neighbor = { ... };");
  expect_parse("effects = (\"gravity\", 3);\ngrains = { count = 10; };\ncontainer = { width = 10; };\n",
               "q.cfg", NULL, DL_ERR_SCENE, "q.cfg:1: effects[1] = 3: must be a string (an effect name)");
  expect_parse(BASE "gravity = true;\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: gravity = true: must be a number");
}

static void t_range(void) {
  expect_parse(BASE "contact = { kn = -5; };\n", "quick.cfg", NULL, DL_ERR_SCENE,
               "quick.cfg:4: contact.kn = -5: must be > 0");
  expect_parse(BASE "contact = { mu = -0.1; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.mu = -0.1: must be >= 0");
  expect_parse(BASE "cycling = { amplitude = 0.06; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: cycling.amplitude = 0.06: must be in [0, 0.05]");
  expect_parse(EFF "container = { width = 10; };\ngrains = { diameter = 0.0; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.diameter = 0: must be in (0, 100]");
  expect_parse(BASE "neighbor = { skin = 2.5; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: neighbor.skin = 2.5: must be in (0, 2]");
  expect_parse(BASE "cycling = { steps_per_cycle = 1; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: cycling.steps_per_cycle = 1: must be >= 2");
  expect_parse(EFF "container = { width = 10; };\ngrains = { seed = -1; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.seed = -1: must be >= 0");
  expect_parse(BASE "output = { checkpoint_keep = 0; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: output.checkpoint_keep = 0: must be in [1, 1000]");
  expect_parse(EFF "container = { width = 10; };\ngrains = { count = 20000000; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.count = 20000000: must be in [1, 10000000]");
  expect_parse(BASE "integration = { dt = 0; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: integration.dt = 0: must be > 0");
}

static void t_missing(void) {
  expect_parse("grains = { count = 10; };\ncontainer = { width = 10; };\n", "q.cfg", NULL,
               DL_ERR_SCENE,
               "q.cfg:1: effects = (missing): required, e.g. effects = [\"gravity\", "
               "\"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];");
  expect_parse("effects = [];\ngrains = { count = 10; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:1: container.width = (missing): required (column width L [d])");
  expect_parse("effects = [\"gravity\"];\ncontainer = { width = 10; };\n", "q.cfg", NULL,
               DL_ERR_SCENE, "q.cfg:1: grains.count = (missing): required unless grains.file or grains.from is set");
  expect_parse("effects = [\"gravity\"];\ncontainer = { width = 10; };\ngrains = { seed = 2; };\n",
               "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: grains.count = (missing): required unless grains.file or grains.from is set");
}

static void t_inconsistent(void) {
  expect_parse("effects = [\"gravity\"];\ngrains = { count = 10; polydispersity = 0.5; };\n"
               "container = { width = 2.9; };\n",
               "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:3: container.width = 2.9: must be > 2 x the largest diameter = 3 (the "
               "column must hold two grains side by side)");
  expect_parse(BASE "deposition = { enabled = false; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: deposition.enabled = false: needs grains.file or grains.from (with no "
               "rain-in, the grains must come from a file or a checkpoint)");
  expect_parse(BASE "deposition = { batch = 50; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: deposition.batch = 50: must be <= grains.count = 10");
  char dir[1024], want[8192];
  snprintf(dir, sizeof dir, "%s/tests/scenes/bad", src_dir());
  expect_parse("effects = [\"gravity\"];\ngrains = { count = 4; file = \"grains3.csv\"; };\n"
               "container = { width = 10; };\ndeposition = { enabled = false; };\n",
               "q.cfg", dir, DL_ERR_SCENE, "q.cfg:2: grains.count = 4: grains.file has 3 grains");
  /* grains.count equal to the rows is accepted */
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  DL_CHECK(dl_scene_parse("effects = [\"gravity\"];\ngrains = { count = 3; file = \"grains3.csv\"; };\n"
                          "container = { width = 10; };\ndeposition = { enabled = false; };\n",
                          "q.cfg", dir, &sc, &err) == DL_OK);
  DL_CHECK(sc.init.n == 3);
  snprintf(want, sizeof want, "%s/grains3.csv", dir);
  DL_CHECK(sc.grains_file && strcmp(sc.grains_file, want) == 0);
  dl_scene_free(&sc);
  /* the container check uses the largest grain of the file: r = 0.5 → 2 d = 2 */
  expect_parse("effects = [\"gravity\"];\ngrains = { file = \"one.csv\"; };\n"
               "container = { width = 1.5; };\ndeposition = { enabled = false; };\n",
               "q.cfg", dir, DL_ERR_SCENE,
               "q.cfg:3: container.width = 1.5: must be > 2 x the largest diameter = 2 (the "
               "column must hold two grains side by side)");
  /* a hand-built struct is validated too (no file: no line) */
  dl_scene_defaults(&sc);
  sc.n_grains = 10;
  sc.width = 10;
  sc.effects = DL_EFFECT_GRAVITY;
  sc.batch = 10;
  DL_CHECK(dl_scene_validate(&sc, &err) == DL_OK);
  sc.kt = -1;
  DL_CHECK(dl_scene_validate(&sc, &err) == DL_ERR_SCENE);
  DL_CHECK_MSG(strcmp(err.msg, "(scene): contact.kt = -1: must be > 0") == 0, "%s", err.msg);
  sc.kt = 1;
  sc.clamp_normal = 1;
  DL_CHECK(dl_scene_validate(&sc, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "contact.clamp_normal = true: disagrees with the clamp bit");
  dl_scene_free(&sc);
}

static void t_dt_limit(void) {
  /* independent limit for the defaults: 2 / sqrt((2 k_n r / R) / (ρ π r²)), r = 0.4 */
  double r = 0.4, lim = 2.0 / sqrt((2 * 1e5 * r / 0.5) / (4.0 / M_PI * M_PI * r * r));
  char num[64], want[1024];
  snprintf(num, sizeof num, "%.6g", lim);
  DL_CHECK(strcmp(num, "0.004") == 0);
  snprintf(want, sizeof want,
           "q.cfg:4: integration.dt = 0.004: must be < the stability limit %s (= 2/omega_max of "
           "the stiffest contact, the smallest disk on a wall); dt <= 0.0008 (0.2 x limit) is "
           "advised", num);
  expect_parse(BASE "integration = { dt = 0.004; };\n", "q.cfg", NULL, DL_ERR_SCENE, want);
  /* just below the limit is accepted */
  struct dl_scene sc;
  DL_CHECK(parse_ok(BASE "integration = { dt = 0.0039; };\n", &sc) == DL_OK);
  dl_scene_free(&sc);
  /* stiffer grains lower the limit: k_n = 1e7 → limit 4e-4; the default dt follows */
  DL_CHECK(parse_ok(BASE "contact = { kn = 1e7; };\n", &sc) == DL_OK);
  DL_CHECK_REL(dl_scene_dt_limit(&sc), 4e-4, 1e-12);
  DL_CHECK(sc.dt < 0.2 * dl_scene_dt_limit(&sc));
  dl_scene_free(&sc);
  expect_parse(BASE "contact = { kn = 1e7; };\nintegration = { dt = 1e-3; };\n", "q.cfg", NULL,
               DL_ERR_SCENE,
               "q.cfg:5: integration.dt = 0.001: must be < the stability limit 0.0004 (= "
               "2/omega_max of the stiffest contact, the smallest disk on a wall); dt <= 8e-05 "
               "(0.2 x limit) is advised");
  /* overdamped default law: dt cannot be derived */
  expect_parse("effects = [\"gravity\", \"normal_damping\"];\ngrains = { count = 10; };\n"
               "container = { width = 10; };\ncontact = { eta = 1000; };\n",
               "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.eta = 1000: two mean disks are overdamped (omega^2 = k/m - "
               "gamma^2 <= 0), so the default dt = t_c/50 is undefined: set integration.dt");
}

static void t_csv(void) {
  char dir[1024], want[8192];
  snprintf(dir, sizeof dir, "%s/tests/scenes/bad", src_dir());
  const char *pre = "effects = [\"gravity\"];\ncontainer = { width = 10; };\n"
                    "deposition = { enabled = false; };\ngrains = { file = \"";
  struct {
    const char *file, *msg;
  } cases[] = {
      {"csv_header.csv", "%s/csv_header.csv:1: header = \"id,x,y,radius,vx,vy,omega\": must be "
                         "id,x,y,r,vx,vy,omega"},
      {"csv_columns.csv", "%s/csv_columns.csv:4: columns = 6: must be 7 (id,x,y,r,vx,vy,omega)"},
      {"csv_nonnumeric.csv", "%s/csv_nonnumeric.csv:3: y = \"one\": not a number"},
      {"csv_nan.csv", "%s/csv_nan.csv:3: vx = nan: must be finite"},
      {"csv_radius.csv", "%s/csv_radius.csv:3: r = 0: must be > 0"},
      {"csv_id_range.csv", "%s/csv_id_range.csv:3: id = 2: ids must be exactly 0..1 (the file has 2 rows)"},
      {"csv_outside.csv", "%s/csv_outside.csv:3: x = 9.75: grain outside the container (x + r > "
                          "container.width + 0.05 r = 10 + 0.05 r with r = 0.5)"},
      {"csv_empty.csv", "%s/csv_empty.csv:1: rows = 0: need at least one grain"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    char text[4096];
    snprintf(text, sizeof text, "%s%s\"; };\n", pre, cases[k].file);
    snprintf(want, sizeof want, cases[k].msg, dir);
    expect_parse(text, "q.cfg", dir, DL_ERR_CSV, want);
  }
  /* unreadable file: an I/O error that names the scene line and the path */
  char text[4096];
  snprintf(text, sizeof text, "%snope.csv\"; };\n", pre);
  snprintf(want, sizeof want,
           "q.cfg:4: grains.file = \"%s/nope.csv\": cannot open grains file: No such file or "
           "directory", dir);
  expect_parse(text, "q.cfg", dir, DL_ERR_IO, want);
}

static void t_duplicates(void) {
  char dir[1024], want[8192], text[4096];
  snprintf(dir, sizeof dir, "%s/tests/scenes/bad", src_dir());
  const char *pre = "effects = [\"gravity\"];\ncontainer = { width = 10; };\n"
                    "deposition = { enabled = false; };\ngrains = { file = \"";
  snprintf(text, sizeof text, "%scsv_dup_id.csv\"; };\n", pre);
  snprintf(want, sizeof want, "%s/csv_dup_id.csv:4: id = 1: duplicate id (first at line 3)", dir);
  expect_parse(text, "q.cfg", dir, DL_ERR_CSV, want);
  snprintf(text, sizeof text, "%scsv_same_pos.csv\"; };\n", pre);
  snprintf(want, sizeof want, "%s/csv_same_pos.csv:4: x, y = 1, 1: same position as the grain at line 2",
           dir);
  expect_parse(text, "q.cfg", dir, DL_ERR_CSV, want);
  /* a key given twice in one group is a libconfig parse error */
  expect_parse(BASE "contact = { kn = 1e5; kn = 2e5; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: duplicate setting name");
  expect_parse("effects = [\"gravity\", \"gravity\"];\ngrains = { count = 10; };\n"
               "container = { width = 10; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:1: effects[1] = \"gravity\": effect named twice");
}

static void t_diff(void) {
  struct dl_scene a, b;
  char buf[1024];
  DL_CHECK(parse_ok(BASE, &a) == DL_OK);
  DL_CHECK(parse_ok(BASE, &b) == DL_OK);
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 0 && buf[0] == '\0');
  /* run length and output do not count */
  b.cycles = 99;
  b.snapshot_every = 7;
  b.checkpoint_minutes = 1;
  b.stress_profile = 0;
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 0);
  /* physics does, each field by its dotted name, in table order */
  b.kn = 2e5;
  b.seed = 7;
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 2);
  DL_CHECK_MSG(strcmp(buf, "grains.seed, contact.kn") == 0, "%s", buf);
  b.kn = a.kn;
  b.seed = a.seed;
  b.effects |= DL_EFFECT_DILATION;
  b.amplitude = 2e-3;
  b.dt *= 0.5;
  b.skin = 0.3;
  b.relax_steps = 1;
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 5);
  DL_CHECK_MSG(strcmp(buf, "effects, integration.dt, neighbor.skin, deposition.relax_steps, "
                           "cycling.amplitude") == 0, "%s", buf);
  /* a short buffer is truncated but the count is complete */
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, 10) == 5 && strlen(buf) == 9);
  DL_CHECK(dl_scene_physics_diff(&a, &b, NULL, 0) == 5);
  dl_scene_free(&b);
  DL_CHECK(parse_ok(BASE "contact = { clamp_normal = true; };\n", &b) == DL_OK);
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 1);
  DL_CHECK_MSG(strcmp(buf, "contact.clamp_normal") == 0, "%s", buf);
  dl_scene_free(&b);
  /* grains from a file: the grains count, not the path */
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/tests/scenes/good", src_dir());
  struct dl_error err;
  const char *t = "effects = [\"gravity\"];\ngrains = { file = \"three.csv\"; };\n"
                  "container = { width = 4; };\ndeposition = { enabled = false; };\n";
  dl_scene_free(&a);
  DL_CHECK(dl_scene_parse(t, "a.cfg", dir, &a, &err) == DL_OK);
  DL_CHECK(dl_scene_parse(t, "b.cfg", dir, &b, &err) == DL_OK);
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 0);
  if (b.init.n == 3) b.init.vx[2] = 1e-3;
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 1);
  DL_CHECK_MSG(strcmp(buf, "grains.file") == 0, "%s", buf);
  dl_scene_free(&a);
  dl_scene_free(&b);
}

static void t_misc(void) {
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_GRAVITY), "gravity") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_NORMAL_DAMPING), "normal_damping") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_FRICTION), "friction") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_WALL_FRICTION), "wall_friction") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_DRAG), "drag") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_DILATION), "dilation") == 0);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_CLAMP), "clamp_normal") == 0);
  DL_CHECK(dl_effect_name(0) == NULL && dl_effect_name(3) == NULL && dl_effect_name(1u << 9) == NULL);
  /* parse errors of libconfig carry FILE:LINE */
  expect_parse("effects = [\"gravity\"];\n\ngrains = { count = = 10; };\n", "q.cfg", NULL,
               DL_ERR_SCENE, "q.cfg:3: syntax error");
  /* unreadable scene file */
  struct dl_scene sc;
  struct dl_error err = {DL_OK, ""};
  DL_CHECK(dl_scene_load("/nonexistent/dir/x.cfg", &sc, &err) == DL_ERR_IO);
  DL_CHECK_MSG(strcmp(err.msg, "/nonexistent/dir/x.cfg: cannot open scene file: No such file or "
                               "directory") == 0, "%s", err.msg);
  dl_scene_free(&sc);
  /* arguments */
  DL_CHECK(dl_scene_parse(NULL, "x", NULL, &sc, &err) == DL_ERR_ARG);
  DL_CHECK(dl_scene_parse("", "x", NULL, NULL, &err) == DL_ERR_ARG);
  DL_CHECK(dl_scene_load(NULL, &sc, NULL) == DL_ERR_ARG);
  dl_scene_free(NULL);
  /* an empty scene names the first missing field */
  expect_parse("", "e.cfg", NULL, DL_ERR_SCENE,
               "e.cfg:1: effects = (missing): required, e.g. effects = [\"gravity\", "
               "\"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];");
}

/* contact.slip: the default, both rules, refusals with the line, the effect bit and the
 * physics diff (a branch names it as the physics it changes). */
static void t_slip(void) {
  struct dl_scene a, b;
  char buf[256];
  DL_CHECK(parse_ok(BASE, &a) == DL_OK);
  DL_CHECK(a.slip == DL_SLIP_CUT && !(a.effects & DL_EFFECT_SLIP_NEVER));
  DL_CHECK(parse_ok(BASE "contact = { slip = \"cut\"; };\n", &b) == DL_OK);
  DL_CHECK(b.slip == DL_SLIP_CUT && !(b.effects & DL_EFFECT_SLIP_NEVER));
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 0);
  dl_scene_free(&b);
  DL_CHECK(parse_ok(BASE "contact = { slip = \"never\"; };\n", &b) == DL_OK);
  DL_CHECK(b.slip == DL_SLIP_NEVER && (b.effects & DL_EFFECT_SLIP_NEVER));
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 1);
  DL_CHECK_MSG(strcmp(buf, "contact.slip") == 0, "%s", buf);
  /* the bit and the field must agree in a hand-built struct */
  struct dl_error err;
  b.effects &= ~(unsigned)DL_EFFECT_SLIP_NEVER;
  DL_CHECK(dl_scene_validate(&b, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "contact.slip = \"never\": disagrees with the slip bit of effects");
  b.effects |= DL_EFFECT_SLIP_NEVER;
  b.slip = 7;
  DL_CHECK(dl_scene_validate(&b, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "contact.slip = 7: not a slip rule");
  b.slip = DL_SLIP_NEVER;
  dl_scene_free(&b);
  dl_scene_free(&a);
  expect_parse(BASE "contact = { slip = \"paper\"; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.slip = \"paper\": unknown slip rule (known: \"cut\": the spring is "
               "cut back to the Coulomb cap, the default; \"never\": the spring is never cut, only "
               "the force is capped)");
  expect_parse(BASE "contact = { slip = 1; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.slip = 1: must be a string: \"cut\" or \"never\"");
  DL_CHECK(strcmp(dl_slip_name(DL_SLIP_CUT), "cut") == 0 && strcmp(dl_slip_name(DL_SLIP_NEVER), "never") == 0);
  DL_CHECK(dl_slip_name(2) == NULL);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_SLIP_NEVER), "slip_never") == 0);
}

/* contact.kt_scaling: the default, both values, the effect bit and the physics diff; an
 * unknown value is refused naming the file, its line, the key and the values it takes. */
static void t_kt_scaling(void) {
  struct dl_scene a, b;
  char buf[256];
  DL_CHECK(parse_ok(BASE, &a) == DL_OK);
  DL_CHECK(a.kt_scaling == DL_KT_CONSTANT && !(a.effects & DL_EFFECT_KT_REFF));
  DL_CHECK(parse_ok(BASE "contact = { kt_scaling = \"constant\"; };\n", &b) == DL_OK);
  DL_CHECK(b.kt_scaling == DL_KT_CONSTANT && b.effects == a.effects);
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 0);
  dl_scene_free(&b);
  DL_CHECK(parse_ok(BASE "contact = { kt_scaling = \"reff\"; slip = \"never\"; };\n", &b) == DL_OK);
  DL_CHECK(b.kt_scaling == DL_KT_REFF && (b.effects & DL_EFFECT_KT_REFF) && (b.effects & DL_EFFECT_SLIP_NEVER));
  DL_CHECK(b.effects == (a.effects | DL_EFFECT_KT_REFF | DL_EFFECT_SLIP_NEVER));
  DL_CHECK(dl_scene_physics_diff(&a, &b, buf, sizeof buf) == 2);
  DL_CHECK_MSG(strcmp(buf, "contact.slip, contact.kt_scaling") == 0, "%s", buf);
  /* the bit and the field must agree in a hand-built struct */
  struct dl_error err;
  b.effects &= ~(unsigned)DL_EFFECT_KT_REFF;
  DL_CHECK(dl_scene_validate(&b, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "contact.kt_scaling = \"reff\": disagrees with the k_t scaling bit of effects");
  b.effects |= DL_EFFECT_KT_REFF;
  DL_CHECK(dl_scene_validate(&b, &err) == DL_OK);
  b.kt_scaling = 2;
  DL_CHECK(dl_scene_validate(&b, &err) == DL_ERR_SCENE);
  DL_CHECK_STR_CONTAINS(err.msg, "contact.kt_scaling = 2: not a tangential stiffness scaling (known: "
                                 "\"constant\", \"reff\")");
  b.kt_scaling = DL_KT_REFF;
  dl_scene_free(&b);
  dl_scene_free(&a);
  expect_parse(BASE "contact = {\n  kt_scaling = \"r_eff\";\n};\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:5: contact.kt_scaling = \"r_eff\": unknown tangential stiffness scaling (known: "
               "\"constant\": k_t for every contact, the default; \"reff\": 2 k_t r_eff / R, scaled "
               "with r_eff as the normal force is)");
  expect_parse(BASE "contact = { kt_scaling = true; };\n", "q.cfg", NULL, DL_ERR_SCENE,
               "q.cfg:4: contact.kt_scaling = true: must be a string: \"constant\" or \"reff\"");
  /* from a file: the message names it */
  char path[] = "/tmp/dl_scene_kt_XXXXXX";
  const int fd = mkstemp(path);
  DL_CHECK(fd >= 0);
  if (fd >= 0) {
    FILE *f = fdopen(fd, "w");
    fputs(BASE "contact = { kt_scaling = \"linear\"; };\n", f);
    fclose(f);
    struct dl_scene c;
    DL_CHECK(dl_scene_load(path, &c, &err) == DL_ERR_SCENE);
    char want[512];
    snprintf(want, sizeof want, "%s:4: contact.kt_scaling = \"linear\": unknown tangential stiffness "
             "scaling (known: \"constant\"", path);
    DL_CHECK_MSG(strncmp(err.msg, want, strlen(want)) == 0, "%s", err.msg);
    DL_CHECK_STR_CONTAINS(err.msg, "\"reff\": 2 k_t r_eff / R");
    remove(path);
  }
  DL_CHECK(strcmp(dl_kt_scaling_name(DL_KT_CONSTANT), "constant") == 0 &&
           strcmp(dl_kt_scaling_name(DL_KT_REFF), "reff") == 0);
  DL_CHECK(dl_kt_scaling_name(2) == NULL && dl_kt_scaling_name(-1) == NULL);
  DL_CHECK(strcmp(dl_effect_name(DL_EFFECT_KT_REFF), "kt_reff") == 0);
  DL_CHECK(DL_EFFECT_ALL == 0x1ffu);
}

static const struct {
  const char *name;
  void (*fn)(void);
} groups[] = {
    {"defaults", t_defaults},     {"derived", t_derived},         {"examples", t_examples},
    {"good", t_good},             {"fixtures", t_fixtures},       {"unknown_key", t_unknown_key},
    {"misspelled", t_misspelled}, {"wrong_type", t_wrong_type},   {"range", t_range},
    {"missing", t_missing},       {"inconsistent", t_inconsistent}, {"dt_limit", t_dt_limit},
    {"csv", t_csv},               {"duplicates", t_duplicates},   {"diff", t_diff},
    {"misc", t_misc},             {"slip", t_slip},               {"kt_scaling", t_kt_scaling},
};

int main(int argc, char **argv) {
  int ran = 0;
  for (size_t k = 0; k < sizeof groups / sizeof groups[0]; k++)
    if (argc < 2 || strcmp(argv[1], groups[k].name) == 0) {
      groups[k].fn();
      ran++;
    }
  if (!ran) {
    fprintf(stderr, "unknown test group %s\n", argv[1]);
    return 1;
  }
  DL_TEST_MAIN_END();
}
