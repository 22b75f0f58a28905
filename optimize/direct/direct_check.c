#include "direct_check.h"

#include "direct_hs.h"

#include "kip_error.h"
#include "kip_ode.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <string.h>

/* ---- local errors against CVODES -------------------------------------------
 */

typedef struct {
  const ocp *p;
  double t0, h;          /* the current interval */
  const double *u0, *u1; /* its end controls */
} interval_ctx;

static void interval_control(const interval_ctx *c, double t, double *u) {
  double a = c->h > 0 ? (t - c->t0) / c->h : 0;
  a = fmin(1, fmax(0, a));
  for (int j = 0; j < c->p->nu; j++)
    u[j] = (1 - a) * c->u0[j] + a * c->u1[j];
}

static int interval_rhs(double t, const double *x, double *xdot, void *ud) {
  interval_ctx *c = ud;
  double u[OCP_MAXU];
  interval_control(c, t, u);
  c->p->dynamics(c->p, x, u, xdot, NULL, NULL);
  return 0;
}

static int interval_jac(double t, const double *x, double *J, void *ud) {
  interval_ctx *c = ud;
  double u[OCP_MAXU], f[OCP_MAXX];
  interval_control(c, t, u);
  c->p->dynamics(c->p, x, u, f, J, NULL);
  return 0;
}

int direct_local_errors(const ocp *p, const direct_point *d, double *err) {
  interval_ctx c = {p, 0, 0, NULL, NULL};
  /* 1e-11: two decades below the smallest local error the refinement
   * asks for, so the estimate is the collocation rule's error, not CVODES's. */
  kip_ode_opts oo = {KIP_ODE_BDF, 1e-11, 1e-11, 0, 100000};
  kip_ode *ode = NULL;
  int st = kip_ode_create(&ode, p->nx, interval_rhs, interval_jac, &c, &oo);
  int nx = p->nx;
  double x[OCP_MAXX];
  for (size_t k = 0; !st && k + 1 < d->n; k++) {
    c.t0 = d->tf * d->tau[k];
    double t1 = d->tf * d->tau[k + 1];
    c.h = t1 - c.t0;
    c.u0 = d->u + k * p->nu;
    c.u1 = c.u0 + p->nu;
    if (!(st = kip_ode_start(ode, c.t0, d->x + k * nx)) &&
        !(st = kip_ode_set_stop(ode, t1)) &&
        !(st = kip_ode_advance(ode, t1, x))) {
      double e = 0;
      for (int i = 0; i < nx; i++)
        e = fmax(e, fabs(x[i] - d->x[(k + 1) * nx + i]));
      err[k] = e;
    }
  }
  kip_ode_free(ode);
  return st;
}

/* ---- the collocation rule stepped forward -------------------------------- */

/* One implicit Hermite-Simpson step: x1 with defect(x0, u0, x1, u1) = 0, by
 * Newton on the defect's x1 block of the Jacobian; the small dense systems
 * go to GSL's LU. */
static int hs_step(const ocp *p, const double *x0, const double *u0,
                   const double *u1, double h, double *x1) {
  enum { NC = 2 * (OCP_MAXX + OCP_MAXU) + 1 };
  int nx = p->nx, nu = p->nu, nc = 2 * (nx + nu) + 1;
  double J[OCP_MAXX * NC], A[OCP_MAXX * OCP_MAXX], F[OCP_MAXX], dy[OCP_MAXX];
  size_t perm_data[OCP_MAXX];
  direct_eval e0, e1;
  direct_eval_at(p, x0, u0, &e0);
  for (int i = 0; i < nx; i++)
    x1[i] = x0[i] + h * e0.f[i];
  for (int it = 0; it < 30; it++) {
    direct_eval_at(p, x1, u1, &e1);
    /* D = 1 and tf = h: the step length is all that matters here. */
    direct_hs_defect(p, x0, u0, &e0, x1, u1, &e1, h, 1.0, F, J, NULL);
    for (int i = 0; i < nx; i++) {
      F[i] = -F[i];
      for (int q = 0; q < nx; q++)
        A[i * nx + q] = J[i * nc + nx + nu + q];
    }
    gsl_matrix_view Am = gsl_matrix_view_array(A, nx, nx);
    gsl_vector_view Fv = gsl_vector_view_array(F, nx);
    gsl_vector_view dv = gsl_vector_view_array(dy, nx);
    gsl_permutation perm = {(size_t)nx, perm_data};
    int sgn;
    if (gsl_linalg_LU_decomp(&Am.matrix, &perm, &sgn) ||
        gsl_linalg_LU_solve(&Am.matrix, &perm, &Fv.vector, &dv.vector))
      return kip_error(KIP_ENUMERIC, "collocation step: singular Newton "
                                     "matrix");
    int small = 1;
    for (int i = 0; i < nx; i++) {
      x1[i] += dy[i];
      if (fabs(dy[i]) > 1e-14 * (1 + fabs(x1[i])))
        small = 0;
    }
    if (small)
      return KIP_OK;
  }
  return kip_error(KIP_ENUMERIC,
                   "collocation step: Newton did not converge in 30 "
                   "iterations");
}

