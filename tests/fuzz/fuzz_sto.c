/* Fuzz target: the strict .sto reader (lib/kip_sto.c), from memory. */
#include "fuzz.h"

#include "kip_sto.h"

#include <math.h>

KIP_FUZZ_TARGET(sto) {
  const char *name = "fuzz.sto";
  FILE *fp = kip_fuzz_stream(data, size);
  kip_sto s;
  int st = kip_sto_read_stream(fp, name, &s);
  fclose(fp);
  if (st) {
    kip_fuzz_refusal(st, name);
    kip_fuzz_require(!s.data && !s.colnames && !s.name, "refusal frees all");
    return 0;
  }
  /* What README.md promises of an accepted series. */
  kip_fuzz_require(s.ncols >= 1 && strcmp(s.colnames[0], "time") == 0,
                   "first column is time");
  for (size_t j = 0; j < s.ncols; j++)
    kip_fuzz_require(kip_sto_col(&s, s.colnames[j]) == (int)j,
                     "column names are unique");
  for (size_t i = 0; i < s.nrows; i++) {
    kip_fuzz_require(isfinite(kip_sto_at(&s, i, 0)), "finite time");
    kip_fuzz_require(i == 0 || kip_sto_at(&s, i, 0) > kip_sto_at(&s, i - 1, 0),
                     "increasing time");
    for (size_t j = 1; j < s.ncols; j++)
      kip_fuzz_require(!isinf(kip_sto_at(&s, i, j)), "no infinite cell");
  }
  for (size_t k = 0; k < s.nmeta; k++)
    kip_fuzz_require(kip_sto_meta(&s, s.meta_keys[k]) != NULL, "meta lookup");
  kip_sto_free(&s);
  return 0;
}
