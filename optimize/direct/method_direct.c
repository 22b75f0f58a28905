/* kip-optimize --method direct: a direct method that certifies its answer.
 *
 * Hermite-Simpson collocation with piecewise linear controls, solved by
 * IPOPT (direct_nlp.h says why).  The first mesh (200 intervals for the
 * kip-up) is solved from a kinematically consistent guess with the joint
 * stops smoothed by a decreasing eps (direct_smooth.h); its intervals are
 * then split to at most 2 ms, and refined where the local errors against
 * CVODES are large while the replay misses its tolerance, and at the
 * switches (direct_refine.h), until
 *   - t_f changes by less than 0.1 % between the last two meshes,
 *   - every switch is bracketed by nodes at most switch_h apart, and
 *   - the independent replay (CVODES BDF, rtol 1e-10, controls interpolated
 *     linearly, the exact model) ends within replay_tol of x_f.
 * The local errors against CVODES are measured on every mesh and reported.
 * Each refined mesh is warm-started from the last solution with its
 * multipliers.  The answer is then checked against the necessary conditions
 * of docs/model.md §5.5 (direct_check.h), and the facts go into the
 * header. */
#include "direct_check.h"
#include "direct_guess.h"
#include "direct_mesh.h"
#include "direct_ms.h"
#include "direct_nlp.h"
#include "direct_par.h"
#include "direct_refine.h"
#include "direct_sens.h"
#include "direct_smooth.h"
#include "direct_starts.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_units.h"
#include "problem/methods.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A control is on a limit when within this fraction of the limit range of
 * it: the interior point leaves u - lo = barrier / multiplier, which grows
 * where the switching function passes through zero. */
#define CLASS_FRAC 1e-3

typedef struct direct_cfg {
  int intervals;            /* first mesh */
  int coarse_intervals;     /* the first solve's mesh before it (0: none) */
  int max_iter;             /* IPOPT iterations per mesh */
  int shoot_max_iter;       /* ... per shooting mesh */
  int shoot_first_max_iter; /* ... on the first shooting mesh */
  double nlp_tol;           /* IPOPT's scaled KKT tolerance */
  double constr_tol;        /* defects and limits, unscaled */
  double tf_rel_tol;        /* t_f changes < 0.1 % between meshes */
  double replay_tol;        /* independent replay's terminal error */
  double switch_h;    /* s: ramps of a switching control at most this long */
  double switch_dt;   /* s: switch intervals split down to 2 switch_dt */
  double local_tol;   /* local error per unit tau (state units), at first */
  double h_max;       /* s: longest interval after the first mesh */
  double shoot_h_max; /* s: ... on the second shooting mesh */
  int max_meshes;
  size_t max_nodes;
  /* The kip-up: collocation on the first mesh (stops smoothed), then
   * multiple shooting on the exact model (direct_ms.h) on that mesh and
   * on one twice as fine. */
  int shooting;
  double shoot_rtol, shoot_constr_tol;
  int stall_iters; /* direct_solve_opts.stall_iters on the shooting meshes */
  double stall_rel;
  int threads; /* direct_solve_opts.threads, on every mesh */
} direct_cfg;

/* One thread per online CPU unless --threads says otherwise. */
static int default_threads(const method_opts *o) {
  long n = o->threads > 0 ? o->threads : sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1                        ? 1
         : n > DIRECT_PAR_MAX_THREADS ? DIRECT_PAR_MAX_THREADS
                                      : (int)n;
}

static direct_cfg default_cfg(const ocp *p, const method_opts *o) {
  direct_cfg c;
  c.intervals = o->intervals > 0             ? o->intervals
                : strcmp(p->name, "example") ? 200
                                             : 25;
  /* A quarter of the first mesh, where that is still a fair mesh for the
   * kip-up (the stops' ringing, 0.4 s, over some 12 intervals). */
  c.coarse_intervals =
      direct_smooth_applies(p) && c.intervals >= 100 ? c.intervals / 4 : 0;
  c.max_iter = o->max_iter > 0 ? o->max_iter : 3000;
  c.shoot_max_iter = o->shoot_max_iter > 0 && o->shoot_max_iter < c.max_iter
                         ? o->shoot_max_iter
                         : c.max_iter;
  c.shoot_first_max_iter =
      o->shoot_first_max_iter > 0 && o->shoot_first_max_iter < c.shoot_max_iter
          ? o->shoot_first_max_iter
          : c.shoot_max_iter;
  c.nlp_tol = o->tol > 0 ? o->tol : 1e-9;
  c.constr_tol = 1e-11;
  c.tf_rel_tol = 1e-3;
  /* The replay's tolerance (docs/model.md §7).  The kip-up amplifies local
   * errors some hundredfold over the motion, and its replay error levels
   * off at 5e-4 to 8e-4 (the smoothing of the stops in the NLP, see
   * smooth_eps): a tighter target does not converge. */
  c.replay_tol = 1e-3;
  c.switch_h = 2e-4 * (o->tf > 0 ? o->tf : p->tf_guess);
  c.switch_dt = 0.5 * c.switch_h;
  c.local_tol = 1e-5;
  /* The writer's rows are at most 2 ms apart: with intervals no longer,
   * every row is a node, where the NLP enforces the limits. */
  c.h_max = 2e-3;
  /* The kip-up's second shooting mesh halves the first's intervals (9.3
   * ms on a 1.85 s motion).  Held to 2 ms, every output row was a node
   * (1001 of them), which cost 1.2 s of the default run's 3.0: t_f moved
   * by 1.4e-4 s (7.6e-5 relative; its error bar is 0.023 s), the replay
   * error was 7.7e-5 against 3.6e-5, and a control's largest excess over
   * its limit between nodes (header limit_excess=; the hip's upper limit
   * meeting its cap at 0 inside an interval) 1.45 N m against 3.6.  With
   * the stop-torque bound the state between the nodes must stay within
   * T, which the nodes hold 1e-4 rad inside (ocp_state_bounds): at 5 ms
   * the replay's spring torque went 0.2 ft-lb over 200, so that mesh
   * keeps 2 ms. */
  c.shoot_h_max = isfinite(p->stop_torque_max) ? c.h_max : 5e-3;
  c.max_meshes = 12;
  c.max_nodes = 12000;
  c.shooting = direct_smooth_applies(p);
  /* Each interval integrated by direct_rk (Dormand-Prince 5(4)) at rtol
   * 1e-12: its step sizes follow the state, so the defects carry
   * integration noise that grows with rtol, and IPOPT's line search and
   * the stall rule below need it well under the feasibility certified,
   * 1e-8.  At rtol 1e-10 (max defect 7e-9 at the end) the kip-up's
   * shooting meshes took 2.5 to 3 times the iterations, at 1e-11 1.2 to
   * 2 times; at 1e-12 as many as CVODES Adams at 1e-10 took, each interval
   * some 33 evaluations of the model (24 with its Jacobians) instead of
   * CVODES's 47 and its vector work.  IPOPT's overall (scaled) tolerance
   * cannot be below 1e-8 either: at tol 1e-9 it spent many of its
   * iterations, t_f fixed to ten digits, waiting for the noise to fall. */
  c.shoot_rtol = 1e-12;
  c.shoot_constr_tol = 1e-8;
  /* ... and IPOPT's tol may stay out of reach at that noise: a feasible
   * iterate whose t_f has not moved by 1e-9 relative in 5 iterations is
   * taken as converged (the mesh test asks for 1e-3; the header gives
   * the dual infeasibility it stopped at). */
  c.stall_iters = 5;
  c.stall_rel = 1e-9;
  c.threads = default_threads(o);
  return c;
}

