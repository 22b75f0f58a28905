/* band: symmetric positive definite band matrices for the smoothing spline.
 *
 * What the spline needs and LAPACK/GSL do not give in one place:
 *   - an LDL^T factorization and solve in O(n b^2) (no pivoting: the
 *     matrices are SPD, Golub & Van Loan 4.3.6);
 *   - the elements of the inverse inside the band, from the factors, in
 *     O(n b^2) (Hutchinson & de Hoog 1985, Numer. Math. 47:99-106; the
 *     recursion is Takahashi's) -- the trace of the hat matrix for GCV;
 *   - optionally the derivative (tangent) of both with respect to a scalar
 *     parameter on which the matrix depends, carried forward through the
 *     same loops.  With G(p) = H + p*Omega the band of G^-1 H G^-1, the
 *     covariance of the spline coefficients, is d(p G^-1)/dp (spline.c).
 *
 * Storage: row-wise lower band.  Element (i, j), i - b <= j <= i, lives at
 * a[i*(b+1) + (j - i + b)]; the diagonal is column b of a row. */
#ifndef SMOOTH_BAND_H
#define SMOOTH_BAND_H

#include <stddef.h>

/* Half-bandwidths up to this are handled (the spline's are 3 to 7): the
 * factorization and the inverse keep a row or column of the band on the
 * stack. */
#define SMOOTH_BAND_MAX 64

typedef struct smooth_band {
  size_t n; /* order */
  size_t b; /* half-bandwidth */
  double *a;
} smooth_band;

/* KIP_EUSAGE for b > SMOOTH_BAND_MAX. */
int smooth_band_alloc(smooth_band *m, size_t n, size_t b);
void smooth_band_free(smooth_band *m);
void smooth_band_zero(smooth_band *m);
void smooth_band_copy(smooth_band *dst, const smooth_band *src);

/* Element (i, j) of the symmetric matrix, either triangle; 0 outside. */
double smooth_band_get(const smooth_band *m, size_t i, size_t j);
/* Pointer to stored element (i, j), j <= i, |i - j| <= b. */
static inline double *smooth_band_ref(const smooth_band *m, size_t i,
                                      size_t j) {
  return &m->a[i * (m->b + 1) + (j + m->b - i)];
}

/* In place: g <- its LDL^T factors (unit L strictly below the diagonal, D on
 * it).  If dg is not NULL it holds dG/dp on entry and d(factors)/dp on
 * return.  KIP_ENUMERIC if a pivot is not positive. */
int smooth_band_ldlt(smooth_band *g, smooth_band *dg);

/* The same for G = h + p om (bands of g's size), formed row by row as
 * the factorization reaches it: g need not hold anything on entry. */
int smooth_band_ldlt_sum(smooth_band *g, const smooth_band *h,
                         const smooth_band *om, double p);

/* Solve G x = rhs in place with the factors of smooth_band_ldlt. */
void smooth_band_solve(const smooth_band *f, double *x);

/* s <- the band of G^-1 from the factors f; if df and ds are not NULL also
 * ds <- d(band of G^-1)/dp from the tangent factors df.  s may be f and ds
 * df (in place: column j of the factors is read before column j of the
 * inverse is written, and nothing left of it after). */
void smooth_band_inverse(const smooth_band *f, const smooth_band *df,
                         smooth_band *s, smooth_band *ds);

/* x^T M x for a vector x that is zero except x[start .. start+len-1]
 * (given as v[0 .. len-1]), M symmetric band. */
double smooth_band_quad(const smooth_band *m, size_t start, const double *v,
                        size_t len);

/* The same for three vectors on the same entries at once: q[r] = x_r^T M
 * x_r, each element of M's block read once (value, rate and acceleration
 * rows of a spline). */
void smooth_band_quad3(const smooth_band *m, size_t start, const double *v0,
                       const double *v1, const double *v2, size_t len,
                       double q[3]);

#endif
