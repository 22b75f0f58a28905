#include "sd_core.h"
#include "kip_cli.h"

#include "kip_error.h"
#include "kip_simulate.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- parameters ------------------------------------------------------------
 */

int sd_params_init(sd_params *sp, const ocp *p, const char *method,
                   const char *overrides) {
  int kip = !strcmp(p->name, "kipup");
  memset(sp, 0, sizeof *sp);
  /* 1000 intervals put the kip-up nodes 2.2 ms apart (the writer adds a
   * row between); the example needs far fewer. */
  sp->n = kip ? 1000 : 400;
  sp->K0 = 1;
  sp->K = kip ? 10 : 10;
  /* The penalty's ceiling.  From the direct method's 200 ft-lb solution
   * (the demo's start) the kip-up's error stalled at 0.036 with K at 1e6,
   * a penalty still too weak against the terminal error's own local
   * minimum; at 1e8 it converges (1758 iterations). */
  sp->K_max = kip ? 1e8 : 1e7;
  sp->K_factor = 10;
  sp->du0 = kip ? 20 : 0.2;
  sp->da0 = kip ? 0.02 : 0.05;
  sp->b0 = 1;
  sp->sx = 1;
  sp->soc = 1;
  sp->from_sd2 = !strcmp(method, "sd3");
  sp->grow = 1.5;
  sp->shrink = 4;
  sp->err_tol = kip ? 5e-4 : 1e-4;
  sp->settle = kip ? 1e-4 : 1e-5;
  sp->settle_iter = 5;
  sp->e1 = 0.5;
  sp->rtol_b = 1e-6;
  sp->max_iter = 2000;
  snprintf(sp->guess, sizeof sp->guess, "%s",
           kip_cli_data("kipup.program.ini"));
  const char *env = overrides;
  if (!env || !*env)
    return KIP_OK;
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", env);
  for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
    char *eq = strchr(tok, '=');
    if (!eq)
      return kip_error(KIP_EUSAGE, "--sd: '%s' is not key=value", tok);
    *eq = '\0';
    const char *key = tok, *val = eq + 1;
    char *end;
    double d = strtod(val, &end);
    int num = end != val && *end == '\0';
    struct {
      const char *k;
      double *d;
      int *i;
    } tab[] = {{"n", NULL, &sp->n},
               {"gradient", NULL, &sp->gradient},
               {"sx", NULL, &sp->sx},
               {"soc", NULL, &sp->soc},
               {"from_sd2", NULL, &sp->from_sd2},
               {"K0", &sp->K0, NULL},
               {"K", &sp->K, NULL},
               {"K_max", &sp->K_max, NULL},
               {"K_factor", &sp->K_factor, NULL},
               {"du0", &sp->du0, NULL},
               {"da0", &sp->da0, NULL},
               {"b0", &sp->b0, NULL},
               {"grow", &sp->grow, NULL},
               {"shrink", &sp->shrink, NULL},
               {"err_tol", &sp->err_tol, NULL},
               {"settle", &sp->settle, NULL},
               {"settle_iter", NULL, &sp->settle_iter},
               {"e1", &sp->e1, NULL},
               {"rtol_b", &sp->rtol_b, NULL},
               {"max_iter", NULL, &sp->max_iter}};
    int found = 0;
    if (!strcmp(key, "guess")) {
      snprintf(sp->guess, sizeof sp->guess, "%s", val);
      continue;
    }
    for (size_t q = 0; q < sizeof tab / sizeof tab[0]; q++) {
      if (strcmp(key, tab[q].k))
        continue;
      if (!num)
        return kip_error(KIP_EUSAGE, "--sd: %s=%s is not a number", key, val);
      if (tab[q].d)
        *tab[q].d = d;
      else
        *tab[q].i = (int)d;
      found = 1;
    }
    if (!found)
      return kip_error(KIP_EUSAGE, "--sd: unknown key '%s'", key);
  }
  if (sp->n < 10 || sp->K0 < 0 || sp->K <= 0 || sp->grow < 1 ||
      sp->shrink <= 1 || sp->e1 <= 0 || sp->e1 > 1)
    return kip_error(KIP_EUSAGE, "--sd: a value is out of range "
                                 "(n >= 10, K > 0, grow >= 1, "
                                 "shrink > 1, 0 < e1 <= 1)");
  return KIP_OK;
}

