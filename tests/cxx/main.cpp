// main.cpp — a C++ program on dilato's public C API (test cxx_headers): every public
// header is included from C++ and a function of each linked, so the headers must say
// extern "C" (without it the C++ names are mangled and the link fails).
#include <cstdio>
#include <cstring>
#include <string>

#include "dilato/analysis.h"
#include "dilato/checkpoint.h"
#include "dilato/dilato.h"
#include "dilato/run.h"
#include "dilato/scene.h"
#include "dilato/series.h"
#include "dilato/status.h"
#include "dilato/sweep.h"

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cxx_headers SCENE.cfg\n");
    return 2;
  }
  std::string v = dl_version();
  if (v != DILATO_VERSION) {
    std::fprintf(stderr, "FAIL: dl_version() = %s, DILATO_VERSION = %s\n", v.c_str(), DILATO_VERSION);
    return 1;
  }
  struct dl_error err = {};
  struct dl_series *s = nullptr;
  if (dl_series_open("no-such-series.h5", &s, &err) == DL_OK || !std::strstr(err.msg, "no-such-series.h5")) {
    std::fprintf(stderr, "FAIL: dl_series_open of a missing file: '%s'\n", err.msg);
    return 1;
  }
  struct dl_scene sc;
  if (dl_scene_load(argv[1], &sc, &err) != DL_OK) {
    std::fprintf(stderr, "FAIL: %s\n", err.msg);
    return 1;
  }
  std::printf("dilato %s from C++: %s loads, %ld grains, t_c = %.4g; a missing series: %s (%s)\n",
              v.c_str(), argv[1], sc.n_grains, dl_scene_collision_time(&sc), err.msg,
              dl_status_str(err.status));
  dl_scene_free(&sc);
  return 0;
}
