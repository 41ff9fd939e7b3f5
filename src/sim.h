/* sim.h — internal layout of struct dl_sim: the complete simulation state.
 *
 * Everything the next step reads lives here (docs/model.md §7 rule 1), so a checkpoint
 * that saves every field of the state group below resumes bit-identically. Arrays are SoA
 * in *memory order* (grains sorted by cell at each neighbour rebuild); `id[k]` maps a
 * memory slot to the stable grain id, `slot[id]` the reverse. Checkpoints and series
 * are written in id order; the memory order itself is saved (it fixes the order of
 * force summation) so that a resumed run sums in exactly the same order.
 *
 * The fields are grouped by what they are (state, derived, neighbour index, scratch,
 * thread team, profiling); the table below says which file may touch which group. */
#ifndef DILATO_SIM_H
#define DILATO_SIM_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include "dilato/dilato.h"

enum dl_stage {
  DL_STAGE_DEPOSIT = 0, /* raining grains in, with drag                       */
  DL_STAGE_RELAX = 1,   /* drag off, relaxing before the cycles              */
  DL_STAGE_CYCLE = 2,   /* thermal cycling                                   */
  DL_STAGE_DONE = 3     /* all requested cycles done                         */
};

/* Number of fixed force blocks: the memory range is cut into DL_NBLOCK blocks whatever
 * the thread count, which fixes the summation order (DESIGN notes: docs/DESIGN-notes.md). */
#define DL_NBLOCK 16
/* The pair pass of a block runs in chunks of this many grains, so that its contact
 * scratch stays in the L1 cache (speed only: the summation order does not depend on it). */
#define DL_CHUNK 64

/* Most threads of a team (a larger request runs with this many). */
#define DL_MAX_TEAM 64

struct dl_sim;
/* A packed 4-vector (GCC/clang vector extension; lowered to scalars where there is no SIMD). */
typedef double dl_v4 __attribute__((vector_size(32)));
/* The dilation factor of one step: s, 1/s and ds/dt. The step loop hands it to the
 * kernels as an argument (a batch of steps precomputes them), so that no thread reads a
 * shared factor while another one moves it on to the next step. */
struct dl__fac {
  double s, inv_s, sdot;
};
/* A force kernel variant (force.c): the wall or the pair pass of force block b. */
typedef void (*dl__force_fn)(struct dl_sim *s, int b, const struct dl__fac *fc);

/* ---- the groups of struct dl_sim, each with its owner ----
 *
 * The owner decides what a group's fields mean and keeps them consistent; the table says
 * who else may read (r) or write (w) it. A file not in a group's row does not touch it.
 * Arrays are grown where their size is decided (per-grain arrays by dl__sim_reserve in
 * sim.c, the list's arrays at a build in neighbor.c) and all freed by dl_sim_free.
 *
 *   group    owner         may touch it
 *   state    sim.c         every file: w integrator.c (x, v, ω, F, τ), force.c (ζ, zw,
 *                          through the packed sums F, τ), neighbor.c (memory order, pair
 *                          list, xref/yref, s_build, last_build), protocol.c (stage
 *                          counters, deposition, rng), observe.c (acc_*, energy_*), branch.c and
 *                          restart/checkpoint.c (load); r series, hash and digest
 *                          (state_hash.c, through the field table of state_fields.c)
 *   derived  sim.c         w protocol.c (a rained-in grain's r, 1/m, 1/I, slot; rmax0),
 *                          integrator.c (r and s, 1/s, ds/dt as the steps go on),
 *                          neighbor.c (the sort permutes r, 1/m, 1/I, rewrites slot);
 *                          r force.c, observe.c, branch.c, checkpoint.c
 *   nbr      neighbor.c    w sim.c (the cell size, in dl__sim_derive);
 *                          r force.c, integrator.c, observe.c, timing.c
 *   scratch  integrator.c  w force.c (its block's packed sums, pair scratch and
 *                          per-block reductions); neighbor.c sizes the pair scratch,
 *                          sim.c the packed sums (and uses them for the initial forces)
 *   team     team.c        w integrator.c (the measured block times, ticks), sim.c
 *                          (one thread by default)
 *   prof     timing.c      w integrator.c (adds to the counters while they are on)
 *
 * Tests and benchmarks may read any group (and set up a state to test).
 * Groups are members by value, not pointers: s->state.x is one load, as s->x was. */

