/* test_run.c — the library's run loop (include/dilato/run.h) through its public API only.
 *
 * A straight run A to the end; a run B opened in its own folder, advanced part way,
 * stopped with dl_run_request_stop (a checkpoint, DL_INTERRUPTED), closed, reopened from
 * the same folder and continued to the end; a run C stopped and continued without being
 * closed. B and C must end in A's state (dl_sim_state_hash, and the final checkpoints
 * compared by dl_checkpoint_diff) with A's snapshot series, frame by frame and bit by bit
 * (series_compare, the program restart_kill.sh uses). Reopening a finished run folder
 * writes nothing new. Also: the messages reach the callback (none is printed by the
 * library), and a stop asked for before any step writes a checkpoint of that state.
 * Observers (options.observe): with K samples per cycle they see every cycle boundary and
 * the steps floor(S q / K) of every cycle, once each and in order, and the bits do not
 * change; a run in memory (no folder) writes nothing and ends in A's state; an observer
 * that returns nonzero stops the run.
 * Usage: test_run SERIES_COMPARE (run in a scratch folder). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/run.h"
#include "dilato/scene.h"
#include "dl_test.h"

static const char *SCENE =
    "effects = [\"gravity\", \"normal_damping\", \"friction\", \"wall_friction\", \"drag\", \"dilation\"];\n"
    "grains = { count = 120; seed = 11; };\n"
    "container = { width = 8.0; };\n"
    "deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };\n"
    "cycling = { amplitude = 5e-3; steps_per_cycle = 200; cycles = 8; };\n"
    "output = { snapshot_every = 1; snapshot_subframes = 3; checkpoint_every = 3; checkpoint_minutes = 0;\n"
    "           checkpoint_keep = 2; report_seconds = 1000; };\n";

/* What the callbacks saw. */
struct seen {
  int messages, resuming, stopped, progress, complete;
  char last[1024];
};

static void on_message(void *user, enum dl_run_level level, const char *text) {
  struct seen *s = user;
  (void)level;
  s->messages++;
  if (strstr(text, "resuming from")) s->resuming++;
  if (strstr(text, "stop requested at step")) s->stopped++;
  if (strstr(text, "is complete")) s->complete++;
  snprintf(s->last, sizeof s->last, "%s", text);
}

static void on_progress(void *user, const struct dl_run_progress *p) {
  struct seen *s = user;
  if (p->step >= 0) s->progress++;
}

static struct dl_run *open_run(const struct dl_scene *sc, const char *dir, struct seen *seen) {
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;
  o.message = on_message;
  o.progress = on_progress;
  o.user = seen;
  struct dl_run *run = NULL;
  struct dl_error err = {0};
  enum dl_status st = dl_run_open(sc, dir, &o, &run, &err);
  DL_CHECK_MSG(st == DL_OK && run, "dl_run_open %s: %s", dir, err.msg);
  return run;
}

/* Advance until the run has completed `cycles` cycles (or is done). */
static void advance_to_cycle(struct dl_run *run, long cycles) {
  struct dl_error err = {0};
  while (!dl_run_done(run) && dl_sim_cycle(dl_run_sim(run)) < cycles) {
    enum dl_status st = dl_run_advance(run, 777, &err); /* an odd stretch: not an event boundary */
    DL_CHECK_MSG(st == DL_OK, "advance: %s", err.msg);
    if (st != DL_OK) return;
  }
}

static uint64_t finish(struct dl_run *run) {
  struct dl_error err = {0};
  enum dl_status st = dl_run_advance(run, 0, &err);
  DL_CHECK_MSG(st == DL_OK, "advance to the end: %s", err.msg);
  DL_CHECK(dl_run_done(run));
  uint64_t h = dl_sim_state_hash(dl_run_sim(run));
  DL_CHECK(dl_run_close(run, &err) == DL_OK);
  return h;
}

