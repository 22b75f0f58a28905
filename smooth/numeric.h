/* numeric: the GSL steps that more than one smoother takes, set up once.
 *
 * Minimizing a criterion: the spline's p and the Butterworth cutoff are
 * each chosen by a grid scan that Brent's method then polishes.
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

/* Brent's method (GSL's gsl_min_fminimizer_brent) polishing the best point
 * x of a grid scan, value fx, inside the bracket [a, b] of its two
 * neighbours, until the bracket is narrower than tol (absolute, in x) or
 * after 100 iterations.  f(a) and f(b) are evaluated here, in that order.
 * Where GSL cannot start (fx not below both ends) or stops, the best point
 * it has is returned, x at worst: a polish never loses the grid's
 * minimum.  The smoothers scan their whole range first because GCV can
 * dip spuriously near interpolation (spline.c). */
double smooth_brent(double (*f)(double x, void *params), void *params, double a,
                    double x, double b, double fx, double tol);

/* The same with f(a) and f(b) known (fx below both), returning the
 * minimum's abscissa and, in *fmin, its value, with no evaluation beyond
 * Brent's own. */
double smooth_brent_fx(double (*f)(double x, void *params), void *params,
                       double a, double fa, double x, double fx, double b,
                       double fb, double tol, double *fmin);

/* Brent's localmin (Brent 1973, Algorithms for Minimization without
 * Derivatives, ch. 5) from the bracket a < x < b with f(x) below f(a) and
 * f(b), all three known: its first step is the parabola through them
 * (GSL's starts with a golden section), its steps are never shorter than
 * tol / 3, and it stops when x is within 2 tol / 3 of both ends of the
 * bracket, so within tol / 3 of where it would go on (GSL's test waits
 * for the bracket itself to close to tol, which a parabolic approach from
 * one side makes slow: most of REML's evaluations were spent so).  At most
 * 100 steps; returns the best abscissa and, in *fmin, its value. */
double smooth_brent_min(double (*f)(double x, void *params), void *params,
                        double a, double fa, double x, double fx, double b,
                        double fb, double tol, double *fmin);

/* The Householder QR (GSL) of the Vandermonde matrix of 1, u, .., u^(np-1)
 * at u_j = (x_j - c) / s for the n = qr->size1 points x_j, np = qr->size2
 * <= n: qr and tau (np) as gsl_linalg_QR_decomp leaves them.  Centre c and
 * scale s are chosen by the caller so that |u| is of order one and the
 * monomials are well conditioned.  KIP_ENUMERIC if GSL refuses. */
int smooth_poly_qr(const double *x, double c, double s, gsl_matrix *qr,
                   gsl_vector *tau);

#endif
