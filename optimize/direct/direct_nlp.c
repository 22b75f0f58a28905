#include "direct_nlp.h"

#include "direct_hs.h"
#include "direct_ms.h"
#include "direct_par.h"

#include "kip_error.h"

#include <coin/IpStdCInterface.h>
#include <math.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <stdlib.h>
#include <string.h>

/* ---- iterates ------------------------------------------------------------ */

int direct_point_alloc(direct_point *d, const ocp *p, size_t n) {
  memset(d, 0, sizeof *d);
  d->n = n;
  d->tau = calloc(n, sizeof *d->tau);
  d->x = calloc(n * p->nx, sizeof *d->x);
  d->u = calloc(n * p->nu, sizeof *d->u);
  d->mu = calloc((n - 1) * p->nx, sizeof *d->mu);
  d->mlo = calloc(n * p->nu, sizeof *d->mlo);
  d->mhi = calloc(n * p->nu, sizeof *d->mhi);
  d->mx = calloc(n * p->nx, sizeof *d->mx);
  if (!d->tau || !d->x || !d->u || !d->mu || !d->mlo || !d->mhi || !d->mx) {
    direct_point_free(d);
    return kip_error(KIP_ESYSTEM, "out of memory (%zu mesh nodes)", n);
  }
  return KIP_OK;
}

void direct_point_free(direct_point *d) {
  free(d->tau);
  free(d->x);
  free(d->u);
  free(d->mu);
  free(d->mlo);
  free(d->mhi);
  free(d->mx);
  memset(d, 0, sizeof *d);
}

int direct_point_copy(direct_point *dst, const ocp *p,
                      const direct_point *src) {
  int st = direct_point_alloc(dst, p, src->n);
  if (st)
    return st;
  size_t n = src->n;
  memcpy(dst->tau, src->tau, n * sizeof *dst->tau);
  memcpy(dst->x, src->x, n * p->nx * sizeof *dst->x);
  memcpy(dst->u, src->u, n * p->nu * sizeof *dst->u);
  memcpy(dst->mu, src->mu, (n - 1) * p->nx * sizeof *dst->mu);
  memcpy(dst->mlo, src->mlo, n * p->nu * sizeof *dst->mlo);
  memcpy(dst->mhi, src->mhi, n * p->nu * sizeof *dst->mhi);
  memcpy(dst->mx, src->mx, n * p->nx * sizeof *dst->mx);
  dst->tf = src->tf;
  dst->has_mult = src->has_mult;
  dst->mu_at_end = src->mu_at_end;
  return KIP_OK;
}

/* ---- the NLP
 * ----------------------------------------------------------------- */

typedef struct nlp {
  const ocp *p;
  const double *tau;
  size_t n;
  int nx, nu, nzn; /* nzn = nx + nu variables per node */
  int nw;          /* 2 nzn + 1: an interval's variables z_k, z_{k+1}, tf */
  int itf;         /* index of tf in z */
  int mdef;        /* (n-1) nx defect rows; the limit rows follow */
  /* f, f_x, f_u, the limits and their state derivatives at every node of
   * the current z (valid while cache_ok) */
  direct_eval *ev;
  double *lo, *hi, *dlo, *dhi;
  double *zc; /* the z they belong to */
  int cache_ok;
  const direct_solve_opts *o;
  int iterations;
  double dual_inf; /* IPOPT's (scaled) dual infeasibility, last iterate */
  /* Shooting: the defect rows' Jacobian integrated with the defects at
   * msz.  IPOPT asks for the Jacobian at the trial point it has just
   * accepted, and integrating the sensitivities with the state costs less
   * than integrating the state a second time on its own. */
  double *msJ, *msz;
  int msJ_ok;
  double *hwin; /* collocation: every interval's Hessian, nw x nw each */
  /* shooting with o->hess_p: that problem's evaluation at every node,
   * shared by the node's two intervals */
  direct_eval *evh;
  /* the stall rule (direct_solve_opts.stall_iters) */
  double last_obj;
  int still, stall_pending, stalled;
} nlp;

static const double *node_x(const nlp *c, const double *z, size_t k) {
  return z + k * c->nzn;
}
static const double *node_u(const nlp *c, const double *z, size_t k) {
  return z + k * c->nzn + c->nx;
}
static double interval_D(const nlp *c, size_t k) {
  return c->tau[k + 1] - c->tau[k];
}

/* The cache is keyed on z itself, not on IPOPT's new_x flag: IPOPT's
 * derivative checker evaluates perturbed points without raising it. */
static void fill_cache(nlp *c, const double *z) {
  size_t nz = (size_t)c->itf + 1;
  if (c->cache_ok && !memcmp(c->zc, z, nz * sizeof *z))
    return;
  memcpy(c->zc, z, nz * sizeof *z);
  int nx = c->nx, nu = c->nu;
  for (size_t k = 0; k < c->n; k++) {
    const double *x = node_x(c, z, k), *u = node_u(c, z, k);
    direct_eval_at(c->p, x, u, &c->ev[k]);
    c->p->bounds(c->p, x, c->lo + k * nu, c->hi + k * nu, c->dlo + k * nu * nx,
                 c->dhi + k * nu * nx);
  }
  c->cache_ok = 1;
}

