/* Replays every input kept for the fuzz targets (tests/fuzz/regress/<target>/,
 * the crashers `make fuzz` found, and tests/fuzz/corpus/<target>/, the
 * hand-made seeds) through the same target functions, in the normal build:
 * a fixed bug stays fixed in every `make check`, with and without
 * SANITIZE=1.  A broken promise aborts (one line names the input); a
 * sanitizer report fails the binary. */
#include "fuzz/fuzz.h"

#include "fuzz/fuzz_bc.c"
#include "fuzz/fuzz_ini.c"
#include "fuzz/fuzz_json.c"
#include "fuzz/fuzz_limits.c"
#include "fuzz/fuzz_model.c"
#include "fuzz/fuzz_program.c"
#include "fuzz/fuzz_scene.c"
#include "fuzz/fuzz_sto.c"
#include "fuzz/fuzz_subject.c"
#include "fuzz/fuzz_take.c"

#include <dirent.h>
#include <sys/stat.h>

static const struct {
  const char *name;
  int (*fn)(const uint8_t *, size_t);
} targets[] = {
    {"bc", kip_fuzz_bc},           {"ini", kip_fuzz_ini},
    {"json", kip_fuzz_json},       {"limits", kip_fuzz_limits},
    {"model", kip_fuzz_model},     {"program", kip_fuzz_program},
    {"scene", kip_fuzz_scene},     {"sto", kip_fuzz_sto},
    {"subject", kip_fuzz_subject}, {"take", kip_fuzz_take},
};

static int cmp_names(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every regular file in dir through fn, in name order; the number replayed,
 * or -1 when a file cannot be read. */
static int replay_dir(const char *dir, int (*fn)(const uint8_t *, size_t)) {
  DIR *d = opendir(dir);
  if (!d)
    return 0; /* a target may have no kept inputs yet */
  char *names[4096];
  int n = 0, done = 0;
  struct dirent *e;
  while ((e = readdir(d)) && n < 4096)
    if (e->d_name[0] != '.')
      names[n++] = strdup(e->d_name);
  closedir(d);
  qsort(names, (size_t)n, sizeof names[0], cmp_names);
  for (int i = 0; i < n; i++) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, names[i]);
    free(names[i]);
    struct stat sb;
    if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
      continue;
    FILE *fp = fopen(path, "rb");
    uint8_t *buf = malloc((size_t)sb.st_size + 1);
    size_t got = fp && buf ? fread(buf, 1, (size_t)sb.st_size, fp) : 0;
    if (fp)
      fclose(fp);
    if (!buf || got != (size_t)sb.st_size) {
      printf("FAIL fuzz_regress: cannot read %s\n", path);
      free(buf);
      done = -1;
      continue;
    }
    kip_fuzz_input = path;
    fn(buf, got);
    free(buf);
    if (done >= 0)
      done++;
  }
  return done;
}

int main(void) {
  int failed = 0;
  for (size_t k = 0; k < sizeof targets / sizeof targets[0]; k++) {
    char dir[512];
    int total = 0, bad = 0;
    static const char *const kinds[] = {"regress", "corpus"};
    for (int j = 0; j < 2; j++) {
      snprintf(dir, sizeof dir, "%s/tests/fuzz/%s/%s", kip_fuzz_top(), kinds[j],
               targets[k].name);
      int n = replay_dir(dir, targets[k].fn);
      if (n < 0)
        bad = 1;
      else
        total += n;
    }
    if (bad)
      failed = 1;
    else if (total == 0)
      printf(
          "FAIL fuzz_regress_%s: no inputs in tests/fuzz/{regress,corpus}/%s\n",
          targets[k].name, targets[k].name);
    else
      printf("PASS fuzz_regress_%s (%d inputs)\n", targets[k].name, total);
    failed |= total == 0;
  }
  return failed;
}
