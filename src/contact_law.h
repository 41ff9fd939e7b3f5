/* contact_law.h — the contact law as pure inline kernels (docs/model.md §2), the one place it
 * is written: the coefficients the scene gives it, the geometry of a contact (overlap,
 * normal, r_eff, contact point, the relative velocity there), the normal and tangential
 * forces, the force and torque on the bodies, the energies and powers, the binary
 * collision and ΔT_c. The pair pass and the wall pass (force.c), the energies, the stress
 * and mobilisation profiles and the energy budget (observe.c), the contact network
 * (contacts.c), the neighbour list's r0_eff (neighbor.c), the set-up (sim.c, scene.c,
 * branch.c), the stop messages (integrator.c), the checkpoint checks (restart/validate.c)
 * and the tests (tests/test_law.c, tests/test_law_pass.c) all call these.
 *
 * Normal force of Schäfer, Dippel & Wolf (J. Phys. I France 6, 1996) as used by
 * Percier, Divoux & Taberlet:
 *     F_n = 2 k_n (r_eff / R) δ + η (R / (2 r_eff)) dδ/dt,   r_eff = r_i r_j / (r_i + r_j)
 * with R the mean radius; a wall is a body of infinite radius (r_eff = r_i).
 * Tangential force of Cundall & Strack (Géotechnique 29, 1979), scalar in 2D:
 *     ζ ← ζ + v_t dt,   F_t = −sgn(ζ) min(k_t |ζ|, μ max(F_n, 0)),
 * and when the Coulomb cap is reached ζ is cut back to μ F_n / k_t (sign kept): the slip
 * rule "cut". Under the rule "never" (contact.slip, dilato/scene.h) ζ keeps the whole
 * tangential displacement since the contact began, as the seed defines it ("the net
 * tangential displacement after contact is first established"), and only the force is
 * capped; the two agree until a contact first reaches the cap. The stiffness k_t of both
 * rules is the scene's k_t for every contact ("constant", the seed's law read literally)
 * or, under contact.kt_scaling = "reff", k_t,eff = 2 k_t r_eff / R, scaled with r_eff as
 * the normal stiffness is (dl_law_tangential_stiffness).
 *
 * These functions hold no state. The flags `damping`, `clamp`, `dil`, `fric`, `cut` and
 * `scaled` are compile-time constants at the hot call sites, so the compiler removes the terms an
 * effect-free scene does not use (observe.c and contacts.c pass them at run time: they are
 * not in the step loop). Every operation here is a correctly rounded IEEE operation or a
 * select, written in a fixed order; with -ffp-contract=off (tests/no_fma.sh) an inlined
 * call gives the same bits on every instruction-set path and in the vectorised pair pass,
 * whose loop body is made of these calls (the geometry helpers are written in the order
 * the pass had them inline, so its generated code did not change). */
#ifndef DILATO_CONTACT_LAW_H
#define DILATO_CONTACT_LAW_H

#include <math.h>

/* ---------------------------------------------------------------- coefficients -- */

/* The two coefficients of the normal law, computed once from the scene (sim.c; the
 * checkpoint checks, restart/validate.c): kn2R = 2 k_n / R and etaR2 = η R / 2, R the mean
 * radius (half the mean diameter). */
static inline double dl_law_kn2R(double kn, double R) { return 2.0 * kn / R; }
static inline double dl_law_etaR2(double eta, double R) { return eta * R / 2.0; }

/* r_eff = r_i r_j / (r_i + r_j) of two disks, and its inverse (r_i + r_j) / (r_i r_j)
 * written as its own quotient, not as 1 / r_eff (neighbor.c keeps both per pair at the rest
 * radii, r0_eff, so that the hot loop has no division for them). */
static inline double dl_law_reff(double ri, double rj) { return ri * rj / (ri + rj); }
static inline double dl_law_inv_reff(double ri, double rj) { return (ri + rj) / (ri * rj); }
/* Under dilation every radius is r0 · s, so r_eff = r0_eff · s (and 1/r_eff = (1/r0_eff) ·
 * (1/s): dl_law_pair_normal). */
static inline double dl_law_pair_reff(double r0eff, double s) { return r0eff * s; }

/* The normal spring's stiffness k = 2 k_n r_eff / R = kn2R r_eff, and its rate under
 * dilation k̇ = kn2R r0_eff ds/dt (r_eff = r0_eff · s; a wall: r0_eff = r0_i). */
static inline double dl_law_stiffness(double kn2R, double reff) { return kn2R * reff; }
static inline double dl_law_stiffness_rate(double kn2R, double r0eff, double sdot) {
  return kn2R * r0eff * sdot;
}