/* Multiple-shooting defects (and Jacobian rows when v is not NULL, laid out
 * as the structure); KIP_OK, or the status of an interval's integration
 * that failed.  The intervals are shared among the threads (direct_par.h). */
typedef struct ms_job {
  const nlp *c;
  direct_ms *ms[DIRECT_PAR_MAX_THREADS];
  const double *z;
  double *g, *v;
} ms_job;

static int ms_share(void *arg, int part, size_t k0, size_t k1) {
  const ms_job *a = arg;
  const nlp *c = a->c;
  const double *z = a->z;
  int nx = c->nx;
  for (size_t k = k0; k < k1; k++) {
    int st = direct_ms_defect(a->ms[part], node_x(c, z, k), node_u(c, z, k),
                              node_x(c, z, k + 1), node_u(c, z, k + 1),
                              z[c->itf], interval_D(c, k), a->g + k * nx,
                              a->v ? a->v + k * nx * c->nw : NULL);
    if (st)
      return st;
  }
  return KIP_OK;
}

static int ms_defects(const nlp *c, const double *z, double *g, double *v) {
  ms_job a = {c, {NULL}, z, g, v};
  int threads = direct_par_lent(c->o->threads);
  int T = direct_par_threads(threads, c->n - 1);
  for (int i = 0; i < T; i++) {
    int st = direct_ms_instance(c->o->ms, i, &a.ms[i]);
    if (st)
      return st;
  }
  return direct_par_run(threads, c->n - 1, ms_share, &a);
}

static Bool eval_f(Index n, Number *z, Bool new_x, Number *obj, void *ud) {
  nlp *c = ud;
  *obj = z[c->itf];
  return TRUE;
}

static Bool eval_grad_f(Index n, Number *z, Bool new_x, Number *g, void *ud) {
  nlp *c = ud;
  memset(g, 0, sizeof(double) * n);
  g[c->itf] = 1;
  return TRUE;
}

static Bool eval_g(Index n, Number *z, Bool new_x, Index m, Number *g,
                   void *ud) {
  nlp *c = ud;
  fill_cache(c, z);
  int nx = c->nx, nu = c->nu;
  double tf = z[c->itf];
  if (c->o->ms) {
    size_t nz = (size_t)c->itf + 1;
    c->msJ_ok = 0;
    if (ms_defects(c, z, g, c->msJ))
      return FALSE;
    memcpy(c->msz, z, nz * sizeof *z);
    c->msJ_ok = 1;
  }
  for (size_t k = 0; !c->o->ms && k + 1 < c->n; k++)
    direct_hs_defect(c->p, node_x(c, z, k), node_u(c, z, k), &c->ev[k],
                     node_x(c, z, k + 1), node_u(c, z, k + 1), &c->ev[k + 1],
                     tf, interval_D(c, k), g + k * nx, NULL, NULL);
  double *gb = g + c->mdef;
  for (size_t k = 0; k < c->n; k++) {
    const double *u = node_u(c, z, k);
    for (int j = 0; j < nu; j++) {
      gb[2 * (k * nu + j)] = u[j] - c->lo[k * nu + j];
      gb[2 * (k * nu + j) + 1] = c->hi[k * nu + j] - u[j];
    }
  }
  return TRUE;
}

/* Jacobian rows: a defect row k,i depends on z_k, z_{k+1} (contiguous in z)
 * and tf; a limit row on x_k and its own control. */
static int jac_nnz(const nlp *c) {
  return c->mdef * c->nw + 2 * (int)c->n * c->nu * (c->nx + 1);
}

static void jac_structure(const nlp *c, Index *ir, Index *jc) {
  int e = 0, nx = c->nx, nu = c->nu;
  for (size_t k = 0; k + 1 < c->n; k++)
    for (int i = 0; i < nx; i++) {
      int row = (int)k * nx + i;
      for (int q = 0; q < 2 * c->nzn; q++)
        ir[e] = row, jc[e++] = (int)k * c->nzn + q;
      ir[e] = row, jc[e++] = c->itf;
    }
  for (size_t k = 0; k < c->n; k++)
    for (int j = 0; j < nu; j++)
      for (int side = 0; side < 2; side++) {
        int row = c->mdef + 2 * ((int)k * nu + j) + side;
        for (int q = 0; q < nx; q++)
          ir[e] = row, jc[e++] = (int)k * c->nzn + q;
        ir[e] = row, jc[e++] = (int)k * c->nzn + nx + j;
      }
}

