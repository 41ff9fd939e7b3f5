/* test_team.c — the thread team's barrier and its CPU count (src/team.c, team.h).
 *   * The barrier orders memory: every thread writes its round number into its slot, crosses
 *     the barrier, checks that every slot holds the round, crosses again; 2, 3 and 4
 *     threads (more than this machine's cores), with the longest spin, the adaptive one,
 *     and no spin at all (every wait sleeps: the futex path, or the condition variable where there is
 *     none). The no-spin team must have slept (the slow path ran), and no round may be
 *     lost or seen early.
 *   * The cgroup CPU quota is read from a made-up tree: cgroup v2 cpu.max ("150000
 *     100000" = 1.5 CPUs; "max" = none; the tightest ancestor binds), v1
 *     cpu.cfs_quota_us / cpu.cfs_period_us (-1 = none), a malformed file (ignored), and
 *     dl__cpus_usable rounds the quota up and caps the affinity mask's count with it. */
#include <omp.h>
#include <stdatomic.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dl_test.h"
#include "team.h"

#define ROUNDS 4000

static _Atomic int slot[8];

/* nt threads, ROUNDS rounds; returns the rounds where a thread saw a wrong slot. */
static long bar_rounds(int nt, long spin_ns, int adapt, long *sleeps) {
  struct dl__barrier *b = aligned_alloc(64, sizeof *b);
  struct dl_sim *s = calloc(1, sizeof *s);
  s->team.bar_spin_ns = spin_ns;
  s->team.spin_env = !adapt; /* a fixed spin, as DILATO_BARRIER_SPIN_NS sets */
  dl__bar_init(b, s, nt);
  long bad = 0;
  for (int t = 0; t < 8; t++) atomic_store(&slot[t], -1);
#pragma omp parallel num_threads(nt) reduction(+ : bad)
  {
    const int t = omp_get_thread_num();
    int64_t epoch = 0;
    for (int r = 0; r < ROUNDS; r++) {
      atomic_store_explicit(&slot[t], r, memory_order_relaxed);
      dl__bar(b, t, nt, &epoch);
      for (int k = 0; k < nt; k++)
        if (atomic_load_explicit(&slot[k], memory_order_relaxed) != r) bad++;
      dl__bar(b, t, nt, &epoch);
    }
  }
  *sleeps = b->sleeps;
  dl__bar_fini(b, NULL);
  free(b);
  free(s);
  return bad;
}

static void test_barrier(void) {
  for (int nt = 2; nt <= 4; nt++) {
    long sl0 = 0, sl1 = 0, sla = 0;
    const long bad1 = bar_rounds(nt, DL_BAR_SPIN_NS, 0, &sl1);
    const long bad0 = bar_rounds(nt, 0, 0, &sl0);
    const long bada = bar_rounds(nt, DL_BAR_SPIN_NS, 1, &sla);
    printf("barrier, %d threads, %d crossings: spin %d ns: %ld sleeps; adaptive: %ld; no spin: %ld\n", nt,
           2 * ROUNDS * nt, DL_BAR_SPIN_NS, sl1, sla, sl0);
    DL_CHECK_MSG(bad1 == 0, "%d threads, spin: %ld wrong slots", nt, bad1);
    DL_CHECK_MSG(bada == 0, "%d threads, adaptive spin: %ld wrong slots", nt, bada);
    DL_CHECK_MSG(bad0 == 0, "%d threads, no spin: %ld wrong slots", nt, bad0);
    DL_CHECK_MSG(sl0 > 0, "%d threads, no spin: the sleeping path never ran", nt);
  }
}

static void put(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  DL_CHECK_MSG(f != NULL, "cannot write %s", path);
  if (!f) return;
  fputs(text, f);
  fclose(f);
}

