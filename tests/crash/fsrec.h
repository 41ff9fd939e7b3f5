/* fsrec.h — the record format shared by the recording shim (fsrec.c) and the replayer
 * (crash_replay.c): a record is this header, then len1 bytes of path, len2 bytes of a
 * second path (rename's target) and dlen bytes of data (a write's bytes). Paths are
 * relative to the recorded root ("." is the root itself). */
#ifndef DL_FSREC_H
#define DL_FSREC_H

#include <stdint.h>

#define DL_FSREC_MAGIC 0x44524653u /* "SFRD" */

enum dl_fsrec_op {
  DL_FSREC_OPEN = 1,   /* handle, a = fd, flags, path                                  */
  DL_FSREC_WRITE,      /* handle, a = offset, data                                     */
  DL_FSREC_TRUNC,      /* handle, a = new length                                       */
  DL_FSREC_FALLOC,     /* handle, a = offset, b = length, flags = mode                 */
  DL_FSREC_FSYNC,      /* handle, a = 1 for fdatasync                                  */
  DL_FSREC_CLOSE,      /* handle, a = fd                                               */
  DL_FSREC_MKDIR,      /* path                                                         */
  DL_FSREC_RMDIR,      /* path                                                         */
  DL_FSREC_UNLINK,     /* path                                                         */
  DL_FSREC_RENAME,     /* path -> path2                                                */
  DL_FSREC_LOST,       /* something the shim could not record: the trace is refused   */
  DL_FSREC_CHILD_MUTATION /* a forked child changed something: the trace is refused    */
};

/* open flags as recorded (not the platform's O_* values) */
#define DL_FSREC_F_WRITE 1
#define DL_FSREC_F_CREAT 2
#define DL_FSREC_F_TRUNC 4
#define DL_FSREC_F_EXCL 8
#define DL_FSREC_F_APPEND 16
#define DL_FSREC_F_DIR 32
#define DL_FSREC_F_CREATED 64 /* the open created the file */

struct dl_fsrec_head {
  uint32_t magic, op;
  int32_t pid, child;
  int32_t handle, flags;
  int64_t a, b;
  uint32_t len1, len2;
  uint64_t dlen;
};

#endif
