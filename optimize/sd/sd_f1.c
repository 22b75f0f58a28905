/* kip-optimize --method sd1: steepest descent, Formulation 1 (thesis
 * 3.8.1, eq. 3.8.1-3.8.20; Bryson-Denham).
 *
 * Cost t_f; the terminal errors xi = x(t_f) - x_f are reduced at the same
 * time by a chosen decrement dx^P = -e xi (0 < e <= 1, eq. 3.8.20; the OCR
 * lost the sign, a decrement must reduce the error).  With the influence
 * functions R(t) (R(t_f) = I, R' = -(f_x + delta f_u dS/dx)^T R, delta the
 * weight of the nodes that follow a limit) the first-order terminal change
 * is
 *   dx(t_f) = f(t_f) dt_f + int_free R^T f_u du dt            (3.8.12)
 * and minimizing dt_f + (1/2) b dt_f^2 + (1/2) int W du^2 dt subject to
 * dx(t_f) = dx^P gives (3.8.15-3.8.19)
 *   nu   = -[IM + f f^T / b]^-1 (dx^P + f / b),
 *   IM   = int_free R^T f_u W^-1 f_u^T R dt,
 *   dt_f = -(1/b)(1 + nu^T f(t_f)),   du = -W^-1 f_u^T R nu (free arcs).
 * t_f changes by whole grid steps: the trajectory is extended (controls
 * extrapolated linearly, a control on a limit at the old end stays on it)
 * or truncated (step 7), and du is then solved again for the t_f change
 * actually made (f1_resolve), or the rounding alone would keep the error
 * above |f| H / 2.  Improvements only on free arcs and at junctions,
 * corner points regenerated in the forward pass (sd_arcs.h, Figure 11).
 * Converged: error within err_tol, t_f unchanged for settle_iter
 * iterations and |H(t_f)| < H_TOL.
 *
 * Step control (step 9, reconstructed: the OCR stops at "If it is not
 * reduced, then do the following"): a step is accepted when the error norm
 * |xi|^2 = sum xi_i^2 falls, or stays below err_tol^2; otherwise the old
 * controls, corners and t_f are restored (UOLD, NOLD, TFOLD) and the step
 * is retried with W and b multiplied by `shrink` and the decrement
 * fraction e divided by it.  (Scaling W and b together alone cannot shrink
 * the step here: the constraint dx = dx^P fixes its size, W and b only
 * share it between du and dt_f.)  After an accepted step W and b are
 * divided by `grow` and e grows back towards e1. */
#include "kip_cli.h"
#include "kip_error.h"
#include "sd_arcs.h"
#include "sd_core.h"
#include "sd_infl.h"
#include "sd_method.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define H_TOL 0.01     /* |H(t_f)| at convergence (H is 1 + nu^T f) */
#define STALL_ITER 100 /* iterations without a change of t_f */

typedef struct {
  const ocp *p;
  sd_params sp;
  sd_traj nom, trial;
  sd_infl inf;
  int cap;  /* nodes the work arrays hold */
  double H; /* s: the fixed grid step */
  double e; /* the decrement fraction in use (step control) */
  signed char *rule;
  double *v, *du;
  unsigned char *mask, *base;
} f1_run;

static void f1_free(f1_run *r) {
  sd_traj_free(&r->nom);
  sd_traj_free(&r->trial);
  sd_infl_free(&r->inf);
  free(r->rule);
  free(r->v);
  free(r->du);
  free(r->mask);
  free(r->base);
}

static double err_norm2(const sd_traj *T) {
  double xi[OCP_MAXX], s = 0;
  sd_terminal(T, xi);
  for (int j = 0; j < T->nx; j++)
    s += xi[j] * xi[j];
  return s;
}