/* STATE: everything a checkpoint stores and the future depends on. The state field table
 * (dl__ckfields[], state_fields.h / state_fields.c) lists exactly these fields but cap and
 * pair_cap, with the dataset each one is in; restart/SCHEMA.md documents them
 * (test_state_fields checks all three against one another). */
struct dl__state {
  long n;        /* grains present now (deposition inserts; <= n_total)             */
  long cap;      /* allocated slots of the per-grain arrays (not saved)              */
  /* per-grain SoA, memory order */
  int64_t *id;    /* stable grain id                                                */
  double *x, *y;  /* position [d]                                                   */
  double *vx, *vy;/* velocity                                                       */
  double *w;      /* angular velocity                                               */
  double *fx, *fy;/* last force (Verlet needs it)                                   */
  double *tq;     /* last torque                                                    */
  double *r0;     /* rest radius                                                    */
  double *m;      /* mass ρ π r0² (constant under dilation)                         */
  double *zw;     /* wall tangential springs [3n]: floor, left, right (friction)     */
  double *xref, *yref; /* positions at the last neighbour build                     */
  /* Verlet pair list (i < j in memory order), CSR by i (the index: nbr) */
  long npair;      /* pairs in the list                                             */
  long pair_cap;   /* allocated pairs (not saved)                                   */
  int32_t *pi, *pj;/* pair ends (memory slots)                                      */
  double *zeta;    /* tangential spring per pair, 0 when not in contact (friction)  */
  double s_build;  /* dilation factor at the last build                             */
  long last_build; /* step of the last build                                        */
  /* time and protocol */
  int64_t step;     /* global step counter; time = step · dt                        */
  int stage;        /* enum dl_stage                                                */
  int64_t stage_step; /* step at which the current stage began                      */
  int64_t cycle_step0;/* step at which cycle 0 began (phase θ = (step-cycle_step0) mod S / S) */
  long inserted;    /* grains inserted so far (deposition)                          */
  int64_t batch_step; /* step of the last batch insertion                           */
  /* stress profile accumulated over the current cycle (an observable, saved so that a
   * resumed run writes the same series frames) */
  long acc_nslices;   /* slices of one diameter from y = 0 (0 until cycling starts)  */
  long acc_samples;   /* samples summed since the last frame                         */
  double *acc_sxx, *acc_syy, *acc_sxy; /* sums [acc_nslices]                         */
  /* the energy budget (output.energy_budget; owner observe.c, docs/analysis.md): works
   * summed by the trapezoid rule over the steps since energy_step0, saved so that a
   * resumed run continues them with the same bits; the next step reads none of them */
  int energy_on;          /* 1 once the budget has started (with the series)          */
  int64_t energy_step0;   /* step at which it started                                */
  double energy_drive;    /* W_drive: work of the dilation on the contacts            */
  double energy_damp;     /* D_damp: dissipated by the normal damping                 */
  double energy_tpair;    /* W_t of the grain–grain tangential forces on the grains   */
  double energy_twall;    /* W_t of the wall tangential forces on the grains          */
  double energy_drag;     /* W_drag: work of the drag (zero while cycling)            */
  double energy_tdpair;   /* the part of W_drive of the grain–grain tangential springs
                             (contact.kt_scaling = "reff": ½ k̇_t ζ_el²; else 0)       */
  double energy_tdwall;   /* the same of the wall tangential springs                  */
  /* random numbers: GSL mt19937, state saved as bytes */
  void *rng;        /* gsl_rng *                                                    */
  /* diagnostics of the last force pass (saved, the future does not read them) */
  long ncontact;
  double max_overlap;
};

/* DERIVED: recomputed from state + scene by dl__sim_derive (after create or load). */
struct dl__derived {
  long n_total;   /* grains of the scene                                            */
  double *r;      /* current radius r0 · s(step)                                    */
  double *inv_m, *inv_I; /* 1/m, 1/I with I = m r0²/2                               */
  double *pending_r0; /* rest radii of grains to rain in, by id [n_total] (NULL: none) */
  int64_t *slot;  /* id -> memory slot [n_total] (-1 if not inserted yet)           */
  double s;       /* dilation factor now                                            */
  double inv_s;   /* 1/s                                                            */
  double sdot;    /* ds/dt now                                                      */
  double rmax0;   /* largest rest radius present                                    */
  /* composition chosen at set-up from scene.effects */
  dl__force_fn grain_force;  /* wall kernel variant (body forces: the kick-drift sweep) */
  dl__force_fn pair_force;   /* pair kernel variant                                 */
  int isa;                   /* instruction-set path of the hot kernels (isa.h)     */
  double kn2R, etaR2, kt, mu, muw, dt, hdt, g, drag, spin_drag;
  double kt2R; /* 2 k_t / R: k_t,eff = kt2R r_eff under contact.kt_scaling = "reff" */
  double gneg; /* −g with gravity, +0 without: the body force m·gneg */
};