static int jac_values(const nlp *c, const double *z, double *v) {
  int nx = c->nx, nu = c->nu;
  double tf = z[c->itf], d[OCP_MAXX];
  /* direct_hs_defect's Jacobian rows are laid out exactly as the structure:
   * x_k, u_k, x_{k+1}, u_{k+1}, tf. */
  for (size_t k = 0; !c->o->ms && k + 1 < c->n; k++)
    direct_hs_defect(c->p, node_x(c, z, k), node_u(c, z, k), &c->ev[k],
                     node_x(c, z, k + 1), node_u(c, z, k + 1), &c->ev[k + 1],
                     tf, interval_D(c, k), d, v + k * nx * c->nw, NULL);
  int e = c->mdef * c->nw;
  for (size_t k = 0; k < c->n; k++)
    for (int j = 0; j < nu; j++) {
      const double *dlo = c->dlo + (k * nu + j) * nx;
      const double *dhi = c->dhi + (k * nu + j) * nx;
      for (int q = 0; q < nx; q++)
        v[e++] = -dlo[q];
      v[e++] = 1;
      for (int q = 0; q < nx; q++)
        v[e++] = dhi[q];
      v[e++] = -1;
    }
  return 1;
}

static Bool eval_jac_g(Index n, Number *z, Bool new_x, Index m, Index nele,
                       Index *ir, Index *jc, Number *v, void *ud) {
  nlp *c = ud;
  if (!v) {
    jac_structure(c, ir, jc);
    return TRUE;
  }
  fill_cache(c, z);
  if (c->o->ms && c->msJ_ok &&
      !memcmp(c->msz, z, ((size_t)c->itf + 1) * sizeof *z)) {
    memcpy(v, c->msJ, sizeof(double) * c->mdef * c->nw);
  } else if (c->o->ms) {
    double *g = malloc(sizeof(double) * c->mdef);
    int ok = g && !ms_defects(c, z, g, v);
    free(g);
    if (!ok)
      return FALSE;
  }
  jac_values(c, z, v);
  return TRUE;
}

/* ---- Hessian of the Lagrangian
 * ------------------------------------------------ */

/* Interval k's defect couples z_k, z_{k+1} and tf; the limits at node k
 * involve x_k only.  The lower triangle is stored without duplicates:
 * node blocks (z_k, z_k), off-diagonal blocks (z_{k+1}, z_k), the tf row
 * (tf, z_k), and (tf, tf). */
typedef struct hess_layout {
  int tri;                   /* entries of a node block's lower triangle */
  int node, od, tfrow, tftf; /* offsets of the four groups */
} hess_layout;

static hess_layout layout(const nlp *c) {
  hess_layout L;
  int n = (int)c->n, m = c->nzn;
  L.tri = m * (m + 1) / 2;
  L.node = 0;
  L.od = n * L.tri;
  L.tfrow = L.od + (n - 1) * m * m;
  L.tftf = L.tfrow + n * m;
  return L;
}

static int hess_nnz(const nlp *c) {
  return layout(c).tftf + 1;
}

static void hess_structure(const nlp *c, Index *ir, Index *jc) {
  hess_layout L = layout(c);
  int m = c->nzn, e;
  for (size_t k = 0; k < c->n; k++) {
    int b = (int)k * m;
    e = L.node + (int)k * L.tri;
    for (int r = 0; r < m; r++)
      for (int q = 0; q <= r; q++)
        ir[e] = b + r, jc[e++] = b + q;
    e = L.tfrow + (int)k * m;
    for (int q = 0; q < m; q++)
      ir[e] = c->itf, jc[e++] = b + q;
    if (k + 1 < c->n) {
      e = L.od + (int)k * m * m;
      for (int r = 0; r < m; r++)
        for (int q = 0; q < m; q++)
          ir[e] = b + m + r, jc[e++] = b + q;
    }
  }
  ir[L.tftf] = jc[L.tftf] = c->itf;
}

/* Second derivatives of -mlo lo(x) + mhi hi(x) at one node (nx x nx), by
 * forward differences of the analytic limit derivatives, symmetrized. */
static void limit_hessian(const nlp *c, const double *x, const double *mlo,
                          const double *mhi, double *H) {
  const ocp *p = c->p;
  int nx = c->nx, nu = c->nu;
  double lo[OCP_MAXU], hi[OCP_MAXU], dlo[OCP_MAXU * OCP_MAXX],
      dhi[OCP_MAXU * OCP_MAXX], G0[OCP_MAXX], G1[OCP_MAXX], xp[OCP_MAXX],
      Jfd[OCP_MAXX * OCP_MAXX];
  memcpy(xp, x, sizeof(double) * nx);
  for (int q = -1; q < nx; q++) {
    double eps = q >= 0 ? 1e-7 * fmax(1.0, fabs(x[q])) : 0;
    if (q >= 0)
      xp[q] = x[q] + eps;
    p->bounds(p, xp, lo, hi, dlo, dhi);
    double *G = q >= 0 ? G1 : G0;
    for (int r = 0; r < nx; r++) {
      G[r] = 0;
      for (int j = 0; j < nu; j++)
        G[r] += -mlo[j] * dlo[j * nx + r] + mhi[j] * dhi[j * nx + r];
    }
    if (q >= 0) {
      xp[q] = x[q];
      for (int r = 0; r < nx; r++)
        Jfd[r * nx + q] = (G1[r] - G0[r]) / eps;
    }
  }
  for (int r = 0; r < nx; r++)
    for (int q = 0; q < nx; q++)
      H[r * nx + q] = 0.5 * (Jfd[r * nx + q] + Jfd[q * nx + r]);
}

