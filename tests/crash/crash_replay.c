/* crash_replay.c — every crash state of a recorded checkpoint transaction, laid down as
 * a run folder and proved (docs/robustness.md, "Crash states of a checkpoint
 * transaction"; driver: tests/crash/crash_states.sh).
 *
 * Input: a trace written by the recording shim (fsrec.c) while `dilato run` wrote a run
 * folder from nothing. The replayer rebuilds the folder's history as inodes (contents)
 * and names (a namespace), and for every crash point p of the chosen transaction (the
 * first p operations of the run issued, the rest not) builds the states the crash model
 * allows:
 *   - names: a prefix of the namespace operations (create, mkdir, rmdir, unlink,
 *     rename) persists, at least up to the last fsync of a folder (the journal is
 *     ordered, and a folder's fsync commits every namespace operation before it; a
 *     file's fsync is not counted as committing any name);
 *   - data: the writes (and truncations) a file received since its last fsync may be
 *     persisted whole, dropped, or torn at a 4 KiB boundary; a file's content in a state
 *     is its content at its last fsync with the chosen writes applied in program order
 *     (bytes never written read as zeros: no stale data), under the names the chosen
 *     namespace gives it (a file whose creation is lost is gone, data and all).
 * The bound, per crash point p:
 *   "full"           every operation before p persisted (what a kill -9 leaves);
 *   "meta" (m < p)   the namespace operations from the m-th on lost, data persisted, for
 *                    every m since the last folder fsync;
 *   "none"           the same namespaces with every unsynced write of every file lost;
 *   and, with the whole namespace (with every namespace of "meta" too under --wide), for
 *   each file with unsynced writes, one file varied at a time:
 *   "suffixK"        its first K unsynced writes of the transaction persisted, the rest
 *                    lost (K = 0 .. W-1);
 *   "dropJ"          only its J-th unsynced write of the transaction lost (a later write
 *                    reached the disk before an earlier one);
 *   "headJ@B", "tailJ@B"  its writes before J persisted, write J torn at the 4 KiB
 *                    boundary B (only the part before B, or only the part from B), the
 *                    later ones lost: every boundary inside every write;
 *   "old-lost", "all-lost"  its unsynced writes from before the transaction lost (those
 *                    of the transaction kept), or all of them.
 * Variations that give the same bytes are built once.
 *
 * What each state must show (checked by the command `prove` runs, tests/crash/
 * check_state.sh): the run resumes from CRASH_EXPECT, the newest checkpoint the state
 * holds intact (every byte its writer wrote; a checkpoint name is given only to a
 * finished file, so one under its name that is intact must never be passed over), or,
 * with "none", starts afresh; it ends with the straight run's final state and series.
 * And the replayer itself checks durability: once a checkpoint was committed (renamed,
 * then its folder fsync'ed: where dl_checkpoint_write returns), every later state must
 * hold it or a newer one intact; a state that does not is a failure without a run.
 *
 * Proving a state (mode `prove`): the folder is written, the check command runs on it
 * under the recording shim, and its trace says which of the state's files were opened
 * without truncation (by any process of the check, forked children included). A later
 * state with the same names and the same bytes in every file of that read set makes
 * the same run (the programs are deterministic given what they read; the sizes of the
 * files not read count only for the free-space checks, which a disk with room never
 * trips), so it is proved by the same check; a state the same in every byte is proved by
 * the first. Every other state is run. --audit N runs every N-th state proved by a read
 * set as well, as a check of that reduction.
 *
 * Modes:
 *   crash_replay dump TRACE                       the operations, one a line (the first
 *                                                 column: the crash point after it - 1)
 *   crash_replay list TRACE --ckpt N [--wide]     the states of transaction N (1-based;
 *                                                 0: the last one, to the end of the trace)
 *   crash_replay make TRACE --ckpt N [--wide] --state ID DIR   lay state ID (from list) down
 *   crash_replay prove TRACE --ckpt N --work DIR [--jobs J] [--shim SO] [--wide]
 *                      [--audit N] [--max-fail F] [--verbose] -- CMD ARGS...
 *       CMD runs with CRASH_DIR (the state's folder, absent when the crash came before the
 *       run made it), CRASH_EXPECT (the newest checkpoint the state holds intact, or
 *       "none") and CRASH_STATE (its description) in the environment, and the shim's
 *       DL_FSREC_* and LD_PRELOAD set for it; exit 0 is a pass. The first three failed
 *       folders are kept in DIR; after F failures (default 10) the rest is not run.
 * A transaction runs from the end of the previous one (its prune included) to the end of
 * its own prune, so it holds the frames appended in between, the series' flush and fsync,
 * its copy, the checkpoint's writing and the prune; the last one runs to the end of the
 * trace. Exit status: 0 every state proved, 1 a state failed, 2 bad input. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fsrec.h"

#define BLOCK 4096
#define SUBSETS_MAX 8 /* windows of at most this many writes: every subset of them */

static void die(const char *fmt, const char *a) {
  fprintf(stderr, "crash_replay: ");
  fprintf(stderr, fmt, a);
  fprintf(stderr, "\n");
  exit(2);
}

static void *xmalloc(size_t n) {
  void *p = malloc(n ? n : 1);
  if (!p) die("%s", "out of memory");
  return p;
}
static void *xrealloc(void *p, size_t n) {
  p = realloc(p, n ? n : 1);
  if (!p) die("%s", "out of memory");
  return p;
}
static char *xstrdup(const char *s) {
  char *d = xmalloc(strlen(s) + 1);
  strcpy(d, s);
  return d;
}

/* ---------------------------------------------------------------- hashing ------- */

static uint64_t mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}
static uint64_t hash_bytes(const void *p, size_t n, uint64_t seed) {
  const unsigned char *s = p;
  uint64_t h = seed ^ (n * 0x9e3779b97f4a7c15ULL), w;
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    memcpy(&w, s + k, 8);
    h = (h ^ mix(w + k)) * 0x100000001b3ULL;
  }
  w = 0;
  if (n > k) memcpy(&w, s + k, n - k);
  return mix(h ^ mix(w + n));
}

/* ---------------------------------------------------------------- buffers ------- */

struct buf {
  unsigned char *p;
  size_t len, cap;
};
static void buf_size(struct buf *b, size_t n) { /* grows with zeros or cuts */
  if (n > b->cap) {
    size_t c = b->cap ? b->cap : 4096;
    while (c < n) c *= 2;
    b->p = xrealloc(b->p, c);
    b->cap = c;
  }
  if (n > b->len) memset(b->p + b->len, 0, n - b->len);
  b->len = n;
}
static void buf_copy(struct buf *d, const struct buf *s) {
  d->len = 0;
  buf_size(d, s->len);
  if (s->len) memcpy(d->p, s->p, s->len);
}
static void buf_write(struct buf *b, uint64_t off, const unsigned char *d, uint64_t n) {
  if (off + n > b->len) buf_size(b, (size_t)(off + n));
  if (n) memcpy(b->p + off, d, n);
}

/* ---------------------------------------------------------------- the trace ----- */