/* The neighbour index: rebuilt from the state's pair list and positions at every build
 * (dl__neighbor_build) and after a load (dl__neighbor_index), with the cell grid and
 * the sort's work arrays. */
struct dl__nbr {
  int32_t *pstart; /* [n+1]: pairs of i are pstart[i]..pstart[i+1]-1                */
  long pstart_cap;
  /* cross-block pairs (j in a later block than i): their force on j is applied after
   * the block pass, in pair order */
  long ncross, cross_cap;
  int32_t *cross;  /* pair indices                                                  */
  int32_t *cslot;  /* [npair] cross slot of a pair whose j is in a later block, else -1 */
  int32_t *xdst;   /* [ncross] cross slots grouped by the block of j, in slot order  */
  int32_t *xdst_j; /* [ncross] the j of each of them                                 */
  long xdst_start[DL_NBLOCK + 1];
  double *preff0, *pireff0; /* [npair] r0_i r0_j/(r0_i+r0_j) and its inverse        */
  long pderiv_cap;
  /* wall list: grains whose reference position is within skin of a wall, by block */
  int32_t *wl; long wl_cap; long wstart[DL_NBLOCK + 1];
  long bstart[DL_NBLOCK + 1]; /* block b = memory slots bstart[b]..bstart[b+1]-1     */
  /* cell grid and sort work arrays (rebuilt from positions) */
  double cell;     /* cell size = 2 r0_max (1 + ΔT) + skin                           */
  long ncx, ncy, ncell_cap;
  int32_t *cell_start;        /* [ncell+1] first slot of each cell after the sort   */
  int32_t *gcell; long gscratch_cap;   /* cell of each (old) slot                    */
  int32_t *order; long order_cap;      /* order[new] = old slot                      */
  int32_t *newslot; long newslot_cap;  /* newslot[old] = new slot                    */
  double *dtmp; long dtmp_cap;         /* permutation buffer [3n]                    */
  int32_t *bk_start; long bk_start_cap;/* contact buckets by first slot [n+1]        */
  int32_t *bk_b; double *bk_z; long bk_cap; /* bucket partner and ζ                 */
};

/* Work arrays of the step: they hold nothing from one batch of steps to the next
 * (fx, fy, tq hold the forces between batches). */
struct dl__scratch {
  dl_v4 *f4;      /* (fx, fy, tq, ·) during a batch of steps: the forces the kick reads, then
                     the sums of the next force pass (32-byte aligned)              */
  struct dl__fac *fac; /* dilation factors of a batch of steps [DL_BATCH]            */
  int kick_pending;    /* second half kick not applied yet: only inside dl_sim_advance */
  /* pair-force scratch of the force pass (force on j, torques on i and j of each
   * candidate pair): block b uses [b·c_cap, (b+1)·c_cap), one chunk of DL_CHUNK grains
   * at a time (c_cap: most candidates of any chunk; sized by neighbor.c) */
  long c_cap, cf_cap;
  double *c_fx, *c_fy, *c_ti, *c_tj;
  double *cfx, *cfy, *ctq; /* force / torque on j of each cross pair                 */
  /* per-block reductions of the last pass */
  long bcontact[DL_NBLOCK];   /* contacts counted by block b                          */
  double bmaxd[DL_NBLOCK];    /* largest grain–grain overlap of block b               */
  double bwall[DL_NBLOCK];    /* largest grain–wall overlap of block b                */
  double bdisp2[DL_NBLOCK];   /* largest squared displacement since the build         */
  int bbad[DL_NBLOCK];        /* a non-finite or escaped grain in block b             */
};

/* The thread team and its load balance (speed only; the bits do not depend on which
 * thread runs a block): the blocks of thread t are split[t]..split[t+1]-1, cut so that
 * the blocks' measured times (on whichever core runs them: cores of a VM differ in
 * speed) are equal. */