/* Stop the run now: DL_INTERRUPTED, a checkpoint of this step, the message seen. */
static void stop_here(struct dl_run *run, struct seen *seen, const char *dir) {
  struct dl_error err = {0};
  const int before = seen->stopped;
  const int64_t step = dl_sim_step(dl_run_sim(run));
  dl_run_request_stop(run, 0);
  DL_CHECK(dl_run_advance(run, 0, &err) == DL_INTERRUPTED);
  DL_CHECK(dl_sim_step(dl_run_sim(run)) == step); /* no step after the request */
  DL_CHECK(seen->stopped == before + 1);
  /* a stop asked through the API is no signal: the status says either */
  DL_CHECK_MSG(strstr(dl_status_str(DL_INTERRUPTED), "stop request") != NULL, "DL_INTERRUPTED reads \"%s\"",
               dl_status_str(DL_INTERRUPTED));
  char ck[512], rd[512];
  snprintf(rd, sizeof rd, "%s/restart", dir);
  dl_checkpoint_name(rd, step, ck, sizeof ck);
  struct stat sb;
  DL_CHECK_MSG(stat(ck, &sb) == 0, "no checkpoint %s after the stop", ck);
}

/* What an observer saw: the events in order, checked as they come. */
struct watch {
  long K, S, cycles_seen, samples_seen, steps_seen, bad, stop_at_cycle;
  int64_t last_step, cycle_start;
  long next_q;
  char why[256];
};

static int on_event(void *user, const struct dl_run_event *ev) {
  struct watch *w = user;
  if (ev->step <= w->last_step && !w->bad) {
    w->bad = 1;
    snprintf(w->why, sizeof w->why, "step %lld after %lld", (long long)ev->step, (long long)w->last_step);
  }
  w->last_step = ev->step;
  if (ev->kind == DL_RUN_EVENT_STEPS) {
    w->steps_seen++;
    return 0;
  }
  if (ev->kind == DL_RUN_EVENT_CYCLE) {
    if (w->cycles_seen > 0 && w->next_q != w->K && !w->bad) {
      w->bad = 1;
      snprintf(w->why, sizeof w->why, "cycle %ld ended after sample %ld of %ld", ev->cycle, w->next_q - 1, w->K);
    }
    if (ev->phase != 0.0 && ev->stage == 2 && !w->bad) {
      w->bad = 1;
      snprintf(w->why, sizeof w->why, "cycle event at phase %g", ev->phase);
    }
    w->cycles_seen++;
    w->cycle_start = ev->step;
    w->next_q = 1;
    return w->stop_at_cycle > 0 && ev->cycle == w->stop_at_cycle;
  }
  /* a sample: the next q, at its step */
  const int64_t want = w->cycle_start + (w->S * ev->sample) / w->K;
  if ((ev->sample != w->next_q || ev->step != want) && !w->bad) {
    w->bad = 1;
    snprintf(w->why, sizeof w->why, "sample %ld at step %lld, expected sample %ld at %lld", ev->sample,
             (long long)ev->step, w->next_q, (long long)want);
  }
  w->next_q++;
  w->samples_seen++;
  return 0;
}

static int same_series(const char *cmp, const char *a, const char *b) {
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "'%s' '%s/series.h5' '%s/series.h5'", cmp, a, b);
  return system(cmd) == 0;
}

