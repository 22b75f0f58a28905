#include "kip_model.h"

#include <math.h>
#include <string.h>

void kip_consts_from_links(const kip_links *L, kip_consts *c) {
  c->A = 0.5 * (L->m1 * L->r1 * L->r1 + L->I1 + L->m2 * L->r2 * L->r2 + L->I2 +
                L->m2 * L->l1 * L->l1 + L->I3 + L->m3 * L->r3 * L->r3 +
                L->m3 * L->l1 * L->l1 + L->m3 * L->l2 * L->l2 + L->IB);
  c->B = L->m2 * L->r2 * L->l1;
  c->C = L->m3 * L->l1 * L->l2;
  c->D = L->m3 * L->r3 * L->l1;
  c->E = L->m3 * L->r3 * L->l2;
  c->F = 0.5 * (L->m2 * L->r2 * L->r2 + L->I2 + L->m3 * L->l2 * L->l2 +
                L->m3 * L->r3 * L->r3 + L->I3);
  c->J = L->m3 * L->r3 * L->r3 + L->I3;
  c->M = L->m1 * L->g * L->r1;
  c->N = (L->m2 + L->m3) * L->g * L->l1;
  c->V = L->m3 * L->g * L->l2;
  c->W = L->m2 * L->g * L->r2;
  c->R = L->m3 * L->g * L->r3;
}

/* The mass matrix depends on theta and psi only, through cos theta,
 * cos(theta+psi) and cos psi.  Writing each entry as
 *   k0 + kBC cos th + kD cos(th+ps) + kE cos ps
 * gives all derivatives the Jacobian needs from one table. */
typedef struct {
  double k0, kBC, kD, kE;
} mass_entry;

static void mass_table(const kip_consts *c, mass_entry t[3][3]) {
  double BC = c->B + c->C;
  mass_entry m11 = {2 * c->A, 2 * BC, 2 * c->D, 2 * c->E};
  mass_entry m12 = {2 * c->F, BC, c->D, 2 * c->E};
  mass_entry m13 = {c->J, 0, c->D, c->E};
  mass_entry m22 = {2 * c->F, 0, 0, 2 * c->E};
  mass_entry m23 = {c->J, 0, 0, c->E};
  mass_entry m33 = {c->J, 0, 0, 0};
  t[0][0] = m11;
  t[0][1] = t[1][0] = m12;
  t[0][2] = t[2][0] = m13;
  t[1][1] = m22;
  t[1][2] = t[2][1] = m23;
  t[2][2] = m33;
}

/* cos and sin of the angles the mass matrix depends on, computed once for
 * all its derivatives (the Jacobians take seven of them per evaluation). */
typedef struct {
  double c, s;
} cos_sin;
typedef struct {
  cos_sin th, ps, thps;
} mass_angles;

static mass_angles angles_of(double th, double ps) {
  mass_angles a = {{cos(th), sin(th)}, {cos(ps), sin(ps)}, {0, 0}};
  a.thps.c = cos(th + ps);
  a.thps.s = sin(th + ps);
  return a;
}

/* d^k cos(x)/dx^k by phase shift. */
static double dcos(cos_sin x, int k) {
  switch (k & 3) {
  case 0: return x.c;
  case 1: return -x.s;
  case 2: return -x.c;
  default: return x.s;
  }
}

/* Derivative orders: dth, dps in {0,1,2}. */
static void mass_deriv(const mass_entry t[3][3], const mass_angles *a, int dth,
                       int dps, double out[3][3]) {
  /* cos th depends on th only, cos ps on ps only, cos(th+ps) on both. */
  double cth = dps ? 0 : dcos(a->th, dth);
  double cps = dth ? 0 : dcos(a->ps, dps);
  double cthps = dcos(a->thps, dth + dps);
  int const_term = (dth == 0 && dps == 0);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      out[i][j] = (const_term ? t[i][j].k0 : 0) + t[i][j].kBC * cth +
                  t[i][j].kD * cthps + t[i][j].kE * cps;
}

/* M alone, as mass_deriv(t, a, 0, 0) gives it to the bit, without the
 * table: every right-hand side needs it, and the table's zero terms add
 * nothing (k0 + 0 cos x is k0 exactly, the k0 all being nonzero). */
