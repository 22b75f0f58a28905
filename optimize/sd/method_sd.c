/* kip-optimize --method sd1|sd2|sd3: the steepest-descent methods of
 * thesis Section 3.8 (Bryson-Denham, Bryson-Ho).  sd1 is in sd_f1.c.
 *
 * Formulations 2 and 3: t = a tau, a = t_f (da/dtau = 0), the controls a
 * function of tau (node values held when a changes), and the cost
 *   J = K0 a^2 + sum_i K_i (xi_i + mu_i)^2,   xi = x(t_f) - x_f
 * (mu = 0 is the thesis's cost; the shifts mu are the continuation below).
 * Its gradient comes from the adjoint lam = R m, m = 2 K (xi + mu), R(t)
 * the influence-function matrix (sd_infl.h, backward CVODES pass):
 *   dJ/du(t) = f_u^T lam,   dJ/da = 2 K0 a + g^T m,
 *   g = dx(t_f)/da = (1/a) int_0^tf R^T f dt.
 * The step minimizes the first-order model of J with the quadratic step
 * penalty of 3.8.13, (1/2) int W du^2 dt + (1/2) b da^2:
 *   du = -W^-1 f_u^T R nu,   da = -(2 K0 a + g^T nu) / (2 K0 + b),
 *   [ (2K)^-1 + IM/W + g g^T/(2 K0 + b) ] nu = xi + mu - g 2 K0 a/(2 K0 + b),
 * IM = int R^T f_u f_u^T R dt over the nodes the step can move.  With the
 * terminal errors linearized (nu above) this is the Bryson-Ho step with the
 * multiplier of eq. 3.8.18 in penalty form; `gradient=1` takes the plain
 * steepest-descent step nu = m (du = -W^-1 dJ/du, da = -b^-1 dJ/da), which
 * the thesis's text describes literally: it converges on the example but
 * crawls on the kip-up, whose influence matrix has a condition number
 * ~1e7 (~1e11 near the solution).  Each trial gets a second-order
 * correction (pen_correct).
 *
 * sd2: every node improvable; the new controls clipped to S_lo(x) <= u <=
 * S_hi(x) on the next forward pass ("set equal to its limit, the
 * constraint function on the subarc").  The adjoint carries the limits'
 * shift with the state on the arcs that follow a limit (sx=1, default):
 * "as if unconstrained" taken literally (sx=0) gives a direction that is
 * no descent direction at all on the kip-up, whose limits depend strongly
 * on theta and psi.  sd3: improvements only on free arcs and at junctions,
 * corner points regenerated in the forward pass (sd_arcs.h); by default it
 * starts from the converged sd2 solution, as the thesis verified
 * Formulation 2 by Formulation 3 (from_sd2=0: from the initial guess).
 *
 * Step control (3.8.1 step 9, reconstructed where the OCR stops): a step
 * that does not lower J is retried from the same nominal with W and b
 * multiplied by `shrink`; an accepted step divides them by `grow`.
 * Continuation, whenever t_f and J have settled: the targets are shifted
 * by the error left, mu += xi (the method of multipliers), or, when the
 * error has not fallen to a quarter since the last shift, K grows by
 * K_factor (up to K_max).  Converged: settled over 4 settle_iter
 * iterations with max |xi_i| <= err_tol. */
#include "kip_cli.h"
#include "kip_error.h"
#include "problem/methods.h"
#include "sd_arcs.h"
#include "sd_core.h"
#include "sd_infl.h"
#include "sd_method.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  const ocp *p;
  sd_params sp;
  sd_traj nom, trial;
  sd_infl inf;
  signed char *rule;
  double *v, *du;
  unsigned char *mask, *base;
  double K, W, b;
  double mu[OCP_MAXX]; /* shifts of the terminal targets (multipliers) */
  double cost, err, xi[OCP_MAXX];
  double cond; /* of the last nu system */
  int formulation;
} pen_run;

static double pen_cost(const pen_run *r, const sd_traj *T, double *err,
                       double *xi) {
  double e = sd_terminal(T, xi), J = r->sp.K0 * T->tf * T->tf;
  for (int j = 0; j < T->nx; j++)
    J += r->K * (xi[j] + r->mu[j]) * (xi[j] + r->mu[j]);
  if (err)
    *err = e;
  return J;
}

