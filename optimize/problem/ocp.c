#include "ocp.h"

#include "kip_units.h"

#include "kip_cli.h"
#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_ini.h"
#include "kip_ode.h"
#include "kip_outfile.h"
#include "kip_sto.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the kip-up --------------------------------------------------------- */

static void kipup_dynamics(const ocp *p, const double *x, const double *u,
                           double *xdot, double *fx, double *fu) {
  if (!fx && !fu) {
    if (xdot)
      kip_f(&p->model, x, u, xdot);
    return;
  }
  {
    double FX[KIP_NX][KIP_NX], FU[KIP_NX][KIP_NU], XD[KIP_NX];
    kip_f_jacobians(&p->model, x, u, XD, FX, FU);
    if (xdot)
      memcpy(xdot, XD, sizeof XD);
    if (fx)
      memcpy(fx, FX, sizeof FX);
    if (fu)
      memcpy(fu, FU, sizeof FU);
  }
}

static void kipup_hessian(const ocp *p, const double *x, const double *u,
                          const double *w, double *H) {
  double Hz[KIP_NX + KIP_NU][KIP_NX + KIP_NU];
  kip_f_hessian(&p->model, x, u, w, Hz);
  memcpy(H, Hz, sizeof Hz);
}

/* The limits, times the body's strength (1: the limits as given). */
static void kipup_bounds(const ocp *p, const double *x, double *lo, double *hi,
                         double *dlo, double *dhi) {
  double DLO[KIP_NU][KIP_NX], DHI[KIP_NU][KIP_NX];
  kip_limits_eval(&p->limits, x, lo, hi, dlo ? DLO : NULL, dhi ? DHI : NULL);
  double s = p->strength;
  for (int j = 0; j < KIP_NU; j++) {
    lo[j] *= s, hi[j] *= s;
    for (int i = 0; i < KIP_NX; i++)
      DLO[j][i] *= s, DHI[j][i] *= s;
  }
  if (dlo)
    memcpy(dlo, DLO, sizeof DLO);
  if (dhi)
    memcpy(dhi, DHI, sizeof DHI);
}

int ocp_read_bc(const char *path, double *x0, double *xf) {
  static const char *const names[KIP_NX] = {"phi",       "phi_dot", "theta",
                                            "theta_dot", "psi",     "psi_dot"};
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  char key[64];
  for (int i = 0; i < KIP_NX && !st; i++) {
    snprintf(key, sizeof key, "initial.%s", names[i]);
    st = kip_ini_double(&ini, key, &x0[i]);
    snprintf(key, sizeof key, "final.%s", names[i]);
    if (!st)
      st = kip_ini_double(&ini, key, &xf[i]);
  }
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  return st;
}

void ocp_state_bounds(const ocp *p, double *lo, double *hi) {
  for (int i = 0; i < p->nx; i++)
    lo[i] = -INFINITY, hi[i] = INFINITY;
  if (strcmp(p->name, "kipup") || !p->model.use_stops ||
      !isfinite(p->stop_torque_max))
    return;
  const kip_stops *s = &p->model.stops;
  double reach = p->stop_torque_max / s->K - OCP_STOP_MARGIN;
  lo[KIP_THETA] = s->theta_lo - reach;
  hi[KIP_THETA] = s->theta_hi + reach;
  lo[KIP_PSI] = s->psi_lo - reach;
  hi[KIP_PSI] = s->psi_hi + reach;
}

/* The boundary state's stop torque above T: the first stop that carries
 * it, else -1. */
static int over_stop_torque(const kip_stops *s, const double *x, double T,
                            double *torque) {
  double pen[KIP_NSTOPS];
  kip_stop_penetration(s, x, pen);
  for (int k = 0; k < KIP_NSTOPS; k++)
    if (s->K * pen[k] > T - s->K * OCP_STOP_MARGIN) {
      *torque = s->K * pen[k];
      return k;
    }
  return -1;
}