struct op {
  uint32_t kind;
  int32_t pid, child, handle, flags;
  int64_t a, b;
  char *p1, *p2;
  const unsigned char *data;
  uint64_t dlen;
  int ino;  /* the inode it acts on, -1 none (filled by resolve) */
  int meta; /* a namespace operation                           */
  int dop;  /* a data operation on ino                          */
  int sync; /* an fsync of ino                                  */
};

struct trace {
  unsigned char *raw;
  size_t rawlen;
  struct op *op; /* all records */
  long nop;
};

static void trace_read(const char *path, struct trace *t) {
  FILE *f = fopen(path, "rb");
  if (!f) die("cannot read the trace %s", path);
  size_t cap = 1 << 20;
  t->raw = xmalloc(cap);
  t->rawlen = 0;
  size_t n;
  while ((n = fread(t->raw + t->rawlen, 1, cap - t->rawlen, f)) > 0) {
    t->rawlen += n;
    if (t->rawlen == cap) t->raw = xrealloc(t->raw, cap *= 2);
  }
  fclose(f);
  long opcap = 1024;
  t->op = xmalloc((size_t)opcap * sizeof *t->op);
  t->nop = 0;
  size_t o = 0;
  while (o < t->rawlen) {
    struct dl_fsrec_head h;
    if (t->rawlen - o < sizeof h) die("%s: a truncated record at its end", path);
    memcpy(&h, t->raw + o, sizeof h);
    if (h.magic != DL_FSREC_MAGIC) die("%s: not a trace (bad record magic)", path);
    o += sizeof h;
    if (t->rawlen - o < (size_t)h.len1 + h.len2 + h.dlen) die("%s: a truncated record at its end", path);
    if (t->nop == opcap) t->op = xrealloc(t->op, (size_t)(opcap *= 2) * sizeof *t->op);
    struct op *p = &t->op[t->nop++];
    memset(p, 0, sizeof *p);
    p->kind = h.op;
    p->pid = h.pid;
    p->child = h.child;
    p->handle = h.handle;
    p->flags = h.flags;
    p->a = h.a;
    p->b = h.b;
    p->p1 = xmalloc(h.len1 + 1);
    memcpy(p->p1, t->raw + o, h.len1);
    p->p1[h.len1] = 0;
    o += h.len1;
    p->p2 = xmalloc(h.len2 + 1);
    memcpy(p->p2, t->raw + o, h.len2);
    p->p2[h.len2] = 0;
    o += h.len2;
    p->data = t->raw + o;
    p->dlen = h.dlen;
    o += h.dlen;
    p->ino = -1;
  }
}

static const char *kind_name(uint32_t k) {
  static const char *n[] = {"?", "open", "write", "trunc", "falloc", "fsync", "close", "mkdir",
                            "rmdir", "unlink", "rename", "LOST", "CHILD-MUTATION"};
  return k < sizeof n / sizeof n[0] ? n[k] : "?";
}

/* ---------------------------------------------------------------- names --------- */

struct ns {
  int n, cap;
  char **path;
  int *ino;
};
static int ns_find(const struct ns *s, const char *p) {
  for (int k = 0; k < s->n; k++)
    if (!strcmp(s->path[k], p)) return k;
  return -1;
}
static void ns_bind(struct ns *s, const char *p, int ino) {
  int k = ns_find(s, p);
  if (k >= 0) {
    s->ino[k] = ino;
    return;
  }
  if (s->n == s->cap) {
    s->cap = s->cap ? 2 * s->cap : 32;
    s->path = xrealloc(s->path, (size_t)s->cap * sizeof *s->path);
    s->ino = xrealloc(s->ino, (size_t)s->cap * sizeof *s->ino);
  }
  s->path[s->n] = xstrdup(p);
  s->ino[s->n++] = ino;
}
static void ns_remove_at(struct ns *s, int k) {
  free(s->path[k]);
  s->path[k] = s->path[s->n - 1];
  s->ino[k] = s->ino[s->n - 1];
  s->n--;
}
static void ns_free(struct ns *s) {
  for (int k = 0; k < s->n; k++) free(s->path[k]);
  free(s->path);
  free(s->ino);
  memset(s, 0, sizeof *s);
}
static void ns_copy(struct ns *d, const struct ns *s) {
  ns_free(d);
  for (int k = 0; k < s->n; k++) ns_bind(d, s->path[k], s->ino[k]);
}
/* Is `p` under the folder `dir` ("." is the root: everything but itself)? */
static int under(const char *p, const char *dir) {
  if (!strcmp(dir, ".")) return strcmp(p, ".") != 0;
  size_t l = strlen(dir);
  return !strncmp(p, dir, l) && p[l] == '/';
}
static void ns_rename(struct ns *s, const char *a, const char *b) {
  int k = ns_find(s, a);
  if (k < 0) return;
  int ino = s->ino[k];
  ns_remove_at(s, k);
  int j = ns_find(s, b);
  if (j >= 0) ns_remove_at(s, j);
  ns_bind(s, b, ino);
  /* a folder's entries move with it */
  for (int q = 0; q < s->n; q++)
    if (under(s->path[q], a)) {
      size_t la = strlen(a);
      char *np = xmalloc(strlen(b) + strlen(s->path[q]) - la + 1);
      sprintf(np, "%s%s", b, s->path[q] + la);
      free(s->path[q]);
      s->path[q] = np;
    }
}
static void ns_unlink(struct ns *s, const char *a) {
  int k = ns_find(s, a);
  if (k >= 0) ns_remove_at(s, k);
}

/* ---------------------------------------------------------------- inodes -------- */

struct inode {
  int dir;
  struct buf cur, dur; /* the content with every write so far; at its last fsync */
  long last_sync;      /* index + 1 of its last fsync (0: none)                    */
  long *dops;          /* indices of its data operations, in order                */
  long ndops, capdops;
  uint64_t hcur, hdur;
  int hcur_ok, hdur_ok;
};

struct model {
  struct trace t;
  long *mainop; /* indices of the main process's operations */
  long nmain;
  struct inode *in;
  int nin, capin;
  struct ns init; /* the namespace before the trace (empty: the folder did not exist) */
};

static int new_inode(struct model *M, int dir) {
  if (M->nin == M->capin) {
    M->capin = M->capin ? 2 * M->capin : 64;
    M->in = xrealloc(M->in, (size_t)M->capin * sizeof *M->in);
  }
  memset(&M->in[M->nin], 0, sizeof M->in[0]);
  M->in[M->nin].dir = dir;
  return M->nin++;
}

