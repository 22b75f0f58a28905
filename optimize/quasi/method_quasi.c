/* --method quasi: the modified quasilinearization of thesis Section 3.7.
 *
 * The free-t_f minimum-time problem becomes a sequence of fixed-t_f
 * two-point boundary-value problems in y = (x, lambda):
 *
 *   x' = F(x, lambda) = f(x, u*(x, lambda))
 *   lambda' = G(x, lambda) = -f_x^T lambda - sum_{i on a bound}
 *                             (lambda^T B_i) dS_i/dx
 *   x(0) = x0, x(t_f) = xf, lambda free,
 *
 * with the bang-bang law replaced by the saturation law (3.7.26)
 *   u_i* = clip(AA (-lambda^T B_i), S_i^lo(x), S_i^hi(x)).
 *
 * Each fixed-t_f problem is solved as the thesis did: linearize about the
 * guess z, write the error equation e' = W e + g(z) - z' in central
 * differences on m intervals, (I + h/2 W_i) e_i + (-I + h/2 W_i) e_{i+1} =
 * r_i (3.7.8), reduce it to the recursion e_i + D_i e_{i+1} = s_i (3.7.12),
 * eliminate to C e_{m+1} = -B_l T (3.7.17), and step z <- z + eta e with eta
 * halved on failure and extrapolated on success (steps 5-13).  cond(C) is
 * reported every iteration: when the saturation ramp gets steeper than the
 * grid, no W_i couples the states to the adjoints and C becomes singular,
 * which is how the thesis found the minimum time (3.7.2).
 *
 * W is formed by central differences of g: G contains f_x, so an analytic
 * W would need second derivatives of the model, which lib/ does not have;
 * the differences cost 4 n evaluations per interval and are accurate to
 * ~1e-8 relative, far below the discretization error of the scheme. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_sto.h"
#include "problem/methods.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { QN = 2 * OCP_MAXX }; /* largest y dimension */

typedef struct quasi {
  const ocp *p;
  int nx, n, m;  /* states, y dimension, intervals */
  double tf, h;  /* s */
  double AA;     /* saturation gain (3.7.26) */
  double *z;     /* (m+1) * n: the current guess */
  double *r;     /* m * n: central-difference residuals (3.7.9) */
  double *D;     /* m * n * n */
  double *s;     /* m * n */
  double *e;     /* (m+1) * n */
  double cond_C; /* of the last solve */
} quasi;

/* ---- the TPBVP right side ---------------------------------------------- */

static void saturation_control(const quasi *q, const double *x,
                               const double *lam, const double *fu, double *u,
                               int *side, double *lo, double *hi, double *dlo,
                               double *dhi) {
  const ocp *p = q->p;
  p->bounds(p, x, lo, hi, dlo, dhi);
  for (int i = 0; i < p->nu; i++) {
    double sw = 0; /* lambda^T B_i */
    for (int k = 0; k < q->nx; k++)
      sw += lam[k] * fu[k * p->nu + i];
    double v = q->AA * -sw;
    side[i] = v <= lo[i] ? -1 : v >= hi[i] ? 1 : 0;
    u[i] = side[i] < 0 ? lo[i] : side[i] > 0 ? hi[i] : v;
  }
}

/* g(y): (F, G).  The control's dependence on x through the limits enters
 * the state equation through u; the adjoint gets -lambda^T B_i dS_i/dx on
 * the arcs where u_i rides a bound (docs/model.md §5.5). */