void sd_params_describe(const sd_params *sp, char *out, size_t cap) {
  snprintf(out, cap,
           "n=%d gradient=%d sx=%d soc=%d from_sd2=%d K0=%g K=%g K_max=%g "
           "K_factor=%g du0=%g da0=%g b0=%g "
           "grow=%g shrink=%g err_tol=%g settle=%g settle_iter=%d e1=%g "
           "rtol_b=%g max_iter=%d guess=%s",
           sp->n, sp->gradient, sp->sx, sp->soc, sp->from_sd2, sp->K0, sp->K,
           sp->K_max, sp->K_factor, sp->du0, sp->da0, sp->b0, sp->grow,
           sp->shrink, sp->err_tol, sp->settle, sp->settle_iter, sp->e1,
           sp->rtol_b, sp->max_iter, sp->guess);
}

/* ---- trajectories
 * -------------------------------------------------------------- */

static int traj_arrays(sd_traj *T) {
  size_t N = (size_t)T->n + 1;
  T->u = calloc(N * T->nu, sizeof *T->u);
  T->arc = calloc(N * T->nu, sizeof *T->arc);
  T->x = calloc(N * T->nx, sizeof *T->x);
  T->f = calloc(N * T->nx, sizeof *T->f);
  T->lo = calloc(N * T->nu, sizeof *T->lo);
  T->hi = calloc(N * T->nu, sizeof *T->hi);
  if (!T->u || !T->arc || !T->x || !T->f || !T->lo || !T->hi)
    return kip_error(KIP_ESYSTEM, "out of memory (trajectory of %d nodes)",
                     T->n + 1);
  return KIP_OK;
}

static void traj_arrays_free(sd_traj *T) {
  free(T->u);
  free(T->arc);
  free(T->x);
  free(T->f);
  free(T->lo);
  free(T->hi);
  T->u = T->x = T->f = T->lo = T->hi = NULL;
  T->arc = NULL;
}

int sd_traj_alloc(sd_traj *T, const ocp *p, int n) {
  memset(T, 0, sizeof *T);
  T->p = p;
  T->n = n;
  T->nx = p->nx;
  T->nu = p->nu;
  int st = traj_arrays(T);
  if (st)
    sd_traj_free(T);
  return st;
}

void sd_traj_free(sd_traj *T) {
  traj_arrays_free(T);
  memset(T, 0, sizeof *T);
}

int sd_traj_resize(sd_traj *T, int n) {
  traj_arrays_free(T);
  T->n = n;
  return traj_arrays(T);
}

int sd_traj_copy(sd_traj *d, const sd_traj *s) {
  if (d->n != s->n) {
    int st = sd_traj_resize(d, s->n);
    if (st)
      return st;
  }
  size_t N = (size_t)s->n + 1;
  memcpy(d->u, s->u, N * s->nu * sizeof *d->u);
  memcpy(d->arc, s->arc, N * s->nu * sizeof *d->arc);
  memcpy(d->x, s->x, N * s->nx * sizeof *d->x);
  memcpy(d->f, s->f, N * s->nx * sizeof *d->f);
  memcpy(d->lo, s->lo, N * s->nu * sizeof *d->lo);
  memcpy(d->hi, s->hi, N * s->nu * sizeof *d->hi);
  d->tf = s->tf;
  d->max_fix = s->max_fix;
  d->rhs_evals = s->rhs_evals;
  return KIP_OK;
}

double sd_node_time(const sd_traj *T, int k) {
  /* k * (tf / n) would put t[n] a rounding error away from tf. */
  return k == T->n ? T->tf : T->tf * ((double)k / T->n);
}

/* ---- forward pass
 * ------------------------------------------------------------------ */