/* handle map: (pid, handle) -> inode */
struct hmap {
  uint64_t *key;
  int *val;
  size_t cap, n;
};
static void hmap_put(struct hmap *h, uint64_t k, int v) {
  if (2 * (h->n + 1) > h->cap) {
    size_t oc = h->cap;
    uint64_t *ok = h->key;
    int *ov = h->val;
    h->cap = oc ? 2 * oc : 1024;
    h->key = xmalloc(h->cap * sizeof *h->key);
    h->val = xmalloc(h->cap * sizeof *h->val);
    memset(h->key, 0, h->cap * sizeof *h->key);
    h->n = 0;
    for (size_t q = 0; q < oc; q++)
      if (ok[q]) hmap_put(h, ok[q], ov[q]);
    free(ok);
    free(ov);
  }
  size_t q = (size_t)mix(k) & (h->cap - 1);
  while (h->key[q] && h->key[q] != k) q = (q + 1) & (h->cap - 1);
  if (!h->key[q]) h->n++;
  h->key[q] = k;
  h->val[q] = v;
}
static int hmap_get(const struct hmap *h, uint64_t k) {
  if (!h->cap) return -1;
  size_t q = (size_t)mix(k) & (h->cap - 1);
  while (h->key[q]) {
    if (h->key[q] == k) return h->val[q];
    q = (q + 1) & (h->cap - 1);
  }
  return -1;
}
static void hmap_free(struct hmap *h) {
  free(h->key);
  free(h->val);
  memset(h, 0, sizeof *h);
}
static uint64_t hkey(int32_t pid, int32_t handle) {
  return ((uint64_t)(uint32_t)pid << 32 | (uint32_t)handle) + 1;
}

/* The logical pass: which inode each operation acts on, and what kind it is. Only the
 * main process's operations build the folder; a child that changed something, a second
 * process, or a record the shim lost make the trace unusable. */
static void resolve(struct model *M) {
  struct trace *t = &M->t;
  struct ns ns = {0};
  ns_copy(&ns, &M->init);
  struct hmap hm = {0};
  int32_t main_pid = t->nop ? t->op[0].pid : 0;
  M->mainop = xmalloc((size_t)(t->nop + 1) * sizeof *M->mainop);
  M->nmain = 0;
  char why[512];
  for (long k = 0; k < t->nop; k++) {
    struct op *o = &t->op[k];
    if (o->kind == DL_FSREC_LOST) die("the trace lost an operation (%s): record again", o->p1);
    if (o->kind == DL_FSREC_CHILD_MUTATION) {
      snprintf(why, sizeof why, "a forked child (pid %d) changed %s", o->pid, o->p1[0] ? o->p1 : "a file");
      die("%s: the crash model covers one writer", why);
    }
    if (o->child) continue; /* a verifier child's reads */
    if (o->pid != main_pid) {
      snprintf(why, sizeof why, "%d (the first was %d)", o->pid, main_pid);
      die("the trace holds a second process, pid %s: record one run", why);
    }
    M->mainop[M->nmain++] = k;
    switch (o->kind) {
    case DL_FSREC_OPEN: {
      int j = ns_find(&ns, o->p1);
      if (j >= 0) {
        o->ino = ns.ino[j];
        if ((o->flags & DL_FSREC_F_TRUNC) && !M->in[o->ino].dir) o->dop = 1; /* O_TRUNC: to 0 */
      } else if (o->flags & DL_FSREC_F_CREATED) {
        o->ino = new_inode(M, (o->flags & DL_FSREC_F_DIR) != 0);
        ns_bind(&ns, o->p1, o->ino);
        o->meta = 1;
      } else {
        die("the trace opens %s, which its folder never held (record from an empty folder)", o->p1);
      }
      hmap_put(&hm, hkey(o->pid, o->handle), o->ino);
      break;
    }
    case DL_FSREC_WRITE:
    case DL_FSREC_TRUNC:
    case DL_FSREC_FALLOC:
    case DL_FSREC_FSYNC:
      o->ino = hmap_get(&hm, hkey(o->pid, o->handle));
      if (o->ino < 0) die("%s on a handle the trace never opened", kind_name(o->kind));
      if (o->kind == DL_FSREC_FSYNC)
        o->sync = 1;
      else if (o->kind != DL_FSREC_FALLOC || !(o->flags & 1)) /* FALLOC_FL_KEEP_SIZE: no change */
        o->dop = 1;
      break;
    case DL_FSREC_MKDIR:
      o->ino = new_inode(M, 1);
      ns_bind(&ns, o->p1, o->ino);
      o->meta = 1;
      break;
    case DL_FSREC_RMDIR:
    case DL_FSREC_UNLINK:
      ns_unlink(&ns, o->p1);
      o->meta = 1;
      break;
    case DL_FSREC_RENAME:
      ns_rename(&ns, o->p1, o->p2);
      o->meta = 1;
      break;
    default:
      break;
    }
  }
  ns_free(&ns);
  hmap_free(&hm);
}

static void trace_free(struct trace *t) {
  for (long q = 0; q < t->nop; q++) {
    free(t->op[q].p1);
    free(t->op[q].p2);
  }
  free(t->op);
  free(t->raw);
  memset(t, 0, sizeof *t);
}

static void model_free(struct model *M) {
  for (int k = 0; k < M->nin; k++) {
    free(M->in[k].cur.p);
    free(M->in[k].dur.p);
    free(M->in[k].dops);
  }
  free(M->in);
  free(M->mainop);
  ns_free(&M->init);
  trace_free(&M->t);
}

/* Apply data operation o to b; part: 0 whole, else a torn write (head: bytes before
 * boundary, tail: bytes from it). */
enum { WHOLE, HEAD, TAIL };
static void apply_dop(struct buf *b, const struct op *o, int part, int64_t boundary) {
  switch (o->kind) {
  case DL_FSREC_OPEN: buf_size(b, 0); break;
  case DL_FSREC_WRITE:
    if (part == WHOLE)
      buf_write(b, (uint64_t)o->a, o->data, o->dlen);
    else if (part == HEAD)
      buf_write(b, (uint64_t)o->a, o->data, (uint64_t)(boundary - o->a));
    else
      buf_write(b, (uint64_t)boundary, o->data + (boundary - o->a), (uint64_t)(o->a + (int64_t)o->dlen - boundary));
    break;
  case DL_FSREC_TRUNC: buf_size(b, (size_t)o->a); break;
  case DL_FSREC_FALLOC:
    if ((size_t)(o->a + o->b) > b->len) buf_size(b, (size_t)(o->a + o->b));
    break;
  default: break;
  }
}

/* ---------------------------------------------------------------- transactions -- */

static int is_ckpt_name(const char *p) { /* restart/ckpt-<12 digits>.h5 */
  if (strncmp(p, "restart/ckpt-", 13) || strlen(p) != 13 + 12 + 3 || strcmp(p + 25, ".h5")) return 0;
  for (int k = 13; k < 25; k++)
    if (p[k] < '0' || p[k] > '9') return 0;
  return 1;
}

/* The crash points of transaction n (1-based; 0 the last): p in [lo, hi] over the main
 * operations, from the end of the previous transaction (its prune included) to the end
 * of this one (to the end of the trace for the last). Returns the number of
 * checkpoints. */