static void g_eval(const quasi *q, const double *y, double *g) {
  const ocp *p = q->p;
  int nx = q->nx, nu = p->nu;
  const double *x = y, *lam = y + nx;
  double f[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
  double u[OCP_MAXU] = {0}, lo[OCP_MAXU], hi[OCP_MAXU];
  double dlo[OCP_MAXU * OCP_MAXX], dhi[OCP_MAXU * OCP_MAXX];
  int side[OCP_MAXU];
  /* B(x) = f_u does not depend on u (control-affine model). */
  p->dynamics(p, x, u, f, NULL, fu);
  saturation_control(q, x, lam, fu, u, side, lo, hi, dlo, dhi);
  p->dynamics(p, x, u, f, fx, fu);
  for (int k = 0; k < nx; k++)
    g[k] = f[k];
  for (int j = 0; j < nx; j++) {
    double v = 0;
    for (int k = 0; k < nx; k++)
      v -= fx[k * nx + j] * lam[k];
    for (int i = 0; i < nu; i++)
      if (side[i]) {
        double sw = 0;
        for (int k = 0; k < nx; k++)
          sw += lam[k] * fu[k * nu + i];
        v -= sw * (side[i] < 0 ? dlo : dhi)[i * nx + j];
      }
    g[nx + j] = v;
  }
}

static void w_eval(const quasi *q, const double *y, double *W) {
  int n = q->n;
  double yp[QN], ym[QN], gp[QN], gm[QN];
  for (int j = 0; j < n; j++) {
    double d = 1e-6 * fmax(1, fabs(y[j]));
    memcpy(yp, y, sizeof(double) * n);
    memcpy(ym, y, sizeof(double) * n);
    yp[j] += d;
    ym[j] -= d;
    g_eval(q, yp, gp);
    g_eval(q, ym, gm);
    for (int i = 0; i < n; i++)
      W[i * n + j] = (gp[i] - gm[i]) / (2 * d);
  }
}

/* r_i = z_{i+1} - z_i - h g((z_i + z_{i+1})/2); returns J = sum |r_i|^2
 * and the largest |element| (E2MAX). */
static double residuals(quasi *q, const double *z, double *r, double *e2max) {
  int n = q->n;
  double J = 0, mx = 0, mid[QN], g[QN];
  for (int i = 0; i < q->m; i++) {
    const double *a = z + i * n, *b = a + n;
    for (int k = 0; k < n; k++)
      mid[k] = 0.5 * (a[k] + b[k]);
    g_eval(q, mid, g);
    for (int k = 0; k < n; k++) {
      double v = b[k] - a[k] - q->h * g[k];
      r[i * n + k] = v;
      J += v * v;
      mx = fmax(mx, fabs(v));
    }
  }
  *e2max = mx;
  return J;
}

/* ---- the linear TPBVP: recursion, the matrix C, back substitution ------- */

static int lu_solve_into(gsl_matrix *A, gsl_matrix *B) {
  /* A X = B in place (B <- X), A destroyed. */
  int sgn;
  gsl_permutation *perm = gsl_permutation_alloc(A->size1);
  int st = gsl_linalg_LU_decomp(A, perm, &sgn);
  for (size_t j = 0; !st && j < B->size2; j++) {
    gsl_vector_view col = gsl_matrix_column(B, j);
    st = gsl_linalg_LU_svx(A, perm, &col.vector);
  }
  gsl_permutation_free(perm);
  return st;
}

static double condition_number(const gsl_matrix *C) {
  size_t n = C->size1;
  gsl_matrix *U = gsl_matrix_alloc(n, n), *V = gsl_matrix_alloc(n, n);
  gsl_vector *S = gsl_vector_alloc(n), *w = gsl_vector_alloc(n);
  gsl_matrix_memcpy(U, C);
  gsl_linalg_SV_decomp(U, V, S, w);
  double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, n - 1);
  gsl_matrix_free(U);
  gsl_matrix_free(V);
  gsl_vector_free(S);
  gsl_vector_free(w);
  return smin > 0 ? smax / smin : INFINITY;
}