/* Index of (r, q), r >= q, in a node block's lower triangle. */
static int tri_index(int r, int q) {
  return r * (r + 1) / 2 + q;
}

static void add_node_block(double *v, const hess_layout *L, size_t k, int r0,
                           int q0, const double *H, int ldh, int m) {
  /* The m x m block of H at (r0, q0), lower triangle, into node k's
   * block. */
  for (int r = 0; r < m; r++)
    for (int q = 0; q <= r; q++)
      v[L->node + (int)k * L->tri + tri_index(r, q)] +=
          H[(r0 + r) * ldh + q0 + q];
}

/* Every interval's Hessian (direct_hs_hessian) into c->hwin, the intervals
 * shared among the threads (direct_par.h): a large share of a collocation
 * iteration. */
typedef struct hess_job {
  const nlp *c;
  const double *z, *lambda;
} hess_job;

static int hess_share(void *arg, int part, size_t k0, size_t k1) {
  enum { NW = 2 * (OCP_MAXX + OCP_MAXU) + 1 };
  const hess_job *a = arg;
  const nlp *c = a->c;
  int nw = c->nw, mm = c->nzn;
  double w[NW];
  for (size_t k = k0; k < k1; k++) {
    memcpy(w, a->z + k * mm, sizeof(double) * 2 * mm);
    w[nw - 1] = a->z[c->itf];
    if (c->o->hess_p) {
      direct_hs_hessian(c->o->hess_p, w, &c->evh[k], &c->evh[k + 1],
                        interval_D(c, k), a->lambda + k * c->nx,
                        c->hwin + k * nw * nw);
      continue;
    }
    direct_hs_hessian(c->p, w, &c->ev[k], &c->ev[k + 1], interval_D(c, k),
                      a->lambda + k * c->nx, c->hwin + k * nw * nw);
  }
  return KIP_OK;
}

static int hess_nodes(void *arg, int part, size_t k0, size_t k1) {
  const hess_job *a = arg;
  const nlp *c = a->c;
  for (size_t k = k0; k < k1; k++)
    direct_eval_at(c->o->hess_p, node_x(c, a->z, k), node_u(c, a->z, k),
                   &c->evh[k]);
  return KIP_OK;
}

