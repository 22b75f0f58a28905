#include "band.h"

#include "kip_error.h"

#include <stdlib.h>
#include <string.h>

int smooth_band_alloc(smooth_band *m, size_t n, size_t b) {
  if (b > SMOOTH_BAND_MAX) {
    memset(m, 0, sizeof *m);
    return kip_error(KIP_EUSAGE, "band matrix: half-bandwidth %zu > %d", b,
                     SMOOTH_BAND_MAX);
  }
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

/* Without the tangent, row i as a dot product of stored rows: with
 * t_k = L(i, k) D(k) kept as they are found, L(i, j) = (G(i, j) - sum_k
 * t_k L(j, k)) / D(j) and D(i) = G(i, i) - sum_k t_k L(i, k), so each term
 * is one multiply-add on two contiguous rows (REML factors G at every
 * trial p, and this is most of its time).  Rows i >= b have the full band,
 * and for the spline's bands (3 to 6) that loop is instantiated with b a
 * constant, which the compiler unrolls. */
static int band_pivot_error(size_t i, double d) {
  return kip_error(KIP_ENUMERIC,
                   "band factorization: pivot %zu is %g (matrix not "
                   "positive definite)",
                   i, d);
}

/* Row i of the plain factorization, any band. */
static int band_ldlt_row(smooth_band *g, size_t i, double *t) {
  const size_t b = g->b, w = b + 1, lo = band_lo(i, b);
  double *ri = &g->a[i * w + b - i]; /* ri[j] = element (i, j) */
  for (size_t j = lo; j < i; j++) {
    const double *rj = &g->a[j * w + b - j];
    size_t k0 = band_lo(j, b) > lo ? band_lo(j, b) : lo;
    double s = ri[j];
    for (size_t k = k0; k < j; k++)
      s -= t[k - lo] * rj[k];
    t[j - lo] = s;     /* L(i, j) D(j) */
    ri[j] = s / rj[j]; /* rj[j] = D(j) */
  }
  double d = ri[i];
  for (size_t k = lo; k < i; k++)
    d -= t[k - lo] * ri[k];
  if (!(d > 0.0))
    return band_pivot_error(i, d);
  ri[i] = d;
  return KIP_OK;
}

/* Row i of g set to h + p om (all three of g's layout): the sum REML
 * factors at every trial p, formed row by row as the factorization
 * reaches it instead of in a pass of its own. */
static inline void band_sum_row(smooth_band *g, size_t i, const double *h,
                                const double *om, double p) {
  const size_t w = g->b + 1;
  double *gi = &g->a[i * w];
  const double *hi = &h[i * w], *oi = &om[i * w];
  for (size_t c = 0; c < w; c++)
    gi[c] = hi[c] + p * oi[c];
}

/* h NULL: g holds G; else G = h + p om, written into g as it goes. */
#define BAND_LDLT_FIXED(B)                                                     \
  static int band_ldlt_##B(smooth_band *g, const double *h, const double *om,  \
                           double p) {                                         \
    const size_t n = g->n, w = (B) + 1;                                        \
    double t[B];                                                               \
    for (size_t i = 0; i < n && i < (B); i++) {                                \
      if (h)                                                                   \
        band_sum_row(g, i, h, om, p);                                          \
      if (band_ldlt_row(g, i, t))                                              \
        return KIP_ENUMERIC;                                                   \
    }                                                                          \
    for (size_t i = (B); i < n; i++) {                                         \
      double *ri = &g->a[i * w]; /* ri[c]: element (i, i - B + c) */           \
      if (h) {                                                                 \
        const double *hi = &h[i * w], *oi = &om[i * w];                        \
        _Pragma("GCC unroll 8") for (size_t c = 0; c <= (B); c++) ri[c] =      \
            hi[c] + p * oi[c];                                                 \
      }                                                                        \
      _Pragma("GCC unroll 8") for (size_t c = 0; c < (B); c++) {               \
        /* row j = i - B + c: its element (j, i - B + q) at rj[q + B - c] */   \
        const double *rj = &g->a[(i - (B) + c) * w + (B)-c];                   \
        double s = ri[c];                                                      \
        _Pragma("GCC unroll 8") for (size_t q = 0; q < c; q++) s -=            \
            t[q] * rj[q];                                                      \
        t[c] = s;                                                              \
        ri[c] = s / rj[c];                                                     \
      }                                                                        \
      double d = ri[B];                                                        \
      _Pragma("GCC unroll 8") for (size_t q = 0; q < (B); q++) d -=            \
          t[q] * ri[q];                                                        \
      if (!(d > 0.0))                                                          \
        return band_pivot_error(i, d);                                         \
      ri[B] = d;                                                               \
    }                                                                          \
    return KIP_OK;                                                             \
  }
