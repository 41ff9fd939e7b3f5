/* dilato/series.h — the snapshot series: one self-describing HDF5 file per run (H5MD 1.1).
 *
 * The writer is used by `dilato run`; the read-only API is all that the analysis
 * tools link against, so a series can be post-processed on another machine long
 * after the run. Layout (see docs/series.md):
 *   /h5md                                   H5MD 1.1 version, author, creator
 *   /particles/grains/position/{step,time,value}   value [frame][N][2], by grain id
 *   /particles/grains/velocity/{step,time,value}   optional
 *   /particles/grains/radius                 rest radii [N] (time-independent)
 *   /particles/grains/box                    dimension 2, boundary none
 *   /particles/grains/box/edges/{step,time,value}  value [frame][2] = [L, H]
 *                                            (H: bound on every grain top so far)
 *   /particles/grains/id                     ids [N] = 0..N-1 (for the XDMF sidecar)
 *   /observables/<name>/{step,time,value}    per frame scalars or profiles
 *   /observables/energy/<channel>/{step,time,value}  the energy budget (optional)
 *   /contacts/range/{step,time,value}        value [frame][2] = (offset, count): the
 *                                            frame's contacts are rows offset … offset+
 *                                            count−1 of the flat datasets below (optional)
 *   /contacts/{ij,force,fn,ft,point,sliding} one row per contact of every frame, frames
 *                                            one after the other (output.contacts)
 *   /parameters                              attributes (dt, width, kn, …), scene text
 *                                            (UTF-8), slice_edges [nslices+1] with profiles
 * Datasets with a dimension carry an H5MD `unit` attribute (d, time, mass: docs/series.md).
 * Series of 0.1.0 (box/edges one dataset [2], /observables/slice_edges) are read too.
 * Frames are indexed 0..nframes-1; every frame holds every grain in id order.
 * A sidecar <series>.xdmf (".h5" replaced, else appended) lets ParaView open the
 * series; it is rewritten at create, reopen, flush and close. */
#ifndef DILATO_SERIES_H
#define DILATO_SERIES_H

#include <stdint.h>
#include "dilato/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- run parameters stored with the series (what the analysis needs) ---- */
struct dl_series_params {
  long n;               /* number of grains                               */
  double width;         /* container width L [d]                          */
  double dt;            /* time step                                      */
  long steps_per_cycle; /* S                                              */
  double amplitude;     /* ΔT                                             */
  double kn, kt, mu, eta, gravity, density, diameter, wall_friction;
  double slice_height;  /* height of one stress/profile slice [d] (1)     */
  long nslices;         /* number of slices in stress profiles            */
  const char *scene_text; /* full scene file text (writer: borrowed)      */
};

/* ---- the energy budget of a frame (output.energy_budget; docs/analysis.md) ---- */
struct dl_series_energy {
  /* works since the budget started (the series' first frame), trapezoid sums */
  double w_drive;   /* of the dilation on the contacts                         */
  double d_damp;    /* dissipated by normal damping                            */
  double w_t_pairs; /* of the grain–grain tangential forces on the grains      */
  double w_t_walls; /* of the wall tangential forces                           */
  double w_drag;    /* of the drag                                             */
  /* energies at the frame (the kinetic energy is the observable "ke") */
  double u_g;       /* gravitational g Σ m y                                   */
  double u_n;       /* normal springs Σ ½ k δ² (pairs and walls)               */
  double u_t_pairs; /* tangential springs Σ F_t² / (2 k_t), pairs              */
  double u_t_walls; /* the same, walls                                         */
  /* the parts of w_drive the tangential springs took, Σ ½ k̇_t ζ_el² (their stiffness
   * changes with the dilation under contact.kt_scaling = "reff"): stored when has_drive_t
   * (decided by the first frame, as the budget itself) */
  int has_drive_t;
  double w_drive_t_pairs, w_drive_t_walls;
};

struct dl_series_contact; /* one contact of a frame: the read-only API below */

/* ---- per-frame observables written by the simulation ---- */
struct dl_series_obs {
  long cycle;           /* cycle index of this frame (frames at phase 0: cycles done) */
  double phase;         /* cycle phase θ in [0,1)                          */
  double phi;           /* bulk packing fraction (docs/series.md)          */
  double ke;            /* total kinetic energy                            */
  double coordination;  /* mean contacts per grain                         */
  double height;        /* column height H (bulk top) [d]                  */
  /* stress profile averaged over the cycle that ends at this frame:
   * arrays [nslices] or NULL when the scene asked for no stress profile   */
  const double *sxx, *syy, *sxy;
  /* the energy budget, or NULL; given at every frame or at none (decided by the first
   * frame), as the stress profiles */
  const struct dl_series_energy *energy;
  /* the contact network of the frame [ncontacts], sorted by (i, j), or NULL; given at
   * every frame or at none (decided by the first frame). A frame without any contact
   * gives a non-NULL pointer (it is not read) and ncontacts = 0. */
  const struct dl_series_contact *contacts;
  long ncontacts;
};

struct dl_series_writer;

/* Create a new series at path; refuses (DL_ERR_IO) if the file exists. radius: rest
 * radii [n] by id. */
enum dl_status dl_series_create(const char *path, const struct dl_series_params *p,
                                const double *radius, int with_velocity,
                                struct dl_series_writer **out, struct dl_error *err);

/* Open an existing series for appending after a resume: frames beyond keep_frames
 * (written after the checkpoint being resumed) are discarded, so the series has no
 * gap and no duplicate frame. Refused (DL_ERR_SERIES) when the file holds fewer than
 * keep_frames complete frames. */