static double max_abs(const double *a, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; i++)
    m = fmax(m, fabs(a[i]));
  return m;
}

/* t_f and J settled over the last w iterations (see pen_method). */
static int settled_over(const double *tf_hist, const double *J_hist, int iter,
                        int since, int w, double settle, double cost) {
  return iter - since >= 2 * w &&
         fabs(tf_hist[iter] - tf_hist[iter - w]) < settle * tf_hist[iter] &&
         J_hist[iter - w] - J_hist[iter] < 10 * settle * cost;
}

static void pen_free(pen_run *r) {
  sd_traj_free(&r->nom);
  sd_traj_free(&r->trial);
  sd_infl_free(&r->inf);
  free(r->rule);
  free(r->v);
  free(r->du);
  free(r->mask);
  free(r->base);
}

static int pen_setup(pen_run *r, const ocp *p, const method_opts *o,
                     int formulation, ocp_notes *notes) {
  memset(r, 0, sizeof *r);
  r->p = p;
  r->formulation = formulation;
  int st =
      sd_params_init(&r->sp, p, formulation == 2 ? "sd2" : "sd3", o->sd_params);
  if (st)
    return st;
  if (o->intervals > 0)
    r->sp.n = o->intervals;
  if (o->tol > 0)
    r->sp.err_tol = o->tol;
  int n = r->sp.n, nu = p->nu, nx = p->nx;
  size_t N = (size_t)n + 1;
  if ((st = sd_traj_alloc(&r->nom, p, n)) ||
      (st = sd_traj_alloc(&r->trial, p, n)) ||
      (st = sd_infl_alloc(&r->inf, n, nx, nu)))
    return st;
  r->rule = malloc(N * nu);
  r->v = malloc(N * nu * sizeof *r->v);
  r->du = malloc(N * nu * sizeof *r->du);
  r->mask = malloc(N * nu);
  r->base = malloc(N * nu);
  if (!r->rule || !r->v || !r->du || !r->mask || !r->base)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double tf = o->tf > 0 ? o->tf : p->tf_guess;
  char what[512];
  if ((st = sd_initial_guess(p, &r->sp, n, &tf, r->rule, r->v, what,
                             sizeof what)))
    return st;
  ocp_note(notes, "initial_guess", "%s", what);
  if ((st = sd_forward(&r->nom, tf, r->rule, r->v)))
    return st;
  r->K = r->sp.K;
  r->cost = pen_cost(r, &r->nom, &r->err, r->xi);
  return KIP_OK;
}

/* nu and da for the current W, b over the nodes in r->mask. */
static int pen_nu(pen_run *r, double *nu_, double *da) {
  const sd_traj *T = &r->nom;
  int nx = T->nx;
  double a = T->tf, K0 = r->sp.K0;
  const double *g = r->inf.g;
  if (r->sp.gradient) {
    for (int j = 0; j < nx; j++)
      nu_[j] = 2 * r->K * (r->xi[j] + r->mu[j]);
    double ga = 2 * K0 * a;
    for (int j = 0; j < nx; j++)
      ga += g[j] * nu_[j];
    *da = -ga / r->b;
    return KIP_OK;
  }
  double A[OCP_MAXX * OCP_MAXX], rhs[OCP_MAXX], d = 2 * K0 + r->b;
  sd_infl_gram(T, &r->inf, r->mask, r->W, A);
  for (int i = 0; i < nx; i++) {
    for (int j = 0; j < nx; j++)
      A[i * nx + j] += g[i] * g[j] / d;
    A[i * nx + i] += 1 / (2 * r->K);
    rhs[i] = r->xi[i] + r->mu[i] - g[i] * 2 * K0 * a / d;
  }
  int st = sd_spd_solve(nx, A, rhs, nu_, &r->cond);
  if (st)
    return st;
  double gn = 0;
  for (int j = 0; j < nx; j++)
    gn += g[j] * nu_[j];
  *da = -(2 * K0 * a + gn) / d;
  return KIP_OK;
}

