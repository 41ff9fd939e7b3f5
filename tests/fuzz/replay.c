/* replay.c — a main() for the fuzz targets without libFuzzer: runs every file of the
 * folders (or files) given on the command line through LLVMFuzzerTestOneInput once.
 * ctest uses it to replay the seed corpora and the crash reproducers in tests/fuzz/
 * (tests/hard.cmake); under the sanitizer build this is a regression test of every
 * crash the fuzzer found. Exit status 0 when every input ran (a crash aborts). */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int run_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "replay: cannot open %s\n", path);
    return -1;
  }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  uint8_t *buf = malloc((size_t)(n > 0 ? n : 1));
  size_t got = buf && n > 0 ? fread(buf, 1, (size_t)n, f) : 0;
  fclose(f);
  if (!buf || (long)got != n) {
    free(buf);
    fprintf(stderr, "replay: cannot read %s\n", path);
    return -1;
  }
  LLVMFuzzerTestOneInput(buf, (size_t)n);
  free(buf);
  return 0;
}

static int cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

int main(int argc, char **argv) {
  long ran = 0, bad = 0;
  for (int a = 1; a < argc; a++) {
    struct stat st;
    if (stat(argv[a], &st) != 0) {
      fprintf(stderr, "replay: %s: no such file or folder\n", argv[a]);
      bad++;
      continue;
    }
    if (!S_ISDIR(st.st_mode)) {
      bad += run_file(argv[a]) != 0;
      ran++;
      continue;
    }
    DIR *d = opendir(argv[a]);
    if (!d) {
      bad++;
      continue;
    }
    char **names = NULL;
    size_t nn = 0;
    for (struct dirent *e; (e = readdir(d));) {
      if (e->d_name[0] == '.') continue;
      char **t = realloc(names, (nn + 1) * sizeof *names);
      if (!t) break;
      names = t;
      size_t L = strlen(argv[a]) + strlen(e->d_name) + 2;
      names[nn] = malloc(L);
      snprintf(names[nn], L, "%s/%s", argv[a], e->d_name);
      nn++;
    }
    closedir(d);
    qsort(names, nn, sizeof *names, cmp);
    for (size_t k = 0; k < nn; k++) {
      struct stat fs;
      if (stat(names[k], &fs) == 0 && S_ISREG(fs.st_mode)) {
        bad += run_file(names[k]) != 0;
        ran++;
      }
      free(names[k]);
    }
    free(names);
  }
  printf("replay: %ld inputs, %ld unreadable\n", ran, bad);
  return bad != 0 || ran == 0;
}
