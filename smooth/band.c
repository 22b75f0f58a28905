#include "band.h"

#include "kip_error.h"

#include <stdlib.h>
#include <string.h>

int smooth_band_alloc(smooth_band *m, size_t n, size_t b) {
  m->n = n;
  m->b = b;
  m->a = calloc(n * (b + 1), sizeof *m->a);
  if (!m->a)
    return kip_error(KIP_ESYSTEM, "out of memory (band matrix %zu x %zu)", n,
                     b);
  return KIP_OK;
}

void smooth_band_free(smooth_band *m) {
  free(m->a);
  memset(m, 0, sizeof *m);
}

void smooth_band_zero(smooth_band *m) {
  memset(m->a, 0, m->n * (m->b + 1) * sizeof *m->a);
}

void smooth_band_copy(smooth_band *dst, const smooth_band *src) {
  memcpy(dst->a, src->a, src->n * (src->b + 1) * sizeof *src->a);
}

double smooth_band_get(const smooth_band *m, size_t i, size_t j) {
  if (j > i) {
    size_t t = i;
    i = j;
    j = t;
  }
  if (i - j > m->b)
    return 0.0;
  return *smooth_band_ref(m, i, j);
}

static size_t band_lo(size_t i, size_t b) {
  return i > b ? i - b : 0;
}

/* Row i of the factorization: L(i, j) for j < i, then D(i).  The tangent
 * lines are the same sums differentiated term by term (product rule). */
int smooth_band_ldlt(smooth_band *g, smooth_band *dg) {
  const size_t n = g->n, b = g->b;
  for (size_t i = 0; i < n; i++) {
    size_t lo = band_lo(i, b);
    for (size_t j = lo; j < i; j++) {
      double s = *smooth_band_ref(g, i, j), ds = 0.0;
      if (dg)
        ds = *smooth_band_ref(dg, i, j);
      for (size_t k = lo; k < j; k++) {
        double lik = *smooth_band_ref(g, i, k), ljk = *smooth_band_ref(g, j, k);
        double dk = *smooth_band_ref(g, k, k);
        s -= lik * ljk * dk;
        if (dg)
          ds -= (*smooth_band_ref(dg, i, k) * ljk +
                 lik * *smooth_band_ref(dg, j, k)) *
                    dk +
                lik * ljk * *smooth_band_ref(dg, k, k);
      }
      double dj = *smooth_band_ref(g, j, j);
      double lij = s / dj;
      *smooth_band_ref(g, i, j) = lij;
      if (dg)
        *smooth_band_ref(dg, i, j) =
            (ds - lij * *smooth_band_ref(dg, j, j)) / dj;
    }
    double d = *smooth_band_ref(g, i, i),
           dd = dg ? *smooth_band_ref(dg, i, i) : 0;
    for (size_t k = lo; k < i; k++) {
      double lik = *smooth_band_ref(g, i, k), dk = *smooth_band_ref(g, k, k);
      d -= lik * lik * dk;
      if (dg)
        dd -= 2.0 * lik * *smooth_band_ref(dg, i, k) * dk +
              lik * lik * *smooth_band_ref(dg, k, k);
    }
    if (!(d > 0.0))
      return kip_error(KIP_ENUMERIC,
                       "band factorization: pivot %zu is %g (matrix not "
                       "positive definite)",
                       i, d);
    *smooth_band_ref(g, i, i) = d;
    if (dg)
      *smooth_band_ref(dg, i, i) = dd;
  }
  return KIP_OK;
}

void smooth_band_solve(const smooth_band *f, double *x) {
  const size_t n = f->n, b = f->b;
  for (size_t i = 0; i < n; i++) /* L z = x */
    for (size_t k = band_lo(i, b); k < i; k++)
      x[i] -= *smooth_band_ref(f, i, k) * x[k];
  for (size_t i = 0; i < n; i++) /* D w = z */
    x[i] /= *smooth_band_ref(f, i, i);
  for (size_t i = n; i-- > 0;) { /* L^T x = w */
    size_t hi = i + b < n ? i + b : n - 1;
    for (size_t k = i + 1; k <= hi; k++)
      x[i] -= *smooth_band_ref(f, k, i) * x[k];
  }
}

/* From L^T X = D^-1 L^-1 (upper triangle of the right side is zero):
 *   X(i, j) = -sum_{k=j+1}^{j+b} L(k, j) X(k, i)          i > j
 *   X(j, j) = 1/D(j) - sum_{k=j+1}^{j+b} L(k, j) X(k, j)
 * Every X(k, i) needed has |k - i| < b and a column index above j, so the
 * band is filled from the bottom right corner upward (Hutchinson & de Hoog
 * 1985, eq. 2.5). */
void smooth_band_inverse(const smooth_band *f, const smooth_band *df,
                         smooth_band *s, smooth_band *ds) {
  const size_t n = f->n, b = f->b;
  const int tangent = df && ds;
  for (size_t j = n; j-- > 0;) {
    size_t hi = j + b < n ? j + b : n - 1;
    for (size_t i = hi; i > j; i--) {
      double acc = 0.0, dacc = 0.0;
      for (size_t k = j + 1; k <= hi; k++) {
        double lkj = *smooth_band_ref(f, k, j);
        double xki = smooth_band_get(s, k, i);
        acc -= lkj * xki;
        if (tangent)
          dacc -= *smooth_band_ref(df, k, j) * xki +
                  lkj * smooth_band_get(ds, k, i);
      }
      *smooth_band_ref(s, i, j) = acc;
      if (tangent)
        *smooth_band_ref(ds, i, j) = dacc;
    }
    double dj = *smooth_band_ref(f, j, j);
    double acc = 1.0 / dj, dacc = 0.0;
    if (tangent)
      dacc = -*smooth_band_ref(df, j, j) / (dj * dj);
    for (size_t k = j + 1; k <= hi; k++) {
      double lkj = *smooth_band_ref(f, k, j), xkj = *smooth_band_ref(s, k, j);
      acc -= lkj * xkj;
      if (tangent)
        dacc -=
            *smooth_band_ref(df, k, j) * xkj + lkj * *smooth_band_ref(ds, k, j);
    }
    *smooth_band_ref(s, j, j) = acc;
    if (tangent)
      *smooth_band_ref(ds, j, j) = dacc;
  }
}

double smooth_band_quad(const smooth_band *m, size_t start, const double *v,
                        size_t len) {
  double q = 0.0;
  for (size_t a = 0; a < len; a++) {
    if (v[a] == 0.0)
      continue;
    q += v[a] * v[a] * *smooth_band_ref(m, start + a, start + a);
    for (size_t c = 0; c < a; c++)
      q += 2.0 * v[a] * v[c] * smooth_band_get(m, start + a, start + c);
  }
  return q;
}
