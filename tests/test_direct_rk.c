/* optimize/direct/direct_rk (the shooting intervals' integrator) against
 * closed-form solutions: a forced oscillator, and a spring that engages
 * past an angle as the joint stops do (its derivative jumps there).  The
 * sensitivities against central differences of the closed forms, the
 * state-only pass against the sensitivity pass (the same steps, the same
 * bits), and the refusals. */
#include "../optimize/direct/direct_rk.c"

#include "kip_test.h"

#include <math.h>
#include <string.h>

/* ---- a forced oscillator: y1' = y2, y2' = -p y1 + q ------------------- */

static void osc_rhs(void *ud, double s, const double *y, double *f, double *fy,
                    double *fp) {
  const double *pq = ud;
  if (fy) {
    /* f is given: F(s, y) of the state pass */
    CHECK(f[0] == y[1] && f[1] == -pq[0] * y[0] + pq[1], "f at the stage");
    fy[0] = 0, fy[1] = 1, fy[2] = -pq[0], fy[3] = 0;
    fp[0] = 0, fp[1] = 0, fp[2] = -y[0], fp[3] = 1;
    return;
  }
  f[0] = y[1];
  f[1] = -pq[0] * y[0] + pq[1];
}

/* The closed form at s from (a, b) with parameters (p, q); v = (a, b, p, q). */
static void osc_exact(const double *v, double s, double *y) {
  double w = sqrt(v[2]), c = v[3] / v[2], A = v[0] - c;
  y[0] = c + A * cos(w * s) + v[1] / w * sin(w * s);
  y[1] = -A * w * sin(w * s) + v[1] * cos(w * s);
}

static void test_oscillator(void) {
  double v[4] = {0.3, -1.2, 40.0, 5.0}, pq[2] = {v[2], v[3]};
  double y[2] = {v[0], v[1]}, S[8] = {1, 0, 0, 0, 0, 1, 0, 0};
  direct_rk_stats st = {0};
  int rc =
      direct_rk_solve(osc_rhs, pq, 2, 2, 1e-11, 1e-11, 10000, 1.0, y, S, &st);
  CHECK(rc == KIP_OK, "rc %d", rc);
  double ye[2];
  osc_exact(v, 1.0, ye);
  for (int i = 0; i < 2; i++)
    CHECK_CLOSE(y[i], ye[i], 1e-9);
  /* dy/d(a, b, p, q) by central differences of the closed form */
  for (int c = 0; c < 4; c++) {
    double vp[4], vm[4], yp[2], ym[2], dh = 1e-5 * fmax(1, fabs(v[c]));
    memcpy(vp, v, sizeof vp), memcpy(vm, v, sizeof vm);
    vp[c] += dh, vm[c] -= dh;
    osc_exact(vp, 1.0, yp), osc_exact(vm, 1.0, ym);
    for (int i = 0; i < 2; i++)
      CHECK_CLOSE(S[i * 4 + c], (yp[i] - ym[i]) / (2 * dh), 1e-7);
  }
  CHECK(st.steps > 1 && st.jac_evals == 6 * st.steps + 1,
        "%ld steps, %ld Jacobians", st.steps, st.jac_evals);
}

/* ---- a stop: y1' = y2, y2' = -k max(0, y1), engaging at y1 = 0 --------- */

static void stop_rhs(void *ud, double s, const double *y, double *f, double *fy,
                     double *fp) {
  double k = *(const double *)ud, on = y[0] > 0;
  if (fy) {
    fy[0] = 0, fy[1] = 1, fy[2] = -k * on, fy[3] = 0;
    return;
  }
  f[0] = y[1];
  f[1] = -k * on * y[0];
}

/* From (a < 0, v > 0): free until y1 = 0 at s0 = -a/v, then the spring
 * (until it lets go, half a period later). */
static void stop_exact(double k, const double *y0, double s, double *y) {
  double w = sqrt(k), s0 = -y0[0] / y0[1];
  y[0] = y0[1] / w * sin(w * (s - s0));
  y[1] = y0[1] * cos(w * (s - s0));
}

static void test_stop_kink(void) {
  double k = 400, y0[2] = {-0.1, 1.0}, y[2], S[4] = {1, 0, 0, 1};
  direct_rk_stats st = {0};
  memcpy(y, y0, sizeof y);
  int rc =
      direct_rk_solve(stop_rhs, &k, 2, 0, 1e-11, 1e-11, 10000, 0.2, y, S, &st);
  CHECK(rc == KIP_OK, "rc %d", rc);
  double ye[2];
  stop_exact(k, y0, 0.2, ye);
  for (int i = 0; i < 2; i++)
    CHECK_CLOSE(y[i], ye[i], 1e-9);
  /* the step across the kink was retried shorter */
  CHECK(st.rejected > 0, "%ld rejected", st.rejected);
  /* The step across the kink differentiates its stages' F_y, which jump
   * there while the flow's derivative does not: an error of the order of
   * that step's share of the kink (3e-5 relative here), not of rtol. */
  for (int c = 0; c < 2; c++) {
    double yp0[2], ym0[2], yp[2], ym[2], dh = 1e-6;
    memcpy(yp0, y0, sizeof yp0), memcpy(ym0, y0, sizeof ym0);
    yp0[c] += dh, ym0[c] -= dh;
    stop_exact(k, yp0, 0.2, yp), stop_exact(k, ym0, 0.2, ym);
    for (int i = 0; i < 2; i++)
      CHECK_CLOSE(S[i * 2 + c], (yp[i] - ym[i]) / (2 * dh), 1e-4);
  }
  /* without sensitivities: the same steps, so the same bits */
  double y2[2];
  memcpy(y2, y0, sizeof y2);
  rc = direct_rk_solve(stop_rhs, &k, 2, 0, 1e-11, 1e-11, 10000, 0.2, y2, NULL,
                       NULL);
  CHECK(rc == KIP_OK && !memcmp(y, y2, sizeof y), "%.17g %.17g vs %.17g %.17g",
        y[0], y[1], y2[0], y2[1]);
}

static void test_refusals(void) {
  double k = 400, y[2] = {-0.1, 1.0};
  CHECK(direct_rk_solve(stop_rhs, &k, 2, 0, 1e-11, 1e-11, 3, 0.4, y, NULL,
                        NULL) == KIP_ENUMERIC,
        "three steps cannot reach the end");
  CHECK(direct_rk_solve(stop_rhs, &k, 0, 0, 1e-11, 1e-11, 100, 0.4, y, NULL,
                        NULL) == KIP_ENUMERIC,
        "no states");
  CHECK(direct_rk_solve(stop_rhs, &k, 2, 0, 1e-11, 1e-11, 100, 0, y, NULL,
                        NULL) == KIP_ENUMERIC,
        "an empty interval");
}

int main(void) {
  KIP_RUN(test_oscillator);
  KIP_RUN(test_stop_kink);
  KIP_RUN(test_refusals);
  KIP_TEST_EXIT();
}
