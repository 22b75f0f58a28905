/* The optimal control problems kip-optimize solves (thesis Chapter 3):
 *
 *   minimize t_f  subject to  x' = f(x, u),  x(0) = x0,  x(t_f) = xf,
 *                             lo(x) <= u <= hi(x).
 *
 * Two instances: the kip-up (docs/model.md §5; six states, two torques,
 * state-dependent limits, joint stops) and the example problem of 3.7.3
 * (double integrator, |u| <= 1, exact t_f = 2).  Every method works on this
 * interface only, so each can be checked on the example first. */
#ifndef OCP_H
#define OCP_H

#include "kip_limits.h"
#include "kip_model.h"
#include "kip_sto.h"

#include <stddef.h>

enum { OCP_MAXX = 6, OCP_MAXU = 2 };

typedef struct ocp ocp;
struct ocp {
  const char *name; /* "kipup" or "example" */
  int nx, nu;
  double x0[OCP_MAXX], xf[OCP_MAXX];
  const char *x_names[OCP_MAXX], *u_names[OCP_MAXU];
  /* x' = f(x,u) into xdot, fx (nx*nx, row-major) and fu (nx*nu), each when
   * not NULL (the shooting's sensitivity pass has f already). */
  void (*dynamics)(const ocp *p, const double *x, const double *u, double *xdot,
                   double *fx, double *fu);
  /* The second derivatives of w^T f(x, u) over z = (x, u) into H
   * ((nx+nu)^2, row-major) for a weight w (nx): what a Newton step of the
   * collocation needs (every problem here has it). */
  void (*hessian)(const ocp *p, const double *x, const double *u,
                  const double *w, double *H);
  /* Bounds at x and their state derivatives dlo, dhi (nu*nx) when not
   * NULL. */
  void (*bounds)(const ocp *p, const double *x, double *lo, double *hi,
                 double *dlo, double *dhi);
  double tf_guess; /* s: a reasonable starting final time */
  /* kip-up only */
  kip_model model;
  kip_limits limits;
  kip_links links; /* the model's links, from which model.c was computed */
  const char *model_file, *limits_file, *bc_file;
  /* The largest spring torque a joint stop may carry (N m; INFINITY: no
   * bound, the thesis's model as it stands): a path constraint, which
   * with a spring of stiffness K is the state bound of ocp_state_bounds. */
  double stop_torque_max;
  /* The body's strength: the torque limits are the limits file's times
   * this (1 as given; the sample's performer is weaker). */
  double strength;
};

/* Keep every joint stop's spring torque at most T (N m) along the kip-up:
 * refused (KIP_EINPUT, naming the stop) when x0 or xf already carries more,
 * for then no motion can meet it. */
int ocp_bound_stop_torque(ocp *p, double T);
/* The state bounds the stop-torque constraint makes (lo, hi: nx each;
 * +-INFINITY where none).  They stand a little inside T/K of the stop
 * (OCP_STOP_MARGIN), so that the state between nodes, where the bound is
 * not imposed, stays within T too. */
#define OCP_STOP_MARGIN 1e-4 /* rad */
void ocp_state_bounds(const ocp *p, double *lo, double *hi);

/* The kip-up with the model, limits and boundary-condition files (Table 1
 * by default: data/table1.ini).  Errors name the file. */
/* Boundary conditions ([initial] and [final], the six states each, rad
 * and rad/s; data/table1.ini): every key required, no other. */
int ocp_read_bc(const char *path, double *x0, double *xf);
int ocp_kipup(ocp *p, const char *model_file, const char *limits_file,
              const char *bc_file);
/* The same for a body whose inertias I1..I3 are the model's times I_scale
 * (NULL: 1, 1, 1): the sample's perturbed performer. */
int ocp_kipup_scaled(ocp *p, const char *model_file, const char *limits_file,
                     const char *bc_file, const double *I_scale);
/* The example problem of 3.7.3: x1' = x2, x2' = u, |u| <= 1, (0,0) ->
 * (1,0). */
void ocp_example(ocp *p);

/* A control history and the trajectory it produces, on a method's own time
 * grid (nodes need not be uniform). */
typedef struct ocp_solution {
  size_t n;          /* nodes */
  double *t;         /* n, t[0] = 0, t[n-1] = tf */
  double *x;         /* n * nx */
  double *u;         /* n * nu, piecewise linear between nodes */
  double *switching; /* n * nu: lambda^T B_i, or NULL */
  double tf;
  double terminal_error; /* max_i |x_i(tf) - xf_i| by the method's own
                            integration */
  int iterations;
  int converged;
} ocp_solution;

int ocp_solution_alloc(ocp_solution *s, const ocp *p, size_t n,
                       int with_switching);
void ocp_solution_free(ocp_solution *s);
/* max_i |x_i - xf_i| */
double ocp_terminal_error(const ocp *p, const double *x);

/* Extra header lines a method adds to its output (key, value pairs; a
 * key noted again gets the new value; beyond OCP_MAX_NOTES keys notes are
 * dropped). */
