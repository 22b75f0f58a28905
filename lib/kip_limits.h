/* kip_limits: the torque limits S_i^lo(X) <= u_i <= S_i^hi(X)
 * (docs/model.md §5.3, the thesis's Figure 8 after Samras) and the joint
 * stops (§5.4), read from a limits file (docs/formats.md §6.4).
 *
 * Each bound is a polynomial in one joint angle (shoulder: theta, hip: psi),
 * then sign-clipped (an upper bound is never negative, a lower bound never
 * positive) and optionally capped.  The coefficients in the thesis's Figure
 * 8 are lost; data/limits.ini holds the reconstruction of docs/model.md
 * §5.3. */
#ifndef KIP_LIMITS_H
#define KIP_LIMITS_H

#include "kip_model.h"

enum { KIP_LIMIT_MAXDEG = 6 };

typedef struct kip_bound {
  double coef[KIP_LIMIT_MAXDEG + 1]; /* N m, N m/rad, ... ascending powers */
  int ncoef;
  double cap; /* |bound| never exceeds cap (N m); INFINITY for none */
} kip_bound;

typedef struct kip_limits {
  kip_bound hi[KIP_NU], lo[KIP_NU]; /* [0] shoulder (theta), [1] hip (psi) */
  kip_stops stops;
} kip_limits;

int kip_limits_read(const char *path, kip_limits *lim);

/* Bounds at state X and their derivatives with respect to the state (only
 * the theta entry of the shoulder rows and the psi entry of the hip rows
 * are non-zero).  Any output pointer may be NULL. */
void kip_limits_eval(const kip_limits *lim, const double X[KIP_NX],
                     double lo[KIP_NU], double hi[KIP_NU],
                     double dlo[KIP_NU][KIP_NX], double dhi[KIP_NU][KIP_NX]);

/* The bound value and its derivative at joint angle x. */
double kip_bound_eval(const kip_bound *b, int is_upper, double x,
                      double *dbdx);

/* The state index of the angle each control's limits depend on. */
static inline int kip_limit_angle_index(int i) {
  return i == 0 ? KIP_THETA : KIP_PSI;
}

#endif
