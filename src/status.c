/* status.c — message texts of enum dl_status and the dl_error helpers. */
#include "dilato/status.h"

#include <stdio.h>
#include <string.h>

const char *dl_status_str(enum dl_status s) {
  switch (s) {
#define DL__STATUS_CASE(name, value, text) \
  case name:                               \
    return text;
    DL_STATUS_TABLE(DL__STATUS_CASE)
#undef DL__STATUS_CASE
  }
  return "unknown status";
}

enum dl_status dl_error_set(struct dl_error *err, enum dl_status s, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->status = s;
  }
  return s;
}

void dl_error_prefix(struct dl_error *err, const char *fmt, ...) {
  if (!err) return;
  char pre[DL_ERROR_MSG_MAX], old[DL_ERROR_MSG_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(pre, sizeof pre, fmt, ap);
  va_end(ap);
  memcpy(old, err->msg, sizeof old);
  snprintf(err->msg, sizeof err->msg, "%.1000s: %.1000s", pre, old);
}
