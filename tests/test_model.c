/* The equations of motion of docs/model.md §3 against independent truths:
 * energy conservation, finite differences, and the linearized swing. */
#include "kip_error.h"
#include "kip_limits.h"
#include "kip_model.h"
#include "kip_ode.h"
#include "kip_test.h"
#include "kip_testmodel.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>
#include <stdlib.h>
#include <string.h>

static int rhs_free(double t, const double *y, double *ydot, void *user) {
  const double u[2] = {0, 0};
  kip_f(user, y, u, ydot);
  return 0;
}

static int jac_free(double t, const double *y, double *J, void *user) {
  double fX[6][6], fu[6][2];
  const double u[2] = {0, 0};
  kip_jacobians(user, y, u, fX, fu);
  memcpy(J, fX, sizeof fX);
  return 0;
}

static double energy(const kip_model *m, const double *X) {
  return kip_kinetic_energy(&m->c, X) + kip_potential_energy(&m->c, X);
}

/* u = 0, no stops: a large-amplitude 3 s swing keeps its energy to
 * integrator precision.  Drift is relative to the potential-energy scale
 * M+N+V+W+R (the energy needed to lift the hanging body by one radian's
 * worth of each lever arm), because E itself may pass through zero. */
static void test_energy_conserved(void) {
  kip_model m = kip_test_model(0);
  kip_ode_opts o = {KIP_ODE_BDF, 1e-10, 1e-12, 0, 100000};
  kip_ode *ode;
  double X[6] = {1.2, 1.0, 0.8, -2.0, -0.5, 3.0};
  CHECK(kip_ode_create(&ode, 6, rhs_free, jac_free, &m, &o) == 0, "create");
  CHECK(kip_ode_start(ode, 0, X) == 0, "start");
  double E0 = energy(&m, X);
  double scale = m.c.M + m.c.N + m.c.V + m.c.W + m.c.R;
  double drift = 0;
  for (int k = 1; k <= 300; k++) {
    CHECK(kip_ode_advance(ode, 0.01 * k, X) == 0, "advance");
    double d = fabs(energy(&m, X) - E0) / scale;
    if (d > drift)
      drift = d;
  }
  long steps;
  kip_ode_stats(ode, &steps, NULL);
  printf("  energy drift over 3 s at rtol 1e-10: %.3g (relative), %ld steps\n",
         drift, steps);
  CHECK(drift < 1e-8, "drift %g", drift);
  kip_ode_free(ode);
}

static void random_state(unsigned long *s, double X[6]) {
  X[0] = kip_test_rand(s, -3, 3);
  X[1] = kip_test_rand(s, -8, 8);
  X[2] = kip_test_rand(s, -0.4, 2.9);
  X[3] = kip_test_rand(s, -5, 5);
  X[4] = kip_test_rand(s, -0.5, 2.0);
  X[5] = kip_test_rand(s, -5, 5);
}

static double rel_err(double a, double b, double scale) {
  return fabs(a - b) / (fabs(b) > scale ? fabs(b) : scale);
}

/* f_X, f_u against central differences on random states, with and without
 * the stops (states chosen inside and beyond the stops, never on a kink). */
static void check_jacobians(int use_stops, unsigned long seed) {
  kip_model m = kip_test_model(use_stops);
  unsigned long s = seed;
  double worst = 0;
  for (int trial = 0; trial < 50; trial++) {
    double X[6], u[2], fX[6][6], fu[6][2];
    random_state(&s, X);
    if (use_stops && trial % 2) {
      X[2] = kip_test_rand(&s, -0.8, -0.55); /* shoulder stop engaged */
      X[4] = kip_test_rand(&s, 2.15, 2.4);   /* hip stop engaged */
    }
    u[0] = kip_test_rand(&s, -130, 200);
    u[1] = kip_test_rand(&s, -200, 200);
    kip_jacobians(&m, X, u, fX, fu);
    double f0[6];
    kip_f(&m, X, u, f0);
    double fscale = 0;
    for (int i = 0; i < 6; i++)
      fscale = fmax(fscale, fabs(f0[i]));
    for (int j = 0; j < 6; j++) {
      double h = 1e-6 * fmax(1, fabs(X[j])), Xp[6], Xm[6], fp[6], fm[6];
      memcpy(Xp, X, sizeof Xp);
      memcpy(Xm, X, sizeof Xm);
      Xp[j] += h;
      Xm[j] -= h;
      kip_f(&m, Xp, u, fp);
      kip_f(&m, Xm, u, fm);
      for (int i = 0; i < 6; i++) {
        double fd = (fp[i] - fm[i]) / (2 * h);
        double e = rel_err(fX[i][j], fd, 1e-3 * fscale + 1);
        if (e > worst)
          worst = e;
      }
    }
    for (int j = 0; j < 2; j++) {
      double h = 1e-3, up[2] = {u[0], u[1]}, um[2] = {u[0], u[1]}, fp[6], fm[6];
      up[j] += h;
      um[j] -= h;
      kip_f(&m, X, up, fp);
      kip_f(&m, X, um, fm);
      for (int i = 0; i < 6; i++) {
        double e = rel_err(fu[i][j], (fp[i] - fm[i]) / (2 * h), 1e-6);
        if (e > worst)
          worst = e;
      }
    }
  }
  printf("  worst relative Jacobian error (stops %s): %.2g\n",
         use_stops ? "on" : "off", worst);
  CHECK(worst < 1e-6, "worst %g", worst);
}

