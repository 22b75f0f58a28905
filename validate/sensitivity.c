/* propagate_sensitivity (propagate.h): the computed phi's sd to first
 * order, by CVODES forward sensitivities.
 *
 * On segment k (samples i0..i1, L of them) the parameters are the
 * perturbations the Monte Carlo draws: of phi and its rate at the restart
 * (which start phi and, through p = a1 phi' + a2 theta' + a3 psi', the
 * momentum), and of theta, theta', psi, psi' at each of the L samples
 * (which move the Hermite interpolants between them), 2 + 4 L in all.  The
 * sensitivities s_q = d(phi, p) / d param_q obey s_q' = J s_q + df/dparam_q,
 * J the verification model's Jacobian and df/dparam_q the model's
 * derivative in the prescribed angles (central differences, step
 * SENS_FD_STEP) times the Hermite basis function of that sample; CVODES
 * integrates them with the state (Adams, fixed-point iterations, staggered,
 * each sensitivity under the state's tolerances).  Then Var phi(t_j) =
 * s(t_j)^T Sigma s(t_j), Sigma the parameters' covariance from the error
 * processes (unc_process_cov_rows), and Var(phi - measured phi) subtracts
 * twice the covariance with the measured phi's error and adds its
 * variance. */
#include "propagate.h"

#include "kip_error.h"
#include "kip_hermite.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SENS_FD_STEP 1e-6 /* rad and rad/s: central differences in q */

typedef struct {
  const propagate_input *in;
  kip_hermite th, ps;
  size_t i0, L; /* the segment's first sample and its length */
} sens_ctx;

/* (phi', p') at phi, p for prescribed q = (theta, theta', psi, psi'). */
static void sens_f(const propagate_input *in, double phi, double p,
                   const double q[4], double f[2]) {
  const kip_consts *c = in->c;
  double M[3][3];
  kip_mass_matrix(c, q[0], q[2], M);
  double rate = (p - M[0][1] * q[1] - M[0][2] * q[3]) / M[0][0];
  double fr = in->coulomb > 0.0
                  ? in->coulomb * tanh(rate / in->friction_rate_eps)
                  : 0.0;
  f[0] = rate;
  f[1] = -((c->M + c->N) * sin(phi) + (c->V + c->W) * sin(phi + q[0]) +
           c->R * sin(phi + q[0] + q[2])) -
         fr;
}

static void sens_q(sens_ctx *s, double t, double q[4]) {
  q[0] = kip_hermite_eval(&s->th, t, &q[1]);
  q[2] = kip_hermite_eval(&s->ps, t, &q[3]);
}

static int sens_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud) {
  sens_ctx *s = ud;
  double q[4], *yy = N_VGetArrayPointer(y);
  sens_q(s, t, q);
  sens_f(s->in, yy[0], yy[1], q, N_VGetArrayPointer(ydot));
  return 0;
}

/* The Hermite basis at t of the interval [a, a + 1]: d value / d node
 * value and rate, d rate / d the same (kip_hermite.c's basis). */
static size_t sens_basis(const sens_ctx *s, double t, double hv[4],
                         double hr[4]) {
  const double *tt = s->in->t;
  size_t a = s->th.last; /* the interval the last evaluation found */
  double dt = tt[a + 1] - tt[a], x = (t - tt[a]) / dt, x2 = x * x, x3 = x2 * x;
  hv[0] = 2 * x3 - 3 * x2 + 1, hv[1] = (x3 - 2 * x2 + x) * dt;
  hv[2] = -2 * x3 + 3 * x2, hv[3] = (x3 - x2) * dt;
  hr[0] = (6 * x2 - 6 * x) / dt, hr[1] = 3 * x2 - 4 * x + 1;
  hr[2] = (-6 * x2 + 6 * x) / dt, hr[3] = 3 * x2 - 2 * x;
  return a;
}

