#include "direct_ms.h"

#include "kip_error.h"
#include "kip_ode.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdlib.h>
#include <string.h>

/* Sensitivity directions: x0 (nx), u0 (nu), u1 (nu), tf. */
enum { MS_MAXS = OCP_MAXX + 2 * OCP_MAXU + 1 };

/* CVODES forward sensitivities (staggered corrector): the sensitivity
 * systems share the state's 6 x 6 Newton matrix, where integrating
 * (x, S) as one 72-equation system factored a 72 x 72 matrix (twenty
 * times the cost of an interval). */
typedef struct ms_cvodes {
  SUNContext ctx;
  void *cv;
  N_Vector y, *yS;
  SUNMatrix A;
  SUNLinearSolver LS;
} ms_cvodes;

struct direct_ms {
  const ocp *p;
  int nx, nu, ns;
  kip_ode *plain; /* the state alone (defects only) */
  ms_cvodes cvs;  /* the state and its sensitivities */
  /* the current interval */
  const double *u0, *u1;
  double tf, D;
};

static void control_at(const direct_ms *m, double s, double *u) {
  for (int j = 0; j < m->nu; j++)
    u[j] = (1 - s) * m->u0[j] + s * m->u1[j];
}

/* In the interval's normalized time s in [0, 1]: x' = h f(x, u(s)). */
static int rhs_plain(double s, const double *x, double *xd, void *ud) {
  direct_ms *m = ud;
  double u[OCP_MAXU], h = m->tf * m->D;
  control_at(m, s, u);
  m->p->dynamics(m->p, x, u, xd, NULL, NULL);
  for (int i = 0; i < m->nx; i++)
    xd[i] *= h;
  return 0;
}

static int jac_plain(double s, const double *x, double *J, void *ud) {
  direct_ms *m = ud;
  double u[OCP_MAXU], f[OCP_MAXX], h = m->tf * m->D;
  control_at(m, s, u);
  m->p->dynamics(m->p, x, u, f, J, NULL);
  for (int i = 0; i < m->nx * m->nx; i++)
    J[i] *= h;
  return 0;
}

static int cv_rhs(sunrealtype s, N_Vector y, N_Vector yd, void *ud) {
  return rhs_plain(s, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), ud);
}

static int cv_jac(sunrealtype s, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                  N_Vector t1, N_Vector t2, N_Vector t3) {
  direct_ms *m = ud;
  int nx = m->nx;
  double Jr[OCP_MAXX * OCP_MAXX];
  jac_plain(s, N_VGetArrayPointer(y), Jr, ud);
  for (int i = 0; i < nx; i++)
    for (int k = 0; k < nx; k++)
      SM_ELEMENT_D(J, i, k) = Jr[i * nx + k];
  return 0;
}

/* S_q' = h (f_x S_q + f_u du/dp_q) + D f [p_q = tf], with the directions
 * x0 (nx), u0 (nu: du/dp = 1 - s), u1 (nu: s), tf. */
static int cv_sens(int ns, sunrealtype s, N_Vector y, N_Vector yd, N_Vector *yS,
                   N_Vector *ySd, void *ud, N_Vector t1, N_Vector t2) {
  direct_ms *m = ud;
  int nx = m->nx, nu = m->nu;
  double u[OCP_MAXU], f[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX],
      fu[OCP_MAXX * OCP_MAXU], h = m->tf * m->D;
  control_at(m, s, u);
  m->p->dynamics(m->p, N_VGetArrayPointer(y), u, f, fx, fu);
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
  if (c->yS)
    N_VDestroyVectorArray(c->yS, OCP_MAXX + 2 * OCP_MAXU + 1);
  if (c->LS)
    SUNLinSolFree(c->LS);
  if (c->A)
    SUNMatDestroy(c->A);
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
  c->yS = c->y ? N_VCloneVectorArray(OCP_MAXX + 2 * OCP_MAXU + 1, c->y) : NULL;
  c->A = SUNDenseMatrix(m->nx, m->nx, c->ctx);
  c->LS = c->y && c->A ? SUNLinSol_Dense(c->y, c->A, c->ctx) : NULL;
  c->cv = CVodeCreate(CV_BDF, c->ctx);
  if (!c->y || !c->yS || !c->A || !c->LS || !c->cv)
    return kip_error(KIP_ESYSTEM, "out of memory (CVODES)");
  N_VConst(0, c->y);
  for (int q = 0; q < m->ns; q++)
    N_VConst(0, c->yS[q]);
  double abstolS[OCP_MAXX + 2 * OCP_MAXU + 1];
  for (int q = 0; q < m->ns; q++)
    abstolS[q] = rtol;
  int flag;
  if ((flag = CVodeInit(c->cv, cv_rhs, 0, c->y)) ||
      (flag = CVodeSStolerances(c->cv, rtol, rtol)) ||
      (flag = CVodeSetUserData(c->cv, m)) ||
      (flag = CVodeSetMaxNumSteps(c->cv, 100000)) ||
      (flag = CVodeSetLinearSolver(c->cv, c->LS, c->A)) ||
      (flag = CVodeSetJacFn(c->cv, cv_jac)) ||
      (flag = CVodeSensInit(c->cv, m->ns, CV_STAGGERED, cv_sens, c->yS)) ||
      (flag = CVodeSensSStolerances(c->cv, rtol, abstolS)) ||
      /* the steps are the state's: its error test alone sets them */
      (flag = CVodeSetSensErrCon(c->cv, SUNFALSE)))
    return kip_error(KIP_ENUMERIC, "CVODES setup failed (flag %d)", flag);
  return KIP_OK;
}

/* x(1) and S(1) from x0 (S(0) = [I 0]). */
static int cvodes_interval(direct_ms *m, const double *x0, double *x,
                           double *S) {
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
      (flag = CVodeSensReInit(c->cv, CV_STAGGERED, c->yS)) ||
      (flag = CVodeSetStopTime(c->cv, 1)) ||
      (flag = CVode(c->cv, 1, c->y, &t, CV_NORMAL)) < 0 ||
      (flag = CVodeGetSens(c->cv, &t, c->yS)))
    return kip_error(KIP_ENUMERIC,
                     "CVODES failed on a shooting interval (flag %d)", flag);
  memcpy(x, N_VGetArrayPointer(c->y), sizeof(double) * nx);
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
  kip_ode_opts o = {KIP_ODE_BDF, rtol, rtol, 0, 100000};
  int st = kip_ode_create(&m->plain, m->nx, rhs_plain, jac_plain, m, &o);
  if (!st)
    st = cvodes_create(&m->cvs, m, rtol);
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
  kip_ode_free(m->plain);
  cvodes_free(&m->cvs);
  free(m);
}

int direct_ms_defect(direct_ms *m, const double *x0, const double *u0,
                     const double *x1, const double *u1, double tf, double D,
                     double *defect, double *J) {
  int nx = m->nx, nu = m->nu, ns = m->ns;
  m->u0 = u0, m->u1 = u1, m->tf = tf, m->D = D;
  double x[OCP_MAXX], S[OCP_MAXX * MS_MAXS];
  int st;
  if (J) {
    st = cvodes_interval(m, x0, x, S);
  } else {
    memcpy(x, x0, sizeof(double) * nx);
    if (!(st = kip_ode_start(m->plain, 0, x)) &&
        !(st = kip_ode_set_stop(m->plain, 1)))
      st = kip_ode_advance(m->plain, 1, x);
  }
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