int direct_collocation_forward(const ocp *p, const direct_point *d,
                               double *x_end) {
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  double x[OCP_MAXX], y[OCP_MAXX];
  memcpy(x, p->x0, sizeof(double) * p->nx);
  int st = KIP_OK;
  for (size_t k = 0; !st && k + 1 < d->n; k++) {
    double h = d->tf * (d->tau[k + 1] - d->tau[k]);
    st = hs_step(p, x, d->u + k * p->nu, d->u + (k + 1) * p->nu, h, y);
    memcpy(x, y, sizeof x);
  }
  gsl_set_error_handler(old);
  if (!st)
    memcpy(x_end, x, sizeof(double) * p->nx);
  return st;
}

/* ---- costates, switching functions, Hamiltonian
 * ------------------------------ */

void direct_costates(const ocp *p, const direct_point *d, double *lam,
                     double *sw, double *H) {
  int nx = p->nx, nu = p->nu;
  size_t n = d->n, ni = n - 1;
  const double *tau = d->tau, *mu = d->mu;
  for (size_t k = 0; k < n; k++) {
    double *l = lam + k * nx;
    if (d->mu_at_end) {
      /* Shooting: mu_{k-1} is -lambda(t_k) itself, the costate arriving
       * at t_k, exactly so at t_f.  (The limits' multipliers at node k
       * make it jump there; the midpoint of the jump changed H only in
       * the third digit.)  At t_0 the first interval's, first order.
       * Interpolating between intervals as for collocation shifted lambda
       * by half an interval, and made |H| on the kip-up about ten times
       * larger. */
      const double *m = mu + (k > 0 ? k - 1 : 0) * nx;
      for (int i = 0; i < nx; i++)
        l[i] = -m[i];
    } else if (k > 0 && k < ni) {
      /* Linear interpolation between the two interval midpoints: second
       * order also where the mesh is graded.  (The u-stationarity condition
       * weighs the two the other way round, a first-order average on a
       * graded mesh; using it would make the sign check below agree by
       * construction rather than by the solution's quality.) */
      double a = tau[k] - tau[k - 1], b = tau[k + 1] - tau[k];
      for (int i = 0; i < nx; i++)
        l[i] = -(b * mu[(k - 1) * nx + i] + a * mu[k * nx + i]) / (a + b);
    } else if (ni < 2) {
      for (int i = 0; i < nx; i++)
        l[i] = -mu[i];
    } else {
      /* End nodes: mu at the two nearest interval midpoints, extrapolated
       * linearly to the node (second order, like the interior). */
      size_t j0 = k == 0 ? 0 : ni - 1, j1 = k == 0 ? 1 : ni - 2;
      double m0 = 0.5 * (tau[j0] + tau[j0 + 1]);
      double m1 = 0.5 * (tau[j1] + tau[j1 + 1]);
      double s = (tau[k] - m0) / (m1 - m0);
      for (int i = 0; i < nx; i++)
        l[i] = -(mu[j0 * nx + i] + s * (mu[j1 * nx + i] - mu[j0 * nx + i]));
    }
  }
  for (size_t k = 0; k < n && (sw || H); k++) {
    double f[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
    const double *l = lam + k * nx;
    p->dynamics(p, d->x + k * nx, d->u + k * nu, f, fx, fu);
    for (int j = 0; sw && j < nu; j++) {
      double s = 0;
      for (int i = 0; i < nx; i++)
        s += l[i] * fu[i * nu + j];
      sw[k * nu + j] = s;
    }
    if (H) {
      double s = 1;
      for (int i = 0; i < nx; i++)
        s += l[i] * f[i];
      H[k] = s;
    }
  }
}

/* ---- arcs
 * -------------------------------------------------------------------- */

void direct_classify(const ocp *p, const direct_point *d, double frac,
                     int *cls) {
  int nu = p->nu;
  for (size_t k = 0; k < d->n; k++) {
    double lo[OCP_MAXU], hi[OCP_MAXU];
    p->bounds(p, d->x + k * p->nx, lo, hi, NULL, NULL);
    for (int j = 0; j < nu; j++) {
      double u = d->u[k * nu + j], tol = frac * (hi[j] - lo[j]);
      cls[k * nu + j] = u - lo[j] <= tol ? -1 : hi[j] - u <= tol ? 1 : 0;
    }
  }
}

/* The time between nodes ka < kb where sw_j changes sign (linear
 * interpolation), or their middle if it does not. */
static double switch_time(const direct_point *d, const double *sw, int nu,
                          int j, size_t ka, size_t kb) {
  for (size_t k = ka; k < kb; k++) {
    double s0 = sw[k * nu + j], s1 = sw[(k + 1) * nu + j];
    if ((s0 > 0) != (s1 > 0) && s0 != s1) {
      double a = s0 / (s0 - s1);
      return d->tf * (d->tau[k] + a * (d->tau[k + 1] - d->tau[k]));
    }
  }
  return 0.5 * d->tf * (d->tau[ka] + d->tau[kb]);
}

int direct_arcs(const ocp *p, const direct_point *d, const int *cls,
                const double *sw, int j, double max_ramp, double sing_tol,
                direct_arc *arcs, int cap) {
  int nu = p->nu, na = 0;
  size_t n = d->n;
  double swmax = 0;
  for (size_t k = 0; k < n; k++)
    swmax = fmax(swmax, fabs(sw[k * nu + j]));
  for (size_t k0 = 0; k0 < n;) {
    size_t k1 = k0;
    int c = cls[k0 * nu + j];
    while (k1 + 1 < n && cls[(k1 + 1) * nu + j] == c)
      k1++;
    /* A short interior run is the ramp of a switch (or a blip inside an
     * arc): it belongs to the arcs around it. */
    double span = d->tf * (d->tau[k1 + 1 < n ? k1 + 1 : k1] -
                           d->tau[k0 > 0 ? k0 - 1 : 0]);
    int ramp = c == 0 && span <= max_ramp && !(k0 == 0 && k1 + 1 == n);
    if (!ramp) {
      if (na > 0 && arcs[na - 1].cls == c) {
        arcs[na - 1].k1 = k1;
      } else if (na < cap) {
        direct_arc a = {c, 0, d->tf, k0, k1, 0};
        if (na > 0) {
          double ts =
              (c != 0 && arcs[na - 1].cls != 0)
                  ? switch_time(d, sw, nu, j, arcs[na - 1].k1, k0)
                  : 0.5 * d->tf * (d->tau[arcs[na - 1].k1] + d->tau[k0]);
          arcs[na - 1].t1 = a.t0 = ts;
        }
        arcs[na++] = a;
      }
    }
    k0 = k1 + 1;
  }
  for (int a = 0; a < na; a++)
    if (arcs[a].cls == 0) {
      double m = 0;
      for (size_t k = arcs[a].k0; k <= arcs[a].k1; k++)
        m = fmax(m, fabs(sw[k * nu + j]));
      arcs[a].singular = m <= sing_tol * swmax;
    }
  return na;
}

void direct_sign_agreement(const ocp *p, const direct_point *d, const int *cls,
                           const double *sw, double sw_floor, int *agree,
                           int *total) {
  int nu = p->nu, a = 0, t = 0;
  for (size_t k = 0; k < d->n; k++)
    for (int j = 0; j < nu; j++) {
      int c = cls[k * nu + j];
      double s = sw[k * nu + j];
      if (c == 0 || fabs(s) <= sw_floor)
        continue;
      t++;
      a += (c < 0 && s > 0) || (c > 0 && s < 0);
    }
  *agree = a;
  *total = t;
}
