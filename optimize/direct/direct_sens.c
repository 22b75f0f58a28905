#include "direct_sens.h"

#include "direct_check.h"
#include "kip_error.h"
#include "kip_ini.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the inputs ---------------------------------------------------------- */

typedef enum {
  P_LIMIT_COEF, /* a: control, b: 0 lower / 1 upper, c: power */
  P_LIMIT_CAP,  /* a: control, b: 0 lower / 1 upper */
  P_K,
  P_LINK, /* a: offset into kip_links, in doubles */
  P_X0,   /* a: state */
  P_XF
} param_kind;

typedef struct param {
  param_kind kind;
  int a, b, c;
} param;

static double *link_field(kip_links *L, int a) {
  return &((double *)L)[a];
}

static double *param_ref(ocp *q, const param *pr) {
  kip_bound *bd = NULL;
  switch (pr->kind) {
  case P_LIMIT_COEF:
  case P_LIMIT_CAP:
    bd = pr->b ? &q->limits.hi[pr->a] : &q->limits.lo[pr->a];
    return pr->kind == P_LIMIT_COEF ? &bd->coef[pr->c] : &bd->cap;
  case P_K: return &q->model.stops.K;
  case P_LINK: return link_field(&q->links, pr->a);
  case P_X0: return &q->x0[pr->a];
  case P_XF: return &q->xf[pr->a];
  }
  return NULL;
}

/* The model's constants follow the links. */
static void set_param(ocp *q, const param *pr, double v) {
  *param_ref(q, pr) = v;
  if (pr->kind == P_LINK)
    kip_consts_from_links(&q->links, &q->model.c);
}

typedef struct link_name {
  const char *name, *unit;
  size_t offset;
  int kind; /* 0 mass, 1 length, 2 cg, 3 inertia */
} link_name;

static const link_name links[] = {
    {"m1", "kg", offsetof(kip_links, m1), 0},
    {"m2", "kg", offsetof(kip_links, m2), 0},
    {"m3", "kg", offsetof(kip_links, m3), 0},
    {"l1", "m", offsetof(kip_links, l1), 1},
    {"l2", "m", offsetof(kip_links, l2), 1},
    {"r1", "m", offsetof(kip_links, r1), 2},
    {"r2", "m", offsetof(kip_links, r2), 2},
    {"r3", "m", offsetof(kip_links, r3), 2},
    {"I1", "kg m^2", offsetof(kip_links, I1), 3},
    {"I2", "kg m^2", offsetof(kip_links, I2), 3},
    {"I3", "kg m^2", offsetof(kip_links, I3), 3},
};

static void add(direct_sens *s, param *prs, param pr, const char *name,
                const char *unit, double value, double sd) {
  if (s->n == DIRECT_SENS_MAX)
    return;
  direct_sens_item *it = &s->item[s->n];
  snprintf(it->name, sizeof it->name, "%s", name);
  it->unit = unit;
  it->value = value;
  it->sd = sd;
  prs[s->n++] = pr;
}

/* Every input with its stated sd. */
static void list_inputs(const ocp *p, const direct_uncertainty *u,
                        direct_sens *s, param *prs) {
  static const char *const joint[2] = {"shoulder", "hip"};
  static const char *const side[2] = {"lower", "upper"};
  char name[48];
  s->n = 0;
  for (int j = 0; j < KIP_NU; j++)
    for (int b = 0; b < 2; b++) {
      const kip_bound *bd = b ? &p->limits.hi[j] : &p->limits.lo[j];
      static const char *const coef_unit[] = {
          "N m",       "N m/rad",   "N m/rad^2", "N m/rad^3",
          "N m/rad^4", "N m/rad^5", "N m/rad^6"};
      for (int c = 0; c < bd->ncoef; c++) {
        snprintf(name, sizeof name, "%s %s c%d", joint[j], side[b], c);
        add(s, prs, (param){P_LIMIT_COEF, j, b, c}, name, coef_unit[c],
            bd->coef[c], u->limits * fabs(bd->coef[c]));
      }
      if (isfinite(bd->cap)) {
        snprintf(name, sizeof name, "%s %s cap", joint[j], side[b]);
        add(s, prs, (param){P_LIMIT_CAP, j, b, 0}, name, "N m", bd->cap,
            u->limits * fabs(bd->cap));
      }
    }
  if (p->model.use_stops)
    add(s, prs, (param){P_K, 0, 0, 0}, "K (stops)", "N m/rad", p->model.stops.K,
        u->K * p->model.stops.K);
  const double rel[4] = {u->mass, u->length, u->cg, u->inertia};
  for (size_t k = 0; k < sizeof links / sizeof links[0]; k++) {
    double v = *link_field((kip_links *)&p->links,
                           (int)(links[k].offset / sizeof(double)));
    add(s, prs, (param){P_LINK, (int)(links[k].offset / sizeof(double)), 0, 0},
        links[k].name, links[k].unit, v, rel[links[k].kind] * fabs(v));
  }
  for (int i = 0; i < p->nx; i++) {
    snprintf(name, sizeof name, "x0 %s", p->x_names[i]);
    add(s, prs, (param){P_X0, i, 0, 0}, name, i % 2 ? "rad/s" : "rad", p->x0[i],
        u->x0[i]);
  }
  for (int i = 0; i < p->nx; i++) {
    snprintf(name, sizeof name, "xf %s", p->x_names[i]);
    add(s, prs, (param){P_XF, i, 0, 0}, name, i % 2 ? "rad/s" : "rad", p->xf[i],
        u->xf[i]);
  }
}

