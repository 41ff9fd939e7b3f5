/* dl_test.h — the tiny assertion layer shared by every C test.
 *
 * A test program calls DL_CHECK* as often as it likes; each failure prints file, line
 * and the values, and the program's exit status is the number of failures (capped).
 * DL_TEST_MAIN_END prints "N passed, N failed" so the runner's log says what ran. */
#ifndef DL_TEST_H
#define DL_TEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int dl_test_pass = 0, dl_test_fail = 0;

#define DL_CHECK(cond)                                                              \
  do {                                                                              \
    if (cond) {                                                                     \
      dl_test_pass++;                                                               \
    } else {                                                                        \
      dl_test_fail++;                                                               \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);      \
    }                                                                               \
  } while (0)

#define DL_CHECK_MSG(cond, ...)                                                     \
  do {                                                                              \
    if (cond) {                                                                     \
      dl_test_pass++;                                                               \
    } else {                                                                        \
      dl_test_fail++;                                                               \
      fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);      \
      fprintf(stderr, __VA_ARGS__);                                                 \
      fputc('\n', stderr);                                                          \
    }                                                                               \
  } while (0)

/* |a - b| <= tol (absolute). */
#define DL_CHECK_NEAR(a, b, tol)                                                    \
  do {                                                                              \
    double dl__a = (a), dl__b = (b), dl__t = (tol);                                 \
    if (fabs(dl__a - dl__b) <= dl__t) {                                             \
      dl_test_pass++;                                                               \
    } else {                                                                        \
      dl_test_fail++;                                                               \
      fprintf(stderr, "%s:%d: %s = %.16e, %s = %.16e, |diff| = %.3e > %.3e\n",      \
              __FILE__, __LINE__, #a, dl__a, #b, dl__b, fabs(dl__a - dl__b), dl__t); \
    }                                                                               \
  } while (0)

/* |a - b| <= rel * |b|. */
#define DL_CHECK_REL(a, b, rel) DL_CHECK_NEAR(a, b, (rel) * fabs((double)(b)))

#define DL_CHECK_STR_CONTAINS(hay, needle)                                          \
  DL_CHECK_MSG(strstr((hay), (needle)) != NULL, "\"%s\" does not contain \"%s\"",   \
               (hay), (needle))

#define DL_TEST_MAIN_END()                                                          \
  do {                                                                              \
    printf("%d passed, %d failed\n", dl_test_pass, dl_test_fail);                  \
    return dl_test_fail > 100 ? 100 : dl_test_fail;                                 \
  } while (0)

#endif
