/* cmd_status.c — `dilato status RUN_DIR...`: where a run is, also while it runs.
 *
 * A run rewrites RUN_DIR/status.txt with every progress report (run.c: pid, host, stage,
 * step, cycle, φ, rate, ETA, last checkpoint; key = value lines, replaced atomically).
 * status reads it, says whether the run is still going (the pid is alive on this host and
 * the file is fresh) and names the newest checkpoint in RUN_DIR/restart/ with its age.
 * A folder without status.txt (a run of an older dilato, or one never reported) is
 * described from its newest valid checkpoint alone. Exit status: 0 every folder could be
 * described, 1 otherwise, 2 usage. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "dilato/checkpoint.h"
#include "dilato/dilato.h"

static const char *dl__status_help =
    "usage: dilato status RUN_DIR [RUN_DIR ...]\n"
    "\n"
    "Shows where a run is: running or not, stage, step, cycle (done/planned), packing\n"
    "fraction φ, speed (particle-steps/s), ETA and the newest checkpoint with its age.\n"
    "Works while the run is going: `dilato run` rewrites RUN_DIR/status.txt with every\n"
    "progress report (output.report_seconds, also with --quiet). Without status.txt the\n"
    "newest valid checkpoint in RUN_DIR/restart/ is described.\n"
    "The series of a running run is read by the analysis tools and `dilato export` from\n"
    "its copy at the last checkpoint (RUN_DIR/restart/series-backup.h5).\n"
    "\n"
    "Exit status: 0 every folder described, 1 a folder holds neither, 2 usage.\n";

struct dl__st {
  char kv[24][2][PATH_MAX + 64];
  int n;
};

static const char *dl__get(const struct dl__st *s, const char *key) {
  for (int k = 0; k < s->n; k++)
    if (!strcmp(s->kv[k][0], key)) return s->kv[k][1];
  return NULL;
}

static int dl__read_status(const char *path, struct dl__st *s) {
  FILE *f = fopen(path, "r");
  s->n = 0;
  if (!f) return -1;
  char line[PATH_MAX + 64];
  while (s->n < 24 && fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    char *eq = strstr(line, " = ");
    if (!eq) continue;
    *eq = 0;
    char *v = eq + 3;
    v[strcspn(v, "\n")] = 0;
    snprintf(s->kv[s->n][0], sizeof s->kv[s->n][0], "%s", line);
    snprintf(s->kv[s->n][1], sizeof s->kv[s->n][1], "%s", v);
    s->n++;
  }
  fclose(f);
  return s->n > 0 ? 0 : -1;
}

static void dl__age(char *buf, size_t len, double sec) {
  if (sec < 120) snprintf(buf, len, "%.0f s ago", sec);
  else if (sec < 7200) snprintf(buf, len, "%.0f min ago", sec / 60);
  else snprintf(buf, len, "%.1f h ago", sec / 3600);
}

static void dl__hms2(char *buf, size_t len, double sec) {
  snprintf(buf, len, "%02ld:%02d:%02d", (long)(sec / 3600), (int)(sec / 60) % 60, (int)sec % 60);
}

static int dl__status_one(const char *dir) {
  char path[PATH_MAX + 32], restart[PATH_MAX + 32], ck[PATH_MAX + 64] = "", host[256] = "", age[64];
  struct dl__st s;
  snprintf(path, sizeof path, "%s/status.txt", dir);
  snprintf(restart, sizeof restart, "%s/restart", dir);
  gethostname(host, sizeof host - 1);
  struct timespec wall;
  clock_gettime(CLOCK_REALTIME, &wall);
  const double now = (double)wall.tv_sec + 1e-9 * (double)wall.tv_nsec;
  int have = dl__read_status(path, &s) == 0;
  struct dl_error err = {0};
  struct dl_ckpt_info info;
  memset(&info, 0, sizeof info);
  int have_ck = dl_checkpoint_latest(restart, ck, sizeof ck, NULL, 0, &err) == DL_OK &&
                dl_checkpoint_inspect(ck, &info, &err) == DL_OK;
  if (!have && !have_ck) {
    dl_ckpt_info_free(&info);
    fprintf(stderr, "dilato status: %s: no status.txt and no valid checkpoint in %s\n", dir,
            restart);
    return DL_EXIT_FAIL;
  }
  printf("%s\n", dir);
  if (have) {
    const char *pid = dl__get(&s, "pid"), *h = dl__get(&s, "host"), *up = dl__get(&s, "updated");
    const char *stage = dl__get(&s, "stage"), *rs = dl__get(&s, "report_seconds");
    double updated = up ? atof(up) : 0, every = rs ? atof(rs) : 2.0;
    dl__age(age, sizeof age, now - updated);
    const char *state;
    char why[PATH_MAX + 64] = "";
    if (stage && !strcmp(stage, "done")) {
      state = "done";
    } else if (h && strcmp(h, host)) {
      state = now - updated < 10 * every + 60 ? "running" : "not reporting";
      snprintf(why, sizeof why, " (pid %s on %s; cannot check from here)", pid ? pid : "?", h);
    } else if (pid && kill((pid_t)atol(pid), 0) != 0 && errno == ESRCH) {
      state = "stopped";
      snprintf(why, sizeof why, " (pid %s is gone; rerun the same `dilato run` to continue)",
               pid);
    } else {
      state = "running";
      snprintf(why, sizeof why, " (pid %s on %s)", pid ? pid : "?", h ? h : "?");
    }
    printf("  state:      %s%s, last report %s\n", state, why, age);
    printf("  stage:      %s, step %s\n", stage ? stage : "?", dl__get(&s, "step") ? dl__get(&s, "step") : "?");
    printf("  cycle:      %s/%s, phase %s\n", dl__get(&s, "cycle"), dl__get(&s, "cycles"),
           dl__get(&s, "phase"));
    printf("  grains:     %s of %s\n", dl__get(&s, "grains"), dl__get(&s, "grains_total"));
    printf("  phi:        %s\n", dl__get(&s, "phi"));
    const char *rate = dl__get(&s, "rate"), *eta = dl__get(&s, "eta_seconds"),
               *of = dl__get(&s, "eta_of");
    printf("  rate:       %.3g particle-steps/s\n", rate ? atof(rate) : 0.0);
    if (!strcmp(state, "running") && eta && atof(eta) >= 0) {
      char hms[32];
      /* the ETA counts from the last report */
      double left = fmax(0.0, atof(eta) - (now - updated));
      dl__hms2(hms, sizeof hms, left);
      printf("  ETA:        %s (%s)\n", hms, of && *of ? of : "?");
    } else {
      printf("  ETA:        -\n");
    }
  } else {
    printf("  state:      unknown (no status.txt: a run of an older dilato or never reported)\n");
    printf("  stage:      %s, step %lld\n", dl_sim_stage_name(info.stage), (long long)info.step);
    printf("  cycle:      %ld, phase %.6f\n", info.cycle, info.phase);
    printf("  grains:     %ld\n", info.n);
  }
  if (have_ck) {
    struct stat st;
    dl__age(age, sizeof age, stat(ck, &st) == 0 ? now - (double)st.st_mtime : 0.0);
    printf("  checkpoint: %s (step %lld, cycle %ld, %s)\n", ck, (long long)info.step, info.cycle,
           age);
  } else {
    printf("  checkpoint: none yet\n");
  }
  dl_ckpt_info_free(&info);
  return DL_EXIT_OK;
}

int dl_cli_status(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
    fputs(dl__status_help, argc < 2 ? stderr : stdout);
    return argc < 2 ? DL_EXIT_USAGE : DL_EXIT_OK;
  }
  int rc = DL_EXIT_OK;
  for (int a = 1; a < argc; a++)
    if (dl__status_one(argv[a]) != DL_EXIT_OK) rc = DL_EXIT_FAIL;
  return rc;
}
