/* state_fields.c — the state field table (state_fields.h says what a row holds): every
 * value of struct dl_sim's state group a checkpoint stores, in file order. Offsets are
 * taken inside the state group (OFF(m) is offsetof(struct dl_sim, state.m)), so a field
 * of another group cannot be listed by mistake. Rows are never removed, only added (with
 * `since` = a new schema version, restart/SCHEMA.md "Changing the schema"). */
#include "state_fields.h"

#include <stddef.h>

#include "sim.h"

#define OFF(m) offsetof(struct dl_sim, state.m)
const struct dl__ckfield dl__ckfields[] = {
  /* scalars first: the counts of everything else come from them */
  {"n", CK_SCALAR, CKE_I64, C_LONG, OFF(n), 1, 0, 0, 1, "1", "1", "grains present now"},
  {"npair", CK_SCALAR, CKE_I64, C_LONG, OFF(npair), 1, 0, 0, 1, "1", "1", "pairs in the Verlet list"},
  {"step", CK_SCALAR, CKE_I64, C_I64, OFF(step), 1, 0, 0, 1, "1", "steps", "global step counter; time = step * dt"},
  {"stage", CK_SCALAR, CKE_I64, C_INT, OFF(stage), 1, 0, 0, 1, "1", "1", "protocol stage: 0 deposit, 1 relax, 2 cycle, 3 done"},
  {"stage_step", CK_SCALAR, CKE_I64, C_I64, OFF(stage_step), 1, 0, 0, 1, "1", "steps", "step at which the current stage began"},
  {"cycle_step0", CK_SCALAR, CKE_I64, C_I64, OFF(cycle_step0), 1, 0, 0, 1, "1", "steps", "step at which cycle 0 began"},
  {"inserted", CK_SCALAR, CKE_I64, C_LONG, OFF(inserted), 1, 0, 0, 1, "1", "1", "grains inserted so far by deposition"},
  {"batch_step", CK_SCALAR, CKE_I64, C_I64, OFF(batch_step), 1, 0, 0, 1, "1", "steps", "step of the last batch insertion"},
  {"last_build", CK_SCALAR, CKE_I64, C_LONG, OFF(last_build), 1, 0, 0, 1, "1", "steps", "step of the last neighbour build"},
  {"s_build", CK_SCALAR, CKE_F64, C_DBL, OFF(s_build), 1, 0, 0, 1, "1", "1", "dilation factor at the last neighbour build"},
  {"ncontact", CK_SCALAR, CKE_I64, C_LONG, OFF(ncontact), 1, 0, 0, 1, "1", "1", "grain-grain contacts of the last force pass (diagnostic)"},
  {"acc_nslices", CK_SCALAR, CKE_I64, C_LONG, OFF(acc_nslices), 1, 0, 0, 1, "1", "1", "slices of the cycle stress accumulator (0 until cycling output starts)"},
  {"acc_samples", CK_SCALAR, CKE_I64, C_LONG, OFF(acc_samples), 1, 0, 0, 1, "1", "1", "stress samples summed since the last frame"},
  {"max_overlap", CK_SCALAR, CKE_F64, C_DBL, OFF(max_overlap), 1, 0, 0, 1, "1", "d", "largest grain-grain overlap of the last force pass (diagnostic)"},
  /* the energy budget (output.energy_budget, docs/analysis.md): 0 until it starts */
  {"energy_on", CK_SCALAR, CKE_I64, C_INT, OFF(energy_on), 1, 0, CKF_BUDGET, 4, "1", "1", "1 once the energy budget has started"},
  {"energy_step0", CK_SCALAR, CKE_I64, C_I64, OFF(energy_step0), 1, 0, CKF_BUDGET, 4, "1", "steps", "step at which the energy budget started"},
  {"energy_drive", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_drive), 1, 0, CKF_BUDGET, 4, "1", "m d^2/t^2", "work of the dilation on the contacts since energy_step0 (trapezoid rule)"},
  {"energy_damp", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_damp), 1, 0, CKF_BUDGET, 4, "1", "m d^2/t^2", "energy dissipated by normal damping since energy_step0"},
  {"energy_tpair", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_tpair), 1, 0, CKF_BUDGET, 4, "1", "m d^2/t^2", "work of the grain-grain tangential forces since energy_step0"},
  {"energy_twall", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_twall), 1, 0, CKF_BUDGET, 4, "1", "m d^2/t^2", "work of the wall tangential forces since energy_step0"},
  {"energy_drag", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_drag), 1, 0, CKF_BUDGET, 4, "1", "m d^2/t^2", "work of the drag since energy_step0"},
  {"energy_tdpair", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_tdpair), 1, DL_EFFECT_KT_REFF, CKF_BUDGET, 5, "1", "m d^2/t^2", "part of energy_drive taken by the grain-grain tangential springs (kt_scaling reff)"},
  {"energy_tdwall", CK_SCALAR, CKE_F64, C_DBL, OFF(energy_tdwall), 1, DL_EFFECT_KT_REFF, CKF_BUDGET, 5, "1", "m d^2/t^2", "part of energy_drive taken by the wall tangential springs (kt_scaling reff)"},
  /* the memory order: slot k holds grain memory_order[k] */
  {"memory_order", CK_ORDER, CKE_I64, C_I64, OFF(id), 1, 0, 0, 1, "n", "1", "grain id of each memory slot (fixes the force summation order)"},
  /* per-grain arrays, id order */
  {"x", CK_GRAIN, CKE_F64, C_DBL, OFF(x), 1, 0, 0, 1, "n", "d", "position x"},
  {"y", CK_GRAIN, CKE_F64, C_DBL, OFF(y), 1, 0, 0, 1, "n", "d", "position y"},
  {"vx", CK_GRAIN, CKE_F64, C_DBL, OFF(vx), 1, 0, 0, 1, "n", "d/t", "velocity x"},
  {"vy", CK_GRAIN, CKE_F64, C_DBL, OFF(vy), 1, 0, 0, 1, "n", "d/t", "velocity y"},
  {"omega", CK_GRAIN, CKE_F64, C_DBL, OFF(w), 1, 0, 0, 1, "n", "rad/t", "angular velocity"},
  {"fx", CK_GRAIN, CKE_F64, C_DBL, OFF(fx), 1, 0, 0, 1, "n", "m d/t^2", "last force x (velocity Verlet needs it)"},
  {"fy", CK_GRAIN, CKE_F64, C_DBL, OFF(fy), 1, 0, 0, 1, "n", "m d/t^2", "last force y"},
  {"torque", CK_GRAIN, CKE_F64, C_DBL, OFF(tq), 1, 0, 0, 1, "n", "m d^2/t^2", "last torque"},
  {"r0", CK_GRAIN, CKE_F64, C_DBL, OFF(r0), 1, 0, 0, 1, "n", "d", "rest radius"},
  {"mass", CK_GRAIN, CKE_F64, C_DBL, OFF(m), 1, 0, 0, 1, "n", "m", "mass rho pi r0^2"},
  {"xref", CK_GRAIN, CKE_F64, C_DBL, OFF(xref), 1, 0, 0, 1, "n", "d", "x at the last neighbour build"},
  {"yref", CK_GRAIN, CKE_F64, C_DBL, OFF(yref), 1, 0, 0, 1, "n", "d", "y at the last neighbour build"},
  {"zw", CK_GRAIN, CKE_F64, C_DBL, OFF(zw), 3, 0, 0, 1, "n x 3", "d", "wall tangential springs: floor, left, right"},
  /* the Verlet pair list, list order */
  {"pair_i", CK_PAIRID, CKE_I64, C_I32, OFF(pi), 1, 0, 0, 1, "npair", "1", "grain id of the first end of each pair (memory slot i < j)"},
  {"pair_j", CK_PAIRID, CKE_I64, C_I32, OFF(pj), 1, 0, 0, 1, "npair", "1", "grain id of the second end of each pair"},
  {"zeta", CK_PAIR, CKE_F64, C_DBL, OFF(zeta), 1, DL_EFFECT_FRICTION, 0, 1, "npair", "d", "tangential spring of each pair (0 = no contact)"},
  /* the stress profile accumulated over the current cycle (series output) */
  {"acc_sxx", CK_SLICE, CKE_F64, C_DBL, OFF(acc_sxx), 1, 0, 0, 1, "acc_nslices", "m d/t^2 / d", "sum of sigma_xx samples per slice"},
  {"acc_syy", CK_SLICE, CKE_F64, C_DBL, OFF(acc_syy), 1, 0, 0, 1, "acc_nslices", "m d/t^2 / d", "sum of sigma_yy samples per slice"},
  {"acc_sxy", CK_SLICE, CKE_F64, C_DBL, OFF(acc_sxy), 1, 0, 0, 1, "acc_nslices", "m d/t^2 / d", "sum of sigma_xy samples per slice"},
  /* random numbers and the scene */
  {"rng_state", CK_RNG, CKE_U8, C_NONE, OFF(rng), 1, 0, 0, 1, "gsl_rng_size", "bytes", "GSL generator state (gsl_rng_state); attribute gsl_rng_name"},
  {"scene_text", CK_TEXT, CKE_U8, C_NONE, 0, 1, 0, CKF_META, 1, "strlen", "bytes", "full text of the scene file (UTF-8, no NUL)"},
};
#undef OFF
const size_t dl__nckfields = sizeof dl__ckfields / sizeof dl__ckfields[0];
