#include "direct_ms.h"
#include "direct_rk.h"

#include "kip_error.h"

#include <stdlib.h>
#include <string.h>

/* Sensitivity directions: x0 (nx), then the parameters u0 (nu), u1 (nu),
 * tf. */
enum { MS_MAXS = OCP_MAXX + 2 * OCP_MAXU + 1 };

/* Each interval is integrated by direct_rk (an explicit 5(4) pair with its
 * sensitivities by internal differentiation, direct_rk.h says why) from a
 * fresh start: the defect is a function of the interval's variables alone,
 * and direct_ms holds no state while integrating, so one instance serves
 * every thread.  The model is not stiff (the stops' spring, K = 1000
 * ft-lb/rad on inertias of ~5 slug ft^2, rings with a period of ~0.4 s,
 * far longer than the steps), so an explicit method's steps are set by
 * accuracy, not stability.  A stiffer stop (K in limits.ini) makes the
 * steps shorter: slower, still correct. */
struct direct_ms {
  const ocp *p;
  int nx, nu, ns;
  double rtol;
};

/* The current interval: its controls' ends, t_f and normalized length. */
typedef struct ms_interval {
  const direct_ms *m;
  const double *u0, *u1;
  double tf, D;
} ms_interval;

/* In the interval's normalized time s in [0, 1]: x' = h f(x, u(s)), h =
 * tf D, with u linear from u0 to u1; the parameters' columns are u0 (du/dp
 * = 1 - s), u1 (s) and tf (D f = xd / tf).  The Jacobians are asked for
 * with xd known (direct_rk.h), so the model is evaluated without f then. */
static void ms_rhs(void *ud, double s, const double *x, double *xd, double *fy,
                   double *fp) {
  const ms_interval *iv = ud;
  const direct_ms *m = iv->m;
  int nx = m->nx, nu = m->nu, np = 2 * nu + 1;
  double u[OCP_MAXU], h = iv->tf * iv->D, fu[OCP_MAXX * OCP_MAXU];
  for (int j = 0; j < nu; j++)
    u[j] = (1 - s) * iv->u0[j] + s * iv->u1[j];
  if (!fy) {
    m->p->dynamics(m->p, x, u, xd, NULL, NULL);
    for (int i = 0; i < nx; i++)
      xd[i] *= h;
    return;
  }
  m->p->dynamics(m->p, x, u, NULL, fy, fu);
  for (int i = 0; i < nx; i++) {
    for (int k = 0; k < nx; k++)
      fy[i * nx + k] *= h;
    for (int j = 0; j < nu; j++) {
      fp[i * np + j] = h * fu[i * nu + j] * (1 - s);
      fp[i * np + nu + j] = h * fu[i * nu + j] * s;
    }
    fp[i * np + 2 * nu] = xd[i] / iv->tf;
  }
}

/* x(s_end) from x0 and, when S is not NULL, S(s_end) (nx x ns, S(0) = [I 0]).
 * At most 100000 steps, CVODES's limit before. */
static int ms_integrate(const ms_interval *iv, const double *x0, double s_end,
                        double *x, double *S) {
  const direct_ms *m = iv->m;
  int nx = m->nx, ns = m->ns;
  memcpy(x, x0, sizeof(double) * nx);
  if (S)
    for (int i = 0; i < nx; i++)
      for (int q = 0; q < ns; q++)
        S[i * ns + q] = q == i;
  int st = direct_rk_solve(ms_rhs, (void *)iv, nx, ns - nx, m->rtol, m->rtol,
                           100000, s_end, x, S, NULL);
  return st ? kip_error(KIP_ENUMERIC, "a shooting interval: %s",
                        kip_error_message())
            : KIP_OK;
}

int direct_ms_create(direct_ms **out, const ocp *p, double rtol) {
  direct_ms *m = calloc(1, sizeof *m);
  if (!m)
    return kip_error(KIP_ESYSTEM, "out of memory");
  m->p = p;
  m->nx = p->nx;
  m->nu = p->nu;
  m->ns = p->nx + 2 * p->nu + 1;
  m->rtol = rtol;
  *out = m;
  return KIP_OK;
}

void direct_ms_free(direct_ms *m) {
  free(m);
}

int direct_ms_instance(direct_ms *m, int i, direct_ms **out) {
  (void)i;
  *out = m;
  return KIP_OK;
}

int direct_ms_state_at(direct_ms *m, const double *x0, const double *u0,
                       const double *u1, double tf, double D, double a,
                       double *x) {
  ms_interval iv = {m, u0, u1, tf, D};
  return ms_integrate(&iv, x0, a, x, NULL);
}

int direct_ms_defect(direct_ms *m, const double *x0, const double *u0,
                     const double *x1, const double *u1, double tf, double D,
                     double *defect, double *J) {
  int nx = m->nx, nu = m->nu, ns = m->ns;
  ms_interval iv = {m, u0, u1, tf, D};
  double x[OCP_MAXX], S[OCP_MAXX * MS_MAXS];
  int st = ms_integrate(&iv, x0, 1, x, J ? S : NULL);
  if (st)
    return st;
  for (int i = 0; i < nx; i++)
    defect[i] = x1[i] - x[i];
  if (!J)
    return KIP_OK;
  /* columns x0 (nx), u0 (nu), x1 (nx), u1 (nu), tf */
  int nw = 2 * (nx + nu) + 1;
  for (int i = 0; i < nx; i++) {
    double *row = J + i * nw;
    for (int k = 0; k < nx; k++) {
      row[k] = -S[i * ns + k];
      row[nx + nu + k] = i == k ? 1 : 0;
    }
    for (int j = 0; j < nu; j++) {
      row[nx + j] = -S[i * ns + nx + j];
      row[2 * nx + nu + j] = -S[i * ns + nx + nu + j];
    }
    row[nw - 1] = -S[i * ns + ns - 1];
  }
  return KIP_OK;
}
