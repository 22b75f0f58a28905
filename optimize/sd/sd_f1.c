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

int sd1_method(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes) {
  double wall0 = ocp_wall_time();
  f1_run r;
  int st = f1_setup(&r, p, o, notes);
  /* Only a nominal that was set up and integrated is an iterate to keep. */
  int have_nominal = !st;
  int max_iter = o->max_iter > 0 ? o->max_iter : r.sp.max_iter;
  int iter = 0, converged = 0, rejected = 0, still = 0, nmask = 0;
  int frozen = 0;
  double W = 0, b = 0, cond = 0, cond_max = 0, dtf = 0, n_min = INFINITY,
         n_max = 0;
  double nu_[OCP_MAXX] = {0}, nub[OCP_MAXX] = {0}, nu_acc[OCP_MAXX] = {0};
  double e2 = st ? INFINITY : err_norm2(&r.nom);
  double tol2 = r.sp.err_tol * r.sp.err_tol;
  if (!st)
    st = ocp_history_add(hist, 0, r.nom.tf, sd_terminal(&r.nom, NULL), r.nom.tf,
                         0, ocp_wall_time() - wall0);
  while (!st && iter < max_iter) {
    if ((st = sd_infl_compute(&r.nom, 1, r.sp.rtol_b, &r.inf)))
      break;
    nmask = sd_arcs_mask(&r.nom, r.base);
    if (iter == 0) {
      /* W and b so that the first plain steps are du0 and da0: du scales
       * with |R^T f_u| |xi| / W, dt_f with 1/b. */
      double gm = 0, xi[OCP_MAXX];
      sd_terminal(&r.nom, xi);
      for (int q = 0; q < (r.nom.n + 1) * p->nu; q++) {
        double s = 0;
        for (int j = 0; j < p->nx; j++)
          s += r.inf.c[q * p->nx + j] * xi[j];
        gm = fmax(gm, fabs(s));
      }
      W = gm > 0 ? gm / r.sp.du0 : 1;
      b = 1 / r.sp.da0;
    }
    int accepted = 0, dn = 0;
    for (int tries = 0; tries < 40 && !accepted && !st; tries++) {
      if ((st = f1_step(&r, W, b, nu_, nub, &dtf, &dn, &cond)))
        break;
      cond_max = fmax(cond_max, cond);
      int n_new = r.nom.n + dn;
      f1_candidate(&r, n_new);
      int fst = r.trial.n != n_new ? sd_traj_resize(&r.trial, n_new) : 0;
      if (!fst)
        fst = sd_forward(&r.trial, n_new * r.H, r.rule, r.v);
      double e2n = fst ? INFINITY : err_norm2(&r.trial);
      if (e2n < e2 || (e2n <= tol2 && isfinite(e2n))) {
        accepted = 1;
        if ((st = sd_traj_copy(&r.nom, &r.trial)))
          break;
        e2 = e2n;
        memcpy(nu_acc, nub, sizeof nu_acc);
        W /= r.sp.grow;
        b /= r.sp.grow;
        r.e = fmin(r.sp.e1, r.e * r.sp.grow);
      } else {
        rejected++;
        W *= r.sp.shrink;
        b *= r.sp.shrink;
        r.e /= r.sp.shrink;
      }
    }
    if (st)
      break;
    iter++;
    if (!accepted) {
      st = kip_error(KIP_ENUMERIC,
                     "sd1: no step lowers the terminal error any more (W = "
                     "%.3g, b = %.3g after 40 reductions): stalled at t_f "
                     "%.5g s, terminal error %.3g",
                     W, b, r.nom.tf, sd_terminal(&r.nom, NULL));
      break;
    }
    n_min = fmin(n_min, r.nom.n);
    n_max = fmax(n_max, r.nom.n);
    double err = sd_terminal(&r.nom, NULL);
    st = ocp_history_add(hist, iter, r.nom.tf, err, r.nom.tf, dtf,
                         ocp_wall_time() - wall0);
    if (o->verbose && (iter % 10 == 0 || iter < 5))
      kip_progress("sd1: iter %d  tf %.6f  err %.3e  dtf %.3g  W %.3g  "
                   "b %.3g  cond %.3g  improvable %d  H(tf) %.3g",
                   iter, r.nom.tf, err, dtf, W, b, cond, nmask, -b * dtf);
    /* Converged when the terminal error is within tolerance, t_f has not
     * moved by a grid step for settle_iter iterations and the
     * transversality condition H(t_f) = 1 + nu^T f(t_f) = -b dt_f = 0
     * holds to H_TOL (dt_f alone says little: a large b makes it small). */
    still =
        err <= r.sp.err_tol && dn == 0 && fabs(b * dtf) < H_TOL ? still + 1 : 0;
    if (still >= r.sp.settle_iter) {
      converged = 1;
      break;
    }
    /* The stall the whole-step rule runs into: dt_f stays below half a
     * step (no change), or a step of t_f raises the error and is refused;
     * W and b cycle and nothing moves. */
    frozen = dn == 0 ? frozen + 1 : 0;
    if (frozen >= STALL_ITER) {
      st = kip_error(KIP_ENUMERIC,
                     "sd1: stalled: t_f has not changed by a grid step "
                     "(%.3g ms) in %d iterations (t_f %.5g s, terminal "
                     "error %.3g, H(t_f) = %.3g, %d improvable nodes, "
                     "condition of IM + f f^T/b %.3g)",
                     1e3 * r.H, STALL_ITER, r.nom.tf, err, -b * dtf, nmask,
                     cond);
      break;
    }
  }
  double wall = ocp_wall_time() - wall0;
  int export = have_nominal && r.nom.n > 0 && r.nom.x;
  double *lam = export ? malloc(sizeof(double) * (r.nom.n + 1) * p->nx) : NULL;
  if (export && !lam && !st)
    st = kip_error(KIP_ESYSTEM, "out of memory");
  int fst = st;
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  if (export) {
    /* Switching functions lam = R nu (nu of the last accepted step): nu is
     * the costate at t_f of the minimum-time problem (H = 1 + nu^T f(t_f)
     * -> 0 at convergence).  R is recomputed for the final nominal. */
    int gst = lam ? sd_infl_compute(&r.nom, 1, r.sp.rtol_b, &r.inf) : 1;
    if (!gst)
      for (int k = 0; k <= r.nom.n; k++)
        sd_infl_lambda(&r.inf, k, nu_acc, lam + k * p->nx);
    sd_export(&r.nom, gst ? NULL : lam, iter, converged, sol);
    free(lam);
    double diff = NAN, rerr = NAN, Hf = 1;
    for (int j = 0; j < p->nx; j++)
      Hf += nu_acc[j] * r.nom.f[r.nom.n * p->nx + j];
    sd_verify(&r.nom, 1e-10, &diff, &rerr);
    char buf[1024];
    ocp_note(notes, "formulation",
             "1: cost t_f; terminal errors reduced by dx^P = -e xi with the "
             "multiplier nu (3.8.12-3.8.20); t_f changed by extending or "
             "truncating the trajectory in whole grid steps; improvements "
             "on free arcs and junctions only, corner points regenerated "
             "in the forward pass");
    ocp_note(notes, "e_i", "%g for every state", r.sp.e1);
    ocp_note(notes, "W_b",
             "W = %.4g, b = %.4g at the end (first steps "
             "du0 = %g N m, dt_f 1/b = %g s; x%g after a "
             "failure, /%g after a success); %d rejected "
             "steps; largest condition number of IM + f f^T/b "
             "%.3g",
             W, b, r.sp.du0, r.sp.da0, r.sp.shrink, r.sp.grow, rejected,
             cond_max);
    ocp_note(notes, "transversality",
             "H(t_f) = 1 + nu^T f(t_f) = %.4g at "
             "the end (0 at a minimum-time "
             "solution)",
             Hf);
    sd_note_arcs(p, &r.nom, notes);
    ocp_note(notes, "grid",
             "fixed step %.4g ms; %d intervals at the end "
             "(%g to %g during the run); forward pass "
             "Dormand-Prince 5(4), local error < 1e-11",
             1e3 * r.H, r.nom.n, n_min, n_max);
    ocp_note(notes, "forward_check",
             "the pass vs CVODES BDF rtol 1e-10 on the same control: max "
             "state difference at t_f %.3g; replayed terminal error %.3g",
             diff, rerr);
    if (ocp_records_clock())
      ocp_note(notes, "timing", "%.4f s per iteration", iter ? wall / iter : 0);
    sd_params_describe(&r.sp, buf, sizeof buf);
    ocp_note(notes, "sd_params", "%s", buf);
    ocp_note(notes, "switching",
             "lam^T B_i with lam = R nu (u_i = lo where "
             "> 0, hi where < 0)");
    ocp_note(notes, "history_step",
             "dt_f of the accepted step (s); cost "
             "column = t_f");
  }
  double err_tol = r.sp.err_tol;
  f1_free(&r);
  if (fst)
    return kip_error(fst, "%s", msg);
  if (!converged)
    return kip_error(KIP_ENUMERIC,
                     "sd1 did not converge in %d iterations: terminal error "
                     "%.3g (target %.3g), t_f %.5g s",
                     iter, sol->terminal_error, err_tol, sol->tf);
  return KIP_OK;
}