/* A node within CLIP_TOL of a limit (relative to the range between the
 * limits) counts as on the limit: it is the class, not the value, that the
 * band decides (the value is the exact clip, so the pass stays continuous
 * in the step).  The class decides the arcs of the next iteration, where a
 * node that ended a rounding error inside its limit (the forward pass
 * meets a state-dependent limit to ~1e-10 of the range) must still be
 * seen as following it. */
#define CLIP_TOL 1e-6

/* The control a node applies under its rule, and its class. */
static double rule_value(int rule, double v, double lo, double hi,
                         signed char *cls) {
  double band = CLIP_TOL * (hi - lo);
  switch (rule) {
  case SD_RULE_LO: *cls = SD_LO; return lo;
  case SD_RULE_HI: *cls = SD_HI; return hi;
  case SD_RULE_FRACTION:
    *cls = v <= 0 ? SD_LO : v >= 1 ? SD_HI : SD_FREE;
    return lo + fmin(1, fmax(0, v)) * (hi - lo);
  case SD_RULE_LO_OFF: v += lo; break;
  case SD_RULE_HI_OFF: v += hi; break;
  default: break;
  }
  /* The value is the exact clip, continuous in v; only the class uses
   * the band. */
  *cls = v <= lo + band ? SD_LO : v >= hi - band ? SD_HI : SD_FREE;
  return fmin(hi, fmax(lo, v));
}

/* One interval of length H by Dormand-Prince 5(4) with error control, the
 * control linear from u0 to u1 (smooth within the interval, so the
 * embedded estimate is honest; a joint stop switching on inside the
 * interval is a kink that the step control resolves).  Local error per
 * step below RK_TOL (1 + |x_j|) in every component, so the pass's error
 * at t_f is about 1e-9 (measured against CVODES by sd_verify).  *h is the
 * step to try first and receives the step to try next. */
#define RK_TOL 1e-11
#define RK_MAXSTEPS 2000 /* per interval */