/* D_i and s_i (3.7.13) at every interval. */
static int build_recursion(quasi *q) {
  int n = q->n;
  gsl_matrix *Ap = gsl_matrix_alloc(n, n), *rhs = gsl_matrix_alloc(n, n + 1);
  double W[QN * QN], mid[QN];
  int st = 0;
  for (int i = 0; !st && i < q->m; i++) {
    const double *a = q->z + i * n, *b = a + n;
    for (int k = 0; k < n; k++)
      mid[k] = 0.5 * (a[k] + b[k]);
    w_eval(q, mid, W);
    for (int r = 0; r < n; r++) {
      for (int c = 0; c < n; c++) {
        double hw = 0.5 * q->h * W[r * n + c];
        gsl_matrix_set(Ap, r, c, (r == c) + hw);
        gsl_matrix_set(rhs, r, c, -(r == c) + hw);
      }
      gsl_matrix_set(rhs, r, n, q->r[i * n + r]);
    }
    st = lu_solve_into(Ap, rhs);
    for (int r = 0; r < n; r++) {
      for (int c = 0; c < n; c++)
        q->D[(i * n + r) * n + c] = gsl_matrix_get(rhs, r, c);
      q->s[i * n + r] = gsl_matrix_get(rhs, r, n);
    }
  }
  gsl_matrix_free(Ap);
  gsl_matrix_free(rhs);
  return st ? kip_error(KIP_ENUMERIC, "I + h/2 W is singular") : KIP_OK;
}

/* T and C (3.7.15, 3.7.18), e_{m+1} from C (3.7.17), then e_m .. e_1 by the
 * recursion.  B_l = [I 0; 0 0] and B_r = [0 0; I 0] (x(0), x(t_f) fixed). */
static int solve_linear_tpbvp(quasi *q) {
  int n = q->n, nx = q->nx;
  gsl_matrix *P = gsl_matrix_alloc(n, n), *Pn = gsl_matrix_alloc(n, n);
  gsl_vector *T = gsl_vector_alloc(n);
  gsl_matrix_set_identity(P);
  gsl_vector_set_zero(T);
  double sign = 1; /* (-1)^(i-1) */
  for (int i = 0; i < q->m; i++) {
    gsl_vector_const_view si = gsl_vector_const_view_array(q->s + i * n, n);
    /* T += (-1)^(i) P_{i-1} s_i  (0-based i; P_{-1} = I) */
    gsl_blas_dgemv(CblasNoTrans, sign, P, &si.vector, 1.0, T);
    gsl_matrix_const_view Di =
        gsl_matrix_const_view_array(q->D + i * n * n, n, n);
    gsl_blas_dgemm(CblasNoTrans, CblasNoTrans, 1.0, P, &Di.matrix, 0.0, Pn);
    gsl_matrix_memcpy(P, Pn);
    sign = -sign;
  }
  /* sign is now (-1)^m */
  gsl_matrix *C = gsl_matrix_calloc(n, n);
  gsl_vector *b = gsl_vector_calloc(n);
  for (int r = 0; r < nx; r++) {
    for (int c = 0; c < n; c++)
      gsl_matrix_set(C, r, c, sign * gsl_matrix_get(P, r, c));
    gsl_vector_set(b, r, -gsl_vector_get(T, r));
    gsl_matrix_set(C, nx + r, r, 1.0); /* B_r picks x(t_f) */
  }
  q->cond_C = condition_number(C);
  int st = KIP_OK;
  /* Beyond 1/(1e3 eps) the solve has no correct digit left. */
  if (!(q->cond_C < 1e13)) {
    st = kip_error(KIP_ENUMERIC, "the matrix C is singular (cond(C) = %.3g)",
                   q->cond_C);
  } else {
    int sgn;
    gsl_permutation *perm = gsl_permutation_alloc(n);
    gsl_vector_view em = gsl_vector_view_array(q->e + q->m * n, n);
    gsl_linalg_LU_decomp(C, perm, &sgn);
    gsl_linalg_LU_solve(C, perm, b, &em.vector);
    gsl_permutation_free(perm);
    for (int i = q->m - 1; i >= 0; i--)
      for (int r = 0; r < n; r++) {
        double v = q->s[i * n + r];
        for (int c = 0; c < n; c++)
          v -= q->D[(i * n + r) * n + c] * q->e[(i + 1) * n + c];
        q->e[i * n + r] = v;
      }
  }
  gsl_matrix_free(P);
  gsl_matrix_free(Pn);
  gsl_matrix_free(C);
  gsl_vector_free(T);
  gsl_vector_free(b);
  return st;
}

