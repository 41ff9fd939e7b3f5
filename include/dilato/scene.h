/* dilato/scene.h — a validated scene: everything a run needs, read from a libconfig file.
 *
 * dl_scene_load() parses and validates a scene file completely before anything runs:
 * unknown keys, wrong types, out-of-range values and inconsistent combinations are
 * refused with a message "FILE:LINE: field = value: problem". The struct below is the
 * single source of truth for scene fields; docs/scene.md documents each one (name,
 * meaning, units, default, range). Units are the reduced units of docs/model.md §1
 * (mean diameter 1, a mean disk has mass 1). */
#ifndef DILATO_SCENE_H
#define DILATO_SCENE_H

#include <stdint.h>
#include "dilato/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Effects a scene can name in `effects = [ ... ]`. An effect that is not named costs
 * nothing in the hot loop: the step is composed from the named effects at set-up. */
enum dl_effect {
  DL_EFFECT_GRAVITY = 1u << 0,        /* "gravity": body force -m g ŷ            */
  DL_EFFECT_NORMAL_DAMPING = 1u << 1, /* "normal_damping": the η dδ/dt term        */
  DL_EFFECT_FRICTION = 1u << 2,       /* "friction": Cundall–Strack spring + cap   */
  DL_EFFECT_WALL_FRICTION = 1u << 3,  /* "wall_friction": same law on the walls    */
  DL_EFFECT_DRAG = 1u << 4,           /* "drag": fluid drag while depositing       */
  DL_EFFECT_DILATION = 1u << 5,       /* "dilation": thermal cycling of radii      */
  DL_EFFECT_CLAMP = 1u << 6,          /* set by contact.clamp_normal (F_n >= 0)    */
  DL_EFFECT_SLIP_NEVER = 1u << 7,     /* set by contact.slip = "never" (ζ not cut) */
  DL_EFFECT_KT_REFF = 1u << 8         /* set by contact.kt_scaling = "reff"        */
};
/* named effects (CLAMP, SLIP_NEVER and KT_REFF are not names in `effects`) */
#define DL_EFFECT_COUNT 6
/* Every effect bit a scene or a checkpoint may hold. */
#define DL_EFFECT_ALL ((1u << (DL_EFFECT_COUNT + 3)) - 1u)

/* The slip rule of the tangential spring at the Coulomb cap (contact.slip). Both keep
 * F_t = −sgn(ζ) min(k_t |ζ|, μ F_n); they differ in what happens to ζ at the cap:
 *   DL_SLIP_CUT    "cut"   ζ is cut back to μ F_n / k_t (Cundall & Strack 1979; default);
 *   DL_SLIP_NEVER  "never" ζ keeps the whole tangential displacement since the contact
 *                  began (the seed's definition of ζ read literally); only the force is capped.
 * They agree for a contact that never reaches the cap. */
enum dl_slip { DL_SLIP_CUT = 0, DL_SLIP_NEVER = 1 };
/* "cut" / "never", or NULL. */
const char *dl_slip_name(int slip);

/* The tangential stiffness of a contact (contact.kt_scaling), pairs and walls alike:
 *   DL_KT_CONSTANT  "constant"  k_t for every contact (default);
 *   DL_KT_REFF      "reff"      k_t,eff = 2 k_t r_eff / R, scaled with r_eff = r_i r_j /
 *                               (r_i + r_j) as the normal law is (a wall: r_eff = r_i; under
 *                               dilation r_eff = r0_eff · s), so that two mean disks have k_t.
 * Both slip rules apply to k_t,eff unchanged. */
enum dl_kt_scaling { DL_KT_CONSTANT = 0, DL_KT_REFF = 1 };
/* "constant" / "reff", or NULL. */
const char *dl_kt_scaling_name(int kt_scaling);

/* Name of a single effect bit ("gravity"), or NULL. */
const char *dl_effect_name(unsigned bit);

/* Explicit initial grains read from a CSV file (header: id,x,y,r,vx,vy,omega). */
struct dl_grains_init {
  long n;        /* number of rows                                   */
  int64_t *id;   /* grain ids: unique, 0 <= id < n (any order in file) */
  double *x, *y; /* centre [d]                                       */
  double *r;     /* rest radius [d]                                  */
  double *vx, *vy; /* velocity [d / time unit]                       */
  double *omega;   /* angular velocity [rad / time unit]             */
};

/* Bits of dl_scene.grains_set. */
enum {
  DL_GRAINS_SET_COUNT = 1u << 0,
  DL_GRAINS_SET_DIAMETER = 1u << 1,
  DL_GRAINS_SET_POLYDISPERSITY = 1u << 2,
  DL_GRAINS_SET_DENSITY = 1u << 3,
  DL_GRAINS_SET_SEED = 1u << 4
};

struct dl_scene {
  char *path;   /* file the scene came from (owned)                         */
  char *text;   /* full text of the scene file, stored in checkpoints (owned) */

  /* grains { } */
  long n_grains;          /* count; required unless grains.file or grains.from is set;
                             1..1e7 (0 with grains.from and no count: the source's)  */
  double diameter;        /* mean diameter [d]; default 1; (0, 100]                  */
  double polydispersity;  /* diameters uniform in d·[1-p, 1+p]; default 0.2; [0, 0.9] */
  double density;         /* 2D density; default 4/π (a d=1 disk has mass 1); > 0    */
  uint64_t seed;          /* RNG seed of sizes and rain-in; default 1; >= 0           */
  char *grains_file;      /* optional CSV of initial grains (owned, resolved relative to
                             the scene file's folder), or NULL                        */
  struct dl_grains_init init; /* filled when grains_file is set (n = 0 otherwise)     */
  char *grains_from;      /* optional checkpoint to branch from (owned, resolved like
                             grains_file), or NULL: the run starts from the saved state
                             of that run (grains, velocities, spins, forces, tangential
                             springs, protocol position); see docs/scene.md "Branching" */
  unsigned grains_set;    /* which grains.* keys the file set (DL_GRAINS_SET_*), so that
                             a branch can tell an inherited value from a stated one     */