/* -c^T nu / W: the change of control i at node k (q = k nu + i). */
static double pen_du(const pen_run *r, size_t q, const double *nu_) {
  const double *c = r->inf.c + q * r->nom.nx;
  double s = 0;
  for (int j = 0; j < r->nom.nx; j++)
    s += c[j] * nu_[j];
  return -s / r->W;
}

/* The step for the current W, b: du (zero off the mask) and da, with the
 * mask refined to the nodes the step can move (sd_infl_refine_mask). */
static int pen_step(pen_run *r, const unsigned char *base, double *da) {
  const sd_traj *T = &r->nom;
  size_t N = ((size_t)T->n + 1) * T->nu;
  double nu_[OCP_MAXX];
  memcpy(r->mask, base, N);
  for (int round = 0; round < 6; round++) {
    int st = pen_nu(r, nu_, da);
    if (st)
      return st;
    if (r->sp.gradient || !sd_infl_refine_mask(T, &r->inf, base, nu_, r->mask))
      break;
  }
  for (size_t q = 0; q < N; q++)
    r->du[q] = base[q] ? pen_du(r, q, nu_) : 0;
  return KIP_OK;
}

/* Second-order correction of a trial (as in SQP): the step was planned on
 * the terminal errors linearized, xi + C du + g da; a tangent step along
 * the terminal manifold overshoots it quadratically, which at a large K
 * costs more than the step gains, so that only tiny steps would pass.  The
 * nonlinear remainder d = xi_trial - xi_predicted is removed by the least
 * W-norm change over the same nodes with the nominal's influence
 * functions, du_c = -W^-1 C^T IM^-1 d, added to the candidate (one more
 * forward pass, no backward pass). */
static int pen_correct(pen_run *r, double da, const double *xi_trial) {
  const sd_traj *T = &r->nom;
  int nx = T->nx, nu = T->nu;
  size_t N = ((size_t)T->n + 1) * nu;
  double H = T->tf / T->n, d[OCP_MAXX], A[OCP_MAXX * OCP_MAXX], nu_[OCP_MAXX],
         cond, tr = 0;
  for (int j = 0; j < nx; j++)
    d[j] = xi_trial[j] - r->xi[j] - r->inf.g[j] * da;
  for (size_t q = 0; q < N; q++) {
    if (!r->mask[q])
      continue;
    double w = q < (size_t)nu || q >= N - nu ? H / 2 : H;
    for (int j = 0; j < nx; j++)
      d[j] -= w * r->inf.c[q * nx + j] * r->du[q];
  }
  sd_infl_gram(T, &r->inf, r->mask, r->W, A);
  for (int j = 0; j < nx; j++)
    tr += A[j * nx + j];
  for (int j = 0; j < nx; j++)
    A[j * nx + j] += 1e-10 * tr;
  int st = sd_spd_solve(nx, A, d, nu_, &cond);
  if (st)
    return st;
  for (size_t q = 0; q < N; q++)
    if (r->mask[q])
      r->v[q] += pen_du(r, q, nu_);
  return KIP_OK;
}

/* How far the nominal is from stationary at this K: the part of dJ/du
 * that a step could follow (all of it on free nodes; on a limit only the
 * part pointing inside), relative to all of it, in the L2 norm over the
 * nodes. */
static double pen_pgrad_ratio(const pen_run *r) {
  const sd_traj *T = &r->nom;
  int nx = T->nx;
  size_t N = ((size_t)T->n + 1) * T->nu;
  double m[OCP_MAXX], all = 0, part = 0;
  for (int j = 0; j < nx; j++)
    m[j] = 2 * r->K * (r->xi[j] + r->mu[j]);
  for (size_t q = 0; q < N; q++) {
    const double *c = r->inf.c + q * nx;
    double g = 0;
    for (int j = 0; j < nx; j++)
      g += c[j] * m[j];
    double pg = T->arc[q] == SD_LO   ? fmin(g, 0)
                : T->arc[q] == SD_HI ? fmax(g, 0)
                                     : g;
    all += g * g;
    part += pg * pg;
  }
  return all > 0 ? sqrt(part / all) : 0;
}