static void mass_matrix_of(const kip_consts *c, const mass_angles *a,
                           double Mq[3][3]) {
  double BC = c->B + c->C, cth = a->th.c, cps = a->ps.c, cthps = a->thps.c;
  Mq[0][0] = 2 * c->A + 2 * BC * cth + 2 * c->D * cthps + 2 * c->E * cps;
  Mq[0][1] = Mq[1][0] = 2 * c->F + BC * cth + c->D * cthps + 2 * c->E * cps;
  Mq[0][2] = Mq[2][0] = c->J + c->D * cthps + c->E * cps;
  Mq[1][1] = 2 * c->F + 2 * c->E * cps;
  Mq[1][2] = Mq[2][1] = c->J + c->E * cps;
  Mq[2][2] = c->J;
}

void kip_mass_matrix(const kip_consts *c, double theta, double psi,
                     double Mq[3][3]) {
  mass_angles a = angles_of(theta, psi);
  mass_matrix_of(c, &a, Mq);
}

/* sin of the three absolute link angles the gravity terms need (and
 * their cos, for the potential's Hessian in the Jacobians). */
typedef struct {
  cos_sin ph, phth, phthps;
} gravity_angles;

static gravity_angles gravity_angles_of(double ph, double th, double ps) {
  gravity_angles g = {{cos(ph), sin(ph)},
                      {cos(ph + th), sin(ph + th)},
                      {cos(ph + th + ps), sin(ph + th + ps)}};
  return g;
}

/* kip_rhs_free with the sines already known: f and its Jacobians take them
 * from the mass matrix's and the potential's own sincos instead of calling
 * sin again on the same arguments (glibc's sincos and sin agree to the
 * bit, so the results are the same; the trigonometry was a quarter of
 * steepest descent's time). */
static void rhs_free_at(const kip_consts *c, const double X[KIP_NX],
                        const mass_angles *a, double s_ph, double s_phth,
                        double s_phthps, double d[3]) {
  /* docs/model.md §3.4, eqs. 2.2.6-2.2.9, term by term as in the thesis. */
  double pd = X[KIP_PHI_DOT], td = X[KIP_THETA_DOT], sd = X[KIP_PSI_DOT];
  double BC = c->B + c->C;
  double s_th = a->th.s, s_thps = a->thps.s, s_ps = a->ps.s;
  double g1 = (c->M + c->N) * s_ph;
  double g2 = (c->V + c->W) * s_phth;
  double g3 = c->R * s_phthps;
  d[0] = pd * td * (2 * BC * s_th + 2 * c->D * s_thps) +
         pd * sd * (2 * c->D * s_thps + 2 * c->E * s_ps) +
         td * sd * (2 * c->D * s_thps + 2 * c->E * s_ps) +
         td * td * (BC * s_th + c->D * s_thps) +
         sd * sd * (c->D * s_thps + c->E * s_ps) - g1 - g2 - g3;
  d[1] = sd * (2 * pd + 2 * td + sd) * c->E * s_ps -
         pd * pd * (BC * s_th + c->D * s_thps) - g2 - g3;
  d[2] = -pd * pd * (c->D * s_thps + c->E * s_ps) - td * td * c->E * s_ps -
         2 * pd * td * c->E * s_ps - g3;
}

static void rhs_free_sines(const kip_consts *c, const double X[KIP_NX],
                           const mass_angles *a, double d[3]) {
  double ph = X[KIP_PHI], th = X[KIP_THETA], ps = X[KIP_PSI];
  rhs_free_at(c, X, a, sin(ph), sin(ph + th), sin(ph + th + ps), d);
}

void kip_rhs_free(const kip_consts *c, const double X[KIP_NX], double d[3]) {
  mass_angles a = angles_of(X[KIP_THETA], X[KIP_PSI]);
  rhs_free_sines(c, X, &a, d);
}

static double stop_torque(double K, double x, double lo, double hi,
                          double *dtau) {
  if (x >= hi) {
    *dtau = -K;
    return -K * (x - hi);
  }
  if (x <= lo) {
    *dtau = -K;
    return -K * (x - lo);
  }
  *dtau = 0;
  return 0;
}

const char *const kip_stop_names[KIP_NSTOPS] = {"shoulder_lo", "shoulder_hi",
                                                "hip_lo", "hip_hi"};

double kip_stop_angle(const kip_stops *s, int k) {
  const double a[KIP_NSTOPS] = {s->theta_lo, s->theta_hi, s->psi_lo, s->psi_hi};
  return a[k];
}