/* ---- one fixed-t_f problem: steps 2-13 of 3.7.1 ---------------------------
 */

typedef struct quasi_result {
  int iterations, converged;
  double e2max, J;
  char cond_history[480];
} quasi_result;

static void append_cond(quasi_result *res, double c) {
  size_t n = strlen(res->cond_history);
  if (n + 12 < sizeof res->cond_history)
    snprintf(res->cond_history + n, sizeof res->cond_history - n, "%s%.2g",
             n ? "," : "", c);
}

/* The largest eta the thesis allowed: the unspecified terminal values (the
 * adjoints at t_f) may change by at most half their size per step. */
static double eta_limit(const quasi *q) {
  const double *zf = q->z + q->m * q->n, *ef = q->e + q->m * q->n;
  double lim = 1;
  for (int j = q->nx; j < q->n; j++) {
    double change = fabs(ef[j]) / fmax(fabs(zf[j]), 1);
    if (change > 0.5)
      lim = fmin(lim, 0.5 / change);
  }
  return lim;
}

static double try_step(quasi *q, const double *z0, double eta, double *trial,
                       double *e2max) {
  size_t len = (size_t)(q->m + 1) * q->n;
  for (size_t k = 0; k < len; k++)
    trial[k] = z0[k] + eta * q->e[k];
  return residuals(q, trial, q->r, e2max);
}