static long transaction(const struct model *M, long n, long *lo, long *hi) {
  long nck = 0, *end = xmalloc((size_t)(M->nmain + 1) * sizeof *end);
  for (long q = 0; q < M->nmain; q++) {
    const struct op *o = &M->t.op[M->mainop[q]];
    if (o->kind != DL_FSREC_RENAME || !is_ckpt_name(o->p2)) continue;
    /* the end: after the folder's fsync and the prune's deletes, before the next write
     * or namespace change of anything else */
    long e = q;
    for (long r = q + 1; r < M->nmain; r++) {
      const struct op *x = &M->t.op[M->mainop[r]];
      if (x->kind == DL_FSREC_UNLINK && !strncmp(x->p1, "restart/", 8)) e = r;
      else if (x->kind == DL_FSREC_FSYNC && M->in[x->ino].dir) e = r;
      else if (x->dop || x->meta) break;
    }
    end[nck++] = e;
  }
  if (nck == 0) {
    free(end);
    return 0;
  }
  if (n <= 0 || n > nck) n = nck;
  *lo = n == 1 ? 0 : end[n - 2] + 1;
  *hi = n == nck ? M->nmain : end[n - 1] + 1;
  free(end);
  return nck;
}

/* ---------------------------------------------------------------- states -------- */

/* One crash state: every name of its namespace with the content it holds. */
struct entry {
  const char *path;
  int ino, dir;
  uint64_t h;                /* content hash                         */
  const struct buf *content; /* valid while the state is being built */
  long win;                  /* its unsynced writes at the crash point */
};
struct state {
  char desc[160];
  long p, m;
  int n;
  struct entry *e;
  uint64_t key;   /* every name, type and content                  */
  uint64_t names; /* every name and type                           */
  char expect[64];
  char lost[64]; /* a committed checkpoint this state does not hold intact ("" none) */
};

static int entry_cmp(const void *a, const void *b) {
  return strcmp(((const struct entry *)a)->path, ((const struct entry *)b)->path);
}

struct walker; /* the enumeration */
typedef void (*state_fn)(struct walker *W, struct state *S);

struct walker {
  struct model *M;
  long lo, hi, p; /* p: operations applied so far (main-process indices) */
  int wide;
  struct ns cur, bar; /* all namespace operations before p; those before the last folder fsync */
  long barp;
  long committed; /* step of the newest checkpoint committed before p (-1 none): renamed, and
                     its folder fsync'ed after; every later state must hold it or a newer one */
  state_fn fn;
  void *user;
  struct buf scratch;
  long count, fam_full, fam_meta, fam_none, fam_var;
  uint64_t *seen_var;  /* content hashes of the variants of one file at one p */
  size_t nseen_var, capseen_var;
};

static const struct op *mop(const struct model *M, long q) { return &M->t.op[M->mainop[q]]; }

static void apply_meta(const struct model *M, struct ns *ns, const struct op *o) {
  switch (o->kind) {
  case DL_FSREC_OPEN:
  case DL_FSREC_MKDIR: ns_bind(ns, o->p1, o->ino); break;
  case DL_FSREC_RMDIR:
  case DL_FSREC_UNLINK: ns_unlink(ns, o->p1); break;
  case DL_FSREC_RENAME: ns_rename(ns, o->p1, o->p2); break;
  default: break;
  }
  (void)M;
}

static uint64_t cur_hash(struct inode *I) {
  if (!I->hcur_ok) I->hcur = hash_bytes(I->cur.p, I->cur.len, 1), I->hcur_ok = 1;
  return I->hcur;
}
static uint64_t dur_hash(struct inode *I) {
  if (!I->hdur_ok) I->hdur = hash_bytes(I->dur.p, I->dur.len, 1), I->hdur_ok = 1;
  return I->hdur;
}

/* Build and hand over the state with namespace ns; every inode at its current content
 * (durable: at its last fsync), except inode vino with content vbuf (vino < 0: none). */
static void emit_state(struct walker *W, const struct ns *ns, long m, int durable, int vino,
                       const struct buf *vbuf, const char *what) {
  struct model *M = W->M;
  struct state S;
  memset(&S, 0, sizeof S);
  S.p = W->p;
  S.m = m;
  snprintf(S.desc, sizeof S.desc, "p%ld.m%ld.%s", W->p, m, what);
  S.n = ns->n;
  S.e = xmalloc((size_t)(ns->n + 1) * sizeof *S.e);
  for (int k = 0; k < ns->n; k++) {
    struct inode *I = &M->in[ns->ino[k]];
    struct entry *e = &S.e[k];
    e->path = ns->path[k];
    e->ino = ns->ino[k];
    e->dir = I->dir;
    e->win = 0;
    for (long q = I->ndops - 1; q >= 0 && I->dops[q] >= I->last_sync; q--) e->win++;
    if (I->dir) {
      e->h = 0x5eed;
      e->content = NULL;
    } else if (ns->ino[k] == vino) {
      e->h = hash_bytes(vbuf->p, vbuf->len, 1);
      e->content = vbuf;
    } else if (durable) {
      e->h = dur_hash(I);
      e->content = &I->dur;
    } else {
      e->h = cur_hash(I);
      e->content = &I->cur;
    }
  }
  qsort(S.e, (size_t)S.n, sizeof *S.e, entry_cmp);
  uint64_t key = 77, names = 91;
  long best = -1;
  for (int k = 0; k < S.n; k++) {
    const struct entry *e = &S.e[k];
    uint64_t hp = hash_bytes(e->path, strlen(e->path), (uint64_t)e->dir + 3);
    names = mix(names ^ hp) + (uint64_t)k;
    key = mix(key ^ hp ^ mix(e->h)) + (uint64_t)k;
    /* the newest checkpoint held intact: every byte its writer wrote (a checkpoint name is
     * given only to a finished file; fsync'ed or not, it must not be passed over) */
    if (!e->dir && is_ckpt_name(e->path) && e->h == cur_hash(&M->in[e->ino])) {
      long st = strtol(e->path + 13, NULL, 10);
      if (st > best) {
        best = st;
        snprintf(S.expect, sizeof S.expect, "%s", e->path + 8);
      }
    }
  }
  if (best < 0) snprintf(S.expect, sizeof S.expect, "none");
  if (W->committed >= 0 && best < W->committed)
    snprintf(S.lost, sizeof S.lost, "ckpt-%012ld.h5", W->committed);
  S.key = key;
  S.names = names;
  W->count++;
  W->fn(W, &S);
  free(S.e);
}

static int seen_variant(struct walker *W, uint64_t h) {
  for (size_t k = 0; k < W->nseen_var; k++)
    if (W->seen_var[k] == h) return 1;
  if (W->nseen_var == W->capseen_var) {
    W->capseen_var = W->capseen_var ? 2 * W->capseen_var : 256;
    W->seen_var = xrealloc(W->seen_var, W->capseen_var * sizeof *W->seen_var);
  }
  W->seen_var[W->nseen_var++] = h;
  return 0;
}