/* The rules and candidate values of the next forward pass. */
static void pen_candidate(pen_run *r) {
  const sd_traj *T = &r->nom;
  size_t N = ((size_t)T->n + 1) * T->nu;
  if (r->formulation == 2) {
    /* "When the computed control violated a constraint in a subarc it was
     * set equal to its limit, the constraint function on the subarc": a
     * node on a limit moves by du from the limit at the new state (so it
     * stays on S(x) when du points out, and the pass is a smooth function
     * of the step); a free node moves to u + du, clipped if that crosses
     * a limit. */
    for (size_t q = 0; q < N; q++) {
      signed char a = T->arc[q];
      r->rule[q] = a == SD_LO   ? SD_RULE_LO_OFF
                   : a == SD_HI ? SD_RULE_HI_OFF
                                : SD_RULE_CLIP;
      /* the offset from the limit the nominal has (within the band) is
       * kept, so that a zero step reproduces the nominal exactly */
      r->v[q] = r->du[q] + (a == SD_LO   ? T->u[q] - T->lo[q]
                            : a == SD_HI ? T->u[q] - T->hi[q]
                                         : T->u[q]);
    }
  } else {
    sd_arcs_candidate(T, r->du, r->rule, r->v);
  }
}

/* The adjoint of the cost at the nodes, normalized as the costate of the
 * minimum-time problem: H = 1 + lam^T f vanishes along an optimal
 * trajectory, so lam is scaled to make the mean of lam^T f over the nodes
 * -1 (at a converged penalty solution lam_J^T f is nearly constant). */
static void pen_costate(const pen_run *r, double *lam) {
  const sd_traj *T = &r->nom;
  int nx = T->nx;
  double m[OCP_MAXX], mean = 0;
  for (int j = 0; j < nx; j++)
    m[j] = 2 * r->K * (r->xi[j] + r->mu[j]);
  for (int k = 0; k <= T->n; k++) {
    sd_infl_lambda(&r->inf, k, m, lam + k * nx);
    for (int j = 0; j < nx; j++)
      mean += lam[k * nx + j] * T->f[k * nx + j] / (T->n + 1);
  }
  double s = mean < 0 ? -1 / mean : 1;
  for (int q = 0; q < (T->n + 1) * nx; q++)
    lam[q] *= s;
}

/* ---- the iteration, step by step ------------------------------------------
 */

/* The loop's bookkeeping, beside the run's state in pen_run. */
typedef struct pen_loop {
  const char *name; /* "sd2" or "sd3" */
  int formulation;  /* the one asked for (r.formulation: the one running) */
  size_t N;         /* control values: (n + 1) nu */
  int max_iter, iter, converged, rejected, raised, shifts, forced;
  int last_raise, last_conv, sd2_iters, feasible_kept;
  int n_fwd, n_bwd, nmask;
  double err_at_shift, sd2_tf, last_step, time_bwd, time_fwd, cond_max, pgr;
  double wall0;
  double *tf_hist, *J_hist; /* per iteration, for the settling tests */
} pen_loop;

/* W and b make the first plain-gradient steps du0 and da0. */
static void pen_first_weights(pen_run *r, const pen_loop *L) {
  int nx = r->p->nx;
  double gm = 0, ga = 2 * r->sp.K0 * r->nom.tf;
  for (size_t q = 0; q < L->N; q++) {
    double s = 0;
    for (int j = 0; j < nx; j++)
      s += r->inf.c[q * nx + j] * 2 * r->K * (r->xi[j] + r->mu[j]);
    gm = fmax(gm, fabs(s));
  }
  for (int j = 0; j < nx; j++)
    ga += r->inf.g[j] * 2 * r->K * (r->xi[j] + r->mu[j]);
  r->W = gm > 0 ? gm / r->sp.du0 : 1;
  /* The plain gradient step in a is da0; the influence-function step
   * starts at b = b0 (2 K0), a fraction 1/(1 + b0) of the Newton step
   * in a.  (Scaling b with the first gradient, as for W, freezes t_f:
   * that gradient is all terminal error.) */
  r->b = r->sp.gradient ? (fabs(ga) > 0 ? fabs(ga) / r->sp.da0 : 1)
                        : r->sp.b0 * 2 * r->sp.K0;
}

