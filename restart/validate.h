/* validate.h — physical validity of a loaded state: what the physics allows, checked on
 * every checkpoint the loader reads (and so by `inspect`, `resume` and `run`, which share
 * its verifier), after every checksum has passed.
 *
 * Internal (dl__). A forged file whose checksums are consistent but whose state is
 * impossible is refused here, naming the dataset and the grain (or pair). */
#ifndef DILATO_VALIDATE_H
#define DILATO_VALIDATE_H

#include "dilato/status.h"

struct dl_sim;

/* DL_OK, or DL_ERR_CORRUPT "PATH: dataset 'r0': grain 17: r0 = -0.5: a rest radius must
 * be > 0 (an impossible state, though its checksums agree)". Reads only the state group
 * and the scene (runs before dl__sim_derive). */
enum dl_status dl__validate_state(const struct dl_sim *s, const char *path, struct dl_error *err);

#endif