BAND_LDLT_FIXED(3)
BAND_LDLT_FIXED(4)
BAND_LDLT_FIXED(5)
BAND_LDLT_FIXED(6)

static int band_ldlt_plain(smooth_band *g, const double *h, const double *om,
                           double p) {
  switch (g->b) {
  case 3: return band_ldlt_3(g, h, om, p);
  case 4: return band_ldlt_4(g, h, om, p);
  case 5: return band_ldlt_5(g, h, om, p);
  case 6: return band_ldlt_6(g, h, om, p);
  default: break;
  }
  double t[SMOOTH_BAND_MAX];
  for (size_t i = 0; i < g->n; i++) {
    if (h)
      band_sum_row(g, i, h, om, p);
    if (band_ldlt_row(g, i, t))
      return KIP_ENUMERIC;
  }
  return KIP_OK;
}

/* With the tangent: the plain rows' sums (t_k = L(i, k) D(k) kept as
 * found) differentiated term by term, dt_k = dL(i, k) D(k) + L(i, k)
 * dD(k):
 *   L(i, j) D(j) = G(i, j) - sum_k t_k L(j, k),
 *   d(L(i, j) D(j)) = dG(i, j) - sum_k (dt_k L(j, k) + t_k dL(j, k)),
 *   dL(i, j) = (d(L(i, j) D(j)) - L(i, j) dD(j)) / D(j),
 * and D(i), dD(i) the same with j = i.  Two contiguous rows per term, as
 * in the plain factorization; once per fit with covariance. */
static int band_ldlt_tangent(smooth_band *g, smooth_band *dg) {
  const size_t n = g->n, b = g->b, w = b + 1;
  double t[SMOOTH_BAND_MAX], dt[SMOOTH_BAND_MAX];
  for (size_t i = 0; i < n; i++) {
    const size_t lo = band_lo(i, b);
    double *ri = &g->a[i * w + b - i], *dri = &dg->a[i * w + b - i];
    for (size_t j = lo; j < i; j++) {
      const double *rj = &g->a[j * w + b - j], *drj = &dg->a[j * w + b - j];
      size_t k0 = band_lo(j, b) > lo ? band_lo(j, b) : lo;
      double sv = ri[j], ds = dri[j];
      for (size_t k = k0; k < j; k++) {
        sv -= t[k - lo] * rj[k];
        ds -= dt[k - lo] * rj[k] + t[k - lo] * drj[k];
      }
      t[j - lo] = sv;
      dt[j - lo] = ds;
      const double l = sv / rj[j];
      ri[j] = l;
      dri[j] = (ds - l * drj[j]) / rj[j];
    }
    double d = ri[i], dd = dri[i];
    for (size_t k = lo; k < i; k++) {
      d -= t[k - lo] * ri[k];
      dd -= dt[k - lo] * ri[k] + t[k - lo] * dri[k];
    }
    if (!(d > 0.0))
      return band_pivot_error(i, d);
    ri[i] = d;
    dri[i] = dd;
  }
  return KIP_OK;
}

int smooth_band_ldlt(smooth_band *g, smooth_band *dg) {
  return dg ? band_ldlt_tangent(g, dg) : band_ldlt_plain(g, NULL, NULL, 0.0);
}

int smooth_band_ldlt_sum(smooth_band *g, const smooth_band *h,
                         const smooth_band *om, double p) {
  return band_ldlt_plain(g, h->a, om->a, p);
}

/* L z = x, D w = z, L^T x = w; the interior rows (i >= b) with b a
 * constant for the spline's bands, as in the factorization.  The back
 * substitution is a dot product down column i of L (a stride of b),
 * x_i = z_i / D_i - sum_k L(k, i) x_k with k from i + b down to i + 1:
 * the order in which row by row updates x_i -= L(k, i) x_k would reach
 * it, so the same roundings, without a store per term or a pass of its
 * own for D. */
