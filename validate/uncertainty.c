#include "uncertainty.h"

#include "kip_error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_randist.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The analog Butterworth filter of order m, cutoff omega_c, in companion
 * form: g^(m) = -sum_k a_k omega_c^(m-k) g^(k) + w, with the normalized
 * polynomials s^2 + sqrt(2) s + 1 and s^3 + 2 s^2 + 2 s + 1. */
static void unc_companion(int m, double wc, double F[UNC_MMAX][UNC_MMAX]) {
  memset(F, 0, sizeof(double) * UNC_MMAX * UNC_MMAX);
  for (int k = 0; k + 1 < m; k++)
    F[k][k + 1] = 1.0;
  if (m == 2) {
    F[1][0] = -wc * wc;
    F[1][1] = -M_SQRT2 * wc;
  } else {
    F[2][0] = -wc * wc * wc;
    F[2][1] = -2.0 * wc * wc;
    F[2][2] = -2.0 * wc;
  }
}

/* F P + P F^T + b b^T = 0, b = e_m, as the m^2 x m^2 linear system
 * (I (x) F + F (x) I) vec P = -vec(b b^T), by GSL's LU. */
static int unc_lyapunov(int m, double F[UNC_MMAX][UNC_MMAX],
                        double P[UNC_MMAX][UNC_MMAX]) {
  const size_t N = (size_t)(m * m);
  gsl_matrix *A = gsl_matrix_calloc(N, N);
  gsl_vector *rhs = gsl_vector_calloc(N), *x = gsl_vector_alloc(N);
  gsl_permutation *perm = gsl_permutation_alloc(N);
  int st = KIP_OK, sg;
  if (!A || !rhs || !x || !perm) {
    st = kip_error(KIP_ESYSTEM, "out of memory");
    goto done;
  }
  for (int i = 0; i < m;
       i++) /* row (i, j) of vec P: sum_k F_ik P_kj + P_ik F_jk */
    for (int j = 0; j < m; j++)
      for (int k = 0; k < m; k++) {
        *gsl_matrix_ptr(A, (size_t)(i * m + j), (size_t)(k * m + j)) += F[i][k];
        *gsl_matrix_ptr(A, (size_t)(i * m + j), (size_t)(i * m + k)) += F[j][k];
      }
  gsl_vector_set(rhs, N - 1, -1.0);
  if (gsl_linalg_LU_decomp(A, perm, &sg) ||
      gsl_linalg_LU_solve(A, perm, rhs, x)) {
    st = kip_error(KIP_ENUMERIC, "error process: Lyapunov equation singular");
    goto done;
  }
  for (int i = 0; i < m; i++)
    for (int j = 0; j < m; j++)
      P[i][j] = 0.5 * (gsl_vector_get(x, (size_t)(i * m + j)) +
                       gsl_vector_get(x, (size_t)(j * m + i)));
done:
  gsl_matrix_free(A);
  gsl_vector_free(rhs);
  gsl_vector_free(x);
  gsl_permutation_free(perm);
  return st;
}

/* Lower Cholesky factor of a small symmetric matrix, semidefinite allowed
 * (a zero pivot leaves a zero column: Cov v of a tiny step is nearly
 * singular). */
static void unc_cholesky(int m, double A[UNC_MMAX][UNC_MMAX],
                         double L[UNC_MMAX][UNC_MMAX]) {
  memset(L, 0, sizeof(double) * UNC_MMAX * UNC_MMAX);
  for (int j = 0; j < m; j++) {
    double d = A[j][j];
    for (int k = 0; k < j; k++)
      d -= L[j][k] * L[j][k];
    L[j][j] = d > 0.0 ? sqrt(d) : 0.0;
    for (int i = j + 1; i < m; i++) {
      double s = A[i][j];
      for (int k = 0; k < j; k++)
        s -= L[i][k] * L[j][k];
      L[i][j] = L[j][j] > 0.0 ? s / L[j][j] : 0.0;
    }
  }
}

/* Phi = exp(F h) and the Cholesky factor of P - Phi P Phi^T. */
static int unc_step(const unc_process *u, double F[UNC_MMAX][UNC_MMAX],
                    double h, double Phi[UNC_MMAX][UNC_MMAX],
                    double Lq[UNC_MMAX][UNC_MMAX]) {
  const int m = u->m;
  double fa[UNC_MMAX * UNC_MMAX], ea[UNC_MMAX * UNC_MMAX];
  for (int i = 0; i < m; i++)
    for (int j = 0; j < m; j++)
      fa[i * m + j] = F[i][j] * h;
  gsl_matrix_view A = gsl_matrix_view_array(fa, (size_t)m, (size_t)m);
  gsl_matrix_view E = gsl_matrix_view_array(ea, (size_t)m, (size_t)m);
  if (gsl_linalg_exponential_ss(&A.matrix, &E.matrix, GSL_PREC_DOUBLE))
    return kip_error(KIP_ENUMERIC, "error process: matrix exponential");
  double Q[UNC_MMAX][UNC_MMAX];
  for (int i = 0; i < m; i++)
    for (int j = 0; j < m; j++)
      Phi[i][j] = ea[i * m + j];
  for (int i = 0; i < m; i++)
    for (int j = 0; j < m; j++) {
      double s = 0.0; /* (Phi P Phi^T)_ij */
      for (int k = 0; k < m; k++)
        for (int l = 0; l < m; l++)
          s += Phi[i][k] * u->P[k][l] * Phi[j][l];
      Q[i][j] = u->P[i][j] - s;
    }
  unc_cholesky(m, Q, Lq);
  return KIP_OK;
}