/* The variations of inode i's unsynced writes at crash point p, under namespace ns. */
static void variants(struct walker *W, const struct ns *ns, long m, int i, const char *name) {
  struct model *M = W->M;
  struct inode *I = &M->in[i];
  /* its window: data operations since its last fsync; split at the transaction start */
  long w0 = 0;
  while (w0 < I->ndops && I->dops[w0] < I->last_sync) w0++;
  long wn = I->ndops, wt = w0;
  while (wt < wn && I->dops[wt] < W->lo) wt++;
  if (w0 == wn) return;
  W->nseen_var = 0;
  seen_variant(W, cur_hash(I)); /* the "full" state is emitted already */
  struct buf *b = &W->scratch;
  char what[160];
  /* the content with writes [w0, upto) persisted, except `skip`, then write `torn` torn */
#define BUILD(skip, upto, torn, part, bound, oldlost)                         \
  do {                                                                        \
    buf_copy(b, &I->dur);                                                     \
    for (long q = (oldlost) ? wt : w0; q < (upto); q++)                       \
      if (q != (skip)) apply_dop(b, mop(M, I->dops[q]), WHOLE, 0);            \
    if ((torn) >= 0) apply_dop(b, mop(M, I->dops[torn]), (part), (bound));    \
  } while (0)
#define EMIT()                                                                \
  do {                                                                        \
    if (!seen_variant(W, hash_bytes(b->p, b->len, 1))) {                      \
      W->fam_var++;                                                           \
      emit_state(W, ns, m, 0, i, b, what);                                    \
    }                                                                         \
  } while (0)
  if (wt > w0) { /* unsynced writes from before the transaction */
    BUILD(-1, wn, -1, WHOLE, 0, 1);
    snprintf(what, sizeof what, "%s:old-lost", name);
    EMIT();
    BUILD(-1, w0, -1, WHOLE, 0, 0);
    snprintf(what, sizeof what, "%s:all-lost", name);
    EMIT();
  }
  for (long k = wt; k < wn; k++) { /* suffixes lost */
    BUILD(-1, k, -1, WHOLE, 0, 0);
    snprintf(what, sizeof what, "%s:suffix%ld", name, k - wt);
    EMIT();
  }
  for (long j = wt; j + 1 < wn; j++) { /* one write lost */
    BUILD(j, wn, -1, WHOLE, 0, 0);
    snprintf(what, sizeof what, "%s:drop%ld", name, j - wt);
    EMIT();
  }
  if (wn - wt <= SUBSETS_MAX) /* a short window: every subset of its writes */
    for (unsigned long mask = 0; mask + 1 < 1UL << (wn - wt); mask++) {
      buf_copy(b, &I->dur);
      for (long q = w0; q < wn; q++)
        if (q < wt || (mask >> (q - wt) & 1)) apply_dop(b, mop(M, I->dops[q]), WHOLE, 0);
      snprintf(what, sizeof what, "%s:subset%#lx", name, mask);
      EMIT();
    }
  for (long j = wt; j < wn; j++) { /* one write torn, the later ones lost */
    const struct op *o = mop(M, I->dops[j]);
    if (o->kind != DL_FSREC_WRITE) continue;
    int64_t first = (o->a / BLOCK + 1) * BLOCK, end = o->a + (int64_t)o->dlen;
    for (int64_t B = first; B < end; B += BLOCK) {
      BUILD(-1, j, j, HEAD, B, 0);
      snprintf(what, sizeof what, "%s:head%ld@%lld", name, j - wt, (long long)B);
      EMIT();
      BUILD(-1, j, j, TAIL, B, 0);
      snprintf(what, sizeof what, "%s:tail%ld@%lld", name, j - wt, (long long)B);
      EMIT();
    }
  }
#undef BUILD
#undef EMIT
}

/* Every state of crash point W->p. */
static void states_at(struct walker *W) {
  struct model *M = W->M;
  /* the namespaces: every prefix of the namespace operations since the last folder fsync */
  struct ns ns = {0};
  ns_copy(&ns, &W->bar);
  for (long q = W->barp; q <= W->p; q++) {
    const int last = q == W->p;
    if (!last && !mop(M, q)->meta) continue;
    if (last)
      W->fam_full++;
    else
      W->fam_meta++;
    emit_state(W, &ns, q, 0, -1, NULL, last ? "full" : "meta");
    W->fam_none++;
    emit_state(W, &ns, q, 1, -1, NULL, "none");
    if (last || W->wide)
      for (int k = 0; k < ns.n; k++) {
        const struct inode *I = &M->in[ns.ino[k]];
        if (!I->dir) variants(W, &ns, q, ns.ino[k], ns.path[k]);
      }
    if (!last) apply_meta(M, &ns, mop(M, q));
  }
  ns_free(&ns);
}

static void walk(struct model *M, long lo, long hi, int wide, state_fn fn, void *user, struct walker *W) {
  memset(W, 0, sizeof *W);
  W->M = M;
  W->lo = lo;
  W->hi = hi;
  W->wide = wide;
  W->fn = fn;
  W->user = user;
  ns_copy(&W->cur, &M->init);
  ns_copy(&W->bar, &M->init);
  W->barp = 0;
  W->committed = -1;
  for (W->p = 0; W->p <= hi; W->p++) {
    if (W->p >= lo) states_at(W);
    if (W->p == M->nmain) break;
    const struct op *o = mop(M, W->p);
    if (o->meta) apply_meta(M, &W->cur, o);
    if (o->dop) {
      struct inode *I = &M->in[o->ino];
      apply_dop(&I->cur, o, WHOLE, 0);
      I->hcur_ok = 0;
      if (I->ndops == I->capdops) {
        I->capdops = I->capdops ? 2 * I->capdops : 16;
        I->dops = xrealloc(I->dops, (size_t)I->capdops * sizeof *I->dops);
      }
      I->dops[I->ndops++] = W->p;
    }
    if (o->sync) {
      struct inode *I = &M->in[o->ino];
      if (I->dir) { /* a folder's fsync: every namespace operation so far is durable */
        ns_copy(&W->bar, &W->cur);
        W->barp = W->p + 1;
        for (int k = 0; k < W->bar.n; k++) /* a checkpoint under its name now is committed */
          if (is_ckpt_name(W->bar.path[k]) && strtol(W->bar.path[k] + 13, NULL, 10) > W->committed)
            W->committed = strtol(W->bar.path[k] + 13, NULL, 10);
      } else {
        buf_copy(&I->dur, &I->cur);
        I->hdur_ok = 0;
        I->last_sync = W->p + 1;
      }
    }
  }
  ns_free(&W->cur);
  ns_free(&W->bar);
  free(W->scratch.p);
  free(W->seen_var);
}

/* ---------------------------------------------------------------- folders ------- */

static int rm_rf(const char *path) {
  struct stat st;
  if (lstat(path, &st) != 0) return errno == ENOENT ? 0 : -1;
  if (S_ISDIR(st.st_mode)) {
    DIR *d = opendir(path);
    if (!d) return -1;
    struct dirent *de;
    while ((de = readdir(d))) {
      if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, "..")) continue;
      char sub[PATH_MAX];
      if (snprintf(sub, sizeof sub, "%s/%s", path, de->d_name) >= (int)sizeof sub) continue;
      rm_rf(sub);
    }
    closedir(d);
    return rmdir(path);
  }
  return unlink(path);
}