/* ---- the derivative ------------------------------------------------------ */

/* The defects' share: int lambda^T df/dp dt over the nodes (trapezoid),
 * the controls held at their node values; central differences. */
static double defect_share(const ocp *p, const direct_point *d,
                           const double *lam, ocp *qp, ocp *qm, double h) {
  int nx = p->nx;
  double sum = 0, prev = 0;
  for (size_t k = 0; k < d->n; k++) {
    double fp[OCP_MAXX], fm[OCP_MAXX], g = 0;
    const double *x = d->x + k * nx, *u = d->u + k * p->nu;
    qp->dynamics(qp, x, u, fp, NULL, NULL);
    qm->dynamics(qm, x, u, fm, NULL, NULL);
    for (int i = 0; i < nx; i++)
      g += lam[k * nx + i] * (fp[i] - fm[i]) / (2 * h);
    if (k)
      sum += 0.5 * (g + prev) * d->tf * (d->tau[k] - d->tau[k - 1]);
    prev = g;
  }
  return sum;
}

/* The limits' share: mlo (-dS_lo/dp) + mhi dS_hi/dp at every node (IPOPT's
 * multipliers of u - S_lo >= 0 and S_hi - u >= 0, <= 0 where active). */
static double limit_share(const ocp *p, const direct_point *d, ocp *qp, ocp *qm,
                          double h) {
  double sum = 0;
  for (size_t k = 0; k < d->n; k++) {
    double lop[OCP_MAXU], hip[OCP_MAXU], lom[OCP_MAXU], him[OCP_MAXU];
    const double *x = d->x + k * p->nx;
    qp->bounds(qp, x, lop, hip, NULL, NULL);
    qm->bounds(qm, x, lom, him, NULL, NULL);
    for (int j = 0; j < p->nu; j++)
      sum += d->mlo[k * p->nu + j] * (-(lop[j] - lom[j]) / (2 * h)) +
             d->mhi[k * p->nu + j] * (hip[j] - him[j]) / (2 * h);
  }
  return sum;
}

/* The stop-torque bound's share for K: the bounds stand T/K past the stop
 * angles (ocp_state_bounds), so dxL/dK = T/K^2 and dxU/dK = -T/K^2; z_L,
 * z_U the bound multipliers (the end nodes are fixed, their multipliers
 * the boundary conditions'). */
static double bound_share_K(const ocp *p, const direct_point *d) {
  if (!isfinite(p->stop_torque_max))
    return 0;
  double lo[OCP_MAXX], hi[OCP_MAXX];
  ocp_state_bounds(p, lo, hi);
  double K = p->model.stops.K, dxdK = p->stop_torque_max / (K * K), sum = 0;
  for (size_t k = 1; k + 1 < d->n; k++)
    for (int i = 0; i < p->nx; i++) {
      double m = d->mx[k * p->nx + i];
      if (m > 0 && isfinite(lo[i]))
        sum += m * dxdK;
      else if (m < 0 && isfinite(hi[i]))
        sum += -m * dxdK; /* -z_U dxU/dK, z_U = -m */
    }
  return sum;
}

