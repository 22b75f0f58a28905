#include "direct_mesh.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void direct_mesh_uniform(direct_point *d) {
  size_t m = d->n - 1;
  for (size_t k = 0; k <= m; k++)
    d->tau[k] = (double)k / m;
  d->tau[m] = 1; /* exactly */
}

/* Half of the mesh around node k: the weight its limit multipliers carry. */
static double node_share(const double *tau, size_t n, size_t k) {
  double a = k > 0 ? tau[k] - tau[k - 1] : 0;
  double b = k + 1 < n ? tau[k + 1] - tau[k] : 0;
  return 0.5 * (a + b);
}

static void hermite_state(const ocp *p, const direct_point *d, size_t k,
                          double a, double *x) {
  int nx = p->nx;
  const double *x0 = d->x + k * nx, *x1 = x0 + nx;
  double f0[OCP_MAXX], f1[OCP_MAXX];
  double h = d->tf * (d->tau[k + 1] - d->tau[k]);
  p->dynamics(p, x0, d->u + k * p->nu, f0, NULL, NULL);
  p->dynamics(p, x1, d->u + (k + 1) * p->nu, f1, NULL, NULL);
  double a2 = a * a, a3 = a2 * a;
  double h00 = 2 * a3 - 3 * a2 + 1, h10 = a3 - 2 * a2 + a;
  double h01 = -2 * a3 + 3 * a2, h11 = a3 - a2;
  for (int i = 0; i < nx; i++)
    x[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The sorted, de-duplicated points strictly inside old's intervals. */
static size_t clean_points(const direct_point *old, const double *pts,
                           size_t npts, double *q) {
  size_t m = 0;
  for (size_t i = 0; i < npts; i++)
    if (pts[i] > 1e-12 && pts[i] < 1 - 1e-12)
      q[m++] = pts[i];
  qsort(q, m, sizeof *q, cmp_double);
  size_t w = 0, k = 0;
  for (size_t i = 0; i < m; i++) {
    while (k + 1 < old->n && old->tau[k + 1] <= q[i])
      k++;
    double lo = fmax(old->tau[k], w ? q[w - 1] : 0);
    if (q[i] - lo > 1e-12 &&
        (k + 1 >= old->n || old->tau[k + 1] - q[i] > 1e-12))
      q[w++] = q[i];
  }
  return w;
}

int direct_mesh_insert(const ocp *p, const direct_point *old, const double *pts,
                       size_t npts, direct_point *out) {
  double *q = malloc((npts ? npts : 1) * sizeof *q);
  if (!q)
    return kip_error(KIP_ESYSTEM, "out of memory");
  size_t m = clean_points(old, pts, npts, q);
  size_t n = old->n + m;
  int st = direct_point_alloc(out, p, n);
  if (st) {
    free(q);
    return st;
  }
  int nx = p->nx, nu = p->nu;
  out->tf = old->tf;
  out->has_mult = old->has_mult;
  out->mu_at_end = old->mu_at_end;
  /* First pass: nodes, states, controls, limit- and state-bound-multiplier
   * densities. */
  size_t e = 0, iq = 0;
  for (size_t k = 0; k < old->n; k++) {
    double sk = node_share(old->tau, old->n, k);
    out->tau[e] = old->tau[k];
    memcpy(out->x + e * nx, old->x + k * nx, sizeof(double) * nx);
    for (int j = 0; j < nu; j++) {
      out->u[e * nu + j] = old->u[k * nu + j];
      out->mlo[e * nu + j] = old->mlo[k * nu + j] / sk;
      out->mhi[e * nu + j] = old->mhi[k * nu + j] / sk;
    }
    for (int i = 0; i < nx; i++)
      out->mx[e * nx + i] = old->mx[k * nx + i] / sk;
    if (k + 1 < old->n)
      memcpy(out->mu + e * nx, old->mu + k * nx, sizeof(double) * nx);
    e++;
    if (k + 1 == old->n)
      break;
    double sk1 = node_share(old->tau, old->n, k + 1);
    double D = old->tau[k + 1] - old->tau[k];
    for (; iq < m && q[iq] < old->tau[k + 1]; iq++, e++) {
      double a = (q[iq] - old->tau[k]) / D;
      out->tau[e] = q[iq];
      hermite_state(p, old, k, a, out->x + e * nx);
      for (int j = 0; j < nu; j++) {
        out->u[e * nu + j] =
            (1 - a) * old->u[k * nu + j] + a * old->u[(k + 1) * nu + j];
        out->mlo[e * nu + j] = (1 - a) * old->mlo[k * nu + j] / sk +
                               a * old->mlo[(k + 1) * nu + j] / sk1;
        out->mhi[e * nu + j] = (1 - a) * old->mhi[k * nu + j] / sk +
                               a * old->mhi[(k + 1) * nu + j] / sk1;
      }
      for (int i = 0; i < nx; i++)
        out->mx[e * nx + i] = (1 - a) * old->mx[k * nx + i] / sk +
                              a * old->mx[(k + 1) * nx + i] / sk1;
      memcpy(out->mu + e * nx, old->mu + k * nx, sizeof(double) * nx);
    }
  }
  free(q);
  out->tau[0] = 0;
  out->tau[n - 1] = 1;
  /* Second pass: densities back to multipliers on the new mesh. */
  for (size_t k = 0; k < n; k++) {
    double s = node_share(out->tau, n, k);
    for (int j = 0; j < nu; j++) {
      out->mlo[k * nu + j] *= s;
      out->mhi[k * nu + j] *= s;
    }
    for (int i = 0; i < nx; i++)
      out->mx[k * nx + i] *= s;
  }
  return KIP_OK;
}