static int same_final_checkpoint(const char *a, const char *b) {
  char pa[512], pb[512], ra[512], rb[512], report[4096];
  struct dl_error err = {0};
  snprintf(ra, sizeof ra, "%s/restart", a);
  snprintf(rb, sizeof rb, "%s/restart", b);
  if (dl_checkpoint_latest(ra, pa, sizeof pa, NULL, 0, &err) != DL_OK) return 0;
  if (dl_checkpoint_latest(rb, pb, sizeof pb, NULL, 0, &err) != DL_OK) return 0;
  int identical = 0;
  if (dl_checkpoint_diff(pa, pb, &identical, report, sizeof report, &err) != DL_OK) return 0;
  if (!identical) fprintf(stderr, "%s", report);
  return identical;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: test_run SERIES_COMPARE\n");
    return 2;
  }
  const char *cmp = argv[1];
  if (system("rm -rf run_test && mkdir run_test") != 0) return 2;
  struct dl_scene sc;
  struct dl_error err = {0};
  if (dl_scene_parse(SCENE, "test_run.cfg", NULL, &sc, &err) != DL_OK) {
    fprintf(stderr, "scene: %s\n", err.msg);
    return 2;
  }

  /* A: straight to the end */
  struct seen sa = {0};
  const uint64_t hA = finish(open_run(&sc, "run_test/A", &sa));
  DL_CHECK(sa.resuming == 0);
  DL_CHECK(sa.progress >= 1); /* the report at the end */

  /* B: part way, stop, close; reopen the same folder; continue */
  struct seen sb = {0};
  struct dl_run *b = open_run(&sc, "run_test/B", &sb);
  advance_to_cycle(b, 4);
  DL_CHECK(!dl_run_done(b));
  stop_here(b, &sb, "run_test/B");
  DL_CHECK(dl_run_close(b, &err) == DL_OK);
  struct seen sb2 = {0};
  b = open_run(&sc, "run_test/B", &sb2);
  DL_CHECK(sb2.resuming == 1);
  const uint64_t hB = finish(b);
  DL_CHECK_MSG(hB == hA, "B %016llx vs A %016llx", (unsigned long long)hB, (unsigned long long)hA);
  DL_CHECK(same_series(cmp, "run_test/A", "run_test/B"));
  DL_CHECK(same_final_checkpoint("run_test/A", "run_test/B"));

  /* C: stopped twice (once at the very start, once mid-cycle) and continued without a close */
  struct seen scn = {0};
  struct dl_run *c = open_run(&sc, "run_test/C", &scn);
  stop_here(c, &scn, "run_test/C");
  advance_to_cycle(c, 2);
  DL_CHECK(dl_run_advance(c, 333, &err) == DL_OK); /* into the middle of cycle 3 */
  stop_here(c, &scn, "run_test/C");
  const uint64_t hC = finish(c);
  DL_CHECK(hC == hA);
  DL_CHECK(same_series(cmp, "run_test/A", "run_test/C"));

  /* a finished folder reopened: nothing left to do, the state and series stay A's */
  struct seen sa2 = {0};
  struct dl_run *a = open_run(&sc, "run_test/A", &sa2);
  DL_CHECK(sa2.resuming == 0 && sa2.complete == 1);
  DL_CHECK(finish(a) == hA);
  DL_CHECK(same_series(cmp, "run_test/A", "run_test/B"));

  /* --until-cycle as an option: the scene given is not changed, the run stops at 2 */
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;
  o.until_cycle = 2;
  struct dl_run *d = NULL;
  DL_CHECK(dl_run_open(&sc, "run_test/D", &o, &d, &err) == DL_OK);
  DL_CHECK(d && dl_run_advance(d, 0, &err) == DL_OK && dl_run_done(d));
  DL_CHECK(d && dl_sim_cycle(dl_run_sim(d)) == 2);
  DL_CHECK(sc.cycles == 8);
  dl_run_close(d, &err);

  /* a refusal reaches both err and the callback */
  struct seen se = {0};
  struct dl_run_options oe;
  dl_run_options_init(&oe);
  oe.message = on_message;
  oe.user = &se;
  oe.checkpoint = "run_test/nowhere/restart/ckpt-000000000001.h5";
  struct dl_run *e = NULL;
  DL_CHECK(dl_run_open(&sc, "run_test/E", &oe, &e, &err) != DL_OK);
  DL_CHECK(e == NULL);
  DL_CHECK_STR_CONTAINS(err.msg, "nowhere");
  DL_CHECK_STR_CONTAINS(se.last, err.msg);

  /* observed at K = 7 samples a cycle (200 steps: samples at 28, 57, 85, 114, 142, 171),
   * in its own folder: every event once and in order, and A's bits and series */
  struct watch w = {7, 200, 0, 0, 0, 0, 0, -1, 0, 1, ""};
  struct dl_run_options ow;
  dl_run_options_init(&ow);
  ow.threads = 1;
  ow.observe = on_event;
  ow.observe_samples = 7;
  ow.user = &w;
  struct dl_run *f = NULL;
  DL_CHECK(dl_run_open(&sc, "run_test/F", &ow, &f, &err) == DL_OK);
  DL_CHECK(finish(f) == hA);
  DL_CHECK_MSG(!w.bad, "observer: %s", w.why);
  DL_CHECK_MSG(w.cycles_seen == 9 && w.samples_seen == 8 * 6, "observer saw %ld cycle boundaries, %ld samples",
               w.cycles_seen, w.samples_seen);
  DL_CHECK(w.steps_seen > 0); /* the deposition's stretches */
  DL_CHECK(same_series(cmp, "run_test/A", "run_test/F"));

  /* in memory: no folder, nothing written, A's final state */
  struct watch wm = {3, 200, 0, 0, 0, 0, 0, -1, 0, 1, ""};
  ow.user = &wm;
  ow.observe_samples = 3;
  struct dl_run *g = NULL;
  DL_CHECK(dl_run_open(&sc, NULL, &ow, &g, &err) == DL_OK);
  DL_CHECK(finish(g) == hA);
  DL_CHECK_MSG(!wm.bad, "observer in memory: %s", wm.why);
  DL_CHECK(wm.cycles_seen == 9 && wm.samples_seen == 8 * 2);

  /* in memory, stopped by the observer at cycle 6 and continued; then from D's checkpoint
   * at cycle 2 (read only, not touched) to A's end */
  char ckA[512], latest[512];
  char skipped[256];
  DL_CHECK(dl_checkpoint_latest("run_test/D/restart", latest, sizeof latest, skipped, sizeof skipped, &err) == DL_OK);
  snprintf(ckA, sizeof ckA, "%s", latest);
  struct stat before, after;
  DL_CHECK(stat(ckA, &before) == 0);
  struct watch ws = {1, 200, 0, 0, 0, 0, 6, -1, 0, 1, ""};
  ow.user = &ws;
  ow.observe_samples = 0;
  ow.checkpoint = NULL;
  struct dl_run *h = NULL;
  DL_CHECK(dl_run_open(&sc, NULL, &ow, &h, &err) == DL_OK);
  DL_CHECK(h && dl_run_advance(h, 0, &err) == DL_INTERRUPTED);
  DL_CHECK(h && dl_sim_cycle(dl_run_sim(h)) == 6 && !dl_run_done(h));
  DL_CHECK(h && dl_run_advance(h, 0, &err) == DL_OK && dl_run_done(h)); /* and on to the end */
  DL_CHECK(h && dl_sim_state_hash(dl_run_sim(h)) == hA);
  dl_run_close(h, &err);
  ow.checkpoint = ckA;
  struct watch wc = {1, 200, 0, 0, 0, 0, 0, -1, 0, 1, ""};
  ow.user = &wc;
  DL_CHECK(dl_run_open(&sc, NULL, &ow, &h, &err) == DL_OK);
  DL_CHECK(finish(h) == hA);
  DL_CHECK(stat(ckA, &after) == 0 && after.st_mtime == before.st_mtime && after.st_size == before.st_size);
  DL_CHECK_MSG(wc.cycles_seen == 7 && !wc.bad, "from cycle 2: %ld boundaries %s", wc.cycles_seen, wc.why);

  dl_scene_free(&sc);
  DL_TEST_MAIN_END();
}