static int dp_interval(const ocp *p, double H, const double *x0,
                       const double *f0, const double *u0, const double *u1,
                       double *x1, double *f1, double *h, long *evals) {
  static const double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
  static const double a21 = 1. / 5, a31 = 3. / 40, a32 = 9. / 40,
                      a41 = 44. / 45, a42 = -56. / 15, a43 = 32. / 9,
                      a51 = 19372. / 6561, a52 = -25360. / 2187,
                      a53 = 64448. / 6561, a54 = -212. / 729,
                      a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247,
                      a64 = 49. / 176, a65 = -5103. / 18656, b1 = 35. / 384,
                      b3 = 500. / 1113, b4 = 125. / 192, b5 = -2187. / 6784,
                      b6 = 11. / 84;
  static const double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920,
                      e5 = -17253. / 339200, e6 = 22. / 525, e7 = -1. / 40;
  int nx = p->nx, nu = p->nu;
  double x[OCP_MAXX], k1[OCP_MAXX], k2[OCP_MAXX], k3[OCP_MAXX], k4[OCP_MAXX],
      k5[OCP_MAXX], k6[OCP_MAXX], k7[OCP_MAXX], y[OCP_MAXX], xn[OCP_MAXX],
      u[OCP_MAXU];
  memcpy(x, x0, sizeof(double) * nx);
  memcpy(k1, f0, sizeof(double) * nx);
  double t = 0;
#define U_AT(s)                                                                \
  for (int q = 0; q < nu; q++)                                                 \
    u[q] = u0[q] + ((s) / H) * (u1[q] - u0[q]);
  for (int steps = 0; steps < RK_MAXSTEPS; steps++) {
    double hs = fmin(*h, H - t);
    int last = hs >= H - t;
    for (int j = 0; j < nx; j++)
      y[j] = x[j] + hs * a21 * k1[j];
    U_AT(t + c2 * hs);
    p->dynamics(p, y, u, k2, NULL, NULL);
    for (int j = 0; j < nx; j++)
      y[j] = x[j] + hs * (a31 * k1[j] + a32 * k2[j]);
    U_AT(t + c3 * hs);
    p->dynamics(p, y, u, k3, NULL, NULL);
    for (int j = 0; j < nx; j++)
      y[j] = x[j] + hs * (a41 * k1[j] + a42 * k2[j] + a43 * k3[j]);
    U_AT(t + c4 * hs);
    p->dynamics(p, y, u, k4, NULL, NULL);
    for (int j = 0; j < nx; j++)
      y[j] =
          x[j] + hs * (a51 * k1[j] + a52 * k2[j] + a53 * k3[j] + a54 * k4[j]);
    U_AT(t + c5 * hs);
    p->dynamics(p, y, u, k5, NULL, NULL);
    for (int j = 0; j < nx; j++)
      y[j] = x[j] + hs * (a61 * k1[j] + a62 * k2[j] + a63 * k3[j] +
                          a64 * k4[j] + a65 * k5[j]);
    U_AT(last ? H : t + hs);
    if (last)
      memcpy(u, u1, sizeof(double) * nu);
    p->dynamics(p, y, u, k6, NULL, NULL);
    for (int j = 0; j < nx; j++)
      xn[j] = x[j] + hs * (b1 * k1[j] + b3 * k3[j] + b4 * k4[j] + b5 * k5[j] +
                           b6 * k6[j]);
    p->dynamics(p, xn, u, k7, NULL, NULL);
    *evals += 6;
    double err = 0;
    for (int j = 0; j < nx; j++) {
      double e = hs * (e1 * k1[j] + e3 * k3[j] + e4 * k4[j] + e5 * k5[j] +
                       e6 * k6[j] + e7 * k7[j]);
      err = fmax(err, fabs(e) / (RK_TOL * (1 + fabs(x[j]))));
    }
    if (!isfinite(err))
      return kip_error(KIP_ENUMERIC, "forward pass: the state is not finite");
    double fac = err > 0 ? 0.9 * pow(err, -0.2) : 4;
    fac = fmin(4, fmax(0.2, fac));
    if (err <= 1) {
      t = last ? H : t + hs;
      memcpy(x, xn, sizeof(double) * nx);
      memcpy(k1, k7, sizeof(double) * nx);
      /* A last step cut short by the interval end says nothing about the
       * step the next interval can take. */
      if (!last || hs >= *h)
        *h = hs * fac;
      if (last) {
        memcpy(x1, x, sizeof(double) * nx);
        memcpy(f1, k1, sizeof(double) * nx);
        return KIP_OK;
      }
    } else {
      *h = hs * fac;
    }
  }
#undef U_AT
  return kip_error(KIP_ENUMERIC,
                   "forward pass: more than %d steps in one "
                   "interval of %.3g s",
                   RK_MAXSTEPS, H);
}

/* The end value of an interval must agree with the limits at the state the
 * interval ends in.  The pass predicts the end state, takes the value
 * there, integrates, takes the value at the state reached and, if it
 * differs, integrates once more with it.  Exactly this sequence, with no
 * tolerance test deciding when to stop, keeps the pass a smooth function
 * of its inputs: a step of 1e-9 must change J by its first-order amount,
 * not by the noise of a stopping rule (the step control needs that).  The
 * coupling is through about H^2 B dS/dx (1e-5 on the kip-up), so the value
 * stored misses the limit at the stored state by ~1e-5 of the (already
 * O(H^4)) prediction error: below 1e-9 of the range. */