int ocp_bound_stop_torque(ocp *p, double T) {
  if (strcmp(p->name, "kipup") || !p->model.use_stops)
    return kip_error(KIP_EUSAGE, "--stop-torque-max: only the kip-up has "
                                 "joint stops");
  const struct {
    const char *name, *file;
    const double *x;
  } ends[2] = {{"initial", p->bc_file, p->x0}, {"final", p->bc_file, p->xf}};
  for (int e = 0; e < 2; e++) {
    double torque;
    int k = over_stop_torque(&p->model.stops, ends[e].x, T, &torque);
    if (k >= 0)
      return kip_error(
          KIP_EINPUT,
          "%s: the %s state (%s %.4g rad) already carries %.1f "
          "ft-lb in the %s stop (at %.4g rad), more than "
          "--stop-torque-max %.1f ft-lb allows: give at least "
          "%.1f",
          ends[e].file, ends[e].name, k < KIP_STOP_HIP_LO ? "theta" : "psi",
          ends[e].x[k < KIP_STOP_HIP_LO ? KIP_THETA : KIP_PSI],
          torque / KIP_FTLB, kip_stop_names[k],
          kip_stop_angle(&p->model.stops, k), T / KIP_FTLB,
          ceil(10 * (torque / KIP_FTLB +
                     OCP_STOP_MARGIN * p->model.stops.K / KIP_FTLB)) /
              10);
  }
  p->stop_torque_max = T;
  return KIP_OK;
}

int ocp_kipup(ocp *p, const char *model_file, const char *limits_file,
              const char *bc_file) {
  return ocp_kipup_scaled(p, model_file, limits_file, bc_file, NULL);
}

int ocp_kipup_scaled(ocp *p, const char *model_file, const char *limits_file,
                     const char *bc_file, const double *I_scale) {
  static const char *const xn[KIP_NX] = {"phi",       "phi_dot", "theta",
                                         "theta_dot", "psi",     "psi_dot"};
  memset(p, 0, sizeof *p);
  p->name = "kipup";
  p->nx = KIP_NX;
  p->nu = KIP_NU;
  for (int i = 0; i < KIP_NX; i++)
    p->x_names[i] = xn[i];
  p->u_names[0] = "u1";
  p->u_names[1] = "u2";
  p->dynamics = kipup_dynamics;
  p->hessian = kipup_hessian;
  p->bounds = kipup_bounds;
  p->tf_guess = 2.2;
  p->model_file = model_file;
  p->limits_file = limits_file;
  p->bc_file = bc_file;
  p->stop_torque_max = INFINITY;
  p->strength = 1;
  int st = kip_cli_load_model(model_file, limits_file, I_scale, 1, &p->model,
                              &p->limits, &p->links);
  if (!st)
    st = ocp_read_bc(bc_file, p->x0, p->xf);
  return st;
}

/* ---- the example problem (3.7.3) ------------------------------------------
 */

/* The double integrator is linear: no second derivatives. */
static void example_hessian(const ocp *p, const double *x, const double *u,
                            const double *w, double *H) {
  (void)p, (void)x, (void)u, (void)w;
  memset(H, 0, sizeof(double) * 9);
}

static void example_dynamics(const ocp *p, const double *x, const double *u,
                             double *xdot, double *fx, double *fu) {
  if (xdot)
    xdot[0] = x[1], xdot[1] = u[0];
  if (fx) {
    fx[0] = 0, fx[1] = 1;
    fx[2] = 0, fx[3] = 0;
  }
  if (fu)
    fu[0] = 0, fu[1] = 1;
}

static void example_bounds(const ocp *p, const double *x, double *lo,
                           double *hi, double *dlo, double *dhi) {
  lo[0] = -1;
  hi[0] = 1;
  if (dlo)
    dlo[0] = dlo[1] = 0;
  if (dhi)
    dhi[0] = dhi[1] = 0;
}