/* The backward pass at the nominal, and the nodes the step may move. */
static int pen_backward(pen_run *r, pen_loop *L) {
  double t0 = ocp_wall_time();
  int st = sd_infl_compute(&r->nom, r->formulation == 3 || r->sp.sx,
                           r->sp.rtol_b, &r->inf);
  L->time_bwd += ocp_wall_time() - t0;
  L->n_bwd++;
  if (st)
    return st;
  L->pgr = pen_pgrad_ratio(r);
  if (r->formulation == 3)
    L->nmask = sd_arcs_mask(&r->nom, r->base);
  else
    memset(r->base, 1, L->N), L->nmask = (int)L->N;
  if (L->iter == 0)
    pen_first_weights(r, L);
  return KIP_OK;
}

/* One trial: the step at the present W and b, its forward pass (with the
 * second-order correction) and its cost; the trial becomes the nominal if
 * it lowers J.  W and b shrink after a failure and grow after a success. */
static int pen_try(pen_run *r, pen_loop *L, int *accepted) {
  double da;
  int st = pen_step(r, r->base, &da);
  if (st)
    return st;
  L->cond_max = fmax(L->cond_max, r->cond);
  pen_candidate(r);
  double tf = fmax(r->nom.tf + da, 0.5 * r->nom.tf);
  double t0 = ocp_wall_time();
  int fst = sd_forward(&r->trial, tf, r->rule, r->v);
  if (!fst && !r->sp.gradient && r->sp.soc) {
    double xt[OCP_MAXX];
    sd_terminal(&r->trial, xt);
    if (!pen_correct(r, tf - r->nom.tf, xt)) {
      fst = sd_forward(&r->trial, tf, r->rule, r->v);
      L->n_fwd++;
    }
  }
  L->time_fwd += ocp_wall_time() - t0;
  L->n_fwd++;
  double err = INFINITY, xi[OCP_MAXX];
  double J = fst ? INFINITY : pen_cost(r, &r->trial, &err, xi);
  if (J < r->cost) {
    *accepted = 1;
    L->last_step = 0;
    for (size_t q = 0; q < L->N; q++)
      L->last_step = fmax(L->last_step, fabs(r->trial.u[q] - r->nom.u[q]));
    sd_traj_copy(&r->nom, &r->trial);
    r->cost = J;
    r->err = err;
    memcpy(r->xi, xi, sizeof xi);
    r->W /= r->sp.grow;
    r->b /= r->sp.grow;
  } else {
    L->rejected++;
    r->W *= r->sp.shrink;
    r->b *= r->sp.shrink;
  }
  return KIP_OK;
}

/* No step lowers J: the nominal is stationary at these weights and targets
 * as far as the step control can resolve (the predicted decrease goes to
 * rounding level), so it counts as settled.  Twice in a row, with a
 * continuation step between, is a stall. */
static int pen_no_descent(pen_run *r, pen_loop *L, int accepted) {
  if (!accepted && L->forced)
    return kip_error(KIP_ENUMERIC,
                     "%s: no step lowers the cost any more (W = %.3g, "
                     "b = %.3g after 40 reductions), also after a "
                     "continuation step: stalled at t_f %.5g s, terminal "
                     "error %.3g",
                     L->name, r->W, r->b, r->nom.tf, r->err);
  L->forced = !accepted;
  if (L->forced) {
    /* back to the step sizes of before the failed reductions */
    for (int t = 0; t < 40; t++) {
      r->W /= r->sp.shrink;
      r->b /= r->sp.shrink;
    }
  }
  return KIP_OK;
}

/* The iterate's record: the first one meeting the boundary conditions
 * (Figure 14), the history row, progress. */
static int pen_record(pen_run *r, pen_loop *L, const method_opts *o,
                      ocp_history *hist) {
  int st = KIP_OK;
  if (o->feasible && !L->feasible_kept && r->err <= r->sp.err_tol) {
    if ((st = sd_export(&r->nom, NULL, L->iter, 0, o->feasible)))
      return st;
    L->feasible_kept = 1;
  }
  L->tf_hist[L->iter] = r->nom.tf;
  L->J_hist[L->iter] = r->cost;
  st = ocp_history_add(hist, L->iter, r->nom.tf, r->err, r->cost, L->last_step,
                       ocp_wall_time() - L->wall0);
  if (o->verbose && (L->iter % 10 == 0 || L->iter < 5))
    kip_progress("%s: iter %d  tf %.6f  err %.3e  J %.8g  K %.3g  W %.3g  "
                 "b %.3g  step %.3g  cond %.3g  free %d  pgrad %.3g",
                 L->name, L->iter, r->nom.tf, r->err, r->cost, r->K, r->W, r->b,
                 L->last_step, r->cond, L->nmask, L->pgr);
  return st;
}