int sd_forward(sd_traj *T, double tf, const signed char *rule,
               const double *v) {
  const ocp *p = T->p;
  int nx = T->nx, nu = T->nu, n = T->n;
  double H = tf / n, h = H;
  T->tf = tf;
  T->max_fix = 0;
  T->rhs_evals = 0;
  T->refits = 0;
  memcpy(T->x, p->x0, sizeof(double) * nx);
  p->bounds(p, T->x, T->lo, T->hi, NULL, NULL);
  for (int i = 0; i < nu; i++)
    T->u[i] = rule_value(rule[i], v[i], T->lo[i], T->hi[i], &T->arc[i]);
  p->dynamics(p, T->x, T->u, T->f, NULL, NULL);
  for (int k = 0; k < n; k++) {
    const double *xk = T->x + k * nx, *fk = T->f + k * nx;
    double *x1 = T->x + (k + 1) * nx, *f1 = T->f + (k + 1) * nx;
    double *u1 = T->u + (k + 1) * nu, *lo1 = T->lo + (k + 1) * nu,
           *hi1 = T->hi + (k + 1) * nu;
    signed char *c1 = T->arc + (k + 1) * nu;
    const signed char *r1 = rule + (k + 1) * nu;
    const double *v1 = v + (k + 1) * nu;
    /* Predict the end state by a cubic Taylor step with the rate's
     * derivatives from backward differences of the rates at the last
     * three nodes: error O(H^4). */
    double xp[OCP_MAXX];
    for (int j = 0; j < nx; j++) {
      double d1 = 0, d2 = 0;
      if (k >= 2) {
        d1 = (3 * fk[j] - 4 * fk[j - nx] + fk[j - 2 * nx]) / 2;
        d2 = fk[j] - 2 * fk[j - nx] + fk[j - 2 * nx];
      } else if (k == 1) {
        d1 = fk[j] - fk[j - nx];
      }
      xp[j] = xk[j] + H * (fk[j] + d1 / 2 + d2 / 6);
    }
    p->bounds(p, xp, lo1, hi1, NULL, NULL);
    for (int i = 0; i < nu; i++)
      u1[i] = rule_value(r1[i], v1[i], lo1[i], hi1[i], &c1[i]);
    for (int pass = 0; pass < 2; pass++) {
      double h0 = h;
      int st = dp_interval(p, H, xk, fk, T->u + k * nu, u1, x1, f1, &h,
                           &T->rhs_evals);
      if (st)
        return kip_error(st, "%s at t = %.4g s (tf %.4g s)",
                         kip_error_message(), k * H, tf);
      if (pass == 1) {
        /* the limits stored belong to the state stored */
        p->bounds(p, x1, lo1, hi1, NULL, NULL);
        break;
      }
      p->bounds(p, x1, lo1, hi1, NULL, NULL);
      double fix = 0, w[OCP_MAXU];
      for (int i = 0; i < nu; i++) {
        w[i] = rule_value(r1[i], v1[i], lo1[i], hi1[i], &c1[i]);
        fix = fmax(fix, fabs(w[i] - u1[i]) / fmax(hi1[i] - lo1[i], 1e-300));
      }
      T->max_fix = fmax(T->max_fix, fix);
      if (fix == 0)
        break;
      memcpy(u1, w, sizeof(double) * nu);
      T->refits++;
      h = h0;
    }
  }
  return KIP_OK;
}

double sd_terminal(const sd_traj *T, double *xi) {
  const double *xe = T->x + T->n * T->nx;
  double e = 0;
  for (int j = 0; j < T->nx; j++) {
    double d = xe[j] - T->p->xf[j];
    if (xi)
      xi[j] = d;
    e = fmax(e, fabs(d));
  }
  return e;
}

/* ---- backward pass
 * ---------------------------------------------------------------- */

typedef struct {
  const sd_traj *T;
  int ncol, with_mu, with_constraint;
} bwd_ctx;

/* State, control, f_x (with the constraint term when asked) and f at time
 * t on the stored trajectory. */
