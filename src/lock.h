/* lock.h — one writer per run folder: a kernel lock on DIR/lock backed by a lease in
 * DIR/lease (host, pid, start time, heartbeat, state).
 *
 * Internal (dl__). Taken by dl_run_open before anything in the folder is touched and
 * released by dl_run_close; a sweep point is a run folder, so `dilato sweep status` and
 * `dilato sweep local` read the same lease to tell whether a point is running. Readers
 * (dl__lock_probe) never take the lock and never write. What the lock guarantees on
 * local disks, NFS and Lustre, and why the lease backs it: docs/robustness.md ("One
 * writer per run folder"). */
#ifndef DILATO_LOCK_H
#define DILATO_LOCK_H

#include <stddef.h>

#include "dilato/status.h"

#define DL_LOCK_FILE "lock"   /* DIR/lock: the file the kernel lock is taken on (kept) */
#define DL_LEASE_FILE "lease" /* DIR/lease: who writes DIR (removed at release)        */

/* What a lease says about its holder. */
struct dl_lease {
  char host[256];       /* gethostname() of the holder                               */
  long pid;             /* its process id on that host                               */
  long long pid_start;  /* its start in clock ticks since boot (/proc/PID/stat, 22)  */
  double start;         /* when it took the folder [s since the epoch]               */
  double heartbeat;     /* its last heartbeat [s since the epoch]                    */
  double beat;          /* its heartbeat interval [s]                                */
  char state[16];       /* "running", or "stopping" (writing its last checkpoint)    */
  char runner[256];     /* DILATO_RUNNER of the holder ("slurm JOB TASK", "local …") */
  int kernel_lock;      /* 1 the holder also holds the kernel lock, 0 it could not   */
};

struct dl_lock;

/* Take DIR for writing (creating DIR when missing). Refuses with DL_ERR_BUSY and a
 * message naming the holder (pid, host, start time) when another live process holds it;
 * when the holder is writing its last checkpoint (state "stopping", a requeue racing
 * the old job), waits for it up to DILATO_LOCK_WAIT seconds (default 120) first. A
 * stale lease (its process is gone, or, from another host, its heartbeat stopped) is
 * taken over; *note (may be NULL, size note_size) then says whose. */
enum dl_status dl__lock_take(const char *dir, struct dl_lock **out, char *note, size_t note_size,
                             struct dl_error *err);

/* Mark the holder as stopping (writing its last checkpoint): async-signal-safe. */
void dl__lock_stopping(struct dl_lock *lk);

/* Release: the lease is removed, the kernel lock dropped; a folder the lock created and
 * that holds nothing else is removed again. NULL is fine. */
void dl__lock_release(struct dl_lock *lk);

/* Read-only: is DIR being written? 1 yes (*holder filled), 0 no (a stale or missing
 * lease; *holder filled when a stale one was found, pid 0 otherwise). Never creates,
 * never locks, never blocks. */
int dl__lock_probe(const char *dir, struct dl_lease *holder);

/* "pid 123 on node12, started 2026-12-25 01:40:00 UTC, heartbeat 3 s ago" */
void dl__lease_describe(const struct dl_lease *l, char *buf, size_t size);

#endif
