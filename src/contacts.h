/* contacts.h — the contact network of the state (src/contacts.c): every grain–grain and
 * grain–wall contact with the force the last force pass applied, for the snapshot series
 * (output.contacts; docs/series.md, "Contacts"). */
#ifndef DILATO_CONTACTS_H
#define DILATO_CONTACTS_H

#include "dilato/series.h"
#include "sim.h"

/* Every contact of the state now, sorted by (i, j) (grain ids; walls j = −1, −2, −3 come
 * first for a grain), with the forces of the force pass that made the state (the law of
 * contact_law.h at the step's positions, half-step velocities and springs). Read-only: s
 * is not touched, so a run with it is the run without it bit for bit. *out is malloc'd
 * (at least one element, also for *n = 0); DL_ERR_NOMEM when out of memory. */
enum dl_status dl__sim_contacts(const struct dl_sim *s, struct dl_series_contact **out, long *n,
                                struct dl_error *err);

#endif