/* ---- the solution the driver writes -----------------------------------------
 */

/* disc: the problem the NLP discretized (the kip-up with smoothed stops),
 * whose collocation rule gives the method's own terminal error. */
static int to_solution(const ocp *p, const ocp *disc, const direct_point *d,
                       ocp_solution *s, int iterations, int converged) {
  ocp_solution_free(s);
  int st = ocp_solution_alloc(s, p, d->n, 1);
  if (st)
    return st;
  for (size_t k = 0; k < d->n; k++)
    s->t[k] = d->tf * d->tau[k];
  memcpy(s->x, d->x, d->n * p->nx * sizeof *s->x);
  memcpy(s->u, d->u, d->n * p->nu * sizeof *s->u);
  double *lam = malloc(d->n * p->nx * sizeof *lam);
  if (!lam)
    return kip_error(KIP_ESYSTEM, "out of memory");
  direct_costates(p, d, lam, s->switching, NULL);
  free(lam);
  s->tf = d->tf;
  double xe[OCP_MAXX];
  s->terminal_error = direct_collocation_forward(disc, d, xe)
                          ? INFINITY
                          : ocp_terminal_error(p, xe);
  s->iterations = iterations;
  s->converged = converged;
  return KIP_OK;
}

/* The independent replay of d: CVODES BDF, rtol 1e-10, as the writer does. */
static int replay_error(const ocp *p, const direct_point *d, double *err) {
  ocp_solution s = {0};
  int st = to_solution(p, p, d, &s, 0, 0);
  double xe[OCP_MAXX];
  if (!st && !(st = ocp_replay(p, &s, 1e-10, xe)))
    *err = ocp_terminal_error(p, xe);
  ocp_solution_free(&s);
  return st;
}

/* ---- refinement
 * --------------------------------------------------------------- */

typedef struct mesh_stats {
  size_t nodes;
  double tf, max_local, replay, seconds, dual_inf;
  int iterations, flagged, stalled;
  direct_refine_count why;
} mesh_stats;

/* Intervals longer than h_max split evenly to at most h_max: the first
 * refinement of the coarse mesh, before events are placed (they move a
 * lot between a coarse and a fine solution).  Returns the number added. */
