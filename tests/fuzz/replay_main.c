/* SPDX-License-Identifier: Apache-2.0 */
/* replay_main.c — runs a libFuzzer target over files without libFuzzer, for
 * the CTest replay of the seed corpora and the regression inputs (each crash
 * the fuzzers ever found is kept as a file in regressions/<target>/).
 * Usage: <replay> FILE_OR_DIR...   Fails if no input was found. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int replay_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "replay: cannot open %s\n", path);
    return -1;
  }
  size_t cap = 4096, n = 0;
  uint8_t *buf = (uint8_t *)malloc(cap);
  for (;;) {
    if (!buf) {
      fclose(f);
      return -1;
    }
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap) break;
    uint8_t *bigger = (uint8_t *)realloc(buf, cap *= 2);
    if (!bigger) free(buf);
    buf = bigger;
  }
  fclose(f);
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 1;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static int replay_path(const char *path) {
  struct stat st;
  if (stat(path, &st) != 0) return 0; /* an absent folder holds no inputs */
  if (!S_ISDIR(st.st_mode)) return replay_file(path);
  DIR *dir = opendir(path);
  if (!dir) return -1;
  char **names = NULL;
  size_t count = 0, cap = 0;
  for (struct dirent *e; (e = readdir(dir)) != NULL;) {
    if (e->d_name[0] == '.') continue;
    if (count == cap) {
      cap = cap ? 2 * cap : 64;
      char **more = (char **)realloc(names, cap * sizeof *names);
      if (!more) break;
      names = more;
    }
    names[count++] = strdup(e->d_name);
  }
  closedir(dir);
  if (count) qsort(names, count, sizeof *names, by_name);
  int total = 0;
  for (size_t i = 0; i < count; ++i) {
    char full[4096];
    snprintf(full, sizeof full, "%s/%s", path, names[i]);
    const int r = replay_path(full);
    if (r < 0) total = -1000000;
    total += r;
    free(names[i]);
  }
  free(names);
  return total;
}

int main(int argc, char **argv) {
  int total = 0;
  for (int i = 1; i < argc; ++i) {
    const int r = replay_path(argv[i]);
    if (r < 0) return 1;
    total += r;
  }
  printf("replayed %d inputs without a failed invariant\n", total);
  return total > 0 ? 0 : 1;
}