static int f1_setup(f1_run *r, const ocp *p, const method_opts *o,
                    ocp_notes *notes) {
  memset(r, 0, sizeof *r);
  r->p = p;
  int st = sd_params_init(&r->sp, p, "sd1", o->sd_params);
  if (st)
    return st;
  if (o->intervals > 0)
    r->sp.n = o->intervals;
  if (o->tol > 0)
    r->sp.err_tol = o->tol;
  int n = r->sp.n, nu = p->nu;
  /* t_f may at most double: room for the extended trajectory. */
  r->cap = 2 * n + 1;
  if ((st = sd_traj_alloc(&r->nom, p, n)) ||
      (st = sd_traj_alloc(&r->trial, p, n)) ||
      (st = sd_infl_alloc(&r->inf, n, p->nx, nu)))
    return st;
  size_t C = (size_t)r->cap * nu;
  r->rule = malloc(C);
  r->v = malloc(C * sizeof *r->v);
  r->du = malloc(C * sizeof *r->du);
  r->mask = malloc(C);
  r->base = malloc(C);
  if (!r->rule || !r->v || !r->du || !r->mask || !r->base)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double tf = o->tf > 0 ? o->tf : p->tf_guess;
  r->e = r->sp.e1;
  char what[512];
  if ((st = sd_initial_guess(p, &r->sp, n, &tf, r->rule, r->v, what,
                             sizeof what)))
    return st;
  r->H = tf / n;
  ocp_note(notes, "initial_guess", "%s", what);
  return sd_forward(&r->nom, tf, r->rule, r->v);
}

/* Step 6-7: nu, dt_f and du for the current W, b over the mask. */
static int f1_solve(f1_run *r, double W, double b, double *nu_, double *dtf,
                    double *cond) {
  const sd_traj *T = &r->nom;
  int nx = T->nx;
  double A[OCP_MAXX * OCP_MAXX], rhs[OCP_MAXX], xi[OCP_MAXX];
  const double *f = r->inf.ff;
  sd_terminal(T, xi);
  sd_infl_gram(T, &r->inf, r->mask, W, A);
  for (int i = 0; i < nx; i++) {
    for (int j = 0; j < nx; j++)
      A[i * nx + j] += f[i] * f[j] / b;
    /* dx^P = -e xi; nu = -A^-1 (dx^P + f/b) */
    rhs[i] = -(-r->e * xi[i] + f[i] / b);
  }
  int st = sd_spd_solve(nx, A, rhs, nu_, cond);
  if (st)
    return st;
  double s = 0;
  for (int j = 0; j < nx; j++)
    s += nu_[j] * f[j];
  *dtf = -(1 + s) / b;
  return KIP_OK;
}

/* With t_f rounded to whole steps (dn of them), du must make up for the
 * rounding, f(t_f) (dt_f - dn H), or the terminal error could never fall
 * below |f| H / 2: nu again with dt_f fixed at dn H,
 *   IM nu = -(dx^P - f dn H)   (IM regularized by 1e-12 of its trace). */
static int f1_resolve(f1_run *r, double W, int dn, double *nu_) {
  const sd_traj *T = &r->nom;
  int nx = T->nx;
  double A[OCP_MAXX * OCP_MAXX], rhs[OCP_MAXX], xi[OCP_MAXX], cond, tr = 0;
  const double *f = r->inf.ff;
  sd_terminal(T, xi);
  sd_infl_gram(T, &r->inf, r->mask, W, A);
  for (int i = 0; i < nx; i++)
    tr += A[i * nx + i];
  for (int i = 0; i < nx; i++) {
    A[i * nx + i] += 1e-12 * tr;
    rhs[i] = -(-r->e * xi[i] - f[i] * dn * r->H);
  }
  return sd_spd_solve(nx, A, rhs, nu_, &cond);
}

/* The step with the improvable set refined to the nodes it can move; dn
 * receives the whole steps t_f changes by (within the room there is). */
static int f1_step(f1_run *r, double W, double b, double *nu_, double *nub,
                   double *dtf, int *dn, double *cond) {
  const sd_traj *T = &r->nom;
  int nx = T->nx, nu = T->nu;
  size_t N = ((size_t)T->n + 1) * nu;
  memcpy(r->mask, r->base, N);
  for (int round = 0; round < 6; round++) {
    int st = f1_solve(r, W, b, nu_, dtf, cond);
    if (st)
      return st;
    if (!sd_infl_refine_mask(T, &r->inf, r->base, nu_, r->mask))
      break;
  }
  /* nu of the problem with dt_f free: the costate at t_f */
  memcpy(nub, nu_, sizeof(double) * nx);
  int n_new = T->n + (int)lround(*dtf / r->H);
  if (n_new > r->cap - 1)
    n_new = r->cap - 1;
  if (n_new < r->sp.n / 4)
    n_new = r->sp.n / 4;
  *dn = n_new - T->n;
  /* the same refinement of the improvable set for the resolved nu */
  double nu2[OCP_MAXX];
  for (int round = 0; round < 6; round++) {
    if (f1_resolve(r, W, *dn, nu2))
      break;
    memcpy(nu_, nu2, sizeof nu2);
    if (!sd_infl_refine_mask(T, &r->inf, r->base, nu_, r->mask))
      break;
  }
  for (int k = 0; k <= T->n; k++)
    for (int i = 0; i < nu; i++) {
      int q = k * nu + i;
      const double *c = r->inf.c + (size_t)q * nx;
      double d = 0;
      for (int j = 0; j < nx; j++)
        d += c[j] * nu_[j];
      r->du[q] = r->base[q] ? -d / W : 0;
    }
  return KIP_OK;
}

