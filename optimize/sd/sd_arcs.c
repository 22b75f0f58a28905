#include "sd_arcs.h"

static signed char arc_at(const sd_traj *T, int k, int i) {
  return T->arc[k * T->nu + i];
}

static int is_junction(const sd_traj *T, int k, int i) {
  signed char a = arc_at(T, k, i);
  return a != SD_FREE && ((k > 0 && arc_at(T, k - 1, i) != a) ||
                          (k < T->n && arc_at(T, k + 1, i) != a));
}

int sd_arcs_mask(const sd_traj *T, unsigned char *mask) {
  int count = 0;
  for (int k = 0; k <= T->n; k++)
    for (int i = 0; i < T->nu; i++) {
      int m = arc_at(T, k, i) == SD_FREE || is_junction(T, k, i);
      mask[k * T->nu + i] = (unsigned char)m;
      count += m;
    }
  return count;
}

/* Extend the free curve into the constrained run [k0, k1] of control i,
 * from the side where dir = +1 (from the left, node k0 - 1) or -1 (from
 * the right, node k1 + 1), as long as it stays inside the limit.  What is
 * extrapolated is the change du of the free curve, added to the limit
 * there: with du = 0 the nominal corner stays where it is (extrapolating
 * the values themselves would move corners by the grid's rounding even
 * for a zero step, and the step control could never succeed). */
static void extrapolate(const sd_traj *T, const double *du, int i, int k0,
                        int k1, int dir, signed char *rule, double *v) {
  int nu = T->nu, n = T->n;
  int e = dir > 0 ? k0 - 1 : k1 + 1; /* last node of the free curve */
  int e2 = e - dir;                  /* the one before it */
  if (e < 0 || e > n || arc_at(T, e, i) != SD_FREE)
    return;
  signed char a = arc_at(T, k0, i);
  double d0 = du[e * nu + i];
  double slope = e2 >= 0 && e2 <= n ? d0 - du[e2 * nu + i] : 0;
  for (int k = dir > 0 ? k0 : k1; k >= k0 && k <= k1; k += dir) {
    int q = k * nu + i;
    double d = d0 + slope * (double)(k - e) * dir;
    /* leaving from d = 0 on: the value lo + d is continuous in d */
    if (!(a == SD_LO ? d > 0 : d < 0))
      return;
    rule[q] = a == SD_LO ? SD_RULE_LO_OFF : SD_RULE_HI_OFF;
    v[q] = T->u[q] - (a == SD_LO ? T->lo[q] : T->hi[q]) + d;
  }
}

void sd_arcs_candidate(const sd_traj *T, const double *du, signed char *rule,
                       double *v) {
  int nu = T->nu, n = T->n;
  for (int k = 0; k <= n; k++)
    for (int i = 0; i < nu; i++) {
      int q = k * nu + i;
      signed char a = arc_at(T, k, i);
      if (a == SD_FREE) {
        rule[q] = SD_RULE_CLIP;
        v[q] = T->u[q] + du[q];
      } else {
        /* From the limit where it will be (smooth in du, sd_core.h), with
         * the nominal's offset from it (within the band) kept so that a
         * zero step reproduces the nominal; interior nodes of the arc get
         * no improvement and follow the limit. */
        rule[q] = a == SD_LO ? SD_RULE_LO_OFF : SD_RULE_HI_OFF;
        v[q] = T->u[q] - (a == SD_LO ? T->lo[q] : T->hi[q]) +
               (is_junction(T, k, i) ? du[q] : 0);
      }
    }
  for (int i = 0; i < nu; i++)
    for (int k0 = 0; k0 <= n;) {
      signed char a = arc_at(T, k0, i);
      int k1 = k0;
      while (k1 < n && arc_at(T, k1 + 1, i) == a)
        k1++;
      if (a != SD_FREE) {
        extrapolate(T, du, i, k0, k1, +1, rule, v);
        extrapolate(T, du, i, k0, k1, -1, rule, v);
      }
      k0 = k1 + 1;
    }
}