/* Continuation (method of multipliers on the penalty): shift the targets by
 * the error left, mu += xi, so that the minimum of K0 a^2 + K |xi + mu|^2
 * moves to xi = 0 without K growing without bound (a large K makes the
 * steps along the terminal manifold tiny: a tangent step raises xi
 * quadratically, at K times the cost).  If the error did not fall to a
 * quarter since the last shift, K grows by K_factor instead (keeping the
 * multiplier 2 K mu). */
static int pen_continue(pen_run *r, pen_loop *L, const method_opts *o) {
  int nx = r->p->nx;
  int stuck = r->err > r->sp.err_tol && r->err > 0.25 * L->err_at_shift;
  int grow_K = stuck && r->K < r->sp.K_max;
  if (stuck && !grow_K)
    /* K at its limit and the error no longer falling: shifting the targets
     * again would only chase an error the descent cannot remove (a local
     * minimum of the terminal error). */
    return kip_error(KIP_ENUMERIC,
                     "%s: the terminal error stays at %.3g with K at its "
                     "limit %.3g (t_f %.5g s): a local minimum of the "
                     "terminal error",
                     L->name, r->err, r->K, r->nom.tf);
  if (grow_K) {
    double f = fmin(r->sp.K_factor, r->sp.K_max / r->K);
    r->K *= f;
    r->W *= f;
    r->b *= f;
    for (int j = 0; j < nx; j++)
      r->mu[j] /= f;
    L->raised++;
  } else {
    for (int j = 0; j < nx; j++)
      r->mu[j] += r->xi[j];
    L->shifts++;
  }
  L->err_at_shift = r->err;
  L->last_raise = L->iter;
  if (grow_K)
    L->last_conv = L->iter;
  r->cost = pen_cost(r, &r->nom, &r->err, r->xi);
  L->J_hist[L->iter] = r->cost;
  if (o->verbose)
    kip_progress("%s: iter %d: %s (K %.3g, |mu| %.3g)", L->name, L->iter,
                 grow_K ? "K raised" : "targets shifted", r->K,
                 max_abs(r->mu, nx));
  return KIP_OK;
}

/* Settled over a window of w iterations: at least 2 w iterations at these
 * weights and targets, t_f moved less than `settle` (relative) and J fell
 * by less than 10 settle (relative).  The continuation acts on the short
 * window settle_iter; convergence needs the long one, 4 settle_iter
 * (steepest descent crawls along the terminal manifold long after single
 * steps stopped counting), with the terminal error within err_tol.  (The
 * projected-gradient ratio is recorded, not required.)  *done: converged.
 * sd3 starting from sd2 switches to Formulation 3 where sd2 converges: the
 * thesis's way, Formulation 2's solution verified by Formulation 3. */
static int pen_settle(pen_run *r, pen_loop *L, const method_opts *o,
                      int *done) {
  int w_short = r->sp.settle_iter, w_long = 4 * r->sp.settle_iter;
  int settled =
      L->forced || settled_over(L->tf_hist, L->J_hist, L->iter, L->last_raise,
                                w_short, r->sp.settle, r->cost);
  int settled_long = settled_over(L->tf_hist, L->J_hist, L->iter, L->last_conv,
                                  w_long, r->sp.settle, r->cost);
  if ((settled_long || L->forced) && r->err <= r->sp.err_tol) {
    if (r->formulation == 2 && L->formulation == 3) {
      r->formulation = 3;
      L->sd2_iters = L->iter;
      L->sd2_tf = r->nom.tf;
      L->last_raise = L->last_conv = L->iter;
      L->forced = 0;
      if (o->verbose)
        kip_progress("sd3: iter %d: sd2 converged at t_f %.6f s; "
                     "Formulation 3 from here",
                     L->iter, r->nom.tf);
      return KIP_OK;
    }
    L->converged = *done = 1;
    return KIP_OK;
  }
  return settled ? pen_continue(r, L, o) : KIP_OK;
}