#define BAND_SOLVE_FIXED(B)                                                    \
  static void band_solve_##B(const smooth_band *f, double *x) {                \
    const size_t n = f->n, w = (B) + 1;                                        \
    for (size_t i = 1; i < n && i < (B); i++)                                  \
      for (size_t k = 0; k < i; k++)                                           \
        x[i] -= f->a[i * w + (B)-i + k] * x[k];                                \
    for (size_t i = (B); i < n; i++) {                                         \
      const double *ri = &f->a[i * w], *xi = &x[i - (B)];                      \
      double s = x[i];                                                         \
      _Pragma("GCC unroll 8") for (size_t q = 0; q < (B); q++) s -=            \
          ri[q] * xi[q];                                                       \
      x[i] = s;                                                                \
    }                                                                          \
    /* L(k, i) = a[k B + B + i]: from D(i) at col = a + i w + B, L(i + q, i)   \
     * is col[q B] */                                                          \
    size_t i = n;                                                              \
    for (; i-- > 0 && i + (B) >= n;) {                                         \
      const double *col = &f->a[i * w + (B)];                                  \
      double acc = x[i] / col[0];                                              \
      for (size_t q = n - 1 - i; q > 0; q--)                                   \
        acc -= col[q * (B)] * x[i + q];                                        \
      x[i] = acc;                                                              \
    }                                                                          \
    for (i++; i-- > 0;) {                                                      \
      const double *col = &f->a[i * w + (B)];                                  \
      double acc = x[i] / col[0];                                              \
      _Pragma("GCC unroll 8") for (size_t q = (B); q > 0; q--) acc -=          \
          col[q * (B)] * x[i + q];                                             \
      x[i] = acc;                                                              \
    }                                                                          \
  }
BAND_SOLVE_FIXED(3)
BAND_SOLVE_FIXED(4)
BAND_SOLVE_FIXED(5)
BAND_SOLVE_FIXED(6)

void smooth_band_solve(const smooth_band *f, double *x) {
  const size_t n = f->n, b = f->b, w = b + 1;
  switch (b) {
  case 3: band_solve_3(f, x); return;
  case 4: band_solve_4(f, x); return;
  case 5: band_solve_5(f, x); return;
  case 6: band_solve_6(f, x); return;
  default: break;
  }
  for (size_t i = 0; i < n; i++) { /* L z = x */
    const double *ri = &f->a[i * w + b - i];
    double s = x[i];
    for (size_t k = band_lo(i, b); k < i; k++)
      s -= ri[k] * x[k];
    x[i] = s;
  }
  for (size_t i = 0; i < n; i++) /* D w = z */
    x[i] /= f->a[i * w + b];
  for (size_t i = n; i-- > 0;) { /* L^T x = w: row i's share of each x[k] */
    const double *ri = &f->a[i * w + b - i];
    double xi = x[i];
    for (size_t k = band_lo(i, b); k < i; k++)
      x[k] -= ri[k] * xi;
  }
}

/* From L^T X = D^-1 L^-1 (upper triangle of the right side is zero):
 *   X(i, j) = -sum_{k=j+1}^{j+b} L(k, j) X(k, i)          i > j
 *   X(j, j) = 1/D(j) - sum_{k=j+1}^{j+b} L(k, j) X(k, j)
 * Every X(k, i) needed has |k - i| < b and a column index above j, so the
 * band is filled from the bottom right corner upward (Hutchinson & de Hoog
 * 1985, eq. 2.5).
 *
 * Column j of L is gathered first (l[q] = L(j+1+q, j)), and each sum is
 * split where k passes i: X(i, k) for k < i lies along stored row i, X(k,
 * i) for k >= i down stored column i (a stride of b), so no element is
 * looked up through the symmetric get (which branched on every term: it
 * was most of a fit with covariance). */
typedef struct {
  double *a;
  size_t b;
} band_rows;

/* Stored element (i, j), j <= i, i - j <= b. */
static inline double *band_at(band_rows m, size_t i, size_t j) {
  return &m.a[i * m.b + j + m.b];
}

/* sum_q l[q] X(j+1+q, i) for q < nb, i = j+1+iq, X symmetric in m. */
static inline double band_col_dot(band_rows m, const double *l, size_t j,
                                  size_t iq, size_t nb) {
  const size_t i = j + 1 + iq;
  const double *ri = band_at(m, i, j + 1); /* X(i, j+1+q) = ri[q], q < iq */
  double acc = 0.0;
  for (size_t q = 0; q < iq; q++)
    acc += l[q] * ri[q];
  for (size_t q = iq; q < nb; q++) /* X(k, i), k = j+1+q >= i */
    acc += l[q] * *band_at(m, j + 1 + q, i);
  return acc;
}

