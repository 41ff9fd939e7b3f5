/* dilation.h — deterministic cos/sin of 2πk/S and the dilation factor (dilation.c). */
#ifndef DILATO_DILATION_H
#define DILATO_DILATION_H
#include <stdint.h>

/* cos(2πk/S), sin(2πk/S) from exact integer reduction; same bits on every machine. */
void dl_cossin_2pi_frac(int64_t k, int64_t S, double *cosv, double *sinv);
/* s = 1 + ΔT (1 − cos 2πk/S)/2 and ds/dt at step k of a cycle of S steps of size dt. */
void dl_dilation_factor(int64_t k, int64_t S, double amplitude, double dt, double *s,
                        double *sdot);
#endif