/* The tangential stiffness of a contact, for every caller (the force passes, the
 * observables, the contact network, the checkpoint checks): k_t under "constant"; under
 * "reff" (`scaled`, a compile-time constant at the hot call sites) k_t,eff = 2 k_t r_eff / R
 * = kt2R r_eff, with the r_eff the normal law takes at that step (a pair r0_eff · s, a wall
 * the grain's radius), so that two disks of the mean radius (r_eff = R/2) have k_t. Its rate
 * under dilation is k̇_t,eff = kt2R r0_eff ds/dt ("constant": 0). kt2R = 2 k_t / R. */
static inline double dl_law_kt2R(double kt, double R) { return 2.0 * kt / R; }
static inline double dl_law_tangential_stiffness(double kt, double kt2R, double reff, const int scaled) {
  return scaled ? dl_law_stiffness(kt2R, reff) : kt;
}
static inline double dl_law_tangential_stiffness_rate(double kt2R, double r0eff, double sdot,
                                                      const int scaled) {
  return scaled ? dl_law_stiffness_rate(kt2R, r0eff, sdot) : 0.0;
}

/* ------------------------------------------------------ the binary collision, ΔT_c -- */

/* The collision time t_c = π / ω of two bodies of reduced mass m_red on a contact of
 * stiffness k and damping coefficient c (the unclamped law at a fixed r_eff is
 * F_n = k δ + c δ̇): the damped oscillator γ = c / (2 m_red), ω² = k / m_red − γ². NaN when
 * it is overdamped (ω² ≤ 0: the bodies do not bounce). For two disks of the mean radius R,
 * r_eff = R/2, so k = 2 k_n r_eff / R = k_n and c = η R / (2 r_eff) = η exactly (the scene's
 * t_c, dl_scene_collision_time, and its default dt = t_c / 50). */
static inline double dl_law_collision_time(double k, double c, double mred) {
  const double gam = c / (2.0 * mred);
  const double w2 = k / mred - gam * gam;
  if (!(w2 > 0.0)) return NAN;
  return M_PI / sqrt(w2);
}

/* The stability limit of velocity Verlet, dt < 2 / ω, for the stiffest contact of the law
 * a disk of radius r and mass m has: on a wall (r_eff = r, k = 2 k_n r / R, the grain alone
 * moving: ω² = k / m); the smallest disk gives the scene's limit (dl_scene_dt_limit, and a
 * branch's check of its source's grains, branch.c). */
static inline double dl_law_dt_limit(double kn, double R, double r, double m) {
  const double k = 2.0 * kn * r / R;
  return 2.0 / sqrt(k / m);
}

/* The critical amplitude of the paper, ΔT_c = (m g / R) √(μ / (k_n k_t)) for the mean disk
 * (mass m = ρ π R², R its radius): the relative dilation at which the elastic change of a
 * contact under the weight of one grain reaches the Coulomb cap. The scene (dl_scene_
 * critical_amplitude) and the analysis (dl_compaction_dtc) both take it from here. NaN
 * for a non-physical input (k_n or k_t ≤ 0, a negative μ or g). */
static inline double dl_law_critical_amplitude(double density, double diameter, double gravity, double kn,
                                               double kt, double mu) {
  if (!(density > 0 && diameter > 0 && gravity >= 0 && kn > 0 && kt > 0 && mu >= 0)) return NAN;
  const double R = 0.5 * diameter, m = density * M_PI * R * R;
  return m * gravity / R * sqrt(mu / (kn * kt));
}

/* max(F_n, 0) when clamp is on (a select: the vectorised pair pass uses it). */
static inline double dl_law_clamp(double f, const int clamp) {
  return clamp ? (f < 0.0 ? 0.0 : f) : f;
}

/* The normal force in its two written forms. They differ only in the damping term's
 * 1/r_eff, and in its last bit, so each caller keeps the form its state was computed
 * with (the golden fixtures and the checkpoints of 0.1.0 resume with those bits):
 *   dl_law_normal      divides by r_eff: the walls (r_eff = r_i, nothing to precompute);
 *   dl_law_normal_inv  multiplies by 1/r_eff: the pairs, which keep 1/r0_eff per pair
 *                      (neighbor.c) so that the hot loop has no division for it.
 * Precomputed coefficients: kn2R = 2 k_n / R, etaR2 = η R / 2. */