static void traj_at(bwd_ctx *c, double t, double *A, double *fv) {
  const sd_traj *T = c->T;
  const ocp *p = T->p;
  int nx = T->nx, nu = T->nu;
  double H = T->tf / T->n;
  int k = (int)floor(t / H);
  if (k < 0)
    k = 0;
  if (k > T->n - 1)
    k = T->n - 1;
  double s = (t - k * H) / H;
  const double *x0 = T->x + k * nx, *x1 = x0 + nx;
  const double *f0 = T->f + k * nx, *f1 = f0 + nx;
  double s2 = s * s, s3 = s2 * s;
  double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  double x[OCP_MAXX], u[OCP_MAXU] = {0}, fu[OCP_MAXX * OCP_MAXU];
  for (int j = 0; j < nx; j++)
    x[j] = h00 * x0[j] + h10 * H * f0[j] + h01 * x1[j] + h11 * H * f1[j];
  for (int i = 0; i < nu; i++)
    u[i] = (1 - s) * T->u[k * nu + i] + s * T->u[(k + 1) * nu + i];
  p->dynamics(p, x, u, fv, A, fu);
  if (!c->with_constraint)
    return;
  /* A node that follows a limit has u_i = S_i(x): the limit's shift with
   * the state feeds back (3.8.7), f_x + f_ui dS_i/dx.  Between nodes the
   * control is the linear interpolation of the node values, so each end
   * that follows its limit contributes with its interpolation weight
   * (1 - s at node k, s at node k + 1). */
  double lo[OCP_MAXU], hi[OCP_MAXU], dlo[OCP_MAXU * OCP_MAXX],
      dhi[OCP_MAXU * OCP_MAXX];
  int need = 0;
  for (int i = 0; i < nu; i++)
    need |=
        T->arc[k * nu + i] != SD_FREE || T->arc[(k + 1) * nu + i] != SD_FREE;
  if (!need)
    return;
  p->bounds(p, x, lo, hi, dlo, dhi);
  for (int i = 0; i < nu; i++) {
    double dS[OCP_MAXX] = {0};
    for (int e = 0; e < 2; e++) {
      signed char a = T->arc[(k + e) * nu + i];
      double w = e ? s : 1 - s;
      if (a == SD_FREE)
        continue;
      const double *d = a == SD_LO ? dlo + i * nx : dhi + i * nx;
      for (int j = 0; j < nx; j++)
        dS[j] += w * d[j];
    }
    for (int r = 0; r < nx; r++)
      for (int j = 0; j < nx; j++)
        A[r * nx + j] += fu[r * nu + i] * dS[j];
  }
}

static int bwd_rhs(double t, const double *y, double *yd, void *user) {
  bwd_ctx *c = user;
  int nx = c->T->nx;
  double A[OCP_MAXX * OCP_MAXX], fv[OCP_MAXX];
  traj_at(c, t, A, fv);
  for (int col = 0; col < c->ncol; col++) {
    const double *l = y + col * nx;
    double *ld = yd + col * nx;
    for (int j = 0; j < nx; j++) {
      double s = 0;
      for (int r = 0; r < nx; r++)
        s += A[r * nx + j] * l[r];
      ld[j] = -s;
    }
  }
  if (c->with_mu) {
    /* mu' = -lam^T f, mu(tf) = 0, so mu(0) = integral lam^T f dt. */
    double s = 0;
    for (int j = 0; j < nx; j++)
      s += y[j] * fv[j];
    yd[c->ncol * nx] = -s;
  }
  return 0;
}

static int cv_bwd_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud) {
  return bwd_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), ud);
}

static void cv_quiet(int code, const char *module, const char *fn, char *msg,
                     void *ud) {
  snprintf(ud, 256, "%s: %s", fn, msg);
}

/* CVODES directly rather than through kip_ode: the adjoint is linear and
 * not stiff, so Adams with fixed-point iteration needs no Jacobian and no
 * linear algebra (the wrapper always attaches a dense Newton solver, which
 * for the 36 columns of R costs more than the right side). */
