/* isolate.h — run a check of an untrusted file in a forked child, so that a crash or a
 * runaway loop inside a library (HDF5 is not hardened against hostile files) becomes an
 * error message instead of taking the process down.
 *
 * The child runs fn(arg, out, &len, err), sends back the status, the message and up to
 * out_cap bytes of `out` through a pipe and exits with _exit. The child ignores SIGTERM,
 * SIGINT and SIGUSR1 (a job-wide signal is the parent's to handle; the child's verdict
 * must not be "killed") and gets a CPU-time limit, so a loop inside HDF5 ends as SIGXCPU,
 * and an address-space limit, so an allocation HDF5 sizes from the file fails.
 * Where fork is not available the check runs in-process. */
#ifndef DILATO_RESTART_ISOLATE_H
#define DILATO_RESTART_ISOLATE_H

#include <stddef.h>

#include "dilato/status.h"

typedef enum dl_status (*dl__isolated_fn)(void *arg, void *out, size_t *out_len, struct dl_error *err);

/* Runs fn isolated. `what` names the file in messages ("PATH: unreadable: ... (signal N)").
 * cpu_seconds bounds the child's CPU time, mem_bytes (0: no bound) what it may add to
 * the address space it inherits (a failed allocation is then a refusal). *out_len is set to the bytes returned. A child
 * killed by a signal gives DL_ERR_CORRUPT "WHAT: unreadable: reading it crashed the HDF5
 * library (signal N, NAME)"; *signal_out (may be NULL) is then N, else 0. */
enum dl_status dl__isolated(dl__isolated_fn fn, void *arg, const char *what, long cpu_seconds,
                            unsigned long long mem_bytes, void *out, size_t out_cap, size_t *out_len,
                            int *signal_out, struct dl_error *err);

/* The checkpoint verifier of dl_checkpoint_verify run in-process (restart/checkpoint.c),
 * for the fuzz targets, which must see a crash where it happens. */
struct dl_scene;
struct dl_ckpt_info;
enum dl_status dl__checkpoint_check_inprocess(const char *path, const struct dl_scene *expect,
                                              struct dl_ckpt_info *info, struct dl_error *err);

#endif