struct dl__team {
  int nthreads;
  long min_per_thread; /* use fewer threads while n < nthreads · this (0: never)      */
  int nt, mode;        /* team size the split is for; enum dl_balance                 */
  uint64_t draw;       /* DL_BALANCE_SHUFFLE: state of its random sequence             */
  int split[DL_MAX_TEAM + 1];
  _Atomic double ticks[DL_NBLOCK]; /* force-pass time of each block, summed (its owner adds) */
  double ticks0[DL_NBLOCK];        /* the same at the last revision                    */
  int cpus;                        /* CPUs this process may use (0: not counted yet)   */
  long spin_ns;                    /* barrier spin + 1 (0: not read yet), ns          */
  int spin_env;                    /* spin_ns came from DILATO_BARRIER_SPIN_NS        */
  long bar_spin_ns;                /* the spin of the batch that starts               */
  int last_nt;                     /* threads of the last batch                       */
  long moves, sleeps;              /* split revisions adopted; barrier waits asleep   */
  /* the measured shrink (team.c, dl__team_pick): rates of the whole team and of one
   * thread, particle-steps/s of recent batches (0: not measured), and the probe plan */
  int shrink;                      /* 1 on, 2 off (DILATO_TEAM_SHRINK=0), 0 not read   */
  int one;                         /* batches now run with one thread                 */
  double rate_team, rate_one;      /* their last measured rates                       */
  long probe_in, probe_every;      /* batches to the next probe of the other size     */
  long shrunk;                     /* batches run with one thread so far (reporting)  */
  long sleeps0;                    /* sleeps at the start of the batch                */
  int calm;                        /* the last team batch was not held up             */
  double t_batch;                  /* clock at the start of the batch                 */
  int pick_nt;                     /* the team size the batch was picked from         */
};

/* Profiling (dl_sim_profile; not state). */
struct dl__prof {
  int on;
  struct dl_sim_profile sum;
  double block[DL_NBLOCK][2];      /* seconds of the grain and pair kernels per block */
  double thread[DL_MAX_TEAM][2];   /* busy seconds, block-steps per thread             */
};

struct dl_sim {
  struct dl_scene scene; /* owned copy of the validated scene                      */
  struct dl__state state;
  struct dl__derived derived;
  struct dl__nbr nbr;
  struct dl__scratch scratch;
  struct dl__team team;
  struct dl__prof prof;
};

/* FNV-1a (64 bit) of n bytes at p, continuing from h (start: DL__FNV_BASIS); the hash of
 * dl_sim_state_hash and dl_sim_state_digest (state_hash.c). */
#define DL__FNV_BASIS 1469598103934665603ull
uint64_t dl__fnv(uint64_t h, const void *p, size_t n);
/* Recompute the derived group (and the neighbour index: nbr) from the state group and the
 * scene (after create or checkpoint load). */
enum dl_status dl__sim_derive(struct dl_sim *s, struct dl_error *err);
/* Allocate arrays for cap grains and pair_cap pairs (keeps contents). */
enum dl_status dl__sim_reserve(struct dl_sim *s, long cap, long pair_cap);
/* The start of a branch's provenance comment lines in a scene text (src/branch.c). */
#define DL__BRANCH_MARK "# dilato branch: "
/* Deep copy of a scene (0, or -1 when out of memory). */
int dl__scene_copy(struct dl_scene *dst, const struct dl_scene *src);
/* A branch (grains.from): the loaded state s of the source checkpoint (its absolute path
 * `where`, written by `writer`, for the provenance lines) takes this scene's physics; s is
 * consumed (freed on a refusal). src/branch.c; the run layer (dl_sim_create in
 * src/run.c) finds and loads the source. */
enum dl_status dl__branch_apply(const struct dl_scene *sc, const char *where, const char *writer, struct dl_sim *s,
                                struct dl_sim **out, struct dl_error *err);
/* dl_sim_create of a scene without grains.from (src/sim.c): a rain-in or a grain file. */
enum dl_status dl__sim_create_fresh(const struct dl_scene *sc, struct dl_sim **out, struct dl_error *err);
/* Put grain `id` into the next memory slot with its state (forces: its weight), used by
 * create and by the deposition (protocol.c); the caller fills its derived fields. */
void dl__sim_place(struct dl_sim *s, long id, double x, double y, double r0, double vx,
                   double vy, double w);
/* Allocate an empty sim for a scene (no grains inserted), used by create and load. */
enum dl_status dl__sim_alloc(const struct dl_scene *sc, struct dl_sim **out, struct dl_error *err);

#endif