static inline double dl_law_normal(double kn2R, double etaR2, double reff, double delta,
                                   double ddelta, const int damping, const int clamp) {
  double f = dl_law_stiffness(kn2R, reff) * delta;
  if (damping) f += etaR2 * ddelta / reff;
  return dl_law_clamp(f, clamp);
}
static inline double dl_law_normal_inv(double kn2R, double etaR2, double reff, double ireff,
                                       double delta, double ddelta, const int damping,
                                       const int clamp) {
  double f = dl_law_stiffness(kn2R, reff) * delta;
  if (damping) f += etaR2 * ddelta * ireff;
  return dl_law_clamp(f, clamp);
}
/* The normal force of a pair of dilated disks (radii r0 · s), the form every pair is
 * computed with: dl_law_normal_inv at r_eff = r0_eff · s and 1/r_eff = (1/r0_eff) · (1/s),
 * r0_eff and 1/r0_eff from dl_law_reff and dl_law_inv_reff at the rest radii. */
static inline double dl_law_pair_normal(double kn2R, double etaR2, double r0eff, double ir0eff,
                                        double s, double inv_s, double delta, double ddelta,
                                        const int damping, const int clamp) {
  return dl_law_normal_inv(kn2R, etaR2, dl_law_pair_reff(r0eff, s), ir0eff * inv_s, delta, ddelta,
                           damping, clamp);
}

/* The Coulomb cap μ max(F_n, 0). */
static inline double dl_law_coulomb_cap(double mu, double fn) { return fn > 0.0 ? mu * fn : 0.0; }

/* Advance the tangential spring by v_t dt, apply the Coulomb cap, and return the
 * tangential force (along the tangent whose relative velocity is v_t; the force on the
 * body whose contact point moves with +v_t is returned). `cut` (a compile-time constant
 * at the hot call sites) is the slip rule: 1 cuts ζ back to the cap ("cut"), 0 keeps it
 * ("never"); the force is the same function of the advanced ζ under both. */
static inline double dl_law_tangential(double kt, double mu, double fn, double *zeta,
                                       double vt, double dt, const int cut) {
  /* written with selects, not branches, so that the vectorised contact pass can use it;
   * when the cap is not reached copysign(|z|, z) == z, so ζ is unchanged bit for bit */
  const double z = *zeta + vt * dt;
  const double cap = dl_law_coulomb_cap(mu, fn);
  const double az = fabs(z), f = kt * az;
  const int slide = f > cap;
  const double fm = slide ? cap : f;
  const double ft = -copysign(fm, z);
  if (cut) {
    const double zc = slide ? cap / kt : az;
    *zeta = copysign(zc, z);
  } else {
    *zeta = z;
  }
  return ft;
}

/* The tangential force of a spring ζ as it stands (not advanced, not cut back), with the
 * cap and the select of dl_law_tangential: the observables read it from a saved state. */
static inline double dl_law_tangential_force(double kt, double mu, double fn, double zeta) {
  const double cap = dl_law_coulomb_cap(mu, fn);
  const double f = kt * fabs(zeta);
  return -copysign(f > cap ? cap : f, zeta);
}

/* ------------------------------------------------------------ a pair's geometry -- */
/* The operations of the force pass, in its order: the vectorised pair pass (force.c) is
 * written with these calls, and an inlined call compiles to exactly what the pass had
 * inline (the same operations on the same operands), so its bits and its code are those
 * of the law written here. */

/* From the centre offset (dx, dy) = x_j − x_i and the radius sum rs = r_i + r_j: the unit
 * normal n from i to j, d · (1/|d|) (one division per pair), and the overlap
 * δ = rs − |d|. Returns whether the pair touches: |d|² < rs², the pass's test (it needs
 * no square root; a NaN offset does not touch). The outputs are written in any case. */
static inline int dl_law_pair_geometry(double dx, double dy, double rs, double *nx, double *ny,
                                       double *delta) {
  const double d2 = dx * dx + dy * dy;
  const int in = d2 < rs * rs;
  const double dist = sqrt(d2);
  const double inv = 1.0 / dist;
  *nx = dx * inv;
  *ny = dy * inv;
  *delta = rs - dist;
  return in;
}

/* ġ = (r0_i + r0_j) ds/dt: the rate at which the dilation grows a pair's overlap. */
static inline double dl_law_pair_growth(double r0i, double r0j, double sdot) {
  return (r0i + r0j) * sdot;
}

/* dδ/dt of a pair: −(v_j − v_i)·n, plus ġ = dl_law_pair_growth(r0_i, r0_j, ds/dt) under
 * dilation (dil; without it the term is not added at all). (dvx, dvy) = v_j − v_i. */