static void test_cgroup(void) {
  char root[] = "/tmp/test_team.XXXXXX", p[1024], q[512], where[1024];
  DL_CHECK(mkdtemp(root) != NULL);
  /* v2: /a (1.5 CPUs) / b (max) / c (2.5 CPUs) */
  snprintf(p, sizeof p, "%s/a", root), mkdir(p, 0755);
  snprintf(p, sizeof p, "%s/a/b", root), mkdir(p, 0755);
  snprintf(p, sizeof p, "%s/a/b/c", root), mkdir(p, 0755);
  snprintf(p, sizeof p, "%s/a/cpu.max", root), put(p, "150000 100000\n");
  snprintf(p, sizeof p, "%s/a/b/cpu.max", root), put(p, "max 100000\n");
  snprintf(p, sizeof p, "%s/a/b/c/cpu.max", root), put(p, "250000 100000\n");
  snprintf(q, sizeof q, "%s/proc-v2", root), put(q, "0::/a/b/c\n");
  double c = dl__cgroup_cpus(q, root, where, sizeof where);
  snprintf(p, sizeof p, "%s/a", root);
  DL_CHECK_MSG(fabs(c - 1.5) < 1e-12 && !strcmp(where, p), "v2 nested: %g from %s", c, where);
  snprintf(q, sizeof q, "%s/proc-v2b", root), put(q, "0::/a/b\n");
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 1.5, 1e-12); /* max below, 1.5 above */
  snprintf(p, sizeof p, "%s/a/cpu.max", root), put(p, "max 100000\n");
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 0.0, 0.0); /* no quota anywhere */
  snprintf(p, sizeof p, "%s/a/cpu.max", root), put(p, "banana\n");
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 0.0, 0.0); /* malformed: ignored */
  /* v1: cpu,cpuacct hierarchy, 0.5 CPUs; a job without a quota (-1) */
  snprintf(p, sizeof p, "%s/cpu,cpuacct", root), mkdir(p, 0755);
  snprintf(p, sizeof p, "%s/cpu,cpuacct/job", root), mkdir(p, 0755);
  snprintf(p, sizeof p, "%s/cpu,cpuacct/job/cpu.cfs_quota_us", root), put(p, "50000\n");
  snprintf(p, sizeof p, "%s/cpu,cpuacct/job/cpu.cfs_period_us", root), put(p, "100000\n");
  snprintf(q, sizeof q, "%s/proc-v1", root), put(q, "5:memory:/job\n4:cpu,cpuacct:/job\n0::/\n");
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 0.5, 1e-12);
  snprintf(p, sizeof p, "%s/cpu,cpuacct/job/cpu.cfs_quota_us", root), put(p, "-1\n");
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 0.0, 0.0);
  snprintf(q, sizeof q, "%s/none", root);
  DL_CHECK_NEAR(dl__cgroup_cpus(q, root, NULL, 0), 0.0, 0.0); /* no /proc/self/cgroup */

  /* dl__cpus_usable on this process's own cgroup paths, under a made-up root with a
   * quota of 0.4 CPUs set on every cgroup this process is in: one CPU (rounded up) */
  FILE *f = fopen("/proc/self/cgroup", "r");
  char line[1024];
  while (f && fgets(line, sizeof line, f)) {
    line[strcspn(line, "\n")] = '\0';
    char *c1 = strchr(line, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    if (!c2) continue;
    *c2 = '\0';
    const char *ctl = c1 + 1, *cg = c2 + 1;
    char dir[900], cmd[1100];
    if (!ctl[0])
      snprintf(dir, sizeof dir, "%s%s", root, cg);
    else if (strstr(ctl, "cpu"))
      snprintf(dir, sizeof dir, "%s/%s%s", root, ctl, cg);
    else
      continue;
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    DL_CHECK(system(cmd) == 0);
    snprintf(p, sizeof p, "%s/cpu.max", dir), put(p, "40000 100000\n");
    snprintf(p, sizeof p, "%s/cpu.cfs_quota_us", dir), put(p, "40000\n");
    snprintf(p, sizeof p, "%s/cpu.cfs_period_us", dir), put(p, "100000\n");
  }
  if (f) fclose(f);
  char why[2048];
  setenv("DILATO_CGROUP_ROOT", root, 1);
  const int n = dl__cpus_usable(why, sizeof why);
  printf("with a 0.4-CPU quota: %d CPU (%s)\n", n, why);
  DL_CHECK_MSG(n == 1, "a quota of 0.4 CPUs gave %d CPUs (%s)", n, why);
  DL_CHECK(strstr(why, "quota of 0.4") != NULL);
  setenv("DILATO_CGROUP_ROOT", "/nonexistent", 1);
  const int m = dl__cpus_usable(why, sizeof why);
  printf("without a quota: %d CPUs (%s)\n", m, why);
  DL_CHECK(m == omp_get_num_procs());
  DL_CHECK(strstr(why, "no CPU quota") != NULL);
  unsetenv("DILATO_CGROUP_ROOT");
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
  DL_CHECK(system(cmd) == 0);
}

int main(void) {
  test_barrier();
  test_cgroup();
  DL_TEST_MAIN_END();
}