void ocp_example(ocp *p) {
  memset(p, 0, sizeof *p);
  p->name = "example";
  p->nx = 2;
  p->nu = 1;
  p->x_names[0] = "x1";
  p->x_names[1] = "x2";
  p->u_names[0] = "u";
  p->xf[0] = 1;
  p->dynamics = example_dynamics;
  p->hessian = example_hessian;
  p->bounds = example_bounds;
  p->tf_guess = 2.5;
  p->stop_torque_max = INFINITY;
  p->strength = 1;
}

/* ---- solutions --------------------------------------------------------------
 */

int ocp_solution_alloc(ocp_solution *s, const ocp *p, size_t n,
                       int with_switching) {
  memset(s, 0, sizeof *s);
  s->n = n;
  s->t = calloc(n, sizeof *s->t);
  s->x = calloc(n * p->nx, sizeof *s->x);
  s->u = calloc(n * p->nu, sizeof *s->u);
  if (with_switching)
    s->switching = calloc(n * p->nu, sizeof *s->switching);
  if (!s->t || !s->x || !s->u || (with_switching && !s->switching)) {
    ocp_solution_free(s);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  return KIP_OK;
}

void ocp_solution_free(ocp_solution *s) {
  free(s->t);
  free(s->x);
  free(s->u);
  free(s->switching);
  memset(s, 0, sizeof *s);
}

double ocp_terminal_error(const ocp *p, const double *x) {
  double e = 0;
  for (int i = 0; i < p->nx; i++)
    e = fmax(e, fabs(x[i] - p->xf[i]));
  return e;
}

void ocp_note(ocp_notes *notes, const char *key, const char *fmt, ...) {
  /* a header key means one thing: a second note of it replaces the first */
  int k = 0;
  while (k < notes->n && strcmp(notes->key[k], key))
    k++;
  if (k == OCP_MAX_NOTES)
    return;
  snprintf(notes->key[k], sizeof notes->key[0], "%s", key);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(notes->value[k], sizeof notes->value[0], fmt, ap);
  va_end(ap);
  if (k == notes->n)
    notes->n++;
}

int ocp_records_clock(void) {
  const char *e = getenv("SOURCE_DATE_EPOCH");
  return !(e && *e);
}

double ocp_wall_time(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void ocp_sibling_path(const char *path, const char *tag, char *out,
                      size_t cap) {
  size_t n = strlen(path);
  if (n > 4 && strcmp(path + n - 4, ".sto") == 0)
    snprintf(out, cap, "%.*s.%s.sto", (int)(n - 4), path, tag);
  else
    snprintf(out, cap, "%s.%s.sto", path, tag);
}

/* ---- writing ----------------------------------------------------------------
 */

/* s: rows at most 2 ms apart (docs/formats.md §4.6) */
#define MAX_ROW_DT 0.002

static int solution_columns(const ocp *p, const ocp_solution *s,
                            const char **names, char buf[][24]) {
  int k = 0;
  names[k++] = "time";
  for (int i = 0; i < p->nx; i++)
    names[k++] = p->x_names[i];
  for (int j = 0; j < p->nu; j++)
    names[k++] = p->u_names[j];
  for (int j = 0; j < p->nu; j++) {
    snprintf(buf[2 * j], 24, "%s_lo", p->u_names[j]);
    snprintf(buf[2 * j + 1], 24, "%s_hi", p->u_names[j]);
  }
  /* docs/formats.md §4.6 order: u1_lo u1_hi u2_lo u2_hi */
  for (int j = 0; j < 2 * p->nu; j++)
    names[k++] = buf[j];
  if (s->switching)
    for (int j = 0; j < p->nu; j++) {
      snprintf(buf[2 * p->nu + j], 24, "%s_switching", p->u_names[j]);
      names[k++] = buf[2 * p->nu + j];
    }
  return k;
}

static void row_at(const ocp *p, const ocp_solution *s, size_t i, double a,
                   double *row) {
  /* Between nodes i and i+1 at fraction a: states by cubic Hermite with f
   * as the rate, controls and switching functions linearly. */
  size_t j = i + 1 < s->n ? i + 1 : i;
  double h = s->t[j] - s->t[i], t = s->t[i] + a * h;
  const double *x0 = s->x + i * p->nx, *x1 = s->x + j * p->nx;
  const double *u0 = s->u + i * p->nu, *u1 = s->u + j * p->nu;
  double f0[OCP_MAXX], f1[OCP_MAXX], u[OCP_MAXU], x[OCP_MAXX];
  p->dynamics(p, x0, u0, f0, NULL, NULL);
  p->dynamics(p, x1, u1, f1, NULL, NULL);
  double a2 = a * a, a3 = a2 * a;
  double h00 = 2 * a3 - 3 * a2 + 1, h10 = a3 - 2 * a2 + a;
  double h01 = -2 * a3 + 3 * a2, h11 = a3 - a2;
  int k = 0;
  row[k++] = t;
  for (int q = 0; q < p->nx; q++) {
    x[q] = h00 * x0[q] + h10 * h * f0[q] + h01 * x1[q] + h11 * h * f1[q];
    row[k++] = x[q];
  }
  for (int q = 0; q < p->nu; q++) {
    u[q] = (1 - a) * u0[q] + a * u1[q];
    row[k++] = u[q];
  }
  double lo[OCP_MAXU], hi[OCP_MAXU];
  p->bounds(p, x, lo, hi, NULL, NULL);
  for (int q = 0; q < p->nu; q++) {
    row[k++] = lo[q];
    row[k++] = hi[q];
  }
  if (s->switching)
    for (int q = 0; q < p->nu; q++)
      row[k++] = (1 - a) * s->switching[i * p->nu + q] +
                 a * s->switching[j * p->nu + q];
}

static int solution_rows(const ocp *p, const ocp_solution *s, kip_sto *out,
                         int ncols) {
  double row[32];
  for (size_t i = 0; i + 1 < s->n; i++) {
    double h = s->t[i + 1] - s->t[i];
    int m = h > MAX_ROW_DT ? (int)ceil(h / MAX_ROW_DT) : 1;
    for (int k = 0; k < m; k++) {
      row_at(p, s, i, (double)k / m, row);
      int st = kip_sto_append_row(out, row);
      if (st)
        return st;
    }
  }
  row_at(p, s, s->n - 1, 0, row);
  (void)ncols;
  return kip_sto_append_row(out, row);
}

/* ---- joint stops along a solution -------------------------------------- */

typedef struct {
  const ocp *p;
  const ocp_solution *s;
  size_t seg; /* current node interval */
} replay_ctx;

static void control_at(const replay_ctx *c, double t, double *u) {
  const ocp_solution *s = c->s;
  size_t i = c->seg;
  double h = s->t[i + 1] - s->t[i], a = h > 0 ? (t - s->t[i]) / h : 0;
  a = fmin(1, fmax(0, a));
  for (int q = 0; q < c->p->nu; q++)
    u[q] = (1 - a) * s->u[i * c->p->nu + q] + a * s->u[(i + 1) * c->p->nu + q];
}

typedef struct stop_watch {
  replay_ctx at; /* the solution, and the node interval of the last sample */
  int has_stops;
  ocp_stop_stats *ss;
} stop_watch;

/* The controls' largest excess over their limits at the replayed state:
 * the limits curve (and meet their caps) with the state, the controls are
 * linear between nodes, so between nodes a control on a limit can leave
 * it even where every node holds it. */
static void watch_limits(stop_watch *w, double t, const double *x) {
  const ocp *p = w->at.p;
  const ocp_solution *s = w->at.s;
  while (w->at.seg + 2 < s->n && t > s->t[w->at.seg + 1])
    w->at.seg++;
  double u[OCP_MAXU], lo[OCP_MAXU], hi[OCP_MAXU];
  control_at(&w->at, t, u);
  p->bounds(p, x, lo, hi, NULL, NULL);
  for (int q = 0; q < p->nu; q++) {
    double ex = fmax(u[q] - hi[q], lo[q] - u[q]);
    if (ex > w->ss->limit_excess) {
      w->ss->limit_excess = ex;
      w->ss->limit_excess_t = t;
      w->ss->limit_excess_u = q;
      w->ss->limit_excess_hi = u[q] - hi[q] > lo[q] - u[q];
      w->ss->limit_range = hi[q] - lo[q];
    }
  }
}

static void watch_stops(void *ctx, double t, const double *x) {
  stop_watch *w = ctx;
  if (w->at.s->n > 1)
    watch_limits(w, t, x);
  if (!w->has_stops)
    return;
  double pen[KIP_NSTOPS];
  kip_stop_penetration(&w->at.p->model.stops, x, pen);
  for (int k = 0; k < KIP_NSTOPS; k++)
    if (pen[k] > w->ss->replay_pen[k]) {
      w->ss->replay_pen[k] = pen[k];
      w->ss->replay_t[k] = t;
    }
}

int ocp_stops_along(const ocp *p, const ocp_solution *s, double rtol,
                    ocp_stop_stats *ss, double *x_end) {
  memset(ss, 0, sizeof *ss);
  int has = !strcmp(p->name, "kipup") && p->model.use_stops;
  for (size_t i = 0; has && i < s->n; i++) {
    double pen[KIP_NSTOPS];
    kip_stop_penetration(&p->model.stops, s->x + i * p->nx, pen);
    for (int k = 0; k < KIP_NSTOPS; k++)
      if (pen[k] > ss->node_pen[k]) {
        ss->node_pen[k] = pen[k];
        ss->node_t[k] = s->t[i];
      }
  }
  stop_watch w = {{p, s, 0}, has, ss};
  /* Between nodes every 0.25 ms: a stop's deepest point lies between
   * samples by at most (1/8) |x''| dt^2, some 1e-6 rad here. */
  int st = ocp_replay_watch(p, s, rtol, 2.5e-4, watch_stops, &w, x_end);
  ss->replayed = !st;
  ss->K = has ? p->model.stops.K : 0;
  return st;
}

double ocp_stop_torque_max(const ocp_stop_stats *ss, int replay) {
  double m = 0;
  for (int k = 0; k < KIP_NSTOPS; k++)
    m = fmax(m, ss->K * (replay ? ss->replay_pen[k] : ss->node_pen[k]));
  return m;
}

/* stop_penetration_rad=, stop_torque_ftlb= and stop_torque_max_ftlb=: the
 * stops that exist, the largest depth on the replay (the nodes' in
 * stop_torque_max_ftlb too). */
static void record_stops(kip_sto *out, const ocp *p, const ocp_stop_stats *ss) {
  char pen[256] = "", tq[256] = "";
  size_t np = 0, nt = 0;
  int worst = 0;
  for (int k = 0; k < KIP_NSTOPS; k++) {
    if (!isfinite(kip_stop_angle(&p->model.stops, k)))
      continue;
    np +=
        (size_t)snprintf(pen + np, sizeof pen - np, "%s%s %.4f", np ? ", " : "",
                         kip_stop_names[k], ss->replay_pen[k]);
    nt += (size_t)snprintf(tq + nt, sizeof tq - nt, "%s%s %.2f", nt ? ", " : "",
                           kip_stop_names[k],
                           ss->K * ss->replay_pen[k] / KIP_FTLB);
    if (ss->replay_pen[k] > ss->replay_pen[worst])
      worst = k;
  }
  kip_sto_set_meta(out, "stop_penetration_rad",
                   "%s (the largest past each "
                   "stop on the replay)",
                   pen);
  kip_sto_set_meta(out, "stop_torque_ftlb", "%s (K times that)", tq);
  kip_sto_set_meta(out, "stop_torque_max_ftlb",
                   "%.2f (%s at t = %.3f s on the replay; at the nodes %.2f)",
                   ocp_stop_torque_max(ss, 1) / KIP_FTLB, kip_stop_names[worst],
                   ss->replay_t[worst], ocp_stop_torque_max(ss, 0) / KIP_FTLB);
}

/* limit_excess=: how far the replayed controls leave their limits between
 * the rows (docs/formats.md §4.6). */
static void record_limit_excess(kip_sto *out, const ocp *p,
                                const ocp_stop_stats *ss) {
  const char *unit = strcmp(p->name, "kipup") ? "" : " N m";
  if (!(ss->limit_excess > 0)) {
    kip_sto_set_meta(out, "limit_excess",
                     "0%s (the controls within their limits all along the "
                     "replay, sampled every 0.25 ms)",
                     unit);
    return;
  }
  const char *u = p->u_names[ss->limit_excess_u];
  kip_sto_set_meta(
      out, "limit_excess",
      "%.3g%s (%s %s %s_%s at t = %.4f s, %.2g %% of the limits' range "
      "there; the largest on the replay, sampled every 0.25 ms: the "
      "controls are linear between rows, the limits curve and meet their "
      "caps with the state)",
      ss->limit_excess, unit, u, ss->limit_excess_hi ? "above" : "below", u,
      ss->limit_excess_hi ? "hi" : "lo", ss->limit_excess_t,
      ss->limit_range > 0 ? 100 * ss->limit_excess / ss->limit_range : 0.0);
}

int ocp_solution_write(const char *path, const ocp *p, const ocp_solution *s,
                       const char *method, double wall_seconds,
                       const ocp_notes *notes, const char *command) {
  const char *names[32];
  char buf[8][24];
  int ncols = solution_columns(p, s, names, buf);
  kip_sto out;
  int st = kip_sto_init(&out, "mintime", ncols, names);
  if (st)
    return st;
  if (!(st = solution_rows(p, s, &out, ncols))) {
    double xe[OCP_MAXX];
    ocp_stop_stats ss;
    int rst = ocp_stops_along(p, s, 1e-10, &ss, xe);
    kip_sto_set_meta(&out, "problem", "%s", p->name);
    kip_sto_set_meta(&out, "method", "%s", method);
    kip_sto_set_meta(&out, "command", "%s", command);
    kip_sto_set_meta(&out, "tf", "%.10g", s->tf);
    kip_sto_set_meta(&out, "terminal_error", "%.6g", s->terminal_error);
    if (!rst)
      kip_sto_set_meta(&out, "replay_terminal_error", "%.6g",
                       ocp_terminal_error(p, xe));
    kip_sto_set_meta(&out, "replay",
                     "controls interpolated linearly between rows, CVODES "
                     "BDF rtol=1e-10");
    kip_sto_set_meta(&out, "iterations", "%d", s->iterations);
    kip_sto_set_meta(&out, "converged", "%s", s->converged ? "yes" : "no");
    if (ocp_records_clock())
      kip_sto_set_meta(&out, "wall_seconds", "%.3f", wall_seconds);
    else
      kip_sto_set_meta(&out, "wall_seconds",
                       "not recorded (SOURCE_DATE_EPOCH is set: "
                       "reproducible output)");
    if (!rst)
      record_limit_excess(&out, p, &ss);
    if (!strcmp(p->name, "kipup")) {
      kip_sto_set_meta(&out, "model_file", "%s", p->model_file);
      kip_sto_set_meta(&out, "limits_file", "%s", p->limits_file);
      kip_sto_set_meta(&out, "bc_file", "%s", p->bc_file);
      kip_sto_set_meta(&out, "measured_tf",
                       "2.16 s (the subject's fastest "
                       "kip-up, thesis 2.4); tf/measured "
                       "= %.4f",
                       s->tf / 2.16);
      kip_cli_record_consts(&out, &p->model.c);
      if (!rst && p->model.use_stops)
        record_stops(&out, p, &ss);
      if (p->strength != 1)
        kip_sto_set_meta(&out, "strength",
                         "%g (the torque limits of %s times this: a body "
                         "that weak)",
                         p->strength, p->limits_file);
      kip_sto_set_meta(&out, "units",
                       "time s; angles rad; rates rad/s; "
                       "torques N m");
    } else {
      kip_sto_set_meta(&out, "exact_tf", "2 (u = +1 on [0,1), -1 on (1,2])");
    }
    for (int k = 0; notes && k < notes->n; k++)
      kip_sto_set_meta(&out, notes->key[k], "%s", notes->value[k]);
    st = kip_sto_write(path, &out);
  }
  kip_sto_free(&out);
  return st;
}

/* ---- sensitivities ------------------------------------------------------ */

int ocp_sens_write(const char *path, const ocp_sens *s, const char *solution,
                   const char *command) {
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  fprintf(out.fp,
          "# dt_f/dp of %s for every input p, from the optimum's costates and "
          "multipliers (first order); sd is p's stated uncertainty, and "
          "contribution_s = |dt_f/dp| sd.  tf_sd = %.6g s.\n# %s\n",
          solution, s->tf_sd, command);
  fputs("name\tunit\tvalue\tsd\tdtf_dp\tcontribution_s\n", out.fp);
  for (int k = 0; k < s->n; k++) {
    const ocp_sens_item *it = &s->item[k];
    fprintf(out.fp, "%s\t%s\t%.10g\t%.6g\t%.8g\t%.6g\n", it->name, it->unit,
            it->value, it->sd, it->dtf, fabs(it->dtf * it->sd));
  }
  return kip_outfile_commit(&out);
}

/* ---- history
 * ------------------------------------------------------------------ */

int ocp_history_add(ocp_history *h, int iteration, double tf, double err,
                    double cost, double step, double wall) {
  if (h->n == h->cap) {
    size_t cap = h->cap ? 2 * h->cap : 64;
    double *r = realloc(h->rows, cap * 6 * sizeof *r);
    if (!r)
      return kip_error(KIP_ESYSTEM, "out of memory");
    h->rows = r;
    h->cap = cap;
  }
  double *r = h->rows + 6 * h->n++;
  r[0] = iteration, r[1] = tf, r[2] = err, r[3] = cost, r[4] = step,
  r[5] = wall;
  return KIP_OK;
}

int ocp_history_write(const char *path, const ocp_history *h,
                      const char *method, const char *command) {
  static const char *const names[] = {"time", "tf",   "error_norm",
                                      "cost", "step", "wall_seconds"};
  kip_sto s;
  int st = kip_sto_init(&s, "history", 6, names);
  for (size_t i = 0; !st && i < h->n; i++) {
    double row[6];
    memcpy(row, h->rows + 6 * i, sizeof row);
    if (!ocp_records_clock())
      row[5] = NAN; /* not recorded: see ocp_records_clock */
    /* The .sto format needs a strictly increasing first column: the
     * iteration number serves as "time". */
    st = kip_sto_append_row(&s, row);
  }
  if (!st) {
    kip_sto_set_meta(&s, "method", "%s", method);
    kip_sto_set_meta(&s, "command", "%s", command);
    kip_sto_set_meta(&s, "columns",
                     "time = iteration number; tf s; "
                     "error_norm = max terminal error; cost; "
                     "step = the method's step size; wall "
                     "time s (nan: not recorded, "
                     "SOURCE_DATE_EPOCH set)");
    st = kip_sto_write(path, &s);
  }
  kip_sto_free(&s);
  return st;
}

void ocp_history_free(ocp_history *h) {
  free(h->rows);
  memset(h, 0, sizeof *h);
}

/* ---- replay
 * ---------------------------------------------------------------------- */

static int replay_rhs(double t, const double *x, double *xdot, void *user) {
  replay_ctx *c = user;
  double u[OCP_MAXU];
  control_at(c, t, u);
  c->p->dynamics(c->p, x, u, xdot, NULL, NULL);
  return 0;
}

int ocp_replay_watch(const ocp *p, const ocp_solution *s, double rtol,
                     double sample_dt, ocp_replay_watcher watch, void *ctx,
                     double *x_end) {
  replay_ctx c = {p, s, 0};
  kip_ode_opts o = {KIP_ODE_BDF, rtol, rtol, 0, 1000000};
  kip_ode *ode = NULL;
  int st = kip_ode_create(&ode, p->nx, replay_rhs, NULL, &c, &o);
  double x[OCP_MAXX];
  memcpy(x, p->x0, sizeof(double) * p->nx);
  if (!st && watch)
    watch(ctx, s->t[0], x);
  /* The control has a kink at every node: restart there. */
  for (size_t i = 0; !st && i + 1 < s->n; i++) {
    double t0 = s->t[i], t1 = s->t[i + 1];
    if (t1 <= t0)
      continue;
    c.seg = i;
    if ((st = kip_ode_start(ode, t0, x)) || (st = kip_ode_set_stop(ode, t1)))
      break;
    /* Samples inside the interval come from CVODES's own interpolant:
     * they cost no extra steps. */
    int m = watch && sample_dt > 0 ? (int)ceil((t1 - t0) / sample_dt) : 1;
    for (int q = 1; !st && q <= m; q++) {
      double tq = q == m ? t1 : t0 + (t1 - t0) * q / m;
      if (!(st = kip_ode_advance(ode, tq, x)) && watch)
        watch(ctx, tq, x);
    }
  }
  kip_ode_free(ode);
  if (!st)
    memcpy(x_end, x, sizeof(double) * p->nx);
  return st;
}

int ocp_replay(const ocp *p, const ocp_solution *s, double rtol,
               double *x_end) {
  return ocp_replay_watch(p, s, rtol, 0, NULL, NULL, x_end);
}

/* ---- a solution file as a guess
 * ---------------------------------------------- */

int ocp_guess_open(const ocp *p, const char *path, ocp_guess *g) {
  memset(g, 0, sizeof *g);
  int st = kip_sto_read(path, &g->s);
  if (st)
    return st;
  for (int i = 0; i < p->nx + p->nu && !st; i++) {
    const char *name = i < p->nx ? p->x_names[i] : p->u_names[i - p->nx];
    if ((g->col[i] = kip_sto_col(&g->s, name)) < 0)
      st = kip_error(KIP_EINPUT,
                     "%s: no column '%s' (a guess needs the states and "
                     "controls of a mintime.sto)",
                     path, name);
  }
  if (!st && g->s.nrows < 2)
    st = kip_error(KIP_EINPUT, "%s: a guess needs at least two rows", path);
  if (st) {
    ocp_guess_close(g);
    return st;
  }
  g->tf = kip_sto_at(&g->s, g->s.nrows - 1, 0);
  return KIP_OK;
}

void ocp_guess_at(ocp_guess *g, const ocp *p, double t, double *x, double *u) {
  const kip_sto *s = &g->s;
  size_t i = g->row;
  while (i + 2 < s->nrows && kip_sto_at(s, i + 1, 0) <= t)
    i++;
  g->row = i;
  double t0 = kip_sto_at(s, i, 0), t1 = kip_sto_at(s, i + 1, 0);
  double a = t1 > t0 ? fmin(1, fmax(0, (t - t0) / (t1 - t0))) : 0;
  for (int q = 0; q < p->nx + p->nu; q++) {
    double *out = q < p->nx ? (x ? x + q : NULL) : (u ? u + q - p->nx : NULL);
    if (out)
      *out = (1 - a) * kip_sto_at(s, i, g->col[q]) +
             a * kip_sto_at(s, i + 1, g->col[q]);
  }
}

void ocp_guess_close(ocp_guess *g) {
  kip_sto_free(&g->s);
}
