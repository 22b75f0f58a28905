/* sd_core: what the three steepest-descent formulations (thesis 3.8) share.
 *
 * A trajectory is a uniform grid of n intervals on [0, t_f] (t = a tau
 * with tau uniform, a = t_f), the applied controls at the n+1 nodes, and
 * the states and rates the forward pass produced there.  Between nodes the
 * control is LINEAR in time, exactly as ocp_replay and the output writer
 * interpolate it, so the method's own terminal error is the replay's up to
 * the forward integrator's error (stated and measured, see sd_forward).
 *
 * The limits are enforced node by node in the forward pass: the value a
 * node applies is decided from the state AT that node (clipped to
 * S_lo(x_k), S_hi(x_k), or following a constraint), which the pass finds
 * by predicting the end state, integrating, and integrating once more with
 * the value taken at the state reached (the control of an interval depends
 * on the state at its end only through the limits, a weak coupling: the
 * correction gains about five digits).
 *
 * The backward pass integrates the influence functions (adjoint) with
 * CVODES, from t_f to 0, through the stored forward trajectory (cubic
 * Hermite in the states, linear in the controls). */
#ifndef SD_CORE_H
#define SD_CORE_H

#include "problem/ocp.h"

/* Node classification of one control: on its lower limit, free, on its
 * upper limit. */
enum { SD_LO = -1, SD_FREE = 0, SD_HI = 1 };

/* How the forward pass sets a node's control from its candidate value v. */
enum {
  SD_RULE_CLIP = 0, /* clip(v, lo(x), hi(x)): Formulation 2, free nodes */
  SD_RULE_LO,       /* follow the lower limit lo(x) (constrained arc) */
  SD_RULE_HI,       /* follow the upper limit hi(x) */
  SD_RULE_FRACTION, /* lo + v (hi - lo), v in [0, 1]: torque programs */
  SD_RULE_LO_OFF,   /* clip(lo(x) + v): a node leaving its lower limit by
                       v, measured from where the limit is now, so that
                       the pass is smooth in v and agrees to first order
                       with the adjoint that lets the arc follow S(x) */
  SD_RULE_HI_OFF    /* clip(hi(x) + v), v <= 0 to leave */
};

/* Reconstructed or tuning inputs: every one has a default (sd_params_init)
 * and can be overridden by kip-optimize --sd "key=value,key=value"
 * (--intervals and --tol set n and err_tol); the values used go into the
 * output header (sd_params). */
typedef struct sd_params {
  int n;           /* intervals of the grid */
  double K0;       /* weight of a^2 (s^-2) in Formulations 2, 3 */
  double K;        /* starting weight of the terminal errors */
  double K_max;    /* continuation stops here */
  double K_factor; /* continuation: K *= K_factor when the error stalls */
  double du0;      /* N m: size of the first control step (sets W) */
  double da0;      /* s: size of the first plain-gradient t_f step */
  double b0;       /* influence step: first b = b0 2 K0 */
  double grow;     /* step 9: W, b /= grow after a success */
  double shrink;   /* step 9: W, b *= shrink after a failure */
  double err_tol;  /* target max terminal error (rad, rad/s) */
  double settle;   /* relative t_f change that counts as settled */
  int settle_iter; /* ... over this many accepted iterations */
  double e1;       /* Formulation 1: decrement fraction e_i */
  double rtol_b;   /* CVODES relative tolerance, backward pass */
  int gradient;    /* 1: the plain gradient step (no influence matrix) */
  int soc;         /* 1: second-order correction of each trial */
  int from_sd2;    /* sd3: 1 (default) runs sd2 to convergence first and
                      goes on from its solution, as the thesis verified
                      Formulation 2 by 3; 0 starts from the guess */
  int sx;          /* sd2: 1 adds the limits' shift f_u dS/dx on the arcs
                      that follow a limit to the adjoint (as sd3 does) */
  int max_iter;    /* default iteration limit */
  char guess[256]; /* kip-up initial guess: a torque program file, or a
                      solution (.sto) */
} sd_params;

/* Defaults for the problem; then the overrides "key=value,..." (may be
 * NULL). */
int sd_params_init(sd_params *sp, const ocp *p, const char *method,
                   const char *overrides);
/* One line "key=value ..." of all parameters, for the header. */
void sd_params_describe(const sd_params *sp, char *out, size_t cap);