static inline double dl_law_pair_normal_rate(double dvx, double dvy, double nx, double ny,
                                             double r0i, double r0j, double sdot, const int dil) {
  double dd = -(dvx * nx + dvy * ny);
  if (dil) dd += dl_law_pair_growth(r0i, r0j, sdot);
  return dd;
}

/* v_t of a pair: the relative velocity of the contact point along t = (−n_y, n_x),
 * rotation included, each body's lever its radius: (v_j − v_i)·t − (ω_i r_i + ω_j r_j). */
static inline double dl_law_pair_tangential_velocity(double dvx, double dvy, double nx, double ny,
                                                     double wi, double ri, double wj, double rj) {
  return -dvx * ny + dvy * nx - (wi * ri + wj * rj);
}

/* The force on j of a pair, F_n n + F_t t (i gets the opposite), built in two parts as
 * the pass sums it: the normal part F_n n, then, with friction, the tangential part F_t t
 * (F_t from dl_law_tangential) added to it; dl_law_pair_force does both. The torque F_t
 * gives either body is −r F_t, r that body's radius (dl_law_pair_torque). */
static inline void dl_law_pair_normal_force(double fn, double nx, double ny, double *fx, double *fy) {
  *fx = fn * nx;
  *fy = fn * ny;
}
static inline void dl_law_pair_add_tangential(double ft, double nx, double ny, double *fx, double *fy) {
  *fx -= ft * ny;
  *fy += ft * nx;
}
static inline void dl_law_pair_force(double fn, double ft, double nx, double ny, double *fx,
                                     double *fy, const int fric) {
  dl_law_pair_normal_force(fn, nx, ny, fx, fy);
  if (fric) dl_law_pair_add_tangential(ft, nx, ny, fx, fy);
}
static inline double dl_law_pair_torque(double r, double ft) { return -r * ft; }

/* The contact point of a pair lies on the line of centres at the middle of the overlap,
 * x_i + (r_i − δ/2) n: this is its distance r_i − δ/2 from the centre of i (from j's:
 * r_j − δ/2 along −n). The law's lever is the radius itself (dl_law_pair_torque). */
static inline double dl_law_contact_arm(double ri, double delta) { return ri - 0.5 * delta; }

/* ------------------------------------------------------------ a wall's geometry -- */
/* The walls of the container: the floor y = 0, the left wall x = 0 and the right wall
 * x = L, each a body of infinite radius (r_eff = r) and mass. For a grain at (x, y) of
 * radius r, the normal n points from the wall into the grain and the tangent t is the
 * one the wall's spring ζ_w runs along: floor n = (0, 1), t = (1, 0); left n = (1, 0),
 * t = (0, 1); right n = (−1, 0), t = (0, 1). The contact point (the contact network's)
 * is on the wall, −(r − δ) n from the centre; the law's lever is r, as for a pair: the
 * torque of F_t t is r F_t (floor, right) or −r F_t (left). The wall is a compile-time
 * constant at the hot call sites (force.c). */
enum dl_law_wall { DL_LAW_FLOOR = 0, DL_LAW_LEFT = 1, DL_LAW_RIGHT = 2 };

/* δ = r − the distance from the centre to the wall. */
static inline double dl_law_wall_overlap(int wall, double x, double y, double r, double L) {
  return wall == DL_LAW_FLOOR ? r - y : wall == DL_LAW_LEFT ? r - x : r - (L - x);
}
/* ġ = r0 ds/dt: the rate at which the dilation grows a wall overlap. */
static inline double dl_law_wall_growth(double r0, double sdot) { return r0 * sdot; }
/* dδ/dt = ġ − v·n (pass gdot = 0 without dilation: the wall pass does). */
static inline double dl_law_wall_normal_rate(int wall, double vx, double vy, double gdot) {
  return wall == DL_LAW_FLOOR ? gdot - vy : wall == DL_LAW_LEFT ? gdot - vx : gdot + vx;
}
/* v_t: the velocity of the grain's contact point along t, v·t + (ω × (−r n))·t. */
static inline double dl_law_wall_tangential_velocity(int wall, double vx, double vy, double w,
                                                     double r) {
  return wall == DL_LAW_FLOOR ? vx + w * r : wall == DL_LAW_LEFT ? vy - w * r : vy + w * r;
}
/* n, the normal from the wall into the grain. */
static inline void dl_law_wall_normal(int wall, double *nx, double *ny) {
  *nx = wall == DL_LAW_FLOOR ? 0.0 : wall == DL_LAW_LEFT ? 1.0 : -1.0;
  *ny = wall == DL_LAW_FLOOR ? 1.0 : 0.0;
}
/* The force F_n n + F_t t of the wall on the grain, its components (no arithmetic but the
 * right wall's sign). */