int sd_backward(const sd_traj *T, int ncol, const double *lam_end,
                int with_constraint, double rtol, double *lam_nodes,
                double *mu) {
  int nx = T->nx, ny = ncol * nx + (mu != NULL);
  bwd_ctx c = {T, ncol, mu != NULL, with_constraint};
  double scale = 0;
  for (int j = 0; j < ncol * nx; j++)
    scale = fmax(scale, fabs(lam_end[j]));
  if (scale == 0)
    scale = 1;
  char msg[256] = "";
  SUNContext ctx = NULL;
  void *cv = NULL;
  N_Vector y = NULL;
  SUNNonlinearSolver nls = NULL;
  int flag = SUNContext_Create(NULL, &ctx);
  if (!flag) {
    y = N_VNew_Serial(ny, ctx);
    cv = CVodeCreate(CV_ADAMS, ctx);
    flag = !y || !cv;
  }
  if (!flag) {
    double *yv = N_VGetArrayPointer(y);
    memcpy(yv, lam_end, sizeof(double) * ncol * nx);
    if (mu)
      yv[ny - 1] = 0;
    nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
    flag = !nls;
  }
  if (!flag)
    (void)((flag = CVodeSetErrHandlerFn(cv, cv_quiet, msg)) ||
           (flag = CVodeInit(cv, cv_bwd_rhs, T->tf, y)) ||
           (flag = CVodeSStolerances(cv, rtol, rtol * scale)) ||
           (flag = CVodeSetUserData(cv, &c)) ||
           (flag = CVodeSetNonlinearSolver(cv, nls)) ||
           (flag = CVodeSetMaxNumSteps(cv, 200000)) ||
           (flag = CVodeSetStopTime(cv, 0.0)));
  if (!flag)
    memcpy(lam_nodes + (size_t)T->n * ncol * nx, lam_end,
           sizeof(double) * ncol * nx);
  for (int k = T->n - 1; !flag && k >= 0; k--) {
    double t;
    flag = CVode(cv, sd_node_time(T, k), y, &t, CV_NORMAL);
    if (flag >= 0) {
      flag = 0;
      memcpy(lam_nodes + (size_t)k * ncol * nx, N_VGetArrayPointer(y),
             sizeof(double) * ncol * nx);
    }
  }
  if (!flag && mu)
    *mu = N_VGetArrayPointer(y)[ny - 1];
  if (cv)
    CVodeFree(&cv);
  if (nls)
    SUNNonlinSolFree(nls);
  if (y)
    N_VDestroy(y);
  if (ctx)
    SUNContext_Free(&ctx);
  if (flag)
    return kip_error(KIP_ENUMERIC,
                     "backward (influence function) pass: CVODES flag %d%s%s",
                     flag, msg[0] ? ": " : "", msg);
  return KIP_OK;
}

/* ---- verification and export
 * ------------------------------------------------------ */

