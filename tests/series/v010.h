/* v010.h — the contents of tests/series/v0.1.0.h5, a snapshot series written by the
 * dilato 0.1.0 writer (tests/series/make_v010.c, run once at commit de0f8f8 and never
 * regenerated): the reader of every later version must read it (test_series_compat).
 * Values are exact binary fractions, so the test compares them with ==. */
#ifndef DILATO_TEST_V010_H
#define DILATO_TEST_V010_H
#define V010_N 12
#define V010_FRAMES 3
#define V010_NSLICES 4
#define V010_SCENE "# a scene with UTF-8: ΔT = 2.5e-3, σ_yy\ngrains = { count = 12; };\n"
static inline double v010_radius(long i) { return 0.5 + 0.0625 * (double)(i % 3); }
static inline double v010_x(long f, long i) { return 0.5 + (double)(i % 4) + 0.125 * (double)f; }
static inline double v010_y(long f, long i) { return 0.5 + (double)(i / 4) - 0.0625 * (double)f; }
static inline double v010_v(long f, long i) { return 0.25 * (double)f - 0.5 * (double)i; }
static inline long v010_step(long f) { return 1000 * (f + 1); }
static inline double v010_phi(long f) { return 0.75 + 0.03125 * (double)f; }
static inline double v010_syy(long f, long k) { return 10.0 * (double)(V010_NSLICES - k) + (double)f; }
#endif
