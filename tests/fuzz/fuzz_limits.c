/* Fuzz target: limits files (lib/kip_limits.c). */
#include "fuzz.h"

#include "kip_limits.h"

#include <math.h>

KIP_FUZZ_TARGET(limits) {
  const char *path = kip_fuzz_file("limits.ini", data, size);
  kip_limits lim;
  int st = kip_limits_read(path, &lim);
  if (st) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  /* The reader checks the bounds over the joint range; the optimizers rely
   * on them being numbers there, in order. */
  for (double x = -3; x <= 3; x += 0.5) {
    double X[KIP_NX] = {0, 0, x, 0, x, 0}, lo[KIP_NU], hi[KIP_NU];
    kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
    for (int i = 0; i < KIP_NU; i++)
      kip_fuzz_require(!isnan(lo[i]) && !isnan(hi[i]) && lo[i] <= 0 &&
                           hi[i] >= 0,
                       "bounds are numbers with the right signs");
  }
  kip_fuzz_require(lim.stops.K >= 0 &&
                       lim.stops.theta_lo < lim.stops.theta_hi &&
                       lim.stops.psi_lo < lim.stops.psi_hi,
                   "stops in order");
  return 0;
}