static int split_long(const direct_point *d, double h_max, double **pts,
                      size_t *npts) {
  size_t n = 0;
  for (size_t k = 0; k + 1 < d->n; k++)
    n += (size_t)ceil(d->tf * (d->tau[k + 1] - d->tau[k]) / h_max - 1e-9) - 1;
  *npts = 0;
  if (!n)
    return KIP_OK;
  if (!(*pts = malloc(n * sizeof **pts)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t k = 0; k + 1 < d->n; k++) {
    double D = d->tau[k + 1] - d->tau[k];
    int m = (int)ceil(d->tf * D / h_max - 1e-9);
    for (int q = 1; q < m; q++)
      (*pts)[(*npts)++] = d->tau[k] + D * q / m;
  }
  return KIP_OK;
}

/* The points the next mesh adds for the reasons rc asks for (see
 * direct_refine.h); *npts = 0 when nothing needs refining. */
static int plan_refinement(const ocp *p, const direct_point *d,
                           const double *err, const int *cls,
                           const direct_refine_cfg *rc, double **pts,
                           size_t *npts, direct_refine_count *why) {
  double *lam = malloc(d->n * p->nx * sizeof *lam);
  double *sw = malloc(d->n * p->nu * sizeof *sw);
  int st = !lam || !sw ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
  if (!st) {
    direct_costates(p, d, lam, sw, NULL);
    st = direct_refine_points(p, d, err, cls, sw, rc, pts, npts, why);
  }
  free(lam);
  free(sw);
  return st;
}

/* Every interval's midpoint. */
static int halve_all(const direct_point *d, double **pts, size_t *npts) {
  free(*pts);
  *npts = d->n - 1;
  if (!(*pts = malloc(*npts * sizeof **pts)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t k = 0; k + 1 < d->n; k++)
    (*pts)[k] = 0.5 * (d->tau[k] + d->tau[k + 1]);
  return KIP_OK;
}

/* ---- certification notes
 * ------------------------------------------------------- */

static void note_arcs(const ocp *p, const direct_point *d, const int *cls,
                      const double *sw, double max_ramp, ocp_notes *notes,
                      int *n_singular) {
  static const char *const name[] = {"lo", "int", "hi"};
  direct_arc arcs[64];
  char key[32], buf[512];
  for (int j = 0; j < p->nu; j++) {
    int na = direct_arcs(p, d, cls, sw, j, max_ramp, 1e-3, arcs, 64);
    size_t len = 0;
    buf[0] = '\0';
    for (int a = 0; a < na && len + 40 < sizeof buf; a++) {
      len += snprintf(buf + len, sizeof buf - len, "%s%s%s %.4f-%.4f",
                      a ? ", " : "", name[arcs[a].cls + 1],
                      arcs[a].cls == 0
                          ? (arcs[a].singular ? "(singular)" : "(interior)")
                          : "",
                      arcs[a].t0, arcs[a].t1);
      *n_singular += arcs[a].cls == 0;
    }
    if (na == 64)
      snprintf(buf + len, sizeof buf - len, ", ...");
    snprintf(key, sizeof key, "arcs_%s", p->u_names[j]);
    ocp_note(notes, key, "%s", buf);
  }
}

static void note_stops(const ocp *p, const double *x, size_t n,
                       ocp_notes *notes) {
  if (strcmp(p->name, "kipup") || !p->model.use_stops)
    return;
  const kip_stops *s = &p->model.stops;
  double th_min = INFINITY, ps_min = INFINITY, ps_max = -INFINITY;
  for (size_t k = 0; k < n; k++) {
    th_min = fmin(th_min, x[k * p->nx + KIP_THETA]);
    ps_min = fmin(ps_min, x[k * p->nx + KIP_PSI]);
    ps_max = fmax(ps_max, x[k * p->nx + KIP_PSI]);
  }
  int touched =
      th_min <= s->theta_lo || ps_min <= s->psi_lo || ps_max >= s->psi_hi;
  ocp_note(notes, "joint_stops",
           "%s: theta min %.4f (stop %.4g), psi %.4f..%.4f (stops %.4g, "
           "%.4g) rad",
           touched ? "TOUCHED" : "not touched", th_min, s->theta_lo, ps_min,
           ps_max, s->psi_lo, s->psi_hi);
}

/* The stop-torque constraint (ocp_state_bounds): for each bounded state,
 * the arcs where it rides its bound and the multipliers' signs there and
 * off it -- a lower bound's multiplier is >= 0 where the bound holds the
 * state, an upper one's <= 0, and both vanish off the bounds
 * (complementarity).  On a bound: within ON_BOUND of it (the interior
 * point leaves a gap of barrier / multiplier); clearly off: beyond
 * OFF_BOUND; between, a node entering or leaving an arc. */
#define ON_BOUND 1e-5  /* rad */
#define OFF_BOUND 1e-3 /* rad */
typedef struct bound_tally {
  int right, on, near, narcs;
  double on_max, off_max;
  char arcs[512];
  size_t len;
} bound_tally;

/* (The end nodes are fixed variables: their multipliers are the boundary
 * conditions', not the bound's.) */
static void tally_bound(const ocp *p, const direct_point *d, int i, int upper,
                        double b, bound_tally *t) {
  size_t k = 1, end = d->n - 1;
  while (k < end) {
    double gap = fabs(d->x[k * p->nx + i] - b), m = d->mx[k * p->nx + i];
    if (gap > ON_BOUND) {
      /* this side's share of z_L - z_U */
      if (gap > OFF_BOUND)
        t->off_max = fmax(t->off_max, upper ? fmax(-m, 0) : fmax(m, 0));
      else
        t->near++;
      k++;
      continue;
    }
    size_t k0 = k;
    for (; k < end && fabs(d->x[k * p->nx + i] - b) <= ON_BOUND; k++) {
      double mk = d->mx[k * p->nx + i];
      t->right += upper ? mk <= 0 : mk >= 0;
      t->on++;
      t->on_max = fmax(t->on_max, fabs(mk));
    }
    t->narcs++;
    if (t->len + 60 < sizeof t->arcs)
      t->len += (size_t)snprintf(t->arcs + t->len, sizeof t->arcs - t->len,
                                 "%s%s %s %.4f-%.4f s", t->len ? ", " : "",
                                 p->x_names[i], upper ? "max" : "min",
                                 d->tf * d->tau[k0], d->tf * d->tau[k - 1]);
  }
}

static void note_state_bounds(const ocp *p, const direct_point *d,
                              ocp_notes *notes) {
  if (!isfinite(p->stop_torque_max))
    return;
  double lo[OCP_MAXX], hi[OCP_MAXX];
  ocp_state_bounds(p, lo, hi);
  bound_tally t = {0};
  for (int i = 0; i < p->nx; i++) {
    if (isfinite(lo[i]))
      tally_bound(p, d, i, 0, lo[i], &t);
    if (isfinite(hi[i]))
      tally_bound(p, d, i, 1, hi[i], &t);
  }
  ocp_note(notes, "stop_torque_bound",
           "%.1f ft-lb (%.1f N m): every stop's spring torque at most that, "
           "imposed as state bounds %.4g rad inside T/K at every node",
           p->stop_torque_max / KIP_FTLB, p->stop_torque_max, OCP_STOP_MARGIN);
  ocp_note(notes, "state_constraint_arcs", "%d: %s", t.narcs,
           t.narcs ? t.arcs : "none (the bound holds with room to spare)");
  ocp_note(notes, "state_constraint_multipliers",
           "%d of %d nodes on a bound (within %.0e rad) with the "
           "multiplier's sign right (lower >= 0, upper <= 0), largest "
           "|multiplier| there %.3g; off the bounds (beyond %.0e rad) the "
           "largest %.3g; %d nodes entering or leaving an arc (IPOPT's z_L - "
           "z_U, in the NLP's scaling)",
           t.right, t.on, ON_BOUND, t.on_max, OFF_BOUND, t.off_max, t.near);
}

static int certify(const ocp *p, const direct_point *d, const direct_cfg *c,
                   const mesh_stats *ms, int nmesh, ocp_notes *notes) {
  size_t n = d->n;
  int nu = p->nu;
  double *lam = malloc(n * p->nx * sizeof *lam);
  double *sw = malloc(n * nu * sizeof *sw), *H = malloc(n * sizeof *H);
  int *cls = malloc(n * nu * sizeof *cls);
  if (!lam || !sw || !H || !cls) {
    free(lam), free(sw), free(H), free(cls);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  direct_costates(p, d, lam, sw, H);
  direct_classify(p, d, CLASS_FRAC, cls);
  double Hmax = 0, Hmean = 0, swmax = 0;
  for (size_t k = 0; k < n; k++)
    Hmax = fmax(Hmax, fabs(H[k]));
  for (size_t k = 0; k + 1 < n; k++)
    Hmean += 0.5 * (H[k] + H[k + 1]) * (d->tau[k + 1] - d->tau[k]);
  for (size_t k = 0; k < n * nu; k++)
    swmax = fmax(swmax, fabs(sw[k]));
  ocp_note(notes, "H_tf",
           "%.3g (H = 1 + lambda^T f at t_f; its mean over the motion "
           "%.3g, max |H| over the nodes %.3g)",
           H[n - 1], Hmean, Hmax);
  int agree, total;
  direct_sign_agreement(p, d, cls, sw, 1e-6 * swmax, &agree, &total);
  int on_limit = 0, inside = 0;
  double sw_inside = 0;
  for (size_t k = 0; k < n * nu; k++) {
    on_limit += cls[k] != 0;
    if (!cls[k]) {
      inside++;
      sw_inside = fmax(sw_inside, fabs(sw[k]));
    }
  }
  ocp_note(notes, "switching_sign_agreement",
           "%d of %d node controls on a limit with |lambda^T B_i| > 1e-6 max "
           "agree in sign (lo: > 0, hi: < 0); %d of %d on a limit in all; "
           "%d inside their limits, max |lambda^T B_i| there %.3g of max "
           "%.3g",
           agree, total, on_limit, (int)(n * nu), inside,
           swmax > 0 ? sw_inside / swmax : 0.0, swmax);
  int n_interior = 0;
  /* Shorter interior runs between two limits are the switch's ramp. */
  double max_ramp = fmax(4 * c->switch_h, 0.01 * d->tf);
  note_arcs(p, d, cls, sw, max_ramp, notes, &n_interior);
  ocp_note(notes, "interior_arcs",
           "%d (arcs longer than %.3g s with a control "
           "inside its limits)",
           n_interior, max_ramp);
  note_stops(p, d->x, d->n, notes);
  note_state_bounds(p, d, notes);
  char buf[512];
  size_t len = 0;
  for (int m = 0; m < nmesh && len + 60 < sizeof buf; m++)
    len += snprintf(buf + len, sizeof buf - len,
                    "%s%zu:%.7g(%d it%s, local %.1e, replay %.1e)",
                    m ? "; " : "", ms[m].nodes, ms[m].tf, ms[m].iterations,
                    ms[m].stalled ? " to t_f stationary" : "", ms[m].max_local,
                    ms[m].replay);
  ocp_note(notes, "mesh_history", "%s", buf);
  free(lam), free(sw), free(H), free(cls);
  return KIP_OK;
}

/* The stop smoothing of the kip-up's NLP (direct_smooth.h): a decreasing
 * eps on the first mesh, each solve warm-started from the last.  The exact
 * stops were tried as a last step and IPOPT then wanders (the kink at
 * nodes near a stop angle), so the collocation's model differs from the
 * exact one by at most K eps ln 2 = 9.4 N m, within about 10 eps = 0.1 rad
 * of a stop angle.  It is only the start of the shooting meshes, which
 * integrate the exact stops, and every check of the answer uses the exact
 * model.  The smoothing ends at the eps of the shooting meshes' Newton
 * model (SHOOT_HESS_EPS), which carries the curvature on from there.
 * (Two more steps, to 0.002 and 4e-4 rad, ended the collocation 4e-6 s
 * nearer the shooting's t_f, and the shooting then took 21 and 30
 * iterations on its meshes instead of 16 and 23, at the same optimum; in
 * the 16-start search they turned one start's iteration limit into the
 * best t_f, 1.853383 s against 1.853439, which no other start found.  A
 * last eps of 1e-4 cost some hundred iterations more.) */
static const double smooth_eps[] = {0.05, 0.01};

/* The shooting meshes' Newton model: the shooting defect's own Hessian
 * would need second-order sensitivities, so IPOPT is given the
 * Hermite-Simpson rule's exact Hessian on the same nodes instead (the two
 * defects agree to the rule's order, and with them their curvature), with
 * the defects and Jacobian the shooting's own, so the answer is the
 * shooting's.  Where an interval crosses a stop, the exact spring's kink
 * bends the shot trajectory's dependence on the variables by K over the
 * crossing, which a rule with the exact stops does not see (no curvature
 * either side of the kink): with it IPOPT diverged.  A spring smoothed
 * over about the angle an interval travels (10 rad/s over 1-10 ms) puts
 * that curvature back.  Against the limited-memory BFGS this took the
 * kip-up's two shooting meshes from 21 and 63-71 iterations to 21 and
 * 50, on the fine mesh at about the same cost an iteration; 0.03 rad did
 * the same, the exact stops did not converge.  With the stop-torque bound
 * (state bounds that hold arcs) it stalled at defects of 4e-8 from a
 * solution file, so bounded problems keep the limited-memory BFGS. */
#define SHOOT_HESS_EPS 0.01 /* rad */
enum { NSMOOTH = sizeof smooth_eps / sizeof smooth_eps[0] };

/* ---- the kip-up by shooting
 * ------------------------------------------------------- */

/* The intervals chained from x0 with d's controls (single shooting by the
 * NLP's own integrator): x_end = x(tf); *max_defect over d's nodes. */
static int shooting_forward(const ocp *p, direct_ms *shoot,
                            const direct_point *d, double *x_end,
                            double *max_defect) {
  int nx = p->nx, nu = p->nu;
  double x[OCP_MAXX], zero[OCP_MAXX] = {0}, def[OCP_MAXX];
  memcpy(x, p->x0, sizeof(double) * nx);
  *max_defect = 0;
  for (size_t k = 0; k + 1 < d->n; k++) {
    double D = d->tau[k + 1] - d->tau[k];
    const double *u0 = d->u + k * nu, *u1 = d->u + (k + 1) * nu;
    int st = direct_ms_defect(shoot, d->x + k * nx, u0, d->x + (k + 1) * nx, u1,
                              d->tf, D, def, NULL);
    for (int i = 0; !st && i < nx; i++)
      *max_defect = fmax(*max_defect, fabs(def[i]));
    if (!st)
      st = direct_ms_defect(shoot, x, u0, zero, u1, d->tf, D, def, NULL);
    if (st)
      return st;
    for (int i = 0; i < nx; i++)
      x[i] = -def[i];
  }
  memcpy(x_end, x, sizeof(double) * nx);
  return KIP_OK;
}

/* The new nodes of fine (a refinement of coarse) get the states coarse's
 * intervals reach there with their own linear controls, which the new
 * nodes' interpolated controls continue exactly: the fine start then has
 * coarse's defects (~1e-9) instead of the cubic Hermite interpolant's
 * (up to 2 where an interval crosses a stop), next to the old optimum.
 * (Not feasible: where a control rides a limit that curves with the state,
 * the interpolated control leaves it between the old nodes, by up to 6 N m
 * on the kip-up.  Moving those controls onto their limits left IPOPT's
 * iterations on the fine mesh as they were, 73 against 71: its
 * limited-memory Hessian, not the start, makes it wander there.) */
static int fill_by_shooting(const ocp *p, direct_ms *shoot,
                            const direct_point *coarse, direct_point *fine) {
  int nx = p->nx, nu = p->nu;
  size_t k = 0;
  for (size_t e = 1; e + 1 < fine->n; e++) {
    while (k + 2 < coarse->n && coarse->tau[k + 1] <= fine->tau[e])
      k++;
    double D = coarse->tau[k + 1] - coarse->tau[k];
    double a = (fine->tau[e] - coarse->tau[k]) / D;
    if (a <= 0 || fine->tau[e] == coarse->tau[k + 1])
      continue; /* an old node */
    int st = direct_ms_state_at(shoot, coarse->x + k * nx, coarse->u + k * nu,
                                coarse->u + (k + 1) * nu, coarse->tf, D, a,
                                fine->x + e * nx);
    if (st)
      return st;
  }
  return KIP_OK;
}

static int shooting_notes(const ocp *p, direct_ms *shoot, const direct_point *d,
                          const direct_cfg *c, const mesh_stats *ms, int nmesh,
                          const char *o_guess, ocp_solution *sol,
                          ocp_notes *notes) {
  double xe[OCP_MAXX], dm, dmc, bv;
  int st = shooting_forward(p, shoot, d, xe, &dm);
  if (st)
    return st;
  /* The method's own error: the boundary conditions hold exactly in the
   * NLP (fixed variables), so what separates its trajectory from a true
   * one is the largest defect.  Chaining the intervals from x0 instead
   * amplifies those 1e-9 defects a few hundredfold by t_f (a replay, noted
   * below, like the independent one). */
  sol->terminal_error = dm;
  direct_residuals(p, d, &dmc, &bv);
  char hessian[160] = "limited-memory Hessian";
  if (!isfinite(p->stop_torque_max))
    snprintf(hessian, sizeof hessian,
             "Newton steps on the Hermite-Simpson rule's exact Hessian on "
             "the same nodes, stops smoothed by %g rad there",
             SHOOT_HESS_EPS);
  ocp_note(
      notes, "transcription",
      "multiple shooting (direct_ms.h): each mesh interval integrated "
      "by Dormand-Prince 5(4) (direct_rk.h) at rtol %.0e on the exact model "
      "and stops, controls linear between nodes (as replayed), "
      "sensitivities by internal differentiation of its steps; t_f "
      "free; NLP by IPOPT 3.11 (MUMPS), %s.  Start: "
      "Hermite-Simpson collocation on the first mesh with the stops "
      "smoothed (to eps = %g rad)",
      c->shoot_rtol, hessian, smooth_eps[NSMOOTH - 1]);
  ocp_note(notes, "tolerances",
           "IPOPT tol %.1g (scaled KKT error), defects %.1g, or a feasible "
           "iterate with t_f unchanged to %.0e for %d iterations; t_f change "
           "< %.1g between the two shooting meshes",
           fmax(c->nlp_tol, c->shoot_constr_tol), c->shoot_constr_tol,
           c->stall_rel, c->stall_iters, c->tf_rel_tol);
  /* (nmesh is 0 when the first shooting mesh failed: a best iterate) */
  if (nmesh > 0)
    ocp_note(notes, "optimality",
             "IPOPT's dual infeasibility at the end %.2g (the Lagrangian's "
             "gradient, scaled; IPOPT divides it by the multipliers' mean "
             "size before comparing it with tol); the last mesh stopped %s",
             ms[nmesh - 1].dual_inf,
             ms[nmesh - 1].stalled ? "by the t_f-stationary rule"
                                   : "at IPOPT's tolerance");
  ocp_note(notes, "nodes", "%zu", d->n);
  ocp_note(notes, "max_defect",
           "%.3g (shooting, state units; the Simpson rule's on the same "
           "nodes %.3g)",
           dm, dmc);
  ocp_note(notes, "bound_violation",
           "%.3g N m (max of lo - u, u - hi at the nodes; <= 0 is inside)", bv);
  ocp_note(notes, "boundary_conditions",
           "x(0) = x0 and x(tf) = xf exactly (fixed NLP variables); "
           "terminal_error is the largest shooting defect; the intervals "
           "chained from x0 with these controls end %.3g from x_f",
           ocp_terminal_error(p, xe));
  if (nmesh > 0)
    ocp_note(notes, "own_replay_error", "%.3g", ms[nmesh - 1].replay);
  ocp_note(notes, "local_minimum",
           "a local minimum, from one start (%s); the problem has others (a "
           "start from steepest descent's solution, --guess, ends "
           "elsewhere), so compare starts with --guess",
           o_guess ? o_guess : "collocation's guess");
  return certify(p, d, c, ms, nmesh, notes);
}

/* tf_sd= and tf_sensitivities=: t_f's error bar from the optimum's
 * costates and multipliers (direct_sens.h). */
static int note_sensitivities(const ocp *p, const direct_point *d,
                              const method_opts *o, ocp_notes *notes) {
  direct_uncertainty u;
  direct_sens s;
  int st = o->uncertainty ? direct_uncertainty_read(o->uncertainty, &u)
                          : (direct_uncertainty_default(&u), KIP_OK);
  if (!st)
    st = direct_sensitivities(p, d, &u, &s);
  if (!st && o->sens)
    *o->sens = s;
  if (!st) {
    direct_sens_notes(&s, d->tf, notes);
    ocp_note(notes, "uncertainty",
             "%s: inertias %g %%, masses %g %%, lengths %g %%, centres of "
             "mass %g %%, limit coefficients and caps %g %%, K %g %% (one "
             "sd each), boundary values in rad and rad/s",
             u.source ? u.source : "the defaults", 100 * u.inertia,
             100 * u.mass, 100 * u.length, 100 * u.cg, 100 * u.limits,
             100 * u.K);
  }
  return st;
}

/* ---- the method
 * ------------------------------------------------------------------ */

static void first_mesh(const ocp *p, const method_opts *o, const direct_cfg *c,
                       direct_point *d) {
  direct_mesh_uniform(d);
  direct_guess(p, o->tf > 0 ? o->tf : p->tf_guess, d);
}

static int solve_mesh_ms(const ocp *p, direct_point *d, const direct_cfg *c,
                         int warm, direct_ms *shoot, const ocp *hess_p,
                         ocp_history *hist, int *iter_total, double wall0,
                         direct_solve_info *info);

static int solve_mesh(const ocp *p, direct_point *d, const direct_cfg *c,
                      int warm, ocp_history *hist, int *iter_total,
                      double wall0, direct_solve_info *info) {
  return solve_mesh_ms(p, d, c, warm, NULL, NULL, hist, iter_total, wall0,
                       info);
}

/* shoot: the shooting meshes' integrator (NULL: collocation); hess_p: the
 * problem whose collocation Hessian stands for the shooting defects'
 * (SHOOT_HESS_EPS). */
static int solve_mesh_ms(const ocp *p, direct_point *d, const direct_cfg *c,
                         int warm, direct_ms *shoot, const ocp *hess_p,
                         ocp_history *hist, int *iter_total, double wall0,
                         direct_solve_info *info) {
  /* A warm start near the last mesh's solution converges in tens of
   * iterations or not at all (IPOPT then wanders): stop it early. */
  int refined = shoot && d->n > (size_t)c->intervals + 1;
  int limit = refined                     ? c->shoot_max_iter
              : shoot                     ? c->shoot_first_max_iter
              : warm && c->max_iter > 400 ? 400
                                          : c->max_iter;
  double tol = shoot ? fmax(c->nlp_tol, c->shoot_constr_tol) : c->nlp_tol;
  direct_solve_opts so = {.max_iter = limit,
                          .tol = tol,
                          .constr_tol =
                              shoot ? c->shoot_constr_tol : c->constr_tol,
                          .exact_hessian = !shoot || hess_p,
                          .hess_p = shoot ? hess_p : NULL,
                          .warm = warm,
                          .hist = hist,
                          .iter_total = iter_total,
                          .wall0 = wall0,
                          .ms = shoot,
                          .stall_iters = shoot ? c->stall_iters : 0,
                          .stall_rel = c->stall_rel,
                          .threads = c->threads,
                          .refined = refined};
  int st = direct_solve(p, d, &so, info);
  return st;
}

/* The first eps on a mesh of c->coarse_intervals from the same guess,
 * then carried onto d's mesh (direct_mesh_insert, multipliers included):
 * from the guess IPOPT needs some 150 iterations whatever the mesh, and on
 * a quarter of the nodes each costs a quarter as much; the first solve on
 * d's mesh then starts next to its optimum. */
static int solve_coarse(const ocp *p, direct_smooth *sm, direct_point *d,
                        const char *guess, const direct_cfg *c,
                        ocp_history *hist, int *iter_total, double wall0,
                        direct_solve_info *info) {
  direct_point cd = {0}, fine = {0};
  int st = direct_point_alloc(&cd, p, (size_t)c->coarse_intervals + 1);
  if (!st) {
    direct_mesh_uniform(&cd);
    st = guess ? direct_guess_file(p, guess, &cd) : direct_guess(p, d->tf, &cd);
  }
  int solved = KIP_ENUMERIC;
  if (!st) {
    direct_smooth_init(sm, p, smooth_eps[0]);
    solved = solve_mesh(&sm->q, &cd, c, 0, hist, iter_total, wall0, info);
    kip_progress("direct: %d intervals, stops smoothed by %g rad: %s, tf "
                 "%.8g s, %d iterations",
                 c->coarse_intervals, smooth_eps[0], info->status_text, cd.tf,
                 info->iterations);
  }
  /* (IPOPT's last iterate too when it failed: the best iterate is that) */
  if (!st && !(st = direct_mesh_insert(p, &cd, d->tau, d->n, &fine))) {
    direct_point_free(d);
    *d = fine;
  }
  direct_point_free(&cd);
  return st ? st : solved;
}

static int solve_first(const ocp *p, direct_smooth *sm, direct_point *d,
                       const char *guess, const direct_cfg *c,
                       ocp_history *hist, int *iter_total, double wall0,
                       direct_solve_info *info) {
  if (!direct_smooth_applies(p))
    return solve_mesh(p, d, c, 0, hist, iter_total, wall0, info);
  int total = 0, coarse = c->coarse_intervals > 0;
  if (coarse) {
    int st = solve_coarse(p, sm, d, guess, c, hist, iter_total, wall0, info);
    if (st)
      return st;
    total += info->iterations;
  }
  for (int e = 0; e < NSMOOTH; e++) {
    direct_smooth_init(sm, p, smooth_eps[e]);
    int st = solve_mesh(&sm->q, d, c, e > 0 || coarse, hist, iter_total, wall0,
                        info);
    total += info->iterations;
    kip_progress("direct: stops smoothed by %g rad: %s, tf %.8g s, %d "
                 "iterations",
                 smooth_eps[e], info->status_text, d->tf, info->iterations);
    if (st)
      return st;
  }
  info->iterations = total;
  return KIP_OK;
}

/* ---- one start, mesh by mesh -------------------------------------------
 */

/* Everything a start carries from mesh to mesh. */
typedef struct direct_run {
  const ocp *p;
  const method_opts *o;
  direct_cfg c;
  ocp_history *hist;
  double wall0;
  direct_point d, best, next; /* the current mesh, the last solved, the next */
  int have_best;
  mesh_stats ms[32];
  int nmesh, iter_total, converged;
  /* The kip-up from a --guess file: the collocation starts from it (on
   * its coarse mesh too), then shooting as from collocation's own guess.
   * (Shooting from the file at once, as before, spent 120-230 iterations
   * on the first shooting mesh where collocation needs about as many at a
   * small part of the cost: the 16-start search took less than half the
   * time this way, with the same best.) */
  const char *guess;
  double local_tol, *err, *pts;
  size_t npts;
  int *cls;
  /* nq: the problem the collocation solves (the kip-up with smoothed
   * stops); shoot: the shooting meshes' integrator, once they begin */
  direct_smooth sm;
  const ocp *nq;
  direct_ms *shoot;
  direct_smooth hs;  /* the shooting meshes' Newton model (SHOOT_HESS_EPS) */
  const ocp *hess_p; /* &hs.q, or NULL: IPOPT's limited-memory BFGS */
  char why[512];     /* why it did not converge, when it did not */
} direct_run;

static int run_init(direct_run *r, const ocp *p, const method_opts *o,
                    ocp_history *hist) {
  memset(r, 0, sizeof *r);
  r->p = p, r->o = o, r->hist = hist;
  r->c = default_cfg(p, o);
  r->wall0 = ocp_wall_time();
  r->local_tol = r->c.local_tol;
  r->nq = direct_smooth_applies(p) ? &r->sm.q : p;
  if (r->c.shooting)
    direct_smooth_init(&r->hs, p, SHOOT_HESS_EPS);
  r->hess_p = r->c.shooting && !isfinite(p->stop_torque_max) ? &r->hs.q : NULL;
  int st = direct_point_alloc(&r->d, p, (size_t)r->c.intervals + 1);
  if (!st)
    first_mesh(p, o, &r->c, &r->d);
  r->guess = o->guess;
  if (!st && o->guess && !r->c.shooting)
    st = kip_error(KIP_EUSAGE, "--guess is for the kip-up");
  if (!st && o->guess)
    st = direct_guess_file(p, o->guess, &r->d);
  return st;
}

/* The current mesh solved; on failure r->why says what IPOPT reported,
 * with a hint where one is likely. */
static int run_solve(direct_run *r, direct_solve_info *info) {
  const ocp *p = r->p;
  int *it = &r->iter_total;
  int st = r->nmesh == 0 ? solve_first(p, &r->sm, &r->d, r->guess, &r->c,
                                       r->hist, it, r->wall0, info)
           : r->shoot ? solve_mesh_ms(p, &r->d, &r->c, r->nmesh > 0, r->shoot,
                                      r->hess_p, r->hist, it, r->wall0, info)
                      : solve_mesh(r->nq, &r->d, &r->c, 1, r->hist, it,
                                   r->wall0, info);
  if (!st)
    return KIP_OK;
  /* Still infeasible on the first mesh: most likely no torque program
   * within the limits reaches the final state (or not from this guess). */
  const char *hint = "";
  if (r->nmesh == 0 && info->infeasible)
    hint = "; the final state looks unreachable within the torque limits";
  else if (info->iteration_limit)
    hint = r->nmesh == 0 && info->max_defect > 1e-3
               ? "; raise --max-iter, or the final state may be "
                 "unreachable within the torque limits"
               : "; raise --max-iter";
  snprintf(r->why, sizeof r->why, "%s%s", kip_error_message(), hint);
  return st;
}

/* The solved mesh's facts (local errors, replay, the controls' classes)
 * into ms[nmesh], and the mesh kept as the best so far. */
static int run_record(direct_run *r, const direct_solve_info *info) {
  const ocp *p = r->p;
  direct_point *d = &r->d;
  free(r->err), free(r->pts), free(r->cls);
  r->pts = NULL;
  r->err = malloc((d->n - 1) * sizeof *r->err);
  r->cls = malloc(d->n * p->nu * sizeof *r->cls);
  if (!r->err || !r->cls)
    return kip_error(KIP_ESYSTEM, "out of memory");
  mesh_stats *m = &r->ms[r->nmesh];
  memset(m, 0, sizeof *m);
  m->nodes = d->n;
  m->tf = d->tf;
  m->iterations = info->iterations;
  m->seconds = info->seconds;
  m->dual_inf = info->dual_inf;
  m->stalled = info->stalled;
  int st = direct_local_errors(p, d, r->err);
  if (!st)
    st = replay_error(p, d, &m->replay);
  if (st)
    return st;
  for (size_t k = 0; k + 1 < d->n; k++)
    m->max_local = fmax(m->max_local, r->err[k]);
  direct_point_free(&r->best);
  if ((st = direct_point_copy(&r->best, p, d)))
    return st;
  r->have_best = 1;
  direct_classify(p, d, CLASS_FRAC, r->cls);
  return KIP_OK;
}

/* next becomes the current mesh. */
static void run_advance(direct_run *r) {
  direct_point_free(&r->d);
  r->d = r->next;
  memset(&r->next, 0, sizeof r->next);
}

/* The kip-up: collocation on the first mesh, then shooting on it and on a
 * finer one; t_f's change between the two shooting meshes is the
 * convergence test.  *stop when that test has been made. */
static int next_shooting_mesh(direct_run *r, const direct_solve_info *info,
                              int *stop) {
  const ocp *p = r->p;
  const direct_cfg *c = &r->c;
  direct_point *d = &r->d;
  const mesh_stats *m = &r->ms[r->nmesh];
  double dtf =
      r->nmesh ? fabs(d->tf - r->ms[r->nmesh - 1].tf) / d->tf : INFINITY;
  kip_progress("direct: mesh %d: %zu nodes, tf %.8g s (change %.2g), %d "
               "IPOPT iterations in %.2f s, max local error %.2g, replay "
               "error %.2g",
               r->nmesh, d->n, d->tf, dtf, info->iterations, info->seconds,
               m->max_local, m->replay);
  ++r->nmesh;
  if (r->nmesh == 3) {
    r->converged = dtf < c->tf_rel_tol;
    if (!r->converged)
      snprintf(r->why, sizeof r->why,
               "t_f changed by %.2g between the two shooting meshes "
               "(tolerance %.1g)",
               dtf, c->tf_rel_tol);
    *stop = 1;
    return KIP_OK;
  }
  if (!r->shoot) /* the same mesh again, by shooting on the exact model */
    return direct_ms_create(&r->shoot, p, c->shoot_rtol);
  /* The second shooting mesh: every interval split to at most
   * shoot_h_max.  Between nodes a linear control can leave limits that
   * curve with the state; the header says by how much (limit_excess=).
   * (Tried and left: a 401-node mesh holding the limits at the 2 ms rows
   * between its nodes, on the integrated state, and the first shooting
   * mesh holding them at the same times, so that its optimum started the
   * second feasibly.  The second mesh still took 55 iterations, each as
   * dear: the rows' limits, with the interval's every variable in their
   * Jacobian, and the integrations stopping at each row cost what the
   * nodes saved; the whole run took 4.3 s against 3.8.) */
  int st = split_long(d, c->shoot_h_max, &r->pts, &r->npts);
  if (!st)
    st = direct_mesh_insert(p, d, r->pts, r->npts, &r->next);
  if (!st)
    st = fill_by_shooting(p, r->shoot, d, &r->next);
  if (!st)
    run_advance(r);
  return st;
}

/* Collocation's refinement (the example problem): first every interval
 * down to h_max; then, while the replay misses its tolerance, the
 * intervals whose local error exceeds local_tol per unit tau (tightened
 * tenfold when none does) and the switch intervals; then the switch
 * intervals alone until bracketed.  (Splitting the stop-crossing intervals
 * as well, or placing nodes beside the estimated switch and crossing
 * times, made the warm starts wander; uniform halving converges only as
 * h^3 here, the stop kinks dominating, and needs four times the nodes.)
 * *stop when converged or given up (r->why says why). */
static int next_collocation_mesh(direct_run *r, const direct_solve_info *info,
                                 int *stop) {
  const ocp *p = r->p;
  const direct_cfg *c = &r->c;
  direct_point *d = &r->d;
  mesh_stats *m = &r->ms[r->nmesh];
  int st = split_long(d, c->h_max, &r->pts, &r->npts);
  if (st)
    return st;
  int need = !r->npts && m->replay > c->replay_tol;
  direct_refine_cfg rc = {need ? r->local_tol : INFINITY, c->switch_dt, 0};
  if (!r->npts && (st = plan_refinement(p, d, r->err, r->cls, &rc, &r->pts,
                                        &r->npts, &m->why)))
    return st;
  if (need && r->npts == 0) {
    r->local_tol *= 0.1;
    rc.local_tol = r->local_tol;
    if ((st = plan_refinement(p, d, r->err, r->cls, &rc, &r->pts, &r->npts,
                              &m->why)))
      return st;
  }
  double dtf =
      r->nmesh > 0 ? fabs(d->tf - r->ms[r->nmesh - 1].tf) / d->tf : INFINITY;
  int done = !need && !r->npts && dtf < c->tf_rel_tol;
  /* Nothing left to refine but t_f not yet seen to settle: halve every
   * interval, the honest check. */
  if (!r->npts && !done && (st = halve_all(d, &r->pts, &r->npts)))
    return st;
  m->flagged = (int)r->npts;
  kip_progress("direct: mesh %d: %zu nodes, tf %.8g s (change %.2g), %d "
               "IPOPT iterations in %.2f s, max local error %.2g, replay "
               "error %.2g; %s %d nodes",
               r->nmesh, d->n, d->tf, dtf, info->iterations, info->seconds,
               m->max_local, m->replay, done ? "done, adding" : "adding",
               done ? 0 : m->flagged);
  r->nmesh++;
  *stop = 1;
  if (done) {
    r->converged = 1;
    return KIP_OK;
  }
  if (r->nmesh == c->max_meshes || r->nmesh == 32) {
    snprintf(r->why, sizeof r->why,
             "mesh refinement did not settle in %d meshes (last t_f change "
             "%.2g, replay error %.2g)",
             r->nmesh, dtf, m->replay);
    return KIP_OK;
  }
  if ((st = direct_mesh_insert(p, d, r->pts, r->npts, &r->next)))
    return st;
  if (r->next.n > c->max_nodes) {
    snprintf(r->why, sizeof r->why,
             "mesh refinement needs more than %zu nodes (last t_f change "
             "%.2g, replay error %.2g)",
             c->max_nodes, dtf, m->replay);
    direct_point_free(&r->next);
    return KIP_OK;
  }
  run_advance(r);
  *stop = 0;
  return KIP_OK;
}

/* The header of a collocation answer (the example problem). */
static int collocation_notes(const direct_run *r, const direct_point *out,
                             ocp_notes *notes) {
  const ocp *p = r->p;
  const direct_cfg *c = &r->c;
  double dm, bv, dme, bve;
  direct_residuals(r->nq, out, &dm, &bv);
  direct_residuals(p, out, &dme, &bve);
  ocp_note(notes, "transcription",
           "Hermite-Simpson collocation, controls linear between nodes (as "
           "replayed), t_f free; NLP by IPOPT 3.11 (MUMPS), exact Hessian "
           "from the model's analytic second derivatives, user scaling");
  ocp_note(notes, "tolerances",
           "IPOPT tol %.1g, constraint violation %.1g; t_f change < %.1g "
           "between meshes; replay error <= %.1g; switches bracketed within "
           "%.2g s",
           c->nlp_tol, c->constr_tol, c->tf_rel_tol, c->replay_tol,
           c->switch_h);
  if (direct_smooth_applies(p))
    ocp_note(notes, "nlp_stops",
             "smoothed in the NLP: K eps ln(1 + exp(s/eps)) for a "
             "penetration s, eps = %g rad (at most %.3g N m from the exact "
             "spring, at the stop angle); every check here and the replay "
             "use the exact stops",
             smooth_eps[NSMOOTH - 1],
             p->model.stops.K * smooth_eps[NSMOOTH - 1] * log(2.0));
  ocp_note(notes, "nodes", "%zu", out->n);
  ocp_note(notes, "max_defect", "%.3g (with the exact stops %.3g)", dm, dme);
  ocp_note(notes, "bound_violation",
           "%.3g N m (max of lo - u, u - hi at the nodes; <= 0 is inside)", bv);
  ocp_note(notes, "boundary_conditions",
           "x(0) = x0 and x(tf) = xf exactly (fixed NLP variables); "
           "terminal_error is the collocation rule (of the NLP's model) "
           "stepped forward from x0 with these controls");
  if (r->nmesh == 0)
    return KIP_OK;
  ocp_note(notes, "max_local_error",
           "%.3g (per interval, collocation vs CVODES rtol 1e-11)",
           r->ms[r->nmesh - 1].max_local);
  ocp_note(notes, "own_replay_error", "%.3g", r->ms[r->nmesh - 1].replay);
  return certify(p, out, c, r->ms, r->nmesh, notes);
}

/* The answer: the last mesh that solved, else IPOPT's last iterate, with
 * its header notes. */
static int run_output(direct_run *r, ocp_solution *sol, ocp_notes *notes) {
  const ocp *p = r->p;
  const direct_point *out = r->have_best ? &r->best : &r->d;
  /* (From a --guess file the smoothed problem nq was never set up; the
   * shooting path measures its own errors on p.) */
  int st = to_solution(p, r->shoot ? p : r->nq, out, sol, r->iter_total,
                       r->converged);
  if (st || out->n <= 1)
    return st;
  if (r->shoot)
    return shooting_notes(p, r->shoot, out, &r->c, r->ms, r->nmesh, r->o->guess,
                          sol, notes);
  return collocation_notes(r, out, notes);
}

static void run_free(direct_run *r) {
  direct_ms_free(r->shoot);
  direct_point_free(&r->d);
  direct_point_free(&r->best);
  direct_point_free(&r->next);
  free(r->err), free(r->pts), free(r->cls);
}

int direct_from_start(const ocp *p, const method_opts *o, ocp_solution *sol,
                      ocp_history *hist, ocp_notes *notes) {
  direct_run r;
  int st = run_init(&r, p, o, hist);
  while (!st && !r.converged) {
    direct_solve_info info;
    int stop = 0;
    if (run_solve(&r, &info))
      break;
    st = run_record(&r, &info);
    if (!st)
      st = r.c.shooting ? next_shooting_mesh(&r, &info, &stop)
                        : next_collocation_mesh(&r, &info, &stop);
    if (stop)
      break;
  }
  if (!st)
    st = run_output(&r, sol, notes);
  if (!st && r.converged && !strcmp(p->name, "kipup"))
    st = note_sensitivities(p, &r.best, o, notes);
  int converged = r.converged, have_best = r.have_best;
  char why[512];
  snprintf(why, sizeof why, "%s", r.why);
  run_free(&r);
  if (st)
    return st;
  if (!converged)
    return kip_error(KIP_ENUMERIC, "direct: %s%s",
                     why[0] ? why : "did not converge",
                     have_best ? "" : "; no mesh solved");
  return KIP_OK;
}