/* Step 7-8: the candidate of the next forward pass on n_new intervals. */
static void f1_candidate(f1_run *r, int n_new) {
  const sd_traj *T = &r->nom;
  int nu = T->nu, n = T->n;
  sd_arcs_candidate(T, r->du, r->rule, r->v);
  for (int k = n + 1; k <= n_new; k++)
    for (int i = 0; i < nu; i++) {
      int q = k * nu + i, last = n * nu + i, prev = (n - 1) * nu + i;
      signed char a = T->arc[last];
      if (a != SD_FREE) {
        r->rule[q] = a == SD_LO ? SD_RULE_LO_OFF : SD_RULE_HI_OFF;
        r->v[q] = 0;
      } else {
        r->rule[q] = SD_RULE_CLIP;
        r->v[q] = r->v[last] + (k - n) * (r->v[last] - r->v[prev]);
      }
    }
}

/* ---- the iteration, step by step ------------------------------------------
 */

/* The loop's bookkeeping, beside the run's state in f1_run. */
typedef struct f1_loop {
  int max_iter, iter, converged, rejected, still, nmask, frozen, dn;
  double W, b, cond, cond_max, dtf, n_min, n_max;
  double nu_[OCP_MAXX], nub[OCP_MAXX], nu_acc[OCP_MAXX];
  double e2, tol2, wall0;
} f1_loop;

/* W and b so that the first plain steps are du0 and da0: du scales with
 * |R^T f_u| |xi| / W, dt_f with 1/b. */
static void f1_first_weights(const f1_run *r, f1_loop *L) {
  const ocp *p = r->p;
  double gm = 0, xi[OCP_MAXX];
  sd_terminal(&r->nom, xi);
  for (int q = 0; q < (r->nom.n + 1) * p->nu; q++) {
    double s = 0;
    for (int j = 0; j < p->nx; j++)
      s += r->inf.c[q * p->nx + j] * xi[j];
    gm = fmax(gm, fabs(s));
  }
  L->W = gm > 0 ? gm / r->sp.du0 : 1;
  L->b = 1 / r->sp.da0;
}

/* One trial at the present W and b: the step, its candidate on the grid
 * it extends or truncates to, the forward pass; accepted when it lowers
 * the terminal error (or meets the tolerance). */
static int f1_try(f1_run *r, f1_loop *L, int *accepted) {
  int st = f1_step(r, L->W, L->b, L->nu_, L->nub, &L->dtf, &L->dn, &L->cond);
  if (st)
    return st;
  L->cond_max = fmax(L->cond_max, L->cond);
  int n_new = r->nom.n + L->dn;
  f1_candidate(r, n_new);
  int fst = r->trial.n != n_new ? sd_traj_resize(&r->trial, n_new) : 0;
  if (!fst)
    fst = sd_forward(&r->trial, n_new * r->H, r->rule, r->v);
  double e2n = fst ? INFINITY : err_norm2(&r->trial);
  if (e2n < L->e2 || (e2n <= L->tol2 && isfinite(e2n))) {
    *accepted = 1;
    if ((st = sd_traj_copy(&r->nom, &r->trial)))
      return st;
    L->e2 = e2n;
    memcpy(L->nu_acc, L->nub, sizeof L->nu_acc);
    L->W /= r->sp.grow;
    L->b /= r->sp.grow;
    r->e = fmin(r->sp.e1, r->e * r->sp.grow);
  } else {
    L->rejected++;
    L->W *= r->sp.shrink;
    L->b *= r->sp.shrink;
    r->e /= r->sp.shrink;
  }
  return KIP_OK;
}

