/* The collocation's exact Hessian (optimize/direct/direct_hs.c,
 * direct_hs_hessian) against central differences of the defect's analytic
 * Jacobian, on windows of the kip-up with the
 * exact stops and with the stops smoothed (direct_smooth, where the
 * spring's curvature enters), inside and beyond the stops, and on the
 * example problem (linear: its defect's Hessian comes from t_f alone). */
#include "../optimize/direct/direct_hs.c"
#include "../optimize/direct/direct_smooth.c"
#include "../optimize/problem/ocp.c"

#include "kip_test.h"
#include "kip_testmodel.h"

#include <math.h>
#include <string.h>

enum { NW = HS_MAXW };

/* mu^T defect's gradient over w, from direct_hs_defect's Jacobian. */
static void defect_gradient(const ocp *p, const double *w, double D,
                            const double *mu, double *g) {
  int nx = p->nx, nu = p->nu, nz = nx + nu, nw = 2 * nz + 1;
  direct_eval e0, e1;
  double d[OCP_MAXX], J[OCP_MAXX * NW];
  direct_eval_at(p, w, w + nx, &e0);
  direct_eval_at(p, w + nz, w + nz + nx, &e1);
  direct_hs_defect(p, w, w + nx, &e0, w + nz, w + nz + nx, &e1, w[nw - 1], D, d,
                   J, NULL);
  for (int q = 0; q < nw; q++) {
    g[q] = 0;
    for (int i = 0; i < nx; i++)
      g[q] += mu[i] * J[i * nw + q];
  }
}

/* The worst difference between direct_hs_hessian and central differences
 * of defect_gradient, relative to the Hessian's largest entry, over
 * `trials` windows; *asym its largest asymmetry. */
static double worst_error(const ocp *p, int trials, unsigned long seed,
                          int near_stops, double *asym) {
  int nx = p->nx, nu = p->nu, nz = nx + nu, nw = 2 * nz + 1;
  unsigned long s = seed;
  double worst = 0;
  *asym = 0;
  for (int t = 0; t < trials; t++) {
    double w[NW], mu[OCP_MAXX], H[NW * NW];
    double D = kip_test_rand(&s, 0.002, 0.01);
    for (int k = 0; k < 2; k++) {
      double *x = w + k * nz;
      for (int i = 0; i < nx; i++)
        x[i] = kip_test_rand(&s, -2, 2);
      if (nx == KIP_NX) {
        x[KIP_THETA] = kip_test_rand(&s, 0.6, 2.5);
        x[KIP_PSI] = kip_test_rand(&s, -0.4, 1.9);
        if (near_stops && t % 2) { /* past the shoulder and the hip stop */
          x[KIP_THETA] = kip_test_rand(&s, 0.3, 0.45);
          x[KIP_PSI] = kip_test_rand(&s, 2.2, 2.5);
        }
      }
      for (int j = 0; j < nu; j++)
        x[nx + j] = kip_test_rand(&s, -150, 150) / (nx == KIP_NX ? 1 : 150);
    }
    w[nw - 1] = kip_test_rand(&s, 1.5, 2.5);
    for (int i = 0; i < nx; i++)
      mu[i] = kip_test_rand(&s, -1, 1);
    direct_eval e0, e1;
    direct_eval_at(p, w, w + nx, &e0);
    direct_eval_at(p, w + nz, w + nz + nx, &e1);
    direct_hs_hessian(p, w, &e0, &e1, D, mu, H);
    double scale = 0;
    for (int r = 0; r < nw; r++)
      for (int q = 0; q < nw; q++) {
        scale = fmax(scale, fabs(H[r * nw + q]));
        *asym = fmax(*asym, fabs(H[r * nw + q] - H[q * nw + r]));
      }
    for (int q = 0; q < nw; q++) {
      double h = 1e-5 * fmax(1, fabs(w[q])), wp[NW], wm[NW], gp[NW], gm[NW];
      memcpy(wp, w, sizeof wp);
      memcpy(wm, w, sizeof wm);
      wp[q] += h;
      wm[q] -= h;
      defect_gradient(p, wp, D, mu, gp);
      defect_gradient(p, wm, D, mu, gm);
      for (int r = 0; r < nw; r++)
        worst = fmax(worst, fabs(H[r * nw + q] - (gp[r] - gm[r]) / (2 * h)) /
                                (scale + 1e-12));
    }
  }
  return worst;
}

static void test_kipup_exact_stops(void) {
  ocp p;
  CHECK(ocp_kipup(&p, "data/subject.ini", "data/limits.ini",
                  "data/table1.ini") == 0,
        "%s", kip_error_message());
  double asym, e = worst_error(&p, 60, 31, 1, &asym);
  printf("  kip-up, exact stops: worst %.2g of the Hessian's scale\n", e);
  CHECK(e < 1e-6, "worst %g", e);
  CHECK(asym == 0, "asymmetric by %g", asym);
}

static void test_kipup_smoothed_stops(void) {
  ocp p;
  CHECK(ocp_kipup(&p, "data/subject.ini", "data/limits.ini",
                  "data/table1.ini") == 0,
        "%s", kip_error_message());
  /* eps large enough that differences resolve the spring's curvature */
  direct_smooth sm;
  direct_smooth_init(&sm, &p, 0.05);
  CHECK(sm.q.hessian != NULL, "the smoothed problem has no Hessian");
  double asym, e = worst_error(&sm.q, 60, 47, 1, &asym);
  printf("  kip-up, stops smoothed by 0.05 rad: worst %.2g\n", e);
  CHECK(e < 1e-6, "worst %g", e);
  CHECK(asym == 0, "asymmetric by %g", asym);
}

static void test_example(void) {
  ocp p;
  ocp_example(&p);
  double asym, e = worst_error(&p, 20, 5, 0, &asym);
  printf("  example problem: worst %.2g\n", e);
  CHECK(e < 1e-7, "worst %g", e);
}

int main(void) {
  KIP_RUN(test_kipup_exact_stops);
  KIP_RUN(test_kipup_smoothed_stops);
  KIP_RUN(test_example);
  KIP_TEST_EXIT();
}
