/* numeric: the GSL steps that more than one smoother takes, set up once.
 *
 * Least-squares polynomials: Savitzky-Golay fits one in every window
 * (savgol.c) and the spline removes the data's least-squares polynomial of
 * degree m-1 before its band solve (spline.c).  Both are small and dense
 * (a window of 7 x 4, or 2000 x 3; no band structure), so GSL's
 * Householder QR (gsl_linalg_QR_decomp) does them in O(n np^2) with nothing
 * to add.  Its Q is orthogonal to rounding, so the Savitzky-Golay weights
 * Q R^-T e reproduce polynomials of the window's degree to rounding too. */
#ifndef SMOOTH_NUMERIC_H
#define SMOOTH_NUMERIC_H

#include <gsl/gsl_matrix.h>
#include <gsl/gsl_vector.h>

#include <stddef.h>

/* The Householder QR (GSL) of the Vandermonde matrix of 1, u, .., u^(np-1)
 * at u_j = (x_j - c) / s for the n = qr->size1 points x_j, np = qr->size2
 * <= n: qr and tau (np) as gsl_linalg_QR_decomp leaves them.  Centre c and
 * scale s are chosen by the caller so that |u| is of order one and the
 * monomials are well conditioned.  KIP_ENUMERIC if GSL refuses. */
int smooth_poly_qr(const double *x, double c, double s, gsl_matrix *qr,
                   gsl_vector *tau);

#endif