/* One iteration: backward pass, up to 40 trials, the record, the tests. */
static int pen_iterate(pen_run *r, pen_loop *L, const method_opts *o,
                       ocp_history *hist, int *done) {
  int st = pen_backward(r, L);
  int accepted = 0;
  for (int tries = 0; tries < 40 && !accepted && !st; tries++)
    st = pen_try(r, L, &accepted);
  if (st)
    return st;
  L->iter++;
  if ((st = pen_no_descent(r, L, accepted)) || (st = pen_record(r, L, o, hist)))
    return st;
  return pen_settle(r, L, o, done);
}

/* What the solution's header says of how it was found. */
static void pen_notes(const pen_run *r, const pen_loop *L, double wall,
                      double diff, double rerr, ocp_notes *notes) {
  const ocp *p = r->p;
  char buf[1024];
  ocp_note(notes, "formulation",
           L->formulation == 2
               ? "2: t = a tau, a = t_f; J = K0 a^2 + sum K_i xi_i^2; "
                 "adjoint as if unconstrained (lam' = -f_x^T lam), "
                 "controls clipped to the limits on the next forward pass"
               : "3: cost and time scaling of 2; arc handling of 1 "
                 "(lam' = -(f_x + delta f_u dS/dx)^T lam, improvements on "
                 "free arcs and junctions only, corner points regenerated "
                 "in the forward pass by extrapolating the free arcs)");
  if (L->formulation == 3 && r->sp.from_sd2)
    ocp_note(notes, "start",
             "from the converged sd2 solution (t_f %.6g s "
             "after %d sd2 iterations), as the thesis "
             "verified Formulation 2 by Formulation 3",
             L->sd2_tf, L->sd2_iters);
  ocp_note(notes, "step", "%s",
           r->sp.gradient
               ? "plain gradient: du = -W^-1 f_u^T lam, da = -dJ/da / b"
               : "influence functions: du = -W^-1 f_u^T R nu, nu from the "
                 "linearized terminal errors (penalty form of 3.8.18)");
  ocp_note(notes, "K0", "%g s^-2", r->sp.K0);
  ocp_note(notes, "K_i",
           "%g for every state at the end (started at %g; "
           "each time t_f and J settled: targets shifted by "
           "the error left (%d times) or, when the error had "
           "not fallen to a quarter, K x%g (%d times))",
           r->K, r->sp.K, L->shifts, r->sp.K_factor, L->raised);
  ocp_note(notes, "target_shift",
           "mu = %.3g %.3g %.3g %.3g %.3g %.3g "
           "(J = K0 a^2 + K |xi + mu|^2)",
           r->mu[0], r->mu[1 % p->nx], r->mu[2 % p->nx], r->mu[3 % p->nx],
           r->mu[4 % p->nx], r->mu[5 % p->nx]);
  ocp_note(notes, "W_b",
           "W = %.4g, b = %.4g at the end (first steps "
           "du0 = %g, da0 = %g s; x%g after a failure, "
           "/%g after a success); %d rejected steps; "
           "largest condition number of the nu system %.3g",
           r->W, r->b, r->sp.du0, r->sp.da0, r->sp.shrink, r->sp.grow,
           L->rejected, L->cond_max);
  sd_note_arcs(p, &r->nom, notes);
  ocp_note(notes, "grid",
           "%d uniform intervals of %.4g ms; controls "
           "linear between nodes; forward pass "
           "Dormand-Prince 5(4), local error < 1e-11",
           r->nom.n, 1e3 * r->nom.tf / r->nom.n);
  ocp_note(notes, "forward_check",
           "the pass vs CVODES BDF rtol 1e-10 on the same control: max "
           "state difference at t_f %.3g; replayed terminal error %.3g",
           diff, rerr);
  if (ocp_records_clock())
    ocp_note(notes, "timing",
             "%.4f s per iteration (%d backward passes "
             "%.2f ms each, %d forward passes %.2f ms each)",
             L->iter ? wall / L->iter : 0, L->n_bwd,
             L->n_bwd ? 1e3 * L->time_bwd / L->n_bwd : 0, L->n_fwd,
             L->n_fwd ? 1e3 * L->time_fwd / L->n_fwd : 0);
  sd_params_describe(&r->sp, buf, sizeof buf);
  ocp_note(notes, "sd_params", "%s", buf);
  ocp_note(notes, "stationarity",
           "at the end %.3g of dJ/du (L2 over the "
           "nodes) could still be followed (free "
           "nodes, or pointing inside a limit)",
           L->pgr);
  ocp_note(notes, "switching",
           "lam^T B_i, lam the cost's adjoint scaled "
           "so that H = 1 + lam^T f averages 0 (u_i = "
           "lo where > 0, hi where < 0)");
  ocp_note(notes, "history_step", "max |du| of the accepted step (N m)");
}