/* Lay state S down at dir (which must not exist). The root absent: nothing is made. */
static void lay_down(const struct state *S, const char *dir) {
  /* folders first, shortest first (sorted by path, a parent sorts before its entries) */
  for (int k = 0; k < S->n; k++) {
    const struct entry *e = &S->e[k];
    if (!e->dir) continue;
    char full[PATH_MAX];
    snprintf(full, sizeof full, "%s/%s", dir, e->path);
    if (!strcmp(e->path, ".")) snprintf(full, sizeof full, "%s", dir);
    if (mkdir(full, 0755) != 0 && errno != EEXIST) die("cannot create %s", full);
  }
  for (int k = 0; k < S->n; k++) {
    const struct entry *e = &S->e[k];
    if (e->dir) continue;
    char full[PATH_MAX];
    snprintf(full, sizeof full, "%s/%s", dir, e->path);
    FILE *f = fopen(full, "wb");
    if (!f) die("cannot write %s (its folder is not in the state?)", full);
    if (e->content->len && fwrite(e->content->p, 1, e->content->len, f) != e->content->len) die("cannot write %s", full);
    if (fclose(f) != 0) die("cannot write %s", full);
  }
}

/* ---------------------------------------------------------------- modes --------- */

static void dump(struct model *M) {
  long q = 0; /* the crash point p after this operation is q + 1 */
  for (long k = 0; k < M->t.nop; k++) {
    const struct op *o = &M->t.op[k];
    if (o->child)
      printf("     -");
    else
      printf("%6ld", q++);
    printf(" %6ld %s%-6d %-7s h%-4d ino%-3d %s%s%s%s", k, o->child ? "c" : " ", o->pid, kind_name(o->kind), o->handle,
           o->ino, o->meta ? "M" : "-", o->dop ? "D" : "-", o->sync ? "S" : "-", o->p1[0] ? " " : "");
    printf("%s%s%s", o->p1, o->p2[0] ? " -> " : "", o->p2);
    if (o->kind == DL_FSREC_WRITE) printf(" @%lld +%llu", (long long)o->a, (unsigned long long)o->dlen);
    if (o->kind == DL_FSREC_TRUNC) printf(" len %lld", (long long)o->a);
    if (o->kind == DL_FSREC_FALLOC) printf(" @%lld +%lld mode %d", (long long)o->a, (long long)o->b, o->flags);
    if (o->kind == DL_FSREC_OPEN) printf(" flags %#x", o->flags);
    printf("\n");
  }
}

struct list_user {
  long want; /* make: the state's number; list: -1 */
  const char *dir;
  int made;
};
static void list_fn(struct walker *W, struct state *S) {
  struct list_user *u = W->user;
  if (u->want < 0) {
    printf("%ld\t%s\t%016llx\t%s\t%s\n", W->count - 1, S->desc, (unsigned long long)S->key, S->expect,
           S->lost[0] ? S->lost : "-");
  } else if (W->count - 1 == u->want) {
    lay_down(S, u->dir);
    printf("%s\t%s\n", S->desc, S->expect);
    u->made = 1;
  }
}

/* ---- prove: run the check on the states that need it --------------------------- */

struct group { /* a state that was run, and what its check read */
  uint64_t names;
  int nread;
  char **path;
  uint64_t *h;
  int rep; /* its run */
};
struct run {
  char desc[200], expect[64], dir[PATH_MAX];
  pid_t pid;
  int status; /* -1 running */
  long states; /* states it proves */
  uint64_t names;
  int n;
  char **path;
  uint64_t *h; /* the state's names and hashes (kept until its read set is known) */
  int *dir_;
  long *win;
};
struct prove {
  const char *work, *shim;
  char **cmd;
  int jobs, running;
  struct run *run;
  int nrun, caprun;
  struct group *grp;
  int ngrp, capgrp;
  uint64_t *key; /* states seen: key -> run */
  int *keyrun;
  size_t nkey, capkey;
  long states, by_key, by_group;
  int failed, verbose, max_fail, audit, audits;
  char *readpat[64]; /* the files the checks read (checkpoints as one pattern) ...       */
  int readcount[64], nreadpat; /* ... by how many runs ...                              */
  long readwin[64];  /* ... and the most unsynced writes one held in a run's state     */
  long unproved, lost;
};

static int find_key(const struct prove *P, uint64_t key) {
  for (size_t k = 0; k < P->nkey; k++) /* (a few thousand keys: linear is fine) */
    if (P->key[k] == key) return P->keyrun[k];
  return -1;
}
static void add_key(struct prove *P, uint64_t key, int run) {
  if (P->nkey == P->capkey) {
    P->capkey = P->capkey ? 2 * P->capkey : 1024;
    P->key = xrealloc(P->key, P->capkey * sizeof *P->key);
    P->keyrun = xrealloc(P->keyrun, P->capkey * sizeof *P->keyrun);
  }
  P->key[P->nkey] = key;
  P->keyrun[P->nkey++] = run;
}

/* Which of the state's names did the check read? Its trace, replayed over the state's
 * namespace: an open of a name that still holds one of the state's files, without
 * O_TRUNC, is a read (of the whole file: its bytes may matter). */