static void test_jacobians_free(void) {
  check_jacobians(0, 12345);
}
static void test_jacobians_with_stops(void) {
  check_jacobians(1, 777);
}

/* A state and controls; every fourth trial (from the second) past the
 * shoulder's and the hip's stop. */
static void random_input(unsigned long *s, int trial, double X[6],
                         double u[2]) {
  random_state(s, X);
  if (trial % 4 == 1) {
    X[2] = kip_test_rand(s, -0.8, -0.55);
    X[4] = kip_test_rand(s, 2.15, 2.4);
  }
  u[0] = kip_test_rand(s, -130, 200);
  u[1] = kip_test_rand(s, -200, 200);
}

/* kip_f_jacobians shares the mass matrix, its factor and the trigonometry
 * between f and its Jacobians; the optimizers' results may not move by it,
 * so its f and Jacobians are kip_f's and kip_jacobians' to the bit (with
 * and without the stops, inside and beyond them). */
static void test_f_jacobians_same_bits(void) {
  unsigned long s = 4242;
  int differ = 0;
  for (int trial = 0; trial < 200; trial++) {
    kip_model m = kip_test_model(trial % 2);
    double X[6], u[2], f0[6], f1[6], fX0[6][6], fX1[6][6], fu0[6][2], fu1[6][2];
    random_input(&s, trial, X, u);
    kip_f(&m, X, u, f0);
    kip_jacobians(&m, X, u, fX0, fu0);
    kip_f_jacobians(&m, X, u, f1, fX1, fu1);
    differ += memcmp(f0, f1, sizeof f0) != 0 ||
              memcmp(fX0, fX1, sizeof fX0) != 0 ||
              memcmp(fu0, fu1, sizeof fu0) != 0;
  }
  CHECK(differ == 0, "%d of 200 states differ", differ);
}

/* w^T f's gradient over z = (X, u), from the analytic Jacobians. */
static void weighted_gradient(const kip_model *m, const double z[8],
                              const double w[6], double g[8]) {
  double fX[6][6], fu[6][2];
  kip_jacobians(m, z, z + 6, fX, fu);
  for (int q = 0; q < 8; q++) {
    g[q] = 0;
    for (int i = 0; i < 6; i++)
      g[q] += w[i] * (q < 6 ? fX[i][q] : fu[i][q - 6]);
  }
}

/* kip_f_hessian against central differences of the analytic Jacobians
 * (themselves checked against differences of f above), on random states
 * and weights, with and without the stops (inside and beyond them, never
 * on a kink); and symmetric, as a Hessian is. */
static void test_f_hessian(void) {
  unsigned long s = 2718;
  double worst = 0, asym = 0;
  for (int trial = 0; trial < 100; trial++) {
    kip_model m = kip_test_model(trial % 2);
    double z[8], w[6], H[8][8];
    random_input(&s, trial, z, z + 6);
    for (int i = 0; i < 6; i++)
      w[i] = kip_test_rand(&s, -1, 1);
    kip_f_hessian(&m, z, z + 6, w, H);
    double hscale = 0;
    for (int r = 0; r < 8; r++)
      for (int q = 0; q < 8; q++) {
        hscale = fmax(hscale, fabs(H[r][q]));
        asym = fmax(asym, fabs(H[r][q] - H[q][r]));
      }
    for (int q = 0; q < 8; q++) {
      double h = (q < 6 ? 1e-5 : 1e-2) * fmax(1, fabs(z[q]));
      double zp[8], zm[8], gp[8], gm[8];
      memcpy(zp, z, sizeof zp);
      memcpy(zm, z, sizeof zm);
      zp[q] += h;
      zm[q] -= h;
      weighted_gradient(&m, zp, w, gp);
      weighted_gradient(&m, zm, w, gm);
      for (int r = 0; r < 8; r++) {
        double e = fabs(H[r][q] - (gp[r] - gm[r]) / (2 * h)) / (hscale + 1);
        worst = fmax(worst, e);
      }
    }
  }
  printf("  worst Hessian error against differences: %.2g of its scale\n",
         worst);
  CHECK(worst < 1e-6, "worst %g", worst);
  CHECK(asym == 0, "not symmetric by %g", asym);
}

