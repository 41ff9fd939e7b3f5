/* dilato/status.h — error codes of the whole library.
 *
 * Every fallible function returns an enum dl_status. Codes and their message text
 * come from one X-macro table, so a new code cannot lack a message. Detailed,
 * human-readable context (file, line, field, value) travels in a struct dl_error
 * that the caller owns; the library never prints and never exits on its own. */
#ifndef DILATO_STATUS_H
#define DILATO_STATUS_H

#include <stdarg.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DL_STATUS_TABLE(X)                                                     \
  X(DL_OK, 0, "ok")                                                            \
  X(DL_ERR_NOMEM, -1, "out of memory")                                         \
  X(DL_ERR_ARG, -2, "invalid argument")                                        \
  X(DL_ERR_IO, -3, "input/output error")                                       \
  X(DL_ERR_SCENE, -4, "invalid scene")                                         \
  X(DL_ERR_CSV, -5, "invalid grains CSV file")                                 \
  X(DL_ERR_HDF5, -6, "HDF5 error")                                             \
  X(DL_ERR_CORRUPT, -7, "corrupt or truncated file")                           \
  X(DL_ERR_SCHEMA, -8, "unsupported schema version")                           \
  X(DL_ERR_MISMATCH, -9, "checkpoint does not match scene")                    \
  X(DL_ERR_UNSTABLE, -10, "simulation became unstable")                        \
  X(DL_ERR_SERIES, -11, "invalid snapshot series")                             \
  X(DL_ERR_NOTFOUND, -12, "not found")                                         \
  X(DL_INTERRUPTED, -13, "interrupted (a signal or a stop request)")          \
  X(DL_ERR_BUSY, -14, "run folder is being written by another process")         \
  X(DL_ERR_NOSPACE, -15, "no space left on the device")

enum dl_status {
#define DL__STATUS_ENUM(name, value, text) name = value,
  DL_STATUS_TABLE(DL__STATUS_ENUM)
#undef DL__STATUS_ENUM
};

/* Fixed-size message buffer filled by the library on error ("where: what"). */
#define DL_ERROR_MSG_MAX 2048
struct dl_error {
  enum dl_status status;        /* last status set */
  char msg[DL_ERROR_MSG_MAX];   /* e.g. "quick.cfg:14: contact.kn = -5: must be > 0" */
};

/* The short text of a status code ("invalid scene"). Never NULL. */
const char *dl_status_str(enum dl_status s);

/* Set err (if non-NULL) to status s with a printf-style message; returns s. */
enum dl_status dl_error_set(struct dl_error *err, enum dl_status s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prepend "prefix: " to an existing message (adds context on the way up). */
void dl_error_prefix(struct dl_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
