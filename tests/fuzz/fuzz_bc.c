/* Fuzz target: boundary-condition files (Table 1, data/table1.ini), read by
 * kip-optimize's ocp_kipup (optimize/problem/ocp.c) beside the shipped model and
 * limits. */
#include "fuzz.h"

#include "../../optimize/problem/ocp.h"

#include <math.h>

KIP_FUZZ_TARGET(bc) {
  const char *path = kip_fuzz_file("bc.ini", data, size);
  char model[512], limits[512];
  snprintf(model, sizeof model, "%s/data/subject.ini", kip_fuzz_top());
  snprintf(limits, sizeof limits, "%s/data/limits.ini", kip_fuzz_top());
  ocp p;
  int st = ocp_kipup(&p, model, limits, path);
  if (st) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  for (int i = 0; i < p.nx; i++)
    kip_fuzz_require(isfinite(p.x0[i]) && isfinite(p.xf[i]), "finite states");
  return 0;
}