/* The limit functions' state derivatives against central differences,
 * away from the clipping and capping kinks. */
static void test_limit_derivatives(void) {
  kip_limits lim;
  CHECK(kip_limits_read("data/limits.ini", &lim) == 0, "%s",
        kip_error_message());
  unsigned long s = 99;
  double worst = 0;
  int compared = 0;
  for (int trial = 0; trial < 200; trial++) {
    double X[6];
    random_state(&s, X);
    X[4] = kip_test_rand(&s, -1.5, 2.5);
    double lo[2], hi[2], dlo[2][6], dhi[2][6];
    kip_limits_eval(&lim, X, lo, hi, dlo, dhi);
    for (int j = 0; j < 6; j++) {
      double h = 1e-6, Xp[6], Xm[6], lp[2], hp[2], lm[2], hm[2];
      memcpy(Xp, X, sizeof Xp);
      memcpy(Xm, X, sizeof Xm);
      Xp[j] += h;
      Xm[j] -= h;
      kip_limits_eval(&lim, Xp, lp, hp, NULL, NULL);
      kip_limits_eval(&lim, Xm, lm, hm, NULL, NULL);
      for (int i = 0; i < 2; i++) {
        double fdl = (lp[i] - lm[i]) / (2 * h), fdh = (hp[i] - hm[i]) / (2 * h);
        /* Skip a difference that straddles a kink (slopes disagree). */
        double Ll = lp[i] - lo[i], Lr = lo[i] - lm[i];
        double Hl = hp[i] - hi[i], Hr = hi[i] - hm[i];
        /* Smooth: the one-sided slopes differ by b'' h (~1e-4); across a
         * kink by the slope jump (~10 or more). */
        if (fabs(Ll - Lr) / h < 1e-2) {
          worst = fmax(worst, rel_err(dlo[i][j], fdl, 1));
          compared += dlo[i][j] != 0;
        }
        if (fabs(Hl - Hr) / h < 1e-2) {
          worst = fmax(worst, rel_err(dhi[i][j], fdh, 1));
          compared += dhi[i][j] != 0;
        }
      }
    }
  }
  printf(
      "  worst relative limit-derivative error: %.2g over %d non-zero slopes\n",
      worst, compared);
  CHECK(compared > 400, "compared only %d non-zero slopes", compared);
  CHECK(worst < 1e-6, "worst %g", worst);
}

/* The reconstructed Figure 8 values of docs/model.md §5.3 at a few angles,
 * with the clipping and the caps (ft-lb). */
static void test_limit_values(void) {
  kip_limits lim;
  CHECK(kip_limits_read("data/limits.ini", &lim) == 0, "%s",
        kip_error_message());
  double ftlb = KIP_FTLB;
  double X[6] = {0};
  double lo[2], hi[2];
  X[2] = 1.0;
  X[4] = 0.5;
  kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
  CHECK_CLOSE(hi[0] / ftlb, 150 + 10 - 15, 1e-12);
  CHECK_CLOSE(lo[0] / ftlb, -90 + 15 + 5, 1e-12);
  CHECK_CLOSE(hi[1] / ftlb, fmin(130 + 20 - 7.5, 160), 1e-12);
  CHECK_CLOSE(lo[1] / ftlb, -(150 + 30 - 6.25), 1e-12);
  X[2] = 4.0; /* 150 + 40 - 240 < 0: shoulder upper clipped to zero */
  X[4] = 0.7; /* 130 + 28 - 14.7 = 143.3, below the cap */
  kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
  CHECK(hi[0] == 0, "clipped upper %g", hi[0]);
  CHECK_CLOSE(lo[0] / ftlb, fmin(-90 + 60 + 80, 0), 1e-12);
  X[2] = -1.0; /* -90 - 15 + 5 = -100 exactly at the cap; -1.2 goes past */
  X[2] = -1.2;
  kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
  CHECK_CLOSE(lo[0] / ftlb, -100, 1e-12);
  CHECK(lim.stops.K == 1000 * ftlb, "K %g", lim.stops.K);
  CHECK(lim.stops.theta_lo == 0.5 && isinf(lim.stops.theta_hi), "stops");
}

/* Linearized at the hanging rest state, M0 q'' + K q = 0: the eigenvalues of
 * f_X(0) are +-i omega with omega^2 the generalized eigenvalues of (K, M0).
 * M0 and K are written out here from eq. 2.2.1, not taken from lib/. */