typedef struct sd_traj {
  const ocp *p;
  int n; /* intervals; n + 1 nodes */
  int nx, nu;
  double tf;        /* s (= the scale a of Formulations 2, 3) */
  double *u;        /* (n+1)*nu applied controls */
  signed char *arc; /* (n+1)*nu SD_LO / SD_FREE / SD_HI */
  double *x, *f;    /* (n+1)*nx states and rates dx/dt at the nodes */
  double *lo, *hi;  /* (n+1)*nu limits at the nodes */
  double max_fix;   /* largest end-value correction (relative to the
                       range between the limits) of the last pass */
  long rhs_evals;   /* of the last forward pass */
  int refits;       /* intervals integrated again to meet the limits */
} sd_traj;

int sd_traj_alloc(sd_traj *T, const ocp *p, int n);
void sd_traj_free(sd_traj *T);
int sd_traj_copy(sd_traj *dst, const sd_traj *src); /* same size */
/* Resize to n intervals, keeping nothing (sd1 changes the length). */
int sd_traj_resize(sd_traj *T, int n);

double sd_node_time(const sd_traj *T, int k);

/* Forward pass from x0 over [0, tf]: node k's control from rule[k*nu+i]
 * and v[k*nu+i].  Dormand-Prince 5(4) with error control inside each
 * interval (local error < 1e-11 (1 + |x_j|) per step, RK_TOL in
 * sd_core.c) on the piecewise-linear control, which is smooth within an
 * interval; the error at t_f is measured against CVODES by sd_verify.
 * Fails (KIP_ENUMERIC) on a non-finite state. */
int sd_forward(sd_traj *T, double tf, const signed char *rule, const double *v);

/* The terminal error vector xi = x(tf) - xf and max |xi_i|. */
double sd_terminal(const sd_traj *T, double *xi);

/* Backward pass: the influence functions.  ncol adjoint columns (1 for
 * the cost gradient of Formulations 2, 3; nx for R(t) of Formulation 1),
 * lam_end (nx*ncol, column-major: column c is lam_end[c*nx .. ]) at t_f,
 *   lam' = -(f_x + sum_i delta_i f_ui dS_i/dx)^T lam,
 * when with_constraint: delta_i = the interpolation weight of the ends of
 * the interval that follow a limit of u_i (node classes of T), else 0.
 * lam_nodes ((n+1)*nx*ncol) receives lam at the nodes; when mu is not
 * NULL, *mu = integral_0^tf lam^T f dt (column 0), which gives the
 * gradient with respect to t_f in the scaled problem.  CVODES Adams with
 * fixed-point iteration at rtol, atol rtol * max|lam_end|. */
int sd_backward(const sd_traj *T, int ncol, const double *lam_end,
                int with_constraint, double rtol, double *lam_nodes,
                double *mu);

/* Independent check of the forward pass: CVODES BDF at rtol on the same
 * piecewise-linear control (ocp_replay); returns max_i |x_i - x_i^pass| at
 * t_f in *diff and the replayed terminal error in *err. */
int sd_verify(const sd_traj *T, double rtol, double *diff, double *err);

/* Fill the method's ocp_solution from a trajectory (switching = lam^T B_i
 * at the nodes when lam is not NULL, one adjoint column). */
int sd_export(const sd_traj *T, const double *lam, int iterations,
              int converged, ocp_solution *sol);

/* The arcs of control i, "lo 0.000-0.410, free 0.410-0.452, hi ... s"
 * (cut with "..." where cap is reached). */
void sd_arc_summary(const sd_traj *T, int i, char *out, size_t cap);
/* Number of class changes (switches plus corners) of control i. */
int sd_arc_changes(const sd_traj *T, int i);
/* One note per control, "arcs_u1" ...: its arcs and how many changes. */
void sd_note_arcs(const ocp *p, const sd_traj *T, ocp_notes *notes);

/* Initial guess: the rule and value arrays for a forward pass of n
 * intervals, and the final time.  Example: u = 0 (a poor guess, as in the
 * thesis's Figure 12).  Kip-up: the torque program sp->guess (fractions
 * of the range between the limits, piecewise constant in time), stretched
 * to tf; if the file cannot be read, level 0.5 everywhere (noted).  A
 * guess ending in .sto is a solution (mintime.sto of any method): its
 * controls, interpolated linearly at the nodes, clipped to the limits as
 * the forward pass goes, and its t_f replaces *tf (an unreadable one is an
 * error: it was asked for by name). */
int sd_initial_guess(const ocp *p, const sd_params *sp, int n, double *tf,
                     signed char *rule, double *v, char *what, size_t cap);

#endif
