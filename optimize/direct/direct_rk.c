#include "direct_rk.h"

#include "kip_error.h"

#include <math.h>
#include <string.h>

enum { NST = 7, MAXS = DIRECT_RK_MAXN + DIRECT_RK_MAXP };

/* Dormand-Prince 5(4): nodes, the lower-triangular A (row i: stage i's
 * weights on stages 0..i-1), the fifth-order weights b (stage 6 is the
 * new point, b = A's last row) and the fourth-order b* of the estimate. */
static const double rk_c[NST] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
static const double rk_a[NST][NST] = {
    {0},
    {1.0 / 5},
    {3.0 / 40, 9.0 / 40},
    {44.0 / 45, -56.0 / 15, 32.0 / 9},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
static const double rk_e[NST] = {
    /* b - b* */
    35.0 / 384 - 5179.0 / 57600,
    0,
    500.0 / 1113 - 7571.0 / 16695,
    125.0 / 192 - 393.0 / 640,
    -2187.0 / 6784 + 92097.0 / 339200,
    11.0 / 84 - 187.0 / 2100,
    -1.0 / 40};

typedef struct rk_run {
  direct_rk_rhs F;
  void *ud;
  int n, np, ns; /* ns = n + np sensitivity columns */
  double rtol, atol;
  double K[NST][DIRECT_RK_MAXN], Y[NST][DIRECT_RK_MAXN];
  /* the sensitivity stages (n x ns each) and F_y, F_p at stage 0's state
   * (the last accepted step's stage 6, first same as last) */
  double dK[NST][DIRECT_RK_MAXN * MAXS];
  double fy0[DIRECT_RK_MAXN * DIRECT_RK_MAXN], fp0[DIRECT_RK_MAXN * MAXS];
  int have_j0;
  direct_rk_stats st;
} rk_run;

/* The state stages 1..6 of a step h from (s, y), K[0] = F(s, y) given; the
 * weighted RMS error of the embedded estimate. */
static double state_step(rk_run *r, double s, const double *y, double h) {
  int n = r->n;
  memcpy(r->Y[0], y, sizeof(double) * n);
  for (int i = 1; i < NST; i++) {
    for (int q = 0; q < n; q++) {
      double v = 0;
      for (int j = 0; j < i; j++)
        v += rk_a[i][j] * r->K[j][q];
      r->Y[i][q] = y[q] + h * v;
    }
    r->F(r->ud, s + rk_c[i] * h, r->Y[i], r->K[i], NULL, NULL);
    r->st.evals++;
  }
  double sum = 0;
  for (int q = 0; q < n; q++) {
    double e = 0;
    for (int j = 0; j < NST; j++)
      e += rk_e[j] * r->K[j][q];
    double w = r->atol + r->rtol * fmax(fabs(y[q]), fabs(r->Y[NST - 1][q]));
    sum += (h * e / w) * (h * e / w);
  }
  return sqrt(sum / n);
}

/* dK_i = F_y(Y_i) dY_i + [0 F_p(Y_i)], dY_i = S + h sum_j a_ij dK_j. */
static void sens_stage(rk_run *r, int i, const double *fy, const double *fp,
                       const double *dY) {
  int n = r->n, ns = r->ns;
  double *dK = r->dK[i];
  for (int q = 0; q < n; q++)
    for (int c = 0; c < ns; c++) {
      double v = c >= n ? fp[q * r->np + (c - n)] : 0;
      for (int k = 0; k < n; k++)
        v += fy[q * n + k] * dY[k * ns + c];
      dK[q * ns + c] = v;
    }
}

/* The accepted step's sensitivities: S becomes S + h sum_i b_i dK_i, and
 * F_y, F_p at the new state are kept for the next step's stage 0. */
static void sens_step(rk_run *r, double s, double h, double *S) {
  int n = r->n, ns = r->ns, m = n * ns;
  double fy[DIRECT_RK_MAXN * DIRECT_RK_MAXN], fp[DIRECT_RK_MAXN * MAXS];
  double dY[DIRECT_RK_MAXN * MAXS];
  if (!r->have_j0) {
    r->F(r->ud, s, r->Y[0], r->K[0], r->fy0, r->fp0);
    r->st.jac_evals++;
  }
  sens_stage(r, 0, r->fy0, r->fp0, S);
  for (int i = 1; i < NST; i++) {
    for (int e = 0; e < m; e++) {
      double v = 0;
      for (int j = 0; j < i; j++)
        v += rk_a[i][j] * r->dK[j][e];
      dY[e] = S[e] + h * v;
    }
    r->F(r->ud, s + rk_c[i] * h, r->Y[i], r->K[i], fy, fp);
    r->st.jac_evals++;
    sens_stage(r, i, fy, fp, dY);
    if (i == NST - 1) {
      /* dY_6 is the new S (A's last row is b) */
      memcpy(S, dY, sizeof(double) * m);
      memcpy(r->fy0, fy, sizeof fy);
      memcpy(r->fp0, fp, sizeof fp);
      r->have_j0 = 1;
    }
  }
}

static int finite_state(const double *y, int n) {
  for (int q = 0; q < n; q++)
    if (!isfinite(y[q]))
      return 0;
  return 1;
}

int direct_rk_solve(direct_rk_rhs F, void *ud, int n, int np, double rtol,
                    double atol, long max_steps, double s_end, double *y,
                    double *S, direct_rk_stats *stats) {
  if (n < 1 || n > DIRECT_RK_MAXN || np < 0 || np > DIRECT_RK_MAXP ||
      !(s_end > 0))
    return kip_error(KIP_ENUMERIC, "direct_rk_solve: bad arguments");
  rk_run r = {.F = F, .ud = ud, .n = n, .np = np, .ns = n + np};
  r.rtol = rtol, r.atol = atol;
  double s = 0, h = s_end;
  F(ud, 0, y, r.K[0], NULL, NULL);
  r.st.evals++;
  int st = KIP_OK;
  while (s < s_end) {
    if (r.st.steps + r.st.rejected >= max_steps || !(h > 1e-14 * s_end)) {
      st = kip_error(KIP_ENUMERIC, "shooting interval: no step size meets "
                                   "the tolerance");
      break;
    }
    int last = s + h >= s_end * (1 - 1e-12);
    double hh = last ? s_end - s : h;
    double err = state_step(&r, s, y, hh);
    if (!(err <= 1) || !finite_state(r.Y[NST - 1], n)) {
      r.st.rejected++;
      h = hh * (isfinite(err) ? fmax(0.2, 0.9 * pow(err, -0.2)) : 0.2);
      continue;
    }
    if (S)
      sens_step(&r, s, hh, S);
    memcpy(y, r.Y[NST - 1], sizeof(double) * n);
    memcpy(r.K[0], r.K[NST - 1], sizeof(double) * n);
    r.st.steps++;
    s = last ? s_end : s + hh;
    h = hh * fmin(5.0, 0.9 * pow(fmax(err, 1e-10), -0.2));
  }
  if (stats) {
    stats->steps += r.st.steps;
    stats->rejected += r.st.rejected;
    stats->evals += r.st.evals;
    stats->jac_evals += r.st.jac_evals;
  }
  return st;
}
