/* state_fields.h — the state field table: what the state group of struct dl_sim is
 * (src/sim.h, struct dl__state), one row per stored value, in the order a checkpoint
 * holds them.
 *
 * The core defines what the state is; the file layer only maps it. Each row names a
 * dataset of a checkpoint with its kind (scalar, per-grain array, pair list, ...), its
 * element type in the file, the C type and offset of the struct dl_sim member it comes
 * from, the effects it needs, its flags, the first schema version that holds it, its
 * count expression, units and doc. The state digest (dl_sim_state_digest, state_hash.c)
 * walks it, and so do the checkpoint writer, reader, verifier and diff
 * (restart/checkpoint.c), which map the element types to HDF5's; nothing here needs HDF5.
 * A field added to the table is hashed, saved, restored, verified and compared at once
 * (STYLE.md convention 8); restart/SCHEMA.md documents every row (test_state_fields
 * checks both against the table). The table itself is in state_fields.c. */
#ifndef DILATO_STATE_FIELDS_H
#define DILATO_STATE_FIELDS_H

#include <stddef.h>

struct dl_sim;

/* How a row's value is laid out and stored. */
enum dl__ck_kind {
  CK_SCALAR, /* one value of a struct member                                   */
  CK_ORDER,  /* the id array as is (memory order)                              */
  CK_GRAIN,  /* per-grain array [n][ncomp], written in id order                */
  CK_PAIRID, /* int32 pair end (memory slot), written as the grain id          */
  CK_PAIR,   /* per-pair array in list order                                   */
  CK_SLICE,  /* per-slice array of the stress accumulator [acc_nslices]          */
  CK_RNG,    /* GSL generator state bytes                                      */
  CK_TEXT    /* scene text bytes                                               */
};
/* Element type in the file (little-endian there): the restart layer maps it to its HDF5
 * type (restart/checkpoint.c). */
enum dl__ck_elem { CKE_I64, CKE_F64, CKE_U8 };
enum dl__ck_ctype { C_INT, C_LONG, C_I64, C_DBL, C_I32, C_NONE };
#define CKF_META 1u /* not simulation state: excluded from `identical` in diff */
#define CKF_BUDGET 2u /* the energy budget's sums: an output no step reads, left out of the
                         state digest (a run with the budget and one without have one
                         digest); restored, verified and compared by diff as any field */

struct dl__ckfield {
  const char *name;       /* dataset name                                  */
  enum dl__ck_kind kind;
  enum dl__ck_elem elem;  /* element type in the file                      */
  enum dl__ck_ctype ctype;/* C type of the member (or of its elements)     */
  size_t off;             /* offsetof(struct dl_sim, member)               */
  int ncomp;              /* components per grain (CK_GRAIN)               */
  unsigned need;          /* effects that must be on for the field to exist */
  unsigned flags;
  int since;              /* first schema version holding the field         */
  const char *count;      /* count expression (documentation)               */
  const char *units;
  const char *doc;
};

/* The table (state_fields.c): dl__nckfields rows, scalars first (the counts of everything
 * else come from them), the memory order before the arrays that need it. */
extern const struct dl__ckfield dl__ckfields[];
extern const size_t dl__nckfields;

/* Does a state of these effects hold field f? (A file of schema version V holds the
 * fields that also have since <= V: the restart layer's test.) */
static inline int dl__ckfield_on(const struct dl__ckfield *f, unsigned effects) {
  return (f->need & effects) == f->need;
}

/* The struct dl_sim member of field f (CK_TEXT: none, the scene's text is used). */
static inline void *dl__ckfield_member(const struct dl_sim *s, const struct dl__ckfield *f) {
  return (char *)s + f->off;
}

/* The generator state of rng_state (CK_RNG) as GSL lays out mt19937 (gsl/rng/mt.c:
 * `unsigned long mt[624]; int mti;`): the digest hashes its words and index (not its
 * padding), the reader checks them. */
struct dl__mt_state {
  unsigned long mt[624];
  int mti;
};

#endif
