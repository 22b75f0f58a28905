/* Fuzz target: model files (lib/kip_links_io.c), which may also be subject
 * files: what every stage's --model reads. */
#include "fuzz.h"

#include "kip_links_io.h"

KIP_FUZZ_TARGET(model) {
  const char *path = kip_fuzz_file("model.ini", data, size);
  kip_links L;
  int st = kip_links_load(path, &L);
  if (st) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  kip_fuzz_require(kip_links_check(&L, path) == KIP_OK,
                   "an accepted model passes the check");
  kip_consts c;
  kip_consts_from_links(&L, &c);
  return 0;
}