static void read_set(struct prove *P, struct run *R) {
  char tpath[PATH_MAX + 8];
  snprintf(tpath, sizeof tpath, "%s.trace", R->dir);
  struct group G = {.names = R->names, .rep = (int)(R - P->run)};
  struct stat st;
  int *read = calloc((size_t)R->n + 1, sizeof *read);
  if (!read) die("%s", "out of memory");
  if (stat(tpath, &st) == 0 && st.st_size > 0) {
    struct model T;
    memset(&T, 0, sizeof T);
    trace_read(tpath, &T.t);
    struct ns ns = {0}; /* inode k < R->n: the state's k-th name; others: made by the check */
    for (int k = 0; k < R->n; k++) ns_bind(&ns, R->path[k], k);
    int next = R->n;
    for (long q = 0; q < T.t.nop; q++) {
      const struct op *o = &T.t.op[q];
      int j;
      switch (o->kind) {
      case DL_FSREC_OPEN:
        j = ns_find(&ns, o->p1);
        if (j >= 0 && ns.ino[j] < R->n && !(o->flags & DL_FSREC_F_TRUNC)) read[ns.ino[j]] = 1;
        if (j < 0 && (o->flags & DL_FSREC_F_CREATED)) ns_bind(&ns, o->p1, next++);
        break;
      case DL_FSREC_MKDIR: ns_bind(&ns, o->p1, next++); break;
      case DL_FSREC_RMDIR:
      case DL_FSREC_UNLINK: ns_unlink(&ns, o->p1); break;
      case DL_FSREC_RENAME: ns_rename(&ns, o->p1, o->p2); break;
      default: break;
      }
    }
    ns_free(&ns);
    trace_free(&T.t);
  } else {
    for (int k = 0; k < R->n; k++) read[k] = 1; /* no trace: everything counts */
  }
  for (int k = 0; k < R->n; k++)
    if (read[k] && !R->dir_[k]) G.nread++;
  for (int k = 0; k < R->n; k++) /* what the checks read, and the unsynced writes in it */
    if (read[k] && !R->dir_[k]) {
      char pat[PATH_MAX];
      snprintf(pat, sizeof pat, "%s", R->path[k]);
      if (is_ckpt_name(pat)) memcpy(pat + 13, "<step>", 7), strcat(pat, ".h5");
      int q = 0;
      while (q < P->nreadpat && strcmp(P->readpat[q], pat)) q++;
      if (q == P->nreadpat && q < (int)(sizeof P->readpat / sizeof P->readpat[0])) {
        P->readpat[q] = xstrdup(pat);
        P->readcount[q] = 0;
        P->readwin[q] = 0;
        P->nreadpat++;
      }
      if (q < P->nreadpat) {
        P->readcount[q]++;
        if (R->win[k] > P->readwin[q]) P->readwin[q] = R->win[k];
      }
    }
  G.path = xmalloc((size_t)(G.nread + 1) * sizeof *G.path);
  G.h = xmalloc((size_t)(G.nread + 1) * sizeof *G.h);
  int g = 0;
  for (int k = 0; k < R->n; k++)
    if (read[k] && !R->dir_[k]) {
      G.path[g] = xstrdup(R->path[k]);
      G.h[g++] = R->h[k];
    }
  free(read);
  if (P->verbose) {
    printf("run %d %s (expect %s) read:", G.rep, R->desc, R->expect);
    for (int k = 0; k < G.nread; k++) printf(" %s", G.path[k]);
    printf("\n");
  }
  if (P->ngrp == P->capgrp) {
    P->capgrp = P->capgrp ? 2 * P->capgrp : 64;
    P->grp = xrealloc(P->grp, (size_t)P->capgrp * sizeof *P->grp);
  }
  P->grp[P->ngrp++] = G;
}

static void finish_run(struct prove *P, struct run *R, int status) {
  R->status = status;
  P->running--;
  int ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (ok) read_set(P, R);
  char tp[PATH_MAX + 16];
  if (!ok) {
    P->failed++;
    snprintf(tp, sizeof tp, "%s.out", R->dir);
    fprintf(stderr, "FAIL %s (expected %s)%s%s\n", R->desc, R->expect, P->failed <= 3 ? ": kept in " : "",
            P->failed <= 3 ? R->dir : "");
    FILE *f = fopen(tp, "r");
    if (f) {
      char line[4096];
      while (fgets(line, sizeof line, f)) fprintf(stderr, "  | %s", line);
      fclose(f);
    }
  }
  if (ok || P->failed > 3) { /* the first three failures are kept for a look */
    rm_rf(R->dir);
    snprintf(tp, sizeof tp, "%s.trace", R->dir);
    unlink(tp);
    snprintf(tp, sizeof tp, "%s.out", R->dir);
    unlink(tp);
  }
  for (int k = 0; k < R->n; k++) free(R->path[k]);
  free(R->path);
  free(R->h);
  free(R->dir_);
  free(R->win);
  R->path = NULL;
  R->n = 0;
}

static void reap(struct prove *P, int block) {
  int status;
  pid_t pid;
  while (P->running > 0 && (pid = waitpid(-1, &status, block ? 0 : WNOHANG)) > 0) {
    for (int k = 0; k < P->nrun; k++)
      if (P->run[k].pid == pid && P->run[k].status == -1) finish_run(P, &P->run[k], status);
    block = 0;
  }
}

static int group_match(const struct prove *P, const struct state *S) {
  for (int g = 0; g < P->ngrp; g++) {
    const struct group *G = &P->grp[g];
    if (G->names != S->names) continue;
    int ok = 1;
    for (int r = 0; r < G->nread && ok; r++) {
      ok = 0;
      for (int k = 0; k < S->n; k++)
        if (!strcmp(S->e[k].path, G->path[r])) {
          ok = S->e[k].h == G->h[r];
          break;
        }
    }
    if (ok) return G->rep;
  }
  return -1;
}

/* Lay state S down in the next work folder and start the check on it. */
static void launch(struct prove *P, const struct state *S, int audit) {
  while (P->running >= P->jobs) reap(P, 1);
  if (P->nrun == P->caprun) {
    P->caprun = P->caprun ? 2 * P->caprun : 256;
    P->run = xrealloc(P->run, (size_t)P->caprun * sizeof *P->run);
  }
  struct run *R = &P->run[P->nrun];
  memset(R, 0, sizeof *R);
  snprintf(R->desc, sizeof R->desc, "%s%s", S->desc, audit ? " (audit)" : "");
  snprintf(R->expect, sizeof R->expect, "%s", S->expect);
  snprintf(R->dir, sizeof R->dir, "%s/s%05d", P->work, P->nrun);
  R->status = -1;
  R->states = audit ? 0 : 1;
  R->names = S->names;
  R->n = S->n;
  R->path = xmalloc((size_t)(S->n + 1) * sizeof *R->path);
  R->h = xmalloc((size_t)(S->n + 1) * sizeof *R->h);
  R->dir_ = xmalloc((size_t)(S->n + 1) * sizeof *R->dir_);
  R->win = xmalloc((size_t)(S->n + 1) * sizeof *R->win);
  int has_root = 0;
  for (int k = 0; k < S->n; k++) {
    R->path[k] = xstrdup(S->e[k].path);
    R->h[k] = S->e[k].h;
    R->dir_[k] = S->e[k].dir;
    R->win[k] = S->e[k].win;
    has_root |= !strcmp(S->e[k].path, ".");
  }
  rm_rf(R->dir);
  if (has_root) lay_down(S, R->dir);
  if (!audit) add_key(P, S->key, P->nrun);
  P->nrun++;
  if (audit) P->audits++;
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid < 0) die("%s", "cannot fork");
  if (pid == 0) {
    char tpath[PATH_MAX + 8], opath[PATH_MAX + 8];
    snprintf(tpath, sizeof tpath, "%s.trace", R->dir);
    snprintf(opath, sizeof opath, "%s.out", R->dir);
    setenv("CRASH_DIR", R->dir, 1);
    setenv("CRASH_EXPECT", R->expect, 1);
    setenv("CRASH_STATE", R->desc, 1);
    setenv("DL_FSREC_ROOT", R->dir, 1);
    setenv("DL_FSREC_LOG", tpath, 1);
    if (P->shim) setenv("LD_PRELOAD", P->shim, 1);
    int fd = open(opath, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execvp(P->cmd[0], P->cmd);
    _exit(127);
  }
  R->pid = pid;
  P->running++;
}

