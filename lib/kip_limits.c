#include "kip_limits.h"

#include "kip_error.h"
#include "kip_ini.h"
#include "kip_units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

double kip_bound_eval(const kip_bound *b, int is_upper, double x,
                      double *dbdx) {
  double v = 0, dv = 0;
  for (int k = b->ncoef - 1; k >= 0; k--) { /* Horner, with derivative */
    dv = dv * x + v;
    v = v * x + b->coef[k];
  }
  /* Muscles cannot push the wrong way: clip at zero, then cap.  On a
   * clipped or capped piece the bound is constant, so its slope is zero. */
  if (is_upper ? v < 0 : v > 0) {
    v = 0;
    dv = 0;
  }
  if (fabs(v) > b->cap) {
    v = is_upper ? b->cap : -b->cap;
    dv = 0;
  }
  if (dbdx)
    *dbdx = dv;
  return v;
}

void kip_limits_eval(const kip_limits *lim, const double X[KIP_NX],
                     double lo[KIP_NU], double hi[KIP_NU],
                     double dlo[KIP_NU][KIP_NX], double dhi[KIP_NU][KIP_NX]) {
  for (int i = 0; i < KIP_NU; i++) {
    int ix = kip_limit_angle_index(i);
    double dl, dh;
    double l = kip_bound_eval(&lim->lo[i], 0, X[ix], &dl);
    double h = kip_bound_eval(&lim->hi[i], 1, X[ix], &dh);
    if (lo)
      lo[i] = l;
    if (hi)
      hi[i] = h;
    if (dlo) {
      memset(dlo[i], 0, sizeof dlo[i]);
      dlo[i][ix] = dl;
    }
    if (dhi) {
      memset(dhi[i], 0, sizeof dhi[i]);
      dhi[i][ix] = dh;
    }
  }
}

static int read_torque_unit(kip_ini *ini, double *to_si) {
  const kip_ini_entry *e = kip_ini_find(ini, "units");
  if (!e || strcmp(e->value, "ft-lb") == 0) {
    *to_si = KIP_FTLB;
    return KIP_OK;
  }
  if (strcmp(e->value, "N m") == 0 || strcmp(e->value, "SI") == 0) {
    *to_si = 1;
    return KIP_OK;
  }
  return kip_error(KIP_EINPUT, "%s:%d: units must be 'ft-lb' or 'SI'",
                   ini->path, e->line);
}

static int read_bound(kip_ini *ini, const char *joint, const char *side,
                      double to_si, kip_bound *b) {
  char key[64];
  size_t n = KIP_LIMIT_MAXDEG + 1;
  snprintf(key, sizeof key, "%s.%s", joint, side);
  int st = kip_ini_doubles(ini, key, b->coef, &n);
  if (st)
    return st;
  if (n == 0)
    return kip_error(KIP_EINPUT, "%s: %s: no coefficients", ini->path, key);
  b->ncoef = (int)n;
  for (size_t k = 0; k < n; k++)
    b->coef[k] *= to_si;
  /* A cap is written as the bound it imposes (160 for an upper, -100 for a
   * lower bound); its sign must match the side. */
  double cap = NAN;
  snprintf(key, sizeof key, "%s.%s_cap", joint, side);
  if ((st = kip_ini_double_opt(ini, key, &cap)))
    return st;
  int upper = strcmp(side, "upper") == 0;
  if (!isnan(cap) && (upper ? cap <= 0 : cap >= 0)) {
    const kip_ini_entry *e = kip_ini_find(ini, key);
    return kip_error(KIP_EINPUT, "%s:%d: %s must be %s", ini->path, e->line,
                     key, upper ? "positive" : "negative");
  }
  b->cap = isnan(cap) ? INFINITY : fabs(cap) * to_si;
  return KIP_OK;
}

static int read_stop(kip_ini *ini, const char *key, double def,
                     double *out) {
  const kip_ini_entry *e = kip_ini_find(ini, key);
  if (e && strcmp(e->value, "none") == 0) {
    *out = def;
    return KIP_OK;
  }
  *out = def;
  return kip_ini_double_opt(ini, key, out);
}

static int read_stops(kip_ini *ini, double to_si, kip_stops *s) {
  int st;
  s->K = 0;
  if ((st = kip_ini_double(ini, "stops.K", &s->K)))
    return st;
  if (s->K < 0)
    return kip_error(KIP_EINPUT, "%s: stops.K must be non-negative",
                     ini->path);
  s->K *= to_si; /* torque per radian */
  if ((st = read_stop(ini, "stops.theta_lo", -INFINITY, &s->theta_lo)) ||
      (st = read_stop(ini, "stops.theta_hi", INFINITY, &s->theta_hi)) ||
      (st = read_stop(ini, "stops.psi_lo", -INFINITY, &s->psi_lo)) ||
      (st = read_stop(ini, "stops.psi_hi", INFINITY, &s->psi_hi)))
    return st;
  if (s->theta_lo >= s->theta_hi || s->psi_lo >= s->psi_hi)
    return kip_error(KIP_EINPUT, "%s: a joint stop's lower angle is not "
                                 "below its upper angle",
                     ini->path);
  return KIP_OK;
}

/* After clipping, lower <= 0 <= upper holds by construction and proves
 * nothing; what a file can get wrong is the order of its polynomials: a
 * lower bound written above the upper one (swapped, or a sign lost) where
 * either is in force.  Where both are clipped (the lower positive, the
 * upper negative) the joint just has no torque at that angle, which the
 * reconstruction allows far outside the range of motion (the hip near
 * -pi).  A polynomial that overflows is refused too: the optimizers need
 * numbers. */
static double raw_bound(const kip_bound *b, double x) {
  double v = 0;
  for (int k = b->ncoef - 1; k >= 0; k--)
    v = v * x + b->coef[k];
  return v;
}

static int check_order(const kip_ini *ini, const kip_limits *lim) {
  static const char *joint[] = {"shoulder", "hip"};
  for (int i = 0; i < KIP_NU; i++)
    for (int deg = -180; deg <= 180; deg++) {
      double x = deg * M_PI / 180;
      double lo = raw_bound(&lim->lo[i], x), hi = raw_bound(&lim->hi[i], x);
      if (!isfinite(lo) || !isfinite(hi))
        return kip_error(KIP_EINPUT,
                         "%s: %s limits are not finite numbers at %.3f rad",
                         ini->path, joint[i], x);
      if (lo > hi && !(lo > 0 && hi < 0))
        return kip_error(KIP_EINPUT,
                         "%s: %s lower limit above upper limit at %.3f rad "
                         "(%.4g > %.4g N m)",
                         ini->path, joint[i], x, lo, hi);
    }
  return KIP_OK;
}

int kip_limits_read(const char *path, kip_limits *lim) {
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  memset(lim, 0, sizeof *lim);
  double to_si = 1;
  if (!(st = read_torque_unit(&ini, &to_si)) &&
      !(st = read_bound(&ini, "shoulder", "upper", to_si, &lim->hi[0])) &&
      !(st = read_bound(&ini, "shoulder", "lower", to_si, &lim->lo[0])) &&
      !(st = read_bound(&ini, "hip", "upper", to_si, &lim->hi[1])) &&
      !(st = read_bound(&ini, "hip", "lower", to_si, &lim->lo[1])) &&
      !(st = read_stops(&ini, to_si, &lim->stops)) &&
      !(st = kip_ini_check_unused(&ini)))
    st = check_order(&ini, lim);
  kip_ini_free(&ini);
  return st;
}
