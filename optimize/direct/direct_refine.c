#include "direct_refine.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct plist {
  double *v;
  size_t n, cap;
  int oom;
} plist;

static void add(plist *l, double tau) {
  if (l->n == l->cap) {
    size_t cap = l->cap ? 2 * l->cap : 256;
    double *v = realloc(l->v, cap * sizeof *v);
    if (!v) {
      l->oom = 1;
      return;
    }
    l->v = v;
    l->cap = cap;
  }
  l->v[l->n++] = tau;
}

/* Interval k split in four if it is longer than 2 dt: an event (a switch,
 * a stop crossing) inside it gets nodes closer around it each mesh.
 * (Nodes placed right beside the event's estimated time were tried: the
 * event then moves on the next solve, and the warm start from such a
 * mesh made IPOPT wander.)  0 if the interval is already short enough. */
static int split_event(plist *l, const direct_point *d, size_t k, double dt) {
  double D = d->tau[k + 1] - d->tau[k];
  if (d->tf * D <= 2 * dt)
    return 0;
  for (int q = 1; q < 4; q++)
    add(l, d->tau[k] + 0.25 * q * D);
  return 1;
}

/* The time in interval k where angle state a (with its rate in a+1) meets
 * stop, on the cubic Hermite interpolant; NAN if its ends do not bracket
 * it.  Bisection to 1e-12 of the interval. */
static double crossing(const ocp *p, const direct_point *d, size_t k, int a,
                       double stop) {
  int nx = p->nx;
  double h = d->tf * (d->tau[k + 1] - d->tau[k]);
  double y0 = d->x[k * nx + a] - stop, y1 = d->x[(k + 1) * nx + a] - stop;
  double r0 = d->x[k * nx + a + 1] * h, r1 = d->x[(k + 1) * nx + a + 1] * h;
  if ((y0 > 0) == (y1 > 0))
    return NAN;
  double lo = 0, hi = 1;
  for (int it = 0; it < 40; it++) {
    double s = 0.5 * (lo + hi), s2 = s * s, s3 = s2 * s;
    double y = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * r0 +
               (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * r1;
    if ((y > 0) == (y0 > 0))
      lo = s;
    else
      hi = s;
  }
  return d->tf * (d->tau[k] + 0.5 * (lo + hi) * (d->tau[k + 1] - d->tau[k]));
}

static int stop_events(const ocp *p, const direct_point *d, size_t k, double dt,
                       plist *l) {
  if (strcmp(p->name, "kipup") || !p->model.use_stops ||
      !(p->model.stops.K > 0))
    return 0;
  const kip_stops *s = &p->model.stops;
  const struct {
    int a;
    double stop;
  } ev[] = {{KIP_THETA, s->theta_lo},
            {KIP_THETA, s->theta_hi},
            {KIP_PSI, s->psi_lo},
            {KIP_PSI, s->psi_hi}};
  int any = 0;
  for (int e = 0; e < 4 && !any; e++) {
    if (!isfinite(ev[e].stop))
      continue;
    if (!isnan(crossing(p, d, k, ev[e].a, ev[e].stop)))
      any = 1;
  }
  return any && split_event(l, d, k, dt);
}

static int switch_events(const ocp *p, const direct_point *d, size_t k,
                         const int *cls, double dt, plist *l) {
  for (int j = 0; j < p->nu; j++)
    if (cls[k * p->nu + j] != cls[(k + 1) * p->nu + j])
      return split_event(l, d, k, dt);
  return 0;
}

int direct_refine_points(const ocp *p, const direct_point *d, const double *err,
                         const int *cls, const double *sw,
                         const direct_refine_cfg *c, double **pts, size_t *npts,
                         direct_refine_count *count) {
  plist l = {0};
  memset(count, 0, sizeof *count);
  for (size_t k = 0; k + 1 < d->n; k++) {
    int sws = switch_events(p, d, k, cls, c->switch_dt, &l);
    int sts = c->stop_dt > 0 ? stop_events(p, d, k, c->stop_dt, &l) : 0;
    count->switches += sws;
    count->stops += sts;
    double D = d->tau[k + 1] - d->tau[k];
    /* Intervals already at the events' scale are not split for their
     * error: what is left there (the smoothing of the stops in the NLP)
     * does not shrink with h. */
    if (sws || sts || err[k] <= c->local_tol * D || d->tf * D < c->stop_dt)
      continue;
    int m = (int)ceil(pow(err[k] / (c->local_tol * D), 0.25));
    m = m < 2 ? 2 : m > 8 ? 8 : m;
    for (int q = 1; q < m; q++)
      add(&l, d->tau[k] + D * q / m);
    count->errors++;
  }
  if (l.oom) {
    free(l.v);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  *pts = l.v;
  *npts = l.n;
  return KIP_OK;
}