  /* container { } */
  double width;           /* L [d]; required; > 2 * max diameter                    */
  double wall_friction;   /* μ_w; default = contact.mu; >= 0                         */

  /* contact { } — docs/model.md §2 */
  double kn;              /* normal stiffness k_n; default 1e5; > 0                  */
  double eta;             /* normal damping η; default 100; >= 0                     */
  double kt;              /* tangential stiffness k_t; default 3.3e4; > 0            */
  double mu;              /* friction coefficient μ; default 0.3; >= 0               */
  int clamp_normal;       /* clamp F_n >= 0; default false                           */
  int slip;               /* enum dl_slip: the spring at the Coulomb cap; default "cut" */
  int kt_scaling;         /* enum dl_kt_scaling: k_t or 2 k_t r_eff / R; default "constant" */

  unsigned effects;       /* OR of enum dl_effect; `effects` list is required         */
  double gravity;         /* g; default 9.81; >= 0                                   */

  /* integration { } */
  double dt;              /* time step; default t_c / 50 of two mean disks; > 0; a dt
                             above the stability limit is refused with the limit     */

  /* neighbor { } — performance tuning, does not change physics beyond round-off   */
  double skin;            /* Verlet skin [d]; default 0.15; (0, 2]                   */

  /* deposition { } */
  int deposit;            /* rain grains in (default true; false needs grains.file)  */
  double drag;            /* settling drag c (force -c m v); default 3; >= 0         */
  double spin_drag;       /* settling spin drag (torque -c_w I ω); default = drag    */
  double settle_ke;       /* settled when kinetic energy per grain < settle_ke·m g d;
                             default 1e-7; > 0                                        */
  long batch;             /* grains inserted per batch; default = rows × L / d (about
                             4 rows); 1..n                                            */
  long max_steps;         /* give up settling after this many steps (error); default 5e7 */
  long relax_steps;       /* steps with drag off before cycling; default 20000; >= 0 */

  /* cycling { } */
  double amplitude;       /* ΔT, relative radius amplitude; default 1e-3; [0, 0.05]  */
  long steps_per_cycle;   /* S; default 75000; >= 2                                  */
  long cycles;            /* number of cycles; default 10; >= 0 (run length)         */

  /* output { } — run length and output: may change when resuming */
  long snapshot_every;       /* a snapshot frame every n cycles (phase 0); default 1; 0 = none */
  long snapshot_subframes;   /* extra frames per cycle (movies); default 0            */
  int snapshot_velocities;   /* store velocities in the series; default false         */
  long checkpoint_every;     /* checkpoint every K cycles; default 10; 0 = only at end */
  double checkpoint_minutes; /* and every M minutes of wall time; default 30; 0 = off */
  int checkpoint_keep;       /* keep the newest K checkpoints; default 3; >= 1        */
  double report_seconds;     /* progress line at most every s seconds; default 2      */
  int stress_profile;        /* accumulate σ per slice for the series; default true   */
  int energy_budget;         /* integrate the energy budget while cycling (one step per
                                call of the step loop; the bits do not change); default
                                false (docs/analysis.md, "The energy budget")            */
  int contacts;              /* store every contact of every frame in the series
                                (/contacts, docs/series.md); default false               */
};

/* Fill *sc with defaults (no grains, no effects). */
void dl_scene_defaults(struct dl_scene *sc);

/* Parse and validate a scene file. On error returns DL_ERR_SCENE (or DL_ERR_CSV /
 * DL_ERR_IO) with err->msg "FILE:LINE: field = value: problem"; *sc is then freed. */
enum dl_status dl_scene_load(const char *path, struct dl_scene *sc, struct dl_error *err);

/* Parse from a string (text of a scene, e.g. stored in a checkpoint). `name` is used
 * in messages; relative grains.file paths resolve against `basedir` (may be NULL). */
enum dl_status dl_scene_parse(const char *text, const char *name, const char *basedir,
                              struct dl_scene *sc, struct dl_error *err);

/* Validate cross-field consistency (called by load/parse; exposed for tests). */
enum dl_status dl_scene_validate(struct dl_scene *sc, struct dl_error *err);

/* Names of physics fields that differ between a and b ("contact.kn, grains.seed"),
 * written into buf; returns the number of differing fields. Run-length and output
 * fields (cycles, output.*) are not compared. */
int dl_scene_physics_diff(const struct dl_scene *a, const struct dl_scene *b, char *buf,
                          unsigned long bufsize);

void dl_scene_free(struct dl_scene *sc);

/* Derived quantities of the default law for two mean disks (docs/model.md §2, §4). */
double dl_scene_collision_time(const struct dl_scene *sc);     /* t_c = π/ω            */
double dl_scene_dt_limit(const struct dl_scene *sc);           /* Verlet limit, stiffest contact */
double dl_scene_critical_amplitude(const struct dl_scene *sc); /* ΔT_c = (m g/R)√(μ/(k_n k_t)) */

#ifdef __cplusplus
}
#endif

#endif