static int sens_rhs_s(int ns, sunrealtype t, N_Vector y, N_Vector ydot,
                      N_Vector *yS, N_Vector *ySdot, void *ud, N_Vector tmp1,
                      N_Vector tmp2) {
  sens_ctx *s = ud;
  const propagate_input *in = s->in;
  double q[4], *yy = N_VGetArrayPointer(y), f0[2], fp[2], fm[2];
  sens_q(s, t, q);
  /* J by central differences in phi and p (the model is smooth) */
  double J[2][2], dfq[2][4];
  for (int b = 0; b < 2; b++) {
    double h = SENS_FD_STEP * fmax(1.0, fabs(yy[b])), yp[2] = {yy[0], yy[1]},
           ym[2] = {yy[0], yy[1]};
    yp[b] += h, ym[b] -= h;
    sens_f(in, yp[0], yp[1], q, fp);
    sens_f(in, ym[0], ym[1], q, fm);
    J[0][b] = (fp[0] - fm[0]) / (2 * h);
    J[1][b] = (fp[1] - fm[1]) / (2 * h);
  }
  for (int b = 0; b < 4; b++) {
    double qp[4], qm[4];
    memcpy(qp, q, sizeof qp);
    memcpy(qm, q, sizeof qm);
    double h = SENS_FD_STEP * fmax(1.0, fabs(q[b]));
    qp[b] += h, qm[b] -= h;
    sens_f(in, yy[0], yy[1], qp, fp);
    sens_f(in, yy[0], yy[1], qm, fm);
    dfq[0][b] = (fp[0] - fm[0]) / (2 * h);
    dfq[1][b] = (fp[1] - fm[1]) / (2 * h);
  }
  (void)f0;
  for (int k = 0; k < ns; k++) {
    const double *v = N_VGetArrayPointer(yS[k]);
    double *w = N_VGetArrayPointer(ySdot[k]);
    w[0] = J[0][0] * v[0] + J[0][1] * v[1];
    w[1] = J[1][0] * v[0] + J[1][1] * v[1];
  }
  /* the forcing: only the interval's two samples move q at t */
  double hv[4], hr[4];
  size_t a = sens_basis(s, t, hv, hr);
  for (int e = 0; e < 2; e++) { /* sample a, a + 1 */
    size_t node = a + (size_t)e;
    if (node < s->i0 || node >= s->i0 + s->L)
      continue;
    size_t base = 2 + 4 * (node - s->i0);
    /* d q / d(dtheta, dtheta', dpsi, dpsi') at this sample */
    double dq[4][4] = {{hv[2 * e], hr[2 * e], 0, 0},
                       {hv[2 * e + 1], hr[2 * e + 1], 0, 0},
                       {0, 0, hv[2 * e], hr[2 * e]},
                       {0, 0, hv[2 * e + 1], hr[2 * e + 1]}};
    for (int pq = 0; pq < 4; pq++) {
      double *w = N_VGetArrayPointer(ySdot[base + (size_t)pq]);
      for (int r = 0; r < 2; r++)
        for (int b = 0; b < 4; b++)
          w[r] += dfq[r][b] * dq[pq][b];
    }
  }
  (void)ydot;
  (void)tmp1;
  (void)tmp2;
  return 0;
}

/* The initial sensitivities: phi0 = phi(t0) + dphi; p0 = a1 (phi' +
 * dphi') + a2 (theta' + dtheta') + a3 (psi' + dpsi') with a_i at the
 * perturbed theta, psi of sample i0. */
static void sens_initial(const propagate_input *in, size_t i0, N_Vector *yS,
                         int ns) {
  for (int k = 0; k < ns; k++)
    N_VConst(0.0, yS[k]);
  N_VGetArrayPointer(yS[0])[0] = 1.0;
  double th = in->val[PROP_THETA][i0], ps = in->val[PROP_PSI][i0];
  double rates[3] = {in->rate[PROP_PHI][i0], in->rate[PROP_THETA][i0],
                     in->rate[PROP_PSI][i0]};
  double M[3][3];
  kip_mass_matrix(in->c, th, ps, M);
  N_VGetArrayPointer(yS[1])[1] = M[0][0];
  N_VGetArrayPointer(yS[3])[1] = M[0][1];   /* dtheta' */
  N_VGetArrayPointer(yS[5])[1] = M[0][2];   /* dpsi' */
  for (int which = 0; which < 2; which++) { /* dtheta, dpsi */
    double h = SENS_FD_STEP, Mp[3][3], Mm[3][3];
    kip_mass_matrix(in->c, th + (which == 0 ? h : 0), ps + (which ? h : 0), Mp);
    kip_mass_matrix(in->c, th - (which == 0 ? h : 0), ps - (which ? h : 0), Mm);
    double d = 0.0;
    for (int b = 0; b < 3; b++)
      d += (Mp[0][b] - Mm[0][b]) / (2 * h) * rates[b];
    N_VGetArrayPointer(yS[which == 0 ? 2 : 4])[1] = d;
  }
}

