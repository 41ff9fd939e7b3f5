/* dilato/dilato.h — the public API of the dilato library.
 *
 * A struct dl_sim is an opaque simulation of a thermally cycled granular column
 * (Percier, Divoux, Taberlet). Create it from a validated scene, advance it step by
 * step or through the protocol driver, read its state in grain-id order, and save or
 * restore it through restart files (dilato/checkpoint.h). */
#ifndef DILATO_DILATO_H
#define DILATO_DILATO_H

#include <stdint.h>
#include "dilato/status.h"
#include "dilato/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DILATO_VERSION "0.2.0"
const char *dl_version(void);  /* DILATO_VERSION, e.g. "0.2.0" */
const char *dl_git_hash(void); /* commit the library was built from, or "unknown" */
/* The instruction set the hot kernels run with in this process: "x86-64", "avx2" or
 * "avx512" (the widest the CPU has; the environment variable DILATO_ISA chooses a lower
 * one), or "native" for a build with -DDILATO_NATIVE=ON. Speed only: every path gives
 * the same bits. */
const char *dl_kernel_isa(void);

struct dl_sim;

/* Create a simulation: explicit grains (sc->init.n > 0, from grains.file or filled in
 * code) are placed as given; otherwise the deposition
 * protocol will rain grains in as the run advances. */
enum dl_status dl_sim_create(const struct dl_scene *sc, struct dl_sim **out,
                             struct dl_error *err);
void dl_sim_free(struct dl_sim *s);

/* Threads of the force pass (results are bit-identical for every count). */
void dl_sim_set_threads(struct dl_sim *s, int nthreads);
/* Use fewer threads while the grains present are fewer than nthreads · grains (e.g.
 * early in the deposition): below ~2000 grains per thread the barriers of a step cost
 * more than a thread saves. 0 (the default) always uses nthreads. Speed only. */
void dl_sim_set_min_grains_per_thread(struct dl_sim *s, long grains);
/* How the force blocks are split between threads (speed only: the bits do not depend
 * on it). DL_BALANCE_MEASURED (the default) moves blocks towards equal finishing times
 * from the blocks' measured times every 64 steps (the cores of a VM differ in speed);
 * DL_BALANCE_EVEN keeps an even split; DL_BALANCE_SHUFFLE draws a new split at random
 * (a fixed sequence) every 64 steps: for tests that the split changes no bit. */
enum dl_balance { DL_BALANCE_MEASURED = 0, DL_BALANCE_EVEN = 1, DL_BALANCE_SHUFFLE = 2 };
void dl_sim_set_balance(struct dl_sim *s, enum dl_balance mode);

/* Advance exactly nsteps steps through the protocol (deposition → relax → cycles).
 * Stops early (with DL_OK) when the protocol is done. Returns DL_ERR_UNSTABLE with a
 * message naming step, cycle, grain id and quantity when the state goes bad. */
enum dl_status dl_sim_advance(struct dl_sim *s, int64_t nsteps, struct dl_error *err);

/* Protocol position. */
int64_t dl_sim_step(const struct dl_sim *s);
double dl_sim_time(const struct dl_sim *s);
int dl_sim_stage(const struct dl_sim *s);      /* 0 deposit, 1 relax, 2 cycle, 3 done */
const char *dl_sim_stage_name(int stage);
long dl_sim_cycle(const struct dl_sim *s);     /* completed cycles                       */
double dl_sim_phase(const struct dl_sim *s);   /* θ in [0,1) (0 outside cycling)         */
/* Steps until the current stage can change (deposit/relax) or to the next phase 0. */
int64_t dl_sim_steps_to_cycle_end(const struct dl_sim *s);
long dl_sim_ngrains(const struct dl_sim *s);   /* grains present now                     */
const struct dl_scene *dl_sim_scene(const struct dl_sim *s);

/* State in grain-id order (arrays of ngrains, or [ngrains][2] for vectors). */
void dl_sim_get_positions(const struct dl_sim *s, double *xy);
void dl_sim_get_velocities(const struct dl_sim *s, double *vxy);
void dl_sim_get_omegas(const struct dl_sim *s, double *w);
void dl_sim_get_radii(const struct dl_sim *s, double *r);      /* current radii */
void dl_sim_get_rest_radii(const struct dl_sim *s, double *r0);
void dl_sim_get_forces(const struct dl_sim *s, double *fxy);
void dl_sim_get_torques(const struct dl_sim *s, double *t);

