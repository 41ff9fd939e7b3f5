/* contact_law.h — the contact force laws as pure inline kernels (DESIGN.md §1).
 *
 * Normal force of Schäfer, Dippel & Wolf (J. Phys. I France 6, 1996) as used by
 * Percier, Divoux & Taberlet:
 *     F_n = 2 k_n (r_eff / R) δ + η (R / (2 r_eff)) dδ/dt,   r_eff = r_i r_j / (r_i + r_j)
 * with R the mean radius; a wall is a body of infinite radius (r_eff = r_i).
 * Tangential force of Cundall & Strack (Géotechnique 29, 1979), scalar in 2D:
 *     ζ ← ζ + v_t dt,   F_t = −sgn(ζ) min(k_t |ζ|, μ max(F_n, 0)),
 * and when the Coulomb cap is reached ζ is cut back to μ F_n / k_t (sign kept).
 *
 * These functions hold no state and are unit-tested alone (tests/test_law.c). The
 * flags `damping` and `clamp` are compile-time constants at every call site, so the
 * compiler removes the terms an effect-free scene does not use. */
#ifndef DILATO_CONTACT_LAW_H
#define DILATO_CONTACT_LAW_H

#include <math.h>

/* Precomputed coefficients: kn2R = 2 k_n / R, etaR2 = η R / 2. */
static inline double dl_law_normal(double kn2R, double etaR2, double reff, double delta,
                                   double ddelta, const int damping, const int clamp) {
  double f = kn2R * reff * delta;
  if (damping) f += etaR2 * ddelta / reff;
  if (clamp && f < 0.0) f = 0.0;
  return f;
}

/* Advance the tangential spring by v_t dt, apply the Coulomb cap, and return the
 * tangential force (along the tangent whose relative velocity is v_t; the force on the
 * body whose contact point moves with +v_t is returned). */
static inline double dl_law_tangential(double kt, double mu, double fn, double *zeta,
                                       double vt, double dt) {
  /* written with selects, not branches, so that the vectorised contact pass can use it;
   * when the cap is not reached copysign(|z|, z) == z, so ζ is unchanged bit for bit */
  const double z = *zeta + vt * dt;
  const double cap = fn > 0.0 ? mu * fn : 0.0;
  const double az = fabs(z), f = kt * az;
  const int slide = f > cap;
  const double zc = slide ? cap / kt : az;
  const double fm = slide ? cap : f;
  const double zs = copysign(zc, z);
  const double ft = -copysign(fm, z);
  *zeta = zs;
  return ft;
}

#endif
