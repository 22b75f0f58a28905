/* The q-quantile of v[0..n), sorted in place: interpolated between the
 * order statistics either side of q (n - 1), NaN when n is 0.  Its own
 * file so that the tests of what uses it can take it alone. */
#include "digitize.h"

#include <math.h>
#include <stdlib.h>

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double dig_quantile(double *v, int n, double q) {
  if (n <= 0)
    return NAN;
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  double x = q * (n - 1);
  int i = (int)floor(x);
  if (i >= n - 1)
    return v[n - 1];
  return v[i] + (x - i) * (v[i + 1] - v[i]);
}