/* Column j of the inverse (and its tangent), any band, nb rows below the
 * diagonal. */
static void band_inverse_column(band_rows F, band_rows dF, band_rows S,
                                band_rows dS, int tangent, size_t j,
                                size_t nb) {
  double l[SMOOTH_BAND_MAX], dl[SMOOTH_BAND_MAX];
  for (size_t q = 0; q < nb; q++) {
    l[q] = *band_at(F, j + 1 + q, j);
    if (tangent)
      dl[q] = *band_at(dF, j + 1 + q, j);
  }
  for (size_t iq = nb; iq-- > 0;) {
    const size_t i = j + 1 + iq;
    *band_at(S, i, j) = -band_col_dot(S, l, j, iq, nb);
    if (tangent)
      *band_at(dS, i, j) =
          -band_col_dot(S, dl, j, iq, nb) - band_col_dot(dS, l, j, iq, nb);
  }
  const double dj = *band_at(F, j, j);
  double acc = 1.0 / dj, dacc = 0.0;
  if (tangent)
    dacc = -*band_at(dF, j, j) / (dj * dj);
  for (size_t q = 0; q < nb; q++) {
    const double xkj = *band_at(S, j + 1 + q, j);
    acc -= l[q] * xkj;
    if (tangent)
      dacc -= dl[q] * xkj + l[q] * *band_at(dS, j + 1 + q, j);
  }
  *band_at(S, j, j) = acc;
  if (tangent)
    *band_at(dS, j, j) = dacc;
}

/* The same for a column with the full band, b and tangent constants at
 * every call (inlined, so unrolled and without the other case): the block
 * X(j+1.., j+1..) read once (blk[a][c] = X(j+1+a, j+1+c), c <= a) and the
 * same sums in the same order from it (the spline's bands, 3 to 6). */
#define BAND_INV_MAX 6
static inline __attribute__((always_inline)) void
band_inverse_column_fixed(band_rows F, band_rows dF, band_rows S, band_rows dS,
                          const int tangent, size_t j, const size_t B) {
  double l[BAND_INV_MAX], dl[BAND_INV_MAX], x[BAND_INV_MAX], dx[BAND_INV_MAX];
  double blk[BAND_INV_MAX][BAND_INV_MAX], dblk[BAND_INV_MAX][BAND_INV_MAX];
#pragma GCC unroll 8
  for (size_t q = 0; q < B; q++) {
    l[q] = *band_at(F, j + 1 + q, j);
    dl[q] = tangent ? *band_at(dF, j + 1 + q, j) : 0.0;
  }
#pragma GCC unroll 8
  for (size_t a = 0; a < B; a++) {
    const double *ra = band_at(S, j + 1 + a, j + 1);
    const double *dra = tangent ? band_at(dS, j + 1 + a, j + 1) : NULL;
#pragma GCC unroll 8
    for (size_t c = 0; c <= a; c++) {
      blk[a][c] = ra[c];
      dblk[a][c] = tangent ? dra[c] : 0.0;
    }
  }
#pragma GCC unroll 8
  for (size_t iq = B; iq-- > 0;) {
    double acc = 0.0, da = 0.0, db = 0.0;
#pragma GCC unroll 8
    for (size_t q = 0; q < B; q++) {
      const double v = q < iq ? blk[iq][q] : blk[q][iq];
      acc += l[q] * v;
      if (tangent) {
        da += dl[q] * v;
        db += l[q] * (q < iq ? dblk[iq][q] : dblk[q][iq]);
      }
    }
    x[iq] = *band_at(S, j + 1 + iq, j) = -acc;
    if (tangent)
      dx[iq] = *band_at(dS, j + 1 + iq, j) = -da - db;
  }
  const double dj = *band_at(F, j, j);
  double acc = 1.0 / dj, dacc = 0.0;
  if (tangent)
    dacc = -*band_at(dF, j, j) / (dj * dj);
#pragma GCC unroll 8
  for (size_t q = 0; q < B; q++) {
    acc -= l[q] * x[q];
    if (tangent)
      dacc -= dl[q] * x[q] + l[q] * dx[q];
  }
  *band_at(S, j, j) = acc;
  if (tangent)
    *band_at(dS, j, j) = dacc;
}

