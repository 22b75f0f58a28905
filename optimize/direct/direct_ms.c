#include "direct_ms.h"
#include "direct_par.h"

#include "kip_error.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdlib.h>
#include <string.h>

/* Sensitivity directions: x0 (nx), u0 (nu), u1 (nu), tf. */
enum { MS_MAXS = OCP_MAXX + 2 * OCP_MAXU + 1 };

/* One CVODES instance integrates every interval, with its sensitivities
 * (staggered corrector) when the NLP asks for a Jacobian and without
 * them (CVodeSensToggleOff) for the line search's defects.  The steps are
 * set by the state's error test alone, so both passes take the same steps
 * and the defects IPOPT sees are the ones its Jacobian differentiates.
 *
 * Why Adams with fixed-point iteration, not BDF with Newton: the model is
 * not stiff (the stops' spring, K = 1000 ft-lb/rad on inertias of ~5
 * slug ft^2, rings with a period of ~0.4 s, far longer than the steps), so
 * the variable-order Adams method reaches high order in few steps and the
 * corrector needs no Newton matrix; fused vector operations cut the
 * per-vector overhead on the 11 short (length 6) sensitivity vectors.  In
 * the measurements that chose it an interval cost several times less than
 * with BDF and Newton (make bench, tests/bench_direct.sh, times the
 * method).  A stiffer stop (K in limits.ini) makes CVODES shorten its
 * steps: slower, still correct. */
typedef struct ms_cvodes {
  SUNContext ctx;
  void *cv;
  N_Vector y, *yS;
  SUNNonlinearSolver nls, nls_sens;
} ms_cvodes;

struct direct_ms {
  const ocp *p;
  int nx, nu, ns;
  ms_cvodes cvs;
  /* the current interval */
  const double *u0, *u1;
  double tf, D;
  /* f, f_x, f_u at (s, x): the staggered corrector calls cv_sens once per
   * fixed-point iteration at the same converged state */
  int lin_ok;
  double lin_s, lin_x[OCP_MAXX], lin_f[OCP_MAXX], lin_fx[OCP_MAXX * OCP_MAXX],
      lin_fu[OCP_MAXX * OCP_MAXU];
  double rtol;
  direct_ms *worker[DIRECT_PAR_MAX_THREADS]; /* direct_ms_instance's */
};

static void control_at(const direct_ms *m, double s, double *u) {
  for (int j = 0; j < m->nu; j++)
    u[j] = (1 - s) * m->u0[j] + s * m->u1[j];
}

/* In the interval's normalized time s in [0, 1]: x' = h f(x, u(s)). */
static int cv_rhs(sunrealtype s, N_Vector y, N_Vector yd, void *ud) {
  direct_ms *m = ud;
  double u[OCP_MAXU], h = m->tf * m->D, *xd = N_VGetArrayPointer(yd);
  control_at(m, s, u);
  m->p->dynamics(m->p, N_VGetArrayPointer(y), u, xd, NULL, NULL);
  for (int i = 0; i < m->nx; i++)
    xd[i] *= h;
  return 0;
}

/* S_q' = h (f_x S_q + f_u du/dp_q) + D f [p_q = tf], with the directions
 * x0 (nx), u0 (nu: du/dp = 1 - s), u1 (nu: s), tf. */
static int cv_sens(int ns, sunrealtype s, N_Vector y, N_Vector yd, N_Vector *yS,
                   N_Vector *ySd, void *ud, N_Vector t1, N_Vector t2) {
  direct_ms *m = ud;
  int nx = m->nx, nu = m->nu;
  double u[OCP_MAXU], h = m->tf * m->D;
  const double *x = N_VGetArrayPointer(y);
  if (!m->lin_ok || s != m->lin_s || memcmp(x, m->lin_x, nx * sizeof *x)) {
    control_at(m, s, u);
    m->p->dynamics(m->p, x, u, m->lin_f, m->lin_fx, m->lin_fu);
    memcpy(m->lin_x, x, nx * sizeof *x);
    m->lin_s = s;
    m->lin_ok = 1;
  }
  const double *f = m->lin_f, *fx = m->lin_fx, *fu = m->lin_fu;
  for (int q = 0; q < ns; q++) {
    const double *S = N_VGetArrayPointer(yS[q]);
    double *Sd = N_VGetArrayPointer(ySd[q]);
    for (int i = 0; i < nx; i++) {
      double v = 0;
      for (int k = 0; k < nx; k++)
        v += fx[i * nx + k] * S[k];
      if (q >= nx && q < nx + nu)
        v += fu[i * nu + (q - nx)] * (1 - s);
      else if (q >= nx + nu && q < nx + 2 * nu)
        v += fu[i * nu + (q - nx - nu)] * s;
      Sd[i] = h * v + (q == ns - 1 ? m->D * f[i] : 0);
    }
  }
  return 0;
}

static void cvodes_free(ms_cvodes *c) {
  if (c->cv)
    CVodeFree(&c->cv);
  if (c->nls)
    SUNNonlinSolFree(c->nls);
  if (c->nls_sens)
    SUNNonlinSolFree(c->nls_sens);
  if (c->yS)
    N_VDestroyVectorArray(c->yS, MS_MAXS);
  if (c->y)
    N_VDestroy(c->y);
  if (c->ctx)
    SUNContext_Free(&c->ctx);
  memset(c, 0, sizeof *c);
}