void kip_stop_penetration(const kip_stops *s, const double X[KIP_NX],
                          double pen[KIP_NSTOPS]) {
  pen[KIP_STOP_SHOULDER_LO] = fmax(0, s->theta_lo - X[KIP_THETA]);
  pen[KIP_STOP_SHOULDER_HI] = fmax(0, X[KIP_THETA] - s->theta_hi);
  pen[KIP_STOP_HIP_LO] = fmax(0, s->psi_lo - X[KIP_PSI]);
  pen[KIP_STOP_HIP_HI] = fmax(0, X[KIP_PSI] - s->psi_hi);
}

void kip_stop_torques(const kip_model *m, const double X[KIP_NX], double tau[2],
                      double dtau[2]) {
  if (!m->use_stops) {
    tau[0] = tau[1] = dtau[0] = dtau[1] = 0;
    return;
  }
  const kip_stops *s = &m->stops;
  tau[0] = stop_torque(s->K, X[KIP_THETA], s->theta_lo, s->theta_hi, &dtau[0]);
  tau[1] = stop_torque(s->K, X[KIP_PSI], s->psi_lo, s->psi_hi, &dtau[1]);
}

/* Solve M x = b for the symmetric positive definite 3x3 mass matrix by
 * Cholesky: this runs in every right-hand-side call of every integration,
 * where a general library call would cost more than the solve itself. */
static void chol3(const double M[3][3], double Lc[3][3]) {
  Lc[0][0] = sqrt(M[0][0]);
  Lc[1][0] = M[1][0] / Lc[0][0];
  Lc[2][0] = M[2][0] / Lc[0][0];
  Lc[1][1] = sqrt(M[1][1] - Lc[1][0] * Lc[1][0]);
  Lc[2][1] = (M[2][1] - Lc[2][0] * Lc[1][0]) / Lc[1][1];
  Lc[2][2] = sqrt(M[2][2] - Lc[2][0] * Lc[2][0] - Lc[2][1] * Lc[2][1]);
}

static void chol3_solve(const double Lc[3][3], const double b[3], double x[3]) {
  double y0 = b[0] / Lc[0][0];
  double y1 = (b[1] - Lc[1][0] * y0) / Lc[1][1];
  double y2 = (b[2] - Lc[2][0] * y0 - Lc[2][1] * y1) / Lc[2][2];
  x[2] = y2 / Lc[2][2];
  x[1] = (y1 - Lc[2][1] * x[2]) / Lc[1][1];
  x[0] = (y0 - Lc[1][0] * x[1] - Lc[2][0] * x[2]) / Lc[0][0];
}

/* chol3_solve for b = e_(j+1), the columns B of the controls: the same
 * operations in the same order, less those on b's zeros, whose results are
 * known exactly (0 / L = +0, 1 - (+-0) = 1, 0 - (+-0) = +0), so the same
 * bits; a sixth of steepest descent's time was in these solves. */
static void chol3_solve_unit(const double Lc[3][3], int j, double x[3]) {
  double y1, y2;
  if (j == 0) {
    y1 = 1 / Lc[1][1];
    y2 = (0.0 - Lc[2][1] * y1) / Lc[2][2];
  } else {
    y1 = 0;
    y2 = 1 / Lc[2][2];
  }
  x[2] = y2 / Lc[2][2];
  x[1] = j == 0 ? (y1 - Lc[2][1] * x[2]) / Lc[1][1]
                : (0.0 - Lc[2][1] * x[2]) / Lc[1][1];
  x[0] = ((0.0 - Lc[1][0] * x[1]) - Lc[2][0] * x[2]) / Lc[0][0];
}

/* A + B u's parts from the factored mass matrix and the free right side
 * d (stops not yet added). */
static void f_split_from(const kip_model *m, const double X[KIP_NX],
                         const double Lc[3][3], const double d_free[3],
                         double Ax[KIP_NX], double Bcols[KIP_NU][KIP_NX]) {
  double d[3] = {d_free[0], d_free[1], d_free[2]}, qdd[3], tau[2], dtau[2];
  kip_stop_torques(m, X, tau, dtau);
  d[1] += tau[0];
  d[2] += tau[1];
  chol3_solve(Lc, d, qdd);
  for (int k = 0; k < 3; k++) {
    Ax[2 * k] = X[2 * k + 1];
    Ax[2 * k + 1] = qdd[k];
  }
  if (!Bcols)
    return;
  for (int j = 0; j < KIP_NU; j++) {
    double col[3];
    chol3_solve_unit(Lc, j, col);
    for (int k = 0; k < 3; k++) {
      Bcols[j][2 * k] = 0;
      Bcols[j][2 * k + 1] = col[k];
    }
  }
}