static void test_linear_swing_frequencies(void) {
  kip_model m = kip_test_model(0);
  const kip_consts *c = &m.c;
  double BC = c->B + c->C;
  double M0[3][3] = {
      {2 * (c->A + BC + c->D + c->E), 2 * c->F + BC + c->D + 2 * c->E,
       c->J + c->D + c->E},
      {2 * c->F + BC + c->D + 2 * c->E, 2 * (c->F + c->E), c->J + c->E},
      {c->J + c->D + c->E, c->J + c->E, c->J}};
  double g1 = c->M + c->N, g2 = c->V + c->W, g3 = c->R;
  double K[3][3] = {
      {g1 + g2 + g3, g2 + g3, g3}, {g2 + g3, g2 + g3, g3}, {g3, g3, g3}};
  gsl_matrix *A = gsl_matrix_alloc(3, 3), *B = gsl_matrix_alloc(3, 3);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      gsl_matrix_set(A, i, j, K[i][j]);
      gsl_matrix_set(B, i, j, M0[i][j]);
    }
  gsl_vector *ev = gsl_vector_alloc(3);
  gsl_eigen_gensymm_workspace *w = gsl_eigen_gensymm_alloc(3);
  gsl_eigen_gensymm(A, B, ev, w);
  double omega_ref[3];
  for (int i = 0; i < 3; i++)
    omega_ref[i] = sqrt(gsl_vector_get(ev, i));

  double X0[6] = {0}, u[2] = {0}, fX[6][6], fu[6][2];
  kip_jacobians(&m, X0, u, fX, fu);
  gsl_matrix *J = gsl_matrix_alloc(6, 6);
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++)
      gsl_matrix_set(J, i, j, fX[i][j]);
  gsl_vector_complex *lam = gsl_vector_complex_alloc(6);
  gsl_eigen_nonsymm_workspace *wn = gsl_eigen_nonsymm_alloc(6);
  CHECK(gsl_eigen_nonsymm(J, lam, wn) == 0, "eigen");
  double omega[3];
  int k = 0;
  for (int i = 0; i < 6; i++) {
    gsl_complex z = gsl_vector_complex_get(lam, i);
    CHECK(fabs(GSL_REAL(z)) < 1e-8, "undamped: real part %g", GSL_REAL(z));
    if (GSL_IMAG(z) > 0 && k < 3)
      omega[k++] = GSL_IMAG(z);
  }
  CHECK(k == 3, "three oscillatory modes, got %d", k);
  /* Sort both and compare. */
  for (int a = 0; a < 3; a++)
    for (int b = a + 1; b < 3; b++) {
      if (omega[b] < omega[a]) {
        double t = omega[a];
        omega[a] = omega[b];
        omega[b] = t;
      }
      if (omega_ref[b] < omega_ref[a]) {
        double t = omega_ref[a];
        omega_ref[a] = omega_ref[b];
        omega_ref[b] = t;
      }
    }
  printf("  linear swing periods: %.4f %.4f %.4f s\n", 2 * M_PI / omega[0],
         2 * M_PI / omega[1], 2 * M_PI / omega[2]);
  for (int i = 0; i < 3; i++)
    CHECK_CLOSE(omega[i], omega_ref[i], 1e-9);
  gsl_matrix_free(A);
  gsl_matrix_free(B);
  gsl_matrix_free(J);
  gsl_vector_free(ev);
  gsl_vector_complex_free(lam);
  gsl_eigen_gensymm_free(w);
  gsl_eigen_nonsymm_free(wn);
}

/* The conjugate momentum is dL/dphi': check against a difference of the
 * kinetic energy (the only part of L that depends on phi'). */
static void test_phi_momentum(void) {
  kip_model m = kip_test_model(0);
  double X[6] = {0.3, -1.5, 1.1, 2.0, 0.4, -0.7};
  double h = 1e-6, Xp[6], Xm[6];
  memcpy(Xp, X, sizeof X);
  memcpy(Xm, X, sizeof X);
  Xp[1] += h;
  Xm[1] -= h;
  double fd =
      (kip_kinetic_energy(&m.c, Xp) - kip_kinetic_energy(&m.c, Xm)) / (2 * h);
  CHECK_CLOSE(kip_phi_momentum(&m.c, X), fd, 1e-8);
}

int main(void) {
  KIP_RUN(test_energy_conserved);
  KIP_RUN(test_jacobians_free);
  KIP_RUN(test_jacobians_with_stops);
  KIP_RUN(test_f_jacobians_same_bits);
  KIP_RUN(test_f_hessian);
  KIP_RUN(test_limit_derivatives);
  KIP_RUN(test_limit_values);
  KIP_RUN(test_linear_swing_frequencies);
  KIP_RUN(test_phi_momentum);
  KIP_TEST_EXIT();
}
