/* Link parameters for tests that must not depend on the anthropometry code:
 * the hand cross-check of docs/model.md §9.5, converted to SI. */
#ifndef KIP_TESTMODEL_H
#define KIP_TESTMODEL_H

#include "kip_model.h"
#include "kip_units.h"

static inline kip_links kip_test_links(void) {
  kip_links L = {
      .l1 = 2.1 * KIP_FT, .l2 = 1.73 * KIP_FT,
      .r1 = 1.1 * KIP_FT, .r2 = 0.57 * KIP_FT, .r3 = 1.2 * KIP_FT,
      .m1 = 0.53 * KIP_SLUG, .m2 = 2.59 * KIP_SLUG, .m3 = 1.55 * KIP_SLUG,
      .I1 = 0.24 * KIP_SLUGFT2, .I2 = 1.3 * KIP_SLUGFT2,
      .I3 = 1.3 * KIP_SLUGFT2, .IB = 0.0015, .g = KIP_G,
  };
  return L;
}

static inline kip_model kip_test_model(int use_stops) {
  kip_model m = {0};
  kip_links L = kip_test_links();
  kip_consts_from_links(&L, &m.c);
  m.use_stops = use_stops;
  m.stops = (kip_stops){1000 * KIP_FTLB, -0.5, 1e30, -0.6, 2.1};
  return m;
}

/* Deterministic pseudo-random numbers in [lo, hi) (tests must repeat). */
static inline double kip_test_rand(unsigned long *state, double lo,
                                   double hi) {
  *state = *state * 6364136223846793005UL + 1442695040888963407UL;
  return lo + (hi - lo) * (double)(*state >> 11) / 9007199254740992.0;
}

#endif