/* Sigma: the 2 + 4 L parameters' covariance. */
static int sens_sigma(const propagate_input *in, size_t i0, size_t L,
                      double *S) {
  const size_t np = 2 + 4 * L;
  double(*c)[2][2] = malloc(L * sizeof *c);
  if (!c)
    return kip_error(KIP_ESYSTEM, "out of memory");
  memset(S, 0, np * np * sizeof *S);
  /* phi and its rate at the restart: lag 0 */
  unc_process_cov_rows(&in->proc[PROP_PHI], i0, i0, c);
  double sp[2] = {in->sd_val[PROP_PHI][i0], in->sd_rate[PROP_PHI][i0]};
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++)
      S[a * np + b] = sp[a] * sp[b] * c[0][a][b];
  for (int ang = PROP_THETA; ang <= PROP_PSI; ang++) {
    size_t off = 2 + (ang == PROP_THETA ? 0 : 2);
    const double *sv = in->sd_val[ang], *sr = in->sd_rate[ang];
    for (size_t i = 0; i < L; i++) {
      unc_process_cov_rows(&in->proc[ang], i0 + i, i0 + L - 1, c);
      for (size_t j = i; j < L; j++)
        for (int a = 0; a < 2; a++)     /* at sample j */
          for (int b = 0; b < 2; b++) { /* at sample i */
            double sa = a ? sr[i0 + j] : sv[i0 + j];
            double sb = b ? sr[i0 + i] : sv[i0 + i];
            size_t r = off + 4 * j + (size_t)a, q = off + 4 * i + (size_t)b;
            double v = sa * sb * c[j - i][a][b];
            S[r * np + q] = v;
            S[q * np + r] = v;
          }
    }
  }
  free(c);
  return KIP_OK;
}