enum { OCP_MAX_NOTES = 64 };
typedef struct ocp_notes {
  int n;
  char key[OCP_MAX_NOTES][32];
  char value[OCP_MAX_NOTES][2048];
} ocp_notes;
void ocp_note(ocp_notes *notes, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Write mintime.sto (docs/formats.md §4.6): the states, the controls and their
 * limits, the switching functions where the method has them, with rows at
 * most max_dt apart (states interpolated by cubic Hermite with f as the
 * rate, controls linearly, as a replay interpolates them), and the header:
 * tf, terminal error, method, model constants, notes. */
int ocp_solution_write(const char *path, const ocp *p, const ocp_solution *s,
                       const char *method, double wall_seconds,
                       const ocp_notes *notes, const char *command);

/* The convergence history (*.history.sto): one row per iteration. */
typedef struct ocp_history {
  size_t n, cap;
  double *rows; /* n * 6: iteration, tf, error norm, cost, step, wall time */
} ocp_history;
int ocp_history_add(ocp_history *h, int iteration, double tf, double err,
                    double cost, double step, double wall);
int ocp_history_write(const char *path, const ocp_history *h,
                      const char *method, const char *command);
void ocp_history_free(ocp_history *h);

/* "mintime.sto" -> "mintime.history.sto" / "mintime.best.sto". */
void ocp_sibling_path(const char *path, const char *tag, char *out, size_t cap);

/* Integrate x' = f(x, u(t)) with u piecewise linear through the solution's
 * controls (CVODES BDF at rtol), from x0 to tf: the independent replay. */
int ocp_replay(const ocp *p, const ocp_solution *s, double rtol, double *x_end);
/* The same, with watch called at t = 0, at every node and at least every
 * sample_dt between nodes (the replayed state, not the method's). */
typedef void (*ocp_replay_watcher)(void *ctx, double t, const double *x);
int ocp_replay_watch(const ocp *p, const ocp_solution *s, double rtol,
                     double sample_dt, ocp_replay_watcher watch, void *ctx,
                     double *x_end);

/* The joint stops along a solution (the kip-up): the largest penetration
 * of each stop (rad) and where, at the nodes and on the replay between
 * them; all zero for the example. */
typedef struct ocp_stop_stats {
  double node_pen[KIP_NSTOPS], node_t[KIP_NSTOPS];
  double replay_pen[KIP_NSTOPS], replay_t[KIP_NSTOPS];
  double K; /* N m/rad (0: no stops) */
  /* the controls' largest excess over their limits on the replay (N m;
   * 0 when none), its time, control, side, and the limits' range there */
  double limit_excess, limit_excess_t, limit_range;
  int limit_excess_u, limit_excess_hi;
  int replayed;
} ocp_stop_stats;
/* The replay at rtol (its end in x_end) with the stops and the controls'
 * limits watched every 0.25 ms. */
int ocp_stops_along(const ocp *p, const ocp_solution *s, double rtol,
                    ocp_stop_stats *ss, double *x_end);
/* The largest spring torque (N m), on the replay or at the nodes. */
double ocp_stop_torque_max(const ocp_stop_stats *ss, int replay);

/* How t_f depends on each input of the model at a solution, with the
 * inputs' stated sd (the direct method's error bar; direct_sens.h). */
enum { OCP_SENS_MAX = 48 };
typedef struct ocp_sens_item {
  char name[48];    /* "shoulder upper c0", "I2", "x0 phi_dot", ... */
  const char *unit; /* of the value and of sd */
  double value;     /* the input's value (SI) */
  double dtf;       /* dt_f/dp, s per unit */
  double sd;        /* its stated sd (SI), 0 when none */
} ocp_sens_item;
typedef struct ocp_sens {
  int n;
  ocp_sens_item item[OCP_SENS_MAX];
  double tf_sd; /* s: sqrt(sum (dtf sd)^2) */
} ocp_sens;
/* The table as tab-separated text: name, unit, value, sd, dtf_dp,
 * contribution_s (|dtf_dp| sd), with a header naming the solution. */
int ocp_sens_write(const char *path, const ocp_sens *s, const char *solution,
                   const char *command);

/* A solution file (mintime.sto of any method) as a starting guess: its
 * t_f, and its states and controls interpolated linearly at any time
 * (queried in increasing order). */
typedef struct ocp_guess {
  kip_sto s;
  int col[OCP_MAXX + OCP_MAXU]; /* the states', then the controls' columns */
  double tf;
  size_t row; /* the last row interval used */
} ocp_guess;
/* Errors name the file (unreadable, a state or control column missing,
 * fewer than two rows). */
int ocp_guess_open(const ocp *p, const char *path, ocp_guess *g);
/* x (nx) and u (nu) at t; either may be NULL. */
void ocp_guess_at(ocp_guess *g, const ocp *p, double t, double *x, double *u);
void ocp_guess_close(ocp_guess *g);

/* Wall-clock seconds since an arbitrary origin. */
double ocp_wall_time(void);
/* Whether outputs record clock readings (wall times): not when
 * SOURCE_DATE_EPOCH is set, the reproducible-builds convention (make demo
 * sets it), so that the same inputs give the same bytes. */
int ocp_records_clock(void);

#endif