int sd_export(const sd_traj *T, const double *lam, int iterations,
              int converged, ocp_solution *sol) {
  const ocp *p = T->p;
  int nx = T->nx, nu = T->nu;
  ocp_solution_free(sol);
  int st = ocp_solution_alloc(sol, p, (size_t)T->n + 1, lam != NULL);
  if (st)
    return st;
  for (int k = 0; k <= T->n; k++) {
    sol->t[k] = sd_node_time(T, k);
    memcpy(sol->x + k * nx, T->x + k * nx, sizeof(double) * nx);
    memcpy(sol->u + k * nu, T->u + k * nu, sizeof(double) * nu);
    if (lam) {
      double xd[OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
      p->dynamics(p, T->x + k * nx, T->u + k * nu, xd, NULL, fu);
      for (int i = 0; i < nu; i++) {
        double s = 0;
        for (int j = 0; j < nx; j++)
          s += lam[k * nx + j] * fu[j * nu + i];
        sol->switching[k * nu + i] = s;
      }
    }
  }
  sol->tf = T->tf;
  sol->terminal_error = sd_terminal(T, NULL);
  sol->iterations = iterations;
  sol->converged = converged;
  return KIP_OK;
}

int sd_verify(const sd_traj *T, double rtol, double *diff, double *err) {
  ocp_solution s = {0};
  int st = sd_export(T, NULL, 0, 0, &s);
  double xe[OCP_MAXX];
  if (!st)
    st = ocp_replay(T->p, &s, rtol, xe);
  if (!st) {
    const double *xr = T->x + T->n * T->nx;
    *diff = 0;
    for (int j = 0; j < T->nx; j++)
      *diff = fmax(*diff, fabs(xe[j] - xr[j]));
    *err = ocp_terminal_error(T->p, xe);
  }
  ocp_solution_free(&s);
  return st;
}

static const char *arc_name(signed char a) {
  return a == SD_LO ? "lo" : a == SD_HI ? "hi" : "free";
}

void sd_arc_summary(const sd_traj *T, int i, char *out, size_t cap) {
  size_t len = 0;
  out[0] = '\0';
  int k0 = 0, pieces = 0;
  for (int k = 1; k <= T->n + 1; k++) {
    if (k <= T->n && T->arc[k * T->nu + i] == T->arc[k0 * T->nu + i])
      continue;
    signed char a = T->arc[k0 * T->nu + i];
    if (len + 48 < cap)
      len += snprintf(out + len, cap - len, "%s%s %.3f-%.3f",
                      pieces ? ", " : "", arc_name(a), sd_node_time(T, k0),
                      sd_node_time(T, k <= T->n ? k : T->n));
    else if (len + 8 < cap && !strstr(out, "..."))
      len += snprintf(out + len, cap - len, ", ...");
    pieces++;
    k0 = k;
  }
  if (len + 3 < cap)
    snprintf(out + len, cap - len, " s");
}

int sd_arc_changes(const sd_traj *T, int i) {
  int c = 0;
  for (int k = 1; k <= T->n; k++)
    c += T->arc[k * T->nu + i] != T->arc[(k - 1) * T->nu + i];
  return c;
}

/* ---- initial guess
 * ------------------------------------------------------------------ */

/* A solution file's controls at the nodes (see sd_initial_guess). */
/* A solution file's controls at the nodes (see sd_initial_guess). */
static int guess_from_solution(const ocp *p, const char *path, int n,
                               double *tf, signed char *rule, double *v,
                               char *what, size_t cap) {
  ocp_guess g;
  int st = ocp_guess_open(p, path, &g);
  if (st)
    return st;
  *tf = g.tf;
  for (int k = 0; k <= n; k++) {
    ocp_guess_at(&g, p, *tf * k / n, NULL, v + k * p->nu);
    for (int i = 0; i < p->nu; i++)
      rule[k * p->nu + i] = SD_RULE_CLIP;
  }
  snprintf(what, cap, "the controls of %s (t_f %.6g s), clipped to the limits",
           path, *tf);
  ocp_guess_close(&g);
  return KIP_OK;
}

int sd_initial_guess(const ocp *p, const sd_params *sp, int n, double *tfp,
                     signed char *rule, double *v, char *what, size_t cap) {
  int nu = p->nu;
  size_t len = strlen(sp->guess);
  if (!strcmp(p->name, "kipup") && len > 4 &&
      !strcmp(sp->guess + len - 4, ".sto"))
    return guess_from_solution(p, sp->guess, n, tfp, rule, v, what, cap);
  double tf = *tfp;
  if (strcmp(p->name, "kipup")) {
    for (int k = 0; k <= n; k++)
      for (int i = 0; i < nu; i++) {
        rule[k * nu + i] = SD_RULE_CLIP;
        v[k * nu + i] = 0;
      }
    snprintf(what, cap, "u = 0 on [0, %.4g s]", tf);
    return KIP_OK;
  }
  kip_program prog;
  double X0[KIP_NX];
  kip_sim_opts so;
  kip_performer perf;
  int st = kip_program_read(sp->guess, &prog, X0, &so, &perf);
  double scale = 1;
  if (!st)
    scale = so.t_end / tf;
  for (int k = 0; k <= n; k++)
    for (int i = 0; i < nu; i++) {
      rule[k * nu + i] = SD_RULE_FRACTION;
      v[k * nu + i] =
          st ? 0.5 : kip_program_level(&prog, i, scale * tf * k / n);
    }
  if (!st)
    kip_program_free(&prog);
  if (st)
    snprintf(what, cap,
             "level 0.5 of the range everywhere (%s unreadable: "
             "%s)",
             sp->guess, kip_error_message());
  else
    snprintf(what, cap,
             "torque program %s (fractions of the range between "
             "the limits) stretched from %.4g s to %.4g s, "
             "replayed with the default model",
             sp->guess, so.t_end, tf);
  return KIP_OK;
}

void sd_note_arcs(const ocp *p, const sd_traj *T, ocp_notes *notes) {
  for (int i = 0; i < p->nu; i++) {
    char key[32], buf[512];
    /* the notes hold 512 characters a value */
    sd_arc_summary(T, i, buf, 500);
    snprintf(key, sizeof key, "arcs_%s", p->u_names[i]);
    ocp_note(notes, key, "%s (%d changes)", buf, sd_arc_changes(T, i));
  }
}