/* Converged when the terminal error is within tolerance, t_f has not moved
 * by a grid step for settle_iter iterations and the transversality
 * condition H(t_f) = 1 + nu^T f(t_f) = -b dt_f = 0 holds to H_TOL (dt_f
 * alone says little: a large b makes it small).  Stalled when the
 * whole-step rule freezes t_f: dt_f stays below half a step, or a step of
 * t_f raises the error and is refused; W and b cycle and nothing moves. */
static int f1_tests(const f1_run *r, f1_loop *L, double err, int *done) {
  L->still = err <= r->sp.err_tol && L->dn == 0 && fabs(L->b * L->dtf) < H_TOL
                 ? L->still + 1
                 : 0;
  if (L->still >= r->sp.settle_iter) {
    L->converged = *done = 1;
    return KIP_OK;
  }
  L->frozen = L->dn == 0 ? L->frozen + 1 : 0;
  if (L->frozen >= STALL_ITER)
    return kip_error(KIP_ENUMERIC,
                     "sd1: stalled: t_f has not changed by a grid step "
                     "(%.3g ms) in %d iterations (t_f %.5g s, terminal "
                     "error %.3g, H(t_f) = %.3g, %d improvable nodes, "
                     "condition of IM + f f^T/b %.3g)",
                     1e3 * r->H, STALL_ITER, r->nom.tf, err, -L->b * L->dtf,
                     L->nmask, L->cond);
  return KIP_OK;
}

/* One iteration: backward pass, up to 40 trials, the record, the tests. */
static int f1_iterate(f1_run *r, f1_loop *L, const method_opts *o,
                      ocp_history *hist, int *done) {
  int st = sd_infl_compute(&r->nom, 1, r->sp.rtol_b, &r->inf);
  if (st)
    return st;
  L->nmask = sd_arcs_mask(&r->nom, r->base);
  if (L->iter == 0)
    f1_first_weights(r, L);
  int accepted = 0;
  L->dn = 0;
  for (int tries = 0; tries < 40 && !accepted && !st; tries++)
    st = f1_try(r, L, &accepted);
  if (st)
    return st;
  L->iter++;
  if (!accepted)
    return kip_error(KIP_ENUMERIC,
                     "sd1: no step lowers the terminal error any more (W = "
                     "%.3g, b = %.3g after 40 reductions): stalled at t_f "
                     "%.5g s, terminal error %.3g",
                     L->W, L->b, r->nom.tf, sd_terminal(&r->nom, NULL));
  L->n_min = fmin(L->n_min, r->nom.n);
  L->n_max = fmax(L->n_max, r->nom.n);
  double err = sd_terminal(&r->nom, NULL);
  if ((st = ocp_history_add(hist, L->iter, r->nom.tf, err, r->nom.tf, L->dtf,
                            ocp_wall_time() - L->wall0)))
    return st;
  if (o->verbose && (L->iter % 10 == 0 || L->iter < 5))
    kip_progress("sd1: iter %d  tf %.6f  err %.3e  dtf %.3g  W %.3g  "
                 "b %.3g  cond %.3g  improvable %d  H(tf) %.3g",
                 L->iter, r->nom.tf, err, L->dtf, L->W, L->b, L->cond, L->nmask,
                 -L->b * L->dtf);
  return f1_tests(r, L, err, done);
}

