/* export_contacts.h — `dilato export --format vtk|lammps-data`: one file per frame with
 * the grains and the contact network (tools/dilato/export_contacts.c). */
#ifndef DILATO_EXPORT_CONTACTS_H
#define DILATO_EXPORT_CONTACTS_H

#include <stddef.h>

#include "dilato/series.h"

enum dl__net_format { DL__NET_VTK, DL__NET_LAMMPS_DATA };

/* Frames a ≤ k < b of s, frame k to "<prefix>_<k, 6 digits>.vtk" (or ".data"; a prefix
 * given with that extension loses it). *files: the files written. A series without the
 * contact network gives the grains alone (*with_contacts = 0). */
enum dl_status dl__export_network(const char *prefix, enum dl__net_format fmt, const struct dl_series *s,
                                  long a, long b, long *files, long *contacts, int *with_contacts,
                                  struct dl_error *err);

/* The name of frame k's file: "<prefix>_<k, 6 digits>.<ext>". */
void dl__net_name(char *out, size_t size, const char *prefix, const char *ext, long k);

#endif