void kip_f_split(const kip_model *m, const double X[KIP_NX], double Ax[KIP_NX],
                 double Bcols[KIP_NU][KIP_NX]) {
  mass_angles a = angles_of(X[KIP_THETA], X[KIP_PSI]);
  double Mq[3][3], Lc[3][3], d[3];
  mass_matrix_of(&m->c, &a, Mq);
  chol3(Mq, Lc);
  rhs_free_sines(&m->c, X, &a, d);
  f_split_from(m, X, Lc, d, Ax, Bcols);
}

static void f_from_split(const double Ax[KIP_NX],
                         const double B[KIP_NU][KIP_NX], const double u[KIP_NU],
                         double Xdot[KIP_NX]) {
  for (int i = 0; i < KIP_NX; i++)
    Xdot[i] = Ax[i] + (B[0][i] * u[0] + B[1][i] * u[1]);
}

void kip_f(const kip_model *m, const double X[KIP_NX], const double u[KIP_NU],
           double Xdot[KIP_NX]) {
  double Ax[KIP_NX], B[KIP_NU][KIP_NX];
  kip_f_split(m, X, Ax, B);
  f_from_split(Ax, B, u, Xdot);
}

/* Jacobians from the Lagrangian structure M(q) q'' = tau - h(q,q') - U_q
 * with h = M' q' - 1/2 grad_q (q'^T M q'); kip_rhs_free() computes the same
 * d = -h - U_q term by term as the thesis wrote it, so the finite-difference
 * test of these Jacobians also checks the two forms against each other. */

typedef struct {
  double M[3][3];
  double Mq[3][3][3];     /* dM/dq_k, k = phi (zero), theta, psi */
  double Mqq[3][3][3][3]; /* d2M/dq_k dq_l */
} mass_derivs;

static void mass_all(const mass_entry t[3][3], const mass_angles *a,
                     mass_derivs *md) {
  memset(md, 0, sizeof *md);
  mass_deriv(t, a, 0, 0, md->M);
  mass_deriv(t, a, 1, 0, md->Mq[1]);
  mass_deriv(t, a, 0, 1, md->Mq[2]);
  mass_deriv(t, a, 2, 0, md->Mqq[1][1]);
  mass_deriv(t, a, 1, 1, md->Mqq[1][2]);
  memcpy(md->Mqq[2][1], md->Mqq[1][2], sizeof md->Mqq[2][1]); /* mixed */
  mass_deriv(t, a, 0, 2, md->Mqq[2][2]);
}

static double quad(const double Mx[3][3], const double a[3],
                   const double b[3]) {
  double s = 0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      s += a[i] * Mx[i][j] * b[j];
  return s;
}

/* h_i = sum_k (dM/dq_k qd_k) qd |_i - 1/2 qd^T dM/dq_i qd, with the mass
 * derivative family G[k] = dM/dq_k (or its derivative in one more q). */
static void h_of(const double G[3][3][3], const double qd[3], double h[3]) {
  for (int i = 0; i < 3; i++) {
    double s = 0;
    for (int k = 0; k < 3; k++)
      for (int j = 0; j < 3; j++)
        s += G[k][i][j] * qd[k] * qd[j];
    h[i] = s - 0.5 * quad(G[i], qd, qd);
  }
}

/* The state's mass matrix, its factor, the free right side and the
 * gravity angles: what f and its Jacobians share. */
typedef struct {
  mass_derivs md;
  double Lc[3][3], d_free[3];
  gravity_angles ga;
} model_point;