/* Observables computed from the current state. */
struct dl_sim_stats {
  double ke;            /* total kinetic energy (translation + rotation)          */
  double pe_grav;       /* gravitational potential energy Σ m g y                 */
  double pe_elastic;    /* elastic energy of the springs: ½ k δ² normal (+ F_t²/(2 k_t) tangential) */
  double max_overlap;   /* largest δ / d_mean over all contacts (walls included)  */
  long ncontact;        /* grain–grain contacts                                   */
  long nwall;           /* grain–wall contacts                                    */
  double coordination;  /* mean contacts per grain (2·ncontact+nwall)/n           */
  double phi;           /* bulk packing fraction (dl_sim_bulk_phi)                */
  double height;        /* column height: mean top of the 1-diameter top layer    */
  double ymax;          /* highest grain top                                      */
};
void dl_sim_stats(const struct dl_sim *s, struct dl_sim_stats *st);

/* Bulk packing fraction: disk area (current radii) within the band
 * 5 d <= y <= H - 5 d over L·(band height), disks cut exactly by the band edges. */
double dl_sim_bulk_phi(const struct dl_sim *s);

/* Stress profile (Love–Weber) per horizontal slice of height dh from y = 0:
 * σ_ab(slice) = -(1/A_slice) Σ_contacts f_a l_b (branch vector split between the
 * slices it crosses is NOT done: each contact is assigned at its contact point). out
 * arrays of nslices; walls included. Sign: compressive σ_yy is positive. */
void dl_sim_stress_profile(const struct dl_sim *s, double dh, long nslices, double *sxx,
                           double *syy, double *sxy);

/* Friction mobilisation per horizontal slice of height dh from y = 0: how close each
 * loaded contact's tangential force is to its Coulomb cap, m = |F_t| / (μ F_n) ∈ [0, 1]
 * (μ_w for the walls), with the forces recomputed from the state as the stress profile
 * does. A contact with m >= threshold is fully mobilised (at its cap: it slides, or has
 * just slid, when the dilation loads it further). The Cundall–Strack spring of a sliding
 * contact is cut back to the cap by the force pass, but this recomputation differs from
 * the force pass in rounding, and a contact cut back a few steps ago sits just below the
 * cap, so the count depends on the threshold (docs/analysis.md: 0.999 by default).
 * Grain–grain contacts are assigned by their contact point, wall contacts by the grain
 * centre; contacts with F_n <= 0 (damping pulling) have no cap and are not counted.
 * Without the friction effect (wall_friction for the walls) every count is 0.
 * out: nslices rows, overwritten. */
struct dl_mobilisation {
  long contacts;         /* grain–grain contacts with F_n > 0                   */
  long mobilised;        /* of those, m >= threshold                            */
  double ratio_sum;      /* Σ m over those contacts                             */
  long wall_contacts;    /* grain–wall contacts (floor and side walls), F_n > 0 */
  long wall_mobilised;
  double wall_ratio_sum;
};
void dl_sim_mobilisation_profile(const struct dl_sim *s, double dh, long nslices, double threshold,
                                 struct dl_mobilisation *out);

/* Cycle-averaged stress profile (slices of one mean diameter from y = 0). The driver
 * calls accumulate at fixed phases; take returns the mean of the samples since the
 * last take and resets. nslices is fixed at the first call (set_slices) and saved in
 * checkpoints. */
enum dl_status dl_sim_stress_set_slices(struct dl_sim *s, long nslices);
long dl_sim_stress_nslices(const struct dl_sim *s);
void dl_sim_stress_accumulate(struct dl_sim *s);
long dl_sim_stress_take(struct dl_sim *s, double *sxx, double *syy, double *sxy);

