/* Fuzz target: subject files (lib/kip_subject.c) through Hanavan's solids
 * to the links (kip_subject_load), the way `kip-ingest subject` uses them. */
#include "fuzz.h"

#include "kip_links_io.h"
#include "kip_subject.h"

#include <math.h>

KIP_FUZZ_TARGET(subject) {
  const char *path = kip_fuzz_file("subject.ini", data, size);
  kip_subject s;
  kip_hanavan h;
  kip_links L;
  int st;
  if ((st = kip_subject_load(path, &s, &h, &L)) ||
      (st = kip_links_check(&L, path))) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  for (int k = 0; k < h.nseg; k++)
    kip_fuzz_require(h.seg[k].mass > 0 && isfinite(h.seg[k].mass) &&
                         h.seg[k].I_trans >= 0 && h.seg[k].I_long >= 0,
                     "segments have positive mass and inertia");
  double z;
  kip_fuzz_require(kip_hanavan_standing_cg(&s, &h, &z, NULL) != KIP_OK ||
                       isfinite(z),
                   "finite standing CG");
  return 0;
}