/* The Jacobians at X from what model_point_at found there. */
static void jacobians_from(const kip_model *m, const double X[KIP_NX],
                           const double u[KIP_NU], const model_point *mp,
                           double fX[KIP_NX][KIP_NX],
                           double fu[KIP_NX][KIP_NU]) {
  const kip_consts *c = &m->c;
  const mass_derivs *mdp = &mp->md;
  const gravity_angles *ga = &mp->ga;
  const double(*Lc)[3] = mp->Lc;
  const double *d_free = mp->d_free;
  double qd[3] = {X[KIP_PHI_DOT], X[KIP_THETA_DOT], X[KIP_PSI_DOT]};
  double d[3] = {d_free[0], d_free[1], d_free[2]}, qdd[3], tau[2], dtau[2];
  kip_stop_torques(m, X, tau, dtau);
  d[1] += tau[0] + u[0];
  d[2] += tau[1] + u[1];
  chol3_solve(Lc, d, qdd);

  /* Hessian of the potential U = -(M+N) cos phi - (V+W) cos(phi+th)
   * - R cos(phi+th+ps). */
  double g1 = (c->M + c->N) * ga->ph.c, g2 = (c->V + c->W) * ga->phth.c;
  double g3 = c->R * ga->phthps.c;
  double Uqq[3][3] = {
      {g1 + g2 + g3, g2 + g3, g3}, {g2 + g3, g2 + g3, g3}, {g3, g3, g3}};

  memset(fX, 0, sizeof(double) * KIP_NX * KIP_NX);
  for (int k = 0; k < 3; k++)
    fX[2 * k][2 * k + 1] = 1;

  for (int l = 0; l < 3; l++) {
    /* Position q_l: dd = -dh/dq_l - Uqq[.][l] + stops; then subtract
     * dM/dq_l qdd before solving. */
    double dh[3], rhs[3], col[3];
    h_of(mdp->Mqq[l], qd, dh);
    for (int i = 0; i < 3; i++)
      rhs[i] = -dh[i] - Uqq[i][l];
    if (l == 1)
      rhs[1] += dtau[0];
    if (l == 2)
      rhs[2] += dtau[1];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++)
        rhs[i] -= mdp->Mq[l][i][j] * qdd[j];
    chol3_solve(Lc, rhs, col);
    for (int i = 0; i < 3; i++)
      fX[2 * i + 1][2 * l] = col[i];

    /* Velocity qd_l: h is quadratic in qd, so dh/dqd_l = h(qd, e_l) +
     * h(e_l, qd) in the bilinear form. */
    double hb[3];
    for (int i = 0; i < 3; i++) {
      double s = 0;
      for (int k = 0; k < 3; k++)
        s += mdp->Mq[k][i][l] * qd[k] + mdp->Mq[l][i][k] * qd[k];
      hb[i] = s - quad(mdp->Mq[i], qd, (double[3]){l == 0, l == 1, l == 2});
      rhs[i] = -hb[i];
    }
    chol3_solve(Lc, rhs, col);
    for (int i = 0; i < 3; i++)
      fX[2 * i + 1][2 * l + 1] = col[i];
  }

  for (int j = 0; j < KIP_NU; j++) {
    double col[3];
    chol3_solve_unit(Lc, j, col);
    for (int i = 0; i < 3; i++) {
      fu[2 * i][j] = 0;
      fu[2 * i + 1][j] = col[i];
    }
  }
}

static void model_point_at(const kip_model *m, const double X[KIP_NX],
                           model_point *mp) {
  mass_entry t[3][3];
  mass_table(&m->c, t);
  mass_angles a = angles_of(X[KIP_THETA], X[KIP_PSI]);
  mass_all(t, &a, &mp->md);
  chol3(mp->md.M, mp->Lc);
  mp->ga = gravity_angles_of(X[KIP_PHI], X[KIP_THETA], X[KIP_PSI]);
  rhs_free_at(&m->c, X, &a, mp->ga.ph.s, mp->ga.phth.s, mp->ga.phthps.s,
              mp->d_free);
}

void kip_jacobians(const kip_model *m, const double X[KIP_NX],
                   const double u[KIP_NU], double fX[KIP_NX][KIP_NX],
                   double fu[KIP_NX][KIP_NU]) {
  model_point mp;
  model_point_at(m, X, &mp);
  jacobians_from(m, X, u, &mp, fX, fu);
}

void kip_f_jacobians(const kip_model *m, const double X[KIP_NX],
                     const double u[KIP_NU], double Xdot[KIP_NX],
                     double fX[KIP_NX][KIP_NX], double fu[KIP_NX][KIP_NU]) {
  model_point mp;
  model_point_at(m, X, &mp);
  double Ax[KIP_NX], B[KIP_NU][KIP_NX];
  f_split_from(m, X, mp.Lc, mp.d_free, Ax, B);
  f_from_split(Ax, B, u, Xdot);
  jacobians_from(m, X, u, &mp, fX, fu);
}