#define BAND_INVERSE_FIXED(B)                                                  \
  static void band_inverse_plain_##B(band_rows F, band_rows S, size_t j) {     \
    band_inverse_column_fixed(F, F, S, S, 0, j, (B));                          \
  }                                                                            \
  static void band_inverse_tangent_##B(band_rows F, band_rows dF, band_rows S, \
                                       band_rows dS, size_t j) {               \
    band_inverse_column_fixed(F, dF, S, dS, 1, j, (B));                        \
  }
BAND_INVERSE_FIXED(3)
BAND_INVERSE_FIXED(4)
BAND_INVERSE_FIXED(5)
BAND_INVERSE_FIXED(6)

/* Column j with the full band by the unrolled code where b is one of the
 * spline's; 0 where it is not. */
static int band_inverse_full(band_rows F, band_rows dF, band_rows S,
                             band_rows dS, int tangent, size_t j) {
#define BAND_INV_CASE(B)                                                       \
  case B:                                                                      \
    if (tangent)                                                               \
      band_inverse_tangent_##B(F, dF, S, dS, j);                               \
    else                                                                       \
      band_inverse_plain_##B(F, S, j);                                         \
    return 1;
  switch (F.b) {
    BAND_INV_CASE(3)
    BAND_INV_CASE(4)
    BAND_INV_CASE(5)
    BAND_INV_CASE(6)
  default: return 0;
  }
#undef BAND_INV_CASE
}

void smooth_band_inverse(const smooth_band *f, const smooth_band *df,
                         smooth_band *s, smooth_band *ds) {
  const size_t n = f->n, b = f->b;
  const int tangent = df && ds;
  const band_rows F = {f->a, b}, S = {s->a, b};
  const band_rows dF = {tangent ? df->a : NULL, b};
  const band_rows dS = {tangent ? ds->a : NULL, b};
  for (size_t j = n; j-- > 0;) {
    const size_t nb = j + b < n ? b : n - 1 - j;
    if (nb < b || !band_inverse_full(F, dF, S, dS, tangent, j))
      band_inverse_column(F, dF, S, dS, tangent, j, nb);
  }
}

double smooth_band_quad(const smooth_band *m, size_t start, const double *v,
                        size_t len) {
  double q = 0.0;
  for (size_t a = 0; a < len; a++) {
    if (v[a] == 0.0)
      continue;
    /* row start + a, columns start + c for c < a: inside the band when
     * a - c <= b, so the row's stored part is read directly */
    const double *row = &m->a[(start + a) * (m->b + 1) + m->b - a];
    size_t c0 = a > m->b ? a - m->b : 0;
    double off = 0.0;
    for (size_t c = c0; c < a; c++)
      off += v[c] * row[c];
    q += v[a] * (v[a] * row[a] + 2.0 * off);
  }
  return q;
}

static inline __attribute__((always_inline)) void
band_quad3_len(const smooth_band *m, size_t start, const double *v0,
               const double *v1, const double *v2, const size_t len,
               double q[3]) {
  double q0 = 0.0, q1 = 0.0, q2 = 0.0;
#pragma GCC unroll 8
  for (size_t a = 0; a < len; a++) {
    const double *row = &m->a[(start + a) * (m->b + 1) + m->b - a];
    size_t c0 = a > m->b ? a - m->b : 0;
    double o0 = 0.0, o1 = 0.0, o2 = 0.0;
#pragma GCC unroll 8
    for (size_t c = c0; c < a; c++) {
      o0 += v0[c] * row[c];
      o1 += v1[c] * row[c];
      o2 += v2[c] * row[c];
    }
    q0 += v0[a] * (v0[a] * row[a] + 2.0 * o0);
    q1 += v1[a] * (v1[a] * row[a] + 2.0 * o1);
    q2 += v2[a] * (v2[a] * row[a] + 2.0 * o2);
  }
  q[0] = q0;
  q[1] = q1;
  q[2] = q2;
}

/* len a constant for the spline's rows (k = 4, 6): unrolled, as it runs
 * six times at every sample. */
void smooth_band_quad3(const smooth_band *m, size_t start, const double *v0,
                       const double *v1, const double *v2, size_t len,
                       double q[3]) {
  switch (len) {
  case 4: band_quad3_len(m, start, v0, v1, v2, 4, q); return;
  case 6: band_quad3_len(m, start, v0, v1, v2, 6, q); return;
  default: band_quad3_len(m, start, v0, v1, v2, len, q); return;
  }
}
