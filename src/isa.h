/* isa.h — run-time choice of the vector instruction set of the hot kernels.
 *
 * The default build is portable x86-64 (SSE2). The kernels that carry a step's time —
 * the wall and pair passes (force.c) and the kick-drift sweep (integrator.c) — are compiled
 * three times from the same source, for the baseline, for AVX2 and for AVX-512 (with
 * 256-bit vectors preferred, as -mprefer-vector-width=256 did for -march=native), and
 * dl__isa_detect picks the widest one the CPU has once, at set-up. Every path gives the
 * same bits: IEEE-754 makes +, −, ×, ÷ and √ correctly rounded lane by lane, and
 * -ffp-contract=off keeps the compiler from fusing a multiply-add (tests/no_fma.sh
 * checks the machine code of every path). The environment variable DILATO_ISA
 * (x86-64, avx2, avx512) chooses a lower path, for tests; a path the CPU lacks is never
 * chosen. A -DDILATO_NATIVE=ON build compiles everything for the build machine and has
 * one path, "native". */
#ifndef DILATO_ISA_H
#define DILATO_ISA_H

enum { DL_ISA_BASE = 0, DL_ISA_AVX2 = 1, DL_ISA_AVX512 = 2, DL_NISA = 3 };

#if defined(__x86_64__) && !defined(DILATO_NATIVE) && (defined(__GNUC__) || defined(__clang__))
#define DL_ISA_DISPATCH 1
/* FMA is left out of the AVX2 path on purpose (it is not needed for the bits, which
 * -ffp-contract=off already protects, but no instruction of the path can then be one). */
#define DL_TARGET_AVX2 __attribute__((target("avx2")))
#define DL_TARGET_AVX512                                                                   \
  __attribute__((target("avx512f,avx512vl,avx512dq,avx512bw,avx512cd,avx2,"                \
                        "prefer-vector-width=256")))
#else
#define DL_ISA_DISPATCH 0
#define DL_TARGET_AVX2
#define DL_TARGET_AVX512
#endif

/* The path to run: the widest the CPU supports, or DILATO_ISA's if that is lower. */
int dl__isa_detect(void);
/* "x86-64", "avx2", "avx512" (or "native" for a -DDILATO_NATIVE=ON build). */
const char *dl__isa_name(int isa);

#endif