static inline void dl_law_wall_force(int wall, double fn, double ft, double *fx, double *fy) {
  *fx = wall == DL_LAW_FLOOR ? ft : wall == DL_LAW_LEFT ? fn : -fn;
  *fy = wall == DL_LAW_FLOOR ? fn : ft;
}
/* The same force and its torque added to a grain's sums (fx, fy, tq), component by
 * component as dl_law_wall_force gives them, in two parts as the wall pass (force.c) adds
 * them: the normal part F_n n, then, with wall friction, the tangential part F_t t and its
 * torque; dl_law_wall_add does both. */
static inline void dl_law_wall_add_normal(int wall, double fn, double *fx, double *fy) {
  if (wall == DL_LAW_FLOOR)
    *fy += fn;
  else if (wall == DL_LAW_LEFT)
    *fx += fn;
  else
    *fx -= fn;
}
static inline void dl_law_wall_add_tangential(int wall, double ft, double r, double *fx, double *fy,
                                              double *tq) {
  if (wall == DL_LAW_FLOOR) {
    *fx += ft;
    *tq += r * ft;
  } else if (wall == DL_LAW_LEFT) {
    *fy += ft;
    *tq -= r * ft;
  } else {
    *fy += ft;
    *tq += r * ft;
  }
}
static inline void dl_law_wall_add(int wall, double fn, double ft, double r, double *fx, double *fy,
                                   double *tq, const int fric) {
  dl_law_wall_add_normal(wall, fn, fx, fy);
  if (fric) dl_law_wall_add_tangential(wall, ft, r, fx, fy, tq);
}

/* The energy budget of one contact (docs/analysis.md, "The energy budget"; observe.c):
 * stiffness k = 2 k_n r_eff / R = kn2R r_eff, k̇ = kn2R r0_eff ds/dt, the growth of the
 * rest overlap ġ = (r0_i + r0_j) ds/dt (a wall: r0_i ds/dt), the overlap rate
 * δ̇ = −(v_j − v_i)·n + ġ. Then d(½ k δ²)/dt = ½ k̇ δ² + k δ δ̇, and the power of the
 * normal force on the grains, −F_n (δ̇ − ġ), splits into −d(½ k δ²)/dt, the drive and
 * the damping: */
/* P_drive = F_n ġ + ½ k̇ δ²: the work rate of the dilation on the contact. */
static inline double dl_law_drive_power(double fn, double gdot, double kdot, double delta) {
  return fn * gdot + 0.5 * kdot * delta * delta;
}
/* P_drive,t = ½ k̇_t ζ_el²: the work rate of the dilation on a tangential spring whose
 * stiffness k_t changes with it (contact.kt_scaling = "reff": k̇_t = kt2R r0_eff ds/dt,
 * dl_law_tangential_stiffness_rate), the tangential twin of ½ k̇ δ². ζ_el = F_t / k_t is
 * the spring's elastic part, the one whose energy F_t² / (2 k_t) the budget counts
 * (dl_law_tangential_energy): ζ itself below the cap, μ F_n / k_t at it (under "never"
 * the part of ζ beyond the cap holds no energy). With U_t = F_t² / (2 k_t) the power of the
 * tangential force on the grains is F_t v_t = −dU_t/dt + P_drive,t − (friction
 * dissipation). Zero under "constant" (k̇_t = 0) or without a spring (k_t = 0). */
static inline double dl_law_tangential_drive_power(double ktdot, double kt, double ft) {
  if (!(kt > 0.0)) return 0.0;
  const double zel = ft / kt;
  return 0.5 * ktdot * zel * zel;
}
/* D_damp = (F_n − k δ) δ̇: the dissipation rate of the normal force's non-elastic part
 * (the damping term, and what the clamp takes away). */
static inline double dl_law_damping_rate(double fn, double k, double delta, double ddelta) {
  return (fn - k * delta) * ddelta;
}
/* ½ k δ²: the elastic energy of the normal spring. */
static inline double dl_law_normal_energy(double k, double delta) { return 0.5 * k * delta * delta; }
/* F_t² / (2 k_t): the energy a tangential spring gives back when its force is released
 * (= ½ k_t ζ² below the cap; under "never" the part of ζ beyond the cap holds none). */
static inline double dl_law_tangential_energy(double kt, double ft) {
  return kt > 0.0 ? ft * ft / (2.0 * kt) : 0.0;
}

#endif