enum dl_status dl_series_reopen(const char *path, long keep_frames,
                                struct dl_series_writer **out, struct dl_error *err);

/* Append one frame. pos: [n][2] by grain id; vel: [n][2] (required when the series
 * stores velocities, ignored otherwise). step must exceed the last frame's step. obs is
 * required; its stress arrays are given at every frame or at none (decided by the
 * first frame). */
enum dl_status dl_series_append(struct dl_series_writer *w, long step, double time,
                                const double *pos, const double *vel,
                                const struct dl_series_obs *obs, struct dl_error *err);

long dl_series_writer_frames(const struct dl_series_writer *w);
/* Does the series store the contact network: 1 yes, 0 no, -1 not decided yet (no frame
 * written; the first frame decides). A resumed run keeps what the series started with. */
int dl_series_writer_contacts(const struct dl_series_writer *w);
/* Flush to disk (H5Fflush, then fsync); called before each checkpoint. */
enum dl_status dl_series_flush(struct dl_series_writer *w, struct dl_error *err);
enum dl_status dl_series_close(struct dl_series_writer *w, struct dl_error *err);

/* ---- read-only API ---- */
struct dl_series;

/* Open a series for reading. A series that another process holds open for writing
 * (a running `dilato run`) cannot be read consistently; when DIR/restart/series-backup.h5
 * exists next to it (the copy a run makes at every checkpoint), that copy is opened
 * instead: the series as of the last checkpoint. dl_series_path tells which file was
 * read. Reads series written by every dilato version from 0.1.0 on. */
enum dl_status dl_series_open(const char *path, struct dl_series **out, struct dl_error *err);
void dl_series_free(struct dl_series *s);
/* The file actually read: path, or the run's checkpoint copy (see dl_series_open). */
const char *dl_series_path(const struct dl_series *s);

long dl_series_nframes(const struct dl_series *s);
long dl_series_ngrains(const struct dl_series *s);
/* Parameters (scene_text points into s, valid until dl_series_free). */
const struct dl_series_params *dl_series_get_params(const struct dl_series *s);
/* Rest radii [n] by id (owned by s). */
const double *dl_series_radii(const struct dl_series *s);

/* Frame index -> step / time (-1 / NaN when frame is out of range). */
long dl_series_frame_step(const struct dl_series *s, long frame);
double dl_series_frame_time(const struct dl_series *s, long frame);

/* Read positions of one frame into out [n][2]. */
enum dl_status dl_series_read_positions(const struct dl_series *s, long frame, double *out,
                                        struct dl_error *err);
/* Velocities, if stored (DL_ERR_NOTFOUND otherwise). */
enum dl_status dl_series_read_velocities(const struct dl_series *s, long frame, double *out,
                                         struct dl_error *err);

/* Scalar observable ("phi", "ke", "coordination", "height", "cycle", "phase", or
 * "top_bound" written by the series itself; with an energy budget "energy_drive",
 * "energy_damping", "energy_tangential_pairs", "energy_tangential_walls", "energy_drag",
 * "energy_gravity", "energy_normal_springs", "energy_tangential_springs_pairs",
 * "energy_tangential_springs_walls", and with contact.kt_scaling = "reff" also
 * "energy_drive_tangential_pairs", "energy_drive_tangential_walls": DL_ERR_NOTFOUND
 * without) for all frames into out
 * [nframes]. */
enum dl_status dl_series_read_scalar(const struct dl_series *s, const char *name, double *out,
                                     struct dl_error *err);
/* Profile observable ("stress_xx", "stress_yy", "stress_xy") of one frame into out
 * [nslices]; DL_ERR_NOTFOUND when not stored. */
enum dl_status dl_series_read_profile(const struct dl_series *s, const char *name, long frame,
                                      double *out, struct dl_error *err);

/* ---- the contact network (output.contacts; docs/series.md, "Contacts") ---- */
/* One contact of a frame. Walls: j = DL_CONTACT_FLOOR (-1), DL_CONTACT_LEFT (-2),
 * DL_CONTACT_RIGHT (-3). The force is the one grain j (or the wall) exerts on grain i. */
#define DL_CONTACT_FLOOR (-1)
#define DL_CONTACT_LEFT (-2)
#define DL_CONTACT_RIGHT (-3)
struct dl_series_contact {
  int64_t i, j;      /* grain ids, i < j for pairs; j < 0: a wall                       */
  double fx, fy;     /* force on i by j (or the wall), lab frame [m d τ^-2]             */
  double fn;         /* its normal component, > 0 repulsive (along the unit vector from
                        the contact to the centre of i)                                 */
  double ft;         /* its tangential component, signed along t = (-n_y, n_x) where n
                        is the unit vector from the centre of i towards j (the wall)    */
  double cx, cy;     /* contact point [d]: for pairs, on the line of centres at the
                        middle of the overlap; for a wall, on the wall                  */
  int32_t sliding;   /* 1 when |ft| is at the Coulomb cap mu*fn (to 1e-12 relative)    */
};
/* 1 when the series stores the contact network (output.contacts), else 0. */
int dl_series_has_contacts(const struct dl_series *s);
/* The contacts of one frame: *out is malloc'ed (free() it), *n its count (0 is valid).
 * DL_ERR_NOTFOUND without a contact network; DL_ERR_SERIES on an inconsistent file. */
enum dl_status dl_series_read_contacts(const struct dl_series *s, long frame,
                                       struct dl_series_contact **out, long *n,
                                       struct dl_error *err);

#ifdef __cplusplus
}
#endif

#endif
