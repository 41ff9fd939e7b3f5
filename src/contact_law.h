/* contact_law.h — the contact force laws as pure inline kernels (DESIGN.md §1), the one
 * place the law is written: the pair pass and the wall pass (force.c), the energies and
 * the stress profile (observe.c) and the unit tests (tests/test_law.c) all call these.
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
 * capped; the two agree until a contact first reaches the cap.
 *
 * These functions hold no state. The flags `damping` and `clamp` are compile-time
 * constants at the hot call sites, so the compiler removes the terms an effect-free scene
 * does not use (observe.c passes them at run time: it is not in the step loop). Every
 * operation here is a correctly rounded IEEE operation or a select, written in a fixed
 * order; with -ffp-contract=off (tests/no_fma.sh) an inlined call gives the same bits on
 * every instruction-set path and in the vectorised pair pass. */
#ifndef DILATO_CONTACT_LAW_H
#define DILATO_CONTACT_LAW_H

#include <math.h>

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
  double f = kn2R * reff * delta;
  if (damping) f += etaR2 * ddelta / reff;
  return dl_law_clamp(f, clamp);
}
static inline double dl_law_normal_inv(double kn2R, double etaR2, double reff, double ireff,
                                       double delta, double ddelta, const int damping,
                                       const int clamp) {
  double f = kn2R * reff * delta;
  if (damping) f += etaR2 * ddelta * ireff;
  return dl_law_clamp(f, clamp);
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