static void prove_fn(struct walker *W, struct state *S) {
  struct prove *P = W->user;
  P->states++;
  if (P->failed >= P->max_fail) { /* stopped: the rest is counted, not proved */
    P->unproved++;
    return;
  }
  if (S->lost[0]) { /* the model itself says this state loses a committed checkpoint */
    P->failed++;
    P->lost++;
    fprintf(stderr, "FAIL %s: the newest checkpoint it holds intact is %s, older than %s, which was "
            "committed (renamed, and its folder fsync'ed) before this crash\n", S->desc, S->expect, S->lost);
    return;
  }
  int r = find_key(P, S->key);
  if (r >= 0) {
    P->run[r].states++;
    P->by_key++;
    return;
  }
  for (int pass = 0; pass < 2; pass++) {
    reap(P, 0);
    if (pass) /* a run that finishes meanwhile may cover it */
      while (P->running >= P->jobs) reap(P, 1);
    r = group_match(P, S);
    if (r >= 0) {
      add_key(P, S->key, r);
      P->run[r].states++;
      P->by_group++;
      if (P->audit > 0 && P->by_group % P->audit == 0) launch(P, S, 1); /* the reduction checked */
      return;
    }
  }
  launch(P, S, 0);
}

static void prove_free(struct prove *P) {
  for (int g = 0; g < P->ngrp; g++) {
    for (int r = 0; r < P->grp[g].nread; r++) free(P->grp[g].path[r]);
    free(P->grp[g].path);
    free(P->grp[g].h);
  }
  free(P->grp);
  free(P->run); /* each run's own arrays are freed when it finishes */
  free(P->key);
  free(P->keyrun);
  for (int q = 0; q < P->nreadpat; q++) free(P->readpat[q]);
}

/* ---------------------------------------------------------------- main ---------- */

static void usage(void) {
  fprintf(stderr, "usage: crash_replay dump TRACE\n"
                  "       crash_replay list TRACE --ckpt N [--wide]\n"
                  "       crash_replay make TRACE --ckpt N [--wide] --state ID DIR\n"
                  "       crash_replay prove TRACE --ckpt N --work DIR [--jobs J] [--shim SO] [--wide] -- CMD ARGS...\n");
  exit(2);
}

int main(int argc, char **argv) {
  if (argc < 3) usage();
  const char *mode = argv[1], *trace = argv[2], *work = NULL, *shim = NULL, *dir = NULL;
  long ckpt = 0, want = -1;
  int jobs = 2, wide = 0, verbose = 0, max_fail = 10, audit = 0;
  char **cmd = NULL;
  for (int k = 3; k < argc; k++) {
    if (!strcmp(argv[k], "--ckpt") && k + 1 < argc) ckpt = strtol(argv[++k], NULL, 10);
    else if (!strcmp(argv[k], "--work") && k + 1 < argc) work = argv[++k];
    else if (!strcmp(argv[k], "--jobs") && k + 1 < argc) jobs = atoi(argv[++k]);
    else if (!strcmp(argv[k], "--shim") && k + 1 < argc) shim = argv[++k];
    else if (!strcmp(argv[k], "--state") && k + 1 < argc) want = strtol(argv[++k], NULL, 10);
    else if (!strcmp(argv[k], "--wide")) wide = 1;
    else if (!strcmp(argv[k], "--verbose")) verbose = 1;
    else if (!strcmp(argv[k], "--max-fail") && k + 1 < argc) max_fail = atoi(argv[++k]);
    else if (!strcmp(argv[k], "--audit") && k + 1 < argc) audit = atoi(argv[++k]);
    else if (!strcmp(argv[k], "--")) {
      cmd = argv + k + 1;
      break;
    } else if (!dir && argv[k][0] != '-') dir = argv[k];
    else usage();
  }
  struct model M;
  memset(&M, 0, sizeof M);
  trace_read(trace, &M.t);
  resolve(&M);
  if (!strcmp(mode, "dump")) {
    dump(&M);
    model_free(&M);
    return 0;
  }
  long lo = 0, hi = 0, nck = transaction(&M, ckpt, &lo, &hi);
  if (nck == 0) die("%s: the trace writes no checkpoint", trace);
  struct walker W;
  if (!strcmp(mode, "list") || !strcmp(mode, "make")) {
    struct list_user u = {.want = !strcmp(mode, "make") ? want : -1, .dir = dir};
    if (u.want >= 0 && !dir) usage();
    walk(&M, lo, hi, wide, list_fn, &u, &W);
    fprintf(stderr, "transaction %ld of %ld: crash points %ld..%ld of %ld operations; %ld states "
            "(%ld full, %ld namespace, %ld all-unsynced-lost, %ld one-file variations)\n",
            ckpt <= 0 ? nck : ckpt, nck, lo, hi, M.nmain, W.count, W.fam_full, W.fam_meta, W.fam_none, W.fam_var);
    if (u.want >= 0 && !u.made) die("%s", "no such state");
    model_free(&M);
    return 0;
  }
  if (strcmp(mode, "prove") || !work || !cmd || !cmd[0]) usage();
  if (mkdir(work, 0755) != 0 && errno != EEXIST) die("cannot create %s", work);
  struct prove P;
  memset(&P, 0, sizeof P);
  P.work = work;
  P.shim = shim;
  P.cmd = cmd;
  P.jobs = jobs > 0 ? jobs : 1;
  P.verbose = verbose;
  P.max_fail = max_fail > 0 ? max_fail : 1;
  P.audit = audit;
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  walk(&M, lo, hi, wide, prove_fn, &P, &W);
  while (P.running > 0) reap(&P, 1);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  long none_expected = 0, fstates = 0;
  int fruns = 0;
  for (int k = 0; k < P.nrun; k++) {
    if (!strcmp(P.run[k].expect, "none")) none_expected += P.run[k].states;
    if (!(WIFEXITED(P.run[k].status) && WEXITSTATUS(P.run[k].status) == 0)) fruns++, fstates += P.run[k].states;
  }
  const double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
  printf("transaction %ld of %ld: crash points %ld..%ld of %ld operations\n", ckpt <= 0 ? nck : ckpt, nck, lo, hi,
         M.nmain);
  printf("states: %ld (%ld full, %ld namespace, %ld all-unsynced-lost, %ld one-file variations)\n", P.states,
         W.fam_full, W.fam_meta, W.fam_none, W.fam_var);
  printf("runs: %d (%d of them audits of the reduction); states proved by a run of the same bytes: %ld, by a "
         "run that read the same bytes: %ld\n", P.nrun, P.audits, P.by_key, P.by_group);
  printf("states without an intact checkpoint (a fresh start expected): %ld\n", none_expected);
  printf("read by the checks (runs; most unsynced writes in it):");
  for (int q = 0; q < P.nreadpat; q++) printf(" %s (%d; %ld)", P.readpat[q], P.readcount[q], P.readwin[q]);
  printf("\n");
  printf("failed: %ld states (%d runs failed, %ld states lose a committed checkpoint)%s; %.1f s\n",
         fstates + P.lost, fruns, P.lost, P.unproved ? "; stopped at the failure limit, later states not proved" : "",
         secs);
  printf("proved: %ld of %ld states\n", P.failed || P.unproved ? 0 : P.states, P.states);
  const int failed = P.failed;
  prove_free(&P);
  model_free(&M);
  return failed ? 1 : 0;
}