int direct_sensitivities(const ocp *p, const direct_point *d,
                         const direct_uncertainty *u, direct_sens *out) {
  param prs[DIRECT_SENS_MAX];
  list_inputs(p, u, out, prs);
  double *lam = malloc(d->n * p->nx * sizeof *lam);
  if (!lam)
    return kip_error(KIP_ESYSTEM, "out of memory");
  direct_costates(p, d, lam, NULL, NULL);
  double var = 0;
  for (int j = 0; j < out->n; j++) {
    direct_sens_item *it = &out->item[j];
    if (prs[j].kind == P_X0 || prs[j].kind == P_XF) {
      int i = prs[j].a;
      it->dtf = prs[j].kind == P_X0 ? lam[i] : -lam[(d->n - 1) * p->nx + i];
    } else {
      double h = 1e-6 * fmax(fabs(it->value), 1e-3);
      ocp qp = *p, qm = *p;
      set_param(&qp, &prs[j], it->value + h);
      set_param(&qm, &prs[j], it->value - h);
      it->dtf =
          defect_share(p, d, lam, &qp, &qm, h) + limit_share(p, d, &qp, &qm, h);
      if (prs[j].kind == P_K)
        it->dtf += bound_share_K(p, d);
    }
    var += it->dtf * it->sd * it->dtf * it->sd;
  }
  out->tf_sd = sqrt(var);
  free(lam);
  return KIP_OK;
}

/* ---- the stated uncertainties -------------------------------------------- */

/* The boundary values' sd: what the sample film gives at its first and
 * last frames (kip-smooth's posterior sd of the smoothed kip-up, rounded
 * up). */
static const double film_sd_angle = 0.001; /* rad */
static const double film_sd_rate = 0.3;    /* rad/s */

void direct_uncertainty_default(direct_uncertainty *u) {
  *u = (direct_uncertainty){.inertia = 0.05,
                            .mass = 0.03,
                            .length = 0.01,
                            .cg = 0.02,
                            .limits = 0.10,
                            .K = 0.10};
  for (int i = 0; i < OCP_MAXX; i++)
    u->x0[i] = u->xf[i] = i % 2 ? film_sd_rate : film_sd_angle;
}

int direct_uncertainty_read(const char *path, direct_uncertainty *u) {
  static const char *const rel_keys[6] = {"relative.inertia", "relative.mass",
                                          "relative.length",  "relative.cg",
                                          "relative.limits",  "relative.K"};
  static const char *const states[OCP_MAXX] = {
      "phi", "phi_dot", "theta", "theta_dot", "psi", "psi_dot"};
  direct_uncertainty_default(u);
  u->source = path;
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  double *rel[6] = {&u->inertia, &u->mass,   &u->length,
                    &u->cg,      &u->limits, &u->K};
  for (int k = 0; k < 6 && !st; k++)
    st = kip_ini_double_opt(&ini, rel_keys[k], rel[k]);
  char key[64];
  for (int i = 0; i < OCP_MAXX && !st; i++) {
    snprintf(key, sizeof key, "initial.%s", states[i]);
    if (!(st = kip_ini_double_opt(&ini, key, &u->x0[i]))) {
      snprintf(key, sizeof key, "final.%s", states[i]);
      st = kip_ini_double_opt(&ini, key, &u->xf[i]);
    }
  }
  for (size_t k = 0; !st && k < ini.n; k++)
    if (strtod(ini.e[k].value, NULL) < 0)
      st = kip_error(KIP_EINPUT, "%s:%d: %s: an sd cannot be negative", path,
                     ini.e[k].line, ini.e[k].key);
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  return st;
}

/* ---- the header ---------------------------------------------------------- */

static int by_contribution(const void *a, const void *b) {
  const direct_sens_item *x = a, *y = b;
  double cx = fabs(x->dtf * x->sd), cy = fabs(y->dtf * y->sd);
  return (cx < cy) - (cx > cy);
}

void direct_sens_notes(const direct_sens *s, double tf, ocp_notes *notes) {
  direct_sens_item it[DIRECT_SENS_MAX];
  memcpy(it, s->item, sizeof(direct_sens_item) * (size_t)s->n);
  qsort(it, (size_t)s->n, sizeof *it, by_contribution);
  ocp_note(notes, "tf_sd",
           "%.4f s (t_f = %.4f +- %.4f s: first order, from the optimum's "
           "costates and multipliers, the %d inputs independent with their "
           "stated sd)",
           s->tf_sd, tf, s->tf_sd, s->n);
  char buf[512];
  size_t len = 0;
  for (int k = 0; k < 5 && k < s->n; k++)
    len += (size_t)snprintf(buf + len, sizeof buf - len,
                            "%s%s %.4g %s (+- %.3g): dt_f/dp %.4g s per %s, "
                            "%.4f s",
                            k ? "; " : "", it[k].name, it[k].value, it[k].unit,
                            it[k].sd, it[k].dtf, it[k].unit,
                            fabs(it[k].dtf * it[k].sd));
  ocp_note(notes, "tf_sensitivities", "the five largest contributions: %s",
           buf);
}