/* ---- second derivatives ------------------------------------------------
 *
 * With a = M^-1 b, b = tau - h(q, q') - U_q, and y = M^-1 w_a (w_a: w's
 * acceleration rows), phi = w_a^T a has
 *   d phi / d xi          = y^T (b_xi - M_xi a),
 *   d2 phi / d xi d eta   = y^T (b_xi,eta - M_xi,eta a - M_xi a_eta
 *                                - M_eta a_xi),
 * where a_xi are the Jacobian's columns.  M depends on q alone, b on q',
 * q and linearly on u, so the u rows need only M_q a_u, and the q' rows
 * h's second derivatives (h is quadratic in q'). */

/* d3 M / dq_k dq_l dq_m for k, l, m in {theta, psi} (zero with phi). */
static void mass_third(const mass_entry t[3][3], const mass_angles *a,
                       double G[3][3][3][3][3]) {
  memset(G, 0, sizeof(double) * 243);
  for (int k = 1; k < 3; k++)
    for (int l = 1; l < 3; l++)
      for (int n = 1; n < 3; n++) {
        int dth = (k == 1) + (l == 1) + (n == 1);
        mass_deriv(t, a, dth, 3 - dth, G[k][l][n]);
      }
}

/* The potential's third derivatives: U_q = (G1 sin ph + G2 sin(ph+th) +
 * G3 sin(ph+th+ps), ...), as rhs_free_at subtracts it. */
static double potential_third(const kip_consts *c, const gravity_angles *ga,
                              int i, int l, int n) {
  double v = -c->R * ga->phthps.s;
  if (i < 2 && l < 2 && n < 2)
    v -= (c->V + c->W) * ga->phth.s;
  if (i == 0 && l == 0 && n == 0)
    v -= (c->M + c->N) * ga->ph.s;
  return v;
}

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void matvec3(const double A[3][3], const double x[3], double y[3]) {
  for (int i = 0; i < 3; i++)
    y[i] = A[i][0] * x[0] + A[i][1] * x[1] + A[i][2] * x[2];
}

/* d2 h / dq'_l dq'_n (h quadratic in q', with G = dM/dq). */
static void h_vel_vel(const double G[3][3][3], int l, int n, double out[3]) {
  for (int i = 0; i < 3; i++)
    out[i] = G[l][i][n] + G[n][i][l] - G[i][l][n];
}

/* d h / dq'_n with the mass derivative family G (dM/dq, or its derivative
 * in one more q): the bilinear form's two sides. */
static void h_vel(const double G[3][3][3], const double qd[3], int n,
                  double out[3]) {
  for (int i = 0; i < 3; i++) {
    double s = 0;
    for (int k = 0; k < 3; k++)
      s += G[k][i][n] * qd[k] + G[n][i][k] * qd[k];
    out[i] = s - quad(G[i], qd, (double[3]){n == 0, n == 1, n == 2});
  }
}

