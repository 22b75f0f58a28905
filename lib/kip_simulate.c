#include "kip_simulate.h"

#include "kip_error.h"
#include "kip_ini.h"
#include "kip_ode.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The table's knot interval holding t: t[k] <= t < t[k+1] (the last one
 * for t at or beyond the end). */
static size_t table_interval(const kip_level_table *tb, double t) {
  size_t lo = 0, hi = tb->n - 1;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (tb->t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

static double table_level(const kip_level_table *tb, int i, double t) {
  size_t k = table_interval(tb, t);
  double a = (t - tb->t[k]) / (tb->t[k + 1] - tb->t[k]);
  a = fmin(1, fmax(0, a));
  return (1 - a) * tb->level[i][k] + a * tb->level[i][k + 1];
}

void kip_program_free(kip_program *p) {
  kip_level_table *tb = p->table;
  if (tb) {
    free(tb->t);
    for (int i = 0; i < KIP_NU; i++)
      free(tb->level[i]);
    free(tb->source);
    free(tb);
  }
  p->table = NULL;
}

void kip_limits_scale(kip_limits *lim, double s) {
  for (int i = 0; i < KIP_NU; i++) {
    kip_bound *b[2] = {&lim->lo[i], &lim->hi[i]};
    for (int e = 0; e < 2; e++) {
      for (int k = 0; k < b[e]->ncoef; k++)
        b[e]->coef[k] *= s;
      b[e]->cap *= s;
    }
  }
}

double kip_program_level(const kip_program *p, int i, double t) {
  if (p->table)
    return table_level(p->table, i, t);
  int k = 0;
  while (k + 1 < p->npieces[i] && t >= p->start[i][k + 1])
    k++;
  if (k > 0 && p->ramp > 0 && t < p->start[i][k] + p->ramp) {
    double a = (t - p->start[i][k]) / p->ramp;
    return p->level[i][k - 1] + a * (p->level[i][k] - p->level[i][k - 1]);
  }
  return p->level[i][k];
}

void kip_program_controls(const kip_limits *lim, const kip_program *p, double t,
                          const double X[KIP_NX], double u[KIP_NU]) {
  double lo[KIP_NU], hi[KIP_NU];
  kip_limits_eval(lim, X, lo, hi, NULL, NULL);
  for (int i = 0; i < KIP_NU; i++)
    u[i] = lo[i] + kip_program_level(p, i, t) * (hi[i] - lo[i]);
}

typedef struct {
  const kip_model *m;
  const kip_limits *lim;
  const kip_program *p;
  /* The integration runs piece by piece between the levels' corners; within
   * a piece the level is linear in t.  It is taken from the piece's start,
   * so that the right side at the piece's end still belongs to the piece
   * (the level is right-continuous, and CVODES evaluates at tstop). */
  double level0[KIP_NU], slope[KIP_NU], t_piece;
} sim_ctx;

static void enter_piece(sim_ctx *c, double t) {
  c->t_piece = t;
  const kip_level_table *tb = c->p->table;
  if (tb) {
    size_t k = table_interval(tb, t);
    double h = tb->t[k + 1] - tb->t[k];
    for (int i = 0; i < KIP_NU; i++) {
      c->level0[i] = table_level(tb, i, t);
      c->slope[i] = t < tb->t[tb->n - 1]
                        ? (tb->level[i][k + 1] - tb->level[i][k]) / h
                        : 0;
    }
    return;
  }
  for (int i = 0; i < KIP_NU; i++) {
    const kip_program *p = c->p;
    c->level0[i] = kip_program_level(p, i, t);
    c->slope[i] = 0;
    int k = 0;
    while (k + 1 < p->npieces[i] && t >= p->start[i][k + 1])
      k++;
    if (k > 0 && p->ramp > 0 && t < p->start[i][k] + p->ramp)
      c->slope[i] = (p->level[i][k] - p->level[i][k - 1]) / p->ramp;
  }
}

static void controls(const sim_ctx *c, double t, const double *X,
                     double u[KIP_NU], double du[KIP_NU][KIP_NX]) {
  double lo[KIP_NU], hi[KIP_NU], dlo[KIP_NU][KIP_NX], dhi[KIP_NU][KIP_NX];
  kip_limits_eval(c->lim, X, lo, hi, du ? dlo : NULL, du ? dhi : NULL);
  for (int i = 0; i < KIP_NU; i++) {
    double level = c->level0[i] + c->slope[i] * (t - c->t_piece);
    u[i] = lo[i] + level * (hi[i] - lo[i]);
    if (du)
      for (int j = 0; j < KIP_NX; j++)
        du[i][j] = dlo[i][j] + level * (dhi[i][j] - dlo[i][j]);
  }
}

static int sim_rhs(double t, const double *X, double *Xdot, void *user) {
  const sim_ctx *c = user;
  double u[KIP_NU];
  controls(c, t, X, u, NULL);
  kip_f(c->m, X, u, Xdot);
  return 0;
}

/* The closed-loop Jacobian f_X + f_u du/dX: the limits depend on the
 * state, so a program's torque does too. */
static int sim_jac(double t, const double *X, double *J, void *user) {
  const sim_ctx *c = user;
  double u[KIP_NU], du[KIP_NU][KIP_NX], fX[KIP_NX][KIP_NX], fu[KIP_NX][KIP_NU];
  controls(c, t, X, u, du);
  kip_jacobians(c->m, X, u, fX, fu);
  for (int i = 0; i < KIP_NX; i++)
    for (int j = 0; j < KIP_NX; j++)
      J[i * KIP_NX + j] = fX[i][j] + fu[i][0] * du[0][j] + fu[i][1] * du[1][j];
  return 0;
}

/* The earliest corner of either control's level strictly after t (a
 * switch, or the end of a ramp), or INFINITY. */
static double next_switch(const kip_program *p, double t) {
  const kip_level_table *tb = p->table;
  if (tb) {
    if (t >= tb->t[tb->n - 1])
      return INFINITY;
    size_t k = table_interval(tb, t);
    /* (a knot within TIME_EPS of t counts as passed) */
    while (k + 1 < tb->n && tb->t[k + 1] <= t + 1e-9)
      k++;
    return k + 1 < tb->n ? tb->t[k + 1] : INFINITY;
  }
  double best = INFINITY;
  for (int i = 0; i < KIP_NU; i++)
    for (int k = 1; k < p->npieces[i]; k++)
      for (int e = 0; e < (p->ramp > 0 ? 2 : 1); e++) {
        double c = p->start[i][k] + e * p->ramp;
        if (c > t && c < best)
          best = c;
      }
  return best;
}

#define TIME_EPS 1e-9 /* s */

typedef int (*sample_fn)(void *arg, int k, double t, const double *X,
                         const sim_ctx *c);

/* Integrate piece by piece: every switch is a discontinuity of the right
 * side, so the integrator stops there and restarts instead of stepping
 * across it with a wrong error estimate. */
static int sim_run(const kip_model *m, const kip_limits *lim,
                   const kip_program *p, const double X0[KIP_NX], double rtol,
                   double atol, int ntimes, const double *times,
                   sample_fn sample, void *arg) {
  sim_ctx c = {m, lim, p, {0}, {0}, 0};
  kip_ode_opts o = {KIP_ODE_BDF, rtol, atol, 0, 200000};
  kip_ode *ode = NULL;
  int st = kip_ode_create(&ode, KIP_NX, sim_rhs, sim_jac, &c, &o);
  double X[KIP_NX], t = 0;
  memcpy(X, X0, sizeof X);
  int k = 0;
  while (!st && k < ntimes) {
    enter_piece(&c, t);
    if ((st = kip_ode_start(ode, t, X)))
      break;
    double t_switch = next_switch(p, t);
    if ((st = kip_ode_set_stop(ode, fmin(t_switch, times[ntimes - 1]))))
      break;
    /* An output time within TIME_EPS of a switch is taken at the switch,
     * after it: integrating over a rounding-error interval is meaningless
     * and CVODES refuses it. */
    while (!st && k < ntimes && times[k] <= t_switch + TIME_EPS) {
      if (fabs(times[k] - t_switch) <= TIME_EPS)
        break; /* sample after the switch, with the new levels */
      if (times[k] > t + TIME_EPS)
        st = kip_ode_advance(ode, times[k], X);
      if (!st)
        st = sample(arg, k, times[k], X, &c);
      k++;
    }
    if (!st && k < ntimes && isfinite(t_switch) && t_switch > t) {
      st = kip_ode_advance(ode, t_switch, X);
      t = t_switch;
    } else if (!st && k < ntimes) {
      st = kip_error(KIP_ENUMERIC, "simulation stalled at t = %g", t);
    }
  }
  kip_ode_free(ode);
  return st;
}

static int store_state(void *arg, int k, double t, const double *X,
                       const sim_ctx *c) {
  memcpy(((double(*)[KIP_NX])arg)[k], X, sizeof(double) * KIP_NX);
  return KIP_OK;
}

int kip_simulate_states(const kip_model *m, const kip_limits *lim,
                        const kip_program *p, const double X0[KIP_NX],
                        double rtol, double atol, int ntimes,
                        const double *times, double (*states)[KIP_NX]) {
  return sim_run(m, lim, p, X0, rtol, atol, ntimes, times, store_state, states);
}

typedef struct {
  kip_sto *out;
  const kip_performer *perf;
} row_arg;

static void flex(const kip_performer *pf, double t, double *f, double *fd,
                 double *fdd) {
  *f = *fd = *fdd = 0;
  if (!pf || pf->flex_amp == 0 || t <= pf->flex_t0 || t >= pf->flex_t1)
    return;
  double w = M_PI / (pf->flex_t1 - pf->flex_t0), x = w * (t - pf->flex_t0);
  /* amp sin^2 x = amp (1 - cos 2x)/2: smooth at both ends in value and rate */
  *f = pf->flex_amp * 0.5 * (1 - cos(2 * x));
  *fd = pf->flex_amp * w * sin(2 * x);
  *fdd = pf->flex_amp * 2 * w * w * cos(2 * x);
}

static int store_row(void *arg, int k, double t, const double *X,
                     const sim_ctx *c) {
  row_arg *ra = arg;
  double u[KIP_NU], Xd[KIP_NX], f, fd, fdd;
  controls(c, t, X, u, NULL);
  kip_f(c->m, X, u, Xd);
  flex(ra->perf, t, &f, &fd, &fdd);
  double row[] = {t,
                  X[KIP_PHI],
                  X[KIP_PHI_DOT],
                  Xd[KIP_PHI_DOT],
                  X[KIP_THETA] + f,
                  X[KIP_THETA_DOT] + fd,
                  Xd[KIP_THETA_DOT] + fdd,
                  X[KIP_PSI] - f,
                  X[KIP_PSI_DOT] - fd,
                  Xd[KIP_PSI_DOT] - fdd,
                  u[0],
                  u[1],
                  X[KIP_THETA],
                  X[KIP_PSI]};
  return kip_sto_append_row(ra->out, row);
}

int kip_simulate(const kip_model *m, const kip_limits *lim,
                 const kip_program *p, const double X0[KIP_NX],
                 const kip_sim_opts *opts, const kip_performer *perf,
                 kip_sto *out) {
  static const char *const cols[] = {
      "time",      "phi",        "phi_dot",    "phi_ddot", "theta",
      "theta_dot", "theta_ddot", "psi",        "psi_dot",  "psi_ddot",
      "u1",        "u2",         "theta_link", "psi_link"};
  int st = kip_sto_init(out, "motion", sizeof cols / sizeof cols[0], cols);
  if (st)
    return st;
  /* The rows are counted in an int (and each costs 112 bytes). */
  if (!(opts->t_end > 0 && opts->dt_out > 0 &&
        opts->t_end / opts->dt_out < KIP_SIM_MAX_ROWS)) {
    kip_sto_free(out);
    return kip_error(KIP_EINPUT,
                     "simulation: %g s at %g s per row: too many "
                     "rows",
                     opts->t_end, opts->dt_out);
  }
  int n = (int)floor(opts->t_end / opts->dt_out + 1e-9) + 1;
  double *times = malloc(sizeof(double) * n);
  if (!times)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int k = 0; k < n; k++)
    times[k] = k * opts->dt_out;
  row_arg ra = {out, perf};
  st = sim_run(m, lim, p, X0, opts->rtol, opts->atol, n, times, store_row, &ra);
  free(times);
  return st;
}

/* ---- program files ---------------------------------------------------- */

static int read_control(kip_ini *ini, const char *joint, kip_program *p,
                        int i) {
  char key[64];
  size_t ns = KIP_PROGRAM_MAX, nl = KIP_PROGRAM_MAX;
  int st;
  snprintf(key, sizeof key, "%s.start", joint);
  if ((st = kip_ini_doubles(ini, key, p->start[i], &ns)))
    return st;
  snprintf(key, sizeof key, "%s.level", joint);
  if ((st = kip_ini_doubles(ini, key, p->level[i], &nl)))
    return st;
  const kip_ini_entry *e = kip_ini_find(ini, key);
  if (ns != nl || ns == 0)
    return kip_error(KIP_EINPUT, "%s:%d: %s: %zu levels for %zu start times",
                     ini->path, e->line, joint, nl, ns);
  if (p->start[i][0] != 0)
    return kip_error(KIP_EINPUT, "%s: %s.start must begin at 0", ini->path,
                     joint);
  for (size_t k = 0; k < ns; k++) {
    if (k && p->start[i][k] <= p->start[i][k - 1])
      return kip_error(KIP_EINPUT, "%s: %s.start must increase", ini->path,
                       joint);
    if (p->level[i][k] < 0 || p->level[i][k] > 1)
      return kip_error(KIP_EINPUT,
                       "%s:%d: %s level %g outside [0, 1] (fraction of the "
                       "range between the limits)",
                       ini->path, e->line, joint, p->level[i][k]);
  }
  p->npieces[i] = (int)ns;
  return KIP_OK;
}

static int read_performer(kip_ini *ini, kip_performer *pf) {
  static const char *const keys[] = {"performer.I1_scale", "performer.I2_scale",
                                     "performer.I3_scale"};
  int st;
  for (int k = 0; k < 3; k++) {
    pf->I_scale[k] = 1;
    if ((st = kip_ini_double_opt(ini, keys[k], &pf->I_scale[k])))
      return st;
    if (pf->I_scale[k] <= 0)
      return kip_error(KIP_EINPUT, "%s: %s must be positive", ini->path,
                       keys[k]);
  }
  double deg = 0;
  pf->flex_t0 = pf->flex_t1 = 0;
  if ((st = kip_ini_double_opt(ini, "performer.flex_deg", &deg)) ||
      (st = kip_ini_double_opt(ini, "performer.flex_start", &pf->flex_t0)) ||
      (st = kip_ini_double_opt(ini, "performer.flex_end", &pf->flex_t1)))
    return st;
  pf->flex_amp = deg * M_PI / 180;
  pf->activation_time = 0;
  pf->strength = 1;
  if ((st = kip_ini_double_opt(ini, "performer.activation_time",
                               &pf->activation_time)) ||
      (st = kip_ini_double_opt(ini, "performer.strength", &pf->strength)))
    return st;
  if (!(pf->strength > 0 && pf->strength <= 2))
    return kip_error(KIP_EINPUT, "%s: performer.strength must be in (0, 2]",
                     ini->path);
  if (pf->activation_time < 0 || pf->activation_time > 0.5)
    return kip_error(KIP_EINPUT,
                     "%s: performer.activation_time must be "
                     "in [0, 0.5] s",
                     ini->path);
  if (deg != 0 && pf->flex_t1 <= pf->flex_t0)
    return kip_error(KIP_EINPUT,
                     "%s: performer.flex_end must be after "
                     "flex_start",
                     ini->path);
  return KIP_OK;
}

/* [controls] solution = FILE: the solution's u1, u2 as fractions of its
 * own limits (u1_lo ... u2_hi), at its rows. */
static int read_table(kip_ini *ini, const kip_ini_entry *e, kip_program *p) {
  /* A relative path is relative to the program file: the two travel
   * together (make install puts both in share/kipup). */
  char path[4096];
  const char *slash = strrchr(ini->path, '/');
  if (e->value[0] == '/' || !slash)
    snprintf(path, sizeof path, "%s", e->value);
  else
    snprintf(path, sizeof path, "%.*s/%s", (int)(slash - ini->path), ini->path,
             e->value);
  kip_sto s;
  int st = kip_sto_read(path, &s);
  if (st)
    return st;
  static const char *const col[KIP_NU][3] = {{"u1", "u1_lo", "u1_hi"},
                                             {"u2", "u2_lo", "u2_hi"}};
  int j[KIP_NU][3];
  for (int i = 0; i < KIP_NU && !st; i++)
    for (int k = 0; k < 3 && !st; k++)
      if ((j[i][k] = kip_sto_col(&s, col[i][k])) < 0)
        st = kip_error(KIP_EINPUT,
                       "%s:%d: controls.solution: %s has no column '%s' (a "
                       "minimum-time solution, mintime.sto, has)",
                       ini->path, e->line, path, col[i][k]);
  if (!st && (s.nrows < 2 || kip_sto_at(&s, 0, 0) != 0))
    st = kip_error(KIP_EINPUT,
                   "%s:%d: controls.solution: %s must start at time 0 and "
                   "have two rows at least",
                   ini->path, e->line, path);
  kip_level_table *tb = st ? NULL : calloc(1, sizeof *tb);
  if (!st && !tb)
    st = kip_error(KIP_ESYSTEM, "out of memory");
  if (tb) {
    p->table = tb;
    tb->n = s.nrows;
    tb->t = malloc(s.nrows * sizeof *tb->t);
    tb->source = strdup(path);
    for (int i = 0; i < KIP_NU; i++)
      tb->level[i] = malloc(s.nrows * sizeof *tb->level[i]);
    if (!tb->t || !tb->source || !tb->level[0] || !tb->level[1])
      st = kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (size_t r = 0; !st && r < s.nrows; r++) {
    tb->t[r] = kip_sto_at(&s, r, 0);
    for (int i = 0; i < KIP_NU; i++) {
      double u = kip_sto_at(&s, r, j[i][0]), lo = kip_sto_at(&s, r, j[i][1]),
             hi = kip_sto_at(&s, r, j[i][2]);
      tb->level[i][r] = hi > lo ? fmin(1, fmax(0, (u - lo) / (hi - lo))) : 0.5;
    }
  }
  kip_sto_free(&s);
  return st;
}

int kip_program_read(const char *path, kip_program *p, double X0[KIP_NX],
                     kip_sim_opts *opts, kip_performer *perf) {
  static const char *const state_keys[KIP_NX] = {
      "initial.phi",       "initial.phi_dot", "initial.theta",
      "initial.theta_dot", "initial.psi",     "initial.psi_dot"};
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  memset(p, 0, sizeof *p);
  double rate = 0;
  opts->rtol = 1e-9;
  opts->atol = 1e-9;
  for (int k = 0; k < KIP_NX && !st; k++)
    st = kip_ini_double(&ini, state_keys[k], &X0[k]);
  const kip_ini_entry *table = kip_ini_find(&ini, "controls.solution");
  if (!st && table) {
    st = read_table(&ini, table, p);
    p->npieces[0] = p->npieces[1] = 1;
  } else if (!st && !(st = read_control(&ini, "shoulder", p, 0))) {
    st = read_control(&ini, "hip", p, 1);
  }
  if (!st && !(st = kip_ini_double(&ini, "simulation.t_end", &opts->t_end)) &&
      !(st = kip_ini_double(&ini, "simulation.rate", &rate)) &&
      !(st = kip_ini_double_opt(&ini, "simulation.rtol", &opts->rtol)) &&
      !(st = read_performer(&ini, perf)))
    st = kip_ini_check_unused(&ini);
  if (!st && (opts->t_end <= 0 || rate <= 0))
    st = kip_error(KIP_EINPUT,
                   "%s: simulation.t_end and rate must be "
                   "positive",
                   path);
  if (!st && !(opts->t_end * rate < KIP_SIM_MAX_ROWS))
    st = kip_error(KIP_EINPUT,
                   "%s: simulation.t_end * rate = %g output rows, more than "
                   "%g",
                   path, opts->t_end * rate, (double)KIP_SIM_MAX_ROWS);
  if (!st) {
    opts->dt_out = 1 / rate;
    opts->atol = opts->rtol;
    p->ramp = perf->activation_time;
    for (int i = 0; i < KIP_NU && !st; i++)
      for (int k = 1; k < p->npieces[i] && !st; k++) {
        double next = k + 1 < p->npieces[i] ? p->start[i][k + 1] : INFINITY;
        if (p->start[i][k] + p->ramp >= next)
          st = kip_error(KIP_EINPUT,
                         "%s: a level must last longer than "
                         "activation_time (%g s)",
                         path, p->ramp);
      }
  }
  kip_ini_free(&ini);
  if (st)
    kip_program_free(p);
  return st;
}
