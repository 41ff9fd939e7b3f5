/* dilation.c — the thermal-cycling factor s(θ) and its rate, computed deterministically.
 *
 * docs/model.md §3: r_i(t) = r_i0 · s,  s = 1 + ΔT (1 − cos 2πθ) / 2,  θ = (k mod S) / S.
 * The cosine is evaluated here with exact integer octant reduction and fixed Taylor
 * polynomials (only + and ×, evaluated in a fixed order under -ffp-contract=off), so the
 * radii are the same bits on every machine and libm version: libm's cos may differ in
 * the last bit between versions and between its FMA and non-FMA code paths. The error
 * against the exact cosine is below 2 ulp (tests/test_dilation.c checks it). */
#include <stdint.h>

#include "dilation.h"

/* cos and sin of a in [0, π/4] by Taylor series to order 22/23 (error < 1e-18). */
static void dl__cossin_small(double a, double *c, double *s) {
  const double a2 = a * a;
  /* Horner: cos = 1 - a²/2! + a⁴/4! - ... ; sin = a (1 - a²/3! + ...) */
  double cc = -1.0 / 1124000727777607680000.0; /* -1/22! */
  cc = cc * a2 + 1.0 / 2432902008176640000.0;  /* 1/20! */
  cc = cc * a2 - 1.0 / 6402373705728000.0;     /* 1/18! */
  cc = cc * a2 + 1.0 / 20922789888000.0;       /* 1/16! */
  cc = cc * a2 - 1.0 / 87178291200.0;          /* 1/14! */
  cc = cc * a2 + 1.0 / 479001600.0;            /* 1/12! */
  cc = cc * a2 - 1.0 / 3628800.0;              /* 1/10! */
  cc = cc * a2 + 1.0 / 40320.0;                /* 1/8!  */
  cc = cc * a2 - 1.0 / 720.0;                  /* 1/6!  */
  cc = cc * a2 + 1.0 / 24.0;                   /* 1/4!  */
  cc = cc * a2 - 0.5;                          /* 1/2!  */
  cc = cc * a2 + 1.0;
  double ss = -1.0 / 25852016738884976640000.0; /* -1/23! */
  ss = ss * a2 + 1.0 / 51090942171709440000.0;  /* 1/21! */
  ss = ss * a2 - 1.0 / 121645100408832000.0;    /* 1/19! */
  ss = ss * a2 + 1.0 / 355687428096000.0;       /* 1/17! */
  ss = ss * a2 - 1.0 / 1307674368000.0;         /* 1/15! */
  ss = ss * a2 + 1.0 / 6227020800.0;            /* 1/13! */
  ss = ss * a2 - 1.0 / 39916800.0;              /* 1/11! */
  ss = ss * a2 + 1.0 / 362880.0;                /* 1/9!  */
  ss = ss * a2 - 1.0 / 5040.0;                  /* 1/7!  */
  ss = ss * a2 + 1.0 / 120.0;                   /* 1/5!  */
  ss = ss * a2 - 1.0 / 6.0;                     /* 1/3!  */
  ss = ss * a2 + 1.0;
  *c = cc;
  *s = ss * a;
}

void dl_cossin_2pi_frac(int64_t k, int64_t S, double *cosv, double *sinv) {
  k %= S;
  if (k < 0) k += S;
  /* 8k = o·S + rem, 0 <= rem < S: angle = (π/4)(o + rem/S) */
  const int64_t e = 8 * k;
  int o = (int)(e / S);
  int64_t rem = e - (int64_t)o * S;
  const double quarter_pi = 0.78539816339744830961566084581988;
  double c, s;
  if (o & 1) {
    /* odd octant: use the complement angle so the argument stays in [0, π/4] */
    dl__cossin_small(quarter_pi * ((double)(S - rem) / (double)S), &s, &c);
  } else {
    dl__cossin_small(quarter_pi * ((double)rem / (double)S), &c, &s);
  }
  /* now (c, s) = cos/sin of the angle measured from the start of octant pair o/2 */
  double rc, rs;
  switch (o >> 1) {
    case 0: rc = c; rs = s; break;
    case 1: rc = -s; rs = c; break;
    case 2: rc = -c; rs = -s; break;
    default: rc = s; rs = -c; break;
  }
  *cosv = rc;
  *sinv = rs;
}

void dl_dilation_factor(int64_t k, int64_t S, double amplitude, double dt, double *s,
                        double *sdot) {
  double c, sn;
  dl_cossin_2pi_frac(k, S, &c, &sn);
  *s = 1.0 + amplitude * (1.0 - c) / 2.0;
  /* ds/dt = ΔT · π · sin(2πθ) / (S dt) */
  const double pi = 3.14159265358979323846264338327950;
  *sdot = amplitude * pi * sn / ((double)S * dt);
}