/* The energy budget (output.energy_budget; the discrete definitions are in
 * docs/analysis.md, "The energy budget"). Works are summed by the trapezoid rule over
 * single steps, W += dt/2 (P(n-1) + P(n)), with the powers P(n) recomputed from the
 * state at full step n by the contact laws of the force pass; energies are those of the
 * state now. Balance: ΔKE + ΔU_n + ΔU_t + ΔU_g = W_drive − D_damp − D_fric + W_drag +
 * residual, with the friction dissipation D_fric = W_drive,t − W_t − ΔU_t (pairs, walls
 * apart; W_drive,t = 0 but under contact.kt_scaling = "reff"), that is ΔKE + ΔU_n + ΔU_g =
 * W_drive − W_drive,t − D_damp + W_t,pairs + W_t,walls + W_drag + residual. */
struct dl_sim_energy {
  int on;            /* 1: the budget has started (the sums below are meaningful)     */
  int64_t step0;     /* step at which it started                                      */
  /* cumulative works since step0 (energy units: mass d² / time²) */
  double w_drive;    /* of the dilation on the contacts: Σ F_n ġ + ½ k̇ δ² (+ ½ k̇_t ζ_el²) */
  double d_damp;     /* dissipated by normal damping: Σ (F_n − k δ) δ̇ (≥ 0 unclamped)  */
  double w_t_pairs;  /* of the grain–grain tangential forces on the grains: Σ F_t v_t  */
  double w_t_walls;  /* of the wall tangential forces on the grains                   */
  double w_drag;     /* of the drag (0 while cycling: drag acts while depositing)     */
  double w_drive_t_pairs; /* the part of w_drive the grain–grain tangential springs took:
                             Σ ½ k̇_t ζ_el², ζ_el = F_t / k_t (contact.kt_scaling = "reff",
                             whose k_t changes with the dilation; 0 under "constant")    */
  double w_drive_t_walls; /* the same, the wall tangential springs                       */
  /* energies of the state now */
  double ke;         /* kinetic, translation + rotation                               */
  double u_g;        /* gravitational, g Σ m y                                        */
  double u_n;        /* normal springs, Σ ½ k δ² over pairs and walls                 */
  double u_t_pairs;  /* grain–grain tangential springs, Σ F_t² / (2 k_t)              */
  double u_t_walls;  /* wall tangential springs                                       */
};
void dl_sim_energy(const struct dl_sim *s, struct dl_sim_energy *e);
/* Start (on = 1) or stop (on = 0) the budget at the current step, the sums zeroed: the
 * run driver calls it with output.energy_budget when it starts a new series (a branch
 * starts its own budget, whatever its source's). */
void dl_sim_energy_start(struct dl_sim *s, int on);
/* Advance nsteps as dl_sim_advance does, one step per call of it, adding each step's
 * works to the sums while the budget is on and the stage is cycling (elsewhere it is
 * dl_sim_advance itself). dl_sim_advance(N) and N calls of dl_sim_advance(1) give the
 * same bits in the cycling stage, so the state does not depend on the budget. The
 * power at the start is recomputed from the state (a pure function of it). */
enum dl_status dl_sim_energy_advance(struct dl_sim *s, int64_t nsteps, struct dl_error *err);

/* Where the time of a step goes (for benchmarks; off by default, costs about 1 % when
 * on). Seconds are summed over threads: with more than one thread the force phases
 * count CPU time of all threads, the others wall time of the calling thread. */
enum dl_phase {
  DL_PHASE_KICK_DRIFT = 0, /* first half kick, drift, radii of the new step (and the
                              second half kick of the step before when fused)        */
  DL_PHASE_NEIGHBOR,       /* staleness check, sort and pair-list rebuild             */
  DL_PHASE_GRAINS,         /* wall contacts (body forces are in the kick-drift sweep) */
  DL_PHASE_PAIRS,          /* grain–grain contacts (detection, forces, accumulation)  */
  DL_PHASE_REDUCE,         /* cross-block forces, overlap and contact reductions      */
  DL_PHASE_KICK,           /* second half kick (when not fused with the next step)    */
  DL_NPHASE
};
#define DL_PROFILE_MAXBLOCK 64
#define DL_PROFILE_MAXTHREAD 64
struct dl_sim_profile {
  double seconds[DL_NPHASE];
  int64_t steps;   /* steps profiled                                                  */
  int64_t builds;  /* neighbour-list rebuilds among them                               */
  long pairs;      /* candidate pairs in the list now                                  */
  long contacts;   /* grain–grain contacts of the last step                            */
  long wall_candidates; /* grains on the wall list now                                 */
  long cross_pairs;     /* candidate pairs whose ends lie in different force blocks    */
  /* force phases (grains + pairs) of each of the fixed blocks (summed over threads) */
  int nblocks;
  double block_seconds[DL_PROFILE_MAXBLOCK];
  /* with more than one thread: each thread's compute time (kick-drift and force
   * phases, barrier waits excluded) and the mean number of blocks it ran per step (the
   * split between threads follows their measured speed; it does not change the bits) */
  int nthreads;
  double thread_busy[DL_PROFILE_MAXTHREAD];
  double thread_blocks[DL_PROFILE_MAXTHREAD];
};
const char *dl_phase_name(int phase);
/* Start (on = 1, counters reset) or stop (on = 0) profiling. */
void dl_sim_profile(struct dl_sim *s, int on);
void dl_sim_profile_get(const struct dl_sim *s, struct dl_sim_profile *p);