int unc_process_init(unc_process *u, int m, double omega_c, const double *t,
                     size_t n) {
  memset(u, 0, sizeof *u);
  if (m < 2 || m > 3 || !(omega_c > 0.0) || n < 2)
    return kip_error(KIP_EINPUT,
                     "error process: order %d, cutoff %g rad/s: not usable", m,
                     omega_c);
  u->m = m;
  u->omega_c = omega_c;
  u->n = n;
  gsl_set_error_handler_off();
  double F[UNC_MMAX][UNC_MMAX];
  unc_companion(m, omega_c, F);
  int st = unc_lyapunov(m, F, u->P);
  if (st)
    return st;
  unc_cholesky(m, u->P, u->Lp);
  u->sd_g = sqrt(u->P[0][0]);
  u->sd_gd = sqrt(u->P[1][1]);
  u->Phi = malloc((n - 1) * sizeof *u->Phi);
  u->Lq = malloc((n - 1) * sizeof *u->Lq);
  if (!u->Phi || !u->Lq) {
    unc_process_free(u);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (size_t i = 0; i + 1 < n && !st; i++) {
    double h = t[i + 1] - t[i];
    /* evenly sampled films repeat one step: reuse it */
    if (i > 0 && fabs(h - (t[i] - t[i - 1])) <= 1e-12 * fabs(h)) {
      memcpy(u->Phi[i], u->Phi[i - 1], sizeof u->Phi[i]);
      memcpy(u->Lq[i], u->Lq[i - 1], sizeof u->Lq[i]);
    } else {
      st = unc_step(u, F, h, u->Phi[i], u->Lq[i]);
    }
  }
  if (st)
    unc_process_free(u);
  return st;
}

void unc_process_free(unc_process *u) {
  free(u->Phi);
  free(u->Lq);
  u->Phi = NULL;
  u->Lq = NULL;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double unc_omega_from_sd(int m, const double *sd_val, const double *sd_rate,
                         size_t n, size_t edge) {
  /* r_m = sd_g' / sd_g at omega_c = 1 */
  double t2[2] = {0.0, 1.0};
  unc_process u;
  if (unc_process_init(&u, m, 1.0, t2, 2))
    return NAN;
  double rm = u.sd_gd / u.sd_g;
  unc_process_free(&u);
  if (n <= 2 * edge + 2)
    edge = 0;
  double *r = malloc(n * sizeof *r);
  if (!r)
    return NAN;
  size_t k = 0;
  for (size_t i = edge; i + edge < n; i++)
    if (sd_val[i] > 0.0 && sd_rate[i] > 0.0 && isfinite(sd_rate[i] / sd_val[i]))
      r[k++] = sd_rate[i] / sd_val[i];
  double w = NAN;
  if (k > 0) {
    qsort(r, k, sizeof *r, cmp_double);
    w = (k % 2 ? r[k / 2] : 0.5 * (r[k / 2 - 1] + r[k / 2])) / rm;
  }
  free(r);
  return w;
}

void unc_process_draw(const unc_process *u, gsl_rng *rng, double *g,
                      double *gd) {
  const int m = u->m;
  double x[UNC_MMAX] = {0}, z[UNC_MMAX];
  for (int a = 0; a < m; a++)
    z[a] = gsl_ran_gaussian_ziggurat(rng, 1.0);
  for (int a = 0; a < m; a++)
    for (int b = 0; b <= a; b++)
      x[a] += u->Lp[a][b] * z[b];
  for (size_t i = 0;; i++) {
    g[i] = x[0] / u->sd_g;
    gd[i] = x[1] / u->sd_gd;
    if (i + 1 == u->n)
      break;
    double y[UNC_MMAX] = {0};
    for (int a = 0; a < m; a++)
      z[a] = gsl_ran_gaussian_ziggurat(rng, 1.0);
    for (int a = 0; a < m; a++) {
      for (int b = 0; b < m; b++)
        y[a] += u->Phi[i][a][b] * x[b];
      for (int b = 0; b <= a; b++)
        y[a] += u->Lq[i][a][b] * z[b];
    }
    memcpy(x, y, sizeof x);
  }
}

void unc_process_cov_rows(const unc_process *u, size_t i, size_t jmax,
                          double (*c)[2][2]) {
  const int m = u->m;
  double M[UNC_MMAX][UNC_MMAX]; /* cov(x(t_j), x(t_i)) */
  memcpy(M, u->P, sizeof M);
  const double s[2] = {u->sd_g, u->sd_gd};
  for (size_t j = i;; j++) {
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 2; b++)
        c[j - i][a][b] = M[a][b] / (s[a] * s[b]);
    if (j == jmax)
      break;
    double N[UNC_MMAX][UNC_MMAX] = {{0}};
    for (int a = 0; a < m; a++)
      for (int b = 0; b < m; b++)
        for (int k = 0; k < m; k++)
          N[a][b] += u->Phi[j][a][k] * M[k][b];
    memcpy(M, N, sizeof M);
  }
}