static int window_hessians(nlp *c, const double *z, const double *lambda) {
  size_t nint = c->n - 1;
  if (!c->hwin && !(c->hwin = malloc(sizeof(double) * nint * c->nw * c->nw)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  hess_job a = {c, z, lambda};
  if (c->o->hess_p) {
    if (!c->evh && !(c->evh = malloc(c->n * sizeof *c->evh)))
      return kip_error(KIP_ESYSTEM, "out of memory");
    int st =
        direct_par_run(direct_par_lent(c->o->threads), c->n, hess_nodes, &a);
    if (st)
      return st;
  }
  return direct_par_run(direct_par_lent(c->o->threads), nint, hess_share, &a);
}

static Bool eval_h(Index n, Number *z, Bool new_x, Number obj_factor, Index m,
                   Number *lambda, Bool new_lambda, Index nele, Index *ir,
                   Index *jc, Number *v, void *ud) {
  nlp *c = ud;
  if (!v) {
    hess_structure(c, ir, jc);
    return TRUE;
  }
  fill_cache(c, z);
  hess_layout L = layout(c);
  int nx = c->nx, nu = c->nu, mm = c->nzn, nw = c->nw;
  if (window_hessians(c, z, lambda))
    return FALSE;
  memset(v, 0, sizeof(double) * nele);
  for (size_t k = 0; k + 1 < c->n; k++) {
    const double *H = c->hwin + k * nw * nw;
    add_node_block(v, &L, k, 0, 0, H, nw, mm);
    add_node_block(v, &L, k + 1, mm, mm, H, nw, mm);
    for (int r = 0; r < mm; r++)
      for (int q = 0; q < mm; q++)
        v[L.od + (int)k * mm * mm + r * mm + q] += H[(mm + r) * nw + q];
    for (int q = 0; q < mm; q++) {
      v[L.tfrow + (int)k * mm + q] += H[(nw - 1) * nw + q];
      v[L.tfrow + (int)(k + 1) * mm + q] += H[(nw - 1) * nw + mm + q];
    }
    v[L.tftf] += H[(nw - 1) * nw + nw - 1];
  }
  double Hl[OCP_MAXX * OCP_MAXX], mlo[OCP_MAXU], mhi[OCP_MAXU];
  for (size_t k = 0; k < c->n; k++) {
    for (int j = 0; j < nu; j++) {
      mlo[j] = lambda[c->mdef + 2 * (k * nu + j)];
      mhi[j] = lambda[c->mdef + 2 * (k * nu + j) + 1];
    }
    limit_hessian(c, node_x(c, z, k), mlo, mhi, Hl);
    add_node_block(v, &L, k, 0, 0, Hl, nx, nx);
  }
  return TRUE;
}

/* ---- iteration history
 * ---------------------------------------------------------- */

static Bool intermediate(Index alg_mod, Index iter, Number obj, Number inf_pr,
                         Number inf_du, Number mu, Number d_norm, Number reg,
                         Number alpha_du, Number alpha_pr, Index ls_trials,
                         void *ud) {
  nlp *c = ud;
  c->iterations = iter;
  c->dual_inf = inf_du;
  const direct_solve_opts *o = c->o;
  if (o->stall_iters > 0 && iter > 0) {
    c->still =
        fabs(obj - c->last_obj) <= o->stall_rel * fabs(obj) ? c->still + 1 : 0;
    /* IPOPT calls this before its own convergence test of the iterate, so
     * the rule waits one iteration: where IPOPT's tolerance holds it stops
     * first and says so, and "stalled" means only the rule stopped it. */
    int met = c->still >= o->stall_iters && inf_pr <= o->constr_tol;
    c->stalled = met && c->stall_pending;
    c->stall_pending = met;
  }
  c->last_obj = obj;
  if (iter == 0 || !o->hist || !o->iter_total)
    return !c->stalled;
  int it = ++*o->iter_total;
  /* The history's "error norm" is the primal infeasibility (defects and
   * limits: the boundary conditions themselves hold exactly), the step the
   * primal step length alpha. */
  ocp_history_add(o->hist, it, obj, inf_pr, obj, alpha_pr,
                  ocp_wall_time() - o->wall0);
  return !c->stalled;
}

/* ---- solve
 * ------------------------------------------------------------------------ */

void direct_residuals(const ocp *p, const direct_point *d, double *max_defect,
                      double *bound_violation) {
  int nx = p->nx, nu = p->nu;
  double dm = 0, bv = 0, def[OCP_MAXX], lo[OCP_MAXU], hi[OCP_MAXU];
  direct_eval e0, e1;
  direct_eval_at(p, d->x, d->u, &e0);
  for (size_t k = 0; k < d->n; k++) {
    const double *x = d->x + k * nx, *u = d->u + k * nu;
    if (k + 1 < d->n) {
      direct_eval_at(p, x + nx, u + nu, &e1);
      direct_hs_defect(p, x, u, &e0, x + nx, u + nu, &e1, d->tf,
                       d->tau[k + 1] - d->tau[k], def, NULL, NULL);
      for (int i = 0; i < nx; i++)
        dm = fmax(dm, fabs(def[i]));
      e0 = e1;
    }
    p->bounds(p, x, lo, hi, NULL, NULL);
    for (int j = 0; j < nu; j++)
      bv = fmax(bv, fmax(lo[j] - u[j], u[j] - hi[j]));
  }
  *max_defect = dm;
  *bound_violation = bv;
}

static const char *status_text(int st) {
  switch (st) {
  case Solve_Succeeded: return "solved";
  case Solved_To_Acceptable_Level: return "solved to an acceptable level";
  case Infeasible_Problem_Detected:
    return "converged to a point of local infeasibility";
  case Search_Direction_Becomes_Too_Small: return "search direction too small";
  case Diverging_Iterates: return "iterates diverging";
  case User_Requested_Stop: return "stopped";
  case Feasible_Point_Found: return "feasible point found";
  case Maximum_Iterations_Exceeded: return "iteration limit reached";
  case Restoration_Failed: return "restoration phase failed";
  case Error_In_Step_Computation: return "error in step computation";
  case Maximum_CpuTime_Exceeded: return "time limit reached";
  case Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
  case Invalid_Problem_Definition: return "invalid problem definition";
  case Invalid_Option: return "invalid option";
  case Invalid_Number_Detected: return "invalid number (NaN or Inf) detected";
  case Insufficient_Memory: return "insufficient memory";
  default: return "internal error";
  }
}

static int nlp_alloc(nlp *c, const ocp *p, const direct_point *d) {
  memset(c, 0, sizeof *c);
  c->p = p;
  c->tau = d->tau;
  c->n = d->n;
  c->nx = p->nx;
  c->nu = p->nu;
  c->nzn = p->nx + p->nu;
  c->nw = 2 * c->nzn + 1;
  c->itf = (int)d->n * c->nzn;
  c->mdef = (int)(d->n - 1) * p->nx;
  size_t n = d->n;
  c->ev = malloc(n * sizeof *c->ev);
  c->lo = malloc(n * p->nu * sizeof *c->lo);
  c->hi = malloc(n * p->nu * sizeof *c->hi);
  c->dlo = malloc(n * p->nu * p->nx * sizeof *c->dlo);
  c->dhi = malloc(n * p->nu * p->nx * sizeof *c->dhi);
  c->zc = malloc(((size_t)c->itf + 1) * sizeof *c->zc);
  if (!c->zc || !c->ev || !c->lo || !c->hi || !c->dlo || !c->dhi)
    return kip_error(KIP_ESYSTEM, "out of memory (NLP of %zu nodes)", n);
  return KIP_OK;
}

static void nlp_free(nlp *c) {
  free(c->ev);
  free(c->lo);
  free(c->hi);
  free(c->dlo);
  free(c->dhi);
  free(c->zc);
  free(c->msJ);
  free(c->msz);
  free(c->hwin);
  free(c->evh);
}

/* z from d, with the variable bounds: the end states fixed, tf positive,
 * the states within the stop-torque constraint's bounds. */
static void pack(const ocp *p, const direct_point *d, const nlp *c, double *z,
                 double *zl, double *zu) {
  double xlo[OCP_MAXX], xhi[OCP_MAXX];
  ocp_state_bounds(p, xlo, xhi);
  for (size_t k = 0; k < d->n; k++) {
    double *zk = z + k * c->nzn;
    memcpy(zk, d->x + k * p->nx, sizeof(double) * p->nx);
    memcpy(zk + p->nx, d->u + k * p->nu, sizeof(double) * p->nu);
    for (int q = 0; q < c->nzn; q++) {
      zl[k * c->nzn + q] = q < p->nx && isfinite(xlo[q]) ? xlo[q] : -1e20;
      zu[k * c->nzn + q] = q < p->nx && isfinite(xhi[q]) ? xhi[q] : 1e20;
    }
  }
  for (int i = 0; i < p->nx; i++) {
    z[i] = zl[i] = zu[i] = p->x0[i];
    size_t e = (d->n - 1) * c->nzn + i;
    z[e] = zl[e] = zu[e] = p->xf[i];
  }
  z[c->itf] = d->tf;
  zl[c->itf] = 1e-3 * d->tf; /* a final time can only shrink so far */
  zu[c->itf] = 1e3 * d->tf;
}

static void unpack(const ocp *p, const nlp *c, const double *z,
                   const double *mg, const double *ml, const double *mu,
                   direct_point *d) {
  for (size_t k = 0; k < d->n; k++)
    for (int i = 0; i < p->nx; i++)
      d->mx[k * p->nx + i] = ml[k * c->nzn + i] - mu[k * c->nzn + i];
  for (size_t k = 0; k < d->n; k++) {
    memcpy(d->x + k * p->nx, z + k * c->nzn, sizeof(double) * p->nx);
    memcpy(d->u + k * p->nu, z + k * c->nzn + p->nx, sizeof(double) * p->nu);
  }
  d->tf = z[c->itf];
  memcpy(d->mu, mg, sizeof(double) * c->mdef);
  for (size_t k = 0; k < d->n; k++)
    for (int j = 0; j < p->nu; j++) {
      d->mlo[k * p->nu + j] = mg[c->mdef + 2 * (k * p->nu + j)];
      d->mhi[k * p->nu + j] = mg[c->mdef + 2 * (k * p->nu + j) + 1];
    }
  d->has_mult = 1;
  d->mu_at_end = c->o->ms != NULL;
}

/* The control scale (the limits' magnitude at x0) so that IPOPT sees
 * torques of order one; states and tf are of order one already. */
static void scaling(const ocp *p, const nlp *c, double *zs, double *gs) {
  double lo[OCP_MAXU], hi[OCP_MAXU], us[OCP_MAXU];
  p->bounds(p, p->x0, lo, hi, NULL, NULL);
  for (int j = 0; j < p->nu; j++)
    us[j] = 1.0 / fmax(1.0, fmax(fabs(lo[j]), fabs(hi[j])));
  for (size_t k = 0; k < c->n; k++) {
    for (int i = 0; i < p->nx; i++)
      zs[k * c->nzn + i] = 1;
    for (int j = 0; j < p->nu; j++) {
      zs[k * c->nzn + p->nx + j] = us[j];
      gs[c->mdef + 2 * (k * p->nu + j)] = us[j];
      gs[c->mdef + 2 * (k * p->nu + j) + 1] = us[j];
    }
  }
  zs[c->itf] = 1;
  for (int r = 0; r < c->mdef; r++)
    gs[r] = 1;
}

static void set_options(IpoptProblem ip, const direct_solve_opts *o) {
  AddIpoptIntOption(ip, "print_level",
                    getenv("KIP_IPOPT_PRINT") ? atoi(getenv("KIP_IPOPT_PRINT"))
                                              : 0);
  AddIpoptStrOption(ip, "sb", "yes");
  /* IPOPT reads ./ipopt.opt by default: a stray one in the user's directory
   * would change the answer without a word.  Every option is set here. */
  AddIpoptStrOption(ip, "option_file_name", "");
  AddIpoptIntOption(ip, "max_iter", o->max_iter);
  AddIpoptNumOption(ip, "tol", o->tol);
  AddIpoptNumOption(ip, "constr_viol_tol", o->constr_tol);
  /* An "acceptable" stop must still satisfy the constraints: only the
   * optimality measure may be looser. */
  AddIpoptNumOption(ip, "acceptable_tol", 1e3 * o->tol);
  AddIpoptNumOption(ip, "acceptable_constr_viol_tol", o->constr_tol);
  AddIpoptStrOption(ip, "nlp_scaling_method", "user-scaling");
  /* No relaxation of the limits: the output promises lo <= u <= hi at every
   * node, not within IPOPT's default relative 1e-8. */
  AddIpoptNumOption(ip, "bound_relax_factor", 0);
  /* IPOPT's default lets MUMPS allocate (and clear) ten times its
   * estimate at every factorization, a large share of the run time on the
   * kip-up's meshes.  MUMPS asks for more when it needs it. */
  AddIpoptIntOption(ip, "mumps_mem_percent", 10);
  /* A fixed ordering (approximate minimum fill), so that a run repeats:
   * the kip-up's NLP has several local minima close in t_f, and rounding
   * differences between orderings were enough to pick another.  (METIS,
   * 5, factorizes the fine shooting mesh's KKT system faster, but the
   * iterations change with it: some runs got cheaper, the stop study
   * dearer, and it ended in other local minima there.) */
  AddIpoptIntOption(ip, "mumps_pivot_order", 2);
  AddIpoptStrOption(ip, "mu_strategy", "adaptive");
  AddIpoptStrOption(ip, "hessian_approximation",
                    o->exact_hessian ? "exact" : "limited-memory");
  if (o->refined) {
    /* The refined shooting mesh starts next to the coarse mesh's optimum,
     * and its KKT system (18 000 rows on the kip-up's 1000 intervals) is
     * factorized serially while the integrations share the cores.  MUMPS's
     * own scaling is recomputed at every factorization, and the NLP is
     * scaled already: without it the kip-up's refined mesh took 50
     * iterations against 62, each cheaper.  (It is left on for the other
     * meshes, where it was measured with the limited-memory Hessian and
     * cost iterations.) */
    AddIpoptIntOption(ip, "mumps_scaling", 0);
  }
  if (o->ms && o->exact_hessian) {
    /* A bang-bang optimum's Lagrangian has no curvature in the controls, so
     * the shooting meshes' Newton systems often have the wrong inertia, and
     * IPOPT regularizes the Hessian, starting from 1e-4 (its default) each
     * time it has none from the last iteration: steps that near-gradient
     * make little progress.  Starting from 1e-6 took the kip-up's fine
     * mesh from 50 iterations to 41, the earlier stop reading's run from
     * 19.5 s to 8.8 s, the 16-start search from 47 s to 45 s, with the
     * same optima (1e-8 and 1e-10 also gave 41, 1e-7 48, 1e-2 51).  The
     * fine mesh's count moves by ten or more with the last digits of its
     * start (the 16 starts' converging ones took 21-72 from the same
     * coarse optimum), so the earlier reading's halving is the measure. */
    AddIpoptNumOption(ip, "first_hessian_perturbation", 1e-6);
  }
  if (!o->ms) {
    /* Where the collocation's Newton system has the wrong inertia far
     * from a minimum, IPOPT raises the Hessian's regularization until it
     * has the right one, up to 1e20 by default.  Above about 1e6 the KKT
     * matrix's pivots spread over many orders, MUMPS delays them and asks
     * for more workspace at each factorization: in one of the 16-start
     * search's starts (program a 0.8 ts 1.0 b 0.3 th2 1.1) fourteen
     * iterations at regularizations of 1e11 down to 1e5 took 10 of its 16
     * s, with MUMPS's workspace grown to 100 times its estimate.  Capped at
     * 1e6, IPOPT treats such a step as failed and restores feasibility
     * instead: that start took 5.9 s to the same optimum, the search 37.1
     * s instead of 33 s with the same 10 of 16 converged and the same best;
     * the default run does not reach the cap (the same t_f to the last
     * digit); the 200 ft-lb run does, and its t_f moved by 2.4e-7 s
     * (1e8 gave the same, 1e10 left it unchanged but the search at 34.7 s). */
    AddIpoptNumOption(ip, "max_hessian_perturbation", 1e6);
  }
  if (o->warm) {
    /* Start at the interpolated solution and its multipliers, close to the
     * barrier's end: pushing them into the interior (or a larger mu_init,
     * or a primal-only warm start) cost the kip-up's refined meshes several
     * times the iterations; a smaller mu_init (1e-8) made IPOPT wander. */
    AddIpoptStrOption(ip, "warm_start_init_point", "yes");
    AddIpoptNumOption(ip, "warm_start_bound_push", 1e-9);
    AddIpoptNumOption(ip, "warm_start_slack_bound_push", 1e-9);
    AddIpoptNumOption(ip, "warm_start_mult_bound_push", 1e-9);
    AddIpoptNumOption(ip, "mu_init", 1e-6);
  }
}

/* MUMPS allocates its work arrays (megabytes on the refined mesh) afresh
 * at every factorization and frees them after.  Above glibc's mmap
 * threshold each is a new mapping whose pages fault in zeroed, then go
 * back to the kernel: the kip-up's direct run spent a noticeable part of
 * its time in the kernel doing so, and far less with freed memory kept in
 * the heap instead (up to 256 MB). */
static void keep_freed_memory(void) {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

int direct_solve(const ocp *p, direct_point *d, const direct_solve_opts *o,
                 direct_solve_info *info) {
  memset(info, 0, sizeof *info);
  keep_freed_memory();
  double t0 = ocp_wall_time();
  nlp c;
  int st = nlp_alloc(&c, p, d);
  c.o = o;
  if (!st && o->ms) {
    c.msJ = malloc(sizeof(double) * c.mdef * c.nw);
    c.msz = malloc(((size_t)c.itf + 1) * sizeof *c.msz);
    if (!c.msJ || !c.msz)
      st = kip_error(KIP_ESYSTEM, "out of memory (NLP of %zu nodes)", d->n);
  }
  int nz = c.itf + 1, m = c.mdef + 2 * (int)d->n * p->nu;
  double *z = malloc(nz * sizeof *z), *zl = malloc(nz * sizeof *zl),
         *zu = malloc(nz * sizeof *zu), *zs = malloc(nz * sizeof *zs);
  double *gl = malloc(m * sizeof *gl), *gu = malloc(m * sizeof *gu),
         *gs = malloc(m * sizeof *gs), *mg = calloc(m, sizeof *mg);
  double *ml = calloc(nz, sizeof *ml), *mu = calloc(nz, sizeof *mu);
  IpoptProblem ip = NULL;
  if (!st &&
      (!z || !zl || !zu || !zs || !gl || !gu || !gs || !mg || !ml || !mu))
    st = kip_error(KIP_ESYSTEM, "out of memory (NLP of %zu nodes)", d->n);
  if (!st) {
    pack(p, d, &c, z, zl, zu);
    for (int r = 0; r < m; r++) {
      gl[r] = 0;
      gu[r] = r < c.mdef ? 0 : 1e20;
    }
    if (o->warm && d->has_mult) {
      for (size_t k = 0; k < d->n; k++)
        for (int i = 0; i < p->nx; i++) {
          double v = d->mx[k * p->nx + i];
          ml[k * c.nzn + i] = fmax(v, 0);
          mu[k * c.nzn + i] = fmax(-v, 0);
        }
      memcpy(mg, d->mu, sizeof(double) * c.mdef);
      for (size_t k = 0; k < d->n; k++)
        for (int j = 0; j < p->nu; j++) {
          mg[c.mdef + 2 * (k * p->nu + j)] = d->mlo[k * p->nu + j];
          mg[c.mdef + 2 * (k * p->nu + j) + 1] = d->mhi[k * p->nu + j];
        }
    }
    ip = CreateIpoptProblem(nz, zl, zu, m, gl, gu, jac_nnz(&c),
                            o->exact_hessian ? hess_nnz(&c) : 0, 0, eval_f,
                            eval_g, eval_grad_f, eval_jac_g, eval_h);
    if (!ip)
      st = kip_error(KIP_ENUMERIC, "IPOPT rejected the problem definition");
  }
  if (!st) {
    set_options(ip, o);
    scaling(p, &c, zs, gs);
    SetIpoptProblemScaling(ip, 1.0, zs, gs);
    SetIntermediateCallback(ip, intermediate);
    double obj;
    int ist = IpoptSolve(ip, z, NULL, &obj, mg, ml, mu, &c);
    unpack(p, &c, z, mg, ml, mu, d);
    info->status = ist;
    info->status_text = status_text(ist);
    info->iterations = c.iterations;
    info->dual_inf = c.dual_inf;
    info->infeasible =
        ist == Infeasible_Problem_Detected || ist == Restoration_Failed;
    info->iteration_limit = ist == Maximum_Iterations_Exceeded;
    direct_residuals(p, d, &info->max_defect, &info->bound_violation);
    if (o->ms) {
      /* the shooting defects, not the collocation rule's */
      info->max_defect = INFINITY;
      if (!ms_defects(&c, z, mg, NULL)) {
        info->max_defect = 0;
        for (int r = 0; r < c.mdef; r++)
          info->max_defect = fmax(info->max_defect, fabs(mg[r]));
      }
    }
    info->stalled = c.stalled && ist == User_Requested_Stop;
    int ok = ist == Solve_Succeeded || ist == Solved_To_Acceptable_Level ||
             info->stalled;
    if (!ok)
      st = kip_error(KIP_ENUMERIC,
                     "IPOPT: %s after %d iterations (mesh of %zu nodes; max "
                     "defect %.3g, limit violation %.3g N m, tf %.6g s)",
                     info->status_text, c.iterations, d->n, info->max_defect,
                     fmax(0, info->bound_violation), d->tf);
    else if (info->max_defect > 10 * o->constr_tol)
      st = kip_error(KIP_ENUMERIC,
                     "IPOPT reported success but the max defect is %.3g "
                     "(tolerance %.3g)",
                     info->max_defect, o->constr_tol);
  }
  if (ip)
    FreeIpoptProblem(ip);
  free(z), free(zl), free(zu), free(zs), free(gl), free(gu), free(gs);
  free(mg), free(ml), free(mu);
  nlp_free(&c);
  info->seconds = ocp_wall_time() - t0;
  return st;
}