static int cvodes_create(ms_cvodes *c, direct_ms *m, double rtol) {
  memset(c, 0, sizeof *c);
  if (SUNContext_Create(NULL, &c->ctx))
    return kip_error(KIP_ENUMERIC, "SUNContext_Create failed");
  c->y = N_VNew_Serial(m->nx, c->ctx);
  /* before cloning, so that the sensitivity vectors inherit it */
  if (c->y && N_VEnableFusedOps_Serial(c->y, SUNTRUE))
    return kip_error(KIP_ENUMERIC, "N_VEnableFusedOps_Serial failed");
  c->yS = c->y ? N_VCloneVectorArray(MS_MAXS, c->y) : NULL;
  c->nls = c->y ? SUNNonlinSol_FixedPoint(c->y, 0, c->ctx) : NULL;
  c->nls_sens =
      c->y ? SUNNonlinSol_FixedPointSens(m->ns, c->y, 0, c->ctx) : NULL;
  c->cv = CVodeCreate(CV_ADAMS, c->ctx);
  if (!c->y || !c->yS || !c->nls || !c->nls_sens || !c->cv)
    return kip_error(KIP_ESYSTEM, "out of memory (CVODES)");
  N_VConst(0, c->y);
  for (int q = 0; q < m->ns; q++)
    N_VConst(0, c->yS[q]);
  double abstolS[MS_MAXS];
  for (int q = 0; q < m->ns; q++)
    abstolS[q] = rtol;
  int flag;
  if ((flag = CVodeInit(c->cv, cv_rhs, 0, c->y)) ||
      (flag = CVodeSStolerances(c->cv, rtol, rtol)) ||
      (flag = CVodeSetUserData(c->cv, m)) ||
      (flag = CVodeSetMaxNumSteps(c->cv, 100000)) ||
      (flag = CVodeSetNonlinearSolver(c->cv, c->nls)) ||
      (flag = CVodeSensInit(c->cv, m->ns, CV_STAGGERED, cv_sens, c->yS)) ||
      (flag = CVodeSensSStolerances(c->cv, rtol, abstolS)) ||
      (flag = CVodeSetNonlinearSolverSensStg(c->cv, c->nls_sens)) ||
      /* the steps are the state's: its error test alone sets them */
      (flag = CVodeSetSensErrCon(c->cv, SUNFALSE)))
    return kip_error(KIP_ENUMERIC, "CVODES setup failed (flag %d)", flag);
  return KIP_OK;
}

/* x(s_end) from x0 and, when S is not NULL, S(s_end) (S(0) = [I 0]). */
static int cvodes_interval(direct_ms *m, const double *x0, double s_end,
                           double *x, double *S) {
  ms_cvodes *c = &m->cvs;
  int nx = m->nx, ns = m->ns;
  memcpy(N_VGetArrayPointer(c->y), x0, sizeof(double) * nx);
  for (int q = 0; q < ns; q++) {
    double *v = N_VGetArrayPointer(c->yS[q]);
    for (int i = 0; i < nx; i++)
      v[i] = q == i;
  }
  sunrealtype t;
  int flag;
  if ((flag = CVodeReInit(c->cv, 0, c->y)) ||
      (flag = S ? CVodeSensReInit(c->cv, CV_STAGGERED, c->yS)
                : CVodeSensToggleOff(c->cv)) ||
      (flag = CVodeSetStopTime(c->cv, s_end)) ||
      (flag = CVode(c->cv, s_end, c->y, &t, CV_NORMAL)) < 0 ||
      (S && (flag = CVodeGetSens(c->cv, &t, c->yS))))
    return kip_error(KIP_ENUMERIC,
                     "CVODES failed on a shooting interval (flag %d)", flag);
  memcpy(x, N_VGetArrayPointer(c->y), sizeof(double) * nx);
  if (!S)
    return KIP_OK;
  for (int q = 0; q < ns; q++) {
    const double *v = N_VGetArrayPointer(c->yS[q]);
    for (int i = 0; i < nx; i++)
      S[i * ns + q] = v[i];
  }
  return KIP_OK;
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
  int st = cvodes_create(&m->cvs, m, rtol);
  if (st) {
    direct_ms_free(m);
    return st;
  }
  *out = m;
  return KIP_OK;
}

void direct_ms_free(direct_ms *m) {
  if (!m)
    return;
  for (int i = 1; i < DIRECT_PAR_MAX_THREADS; i++)
    direct_ms_free(m->worker[i]);
  cvodes_free(&m->cvs);
  free(m);
}

int direct_ms_instance(direct_ms *m, int i, direct_ms **out) {
  if (i <= 0 || i >= DIRECT_PAR_MAX_THREADS) {
    *out = m;
    return KIP_OK;
  }
  int st =
      m->worker[i] ? KIP_OK : direct_ms_create(&m->worker[i], m->p, m->rtol);
  *out = m->worker[i];
  return st;
}

int direct_ms_state_at(direct_ms *m, const double *x0, const double *u0,
                       const double *u1, double tf, double D, double a,
                       double *x) {
  m->u0 = u0, m->u1 = u1, m->tf = tf, m->D = D, m->lin_ok = 0;
  return cvodes_interval(m, x0, a, x, NULL);
}

int direct_ms_defect(direct_ms *m, const double *x0, const double *u0,
                     const double *x1, const double *u1, double tf, double D,
                     double *defect, double *J) {
  int nx = m->nx, nu = m->nu, ns = m->ns;
  m->u0 = u0, m->u1 = u1, m->tf = tf, m->D = D, m->lin_ok = 0;
  double x[OCP_MAXX], S[OCP_MAXX * MS_MAXS];
  int st = cvodes_interval(m, x0, 1, x, J ? S : NULL);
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