static int sens_segment(const propagate_input *in, int k,
                        propagate_output *out) {
  const size_t i0 = in->start[k], i1 = in->end[k], L = i1 - i0 + 1;
  const int ns = (int)(2 + 4 * L);
  sens_ctx s = {.in = in, .i0 = i0, .L = L};
  kip_hermite_init(&s.th, in->t, in->val[PROP_THETA], in->rate[PROP_THETA],
                   in->n);
  kip_hermite_init(&s.ps, in->t, in->val[PROP_PSI], in->rate[PROP_PSI], in->n);
  SUNContext ctx = NULL;
  void *cv = NULL;
  N_Vector y = NULL, *yS = NULL;
  SUNNonlinearSolver nls = NULL, nlss = NULL;
  double *S = malloc((size_t)ns * (size_t)ns * sizeof *S);
  double *sv = malloc((size_t)ns * sizeof *sv),
         *w = malloc((size_t)ns * sizeof *w);
  double(*cphi)[2][2] = malloc(L * sizeof *cphi);
  int st = S && sv && w && cphi ? sens_sigma(in, i0, L, S)
                                : kip_error(KIP_ESYSTEM, "out of memory");
  if (!st && SUNContext_Create(NULL, &ctx))
    st = kip_error(KIP_ENUMERIC, "SUNContext_Create failed");
  if (!st) {
    y = N_VNew_Serial(2, ctx);
    yS = y ? N_VCloneVectorArray(ns, y) : NULL;
    nls = y ? SUNNonlinSol_FixedPoint(y, 0, ctx) : NULL;
    nlss = y ? SUNNonlinSol_FixedPointSens(ns, y, 0, ctx) : NULL;
    cv = CVodeCreate(CV_ADAMS, ctx);
    if (!y || !yS || !nls || !nlss || !cv)
      st = kip_error(KIP_ESYSTEM, "out of memory (CVODES)");
  }
  double phi0 = in->val[PROP_PHI][i0];
  if (!st) {
    double M[3][3];
    kip_mass_matrix(in->c, in->val[PROP_THETA][i0], in->val[PROP_PSI][i0], M);
    double *yy = N_VGetArrayPointer(y);
    yy[0] = phi0;
    yy[1] = M[0][0] * in->rate[PROP_PHI][i0] +
            M[0][1] * in->rate[PROP_THETA][i0] +
            M[0][2] * in->rate[PROP_PSI][i0];
    sens_initial(in, i0, yS, ns);
    double *abstolS = malloc((size_t)ns * sizeof *abstolS);
    for (int q = 0; abstolS && q < ns; q++)
      abstolS[q] = in->ode->atol;
    int flag = !abstolS;
    if (!flag)
      flag = CVodeInit(cv, sens_rhs, in->t[i0], y) ||
             CVodeSStolerances(cv, in->ode->rtol, in->ode->atol) ||
             CVodeSetUserData(cv, &s) || CVodeSetMaxNumSteps(cv, 500000) ||
             CVodeSetNonlinearSolver(cv, nls) ||
             CVodeSensInit(cv, ns, CV_STAGGERED, sens_rhs_s, yS) ||
             CVodeSensSStolerances(cv, in->ode->rtol, abstolS) ||
             CVodeSetNonlinearSolverSensStg(cv, nlss) ||
             CVodeSetSensErrCon(cv, SUNTRUE) || CVodeSetStopTime(cv, in->t[i1]);
    free(abstolS);
    if (flag)
      st = kip_error(KIP_ENUMERIC, "CVODES sensitivities: setup failed");
  }
  if (!st)
    unc_process_cov_rows(&in->proc[PROP_PHI], i0, i1, cphi);
  for (size_t j = i0; !st && j <= i1; j++) {
    sunrealtype tr;
    if (j > i0 && (CVode(cv, in->t[j], y, &tr, CV_NORMAL) < 0 ||
                   CVodeGetSens(cv, &tr, yS) < 0)) {
      st = kip_error(KIP_ENUMERIC, "CVODES sensitivities failed at t = %g",
                     in->t[j]);
      break;
    }
    for (int q = 0; q < ns; q++)
      sv[q] = N_VGetArrayPointer(yS[q])[0];
    double var = 0.0;
    for (int q = 0; q < ns; q++) {
      double a = 0.0;
      for (int r = 0; r < ns; r++)
        a += S[(size_t)q * (size_t)ns + (size_t)r] * sv[r];
      var += sv[q] * a;
    }
    /* the measured phi's error at j and its covariance with the restart's
     * perturbations of phi and its rate */
    double sj = in->sd_val[PROP_PHI][j];
    double cov = sv[0] * in->sd_val[PROP_PHI][i0] * sj * cphi[j - i0][0][0] +
                 sv[1] * in->sd_rate[PROP_PHI][i0] * sj * cphi[j - i0][0][1];
    out->comp_sd[k][j] = sqrt(fmax(var, 0.0));
    out->err_sd[k][j] = sqrt(fmax(var - 2.0 * cov + sj * sj, 0.0));
  }
  if (cv)
    CVodeFree(&cv);
  if (nls)
    SUNNonlinSolFree(nls);
  if (nlss)
    SUNNonlinSolFree(nlss);
  if (yS)
    N_VDestroyVectorArray(yS, ns);
  if (y)
    N_VDestroy(y);
  if (ctx)
    SUNContext_Free(&ctx);
  free(S);
  free(sv);
  free(w);
  free(cphi);
  return st;
}

int propagate_sensitivity(const propagate_input *in, propagate_output *out) {
  out->draws = 0;
  for (int k = 0; k < in->nseg; k++) {
    int st = sens_segment(in, k, out);
    if (st)
      return st;
  }
  return KIP_OK;
}