static int quasi_fixed_tf(quasi *q, const method_opts *o, ocp_history *hist,
                          double t_start, quasi_result *res) {
  size_t len = (size_t)(q->m + 1) * q->n;
  double *z0 = malloc(sizeof(double) * len),
         *trial = malloc(sizeof(double) * len);
  double *best = malloc(sizeof(double) * len);
  int max_iter = o->max_iter > 0 ? o->max_iter : 30, st = KIP_OK;
  double tol = o->tol > 0 ? o->tol : 1e-9, eta = 0.5;
  memset(res, 0, sizeof *res);
  if (!z0 || !trial || !best) {
    free(z0), free(trial), free(best);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  double J1 = residuals(q, q->z, q->r, &res->e2max);
  while (!st && res->e2max >= tol) {
    if (res->iterations == max_iter) {
      st = kip_error(KIP_ENUMERIC,
                     "no convergence at t_f = %.6g in %d iterations (largest "
                     "difference-equation error %.3g)",
                     q->tf, max_iter, res->e2max);
      break;
    }
    if ((st = build_recursion(q)) || (st = solve_linear_tpbvp(q))) {
      char why[512]; /* kip_error() reuses the buffer it formats into */
      snprintf(why, sizeof why, "%s", kip_error_message());
      append_cond(res, q->cond_C);
      st = kip_error(st, "t_f = %.6g, iteration %d: %s", q->tf,
                     res->iterations + 1, why);
      break;
    }
    append_cond(res, q->cond_C);
    memcpy(z0, q->z, sizeof(double) * len);
    /* Steps 5-13: halve eta while unstable, try a larger one once when the
     * first try improves, keep the best. */
    eta = fmin(fmin(2 * eta, 1), eta_limit(q));
    double e2, J2 = try_step(q, z0, eta, trial, &e2);
    int halvings = 0;
    while (!(J2 < J1) && halvings++ < 20) {
      eta *= 0.5;
      J2 = try_step(q, z0, eta, trial, &e2);
    }
    if (!(J2 < J1)) {
      st = kip_error(KIP_ENUMERIC,
                     "t_f = %.6g, iteration %d: no step reduces the error "
                     "(eta down to %.2g)",
                     q->tf, res->iterations + 1, eta);
      break;
    }
    memcpy(best, trial, sizeof(double) * len);
    double bestJ = J2, beste2 = e2;
    if (halvings == 0 && eta < 1) {
      double eta2 = fmin(1, 1.5 * eta), e2b;
      double J3 = try_step(q, z0, eta2, trial, &e2b);
      if (J3 < bestJ) {
        memcpy(best, trial, sizeof(double) * len);
        bestJ = J3, beste2 = e2b, eta = eta2;
      }
    }
    memcpy(q->z, best, sizeof(double) * len);
    J1 = bestJ;
    res->e2max = beste2;
    res->iterations++;
    if ((st = ocp_history_add(hist, (int)hist->n + 1, q->tf, res->e2max, J1,
                              eta, ocp_wall_time() - t_start)))
      break;
    if (o->verbose)
      fprintf(stderr,
              "kip-optimize quasi: t_f %.5g it %d: E2MAX %.3g J %.3g eta %.3g "
              "cond(C) %.3g\n",
              q->tf, res->iterations, res->e2max, J1, eta, q->cond_C);
  }
  res->J = J1;
  res->converged = !st;
  free(z0);
  free(trial);
  free(best);
  return st;
}

/* ---- initial guesses --------------------------------------------------------
 */

/* The example (3.7.3): a deliberately poor guess, as the thesis's Figure
 * 10e: x1 a straight line, x2 zero, constant adjoints. */
static void example_guess(quasi *q) {
  for (int i = 0; i <= q->m; i++) {
    double *y = q->z + i * q->n, s = (double)i / q->m;
    y[0] = s * q->p->xf[0];
    y[1] = 0;
    y[2] = 0.1;
    y[3] = 0.1;
  }
}

/* Miele-Iyer-Well (3.7.4): for a given state history, the adjoints that
 * best satisfy the adjoint equations,
 *   minimize sum_i |(l_{i+1} - l_i)/h + A_i^T (l_i + l_{i+1})/2|^2
 *            + w sum_i (1 + l_i^T f_i)^2,
 * a linear least-squares problem.  The second term is H = 0 (free t_f,
 * autonomous system): without it l = 0 would be a perfect, useless fit. */
static int miele_adjoint_guess(quasi *q, const double *u_guess) {
  const ocp *p = q->p;
  int nx = q->nx, m = q->m, nl = nx * (m + 1), nr = nx * m + (m + 1);
  const double w = 1.0;
  gsl_matrix *A = gsl_matrix_calloc(nr, nl);
  gsl_vector *b = gsl_vector_calloc(nr), *sol = gsl_vector_alloc(nl);
  gsl_vector *res = gsl_vector_alloc(nr), *tau = gsl_vector_alloc(nl);
  for (int i = 0; i < m; i++) {
    double mid[OCP_MAXX], u[OCP_MAXU], f[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX];
    for (int k = 0; k < nx; k++)
      mid[k] = 0.5 * (q->z[i * q->n + k] + q->z[(i + 1) * q->n + k]);
    for (int j = 0; j < p->nu; j++)
      u[j] = 0.5 * (u_guess[i * p->nu + j] + u_guess[(i + 1) * p->nu + j]);
    p->dynamics(p, mid, u, f, fx, NULL);
    for (int r = 0; r < nx; r++) {
      int row = i * nx + r;
      *gsl_matrix_ptr(A, row, i * nx + r) -= 1 / q->h;
      *gsl_matrix_ptr(A, row, (i + 1) * nx + r) += 1 / q->h;
      for (int c = 0; c < nx; c++) {
        double a = 0.5 * fx[c * nx + r]; /* (A^T)_{rc} / 2 */
        *gsl_matrix_ptr(A, row, i * nx + c) += a;
        *gsl_matrix_ptr(A, row, (i + 1) * nx + c) += a;
      }
    }
  }
  for (int i = 0; i <= m; i++) {
    double f[OCP_MAXX];
    p->dynamics(p, q->z + i * q->n, u_guess + i * p->nu, f, NULL, NULL);
    int row = nx * m + i;
    for (int c = 0; c < nx; c++)
      gsl_matrix_set(A, row, i * nx + c, sqrt(w) * f[c]);
    gsl_vector_set(b, row, -sqrt(w));
  }
  int st = gsl_linalg_QR_decomp(A, tau) ||
           gsl_linalg_QR_lssolve(A, tau, b, sol, res);
  for (int i = 0; !st && i <= m; i++)
    for (int c = 0; c < nx; c++)
      q->z[i * q->n + nx + c] = gsl_vector_get(sol, i * nx + c);
  gsl_matrix_free(A);
  gsl_vector_free(b);
  gsl_vector_free(sol);
  gsl_vector_free(res);
  gsl_vector_free(tau);
  return st ? kip_error(KIP_ENUMERIC, "Miele-Iyer-Well least squares failed")
            : KIP_OK;
}

/* The kip-up: the states of the sample motion (data/kipup.sto, the film's
 * stand-in, as the thesis took its guess from the experiment), stretched to
 * t_f and bent linearly to meet the boundary conditions; its torques for
 * the adjoint guess. */
static int kipup_guess(quasi *q, const char *motion_path) {
  kip_sto s;
  int st = kip_sto_read(motion_path, &s);
  if (st)
    return st;
  static const char *const xc[KIP_NX] = {"phi",       "phi_dot", "theta",
                                         "theta_dot", "psi",     "psi_dot"};
  int jx[KIP_NX], ju[2] = {kip_sto_col(&s, "u1"), kip_sto_col(&s, "u2")};
  for (int k = 0; k < KIP_NX; k++)
    if ((jx[k] = kip_sto_col(&s, xc[k])) < 0)
      st = kip_error(KIP_EINPUT, "%s: no column '%s'", motion_path, xc[k]);
  if (!st && (ju[0] < 0 || ju[1] < 0))
    st = kip_error(KIP_EINPUT, "%s: no columns u1, u2", motion_path);
  double *u = NULL;
  if (!st && !(u = malloc(sizeof(double) * 2 * (q->m + 1))))
    st = kip_error(KIP_ESYSTEM, "out of memory");
  double T = kip_sto_at(&s, s.nrows - 1, 0);
  for (int i = 0; !st && i <= q->m; i++) {
    double ts = T * i / q->m;
    size_t r = 0;
    while (r + 1 < s.nrows && kip_sto_at(&s, r + 1, 0) <= ts)
      r++;
    size_t r1 = r + 1 < s.nrows ? r + 1 : r;
    double dt = kip_sto_at(&s, r1, 0) - kip_sto_at(&s, r, 0);
    double a = dt > 0 ? (ts - kip_sto_at(&s, r, 0)) / dt : 0;
    double sfrac = (double)i / q->m;
    for (int k = 0; k < KIP_NX; k++) {
      double v =
          (1 - a) * kip_sto_at(&s, r, jx[k]) + a * kip_sto_at(&s, r1, jx[k]);
      double v0 = kip_sto_at(&s, 0, jx[k]),
             v1 = kip_sto_at(&s, s.nrows - 1, jx[k]);
      /* rates scale with the time stretch */
      double scale = (k % 2) ? T / q->tf : 1;
      v *= scale, v0 *= scale, v1 *= scale;
      q->z[i * q->n + k] =
          v + (1 - sfrac) * (q->p->x0[k] - v0) + sfrac * (q->p->xf[k] - v1);
    }
    for (int j = 0; j < 2; j++)
      u[i * 2 + j] =
          (1 - a) * kip_sto_at(&s, r, ju[j]) + a * kip_sto_at(&s, r1, ju[j]);
  }
  if (!st)
    st = miele_adjoint_guess(q, u);
  free(u);
  kip_sto_free(&s);
  return st;
}

/* ---- the solution
 * ------------------------------------------------------------- */

static int export_solution(const quasi *q, const quasi_result *res,
                           ocp_solution *sol) {
  const ocp *p = q->p;
  ocp_solution_free(sol);
  int st = ocp_solution_alloc(sol, p, q->m + 1, 1);
  if (st)
    return st;
  for (int i = 0; i <= q->m; i++) {
    const double *y = q->z + i * q->n;
    double u0[OCP_MAXU] = {0}, f[OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
    double u[OCP_MAXU], lo[OCP_MAXU], hi[OCP_MAXU];
    double dlo[OCP_MAXU * OCP_MAXX], dhi[OCP_MAXU * OCP_MAXX];
    int side[OCP_MAXU];
    p->dynamics(p, y, u0, f, NULL, fu);
    saturation_control(q, y, y + q->nx, fu, u, side, lo, hi, dlo, dhi);
    sol->t[i] = i * q->h;
    memcpy(sol->x + i * p->nx, y, sizeof(double) * p->nx);
    memcpy(sol->u + i * p->nu, u, sizeof(double) * p->nu);
    for (int j = 0; j < p->nu; j++) {
      double sw = 0;
      for (int k = 0; k < q->nx; k++)
        sw += y[q->nx + k] * fu[k * p->nu + j];
      sol->switching[i * p->nu + j] = sw;
    }
  }
  sol->tf = q->tf;
  sol->iterations = res->iterations;
  sol->converged = res->converged;
  /* The difference equations meet the boundary conditions exactly; the
   * honest terminal error is that of the control integrated accurately. */
  double xe[OCP_MAXX];
  sol->terminal_error =
      ocp_replay(p, sol, 1e-9, xe) ? INFINITY : ocp_terminal_error(p, xe);
  return KIP_OK;
}

/* Where each control switches between its bounds, for the notes. */
static void describe_switches(const ocp_solution *sol, const ocp *p, char *out,
                              size_t cap) {
  size_t n = 0;
  out[0] = '\0';
  for (int j = 0; j < p->nu; j++) {
    n += snprintf(out + n, cap - n, "%s%s switches at", j ? "; " : "",
                  p->u_names[j]);
    int count = 0;
    for (size_t i = 0; i + 1 < sol->n && n + 16 < cap; i++) {
      double a = sol->switching[i * p->nu + j],
             b = sol->switching[(i + 1) * p->nu + j];
      if ((a > 0) != (b > 0)) {
        double t = sol->t[i] + (sol->t[i + 1] - sol->t[i]) * a / (a - b);
        n += snprintf(out + n, cap - n, " %.4f", t);
        count++;
      }
    }
    if (!count && n + 8 < cap)
      n += snprintf(out + n, cap - n, " none");
  }
}

/* ---- the method
 * ------------------------------------------------------------------ */

static int quasi_init(quasi *q, const ocp *p, int m, double tf) {
  memset(q, 0, sizeof *q);
  q->p = p;
  q->nx = p->nx;
  q->n = 2 * p->nx;
  q->m = m;
  q->tf = tf;
  q->h = tf / m;
  q->AA = 1; /* the scale is absorbed by lambda (3.7.2) */
  size_t len = (size_t)(m + 1) * q->n;
  q->z = calloc(len, sizeof(double));
  q->e = calloc(len, sizeof(double));
  q->r = calloc((size_t)m * q->n, sizeof(double));
  q->s = calloc((size_t)m * q->n, sizeof(double));
  q->D = calloc((size_t)m * q->n * q->n, sizeof(double));
  if (!q->z || !q->e || !q->r || !q->s || !q->D)
    return kip_error(KIP_ESYSTEM, "out of memory");
  return KIP_OK;
}

static void quasi_free(quasi *q) {
  free(q->z);
  free(q->e);
  free(q->r);
  free(q->s);
  free(q->D);
}

static void set_tf(quasi *q, double tf) {
  /* Same nodes, new spacing: the guess keeps its shape in scaled time, and
   * rates and adjoint magnitudes are left for the iteration to fix. */
  q->tf = tf;
  q->h = tf / q->m;
}

int method_quasi(const ocp *p, const method_opts *o, ocp_solution *sol,
                 ocp_history *hist, ocp_notes *notes) {
  int is_example = !strcmp(p->name, "example");
  int m = o->intervals > 0 ? o->intervals : is_example ? 25 : 100;
  double tf = o->tf > 0 ? o->tf : is_example ? 2.25 : 2.16;
  double t0 = ocp_wall_time();
  quasi q;
  int st = quasi_init(&q, p, m, tf);
  if (!st) {
    if (is_example)
      example_guess(&q);
    else
      st = kipup_guess(&q, kip_cli_data("kipup.sto"));
  }
  /* The guess as the method starts from it (FILE.initial.sto: the
   * report's Figure 10 draws it, as the thesis's Figure 10 does). */
  quasi_result start = {0};
  if (!st && o->initial)
    st = export_solution(&q, &start, o->initial);
  ocp_note(notes, "formulation",
           "modified quasilinearization (3.7): "
           "saturation law AA=%g, %d central-difference "
           "intervals, eta halved/extrapolated",
           q.AA, m);
  ocp_note(notes, "initial_guess", "%s",
           is_example ? "deliberately poor: x1 linear, x2 = 0, lambda = 0.1"
                      : "states of data/kipup.sto stretched to t_f and bent "
                        "to the boundary conditions; adjoints by the "
                        "Miele-Iyer-Well least squares (3.7.4)");
  size_t len = (size_t)(m + 1) * q.n;
  double *good = malloc(sizeof(double) * len);
  if (!st && !good)
    st = kip_error(KIP_ESYSTEM, "out of memory");
  char sequence[512] = "", conds[2048] = "";
  double good_tf = NAN, step = 0.1 * tf;
  quasi_result res = {0}, good_res = {0};
  int failures = 0, single = o->tf > 0;
  while (!st) {
    int fst = quasi_fixed_tf(&q, o, hist, t0, &res);
    size_t n = strlen(sequence), nc = strlen(conds);
    snprintf(sequence + n, sizeof sequence - n, "%s%.6g:%s(%d it)",
             n ? ", " : "", q.tf, fst ? "failed" : "ok", res.iterations);
    snprintf(conds + nc, sizeof conds - nc, "%st_f=%.6g [%s]", nc ? "; " : "",
             q.tf, res.cond_history);
    if (!fst) {
      memcpy(good, q.z, sizeof(double) * len);
      good_tf = q.tf;
      good_res = res;
    }
    if (single || fst == KIP_ESYSTEM) { /* out of memory: no t_f to try */
      st = fst;
      break;
    }
    if (fst) {
      if (isnan(good_tf)) { /* the first t_f already failed */
        st = fst;
        break;
      }
      /* Back to the last solved t_f, smaller decrement (3.7.2: the
       * sequence ends when C turns singular). */
      memcpy(q.z, good, sizeof(double) * len);
      set_tf(&q, good_tf);
      step *= 0.25;
      if (++failures > 6 || step < 1e-4 * good_tf)
        break;
    }
    set_tf(&q, q.tf - step);
  }
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  ocp_note(notes, "tf_sequence", "%s", sequence);
  ocp_note(notes, "cond_C", "%s", conds);
  if (!isnan(good_tf)) {
    memcpy(q.z, good, sizeof(double) * len);
    set_tf(&q, good_tf);
    export_solution(&q, &good_res, sol);
  } else {
    export_solution(&q, &res, sol);
  }
  char sw[512];
  describe_switches(sol, p, sw, sizeof sw);
  ocp_note(notes, "switches", "%s (sign changes of lambda^T B_i)", sw);
  ocp_note(notes, "terminal_error_meaning",
           "boundary conditions are exact in the difference equations; "
           "terminal_error is that of a CVODES integration of the control");
  free(good);
  quasi_free(&q);
  if (st)
    return kip_error(st, "%s", msg);
  return KIP_OK;
}
