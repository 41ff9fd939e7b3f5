/* isa.c — which compiled path of the hot kernels this CPU runs (see isa.h). */
#include "isa.h"

#include <stdlib.h>
#include <string.h>

#include "dilato/dilato.h"

const char *dl__isa_name(int isa) {
#if DL_ISA_DISPATCH
  static const char *const names[DL_NISA] = {"x86-64", "avx2", "avx512"};
  return isa >= 0 && isa < DL_NISA ? names[isa] : "?";
#else
  (void)isa;
  return "native";
#endif
}

int dl__isa_detect(void) {
#if DL_ISA_DISPATCH
  __builtin_cpu_init();
  int best = DL_ISA_BASE;
  if (__builtin_cpu_supports("avx2")) best = DL_ISA_AVX2;
  if (best == DL_ISA_AVX2 && __builtin_cpu_supports("avx512f") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512cd"))
    best = DL_ISA_AVX512;
  const char *want = getenv("DILATO_ISA");
  if (want && *want) {
    for (int k = 0; k < best; k++)
      if (!strcmp(want, dl__isa_name(k)) || (k == DL_ISA_BASE && !strcmp(want, "sse2")))
        return k;
  }
  return best;
#else
  return DL_ISA_BASE;
#endif
}

const char *dl_kernel_isa(void) { return dl__isa_name(dl__isa_detect()); }
