/* launcher.c — `dilato` as installed: a small static program that blocks SIGTERM, SIGINT
 * and SIGUSR1 and execs the real program (build tree: DIR/libexec/dilato beside it;
 * installed: DIR/../libexec/dilato/dilato).
 *
 * Why: the real program is dynamically linked (HDF5, GSL, libconfig, OpenMP, zlib: some
 * 40 shared libraries), and a signal that arrives while the dynamic loader maps them
 * (5 ms, 45 ms on a loaded host) meets the default action: exit 143 or 138, which a
 * requeueing scheduler reads as a failure. A static program has no loader: its first
 * instructions block the signals, the mask survives exec, and the real program's first
 * constructor installs its handlers and unblocks them (tools/dilato/main.c), so a
 * signal at any moment after start is caught and exits 75. The exec costs about a
 * millisecond. DILATO_LAUNCHER is set to this program's path, so that `dilato sweep`
 * starts its points (and writes its Slurm scripts) through it. */
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef DL_LAUNCHER_INSTALLED
#define DL_LAUNCHER_INSTALLED "../libexec/dilato/dilato"
#endif

int main(int argc, char **argv) {
  (void)argc;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGUSR1);
  sigprocmask(SIG_BLOCK, &set, NULL);
  char self[PATH_MAX], real[PATH_MAX + 64];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    fprintf(stderr, "dilato: cannot find the program (/proc/self/exe: %s)\n", strerror(errno));
    return 1;
  }
  self[n] = 0;
  setenv("DILATO_LAUNCHER", self, 1);
  char *slash = strrchr(self, '/');
  *slash = 0;
  const char *cand[2] = {"libexec/dilato", DL_LAUNCHER_INSTALLED};
  for (int k = 0; k < 2; k++) {
    snprintf(real, sizeof real, "%s/%s", self, cand[k]);
    if (access(real, X_OK) == 0) {
      execv(real, argv);
      fprintf(stderr, "dilato: cannot run %s: %s\n", real, strerror(errno));
      return 1;
    }
  }
  fprintf(stderr, "dilato: the program is missing: neither %s/libexec/dilato nor %s/%s exists\n", self, self,
          DL_LAUNCHER_INSTALLED);
  return 1;
}
