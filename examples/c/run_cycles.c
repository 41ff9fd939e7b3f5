/* run_cycles.c — run a scene in a run folder and print the packing fraction per cycle.
 *
 *   run_cycles SCENE.cfg OUT_DIR
 *
 * The library's run loop (dilato/run.h) owns the run folder: the snapshot series
 * OUT_DIR/series.h5, the checkpoints in OUT_DIR/restart/ and the decision to start fresh
 * or to resume; this is what `dilato run` does, minus the option parsing. The program
 * watches the run through an observer (options.observe): the loop calls it with
 * read-only access to the simulation at every cycle boundary (and after every stretch
 * of steps, and, if asked, at K phases of each cycle). Run it a second time on the same
 * OUT_DIR and it finds the run complete and prints the last cycle only.
 *
 * Output: one line per cycle boundary, "cycle C step N phi X", φ being the bulk packing
 * fraction (dl_sim_bulk_phi: 5 d above the floor to 5 d below the surface). */
#include <stdio.h>

#include <dilato/dilato.h>
#include <dilato/run.h>
#include <dilato/scene.h>

/* The library never prints: its notes and errors come here. */
static void on_message(void *user, enum dl_run_level level, const char *text) {
  (void)user;
  if (level == DL_RUN_NOTE) fprintf(stderr, "run_cycles: %s\n", text);
}

static void print_cycle(const struct dl_sim *sim) {
  struct dl_sim_stats s;
  dl_sim_stats(sim, &s);
  printf("cycle %ld step %lld phi %.9f\n", dl_sim_cycle(sim), (long long)dl_sim_step(sim), s.phi);
}

/* The observer: a line at each cycle boundary; 0 = go on (nonzero would stop the run). */
static int on_event(void *user, const struct dl_run_event *ev) {
  long *printed = user;
  if (ev->kind == DL_RUN_EVENT_CYCLE) {
    print_cycle(ev->sim);
    *printed = ev->cycle;
  }
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: run_cycles SCENE.cfg OUT_DIR\n");
    return 2;
  }
  struct dl_error err = {0};
  struct dl_scene sc;
  if (dl_scene_load(argv[1], &sc, &err) != DL_OK) { /* parsed and validated, or refused */
    fprintf(stderr, "run_cycles: %s\n", err.msg);
    return 1;
  }
  long printed = -1;        /* last cycle printed */
  struct dl_run_options o;
  dl_run_options_init(&o);
  o.threads = 1;            /* the bits are the same for every thread count */
  o.message = on_message;
  o.observe = on_event;
  o.user = &printed;
  struct dl_run *run = NULL;
  enum dl_status st = dl_run_open(&sc, argv[2], &o, &run, &err); /* fresh, or resume */
  dl_scene_free(&sc);       /* the run keeps its own copy */
  if (st != DL_OK) return 1;
  /* to the end; the run writes its frames and checkpoints on its own schedule */
  st = dl_run_advance(run, 0, &err);
  if (st != DL_OK) fprintf(stderr, "run_cycles: %s\n", err.msg);
  if (st == DL_OK && printed < 0) print_cycle(dl_run_sim(run)); /* complete already */
  /* a finished run has closed its series and written its final checkpoint */
  enum dl_status cst = dl_run_close(run, &err);
  return st == DL_OK && cst == DL_OK ? 0 : 1;
}