/* The solution is the nominal (the best accepted iterate), with the
 * switching functions from a fresh backward pass; st is the loop's. */
static int pen_finish(pen_run *r, const pen_loop *L, int st, ocp_solution *sol,
                      ocp_notes *notes) {
  const ocp *p = r->p;
  double wall = ocp_wall_time() - L->wall0;
  double *lam = malloc(sizeof(double) * L->N / p->nu * p->nx);
  if (!lam)
    return st ? st : kip_error(KIP_ESYSTEM, "out of memory");
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  int gst = sd_infl_compute(&r->nom, L->formulation == 3 || r->sp.sx,
                            r->sp.rtol_b, &r->inf);
  if (!gst)
    pen_costate(r, lam);
  sd_export(&r->nom, gst ? NULL : lam, L->iter, L->converged, sol);
  double diff = NAN, rerr = NAN;
  sd_verify(&r->nom, 1e-10, &diff, &rerr);
  pen_notes(r, L, wall, diff, rerr, notes);
  free(lam);
  return st ? kip_error(st, "%s", msg) : KIP_OK;
}

static int pen_method(const ocp *p, const method_opts *o, int formulation,
                      ocp_solution *sol, ocp_history *hist, ocp_notes *notes) {
  pen_loop L = {.name = formulation == 2 ? "sd2" : "sd3",
                .formulation = formulation,
                .err_at_shift = INFINITY,
                .sd2_tf = NAN,
                .pgr = 1,
                .wall0 = ocp_wall_time()};
  pen_run r;
  int st = pen_setup(&r, p, o, formulation, notes);
  /* Only a nominal that was set up and integrated is an iterate to keep. */
  int have_nominal = !st;
  L.max_iter = o->max_iter > 0 ? o->max_iter : r.sp.max_iter;
  L.N = ((size_t)r.sp.n + 1) * p->nu;
  if (!st && formulation == 3 && r.sp.from_sd2)
    r.formulation = 2;
  L.tf_hist = calloc((size_t)L.max_iter + 2, sizeof *L.tf_hist);
  L.J_hist = calloc((size_t)L.max_iter + 2, sizeof *L.J_hist);
  if (!st && (!L.tf_hist || !L.J_hist))
    st = kip_error(KIP_ESYSTEM, "out of memory");
  if (!st)
    st = ocp_history_add(hist, 0, r.nom.tf, r.err, r.cost, 0,
                         ocp_wall_time() - L.wall0);
  if (!st && o->initial)
    st = sd_export(&r.nom, NULL, 0, 0, o->initial);
  for (int done = 0; !st && !done && L.iter < L.max_iter;)
    st = pen_iterate(&r, &L, o, hist, &done);
  if (have_nominal && r.nom.n > 0)
    st = pen_finish(&r, &L, st, sol, notes);
  double err_tol = r.sp.err_tol;
  pen_free(&r);
  free(L.tf_hist);
  free(L.J_hist);
  if (st)
    return st;
  if (!L.converged)
    return kip_error(KIP_ENUMERIC,
                     "%s did not converge in %d iterations: terminal error "
                     "%.3g (target %.3g), t_f %.5g s",
                     L.name, L.iter, sol->terminal_error, err_tol, sol->tf);
  return KIP_OK;
}

int method_sd2(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes) {
  return pen_method(p, o, 2, sol, hist, notes);
}

int method_sd3(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes) {
  return pen_method(p, o, 3, sol, hist, notes);
}

int method_sd1(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes) {
  return sd1_method(p, o, sol, hist, notes);
}
