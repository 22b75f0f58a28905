/* Fuzz target: the INI reader (lib/kip_ini.c: inih under kipup's layer)
 * and its typed getters, from memory.  Every file format of kipup's small
 * inputs goes through it.  Besides the getters' promises, an accepted file
 * shows none of inih's own habits: no comment or outer blank left in a
 * value, no ':' in a name, and every entry on its own line, in order, within
 * the input (a split long line or a continued value would break these). */
#include "fuzz.h"

#include "kip_ini.h"

#include <ctype.h>
#include <math.h>

KIP_FUZZ_TARGET(ini) {
  const char *name = "fuzz.ini";
  FILE *fp = kip_fuzz_stream(data, size);
  kip_ini ini;
  int st = kip_ini_read_stream(fp, name, &ini);
  fclose(fp);
  if (st) {
    kip_fuzz_refusal(st, name);
    kip_fuzz_require(ini.n == 0 && !ini.e, "refusal frees all");
    return 0;
  }
  int lines = 1;
  for (size_t k = 0; k < size; k++)
    lines += data[k] == '\n';
  for (size_t i = 0; i < ini.n; i++) {
    const kip_ini_entry *e = &ini.e[i];
    kip_fuzz_require(*e->key && *e->value, "keys and values are not empty");
    /* A section name may hold ':' and '.'; the key's last part is the
     * name inih split at '='. */
    const char *dot = strrchr(e->key, '.');
    kip_fuzz_require(!strpbrk(e->value, "#;") &&
                         !strchr(dot ? dot + 1 : e->key, ':'),
                     "no comment in a value, no ':' in a name");
    kip_fuzz_require(
        !isspace((unsigned char)e->value[0]) &&
            !isspace((unsigned char)e->value[strlen(e->value) - 1]),
        "values are trimmed");
    kip_fuzz_require(e->line >= 1 && e->line <= lines &&
                         (i == 0 || e->line > ini.e[i - 1].line),
                     "one entry per line, in order, inside the input");
    kip_fuzz_require(kip_ini_find(&ini, e->key) == e, "keys are unique");
    double x = NAN, list[8];
    size_t n = 8;
    if ((st = kip_ini_double(&ini, e->key, &x)))
      kip_fuzz_refusal(st, name);
    else
      kip_fuzz_require(isfinite(x), "a number is finite");
    if ((st = kip_ini_doubles(&ini, e->key, list, &n)))
      kip_fuzz_refusal(st, name);
    kip_fuzz_require(n <= 8, "a list stays in its capacity");
    for (size_t k = 0; !st && k < n; k++)
      kip_fuzz_require(isfinite(list[k]), "list numbers are finite");
  }
  kip_fuzz_require(kip_ini_check_unused(&ini) == KIP_OK, "all keys used");
  /* Keys are never empty, so "" is never found. */
  kip_fuzz_require(kip_ini_find(&ini, "") == NULL, "absent key");
  kip_ini_free(&ini);
  return 0;
}