/* What the solution's header says of how it was found. */
static void f1_notes(const f1_run *r, const f1_loop *L, double wall, double Hf,
                     double diff, double rerr, ocp_notes *notes) {
  const ocp *p = r->p;
  char buf[1024];
  ocp_note(notes, "formulation",
           "1: cost t_f; terminal errors reduced by dx^P = -e xi with the "
           "multiplier nu (3.8.12-3.8.20); t_f changed by extending or "
           "truncating the trajectory in whole grid steps; improvements "
           "on free arcs and junctions only, corner points regenerated "
           "in the forward pass");
  ocp_note(notes, "e_i", "%g for every state", r->sp.e1);
  ocp_note(notes, "W_b",
           "W = %.4g, b = %.4g at the end (first steps "
           "du0 = %g N m, dt_f 1/b = %g s; x%g after a "
           "failure, /%g after a success); %d rejected "
           "steps; largest condition number of IM + f f^T/b "
           "%.3g",
           L->W, L->b, r->sp.du0, r->sp.da0, r->sp.shrink, r->sp.grow,
           L->rejected, L->cond_max);
  ocp_note(notes, "transversality",
           "H(t_f) = 1 + nu^T f(t_f) = %.4g at "
           "the end (0 at a minimum-time "
           "solution)",
           Hf);
  sd_note_arcs(p, &r->nom, notes);
  ocp_note(notes, "grid",
           "fixed step %.4g ms; %d intervals at the end "
           "(%g to %g during the run); forward pass "
           "Dormand-Prince 5(4), local error < 1e-11",
           1e3 * r->H, r->nom.n, L->n_min, L->n_max);
  ocp_note(notes, "forward_check",
           "the pass vs CVODES BDF rtol 1e-10 on the same control: max "
           "state difference at t_f %.3g; replayed terminal error %.3g",
           diff, rerr);
  if (ocp_records_clock())
    ocp_note(notes, "timing", "%.4f s per iteration",
             L->iter ? wall / L->iter : 0);
  sd_params_describe(&r->sp, buf, sizeof buf);
  ocp_note(notes, "sd_params", "%s", buf);
  ocp_note(notes, "switching",
           "lam^T B_i with lam = R nu (u_i = lo where "
           "> 0, hi where < 0)");
  ocp_note(notes, "history_step",
           "dt_f of the accepted step (s); cost "
           "column = t_f");
}

/* The solution is the nominal, with the switching functions lam = R nu (nu
 * of the last accepted step: the costate at t_f of the minimum-time
 * problem, H = 1 + nu^T f(t_f) -> 0 at convergence), R recomputed for the
 * final nominal; st is the loop's. */
static int f1_finish(f1_run *r, const f1_loop *L, int st, ocp_solution *sol,
                     ocp_notes *notes) {
  const ocp *p = r->p;
  double wall = ocp_wall_time() - L->wall0;
  double *lam = malloc(sizeof(double) * (r->nom.n + 1) * p->nx);
  if (!lam)
    return st ? st : kip_error(KIP_ESYSTEM, "out of memory");
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  int gst = sd_infl_compute(&r->nom, 1, r->sp.rtol_b, &r->inf);
  if (!gst)
    for (int k = 0; k <= r->nom.n; k++)
      sd_infl_lambda(&r->inf, k, L->nu_acc, lam + k * p->nx);
  sd_export(&r->nom, gst ? NULL : lam, L->iter, L->converged, sol);
  free(lam);
  double diff = NAN, rerr = NAN, Hf = 1;
  for (int j = 0; j < p->nx; j++)
    Hf += L->nu_acc[j] * r->nom.f[r->nom.n * p->nx + j];
  sd_verify(&r->nom, 1e-10, &diff, &rerr);
  f1_notes(r, L, wall, Hf, diff, rerr, notes);
  return st ? kip_error(st, "%s", msg) : KIP_OK;
}

int sd1_method(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes) {
  f1_loop L = {.n_min = INFINITY, .wall0 = ocp_wall_time()};
  f1_run r;
  int st = f1_setup(&r, p, o, notes);
  /* Only a nominal that was set up and integrated is an iterate to keep. */
  int have_nominal = !st;
  L.max_iter = o->max_iter > 0 ? o->max_iter : r.sp.max_iter;
  L.e2 = st ? INFINITY : err_norm2(&r.nom);
  L.tol2 = r.sp.err_tol * r.sp.err_tol;
  if (!st)
    st = ocp_history_add(hist, 0, r.nom.tf, sd_terminal(&r.nom, NULL), r.nom.tf,
                         0, ocp_wall_time() - L.wall0);
  for (int done = 0; !st && !done && L.iter < L.max_iter;)
    st = f1_iterate(&r, &L, o, hist, &done);
  if (have_nominal && r.nom.n > 0 && r.nom.x)
    st = f1_finish(&r, &L, st, sol, notes);
  double err_tol = r.sp.err_tol;
  f1_free(&r);
  if (st)
    return st;
  if (!L.converged)
    return kip_error(KIP_ENUMERIC,
                     "sd1 did not converge in %d iterations: terminal error "
                     "%.3g (target %.3g), t_f %.5g s",
                     L.iter, sol->terminal_error, err_tol, sol->tf);
  return KIP_OK;
}