void kip_f_hessian(const kip_model *m, const double X[KIP_NX],
                   const double u[KIP_NU], const double w[KIP_NX],
                   double H[KIP_NX + KIP_NU][KIP_NX + KIP_NU]) {
  enum { NZ = KIP_NX + KIP_NU };
  const kip_consts *c = &m->c;
  model_point mp;
  model_point_at(m, X, &mp);
  double fX[KIP_NX][KIP_NX], fu[KIP_NX][KIP_NU];
  jacobians_from(m, X, u, &mp, fX, fu);
  const mass_derivs *md = &mp.md;
  double qd[3] = {X[KIP_PHI_DOT], X[KIP_THETA_DOT], X[KIP_PSI_DOT]};
  double d[3] = {mp.d_free[0], mp.d_free[1], mp.d_free[2]}, acc[3], tau[2],
         dtau[2];
  kip_stop_torques(m, X, tau, dtau);
  d[1] += tau[0] + u[0];
  d[2] += tau[1] + u[1];
  chol3_solve(mp.Lc, d, acc);
  double wa[3] = {w[KIP_PHI_DOT], w[KIP_THETA_DOT], w[KIP_PSI_DOT]}, y[3];
  chol3_solve(mp.Lc, wa, y);

  /* The columns a_xi: xi = 0..2 positions, 3..5 rates, 6..7 controls. */
  double ax[NZ][3];
  for (int i = 0; i < 3; i++) {
    for (int l = 0; l < 3; l++) {
      ax[l][i] = fX[2 * i + 1][2 * l];
      ax[3 + l][i] = fX[2 * i + 1][2 * l + 1];
    }
    for (int j = 0; j < KIP_NU; j++)
      ax[6 + j][i] = fu[2 * i + 1][j];
  }
  /* y^T M_q[l] a_xi for every l and xi: the terms M_xi a_eta. */
  double yMa[3][NZ];
  for (int l = 0; l < 3; l++)
    for (int e = 0; e < NZ; e++) {
      double v[3];
      matvec3(md->Mq[l], ax[e], v);
      yMa[l][e] = dot3(y, v);
    }

  mass_entry t[3][3];
  mass_table(c, t);
  mass_angles ang = angles_of(X[KIP_THETA], X[KIP_PSI]);
  double M3[3][3][3][3][3];
  mass_third(t, &ang, M3);

  double Hv[NZ][NZ]; /* over (q, q', u) */
  memset(Hv, 0, sizeof Hv);
  for (int l = 0; l < 3; l++)
    for (int n = 0; n <= l; n++) {
      /* positions: b_qq = -h_qq - U_qqq, h_qq from M's third derivatives */
      double G[3][3][3], hq[3], Ma[3], b[3];
      for (int k = 0; k < 3; k++)
        memcpy(G[k], M3[k][l][n], sizeof G[k]);
      h_of(G, qd, hq);
      matvec3(md->Mqq[l][n], acc, Ma);
      for (int i = 0; i < 3; i++)
        b[i] = -hq[i] - potential_third(c, &mp.ga, i, l, n) - Ma[i];
      Hv[l][n] = dot3(y, b) - yMa[l][n] - yMa[n][l];
      /* rates: b_q'q' = -h_q'q' */
      h_vel_vel(md->Mq, l, n, b);
      Hv[3 + l][3 + n] = -dot3(y, b);
    }
  for (int l = 0; l < 3; l++) /* position l, rate n */
    for (int n = 0; n < 3; n++) {
      double G[3][3][3], b[3];
      for (int k = 0; k < 3; k++)
        memcpy(G[k], md->Mqq[k][l], sizeof G[k]);
      h_vel(G, qd, n, b);
      Hv[3 + n][l] = -dot3(y, b) - yMa[l][3 + n];
    }
  for (int l = 0; l < 3; l++) /* position l, control j */
    for (int j = 0; j < KIP_NU; j++)
      Hv[6 + j][l] = -yMa[l][6 + j];

  /* (q, q', u) to (X, u), symmetric */
  int zi[NZ] = {KIP_PHI,       KIP_THETA,   KIP_PSI, KIP_PHI_DOT,
                KIP_THETA_DOT, KIP_PSI_DOT, KIP_NX,  KIP_NX + 1};
  for (int r = 0; r < NZ; r++)
    for (int q = 0; q <= r; q++)
      H[zi[r]][zi[q]] = H[zi[q]][zi[r]] = Hv[r][q];
}

double kip_kinetic_energy(const kip_consts *c, const double X[KIP_NX]) {
  double Mq[3][3];
  double qd[3] = {X[KIP_PHI_DOT], X[KIP_THETA_DOT], X[KIP_PSI_DOT]};
  kip_mass_matrix(c, X[KIP_THETA], X[KIP_PSI], Mq);
  return 0.5 * quad(Mq, qd, qd);
}

double kip_potential_energy(const kip_consts *c, const double X[KIP_NX]) {
  double ph = X[KIP_PHI], th = X[KIP_THETA], ps = X[KIP_PSI];
  return -(c->M + c->N) * cos(ph) - (c->V + c->W) * cos(ph + th) -
         c->R * cos(ph + th + ps);
}

double kip_phi_momentum(const kip_consts *c, const double X[KIP_NX]) {
  double Mq[3][3];
  kip_mass_matrix(c, X[KIP_THETA], X[KIP_PSI], Mq);
  return Mq[0][0] * X[KIP_PHI_DOT] + Mq[0][1] * X[KIP_THETA_DOT] +
         Mq[0][2] * X[KIP_PSI_DOT];
}

void kip_gravity_stiffness_at_rest(const kip_consts *c, double Kq[3][3]) {
  double g1 = c->M + c->N, g2 = c->V + c->W, g3 = c->R;
  double K[3][3] = {
      {g1 + g2 + g3, g2 + g3, g3}, {g2 + g3, g2 + g3, g3}, {g3, g3, g3}};
  memcpy(Kq, K, sizeof K);
}