/* The thread team of the last batch of steps (speed only: what a progress line shows).
 * The split of the force blocks between the threads follows their measured speed, so a
 * thread that keeps losing its core to another process runs fewer blocks; and a team
 * that is measured slower than one thread (a machine full of other work) runs one thread
 * until a probe measures it faster again (DILATO_TEAM_SHRINK=0: never). Neither changes
 * a bit. */
struct dl_sim_team {
  int threads; /* threads of the last batch (1: serial)                               */
  int cpus;    /* CPUs this process may use (affinity mask, cgroup CPU quota)         */
  int blocks[DL_PROFILE_MAXTHREAD]; /* force blocks of each thread in the split now    */
  long moves;  /* revisions of the split adopted so far                               */
  long sleeps; /* barrier waits that ended asleep so far (a peer had lost its core)   */
  /* the measured shrink: a team of `team` threads runs one thread while one thread is
   * measured to be faster (other processes hold the cores); probes keep both measured */
  int team;         /* the team asked for                                             */
  int one;          /* 1: one thread now, measured faster than the team               */
  long one_batches; /* batches run with one thread so far (probes included)           */
  double rate_team, rate_one; /* their last measured rates, particle-steps/s (0: none) */
};
void dl_sim_team_get(const struct dl_sim *s, struct dl_sim_team *t);

/* The state hash of 0.1.0, kept bit for bit because fixtures, goldens and recorded runs
 * store its values. It covers part of the state only, in MEMORY order: FNV-1a (64 bit)
 * over the bytes of step, stage and n (their C types, host byte order), the grain ids in
 * memory order, then, each in memory order, x, y, vx, vy, ω, fx, fy, τ, r0 and mass; the
 * wall springs (3 per grain) when wall friction is on; npair, the pair ends (memory
 * slots, list order) and the pair springs ζ when friction is on. It leaves out the
 * reference positions of the neighbour list, the step and dilation factor of the last
 * build, the stage and cycle start steps, the deposition counters, the stress
 * accumulators, the generator state and the diagnostics (contacts, largest overlap).
 * Use dl_sim_state_digest to compare whole states. */
uint64_t dl_sim_state_hash(const struct dl_sim *s);

/* A digest of everything a checkpoint stores that the future depends on: every dataset
 * of the checkpoint's field table (restart/SCHEMA.md) but the scene text and the energy
 * budget's sums (an output: a run with the budget has the digest of one without), the
 * fields `dilato diff` compares, each under its name; per-grain arrays in grain-id
 * order, pair ends as grain ids, the generator's state words (not its padding). Two
 * simulations of one scene with equal digests continue bit-identically (in practice: a
 * 64-bit hash); a difference in any stored value changes it. flags 0 covers the memory
 * order and the pair-list order too (they fix the order of the force sums, so the bits
 * of the next steps);
 * DL_DIGEST_ANY_ORDER leaves them out: the same grains, springs and counters in another
 * memory order give the same digest (the pairs count as a set of (id, id, ζ)). */
enum { DL_DIGEST_ANY_ORDER = 1 };
uint64_t dl_sim_state_digest(const struct dl_sim *s, unsigned flags);

#ifdef __cplusplus
}
#endif

#endif
