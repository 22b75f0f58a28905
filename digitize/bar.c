/* The bar: the point the arm lines pass through in every frame.  Seen
 * end-on the bar is a small dark disk hidden by the fists, so it is found
 * from the tapes instead: the point most of the take's lines pass within
 * tol of (a deterministic RANSAC on pairs of lines, which the arm lines
 * win because they meet there in every frame), then the least-squares
 * point of its inlier lines. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>

static double dist(double qx, double qy, double px, double py, double ux,
                   double uy) {
  return fabs((qx - px) * uy - (qy - py) * ux);
}

/* How many of the lines pass within tol of q: blocks of 8 lines, each
 * line's test the same arithmetic as dist's, counted in doubles so that
 * the compiler does two lines at a time (vector compares). */
DIG_VECTOR_CLONES static int count_near(const double *restrict px,
                                        const double *restrict py,
                                        const double *restrict ux,
                                        const double *restrict uy, int n,
                                        double qx, double qy, double tol) {
  double acc[8] = {0};
  int k = 0;
  for (; k + 8 <= n; k += 8)
    for (int i = 0; i < 8; i++)
      acc[i] += fabs((qx - px[k + i]) * uy[k + i] -
                     (qy - py[k + i]) * ux[k + i]) <= tol
                    ? 1.0
                    : 0.0;
  int cnt = 0;
  for (int i = 0; i < 8; i++)
    cnt += (int)acc[i];
  for (; k < n; k++)
    cnt += dist(qx, qy, px[k], py[k], ux[k], uy[k]) <= tol;
  return cnt;
}

static int refine(const double *px, const double *py, const double *ux,
                  const double *uy, int n, double tol, double *bx, double *by,
                  int *cnt) {
  double a11 = 0, a12 = 0, a22 = 0, r1 = 0, r2 = 0;
  *cnt = 0;
  for (int i = 0; i < n; i++) {
    if (dist(*bx, *by, px[i], py[i], ux[i], uy[i]) > tol)
      continue;
    /* normal n = (uy, -ux): minimise sum (n . (b - p))^2 */
    double nx = uy[i], ny = -ux[i], c = nx * px[i] + ny * py[i];
    a11 += nx * nx, a12 += nx * ny, a22 += ny * ny;
    r1 += nx * c, r2 += ny * c;
    (*cnt)++;
  }
  double det = a11 * a22 - a12 * a12;
  if (*cnt < 2 || det < 1e-9 * (a11 + a22) * (a11 + a22))
    return 0;
  *bx = (a22 * r1 - a12 * r2) / det;
  *by = (a11 * r2 - a12 * r1) / det;
  return 1;
}

int dig_common_point(const double *px, const double *py, const double *ux,
                     const double *uy, int n, double tol, double *bx,
                     double *by, int *inliers) {
  unsigned long long rng = 0x2545F4914F6CDD1DULL;
  int best = 0;
  double best_x = 0, best_y = 0;
  for (int it = 0; it < 1500 && n >= 2; it++) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    int i = (int)(rng % (unsigned)n), j = (int)((rng >> 32) % (unsigned)n);
    double cr = ux[i] * uy[j] - uy[i] * ux[j];
    if (fabs(cr) < sin(5 * M_PI / 180))
      continue; /* nearly parallel: the meeting point is ill defined */
    double t = ((px[j] - px[i]) * uy[j] - (py[j] - py[i]) * ux[j]) / cr;
    double qx = px[i] + t * ux[i], qy = py[i] + t * uy[i];
    int cnt = count_near(px, py, ux, uy, n, qx, qy, tol);
    if (cnt > best) {
      best = cnt;
      best_x = qx;
      best_y = qy;
    }
  }
  if (best < 3)
    return kip_error(KIP_EINPUT, "no common point of the arm lines (the bar): "
                                 "give --bar x,y");
  int cnt = best;
  for (int pass = 0; pass < 3; pass++)
    if (!refine(px, py, ux, uy, n, tol, &best_x, &best_y, &cnt))
      break;
  *bx = best_x;
  *by = best_y;
  *inliers = cnt;
  return KIP_OK;
}
